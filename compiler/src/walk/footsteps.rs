//! The footsteps of a walk: the task's list, or a distance cut into steps of a length.

use nalgebra::Vector2;

use super::spec::{DEFAULT_GOAL_STEP_M, MAX_FOOTSTEPS, WalkGoal, WalkMotion};
use crate::feet::Foot;
use crate::robot::SoleOutline;

/// Index of a foot in the (right, left) arrays.
pub fn index(foot: Foot) -> usize {
    match foot {
        Foot::Right => 0,
        Foot::Left => 1,
    }
}

/// One footstep: which foot (0 right, 1 left) lands where, its sole frame origin (x, y) [m]
/// turned by `yaw` [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footstep {
    /// 0 right, 1 left.
    pub foot: usize,
    /// Where its sole frame's origin lands (x, y) [m].
    pub to: Vector2<f64>,
    /// Its turn about the vertical from the start's [rad].
    pub yaw: f64,
}

/// Why the footsteps cannot be walked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FootstepError {
    /// The feet would cross or touch.
    #[error(
        "footstep {step}: the left sole would be {gap_m:.3} m left of the right one; at least {min_m:.2} m keeps the feet apart"
    )]
    Crossing {
        /// Footstep number, from 1.
        step: usize,
        /// Left − right, across the support foot [m].
        gap_m: f64,
        /// The least [m].
        min_m: f64,
    },
    /// The soles would overlap or touch (a turn).
    #[error(
        "footstep {step}: the soles would come {clearance_m:.3} m apart; at least {min_m:.3} m keeps them from touching (turn by less in each footstep: walk.turn_step_rad)"
    )]
    Touching {
        /// Footstep number, from 1.
        step: usize,
        /// Their separation (< 0: overlap) [m].
        clearance_m: f64,
        /// The least [m].
        min_m: f64,
    },
    /// A footstep beyond the legs' reach from the support foot.
    #[error(
        "footstep {step}: it lands {reach_m:.3} m from the support foot; the legs reach at most {max_m:.2} m"
    )]
    Reach {
        /// Footstep number, from 1.
        step: usize,
        /// Distance from the support foot's sole origin (x, y) [m].
        reach_m: f64,
        /// The most [m].
        max_m: f64,
    },
    /// A footstep turned too far from the support foot.
    #[error(
        "footstep {step}: it turns {turn_rad:.3} rad from the support foot; the hips turn the feet apart by at most {max_rad:.2} rad"
    )]
    Turn {
        /// Footstep number, from 1.
        step: usize,
        /// Its yaw less the support foot's [rad].
        turn_rad: f64,
        /// The most [rad].
        max_rad: f64,
    },
}

/// The least distance between the sole origins' y, left minus right, across the support foot
/// [m]: HRP-4's soles are 0.12 m wide about centres 0.01 m outside their origins, so this
/// leaves 0.02 m between their inner edges for the swing foot to pass (the key frame stands
/// 0.137 m apart).
pub const MIN_FEET_GAP_M: f64 = 0.12;

/// The least clearance between the two sole outlines [m] (a turned heel swings inwards).
pub const MIN_SOLE_CLEARANCE_M: f64 = 0.005;

/// The farthest a foot may land from the support foot's sole origin [m] (HRP-4's legs, with
/// the CoM at its standing height).
pub const MAX_REACH_M: f64 = 0.45;

/// The most a foot may turn from the support foot [rad] (HRP-4's hip yaw joints, with room).
pub const MAX_TURN_RAD: f64 = 0.6;

/// The farthest a side step moves a foot across [m].
pub const SIDE_STEP_M: f64 = 0.1;

/// The footsteps of `walk`, starting from the feet at `feet0` (right, left) (x, y) [m] with
/// the sole outlines `soles`: the task's list (each x, y relative to where that foot starts),
/// `distance_m` in steps of `step_length_m` (the first with `first_foot`, the last bringing
/// the trailing foot beside the other), or the steps to a `goal`.
pub fn footsteps(
    walk: &WalkMotion,
    feet0: [Vector2<f64>; 2],
    soles: &[SoleOutline; 2],
) -> Result<Vec<Footstep>, FootstepError> {
    let steps: Vec<Footstep> = match (&walk.footsteps, walk.distance_m, walk.step_length_m) {
        (Some(list), _, _) => list
            .iter()
            .map(|s| {
                let foot = index(s.foot);
                Footstep {
                    foot,
                    to: feet0[foot] + Vector2::new(s.x_m, s.y_m),
                    yaw: s.yaw_rad,
                }
            })
            .collect(),
        (None, Some(d), Some(l)) => straight(feet0, d, l, index(walk.first_foot)),
        (None, None, l) => match &walk.goal {
            Some(g) => to_goal(walk, g, feet0, l.unwrap_or(DEFAULT_GOAL_STEP_M)),
            None => Vec::new(),
        },
        _ => Vec::new(),
    };
    check(&steps, feet0, soles)?;
    Ok(steps)
}

/// `d` [m] ahead (behind, when negative) in steps of at most `l` [m], `first` stepping first,
/// the last bringing the trailing foot beside the other.
fn straight(feet0: [Vector2<f64>; 2], d: f64, l: f64, first: usize) -> Vec<Footstep> {
    let mut out = Vec::new();
    if d == 0.0 {
        return out;
    }
    let (sign, d) = (d.signum(), d.abs());
    let mut foot = first;
    let mut reached = [false; 2];
    let mut k = 1usize;
    while !(reached[0] && reached[1]) && out.len() < MAX_FOOTSTEPS {
        let x = (k as f64 * l).min(d);
        reached[foot] = x >= d;
        out.push(Footstep {
            foot,
            to: feet0[foot] + Vector2::new(sign * x, 0.0),
            yaw: 0.0,
        });
        foot = 1 - foot;
        k += 1;
    }
    out
}

/// Straight ahead to the goal's x, side steps to its y (the foot on that side first, the
/// other closing up), then turning in place about the feet's midpoint to its yaw (the foot on
/// the turning side opening first, the other closing up, by equal turns of at most
/// `walk.turn_step_rad`).
fn to_goal(walk: &WalkMotion, g: &WalkGoal, feet0: [Vector2<f64>; 2], l: f64) -> Vec<Footstep> {
    let mut out = straight(feet0, g.x_m, l, index(walk.first_foot));
    let ahead = Vector2::new(g.x_m, 0.0);
    let mut feet = feet0.map(|f| f + ahead);
    if g.y_m != 0.0 {
        let lead = if g.y_m > 0.0 { 1 } else { 0 };
        let n = (g.y_m.abs() / SIDE_STEP_M).ceil().max(1.0) as usize;
        let dy = g.y_m / n as f64;
        for _ in 0..n {
            for f in [lead, 1 - lead] {
                feet[f].y += dy;
                out.push(Footstep {
                    foot: f,
                    to: feet[f],
                    yaw: 0.0,
                });
            }
        }
    }
    if g.yaw_rad != 0.0 {
        let centre = (feet[0] + feet[1]) / 2.0;
        let half = [feet[0] - centre, feet[1] - centre];
        let n = (g.yaw_rad.abs() / walk.turn_step_rad - 1e-9)
            .ceil()
            .max(1.0) as usize;
        let lead = if g.yaw_rad > 0.0 { 1 } else { 0 };
        for k in 1..=n {
            let yaw = g.yaw_rad * k as f64 / n as f64;
            let r = nalgebra::Rotation2::new(yaw);
            for f in [lead, 1 - lead] {
                out.push(Footstep {
                    foot: f,
                    to: centre + r * half[f],
                    yaw,
                });
            }
        }
    }
    out
}

/// Every footstep within reach and turn of the support foot, the feet apart across it and the
/// soles clear of each other.
fn check(
    steps: &[Footstep],
    feet0: [Vector2<f64>; 2],
    soles: &[SoleOutline; 2],
) -> Result<(), FootstepError> {
    let mut feet = feet0;
    let mut yaw = [0.0; 2];
    for (i, s) in steps.iter().enumerate() {
        let o = 1 - s.foot;
        let reach = (s.to - feet[o]).norm();
        if reach > MAX_REACH_M {
            return Err(FootstepError::Reach {
                step: i + 1,
                reach_m: reach,
                max_m: MAX_REACH_M,
            });
        }
        let turn = s.yaw - yaw[o];
        if turn.abs() > MAX_TURN_RAD {
            return Err(FootstepError::Turn {
                step: i + 1,
                turn_rad: turn,
                max_rad: MAX_TURN_RAD,
            });
        }
        feet[s.foot] = s.to;
        yaw[s.foot] = s.yaw;
        // Across the support foot: its frame's y.
        let gap = (nalgebra::Rotation2::new(-yaw[o]) * (feet[1] - feet[0])).y;
        if gap < MIN_FEET_GAP_M {
            return Err(FootstepError::Crossing {
                step: i + 1,
                gap_m: gap,
                min_m: MIN_FEET_GAP_M,
            });
        }
        let outlines = [0, 1].map(|f| soles[f].corners_turned(&feet[f], yaw[f]));
        let clearance = separation(&outlines[0], &outlines[1]);
        if clearance < MIN_SOLE_CLEARANCE_M {
            return Err(FootstepError::Touching {
                step: i + 1,
                clearance_m: clearance,
                min_m: MIN_SOLE_CLEARANCE_M,
            });
        }
    }
    Ok(())
}

/// How far apart two convex quadrilaterals are along the axis that separates them best (their
/// edges' normals): a lower bound of their distance, negative when they overlap [m].
fn separation(a: &[Vector2<f64>; 4], b: &[Vector2<f64>; 4]) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for poly in [a, b] {
        for k in 0..4 {
            let e = poly[(k + 1) % 4] - poly[k];
            let n = Vector2::new(e.y, -e.x).normalize();
            let (amin, amax) = span(a, &n);
            let (bmin, bmax) = span(b, &n);
            best = best.max((bmin - amax).max(amin - bmax));
        }
    }
    best
}

fn span(p: &[Vector2<f64>; 4], n: &Vector2<f64>) -> (f64, f64) {
    p.iter()
        .map(|v| v.dot(n))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

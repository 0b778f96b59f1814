//! The footsteps of a walk: the task's list, or a distance cut into steps of a length.

use nalgebra::Vector2;

use super::spec::WalkMotion;
use crate::feet::Foot;

/// Index of a foot in the (right, left) arrays.
pub fn index(foot: Foot) -> usize {
    match foot {
        Foot::Right => 0,
        Foot::Left => 1,
    }
}

/// One footstep: which foot (0 right, 1 left) lands where, its sole frame origin (x, y) [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footstep {
    /// 0 right, 1 left.
    pub foot: usize,
    /// Where its sole frame's origin lands (x, y) [m].
    pub to: Vector2<f64>,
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
        /// Left y − right y [m].
        gap_m: f64,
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
}

/// The least distance between the sole origins' y, left minus right [m]: HRP-4's soles are
/// 0.12 m wide about centres 0.01 m outside their origins, so this leaves 0.02 m between
/// their inner edges for the swing foot to pass (the key frame stands 0.137 m apart).
pub const MIN_FEET_GAP_M: f64 = 0.12;

/// The farthest a foot may land from the support foot's sole origin [m] (HRP-4's legs, with
/// the CoM at its standing height).
pub const MAX_REACH_M: f64 = 0.45;

/// The footsteps of `walk`, starting from the feet at `feet0` (right, left) (x, y) [m]:
/// the task's list (each x, y relative to where that foot starts), or `distance_m` in steps of
/// `step_length_m`, the first with `first_foot`, the last bringing the trailing foot beside
/// the other.
pub fn footsteps(
    walk: &WalkMotion,
    feet0: [Vector2<f64>; 2],
) -> Result<Vec<Footstep>, FootstepError> {
    let steps: Vec<Footstep> = match (&walk.footsteps, walk.distance_m, walk.step_length_m) {
        (Some(list), _, _) => list
            .iter()
            .map(|s| {
                let foot = index(s.foot);
                Footstep {
                    foot,
                    to: feet0[foot] + Vector2::new(s.x_m, s.y_m),
                }
            })
            .collect(),
        (None, Some(d), Some(l)) => {
            let mut out = Vec::new();
            let mut foot = index(walk.first_foot);
            let mut reached = [false; 2];
            let mut k = 1usize;
            while !(reached[0] && reached[1]) {
                let x = (k as f64 * l).min(d);
                reached[foot] = x >= d;
                out.push(Footstep {
                    foot,
                    to: feet0[foot] + Vector2::new(x, 0.0),
                });
                foot = 1 - foot;
                k += 1;
            }
            out
        }
        _ => Vec::new(),
    };
    let mut feet = feet0;
    for (i, s) in steps.iter().enumerate() {
        let support = feet[1 - s.foot];
        let reach = (s.to - support).norm();
        if reach > MAX_REACH_M {
            return Err(FootstepError::Reach {
                step: i + 1,
                reach_m: reach,
                max_m: MAX_REACH_M,
            });
        }
        feet[s.foot] = s.to;
        let gap = feet[1].y - feet[0].y;
        if gap < MIN_FEET_GAP_M {
            return Err(FootstepError::Crossing {
                step: i + 1,
                gap_m: gap,
                min_m: MIN_FEET_GAP_M,
            });
        }
    }
    Ok(steps)
}

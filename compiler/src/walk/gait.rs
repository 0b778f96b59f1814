//! A walk's references: the ZMP walks from foot to foot (Kajita et al. 2003), the CoM follows
//! it by preview control of the cart-table model (the thesis's Eqs. 59–62 without a hand
//! force), the swing foot rises, moves and lands flat.

use nalgebra::{Vector2, Vector3};

use super::footsteps::{Footstep, FootstepError, footsteps};
use super::spec::WalkMotion;
use crate::preview::{self, CartTable, PreviewError, PreviewGains};
use crate::profile::min_jerk;
use crate::robot::{RobotDescription, quat_yaw, yaw_quat};
use crate::task::G;
use crate::trajectory::{ComRef, FootRef, Phase};

/// The preview servo's weights and horizon for walking: Kajita et al. 2003's Q = 1,
/// R = 1e-6 at 5 ms, over 1.6 s.
pub const WALK_PREVIEW: (f64, f64, f64) = (1.0, 1e-6, 1.6);

/// How a swing foot moves: it rises by the bell 64 τ³ (1 − τ)³ to `height_m` and moves forward
/// by minimum jerk from `lift_share` of single support to `1 − SWING_LAND_SHARE` of it, so
/// that it lifts before it moves and comes down vertically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    /// The bell's height [m].
    pub height_m: f64,
    /// The share of single support before the foot moves forward [1].
    pub lift_share: f64,
}

impl Swing {
    /// A walk's: forward from 10 % of single support (the bell at 5 % of its height).
    pub fn walk(height_m: f64) -> Self {
        Self {
            height_m,
            lift_share: 0.1,
        }
    }

    /// A walking push's: forward from 25 % (the bell at 42 %). The CoM leans ahead of the
    /// feet, the trailing leg is stretched and its foot lags its lift by 1–2 cm; moving
    /// forward at 10 % it dragged its toe on the floor (push_walk_20kg rode the stance toe,
    /// margin −0.3 mm; with the hands at 0.93 m it fell; at 25 %: +9.9 mm, and 0.93 m
    /// stands). A walk keeps 10 %: at 25 % the 0.7 s steps of 0.2 m land 34 mm off, not 13.
    pub fn push(height_m: f64) -> Self {
        Self {
            height_m,
            lift_share: 0.25,
        }
    }
}

/// The share of single support left after the swing foot stops moving forward (it comes down
/// vertically) [1]: stopping later lands the feet moving (at 90 %, 26 mm off after eight
/// steps of walk_1m).
pub const SWING_LAND_SHARE: f64 = 0.15;

/// The shortest time the ZMP takes to move onto the first support foot, and back between the
/// feet after the last step [s].
pub const ZMP_SHIFT_MIN_S: f64 = 0.5;

/// The first lift-off [s]: after standing `start_s`, the ZMP moves onto the first support
/// foot in the double support time, at least [`ZMP_SHIFT_MIN_S`].
pub fn first_lift_s(walk: &WalkMotion) -> f64 {
    walk.start_s + shift_s(walk)
}

/// Why a walk cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The footsteps.
    #[error(transparent)]
    Footstep(#[from] FootstepError),
    /// The preview gains.
    #[error(transparent)]
    Preview(#[from] PreviewError),
    /// No footstep at all.
    #[error("the walk has no footstep")]
    NoStep,
    /// The plan's own ZMP leaves the feet's support polygon.
    #[error(
        "the planned ZMP leaves the support polygon by {depth_m:.3} m at t = {t_s:.3} s: the plan itself tips the robot over; \
         give walk.start_s, walk.step_s or walk.double_support_s more time, or shorten walk.step_length_m",
        depth_m = -margin_m
    )]
    ZmpOutside {
        /// When it is deepest outside [s].
        t_s: f64,
        /// Its signed margin then (< 0) [m].
        margin_m: f64,
    },
    /// The feet on the floor give no support polygon.
    #[error("at t = {t_s:.3} s: {error}")]
    Support {
        /// When [s].
        t_s: f64,
        /// Why.
        error: crate::balance::BalanceError,
    },
}

/// One planned step: a foot's swing from `from` to `to` (sole frame origins) [m], turning
/// from `from_yaw` to `to_yaw` [rad], between `lift_s` and `land_s` [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// 0 right, 1 left.
    pub foot: usize,
    /// Lift-off position [m].
    pub from: Vector3<f64>,
    /// Landing position [m].
    pub to: Vector3<f64>,
    /// The sole's yaw at lift-off [rad].
    pub from_yaw: f64,
    /// At landing [rad].
    pub to_yaw: f64,
    /// Lift-off time [s].
    pub lift_s: f64,
    /// Landing time [s].
    pub land_s: f64,
}

/// One sample of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSample {
    /// Time [s].
    pub t: f64,
    /// CoM.
    pub com: ComRef,
    /// The ZMP reference (x, y) [m].
    pub zmp_ref: [f64; 2],
    /// The cart-table ZMP of the CoM reference (x, y) [m].
    pub zmp: [f64; 2],
    /// Right, left feet.
    pub feet: [FootRef; 2],
}

/// A planned walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Control period [s].
    pub dt: f64,
    /// From t = 0.
    pub samples: Vec<GaitSample>,
    /// The steps, in time order.
    pub steps: Vec<Step>,
    /// `stand`, one phase per step (`step 1 right`, …), `hold`.
    pub phases: Vec<Phase>,
}

/// The bell 64 τ³ (1 − τ)³ of the swing foot's height, 1 at mid-swing, with zero velocity and
/// acceleration at both ends: (b, db/dτ, d²b/dτ²).
fn bell(tau: f64) -> (f64, f64, f64) {
    if !(0.0..=1.0).contains(&tau) {
        return (0.0, 0.0, 0.0);
    }
    let u = 1.0 - tau;
    (
        64.0 * tau.powi(3) * u.powi(3),
        192.0 * tau * tau * u * u * (1.0 - 2.0 * tau),
        384.0 * tau * u * ((1.0 - 2.0 * tau).powi(2) - tau * u),
    )
}

/// The swing foot of `step` at `t` [s], moving as `shape` says: (position, velocity,
/// acceleration) and its yaw [rad] (turning as it moves forward).
fn swing(step: &Step, shape: Swing, t: f64) -> ([Vector3<f64>; 3], f64) {
    let d = step.land_s - step.lift_s;
    let tau = (t - step.lift_s) / d;
    let height = shape.height_m;
    let (t0, t1) = (shape.lift_share * d, (1.0 - SWING_LAND_SHARE) * d);
    let (s, ds, dds) = min_jerk(t - step.lift_s - t0, t1 - t0);
    let (b, db, ddb) = bell(tau);
    let delta = step.to - step.from;
    let up = Vector3::z() * height;
    (
        [
            step.from + delta * s + up * b,
            delta * ds + up * (db / d),
            delta * dds + up * (ddb / (d * d)),
        ],
        step.from_yaw + (step.to_yaw - step.from_yaw) * s,
    )
}

/// The centre of foot `i`'s sole outline with its sole frame at `origin` [m] turned by `yaw`
/// [rad].
fn sole_centre(
    robot: &RobotDescription,
    i: usize,
    (origin, yaw): (Vector3<f64>, f64),
) -> Vector2<f64> {
    robot.soles[i].centre_turned(&origin.xy(), yaw)
}

/// The ZMP reference's waypoints: (time [s], where the ZMP is then), moving by minimum jerk
/// between them. It starts under the initial CoM, moves onto the first support foot before
/// the first lift-off, stays on each support foot through single support, moves onto the
/// next support foot through double support, and ends between the feet.
pub(crate) fn zmp_waypoints(
    robot: &RobotDescription,
    walk: &WalkMotion,
    (steps, feet0): (&[Step], [Vector3<f64>; 2]),
    (stand_s, standing): (f64, Vector2<f64>),
    end_s: f64,
) -> Vec<(f64, Vector2<f64>)> {
    let mut feet = feet0.map(|f| (f, 0.0));
    let centre = |feet: &[(Vector3<f64>, f64); 2], i: usize| sole_centre(robot, i, feet[i]);
    let first = steps[0];
    let mut w = vec![
        (0.0, standing),
        (stand_s, standing),
        (first.lift_s, centre(&feet, 1 - first.foot)),
    ];
    for (k, s) in steps.iter().enumerate() {
        // Single support: on the support foot.
        w.push((s.land_s, centre(&feet, 1 - s.foot)));
        feet[s.foot] = (s.to, s.to_yaw);
        match steps.get(k + 1) {
            // Double support: onto the next step's support foot.
            Some(next) => w.push((next.lift_s, centre(&feet, 1 - next.foot))),
            None => {
                let settle = shift_s(walk).min(end_s - s.land_s);
                let mid = (centre(&feet, 0) + centre(&feet, 1)) / 2.0;
                w.push((s.land_s + settle, mid));
                w.push((end_s, mid));
            }
        }
    }
    w
}

/// The ZMP reference at `t` [s] from `waypoints` (minimum jerk between them).
pub(crate) fn zmp_at(waypoints: &[(f64, Vector2<f64>)], t: f64) -> Vector2<f64> {
    let i = waypoints.partition_point(|(s, _)| *s <= t);
    match (i.checked_sub(1).map(|j| waypoints[j]), waypoints.get(i)) {
        (Some((t0, a)), Some(&(t1, b))) if t1 > t0 => a + (b - a) * min_jerk(t - t0, t1 - t0).0,
        (Some((_, a)), _) => a,
        (None, Some(&(_, b))) => b,
        (None, None) => Vector2::zeros(),
    }
}

/// Plans a walk from the robot's initial posture: its footsteps, the ZMP reference through
/// them, the CoM at its initial height by preview control, the swing feet.
pub fn plan(robot: &RobotDescription, walk: &WalkMotion, dt: f64) -> Result<Gait, GaitError> {
    let feet0 = initial_feet(robot);
    let steps = timed_steps(robot, walk, first_lift_s(walk))?;
    let last_land = steps.last().map_or(walk.start_s, |s| s.land_s);
    let end_s = last_land + walk.end_s;
    let standing = (walk.start_s, robot.initial_com.xy());
    let waypoints = zmp_waypoints(robot, walk, (&steps, feet0), standing, end_s);

    let n_samples = (end_s / dt).round() as usize + 1;
    let com0 = robot.initial_com;
    let model = CartTable::new(dt, com0.z, G);
    let (q, r, horizon) = WALK_PREVIEW;
    let n_preview = (horizon / dt).round() as usize;
    let gains = PreviewGains::new(&model, q, r, n_preview, dt)?;
    let zmp_ref: Vec<Vector2<f64>> = (0..n_samples + n_preview)
        .map(|k| zmp_at(&waypoints, k as f64 * dt))
        .collect();
    let mut states = [Vec::new(), Vec::new()];
    for (axis, out) in states.iter_mut().enumerate() {
        let y_ref: Vec<f64> = zmp_ref.iter().map(|p| p[axis]).collect();
        let x0 = Vector3::new(com0[axis], 0.0, 0.0);
        preview::run(&model, &gains, x0, &y_ref, n_samples, out);
    }

    let mut samples = Vec::with_capacity(n_samples);
    for k in 0..n_samples {
        let t = k as f64 * dt;
        let (sx, sy) = (states[0][k], states[1][k]);
        let com = ComRef {
            pos: [sx.x, sy.x, com0.z],
            vel: [sx.y, sy.y, 0.0],
            acc: [sx.z, sy.z, 0.0],
        };
        samples.push(GaitSample {
            t,
            com,
            zmp_ref: [zmp_ref[k].x, zmp_ref[k].y],
            zmp: [sx.x - com0.z / G * sx.z, sy.x - com0.z / G * sy.z],
            feet: feet_at(&steps, feet0, Swing::walk(walk.step_height_m), t),
        });
    }
    if let Some((t_s, margin_m)) = worst_zmp_margin(robot, &samples)?.filter(|(_, m)| *m < 0.0) {
        return Err(GaitError::ZmpOutside { t_s, margin_m });
    }
    Ok(Gait {
        dt,
        samples,
        phases: phases(&steps, walk, end_s),
        steps,
    })
}

/// The support polygon of the feet the plan has on the floor, into `out` [m].
pub fn support_polygon(
    robot: &RobotDescription,
    feet: &[FootRef; 2],
    out: &mut crate::balance::ConvexPolygon,
) -> Result<(), crate::balance::BalanceError> {
    let mut corners = [Vector2::zeros(); 8];
    let mut n = 0;
    for (i, f) in feet.iter().enumerate().filter(|(_, f)| f.support) {
        let origin = Vector2::new(f.pos[0], f.pos[1]);
        corners[n..n + 4]
            .copy_from_slice(&robot.soles[i].corners_turned(&origin, quat_yaw(&f.quat)));
        n += 4;
    }
    *out = crate::balance::ConvexPolygon::hull_of(&corners[..n])?;
    Ok(())
}

/// The smallest signed margin of the plan's ZMP inside the support polygon, and when:
/// (t [s], margin [m]).
pub(crate) fn worst_zmp_margin(
    robot: &RobotDescription,
    samples: &[GaitSample],
) -> Result<Option<(f64, f64)>, GaitError> {
    let mut poly = crate::balance::ConvexPolygon::default();
    let mut worst: Option<(f64, f64)> = None;
    for s in samples {
        support_polygon(robot, &s.feet, &mut poly)
            .map_err(|error| GaitError::Support { t_s: s.t, error })?;
        let m = poly.signed_distance(&Vector2::from(s.zmp));
        if worst.is_none_or(|(_, w)| m < w) {
            worst = Some((s.t, m));
        }
    }
    Ok(worst)
}

/// The sole frames (right, left) in the initial posture [m].
pub fn initial_feet(robot: &RobotDescription) -> [Vector3<f64>; 2] {
    [0, 1].map(|i| {
        let f = robot.initial_feet[i];
        Vector3::new(f.x, f.y, robot.initial_sole_height[i])
    })
}

/// The footsteps of `walk` from the initial posture, the first lifting off at `first_lift`
/// [s], one every `step_s`.
pub fn timed_steps(
    robot: &RobotDescription,
    walk: &WalkMotion,
    first_lift: f64,
) -> Result<Vec<Step>, GaitError> {
    let list: Vec<Footstep> = footsteps(walk, robot.initial_feet, &robot.soles)?;
    if list.is_empty() {
        return Err(GaitError::NoStep);
    }
    let single = walk.step_s - walk.double_support_s;
    let mut feet = initial_feet(robot).map(|f| (f, 0.0));
    Ok(list
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let lift_s = first_lift + k as f64 * walk.step_s;
            let (from, from_yaw) = feet[f.foot];
            let to = Vector3::new(f.to.x, f.to.y, from.z);
            feet[f.foot] = (to, f.yaw);
            Step {
                foot: f.foot,
                from,
                to,
                from_yaw,
                to_yaw: f.yaw,
                lift_s,
                land_s: lift_s + single,
            }
        })
        .collect())
}

/// How long the ZMP takes onto the first support foot, and back between the feet after the
/// last step: the double support time, at least [`ZMP_SHIFT_MIN_S`] [s].
pub fn shift_s(walk: &WalkMotion) -> f64 {
    walk.double_support_s.max(ZMP_SHIFT_MIN_S)
}

/// Both feet at `t` [s]: each where its last step put it, or swinging.
pub fn feet_at(steps: &[Step], feet0: [Vector3<f64>; 2], shape: Swing, t: f64) -> [FootRef; 2] {
    [0, 1].map(|i| {
        let (mut pos, mut yaw) = (feet0[i], 0.0);
        for s in steps.iter().filter(|s| s.foot == i) {
            if t >= s.land_s {
                (pos, yaw) = (s.to, s.to_yaw);
            } else if t > s.lift_s {
                let ([p, v, a], yaw) = swing(s, shape, t);
                return FootRef {
                    pos: p.into(),
                    quat: yaw_quat(yaw),
                    vel: v.into(),
                    acc: a.into(),
                    support: false,
                };
            } else {
                break;
            }
        }
        FootRef {
            pos: pos.into(),
            quat: yaw_quat(yaw),
            vel: [0.0; 3],
            acc: [0.0; 3],
            support: true,
        }
    })
}

fn phases(steps: &[Step], walk: &WalkMotion, end_s: f64) -> Vec<Phase> {
    let phase = |name: String, start: f64, end: f64| Phase { name, start, end };
    let mut v = vec![phase("stand".into(), 0.0, first_lift_s(walk))];
    for (k, s) in steps.iter().enumerate() {
        let side = if s.foot == 0 { "right" } else { "left" };
        let end = steps.get(k + 1).map_or(s.land_s, |n| n.lift_s);
        v.push(phase(format!("step {} {side}", k + 1), s.lift_s, end));
    }
    let last = steps.last().map_or(walk.start_s, |s| s.land_s);
    v.push(phase("hold".into(), last, end_s));
    v
}

impl Gait {
    /// The walk as a file's samples: the CoM, the cart-table ZMP with its reference, the feet
    /// (the channels of a kick).
    pub fn trajectory(&self) -> crate::feet::KickTrajectory {
        crate::feet::KickTrajectory {
            dt: self.dt,
            samples: self
                .samples
                .iter()
                .map(|s| crate::feet::KickSample {
                    t: s.t,
                    com: s.com,
                    zmp: s.zmp,
                    zmp_ref: Some(s.zmp_ref),
                    feet: s.feet,
                })
                .collect(),
            phases: self.phases.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::ConvexPolygon;
    use crate::compile::Robot;
    use crate::walk::WalkSpec;

    fn walk_1m() -> (RobotDescription, WalkSpec, Gait) {
        let spec = WalkSpec::from_toml(include_str!("../../../tasks/walk_1m.toml"), "walk_1m")
            .expect("the bundled walk reads");
        let robot = Robot::hrp4().describe(&spec.initial_key).expect("HRP-4");
        let gait = plan(&robot, &spec.walk, spec.dt_s).expect("it plans");
        (robot, spec, gait)
    }

    /// The support polygon of the feet the plan has on the floor at sample `s`.
    fn support(robot: &RobotDescription, s: &GaitSample) -> ConvexPolygon {
        let mut p = ConvexPolygon::default();
        support_polygon(robot, &s.feet, &mut p).expect("a polygon");
        p
    }

    #[test]
    fn walk_1m_alternates_eight_footsteps_to_a_metre() {
        let (robot, _, gait) = walk_1m();
        assert_eq!(gait.steps.len(), 8);
        for (k, s) in gait.steps.iter().enumerate() {
            assert_eq!(
                s.foot,
                k % 2,
                "step {k} starts with the right foot and alternates"
            );
            assert!((s.to.x - s.from.x) <= 0.3 + 1e-12, "{s:?}");
        }
        let last = gait.samples.last().unwrap();
        for i in 0..2 {
            let moved = last.feet[i].pos[0] - robot.initial_feet[i].x;
            assert!((moved - 1.0).abs() < 1e-12, "foot {i} moved {moved} m");
        }
    }

    #[test]
    fn the_zmp_reference_and_the_plans_zmp_stay_inside_the_support_polygon() {
        let (robot, _, gait) = walk_1m();
        let mut worst = f64::INFINITY;
        for s in &gait.samples {
            let poly = support(&robot, s);
            let r = poly.signed_distance(&Vector2::from(s.zmp_ref));
            assert!(r > 0.02, "the reference at t = {} s: margin {r} m", s.t);
            worst = worst.min(poly.signed_distance(&Vector2::from(s.zmp)));
        }
        // The preview servo tracks its reference to within a few millimetres.
        assert!(
            worst > 0.02,
            "the plan's ZMP comes within {worst} m of the edge"
        );
    }

    #[test]
    fn each_swing_foot_rises_to_the_step_height_and_lands_at_rest_on_its_footstep() {
        let (_, spec, gait) = walk_1m();
        for s in &gait.steps {
            let peak = gait
                .samples
                .iter()
                .filter(|x| x.t > s.lift_s && x.t < s.land_s)
                .map(|x| x.feet[s.foot].pos[2] - s.from.z)
                .fold(0.0, f64::max);
            assert!((peak - spec.walk.step_height_m).abs() < 1e-3, "{peak}");
            let ([p, v, _], _) = swing(s, Swing::walk(spec.walk.step_height_m), s.land_s);
            assert!((p - s.to).norm() < 1e-12 && v.norm() < 1e-12, "{p} {v}");
        }
        // The CoM ends at rest between the feet.
        let last = gait.samples.last().unwrap();
        assert!(last.com.vel[0].abs() < 2e-3 && last.com.vel[1].abs() < 2e-3);
    }

    #[test]
    fn a_listed_footstep_that_crosses_the_feet_is_refused() {
        let (robot, mut spec, _) = walk_1m();
        spec.walk.distance_m = None;
        spec.walk.step_length_m = None;
        spec.walk.footsteps = Some(vec![crate::walk::FootstepSpec {
            foot: crate::feet::Foot::Right,
            x_m: 0.1,
            y_m: 0.1,
            yaw_rad: 0.0,
        }]);
        let e = plan(&robot, &spec.walk, spec.dt_s).unwrap_err();
        assert!(e.to_string().contains("footstep 1"), "{e}");
    }

    /// A goal 1 m ahead and 90° to the left: the straight steps of walk_1m, then turns in
    /// place about the feet's midpoint, the left foot first, ending side by side at the goal's
    /// heading; the plan's ZMP inside the turned soles' polygon throughout. Turning 0.5 rad a
    /// footstep would bring the heel onto the other sole, and is refused.
    #[test]
    fn a_goal_walks_ahead_then_turns_in_place() {
        let (robot, mut spec, straight) = walk_1m();
        spec.walk.distance_m = None;
        spec.walk.goal = Some(crate::walk::spec::WalkGoal {
            x_m: 1.0,
            y_m: 0.0,
            yaw_rad: std::f64::consts::FRAC_PI_2,
        });
        let g = plan(&robot, &spec.walk, spec.dt_s).expect("the turn plans");
        let n = straight.steps.len();
        assert_eq!(g.steps.len(), n + 14, "7 turns of two footsteps");
        assert_eq!(&g.steps[..n], &straight.steps[..]);
        assert_eq!(g.steps[n].foot, 1, "the left foot opens a left turn");
        let last = g.samples.last().unwrap();
        let mid = (Vector3::from(last.feet[0].pos) + Vector3::from(last.feet[1].pos)) / 2.0;
        let start = (initial_feet(&robot)[0] + initial_feet(&robot)[1]) / 2.0;
        assert!(
            ((mid - start).xy() - Vector2::new(1.0, 0.0)).norm() < 1e-9,
            "{mid}"
        );
        for f in &last.feet {
            assert!((quat_yaw(&f.quat) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        }
        let worst = worst_zmp_margin(&robot, &g.samples).unwrap().unwrap();
        assert!(worst.1 > 0.01, "{worst:?}");
        spec.walk.turn_step_rad = 0.5;
        let e = plan(&robot, &spec.walk, spec.dt_s).unwrap_err().to_string();
        assert!(
            e.contains("soles would come") && e.contains("walk.turn_step_rad"),
            "{e}"
        );
    }
}

//! Pushing (or pulling) while walking (beyond the thesis; issue 19): the thesis's plan of a
//! push — the force profile (Eq. 66, then μ M g + M a), the CoM leaning against it by preview
//! control (Eqs. 58–62), the hands on the object (Eqs. 63–65) — with the ZMP reference
//! walking from foot to foot while the object moves (Kajita et al. 2003), so that the CoM
//! leans into the push *and* walks.
//!
//! Timeline: the approach and the force's ramp standing (as a push); at the breakaway the
//! ZMP moves onto the first support foot and the steps begin, while the object slides; the
//! walk ends within the move; the release and the hold standing. The CoM's x tracks
//! y_ref = ZMP_ref,x(t) + z_hand F_ref(t) / (m g) (Eq. 59), its y tracks ZMP_ref,y(t), both by
//! the preview servo; every sample's ZMP is checked inside the support polygon of the feet
//! the plan has on the floor then, and so is the ZMP when the hands deliver any fraction of
//! the planned force in [`FORCE_FRACTION_RANGE`] (unless the plan is to be played against its
//! mass tolerance instead, [`PlanOptions::played_tolerance`]).

use nalgebra::{Vector2, Vector3};

use super::gait::{self, Step, feet_at, initial_feet, support_polygon, zmp_at};
use crate::balance::ConvexPolygon;
use crate::error::{PlanError, WalkPushError};
use crate::force::{balanced_force, force_reference};
use crate::hands::{HandPlan, withdraw_hands};
use crate::object::ObjectState;
use crate::options::{FORCE_FRACTION_RANGE, PlanOptions, Solver};
use crate::preview::{self, CartTable, PreviewGains};
use crate::profile::min_jerk;
use crate::robot::RobotDescription;
use crate::stance::stance;
use crate::task::{G, TaskSpec};
use crate::timeline::Timeline;
use crate::trajectory::{ComRef, ForceRef, Gains, Sample, Trajectory, ZmpRef};

/// The walk inside a push: its steps and the ZMP reference through them.
struct PushWalk {
    steps: Vec<Step>,
    feet0: [Vector3<f64>; 2],
    waypoints: Vec<(f64, Vector2<f64>)>,
}

impl PushWalk {
    /// The footsteps follow the object: from the breakaway (plus the shift onto the first
    /// support foot) a step every `walk.step_s`, alternating feet from `walk.first_foot`; each
    /// foot lands as far ahead of where it started as the object will have moved at the
    /// middle of the single support the foot then carries (`object[k]`: the object's planned
    /// displacement at sample k), so that the body keeps its distance to the hands. The last
    /// two bring the feet side by side where the object comes to rest.
    fn new(
        spec: &TaskSpec,
        robot: &RobotDescription,
        tl: &Timeline,
        (zmp_stand, object): (Vector2<f64>, &[f64]),
    ) -> Result<Self, PlanError> {
        let walk = spec
            .walk
            .as_ref()
            .ok_or(PlanError::Walk(super::GaitError::NoStep))?;
        let dt = spec.dt_s;
        let s_at = |t: f64| {
            let k = ((t / dt).round().max(0.0) as usize).min(object.len().saturating_sub(1));
            object.get(k).copied().unwrap_or(0.0)
        };
        let rest = object.last().copied().unwrap_or(0.0);
        let single = walk.step_s - walk.double_support_s;
        let first_lift = tl.breakaway + gait::shift_s(walk);
        let feet0 = initial_feet(robot);
        let mut feet = feet0;
        let mut foot = super::footsteps::index(walk.first_foot);
        let mut steps = Vec::new();
        let limit = walk.step_length_m.unwrap_or(f64::INFINITY);
        while steps.len() < super::spec::MAX_FOOTSTEPS {
            let k = steps.len();
            let lift_s = first_lift + k as f64 * walk.step_s;
            // The middle of the next single support, which this foot carries.
            let mid = lift_s + walk.step_s + 0.5 * single;
            // The object's displacement is signed: a pull's feet walk backwards.
            let advance = s_at(mid);
            let x = feet0[foot].x + advance;
            let from = feet[foot];
            let other = feet[1 - foot];
            if (from.x - feet0[foot].x - rest).abs() < 1e-9
                && (other.x - feet0[1 - foot].x - rest).abs() < 1e-9
            {
                break;
            }
            let lead = (x - feet0[foot].x) - (other.x - feet0[1 - foot].x);
            if lead.abs() > limit + 1e-9 {
                return Err(PlanError::WalkPush(WalkPushError::StepTooLong {
                    step: k + 1,
                    t_s: lift_s,
                    lead_m: lead.abs(),
                    limit_m: limit,
                }));
            }
            let to = Vector3::new(x, from.y, from.z);
            feet[foot] = to;
            steps.push(Step {
                foot,
                from,
                to,
                from_yaw: 0.0,
                to_yaw: 0.0,
                lift_s,
                land_s: lift_s + single,
            });
            foot = 1 - foot;
        }
        let end_walk = steps.last().map_or(first_lift, |s| s.land_s) + gait::shift_s(walk);
        if end_walk > tl.end + 1e-9 {
            return Err(PlanError::WalkPush(WalkPushError::EndsLate {
                walk_end_s: end_walk,
                end_s: tl.end,
            }));
        }
        let waypoints = gait::zmp_waypoints(
            robot,
            walk,
            (&steps, feet0),
            (tl.breakaway, zmp_stand),
            tl.end,
        );
        Ok(Self {
            steps,
            feet0,
            waypoints,
        })
    }

    /// The ZMP reference at `t` [s].
    fn zmp_ref(&self, t: f64) -> Vector2<f64> {
        zmp_at(&self.waypoints, t)
    }
}

/// Plans a push or pull with a `[walk]`. Deterministic.
pub fn plan(
    spec: &TaskSpec,
    robot: &RobotDescription,
    opts: &PlanOptions,
) -> Result<Trajectory, PlanError> {
    if opts.solver == Solver::Qp {
        return Err(PlanError::WalkPush(WalkPushError::Solver));
    }
    let dt = spec.dt_s;
    let m = robot.mass_kg;
    let (z_c, z_h) = (spec.com.height_m, spec.hands.height_m);
    let sign = spec.kind.sign();
    let tl = Timeline::new(spec);
    let steps = (tl.end / dt).round() as usize + 1;
    let (stance_polygon, zmp_stand) = stance(spec, robot)?;
    let model = CartTable::new(dt, z_c, G);
    let n_preview = (spec.preview.horizon_s / dt).round() as usize;
    let gains = PreviewGains::new(&model, spec.preview.q, spec.preview.r, n_preview, dt)?;
    let n = steps + n_preview;
    let force_ref: Vec<f64> = (0..n)
        .map(|k| force_reference(spec, &tl, k as f64 * dt))
        .collect();
    let object = object_slide(spec, &tl, &force_ref[..steps]);
    let walk = PushWalk::new(spec, robot, &tl, (zmp_stand, &object))?;
    let zmp_ref: Vec<Vector2<f64>> = (0..n).map(|k| walk.zmp_ref(k as f64 * dt)).collect();
    let com0 = robot.initial_com;
    let (xs, ys) = com_paths(
        (&model, &gains),
        com0.xy(),
        (&zmp_ref, &force_ref, (z_h, m * G)),
        steps,
    );

    let hand_plan = HandPlan::new(spec, robot, zmp_stand);
    let mut obj = ObjectState::default();
    let mut samples = Vec::with_capacity(steps);
    let mut polygon = ConvexPolygon::default();
    let mut worst: Option<(f64, f64)> = None;
    let mut lean_max: f64 = 0.0;
    let approach = spec.phases.approach_s;
    for k in 0..steps {
        let t = k as f64 * dt;
        let (x, y) = (xs[k], ys[k]);
        let in_contact = t >= tl.contact;
        let (b, db, ddb) = min_jerk(t, approach);
        let (com_z, vz, az) = (
            com0.z + (z_c - com0.z) * b,
            (z_c - com0.z) * db,
            (z_c - com0.z) * ddb,
        );
        let out_x = (model.c * x)[0];
        let f_planned = if in_contact {
            balanced_force(m, z_h)(out_x - zmp_ref[k].x)
        } else {
            0.0
        };
        let feet = feet_at(
            &walk.steps,
            walk.feet0,
            gait::Swing::push(spec.walk.as_ref().map_or(0.04, |w| w.step_height_m)),
            t,
        );
        support_polygon(robot, &feet, &mut polygon)
            .map_err(|e| PlanError::Walk(super::GaitError::Support { t_s: t, error: e }))?;
        let zmp = Vector2::new(out_x - z_h * force_ref[k] / (m * G), (model.c * y)[0]);
        let margin = polygon.signed_distance(&zmp);
        if worst.is_none_or(|(_, w)| margin < w) {
            worst = Some((t, margin));
        }
        if !opts.played_tolerance {
            check_fraction(
                &polygon,
                zmp_ref[k],
                z_h * f_planned / (m * G),
                t,
                f_planned,
                z_h,
            )?;
        }
        lean_max = lean_max.max(sign * (x.x - zmp_ref[k].x));
        let a = obj.acceleration(spec, &tl, t, if in_contact { force_ref[k] } else { 0.0 });
        let (hands, hinge_angle) = hand_plan.at(spec, &tl, t, (b, db, ddb), &obj, a);
        samples.push(Sample {
            t,
            com: ComRef {
                pos: [x.x, y.x, com_z],
                vel: [x.y, y.y, vz],
                acc: [x.z, y.z, az],
            },
            zmp: ZmpRef {
                planned: [zmp.x, zmp.y],
                reference: [zmp_ref[k].x, zmp_ref[k].y],
                support_margin: margin,
            },
            force: ForceRef {
                reference: force_ref[k],
                planned: f_planned,
            },
            hands,
            object: obj.reference(a, hinge_angle),
            feet: Some(feet),
        });
        obj.advance(spec, a, dt);
    }
    if sign > 0.0 {
        withdraw_hands(&mut samples, tl.release_end, spec.phases.hold_s);
    }
    let warnings = zmp_warnings(spec, opts, worst)?;
    // The push's phases; the footsteps are in the feet's channels (their `support`).
    Ok(Trajectory {
        dt,
        samples,
        phases: tl.phases(false),
        gains: Gains {
            solver: "lq".into(),
            g_i: gains.g_i,
            g_x: [gains.g_x[0], gains.g_x[1], gains.g_x[2]],
            g_p: gains.g_p.clone(),
            robot_mass_kg: m,
            support_polygon: stance_polygon
                .vertices()
                .iter()
                .map(|p| [p.x, p.y])
                .collect(),
            lean_max_m: lean_max,
        },
        warnings,
    })
}

/// The object's planned displacement at each sample [m] (signed: a pull's is negative). It
/// slides under the reference force `force_ref` (Eqs. 63–65), not under the force the CoM
/// balances (a push's): that one carries the preview's millimetres of tracking error on the
/// stepping ZMP, which over a long slide stopped the object short (0.76 of 1 m).
fn object_slide(spec: &TaskSpec, tl: &Timeline, force_ref: &[f64]) -> Vec<f64> {
    let dt = spec.dt_s;
    let mut obj = ObjectState::default();
    force_ref
        .iter()
        .enumerate()
        .map(|(k, f_ref)| {
            let t = k as f64 * dt;
            let f = if t >= tl.contact { *f_ref } else { 0.0 };
            let a = obj.acceleration(spec, tl, t, f);
            let s = obj.s;
            obj.advance(spec, a, dt);
            s
        })
        .collect()
}

/// The CoM's x and y states (position, velocity, acceleration) for `steps` samples, by the
/// preview servo from `com0` [m]: Eq. (59), the x output tracks the ZMP reference plus the
/// force's lean z_h F / (m g) (`z_h` [m], `mg` [N]); y tracks the ZMP reference.
fn com_paths(
    (model, gains): (&CartTable, &PreviewGains),
    com0: Vector2<f64>,
    (zmp_ref, force_ref, (z_h, mg)): (&[Vector2<f64>], &[f64], (f64, f64)),
    steps: usize,
) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let y_x: Vec<f64> = zmp_ref
        .iter()
        .zip(force_ref)
        .map(|(p, f)| p.x + z_h * f / mg)
        .collect();
    let y_y: Vec<f64> = zmp_ref.iter().map(|p| p.y).collect();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    preview::run(
        model,
        gains,
        Vector3::new(com0.x, 0.0, 0.0),
        &y_x,
        steps,
        &mut xs,
    );
    preview::run(
        model,
        gains,
        Vector3::new(com0.y, 0.0, 0.0),
        &y_y,
        steps,
        &mut ys,
    );
    (xs, ys)
}

/// The plan's verdict on its smallest ZMP margin `worst` (when [s], margin [m]): refused
/// outside the support polygon (unless the feasibility check is off), a warning within the
/// stance's margin.
fn zmp_warnings(
    spec: &TaskSpec,
    opts: &PlanOptions,
    worst: Option<(f64, f64)>,
) -> Result<Vec<String>, PlanError> {
    let mut warnings = Vec::new();
    if let Some((t_s, margin_m)) = worst {
        if margin_m < 0.0 && opts.com_x_range_m.is_some() {
            return Err(PlanError::ZmpOutside { t_s, margin_m });
        }
        if margin_m < spec.stance.margin_m {
            warnings.push(format!(
                "the planned ZMP comes within {margin_m:.4} m of the support polygon's edge at t = {t_s:.3} s (margin wanted: {:.3} m)",
                spec.stance.margin_m
            ));
        }
    }
    Ok(warnings)
}

/// [`crate::plan::check_force_range`] at one sample of a walk: with the hands delivering a
/// fraction k of the planned force, Eq. (64) moves the ZMP by (1 − k) times the lean `lean`
/// [m] from its reference `zmp_ref` [m]; it must stay inside this sample's `polygon`.
fn check_fraction(
    polygon: &ConvexPolygon,
    zmp_ref: Vector2<f64>,
    lean: f64,
    t_s: f64,
    force_n: f64,
    z_hand_m: f64,
) -> Result<(), PlanError> {
    for k in [FORCE_FRACTION_RANGE.0, FORCE_FRACTION_RANGE.1] {
        let shift = (1.0 - k) * lean;
        let p = zmp_ref + Vector2::new(shift, 0.0);
        if polygon.signed_distance(&p) < 0.0 {
            let room = polygon.x_extent_at(zmp_ref.y).map_or(0.0, |(lo, hi)| {
                if shift > 0.0 {
                    hi - zmp_ref.x
                } else {
                    zmp_ref.x - lo
                }
            });
            return Err(PlanError::ForceSensitive {
                force_n: force_n.abs(),
                z_hand_m,
                t_s,
                lean_m: lean.abs(),
                fraction: k,
                shift_m: shift.abs(),
                direction: if shift > 0.0 { "forward" } else { "backward" },
                room_m: room.max(0.0),
                lean_ok_m: 0.0,
            });
        }
    }
    Ok(())
}

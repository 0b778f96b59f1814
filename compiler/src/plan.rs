//! From a task spec to reference trajectories (thesis §4): the force profile (Eq. 66, then
//! μ M g + M a while the object moves), the CoM by preview control against that force
//! (Eqs. 58–62), and the hands from the object's dynamics (Eqs. 63–65).
//!
//! The parts it plans with, shared with the walking push ([`crate::walk::push`]), are modules
//! of their own: the push's timeline (`timeline`), the hands' force (`force`), the object
//! (`object`), the hands ([`crate::hands`]) and the stance ([`crate::stance`]); here, the
//! CoM (by preview control or the QP), the samples, and the checks of lean and force range.

use nalgebra::{Vector2, Vector3};

use crate::balance::ConvexPolygon;
use crate::error::PlanError;
use crate::force::{balanced_force, force_reference};
use crate::hands::{HandPlan, withdraw_hands};
use crate::object::{ObjectState, object_rest};
use crate::options::Solver;
use crate::preview::{self, CartTable, PreviewGains};
use crate::profile::min_jerk;
use crate::robot::RobotDescription;
use crate::stance::stance;
use crate::task::{G, TaskSpec};
use crate::timeline::{Timeline, rest_after_cruise};
use crate::trajectory::{ComRef, ForceRef, Gains, Sample, Trajectory, ZmpRef};

use crate::options::{FORCE_FRACTION_RANGE, PlanOptions};

/// What the CoM plan is made from.
struct ComProblem<'a> {
    spec: &'a TaskSpec,
    /// The QP's times, summed over solves.
    qp_times: &'a std::cell::Cell<crate::qp::QpTimes>,
    model: &'a CartTable,
    gains: &'a PreviewGains,
    polygon: &'a ConvexPolygon,
    zmp_ref: Vector2<f64>,
    com0: Vector3<f64>,
    force_ref: &'a [f64],
    y_ref: &'a [f64],
    steps: usize,
    mass: f64,
}

/// The CoM's x state (x, ẋ, ẍ) at every sample: preview control (Eqs. 59–62) or the QP.
fn com_x(p: &ComProblem, opts: &PlanOptions) -> Result<Vec<Vector3<f64>>, PlanError> {
    let spec = p.spec;
    let (dt, z_c, z_h) = (spec.dt_s, spec.com.height_m, spec.hands.height_m);
    let (zmp_ref, com0, approach) = (p.zmp_ref, p.com0, spec.phases.approach_s);
    let mut xs = Vec::new();
    let x0 = Vector3::new(com0.x, 0.0, 0.0);
    match opts.solver {
        Solver::Lq => preview::run(p.model, p.gains, x0, p.y_ref, p.steps, &mut xs),
        Solver::Qp => {
            // Bounds on y_k = c x_k: the planned ZMP (y_k − z_hand F_ref / (m g)) inside the
            // polygon's x extent at the ZMP's lateral position, minus the margin.
            let margin = spec.stance.margin_m;
            let mut bounds = Vec::with_capacity(p.steps);
            for (k, f_ref) in p.force_ref.iter().enumerate().take(p.steps) {
                let t = k as f64 * dt;
                let (b, _, ddb) = min_jerk(t, approach);
                let zmp_y =
                    com0.y + (zmp_ref.y - com0.y) * b - z_c / G * (zmp_ref.y - com0.y) * ddb;
                let (lo, hi) = p.polygon.x_extent_at(zmp_y).ok_or(crate::qp::QpError::Infeasible {
                    status: format!("the lateral ZMP {zmp_y:.3} m is outside the support polygon at t = {t:.3} s"),
                })?;
                let shift = z_h * f_ref / (p.mass * G);
                bounds.push((lo + margin + shift, hi - margin + shift));
            }
            let mut times = p.qp_times.get();
            xs = crate::qp::solve_timed(
                &crate::qp::QpProblem {
                    model: p.model,
                    x0,
                    y_ref: &p.y_ref[..p.steps],
                    q: spec.preview.q,
                    r: spec.preview.r,
                    y_bounds: &bounds,
                    com_bounds: opts.com_x_range_m,
                },
                &mut times,
            )?
            .0;
            p.qp_times.set(times);
        }
    }
    Ok(xs)
}

/// Balancing the force must not need more lean than the legs allow.
fn check_lean(
    spec: &TaskSpec,
    opts: &PlanOptions,
    zmp_ref: Vector2<f64>,
    lean_max: f64,
    force_ref: &[f64],
) -> Result<(), PlanError> {
    let sign = spec.kind.sign();
    let Some((x_min, x_max)) = opts.com_x_range_m else {
        return Ok(());
    };
    let available = if sign > 0.0 {
        x_max - zmp_ref.x
    } else {
        zmp_ref.x - x_min
    };
    if lean_max > available {
        let f_max = force_ref.iter().fold(0.0f64, |a, f| a.max(f.abs()));
        return Err(PlanError::InfeasibleLean {
            force_n: f_max,
            z_hand_m: spec.hands.height_m,
            needed_m: lean_max,
            available_m: available,
            direction: if sign > 0.0 { "ahead" } else { "behind" },
        });
    }
    Ok(())
}

/// Every sample in contact must keep the ZMP within the support polygon when the hands
/// deliver any fraction of the planned force in
/// [`FORCE_FRACTION_RANGE`]: Eq. (64) with F k instead of F moves the ZMP by
/// (1 − k) z_hand F / (m g) from its reference.
/// `wbc check` runs it on a compiled file; `mass` is the robot's [kg].
pub fn check_force_range(
    spec: &TaskSpec,
    polygon: &ConvexPolygon,
    samples: &[Sample],
    mass: f64,
) -> Result<(), PlanError> {
    let Some(first) = samples.first() else {
        return Ok(());
    };
    let zmp_ref = Vector2::from(first.zmp.reference);
    let Some((lo, hi)) = polygon.x_extent_at(zmp_ref.y) else {
        return Ok(());
    };
    let (front, back) = (hi - zmp_ref.x, zmp_ref.x - lo);
    let z_h = spec.hands.height_m;
    let (k_lo, k_hi) = FORCE_FRACTION_RANGE;
    // The largest lean with both ends inside: (1 − k_lo) lean ≤ room ahead of the lean's
    // direction, (k_hi − 1) lean ≤ room behind it.
    // A latch (breakaway force above the sliding force) lets go at once: the force falls to
    // the sliding force while the CoM still leans for the breakaway force.
    let (f_break, f_slide) = (spec.object.breakaway_force(), spec.object.sliding_force());
    let breakaway_s = spec.phases.approach_s + spec.object.t_max_s;
    if f_break > f_slide * (1.0 + 1e-9)
        && let Some(s) = samples
            .iter()
            .filter(|s| s.t <= breakaway_s + 1e-9)
            .max_by(|a, b| a.force.planned.abs().total_cmp(&b.force.planned.abs()))
    {
        let lean = z_h * s.force.planned / (mass * G);
        let shift = (1.0 - f_slide / f_break) * lean;
        let room = if shift > 0.0 { front } else { back };
        if shift.abs() > room.max(0.0) + 1e-12 {
            return Err(PlanError::BreakawayDrop {
                t_s: s.t,
                force_n: s.force.planned.abs(),
                after_n: f_slide,
                lean_m: lean.abs(),
                shift_m: shift.abs(),
                direction: if shift > 0.0 { "forward" } else { "backward" },
                room_m: room.max(0.0),
            });
        }
    }
    for s in samples {
        let lean = z_h * s.force.planned / (mass * G);
        for k in [k_lo, k_hi] {
            let shift = (1.0 - k) * lean;
            let room = if shift > 0.0 { front } else { back };
            if shift.abs() > room.max(0.0) + 1e-12 {
                let lean_ok = if lean > 0.0 {
                    (front / (1.0 - k_lo)).min(back / (k_hi - 1.0))
                } else {
                    (back / (1.0 - k_lo)).min(front / (k_hi - 1.0))
                };
                return Err(PlanError::ForceSensitive {
                    force_n: s.force.planned.abs(),
                    z_hand_m: z_h,
                    t_s: s.t,
                    lean_m: lean.abs(),
                    fraction: k,
                    shift_m: shift.abs(),
                    direction: if shift > 0.0 { "forward" } else { "backward" },
                    room_m: room.max(0.0),
                    lean_ok_m: lean_ok.max(0.0),
                });
            }
        }
    }
    Ok(())
}

/// What the CoM's preview (or QP) plan is made from, for [`PreviewSetup::com`].
struct PreviewSetup<'a> {
    spec: &'a TaskSpec,
    robot: &'a RobotDescription,
    opts: &'a PlanOptions,
    model: &'a CartTable,
    gains: &'a PreviewGains,
    polygon: &'a ConvexPolygon,
    zmp_ref: Vector2<f64>,
    steps: usize,
    n_preview: usize,
    qp_times: std::cell::Cell<crate::qp::QpTimes>,
}

impl PreviewSetup<'_> {
    /// The force reference (with the preview's look-ahead) and the CoM's x states of the
    /// timeline `tl`.
    fn com(&self, tl: &Timeline) -> Result<(Vec<f64>, Vec<Vector3<f64>>), PlanError> {
        let (spec, dt, m) = (self.spec, self.spec.dt_s, self.robot.mass_kg);
        let z_h = spec.hands.height_m;
        let force_ref: Vec<f64> = (0..self.steps + self.n_preview)
            .map(|k| force_reference(spec, tl, k as f64 * dt))
            .collect();
        let y_ref: Vec<f64> = force_ref
            .iter()
            .map(|f| self.zmp_ref.x + z_h * f / (m * G))
            .collect();
        let xs = com_x(
            &ComProblem {
                spec,
                qp_times: &self.qp_times,
                model: self.model,
                gains: self.gains,
                polygon: self.polygon,
                zmp_ref: self.zmp_ref,
                com0: self.robot.initial_com,
                force_ref: &force_ref,
                y_ref: &y_ref,
                steps: self.steps,
                mass: m,
            },
            self.opts,
        )?;
        Ok((force_ref, xs))
    }

    /// [`Self::com`], with the timeline's cruise corrected so that the object comes to rest
    /// at the task's distance. The object moves under the force the CoM balances (Eq. 64),
    /// which lags the reference: its rest point misses the distance by the lag's share of the
    /// release slide (7 mm on push_box_10kg). One Newton step on the cruise brings it within
    /// 0.1 mm.
    fn reaching_the_distance(
        &self,
        tl: &mut Timeline,
    ) -> Result<(Vec<f64>, Vec<Vector3<f64>>), PlanError> {
        let spec = self.spec;
        let (dt, sign) = (spec.dt_s, spec.kind.sign());
        let force_of = balanced_force(self.robot.mass_kg, spec.hands.height_m);
        let planned = self.com(tl)?;
        if tl.cruise_m == spec.phases.distance_m {
            return Ok(planned);
        }
        let forces = planned.1.iter().enumerate().map(|(k, x)| {
            (k as f64 * dt >= tl.contact).then(|| force_of((self.model.c * x)[0] - self.zmp_ref.x))
        });
        let miss = object_rest(spec, tl, forces) - sign * spec.phases.distance_m;
        if miss.abs() <= 1e-4 {
            return Ok(planned);
        }
        // Newton's step, the slope d(rest)/d(cruise) from the reference's dynamics.
        let slope = (rest_after_cruise(spec, tl.cruise_m + 1e-4)
            - rest_after_cruise(spec, tl.cruise_m))
            / 1e-4;
        tl.cruise_m -= sign * miss / slope;
        self.com(tl)
    }
}

/// Plans the task. Deterministic: the same inputs give bit-identical samples.
pub fn plan(
    spec: &TaskSpec,
    robot: &RobotDescription,
    opts: &PlanOptions,
) -> Result<Trajectory, PlanError> {
    plan_timed(spec, robot, opts).map(|(t, _)| t)
}

/// [`plan`], and where the QP's time went (`wbc bench compile`; zero with the LQ solver).
pub fn plan_timed(
    spec: &TaskSpec,
    robot: &RobotDescription,
    opts: &PlanOptions,
) -> Result<(Trajectory, crate::qp::QpTimes), PlanError> {
    if spec.walk.is_some() {
        return crate::walk::push::plan(spec, robot, opts).map(|t| (t, Default::default()));
    }
    let dt = spec.dt_s;
    let m = robot.mass_kg;
    let (z_c, z_h) = (spec.com.height_m, spec.hands.height_m);
    let sign = spec.kind.sign();
    let mut tl = Timeline::new(spec);
    let steps = (tl.end / dt).round() as usize + 1;
    let (polygon, zmp_ref) = stance(spec, robot)?;

    // Preview control in x (Eqs. 59–62): y_ref = ZMP_ref + z_hand F_ref / (m g).
    let model = CartTable::new(dt, z_c, G);
    let n_preview = (spec.preview.horizon_s / dt).round() as usize;
    let gains = PreviewGains::new(&model, spec.preview.q, spec.preview.r, n_preview, dt)?;
    let preview = PreviewSetup {
        spec,
        robot,
        opts,
        model: &model,
        gains: &gains,
        polygon: &polygon,
        zmp_ref,
        steps,
        n_preview,
        qp_times: Default::default(),
    };
    let (force_ref, xs) = preview.reaching_the_distance(&mut tl)?;
    let com0 = robot.initial_com;
    let approach = spec.phases.approach_s;
    let hand_plan = HandPlan::new(spec, robot, zmp_ref);

    let mut obj = ObjectState::default();
    let mut samples = Vec::with_capacity(steps);
    let mut warnings = Vec::new();
    let mut worst_margin: Option<(f64, f64)> = None;
    let mut lean_max: f64 = 0.0;
    for (k, x) in xs.iter().enumerate() {
        let t = k as f64 * dt;
        let in_contact = t >= tl.contact;
        // CoM: x from the preview servo; y and z blend to the stance centre and the task
        // height during the approach, then hold.
        let (b, db, ddb) = min_jerk(t, approach);
        let com_y = com0.y + (zmp_ref.y - com0.y) * b;
        let com_z = com0.z + (z_c - com0.z) * b;
        let (vy, ay) = ((zmp_ref.y - com0.y) * db, (zmp_ref.y - com0.y) * ddb);
        let (vz, az) = ((z_c - com0.z) * db, (z_c - com0.z) * ddb);
        let y_out = (model.c * x)[0];
        let f_ref = force_ref[k];
        // Eq. (64): the force the CoM motion balances with the ZMP at its reference.
        let f_planned = if in_contact {
            balanced_force(m, z_h)(y_out - zmp_ref.x)
        } else {
            0.0
        };
        let zmp = Vector2::new(y_out - z_h * f_ref / (m * G), com_y - z_c / G * ay);
        let margin = polygon.signed_distance(&zmp);
        if margin < spec.stance.margin_m && worst_margin.is_none_or(|(_, w)| margin < w) {
            worst_margin = Some((t, margin));
        }
        lean_max = lean_max.max(sign * (x.x - zmp_ref.x));

        let a = obj.acceleration(spec, &tl, t, f_planned);
        let (hands, hinge_angle) = hand_plan.at(spec, &tl, t, (b, db, ddb), &obj, a);
        samples.push(Sample {
            t,
            com: ComRef {
                pos: [x.x, com_y, com_z],
                vel: [x.y, vy, vz],
                acc: [x.z, ay, az],
            },
            zmp: ZmpRef {
                planned: [zmp.x, zmp.y],
                reference: [zmp_ref.x, zmp_ref.y],
                support_margin: margin,
            },
            force: ForceRef {
                reference: f_ref,
                planned: f_planned,
            },
            hands,
            object: obj.reference(a, hinge_angle),
            feet: None,
        });
        obj.advance(spec, a, dt);
    }

    if spec.arc.is_none() && sign > 0.0 {
        withdraw_hands(&mut samples, tl.release_end, spec.phases.hold_s);
    }
    if let Some((t, w)) = worst_margin {
        warnings.push(format!(
            "the planned ZMP comes within {:.4} m of the support polygon's edge at t = {t:.3} s (margin wanted: {:.3} m){}",
            w,
            spec.stance.margin_m,
            if w < 0.0 { "; it leaves the polygon" } else { "" }
        ));
    }
    check_lean(spec, opts, zmp_ref, lean_max, &force_ref)?;
    if let Some((t_s, margin_m)) = worst_margin.filter(|(_, w)| *w < 0.0)
        && opts.com_x_range_m.is_some()
    {
        return Err(PlanError::ZmpOutside { t_s, margin_m });
    }
    if opts.com_x_range_m.is_some() && !opts.played_tolerance {
        check_force_range(spec, &polygon, &samples, m)?;
    }
    let trajectory = Trajectory {
        dt,
        samples,
        phases: tl.phases(spec.arc.is_some()),
        gains: Gains {
            solver: match opts.solver {
                Solver::Lq => "lq",
                Solver::Qp => "qp",
            }
            .to_string(),
            g_i: gains.g_i,
            g_x: [gains.g_x[0], gains.g_x[1], gains.g_x[2]],
            g_p: gains.g_p.clone(),
            robot_mass_kg: m,
            support_polygon: polygon.vertices().iter().map(|p| [p.x, p.y]).collect(),
            lean_max_m: lean_max,
        },
        warnings,
    };
    Ok((trajectory, preview.qp_times.get()))
}

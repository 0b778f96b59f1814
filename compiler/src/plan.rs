//! From a task spec to reference trajectories (thesis §4): the force profile (Eq. 66, then
//! μ M g + M a while the object moves), the CoM by preview control against that force
//! (Eqs. 58–62), and the hands from the object's dynamics (Eqs. 63–65).

use std::f64::consts::PI;

use nalgebra::{Quaternion, UnitQuaternion, Vector2, Vector3};

use crate::balance::{BalanceError, ConvexPolygon};
use crate::preview::{self, CartTable, PreviewError, PreviewGains};
use crate::profile::min_jerk;
use crate::robot::RobotDescription;
use crate::task::{ActiveHands, G, TaskSpec};
use crate::trajectory::{
    ComRef, ForceRef, Gains, HandRef, ObjectRef, Phase, Sample, Trajectory, ZmpRef,
};

/// How the CoM is planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Preview control (the thesis's method): fast, unconstrained; warns when its ZMP comes
    /// near the support polygon's edge.
    #[default]
    Lq,
    /// The same cost as a QP over the whole horizon with the ZMP kept inside the support
    /// polygon minus the margin and the CoM within the legs' reach.
    Qp,
}

/// What the caller knows beyond the spec.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanOptions {
    /// LQ preview control or the constrained QP.
    pub solver: Solver,
    /// The range of CoM x (min, max) the legs reach with the feet at the stance and the CoM
    /// at its height [m] (from the robot's kinematics and joint limits). `None`: not checked.
    pub com_x_range_m: Option<(f64, f64)>,
}

/// Why no plan was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The preview gains could not be computed.
    #[error(transparent)]
    Preview(#[from] PreviewError),
    /// The constrained QP found no plan.
    #[error(transparent)]
    Qp(#[from] crate::qp::QpError),
    /// A walk's footsteps or gait.
    #[error(transparent)]
    Walk(#[from] crate::walk::GaitError),
    /// A push with a walk.
    #[error(transparent)]
    WalkPush(#[from] crate::walk::push::WalkPushError),
    /// The stance gives no support polygon.
    #[error("stance: {0}")]
    Stance(#[from] BalanceError),
    /// Balancing the force needs the CoM farther from the ZMP than the legs allow.
    #[error(
        "infeasible lean: balancing {force_n:.1} N at the hands {z_hand_m:.2} m high needs the CoM {needed_m:.3} m {direction} of the ZMP, \
         but the robot can lean only {available_m:.3} m that way; lower the hands, raise the CoM, or widen the stance (thesis §6.4.3)"
    )]
    InfeasibleLean {
        /// The largest force to balance [N].
        force_n: f64,
        /// Hand height [m].
        z_hand_m: f64,
        /// The lean the plan needs [m].
        needed_m: f64,
        /// The lean available [m].
        available_m: f64,
        /// `ahead` or `behind`.
        direction: &'static str,
    },
    /// An object that gives way at more than its sliding force (a latch) drops the force at
    /// once while the CoM still leans for it.
    #[error(
        "at t = {t_s:.3} s the object gives way: the hands' force falls from {force_n:.1} N to {after_n:.1} N at once while the CoM \
         still leans {lean_m:.3} m for it, and the ZMP jumps {shift_m:.3} m {direction}, past the feet's edge {room_m:.3} m away; \
         lower the breakaway force or the hands"
    )]
    BreakawayDrop {
        /// When [s].
        t_s: f64,
        /// The planned force at the breakaway [N].
        force_n: f64,
        /// The force right after it (the sliding force) [N].
        after_n: f64,
        /// The lean for the force then [m].
        lean_m: f64,
        /// The ZMP's jump [m].
        shift_m: f64,
        /// `forward` or `backward`.
        direction: &'static str,
        /// The room the feet give that way [m].
        room_m: f64,
    },
    /// The plan's own ZMP leaves the support polygon (preview control is unconstrained).
    #[error(
        "the planned ZMP leaves the support polygon by {depth_m:.3} m at t = {t_s:.3} s: the plan itself tips the robot over; \
         give the approach or the force ramp more time, or compile with --solver qp (which keeps the ZMP inside)",
        depth_m = -margin_m
    )]
    ZmpOutside {
        /// When it is deepest outside [s].
        t_s: f64,
        /// Its signed margin then (< 0) [m].
        margin_m: f64,
    },
    /// With the hands delivering a fraction of the planned force within
    /// [`FORCE_FRACTION_RANGE`], the ZMP would leave the support polygon.
    #[error(
        "the plan balances {force_n:.1} N at the hands {z_hand_m:.2} m high at t = {t_s:.3} s by leaning the CoM {lean_m:.3} m; \
         if the hands deliver {percent:.0} % of it (the player delivers {low:.0}–{high:.0} % of the planned force, measured), \
         the ZMP moves {shift_m:.3} m {direction}, past the feet's edge {room_m:.3} m away; \
         lower the force or the hands (a lean of {lean_ok_m:.3} m is safe)",
        percent = fraction * 100.0, low = FORCE_FRACTION_RANGE.0 * 100.0, high = FORCE_FRACTION_RANGE.1 * 100.0
    )]
    ForceSensitive {
        /// The planned force then [N].
        force_n: f64,
        /// Hand height [m].
        z_hand_m: f64,
        /// When [s].
        t_s: f64,
        /// The CoM lean that balances it, z_hand F / (m g) [m].
        lean_m: f64,
        /// The fraction of the force delivered [1].
        fraction: f64,
        /// How far the ZMP moves [m].
        shift_m: f64,
        /// `forward` or `backward`.
        direction: &'static str,
        /// The room from the ZMP reference to the polygon's edge [m].
        room_m: f64,
        /// The largest lean that keeps the ZMP inside at both ends of the range [m].
        lean_ok_m: f64,
    },
}

/// The fraction of the planned force that the player's hands may deliver, (low, high) [1]:
/// the plan must keep the ZMP inside the support polygon for any force in this range. High:
/// a box 1.5 times heavier than planned (thesis §6.3.2). Low: during the preload's ramp the
/// wrists of HRP-4 in MuJoCo read 15–60 % of the plan while the contact chatters (issue 15).
/// 0.4 is calibrated, not derived: it caps the lean z_hand F / (m g) at 0.183 m with HRP-4's
/// feet, about the largest for which no seeded random push task stood on a toe for seconds,
/// and it keeps the bundled push_box_20kg (0.182 m), which plays against 10–30 kg and a fixed
/// box (`docs/results/contract.md`).
pub const FORCE_FRACTION_RANGE: (f64, f64) = (0.4, 1.5);

/// The planned object acceleration along its direction of motion during the move: a smooth
/// speed-up over the first quarter, then constant speed, covering `cruise_m` in `duration`
/// [m/s²]. (The object slows down and stops by friction when the force is released.)
fn move_acceleration(t: f64, duration: f64, cruise_m: f64) -> f64 {
    let ta = 0.25 * duration;
    let v_cruise = cruise_m / (duration - ta / 2.0);
    if (0.0..ta).contains(&t) {
        v_cruise / ta * (1.0 - (2.0 * PI * t / ta).cos())
    } else {
        0.0
    }
}

/// How far an object sliding at `v0` [m/s] at the move's end goes on [m] while the release
/// ramps the force μ M g cos(π t / (2 t_release)) down (Eq. 63 with a = (F − μ M g) / M),
/// then slides free until friction stops it.
fn release_slide(spec: &TaskSpec, v0: f64) -> f64 {
    const STEPS: usize = 4000;
    let (mu_g, t_r) = (spec.object.friction * G, spec.phases.release_s);
    let h = t_r / STEPS as f64;
    let (mut s, mut v) = (0.0, v0);
    for k in 0..STEPS {
        if v <= 0.0 {
            return s;
        }
        // Midpoint rule on the release's deceleration μ g (1 − cos).
        let a = mu_g * ((PI / (2.0 * t_r) * (k as f64 + 0.5) * h).cos() - 1.0);
        let v1 = (v + a * h).max(0.0);
        s += 0.5 * (v + v1) * h;
        v = v1;
    }
    s + v * v / (2.0 * mu_g)
}

/// Where the object comes to rest [m] when the move covers `cruise_m` [m] under the reference
/// force.
fn rest_after_cruise(spec: &TaskSpec, cruise_m: f64) -> f64 {
    let move_s = spec.phases.move_s;
    cruise_m + release_slide(spec, cruise_m / (move_s - 0.125 * move_s))
}

/// The distance the move covers [m] so that the object comes to rest at `phases.distance_m`
/// after the release's slide (solved by bisection; the slide grows with the cruise speed). A
/// frictionless object is held at the distance instead and cruises all of it; so does a door
/// (its straight part ends at the unlatching).
fn cruise_distance(spec: &TaskSpec) -> f64 {
    let d = spec.phases.distance_m;
    if spec.object.friction <= 0.0 || spec.arc.is_some() {
        return d;
    }
    let (mut lo, mut hi) = (0.0, d);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rest_after_cruise(spec, mid) > d {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

/// The phase boundaries [s].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Timeline {
    pub(crate) contact: f64,
    pub(crate) breakaway: f64,
    pub(crate) move_end: f64,
    pub(crate) arc_end: f64,
    pub(crate) release_end: f64,
    pub(crate) end: f64,
    /// The distance the move covers, [`cruise_distance`] [m].
    pub(crate) cruise_m: f64,
}

impl Timeline {
    pub(crate) fn new(spec: &TaskSpec) -> Self {
        let p = &spec.phases;
        let contact = p.approach_s;
        let breakaway = contact + spec.object.t_max_s;
        let move_end = breakaway + p.move_s;
        let arc_end = move_end + spec.arc.as_ref().map_or(0.0, |a| a.duration_s);
        let release_end = arc_end + p.release_s;
        Self {
            contact,
            breakaway,
            move_end,
            arc_end,
            release_end,
            end: release_end + p.hold_s,
            cruise_m: cruise_distance(spec),
        }
    }

    pub(crate) fn phases(&self, arc: bool) -> Vec<Phase> {
        let mut v = vec![
            ("approach", 0.0, self.contact),
            ("preload", self.contact, self.breakaway),
            ("move", self.breakaway, self.move_end),
        ];
        if arc {
            v.push(("arc", self.move_end, self.arc_end));
        }
        v.push(("release", self.arc_end, self.release_end));
        if self.end > self.release_end {
            v.push(("hold", self.release_end, self.end));
        }
        v.into_iter()
            .map(|(n, s, e)| Phase {
                name: n.to_string(),
                start: s,
                end: e,
            })
            .collect()
    }
}

/// The force reference on the object along x at time `t` [N].
pub(crate) fn force_reference(spec: &TaskSpec, tl: &Timeline, t: f64) -> f64 {
    let o = &spec.object;
    let sign = spec.kind.sign();
    let sliding = o.sliding_force();
    if t < tl.contact {
        0.0
    } else if t < tl.breakaway {
        // Eq. (66): F_max sin(π t / (2 t_max)), the ramp until the object gives way.
        sign * o.breakaway_force() * (PI / (2.0 * o.t_max_s) * (t - tl.contact)).sin()
    } else if t < tl.move_end {
        // Eq. (63): μ M g + M a, a the planned acceleration.
        let a = move_acceleration(t - tl.breakaway, spec.phases.move_s, tl.cruise_m);
        sign * (sliding + o.mass_kg * a)
    } else if t < tl.arc_end {
        0.0 // the door swings freely once unlatched
    } else if t < tl.release_end {
        let f_end = if spec.arc.is_some() {
            0.0
        } else {
            sign * sliding
        };
        f_end * (PI / (2.0 * spec.phases.release_s) * (t - tl.arc_end)).cos()
    } else {
        0.0
    }
}

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn quat_arr(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// The sole frame origins (x, y) of the stance: the spec's, else the initial posture's [m].
pub fn stance_feet(spec: &TaskSpec, robot: &RobotDescription) -> [Vector2<f64>; 2] {
    [
        spec.stance
            .right_m
            .map_or(robot.initial_feet[0], Vector2::from),
        spec.stance
            .left_m
            .map_or(robot.initial_feet[1], Vector2::from),
    ]
}

/// The support polygon and the ZMP reference of the stance [m].
pub(crate) fn stance(
    spec: &TaskSpec,
    robot: &RobotDescription,
) -> Result<(ConvexPolygon, Vector2<f64>), PlanError> {
    let feet = stance_feet(spec, robot);
    let mut corners = [Vector2::zeros(); 8];
    for (i, (f, sole)) in feet.iter().zip(&robot.soles).enumerate() {
        corners[4 * i..4 * i + 4].copy_from_slice(&sole.corners(f));
    }
    let polygon = ConvexPolygon::hull_of(&corners)?;
    let centre = (feet[0] + robot.soles[0].centre + feet[1] + robot.soles[1].centre) / 2.0;
    Ok((polygon, spec.stance.zmp_m.map_or(centre, Vector2::from)))
}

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

/// The hands' plan: where they touch the object, and how they are turned.
pub(crate) struct HandPlan {
    active: [bool; 2],
    contact_points: [Vector3<f64>; 2],
    initial: [crate::robot::HandPose; 2],
    start: [UnitQuaternion<f64>; 2],
    contact: [UnitQuaternion<f64>; 2],
}

/// The object's planned state along x: displacement [m], speed [m/s], whether it slides,
/// whether the hands hold it at the planned distance.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ObjectState {
    pub(crate) s: f64,
    pub(crate) v: f64,
    pub(crate) moving: bool,
    held: bool,
}

impl HandPlan {
    pub(crate) fn new(spec: &TaskSpec, robot: &RobotDescription, zmp_ref: Vector2<f64>) -> Self {
        let active = match spec.hands.active {
            ActiveHands::Both => [true, true],
            ActiveHands::Right => [true, false],
            ActiveHands::Left => [false, true],
        };
        let contact_points = [-1.0, 1.0].map(|side: f64| {
            Vector3::new(
                spec.hands.contact_x_m,
                zmp_ref.y + side * spec.hands.half_width_m,
                spec.hands.height_m,
            )
        });
        // Hand orientations: from the initial posture, turned about the world y axis by
        // `hands.pitch_rad` at the contact (the default −π/2 points the fingers forward).
        let start = robot.initial_hands.map(|h| {
            UnitQuaternion::from_quaternion(Quaternion::new(
                h.quat[0], h.quat[1], h.quat[2], h.quat[3],
            ))
        });
        let pitch = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), spec.hands.pitch_rad);
        Self {
            active,
            contact_points,
            initial: robot.initial_hands,
            start,
            contact: start.map(|q| pitch * q),
        }
    }

    /// The hands at time `t` [s]: blended (`blend` = s, ds/dt, d²s/dt² of the approach) to
    /// the contact points, then moving with the object (acceleration `a` [m/s²]) or on the
    /// door's arc. Also the hinge angle [rad].
    pub(crate) fn at(
        &self,
        spec: &TaskSpec,
        tl: &Timeline,
        t: f64,
        blend: (f64, f64, f64),
        obj: &ObjectState,
        a: f64,
    ) -> ([HandRef; 2], f64) {
        let (b, db, ddb) = blend;
        let in_contact = t >= tl.contact;
        let mut hands = [HandRef {
            pos: [0.0; 3],
            quat: [1.0, 0.0, 0.0, 0.0],
            vel: [0.0; 3],
            acc: [0.0; 3],
            active: false,
            contact: false,
        }; 2];
        let mut hinge_angle = 0.0;
        for (i, h) in hands.iter_mut().enumerate() {
            let init = self.initial[i];
            h.quat = init.quat;
            h.active = self.active[i];
            if !self.active[i] {
                h.pos = arr3(&init.pos);
                continue;
            }
            let p_c = self.contact_points[i];
            if !in_contact {
                let d = p_c - init.pos;
                h.pos = arr3(&(init.pos + d * b));
                h.vel = arr3(&(d * db));
                h.acc = arr3(&(d * ddb));
                h.quat = quat_arr(&self.start[i].slerp(&self.contact[i], b));
                continue;
            }
            h.quat = quat_arr(&self.contact[i]);
            h.contact = true;
            let straight = p_c + Vector3::new(obj.s, 0.0, 0.0);
            match spec.arc.as_ref().filter(|_| t >= tl.move_end) {
                Some(arc) => {
                    let (phi_s, dphi, ddphi) = min_jerk(t - tl.move_end, arc.duration_s);
                    let phi = arc.angle_rad * phi_s;
                    let (w, alpha) = (arc.angle_rad * dphi, arc.angle_rad * ddphi);
                    let hinge = Vector3::new(arc.hinge_m[0], arc.hinge_m[1], straight.z);
                    let r0 = straight - hinge;
                    let (sn, cs) = phi.sin_cos();
                    let r = Vector3::new(cs * r0.x - sn * r0.y, sn * r0.x + cs * r0.y, 0.0);
                    let tangent = Vector3::new(-r.y, r.x, 0.0);
                    h.pos = arr3(&(hinge + r));
                    h.vel = arr3(&(tangent * w));
                    h.acc = arr3(&(tangent * alpha - r * (w * w)));
                    // The hand turns with the door.
                    h.quat = quat_arr(
                        &(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi)
                            * self.contact[i]),
                    );
                    hinge_angle = phi;
                }
                None => {
                    h.pos = arr3(&straight);
                    h.vel = [obj.v, 0.0, 0.0];
                    h.acc = [a, 0.0, 0.0];
                }
            }
        }
        (hands, hinge_angle)
    }
}

impl ObjectState {
    /// The `/object` message of this state, at acceleration `a` [m/s²] and `hinge_angle`
    /// [rad] along a door's arc.
    pub(crate) fn reference(&self, a: f64, hinge_angle: f64) -> ObjectRef {
        ObjectRef {
            displacement: self.s,
            velocity: self.v,
            acceleration: a,
            moving: self.moving,
            hinge_angle,
        }
    }

    /// The object's acceleration at `t` [s] under the planned hand force `f_planned` [N]
    /// (Eqs. 63–65), Coulomb friction with static = dynamic μ: at rest until the planned force
    /// reaches F_max, then a = (F − μ M g sgn v) / M until it stops again.
    pub(crate) fn acceleration(
        &mut self,
        spec: &TaskSpec,
        tl: &Timeline,
        t: f64,
        f_planned: f64,
    ) -> f64 {
        let o = &spec.object;
        let sign = spec.kind.sign();
        let in_contact = t >= tl.contact;
        let in_straight = in_contact && t < tl.move_end.max(tl.breakaway);
        let mut a = 0.0;
        if in_contact && t < tl.release_end {
            if !self.moving
                && !self.held
                && sign * f_planned >= o.breakaway_force() * (1.0 - 1e-12)
                && in_straight
            {
                self.moving = true;
            }
            if self.moving {
                a = (f_planned - sign * o.sliding_force()) / o.mass_kg; // Eq. (65)
            }
        } else if self.moving {
            // Released, it slides on until friction stops it.
            a = -sign * o.sliding_force() / o.mass_kg;
        }
        a
    }

    /// One period of `dt` [s] at acceleration `a` [m/s²].
    pub(crate) fn advance(&mut self, spec: &TaskSpec, a: f64, dt: f64) {
        let sign = spec.kind.sign();
        if self.moving && sign * (self.v + a * dt) <= 0.0 && sign * a < 0.0 {
            // Friction stops it within this period: it comes to rest where v reaches 0.
            self.s += -self.v * self.v / (2.0 * a);
            self.v = 0.0;
            self.moving = false;
        } else {
            self.s += self.v * dt + 0.5 * a * dt * dt;
            self.v += a * dt;
        }
        if self.moving && spec.object.friction == 0.0 && sign * self.s >= spec.phases.distance_m {
            // The hands hold a frictionless object (a door the latch let go) at the planned
            // distance: nothing else would stop it. Objects with friction stop by themselves.
            self.s = sign * spec.phases.distance_m;
            self.v = 0.0;
            self.moving = false;
            self.held = true;
        }
    }
}

/// Where the object comes to rest [m] under the planned force at each sample (`None` before
/// the contact), with the same dynamics as the plan's object.
fn object_rest(spec: &TaskSpec, tl: &Timeline, forces: impl Iterator<Item = Option<f64>>) -> f64 {
    let mut obj = ObjectState::default();
    for (k, f) in forces.enumerate() {
        let a = obj.acceleration(spec, tl, k as f64 * spec.dt_s, f.unwrap_or(0.0));
        obj.advance(spec, a, spec.dt_s);
    }
    obj.s
}

/// How far the hands back off the object's face after the release [m].
pub const WITHDRAW_M: f64 = 0.02;
/// How long they take for it, at most [s].
pub const WITHDRAW_S: f64 = 0.3;

/// The hold phase of a push: the released hands leave the object's face and go back with the
/// torso (their x follows the CoM's return from the release's end, plus [`WITHDRAW_M`] in
/// [`WITHDRAW_S`]), so that the arms stay in reach while the CoM returns over the feet; left
/// on the face, they stretch out of reach by up to 0.07 m (measured on random push tasks).
pub(crate) fn withdraw_hands(samples: &mut [Sample], release_end: f64, hold_s: f64) {
    let Some(k0) = samples.iter().position(|s| s.t > release_end + 1e-9) else {
        return;
    };
    let com0 = samples[k0 - 1].com.pos[0];
    let hands0 = samples[k0 - 1].hands.map(|h| h.pos[0]);
    let duration = WITHDRAW_S.min(hold_s);
    for s in &mut samples[k0..] {
        let (b, db, ddb) = min_jerk(s.t - release_end, duration);
        let (dx, v, a) = (s.com.pos[0] - com0, s.com.vel[0], s.com.acc[0]);
        for (h, x0) in s.hands.iter_mut().zip(hands0) {
            if !(h.active && h.contact) {
                continue;
            }
            h.contact = false;
            h.pos[0] = x0 + dx - WITHDRAW_M * b;
            h.vel[0] = v - WITHDRAW_M * db;
            h.acc[0] = a - WITHDRAW_M * ddb;
        }
    }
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

/// Eq. (64): the hand force a CoM output y − ZMP_ref [m] balances, for a robot of `mass` [kg]
/// with the hands `z_hand` [m] high [N].
pub(crate) fn balanced_force(mass: f64, z_hand: f64) -> impl Fn(f64) -> f64 {
    move |dy| mass * G / z_hand * dy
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
    if opts.com_x_range_m.is_some() {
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

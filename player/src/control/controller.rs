//! One control cycle of `wbc play`: the compiled references of this period → hand commands
//! (acceleration control, Eq. 70) → the thesis's RMC with closed-form IK → joint targets.
//!
//! The controller keeps its own reference configuration (base pose and joint angles, as a
//! position-controlled humanoid does) and reads only the joint encoders: the measured hand
//! positions of Eq. (70) come from the forward kinematics of the encoder angles.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_compiler::task::{ActiveHands, TaskKind, TaskSpec};
use wbc_compiler::trajectory::{FootRef, HandRef, Sample};

use super::capture::{Adjustment, Landing, StepAdjust, StepGains};
use super::estimator::Footholds;
use super::hand::{self, AxisCommand, HandLimits};
use super::stabilizer::{Stabilizer, StabilizerGains, SwingFeedback, SwingGains};
use crate::rmc::{MomentumTarget, RmcModel, StepReport, Targets, analytic, ik_only};
use wbc_model::ik::{IkError, Pose};
use wbc_model::kinematics::{KinematicsData, forward_kinematics, frames_and_com, site_pose};
use wbc_model::{RobotModel, RobotState};

/// Settings of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerOptions {
    /// Apply the hand-speed limit of Eq. (70).
    pub speed_limit: bool,
    /// Control the working hands by acceleration (thesis §5.1); off: they follow the
    /// references' positions (the probe, which computes its own hand positions).
    pub hand_acceleration_control: bool,
    /// Where the acceleration control takes its velocity from.
    pub hand_velocity: HandVelocity,
    /// Integral gain of the force lead's correction [m/(N s)]: the lead grows while a hand
    /// delivers less than its share of the planned force and shrinks while it delivers more
    /// (the servo stiffness alone underestimates the compliance between command and contact:
    /// the body and the contact give too). 0: the lead from the servo stiffness alone.
    pub force_gain: f64,
    /// CoM feedback gain K_p of Eqs. (67)–(68) [1/s].
    pub com_gain: f64,
    /// Exert the planned hand force by leading the hand command into the object by
    /// F / K_hand, K_hand the hand's servo stiffness (see [`Controller::set_hand_compliance`]).
    /// A position-controlled arm pushes only as hard as its command is ahead of the contact.
    pub force_lead: bool,
    /// How the whole body follows the references.
    pub method: Method,
    /// Options of the RMC.
    pub rmc: analytic::Options,
    /// Balance feedback from the measured CoM and ZMP ([`Stabilizer`]); `None`: the plan's
    /// CoM open loop (the thesis's pushes).
    pub stabilizer: Option<StabilizerGains>,
    /// Swing feet corrected by leg odometry ([`SwingFeedback`]); `None`: placed by the joint
    /// angles alone.
    pub swing_feedback: Option<SwingGains>,
    /// Capture-point stepping ([`StepAdjust`]) for a walk whose landings the controller is
    /// given ([`Controller::set_landings`]); `None`: the footsteps as planned.
    pub step_adjust: Option<StepGains>,
}

/// How the whole body follows the references each cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The thesis's RMC with closed-form IK ([`analytic`]): the momentum solve moves the base
    /// and the free joints.
    #[default]
    Rmc,
    /// Inverse kinematics only ([`ik_only`], the thesis's comparison of Fig. 11b): the base
    /// moves as the CoM should, the limbs by IK, nothing answers the momentum.
    IkOnly,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        Self {
            speed_limit: true,
            hand_acceleration_control: true,
            hand_velocity: HandVelocity::default(),
            force_gain: FORCE_GAIN,
            com_gain: 20.0,
            force_lead: true,
            method: Method::Rmc,
            // The free joints (chest, neck) take most of the angular momentum: with the base's
            // rotation weighted 1, a limb at a joint limit feeds the base's rotation back into
            // itself and the solve diverges (measured with pull_fridge_door).
            rmc: analytic::Options {
                base_rotation_weight: 0.1,
                ..analytic::Options::default()
            },
            stabilizer: None,
            swing_feedback: None,
            step_adjust: None,
        }
    }
}

impl ControllerOptions {
    /// These options with the walking feedback on: the [`Stabilizer`] with
    /// [`super::stabilizer::WALK_GAINS`], the [`SwingFeedback`] with
    /// [`super::stabilizer::SWING_GAINS`] and the force lead's correction at
    /// [`WALK_FORCE_GAIN`].
    pub fn walking(self) -> Self {
        Self {
            stabilizer: Some(super::stabilizer::WALK_GAINS),
            swing_feedback: Some(super::stabilizer::SWING_GAINS),
            step_adjust: Some(super::capture::STEP_GAINS),
            force_gain: WALK_FORCE_GAIN,
            ..self
        }
    }
}

/// The velocity the hands' acceleration control integrates from (thesis §5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HandVelocity {
    /// Its own commanded velocity, open loop.
    #[default]
    Commanded,
    /// The hand's measured velocity, from the difference of consecutive hand positions by leg
    /// odometry (the thesis: "calculated from the difference between two time-sequential hand
    /// positions"); the command starts from the measured position each cycle.
    Measured,
}

/// What one cycle commanded and measured, for the log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CycleReport {
    /// The RMC's report.
    pub rmc: StepReport,
    /// Commanded hand positions (right, left) [m].
    pub hand_cmd: [Vector3<f64>; 2],
    /// Hand positions from the encoders' forward kinematics [m].
    pub hand_measured: [Vector3<f64>; 2],
    /// Push-axis command: velocity [m/s], acceleration [m/s²], limited by Eq. (70).
    pub hand_axis: [AxisCommand; 2],
    /// How far the hands working on the object are short of their goal x_hand^ref by the
    /// limiter's measurement (Eq. 70), the larger of the two [m]; `None` with the limiter off
    /// or no hand pushing or pulling along x.
    pub goal_shortfall_m: Option<f64>,
    /// The controller's CoM (of its reference configuration) [m].
    pub com: Vector3<f64>,
    /// The CoM of the encoder configuration on the controller's base [m].
    pub com_measured: Vector3<f64>,
    /// The soles' targets (right, left) [m].
    pub feet: [Vector3<f64>; 2],
    /// Which feet the references have on the floor.
    pub support: [bool; 2],
    /// The reference configuration's base attitude after the cycle.
    pub base_rot: Matrix3<f64>,
    /// The commanded configuration's base position [m].
    pub base_pos: Vector3<f64>,
    /// The stabilizer's offset of the commanded CoM from the plan's (x, y) [m] (zero without
    /// it).
    pub com_offset: [f64; 2],
}

/// The encoders' kinematics ([`Controller::measure`]) [m].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured {
    /// Hands (right, left) on the controller's base.
    pub hands: [Vector3<f64>; 2],
    /// CoM on the controller's base.
    pub com: Vector3<f64>,
    /// Hands by leg odometry: the encoders' kinematics placed so that the soles are where they
    /// stand ([`Footholds`]), averaged over the feet on the floor. Unlike `hands`, this does not take the
    /// controller's base as the robot's: it sees the legs' servo deflections too.
    pub hands_from_feet: [Vector3<f64>; 2],
    /// CoM by the same leg odometry.
    pub com_from_feet: Vector3<f64>,
    /// The soles (right, left) by the same leg odometry: a swing foot relative to the
    /// support foot.
    pub feet_from_feet: [Vector3<f64>; 2],
}

/// Why a cycle failed.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The RMC refused the cycle (its result was not finite).
    #[error("RMC at t = {t_s:.3} s: {source}")]
    Rmc {
        /// Trajectory time [s].
        t_s: f64,
        /// The cause.
        source: IkError,
    },
    /// A setup problem: model, task or limbs.
    #[error("{0}")]
    Setup(String),
}

/// The controller for one played plan.
pub struct Controller {
    model: RobotModel,
    rmc: RmcModel,
    work: analytic::Workspace,
    opts: ControllerOptions,
    /// The reference configuration, sent to the servos.
    state: RobotState,
    measured: RobotState,
    kin: KinematicsData,
    /// The soles' targets: where they were put, or the plan's (a kick).
    feet: [Pose; 2],
    /// Which feet stand on the floor (the leg odometry's anchors).
    support: [bool; 2],
    /// Where they stand in the world.
    footholds: Footholds,
    /// The plan has turned the feet: the base's heading follows them ([`super::heading`]).
    turning: bool,
    sole_sites: [usize; 2],
    base_rot_estimate: Option<Matrix3<f64>>,
    hand_sites: [usize; 2],
    active: [bool; 2],
    limits: [HandLimits; 2],
    axis: [AxisCommand; 2],
    z_base_ref: f64,
    mass: f64,
    /// Hand compliance along x, 1 / K_hand [m/N] (right, left).
    compliance: [f64; 2],
    /// Per hand: how far its command was from the compiled position when it let go of the
    /// object [m]; its free motion afterwards keeps that offset (no jump back to the plan).
    release_offset: [f64; 2],
    /// Per hand: the last odometry x [m] and the filtered measured velocity [m/s]
    /// ([`HandVelocity::Measured`]).
    hand_odometry: [Option<(f64, f64)>; 2],
    /// Per hand: what its wrist sensor read over the last period along x [N].
    wrist_force: [f64; 2],
    /// Per hand: the force lead's integral correction [m].
    lead_correction: [f64; 2],
    /// Per arm: its target was out of reach in the last cycle (its force deficit is then not
    /// the lead's to correct).
    arm_out_of_reach: [bool; 2],
    /// The last cycle's joint angles (the IK-only step's buffer).
    q0: Vec<f64>,
    /// Whether the RMC workspace's kinematics are those of the reference configuration (the
    /// analytic step ends with them): the next cycle then need not compute them again.
    work_kin_current: bool,
    /// Balance feedback, when on.
    stabilizer: Option<Stabilizer>,
    /// Swing feet feedback, when on.
    swing: Option<SwingFeedback>,
    /// Capture-point stepping, once the walk's landings are known.
    step_adjust: Option<StepAdjust>,
    /// The ZMP the foot sensors measured at the period's start [m].
    zmp_measured: Option<nalgebra::Vector2<f64>>,
}

/// The force lead's correction gain [m/(N s)] (`ControllerOptions::force_gain`): on
/// push_box_10kg and push_box_20kg it brings the delivered force from 0.87× and 0.78× of the
/// plan to 0.97× and 0.96× (0.002: 0.95×, 0.94×; 0.02 oscillates, 6.6 N of chatter).
pub const FORCE_GAIN: f64 = 0.005;

/// The force lead's correction gain while walking [m/(N s)]: every landing jolts the body
/// the hands hang from, and the box's force with it; twice [`FORCE_GAIN`] takes the chatter
/// of push_walk_10kg from 1.1 N to 0.8 N and lets push_walk_20kg stand (at 0.005 it falls
/// sideways in the walk; 0 and 0.02 fall too).
pub const WALK_FORCE_GAIN: f64 = 0.01;

/// The largest correction of the force lead [m].
const LEAD_CORRECTION_MAX_M: f64 = 0.01;

/// The time constant of the measured hand velocity's low-pass [s].
const HAND_VELOCITY_TAU_S: f64 = 0.02;

/// A planned foot's pose.
pub fn foot_pose(f: &FootRef) -> Pose {
    quat_pose(f.pos, f.quat)
}

fn quat_pose(pos: [f64; 3], quat: [f64; 4]) -> Pose {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        quat[0], quat[1], quat[2], quat[3],
    ));
    Pose {
        pos: Vector3::from(pos),
        rot: *q.to_rotation_matrix().matrix(),
    }
}

fn pose_of(h: &HandRef) -> Pose {
    quat_pose(h.pos, h.quat)
}

impl Controller {
    /// A controller for the plan of `spec`, starting from `start` (the reference
    /// configuration at t = 0; the feet are held where it puts them). `hand_goal_x` is
    /// x_hand^ref of Eq. (70) as compiled (`None`: the contact point plus the distance).
    pub fn new(
        model: RobotModel,
        spec: &TaskSpec,
        start: RobotState,
        hand_goal_x: Option<f64>,
        opts: ControllerOptions,
    ) -> Result<Self, ControlError> {
        let active = match spec.hands.active {
            ActiveHands::Both => [true, true],
            ActiveHands::Right => [true, false],
            ActiveHands::Left => [false, true],
        };
        let direction = match spec.kind {
            TaskKind::Push => 1.0,
            TaskKind::Pull => -1.0,
        };
        let x_goal =
            hand_goal_x.unwrap_or(spec.hands.contact_x_m + direction * spec.phases.distance_m);
        let limit = HandLimits {
            x_goal,
            direction,
            horizon_s: opts.speed_limit.then_some(spec.limiter_horizon_s()),
        };
        Self::build(model, start, (active, limit), true, opts)
    }

    /// A controller for a kick (thesis §6.1): the feet follow the plan's, the arms are free
    /// joints of the momentum solve (θ̇_free = [arms; chest; neck]), no hand works.
    pub fn for_kick(
        model: RobotModel,
        start: RobotState,
        opts: ControllerOptions,
    ) -> Result<Self, ControlError> {
        let idle = HandLimits {
            x_goal: 0.0,
            direction: 1.0,
            horizon_s: None,
        };
        Self::build(model, start, ([false, false], idle), false, opts)
    }

    /// `hands`: which hands work on the object and their limits; `arms_ik`: the arms are IK
    /// joints (hand targets) or free.
    fn build(
        model: RobotModel,
        start: RobotState,
        (active, limit): ([bool; 2], HandLimits),
        arms_ik: bool,
        opts: ControllerOptions,
    ) -> Result<Self, ControlError> {
        let rmc = RmcModel::new(&model, arms_ik).map_err(|e| ControlError::Setup(e.to_string()))?;
        let work = analytic::Workspace::new(&model, &rmc);
        let mut kin = KinematicsData::new(&model);
        forward_kinematics(&model, &start, &mut kin);
        let site = |n: &str| {
            model
                .site_id(n)
                .ok_or_else(|| ControlError::Setup(format!("the model has no site '{n}'")))
        };
        let pose = |s: usize| {
            let (pos, rot) = site_pose(&model, &kin, s);
            Pose { pos, rot }
        };
        let sole_sites = [site("r_sole")?, site("l_sole")?];
        let feet = sole_sites.map(pose);
        let hand_sites = [site("r_hand")?, site("l_hand")?];
        let z_base_ref = start.base_pos.z;
        let mass = model.mass;
        Ok(Self {
            measured: start.clone(),
            q0: start.q.clone(),
            state: start,
            rmc,
            work,
            opts,
            kin,
            feet,
            footholds: Footholds::new(feet),
            turning: false,
            support: [true, true],
            sole_sites,
            base_rot_estimate: None,
            hand_sites,
            active,
            limits: [limit; 2],
            axis: [AxisCommand::default(); 2],
            z_base_ref,
            mass,
            compliance: [0.0; 2],
            release_offset: [0.0; 2],
            hand_odometry: [None; 2],
            wrist_force: [0.0; 2],
            lead_correction: [0.0; 2],
            arm_out_of_reach: [false; 2],
            work_kin_current: false,
            stabilizer: opts.stabilizer.map(Stabilizer::new),
            swing: opts.swing_feedback.map(SwingFeedback::new),
            step_adjust: None,
            zmp_measured: None,
            model,
        })
    }

    /// The hands' compliance along x [m/N], 1 / K_hand: from the arm servos' stiffness
    /// (robot facts) at the contact posture. The force lead is F_planned / (n_hands K_hand).
    pub fn set_hand_compliance(&mut self, compliance: [f64; 2]) {
        self.compliance = compliance.map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 });
    }

    /// What the wrist sensors read over the last period along x, per hand (right, left) [N],
    /// for the force lead's correction ([`ControllerOptions::force_gain`]).
    pub fn set_wrist_forces(&mut self, f: [f64; 2]) {
        self.wrist_force = f.map(|x| if x.is_finite() { x } else { 0.0 });
    }

    /// The walk's `landings` and its CoM height `z_c` [m], for capture-point stepping
    /// ([`ControllerOptions::step_adjust`]; without it, nothing changes).
    pub fn set_landings(&mut self, landings: Vec<Landing>, z_c: f64) {
        self.step_adjust = self
            .opts
            .step_adjust
            .map(|g| StepAdjust::new(g, z_c, landings));
    }

    /// The capture-point stepping's largest move of a landing so far [m] and the number of
    /// landings moved (`None`: no stepping).
    pub fn landings_moved(&self) -> Option<(f64, usize)> {
        self.step_adjust.as_ref().map(StepAdjust::moved)
    }

    /// The ZMP the foot force sensors measure now [m] (`None`: the feet carry too little), for
    /// the stabilizer ([`ControllerOptions::stabilizer`]).
    pub fn set_zmp_measurement(&mut self, zmp: Option<nalgebra::Vector2<f64>>) {
        self.zmp_measured = zmp.filter(|p| p.iter().all(|x| x.is_finite()));
    }

    /// The base's attitude as the robot estimates it (IMU), for the leg odometry of
    /// [`Controller::measure`]; `None`: the soles are taken as flat.
    pub fn set_base_rotation_estimate(&mut self, r: Option<Matrix3<f64>>) {
        self.base_rot_estimate = r.filter(|m| m.iter().all(|x| x.is_finite()));
    }

    /// What the encoders `encoders` [rad] say, without a control step: the hands and the CoM
    /// on the controller's base, and by leg odometry (see [`Measured::hands_from_feet`]).
    pub fn measure(&mut self, encoders: &[f64]) -> Measured {
        // Encoder angles on the controller's base (a robot's kinematic estimate, the feet flat
        // where they were put).
        self.measured.base_pos = self.state.base_pos;
        self.measured.base_rot = self.state.base_rot;
        self.measured.q.copy_from_slice(encoders);
        frames_and_com(&self.model, &self.measured, &mut self.kin);
        let mut m = Measured {
            com: self.kin.com(),
            ..Measured::default()
        };
        for i in 0..2 {
            m.hands[i] = site_pose(&self.model, &self.kin, self.hand_sites[i]).0;
        }
        // The soles on the floor anchor it (both, while neither is: a robot in the air).
        let airborne = !self.support.iter().any(|s| *s);
        // Anchored where they stand in the world, not where the plan put them; a foot that
        // has just touched down is anchored below, from the others.
        let anchored = self.footholds.usable(self.support.map(|s| s || airborne));
        let anchors = anchored.iter().filter(|a| **a).count() as f64;
        let soles = self
            .sole_sites
            .map(|s| site_pose(&self.model, &self.kin, s));
        let mut turn = None;
        for f in 0..2 {
            if !anchored[f] {
                continue;
            }
            let foot = self.footholds.anchor(f);
            let (p, r) = soles[f];
            // The rigid motion that puts this sole back where it stands; with an attitude
            // estimate, only its translation (the soles give a little on the floor, and a
            // milliradian at the sole is a millimetre at the hands).
            let rc = match self.base_rot_estimate {
                Some(r_est) => r_est * self.measured.base_rot.transpose(),
                None => foot.rot * r.transpose(),
            };
            let pc = foot.pos - rc * p;
            turn.get_or_insert(rc);
            for (i, sole) in soles.iter().enumerate() {
                m.hands_from_feet[i] += (rc * m.hands[i] + pc) / anchors;
                m.feet_from_feet[i] += (rc * sole.0 + pc) / anchors;
            }
            m.com_from_feet += (rc * m.com + pc) / anchors;
        }
        // A foot that has touched down stands where the odometry of the others puts it.
        if let Some(rc) = turn {
            for (f, sole) in soles.iter().enumerate() {
                if self.footholds.landing(f) && self.support[f] {
                    let pos = m.feet_from_feet[f];
                    self.footholds.land(
                        f,
                        Pose {
                            pos,
                            rot: rc * sole.1,
                        },
                    );
                }
            }
        }
        m
    }

    /// The robot model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The reference configuration (what the servos are sent).
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// One cycle from `now` to `next` (consecutive samples), with the encoder angles
    /// `encoders` [rad] measured at `now`. Updates the reference configuration; its joint
    /// angles are the servo targets for `next`.
    pub fn step(
        &mut self,
        now: &Sample,
        next: &Sample,
        encoders: &[f64],
        dt: f64,
    ) -> Result<CycleReport, ControlError> {
        let mut report = CycleReport::default();
        let m = self.measure(encoders);
        report.hand_measured = m.hands;
        report.com_measured = m.com;
        // The reference configuration's CoM: the last analytic step's kinematics are of it.
        let com = if self.work_kin_current {
            self.work.kinematics().com()
        } else {
            frames_and_com(&self.model, &self.state, &mut self.kin);
            self.kin.com()
        };
        report.com = com;

        // Hands: compiled poses, except the push axis of a hand working on the object.
        let mut hands = [pose_of(&next.hands[0]), pose_of(&next.hands[1])];
        for (i, target) in hands.iter_mut().enumerate() {
            let on_arc = next.object.hinge_angle != 0.0;
            let working = self.active[i] && next.hands[i].contact;
            if working && on_arc {
                // On the door's arc: the compiled circle, shifted by where the straight pull
                // ended up.
                target.pos.x += self.axis[i].x - self.limits[i].x_goal;
            } else if working && now.hands[i].contact && self.opts.hand_acceleration_control {
                // x_hand of Eq. (70): where the hand is by leg odometry with the IMU's
                // attitude (thesis §5.1 measures it). On the controller's own reference base
                // it read the hand 2 mm ahead of where it was at push_box_10kg's goal, and
                // the limit stopped the hands short by that.
                let mut x_measured = m.hands_from_feet[i].x;
                if self.opts.hand_velocity == HandVelocity::Measured {
                    // The command starts from where the hand is (leg odometry), at the speed
                    // it moves.
                    let x = m.hands_from_feet[i].x;
                    let v = match self.hand_odometry[i] {
                        Some((x0, v0)) => {
                            v0 + ((x - x0) / dt - v0) * (dt / (HAND_VELOCITY_TAU_S + dt))
                        }
                        None => self.axis[i].v,
                    };
                    self.hand_odometry[i] = Some((x, v));
                    self.axis[i].x = x;
                    self.axis[i].v = v;
                    x_measured = x;
                }
                let lim = &self.limits[i];
                if lim.horizon_s.is_some() {
                    let short = lim.direction * (lim.x_goal - x_measured);
                    report.goal_shortfall_m =
                        Some(report.goal_shortfall_m.map_or(short, |s: f64| s.max(short)));
                }
                let a = &mut self.axis[i];
                let plan = (now.hands[i].pos[0], now.hands[i].vel[0]);
                hand::step(
                    a,
                    (now.hands[i].acc[0], plan),
                    x_measured,
                    &self.limits[i],
                    dt,
                );
                target.pos.x = a.x;
                if self.opts.force_lead {
                    // The planned force (Eq. 64) shared by the working hands, as a lead,
                    // corrected by the integral of the force the hand falls short by.
                    let n = self.active.iter().filter(|a| **a).count().max(1) as f64;
                    let share = next.force.planned / n;
                    // Pushes, and pulls by both hands on one handle (the cart): there the
                    // correction also evens the force out between the hands, which a rigid
                    // handle lets fight (pull_walk_cart: the force's RMS error 3.9 N with it,
                    // 9.3 N without). A single hand's hook is not corrected: the fridge door's
                    // pull delivered 1.23× its plan corrected.
                    let gain = if self.limits[i].direction > 0.0 || self.active == [true; 2] {
                        self.opts.force_gain
                    } else {
                        0.0
                    };
                    let mut dc = gain * (share - self.wrist_force[i]) * dt;
                    if self.arm_out_of_reach[i] {
                        // A hand short of the object by its reach: leading it further would
                        // only take it further out of reach.
                        dc = dc.min(0.0);
                    }
                    let c = &mut self.lead_correction[i];
                    *c = (*c + dc).clamp(-LEAD_CORRECTION_MAX_M, LEAD_CORRECTION_MAX_M);
                    target.pos.x += self.compliance[i] * share + *c;
                }
            } else {
                // Free motion: the command is the compiled one, shifted by where the push left
                // the hand when it let go.
                if self.active[i] && now.hands[i].contact && !next.hands[i].contact {
                    // Where the last command was, the force lead's correction included (the
                    // lead itself is spent: the planned force is 0 by the release's end).
                    // Without the correction the command stepped back by it at once (4 mm on
                    // push_box_10kg: the wrist read −13 N and the body swayed ±12 mm).
                    let correction = if self.opts.force_lead {
                        self.lead_correction[i]
                    } else {
                        0.0
                    };
                    self.release_offset[i] = self.axis[i].x + correction - now.hands[i].pos[0];
                    self.lead_correction[i] = 0.0;
                }
                target.pos.x += self.release_offset[i];
                self.axis[i] = AxisCommand {
                    x: target.pos.x,
                    v: next.hands[i].vel[0],
                    a: next.hands[i].acc[0],
                    limited: false,
                };
            }
            report.hand_cmd[i] = target.pos;
        }
        report.hand_axis = self.axis;

        report.rmc = self.resolve(now, next, (com, &m), hands, dt)?;
        report.com_offset = self
            .stabilizer
            .as_ref()
            .map_or([0.0; 2], |s| s.offset().into());
        report.feet = self.feet.map(|f| f.pos);
        report.support = self.support;
        report.base_rot = self.state.base_rot;
        report.base_pos = self.state.base_pos;
        self.arm_out_of_reach = [2, 3].map(|l| report.rmc.out_of_reach_m[l] > 0.0);
        Ok(report)
    }

    /// How much further the CoM should lean for the force the wrist sensors read rather than
    /// the planned one, z_h (F_meas − F_plan) / (m g) [m] (the moment balance of Eqs. 58–62
    /// about the ZMP, z_h the working hands' height above the soles); `None` while no hand
    /// works on the object.
    fn force_lean(&self, now: &Sample) -> Option<f64> {
        let working = |i: usize| self.active[i] && now.hands[i].contact;
        let n = (0..2).filter(|&i| working(i)).count();
        if n == 0 {
            return None;
        }
        let measured: f64 = (0..2)
            .filter(|&i| working(i))
            .map(|i| self.wrist_force[i])
            .sum();
        let z_hand = (0..2)
            .filter(|&i| working(i))
            .map(|i| now.hands[i].pos[2])
            .sum::<f64>()
            / n as f64;
        let z_sole = self.feet.iter().map(|f| f.pos.z).sum::<f64>() / 2.0;
        let planned = now.force.planned;
        let lean = (z_hand - z_sole) * (measured - planned) / (self.mass * wbc_model::G);
        // Only less lean than planned: the plan leans as far as the legs reach (the contract
        // checks them at the planned lean), a heavier object is met by the hands' limit.
        Some(if lean * planned > 0.0 { 0.0 } else { lean })
    }

    /// The whole body for the cycle from `now` to `next`: the momentum targets of
    /// Eqs. (67)–(69) (CoM feedback on the compiled velocity, base height held, L = 0), the
    /// feet where they stand or where the plan moves them, the hands at `hands`; by the
    /// [`Method`] of the options. `com`: the reference configuration's CoM, and the CoM by leg
    /// odometry (for the stabilizer) [m].
    fn resolve(
        &mut self,
        now: &Sample,
        next: &Sample,
        (com, measured): (Vector3<f64>, &Measured),
        hands: [Pose; 2],
        dt: f64,
    ) -> Result<StepReport, ControlError> {
        let mut c_ref = Vector3::from(now.com.pos);
        let mut v_ref = Vector3::from(now.com.vel);
        let lean = self.force_lean(now);
        // Capture-point stepping: the landings moved by the DCM's error, the plan shifted with
        // them.
        let adjust = match (self.step_adjust.as_mut(), &next.feet) {
            (Some(a), Some(feet)) => a.step(
                now.t,
                (c_ref, v_ref, nalgebra::Vector2::from(now.zmp.planned)),
                (Some(measured.com_from_feet), self.zmp_measured),
                feet.map(|f| Vector3::from(f.pos)),
                dt,
            ),
            _ => Adjustment::default(),
        };
        c_ref.x += adjust.shift.x;
        c_ref.y += adjust.shift.y;
        if let Some(s) = self.stabilizer.as_mut() {
            let p_ref = nalgebra::Vector2::from(now.zmp.planned) + adjust.shift;
            let cmd = s.step(
                (c_ref, v_ref, p_ref),
                (measured.com_from_feet, self.zmp_measured),
                lean,
                dt,
            );
            (c_ref, v_ref) = (cmd.pos, cmd.vel);
        }
        if let Some(feet) = &next.feet {
            self.feet = feet.map(|f| foot_pose(&f));
            let support = feet.map(|f| f.support);
            self.footholds.support_changed(self.support, support);
            self.support = support;
            // A plan that turns the feet turns the base with them (straight walks untouched).
            let yaw = self.feet.map(|f| super::heading::heading(&f.rot));
            self.turning |= yaw.iter().any(|y| *y != 0.0);
            if self.turning {
                let target = super::heading::mean_heading(yaw);
                self.state.base_rot =
                    super::heading::turn_towards(&self.state.base_rot, target, dt);
            }
        }
        let mut foot_targets = self.feet;
        for (t, o) in foot_targets.iter_mut().zip(adjust.feet) {
            t.pos.x += o.x;
            t.pos.y += o.y;
        }
        if let Some(s) = self.swing.as_mut() {
            let plan = foot_targets.map(|f| f.pos);
            let offsets = s.step((plan, self.support), measured.feet_from_feet, dt);
            for (t, o) in foot_targets.iter_mut().zip(offsets) {
                t.pos.x += o.x;
                t.pos.y += o.y;
            }
        }
        let p = (v_ref + (c_ref - com) * self.opts.com_gain) * self.mass;
        let targets = Targets {
            com_velocity: v_ref,
            momentum: MomentumTarget {
                p: Vector3::new(
                    p.x,
                    p.y,
                    self.mass * self.opts.com_gain * (self.z_base_ref - self.state.base_pos.z),
                ),
                l: Vector3::zeros(),
            },
            feet: foot_targets,
            hands,
            limb_velocity: None,
        };
        let (model, rmc, state) = (&self.model, &self.rmc, &mut self.state);
        self.work_kin_current = false;
        let report = match self.opts.method {
            Method::Rmc => analytic::step(
                model,
                rmc,
                &mut self.work,
                state,
                &targets,
                dt,
                &self.opts.rmc,
            ),
            Method::IkOnly => {
                // The base moves as the CoM should, its feedback included: ξ_B = P_ref / m.
                let base = Targets {
                    com_velocity: targets.momentum.p / self.mass,
                    ..targets
                };
                ik_only::step(model, rmc, &mut self.q0, state, &base, dt)
            }
        }
        .map_err(|source| ControlError::Rmc { t_s: now.t, source })?;
        self.work_kin_current = self.opts.method == Method::Rmc;
        Ok(report)
    }
}

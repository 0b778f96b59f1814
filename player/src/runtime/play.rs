//! `wbc play` on any [`Plant`]: a compiled plan streamed from its file through the loop, with
//! the statistics of the summary and, when asked for, a log of every cycle.

use foxglove::schemas::FrameTransforms;
use nalgebra::{UnitQuaternion, Vector3};
use wbc_compiler::balance::ConvexPolygon;
use wbc_compiler::balance::GzmpMargin;
use wbc_compiler::format::channel::rounded;
use wbc_compiler::format::log::LOG_DECIMALS;
use wbc_compiler::format::log::{
    self, LogBase, LogCom, LogFeet, LogGzmp, LogHands, LogJoints, LogObject, LogState, LogTiming,
    LogZmp, PlayLogWriter, PlayMetadata,
};
use wbc_compiler::format::summary::JointAtSpeedLimit;
use wbc_compiler::format::view3d::{self, BodyPose, Markers, SceneryBody, View3d};
use wbc_compiler::format::{FormatError, Output};
use wbc_compiler::stream::ReadAhead;
use wbc_compiler::task::TaskSpec;
use wbc_compiler::trajectory::Sample;

use wbc_model::{G, RobotModel, RobotState};

use super::balance::{GzmpTracker, MIN_SUPPORT_SHARE, SecondDifference, ZmpReading, zmp_reading};
use super::fall::Fall;
use super::{Cycle, Observer, References, RunError};
use crate::control::Controller;
use crate::plant::{ObjectTruth, Plant, Sensors, Truth};

pub use wbc_compiler::format::summary::{PlaySummary, ZMP_EDGE_M};

/// The object has come to rest once it moves less than this from then on [m].
pub const SETTLED_M: f64 = 0.001;

/// A compiled plan, read one sample at a time (decoded ahead on a second thread).
pub struct StreamReferences<'a>(pub &'a mut ReadAhead);

impl References for StreamReferences<'_> {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        Ok(self.0.next_sample()?)
    }

    fn next(&mut self, _: &dyn Plant, _: &mut Controller) -> Result<Option<Sample>, RunError> {
        Ok(self.0.next_sample()?)
    }
}

/// What the play observed, for its summary. Lengths in metres, forces in newtons, times in
/// seconds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlayStats {
    /// Smallest ZMP margin inside the support polygon, and when.
    pub zmp_margin_min: Option<(f64, f64)>,
    /// Periods with the ZMP within [`ZMP_EDGE_M`] of the polygon's edge.
    pub zmp_at_edge_cycles: u64,
    /// Smallest GZMP region margin.
    pub gzmp_margin_min: Option<f64>,
    /// The object's displacement at the end.
    pub displacement: f64,
    /// From when the object stayed within [`SETTLED_M`] of where it ended (the displacement
    /// there, the time).
    pub settled: (f64, f64),
    /// Largest force of the working hands along the task direction.
    pub hand_force_peak: f64,
    /// Largest force through the measuring box's sensor.
    pub sensor_peak: Option<f64>,
    /// First time the sensor force reached the breakaway force.
    pub sensor_reached: Option<f64>,
    /// Largest door angle [deg], when there is a door.
    pub door_angle: Option<f64>,
    /// When the door passed 30°.
    pub door_30: Option<f64>,
    /// Largest commanded hand acceleration along x [m/s²] on the object.
    pub cmd_acc_peak: f64,
    /// Largest measured hand acceleration along x [m/s²] on the object.
    pub acc_peak: f64,
    /// Periods in which Eq. (70) limited a hand.
    pub speed_limited: u64,
    /// Force, ZMP and distance against the plan.
    pub fidelity: super::fidelity::Fidelity,
    /// The footsteps, for a plan that walks.
    pub steps: super::steps::StepStats,
}

/// The statistics of a play and its log, cycle by cycle.
pub struct PlayObserver {
    /// What it saw.
    pub stats: PlayStats,
    log: Option<PlayLogger>,
    sign: f64,
    breakaway: f64,
    /// The task's distance, for a straight push or pull (none along a door's arc) [m].
    distance_m: f64,
    min_support_n: f64,
    mass: f64,
    polygon: ConvexPolygon,
    hand_acc: [SecondDifference<f64>; 2],
    gzmp: GzmpTracker,
}

impl PlayObserver {
    /// For the plan of `spec` with control period `dt` [s], played by a robot of `mass` [kg].
    /// `log`: the log to write each cycle to.
    pub fn new(spec: &TaskSpec, dt: f64, mass: f64, log: Option<PlayLogger>) -> Self {
        Self {
            stats: PlayStats::default(),
            log,
            sign: spec.kind.sign(),
            breakaway: spec.object.breakaway_force(),
            distance_m: if spec.arc.is_some() {
                0.0
            } else {
                spec.phases.distance_m
            },
            min_support_n: MIN_SUPPORT_SHARE * mass * G,
            mass,
            polygon: ConvexPolygon::default(),
            hand_acc: [
                SecondDifference::spanning(0.025, dt),
                SecondDifference::spanning(0.025, dt),
            ],
            gzmp: GzmpTracker::new(dt),
        }
    }

    /// The log, when logging.
    pub fn take_log(&mut self) -> Option<PlayLogger> {
        self.log.take()
    }

    fn object(&mut self, o: &ObjectTruth, t: f64) {
        let s = &mut self.stats;
        s.displacement = o.displacement;
        if (o.displacement - s.settled.0).abs() > SETTLED_M {
            s.settled = (o.displacement, t);
        }
        if let Some(angle) = o.door_angle_deg {
            s.door_angle = Some(s.door_angle.unwrap_or(0.0).max(angle));
            if angle >= 30.0 && s.door_30.is_none() {
                s.door_30 = Some(t);
            }
        }
        if let Some(f) = o.sensor_force_n {
            s.sensor_peak = Some(s.sensor_peak.unwrap_or(0.0).max(f));
            if f >= self.breakaway && s.sensor_reached.is_none() {
                s.sensor_reached = Some(t);
            }
        }
    }
}

impl Observer for PlayObserver {
    fn cycle(&mut self, plant: &dyn Sensors, c: &Cycle, _: Option<&Fall>) -> Result<(), RunError> {
        let t = c.next.t;
        let truth = plant.truth();
        let zmp = zmp_reading(plant, &mut self.polygon, self.min_support_n);
        if let Some(m) = zmp.margin {
            if m < ZMP_EDGE_M {
                self.stats.zmp_at_edge_cycles += 1;
            }
            if self.stats.zmp_margin_min.is_none_or(|(w, _)| m < w) {
                self.stats.zmp_margin_min = Some((m, t));
            }
        }
        // Hands: what the wrist sensors read, on the object along the task direction.
        let force = plant.wrist_forces();
        let working = |i: usize| c.next.hands[i].active && c.next.hands[i].contact;
        let pushing: f64 = (0..2)
            .filter(|&i| working(i))
            .map(|i| self.sign * force[i].x)
            .sum();
        self.stats.hand_force_peak = self.stats.hand_force_peak.max(pushing);
        let mut acc_x = [0.0; 2];
        for (i, a) in acc_x.iter_mut().enumerate() {
            // Measured acceleration: second difference of the encoder hand x over 25 ms.
            *a = self.hand_acc[i]
                .push(c.report.hand_measured[i].x)
                .unwrap_or(0.0);
            if working(i) && c.now.hands[i].contact {
                let s = &mut self.stats;
                s.cmd_acc_peak = s.cmd_acc_peak.max(c.report.hand_axis[i].a.abs());
                s.acc_peak = s.acc_peak.max(a.abs());
                s.speed_limited += u64::from(c.report.hand_axis[i].limited);
            }
        }
        if let Some(plan) = &c.next.feet {
            let feet = truth.as_ref().map(|t| &t.feet);
            self.stats.steps.cycle(plan, feet, zmp.margin);
            let com_ref = nalgebra::Vector3::from(c.next.com.pos);
            let com = truth.as_ref().map(|t| t.com);
            self.stats.steps.body(com, com_ref, plant.base_attitude());
            self.stats.steps.base(truth.as_ref().map(|t| &t.base));
        }
        let measured_zmp = zmp.zmp.map(|p| [p.x, p.y]);
        // The force as the 200 Hz controller reads it: the 1 kHz sensor averaged over the
        // period (its instantaneous samples carry 1 ms contact impacts, aliased at 200 Hz).
        let force_mean = plant.wrist_forces_mean();
        let moved = truth
            .as_ref()
            .and_then(|tr| tr.object)
            .map_or(0.0, |o| o.displacement);
        self.stats.fidelity.push(
            [0, 1].map(|i| (working(i), self.sign * force_mean[i].x)),
            self.sign * c.next.force.planned,
            measured_zmp.map(|m| (m, c.next.zmp.planned)),
            (moved, self.distance_m),
        );
        let Some(truth) = truth else {
            return Ok(());
        };
        // The generalized ZMP of the simulated motion, with the hands that press on the object
        // (1 N along the task direction) as contacts: for the summary's smallest margin, logged
        // or not (the analysis costs about 2 % of a cycle).
        self.gzmp.push(truth.com);
        let mut gzmp = None;
        let mut n_hands = 0;
        if self.gzmp.ready() && zmp.margin.is_some() {
            let pressing = [0, 1].map(|i| c.next.hands[i].active && self.sign * force[i].x > 1.0);
            n_hands = pressing.iter().filter(|p| **p).count();
            let normal = Vector3::new(-self.sign, 0.0, 0.0);
            let hands = (0..2)
                .filter(|&i| pressing[i])
                .map(|i| (truth.hands[i], normal));
            gzmp = self.gzmp.analyze(
                &self.polygon,
                plant.floor_height(),
                hands,
                self.mass,
                truth.com,
                G,
            );
            if let Some(a) = &gzmp
                && self.stats.gzmp_margin_min.is_none_or(|m| a.margin < m)
            {
                self.stats.gzmp_margin_min = Some(a.margin);
            }
        }
        let object = truth.object.unwrap_or_default();
        if let Some(o) = &truth.object {
            self.object(o, t);
        }
        if let Some(l) = self.log.as_mut() {
            l.cycle(&CycleLog {
                plant,
                cycle: c,
                truth: &truth,
                zmp: &zmp,
                imu: &plant.base_attitude(),
                force: &force,
                acc_x,
                gzmp: gzmp.as_ref(),
                gzmp_hands: n_hands,
                object: &object,
                support: &self.polygon,
            })
            .map_err(|e| RunError::Log(e.to_string()))?;
        }
        Ok(())
    }
}

/// What the summary says beyond the loop's own numbers: the task and the plant's set-up.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayContext {
    /// The task played.
    pub task: String,
    /// The scene.
    pub scene: String,
    /// The box's mass [kg] (`None`: fixed, or no box).
    pub object_mass_kg: Option<f64>,
    /// Box–floor friction coefficient.
    pub friction: Option<f64>,
    /// Whether Eq. (70) limited the hands.
    pub speed_limit: bool,
    /// The CoM held over the feet (the thesis's conventional method).
    pub conventional: bool,
    /// Control period [s].
    pub dt_s: f64,
    /// Physics time step [s].
    pub physics_dt_s: f64,
    /// How the whole body followed the references.
    pub method: crate::control::Method,
}

/// The joints whose command ran at its velocity limit in `counts` periods (model order), most
/// first.
fn at_speed_limit(joints: &[wbc_model::Joint], counts: &[u64]) -> Vec<JointAtSpeedLimit> {
    let mut out: Vec<JointAtSpeedLimit> = joints
        .iter()
        .zip(counts)
        .filter(|(_, n)| **n > 0)
        .map(|(j, n)| JointAtSpeedLimit {
            joint: j.name.clone(),
            cycles: *n,
            limit_rad_s: j.velocity_limit,
        })
        .collect();
    out.sort_by_key(|j| std::cmp::Reverse(j.cycles));
    out
}

/// The summary of a run of `run` periods that observed `stats`, on `joints` (model order),
/// taking `wall_s` [s] of wall-clock time.
pub fn summarize(
    ctx: &PlayContext,
    run: &super::RunStats,
    stats: &PlayStats,
    joints: &[wbc_model::Joint],
    wall_s: f64,
) -> PlaySummary {
    let mut times = run.controller_us.clone();
    times.sort_unstable_by(f64::total_cmp);
    let pct = |p: f64| -> f64 {
        if times.is_empty() {
            0.0
        } else {
            times[((times.len() as f64 * p) as usize).min(times.len() - 1)]
        }
    };
    let sim_time = run.cycles as f64 * ctx.dt_s;
    let fidelity = stats.fidelity.numbers();
    PlaySummary {
        task: ctx.task.clone(),
        scene: ctx.scene.clone(),
        object_mass_kg: ctx.object_mass_kg,
        friction: ctx.friction,
        speed_limit: ctx.speed_limit,
        conventional: ctx.conventional,
        fell: run.fall.is_some(),
        fall_reason: run.fall.as_ref().map(|f| f.reason.clone()),
        fall_time_s: run.fall.as_ref().map(|f| f.time_s),
        aborted_at_s: run.abort.as_ref().map(|a| a.time_s),
        abort_reason: run.abort.as_ref().map(|a| a.reason.clone()),
        object_displacement_m: stats.displacement,
        object_settled_at_s: (stats.settled.0 != 0.0).then_some(stats.settled.1),
        zmp_margin_min_m: stats.zmp_margin_min.map(|m| m.0),
        zmp_margin_min_at_s: stats.zmp_margin_min.map(|m| m.1),
        gzmp_margin_min_m: stats.gzmp_margin_min.filter(|m| m.is_finite()),
        zmp_at_edge_s: stats.zmp_at_edge_cycles as f64 * ctx.dt_s,
        hand_force_peak_n: stats.hand_force_peak,
        sensor_force_peak_n: stats.sensor_peak,
        sensor_force_reached_at_s: stats.sensor_reached,
        door_angle_deg: stats.door_angle,
        door_open_30deg_at_s: stats.door_30,
        hand_cmd_acc_peak_mps2: stats.cmd_acc_peak,
        hand_acc_peak_mps2: stats.acc_peak,
        hand_compliance_mm_per_n: run.hand_compliance.map(|c| c * 1e3),
        speed_limited_cycles: stats.speed_limited,
        joint_limit_clamps: run.joint_limit_clamps,
        clamped_joints: joints
            .iter()
            .zip(&run.clamped_joints)
            .filter(|(_, c)| **c)
            .map(|(j, _)| j.name.clone())
            .collect(),
        rmc_clamped: run.rmc_clamped,
        joints_at_speed_limit: at_speed_limit(joints, &run.at_speed_limit),
        unreachable_cycles: run.unreachable_cycles,
        duration_s: sim_time,
        cycles: run.cycles,
        dt_s: ctx.dt_s,
        physics_dt_s: ctx.physics_dt_s,
        realtime_factor: sim_time / wall_s.max(1e-9),
        controller_us_p50: pct(0.5),
        controller_us_p99: pct(0.99),
        controller_us_max: times.last().copied().unwrap_or(0.0),
        force_tracking_rms_n: fidelity.force_tracking_rms_n,
        force_ratio: fidelity.force_ratio,
        force_chatter_n: fidelity.force_chatter_n,
        zmp_tracking_rms_m: fidelity.zmp_tracking_rms_m,
        zmp_deviation_max_m: fidelity.zmp_deviation_max_m,
        distance_ratio: fidelity.distance_ratio,
        method: Some(method_name(ctx.method).to_string()),
        kick: None,
        // A push that walks: the footsteps lifted in the play.
        walk: stats
            .steps
            .stepped()
            .then(|| stats.steps.outcome(stats.steps.lifted())),
    }
}

/// `rmc` or `ik-only`, as `wbc play --method` spells it.
pub fn method_name(m: crate::control::Method) -> &'static str {
    match m {
        crate::control::Method::Rmc => "rmc",
        crate::control::Method::IkOnly => "ik-only",
    }
}

/// One cycle on every channel of the log.
pub(super) struct CycleLog<'a> {
    pub plant: &'a dyn Sensors,
    pub cycle: &'a Cycle<'a>,
    pub truth: &'a Truth<'a>,
    pub zmp: &'a ZmpReading,
    /// The base's attitude, as the IMU estimates it.
    pub imu: &'a nalgebra::Matrix3<f64>,
    pub force: &'a [Vector3<f64>; 2],
    pub acc_x: [f64; 2],
    pub gzmp: Option<&'a GzmpMargin>,
    pub gzmp_hands: usize,
    pub object: &'a ObjectTruth,
    /// The feet's support polygon.
    pub support: &'a ConvexPolygon,
}

/// Roll, pitch, yaw (Z-Y-X Euler angles) of `r` [rad].
pub(super) fn rpy(r: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let (roll, pitch, yaw) = nalgebra::Rotation3::from_matrix_unchecked(*r).euler_angles();
    [roll, pitch, yaw]
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The log being written, with the buffers its owned messages reuse (no allocation a cycle
/// but the 3D view's).
pub struct PlayLogger {
    writer: PlayLogWriter,
    joints: LogJoints,
    state: LogState,
    view: View3dLog,
}

/// The 3D view's part of the log: the robot as simulated, drawn every
/// [`view3d::VIEW_PERIOD_S`].
struct View3dLog {
    model: RobotModel,
    view: View3d,
    robot: RobotState,
    scenery: Vec<BodyPose>,
    /// The frames, reused from one 3D frame to the next.
    tf: FrameTransforms,
    dt: f64,
    scene_written: bool,
}

impl PlayLogger {
    /// A log of a play described by `metadata`, of `model` in a scene with `scenery`, to
    /// `output` (a file in memory, a live viewer).
    pub fn new(
        metadata: &PlayMetadata,
        output: Output,
        model: &RobotModel,
        scenery: Vec<SceneryBody>,
    ) -> Result<Self, RunError> {
        Ok(Self {
            writer: PlayLogWriter::new(metadata, output)
                .map_err(|e| RunError::Log(e.to_string()))?,
            joints: LogJoints::default(),
            state: LogState::default(),
            view: View3dLog {
                view: View3d::new(model, scenery),
                robot: RobotState::zero(model),
                model: model.clone(),
                scenery: Vec::new(),
                tf: FrameTransforms::default(),
                dt: metadata.plan.dt_s,
                scene_written: false,
            },
        })
    }

    /// Ends the log with `summary`: its bytes.
    pub fn finish(self, summary: &PlaySummary) -> Result<Vec<u8>, RunError> {
        self.writer
            .finish(summary)
            .map_err(|e| RunError::Log(e.to_string()))
    }

    /// The 3D view at the cycle's time, every [`view3d::VIEW_PERIOD_S`]: the frames of the
    /// simulated robot (its base's true pose, its joints' angles now) and scenery, the
    /// markers, and the geoms once.
    fn view3d(&mut self, c: &CycleLog) -> Result<(), FormatError> {
        let (t, v, w) = (c.cycle.next.t, &mut self.view, &mut self.writer);
        if !view3d::is_view_frame(t, v.dt) {
            return Ok(());
        }
        if !v.scene_written {
            w.write(log::SCENE, t, &v.view.scene(&v.model, t))?;
            v.scene_written = true;
        }
        // The robot as the log's /play/state has it (to its decimals), so that the frames are
        // the model's kinematics of what the log says.
        let r = |x: f64| rounded(x, LOG_DECIMALS);
        let (p, q) = c.truth.base;
        v.robot.base_pos = p.map(r);
        let q = q.into_inner();
        let q = nalgebra::Quaternion::new(r(q.w), r(q.i), r(q.j), r(q.k));
        v.robot.base_rot = UnitQuaternion::from_quaternion(q)
            .to_rotation_matrix()
            .into_inner();
        c.plant.encoders(&mut v.robot.q);
        v.robot.q.iter_mut().for_each(|x| *x = r(*x));
        c.plant.scenery_poses(&mut v.scenery);
        v.view
            .transforms_into(&v.model, &v.robot, &v.scenery, t, &mut v.tf);
        w.write(log::TRANSFORMS, t, &v.tf)?;
        let markers = Markers {
            hand_forces: [0, 1].map(|i| Some((c.truth.hands[i], c.force[i]))),
            zmp_measured: c.zmp.zmp.map(|z| [z.x, z.y]),
            zmp_planned: Some(c.cycle.next.zmp.planned),
            gzmp: c.gzmp.map(|a| [a.gzmp.x, a.gzmp.y]),
            support: c.support.vertices().iter().map(|p| [p.x, p.y]).collect(),
        };
        w.write(log::MARKERS, t, &v.view.markers(&markers, t))
    }

    pub(super) fn cycle(&mut self, c: &CycleLog) -> Result<(), FormatError> {
        self.view3d(c)?;
        let (cy, rep) = (c.cycle, c.cycle.report);
        let t = cy.next.t;
        let w = &mut self.writer;
        copy_into(&mut self.joints.target, cy.targets);
        copy_into(&mut self.joints.measured, cy.encoders);
        w.write(log::JOINTS, t, &self.joints)?;
        w.write(
            log::COM,
            t,
            &LogCom {
                reference: cy.next.com.pos,
                controller: arr(&rep.com),
                actual: arr(&c.truth.com),
            },
        )?;
        w.write(
            log::ZMP,
            t,
            &LogZmp {
                measured: c.zmp.zmp.map(|z| [z.x, z.y]),
                margin: c.zmp.margin.filter(|m| m.is_finite()),
                support_n: c.zmp.support_n,
                planned: Some(cy.next.zmp.planned),
            },
        )?;
        w.write(
            log::HANDS,
            t,
            &LogHands {
                command: rep.hand_cmd.map(|p| arr(&p)),
                actual: c.truth.hands.map(|p| arr(&p)),
                force: c.force.map(|f| arr(&f)),
                cmd_vel_x: rep.hand_axis.map(|a| a.v),
                cmd_acc_x: rep.hand_axis.map(|a| a.a),
                acc_x: c.acc_x,
                limited: rep.hand_axis.map(|a| a.limited),
            },
        )?;
        w.write(
            log::FEET,
            t,
            &LogFeet {
                target: rep.feet.map(|p| arr(&p)),
                actual: c.truth.feet.map(|p| arr(&p)),
                support: rep.support,
            },
        )?;
        w.write(
            log::BASE,
            t,
            &LogBase {
                controller_rpy: rpy(&rep.base_rot),
                imu_rpy: rpy(c.imu),
            },
        )?;
        w.write(
            log::OBJECT,
            t,
            &LogObject {
                pos: arr(&c.object.pos),
                displacement: c.object.displacement,
                door_angle_deg: c.object.door_angle_deg,
                sensor_force_n: c.object.sensor_force_n,
            },
        )?;
        w.write(
            log::GZMP,
            t,
            &LogGzmp {
                gzmp: c.gzmp.map(|a| [a.gzmp.x, a.gzmp.y]),
                margin: c.gzmp.map(|a| a.margin).filter(|m| m.is_finite()),
                balanced: c.gzmp.map(|a| a.balanced),
                hands: c.gzmp_hands,
            },
        )?;
        copy_into(&mut self.state.qpos, c.truth.qpos);
        w.write(log::STATE, t, &self.state)?;
        w.write(
            log::TIMING,
            t,
            &LogTiming {
                controller_us: cy.controller_us,
                rmc_clamped: rep.rmc.clamped,
                unreachable: rep.rmc.unreachable,
            },
        )
    }
}

/// Copies `src` into `dst`, reusing its storage.
fn copy_into(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

//! HRP-4 in MuJoCo as a [`Plant`]: the robot's sensors read from the simulation, the joint
//! targets sent to its position servos, the physics stepped at its own rate within each
//! control period, and the scene's object doing what it does ([`super::objects`]).

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use wbc_compiler::balance::{BalanceError, ConvexPolygon, Wrench};
use wbc_compiler::format::view3d::{BodyPose, SceneryBody};
use wbc_model::RobotModel;

use super::SimError;
use super::imu::Attitude;
use super::measure::{WristSensors, floor_contacts, floor_height, foot_wrench, support_polygon};
use super::need;
use super::objects::SceneObject;
use super::record::{RecordOptions, RecordReport, Recorder};
use super::render::RenderError;
use super::robot::SimRobot;
use super::scene::{SceneSetup, key_id, reset};
use crate::plant::{Command, Plant, PlantError, Sensors, Truth};

/// The controller's joints in the simulation: their qpos addresses and servos, in model order.
#[derive(Debug, Clone)]
struct JointMap {
    qpos_adr: Vec<usize>,
    actuator: Vec<Option<usize>>,
}

impl JointMap {
    fn resolve(model: &MjModel, robot: &RobotModel) -> Result<Self, SimError> {
        let mut map = Self {
            qpos_adr: Vec::with_capacity(robot.nq()),
            actuator: Vec::with_capacity(robot.nq()),
        };
        for j in &robot.joints {
            let id = need(
                model,
                MjtObjBase::mjOBJ_JOINT,
                "joint",
                &j.name,
                "a joint of the controller's robot model",
            )?;
            map.qpos_adr.push(model.jnt_qposadr()[id] as usize);
            map.actuator
                .push(model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &j.name));
        }
        Ok(map)
    }
}

/// A foot carrying more than this is on the floor [N].
pub const FOOT_CONTACT_FORCE_N: f64 = 5.0;

/// A scene with HRP-4, simulated.
pub struct MujocoPlant {
    data: MjData<Box<MjModel>>,
    robot: SimRobot,
    joints: JointMap,
    wrist: WristSensors,
    hand_sites: [Option<usize>; 2],
    sole_sites: [Option<usize>; 2],
    attitude: Attitude,
    object: Option<SceneObject>,
    period: f64,
    substeps: usize,
    physics_dt: f64,
    cycles: u64,
    floor_z: f64,
    wrist_mean: [Vector3<f64>; 2],
    /// The servo targets at the period's start and end: ramped over the period's physics
    /// steps (see [`Plant::step`]).
    ctrl_from: Vec<f64>,
    ctrl_to: Vec<f64>,
    recorder: Option<Recorder>,
    /// The bodies of [`Plant::scenery`].
    scenery_ids: Vec<usize>,
    /// A push on the waist, if any.
    shove: Option<Shove>,
}

/// A horizontal push on the robot's waist: `force_n` [N] (x, y, world) for `duration_s` [s]
/// from `at_s` [s] of the play (a disturbance, as a hand shoving the robot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shove {
    /// When it starts [s].
    pub at_s: f64,
    /// How long it lasts [s].
    pub duration_s: f64,
    /// The force (x, y) [N].
    pub force_n: [f64; 2],
}

/// How long `wbc play --shove` pushes [s].
pub const SHOVE_S: f64 = 0.1;
/// The strongest shove [N].
pub const SHOVE_MAX_N: f64 = 500.0;

impl MujocoPlant {
    /// The scene of `setup`, reset to key frame `key`, stepped by control periods of `period`
    /// [s] (a multiple of the physics step, at most 0.05 s).
    pub fn new(
        setup: SceneSetup,
        robot: &RobotModel,
        key: &str,
        period: f64,
    ) -> Result<Self, SimError> {
        let model = setup.model;
        let physics_dt = model.ffi().opt.timestep;
        let substeps = (period / physics_dt).round();
        if !(substeps >= 1.0 && (substeps * physics_dt - period).abs() < 1e-9 && period <= 0.05) {
            return Err(SimError::Period { period, physics_dt });
        }
        let sim_robot = SimRobot::resolve(&model)?;
        let joints = JointMap::resolve(&model, robot)?;
        let wrist = WristSensors::resolve(&model);
        let hand_sites = ["r_hand", "l_hand"].map(|n| model.name_to_id(MjtObjBase::mjOBJ_SITE, n));
        let sole_sites = ["r_sole", "l_sole"].map(|n| model.name_to_id(MjtObjBase::mjOBJ_SITE, n));
        let key_id = key_id(&model, key)?;
        let mut data = MjData::new(Box::new(model));
        reset(&mut data, key_id, key, setup.object.as_ref())?;
        data.forward();
        // A quiet start: the robot where it comes to rest from the key frame.
        super::settle::settle(&mut data, key)?;
        let attitude = Attitude::new(data.model(), &data, sim_robot.waist_body)?;
        let floor_z = floor_height(&data, &sim_robot);
        let ctrl = data.ctrl().to_vec();
        let scenery_ids = super::scenery::bodies(data.model(), &sim_robot.is_robot_body).0;
        Ok(Self {
            data,
            robot: sim_robot,
            joints,
            wrist,
            hand_sites,
            sole_sites,
            attitude,
            object: setup.object,
            period,
            substeps: substeps as usize,
            physics_dt,
            cycles: 0,
            floor_z,
            wrist_mean: [Vector3::zeros(); 2],
            ctrl_from: ctrl.clone(),
            ctrl_to: ctrl,
            recorder: None,
            scenery_ids,
            shove: None,
        })
    }

    /// The physics step [s].
    pub fn physics_dt(&self) -> f64 {
        self.physics_dt
    }

    /// The model.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// Shoves the robot's waist during the play (`None`: no push).
    pub fn set_shove(&mut self, shove: Option<Shove>) {
        self.shove = shove;
    }

    /// Renders the run from now on (the model must have been prepared with
    /// [`super::render::prepare_model`]); `times` are the default storyboard times. Fails at
    /// once, before anything runs, without a usable EGL device or when an output cannot be
    /// opened.
    pub fn record(&mut self, opts: &RecordOptions, times: Vec<f64>) -> Result<(), RenderError> {
        let mut rec = Recorder::new(self.data.model(), opts, times)?;
        rec.capture(self.time(), &mut self.data)?;
        self.recorder = Some(rec);
        Ok(())
    }

    /// One control period of MuJoCo alone: its physics steps with the servo targets as they
    /// are, nothing read or computed around them (the baseline of `wbc bench play`).
    pub fn step_physics_only(&mut self) {
        for _ in 0..self.substeps {
            self.data.step();
        }
        self.cycles += 1;
    }

    /// Ends the recording, if any: writes its outputs.
    pub fn finish_recording(&mut self) -> Result<Option<RecordReport>, RenderError> {
        self.recorder.take().map(Recorder::finish).transpose()
    }
}

/// A hand's compliance along x [m/N]: Σ_j J_xj² / k_p,j over the actuated joints that move
/// it, k_p the position servo's gain — what the servos yield per newton at the hand.
fn compliance_x(data: &MjData<Box<MjModel>>, site: usize) -> f64 {
    let model = data.model();
    let (jacp, _) = data.jac_site(true, false, site);
    let nv = model.ffi().nv as usize;
    let mut c = 0.0;
    for (a, trn) in model.actuator_trnid().iter().enumerate() {
        let dof = model.jnt_dofadr()[trn[0] as usize] as usize;
        let kp = model.actuator_gainprm()[a][0];
        let j = jacp[dof]; // row x of the 3 × nv Jacobian
        if kp > 0.0 && dof < nv {
            c += j * j / kp;
        }
    }
    c
}

impl Sensors for MujocoPlant {
    fn time(&self) -> f64 {
        self.cycles as f64 * self.period
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn encoders(&self, q: &mut [f64]) {
        let qpos = self.data.qpos();
        for (e, &a) in q.iter_mut().zip(&self.joints.qpos_adr) {
            *e = qpos[a];
        }
    }

    fn wrist_forces(&self) -> [Vector3<f64>; 2] {
        self.wrist.forces(&self.data)
    }

    fn wrist_forces_mean(&self) -> [Vector3<f64>; 2] {
        self.wrist_mean
    }

    fn foot_wrenches(&self) -> [Wrench; 2] {
        self.robot.feet.map(|f| foot_wrench(&self.data, &f))
    }

    fn support_polygon(&self, out: &mut ConvexPolygon) -> Result<[bool; 2], BalanceError> {
        // A foot is on the floor when its force sensor says so, as on the robot.
        let feet = self
            .robot
            .feet
            .map(|f| foot_wrench(&self.data, &f).force.z > FOOT_CONTACT_FORCE_N);
        support_polygon(&self.data, &self.robot, feet, out).map(|()| feet)
    }

    fn floor_height(&self) -> f64 {
        self.floor_z
    }

    fn base_attitude(&self) -> Matrix3<f64> {
        self.attitude.base_rot()
    }

    fn truth(&self) -> Option<Truth<'_>> {
        let model = self.data.model();
        let other = floor_contacts(&self.data, &self.robot).other_body;
        // The base's pose from qpos, as the encoders read the joints (xquat is the state before
        // the last physics step's integration).
        let b = &self.data.qpos()[self.robot.base_qpos_adr..self.robot.base_qpos_adr + 7];
        Some(Truth {
            waist: Vector3::from(self.data.xpos()[self.robot.waist_body]),
            base: (
                Vector3::new(b[0], b[1], b[2]),
                UnitQuaternion::from_quaternion(Quaternion::new(b[3], b[4], b[5], b[6])),
            ),
            com: Vector3::from(self.data.subtree_com()[self.robot.waist_body]),
            hands: self
                .hand_sites
                .map(|h| h.map_or(Vector3::zeros(), |h| self.data.site_xpos()[h].into())),
            feet: self
                .sole_sites
                .map(|f| f.map_or(Vector3::zeros(), |f| self.data.site_xpos()[f].into())),
            other_body_on_floor: other
                .map(|b| model.id_to_name(MjtObjBase::mjOBJ_BODY, b).unwrap_or("?")),
            object: self.object.as_ref().map(|o| o.observe(&self.data)),
            qpos: self.data.qpos(),
        })
    }

    fn scenery_poses(&self, out: &mut Vec<BodyPose>) {
        super::scenery::poses(&self.data, &self.scenery_ids, out);
    }
}

impl Plant for MujocoPlant {
    fn hand_masses(&self) -> [f64; 2] {
        [self.wrist.hand_mass_kg(0), self.wrist.hand_mass_kg(1)]
    }

    fn hand_compliance_x(&self) -> [f64; 2] {
        self.hand_sites
            .map(|site| site.map_or(0.0, |s| compliance_x(&self.data, s)))
    }

    fn send(&mut self, cmd: &Command) {
        self.ctrl_from.copy_from_slice(self.data.ctrl());
        for (q, a) in cmd.q.iter().zip(&self.joints.actuator) {
            if let Some(a) = a {
                self.ctrl_to[*a] = *q;
            }
        }
        if let Some(o) = self.object.as_mut() {
            o.on_command(&mut self.data, cmd);
        }
    }

    fn step(&mut self) -> Result<(), PlantError> {
        // The wrist sensors at the physics rate, averaged over the period (a 1 kHz F/T sensor
        // read by a 200 Hz controller); the gyro integrated at the physics rate. The servo
        // targets ramp linearly from the last period's to this one's over its physics steps,
        // as a servo amplifier interpolates a 200 Hz command: a step every 5 ms against the
        // palm's contact was a train of impacts (2 N of force chatter on push_box_10kg).
        self.wrist_mean = [Vector3::zeros(); 2];
        let n = self.substeps as f64;
        for k in 0..self.substeps {
            let s = (k + 1) as f64 / n;
            for ((c, a), b) in self
                .data
                .ctrl_mut()
                .iter_mut()
                .zip(&self.ctrl_from)
                .zip(&self.ctrl_to)
            {
                *c = a + (b - a) * s;
            }
            if let Some(o) = &self.object {
                o.before_step(&mut self.data);
            }
            if let Some(sh) = &self.shove {
                let t = self.cycles as f64 * self.period + k as f64 * self.physics_dt;
                let on = t >= sh.at_s && t < sh.at_s + sh.duration_s;
                let f = if on { sh.force_n } else { [0.0; 2] };
                let w = &mut self.data.xfrc_applied_mut()[self.robot.waist_body];
                w[0] = f[0];
                w[1] = f[1];
            }
            self.data.step();
            self.attitude.update(&self.data, self.physics_dt);
            let f = self.wrist.forces(&self.data);
            for (m, f) in self.wrist_mean.iter_mut().zip(f) {
                *m += f / n;
            }
        }
        self.cycles += 1;
        let waist = self.data.xpos()[self.robot.waist_body];
        let com = self.data.subtree_com()[self.robot.waist_body];
        if !waist.iter().chain(com.iter()).all(|x| x.is_finite()) {
            return Err(PlantError::Diverged {
                time_s: self.data.time(),
            });
        }
        let t = self.time();
        if let Some(r) = self.recorder.as_mut() {
            r.capture(t, &mut self.data)
                .map_err(|e| PlantError::Recording(e.to_string()))?;
        }
        Ok(())
    }

    fn scenery(&self) -> Vec<SceneryBody> {
        super::scenery::bodies(self.data.model(), &self.robot.is_robot_body).1
    }
}

//! Test (c) of the GZMP analysis (Harada et al. 2006) against physics.
//!
//! HRP-4 in MuJoCo (models/scene_wall.xml) stands with its feet fixed and its right palm on a
//! wall to its front right, and moves its waist forward 5 mm at a time — each step ramped in
//! over 0.2 s and held for 0.3 s — so that its CoM leans beyond its toes onto the hand. After
//! every step the GZMP analysis is run on the simulated state (CoM from MuJoCo, sole corners
//! from the sole boxes, the hand–wall contact points and normals from MuJoCo's contact list;
//! quasi-static: p̈_G = 0, L̇_G = 0). The lean at which its margin reaches zero is the
//! prediction; the lean at which a sole corner leaves the floor is the simulation's answer.
//!
//! "Lean" is the CoM's horizontal distance ahead of the midpoint of the two sole centres [m].
//! Without the hand the feet tip at the toe line, 0.11 m; with it the region reaches to the
//! line from the left toe to the hand (the hull edge Proposition 1 leaves rotatable).

use std::path::Path;

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use nalgebra::{Matrix3, Vector3};
use wbc_compiler::balance::{Contact, GzmpInput, RegionOptions, analyze};
use wbc_model::ik::{IkError, Pose, Side, arm, leg};
use wbc_model::kinematics::{KinematicsData, forward_kinematics, site_pose};
use wbc_model::{RobotModel, RobotState};
use wbc_player::sim::{load, robot::SimRobot};

/// The wall's face towards the robot is the plane x = WALL_X [m] (models/scene_wall.xml).
const WALL_X: f64 = 0.30;
/// The palm, the +y face of the wrist box, is 0.02 m behind the hand site along the site's y.
const PALM_BEHIND_SITE_M: f64 = 0.02;
/// Height of the hand site on the wall [m].
const HAND_Z: f64 = 1.1;
/// The waist is lowered by this from half-sitting, so that the legs reach far forward [m].
const WAIST_DROP_M: f64 = 0.05;
/// Waist step between two measurements [m] (the CoM moves about 0.75 of it).
const STEP_M: f64 = 0.005;
/// Simulation steps (1 ms) to ramp a step's joint targets in, and to hold them after.
const RAMP: usize = 200;
const HOLD: usize = 300;
/// A sole corner this high above the floor has left it: the loaded soles sink about 1 mm into
/// MuJoCo's soft floor, so 2 mm is clearly off it [m].
const LIFT_M: f64 = 0.002;

/// Whole-body postures of the lean: feet where half-sitting has them, waist moved forward,
/// right hand held at a pose on the wall (closed-form leg and arm IK).
struct Lean {
    model: RobotModel,
    legs: [leg::LegGeometry; 2],
    arm: arm::ArmGeometry,
    start: RobotState,
    soles: [Pose; 2],
    hand: Pose,
}

impl Lean {
    fn new(hand_y: f64) -> Self {
        let model = RobotModel::hrp4();
        let key = model
            .keyframe("half_sitting")
            .expect("key frame half_sitting");
        let start = RobotState::from_qpos(&model, &key.qpos).unwrap();
        let mut data = KinematicsData::new(&model);
        forward_kinematics(&model, &start, &mut data);
        let sole = |name: &str| {
            let (pos, rot) = site_pose(&model, &data, model.site_id(name).unwrap());
            Pose { pos, rot }
        };
        let soles = [sole("r_sole"), sole("l_sole")];
        // Palm (the site's +y) towards the wall (+x), fingers (the site's −z) up; the site just
        // far enough forward that the palm touches the wall.
        let hand = Pose {
            pos: Vector3::new(WALL_X + PALM_BEHIND_SITE_M, hand_y, HAND_Z),
            rot: Matrix3::from_columns(&[Vector3::y(), Vector3::x(), -Vector3::z()]),
        };
        Self {
            legs: [
                leg::LegGeometry::from_model(&model, Side::Right).unwrap(),
                leg::LegGeometry::from_model(&model, Side::Left).unwrap(),
            ],
            arm: arm::ArmGeometry::from_model(&model, Side::Right).unwrap(),
            model,
            start,
            soles,
            hand,
        }
    }

    /// The posture with the waist `forward` [m] ahead of half-sitting; the arm starts from
    /// `arm_now` (the previous step's angles).
    fn posture(&self, forward: f64, arm_now: &[f64; 7]) -> Result<RobotState, IkError> {
        let mut s = self.start.clone();
        s.base_pos += Vector3::new(forward, 0.0, -WAIST_DROP_M);
        let base = Pose {
            pos: s.base_pos,
            rot: s.base_rot,
        };
        for (g, sole) in self.legs.iter().zip(&self.soles) {
            let q = leg::solve(g, &base.inverse().compose(sole))?;
            for (k, &j) in g.joints.iter().enumerate() {
                s.q[j] = q[k];
            }
        }
        let mut data = KinematicsData::new(&self.model);
        forward_kinematics(&self.model, &s, &mut data);
        let torso = Pose {
            pos: data.link_pos[self.arm.base_link],
            rot: data.link_rot[self.arm.base_link],
        };
        let target = torso.inverse().compose(&self.hand);
        let sol = arm::solve(&self.arm, &target, arm_now, arm::PsiPreference::Current)?;
        for (k, &j) in self.arm.joints.iter().enumerate() {
            s.q[j] = sol.q[k];
        }
        Ok(s)
    }

    fn arm_angles(&self, s: &RobotState) -> [f64; 7] {
        self.arm.joints.map(|j| s.q[j])
    }
}

/// One settled step of the lean.
#[derive(Debug, Clone, Copy)]
struct Step {
    /// CoM ahead of the midpoint of the sole centres [m].
    lean: f64,
    /// GZMP margin of the simulated state [m].
    margin: f64,
    /// Highest sole corner above the floor [m].
    lift: f64,
    /// Hand–wall contact points.
    hand_contacts: usize,
}

fn mat3(m: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(m) // MuJoCo: row-major
}

/// Measures the simulated state and runs the GZMP analysis on it.
fn measure(model: &MjModel, data: &MjData<&MjModel>, robot: &SimRobot, wall: usize) -> Step {
    let floor_z = data.geom_xpos()[robot.floor_geom][2];
    let size = model.geom_size();
    let mut contacts = Vec::new();
    let mut centres = 0.0;
    for foot in &robot.feet {
        let centre = Vector3::from(data.geom_xpos()[foot.geom]);
        let r = mat3(&data.geom_xmat()[foot.geom]);
        let [sx, sy, sz] = size[foot.geom];
        centres += centre.x / 2.0;
        for (dx, dy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            contacts.push(Contact::floor(
                centre + r * Vector3::new(dx * sx, dy * sy, -sz),
            ));
        }
    }
    let lift = contacts
        .iter()
        .map(|c| c.point.z - floor_z)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut hand_contacts = 0;
    for c in data.contact() {
        // The contact normal (first row of the frame) points from geom 1 to geom 2.
        let n = Vector3::new(c.frame[0], c.frame[1], c.frame[2]);
        let normal = if c.geom[0] as usize == wall {
            n
        } else if c.geom[1] as usize == wall {
            -n
        } else {
            continue;
        };
        contacts.push(Contact {
            point: Vector3::from(c.pos),
            normal,
        });
        hand_contacts += 1;
    }
    let com = Vector3::from(data.subtree_com()[0]);
    let input = GzmpInput::at_rest(model.body_subtreemass()[0], com);
    let options = RegionOptions {
        floor_z,
        ..RegionOptions::default()
    };
    let r = analyze(&contacts, &input, &options).expect("a GZMP analysis of every step");
    Step {
        lean: com.x - centres,
        margin: r.margin,
        lift,
        hand_contacts,
    }
}

/// What one lean found.
#[derive(Debug)]
struct Outcome {
    /// Lean at which the GZMP margin reaches zero [m].
    predicted: f64,
    /// Lean at which a sole corner leaves the floor in the simulation [m] (midpoint of the last
    /// step with the soles down and the first with one off).
    simulated: f64,
    /// Lean at which the feet alone tip: the soles' front edge [m].
    toe: f64,
    steps: Vec<Step>,
}

fn lean_on_wall(hand_y: f64) -> Outcome {
    let lean = Lean::new(hand_y);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/scene_wall.xml");
    let model = load::load_file(&path).unwrap();
    let robot = SimRobot::resolve(&model).unwrap();
    let wall = model
        .name_to_id(MjtObjBase::mjOBJ_GEOM, "wall")
        .expect("geom 'wall'");
    let toe = model.geom_size()[robot.feet[0].geom][0]; // sole half length, centres at lean 0
    let mut data = model.make_data();
    data.reset_keyframe(0).unwrap();

    // Start at the first waist position from which the hand reaches the wall.
    let mut arm_now = lean.arm_angles(&lean.start);
    let (k0, s0) = (0..40)
        .find_map(|k| Some((k, lean.posture(k as f64 * STEP_M, &arm_now).ok()?)))
        .expect("the wall is within reach");
    arm_now = lean.arm_angles(&s0);
    {
        let q = data.qpos_mut();
        q[..3].copy_from_slice(s0.base_pos.as_slice());
        q[3..7].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
        q[7..].copy_from_slice(&s0.q);
    }
    data.ctrl_mut().copy_from_slice(&s0.q);
    data.forward();
    for _ in 0..1000 {
        data.step();
    }

    let mut prev = s0.q.clone();
    let mut steps: Vec<Step> = Vec::new();
    for k in k0 + 1..k0 + 80 {
        let s = lean
            .posture(k as f64 * STEP_M, &arm_now)
            .unwrap_or_else(|e| panic!("waist {:.3} m forward: {e}", k as f64 * STEP_M));
        arm_now = lean.arm_angles(&s);
        for t in 1..=RAMP + HOLD {
            let a = (t as f64 / RAMP as f64).min(1.0);
            for (c, (from, to)) in data.ctrl_mut().iter_mut().zip(prev.iter().zip(&s.q)) {
                *c = from + (to - from) * a;
            }
            data.step();
        }
        prev = s.q.clone();
        data.forward();
        let step = measure(&model, &data, &robot, wall);
        steps.push(step);
        if step.lift > LIFT_M {
            break;
        }
    }
    let tip = steps.len() - 1;
    assert!(steps[tip].lift > LIFT_M, "the feet never tipped: {steps:?}");
    assert!(tip >= 2, "tipped at once: {steps:?}");
    let simulated = (steps[tip - 1].lean + steps[tip].lean) / 2.0;

    // The first zero crossing of the margin (linear in the lean between steps); if the feet
    // tipped before it, extrapolated from the last two steps with the soles down.
    let crossing = steps[..=tip]
        .windows(2)
        .find(|w| w[0].margin > 0.0 && w[1].margin <= 0.0)
        .map(|w| (w[0], w[1]))
        .unwrap_or((steps[tip - 2], steps[tip - 1]));
    let (a, b) = crossing;
    let predicted = a.lean + (b.lean - a.lean) * a.margin / (a.margin - b.margin);
    Outcome {
        predicted,
        simulated,
        toe,
        steps,
    }
}

#[test]
fn leaning_on_a_wall_the_feet_tip_where_the_gzmp_region_ends() {
    let mut outcomes = Vec::new();
    for hand_y in [-0.45, -0.55] {
        let o = lean_on_wall(hand_y);
        eprintln!(
            "hand at y = {hand_y} m: tip predicted at a lean of {:.4} m, simulated {:.4} m \
             ({:+.1} %); feet alone {:.3} m",
            o.predicted,
            o.simulated,
            100.0 * (o.simulated - o.predicted) / o.predicted,
            o.toe
        );
        // The hand holds the robot: beyond the toes the wall is touched, and the region
        // reaches well past the feet's own limit.
        assert!(
            o.steps
                .iter()
                .filter(|s| s.lean > o.toe)
                .all(|s| s.hand_contacts > 0),
            "{:?}",
            o.steps
        );
        assert!(o.predicted > 1.25 * o.toe, "{o:?}");
        // The simulated tip is where the GZMP region says, within 10 % of the lean …
        assert!(
            (o.simulated - o.predicted).abs() <= 0.10 * o.predicted,
            "predicted {:.4} m, simulated {:.4} m",
            o.predicted,
            o.simulated
        );
        // … which the feet's support polygon alone (the classic ZMP) misses by far.
        assert!((o.simulated - o.toe).abs() > 0.25 * o.simulated);
        outcomes.push(o);
    }
    // Moving the hand outwards brings the tip nearer, in the prediction and in the simulation.
    assert!(outcomes[1].predicted < outcomes[0].predicted);
    assert!(outcomes[1].simulated < outcomes[0].simulated);
}

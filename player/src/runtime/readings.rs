//! What the [`Sensors`] of a plant read at one instant, copied out: the observers (statistics,
//! the log) can then run on a thread of their own ([`super::observer_thread`]) while the plant
//! steps on, seeing exactly what they would have read off the plant itself.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_compiler::balance::{BalanceError, ConvexPolygon, Wrench};
use wbc_compiler::format::view3d::BodyPose;

use crate::plant::{ObjectTruth, Sensors, Truth};

/// One instant's sensor readings (and the simulation's truth), owned. Its buffers are kept
/// from one [`Readings::fill`] to the next: no allocation once they have grown.
#[derive(Debug, Clone)]
pub struct Readings {
    time: f64,
    period: f64,
    encoders: Vec<f64>,
    wrist: [Vector3<f64>; 2],
    wrist_mean: [Vector3<f64>; 2],
    feet: [Wrench; 2],
    support: ConvexPolygon,
    support_feet: Result<[bool; 2], BalanceError>,
    floor: f64,
    attitude: Matrix3<f64>,
    truth: Option<OwnedTruth>,
    scenery: Vec<BodyPose>,
}

/// [`Truth`] with its borrowed parts copied.
#[derive(Debug, Clone, Default)]
struct OwnedTruth {
    waist: Vector3<f64>,
    base: (Vector3<f64>, UnitQuaternion<f64>),
    com: Vector3<f64>,
    hands: [Vector3<f64>; 2],
    feet: [Vector3<f64>; 2],
    other_body_on_floor: Option<String>,
    object: Option<ObjectTruth>,
    qpos: Vec<f64>,
}

impl Readings {
    /// Empty readings for a robot with `nq` joints.
    pub fn new(nq: usize) -> Self {
        Self {
            time: 0.0,
            period: 0.0,
            encoders: vec![0.0; nq],
            wrist: [Vector3::zeros(); 2],
            wrist_mean: [Vector3::zeros(); 2],
            feet: [Wrench {
                point: Vector3::zeros(),
                force: Vector3::zeros(),
                moment: Vector3::zeros(),
            }; 2],
            support: ConvexPolygon::default(),
            support_feet: Ok([false; 2]),
            floor: 0.0,
            attitude: Matrix3::identity(),
            truth: None,
            scenery: Vec::new(),
        }
    }

    /// Reads everything `plant`'s sensors say now.
    pub fn fill(&mut self, plant: &dyn Sensors) {
        self.time = plant.time();
        self.period = plant.period();
        plant.encoders(&mut self.encoders);
        self.wrist = plant.wrist_forces();
        self.wrist_mean = plant.wrist_forces_mean();
        self.feet = plant.foot_wrenches();
        self.support_feet = plant.support_polygon(&mut self.support);
        self.floor = plant.floor_height();
        self.attitude = plant.base_attitude();
        let truth = plant.truth();
        match (truth.as_ref(), &mut self.truth) {
            (None, slot) => *slot = None,
            (Some(t), Some(o)) => o.copy(t),
            (Some(t), slot) => {
                let mut o = OwnedTruth::default();
                o.copy(t);
                *slot = Some(o);
            }
        }
        plant.scenery_poses(&mut self.scenery);
    }
}

impl OwnedTruth {
    fn copy(&mut self, t: &Truth) {
        self.waist = t.waist;
        self.base = t.base;
        self.com = t.com;
        self.hands = t.hands;
        self.feet = t.feet;
        match (t.other_body_on_floor, &mut self.other_body_on_floor) {
            (None, o) => *o = None,
            (Some(name), Some(o)) => {
                o.clear();
                o.push_str(name);
            }
            (Some(name), o) => *o = Some(name.to_string()),
        }
        self.object = t.object;
        self.qpos.clear();
        self.qpos.extend_from_slice(t.qpos);
    }
}

impl Sensors for Readings {
    fn time(&self) -> f64 {
        self.time
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn encoders(&self, q: &mut [f64]) {
        q.copy_from_slice(&self.encoders);
    }

    fn wrist_forces(&self) -> [Vector3<f64>; 2] {
        self.wrist
    }

    fn wrist_forces_mean(&self) -> [Vector3<f64>; 2] {
        self.wrist_mean
    }

    fn foot_wrenches(&self) -> [Wrench; 2] {
        self.feet
    }

    fn support_polygon(&self, out: &mut ConvexPolygon) -> Result<[bool; 2], BalanceError> {
        out.clone_from(&self.support);
        self.support_feet.clone()
    }

    fn floor_height(&self) -> f64 {
        self.floor
    }

    fn base_attitude(&self) -> Matrix3<f64> {
        self.attitude
    }

    fn truth(&self) -> Option<Truth<'_>> {
        self.truth.as_ref().map(|t| Truth {
            waist: t.waist,
            base: t.base,
            com: t.com,
            hands: t.hands,
            feet: t.feet,
            other_body_on_floor: t.other_body_on_floor.as_deref(),
            object: t.object,
            qpos: &t.qpos,
        })
    }

    fn scenery_poses(&self, out: &mut Vec<BodyPose>) {
        out.clone_from(&self.scenery);
    }
}

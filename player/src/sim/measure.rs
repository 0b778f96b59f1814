//! What the simulation measures on HRP-4: contact with the floor, the support polygon, the
//! sensors (foot and wrist force/torque), the ZMP.

use mujoco_rs::prelude::MjData;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use nalgebra::{Matrix3, Vector2, Vector3};
use wbc_compiler::balance::{BalanceError, ConvexPolygon, Wrench, zmp_on_plane};

use super::robot::{Foot, SimRobot};

pub use crate::runtime::balance::MIN_SUPPORT_FORCE_N;

fn mat3(m: &[f64; 9]) -> Matrix3<f64> {
    // MuJoCo stores 3×3 matrices row-major.
    Matrix3::from_row_slice(m)
}

/// Who touches the floor right now.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FloorContacts {
    /// Right, left foot in contact.
    pub feet: [bool; 2],
    /// A body other than a foot that touches the floor (a fall), if any.
    pub other_body: Option<usize>,
}

/// Scans MuJoCo's contact list for contacts with the floor.
pub fn floor_contacts<M: ModelType>(data: &MjData<M>, robot: &SimRobot) -> FloorContacts {
    let model = data.model();
    let bodies = model.geom_bodyid();
    let mut out = FloorContacts::default();
    for c in data.contact() {
        let (g1, g2) = (c.geom[0] as usize, c.geom[1] as usize);
        let other = if g1 == robot.floor_geom {
            g2
        } else if g2 == robot.floor_geom {
            g1
        } else {
            continue;
        };
        let body = bodies[other] as usize;
        if let Some(i) = robot.feet.iter().position(|f| f.sole_body == body) {
            out.feet[i] = true;
        } else if robot.is_robot_body[body] && !robot.is_foot_body[body] && out.other_body.is_none()
        {
            out.other_body = Some(body);
        }
    }
    out
}

/// The ground's wrench on the robot at one foot, from its force/torque sensor, in world
/// coordinates about the sensor's origin.
///
/// MuJoCo's force and torque sensors report what the parent body (the ankle) exerts on the
/// sensor's body (the massless sole plate), in the site frame; the sole plate is in balance, so
/// the ground's wrench on the robot is the opposite.
pub fn foot_wrench<M: ModelType>(data: &MjData<M>, foot: &Foot) -> Wrench {
    let s = data.sensordata();
    let r = mat3(&data.site_xmat()[foot.ft_site]);
    let f = Vector3::new(
        s[foot.force_adr],
        s[foot.force_adr + 1],
        s[foot.force_adr + 2],
    );
    let t = Vector3::new(
        s[foot.torque_adr],
        s[foot.torque_adr + 1],
        s[foot.torque_adr + 2],
    );
    Wrench {
        point: Vector3::from(data.site_xpos()[foot.ft_site]),
        force: -(r * f),
        moment: -(r * t),
    }
}

/// Height of the floor plane [m].
pub fn floor_height<M: ModelType>(data: &MjData<M>, robot: &SimRobot) -> f64 {
    data.geom_xpos()[robot.floor_geom][2]
}

/// The ZMP on the floor from both feet's force/torque sensors [m].
pub fn zmp_from_sensors<M: ModelType>(
    data: &MjData<M>,
    robot: &SimRobot,
) -> Result<Vector2<f64>, BalanceError> {
    let w = [
        foot_wrench(data, &robot.feet[0]),
        foot_wrench(data, &robot.feet[1]),
    ];
    zmp_on_plane(&w, floor_height(data, robot), MIN_SUPPORT_FORCE_N)
}

/// Total vertical ground force on both feet, from the sensors [N].
pub fn support_force<M: ModelType>(data: &MjData<M>, robot: &SimRobot) -> f64 {
    robot
        .feet
        .iter()
        .map(|f| foot_wrench(data, f).force.z)
        .sum()
}

/// The ZMP on the floor from MuJoCo's contact forces between the floor and the robot [m]
/// (a cross-check of [`zmp_from_sensors`]; a real robot has only the sensors).
pub fn zmp_from_contacts<M: ModelType>(
    data: &MjData<M>,
    robot: &SimRobot,
) -> Result<Vector2<f64>, BalanceError> {
    let mut f = Vector3::zeros();
    let mut n = Vector3::zeros();
    for (i, c) in data.contact().iter().enumerate() {
        let sign = if c.geom[0] as usize == robot.floor_geom {
            1.0 // the contact normal points from geom 1 (floor) to geom 2 (robot)
        } else if c.geom[1] as usize == robot.floor_geom {
            -1.0
        } else {
            continue;
        };
        let local = data.contact_force(i);
        // Rows of the contact frame are its axes (normal first) in world coordinates.
        let frame = mat3(&c.frame);
        let force = sign * frame.transpose() * Vector3::new(local[0], local[1], local[2]);
        let p = Vector3::from(c.pos);
        f += force;
        n += p.cross(&force);
    }
    let w = Wrench {
        point: Vector3::zeros(),
        force: f,
        moment: n,
    };
    zmp_on_plane(&[w], floor_height(data, robot), MIN_SUPPORT_FORCE_N)
}

/// The support polygon: convex hull of the bottom corners of the soles in contact, projected
/// on the floor. Writes into `out`, reusing its storage.
pub fn support_polygon<M: ModelType>(
    data: &MjData<M>,
    robot: &SimRobot,
    in_contact: [bool; 2],
    out: &mut ConvexPolygon,
) -> Result<(), BalanceError> {
    let size = data.model().geom_size();
    let mut corners = [Vector2::zeros(); 8];
    let mut n = 0;
    for (foot, _) in robot.feet.iter().zip(in_contact).filter(|(_, c)| *c) {
        let centre = Vector3::from(data.geom_xpos()[foot.geom]);
        let r = mat3(&data.geom_xmat()[foot.geom]);
        let [sx, sy, sz] = size[foot.geom];
        for (dx, dy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
            corners[n] = (centre + r * Vector3::new(dx * sx, dy * sy, -sz)).xy();
            n += 1;
        }
    }
    out.set_hull(&corners[..n])
}

/// The wrist force/torque sensors of the right and the left hand.
#[derive(Debug, Clone, Copy)]
pub struct WristSensors {
    /// Per hand: (sensor data address, sensor site, mass of the hand below the sensor [kg]).
    sensors: [Option<(usize, usize, f64)>; 2],
    gravity: Vector3<f64>,
}

impl WristSensors {
    /// The sensors `r_wrist_force` and `l_wrist_force` on the bodies `r_wrist`, `l_wrist`;
    /// a hand without them reads no force.
    pub fn resolve(model: &mujoco_rs::prelude::MjModel) -> Self {
        use mujoco_rs::prelude::MjtObjBase;
        let sensors = [("r_wrist_force", "r_wrist"), ("l_wrist_force", "l_wrist")].map(|(s, b)| {
            let sensor = model.name_to_id(MjtObjBase::mjOBJ_SENSOR, s)?;
            let site = model.sensor_objid()[sensor] as usize;
            let body = model.name_to_id(MjtObjBase::mjOBJ_BODY, b)?;
            Some((
                model.sensor_adr()[sensor] as usize,
                site,
                model.body_subtreemass()[body],
            ))
        });
        Self {
            sensors,
            gravity: Vector3::from(model.ffi().opt.gravity),
        }
    }

    /// The mass below hand `i`'s sensor [kg] (0 without a sensor).
    pub fn hand_mass_kg(&self, i: usize) -> f64 {
        self.sensors[i].map_or(0.0, |s| s.2)
    }

    /// What each hand exerts on what it touches, in world coordinates [N]: the sensor's force
    /// (the forearm's on the hand) plus the weight of the hand below it. The hand's own inertia,
    /// m a, is not taken off.
    pub fn forces<M: ModelType>(&self, data: &MjData<M>) -> [Vector3<f64>; 2] {
        self.sensors.map(|s| {
            s.map_or(Vector3::zeros(), |(adr, site, m_hand)| {
                let sd = data.sensordata();
                let r = mat3(&data.site_xmat()[site]);
                r * Vector3::new(sd[adr], sd[adr + 1], sd[adr + 2]) + self.gravity * m_hand
            })
        })
    }
}

//! The scenes' objects and what they do each step: a box that slides (with or without a
//! measuring plate), a door with a magnetic latch and a hook, a cart the hands hold. Their
//! behaviour lives here, not in the play loop: the loop only sends commands and steps the
//! plant.

use mujoco_rs::prelude::MjData;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use nalgebra::Vector3;

use crate::plant::{Command, ObjectTruth};

/// The latch's holding force (thesis §6.2.2: 1.5 kgf) [N].
pub const LATCH_FORCE_N: f64 = 1.5 * wbc_model::G;
/// The opening gap over which the latch force falls by e [m].
pub const LATCH_DECAY_M: f64 = 0.003;

/// A box on three slide joints (`push_box`, `force_sensor`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingBox {
    /// Its body.
    pub body: usize,
    /// Its slides' (x, y, z) address in qpos.
    pub qpos_adr: usize,
    /// Where its body starts [m].
    pub start: Vector3<f64>,
    /// The measuring plate's force sensor, its address in `sensordata` (`force_sensor`).
    pub sensor_adr: Option<usize>,
}

/// A door on a vertical hinge, with a latch and a hook on the right hand (`fridge`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Door {
    /// The handle's body.
    pub handle: usize,
    /// Where the handle starts [m].
    pub start: Vector3<f64>,
    /// The hinge's address in qpos.
    pub qpos_adr: usize,
    /// The hinge's degree of freedom.
    pub dof_adr: usize,
    /// The hook: an equality constraint between the right hand and the handle.
    pub hook: usize,
    /// Distance from the hinge to the handle [m].
    pub hinge_radius: f64,
    /// +1 when the door opens towards positive hinge angles, −1 otherwise.
    pub opening: f64,
    /// Whether the hook holds the handle.
    pub hooked: bool,
    /// The latch's holding force [N] ([`LATCH_FORCE_N`] unless `wbc play --latch-force`).
    pub latch_n: f64,
}

/// A wheeled cart rolling along x, its handle held by both hands (`cart`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cart {
    /// Its body.
    pub body: usize,
    /// Its roll's (x), then its grips' (z, y each) address in qpos.
    pub qpos_adr: usize,
    /// Where its body starts [m].
    pub start: Vector3<f64>,
    /// The grips (right, left): equality constraints between the hands and the handle.
    pub grips: [usize; 2],
    /// Whether each grip holds the handle now.
    pub held: [bool; 2],
}

/// What a scene holds besides the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneObject {
    /// A box.
    Box(SlidingBox),
    /// A door.
    Door(Door),
    /// A cart.
    Cart(Cart),
}

impl SceneObject {
    /// Reacts to the robot's command: the door's hook engages when the right hand grasps (and
    /// stays); a cart's grips close while the hands grasp and open when they let go.
    pub fn on_command<M: ModelType>(&mut self, data: &mut MjData<M>, cmd: &Command) {
        match self {
            Self::Door(d) if !d.hooked && cmd.grasp[0] => {
                data.eq_active_mut()[d.hook] = true;
                d.hooked = true;
            }
            Self::Cart(c) => {
                for (i, &grasp) in cmd.grasp.iter().enumerate() {
                    if grasp != c.held[i] {
                        data.eq_active_mut()[c.grips[i]] = grasp;
                        c.held[i] = grasp;
                    }
                }
            }
            _ => {}
        }
    }

    /// Before each physics step: the latch's closing force at the handle, fading as the door
    /// opens.
    pub fn before_step<M: ModelType>(&self, data: &mut MjData<M>) {
        if let Self::Door(d) = self {
            let gap = (d.opening * data.qpos()[d.qpos_adr]).max(0.0) * d.hinge_radius;
            data.qfrc_applied_mut()[d.dof_adr] =
                -d.opening * d.latch_n * (-gap / LATCH_DECAY_M).exp() * d.hinge_radius;
        }
    }

    /// Its state now.
    pub fn observe<M: ModelType>(&self, data: &MjData<M>) -> ObjectTruth {
        match self {
            Self::Box(b) => {
                let pos = Vector3::from(data.xpos()[b.body]);
                ObjectTruth {
                    pos,
                    displacement: pos.x - b.start.x,
                    door_angle_deg: None,
                    // The sensor reads what the box exerts on the plate: the opposite goes in.
                    sensor_force_n: b.sensor_adr.map(|adr| -data.sensordata()[adr]),
                }
            }
            Self::Door(d) => {
                let pos = Vector3::from(data.xpos()[d.handle]);
                ObjectTruth {
                    pos,
                    displacement: (pos - d.start).norm(),
                    door_angle_deg: Some((d.opening * data.qpos()[d.qpos_adr]).to_degrees()),
                    sensor_force_n: None,
                }
            }
            Self::Cart(c) => {
                let pos = Vector3::from(data.xpos()[c.body]);
                ObjectTruth {
                    pos,
                    // Pulled: towards the robot, −x.
                    displacement: c.start.x - pos.x,
                    door_angle_deg: None,
                    sensor_force_n: None,
                }
            }
        }
    }

    /// Resets its joints to the placed pose (the robot's key frame knows nothing of them):
    /// its positions (the box's three slides, the door's hinge and handle's two, the cart's
    /// roll and its grips' four) from its first joint's at zero. (Resetting the data opens the
    /// grips: their model default.)
    pub fn reset<M: ModelType>(&self, data: &mut MjData<M>) {
        let (adr, n) = match self {
            Self::Box(b) => (b.qpos_adr, 3),
            Self::Door(d) => (d.qpos_adr, 3),
            Self::Cart(c) => (c.qpos_adr, 5),
        };
        for i in 0..n {
            data.qpos_mut()[adr + i] = 0.0;
        }
    }
}

//! wbc's robot model, shared by the planner and the runtime: an immutable [`RobotModel`]
//! (kinematic tree, joint limits, inertias) and the per-cycle [`RobotState`] (base pose, joint
//! angles), read from the same MJCF file MuJoCo simulates ([`mjcf`]), with the algorithms over
//! them as free functions, as in Pinocchio. Pure Rust, no MuJoCo.
//!
//! - [`mjcf`]: our MJCF-subset reader.
//! - [`kinematics`]: forward kinematics, Jacobians, the momentum matrices of RMC.
//! - [`ik`]: closed-form arm (7-DoF, arm angle) and leg (6-DoF) IK, and the iterative baseline.
//! - [`input`]: reading the files a user names (regular files only, capped in size).
//! - [`number`]: floats in messages, short (`1e-300`, not 300 digits).
//! - [`assets`]: the bundled HRP-4 model and scenes, compiled into the binary.
//! - [`workloads`]: seeded IK problems and whole-body states, shared by benches and tests.
//!
//! Conventions: lengths in metres, angles in radians, masses in kilograms, inertias in kg m²;
//! world frame z up. Links are ordered parent before child, link 0 is the floating base.

pub mod assets;
pub mod ik;
pub mod input;
pub mod kinematics;
pub mod mjcf;
pub mod number;
mod state;
pub mod workloads;

use nalgebra::{Matrix3, Vector3};

pub use mjcf::MjcfError;
pub use state::RobotState;

/// Standard gravity g [m/s²]: the one value the planner, the balance analysis and the
/// controller use.
pub const G: f64 = 9.80665;

/// A rigid body of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Body name in the MJCF file.
    pub name: String,
    /// Parent link; `None` for the floating base.
    pub parent: Option<usize>,
    /// The hinge joint between this link and its parent; `None` if welded (or the base).
    pub joint: Option<usize>,
    /// Position of the link frame in the parent's frame at zero joint angle [m].
    pub pos: Vector3<f64>,
    /// Orientation of the link frame in the parent's frame at zero joint angle.
    pub rot: Matrix3<f64>,
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in the link frame [kg m²].
    pub inertia: Matrix3<f64>,
}

/// A hinge joint. Joint `i` is `q[i]` of [`RobotState`] and `qpos[7 + i]` in MuJoCo.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// The link it moves.
    pub link: usize,
    /// Rotation axis in the link frame (unit).
    pub axis: Vector3<f64>,
    /// Lower position limit [rad].
    pub lower: f64,
    /// Upper position limit [rad].
    pub upper: f64,
    /// Velocity limit [rad/s]; infinite when the model gives none.
    pub velocity_limit: f64,
    /// Effort limit [N m]; infinite when the model gives none.
    pub effort_limit: f64,
    /// Stiffness of the joint's position servo, k_p [N m/rad]; 0 when no servo drives it.
    pub servo_kp: f64,
}

/// A named frame attached to a link (sole, hand, sensor).
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Site name.
    pub name: String,
    /// The link it is attached to.
    pub link: usize,
    /// Position in the link frame [m].
    pub pos: Vector3<f64>,
    /// Orientation in the link frame.
    pub rot: Matrix3<f64>,
}

/// A box geom (the soles' contact boxes), as the planner needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxGeom {
    /// Geom name.
    pub name: String,
    /// The link it is attached to.
    pub link: usize,
    /// Centre in the link frame [m].
    pub pos: Vector3<f64>,
    /// Orientation in the link frame.
    pub rot: Matrix3<f64>,
    /// Half sizes [m].
    pub half: Vector3<f64>,
}

/// A geom's shape, with MuJoCo's sizes: half sizes, radii, half lengths along the geom's z
/// [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A box of these half sizes.
    Box {
        /// Half sizes along x, y, z [m].
        half: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Radius [m].
        radius: f64,
    },
    /// A capsule: a cylinder along z with hemispherical caps.
    Capsule {
        /// Radius [m].
        radius: f64,
        /// Half length of the cylinder part [m].
        half_length: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius [m].
        radius: f64,
        /// Half length [m].
        half_length: f64,
    },
}

/// A geom of the robot, as the 3D views draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    /// The link it is attached to.
    pub link: usize,
    /// Centre in the link frame [m].
    pub pos: Vector3<f64>,
    /// Orientation in the link frame (a capsule's or cylinder's axis is its z).
    pub rot: Matrix3<f64>,
    /// Shape and size.
    pub shape: Shape,
    /// Colour, red green blue alpha in [0, 1].
    pub rgba: [f64; 4],
}

/// A named key frame: MuJoCo's `qpos` layout (base position, base quaternion w x y z, joints).
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframe {
    /// Key name.
    pub name: String,
    /// Generalized coordinates.
    pub qpos: Vec<f64>,
}

/// The immutable robot model.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    /// Model name.
    pub name: String,
    /// Links, parent before child; link 0 is the floating base.
    pub links: Vec<Link>,
    /// Hinge joints, in MJCF document order (= MuJoCo's qpos order).
    pub joints: Vec<Joint>,
    /// Sites, in document order.
    pub sites: Vec<Site>,
    /// Named box geoms, in document order.
    pub boxes: Vec<BoxGeom>,
    /// Every box, sphere, capsule and cylinder geom, in document order (planes, meshes and
    /// other shapes are not read).
    pub geoms: Vec<Geom>,
    /// Key frames, in document order.
    pub keyframes: Vec<Keyframe>,
    /// Total mass [kg].
    pub mass: f64,
}

impl RobotModel {
    /// Number of joints `n` (the floating base not counted).
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Degrees of freedom with the floating base: `6 + n`.
    pub fn nv(&self) -> usize {
        6 + self.joints.len()
    }

    /// Index of the link named `name`.
    pub fn link_id(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint named `name`.
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The key frame named `name`.
    pub fn keyframe(&self, name: &str) -> Option<&Keyframe> {
        self.keyframes.iter().find(|k| k.name == name)
    }

    /// Index of the site named `name`.
    pub fn site_id(&self, name: &str) -> Option<usize> {
        self.sites.iter().position(|s| s.name == name)
    }

    /// Whether link `ancestor` is `link` or lies on its path to the base.
    pub fn is_ancestor(&self, ancestor: usize, mut link: usize) -> bool {
        loop {
            if link == ancestor {
                return true;
            }
            match self.links[link].parent {
                Some(p) => link = p,
                None => return false,
            }
        }
    }
}

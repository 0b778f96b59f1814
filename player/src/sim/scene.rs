//! The scenes of `wbc play` and `wbc render`: which MJCF file, and where its object goes.
//!
//! The object is placed from the task: the box's near face where the hands' fronts are at the
//! planned contact, the door's hinge at the task's hinge point with the handle at the contact.
//! Its mass and friction (the box) are set on the model before any data is made from it.

use mujoco_rs::prelude::{MjData, MjModel, MjtObjBase};
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use nalgebra::{Matrix3, Vector3};
use wbc_compiler::task::{TaskKind, TaskSpec};

use super::error::PlayError;
use super::objects::{Cart, Door, SceneObject, SlidingBox};
use super::{SimError, need};
use wbc_model::assets::{self, Asset};
use wbc_model::{RobotModel, RobotState};

/// The scenes `wbc play` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scene {
    /// A box on the floor (`models/scene_push_box.xml`).
    PushBox,
    /// A fridge door with a magnetic latch and a hook on the right hand.
    Fridge,
    /// A 10 kg box with a force sensor behind the pushed plate.
    ForceSensor,
    /// The bare floor.
    Floor,
    /// A wheeled cart whose handle both hands hold (`models/scene_cart.xml`).
    Cart,
}

impl Scene {
    /// Names the CLI takes.
    pub const NAMES: [&'static str; 5] = ["push_box", "fridge", "force_sensor", "floor", "cart"];

    /// From its CLI name.
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        Ok(match name {
            "push_box" => Self::PushBox,
            "fridge" => Self::Fridge,
            "force_sensor" => Self::ForceSensor,
            "floor" => Self::Floor,
            "cart" => Self::Cart,
            _ => {
                return Err(SimError::Unknown {
                    field: "--scene",
                    value: name.to_string(),
                    allowed: Self::NAMES.join(", "),
                });
            }
        })
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::PushBox => "push_box",
            Self::Fridge => "fridge",
            Self::ForceSensor => "force_sensor",
            Self::Floor => "floor",
            Self::Cart => "cart",
        }
    }

    /// Why this scene cannot play the task `spec`, if it cannot: the cart's handle is for
    /// pulls, the fridge's door for pulls along an `[arc]` (a push there touches nothing).
    pub fn refuses(self, spec: &TaskSpec) -> Option<&'static str> {
        match (self, spec.kind) {
            (Self::Cart, TaskKind::Push) => Some(
                "the cart scene plays pulls (the hands grip its handle); a push plays against push_box",
            ),
            (Self::Fridge, TaskKind::Push) => Some(
                "the fridge scene plays pulls along an [arc] (a hand hooks the door's handle); a push plays against push_box",
            ),
            (Self::Fridge, TaskKind::Pull) if spec.arc.is_none() => Some(
                "the fridge scene plays pulls along an [arc] (the door swings on its hinge); a straight pull plays against cart",
            ),
            _ => None,
        }
    }

    /// The scene for a task: a pull along an `[arc]` plays against the fridge's door, a
    /// straight pull against the cart, a push against the box.
    pub fn for_task(spec: &TaskSpec) -> Self {
        match spec.kind {
            TaskKind::Pull if spec.arc.is_some() => Self::Fridge,
            TaskKind::Pull => Self::Cart,
            TaskKind::Push => Self::PushBox,
        }
    }

    /// Whether the scene's object has the task's mass and friction (a box, the cart).
    pub fn weighs_object(self) -> bool {
        matches!(self, Self::PushBox | Self::ForceSensor | Self::Cart)
    }

    pub(crate) fn asset(self) -> Asset {
        match self {
            Self::PushBox => assets::SCENE_PUSH_BOX,
            Self::Fridge => assets::SCENE_FRIDGE,
            Self::ForceSensor => assets::SCENE_FORCE_SENSOR,
            Self::Floor => assets::SCENE_FLOOR,
            Self::Cart => assets::SCENE_CART,
        }
    }
}

/// The box's mass at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectMass {
    /// A mass [kg].
    Kg(f64),
    /// Fixed to the floor (`inf`).
    Fixed,
}

impl ObjectMass {
    /// The mass [kg]; `None` when fixed.
    pub fn kg(self) -> Option<f64> {
        match self {
            Self::Kg(m) => Some(m),
            Self::Fixed => None,
        }
    }
}

/// Largest box mass accepted [kg] (heavier: use `inf`).
pub const MAX_OBJECT_MASS_KG: f64 = 1000.0;
/// [`need`] for the scene's object.
fn need_object(
    model: &MjModel,
    kind: MjtObjBase,
    label: &'static str,
    name: &str,
) -> Result<usize, SimError> {
    need(model, kind, label, name, "the scene's object")
}

/// How far ahead of the hand site the hand's geoms reach along `forward` (world) when the
/// hand has orientation `rot` [m]: where the box face must be for the site to be the contact.
fn hand_reach(
    model: &MjModel,
    wrist_body: usize,
    site: usize,
    rot: &Matrix3<f64>,
    forward: &Vector3<f64>,
) -> f64 {
    let mut data = model.make_data();
    data.forward();
    let site_pos = Vector3::from(data.site_xpos()[site]);
    let site_rot = Matrix3::from_row_slice(&data.site_xmat()[site]);
    // The forward direction in the site frame at the planned orientation.
    let f_site = site_rot * (rot.transpose() * forward);
    let parent = model.body_parentid();
    let in_hand = |mut b: usize| loop {
        if b == wrist_body {
            return true;
        }
        if b == 0 {
            return false;
        }
        b = parent[b] as usize;
    };
    let (types, sizes, bodies) = (model.geom_type(), model.geom_size(), model.geom_bodyid());
    let mut reach: f64 = 0.0;
    for g in 0..model.ffi().ngeom as usize {
        // Only what touches: geoms that collide with the world.
        if !in_hand(bodies[g] as usize)
            || (model.geom_contype()[g] == 0 && model.geom_conaffinity()[g] == 0)
        {
            continue;
        }
        let c = Vector3::from(data.geom_xpos()[g]) - site_pos;
        let r = Matrix3::from_row_slice(&data.geom_xmat()[g]);
        let [sx, sy, sz] = sizes[g];
        // The support of the geom along f_site (boxes and capsules; others by their bound).
        let axis_local = r.transpose() * f_site;
        let support = match types[g] {
            mujoco_rs::wrappers::mj_model::MjtGeomBase::mjGEOM_BOX => {
                sx * axis_local.x.abs() + sy * axis_local.y.abs() + sz * axis_local.z.abs()
            }
            mujoco_rs::wrappers::mj_model::MjtGeomBase::mjGEOM_CAPSULE => {
                sx + sy * axis_local.z.abs()
            }
            _ => sx.max(sy).max(sz),
        };
        reach = reach.max(c.dot(&f_site) + support);
    }
    reach
}

/// A scene ready to simulate: its model with the object placed and configured.
pub struct SceneSetup {
    /// The scene.
    pub scene: Scene,
    /// The model.
    pub model: MjModel,
    /// The object, when the scene has one.
    pub object: Option<SceneObject>,
    /// The box's mass [kg] (`None`: fixed, or no box).
    pub object_mass: Option<f64>,
    /// Box–floor friction coefficient (`None`: no box).
    pub friction: Option<f64>,
}

impl SceneSetup {
    /// Whether pictures should look from the robot's left: a door hinged on its right swings
    /// open towards a camera on the right.
    pub fn camera_from_left(&self, spec: &TaskSpec) -> bool {
        self.scene == Scene::Fridge && spec.arc.as_ref().is_some_and(|a| a.hinge_m[1] < 0.0)
    }
}

/// Loads `scene` and places its object for the task `spec`, with the box's mass and friction
/// (`None`: the task's).
pub fn prepare(
    spec: &TaskSpec,
    scene: Scene,
    object_mass_arg: Option<ObjectMass>,
    friction_arg: Option<f64>,
) -> Result<SceneSetup, PlayError> {
    if let Some(why) = scene.refuses(spec) {
        return Err(PlayError::Incompatible(why.into()));
    }
    let model = super::load::load_bundled(scene.asset())?;
    prepare_loaded(model, spec, scene, object_mass_arg, friction_arg)
}

/// The bare floor, for a motion with no object (a kick).
pub fn prepare_floor() -> Result<SceneSetup, SimError> {
    Ok(SceneSetup {
        scene: Scene::Floor,
        model: super::load::load_bundled(Scene::Floor.asset())?,
        object: None,
        object_mass: None,
        friction: None,
    })
}

/// [`prepare`] on a model already loaded from `scene` (and perhaps adjusted, as the probe's is).
pub fn prepare_loaded(
    mut model: MjModel,
    spec: &TaskSpec,
    scene: Scene,
    object_mass_arg: Option<ObjectMass>,
    friction_arg: Option<f64>,
) -> Result<SceneSetup, PlayError> {
    // The object: placed where the task plans the contact, given its mass and friction.
    let (object, object_mass, friction) = match scene {
        Scene::PushBox | Scene::ForceSensor => {
            let mass = object_mass_arg.unwrap_or(ObjectMass::Kg(spec.object.mass_kg));
            let mu = friction_arg.unwrap_or(spec.object.friction);
            let b = place_box(&mut model, spec, mass, mu)?;
            (Some(SceneObject::Box(b)), mass.kg(), Some(mu))
        }
        Scene::Fridge => (
            Some(SceneObject::Door(place_door(&mut model, spec)?)),
            None,
            None,
        ),
        Scene::Cart => {
            let mass = object_mass_arg.unwrap_or(ObjectMass::Kg(spec.object.mass_kg));
            let mu = friction_arg.unwrap_or(spec.object.friction);
            let c = place_cart(&mut model, spec, mass, mu)?;
            (Some(SceneObject::Cart(c)), mass.kg(), Some(mu))
        }
        Scene::Floor => (None, None, None),
    };
    Ok(SceneSetup {
        scene,
        model,
        object,
        object_mass,
        friction,
    })
}

/// The box with its near face where the hands' fronts are at the planned contact, of `mass`
/// and friction `mu` (on the model's arrays, before any data is made from it).
fn place_box(
    model: &mut MjModel,
    spec: &TaskSpec,
    mass: ObjectMass,
    mu: f64,
) -> Result<SlidingBox, SimError> {
    let body = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "object")?;
    let geom = need_object(model, MjtObjBase::mjOBJ_GEOM, "geom", "object")?;
    let jx = need_object(model, MjtObjBase::mjOBJ_JOINT, "joint", "object_x")?;
    let jy = need_object(model, MjtObjBase::mjOBJ_JOINT, "joint", "object_y")?;
    // Where the hands' fronts are at the contact.
    let contact_rot = plan_contact_rot(spec, &RobotModel::hrp4());
    let forward = Vector3::new(spec.kind.sign(), 0.0, 0.0);
    let wrist = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "r_wrist")?;
    let site = need_object(model, MjtObjBase::mjOBJ_SITE, "site", "r_hand")?;
    let reach = hand_reach(model, wrist, site, &contact_rot, &forward);
    let half = model.geom_size()[geom];
    let plate = model
        .name_to_id(MjtObjBase::mjOBJ_GEOM, "object_plate")
        .map(|g| {
            let p = model.geom_size()[g][0];
            let b = model.body_pos()[model.geom_bodyid()[g] as usize];
            -b[0] - half[0] + p // the plate's front beyond the box face
        })
        .unwrap_or(0.0);
    let face_x = spec.hands.contact_x_m + reach;
    let centre = Vector3::new(face_x + half[0] + plate, 0.0, half[2]);
    model.body_pos_mut()[body] = [centre.x, centre.y, centre.z];
    // Coulomb friction μ M g on the box's slides (Eq. 63: static = dynamic), as dry friction
    // of its x and y joints: its floor contact carries only the normal force (condim 1 in the
    // scene), and the frictionless palms push it horizontally, so its normal load is its
    // weight. The floor contact's friction, taken at four corners, came in 1 ms impulses while
    // it slid: 0.57 N of wrist force chatter on push_box_10kg against 0.16 N.
    weigh(model, spec, body, &[jx, jy], (mass, mu));
    let sensor_adr = model
        .name_to_id(MjtObjBase::mjOBJ_SENSOR, "object_force")
        .map(|s| model.sensor_adr()[s] as usize);
    Ok(SlidingBox {
        body,
        qpos_adr: model.jnt_qposadr()[jx] as usize,
        start: centre,
        sensor_adr,
    })
}

/// The object's `mass` (its inertia scaled with it) and Coulomb friction `mu` M g on its
/// `slides` (dry friction); fixed, the slides' ranges closed.
fn weigh(
    model: &mut MjModel,
    spec: &TaskSpec,
    body: usize,
    slides: &[usize],
    (mass, mu): (ObjectMass, f64),
) {
    let m = mass.kg().unwrap_or(spec.object.mass_kg);
    let m0 = model.body_mass()[body];
    model.body_mass_mut()[body] = m;
    let scale = m / m0;
    for v in model.body_inertia_mut()[body].iter_mut() {
        *v *= scale;
    }
    let g = -model.opt().gravity[2];
    for &j in slides {
        let dof = model.jnt_dofadr()[j] as usize;
        model.dof_frictionloss_mut()[dof] = mu * m * g;
    }
    // MuJoCo keeps the inertia of "simple" dofs (the slides) as a constant computed when the
    // model was compiled (dof_M0): without recomputing the constants, the object would weigh
    // its new mass but move with its old inertia.
    if scale != 1.0 {
        set_const(model);
    }
    if mass == ObjectMass::Fixed {
        // Fixed to the floor: the slide joints' ranges closed.
        for &j in slides {
            model.jnt_range_mut()[j] = [0.0, 0.0];
        }
    }
}

/// The cart with its grips where the task plans the hands' contact (the handle raised to the
/// hands' height, its posts stretched to it), of `mass` and rolling resistance `mu` M g.
fn place_cart(
    model: &mut MjModel,
    spec: &TaskSpec,
    mass: ObjectMass,
    mu: f64,
) -> Result<Cart, SimError> {
    let body = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "cart")?;
    let handle = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "cart_handle")?;
    let jx = need_object(model, MjtObjBase::mjOBJ_JOINT, "joint", "cart_x")?;
    let grips = [
        need_object(model, MjtObjBase::mjOBJ_EQUALITY, "equality", "grip_r")?,
        need_object(model, MjtObjBase::mjOBJ_EQUALITY, "equality", "grip_l")?,
    ];
    let grip_bodies = [
        need_object(model, MjtObjBase::mjOBJ_BODY, "body", "cart_grip_r")?,
        need_object(model, MjtObjBase::mjOBJ_BODY, "body", "cart_grip_l")?,
    ];
    let posts = [
        need_object(model, MjtObjBase::mjOBJ_GEOM, "geom", "cart_post_r")?,
        need_object(model, MjtObjBase::mjOBJ_GEOM, "geom", "cart_post_l")?,
    ];
    let basket = need_object(model, MjtObjBase::mjOBJ_GEOM, "geom", "cart")?;
    // The hands' planned contact points, as the door's handle takes them.
    let y_mid = spec.stance.zmp_m.map_or(0.0, |z| z[1]);
    let (w, h) = (spec.hands.half_width_m, spec.hands.height_m);
    let start = Vector3::new(spec.hands.contact_x_m, y_mid, 0.0);
    model.body_pos_mut()[body] = [start.x, start.y, 0.0];
    model.body_pos_mut()[handle] = [0.0, 0.0, h];
    model.body_pos_mut()[grip_bodies[0]] = [0.0, -w, 0.0];
    model.body_pos_mut()[grip_bodies[1]] = [0.0, w, 0.0];
    // The posts from the basket's top up to the handle.
    let top = model.geom_pos()[basket][2] + model.geom_size()[basket][2];
    for p in posts {
        let half = (0.5 * (h - top)).max(0.01);
        model.geom_pos_mut()[p][2] = top + half;
        model.geom_size_mut()[p][1] = half;
    }
    weigh(model, spec, body, &[jx], (mass, mu));
    Ok(Cart {
        body,
        qpos_adr: model.jnt_qposadr()[jx] as usize,
        start,
        grips,
        held: [false; 2],
    })
}

/// The door hinged at the task's hinge point, its handle at the planned contact, opening the
/// way the plan turns it.
fn place_door(model: &mut MjModel, spec: &TaskSpec) -> Result<Door, PlayError> {
    let arc = spec.arc.as_ref().ok_or_else(|| {
        PlayError::Incompatible(Scene::Fridge.refuses(spec).unwrap_or("no [arc]").into())
    })?;
    // +1 when the door opens towards positive hinge angles.
    let opening = arc.angle_rad.signum();
    let body = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "door")?;
    let handle = need_object(model, MjtObjBase::mjOBJ_BODY, "body", "handle")?;
    let hinge = need_object(model, MjtObjBase::mjOBJ_JOINT, "joint", "door_hinge")?;
    let hook = need_object(model, MjtObjBase::mjOBJ_EQUALITY, "equality", "hook")?;
    let y_hand = spec.stance.zmp_m.map_or(0.0, |z| z[1]) - spec.hands.half_width_m;
    let panel = need_object(model, MjtObjBase::mjOBJ_GEOM, "geom", "door")?;
    model.body_pos_mut()[body] = [arc.hinge_m[0], arc.hinge_m[1], 0.0];
    // The door opens the way the plan turns it; closed is the range's end at 0.
    model.jnt_range_mut()[hinge] = if opening > 0.0 {
        [0.0, 1.6]
    } else {
        [-1.6, 0.0]
    };
    // The panel spans from the hinge to a little past the handle, behind it.
    let dy = y_hand - arc.hinge_m[1];
    model.geom_pos_mut()[panel][1] = 0.6 * dy;
    model.geom_size_mut()[panel][1] = 0.6 * dy.abs();
    model.body_pos_mut()[handle] = [
        spec.hands.contact_x_m - arc.hinge_m[0],
        y_hand - arc.hinge_m[1],
        spec.hands.height_m,
    ];
    let hinge_radius = ((spec.hands.contact_x_m - arc.hinge_m[0]).powi(2)
        + (y_hand - arc.hinge_m[1]).powi(2))
    .sqrt();
    Ok(Door {
        handle,
        start: Vector3::new(spec.hands.contact_x_m, y_hand, spec.hands.height_m),
        qpos_adr: model.jnt_qposadr()[hinge] as usize,
        dof_adr: model.jnt_dofadr()[hinge] as usize,
        hook,
        hinge_radius,
        opening,
        hooked: false,
        latch_n: super::objects::LATCH_FORCE_N,
    })
}

/// The key frame named `key`.
pub fn key_id(model: &MjModel, key: &str) -> Result<usize, SimError> {
    need(
        model,
        MjtObjBase::mjOBJ_KEY,
        "key frame",
        key,
        "the start posture",
    )
}

/// Resets `data` to key frame `key_id` (named `key`) with the object at its placed pose.
pub fn reset<M: ModelType>(
    data: &mut MjData<M>,
    key_id: usize,
    key: &str,
    object: Option<&SceneObject>,
) -> Result<(), SimError> {
    data.reset_keyframe(key_id).map_err(|e| SimError::Load {
        path: format!("key frame '{key}'"),
        message: e.to_string(),
    })?;
    if let Some(o) = object {
        o.reset(data);
    }
    data.forward();
    Ok(())
}

/// The hands' planned orientation at the contact (as `wbc compile` plans it): the key frame's
/// right hand turned by `hands.pitch_rad` about y.
fn plan_contact_rot(spec: &TaskSpec, model: &RobotModel) -> Matrix3<f64> {
    let mut kin = wbc_model::kinematics::KinematicsData::new(model);
    let r0 = model
        .keyframe(&spec.initial_key)
        .and_then(|k| RobotState::from_qpos(model, &k.qpos))
        .map(|s| {
            wbc_model::kinematics::forward_kinematics(model, &s, &mut kin);
            let site = model.site_id("r_hand").unwrap_or(0);
            wbc_model::kinematics::site_pose(model, &kin, site).1
        })
        .unwrap_or_else(Matrix3::identity);
    let pitch = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), spec.hands.pitch_rad);
    pitch.matrix() * r0
}

/// Recomputes the model's constants that depend on its masses (`mj_setConst`): after a body's
/// mass or inertia changes, MuJoCo would otherwise keep the old inertia for simple dofs.
pub fn set_const(model: &mut MjModel) {
    use mujoco_rs::mujoco_c::{mj_deleteData, mj_makeData, mj_setConst};
    // SAFETY: the pointers come from a live model; the scratch data is made from it, used
    // once and freed here; no Rust reference to the model's arrays is alive meanwhile.
    unsafe {
        let m = model.ffi_mut() as *mut _;
        let d = mj_makeData(m);
        if !d.is_null() {
            mj_setConst(m, d);
            mj_deleteData(d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(name: &str) -> TaskSpec {
        let path = format!("{}/../tasks/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        TaskSpec::from_toml(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
    }

    #[test]
    fn a_scene_refuses_the_tasks_its_object_cannot_take() {
        let (push, door, cart) = (
            task("push_box_10kg"),
            task("pull_fridge_door"),
            task("pull_walk_cart"),
        );
        for (scene, spec) in [
            (Scene::PushBox, &push),
            (Scene::Fridge, &door),
            (Scene::Cart, &cart),
            (Scene::Floor, &push),
        ] {
            assert_eq!(scene.refuses(spec), None, "{}", scene.name());
            assert_eq!(Scene::for_task(spec).refuses(spec), None);
        }
        assert!(Scene::Cart.refuses(&push).unwrap().contains("plays pulls"));
        assert!(
            Scene::Fridge
                .refuses(&push)
                .unwrap()
                .contains("a push plays against push_box")
        );
        assert!(
            Scene::Fridge
                .refuses(&cart)
                .unwrap()
                .contains("plays against cart")
        );
    }
}

//! The 3D view of a plan or a play, in Foxglove's typed schemas, so that the 3D panel shows
//! the robot doing it:
//!
//! - `/tf` ([`FrameTransforms`]): the frame tree `world` → base link → … → every link, each
//!   in its parent's frame (the joint's fixed offset, then its rotation), the sites (soles,
//!   hands) as `site/NAME` in their links' frames (HRP-4 has links and sites of the same
//!   name), and the scenery's bodies (the box, the door) in `world`;
//! - `/scene/robot` ([`SceneUpdate`], once at t = 0, forever): the robot's and the scenery's
//!   geoms as boxes, spheres and cylinders (a capsule is a cylinder and two spheres), each
//!   entity locked to its link's frame, so the transforms move them;
//! - `/scene/markers` ([`SceneUpdate`], with every `/tf`): the hand forces as arrows, the
//!   measured and planned ZMP and the GZMP as points, the support polygon as a line loop, in
//!   `world`.
//!
//! Both are written every [`VIEW_PERIOD_S`] (a display rate; the JSON channels keep every
//! cycle). Lengths in metres, forces in newtons.

use foxglove::schemas::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms,
    LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp,
    Vector3 as FxVector3, line_primitive,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wbc_model::{Geom, RobotModel, RobotState, Shape};

/// The world frame's name.
pub const WORLD: &str = "world";

/// The period of the 3D channels [s]: 25 frames a second, as film (the JSON channels keep
/// every control cycle).
pub const VIEW_PERIOD_S: f64 = 0.04;

/// Whether the sample at `t` [s] of a trajectory sampled every `dt` [s] carries a 3D frame:
/// the first sample, and the first at or after each multiple of [`VIEW_PERIOD_S`].
pub fn is_view_frame(t: f64, dt: f64) -> bool {
    let period = |t: f64| (t / VIEW_PERIOD_S + 1e-9).floor();
    t < 1e-12 || period(t) > period(t - dt)
}

/// A body of the scene other than the robot (the box, the fridge's door), as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneryBody {
    /// Its frame's name.
    pub name: String,
    /// Its geoms, in its frame (their `link` is ignored).
    pub geoms: Vec<Geom>,
}

/// The frame of site `name`: `site/NAME`.
pub fn site_frame(name: &str) -> String {
    format!("site/{name}")
}

/// A scenery body's world pose: position [m], orientation.
pub type BodyPose = (Vector3<f64>, UnitQuaternion<f64>);

/// What the markers show at one instant (world frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Markers {
    /// Each hand's (right, left) point of application [m] and force on the object [N].
    pub hand_forces: [Option<(Vector3<f64>, Vector3<f64>)>; 2],
    /// The ZMP from the foot force sensors (x, y) [m].
    pub zmp_measured: Option<[f64; 2]>,
    /// The plan's ZMP (x, y) [m].
    pub zmp_planned: Option<[f64; 2]>,
    /// The generalized ZMP (x, y) [m].
    pub gzmp: Option<[f64; 2]>,
    /// The support polygon's vertices (x, y) [m], counter-clockwise.
    pub support: Vec<[f64; 2]>,
}

/// Arrow length per newton of hand force [m/N].
pub const ARROW_M_PER_N: f64 = 0.01;

/// The robot's frame tree, named as the model names its links.
#[derive(Debug, Clone)]
pub struct View3d {
    /// (parent frame, child frame) of every link, the base's parent [`WORLD`].
    links: Vec<(String, String)>,
    /// Each link's fixed rotation in its parent's frame.
    link_rot: Vec<UnitQuaternion<f64>>,
    /// Each joint's axis.
    joint_axis: Vec<nalgebra::Unit<Vector3<f64>>>,
    /// Each site's rotation in its link's frame.
    site_rot: Vec<UnitQuaternion<f64>>,
    scenery: Vec<SceneryBody>,
}

fn ts(t: f64) -> Timestamp {
    let ns = super::raw_writer::ns(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn v3(v: &Vector3<f64>) -> FxVector3 {
    FxVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quat(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn pose(p: &Vector3<f64>, q: &UnitQuaternion<f64>) -> Option<Pose> {
    Some(Pose {
        position: Some(v3(p)),
        orientation: Some(quat(q)),
    })
}

fn color(rgba: [f64; 4]) -> Option<Color> {
    let [r, g, b, a] = rgba;
    Some(Color { r, g, b, a })
}

fn rotation(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_matrix(m)
}

fn transform(
    t: f64,
    parent: &str,
    child: &str,
    p: &Vector3<f64>,
    q: &UnitQuaternion<f64>,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(ts(t)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(v3(p)),
        rotation: Some(quat(q)),
    }
}

/// One geom as primitives of `entity`.
fn add_geom(entity: &mut SceneEntity, g: &Geom) {
    let q = rotation(&g.rot);
    let c = color(g.rgba);
    let sphere = |centre: Vector3<f64>, r: f64| SpherePrimitive {
        pose: pose(&centre, &q),
        size: Some(v3(&Vector3::repeat(2.0 * r))),
        color: c,
    };
    match g.shape {
        Shape::Box { half } => entity.cubes.push(CubePrimitive {
            pose: pose(&g.pos, &q),
            size: Some(v3(&(2.0 * half))),
            color: c,
        }),
        Shape::Sphere { radius } => entity.spheres.push(sphere(g.pos, radius)),
        Shape::Cylinder {
            radius,
            half_length,
        }
        | Shape::Capsule {
            radius,
            half_length,
        } => {
            entity.cylinders.push(CylinderPrimitive {
                pose: pose(&g.pos, &q),
                size: Some(v3(&Vector3::new(
                    2.0 * radius,
                    2.0 * radius,
                    2.0 * half_length,
                ))),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: c,
            });
            if matches!(g.shape, Shape::Capsule { .. }) {
                let axis = g.rot * Vector3::z() * half_length;
                entity.spheres.push(sphere(g.pos + axis, radius));
                entity.spheres.push(sphere(g.pos - axis, radius));
            }
        }
    }
}

fn entity(t: f64, frame: &str, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: Some(ts(t)),
        frame_id: frame.to_string(),
        id,
        frame_locked: true,
        ..SceneEntity::default()
    }
}

impl View3d {
    /// The view of `model` in a scene with `scenery`.
    pub fn new(model: &RobotModel, scenery: Vec<SceneryBody>) -> Self {
        let links = model
            .links
            .iter()
            .map(|l| {
                let parent = l.parent.map_or(WORLD, |p| model.links[p].name.as_str());
                (parent.to_string(), l.name.clone())
            })
            .collect();
        Self {
            links,
            link_rot: model.links.iter().map(|l| rotation(&l.rot)).collect(),
            joint_axis: model
                .joints
                .iter()
                .map(|j| nalgebra::Unit::new_normalize(j.axis))
                .collect(),
            site_rot: model.sites.iter().map(|s| rotation(&s.rot)).collect(),
            scenery,
        }
    }

    /// The frames at `state` and the scenery at `scenery` (one pose per body, as given to
    /// [`View3d::new`]), at time `t` [s].
    pub fn transforms(
        &self,
        model: &RobotModel,
        state: &RobotState,
        scenery: &[BodyPose],
        t: f64,
    ) -> FrameTransforms {
        let mut out = FrameTransforms::default();
        self.transforms_into(model, state, scenery, t, &mut out);
        out
    }

    /// [`View3d::transforms`] into `out`, reusing its frames and their names when it holds
    /// the same ones (no allocation then: the play loop's 3D frames).
    pub fn transforms_into(
        &self,
        model: &RobotModel,
        state: &RobotState,
        scenery: &[BodyPose],
        t: f64,
        out: &mut FrameTransforms,
    ) {
        let bodies = self.scenery.len().min(scenery.len());
        let frames = &mut out.transforms;
        if frames.len() != self.links.len() + model.sites.len() + bodies {
            frames.clear();
            let origin = (Vector3::zeros(), UnitQuaternion::identity());
            for (parent, child) in &self.links {
                frames.push(transform(t, parent, child, &origin.0, &origin.1));
            }
            for s in &model.sites {
                let (parent, name) = (&self.links[s.link].1, site_frame(&s.name));
                frames.push(transform(t, parent, &name, &origin.0, &origin.1));
            }
            for body in &self.scenery[..bodies] {
                frames.push(transform(t, WORLD, &body.name, &origin.0, &origin.1));
            }
        }
        let mut slots = frames.iter_mut();
        let mut set = |p: &Vector3<f64>, q: &UnitQuaternion<f64>| {
            if let Some(f) = slots.next() {
                f.timestamp = Some(ts(t));
                f.translation = Some(v3(p));
                f.rotation = Some(quat(q));
            }
        };
        for (i, link) in model.links.iter().enumerate() {
            match link.parent {
                None => set(&state.base_pos, &rotation(&state.base_rot)),
                Some(_) => {
                    let mut q = self.link_rot[i];
                    if let Some(j) = link.joint {
                        q *= UnitQuaternion::from_axis_angle(&self.joint_axis[j], state.q[j]);
                    }
                    set(&link.pos, &q);
                }
            }
        }
        for (s, q) in model.sites.iter().zip(&self.site_rot) {
            set(&s.pos, q);
        }
        for (p, q) in &scenery[..bodies] {
            set(p, q);
        }
    }

    /// The robot's and the scenery's geoms, one entity per link or body, locked to its frame
    /// and shown forever (no lifetime).
    pub fn scene(&self, model: &RobotModel, t: f64) -> SceneUpdate {
        let mut entities: Vec<SceneEntity> = self
            .links
            .iter()
            .map(|(_, name)| entity(t, name, format!("robot/{name}")))
            .collect();
        for g in &model.geoms {
            add_geom(&mut entities[g.link], g);
        }
        for body in &self.scenery {
            let mut e = entity(t, &body.name, format!("scenery/{}", body.name));
            for g in &body.geoms {
                add_geom(&mut e, g);
            }
            entities.push(e);
        }
        entities
            .retain(|e| !(e.cubes.is_empty() && e.spheres.is_empty() && e.cylinders.is_empty()));
        SceneUpdate {
            deletions: Vec::new(),
            entities,
        }
    }

    /// The markers at time `t` [s], in `world`; each replaces the last of its id.
    pub fn markers(&self, m: &Markers, t: f64) -> SceneUpdate {
        let mut entities = Vec::new();
        let mut e = entity(t, WORLD, "markers/hand_forces".into());
        e.frame_locked = false;
        for (p, f) in m.hand_forces.iter().flatten() {
            let len = f.norm() * ARROW_M_PER_N;
            if len < 1e-6 {
                continue;
            }
            // An arrow points along its pose's x.
            let q = UnitQuaternion::rotation_between(&Vector3::x(), f).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
            });
            e.arrows.push(ArrowPrimitive {
                pose: pose(p, &q),
                shaft_length: 0.8 * len,
                shaft_diameter: 0.01,
                head_length: 0.2 * len,
                head_diameter: 0.025,
                color: color([0.9, 0.2, 0.1, 1.0]),
            });
        }
        entities.push(e);
        let points = [
            ("zmp_measured", m.zmp_measured, [0.1, 0.5, 1.0, 1.0]),
            ("zmp_planned", m.zmp_planned, [0.1, 0.8, 0.2, 1.0]),
            ("gzmp", m.gzmp, [0.8, 0.2, 0.8, 1.0]),
        ];
        for (name, p, rgba) in points {
            let mut e = entity(t, WORLD, format!("markers/{name}"));
            e.frame_locked = false;
            if let Some([x, y]) = p {
                e.spheres.push(SpherePrimitive {
                    pose: pose(&Vector3::new(x, y, 0.002), &UnitQuaternion::identity()),
                    size: Some(v3(&Vector3::new(0.03, 0.03, 0.004))),
                    color: color(rgba),
                });
            }
            entities.push(e);
        }
        let mut e = entity(t, WORLD, "markers/support_polygon".into());
        e.frame_locked = false;
        if m.support.len() >= 2 {
            e.lines.push(LinePrimitive {
                r#type: line_primitive::Type::LineLoop as i32,
                pose: pose(&Vector3::zeros(), &UnitQuaternion::identity()),
                thickness: 0.005,
                scale_invariant: false,
                points: m
                    .support
                    .iter()
                    .map(|&[x, y]| Point3 { x, y, z: 0.001 })
                    .collect(),
                color: color([0.2, 0.2, 0.2, 1.0]),
                colors: Vec::new(),
                indices: Vec::new(),
            });
        }
        entities.push(e);
        SceneUpdate {
            deletions: Vec::new(),
            entities,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_frame_has_one_name_and_one_parent_in_the_tree() {
        let model = RobotModel::hrp4();
        let box_body = SceneryBody {
            name: "object".into(),
            geoms: Vec::new(),
        };
        let view = View3d::new(&model, vec![box_body]);
        let pose = (Vector3::zeros(), UnitQuaternion::identity());
        let tf = view.transforms(&model, &RobotState::zero(&model), &[pose], 0.0);
        let children: std::collections::BTreeSet<&str> = tf
            .transforms
            .iter()
            .map(|t| t.child_frame_id.as_str())
            .collect();
        assert_eq!(children.len(), tf.transforms.len(), "a frame named twice");
        assert_eq!(
            tf.transforms.len(),
            model.links.len() + model.sites.len() + 1
        );
        for t in &tf.transforms {
            assert!(
                t.parent_frame_id == WORLD || children.contains(t.parent_frame_id.as_str()),
                "{} hangs from {}, which is not in the tree",
                t.child_frame_id,
                t.parent_frame_id
            );
        }
        assert!(children.contains("site/r_sole") && children.contains("r_sole"));
    }

    #[test]
    fn view_frames_come_every_period() {
        let dt = 0.005;
        let frames: Vec<usize> = (0..=200)
            .filter(|&k| is_view_frame(k as f64 * dt, dt))
            .collect();
        assert_eq!(&frames[..4], [0, 8, 16, 24]);
        assert_eq!(frames.len(), 26);
    }
}

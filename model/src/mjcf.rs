//! Reads a [`RobotModel`] from the subset of MJCF that describes a floating-base robot: the
//! body tree (`pos`, `quat`), hinge joints (`axis`, `range`, `user`, `actuatorfrcrange`, with
//! defaults from `<default>` classes and `childclass`), `<inertial>`, `<site>` and the
//! stiffness `kp` of the `<position>` servos in `<actuator>`, and the shapes of the box,
//! sphere, capsule and cylinder geoms (for drawing; `pos`, `quat` or `fromto`, `size`,
//! `rgba`). Other geoms, actuators, sensors and scene elements are MuJoCo's business and
//! skipped. What the subset cannot represent is an error, never silently different
//! kinematics.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use roxmltree::{Document, Node};

use crate::{Joint, Link, RobotModel, Site};

/// Why an MJCF file could not be read as a robot model.
#[derive(Debug, thiserror::Error)]
pub enum MjcfError {
    /// The file cannot be read.
    #[error("cannot read {path}: {cause}")]
    Read {
        /// The file.
        path: String,
        /// What the OS said, or why the file was not read ([`crate::input`]).
        cause: crate::input::InputError,
    },
    /// Not well-formed XML.
    #[error("malformed XML: {0}")]
    Xml(#[from] roxmltree::Error),
    /// An attribute that does not parse or is out of range.
    #[error("line {line}: <{element}> {attribute}=\"{value}\": expected {expected}")]
    Attribute {
        /// Line in the file.
        line: u32,
        /// The element.
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// Its text.
        value: String,
        /// What would be valid.
        expected: &'static str,
    },
    /// Valid MJCF that this reader does not support.
    #[error("line {line}: <{element}>: {what} is not supported by wbc's MJCF reader")]
    Unsupported {
        /// Line in the file.
        line: u32,
        /// The element.
        element: String,
        /// What is unsupported.
        what: String,
    },
    /// No body with a free joint under `<worldbody>`.
    #[error("no floating-base robot: no body under <worldbody> has a free joint")]
    NoFloatingBase,
}

type Attrs<'a> = HashMap<&'a str, &'a str>;

struct Reader<'a> {
    doc: &'a Document<'a>,
    /// Class name → (parent class, joint attribute defaults).
    classes: HashMap<&'a str, (Option<&'a str>, Attrs<'a>)>,
    /// Class name → geom attribute defaults.
    geom_classes: HashMap<&'a str, Attrs<'a>>,
    /// Class name → `<position>` servo attribute defaults.
    servo_classes: HashMap<&'a str, Attrs<'a>>,
    degrees: bool,
    inertia_from_geoms: bool,
    model: RobotModel,
}

fn line(doc: &Document, node: Node) -> u32 {
    doc.text_pos_at(node.range().start).row
}

impl<'a> Reader<'a> {
    fn err_attr(
        &self,
        node: Node,
        attribute: &'static str,
        value: &str,
        expected: &'static str,
    ) -> MjcfError {
        MjcfError::Attribute {
            line: line(self.doc, node),
            element: node.tag_name().name().to_string(),
            attribute,
            value: value.to_string(),
            expected,
        }
    }

    fn unsupported(&self, node: Node, what: impl Into<String>) -> MjcfError {
        MjcfError::Unsupported {
            line: line(self.doc, node),
            element: node.tag_name().name().to_string(),
            what: what.into(),
        }
    }

    fn numbers<const N: usize>(
        &self,
        node: Node,
        attribute: &'static str,
        text: &str,
        expected: &'static str,
    ) -> Result<[f64; N], MjcfError> {
        let mut out = [0.0; N];
        let mut it = text.split_ascii_whitespace();
        for o in out.iter_mut() {
            *o = it
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.err_attr(node, attribute, text, expected))?;
        }
        if it.next().is_some() {
            return Err(self.err_attr(node, attribute, text, expected));
        }
        Ok(out)
    }

    fn vec3(&self, node: Node, attribute: &'static str) -> Result<Option<Vector3<f64>>, MjcfError> {
        node.attribute(attribute)
            .map(|t| {
                self.numbers::<3>(node, attribute, t, "3 finite numbers")
                    .map(Vector3::from)
            })
            .transpose()
    }

    /// `quat` (w x y z, normalised as MuJoCo does); other orientation attributes are refused.
    fn rotation(&self, node: Node) -> Result<Matrix3<f64>, MjcfError> {
        for a in ["euler", "axisangle", "xyaxes", "zaxis"] {
            if node.attribute(a).is_some() {
                return Err(self.unsupported(node, format!("orientation by '{a}' (use quat)")));
            }
        }
        match node.attribute("quat") {
            None => Ok(Matrix3::identity()),
            Some(t) => {
                let [w, x, y, z] =
                    self.numbers::<4>(node, "quat", t, "4 finite numbers, not all zero")?;
                let q = Quaternion::new(w, x, y, z);
                if q.norm() < 1e-12 {
                    return Err(self.err_attr(node, "quat", t, "4 finite numbers, not all zero"));
                }
                Ok(UnitQuaternion::from_quaternion(q)
                    .to_rotation_matrix()
                    .into_inner())
            }
        }
    }

    fn read_defaults(&mut self, node: Node<'a, 'a>, parent: Option<&'a str>) {
        let name = node.attribute("class").unwrap_or("main");
        let mut attrs = Attrs::new();
        let mut geom = Attrs::new();
        let mut servo = Attrs::new();
        for child in node.children().filter(|c| c.has_tag_name("position")) {
            for a in child.attributes() {
                servo.insert(a.name(), a.value());
            }
        }
        for child in node.children().filter(|c| c.has_tag_name("joint")) {
            for a in child.attributes() {
                attrs.insert(a.name(), a.value());
            }
        }
        for child in node.children().filter(|c| c.has_tag_name("geom")) {
            for a in child.attributes() {
                geom.insert(a.name(), a.value());
            }
        }
        self.classes.insert(name, (parent, attrs));
        self.geom_classes.insert(name, geom);
        self.servo_classes.insert(name, servo);
        for child in node.children().filter(|c| c.has_tag_name("default")) {
            self.read_defaults(child, Some(name));
        }
    }

    /// A joint attribute: on the element, else from its class and the classes above it.
    fn joint_attr(
        &self,
        node: Node<'a, 'a>,
        class: Option<&'a str>,
        name: &str,
    ) -> Option<&'a str> {
        if let Some(v) = node.attribute(name) {
            return Some(v);
        }
        let mut c = Some(node.attribute("class").or(class).unwrap_or("main"));
        while let Some(cls) = c {
            let (parent, attrs) = self.classes.get(cls)?;
            if let Some(v) = attrs.get(name) {
                return Some(v);
            }
            c = *parent;
        }
        None
    }

    /// A geom attribute: on the element, else from its class (or the body's `childclass`,
    /// `class`) and the classes above it.
    fn geom_attr(&self, node: Node<'a, 'a>, class: Option<&'a str>, name: &str) -> Option<&'a str> {
        if let Some(v) = node.attribute(name) {
            return Some(v);
        }
        let mut c = Some(node.attribute("class").or(class).unwrap_or("main"));
        while let Some(cls) = c {
            if let Some(v) = self.geom_classes.get(cls).and_then(|a| a.get(name)) {
                return Some(v);
            }
            c = self.classes.get(cls).and_then(|(p, _)| *p);
        }
        None
    }

    fn read_body(
        &mut self,
        node: Node<'a, 'a>,
        parent: Option<usize>,
        class: Option<&'a str>,
    ) -> Result<(), MjcfError> {
        let class = node.attribute("childclass").or(class);
        let id = self.model.links.len();
        let name = node.attribute("name").unwrap_or("").to_string();
        let mut link = Link {
            name,
            parent,
            joint: None,
            pos: self.vec3(node, "pos")?.unwrap_or_else(Vector3::zeros),
            rot: self.rotation(node)?,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        };
        let mut has_inertial = false;
        let mut has_geom = false;
        let mut n_joints = 0;
        for child in node.children().filter(|c| c.is_element()) {
            match child.tag_name().name() {
                "freejoint" if parent.is_some() => {
                    return Err(self.unsupported(child, "a free joint below the root body"));
                }
                "joint" => {
                    n_joints += 1;
                    let kind = self.joint_attr(child, class, "type").unwrap_or("hinge");
                    match (kind, parent) {
                        ("free", None) => continue,
                        ("hinge", Some(_)) => {}
                        _ => {
                            return Err(self.unsupported(
                                child,
                                format!("a '{kind}' joint here (only hinges below a free root)"),
                            ));
                        }
                    }
                    if n_joints > 1 {
                        return Err(self.unsupported(child, "more than one joint in a body"));
                    }
                    link.joint = Some(self.model.joints.len());
                    let joint = self.read_joint(child, class, id)?;
                    self.model.joints.push(joint);
                }
                "inertial" => {
                    has_inertial = true;
                    self.read_inertial(child, &mut link)?;
                }
                "geom" => {
                    has_geom = true;
                    self.read_geom(child, class, id)?;
                    let is_box = self.geom_attr(child, class, "type") == Some("box");
                    if let (Some(name), true) = (child.attribute("name"), is_box)
                        && let Some(size) = self.geom_attr(child, class, "size")
                    {
                        {
                            let half = Vector3::from(self.numbers::<3>(
                                child,
                                "size",
                                size,
                                "3 half sizes [m]",
                            )?);
                            let pos = self.vec3(child, "pos")?.unwrap_or_else(Vector3::zeros);
                            let rot = self.rotation(child)?;
                            self.model.boxes.push(crate::BoxGeom {
                                name: name.to_string(),
                                link: id,
                                pos,
                                rot,
                                half,
                            });
                        }
                    }
                }
                _ => {}
            }
        }
        if parent.is_none()
            && n_joints == 0
            && !node.children().any(|c| c.has_tag_name("freejoint"))
        {
            return Err(MjcfError::NoFloatingBase);
        }
        if !has_inertial && has_geom && self.inertia_from_geoms {
            return Err(self.unsupported(
                node,
                "inertia from geoms (give an <inertial> or set inertiafromgeom=\"false\")",
            ));
        }
        self.model.mass += link.mass;
        self.model.links.push(link);
        for child in node.children().filter(|c| c.has_tag_name("site")) {
            if let Some(name) = child.attribute("name") {
                let site = Site {
                    name: name.to_string(),
                    link: id,
                    pos: self.vec3(child, "pos")?.unwrap_or_else(Vector3::zeros),
                    rot: self.rotation(child)?,
                };
                self.model.sites.push(site);
            }
        }
        for child in node.children().filter(|c| c.has_tag_name("body")) {
            self.read_body(child, Some(id), class)?;
        }
        Ok(())
    }

    /// Up to `N` numbers of `text` (at least `min`), the rest 0.
    fn some_numbers<const N: usize>(
        &self,
        node: Node,
        attribute: &'static str,
        text: &str,
        min: usize,
        expected: &'static str,
    ) -> Result<[f64; N], MjcfError> {
        let mut out = [0.0; N];
        let mut n = 0;
        for t in text.split_ascii_whitespace() {
            let x = t.parse::<f64>().ok().filter(|x| x.is_finite());
            match (out.get_mut(n), x) {
                (Some(o), Some(x)) => *o = x,
                _ => return Err(self.err_attr(node, attribute, text, expected)),
            }
            n += 1;
        }
        if n < min {
            return Err(self.err_attr(node, attribute, text, expected));
        }
        Ok(out)
    }

    /// A box, sphere, capsule or cylinder geom of link `link` into [`RobotModel::geoms`]
    /// (other shapes are MuJoCo's business). `fromto` places a capsule or cylinder between two
    /// points, its half length half their distance, as MuJoCo does.
    fn read_geom(
        &mut self,
        node: Node<'a, 'a>,
        class: Option<&'a str>,
        link: usize,
    ) -> Result<(), MjcfError> {
        const SIZE: &str = "1 to 3 finite sizes [m]";
        let kind = self.geom_attr(node, class, "type").unwrap_or("sphere");
        if !matches!(kind, "box" | "sphere" | "capsule" | "cylinder") {
            return Ok(());
        }
        let size = match self.geom_attr(node, class, "size") {
            Some(t) => self.some_numbers::<3>(node, "size", t, 1, SIZE)?,
            None => [0.0; 3],
        };
        let (pos, rot, from_to_half) = match self.geom_attr(node, class, "fromto") {
            Some(t) => {
                let f =
                    self.numbers::<6>(node, "fromto", t, "6 finite numbers, two points apart")?;
                let (a, b) = (
                    Vector3::new(f[0], f[1], f[2]),
                    Vector3::new(f[3], f[4], f[5]),
                );
                let axis = b - a;
                if axis.norm() < 1e-12 {
                    return Err(self.err_attr(
                        node,
                        "fromto",
                        t,
                        "6 finite numbers, two points apart",
                    ));
                }
                let q =
                    UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                    });
                (
                    (a + b) / 2.0,
                    q.to_rotation_matrix().into_inner(),
                    Some(axis.norm() / 2.0),
                )
            }
            None => (
                self.vec3(node, "pos")?.unwrap_or_else(Vector3::zeros),
                self.rotation(node)?,
                None,
            ),
        };
        let shape = match kind {
            "box" => crate::Shape::Box {
                half: Vector3::new(size[0], size[1], from_to_half.unwrap_or(size[2])),
            },
            "sphere" => crate::Shape::Sphere { radius: size[0] },
            "capsule" => crate::Shape::Capsule {
                radius: size[0],
                half_length: from_to_half.unwrap_or(size[1]),
            },
            _ => crate::Shape::Cylinder {
                radius: size[0],
                half_length: from_to_half.unwrap_or(size[1]),
            },
        };
        let rgba = match self.geom_attr(node, class, "rgba") {
            Some(t) => self.numbers::<4>(node, "rgba", t, "4 numbers in [0, 1]")?,
            None => [0.5, 0.5, 0.5, 1.0],
        };
        self.model.geoms.push(crate::Geom {
            link,
            pos,
            rot,
            shape,
            rgba,
        });
        Ok(())
    }

    fn read_joint(
        &self,
        node: Node<'a, 'a>,
        class: Option<&'a str>,
        link: usize,
    ) -> Result<Joint, MjcfError> {
        let name = node.attribute("name").unwrap_or("").to_string();
        if let Some(p) = self.joint_attr(node, class, "pos") {
            let pos = self.numbers::<3>(node, "pos", p, "3 finite numbers")?;
            if pos != [0.0; 3] {
                return Err(self.unsupported(node, "a joint away from its body's origin (pos ≠ 0)"));
            }
        }
        let axis_text = self.joint_attr(node, class, "axis").unwrap_or("0 0 1");
        let axis = Vector3::from(self.numbers::<3>(
            node,
            "axis",
            axis_text,
            "3 finite numbers, not all zero",
        )?);
        if axis.norm() < 1e-12 {
            return Err(self.err_attr(node, "axis", axis_text, "3 finite numbers, not all zero"));
        }
        let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
        let limited = self.joint_attr(node, class, "limited").unwrap_or("auto");
        if let (Some(r), true) = (self.joint_attr(node, class, "range"), limited != "false") {
            let [lo, hi] =
                self.numbers::<2>(node, "range", r, "2 finite numbers, lower ≤ upper")?;
            if lo > hi {
                return Err(self.err_attr(node, "range", r, "2 finite numbers, lower ≤ upper"));
            }
            let k = if self.degrees {
                std::f64::consts::PI / 180.0
            } else {
                1.0
            };
            (lower, upper) = (lo * k, hi * k);
        }
        let velocity_limit = match self.joint_attr(node, class, "user") {
            Some(u) => u
                .split_ascii_whitespace()
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| {
                    self.err_attr(node, "user", u, "a positive velocity limit [rad/s] first")
                })?,
            None => f64::INFINITY,
        };
        let effort_limit = match self.joint_attr(node, class, "actuatorfrcrange") {
            Some(r) => {
                let [lo, hi] = self.numbers::<2>(
                    node,
                    "actuatorfrcrange",
                    r,
                    "2 finite numbers, lower ≤ upper",
                )?;
                hi.max(-lo)
            }
            None => f64::INFINITY,
        };
        Ok(Joint {
            name,
            link,
            axis: axis.normalize(),
            lower,
            upper,
            velocity_limit,
            effort_limit,
            servo_kp: 0.0,
        })
    }

    /// A `<position>` servo's `kp`: on the element, else from its class and the classes above
    /// it (MuJoCo's default: 1).
    fn servo_kp(&self, node: Node<'a, 'a>) -> Result<f64, MjcfError> {
        let mut text = node.attribute("kp");
        let mut c = Some(node.attribute("class").unwrap_or("main"));
        while let (None, Some(cls)) = (text, c) {
            text = self
                .servo_classes
                .get(cls)
                .and_then(|a| a.get("kp").copied());
            c = self.classes.get(cls).and_then(|(parent, _)| *parent);
        }
        match text {
            None => Ok(1.0),
            Some(t) => t
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|k| k.is_finite() && *k >= 0.0)
                .ok_or_else(|| self.err_attr(node, "kp", t, "a finite stiffness ≥ 0 [N m/rad]")),
        }
    }

    /// The stiffness of every `<position>` servo in `<actuator>`, on the joint it drives.
    fn read_servos(&mut self, actuator: Node<'a, 'a>) -> Result<(), MjcfError> {
        for p in actuator.children().filter(|c| c.has_tag_name("position")) {
            let Some(joint) = p.attribute("joint") else {
                continue;
            };
            let kp = self.servo_kp(p)?;
            if let Some(j) = self.model.joints.iter_mut().find(|j| j.name == joint) {
                j.servo_kp = kp;
            }
        }
        Ok(())
    }

    fn read_inertial(&self, node: Node, link: &mut Link) -> Result<(), MjcfError> {
        let mass_text = node.attribute("mass").unwrap_or("");
        let [mass] = self.numbers::<1>(node, "mass", mass_text, "a mass ≥ 0 [kg]")?;
        if mass < 0.0 {
            return Err(self.err_attr(node, "mass", mass_text, "a mass ≥ 0 [kg]"));
        }
        let frame = self.rotation(node)?;
        let inertia = match (node.attribute("fullinertia"), node.attribute("diaginertia")) {
            (Some(t), None) => {
                let [xx, yy, zz, xy, xz, yz] =
                    self.numbers::<6>(node, "fullinertia", t, "6 finite numbers")?;
                Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
            }
            (None, Some(t)) => Matrix3::from_diagonal(&Vector3::from(self.numbers::<3>(
                node,
                "diaginertia",
                t,
                "3 finite numbers",
            )?)),
            _ => {
                return Err(self.unsupported(
                    node,
                    "an inertial without exactly one of fullinertia, diaginertia",
                ));
            }
        };
        link.mass = mass;
        link.com = self.vec3(node, "pos")?.unwrap_or_else(Vector3::zeros);
        link.inertia = frame * inertia * frame.transpose();
        Ok(())
    }
}

/// Reads a robot model from MJCF text. `<include>` is not followed: give the robot's own file.
pub fn from_str(text: &str) -> Result<RobotModel, MjcfError> {
    let doc = Document::parse(text)?;
    let root = doc.root_element();
    if !root.has_tag_name("mujoco") {
        return Err(MjcfError::Unsupported {
            line: line(&doc, root),
            element: root.tag_name().name().to_string(),
            what: "a root element other than <mujoco>".into(),
        });
    }
    let mut reader = Reader {
        doc: &doc,
        classes: HashMap::new(),
        geom_classes: HashMap::new(),
        servo_classes: HashMap::new(),
        degrees: true,
        inertia_from_geoms: true,
        model: RobotModel {
            name: root.attribute("model").unwrap_or("").to_string(),
            links: Vec::new(),
            joints: Vec::new(),
            sites: Vec::new(),
            boxes: Vec::new(),
            geoms: Vec::new(),
            keyframes: Vec::new(),
            mass: 0.0,
        },
    };
    for c in root.children().filter(|c| c.has_tag_name("compiler")) {
        if let Some(a) = c.attribute("angle") {
            reader.degrees = a != "radian";
        }
        if let Some(a) = c.attribute("inertiafromgeom") {
            reader.inertia_from_geoms = a != "false";
        }
    }
    for c in root.children().filter(|c| c.is_element()) {
        match c.tag_name().name() {
            "default" => reader.read_defaults(c, None),
            "include" => {
                return Err(reader.unsupported(c, "<include> (give the robot's own MJCF file)"));
            }
            _ => {}
        }
    }
    let world = root
        .children()
        .find(|c| c.has_tag_name("worldbody"))
        .ok_or(MjcfError::NoFloatingBase)?;
    let base = world
        .children()
        .filter(|c| c.has_tag_name("body"))
        .find(|b| {
            b.children().any(|c| {
                c.has_tag_name("freejoint")
                    || (c.has_tag_name("joint") && c.attribute("type") == Some("free"))
            })
        })
        .ok_or(MjcfError::NoFloatingBase)?;
    reader.read_body(base, None, None)?;
    for a in root.children().filter(|c| c.has_tag_name("actuator")) {
        reader.read_servos(a)?;
    }
    for key in root
        .children()
        .filter(|c| c.has_tag_name("keyframe"))
        .flat_map(|k| k.children().filter(|c| c.has_tag_name("key")))
    {
        let text = key.attribute("qpos").unwrap_or("");
        let qpos: Result<Vec<f64>, _> = text
            .split_ascii_whitespace()
            .map(str::parse::<f64>)
            .collect();
        let qpos = qpos
            .ok()
            .filter(|q| q.len() == 7 + reader.model.joints.len() && q.iter().all(|x| x.is_finite()))
            .ok_or_else(|| reader.err_attr(key, "qpos", text, "7 + one finite number per joint"))?;
        reader.model.keyframes.push(crate::Keyframe {
            name: key.attribute("name").unwrap_or("").to_string(),
            qpos,
        });
    }
    Ok(reader.model)
}

/// Reads a robot model from an MJCF file.
pub fn from_file(path: &Path) -> Result<RobotModel, MjcfError> {
    let text = crate::input::read_to_string(path, crate::input::MODEL).map_err(|cause| {
        MjcfError::Read {
            path: path.display().to_string(),
            cause,
        }
    })?;
    from_str(&text)
}

impl RobotModel {
    /// HRP-4 from the bundled `models/hrp4.xml`.
    pub fn hrp4() -> Self {
        from_str(crate::assets::HRP4.text).expect("the bundled HRP-4 model is valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(body: &str) -> String {
        format!(
            "<mujoco model=\"t\"><default><joint axis=\"0 1 0\"/><default class=\"k\"><joint range=\"-1 2\"/></default></default>\
             <worldbody><body name=\"base\"><freejoint/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/>{body}</body></worldbody></mujoco>"
        )
    }

    #[test]
    fn reads_servo_stiffness_from_actuator_classes() {
        let text = robot(
            "<body name=\"a\"><joint name=\"j\" class=\"k\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/>\
             <body name=\"b\"><joint name=\"i\"/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/></body></body>",
        )
        .replace("<default class=\"k\">", "<default class=\"k\"><position kp=\"800\"/>")
        .replace(
            "</mujoco>",
            "<actuator><position joint=\"j\" class=\"k\"/><position joint=\"i\" kp=\"5\"/></actuator></mujoco>",
        );
        let m = from_str(&text).unwrap();
        assert_eq!(m.joints[0].servo_kp, 800.0, "from the class");
        assert_eq!(m.joints[1].servo_kp, 5.0, "on the element");
        let bad = text.replace("kp=\"5\"", "kp=\"-5\"");
        let e = from_str(&bad).unwrap_err().to_string();
        assert!(e.contains("kp=\"-5\"") && e.contains("≥ 0"), "{e}");
        assert_eq!(
            {
                let h = RobotModel::hrp4();
                h.joints[h.joint_id("R_ELBOW_P").unwrap()].servo_kp
            },
            800.0
        );
    }

    #[test]
    fn reads_bodies_joints_defaults_and_sites() {
        let m = from_str(&robot(
            "<body name=\"a\" pos=\"0 0 -1\" childclass=\"k\"><joint name=\"j\" user=\"3\"/>\
             <inertial pos=\"0 0 -0.5\" mass=\"2\" diaginertia=\"0.1 0.1 0.01\"/><site name=\"tip\" pos=\"0 0 -1\"/></body>",
        ))
        .unwrap();
        assert_eq!(m.links.len(), 2);
        assert_eq!(m.mass, 3.0);
        let j = &m.joints[0];
        assert_eq!(j.axis, Vector3::y(), "axis from the main class");
        // Degrees by default (no <compiler angle="radian">), as in MuJoCo.
        assert!(
            (j.upper - 2f64.to_radians()).abs() < 1e-15,
            "range from childclass k"
        );
        assert_eq!(j.velocity_limit, 3.0);
        assert_eq!(j.effort_limit, f64::INFINITY);
        assert_eq!(m.sites[0].link, 1);
    }

    #[test]
    fn refuses_what_it_cannot_represent() {
        let cases = [
            ("<body euler=\"0 0 1\"/>", "euler"),
            ("<body><joint type=\"slide\"/></body>", "slide"),
            ("<body><joint/><joint/></body>", "more than one joint"),
            ("<body><joint pos=\"0 0 0.1\"/></body>", "pos"),
            ("<body><geom size=\"0.1\"/></body>", "inertia from geoms"),
        ];
        for (body, needle) in cases {
            let e = from_str(&robot(body)).unwrap_err().to_string();
            assert!(e.contains(needle), "{body}: {e}");
            assert!(e.contains("line 1"), "{e}");
        }
    }

    #[test]
    fn bad_numbers_name_the_attribute() {
        let e = from_str(&robot("<body pos=\"0 nan 0\"/>"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("pos=\"0 nan 0\"") && e.contains("3 finite numbers"),
            "{e}"
        );
        let e = from_str(&robot(
            "<body><inertial mass=\"-1\" diaginertia=\"1 1 1\"/></body>",
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("mass"), "{e}");
    }

    #[test]
    fn needs_a_floating_base_and_well_formed_xml() {
        assert!(matches!(
            from_str("<mujoco><worldbody><body/></worldbody></mujoco>"),
            Err(MjcfError::NoFloatingBase)
        ));
        assert!(matches!(
            from_str("<mujoco><worldbody>"),
            Err(MjcfError::Xml(_))
        ));
    }

    #[test]
    fn reads_geoms_with_classes_and_fromto() {
        let xml = "<mujoco model=\"t\"><default><geom rgba=\"0.1 0.2 0.3 1\"/>\
            <default class=\"c\"><geom type=\"box\" size=\"0.1 0.2 0.3\"/></default></default>\
            <worldbody><body name=\"base\"><freejoint/><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"1 1 1\"/>\
            <geom class=\"c\" pos=\"1 0 0\"/>\
            <geom type=\"capsule\" size=\"0.05\" fromto=\"0 0 0 0 0 -0.4\" rgba=\"1 0 0 1\"/>\
            <geom type=\"plane\" size=\"1 1 1\"/>\
            </body></worldbody></mujoco>";
        let m = from_str(xml).unwrap();
        assert_eq!(m.geoms.len(), 2, "the plane is not read");
        let (b, c) = (&m.geoms[0], &m.geoms[1]);
        assert_eq!(
            b.shape,
            crate::Shape::Box {
                half: Vector3::new(0.1, 0.2, 0.3)
            }
        );
        assert_eq!(
            (b.pos, b.rgba),
            (Vector3::new(1.0, 0.0, 0.0), [0.1, 0.2, 0.3, 1.0])
        );
        assert_eq!(
            c.shape,
            crate::Shape::Capsule {
                radius: 0.05,
                half_length: 0.2
            }
        );
        assert!((c.pos - Vector3::new(0.0, 0.0, -0.2)).norm() < 1e-15);
        // The capsule's axis (its z) along the segment.
        assert!((c.rot * Vector3::z() + Vector3::z()).norm() < 1e-12);
        let bad = xml.replace("size=\"0.05\"", "size=\"x\"");
        assert!(
            from_str(&bad)
                .unwrap_err()
                .to_string()
                .contains("size=\"x\"")
        );
    }

    #[test]
    fn the_bundled_hrp4_reads() {
        let m = RobotModel::hrp4();
        assert_eq!(m.nq(), 34);
        assert!((m.mass - 38.05487735).abs() < 1e-9);
        assert!(m.link_id("r_sole").is_some() && m.site_id("r_hand").is_some());
        // Every geom of the bodies (23: boxes, capsules, cylinders, a sphere); the feet are the foot class's
        // boxes.
        assert_eq!(m.geoms.len(), 23);
        let foot = &m.geoms[m
            .geoms
            .iter()
            .position(|g| g.rgba == [0.25, 0.25, 0.28, 1.0])
            .unwrap()];
        assert_eq!(
            foot.shape,
            crate::Shape::Box {
                half: Vector3::new(0.11, 0.06, 0.01)
            }
        );
    }
}

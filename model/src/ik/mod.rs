//! Inverse kinematics of HRP-4's limbs.
//!
//! - [`arm`]: closed-form 7-DoF arm IK parametrised by the arm angle ψ, with the joint-limit
//!   feasible ψ intervals (Shimizu et al. 2008; thesis §3.2, Eqs. 14–41).
//! - [`leg`]: closed-form 6-DoF leg IK with the knee's lateral offset (thesis §3.3, Eqs. 42–53).
//! - [`numeric`]: the iterative damped-least-squares baseline (thesis Algorithm 1's IK step).
//!
//! Limb geometry is read from the [`RobotModel`], never from constants: a model whose limbs do
//! not have the assumed structure is refused with a [`GeometryError`].

pub mod arm;
mod arm_family;
pub mod arm_geometry;
pub mod leg;
pub mod numeric;
mod psi_roots;
#[cfg(test)]
mod psi_set;
mod trig;

use nalgebra::{Matrix3, Vector3};

use crate::RobotModel;

/// A rigid transform: position [m] and orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position [m].
    pub pos: Vector3<f64>,
    /// Orientation.
    pub rot: Matrix3<f64>,
}

impl Pose {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            pos: Vector3::zeros(),
            rot: Matrix3::identity(),
        }
    }

    /// `self * other`.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            pos: self.pos + self.rot * other.pos,
            rot: self.rot * other.rot,
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            pos: -(rt * self.pos),
            rot: rt,
        }
    }

    /// Position error [m] and orientation error (rotation angle) [rad] from `self` to `other`.
    pub fn error_to(&self, other: &Pose) -> (f64, f64) {
        let dr = self.rot.transpose() * other.rot;
        let angle = crate::kinematics::rotation_log(&dr).norm();
        ((other.pos - self.pos).norm(), angle)
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        all_finite(self.pos.as_slice()) && all_finite(self.rot.as_slice())
    }
}

/// Whether every value is finite, without a branch per value: x · 0 is 0 for a finite x and
/// NaN for an infinite or NaN one.
#[inline]
pub(crate) fn all_finite(xs: &[f64]) -> bool {
    xs.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0
}

/// Which limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The right limb (joint names `R_…`, sites `r_…`).
    Right,
    /// The left limb (joint names `L_…`, sites `l_…`).
    Left,
}

impl Side {
    /// Joint-name prefix: `R` or `L`.
    pub fn joint_prefix(self) -> &'static str {
        match self {
            Side::Right => "R",
            Side::Left => "L",
        }
    }

    /// Site-name prefix: `r` or `l`.
    pub fn site_prefix(self) -> &'static str {
        match self {
            Side::Right => "r",
            Side::Left => "l",
        }
    }
}

/// Why an IK target has no exact in-limit solution.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target is farther than the limb reaches (or closer than it folds).
    #[error("target out of reach by {beyond_m:.6} m")]
    OutOfReach {
        /// Distance beyond the reachable shell [m].
        beyond_m: f64,
    },
    /// The position is reachable, but no solution keeps every joint within its limits.
    #[error(
        "no solution within the joint limits ({joint} would be {angle_rad:.4} rad, limits [{lower:.4}, {upper:.4}] rad)"
    )]
    JointLimits {
        /// Model joint index of the worst offender.
        joint: usize,
        /// The angle it would need [rad].
        angle_rad: f64,
        /// Its lower limit [rad].
        lower: f64,
        /// Its upper limit [rad].
        upper: f64,
    },
    /// The target contains NaN or infinity.
    #[error("the target pose is not finite")]
    NonFinite,
}

/// Why a model's limb does not fit the closed-form solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{joint}: {what}")]
pub struct GeometryError {
    /// The joint (or site) at fault.
    pub joint: String,
    /// What is wrong.
    pub what: String,
}

pub(crate) fn geometry_error(joint: &str, what: impl Into<String>) -> GeometryError {
    GeometryError {
        joint: joint.to_string(),
        what: what.into(),
    }
}

/// The joints named `{prefix}_{name}` for `names`, each the child of the previous one,
/// each with the given unit axis and an identity orientation offset. Returns their model ids.
pub(crate) fn chain<const N: usize>(
    model: &RobotModel,
    prefix: &str,
    names: [&str; N],
    axes: [Vector3<f64>; N],
) -> Result<[usize; N], GeometryError> {
    let mut ids = [0; N];
    for (i, (name, axis)) in names.iter().zip(&axes).enumerate() {
        let full = format!("{prefix}_{name}");
        let id = model
            .joint_id(&full)
            .ok_or_else(|| geometry_error(&full, "no such joint"))?;
        let j = &model.joints[id];
        if (j.axis - axis).norm() > 1e-12 {
            return Err(geometry_error(
                &full,
                format!("axis {:?}, expected {:?}", j.axis, axis),
            ));
        }
        let link = &model.links[j.link];
        if (link.rot - Matrix3::identity()).norm() > 1e-12 {
            return Err(geometry_error(
                &full,
                "its link is rotated with respect to its parent",
            ));
        }
        if i > 0 {
            let parent = link.parent.and_then(|p| model.links[p].joint);
            if parent != Some(ids[i - 1]) {
                return Err(geometry_error(
                    &full,
                    format!("is not the child of {prefix}_{}", names[i - 1]),
                ));
            }
        }
        ids[i] = id;
    }
    Ok(ids)
}

/// The pose of site `site` in the frame of link `link`, through welded (joint-less) links only.
pub(crate) fn site_in_link(
    model: &RobotModel,
    link: usize,
    site: &str,
) -> Result<Pose, GeometryError> {
    let id = model
        .site_id(site)
        .ok_or_else(|| geometry_error(site, "no such site"))?;
    let s = &model.sites[id];
    let mut pose = Pose {
        pos: s.pos,
        rot: s.rot,
    };
    let mut l = s.link;
    while l != link {
        let lk = &model.links[l];
        if lk.joint.is_some() {
            return Err(geometry_error(
                site,
                format!("is not welded to link {}", model.links[link].name),
            ));
        }
        pose = Pose {
            pos: lk.pos,
            rot: lk.rot,
        }
        .compose(&pose);
        l = lk.parent.ok_or_else(|| {
            geometry_error(
                site,
                format!("is not below link {}", model.links[link].name),
            )
        })?;
    }
    Ok(pose)
}

/// Rotation about x by `a` [rad].
pub(crate) fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about y by `a` [rad].
pub(crate) fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation about z by `a` [rad].
pub(crate) fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Wraps an angle to (−π, π] [rad].
pub(crate) fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // The angles here are sums and differences of a few angles: a turn or two off at most,
    // where subtracting turns is exact enough and much cheaper than a floating remainder.
    if a > -PI && a <= PI {
        a
    } else if a > PI && a <= 3.0 * PI {
        a - TAU
    } else if a <= -PI && a > -3.0 * PI {
        a + TAU
    } else {
        let w = (a + PI).rem_euclid(TAU) - PI;
        if w <= -PI { w + TAU } else { w }
    }
}

//! HRP-4's arm as the closed-form IK sees it ([`ArmGeometry`]): the joints, the shoulder, the
//! upper arm and forearm lengths and the hand frame read from the model (thesis §3.2, Eqs.
//! 14–16), the limits, and the arm's forward kinematics. The solver is [`super::arm`].

use nalgebra::Vector3;

use super::numeric::Limb;
use super::psi_roots::JointTrig;
use super::{GeometryError, Pose, Side, chain, geometry_error, rot_x, rot_y, rot_z, site_in_link};
use crate::RobotModel;

/// Joint names after the `R_`/`L_` prefix, shoulder to wrist.
pub const JOINTS: [&str; 7] = [
    "SHOULDER_P",
    "SHOULDER_R",
    "SHOULDER_Y",
    "ELBOW_P",
    "WRIST_Y",
    "WRIST_P",
    "WRIST_R",
];

/// How far past a limit a joint may come out of the closed form and still count as within
/// it (then clamped onto it) [rad]: a target reached with a joint exactly at its limit comes
/// out 1e-16 rad beyond it by rounding. The hand moves by at most this times the arm's
/// length (< 1e-9 m).
pub const LIMIT_TOLERANCE_RAD: f64 = 1e-9;

/// How far beyond the arm's reach a wrist target may lie and still be reached (pulled onto
/// the reach) [m]: a straight elbow's target comes out 1e-16 m beyond it by rounding.
pub const REACH_TOLERANCE_M: f64 = 1e-9;

/// One arm's geometry, read from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmGeometry {
    /// Which arm.
    pub side: Side,
    /// Model joint ids, shoulder pitch to wrist roll.
    pub joints: [usize; 7],
    /// The link the arm hangs from (HRP-4: the torso); targets are in its frame.
    pub base_link: usize,
    /// Shoulder centre in the base link's frame [m].
    pub shoulder: Vector3<f64>,
    /// Upper arm length, shoulder to elbow [m].
    pub d_se: f64,
    /// Forearm length, elbow to wrist centre [m].
    pub d_ew: f64,
    /// The hand frame in the wrist-roll link's frame (the wrist centre is its origin).
    pub hand: Pose,
    /// Lower joint limits [rad].
    pub lower: [f64; 7],
    /// Upper joint limits [rad].
    pub upper: [f64; 7],
    /// The limits' sines and cosines for the feasible-ψ sets (remade when the limits change).
    trig: [JointTrig; 7],
}

impl ArmGeometry {
    /// Reads arm `side` of `model`: joints `{R,L}_SHOULDER_P … _WRIST_R`, hand site `{r,l}_hand`.
    pub fn from_model(model: &RobotModel, side: Side) -> Result<Self, GeometryError> {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let joints = chain(model, side.joint_prefix(), JOINTS, [y, x, z, y, z, y, x])?;
        let link = |i: usize| &model.links[model.joints[joints[i]].link];
        let name = |i: usize| model.joints[joints[i]].name.as_str();
        for i in [1, 2, 4, 6] {
            if link(i).pos.norm() > 1e-12 {
                return Err(geometry_error(
                    name(i),
                    "must sit at its parent joint (spherical shoulder and wrist)",
                ));
            }
        }
        let along = |i: usize| -> Result<f64, GeometryError> {
            let p = link(i).pos;
            if p.x.abs() > 1e-12 || p.y.abs() > 1e-12 || p.z >= 0.0 {
                return Err(geometry_error(
                    name(i),
                    format!("offset {p:?} from its parent, expected (0, 0, −d)"),
                ));
            }
            Ok(-p.z)
        };
        let (d_se, d_ew) = (along(3)?, along(5)?);
        let base_link = link(0)
            .parent
            .ok_or_else(|| geometry_error(name(0), "has no parent link"))?;
        let hand = site_in_link(
            model,
            model.joints[joints[6]].link,
            &format!("{}_hand", side.site_prefix()),
        )?;
        Ok(Self {
            side,
            joints,
            base_link,
            shoulder: link(0).pos,
            d_se,
            d_ew,
            hand,
            lower: joints.map(|j| model.joints[j].lower),
            upper: joints.map(|j| model.joints[j].upper),
            trig: joints.map(|j| JointTrig::new(model.joints[j].lower, model.joints[j].upper)),
        })
    }

    /// Within the limits, up to [`LIMIT_TOLERANCE_RAD`].
    pub(super) fn within(&self, q: &[f64; 7]) -> bool {
        (0..7).all(|i| {
            q[i] >= self.lower[i] - LIMIT_TOLERANCE_RAD
                && q[i] <= self.upper[i] + LIMIT_TOLERANCE_RAD
        })
    }

    /// The limits' trigonometry, as made from `lower` and `upper` (fields a caller may have
    /// changed since).
    pub(super) fn limit_trig(&self) -> std::borrow::Cow<'_, [JointTrig; 7]> {
        if (0..7).all(|i| self.trig[i].limits == (self.lower[i], self.upper[i])) {
            std::borrow::Cow::Borrowed(&self.trig)
        } else {
            std::borrow::Cow::Owned(std::array::from_fn(|i| {
                JointTrig::new(self.lower[i], self.upper[i])
            }))
        }
    }

    /// `q` clamped into the limits (a joint [`Self::within`] moves by at most the tolerance).
    pub(super) fn clamped(&self, q: &[f64; 7]) -> [f64; 7] {
        std::array::from_fn(|i| q[i].clamp(self.lower[i], self.upper[i]))
    }

    /// Largest limit violation of `q` [rad] (≤ 0 when within the limits).
    pub(super) fn violation(&self, q: &[f64; 7]) -> (usize, f64) {
        (0..7)
            .map(|i| (i, (self.lower[i] - q[i]).max(q[i] - self.upper[i])))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
    }
}

/// Forward kinematics of the arm alone: the hand frame in the base link's frame.
pub fn forward(g: &ArmGeometry, q: &[f64; 7]) -> Pose {
    g.frames(q, &mut [(Vector3::zeros(), Vector3::zeros()); 7])
}

impl super::numeric::Limb<7> for ArmGeometry {
    fn frames(&self, q: &[f64; 7], joints: &mut [(Vector3<f64>, Vector3<f64>); 7]) -> Pose {
        let r1 = rot_y(q[0]);
        let r2 = r1 * rot_x(q[1]);
        let r3 = r2 * rot_z(q[2]);
        let r4 = r3 * rot_y(q[3]);
        let r5 = r4 * rot_z(q[4]);
        let r6 = r5 * rot_y(q[5]);
        let r7 = r6 * rot_x(q[6]);
        let elbow = self.shoulder + r3 * Vector3::new(0.0, 0.0, -self.d_se);
        let wrist = elbow + r4 * Vector3::new(0.0, 0.0, -self.d_ew);
        *joints = [
            (self.shoulder, Vector3::y()),
            (self.shoulder, r1.column(0).into()),
            (self.shoulder, r2.column(2).into()),
            (elbow, r3.column(1).into()),
            (elbow, r4.column(2).into()),
            (wrist, r5.column(1).into()),
            (wrist, r6.column(0).into()),
        ];
        Pose {
            pos: wrist,
            rot: r7,
        }
        .compose(&self.hand)
    }

    fn limits(&self) -> (&[f64; 7], &[f64; 7]) {
        (&self.lower, &self.upper)
    }
}

//! Closed-form IK of HRP-4's 6-DoF leg (thesis §3.3).
//!
//! Chain from the waist: hip yaw (z), hip roll (x) and hip pitch (y) meeting at the hip centre;
//! the knee (y) at (0, d_hk_y, −d_hk_z) from it (HRP-4's thigh is offset sideways by 0.01905 m);
//! ankle pitch (y) and roll (x) meeting d_ka below the knee; the sole frame fixed below.
//!
//! The solver works from the foot (as in Kajita's textbook solution, extended with the offset):
//! the hip seen from the ankle, in the foot frame, fixes ankle roll (the offset lies along the
//! pitch axes, so it only shifts the roll triangle), then knee and ankle pitch by the triangle
//! in the leg's sagittal plane, and the hip's yaw-roll-pitch from the remaining rotation. That
//! is exact, where the thesis's Eq. (43) takes hip yaw from the rotation vector.

use nalgebra::{Matrix3, Vector3};

use super::trig::{self, asin, atan2};

use super::numeric::Limb;
use super::{
    GeometryError, IkError, Pose, Side, chain, geometry_error, rot_x, rot_y, rot_z, site_in_link,
    wrap,
};
use crate::RobotModel;

/// Joint names after the `R_`/`L_` prefix, hip to ankle.
pub const JOINTS: [&str; 6] = ["HIP_Y", "HIP_R", "HIP_P", "KNEE_P", "ANKLE_P", "ANKLE_R"];

/// One leg's geometry, read from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct LegGeometry {
    /// Which leg.
    pub side: Side,
    /// Model joint ids, hip yaw to ankle roll.
    pub joints: [usize; 6],
    /// Hip centre in the base (waist) frame [m].
    pub hip: Vector3<f64>,
    /// Sideways offset of the knee from the hip, along the pitch axes [m].
    pub d_hk_y: f64,
    /// Thigh length, hip to knee, vertical at zero angles [m].
    pub d_hk_z: f64,
    /// Shank length, knee to ankle [m].
    pub d_ka: f64,
    /// The sole frame in the ankle-roll link's frame.
    pub sole: Pose,
    /// Lower joint limits [rad].
    pub lower: [f64; 6],
    /// Upper joint limits [rad].
    pub upper: [f64; 6],
}

impl LegGeometry {
    /// Reads leg `side` of `model`: joints `{R,L}_HIP_Y … _ANKLE_R`, sole site `{r,l}_sole`.
    pub fn from_model(model: &RobotModel, side: Side) -> Result<Self, GeometryError> {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let p = side.joint_prefix();
        let joints = chain(model, p, JOINTS, [z, x, y, y, y, x])?;
        let link = |i: usize| &model.links[model.joints[joints[i]].link];
        let hip_link = link(0);
        if hip_link.parent != Some(0) {
            return Err(geometry_error(
                &model.joints[joints[0]].name,
                "is not attached to the base link",
            ));
        }
        let at_origin = |i: usize| -> Result<(), GeometryError> {
            if link(i).pos.norm() > 1e-12 {
                return Err(geometry_error(
                    &model.joints[joints[i]].name,
                    "must sit at its parent joint",
                ));
            }
            Ok(())
        };
        for i in [1, 2, 5] {
            at_origin(i)?;
        }
        let knee = link(3).pos;
        if knee.x.abs() > 1e-12 || knee.z >= 0.0 {
            return Err(geometry_error(
                &model.joints[joints[3]].name,
                format!("offset {knee:?} from the hip, expected (0, y, −z)"),
            ));
        }
        let ankle = link(4).pos;
        if ankle.x.abs() > 1e-12 || ankle.y.abs() > 1e-12 || ankle.z >= 0.0 {
            return Err(geometry_error(
                &model.joints[joints[4]].name,
                format!("offset {ankle:?} from the knee, expected (0, 0, −z)"),
            ));
        }
        let sole = site_in_link(
            model,
            model.joints[joints[5]].link,
            &format!("{}_sole", side.site_prefix()),
        )?;
        Ok(Self {
            side,
            joints,
            hip: hip_link.pos,
            d_hk_y: knee.y,
            d_hk_z: -knee.z,
            d_ka: -ankle.z,
            sole,
            lower: joints.map(|j| model.joints[j].lower),
            upper: joints.map(|j| model.joints[j].upper),
        })
    }
}

/// A leg solution that may not reach the target exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSolution {
    /// Joint angles, hip yaw to ankle roll [rad], within the limits.
    pub q: [f64; 6],
    /// How far the target lies beyond the leg's reach (0 when reachable) [m].
    pub beyond_reach_m: f64,
    /// Whether a joint was clamped at a limit.
    pub clamped: bool,
}

/// The joint angles that put the sole at `target` (in the base frame), clamped into the limits;
/// never NaN. An out-of-reach target gets the knee at its limit (stretched or folded) with the
/// leg pointing at the target, and says by how much it is beyond reach.
pub fn solve_nearest(g: &LegGeometry, target: &Pose) -> Result<LegSolution, IkError> {
    if !target.is_finite() {
        return Err(IkError::NonFinite);
    }
    let (dy, dz, dka) = (g.d_hk_y, g.d_hk_z, g.d_ka);
    let r_ank = target.rot * g.sole.rot.transpose();
    let p_ank = target.pos - r_ank * g.sole.pos;
    // m: the ankle seen from the hip, in the foot frame: m = R_x(q6)^T h, h = (h_x, d_y, h_z).
    let m = r_ank.transpose() * (p_ank - g.hip);
    let rho2 = m.y * m.y + m.z * m.z;
    let mut beyond: f64 = 0.0;
    let hz2 = rho2 - dy * dy;
    if hz2 < 0.0 {
        beyond = beyond.max(dy - rho2.sqrt());
    }
    let hz = -hz2.max(0.0).sqrt(); // the hip is above the ankle
    // Ankle roll: (m_y, m_z) = R_x(−q6) (d_y, h_z). Its sine and cosine are kept for the hip
    // below, as are the other angles' (the inlined atan2 of `super::trig`, within 4 ulp).
    let (num6, den6) = (m.y * hz - m.z * dy, m.y * dy + m.z * hz);
    let r6 = (num6 * num6 + den6 * den6).sqrt();
    let (q6, (s6, c6)) = if rho2 > 0.0 && r6 > 0.0 {
        (atan2(num6, den6), (num6 / r6, den6 / r6))
    } else {
        (0.0, (0.0, 1.0))
    };
    let hx = m.x;
    // Knee by the triangle: |h_xz|² = d_z² + d_ka² + 2 d_z d_ka cos q4.
    let l = (hx * hx + hz * hz).sqrt();
    let (reach_max, reach_min) = (dz + dka, (dz - dka).abs());
    if l > reach_max {
        beyond = beyond.max(l - reach_max);
    } else if l < reach_min {
        beyond = beyond.max(reach_min - l);
    }
    let c4 = ((l * l - dz * dz - dka * dka) / (2.0 * dz * dka)).clamp(-1.0, 1.0);
    let mut q = [0.0; 6];
    let t4 = c4.acos();
    q[3] = t4.clamp(g.lower[3], g.upper[3]);
    // Ankle pitch: h = R_y(q5)^T g_k with g_k = R_y(q4)^T (0, d_y, −d_z) + (0, 0, −d_ka).
    let (s4, c4) = if q[3] == t4 {
        (((1.0 - c4) * (1.0 + c4)).sqrt(), c4)
    } else {
        trig::sin_cos(q[3])
    };
    let (gx, gz) = (dz * s4, -dz * c4 - dka);
    q[4] = wrap(atan2(hz, hx) - atan2(gz, gx));
    q[5] = q6;
    // Hip: R_z(q1) R_x(q2) R_y(q3) = R_ank R_x(q6)^T R_y(q4 + q5)^T. The angle q4 + q5 is
    // q4 + ∠h − ∠g_k: its cosine and sine by complex products of the three.
    let (lg, lh) = ((gx * gx + gz * gz).sqrt(), l);
    let (ch, sh) = if lh > 0.0 {
        (hx / lh, hz / lh)
    } else {
        (1.0, 0.0)
    };
    let (cg, sg) = if lg > 0.0 {
        (gx / lg, gz / lg)
    } else {
        (1.0, 0.0)
    };
    let (ca, sa) = (ch * cg + sh * sg, sh * cg - ch * sg); // ∠h − ∠g_k
    let (c45, s45) = (c4 * ca - s4 * sa, s4 * ca + c4 * sa);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c6, s6, 0.0, -s6, c6); // R_x(−q6)
    let ry = Matrix3::new(c45, 0.0, -s45, 0.0, 1.0, 0.0, s45, 0.0, c45); // R_y(−(q4 + q5))
    let r_hip = r_ank * rx * ry;
    q[1] = asin(r_hip[(2, 1)].clamp(-1.0, 1.0));
    q[0] = atan2(-r_hip[(0, 1)], r_hip[(1, 1)]);
    q[2] = atan2(-r_hip[(2, 0)], r_hip[(2, 2)]);
    let mut clamped = false;
    for ((qi, lo), hi) in q.iter_mut().zip(g.lower).zip(g.upper) {
        let c = qi.clamp(lo, hi);
        clamped |= c != *qi;
        *qi = c;
    }
    Ok(LegSolution {
        q,
        beyond_reach_m: beyond,
        clamped,
    })
}

/// The exact in-limit solution for the sole at `target` (in the base frame), or why there is
/// none.
pub fn solve(g: &LegGeometry, target: &Pose) -> Result<[f64; 6], IkError> {
    let s = solve_nearest(g, target)?;
    if s.beyond_reach_m > 0.0 {
        return Err(IkError::OutOfReach {
            beyond_m: s.beyond_reach_m,
        });
    }
    if s.clamped {
        // Report the joint that needed clamping, from the unclamped angles.
        let raw = raw_angles(g, target);
        let (i, a) = raw
            .iter()
            .enumerate()
            .map(|(i, a)| (i, *a))
            .max_by(|x, y| violation(g, x.0, x.1).total_cmp(&violation(g, y.0, y.1)))
            .unwrap_or((0, 0.0));
        return Err(IkError::JointLimits {
            joint: g.joints[i],
            angle_rad: a,
            lower: g.lower[i],
            upper: g.upper[i],
        });
    }
    Ok(s.q)
}

fn violation(g: &LegGeometry, i: usize, a: f64) -> f64 {
    (g.lower[i] - a).max(a - g.upper[i])
}

/// The solution with no limits at all (for error reports).
fn raw_angles(g: &LegGeometry, target: &Pose) -> [f64; 6] {
    let unlimited = LegGeometry {
        lower: [-f64::INFINITY; 6],
        upper: [f64::INFINITY; 6],
        ..g.clone()
    };
    solve_nearest(&unlimited, target).map_or([0.0; 6], |s| s.q)
}

/// Forward kinematics of the leg alone: the sole frame in the base frame at joint angles `q`.
pub fn forward(g: &LegGeometry, q: &[f64; 6]) -> Pose {
    g.frames(q, &mut [(Vector3::zeros(), Vector3::zeros()); 6])
}

impl super::numeric::Limb<6> for LegGeometry {
    fn frames(&self, q: &[f64; 6], joints: &mut [(Vector3<f64>, Vector3<f64>); 6]) -> Pose {
        let r1 = rot_z(q[0]);
        let r2 = r1 * rot_x(q[1]);
        let r3 = r2 * rot_y(q[2]);
        let r4 = r3 * rot_y(q[3]);
        let r5 = r4 * rot_y(q[4]);
        let r6 = r5 * rot_x(q[5]);
        let knee = self.hip + r3 * Vector3::new(0.0, self.d_hk_y, -self.d_hk_z);
        let ankle = knee + r4 * Vector3::new(0.0, 0.0, -self.d_ka);
        *joints = [
            (self.hip, Vector3::z()),
            (self.hip, r1.column(0).into()),
            (self.hip, r2.column(1).into()),
            (knee, r3.column(1).into()),
            (ankle, r4.column(1).into()),
            (ankle, r5.column(0).into()),
        ];
        Pose {
            pos: ankle,
            rot: r6,
        }
        .compose(&self.sole)
    }

    fn limits(&self) -> (&[f64; 6], &[f64; 6]) {
        (&self.lower, &self.upper)
    }
}

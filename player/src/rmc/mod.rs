//! Resolved Momentum Control (Kajita et al. 2003; thesis §3.1): from target momenta and limb
//! targets to whole-body joint motion, each control cycle.
//!
//! - [`analytic`]: the thesis's method (Eqs. 10–13): closed-form limb IK, one momentum solve
//!   for the base and the free joints, closed-form IK again. No iteration.
//! - [`ik_only`]: the thesis's comparison for the kick: the limbs by IK, the base with the CoM
//!   reference, no momentum solve.
//! - [`jacobian`]: the original method (Kajita et al. 2003; Algorithm 1, Eqs. 5–9): the limbs
//!   by their Jacobians, iterated within the cycle.
//!
//! Joints are split into IK joints (the limbs given targets: both legs, and the arms when
//! they have hand targets) and free joints (chest, neck, and the arms when they have none),
//! which the momentum solve moves. Joints in neither set hold still.

pub mod analytic;
pub mod ik_only;
pub mod jacobian;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use wbc_model::kinematics::{Momentum, skew};

use wbc_model::RobotModel;
use wbc_model::ik::{GeometryError, Pose, Side, arm::ArmGeometry, leg::LegGeometry};

/// Which joints the IK drives and which the momentum solve moves.
#[derive(Debug, Clone, PartialEq)]
pub struct RmcModel {
    /// Right, left leg.
    pub legs: [LegGeometry; 2],
    /// Right, left arm.
    pub arms: [ArmGeometry; 2],
    /// Whether the arms are IK joints (hand targets) or free.
    pub arms_ik: bool,
    /// Free joint ids (model joint indices), in model order.
    pub free: Vec<usize>,
    /// The limb tips' sites: right sole, left sole, right hand, left hand.
    pub tip_sites: [usize; 4],
}

impl RmcModel {
    /// HRP-4's limbs from `model`; free joints: chest and neck, plus the arms when `arms_ik`
    /// is false (the kick: legs only). The hand joints hold still.
    pub fn new(model: &RobotModel, arms_ik: bool) -> Result<Self, GeometryError> {
        let legs = [
            LegGeometry::from_model(model, Side::Right)?,
            LegGeometry::from_model(model, Side::Left)?,
        ];
        let arms = [
            ArmGeometry::from_model(model, Side::Right)?,
            ArmGeometry::from_model(model, Side::Left)?,
        ];
        let mut free: Vec<usize> = ["CHEST_P", "CHEST_Y", "NECK_Y", "NECK_P"]
            .iter()
            .filter_map(|n| model.joint_id(n))
            .collect();
        if !arms_ik {
            free.extend(arms.iter().flat_map(|a| a.joints));
        }
        free.sort_unstable();
        let mut tip_sites = [0; 4];
        for (t, name) in tip_sites
            .iter_mut()
            .zip(["r_sole", "l_sole", "r_hand", "l_hand"])
        {
            *t = model.site_id(name).ok_or_else(|| GeometryError {
                joint: name.to_string(),
                what: "no such site".into(),
            })?;
        }
        Ok(Self {
            legs,
            arms,
            arms_ik,
            free,
            tip_sites,
        })
    }

    /// The IK joint ids, legs then (if IK) arms.
    pub fn ik_joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.legs.iter().flat_map(|l| l.joints).chain(
            self.arms
                .iter()
                .filter(|_| self.arms_ik)
                .flat_map(|a| a.joints),
        )
    }
}

/// The momentum targets of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumTarget {
    /// Linear momentum P_ref [kg m/s].
    pub p: Vector3<f64>,
    /// Angular momentum about the CoM L_ref [kg m²/s] (thesis Eq. 69: 0).
    pub l: Vector3<f64>,
}

impl MomentumTarget {
    /// P_ref = m ξ_com^ref, L_ref = 0 (thesis §3.1).
    pub fn from_com_velocity(mass: f64, v: Vector3<f64>) -> Self {
        Self {
            p: v * mass,
            l: Vector3::zeros(),
        }
    }

    /// The feedback form of Eqs. (67)–(68): P_xy = m K_p (c_ref − c), P_z = m K_p (z_B,ref −
    /// z_B), L_ref = 0.
    pub fn feedback(
        mass: f64,
        kp: f64,
        com_ref: Vector3<f64>,
        com: Vector3<f64>,
        z_base_ref: f64,
        z_base: f64,
    ) -> Self {
        Self {
            p: Vector3::new(com_ref.x - com.x, com_ref.y - com.y, z_base_ref - z_base)
                * (mass * kp),
            l: Vector3::zeros(),
        }
    }
}

/// One cycle's targets, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// ξ_com^ref: the CoM velocity reference [m/s] (step 1 moves the base by it).
    pub com_velocity: Vector3<f64>,
    /// P_ref and L_ref.
    pub momentum: MomentumTarget,
    /// Right, left sole poses.
    pub feet: [Pose; 2],
    /// Right, left hand poses (used when the arms are IK joints).
    pub hands: [Pose; 2],
    /// ξ_IK^ref of Algorithm 1: the limbs' reference twists over the cycle (right leg, left
    /// leg, right arm, left arm) [m/s, rad/s], fed forward by the Jacobian RMC's first
    /// iteration; `None`: the limbs close their errors by the gain alone. The analytic RMC
    /// puts the limbs on their targets and needs none.
    pub limb_velocity: Option<[Vector6<f64>; 4]>,
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// The base twist ξ_B = [v_B; ω_B] applied [m/s, rad/s].
    pub base_twist: Vector6<f64>,
    /// Joints clamped at a position or velocity limit this cycle.
    pub clamped: usize,
    /// Limb targets out of reach this cycle (solved to the nearest pose).
    pub unreachable: usize,
    /// Largest distance beyond reach among them [m].
    pub beyond_reach_m: f64,
    /// Per limb (right leg, left leg, right arm, left arm): how far its target was beyond
    /// reach (0: reachable) [m].
    pub out_of_reach_m: [f64; 4],
    /// Per limb: a joint was clamped at a position or velocity limit.
    pub limb_clamped: [bool; 4],
}

/// The limbs in [`StepReport`]'s order.
pub const LIMBS: [&str; 4] = ["right leg", "left leg", "right arm", "left arm"];

/// A of Eq. (13) into `a` (6 × (6 + n_free)): [[m E, −m [r_B→C]×, M_free], [0, Ĩ, H_free]].
pub fn momentum_a(mom: &Momentum, free: &[usize], a: &mut wbc_model::kinematics::Matrix6xN) {
    let m = mom.mass;
    a.fill(0.0);
    for i in 0..3 {
        a[(i, i)] = m;
    }
    a.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-m * skew(&mom.r_b_to_c)));
    a.fixed_view_mut::<3, 3>(3, 3).copy_from(&mom.inertia);
    for (c, &j) in free.iter().enumerate() {
        a.fixed_view_mut::<3, 1>(0, 6 + c)
            .copy_from(&mom.m_theta.column(j));
        a.fixed_view_mut::<3, 1>(3, 6 + c)
            .copy_from(&mom.h_theta.column(j));
    }
}

/// Joint `j`'s column of [M_θ; H_θ]: the momentum per unit joint velocity.
pub fn momentum_column(mom: &Momentum, j: usize) -> Vector6<f64> {
    Vector6::new(
        mom.m_theta[(0, j)],
        mom.m_theta[(1, j)],
        mom.m_theta[(2, j)],
        mom.h_theta[(0, j)],
        mom.h_theta[(1, j)],
        mom.h_theta[(2, j)],
    )
}

/// Damped least-squares solve x = Aᵀ (A Aᵀ + λ² I)⁻¹ y for a 6-row A given as A Aᵀ; returns
/// (A Aᵀ + λ² I)⁻¹ y. Never NaN: a singular system gets the damped answer, λ grows if needed.
pub fn dls_6(aat: &Matrix6<f64>, y: &Vector6<f64>, lambda: f64) -> Vector6<f64> {
    let mut l2 = lambda * lambda;
    for _ in 0..8 {
        let mut m = *aat;
        for i in 0..6 {
            m[(i, i)] += l2;
        }
        if let Some(c) = m.cholesky() {
            let x = c.solve(y);
            if x.iter().all(|v| v.is_finite()) {
                return x;
            }
        }
        l2 = (l2 * 100.0).max(1e-12);
    }
    Vector6::zeros()
}

/// exp([ω]×): rotation by the vector ω [rad].
pub fn rotation_exp(w: &Vector3<f64>) -> Matrix3<f64> {
    *nalgebra::Rotation3::new(*w).matrix()
}

/// [P; L] of the motion from joint angles `q0` to `q` in `dt` with base twist `twist`, by the
/// momentum matrices of Eq. (1) at the cycle's start.
pub fn achieved_momentum(
    mom: &Momentum,
    twist: &Vector6<f64>,
    q: &[f64],
    q0: &[f64],
    dt: f64,
) -> Vector6<f64> {
    let (v, w) = (
        twist.fixed_rows::<3>(0).into_owned(),
        twist.fixed_rows::<3>(3).into_owned(),
    );
    let mut p = mom.mass * v - mom.mass * skew(&mom.r_b_to_c) * w;
    let mut l = mom.inertia * w;
    for (j, (a, b)) in q.iter().zip(q0).enumerate() {
        let qd = (a - b) / dt;
        if qd != 0.0 {
            p += mom.m_theta.column(j) * qd;
            l += mom.h_theta.column(j) * qd;
        }
    }
    Vector6::new(p.x, p.y, p.z, l.x, l.y, l.z)
}

/// The 6-vector twist that takes `from` to `to` in `dt` [m/s, rad/s] (world).
pub fn twist_between(from: &Pose, to: &Pose, dt: f64) -> Vector6<f64> {
    let dp = (to.pos - from.pos) / dt;
    let w = wbc_model::kinematics::rotation_log(&(to.rot * from.rot.transpose())) / dt;
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

/// The end of a cycle: every joint's motion limited to its velocity limit over `dt` (counted
/// in `clamped`), and a non-finite result refused — the previous configuration (`q0`, `p0`,
/// `r0`) is restored, so NaN is never streamed to a robot.
pub(crate) fn finish_cycle(
    model: &wbc_model::RobotModel,
    state: &mut wbc_model::RobotState,
    q0: &[f64],
    (p0, r0): (Vector3<f64>, Matrix3<f64>),
    dt: f64,
    clamped: &mut usize,
) -> Result<(), wbc_model::ik::IkError> {
    for (j, jt) in model.joints.iter().enumerate() {
        let max = jt.velocity_limit * dt;
        let d = state.q[j] - q0[j];
        if d.abs() > max {
            state.q[j] = q0[j] + d.clamp(-max, max);
            *clamped += 1;
        }
    }
    let finite = state
        .base_pos
        .iter()
        .chain(state.base_rot.iter())
        .chain(state.q.iter())
        .all(|x| x.is_finite());
    if !finite {
        state.base_pos = p0;
        state.base_rot = r0;
        state.q.copy_from_slice(q0);
        return Err(wbc_model::ik::IkError::NonFinite);
    }
    Ok(())
}

/// The weight of column `c` of A in the weighted minimum-norm solve: w² on the base's angular
/// velocity (columns 3..6), 1 elsewhere.
pub(crate) fn column_weight(c: usize, base_rotation_weight: f64) -> f64 {
    if (3..6).contains(&c) {
        base_rotation_weight * base_rotation_weight
    } else {
        1.0
    }
}

/// A W Aᵀ with W the column weights of [`column_weight`].
pub(crate) fn weighted_gram(
    a: &wbc_model::kinematics::Matrix6xN,
    base_rotation_weight: f64,
) -> Matrix6<f64> {
    let mut aat = Matrix6::zeros();
    for c in 0..a.ncols() {
        let col = a.column(c);
        aat += col * col.transpose() * column_weight(c, base_rotation_weight);
    }
    aat
}

//! The thesis's RMC with closed-form IK (§3.1.2, Eqs. 10–13):
//! 1. IK joints from the closed-form IK with ξ_B = ξ_com^ref and θ̇_free = 0 (Eq. 10);
//! 2. ξ_B and θ̇_free from the momentum equation, [ξ_B; θ̇_free] = A⁺ y (Eqs. 11–13);
//! 3. IK joints again for the new base, so the limbs land exactly on their targets.
//!
//! With `refinements > 0`, steps 2–3 repeat with the θ̇_IK of the last step 3: the momentum
//! then matches its target more closely (the thesis's method is `refinements = 0`).

use nalgebra::{Matrix6, Vector3, Vector6};

use super::{RmcModel, StepReport, Targets, achieved_momentum, dls_6, rotation_exp, twist_between};
use wbc_model::ik::{IkError, Pose, arm, leg};
use wbc_model::kinematics::{
    KinematicsData, Matrix6xN, Momentum, forward_kinematics, momentum_matrices,
};
use wbc_model::{RobotModel, RobotState};

/// Preallocated buffers for one robot.
#[derive(Debug, Clone)]
pub struct Workspace {
    kin: KinematicsData,
    /// The state `kin` holds the full kinematics of (inertias included) when `kin_valid`: a
    /// step that starts where the last one ended reuses them.
    kin_state: RobotState,
    kin_valid: bool,
    mom: Momentum,
    /// A of Eq. (13), 6 × (6 + n_free).
    a: Matrix6xN,
    q0: Vec<f64>,
    qdot_ik: Vec<f64>,
    z: Vec<f64>,
    jac: Matrix6xN,
}

impl Workspace {
    /// Buffers for `model` and the joint split of `rmc`.
    pub fn new(model: &RobotModel, rmc: &RmcModel) -> Self {
        Self {
            kin: KinematicsData::new(model),
            kin_state: RobotState::zero(model),
            kin_valid: false,
            mom: Momentum::new(model),
            a: Matrix6xN::zeros(6 + rmc.free.len()),
            q0: vec![0.0; model.nq()],
            qdot_ik: vec![0.0; model.nq()],
            z: vec![0.0; 6 + rmc.free.len()],
            jac: Matrix6xN::zeros(model.nv()),
        }
    }

    /// The kinematics of the last state seen (after [`step`], of the state it produced).
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kin
    }

    /// The momentum matrices at the start of the last step.
    pub fn momentum(&self) -> &Momentum {
        &self.mom
    }
}

/// How step 2 accounts for the IK joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MomentumSolve {
    /// The thesis's Eq. (12): θ̇_IK from step 1 (base moving with the CoM reference) is taken
    /// as given. The momentum is then off by about (k/m)² of its target, k the mass the limbs
    /// move against the base; a CoM feedback (Eqs. 67–68) corrects the drift over cycles.
    #[default]
    Thesis,
    /// θ̇_IK as the limbs' Jacobians say it follows from ξ_B and θ̇_free (the substitution of
    /// Eq. 5 into Eq. 1, as in Eq. 6), solved once; step 3 still places the limbs by
    /// closed-form IK. The momentum then matches its target to first order in dt.
    LimbJacobians,
}

/// Options of the analytic method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Step 2's treatment of the IK joints.
    pub momentum: MomentumSolve,
    /// Repetitions of steps 2–3 (0: the thesis's method).
    pub refinements: usize,
    /// Damping λ of the momentum solve's pseudo-inverse.
    pub damping: f64,
    /// Weight w of the base's angular velocity in the minimum-norm solve (cost ∝ |ω_B|² / w²):
    /// 1 is the plain pseudo-inverse; below 1 the free joints take more of the angular
    /// momentum and the waist rolls less.
    pub base_rotation_weight: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            momentum: MomentumSolve::Thesis,
            refinements: 0,
            damping: 1e-9,
            base_rotation_weight: 1.0,
        }
    }
}

/// Closed-form IK of every IK limb for the base at `base` (world), writing the joint angles
/// into `state.q`. The arms' base link (torso) is placed from the current free joints.
pub(super) fn solve_limbs(
    model: &RobotModel,
    rmc: &RmcModel,
    state: &mut RobotState,
    targets: &Targets,
    dt: f64,
    report: &mut StepReport,
) -> Result<(), IkError> {
    let base = Pose {
        pos: state.base_pos,
        rot: state.base_rot,
    };
    let inv = base.inverse();
    for (limb, (g, target)) in rmc.legs.iter().zip(&targets.feet).enumerate() {
        let s = leg::solve_nearest(g, &inv.compose(target))?;
        note(report, limb, s.beyond_reach_m, s.clamped);
        for (i, &j) in g.joints.iter().enumerate() {
            state.q[j] = s.q[i];
        }
    }
    if rmc.arms_ik {
        for (side, (g, target)) in rmc.arms.iter().zip(&targets.hands).enumerate() {
            // The torso follows the base and the (already updated) chest joints.
            let (pos, rot) = wbc_model::kinematics::link_pose(model, state, g.base_link);
            let torso = Pose { pos, rot };
            let current = g.joints.map(|j| state.q[j]);
            // Continuity: no joint may need more than its velocity limit over the cycle.
            let max_step = g.joints.map(|j| model.joints[j].velocity_limit * dt);
            let s = arm::solve_tracking(g, &torso.inverse().compose(target), &current, &max_step)?;
            note(report, 2 + side, s.beyond_reach_m, s.clamped);
            for (i, &j) in g.joints.iter().enumerate() {
                state.q[j] = s.q[i];
            }
        }
    }
    Ok(())
}

fn note(report: &mut StepReport, limb: usize, beyond: f64, clamped: bool) {
    if beyond > 0.0 {
        report.unreachable += 1;
        report.beyond_reach_m = report.beyond_reach_m.max(beyond);
        report.out_of_reach_m[limb] = report.out_of_reach_m[limb].max(beyond);
    }
    report.clamped += usize::from(clamped);
    report.limb_clamped[limb] |= clamped;
}

/// Damping λ of the limbs' Jacobian pseudo-inverses, J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹: keeps the
/// substitution bounded when a leg stretches straight (its Jacobian turns singular).
pub const LIMB_DAMPING: f64 = 1e-2;

/// The substitution θ̇_limb = J_limb⁺ (ξ_tip,ref − J_rest [ξ_B; θ̇_free]) for every IK limb
/// (Eq. 5, generalised to arms on the chest): A ← A − M_limb J_limb⁺ J_rest, and
/// `y_limbs` = Σ M_limb J_limb⁺ ξ_tip,ref. Uses the kinematics of the cycle's start.
fn limb_substitution(
    model: &RobotModel,
    rmc: &RmcModel,
    work: &mut Workspace,
    targets: &Targets,
    dt: f64,
    y_limbs: &mut Vector6<f64>,
) {
    // work.kin holds the kinematics of the cycle's start (state is still unchanged).
    let limbs: [(&[usize], &Pose); 4] = [
        (&rmc.legs[0].joints, &targets.feet[0]),
        (&rmc.legs[1].joints, &targets.feet[1]),
        (&rmc.arms[0].joints, &targets.hands[0]),
        (&rmc.arms[1].joints, &targets.hands[1]),
    ];
    let n_limbs = if rmc.arms_ik { 4 } else { 2 };
    for (li, &(joints, target)) in limbs.iter().enumerate().take(n_limbs) {
        let site = rmc.tip_sites[li];
        let (pos, rot) = wbc_model::kinematics::site_pose(model, &work.kin, site);
        let link = model.sites[site].link;
        wbc_model::kinematics::point_jacobian(model, &work.kin, link, &pos, &mut work.jac);
        let xi_ref = twist_between(&Pose { pos, rot }, target, dt);
        // J_limb (6 × n_l, n_l = 6 or 7) and its pseudo-inverse via (J Jᵀ)⁻¹.
        let mut jjt = Matrix6::zeros();
        for &j in joints {
            let c = work.jac.column(6 + j);
            jjt += c * c.transpose();
        }
        for k in 0..6 {
            jjt[(k, k)] += LIMB_DAMPING * LIMB_DAMPING;
        }
        let Some(inv) = jjt.try_inverse() else {
            continue;
        };
        // M_limb Jᵀ (J Jᵀ)⁻¹: the momentum per unit tip twist.
        let mut mj = Matrix6::zeros();
        for &j in joints {
            let c = work.jac.column(6 + j);
            let mcol = super::momentum_column(&work.mom, j);
            mj += mcol * c.transpose();
        }
        let g = mj * inv;
        *y_limbs += g * xi_ref;
        // A ← A − G J_rest, J_rest: the tip Jacobian's base and free-joint columns.
        for col in 0..6 + rmc.free.len() {
            let jc = if col < 6 {
                work.jac.column(col).into_owned()
            } else {
                work.jac.column(6 + rmc.free[col - 6]).into_owned()
            };
            let delta = g * jc;
            for r in 0..6 {
                work.a[(r, col)] -= delta[r];
            }
        }
    }
}

/// One control cycle of `dt` [s]: updates `state` (base pose and joint angles) towards
/// `targets`. Joint velocities are limited to each joint's velocity limit and positions to
/// its range (counted in the report); the result is never NaN.
pub fn step(
    model: &RobotModel,
    rmc: &RmcModel,
    work: &mut Workspace,
    state: &mut RobotState,
    targets: &Targets,
    dt: f64,
    opts: &Options,
) -> Result<StepReport, IkError> {
    let mut report = StepReport::default();
    work.q0.copy_from_slice(&state.q);
    let (p0, r0) = (state.base_pos, state.base_rot);
    if !(work.kin_valid && work.kin_state == *state) {
        forward_kinematics(model, state, &mut work.kin);
    }
    work.kin_valid = false;
    momentum_matrices(model, &work.kin, &mut work.mom);

    // A (Eq. 13) at the state the cycle started from.
    super::momentum_a(&work.mom, &rmc.free, &mut work.a);
    let mut y_limbs = Vector6::zeros();
    if opts.momentum == MomentumSolve::LimbJacobians {
        limb_substitution(model, rmc, work, targets, dt, &mut y_limbs);
    } else {
        // Step 1 (Eq. 10): the base moves with the CoM reference, the free joints stay.
        state.base_pos = p0 + targets.com_velocity * dt;
        solve_limbs(model, rmc, state, targets, dt, &mut report)?;
    }
    let a = &work.a;
    // Weighted minimum norm: the base rotation's columns count w² (w = base_rotation_weight).
    let weight = |c: usize| super::column_weight(c, opts.base_rotation_weight);
    let aat = super::weighted_gram(a, opts.base_rotation_weight);

    let mut twist = Vector6::zeros();
    for pass in 0..=opts.refinements {
        // θ̇_IK from this pass's IK solution.
        // A joint cannot move faster than its limit (finish_cycle clamps it there): a faster
        // θ̇_IK is a branch jump of the IK near a singularity, and fed into Eq. (12) it would
        // throw the base.
        for j in rmc.ik_joints() {
            let v = model.joints[j].velocity_limit;
            work.qdot_ik[j] = ((state.q[j] - work.q0[j]) / dt).clamp(-v, v);
        }
        // Eq. (12): y = [P_ref; L_ref] − [M_IK; H_IK] θ̇_IK.
        let mut y = Vector6::new(
            targets.momentum.p.x,
            targets.momentum.p.y,
            targets.momentum.p.z,
            targets.momentum.l.x,
            targets.momentum.l.y,
            targets.momentum.l.z,
        );
        let correcting = opts.momentum == MomentumSolve::LimbJacobians && pass > 0;
        if correcting {
            // Newton-like correction: what the last pass achieved, against the target.
            let achieved = achieved_momentum(&work.mom, &twist, &state.q, &work.q0, dt);
            y -= achieved;
        } else if opts.momentum == MomentumSolve::LimbJacobians {
            y -= y_limbs;
        } else {
            for j in rmc.ik_joints() {
                let qd = work.qdot_ik[j];
                for r in 0..3 {
                    y[r] -= work.mom.m_theta[(r, j)] * qd;
                    y[3 + r] -= work.mom.h_theta[(r, j)] * qd;
                }
            }
        }
        // Eq. (11): [ξ_B; θ̇_free] = A⁺ y (min-norm, damped).
        let w6 = dls_6(&aat, &y, opts.damping);
        for (c, z) in work.z.iter_mut().enumerate() {
            let dz: f64 = weight(c) * (0..6).map(|r| a[(r, c)] * w6[r]).sum::<f64>();
            *z = if correcting { *z + dz } else { dz };
        }
        twist = Vector6::from_column_slice(&work.z[..6]);
        // Step 3: move the base and the free joints, then the limbs again.
        state.base_pos = p0 + Vector3::new(twist[0], twist[1], twist[2]) * dt;
        state.base_rot = rotation_exp(&(Vector3::new(twist[3], twist[4], twist[5]) * dt)) * r0;
        for (c, &j) in rmc.free.iter().enumerate() {
            let jt = &model.joints[j];
            let v = work.z[6 + c].clamp(-jt.velocity_limit, jt.velocity_limit);
            let q = (work.q0[j] + v * dt).clamp(jt.lower, jt.upper);
            if pass == opts.refinements && (v != work.z[6 + c] || q != work.q0[j] + v * dt) {
                report.clamped += 1;
            }
            state.q[j] = q;
        }
        solve_limbs(model, rmc, state, targets, dt, &mut report)?;
    }
    super::finish_cycle(model, state, &work.q0, (p0, r0), dt, &mut report.clamped)?;
    report.base_twist = twist;
    // The kinematics of the state produced: the caller's CoM, and the next step's start.
    forward_kinematics(model, state, &mut work.kin);
    let k = &mut work.kin_state;
    (k.base_pos, k.base_rot) = (state.base_pos, state.base_rot);
    k.q.copy_from_slice(&state.q);
    work.kin_valid = true;
    Ok(report)
}

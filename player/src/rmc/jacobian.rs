//! The original RMC (Kajita et al. 2003; thesis §3.1.1, Algorithm 1, Eqs. 5–9): the IK joints
//! follow their limbs' Jacobians, θ̇_limb = J_limb⁺ (ξ_tip − J_rest [ξ_B; θ̇_free]) (Eq. 5),
//! substituted into the momentum equation (Eq. 6) and solved for ξ_B and θ̇_free by a damped
//! pseudo-inverse (Eqs. 7–9, all six momentum components selected). Being first order, it
//! iterates within the cycle — up to n times, until the limbs are within ε of their targets —
//! each iteration closing K_p of the remaining limb error and the remaining momentum.

use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};

use super::{RmcModel, StepReport, Targets, achieved_momentum, dls_6, rotation_exp, twist_between};
use wbc_model::ik::{IkError, Pose};
use wbc_model::kinematics::{
    KinematicsData, Matrix6xN, Momentum, forward_kinematics, momentum_matrices, point_jacobian,
    site_pose,
};
use wbc_model::{RobotModel, RobotState};

/// Algorithm 1's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Most iterations n per cycle.
    pub max_iterations: usize,
    /// Stop when every limb is within ε of its target [m and rad] and the cycle's momentum
    /// within m ε of its target.
    pub tolerance: f64,
    /// Gain K_p: the share of the remaining error each iteration closes (thesis: 0.1).
    pub gain: f64,
    /// Damping λ of the momentum solve's pseudo-inverse.
    pub damping: f64,
    /// Damping λ of the limbs' Jacobian pseudo-inverses [m or rad] (bounded near a straight leg).
    pub limb_damping: f64,
    /// Weight of the base's angular velocity in the minimum-norm solve (1: plain).
    pub base_rotation_weight: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-9,
            gain: 0.1,
            damping: 1e-9,
            limb_damping: super::analytic::LIMB_DAMPING,
            base_rotation_weight: 1.0,
        }
    }
}

/// What a cycle did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JacobianReport {
    /// The cycle's report (base twist over the whole cycle, clamps).
    pub step: StepReport,
    /// Iterations used.
    pub iterations: usize,
    /// Largest limb error left [m or rad].
    pub limb_error: f64,
}

/// Preallocated buffers.
#[derive(Debug, Clone)]
pub struct Workspace {
    kin: KinematicsData,
    mom: Momentum,
    start_mom: Momentum,
    a: Matrix6xN,
    jac: Matrix6xN,
    /// Per limb: J⁺ (rows: the limb's joints, up to 7) and the tip Jacobian's base and
    /// free-joint columns.
    jinv: [SMatrix<f64, 7, 6>; 4],
    jrest: [Matrix6xN; 4],
    xi_ref: [Vector6<f64>; 4],
    q0: Vec<f64>,
    z: Vec<f64>,
}

impl Workspace {
    /// Buffers for `model` and `rmc`.
    pub fn new(model: &RobotModel, rmc: &RmcModel) -> Self {
        let nf = 6 + rmc.free.len();
        Self {
            kin: KinematicsData::new(model),
            mom: Momentum::new(model),
            start_mom: Momentum::new(model),
            a: Matrix6xN::zeros(nf),
            jac: Matrix6xN::zeros(model.nv()),
            jinv: [SMatrix::zeros(); 4],
            jrest: [
                Matrix6xN::zeros(nf),
                Matrix6xN::zeros(nf),
                Matrix6xN::zeros(nf),
                Matrix6xN::zeros(nf),
            ],
            xi_ref: [Vector6::zeros(); 4],
            q0: vec![0.0; model.nq()],
            z: vec![0.0; nf],
        }
    }
}

fn limb_joints(rmc: &RmcModel, i: usize) -> &[usize] {
    if i < 2 {
        &rmc.legs[i].joints
    } else {
        &rmc.arms[i - 2].joints
    }
}

/// One control cycle of `dt` [s] (Algorithm 1).
pub fn step(
    model: &RobotModel,
    rmc: &RmcModel,
    work: &mut Workspace,
    state: &mut RobotState,
    targets: &Targets,
    dt: f64,
    opts: &Options,
) -> Result<JacobianReport, IkError> {
    let n_limbs = if rmc.arms_ik { 4 } else { 2 };
    let tips: [Pose; 4] = [
        targets.feet[0],
        targets.feet[1],
        targets.hands[0],
        targets.hands[1],
    ];
    work.q0.copy_from_slice(&state.q);
    let (p0, r0) = (state.base_pos, state.base_rot);
    forward_kinematics(model, state, &mut work.kin);
    momentum_matrices(model, &work.kin, &mut work.start_mom);
    let target = Vector6::new(
        targets.momentum.p.x,
        targets.momentum.p.y,
        targets.momentum.p.z,
        targets.momentum.l.x,
        targets.momentum.l.y,
        targets.momentum.l.z,
    );
    let mut report = JacobianReport::default();
    for it in 0..opts.max_iterations.max(1) {
        if it > 0 {
            forward_kinematics(model, state, &mut work.kin);
        }
        momentum_matrices(model, &work.kin, &mut work.mom);
        // Limb errors and Jacobians (Algorithm 1: FK, error vector).
        let mut worst: f64 = 0.0;
        for (i, tip) in tips.iter().enumerate().take(n_limbs) {
            let site = rmc.tip_sites[i];
            let (pos, rot) = site_pose(model, &work.kin, site);
            let e = twist_between(&Pose { pos, rot }, tip, 1.0);
            worst = worst
                .max(e.fixed_rows::<3>(0).norm())
                .max(e.fixed_rows::<3>(3).norm());
            // Algorithm 1: ξ_IK^ref fed forward, K_p closing the error left beyond it.
            work.xi_ref[i] = match targets.limb_velocity.filter(|_| it == 0) {
                Some(v) => v[i] + (e - v[i] * dt) * (opts.gain / dt),
                None => e * (opts.gain / dt),
            };
            point_jacobian(
                model,
                &work.kin,
                model.sites[site].link,
                &pos,
                &mut work.jac,
            );
            let joints = limb_joints(rmc, i);
            let mut jjt = Matrix6::zeros();
            for &j in joints {
                let c = work.jac.column(6 + j);
                jjt += c * c.transpose();
            }
            for k in 0..6 {
                jjt[(k, k)] += opts.limb_damping * opts.limb_damping;
            }
            let inv = jjt.try_inverse().unwrap_or_else(Matrix6::zeros);
            work.jinv[i].fill(0.0);
            for (r, &j) in joints.iter().enumerate() {
                let row = work.jac.column(6 + j).transpose() * inv;
                work.jinv[i].fixed_view_mut::<1, 6>(r, 0).copy_from(&row);
            }
            for c in 0..6 + rmc.free.len() {
                let col = if c < 6 { c } else { 6 + rmc.free[c - 6] };
                let jc = work.jac.column(col).into_owned();
                work.jrest[i].fixed_view_mut::<6, 1>(0, c).copy_from(&jc);
            }
        }
        report.limb_error = worst;
        report.iterations = it;
        // The momentum still to produce this cycle (all of it in the first iteration).
        let achieved = achieved_momentum(
            &work.start_mom,
            &base_twist(state, p0, r0, dt),
            &state.q,
            &work.q0,
            dt,
        );
        let residual = target - achieved;
        if it > 0 && worst < opts.tolerance && residual.norm() < opts.tolerance * work.mom.mass {
            break;
        }
        // A* and y* (Eqs. 6–9) at this iterate.
        super::momentum_a(&work.mom, &rmc.free, &mut work.a);
        let a = &mut work.a;
        let mut y = residual;
        for i in 0..n_limbs {
            let joints = limb_joints(rmc, i);
            let mut g = Matrix6::zeros(); // M_limb J⁺ (6 × 6)
            for (r, &j) in joints.iter().enumerate() {
                let mcol = super::momentum_column(&work.mom, j);
                g += mcol * work.jinv[i].fixed_view::<1, 6>(r, 0);
            }
            y -= g * work.xi_ref[i];
            for c in 0..a.ncols() {
                let d = g * work.jrest[i].column(c);
                for r in 0..6 {
                    a[(r, c)] -= d[r];
                }
            }
        }
        // Weighted minimum norm (see analytic::Options::base_rotation_weight).
        let weight = |c: usize| super::column_weight(c, opts.base_rotation_weight);
        let aat = super::weighted_gram(a, opts.base_rotation_weight);
        let w6 = dls_6(&aat, &y, opts.damping);
        for (c, z) in work.z.iter_mut().enumerate() {
            *z = weight(c) * (0..6).map(|r| a[(r, c)] * w6[r]).sum::<f64>();
        }
        // Update (Algorithm 1): base, free joints, then the IK joints by Eq. (5).
        let z6 = Vector6::from_column_slice(&work.z[..6]);
        state.base_pos += Vector3::new(z6[0], z6[1], z6[2]) * dt;
        state.base_rot = rotation_exp(&(Vector3::new(z6[3], z6[4], z6[5]) * dt)) * state.base_rot;
        for (c, &j) in rmc.free.iter().enumerate() {
            let jt = &model.joints[j];
            state.q[j] = (state.q[j] + work.z[6 + c] * dt).clamp(jt.lower, jt.upper);
        }
        for i in 0..n_limbs {
            let mut rest = work.xi_ref[i];
            for c in 0..work.z.len() {
                rest -= work.jrest[i].column(c) * work.z[c];
            }
            let qd = work.jinv[i] * rest;
            for (r, &j) in limb_joints(rmc, i).iter().enumerate() {
                let jt = &model.joints[j];
                state.q[j] = (state.q[j] + qd[r] * dt).clamp(jt.lower, jt.upper);
            }
        }
        report.iterations = it + 1;
    }
    super::finish_cycle(
        model,
        state,
        &work.q0,
        (p0, r0),
        dt,
        &mut report.step.clamped,
    )?;
    report.step.base_twist = base_twist(state, p0, r0, dt);
    Ok(report)
}

/// The base twist that takes (p0, r0) to the state's base pose in `dt`.
fn base_twist(
    state: &RobotState,
    p0: Vector3<f64>,
    r0: nalgebra::Matrix3<f64>,
    dt: f64,
) -> Vector6<f64> {
    twist_between(
        &Pose { pos: p0, rot: r0 },
        &Pose {
            pos: state.base_pos,
            rot: state.base_rot,
        },
        dt,
    )
}

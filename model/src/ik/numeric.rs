//! The iterative baseline: damped-least-squares IK on a limb's Jacobian, as in the IK step of
//! thesis Algorithm 1 (max iterations n, tolerance ε, gain K_p). Allocation-free: fixed-size
//! 6 × N Jacobian and a 6 × 6 Cholesky solve per iteration.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use super::Pose;

/// A serial limb of N hinge joints with closed-form forward kinematics.
pub trait Limb<const N: usize> {
    /// The tip pose at `q`, writing each joint's position and unit axis (base-link frame).
    fn frames(&self, q: &[f64; N], joints: &mut [(Vector3<f64>, Vector3<f64>); N]) -> Pose;
    /// (lower, upper) joint limits [rad].
    fn limits(&self) -> (&[f64; N], &[f64; N]);
}

/// Parameters of the iterative solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericIk {
    /// Most iterations n.
    pub max_iterations: usize,
    /// Stop when the position error [m] and the orientation error [rad] are both below ε.
    pub tolerance: f64,
    /// Step gain K_p (1: full Gauss–Newton step; the thesis's RMC used 0.1).
    pub gain: f64,
    /// Damping λ of (J Jᵀ + λ² I) [m or rad]. It shapes the steps, not the fixed point:
    /// the iterations still converge to the exact solution.
    pub damping: f64,
}

impl Default for NumericIk {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-9,
            gain: 1.0,
            damping: 1e-3,
        }
    }
}

/// What the iterations reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericResult<const N: usize> {
    /// Joint angles, within the limits [rad].
    pub q: [f64; N],
    /// Iterations taken.
    pub iterations: usize,
    /// Final position error [m].
    pub position_error_m: f64,
    /// Final orientation error [rad].
    pub rotation_error_rad: f64,
    /// Whether both errors fell below the tolerance.
    pub converged: bool,
}

/// The 6-vector error from `pose` to `target`: position [m], rotation vector [rad] (world).
fn error(pose: &Pose, target: &Pose) -> (Vector6<f64>, f64, f64) {
    let dp = target.pos - pose.pos;
    let w = crate::kinematics::rotation_log(&(target.rot * pose.rot.transpose()));
    let angle = w.norm();
    (
        Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z),
        dp.norm(),
        angle,
    )
}

/// Iterates q ← clamp(q + K_p Jᵀ (J Jᵀ + λ² I)⁻¹ e) from `q0` towards `target`.
pub fn solve<const N: usize, L: Limb<N>>(
    limb: &L,
    target: &Pose,
    q0: &[f64; N],
    p: &NumericIk,
) -> NumericResult<N> {
    let (lower, upper) = limb.limits();
    let mut q = *q0;
    let mut joints = [(Vector3::zeros(), Vector3::zeros()); N];
    let mut jac = SMatrix::<f64, 6, N>::zeros();
    let lambda2 = p.damping * p.damping;
    let mut iterations = 0;
    loop {
        let tip = limb.frames(&q, &mut joints);
        let (e, ep, er) = error(&tip, target);
        let converged = ep < p.tolerance && er < p.tolerance;
        if converged || iterations >= p.max_iterations {
            return NumericResult {
                q,
                iterations,
                position_error_m: ep,
                rotation_error_rad: er,
                converged,
            };
        }
        for (i, (pos, axis)) in joints.iter().enumerate() {
            let lin = axis.cross(&(tip.pos - pos));
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(axis);
        }
        let mut jjt = jac * jac.transpose();
        for k in 0..6 {
            jjt[(k, k)] += lambda2;
        }
        let y: SVector<f64, 6> = match jjt.cholesky() {
            Some(c) => c.solve(&e),
            None => e * 0.0,
        };
        let dq = jac.transpose() * y * p.gain;
        for i in 0..N {
            q[i] = (q[i] + dq[i]).clamp(lower[i], upper[i]);
        }
        iterations += 1;
    }
}

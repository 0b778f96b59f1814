//! Preview control of the cart-table model with integral action (Katayama et al. 1985,
//! Kajita et al. 2003), as the thesis uses it for the CoM (Eqs. 59–62).
//!
//! State x = [x, ẋ, ẍ] of the CoM, input u = x⃛ (Eq. 60), output y = c x = x − (z_com/g) ẍ
//! (Eq. 61). With the hand force, y = ZMP_x + z_hand F / (m g) (Eq. 59): tracking a y reference
//! built from the planned force leans the CoM against the force ahead of time.

use nalgebra::{
    Matrix1, Matrix3, Matrix4, RowVector3, RowVector4, SMatrix, SVector, Vector3, Vector4,
};
use wbc_model::number::Short;

/// Why gains could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreviewError {
    /// The Riccati iteration did not converge (weights too extreme for the time step).
    #[error(
        "the Riccati equation did not converge (dt = {} s, Q = {}, R = {})",
        Short(*.dt_s), Short(*.q), Short(*.r)
    )]
    NoConvergence {
        /// Time step [s].
        dt_s: f64,
        /// Output weight.
        q: f64,
        /// Input weight.
        r: f64,
    },
}

/// The discrete cart-table model of Eq. (61).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartTable {
    /// A.
    pub a: Matrix3<f64>,
    /// b.
    pub b: Vector3<f64>,
    /// c.
    pub c: RowVector3<f64>,
}

impl CartTable {
    /// For time step `dt` [s], CoM height `z_com` [m], gravity `g` [m/s²].
    pub fn new(dt: f64, z_com: f64, g: f64) -> Self {
        Self {
            a: Matrix3::new(1.0, dt, dt * dt / 2.0, 0.0, 1.0, dt, 0.0, 0.0, 1.0),
            b: Vector3::new(dt * dt * dt / 6.0, dt * dt / 2.0, dt),
            c: RowVector3::new(1.0, 0.0, -z_com / g),
        }
    }
}

/// The preview servo's gains: u_k = −G_I Σ e_i − G_x x_k − Σ_j G_p(j) y_ref,k+j.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewGains {
    /// Integral gain G_I.
    pub g_i: f64,
    /// State gain G_x.
    pub g_x: RowVector3<f64>,
    /// Preview gains G_p(1..=N).
    pub g_p: Vec<f64>,
}

/// Solves the DARE P = Aᵀ P A − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + Q: the structure-preserving
/// doubling algorithm (Chu, Fan & Lin 2005) for a stabilising first guess, then Newton's
/// method (Hewer 1971) to full precision, each step a 16 × 16 Stein equation.
fn dare(a: &Matrix4<f64>, b: &Vector4<f64>, q: &Matrix4<f64>, r: f64) -> Option<Matrix4<f64>> {
    let stable = |p: &Matrix4<f64>| is_stable(&(a - b * gain(a, b, p, r)));
    // Newton's refinement keeps the stabilising solution when it starts close to it; where it
    // wanders to another (an ill-conditioned problem), the doubling result may stand alone.
    if let Some(first) = doubling(a, b, q, r) {
        let found = [newton(a, b, q, r, first), Some(first)]
            .into_iter()
            .flatten()
            .find(stable);
        if found.is_some() {
            return found;
        }
    }
    // Where doubling stops short (it can, for a small dt or a small r), the plain Riccati
    // recursion from P = Q, slow but monotone towards the stabilising solution, then Newton.
    let slow = iterate(a, b, q, r)?;
    [newton(a, b, q, r, slow), Some(slow)]
        .into_iter()
        .flatten()
        .find(stable)
}

/// The Riccati recursion P ← Aᵀ P A − Aᵀ P b (r + bᵀ P b)⁻¹ bᵀ P A + Q from P = Q, up to
/// [`ITERATIONS`] steps.
fn iterate(a: &Matrix4<f64>, b: &Vector4<f64>, q: &Matrix4<f64>, r: f64) -> Option<Matrix4<f64>> {
    const ITERATIONS: usize = 2_000_000;
    let mut p = *q;
    for _ in 0..ITERATIONS {
        let k = gain(a, b, &p, r);
        let next = a.transpose() * p * (a - b * k) + q;
        let next = (next + next.transpose()) / 2.0;
        if !next.iter().all(|x| x.is_finite()) {
            return None;
        }
        let change = (next - p).norm();
        p = next;
        if change <= 1e-15 * p.norm() {
            return Some(p);
        }
    }
    None
}

/// The state feedback K = (r + bᵀ P b)⁻¹ bᵀ P A of a DARE solution P (1 × 4).
fn gain(a: &Matrix4<f64>, b: &Vector4<f64>, p: &Matrix4<f64>, r: f64) -> RowVector4<f64> {
    let s = 1.0 / (r + (b.transpose() * p * b)[0]);
    s * b.transpose() * p * a
}

/// Newton's method (Hewer 1971) from `p`.
fn newton(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
    mut p: Matrix4<f64>,
) -> Option<Matrix4<f64>> {
    for _ in 0..50 {
        let k = gain(a, b, &p, r);
        let ac = a - b * k;
        let rhs = q + k.transpose() * r * k;
        // P = A_cᵀ P A_c + rhs  ⇔  (I − A_cᵀ ⊗ A_cᵀ) vec(P) = vec(rhs).
        let mut m = SMatrix::<f64, 16, 16>::identity();
        for i in 0..4 {
            for j in 0..4 {
                for k2 in 0..4 {
                    for l in 0..4 {
                        // vec index (column-major): P[k2, l] ↔ 4 l + k2; term ac[k2, i] ac[l, j].
                        m[(4 * j + i, 4 * l + k2)] -= ac[(k2, i)] * ac[(l, j)];
                    }
                }
            }
        }
        let v = SVector::<f64, 16>::from_column_slice(rhs.as_slice());
        let x = m.lu().solve(&v)?;
        let next = Matrix4::from_column_slice(x.as_slice());
        let next = (next + next.transpose()) / 2.0;
        let change = (next - p).norm();
        p = next;
        if !p.iter().all(|x| x.is_finite()) {
            return None;
        }
        if change <= 1e-14 * p.norm() {
            break;
        }
    }
    Some(p)
}

/// The doubling algorithm alone (a close first guess).
fn doubling(a: &Matrix4<f64>, b: &Vector4<f64>, q: &Matrix4<f64>, r: f64) -> Option<Matrix4<f64>> {
    let mut ak = *a;
    let mut gk = b * b.transpose() / r;
    let mut hk = *q;
    let id = Matrix4::identity();
    for _ in 0..100 {
        let w = (id + gk * hk).try_inverse()?;
        let a_next = ak * w * ak;
        let g_next = gk + ak * w * gk * ak.transpose();
        let h_next = hk + ak.transpose() * hk * w * ak;
        let change = (h_next - hk).norm();
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if !hk.iter().all(|x| x.is_finite()) {
            return None;
        }
        if change <= 1e-13 * hk.norm() {
            return Some((hk + hk.transpose()) / 2.0);
        }
    }
    None
}

impl PreviewGains {
    /// Gains for `model`, output weight `q`, input weight `r` and `n` preview steps.
    pub fn new(model: &CartTable, q: f64, r: f64, n: usize, dt: f64) -> Result<Self, PreviewError> {
        let (a, b, c) = (model.a, model.b, model.c);
        let ca = c * a;
        let cb = (c * b)[0];
        // Augmented system on [e_k; Δx_k] (Katayama): the output error and the state increment.
        let mut at = Matrix4::zeros();
        at[(0, 0)] = 1.0;
        at.fixed_view_mut::<1, 3>(0, 1).copy_from(&ca);
        at.fixed_view_mut::<3, 3>(1, 1).copy_from(&a);
        let bt = Vector4::new(cb, b[0], b[1], b[2]);
        let mut qt = Matrix4::zeros();
        qt[(0, 0)] = q;
        let p = dare(&at, &bt, &qt, r).ok_or(PreviewError::NoConvergence { dt_s: dt, q, r })?;
        let s = 1.0 / (r + (bt.transpose() * p * bt)[0]);
        let it = Vector4::new(1.0, 0.0, 0.0, 0.0);
        let g_i = s * (bt.transpose() * p * it)[0];
        let mut ft = Matrix4::zeros();
        ft.fixed_view_mut::<1, 3>(0, 1).copy_from(&ca);
        ft.fixed_view_mut::<3, 3>(1, 1).copy_from(&a);
        let gx4 = s * bt.transpose() * p * ft;
        let g_x = RowVector3::new(gx4[1], gx4[2], gx4[3]);
        let k: Matrix1<f64> = Matrix1::new(s);
        let ac = at - bt * (k * bt.transpose() * p * at);
        // The DARE has other solutions than the stabilising one; ill-conditioned (a tiny dt
        // makes b ∝ dt³), Newton's method can land on one. Its gains would run away: refuse.
        if !is_stable(&ac) {
            return Err(PreviewError::NoConvergence { dt_s: dt, q, r });
        }
        let mut x = -(ac.transpose() * p * it);
        let mut g_p = Vec::with_capacity(n);
        g_p.push(-g_i);
        for _ in 1..n {
            g_p.push(s * (bt.transpose() * x)[0]);
            x = ac.transpose() * x;
        }
        Ok(Self { g_i, g_x, g_p })
    }
}

/// Whether xₖ₊₁ = M xₖ decays: ‖M^(2^j)‖ by repeated squaring, until it is below 10⁻⁶
/// (stable) or above 10¹⁵⁰ (not: a transient growth of this non-normal matrix, its four
/// eigenvalues near 1 when dt is small, stays far below). Its eigenvalues are not accurate
/// enough to tell; its powers are.
fn is_stable(m: &Matrix4<f64>) -> bool {
    let mut power = *m;
    for _ in 0..48 {
        let norm = power.norm();
        if !norm.is_finite() || norm > 1e150 {
            return false;
        }
        if norm < 1e-6 {
            return true;
        }
        power *= power;
    }
    false
}

/// Σ aᵢ bᵢ with four running sums (in a fixed order, so results are reproducible).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Runs the preview servo from state `x0` over `steps` steps, with the output reference
/// `y_ref` (at least `steps + N` samples; the last value is held beyond its end).
/// Writes the state at every step (including k = 0) into `states`.
pub fn run(
    model: &CartTable,
    gains: &PreviewGains,
    x0: Vector3<f64>,
    y_ref: &[f64],
    steps: usize,
    states: &mut Vec<Vector3<f64>>,
) {
    states.clear();
    states.reserve(steps);
    let n = gains.g_p.len();
    // The reference padded with its last value, so every preview window is a plain slice.
    let last = *y_ref.last().unwrap_or(&0.0);
    let mut padded = Vec::with_capacity(steps + n + 1);
    padded.extend((0..steps + n + 1).map(|k| *y_ref.get(k).unwrap_or(&last)));
    let mut x = x0;
    let mut sum_e = 0.0;
    for k in 0..steps {
        states.push(x);
        let e = (model.c * x)[0] - padded[k];
        sum_e += e;
        let preview = dot(&gains.g_p, &padded[k + 1..k + 1 + n]);
        let u = -gains.g_i * sum_e - (gains.g_x * x)[0] - preview;
        x = model.a * x + model.b * u;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn riccati_solution_satisfies_the_equation() {
        let m = CartTable::new(0.005, 0.8, 9.81);
        let (a, b, c) = (m.a, m.b, m.c);
        let mut at = Matrix4::zeros();
        at[(0, 0)] = 1.0;
        at.fixed_view_mut::<1, 3>(0, 1).copy_from(&(c * a));
        at.fixed_view_mut::<3, 3>(1, 1).copy_from(&a);
        let bt = Vector4::new((c * b)[0], b[0], b[1], b[2]);
        let mut qt = Matrix4::zeros();
        qt[(0, 0)] = 1.0;
        let r = 1e-6;
        let p = dare(&at, &bt, &qt, r).unwrap();
        let s = 1.0 / (r + (bt.transpose() * p * bt)[0]);
        let rhs =
            at.transpose() * p * at - at.transpose() * p * bt * s * bt.transpose() * p * at + qt;
        let rel = (rhs - p).norm() / p.norm();
        assert!(
            rel < 1e-9,
            "relative residual {rel:e}, |P| = {:e}",
            p.norm()
        );
    }

    #[test]
    fn tracks_a_step_with_zero_steady_state_error_and_anticipates_it() {
        let dt = 0.005;
        let m = CartTable::new(dt, 0.8, 9.81);
        let g = PreviewGains::new(&m, 1.0, 1e-6, (1.6 / dt) as usize, dt).unwrap();
        let steps = 1200;
        let y_ref: Vec<f64> = (0..steps + 400)
            .map(|k| if k >= 600 { 0.1 } else { 0.0 })
            .collect();
        let mut xs = Vec::new();
        run(&m, &g, Vector3::zeros(), &y_ref, steps, &mut xs);
        let y = |k: usize| (m.c * xs[k])[0];
        assert!(
            (y(steps - 1) - 0.1).abs() < 1e-4,
            "steady state {}",
            y(steps - 1)
        );
        // The CoM starts moving before the step (preview), and the output stays near its reference.
        assert!(xs[550].x.abs() > 1e-3, "no anticipation: {}", xs[550].x);
        // Away from the step (more than 1 s), the output sits on its reference.
        let worst = (0..steps)
            .filter(|k| k.abs_diff(600) > 200)
            .map(|k| (y(k) - y_ref[k]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "tracking error {worst}");
    }

    /// The gains stabilise the closed loop and track a step from a 0.1 ms to the task format's
    /// longest control period (0.05 s) over a wide range of weights: the DARE solve used to
    /// return a non-stabilising solution for some of them (a CoM running off to 325 km).
    #[test]
    fn gains_track_a_step_over_the_allowed_periods_and_weights() {
        for &dt in &[1e-4, 4e-4, 1e-3, 3e-3, 5e-3, 0.02, 0.05] {
            for &r in &[1e-9, 1e-8, 1e-6, 1e-4, 1e-2] {
                let m = CartTable::new(dt, 0.76, 9.80665);
                let n = (1.6 / dt) as usize;
                let g = PreviewGains::new(&m, 1.0, r, n, dt)
                    .unwrap_or_else(|e| panic!("dt = {dt} s, r = {r}: {e}"));
                let steps = (6.0 / dt) as usize;
                let y_ref: Vec<f64> = (0..steps + n)
                    .map(|k| if k as f64 * dt >= 2.0 { 0.1 } else { 0.0 })
                    .collect();
                let mut xs = Vec::new();
                run(&m, &g, Vector3::zeros(), &y_ref, steps, &mut xs);
                let y_end = (m.c * xs[steps - 1])[0];
                let x_max = xs.iter().map(|x| x.x.abs()).fold(0.0, f64::max);
                assert!(
                    (y_end - 0.1).abs() < 2e-3 && x_max < 0.2,
                    "dt = {dt} s, r = {r}: ZMP ends at {y_end} m (reference 0.1 m), |CoM| up to {x_max} m"
                );
            }
        }
    }

    /// At the task format's shortest control period (`dt_s` = 1e-5 s) the Riccati solve still
    /// finds a stabilising solution for every weight ratio tried (at 1e-6 s it fails for the
    /// default R = 1e-6: the bound).
    #[test]
    fn gains_exist_at_the_shortest_period() {
        for &r in &[1e-9, 1e-8, 1e-6, 1e-4, 1e-2] {
            let m = CartTable::new(1e-5, 0.76, 9.80665);
            let g = PreviewGains::new(&m, 1.0, r, 10, 1e-5)
                .unwrap_or_else(|e| panic!("dt = 1e-5 s, r = {r}: {e}"));
            assert!(g.g_i.is_finite() && g.g_i > 0.0, "r = {r}: G_I = {}", g.g_i);
        }
    }
}

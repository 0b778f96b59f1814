//! The QP's interior-point method on its own structure (issue 33): a primal-dual method with
//! Mehrotra's predictor–corrector, whose Newton step is a finite-horizon LQ problem solved by
//! a backward Riccati recursion in O(K) on 4 × 4 blocks (the way HPIPM solves MPC problems),
//! instead of a sparse factorisation of the whole KKT system (clarabel, [`super::clarabel`]).
//!
//! The problem, on z_k = [x_k; u_{k−1}] (u_{−1} = 0) and w_k = u_k − u_{k−1}:
//!
//!   min Σ_k Q (c̃ z_k − y_ref,k)² + Σ_k R w_k²
//!   s.t. z_{k+1} = Ã z_k + b̃ w_k (Eq. 61), z_0 given,
//!        d_iᵀ z_k ≤ h_i for the bounds of sample k (the ZMP's two, the CoM's two).
//!
//! Every iterate satisfies the dynamics exactly (it starts from the Riccati optimum without
//! the bounds, and every step keeps them), so only the bounds carry slacks s ≥ 0 and
//! multipliers λ ≥ 0. With W = diag(λ / s), the Newton step minimises
//! ½ Σ Δz_kᵀ (2Q c̃ᵀc̃ + Σ_i W_i d_i d_iᵀ) Δz_k + g_kᵀ Δz_k + Σ (R Δw_k² + 2R w_k Δw_k) over
//! the dynamics' directions: one factorisation per iteration, two linear passes (predictor,
//! corrector).

use nalgebra::{Matrix4, RowVector4, Vector3, Vector4};

use super::{Augmented, LqPath, QpError, QpProblem};

/// Bounds per sample: the output's upper and lower, the CoM's upper and lower.
const M: usize = 4;

/// Stop when the mean complementarity s λ, the slacks' residual and the reduced gradient
/// are below these (the problem's units: m and the cost's).
const TOL_MU: f64 = 1e-14;
const TOL_PRIMAL: f64 = 1e-11;
const TOL_DUAL: f64 = 1e-9;

/// At most this many iterations.
const MAX_ITER: usize = 80;

/// The fraction of the way to the boundary a step may go.
const STEP_TO_BOUNDARY: f64 = 0.995;

/// The problem's blocks.
struct Blocks {
    at: Matrix4<f64>,
    bt: Vector4<f64>,
    ct: RowVector4<f64>,
    /// d_i, one per bound kind.
    d: [RowVector4<f64>; M],
}

/// The interior point's iterate and its workspace.
struct Iterate {
    z: Vec<Vector4<f64>>,
    w: Vec<f64>,
    /// h_i per sample and bound kind (`None`: no such bound).
    h: Vec<[Option<f64>; M]>,
    s: Vec<[f64; M]>,
    lam: Vec<[f64; M]>,
}

/// The Riccati factors of one Newton system: per step k, v_k = Ãᵀ P_{k+1} b̃ and
/// δ_k = 2R + b̃ᵀ P_{k+1} b̃.
struct Factors {
    v: Vec<Vector4<f64>>,
    delta: Vec<f64>,
}

/// Solves the QP; `None` when it does not converge (the caller falls back on clarabel).
pub fn solve(p: &QpProblem, free: &LqPath) -> Result<Option<Vec<Vector3<f64>>>, QpError> {
    let k_n = p.y_ref.len();
    let Augmented { at, bt, ct } = Augmented::of(p.model);
    let e1 = RowVector4::new(1.0, 0.0, 0.0, 0.0);
    let blk = Blocks {
        at,
        bt,
        ct,
        d: [ct, -ct, e1, -e1],
    };
    let mut it = start(p, &blk, free)?;
    let m_total: usize = it.h.iter().flatten().filter(|h| h.is_some()).count();
    if m_total == 0 {
        return Ok(Some(states(&it)));
    }
    let mut grad_z = vec![Vector4::zeros(); k_n];
    let mut dz = vec![Vector4::zeros(); k_n];
    let mut dw = vec![0.0; k_n - 1];
    let mut fac = Factors {
        v: vec![Vector4::zeros(); k_n - 1],
        delta: vec![0.0; k_n - 1],
    };
    let mut hess = vec![Matrix4::zeros(); k_n];
    let mut g = vec![Vector4::zeros(); k_n];
    let (mut ds_aff, mut dl_aff) = (vec![[0.0; M]; k_n], vec![[0.0; M]; k_n]);
    let (mut ds, mut dl) = (vec![[0.0; M]; k_n], vec![[0.0; M]; k_n]);
    for _ in 0..MAX_ITER {
        gradient(p, &blk, &it, &mut grad_z);
        let mu = complementarity(&it) / m_total as f64;
        let primal = primal_residual(&blk, &it);
        let dual = reduced_gradient(p, &blk, &it, &grad_z);
        if mu < TOL_MU && primal < TOL_PRIMAL && dual < TOL_DUAL {
            return Ok(Some(states(&it)));
        }
        // The Newton system's Hessian, and its factorisation.
        for (k, hk) in hess.iter_mut().enumerate() {
            *hk = 2.0 * p.q * blk.ct.transpose() * blk.ct;
            for i in 0..M {
                if it.h[k][i].is_some() {
                    let wi = it.lam[k][i] / it.s[k][i];
                    *hk += wi * blk.d[i].transpose() * blk.d[i];
                }
            }
        }
        factor(p.r, &blk, &hess, &mut fac);
        // Predictor: r_c = s λ.
        newton(
            p,
            &blk,
            &it,
            (&grad_z, &fac),
            |k, i| it.s[k][i] * it.lam[k][i],
            (&mut g, &mut dz, &mut dw),
            (&mut ds_aff, &mut dl_aff),
        );
        let alpha_aff = max_step(&it, &ds_aff, &dl_aff);
        let mut mu_aff = 0.0;
        for k in 0..k_n {
            for i in 0..M {
                if it.h[k][i].is_some() {
                    mu_aff += (it.s[k][i] + alpha_aff * ds_aff[k][i])
                        * (it.lam[k][i] + alpha_aff * dl_aff[k][i]);
                }
            }
        }
        mu_aff /= m_total as f64;
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        // Corrector: r_c = s λ + Δs_aff Δλ_aff − σ μ.
        newton(
            p,
            &blk,
            &it,
            (&grad_z, &fac),
            |k, i| it.s[k][i] * it.lam[k][i] + ds_aff[k][i] * dl_aff[k][i] - sigma * mu,
            (&mut g, &mut dz, &mut dw),
            (&mut ds, &mut dl),
        );
        let alpha = (STEP_TO_BOUNDARY * max_step(&it, &ds, &dl)).min(1.0);
        for k in 0..k_n {
            it.z[k] += alpha * dz[k];
            if k + 1 < k_n {
                it.w[k] += alpha * dw[k];
            }
            for i in 0..M {
                if it.h[k][i].is_some() {
                    it.s[k][i] += alpha * ds[k][i];
                    it.lam[k][i] += alpha * dl[k][i];
                }
            }
        }
    }
    Ok(None)
}

/// The first iterate: the dynamics-feasible path `free` (the Riccati optimum without the
/// bounds), slacks at least a centimetre's share, multipliers from a common complementarity.
fn start(p: &QpProblem, blk: &Blocks, free: &LqPath) -> Result<Iterate, QpError> {
    let k_n = p.y_ref.len();
    let (z, w) = (free.z.clone(), free.w.clone());
    let mut h = vec![[None; M]; k_n];
    for (k, (lo, hi)) in p.y_bounds.iter().enumerate() {
        let com = p.com_bounds.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let row = [*hi, -*lo, com.1, -com.0].map(|v| v.is_finite().then_some(v));
        if k == 0 {
            // z_0 is given: its bounds hold or nothing does.
            for (i, hi) in row.iter().enumerate() {
                if let Some(hv) = hi
                    && (blk.d[i] * z[0])[0] > hv + 1e-12
                {
                    return Err(QpError::Infeasible {
                        status: "PrimalInfeasible (the initial state is outside its bounds)".into(),
                    });
                }
            }
            continue;
        }
        h[k] = row;
    }
    let mut s = vec![[0.0; M]; k_n];
    let mut lam = vec![[0.0; M]; k_n];
    const S_MIN: f64 = 1e-2;
    const MU0: f64 = 1e-4;
    for k in 0..k_n {
        for i in 0..M {
            if let Some(hv) = h[k][i] {
                let slack = hv - (blk.d[i] * z[k])[0];
                s[k][i] = slack.max(S_MIN);
                lam[k][i] = MU0 / s[k][i];
            }
        }
    }
    Ok(Iterate { z, w, h, s, lam })
}

fn states(it: &Iterate) -> Vec<Vector3<f64>> {
    it.z.iter()
        .map(|z| Vector3::new(z[0], z[1], z[2]))
        .collect()
}

/// ∇_z of the cost and the bounds' multipliers, per sample (the dynamics' multipliers apart).
fn gradient(p: &QpProblem, blk: &Blocks, it: &Iterate, out: &mut [Vector4<f64>]) {
    for (k, o) in out.iter_mut().enumerate() {
        let y = (blk.ct * it.z[k])[0];
        let mut gk = 2.0 * p.q * (y - p.y_ref[k]) * blk.ct.transpose();
        for i in 0..M {
            if it.h[k][i].is_some() {
                gk += it.lam[k][i] * blk.d[i].transpose();
            }
        }
        *o = gk;
    }
}

fn complementarity(it: &Iterate) -> f64 {
    let mut sum = 0.0;
    for k in 0..it.h.len() {
        for i in 0..M {
            if it.h[k][i].is_some() {
                sum += it.s[k][i] * it.lam[k][i];
            }
        }
    }
    sum
}

/// max |d_iᵀ z_k + s_i − h_i|.
fn primal_residual(blk: &Blocks, it: &Iterate) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 0..it.h.len() {
        for i in 0..M {
            if let Some(hv) = it.h[k][i] {
                let r = (blk.d[i] * it.z[k])[0] + it.s[k][i] - hv;
                worst = worst.max(r.abs());
            }
        }
    }
    worst
}

/// The Lagrangian's gradient along the dynamics' directions: the adjoint ν_k = ∇_{z_k} +
/// Ãᵀ ν_{k+1} backwards, and max_k |2R w_k + b̃ᵀ ν_{k+1}|.
fn reduced_gradient(p: &QpProblem, blk: &Blocks, it: &Iterate, grad_z: &[Vector4<f64>]) -> f64 {
    let k_n = grad_z.len();
    let mut nu = grad_z[k_n - 1];
    let mut worst: f64 = 0.0;
    for k in (0..k_n - 1).rev() {
        let r = 2.0 * p.r * it.w[k] + blk.bt.dot(&nu);
        worst = worst.max(r.abs());
        nu = grad_z[k] + blk.at.transpose() * nu;
    }
    worst
}

/// The backward Riccati factorisation of the Newton system with state Hessians `hess` and
/// input weight 2R: P_{K−1} = H_{K−1}, P_k = H_k + Ãᵀ P Ã − v vᵀ / δ.
fn factor(r: f64, blk: &Blocks, hess: &[Matrix4<f64>], fac: &mut Factors) {
    let k_n = hess.len();
    let mut big_p = hess[k_n - 1];
    for k in (0..k_n - 1).rev() {
        let pb = big_p * blk.bt;
        let delta = 2.0 * r + blk.bt.dot(&pb);
        let v = blk.at.transpose() * pb;
        fac.v[k] = v;
        fac.delta[k] = delta;
        big_p = hess[k] + blk.at.transpose() * big_p * blk.at - v * v.transpose() / delta;
        big_p = 0.5 * (big_p + big_p.transpose());
    }
}

/// One Newton direction for the complementarity residual `r_c(k, i)`: the LQ problem's linear
/// terms, its backward and forward passes, then Δs and Δλ.
fn newton(
    p: &QpProblem,
    blk: &Blocks,
    it: &Iterate,
    (grad_z, fac): (&[Vector4<f64>], &Factors),
    r_c: impl Fn(usize, usize) -> f64,
    (g, dz, dw): (&mut [Vector4<f64>], &mut [Vector4<f64>], &mut [f64]),
    (ds, dl): (&mut [[f64; M]], &mut [[f64; M]]),
) {
    let k_n = grad_z.len();
    for k in 0..k_n {
        let mut gk = grad_z[k];
        for i in 0..M {
            if let Some(hv) = it.h[k][i] {
                let r_p = (blk.d[i] * it.z[k])[0] + it.s[k][i] - hv;
                let wi = it.lam[k][i] / it.s[k][i];
                gk += (wi * r_p - r_c(k, i) / it.s[k][i]) * blk.d[i].transpose();
            }
        }
        g[k] = gk;
    }
    // Backward: p_{K−1} = g_{K−1}; κ_k = (2R w_k + b̃ᵀ p_{k+1}) / δ_k;
    // p_k = g_k + Ãᵀ p_{k+1} − v_k κ_k. The feed-forward κ_k is kept in dw.
    let mut small_p = g[k_n - 1];
    for k in (0..k_n - 1).rev() {
        let kappa = (2.0 * p.r * it.w[k] + blk.bt.dot(&small_p)) / fac.delta[k];
        dw[k] = kappa;
        small_p = g[k] + blk.at.transpose() * small_p - fac.v[k] * kappa;
    }
    // Forward: Δz_0 = 0, Δw_k = −(v_kᵀ Δz_k) / δ_k − κ_k.
    dz[0] = Vector4::zeros();
    for k in 0..k_n - 1 {
        let w = -fac.v[k].dot(&dz[k]) / fac.delta[k] - dw[k];
        dw[k] = w;
        dz[k + 1] = blk.at * dz[k] + blk.bt * w;
    }
    for k in 0..k_n {
        for i in 0..M {
            if let Some(hv) = it.h[k][i] {
                let ddz = (blk.d[i] * dz[k])[0];
                let r_p = (blk.d[i] * it.z[k])[0] + it.s[k][i] - hv;
                let wi = it.lam[k][i] / it.s[k][i];
                ds[k][i] = -r_p - ddz;
                dl[k][i] = wi * (ddz + r_p) - r_c(k, i) / it.s[k][i];
            }
        }
    }
}

/// The largest α ≤ 1 with s + α Δs ≥ 0 and λ + α Δλ ≥ 0.
fn max_step(it: &Iterate, ds: &[[f64; M]], dl: &[[f64; M]]) -> f64 {
    let mut alpha: f64 = 1.0;
    for k in 0..it.h.len() {
        for i in 0..M {
            if it.h[k][i].is_some() {
                if ds[k][i] < 0.0 {
                    alpha = alpha.min(-it.s[k][i] / ds[k][i]);
                }
                if dl[k][i] < 0.0 {
                    alpha = alpha.min(-it.lam[k][i] / dl[k][i]);
                }
            }
        }
    }
    alpha
}

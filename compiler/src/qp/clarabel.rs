//! The QP by clarabel's sparse interior-point method: the whole KKT system as one sparse
//! matrix. The reference for [`super::interior`] and its fallback.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::Vector3;

use super::{QpError, QpProblem, QpTimes};

/// The QP by clarabel's interior-point method.
pub fn solve(p: &QpProblem, times: &mut QpTimes) -> Result<Vec<Vector3<f64>>, QpError> {
    solve_to(p, times, None)
}

/// [`solve`] to the tolerance `tol` on the gaps and the feasibility (`None`: clarabel's
/// defaults, 1e-8).
pub fn solve_to(
    p: &QpProblem,
    times: &mut QpTimes,
    tol: Option<f64>,
) -> Result<Vec<Vector3<f64>>, QpError> {
    let t0 = std::time::Instant::now();
    let k_n = p.y_ref.len();
    let (a, b, c) = (p.model.a, p.model.b, p.model.c);
    let xi = |k: usize, j: usize| 3 * k + j;
    let ui = |k: usize| 3 * k_n + k;
    let nv = 3 * k_n + (k_n - 1);

    // Cost ½ zᵀ P z + qᵀ z (P upper triangular).
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    let mut q = vec![0.0; nv];
    for k in 0..k_n {
        for (r, s) in [(0, 0), (0, 2), (2, 2)] {
            let v = 2.0 * p.q * c[r] * c[s];
            if v != 0.0 {
                pi.push(xi(k, r));
                pj.push(xi(k, s));
                pv.push(v);
            }
        }
        q[xi(k, 0)] = -2.0 * p.q * p.y_ref[k] * c[0];
        q[xi(k, 2)] = -2.0 * p.q * p.y_ref[k] * c[2];
    }
    for k in 0..k_n - 1 {
        // Σ R (u_k − u_{k−1})², u_{−1} = 0.
        let diag = if k + 1 < k_n - 1 { 2.0 } else { 1.0 };
        pi.push(ui(k));
        pj.push(ui(k));
        pv.push(2.0 * p.r * diag);
        if k + 1 < k_n - 1 {
            pi.push(ui(k));
            pj.push(ui(k + 1));
            pv.push(-2.0 * p.r);
        }
    }
    let pm = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);

    // Constraints A z + s = b: equalities (s = 0), then inequalities (s ≥ 0).
    let (mut ai, mut aj, mut av, mut bv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0;
    for j in 0..3 {
        ai.push(row);
        aj.push(xi(0, j));
        av.push(1.0);
        bv.push(p.x0[j]);
        row += 1;
    }
    for k in 0..k_n - 1 {
        for i in 0..3 {
            // x_{k+1} − A x_k − b u_k = 0 (Eq. 61).
            ai.push(row);
            aj.push(xi(k + 1, i));
            av.push(1.0);
            for j in 0..3 {
                if a[(i, j)] != 0.0 {
                    ai.push(row);
                    aj.push(xi(k, j));
                    av.push(-a[(i, j)]);
                }
            }
            ai.push(row);
            aj.push(ui(k));
            av.push(-b[i]);
            bv.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    for (k, (lo, hi)) in p.y_bounds.iter().enumerate() {
        for (sign, bound) in [(1.0, *hi), (-1.0, -*lo)] {
            for j in [0, 2] {
                ai.push(row);
                aj.push(xi(k, j));
                av.push(sign * c[j]);
            }
            bv.push(bound);
            row += 1;
        }
        if let Some((lo, hi)) = p.com_bounds {
            for (sign, bound) in [(1.0, hi), (-1.0, -lo)] {
                ai.push(row);
                aj.push(xi(k, 0));
                av.push(sign);
                bv.push(bound);
                row += 1;
            }
        }
    }
    let am = CscMatrix::new_from_triplets(row, nv, ai, aj, av);
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(row - n_eq),
    ];
    let mut builder = DefaultSettingsBuilder::default();
    builder.verbose(false);
    if let Some(tol) = tol {
        builder
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .tol_ktratio(tol)
            .max_iter(400);
    }
    let settings = builder
        .build()
        .map_err(|e| QpError::Solver(e.to_string()))?;
    let t1 = std::time::Instant::now();
    let mut solver = DefaultSolver::new(&pm, &q, &am, &bv, &cones, settings)
        .map_err(|e| QpError::Solver(e.to_string()))?;
    let t2 = std::time::Instant::now();
    solver.solve();
    times.build_s += (t1 - t0).as_secs_f64();
    times.setup_s += (t2 - t1).as_secs_f64();
    times.solve_s += t2.elapsed().as_secs_f64();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(QpError::Infeasible {
                status: format!("{:?}", solver.solution.status),
            });
        }
        other => return Err(QpError::Solver(format!("{other:?}"))),
    }
    let z = &solver.solution.x;

    Ok((0..k_n)
        .map(|k| Vector3::new(z[xi(k, 0)], z[xi(k, 1)], z[xi(k, 2)]))
        .collect())
}

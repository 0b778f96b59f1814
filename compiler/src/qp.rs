//! The constrained alternative to preview control (`wbc compile --solver qp`): the same cost
//! as the preview servo, Σ Q (y_k − y_ref,k)² + R (Δu_k)², minimised over the whole horizon at
//! once with clarabel, subject to the cart-table dynamics (Eq. 61), the planned ZMP inside the
//! support polygon minus a margin, and the CoM within the range the legs reach.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::Vector3;

use crate::preview::CartTable;

/// Why the QP gave no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    /// No trajectory keeps the ZMP and the CoM within their bounds.
    #[error(
        "no CoM trajectory keeps the planned ZMP inside the support polygon (minus the margin) and the CoM within the legs' reach (clarabel: {status})"
    )]
    Infeasible {
        /// The solver's status.
        status: String,
    },
    /// The solver failed for another reason.
    #[error("the QP solver failed: {0}")]
    Solver(String),
}

/// The problem over K samples.
#[derive(Debug, Clone, Copy)]
pub struct QpProblem<'a> {
    /// The discrete cart-table model.
    pub model: &'a CartTable,
    /// Initial state [x, ẋ, ẍ].
    pub x0: Vector3<f64>,
    /// Output reference y_ref,k, one per sample (K).
    pub y_ref: &'a [f64],
    /// Output weight Q.
    pub q: f64,
    /// Weight R on the change of jerk.
    pub r: f64,
    /// Bounds (lo, hi) on the output y_k = c x_k, one per sample (the ZMP bounds shifted by
    /// the force term).
    pub y_bounds: &'a [(f64, f64)],
    /// Bounds (min, max) on the CoM x, if any.
    pub com_bounds: Option<(f64, f64)>,
}

/// Solves the QP; returns the state at every sample.
pub fn solve(p: &QpProblem) -> Result<Vec<Vector3<f64>>, QpError> {
    let k_n = p.y_ref.len();
    if k_n < 2 || p.y_bounds.len() != k_n {
        return Err(QpError::Solver(
            "needs at least two samples and one bound per sample".into(),
        ));
    }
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
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| QpError::Solver(e.to_string()))?;
    let mut solver = DefaultSolver::new(&pm, &q, &am, &bv, &cones, settings)
        .map_err(|e| QpError::Solver(e.to_string()))?;
    solver.solve();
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

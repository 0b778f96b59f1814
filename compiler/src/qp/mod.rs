//! The constrained alternative to preview control (`wbc compile --solver qp`): the same cost
//! as the preview servo, Σ Q (y_k − y_ref,k)² + R (Δu_k)², minimised over the whole horizon at
//! once with clarabel, subject to the cart-table dynamics (Eq. 61), the planned ZMP inside the
//! support polygon minus a margin, and the CoM within the range the legs reach.
//!
//! Most plans never touch their bounds: then the QP's optimum is that of the same cost with
//! the dynamics alone, a finite-horizon LQ tracking problem that a backward Riccati recursion
//! solves exactly in O(K) (a convex problem whose optimum without the inequalities satisfies
//! them has that optimum). [`solve`] takes it when it is within every bound, and runs the
//! interior-point solver only when a bound binds.

mod clarabel;
mod interior;

use nalgebra::{Matrix4, RowVector4, Vector3, Vector4};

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

/// How [`solve`] found its optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpMethod {
    /// No bound binds: the Riccati recursion of the dynamics-only problem.
    Riccati,
    /// A bound binds: clarabel's interior-point method.
    InteriorPoint,
}

/// Solves the QP; returns the state at every sample.
pub fn solve(p: &QpProblem) -> Result<Vec<Vector3<f64>>, QpError> {
    solve_with(p).map(|(xs, _)| xs)
}

/// Where a QP solve's time went [s] (`wbc bench compile`), summed over solves.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QpTimes {
    /// QP solves.
    pub solves: usize,
    /// Building the problem's sparse matrices (interior point only).
    pub build_s: f64,
    /// The solver's setup: scaling and the KKT system's symbolic factorization (interior
    /// point only).
    pub setup_s: f64,
    /// Solving: the Riccati recursion and its bound check, and, when a bound binds, the
    /// interior point's iterations.
    pub solve_s: f64,
}

impl QpTimes {
    fn add(&mut self, o: QpTimes) {
        self.solves += o.solves;
        self.build_s += o.build_s;
        self.setup_s += o.setup_s;
        self.solve_s += o.solve_s;
    }
}

/// [`solve`], and how.
pub fn solve_with(p: &QpProblem) -> Result<(Vec<Vector3<f64>>, QpMethod), QpError> {
    solve_timed(p, &mut QpTimes::default())
}

/// [`solve_with`], adding its times to `times`.
pub fn solve_timed(
    p: &QpProblem,
    times: &mut QpTimes,
) -> Result<(Vec<Vector3<f64>>, QpMethod), QpError> {
    let k_n = p.y_ref.len();
    if k_n < 2 || p.y_bounds.len() != k_n {
        return Err(QpError::Solver(
            "needs at least two samples and one bound per sample".into(),
        ));
    }
    let t0 = std::time::Instant::now();
    let path = riccati_path(p);
    let xs = states(&path);
    let ok = within_bounds(p, &xs);
    let mut t = QpTimes {
        solves: 1,
        solve_s: t0.elapsed().as_secs_f64(),
        ..QpTimes::default()
    };
    let result = if ok {
        Ok((xs, QpMethod::Riccati))
    } else {
        // The interior point on the problem's own structure; clarabel should it not converge.
        let t1 = std::time::Instant::now();
        let structured = interior::solve(p, &path);
        t.solve_s += t1.elapsed().as_secs_f64();
        match structured {
            Ok(Some(xs)) => Ok((xs, QpMethod::InteriorPoint)),
            Ok(None) => clarabel::solve(p, &mut t).map(|xs| (xs, QpMethod::InteriorPoint)),
            Err(e) => Err(e),
        }
    };
    times.add(t);
    result
}

/// Whether the states `xs` keep y_k and the CoM within their bounds.
fn within_bounds(p: &QpProblem, xs: &[Vector3<f64>]) -> bool {
    xs.iter().zip(p.y_bounds).all(|(x, (lo, hi))| {
        let y = (p.model.c * x)[0];
        let com_ok = p
            .com_bounds
            .is_none_or(|(cmin, cmax)| x.x >= cmin && x.x <= cmax);
        y >= *lo && y <= *hi && com_ok && x.iter().all(|v| v.is_finite())
    })
}

/// The optimum of Σ_k Q (c x_k − y_ref,k)² + Σ_k R (u_k − u_{k−1})² subject to the dynamics
/// alone (Eq. 61), u_{−1} = 0: on the state z_k = [x_k; u_{k−1}] with the input
/// w_k = u_k − u_{k−1}, z_{k+1} = Ã z_k + b̃ w_k, and the value function
/// V_k(z) = zᵀ S_k z − 2 s_kᵀ z + const is found backwards from V_{K−1} = Q (c̃ z − y_{K−1})²:
/// with g = Ãᵀ S_{k+1} b̃ and d = R + b̃ᵀ S_{k+1} b̃,
/// S_k = Q c̃ᵀ c̃ + Ãᵀ S_{k+1} Ã − g gᵀ / d, s_k = Q y_k c̃ᵀ + Ãᵀ s_{k+1} − g (b̃ᵀ s_{k+1}) / d,
/// and w_k = −(gᵀ z_k − b̃ᵀ s_{k+1}) / d.
fn riccati_path(p: &QpProblem) -> LqPath {
    let k_n = p.y_ref.len();
    let Augmented { at, bt, ct } = Augmented::of(p.model);
    let qcc = p.q * ct.transpose() * ct;
    // Feedback (gᵀ / d) and feed-forward (b̃ᵀ s / d) of each step k = 0 … K−2.
    let mut gains = vec![(RowVector4::zeros(), 0.0); k_n - 1];
    let mut big_s = qcc;
    let mut small_s = p.q * p.y_ref[k_n - 1] * ct.transpose();
    for k in (0..k_n - 1).rev() {
        let sb = big_s * bt;
        let d = p.r + bt.dot(&sb);
        let g = at.transpose() * sb;
        let f = bt.dot(&small_s) / d;
        gains[k] = (g.transpose() / d, f);
        small_s = p.q * p.y_ref[k] * ct.transpose() + at.transpose() * small_s - g * f;
        big_s = qcc + at.transpose() * big_s * at - g * g.transpose() / d;
        // Symmetric by construction; kept so against rounding.
        big_s = 0.5 * (big_s + big_s.transpose());
    }
    let mut z = Vector4::new(p.x0[0], p.x0[1], p.x0[2], 0.0);
    let mut path = LqPath {
        z: Vec::with_capacity(k_n),
        w: Vec::with_capacity(k_n - 1),
    };
    for (k_fb, f) in &gains {
        path.z.push(z);
        let w = -(k_fb * z)[0] + f;
        path.w.push(w);
        z = at * z + bt * w;
    }
    path.z.push(z);
    path
}

/// The states x_k of `path`.
fn states(path: &LqPath) -> Vec<Vector3<f64>> {
    path.z
        .iter()
        .map(|z| z.fixed_rows::<3>(0).into_owned())
        .collect()
}

/// A path on the augmented state: z_k = [x_k; u_{k−1}] for k = 0 … K−1 and the inputs
/// w_k = u_k − u_{k−1} for k = 0 … K−2.
struct LqPath {
    z: Vec<Vector4<f64>>,
    w: Vec<f64>,
}

/// The cart-table model on the augmented state z = [x; u_{k−1}] with input w = Δu:
/// z_{k+1} = Ã z_k + b̃ w_k, y = c̃ z.
struct Augmented {
    at: Matrix4<f64>,
    bt: Vector4<f64>,
    ct: RowVector4<f64>,
}

impl Augmented {
    fn of(model: &CartTable) -> Self {
        let (a, b, c) = (model.a, model.b, model.c);
        let mut at = Matrix4::zeros();
        at.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        at.fixed_view_mut::<3, 1>(0, 3).copy_from(&b);
        at[(3, 3)] = 1.0;
        Self {
            at,
            bt: Vector4::new(b[0], b[1], b[2], 1.0),
            ct: RowVector4::new(c[0], c[1], c[2], 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7 s plan at 5 ms: the ZMP reference steps forward by 5 cm at 2 s (a push's force).
    fn problem<'a>(
        model: &'a CartTable,
        y_ref: &'a [f64],
        bounds: &'a [(f64, f64)],
    ) -> QpProblem<'a> {
        QpProblem {
            model,
            x0: Vector3::new(0.01, 0.0, 0.0),
            y_ref,
            q: 1.0,
            r: 1e-6,
            y_bounds: bounds,
            com_bounds: Some((-0.2, 0.2)),
        }
    }

    fn reference() -> (CartTable, Vec<f64>) {
        let model = CartTable::new(0.005, 0.78, 9.81);
        let y_ref = (0..1401)
            .map(|k| if k as f64 * 0.005 >= 2.0 { 0.06 } else { 0.01 })
            .collect();
        (model, y_ref)
    }

    #[test]
    fn without_binding_bounds_the_riccati_optimum_is_the_interior_points() {
        let (model, y_ref) = reference();
        let bounds = vec![(-0.1, 0.15); y_ref.len()];
        let p = problem(&model, &y_ref, &bounds);
        let (xs, method) = solve_with(&p).unwrap();
        assert_eq!(method, QpMethod::Riccati);
        let ip = clarabel::solve(&p, &mut QpTimes::default()).unwrap();
        let cost = |xs: &[Vector3<f64>]| {
            // u_k from the states: x_{k+1} − A x_k = b u_k, read off the last row (b[2] = dt).
            let mut prev = 0.0;
            let mut j = 0.0;
            for k in 0..xs.len() {
                let y = (model.c * xs[k])[0];
                j += p.q * (y - y_ref[k]).powi(2);
                if k + 1 < xs.len() {
                    let u = (xs[k + 1] - model.a * xs[k])[2] / model.b[2];
                    j += p.r * (u - prev).powi(2);
                    prev = u;
                }
            }
            j
        };
        // The exact optimum costs no more than the interior point's, which stops at its
        // tolerance: on a cost this flat (R = 1e-6) that leaves the CoM up to 3e-5 m apart.
        assert!(cost(&xs) <= cost(&ip), "{} vs {}", cost(&xs), cost(&ip));
        let worst = apart(&xs, &ip);
        assert!(worst < 1e-4, "the CoM differs by {worst} m");
    }

    #[test]
    fn a_binding_bound_goes_to_the_interior_point_method() {
        let (model, y_ref) = reference();
        // y may not pass 4 cm: the step to 6 cm is cut.
        let bounds = vec![(-0.1, 0.04); y_ref.len()];
        let p = problem(&model, &y_ref, &bounds);
        let (xs, method) = solve_with(&p).unwrap();
        assert_eq!(method, QpMethod::InteriorPoint);
        let y_max = xs.iter().map(|x| (model.c * x)[0]).fold(f64::MIN, f64::max);
        assert!(y_max <= 0.04 + 1e-6 && y_max > 0.035, "{y_max}");
    }

    /// The largest difference of the CoM's x between two solutions [m].
    fn apart(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(a, b)| (a.x - b.x).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_structured_interior_point_is_clarabels_optimum_within_a_micrometre() {
        let (model, y_ref) = reference();
        for (bounds, com) in [
            ((-0.1, 0.04), Some((-0.2, 0.2))),
            ((-0.1, 0.05), Some((-0.2, 0.045))),
            ((0.0, 0.03), None),
        ] {
            let b = vec![bounds; y_ref.len()];
            let p = QpProblem {
                com_bounds: com,
                ..problem(&model, &y_ref, &b)
            };
            let ours = interior::solve(&p, &riccati_path(&p))
                .unwrap()
                .expect("converges");
            let exact = clarabel::solve_to(&p, &mut QpTimes::default(), Some(1e-12)).unwrap();
            let d = apart(&ours, &exact);
            assert!(d < 1e-6, "{bounds:?} {com:?}: the CoM differs by {d} m");
            assert!(ours.iter().zip(&b).all(|(x, (lo, hi))| {
                let y = (model.c * x)[0];
                y >= lo - 1e-9 && y <= hi + 1e-9
            }));
        }
    }
}

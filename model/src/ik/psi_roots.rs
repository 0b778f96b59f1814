//! The feasible arm angle nearest a preferred one, from the roots of the joints' limit
//! conditions (Shimizu et al. 2008, thesis §3.2).
//!
//! Each joint of the 7-DoF arm is, in ψ, an atan2 or an asin of sinusoids
//! f = α sinψ + β cosψ + γ (Eqs. 30–41), so it is within its limits where sign conditions
//! f(ψ) ≥ 0 on one or two such sinusoids hold ([`JointTrig::atan2_conditions`],
//! [`JointTrig::asin_conditions`]). A branch's feasible ψ are then closed arcs whose ends are
//! roots of those sinusoids, and when the preferred ψ is not feasible the nearest feasible
//! one is the nearest root at which every condition holds: found in closed form, with no
//! search over pieces of the circle and no set operation. A root comes as (sin ψ, cos ψ) by
//! products (no trigonometric call), the roots are ordered by cos Δψ from the preferred ψ,
//! and a condition is tested at a root by evaluating its sinusoid. `psi_set` builds the same
//! conditions into sets, for the tests.

use std::f64::consts::{PI, TAU};

/// A sinusoid α sinψ + β cosψ + γ of the arm angle: one entry of a matrix of Eq. (30) or
/// Eq. (37).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Sinusoid {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl Sinusoid {
    pub(super) fn scaled(self, k: f64) -> Self {
        Self {
            alpha: k * self.alpha,
            beta: k * self.beta,
            gamma: k * self.gamma,
        }
    }

    pub(super) fn minus(self, o: Self) -> Self {
        Self {
            alpha: self.alpha - o.alpha,
            beta: self.beta - o.beta,
            gamma: self.gamma - o.gamma,
        }
    }

    pub(super) fn plus_const(self, c: f64) -> Self {
        Self {
            gamma: self.gamma + c,
            ..self
        }
    }
}

/// The feasible arc [lo, hi] of a joint angle on the circle, clipped to (−π, π]: `None` when
/// it is the whole circle.
fn clipped(lo: f64, hi: f64) -> Option<(f64, f64)> {
    let (lo, hi) = (lo.max(-PI), hi.min(PI));
    (hi - lo < TAU && !(lo <= -PI && hi >= PI)).then_some((lo, hi))
}

/// A limit [rad] with its (sine, cosine).
type Limit = (f64, (f64, f64));

/// A joint's limits and their sines and cosines, computed once per geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct JointTrig {
    /// The limits it was made from [rad].
    pub limits: (f64, f64),
    /// The feasible arc [lo, hi] clipped to [−π, π], each end with (sin, cos); `None`: the
    /// whole circle.
    pub(super) arc: Option<(Limit, Limit)>,
    /// For an asin joint: the bounds on x = sin θ of branch 0, and of branch 1's (up to two)
    /// pieces; `None`: no ψ.
    pub(super) asin: [Option<(f64, f64)>; 3],
}

impl JointTrig {
    /// The limits [lo, hi] [rad].
    pub(super) fn new(lo: f64, hi: f64) -> Self {
        let limits = (lo, hi);
        let Some((lo, hi)) = clipped(lo, hi) else {
            return Self {
                limits,
                arc: None,
                asin: [Some((-1.0, 1.0)), Some((-1.0, 1.0)), None],
            };
        };
        let h = PI / 2.0;
        let (a, b) = (lo.max(-h), hi.min(h));
        // On [−π/2, π/2] the sine increases: θ ∈ [a, b] ⇔ x ∈ [sin a, sin b]. The angle arc
        // [lo, hi] within [π/2, 3π/2] (its part in [π/2, π], and its part in [−π, −π/2] taken
        // once round), where the sine decreases: π − θ ∈ [p, q] ⇔ x ∈ [sin q, sin p].
        let pieces = [
            (lo.max(h), hi.min(PI)),
            (lo.max(-PI) + TAU, hi.min(-h) + TAU),
        ];
        let piece = |(p, q): (f64, f64)| (p <= q).then(|| (q.sin(), p.sin()));
        Self {
            limits,
            arc: Some(((lo, lo.sin_cos()), (hi, hi.sin_cos()))),
            asin: [
                (a <= b).then(|| (a.sin(), b.sin())),
                piece(pieces[0]),
                piece(pieces[1]),
            ],
        }
    }

    /// Adds the joint θ = atan2(u, v) (branch 0) or θ + π (branch 1) to `out`, as the sign
    /// conditions `psi_set::atan2_joint` makes its sets of: g_lo ≥ 0 and −g_hi ≥ 0 (the signs swapped
    /// on branch 1), both for an arc up to π long, either for a longer one.
    pub(super) fn atan2_conditions(
        &self,
        u: Sinusoid,
        v: Sinusoid,
        branch: usize,
        out: &mut Conditions,
    ) {
        out.joint();
        let Some(((lo, (s_lo, c_lo)), (hi, (s_hi, c_hi)))) = self.arc else {
            out.term(&[]);
            return;
        };
        let sign = if branch == 0 { 1.0 } else { -1.0 };
        let at_lo = u.scaled(c_lo).minus(v.scaled(s_lo)).scaled(sign);
        let at_hi = u.scaled(c_hi).minus(v.scaled(s_hi)).scaled(-sign);
        if hi - lo <= PI {
            out.term(&[at_lo, at_hi]);
        } else {
            out.term(&[at_lo]);
            out.term(&[at_hi]);
        }
    }

    /// Whether an asin joint's branch (0: asin x, 1: π − asin x) is within the limits, up to
    /// `tol` on x = sin θ (|Δ sin θ| ≤ |Δθ|: a tolerance on the angle is at least as loose).
    pub(super) fn asin_may_hold(&self, x: f64, branch: usize, tol: f64) -> bool {
        let within =
            |p: Option<(f64, f64)>| p.is_some_and(|(lo, hi)| x >= lo - tol && x <= hi + tol);
        match branch {
            0 => within(self.asin[0]),
            _ => within(self.asin[1]) || within(self.asin[2]),
        }
    }

    /// Whether θ = atan2(u, v) (branch 0) or θ + π (branch 1) is within the limits, up to
    /// `tol` [rad], for entries u, v of a rotation matrix (the conditions of
    /// [`Self::atan2_conditions`] at one point: g_L = ρ sin(θ − L) with ρ = |(u, v)| ≤ 1, so a
    /// slack of `tol` on g is at least as loose as `tol` on θ).
    pub(super) fn atan2_may_hold(&self, u: f64, v: f64, branch: usize, tol: f64) -> bool {
        let Some(((lo, (s_lo, c_lo)), (hi, (s_hi, c_hi)))) = self.arc else {
            return true;
        };
        let sign = if branch == 0 { 1.0 } else { -1.0 };
        let at_lo = sign * (u * c_lo - v * s_lo) >= -tol;
        let at_hi = -sign * (u * c_hi - v * s_hi) >= -tol;
        if hi - lo <= PI {
            at_lo && at_hi
        } else {
            at_lo || at_hi
        }
    }

    /// Whether an asin joint's branch (0: asin x, 1: π − asin x) can be within the limits.
    pub(super) fn asin_branch_possible(&self, branch: usize) -> bool {
        match branch {
            0 => self.asin[0].is_some(),
            _ => self.asin[1].is_some() || self.asin[2].is_some(),
        }
    }

    /// Adds the joint θ = asin(x) (branch 0) or π − asin(x) (branch 1) to `out`: x between
    /// the sines of the limits' pieces, as `psi_set::asin_joint`.
    pub(super) fn asin_conditions(&self, x: Sinusoid, branch: usize, out: &mut Conditions) {
        out.joint();
        let mut between = |(x_lo, x_hi): (f64, f64)| {
            let mut c = [x; 2];
            let mut n = 0;
            if x_lo > -1.0 {
                c[n] = x.plus_const(-x_lo);
                n += 1;
            }
            if x_hi < 1.0 {
                c[n] = x.plus_const(-x_hi).scaled(-1.0);
                n += 1;
            }
            out.term(&c[..n]);
        };
        let [b0, p1, p2] = self.asin;
        let pieces = if branch == 0 { [b0, None] } else { [p1, p2] };
        pieces.into_iter().flatten().for_each(&mut between);
    }
}

/// The most conditions a branch has: six joints, each two terms of two conditions.
const MAX_CONDS: usize = 24;

/// Relative slack of a condition at its own root (rounding puts the root a few ulp off).
const SLACK: f64 = 1e-12;

/// A branch's joint limits: per joint, any of its terms, a term all of its conditions
/// f(ψ) ≥ 0 (a joint with no term is never within its limits, an empty term always).
#[derive(Debug, Clone)]
pub(super) struct Conditions {
    /// (α, β, γ, slack) of each condition.
    f: [[f64; 4]; MAX_CONDS],
    n: usize,
    /// Each term's conditions: f[start..end].
    terms: [(u8, u8); 12],
    n_terms: usize,
    /// Each joint's terms: terms[start..end].
    joints: [(u8, u8); 6],
    n_joints: usize,
    /// [`Self::nearest_roots`]'s roots that count, in the order found: cos Δψ from the
    /// preferred ψ, and (sin ψ, cos ψ).
    key: [f64; 2 * MAX_CONDS],
    sc: [(f64, f64); 2 * MAX_CONDS],
}

impl Conditions {
    pub(super) fn new() -> Self {
        Self {
            f: [[0.0; 4]; MAX_CONDS],
            n: 0,
            terms: [(0, 0); 12],
            n_terms: 0,
            joints: [(0, 0); 6],
            n_joints: 0,
            key: [0.0; 2 * MAX_CONDS],
            sc: [(0.0, 0.0); 2 * MAX_CONDS],
        }
    }

    /// Forgets every joint.
    pub(super) fn clear(&mut self) {
        (self.n, self.n_terms, self.n_joints) = (0, 0, 0);
    }

    /// Starts the next joint (at most six).
    pub(super) fn joint(&mut self) {
        let t = self.n_terms as u8;
        self.joints[self.n_joints] = (t, t);
        self.n_joints += 1;
    }

    /// Adds a term, all of `conds` ≥ 0, to the current joint (at most two a joint).
    pub(super) fn term(&mut self, conds: &[Sinusoid]) {
        let start = self.n as u8;
        for c in conds {
            let slack = SLACK * (c.alpha.abs() + c.beta.abs() + c.gamma.abs());
            self.f[self.n] = [c.alpha, c.beta, c.gamma, slack];
            self.n += 1;
        }
        self.terms[self.n_terms] = (start, self.n as u8);
        self.n_terms += 1;
        self.joints[self.n_joints - 1].1 = self.n_terms as u8;
    }

    /// Whether some joint is never within its limits.
    pub(super) fn impossible(&self) -> bool {
        self.joints[..self.n_joints].iter().any(|&(a, b)| a == b)
    }

    #[inline]
    fn hold(&self, s: f64, c: f64) -> bool {
        let ok = |k: usize| {
            let [a, b, g, slack] = self.f[k];
            a * s + b * c + g >= -slack
        };
        self.joints[..self.n_joints].iter().all(|&(t0, t1)| {
            self.terms[t0 as usize..t1 as usize]
                .iter()
                .any(|&(c0, c1)| (c0 as usize..c1 as usize).all(ok))
        })
    }

    /// The root nearest `pref` = (sin, cos) of the preferred ψ at which every joint is
    /// within its limits, as (sin ψ, cos ψ), and then the next ones, nearest first.
    pub(super) fn nearest_roots(&mut self, pref: (f64, f64)) -> Roots<'_> {
        let mut n = 0;
        // Without a branch, so that the conditions' square roots and divisions overlap and
        // no mispredicted comparison stalls them: each root is written, and kept (counted)
        // only when it counts.
        for &[alpha, beta, gamma, _] in &self.f[..self.n] {
            let r2 = alpha * alpha + beta * beta;
            let real = !(r2 < 1e-24 || gamma * gamma > r2);
            // α sinψ + β cosψ = r sin(ψ + φ) = −γ at ψ = σ − φ and π − σ − φ, σ = asin(−γ/r):
            // with r cos φ = α, r sin φ = β, r cos σ = d = √(r² − γ²), their sines and
            // cosines are products over r² (one square root, one division).
            let d = (r2 - gamma * gamma).max(0.0).sqrt();
            let inv = 1.0 / r2;
            let (ga, gb, da, db) = (gamma * alpha, gamma * beta, d * alpha, d * beta);
            let found = [
                ((-ga - db) * inv, (da - gb) * inv),
                ((db - ga) * inv, (-gb - da) * inv),
            ];
            for (s, c) in found {
                // Going counter-clockwise from an infeasible preferred ψ, the first feasible ψ
                // is where a condition becomes true (f rising); clockwise, where one becomes
                // false (f falling): only those roots can be the answer on their side. A
                // double root (f only touches zero) is one of each.
                let rising = alpha * c - beta * s; // f′(ψ)
                let ccw = s * pref.1 - c * pref.0; // sin(ψ − ψ_pref)
                let counts = real && rising * ccw >= 0.0;
                // cos Δψ: the nearest has the largest.
                self.key[n] = c * pref.1 + s * pref.0;
                self.sc[n] = (s, c);
                n += usize::from(counts);
            }
        }
        Roots { conds: self, n }
    }
}

/// The roots of a branch's conditions, nearest first (by cos Δψ).
pub(super) struct Roots<'a> {
    /// With the roots that count in `key[..n]` and `sc[..n]`, a tried one's key −∞.
    conds: &'a mut Conditions,
    n: usize,
}

impl Iterator for Roots<'_> {
    type Item = (f64, f64);

    /// The nearest root not yet tried at which every joint is within its limits (of equally
    /// near ones, the first found). Picked from the unsorted roots: most searches try only a
    /// few.
    fn next(&mut self) -> Option<(f64, f64)> {
        loop {
            let (mut best, mut at) = (f64::NEG_INFINITY, 0);
            for (i, &k) in self.conds.key[..self.n].iter().enumerate() {
                if k > best {
                    (best, at) = (k, i);
                }
            }
            if best == f64::NEG_INFINITY {
                return None;
            }
            self.conds.key[at] = f64::NEG_INFINITY;
            let (s, c) = self.conds.sc[at];
            if self.conds.hold(s, c) {
                return Some((s, c));
            }
        }
    }
}

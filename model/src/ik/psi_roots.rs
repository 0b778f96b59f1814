//! The feasible arm angle nearest a preferred one, from the roots of the joints' limit
//! conditions (Shimizu et al. 2008, thesis §3.2).
//!
//! Each joint of an arm branch is within its limits where sign conditions f(ψ) ≥ 0 on one or
//! two sinusoids f = α sinψ + β cosψ + γ hold (the conditions [`super::psi_set`]'s sets are
//! made of; see `JointTrig::conditions`). A branch's feasible ψ are closed arcs whose ends
//! are roots of those sinusoids, so when the preferred ψ is not feasible the nearest
//! feasible one is the nearest root at which every condition holds. A root comes as
//! (sin ψ, cos ψ) by products (no trigonometric call), its distance from the preferred ψ is
//! ordered by cos Δψ, and a condition is tested there by evaluating its sinusoid.

use super::psi_set::Sinusoid;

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
    pub(super) fn nearest_roots(&self, pref: (f64, f64)) -> Roots<'_> {
        let mut roots = Roots {
            conds: self,
            key: [f64::NEG_INFINITY; 2 * MAX_CONDS],
            sc: [(0.0, 0.0); 2 * MAX_CONDS],
            n: 0,
            next: 0,
        };
        for &[alpha, beta, gamma, _] in &self.f[..self.n] {
            let r2 = alpha * alpha + beta * beta;
            if r2 < 1e-24 || gamma * gamma > r2 {
                continue;
            }
            // α sinψ + β cosψ = r sin(ψ + φ) = −γ at ψ = σ − φ and π − σ − φ, σ = asin(−γ/r):
            // with r cos φ = α, r sin φ = β, their sines and cosines are products.
            let inv = 1.0 / r2.sqrt();
            let x = -gamma * inv;
            let cx = ((1.0 - x) * (1.0 + x)).max(0.0).sqrt();
            let (xa, xb, ca, cb) = (x * alpha * inv, x * beta * inv, cx * alpha * inv, cx * beta * inv);
            for (s, c) in [(xa - cb, ca + xb), (xa + cb, xb - ca)] {
                // Insertion: nearest (largest cos Δψ) first.
                let key = c * pref.1 + s * pref.0;
                let mut i = roots.n;
                while i > 0 && roots.key[i - 1] < key {
                    roots.key[i] = roots.key[i - 1];
                    roots.sc[i] = roots.sc[i - 1];
                    i -= 1;
                }
                roots.key[i] = key;
                roots.sc[i] = (s, c);
                roots.n += 1;
            }
        }
        roots
    }
}

/// The roots of a branch's conditions, nearest first (by cos Δψ).
pub(super) struct Roots<'a> {
    conds: &'a Conditions,
    /// cos Δψ from the preferred ψ, sorted, largest first.
    key: [f64; 2 * MAX_CONDS],
    sc: [(f64, f64); 2 * MAX_CONDS],
    n: usize,
    /// The next root to try.
    next: usize,
}

impl Iterator for Roots<'_> {
    type Item = (f64, f64);

    /// The nearest root not yet taken at which every joint is within its limits.
    fn next(&mut self) -> Option<(f64, f64)> {
        while self.next < self.n {
            let (s, c) = self.sc[self.next];
            self.next += 1;
            if self.conds.hold(s, c) {
                return Some((s, c));
            }
        }
        None
    }
}

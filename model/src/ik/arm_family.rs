//! One solution family of the arm's closed-form IK ([`Family`]): for a hand target and an
//! elbow sign, everything that does not depend on the arm angle ψ — the elbow angle (Eq. 17),
//! the swing axis, the coefficients of R_03(ψ) (Eq. 30) and R_47(ψ) (Eqs. 36–37) — and the
//! shoulder and wrist angles as closed-form functions of ψ (Eqs. 31–41). The search over ψ
//! and the choice among families is [`super::arm`].

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::arm_geometry::{ArmGeometry, LIMIT_TOLERANCE_RAD};
use super::psi_roots::{Conditions, JointTrig, Sinusoid};
#[cfg(test)]
use super::psi_set::{PsiSet, asin_joint, atan2_joint};
use super::trig;
use super::{Pose, wrap};

/// Everything about one target and one elbow sign that does not depend on ψ.
#[derive(Debug, Clone, Copy)]
pub(super) struct Family {
    pub(super) theta4: f64,
    /// The swing axis: the shoulder–wrist direction.
    pub(super) u: Vector3<f64>,
    /// R_03(ψ) = A_s sinψ + B_s cosψ + C_s (Eq. 30), ψ internal (from `r0`).
    pub(super) a_s: Matrix3<f64>,
    pub(super) b_s: Matrix3<f64>,
    pub(super) c_s: Matrix3<f64>,
    /// R_y(θ4)ᵀ and the wrist-roll link's target orientation: R_47(ψ) = R_y(θ4)ᵀ R_03(ψ)ᵀ R_7
    /// (Eq. 36), whose coefficients A_w, B_w, C_w (Eq. 37) only the interval search needs.
    pub(super) r4t: Matrix3<f64>,
    pub(super) r7: Matrix3<f64>,
}

/// Shoulder-to-wrist vector and the wrist-roll link orientation for a hand target.
pub(super) fn wrist_of(g: &ArmGeometry, target: &Pose) -> (Vector3<f64>, Matrix3<f64>) {
    let r7 = target.rot * g.hand.rot.transpose();
    let wrist = target.pos - r7 * g.hand.pos;
    (wrist - g.shoulder, r7) // Eq. (14)
}

/// The smallest rotation taking unit vector `a` to unit vector `b`.
pub(super) fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    let c = a.dot(b);
    let k = a.cross(b);
    if c > -1.0 + 1e-9 {
        // Rodrigues with sinθ folded in: R = I + [k]× + [k]×² / (1 + c), k = a × b, written
        // out with [k]×² = k kᵀ − |k|² I (off the diagonal k_i k_j, on it −(k_j² + k_l²)).
        let d = 1.0 + c;
        let (x, y, z) = (k.x, k.y, k.z);
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let (xy, xz, yz) = (x * y / d, x * z / d, y * z / d);
        Matrix3::new(
            1.0 - (yy + zz) / d,
            xy - z,
            xz + y,
            xy + z,
            1.0 - (xx + zz) / d,
            yz - x,
            xz - y,
            yz + x,
            1.0 - (xx + yy) / d,
        )
    } else {
        // Opposite: half a turn about any axis perpendicular to a.
        let p = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let n = a.cross(&p).normalize();
        2.0 * n * n.transpose() - Matrix3::identity()
    }
}

/// Roots ψ of α sinψ + β cosψ + γ = 0 (none, or two).
pub(super) fn roots(alpha: f64, beta: f64, gamma: f64) -> Option<[f64; 2]> {
    let r = (alpha * alpha + beta * beta).sqrt();
    if r < 1e-12 || gamma.abs() > r {
        return None;
    }
    let phi = trig::atan2(beta, alpha);
    let s = trig::asin(-gamma / r);
    Some([wrap(s - phi), wrap(PI - s - phi)])
}

impl Family {
    pub(super) fn new(
        x_sw: &Vector3<f64>,
        r7: &Matrix3<f64>,
        g: &ArmGeometry,
        theta4: f64,
    ) -> Self {
        Self::with_axis(&x_sw.normalize(), r7, g, theta4, trig::sin_cos(theta4))
    }

    /// [`Self::new`] from the swing axis u = x_sw / |x_sw| and (sin θ4, cos θ4), which the
    /// caller has at hand (the same u for both elbow signs, the sine from Eq. 17's cosine).
    #[inline(always)]
    pub(super) fn with_axis(
        u: &Vector3<f64>,
        r7: &Matrix3<f64>,
        g: &ArmGeometry,
        theta4: f64,
        (s4, c4): (f64, f64),
    ) -> Self {
        // Shoulder-to-wrist in the shoulder-yaw frame (Eq. 15): (0,0,−d_se) + R_y(θ4)(0,0,−d_ew),
        // normalised (its y is zero).
        let (vx, vz) = (-g.d_ew * s4, -g.d_se - g.d_ew * c4);
        let n = (vx * vx + vz * vz).sqrt();
        let r0 = rotation_between(&Vector3::new(vx / n, 0.0, vz / n), u);
        // Eq. (30) with [u]×² = u uᵀ − I: A_s = [u]× R°, C_s = u (uᵀ R°), B_s = R° − C_s.
        let c_s = u * (u.transpose() * r0);
        let b_s = r0 - c_s;
        let a_s = Matrix3::from_columns(&[
            u.cross(&r0.column(0).into_owned()),
            u.cross(&r0.column(1).into_owned()),
            u.cross(&r0.column(2).into_owned()),
        ]);
        // R_y(θ4)ᵀ.
        let r4t = Matrix3::new(c4, 0.0, -s4, 0.0, 1.0, 0.0, s4, 0.0, c4);
        Self {
            theta4,
            u: *u,
            a_s,
            b_s,
            c_s,
            r4t,
            r7: *r7,
        }
    }

    /// Internal ψ of the reference plane (θ3 = 0): public ψ = internal − psi0 [rad].
    /// θ3 = atan2(R₁₀, R₁₁) = 0, i.e. R₁₀ = 0 with R₁₁ > 0.
    pub(super) fn psi0(&self) -> f64 {
        let (s, c) = self.psi0_sin_cos();
        trig::atan2(s, c)
    }

    /// [`Self::psi0`] as (sin ψ0, cos ψ0) times the same positive factor: (0, 1) where the
    /// reference plane does not exist.
    pub(super) fn psi0_sin_cos(&self) -> (f64, f64) {
        let (a, b, c) = (&self.a_s, &self.b_s, &self.c_s);
        // The roots of α sinψ + β cosψ + γ = 0 as (sinψ, cosψ) · r²: with r cos φ = α,
        // r sin φ = β and d = r cos σ = √(r² − γ²), ψ = σ − φ or π − σ − φ (see `roots`),
        // expanded so that the sign of R₁₁ there needs no trigonometric call.
        let (alpha, beta, gamma) = (a[(1, 0)], b[(1, 0)], c[(1, 0)]);
        let r2 = alpha * alpha + beta * beta;
        if r2 < 1e-24 || gamma * gamma > r2 {
            return (0.0, 1.0);
        }
        let d = (r2 - gamma * gamma).sqrt();
        let (ga, gb, da, db) = (gamma * alpha, gamma * beta, d * alpha, d * beta);
        let candidates = [(-ga - db, da - gb), (db - ga, -gb - da)];
        candidates
            .into_iter()
            .find(|&(s, co)| a[(1, 1)] * s + b[(1, 1)] * co + c[(1, 1)] * r2 > 0.0)
            .unwrap_or((0.0, 1.0))
    }

    /// All four branches' joint angles at internal ψ: [shoulder branch][wrist branch].
    pub(super) fn angles(&self, psi: f64) -> [[[f64; 7]; 2]; 2] {
        let (s, c) = trig::sin_cos(psi);
        self.angles_at(s, c)
    }

    /// [`Self::angles`] at the internal ψ of sine `s` and cosine `c`.
    pub(super) fn angles_at(&self, s: f64, c: f64) -> [[[f64; 7]; 2]; 2] {
        self.angles_of(&self.rotations(s, c))
    }

    /// R_03 (Eq. 30) and R_47 (Eq. 36) at the internal ψ of sine `s` and cosine `c`.
    pub(super) fn rotations(&self, s: f64, c: f64) -> (Matrix3<f64>, Matrix3<f64>) {
        let r03 = self.a_s * s + self.b_s * c + self.c_s;
        // R_47 = R_y(θ4)ᵀ (R_03ᵀ R_7); R_y(θ4)ᵀ mixes rows 0 and 2 only.
        let n = r03.tr_mul(&self.r7);
        let (c4, s4) = (self.r4t[(0, 0)], self.r4t[(2, 0)]);
        let (n0, n2) = (n.row(0), n.row(2));
        let w = Matrix3::from_rows(&[c4 * n0 - s4 * n2, n.row(1).into_owned(), s4 * n0 + c4 * n2]);
        (r03, w)
    }

    /// R_y(θ4)ᵀ n, which mixes rows 0 and 2 of n only.
    #[inline]
    fn r4t_times(&self, n: &Matrix3<f64>) -> Matrix3<f64> {
        let (c4, s4) = (self.r4t[(0, 0)], self.r4t[(2, 0)]);
        let top = |j: usize| c4 * n[(0, j)] - s4 * n[(2, j)];
        let bottom = |j: usize| s4 * n[(0, j)] + c4 * n[(2, j)];
        Matrix3::new(
            top(0),
            top(1),
            top(2),
            n[(1, 0)],
            n[(1, 1)],
            n[(1, 2)],
            bottom(0),
            bottom(1),
            bottom(2),
        )
    }

    /// Whether some branch may be within the limits at these rotations (to
    /// `LIMIT_TOLERANCE_RAD`, loosely): every joint's sign conditions on the matrix entries
    /// (Eqs. 33–35 and 39–41), where the joint angles take six atan2. A branch this rules out
    /// is outside its limits; one it lets through is confirmed by the angles.
    pub(super) fn some_branch_may_hold(
        &self,
        (r03, w): &(Matrix3<f64>, Matrix3<f64>),
        limits: &[JointTrig; 7],
    ) -> bool {
        let tol = LIMIT_TOLERANCE_RAD;
        let shoulder = |k: usize| {
            limits[1].asin_may_hold(-r03[(1, 2)], k, tol)
                && limits[0].atan2_may_hold(r03[(0, 2)], r03[(2, 2)], k, tol)
                && limits[2].atan2_may_hold(r03[(1, 0)], r03[(1, 1)], k, tol)
        };
        let wrist = |k: usize| {
            limits[5].asin_may_hold(-w[(2, 0)], k, tol)
                && limits[4].atan2_may_hold(w[(1, 0)], w[(0, 0)], k, tol)
                && limits[6].atan2_may_hold(w[(2, 1)], w[(2, 2)], k, tol)
        };
        (shoulder(0) || shoulder(1)) && (wrist(0) || wrist(1))
    }

    /// [`Self::angles`] at these rotations.
    pub(super) fn angles_of(&self, (r03, w): &(Matrix3<f64>, Matrix3<f64>)) -> [[[f64; 7]; 2]; 2] {
        let (r03, w) = (*r03, *w);
        let sh = |i: usize, j: usize| r03[(i, j)];
        let wr = |i: usize, j: usize| w[(i, j)];
        // Eqs. (33)–(35), with θ2 by atan2 so that it stays exact near ±π/2.
        let (s02, s22, s12, s10, s11) = (sh(0, 2), sh(2, 2), sh(1, 2), sh(1, 0), sh(1, 1));
        let c2 = (s02 * s02 + s22 * s22).sqrt();
        let t1 = trig::atan2(s02, s22);
        let t2 = trig::atan2(-s12, c2);
        let t3 = trig::atan2(s10, s11);
        // Eqs. (39)–(41).
        let (w00, w10, w20, w21, w22) = (wr(0, 0), wr(1, 0), wr(2, 0), wr(2, 1), wr(2, 2));
        let c6 = (w00 * w00 + w10 * w10).sqrt();
        let t5 = trig::atan2(w10, w00);
        let t6 = trig::atan2(-w20, c6);
        let t7 = trig::atan2(w21, w22);
        // The other branch of each spherical joint: (θa + π, π − θb, θc + π).
        let shoulder = [[t1, t2, t3], [flip(t1), mirror(t2), flip(t3)]];
        let wrist = [[t5, t6, t7], [flip(t5), mirror(t6), flip(t7)]];
        let mut out = [[[0.0; 7]; 2]; 2];
        for (bs, sh) in shoulder.iter().enumerate() {
            for (bw, wr) in wrist.iter().enumerate() {
                out[bs][bw] = [sh[0], sh[1], sh[2], self.theta4, wr[0], wr[1], wr[2]];
            }
        }
        out
    }

    /// Eq. (37): R_47(ψ) = A_w sinψ + B_w cosψ + C_w.
    pub(super) fn wrist_coefficients(&self) -> [Matrix3<f64>; 3] {
        let w = |m: &Matrix3<f64>| self.r4t_times(&m.tr_mul(&self.r7));
        [w(&self.a_s), w(&self.b_s), w(&self.c_s)]
    }

    /// Shoulder branch `bs`'s and wrist branch `bw`'s joint limits as sign conditions on
    /// sinusoids in ψ (Eqs. 33–35 and 39–41; see `psi_roots`), in `out`; false when one of
    /// the joints is never within its limits.
    pub(super) fn conditions(
        &self,
        wrist: &[Matrix3<f64>; 3],
        limits: &[JointTrig; 7],
        bs: usize,
        bw: usize,
        out: &mut Conditions,
    ) -> bool {
        out.clear();
        // Eqs. (33)–(35): θ1 = atan2(R₀₂, R₂₂), θ2 = asin(−R₁₂), θ3 = atan2(R₁₀, R₁₁).
        let shoulder = [&self.a_s, &self.b_s, &self.c_s];
        let e_s = [(0, 2), (2, 2), (1, 2), (1, 0), (1, 1)];
        // Eqs. (39)–(41): θ5 = atan2(W₁₀, W₀₀), θ6 = asin(−W₂₀), θ7 = atan2(W₂₁, W₂₂).
        let [a_w, b_w, c_w] = wrist;
        let e_w = [(1, 0), (0, 0), (2, 0), (2, 1), (2, 2)];
        spherical_conditions(shoulder, [&limits[0], &limits[1], &limits[2]], e_s, bs, out)
            && spherical_conditions(
                [a_w, b_w, c_w],
                [&limits[4], &limits[5], &limits[6]],
                e_w,
                bw,
                out,
            )
    }

    /// The ψ at which each shoulder branch, and each wrist branch, is within its joints'
    /// limits (Eqs. 33–35 and 39–41 as atan2 and asin of sinusoids in ψ; see `psi_set`): the
    /// sets the root search is checked against.
    #[cfg(test)]
    pub(super) fn feasible_sets(&self, limits: &[JointTrig; 7]) -> ([PsiSet; 2], [PsiSet; 2]) {
        let shoulder = [self.a_s, self.b_s, self.c_s];
        let at = |m: &[Matrix3<f64>; 3], e: (usize, usize)| Sinusoid {
            alpha: m[0][e],
            beta: m[1][e],
            gamma: m[2][e],
        };
        let neg = |s: Sinusoid| Sinusoid {
            alpha: -s.alpha,
            beta: -s.beta,
            gamma: -s.gamma,
        };
        let spherical = |m: &[Matrix3<f64>; 3], j: [usize; 3], e: [(usize, usize); 5]| {
            // θa = atan2(e0, e1), θb = asin(−e2), θc = atan2(e3, e4); the asin joint first,
            // as its limits alone may rule a branch out (on HRP-4, every θb = π − asin).
            let mut sets = asin_joint(neg(at(m, e[2])), &limits[j[1]]);
            let alive = |sets: &[PsiSet; 2]| [!sets[0].is_empty(), !sets[1].is_empty()];
            for (u, v, t) in [(e[0], e[1], j[0]), (e[3], e[4], j[2])] {
                let a = atan2_joint(at(m, u), at(m, v), &limits[t], alive(&sets));
                for (s, a) in sets.iter_mut().zip(&a) {
                    if !s.is_empty() {
                        *s = s.intersect(a);
                    }
                }
            }
            sets
        };
        // Eqs. (33)–(35): θ1 = atan2(R₀₂, R₂₂), θ2 = asin(−R₁₂), θ3 = atan2(R₁₀, R₁₁).
        let shoulder = spherical(
            &shoulder,
            [0, 1, 2],
            [(0, 2), (2, 2), (1, 2), (1, 0), (1, 1)],
        );
        if shoulder.iter().all(PsiSet::is_empty) {
            return (shoulder, [PsiSet::empty(); 2]);
        }
        // Eqs. (39)–(41): θ5 = atan2(W₁₀, W₀₀), θ6 = asin(−W₂₀), θ7 = atan2(W₂₁, W₂₂).
        let wrist = spherical(
            &self.wrist_coefficients(),
            [4, 5, 6],
            [(1, 0), (0, 0), (2, 0), (2, 1), (2, 2)],
        );
        (shoulder, wrist)
    }

    /// Every ψ at which some shoulder or wrist joint meets one of its limits (the same ψ for
    /// both branches of a joint), sorted, with −π and π.
    pub(super) fn limit_crossings(&self, g: &ArmGeometry, out: &mut [f64; 2 + 6 * 2 * 2]) -> usize {
        let mut n = 0;
        out[n] = -PI;
        n += 1;
        let mut push = |r: Option<[f64; 2]>| {
            if let Some(r) = r {
                out[n] = r[0];
                out[n + 1] = r[1];
                n += 2;
            }
        };
        // (joint index, matrix set, numerator entry, denominator entry) for atan2 joints;
        // (joint index, matrix set, entry) for the asin joints θ2 = asin(−R₁₂), θ6 = asin(−W₂₀).
        // Eq. (37): the wrist's coefficient matrices.
        let [a_w, b_w, c_w] = self.wrist_coefficients();
        let sets = [(&self.a_s, &self.b_s, &self.c_s), (&a_w, &b_w, &c_w)];
        let tan_joints = [
            (0, 0, (0, 2), (2, 2)),
            (2, 0, (1, 0), (1, 1)),
            (4, 1, (1, 0), (0, 0)),
            (6, 1, (2, 1), (2, 2)),
        ];
        for (j, set, num, den) in tan_joints {
            let (a, b, c) = sets[set];
            for lim in [g.lower[j], g.upper[j]] {
                if !lim.is_finite() {
                    continue;
                }
                let (sl, cl) = lim.sin_cos();
                // atan2(u, v) = lim  ⇒  u cos(lim) − v sin(lim) = 0.
                push(roots(
                    a[num] * cl - a[den] * sl,
                    b[num] * cl - b[den] * sl,
                    c[num] * cl - c[den] * sl,
                ));
            }
        }
        for (j, set, e) in [(1, 0, (1, 2)), (5, 1, (2, 0))] {
            let (a, b, c) = sets[set];
            for lim in [g.lower[j], g.upper[j]] {
                if !lim.is_finite() {
                    continue;
                }
                // −R(ψ) = sin(lim), for θ and for π − θ alike.
                push(roots(-a[e], -b[e], -c[e] - lim.sin()));
            }
        }
        out[n] = PI;
        n += 1;
        out[..n].sort_unstable_by(f64::total_cmp);
        n
    }
}

/// One spherical joint's conditions ([`Family::conditions`]), for its branch `k`: with the
/// rotation's coefficient matrices `m` (A, B, C of Eq. 30 or 37), θa = atan2(e0, e1),
/// θb = asin(−e2), θc = atan2(e3, e4) for the entries `e` and the joints' `limits`. The asin
/// joint first, as its limits alone may rule the branch out (on HRP-4, every θb = π − asin).
/// Inlined, so that the entries are constants.
#[inline(always)]
fn spherical_conditions(
    m: [&Matrix3<f64>; 3],
    limits: [&JointTrig; 3],
    e: [(usize, usize); 5],
    k: usize,
    out: &mut Conditions,
) -> bool {
    let at = |e: (usize, usize)| Sinusoid {
        alpha: m[0][e],
        beta: m[1][e],
        gamma: m[2][e],
    };
    limits[1].asin_conditions(at(e[2]).scaled(-1.0), k, out);
    if out.impossible() {
        return false;
    }
    limits[0].atan2_conditions(at(e[0]), at(e[1]), k, out);
    limits[2].atan2_conditions(at(e[3]), at(e[4]), k, out);
    true
}

/// θ + π wrapped to (−π, π], for θ in (−π, π].
pub(super) fn flip(t: f64) -> f64 {
    if t > 0.0 { t - PI } else { t + PI }
}

/// π − θ wrapped to (−π, π], for θ in [−π/2, π/2].
pub(super) fn mirror(t: f64) -> f64 {
    let m = PI - t;
    if m > PI { m - 2.0 * PI } else { m }
}

//! Sets of arm angles ψ in closed form (Shimizu et al. 2008, thesis §3.2), built only in
//! tests: the oracle the solver's root search (`psi_roots`) is checked against. Each joint of
//! the 7-DoF arm is, in ψ, an atan2 or an asin of sinusoids α sinψ + β cosψ + γ (Eqs. 30–41),
//! so the ψ at which it meets a limit are roots of such a sinusoid, and the side of the root
//! it is feasible on is the sinusoid's sign. A joint's feasible set is then an intersection
//! (or a union) of at most two arcs, and an arm branch's is the intersection of its six
//! joints'.
//!
//! A [`PsiSet`] holds disjoint closed intervals of the circle, sorted; an arc through ±π is
//! two intervals. Storage is inline: no allocation. The intervals are kept in a *slope
//! angle* (a pseudo-angle, see [`slope`]): a monotone function of ψ found from (sin ψ, cos ψ)
//! with one division, so that a sinusoid's roots, which come as sines and cosines, are
//! ordered without an atan2 or an asin each. Only the ends taken are turned back into angles
//! ([`PsiSet::nearest`]). (The solver used these sets until the root search, which needs no
//! set operation, replaced them: 0.84 against 1.1–1.3 µs a cold solve.)

use std::f64::consts::{PI, TAU};

use super::psi_roots::{JointTrig, Sinusoid};
use super::{trig, wrap};

/// The most intervals a set holds. A joint's set has at most 3 (two arcs, one through ±π),
/// and the intersection of sets of a and b intervals has at most a + b − 1: a branch's six
/// joints could in principle give 13, but a joint's feasible arcs on HRP-4 never cut the
/// others' more than twice (`the_sets_of_random_targets_fit`). A set that would overflow
/// keeps its first intervals and is marked `truncated`: the solver then checks every angle
/// it takes from it, as it does anyway.
const MAX_INTERVALS: usize = 6;

/// A set of arm angles: disjoint closed intervals of [−π, π], sorted by their start [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PsiSet {
    n: usize,
    iv: [(f64, f64); MAX_INTERVALS],
    /// Intervals were dropped for want of room.
    pub truncated: bool,
}

impl PsiSet {
    /// No angle.
    pub(super) fn empty() -> Self {
        Self {
            n: 0,
            iv: [(0.0, 0.0); MAX_INTERVALS],
            truncated: false,
        }
    }

    /// Every angle.
    pub(super) fn full() -> Self {
        let mut s = Self::empty();
        s.push(-2.0, 2.0);
        s
    }

    #[inline]
    fn push(&mut self, lo: f64, hi: f64) {
        if self.n == MAX_INTERVALS {
            self.truncated = true;
            return;
        }
        self.iv[self.n] = (lo, hi);
        self.n += 1;
    }

    /// The intervals, in slope angle ([`slope`]; −2 and 2 are −π and π).
    pub(super) fn intervals(&self) -> &[(f64, f64)] {
        &self.iv[..self.n]
    }

    pub(super) fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Whether the set holds the angle `psi` [rad].
    pub(super) fn contains(&self, psi: f64) -> bool {
        let (s, c) = psi.sin_cos();
        let p = slope(s, c);
        self.intervals().iter().any(|&(a, b)| p >= a && p <= b)
    }

    /// The arc counter-clockwise from slope angle `p1` to `p2`, `short` when it is less than
    /// half a turn (a slope angle of exactly 2). A short arc has p2 − p1 in [0, 2) whole or
    /// in [−4, −2) split at ±π, a long one (2, 4] or (−2, 0): only an arc of nearly no length
    /// or of nearly a whole turn, whose ends rounding may swap, lands elsewhere (near 0).
    fn arc(p1: f64, p2: f64, short: bool) -> Self {
        let d = p2 - p1;
        let mut s = Self::empty();
        if short && d > -1.0 {
            s.push(p1.min(p2), p1.max(p2));
        } else if !short && d > 1.0 {
            s.push(p1, p2);
        } else if !short && d >= 0.0 {
            return Self::full();
        } else {
            s.push(-2.0, p2);
            s.push(p1, 2.0);
        }
        s
    }

    /// ({ψ : α sinψ + β cosψ + γ ≥ 0}, {ψ : α sinψ + β cosψ + γ ≤ 0}).
    pub(super) fn signs(alpha: f64, beta: f64, gamma: f64) -> (Self, Self) {
        let r = (alpha * alpha + beta * beta).sqrt();
        if r < 1e-12 {
            return match gamma {
                g if g > 0.0 => (Self::full(), Self::empty()),
                g if g < 0.0 => (Self::empty(), Self::full()),
                _ => (Self::full(), Self::full()),
            };
        }
        let x = -gamma / r;
        if x <= -1.0 {
            return (Self::full(), Self::empty());
        }
        if x >= 1.0 {
            return (Self::empty(), Self::full());
        }
        // α sinψ + β cosψ = r sin(ψ + φ), φ = atan2(β, α): sin(ψ + φ) ≥ x on
        // ψ + φ ∈ [σ, π − σ], σ = asin x, ≤ x on the rest of the circle. The ends as
        // r (sin, cos): with sin σ = x, cos σ = √(1 − x²), r cos φ = α, r sin φ = β,
        // σ − φ and π − σ − φ expand to products, and the slope angle needs no more.
        let cx = ((1.0 - x) * (1.0 + x)).sqrt();
        let start = slope(x * alpha - cx * beta, cx * alpha + x * beta);
        let end = slope(x * alpha + cx * beta, x * beta - cx * alpha);
        // The arc from σ − φ is π − 2σ long: short when x > 0.
        (
            Self::arc(start, end, x > 0.0),
            Self::arc(end, start, x < 0.0),
        )
    }

    /// The angles in both sets.
    #[inline]
    pub(super) fn intersect(&self, other: &Self) -> Self {
        let mut out = Self::empty();
        out.truncated = self.truncated || other.truncated;
        let (a, b) = (self.intervals(), other.intervals());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            let lo = a[i].0.max(b[j].0);
            let hi = a[i].1.min(b[j].1);
            if lo <= hi {
                out.push(lo, hi);
            }
            if a[i].1 < b[j].1 { i += 1 } else { j += 1 }
        }
        out
    }

    /// The angles in either set.
    pub(super) fn union(&self, other: &Self) -> Self {
        let mut out = Self::empty();
        out.truncated = self.truncated || other.truncated;
        let (a, b) = (self.intervals(), other.intervals());
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            let next = if j == b.len() || (i < a.len() && a[i].0 <= b[j].0) {
                i += 1;
                a[i - 1]
            } else {
                j += 1;
                b[j - 1]
            };
            match out.n {
                n if n > 0 && next.0 <= out.iv[n - 1].1 => {
                    out.iv[n - 1].1 = out.iv[n - 1].1.max(next.1);
                }
                _ => out.push(next.0, next.1),
            }
        }
        out
    }

    /// The angle of the set nearest `psi` [rad] along the circle, its distance [rad] and the
    /// interval it is in [rad]; `None` for the empty set.
    pub(super) fn nearest(&self, psi: f64) -> Option<Nearest> {
        let iv = self.intervals();
        if iv.is_empty() {
            return None;
        }
        let (s, c) = trig::sin_cos(psi);
        let p = slope(s, c);
        if let Some(&(lo, hi)) = iv.iter().find(|&&(lo, hi)| p >= lo && p <= hi) {
            return Some(Nearest {
                psi,
                distance: 0.0,
                interval: (angle(lo), angle(hi)),
            });
        }
        // The slope angle is monotone in ψ, so the nearest ends on either side of `p` are
        // the nearest in ψ on either side: the last end below it and the first start above
        // it (round the circle if there is none).
        let below = iv
            .iter()
            .rposition(|&(_, hi)| hi < p)
            .unwrap_or(iv.len().checked_sub(1)?);
        let above = iv.iter().position(|&(lo, _)| lo > p).unwrap_or(0);
        let (b, a) = (angle(iv[below].1), angle(iv[above].0));
        let (db, da) = (wrap(psi - b).abs(), wrap(a - psi).abs());
        Some(if db <= da {
            Nearest {
                psi: b,
                distance: db,
                interval: (angle(iv[below].0), b),
            }
        } else {
            Nearest {
                psi: a,
                distance: da,
                interval: (a, angle(iv[above].1)),
            }
        })
    }
}

/// The slope angle of the direction (cos ψ, sin ψ) · r, r > 0: 1 − cos/(|sin| + |cos|) for
/// sin ≥ 0, cos/(|sin| + |cos|) − 1 below, a monotone map of ψ ∈ (−π, π] onto (−2, 2] that
/// takes a quarter turn to 1 and half a turn to exactly 2.
#[inline]
pub(super) fn slope(s: f64, c: f64) -> f64 {
    let q = c / (s.abs() + c.abs());
    if s >= 0.0 { 1.0 - q } else { q - 1.0 }
}

/// The angle [rad] of a slope angle ([`slope`]'s inverse).
#[inline]
pub(super) fn angle(p: f64) -> f64 {
    // With q = cos/(|sin| + |cos|), |sin|/(|sin| + |cos|) = 1 − |q|.
    if p >= 0.0 {
        let q = 1.0 - p;
        trig::atan2(1.0 - q.abs(), q)
    } else {
        let q = p + 1.0;
        -trig::atan2(1.0 - q.abs(), q)
    }
}

/// The angle of a [`PsiSet`] nearest a preferred one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Nearest {
    /// The angle [rad].
    pub psi: f64,
    /// Its distance from the preferred one along the circle [rad].
    pub distance: f64,
    /// The interval it lies in [rad].
    pub interval: (f64, f64),
}

impl Sinusoid {
    fn signs(self) -> (PsiSet, PsiSet) {
        PsiSet::signs(self.alpha, self.beta, self.gamma)
    }
}

/// The ψ at which θ = atan2(u(ψ), v(ψ)) (branch 0) and θ + π (branch 1) lie within
/// [lo, hi] [rad] (shoulder pitch and yaw, wrist yaw and roll; Eqs. 33, 35, 39, 41).
///
/// With g_L = u cos L − v sin L = |(u, v)| sin(θ − L), θ ∈ [L, L + π] where g_L ≥ 0 and
/// θ ∈ [L − π, L] where g_L ≤ 0. An arc [lo, hi] no longer than π is the intersection of
/// the first for lo and the second for hi; a longer one their union. θ + π is in [lo, hi]
/// where θ is in [lo − π, hi − π]: the same with the signs swapped.
///
/// Only the `wanted` branches are found (the others come back empty): a branch another of
/// its joints already rules out needs no set.
pub(super) fn atan2_joint(
    u: Sinusoid,
    v: Sinusoid,
    limits: &JointTrig,
    wanted: [bool; 2],
) -> [PsiSet; 2] {
    if wanted == [false; 2] {
        return [PsiSet::empty(); 2];
    }
    let Some(((lo, (s_lo, c_lo)), (hi, (s_hi, c_hi)))) = limits.arc else {
        return [PsiSet::full(); 2];
    };
    let g = |s: f64, c: f64| u.scaled(c).minus(v.scaled(s));
    let (above_lo, below_lo) = g(s_lo, c_lo).signs();
    let (above_hi, below_hi) = g(s_hi, c_hi).signs();
    let combine = |a: &PsiSet, b: &PsiSet| {
        if hi - lo <= PI {
            a.intersect(b)
        } else {
            a.union(b)
        }
    };
    let mut out = [PsiSet::empty(); 2];
    if wanted[0] {
        out[0] = combine(&above_lo, &below_hi);
    }
    if wanted[1] {
        out[1] = combine(&below_lo, &above_hi);
    }
    out
}

/// The ψ at which θ = asin(x(ψ)) (branch 0, in [−π/2, π/2]) and π − θ (branch 1, in
/// [π/2, 3π/2] as an angle) lie within [lo, hi] [rad] (shoulder roll, wrist pitch; Eqs. 34,
/// 40). On [−π/2, π/2] the sine increases, so θ ∈ [a, b] ⇔ x ∈ [sin a, sin b]; on
/// [π/2, 3π/2] it decreases, so π − θ ∈ [a, b] ⇔ x ∈ [sin b, sin a].
pub(super) fn asin_joint(x: Sinusoid, limits: &JointTrig) -> [PsiSet; 2] {
    // x ∈ [x_lo, x_hi] (a bound at ±1 constrains nothing).
    let between = |(x_lo, x_hi): (f64, f64)| {
        let mut s = PsiSet::full();
        if x_lo > -1.0 {
            s = s.intersect(&x.plus_const(-x_lo).signs().0);
        }
        if x_hi < 1.0 {
            s = s.intersect(&x.plus_const(-x_hi).signs().1);
        }
        s
    };
    let [b0, p1, p2] = limits.asin;
    let branch0 = b0.map_or(PsiSet::empty(), between);
    let branch1 = match (p1, p2) {
        (Some(a), Some(b)) => between(a).union(&between(b)),
        (Some(a), None) | (None, Some(a)) => between(a),
        (None, None) => PsiSet::empty(),
    };
    [branch0, branch1]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples the circle: the set says ψ is in it exactly where `inside` does, away from
    /// the boundaries.
    fn agrees(set: &PsiSet, inside: impl Fn(f64) -> Option<bool>) {
        for k in 0..3600 {
            let psi = -PI + (k as f64 + 0.5) * TAU / 3600.0;
            if let Some(want) = inside(psi) {
                assert_eq!(set.contains(psi), want, "ψ = {psi}: {set:?}");
            }
        }
    }

    fn value(s: Sinusoid, psi: f64) -> f64 {
        s.alpha * psi.sin() + s.beta * psi.cos() + s.gamma
    }

    /// Away from a boundary (where rounding decides), whether `t` is in [lo, hi].
    fn in_limits(t: f64, lo: f64, hi: f64) -> Option<bool> {
        let d = (wrap(t - lo).abs()).min(wrap(t - hi).abs());
        (d > 1e-6).then_some(t >= lo && t <= hi)
    }

    const SINUSOIDS: [Sinusoid; 4] = [
        Sinusoid {
            alpha: 0.7,
            beta: -0.2,
            gamma: 0.1,
        },
        Sinusoid {
            alpha: -0.1,
            beta: 0.5,
            gamma: -0.45,
        },
        Sinusoid {
            alpha: 0.3,
            beta: 0.3,
            gamma: 0.6,
        },
        Sinusoid {
            alpha: 0.05,
            beta: -0.4,
            gamma: 0.2,
        },
    ];

    #[test]
    fn a_sinusoid_is_nonnegative_on_its_set() {
        for s in SINUSOIDS {
            let (pos, neg) = s.signs();
            agrees(&pos, |psi| {
                let v = value(s, psi);
                (v.abs() > 1e-9).then_some(v >= 0.0)
            });
            agrees(&neg, |psi| {
                let v = value(s, psi);
                (v.abs() > 1e-9).then_some(v <= 0.0)
            });
        }
    }

    #[test]
    fn intersections_and_unions_agree_with_their_parts() {
        for (s, t) in SINUSOIDS.iter().zip(SINUSOIDS.iter().rev()) {
            let (a, b) = (s.signs().0, t.signs().0);
            let clear = |psi: f64| value(*s, psi).abs() > 1e-9 && value(*t, psi).abs() > 1e-9;
            agrees(&a.intersect(&b), |psi| {
                clear(psi).then(|| value(*s, psi) >= 0.0 && value(*t, psi) >= 0.0)
            });
            agrees(&a.union(&b), |psi| {
                clear(psi).then(|| value(*s, psi) >= 0.0 || value(*t, psi) >= 0.0)
            });
        }
    }

    #[test]
    fn joint_sets_match_the_joint_angles() {
        let limits = [
            (-0.5, 1.2),
            (-2.9, 2.9),
            (-3.5, 0.4),
            (0.3, 2.8),
            (-1.0, -0.2),
        ];
        for (u, v) in SINUSOIDS.iter().zip(SINUSOIDS.iter().skip(1)) {
            for (lo, hi) in limits {
                let [b0, b1] = atan2_joint(*u, *v, &JointTrig::new(lo, hi), [true; 2]);
                let theta = |psi: f64| value(*u, psi).atan2(value(*v, psi));
                agrees(&b0, |psi| in_limits(theta(psi), lo, hi));
                agrees(&b1, |psi| in_limits(wrap(theta(psi) + PI), lo, hi));
            }
        }
        for x in SINUSOIDS {
            for (lo, hi) in limits {
                let [b0, b1] = asin_joint(x, &JointTrig::new(lo, hi));
                let theta = |psi: f64| value(x, psi).clamp(-1.0, 1.0).asin();
                agrees(&b0, |psi| in_limits(theta(psi), lo, hi));
                agrees(&b1, |psi| in_limits(wrap(PI - theta(psi)), lo, hi));
            }
        }
    }

    /// The set of angles from `from` counter-clockwise over `len` [rad].
    fn arc_of(from: f64, len: f64) -> PsiSet {
        let ((s1, c1), (s2, c2)) = (from.sin_cos(), (from + len).sin_cos());
        PsiSet::arc(slope(s1, c1), slope(s2, c2), len < PI)
    }

    #[test]
    fn nearest_goes_round_the_circle() {
        let s = arc_of(3.0, 0.5); // [3.0, π] ∪ [−π, 3.5 − 2π]
        assert_eq!(s.intervals().len(), 2);
        let n = s.nearest(-2.5).unwrap();
        assert!((n.psi - (3.5 - TAU)).abs() < 1e-15);
        assert!((n.distance - (-2.5 - (3.5 - TAU))).abs() < 1e-12);
        assert_eq!(s.nearest(3.1).unwrap().distance, 0.0);
        assert!(PsiSet::empty().nearest(0.0).is_none());
        let n = arc_of(-1.0, 0.5).nearest(1.0).unwrap();
        assert!((n.psi - (-0.5)).abs() < 1e-15 && (n.interval.0 - (-1.0)).abs() < 1e-15);
    }

    #[test]
    fn the_slope_angle_is_monotone_and_inverts() {
        let mut last = -2.0;
        for k in 1..=4000 {
            let psi = -PI + k as f64 * TAU / 4000.0;
            let (s, c) = psi.sin_cos();
            let p = slope(3.0 * s, 3.0 * c);
            assert!(p > last, "ψ = {psi}: {p} after {last}");
            assert!((angle(p) - psi).abs() < 1e-14, "ψ = {psi}: {}", angle(p));
            last = p;
        }
        assert_eq!(
            (slope(0.0, 1.0), slope(1.0, 0.0), slope(0.0, -1.0)),
            (0.0, 1.0, 2.0)
        );
    }

    /// Arcs of nearly no length and of nearly a whole turn, at any place round the circle.
    #[test]
    fn arcs_at_the_extremes_keep_their_length() {
        for k in 0..360 {
            let from = -PI + k as f64 * TAU / 360.0;
            for len in [
                1e-13,
                1e-9,
                PI - 1e-12,
                PI,
                PI + 1e-12,
                TAU - 1e-9,
                TAU - 1e-13,
            ] {
                let a = arc_of(from, len);
                let covered: f64 = a
                    .intervals()
                    .iter()
                    .map(|&(lo, hi)| angle(hi) - angle(lo))
                    .sum();
                assert!((covered - len).abs() < 1e-9, "{from} + {len}: {a:?}");
            }
        }
    }
}

//! atan2, asin and sin_cos inlined, within a few ulp of libm at a fraction of its cost (no
//! call, no floating-point environment saved and restored), for the closed-form IK's hot
//! path: the joint angles, the ends of the feasible-ψ arcs ([`super::psi_set`]), the elbow's
//! swing.
//!
//! The methods are Cephes's (S. L. Moshier). `atan2`: atan t, t = |y|/|x|, reduced to
//! |t| ≤ 0.66 by atan t = π/2 − atan(1/t) beyond tan(3π/8) and π/4 + atan((t − 1)/(t + 1))
//! between, then a rational function of degree 4/5 in t². `sin_cos`: the argument reduced to
//! |z| ≤ π/4 by the nearest even multiple of π/4 (π/4 in three parts, exact for the angles
//! met here), then a polynomial of degree 5 in z² for each.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// tan(3π/8).
const T3P8: f64 = 2.414_213_562_373_095;
/// The low bits of π/2 (π/2 − f64(π/2)).
const MOREBITS: f64 = 6.123_233_995_736_766e-17;
const P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];
const Q: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988e2,
    4.328_810_604_912_902e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// atan(t) for |t| ≤ 0.66, less its low bits' correction: the rational function.
#[inline(always)]
fn atan_kernel(t: f64) -> f64 {
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    t * z * p / q + t
}

/// atan2(y, x) ∈ (−π, π] [rad], as `f64::atan2` for finite arguments.
///
/// The reduction of t = |y|/|x| (see the module) made from |y| and |x| directly, so that the
/// quotient and the reduced argument take one division between them: atan t = π/2 −
/// atan(|x|/|y|) beyond tan(3π/8), π/4 + atan((|y| − |x|)/(|y| + |x|)) between.
#[inline]
pub(super) fn atan2(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    let (y0, t, more) = if ay > T3P8 * ax {
        (FRAC_PI_2, -ax / ay, MOREBITS)
    } else if ay <= 0.66 * ax {
        if ax == 0.0 {
            // atan2(±0, +0) = ±0, atan2(±0, −0) = ±π: the cases the arcs never meet.
            return y.atan2(x);
        }
        (0.0, ay / ax, 0.0)
    } else {
        (FRAC_PI_4, (ay - ax) / (ay + ax), 0.5 * MOREBITS)
    };
    // atan(|y|/|x|) ∈ [0, π/2], then the quadrant: π − it for x < 0, the sign of y.
    let a = y0 + (atan_kernel(t) + more);
    let a = if x < 0.0 { PI - a } else { a };
    a.copysign(y)
}

/// asin(x) for x ∈ [−1, 1] [rad].
#[inline]
pub(super) fn asin(x: f64) -> f64 {
    atan2(x, ((1.0 - x) * (1.0 + x)).sqrt())
}

/// π/4 in three parts, the first two with trailing zero bits (Cephes's DP1–DP3).
const DP: [f64; 3] = [
    7.853_981_256_484_985e-1,
    3.774_894_707_930_798e-8,
    2.695_151_429_079_059_5e-15,
];
const SIN: [f64; 6] = [
    1.589_623_015_765_465_7e-10,
    -2.505_074_776_285_780_7e-8,
    2.755_731_362_138_572_5e-6,
    -1.984_126_982_958_954e-4,
    8.333_333_333_322_118e-3,
    -1.666_666_666_666_663e-1,
];
const COS: [f64; 6] = [
    -1.135_853_652_138_768_2e-11,
    2.087_570_084_197_473e-9,
    -2.755_731_417_929_674e-7,
    2.480_158_728_885_170_5e-5,
    -1.388_888_888_887_305_6e-3,
    4.166_666_666_666_659e-2,
];

/// (sin x, cos x), as `f64::sin_cos`.
#[inline]
pub(super) fn sin_cos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    // Beyond a million radians (never a joint or an arm angle) the reduction would lose bits;
    // NaN goes the same way.
    if ax > 1e6 || ax.is_nan() {
        return x.sin_cos();
    }
    let mut j = (ax * (4.0 / PI)) as u64;
    j += j & 1;
    let y = j as f64;
    let z = ((ax - y * DP[0]) - y * DP[1]) - y * DP[2];
    let zz = z * z;
    let horner =
        |c: &[f64; 6]| ((((c[0] * zz + c[1]) * zz + c[2]) * zz + c[3]) * zz + c[4]) * zz + c[5];
    let s = z + z * zz * horner(&SIN);
    let c = 1.0 - 0.5 * zz + zz * zz * horner(&COS);
    // ax = j π/4 + z, j even: the octant's sine and cosine.
    let (sn, cs) = match j & 7 {
        0 => (s, c),
        2 => (c, -s),
        4 => (-s, -c),
        _ => (-c, s),
    };
    (if x < 0.0 { -sn } else { sn }, cs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within 4 ulp of the standard library (of the result, or 4e-16 rad near zero).
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(0.1)
    }

    #[test]
    fn matches_the_standard_library() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let a = -PI + (i as f64 + 0.37) * 2.0 * PI / 200_000.0;
            for r in [1e-6, 0.3, 1.0, 7.0, 1e5] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let (got, want) = (atan2(y, x), y.atan2(x));
                worst = worst.max((got - want).abs());
                assert!(close(got, want), "atan2({y}, {x}) = {got}, std {want}");
            }
            let s = a / PI;
            assert!(close(asin(s), s.asin()), "asin({s})");
        }
        for t in [
            0.0,
            0.66,
            0.660_000_1,
            T3P8,
            T3P8 * 1.000_001,
            1e300,
            -1e-300,
        ] {
            assert!(close(atan2(t, 1.0), t.atan()), "atan({t})");
        }
        for (y, x) in [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
        ] {
            assert_eq!(atan2(y, x), f64::atan2(y, x), "atan2({y}, {x})");
        }
        assert!(worst < 1e-15, "{worst}");
    }

    #[test]
    fn sin_cos_matches_the_standard_library() {
        for i in 0..400_000 {
            let x = -20.0 + (i as f64 + 0.37) * 40.0 / 400_000.0;
            let ((s, c), (ws, wc)) = (sin_cos(x), x.sin_cos());
            assert!(
                (s - ws).abs() <= 2.0 * f64::EPSILON,
                "sin({x}) = {s}, std {ws}"
            );
            assert!(
                (c - wc).abs() <= 2.0 * f64::EPSILON,
                "cos({x}) = {c}, std {wc}"
            );
        }
        for x in [0.0, -0.0, 1e-300, PI, -PI, FRAC_PI_4, 1e6, 3e6, 1e300] {
            let ((s, c), (ws, wc)) = (sin_cos(x), x.sin_cos());
            let tol = |w: f64| 2.0 * f64::EPSILON * w.abs().max(1e-12);
            assert!((s - ws).abs() <= tol(ws), "sin({x}) = {s}, std {ws}");
            assert!((c - wc).abs() <= tol(wc), "cos({x}) = {c}, std {wc}");
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}

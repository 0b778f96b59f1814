//! atan2 and asin inlined, within a few ulp of libm at a fraction of its cost (no call, no
//! floating-point environment saved and restored), for the ends of the feasible-ψ arcs
//! ([`super::psi_set`]), a dozen per arm solve. The joint angles themselves still come from
//! the standard library.
//!
//! The method is Cephes's `atan` (S. L. Moshier): the argument reduced to |t| ≤ 0.66 by
//! atan t = π/2 − atan(1/t) beyond tan(3π/8) and π/4 + atan((t − 1)/(t + 1)) between, then a
//! rational function of degree 4/5 in t².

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

/// atan(t) [rad].
#[inline]
pub(super) fn atan(t: f64) -> f64 {
    let (sign, x) = if t < 0.0 { (-1.0, -t) } else { (1.0, t) };
    let (y0, x, more) = if x > T3P8 {
        (FRAC_PI_2, -1.0 / x, MOREBITS)
    } else if x <= 0.66 {
        (0.0, x, 0.0)
    } else {
        (FRAC_PI_4, (x - 1.0) / (x + 1.0), 0.5 * MOREBITS)
    };
    let z = x * x;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    sign * (y0 + (x * z * p / q + x + more))
}

/// atan2(y, x) ∈ (−π, π] [rad], as `f64::atan2` for finite arguments.
#[inline]
pub(super) fn atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 {
        atan(y / x)
    } else if x < 0.0 {
        let a = atan(y / x);
        if y.is_sign_positive() { a + PI } else { a - PI }
    } else if y > 0.0 {
        FRAC_PI_2
    } else if y < 0.0 {
        -FRAC_PI_2
    } else {
        // atan2(±0, +0) = ±0, atan2(±0, −0) = ±π: the cases the arcs never meet.
        y.atan2(x)
    }
}

/// asin(x) for x ∈ [−1, 1] [rad].
#[inline]
pub(super) fn asin(x: f64) -> f64 {
    atan2(x, ((1.0 - x) * (1.0 + x)).sqrt())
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
            assert!(close(atan(t), t.atan()), "atan({t})");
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
}

//! Numbers in messages: short. A float a user typed comes back as they would write it, the
//! shortest decimal that reads back to the same `f64` (`0.005`, `1e-300`, `1e308`), never the
//! 300 digits of `{}`'s positional form.

use std::fmt;

/// Below this magnitude (and non-zero) a float is written in scientific notation.
const SMALL: f64 = 1e-4;
/// At or above this magnitude a float is written in scientific notation.
const LARGE: f64 = 1e9;

/// An `f64` that displays short: positional between 10⁻⁴ and 10⁹ (`0.005`, `1250`), scientific
/// outside it (`1e-300`, `2.5e12`); both the shortest round-trip digits. NaN and the
/// infinities as `NaN`, `inf`, `-inf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() || (SMALL..LARGE).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// [`Short`] as a string.
pub fn short(v: f64) -> String {
    Short(v).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_numbers_come_back_as_typed() {
        assert_eq!(short(0.005), "0.005");
        assert_eq!(short(1250.0), "1250");
        assert_eq!(short(-0.3), "-0.3");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(1e-300), "1e-300");
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(-2.5e12), "-2.5e12");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(f64::INFINITY), "inf");
        assert_eq!(short(f64::MIN_POSITIVE / 2.0), "1.1125369292536007e-308");
    }

    #[test]
    fn every_float_reads_back_and_stays_short() {
        for v in [
            1e-300,
            3.3e-5,
            0.1 + 0.2,
            123456.789,
            8.9e11,
            f64::MAX,
            -f64::MIN_POSITIVE,
        ] {
            let s = short(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
    }
}

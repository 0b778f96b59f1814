//! When the robot has fallen: a body other than the feet touches the floor, or the waist
//! comes below 0.5 m above it. The same test for `wbc play`, `wbc probe` and `wbc sim stand`.

use crate::plant::Truth;

/// Below this waist height above the floor the robot has fallen [m].
pub const FALLEN_WAIST_HEIGHT_M: f64 = 0.5;

/// A fall: why, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Fall {
    /// What gave it away.
    pub reason: String,
    /// Trajectory time [s].
    pub time_s: f64,
}

/// Why the robot has fallen, if it has: `other_body` is a body other than a foot touching the
/// floor, `waist_height` the waist's height above the floor [m].
pub fn fallen(other_body: Option<&str>, waist_height: f64) -> Option<String> {
    if let Some(name) = other_body {
        Some(format!("body '{name}' touched the floor"))
    } else if waist_height < FALLEN_WAIST_HEIGHT_M {
        Some(format!(
            "waist {waist_height:.3} m above the floor, below {FALLEN_WAIST_HEIGHT_M} m"
        ))
    } else {
        None
    }
}

/// [`fallen`] from a simulation's state, the floor at `floor_z` [m].
pub fn fallen_in(truth: &Truth, floor_z: f64) -> Option<String> {
    fallen(truth.other_body_on_floor, truth.waist.z - floor_z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_on_the_floor_or_a_low_waist_is_a_fall() {
        assert_eq!(fallen(None, 0.7), None);
        assert!(fallen(Some("r_elbow"), 0.7).unwrap().contains("'r_elbow'"));
        assert!(fallen(None, 0.49).unwrap().contains("0.490 m"));
    }
}

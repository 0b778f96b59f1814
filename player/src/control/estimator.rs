//! Where the soles stand in the world (issue 34): the anchors of the leg odometry.
//!
//! The leg odometry ([`super::Controller::measure`]) places the encoders' kinematics so that a
//! standing sole is where it stands, with the IMU's attitude (mc_rtc's KinematicInertial
//! observer, in its spirit). Where it stands was taken to be where the plan put it: a foot
//! that landed 2 mm off its plan then anchored the next step 2 mm off as well, and the swing
//! feedback, correcting the next foot relative to it, carried the error on — the landings of
//! push_walk_10kg drifted 1.9 → 22 mm over eleven steps. Here a foot that touches down is
//! anchored where the odometry of the foot that stood puts it, period after period while both
//! stand (a sole settling under the load slides a few millimetres), and stays there from the
//! other's lift-off while it stands: the odometry, and the swing feedback with it, are in the
//! world's frame.
//! Only what a robot measures: encoders and IMU (no contact sensing beyond the plan's timing).

use wbc_model::ik::Pose;

/// The soles' world poses while they stand.
#[derive(Debug, Clone, PartialEq)]
pub struct Footholds {
    /// Per foot (right, left): where it stands, or stood last [m].
    anchors: [Pose; 2],
    /// Per foot: it has touched down and its anchor is taken from the other foot, until that
    /// one lifts off.
    landing: [bool; 2],
}

impl Footholds {
    /// The feet standing at `feet` (the start, where the plan has them).
    pub fn new(feet: [Pose; 2]) -> Self {
        Self {
            anchors: feet,
            landing: [false; 2],
        }
    }

    /// Foot `f`'s anchor.
    pub fn anchor(&self, f: usize) -> &Pose {
        &self.anchors[f]
    }

    /// The plan's support flags change from `before` to `after`: a foot that touches down is
    /// anchored by the measurements from then on ([`Footholds::land`]), until the other foot
    /// lifts off.
    pub fn support_changed(&mut self, before: [bool; 2], after: [bool; 2]) {
        for f in 0..2 {
            if after[f] && !before[f] {
                self.landing[f] = true;
            }
            if before[f] && !after[f] {
                self.landing[1 - f] = false;
            }
        }
    }

    /// Which of the feet `standing` the odometry may place the robot by: those whose anchor
    /// is known (all of them when none is: both landed at once).
    pub fn usable(&self, standing: [bool; 2]) -> [bool; 2] {
        let known = [0, 1].map(|f| standing[f] && !self.landing[f]);
        if known.iter().any(|k| *k) {
            known
        } else {
            standing
        }
    }

    /// Whether foot `f` waits for its anchor.
    pub fn landing(&self, f: usize) -> bool {
        self.landing[f]
    }

    /// Foot `f`, landing, is at `pose` (by the odometry of the foot that stood).
    pub fn land(&mut self, f: usize, pose: Pose) {
        if pose
            .pos
            .iter()
            .chain(pose.rot.iter())
            .all(|x| x.is_finite())
        {
            self.anchors[f] = pose;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn at(x: f64) -> Pose {
        Pose {
            pos: Vector3::new(x, 0.0, 0.0),
            rot: Matrix3::identity(),
        }
    }

    #[test]
    fn a_foot_that_lands_is_anchored_where_it_settles_and_stays() {
        let mut f = Footholds::new([at(0.0), at(0.1)]);
        assert_eq!(f.usable([true, true]), [true, true]);
        // The right foot lifts, then lands: while both stand only the left counts, and the
        // right's anchor follows the odometry.
        f.support_changed([true, true], [false, true]);
        f.support_changed([false, true], [true, true]);
        assert!(f.landing(0));
        assert_eq!(f.usable([true, true]), [false, true]);
        f.land(0, at(0.152));
        f.land(0, at(0.154));
        // A non-finite estimate keeps the anchor.
        f.land(0, at(f64::NAN));
        assert_eq!(f.anchor(0).pos.x, 0.154);
        // The left lifts: the right stands where it settled and carries the odometry.
        f.support_changed([true, true], [true, false]);
        assert!(!f.landing(0));
        assert_eq!(f.usable([true, false]), [true, false]);
        assert_eq!(f.anchor(0).pos.x, 0.154);
    }
}

//! What the robot does once the plan is abandoned ([`super::guard`]): it stops advancing the
//! plan, unloads the hands and brings the CoM back over the feet, both together. When the
//! guard trips, the robot leans on the object: the hands' force balances the CoM's lean
//! (Eq. 64), so taking the hands away first would drop it forward, and bringing the CoM back
//! first would push it over backwards. So the lean and the hands' push are reduced by the
//! same minimum-jerk fraction s(t): the CoM goes from where it was to the ZMP reference, and
//! each working hand's command from where it was (its encoders' position plus the servo
//! deflection that makes its force) to its encoders' position, then [`RETREAT_M`] back. The
//! force falls with the lean and the ZMP stays where it was. The duration keeps the CoM's
//! acceleration under [`COM_ACC_MAX`] (the ZMP swings by z/g times it). A walking push
//! abandoned in a step puts its swing foot down where it is, in [`LAND_S`]: the plan's sample
//! held as it was would keep the foot in the air for the whole recovery.

use wbc_compiler::profile::min_jerk;
use wbc_compiler::trajectory::{FootRef, Sample};

use super::balance::zmp_reading;
use super::{References, RunError};
use crate::control::{Controller, CycleReport};
use crate::plant::Plant;
use wbc_compiler::balance::ConvexPolygon;

/// How far the working hands end behind the object's face [m].
pub const RETREAT_M: f64 = 0.03;
/// The largest CoM acceleration of the recovery [m/s²].
pub const COM_ACC_MAX: f64 = 0.2;
/// The shortest recovery [s].
const MIN_S: f64 = 1.0;
/// Standing over the feet with the hands free for this long after the unloading ends it [s].
const SETTLE_S: f64 = 0.5;
/// A hand still pressing with more than this after the unloading [N] (the controller's idea
/// of where the object is can be centimetres off once the robot has leaned on it) …
const FREE_N: f64 = 3.0;
/// … backs off further at this speed [m/s], up to [`EXTRA_MAX_M`].
const EXTRA_SPEED: f64 = 0.03;
/// See [`EXTRA_SPEED`] [m].
const EXTRA_MAX_M: f64 = 0.1;
/// The ZMP this close to the support polygon's edge behind the push makes the hands back off
/// faster [m].
const HEEL_MARGIN_M: f64 = 0.02;
/// The longest recovery after the unloading [s].
const AFTER_MAX_S: f64 = 4.0;
/// A foot in the air when the plan is abandoned comes straight down onto the floor in this
/// long [s]: from a 5 cm step height at 0.31 m/s at most (minimum jerk's 1.875 h / T).
pub const LAND_S: f64 = 0.3;

/// References that bring the robot back to standing from where the plan was left.
#[derive(Debug, Clone)]
pub struct Recovery {
    sample: Sample,
    t0: f64,
    duration: f64,
    com0: f64,
    zmp_x: f64,
    /// Per hand: (command at the abort, encoders' position) along x [m], in the plan's frame.
    hands0: [(f64, f64); 2],
    working: [bool; 2],
    sign: f64,
    /// How far the hands backed off beyond [`RETREAT_M`] [m].
    extra: f64,
    /// How long the robot has stood free after the unloading [s].
    free_s: f64,
    polygon: ConvexPolygon,
    min_support_n: f64,
    /// The feet at the abort (`None`: a plan whose feet stay planted).
    feet0: Option<[FootRef; 2]>,
}

impl Recovery {
    /// From the reference `at` (the period just played) with the controller's last report
    /// (where the hands were commanded and measured), `sign` the task's direction (+1 push,
    /// −1 pull).
    pub fn new(at: &Sample, report: &CycleReport, sign: f64, min_support_n: f64) -> Self {
        let com0 = report.com.x;
        let zmp_x = at.zmp.reference[0];
        // Minimum jerk peaks at 10/√3 d/T² of acceleration.
        let d = (zmp_x - com0).abs();
        let duration = (5.7735 * d / COM_ACC_MAX).sqrt().max(MIN_S);
        let working = [0, 1].map(|i| at.hands[i].active && at.hands[i].contact);
        // The controller keeps a released hand's offset from its reference (it lets go in
        // this transition): the references are written net of it.
        let hands0 = [0, 1].map(|i| {
            let offset = if working[i] {
                report.hand_axis[i].x - at.hands[i].pos[0]
            } else {
                0.0
            };
            (
                report.hand_cmd[i].x - offset,
                report.hand_measured[i].x - offset,
            )
        });
        Self {
            sample: *at,
            t0: at.t,
            duration,
            com0,
            zmp_x,
            hands0,
            working,
            sign,
            extra: 0.0,
            free_s: 0.0,
            polygon: ConvexPolygon::default(),
            min_support_n,
            feet0: at.feet,
        }
    }
}

impl References for Recovery {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        Ok(Some(self.sample))
    }

    fn next(&mut self, plant: &dyn Plant, _: &mut Controller) -> Result<Option<Sample>, RunError> {
        let dt = plant.period();
        let elapsed = self.sample.t + dt - self.t0;
        if self.free_s >= SETTLE_S || elapsed > self.duration + AFTER_MAX_S {
            return Ok(None);
        }
        // The ZMP near the edge behind the push: the hands push harder than the lean balances
        // (they press where the controller no longer knows the object to be): back off more.
        let z = zmp_reading(plant, &mut self.polygon, self.min_support_n);
        if let (Some(p), Some(m)) = (z.zmp, z.margin)
            && m < HEEL_MARGIN_M
            && self.sign * (self.zmp_x - p.x) > 0.0
        {
            self.extra = (self.extra + EXTRA_SPEED * dt).min(EXTRA_MAX_M);
        }
        if elapsed >= self.duration {
            let f = plant.wrist_forces_mean();
            let pressing = (0..2).any(|i| self.working[i] && self.sign * f[i].x > FREE_N);
            if pressing {
                self.extra = (self.extra + EXTRA_SPEED * dt).min(EXTRA_MAX_M);
                self.free_s = 0.0;
            } else {
                self.free_s += dt;
            }
        }
        let (b, db, ddb) = min_jerk(elapsed, self.duration);
        let s = &mut self.sample;
        s.t += dt;
        let d = self.zmp_x - self.com0;
        s.com.pos[0] = self.com0 + d * b;
        s.com.vel = [d * db, 0.0, 0.0];
        s.com.acc = [d * ddb, 0.0, 0.0];
        for (i, h) in s.hands.iter_mut().enumerate() {
            h.contact = false;
            if !self.working[i] {
                continue;
            }
            let (_, face) = self.hands0[i];
            let back = -self.sign * RETREAT_M;
            h.pos[0] = face + back * b - self.sign * self.extra;
            h.vel = [back * db, 0.0, 0.0];
            h.acc = [back * ddb, 0.0, 0.0];
        }
        s.feet = self.feet0.map(|f| landed(f, elapsed));
        s.force.planned = 0.0;
        s.force.reference = 0.0;
        s.object.moving = false;
        s.object.velocity = 0.0;
        s.object.acceleration = 0.0;
        Ok(Some(*s))
    }
}

/// The feet `elapsed` [s] after the abort, from `feet0` then: a foot that stands stays, a foot
/// in the air comes straight down to the standing foot's sole height by minimum jerk and
/// stands from [`LAND_S`] on. Both in the air (no walk does that): as they were.
fn landed(feet0: [FootRef; 2], elapsed: f64) -> [FootRef; 2] {
    let Some(floor) = feet0.iter().find(|f| f.support).map(|f| f.pos[2]) else {
        return feet0;
    };
    let (b, db, ddb) = min_jerk(elapsed, LAND_S);
    feet0.map(|mut f| {
        if !f.support {
            let h = f.pos[2] - floor;
            f.pos[2] = floor + h * (1.0 - b);
            f.vel = [0.0, 0.0, -h * db];
            f.acc = [0.0, 0.0, -h * ddb];
            f.support = elapsed >= LAND_S;
        }
        f
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foot(pos: [f64; 3], support: bool) -> FootRef {
        FootRef {
            pos,
            quat: [1.0, 0.0, 0.0, 0.0],
            vel: [0.3, 0.0, 0.1],
            acc: [0.0; 3],
            support,
        }
    }

    #[test]
    fn a_foot_in_the_air_at_the_abort_comes_down_where_it_is_and_stands() {
        let feet0 = [
            foot([0.2, -0.08, 0.04], false),
            foot([0.0, 0.08, 0.0], true),
        ];
        let start = landed(feet0, 0.0);
        assert_eq!(start[0].pos, feet0[0].pos);
        assert!(!start[0].support);
        // It stops moving along the floor at once; the standing foot is left alone.
        assert_eq!(start[0].vel[0], 0.0);
        assert_eq!(start[1], feet0[1]);
        let half = landed(feet0, 0.5 * LAND_S);
        assert!((half[0].pos[2] - 0.02).abs() < 1e-12, "{:?}", half[0]);
        assert!(half[0].vel[2] < 0.0 && !half[0].support);
        let down = landed(feet0, LAND_S);
        assert_eq!(down[0].pos, [0.2, -0.08, 0.0]);
        assert!(down[0].support && down[0].vel[2].abs() < 1e-12);
        assert_eq!(landed(feet0, 10.0)[0], down[0]);
    }

    #[test]
    fn standing_feet_stay_as_they_were() {
        let both = [foot([0.0, -0.08, 0.0], true), foot([0.0, 0.08, 0.0], true)];
        assert_eq!(landed(both, 0.1), both);
        let flying = [
            foot([0.0, -0.08, 0.1], false),
            foot([0.0, 0.08, 0.1], false),
        ];
        assert_eq!(landed(flying, 0.1), flying);
    }
}

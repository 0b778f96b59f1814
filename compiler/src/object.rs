//! The object's planned state along x under the hands' force: Coulomb friction (Eqs. 63–65),
//! and where the object comes to rest.

use crate::task::TaskSpec;
use crate::timeline::Timeline;
use crate::trajectory::ObjectRef;

/// The deceleration at which the hands stop a frictionless object at its distance [m/s²].
const BRAKE_MPS2: f64 = 2.0;

/// The object's planned state along x: displacement [m], speed [m/s], whether it slides,
/// whether the hands hold it at the planned distance.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ObjectState {
    pub(crate) s: f64,
    pub(crate) v: f64,
    pub(crate) moving: bool,
    held: bool,
}

impl ObjectState {
    /// The `/object` message of this state, at acceleration `a` [m/s²] and `hinge_angle`
    /// [rad] along a door's arc.
    pub(crate) fn reference(&self, a: f64, hinge_angle: f64) -> ObjectRef {
        ObjectRef {
            displacement: self.s,
            velocity: self.v,
            acceleration: a,
            moving: self.moving,
            hinge_angle,
        }
    }

    /// The object's acceleration at `t` [s] under the planned hand force `f_planned` [N]
    /// (Eqs. 63–65), Coulomb friction with static = dynamic μ: at rest until the planned force
    /// reaches F_max, then a = (F − μ M g sgn v) / M until it stops again.
    pub(crate) fn acceleration(
        &mut self,
        spec: &TaskSpec,
        tl: &Timeline,
        t: f64,
        f_planned: f64,
    ) -> f64 {
        let o = &spec.object;
        let sign = spec.kind.sign();
        let in_contact = t >= tl.contact;
        let in_straight = in_contact && t < tl.move_end.max(tl.breakaway);
        let mut a = 0.0;
        if in_contact && t < tl.release_end {
            if !self.moving
                && !self.held
                && sign * f_planned >= o.breakaway_force() * (1.0 - 1e-12)
                && in_straight
            {
                self.moving = true;
            }
            if self.moving {
                a = (f_planned - sign * o.sliding_force()) / o.mass_kg; // Eq. (65)
                if o.friction == 0.0 {
                    a = self.braked(spec, a);
                }
            }
        } else if self.moving {
            // Released, it slides on until friction stops it.
            a = -sign * o.sliding_force() / o.mass_kg;
        }
        a
    }

    /// A frictionless object's acceleration `a` [m/s²], braked by the hands that hold it so
    /// that it comes to rest at the planned distance: from where stopping at
    /// [`BRAKE_MPS2`] takes all the distance left, the constant deceleration v² / (2 d) that
    /// stops it there. Nothing else would: the fridge door, let go by its latch at 14.7 N,
    /// reached the distance at 0.28 m/s and was stopped within one sample.
    fn braked(&self, spec: &TaskSpec, a: f64) -> f64 {
        let sign = spec.kind.sign();
        let (v, left) = (sign * self.v, spec.phases.distance_m - sign * self.s);
        if v > 0.0 && left > 0.0 && v * v >= 2.0 * BRAKE_MPS2 * left {
            -sign * v * v / (2.0 * left)
        } else {
            a
        }
    }

    /// One period of `dt` [s] at acceleration `a` [m/s²].
    pub(crate) fn advance(&mut self, spec: &TaskSpec, a: f64, dt: f64) {
        let sign = spec.kind.sign();
        if self.moving && sign * (self.v + a * dt) <= 0.0 && sign * a < 0.0 {
            // Friction stops it within this period: it comes to rest where v reaches 0.
            self.s += -self.v * self.v / (2.0 * a);
            self.v = 0.0;
            self.moving = false;
        } else {
            self.s += self.v * dt + 0.5 * a * dt * dt;
            self.v += a * dt;
        }
        if self.moving && spec.object.friction == 0.0 && sign * self.s >= spec.phases.distance_m {
            // The hands hold a frictionless object (a door the latch let go) at the planned
            // distance: nothing else would stop it. Objects with friction stop by themselves.
            self.s = sign * spec.phases.distance_m;
            self.v = 0.0;
            self.moving = false;
            self.held = true;
        }
    }
}

/// Where the object comes to rest [m] under the planned force at each sample (`None` before
/// the contact), with the same dynamics as the plan's object.
pub(crate) fn object_rest(
    spec: &TaskSpec,
    tl: &Timeline,
    forces: impl Iterator<Item = Option<f64>>,
) -> f64 {
    let mut obj = ObjectState::default();
    for (k, f) in forces.enumerate() {
        let a = obj.acceleration(spec, tl, k as f64 * spec.dt_s, f.unwrap_or(0.0));
        obj.advance(spec, a, spec.dt_s);
    }
    obj.s
}

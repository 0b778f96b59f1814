//! A push's timeline: the phase boundaries (approach, preload, move, arc, release, hold), and
//! the distance the move covers so that the object comes to rest at the task's distance.

use std::f64::consts::PI;

use crate::task::{G, TaskSpec};
use crate::trajectory::Phase;

/// How far an object sliding at `v0` [m/s] at the move's end goes on [m] while the release
/// ramps the force μ M g cos(π t / (2 t_release)) down (Eq. 63 with a = (F − μ M g) / M),
/// then slides free until friction stops it.
fn release_slide(spec: &TaskSpec, v0: f64) -> f64 {
    const STEPS: usize = 4000;
    let (mu_g, t_r) = (spec.object.friction * G, spec.phases.release_s);
    let h = t_r / STEPS as f64;
    let (mut s, mut v) = (0.0, v0);
    for k in 0..STEPS {
        if v <= 0.0 {
            return s;
        }
        // Midpoint rule on the release's deceleration μ g (1 − cos).
        let a = mu_g * ((PI / (2.0 * t_r) * (k as f64 + 0.5) * h).cos() - 1.0);
        let v1 = (v + a * h).max(0.0);
        s += 0.5 * (v + v1) * h;
        v = v1;
    }
    s + v * v / (2.0 * mu_g)
}

/// Where the object comes to rest [m] when the move covers `cruise_m` [m] under the reference
/// force.
pub(crate) fn rest_after_cruise(spec: &TaskSpec, cruise_m: f64) -> f64 {
    let move_s = spec.phases.move_s;
    cruise_m + release_slide(spec, cruise_m / (move_s - 0.125 * move_s))
}

/// The distance the move covers [m] so that the object comes to rest at `phases.distance_m`
/// after the release's slide (solved by bisection; the slide grows with the cruise speed). A
/// frictionless object is held at the distance instead and cruises all of it; so does a door
/// (its straight part ends at the unlatching).
fn cruise_distance(spec: &TaskSpec) -> f64 {
    let d = spec.phases.distance_m;
    if spec.object.friction <= 0.0 || spec.arc.is_some() {
        return d;
    }
    let (mut lo, mut hi) = (0.0, d);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if rest_after_cruise(spec, mid) > d {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

/// The phase boundaries [s].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Timeline {
    pub(crate) contact: f64,
    pub(crate) breakaway: f64,
    pub(crate) move_end: f64,
    pub(crate) arc_end: f64,
    pub(crate) release_end: f64,
    pub(crate) end: f64,
    /// The distance the move covers, [`cruise_distance`] [m].
    pub(crate) cruise_m: f64,
}

impl Timeline {
    pub(crate) fn new(spec: &TaskSpec) -> Self {
        let p = &spec.phases;
        let contact = p.approach_s;
        let breakaway = contact + spec.object.t_max_s;
        let move_end = breakaway + p.move_s;
        let arc_end = move_end + spec.arc.as_ref().map_or(0.0, |a| a.duration_s);
        let release_end = arc_end + p.release_s;
        Self {
            contact,
            breakaway,
            move_end,
            arc_end,
            release_end,
            end: release_end + p.hold_s,
            cruise_m: cruise_distance(spec),
        }
    }

    pub(crate) fn phases(&self, arc: bool) -> Vec<Phase> {
        let mut v = vec![
            ("approach", 0.0, self.contact),
            ("preload", self.contact, self.breakaway),
            ("move", self.breakaway, self.move_end),
        ];
        if arc {
            v.push(("arc", self.move_end, self.arc_end));
        }
        v.push(("release", self.arc_end, self.release_end));
        if self.end > self.release_end {
            v.push(("hold", self.release_end, self.end));
        }
        v.into_iter()
            .map(|(n, s, e)| Phase {
                name: n.to_string(),
                start: s,
                end: e,
            })
            .collect()
    }
}

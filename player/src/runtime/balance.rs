//! Balance as the robot measures it: the ZMP from the foot force/torque sensors and its
//! margin inside the support polygon, and the generalized ZMP (Harada et al. 2006) with the
//! pressing hands as contacts, the CoM's acceleration by a second difference.

use std::collections::VecDeque;

use nalgebra::{Vector2, Vector3};
use wbc_compiler::balance::{
    Contact, ConvexPolygon, GzmpInput, GzmpMargin, MarginScratch, RegionOptions, gzmp_margin,
    zmp_on_plane,
};

use crate::plant::Sensors;

/// Below this total vertical ground force the feet are taken as unloaded [N].
pub const MIN_SUPPORT_FORCE_N: f64 = 1.0;

/// The ZMP is read while the feet carry at least this share of the robot's weight (less: the
/// robot is in the air, or lying on something).
pub const MIN_SUPPORT_SHARE: f64 = 0.1;

/// The second difference of a signal over 2 × lag samples: its acceleration, once it has
/// seen 2 lag + 1 samples.
#[derive(Debug, Clone)]
pub struct SecondDifference<T> {
    history: VecDeque<T>,
    lag: usize,
    lag_s: f64,
}

impl<T> SecondDifference<T>
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>
        + std::ops::Div<f64, Output = T>,
{
    /// Over `lag` samples of `dt` [s] either side.
    pub fn new(lag: usize, dt: f64) -> Self {
        Self {
            history: VecDeque::with_capacity(2 * lag + 2),
            lag,
            lag_s: lag as f64 * dt,
        }
    }

    /// Over the samples closest to `span_s` [s] either side (at least one) of `dt` [s].
    pub fn spanning(span_s: f64, dt: f64) -> Self {
        Self::new((span_s / dt).round().max(1.0) as usize, dt)
    }

    /// Adds a sample; the acceleration centred `lag` samples back, once there are enough.
    pub fn push(&mut self, x: T) -> Option<T> {
        self.history.push_back(x);
        if self.history.len() > 2 * self.lag + 1 {
            self.history.pop_front();
        }
        self.acceleration()
    }

    /// The acceleration centred `lag` samples back, once there are enough samples.
    pub fn acceleration(&self) -> Option<T> {
        let (h, l) = (&self.history, self.lag);
        (h.len() == 2 * l + 1).then(|| (h[2 * l] - h[l] * 2.0 + h[0]) / (self.lag_s * self.lag_s))
    }
}

/// The ZMP from the foot sensors and where it lies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZmpReading {
    /// Total vertical force on the feet [N].
    pub support_n: f64,
    /// The ZMP on the floor (x, y) [m], when the feet carry the weight asked for.
    pub zmp: Option<Vector2<f64>>,
    /// Its signed distance inside the support polygon [m]; −∞ when loaded feet give no
    /// polygon (no sole flat on the floor).
    pub margin: Option<f64>,
}

/// Reads the ZMP of `plant` when its feet carry at least `min_support_n` [N], with the support
/// polygon written into `polygon`.
pub fn zmp_reading(
    plant: &dyn Sensors,
    polygon: &mut ConvexPolygon,
    min_support_n: f64,
) -> ZmpReading {
    let w = plant.foot_wrenches();
    let support_n = w.iter().map(|w| w.force.z).sum();
    let mut out = ZmpReading {
        support_n,
        zmp: None,
        margin: None,
    };
    if support_n >= min_support_n
        && let Ok(zmp) = zmp_on_plane(&w, plant.floor_height(), MIN_SUPPORT_FORCE_N)
    {
        out.zmp = Some(zmp);
        out.margin = Some(match plant.support_polygon(polygon) {
            Ok(_) => polygon.signed_distance(&zmp),
            Err(_) => f64::NEG_INFINITY,
        });
    }
    out
}

/// The ZMP from the foot sensors alone [m], when the feet carry at least `min_support_n` [N]
/// (what the stabilizer reads; [`zmp_reading`] also places it in the support polygon).
pub fn measured_zmp(plant: &dyn Sensors, min_support_n: f64) -> Option<Vector2<f64>> {
    let w = plant.foot_wrenches();
    let support_n: f64 = w.iter().map(|w| w.force.z).sum();
    (support_n >= min_support_n)
        .then(|| zmp_on_plane(&w, plant.floor_height(), MIN_SUPPORT_FORCE_N).ok())
        .flatten()
}

/// The generalized ZMP of a motion, its CoM acceleration by a second difference over
/// 2 × 25 ms.
#[derive(Debug, Clone)]
pub struct GzmpTracker {
    com: SecondDifference<Vector3<f64>>,
    contacts: Vec<Contact>,
    scratch: MarginScratch,
}

impl GzmpTracker {
    /// For a motion sampled every `dt` [s].
    pub fn new(dt: f64) -> Self {
        Self {
            com: SecondDifference::spanning(0.025, dt),
            contacts: Vec::with_capacity(12),
            scratch: MarginScratch::default(),
        }
    }

    /// Adds the CoM of this cycle [m].
    pub fn push(&mut self, com: Vector3<f64>) {
        self.com.push(com);
    }

    /// Whether the CoM's acceleration is known (enough cycles seen).
    pub fn ready(&self) -> bool {
        self.com.acceleration().is_some()
    }

    /// The GZMP, whether the robot is balanced and its margin ([`gzmp_margin`]), once the CoM's acceleration is known: the support polygon's
    /// vertices on the floor at `floor_z` [m] and `hands` (point, inward normal of the surface
    /// they press on) as the contacts; the robot of `mass` [kg] at its CoM `p_g` [m], L̇_G
    /// taken as 0, gravity `g` [m/s²]. `None` when the analysis fails (a degenerate hull).
    pub fn analyze(
        &mut self,
        polygon: &ConvexPolygon,
        floor_z: f64,
        hands: impl Iterator<Item = (Vector3<f64>, Vector3<f64>)>,
        mass: f64,
        p_g: Vector3<f64>,
        g: f64,
    ) -> Option<GzmpMargin> {
        let p_g_ddot = self.com.acceleration()?;
        self.contacts.clear();
        self.contacts.extend(
            polygon
                .vertices()
                .iter()
                .map(|v| Contact::floor(Vector3::new(v.x, v.y, floor_z))),
        );
        self.contacts
            .extend(hands.map(|(point, normal)| Contact { point, normal }));
        let input = GzmpInput {
            mass,
            p_g,
            p_g_ddot,
            l_dot_g: Vector3::zeros(),
            gravity: g,
        };
        let opts = RegionOptions {
            floor_z,
            ..RegionOptions::default()
        };
        gzmp_margin(&self.contacts, &input, &opts, &mut self.scratch).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_second_difference_of_a_parabola_is_its_acceleration() {
        let dt = 0.005;
        let mut d = SecondDifference::spanning(0.025, dt);
        let mut last = None;
        for k in 0..20 {
            let t = k as f64 * dt;
            last = d.push(0.5 * 3.0 * t * t);
            if k < 10 {
                assert!(last.is_none());
            }
        }
        assert!((last.unwrap() - 3.0).abs() < 1e-9);
    }
}

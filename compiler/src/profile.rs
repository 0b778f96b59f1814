//! Time profiles: the minimum-jerk blend that the CoM, the hands, the swing feet and the
//! door's arc follow from rest to rest.

/// Minimum-jerk blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ over `duration`: (s, ds/dt, d²s/dt²).
pub fn min_jerk(t: f64, duration: f64) -> (f64, f64, f64) {
    let tau = (t / duration).clamp(0.0, 1.0);
    if t <= 0.0 || t >= duration {
        return (tau, 0.0, 0.0);
    }
    let (t2, t3) = (tau * tau, tau * tau * tau);
    let s = 10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2;
    let ds = (30.0 * t2 - 60.0 * t3 + 30.0 * t3 * tau) / duration;
    let dds = (60.0 * tau - 180.0 * t2 + 120.0 * t3) / (duration * duration);
    (s, ds, dds)
}

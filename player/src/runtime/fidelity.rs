//! How faithfully a play delivers its plan (issue 15): the force the hands deliver against the
//! force the CoM's lean balances (Eq. 64), its chatter, the measured ZMP against the plan's,
//! and the distance the object travels. Accumulated cycle by cycle, allocation-free.

/// The window of the centred moving mean the chatter is measured about: 11 samples at 5 ms
/// span 50 ms, ±25 ms about the sample they judge (a trailing mean would count half a
/// window's worth of a ramp as chatter: 0.3 N on push_box_10kg's preload).
pub const CHATTER_WINDOW: usize = 11;

/// The numbers of a play [N], [m], [1]; `None` where the play had no contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FidelityNumbers {
    /// RMS of (measured − planned) summed hand force during contact [N].
    pub force_tracking_rms_n: Option<f64>,
    /// Measured over planned hand force, summed over the contact [1].
    pub force_ratio: Option<f64>,
    /// Per-hand standard deviation of the wrist force (as the controller reads it, averaged
    /// over each period) about its own centred 50 ms moving mean during contact, the larger
    /// hand's [N].
    pub force_chatter_n: Option<f64>,
    /// RMS distance of the measured ZMP (foot sensors) from the plan's ZMP during contact [m].
    pub zmp_tracking_rms_m: Option<f64>,
    /// Largest such distance [m].
    pub zmp_deviation_max_m: Option<f64>,
    /// Object displacement over the task's distance [1] (none along a door's arc).
    pub distance_ratio: Option<f64>,
}

/// A centred moving mean over [`CHATTER_WINDOW`] values.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Window {
    values: [f64; CHATTER_WINDOW],
    n: usize,
    next: usize,
}

impl Window {
    /// Adds `x`; once full, the window's middle value's deviation from the window's mean.
    fn push(&mut self, x: f64) -> Option<f64> {
        self.values[self.next] = x;
        self.next = (self.next + 1) % CHATTER_WINDOW;
        self.n = (self.n + 1).min(CHATTER_WINDOW);
        (self.n == CHATTER_WINDOW).then(|| {
            let mean = self.values.iter().sum::<f64>() / CHATTER_WINDOW as f64;
            // The oldest value sits at `next`; the middle one half a window later.
            self.values[(self.next + CHATTER_WINDOW / 2) % CHATTER_WINDOW] - mean
        })
    }

    fn clear(&mut self) {
        self.n = 0;
    }
}

/// The accumulator.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Fidelity {
    contact_cycles: u64,
    force_err_sq: f64,
    measured_sum: f64,
    planned_sum: f64,
    windows: [Window; 2],
    chatter_sq: [f64; 2],
    chatter_n: [u64; 2],
    zmp_cycles: u64,
    zmp_err_sq: f64,
    zmp_err_max: f64,
    moved: f64,
    planned_distance: f64,
}

impl Fidelity {
    /// One cycle: per hand (right, left) whether it works on the object now and its force
    /// along the task direction [N]; the planned force along it [N]; the measured and the
    /// planned ZMP [m] (the measured when the feet carry the robot); the object's measured
    /// displacement and the task's distance (0: none) [m].
    pub fn push(
        &mut self,
        hands: [(bool, f64); 2],
        planned_n: f64,
        zmp: Option<([f64; 2], [f64; 2])>,
        (moved, planned_distance): (f64, f64),
    ) {
        self.moved = moved;
        self.planned_distance = planned_distance;
        let contact = hands.iter().any(|h| h.0);
        for (i, (working, f)) in hands.into_iter().enumerate() {
            if !working {
                self.windows[i].clear();
                continue;
            }
            if let Some(dev) = self.windows[i].push(f) {
                self.chatter_sq[i] += dev.powi(2);
                self.chatter_n[i] += 1;
            }
        }
        if !contact {
            return;
        }
        let measured: f64 = hands.iter().filter(|h| h.0).map(|h| h.1).sum();
        self.contact_cycles += 1;
        self.force_err_sq += (measured - planned_n).powi(2);
        self.measured_sum += measured;
        self.planned_sum += planned_n;
        if let Some((m, p)) = zmp {
            let d = (m[0] - p[0]).hypot(m[1] - p[1]);
            self.zmp_cycles += 1;
            self.zmp_err_sq += d * d;
            self.zmp_err_max = self.zmp_err_max.max(d);
        }
    }

    /// The numbers so far.
    pub fn numbers(&self) -> FidelityNumbers {
        let n = self.contact_cycles as f64;
        let some = |c: u64, v: f64| (c > 0).then_some(v);
        let chatter = (0..2)
            .filter(|&i| self.chatter_n[i] > 0)
            .map(|i| (self.chatter_sq[i] / self.chatter_n[i] as f64).sqrt())
            .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))));
        FidelityNumbers {
            force_tracking_rms_n: some(self.contact_cycles, (self.force_err_sq / n).sqrt()),
            force_ratio: (self.contact_cycles > 0 && self.planned_sum.abs() > 1e-9)
                .then(|| self.measured_sum / self.planned_sum),
            force_chatter_n: chatter,
            zmp_tracking_rms_m: some(
                self.zmp_cycles,
                (self.zmp_err_sq / self.zmp_cycles as f64).sqrt(),
            ),
            zmp_deviation_max_m: some(self.zmp_cycles, self.zmp_err_max),
            distance_ratio: (self.planned_distance.abs() > 1e-9)
                .then(|| self.moved / self.planned_distance),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_faithful_play_scores_one_and_a_chattering_one_shows_it() {
        let mut f = Fidelity::default();
        for k in 0..200 {
            let planned = 10.0 + 0.01 * k as f64;
            let z = Some(([0.01, 0.0], [0.0, 0.0]));
            f.push(
                [(true, planned / 2.0), (true, planned / 2.0)],
                planned,
                z,
                (0.1, 0.1),
            );
        }
        let n = f.numbers();
        assert!((n.force_ratio.unwrap() - 1.0).abs() < 1e-12);
        assert!(n.force_tracking_rms_n.unwrap() < 1e-12);
        // A ramp is no chatter about a centred mean.
        assert!(n.force_chatter_n.unwrap() < 1e-12, "{n:?}");
        assert!((n.zmp_deviation_max_m.unwrap() - 0.01).abs() < 1e-12);
        assert_eq!(n.distance_ratio, Some(1.0));
        // ±2 N alternating about 5 N per hand: a chatter of about 2 N, a force ratio of 1.
        let mut f = Fidelity::default();
        for k in 0..200 {
            let s = if k % 2 == 0 { 2.0 } else { -2.0 };
            f.push([(true, 5.0 + s), (true, 5.0 - s)], 10.0, None, (0.05, 0.1));
        }
        let n = f.numbers();
        // (2 + 2/11: the window's middle value has the minority sign of its 11.)
        assert!(
            (n.force_chatter_n.unwrap() - 2.0 * 12.0 / 11.0).abs() < 1e-9,
            "{n:?}"
        );
        assert!((n.force_ratio.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(n.zmp_tracking_rms_m, None);
        assert_eq!(n.distance_ratio, Some(0.5));
        assert_eq!(Fidelity::default().numbers().force_ratio, None);
    }
}

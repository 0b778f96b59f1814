//! When a play must stop following its plan: the robot's own signals say the plan asks for
//! more than it can do — a leg whose target is out of reach (the base running ahead of the
//! feet), a hand far short of its target, the ZMP riding the sole's edge (a foot rolling onto
//! its toe or heel). Each for longer than a few cycles: a single cycle is a blip, a run of
//! them is the start of a fall (a waist that jumps as the legs run out, a lunge).
//!
//! The reach tolerances are the plan-to-play contract's too (`crate::contract`): what the
//! dry run refuses at compile time is what the guard stops at run time.

use crate::rmc::StepReport;

/// How far a leg's target may be beyond reach [m]: the CoM feedback absorbs a few
/// millimetres; more is the base running ahead of the feet, which ends in a lunge (measured
/// on random push tasks: every plan with a leg 13 mm or more out of reach fell or stood on a
/// toe for seconds).
pub const LEG_REACH_TOLERANCE_M: f64 = 0.005;
/// How far an arm's target may be beyond reach before the object gives way [m]: a hand that
/// cannot reach the object's face cannot build up the force that the CoM's lean balances.
pub const ARM_REACH_TOLERANCE_M: f64 = 0.01;
/// How far an arm may fall short once the object slides [m]: the object then travels less
/// than planned; farther is no longer the push that was planned (random push tasks fall
/// short by up to 87 mm at the end of long pushes and play fine).
pub const ARM_SHORT_LIMIT_M: f64 = 0.1;

/// The guard's thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardOptions {
    /// Consecutive cycles a leg's target may be more than [`LEG_REACH_TOLERANCE_M`] out of
    /// reach [cycles].
    pub leg_cycles: u32,
    /// Consecutive cycles a hand may be more than [`ARM_SHORT_LIMIT_M`] short of its target
    /// [cycles].
    pub arm_cycles: u32,
    /// How long the ZMP may stay within `zmp_edge_m` of the support polygon's edge [s].
    pub zmp_edge_s: f64,
    /// "At the edge": closer than this [m].
    pub zmp_edge_m: f64,
}

impl Default for GuardOptions {
    fn default() -> Self {
        Self {
            leg_cycles: 3,
            arm_cycles: 4,
            zmp_edge_s: 0.3,
            zmp_edge_m: 0.002,
        }
    }
}

/// Counts the runs of limited cycles.
#[derive(Debug, Clone)]
pub struct Guard {
    opts: GuardOptions,
    dt: f64,
    legs: u32,
    arms: u32,
    edge: u32,
}

impl Guard {
    /// A guard for a loop of period `dt` [s].
    pub fn new(opts: GuardOptions, dt: f64) -> Self {
        Self {
            opts,
            dt,
            legs: 0,
            arms: 0,
            edge: 0,
        }
    }

    /// One cycle: the RMC's `report` and the measured ZMP margin [m]; why the play must stop,
    /// when it must.
    pub fn check(&mut self, report: &StepReport, zmp_margin: Option<f64>) -> Option<String> {
        let bump = |n: &mut u32, on: bool| *n = if on { *n + 1 } else { 0 };
        let r = &report.out_of_reach_m;
        bump(&mut self.legs, r[0].max(r[1]) > LEG_REACH_TOLERANCE_M);
        bump(&mut self.arms, r[2].max(r[3]) > ARM_SHORT_LIMIT_M);
        bump(
            &mut self.edge,
            zmp_margin.is_some_and(|m| m < self.opts.zmp_edge_m),
        );
        let ms = |n: u32| n as f64 * self.dt * 1e3;
        if self.legs >= self.opts.leg_cycles {
            Some(format!(
                "the legs could not follow the plan's lean (a leg's target more than {:.0} mm \
                 out of reach for {:.0} ms)",
                LEG_REACH_TOLERANCE_M * 1e3,
                ms(self.legs)
            ))
        } else if self.arms >= self.opts.arm_cycles {
            Some(format!(
                "a hand fell more than {:.0} mm short of its target for {:.0} ms",
                ARM_SHORT_LIMIT_M * 1e3,
                ms(self.arms)
            ))
        } else if self.edge as f64 * self.dt >= self.opts.zmp_edge_s - 1e-9 {
            Some(format!(
                "the ZMP stayed within {:.0} mm of the sole's edge for {:.2} s",
                self.opts.zmp_edge_m * 1e3,
                self.edge as f64 * self.dt
            ))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_blip_passes_a_run_stops() {
        let mut g = Guard::new(GuardOptions::default(), 0.005);
        let limited = StepReport {
            out_of_reach_m: [0.02, 0.0, 0.0, 0.0],
            ..StepReport::default()
        };
        let fine = StepReport::default();
        assert!(g.check(&limited, Some(0.05)).is_none());
        assert!(g.check(&fine, Some(0.05)).is_none());
        assert!(g.check(&limited, Some(0.05)).is_none());
        assert!(g.check(&limited, Some(0.05)).is_none());
        let why = g
            .check(&limited, Some(0.05))
            .expect("three cycles in a row");
        assert!(why.contains("legs") && why.contains("15 ms"), "{why}");
        let mut g = Guard::new(GuardOptions::default(), 0.005);
        for _ in 0..59 {
            assert!(g.check(&fine, Some(0.001)).is_none());
        }
        let why = g.check(&fine, Some(0.001)).expect("0.3 s at the edge");
        assert!(why.contains("0.30 s"), "{why}");
    }
}

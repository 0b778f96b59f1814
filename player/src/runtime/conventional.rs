//! The conventional method the thesis compares the fridge against (§6.2.2, Figs. 21–22): the
//! hands and feet follow the plan, the CoM does not lean for the force. The plan's CoM x is
//! replaced by a minimum-jerk move from where it starts to the ZMP reference over the approach,
//! then held there; its y and z (the stance centre and the task's height, which do not depend
//! on the force) and everything else stay the plan's.

use wbc_compiler::profile::min_jerk;
use wbc_compiler::trajectory::Sample;

use super::{Cycle, References, RunError};
use crate::control::Controller;
use crate::plant::Plant;

/// `inner`'s samples with the CoM held over the ZMP reference.
pub struct FixedCom<'a> {
    inner: &'a mut dyn References,
    /// The approach's duration [s].
    approach_s: f64,
    /// The CoM x at the start [m].
    x0: Option<f64>,
}

impl<'a> FixedCom<'a> {
    /// `inner` with the CoM moved over the ZMP reference during the approach of `approach_s`
    /// [s], then held.
    pub fn new(inner: &'a mut dyn References, approach_s: f64) -> Self {
        Self {
            inner,
            approach_s,
            x0: None,
        }
    }

    fn fixed(&mut self, mut s: Sample) -> Sample {
        let x0 = *self.x0.get_or_insert(s.com.pos[0]);
        let x1 = s.zmp.reference[0];
        let (b, db, ddb) = min_jerk(s.t, self.approach_s);
        s.com.pos[0] = x0 + (x1 - x0) * b;
        s.com.vel[0] = (x1 - x0) * db;
        s.com.acc[0] = (x1 - x0) * ddb;
        s
    }
}

impl References for FixedCom<'_> {
    fn first(&mut self) -> Result<Option<Sample>, RunError> {
        Ok(self.inner.first()?.map(|s| self.fixed(s)))
    }

    fn next(
        &mut self,
        plant: &dyn Plant,
        controller: &mut Controller,
    ) -> Result<Option<Sample>, RunError> {
        Ok(self.inner.next(plant, controller)?.map(|s| self.fixed(s)))
    }

    fn after_cycle(&mut self, plant: &dyn Plant, cycle: &Cycle) {
        self.inner.after_cycle(plant, cycle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbc_compiler::compile::Plan;

    struct Nothing;

    impl References for Nothing {
        fn first(&mut self) -> Result<Option<Sample>, RunError> {
            Ok(None)
        }
        fn next(&mut self, _: &dyn Plant, _: &mut Controller) -> Result<Option<Sample>, RunError> {
            Ok(None)
        }
    }

    #[test]
    fn the_com_goes_over_the_zmp_reference_and_stays() {
        let task = wbc_compiler::TaskSource::from_text(
            wbc_compiler::bundled::PUSH_BOX_10KG,
            "push_box_10kg.toml",
            std::path::Path::new("."),
        );
        let compiled = wbc_compiler::compile(&task, &Default::default()).unwrap();
        let Plan::Motion(m) = compiled.plan else {
            panic!("a push")
        };
        let (spec, traj) = (&m.spec, &m.traj);
        let mut inner = Nothing;
        let mut f = FixedCom::new(&mut inner, spec.phases.approach_s);
        let first = f.fixed(traj.samples[0]);
        assert_eq!(first.com.pos, traj.samples[0].com.pos);
        // Mid-push the plan leans 0.1 m ahead of the ZMP reference; the fixed CoM does not.
        let push = traj.samples.iter().find(|s| s.t >= 4.8).copied().unwrap();
        assert!(push.com.pos[0] - push.zmp.reference[0] > 0.05);
        let fixed = f.fixed(push);
        assert!((fixed.com.pos[0] - push.zmp.reference[0]).abs() < 1e-12);
        assert_eq!(&fixed.com.pos[1..], &push.com.pos[1..]);
        assert_eq!((fixed.com.vel[0], fixed.com.acc[0]), (0.0, 0.0));
        assert_eq!(fixed.hands, push.hands);
    }
}

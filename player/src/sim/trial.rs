//! [`Trial`] in MuJoCo: a compiled plan played headless, as `wbc play` plays it, against the
//! scene's object at a multiple of the planned mass (the fridge door: its own).

use std::path::Path;

use wbc_compiler::stream::ReferenceStream;

use super::play::{ObjectMass, PlayConfig, play};
use crate::fastest::trial::{Trial, TrialPlay};

/// Plays plans in MuJoCo with `wbc play`'s defaults.
#[derive(Debug, Clone, Copy, Default)]
pub struct MujocoTrial;

impl Trial for MujocoTrial {
    fn play(&self, plan: &Path, mass_ratio: f64) -> Result<TrialPlay, String> {
        let mut stream = ReferenceStream::open(plan).map_err(|e| e.to_string())?;
        let spec = stream.plan().spec().map_err(|e| e.to_string())?.clone();
        let cfg = PlayConfig {
            object_mass: (spec.arc.is_none())
                .then_some(ObjectMass::Kg(spec.object.mass_kg * mass_ratio)),
            ..PlayConfig::default()
        };
        let s = play(&mut stream, &cfg, &mut |_, _| {})
            .map_err(|e| e.to_string())?
            .summary;
        Ok(TrialPlay {
            mass_ratio,
            fell: s.fell,
            aborted_at_s: s.aborted_at_s,
            distance_ratio: s.distance_ratio,
            zmp_margin_min_m: s.zmp_margin_min_m.unwrap_or(0.0),
            done_at_s: s.door_open_30deg_at_s.or(s.object_settled_at_s),
        })
    }
}

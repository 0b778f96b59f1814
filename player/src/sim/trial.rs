//! [`Trial`] in MuJoCo: a compiled plan played headless, as `wbc play` plays it, against the
//! scene's object at a multiple of the planned mass (the fridge door: its own).

use std::path::Path;

use wbc_compiler::stream::ReferenceStream;

use wbc_compiler::format::KickFile;

use super::kick::{KickConfig, play_kick};
use super::play::{ObjectMass, PlayConfig, play};
use crate::control::Method;
use crate::fastest::trial::{Trial, TrialPlay, WalkPlay};

/// Plays plans in MuJoCo with `wbc play`'s defaults.
#[derive(Debug, Clone, Copy, Default)]
pub struct MujocoTrial;

impl Trial for MujocoTrial {
    fn play(&self, plan: &Path, mass_ratio: f64) -> Result<TrialPlay, String> {
        let mut stream = ReferenceStream::open(plan).map_err(|e| e.to_string())?;
        let spec = stream.plan().spec().map_err(|e| e.to_string())?.clone();
        let mut cfg = PlayConfig {
            object_mass: (spec.arc.is_none())
                .then_some(ObjectMass::Kg(spec.object.mass_kg * mass_ratio)),
            ..PlayConfig::default()
        };
        // A push that walks plays with the walking feedback, as `wbc play` plays it.
        if stream.plan().walks() {
            cfg.controller = cfg.controller.walking();
        }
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

    fn play_walk(&self, plan: &Path) -> Result<WalkPlay, String> {
        let kick = KickFile::read(plan).map_err(|e| e.to_string())?;
        let mut cfg = KickConfig::new(Method::Rmc);
        cfg.controller = cfg.controller.walking();
        let s = play_kick(&kick, &cfg, &mut |_, _| {})
            .map_err(|e| e.to_string())?
            .summary;
        Ok(WalkPlay {
            fell: s
                .fall_time_s
                .filter(|_| s.fell)
                .map(|t| (t, s.fall_reason.clone().unwrap_or_else(|| "it fell".into()))),
            zmp_margin_min_m: s.zmp_margin_min_m.unwrap_or(0.0),
            distance_m: s.walk.as_ref().map_or(0.0, |w| w.walk_distance_m),
            landing_error_max_m: s
                .walk
                .as_ref()
                .and_then(|w| w.walk_landing_error_max_m)
                .unwrap_or(0.0),
            at_speed_limit: {
                let played = s
                    .fall_time_s
                    .filter(|_| s.fell)
                    .map_or(s.cycles, |t| (t / s.dt_s).round() as u64);
                s.joints_at_speed_limit
                    .first()
                    .cloned()
                    .map(|j| (j, played))
            },
        })
    }
}

//! A compiled kick (the RMC experiment) or walk: the CoM and both feet, with the same
//! `wbc.compile` record as a plan ([`PlanMetadata`], `task_kind` kick or walk, no push or
//! pull fields).

use std::path::Path;

use super::FormatError;
use super::PLAN_METADATA;
use super::channel::file_channels;
use super::plan::{PlanKind, PlanMetadata, plan_metadata};
use super::reader::{ChannelInfo, RawFile};
use super::writer::{Compression, Output, Writer};
use crate::feet::KickTrajectory;
use crate::kick::{FootRef, KickSpec, KickZmp};
use crate::robot::RobotDescription;
use crate::trajectory::{ComRef, Phase};

file_channels! {
    /// The channels of a compiled kick, in the order they appear within a sample.
    pub enum KickChannel {
        /// The CoM reference.
        Com => COM: Json ComRef, "/com", "wbc.ComRef";
        /// The cart-table ZMP of the CoM reference.
        Zmp => ZMP: Json KickZmp, "/zmp", "wbc.KickZmp";
        /// The right foot.
        FootRight => FOOT_RIGHT: Json FootRef, "/foot/right", "wbc.FootRef";
        /// The left foot.
        FootLeft => FOOT_LEFT: Json FootRef, "/foot/left", "wbc.FootRef";
        /// The phases, one message at each phase's start.
        Phase => PHASE: Json Phase, "/phase", "wbc.Phase";
    }
}

/// The kick file's bytes (deterministic, like a plan's).
pub fn kick_bytes(
    spec: &KickSpec,
    source: &str,
    robot: &RobotDescription,
    traj: &KickTrajectory,
    compression: Compression,
) -> Result<Vec<u8>, FormatError> {
    steps_bytes(
        (PlanKind::Kick, &spec.name),
        (source, &[]),
        robot,
        traj,
        compression,
    )
}

/// A kick's or a walk's file bytes (`kind`, task name; the task's `source` and the notes
/// for the user, `warnings`): the same channels.
pub fn steps_bytes(
    (kind, name): (PlanKind, &str),
    (source, warnings): (&str, &[String]),
    robot: &RobotDescription,
    traj: &KickTrajectory,
    compression: Compression,
) -> Result<Vec<u8>, FormatError> {
    let duration = traj.samples.last().map_or(0.0, |s| s.t);
    let meta = PlanMetadata {
        phases: traj.phases.clone(),
        warnings: warnings.to_vec(),
        ..PlanMetadata::new(kind, name, source, traj.dt, duration, robot)
    };
    let record = meta
        .to_record()
        .map_err(|e| FormatError::Write(e.to_string()))?;
    let mut f = Writer::<KickChannel>::new(PLAN_METADATA, record, Output::file(compression))?;
    let mut phase = 0;
    for s in &traj.samples {
        while phase < traj.phases.len() && traj.phases[phase].start <= s.t + 1e-12 {
            f.write(PHASE, s.t, &traj.phases[phase])?;
            phase += 1;
        }
        f.write(COM, s.t, &s.com)?;
        let zmp = KickZmp {
            planned: s.zmp,
            reference: s.zmp_ref,
        };
        f.write(ZMP, s.t, &zmp)?;
        f.write(FOOT_RIGHT, s.t, &s.feet[0])?;
        f.write(FOOT_LEFT, s.t, &s.feet[1])?;
    }
    f.finish()
}

/// A whole kick or walk file, read: (t [s], message) per channel.
#[derive(Debug, Clone)]
pub struct KickFile {
    /// The `wbc.compile` record.
    pub metadata: PlanMetadata,
    /// What the file holds, by topic.
    pub channels: Vec<ChannelInfo>,
    /// `/com`.
    pub com: Vec<(f64, ComRef)>,
    /// `/zmp`.
    pub zmp: Vec<(f64, KickZmp)>,
    /// `/foot/right`, `/foot/left`.
    pub feet: [Vec<(f64, FootRef)>; 2],
    /// `/phase`.
    pub phases: Vec<(f64, Phase)>,
}

impl KickFile {
    /// Reads a kick or walk file. Another kind of file is an error.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        Self::from_raw(&RawFile::read(path)?)
    }

    pub(crate) fn from_raw(raw: &RawFile) -> Result<Self, FormatError> {
        let metadata = plan_metadata(raw, "a kick or a walk")?;
        if !metadata.task_kind.is_steps() {
            return Err(FormatError::WrongKind {
                path: raw.path.clone(),
                message: "not a kick or walk plan".into(),
            });
        }
        Ok(Self {
            channels: raw.channel_infos(),
            com: raw.decode(COM)?,
            zmp: raw.decode(ZMP)?,
            feet: [raw.decode(FOOT_RIGHT)?, raw.decode(FOOT_LEFT)?],
            phases: raw.decode(PHASE)?,
            metadata,
        })
    }
}

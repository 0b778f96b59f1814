//! Any file wbc writes, told apart by its first metadata record: a play log (`wbc.play`), or
//! a compiled file (`wbc.compile`) that is a kick, a walk, or a push or pull plan.

use std::collections::BTreeMap;
use std::path::Path;

use super::kick::KickFile;
use super::log::PlayLog;
use super::metadata::MetadataError;
use super::plan::{PlanFile, PlanMetadata};
use super::reader::{ChannelInfo, RawFile};
use super::{FormatError, PLAN_METADATA, PLAY_METADATA};

/// A file from `wbc compile` or `wbc play --log`, read whole.
#[derive(Debug, Clone)]
pub enum WbcFile {
    /// A push or pull plan.
    Plan(Box<PlanFile>),
    /// A kick or a walk.
    Kick(Box<KickFile>),
    /// A play log.
    Log(Box<PlayLog>),
}

impl WbcFile {
    /// Reads `path`; a file with neither record is an error.
    pub fn read(path: &Path) -> Result<Self, FormatError> {
        let raw = RawFile::read(path)?;
        if raw.metadata.contains_key(PLAY_METADATA) {
            return Ok(Self::Log(Box::new(PlayLog::from_raw(&raw)?)));
        }
        let kind = raw
            .record(PLAN_METADATA, PlanMetadata::from_record)?
            .map(|m| m.task_kind);
        match kind {
            Some(k) if k.is_steps() => Ok(Self::Kick(Box::new(KickFile::from_raw(&raw)?))),
            Some(_) => Ok(Self::Plan(Box::new(PlanFile::from_raw(&raw)?))),
            None => Err(FormatError::WrongKind {
                path: raw.path.clone(),
                message: format!(
                    "no {PLAN_METADATA} or {PLAY_METADATA} metadata record: not a file from \
                     `wbc compile` or `wbc play --log`"
                ),
            }),
        }
    }

    /// The plan's metadata (for a log: the plan it played).
    pub fn plan(&self) -> &PlanMetadata {
        match self {
            Self::Plan(p) => &p.metadata,
            Self::Kick(k) => &k.metadata,
            Self::Log(l) => &l.metadata.plan,
        }
    }

    /// The first metadata record, key by key (for a log with its `play_*` keys).
    pub fn record(&self) -> Result<BTreeMap<String, String>, MetadataError> {
        match self {
            Self::Log(l) => l.metadata.to_record(),
            _ => self.plan().to_record(),
        }
    }

    /// What the file holds, by topic.
    pub fn channels(&self) -> &[ChannelInfo] {
        match self {
            Self::Plan(p) => &p.channels,
            Self::Kick(k) => &k.channels,
            Self::Log(l) => &l.channels,
        }
    }
}

//! The files wbc writes, defined once: their channels (topic, schema name, JSON schema
//! generated from the message type), their metadata records as typed structs, typed writers
//! and typed readers.
//!
//! - [`metadata`]: any struct as an MCAP metadata record ([`to_metadata`], [`from_metadata`]).
//! - [`channel`]: typed channels ([`FileChannel`], [`Typed`]).
//! - [`plan`]: a compiled push or pull plan (`wbc compile`): [`PlanChannel`],
//!   [`PlanMetadata`] (the `wbc.compile` record), [`PlanFile`].
//! - [`kick`]: a compiled kick: [`KickChannel`], [`KickFile`].
//! - [`log`]: a `wbc play --log` log: [`LogChannel`] and its messages, [`PlayMetadata`] (the
//!   `wbc.play` record), [`PlayLogWriter`], [`PlayLog`].
//! - [`summary`]: [`PlaySummary`], the log's last record `wbc.play.summary`.
//! - [`file`]: any of them, told apart by its records ([`WbcFile`]).
//! - [`view3d`]: the 3D view (Foxglove's `FrameTransforms` and `SceneUpdate`) of a plan or a
//!   play.
//! - [`writer`] and [`atomic`]: deterministic in-memory writing; atomic writes to disk.
//!
//! wbc's own channels are JSON (schemas generated from the Rust types); the 3D channels are
//! Foxglove's protobuf schemas, encoded by the Foxglove SDK. Chunks are zstd-compressed.
//!
//! Log times are trajectory times (ns from t = 0), never the wall clock: the same task
//! compiles to the same bytes.

pub mod atomic;
pub mod channel;
pub mod file;
pub(crate) mod guard;
pub mod kick;
pub mod log;
pub mod metadata;
pub mod plan;
mod raw_writer;
pub(crate) mod reader;
pub mod summary;
pub mod view3d;
pub mod writer;
mod writer_thread;

pub use atomic::write_atomic;
pub use channel::{ChannelSchema, Codec, FileChannel, Json, Protobuf, Typed};
pub use file::WbcFile;
pub use kick::{KickChannel, KickFile};
pub use log::{LogChannel, PlayLog, PlayLogWriter, PlayMetadata};
pub use metadata::{MetadataError, from_metadata, to_metadata};
pub use plan::{PlanChannel, PlanFile, PlanKind, PlanMetadata};
pub use reader::ChannelInfo;
pub use summary::{KickOutcome, PlaySummary, WalkOutcome};
pub use writer::{ChannelDecl, Compression, Mirror, Output, SharedMirror, Writer};

/// Name of a compiled file's metadata record (plans and kicks).
pub const PLAN_METADATA: &str = "wbc.compile";

/// Name of a play log's first metadata record.
pub const PLAY_METADATA: &str = "wbc.play";

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why a file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// File system error.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Not a readable MCAP file (truncated or corrupt).
    #[error("{path}: not a readable MCAP file ({message})")]
    Corrupt {
        /// The file.
        path: String,
        /// What the reader said.
        message: String,
    },
    /// A message that is not the JSON its channel promises.
    #[error("{path}: channel {topic}: {message}")]
    BadMessage {
        /// The file.
        path: String,
        /// The channel.
        topic: String,
        /// What is wrong.
        message: String,
    },
    /// A metadata record that does not read as its struct.
    #[error("{path}: metadata record {record}: {source}")]
    Metadata {
        /// The file.
        path: String,
        /// The record's name.
        record: String,
        /// What is wrong.
        source: MetadataError,
    },
    /// A file of another kind than the one asked for (or not one wbc wrote).
    #[error("{path}: {message}")]
    WrongKind {
        /// The file.
        path: String,
        /// What it is, and what was expected.
        message: String,
    },
    /// Encoding a file in memory.
    #[error("writing the file: {0}")]
    Write(String),
}

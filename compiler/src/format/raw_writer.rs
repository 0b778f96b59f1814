//! The untyped MCAP writer under [`super::Writer`]: schemas, channels, metadata and
//! messages into a file in memory, chunks compressed with zstd ([`Compression`]).

use std::collections::BTreeMap;
use std::io::Cursor;

use super::FormatError;
use super::channel::ChannelSchema;

/// How a file's chunks are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// zstd, at [`ZSTD_LEVEL`]: what the `mcap` CLI, its Python package and Foxglove read.
    #[default]
    Zstd,
    /// None (for comparing, and for readers without zstd).
    None,
}

/// The zstd level: 9 compresses a play log within 1 % of what 15 does, eight times faster
/// (0.2 s for push_box_10kg's; 16 and above are 17 % smaller and ten times slower).
pub const ZSTD_LEVEL: u32 = 9;

/// zstd's worker threads per file: one. zstd's output is the same for any number of workers
/// from one up, so this changes no file's bytes; `mcap`'s default, one per physical core, put
/// two compressing threads beside a play's loop on a 2-core machine, where they took a
/// quarter of its speed.
pub const ZSTD_WORKERS: u32 = 1;

pub(crate) fn write_err(e: impl std::fmt::Display) -> FormatError {
    FormatError::Write(e.to_string())
}

/// Trajectory time [s] → log time [ns].
pub(crate) fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// The untyped writer under [`Writer`].
pub(crate) struct RawWriter {
    w: mcap::Writer<Cursor<Vec<u8>>>,
    seq: BTreeMap<u16, u32>,
}

impl RawWriter {
    pub(crate) fn new(compression: Compression) -> Result<Self, FormatError> {
        let w = mcap::WriteOptions::new()
            .compression(match compression {
                Compression::Zstd => Some(mcap::Compression::Zstd),
                Compression::None => None,
            })
            .compression_level(ZSTD_LEVEL)
            .compression_threads(ZSTD_WORKERS)
            .profile("")
            .library(format!("wbc-compiler {}", env!("CARGO_PKG_VERSION")))
            .create(Cursor::new(Vec::new()))
            .map_err(write_err)?;
        Ok(Self {
            w,
            seq: BTreeMap::new(),
        })
    }

    /// Declares a channel; its id.
    pub(crate) fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &ChannelSchema,
    ) -> Result<u16, FormatError> {
        let sid = self
            .w
            .add_schema(schema_name, schema.schema_encoding, &schema.data)
            .map_err(write_err)?;
        let id = self
            .w
            .add_channel(sid, topic, schema.message_encoding, &BTreeMap::new())
            .map_err(write_err)?;
        self.seq.insert(id, 0);
        Ok(id)
    }

    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), FormatError> {
        self.w
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata,
            })
            .map_err(write_err)
    }

    /// Writes encoded `data` on channel `id` at trajectory time `t` [s].
    pub(crate) fn message(&mut self, id: u16, t: f64, data: &[u8]) -> Result<(), FormatError> {
        let seq = self
            .seq
            .get_mut(&id)
            .ok_or_else(|| write_err(format!("channel {id} was not declared")))?;
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: *seq,
            log_time: ns(t),
            publish_time: ns(t),
        };
        *seq += 1;
        self.w
            .write_to_known_channel(&header, data)
            .map_err(write_err)
    }

    pub(crate) fn finish(mut self) -> Result<Vec<u8>, FormatError> {
        self.w.finish().map_err(write_err)?;
        Ok(self.w.into_inner().into_inner())
    }
}

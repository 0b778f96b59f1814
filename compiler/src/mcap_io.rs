//! Any MCAP file of JSON channels as plain JSON values, for `wbc diff`, which compares files
//! field by field whatever they hold, old or new. The files themselves are defined in
//! [`crate::format`].
//!
//! [`JsonMcap`], an untyped writer by channel index, remains only for the player's play log
//! until it writes through [`crate::format::log::PlayLogWriter`].

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::format::FormatError;
use crate::format::reader::RawFile;
pub use crate::format::sha256_hex;
use crate::format::writer::RawWriter;

/// An MCAP file of JSON channels being written in memory, deterministically (see
/// [`crate::format::writer`]), its channels addressed by index.
pub struct JsonMcap {
    raw: RawWriter,
    ids: Vec<u16>,
}

impl JsonMcap {
    /// A file with these (topic, schema name, JSON schema) channels and, before any message,
    /// the metadata record `name`.
    pub fn new(
        channels: &[(&str, &str, &str)],
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, String> {
        let e = |x: FormatError| x.to_string();
        let mut raw = RawWriter::new().map_err(e)?;
        let ids = channels
            .iter()
            .map(|(topic, schema_name, schema)| {
                raw.add_channel(topic, schema_name, schema.as_bytes())
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(e)?;
        raw.metadata(name, metadata).map_err(e)?;
        Ok(Self { raw, ids })
    }

    /// Writes `msg` as JSON on channel `ch` (its index in the list given to [`JsonMcap::new`])
    /// at trajectory time `t` [s].
    pub fn put<T: Serialize>(&mut self, ch: usize, t: f64, msg: &T) -> Result<(), String> {
        let data = serde_json::to_vec(msg).map_err(|x| x.to_string())?;
        let id = *self.ids.get(ch).ok_or_else(|| format!("no channel {ch}"))?;
        self.raw.message(id, t, &data).map_err(|x| x.to_string())
    }

    /// Adds a further metadata record `name` (e.g. a summary known only at the end).
    pub fn put_metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), String> {
        self.raw.metadata(name, metadata).map_err(|x| x.to_string())
    }

    /// Ends the file and returns its bytes.
    pub fn finish(self) -> Result<Vec<u8>, String> {
        self.raw.finish().map_err(|x| x.to_string())
    }
}

/// One channel's messages: (log time [ns], JSON value).
#[derive(Debug, Clone, Default)]
pub struct ChannelData {
    /// Schema name.
    pub schema: String,
    /// Messages in file order.
    pub messages: Vec<(u64, serde_json::Value)>,
}

/// A whole MCAP file, read into memory.
#[derive(Debug, Clone, Default)]
pub struct McapContents {
    /// Channels by topic.
    pub channels: BTreeMap<String, ChannelData>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl McapContents {
    /// A channel's messages, or an empty slice.
    pub fn messages(&self, topic: &str) -> &[(u64, serde_json::Value)] {
        self.channels.get(topic).map_or(&[], |c| &c.messages)
    }
}

/// Reads a whole MCAP file with JSON channels. A truncated or corrupt file is an error.
pub fn read(path: &Path) -> Result<McapContents, FormatError> {
    contents(RawFile::read(path)?)
}

/// Reads MCAP bytes (see [`read`]); `path` is only used in messages.
pub fn read_bytes(bytes: &[u8], path: &str) -> Result<McapContents, FormatError> {
    contents(RawFile::from_bytes(bytes, path)?)
}

fn contents(raw: RawFile) -> Result<McapContents, FormatError> {
    let mut channels = BTreeMap::new();
    for (topic, c) in raw.channels {
        let messages = c
            .messages
            .iter()
            .map(|(t, data)| {
                serde_json::from_slice(data)
                    .map(|v| (*t, v))
                    .map_err(|e| FormatError::BadMessage {
                        path: raw.path.clone(),
                        topic: topic.clone(),
                        message: e.to_string(),
                    })
            })
            .collect::<Result<_, _>>()?;
        channels.insert(
            topic,
            ChannelData {
                schema: c.schema,
                messages,
            },
        );
    }
    Ok(McapContents {
        channels,
        metadata: raw.metadata,
    })
}

//! Reading a whole MCAP file into memory (compressed chunks or not): each channel's messages
//! as bytes, decoded into their type on demand, and the metadata records. A truncated or
//! corrupt file is an error, and so is a message that is not its channel's type.

use std::collections::BTreeMap;
use std::path::Path;

use serde::de::DeserializeOwned;

use super::FormatError;
use super::channel::{Codec, FileChannel, Typed};
use super::metadata::{MetadataError, from_metadata};

/// One channel of a file as read.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawChannel {
    /// Schema name.
    pub schema: String,
    /// Message encoding (`json`, `protobuf`).
    pub encoding: String,
    /// (log time [ns], encoded bytes), in file order.
    pub messages: Vec<(u64, Vec<u8>)>,
}

/// What a file holds, channel by channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Messages.
    pub messages: usize,
    /// Log time of the last message [ns].
    pub last_log_time_ns: Option<u64>,
}

/// A whole file, read.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawFile {
    /// The file, for messages.
    pub path: String,
    /// Channels by topic.
    pub channels: BTreeMap<String, RawChannel>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl RawFile {
    /// Reads `path`.
    pub(crate) fn read(path: &Path) -> Result<Self, FormatError> {
        let shown = path.display().to_string();
        let bytes =
            wbc_model::input::read(path, wbc_model::input::DATA).map_err(|e| FormatError::Io {
                path: shown.clone(),
                message: e.to_string(),
            })?;
        Self::from_bytes(&bytes, &shown)
    }

    /// Reads MCAP bytes; `path` is only used in messages.
    pub(crate) fn from_bytes(bytes: &[u8], path: &str) -> Result<Self, FormatError> {
        super::guard::catching(|| Self::parse(bytes, path)).unwrap_or_else(|message| {
            Err(FormatError::Corrupt {
                path: path.to_string(),
                message,
            })
        })
    }

    fn parse(bytes: &[u8], path: &str) -> Result<Self, FormatError> {
        use mcap::records::Record;
        use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
        let corrupt = |m: String| FormatError::Corrupt {
            path: path.to_string(),
            message: m,
        };
        // The sans-I/O reader decompresses chunks as it goes, and no record may claim more
        // than the file holds: a corrupt chunk header cannot make it allocate what it claims.
        let mut reader = LinearReader::new_with_options(
            LinearReaderOptions::default().with_record_length_limit(bytes.len()),
        );
        let mut at = 0;
        let mut next = || -> Result<Option<Record<'static>>, FormatError> {
            while let Some(event) = reader.next_event() {
                match event.map_err(|e| corrupt(e.to_string()))? {
                    LinearReadEvent::ReadRequest(need) => {
                        let n = need.min(bytes.len() - at);
                        reader.insert(n).copy_from_slice(&bytes[at..at + n]);
                        reader.notify_read(n);
                        at += n;
                    }
                    LinearReadEvent::Record { opcode, data } => {
                        return mcap::parse_record(opcode, data)
                            .map(|r| Some(r.into_owned()))
                            .map_err(|e| corrupt(e.to_string()));
                    }
                }
            }
            Ok(None)
        };
        let mut out = Self {
            path: path.to_string(),
            ..Self::default()
        };
        let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
        let mut topics: BTreeMap<u16, String> = BTreeMap::new();
        let mut saw_footer = false;
        while let Some(record) = next()? {
            match record {
                Record::Schema { header, .. } => {
                    schemas.insert(header.id, header.name.clone());
                }
                Record::Channel(c) => {
                    let entry = out.channels.entry(c.topic.clone()).or_default();
                    entry.schema = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                    entry.encoding = c.message_encoding.clone();
                    topics.insert(c.id, c.topic);
                }
                Record::Message { header, data } => {
                    let channel = topics
                        .get(&header.channel_id)
                        .and_then(|t| out.channels.get_mut(t))
                        .ok_or_else(|| {
                            corrupt(format!("message on unknown channel {}", header.channel_id))
                        })?;
                    channel.messages.push((header.log_time, data.into_owned()));
                }
                Record::Metadata(m) => {
                    out.metadata
                        .insert(m.name, m.metadata.into_iter().collect());
                }
                Record::Footer(_) => saw_footer = true,
                _ => {}
            }
        }
        if !saw_footer {
            return Err(corrupt("truncated: no footer".into()));
        }
        Ok(out)
    }

    /// The channels, by topic.
    pub(crate) fn channel_infos(&self) -> Vec<ChannelInfo> {
        self.channels
            .iter()
            .map(|(topic, c)| ChannelInfo {
                topic: topic.clone(),
                schema: c.schema.clone(),
                messages: c.messages.len(),
                last_log_time_ns: c.messages.last().map(|m| m.0),
            })
            .collect()
    }

    /// Every message of `channel`, as (t [s], message); none when the file lacks the channel.
    /// A channel of another schema, or a message that is not `M`, is an error.
    pub(crate) fn decode<C: FileChannel, M, E: Codec<M>>(
        &self,
        channel: Typed<C, M, E>,
    ) -> Result<Vec<(f64, M)>, FormatError> {
        let c = channel.channel();
        let Some(raw) = self.channels.get(c.topic()) else {
            return Ok(Vec::new());
        };
        let bad = |message: String| FormatError::BadMessage {
            path: self.path.clone(),
            topic: c.topic().to_string(),
            message,
        };
        if raw.schema != c.schema_name() {
            return Err(bad(format!(
                "schema {}, expected {}",
                raw.schema,
                c.schema_name()
            )));
        }
        raw.messages
            .iter()
            .map(|(ns, data)| {
                let t = *ns as f64 * 1e-9;
                E::decode(data)
                    .map(|m| (t, m))
                    .map_err(|e| bad(format!("at t = {t:.4} s: {e}")))
            })
            .collect()
    }

    /// The metadata record `name`, if the file has one; decoded by `decode`.
    pub(crate) fn record<T>(
        &self,
        name: &str,
        decode: impl FnOnce(&BTreeMap<String, String>) -> Result<T, MetadataError>,
    ) -> Result<Option<T>, FormatError> {
        self.metadata
            .get(name)
            .map(|m| {
                decode(m).map_err(|source| FormatError::Metadata {
                    path: self.path.clone(),
                    record: name.to_string(),
                    source,
                })
            })
            .transpose()
    }

    /// The metadata record `name`, decoded field by field into `T`.
    pub(crate) fn typed_record<T: DeserializeOwned>(
        &self,
        name: &str,
    ) -> Result<Option<T>, FormatError> {
        self.record(name, from_metadata)
    }
}

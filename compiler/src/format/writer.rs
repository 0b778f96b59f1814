//! Writing an MCAP file of JSON channels in memory, deterministically: no wall-clock time
//! anywhere, log times as given (trajectory time, ns from t = 0), every channel declared and
//! the first metadata record written before any message, so that a reader that streams the
//! file knows them first.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::marker::PhantomData;

use serde::Serialize;

use super::FormatError;
use super::channel::{FileChannel, Typed};

fn write_err(e: impl std::fmt::Display) -> FormatError {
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
    pub(crate) fn new() -> Result<Self, FormatError> {
        let w = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(format!("wbc-compiler {}", env!("CARGO_PKG_VERSION")))
            .create(Cursor::new(Vec::new()))
            .map_err(write_err)?;
        Ok(Self {
            w,
            seq: BTreeMap::new(),
        })
    }

    /// Declares a JSON channel; its id.
    pub(crate) fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &[u8],
    ) -> Result<u16, FormatError> {
        let sid = self
            .w
            .add_schema(schema_name, "jsonschema", schema)
            .map_err(write_err)?;
        let id = self
            .w
            .add_channel(sid, topic, "json", &BTreeMap::new())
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

    /// Writes JSON `data` on channel `id` at trajectory time `t` [s].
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

/// A file of the channels `C`, written in memory.
pub struct Writer<C> {
    raw: RawWriter,
    ids: Vec<u16>,
    channels: PhantomData<C>,
}

impl<C: FileChannel> Writer<C> {
    /// A file declaring every channel of `C`, then the metadata record `record`.
    pub(crate) fn new(
        record: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, FormatError> {
        let mut raw = RawWriter::new()?;
        let mut ids = Vec::with_capacity(C::ALL.len());
        for c in C::ALL {
            let schema = serde_json::to_vec(&c.schema()).map_err(write_err)?;
            ids.push(raw.add_channel(c.topic(), c.schema_name(), &schema)?);
        }
        raw.metadata(record, metadata)?;
        Ok(Self {
            raw,
            ids,
            channels: PhantomData,
        })
    }

    /// Writes `msg` on its channel at trajectory time `t` [s].
    pub fn write<M: Serialize>(
        &mut self,
        channel: Typed<C, M>,
        t: f64,
        msg: &M,
    ) -> Result<(), FormatError> {
        let data = serde_json::to_vec(msg).map_err(write_err)?;
        self.raw
            .message(self.ids[channel.channel().index()], t, &data)
    }

    /// Adds a further metadata record (e.g. a summary known only at the end).
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), FormatError> {
        self.raw.metadata(name, metadata)
    }

    /// Ends the file; its bytes.
    pub fn finish(self) -> Result<Vec<u8>, FormatError> {
        self.raw.finish()
    }
}

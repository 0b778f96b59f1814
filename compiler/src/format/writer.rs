//! Writing an MCAP file in memory, deterministically: no wall-clock time anywhere, log times
//! as given (trajectory time, ns from t = 0), every channel declared and the first metadata
//! record written before any message, so that a reader that streams the file knows them
//! first. Chunks are compressed with zstd ([`Compression`]).

use std::collections::BTreeMap;
use std::marker::PhantomData;

use super::FormatError;
use super::channel::{ChannelSchema, Codec, EncodeOptions, FileChannel, Typed};
pub use super::raw_writer::{Compression, ZSTD_LEVEL, ZSTD_WORKERS};
use super::raw_writer::{RawWriter, write_err};
use super::writer_thread::RawThread;

/// Where a [`Writer`]'s file records go: a [`RawWriter`] here, or one on its own thread.
enum Sink {
    Here(Box<RawWriter>),
    Thread(RawThread),
}

impl Sink {
    fn message(&mut self, id: u16, t: f64, data: &[u8]) -> Result<(), FormatError> {
        match self {
            Self::Here(r) => r.message(id, t, data),
            Self::Thread(r) => r.message(id, t, data),
        }
    }

    fn metadata(&mut self, name: &str, m: BTreeMap<String, String>) -> Result<(), FormatError> {
        match self {
            Self::Here(r) => r.metadata(name, m),
            Self::Thread(r) => r.metadata(name, m),
        }
    }

    fn finish(self) -> Result<Vec<u8>, FormatError> {
        match self {
            Self::Here(r) => r.finish(),
            Self::Thread(r) => r.finish(),
        }
    }
}

/// One channel as a [`Mirror`] sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelDecl {
    /// Topic.
    pub topic: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// Encodings and schema.
    pub schema: ChannelSchema,
}

/// Somewhere else every message of a file also goes, as the file gets it (a live viewer).
pub trait Mirror: Send {
    /// The file's channels, once, before any message; messages name them by position.
    fn channels(&mut self, channels: &[ChannelDecl]);
    /// One message: the channel's position, trajectory time [s], the encoded bytes.
    fn message(&mut self, channel: usize, t: f64, data: &[u8]);
}

/// A [`Mirror`] that can be shared and cloned into a settings struct (the live viewer of
/// `wbc play --live`).
#[derive(Clone)]
pub struct SharedMirror(pub std::sync::Arc<std::sync::Mutex<dyn Mirror>>);

impl std::fmt::Debug for SharedMirror {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SharedMirror")
    }
}

impl Mirror for SharedMirror {
    fn channels(&mut self, channels: &[ChannelDecl]) {
        if let Ok(mut m) = self.0.lock() {
            m.channels(channels);
        }
    }

    fn message(&mut self, channel: usize, t: f64, data: &[u8]) {
        if let Ok(mut m) = self.0.lock() {
            m.message(channel, t, data);
        }
    }
}

/// A file of the channels `C`, written in memory, and its [`Mirror`] if it has one.
pub struct Writer<C> {
    raw: Option<Sink>,
    ids: Vec<Option<(usize, u16)>>,
    mirror: Option<Box<dyn Mirror>>,
    buf: Vec<u8>,
    encode: EncodeOptions,
    channels: PhantomData<C>,
}

/// Where a [`Writer`]'s messages go.
pub struct Output {
    /// Into a file in memory, compressed so; `None`: no file (a mirror only).
    pub file: Option<Compression>,
    /// And to this mirror.
    pub mirror: Option<Box<dyn Mirror>>,
}

impl Output {
    /// A file compressed so, no mirror.
    pub fn file(compression: Compression) -> Self {
        Self {
            file: Some(compression),
            mirror: None,
        }
    }
}

impl Default for Output {
    /// A zstd-compressed file, no mirror.
    fn default() -> Self {
        Self {
            file: Some(Compression::Zstd),
            mirror: None,
        }
    }
}

impl<C: FileChannel> Writer<C> {
    /// A file declaring every channel of `C`, then the metadata record `record`.
    pub(crate) fn new(
        record: &str,
        metadata: BTreeMap<String, String>,
        output: Output,
    ) -> Result<Self, FormatError> {
        Self::with_channels(record, metadata, output, |_| true)
    }

    /// A file declaring the channels of `C` that `declared` keeps (a message on another is
    /// an error), then the metadata record `record`.
    pub(crate) fn with_channels(
        record: &str,
        metadata: BTreeMap<String, String>,
        output: Output,
        declared: impl Fn(C) -> bool,
    ) -> Result<Self, FormatError> {
        let kept: Vec<C> = C::ALL.iter().copied().filter(|&c| declared(c)).collect();
        let decls: Vec<ChannelDecl> = kept
            .iter()
            .map(|c| ChannelDecl {
                topic: c.topic(),
                schema_name: c.schema_name(),
                schema: c.schema(),
            })
            .collect();
        // Per channel of C: its position among the declared ones and its id in the file.
        let mut ids: Vec<Option<(usize, u16)>> = vec![None; C::ALL.len()];
        let raw = match output.file {
            Some(compression) => {
                let mut raw = RawWriter::new(compression)?;
                for (k, (c, d)) in kept.iter().zip(&decls).enumerate() {
                    let id = raw.add_channel(d.topic, d.schema_name, &d.schema)?;
                    ids[c.index()] = Some((k, id));
                }
                raw.metadata(record, metadata)?;
                Some(Sink::Here(Box::new(raw)))
            }
            None => {
                for (k, c) in kept.iter().enumerate() {
                    ids[c.index()] = Some((k, 0));
                }
                None
            }
        };
        let mut mirror = output.mirror;
        if let Some(m) = mirror.as_mut() {
            m.channels(&decls);
        }
        Ok(Self {
            raw,
            ids,
            mirror,
            buf: Vec::new(),
            encode: EncodeOptions::default(),
            channels: PhantomData,
        })
    }

    /// Numbers encoded so from now on.
    pub(crate) fn set_encoding(&mut self, encode: EncodeOptions) {
        self.encode = encode;
    }

    /// From now on, the file's records are chunked and compressed on a thread of their own
    /// (the same bytes; see [`RawThread`]). Stays in line if no thread can be had.
    pub(crate) fn write_on_thread(&mut self) {
        self.raw = match self.raw.take() {
            Some(Sink::Here(raw)) => Some(match RawThread::spawn(raw) {
                Ok(thread) => Sink::Thread(thread),
                Err(raw) => Sink::Here(raw),
            }),
            other => other,
        };
    }

    /// Writes `msg` on its channel at trajectory time `t` [s].
    pub fn write<M, E: Codec<M>>(
        &mut self,
        channel: Typed<C, M, E>,
        t: f64,
        msg: &M,
    ) -> Result<(), FormatError> {
        let c = channel.channel();
        let (position, id) = self.ids[c.index()]
            .ok_or_else(|| write_err(format!("channel {} was not declared", c.topic())))?;
        self.buf.clear();
        E::encode(msg, self.encode, &mut self.buf).map_err(write_err)?;
        if let Some(m) = self.mirror.as_mut() {
            m.message(position, t, &self.buf);
        }
        match self.raw.as_mut() {
            Some(raw) => raw.message(id, t, &self.buf),
            None => Ok(()),
        }
    }

    /// Adds a further metadata record (e.g. a summary known only at the end).
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), FormatError> {
        match self.raw.as_mut() {
            Some(raw) => raw.metadata(name, metadata),
            None => Ok(()),
        }
    }

    /// Ends the file; its bytes (none without a file).
    pub fn finish(self) -> Result<Vec<u8>, FormatError> {
        match self.raw {
            Some(raw) => raw.finish(),
            None => Ok(Vec::new()),
        }
    }
}

//! A [`RawWriter`] on a thread of its own (issue 33): the caller encodes each message and
//! hands its bytes over; the thread chunks them and compresses the chunks with zstd, which
//! costs a play's loop about a quarter of its speed when done in line. The records reach the
//! file in the order they were handed over, so the bytes are the same as in line.
//!
//! Messages travel in batches of about [`BATCH_BYTES`]: one hand-over per message woke the
//! thread ten times a cycle, and the futex calls and context switches cost the loop more than
//! the encoding itself.

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::FormatError;
use super::raw_writer::RawWriter;

/// A batch is handed over once its messages hold this many bytes (a play's log: a few dozen
/// cycles).
const BATCH_BYTES: usize = 64 * 1024;

/// Batches in flight before the caller waits for the thread (about 8 MiB of messages).
const IN_FLIGHT: usize = 128;

/// One record of a batch.
enum Record {
    /// On channel id, at trajectory time t [s], the bytes `range` of the batch's `bytes`.
    Message(u16, f64, Range<usize>),
    Metadata(String, BTreeMap<String, String>),
}

/// Records in the order they were handed over, and the messages' bytes back to back.
#[derive(Default)]
struct Batch {
    records: Vec<Record>,
    bytes: Vec<u8>,
}

/// The thread, and the way to it; written batches come back to be filled again, so that a
/// play's loop does not allocate once a few are in use.
pub(crate) struct RawThread {
    tx: SyncSender<Batch>,
    spare: Receiver<Batch>,
    filling: Batch,
    handle: JoinHandle<Result<Vec<u8>, FormatError>>,
}

fn stopped() -> FormatError {
    FormatError::Write("the log's writer thread stopped".into())
}

impl RawThread {
    /// Moves `raw` onto a thread of its own; `raw` back if no thread can be had (the caller
    /// then writes in line).
    pub(crate) fn spawn(raw: Box<RawWriter>) -> Result<Self, Box<RawWriter>> {
        let (tx, rx) = sync_channel(IN_FLIGHT);
        let (back, spare) = sync_channel(IN_FLIGHT);
        let (give, take) = std::sync::mpsc::channel::<Box<RawWriter>>();
        let spawned = std::thread::Builder::new()
            .name("wbc-log-writer".into())
            .spawn(move || match take.recv() {
                Ok(raw) => run(*raw, rx, back),
                Err(_) => Err(stopped()),
            });
        let Ok(handle) = spawned else {
            return Err(raw);
        };
        // The thread waits for the writer; were it gone, the writer comes back.
        give.send(raw).map_err(|e| e.0)?;
        Ok(Self {
            tx,
            spare,
            filling: Batch::default(),
            handle,
        })
    }

    /// Hands over encoded `data` on channel `id` at trajectory time `t` [s].
    pub(crate) fn message(&mut self, id: u16, t: f64, data: &[u8]) -> Result<(), FormatError> {
        let b = &mut self.filling;
        let start = b.bytes.len();
        b.bytes.extend_from_slice(data);
        b.records.push(Record::Message(id, t, start..b.bytes.len()));
        if b.bytes.len() >= BATCH_BYTES {
            self.send()?;
        }
        Ok(())
    }

    /// Hands over a metadata record.
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), FormatError> {
        self.filling
            .records
            .push(Record::Metadata(name.to_string(), metadata));
        Ok(())
    }

    /// Sends the batch being filled and starts the next in a written one, if one is back.
    fn send(&mut self) -> Result<(), FormatError> {
        let next = self.spare.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.filling, next);
        self.tx.send(full).map_err(|_| stopped())
    }

    /// Waits for the thread to write everything and end the file: its bytes, or the first
    /// error it met.
    pub(crate) fn finish(mut self) -> Result<Vec<u8>, FormatError> {
        if !self.filling.records.is_empty() {
            self.send()?;
        }
        drop(self.tx);
        self.handle.join().map_err(|_| stopped())?
    }
}

/// The thread: every batch's records in order (each batch handed `back` cleared), then the
/// file's end. After an error, the rest is drained and the error returned.
fn run(
    mut raw: RawWriter,
    rx: Receiver<Batch>,
    back: SyncSender<Batch>,
) -> Result<Vec<u8>, FormatError> {
    let mut failed = None;
    for mut batch in rx {
        for record in batch.records.drain(..) {
            if failed.is_some() {
                break;
            }
            let r = match record {
                Record::Message(id, t, range) => raw.message(id, t, &batch.bytes[range]),
                Record::Metadata(name, m) => raw.metadata(&name, m),
            };
            if let Err(e) = r {
                failed = Some(e);
            }
        }
        batch.records.clear();
        batch.bytes.clear();
        // Back for the next batch; dropped when enough are waiting.
        let _ = back.try_send(batch);
    }
    match failed {
        Some(e) => Err(e),
        None => raw.finish(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::channel::ChannelSchema;
    use crate::format::raw_writer::Compression;

    /// A file of `n` messages (about 1 MB, several chunks), written in line or on the thread.
    fn file(n: usize, thread: bool) -> Vec<u8> {
        let mut raw = RawWriter::new(Compression::Zstd).unwrap();
        let schema = ChannelSchema {
            message_encoding: "json",
            schema_encoding: "jsonschema",
            data: b"{}".to_vec(),
        };
        let id = raw.add_channel("/x", "x", &schema).unwrap();
        raw.metadata("m", BTreeMap::from([("k".into(), "v".into())]))
            .unwrap();
        let msg = |k: usize| format!("{{\"k\": {k}, \"x\": {}}}", (k as f64).sin()).into_bytes();
        if thread {
            let mut t = RawThread::spawn(Box::new(raw)).map_err(|_| ()).unwrap();
            for k in 0..n {
                t.message(id, k as f64 * 0.005, &msg(k)).unwrap();
            }
            t.metadata("end", BTreeMap::new()).unwrap();
            t.finish().unwrap()
        } else {
            for k in 0..n {
                raw.message(id, k as f64 * 0.005, &msg(k)).unwrap();
            }
            raw.metadata("end", BTreeMap::new()).unwrap();
            raw.finish().unwrap()
        }
    }

    #[test]
    fn the_thread_writes_the_bytes_written_in_line() {
        let (a, b) = (file(30_000, false), file(30_000, true));
        assert!(a.len() > 10_000, "{} bytes", a.len());
        assert_eq!(a, b);
    }
}

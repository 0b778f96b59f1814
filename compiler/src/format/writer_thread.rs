//! A [`RawWriter`] on a thread of its own (issue 33): the caller encodes each message and
//! hands its bytes over; the thread chunks them and compresses the chunks with zstd, which
//! costs a play's loop about a quarter of its speed when done in line. The records reach the
//! file in the order they were handed over, so the bytes are the same as in line.

use std::collections::BTreeMap;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::FormatError;
use super::raw_writer::RawWriter;

/// Messages in flight before the caller waits for the thread (about 4 s of a play's log).
const IN_FLIGHT: usize = 8192;

enum Job {
    Message(u16, f64, Vec<u8>),
    Metadata(String, BTreeMap<String, String>),
}

/// The thread, and the way to it; its written messages' buffers come back to be filled
/// again, so that a play's loop does not allocate one per message.
pub(crate) struct RawThread {
    tx: SyncSender<Job>,
    spare: Receiver<Vec<u8>>,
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
        Ok(Self { tx, spare, handle })
    }

    /// Hands over encoded `data` on channel `id` at trajectory time `t` [s].
    pub(crate) fn message(&mut self, id: u16, t: f64, data: &[u8]) -> Result<(), FormatError> {
        let mut buf = self.spare.try_recv().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(data);
        self.tx
            .send(Job::Message(id, t, buf))
            .map_err(|_| stopped())
    }

    /// Hands over a metadata record.
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), FormatError> {
        self.tx
            .send(Job::Metadata(name.to_string(), metadata))
            .map_err(|_| stopped())
    }

    /// Waits for the thread to write everything and end the file: its bytes, or the first
    /// error it met.
    pub(crate) fn finish(self) -> Result<Vec<u8>, FormatError> {
        drop(self.tx);
        self.handle.join().map_err(|_| stopped())?
    }
}

/// The thread: every job in order (each message's buffer handed `back`), then the file's
/// end. After an error, the rest is drained
/// and the error returned.
fn run(
    mut raw: RawWriter,
    rx: Receiver<Job>,
    back: SyncSender<Vec<u8>>,
) -> Result<Vec<u8>, FormatError> {
    let mut failed = None;
    for job in rx {
        if failed.is_some() {
            continue;
        }
        let r = match job {
            Job::Message(id, t, data) => {
                let r = raw.message(id, t, &data);
                // Back for the next message; dropped when enough are waiting.
                let _ = back.try_send(data);
                r
            }
            Job::Metadata(name, m) => raw.metadata(&name, m),
        };
        if let Err(e) = r {
            failed = Some(e);
        }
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

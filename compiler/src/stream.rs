//! Reading a compiled push/pull plan incrementally, one control period at a time, as `wbc play`
//! needs it: the file is never loaded whole, and a sample that is missing, late or malformed is
//! an error at that sample — never a silent zero.
//!
//! The metadata record comes first in files written by [`crate::format`], so the stream knows
//! the robot and dt before the first sample. Truncation is caught before the first sample too:
//! a complete MCAP file ends with the magic bytes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::format::{FileChannel, PLAN_METADATA, PlanChannel, PlanMetadata};
use crate::trajectory::{ComRef, FootRef, ForceRef, HandRef, ObjectRef, Phase, Sample, ZmpRef};

/// Why the stream stopped.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// File system error.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Not a readable MCAP file.
    #[error("{path}: not a readable MCAP file ({message})")]
    Corrupt {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A file `wbc compile` did not write, or one of another kind.
    #[error("{path}: {message}")]
    NotAPlan {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A kick plan: not a stream of push or pull samples (`wbc play` reads it whole, as a
    /// [`crate::format::KickFile`]).
    #[error("{path}: a {kind} plan (task_kind '{kind}'), not a push or pull plan")]
    Kick {
        /// The file.
        path: String,
        /// `kick` or `walk`.
        kind: &'static str,
    },
    /// A sample that is missing, late, or out of order.
    #[error("{path}: {message} at t = {t_s:.4} s")]
    Sample {
        /// The file.
        path: String,
        /// Trajectory time of the sample [s].
        t_s: f64,
        /// What is wrong.
        message: String,
    },
}

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

#[derive(Default)]
struct Slots {
    com: Option<ComRef>,
    zmp: Option<ZmpRef>,
    force: Option<ForceRef>,
    hands: [Option<HandRef>; 2],
    object: Option<ObjectRef>,
    feet: [Option<FootRef>; 2],
}

impl Slots {
    fn filled(&self, c: PlanChannel) -> bool {
        match c {
            PlanChannel::Com => self.com.is_some(),
            PlanChannel::Zmp => self.zmp.is_some(),
            PlanChannel::Force => self.force.is_some(),
            PlanChannel::HandRight => self.hands[0].is_some(),
            PlanChannel::HandLeft => self.hands[1].is_some(),
            PlanChannel::Object => self.object.is_some(),
            PlanChannel::FootRight => self.feet[0].is_some(),
            PlanChannel::FootLeft => self.feet[1].is_some(),
            PlanChannel::Phase
            | PlanChannel::Transforms
            | PlanChannel::Scene
            | PlanChannel::Markers => true,
        }
    }

    /// Decodes `json` into the slot of `c`; false when that slot was filled already.
    fn fill(&mut self, c: PlanChannel, json: &[u8]) -> Result<bool, serde_json::Error> {
        Ok(match c {
            PlanChannel::Com => put(&mut self.com, serde_json::from_slice(json)?),
            PlanChannel::Zmp => put(&mut self.zmp, serde_json::from_slice(json)?),
            PlanChannel::Force => put(&mut self.force, serde_json::from_slice(json)?),
            PlanChannel::HandRight => put(&mut self.hands[0], serde_json::from_slice(json)?),
            PlanChannel::HandLeft => put(&mut self.hands[1], serde_json::from_slice(json)?),
            PlanChannel::Object => put(&mut self.object, serde_json::from_slice(json)?),
            PlanChannel::FootRight => put(&mut self.feet[0], serde_json::from_slice(json)?),
            PlanChannel::FootLeft => put(&mut self.feet[1], serde_json::from_slice(json)?),
            PlanChannel::Phase
            | PlanChannel::Transforms
            | PlanChannel::Scene
            | PlanChannel::Markers => true,
        })
    }

    /// The sample at `t`, when every slot is filled.
    fn sample(self, t: f64) -> Option<Sample> {
        Some(Sample {
            t,
            com: self.com?,
            zmp: self.zmp?,
            force: self.force?,
            hands: [self.hands[0]?, self.hands[1]?],
            object: self.object?,
            feet: match self.feet {
                [Some(r), Some(l)] => Some([r, l]),
                _ => None,
            },
        })
    }
}

/// The channels every sample has (all but `/phase` and the 3D view's; the feet's in a plan
/// that `walks`), in file order.
fn sample_channels(walks: bool) -> impl Iterator<Item = PlanChannel> {
    PlanChannel::ALL
        .iter()
        .copied()
        .filter(move |c| c.is_sample() && (walks || !c.is_foot()))
}

/// The file, record by record.
struct Records {
    path: String,
    /// Read 64 KiB at a time: a sample's dozen small records would be a dozen system calls
    /// each period otherwise (12 per 5 ms cycle, measured with strace).
    file: BufReader<File>,
    reader: LinearReader,
}

impl Records {
    fn corrupt(&self, message: String) -> StreamError {
        StreamError::Corrupt {
            path: self.path.clone(),
            message,
        }
    }

    fn not_a_plan(&self, message: String) -> StreamError {
        StreamError::NotAPlan {
            path: self.path.clone(),
            message,
        }
    }

    /// The next record of the file, or `None` at its end.
    fn next(&mut self) -> Result<Option<Record<'static>>, StreamError> {
        crate::format::guard::catching(|| self.read_next())
            .unwrap_or_else(|message| Err(self.corrupt(message)))
    }

    fn read_next(&mut self) -> Result<Option<Record<'static>>, StreamError> {
        loop {
            let event = match self.reader.next_event() {
                None => return Ok(None),
                Some(e) => e.map_err(|e| StreamError::Corrupt {
                    path: self.path.clone(),
                    message: e.to_string(),
                })?,
            };
            match event {
                LinearReadEvent::ReadRequest(need) => {
                    let buf = self.reader.insert(need);
                    let n = self.file.read(buf).map_err(|e| StreamError::Io {
                        path: self.path.clone(),
                        message: e.to_string(),
                    })?;
                    self.reader.notify_read(n);
                }
                LinearReadEvent::Record { opcode, data } => {
                    let record = mcap::parse_record(opcode, data)
                        .map_err(|e| StreamError::Corrupt {
                            path: self.path.clone(),
                            message: e.to_string(),
                        })?
                        .into_owned();
                    return Ok(Some(record));
                }
            }
        }
    }
}

/// A compiled plan, read one sample at a time.
pub struct ReferenceStream {
    records: Records,
    /// Channel id → channel (`None`: a channel play does not know).
    topics: BTreeMap<u16, Option<PlanChannel>>,
    metadata: BTreeMap<String, String>,
    plan: PlanMetadata,
    next_k: u64,
    finished: bool,
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

impl ReferenceStream {
    /// Opens `path` and reads up to its metadata record: the file must be complete (end magic)
    /// and a push or pull plan written by `wbc compile`.
    pub fn open(path: &Path) -> Result<Self, StreamError> {
        let shown = path.display().to_string();
        let io = |e: std::io::Error| StreamError::Io {
            path: shown.clone(),
            message: e.to_string(),
        };
        // A regular file only (a FIFO would block the open, a device never end).
        wbc_model::input::check(path, wbc_model::input::DATA).map_err(|e| StreamError::Io {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        let mut file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let mut tail = [0u8; 8];
        if len < 16 {
            return Err(StreamError::Corrupt {
                path: shown,
                message: format!("{len} bytes, too short"),
            });
        }
        file.seek(SeekFrom::End(-8)).map_err(io)?;
        file.read_exact(&mut tail).map_err(io)?;
        if &tail != MAGIC {
            return Err(StreamError::Corrupt {
                path: shown,
                message: "truncated: it does not end with the MCAP magic".into(),
            });
        }
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        let mut records = Records {
            path: shown,
            file: BufReader::with_capacity(1 << 16, file),
            // No record is longer than the file: a corrupt length must not be allocated.
            reader: LinearReader::new_with_options(
                LinearReaderOptions::default()
                    .with_record_length_limit(usize::try_from(len).unwrap_or(usize::MAX)),
            ),
        };
        let mut topics = BTreeMap::new();
        let (metadata, plan) = read_header(&mut records, &mut topics)?;
        Ok(Self {
            records,
            topics,
            metadata,
            plan,
            next_k: 0,
            finished: false,
        })
    }

    /// The `wbc.compile` metadata record, key by key.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// The `wbc.compile` metadata record, typed.
    pub fn plan(&self) -> &PlanMetadata {
        &self.plan
    }

    /// Control period [s].
    pub fn dt(&self) -> f64 {
        self.plan.dt_s
    }

    /// Time of the last sample [s].
    pub fn duration(&self) -> f64 {
        self.plan.duration_s
    }

    /// The phases listed in the metadata.
    pub fn phases(&self) -> &[Phase] {
        &self.plan.phases
    }

    /// Number of samples the file should hold.
    pub fn expected_samples(&self) -> u64 {
        (self.duration() / self.dt()).round() as u64 + 1
    }

    fn sample_err(&self, t_s: f64, message: String) -> StreamError {
        StreamError::Sample {
            path: self.records.path.clone(),
            t_s,
            message,
        }
    }

    /// At the end of the data: `None` after the last sample, else what is missing.
    fn at_end(
        &mut self,
        slots: &Slots,
        filled: usize,
        t: f64,
    ) -> Result<Option<Sample>, StreamError> {
        if filled == 0 && self.next_k >= self.expected_samples() {
            self.finished = true;
            return Ok(None);
        }
        let message = if filled == 0 {
            format!(
                "the file ends after {} of {} samples",
                self.next_k,
                self.expected_samples()
            )
        } else {
            let missing: Vec<&str> = sample_channels(self.plan.walks())
                .filter(|c| !slots.filled(*c))
                .map(PlanChannel::topic)
                .collect();
            format!("missing {}", missing.join(", "))
        };
        Err(self.sample_err(t, message))
    }

    /// The next sample, at t = k dt for k = 0, 1, …; `None` after the last one. A sample with a
    /// channel missing, at another time, or unreadable is an error.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, StreamError> {
        if self.finished {
            return Ok(None);
        }
        let t = self.next_k as f64 * self.dt();
        let want = ns(t);
        let mut slots = Slots::default();
        let mut filled = 0;
        let needed = sample_channels(self.plan.walks()).count();
        while filled < needed {
            let Some(record) = self.records.next()? else {
                return Err(self
                    .records
                    .corrupt("the file ended without a footer".into()));
            };
            let (header, data) = match record {
                Record::Channel(c) => {
                    self.topics.insert(c.id, PlanChannel::from_topic(&c.topic));
                    continue;
                }
                Record::Message { header, data } => (header, data),
                Record::DataEnd(_) | Record::Footer(_) => return self.at_end(&slots, filled, t),
                _ => continue,
            };
            let Some(&channel) = self.topics.get(&header.channel_id) else {
                return Err(self.records.corrupt(format!(
                    "message on undeclared channel {}",
                    header.channel_id
                )));
            };
            // /phase (also in the metadata) or a channel play does not use.
            let Some(c) = channel.filter(|c| c.is_sample()) else {
                continue;
            };
            if header.log_time != want {
                return Err(self.sample_err(
                    t,
                    format!(
                        "{} comes at t = {:.4} s: the sample is missing or late (dt = {} s)",
                        c.topic(),
                        header.log_time as f64 * 1e-9,
                        self.dt()
                    ),
                ));
            }
            let fresh = slots
                .fill(c, &data)
                .map_err(|e| self.sample_err(t, format!("{}: {e}", c.topic())))?;
            if !fresh {
                return Err(self.sample_err(t, format!("{} appears twice", c.topic())));
            }
            filled += 1;
        }
        self.next_k += 1;
        let sample = slots
            .sample(t)
            .ok_or_else(|| self.sample_err(t, "a channel is missing".into()))?;
        if !sample_is_finite(&sample) {
            return Err(self.sample_err(t, "a non-finite value".into()));
        }
        Ok(Some(sample))
    }
}

/// How many samples [`ReferenceStream::read_ahead`] decodes ahead of its reader at most
/// (1.28 s of a 5 ms plan; about 0.2 MB).
pub const READ_AHEAD_SAMPLES: usize = 256;
/// The samples handed over at once: the reader wakes the decoding thread once per batch,
/// not once per sample.
const READ_AHEAD_BATCH: usize = 32;

type Decoded = Result<Option<Sample>, StreamError>;

impl ReferenceStream {
    /// Runs `f` with this stream's samples decoded on a second thread, up to
    /// [`READ_AHEAD_SAMPLES`] ahead: a control loop that reads them through [`ReadAhead`]
    /// never waits on the file or on its decoding (the MCAP records and their JSON, ~40 000
    /// instructions a sample), as a robot's real-time thread never does I/O. The samples and
    /// errors are those of [`Self::next_sample`], in the same order; when `f` returns, the
    /// thread stops (having read up to [`READ_AHEAD_SAMPLES`] past what `f` took).
    pub fn read_ahead<R>(&mut self, f: impl FnOnce(&mut ReadAhead) -> R) -> Result<R, StreamError> {
        let path = self.records.path.clone();
        let batches = READ_AHEAD_SAMPLES / READ_AHEAD_BATCH;
        std::thread::scope(|scope| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Decoded>>(batches);
            // The emptied batches go back, so that neither side allocates once both run.
            let (back_tx, back_rx) = std::sync::mpsc::sync_channel::<Vec<Decoded>>(batches + 2);
            let this = &mut *self;
            std::thread::Builder::new()
                .name("wbc-read-ahead".into())
                .spawn_scoped(scope, move || {
                    let mut more = true;
                    while more {
                        let mut batch = back_rx
                            .try_recv()
                            .unwrap_or_else(|_| Vec::with_capacity(READ_AHEAD_BATCH));
                        while more && batch.len() < READ_AHEAD_BATCH {
                            let next = this.next_sample();
                            more = matches!(next, Ok(Some(_)));
                            batch.push(next);
                        }
                        // A send fails once the reader is gone: nothing more to read for.
                        if tx.send(batch).is_err() {
                            break;
                        }
                    }
                })
                .map_err(|e| StreamError::Io {
                    path: path.clone(),
                    message: format!("cannot start the thread that reads ahead: {e}"),
                })?;
            let mut ahead = ReadAhead {
                rx,
                back: back_tx,
                batch: Vec::new(),
                at: 0,
                done: false,
                path,
            };
            let out = f(&mut ahead);
            // The receiver goes before the scope joins the thread, which may wait to send.
            drop(ahead);
            Ok(out)
        })
    }
}

/// The samples of a [`ReferenceStream`] decoded ahead (see [`ReferenceStream::read_ahead`]).
pub struct ReadAhead {
    rx: std::sync::mpsc::Receiver<Vec<Decoded>>,
    back: std::sync::mpsc::SyncSender<Vec<Decoded>>,
    batch: Vec<Decoded>,
    at: usize,
    done: bool,
    path: String,
}

impl ReadAhead {
    /// The next sample, as [`ReferenceStream::next_sample`] gives it.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, StreamError> {
        while !self.done {
            if let Some(slot) = self.batch.get_mut(self.at) {
                self.at += 1;
                let next = std::mem::replace(slot, Ok(None));
                self.done = !matches!(next, Ok(Some(_)));
                return next;
            }
            self.batch.clear();
            let _ = self.back.try_send(std::mem::take(&mut self.batch));
            self.at = 0;
            match self.rx.recv() {
                Ok(batch) => self.batch = batch,
                Err(_) => {
                    self.done = true;
                    return Err(StreamError::Io {
                        path: self.path.clone(),
                        message: "the thread that reads ahead stopped".into(),
                    });
                }
            }
        }
        Ok(None)
    }
}

/// Reads up to the `wbc.compile` record (declaring the channels before it in `topics`) and
/// checks that it is a push or pull plan with a positive dt.
fn read_header(
    records: &mut Records,
    topics: &mut BTreeMap<u16, Option<PlanChannel>>,
) -> Result<(BTreeMap<String, String>, PlanMetadata), StreamError> {
    let metadata: BTreeMap<String, String> = loop {
        match records.next()? {
            None => return Err(records.corrupt("no metadata record".into())),
            Some(Record::Channel(c)) => {
                topics.insert(c.id, PlanChannel::from_topic(&c.topic));
            }
            Some(Record::Metadata(m)) if m.name == PLAN_METADATA => {
                break m.metadata.into_iter().collect();
            }
            Some(Record::Message { .. }) => {
                return Err(records.not_a_plan(format!(
                    "a message comes before the '{PLAN_METADATA}' metadata record; \
                     recompile it with this version of `wbc compile`"
                )));
            }
            Some(_) => {}
        }
    };
    let plan = PlanMetadata::from_record(&metadata)
        .map_err(|e| records.not_a_plan(format!("metadata record {PLAN_METADATA}: {e}")))?;
    if plan.task_kind.is_steps() {
        return Err(StreamError::Kick {
            path: records.path.clone(),
            kind: plan.task_kind.name(),
        });
    }
    let dt = plan.dt_s;
    if !(dt > 0.0 && dt.is_finite() && plan.duration_s.is_finite()) {
        return Err(records.not_a_plan(format!("dt_s = {dt} s is not positive")));
    }
    Ok((metadata, plan))
}

fn sample_is_finite(s: &Sample) -> bool {
    let hands = s.hands.iter().flat_map(|h| {
        h.pos
            .iter()
            .chain(&h.quat)
            .chain(&h.vel)
            .chain(&h.acc)
            .copied()
    });
    s.com
        .pos
        .iter()
        .chain(&s.com.vel)
        .chain(&s.com.acc)
        .copied()
        .chain(hands)
        .chain([
            s.force.reference,
            s.force.planned,
            s.object.displacement,
            s.object.velocity,
        ])
        .all(f64::is_finite)
}

/// Fills an empty slot; false when it was already filled.
fn put<T>(slot: &mut Option<T>, value: T) -> bool {
    slot.replace(value).is_none()
}

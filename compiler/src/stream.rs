//! Reading a compiled push/pull plan incrementally, one control period at a time, as `wbc play`
//! needs it: the file is never loaded whole, and a sample that is missing, late or malformed is
//! an error at that sample — never a silent zero.
//!
//! The metadata record comes first in files written by [`crate::mcap_io`], so the stream knows
//! the robot and dt before the first sample. Truncation is caught before the first sample too:
//! a complete MCAP file ends with the magic bytes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};

use crate::mcap_io::METADATA_NAME;
use crate::trajectory::{ComRef, ForceRef, HandRef, ObjectRef, Phase, Sample, ZmpRef};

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

/// The plan's channels, in the order they appear within a sample.
const TOPICS: [&str; 6] = [
    "/com",
    "/zmp",
    "/force",
    "/hand/right",
    "/hand/left",
    "/object",
];
const PHASE: &str = "/phase";
const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

#[derive(Default)]
struct Slots {
    com: Option<ComRef>,
    zmp: Option<ZmpRef>,
    force: Option<ForceRef>,
    hands: [Option<HandRef>; 2],
    object: Option<ObjectRef>,
}

/// A compiled plan, read one sample at a time.
pub struct ReferenceStream {
    path: String,
    file: File,
    reader: LinearReader,
    /// Channel id → index in [`TOPICS`] (6 for `/phase`, 7 for anything else).
    topics: BTreeMap<u16, usize>,
    metadata: BTreeMap<String, String>,
    dt: f64,
    duration: f64,
    next_k: u64,
    phases: Vec<Phase>,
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
        let mut file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        if path.is_dir() {
            return Err(StreamError::Io {
                path: shown,
                message: "is a directory, not an MCAP file".into(),
            });
        }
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
        let mut s = Self {
            path: shown,
            file,
            reader: LinearReader::new(),
            topics: BTreeMap::new(),
            metadata: BTreeMap::new(),
            dt: 0.0,
            duration: 0.0,
            next_k: 0,
            phases: Vec::new(),
            finished: false,
        };
        s.read_header()?;
        Ok(s)
    }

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
    fn next_record(&mut self) -> Result<Option<Record<'static>>, StreamError> {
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

    fn read_header(&mut self) -> Result<(), StreamError> {
        loop {
            match self.next_record()? {
                None => return Err(self.corrupt("no metadata record".into())),
                Some(Record::Channel(c)) => self.add_channel(c.id, &c.topic),
                Some(Record::Metadata(m)) if m.name == METADATA_NAME => {
                    self.metadata = m.metadata.into_iter().collect();
                    break;
                }
                Some(Record::Message { .. }) => {
                    return Err(self.not_a_plan(format!(
                        "a message comes before the '{METADATA_NAME}' metadata record; \
                         recompile it with this version of `wbc compile`"
                    )));
                }
                Some(_) => {}
            }
        }
        let kind = self.metadata.get("task_kind").cloned().unwrap_or_default();
        if kind != "push" && kind != "pull" {
            return Err(self.not_a_plan(format!(
                "task_kind '{kind}': `wbc play` plays push and pull plans"
            )));
        }
        let num = |s: &Self, k: &str| -> Result<f64, StreamError> {
            s.metadata
                .get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| s.not_a_plan(format!("metadata field {k} missing or not a number")))
        };
        self.dt = num(self, "dt_s")?;
        self.duration = num(self, "duration_s")?;
        if self.dt <= 0.0 {
            return Err(self.not_a_plan(format!("dt_s = {} s is not positive", self.dt)));
        }
        if let Some(p) = self.metadata.get("phases") {
            self.phases = serde_json::from_str(p)
                .map_err(|e| self.not_a_plan(format!("metadata field phases: {e}")))?;
        }
        Ok(())
    }

    fn add_channel(&mut self, id: u16, topic: &str) {
        let i = TOPICS
            .iter()
            .position(|t| *t == topic)
            .unwrap_or(if topic == PHASE { 6 } else { 7 });
        self.topics.insert(id, i);
    }

    /// The `wbc.compile` metadata record.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// Control period [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Time of the last sample [s].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The phases listed in the metadata.
    pub fn phases(&self) -> &[Phase] {
        &self.phases
    }

    /// Number of samples the file should hold.
    pub fn expected_samples(&self) -> u64 {
        (self.duration / self.dt).round() as u64 + 1
    }

    /// The next sample, at t = k dt for k = 0, 1, …; `None` after the last one. A sample with a
    /// channel missing, at another time, or unreadable is an error.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, StreamError> {
        if self.finished {
            return Ok(None);
        }
        let t = self.next_k as f64 * self.dt;
        let want = ns(t);
        let mut slots = Slots::default();
        let mut filled = 0;
        let sample_err = |s: &Self, message: String| StreamError::Sample {
            path: s.path.clone(),
            t_s: t,
            message,
        };
        while filled < TOPICS.len() {
            let Some(record) = self.next_record()? else {
                return Err(self.corrupt("the file ended without a footer".into()));
            };
            let (header, data) = match record {
                Record::Channel(c) => {
                    self.add_channel(c.id, &c.topic);
                    continue;
                }
                Record::Message { header, data } => (header, data),
                Record::DataEnd(_) | Record::Footer(_) => {
                    if filled == 0 && self.next_k >= self.expected_samples() {
                        self.finished = true;
                        return Ok(None);
                    }
                    let missing: Vec<&str> = TOPICS
                        .iter()
                        .zip(slot_filled(&slots))
                        .filter(|(_, f)| !f)
                        .map(|(t, _)| *t)
                        .collect();
                    return Err(sample_err(
                        self,
                        if filled == 0 {
                            format!(
                                "the file ends after {} of {} samples",
                                self.next_k,
                                self.expected_samples()
                            )
                        } else {
                            format!("missing {}", missing.join(", "))
                        },
                    ));
                }
                _ => continue,
            };
            let Some(&i) = self.topics.get(&header.channel_id) else {
                return Err(self.corrupt(format!(
                    "message on undeclared channel {}",
                    header.channel_id
                )));
            };
            if i >= 6 {
                continue; // /phase (also in the metadata) or a channel play does not use
            }
            if header.log_time != want {
                return Err(sample_err(
                    self,
                    format!(
                        "{} comes at t = {:.4} s: the sample is missing or late (dt = {} s)",
                        TOPICS[i],
                        header.log_time as f64 * 1e-9,
                        self.dt
                    ),
                ));
            }
            let bad = |e: serde_json::Error| StreamError::Sample {
                path: self.path.clone(),
                t_s: t,
                message: format!("{}: {e}", TOPICS[i]),
            };
            let json = &data[..];
            let fresh = match i {
                0 => put(&mut slots.com, serde_json::from_slice(json).map_err(bad)?),
                1 => put(&mut slots.zmp, serde_json::from_slice(json).map_err(bad)?),
                2 => put(&mut slots.force, serde_json::from_slice(json).map_err(bad)?),
                3 | 4 => put(
                    &mut slots.hands[i - 3],
                    serde_json::from_slice(json).map_err(bad)?,
                ),
                _ => put(
                    &mut slots.object,
                    serde_json::from_slice(json).map_err(bad)?,
                ),
            };
            if !fresh {
                return Err(sample_err(self, format!("{} appears twice", TOPICS[i])));
            }
            filled += 1;
        }
        self.next_k += 1;
        let sample = Sample {
            t,
            com: slots.com.expect("filled"),
            zmp: slots.zmp.expect("filled"),
            force: slots.force.expect("filled"),
            hands: [
                slots.hands[0].expect("filled"),
                slots.hands[1].expect("filled"),
            ],
            object: slots.object.expect("filled"),
        };
        if !sample_is_finite(&sample) {
            return Err(StreamError::Sample {
                path: self.path.clone(),
                t_s: t,
                message: "a non-finite value".into(),
            });
        }
        Ok(Some(sample))
    }
}

fn slot_filled(s: &Slots) -> [bool; 6] {
    [
        s.com.is_some(),
        s.zmp.is_some(),
        s.force.is_some(),
        s.hands[0].is_some(),
        s.hands[1].is_some(),
        s.object.is_some(),
    ]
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

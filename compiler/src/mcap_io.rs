//! The compiled file: one MCAP with a JSON channel per reference stream and a metadata record
//! holding the full task source, its SHA-256, the compiler version and the gains.
//!
//! Log times are trajectory times (ns from t = 0), never the wall clock, and nothing else in
//! the file depends on when or where it was written: the same task compiles to the same bytes.

use std::collections::BTreeMap;
use std::io::{Cursor, Write};
use std::path::Path;

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::robot::RobotDescription;
use crate::task::TaskSpec;
use crate::trajectory::Trajectory;

/// Name of the metadata record.
pub const METADATA_NAME: &str = "wbc.compile";

/// Why a file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum McapIoError {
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
    /// A message that is not the JSON the channel promises.
    #[error("{path}: channel {topic}: {message}")]
    BadMessage {
        /// The file.
        path: String,
        /// The channel.
        topic: String,
        /// What is wrong.
        message: String,
    },
}

/// The channels, their JSON schemas (draft 2020-12 subset, as Foxglove reads them).
const CHANNELS: &[(&str, &str, &str)] = &[
    (
        "/com",
        "wbc.ComRef",
        r#"{"type":"object","title":"CoM reference","properties":{"pos":{"type":"array","items":{"type":"number"},"description":"position [m]"},"vel":{"type":"array","items":{"type":"number"},"description":"velocity [m/s]"},"acc":{"type":"array","items":{"type":"number"},"description":"acceleration [m/s^2]"}}}"#,
    ),
    (
        "/zmp",
        "wbc.ZmpRef",
        r#"{"type":"object","title":"planned ZMP","properties":{"planned":{"type":"array","items":{"type":"number"},"description":"planned ZMP (x, y) [m]"},"reference":{"type":"array","items":{"type":"number"},"description":"ZMP reference (x, y) [m]"},"support_margin":{"type":"number","description":"signed distance inside the support polygon [m]"}}}"#,
    ),
    (
        "/force",
        "wbc.ForceRef",
        r#"{"type":"object","title":"hand force on the object along x (push > 0)","properties":{"reference":{"type":"number","description":"force profile [N]"},"planned":{"type":"number","description":"force the planned CoM balances (Eq. 64) [N]"}}}"#,
    ),
    ("/hand/right", "wbc.HandRef", HAND_SCHEMA),
    ("/hand/left", "wbc.HandRef", HAND_SCHEMA),
    (
        "/object",
        "wbc.ObjectRef",
        r#"{"type":"object","title":"planned object state","properties":{"displacement":{"type":"number","description":"[m]"},"velocity":{"type":"number","description":"[m/s]"},"acceleration":{"type":"number","description":"[m/s^2]"},"moving":{"type":"boolean"},"hinge_angle":{"type":"number","description":"[rad]"}}}"#,
    ),
    (
        "/phase",
        "wbc.Phase",
        r#"{"type":"object","title":"phase of the motion","properties":{"name":{"type":"string"},"start":{"type":"number","description":"[s]"},"end":{"type":"number","description":"[s]"}}}"#,
    ),
];

const HAND_SCHEMA: &str = r#"{"type":"object","title":"hand reference","properties":{"pos":{"type":"array","items":{"type":"number"},"description":"position [m]"},"quat":{"type":"array","items":{"type":"number"},"description":"orientation (w, x, y, z)"},"vel":{"type":"array","items":{"type":"number"},"description":"[m/s]"},"acc":{"type":"array","items":{"type":"number"},"description":"[m/s^2]"},"active":{"type":"boolean"},"contact":{"type":"boolean"}}}"#;

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// An MCAP file of JSON channels being written in memory, deterministically: no wall-clock
/// time anywhere, log times as given.
pub struct JsonMcap {
    w: mcap::Writer<Cursor<Vec<u8>>>,
    ids: Vec<u16>,
    seq: Vec<u32>,
}

impl JsonMcap {
    /// A file with these (topic, schema name, JSON schema) channels and, before any message,
    /// the metadata record `name`: a reader that streams the file sees it first.
    pub fn new(
        channels: &[(&str, &str, &str)],
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, String> {
        let e = |x: mcap::McapError| x.to_string();
        let opts = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(format!("wbc-compiler {}", env!("CARGO_PKG_VERSION")));
        let mut w = opts.create(Cursor::new(Vec::new())).map_err(e)?;
        let mut ids = Vec::new();
        for (topic, schema_name, schema) in channels {
            let sid = w
                .add_schema(schema_name, "jsonschema", schema.as_bytes())
                .map_err(e)?;
            ids.push(
                w.add_channel(sid, topic, "json", &BTreeMap::new())
                    .map_err(e)?,
            );
        }
        w.write_metadata(&mcap::records::Metadata {
            name: name.to_string(),
            metadata,
        })
        .map_err(e)?;
        let seq = vec![0; ids.len()];
        Ok(Self { w, ids, seq })
    }

    /// Writes `msg` as JSON on channel `ch` (its index in the list given to [`JsonMcap::new`])
    /// at trajectory time `t` [s].
    pub fn put<T: Serialize>(&mut self, ch: usize, t: f64, msg: &T) -> Result<(), String> {
        let data = serde_json::to_vec(msg).map_err(|x| x.to_string())?;
        let header = mcap::records::MessageHeader {
            channel_id: self.ids[ch],
            sequence: self.seq[ch],
            log_time: ns(t),
            publish_time: ns(t),
        };
        self.seq[ch] += 1;
        self.w
            .write_to_known_channel(&header, &data)
            .map_err(|x| x.to_string())
    }

    /// Adds a further metadata record `name` (e.g. a summary known only at the end).
    pub fn put_metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), String> {
        self.w
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata,
            })
            .map_err(|x| x.to_string())
    }

    /// Ends the file and returns its bytes.
    pub fn finish(mut self) -> Result<Vec<u8>, String> {
        self.w.finish().map_err(|x| x.to_string())?;
        Ok(self.w.into_inner().into_inner())
    }
}

/// The metadata every compiled file carries: the task (name, kind, full source and its
/// SHA-256), the compiler version, dt and the robot.
pub fn task_metadata(
    name: &str,
    kind: &str,
    source: &str,
    dt: f64,
    duration: f64,
    robot: &RobotDescription,
) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    let mut add = |k: &str, v: String| {
        meta.insert(k.to_string(), v);
    };
    add("task_name", name.to_string());
    add("task_kind", kind.to_string());
    add("task_source", source.to_string());
    add("task_sha256", sha256_hex(source.as_bytes()));
    add("compiler_version", env!("CARGO_PKG_VERSION").to_string());
    add("dt_s", format!("{dt}"));
    add("duration_s", format!("{duration}"));
    add("model_name", robot.model_name.clone());
    add("model_sha256", robot.model_sha256.clone());
    add("robot_mass_kg", format!("{}", robot.mass_kg));
    meta
}

/// The compiled file's bytes.
pub fn to_bytes(
    spec: &TaskSpec,
    source: &str,
    robot: &RobotDescription,
    traj: &Trajectory,
) -> Result<Vec<u8>, String> {
    let kind = match spec.kind {
        crate::task::TaskKind::Push => "push",
        crate::task::TaskKind::Pull => "pull",
    };
    let mut meta = task_metadata(
        &spec.name,
        kind,
        source,
        traj.dt,
        traj.samples.last().map_or(0.0, |s| s.t),
        robot,
    );
    let mut add = |k: &str, v: String| {
        meta.insert(k.to_string(), v);
    };
    add("com_height_m", format!("{}", spec.com.height_m));
    add("hand_height_m", format!("{}", spec.hands.height_m));
    add("limiter_horizon_s", format!("{}", spec.limiter.horizon_s));
    add("preview", json(&spec.preview));
    add("gains", json(&traj.gains));
    add("phases", json(&traj.phases));
    add("warnings", json(&traj.warnings));
    if let Some(x) = hand_goal_x(spec, traj) {
        add("hand_goal_x_m", format!("{x}"));
    }
    let mut f = JsonMcap::new(CHANNELS, METADATA_NAME, meta)?;
    let mut phase = 0;
    for s in &traj.samples {
        while phase < traj.phases.len() && traj.phases[phase].start <= s.t + 1e-12 {
            f.put(6, s.t, &traj.phases[phase])?;
            phase += 1;
        }
        f.put(0, s.t, &s.com)?;
        f.put(1, s.t, &s.zmp)?;
        f.put(2, s.t, &s.force)?;
        f.put(3, s.t, &s.hands[0])?;
        f.put(4, s.t, &s.hands[1])?;
        f.put(5, s.t, &s.object)?;
    }
    f.finish()
}

/// x_hand^ref of Eq. (70): the farthest x an active hand reaches along the push (or pull)
/// direction while on the straight part of the motion [m].
pub fn hand_goal_x(spec: &TaskSpec, traj: &Trajectory) -> Option<f64> {
    let sign = spec.kind.sign();
    traj.samples
        .iter()
        .filter(|s| s.object.hinge_angle == 0.0)
        .flat_map(|s| s.hands.iter().filter(|h| h.active && h.contact))
        .map(|h| h.pos[0])
        .max_by(|a, b| (sign * a).total_cmp(&(sign * b)))
}

/// The temporary name under which `path` is written before its rename: `.NAME.PID.tmp` in
/// the same folder (so the rename stays on one file system). `None` when `path` has no file
/// name.
pub fn temp_path_beside(path: &Path) -> Option<std::path::PathBuf> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name()?.to_string_lossy();
    Some(dir.join(format!(".{name}.{}.tmp", std::process::id())))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, then a rename.
/// On any failure the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), McapIoError> {
    let shown = path.display().to_string();
    let io = |m: String| McapIoError::Io {
        path: shown.clone(),
        message: m,
    };
    let tmp = temp_path_beside(path).ok_or_else(|| io("not a file name".into()))?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(err) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(err.to_string()));
    }
    Ok(())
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

    /// One number of every message of `topic`, found by `path` (object keys, or array indices
    /// as digits), with its log time: (t [s], value). Messages without it are skipped.
    pub fn series(&self, topic: &str, path: &[&str]) -> Vec<(f64, f64)> {
        self.messages(topic)
            .iter()
            .filter_map(|(t, v)| {
                let mut v = v;
                for p in path {
                    v = match p.parse::<usize>() {
                        Ok(i) => v.get(i)?,
                        Err(_) => v.get(*p)?,
                    };
                }
                Some((*t as f64 * 1e-9, v.as_f64()?))
            })
            .collect()
    }
}

/// Reads a whole MCAP file with JSON channels. A truncated or corrupt file is an error.
pub fn read(path: &Path) -> Result<McapContents, McapIoError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| McapIoError::Io {
        path: shown.clone(),
        message: e.to_string(),
    })?;
    read_bytes(&bytes, &shown)
}

/// Reads MCAP bytes (see [`read`]); `path` is only used in messages.
pub fn read_bytes(bytes: &[u8], path: &str) -> Result<McapContents, McapIoError> {
    use mcap::records::Record;
    let corrupt = |m: String| McapIoError::Corrupt {
        path: path.to_string(),
        message: m,
    };
    let reader = mcap::read::ChunkFlattener::new(bytes).map_err(|e| corrupt(e.to_string()))?;
    let mut out = McapContents::default();
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut saw_footer = false;
    for record in reader {
        match record.map_err(|e| corrupt(e.to_string()))? {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name.clone());
            }
            Record::Channel(c) => {
                let entry = out.channels.entry(c.topic.clone()).or_default();
                entry.schema = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                topics.insert(c.id, c.topic);
            }
            Record::Message { header, data } => {
                let topic = topics.get(&header.channel_id).ok_or_else(|| {
                    corrupt(format!("message on unknown channel {}", header.channel_id))
                })?;
                let value: serde_json::Value =
                    serde_json::from_slice(&data).map_err(|e| McapIoError::BadMessage {
                        path: path.to_string(),
                        topic: topic.clone(),
                        message: e.to_string(),
                    })?;
                out.channels
                    .get_mut(topic)
                    .expect("channel recorded")
                    .messages
                    .push((header.log_time, value));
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

/// Serialises `value` as compact JSON (for the CLI's summaries).
pub fn json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

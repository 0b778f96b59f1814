//! The file formats of `wbc_compiler::format`: every file reads back as written, the channel
//! schemas describe their messages, files from before the typed metadata still read, and a
//! file wbc did not write is refused with the reason.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Serialize;
use wbc_compiler::compile::{Compiled, Plan};
use wbc_compiler::format::log::{self, PlaySettings, PlayedMass};
use wbc_compiler::format::plan::{self, PLAN_FORMAT_VERSION};
use wbc_compiler::format::{
    Compression, FileChannel, FormatError, KickChannel, KickFile, LogChannel, Output, PlanChannel,
    PlanFile, PlanKind, PlanMetadata, PlayLog, PlayLogWriter, PlayMetadata, PlaySummary, WbcFile,
    Writer, kick,
};
use wbc_compiler::stream::{ReferenceStream, StreamError};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::{CompileOptions, TaskSource, compile};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn compiled(task: &str) -> Compiled {
    let src = TaskSource::read(&repo(&format!("tasks/{task}.toml"))).unwrap();
    compile(
        &src,
        &CompileOptions {
            allow_infeasible: true,
            ..CompileOptions::default()
        },
    )
    .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("wbc-format-{}-{name}", std::process::id()))
}

/// Equal to within the last bits that a JSON round trip may change.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-15 * a.abs().max(1.0)
}

fn keys<M: Serialize>(m: &M) -> BTreeSet<String> {
    match serde_json::to_value(m).unwrap() {
        serde_json::Value::Object(o) => o.keys().cloned().collect(),
        other => panic!("not an object: {other}"),
    }
}

/// Checks a channel's schema against the keys its messages serialize to.
fn check_schema<C: FileChannel>(c: C, message_keys: BTreeSet<String>) {
    let schema = c.schema().json().expect("a JSON channel");
    let text = schema.to_string();
    assert_eq!(schema["type"], "object", "{c:?}: {text}");
    assert!(
        schema["$schema"].as_str().unwrap().contains("2020-12"),
        "{c:?}"
    );
    assert!(
        !text.contains("$ref"),
        "{c:?}: subschemas are inlined: {text}"
    );
    let props = schema["properties"].as_object().expect("properties");
    assert_eq!(
        props.keys().cloned().collect::<BTreeSet<_>>(),
        message_keys,
        "{c:?}"
    );
    for (k, p) in props {
        assert!(p["description"].is_string(), "{c:?}.{k} has no description");
    }
}

#[test]
fn channel_schemas_are_generated_from_their_messages() {
    let c = compiled("push_box_10kg");
    let m = c.motion().unwrap();
    let s = &m.traj.samples[0];
    // A push that walks also carries its feet.
    let walking = compiled("push_walk_10kg");
    let feet = walking.motion().unwrap().traj.samples[0]
        .feet
        .expect("a walking push's feet");
    for ch in PlanChannel::ALL {
        let k = match ch {
            PlanChannel::Com => keys(&s.com),
            PlanChannel::Zmp => keys(&s.zmp),
            PlanChannel::Force => keys(&s.force),
            PlanChannel::HandRight | PlanChannel::HandLeft => keys(&s.hands[0]),
            PlanChannel::Object => keys(&s.object),
            PlanChannel::Phase => keys(&m.traj.phases[0]),
            PlanChannel::FootRight | PlanChannel::FootLeft => keys(&feet[0]),
            PlanChannel::Transforms | PlanChannel::Scene | PlanChannel::Markers => {
                assert_eq!(ch.schema().message_encoding, "protobuf");
                continue;
            }
        };
        check_schema(*ch, k);
    }
    let k = compiled("kick");
    let Plan::Kick { traj, .. } = &k.plan else {
        panic!("a kick")
    };
    let s = &traj.samples[0];
    for ch in KickChannel::ALL {
        let k = match ch {
            KickChannel::Com => keys(&s.com),
            // A walk's ZMP also carries its reference (a kick's omits it).
            KickChannel::Zmp => keys(&wbc_compiler::kick::KickZmp {
                planned: s.zmp,
                reference: Some(s.zmp),
            }),
            KickChannel::FootRight | KickChannel::FootLeft => keys(&s.feet[0]),
            KickChannel::Phase => keys(&traj.phases[0]),
        };
        check_schema(*ch, k);
    }
    for ch in LogChannel::ALL {
        let k = match ch {
            LogChannel::Joints => keys(&log::LogJoints::default()),
            LogChannel::Com => keys(&log::LogCom::default()),
            LogChannel::Zmp => keys(&log::LogZmp::default()),
            LogChannel::Hands => keys(&log::LogHands::default()),
            LogChannel::Feet => keys(&log::LogFeet::default()),
            LogChannel::Base => keys(&log::LogBase::default()),
            LogChannel::Object => keys(&log::LogObject::default()),
            LogChannel::Gzmp => keys(&log::LogGzmp::default()),
            LogChannel::State => keys(&log::LogState::default()),
            LogChannel::Timing => keys(&log::LogTiming::default()),
            LogChannel::Transforms | LogChannel::Scene | LogChannel::Markers => {
                // Foxglove's own schemas, as the SDK encodes them.
                let s = ch.schema();
                assert_eq!(
                    (s.message_encoding, s.schema_encoding),
                    ("protobuf", "protobuf")
                );
                assert!(ch.schema_name().starts_with("foxglove.") && !s.data.is_empty());
                continue;
            }
        };
        check_schema(*ch, k);
    }
    // Units are in the descriptions.
    let com = PlanChannel::Com.schema().json().unwrap();
    assert_eq!(com["properties"]["vel"]["description"], "Velocity [m/s].");
    assert_eq!(
        PlanChannel::from_topic("/hand/left"),
        Some(PlanChannel::HandLeft)
    );
    assert_eq!(LogChannel::Timing.topic(), "/play/timing");
    assert_eq!(KickChannel::Zmp.schema_name(), "wbc.KickZmp");
}

#[test]
fn a_plan_reads_back_as_written() {
    let c = compiled("pull_fridge_door");
    let m = c.motion().unwrap();
    let bytes = c.to_bytes().unwrap();
    let f = PlanFile::from_bytes(&bytes, "plan").unwrap();
    let want = PlanMetadata::for_motion(&m.spec, &c.source, &c.robot, &m.traj);
    assert_eq!(f.metadata.format_version, PLAN_FORMAT_VERSION);
    assert_eq!(f.metadata.task_kind, PlanKind::Pull);
    // The top-level numbers and the task spec read back exactly.
    assert_eq!(f.metadata.dt_s.to_bits(), want.dt_s.to_bits());
    assert_eq!(
        f.metadata.robot_mass_kg.to_bits(),
        c.robot.mass_kg.to_bits()
    );
    assert_eq!(f.metadata.hand_goal_x_m, want.hand_goal_x_m);
    assert_eq!(f.metadata.task_spec.as_ref(), Some(&m.spec));
    assert_eq!(f.metadata.phases, m.traj.phases);
    let (g, h) = (
        f.metadata.gains.as_ref().unwrap(),
        want.gains.as_ref().unwrap(),
    );
    assert_eq!(g.g_p.len(), h.g_p.len());
    assert!(g.g_p.iter().zip(&h.g_p).all(|(a, b)| close(*a, *b)));
    assert_eq!(g.support_polygon.len(), h.support_polygon.len());
    assert_eq!(f.com.len(), m.traj.samples.len());
    for (k, s) in m.traj.samples.iter().enumerate() {
        assert_eq!(f.com[k].0, (s.t * 1e9).round() * 1e-9);
        assert!(close(f.com[k].1.pos[0], s.com.pos[0]));
        assert!(close(f.force[k].1.reference, s.force.reference));
        assert_eq!(f.hands[1][k].1.contact, s.hands[1].contact);
        assert_eq!(f.object[k].1.moving, s.object.moving);
        assert!(close(f.zmp[k].1.support_margin, s.zmp.support_margin));
    }
    assert_eq!(f.phases.len(), m.traj.phases.len());
    assert!(f.channels.iter().all(|ch| ch.messages > 0));
    // The stream sees the same record, parsed once.
    let path = scratch("plan.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let stream = ReferenceStream::open(&path).unwrap();
    assert_eq!(stream.plan(), &f.metadata);
    assert_eq!(stream.metadata()["task_name"], "pull_fridge_door");
    assert!(matches!(WbcFile::read(&path).unwrap(), WbcFile::Plan(_)));
    assert!(matches!(
        KickFile::read(&path),
        Err(FormatError::WrongKind { .. })
    ));
    let _ = std::fs::remove_file(path);
}

#[test]
fn every_bundled_task_spec_reads_back_exactly() {
    let robot = compiled("push_box_10kg").robot;
    let mut n = 0;
    for e in std::fs::read_dir(repo("tasks")).unwrap().flatten() {
        let text = std::fs::read_to_string(e.path()).unwrap();
        let Ok(mut spec) = TaskSpec::from_toml(&text, "t") else {
            continue; // the kick
        };
        // Which durations the file left out is not part of the record: a plan records the
        // spec with every duration chosen.
        spec.free = Default::default();
        let meta = PlanMetadata {
            task_spec: Some(spec.clone()),
            ..PlanMetadata::new(spec.kind.into(), &spec.name, &text, 0.005, 1.0, &robot)
        };
        let back = PlanMetadata::from_record(&meta.to_record().unwrap()).unwrap();
        assert_eq!(back, meta, "{}", e.path().display());
        n += 1;
    }
    assert!(n >= 7, "{n} tasks");
}

#[test]
fn a_kick_reads_back_as_written() {
    let c = compiled("kick");
    let Plan::Kick { traj, .. } = &c.plan else {
        panic!("a kick")
    };
    let path = scratch("kick.mcap");
    std::fs::write(&path, c.to_bytes().unwrap()).unwrap();
    let f = KickFile::read(&path).unwrap();
    assert_eq!(f.metadata.task_kind, PlanKind::Kick);
    assert_eq!(f.metadata.task_spec, None);
    assert_eq!(f.metadata.phases, traj.phases);
    assert_eq!(f.com.len(), traj.samples.len());
    assert_eq!(f.feet[0][10].1, traj.samples[10].feet[0]);
    assert!(close(f.zmp[99].1.planned[1], traj.samples[99].zmp[1]));
    assert!(matches!(WbcFile::read(&path).unwrap(), WbcFile::Kick(_)));
    let e = PlanFile::read(&path).unwrap_err().to_string();
    assert!(e.contains("kick"), "{e}");
    let e = ReferenceStream::open(&path).err().unwrap();
    assert!(matches!(e, StreamError::Kick { .. }), "{e}");
    let _ = std::fs::remove_file(path);
}

fn summary() -> PlaySummary {
    PlaySummary {
        task: "push_box_10kg".into(),
        scene: "push_box".into(),
        object_mass_kg: None,
        friction: Some(0.25),
        speed_limit: true,
        conventional: false,
        fell: true,
        fall_reason: Some("body 'r_wrist' touched the floor".into()),
        fall_time_s: Some(3.5),
        aborted_at_s: None,
        abort_reason: None,
        object_displacement_m: 0.125,
        object_settled_at_s: Some(5.5),
        zmp_margin_min_m: Some(-0.5),
        zmp_margin_min_at_s: Some(3.25),
        gzmp_margin_min_m: None,
        zmp_at_edge_s: 0.5,
        hand_force_peak_n: 40.0,
        sensor_force_peak_n: None,
        sensor_force_reached_at_s: None,
        door_angle_deg: None,
        door_open_30deg_at_s: None,
        hand_cmd_acc_peak_mps2: 0.5,
        hand_acc_peak_mps2: 0.75,
        hand_compliance_mm_per_n: [0.125, 0.25],
        speed_limited_cycles: 3,
        joint_limit_clamps: 2,
        clamped_joints: vec!["R_KNEE_P".into(), "L_KNEE_P".into()],
        rmc_clamped: 1,
        joints_at_speed_limit: Vec::new(),
        unreachable_cycles: 4,
        duration_s: 3.5,
        cycles: 700,
        dt_s: 0.005,
        physics_dt_s: 0.001,
        realtime_factor: 12.5,
        controller_us_p50: 10.5,
        controller_us_p99: 40.25,
        controller_us_max: 150.0,
        force_tracking_rms_n: Some(3.5),
        force_ratio: Some(0.82),
        force_chatter_n: Some(2.2),
        zmp_tracking_rms_m: Some(0.01),
        zmp_deviation_max_m: Some(0.043),
        distance_ratio: Some(0.79),
        method: Some("rmc".into()),
        kick: None,
        walk: None,
    }
}

#[test]
fn a_play_log_reads_back_as_written() {
    let c = compiled("push_box_10kg");
    let m = c.motion().unwrap();
    let metadata = PlayMetadata {
        plan: PlanMetadata::for_motion(&m.spec, &c.source, &c.robot, &m.traj),
        play: PlaySettings {
            scene: "push_box".into(),
            speed_limit: false,
            object_mass_kg: PlayedMass::Fixed,
            friction: 0.5,
            physics_dt_s: 0.001,
        },
    };
    let record = metadata.to_record().unwrap();
    assert_eq!(record["play_object_mass_kg"], "inf");
    assert_eq!(record["play_scene"], "push_box");
    assert_eq!(record["task_name"], "push_box_10kg");
    let mut w = PlayLogWriter::new(&metadata, Output::default()).unwrap();
    let zmp = log::LogZmp {
        measured: Some([0.5, -0.25]),
        margin: None,
        support_n: 370.5,
        planned: Some([0.25, 0.0]),
    };
    let state = log::LogState {
        qpos: vec![0.0, 0.25, 1.5],
    };
    for k in 0..3 {
        let t = k as f64 * 0.005;
        w.write(log::JOINTS, t, &log::LogJoints::default()).unwrap();
        w.write(log::ZMP, t, &zmp).unwrap();
        w.write(log::STATE, t, &state).unwrap();
    }
    let bytes = w.finish(&summary()).unwrap();
    let l = PlayLog::from_bytes(&bytes, "log").unwrap();
    assert_eq!(l.metadata.play, metadata.play);
    assert_eq!(l.metadata.plan.task_spec, metadata.plan.task_spec);
    assert_eq!(l.summary.as_ref(), Some(&summary()));
    assert_eq!(l.zmp.len(), 3);
    assert_eq!(l.zmp[2], (0.01, zmp));
    assert_eq!(l.state[1].1, state);
    assert!(l.com.is_empty() && l.timing.is_empty());
    // The message JSON is the player's: `null` kept for an absent value.
    let raw = wbc_compiler::mcap_io::read_bytes(&bytes, "log").unwrap();
    assert_eq!(
        raw.messages("/play/zmp")[0].1,
        serde_json::json!({
            "measured": [0.5, -0.25], "margin": null, "support_n": 370.5, "planned": [0.25, 0.0]
        })
    );
    assert_eq!(
        raw.metadata["wbc.play.summary"]["fall_reason"],
        "body 'r_wrist' touched the floor"
    );
}

/// A kick's summary keeps its `kick_*` keys flat in the record and reads back whole; a push's
/// has none and reads back without.
#[test]
fn a_kick_or_walk_summary_reads_back_with_its_outcome() {
    let kick = PlaySummary {
        method: Some("ik-only".into()),
        kick: Some(wbc_compiler::format::KickOutcome {
            kick_end_s: 4.0,
            kick_zmp_deflection_after_m: [0.0625, 0.03125],
            kick_zmp_deflection_single_support_m: [0.125, 0.0625],
            kick_zmp_off_plan_max_m: [0.05, 0.025],
            kick_swing_foot_error_max_m: 0.0125,
            kick_com_error_max_m: 0.02,
            kick_waist_yaw_max_deg: 1.5,
            kick_waist_tilt_max_deg: 0.75,
        }),
        ..summary()
    };
    let walk = PlaySummary {
        walk: Some(wbc_compiler::format::WalkOutcome {
            walk_steps: 3,
            walk_landing_error_m: vec![0.001, 0.0025],
            walk_landing_error_max_m: Some(0.0025),
            walk_step_zmp_margin_min_m: vec![Some(0.03), None, Some(-0.5)],
            walk_distance_m: 0.75,
            walk_com_error_max_m: 0.0125,
            walk_waist_yaw_max_deg: 0.25,
            base_xy_final_m: Some([1.0, 0.0125]),
            base_yaw_final_rad: Some(1.5),
            walk_landings_moved: Some(1),
            walk_landing_move_max_m: Some(0.0625),
        }),
        ..summary()
    };
    for s in [kick, walk, summary()] {
        let record = wbc_compiler::format::metadata::to_metadata(&s).unwrap();
        assert_eq!(record.contains_key("kick_end_s"), s.kick.is_some());
        assert_eq!(record.contains_key("walk_steps"), s.walk.is_some());
        assert!(!record.contains_key("kick") && !record.contains_key("walk"));
        let back: PlaySummary = wbc_compiler::format::metadata::from_metadata(&record).unwrap();
        assert_eq!(back, s);
    }
}

#[test]
fn a_reader_that_stops_early_stops_the_read_ahead() {
    let path = scratch("read-ahead.mcap");
    std::fs::write(&path, compiled("push_box_10kg").to_bytes().unwrap()).unwrap();
    let mut stream = ReferenceStream::open(&path).unwrap();
    let expected = stream.expected_samples();
    assert!(expected > 1000);
    // One sample of 1401 taken: the thread, blocked on a full channel, must end with it.
    let first = stream.read_ahead(|r| r.next_sample()).unwrap().unwrap();
    assert_eq!(first.map(|s| s.t), Some(0.0));
    let mut all = ReferenceStream::open(&path).unwrap();
    let n = all
        .read_ahead(|r| {
            let mut n = 0;
            while r.next_sample().unwrap().is_some() {
                n += 1;
            }
            // Past the end it stays at the end.
            assert!(r.next_sample().unwrap().is_none());
            n
        })
        .unwrap();
    assert_eq!(n, expected);
}

#[test]
fn files_written_before_format_2_still_read() {
    let plan = PlanFile::read(&fixture("plan-v1.mcap")).unwrap();
    assert_eq!(plan.metadata.format_version, 1);
    let spec = TaskSpec::from_toml(&plan.metadata.task_source, "t").unwrap();
    assert_eq!(plan.metadata.task_spec.as_ref(), Some(&spec), "upgraded");
    assert_eq!(plan.com.len(), 10);
    let mut stream = ReferenceStream::open(&fixture("plan-v1.mcap")).unwrap();
    let mut n = 0;
    while stream.next_sample().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 10);
    let l = PlayLog::read(&fixture("log-v1.mcap")).unwrap();
    assert_eq!(l.metadata.plan.format_version, 1);
    assert_eq!(l.metadata.play.scene, "push_box");
    assert_eq!(l.metadata.play.object_mass_kg, PlayedMass::Kg(10.0));
    assert!(l.metadata.play.speed_limit);
    let s = l.summary.expect("the summary");
    assert_eq!(
        (s.task.as_str(), s.scene.as_str()),
        ("push_box_10kg", "push_box")
    );
    assert_eq!(s.fall_reason, None);
    assert!(!s.fell && s.cycles == 1400);
    // Cycles at 5, 10, 15 and 20 ms, every channel.
    let counts = [
        l.joints.len(),
        l.com.len(),
        l.zmp.len(),
        l.hands.len(),
        l.object.len(),
        l.gzmp.len(),
        l.state.len(),
        l.timing.len(),
    ];
    assert_eq!(counts, [4; 8]);
    // All but /play/feet, /play/base and the three 3D channels, which came later; they read
    // as empty.
    assert_eq!(l.channels.len(), LogChannel::ALL.len() - 5);
    assert!(l.feet.is_empty() && l.base.is_empty());
    assert!(l.transforms.is_empty() && l.scene.is_empty() && l.markers.is_empty());
    assert_eq!(l.joints[3].0, 0.02);
    assert_eq!(l.joints[0].1.target.len(), l.joints[0].1.measured.len());
    assert!(matches!(
        WbcFile::read(&fixture("log-v1.mcap")).unwrap(),
        WbcFile::Log(_)
    ));
}

/// An MCAP file of JSON channels `(topic, schema name)`, the metadata record `record` and one
/// message at t = 0 on the first channel, written with the mcap crate alone.
fn raw_mcap(
    name: &str,
    channels: &[(&str, &str)],
    record: (&str, BTreeMap<String, String>),
    first: &str,
) -> PathBuf {
    let mut w = mcap::WriteOptions::new()
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let mut ids = Vec::new();
    for (topic, schema) in channels {
        let sid = w.add_schema(schema, "jsonschema", b"{}").unwrap();
        ids.push(w.add_channel(sid, topic, "json", &BTreeMap::new()).unwrap());
    }
    w.write_metadata(&mcap::records::Metadata {
        name: record.0.into(),
        metadata: record.1,
    })
    .unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: ids[0],
        sequence: 0,
        log_time: 0,
        publish_time: 0,
    };
    w.write_to_known_channel(&header, first.as_bytes()).unwrap();
    w.finish().unwrap();
    let path = scratch(name);
    std::fs::write(&path, w.into_inner().into_inner()).unwrap();
    path
}

/// A plan whose record or first `/com` message has been tampered with.
fn tampered(name: &str, edit: impl FnOnce(&mut BTreeMap<String, String>), com: &str) -> PathBuf {
    let c = compiled("push_box_10kg");
    let m = c.motion().unwrap();
    let mut record = PlanMetadata::for_motion(&m.spec, &c.source, &c.robot, &m.traj)
        .to_record()
        .unwrap();
    edit(&mut record);
    let chans: Vec<(&str, &str)> = PlanChannel::ALL
        .iter()
        .map(|c| (c.topic(), c.schema_name()))
        .collect();
    raw_mcap(name, &chans, ("wbc.compile", record), com)
}

#[test]
fn files_wbc_did_not_write_are_refused_with_the_reason() {
    let good = r#"{"pos":[0,0,0.7],"vel":[0,0,0],"acc":[0,0,0]}"#;
    let p = tampered(
        "bad-dt.mcap",
        |r| drop(r.insert("dt_s".into(), "fast".into())),
        good,
    );
    let e = PlanFile::read(&p).unwrap_err().to_string();
    assert!(
        e.contains("wbc.compile") && e.contains("dt_s = fast"),
        "{e}"
    );
    let e = ReferenceStream::open(&p).err().unwrap().to_string();
    assert!(e.contains("dt_s = fast"), "{e}");
    let p2 = tampered(
        "newer.mcap",
        |r| drop(r.insert("format_version".into(), "99".into())),
        good,
    );
    let e = PlanFile::read(&p2).unwrap_err().to_string();
    assert!(e.contains("newer wbc"), "{e}");
    let p3 = tampered("bad-com.mcap", |_| {}, r#"{"pos":[0,0]}"#);
    let e = PlanFile::read(&p3).unwrap_err().to_string();
    assert!(e.contains("/com") && e.contains("t = 0.0000 s"), "{e}");
    let p4 = tampered("foreign.mcap", |r| r.clear(), good);
    // A valid MCAP file that wbc did not write.
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
    let sid = w.add_schema("x", "jsonschema", b"{}").unwrap();
    let ch = w.add_channel(sid, "/x", "json", &BTreeMap::new()).unwrap();
    let header = mcap::records::MessageHeader {
        channel_id: ch,
        sequence: 0,
        log_time: 0,
        publish_time: 0,
    };
    w.write_to_known_channel(&header, b"1").unwrap();
    w.finish().unwrap();
    std::fs::write(&p4, w.into_inner().into_inner()).unwrap();
    let e = WbcFile::read(&p4).unwrap_err().to_string();
    assert!(e.contains("not a file from `wbc compile`"), "{e}");
    let e = PlayLog::read(&p4).unwrap_err().to_string();
    assert!(e.contains("not a log from `wbc play --log`"), "{e}");
    for f in [p, p2, p3, p4] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn a_typed_writer_puts_each_message_on_its_channel() {
    let c = compiled("push_box_10kg");
    let m = c.motion().unwrap();
    let mut w = Writer::plan(
        &PlanMetadata::for_motion(&m.spec, &c.source, &c.robot, &m.traj),
        Compression::Zstd,
        false,
    )
    .unwrap();
    w.write(plan::PHASE, 0.0, &m.traj.phases[0]).unwrap();
    w.write_sample(&m.traj.samples[0]).unwrap();
    let f = PlanFile::from_bytes(&w.finish().unwrap(), "one").unwrap();
    assert_eq!(f.com.len(), 1);
    assert_eq!(f.hands[0].len(), 1);
    assert_eq!(f.hands[1][0].1, m.traj.samples[0].hands[1]);
    assert_eq!(f.phases[0].1, m.traj.phases[0]);
    assert_eq!(plan::HANDS[1].channel(), PlanChannel::HandLeft);
    assert_eq!(kick::FOOT_LEFT.channel().topic(), "/foot/left");
}

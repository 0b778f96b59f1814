//! Field-by-field comparison of two trajectory files (`wbc diff`), for regression tests in CI.

use serde::Serialize;

use crate::mcap_io::McapContents;

/// One channel's comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelDiff {
    /// Topic.
    pub topic: String,
    /// Messages in A and in B.
    pub messages: [usize; 2],
    /// Largest absolute difference over every numeric field and message (infinite when a
    /// non-numeric field differs or a field is missing on one side).
    pub max_abs_error: f64,
    /// The field where it occurs, e.g. `pos[0]`.
    pub worst_field: String,
    /// Trajectory time of the first message whose difference exceeds the tolerance [s].
    pub first_exceeded_s: Option<f64>,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffReport {
    /// Tolerance on absolute differences.
    pub tolerance: f64,
    /// Channels in both files.
    pub channels: Vec<ChannelDiff>,
    /// Topics only in A.
    pub only_in_a: Vec<String>,
    /// Topics only in B.
    pub only_in_b: Vec<String>,
    /// Whether every common channel agrees within the tolerance, with the same message count
    /// and times, and both files have the same channels.
    pub within_tolerance: bool,
}

fn bump(worst: &mut (f64, String), e: f64, p: &str) {
    let e = if e.is_nan() { f64::INFINITY } else { e };
    if e > worst.0 {
        *worst = (e, p.to_string());
    }
}

fn walk(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &mut String,
    worst: &mut (f64, String),
) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => bump(worst, (x - y).abs(), path),
            _ => bump(worst, f64::INFINITY, path),
        },
        (Array(x), Array(y)) => {
            if x.len() != y.len() {
                bump(worst, f64::INFINITY, path);
            }
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                walk(u, v, path, worst);
                path.truncate(len);
            }
        }
        (Object(x), Object(y)) => {
            for (k, u) in x {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                match y.get(k) {
                    Some(v) => walk(u, v, path, worst),
                    None => bump(worst, f64::INFINITY, path),
                }
                path.truncate(len);
            }
            for k in y.keys().filter(|k| !x.contains_key(*k)) {
                bump(worst, f64::INFINITY, k);
            }
        }
        (x, y) if x == y => {}
        _ => bump(worst, f64::INFINITY, path),
    }
}

/// Compares every channel the two files share.
pub fn diff(a: &McapContents, b: &McapContents, tolerance: f64) -> DiffReport {
    let only_in_a: Vec<String> = a
        .channels
        .keys()
        .filter(|k| !b.channels.contains_key(*k))
        .cloned()
        .collect();
    let only_in_b: Vec<String> = b
        .channels
        .keys()
        .filter(|k| !a.channels.contains_key(*k))
        .cloned()
        .collect();
    let mut channels = Vec::new();
    for (topic, ca) in &a.channels {
        let Some(cb) = b.channels.get(topic) else {
            continue;
        };
        let mut worst = (0.0, String::new());
        let mut first = None;
        for ((ta, va), (tb, vb)) in ca.messages.iter().zip(&cb.messages) {
            let mut w = (
                ((*ta as f64) - (*tb as f64)).abs() * 1e-9,
                "log_time".to_string(),
            );
            walk(va, vb, &mut String::new(), &mut w);
            if w.0 > tolerance && first.is_none() {
                first = Some(*ta as f64 * 1e-9);
            }
            if w.0 > worst.0 {
                worst = w;
            }
        }
        if ca.messages.len() != cb.messages.len() {
            worst = (f64::INFINITY, "message count".into());
            let n = ca.messages.len().min(cb.messages.len());
            let t = ca
                .messages
                .get(n)
                .or(cb.messages.get(n))
                .map(|m| m.0 as f64 * 1e-9);
            first = first.or(t);
        }
        channels.push(ChannelDiff {
            topic: topic.clone(),
            messages: [ca.messages.len(), cb.messages.len()],
            max_abs_error: worst.0,
            worst_field: worst.1,
            first_exceeded_s: first,
        });
    }
    let within_tolerance = only_in_a.is_empty()
        && only_in_b.is_empty()
        && channels.iter().all(|c| c.max_abs_error <= tolerance);
    DiffReport {
        tolerance,
        channels,
        only_in_a,
        only_in_b,
        within_tolerance,
    }
}

//! The task file with the chosen durations written in (`wbc compile --write-task`, and the
//! source recorded in the plan file): the user's text, comments and order kept, each chosen
//! value marked with a comment so that a reader sees what the compiler chose.

use toml_edit::{DocumentMut, Item, Table, value};
use wbc_compiler::compile::{CompileError, TaskSource};
use wbc_compiler::timing::Duration;

/// The comment after each chosen value.
pub const CHOSEN: &str = " # chosen by wbc compile";

/// A chosen duration and its value [s].
pub type Choice = (Duration, f64);

/// `text` (a task file that parses) with every one of `chosen` set; `None` if it is not TOML
/// (it parsed as a task before, so this does not happen).
pub fn completed(text: &str, chosen: &[Choice]) -> Option<String> {
    let mut doc: DocumentMut = text.parse().ok()?;
    for &(d, v) in chosen {
        let (table, key) = d.field().split_once('.')?;
        let t = doc
            .entry(table)
            .or_insert_with(|| Item::Table(Table::new()))
            .as_table_mut()?;
        let mut item = value(v);
        if let Some(val) = item.as_value_mut() {
            val.decor_mut().set_suffix(CHOSEN);
        }
        t.insert(key, item);
    }
    Some(doc.to_string())
}

/// `task` with `durations` written in ([`completed`]).
pub fn source_with(task: &TaskSource, durations: &[Choice]) -> Result<TaskSource, CompileError> {
    let text = completed(&task.text, durations).ok_or_else(|| {
        CompileError::from(wbc_compiler::task::TaskError::Range {
            field: "task",
            value: "not TOML".into(),
            allowed: "a TOML task file",
        })
    })?;
    Ok(TaskSource {
        text,
        ..task.clone()
    })
}

/// A duration rounded to the millisecond, as written into the completed task [s].
pub fn to_ms(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chosen_values_go_in_with_a_comment_and_the_rest_stays() {
        let text = "# my box\nname = \"b\"\n\n[phases]\ndistance_m = 0.1 # ten centimetres\n";
        let out = completed(text, &[(Duration::Move, 0.4), (Duration::TMax, 0.5)]).unwrap();
        assert!(out.starts_with("# my box\nname = \"b\""), "{out}");
        assert!(out.contains("distance_m = 0.1 # ten centimetres"), "{out}");
        assert!(
            out.contains("move_s = 0.4 # chosen by wbc compile"),
            "{out}"
        );
        assert!(
            out.contains("[object]\nt_max_s = 0.5 # chosen by wbc compile"),
            "{out}"
        );
        assert_eq!(to_ms(0.30000000000000004), 0.3);
    }
}

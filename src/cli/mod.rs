//! The subcommands. Each returns an [`Outcome`]; errors (exit code 2) are bad input, reported
//! by [`fail`].

/// `writeln!` into a `String`, which cannot fail.
macro_rules! w {
    ($o:expr) => {
        $o.push('\n')
    };
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}

pub mod args;
pub mod bench;
pub mod check;
pub mod compile;
pub mod diff;
pub mod inspect;
pub mod live;
pub mod model;
pub mod play;
pub mod plot;
pub mod probe;
pub mod render;
pub mod sim;
pub mod sweep;
pub mod sweep_map;

use std::process::ExitCode;

/// How a command that ran to the end went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Exit code 0.
    Success,
    /// Exit code 1: the run finished but failed its check.
    CheckFailed,
}

impl From<Outcome> for ExitCode {
    fn from(o: Outcome) -> Self {
        match o {
            Outcome::Success => ExitCode::SUCCESS,
            Outcome::CheckFailed => ExitCode::from(1),
        }
    }
}

/// Writes `text` to stdout. A reader that went away (`wbc … | head`) is not an error.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Writes `value` as pretty JSON on stdout.
pub fn emit_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    emit(&text)
}

/// Whether the command line asks for JSON: `--json` before any `--`. An error is then printed
/// as JSON too, even one in the command line itself.
pub fn wants_json(args: impl IntoIterator<Item = std::ffi::OsString>) -> bool {
    args.into_iter()
        .skip(1)
        .take_while(|a| a != "--")
        .any(|a| a == "--json")
}

/// Reports an error: `wbc: error: MESSAGE` on stderr and, when `json`, the object
/// `{"error": MESSAGE, "exit_code": CODE}` on stdout, in one line; exit code `code`.
pub fn fail(message: &str, code: u8, json: bool) -> ExitCode {
    eprintln!("wbc: error: {message}");
    if json {
        let object = serde_json::json!({ "error": message, "exit_code": code });
        let _ = emit(&format!("{object}\n"));
    }
    ExitCode::from(code)
}

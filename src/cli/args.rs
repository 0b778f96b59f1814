//! Argument parsing shared by the subcommands: clap `value_parser`s that check ranges while
//! parsing (each refusal names the argument, the value and what is allowed), the enums of the
//! named choices, and the one-line report of a bad command line.

use std::process::ExitCode;

use wbc_player::sim::render::{MAX_SIDE_PX, MIN_SIDE_PX, View};
use wbc_player::sim::scene::{MAX_OBJECT_MASS_KG, ObjectMass, Scene};

/// A parser of a finite real number for which `ok` holds.
pub fn real(
    field: &'static str,
    ok: fn(f64) -> bool,
    allowed: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s| {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("{field} = {s} is not a number"))?;
        if v.is_finite() && ok(v) {
            Ok(v)
        } else {
            Err(format!(
                "{field} = {s} is outside the allowed range {allowed}"
            ))
        }
    }
}

/// A parser of a whole number in [`lo`, `hi`].
pub fn count<T>(
    field: &'static str,
    lo: T,
    hi: T,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + PartialOrd + std::fmt::Display + Copy + Send + Sync + 'static,
{
    move |s| match s.trim().parse::<T>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(format!(
            "{field} = {s} is outside the allowed range [{lo}, {hi}]"
        )),
    }
}

/// `--object-mass`: kilograms in (0, 1000], or `inf` for a box fixed to the floor.
pub fn object_mass(s: &str) -> Result<ObjectMass, String> {
    if s.trim().eq_ignore_ascii_case("inf") {
        return Ok(ObjectMass::Fixed);
    }
    match s.trim().parse::<f64>() {
        Ok(m) if m.is_finite() && m > 0.0 && m <= MAX_OBJECT_MASS_KG => Ok(ObjectMass::Kg(m)),
        Ok(m) if m.is_finite() => Err(format!(
            "--object-mass = {m} kg is outside the allowed range (0, 1000] kg, or inf"
        )),
        _ => Err(format!(
            "--object-mass = {s} is not a mass: give kilograms in (0, 1000] or inf"
        )),
    }
}

/// A picture size (`--size WIDTHxHEIGHT`) [px].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
}

/// `--size`: WIDTHxHEIGHT, each side in [16, 1920] px.
pub fn size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .ok_or_else(|| format!("--size = {s}: give WIDTHxHEIGHT in pixels, e.g. 640x480"))?;
    for (side, v) in [("width", w), ("height", h)] {
        if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v) {
            return Err(format!(
                "--size = {s}: {side} = {v} px is outside the allowed range \
                 [{MIN_SIDE_PX}, {MAX_SIDE_PX}] px"
            ));
        }
    }
    Ok(Size {
        width: w,
        height: h,
    })
}

/// `--scene` of `wbc play`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum SceneArg {
    /// A box on the floor.
    PushBox,
    /// A fridge door with a magnetic latch.
    Fridge,
    /// A box with a force sensor behind the pushed plate.
    ForceSensor,
    /// The bare floor.
    Floor,
    /// A wheeled cart whose handle the hands grip (straight pulls).
    Cart,
}

impl From<SceneArg> for Scene {
    fn from(s: SceneArg) -> Self {
        match s {
            SceneArg::PushBox => Scene::PushBox,
            SceneArg::Fridge => Scene::Fridge,
            SceneArg::ForceSensor => Scene::ForceSensor,
            SceneArg::Floor => Scene::Floor,
            SceneArg::Cart => Scene::Cart,
        }
    }
}

/// `--scene` of `wbc probe`: a box to push.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum ProbeSceneArg {
    /// A box on the floor.
    PushBox,
    /// A box with a force sensor behind the pushed plate.
    ForceSensor,
}

impl From<ProbeSceneArg> for Scene {
    fn from(s: ProbeSceneArg) -> Self {
        match s {
            ProbeSceneArg::PushBox => Scene::PushBox,
            ProbeSceneArg::ForceSensor => Scene::ForceSensor,
        }
    }
}

/// `--view`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewArg {
    /// From the robot's right, level with the hands.
    Side,
    /// From the front left, over the object.
    Front,
}

impl From<ViewArg> for View {
    fn from(v: ViewArg) -> Self {
        match v {
            ViewArg::Side => View::Side,
            ViewArg::Front => View::Front,
        }
    }
}

/// Refuses an output path that is the input file itself (the same file by another path or a
/// link too): writing it would replace what the command is reading.
pub fn not_the_input(
    flag: &str,
    output: &std::path::Path,
    input: &std::path::Path,
) -> anyhow::Result<()> {
    let same = match (std::fs::canonicalize(output), std::fs::canonicalize(input)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        anyhow::bail!(
            "{flag} {}: that is the input {} itself; write to another path",
            output.display(),
            input.display()
        );
    }
    Ok(())
}

/// Refuses a recording's output whose name asks for none of the outputs wbc writes (e.g.
/// `-o r.png`, `-o r.wmv`), before anything runs.
pub fn video_output(flag: &str, output: &std::path::Path) -> anyhow::Result<()> {
    use wbc_player::sim::record::{OutputKind, unknown_output};
    match OutputKind::of(output) {
        Ok(_) => Ok(()),
        Err(ext) => anyhow::bail!("{flag} {}: {}", output.display(), unknown_output(&ext)),
    }
}

/// `cmd` and its subcommands with every argument that takes a value accepting a negative
/// number as one (`--tol -1`): the argument's own parser then refuses it with its range
/// instead of clap taking `-1` for an unknown flag.
pub fn negative_numbers_are_values(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers_are_values)
}

/// Reports a command line clap refused: help and version as clap prints them, anything else
/// as one line on stderr (and a JSON object on stdout when `json`: [`super::fail`]), exit
/// code 2.
pub fn refuse(e: clap::Error, json: bool) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
    }
    super::fail(&one_line(&e), 2, json)
}

/// clap's message in one line: the argument, the value and what is allowed.
fn one_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let ctx = |k| e.get(k).map(ToString::to_string);
    // `--scene <SCENE>` → `--scene`.
    let flag = ctx(ContextKind::InvalidArg)
        .map(|a| a.split_whitespace().next().unwrap_or_default().to_string());
    let value = ctx(ContextKind::InvalidValue);
    match (e.kind(), flag, value) {
        (ErrorKind::ValueValidation, Some(flag), Some(value)) => {
            let why = std::error::Error::source(e).map_or(String::new(), |s| s.to_string());
            if why.starts_with(&flag) {
                why
            } else {
                format!("{flag} = {value}: {why}")
            }
        }
        // An empty value is a missing one (`--storyboard --json`): clap's own line says so.
        (ErrorKind::InvalidValue, Some(flag), Some(value)) if !value.is_empty() => {
            match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(ok)) if !ok.is_empty() => {
                    format!("{flag} '{value}' is not one of: {}", ok.join(", "))
                }
                _ => format!("{flag} '{value}' is not a valid value"),
            }
        }
        // The message and its tips, without the usage block after them.
        _ => e
            .render()
            .to_string()
            .lines()
            .map(str::trim)
            .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
            .filter(|l| !l.is_empty())
            .map(|l| l.strip_prefix("error: ").unwrap_or(l))
            .collect::<Vec<_>>()
            .join(" "),
    }
}

/// `--uncompressed`, or zstd.
pub fn compression(uncompressed: bool) -> wbc_compiler::format::Compression {
    if uncompressed {
        wbc_compiler::format::Compression::None
    } else {
        wbc_compiler::format::Compression::Zstd
    }
}

//! Why a play against MuJoCo stopped ([`PlayError`]): shared by the scene set-up, the plant,
//! the play, the kick and the probe in MuJoCo.

use wbc_compiler::stream::StreamError;

use super::SimError;
use crate::control::ControlError;
use crate::runtime::RunError;

/// Why `play` stopped.
#[derive(Debug, thiserror::Error)]
pub enum PlayError {
    /// The scene or an argument.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Rendering or writing the recording.
    #[error(transparent)]
    Render(#[from] super::render::RenderError),
    /// The reference file.
    #[error(transparent)]
    Stream(#[from] StreamError),
    /// The controller.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The play loop.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The probe.
    #[error(transparent)]
    Probe(#[from] crate::probe::ProbeError),
    /// A reference that this robot or scene cannot play.
    #[error("{0}")]
    Incompatible(String),
    /// Writing the log.
    #[error("log: {0}")]
    Log(String),
}

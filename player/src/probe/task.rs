//! What the probe is given ([`ProbeTask`]) and why it could not run ([`ProbeError`]): the
//! vocabulary that the probe's run and its report share.

use wbc_compiler::task::TaskSpec;

use crate::control::ControlError;
use crate::runtime::RunError;

/// What to probe with.
#[derive(Debug, Clone)]
pub struct ProbeTask {
    /// The task whose geometry (stance, hands, CoM height) the probe and the learned task
    /// use; its object values are ignored.
    pub template: TaskSpec,
    /// The template's TOML text (the learned file keeps its other settings and comments).
    pub template_source: String,
    /// The scene's name, for the learned file's comment.
    pub scene: String,
}

/// Why the probe could not run.
#[derive(Debug, thiserror::Error)]
pub enum ProbeError {
    /// The template task does not plan, or the learned task does not parse.
    #[error("{0}")]
    Task(String),
    /// The controller could not be set up.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The play loop.
    #[error(transparent)]
    Run(#[from] RunError),
}

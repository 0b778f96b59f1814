//! A task → a compiled plan: the one function that `wbc compile`, `wbc bench`, `wbc probe`
//! and the tests call. It reads the task once, finds its robot model (the task's `model`
//! path, or the bundled HRP-4 when the default path is not beside the task), describes the
//! robot for the planner, measures the lean the legs allow, and plans.

use std::path::{Path, PathBuf};

use wbc_model::{RobotModel, assets, mjcf};

use crate::error::PlanError;
use crate::feet::KickTrajectory;
use crate::format::FormatError;
use crate::format::PlanKind;
use crate::format::kick::{kick_bytes, steps_bytes};
use crate::format::plan::plan_bytes;
use crate::format::writer::Compression;
use crate::kick::{self, KickSpec};
use crate::motion_plan::{MotionPlan, PlanView};
use crate::options::{PlanOptions, Solver};
use crate::plan;
use crate::robot::{self, DescribeError, RobotDescription};
use crate::stance;
use crate::task::TaskSpec;
use crate::task_file::{self, TaskError};
use crate::trajectory::Trajectory;
use crate::verify::Verifier;
use crate::walk::{self, WalkSpec};

/// How to compile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CompileOptions {
    /// LQ preview control or the constrained QP.
    pub solver: Solver,
    /// A lean beyond what the legs reach is a warning in the plan instead of an error.
    pub allow_infeasible: bool,
    /// The plan will be played in MuJoCo against the ends of its mass tolerance, which
    /// replaces the blanket force-range check ([`crate::options::FORCE_FRACTION_RANGE`]).
    pub played_tolerance: bool,
}

/// A task file's text and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskSource {
    /// The TOML text.
    pub text: String,
    /// Where it came from, for messages (a path, or a description).
    pub origin: String,
    /// The folder that the task's `model` path is relative to.
    pub dir: PathBuf,
}

impl TaskSource {
    /// Reads a task file.
    pub fn read(path: &Path) -> Result<Self, CompileError> {
        let origin = path.display().to_string();
        let text = wbc_model::input::read_to_string(path, wbc_model::input::TASK).map_err(|e| {
            CompileError::Task(TaskError::Read {
                path: origin.clone(),
                message: e.to_string(),
            })
        })?;
        Ok(Self {
            text,
            origin,
            dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
        })
    }

    /// A task given as text (e.g. a probe's template); `model` paths resolve against `dir`.
    pub fn from_text(text: impl Into<String>, origin: impl Into<String>, dir: &Path) -> Self {
        Self {
            text: text.into(),
            origin: origin.into(),
            dir: dir.to_path_buf(),
        }
    }
}

/// The robot model a task is planned for: the model, its file's text (hashed into the plan)
/// and where it was read from.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The model.
    pub model: RobotModel,
    /// The MJCF text.
    pub text: String,
    /// Where it came from, for messages.
    pub origin: String,
}

impl Robot {
    /// The bundled HRP-4.
    pub fn hrp4() -> Self {
        Self {
            model: RobotModel::hrp4(),
            text: assets::HRP4.text.to_string(),
            origin: format!("bundled {}", assets::HRP4.name),
        }
    }

    /// The model a task names, relative to `dir`. When the task names the default path and no
    /// file is there, the bundled HRP-4 (the same file); the second value says so.
    pub fn for_task(model: &Path, dir: &Path) -> Result<(Self, Option<String>), CompileError> {
        let path = dir.join(model);
        let text = match wbc_model::input::read_to_string(&path, wbc_model::input::MODEL) {
            Ok(t) => t,
            Err(e) if e.is_not_found() && model == Path::new(task_file::DEFAULT_MODEL) => {
                // The path as the task writes it, not as resolved from the working folder:
                // the note is stored in the plan, which must not depend on where `wbc compile`
                // ran.
                let note = format!(
                    "model: {} not found beside the task; used the bundled HRP-4 model",
                    model.display()
                );
                return Ok((Self::hrp4(), Some(note)));
            }
            Err(e) => {
                return Err(CompileError::ModelRead {
                    model: model.to_path_buf(),
                    path: path.display().to_string(),
                    message: e.to_string(),
                });
            }
        };
        let origin = path.display().to_string();
        let model = mjcf::from_str(&text).map_err(|e| CompileError::Model {
            path: origin.clone(),
            message: e.to_string(),
        })?;
        Ok((
            Self {
                model,
                text,
                origin,
            },
            None,
        ))
    }

    /// The robot as the planner sees it, at key frame `key`.
    pub fn describe(&self, key: &str) -> Result<RobotDescription, CompileError> {
        robot::describe(&self.model, &self.text, key).map_err(|e| self.describe_error(e))
    }

    fn describe_error(&self, e: DescribeError) -> CompileError {
        CompileError::Model {
            path: self.origin.clone(),
            message: e.to_string(),
        }
    }
}

/// Why a task did not compile. Each names the file at fault.
#[derive(Debug, thiserror::Error)]
pub enum CompileError {
    /// The task file: unreadable, malformed or out of range.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// The model file named by the task cannot be read.
    #[error("model = {model:?}: cannot read {path}: {message}")]
    ModelRead {
        /// The task's `model` value.
        model: PathBuf,
        /// The path looked at.
        path: String,
        /// What the OS said.
        message: String,
    },
    /// The model cannot be read or described for planning.
    #[error("model {path}: {message}")]
    Model {
        /// The model file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The legs cannot hold the stance at the task's CoM height.
    #[error(
        "{task}: stance and com.height_m = {} m: {error}",
        wbc_model::number::Short(*.z_com_m)
    )]
    Stance {
        /// The task.
        task: String,
        /// The CoM height asked for [m].
        z_com_m: f64,
        /// The cause.
        error: DescribeError,
    },
    /// The planner found no plan.
    #[error("{task}: {error}")]
    Plan {
        /// The task.
        task: String,
        /// The cause.
        error: PlanError,
    },
    /// A limb cannot follow the plan.
    #[error(
        "{task}: infeasible plan: {error}; lower the hands, shorten the distance or the force, or move the contact (--allow-infeasible compiles it anyway)"
    )]
    Infeasible {
        /// The task.
        task: String,
        /// Where and why.
        error: crate::verify::Infeasible,
    },
    /// A reference came out non-finite (never written, never streamed to a robot).
    #[error("{task}: the plan's {field} is not finite at t = {t_s:.3} s")]
    NonFinite {
        /// The task.
        task: String,
        /// Which reference.
        field: &'static str,
        /// Trajectory time [s].
        t_s: f64,
    },
    /// Writing the plan's bytes.
    #[error("writing the plan: {0}")]
    Encode(FormatError),
}

/// What a task compiled to.
#[derive(Debug, Clone)]
pub enum Plan {
    /// A push or pull.
    Motion(Box<MotionPlan>),
    /// The RMC experiment's kick.
    Kick {
        /// The spec.
        spec: Box<KickSpec>,
        /// The references.
        traj: KickTrajectory,
    },
    /// A walk with no object.
    Walk {
        /// The spec.
        spec: Box<WalkSpec>,
        /// The references (the channels of a kick).
        traj: KickTrajectory,
        /// The footsteps as planned.
        steps: Vec<walk::Step>,
    },
}

/// A compiled task: the plan, the robot it is for, the task's source.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The task's TOML text, recorded in the file.
    pub source: String,
    /// The robot as the planner saw it.
    pub robot: RobotDescription,
    /// The plan.
    pub plan: Plan,
    /// Notes for the user (the bundled model used, the LQ plan's ZMP near the edge, …).
    pub warnings: Vec<String>,
}

impl Compiled {
    /// The push or pull plan, if this is one.
    pub fn motion(&self) -> Option<&MotionPlan> {
        match &self.plan {
            Plan::Motion(m) => Some(m),
            Plan::Kick { .. } | Plan::Walk { .. } => None,
        }
    }

    /// The task's name.
    pub fn name(&self) -> &str {
        match &self.plan {
            Plan::Motion(m) => &m.spec.name,
            Plan::Kick { spec, .. } => &spec.name,
            Plan::Walk { spec, .. } => &spec.name,
        }
    }

    /// Control period [s], samples, duration [s].
    pub fn timing(&self) -> (f64, usize, f64) {
        match &self.plan {
            Plan::Motion(m) => (
                m.traj.dt,
                m.traj.samples.len(),
                m.traj.samples.last().map_or(0.0, |s| s.t),
            ),
            Plan::Kick { traj, .. } | Plan::Walk { traj, .. } => (
                traj.dt,
                traj.samples.len(),
                traj.samples.last().map_or(0.0, |s| s.t),
            ),
        }
    }

    /// The MCAP file's bytes, zstd-compressed (deterministic).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CompileError> {
        self.to_bytes_with(Compression::Zstd)
    }

    /// The MCAP file's bytes, compressed so (deterministic).
    pub fn to_bytes_with(&self, compression: Compression) -> Result<Vec<u8>, CompileError> {
        match &self.plan {
            Plan::Motion(m) => plan_bytes(m, &self.source, &self.robot, compression),
            Plan::Kick { spec, traj } => {
                kick_bytes(spec, &self.source, &self.robot, traj, compression)
            }
            // A walk's notes are its file's too (the plays' warnings: it strays, it was
            // compiled with --allow-infeasible).
            Plan::Walk { spec, traj, .. } => steps_bytes(
                (PlanKind::Walk, &spec.name),
                (&self.source, &self.warnings),
                &self.robot,
                traj,
                compression,
            ),
        }
        .map_err(CompileError::Encode)
    }
}

/// Compiles a task: a push or pull (`kind = "push"`/`"pull"`) or a kick, without the
/// whole-body check (see [`compile_with`]; `wbc compile` runs it with the player's
/// controller, `wbc_player::contract::compile`).
pub fn compile(task: &TaskSource, opts: &CompileOptions) -> Result<Compiled, CompileError> {
    compile_with(task, opts, None)
}

/// Compiles a task; a push or pull plan then goes through `verifier` (the controller that
/// will play it), which refuses it where a limb cannot follow (a warning with
/// `opts.allow_infeasible`).
pub fn compile_with(
    task: &TaskSource,
    opts: &CompileOptions,
    verifier: Option<&dyn Verifier>,
) -> Result<Compiled, CompileError> {
    let kind = task_file::kind_of(&task.text, &task.origin)?;
    if kind == "walk" {
        return compile_walk(task);
    }
    if kind == "kick" {
        let spec = KickSpec::from_toml(&task.text, &task.origin)?;
        let (robot, note) = Robot::for_task(&spec.model, &task.dir)?;
        let desc = robot.describe(&spec.initial_key)?;
        let traj = kick::plan(&spec, &desc).map_err(|error| CompileError::Plan {
            task: spec.name.clone(),
            error,
        })?;
        return Ok(Compiled {
            source: task.text.clone(),
            robot: desc,
            plan: Plan::Kick {
                spec: Box::new(spec),
                traj,
            },
            warnings: note.into_iter().collect(),
        });
    }
    let spec = TaskSpec::from_toml(&task.text, &task.origin)?;
    let (robot, note) = Robot::for_task(&spec.model, &task.dir)?;
    let mut c = compile_spec(&spec, &task.text, &task.origin, &robot, opts, verifier)?;
    if let (Some(note), Plan::Motion(m)) = (note, &mut c.plan) {
        // Recorded in the file's warnings too: the plan says which model it was made for.
        m.traj.warnings.push(note.clone());
        c.warnings.push(note);
    }
    Ok(c)
}

/// Compiles a walking-only task (`kind = "walk"`).
fn compile_walk(task: &TaskSource) -> Result<Compiled, CompileError> {
    let spec = WalkSpec::from_toml(&task.text, &task.origin)?;
    let (robot, note) = Robot::for_task(&spec.model, &task.dir)?;
    let desc = robot.describe(&spec.initial_key)?;
    let gait = walk::gait::plan(&desc, &spec.walk, spec.dt_s).map_err(|e| CompileError::Plan {
        task: spec.name.clone(),
        error: PlanError::Walk(e),
    })?;
    Ok(Compiled {
        source: task.text.clone(),
        robot: desc,
        plan: Plan::Walk {
            spec: Box::new(spec),
            traj: gait.trajectory(),
            steps: gait.steps,
        },
        warnings: note.into_iter().collect(),
    })
}

/// Compiles a parsed push or pull spec for `robot`; `source` is recorded in the file and
/// `origin` names the task in messages; `verifier` as in [`compile_with`].
pub fn compile_spec(
    spec: &TaskSpec,
    source: &str,
    origin: &str,
    robot: &Robot,
    opts: &CompileOptions,
    verifier: Option<&dyn Verifier>,
) -> Result<Compiled, CompileError> {
    let desc = robot.describe(&spec.initial_key)?;
    let feet = stance::stance_feet(spec, &desc);
    let range = robot::lean_available(&robot.model, &spec.initial_key, feet, spec.com.height_m)
        .map_err(|error| CompileError::Stance {
            task: origin.to_string(),
            z_com_m: spec.com.height_m,
            error,
        })?;
    let plan_err = |error| CompileError::Plan {
        task: origin.to_string(),
        error,
    };
    let mut traj = plan_within(spec, &desc, opts, range).map_err(plan_err)?;
    if let Some((field, t_s)) = first_non_finite(&traj) {
        return Err(CompileError::NonFinite {
            task: origin.to_string(),
            field,
            t_s,
        });
    }
    // Every sample through what will play it.
    let mut view = None;
    if let Some(v) = verifier {
        match v.verify(&robot.model, spec, &traj) {
            Ok(verified) => {
                traj.warnings.extend(verified.warnings);
                view = Some(PlanView {
                    model: robot.model.clone(),
                    postures: verified.postures,
                });
            }
            Err(error) if opts.allow_infeasible => traj
                .warnings
                .push(format!("compiled with --allow-infeasible: {error}")),
            Err(error) => {
                return Err(CompileError::Infeasible {
                    task: origin.to_string(),
                    error,
                });
            }
        }
    }
    // The QP plan is compared with the thesis's LQ plan of the same task.
    let lq = match opts.solver {
        Solver::Lq => None,
        Solver::Qp => Some(
            plan_within(
                spec,
                &desc,
                &CompileOptions {
                    solver: Solver::Lq,
                    allow_infeasible: true,
                    ..*opts
                },
                range,
            )
            .map_err(plan_err)?,
        ),
    };
    let warnings = traj.warnings.clone();
    Ok(Compiled {
        source: source.to_string(),
        robot: desc,
        plan: Plan::Motion(Box::new(MotionPlan {
            spec: spec.clone(),
            traj,
            com_x_range: range,
            lq,
            view,
        })),
        warnings,
    })
}

/// The first reference of the plan that is not a finite number: (which, when [s]).
fn first_non_finite(traj: &Trajectory) -> Option<(&'static str, f64)> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    traj.samples.iter().find_map(|s| {
        let field = if !finite(&[s.com.pos, s.com.vel, s.com.acc].concat()) {
            "/com"
        } else if !finite(&[s.force.reference, s.force.planned]) {
            "/force"
        } else if !s
            .hands
            .iter()
            .all(|h| finite(&[h.pos, h.vel, h.acc].concat()) && finite(&h.quat))
        {
            "/hand"
        } else if !finite(&[
            s.zmp.planned[0],
            s.zmp.planned[1],
            s.object.displacement,
            s.object.velocity,
            s.object.acceleration,
        ]) {
            "/zmp or /object"
        } else {
            return None;
        };
        Some((field, s.t))
    })
}

/// Plans with the CoM kept within `range`; with `allow_infeasible`, a lean beyond it plans
/// anyway with the error as a warning in the trajectory.
fn plan_within(
    spec: &TaskSpec,
    desc: &RobotDescription,
    opts: &CompileOptions,
    range: (f64, f64),
) -> Result<Trajectory, PlanError> {
    let (solver, allow_infeasible) = (opts.solver, opts.allow_infeasible);
    let plan_opts = PlanOptions {
        solver,
        com_x_range_m: Some(range),
        played_tolerance: opts.played_tolerance,
    };
    match plan::plan(spec, desc, &plan_opts) {
        Err(
            e @ (PlanError::InfeasibleLean { .. }
            | PlanError::ForceSensitive { .. }
            | PlanError::ZmpOutside { .. }
            | PlanError::BreakawayDrop { .. }),
        ) if allow_infeasible => {
            let mut t = plan::plan(
                spec,
                desc,
                &PlanOptions {
                    solver,
                    com_x_range_m: None,
                    played_tolerance: opts.played_tolerance,
                },
            )?;
            t.warnings
                .push(format!("compiled with --allow-infeasible: {e}"));
            Ok(t)
        }
        other => other,
    }
}

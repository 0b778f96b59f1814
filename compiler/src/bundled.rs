//! The bundled task files (`tasks/`), compiled into the binary: the probe's default template,
//! the benches' workloads.

/// `tasks/push_box_10kg.toml`: the thesis's 10 kg box (§6.2.1).
pub const PUSH_BOX_10KG: &str = include_str!("../../tasks/push_box_10kg.toml");

/// `tasks/push_box_10kg_fastest.toml`: the same box with its timing left out, for `wbc
/// compile` to choose (issue 32).
pub const PUSH_BOX_10KG_FASTEST: &str = include_str!("../../tasks/push_box_10kg_fastest.toml");

/// `tasks/kick.toml`: the RMC experiment's kick (§6.1).
pub const KICK: &str = include_str!("../../tasks/kick.toml");

use crate::compile::{CompileOptions, Compiled, Robot, compile_spec};
use crate::options::PlanOptions;
use crate::robot::RobotDescription;
use crate::task::TaskSpec;

/// push_box_10kg at control period `dt` [s], planned for the bundled HRP-4 as `wbc compile`
/// plans it (without the player's whole-body check, which the compiler cannot run).
pub fn push_box_10kg(dt: f64) -> Compiled {
    let mut spec = TaskSpec::from_toml(PUSH_BOX_10KG, "push_box_10kg.toml").expect("bundled task");
    spec.dt_s = dt;
    compile_spec(
        &spec,
        PUSH_BOX_10KG,
        "push_box_10kg.toml",
        &Robot::hrp4(),
        &CompileOptions::default(),
        None,
    )
    .expect("the bundled task compiles")
}

/// What the planner alone takes for push_box_10kg at `dt` [s]: the spec, the robot's
/// description and the options (the legs' lean range), for benches of [`crate::plan::plan`].
pub fn push_box_10kg_plan_inputs(dt: f64) -> (TaskSpec, RobotDescription, PlanOptions) {
    let c = push_box_10kg(dt);
    let m = c.motion().expect("a push");
    let opts = PlanOptions {
        com_x_range_m: Some(m.com_x_range),
        ..PlanOptions::default()
    };
    (m.spec.clone(), c.robot.clone(), opts)
}

//! `wbc bench compile`: planning push_box_10kg (preview control, hands, checks; no file
//! writing) at 5 ms and 1 ms control periods with the LQ preview, at 5 ms with the QP where no
//! bound binds (Riccati) and where the ZMP bound binds (interior point), the QP's time split,
//! and the process's peak memory.
//!
//! It measures the compiler alone; it lives here, beside the other benchmarks, because the
//! player crate depends on the compiler.

use std::hint::black_box;

use super::stats::{peak_memory_mb, time_calls};

/// `wbc bench compile` results.
#[derive(Debug, serde::Serialize)]
pub struct CompileBench {
    /// Timed runs per configuration.
    pub rounds: usize,
    /// push_box_10kg at dt = 5 ms: median time to plan [ms].
    pub lq_5ms_ms: f64,
    /// The same at dt = 1 ms [ms].
    pub lq_1ms_ms: f64,
    /// `--solver qp` at dt = 5 ms [ms] (no bound binds: the Riccati recursion).
    pub qp_5ms_ms: f64,
    /// `--solver qp` at dt = 5 ms with the approach and the preload cut to 0.1 s, where the
    /// ZMP bound binds (the interior-point method) [ms].
    pub qp_binding_5ms_ms: f64,
    /// Of that plan, in its median run: QP solves (the planner's pass on the cruise solves
    /// twice), and the QP's matrix building, solver setup and solving, summed [ms].
    pub qp_binding_solves: usize,
    pub qp_binding_build_ms: f64,
    pub qp_binding_setup_ms: f64,
    pub qp_binding_solve_ms: f64,
    /// The same split for the non-binding QP plan (Riccati: solving only) [ms].
    pub qp_5ms_solve_ms: f64,

    /// Samples planned at 5 ms and at 1 ms.
    pub samples: [usize; 2],
    /// Peak resident memory of this process [MB].
    pub peak_memory_mb: Option<f64>,
    /// `wbc compile` of push_box_10kg with its timing left out, the search and its plays in
    /// MuJoCo included (set where MuJoCo is: `super::fastest`).
    pub timing_search: Option<TimingSearchBench>,
}

/// The timing search's cost (`super::fastest`, with MuJoCo).
#[derive(Debug, Clone, serde::Serialize)]
pub struct TimingSearchBench {
    /// Runs timed.
    pub runs: usize,
    /// Median wall-clock time of the whole compile [ms].
    pub compile_ms: f64,
    /// Candidates compiled, and of those played in MuJoCo (each against 3 boxes).
    pub candidates: usize,
    pub played: usize,
}

/// The QP's times in the plan of median total QP time over `rounds` plans.
fn qp_split(
    spec: &wbc_compiler::task::TaskSpec,
    desc: &wbc_compiler::robot::RobotDescription,
    opts: &wbc_compiler::options::PlanOptions,
    rounds: usize,
) -> wbc_compiler::qp::QpTimes {
    let mut runs: Vec<wbc_compiler::qp::QpTimes> = (0..rounds.max(1))
        .filter_map(|_| wbc_compiler::plan::plan_timed(spec, desc, opts).ok())
        .map(|(_, t)| t)
        .collect();
    let total = |t: &wbc_compiler::qp::QpTimes| t.build_s + t.setup_s + t.solve_s;
    runs.sort_by(|a, b| total(a).total_cmp(&total(b)));
    runs.get(runs.len() / 2).copied().unwrap_or_default()
}

/// Runs `wbc bench compile`: plans push_box_10kg with the LQ preview at 5 ms and 1 ms, with the
/// QP at 5 ms, non-binding and binding, the QP's time split, and the peak memory.
pub fn compile_bench(rounds: usize) -> CompileBench {
    use wbc_compiler::options::{PlanOptions, Solver};
    let time_plan = |spec: &wbc_compiler::task::TaskSpec,
                     desc: &wbc_compiler::robot::RobotDescription,
                     opts: &PlanOptions| {
        let samples = wbc_compiler::plan::plan(spec, desc, opts).map_or(0, |t| t.samples.len());
        let t = time_calls(&[()], rounds, |_| {
            black_box(wbc_compiler::plan::plan(spec, desc, opts)).ok();
        });
        (t.median_ns * 1e-6, samples)
    };
    let time = |dt: f64, solver: Solver| {
        let (spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(dt);
        opts.solver = solver;
        time_plan(&spec, &desc, &opts)
    };
    let (lq_5ms_ms, n5) = time(0.005, Solver::Lq);
    let (lq_1ms_ms, n1) = time(0.001, Solver::Lq);
    let (qp_5ms_ms, _) = time(0.005, Solver::Qp);
    // The force 0.1 s after the start: the CoM must brake hard, and the ZMP bound binds.
    let (mut spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(0.005);
    spec.phases.approach_s = 0.1;
    spec.object.t_max_s = 0.1;
    opts.solver = Solver::Qp;
    let (qp_binding_5ms_ms, _) = time_plan(&spec, &desc, &opts);
    let binding = qp_split(&spec, &desc, &opts, rounds);
    let plain = {
        let (spec, desc, mut opts) = wbc_compiler::bundled::push_box_10kg_plan_inputs(0.005);
        opts.solver = Solver::Qp;
        qp_split(&spec, &desc, &opts, rounds)
    };
    CompileBench {
        rounds,
        lq_5ms_ms,
        lq_1ms_ms,
        qp_5ms_ms,
        qp_binding_5ms_ms,
        qp_binding_solves: binding.solves,
        qp_binding_build_ms: binding.build_s * 1e3,
        qp_binding_setup_ms: binding.setup_s * 1e3,
        qp_binding_solve_ms: binding.solve_s * 1e3,
        qp_5ms_solve_ms: plain.solve_s * 1e3,
        samples: [n5, n1],
        peak_memory_mb: peak_memory_mb(),
        timing_search: None,
    }
}

impl CompileBench {
    /// `wbc bench compile` as text.
    pub fn text(&self) -> String {
        let mut o = String::new();
        w!(o, "planning push_box_10kg, median of {} runs", self.rounds);
        w!(
            o,
            "  LQ preview, dt = 5 ms   {:>8.3} ms   ({} samples)",
            self.lq_5ms_ms,
            self.samples[0]
        );
        w!(
            o,
            "  LQ preview, dt = 1 ms   {:>8.3} ms   ({} samples)",
            self.lq_1ms_ms,
            self.samples[1]
        );
        w!(
            o,
            "  QP, dt = 5 ms           {:>8.3} ms   (no bound binds: Riccati, {:.3} ms of it solving)",
            self.qp_5ms_ms,
            self.qp_5ms_solve_ms
        );
        w!(
            o,
            "  QP, dt = 5 ms, binding  {:>8.3} ms   (approach and preload 0.1 s: interior point)",
            self.qp_binding_5ms_ms
        );
        w!(
            o,
            "    of which the QP      {} solves: build {:.3} ms, solver setup {:.3} ms, solve {:.3} ms",
            self.qp_binding_solves,
            self.qp_binding_build_ms,
            self.qp_binding_setup_ms,
            self.qp_binding_solve_ms
        );
        if let Some(t) = &self.timing_search {
            w!(
                o,
                "timing search            {:>8.1} ms   (push_box_10kg_fastest: wbc compile, {} candidates, {} played in MuJoCo; median of {} runs)",
                t.compile_ms,
                t.candidates,
                t.played,
                t.runs
            );
        }
        w!(
            o,
            "peak memory               {}",
            self.peak_memory_mb
                .map_or("-".into(), |m| format!("{m:.1} MB"))
        );
        o
    }
}

//! Criterion benches of planning: `cargo bench -p wbc-compiler --bench compile`.
//! (`wbc bench compile` measures the same and reports peak memory.)

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use wbc_compiler::bundled;
use wbc_compiler::options::Solver;
use wbc_compiler::plan;

fn planning(c: &mut Criterion) {
    for (dt, solver, label) in [
        (
            0.005,
            Solver::Lq,
            "plan push_box_10kg, LQ preview, dt = 5 ms",
        ),
        (
            0.001,
            Solver::Lq,
            "plan push_box_10kg, LQ preview, dt = 1 ms",
        ),
        (
            0.005,
            Solver::Qp,
            "plan push_box_10kg, QP (no bound binds: Riccati), dt = 5 ms",
        ),
    ] {
        let (spec, desc, mut opts) = bundled::push_box_10kg_plan_inputs(dt);
        opts.solver = solver;
        let mut group = c.benchmark_group("compile");
        if solver == Solver::Qp || dt < 0.005 {
            group.sample_size(10);
        }
        group.bench_function(label, |b| {
            b.iter(|| black_box(plan::plan(&spec, &desc, &opts)).ok())
        });
        group.finish();
    }
    // The force 0.1 s after the start: the ZMP bound binds, and the interior-point method
    // runs (the Riccati recursion's optimum leaves the polygon).
    let (mut spec, desc, mut opts) = bundled::push_box_10kg_plan_inputs(0.005);
    spec.phases.approach_s = 0.1;
    spec.object.t_max_s = 0.1;
    opts.solver = Solver::Qp;
    let mut group = c.benchmark_group("compile");
    group.sample_size(10);
    group.bench_function(
        "plan push_box_10kg, QP with a binding bound, dt = 5 ms",
        |b| b.iter(|| black_box(plan::plan(&spec, &desc, &opts)).ok()),
    );
    group.finish();
}

criterion_group!(benches, planning);
criterion_main!(benches);

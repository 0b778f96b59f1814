//! Criterion benches of planning: `cargo bench -p wbc-compiler --bench compile`.
//! (`wbc bench compile` measures the same and reports peak memory.)

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use wbc_compiler::bundled;
use wbc_compiler::plan::{self, Solver};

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
        (0.005, Solver::Qp, "plan push_box_10kg, QP, dt = 5 ms"),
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
}

criterion_group!(benches, planning);
criterion_main!(benches);

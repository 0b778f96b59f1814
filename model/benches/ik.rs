//! Criterion benches of the kinematics hot paths: `cargo bench -p wbc-model --bench ik`.
//! (`wbc bench ik` measures the same workloads and adds the iterative baseline's accuracy.)

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use wbc_model::RobotModel;
use wbc_model::ik::{arm, leg, numeric};
use wbc_model::kinematics::{KinematicsData, Momentum, forward_kinematics, momentum_matrices};
use wbc_model::workloads;

fn kinematics(c: &mut Criterion) {
    let model = RobotModel::hrp4();
    let (ga, gl) = workloads::hrp4_limbs(&model);
    let arms = workloads::arm_problems(&ga, 256, 0.1, 1);
    let mid: [f64; 7] = std::array::from_fn(|i| 0.5 * (ga.lower[i] + ga.upper[i]));
    let legs = workloads::leg_problems(&gl, 256, 0.05, 2);
    let states = workloads::states(&model, 256, 3);

    let mut i = 0;
    for (label, cold) in [
        ("arm IK, closed form, warm (within 0.1 rad)", false),
        ("arm IK, closed form, cold (range midpoints)", true),
    ] {
        c.bench_function(label, |b| {
            b.iter(|| {
                let p = &arms[i % arms.len()];
                i += 1;
                let start = if cold { &mid } else { &p.start };
                black_box(arm::solve(
                    &ga,
                    &p.target,
                    start,
                    arm::PsiPreference::Current,
                ))
                .ok()
            })
        });
    }
    c.bench_function("leg IK, closed form", |b| {
        b.iter(|| {
            let p = &legs[i % legs.len()];
            i += 1;
            black_box(leg::solve(&gl, &p.target)).ok()
        })
    });
    let mut data = KinematicsData::new(&model);
    let mut mom = Momentum::new(&model);
    c.bench_function("whole-body FK + momentum matrices", |b| {
        b.iter(|| {
            let s = &states[i % states.len()];
            i += 1;
            forward_kinematics(&model, s, &mut data);
            momentum_matrices(&model, &data, &mut mom);
            black_box(&mom);
        })
    });
    for (gain, n) in [(1.0, 100), (0.1, 10), (0.1, 100)] {
        let p = numeric::NumericIk {
            max_iterations: n,
            gain,
            ..Default::default()
        };
        c.bench_function(
            &format!("arm IK, iterative, K_p = {gain}, max {n} iterations"),
            |b| {
                b.iter(|| {
                    let pr = &arms[i % arms.len()];
                    i += 1;
                    black_box(numeric::solve(&ga, &pr.target, &pr.start, &p))
                })
            },
        );
    }
}

criterion_group!(benches, kinematics);
criterion_main!(benches);

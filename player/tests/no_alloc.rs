//! The kinematics hot paths allocate nothing: a counting global allocator watches the closed-
//! form IK (fast path and ψ-interval search), the iterative IK, and whole-body FK + momentum.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use wbc_model::RobotModel;
use wbc_model::ik::{arm, leg, numeric};
use wbc_model::kinematics::{KinematicsData, Momentum, forward_kinematics, momentum_matrices};
use wbc_model::workloads;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only this thread's allocations count: the test harness's own threads allocate too.
    static WATCHED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if WATCHED.with(|w| w.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    WATCHED.with(|w| w.set(true));
    f();
    WATCHED.with(|w| w.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn hot_paths_do_not_allocate() {
    let model = RobotModel::hrp4();
    let (ga, gl) = workloads::hrp4_limbs(&model);
    let arms = workloads::arm_problems(&ga, 500, 0.05, 7);
    let legs = workloads::leg_problems(&gl, 500, 0.05, 8);
    let states = workloads::states(&model, 100, 9);
    let mut data = KinematicsData::new(&model);
    let mut mom = Momentum::new(&model);
    let zero = [0.0; 7];
    let p = numeric::NumericIk::default();

    let n = allocations_in(|| {
        for pr in &arms {
            // From nearby (mostly the fast path) and from far (the ψ-interval search).
            std::hint::black_box(arm::solve(
                &ga,
                &pr.target,
                &pr.start,
                arm::PsiPreference::Current,
            ))
            .ok();
            std::hint::black_box(arm::solve(
                &ga,
                &pr.target,
                &zero,
                arm::PsiPreference::Current,
            ))
            .ok();
            std::hint::black_box(arm::solve_nearest(
                &ga,
                &pr.target,
                &zero,
                arm::PsiPreference::Value(2.0),
            ))
            .ok();
            std::hint::black_box(numeric::solve(&ga, &pr.target, &pr.start, &p));
        }
        for pr in &legs {
            std::hint::black_box(leg::solve(&gl, &pr.target)).ok();
            std::hint::black_box(leg::solve_nearest(&gl, &pr.target)).ok();
        }
        for s in &states {
            forward_kinematics(&model, s, &mut data);
            momentum_matrices(&model, &data, &mut mom);
        }
    });
    assert_eq!(n, 0, "allocations in the hot paths");
}

#[test]
fn an_rmc_cycle_does_not_allocate() {
    use wbc_player::rmc::analytic::{self, MomentumSolve, Options};
    for arms_ik in [true, false] {
        let (model, rmc, start, targets) = wbc_player::bench::rmc_inputs(arms_ik);
        let mut work = analytic::Workspace::new(&model, &rmc);
        let mut state = start.clone();
        let n = allocations_in(|| {
            for (momentum, refinements) in [
                (MomentumSolve::Thesis, 0),
                (MomentumSolve::LimbJacobians, 2),
            ] {
                let opts = Options {
                    momentum,
                    refinements,
                    ..Default::default()
                };
                for _ in 0..20 {
                    std::hint::black_box(analytic::step(
                        &model, &rmc, &mut work, &mut state, &targets, 0.005, &opts,
                    ))
                    .ok();
                }
            }
        });
        assert_eq!(n, 0, "allocations in an RMC cycle (arms IK: {arms_ik})");
        let mut jw = wbc_player::rmc::jacobian::Workspace::new(&model, &rmc);
        let opts = wbc_player::rmc::jacobian::Options {
            max_iterations: 10,
            ..Default::default()
        };
        let n = allocations_in(|| {
            for _ in 0..10 {
                std::hint::black_box(wbc_player::rmc::jacobian::step(
                    &model, &rmc, &mut jw, &mut state, &targets, 0.005, &opts,
                ))
                .ok();
            }
        });
        assert_eq!(
            n, 0,
            "allocations in a Jacobian RMC cycle (arms IK: {arms_ik})"
        );
    }
}

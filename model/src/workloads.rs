//! Seeded inputs shared by the benches and the tests: IK problems made by forward kinematics
//! of random in-limit angles, random whole-body states, and a small reproducible RNG. Seeds make
//! every run (and CI) see the same inputs.

use crate::ik::{Pose, Side, arm, leg};
use crate::{RobotModel, RobotState};

/// splitmix64: small, seeded, reproducible.
#[derive(Debug, Clone)]
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// One IK problem: a target made by FK of random in-limit angles, and a start near them (a
/// control cycle's previous angles: each joint off by up to `perturbation` rad).
#[derive(Debug, Clone, Copy)]
pub struct Problem<const N: usize> {
    /// Target pose of the limb's tip, in the limb's base frame.
    pub target: Pose,
    /// The angles that made it [rad].
    pub q_true: [f64; N],
    /// The start (current) angles [rad].
    pub start: [f64; N],
}

fn problems<const N: usize>(
    lower: &[f64; N],
    upper: &[f64; N],
    fk: impl Fn(&[f64; N]) -> Pose,
    n: usize,
    perturbation: f64,
    seed: u64,
) -> Vec<Problem<N>> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let mut q = [0.0; N];
            let mut start = [0.0; N];
            for i in 0..N {
                q[i] = rng.range(lower[i], upper[i]);
                start[i] =
                    (q[i] + rng.range(-perturbation, perturbation)).clamp(lower[i], upper[i]);
            }
            Problem {
                target: fk(&q),
                q_true: q,
                start,
            }
        })
        .collect()
}

/// Seeded arm problems for `g`.
pub fn arm_problems(
    g: &arm::ArmGeometry,
    n: usize,
    perturbation: f64,
    seed: u64,
) -> Vec<Problem<7>> {
    problems(
        &g.lower,
        &g.upper,
        |q| arm::forward(g, q),
        n,
        perturbation,
        seed,
    )
}

/// The arm's stress cases (issue 20): configurations with a joint within 1e-9 rad of a limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmStress {
    /// One joint (in turn each of the seven) within 1e-9 rad inside its lower or upper limit.
    NearLimit,
    /// The elbow within 1e-9 rad of straight.
    StraightElbow,
}

/// Seeded arm problems of a stress category, started from the joint-range midpoints (a cold
/// start).
pub fn arm_stress_problems(
    g: &arm::ArmGeometry,
    n: usize,
    stress: ArmStress,
    seed: u64,
) -> Vec<Problem<7>> {
    let mut rng = Rng(seed);
    let start: [f64; 7] = std::array::from_fn(|i| 0.5 * (g.lower[i] + g.upper[i]));
    (0..n)
        .map(|k| {
            let mut q: [f64; 7] = std::array::from_fn(|i| rng.range(g.lower[i], g.upper[i]));
            let d = rng.range(0.0, 1e-9);
            match stress {
                ArmStress::StraightElbow => q[3] = (-d).clamp(g.lower[3], g.upper[3]),
                ArmStress::NearLimit if k % 2 == 0 => q[k / 2 % 7] = g.lower[k / 2 % 7] + d,
                ArmStress::NearLimit => q[k / 2 % 7] = g.upper[k / 2 % 7] - d,
            }
            Problem {
                target: arm::forward(g, &q),
                q_true: q,
                start,
            }
        })
        .collect()
}

/// Seeded leg problems for `g`.
pub fn leg_problems(
    g: &leg::LegGeometry,
    n: usize,
    perturbation: f64,
    seed: u64,
) -> Vec<Problem<6>> {
    problems(
        &g.lower,
        &g.upper,
        |q| leg::forward(g, q),
        n,
        perturbation,
        seed,
    )
}

/// Seeded whole-body states: random base pose, random in-limit joints.
pub fn states(model: &RobotModel, n: usize, seed: u64) -> Vec<RobotState> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let mut s = RobotState::zero(model);
            s.base_pos = nalgebra::Vector3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(0.5, 1.0),
            );
            let axis = nalgebra::Vector3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            s.base_rot = *nalgebra::Rotation3::new(axis).matrix();
            for (q, j) in s.q.iter_mut().zip(&model.joints) {
                *q = rng.range(j.lower, j.upper);
            }
            s
        })
        .collect()
}

/// The right arm and leg geometry of HRP-4.
pub fn hrp4_limbs(model: &RobotModel) -> (arm::ArmGeometry, leg::LegGeometry) {
    (
        arm::ArmGeometry::from_model(model, Side::Right).expect("HRP-4 right arm"),
        leg::LegGeometry::from_model(model, Side::Right).expect("HRP-4 right leg"),
    )
}

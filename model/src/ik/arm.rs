//! Closed-form IK of HRP-4's 7-DoF arm, parametrised by the arm angle ψ (Shimizu et al. 2008,
//! thesis §3.2, Eqs. 14–41).
//!
//! Chain from the torso: shoulder pitch (y), roll (x), yaw (z) meeting at the shoulder; the
//! elbow pitch (y) d_se below it; wrist yaw (z) along the forearm; wrist pitch (y) and roll (x)
//! meeting d_ew below the elbow; the hand frame fixed to the last link. Shoulder and wrist are
//! spherical, so for a hand pose the elbow angle is fixed (Eq. 17) and the elbow is free to
//! swing about the shoulder–wrist axis: the arm angle ψ. Shoulder and wrist angles are then
//! closed-form in ψ (Eqs. 30–41), each of the form atan2(a sinψ + b cosψ + c, …) or
//! asin(a sinψ + b cosψ + c), so the ψ at which a joint meets a limit is closed-form too, and
//! the joint-limit-feasible ψ set is a union of intervals (Shimizu's method).
//!
//! ψ is measured about the shoulder→wrist axis (right-hand rule) from the thesis's reference
//! plane, the arm plane at θ3 = 0. Where the wrist lies farther sideways than θ3 = 0 allows,
//! that plane does not exist, and ψ is measured from the plane of the shortest shoulder
//! rotation instead. Either way the solutions are the same; only the label moves.
//!
//! Each (elbow sign, shoulder branch, wrist branch) is a solution branch; [`solve`] returns
//! the in-limit solution nearest the current angles, at the feasible ψ nearest the preferred
//! one. Note the thesis's Eq. (41) indexes (2,2)/(2,3): θ7 is atan2(W₃₂, W₃₃).

use nalgebra::{Matrix3, Vector3};

use super::psi_roots::{Conditions, JointTrig};
use super::trig;
use super::{IkError, Pose, all_finite, wrap};

// The arm's geometry and forward kinematics live in `arm_geometry.rs`; reached here too.
use super::arm_family::{Family, wrist_of};
pub use super::arm_geometry::{
    ArmGeometry, JOINTS, LIMIT_TOLERANCE_RAD, REACH_TOLERANCE_M, forward,
};

/// How to choose ψ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PsiPreference {
    /// Keep the elbow as near as possible to where it is at these joint angles (the usual
    /// choice in a control loop: the current ψ).
    Current,
    /// Prefer this arm angle [rad].
    Value(f64),
}

/// An arm solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSolution {
    /// Joint angles, shoulder pitch to wrist roll [rad], within the limits.
    pub q: [f64; 7],
    /// The arm angle ψ of the solution [rad].
    pub psi: f64,
}

/// Internal ψ at which the elbow comes nearest to the elbow of `current`.
#[cfg(test)]
fn psi_nearest_elbow(f: &Family, current: &[f64; 7]) -> f64 {
    let (y, x) = elbow_swing(f, &elbow_of(current));
    trig::atan2(y, x)
}

/// The elbow's direction at the angles `current`, less its length: both elbows' common
/// factor −d_se in [`elbow_swing`] scales both arguments of its atan2 alike, so it is dropped.
fn elbow_of(current: &[f64; 7]) -> Vector3<f64> {
    // R_y(θ1) R_x(θ2) R_z(θ3) (0, 0, −d_se) = −d_se (sin θ1 cos θ2, −sin θ2, cos θ1 cos θ2).
    let ((s1, c1), (s2, c2)) = (trig::sin_cos(current[0]), trig::sin_cos(current[1]));
    Vector3::new(s1 * c2, -s2, c1 * c2)
}

/// The internal ψ at which the elbow comes nearest to `elbow` (from [`elbow_of`]), as
/// (sin ψ, cos ψ) times the same positive factor (an atan2's arguments).
fn elbow_swing(f: &Family, elbow: &Vector3<f64>) -> (f64, f64) {
    // The elbow at internal ψ = 0: (B_s + C_s)(0, 0, −d_se), R°'s third column scaled.
    let e0 = f.b_s.column(2) + f.c_s.column(2);
    // The angle about u between their components across u, the components formed first: with
    // the arm near straight both are short, and a · b expanded as e0 · elbow − (u · e0)(u · elbow)
    // would lose them in the cancellation (2e-6 rad on the round-trip test).
    let u = &f.u;
    let a = e0 - u * u.dot(&e0);
    let b = elbow - u * u.dot(elbow);
    (u.dot(&a.cross(&b)), a.dot(&b))
}

/// A family's preferred internal ψ: its sine and cosine, and its angle [rad] when the
/// preference gave one; the elbow's swing ([`elbow_swing`]) is normalised instead, its angle
/// made only when the search needs it (so that the fast path takes no atan2 and sin_cos).
#[derive(Debug, Clone, Copy)]
struct Preferred {
    sin: f64,
    cos: f64,
    /// The angle [rad], or `None`: atan2 of `swing`.
    psi: Option<f64>,
    /// The elbow's swing, (sin ψ, cos ψ) times the same positive factor.
    swing: (f64, f64),
}

impl Preferred {
    /// At internal ψ 0, a placeholder.
    const ZERO: Self = Self {
        sin: 0.0,
        cos: 1.0,
        psi: Some(0.0),
        swing: (0.0, 1.0),
    };

    /// At internal ψ `psi` [rad].
    fn at(psi: f64) -> Self {
        let (sin, cos) = trig::sin_cos(psi);
        Self {
            sin,
            cos,
            psi: Some(psi),
            swing: (sin, cos),
        }
    }

    /// As [`PsiPreference`] says: at the ψ nearest `elbow` (from [`elbow_of`]; the current
    /// elbow) or at the given public ψ.
    fn new(f: &Family, prefer: PsiPreference, elbow: &Vector3<f64>) -> Self {
        match prefer {
            PsiPreference::Current => {
                let (y, x) = elbow_swing(f, elbow);
                let r = (y * y + x * x).sqrt();
                if r > 0.0 {
                    Self {
                        sin: y / r,
                        cos: x / r,
                        psi: None,
                        swing: (y, x),
                    }
                } else {
                    Self::at(trig::atan2(y, x))
                }
            }
            PsiPreference::Value(p) => Self::at(wrap(p + f.psi0())),
        }
    }

    /// The internal ψ [rad].
    fn angle(&self) -> f64 {
        self.psi
            .unwrap_or_else(|| trig::atan2(self.swing.0, self.swing.1))
    }

    /// The public ψ [rad]: internal − psi0.
    fn public(&self, f: &Family) -> f64 {
        match self.psi {
            Some(psi) => wrap(psi - f.psi0()),
            None => {
                // sin and cos of ψ − ψ0 from theirs, each pair times a positive factor: the
                // difference in one atan2.
                let ((y, x), (s0, c0)) = (self.swing, f.psi0_sin_cos());
                trig::atan2(y * c0 - x * s0, x * c0 + y * s0)
            }
        }
    }
}

fn distance(a: &[f64; 7], b: &[f64; 7]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// An elbow angle θ4 [rad] with its (sine, cosine).
type Elbow = (f64, (f64, f64));

/// The elbow angles of the two families (Eq. 17, both signs) that are within the elbow's
/// limits (up to the tolerance, then clamped onto them), with their sines and cosines.
fn elbow_angles(g: &ArmGeometry, x_sw: &Vector3<f64>) -> [Option<Elbow>; 2] {
    let l = x_sw.norm();
    let c4 =
        ((l * l - g.d_se * g.d_se - g.d_ew * g.d_ew) / (2.0 * g.d_se * g.d_ew)).clamp(-1.0, 1.0);
    // Eq. (17), both signs: θ4 = ±acos c4 = ±atan2(s4, c4), s4 = √((1 − c4)(1 + c4)), the
    // sine of the positive one.
    let s4 = ((1.0 - c4) * (1.0 + c4)).sqrt();
    let t4 = trig::atan2(s4, c4);
    std::array::from_fn(|k| {
        let (theta4, sin) = if k == 0 { (-t4, -s4) } else { (t4, s4) };
        let within = theta4 >= g.lower[3] - LIMIT_TOLERANCE_RAD
            && theta4 <= g.upper[3] + LIMIT_TOLERANCE_RAD;
        (within && !(k == 1 && t4 == 0.0)).then(|| {
            let clamped = theta4.clamp(g.lower[3], g.upper[3]);
            if clamped == theta4 {
                (theta4, (sin, c4))
            } else {
                (clamped, trig::sin_cos(clamped))
            }
        })
    })
}

/// The candidate families (elbow signs) whose elbow angle is within its limits.
fn families(
    g: &ArmGeometry,
    x_sw: &Vector3<f64>,
    r7: &Matrix3<f64>,
    out: &mut [Option<Family>; 2],
) {
    let u = x_sw.normalize();
    for (o, e) in out.iter_mut().zip(elbow_angles(g, x_sw)) {
        *o = e.map(|(t4, sc)| Family::with_axis(&u, r7, g, t4, sc));
    }
}

/// Reach of the arm: (longest, shortest) shoulder–wrist distance [m].
fn reach(g: &ArmGeometry) -> (f64, f64) {
    (g.d_se + g.d_ew, (g.d_se - g.d_ew).abs())
}

/// The exact in-limit solution nearest the current angles for the hand at `target` (in the
/// base link's frame), at the feasible arm angle nearest the preferred one.
pub fn solve(
    g: &ArmGeometry,
    target: &Pose,
    current: &[f64; 7],
    prefer: PsiPreference,
) -> Result<ArmSolution, IkError> {
    if !target.is_finite() || !all_finite(current) {
        return Err(IkError::NonFinite);
    }
    let (mut x_sw, r7) = wrist_of(g, target);
    let l = x_sw.norm();
    let (far, near) = reach(g);
    if l > far + REACH_TOLERANCE_M {
        return Err(IkError::OutOfReach { beyond_m: l - far });
    }
    if l < near - REACH_TOLERANCE_M {
        return Err(IkError::OutOfReach { beyond_m: near - l });
    }
    if (l > far || l < near) && l > 0.0 {
        x_sw *= l.clamp(near, far) / l;
    }
    solve_reachable(g, &x_sw, &r7, current, prefer).map_err(|(joint, angle)| IkError::JointLimits {
        joint: g.joints[joint],
        angle_rad: angle,
        lower: g.lower[joint],
        upper: g.upper[joint],
    })
}

/// A solution that may miss the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmNearest {
    /// Joint angles within the limits [rad].
    pub q: [f64; 7],
    /// Arm angle used [rad].
    pub psi: f64,
    /// How far the wrist target was beyond reach (0 when reachable) [m].
    pub beyond_reach_m: f64,
    /// Whether joints had to be clamped at their limits (no ψ kept them all within).
    pub clamped: bool,
}

/// Like [`solve`], but never fails on a finite target: an out-of-reach wrist is pulled onto
/// the reachable shell along the shoulder–wrist line, and when no arm angle keeps every joint
/// within its limits the least-violating one is taken and the joints are clamped.
pub fn solve_nearest(
    g: &ArmGeometry,
    target: &Pose,
    current: &[f64; 7],
    prefer: PsiPreference,
) -> Result<ArmNearest, IkError> {
    if !target.is_finite() || !all_finite(current) {
        return Err(IkError::NonFinite);
    }
    let (mut x_sw, r7) = wrist_of(g, target);
    let l = x_sw.norm();
    let (far, near) = reach(g);
    let beyond = (l - far).max(near - l).max(0.0);
    if beyond > 0.0 {
        let dir = if l > 1e-12 {
            x_sw / l
        } else {
            Vector3::new(0.0, 0.0, -1.0)
        };
        x_sw = dir * l.clamp(near, far);
    }
    match solve_reachable(g, &x_sw, &r7, current, prefer) {
        Ok(s) => Ok(ArmNearest {
            q: s.q,
            psi: s.psi,
            beyond_reach_m: beyond,
            clamped: false,
        }),
        Err(_) => {
            let (q, psi) = least_violating(g, &x_sw, &r7, current);
            Ok(ArmNearest {
                q,
                psi,
                beyond_reach_m: beyond,
                clamped: true,
            })
        }
    }
}

/// [`solve_nearest`] for a control loop, where continuity comes first: when its solution is
/// more than `max_step[i]` [rad] away from `current` in some joint (a jump to another ψ
/// interval or another branch, which the servos cannot follow in one cycle), the branch
/// nearest `current` at the current elbow's ψ is taken instead and clamped into the limits
/// (`clamped` = true). The elbow then slides along the limit rather than flipping over.
pub fn solve_tracking(
    g: &ArmGeometry,
    target: &Pose,
    current: &[f64; 7],
    max_step: &[f64; 7],
) -> Result<ArmNearest, IkError> {
    let s = solve_nearest(g, target, current, PsiPreference::Current)?;
    let jumps = |q: &[f64; 7]| {
        q.iter()
            .zip(current)
            .zip(max_step)
            .any(|((a, b), m)| (a - b).abs() > *m)
    };
    if !jumps(&s.q) {
        return Ok(s);
    }
    let (mut x_sw, r7) = wrist_of(g, target);
    let (far, near) = reach(g);
    let l = x_sw.norm();
    if l > 1e-12 {
        x_sw *= l.clamp(near, far) / l;
    }
    let mut fams = [None, None];
    families_or_elbow_limit(g, &x_sw, &r7, &mut fams);
    let mut best: Option<(f64, [f64; 7], f64)> = None;
    let elbow = elbow_of(current);
    for f in fams.iter().flatten() {
        // As the fast path takes it: a solution found there comes out the same here.
        let pref = Preferred::new(f, PsiPreference::Current, &elbow);
        let public = pref.public(f);
        for q in f.angles_at(pref.sin, pref.cos).iter().flatten() {
            let mut q = *q;
            for ((qi, lo), hi) in q.iter_mut().zip(g.lower).zip(g.upper) {
                *qi = qi.clamp(lo, hi);
            }
            let d = distance(&q, current);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, q, public));
            }
        }
    }
    Ok(match best {
        Some((d, q, psi)) if d < distance(&s.q, current) => ArmNearest {
            q,
            psi,
            beyond_reach_m: s.beyond_reach_m,
            clamped: true,
        },
        _ => s,
    })
}

/// The fast path at the preferred ψ, then Shimizu's feasible-interval search.
/// On failure: (joint, angle) of the least bad violation seen.
fn solve_reachable(
    g: &ArmGeometry,
    x_sw: &Vector3<f64>,
    r7: &Matrix3<f64>,
    current: &[f64; 7],
    prefer: PsiPreference,
) -> Result<ArmSolution, (usize, f64)> {
    // Fast path: some branch is within the limits at the preferred ψ. The family whose elbow
    // is nearer the current one first: every solution of the other is at least its elbow's
    // difference away, so when the first has one nearer than that the other is not built.
    let elbows = elbow_angles(g, x_sw);
    let limits = g.limit_trig();
    // What both families share: the swing axis, the current elbow.
    let u = x_sw.normalize();
    let elbow = match prefer {
        PsiPreference::Current => elbow_of(current),
        PsiPreference::Value(_) => Vector3::zeros(),
    };
    let mut fams: [Option<Family>; 2] = [None, None];
    let mut prefs = [Preferred::ZERO; 2];
    let mut best: Option<(f64, [f64; 7], f64)> = None; // (joint distance, angles, public ψ)
    let gap = |k: usize| elbows[k].map_or(f64::INFINITY, |(t4, _)| (t4 - current[3]).powi(2));
    let order = if gap(1) < gap(0) { [1, 0] } else { [0, 1] };
    for k in order {
        let Some((t4, sc4)) = elbows[k] else { continue };
        if best.is_some_and(|(bd, _, _)| bd <= gap(k)) {
            continue;
        }
        let f = fams[k].insert(Family::with_axis(&u, r7, g, t4, sc4));
        let pref = Preferred::new(f, prefer, &elbow);
        prefs[k] = pref;
        let rotations = f.rotations(pref.sin, pref.cos);
        // A preferred ψ that fails is found so, before the angles' six atan2.
        if !f.some_branch_may_hold(&rotations, &limits) {
            continue;
        }
        // Likely needed now, and made alongside the angles rather than after them.
        let psi = pref.public(f);
        for q in f
            .angles_of(&rotations)
            .iter()
            .flatten()
            .filter(|q| g.within(q))
        {
            let q = g.clamped(q);
            let d = distance(&q, current);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, q, psi));
            }
        }
    }
    if let Some((_, q, psi)) = best {
        return Ok(ArmSolution { q, psi });
    }
    let prefs = prefs.map(|p| (p.angle(), (p.sin, p.cos)));
    search(g, &fams, &prefs, current, &limits)
        .ok_or_else(|| least_violation(g, &fams, &prefs.map(|p| p.0)))
}

/// No branch at the preferred ψ: each branch's feasible ψ nearest the preferred one
/// (`prefs`: each family's internal ψ [rad] and its (sin, cos)), from the roots of its
/// joints' limit conditions (`psi_roots`).
fn search(
    g: &ArmGeometry,
    fams: &[Option<Family>; 2],
    prefs: &[(f64, (f64, f64)); 2],
    current: &[f64; 7],
    limits: &[JointTrig; 7],
) -> Option<ArmSolution> {
    let mut conds = Conditions::new();
    let mut best: Option<(f64, f64, ArmSolution)> = None; // (|Δψ|, joint distance, solution)
    for (f, &(pref, pref_sc)) in fams.iter().zip(prefs) {
        let Some(f) = f else { continue };
        let wrist = f.wrist_coefficients();
        // Made first, so that it overlaps the search rather than ending it.
        let psi0 = f.psi0();
        for (bs, bw) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            // A branch the asin joints' limits rule out (on HRP-4, every θ = π − asin).
            let possible = limits[1].asin_branch_possible(bs) && limits[5].asin_branch_possible(bw);
            if !(possible && f.conditions(&wrist, limits, bs, bw, &mut conds)) {
                continue;
            }
            for (s, c) in conds.nearest_roots(pref_sc) {
                let psi = trig::atan2(s, c);
                if best.is_some_and(|(dp, _, _)| arc_distance(pref, psi) > dp + 1e-12) {
                    break;
                }
                // At the root, or, should rounding put a joint past its tolerance there (a
                // root where a joint's curve only touches its limit), just beside it.
                let found = [0.0, 1e-9, -1e-9, 1e-7, -1e-7].into_iter().find_map(|d| {
                    let q = if d == 0.0 {
                        f.angles_at(s, c)
                    } else {
                        f.angles(psi + d)
                    }[bs][bw];
                    g.within(&q).then(|| (psi + d, g.clamped(&q)))
                });
                let Some((at, q)) = found else { continue };
                let key = (arc_distance(pref, at), distance(&q, current));
                if best.is_none_or(|(dp, dq, _)| {
                    key.0 < dp - 1e-12 || (key.0 <= dp + 1e-12 && key.1 < dq)
                }) {
                    let psi = wrap(at - psi0);
                    best = Some((key.0, key.1, ArmSolution { q, psi }));
                }
                break;
            }
        }
    }
    best.map(|(_, _, s)| s)
}

/// The least bad violation among the branches at the preferred ψ: (joint, angle [rad]).
fn least_violation(g: &ArmGeometry, fams: &[Option<Family>; 2], prefs: &[f64; 2]) -> (usize, f64) {
    let mut worst = (3, g.lower[3] - 1.0);
    let mut least = f64::INFINITY;
    for (f, psi) in fams.iter().zip(prefs) {
        let Some(f) = f else { continue };
        for q in f.angles(*psi).iter().flatten() {
            let (j, v) = g.violation(q);
            if v < least {
                least = v;
                worst = (j, q[j]);
            }
        }
    }
    worst
}

fn arc_distance(a: f64, b: f64) -> f64 {
    wrap(a - b).abs()
}

/// When no ψ is feasible: the ψ (among crossings and midpoints) with the smallest worst
/// violation, joints clamped.
/// The solution families of [`families`]; when even the elbow is out of its range, the one
/// with the elbow at its nearest limit.
fn families_or_elbow_limit(
    g: &ArmGeometry,
    x_sw: &Vector3<f64>,
    r7: &Matrix3<f64>,
    fams: &mut [Option<Family>; 2],
) {
    families(g, x_sw, r7, fams);
    if fams.iter().all(Option::is_none) {
        let l = x_sw.norm();
        let c4 = ((l * l - g.d_se * g.d_se - g.d_ew * g.d_ew) / (2.0 * g.d_se * g.d_ew))
            .clamp(-1.0, 1.0);
        let t4 = (-c4.acos()).clamp(g.lower[3], g.upper[3]);
        fams[0] = Some(Family::new(x_sw, r7, g, t4));
    }
}

fn least_violating(
    g: &ArmGeometry,
    x_sw: &Vector3<f64>,
    r7: &Matrix3<f64>,
    current: &[f64; 7],
) -> ([f64; 7], f64) {
    let mut fams = [None, None];
    families_or_elbow_limit(g, x_sw, r7, &mut fams);
    let mut crossings = [0.0; 2 + 6 * 2 * 2];
    let mut best = (f64::INFINITY, [0.0; 7], 0.0);
    let elbow = elbow_of(current);
    for f in fams.iter().flatten() {
        let n = f.limit_crossings(g, &mut crossings);
        let psi0 = f.psi0();
        let mut consider = |psi: f64, (s, c): (f64, f64)| {
            for q in f.angles_at(s, c).iter().flatten() {
                let v = g.violation(q).1;
                let key = v + 1e-6 * distance(q, current).sqrt();
                if key < best.0 {
                    best = (key, *q, wrap(psi - psi0));
                }
            }
        };
        for w in crossings[..n].windows(2) {
            for psi in [w[0], 0.5 * (w[0] + w[1])] {
                consider(psi, trig::sin_cos(psi));
            }
        }
        // The arm angle nearest the current elbow too: among equally bad candidates the
        // nearest wins, and without it the choice hops between the sampled angles from one
        // cycle to the next (an arm folded at its elbow limit chattered so). Taken as the
        // fast path and `solve_tracking` take it, so that a tie with theirs stays one.
        let pref = Preferred::new(f, PsiPreference::Current, &elbow);
        consider(pref.angle(), (pref.sin, pref.cos));
    }
    let mut q = best.1;
    for ((qi, lo), hi) in q.iter_mut().zip(g.lower).zip(g.upper) {
        *qi = qi.clamp(lo, hi);
    }
    (q, best.2)
}

/// The arm angle ψ of a configuration [rad] (the label [`solve`] would give it).
pub fn arm_angle(g: &ArmGeometry, q: &[f64; 7]) -> f64 {
    let target = forward(g, q);
    let (x_sw, r7) = wrist_of(g, &target);
    let f = Family::new(&x_sw, &r7, g, q[3]);
    Preferred::new(&f, PsiPreference::Current, &elbow_of(q)).public(&f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    use crate::{RobotModel, workloads};

    fn geometry() -> ArmGeometry {
        workloads::hrp4_limbs(&RobotModel::hrp4()).0
    }

    fn midpoints(g: &ArmGeometry) -> [f64; 7] {
        std::array::from_fn(|i| 0.5 * (g.lower[i] + g.upper[i]))
    }

    /// Solved exactly, within the limits.
    fn check(g: &ArmGeometry, target: &Pose, s: &ArmSolution) {
        assert!(
            (0..7).all(|i| s.q[i] >= g.lower[i] && s.q[i] <= g.upper[i]),
            "{:?}",
            s.q
        );
        let (dp, dr) = forward(g, &s.q).error_to(target);
        assert!(dp < 1e-9 && dr < 1e-9, "{dp} m, {dr} rad");
    }

    /// The feasible ψ nearest the preferred one, by sampling the circle finely: no branch
    /// of either family is within the limits nearer than the solver's ψ (less a grid step).
    #[test]
    fn a_cold_solve_takes_the_nearest_feasible_arm_angle() {
        let searched = nearest_feasible_psi_is_taken(&geometry(), 300, 11);
        assert!(
            searched > 100,
            "only {searched} of 300 cold starts needed the search"
        );
    }

    /// The same with wider limits than HRP-4's: the shoulder pitch unlimited, the shoulder
    /// roll and the wrist pitch (the asin joints) past ±π/2, so that every branch and every
    /// kind of joint condition comes into play.
    #[test]
    fn a_cold_solve_takes_the_nearest_feasible_arm_angle_with_wide_limits() {
        let searched = nearest_feasible_psi_is_taken(&wide(), 150, 12);
        assert!(
            searched > 100,
            "only {searched} of 150 cold starts needed the search"
        );
    }

    fn wide() -> ArmGeometry {
        let mut g = geometry();
        (g.lower[0], g.upper[0]) = (-4.0, 4.0);
        (g.lower[1], g.upper[1]) = (-2.6, 0.4);
        (g.lower[5], g.upper[5]) = (-1.9, 0.3);
        g
    }

    /// Cold solves of `n` random targets take the feasible ψ nearest the preferred one, by a
    /// 20 000-step sampling of ψ; how many needed the search.
    fn nearest_feasible_psi_is_taken(g: &ArmGeometry, n: usize, seed: u64) -> usize {
        let g = g.clone();
        let start = midpoints(&g);
        let steps = 20_000;
        let step = TAU_ / steps as f64;
        let mut searched = 0;
        for p in workloads::arm_problems(&g, n, 0.05, seed) {
            let s = solve(&g, &p.target, &start, PsiPreference::Current).expect("reachable");
            check(&g, &p.target, &s);
            let (x_sw, r7) = wrist_of(&g, &p.target);
            let mut fams = [None, None];
            families(&g, &x_sw, &r7, &mut fams);
            let mut nearest = f64::INFINITY;
            let mut ours = f64::INFINITY;
            for f in fams.iter().flatten() {
                let pref = psi_nearest_elbow(f, &start);
                for k in 0..steps {
                    let psi = -PI + k as f64 * step;
                    if f.angles(psi).iter().flatten().any(|q| g.within(q)) {
                        nearest = nearest.min(arc_distance(pref, psi));
                    }
                }
                if (s.q[3] - f.theta4).abs() < 1e-12 {
                    ours = ours.min(arc_distance(pref, wrap(s.psi + f.psi0())));
                }
            }
            searched += usize::from(nearest > 0.0);
            assert!(
                ours <= nearest + 1e-9,
                "ψ {ours} rad from the preferred, {nearest} sampled"
            );
        }
        searched
    }

    const TAU_: f64 = 2.0 * PI;

    /// No feasible-ψ set of 2000 random targets needs more intervals than a `PsiSet` holds.
    #[test]
    fn the_sets_of_random_targets_fit() {
        let g = geometry();
        let trig = g.limit_trig();
        let mut most = 0;
        for p in workloads::arm_problems(&g, 2000, 0.1, 13) {
            let (x_sw, r7) = wrist_of(&g, &p.target);
            let mut fams = [None, None];
            families(&g, &x_sw, &r7, &mut fams);
            for f in fams.iter().flatten() {
                let (shoulder, wrist) = f.feasible_sets(&trig);
                for (a, b) in shoulder
                    .iter()
                    .flat_map(|a| wrist.iter().map(move |b| (a, b)))
                {
                    let s = a.intersect(b);
                    assert!(!(a.truncated || b.truncated || s.truncated));
                    most = most.max(a.intervals().len().max(b.intervals().len()));
                }
            }
        }
        assert!(most >= 2, "the sets are never split: {most}");
    }

    /// For every branch the preferred ψ does not satisfy, the root search finds the feasible
    /// ψ the closed-form sets say is nearest (2000 random targets from a cold start).
    #[test]
    fn the_root_search_finds_what_the_sets_say_is_nearest() {
        let compared = roots_agree_with_sets(&geometry(), 2000, 17);
        assert!(compared > 500, "only {compared} branches compared");
    }

    #[test]
    fn the_root_search_finds_what_the_sets_say_is_nearest_with_wide_limits() {
        let compared = roots_agree_with_sets(&wide(), 2000, 18);
        assert!(compared > 500, "only {compared} branches compared");
    }

    /// Branches of `n` cold targets compared.
    fn roots_agree_with_sets(g: &ArmGeometry, n: usize, seed: u64) -> usize {
        let g = g.clone();
        let trig_ = g.limit_trig();
        let start = midpoints(&g);
        let mut conds = Conditions::new();
        let mut compared = 0;
        for p in workloads::arm_problems(&g, n, 0.1, seed) {
            let (x_sw, r7) = wrist_of(&g, &p.target);
            let mut fams = [None, None];
            families(&g, &x_sw, &r7, &mut fams);
            for f in fams.iter().flatten() {
                let pref = psi_nearest_elbow(f, &start);
                let (shoulder, wrist) = f.feasible_sets(&trig_);
                let w = f.wrist_coefficients();
                for (bs, bw) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let sets = shoulder[bs].intersect(&wrist[bw]).nearest(pref);
                    let roots = f
                        .conditions(&w, &trig_, bs, bw, &mut conds)
                        .then(|| conds.nearest_roots(trig::sin_cos(pref)).next())
                        .flatten()
                        .map(|(s, c)| arc_distance(pref, trig::atan2(s, c)));
                    let Some(n) = sets.filter(|n| n.distance > 1e-9) else {
                        continue;
                    };
                    let d = roots.expect("a feasible root where the sets have one");
                    assert!(
                        (d - n.distance).abs() < 1e-9,
                        "{d} rad, sets {}",
                        n.distance
                    );
                    compared += 1;
                }
            }
        }
        compared
    }

    /// Targets made with a joint within 1e-9 rad of a limit (inside), and with the elbow
    /// within 1e-9 rad of straight: every one solves, exactly, from a cold start and warm.
    #[test]
    fn the_stress_categories_solve() {
        let g = geometry();
        for stress in [
            workloads::ArmStress::NearLimit,
            workloads::ArmStress::StraightElbow,
        ] {
            for p in workloads::arm_stress_problems(&g, 700, stress, 5) {
                for start in [p.start, p.q_true] {
                    let s = solve(&g, &p.target, &start, PsiPreference::Current)
                        .unwrap_or_else(|e| panic!("{stress:?} {:?}: {e}", p.q_true));
                    check(&g, &p.target, &s);
                }
            }
        }
    }
}

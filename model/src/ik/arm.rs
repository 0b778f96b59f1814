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

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};

use super::numeric::Limb;
use super::psi_roots::{Conditions, JointTrig, Sinusoid};
#[cfg(test)]
use super::psi_set::{PsiSet, asin_joint, atan2_joint};
use super::trig;
use super::{
    GeometryError, IkError, Pose, Side, all_finite, chain, geometry_error, rot_x, rot_y, rot_z,
    site_in_link, wrap,
};
use crate::RobotModel;
use crate::kinematics::skew;

/// Joint names after the `R_`/`L_` prefix, shoulder to wrist.
pub const JOINTS: [&str; 7] = [
    "SHOULDER_P",
    "SHOULDER_R",
    "SHOULDER_Y",
    "ELBOW_P",
    "WRIST_Y",
    "WRIST_P",
    "WRIST_R",
];

/// How far past a limit a joint may come out of the closed form and still count as within
/// it (then clamped onto it) [rad]: a target reached with a joint exactly at its limit comes
/// out 1e-16 rad beyond it by rounding. The hand moves by at most this times the arm's
/// length (< 1e-9 m).
pub const LIMIT_TOLERANCE_RAD: f64 = 1e-9;

/// How far beyond the arm's reach a wrist target may lie and still be reached (pulled onto
/// the reach) [m]: a straight elbow's target comes out 1e-16 m beyond it by rounding.
pub const REACH_TOLERANCE_M: f64 = 1e-9;

/// One arm's geometry, read from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmGeometry {
    /// Which arm.
    pub side: Side,
    /// Model joint ids, shoulder pitch to wrist roll.
    pub joints: [usize; 7],
    /// The link the arm hangs from (HRP-4: the torso); targets are in its frame.
    pub base_link: usize,
    /// Shoulder centre in the base link's frame [m].
    pub shoulder: Vector3<f64>,
    /// Upper arm length, shoulder to elbow [m].
    pub d_se: f64,
    /// Forearm length, elbow to wrist centre [m].
    pub d_ew: f64,
    /// The hand frame in the wrist-roll link's frame (the wrist centre is its origin).
    pub hand: Pose,
    /// Lower joint limits [rad].
    pub lower: [f64; 7],
    /// Upper joint limits [rad].
    pub upper: [f64; 7],
    /// The limits' sines and cosines for the feasible-ψ sets (remade when the limits change).
    trig: [JointTrig; 7],
}

impl ArmGeometry {
    /// Reads arm `side` of `model`: joints `{R,L}_SHOULDER_P … _WRIST_R`, hand site `{r,l}_hand`.
    pub fn from_model(model: &RobotModel, side: Side) -> Result<Self, GeometryError> {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let joints = chain(model, side.joint_prefix(), JOINTS, [y, x, z, y, z, y, x])?;
        let link = |i: usize| &model.links[model.joints[joints[i]].link];
        let name = |i: usize| model.joints[joints[i]].name.as_str();
        for i in [1, 2, 4, 6] {
            if link(i).pos.norm() > 1e-12 {
                return Err(geometry_error(
                    name(i),
                    "must sit at its parent joint (spherical shoulder and wrist)",
                ));
            }
        }
        let along = |i: usize| -> Result<f64, GeometryError> {
            let p = link(i).pos;
            if p.x.abs() > 1e-12 || p.y.abs() > 1e-12 || p.z >= 0.0 {
                return Err(geometry_error(
                    name(i),
                    format!("offset {p:?} from its parent, expected (0, 0, −d)"),
                ));
            }
            Ok(-p.z)
        };
        let (d_se, d_ew) = (along(3)?, along(5)?);
        let base_link = link(0)
            .parent
            .ok_or_else(|| geometry_error(name(0), "has no parent link"))?;
        let hand = site_in_link(
            model,
            model.joints[joints[6]].link,
            &format!("{}_hand", side.site_prefix()),
        )?;
        Ok(Self {
            side,
            joints,
            base_link,
            shoulder: link(0).pos,
            d_se,
            d_ew,
            hand,
            lower: joints.map(|j| model.joints[j].lower),
            upper: joints.map(|j| model.joints[j].upper),
            trig: joints.map(|j| JointTrig::new(model.joints[j].lower, model.joints[j].upper)),
        })
    }

    /// Within the limits, up to [`LIMIT_TOLERANCE_RAD`].
    fn within(&self, q: &[f64; 7]) -> bool {
        (0..7).all(|i| {
            q[i] >= self.lower[i] - LIMIT_TOLERANCE_RAD
                && q[i] <= self.upper[i] + LIMIT_TOLERANCE_RAD
        })
    }

    /// The limits' trigonometry, as made from `lower` and `upper` (fields a caller may have
    /// changed since).
    fn limit_trig(&self) -> std::borrow::Cow<'_, [JointTrig; 7]> {
        if (0..7).all(|i| self.trig[i].limits == (self.lower[i], self.upper[i])) {
            std::borrow::Cow::Borrowed(&self.trig)
        } else {
            std::borrow::Cow::Owned(std::array::from_fn(|i| {
                JointTrig::new(self.lower[i], self.upper[i])
            }))
        }
    }

    /// `q` clamped into the limits (a joint [`Self::within`] moves by at most the tolerance).
    fn clamped(&self, q: &[f64; 7]) -> [f64; 7] {
        std::array::from_fn(|i| q[i].clamp(self.lower[i], self.upper[i]))
    }

    /// Largest limit violation of `q` [rad] (≤ 0 when within the limits).
    fn violation(&self, q: &[f64; 7]) -> (usize, f64) {
        (0..7)
            .map(|i| (i, (self.lower[i] - q[i]).max(q[i] - self.upper[i])))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
    }
}

/// Forward kinematics of the arm alone: the hand frame in the base link's frame.
pub fn forward(g: &ArmGeometry, q: &[f64; 7]) -> Pose {
    g.frames(q, &mut [(Vector3::zeros(), Vector3::zeros()); 7])
}

impl super::numeric::Limb<7> for ArmGeometry {
    fn frames(&self, q: &[f64; 7], joints: &mut [(Vector3<f64>, Vector3<f64>); 7]) -> Pose {
        let r1 = rot_y(q[0]);
        let r2 = r1 * rot_x(q[1]);
        let r3 = r2 * rot_z(q[2]);
        let r4 = r3 * rot_y(q[3]);
        let r5 = r4 * rot_z(q[4]);
        let r6 = r5 * rot_y(q[5]);
        let r7 = r6 * rot_x(q[6]);
        let elbow = self.shoulder + r3 * Vector3::new(0.0, 0.0, -self.d_se);
        let wrist = elbow + r4 * Vector3::new(0.0, 0.0, -self.d_ew);
        *joints = [
            (self.shoulder, Vector3::y()),
            (self.shoulder, r1.column(0).into()),
            (self.shoulder, r2.column(2).into()),
            (elbow, r3.column(1).into()),
            (elbow, r4.column(2).into()),
            (wrist, r5.column(1).into()),
            (wrist, r6.column(0).into()),
        ];
        Pose {
            pos: wrist,
            rot: r7,
        }
        .compose(&self.hand)
    }

    fn limits(&self) -> (&[f64; 7], &[f64; 7]) {
        (&self.lower, &self.upper)
    }
}

/// Everything about one target and one elbow sign that does not depend on ψ.
#[derive(Debug, Clone, Copy)]
struct Family {
    theta4: f64,
    /// The swing axis: the shoulder–wrist direction.
    u: Vector3<f64>,
    /// R_03(ψ) = A_s sinψ + B_s cosψ + C_s (Eq. 30), ψ internal (from `r0`).
    a_s: Matrix3<f64>,
    b_s: Matrix3<f64>,
    c_s: Matrix3<f64>,
    /// R_y(θ4)ᵀ and the wrist-roll link's target orientation: R_47(ψ) = R_y(θ4)ᵀ R_03(ψ)ᵀ R_7
    /// (Eq. 36), whose coefficients A_w, B_w, C_w (Eq. 37) only the interval search needs.
    r4t: Matrix3<f64>,
    r7: Matrix3<f64>,
}

/// Shoulder-to-wrist vector and the wrist-roll link orientation for a hand target.
fn wrist_of(g: &ArmGeometry, target: &Pose) -> (Vector3<f64>, Matrix3<f64>) {
    let r7 = target.rot * g.hand.rot.transpose();
    let wrist = target.pos - r7 * g.hand.pos;
    (wrist - g.shoulder, r7) // Eq. (14)
}

/// The smallest rotation taking unit vector `a` to unit vector `b`.
fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    let c = a.dot(b);
    let axis = a.cross(b);
    if c > -1.0 + 1e-9 {
        // Rodrigues with sinθ folded in: R = I + [k]× + [k]×² / (1 + c), k = a × b.
        let k = skew(&axis);
        Matrix3::identity() + k + k * k / (1.0 + c)
    } else {
        // Opposite: half a turn about any axis perpendicular to a.
        let p = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let n = a.cross(&p).normalize();
        2.0 * n * n.transpose() - Matrix3::identity()
    }
}

/// Roots ψ of α sinψ + β cosψ + γ = 0 (none, or two).
fn roots(alpha: f64, beta: f64, gamma: f64) -> Option<[f64; 2]> {
    let r = (alpha * alpha + beta * beta).sqrt();
    if r < 1e-12 || gamma.abs() > r {
        return None;
    }
    let phi = trig::atan2(beta, alpha);
    let s = trig::asin(-gamma / r);
    Some([wrap(s - phi), wrap(PI - s - phi)])
}

impl Family {
    fn new(x_sw: &Vector3<f64>, r7: &Matrix3<f64>, g: &ArmGeometry, theta4: f64) -> Self {
        let (s4, c4) = trig::sin_cos(theta4);
        // Shoulder-to-wrist in the shoulder-yaw frame (Eq. 15): (0,0,−d_se) + R_y(θ4)(0,0,−d_ew).
        let v = Vector3::new(-g.d_ew * s4, 0.0, -g.d_se - g.d_ew * c4);
        let u = x_sw.normalize();
        let r0 = rotation_between(&v.normalize(), &u);
        // Eq. (30) with [u]×² = u uᵀ − I: A_s = [u]× R°, C_s = u (uᵀ R°), B_s = R° − C_s.
        let c_s = u * (u.transpose() * r0);
        let b_s = r0 - c_s;
        let a_s = Matrix3::from_columns(&[
            u.cross(&r0.column(0).into_owned()),
            u.cross(&r0.column(1).into_owned()),
            u.cross(&r0.column(2).into_owned()),
        ]);
        // R_y(θ4)ᵀ.
        let r4t = Matrix3::new(c4, 0.0, -s4, 0.0, 1.0, 0.0, s4, 0.0, c4);
        Self {
            theta4,
            u,
            a_s,
            b_s,
            c_s,
            r4t,
            r7: *r7,
        }
    }

    /// Internal ψ of the reference plane (θ3 = 0): public ψ = internal − psi0 [rad].
    /// θ3 = atan2(R₁₀, R₁₁) = 0, i.e. R₁₀ = 0 with R₁₁ > 0.
    fn psi0(&self) -> f64 {
        let (a, b, c) = (&self.a_s, &self.b_s, &self.c_s);
        // The roots of α sinψ + β cosψ + γ = 0 as (sinψ, cosψ) · r: with φ = atan2(β, α) and
        // σ = asin(−γ/r), ψ = σ − φ or π − σ − φ (see `roots`), expanded so that the sign of
        // R₁₁ there needs no trigonometric call.
        let (alpha, beta, gamma) = (a[(1, 0)], b[(1, 0)], c[(1, 0)]);
        let r = (alpha * alpha + beta * beta).sqrt();
        if r < 1e-12 || gamma.abs() > r {
            return 0.0;
        }
        let x = -gamma / r;
        let cx = ((1.0 - x) * (1.0 + x)).sqrt();
        let candidates = [
            (x * alpha - cx * beta, cx * alpha + x * beta),
            (x * alpha + cx * beta, x * beta - cx * alpha),
        ];
        candidates
            .into_iter()
            .find(|&(s, co)| a[(1, 1)] * s + b[(1, 1)] * co + c[(1, 1)] * r > 0.0)
            .map_or(0.0, |(s, co)| trig::atan2(s, co))
    }

    /// All four branches' joint angles at internal ψ: [shoulder branch][wrist branch].
    fn angles(&self, psi: f64) -> [[[f64; 7]; 2]; 2] {
        let (s, c) = trig::sin_cos(psi);
        self.angles_at(s, c)
    }

    /// [`Self::angles`] at the internal ψ of sine `s` and cosine `c`.
    fn angles_at(&self, s: f64, c: f64) -> [[[f64; 7]; 2]; 2] {
        self.angles_of(&self.rotations(s, c))
    }

    /// R_03 (Eq. 30) and R_47 (Eq. 36) at the internal ψ of sine `s` and cosine `c`.
    fn rotations(&self, s: f64, c: f64) -> (Matrix3<f64>, Matrix3<f64>) {
        let r03 = self.a_s * s + self.b_s * c + self.c_s;
        // R_47 = R_y(θ4)ᵀ (R_03ᵀ R_7); R_y(θ4)ᵀ mixes rows 0 and 2 only.
        let n = r03.tr_mul(&self.r7);
        let (c4, s4) = (self.r4t[(0, 0)], self.r4t[(2, 0)]);
        let (n0, n2) = (n.row(0), n.row(2));
        let w = Matrix3::from_rows(&[c4 * n0 - s4 * n2, n.row(1).into_owned(), s4 * n0 + c4 * n2]);
        (r03, w)
    }

    /// Whether some branch may be within the limits at these rotations (to
    /// `LIMIT_TOLERANCE_RAD`, loosely): every joint's sign conditions on the matrix entries
    /// (Eqs. 33–35 and 39–41), where the joint angles take six atan2. A branch this rules out
    /// is outside its limits; one it lets through is confirmed by the angles.
    fn some_branch_may_hold(
        &self,
        (r03, w): &(Matrix3<f64>, Matrix3<f64>),
        limits: &[JointTrig; 7],
    ) -> bool {
        let tol = LIMIT_TOLERANCE_RAD;
        let shoulder = |k: usize| {
            limits[1].asin_may_hold(-r03[(1, 2)], k, tol)
                && limits[0].atan2_may_hold(r03[(0, 2)], r03[(2, 2)], k, tol)
                && limits[2].atan2_may_hold(r03[(1, 0)], r03[(1, 1)], k, tol)
        };
        let wrist = |k: usize| {
            limits[5].asin_may_hold(-w[(2, 0)], k, tol)
                && limits[4].atan2_may_hold(w[(1, 0)], w[(0, 0)], k, tol)
                && limits[6].atan2_may_hold(w[(2, 1)], w[(2, 2)], k, tol)
        };
        (shoulder(0) || shoulder(1)) && (wrist(0) || wrist(1))
    }

    /// [`Self::angles`] at these rotations.
    fn angles_of(&self, (r03, w): &(Matrix3<f64>, Matrix3<f64>)) -> [[[f64; 7]; 2]; 2] {
        let (r03, w) = (*r03, *w);
        let sh = |i: usize, j: usize| r03[(i, j)];
        let wr = |i: usize, j: usize| w[(i, j)];
        // Eqs. (33)–(35), with θ2 by atan2 so that it stays exact near ±π/2.
        let (s02, s22, s12, s10, s11) = (sh(0, 2), sh(2, 2), sh(1, 2), sh(1, 0), sh(1, 1));
        let c2 = (s02 * s02 + s22 * s22).sqrt();
        let t1 = trig::atan2(s02, s22);
        let t2 = trig::atan2(-s12, c2);
        let t3 = trig::atan2(s10, s11);
        // Eqs. (39)–(41).
        let (w00, w10, w20, w21, w22) = (wr(0, 0), wr(1, 0), wr(2, 0), wr(2, 1), wr(2, 2));
        let c6 = (w00 * w00 + w10 * w10).sqrt();
        let t5 = trig::atan2(w10, w00);
        let t6 = trig::atan2(-w20, c6);
        let t7 = trig::atan2(w21, w22);
        // The other branch of each spherical joint: (θa + π, π − θb, θc + π).
        let shoulder = [[t1, t2, t3], [flip(t1), mirror(t2), flip(t3)]];
        let wrist = [[t5, t6, t7], [flip(t5), mirror(t6), flip(t7)]];
        let mut out = [[[0.0; 7]; 2]; 2];
        for (bs, sh) in shoulder.iter().enumerate() {
            for (bw, wr) in wrist.iter().enumerate() {
                out[bs][bw] = [sh[0], sh[1], sh[2], self.theta4, wr[0], wr[1], wr[2]];
            }
        }
        out
    }

    /// Eq. (37): R_47(ψ) = A_w sinψ + B_w cosψ + C_w.
    fn wrist_coefficients(&self) -> [Matrix3<f64>; 3] {
        // R_y(θ4)ᵀ mixes rows 0 and 2 only.
        let (c4, s4) = (self.r4t[(0, 0)], self.r4t[(2, 0)]);
        [self.a_s, self.b_s, self.c_s].map(|m| {
            let n = m.tr_mul(&self.r7);
            let (r0, r1, r2) = (n.row(0), n.row(1), n.row(2));
            Matrix3::from_rows(&[c4 * r0 - s4 * r2, r1.into_owned(), s4 * r0 + c4 * r2])
        })
    }

    /// Shoulder branch `bs`'s and wrist branch `bw`'s joint limits as sign conditions on
    /// sinusoids in ψ (Eqs. 33–35 and 39–41; see `psi_roots`), in `out`; false when one of
    /// the joints is never within its limits.
    fn conditions(
        &self,
        wrist: &[Matrix3<f64>; 3],
        limits: &[JointTrig; 7],
        bs: usize,
        bw: usize,
        out: &mut Conditions,
    ) -> bool {
        let at = |m: &[Matrix3<f64>; 3], e: (usize, usize)| Sinusoid {
            alpha: m[0][e],
            beta: m[1][e],
            gamma: m[2][e],
        };
        out.clear();
        // θa = atan2(e0, e1), θb = asin(−e2), θc = atan2(e3, e4); the asin joint first, as its
        // limits alone may rule the branch out (on HRP-4, every θb = π − asin).
        let mut spherical = |m: &[Matrix3<f64>; 3], j: [usize; 3], e: [(usize, usize); 5], k| {
            limits[j[1]].asin_conditions(at(m, e[2]).scaled(-1.0), k, out);
            if out.impossible() {
                return false;
            }
            limits[j[0]].atan2_conditions(at(m, e[0]), at(m, e[1]), k, out);
            limits[j[2]].atan2_conditions(at(m, e[3]), at(m, e[4]), k, out);
            true
        };
        // Eqs. (33)–(35): θ1 = atan2(R₀₂, R₂₂), θ2 = asin(−R₁₂), θ3 = atan2(R₁₀, R₁₁).
        let shoulder = [self.a_s, self.b_s, self.c_s];
        let e_s = [(0, 2), (2, 2), (1, 2), (1, 0), (1, 1)];
        // Eqs. (39)–(41): θ5 = atan2(W₁₀, W₀₀), θ6 = asin(−W₂₀), θ7 = atan2(W₂₁, W₂₂).
        let e_w = [(1, 0), (0, 0), (2, 0), (2, 1), (2, 2)];
        spherical(&shoulder, [0, 1, 2], e_s, bs) && spherical(wrist, [4, 5, 6], e_w, bw)
    }

    /// The ψ at which each shoulder branch, and each wrist branch, is within its joints'
    /// limits (Eqs. 33–35 and 39–41 as atan2 and asin of sinusoids in ψ; see `psi_set`): the
    /// sets the root search is checked against.
    #[cfg(test)]
    fn feasible_sets(&self, limits: &[JointTrig; 7]) -> ([PsiSet; 2], [PsiSet; 2]) {
        let shoulder = [self.a_s, self.b_s, self.c_s];
        let at = |m: &[Matrix3<f64>; 3], e: (usize, usize)| Sinusoid {
            alpha: m[0][e],
            beta: m[1][e],
            gamma: m[2][e],
        };
        let neg = |s: Sinusoid| Sinusoid {
            alpha: -s.alpha,
            beta: -s.beta,
            gamma: -s.gamma,
        };
        let spherical = |m: &[Matrix3<f64>; 3], j: [usize; 3], e: [(usize, usize); 5]| {
            // θa = atan2(e0, e1), θb = asin(−e2), θc = atan2(e3, e4); the asin joint first,
            // as its limits alone may rule a branch out (on HRP-4, every θb = π − asin).
            let mut sets = asin_joint(neg(at(m, e[2])), &limits[j[1]]);
            let alive = |sets: &[PsiSet; 2]| [!sets[0].is_empty(), !sets[1].is_empty()];
            for (u, v, t) in [(e[0], e[1], j[0]), (e[3], e[4], j[2])] {
                let a = atan2_joint(at(m, u), at(m, v), &limits[t], alive(&sets));
                for (s, a) in sets.iter_mut().zip(&a) {
                    if !s.is_empty() {
                        *s = s.intersect(a);
                    }
                }
            }
            sets
        };
        // Eqs. (33)–(35): θ1 = atan2(R₀₂, R₂₂), θ2 = asin(−R₁₂), θ3 = atan2(R₁₀, R₁₁).
        let shoulder = spherical(
            &shoulder,
            [0, 1, 2],
            [(0, 2), (2, 2), (1, 2), (1, 0), (1, 1)],
        );
        if shoulder.iter().all(PsiSet::is_empty) {
            return (shoulder, [PsiSet::empty(); 2]);
        }
        // Eqs. (39)–(41): θ5 = atan2(W₁₀, W₀₀), θ6 = asin(−W₂₀), θ7 = atan2(W₂₁, W₂₂).
        let wrist = spherical(
            &self.wrist_coefficients(),
            [4, 5, 6],
            [(1, 0), (0, 0), (2, 0), (2, 1), (2, 2)],
        );
        (shoulder, wrist)
    }

    /// Every ψ at which some shoulder or wrist joint meets one of its limits (the same ψ for
    /// both branches of a joint), sorted, with −π and π.
    fn limit_crossings(&self, g: &ArmGeometry, out: &mut [f64; 2 + 6 * 2 * 2]) -> usize {
        let mut n = 0;
        out[n] = -PI;
        n += 1;
        let mut push = |r: Option<[f64; 2]>| {
            if let Some(r) = r {
                out[n] = r[0];
                out[n + 1] = r[1];
                n += 2;
            }
        };
        // (joint index, matrix set, numerator entry, denominator entry) for atan2 joints;
        // (joint index, matrix set, entry) for the asin joints θ2 = asin(−R₁₂), θ6 = asin(−W₂₀).
        // Eq. (37): the wrist's coefficient matrices.
        let [a_w, b_w, c_w] = self.wrist_coefficients();
        let sets = [(&self.a_s, &self.b_s, &self.c_s), (&a_w, &b_w, &c_w)];
        let tan_joints = [
            (0, 0, (0, 2), (2, 2)),
            (2, 0, (1, 0), (1, 1)),
            (4, 1, (1, 0), (0, 0)),
            (6, 1, (2, 1), (2, 2)),
        ];
        for (j, set, num, den) in tan_joints {
            let (a, b, c) = sets[set];
            for lim in [g.lower[j], g.upper[j]] {
                if !lim.is_finite() {
                    continue;
                }
                let (sl, cl) = lim.sin_cos();
                // atan2(u, v) = lim  ⇒  u cos(lim) − v sin(lim) = 0.
                push(roots(
                    a[num] * cl - a[den] * sl,
                    b[num] * cl - b[den] * sl,
                    c[num] * cl - c[den] * sl,
                ));
            }
        }
        for (j, set, e) in [(1, 0, (1, 2)), (5, 1, (2, 0))] {
            let (a, b, c) = sets[set];
            for lim in [g.lower[j], g.upper[j]] {
                if !lim.is_finite() {
                    continue;
                }
                // −R(ψ) = sin(lim), for θ and for π − θ alike.
                push(roots(-a[e], -b[e], -c[e] - lim.sin()));
            }
        }
        out[n] = PI;
        n += 1;
        out[..n].sort_unstable_by(f64::total_cmp);
        n
    }
}

/// θ + π wrapped to (−π, π], for θ in (−π, π].
fn flip(t: f64) -> f64 {
    if t > 0.0 { t - PI } else { t + PI }
}

/// π − θ wrapped to (−π, π], for θ in [−π/2, π/2].
fn mirror(t: f64) -> f64 {
    let m = PI - t;
    if m > PI { m - 2.0 * PI } else { m }
}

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
fn psi_nearest_elbow(f: &Family, current: &[f64; 7]) -> f64 {
    // R_y(θ1) R_x(θ2) R_z(θ3) (0, 0, −d_se) = −d_se (sin θ1 cos θ2, −sin θ2, cos θ1 cos θ2).
    let ((s1, c1), (s2, c2)) = (trig::sin_cos(current[0]), trig::sin_cos(current[1]));
    let elbow = Vector3::new(s1 * c2, -s2, c1 * c2);
    // The elbow at internal ψ = 0: (B_s + C_s)(0, 0, −d_se), R°'s third column scaled. Both
    // elbows' common factor −d_se scales both arguments of the atan2 alike, so it is dropped.
    let e0 = f.b_s.column(2) + f.c_s.column(2);
    // The angle about u between their components across u, the components formed first: with
    // the arm near straight both are short, and a · b expanded as e0 · elbow − (u · e0)(u · elbow)
    // would lose them in the cancellation (2e-6 rad on the round-trip test).
    let u = &f.u;
    let a = e0 - u * u.dot(&e0);
    let b = elbow - u * u.dot(&elbow);
    trig::atan2(u.dot(&a.cross(&b)), a.dot(&b))
}

fn distance(a: &[f64; 7], b: &[f64; 7]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The elbow angles of the two families (Eq. 17, both signs) that are within the elbow's
/// limits (up to the tolerance, then clamped onto them).
fn elbow_angles(g: &ArmGeometry, x_sw: &Vector3<f64>) -> [Option<f64>; 2] {
    let l = x_sw.norm();
    let c4 =
        ((l * l - g.d_se * g.d_se - g.d_ew * g.d_ew) / (2.0 * g.d_se * g.d_ew)).clamp(-1.0, 1.0);
    let t4 = c4.acos(); // Eq. (17), both signs
    std::array::from_fn(|k| {
        let theta4 = if k == 0 { -t4 } else { t4 };
        let within = theta4 >= g.lower[3] - LIMIT_TOLERANCE_RAD
            && theta4 <= g.upper[3] + LIMIT_TOLERANCE_RAD;
        (within && !(k == 1 && t4 == 0.0)).then(|| theta4.clamp(g.lower[3], g.upper[3]))
    })
}

/// The candidate families (elbow signs) whose elbow angle is within its limits.
fn families(
    g: &ArmGeometry,
    x_sw: &Vector3<f64>,
    r7: &Matrix3<f64>,
    out: &mut [Option<Family>; 2],
) {
    for (o, t4) in out.iter_mut().zip(elbow_angles(g, x_sw)) {
        *o = t4.map(|t4| Family::new(x_sw, r7, g, t4));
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
    for f in fams.iter().flatten() {
        let psi = psi_nearest_elbow(f, current);
        let public = wrap(psi - f.psi0());
        for q in f.angles(psi).iter().flatten() {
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
    let pref = |f: &Family| match prefer {
        PsiPreference::Current => psi_nearest_elbow(f, current),
        PsiPreference::Value(p) => wrap(p + f.psi0()),
    };
    // Fast path: some branch is within the limits at the preferred ψ. The family whose elbow
    // is nearer the current one first: every solution of the other is at least its elbow's
    // difference away, so when the first has one nearer than that the other is not built.
    let elbows = elbow_angles(g, x_sw);
    let limits = g.limit_trig();
    let mut fams: [Option<Family>; 2] = [None, None];
    let mut prefs = [0.0; 2];
    let mut best: Option<(f64, ArmSolution)> = None;
    let mut best_family = 0;
    let gap = |k: usize| elbows[k].map_or(f64::INFINITY, |t4| (t4 - current[3]).powi(2));
    let order = if gap(1) < gap(0) { [1, 0] } else { [0, 1] };
    for k in order {
        let Some(t4) = elbows[k] else { continue };
        if best.is_some_and(|(bd, _)| bd <= gap(k)) {
            continue;
        }
        let f = fams[k].insert(Family::new(x_sw, r7, g, t4));
        let psi = pref(f);
        prefs[k] = psi;
        let (s, c) = trig::sin_cos(psi);
        let rotations = f.rotations(s, c);
        // A preferred ψ that fails is found so, before the angles' six atan2.
        if !f.some_branch_may_hold(&rotations, &limits) {
            continue;
        }
        for q in f
            .angles_of(&rotations)
            .iter()
            .flatten()
            .filter(|q| g.within(q))
        {
            let q = g.clamped(q);
            let d = distance(&q, current);
            if best.is_none_or(|(bd, _)| d < bd) {
                // ψ internal until the end (see below).
                best = Some((d, ArmSolution { q, psi }));
                best_family = k;
            }
        }
    }
    if let Some((_, s)) = best {
        let f = fams[best_family]
            .as_ref()
            .expect("the best solution's family");
        return Ok(ArmSolution {
            psi: wrap(s.psi - f.psi0()),
            ..s
        });
    }
    // No branch at the preferred ψ: each branch's feasible ψ nearest the preferred one, from
    // the roots of its joints' limit conditions (`psi_roots`).
    let mut conds = Conditions::new();
    let mut best: Option<(f64, f64, ArmSolution)> = None; // (|Δψ|, joint distance, solution)
    for (fi, f) in fams.iter().enumerate() {
        let Some(f) = f else { continue };
        let pref = trig::sin_cos(prefs[fi]);
        let wrist = f.wrist_coefficients();
        for (bs, bw) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            // A branch the asin joints' limits rule out (on HRP-4, every θ = π − asin).
            let possible = limits[1].asin_branch_possible(bs) && limits[5].asin_branch_possible(bw);
            if !(possible && f.conditions(&wrist, &limits, bs, bw, &mut conds)) {
                continue;
            }
            for (s, c) in conds.nearest_roots(pref) {
                let psi = trig::atan2(s, c);
                if best.is_some_and(|(dp, _, _)| arc_distance(prefs[fi], psi) > dp + 1e-12) {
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
                let key = (arc_distance(prefs[fi], at), distance(&q, current));
                if best.is_none_or(|(dp, dq, _)| {
                    key.0 < dp - 1e-12 || (key.0 <= dp + 1e-12 && key.1 < dq)
                }) {
                    let psi = wrap(at - f.psi0());
                    best = Some((key.0, key.1, ArmSolution { q, psi }));
                }
                break;
            }
        }
    }
    best.map(|(_, _, s)| s)
        .ok_or_else(|| least_violation(g, &fams, &prefs))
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
    for f in fams.iter().flatten() {
        let n = f.limit_crossings(g, &mut crossings);
        let psi0 = f.psi0();
        let mut consider = |psi: f64| {
            for q in f.angles(psi).iter().flatten() {
                let v = g.violation(q).1;
                let key = v + 1e-6 * distance(q, current).sqrt();
                if key < best.0 {
                    best = (key, *q, wrap(psi - psi0));
                }
            }
        };
        for w in crossings[..n].windows(2) {
            consider(w[0]);
            consider(0.5 * (w[0] + w[1]));
        }
        // The arm angle nearest the current elbow too: among equally bad candidates the
        // nearest wins, and without it the choice hops between the sampled angles from one
        // cycle to the next (an arm folded at its elbow limit chattered so).
        consider(psi_nearest_elbow(f, current));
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
    wrap(psi_nearest_elbow(&f, q) - f.psi0())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workloads;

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

//! Whether, and how, the contact hull can rotate about one of its edges (Harada et al. 2006,
//! Sec. IV-A and IV-B): Proposition 1 (Eqs. 8–11), the moment about the edge (Eqs. 12–13),
//! Proposition 2 (Eq. 15).
//!
//! The robot is modelled as a massless convex polyhedron — the hull of its contact points —
//! carrying its mass; it falls by rotating about an edge X–Y. Rotation angles Δθ and moments
//! m^(XY) are taken about the unit axis u = (p_X − p_Y)/‖p_X − p_Y‖ (Eq. 10).

use nalgebra::Vector3;

use super::BalanceError;
use super::gzmp::{Contact, GzmpInput, Plane, gzmp_on_plane};
use super::hull3d::HULL_TOLERANCE_M;

/// An element of d^(XY) smaller than this counts as zero: that contact slides along its
/// surface to first order and blocks neither sense of rotation [m].
pub const D_TOLERANCE_M: f64 = 1e-9;

/// The sense of a rotation about the edge axis u = (p_X − p_Y)/‖p_X − p_Y‖.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Δθ > 0: right-handed about u.
    Positive,
    /// Δθ < 0.
    Negative,
}

impl Sense {
    /// +1 or −1.
    pub fn sign(self) -> f64 {
        match self {
            Sense::Positive => 1.0,
            Sense::Negative => -1.0,
        }
    }
}

/// Proposition 1: can the hull rotate about the edge without a contact entering its surface?
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mobility {
    /// d^(XY) has elements of both signs: either sense pushes a contact into the environment.
    Blocked,
    /// Every nonzero element of d^(XY) has this sign: the hull may rotate in this sense, which
    /// lifts those contacts off.
    Rotates(Sense),
    /// Every element of d^(XY) is zero: rotating either way, every contact off the edge slides
    /// along its surface and none lifts off (e.g. a yaw about a vertical edge over a flat
    /// floor). That is a sliding motion, which the paper leaves to friction as it does
    /// translation; it is not a fall about the edge and does not bound the region.
    Free,
}

/// One edge of the contact hull, analysed.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeAnalysis {
    /// Indices of the contacts X and Y at the edge's ends.
    pub x: usize,
    /// See `x`.
    pub y: usize,
    /// The unit axis u = (p_X − p_Y)/‖p_X − p_Y‖ (Eq. 10).
    pub axis: Vector3<f64>,
    /// Eq. (11): for each contact j off the edge's line, (j, d_j) with
    /// d_j = ((p_j − p_rot) × n_j) · u [m]; a rotation Δθ moves contact j off its surface by
    /// d_j Δθ.
    pub d: Vec<(usize, f64)>,
    /// Proposition 1.
    pub mobility: Mobility,
    /// Eqs. (12)–(13): the moment of the reaction wrench about the edge, m^(XY) = u · τ_E(p_rot)
    /// [N m]. The contacts can only supply m = d^(XY)ᵀ k with k ≥ 0 (Eq. 12).
    pub moment: f64,
    /// Eq. (15): L^(XY), the change of m^(XY) per radian of rotation caused by the turning
    /// gravity vector, M u · ((p_G − p_rot) × (u × g)) [N m/rad].
    pub l: f64,
    /// Definition 2: the GZMP on the virtual plane through the edge tilted least from the
    /// horizontal ([`Plane::through_edge`]) [m]; `None` for a vertical edge or a reaction force
    /// (almost) along that plane.
    pub gzmp_virtual: Option<Vector3<f64>>,
}

impl EdgeAnalysis {
    /// Proposition 1 holds: the hull might tip about this edge, lifting contacts off.
    pub fn may_rotate(&self) -> bool {
        matches!(self.mobility, Mobility::Rotates(_))
    }

    /// The hull does not start to tip about this edge: m^(XY) has the sign of the allowed Δθ,
    /// so contacts pushing (k > 0 in Eq. 12) can supply it — or the edge cannot tip at all
    /// ([`Mobility::Blocked`], [`Mobility::Free`]).
    pub fn holds(&self) -> bool {
        holds(self.mobility, self.moment)
    }

    /// Proposition 2: the hull might rotate about this edge and, once it does, the turning
    /// gravity vector speeds the rotation up (L^(XY) < 0) — an inverted pendulum about the edge.
    /// When false for an edge that may rotate, the hull swings back like a hanging pendulum.
    pub fn accelerates(&self) -> bool {
        self.may_rotate() && self.l < 0.0
    }
}

/// What decides whether the hull holds about one edge: its axis, Proposition 1 and the moment
/// (Eqs. 10–13), without d^(XY)'s rows, L^(XY) or the virtual plane's GZMP ([`analyze_edge`]
/// has them). Allocation-free, for a control loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeMoment {
    /// The unit axis u = (p_X − p_Y)/‖p_X − p_Y‖ (Eq. 10).
    pub axis: Vector3<f64>,
    /// Proposition 1.
    pub mobility: Mobility,
    /// Eqs. (12)–(13): m^(XY) = u · τ_E(p_rot) [N m].
    pub moment: f64,
}

impl EdgeMoment {
    /// As [`EdgeAnalysis::holds`].
    pub fn holds(&self) -> bool {
        holds(self.mobility, self.moment)
    }
}

fn holds(mobility: Mobility, moment: f64) -> bool {
    match mobility {
        Mobility::Blocked | Mobility::Free => true,
        Mobility::Rotates(s) => s.sign() * moment > 0.0,
    }
}

/// Eq. (11): (j, d_j) for each contact j off the line through `p_rot` along `u`.
fn d_rows<'a>(
    contacts: &'a [Contact],
    p_rot: Vector3<f64>,
    u: Vector3<f64>,
) -> impl Iterator<Item = (usize, f64)> + 'a {
    contacts.iter().enumerate().filter_map(move |(j, c)| {
        let r = c.point - p_rot;
        let off_line_sq = (r - u * r.dot(&u)).norm_squared();
        // Eq. (11): the j-th row of d^(XY).
        (off_line_sq > HULL_TOLERANCE_M * HULL_TOLERANCE_M).then(|| (j, r.cross(&c.normal).dot(&u)))
    })
}

/// The axis, mobility and moment of the edge between contacts `x` and `y` ([`analyze_edge`]
/// without the rest). Fails and panics as [`analyze_edge`] does.
pub fn edge_moment(
    contacts: &[Contact],
    x: usize,
    y: usize,
    input: &GzmpInput,
) -> Result<EdgeMoment, BalanceError> {
    let (p_x, p_y) = (contacts[x].point, contacts[y].point);
    let length = (p_x - p_y).norm();
    if !length.is_finite() || length <= HULL_TOLERANCE_M {
        return Err(BalanceError::DegenerateHull { n: 2 });
    }
    let u = (p_x - p_y) / length;
    let p_rot = p_y; // any point of the edge's line (Eq. 8)
    let (mut positive, mut negative) = (false, false);
    for (_, dj) in d_rows(contacts, p_rot, u) {
        positive |= dj > D_TOLERANCE_M;
        negative |= dj < -D_TOLERANCE_M;
    }
    let mobility = match (positive, negative) {
        (true, true) => Mobility::Blocked,
        (true, false) => Mobility::Rotates(Sense::Positive),
        (false, true) => Mobility::Rotates(Sense::Negative),
        (false, false) => Mobility::Free,
    };
    // Eqs. (12)–(13): the moment about the edge's line, taken at a point of it. Eq. (13) takes
    // it at the GZMP of a plane containing the edge, where it is u · ((p_E − p_rot) × f_E);
    // moving the reference point along the wrench gives the same number (see the tests).
    let moment = u.dot(&input.moment_about(&p_rot));
    Ok(EdgeMoment {
        axis: u,
        mobility,
        moment,
    })
}

/// Analyses the edge between contacts `x` and `y` of `contacts` for the motion `input`.
///
/// Contacts within [`HULL_TOLERANCE_M`] of the edge's line do not move when the hull turns
/// about it and are left out of d^(XY). `input` should be validated
/// ([`GzmpInput::validate`]) and the normals be unit vectors (as [`super::analyze`] does).
/// Fails with [`BalanceError::DegenerateHull`] when X and Y are closer than
/// [`HULL_TOLERANCE_M`] or not finite (no edge). Panics when `x` or `y` is not an index of `contacts`.
pub fn analyze_edge(
    contacts: &[Contact],
    x: usize,
    y: usize,
    input: &GzmpInput,
) -> Result<EdgeAnalysis, BalanceError> {
    let EdgeMoment {
        axis: u,
        mobility,
        moment,
    } = edge_moment(contacts, x, y, input)?;
    let (p_x, p_y) = (contacts[x].point, contacts[y].point);
    let p_rot = p_y;
    let d: Vec<(usize, f64)> = d_rows(contacts, p_rot, u).collect();
    // Eq. (15), with ‖p_X − p_Y‖ divided out: L = M u · (r × (u × g)).
    let g = Vector3::new(0.0, 0.0, -input.gravity);
    let l = input.mass * u.dot(&(input.p_g - p_rot).cross(&u.cross(&g)));
    let gzmp_virtual = Plane::through_edge(&p_x, &p_y)
        .and_then(|plane| gzmp_on_plane(input, &plane, 1e-6 * input.reaction_force().norm()))
        .ok();
    Ok(EdgeAnalysis {
        x,
        y,
        axis: u,
        d,
        mobility,
        moment,
        l,
        gzmp_virtual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::gzmp::STANDARD_GRAVITY;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Two point feet on the floor and a hand on a box in front, normal `hand_normal`.
    fn triangle(hand_normal: Vector3<f64>) -> Vec<Contact> {
        vec![
            Contact::floor(v(0.0, 0.1, 0.0)),
            Contact::floor(v(0.0, -0.1, 0.0)),
            Contact {
                point: v(0.4, -0.2, 0.5),
                normal: hand_normal,
            },
        ]
    }

    #[test]
    fn feet_edge_rotates_in_the_sense_the_hand_allows() {
        let rest = GzmpInput::at_rest(38.0, v(0.05, 0.0, 0.76));
        let push = analyze_edge(&triangle(-Vector3::x()), 0, 1, &rest).unwrap();
        let pull = analyze_edge(&triangle(Vector3::x()), 0, 1, &rest).unwrap();
        // u = +y; the hand 0.5 m up with normal −x gives d = ((p_H − p_rot) × n) · u = −0.5.
        assert_eq!(push.d.len(), 1);
        assert!((push.d[0].1 + 0.5).abs() < 1e-15);
        assert_eq!(push.mobility, Mobility::Rotates(Sense::Negative));
        assert_eq!(pull.mobility, Mobility::Rotates(Sense::Positive));
        // CoG 5 cm in front of the feet: the weight tips the robot forward about +y... the
        // contacts must supply m = −M g · 0.05 (about +y), which only the pushing hand can.
        let m = -38.0 * STANDARD_GRAVITY * 0.05;
        assert!((push.moment - m).abs() < 1e-12 && (pull.moment - m).abs() < 1e-12);
        assert!(push.holds() && !pull.holds());
        // Rotating about a floor edge lifts the CoG's support: an inverted pendulum.
        assert!(push.l < 0.0 && push.accelerates());
        assert!(
            (push.l + 38.0 * STANDARD_GRAVITY * 0.76).abs() < 1e-9,
            "{}",
            push.l
        );
    }

    #[test]
    fn a_diagonal_of_the_feet_is_blocked() {
        let c: Vec<Contact> = [(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)]
            .iter()
            .map(|&(x, y)| Contact::floor(v(x, y, 0.0)))
            .collect();
        let rest = GzmpInput::at_rest(38.0, v(0.0, 0.0, 0.76));
        assert_eq!(
            analyze_edge(&c, 0, 2, &rest).unwrap().mobility,
            Mobility::Blocked
        );
        let side = analyze_edge(&c, 0, 1, &rest).unwrap();
        assert!(side.may_rotate() && side.holds());
        // The virtual plane of a floor edge is the floor; its GZMP there is below the CoG.
        let e = side.gzmp_virtual.unwrap();
        assert!(e.norm() < 1e-12, "{e:?}");
    }

    #[test]
    fn cog_below_the_edge_swings_back() {
        // Hanging from two hand contacts above the CoG: L > 0 (Proposition 2 fails).
        let c = vec![
            Contact {
                point: v(0.4, 0.2, 1.2),
                normal: -Vector3::x(),
            },
            Contact {
                point: v(0.4, -0.2, 1.2),
                normal: -Vector3::x(),
            },
            Contact::floor(v(0.0, 0.0, 0.0)),
        ];
        let rest = GzmpInput::at_rest(38.0, v(0.2, 0.0, 0.5));
        let e = analyze_edge(&c, 0, 1, &rest).unwrap();
        assert!(e.may_rotate());
        assert!(
            (e.l - 38.0 * STANDARD_GRAVITY * 0.7).abs() < 1e-9,
            "{}",
            e.l
        );
        assert!(!e.accelerates());
    }

    #[test]
    fn a_contact_sliding_along_its_surface_blocks_nothing() {
        // Rotating about the x axis moves the only other contact along its wall (normal x).
        let c = vec![
            Contact::floor(v(0.0, 0.0, 0.0)),
            Contact::floor(v(1.0, 0.0, 0.0)),
            Contact {
                point: v(0.5, 0.0, 1.0),
                normal: Vector3::x(),
            },
        ];
        let e = analyze_edge(&c, 1, 0, &GzmpInput::at_rest(38.0, v(0.5, 0.0, 0.5))).unwrap();
        assert_eq!(e.mobility, Mobility::Free);
        assert!(e.holds() && !e.may_rotate() && !e.accelerates());
    }

    #[test]
    fn coincident_ends_are_no_edge() {
        let c = vec![Contact::floor(v(0.1, 0.0, 0.0)); 2];
        let rest = GzmpInput::at_rest(38.0, v(0.0, 0.0, 0.7));
        assert_eq!(
            analyze_edge(&c, 0, 1, &rest),
            Err(BalanceError::DegenerateHull { n: 2 })
        );
    }
}

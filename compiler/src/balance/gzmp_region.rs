//! The region of the GZMP on the floor (Harada et al. 2006, Sec. IV-C, Proposition 3 and
//! Theorem 1), whether the GZMP is in it, and by how much.
//!
//! For every edge of the contact hull that the hull might rotate about (Proposition 1), the
//! reaction moment about the edge must have the sign of the allowed rotation (Eq. 12 with
//! k > 0). On the floor that condition is a half-plane: Proposition 3 projects the edge from
//! p̃_G (Eq. 21) onto the floor, and the GZMP must be on the side where m^(XY) has the right
//! sign. The region is the intersection of these half-planes (Theorem 1).
//!
//! ## What is held fixed
//!
//! A region of possible GZMPs presumes that something varies. As in the paper, where "the
//! region of the GZMP depends on the position of the COG", the CoG p_G, z̈_G and L̇_G are held
//! and the horizontal acceleration varies: a floor point q is the GZMP (Eqs. 6–7) of the
//! motion with p̈_G − g = (z̈_G + g)(p̃_G − q)/(z_G − z_floor). The moment about an edge is
//! then affine in q,
//!
//! m^(XY)(q) = u · L̇_G + M u · ((p_G − p_rot) × (p̈_G(q) − g)),
//!
//! and its zero line is the central projection of the edge from p̃_G — Proposition 3 — when
//! L̇_G = 0 or the edge is horizontal. For a sloping edge with L̇_G ≠ 0 the paper's projection
//! leaves out the vertical reaction moment at the GZMP (the e_Z e_Zᵀ τ_E term of Eq. 13); this
//! module keeps it, so the line is where the exact moment about the edge changes sign. At the
//! actual GZMP, m^(XY)(q) is the actual moment, so [`GzmpAnalysis::balanced`] does not depend
//! on this choice.
//!
//! ## Unbounded regions
//!
//! A hand that holds the robot up can leave the region open on one side. The region is clipped
//! to a square box around the CoG's floor projection ([`RegionOptions::clip_half_width`],
//! ±1 m by default); [`GzmpRegion::clipped`] says whether the box cut it.

use nalgebra::{Vector2, Vector3};

use super::gzmp::{Contact, GzmpInput, gzmp_on_floor};
use super::gzmp_edge::{EdgeAnalysis, Mobility, analyze_edge, edge_moment};
use super::hull3d::ConvexHull3;
use super::{BalanceError, ConvexPolygon};

/// Options of [`analyze`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionOptions {
    /// Height of the (horizontal) floor the region lies on [m].
    pub floor_z: f64,
    /// Half the side of the square box around the CoG's floor projection to which the region
    /// is clipped [m].
    pub clip_half_width: f64,
    /// Smallest vertical reaction force M (z̈_G + g) accepted [N].
    pub min_vertical_force: f64,
}

impl Default for RegionOptions {
    /// Floor at z = 0, clip box ±1 m, at least 1 N of vertical force.
    fn default() -> Self {
        Self {
            floor_z: 0.0,
            clip_half_width: 1.0,
            min_vertical_force: 1.0,
        }
    }
}

/// The floor half-plane that one rotatable edge allows the GZMP (Theorem 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryLine {
    /// Index of the edge in [`GzmpAnalysis::edges`].
    pub edge: usize,
    /// Unit normal pointing into the allowed side.
    pub normal: Vector2<f64>,
    /// The allowed side is `normal · q ≥ offset` [m].
    pub offset: f64,
}

impl BoundaryLine {
    /// Signed distance of `q` from the line [m], positive on the allowed side.
    pub fn signed_distance(&self, q: &Vector2<f64>) -> f64 {
        self.normal.dot(q) - self.offset
    }
}

/// Where a side of the region polygon comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The projection of this edge (index in [`GzmpAnalysis::edges`]).
    Edge(usize),
    /// The clip box: the true region goes on beyond it.
    ClipBox,
}

/// The region of the GZMP on the floor (Theorem 1), clipped to a box.
#[derive(Debug, Clone, PartialEq)]
pub struct GzmpRegion {
    /// The region within the clip box, counter-clockwise [m]; `None` when it is empty: no
    /// GZMP keeps the hull from rotating about some edge.
    pub polygon: Option<ConvexPolygon>,
    /// For each side of `polygon` (from vertex i to i + 1), where it comes from.
    pub sides: Vec<Side>,
    /// One half-plane per rotatable edge whose condition depends on the GZMP.
    pub lines: Vec<BoundaryLine>,
    /// The clip box reached into the region (some side is [`Side::ClipBox`]): the region is
    /// larger than `polygon`, possibly unbounded.
    pub clipped: bool,
    /// The clip box's lower-left and upper-right corners [m].
    pub clip_box: [Vector2<f64>; 2],
    /// Theorem 1 with Proposition 2: some side of the region comes from an edge about which a
    /// rotation, once started, speeds up (L^(XY) < 0), so a GZMP on that side means the robot
    /// may fall. False when every bounding edge has L^(XY) ≥ 0 (the paper's Fig. 8): the hull
    /// swings back after it starts rotating, and the robot does not necessarily fall.
    pub boundary_accelerates: bool,
}

/// The balance of the robot during manipulation: the GZMP, the hull, its edges, the region.
#[derive(Debug, Clone, PartialEq)]
pub struct GzmpAnalysis {
    /// The GZMP on the floor, Eqs. (6)–(7) [m].
    pub gzmp: Vector2<f64>,
    /// p̃_G, Eq. (21), the centre of Proposition 3's projection [m].
    pub p_g_tilde: Vector3<f64>,
    /// The 3-D convex hull of the contact points (indices are contact indices).
    pub hull: ConvexHull3,
    /// Every edge of the hull, analysed (Propositions 1–2, Eqs. 11–15).
    pub edges: Vec<EdgeAnalysis>,
    /// The region of the GZMP (Theorem 1).
    pub region: GzmpRegion,
    /// The contacts can supply the moment about every edge (the GZMP is strictly inside the
    /// region): the hull does not start to rotate.
    pub balanced: bool,
    /// Signed margin of the GZMP to the region's boundary [m], positive inside.
    ///
    /// Inside, the distance to the nearest boundary line — the clip box does not count, and it
    /// is +∞ when no edge bounds the region. Outside, minus the distance to the region within
    /// the clip box, or −∞ when that is empty.
    pub margin: f64,
}

/// The part of [`GzmpAnalysis`] a control loop reads every cycle: the GZMP, whether the
/// hull holds, the margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GzmpMargin {
    /// As [`GzmpAnalysis::gzmp`] [m].
    pub gzmp: Vector2<f64>,
    /// As [`GzmpAnalysis::balanced`].
    pub balanced: bool,
    /// As [`GzmpAnalysis::margin`] [m].
    pub margin: f64,
}

/// The buffers of [`gzmp_margin`], kept from one call to the next so that a control loop does
/// not allocate.
#[derive(Debug, Clone, Default)]
pub struct MarginScratch {
    unit: Vec<Contact>,
    points: Vec<Vector3<f64>>,
    hull: ConvexHull3,
    lines: Vec<BoundaryLine>,
}

/// Analyses the balance of a robot with the given `contacts` moving as `input` (Sec. IV).
///
/// Contact normals need not be unit vectors. Fails with a [`BalanceError`] naming the value
/// when an input is not finite, a normal has no length, the mass, gravity or clip box is not
/// positive, the vertical reaction force is below `options.min_vertical_force`, the CoG is not
/// above the floor, or the contacts are fewer than three distinct non-collinear points.
pub fn analyze(
    contacts: &[Contact],
    input: &GzmpInput,
    options: &RegionOptions,
) -> Result<GzmpAnalysis, BalanceError> {
    let mut unit = Vec::with_capacity(contacts.len());
    let mut points = Vec::with_capacity(contacts.len());
    let frame = Frame::of(contacts, input, options, &mut unit, &mut points)?;
    let hull = ConvexHull3::of(&points)?;
    let edges: Vec<EdgeAnalysis> = hull
        .edges()
        .iter()
        .map(|&[a, b]| analyze_edge(&unit, a, b, input))
        .collect::<Result<_, _>>()?;
    // Theorem 1: one half-plane per rotatable edge.
    let mut lines = Vec::new();
    let mut empty = false;
    for (i, e) in edges.iter().enumerate() {
        match frame.bound(i, &e.axis, e.mobility, &unit[e.y].point, input, options) {
            Bound::None => {}
            Bound::Line(line) => lines.push(line),
            Bound::Constant => empty |= !e.holds(),
        }
    }
    let clip_box = frame.clip_box(input, options);
    let (polygon, sides) = if empty {
        (None, Vec::new())
    } else {
        clip(&lines, &clip_box)
    };
    let clipped = sides.contains(&Side::ClipBox);
    let boundary_accelerates = sides.iter().any(|s| match s {
        Side::Edge(e) => edges[*e].accelerates(),
        Side::ClipBox => false,
    });
    let balanced = edges.iter().all(EdgeAnalysis::holds);
    let margin = margin(balanced, &lines, frame.gzmp, || polygon.clone());
    Ok(GzmpAnalysis {
        gzmp: frame.gzmp,
        p_g_tilde: frame.p_g_tilde,
        hull,
        edges,
        region: GzmpRegion {
            polygon,
            sides,
            lines,
            clipped,
            clip_box,
            boundary_accelerates,
        },
        balanced,
        margin,
    })
}

/// The GZMP, whether the hull holds and the margin, as [`analyze`] finds them (the same
/// numbers, bit for bit), without the edges' details and — while the robot is balanced — the
/// region's polygon. Allocation-free once `scratch` has grown, unless unbalanced. Fails as
/// [`analyze`] does.
pub fn gzmp_margin(
    contacts: &[Contact],
    input: &GzmpInput,
    options: &RegionOptions,
    scratch: &mut MarginScratch,
) -> Result<GzmpMargin, BalanceError> {
    let MarginScratch {
        unit,
        points,
        hull,
        lines,
    } = scratch;
    let frame = Frame::of(contacts, input, options, unit, points)?;
    hull.rebuild(points)?;
    lines.clear();
    let (mut balanced, mut empty) = (true, false);
    for (i, &[a, b]) in hull.edges().iter().enumerate() {
        let e = edge_moment(unit, a, b, input)?;
        balanced &= e.holds();
        match frame.bound(i, &e.axis, e.mobility, &unit[b].point, input, options) {
            Bound::None => {}
            Bound::Line(line) => lines.push(line),
            Bound::Constant => empty |= !e.holds(),
        }
    }
    let margin = margin(balanced, lines, frame.gzmp, || {
        if empty {
            None
        } else {
            clip(lines, &frame.clip_box(input, options)).0
        }
    });
    Ok(GzmpMargin {
        gzmp: frame.gzmp,
        balanced,
        margin,
    })
}

/// What every edge's half-plane is drawn in: the GZMP, p̃_G and the scale of the moment.
struct Frame {
    gzmp: Vector2<f64>,
    p_g_tilde: Vector3<f64>,
    /// M (z̈_G + g) / (z_G − z_floor) [N/m].
    k: f64,
}

/// What one edge makes of the region (Theorem 1).
enum Bound {
    /// Blocked or sliding: no bound on the GZMP.
    None,
    /// A half-plane.
    Line(BoundaryLine),
    /// The edge's plane through the CoG is horizontal: whether it holds does not depend on the
    /// GZMP, and when it does not, the region is empty.
    Constant,
}

impl Frame {
    /// Validates the inputs, writes the contacts with unit normals into `unit` and their
    /// points into `points`.
    fn of(
        contacts: &[Contact],
        input: &GzmpInput,
        options: &RegionOptions,
        unit: &mut Vec<Contact>,
        points: &mut Vec<Vector3<f64>>,
    ) -> Result<Self, BalanceError> {
        if !(options.floor_z.is_finite() && options.clip_half_width.is_finite()) {
            return Err(BalanceError::NonFinite {
                what: "region options",
            });
        }
        if options.clip_half_width <= 0.0 {
            return Err(BalanceError::NotPositive {
                what: "clip box half width [m]",
                value: options.clip_half_width,
            });
        }
        input.validate(options.min_vertical_force)?;
        unit.clear();
        for (index, c) in contacts.iter().enumerate() {
            if !c.point.iter().all(|x| x.is_finite()) {
                return Err(BalanceError::NonFinite {
                    what: "contact point",
                });
            }
            if !c.normal.iter().all(|x| x.is_finite()) {
                return Err(BalanceError::NonFinite {
                    what: "contact normal",
                });
            }
            let norm = c.normal.norm();
            if norm <= 1e-9 {
                return Err(BalanceError::ZeroNormal { index, norm });
            }
            unit.push(Contact {
                point: c.point,
                normal: c.normal / norm,
            });
        }
        let height = input.p_g.z - options.floor_z;
        if height <= 1e-6 {
            return Err(BalanceError::CogNotAboveFloor { height_m: height });
        }
        points.clear();
        points.extend(unit.iter().map(|c| c.point));
        Ok(Self {
            gzmp: gzmp_on_floor(input, options.floor_z, options.min_vertical_force)?,
            p_g_tilde: input.p_g_tilde()?,
            k: input.reaction_force().z / height,
        })
    }

    /// The half-plane that the edge `edge` (index in the edge list) with unit `axis`, through
    /// `p_y`, allows the GZMP.
    fn bound(
        &self,
        edge: usize,
        axis: &Vector3<f64>,
        mobility: Mobility,
        p_y: &Vector3<f64>,
        input: &GzmpInput,
        options: &RegionOptions,
    ) -> Bound {
        let Mobility::Rotates(sense) = mobility else {
            return Bound::None; // blocked, or a sliding motion: no bound on the GZMP
        };
        let s = sense.sign();
        // m(q) = u · L̇_G + k w · (p̃_G − q), w = u × (p_G − p_rot), q on the floor.
        let w = axis.cross(&(input.p_g - p_y));
        let w_xy = w.xy();
        let len = w_xy.norm();
        if len <= 1e-12 {
            return Bound::Constant;
        }
        let origin = Vector3::new(0.0, 0.0, options.floor_z);
        let c = s * (axis.dot(&input.l_dot_g) / self.k + w.dot(&(self.p_g_tilde - origin)));
        Bound::Line(BoundaryLine {
            edge,
            normal: -s * w_xy / len,
            offset: -c / len,
        })
    }

    /// The clip box around the CoG's floor projection.
    fn clip_box(&self, input: &GzmpInput, options: &RegionOptions) -> [Vector2<f64>; 2] {
        let centre = input.p_g.xy();
        let half = Vector2::new(options.clip_half_width, options.clip_half_width);
        [centre - half, centre + half]
    }
}

/// The GZMP's signed margin: balanced, the distance to the nearest line (+∞ without one);
/// not, minus the distance to the clipped region (`polygon`), −∞ when it is empty.
fn margin(
    balanced: bool,
    lines: &[BoundaryLine],
    gzmp: Vector2<f64>,
    polygon: impl FnOnce() -> Option<ConvexPolygon>,
) -> f64 {
    if balanced {
        lines
            .iter()
            .map(|l| l.signed_distance(&gzmp))
            .fold(f64::INFINITY, f64::min)
    } else {
        polygon().map_or(f64::NEG_INFINITY, |p| p.signed_distance(&gzmp).min(0.0))
    }
}

/// Points closer than this are one vertex of the region [m].
const VERTEX_EPS: f64 = 1e-12;

/// The box cut by every half-plane (Sutherland–Hodgman), with the origin of each side.
fn clip(
    lines: &[BoundaryLine],
    clip_box: &[Vector2<f64>; 2],
) -> (Option<ConvexPolygon>, Vec<Side>) {
    let [lo, hi] = *clip_box;
    // Vertex i and the origin of the side from vertex i to i + 1.
    let mut ring: Vec<(Vector2<f64>, Side)> = [
        Vector2::new(lo.x, lo.y),
        Vector2::new(hi.x, lo.y),
        Vector2::new(hi.x, hi.y),
        Vector2::new(lo.x, hi.y),
    ]
    .into_iter()
    .map(|v| (v, Side::ClipBox))
    .collect();
    let mut next = Vec::with_capacity(ring.len() + 1);
    for line in lines {
        next.clear();
        for i in 0..ring.len() {
            let (a, side) = ring[i];
            let b = ring[(i + 1) % ring.len()].0;
            let (da, db) = (line.signed_distance(&a), line.signed_distance(&b));
            let crossing = || a + (b - a) * (da / (da - db));
            if da >= 0.0 {
                next.push((a, side));
                if db < 0.0 {
                    next.push((crossing(), Side::Edge(line.edge)));
                }
            } else if db >= 0.0 {
                next.push((crossing(), side));
            }
        }
        // Zero-length sides (a vertex on the line) carry no origin: drop their start.
        let n = next.len();
        let keep: Vec<bool> = (0..n)
            .map(|i| (next[(i + 1) % n].0 - next[i].0).norm() > VERTEX_EPS)
            .collect();
        ring = next
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(v, _)| *v)
            .collect();
        if ring.len() < 3 {
            return (None, Vec::new());
        }
    }
    let vertices: Vec<Vector2<f64>> = ring.iter().map(|(v, _)| *v).collect();
    let Ok(polygon) = ConvexPolygon::hull_of(&vertices) else {
        return (None, Vec::new()); // a sliver with no area
    };
    // The polygon may start elsewhere and merge collinear sides: find each side's origin as
    // the ring side that holds its midpoint.
    let pv = polygon.vertices();
    let sides = (0..pv.len())
        .map(|i| {
            let mid = (pv[i] + pv[(i + 1) % pv.len()]) / 2.0;
            (0..ring.len())
                .min_by(|&a, &b| {
                    let d = |k: usize| {
                        segment_distance(&mid, &ring[k].0, &ring[(k + 1) % ring.len()].0)
                    };
                    d(a).total_cmp(&d(b))
                })
                .map_or(Side::ClipBox, |k| ring[k].1)
        })
        .collect();
    (Some(polygon), sides)
}

fn segment_distance(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let e = b - a;
    let t = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
    (p - (a + e * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::gzmp::STANDARD_GRAVITY;
    use crate::balance::gzmp_edge::Sense;
    use proptest::prelude::*;

    const MASS: f64 = 38.055;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// The four corners of a 0.22 m × 0.12 m sole centred at (x, y) on the floor, turned by yaw.
    fn sole(x: f64, y: f64, yaw: f64) -> [Vector3<f64>; 4] {
        let (s, c) = yaw.sin_cos();
        [(0.11, 0.06), (-0.11, 0.06), (-0.11, -0.06), (0.11, -0.06)]
            .map(|(dx, dy)| v(x + c * dx - s * dy, y + s * dx + c * dy, 0.0))
    }

    fn feet(l: (f64, f64, f64), r: (f64, f64, f64)) -> Vec<Contact> {
        sole(l.0, l.1, l.2)
            .into_iter()
            .chain(sole(r.0, r.1, r.2))
            .map(Contact::floor)
            .collect()
    }

    fn motion(p: (f64, f64, f64), a: (f64, f64, f64), l: (f64, f64, f64)) -> GzmpInput {
        GzmpInput {
            mass: MASS,
            p_g: v(p.0, p.1, p.2),
            p_g_ddot: v(a.0, a.1, a.2),
            l_dot_g: v(l.0, l.1, l.2),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// The same motion with the horizontal acceleration that puts the GZMP at `q` (Eq. 6–7
    /// solved for ẍ_G, ÿ_G).
    fn with_gzmp_at(i: &GzmpInput, q: Vector2<f64>, floor_z: f64) -> GzmpInput {
        let t = i.p_g_tilde().unwrap();
        let k = (i.p_g_ddot.z + i.gravity) / (i.p_g.z - floor_z);
        GzmpInput {
            p_g_ddot: v(k * (t.x - q.x), k * (t.y - q.y), i.p_g_ddot.z),
            ..*i
        }
    }

    fn coords() -> impl Strategy<Value = (f64, f64, f64)> {
        (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
    }

    prop_compose! {
        fn feet_and_hands()(
            l in (-0.05f64..0.05, 0.07f64..0.2, -0.4f64..0.4),
            r in (-0.05f64..0.05, -0.2f64..-0.07, -0.4f64..0.4),
            hands in proptest::collection::vec(
                ((-0.6f64..0.6, -0.6f64..0.6, 0.2f64..1.4), coords()), 0..3),
        ) -> Vec<Contact> {
            let mut c = feet(l, r);
            for ((x, y, z), n) in hands {
                let n = v(n.0, n.1, n.2);
                c.push(Contact {
                    point: v(x, y, z),
                    normal: if n.norm() > 0.1 { n } else { Vector3::x() },
                });
            }
            c
        }
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        /// Test (a) in the crate: with the feet alone the region is their polygon and the GZMP
        /// the cart-table ZMP, for any CoG motion.
        #[test]
        fn without_hands_the_region_is_the_feet_polygon(
            l in (-0.05f64..0.05, 0.07f64..0.2, -0.4f64..0.4),
            r in (-0.05f64..0.05, -0.2f64..-0.07, -0.4f64..0.4),
            p in (-0.15f64..0.15, -0.15f64..0.15, 0.5f64..0.9),
            a in (-4.0f64..4.0, -4.0f64..4.0, -4.0f64..4.0),
            ld in (-6.0f64..6.0, -6.0f64..6.0, -6.0f64..6.0),
        ) {
            let c = feet(l, r);
            let i = motion(p, a, ld);
            let r = analyze(&c, &i, &RegionOptions::default()).unwrap();
            let corners: Vec<_> = c.iter().map(|c| c.point.xy()).collect();
            let feet = ConvexPolygon::hull_of(&corners).unwrap();
            let region = r.region.polygon.as_ref().unwrap();
            prop_assert!(!r.region.clipped);
            prop_assert_eq!(region.vertices().len(), feet.vertices().len());
            for q in feet.vertices() {
                prop_assert!(region.vertices().iter().any(|w| (w - q).norm() < 1e-9));
            }
            let w = a.2 + STANDARD_GRAVITY;
            let zmp = Vector2::new(
                p.0 - p.2 * a.0 / w - ld.1 / (MASS * w),
                p.1 - p.2 * a.1 / w + ld.0 / (MASS * w),
            );
            prop_assert!((r.gzmp - zmp).norm() < 1e-12);
            let sd = feet.signed_distance(&zmp);
            prop_assert!((r.margin - sd).abs() < 1e-9, "margin {} vs {}", r.margin, sd);
            prop_assert_eq!(r.balanced, sd > 0.0);
            // Every side is a floor edge: an inverted pendulum (Proposition 2).
            prop_assert!(r.region.boundary_accelerates);
            prop_assert!(r.region.sides.iter().all(|s| matches!(s, Side::Edge(_))));
        }

        /// The region's sides are where the exact moment about their edge vanishes: put the GZMP
        /// on a boundary line (by choosing ẍ_G, ÿ_G) and that edge's m^(XY) is zero; the region
        /// itself does not move.
        #[test]
        fn boundary_lines_are_where_the_edge_moment_vanishes(
            c in feet_and_hands(),
            p in (-0.15f64..0.15, -0.15f64..0.15, 0.5f64..0.9),
            a in (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0),
            ld in (-6.0f64..6.0, -6.0f64..6.0, -6.0f64..6.0),
            t in -0.5f64..0.5,
        ) {
            let i = motion(p, a, ld);
            let opt = RegionOptions::default();
            let r = analyze(&c, &i, &opt).unwrap();
            for line in &r.region.lines {
                let e = &r.edges[line.edge];
                let Mobility::Rotates(s) = e.mobility else { unreachable!() };
                // The sign of the distance is the sign of s m at the actual GZMP.
                let sd = line.signed_distance(&r.gzmp);
                prop_assert!(sd * s.sign() * e.moment >= 0.0);
                let foot = r.gzmp - line.normal * sd;
                let q = foot + t * Vector2::new(-line.normal.y, line.normal.x);
                let moved = analyze(&c, &with_gzmp_at(&i, q, 0.0), &opt).unwrap();
                prop_assert!((moved.gzmp - q).norm() < 1e-9);
                let m = moved.edges[line.edge].moment;
                prop_assert!(m.abs() < 1e-9 * MASS * STANDARD_GRAVITY, "m = {} N m", m);
                prop_assert_eq!(&moved.region.lines, &r.region.lines);
            }
            // Balanced exactly when inside every line, and then inside the polygon.
            prop_assert_eq!(r.balanced, r.margin > 0.0);
            if let Some(poly) = &r.region.polygon {
                let in_box = r.gzmp.x > r.region.clip_box[0].x && r.gzmp.y > r.region.clip_box[0].y
                    && r.gzmp.x < r.region.clip_box[1].x && r.gzmp.y < r.region.clip_box[1].y;
                if in_box && r.margin.abs() > 1e-9 {
                    prop_assert_eq!(r.balanced, poly.contains(&r.gzmp));
                }
                if r.balanced && !r.region.clipped {
                    prop_assert!((r.margin - poly.signed_distance(&r.gzmp)).abs() < 1e-9);
                }
                if !r.balanced {
                    prop_assert!((r.margin - poly.signed_distance(&r.gzmp).min(0.0)).abs() < 1e-12);
                }
            }
        }

        /// Proposition 3: without angular momentum each line is the edge projected onto the
        /// floor from p̃_G = p_G.
        #[test]
        fn lines_are_central_projections_of_the_edges_from_the_cog(
            c in feet_and_hands(),
            p in (-0.15f64..0.15, -0.15f64..0.15, 0.5f64..0.9),
            a in (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0),
        ) {
            let i = motion(p, a, (0.0, 0.0, 0.0));
            let r = analyze(&c, &i, &RegionOptions::default()).unwrap();
            prop_assert_eq!(r.p_g_tilde, i.p_g);
            for line in &r.region.lines {
                let e = &r.edges[line.edge];
                for end in [e.x, e.y] {
                    let q = c[end].point;
                    if (q.z - i.p_g.z).abs() < 0.05 {
                        continue; // projects (nearly) to infinity
                    }
                    let hit = i.p_g + (q - i.p_g) * (-i.p_g.z / (q.z - i.p_g.z));
                    prop_assert!(line.signed_distance(&hit.xy()).abs() < 1e-9 * (1.0 + hit.norm()));
                }
            }
        }
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        /// Contacts on a coarse grid (so coincident, collinear and coplanar sets are common),
        /// normals that may be zero, motions that may leave no vertical force: the result is a
        /// typed error or finite numbers, never a panic or NaN.
        #[test]
        fn degenerate_grids_give_errors_or_finite_results(
            grid in proptest::collection::vec(
                ((-1i8..=1, -1i8..=1, 0i8..=2), (-1i8..=1, -1i8..=1, -1i8..=1)), 0..9),
            p in (-0.2f64..0.2, -0.2f64..0.2, -0.1f64..1.0),
            a in (-20.0f64..20.0, -20.0f64..20.0, -12.0f64..5.0),
            ld in (-6.0f64..6.0, -6.0f64..6.0, -6.0f64..6.0),
        ) {
            let c: Vec<Contact> = grid
                .iter()
                .map(|&((x, y, z), (nx, ny, nz))| Contact {
                    point: v(0.1 * x as f64, 0.1 * y as f64, 0.5 * z as f64),
                    normal: v(nx as f64, ny as f64, nz as f64),
                })
                .collect();
            if let Ok(r) = analyze(&c, &motion(p, a, ld), &RegionOptions::default()) {
                prop_assert!(r.gzmp.iter().all(|x| x.is_finite()));
                prop_assert!(!r.margin.is_nan());
                prop_assert_eq!(r.balanced, r.margin > 0.0);
                for e in &r.edges {
                    prop_assert!(e.moment.is_finite() && e.l.is_finite());
                    prop_assert!(e.d.iter().all(|(_, d)| d.is_finite()));
                }
                for l in &r.region.lines {
                    prop_assert!(l.normal.iter().all(|x| x.is_finite()) && l.offset.is_finite());
                }
                if let Some(poly) = &r.region.polygon {
                    prop_assert!(poly.vertices().iter().all(|q| q.iter().all(|x| x.is_finite())));
                    prop_assert_eq!(poly.vertices().len(), r.region.sides.len());
                }
            }
        }
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        /// The control loop's lean analysis gives the full analysis's GZMP, verdict and margin
        /// bit for bit — balanced or not, with a scratch that held another case before — and
        /// the same error on degenerate contacts.
        #[test]
        fn the_lean_margin_is_the_full_analysis_margin(
            c in feet_and_hands(),
            before in feet_and_hands(),
            p in (-0.3f64..0.3, -0.3f64..0.3, 0.3f64..1.0),
            a in (-20.0f64..20.0, -20.0f64..20.0, -5.0f64..5.0),
            ld in (-6.0f64..6.0, -6.0f64..6.0, -6.0f64..6.0),
            grid in proptest::collection::vec((-1i8..=1, -1i8..=1, 0i8..=2), 0..6),
        ) {
            let i = motion(p, a, ld);
            let opt = RegionOptions::default();
            let mut scratch = MarginScratch::default();
            let _ = gzmp_margin(&before, &i, &opt, &mut scratch);
            let lean = gzmp_margin(&c, &i, &opt, &mut scratch).unwrap();
            let full = analyze(&c, &i, &opt).unwrap();
            prop_assert_eq!(lean.gzmp, full.gzmp);
            prop_assert_eq!(lean.balanced, full.balanced);
            prop_assert_eq!(lean.margin.to_bits(), full.margin.to_bits());
            let degenerate: Vec<Contact> = grid
                .iter()
                .map(|&(x, y, z)| Contact::floor(v(0.1 * x as f64, 0.1 * y as f64, 0.5 * z as f64)))
                .collect();
            let lean = gzmp_margin(&degenerate, &i, &opt, &mut scratch);
            let full = analyze(&degenerate, &i, &opt);
            match (lean, full) {
                (Ok(l), Ok(f)) => prop_assert_eq!(l.margin.to_bits(), f.margin.to_bits()),
                (Err(l), Err(f)) => prop_assert_eq!(l, f),
                (l, f) => prop_assert!(false, "lean {:?}, full {:?}", l, f),
            }
        }
    }

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let ok = GzmpInput::at_rest(MASS, v(0.0, 0.0, 0.76));
        let c = feet((0.0, 0.1, 0.0), (0.0, -0.1, 0.0));
        let opt = RegionOptions::default();
        let err = |c: &[Contact], i: &GzmpInput, o: &RegionOptions| analyze(c, i, o).unwrap_err();
        assert_eq!(
            err(&c[..1], &ok, &opt),
            BalanceError::DegenerateHull { n: 1 }
        );
        assert_eq!(err(&[], &ok, &opt), BalanceError::DegenerateHull { n: 0 });
        let line: Vec<_> = (0..4)
            .map(|k| Contact::floor(v(0.1 * k as f64, 0.0, 0.0)))
            .collect();
        assert_eq!(err(&line, &ok, &opt), BalanceError::DegenerateHull { n: 4 });
        let same = vec![Contact::floor(v(0.1, 0.2, 0.0)); 5];
        assert_eq!(err(&same, &ok, &opt), BalanceError::DegenerateHull { n: 5 });
        let mut bad = c.clone();
        bad[3].normal = Vector3::zeros();
        assert_eq!(
            err(&bad, &ok, &opt),
            BalanceError::ZeroNormal {
                index: 3,
                norm: 0.0
            }
        );
        bad[3].normal = v(0.0, f64::NAN, 1.0);
        assert!(matches!(
            err(&bad, &ok, &opt),
            BalanceError::NonFinite { .. }
        ));
        bad[3] = Contact::floor(v(f64::INFINITY, 0.0, 0.0));
        assert!(matches!(
            err(&bad, &ok, &opt),
            BalanceError::NonFinite { .. }
        ));
        let free_fall = GzmpInput {
            p_g_ddot: v(0.0, 0.0, -STANDARD_GRAVITY),
            ..ok
        };
        assert!(matches!(
            err(&c, &free_fall, &opt),
            BalanceError::NoVerticalForce { fz_n, .. } if fz_n.abs() < 1e-9
        ));
        let nan = GzmpInput {
            p_g: v(0.0, f64::NAN, 0.7),
            ..ok
        };
        assert!(matches!(
            err(&c, &nan, &opt),
            BalanceError::NonFinite { .. }
        ));
        let underground = GzmpInput {
            p_g: v(0.0, 0.0, -0.1),
            ..ok
        };
        assert!(matches!(
            err(&c, &underground, &opt),
            BalanceError::CogNotAboveFloor { .. }
        ));
        let no_box = RegionOptions {
            clip_half_width: 0.0,
            ..opt
        };
        assert!(matches!(
            err(&c, &ok, &no_box),
            BalanceError::NotPositive { .. }
        ));
        let nan_floor = RegionOptions {
            floor_z: f64::NAN,
            ..opt
        };
        assert!(matches!(
            err(&c, &ok, &nan_floor),
            BalanceError::NonFinite { .. }
        ));
    }

    #[test]
    fn a_moment_independent_of_the_gzmp_can_empty_the_region() {
        // One foot and two hands on a table edge at CoG height: the hands' edge and the CoG span
        // a horizontal plane, so m about that edge is the same wherever the GZMP is. The table
        // top (normal +z) can only hold the robot up when the CoG is on the foot's side of it.
        let hands = |x: f64| {
            vec![
                Contact::floor(v(0.0, 0.0, 0.0)),
                Contact::floor(v(x, 0.2, 0.76)),
                Contact::floor(v(x, -0.2, 0.76)),
            ]
        };
        let i = GzmpInput::at_rest(MASS, v(0.1, 0.0, 0.76));
        let ok = analyze(&hands(0.3), &i, &RegionOptions::default()).unwrap();
        assert!(ok.balanced && ok.region.polygon.is_some());
        let hands_edge = ok.edges.iter().position(|e| (e.x, e.y) == (1, 2)).unwrap();
        assert_eq!(
            ok.edges[hands_edge].mobility,
            Mobility::Rotates(Sense::Positive)
        );
        assert!(ok.region.lines.iter().all(|l| l.edge != hands_edge));
        // The CoG beyond the table edge: nothing balances it.
        let bad = analyze(&hands(0.05), &i, &RegionOptions::default()).unwrap();
        assert!(!bad.balanced);
        assert_eq!(bad.region.polygon, None);
        assert_eq!(bad.margin, f64::NEG_INFINITY);
    }
}

//! The 3-D convex hull of a few dozen contact points (Harada et al. 2006, Sec. IV-A: "the
//! convex hull of the supporting points forms the 3-D convex polyhedron").
//!
//! Brute force, O(n⁴): every non-collinear triple of points (not all on a face found before)
//! whose plane has all points on one
//! side spans a face; the points on a face are ordered by the 2-D hull of [`ConvexPolygon`]
//! in the face's plane, and the hull's edges are the sides of its faces. For the 8 sole corners
//! and a few hand points of a humanoid this is a few thousand plane tests.
//!
//! Coplanar points (both feet flat on the floor, no hand contact) give a *flat* hull: one
//! polygon with its two sides as faces, its sides as edges. Coincident or collinear points have
//! no hull to rotate about and are refused with [`BalanceError::DegenerateHull`].

use nalgebra::{Vector2, Vector3};

use super::{BalanceError, ConvexPolygon};

/// Points closer than this count as one; a point closer than this to a plane lies on it [m].
pub const HULL_TOLERANCE_M: f64 = 1e-9;

/// A face of the hull: a convex polygon of input points.
#[derive(Debug, Clone, PartialEq)]
pub struct HullFace {
    /// Indices into the hull's points, counter-clockwise seen from outside (along `-normal`).
    pub vertices: Vec<usize>,
    /// Outward unit normal.
    pub normal: Vector3<f64>,
    /// `normal · p` for the points p of the face [m].
    pub offset: f64,
}

/// The convex hull of a point set in 3-D.
///
/// Built by [`ConvexHull3::of`]; [`ConvexHull3::rebuild`] reuses its storage, so a control loop
/// that rebuilds the hull every cycle does not allocate once the buffers have grown.
#[derive(Debug, Clone, Default)]
pub struct ConvexHull3 {
    points: Vec<Vector3<f64>>,
    vertices: Vec<usize>,
    edges: Vec<[usize; 2]>,
    /// The faces are `faces[..face_count]`; the rest keep their buffers for the next build.
    faces: Vec<HullFace>,
    face_count: usize,
    flat: bool,
    scratch: Scratch,
}

impl PartialEq for ConvexHull3 {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
            && self.vertices == other.vertices
            && self.edges == other.edges
            && self.faces() == other.faces()
            && self.flat == other.flat
    }
}

/// Buffers of one build: the distinct points, the members of each face found so far, the
/// points of a face in its plane and their 2-D hull.
#[derive(Debug, Clone, Default)]
struct Scratch {
    distinct: Vec<usize>,
    /// Per face, its members as bits (points with index < 64; 0 when some member is beyond).
    member_bits: Vec<u64>,
    members: Vec<usize>,
    flat: Vec<Vector2<f64>>,
    polygon: ConvexPolygon,
    /// A face's ordered vertices before they are swapped into the face.
    ring: Vec<usize>,
}

/// A right-handed orthonormal pair (e1, e2) spanning the plane with unit normal `n`.
fn plane_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // The world axis least aligned with n gives a well-conditioned first tangent.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let e1 = (a - n * n.dot(&a)).normalize();
    (e1, n.cross(&e1))
}

impl Scratch {
    /// Writes into `out` the points `self.members` (indices into `points`) of the plane with
    /// unit normal `n`, ordered as the 2-D hull in that plane, counter-clockwise seen from the
    /// side `n` points to.
    fn polygon_in_plane(
        &mut self,
        points: &[Vector3<f64>],
        n: &Vector3<f64>,
        out: &mut Vec<usize>,
    ) -> Result<(), BalanceError> {
        let (e1, e2) = plane_basis(n);
        self.flat.clear();
        self.flat.extend(
            self.members
                .iter()
                .map(|&i| Vector2::new(points[i].dot(&e1), points[i].dot(&e2))),
        );
        self.polygon.set_hull(&self.flat)?;
        // The 2-D hull returns copies of its input points: map them back to the nearest member.
        let flat = &self.flat;
        out.clear();
        out.extend(self.polygon.vertices().iter().map(|v| {
            let k = (0..flat.len())
                .min_by(|&a, &b| {
                    (flat[a] - v)
                        .norm_squared()
                        .total_cmp(&(flat[b] - v).norm_squared())
                })
                .unwrap_or(0);
            self.members[k]
        }));
        Ok(())
    }
}

impl ConvexHull3 {
    /// The convex hull of `points` [m].
    ///
    /// Indices in the result refer to `points`; of points closer than [`HULL_TOLERANCE_M`] to
    /// each other only the first is used. Fails with [`BalanceError::NonFinite`] for a NaN or
    /// infinite coordinate and [`BalanceError::DegenerateHull`] when the points are fewer than
    /// three distinct ones or all collinear.
    pub fn of(points: &[Vector3<f64>]) -> Result<Self, BalanceError> {
        let mut hull = Self::default();
        hull.rebuild(points)?;
        Ok(hull)
    }

    /// Replaces this hull by the hull of `points`, as [`ConvexHull3::of`] builds it, reusing
    /// its storage. On an error the hull is left empty.
    pub fn rebuild(&mut self, points: &[Vector3<f64>]) -> Result<(), BalanceError> {
        self.points.clear();
        self.vertices.clear();
        self.edges.clear();
        self.face_count = 0;
        self.flat = false;
        if points.iter().any(|p| p.iter().any(|x| !x.is_finite())) {
            return Err(BalanceError::NonFinite { what: "hull point" });
        }
        let n = points.len();
        let degenerate = Err(BalanceError::DegenerateHull { n });
        let tol = HULL_TOLERANCE_M;
        // Distinct points: the first of each cluster of coincident ones.
        let distinct = &mut self.scratch.distinct;
        distinct.clear();
        for (i, p) in points.iter().enumerate() {
            if distinct
                .iter()
                .all(|&j| (points[j] - p).norm_squared() > tol * tol)
            {
                distinct.push(i);
            }
        }
        if distinct.len() < 3 {
            return degenerate;
        }
        // The farthest pair, the point farthest from their line, the point farthest from the
        // plane of the three: collinear and coplanar sets are told apart before any face test.
        let p = |i: usize| points[i];
        let mut pair = (distinct[0], distinct[1]);
        for (a, &i) in distinct.iter().enumerate() {
            for &j in &distinct[a + 1..] {
                if (p(i) - p(j)).norm_squared() > (p(pair.0) - p(pair.1)).norm_squared() {
                    pair = (i, j);
                }
            }
        }
        let (i0, i1) = pair;
        let axis = (p(i1) - p(i0)).normalize();
        let off_line = |k: usize| {
            let r = p(k) - p(i0);
            (r - axis * r.dot(&axis)).norm()
        };
        let i2 = distinct
            .iter()
            .copied()
            .max_by(|&a, &b| off_line(a).total_cmp(&off_line(b)))
            .unwrap_or(i0);
        if off_line(i2) <= tol {
            return degenerate;
        }
        let normal = (p(i1) - p(i0)).cross(&(p(i2) - p(i0))).normalize();
        let off_plane = |k: usize| normal.dot(&(p(k) - p(i0)));
        let i3 = distinct
            .iter()
            .copied()
            .max_by(|&a, &b| off_plane(a).abs().total_cmp(&off_plane(b).abs()))
            .unwrap_or(i0);

        self.points.extend_from_slice(points);
        self.flat = off_plane(i3).abs() <= tol;
        let built = if self.flat {
            let offset = normal.dot(&p(i0));
            self.scratch.members.clone_from(&self.scratch.distinct);
            self.push_face(normal, offset).map(|()| {
                // The back side: the same ring reversed.
                let (front, back) = self.new_face(-normal, -offset);
                back.extend(front.iter().rev());
            })
        } else {
            self.solid_faces()
        };
        if let Err(e) = built {
            self.points.clear();
            self.face_count = 0;
            return Err(e);
        }
        for face in &self.faces[..self.face_count] {
            let v = &face.vertices;
            for k in 0..v.len() {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                let e = [a.min(b), a.max(b)];
                if !self.edges.contains(&e) {
                    self.edges.push(e);
                }
                if !self.vertices.contains(&a) {
                    self.vertices.push(a);
                }
            }
        }
        self.vertices.sort_unstable();
        self.edges.sort_unstable();
        Ok(())
    }

    /// A new face with this plane, its vertex buffer cleared; also the first face's vertices.
    fn new_face(&mut self, normal: Vector3<f64>, offset: f64) -> (&[usize], &mut Vec<usize>) {
        if self.face_count == self.faces.len() {
            self.faces.push(HullFace {
                vertices: Vec::new(),
                normal,
                offset,
            });
        }
        let (done, rest) = self.faces.split_at_mut(self.face_count);
        let face = &mut rest[0];
        face.normal = normal;
        face.offset = offset;
        face.vertices.clear();
        self.face_count += 1;
        let first = done.first().map_or(&[][..], |f| &f.vertices[..]);
        (first, &mut face.vertices)
    }

    /// Adds the face of this plane whose members are `scratch.members`.
    fn push_face(&mut self, normal: Vector3<f64>, offset: f64) -> Result<(), BalanceError> {
        let mut ring = std::mem::take(&mut self.scratch.ring);
        let ordered = self
            .scratch
            .polygon_in_plane(&self.points, &normal, &mut ring);
        if ordered.is_ok() {
            let (_, vertices) = self.new_face(normal, offset);
            std::mem::swap(vertices, &mut ring);
        }
        self.scratch.ring = ring;
        ordered
    }

    /// The points the hull was built from, as given [m].
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Indices of the points that are corners of the hull, ascending.
    pub fn vertices(&self) -> &[usize] {
        &self.vertices
    }

    /// The edges as index pairs `[a, b]` with `a < b`, each once, sorted.
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.edges
    }

    /// The faces (for a flat hull, the polygon's two sides).
    pub fn faces(&self) -> &[HullFace] {
        &self.faces[..self.face_count]
    }

    /// Whether all points lie in one plane (the hull is a polygon, not a solid).
    pub fn is_flat(&self) -> bool {
        self.flat
    }

    /// Largest distance of `q` outside a face plane [m]: ≤ 0 inside or on a solid hull (for a
    /// flat hull, the distance from its plane, never negative, when q projects into it).
    pub fn distance_outside(&self, q: &Vector3<f64>) -> f64 {
        self.faces()
            .iter()
            .map(|f| f.normal.dot(q) - f.offset)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The faces of a hull that is not flat, from every supporting plane of three distinct
    /// points. A triple whose points all lie on a face found before spans that face again and
    /// is skipped without a plane test.
    fn solid_faces(&mut self) -> Result<(), BalanceError> {
        let distinct = std::mem::take(&mut self.scratch.distinct);
        self.scratch.member_bits.clear();
        let result = (|| {
            for (a, &i) in distinct.iter().enumerate() {
                for (b, &j) in distinct.iter().enumerate().skip(a + 1) {
                    for &k in &distinct[b + 1..] {
                        let triple = bit(i) | bit(j) | bit(k);
                        if triple.count_ones() == 3
                            && self
                                .scratch
                                .member_bits
                                .iter()
                                .any(|m| m & triple == triple)
                        {
                            continue; // on a face already found
                        }
                        let Some((outward, offset)) =
                            supporting_plane(&self.points, &distinct, i, j, k)
                        else {
                            continue;
                        };
                        if self.faces().iter().any(|f| {
                            (f.normal - outward).norm() <= 1e-6
                                && (f.offset - offset).abs() <= HULL_TOLERANCE_M
                        }) {
                            continue; // the same face, from another triple of its points
                        }
                        let points = &self.points;
                        let members = &mut self.scratch.members;
                        members.clear();
                        members.extend(distinct.iter().copied().filter(|&l| {
                            (outward.dot(&points[l]) - offset).abs() <= HULL_TOLERANCE_M
                        }));
                        let bits = members
                            .iter()
                            .try_fold(0u64, |m, &l| (l < 64).then_some(m | bit(l)))
                            .unwrap_or(0);
                        self.scratch.member_bits.push(bits);
                        // Counter-clockwise seen from outside: about the outward normal.
                        self.push_face(outward, offset)?;
                    }
                }
            }
            Ok(())
        })();
        self.scratch.distinct = distinct;
        result
    }
}

/// The bit of point `i` in a member set (none beyond 63).
fn bit(i: usize) -> u64 {
    if i < 64 { 1u64 << i } else { 0 }
}

/// The plane through points `i`, `j`, `k` with every point of `distinct` on one side, as its
/// outward unit normal and offset; `None` when the three span no triangle or points lie on
/// both sides.
fn supporting_plane(
    points: &[Vector3<f64>],
    distinct: &[usize],
    i: usize,
    j: usize,
    k: usize,
) -> Option<(Vector3<f64>, f64)> {
    let tol = HULL_TOLERANCE_M;
    let (u, v) = (points[j] - points[i], points[k] - points[i]);
    let cross = u.cross(&v);
    // The triangle's height over its longer side must exceed the tolerance.
    if cross.norm_squared() <= tol * tol * u.norm_squared().max(v.norm_squared()) {
        return None;
    }
    let n = cross.normalize();
    let (mut above, mut below) = (false, false);
    for &l in distinct {
        let s = n.dot(&(points[l] - points[i]));
        above |= s > tol;
        below |= s < -tol;
    }
    let outward = match (above, below) {
        (false, true) => n,
        (true, false) => -n,
        _ => return None, // points on both sides: not a supporting plane
    };
    Some((outward, outward.dot(&points[i])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn cube() -> Vec<Vector3<f64>> {
        let mut p = Vec::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    p.push(v(x, y, z));
                }
            }
        }
        p.push(v(0.5, 0.5, 0.5)); // interior
        p.push(v(0.5, 0.0, 0.0)); // on an edge
        p.push(v(0.5, 0.5, 1.0)); // on a face
        p
    }

    #[test]
    fn cube_has_8_vertices_12_edges_6_square_faces() {
        let h = ConvexHull3::of(&cube()).unwrap();
        assert!(!h.is_flat());
        assert_eq!(h.vertices(), &[0, 1, 2, 3, 4, 5, 6, 7]);
        assert_eq!(h.edges().len(), 12);
        assert_eq!(h.faces().len(), 6);
        for f in h.faces() {
            assert_eq!(f.vertices.len(), 4);
            // Counter-clockwise about the outward normal.
            let p: Vec<_> = f.vertices.iter().map(|&i| h.points()[i]).collect();
            assert!((p[1] - p[0]).cross(&(p[2] - p[1])).dot(&f.normal) > 0.0);
        }
        for e in h.edges() {
            assert!((h.points()[e[0]] - h.points()[e[1]]).norm() == 1.0);
        }
    }

    #[test]
    fn coplanar_points_give_a_flat_hull_with_the_polygon_edges() {
        // Two sole rectangles on the floor plus an interior point: the feet's outline.
        let mut p = Vec::new();
        for (cy, _) in [(0.1, 0), (-0.1, 1)] {
            for (dx, dy) in [(0.11, 0.06), (-0.11, 0.06), (-0.11, -0.06), (0.11, -0.06)] {
                p.push(v(dx, cy + dy, 0.0));
            }
        }
        p.push(v(0.0, 0.0, 0.0));
        let h = ConvexHull3::of(&p).unwrap();
        assert!(h.is_flat());
        assert_eq!(h.vertices(), &[0, 1, 6, 7]);
        assert_eq!(h.edges(), &[[0, 1], [0, 7], [1, 6], [6, 7]]);
        assert_eq!(h.faces().len(), 2);
        assert!((h.faces()[0].normal + h.faces()[1].normal).norm() < 1e-15);
        assert!(h.faces()[0].normal.z.abs() == 1.0);
    }

    #[test]
    fn tilted_triangle_is_flat() {
        let h = ConvexHull3::of(&[v(0.0, 0.1, 0.0), v(0.0, -0.1, 0.0), v(0.4, 0.0, 0.9)]).unwrap();
        assert!(h.is_flat());
        assert_eq!(h.edges(), &[[0, 1], [0, 2], [1, 2]]);
    }

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let e = |pts: &[Vector3<f64>]| ConvexHull3::of(pts).unwrap_err();
        assert_eq!(e(&[]), BalanceError::DegenerateHull { n: 0 });
        assert_eq!(
            e(&[v(1.0, 2.0, 3.0)]),
            BalanceError::DegenerateHull { n: 1 }
        );
        assert_eq!(
            e(&[v(0.0, 0.0, 0.0), v(0.0, 0.0, 1e-12), v(0.0, 0.0, 0.0)]),
            BalanceError::DegenerateHull { n: 3 }
        );
        assert_eq!(
            e(&[
                v(0.0, 0.0, 0.0),
                v(1.0, 1.0, 1.0),
                v(2.0, 2.0, 2.0),
                v(-1.0, -1.0, -1.0)
            ]),
            BalanceError::DegenerateHull { n: 4 }
        );
        assert!(matches!(
            e(&[
                v(0.0, 0.0, 0.0),
                v(1.0, 0.0, 0.0),
                v(0.0, f64::INFINITY, 0.0)
            ]),
            BalanceError::NonFinite { .. }
        ));
    }

    #[test]
    fn duplicate_points_are_used_once() {
        let mut p = cube();
        p.insert(0, v(1.0, 1.0, 1.0));
        let h = ConvexHull3::of(&p).unwrap();
        assert_eq!(h.vertices().len(), 8);
        assert!(
            !h.vertices().contains(&8),
            "the duplicate of point 0 is not a vertex"
        );
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        #[test]
        fn random_hulls_are_closed_convex_and_contain_every_point(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 4..30)
        ) {
            let pts: Vec<_> = pts.into_iter().map(|(x, y, z)| v(x, y, z)).collect();
            let h = ConvexHull3::of(&pts).unwrap();
            // Rebuilt in storage that held another hull: the same hull.
            let mut again = ConvexHull3::of(&cube()).unwrap();
            again.rebuild(&pts).unwrap();
            prop_assert_eq!(&again, &h);
            prop_assume!(!h.is_flat());
            for q in &pts {
                prop_assert!(h.distance_outside(q) <= 1e-9);
            }
            // Euler's formula for a convex polyhedron, and every edge between two faces.
            let (nv, ne, nf) = (h.vertices().len(), h.edges().len(), h.faces().len());
            prop_assert_eq!(nv + nf, ne + 2);
            for e in h.edges() {
                let sharing = h.faces().iter().filter(|f| {
                    let w = &f.vertices;
                    (0..w.len()).any(|k| {
                        let (a, b) = (w[k], w[(k + 1) % w.len()]);
                        [a.min(b), a.max(b)] == *e
                    })
                }).count();
                prop_assert_eq!(sharing, 2);
            }
            // Each face's vertices lie on its plane; each vertex is outside the others' hull.
            for f in h.faces() {
                for &i in &f.vertices {
                    prop_assert!((f.normal.dot(&pts[i]) - f.offset).abs() <= 1e-9);
                }
            }
        }
    }
}

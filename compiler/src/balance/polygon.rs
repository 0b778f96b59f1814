//! Convex support polygons on the floor and the signed distance of a point to their boundary.

use nalgebra::Vector2;

use super::BalanceError;

/// A convex polygon in the floor plane, vertices counter-clockwise, in metres.
///
/// Built from any point set by [`ConvexPolygon::hull_of`]; [`ConvexPolygon::set_hull`] reuses
/// the vertex buffer, so a control loop that rebuilds the polygon every cycle does not allocate.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConvexPolygon {
    vertices: Vec<Vector2<f64>>,
}

/// Points closer than this to each other or to a line count as the same [m].
const EPS: f64 = 1e-12;

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

impl ConvexPolygon {
    /// The convex hull of `points` (Andrew's monotone chain).
    pub fn hull_of(points: &[Vector2<f64>]) -> Result<Self, BalanceError> {
        let mut polygon = Self::default();
        polygon.set_hull(points)?;
        Ok(polygon)
    }

    /// Replaces this polygon by the convex hull of `points`, reusing its storage.
    ///
    /// Sorting happens in place on a copy held in the vertex buffer, so no allocation happens
    /// once the buffer has grown to `2 * points.len()`.
    pub fn set_hull(&mut self, points: &[Vector2<f64>]) -> Result<(), BalanceError> {
        if points.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
            return Err(BalanceError::NonFinite {
                what: "support point",
            });
        }
        let n = points.len();
        let v = &mut self.vertices;
        v.clear();
        v.extend_from_slice(points);
        v.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        v.dedup_by(|a, b| (*a - *b).norm() <= EPS);
        let m = v.len();
        if m < 3 {
            v.clear();
            return Err(BalanceError::DegeneratePolygon { n });
        }
        // The hull is written after the sorted points (indices m..), then moved to the front.
        for i in 0..m {
            let p = v[i];
            while v.len() >= m + 2 && cross(&v[v.len() - 2], &v[v.len() - 1], &p) <= EPS {
                v.pop();
            }
            v.push(p);
        }
        let lower_end = v.len() + 1;
        for i in (0..m - 1).rev() {
            let p = v[i];
            while v.len() >= lower_end && cross(&v[v.len() - 2], &v[v.len() - 1], &p) <= EPS {
                v.pop();
            }
            v.push(p);
        }
        v.pop(); // the last point repeats the first
        v.drain(..m);
        if v.len() < 3 {
            v.clear();
            return Err(BalanceError::DegeneratePolygon { n });
        }
        Ok(())
    }

    /// The vertices, counter-clockwise [m].
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// Signed distance from `p` to the boundary [m]: positive inside, negative outside.
    ///
    /// Inside, this is the distance to the nearest edge (the ZMP *margin*); outside, minus the
    /// distance to the nearest point of the polygon.
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        let v = &self.vertices;
        let n = v.len();
        let mut inside = n >= 3;
        let mut nearest = f64::INFINITY;
        for i in 0..n {
            let a = v[i];
            let b = v[(i + 1) % n];
            let edge = b - a;
            let len = edge.norm();
            // Counter-clockwise: the inside is on the left of each edge.
            if edge.x * (p.y - a.y) - edge.y * (p.x - a.x) < 0.0 {
                inside = false;
            }
            let t = ((p - a).dot(&edge) / (len * len)).clamp(0.0, 1.0);
            nearest = nearest.min((p - (a + edge * t)).norm());
        }
        if inside { nearest } else { -nearest }
    }

    /// Where the horizontal line at `y` crosses the polygon: (x_min, x_max) [m], or `None` when
    /// it misses.
    pub fn x_extent_at(&self, y: f64) -> Option<(f64, f64)> {
        let v = &self.vertices;
        let n = v.len();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let (a, b) = (v[i], v[(i + 1) % n]);
            if (a.y - y) * (b.y - y) <= 0.0 {
                let x = if (b.y - a.y).abs() < EPS {
                    lo = lo.min(a.x.min(b.x));
                    hi = hi.max(a.x.max(b.x));
                    continue;
                } else {
                    a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x)
                };
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        self.signed_distance(p) >= 0.0
    }

    /// Area [m²].
    pub fn area(&self) -> f64 {
        let v = &self.vertices;
        let n = v.len();
        (0..n)
            .map(|i| v[i].x * v[(i + 1) % n].y - v[(i + 1) % n].x * v[i].y)
            .sum::<f64>()
            / 2.0
    }

    /// The vertex centroid [m].
    pub fn centroid(&self) -> Vector2<f64> {
        let n = self.vertices.len().max(1) as f64;
        self.vertices.iter().sum::<Vector2<f64>>() / n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    fn square() -> ConvexPolygon {
        ConvexPolygon::hull_of(&[
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.5, 0.5),
        ])
        .unwrap()
    }

    #[test]
    fn hull_drops_interior_and_collinear_points() {
        let p = ConvexPolygon::hull_of(&[
            v(0.0, 0.0),
            v(0.5, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.3, 0.6),
            v(1.0, 1.0),
        ])
        .unwrap();
        assert_eq!(p.vertices().len(), 4);
        assert!((p.area() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn signed_distance_inside_outside_and_corner() {
        let p = square();
        assert!((p.signed_distance(&v(0.5, 0.5)) - 0.5).abs() < 1e-15);
        assert!((p.signed_distance(&v(0.9, 0.5)) - 0.1).abs() < 1e-12);
        assert!((p.signed_distance(&v(1.5, 0.5)) + 0.5).abs() < 1e-12);
        // Outside a corner, the distance is to the corner.
        assert!((p.signed_distance(&v(2.0, 2.0)) + 2f64.sqrt()).abs() < 1e-12);
        assert!(p.contains(&v(1.0, 0.5)));
    }

    #[test]
    fn x_extent_of_a_square() {
        let p = square();
        assert_eq!(p.x_extent_at(0.5), Some((0.0, 1.0)));
        assert_eq!(p.x_extent_at(1.0), Some((0.0, 1.0)));
        assert_eq!(p.x_extent_at(1.5), None);
    }

    #[test]
    fn degenerate_and_non_finite_inputs_are_errors() {
        assert_eq!(
            ConvexPolygon::hull_of(&[v(0.0, 0.0), v(1.0, 1.0), v(2.0, 2.0)]),
            Err(BalanceError::DegeneratePolygon { n: 3 })
        );
        assert_eq!(
            ConvexPolygon::hull_of(&[v(0.0, 0.0), v(0.0, 0.0)]),
            Err(BalanceError::DegeneratePolygon { n: 2 })
        );
        assert!(matches!(
            ConvexPolygon::hull_of(&[v(0.0, 0.0), v(1.0, 0.0), v(f64::NAN, 1.0)]),
            Err(BalanceError::NonFinite { .. })
        ));
    }

    #[test]
    fn set_hull_reuses_storage() {
        let mut p = square();
        let pts = [v(0.0, 0.0), v(2.0, 0.0), v(0.0, 2.0)];
        p.set_hull(&pts).unwrap();
        let cap = p.vertices.capacity();
        for _ in 0..10 {
            p.set_hull(&pts).unwrap();
        }
        assert_eq!(p.vertices.capacity(), cap);
        assert!((p.area() - 2.0).abs() < 1e-15);
    }

    proptest! {
        // A fixed seed: the same cases on every run and in CI (failures reproduce).
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]
        #[test]
        fn hull_contains_every_point_and_is_convex(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..40)
        ) {
            let pts: Vec<_> = pts.into_iter().map(|(x, y)| v(x, y)).collect();
            if let Ok(hull) = ConvexPolygon::hull_of(&pts) {
                for p in &pts {
                    prop_assert!(hull.signed_distance(p) >= -1e-9);
                }
                let h = hull.vertices();
                for i in 0..h.len() {
                    let c = cross(&h[i], &h[(i + 1) % h.len()], &h[(i + 2) % h.len()]);
                    prop_assert!(c > 0.0, "not strictly convex and counter-clockwise");
                }
                prop_assert!(hull.area() > 0.0);
            }
        }
    }
}

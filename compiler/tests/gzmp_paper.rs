//! Test (b) of the GZMP analysis: the numerical examples of Harada et al. 2006, Sec. V
//! (Figs. 6–8), as properties. The paper gives no numbers for its hulls ("the numerical values
//! of Fig. 6(c) do not always correspond to those of Fig. 6(a) and (b)"), so the contacts here
//! are HRP-4-sized and each test checks what the paper concludes from its example.

use nalgebra::{Vector2, Vector3};
use wbc_compiler::balance::{
    Contact, GzmpAnalysis, GzmpInput, Mobility, RegionOptions, STANDARD_GRAVITY, Side, analyze,
};

const MASS: f64 = 38.055; // HRP-4 [kg]

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// Two 0.22 m × 0.12 m soles side by side, centres at y = ±0.09 m: the feet span
/// x ∈ [−0.11, 0.11], y ∈ [−0.15, 0.15].
fn feet() -> Vec<Contact> {
    let mut c = Vec::new();
    for cy in [0.09, -0.09] {
        for (dx, dy) in [(0.11, 0.06), (-0.11, 0.06), (-0.11, -0.06), (0.11, -0.06)] {
            c.push(Contact::floor(v(dx, cy + dy, 0.0)));
        }
    }
    c
}

fn run(contacts: &[Contact], input: &GzmpInput) -> GzmpAnalysis {
    analyze(contacts, input, &RegionOptions::default()).unwrap()
}

/// The motion with the CoG at `p_g` and the horizontal acceleration that puts the GZMP at `q`
/// (Eqs. 6–7 with L̇_G = 0, z̈_G = 0 solved for ẍ_G, ÿ_G).
fn gzmp_at(p_g: Vector3<f64>, q: Vector2<f64>) -> GzmpInput {
    let k = STANDARD_GRAVITY / p_g.z;
    GzmpInput {
        p_g_ddot: v(k * (p_g.x - q.x), k * (p_g.y - q.y), 0.0),
        ..GzmpInput::at_rest(MASS, p_g)
    }
}

fn extent(r: &GzmpAnalysis, axis: usize) -> (f64, f64) {
    let p = r.region.polygon.as_ref().expect("a region");
    p.vertices()
        .iter()
        .map(|q| q[axis])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// The edge of the hull between the two contacts that satisfy `at`.
fn edge_where(r: &GzmpAnalysis, c: &[Contact], at: impl Fn(&Vector3<f64>) -> bool) -> usize {
    r.edges
        .iter()
        .position(|e| at(&c[e.x].point) && at(&c[e.y].point))
        .expect("such an edge")
}

/// Fig. 6: the left hand touches an object beside the robot, on the object's right face
/// (example 1, the object on the hand's left: normal −y) or its left face (example 2, the
/// object on the hand's right: normal +y). Same hull, p̈_G = [1.2 1.2 0]ᵀ m/s², L̇_G = 0.
#[test]
fn fig6_an_object_on_the_left_extends_the_region_left_on_the_right_right() {
    let p_g = v(0.0, 0.05, 0.7);
    let input = GzmpInput {
        p_g_ddot: v(1.2, 1.2, 0.0),
        ..GzmpInput::at_rest(MASS, p_g)
    };
    let with_hand = |normal: Vector3<f64>| {
        let mut c = feet();
        c.push(Contact {
            point: v(0.15, 0.45, 0.9),
            normal,
        });
        c
    };
    let (left, right) = (with_hand(-Vector3::y()), with_hand(Vector3::y()));
    let (rl, rr, rf) = (
        run(&left, &input),
        run(&right, &input),
        run(&feet(), &input),
    );

    // The hulls are the same; which edges the hull might rotate about is not (Prop. 1): the
    // left side of the feet is blocked by an object on the left, the right side by one on the
    // right.
    assert_eq!(rl.hull.edges(), rr.hull.edges());
    let left_side = edge_where(&rl, &left, |p| p.z == 0.0 && p.y > 0.149);
    let right_side = edge_where(&rl, &left, |p| p.z == 0.0 && p.y < -0.149);
    assert_eq!(rl.edges[left_side].mobility, Mobility::Blocked);
    assert!(rl.edges[right_side].may_rotate());
    assert!(rr.edges[left_side].may_rotate());
    assert_eq!(rr.edges[right_side].mobility, Mobility::Blocked);

    // The region reaches well to the left in example 1, to the right in example 2; the other
    // side stays at the feet's edge.
    let (lo, hi) = extent(&rf, 1);
    assert!((lo + 0.15).abs() < 1e-9 && (hi - 0.15).abs() < 1e-9);
    let (lo, hi) = extent(&rl, 1);
    assert!(
        hi > 0.15 + 0.3 && (lo + 0.15).abs() < 1e-9,
        "example 1: y in [{lo}, {hi}]"
    );
    let (lo, hi) = extent(&rr, 1);
    assert!(
        lo < -0.15 - 0.2 && (hi - 0.15).abs() < 1e-9,
        "example 2: y in [{lo}, {hi}]"
    );

    // The GZMP itself depends on the motion only: Eqs. (6)–(7).
    let expected = Vector2::new(
        -0.7 * 1.2 / STANDARD_GRAVITY,
        0.05 - 0.7 * 1.2 / STANDARD_GRAVITY,
    );
    for r in [&rl, &rr, &rf] {
        assert!((r.gzmp - expected).norm() < 1e-12 && r.balanced);
    }

    // A GZMP 0.15 m left of the feet is held in example 1 only, one 0.15 m right of them in
    // example 2 only.
    let out_left = gzmp_at(p_g, Vector2::new(0.05, 0.3));
    let out_right = gzmp_at(p_g, Vector2::new(-0.05, -0.3));
    assert!(run(&left, &out_left).balanced);
    assert!(!run(&right, &out_left).balanced && !run(&feet(), &out_left).balanced);
    assert!(run(&right, &out_right).balanced);
    assert!(!run(&left, &out_right).balanced && !run(&feet(), &out_right).balanced);
}

/// Fig. 7: point feet A, B and a hand C on an object in front, pushing (its near face, normal
/// −x) or pulling (its far face, normal +x). The direction of m^(AB) that the contacts can
/// supply flips, and with it the side of AB on which the region lies.
#[test]
fn fig7_pushing_and_pulling_put_the_region_on_opposite_sides_of_the_feet() {
    let contacts = |normal: Vector3<f64>| {
        vec![
            Contact::floor(v(0.0, 0.09, 0.0)),
            Contact::floor(v(0.0, -0.09, 0.0)),
            Contact {
                point: v(0.35, -0.15, 0.4),
                normal,
            },
        ]
    };
    let (push, pull) = (contacts(-Vector3::x()), contacts(Vector3::x()));
    let ahead = GzmpInput::at_rest(MASS, v(0.05, 0.0, 0.7));
    let behind = GzmpInput::at_rest(MASS, v(-0.05, 0.0, 0.7));
    let (ra, rb) = (run(&push, &ahead), run(&pull, &ahead));

    // Same hull, same motion, same m^(AB); opposite allowed rotation about AB.
    let ab = edge_where(&ra, &push, |p| p.z == 0.0);
    let (Mobility::Rotates(s_push), Mobility::Rotates(s_pull)) =
        (ra.edges[ab].mobility, rb.edges[ab].mobility)
    else {
        panic!("the hull may rotate about AB in both examples");
    };
    assert_eq!(s_push.sign(), -s_pull.sign());
    assert_eq!(ra.edges[ab].moment, rb.edges[ab].moment);

    // The feet's line x = 0 bounds both regions: pushing from behind, pulling from in front.
    for r in [&ra, &rb] {
        assert!(r.region.sides.contains(&Side::Edge(ab)));
    }
    let (lo, hi) = extent(&ra, 0);
    assert!(lo.abs() < 1e-9 && hi > 0.5, "pushing: x in [{lo}, {hi}]");
    assert!(
        !ra.region.clipped,
        "the hand below the CoG closes the pushing region"
    );
    let (lo, hi) = extent(&rb, 0);
    assert!(hi.abs() < 1e-9 && lo < -0.5, "pulling: x in [{lo}, {hi}]");
    assert!(
        rb.region.clipped,
        "leaning back on a pulled object: the region opens backwards"
    );
    // The hand's edges bound the other sides.
    for r in [&ra, &rb] {
        let hand_sides = r.region.sides.iter().filter(|s| match s {
            Side::Edge(e) => r.edges[*e].x == 2 || r.edges[*e].y == 2,
            Side::ClipBox => false,
        });
        assert!(hand_sides.count() >= 1);
    }

    // Leaning into the object is held when pushing, leaning away when pulling.
    assert!(ra.balanced && !rb.balanced);
    assert!(!run(&push, &behind).balanced && run(&pull, &behind).balanced);
}

/// Fig. 8: leaning on an object — feet together (one point), both hands on a wall in front
/// and above a low CoG. Every edge may rotate but every L^(XY) > 0 (Eq. 15): after the hull
/// starts to rotate it swings back, so the robot does not necessarily fall with the GZMP on the
/// region's boundary.
#[test]
fn fig8_leaning_with_every_l_positive_does_not_necessarily_fall_on_the_boundary() {
    let wall = |y: f64| Contact {
        point: v(0.45, y, 1.3),
        normal: -Vector3::x(),
    };
    let c = vec![Contact::floor(v(0.0, 0.0, 0.0)), wall(0.2), wall(-0.2)];
    let low = run(&c, &GzmpInput::at_rest(MASS, v(0.25, 0.0, 0.45)));
    assert_eq!(low.edges.len(), 3);
    for e in &low.edges {
        assert!(e.may_rotate(), "edge {}-{}", e.x, e.y);
        assert!(e.l > 0.0 && !e.accelerates(), "L = {} N m/rad", e.l);
    }
    assert!(low.balanced);
    assert!(low.region.polygon.is_some());
    assert!(!low.region.boundary_accelerates);

    // Raise the CoG above the foot–hand lines: rotating about them now speeds up (L < 0) and
    // the region's boundary is where the robot may fall.
    let high = run(&c, &GzmpInput::at_rest(MASS, v(0.25, 0.0, 1.0)));
    assert!(high.edges.iter().any(|e| e.accelerates()));
    assert!(high.region.boundary_accelerates);
    // As for the ordinary stance of Fig. 7, whose feet edge is an inverted pendulum.
    let stance = vec![
        Contact::floor(v(0.0, 0.09, 0.0)),
        Contact::floor(v(0.0, -0.09, 0.0)),
        Contact {
            point: v(0.35, -0.15, 0.4),
            normal: -Vector3::x(),
        },
    ];
    assert!(
        run(&stance, &GzmpInput::at_rest(MASS, v(0.05, 0.0, 0.7)))
            .region
            .boundary_accelerates
    );
}

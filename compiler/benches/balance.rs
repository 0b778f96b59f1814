//! Criterion benches of the balance analysis `wbc play` runs every cycle for its summary and
//! log: `cargo bench -p wbc-compiler --bench balance`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use wbc_compiler::balance::{
    Contact, ConvexPolygon, GzmpInput, MarginScratch, RegionOptions, analyze, gzmp_margin,
};

/// The support polygon of two 0.22 m × 0.12 m soles side by side (±0.09 m), as the player
/// reads it: its vertices on the floor.
fn feet() -> Vec<Contact> {
    let corners: Vec<_> = [0.09, -0.09]
        .into_iter()
        .flat_map(|y| {
            [(0.13, 0.06), (-0.09, 0.06), (-0.09, -0.06), (0.13, -0.06)]
                .map(|(dx, dy)| nalgebra::Vector2::new(dx, y + dy))
        })
        .collect();
    let polygon = ConvexPolygon::hull_of(&corners).expect("two soles span an area");
    polygon
        .vertices()
        .iter()
        .map(|v| Contact::floor(Vector3::new(v.x, v.y, 0.0)))
        .collect()
}

fn gzmp(c: &mut Criterion) {
    let input = GzmpInput {
        mass: 38.055,
        p_g: Vector3::new(0.03, 0.0, 0.74),
        p_g_ddot: Vector3::new(0.4, 0.05, -0.1),
        l_dot_g: Vector3::zeros(),
        gravity: 9.80665,
    };
    let opts = RegionOptions::default();
    let floor = feet();
    let mut hands = floor.clone();
    for y in [0.2, -0.2] {
        hands.push(Contact {
            point: Vector3::new(0.38, y, 0.86),
            normal: -Vector3::x(),
        });
    }
    let mut group = c.benchmark_group("balance");
    group.bench_function("GZMP analysis, feet alone", |b| {
        b.iter(|| black_box(analyze(black_box(&floor), &input, &opts)).ok())
    });
    group.bench_function("GZMP analysis, feet and two pressing hands", |b| {
        b.iter(|| black_box(analyze(black_box(&hands), &input, &opts)).ok())
    });
    let mut scratch = MarginScratch::default();
    group.bench_function("GZMP margin (the play loop's), feet alone", |b| {
        b.iter(|| black_box(gzmp_margin(black_box(&floor), &input, &opts, &mut scratch)).ok())
    });
    group.bench_function(
        "GZMP margin (the play loop's), feet and two pressing hands",
        |b| b.iter(|| black_box(gzmp_margin(black_box(&hands), &input, &opts, &mut scratch)).ok()),
    );
    group.finish();
}

criterion_group!(benches, gzmp);
criterion_main!(benches);

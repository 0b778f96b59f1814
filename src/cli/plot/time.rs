//! The time plots: CoM and ZMP, hand force and hands over time, from a plan, a kick or a play
//! log (the layout of thesis Figs. 17, 18 and 22).

use anyhow::Result;
use plotters::prelude::*;
use wbc_compiler::format::{KickFile, PlanFile, PlayLog};

use super::chart::{BLUE, GREEN, ORANGE, PURPLE, RED};

/// One curve: label, colour, (t [s], value) points.
pub(super) type Curve = (&'static str, RGBColor, Vec<(f64, f64)>);

/// One panel: title, the y axis's label with its unit, the curves.
pub(super) type Panel = (String, &'static str, Vec<Curve>);

/// A push's or pull's three panels: CoM and ZMP, force, hands (task `name`).
pub(super) fn push_panels(
    name: &str,
    (com, force, hands): (Vec<Curve>, Vec<Curve>, Vec<Curve>),
) -> [Panel; 3] {
    [
        (format!("{name}: CoM and ZMP along x"), "x [m]", com),
        (
            "hand force on the object along x (push > 0)".into(),
            "F [N]",
            force,
        ),
        ("hands along x".into(), "x [m]", hands),
    ]
}

/// (t, f(message)) of every message that has the value.
fn series<M>(messages: &[(f64, M)], f: impl Fn(&M) -> Option<f64>) -> Vec<(f64, f64)> {
    messages
        .iter()
        .filter_map(|(t, m)| Some((*t, f(m)?)))
        .collect()
}

/// The curves of a `wbc play` log: what was commanded against what the simulation did.
pub(super) fn played_curves(log: &PlayLog) -> (Vec<Curve>, Vec<Curve>, Vec<Curve>) {
    let com = vec![
        (
            "CoM x (reference)",
            BLUE,
            series(&log.com, |c| Some(c.reference[0])),
        ),
        (
            "CoM x (simulated)",
            ORANGE,
            series(&log.com, |c| Some(c.actual[0])),
        ),
        (
            "ZMP x (foot sensors)",
            GREEN,
            series(&log.zmp, |z| z.measured.map(|m| m[0])),
        ),
    ];
    let mut force = vec![
        (
            "right hand (wrist sensor)",
            RED,
            series(&log.hands, |h| Some(h.force[0][0])),
        ),
        (
            "left hand (wrist sensor)",
            BLUE,
            series(&log.hands, |h| Some(h.force[1][0])),
        ),
    ];
    let sensor = series(&log.object, |o| o.sensor_force_n);
    if !sensor.is_empty() {
        force.push(("box sensor", PURPLE, sensor));
    }
    let hands = vec![
        (
            "right hand x (command)",
            RED,
            series(&log.hands, |h| Some(h.command[0][0])),
        ),
        (
            "right hand x (simulated)",
            ORANGE,
            series(&log.hands, |h| Some(h.actual[0][0])),
        ),
        (
            "left hand x (simulated)",
            BLUE,
            series(&log.hands, |h| Some(h.actual[1][0])),
        ),
    ];
    (com, force, hands)
}

/// The curves of a compiled plan: CoM and ZMP, force, hands.
pub(super) fn plan_curves(plan: &PlanFile) -> (Vec<Curve>, Vec<Curve>, Vec<Curve>) {
    (
        vec![
            (
                "CoM x (reference)",
                BLUE,
                series(&plan.com, |c| Some(c.pos[0])),
            ),
            (
                "ZMP x (planned)",
                ORANGE,
                series(&plan.zmp, |z| Some(z.planned[0])),
            ),
            (
                "ZMP x (reference)",
                GREEN,
                series(&plan.zmp, |z| Some(z.reference[0])),
            ),
        ],
        vec![
            (
                "force (reference)",
                BLUE,
                series(&plan.force, |f| Some(f.reference)),
            ),
            (
                "force (planned, Eq. 64)",
                ORANGE,
                series(&plan.force, |f| Some(f.planned)),
            ),
        ],
        vec![
            (
                "right hand x",
                RED,
                series(&plan.hands[0], |h| Some(h.pos[0])),
            ),
            (
                "left hand x",
                BLUE,
                series(&plan.hands[1], |h| Some(h.pos[0])),
            ),
        ],
    )
}

/// The panels of a kick: its CoM and cart-table ZMP along x and y, the swinging foot.
pub(super) fn kick_panels(name: &str, kick: &KickFile) -> [Panel; 3] {
    let swing = usize::from(kick.feet[0].iter().all(|(_, f)| f.support));
    let axis = |i: usize| {
        vec![
            (
                "CoM (reference)",
                BLUE,
                series(&kick.com, |c| Some(c.pos[i])),
            ),
            (
                "ZMP (planned, cart-table)",
                ORANGE,
                series(&kick.zmp, |z| Some(z.planned[i])),
            ),
        ]
    };
    [
        (format!("{name}: CoM and ZMP along x"), "x [m]", axis(0)),
        ("CoM and ZMP along y".into(), "y [m]", axis(1)),
        (
            "swing foot".into(),
            "[m]",
            vec![
                ("x", RED, series(&kick.feet[swing], |f| Some(f.pos[0]))),
                ("z", GREEN, series(&kick.feet[swing], |f| Some(f.pos[2]))),
            ],
        ),
    ]
}

/// The panels of a played kick: the ZMP from the foot sensors against the plan's along x
/// and y (thesis Fig. 12), the swinging foot against its reference.
pub(super) fn kicked_panels(name: &str, log: &PlayLog) -> [Panel; 3] {
    let swing = usize::from(log.feet.iter().all(|(_, f)| f.support[0]));
    let axis = |i: usize| {
        vec![
            (
                "ZMP (foot sensors)",
                GREEN,
                series(&log.zmp, |z| z.measured.map(|m| m[i])),
            ),
            (
                "ZMP (planned)",
                ORANGE,
                series(&log.zmp, |z| z.planned.map(|m| m[i])),
            ),
            (
                "CoM (simulated)",
                BLUE,
                series(&log.com, |c| Some(c.actual[i])),
            ),
        ]
    };
    let method = log
        .summary
        .as_ref()
        .and_then(|s| s.method.as_deref())
        .unwrap_or("rmc");
    [
        (format!("{name} ({method}): ZMP along x"), "x [m]", axis(0)),
        ("ZMP along y".into(), "y [m]", axis(1)),
        (
            "swing foot".into(),
            "[m]",
            vec![
                (
                    "x (reference)",
                    RED,
                    series(&log.feet, |f| Some(f.target[swing][0])),
                ),
                (
                    "x (simulated)",
                    ORANGE,
                    series(&log.feet, |f| Some(f.actual[swing][0])),
                ),
                (
                    "z (reference)",
                    BLUE,
                    series(&log.feet, |f| Some(f.target[swing][2])),
                ),
                (
                    "z (simulated)",
                    PURPLE,
                    series(&log.feet, |f| Some(f.actual[swing][2])),
                ),
            ],
        ),
    ]
}

pub(super) fn panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    unit: &str,
    curves: &[Curve],
) -> Result<()> {
    let pts = curves.iter().flat_map(|c| c.2.iter());
    let (mut t0, mut t1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (t, y) in pts {
        t0 = t0.min(*t);
        t1 = t1.max(*t);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if !t0.is_finite() {
        return Ok(());
    }
    let pad = ((y1 - y0) * 0.08).max(1e-3);
    let e = |x: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("drawing: {x}");
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1.max(t0 + 1e-3), (y0 - pad)..(y1 + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(unit)
        .draw()
        .map_err(e)?;
    for (label, colour, data) in curves.iter().filter(|c| !c.2.is_empty()) {
        let c = *colour;
        chart
            .draw_series(LineSeries::new(data.iter().copied(), c.stroke_width(2)))
            .map_err(e)?
            .label(*label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    Ok(())
}

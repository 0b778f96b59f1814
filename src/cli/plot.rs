//! `wbc plot`: CoM, ZMP and hand force over time from a trajectory or log file, as SVG (the
//! layout of thesis Figs. 17, 18 and 22).

use std::path::PathBuf;

use anyhow::{Result, bail};
use plotters::prelude::*;
use wbc_compiler::format::{self, KickFile, PlanFile, PlayLog, WbcFile};

use super::{Outcome, args};

/// `wbc plot` arguments.
#[derive(clap::Args)]
pub struct PlotArgs {
    /// An MCAP file written by `wbc compile` (or `wbc play --log`).
    pub file: PathBuf,
    /// The SVG to write (atomically).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Width × height in pixels, each in [200, 8000].
    #[arg(long, default_value_t = 900, value_parser = args::count("--width", 200u32, 8000))]
    pub width: u32,
    #[arg(long, default_value_t = 900, value_parser = args::count("--height", 200u32, 8000))]
    pub height: u32,
    /// Draw the floor instead: for push and pull plans the feet, the CoM's ground track, the
    /// GZMP's path and its region at a few times (Harada et al. 2006, Figs. 10–11); for plans
    /// that walk (and their play logs) the footsteps, the CoM and the ZMP from above.
    #[arg(long)]
    pub floor: bool,
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const RED: RGBColor = RGBColor(214, 39, 40);
const PURPLE: RGBColor = RGBColor(148, 103, 189);

/// One curve: label, colour, (t [s], value) points.
type Curve = (&'static str, RGBColor, Vec<(f64, f64)>);

/// One panel: title, the y axis's label with its unit, the curves.
type Panel = (String, &'static str, Vec<Curve>);

/// A push's or pull's three panels: CoM and ZMP, force, hands (task `name`).
fn push_panels(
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
fn played_curves(log: &PlayLog) -> (Vec<Curve>, Vec<Curve>, Vec<Curve>) {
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
fn plan_curves(plan: &PlanFile) -> (Vec<Curve>, Vec<Curve>, Vec<Curve>) {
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
fn kick_panels(name: &str, kick: &KickFile) -> [Panel; 3] {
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
fn kicked_panels(name: &str, log: &PlayLog) -> [Panel; 3] {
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

fn panel(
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

pub fn run(args: PlotArgs) -> Result<Outcome> {
    let file = WbcFile::read(&args.file)?;
    if args.floor {
        if let Some(done) = super::floor::walk_floor(&args, &file)? {
            return Ok(done);
        }
        let plan = super::check::plan_of(file, &args.file)?;
        return floor(&args, &plan);
    }
    let name = file.plan().task_name.clone();
    let panels = match &file {
        WbcFile::Plan(p) => push_panels(&name, plan_curves(p)),
        WbcFile::Kick(k) => kick_panels(&name, k),
        WbcFile::Log(l) if l.metadata.plan.task_kind.is_steps() => kicked_panels(&name, l),
        WbcFile::Log(l) => push_panels(&name, played_curves(l)),
    };
    if panels.iter().flat_map(|p| &p.2).all(|c| c.2.is_empty()) {
        bail!(
            "{}: no /com, /zmp, /force or /hand channel to plot",
            args.file.display()
        );
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (args.width, args.height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|x| anyhow::anyhow!("drawing: {x}"))?;
        let rows = root.split_evenly((3, 1));
        for (row, (title, unit, curves)) in rows.iter().zip(&panels) {
            panel(row, title, unit, curves)?;
        }
        root.present()
            .map_err(|x| anyhow::anyhow!("drawing: {x}"))?;
    }
    format::write_atomic(&args.output, svg.as_bytes())?;
    Ok(Outcome::Success)
}

/// A chart of the floor seen from above, x and y in metres, on `root`.
pub(super) fn floor_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
) -> Result<FloorChart<'a, 'b>> {
    let e = |x: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("drawing: {x}");
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// A floor chart: x and y in metres.
pub(super) type FloorChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The points of polygon `v`, closed (the first again at the end).
pub(super) fn closed(v: &[(f64, f64)]) -> Vec<(f64, f64)> {
    v.iter().copied().chain(v.first().copied()).collect()
}

/// The floor view: feet, CoM track, GZMP path and regions.
fn floor(args: &PlotArgs, plan: &PlanFile) -> Result<Outcome> {
    let along = super::check::gzmp_along(&args.file, plan)?;
    let feet: Vec<(f64, f64)> = along.feet.vertices().iter().map(|p| (p.x, p.y)).collect();
    let com: Vec<(f64, f64)> = plan.com.iter().map(|(_, c)| (c.pos[0], c.pos[1])).collect();
    let gzmp: Vec<(f64, f64)> = along
        .samples
        .iter()
        .map(|(_, a)| (a.gzmp.x, a.gzmp.y))
        .collect();
    // Regions at four times spread over the samples, and at the smallest margin.
    let n = along.samples.len();
    let mut picks: Vec<usize> = (1..=4).map(|i| i * (n - 1) / 5).collect();
    if let Some((k, _)) = along
        .samples
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.margin.total_cmp(&b.1.1.margin))
    {
        picks.push(k);
    }
    picks.sort_unstable();
    picks.dedup();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in feet.iter().chain(&com).chain(&gzmp) {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let half = ((x1 - x0).max(y1 - y0) / 2.0 + 0.15).max(0.2);
    let mut svg = String::new();
    {
        let e = |x: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("drawing: {x}");
        let root = SVGBackend::with_string(&mut svg, (args.width, args.height)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = floor_chart(
            &root,
            "floor: feet, CoM track, GZMP and its region",
            ((cx - half)..(cx + half), (cy - half)..(cy + half)),
        )?;
        chart
            .draw_series(LineSeries::new(closed(&feet), BLACK.stroke_width(2)))
            .map_err(e)?
            .label("support polygon of the feet")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        let green = RGBColor(44, 160, 44);
        let mut first = true;
        for &k in &picks {
            let (t, a) = &along.samples[k];
            if let Some(region) = &a.region.polygon {
                let v: Vec<(f64, f64)> = region.vertices().iter().map(|p| (p.x, p.y)).collect();
                let s = chart
                    .draw_series(LineSeries::new(closed(&v), green.mix(0.7).stroke_width(1)))
                    .map_err(e)?;
                if first {
                    s.label("GZMP region (at the marked times)")
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(1))
                        });
                    first = false;
                }
            }
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{t:.1} s"),
                    (a.gzmp.x, a.gzmp.y),
                    ("sans-serif", 12),
                )))
                .map_err(e)?;
        }
        let blue = RGBColor(31, 119, 180);
        let orange = RGBColor(255, 127, 14);
        chart
            .draw_series(LineSeries::new(com, blue.stroke_width(2)))
            .map_err(e)?
            .label("CoM ground track")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
            });
        chart
            .draw_series(LineSeries::new(gzmp, orange.stroke_width(2)))
            .map_err(e)?
            .label("GZMP")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    format::write_atomic(&args.output, svg.as_bytes())?;
    Ok(Outcome::Success)
}

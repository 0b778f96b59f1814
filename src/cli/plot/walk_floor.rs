//! `wbc plot --floor` for plans that walk (a walk, a push with a `[walk]`, or a play log of
//! either): the footsteps, the CoM's ground track and the ZMP seen from above (Kajita et al.
//! 2003, Fig. 9's layout), on equal axes.

use anyhow::{Context, Result, bail};
use nalgebra::Vector2;
use plotters::prelude::*;
use wbc_compiler::format::{self, PlanKind, PlanMetadata, WbcFile};
use wbc_compiler::robot::RobotDescription;
use wbc_compiler::trajectory::FootRef;

use super::args::PlotArgs;
use super::chart::{BLUE, GREEN, GREY, ORANGE, PURPLE, RED, closed, floor_chart};
use crate::cli::Outcome;

/// A polyline on the floor: label, colour, width [px], (x, y) points [m].
type Track = (&'static str, RGBColor, u32, Vec<(f64, f64)>);

/// What the floor view draws.
struct WalkFloor {
    title: String,
    /// The planned footsteps: each foot where it stands, once per stance (sole outlines [m]).
    planned_steps: Vec<Vec<(f64, f64)>>,
    /// Where the simulated soles stood, once per stance (a log's) [m].
    played_steps: Vec<Vec<(f64, f64)>>,
    tracks: Vec<Track>,
}

/// The floor view of `file` when its plan walks; `None` for any other file (the GZMP floor
/// view of pushes and pulls applies).
pub fn walk_floor(args: &PlotArgs, file: &WbcFile) -> Result<Option<Outcome>> {
    let Some(floor) = walk_data(args, file)? else {
        return Ok(None);
    };
    draw(args, &floor)?;
    Ok(Some(Outcome::Success))
}

/// The bundled HRP-4's description in the plan's initial posture (the files carry the feet,
/// not the soles' outlines).
fn robot(args: &PlotArgs, meta: &PlanMetadata) -> Result<RobotDescription> {
    let robot = wbc_compiler::compile::Robot::hrp4();
    if meta.model_sha256 != format::sha256_hex(robot.text.as_bytes()) {
        bail!(
            "{}: the floor view of a walk draws the bundled HRP-4's soles; this plan was made for model {}",
            args.file.display(),
            meta.model_name
        );
    }
    let key = if meta.task_kind == PlanKind::Walk {
        meta.task_kind
            .steps_initial_key(&meta.task_source, &meta.task_name)?
    } else {
        meta.spec()?.initial_key.clone()
    };
    Ok(robot.describe(&key)?)
}

fn walk_data(args: &PlotArgs, file: &WbcFile) -> Result<Option<WalkFloor>> {
    let xy = |p: &[f64]| (p[0], p[1]);
    Ok(Some(match file {
        WbcFile::Kick(k) if k.metadata.task_kind == PlanKind::Walk => {
            let desc = robot(args, &k.metadata)?;
            WalkFloor {
                title: format!(
                    "{}: footsteps, CoM and ZMP from above",
                    k.metadata.task_name
                ),
                planned_steps: stances(&desc, &k.feet),
                played_steps: Vec::new(),
                tracks: vec![
                    track("ZMP reference", GREY, 1, &k.zmp, |z| {
                        z.reference.map(|r| xy(&r))
                    }),
                    track("ZMP (planned)", ORANGE, 2, &k.zmp, |z| Some(xy(&z.planned))),
                    track("CoM (planned)", BLUE, 2, &k.com, |c| Some(xy(&c.pos))),
                ],
            }
        }
        WbcFile::Plan(p) if !p.feet[0].is_empty() => {
            let desc = robot(args, &p.metadata)?;
            WalkFloor {
                title: format!(
                    "{}: footsteps, CoM, ZMP and hands from above",
                    p.metadata.task_name
                ),
                planned_steps: stances(&desc, &p.feet),
                played_steps: Vec::new(),
                tracks: vec![
                    track("ZMP reference", GREY, 1, &p.zmp, |z| Some(xy(&z.reference))),
                    track("ZMP (planned)", ORANGE, 2, &p.zmp, |z| Some(xy(&z.planned))),
                    track("CoM (planned)", BLUE, 2, &p.com, |c| Some(xy(&c.pos))),
                    track("right hand (planned)", RED, 1, &p.hands[0], |h| {
                        (h.active && h.contact).then(|| xy(&h.pos))
                    }),
                    track("left hand (planned)", PURPLE, 1, &p.hands[1], |h| {
                        (h.active && h.contact).then(|| xy(&h.pos))
                    }),
                ],
            }
        }
        WbcFile::Log(l) if l.feet.iter().any(|(_, f)| f.support != [true, true]) => {
            let desc = robot(args, &l.metadata.plan)?;
            let split =
                |pick: fn(&format::log::LogFeet) -> [[f64; 3]; 2]| -> [Vec<(f64, FootRef)>; 2] {
                    [0, 1].map(|i| {
                        l.feet
                            .iter()
                            .map(|(t, f)| (*t, foot_ref(pick(f)[i], f.support[i])))
                            .collect()
                    })
                };
            WalkFloor {
                title: format!(
                    "{} played: footsteps, CoM and ZMP from above",
                    l.metadata.plan.task_name
                ),
                planned_steps: stances(&desc, &split(|f| f.target)),
                played_steps: stances(&desc, &split(|f| f.actual)),
                tracks: vec![
                    track("ZMP (planned)", ORANGE, 2, &l.zmp, |z| {
                        z.planned.map(|p| xy(&p))
                    }),
                    track("ZMP (foot sensors)", GREEN, 1, &l.zmp, |z| {
                        z.measured.map(|p| xy(&p))
                    }),
                    track("CoM (planned)", BLUE, 2, &l.com, |c| Some(xy(&c.reference))),
                    track("CoM (simulated)", RED, 2, &l.com, |c| Some(xy(&c.actual))),
                ],
            }
        }
        _ => return Ok(None),
    }))
}

fn foot_ref(pos: [f64; 3], support: bool) -> FootRef {
    FootRef {
        pos,
        quat: [1.0, 0.0, 0.0, 0.0],
        vel: [0.0; 3],
        acc: [0.0; 3],
        support,
    }
}

fn track<M>(
    label: &'static str,
    colour: RGBColor,
    width: u32,
    messages: &[(f64, M)],
    f: impl Fn(&M) -> Option<(f64, f64)>,
) -> Track {
    (
        label,
        colour,
        width,
        messages.iter().filter_map(|(_, m)| f(m)).collect(),
    )
}

/// Each foot's stances: its sole outline where it stands, at the middle of every stretch it
/// stays on the floor (the foot settled, between landing and lift-off).
fn stances(desc: &RobotDescription, feet: &[Vec<(f64, FootRef)>; 2]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    for (i, foot) in feet.iter().enumerate() {
        let mut k = 0;
        while k < foot.len() {
            if !foot[k].1.support {
                k += 1;
                continue;
            }
            let start = k;
            while k < foot.len() && foot[k].1.support {
                k += 1;
            }
            let f = &foot[(start + k - 1) / 2].1;
            let yaw = wbc_compiler::robot::quat_yaw(&f.quat);
            let corners = desc.soles[i].corners_turned(&Vector2::new(f.pos[0], f.pos[1]), yaw);
            out.push(corners.iter().map(|c| (c.x, c.y)).collect());
        }
    }
    out
}

/// The axes' ranges [m]: the data's bounds with a margin, widened along one axis so that a
/// metre is as long along x as along y in the `w` × `h` pixel plot.
fn equal_ranges(floor: &WalkFloor, (w, h): (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let points = floor
        .planned_steps
        .iter()
        .chain(&floor.played_steps)
        .flatten()
        .chain(floor.tracks.iter().flat_map(|t| &t.3));
    for (x, y) in points {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let margin = 0.05;
    let (mut dx, mut dy) = ((x1 - x0) + 2.0 * margin, (y1 - y0) + 2.0 * margin);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // Metres per pixel alike on both axes.
    if dx / w > dy / h {
        dy = dx * h / w;
    } else {
        dx = dy * w / h;
    }
    (
        (cx - dx / 2.0, cx + dx / 2.0),
        (cy - dy / 2.0, cy + dy / 2.0),
    )
}

fn draw(args: &PlotArgs, floor: &WalkFloor) -> Result<()> {
    if floor.planned_steps.is_empty() {
        bail!("{}: no footsteps to draw", args.file.display());
    }
    // The plotting area within the margins and label areas below.
    let area = (
        f64::from(args.width).max(1.0) - 90.0,
        f64::from(args.height).max(1.0) - 95.0,
    );
    let ((x0, x1), (y0, y1)) = equal_ranges(floor, (area.0.max(10.0), area.1.max(10.0)));
    let mut svg = String::new();
    {
        let e = |x: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("drawing: {x}");
        let root = SVGBackend::with_string(&mut svg, (args.width, args.height)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut chart = floor_chart(&root, &floor.title, (x0..x1, y0..y1))?;
        let soles = [
            (&floor.planned_steps, BLACK, "footsteps (planned soles)"),
            (&floor.played_steps, RED, "footsteps (simulated soles)"),
        ];
        for (steps, colour, label) in soles {
            for (k, s) in steps.iter().enumerate() {
                // Lightly filled: where a foot stands twice the floor is darker.
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        s.clone(),
                        colour.mix(0.05).filled(),
                    )))
                    .map_err(e)?;
                let series = chart
                    .draw_series(LineSeries::new(closed(s), colour.stroke_width(1)))
                    .map_err(e)?;
                if k == 0 {
                    series.label(label).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.stroke_width(1))
                    });
                }
            }
        }
        for (label, colour, width, points) in &floor.tracks {
            if points.is_empty() {
                continue;
            }
            let (c, w) = (*colour, *width);
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(w)))
                .map_err(e)?
                .label(*label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(w))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
    }
    format::write_atomic(&args.output, svg.as_bytes())
        .with_context(|| format!("writing {}", args.output.display()))?;
    Ok(())
}

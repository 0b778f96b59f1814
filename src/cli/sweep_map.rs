//! The heat maps of a sweep (SVG): the outcome of every cell, and its smallest ZMP margin, over
//! the map's x axis and the combinations of the other axes (one map row each), the marked cells
//! (the thesis's own runs) ringed.

use anyhow::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use wbc_player::sweep::{Row, SweepResults};

const CELL_W: i32 = 64;
const CELL_H: i32 = 24;
const TOP: i32 = 56;
const CHAR_W: i32 = 7;

/// The cells' grid: the x labels, the row labels, and each row's (column, map row).
struct Grid {
    columns: Vec<String>,
    lines: Vec<String>,
    at: Vec<(usize, usize)>,
}

fn grid(results: &SweepResults) -> Grid {
    let map = &results.map;
    let rows = &results.rows;
    // The axes other than x that vary make the map's rows.
    let varying: Vec<&String> = map
        .axes
        .iter()
        .filter(|a| **a != map.x)
        .filter(|a| {
            let first = rows.first().map(|r| r.axis_value(a).label());
            rows.iter().any(|r| Some(r.axis_value(a).label()) != first)
        })
        .collect();
    let (mut columns, mut lines, mut at) = (Vec::new(), Vec::new(), Vec::new());
    for r in rows {
        let c = r.axis_value(&map.x).label();
        let l = varying
            .iter()
            .map(|a| match a.as_str() {
                "task" => r.task.clone(),
                name => format!("{name} {}", r.axis_value(name).label()),
            })
            .collect::<Vec<_>>()
            .join(", ");
        let ci = index_of(&mut columns, c);
        let li = index_of(&mut lines, l);
        at.push((ci, li));
    }
    Grid { columns, lines, at }
}

fn index_of(v: &mut Vec<String>, s: String) -> usize {
    v.iter().position(|x| *x == s).unwrap_or_else(|| {
        v.push(s);
        v.len() - 1
    })
}

/// The outcome's colour: green ok, orange aborted, red fell, grey not played.
fn outcome_colour(r: &Row) -> RGBColor {
    match r.outcome() {
        "ok" => RGBColor(118, 194, 110),
        "aborted" => RGBColor(253, 174, 97),
        "fell" => RGBColor(215, 48, 39),
        _ => RGBColor(180, 180, 180),
    }
}

/// The ZMP margin's colour: red at 0 (or a fall) to green at 5 cm and more.
fn margin_colour(r: &Row) -> RGBColor {
    match (r.outcome(), r.zmp_margin_min_m) {
        ("fell" | "error", _) | (_, None) => RGBColor(180, 180, 180),
        (_, Some(m)) => {
            let s = (m / 0.05).clamp(0.0, 1.0);
            let lerp = |a: f64, b: f64| (a + (b - a) * s).round() as u8;
            RGBColor(lerp(215.0, 26.0), lerp(48.0, 152.0), lerp(39.0, 80.0))
        }
    }
}

/// The time-to-done's colour: green at 2 s or sooner to red at 8 s or later.
fn done_colour(r: &Row) -> RGBColor {
    match (r.outcome(), r.done_at_s) {
        ("fell" | "error", _) | (_, None) => RGBColor(180, 180, 180),
        (_, Some(t)) => {
            let s = ((8.0 - t) / 6.0).clamp(0.0, 1.0);
            let lerp = |a: f64, b: f64| (a + (b - a) * s).round() as u8;
            RGBColor(lerp(215.0, 26.0), lerp(48.0, 152.0), lerp(39.0, 80.0))
        }
    }
}

/// One map: each cell coloured by `colour`, labelled by `text`.
fn draw(
    results: &SweepResults,
    g: &Grid,
    title: &str,
    legend: &str,
    colour: fn(&Row) -> RGBColor,
    text: fn(&Row) -> String,
) -> Result<String> {
    let left = 16
        + CHAR_W
            * g.lines
                .iter()
                .map(|l| l.chars().count() as i32)
                .max()
                .unwrap_or(4);
    let legend_w = 20 + 6 * legend.chars().count() as i32;
    let width = (left + CELL_W * g.columns.len() as i32 + 24).max(legend_w);
    let marks = results.map.marks.iter().filter(|m| !m.1.is_empty()).count() as i32;
    let height = TOP + CELL_H * g.lines.len() as i32 + 64 + 18 * marks;
    let e = |x: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("drawing: {x}");
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (width as u32, height as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let font = |size: i32| ("sans-serif", size).into_font();
        root.draw(&Text::new(title.to_string(), (10, 8), font(16)))
            .map_err(e)?;
        root.draw(&Text::new(legend.to_string(), (10, 30), font(12)))
            .map_err(e)?;
        let centre = Pos::new(HPos::Center, VPos::Center);
        let right = Pos::new(HPos::Right, VPos::Center);
        for (c, label) in g.columns.iter().enumerate() {
            let x = left + CELL_W * c as i32 + CELL_W / 2;
            let y = TOP + CELL_H * g.lines.len() as i32 + 12;
            root.draw(&Text::new(
                label.clone(),
                (x, y),
                TextStyle::from(font(12)).pos(centre),
            ))
            .map_err(e)?;
        }
        let x_axis = format!("{} →", results.map.x);
        let y_last = TOP + CELL_H * g.lines.len() as i32 + 32;
        root.draw(&Text::new(x_axis, (left, y_last), font(12)))
            .map_err(e)?;
        for (l, label) in g.lines.iter().enumerate() {
            let y = TOP + CELL_H * l as i32 + CELL_H / 2;
            root.draw(&Text::new(
                label.clone(),
                (left - 8, y),
                TextStyle::from(font(12)).pos(right),
            ))
            .map_err(e)?;
        }
        let mut marked = vec![None; results.rows.len()];
        for (k, (_, cells)) in results.map.marks.iter().enumerate() {
            for &c in cells {
                if let Some(m) = marked.get_mut(c) {
                    *m = Some(k);
                }
            }
        }
        for (r, &(c, l)) in results.rows.iter().zip(&g.at) {
            let (x0, y0) = (left + CELL_W * c as i32, TOP + CELL_H * l as i32);
            let cell = [(x0 + 1, y0 + 1), (x0 + CELL_W - 1, y0 + CELL_H - 1)];
            root.draw(&Rectangle::new(cell, colour(r).filled()))
                .map_err(e)?;
            if !r.accepted {
                // A plan `wbc compile` refused: a black frame.
                root.draw(&Rectangle::new(cell, BLACK.stroke_width(2)))
                    .map_err(e)?;
            }
            let mid = (x0 + CELL_W / 2, y0 + CELL_H / 2);
            root.draw(&Text::new(
                text(r),
                mid,
                TextStyle::from(font(11)).pos(centre),
            ))
            .map_err(e)?;
            if marked[r.index].is_some() {
                root.draw(&Circle::new((x0 + 6, y0 + 6), 3, BLACK.filled()))
                    .map_err(e)?;
            }
        }
        let mut y = y_last + 20;
        for (label, cells) in results.map.marks.iter().filter(|m| !m.1.is_empty()) {
            root.draw(&Circle::new((16, y), 3, BLACK.filled()))
                .map_err(e)?;
            root.draw(&Text::new(
                format!("{label} ({} cells)", cells.len()),
                (26, y - 6),
                font(12),
            ))
            .map_err(e)?;
            y += 18;
        }
        root.present().map_err(e)?;
    }
    Ok(svg)
}

/// The sweep's maps: (file name, SVG text).
pub fn maps(results: &SweepResults) -> Result<Vec<(String, String)>> {
    let g = grid(results);
    let name = &results.sweep;
    let outcome = draw(
        results,
        &g,
        &format!("{name}: outcome"),
        "green: ok · orange: aborted, the robot let go and stood up · red: fell · grey: not played · \
         black frame: a plan wbc compile refused (played with --allow-infeasible) · dot: marked",
        outcome_colour,
        |r| r.outcome().to_string(),
    )?;
    let margin = draw(
        results,
        &g,
        &format!("{name}: smallest ZMP margin inside the support polygon [m]"),
        "red: 0 m · green: 0.05 m or more · grey: fell or not played · black frame: refused plan · dot: marked",
        margin_colour,
        |r| match (r.outcome(), r.zmp_margin_min_m) {
            ("fell", _) => "fell".into(),
            (_, Some(m)) => format!("{m:.3}"),
            _ => "—".into(),
        },
    )?;
    let done = draw(
        results,
        &g,
        &format!("{name}: time until the task is done (the box at rest, the door at 30°) [s]"),
        "green: 2 s or sooner · red: 8 s or later · grey: not done, fell or not played · black frame: refused plan · dot: marked",
        done_colour,
        |r| match (r.outcome(), r.done_at_s) {
            ("fell", _) => "fell".into(),
            (_, Some(t)) => format!("{t:.2}"),
            _ => "—".into(),
        },
    )?;
    Ok(vec![
        ("outcome.svg".into(), outcome),
        ("zmp_margin.svg".into(), margin),
        ("time_to_done.svg".into(), done),
    ])
}

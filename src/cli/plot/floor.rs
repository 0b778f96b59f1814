//! `wbc plot --floor` for pushes and pulls: the feet, the CoM's ground track, the GZMP's path
//! and its region at a few times (Harada et al. 2006, Figs. 10–11).

use anyhow::Result;
use plotters::prelude::*;
use wbc_compiler::format::{self, PlanFile};

use super::args::PlotArgs;
use super::chart::{closed, floor_chart};
use crate::cli::Outcome;

/// The floor view: feet, CoM track, GZMP path and regions.
pub(super) fn floor(args: &PlotArgs, plan: &PlanFile) -> Result<Outcome> {
    let along = crate::cli::check::gzmp_along(&args.file, plan)?;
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

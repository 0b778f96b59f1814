//! What every plot shares: the palette, a floor chart seen from above, closed polygons.

use anyhow::Result;
use plotters::prelude::*;

pub(super) const BLUE: RGBColor = RGBColor(31, 119, 180);
pub(super) const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub(super) const GREEN: RGBColor = RGBColor(44, 160, 44);
pub(super) const RED: RGBColor = RGBColor(214, 39, 40);
pub(super) const GREY: RGBColor = RGBColor(110, 110, 110);
pub(super) const PURPLE: RGBColor = RGBColor(148, 103, 189);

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

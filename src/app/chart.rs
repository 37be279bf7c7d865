//! Plain charts as SVG (and their data as CSV), for every figure granmod writes: a [`Chart`]
//! holds titled axes (each linear or logarithmic) and named [`Series`] drawn as lines, markers
//! or bars; [`to_svg`] renders it with `plotters` (its SVG backend: text goes out as `<text>`
//! elements, so no font library is needed), and [`to_csv`] writes the same points in long
//! form (`series,x,y`), so every plotted number can be read back.
//!
//! ```
//! use granmod::app::chart::{Chart, Legend, Series, Style, to_svg};
//! let chart = Chart {
//!     title: "E against Ks/Kn".into(),
//!     x_label: "Ks/Kn".into(),
//!     y_label: "E".into(),
//!     x_log: true,
//!     y_log: false,
//!     series: vec![Series::new("Voigt", vec![(0.01, 1.0), (1.0, 2.0)], Style::Line)],
//!     legend: Legend::LowerRight,
//! };
//! let svg = to_svg(&chart)?;
//! assert!(svg.contains("Voigt"));
//! # Ok::<(), granmod::Error>(())
//! ```

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Size of the written image, pixels.
const SIZE: (u32, u32) = (800, 560);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A polyline through the points in their order.
    Line,
    /// A circle at each point.
    Markers,
    /// A bar from the bottom of the axis to each point, `width` wide in x (data units; on a
    /// log x axis the bar spans `x / f .. x · f` with `f = 10^(width/2)`).
    Bars {
        /// Bar width.
        width: f64,
    },
}

/// One named set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Name shown in the legend and written in the CSV.
    pub name: String,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// How they are drawn.
    pub style: Style,
}

impl Series {
    /// A series from its parts.
    pub fn new(name: &str, points: Vec<(f64, f64)>, style: Style) -> Series {
        Series {
            name: name.into(),
            points,
            style,
        }
    }
}

/// Where the legend box goes, inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top left corner.
    UpperLeft,
    /// Top right corner (the default).
    #[default]
    UpperRight,
    /// Middle of the left edge.
    MiddleLeft,
    /// Middle of the right edge.
    MiddleRight,
    /// Bottom left corner.
    LowerLeft,
    /// Bottom right corner.
    LowerRight,
    /// No legend.
    None,
}

/// A chart: title, axes and series.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Caption above the plot.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic x axis (points with `x <= 0` are then left out).
    pub x_log: bool,
    /// Logarithmic y axis (points with `y <= 0` are then left out).
    pub y_log: bool,
    /// The series, drawn in this order.
    pub series: Vec<Series>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Distinct colours, cycled over the series (Okabe-Ito's colour-blind-safe eight, then four
/// darker ones, so that charts of up to 12 series repeat none).
const COLOURS: [RGBColor; 12] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(190, 180, 40),
    RGBColor(120, 60, 20),
    RGBColor(110, 110, 110),
    RGBColor(130, 30, 120),
    RGBColor(160, 20, 40),
];

impl Chart {
    /// The points that can be drawn: finite, and positive along a log axis.
    fn drawable(&self, s: &Series) -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|&(x, y)| {
                x.is_finite()
                    && y.is_finite()
                    && (!self.x_log || x > 0.0)
                    && (!self.y_log || y > 0.0)
            })
            .collect()
    }

    /// The data range along one axis, padded by 5 % (of the decades on a log axis), and
    /// widened when all values coincide.
    fn range(&self, values: impl Iterator<Item = f64>, log: bool) -> Result<(f64, f64)> {
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if !(lo <= hi) {
            return Err(Error::Invalid(format!(
                "chart `{}`: no drawable point (finite, and positive on a log axis)",
                self.title
            )));
        }
        if log {
            let (a, b) = (lo.log10(), hi.log10());
            let pad = if b > a { 0.05 * (b - a) } else { 0.5 };
            Ok((10f64.powf(a - pad), 10f64.powf(b + pad)))
        } else {
            let pad = if hi > lo {
                0.05 * (hi - lo)
            } else {
                0.5 * lo.abs().max(1.0)
            };
            Ok((lo - pad, hi + pad))
        }
    }
}

fn plot_err(e: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("drawing the chart failed: {e}"))
}

/// Render the chart as an SVG document.
pub fn to_svg(chart: &Chart) -> Result<String> {
    let pts: Vec<Vec<(f64, f64)>> = chart.series.iter().map(|s| chart.drawable(s)).collect();
    let all = || pts.iter().flatten();
    let (x0, x1) = chart.range(all().map(|p| p.0), chart.x_log)?;
    let (mut y0, y1) = chart.range(all().map(|p| p.1), chart.y_log)?;
    // Bars stand on zero on a linear axis.
    let has_bars = chart
        .series
        .iter()
        .any(|s| matches!(s.style, Style::Bars { .. }));
    if has_bars && !chart.y_log && y0 > 0.0 {
        y0 = 0.0;
    }
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let lin = |a: f64, b: f64| -> RangedCoordf64 { (a..b).into() };
        let log = |a: f64, b: f64| -> LogCoord<f64> { (a..b).log_scale().into() };
        match (chart.x_log, chart.y_log) {
            (false, false) => draw(chart, &pts, &root, lin(x0, x1), lin(y0, y1), y0),
            (true, false) => draw(chart, &pts, &root, log(x0, x1), lin(y0, y1), y0),
            (false, true) => draw(chart, &pts, &root, lin(x0, x1), log(y0, y1), y0),
            (true, true) => draw(chart, &pts, &root, log(x0, x1), log(y0, y1), y0),
        }?;
        root.present().map_err(plot_err)?;
    }
    Ok(buf)
}

/// A tick label with at most four significant digits (log axes hand plotters' ticks over with
/// rounding errors such as 0.09999999999): `0.1`, `2500`, `1e-6`, `3.5e4`.
fn tick(v: f64) -> String {
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m.to_string())),
            None => s,
        }
    }
}

/// Draw axes, series and legend on `root` with the given coordinates (linear or log).
fn draw<X, Y>(
    chart: &Chart,
    pts: &[Vec<(f64, f64)>],
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    x: X,
    y: Y,
    y_bottom: f64,
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut ctx = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x, y)
        .map_err(plot_err)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(plot_err)?;
    for (k, (s, p)) in chart.series.iter().zip(pts).enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let legend_line = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
        };
        match s.style {
            Style::Line => {
                ctx.draw_series(LineSeries::new(p.iter().copied(), colour.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(s.name.as_str())
                    .legend(legend_line);
            }
            Style::Markers => {
                ctx.draw_series(p.iter().map(|&q| Circle::new(q, 4, colour.stroke_width(2))))
                    .map_err(plot_err)?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.stroke_width(2)));
            }
            Style::Bars { width } => {
                let span = |x: f64| {
                    if chart.x_log {
                        let f = 10f64.powf(width / 2.0);
                        (x / f, x * f)
                    } else {
                        (x - width / 2.0, x + width / 2.0)
                    }
                };
                ctx.draw_series(p.iter().map(|&(x, y)| {
                    let (a, b) = span(x);
                    Rectangle::new([(a, y_bottom), (b, y)], colour.mix(0.6).filled())
                }))
                .map_err(plot_err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour.mix(0.6).filled())
                });
            }
        }
    }
    let position = match chart.legend {
        Legend::None => return Ok(()),
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::MiddleLeft => SeriesLabelPosition::MiddleLeft,
        Legend::MiddleRight => SeriesLabelPosition::MiddleRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
    };
    ctx.configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// Render the chart and write it to `path`.
pub fn write_svg(path: &Path, chart: &Chart) -> Result<()> {
    let svg = to_svg(chart)?;
    crate::io::atomic::write_text(path, &svg)
}

/// The chart's points as CSV in long form, one row per point: `series,x,y` (every point,
/// including those a log axis could not draw). Names with commas or quotes are quoted.
pub fn to_csv(chart: &Chart) -> String {
    let mut out = String::from("series,x,y\n");
    for s in &chart.series {
        let name = if s.name.contains([',', '"', '\n']) {
            format!("\"{}\"", s.name.replace('"', "\"\""))
        } else {
            s.name.clone()
        };
        for (x, y) in &s.points {
            // `{:e}` is Rust's shortest round-trip form: the CSV reads back bit for bit.
            let _ = writeln!(out, "{name},{x:e},{y:e}");
        }
    }
    out
}

/// Write the chart's points as CSV (see [`to_csv`]) to `path`.
pub fn write_csv(path: &Path, chart: &Chart) -> Result<()> {
    crate::io::atomic::write_text(path, &to_csv(chart))
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn ticks_read_as_people_write_them() {
        for (v, s) in [
            (0.09999999999999999, "0.1"),
            (0.0, "0"),
            (2500.0, "2500"),
            (9.999999999e-5, "1e-4"),
            (1e-6, "1e-6"),
            (35000.0, "35000"),
            (3.5e5, "3.5e5"),
            (-0.25, "-0.25"),
            (1.0, "1"),
            (0.001, "0.001"),
        ] {
            assert_eq!(tick(v), s, "{v}");
        }
    }
}

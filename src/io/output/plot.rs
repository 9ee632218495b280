//! SVG line plots (creep curves, histories) with `plotters`' SVG backend.
//!
//! Only the SVG backend and line series are compiled in (no font, bitmap or image
//! libraries): text is written as SVG `<text>` and sized by plotters' built-in
//! estimate, which a viewer then renders with its own sans-serif font.
//!
//! What is drawn, so that a reader of the file (or a test) can rely on it:
//! * axes, ticks and the legend frame are black (`#000000`) and nothing else is;
//! * each series with at least one finite point is one `<polyline>` through its finite
//!   points in the order given (a non-finite point is left out and the line joins its
//!   neighbours); series `i` is coloured [`series_colour`]`(i)`, which cycles through
//!   plotters' `Palette99` less its near-white, grey and black; a series with a single
//!   finite point also gets a small circle so it shows;
//! * each vertical marker with a finite x is one grey (`#808080`) `<polyline>` spanning
//!   the y range, its label as `<text>` at its top (stage boundaries of a creep test);
//! * the legend names every series that has a point, each beside a filled square of its
//!   colour (a `<rect>`, not a line).
//!
//! * tick labels come from [`tick_label`] (plain decimals with the digits the tick step
//!   needs, engineering notation beyond), a time axis ([`XAxis::Time`]) is shown in s, h, d
//!   or years ([`time_unit`]) and an engineering y axis ([`YScale::Engineering`]) in a
//!   power of 1000 named in its label;
//! * a [`Figure`] stacks [`Panel`]s on one x axis; each panel's notes are dark-red
//!   (`#A00000`) `<text>` lines.
//!
//! Axis ranges cover every finite point and marker (clamped to ±f64::MAX/4) with a 5 %
//! margin; an empty plot gets 0..1 and a single value v gets v ± max(|v|/20, 1), so no
//! input panics or hangs.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

/// One named line of a plot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// (x, y) points, drawn in this order.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from a name and points.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
        }
    }

    fn finite(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    }
}

/// Plot size in pixels.
const SIZE: (u32, u32) = (900, 600);
/// Marker colour.
const MARKER: RGBColor = RGBColor(128, 128, 128);

/// `Palette99` indices that are neither near-white (13), grey (19, the markers) nor
/// black (20, the axes).
const USABLE: [usize; 18] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 15, 16, 17, 18];

/// The colour of series `i`.
pub fn series_colour(i: usize) -> RGBColor {
    let (r, g, b) = Palette99::pick(USABLE[i % USABLE.len()]).rgb();
    RGBColor(r, g, b)
}

/// Largest magnitude an axis covers: a span of twice this and its margins stay finite
/// (plotters' tick search never ends on an infinite span).
const LIMIT: f64 = f64::MAX / 4.0;

/// The axis range over `values` (finite ones only, clamped to ±[`LIMIT`]) with a 5 %
/// margin; degenerate cases are widened as the module doc says.
fn axis_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        let v = v.clamp(-LIMIT, LIMIT);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return 0.0..1.0;
    }
    if lo == hi {
        let pad = (lo.abs() / 20.0).max(1.0);
        return lo - pad..hi + pad;
    }
    let margin = 0.05 * (hi - lo);
    lo - margin..hi + margin
}

/// Draw `series` and `vertical_markers` (x, label) as an SVG line plot at `path` (one panel,
/// axes unscaled, tick labels by [`tick_label`]).
///
/// Errors: the file cannot be written ([`Error::Io`]).
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    vertical_markers: &[(f64, String)],
) -> Result<()> {
    draw(
        path,
        &Figure {
            title: title.into(),
            x: XAxis::Plain(x_label.into()),
            panels: vec![Panel {
                y_label: y_label.into(),
                y_scale: YScale::Plain,
                series: series.to_vec(),
                notes: Vec::new(),
            }],
            markers: vertical_markers.to_vec(),
        },
    )
}

/// How the x axis reads its values.
#[derive(Clone, Debug, PartialEq)]
pub enum XAxis {
    /// As given, under this label.
    Plain(String),
    /// Times in seconds, shown in the unit [`time_unit`] picks for the largest one; the
    /// label gets the unit appended, e.g. "PSC time (h)".
    Time(String),
}

/// How a panel's y axis reads its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YScale {
    /// As given.
    Plain,
    /// Divided by the power of 1000 that brings the largest magnitude into [1, 1000); the
    /// label gets e.g. " (×10⁻⁶)" (nothing for 10⁰).
    Engineering,
}

/// One panel of a figure: its own y axis, series and notes; the x axis is shared.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The y-axis label.
    pub y_label: String,
    /// How the y values are scaled.
    pub y_scale: YScale,
    /// The lines, coloured by their index in the panel.
    pub series: Vec<Series>,
    /// Lines of text written in the panel's lower right (e.g. why a fit is missing), in
    /// dark red (`#A00000`).
    pub notes: Vec<String>,
}

/// A figure: panels stacked top to bottom on one x axis, with vertical markers drawn in
/// every panel (labelled in the top one).
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Caption.
    pub title: String,
    /// The shared x axis.
    pub x: XAxis,
    /// The panels, top first.
    pub panels: Vec<Panel>,
    /// Vertical markers (x, label), e.g. stage boundaries.
    pub markers: Vec<(f64, String)>,
}

/// Height of a legend row and the legend frame's padding, px (plotters' default label
/// font at the figure's size).
const LEGEND_ROW_PX: f64 = 15.0;
const LEGEND_PAD_PX: f64 = 28.0;

/// Note colour.
const NOTE: RGBColor = RGBColor(160, 0, 0);

/// The time unit for times up to `t_max` seconds: `(name, seconds)`. Seconds below 2 h,
/// hours below 3 d, days below 3 years, years (365.25 d) beyond (PSC times of a
/// static-fatigue test can span centuries).
pub fn time_unit(t_max: f64) -> (&'static str, f64) {
    const H: f64 = 3600.0;
    const D: f64 = 86_400.0;
    const Y: f64 = 365.25 * D;
    let t = t_max.abs();
    if !t.is_finite() || t < 2.0 * H {
        ("s", 1.0)
    } else if t < 3.0 * D {
        ("h", H)
    } else if t < 3.0 * Y {
        ("d", D)
    } else {
        ("yr", Y)
    }
}

/// The power of 1000 (as an exponent of 10, a multiple of 3) that brings `m` (a largest
/// magnitude) into [1, 1000); 0 for zero or non-finite.
pub fn engineering_exponent(m: f64) -> i32 {
    if m == 0.0 || !m.is_finite() {
        return 0;
    }
    3 * (libm::log10(m.abs()).floor() as i32).div_euclid(3)
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A tick label for `v` on an axis whose ticks are about `step` apart: a plain decimal with
/// just the digits the step needs (no trailing ".0"), or, where that would be longer than
/// 6 digits (|v| >= 1e5 or ticks finer than 1e-3), engineering notation such as `250e-6` or
/// `1.5e9`. Never a raw float such as "1000000000.0".
pub fn tick_label(v: f64, step: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let step = step.abs();
    let tiny = if step > 0.0 { step * 1e-6 } else { 0.0 };
    if v.abs() <= tiny {
        return "0".into();
    }
    let decimals = if step > 0.0 && step.is_finite() {
        (-libm::log10(step).floor()).max(0.0) as usize
    } else {
        0
    };
    if v.abs() < 1e5 && decimals <= 3 {
        return format!("{v:.decimals$}");
    }
    let e = engineering_exponent(v);
    let m = v / libm::pow(10.0, e as f64);
    let d = if step > 0.0 && step.is_finite() {
        let s = step / libm::pow(10.0, e as f64);
        (-libm::log10(s).floor()).clamp(0.0, 6.0) as usize
    } else {
        3
    };
    let text = format!("{m:.d$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    format!("{text}e{e}")
}

/// Draw `figure` at `path` (module doc for what is drawn).
///
/// Errors: the file cannot be written ([`Error::Io`]).
pub fn draw(path: &Path, figure: &Figure) -> Result<()> {
    draw_inner(path, figure, 0)
}

/// Draw `series` as a scatter plot at `path`: each series' finite points as small filled
/// circles in its colour (no line), one panel, plain axes.
///
/// Errors: the file cannot be written ([`Error::Io`]).
pub fn scatter(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    scatter_with_lines(path, title, x_label, y_label, series, &[])
}

/// As [`scatter`], with `lines` drawn as lines after the point series (e.g. a fitted
/// line), coloured after them.
///
/// Errors: the file cannot be written ([`Error::Io`]).
pub fn scatter_with_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[Series],
    lines: &[Series],
) -> Result<()> {
    let mut series = points.to_vec();
    series.extend_from_slice(lines);
    draw_inner(
        path,
        &Figure {
            title: title.into(),
            x: XAxis::Plain(x_label.into()),
            panels: vec![Panel {
                y_label: y_label.into(),
                y_scale: YScale::Plain,
                series,
                notes: Vec::new(),
            }],
            markers: Vec::new(),
        },
        points.len(),
    )
}

/// Draw `figure`; the first `points_only` series of each panel as points.
fn draw_inner(path: &Path, figure: &Figure, points_only: usize) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| plot_error(path, e);
    let markers: Vec<&(f64, String)> = figure
        .markers
        .iter()
        .filter(|(x, _)| x.is_finite())
        .collect();
    let x = x_scale(figure, &markers);
    let n_panels = figure.panels.len().max(1);
    let size = (SIZE.0, SIZE.1 + 300 * (n_panels as u32 - 1));
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(&figure.title, ("sans-serif", 22))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((n_panels, 1));
    let empty = Panel {
        y_label: String::new(),
        y_scale: YScale::Plain,
        series: Vec::new(),
        notes: Vec::new(),
    };
    for (k, area) in areas.iter().enumerate() {
        let panel = figure.panels.get(k).unwrap_or(&empty);
        let frame = PanelFrame {
            path,
            x: &x,
            markers: &markers,
            first: k == 0,
            points_only,
        };
        frame.draw(area, panel)?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// A drawing error at `path` as this crate's error.
fn plot_error(path: &Path, e: &dyn std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(e.to_string()))
}

/// The shared x axis of a figure: its label, the divisor that takes x into the shown
/// unit and the shown range.
struct XScale {
    label: String,
    div: f64,
    range: Range<f64>,
}

/// The x axis of `figure` over its finite points and `markers`.
fn x_scale(figure: &Figure, markers: &[&(f64, String)]) -> XScale {
    let all_x = figure
        .panels
        .iter()
        .flat_map(|p| p.series.iter())
        .flat_map(|s| s.finite())
        .map(|p| p.0);
    let (label, div) = match &figure.x {
        XAxis::Plain(l) => (l.clone(), 1.0),
        XAxis::Time(l) => {
            let t_max = all_x
                .clone()
                .chain(markers.iter().map(|m| m.0))
                .map(f64::abs)
                .fold(0.0, f64::max);
            let (name, secs) = time_unit(t_max);
            (format!("{l} ({name})"), secs)
        }
    };
    let range = axis_range(
        all_x
            .map(|x| x / div)
            .chain(markers.iter().map(|m| m.0 / div)),
    );
    XScale { label, div, range }
}

/// The y label of `panel` and its series' finite points in the shown units (x divided
/// by `x_div`, y by the engineering power of 1000 if the panel asks for one).
fn panel_lines(panel: &Panel, x_div: f64) -> (String, Vec<Vec<(f64, f64)>>) {
    let lines: Vec<Vec<(f64, f64)>> = panel
        .series
        .iter()
        .map(|s| {
            s.finite()
                .into_iter()
                .map(|(x, y)| (x / x_div, y))
                .collect()
        })
        .collect();
    let (y_label, y_div) = match panel.y_scale {
        YScale::Plain => (panel.y_label.clone(), 1.0),
        YScale::Engineering => {
            let m = lines
                .iter()
                .flatten()
                .map(|p| p.1.abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            let e = engineering_exponent(m);
            if e == 0 {
                (panel.y_label.clone(), 1.0)
            } else {
                (
                    format!("{} (×10{})", panel.y_label, superscript(e)),
                    libm::pow(10.0, e as f64),
                )
            }
        }
    };
    let lines: Vec<Vec<(f64, f64)>> = lines
        .into_iter()
        .map(|l| l.into_iter().map(|(x, y)| (x, y / y_div)).collect())
        .collect();
    (y_label, lines)
}

/// One panel's chart.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// What every panel of a figure shares: the file, the x axis, the markers (labelled
/// on the `first` panel only) and how many leading series are drawn as points.
struct PanelFrame<'a> {
    path: &'a Path,
    x: &'a XScale,
    markers: &'a [&'a (f64, String)],
    first: bool,
    points_only: usize,
}

impl PanelFrame<'_> {
    /// Draw `panel` in `area`: axes, markers, series, legend, notes.
    fn draw(&self, area: &DrawingArea<SVGBackend<'_>, Shift>, panel: &Panel) -> Result<()> {
        let err = |e: &dyn std::fmt::Display| plot_error(self.path, e);
        let xr = &self.x.range;
        let (y_label, lines) = panel_lines(panel, self.x.div);
        let mut yr = axis_range(lines.iter().flatten().map(|p| p.1));
        // Head room for the legend: the y range grows upward by the legend's height
        // (a row per series with points, and its frame) over the plotting
        // height, so no data lies under the legend.
        let rows = panel
            .series
            .iter()
            .zip(&lines)
            .filter(|(_, l)| !l.is_empty())
            .count();
        if rows > 0 {
            let (_, h) = area.dim_in_pixel();
            let plot_h = (h as f64 - 2.0 * 15.0 - 45.0).max(60.0);
            let legend_h = LEGEND_ROW_PX * rows as f64 + LEGEND_PAD_PX;
            let f = (legend_h / plot_h).min(0.6);
            yr.end = yr.start + (yr.end - yr.start) / (1.0 - f);
        }
        let x_step = (xr.end - xr.start) / 10.0;
        let y_step = (yr.end - yr.start) / 10.0;
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(|e| err(&e))?;
        let xf = move |v: &f64| tick_label(*v, x_step);
        let yf = move |v: &f64| tick_label(*v, y_step);
        chart
            .configure_mesh()
            .x_desc(self.x.label.as_str())
            .y_desc(y_label.as_str())
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .draw()
            .map_err(|e| err(&e))?;
        self.draw_markers(&mut chart, &yr)?;
        if self.draw_series(&mut chart, panel, &lines)? {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
        let (_, h) = area.dim_in_pixel();
        for (j, note) in panel.notes.iter().enumerate() {
            let y = h as i32 - 70 - 16 * (panel.notes.len() - 1 - j) as i32;
            area.draw(&Text::new(
                note.clone(),
                (95, y),
                ("sans-serif", 13).into_font().color(&NOTE),
            ))
            .map_err(|e| err(&e))?;
        }
        Ok(())
    }

    /// The vertical markers across `yr`, labelled at the top on the first panel.
    fn draw_markers(&self, chart: &mut Chart<'_, '_>, yr: &Range<f64>) -> Result<()> {
        let err = |e: &dyn std::fmt::Display| plot_error(self.path, e);
        for (x, label) in self.markers {
            let x = *x / self.x.div;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, yr.start), (x, yr.end)],
                    MARKER.stroke_width(1),
                )))
                .map_err(|e| err(&e))?;
            if self.first {
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        (x, yr.end),
                        ("sans-serif", 13).into_font().color(&MARKER),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        Ok(())
    }

    /// The panel's series with points (`lines`, in shown units), each with its legend
    /// entry; whether any was drawn.
    fn draw_series(
        &self,
        chart: &mut Chart<'_, '_>,
        panel: &Panel,
        lines: &[Vec<(f64, f64)>],
    ) -> Result<bool> {
        let err = |e: &dyn std::fmt::Display| plot_error(self.path, e);
        let mut legend = false;
        for (i, (s, pts)) in panel.series.iter().zip(lines).enumerate() {
            if pts.is_empty() {
                continue;
            }
            let colour = series_colour(i);
            if i < self.points_only {
                let drawn = chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 4, colour.filled())))
                    .map_err(|e| err(&e))?;
                drawn.label(s.name.as_str()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled())
                });
                legend = true;
                continue;
            }
            let drawn = chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                .map_err(|e| err(&e))?;
            drawn.label(s.name.as_str()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled())
            });
            legend = true;
            if pts.len() == 1 {
                chart
                    .draw_series(std::iter::once(Circle::new(pts[0], 4, colour.filled())))
                    .map_err(|e| err(&e))?;
            }
        }
        Ok(legend)
    }
}

#[cfg(test)]
mod tests {
    use super::{MARKER, axis_range, series_colour};
    use plotters::style::{BLACK, Color};

    #[test]
    fn series_colours_are_neither_black_nor_the_marker_grey() {
        for i in 0..40 {
            let c = series_colour(i).rgb();
            assert!(c != BLACK.rgb() && c != MARKER.rgb() && c != (255, 250, 200));
        }
    }

    #[test]
    fn ranges_are_never_empty_or_non_finite() {
        assert_eq!(axis_range([].into_iter()), 0.0..1.0);
        assert_eq!(axis_range([f64::NAN, f64::INFINITY].into_iter()), 0.0..1.0);
        assert_eq!(axis_range([3.0, 3.0].into_iter()), 2.0..4.0);
        assert_eq!(axis_range([0.0, 10.0].into_iter()), -0.5..10.5);
        let r = axis_range([f64::MAX, -f64::MAX].into_iter());
        assert!(r.start.is_finite() && r.end.is_finite() && r.start < r.end);
        let r = axis_range([f64::MAX].into_iter());
        assert!(r.start.is_finite() && r.end.is_finite() && r.start < r.end);
    }
}

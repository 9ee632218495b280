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
//! Axis ranges cover every finite point and marker (clamped to ±f64::MAX/4) with a 5 %
//! margin; an empty plot gets 0..1 and a single value v gets v ± max(|v|/20, 1), so no
//! input panics or hangs.

use crate::error::{Error, Result};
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

/// Draw `series` and `vertical_markers` (x, label) as an SVG line plot at `path`.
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
    let err = |e: &dyn std::fmt::Display| Error::io(path, std::io::Error::other(e.to_string()));
    let lines: Vec<Vec<(f64, f64)>> = series.iter().map(Series::finite).collect();
    let markers: Vec<&(f64, String)> = vertical_markers
        .iter()
        .filter(|(x, _)| x.is_finite())
        .collect();
    let xr = axis_range(
        lines
            .iter()
            .flatten()
            .map(|p| p.0)
            .chain(markers.iter().map(|m| m.0)),
    );
    let yr = axis_range(lines.iter().flatten().map(|p| p.1));

    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone(), yr.clone())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;

    for (x, label) in markers {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*x, yr.start), (*x, yr.end)],
                MARKER.stroke_width(1),
            )))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x, yr.end),
                ("sans-serif", 13).into_font().color(&MARKER),
            )))
            .map_err(|e| err(&e))?;
    }

    let mut legend = false;
    for (i, (s, pts)) in series.iter().zip(&lines).enumerate() {
        if pts.is_empty() {
            continue;
        }
        let colour = series_colour(i);
        let drawn = chart
            .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
            .map_err(|e| err(&e))?;
        drawn
            .label(s.name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], colour.filled()));
        legend = true;
        if pts.len() == 1 {
            chart
                .draw_series(std::iter::once(Circle::new(pts[0], 4, colour.filled())))
                .map_err(|e| err(&e))?;
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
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

//! SVG line plots: the file is well-formed SVG (parsed with roxmltree), with one
//! `<polyline>` per series that has a finite point and one per vertical marker, the
//! legend naming those series, and no panic on empty, degenerate or non-finite input.

use backfill_creep::io::output::plot::{Series, line_plot, series_colour};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("io_plot");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Point counts of the coloured (not black: axes and ticks are black) polylines, in
/// the order drawn, with their stroke, and all text contents, of a plotted file.
fn read_svg(path: &std::path::Path) -> (Vec<(usize, String)>, Vec<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let polylines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") != Some("#000000"))
        .map(|n| {
            let points = n.attribute("points").unwrap().split_whitespace().count();
            (points, n.attribute("stroke").unwrap().to_string())
        })
        .collect();
    let texts = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect();
    (polylines, texts)
}

#[test]
fn one_line_per_series_and_marker_and_a_legend() {
    let creep: Vec<_> = (0..50).map(|k| (k as f64, (k as f64).sqrt())).collect();
    let model: Vec<_> = (0..30)
        .map(|k| (k as f64 * 1.5, 0.9 * (k as f64 * 1.5).sqrt()))
        .collect();
    let gappy = vec![
        (0.0, 1.0),
        (f64::NAN, 2.0),
        (3.0, f64::INFINITY),
        (4.0, 2.0),
        (5.0, 2.5),
    ];
    let series = [
        Series::new("measured", creep),
        Series::new("empty", vec![]),
        Series::new("Nishihara fit", model),
        Series::new("all NaN", vec![(f64::NAN, f64::NAN)]),
        Series::new("gappy", gappy),
    ];
    let markers = [
        (10.0, "stage 2".to_string()),
        (f64::NAN, "never".to_string()),
        (30.0, "stage 3".to_string()),
    ];
    let path = tmp("creep.svg");
    line_plot(&path, "creep", "time (h)", "strain (%)", &series, &markers).unwrap();
    let (polylines, texts) = read_svg(&path);
    // 3 non-empty series + 2 finite markers, nothing else drawn as a polyline.
    assert_eq!(polylines.len(), 5, "{polylines:?}");
    let markers: Vec<_> = polylines.iter().filter(|p| p.1 == "#808080").collect();
    assert_eq!(markers.len(), 2, "the markers: {polylines:?}");
    assert!(markers.iter().all(|p| p.0 == 2));
    // The series, in order, each with its finite points, in its own colour.
    let lines: Vec<_> = polylines.iter().filter(|p| p.1 != "#808080").collect();
    let counts: Vec<_> = lines.iter().map(|p| p.0).collect();
    assert_eq!(counts, [50, 30, 3]);
    for (line, i) in lines.iter().zip([0, 2, 4]) {
        let c = series_colour(i);
        assert_eq!(line.1, format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2));
    }
    for name in [
        "measured",
        "Nishihara fit",
        "gappy",
        "stage 2",
        "stage 3",
        "creep",
    ] {
        assert!(
            texts.iter().any(|t| t == name),
            "no text {name:?} in {texts:?}"
        );
    }
    for name in ["empty", "all NaN", "never"] {
        assert!(
            !texts.iter().any(|t| t == name),
            "{name:?} should not be drawn"
        );
    }
    assert!(texts.iter().any(|t| t == "time (h)") && texts.iter().any(|t| t == "strain (%)"));
}

#[test]
fn degenerate_input_gives_a_valid_file() {
    type Case = (&'static str, Vec<Series>, Vec<(f64, String)>);
    let cases: Vec<Case> = vec![
        ("nothing", vec![], vec![]),
        ("only empty", vec![Series::new("e", vec![])], vec![]),
        (
            "one point",
            vec![Series::new("p", vec![(2.0, 3.0)])],
            vec![],
        ),
        (
            "flat",
            vec![Series::new("f", vec![(0.0, 5.0), (1.0, 5.0)])],
            vec![],
        ),
        (
            "vertical",
            vec![Series::new("v", vec![(1.0, 0.0), (1.0, 5.0)])],
            vec![],
        ),
        ("marker only", vec![], vec![(4.0, "m".into())]),
        (
            "huge",
            vec![Series::new(
                "h",
                vec![(-f64::MAX, f64::MAX), (f64::MAX, -f64::MAX)],
            )],
            vec![(f64::INFINITY, "inf".into())],
        ),
        (
            "tiny",
            vec![Series::new("t", vec![(0.0, 1e-300), (1e-300, 2e-300)])],
            vec![],
        ),
    ];
    for (k, (what, series, markers)) in cases.iter().enumerate() {
        let path = tmp(&format!("degenerate_{k}.svg"));
        line_plot(&path, what, "x", "y", series, markers).unwrap_or_else(|e| panic!("{what}: {e}"));
        let (polylines, texts) = read_svg(&path);
        let want = series.iter().filter(|s| !s.points.is_empty()).count()
            + markers.iter().filter(|m| m.0.is_finite()).count();
        assert_eq!(polylines.len(), want, "{what}: {polylines:?}");
        assert!(texts.iter().any(|t| t == what), "{what}: title");
    }
}

#[test]
fn an_unwritable_path_is_an_error_not_a_panic() {
    let path = tmp("no/such/dir/plot.svg");
    let e = line_plot(
        &path,
        "t",
        "x",
        "y",
        &[Series::new("a", vec![(0.0, 1.0), (1.0, 2.0)])],
        &[],
    )
    .unwrap_err();
    assert!(e.to_string().contains("plot.svg"), "{e}");
}

/// The texts of an SVG's tick labels and every other text.
fn texts_of(path: &std::path::Path) -> Vec<String> {
    read_svg(path).1
}

/// A raw float label: many digits or a trailing ".0" (what plotters prints by default,
/// e.g. "1000000000.0" or "0.00030000000000000003").
fn is_raw_float(t: &str) -> bool {
    let digits = t.chars().filter(|c| c.is_ascii_digit()).count();
    let numeric = !t.is_empty()
        && t.chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | 'e'));
    numeric && (t.ends_with(".0") || digits > 6)
}

/// Tick labels by hand: plain decimals with the step's digits, engineering notation beyond.
#[test]
fn tick_labels_are_short_and_exact() {
    use backfill_creep::io::output::plot::{engineering_exponent, tick_label, time_unit};
    let cases = [
        (1e9, 1e8, "1e9"),
        (1.5e9, 1e8, "1.5e9"),
        (250.0, 10.0, "250"),
        (0.25, 0.05, "0.25"),
        (2.5e-4, 1e-5, "250e-6"),
        (0.0, 1e-5, "0"),
        (1e-20, 1e-5, "0"),
        (-3.0, 0.5, "-3.0"),
        (120000.0, 20000.0, "120e3"),
    ];
    for (v, step, want) in cases {
        assert_eq!(tick_label(v, step), want, "{v} step {step}");
    }
    assert_eq!(time_unit(3600.0), ("s", 1.0));
    assert_eq!(time_unit(7200.0), ("h", 3600.0));
    assert_eq!(time_unit(2.0 * 86400.0), ("h", 3600.0));
    assert_eq!(time_unit(10.0 * 86400.0), ("d", 86400.0));
    assert_eq!(time_unit(6.7e9).0, "yr");
    assert_eq!(engineering_exponent(3.8e-4), -6);
    assert_eq!(engineering_exponent(7.2e6), 6);
    assert_eq!(engineering_exponent(999.0), 0);
}

fn creep_plot(with_fit: bool) -> backfill_creep::io::output::figures::CreepPlot {
    use backfill_creep::io::output::figures::CreepPlot;
    // A creep curve like the test-resolution Type-I run: 2.3e9 s of PSC time, axial strain
    // 2.67e-4 rising to 3.8e-4, followed by nothing (the lost equilibrium is not passed).
    let t: Vec<f64> = (0..200).map(|k| 2.3e9 * k as f64 / 199.0).collect();
    let ax: Vec<f64> = t
        .iter()
        .map(|&t| 2.67e-4 + 1e-5 * t / 2.3e9 + 1e-4 * (t / 2.3e9).powi(20))
        .collect();
    let lat: Vec<f64> = ax.iter().map(|a| 0.3 * a).collect();
    let vol: Vec<f64> = ax.iter().map(|a| a * 0.4 - 1e-4).collect();
    let fits = if with_fit {
        vec![(
            "eq (7) fit".to_string(),
            t.iter().zip(&ax).map(|(&t, &a)| (t, a * 1.001)).collect(),
        )]
    } else {
        Vec::new()
    };
    CreepPlot {
        title: "creep".into(),
        times_s: t.clone(),
        axial: ax,
        lateral: lat,
        volumetric: vol,
        fits,
        markers: vec![(2.0e9, "accelerating".into())],
        notes: vec!["eq (2) not fitted: the creep curve has 4 points".into()],
    }
}

/// creep.svg: the fitted law is a polyline of its own in the fit's colour when given (and
/// absent when not), the failure note is written, the time axis is in years, and no tick
/// label is a raw float.
#[test]
fn creep_figure_draws_fits_notes_and_readable_ticks() {
    use backfill_creep::io::output::figures::creep_figure;
    for with_fit in [true, false] {
        let path = tmp(&format!("creep_fig_{with_fit}.svg"));
        creep_figure(&path, &creep_plot(with_fit)).unwrap();
        let (polylines, texts) = read_svg(&path);
        let fit_colour = series_colour(1);
        let fit_colour = format!(
            "#{:02X}{:02X}{:02X}",
            fit_colour.0, fit_colour.1, fit_colour.2
        );
        // top panel: measured (colour 0) and the fit (colour 1), 200 points each;
        // lower panel: lateral (0) and volumetric (1); 2 markers (one per panel)
        let fit_lines = polylines
            .iter()
            .filter(|p| p.1 == fit_colour && p.0 == 200)
            .count();
        assert_eq!(fit_lines, if with_fit { 2 } else { 1 }, "{polylines:?}");
        assert_eq!(texts.iter().any(|t| t == "eq (7) fit"), with_fit);
        assert!(texts.iter().any(|t| t.starts_with("eq (2) not fitted")));
        assert!(texts.iter().any(|t| t == "PSC time (yr)"), "{texts:?}");
        assert!(
            texts.iter().any(|t| t == "axial strain (×10⁻⁶)"),
            "{texts:?}"
        );
        let raw: Vec<&String> = texts.iter().filter(|t| is_raw_float(t)).collect();
        assert!(raw.is_empty(), "raw float labels {raw:?}");
    }
}

/// rocks.svg with two runs: both share each panel's axes (one panel per displacement
/// component), series named by run; cracks.svg: two panels, by mode and by place.
#[test]
fn rocks_and_cracks_figures() {
    use backfill_creep::io::output::figures::{CrackPlot, RockRun, cracks_figure, rocks_figure};
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 3600.0).collect();
    let run = |label: &str, s: f64| RockRun {
        label: label.into(),
        times_s: t.clone(),
        rocks: vec![
            (
                3,
                t.iter().map(|x| -s * x * 1e-12).collect(),
                t.iter().map(|x| s * x * 1e-12).collect(),
            ),
            (
                5,
                t.iter().map(|x| -s * x * 2e-12).collect(),
                t.iter().map(|x| s * x * 3e-12).collect(),
            ),
        ],
    };
    let path = tmp("rocks_two.svg");
    rocks_figure(&path, &[run("Type I", 1.0), run("Type II", 2.0)], &[]).unwrap();
    let (polylines, texts) = read_svg(&path);
    assert_eq!(polylines.len(), 8, "{polylines:?}");
    for name in ["Type I rock 3", "Type II rock 5", "PSC time (h)"] {
        assert!(texts.iter().any(|x| x == name), "{name}: {texts:?}");
    }
    assert!(texts.iter().all(|x| !is_raw_float(x)), "{texts:?}");
    let path = tmp("cracks_fig.svg");
    let c: Vec<f64> = (0..50).map(|k| k as f64).collect();
    cracks_figure(
        &path,
        &CrackPlot {
            times_s: t.clone(),
            tension: c.clone(),
            shear: c.clone(),
            matrix: c.clone(),
            interface: c.clone(),
            rock: c,
            markers: vec![],
        },
    )
    .unwrap();
    let texts = texts_of(&path);
    for name in [
        "tension",
        "shear",
        "cement matrix",
        "rock-cement interface",
        "inside rocks",
    ] {
        assert!(texts.iter().any(|x| x == name), "{name}: {texts:?}");
    }
}

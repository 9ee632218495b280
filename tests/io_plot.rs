//! SVG line plots: the file is well-formed SVG (parsed with roxmltree), with one
//! `<polyline>` per series that has a finite point and one per vertical marker, the
//! legend naming those series, and no panic on empty, degenerate or non-finite input.

use backfill_creep::io::plot::{Series, line_plot, series_colour};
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

//! `backfill-creep study report DIR [--report PATH]`: REPRODUCTION.md (default
//! `DIR/REPRODUCTION.md`) with the verdicts, the tables of every finding, the power
//! table and equivalence bounds of [`super::power`], the cases with
//! their scenario hashes and the crate version, and figures in a folder of their own
//! beside it (`reproduction-figures/`):
//!
//! * `fig5.svg`: the paper's Fig. 5 over the ensemble: the monitored rocks' mean axial
//!   and lateral displacement against the fraction of the creep life (end of loading =
//!   0, onset of instability = 1; runs fail at different times, so time is normalised),
//!   mean and mean ± sd of each type on shared axes;
//! * `creep_curves.svg`: the creep strain of every case against PSC time;
//! * `slip_opening.svg`: joint slip against opening at the end of every run, by type;
//! * `static_fatigue.svg` (studies with more than one stress fraction): ln t_f against
//!   σ/UCS per type, the least-squares line through the failed cases, and the cases that
//!   did not fail drawn at the PSC time they reached (censored: their t_f is larger).

use super::StudyJson;
use super::findings::{Finding, Measure};
pub use super::number::g;

/// The unfinished cases the report's first paragraph names (the rest are counted).
const MISSING_LISTED: usize = 10;
use super::spec::{Study, reading_label};
use super::table::{CaseRow, rock_series};
use crate::error::{Error, Result};
use crate::io::output::plot::{self, Figure, Panel, Series, XAxis, YScale};
use crate::stats;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn sample_cell(s: &stats::Sample) -> String {
    if s.n == 0 {
        return "– (0)".into();
    }
    format!(
        "{} ± {} [{}, {}] ({})",
        g(s.mean),
        g(s.sd),
        g(s.ci_lo),
        g(s.ci_hi),
        s.n
    )
}

fn measure_rows(m: &Measure, out: &mut String) {
    let tests: Vec<String> = m
        .tests
        .iter()
        .map(|(l, t)| match t {
            Some(t) => format!(
                "{l}: t = {}, df = {}, p = {}",
                g(t.t),
                g(t.df),
                g(t.p_greater)
            ),
            None => format!("{l}: –"),
        })
        .collect();
    let boots: Vec<String> = m
        .bootstrap
        .iter()
        .map(|(l, c)| match c {
            Some((a, b)) => format!("{l}: [{}, {}]", g(*a), g(*b)),
            None => format!("{l}: –"),
        })
        .collect();
    let _ = writeln!(
        out,
        "| {} | {} | {} | {} | {} | {} | {} | {} |",
        m.name,
        m.at,
        m.unit,
        sample_cell(&m.type_i),
        sample_cell(&m.type_ii),
        tests.join("; "),
        boots.join("; "),
        m.verdict
    );
}

fn finding_md(f: &Finding, out: &mut String) {
    let _ = writeln!(
        out,
        "### {} ({} reading): {}\n\n**Verdict: {}.** {}. Cases entering: Type-I {}, \
         Type-II {}.\n",
        f.id, f.reading, f.claim, f.verdict, f.basis, f.cases.0, f.cases.1
    );
    if !f.measures.is_empty() {
        out.push_str(
            "| measure | at | unit | Type-I mean ± sd [95 % t interval] (n) | Type-II mean ± sd \
             [95 % t interval] (n) | test (one-sided p) | 95 % bootstrap interval | verdict |\n\
             | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for m in &f.measures {
            measure_rows(m, out);
        }
        out.push('\n');
    }
    if !f.counts.is_empty() {
        out.push_str("| count | Type-I | Type-II |\n| --- | --- | --- |\n");
        for (l, a, b) in &f.counts {
            let _ = writeln!(out, "| {l} | {a} | {b} |");
        }
        out.push('\n');
    }
}

/// Linear interpolation of `(t, y)` at `x` (clamped to the ends; NaN when empty).
fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    if t.is_empty() {
        return f64::NAN;
    }
    let k = t.partition_point(|v| *v <= x);
    if k == 0 {
        return y[0];
    }
    if k >= t.len() {
        return y[t.len() - 1];
    }
    let (a, b) = (t[k - 1], t[k]);
    if b <= a {
        return y[k];
    }
    y[k - 1] + (y[k] - y[k - 1]) * (x - a) / (b - a)
}

fn monitored_ids(dir: &Path) -> Vec<u64> {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            v.get("monitored_rocks")
                .and_then(|m| m.as_array())
                .map(|m| {
                    m.iter()
                        .filter_map(|r| r.get("rock").and_then(|x| x.as_u64()))
                        .collect()
                })
        })
        .unwrap_or_default()
}

/// Fig. 5 with ensemble bands (module doc).
fn fig5(rows: &[&CaseRow], dir: &Path, path: &Path) -> Result<()> {
    const N: usize = 41;
    let grid: Vec<f64> = (0..N).map(|k| k as f64 / (N - 1) as f64).collect();
    let mut axial = Vec::new();
    let mut lateral = Vec::new();
    for ty in ["I", "II"] {
        let mut a_runs: Vec<Vec<f64>> = Vec::new();
        let mut l_runs: Vec<Vec<f64>> = Vec::new();
        for r in rows
            .iter()
            .filter(|r| r.specimen_type == ty && r.failed == 1)
        {
            let d = dir.join("cases").join(&r.case);
            let s = rock_series(&d, &monitored_ids(&d), true)?;
            if s.times_s.len() < 2 {
                continue;
            }
            let (t0, t1) = (s.times_s[0], s.times_s[s.times_s.len() - 1]);
            let tau: Vec<f64> = s
                .times_s
                .iter()
                .map(|t| (t - t0) / (t1 - t0).max(f64::MIN_POSITIVE))
                .collect();
            a_runs.push(grid.iter().map(|x| interp(&tau, &s.axial, *x)).collect());
            l_runs.push(grid.iter().map(|x| interp(&tau, &s.lateral, *x)).collect());
        }
        for (runs, panel) in [(&a_runs, &mut axial), (&l_runs, &mut lateral)] {
            if runs.is_empty() {
                continue;
            }
            let at = |k: usize| -> Vec<f64> { runs.iter().map(|r| r[k] * 1e6).collect() };
            let m: Vec<(f64, f64)> = (0..N).map(|k| (grid[k], stats::mean(&at(k)))).collect();
            let sd: Vec<f64> = (0..N)
                .map(|k| {
                    let v = stats::sd(&at(k));
                    if v.is_finite() { v } else { 0.0 }
                })
                .collect();
            let n = runs.len();
            panel.push(Series::new(
                format!("Type {ty} mean of {n} runs"),
                m.clone(),
            ));
            panel.push(Series::new(
                format!("Type {ty} mean − sd"),
                m.iter().zip(&sd).map(|(p, s)| (p.0, p.1 - s)).collect(),
            ));
            panel.push(Series::new(
                format!("Type {ty} mean + sd"),
                m.iter().zip(&sd).map(|(p, s)| (p.0, p.1 + s)).collect(),
            ));
        }
    }
    plot::draw(
        path,
        &Figure {
            title: "Fig. 5 over the ensemble: monitored rocks (mean of the 3 of each run)".into(),
            x: XAxis::Plain("fraction of the creep life (end of loading to onset)".into()),
            panels: vec![
                Panel {
                    y_label: "axial displacement (µm)".into(),
                    y_scale: YScale::Plain,
                    series: axial,
                    notes: Vec::new(),
                },
                Panel {
                    y_label: "outward lateral displacement (µm)".into(),
                    y_scale: YScale::Plain,
                    series: lateral,
                    notes: Vec::new(),
                },
            ],
            markers: Vec::new(),
        },
    )
}

/// Creep strain of every case against PSC time, from history.csv (creep rows).
fn creep_curves(rows: &[CaseRow], dir: &Path, path: &Path) -> Result<()> {
    let mut series = Vec::new();
    for r in rows {
        let p = dir.join("cases").join(&r.case).join("history.csv");
        let mut rd = csv::Reader::from_path(&p).map_err(|e| Error::Data {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
        let mut pts = Vec::new();
        for rec in rd.records().flatten() {
            if &rec[3] == "creep" {
                let t: f64 = rec[0].parse().unwrap_or(f64::NAN);
                let e: f64 = rec[5].parse().unwrap_or(f64::NAN);
                pts.push((t, e - r.axial_strain_after_load));
            }
        }
        series.push(Series::new(r.case.clone(), pts));
    }
    plot::draw(
        path,
        &Figure {
            title: "Creep curves of every case (axial strain after loading)".into(),
            x: XAxis::Time("PSC time".into()),
            panels: vec![Panel {
                y_label: "creep strain".into(),
                y_scale: YScale::Engineering,
                series,
                notes: Vec::new(),
            }],
            markers: Vec::new(),
        },
    )
}

fn slip_opening(rows: &[&CaseRow], path: &Path) -> Result<()> {
    let series: Vec<Series> = ["I", "II"]
        .iter()
        .map(|ty| {
            Series::new(
                format!("Type {ty}"),
                rows.iter()
                    .filter(|r| r.specimen_type == *ty)
                    .map(|r| (r.slip_end_m * 1e3, r.opening_end_m * 1e3))
                    .collect(),
            )
        })
        .collect();
    plot::scatter(
        path,
        "Joint slip against opening at the end of the post-failure stage",
        "slip down the dip (mm)",
        "opening (mm)",
        &series,
    )
}

/// The static-fatigue analysis of one type: fitted line `ln t_f = a + b σ/UCS` over the
/// failed cases, the threshold, and the counts.
#[derive(Clone, Debug)]
pub struct StaticFatigue {
    /// Type.
    pub specimen_type: String,
    /// (intercept, slope, r²) of the line over the failed cases.
    pub line: Option<(f64, f64, f64)>,
    /// Failed cases.
    pub failed: usize,
    /// Cases that did not fail (censored).
    pub censored: usize,
    /// Highest stress fraction at which no case failed, below every fraction at which
    /// some case failed.
    pub threshold_no_failure: Option<f64>,
    /// Lowest stress fraction at which some case failed.
    pub lowest_failing: Option<f64>,
}

/// The static-fatigue analysis of the rows of type `ty`.
pub fn static_fatigue(rows: &[CaseRow], ty: &str) -> StaticFatigue {
    let r: Vec<&CaseRow> = rows
        .iter()
        .filter(|r| r.specimen_type == ty && r.stress_fraction.is_finite())
        .collect();
    let f: Vec<&&CaseRow> = r.iter().filter(|r| r.failed == 1).collect();
    let x: Vec<f64> = f.iter().map(|r| r.stress_fraction).collect();
    let y: Vec<f64> = f.iter().map(|r| r.ln_failure_time).collect();
    let lowest = x
        .iter()
        .copied()
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    let threshold = r
        .iter()
        .filter(|c| lowest.is_none_or(|l| c.stress_fraction < l))
        .filter(|c| {
            r.iter()
                .filter(|d| d.stress_fraction == c.stress_fraction)
                .all(|d| d.failed == 0)
        })
        .map(|c| c.stress_fraction)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    StaticFatigue {
        specimen_type: ty.into(),
        line: finite_line(&x, &y),
        failed: f.len(),
        censored: r.len() - f.len(),
        threshold_no_failure: threshold,
        lowest_failing: lowest,
    }
}

/// `(intercept, slope, r²)` of the least-squares line through the finite pairs of `x`
/// and `y` (r² as the squared correlation); none below two such pairs or one x value.
fn finite_line(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let p: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .map(|(a, b)| (*a, *b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    stats::fit_line(&p).map(|f| (f.intercept, f.slope, f.r2_correlation))
}

fn static_fatigue_figure(rows: &[CaseRow], fits: &[StaticFatigue], path: &Path) -> Result<()> {
    let mut series = Vec::new();
    for sf in fits {
        let ty = &sf.specimen_type;
        let of = |failed: u8| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| &r.specimen_type == ty && r.failed == failed)
                .map(|r| {
                    let t = if failed == 1 {
                        r.failure_time_s
                    } else {
                        r.psc_time_end_s
                    };
                    (r.stress_fraction, libm::log(t))
                })
                .collect()
        };
        series.push(Series::new(format!("Type {ty}: failed"), of(1)));
        series.push(Series::new(
            format!("Type {ty}: no failure (censored, at the time reached)"),
            of(0),
        ));
    }
    let mut lines = Vec::new();
    for sf in fits {
        if let Some((a, b, _)) = sf.line {
            let xs: Vec<f64> = rows
                .iter()
                .filter(|r| r.specimen_type == sf.specimen_type && r.failed == 1)
                .map(|r| r.stress_fraction)
                .collect();
            let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            lines.push(Series::new(
                format!(
                    "Type {}: ln t_f = {} + {} σ/UCS",
                    sf.specimen_type,
                    g(a),
                    g(b)
                ),
                vec![(lo, a + b * lo), (hi, a + b * hi)],
            ));
        }
    }
    plot::scatter_with_lines(
        path,
        "Static fatigue: ln t_f against σ/UCS",
        "σ / UCS",
        "ln (t_f / 1 s)",
        &series,
        &lines,
    )
}

/// The reading Fig. 5 and the scatter show: the study's first.
fn first_reading(study: &Study) -> &'static str {
    study
        .spec
        .angle_from
        .first()
        .map_or("axis", |r| reading_label(*r))
}

/// The figures into `figs` (Fig. 5 and the scatter of the `first` reading); the
/// static-fatigue analyses (none unless the study has more than one stress fraction).
fn write_figures(
    study: &Study,
    rows: &[CaseRow],
    first: &str,
    dir: &Path,
    figs: &Path,
) -> Result<Vec<StaticFatigue>> {
    let of_first: Vec<&CaseRow> = rows
        .iter()
        .filter(|r| r.readings.split(';').any(|x| x == first))
        .collect();
    fig5(&of_first, dir, &figs.join("fig5.svg"))?;
    creep_curves(rows, dir, &figs.join("creep_curves.svg"))?;
    slip_opening(&of_first, &figs.join("slip_opening.svg"))?;
    let fractions: Vec<f64> = {
        let mut f: Vec<f64> = study.spec.stress_fractions.clone();
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    };
    let sf: Vec<StaticFatigue> = if fractions.len() > 1 {
        study
            .spec
            .types
            .iter()
            .map(|t| static_fatigue(rows, t.label()))
            .collect()
    } else {
        Vec::new()
    };
    if !sf.is_empty() {
        static_fatigue_figure(rows, &sf, &figs.join("static_fatigue.svg"))?;
    }
    Ok(sf)
}

/// The title, the cases finished and the wall-time sum.
fn head_md(j: &StudyJson, dir: &Path, md: &mut String) {
    let rows = &j.rows;
    let _ = writeln!(
        md,
        "# Reproduction study{}\n\nWritten by `backfill-creep study report` (backfill-creep {}) \
         from the study folder `{}`: {} of {} cases finished{}. A record of what the model \
         gives, not a test oracle.\n",
        j.name.as_ref().map_or(String::new(), |n| format!(": {n}")),
        j.version,
        dir.display(),
        rows.len(),
        j.cases_total,
        match j.missing.len() {
            0 => String::new(),
            n if n <= MISSING_LISTED => format!(" (not finished: {})", j.missing.join(", ")),
            n => format!(
                " (not finished: {}, and {} more; study.json lists them)",
                j.missing[..MISSING_LISTED].join(", "),
                n - MISSING_LISTED
            ),
        }
    );
    let wall: f64 = rows
        .iter()
        .map(|r| r.wall_time_s)
        .filter(|v| v.is_finite())
        .sum();
    let _ = writeln!(
        md,
        "Sum of the cases' creep wall times: {} s (specimens and UCS of a local study are \
         built once per specimen and not included).\n",
        g(wall)
    );
}

/// The verdicts, the common points, the figures.
fn verdicts_md(j: &StudyJson, first: &str, md: &mut String) {
    md.push_str(
        "## Verdicts\n\n| finding | reading | claim | verdict |\n| --- | --- | --- | --- |\n",
    );
    for f in &j.findings {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            f.id, f.reading, f.claim, f.verdict
        );
    }
    md.push_str(
        "\nCommon points: the onset of instability (the last equilibrium before failure) \
         and the end of the post-failure stage; only runs that failed enter measures at \
         these points. Verdicts (module doc of `study::findings`): *reproduced* when the \
         one-sided test is significant and the 95 % bootstrap interval (fixed seed) \
         excludes the null on the claimed side, *contradicted* when both hold the other \
         way, *not resolved* otherwise.\n\n",
    );
    let _ = writeln!(
        md,
        "## Figures\n\n![Fig. 5 over the ensemble](reproduction-figures/fig5.svg)\n\n\
         ![creep curves](reproduction-figures/creep_curves.svg)\n\n\
         ![slip against opening](reproduction-figures/slip_opening.svg)\n\n\
         Fig. 5 and the scatter show the `{first}` reading.\n"
    );
    md.push_str("## Findings\n\n");
    for f in &j.findings {
        finding_md(f, md);
    }
}

/// The static-fatigue section (if any analysis).
fn static_fatigue_md(sf: &[StaticFatigue], md: &mut String) {
    if !sf.is_empty() {
        md.push_str(
            "## Static fatigue\n\n![static fatigue](reproduction-figures/static_fatigue.svg)\n\n\
             ln t_f against σ/UCS; the line is fitted to the failed cases only. Cases that \
             did not fail are **censored** (their time to failure exceeds the PSC time they \
             reached, drawn at that time) and are not in the fit.\n\n\
             | type | failed | censored | slope d ln t_f / d(σ/UCS) | intercept | r² | \
             no failure at or below | lowest failing σ/UCS |\n\
             | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for s in sf {
            let (a, b, r2) = s.line.unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                s.specimen_type,
                s.failed,
                s.censored,
                g(b),
                g(a),
                g(r2),
                s.threshold_no_failure.map_or("–".into(), g),
                s.lowest_failing.map_or("–".into(), g)
            );
        }
        md.push('\n');
    }
}

/// The table of the cases.
fn cases_md(rows: &[CaseRow], md: &mut String) {
    md.push_str(
        "## Cases\n\n| case | readings | status | t_f (s) | UCS (MPa) | mode at end | \
         scenario hash |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | `{}` |",
            r.case,
            r.readings,
            r.status,
            g(r.failure_time_s),
            g(r.ucs_pa / 1e6),
            r.mode_end,
            r.scenario_hash
        );
    }
}

/// Write the report of the study in `dir` to `report` (default `dir/REPRODUCTION.md`),
/// figures in `reproduction-figures/` beside it. Returns the report's path.
pub fn write_report(
    study: &Study,
    j: &StudyJson,
    dir: &Path,
    report: Option<&Path>,
) -> Result<PathBuf> {
    let report = report.map_or_else(|| dir.join("REPRODUCTION.md"), Path::to_path_buf);
    let parent = report
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let figs = parent.join("reproduction-figures");
    std::fs::create_dir_all(&figs).map_err(|e| Error::io(&figs, e))?;
    let first = first_reading(study);
    let sf = write_figures(study, &j.rows, first, dir, &figs)?;
    let mut md = String::new();
    head_md(j, dir, &mut md);
    verdicts_md(j, first, &mut md);
    static_fatigue_md(&sf, &mut md);
    md.push_str(&super::power::section_md(
        &j.findings,
        &study.spec.findings,
        dir,
    ));
    let mut angles: Vec<f64> = j.rows.iter().map(|r| r.joint_angle_axis_deg).collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    if angles.len() >= 3 {
        let cases = study.cases()?;
        let mech =
            super::mechanism::collect(dir, &cases, |c| j.rows.iter().any(|r| r.case == c.name))?;
        let a = super::sweep::analyse(&j.rows, &mech);
        super::sweep::figures(&a, &j.rows, &mech, &figs)?;
        md.push_str(&super::sweep::section_md(&a));
    }
    cases_md(&j.rows, &mut md);
    std::fs::write(&report, md).map_err(|e| Error::io(&report, e))?;
    Ok(report)
}

//! Power and equivalence (issue 29, point 1): from a study's own scatter, the runs per
//! type each measure of F1-F3 needs for 80 % power at the effect the study observed, and,
//! where a between-type finding is not resolved, an equivalence bound (TOST) in place of
//! a bare "not resolved". `backfill-creep study power DIR` prints the section; `study
//! report` writes it into REPRODUCTION.md.
//!
//! **Power** (two-sided, level [`POWER_ALPHA`], power [`POWER_TARGET`]; the findings'
//! verdicts are one-sided, so these sizes are conservative for them), per design:
//! * a difference of two means (F1's four measures, F3's dilatancy angle): the normal
//!   approximation to Welch's test with equal runs per type, `n = (z_{1−α/2} +
//!   z_{0.8})² (s_I² + s_II²) / Δ²` at the observed difference Δ = mean(II) − mean(I) and
//!   standard deviations, and its t-corrected size ([`stats::n_two_means`]);
//! * one mean against the claim's null value (F2, per type): `n = (z + z)² s² / Δ²`,
//!   Δ = mean − null ([`stats::n_one_mean`]);
//! * two proportions (F3: runs that slip, runs that open, Type-I against Type-II): the
//!   standard formula without continuity correction ([`stats::n_two_proportions`]);
//! * one proportion against 1/2 (F3's majority rule, per type: Type-I runs slip, Type-II
//!   runs open; [`stats::n_one_proportion`]).
//!
//! Each row says whether the observed effect points the way the paper claims; a size for
//! an effect pointing the other way is the size that would make the contrary
//! significant. An effect of zero (e.g. no run opening in either type) has no finite size.
//!
//! **Equivalence**: for each between-type measure whose verdict is *not resolved*, the
//! two one-sided tests of `|mean(II) − mean(I)| < δ` at the findings' level (Welch's
//! standard error; [`stats::tost_summary`]) with the stated margin δ =
//! `findings.equivalence_margin` × |Type-I mean| (default 0.5: the paper calls Type-II's
//! displacement "much greater", which a difference below half of Type-I's is not), and
//! the bound X, the smallest margin the test accepts: "no difference larger than X".

use super::findings::{F2_LATERAL_NULL, F2_SHORTENING_NULL, Finding, Measure};
use super::number::g;
use super::spec::{FindingSettings, Study, reading_label};
use super::table;
use crate::error::Result;
use crate::stats::{self, Tost};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Level of the power calculation (two-sided).
pub const POWER_ALPHA: f64 = 0.05;
/// Target power.
pub const POWER_TARGET: f64 = 0.8;
/// The verdict of a measure that the equivalence test bounds.
const UNRESOLVED: &str = "not resolved";

/// One row of the power table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PowerRow {
    /// F1, F2, F3.
    pub finding: String,
    /// The reading of the joint angles.
    pub reading: String,
    /// What is measured (and at which common point).
    pub measure: String,
    /// The design: "two means (Welch)", "one mean, Type-I, null 1", "two proportions",
    /// "one proportion, Type-II, null 0.5".
    pub design: String,
    /// The observed values, as printed.
    pub observed: String,
    /// The observed effect: Δ of means or proportions (II − I, or the claimed side's
    /// group minus the other, or the mean minus the null).
    pub effect: f64,
    /// The standardised effect: Δ / √((s_I² + s_II²)/2) or Δ / s for means, NaN for
    /// proportions.
    pub d: f64,
    /// Whether the observed effect points the way the paper claims.
    pub claimed_direction: bool,
    /// Runs per type, normal approximation (a real number; infinite without an effect).
    pub n_normal: f64,
    /// Runs per type, t-corrected and rounded up (means); the normal size rounded up
    /// (proportions); none without an effect.
    pub n_runs: Option<u64>,
    /// Runs per type in the study (the smaller of the two groups a comparison uses).
    pub n_now: usize,
}

/// One row of the equivalence table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EquivalenceRow {
    /// F1 or F3.
    pub finding: String,
    /// The reading of the joint angles.
    pub reading: String,
    /// What is measured, at which point, in which unit.
    pub measure: String,
    /// The unit.
    pub unit: String,
    /// The margin as a fraction of the Type-I mean.
    pub margin_fraction: f64,
    /// The test.
    pub tost: Tost,
    /// Type-I mean (the margin's reference).
    pub type_i_mean: f64,
}

fn at_of(m: &Measure) -> String {
    let short = if m.at.starts_with("onset") {
        "onset"
    } else if m.at.starts_with("end") {
        "end"
    } else {
        m.at.as_str()
    };
    format!("{} ({short})", m.name)
}

fn ceil_u64(n: f64) -> Option<u64> {
    n.is_finite().then(|| (libm::ceil(n - 1e-9) as u64).max(2))
}

/// A between-type measure: mean(II) − mean(I), claimed positive.
fn two_means(f: &Finding, m: &Measure) -> PowerRow {
    let (a, b) = (&m.type_i, &m.type_ii);
    let diff = b.mean - a.mean;
    let (va, vb) = (a.sd * a.sd, b.sd * b.sd);
    let s = stats::n_two_means(diff, va, vb, POWER_ALPHA, POWER_TARGET);
    PowerRow {
        finding: f.id.clone(),
        reading: f.reading.clone(),
        measure: at_of(m),
        design: "two means (Welch)".into(),
        observed: format!(
            "I {} ± {}, II {} ± {} {}",
            g(a.mean),
            g(a.sd),
            g(b.mean),
            g(b.sd),
            m.unit
        ),
        effect: diff,
        d: diff / (0.5 * (va + vb)).sqrt(),
        claimed_direction: diff > 0.0,
        n_normal: s.normal,
        n_runs: s.t_corrected,
        n_now: a.n.min(b.n),
    }
}

/// A per-type measure against `null`, claimed below it.
fn one_means(f: &Finding, m: &Measure, null: f64) -> Vec<PowerRow> {
    [("I", &m.type_i), ("II", &m.type_ii)]
        .into_iter()
        .map(|(ty, x)| {
            let diff = x.mean - null;
            let s = stats::n_one_mean(diff, x.sd * x.sd, POWER_ALPHA, POWER_TARGET);
            PowerRow {
                finding: f.id.clone(),
                reading: f.reading.clone(),
                measure: at_of(m),
                design: format!("one mean, Type-{ty}, null {}", tidy(null)),
                observed: format!("{} ± {} {}", g(x.mean), g(x.sd), m.unit),
                effect: diff,
                d: diff / x.sd,
                claimed_direction: diff < 0.0,
                n_normal: s.normal,
                n_runs: s.t_corrected,
                n_now: x.n,
            }
        })
        .collect()
}

/// The count of F3 whose label starts with `prefix`: (Type-I, Type-II).
fn f3_count(f: &Finding, prefix: &str) -> (usize, usize) {
    f.counts
        .iter()
        .find(|c| c.0.starts_with(prefix))
        .map(|c| (c.1, c.2))
        .unwrap_or_else(|| panic!("F3 has the count {prefix:?}"))
}

/// F3's proportions: between types (slip: I above II; opening: II above I) and the
/// majority rule per type.
fn f3_proportions(f: &Finding) -> Vec<PowerRow> {
    let (ni, nii) = f.cases;
    if ni == 0 || nii == 0 {
        return Vec::new();
    }
    let frac = |k: usize, n: usize| k as f64 / n as f64;
    let slip = f3_count(f, "slip (");
    let open = f3_count(f, "opening at the end");
    let mut rows = Vec::new();
    for (what, (ki, kii), claimed_ii_higher) in [
        (
            "runs that slip at the end (Type-I above Type-II)",
            slip,
            false,
        ),
        (
            "runs that open at the end (Type-II above Type-I)",
            open,
            true,
        ),
    ] {
        let (pi, pii) = (frac(ki, ni), frac(kii, nii));
        let n = stats::n_two_proportions(pi, pii, POWER_ALPHA, POWER_TARGET);
        let effect = if claimed_ii_higher {
            pii - pi
        } else {
            pi - pii
        };
        rows.push(PowerRow {
            finding: f.id.clone(),
            reading: f.reading.clone(),
            measure: what.into(),
            design: "two proportions".into(),
            observed: format!("I {ki}/{ni}, II {kii}/{nii}"),
            effect,
            d: f64::NAN,
            claimed_direction: effect > 0.0,
            n_normal: n,
            n_runs: ceil_u64(n),
            n_now: ni.min(nii),
        });
    }
    for (what, ty, k, n) in [
        ("majority of Type-I runs slip", "I", slip.0, ni),
        ("majority of Type-II runs open", "II", open.1, nii),
    ] {
        let p = frac(k, n);
        let need = stats::n_one_proportion(p, 0.5, POWER_ALPHA, POWER_TARGET);
        rows.push(PowerRow {
            finding: f.id.clone(),
            reading: f.reading.clone(),
            measure: what.into(),
            design: format!("one proportion, Type-{ty}, null 0.5"),
            observed: format!("{k}/{n}"),
            effect: p - 0.5,
            d: f64::NAN,
            claimed_direction: p > 0.5,
            n_normal: need,
            n_runs: ceil_u64(need),
            n_now: n,
        });
    }
    rows
}

/// The power table of F1-F3 over `findings` (every reading), in their order.
pub fn power_table(findings: &[Finding]) -> Vec<PowerRow> {
    let mut rows = Vec::new();
    for f in findings {
        match f.id.as_str() {
            "F1" => rows.extend(f.measures.iter().map(|m| two_means(f, m))),
            "F2" => {
                for (m, null) in f.measures.iter().zip([F2_LATERAL_NULL, F2_SHORTENING_NULL]) {
                    rows.extend(one_means(f, m, null));
                }
            }
            "F3" => {
                rows.extend(f.measures.iter().map(|m| two_means(f, m)));
                rows.extend(f3_proportions(f));
            }
            _ => {}
        }
    }
    rows
}

/// The equivalence tests of the between-type measures (F1, F3's dilatancy angle) whose
/// verdict is not resolved, at the findings' level and margin.
pub fn equivalence_table(findings: &[Finding], s: &FindingSettings) -> Vec<EquivalenceRow> {
    let mut rows = Vec::new();
    for f in findings.iter().filter(|f| f.id == "F1" || f.id == "F3") {
        for m in f.measures.iter().filter(|m| m.verdict == UNRESOLVED) {
            let margin = s.equivalence_margin * m.type_i.mean.abs();
            if let Some(t) = stats::tost_summary(&m.type_i, &m.type_ii, margin, s.alpha) {
                rows.push(EquivalenceRow {
                    finding: f.id.clone(),
                    reading: f.reading.clone(),
                    measure: at_of(m),
                    unit: m.unit.clone(),
                    margin_fraction: s.equivalence_margin,
                    tost: t,
                    type_i_mean: m.type_i.mean,
                });
            }
        }
    }
    rows
}

/// A setting as written (`0.5`, `90`): rounded to 1e-9, shortest form.
fn tidy(x: f64) -> f64 {
    libm::round(x * 1e9) / 1e9
}

fn n_cell(n: f64) -> String {
    if n.is_infinite() {
        "∞ (no effect)".into()
    } else {
        g(n)
    }
}

/// Per finding and reading: the largest t-corrected size among the measures whose
/// effect points the claimed way (the size at which every one of them has 80 % power),
/// and how many point the other way.
pub fn sizing(power: &[PowerRow]) -> Vec<(String, String, Option<u64>, usize)> {
    let mut out: Vec<(String, String, Option<u64>, usize)> = Vec::new();
    for r in power {
        let k = match out
            .iter()
            .position(|o| o.0 == r.finding && o.1 == r.reading)
        {
            Some(k) => k,
            None => {
                out.push((r.finding.clone(), r.reading.clone(), None, 0));
                out.len() - 1
            }
        };
        if r.claimed_direction {
            out[k].2 = out[k].2.max(r.n_runs);
        } else {
            out[k].3 += 1;
        }
    }
    out
}

fn sizing_md(power: &[PowerRow]) -> String {
    let mut md = String::from(
        "\nSize per finding: the largest t-corrected size among its measures that point \
         the claimed way, and the measures that point the other way (at their observed \
         effect more runs would make the contrary significant, not the claim).\n\n\
         | finding | reading | runs per type for 80 % power on every measure pointing the \
         claimed way | measures pointing the other way |\n| --- | --- | --- | --- |\n",
    );
    for (f, reading, n, other) in sizing(power) {
        let _ = writeln!(
            md,
            "| {f} | {reading} | {} | {other} |",
            n.map_or("–".into(), |n| n.to_string())
        );
    }
    md
}

/// The section "Power and equivalence" of a report (markdown), from the findings of
/// every reading and the study's settings; `dir` names the study folder in the command
/// that prints it.
pub fn section_md(findings: &[Finding], s: &FindingSettings, dir: &Path) -> String {
    let mut md = String::new();
    let power = power_table(findings);
    let _ = writeln!(
        md,
        "## Power and equivalence\n\n\
         Runs per type each measure of F1-F3 needs for {} % power at the effect this study \
         observed, two-sided at level {} (module doc of `study::power`): two means by the \
         normal approximation to Welch's test, n = (z₀.₉₇₅ + z₀.₈)² (s_I² + s_II²) / Δ², \
         and its t-corrected size; one mean against the claim's null, n = (z₀.₉₇₅ + \
         z₀.₈)² s² / Δ²; two proportions by the standard formula without continuity \
         correction; one proportion against 1/2 by its normal approximation. *claimed \
         way*: whether the observed effect points the way the paper claims (a size for an \
         effect the other way is the size that would make the contrary significant). \
         Printed by `backfill-creep study power {}`.\n",
        libm::round(POWER_TARGET * 100.0),
        POWER_ALPHA,
        dir.display()
    );
    md.push_str(
        "| finding | reading | measure | design | observed | effect | d | claimed way | \
         runs per type (normal) | runs per type (t-corrected) | runs per type now |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in &power {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.finding,
            r.reading,
            r.measure,
            r.design,
            r.observed,
            g(r.effect),
            g(r.d),
            if r.claimed_direction { "yes" } else { "no" },
            n_cell(r.n_normal),
            r.n_runs.map_or("–".into(), |n| n.to_string()),
            r.n_now
        );
    }
    md.push_str(&sizing_md(&power));
    let eq = equivalence_table(findings, s);
    let _ = writeln!(
        md,
        "\nEquivalence of the between-type measures that are *not resolved*: two one-sided \
         tests (TOST, Welch's standard error) of |mean(II) − mean(I)| < δ at level {}, \
         with the margin δ = {} × |Type-I mean| stated beforehand (`findings.\
         equivalence_margin`), and the bound X, the smallest margin the test accepts (the \
         far end of the {} % interval of the difference): *no difference larger than X*.\n",
        s.alpha,
        tidy(s.equivalence_margin),
        tidy(100.0 * (1.0 - 2.0 * s.alpha))
    );
    if eq.is_empty() {
        md.push_str("No between-type measure is not resolved.\n");
    } else {
        md.push_str(
            "| finding | reading | measure | unit | II − I | margin δ | TOST p | within δ | \
             no difference larger than X | X / Type-I mean |\n\
             | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for r in &eq {
            let t = &r.tost;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.finding,
                r.reading,
                r.measure,
                r.unit,
                g(t.diff),
                g(t.margin),
                g(t.p),
                if t.equivalent { "yes" } else { "no" },
                g(t.bound),
                g(t.bound / r.type_i_mean.abs())
            );
        }
    }
    md.push('\n');
    md
}

/// The findings of every reading of the study in `dir` from its `study.csv` (read typed;
/// nothing is rewritten), and the study.
pub fn findings_of_folder(dir: &Path) -> Result<(Study, Vec<Finding>)> {
    let study = super::load_folder(dir)?;
    let rows = table::read_csv(&dir.join("study.csv"))?;
    let mut found = Vec::new();
    for r in &study.spec.angle_from {
        found.extend(super::findings::evaluate(
            &rows,
            reading_label(*r),
            &study.spec.findings,
        ));
    }
    Ok((study, found))
}

/// `backfill-creep study power DIR`: the section "Power and equivalence" of the study in
/// `dir` (its study.toml and study.csv).
pub fn section_of_folder(dir: &Path) -> Result<String> {
    let (study, found) = findings_of_folder(dir)?;
    Ok(section_md(&found, &study.spec.findings, dir))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::Sample;

    fn sample(n: usize, mean: f64, sd: f64) -> Sample {
        Sample {
            n,
            mean,
            sd,
            ci_lo: f64::NAN,
            ci_hi: f64::NAN,
        }
    }

    fn measure(a: Sample, b: Sample, verdict: &str) -> Measure {
        Measure {
            name: "m".into(),
            at: "onset of instability".into(),
            unit: "mm".into(),
            type_i: a,
            type_ii: b,
            tests: Vec::new(),
            bootstrap: Vec::new(),
            verdict: verdict.into(),
        }
    }

    fn finding(id: &str, measures: Vec<Measure>, counts: Vec<(String, usize, usize)>) -> Finding {
        Finding {
            id: id.into(),
            claim: String::new(),
            reading: "axis".into(),
            measures,
            counts,
            cases: (10, 10),
            verdict: UNRESOLVED.into(),
            basis: String::new(),
        }
    }

    #[test]
    fn rows_follow_the_closed_forms() {
        let z2 = (1.959_963_984_540_054f64 + 0.841_621_233_572_914_3).powi(2);
        // F1: Δ = 1 between sds 1 and 2: n = z² (1 + 4) / 1 (the study's formula by hand).
        let f1 = finding(
            "F1",
            vec![measure(
                sample(10, 1.0, 1.0),
                sample(10, 2.0, 2.0),
                UNRESOLVED,
            )],
            Vec::new(),
        );
        // F2: Type-I mean 1.5 (sd 1) against the null 1: n = z² × 1 / 0.25, the wrong way.
        let f2 = finding(
            "F2",
            vec![
                measure(sample(10, 1.5, 1.0), sample(10, 0.5, 0.5), UNRESOLVED),
                measure(sample(10, 0.2, 0.1), sample(10, 0.2, 0.1), "reproduced"),
            ],
            Vec::new(),
        );
        // F3: slip 10/10 against 6/10, opening 0/10 against 0/10.
        let counts = vec![
            ("slip (|slip| >= |opening|) at the end".to_string(), 10, 6),
            ("opening at the end".to_string(), 0, 0),
            ("closing joint (opening < 0) at the end".to_string(), 1, 7),
        ];
        let f3 = finding(
            "F3",
            vec![measure(
                sample(10, 20.0, 10.0),
                sample(10, -20.0, 30.0),
                "contradicted",
            )],
            counts,
        );
        let rows = power_table(&[f1, f2, f3]);
        assert_eq!(rows.len(), 1 + 4 + 1 + 4);
        assert!((rows[0].n_normal - z2 * 5.0).abs() < 1e-9);
        assert!(rows[0].claimed_direction);
        assert!((rows[0].d - 1.0 / 2.5f64.sqrt()).abs() < 1e-15);
        assert!((rows[1].n_normal - z2 / 0.25).abs() < 1e-9);
        assert!(!rows[1].claimed_direction);
        assert_eq!(rows[1].design, "one mean, Type-I, null 1");
        assert!(rows[2].claimed_direction && (rows[2].effect + 0.5).abs() < 1e-15);
        // The shortening ratio against its null 0.5: Δ = −0.3, sd 0.1: z² / 9.
        assert!((rows[3].n_normal - z2 / 9.0).abs() < 1e-9);
        assert!(!rows[5].claimed_direction && (rows[5].effect + 40.0).abs() < 1e-12);
        // Slip 1 against 0.6 (14.46 by hand, stats' unit test); no opening in either.
        assert!((rows[6].n_normal - 14.46).abs() < 5e-3 && rows[6].n_runs == Some(15));
        assert!(rows[7].n_normal.is_infinite() && rows[7].n_runs.is_none());
        // Type-I's majority: 1 against 1/2: (z₀.₉₇₅ × 1/2)² / (1/4) = z₀.₉₇₅² = 3.84.
        assert!((rows[8].n_normal - 1.959_963_984_540_054f64.powi(2)).abs() < 1e-9);
        // Type-II's: 0 against 1/2, the same size, the other way.
        assert!((rows[9].n_normal - rows[8].n_normal).abs() < 1e-12);
        assert!(!rows[9].claimed_direction && rows[9].n_runs == Some(4));
    }

    #[test]
    fn only_unresolved_between_type_measures_are_bounded() {
        let f1 = finding(
            "F1",
            vec![
                measure(
                    sample(2, 1.0, 2f64.sqrt()),
                    sample(2, 2.0, 2f64.sqrt()),
                    UNRESOLVED,
                ),
                measure(sample(10, 1.0, 1.0), sample(10, 3.0, 1.0), "reproduced"),
            ],
            Vec::new(),
        );
        let s = FindingSettings {
            equivalence_margin: 3.0,
            ..FindingSettings::default()
        };
        let eq = equivalence_table(&[f1], &s);
        assert_eq!(eq.len(), 1);
        // The hand example of stats' TOST test (a = {0, 2}, b = {1, 3}): margin 3 × 1.
        let t = &eq[0].tost;
        assert!((t.p - (0.5 - 2f64.sqrt() / 4.0)).abs() < 1e-12);
        assert!((t.bound - (1.0 + 2f64.sqrt() * 0.9 / 0.095f64.sqrt())).abs() < 1e-9);
        let md = section_md(&[], &s, Path::new("x"));
        assert!(md.contains("No between-type measure is not resolved."));
    }
}

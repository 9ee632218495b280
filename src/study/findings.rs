//! The paper's findings F1-F5, evaluated over a study's cases by type, per joint-angle
//! reading.
//!
//! Common points: **onset** = the last equilibrium before failure (the onset of
//! instability; summary.json's `*_at_end`, `monitored_*`, `kinematics_at_last_equilibrium`)
//! and **end** = the end of the post-failure stage (`kinematics_at_end`, the last row of
//! rocks.csv). Only cases that failed enter the measures at these points.
//!
//! * **F1** Type-II monitored rocks move laterally more than Type-I's: the monitored
//!   rocks' mean outward lateral displacement (the paper's choice: the lower-half rocks
//!   that moved out most) at the onset and at the end, and the outcome-independent mean
//!   radial displacement of all lower-half rocks at both points. Statistic: Welch's t of
//!   mean(II) − mean(I), one-sided; bootstrap interval of the difference.
//! * **F2** the monitored rocks' axial displacement is small in both types: `|axial| /
//!   lateral` of the monitored rocks at the onset (small: the upper end of the 95 %
//!   interval of the mean below 1 in each type), and `|axial| / (ε_a H)` (relative to the
//!   specimen's shortening) reported beside it.
//! * **F3** failure mode per type from the joint kinematics at the end (slip if |slip| ≥
//!   |opening|, else opening or closing): counts of slip, opening and closing joints (opening < 0); the paper's
//!   reading is slip in Type-I and opening in Type-II. Welch's t on the dilatancy angle.
//! * **F4** three creep stages in every run (the rule of [`super::table::three_stages`]):
//!   counts.
//! * **F5** eq (7) beats eq (2) by AIC over the accelerating stage: ΔAIC = AIC(eq 2) −
//!   AIC(eq 7) per run, one-sample t of mean ΔAIC > 0 per type, bootstrap interval,
//!   counts of ΔAIC > 0.
//!
//! Verdicts at level `alpha`: a directional claim is **reproduced** when the one-sided
//! p-value is below alpha and the bootstrap interval excludes zero on the claimed side,
//! **contradicted** when the same holds in the other direction, otherwise **not
//! resolved** (the difference is within the seed-to-seed noise); **not evaluable** when
//! a group has fewer than two values.

use super::spec::FindingSettings;
use super::table::CaseRow;
use crate::stats::{self, Sample, TTest};
use serde::Serialize;

/// One measure of a finding, by type.
#[derive(Clone, Debug, Serialize)]
pub struct Measure {
    /// What is measured.
    pub name: String,
    /// The common point.
    pub at: String,
    /// Unit of the numbers (values scaled to it).
    pub unit: String,
    /// Type-I sample.
    pub type_i: Sample,
    /// Type-II sample.
    pub type_ii: Sample,
    /// Welch's t of mean(II) − mean(I) (for a between-type claim), or the one-sample
    /// test of the claim per type (F5: Type-I, Type-II).
    pub tests: Vec<(String, Option<TTest>)>,
    /// Bootstrap intervals (same order as `tests`).
    pub bootstrap: Vec<(String, Option<(f64, f64)>)>,
    /// The verdict on this measure.
    pub verdict: String,
}

/// One finding's evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct Finding {
    /// F1 ... F5.
    pub id: String,
    /// The paper's claim.
    pub claim: String,
    /// The reading of the joint angles (axis, horizontal).
    pub reading: String,
    /// Measures.
    pub measures: Vec<Measure>,
    /// Counts by type (F3, F4, F5): (label, Type-I count, Type-II count).
    pub counts: Vec<(String, usize, usize)>,
    /// Cases per type that entered (failed runs): (Type-I, Type-II).
    pub cases: (usize, usize),
    /// Overall verdict.
    pub verdict: String,
    /// How the verdict was reached.
    pub basis: String,
}

const REPRODUCED: &str = "reproduced";
const CONTRADICTED: &str = "contradicted";
const UNRESOLVED: &str = "not resolved";
const NOT_EVALUABLE: &str = "not evaluable";

fn directional(t: Option<TTest>, ci: Option<(f64, f64)>, alpha: f64) -> &'static str {
    match (t, ci) {
        (Some(t), Some((lo, hi))) => {
            if t.p_greater < alpha && lo > 0.0 {
                REPRODUCED
            } else if 1.0 - t.p_greater < alpha && hi < 0.0 {
                CONTRADICTED
            } else {
                UNRESOLVED
            }
        }
        _ => NOT_EVALUABLE,
    }
}

fn values(rows: &[&CaseRow], ty: &str, f: fn(&CaseRow) -> f64, scale: f64) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.specimen_type == ty)
        .map(|r| f(r) * scale)
        .filter(|v| v.is_finite())
        .collect()
}

/// A between-type measure: claim mean(II) > mean(I).
fn between(
    rows: &[&CaseRow],
    name: &str,
    at: &str,
    unit: &str,
    f: fn(&CaseRow) -> f64,
    scale: f64,
    s: &FindingSettings,
) -> Measure {
    let a = values(rows, "I", f, scale);
    let b = values(rows, "II", f, scale);
    let t = stats::welch(&a, &b);
    let ci = stats::bootstrap_diff(
        &a,
        &b,
        s.bootstrap_resamples as usize,
        s.bootstrap_seed,
        s.alpha,
    );
    Measure {
        name: name.into(),
        at: at.into(),
        unit: unit.into(),
        type_i: stats::sample(&a),
        type_ii: stats::sample(&b),
        verdict: directional(t, ci, s.alpha).into(),
        tests: vec![("Welch II − I".into(), t)],
        bootstrap: vec![("II − I".into(), ci)],
    }
}

/// A per-type measure: claim mean > mu0 (`greater`) or mean < mu0 in each type.
#[allow(clippy::too_many_arguments)]
fn per_type(
    rows: &[&CaseRow],
    name: &str,
    at: &str,
    unit: &str,
    f: fn(&CaseRow) -> f64,
    mu0: f64,
    greater: bool,
    s: &FindingSettings,
) -> Measure {
    let a = values(rows, "I", f, 1.0);
    let b = values(rows, "II", f, 1.0);
    let mut tests = Vec::new();
    let mut boots = Vec::new();
    let mut verdicts = Vec::new();
    for (label, x) in [("Type-I", &a), ("Type-II", &b)] {
        // The claim "below mu0" is the claim "greater" on the negated values.
        let y: Vec<f64> = x.iter().map(|v| if greater { *v } else { -*v }).collect();
        let m0 = if greater { mu0 } else { -mu0 };
        let t = stats::one_sample(&y, m0);
        let ci = stats::bootstrap_mean(
            &y,
            s.bootstrap_resamples as usize,
            s.bootstrap_seed,
            s.alpha,
        )
        .map(|(lo, hi)| (lo - m0, hi - m0));
        verdicts.push(directional(t, ci, s.alpha));
        // Report the interval of the mean itself.
        let ci_mean = ci.map(|(lo, hi)| {
            if greater {
                (lo + m0, hi + m0)
            } else {
                (-(hi + m0), -(lo + m0))
            }
        });
        tests.push((
            format!(
                "{label} one-sample, mean {} {mu0}",
                if greater { ">" } else { "<" }
            ),
            t,
        ));
        boots.push((format!("{label} mean"), ci_mean));
    }
    Measure {
        name: name.into(),
        at: at.into(),
        unit: unit.into(),
        type_i: stats::sample(&a),
        type_ii: stats::sample(&b),
        tests,
        bootstrap: boots,
        verdict: combine(&verdicts).into(),
    }
}

/// All reproduced: reproduced; any contradicted: contradicted; any not evaluable: not
/// evaluable; else not resolved.
fn combine(v: &[&str]) -> &'static str {
    if v.iter().all(|x| *x == REPRODUCED) {
        REPRODUCED
    } else if v.contains(&CONTRADICTED) {
        CONTRADICTED
    } else if v.contains(&NOT_EVALUABLE) {
        NOT_EVALUABLE
    } else {
        UNRESOLVED
    }
}

fn count(rows: &[&CaseRow], ty: &str, p: impl Fn(&CaseRow) -> bool) -> usize {
    rows.iter()
        .filter(|r| r.specimen_type == ty && p(r))
        .count()
}

/// F2's null of `|axial| / lateral` (the claim: below it).
pub const F2_LATERAL_NULL: f64 = 1.0;
/// F2's null of `|axial| / (ε_a H)` (the claim: below it).
pub const F2_SHORTENING_NULL: f64 = 0.5;

/// The common point "onset".
const ONSET: &str = "onset of instability (last equilibrium before failure)";
/// The common point "end".
const END: &str = "end of the post-failure stage";

/// F1-F5 over `rows` (the cases of one reading).
pub fn evaluate(all: &[CaseRow], reading: &str, s: &FindingSettings) -> Vec<Finding> {
    let rows: Vec<&CaseRow> = all
        .iter()
        .filter(|r| r.readings.split(';').any(|x| x == reading) && r.failed == 1)
        .collect();
    let n = (count(&rows, "I", |_| true), count(&rows, "II", |_| true));
    let g = Group {
        rows: &rows,
        reading,
        n,
        s,
    };
    vec![
        f1_lateral(&g),
        f2_axial_small(&g),
        f3_failure_mode(&g),
        f4_three_stages(all, reading, s),
        f5_eq7_beats_eq2(&g),
    ]
}

/// The failed cases of one reading, which F1, F2, F3 and F5 evaluate.
struct Group<'a> {
    /// The cases that failed.
    rows: &'a [&'a CaseRow],
    /// The reading of the joint angles.
    reading: &'a str,
    /// Cases per type: (Type-I, Type-II).
    n: (usize, usize),
    /// The findings' settings.
    s: &'a FindingSettings,
}

/// F1: Type-II monitored rocks move laterally more than Type-I's (failed runs).
fn f1_lateral(g: &Group) -> Finding {
    let (rows, reading, n, s) = (g.rows, g.reading, g.n, g.s);
    let m = vec![
        between(
            rows,
            "monitored rocks (paper's choice): mean outward lateral displacement",
            ONSET,
            "mm",
            |r| r.monitored_lateral_onset_m,
            1e3,
            s,
        ),
        between(
            rows,
            "all lower-half rocks (outcome-independent): mean outward radial displacement",
            ONSET,
            "mm",
            |r| r.lower_rocks_radial_onset_m,
            1e3,
            s,
        ),
        between(
            rows,
            "monitored rocks (paper's choice): mean outward lateral displacement",
            END,
            "mm",
            |r| r.monitored_lateral_end_m,
            1e3,
            s,
        ),
        between(
            rows,
            "all lower-half rocks (outcome-independent): mean outward radial displacement",
            END,
            "mm",
            |r| r.lower_rocks_radial_end_m,
            1e3,
            s,
        ),
    ];
    let v: Vec<&str> = m.iter().map(|x| x.verdict.as_str()).collect();
    Finding {
        id: "F1".into(),
        claim: "Type-II monitored rocks move laterally more than Type-I's".into(),
        reading: reading.into(),
        verdict: combine(&v).into(),
        basis: format!(
            "Welch's t (one-sided, II > I) and a bootstrap interval of the difference, at \
             level {}; reproduced only if every measure is",
            s.alpha
        ),
        measures: m,
        counts: Vec::new(),
        cases: n,
    }
}

/// F2: the monitored rocks' axial displacement is small (failed runs).
fn f2_axial_small(g: &Group) -> Finding {
    let (rows, reading, n, s) = (g.rows, g.reading, g.n, g.s);
    let m = vec![
        per_type(
            rows,
            "monitored rocks: |mean axial| / mean lateral displacement",
            ONSET,
            "ratio",
            |r| r.axial_over_lateral_onset,
            F2_LATERAL_NULL,
            false,
            s,
        ),
        per_type(
            rows,
            "monitored rocks: |mean axial| / specimen shortening (axial strain × height)",
            ONSET,
            "ratio",
            |r| r.axial_over_shortening_onset,
            F2_SHORTENING_NULL,
            false,
            s,
        ),
    ];
    Finding {
        id: "F2".into(),
        claim: "the monitored rocks' axial displacement is small in both types".into(),
        reading: reading.into(),
        verdict: m[0].verdict.clone(),
        basis: format!(
            "small: mean |axial| / lateral below 1 in each type (one-sample t, one-sided, \
             level {}, and the bootstrap interval below 1); the ratio to the shortening \
             (below 0.5) is reported beside it",
            s.alpha
        ),
        measures: m,
        counts: Vec::new(),
        cases: n,
    }
}

/// F3: the failure mode per type at the end (failed runs).
fn f3_failure_mode(g: &Group) -> Finding {
    let (rows, reading, n, s) = (g.rows, g.reading, g.n, g.s);
    let counts = vec![
        (
            "slip (|slip| >= |opening|) at the end".to_string(),
            count(rows, "I", |r| r.mode_end == "slip"),
            count(rows, "II", |r| r.mode_end == "slip"),
        ),
        (
            "opening at the end".to_string(),
            count(rows, "I", |r| r.mode_end == "opening"),
            count(rows, "II", |r| r.mode_end == "opening"),
        ),
        (
            "closing joint (opening < 0) at the end".to_string(),
            count(rows, "I", |r| r.opening_end_m < 0.0),
            count(rows, "II", |r| r.opening_end_m < 0.0),
        ),
        (
            "slip at the onset".to_string(),
            count(rows, "I", |r| r.mode_onset == "slip"),
            count(rows, "II", |r| r.mode_onset == "slip"),
        ),
    ];
    let i_slip = 2 * counts[0].1 > n.0;
    let ii_open = 2 * counts[1].2 > n.1;
    let m = vec![between(
        rows,
        "dilatancy angle atan2(opening, |slip|)",
        END,
        "deg",
        |r| r.dilatancy_end_deg,
        1.0,
        s,
    )];
    let verdict = if n.0 == 0 || n.1 == 0 {
        NOT_EVALUABLE
    } else if i_slip && ii_open {
        REPRODUCED
    } else {
        "not reproduced"
    };
    Finding {
        id: "F3".into(),
        claim: "failure mode: slip along the joint in Type-I, opening (tension) in Type-II".into(),
        reading: reading.into(),
        verdict: verdict.into(),
        basis: "majority of Type-I runs slip and majority of Type-II runs open at the end \
                of the post-failure stage (counts); Welch's t on the dilatancy angle \
                (II > I) reported beside it"
            .into(),
        measures: m,
        counts,
        cases: n,
    }
}

/// F4: three creep stages, over every run of the reading (failed or not).
fn f4_three_stages(all: &[CaseRow], reading: &str, s: &FindingSettings) -> Finding {
    let all_r: Vec<&CaseRow> = all
        .iter()
        .filter(|r| r.readings.split(';').any(|x| x == reading))
        .collect();
    let na = (count(&all_r, "I", |_| true), count(&all_r, "II", |_| true));
    let three = (
        count(&all_r, "I", |r| r.three_stages == 1),
        count(&all_r, "II", |r| r.three_stages == 1),
    );
    let m = vec![
        per_type(
            &all_r,
            "mean strain rate of the first fifth / slowest bin",
            "creep curve to the onset",
            "ratio",
            |r| r.early_over_min,
            2.0,
            true,
            s,
        ),
        per_type(
            &all_r,
            "mean strain rate of the last fifth / slowest bin",
            "creep curve to the onset",
            "ratio",
            |r| r.late_over_min,
            2.0,
            true,
            s,
        ),
    ];
    Finding {
        id: "F4".into(),
        claim: "three creep stages (decelerating, steady, accelerating) in every run".into(),
        reading: reading.into(),
        verdict: if na.0 + na.1 == 0 {
            NOT_EVALUABLE
        } else if three.0 == na.0 && three.1 == na.1 {
            REPRODUCED
        } else {
            "not reproduced"
        }
        .into(),
        basis: "every run shows three stages by the rule: first- and last-fifth mean rates \
                both above twice the slowest of 20 bins (VALIDATION C2)"
            .into(),
        measures: m,
        counts: vec![
            ("runs".into(), na.0, na.1),
            ("runs with three stages".into(), three.0, three.1),
        ],
        cases: na,
    }
}

/// F5: eq (7) beats eq (2) by AIC over the accelerating stage (failed runs).
fn f5_eq7_beats_eq2(g: &Group) -> Finding {
    let (rows, reading, n, s) = (g.rows, g.reading, g.n, g.s);
    let m = vec![per_type(
        rows,
        "ΔAIC = AIC(eq 2) − AIC(eq 7) over the accelerating stage",
        "accelerating stage of the creep curve",
        "AIC units",
        |r| r.delta_aic_acc,
        0.0,
        true,
        s,
    )];
    let counts = vec![
        (
            "ΔAIC > 0 (eq 7 better)".to_string(),
            count(rows, "I", |r| r.delta_aic_acc > 0.0),
            count(rows, "II", |r| r.delta_aic_acc > 0.0),
        ),
        (
            "ΔAIC > 10 (strong evidence)".to_string(),
            count(rows, "I", |r| r.delta_aic_acc > 10.0),
            count(rows, "II", |r| r.delta_aic_acc > 10.0),
        ),
        (
            "both fits present".to_string(),
            count(rows, "I", |r| r.delta_aic_acc.is_finite()),
            count(rows, "II", |r| r.delta_aic_acc.is_finite()),
        ),
    ];
    Finding {
        id: "F5".into(),
        claim: "eq (7) describes the accelerating stage better than eq (2) (AIC)".into(),
        reading: reading.into(),
        verdict: m[0].verdict.clone(),
        basis: format!(
            "one-sample t of mean ΔAIC > 0 in each type (one-sided, level {}) and the \
             bootstrap interval above 0",
            s.alpha
        ),
        measures: m,
        counts,
        cases: n,
    }
}

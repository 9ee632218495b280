//! The joint-angle sweep's analysis (issue 29, points 2 and 5), for a study with three or
//! more joint angles: per angle the failure modes, the rock displacements, ln t_f and
//! the joint's mechanism (`mechanism.csv`); the transition angle of the mode; trends
//! against the angle.
//!
//! * **Transition.** `P(opening)` against the joint angle from the axis by Firth's
//!   logistic regression ([`crate::stats::logistic`]), at the onset and at the end of
//!   the run, the 50 % angle with its 95 % profile-likelihood interval, compared with
//!   the paper's 58° (its §2.1 boundary between slip and tensile instability) under both
//!   readings of the paper's angles: 58° from the axis, or 58° from the horizontal
//!   (32° from the axis).
//! * **Trends.** `y = a_seed + b θ + e` over the cases, the seed as a block: every seed
//!   is run at every angle, so with a balanced design the random-intercept (mixed)
//!   estimate of `b` is the within-seed estimate (the seed means of θ are all equal),
//!   and its standard error is the within-seed residual's, with `N − S − 1` degrees of
//!   freedom. The pooled least-squares line (seeds ignored) is given beside it, with
//!   the intraclass correlation of its residuals by seed (one-way ANOVA,
//!   `(MSB − MSW)/(MSB + (k − 1) MSW)`): where the seed's specimens are correlated across
//!   angles the within-seed standard error is the smaller, and it is the one reported.
//!   With an unbalanced set (unfinished cases), the within-seed estimate is still
//!   unbiased; its standard error is the fixed-effects one.

use super::mechanism::MechanismRow;
use super::table::CaseRow;
use crate::stats::{self, logistic};
use serde::Serialize;
use std::collections::BTreeMap;

/// The paper's boundary angle, degrees (its §2.1; from the axis or from the horizontal).
pub const PAPER_BOUNDARY_DEG: f64 = 58.0;

/// One angle's numbers.
#[derive(Clone, Debug, Serialize)]
pub struct AngleSummary {
    /// Joint angle from the axis, degrees.
    pub angle_deg: f64,
    /// Finished cases.
    pub n: usize,
    /// Cases whose mode at the onset is opening.
    pub opening_onset: usize,
    /// At the end of the run.
    pub opening_end: usize,
    /// Slip at the onset.
    pub slip_onset: usize,
    /// ln t_f over the failed cases.
    pub ln_tf: stats::Sample,
    /// Monitored rocks' lateral displacement at the onset, mm.
    pub monitored_lateral_onset_mm: stats::Sample,
    /// Lower-half rocks' radial displacement at the onset, mm.
    pub lower_radial_onset_mm: stats::Sample,
    /// At the end, mm.
    pub lower_radial_end_mm: stats::Sample,
    /// Joint normal stress over `σ sin²θ` at the onset.
    pub sigma_n_onset_over_uniaxial: stats::Sample,
    /// Rock contacts across the joint at the onset.
    pub rock_contacts_onset: stats::Sample,
    /// Share of tension among the joint band's cracks up to the onset.
    pub joint_band_tension_share_onset: stats::Sample,
}

/// The mode's transition at one moment (onset or end).
#[derive(Clone, Debug, Serialize)]
pub struct Transition {
    /// `onset` or `end`.
    pub at: String,
    /// Cases fitted.
    pub n: usize,
    /// Opening cases.
    pub opening: usize,
    /// The fit's 50 % angle from the axis, its interval ends (None: open), and whether
    /// the outcomes were separated.
    pub x50_deg: Option<f64>,
    /// Lower end.
    pub x50_low_deg: Option<f64>,
    /// Upper end.
    pub x50_high_deg: Option<f64>,
    /// Logit slope per degree.
    pub slope_per_deg: Option<f64>,
    /// Complete separation.
    pub separated: bool,
}

impl Transition {
    /// Whether `deg` (from the axis) lies in the 95 % interval (None without a fit).
    pub fn contains(&self, deg: f64) -> Option<bool> {
        self.x50_deg?;
        Some(
            self.x50_low_deg.is_none_or(|l| l <= deg) && self.x50_high_deg.is_none_or(|h| deg <= h),
        )
    }
}

/// A trend against the angle.
#[derive(Clone, Debug, Serialize)]
pub struct Trend {
    /// What.
    pub measure: String,
    /// Cases used.
    pub n: usize,
    /// Seeds.
    pub seeds: usize,
    /// Within-seed slope per degree.
    pub slope: f64,
    /// Its standard error.
    pub se: f64,
    /// Degrees of freedom.
    pub df: f64,
    /// Two-sided p of slope 0.
    pub p: f64,
    /// The pooled line's slope and standard error (seeds ignored).
    pub pooled_slope: f64,
    /// Its standard error.
    pub pooled_se: f64,
    /// Intraclass correlation of the pooled residuals by seed (0 when negative).
    pub icc: f64,
}

/// The sweep's analysis.
#[derive(Clone, Debug, Serialize)]
pub struct SweepAnalysis {
    /// Per angle, ascending.
    pub angles: Vec<AngleSummary>,
    /// At the onset and at the end.
    pub transitions: Vec<Transition>,
    /// Trends.
    pub trends: Vec<Trend>,
}

/// Within-seed (block) regression of `y` on `x` with seeds `s`; None with fewer than
/// two points more than seeds + 1, or no spread of x within seeds.
pub fn within_seed_trend(measure: &str, pts: &[(u64, f64, f64)]) -> Option<Trend> {
    let pts: Vec<(u64, f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| p.1.is_finite() && p.2.is_finite())
        .collect();
    let mut by: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for &(s, x, y) in &pts {
        by.entry(s).or_default().push((x, y));
    }
    let n = pts.len();
    let seeds = by.len();
    if n < seeds + 3 {
        return None;
    }
    let (mut sxx, mut sxy) = (0.0, 0.0);
    let mut dem: Vec<(f64, f64)> = Vec::with_capacity(n);
    for v in by.values() {
        let mx = v.iter().map(|p| p.0).sum::<f64>() / v.len() as f64;
        let my = v.iter().map(|p| p.1).sum::<f64>() / v.len() as f64;
        for &(x, y) in v {
            sxx += (x - mx) * (x - mx);
            sxy += (x - mx) * (y - my);
            dem.push((x - mx, y - my));
        }
    }
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let df = (n - seeds - 1) as f64;
    let rss: f64 = dem.iter().map(|(x, y)| (y - b * x).powi(2)).sum();
    let se = libm::sqrt(rss / df / sxx);
    let t = b / se;
    let c = stats::t_cdf(t, df);
    let p = 2.0 * c.min(1.0 - c);
    let line = stats::fit_line(&pts.iter().map(|p| (p.1, p.2)).collect::<Vec<_>>())?;
    // ICC of the pooled residuals by seed.
    let mut groups: Vec<Vec<f64>> = by
        .values()
        .map(|v| {
            v.iter()
                .map(|&(x, y)| y - (line.intercept + line.slope * x))
                .collect()
        })
        .collect();
    groups.retain(|g| !g.is_empty());
    let k = n as f64 / groups.len() as f64;
    let grand = groups.iter().flatten().sum::<f64>() / n as f64;
    let ssb: f64 = groups
        .iter()
        .map(|g| g.len() as f64 * (g.iter().sum::<f64>() / g.len() as f64 - grand).powi(2))
        .sum();
    let ssw: f64 = groups
        .iter()
        .map(|g| {
            let m = g.iter().sum::<f64>() / g.len() as f64;
            g.iter().map(|v| (v - m).powi(2)).sum::<f64>()
        })
        .sum();
    let msb = ssb / (groups.len() as f64 - 1.0).max(1.0);
    let msw = ssw / (n as f64 - groups.len() as f64).max(1.0);
    let icc = ((msb - msw) / (msb + (k - 1.0) * msw)).max(0.0);
    Some(Trend {
        measure: measure.into(),
        n,
        seeds,
        slope: b,
        se,
        df,
        p,
        pooled_slope: line.slope,
        pooled_se: line.slope_se,
        icc: if icc.is_finite() { icc } else { 0.0 },
    })
}

fn transition(rows: &[CaseRow], at: &str) -> Transition {
    fn pick<'a>(r: &'a CaseRow, at: &str) -> &'a str {
        if at == "onset" {
            &r.mode_onset
        } else {
            &r.mode_end
        }
    }
    let x: Vec<f64> = rows.iter().map(|r| r.joint_angle_axis_deg).collect();
    let y: Vec<bool> = rows.iter().map(|r| pick(r, at) == "opening").collect();
    let f = logistic::fit(&x, &y);
    Transition {
        at: at.into(),
        n: rows.len(),
        opening: y.iter().filter(|v| **v).count(),
        x50_deg: f.map(|f| f.x50),
        x50_low_deg: f.and_then(|f| f.x50_low),
        x50_high_deg: f.and_then(|f| f.x50_high),
        slope_per_deg: f.map(|f| f.b1),
        separated: f.is_some_and(|f| f.separated),
    }
}

/// The analysis of a sweep's rows and mechanism rows (one resolution and stress; the
/// rows of every type together: the angle, not the label, sets the layout).
pub fn analyse(rows: &[CaseRow], mech: &[MechanismRow]) -> SweepAnalysis {
    let mut angles: Vec<f64> = rows.iter().map(|r| r.joint_angle_axis_deg).collect();
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    let mech_of = |case: &str| mech.iter().find(|m| m.case == case);
    let per: Vec<AngleSummary> = angles
        .iter()
        .map(|&a| {
            let rs: Vec<&CaseRow> = rows
                .iter()
                .filter(|r| r.joint_angle_axis_deg == a)
                .collect();
            let ms: Vec<&MechanismRow> = rs.iter().filter_map(|r| mech_of(&r.case)).collect();
            let s = |f: &dyn Fn(&CaseRow) -> f64| {
                stats::sample(
                    &rs.iter()
                        .map(|r| f(r))
                        .filter(|v| v.is_finite())
                        .collect::<Vec<_>>(),
                )
            };
            let sm = |f: &dyn Fn(&MechanismRow) -> f64| {
                stats::sample(
                    &ms.iter()
                        .map(|m| f(m))
                        .filter(|v| v.is_finite())
                        .collect::<Vec<_>>(),
                )
            };
            AngleSummary {
                angle_deg: a,
                n: rs.len(),
                opening_onset: rs.iter().filter(|r| r.mode_onset == "opening").count(),
                opening_end: rs.iter().filter(|r| r.mode_end == "opening").count(),
                slip_onset: rs.iter().filter(|r| r.mode_onset == "slip").count(),
                ln_tf: s(&|r| r.ln_failure_time),
                monitored_lateral_onset_mm: s(&|r| r.monitored_lateral_onset_m * 1e3),
                lower_radial_onset_mm: s(&|r| r.lower_rocks_radial_onset_m * 1e3),
                lower_radial_end_mm: s(&|r| r.lower_rocks_radial_end_m * 1e3),
                sigma_n_onset_over_uniaxial: sm(&|m| m.sigma_n_onset_over_uniaxial),
                rock_contacts_onset: sm(&|m| m.rock_contacts_onset),
                joint_band_tension_share_onset: sm(&|m| {
                    let t = m.joint_band_tension_onset;
                    t / (t + m.joint_band_shear_onset)
                }),
            }
        })
        .collect();
    let trend = |name: &str, f: &dyn Fn(&CaseRow) -> f64| {
        within_seed_trend(
            name,
            &rows
                .iter()
                .map(|r| (r.seed, r.joint_angle_axis_deg, f(r)))
                .collect::<Vec<_>>(),
        )
    };
    let trends = [
        trend("ln t_f", &|r| r.ln_failure_time),
        trend(
            "monitored rocks' lateral displacement at the onset (mm)",
            &|r| r.monitored_lateral_onset_m * 1e3,
        ),
        trend(
            "monitored rocks' lateral displacement at the end (mm)",
            &|r| r.monitored_lateral_end_m * 1e3,
        ),
        trend(
            "lower-half rocks' radial displacement at the onset (mm)",
            &|r| r.lower_rocks_radial_onset_m * 1e3,
        ),
        trend(
            "lower-half rocks' radial displacement at the end (mm)",
            &|r| r.lower_rocks_radial_end_m * 1e3,
        ),
    ]
    .into_iter()
    .flatten()
    .collect();
    SweepAnalysis {
        angles: per,
        transitions: vec![transition(rows, "onset"), transition(rows, "end")],
        trends,
    }
}

fn cell(x: Option<f64>) -> String {
    x.map_or("open".into(), super::number::g)
}

fn mean_sd(s: &stats::Sample) -> String {
    if s.n == 0 {
        "–".into()
    } else if s.n == 1 {
        super::number::g(s.mean)
    } else {
        format!("{} ± {}", super::number::g(s.mean), super::number::g(s.sd))
    }
}

/// The report's section "Joint-angle sweep".
pub fn section_md(a: &SweepAnalysis) -> String {
    use std::fmt::Write as _;
    let mut md = String::from(
        "## Joint-angle sweep\n\n\
         ![mode against angle](reproduction-figures/mode_angle.svg)\n\n\
         ![rock displacement against angle](reproduction-figures/displacement_angle.svg)\n\n\
         ![joint normal stress against angle](reproduction-figures/joint_stress_angle.svg)\n\n\
         ![ln t_f against angle](reproduction-figures/ln_tf_angle.svg)\n\n\
         Per joint angle from the axis (mean ± sd over seeds; displacements in mm, outward \
         positive; σ_n/σ sin²θ: the joint's normal stress from the forces crossing it over \
         its uniaxial value; tension share: of the joint band's cracks up to the onset):\n\n\
         | angle | cases | opening at onset | slip at onset | opening at end | ln t_f | \
         monitored lateral, onset | lower-half radial, onset | lower-half radial, end | \
         σ_n/σ sin²θ, onset | rock contacts across, onset | tension share |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for s in &a.angles {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            super::number::g(s.angle_deg),
            s.n,
            s.opening_onset,
            s.slip_onset,
            s.opening_end,
            mean_sd(&s.ln_tf),
            mean_sd(&s.monitored_lateral_onset_mm),
            mean_sd(&s.lower_radial_onset_mm),
            mean_sd(&s.lower_radial_end_mm),
            mean_sd(&s.sigma_n_onset_over_uniaxial),
            mean_sd(&s.rock_contacts_onset),
            mean_sd(&s.joint_band_tension_share_onset),
        );
    }
    md.push_str(
        "\nTransition of the mode (Firth logistic regression of P(opening) on the angle; 95 % \
         profile-likelihood interval of the 50 % angle, `open` where the profile does not \
         close within the search range), against the paper's 58° read from the axis and \
         from the horizontal (32° from the axis):\n\n\
         | at | cases | opening | 50 % angle from the axis | 95 % interval | slope (logit/deg) \
         | separated | 58° from the axis inside | 32° from the axis inside |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let yn = |b: Option<bool>| b.map_or("–", |b| if b { "yes" } else { "no" });
    for t in &a.transitions {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | [{}, {}] | {} | {} | {} | {} |",
            t.at,
            t.n,
            t.opening,
            t.x50_deg.map_or("no fit".into(), super::number::g),
            cell(t.x50_low_deg),
            cell(t.x50_high_deg),
            t.slope_per_deg.map_or("–".into(), super::number::g),
            if t.separated { "yes" } else { "no" },
            yn(t.contains(PAPER_BOUNDARY_DEG)),
            yn(t.contains(90.0 - PAPER_BOUNDARY_DEG)),
        );
    }
    md.push_str(
        "\nTrends against the angle (per degree; within-seed regression, the seed as a \
         block, which with every seed at every angle is the random-intercept estimate; the \
         pooled line and the intraclass correlation of its residuals by seed beside it):\n\n\
         | measure | cases | seeds | slope | se | p | pooled slope | pooled se | ICC |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for t in &a.trends {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            t.measure,
            t.n,
            t.seeds,
            super::number::g(t.slope),
            super::number::g(t.se),
            super::number::g(t.p),
            super::number::g(t.pooled_slope),
            super::number::g(t.pooled_se),
            super::number::g(t.icc),
        );
    }
    md.push('\n');
    md
}

/// The sweep's figures into `figs`.
pub fn figures(
    a: &SweepAnalysis,
    rows: &[CaseRow],
    mech: &[MechanismRow],
    figs: &std::path::Path,
) -> crate::error::Result<()> {
    use crate::io::output::plot::{self, Series};
    let frac = |f: &dyn Fn(&AngleSummary) -> usize| -> Vec<(f64, f64)> {
        a.angles
            .iter()
            .map(|s| (s.angle_deg, f(s) as f64 / s.n.max(1) as f64))
            .collect()
    };
    let (lo, hi) = a
        .angles
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
            (l.min(s.angle_deg), h.max(s.angle_deg))
        });
    let curve = |t: &Transition| -> Option<Series> {
        let (x50, b1) = (t.x50_deg?, t.slope_per_deg?);
        let pts = (0..=100)
            .map(|k| {
                let x = lo + (hi - lo) * k as f64 / 100.0;
                (x, 1.0 / (1.0 + libm::exp(-b1 * (x - x50))))
            })
            .collect();
        Some(Series::new(
            format!(
                "Firth fit at the {}: 50 % at {}°",
                t.at,
                super::number::g(x50)
            ),
            pts,
        ))
    };
    plot::scatter_with_lines(
        &figs.join("mode_angle.svg"),
        "Failure mode against the joint angle",
        "joint angle from the axis (deg)",
        "fraction of runs opening",
        &[
            Series::new("opening at the onset", frac(&|s| s.opening_onset)),
            Series::new("opening at the end", frac(&|s| s.opening_end)),
        ],
        &a.transitions.iter().filter_map(curve).collect::<Vec<_>>(),
    )?;
    let pts = |f: &dyn Fn(&CaseRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|r| (r.joint_angle_axis_deg, f(r)))
            .collect()
    };
    plot::scatter(
        &figs.join("displacement_angle.svg"),
        "Rock displacement against the joint angle (every run)",
        "joint angle from the axis (deg)",
        "outward displacement (mm)",
        &[
            Series::new(
                "monitored rocks, onset",
                pts(&|r| r.monitored_lateral_onset_m * 1e3),
            ),
            Series::new(
                "lower-half rocks, onset",
                pts(&|r| r.lower_rocks_radial_onset_m * 1e3),
            ),
            Series::new(
                "lower-half rocks, end",
                pts(&|r| r.lower_rocks_radial_end_m * 1e3),
            ),
        ],
    )?;
    plot::scatter(
        &figs.join("ln_tf_angle.svg"),
        "Time to failure against the joint angle (every failed run)",
        "joint angle from the axis (deg)",
        "ln (t_f / 1 s)",
        &[Series::new("ln t_f", pts(&|r| r.ln_failure_time))],
    )?;
    let mp = |f: &dyn Fn(&MechanismRow) -> f64| -> Vec<(f64, f64)> {
        mech.iter()
            .map(|m| (m.joint_angle_axis_deg, f(m)))
            .collect()
    };
    plot::scatter(
        &figs.join("joint_stress_angle.svg"),
        "Joint normal stress over its uniaxial value σ sin²θ",
        "joint angle from the axis (deg)",
        "σ_n / (σ sin²θ)",
        &[
            Series::new("end of loading", mp(&|m| m.sigma_n_load_over_uniaxial)),
            Series::new("onset", mp(&|m| m.sigma_n_onset_over_uniaxial)),
        ],
    )
}

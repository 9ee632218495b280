//! A laboratory creep record for `calibrate-psc --lab FILE` (issue 31, point 2): tests at
//! one or more stresses with their times to failure, the lab's static-fatigue line, and
//! the PSC parameters (β₂, and β₁ from two stresses on) that put the simulated
//! specimen's line on it.
//!
//! # The file
//! CSV with a header; one row per test. Columns (others are ignored):
//! `time_to_failure_s` (> 0, finite), and either `stress_fraction` (of the lab UCS, in
//! (0, 1)) or both `stress_pa` and `ucs_pa` (> 0, the stress below the UCS). Fractions
//! are what carries over to the model: its stages are fractions of each specimen's own
//! UCS.
//!
//! # The lab's line
//! Ordinary least squares of `ln t_f` on the stress fraction `ρ` over the tests
//! ([`crate::stats::fit_line`]): `ln t_f = A + B ρ`, with the 95 % interval of B from
//! the t distribution (n − 2 degrees of freedom), and the 95 % confidence band of the
//! line, `ŷ(ρ) ± t √(var a + ρ² var b + 2ρ cov ab)`.
//!
//! # The two parameters from a grid at every lab fraction (Potyondy 2007, eq. 12-13)
//! A bond under a frozen stress ratio fails after `t = ΔD/(β₁ e^{β₂ σ̄/σ̄_c})`, so at a
//! fixed applied fraction `ρ_i` the specimen's `ln t_f` is close to linear in β₂ (the
//! β₂ grid shows how close), and β₁ multiplies every rate, so `t_f ∝ 1/β₁` exactly at
//! fixed β₂ (psc05, CS10). A grid at each lab fraction, run at Table 1's β₁⁰, gives
//! `ln t_f(ρ_i, β₂) = a_i + b_i β₂`, and the model is
//!
//! ```text
//! ln t_f(ρ_i) = a_i + b_i β₂ + c,     c = ln(β₁⁰/β₁).
//! ```
//!
//! β₂ and `c` follow by ordinary least squares of the lab tests' `ln t_j − a_i` on the
//! design `[b_i, 1]` (each test a row, so a fraction weighs by its tests):
//! `θ = (XᵀX)⁻¹ Xᵀ z`. With two fractions the fit is exact. Nothing is assumed about how
//! `a_i` and `b_i` (−b_i is the effective bond stress ratio of the bonds that decide
//! failure) depend on ρ: an earlier form took `b_i ∝ ρ_i` and `a_i` constant (a linear
//! network with frozen stresses), and the worked example showed the model's line twice as
//! steep as that form predicted (VALIDATION, "The worked example").
//!
//! Standard errors by the delta method, the lab scatter and the grid fits independent:
//! - the lab: `σ² (XᵀX)⁻¹`, σ² the residual variance over `n − 2` degrees of freedom
//!   (none with two tests, where the fit is exact): it holds the lab scatter and any
//!   misfit of the model's shape to the lab's;
//! - each fraction's grid fit (covariance Σ_i of `(a_i, b_i)`): `J_i Σ_i J_iᵀ`, with
//!   `∂θ/∂a_i = −M Xᵀ1_i` and `∂θ/∂b_i = M ([R_i, 0]ᵀ − θ₀ Xᵀ1_i)`, `M = (XᵀX)⁻¹`,
//!   `1_i` the indicator of fraction i's tests and `R_i` the sum of their residuals.
//!
//! The ln β₁ factor reported is `ln(β₁/β₁⁰) = −c`. With one stress (or one distinct
//! fraction) only β₂ is fitted (the grid inverted at the lab time, β₁ stays).

use crate::error::{Error, Result};
pub use crate::results::calibration::{FractionFit, LabLine, LabTest, PscFromLab};
use crate::stats::{LineFit, fit_line, t_quantile};
use std::path::Path;

/// A lab CSV file (`#` comments, cells trimmed) and its header; errors name the file.
/// Shared with [`super::curve::load`].
pub(super) fn open_table(path: &Path) -> Result<(csv::Reader<std::fs::File>, csv::StringRecord)> {
    let bad = |field: &str, message: String| Error::Scenario {
        file: path.display().to_string(),
        field: field.into(),
        message,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| bad("", format!("cannot be read as CSV: {e}")))?;
    let header = rd
        .headers()
        .map_err(|e| bad("header", e.to_string()))?
        .clone();
    Ok((rd, header))
}

/// Read a lab creep file (module doc); errors name the file, the row and the column.
pub fn load(path: &Path) -> Result<Vec<LabTest>> {
    let file = path.display().to_string();
    let bad = |field: String, message: String| Error::Scenario {
        file: file.clone(),
        field,
        message,
    };
    let (mut rd, header) = open_table(path)?;
    let col = |name: &str| header.iter().position(|h| h == name);
    let t_col = col("time_to_failure_s").ok_or_else(|| {
        bad(
            "header".into(),
            "no column time_to_failure_s; accepted: time_to_failure_s with stress_fraction, \
             or with stress_pa and ucs_pa"
                .into(),
        )
    })?;
    let frac_col = col("stress_fraction");
    let (s_col, u_col) = (col("stress_pa"), col("ucs_pa"));
    if frac_col.is_none() && (s_col.is_none() || u_col.is_none()) {
        return Err(bad(
            "header".into(),
            "no stress column; accepted: stress_fraction, or stress_pa and ucs_pa".into(),
        ));
    }
    let mut tests = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let row = k + 2; // the header is line 1
        let rec = rec.map_err(|e| bad(format!("row {row}"), e.to_string()))?;
        let num = |c: usize, name: &str| -> Result<f64> {
            let s = rec.get(c).unwrap_or("");
            s.parse::<f64>().map_err(|_| {
                bad(
                    format!("row {row}, {name}"),
                    format!("`{s}` is not a number"),
                )
            })
        };
        let t = num(t_col, "time_to_failure_s")?;
        if !(t.is_finite() && t > 0.0) {
            return Err(bad(
                format!("row {row}, time_to_failure_s"),
                format!("{t} is out of range; accepted: > 0 s, finite"),
            ));
        }
        let (rho, name) = match frac_col {
            Some(c) => (num(c, "stress_fraction")?, "stress_fraction"),
            None => {
                let s = num(s_col.expect("checked"), "stress_pa")?;
                let u = num(u_col.expect("checked"), "ucs_pa")?;
                if !(u.is_finite() && u > 0.0) {
                    return Err(bad(
                        format!("row {row}, ucs_pa"),
                        format!("{u} is out of range; accepted: > 0 Pa, finite"),
                    ));
                }
                (s / u, "stress_pa / ucs_pa")
            }
        };
        if !(rho > 0.0 && rho < 1.0) {
            return Err(bad(
                format!("row {row}, {name}"),
                format!("{rho} is out of range; accepted: a stress fraction in (0, 1)"),
            ));
        }
        tests.push(LabTest {
            stress_fraction: rho,
            time_to_failure_s: t,
        });
    }
    if tests.is_empty() {
        return Err(bad(
            "".into(),
            "holds no test; accepted: one row or more".into(),
        ));
    }
    Ok(tests)
}

/// The distinct fractions of `tests`, sorted.
pub fn fractions(tests: &[LabTest]) -> Vec<f64> {
    let mut f: Vec<f64> = tests.iter().map(|t| t.stress_fraction).collect();
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// The lab line of `tests` (none below two distinct fractions).
pub fn lab_line(tests: &[LabTest]) -> Option<LabLine> {
    if fractions(tests).len() < 2 {
        return None;
    }
    let pts: Vec<(f64, f64)> = tests
        .iter()
        .map(|t| (t.stress_fraction, t.time_to_failure_s.ln()))
        .collect();
    let fit = fit_line(&pts)?;
    let q = t_quantile(0.975, fit.n as f64 - 2.0);
    let slope_interval =
        (fit.n > 2).then_some((fit.slope - q * fit.slope_se, fit.slope + q * fit.slope_se));
    // The band of the mean line: ŷ ± q √(var a + ρ² var b + 2ρ cov ab).
    let f = fractions(tests);
    let (lo, hi) = (f[0], f[f.len() - 1]);
    let band = if fit.n > 2 {
        (0..=20)
            .map(|k| {
                let x = lo + (hi - lo) * k as f64 / 20.0;
                let [va, cab, vb] = fit.covariance;
                let h = q * (va + x * x * vb + 2.0 * x * cab).max(0.0).sqrt();
                let y = fit.intercept + fit.slope * x;
                (x, y - h, y + h)
            })
            .collect()
    } else {
        Vec::new()
    };
    Some(LabLine {
        fit,
        slope_interval,
        band,
    })
}

/// The reference fraction and the lab time there: the middle distinct fraction (the
/// lower of the two middle ones), and the lab line's value there (with one fraction,
/// the geometric mean of its times).
pub fn reference(tests: &[LabTest]) -> (f64, f64) {
    let f = fractions(tests);
    let r = f[(f.len() - 1) / 2];
    match lab_line(tests) {
        Some(l) => (r, (l.fit.intercept + l.fit.slope * r).exp()),
        None => {
            let ln: Vec<f64> = tests.iter().map(|t| t.time_to_failure_s.ln()).collect();
            (r, (ln.iter().sum::<f64>() / ln.len() as f64).exp())
        }
    }
}

/// The β₂ grid's line at one lab fraction, `ln t_f = a + b β₂` at Table 1's β₁.
#[derive(Clone, Debug)]
pub struct FractionLine {
    /// Stress over the UCS.
    pub stress_fraction: f64,
    /// The least-squares line over that fraction's failed grid trials.
    pub fit: LineFit,
}

/// β₂ and `ln(β₁/β₁⁰)` by least squares of the lab tests on the grid lines of their
/// fractions (module doc). Errors (as text for the calibration's note): a test whose
/// fraction has no line, fewer than two distinct fractions, or slopes too alike to tell
/// β₂ from β₁ (`XᵀX` singular).
pub fn psc_from_grids(
    tests: &[LabTest],
    lines: &[FractionLine],
) -> std::result::Result<PscFromLab, String> {
    let line_of = |f: f64| lines.iter().position(|l| l.stress_fraction == f);
    let mut idx = Vec::with_capacity(tests.len());
    for t in tests {
        idx.push(
            line_of(t.stress_fraction)
                .ok_or_else(|| format!("no grid line at the lab fraction {}", t.stress_fraction))?,
        );
    }
    if fractions(tests).len() < 2 {
        return Err("one lab fraction: β₁ cannot be told from β₂".into());
    }
    // z_j = ln t_j − a_i, X_j = [b_i, 1].
    let z: Vec<f64> = tests
        .iter()
        .zip(&idx)
        .map(|(t, &i)| t.time_to_failure_s.ln() - lines[i].fit.intercept)
        .collect();
    let b: Vec<f64> = idx.iter().map(|&i| lines[i].fit.slope).collect();
    let n = tests.len() as f64;
    let (sb, sbb) = (b.iter().sum::<f64>(), b.iter().map(|x| x * x).sum::<f64>());
    let det = n * sbb - sb * sb;
    // Relative to the slopes' own scale: a spread of slopes below 1e-9 of their size.
    if det.is_nan() || det <= 1e-18 * n * sbb.max(f64::MIN_POSITIVE) {
        return Err(format!(
            "the grid slopes at the lab fractions are equal ({:?}): β₂ cannot be told \
             from β₁",
            lines.iter().map(|l| l.fit.slope).collect::<Vec<_>>()
        ));
    }
    // M = (XᵀX)⁻¹ for XᵀX = [[Σb², Σb], [Σb, n]].
    let m = [[n / det, -sb / det], [-sb / det, sbb / det]];
    let mul = |v: [f64; 2]| {
        [
            m[0][0] * v[0] + m[0][1] * v[1],
            m[1][0] * v[0] + m[1][1] * v[1],
        ]
    };
    let xtz = [
        b.iter().zip(&z).map(|(b, z)| b * z).sum::<f64>(),
        z.iter().sum::<f64>(),
    ];
    let theta = mul(xtz);
    let resid: Vec<f64> = z
        .iter()
        .zip(&b)
        .map(|(z, b)| z - b * theta[0] - theta[1])
        .collect();
    let dof = tests.len().saturating_sub(2);
    let residual_sd =
        (dof > 0).then(|| (resid.iter().map(|r| r * r).sum::<f64>() / dof as f64).sqrt());
    // The lab term σ² M, then each fraction's grid term J Σ Jᵀ.
    let s2 = residual_sd.map_or(0.0, |s| s * s);
    let mut cov = [[s2 * m[0][0], s2 * m[0][1]], [s2 * m[1][0], s2 * m[1][1]]];
    let mut per_fraction = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let members: Vec<usize> = (0..tests.len()).filter(|&j| idx[j] == i).collect();
        if members.is_empty() {
            continue;
        }
        let ni = members.len() as f64;
        let r_i: f64 = members.iter().map(|&j| resid[j]).sum();
        let x1 = [ni * l.fit.slope, ni];
        let da = mul(x1).map(|v| -v);
        let db = mul([r_i - theta[0] * x1[0], -theta[0] * x1[1]]);
        let [va, cab, vb] = l.fit.covariance;
        for p in 0..2 {
            for q in 0..2 {
                let (jp, jq) = ([da[p], db[p]], [da[q], db[q]]);
                cov[p][q] +=
                    jp[0] * (va * jq[0] + cab * jq[1]) + jp[1] * (cab * jq[0] + vb * jq[1]);
            }
        }
        let lab_ln = members
            .iter()
            .map(|&j| tests[j].time_to_failure_s.ln())
            .sum::<f64>()
            / ni;
        per_fraction.push(FractionFit {
            stress_fraction: l.stress_fraction,
            grid_intercept: l.fit.intercept,
            grid_slope: l.fit.slope,
            lab_ln_mean: lab_ln,
            model_ln: l.fit.intercept + l.fit.slope * theta[0] + theta[1],
        });
    }
    per_fraction.sort_by(|a, b| a.stress_fraction.total_cmp(&b.stress_fraction));
    Ok(PscFromLab {
        beta2: theta[0],
        beta2_se: cov[0][0].max(0.0).sqrt(),
        ln_beta1_scale: -theta[1],
        ln_beta1_scale_se: cov[1][1].max(0.0).sqrt(),
        correlation: cov[0][1] / (cov[0][0] * cov[1][1]).sqrt(),
        residual_sd,
        per_fraction,
    })
}

/// `ln(β₁/β₁⁰)` that puts the model through the lab tests at a fixed β₂ (the verified,
/// rounded one): `−mean_j(ln t_j − a_i − b_i β₂)`, the least-squares `c` at that β₂.
pub fn ln_beta1_scale_at(tests: &[LabTest], lines: &[FractionLine], beta2: f64) -> Option<f64> {
    let mut s = 0.0;
    for t in tests {
        let l = lines
            .iter()
            .find(|l| l.stress_fraction == t.stress_fraction)?;
        s += t.time_to_failure_s.ln() - l.fit.intercept - l.fit.slope * beta2;
    }
    Some(-s / tests.len() as f64)
}

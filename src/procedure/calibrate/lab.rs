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
//! # The model's line and the two parameters (Potyondy 2007, eq. 12-13)
//! A bond under a frozen stress ratio fails after `t = ΔD/(β₁ e^{β₂ σ̄/σ̄_c})`; for the
//! specimen (the module doc of [`super`]) `ln t_f = ln(ΔD/β₁) − ρ_eff β₂`, where the
//! effective bond stress ratio `ρ_eff` of the bonds that decide failure is proportional to
//! the applied fraction in a linear network, `ρ_eff = κ ρ`. So at a reference fraction
//! `ρ_r` the β₂ grid's line `ln t_f = a + b β₂` (run at Table 1's β₁⁰) gives
//! `κ = −b/ρ_r`, and the model's line in ρ is
//!
//! ```text
//! ln t_f(ρ) = a + (b/ρ_r) ρ β₂ + ln(β₁⁰/β₁).
//! ```
//!
//! Matching its slope to the lab's, `β₂ = B ρ_r / b`; matching its value at `ρ_r`
//! (where the grid was inverted at the lab line's value, giving `β₂*`),
//! `ln(β₁/β₁⁰) = b (β₂ − β₂*)`. β₁ scales every rate, so `t_f ∝ 1/β₁` exactly at fixed
//! β₂ (the psc.fis step control's times scale with the rates): it moves the line, β₂
//! tilts it. Standard errors by the delta method from the two independent fits. With one
//! stress (or one distinct fraction) only β₂ is fitted (`β₂ = β₂*`, β₁ stays).
//!
//! `κ` constant in ρ and `a` independent of ρ are the frozen-stress model's assumptions,
//! not facts: the verification runs every lab stress at the fitted pair and reports the
//! simulated points and their line against the lab's.

use crate::error::{Error, Result};
pub use crate::results::calibration::{LabLine, LabTest, PscFromLab};
use crate::stats::{LineFit, fit_line, t_quantile};
use std::path::Path;

/// Read a lab creep file (module doc); errors name the file, the row and the column.
pub fn load(path: &Path) -> Result<Vec<LabTest>> {
    let file = path.display().to_string();
    let bad = |field: String, message: String| Error::Scenario {
        file: file.clone(),
        field,
        message,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| bad("".into(), format!("cannot be read as CSV: {e}")))?;
    let header = rd
        .headers()
        .map_err(|e| bad("header".into(), e.to_string()))?
        .clone();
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

/// β₂ and the β₁ factor from the lab line (A, B with B's variance) and the grid line at
/// `rho_ref` (a, b with their covariance) inverted at the lab's value there (`beta2_star`
/// with its standard error); module doc. Delta method, the two fits independent:
/// `var β₂ = (ρ_r/b)² var B + (B ρ_r/b²)² var b`; for `ln s₁ = b β₂ − b β₂*` with
/// `β₂ = Bρ_r/b`, `ln s₁ = B ρ_r − b β₂*`, so `var ln s₁ = ρ_r² var B + β₂*² var b +
/// b² var β₂*`, where `β₂*`'s own variance already holds the grid's (a, b) covariance;
/// its covariance with b is left out (a bound, not an equality: stated in VALIDATION).
pub fn psc_from_lab(
    lab: &LineFit,
    grid: &LineFit,
    rho_ref: f64,
    beta2_star: f64,
    beta2_star_se: f64,
) -> PscFromLab {
    let (bl, b) = (lab.slope, grid.slope);
    let (var_bl, var_b) = (lab.covariance[2], grid.covariance[2]);
    let beta2 = bl * rho_ref / b;
    let var_beta2 = (rho_ref / b).powi(2) * var_bl + (bl * rho_ref / (b * b)).powi(2) * var_b;
    let ln_s = bl * rho_ref - b * beta2_star;
    let var_ln_s = rho_ref * rho_ref * var_bl
        + beta2_star * beta2_star * var_b
        + b * b * beta2_star_se * beta2_star_se;
    PscFromLab {
        beta2,
        beta2_se: var_beta2.max(0.0).sqrt(),
        ln_beta1_scale: ln_s,
        ln_beta1_scale_se: var_ln_s.max(0.0).sqrt(),
    }
}

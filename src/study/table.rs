//! `study.csv` and `study.json`: one row per finished case, read back from the case's
//! folder (`summary.json`, `rocks.csv`), so a local study and `study collect` of a
//! cluster run give the same rows from the same files.

use super::spec::{Case, reading_label, resolution_label};
use crate::error::{Error, Result};
use crate::results::creep::CreepSummary;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// One case's numbers (every numeric summary number the findings or a reader need).
#[derive(Clone, Debug, Serialize, Deserialize, Default)]
pub struct CaseRow {
    /// Case name.
    pub case: String,
    /// Specimen type.
    pub specimen_type: String,
    /// Joint angle from the axis, degrees.
    pub joint_angle_axis_deg: f64,
    /// Readings (`axis`, `horizontal`) joined by `;`.
    pub readings: String,
    /// Seed.
    pub seed: u64,
    /// Stress fraction of the UCS (NaN: the scenario's stages).
    pub stress_fraction: f64,
    /// Resolution.
    pub resolution: String,
    /// Scenario hash.
    pub scenario_hash: String,
    /// Run status.
    pub status: String,
    /// 1 if the run failed (creep failure), else 0.
    pub failed: u8,
    /// Time to failure, PSC time, s (NaN: no failure).
    pub failure_time_s: f64,
    /// ln of it.
    pub ln_failure_time: f64,
    /// PSC time at the end of the last stage run, s.
    pub psc_time_end_s: f64,
    /// UCS, Pa.
    pub ucs_pa: f64,
    /// Stage reached.
    pub stage_reached: f64,
    /// Axial strain at the last equilibrium (the onset of instability).
    pub axial_strain_onset: f64,
    /// Lateral strain there.
    pub lateral_strain_onset: f64,
    /// Volumetric strain there.
    pub volumetric_strain_onset: f64,
    /// Axial strain after loading.
    pub axial_strain_after_load: f64,
    /// Creep strain: onset minus after loading.
    pub creep_strain: f64,
    /// Monitored rocks' mean outward lateral displacement at the onset, m.
    pub monitored_lateral_onset_m: f64,
    /// Their mean axial displacement at the onset, m.
    pub monitored_axial_onset_m: f64,
    /// Monitored rocks' mean lateral displacement at the end of the run, m.
    pub monitored_lateral_end_m: f64,
    /// Their mean axial displacement at the end of the run, m.
    pub monitored_axial_end_m: f64,
    /// |monitored axial| / monitored lateral at the onset.
    pub axial_over_lateral_onset: f64,
    /// |monitored axial| / (axial strain × height) at the onset.
    pub axial_over_shortening_onset: f64,
    /// Lower-half rocks' mean outward radial displacement at the onset, m.
    pub lower_rocks_radial_onset_m: f64,
    /// Lateral surface's mean radial displacement at the onset, m.
    pub surface_radial_onset_m: f64,
    /// Joint slip at the onset, m.
    pub slip_onset_m: f64,
    /// Joint opening at the onset, m.
    pub opening_onset_m: f64,
    /// Dilatancy angle at the onset, degrees.
    pub dilatancy_onset_deg: f64,
    /// Mode at the onset.
    pub mode_onset: String,
    /// Lower-half rocks' radial displacement at the end of the run, m.
    pub lower_rocks_radial_end_m: f64,
    /// Lateral surface at the end, m.
    pub surface_radial_end_m: f64,
    /// Slip at the end, m.
    pub slip_end_m: f64,
    /// Opening at the end, m.
    pub opening_end_m: f64,
    /// Dilatancy angle at the end, degrees.
    pub dilatancy_end_deg: f64,
    /// Mode at the end (slip, opening or closing).
    pub mode_end: String,
    /// Axial strain at the end of the run.
    pub axial_strain_end: f64,
    /// Tension cracks.
    pub cracks_tension: f64,
    /// Shear cracks.
    pub cracks_shear: f64,
    /// Creep cracks in the joint band.
    pub cracks_creep_joint_band: f64,
    /// Creep cracks at interfaces.
    pub cracks_creep_interface: f64,
    /// Creep cracks in the matrix.
    pub cracks_creep_matrix: f64,
    /// Creep cracks inside rocks.
    pub cracks_creep_rock: f64,
    /// Post-failure cracks.
    pub cracks_post_failure: f64,
    /// Bonds broken in loading.
    pub bonds_broken_in_loading: f64,
    /// Balls.
    pub balls: f64,
    /// Bonds at the start of creep.
    pub bonds: f64,
    /// Corrosion steps.
    pub corrosion_steps: f64,
    /// DEM steps.
    pub dem_steps: f64,
    /// End of primary creep, s.
    pub primary_end_s: f64,
    /// Start of accelerating creep, s.
    pub tertiary_start_s: f64,
    /// Slowest bin rate, 1/s.
    pub min_rate_per_s: f64,
    /// Early rate / slowest.
    pub early_over_min: f64,
    /// Late rate / slowest.
    pub late_over_min: f64,
    /// 1 if three creep stages were detected (see [`three_stages`]).
    pub three_stages: u8,
    /// Equilibria.
    pub eq_count: f64,
    /// Cycles per equilibrium: minimum.
    pub eq_cycles_min: f64,
    /// Median.
    pub eq_cycles_median: f64,
    /// Maximum.
    pub eq_cycles_max: f64,
    /// One wave crossing, cycles.
    pub eq_wave_crossing_cycles: f64,
    /// Post-failure cycles.
    pub post_failure_cycles: f64,
    /// Creep points fitted.
    pub fit_points: f64,
    /// Points in the accelerating stage.
    pub fit_points_accelerating: f64,
    /// Eq (2) AIC over the accelerating stage.
    pub eq2_acc_aic: f64,
    /// Eq (2) R² over the accelerating stage.
    pub eq2_acc_r2: f64,
    /// Eq (7) AIC over the accelerating stage.
    pub eq7_acc_aic: f64,
    /// Eq (7) R² over the accelerating stage.
    pub eq7_acc_r2: f64,
    /// AIC(eq 2) − AIC(eq 7) over the accelerating stage (positive: eq (7) better).
    pub delta_aic_acc: f64,
    /// Eq (2) R², whole creep curve.
    pub eq2_whole_r2: f64,
    /// Eq (7) R², whole creep curve.
    pub eq7_whole_r2: f64,
    /// Eq (2) AIC, whole curve.
    pub eq2_whole_aic: f64,
    /// Eq (7) AIC, whole curve.
    pub eq7_whole_aic: f64,
    /// Wall time of the creep command, s (differs between runs; excluded from equality).
    pub wall_time_s: f64,
}

/// The three-stage rule (VALIDATION C2): the mean strain rates of the first and of the
/// last fifth of the creep time both exceed twice the slowest of 20 bins.
pub fn three_stages(early_over_min: f64, late_over_min: f64) -> bool {
    early_over_min > 2.0 && late_over_min > 2.0
}

/// The fit numbers of law `label` (`eq (2)`, `eq (7)`) over the whole creep curve
/// (`accelerating` false) or its accelerating stage: (R², AIC), NaN where that fit is
/// missing or failed.
fn fit(sm: &CreepSummary, label: &str, accelerating: bool) -> (f64, f64) {
    sm.fits
        .as_ref()
        .and_then(|f| f.laws.iter().find(|l| l.label == label))
        .and_then(|l| {
            if accelerating {
                l.accelerating.as_ref()
            } else {
                l.whole.as_ref()
            }
        })
        .map_or((f64::NAN, f64::NAN), |r| (r.r2, r.aic))
}

/// Read a case's summary.json typed: a missing, renamed or mistyped field is an error
/// naming its path (`fits.laws[1].whole.r2`, say), never a NaN in the row.
pub fn read_summary(p: &Path) -> Result<CreepSummary> {
    let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        data(
            p,
            format!("summary.json field `{}`: {}", e.path(), e.inner()),
        )
    })
}

/// Whether the case's folder holds a finished run of its scenario: `done.json` with its
/// hash.
pub fn is_done(dir: &Path, hash: &str) -> bool {
    std::fs::read_to_string(dir.join("done.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|v| v.get("scenario_hash").and_then(|h| h.as_str()) == Some(hash))
        && dir.join("summary.json").exists()
}

/// The per-row series of one case from rocks.csv: creep rows up to the onset (the lost
/// equilibrium of a failed run left out) with the monitored rocks' mean axial and lateral
/// displacement, and the monitored means at the end of the run.
#[derive(Clone, Debug, Default)]
pub struct RockSeries {
    /// PSC times of the creep rows, s.
    pub times_s: Vec<f64>,
    /// Mean axial displacement of the monitored rocks, m.
    pub axial: Vec<f64>,
    /// Mean lateral displacement, m.
    pub lateral: Vec<f64>,
    /// At the last row of the run: (axial, lateral), m.
    pub end: (f64, f64),
}

/// Read rocks.csv of `dir` for the monitored rock ids `ids`.
pub fn rock_series(dir: &Path, ids: &[u64], failed: bool) -> Result<RockSeries> {
    let p = dir.join("rocks.csv");
    let mut r = csv::Reader::from_path(&p).map_err(|e| data(&p, e))?;
    // Row groups: consecutive records of one history row (same time, stage, phase).
    let mut groups: Vec<(f64, String, f64, f64, usize)> = Vec::new();
    let mut last_key = String::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| data(&p, e))?;
        let key = format!("{}|{}|{}", &rec[0], &rec[1], &rec[2]);
        if key != last_key || groups.is_empty() {
            groups.push((
                rec[0].parse().unwrap_or(f64::NAN),
                rec[2].to_string(),
                0.0,
                0.0,
                0,
            ));
            last_key = key;
        }
        let rock: u64 = rec[3].parse().unwrap_or(u64::MAX);
        if ids.contains(&rock) {
            let g = groups.last_mut().expect("pushed");
            g.2 += rec[7].parse::<f64>().unwrap_or(f64::NAN);
            g.3 += rec[8].parse::<f64>().unwrap_or(f64::NAN);
            g.4 += 1;
        }
    }
    let mean = |g: &(f64, String, f64, f64, usize)| {
        let n = g.4.max(1) as f64;
        (g.2 / n, g.3 / n)
    };
    let mut creep: Vec<&(f64, String, f64, f64, usize)> =
        groups.iter().filter(|g| g.1 == "creep").collect();
    if failed && creep.len() >= 2 {
        creep.pop();
    }
    let mut out = RockSeries {
        end: groups.last().map_or((f64::NAN, f64::NAN), mean),
        ..Default::default()
    };
    for g in creep {
        let (a, l) = mean(g);
        out.times_s.push(g.0);
        out.axial.push(a);
        out.lateral.push(l);
    }
    Ok(out)
}

fn data(p: &Path, e: impl std::fmt::Display) -> Error {
    Error::Data {
        path: p.display().to_string(),
        message: e.to_string(),
    }
}

/// The row of a finished case (its folder `dir`).
pub fn case_row(case: &Case, dir: &Path) -> Result<CaseRow> {
    let sm = read_summary(&dir.join("summary.json"))?;
    let failed = sm.failure_time_s.is_some();
    let ids: Vec<u64> = sm
        .monitored_rocks
        .iter()
        .map(|r| u64::from(r.rock))
        .collect();
    let rocks = rock_series(dir, &ids, failed)?;
    let mut row = CaseRow {
        case: case.name.clone(),
        specimen_type: case.specimen_type.label().into(),
        joint_angle_axis_deg: case.joint_angle_axis_deg,
        readings: case
            .readings
            .iter()
            .map(|r| reading_label(*r))
            .collect::<Vec<_>>()
            .join(";"),
        seed: case.seed,
        stress_fraction: case.stress_fraction.unwrap_or(f64::NAN),
        resolution: resolution_label(case.resolution).into(),
        failed: failed as u8,
        monitored_lateral_end_m: rocks.end.1,
        monitored_axial_end_m: rocks.end.0,
        ..CaseRow::default()
    };
    summary_columns(&mut row, &sm, case.height_m);
    Ok(row)
}

/// The columns of a case row that summary.json gives: strains, rock displacements,
/// kinematics at the onset and the end, cracks, creep stages, equilibria and fits.
fn summary_columns(row: &mut CaseRow, sm: &CreepSummary, height_m: f64) {
    let nan = f64::NAN;
    let tf = sm.failure_time_s.unwrap_or(nan);
    let axial_on = sm.axial_strain_at_end;
    let (mon_lat, mon_ax) = (sm.monitored_mean_lateral_m, sm.monitored_mean_axial_m);
    let cs = &sm.creep_stages;
    let min_rate = cs.min_rate_per_s.unwrap_or(nan);
    let early = cs.early_rate_per_s.unwrap_or(nan) / min_rate;
    let late = cs.late_rate_per_s.unwrap_or(nan) / min_rate;
    row.scenario_hash = sm.scenario_hash.clone();
    row.status = sm.status.to_string();
    row.failure_time_s = tf;
    row.ln_failure_time = libm::log(tf);
    row.psc_time_end_s = sm.stages.last().map_or(nan, |s| s.end_s);
    row.ucs_pa = sm.ucs_pa;
    row.stage_reached = sm.stage_reached as f64;
    row.axial_strain_onset = axial_on;
    row.lateral_strain_onset = sm.lateral_strain_at_end;
    row.volumetric_strain_onset = sm.volumetric_strain_at_end;
    row.axial_strain_after_load = sm.axial_strain_after_load;
    row.creep_strain = axial_on - sm.axial_strain_after_load;
    row.monitored_lateral_onset_m = mon_lat;
    row.monitored_axial_onset_m = mon_ax;
    row.axial_over_lateral_onset = mon_ax.abs() / mon_lat;
    row.axial_over_shortening_onset = mon_ax.abs() / (axial_on * height_m);
    kinematics_columns(row, sm);
    crack_columns(row, sm);
    row.bonds_broken_in_loading = sm.bonds_broken_in_loading as f64;
    row.balls = sm.balls as f64;
    row.bonds = sm.bonds as f64;
    row.corrosion_steps = sm.corrosion_steps as f64;
    row.dem_steps = sm.dem_steps as f64;
    row.primary_end_s = cs.primary_end_s.unwrap_or(nan);
    row.tertiary_start_s = cs.tertiary_start_s.unwrap_or(nan);
    row.min_rate_per_s = min_rate;
    row.early_over_min = early;
    row.late_over_min = late;
    row.three_stages = three_stages(early, late) as u8;
    let eq = &sm.equilibrium;
    row.eq_count = eq.count as f64;
    row.eq_cycles_min = eq.cycles_min as f64;
    row.eq_cycles_median = eq.cycles_median as f64;
    row.eq_cycles_max = eq.cycles_max as f64;
    row.eq_wave_crossing_cycles = eq.wave_crossing_cycles;
    row.post_failure_cycles = sm.post_failure.as_ref().map_or(nan, |p| p.cycles as f64);
    fit_columns(row, sm);
    row.wall_time_s = sm.wall_time_s;
}

/// The failure-mode kinematics at the onset (the last equilibrium) and at the end.
fn kinematics_columns(row: &mut CaseRow, sm: &CreepSummary) {
    let k0 = &sm.kinematics_at_last_equilibrium;
    row.lower_rocks_radial_onset_m = k0.lower_rocks_radial_m;
    row.surface_radial_onset_m = k0.surface_radial_m;
    row.slip_onset_m = k0.slip_m;
    row.opening_onset_m = k0.opening_m;
    row.dilatancy_onset_deg = k0.dilatancy_angle_deg;
    row.mode_onset = k0.mode.clone();
    let k1 = &sm.kinematics_at_end;
    row.lower_rocks_radial_end_m = k1.lower_rocks_radial_m;
    row.surface_radial_end_m = k1.surface_radial_m;
    row.slip_end_m = k1.slip_m;
    row.opening_end_m = k1.opening_m;
    row.dilatancy_end_deg = k1.dilatancy_angle_deg;
    row.mode_end = k1.mode.clone();
    row.axial_strain_end = k1.axial_strain;
}

/// Cracks at the end by mode, in creep by place, and in the post-failure stage.
fn crack_columns(row: &mut CaseRow, sm: &CreepSummary) {
    row.cracks_tension = sm.cracks.0 as f64;
    row.cracks_shear = sm.cracks.1 as f64;
    let c = &sm.crack_classes.creep;
    row.cracks_creep_joint_band = c.joint_band as f64;
    row.cracks_creep_interface = c.interface as f64;
    row.cracks_creep_matrix = c.matrix as f64;
    row.cracks_creep_rock = c.rock as f64;
    let p = &sm.crack_classes.post_failure;
    row.cracks_post_failure = [p.joint_band, p.interface, p.matrix, p.rock]
        .iter()
        .map(|&n| n as f64)
        .sum();
}

/// Fit points and both laws' R² and AIC over the whole curve and the accelerating stage.
fn fit_columns(row: &mut CaseRow, sm: &CreepSummary) {
    let nan = f64::NAN;
    row.fit_points = sm.fits.as_ref().map_or(nan, |f| f.n_points as f64);
    row.fit_points_accelerating = sm.fits.as_ref().map_or(nan, |f| f.n_accelerating as f64);
    (row.eq2_acc_r2, row.eq2_acc_aic) = fit(sm, "eq (2)", true);
    (row.eq7_acc_r2, row.eq7_acc_aic) = fit(sm, "eq (7)", true);
    row.delta_aic_acc = row.eq2_acc_aic - row.eq7_acc_aic;
    (row.eq2_whole_r2, row.eq2_whole_aic) = fit(sm, "eq (2)", false);
    (row.eq7_whole_r2, row.eq7_whole_aic) = fit(sm, "eq (7)", false);
}

/// The rows of every finished case of `cases` under `dir/cases/`, sorted by name, and
/// the names of the unfinished ones.
pub fn collect_rows(dir: &Path, cases: &[Case]) -> Result<(Vec<CaseRow>, Vec<String>)> {
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for c in cases {
        let d = dir.join("cases").join(&c.name);
        if is_done(&d, &c.scenario_hash) {
            rows.push(case_row(c, &d)?);
        } else {
            missing.push(c.name.clone());
        }
    }
    rows.sort_by(|a, b| a.case.cmp(&b.case));
    Ok((rows, missing))
}

/// A JSON value as one CSV cell: numbers in Rust's shortest round-trip form (`NaN` as
/// an empty cell), strings as they are.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x}"),
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A JSON object's entries in the order written (serde_json's `Value` sorts keys).
struct Ordered(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Ordered {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<Ordered, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, Value>()? {
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// The (column, cell) pairs of a row, in [`CaseRow`]'s field order.
pub fn cells(r: &CaseRow) -> Vec<(String, String)> {
    let text = serde_json::to_string(r).expect("a row serialises");
    let o: Ordered = serde_json::from_str(&text).expect("a row reads back");
    o.0.into_iter().map(|(k, v)| (k, cell(&v))).collect()
}

/// Read a `study.csv` written by [`write_csv`] back into rows (an empty numeric cell is
/// NaN again; an infinity, which JSON and so the table cannot hold, was written empty
/// and also comes back NaN), so that a committed case table can be re-evaluated without
/// its case folders. The header must be [`write_csv`]'s, column for column.
pub fn read_csv(path: &Path) -> Result<Vec<CaseRow>> {
    let text_columns: Vec<String> = match serde_json::to_value(CaseRow::default()) {
        Ok(Value::Object(m)) => m
            .into_iter()
            .filter(|(_, v)| v.is_string())
            .map(|(k, _)| k)
            .collect(),
        _ => unreachable!("a row serialises to an object"),
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| data(path, e))?;
    let head = r.headers().map_err(|e| data(path, e))?.clone();
    let want: Vec<String> = cells(&CaseRow::default())
        .into_iter()
        .map(|c| c.0)
        .collect();
    if head.iter().ne(want.iter().map(String::as_str)) {
        return Err(data(
            path,
            format!(
                "the header is not a study.csv's of this version (expected the {} columns {}, ...)",
                want.len(),
                want[..3].join(",")
            ),
        ));
    }
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| data(path, e))?;
        let fixed: csv::StringRecord = rec
            .iter()
            .zip(head.iter())
            .map(|(v, h)| {
                if v.is_empty() && !text_columns.iter().any(|t| t == h) {
                    "NaN"
                } else {
                    v
                }
            })
            .collect();
        rows.push(
            fixed
                .deserialize::<CaseRow>(Some(&head))
                .map_err(|e| data(path, e))?,
        );
    }
    Ok(rows)
}

/// Write `rows` as `path` (CSV, one row per case, columns in [`CaseRow`]'s order).
pub fn write_csv(path: &Path, rows: &[CaseRow]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| data(path, e))?;
    let head: Vec<String> = cells(&CaseRow::default())
        .into_iter()
        .map(|c| c.0)
        .collect();
    w.write_record(&head).map_err(|e| data(path, e))?;
    for r in rows {
        let rec: Vec<String> = cells(r).into_iter().map(|c| c.1).collect();
        w.write_record(&rec).map_err(|e| data(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `read_csv` inverts `write_csv` cell for cell: numbers in their shortest
    /// round-trip form come back bit for bit, NaN (an empty cell) comes back NaN, and
    /// text cells, empty ones included, come back as they were.
    #[test]
    fn csv_round_trip_is_exact() {
        let a = CaseRow {
            case: "I-a45-s1-f0.8-test".into(),
            specimen_type: "I".into(),
            joint_angle_axis_deg: 45.0,
            seed: 7,
            failed: 1,
            failure_time_s: 1.0 / 3.0,
            ln_failure_time: -1.0986122886681098,
            creep_strain: 1.234_567_890_123_456_7e-5,
            mode_end: "slip".into(),
            ..CaseRow::default()
        };
        let b = CaseRow {
            case: "II-a65-s2-f0.8-test".into(),
            failure_time_s: f64::NAN,
            mode_end: String::new(),
            tertiary_start_s: f64::NAN,
            ..CaseRow::default()
        };
        let dir = std::env::temp_dir().join(format!("bc-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("study.csv");
        write_csv(&p, &[a.clone(), b.clone()]).unwrap();
        let back = read_csv(&p).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].failure_time_s.to_bits(), a.failure_time_s.to_bits());
        assert_eq!(back[0].creep_strain.to_bits(), a.creep_strain.to_bits());
        assert!(back[1].failure_time_s.is_nan() && back[1].tertiary_start_s.is_nan());
        assert_eq!(back[1].mode_end, "");
        for (x, y) in [(&a, &back[0]), (&b, &back[1])] {
            assert_eq!(cells(x), cells(y));
        }
        // A header that is not write_csv's (two columns swapped) is refused.
        let text = std::fs::read_to_string(&p).unwrap();
        let swapped = text.replacen("case,specimen_type", "specimen_type,case", 1);
        assert_ne!(swapped, text);
        std::fs::write(&p, swapped).unwrap();
        let e = read_csv(&p).unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

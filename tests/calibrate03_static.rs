//! `calibrate-static` (issue 31, points 1, 4 and 5): the scalings it relies on, a round
//! trip from known micro-parameters, material files, and its bad input.
//!
//! * **Scalings.** Oracle: the statics of a linear spring network with strength
//!   thresholds (the module doc of `procedure::calibrate_static`): every stiffness ×
//!   `s_E` multiplies E by `s_E` and leaves the UCS; every strength × `s_σ` multiplies
//!   the UCS by `s_σ` and leaves E. Measured on one packing (shared by the trials, as
//!   the calibration does). Tolerances: the strength scaling is exact up to the
//!   loading's inertia (the stiffness, the time step and the strain per step are
//!   unchanged, so only when bonds break changes): 1e-3; the stiffness scaling changes
//!   the time step (`∝ 1/√s_E`) and so the strain per step and the points of the
//!   modulus window, and leaves the seating stress of genesis (0.1 MPa, a prestrain
//!   `∝ 1/s_E`, scaled here with the stiffnesses because the packing's overlaps are
//!   kept) and the strength-to-stiffness ratio that decides where the first bonds
//!   break before half the peak: 2 % (VALIDATION.md, CS1); the cross terms (UCS under
//!   `s_E`, E under `s_σ`, whose window moves with the peak) 5 %. "Every stiffness"
//!   includes the platens', which the presets take from the stiffest particle: in a
//!   cement-only specimen that is the (unscaled) phyllite's, a compliance in series
//!   that does not scale, so there E grows more slowly than `s_E` (recorded, only its
//!   sign asserted); the calibration's Broyden update
//!   learns that, so it needs no exact scaling.
//! * **Round trip.** Targets are the UCS, E (and ν) the crate measures at known scale
//!   factors on the same packing; the calibration from the base must recover the scale
//!   factors. With the tolerance 2e-3 on UCS and E (and 1e-3 on ν), and responses whose
//!   elasticities in their own factor are near 1 (UCS, E) and 0.1 (ν in ln κ), the
//!   factors must come back within 1 % (`s_E`, `s_σ`) and 5 % (`s_κ`: 1e-3/0.1 is 1 % in
//!   ln κ, times the coupling through E).
//! * **Material files** enter a scenario by path (relative to the scenario), fill their
//!   slot, and lose to the scenario's own overrides.
//! * **Bad input** names the option and its range; an unreachable Poisson's ratio ends
//!   with an error naming `--poisson`.
//!
//! Specimens: the test resolution's balls in a small cylinder (radius 22.6 mm, height
//! 46 mm, about 120 balls), 2 s a trial: what is checked is the procedure's arithmetic
//! and the scaling physics, which do not depend on the specimen's size.

mod measured;

use backfill_creep::io::input::creep_scenario;
use backfill_creep::procedure::calibrate_static::{
    StaticCalibrationSettings, calibrate_static, parse_pressure, scaled_material,
};
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::static_calibration::StaticTargets;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis;
use backfill_creep::specimen::material_file::MaterialFile;
use backfill_creep::specimen::spec::{HomogeneousMaterial, Resolution, SpecimenSpec, SpecimenType};
use std::path::PathBuf;
use std::process::Command;

const CEMENT: HomogeneousMaterial = HomogeneousMaterial::Cement;

fn small_spec() -> SpecimenSpec {
    let mut s = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    s.radius_m = 0.0226;
    s.height_m = 0.046;
    s
}

/// UCS, E and ν of seed `seed`'s small cement specimen with the base material scaled by
/// `x` (logarithms of s_E, s_σ, s_κ), on the base material's packing. With
/// `platen_too`, the other slot's (phyllite's) particle stiffness is scaled by `s_E`
/// as well, and with it the platens, whose stiffness follows the stiffest particle.
fn measure_with(x: [f64; 3], seed: u64, platen_too: bool) -> (f64, f64, f64) {
    let base = small_spec();
    let m = scaled_material(&MaterialFile::from_spec(&base, CEMENT), x);
    let homogeneous = |m: &MaterialFile| {
        let mut s = base.clone();
        if platen_too {
            let rock = MaterialFile::from_spec(&base, HomogeneousMaterial::Phyllite);
            let ratio = m.bond.emod / base.cement_bond.emod;
            scaled_material(&rock, [ratio.ln(), 0.0, 0.0]).apply(&mut s);
        }
        m.apply(&mut s);
        let mut s = s.into_homogeneous(CEMENT);
        s.seed = seed;
        s
    };
    let packing = homogeneous(&MaterialFile::from_spec(&base, CEMENT));
    let sp = genesis::build_on_packing_of(&homogeneous(&m), &packing).unwrap();
    let r = run_ucs(&sp, &UcsSettings::default()).unwrap();
    (r.peak_stress_pa, r.youngs_modulus_pa, r.poisson_ratio)
}

/// [`measure_with`] as the calibration runs it (the platens as the preset's rule makes
/// them).
fn measure(x: [f64; 3], seed: u64) -> (f64, f64, f64) {
    measure_with(x, seed, false)
}

#[test]
fn modulus_and_strength_scale_as_the_spring_network_says() {
    let (u0, e0, _) = measure_with([0.0; 3], 1, true);
    let (u1, e1, _) = measure_with([1.5f64.ln(), 0.0, 0.0], 1, true);
    let (u2, e2, _) = measure([0.0, 0.6f64.ln(), 0.0], 1);
    let (u00, e00, _) = measure([0.0; 3], 1);
    let (_, e3, _) = measure([1.5f64.ln(), 0.0, 0.0], 1);
    let e_scaling = e1 / e0 / 1.5 - 1.0;
    let u_scaling = u2 / u00 / 0.6 - 1.0;
    let u_cross = u1 / u0 - 1.0;
    let e_cross = e2 / e00 - 1.0;
    // Informative: with the platens at the preset's rule (the stiffest particle, here
    // the unscaled phyllite's), they are a compliance in series that does not scale.
    let e_fixed_platen = e3 / e00 / 1.5 - 1.0;
    measured::record("calibrate03.modulus_scaling_error", e_scaling);
    measured::record("calibrate03.strength_scaling_error", u_scaling);
    measured::record("calibrate03.ucs_under_modulus", u_cross);
    measured::record("calibrate03.modulus_under_strength", e_cross);
    measured::record(
        "calibrate03.modulus_scaling_error_fixed_platen",
        e_fixed_platen,
    );
    assert!(e_scaling.abs() < 0.02, "E(1.5 E)/E − 1.5: {e_scaling:e}");
    assert!(
        u_scaling.abs() < 1e-3,
        "UCS(0.6 σ)/UCS − 0.6: {u_scaling:e}"
    );
    assert!(u_cross.abs() < 0.05, "UCS under s_E: {u_cross:e}");
    assert!(e_cross.abs() < 0.05, "E under s_σ: {e_cross:e}");
    assert!(
        e_fixed_platen < 0.0,
        "a stiffness in series that does not scale lowers E"
    );
}

fn settings(targets: StaticTargets) -> StaticCalibrationSettings {
    StaticCalibrationSettings {
        role: CEMENT,
        base: small_spec(),
        ucs: UcsSettings::default(),
        targets,
        seeds: vec![1],
        held_out_seed: None,
        tolerance: 2e-3,
        poisson_tolerance: 1e-3,
        max_iterations: 12,
        jobs: 1,
    }
}

#[test]
fn round_trip_recovers_known_micro_parameters() {
    let truth = [1.6f64.ln(), 0.7f64.ln(), 0.0];
    let (u, e, _) = measure(truth, 1);
    let cal = calibrate_static(
        &settings(StaticTargets {
            ucs_pa: u,
            youngs_modulus_pa: e,
            poisson_ratio: None,
        }),
        "test",
    )
    .unwrap();
    assert!(cal.converged, "{:?}", cal.note);
    let last = cal.iterates.last().unwrap();
    let (de, ds) = (
        last.scale_modulus / 1.6 - 1.0,
        last.scale_strength / 0.7 - 1.0,
    );
    measured::record(
        "calibrate03.round_trip_iterations",
        cal.iterates.len() as f64,
    );
    measured::record("calibrate03.round_trip_modulus_scale_error", de);
    measured::record("calibrate03.round_trip_strength_scale_error", ds);
    assert!(de.abs() < 0.01 && ds.abs() < 0.01, "s_E {de:e}, s_σ {ds:e}");
    assert_eq!(
        last.scale_kratio, 1.0,
        "kn/ks is left alone without a ν target"
    );
    // The material written is the base scaled by the factors found.
    let m = &cal.material;
    let b = &cal.base_material;
    approx::assert_relative_eq!(
        m.bond.emod,
        b.bond.emod * last.scale_modulus,
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        m.bond.tensile_strength,
        b.bond.tensile_strength * last.scale_strength,
        max_relative = 1e-12
    );
}

#[test]
fn round_trip_with_poisson_ratio_recovers_kn_over_ks() {
    let truth = [1.3f64.ln(), 0.8f64.ln(), 1.5f64.ln()];
    let (u, e, nu) = measure(truth, 1);
    let cal = calibrate_static(
        &settings(StaticTargets {
            ucs_pa: u,
            youngs_modulus_pa: e,
            poisson_ratio: Some(nu),
        }),
        "test",
    )
    .unwrap();
    assert!(cal.converged, "{:?}", cal.note);
    let last = cal.iterates.last().unwrap();
    let errs = [
        last.scale_modulus / 1.3 - 1.0,
        last.scale_strength / 0.8 - 1.0,
        last.scale_kratio / 1.5 - 1.0,
    ];
    measured::record(
        "calibrate03.nu_round_trip_iterations",
        cal.iterates.len() as f64,
    );
    measured::record("calibrate03.nu_round_trip_kratio_scale_error", errs[2]);
    assert!(errs[0].abs() < 0.01 && errs[1].abs() < 0.01, "{errs:?}");
    assert!(errs[2].abs() < 0.05, "{errs:?}");
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bc-calibrate03-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A scenario of the small specimen (test resolution), with extra `[specimen]` lines.
fn small_scenario(dir: &std::path::Path, specimen_lines: &str, overrides: &str) -> PathBuf {
    let text = creep_scenario::DEFAULT_SCENARIO
        .replace("resolution = \"default\"", "resolution = \"test\"")
        .replacen(
            "[specimen]\n",
            &format!("[specimen]\n{specimen_lines}\n"),
            1,
        )
        .replace(
            "# [specimen.overrides]",
            &format!("[specimen.overrides]\nradius_m = 0.0226\nheight_m = 0.046\n{overrides}\n#"),
        );
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_material_file_fills_its_slot_and_the_overrides_win() {
    let d = tmp("files");
    std::fs::create_dir_all(d.join("mats")).unwrap();
    let mut m = MaterialFile::from_spec(&small_spec(), CEMENT);
    m.bond.tensile_strength = 3.1e6;
    m.bond.emod = 2.5e9;
    m.particles.friction = 0.55;
    m.save(&d.join("mats/matrix.toml")).unwrap();
    // By path relative to the scenario's folder.
    let p = small_scenario(&d, "materials = [\"mats/matrix.toml\"]", "");
    let sc = creep_scenario::load(&p).unwrap();
    let spec = sc.specimen_spec("s").unwrap().unwrap();
    assert_eq!(spec.cement_bond, m.bond);
    assert_eq!(spec.cement, m.particles);
    assert_eq!(
        spec.phyllite,
        small_spec().phyllite,
        "the other slot is the preset's"
    );
    // A scenario override beats the file.
    let p = small_scenario(
        &d,
        "materials = [\"mats/matrix.toml\"]",
        "cement_bond.tensile_strength = 4.2e6",
    );
    let spec = creep_scenario::load(&p)
        .unwrap()
        .specimen_spec("s")
        .unwrap()
        .unwrap();
    assert_eq!(spec.cement_bond.tensile_strength, 4.2e6);
    assert_eq!(spec.cement_bond.emod, 2.5e9);
    // A missing file is named by its place in the list.
    let p = small_scenario(&d, "materials = [\"mats/none.toml\"]", "");
    let e = creep_scenario::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("specimen.materials[0]") && e.contains("none.toml"),
        "{e}"
    );
    // A bad value in the file is named with the file.
    let mut bad = m.clone();
    bad.bond.cohesion = f64::NAN;
    std::fs::write(d.join("mats/bad.toml"), bad.to_toml()).unwrap();
    let p = small_scenario(&d, "materials = [\"mats/bad.toml\"]", "");
    let e = creep_scenario::load(&p).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("bond.cohesion"), "{e}");
}

#[test]
fn bad_input_is_refused_naming_the_option() {
    let d = tmp("bad");
    let sc = small_scenario(&d, "", "");
    let base = [
        "calibrate-static",
        "--material",
        "cement",
        "--scenario",
        sc.to_str().unwrap(),
        "--seeds",
        "1",
        "--held-out-seed",
        "0",
        "--jobs",
        "1",
        "--out",
        d.to_str().unwrap(),
    ];
    let cases: &[(&[&str], &str)] = &[
        (&["--ucs=-1MPa", "--modulus", "1GPa"], "--ucs"),
        (&["--ucs", "nan", "--modulus", "1GPa"], "--ucs"),
        (&["--ucs", "3.5XPa", "--modulus", "1GPa"], "unit"),
        (&["--ucs", "3MPa", "--modulus", "0"], "--modulus"),
        (
            &["--ucs", "3MPa", "--modulus", "1GPa", "--poisson", "0.6"],
            "--poisson",
        ),
        (
            &["--ucs", "3MPa", "--modulus", "1GPa", "--tolerance", "0.9"],
            "--tolerance",
        ),
        (
            &["--ucs", "3MPa", "--modulus", "1GPa", "--seeds", "0"],
            "--seeds",
        ),
        (
            &["--ucs", "3MPa", "--modulus", "1GPa", "--held-out-seed", "1"],
            "--held-out-seed",
        ),
    ];
    for (extra, want) in cases {
        let o = bin().args(base).args(*extra).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} was accepted");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(
            !d.join("calibration.json").exists(),
            "{extra:?} wrote outputs"
        );
    }
    // Out of reach: ν = 0.45 asks kn/ks beyond its bound; the run ends naming --poisson
    // (and writes what it found).
    let o = bin()
        .args(base)
        .args(["--ucs", "5MPa", "--modulus", "8GPa", "--poisson", "0.45"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("--poisson") && err.contains("out of reach"),
        "{err}"
    );
    assert!(d.join("calibration.json").exists());
}

#[test]
fn pressures_parse_with_their_units() {
    assert_eq!(parse_pressure("3.5MPa").unwrap(), 3.5e6);
    assert_eq!(parse_pressure("1.2 GPa").unwrap(), 1.2e9);
    assert_eq!(parse_pressure("2e6").unwrap(), 2e6);
    assert_eq!(parse_pressure("250kPa").unwrap(), 2.5e5);
    assert!(parse_pressure("inf").is_err());
    assert!(
        parse_pressure("3 psi")
            .unwrap_err()
            .contains("unknown unit")
    );
}

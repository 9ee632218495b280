//! L7: the initial elastic modulus of the exported test-resolution Type-I specimen,
//! compressed in LAMMPS (22 Jul 2025; `oracles/lammps/specimen_modulus.csv`, written by
//! `oracles/regenerate.sh` from `export lammps --type I --resolution test --max-strain
//! 1e-4 --output-every 20 --max-radius-classes 14`), against the native UCS over the
//! same strain range. Genesis is deterministic, so the specimen built here is the one
//! that was exported, bit for bit.

mod measured;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis::build;
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use std::f64::consts::PI;

/// The exported run: both platens at ε̇ H/2 with ε̇ = 0.1/s, to an axial strain of 1e-4
/// (about 30 % of the UCS in stress, well inside the elastic range: no bond breaks).
const MAX_STRAIN: f64 = 1e-4;
/// The fit skips the first 30 % of the range: LAMMPS starts the platens abruptly and
/// undamped, so its force rings for the first few wave transits.
const FIT_FROM: f64 = 0.3;

/// Least-squares slope of y over x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

fn fit(points: &[(f64, f64)]) -> f64 {
    let sel: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0 >= FIT_FROM * MAX_STRAIN)
        .collect();
    assert!(sel.len() > 20, "too few points in the fit window");
    slope(&sel)
}

/// Tolerance 3 %: the two runs share every spring, but (a) LAMMPS's contact stiffness is
/// per atom type, here 14 radius classes per material (largest contact error 2.1 %, the
/// class mean's stiffness, so the errors of a class average out to well below that);
/// (b) the native UCS has local damping 0.7, LAMMPS none (the slope of a quasi-static
/// loading is barely touched, the ringing is); (c) bonds on clump pebbles do not see the
/// clump's rotation in LAMMPS (fix rigid leaves the bpm quaternion alone; rotations are
/// ~1e-5 rad here); (d) clump mass properties: pebbles of a rock do not overlap, so
/// LAMMPS's sphere sums nearly equal the native ones (row X2), and inertia does not enter a
/// quasi-static slope anyway; (e) velocity Verlet and leapfrog agree step for step
/// (L1). The measured moduli and their difference are VALIDATION.md's row L7 (recorded
/// here and checked against the row by the validation check, so they are not repeated).
#[test]
fn exported_specimen_modulus_matches_lammps() {
    // LAMMPS reference.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/oracles/lammps/specimen_modulus.csv"
    ))
    .expect("reference CSV");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (d1, d2, f1, f2) = (
        col("wall1_dz"),
        col("wall2_dz"),
        col("wall1_fz"),
        col("wall2_fz"),
    );
    let spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    let area = PI * spec.radius_m.powi(2);
    let s = build(&spec).expect("genesis");
    let h = s.height_ref_m;
    let peer: Vec<(f64, f64)> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            ((v[d1] - v[d2]) / h, 0.5 * (v[f2] - v[f1]) / area)
        })
        .collect();
    let e_peer = fit(&peer);

    // Native: the UCS procedure (damping 0.7) over the same strain range.
    let e0 = s.axial_strain();
    let settings = UcsSettings {
        max_strain: e0 + MAX_STRAIN,
        record_every: 20,
        ..UcsSettings::default()
    };
    let r = run_ucs(&s, &settings).expect("native UCS");
    let native: Vec<(f64, f64)> = r
        .curve
        .iter()
        .map(|p| (p.axial_strain - e0, p.axial_stress_pa))
        .collect();
    let e_native = fit(&native);
    assert_eq!(
        r.cracks_tension + r.cracks_shear,
        0,
        "elastic range: no cracks"
    );
    let err = (e_native - e_peer).abs() / e_peer;
    println!(
        "L7 specimen modulus: native {:.4} GPa, LAMMPS {:.4} GPa, relative difference {err:.2e}; \
         stress at the end {:.3} MPa",
        e_native / 1e9,
        e_peer / 1e9,
        native.last().unwrap().1 / 1e6
    );
    measured::record("xcheck_lammps_specimen.l7_err", err);
    measured::record("xcheck_lammps_specimen.l7_native_gpa", e_native / 1e9);
    measured::record("xcheck_lammps_specimen.l7_lammps_gpa", e_peer / 1e9);
    measured::record(
        "xcheck_lammps_specimen.l7_end_mpa",
        native.last().unwrap().1 / 1e6,
    );
    assert!(err < 0.03, "modulus differs by {err:.3e} (tolerance 3e-2)");
}

/// X2: a specimen export holds one `fix rigid` body per clump (molecule id = clump
/// index + 1, free balls 0), excludes pair interactions inside a clump, moves both
/// platens at ε̇ H/2, and says in its header what is kept (PSC, damping, linear part
/// at bonding, clump mass properties). Exact (text and integers).
#[test]
fn specimen_export_writes_clumps_platens_and_the_kept_model() {
    let spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    let s = build(&spec).expect("genesis");
    let dir = std::env::temp_dir().join(format!("xcheck-specimen-export-{}", std::process::id()));
    let opts = backfill_creep::io::peers::lammps::ExportOptions {
        steps: 10,
        max_radius_classes: 14,
        ..Default::default()
    };
    let sum = backfill_creep::io::peers::lammps::export_specimen(&s, 0.1, &opts, &dir).unwrap();
    assert_eq!(sum.clumps, s.world.clumps.len());
    assert!(sum.clumps > 0);
    let input = std::fs::read_to_string(dir.join("in.lammps")).unwrap();
    for needle in [
        "fix             rigid clumps rigid molecule",
        "neigh_modify    exclude molecule/intra clumps",
        "group           clumps molecule > 0",
        "bond_style      bpm/rotational overlay/pair yes smooth no",
        "# Not kept: PSC",
        "linear_at_bonding = keep",
        "# Clump mass properties",
    ] {
        assert!(input.contains(needle), "in.lammps lacks `{needle}`");
    }
    let v = 0.5 * 0.1 * s.height_ref_m;
    assert!(input.contains(&format!("variable        w1dz equal {:.17e}*time", v)));
    assert!(input.contains(&format!("variable        w2dz equal {:.17e}*time", -v)));
    let data = std::fs::read_to_string(dir.join("data.lammps")).unwrap();
    let atoms = data.split("Atoms # bpm/sphere").nth(1).unwrap();
    let mut molecule = Vec::new();
    for line in atoms
        .lines()
        .filter(|l| !l.trim().is_empty())
        .take(s.world.balls.len())
    {
        let f: Vec<&str> = line.split_whitespace().collect();
        molecule.push(f[1].parse::<usize>().unwrap());
    }
    for (i, &m) in molecule.iter().enumerate() {
        let body = s.world.balls.body[i];
        let expect = if s.world.balls.is_pebble(i) {
            body as usize + 1
        } else {
            0
        };
        assert_eq!(m, expect, "ball {i}");
    }
    println!(
        "X2 specimen export: {} clumps, {} bonds, clump inertia difference {:.2e}",
        sum.clumps, sum.bonds, sum.max_clump_inertia_error
    );
    measured::record(
        "xcheck_lammps_specimen.x2_inertia",
        sum.max_clump_inertia_error,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

//! Cross-checks against LAMMPS (22 Jul 2025, PyPI wheel `lammps==2025.7.22.4.0`):
//! each test runs a native scenario under examples/xcheck_*.toml through the library and
//! compares it with the committed LAMMPS output under oracles/lammps/ (inputs there,
//! regenerated or verified by oracles/regenerate.sh; no peer is needed here).
//!
//! Integrators: LAMMPS's velocity Verlet and the native leapfrog give the same
//! positions step by step when the leapfrog starts from `v(−Δt/2) = v(0) − ½Δt a(0)`;
//! every case starts force-free (`a(0) = 0`), so the scenario's velocities are the
//! peer's. Positions, forces and moments are compared at the same step; native
//! velocities and spins are moved half a step forward (`+½Δt F/m`) to the full step
//! that LAMMPS reports. What is left is the contact or bond model, discussed per test.
//!
//! Run with `-- --nocapture` to see every measured error (VALIDATION.md, Cross-checks).

mod measured;
mod xcheck;

use xcheck::{Reference, check, run_recording, scenario};

/// L1: head-on collision, `pair_style granular` hooke, zero damping. The normal law is
/// the same (`F = kn δ`) and the tangential part is idle, so the two codes should agree
/// to round-off: tolerance 1e-9 of the scale (overlap, speed, peak force).
#[test]
fn head_on_collision_matches_lammps_hooke() {
    let r = Reference::load("lammps", "head_on");
    let (_, rec) = run_recording(scenario("xcheck_head_on.toml"), &r.steps());
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-6;
    let delta = 1.0 * (0.5 * m / 5e4f64).sqrt();
    let (mut ex, mut ev, mut ef) = (0.0f64, 0.0f64, 0.0f64);
    for id in [1, 2] {
        ex = ex.max(check("L1 head-on", &r, &rec, id, "x", delta, 1e-9));
        ev = ev.max(check("L1 head-on", &r, &rec, id, "vx", 0.5, 1e-9));
        ef = ef.max(check("L1 head-on", &r, &rec, id, "fx", 5e4 * delta, 1e-9));
    }
    measured::record("xcheck_lammps.l1_x", ex);
    measured::record("xcheck_lammps.l1_v", ev);
    measured::record("xcheck_lammps.l1_f", ef);
}

/// L2: sliding with a tangential history spring and the Coulomb limit (`fix wall/gran`
/// hooke + linear_history, spin not integrated, x velocity held by `fix setforce`,
/// whose recorded x force is the wall's tangential force). Both codes accumulate
/// `kt v Δt` per step and cap it at `μ F_n` by rescaling, so they agree to round-off:
/// 1e-9 of `μ F_n` (shear force) and of the static overlap (height).
#[test]
fn sliding_history_and_coulomb_limit_match_lammps() {
    let r = Reference::load("lammps", "sliding");
    let (_, rec) = run_recording(scenario("xcheck_sliding.toml"), &r.steps());
    let (mut ef, mut ez) = (0.0f64, 0.0f64);
    let mut slipped = false;
    for k in 0..r.rows.len() {
        let s = rec[&(r.get(k, "step") as u64)][&1];
        // LAMMPS's fx is the force on the ball; the native ball force likewise.
        ef = ef.max((s.force.x - r.get(k, "fx")).abs());
        ez = ez.max((s.pos.z - r.get(k, "z")).abs());
        slipped |= (r.get(k, "fx").abs() - 4.0).abs() < 1e-9;
    }
    assert!(slipped, "the reference must reach the Coulomb limit");
    println!(
        "L2 sliding: shear force error {:.3e} of mu Fn, height error {:.3e} of Fn/kn",
        ef / 4.0,
        ez / 1e-5
    );
    measured::record("xcheck_lammps.l2_shear", ef / 4.0);
    measured::record("xcheck_lammps.l2_height", ez / 1e-5);
    assert!(ef / 4.0 < 1e-9 && ez / 1e-5 < 1e-9);
}

/// L3: oblique frictional impact of a spinning ball on a ball at rest. The normal law
/// and the history spring are the same; what differs is where the tangential force acts
/// and how the relative velocity at the contact is taken (native: the contact point in
/// the middle of the overlap, lever arm `R − δ/2`; LAMMPS `pair granular`: see the
/// measured error). The difference is first order in `δ/R`: the tolerance is
/// `δ_max/R` (3.2e-3 here, δ_max = v sqrt(m*/kn)) of each velocity and spin scale.
#[test]
fn oblique_pair_impact_matches_lammps() {
    let r = Reference::load("lammps", "oblique_pair");
    let (_, rec) = run_recording(scenario("xcheck_oblique_pair.toml"), &r.steps());
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-6;
    let delta = 1.0 * (0.5 * m / 5e6f64).sqrt();
    let tol = delta / 0.01;
    let (mut ev, mut ew, mut ef) = (0.0f64, 0.0f64, 0.0f64);
    for id in [1, 2] {
        for q in ["vx", "vy"] {
            ev = ev.max(check("L3 oblique pair", &r, &rec, id, q, 1.0, tol));
        }
        // Spin scale: the spin a tangential impulse mu*m*v gives, 2.5 mu v / R.
        ew = ew.max(check(
            "L3 oblique pair",
            &r,
            &rec,
            id,
            "omegaz",
            2.5 * 0.3 * 1.0 / 0.01,
            tol,
        ));
        for q in ["fx", "fy"] {
            ef = ef.max(check("L3 oblique pair", &r, &rec, id, q, 5e6 * delta, tol));
        }
    }
    measured::record("xcheck_lammps.l3_v", ev);
    measured::record("xcheck_lammps.l3_omega", ew);
    measured::record("xcheck_lammps.l3_f", ef);
}

/// L4: ball-wall impact with friction (slip, then stick and roll) against
/// `fix wall/gran`. LAMMPS's wall lever arm is `R`, the native one `R − δ/2`, so the
/// spin-up differs at first order in `δ/R`; the tolerance is `δ_max/R` (7.4e-3) of the
/// velocity and spin scales.
#[test]
fn wall_impact_with_friction_matches_lammps() {
    let r = Reference::load("lammps", "wall_impact");
    let (_, rec) = run_recording(scenario("xcheck_wall_impact.toml"), &r.steps());
    let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.005f64.powi(3);
    let delta = 1.0 * (m / 1e6f64).sqrt();
    let tol = delta / 0.005;
    let c = |q: &str, scale: f64| check("L4 wall impact", &r, &rec, 1, q, scale, tol);
    measured::record("xcheck_lammps.l4_vx", c("vx", 1.0));
    measured::record("xcheck_lammps.l4_vz", c("vz", 1.0));
    measured::record("xcheck_lammps.l4_omega", c("omegay", 1.0 / 0.005));
    measured::record("xcheck_lammps.l4_fz", c("fz", 1e6 * delta));
    measured::record("xcheck_lammps.l4_fx", c("fx", 1e6 * delta));
}

/// L5: elastic response of one parallel bond against `bond_style bpm/rotational`
/// (`break no smooth no`), stiffness mapped as `Kr = k̄nĀ`, `Ks = k̄sĀ`, `Kt = k̄sJ̄`,
/// `Kb = k̄nĪ`. Native increments are PFC's incremental update; bpm/rotational takes
/// total rotations from the particle quaternions (Wang's swing-twist decomposition).
/// They agree to first order in the deformation (strains ~1e-5, rotations ~2e-5 rad
/// here). The normal spring agrees to 1e-5 of its scale (measured 1.5e-7); the twisting
/// moment differs by up to 1.0e-3 of its peak, an offset near its zero crossings of
/// 7.5e-4 of the bending moment (tolerance 3e-3). Halving Δt leaves every difference
/// unchanged: they are model conventions, not integration error (VALIDATION.md). The coupled shear-bending mode (shear force, its lever arm half
/// the bond length in both codes, and the bending spring) differs by up to 1.4e-3 of
/// its peak without drifting over five periods; its tolerance is 5e-3. Cross terms
/// (fz, tqy: rotation of the shear force by the twist, ~1e-5 of the loads) are checked
/// against the scale of the main component.
#[test]
fn bonded_pair_elastic_response_matches_bpm_rotational() {
    let r = Reference::load("lammps", "bonded_pair");
    let (w, rec) = run_recording(scenario("xcheck_bonded_pair.toml"), &r.steps());
    assert_eq!(w.bonds.intact_count(), 1, "the bond must stay intact");
    let peak = |q: &str| xcheck::max_diff(&r, &rec, 2, q).1;
    let (fx, fy, tqx, tqz) = (peak("fx"), peak("fy"), peak("tqx"), peak("tqz"));
    let c = |q: &str, scale: f64, tol: f64| check("L5 bonded pair", &r, &rec, 2, q, scale, tol);
    // normal spring (force along the bond) and twisting spring (moment about it)
    measured::record("xcheck_lammps.l5_normal", c("fx", fx, 1e-5));
    measured::record("xcheck_lammps.l5_twist", c("tqx", tqx, 3e-3));
    // displacement along the bond, scale v/omega_n = 0.01/1.15e6 m
    measured::record("xcheck_lammps.l5_axial", c("x", 0.01 / 1.15e6, 1e-5));
    // shear and bending, coupled
    measured::record("xcheck_lammps.l5_shear", c("fy", fy, 5e-3));
    measured::record("xcheck_lammps.l5_bending", c("tqz", tqz, 5e-3));
    measured::record("xcheck_lammps.l5_transverse", c("y", 0.02 / 1.15e6, 5e-3));
    // cross terms
    let cross = c("fz", fy, 5e-3).max(c("tqy", tqz, 5e-3));
    measured::record("xcheck_lammps.l5_cross", cross);
}

/// L6: a bonded block of 216 balls on a fixed wall, compressed by a platen at constant
/// speed (no damping, small random initial velocities), native against the same
/// scenario written out by the library's LAMMPS exporter (`io::peers::lammps`) and run there:
/// wall force against wall displacement. Normal springs, bonds (axial) and the platen
/// are the same model; the jitter excites bond shear and bending, where the bond
/// formulations differ at ~1e-3 of the shear loads (L5); those loads are themselves
/// ~1e-3 of the axial ones here, so the wall forces must agree to 1e-6 of the peak
/// platen force at every displacement (measured 3.9e-9), the platen displacement to
/// round-off.
#[test]
fn compressed_bonded_block_wall_force_matches_lammps() {
    let r = Reference::load("lammps", "compression");
    let sc = scenario("xcheck_compression.toml");
    let mut w = sc.world;
    w.prepare().unwrap();
    let (mut err_top, mut err_bottom, mut err_d, mut peak) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..r.rows.len() {
        let step = r.get(k, "step") as u64;
        while w.step < step {
            w.cycle().unwrap();
        }
        peak = peak.max(r.get(k, "wall2_fz").abs());
        err_top = err_top.max((w.walls[1].force.z - r.get(k, "wall2_fz")).abs());
        err_bottom = err_bottom.max((w.walls[0].force.z - r.get(k, "wall1_fz")).abs());
        err_d = err_d.max((w.walls[1].disp.z - r.get(k, "wall2_dz")).abs());
    }
    assert_eq!(w.step, 20_000);
    assert!(
        peak > 500.0,
        "the platen must load the block (peak {peak} N)"
    );
    println!(
        "L6 compression: peak platen force {peak:.4e} N; top force error {:.3e}, bottom {:.3e} of the peak; platen displacement error {err_d:.3e} m",
        err_top / peak,
        err_bottom / peak
    );
    measured::record("xcheck_lammps.l6_top", err_top / peak);
    measured::record("xcheck_lammps.l6_bottom", err_bottom / peak);
    measured::record("xcheck_lammps.l6_disp", err_d);
    assert!(err_top / peak < 1e-6 && err_bottom / peak < 1e-6);
    assert!(err_d < 1e-15);
}

/// The committed LAMMPS inputs of L6 are what the exporter writes today (a snapshot: it
/// pins the reference's provenance, not the physics, which L6 checks).
#[test]
fn exporter_writes_the_committed_compression_inputs() {
    let sc = scenario("xcheck_compression.toml");
    let dir = std::env::temp_dir().join(format!("xcheck-export-{}", std::process::id()));
    let opts = backfill_creep::io::peers::lammps::ExportOptions {
        steps: 20_000,
        output_every: 200,
        ..Default::default()
    };
    let s = backfill_creep::io::peers::lammps::export(&sc.world, &opts, &dir).unwrap();
    assert_eq!(
        (s.atoms, s.atom_types, s.bonds, s.bond_types),
        (216, 1, 540, 1)
    );
    let root =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("oracles/lammps/compression");
    for f in ["in.lammps", "data.lammps"] {
        let new = std::fs::read_to_string(dir.join(f)).unwrap();
        let old = std::fs::read_to_string(root.join(f)).unwrap();
        assert!(
            new == old,
            "{f}: the exporter output changed; rerun oracles/regenerate.sh"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `backfill-creep export lammps` writes both files, and the bond coefficients are the
/// stiffness mapping computed here by hand from the scenario's inputs:
/// `k̄n = Ē/(R_A+R_B)`, `k̄s = k̄n/κ̄`, `Kr = k̄nπR̄²`, `Ks = k̄sπR̄²`, `Kt = k̄sπR̄⁴/2`,
/// `Kb = k̄nπR̄⁴/4` (relative 1e-12: a few roundings).
#[test]
fn cli_export_writes_the_bond_stiffness_mapping() {
    let dir = std::env::temp_dir().join(format!("xcheck-cli-export-{}", std::process::id()));
    let scen = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples/xcheck_bonded_pair.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
        .args(["export", "lammps", "--scenario"])
        .arg(&scen)
        .arg("--out")
        .arg(&dir)
        .args(["--steps", "100"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("data.lammps").exists());
    let input = std::fs::read_to_string(dir.join("in.lammps")).unwrap();
    assert!(input.contains("bond_style      bpm/rotational overlay/pair yes smooth no"));
    let line = input
        .lines()
        .find(|l| l.starts_with("bond_coeff"))
        .expect("a bond_coeff line");
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(2)
        .map(|x| x.parse().unwrap())
        .collect();
    let pi = std::f64::consts::PI;
    let (e, kratio, r) = (7.0e9, 1.5, 1e-3);
    let kn = e / (2.0 * r);
    let ks = kn / kratio;
    let expect = [
        kn * pi * r * r,
        ks * pi * r * r,
        ks * pi * r.powi(4) / 2.0,
        kn * pi * r.powi(4) / 4.0,
    ];
    for (k, (got, want)) in v.iter().zip(expect).enumerate() {
        let rel = (got - want).abs() / want;
        println!(
            "export: bond coefficient {} = {got:e}, by hand {want:e}, relative {rel:.1e}",
            ["Kr", "Ks", "Kt", "Kb"][k]
        );
        measured::record(
            &format!("xcheck_lammps.x1_{}", ["kr", "ks", "kt", "kb"][k]),
            rel,
        );
        assert!(rel < 1e-12);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// L8: a rigid two-pebble clump released at rest under gravity onto a frictionless
/// wall, flat and tilted 0.3 rad, against LAMMPS `fix rigid` (the same state exported
/// by `io::peers::lammps`: `oracles/lammps/clump_drop_*.csv`). Frictionless, so the wall
/// force passes through the pebble centre and LAMMPS's wall lever arm `R` (L4) does not
/// matter. Left: (a) the start: the native leapfrog starts from `v(−Δt/2) = 0`,
/// LAMMPS from `v(0) = 0`, a velocity offset `½ g Δt` and a position offset growing as
/// `½ g Δt t` (4e-9 m at landing); (b) the rotation update: fix rigid's Richardson
/// quaternion iteration against the native midpoint rule, both second order. Positions
/// of both pebbles are compared against the drop height `h` = 0.1 mm; (a) bounds the
/// difference by about `g Δt t_end / h` = 1.2e-4 (the offset velocity over the run,
/// the bounce reverses it), tolerance 2.5e-4. Measured: 8.9e-5 (flat and tilted).
fn clump_drop(kind: &str) {
    let name = format!("clump_drop_{kind}");
    let r = Reference::load("lammps", &name);
    let (_, rec) = run_recording(scenario(&format!("xcheck_{name}.toml")), &r.steps());
    for q in ["x", "z"] {
        let mut e = 0.0f64;
        for id in [1, 2] {
            e = e.max(check(
                &format!("L8 clump drop {kind}"),
                &r,
                &rec,
                id,
                q,
                1e-4,
                2.5e-4,
            ));
        }
        measured::record(&format!("xcheck_lammps.l8_{kind}_{q}"), e);
    }
}

#[test]
fn flat_clump_drop_matches_lammps_fix_rigid() {
    clump_drop("flat");
}

#[test]
fn tilted_clump_drop_matches_lammps_fix_rigid() {
    clump_drop("tilted");
}

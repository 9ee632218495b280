//! Macro-stiffness oracle (issue 12 point 6): a bonded simple-cubic lattice of equal
//! spheres loaded along a lattice axis has a closed-form Young's modulus. It ties the
//! PFC4 ball-modulus convention (`src/world/material.rs`) and the parallel-bond
//! stiffness to the modulus a specimen shows.
//!
//! # Closed form
//! Balls of radius R sit on a simple-cubic lattice of spacing 2R (touching, gap 0);
//! every touching pair carries a linear contact and a parallel bond. Loaded along z by
//! equal forces F on the top layer (the bottom layer held), every z-column is a chain of
//! identical contacts in parallel with bonds, and the x/y contacts see no relative
//! displacement (neighbours in a layer move alike), so:
//!
//! * contact normal stiffness, PFC4 ball modulus (Potyondy & Cundall 2004, eq. 3 with
//!   `k_n = 4 R E_c` per ball in 3D, two balls in series): `k_n = (4RE_c)(4RE_c)/(8RE_c)
//!   = 2 R E_c`;
//! * parallel-bond normal stiffness (Potyondy & Cundall 2004, §2.2.2):
//!   `k̄_n = Ē_c/(R_A + R_B) = Ē_c/(2R)` per unit area, bond radius `R̄ = λ̄ R`,
//!   `Ā = π R̄²`, so `k̄_n Ā = π λ̄² R Ē_c / 2`;
//! * per ball, a column carries `F = (k_n + k̄_n Ā) δ` for a change δ of the spacing, over
//!   a cell of cross-section `(2R)²` and length 2R: `σ = F/(2R)²`, `ε = δ/(2R)`, so
//!
//!   `E = (k_n + k̄_n Ā) / (2R) = E_c + (π/4) λ̄² Ē_c`, and `ν = 0` exactly.
//!
//!   With Table 1's cement-tailings particles (E_c = Ē_c = 7 GPa, λ̄ = 1) that is
//!   `(1 + π/4) 7 GPa = 12.50 GPa`.
//!
//! The strain is measured between interior layers (no end effect). Also checked: the
//! apparent modulus from the top layer's displacement over a bottom platen, which puts
//! the ball-platen spring (PFC5 ball-facet rule `k_w = π R E*` of the wall material) in
//! series with the chain: `δ_top = F ((n_z − 1)/(k_n + k̄_n Ā) + 1/k_w)`.
//!
//! Tolerance: the relation is exactly linear (the bond's normal force is the sum of
//! `k̄_n Ā v Δt` increments, which telescopes to `k̄_n Ā δ` for collinear motion; the
//! linear contact is `k_n` × overlap), so the only error is the residual of the damped
//! equilibrium (ratio limit 1e-12 of the contact forces): 1e-6 relative is a wide
//! margin above that and far below any convention error (a factor 2 or π/4).

mod measured;

use backfill_creep::World;
use backfill_creep::dem::world::Load;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::{BondMaterial, LinearAtBonding};
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::wall::Wall;
use backfill_creep::dem::world::{Settings, TimeStep};
use glam::DVec3;
use std::f64::consts::PI;

const R: f64 = 2.0e-3;
const E_C: f64 = 7.0e9;
const E_BAR: f64 = 7.0e9;
const LAMBDA: f64 = 1.0;
const E_WALL: f64 = 4.0 / PI * 33.5e9;
const NX: usize = 3;
const NZ: usize = 8;
/// Force per top-layer ball, N: σ = F/(2R)² = 1 MPa, ε ≈ 8e-5 (small strain).
const F: f64 = 16.0;

/// The lattice on a fixed bottom platen (z = 0), Table 1 cement particles and bonds
/// (strengths out of reach), loads `−F ẑ` on the top layer; returns the world and the
/// ball index of (ix, iy, iz).
fn lattice() -> World {
    let mut w = World::new(Settings {
        timestep: TimeStep::Auto { safety: 0.5 },
        damping: 0.7,
        skin: 0.25 * R,
        ..Settings::default()
    });
    w.materials.push(Material {
        name: "cement-tailings".into(),
        density: 2000.0,
        friction: 0.4,
        stiffness: Stiffness::BallModulus {
            emod_pa: E_C,
            kratio: 0.8,
        },
    });
    w.materials.push(Material {
        name: "platen".into(),
        density: 0.0,
        friction: 0.0,
        stiffness: Stiffness::EffectiveModulus {
            emod_pa: E_WALL,
            kratio: 0.0,
        },
    });
    w.walls
        .push(Wall::new(1, DVec3::ZERO, DVec3::Z, DVec3::ZERO, 1));
    for iz in 0..NZ {
        for iy in 0..NX {
            for ix in 0..NX {
                let x = DVec3::new(
                    2.0 * R * ix as f64,
                    2.0 * R * iy as f64,
                    R + 2.0 * R * iz as f64,
                );
                let id = w.balls.len() as u64 + 1;
                w.balls
                    .push(id, x, DVec3::ZERO, DVec3::ZERO, R, 2000.0, 0, Fixity::FREE);
            }
        }
    }
    w.bond_materials.push(BondMaterial {
        radius_multiplier: LAMBDA,
        emod: E_BAR,
        tensile_strength: 1e30,
        cohesion: 1e30,
        psc: None,
        ..BondMaterial::table1_cement_tailings()
    });
    // Lattice neighbours are at gap 0, diagonals at 2(√2 − 1)R: bond gap 1e-3 R.
    let made = w.install_bonds_with(1e-3 * R, LinearAtBonding::Keep, 7, |_, _, _| Some(0));
    assert_eq!(made, NX * NX * (NZ - 1) + 2 * NZ * NX * (NX - 1));
    let top0 = (NZ - 1) * NX * NX;
    for k in 0..NX * NX {
        w.loads.push(Load {
            ball: (top0 + k) as u32,
            force: DVec3::new(0.0, 0.0, -F),
            moment: DVec3::ZERO,
            start: 0.0,
            ramp: 0.0,
        });
    }
    w
}

fn index(ix: usize, iy: usize, iz: usize) -> usize {
    iz * NX * NX + iy * NX + ix
}

#[test]
fn simple_cubic_lattice_modulus_is_closed_form() {
    let mut w = lattice();
    w.prepare().unwrap();
    let z0: Vec<DVec3> = w.balls.pos.clone();
    let ok = w.equilibrate(1e-12, 50, 400_000).unwrap();
    assert!(
        ok,
        "no equilibrium: ratio {:.2e} after {} steps",
        w.equilibrium_ratio(),
        w.step
    );

    // Closed forms (module doc), from the inputs only.
    let kn = (4.0 * R * E_C) * (4.0 * R * E_C) / (4.0 * R * E_C + 4.0 * R * E_C);
    let rbar = LAMBDA * R;
    let kbar_a = E_BAR / (2.0 * R) * PI * rbar * rbar;
    let e_closed = (kn + kbar_a) / (2.0 * R);
    let sigma = F / (2.0 * R * 2.0 * R);

    // Interior strain: layers 2 and NZ − 3, every column.
    let (k1, k2) = (2, NZ - 3);
    let mut e_worst = 0.0f64;
    let mut lateral = 0.0f64;
    for iy in 0..NX {
        for ix in 0..NX {
            let (a, b) = (index(ix, iy, k1), index(ix, iy, k2));
            let l0 = z0[b].z - z0[a].z;
            let l = w.balls.pos[b].z - w.balls.pos[a].z;
            let eps = (l0 - l) / l0;
            let e = sigma / eps;
            e_worst = e_worst.max((e / e_closed - 1.0).abs());
        }
    }
    for (x, x0) in w.balls.pos.iter().zip(&z0) {
        let d = *x - *x0;
        lateral = lateral.max(d.x.abs()).max(d.y.abs());
    }
    let nu = lateral / (NX as f64 * 2.0 * R) / (sigma / e_closed);

    // Platen in series: the top layer's settlement.
    let kw = PI * R * E_WALL;
    let dtop_closed = F * ((NZ - 1) as f64 / (kn + kbar_a) + 1.0 / kw);
    let mut dtop_worst = 0.0f64;
    for iy in 0..NX {
        for ix in 0..NX {
            let i = index(ix, iy, NZ - 1);
            let d = z0[i].z - w.balls.pos[i].z;
            dtop_worst = dtop_worst.max((d / dtop_closed - 1.0).abs());
        }
    }
    let h = z0[index(0, 0, NZ - 1)].z;
    let e_apparent = sigma * h / dtop_closed;
    println!(
        "SC lattice {NX}x{NX}x{NZ}, R = {R} m: closed form E = {:.4} GPa = {:.4} E_c \
         (k_n = {kn:.4e} N/m, k̄_n Ā = {kbar_a:.4e} N/m); interior modulus error {e_worst:.2e}; \
         lateral displacement {lateral:.1e} m (ν = {nu:.1e}); top-layer settlement over the \
         platen error {dtop_worst:.2e} (apparent E from the platen {:.4} GPa); {} steps",
        e_closed / 1e9,
        e_closed / E_C,
        e_apparent / 1e9,
        w.step
    );
    measured::record("specimen03_lattice_modulus.e_over_ec", e_closed / E_C);
    measured::record("specimen03_lattice_modulus.interior_err", e_worst);
    measured::record("specimen03_lattice_modulus.platen_err", dtop_worst);
    measured::record("specimen03_lattice_modulus.nu", nu);
    assert!(e_worst < 1e-6, "interior modulus off by {e_worst:.3e}");
    assert!(dtop_worst < 1e-6, "settlement off by {dtop_worst:.3e}");
    assert!(nu.abs() < 1e-9, "ν = {nu:e}, expected 0");
}

/// Least-squares slope of y over x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Initial modulus and Poisson ratio of a specimen: the UCS procedure (damping 0.7,
/// 0.1/s) to an axial strain of 1e-4 (no bond breaks), least-squares slopes of stress
/// and lateral strain over 3e-5 to 1e-4 (the same window as L7).
fn initial_moduli(s: &backfill_creep::specimen::genesis::Specimen) -> (f64, f64) {
    initial_moduli_at(
        s,
        backfill_creep::results::ucs::UcsSettings::default().strain_rate_per_s,
    )
}

/// [`initial_moduli`] at the platens' strain rate `rate`, 1/s.
fn initial_moduli_at(s: &backfill_creep::specimen::genesis::Specimen, rate: f64) -> (f64, f64) {
    use backfill_creep::procedure::ucs::run_ucs;
    use backfill_creep::results::ucs::UcsSettings;
    let e0 = s.axial_strain();
    let r = run_ucs(
        s,
        &UcsSettings {
            max_strain: e0 + 1e-4,
            record_every: 20,
            strain_rate_per_s: rate,
            ..UcsSettings::default()
        },
    )
    .expect("UCS");
    assert_eq!(r.cracks_tension + r.cracks_shear, 0, "elastic range");
    let sel = |f: &dyn Fn(&backfill_creep::results::ucs::UcsPoint) -> f64| -> Vec<(f64, f64)> {
        r.curve
            .iter()
            .filter(|p| p.axial_strain - e0 >= 3e-5)
            .map(|p| (p.axial_strain - e0, f(p)))
            .collect()
    };
    let e = slope(&sel(&|p| p.axial_stress_pa));
    let nu = slope(&sel(&|p| p.lateral_strain));
    (e, nu)
}

/// The test-resolution cement-only and Type-I specimens with their UCS-procedure moduli
/// at the default rate (built once, shared by the tests below).
fn specimens() -> &'static [(backfill_creep::specimen::genesis::Specimen, (f64, f64)); 2] {
    use backfill_creep::specimen::genesis::build;
    use backfill_creep::specimen::spec::{
        HomogeneousMaterial, Resolution, SpecimenSpec, SpecimenType,
    };
    static S: std::sync::OnceLock<[(backfill_creep::specimen::genesis::Specimen, (f64, f64)); 2]> =
        std::sync::OnceLock::new();
    S.get_or_init(|| {
        // Two independent specimens, one thread each.
        let one = |spec: SpecimenSpec| {
            let s = build(&spec).unwrap();
            let m = initial_moduli(&s);
            (s, m)
        };
        std::thread::scope(|t| {
            let typ1 = t.spawn(|| one(SpecimenSpec::preset(SpecimenType::I, Resolution::Test)));
            let cem = one(SpecimenSpec::homogeneous(
                HomogeneousMaterial::Cement,
                Resolution::Test,
            ));
            [cem, typ1.join().unwrap()]
        })
    })
}

/// Hashin-Shtrikman lower bound for rigid spherical inclusions at volume fraction c in
/// a matrix (E_m, ν_m) (Hashin & Shtrikman 1963; with the inclusion moduli → ∞:
/// `K = K_m + c(3K_m + 4G_m)/(3(1 − c))`,
/// `G = G_m + 5cG_m(3K_m + 4G_m)/(6(1 − c)(K_m + 2G_m))`, `E = 9KG/(3K + G)`). It
/// equals the Mori-Tanaka estimate, the usual one for inclusions in a connected matrix
/// (the cement here); the upper bound is infinite for rigid inclusions.
fn hs_lower_rigid(e_m: f64, nu_m: f64, c: f64) -> f64 {
    let k_m = e_m / (3.0 * (1.0 - 2.0 * nu_m));
    let g_m = e_m / (2.0 * (1.0 + nu_m));
    let k = k_m + c * (3.0 * k_m + 4.0 * g_m) / (3.0 * (1.0 - c));
    let g = g_m + 5.0 * c * g_m * (3.0 * k_m + 4.0 * g_m) / (6.0 * (1.0 - c) * (k_m + 2.0 * g_m));
    9.0 * k * g / (3.0 * k + g)
}

/// Point 6's report: the initial moduli of the test-resolution cement-only and Type-I
/// specimens over the particle modulus E_c = 7 GPa, and the Type-I/cement ratio
/// against the rigid-inclusion estimate above at the specimen's rock fraction (rock-ball
/// volume over all ball volume: the clumps are rigid). Asserted: rocks stiffen the
/// specimen, `E_I > E_cement` (rigid inclusions in a connected matrix cannot soften it:
/// the HS lower bound exceeds E_m for any c > 0). The numbers are reported in
/// VALIDATION (row M2) next to Potyondy & Cundall (2004); they are findings, not
/// pass marks.
#[test]
fn specimen_moduli_over_particle_modulus() {
    let [(_, (e_c, nu_c)), (typ1, (e_1, nu_1))] = specimens();
    let (e_c, nu_c, e_1, nu_1) = (*e_c, *nu_c, *e_1, *nu_1);
    let b = &typ1.world.balls;
    let vol = |i: usize| b.radius[i].powi(3);
    let c = (0..b.len())
        .filter(|&i| b.rock[i] != backfill_creep::dem::world::ball::NO_ROCK)
        .map(vol)
        .sum::<f64>()
        / (0..b.len()).map(vol).sum::<f64>();
    let hs = hs_lower_rigid(e_c, nu_c, c) / e_c;
    println!(
        "initial moduli: cement-only {:.2} GPa (E/E_c {:.2}, ν {:.3}), Type-I {:.2} GPa \
         (E/E_c {:.2}, ν {:.3}); Type-I/cement {:.3} against the rigid-inclusion HS lower \
         bound {hs:.3} at c = {c:.3}",
        e_c / 1e9,
        e_c / E_C,
        nu_c,
        e_1 / 1e9,
        e_1 / E_C,
        nu_1,
        e_1 / e_c
    );
    measured::record("specimen03_lattice_modulus.cement_e_gpa", e_c / 1e9);
    measured::record("specimen03_lattice_modulus.cement_e_over_ec", e_c / E_C);
    measured::record("specimen03_lattice_modulus.cement_nu", nu_c);
    measured::record("specimen03_lattice_modulus.type_i_e_gpa", e_1 / 1e9);
    measured::record("specimen03_lattice_modulus.type_i_e_over_ec", e_1 / E_C);
    measured::record("specimen03_lattice_modulus.ratio", e_1 / e_c);
    measured::record("specimen03_lattice_modulus.hs_ratio", hs);
    measured::record("specimen03_lattice_modulus.rock_fraction", c);
    assert!(e_1 > e_c, "rocks must stiffen the specimen");
}

/// The rock-cement interface of [`static_modulus`].
#[derive(Clone, Copy, PartialEq)]
enum Interface {
    /// As genesis built it (Table 1).
    AsBuilt,
    /// As a perfectly bonded rigid inclusion would have it: the interface bond's
    /// compliance only over the cement ball's half (`k̄ = Ē/R_cement` for Ē/(R_A+R_B)),
    /// and the contact's the cement ball's half-spring alone (the rock's half rigid).
    RigidRock,
    /// Both interface bond stiffnesses times this.
    Scaled(f64),
}

/// Static modulus of a specimen's network by the implicit solve (issue 27 point 4,
/// issue 28): the top platen servo-held at `σ_lo` and then at `σ_hi` (the bottom platen
/// fixed, damping irrelevant: no cycling), each state solved exactly (ratios 1e-9), and
/// `E = (σ_hi − σ_lo)/(ε_hi − ε_lo)` with the UCS procedure's own stress (mean platen
/// force over πR²) and strain (platen separation over the reference height).
/// `mode` sets the stiffness of the rock-cement interface (bonds and contacts between a
/// rock pebble and a cement ball) before the first solve.
fn static_modulus(
    s: &backfill_creep::specimen::genesis::Specimen,
    sigma_lo: f64,
    sigma_hi: f64,
    mode: Interface,
) -> f64 {
    use backfill_creep::dem::equilibrium::{Criterion, EquilibriumTest};
    use backfill_creep::dem::implicit::ImplicitSettings;
    use backfill_creep::dem::world::ball::NO_ROCK;
    use backfill_creep::dem::world::servo::Servo;
    use backfill_creep::specimen::genesis::TOP;
    let mut s = s.clone();
    let area = PI * s.spec.radius_m.powi(2);
    {
        let w = &mut s.world;
        for wall in &mut w.walls {
            wall.velocity = DVec3::ZERO;
        }
        w.servos.clear();
        w.servos.push(Servo::new(TOP as u32, sigma_lo * area, 0.05));
        let rock = &w.balls.rock;
        let interface = |a: usize, b: usize| (rock[a] == NO_ROCK) != (rock[b] == NO_ROCK);
        // The cement ball of an interface pair.
        let cement = |a: usize, b: usize| if rock[a] == NO_ROCK { a } else { b };
        for k in 0..w.bonds.rec.len() {
            let (a, b) = (w.bonds.a[k] as usize, w.bonds.b[k] as usize);
            if !interface(a, b) {
                continue;
            }
            let f = match mode {
                Interface::AsBuilt => 1.0,
                // k̄ = Ē/(R_A + R_B) counts the rock pebble's half as cement.
                Interface::RigidRock => {
                    (w.balls.radius[a] + w.balls.radius[b]) / w.balls.radius[cement(a, b)]
                }
                Interface::Scaled(f) => f,
            };
            w.bonds.rec[k].kn *= f;
            w.bonds.rec[k].ks *= f;
        }
        if mode == Interface::RigidRock {
            for k in 0..w.contacts.len() {
                let (a, b) = (w.contacts.a[k] as usize, w.contacts.b[k] as usize);
                if interface(a, b) {
                    let c = cement(a, b);
                    let m = &w.materials[w.balls.material[c] as usize];
                    let r = w.balls.radius[a].min(w.balls.radius[b]);
                    let (kn, ks) = m.ball_half_spring(w.balls.radius[c], r);
                    w.contacts.rec[k].params.kn = kn;
                    w.contacts.rec[k].params.ks = ks;
                }
            }
        }
        if mode != Interface::AsBuilt {
            // Stiffer bonds draw more load: strengths out of reach, so that the
            // measurement is of the stiffness alone.
            for r in &mut w.bonds.rec {
                r.sigma_c = 1e30;
                r.cohesion = 1e30;
            }
        }
        w.settings.damping = 0.7;
        w.prepare().unwrap();
    }
    let state = |s: &mut backfill_creep::specimen::genesis::Specimen, target: f64| {
        s.world.servos[0].target_force = target * area;
        let cracks = s.world.cracks.len();
        // The explicit default's equilibrium first (a step of the load moves many
        // contacts between states at once, and the solve's contact-state iteration is
        // built for the small changes between corrosion steps), then the exact one.
        let near = s
            .world
            .equilibrate_by(&EquilibriumTest::cycled(
                Criterion::Both,
                1e-4,
                1e-2,
                400_000,
            ))
            .unwrap();
        assert!(near.reached, "{near:?}");
        let r = s.world.solve_static(&ImplicitSettings::default()).unwrap();
        assert_eq!(r.fallback, None, "{r:?}");
        assert_eq!(s.world.cracks.len(), cracks, "a bond broke");
        (s.axial_stress(), s.axial_strain())
    };
    let (a, ea) = state(&mut s, sigma_lo);
    let (b, eb) = state(&mut s, sigma_hi);
    (b - a) / (eb - ea)
}

/// The Type-I and cement-only moduli of the UCS procedure (an explicit, damped test at a
/// platen strain rate) against the static modulus of the same network over the same
/// stress window, found by the implicit solve: a method that shares the force laws but
/// not the dynamics (no mass, damping, time step or loading rate).
///
/// The two differ by the loading rate's effect: the platens' force lags the specimen's
/// static response by the inertia and damping of the balls, which vanish with the rate.
/// So the UCS test is also run at half the rate. Tolerances:
/// * the UCS modulus at the default rate (0.1/s) within 1.5 % of the static one: the
///   rate effect measured by halving the rate is below 1 % on both specimens (VALIDATION
///   M3), and the least-squares slope over a 20-step record adds a scatter of a few 1e-3
///   (the two rates' moduli differ by up to 0.5 % with no common sign);
/// * the zero-rate extrapolation `2E(0.05) − E(0.1)` (first order in the rate) within
///   1 %: the rate effect removed, what is left is that scatter.
///
/// A loading too fast for the specimen (a planted default of 1/s instead of 0.1/s) or a
/// dynamic artefact in the force a platen reports fails the first; a convention error
/// (the ball-modulus rule, a bond stiffness factor) moves both methods alike and is M1's.
///
/// It also measures how much of the gap to the rigid-inclusion bound (M2) the
/// rock-cement interface accounts for: the Type-I static modulus with the interface
/// bonds' stiffness × 100 (a nearly rigid bond, as the continuum bound assumes; every
/// bond's strength out of reach, as stiffer bonds draw more load) over the cement-only
/// static modulus. Reported, not asserted.
#[test]
fn specimen_modulus_matches_static_modulus_of_the_network() {
    let [(cem, (e_cem, _)), (typ1, (e_typ1, _))] = specimens();
    let mut statics = Vec::new();
    // The slow UCS and the static modulus of each specimen (independent runs, one
    // thread each).
    let measure = |s: &'static backfill_creep::specimen::genesis::Specimen, e_fast: f64| {
        let (e_slow, _) = initial_moduli_at(s, 0.05);
        // The UCS window (strain 3e-5 to 1e-4 above the seated state) in stress.
        let s0 = s.axial_stress();
        let (lo, hi) = (s0 + 3e-5 * e_fast, s0 + 1e-4 * e_fast);
        (
            e_slow,
            lo,
            hi,
            static_modulus(s, lo, hi, Interface::AsBuilt),
        )
    };
    let results = std::thread::scope(|t| {
        let i = t.spawn(|| measure(typ1, *e_typ1));
        [measure(cem, *e_cem), i.join().unwrap()]
    });
    for ((name, s, e_fast), (e_slow, lo, hi, e_static)) in
        [("cement", cem, *e_cem), ("type_i", typ1, *e_typ1)]
            .into_iter()
            .zip(results)
    {
        let rate_effect = 2.0 * (e_fast - e_slow);
        let extrapolated = 2.0 * e_slow - e_fast;
        eprintln!(
            "{name}: UCS modulus {:.4} GPa at 0.1/s, {:.4} GPa at 0.05/s; static {:.4} GPa; \
             rate effect at 0.1/s {:+.2e}, UCS − static {:+.2e}, zero-rate extrapolation − \
             static {:+.2e} (relative)",
            e_fast / 1e9,
            e_slow / 1e9,
            e_static / 1e9,
            rate_effect / e_static,
            (e_fast - e_static) / e_static,
            (extrapolated - e_static) / e_static
        );
        measured::record(
            &format!("specimen03_lattice_modulus.{name}_static_e_gpa"),
            e_static / 1e9,
        );
        measured::record(
            &format!("specimen03_lattice_modulus.{name}_ucs_minus_static"),
            (e_fast - e_static) / e_static,
        );
        measured::record(
            &format!("specimen03_lattice_modulus.{name}_rate_effect"),
            rate_effect / e_static,
        );
        measured::record(
            &format!("specimen03_lattice_modulus.{name}_extrapolated_minus_static"),
            (extrapolated - e_static) / e_static,
        );
        approx::assert_relative_eq!(e_fast, e_static, max_relative = 0.015);
        approx::assert_relative_eq!(extrapolated, e_static, max_relative = 0.01);
        statics.push((s, lo, hi, e_static));
    }
    let (s, lo, hi, e_i) = statics[1];
    let e_c = statics[0].3;
    let (e_rigid, e_stiff) = std::thread::scope(|t| {
        let stiff = t.spawn(|| static_modulus(s, lo, hi, Interface::Scaled(100.0)));
        (
            static_modulus(s, lo, hi, Interface::RigidRock),
            stiff.join().unwrap(),
        )
    });
    eprintln!(
        "Type-I / cement static: {:.3}; with the interface of a perfectly bonded rigid \
         rock {:.3}; with the interface bonds 100 times stiffer {:.3}",
        e_i / e_c,
        e_rigid / e_c,
        e_stiff / e_c
    );
    measured::record("specimen03_lattice_modulus.static_ratio", e_i / e_c);
    measured::record(
        "specimen03_lattice_modulus.rigid_interface_ratio",
        e_rigid / e_c,
    );
    measured::record(
        "specimen03_lattice_modulus.stiff_interface_ratio",
        e_stiff / e_c,
    );
}

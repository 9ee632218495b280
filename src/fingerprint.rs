//! The physics fingerprint, and the stamps of the stored records (issue 27, point 1).
//!
//! Many numbers VALIDATION.md quotes come from records no `cargo test` remakes: the values
//! of heavy `#[ignore]`d runs in `validation/ignored.json`, the calibration and study
//! records under `validation/`, the frozen creep histories in `tests/data/` and the
//! solver's static-fatigue curve in `oracles/psc/`. Each is listed in
//! `validation/records.json` with the command that regenerates it and the fingerprint of
//! the physics that made it; `cargo run --example validation -- check` fails when a
//! record's fingerprint is not [`current`] (see [`check_records`]).
//!
//! **What the fingerprint is.** The 64-bit FNV-1a ([`crate::hash::Fnv1a`]) of the final
//! state of a short canonical run, as 16 hex digits. The state is hashed through its
//! serde form ([`StateHasher`]), the form a checkpoint writes and resumes bit for bit
//! from: every field of every [`World`] in declaration order (materials; balls with
//! their positions, velocities, spins, forces, moments, displacements and masses;
//! clumps; walls with their forces and displacements; loads; settings; bond materials;
//! the bond records with their forces, moments, radii and strengths; cracks; PSC time;
//! servos; both contact lists with their forces and shear displacements; the neighbour
//! state; the energy ledger; time, step and time steps), each `f64` by `to_bits`, each
//! integer by its bytes, each sequence with its length, each option and enum variant by
//! a tag. Field names are not hashed (a rename is not a change of physics); an order of
//! fields is.
//!
//! **The canonical run** (about 3 s in the test profile on a loaded 2-core machine; [`canonical_parts`]):
//! 1. *vessel*: 16 frictional balls (a 2 × 2 × 4 lattice with seeded velocity jitter)
//!    in an analytic cylinder wall between two planar walls, under gravity, local
//!    damping 0.7, automatic time step; two of the balls are one rigid clump; the
//!    others are bonded by parallel bonds with scattered strengths (installation rule);
//!    the top wall is servo-driven to a target force. 1 500 cycles, then an equilibrium
//!    by the average-ratio test, then the PSC loop (accuracy-controlled step, at most 25
//!    corrosion steps) with the servo holding its force. Covers the linear law with
//!    Coulomb slip (slip dissipation is booked), clump motion, servo, damping, the bond
//!    law and the equilibrium test. Not yet as meant: as tuned today the vessel's PSC
//!    loop takes no corrosion step (it ends at its first equilibrium), and no ball
//!    touches the cylinder at the end (the cylinder is in the neighbour search and the
//!    wall list, so its geometry is hashed, but its contact law may not be exercised);
//!    corrosion is exercised by part 4.
//! 2. *tension*: a bonded pair pulled apart along its axis by a ramped load until the
//!    bond breaks in tension (Formula (1), tensile side).
//! 3. *shear*: the same pair loaded across its axis, the tensile strength out of
//!    reach, until the bond breaks in shear (Formula (1), shear side).
//! 4. *static fatigue*: one bond held at 0.6 of its strength, corroded by the PSC loop
//!    (psc.fis step control) until it breaks: a crack made by corrosion.
//! 5. *fit*: `fit_creep_record` of a fixed synthetic accelerating creep curve (eq (2),
//!    eq (7) and the accelerating-stage fit): the report, numbers and messages. This
//!    part is the *fit fingerprint* ([`Fingerprints::fit`]), kept apart from the physics
//!    fingerprint (the other parts): a record quoting fitted creep-law numbers carries
//!    both ([`Record::fit_fingerprint`]), so that a change of the fit stales only those.
//! 6. *genesis*: a tiny Type-I specimen (radius 12 mm, height 30 mm, balls of 1.5-2.5 mm,
//!    two rocks made clumps, the joint band) built by `specimen::genesis::build`: the
//!    radius expansion, grain scaling, floater removal, rock assignment, bond
//!    installation of both bond materials, and the specimen's final world.
//!
//! 7. *implicit*: the tiny specimen of part 6, its top platen servo-held at 4 MPa,
//!    cycled to the explicit equilibrium, then 30 corrosion steps of the PSC loop with
//!    the implicit quasi-static equilibrium ([`crate::dem::implicit`]): the solve's
//!    assembly, factor, accelerated iterations, return mapping, fallbacks and counts.
//!    This part is the *implicit fingerprint* ([`Fingerprints::implicit`]), kept apart
//!    from the physics fingerprint as the fit's is: the option is not the default, so
//!    no record but those made with it ([`Record::implicit_fingerprint`]) depends on it.
//!
//! **What it does not cover.** Code a record depends on that none of these runs reaches:
//! the UCS and creep procedures' own control (load ramps, stage detection, monitors,
//! the post-failure stage, study collection and findings, the calibration's fit of
//! ln t_f), output formatting, and the preset specimens themselves (the genesis above
//! is a small specimen, not the test or default preset: a change that acts only at
//! their sizes, e.g. a rock-layout path taken only with many rocks, is caught only if
//! it also changes the tiny one). A change of the study presets or scenarios is caught
//! by the scenario hashes of `tests/study04_shipped_study.rs`, not here. The
//! fingerprint tells that the physics changed, not whether a record's numbers moved:
//! a record stamped with an old fingerprint may still be right, but it must be
//! regenerated (or its stamp renewed by someone who has shown that it is) before
//! `check` passes.
//!
//! **Determinism.** The run is single-threaded and seeded, as every run of the crate;
//! two calls give the same fingerprint (its unit tests and `tests/record01_fingerprint.rs`).

use crate::dem::corrosion::{PscOutcome, PscSettings, StepControl, run_psc};
use crate::dem::equilibrium::{Criterion, EquilibriumTest};
use crate::dem::world::World;
use crate::dem::world::material::Stiffness;
use crate::dem::world::servo::Servo;
use crate::dem::world::wall::Wall;
use crate::error::Result;
use crate::hash::Fnv1a;
use crate::io::input::scenario;
use glam::DVec3;
use serde::Serialize;

/// A change of the canonical run's inputs, for tests that the fingerprint sees a change
/// of one unit in the last place of one law's input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Nudge {
    /// The canonical run as it is.
    #[default]
    None,
    /// The vessel's ball modulus (`emod_pa` of its grain material) one ulp up.
    GrainModulusUlp,
}

/// The three fingerprints of the code as it stands: the physics (every canonical part
/// but the fit and the implicit solve), the creep-law fit (the `fit` part) and the
/// implicit quasi-static solve (the `implicit` part).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fingerprints {
    /// Of the physics: [`fingerprint_with`].
    pub physics: String,
    /// Of the creep-law fit: [`FIT_PART`] alone.
    pub fit: String,
    /// Of the implicit quasi-static equilibrium: [`IMPLICIT_PART`] alone.
    pub implicit: String,
}

/// The canonical part that is the creep-law fit, fingerprinted apart from the physics: a
/// change of the fit moves only the records that quote fitted numbers (those with a
/// `fit_fingerprint`), not the others.
pub const FIT_PART: &str = "fit";

/// The canonical part that is the implicit quasi-static equilibrium
/// ([`crate::dem::implicit`]), fingerprinted apart: the option is not the default, so a
/// change of it moves only the records made with it (those with an
/// `implicit_fingerprint`). It is not in the physics fingerprint, so a record made with
/// the implicit equilibrium carries both.
pub const IMPLICIT_PART: &str = "implicit";

/// The physics fingerprint as it stands: [`fingerprint_with`] without a nudge.
pub fn current() -> String {
    fingerprint_with(Nudge::None).expect("the canonical run runs")
}

/// The three fingerprints as they stand (one canonical run).
pub fn current_both() -> Fingerprints {
    fingerprints_with(Nudge::None).expect("the canonical run runs")
}

/// The three fingerprints of the canonical run with `nudge` applied (16 hex digits each).
pub fn fingerprints_with(nudge: Nudge) -> Result<Fingerprints> {
    let (mut physics, mut fit, mut implicit) = (
        StateHasher::default(),
        StateHasher::default(),
        StateHasher::default(),
    );
    for (name, part) in canonical_parts(nudge)? {
        let h = match name {
            FIT_PART => &mut fit,
            IMPLICIT_PART => &mut implicit,
            _ => &mut physics,
        };
        h.str(name);
        h.u64(part);
    }
    Ok(Fingerprints {
        physics: format!("{:016x}", physics.value()),
        fit: format!("{:016x}", fit.value()),
        implicit: format!("{:016x}", implicit.value()),
    })
}

/// The physics fingerprint of the canonical run with `nudge` applied (16 hex digits):
/// every part but [`FIT_PART`].
pub fn fingerprint_with(nudge: Nudge) -> Result<String> {
    Ok(fingerprints_with(nudge)?.physics)
}

/// The canonical run's parts, each with the hash of its final state (module doc).
pub fn canonical_parts(nudge: Nudge) -> Result<Vec<(&'static str, u64)>> {
    Ok(vec![
        ("vessel", hash_of(&vessel(nudge)?)),
        ("tension", hash_of(&pair(PairLoad::Tension)?)),
        ("shear", hash_of(&pair(PairLoad::Shear)?)),
        ("static_fatigue", hash_of(&static_fatigue()?)),
        ("fit", hash_of(&fit())),
        ("genesis", hash_of(&genesis()?)),
        (IMPLICIT_PART, hash_of(&implicit()?)),
    ])
}

/// The FNV-1a of `value`'s serde form (see [`StateHasher`]).
pub fn hash_of<T: Serialize + ?Sized>(value: &T) -> u64 {
    let mut h = StateHasher::default();
    value
        .serialize(&mut h)
        .expect("hashing a value cannot fail");
    h.value()
}

const VESSEL: &str = r#"
version = 1
[solver]
steps = 1500
damping = 0.7
timestep_safety = 0.5
runaway_factor = 1e9
gravity_m_s2 = [0.0, 0.0, -9.81]
[[materials]]
name = "grain"
density_kg_m3 = 2650.0
friction = 0.3
stiffness = { convention = "effective_modulus", emod_pa = 5.0e7, kratio = 1.5 }
[[materials]]
name = "wall"
friction = 0.2
stiffness = { convention = "effective_modulus", emod_pa = 5.0e7, kratio = 1.5 }
[[lattice]]
id_start = 1
material = "grain"
radius_m = 0.002
origin_m = [-0.00205, -0.00205, 0.0021]
count = [2, 2, 4]
spacing_m = 0.0041
velocity_jitter_m_s = 0.05
seed = 27
[[clumps]]
id = 100
balls = [15, 16]
[[walls]]
id = 1
material = "wall"
point_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[walls]]
id = 2
material = "wall"
point_m = [0.0, 0.0, 0.0172]
normal = [0.0, 0.0, -1.0]
[[bond_materials]]
name = "b"
emod_pa = 5.0e7
kratio = 1.5
radius_multiplier = 0.8
tensile_strength_pa = 2.0e5
tensile_strength_sd_pa = 5.0e4
cohesion_pa = 2.0e5
cohesion_sd_pa = 5.0e4
friction_angle_deg = 20.0
psc = { beta1_m_s = 1.0e-7, beta2 = 6.0, sigma_a_pa = 1.0e3 }
[[bond_install]]
material = "b"
gap_m = 2.0e-4
seed = 5
[[servos]]
wall = 2
target_force_n = 3.0
velocity_limit_m_s = 0.05
"#;

/// What the canonical run did, for the test that it exercises what the module doc says
/// (crack counts are (tension, shear)).
#[derive(Clone, Debug, PartialEq)]
pub struct Exercised {
    /// Cracks of the tension pair.
    pub tension: (usize, usize),
    /// Cracks of the shear pair.
    pub shear: (usize, usize),
    /// Cracks of the corroded bond.
    pub static_fatigue: (usize, usize),
    /// PSC time at which the corroded bond broke, s.
    pub static_fatigue_psc_time: f64,
    /// Corrosion steps of the vessel's PSC loop.
    pub vessel_corrosion_steps: u64,
    /// Slip dissipation of the vessel, J.
    pub vessel_slip_dissipation: f64,
    /// Ball-wall contacts of the vessel with the cylinder, active at the end.
    pub vessel_cylinder_contacts: usize,
    /// Intact bonds of the vessel at the end.
    pub vessel_bonds: usize,
    /// Distance the servo wall moved, m.
    pub vessel_servo_travel: f64,
    /// Clumps (rocks) of the tiny genesis.
    pub genesis_clumps: usize,
    /// Balls of the tiny genesis.
    pub genesis_balls: usize,
    /// Bonds of the tiny genesis.
    pub genesis_bonds: usize,
    /// Corrosion steps of the implicit part's PSC loop.
    pub implicit_corrosion_steps: u64,
    /// The implicit part's solve counts.
    pub implicit_counts: crate::dem::implicit::ImplicitCounts,
    /// Cracks of the implicit part.
    pub implicit_cracks: usize,
}

/// Run the canonical run and say what it exercised.
pub fn exercised() -> Result<Exercised> {
    let (v, out) = vessel(Nudge::None)?;
    let (sf, _) = static_fatigue()?;
    let g = genesis()?;
    let (iw, iout, icounts) = implicit()?;
    Ok(Exercised {
        tension: pair(PairLoad::Tension)?.crack_counts(),
        shear: pair(PairLoad::Shear)?.crack_counts(),
        static_fatigue: sf.crack_counts(),
        static_fatigue_psc_time: sf.cracks.first().map_or(0.0, |c| c.psc_time),
        vessel_corrosion_steps: out.corrosion_steps,
        vessel_slip_dissipation: v.ledger.slip_dissipation,
        vessel_cylinder_contacts: (0..v.wall_contacts.len())
            .filter(|&k| v.wall_contacts.b[k] == 2 && v.wall_contacts.rec[k].active)
            .count(),
        vessel_bonds: v.bonds.intact_count(),
        vessel_servo_travel: v.walls[1].disp.length(),
        genesis_clumps: g.clumps.len(),
        genesis_balls: g.balls.len(),
        genesis_bonds: g.bonds.len(),
        implicit_corrosion_steps: iout.corrosion_steps,
        implicit_counts: icounts,
        implicit_cracks: iw.cracks.len(),
    })
}

/// Part 1 (module doc).
fn vessel(nudge: Nudge) -> Result<(World, PscOutcome)> {
    let mut s = scenario::parse(VESSEL, "fingerprint-vessel.toml")?;
    let w = &mut s.world;
    if nudge == Nudge::GrainModulusUlp {
        if let Stiffness::EffectiveModulus { emod_pa, .. } = &mut w.materials[0].stiffness {
            *emod_pa = f64::from_bits(emod_pa.to_bits() + 1);
        }
    }
    // The analytic vessel (not a scenario wall): radius 4.9 mm about the z axis: every
    // ball (4.9 mm from the axis at its surface, less its jitter) starts against it.
    w.walls
        .push(Wall::cylinder(3, DVec3::ZERO, DVec3::Z, 0.0049, 1));
    // The servo's gain refresh every 10 steps (the scenario default is 25).
    if let Some(sv) = w.servos.first_mut() {
        *sv = Servo {
            refresh: 10,
            ..sv.clone()
        };
    }
    w.run(1500)?;
    w.equilibrate_by(&EquilibriumTest {
        criterion: Criterion::Average,
        average_limit: 1e-3,
        maximum_limit: 1e-1,
        min_steps: 10,
        interval: 20,
        max_steps: 3000,
        settle_after_crack: 0,
    })?;
    let psc = PscSettings {
        criterion: Criterion::Average,
        ratio_limit: 1e-2,
        check_interval: 20,
        max_eq_steps: 20_000,
        control: StepControl::Accuracy { bound: 0.05 },
        max_psc_steps: 25,
        ..PscSettings::default()
    };
    let out = run_psc(w, &psc, |_| {})?;
    Ok((s.world, out))
}

const PAIR: &str = r#"
version = 1
[solver]
steps = 6000
dt_s = 1e-6
damping = 0.7
runaway_factor = 1e9
[[materials]]
name = "cement"
density_kg_m3 = 2000.0
friction = 0.4
stiffness = { convention = "effective_modulus", emod_pa = 7.0e9, kratio = 1.25 }
[[bond_materials]]
name = "bond"
emod_pa = 7.0e9
kratio = 1.25
radius_multiplier = 1.0
tensile_strength_pa = TENSILE
cohesion_pa = 5.45e6
friction_angle_deg = 10.0
[[balls]]
id = 1
material = "cement"
position_m = [0.0, 0.0, 0.0]
radius_m = 0.001
fix = ["vx", "vy", "vz", "wx", "wy", "wz"]
[[balls]]
id = 2
material = "cement"
position_m = [0.002, 0.0, 0.0]
radius_m = 0.001
[[bond_install]]
material = "bond"
gap_m = 1e-6
[[loads]]
ball = 2
force_n = FORCE
ramp_s = 0.005
"#;

/// How part 2 or 3 loads its pair.
#[derive(Clone, Copy)]
enum PairLoad {
    Tension,
    Shear,
}

/// Parts 2 and 3 (module doc): σ̄_c π R² = 18.85 N is reached at 47 % of the tension
/// ramp; in shear, c̄ π R² = 17.1 N at 43 %, the tensile strength out of reach.
fn pair(load: PairLoad) -> Result<World> {
    let (tensile, force) = match load {
        PairLoad::Tension => ("6.0e6", "[40.0, 0.0, 0.0]"),
        PairLoad::Shear => ("6.0e12", "[0.0, 40.0, 0.0]"),
    };
    let text = PAIR.replace("TENSILE", tensile).replace("FORCE", force);
    let mut s = scenario::parse(&text, "fingerprint-pair.toml")?;
    s.world.run(6000)?;
    Ok(s.world)
}

const STATIC_FATIGUE: &str = r#"
version = 1
[solver]
end_time_s = 2e-3
timestep_safety = 0.8
damping = 0.7
runaway_factor = 1e9
[[materials]]
name = "cement"
density_kg_m3 = 2000.0
friction = 0.4
stiffness = { convention = "effective_modulus", emod_pa = 7.0e9, kratio = 1.25 }
[[bond_materials]]
name = "b"
emod_pa = 7.0e9
kratio = 1.25
radius_multiplier = 1.0
tensile_strength_pa = 6.0e6
cohesion_pa = 1e30
psc = { beta1_m_s = 1.0e-10, beta2 = 8.0, sigma_a_pa = 1.2e6 }
[[balls]]
id = 1
material = "cement"
position_m = [0.0, 0.0, 0.0]
radius_m = 0.001
fix = ["vx", "vy", "vz", "wx", "wy", "wz"]
[[balls]]
id = 2
material = "cement"
position_m = [0.002, 0.0, 0.0]
radius_m = 0.001
[[bonds]]
balls = [1, 2]
material = "b"
seed = 1
[[loads]]
ball = 2
force_n = [11.309733552923253, 0.0, 0.0]
ramp_s = 2e-3
"#;

/// Part 4 (module doc).
fn static_fatigue() -> Result<(World, PscOutcome)> {
    let mut s = scenario::parse(STATIC_FATIGUE, "fingerprint-static-fatigue.toml")?;
    let w = &mut s.world;
    w.prepare()?;
    while w.time + 0.5 * w.dt < 2e-3 {
        w.cycle()?;
    }
    let psc = PscSettings {
        control: StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
        ..PscSettings::default()
    };
    let out = run_psc(w, &psc, |_| {})?;
    Ok((s.world, out))
}

/// Part 5 (module doc): a decelerating, steady and accelerating curve (strain against
/// time in s, stress 5 MPa), 120 points, with a fixed ripple of 1e-7 so that no law
/// fits it exactly.
fn fit() -> crate::creep_law::CreepFitReport {
    use crate::creep_law::{StageBounds, StressHistory, fit_creep_record};
    let n = 120;
    let t_end = 1.0e6;
    let times: Vec<f64> = (0..n)
        .map(|i| t_end * (i as f64 / (n - 1) as f64).powf(1.5))
        .collect();
    let strains: Vec<f64> = times
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let u = t / t_end;
            2e-3 + 4e-4 * (1.0 - libm::exp(-t / 5.0e4))
                + 3e-4 * u
                + 1e-5 * (libm::exp(4.0 * u) - 1.0)
                + 1e-7 * libm::sin(i as f64)
        })
        .collect();
    let h = StressHistory::constant(5.0).expect("a constant stress history");
    let stages = StageBounds {
        primary_end: Some(0.15 * t_end),
        tertiary_start: Some(0.7 * t_end),
    };
    fit_creep_record(&times, &strains, &h, &stages)
}

/// Part 6 (module doc).
fn genesis() -> Result<World> {
    use crate::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
    let mut spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    spec.radius_m = TINY_RADIUS_M;
    spec.height_m = 0.030;
    spec.ball_radius_min_m = 1.5e-3;
    spec.rock_size_m = 0.012;
    spec.rock_gap_min_m = 4.0e-3;
    spec.rock_gap_max_m = 6.0e-3;
    spec.joint_thickness_m = 6.0e-3;
    spec.genesis.expansion_stages = 3;
    spec.genesis.steps_per_stage = 200;
    spec.genesis.max_equilibrium_steps = 2000;
    Ok(crate::specimen::genesis::build(&spec)?.world)
}

/// Part 7 (module doc): the tiny specimen of part 6 under a servo-held platen, cycled
/// to the explicit equilibrium, then 30 corrosion steps of the PSC loop with the
/// implicit equilibrium: its world, the loop's outcome and the solve's counts.
fn implicit() -> Result<(World, PscOutcome, crate::dem::implicit::ImplicitCounts)> {
    use crate::dem::corrosion::Equilibrium;
    use crate::dem::implicit::ImplicitSettings;
    let mut w = genesis()?;
    w.settings.damping = 0.7;
    for wall in &mut w.walls {
        wall.velocity = DVec3::ZERO;
    }
    let area = std::f64::consts::PI * TINY_RADIUS_M.powi(2);
    w.servos.clear();
    w.servos.push(Servo::new(
        crate::specimen::genesis::TOP as u32,
        IMPLICIT_STRESS_PA * area,
        0.05,
    ));
    w.prepare()?;
    w.equilibrate_by(&EquilibriumTest::cycled(
        Criterion::Average,
        1e-4,
        1e-2,
        20_000,
    ))?;
    let psc = PscSettings {
        control: StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
        max_psc_steps: 30,
        min_eq_steps: 10,
        settle_after_crack: 139,
        equilibrium: Equilibrium::Implicit(ImplicitSettings::default()),
        ..PscSettings::default()
    };
    let out = run_psc(&mut w, &psc, |_| {})?;
    let counts = w.implicit_counts;
    Ok((w, out, counts))
}

/// The platen stress of part 7, Pa.
const IMPLICIT_STRESS_PA: f64 = 4.0e6;

/// The radius of part 6's tiny specimen, m (part 7 loads its platen).
const TINY_RADIUS_M: f64 = 0.012;

/// Feeds a value's serde form into 64-bit FNV-1a: `f64` by `to_bits`, integers by their
/// little-endian bytes, strings and sequences with their lengths, options and enum
/// variants by a tag byte and the variant index; names of fields and variants are not
/// fed.
#[derive(Clone, Debug, Default)]
pub struct StateHasher {
    h: Fnv1a,
}

impl StateHasher {
    /// The hash so far.
    pub fn value(&self) -> u64 {
        self.h.value()
    }

    fn tag(&mut self, t: u8) {
        self.h.eat(&[t]);
    }

    /// Feed one integer.
    pub fn u64(&mut self, v: u64) {
        self.h.eat(&v.to_le_bytes());
    }

    /// Feed one `f64`, bit for bit.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    /// Feed a string with its length.
    pub fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.h.eat(s.as_bytes());
    }
}

/// The one error of [`StateHasher`]: none is ever raised, but serde asks for a type.
#[derive(Debug)]
pub struct HashError(String);

impl std::fmt::Display for HashError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for HashError {}

impl serde::ser::Error for HashError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        HashError(msg.to_string())
    }
}

type HashResult = std::result::Result<(), HashError>;

impl serde::Serializer for &mut StateHasher {
    type Ok = ();
    type Error = HashError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, v: bool) -> HashResult {
        self.tag(if v { 1 } else { 0 });
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> HashResult {
        self.serialize_i64(v.into())
    }
    fn serialize_i16(self, v: i16) -> HashResult {
        self.serialize_i64(v.into())
    }
    fn serialize_i32(self, v: i32) -> HashResult {
        self.serialize_i64(v.into())
    }
    fn serialize_i64(self, v: i64) -> HashResult {
        self.u64(v as u64);
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> HashResult {
        self.serialize_u64(v.into())
    }
    fn serialize_u16(self, v: u16) -> HashResult {
        self.serialize_u64(v.into())
    }
    fn serialize_u32(self, v: u32) -> HashResult {
        self.serialize_u64(v.into())
    }
    fn serialize_u64(self, v: u64) -> HashResult {
        self.u64(v);
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> HashResult {
        self.u64(u64::from(v.to_bits()));
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> HashResult {
        self.f64(v);
        Ok(())
    }
    fn serialize_char(self, v: char) -> HashResult {
        self.u64(u64::from(v));
        Ok(())
    }
    fn serialize_str(self, v: &str) -> HashResult {
        self.str(v);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> HashResult {
        self.u64(v.len() as u64);
        self.h.eat(v);
        Ok(())
    }
    fn serialize_none(self) -> HashResult {
        self.tag(0);
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> HashResult {
        self.tag(1);
        value.serialize(self)
    }
    fn serialize_unit(self) -> HashResult {
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> HashResult {
        Ok(())
    }
    fn serialize_unit_variant(self, _n: &'static str, index: u32, _v: &'static str) -> HashResult {
        self.u64(index.into());
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> HashResult {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _n: &'static str,
        index: u32,
        _v: &'static str,
        value: &T,
    ) -> HashResult {
        self.u64(index.into());
        value.serialize(self)
    }
    fn serialize_seq(self, len: Option<usize>) -> std::result::Result<Self, HashError> {
        // serde's derives always know the length; a sequence of unknown length is
        // delimited by its closing tag instead
        match len {
            Some(n) => self.u64(n as u64),
            None => self.tag(2),
        }
        Ok(self)
    }
    fn serialize_tuple(self, _len: usize) -> std::result::Result<Self, HashError> {
        Ok(self)
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        _len: usize,
    ) -> std::result::Result<Self, HashError> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _n: &'static str,
        index: u32,
        _v: &'static str,
        _len: usize,
    ) -> std::result::Result<Self, HashError> {
        self.u64(index.into());
        Ok(self)
    }
    fn serialize_map(self, len: Option<usize>) -> std::result::Result<Self, HashError> {
        self.serialize_seq(len)
    }
    fn serialize_struct(
        self,
        _name: &'static str,
        _len: usize,
    ) -> std::result::Result<Self, HashError> {
        // the field count varies with `skip_serializing_if`; the fields themselves say it
        self.tag(3);
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _n: &'static str,
        index: u32,
        _v: &'static str,
        _len: usize,
    ) -> std::result::Result<Self, HashError> {
        self.u64(index.into());
        self.tag(3);
        Ok(self)
    }
}

/// One compound of the serde form: its elements in order, then its closing tag, if any.
macro_rules! compound {
    ($trait:ident, $method:ident, $close:expr) => {
        impl serde::ser::$trait for &mut StateHasher {
            type Ok = ();
            type Error = HashError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> HashResult {
                value.serialize(&mut **self)
            }
            fn end(self) -> HashResult {
                if let Some(t) = $close {
                    self.tag(t);
                }
                Ok(())
            }
        }
    };
}

compound!(SerializeSeq, serialize_element, Some(4));
compound!(SerializeTuple, serialize_element, None::<u8>);
compound!(SerializeTupleStruct, serialize_field, None::<u8>);
compound!(SerializeTupleVariant, serialize_field, None::<u8>);

impl serde::ser::SerializeMap for &mut StateHasher {
    type Ok = ();
    type Error = HashError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> HashResult {
        key.serialize(&mut **self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> HashResult {
        value.serialize(&mut **self)
    }
    fn end(self) -> HashResult {
        self.tag(4);
        Ok(())
    }
}

impl serde::ser::SerializeStruct for &mut StateHasher {
    type Ok = ();
    type Error = HashError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> HashResult {
        value.serialize(&mut **self)
    }
    fn skip_field(&mut self, _key: &'static str) -> HashResult {
        // a skipped field leaves a mark, so that two values that differ only in which
        // optional field is present hash apart
        self.tag(5);
        Ok(())
    }
    fn end(self) -> HashResult {
        self.tag(4);
        Ok(())
    }
}

impl serde::ser::SerializeStructVariant for &mut StateHasher {
    type Ok = ();
    type Error = HashError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> HashResult {
        value.serialize(&mut **self)
    }
    fn end(self) -> HashResult {
        self.tag(4);
        Ok(())
    }
}

/// The manifest of the stored records, `validation/records.json`.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// What the file is (free text, kept as written).
    pub about: Vec<String>,
    /// The records, in the order `status` lists them.
    pub records: Vec<Record>,
}

/// One stored record: what it covers, how it is remade, and the physics that made it.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// A short name, unique in the manifest.
    pub id: String,
    /// Key prefixes of `validation/ignored.json` that this record's run writes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keys: Vec<String>,
    /// Committed files (paths from the repository root) that this record is.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
    /// The command(s) that regenerate it, from the repository root.
    pub command: String,
    /// [`current`] of the physics that made it.
    pub fingerprint: String,
    /// The fit fingerprint ([`Fingerprints::fit`]) of the creep-law fit that made its
    /// fitted numbers; none for a record that quotes no fit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit_fingerprint: Option<String>,
    /// The implicit fingerprint ([`Fingerprints::implicit`]) of the implicit
    /// equilibrium that made it; none for a record made without it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implicit_fingerprint: Option<String>,
    /// The day it was made (or stamped), `YYYY-MM-DD`.
    pub date: String,
    /// `regenerated` (the command ran at this fingerprint) or `stamped` (the record
    /// was older than the fingerprint and stamped with it: see the manifest's `about`).
    pub made: String,
}

impl Manifest {
    /// Read a manifest from its JSON text.
    pub fn parse(text: &str) -> std::result::Result<Manifest, String> {
        serde_json::from_str(text).map_err(|e| format!("not a records manifest: {e}"))
    }

    /// The manifest as pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a manifest serialises") + "\n"
    }

    /// The record that owns stored key `key` (the first whose prefix it starts with).
    pub fn owner_of_key(&self, key: &str) -> Option<&Record> {
        self.records
            .iter()
            .find(|r| r.keys.iter().any(|p| key.starts_with(p.as_str())))
    }

    /// Mark the records that own any of `keys` as regenerated at `fp` on `date` (the fit
    /// fingerprint too where the record has one); returns their ids.
    pub fn stamp_keys(&mut self, keys: &[String], fp: &Fingerprints, date: &str) -> Vec<String> {
        let mut ids = Vec::new();
        for r in &mut self.records {
            if keys
                .iter()
                .any(|k| r.keys.iter().any(|p| k.starts_with(p.as_str())))
            {
                r.fingerprint = fp.physics.clone();
                if r.fit_fingerprint.is_some() {
                    r.fit_fingerprint = Some(fp.fit.clone());
                }
                if r.implicit_fingerprint.is_some() {
                    r.implicit_fingerprint = Some(fp.implicit.clone());
                }
                r.date = date.to_string();
                r.made = "regenerated".to_string();
                ids.push(r.id.clone());
            }
        }
        ids
    }
}

/// The problems of a manifest against the fingerprints `fp` (empty: every record was
/// made by the physics, and every fitted number by the fit, as they stand). Each problem
/// names the record and the command that regenerates it.
pub fn check_records(manifest: &Manifest, fp: &Fingerprints) -> Vec<String> {
    let current = fp.physics.as_str();
    let mut out = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for r in &manifest.records {
        if !seen.insert(r.id.as_str()) {
            out.push(format!("record `{}` is listed twice", r.id));
        }
        if r.keys.is_empty() && r.files.is_empty() {
            out.push(format!("record `{}` covers no key and no file", r.id));
        }
        if r.command.trim().is_empty() {
            out.push(format!("record `{}` has no regeneration command", r.id));
        }
        if parse_date(&r.date).is_none() {
            out.push(format!(
                "record `{}`: date {:?} is not YYYY-MM-DD",
                r.id, r.date
            ));
        }
        if r.made != "regenerated" && r.made != "stamped" {
            out.push(format!(
                "record `{}`: made {:?} is neither \"regenerated\" nor \"stamped\"",
                r.id, r.made
            ));
        }
        if r.fingerprint != current {
            out.push(format!(
                "record `{}` is stale: made by physics {} ({}), the physics is now {current}; \
                 regenerate it: {}",
                r.id, r.fingerprint, r.date, r.command
            ));
        }
        if let Some(f) = r.fit_fingerprint.as_deref().filter(|&f| f != fp.fit) {
            out.push(format!(
                "record `{}`'s fitted numbers are stale: made by the creep-law fit {f} ({}), \
                 the fit is now {}; regenerate it: {}",
                r.id, r.date, fp.fit, r.command
            ));
        }
        if let Some(f) = r
            .implicit_fingerprint
            .as_deref()
            .filter(|&f| f != fp.implicit)
        {
            out.push(format!(
                "record `{}` is stale: made by the implicit equilibrium {f} ({}), which is \
                 now {}; regenerate it: {}",
                r.id, r.date, fp.implicit, r.command
            ));
        }
    }
    out
}

/// The problems of coverage: every stored key of `validation/ignored.json` must have an
/// owner, every key prefix must own a stored key, and every file a record lists must be
/// in `files` (the committed files of the record folders), and every one of `files`
/// must be some record's.
pub fn check_coverage(
    manifest: &Manifest,
    stored_keys: &[String],
    files: &[String],
) -> Vec<String> {
    let mut out = Vec::new();
    let orphans: Vec<&String> = stored_keys
        .iter()
        .filter(|k| manifest.owner_of_key(k).is_none())
        .collect();
    if let Some(first) = orphans.first() {
        out.push(format!(
            "{} stored key(s) of validation/ignored.json belong to no record of \
             validation/records.json (first: {first})",
            orphans.len()
        ));
    }
    for r in &manifest.records {
        for p in &r.keys {
            if !stored_keys.iter().any(|k| k.starts_with(p.as_str())) {
                out.push(format!(
                    "record `{}`: no stored key starts with {p:?}",
                    r.id
                ));
            }
        }
        for f in &r.files {
            if !files.contains(f) {
                out.push(format!("record `{}`: file {f} is not there", r.id));
            }
        }
    }
    for f in files {
        if !manifest.records.iter().any(|r| r.files.contains(f)) {
            out.push(format!(
                "{f} is a stored record but no record of validation/records.json lists it"
            ));
        }
    }
    out
}

/// `status`: the two fingerprints (physics first, then fit: one line each, the value
/// last), then one block per record (id, fingerprint and whether it is `current`, its
/// fit fingerprint if it has one, date and age in days on `today`, how it was made, what
/// it covers, command).
pub fn status_lines(manifest: &Manifest, fp: &Fingerprints, today: &str) -> Vec<String> {
    let current = fp.physics.as_str();
    let mut out = vec![
        format!("physics fingerprint now: {current}"),
        format!("fit fingerprint now: {}", fp.fit),
        format!("implicit fingerprint now: {}", fp.implicit),
    ];
    for r in &manifest.records {
        let age = match (parse_date(&r.date), parse_date(today)) {
            (Some(a), Some(b)) => format!("{} days old", b - a),
            _ => "age unknown".to_string(),
        };
        let state = if r.fingerprint == current {
            "current"
        } else {
            "STALE"
        };
        let mut covers = Vec::new();
        if !r.keys.is_empty() {
            covers.push(format!("keys {}*", r.keys.join("*, ")));
        }
        if !r.files.is_empty() {
            covers.push(format!("{} file(s)", r.files.len()));
        }
        let fit = match &r.fit_fingerprint {
            Some(f) if *f == fp.fit => format!(", fit {f} current"),
            Some(f) => format!(", fit {f} STALE"),
            None => String::new(),
        };
        let imp = match &r.implicit_fingerprint {
            Some(f) if *f == fp.implicit => format!(", implicit {f} current"),
            Some(f) => format!(", implicit {f} STALE"),
            None => String::new(),
        };
        out.push(format!(
            "{}: {} {state}{fit}{imp}; {} ({age}, {}); {}\n    {}",
            r.id,
            r.fingerprint,
            r.date,
            r.made,
            covers.join(", "),
            r.command
        ));
    }
    out
}

/// Days since 1970-01-01 of a `YYYY-MM-DD` date (proleptic Gregorian).
pub fn parse_date(s: &str) -> Option<i64> {
    let mut it = s.split('-');
    let (y, m, d) = (it.next()?, it.next()?, it.next()?);
    if it.next().is_some() || y.len() != 4 || m.len() != 2 || d.len() != 2 {
        return None;
    }
    let (y, m, d): (i64, i64, i64) = (y.parse().ok()?, m.parse().ok()?, d.parse().ok()?);
    if !(1..=12).contains(&m) || !(1..=31).contains(&d) {
        return None;
    }
    // days from civil (H. Hinnant's algorithm)
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    Some(era * 146_097 + doe - 719_468)
}

/// The `YYYY-MM-DD` date of a day count since 1970-01-01 (inverse of [`parse_date`]).
pub fn format_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Today's date (UTC) by the system clock.
pub fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    format_date(secs.div_euclid(86_400))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_round_trip() {
        assert_eq!(parse_date("1970-01-01"), Some(0));
        assert_eq!(parse_date("2000-03-01"), Some(11_017));
        for d in [-1000, 0, 11_017, 20_809, 24_000] {
            assert_eq!(parse_date(&format_date(d)), Some(d));
        }
        assert_eq!(
            parse_date("2026-12-22").map(format_date).unwrap(),
            "2026-12-22"
        );
        assert!(parse_date("2026-13-01").is_none() && parse_date("26-12-22").is_none());
    }

    #[test]
    fn the_hasher_sees_bits_order_and_presence() {
        assert_ne!(hash_of(&0.0f64), hash_of(&-0.0f64));
        assert_ne!(
            hash_of(&1.0f64),
            hash_of(&f64::from_bits(1.0f64.to_bits() + 1))
        );
        assert_ne!(hash_of(&(1.0f64, 2.0f64)), hash_of(&(2.0f64, 1.0f64)));
        assert_ne!(hash_of(&vec![1u32]), hash_of(&vec![1u32, 0]));
        assert_ne!(hash_of(&Some(0u64)), hash_of(&None::<u64>));
        assert_eq!(hash_of(&[1.5f64, 2.5]), hash_of(&[1.5f64, 2.5]));
    }
}

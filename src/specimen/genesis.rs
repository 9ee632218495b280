//! Specimen genesis: from a [`SpecimenSpec`] to a bonded cylinder of cement-tailings
//! backfill holding waste rocks on both sides of a centre joint.
//!
//! The procedure follows PFC's material genesis by radius expansion (Potyondy & Cundall
//! 2004 §3.1; FishTank, `shared/reference/pfc-psc.md` §5):
//!
//! 1. **Vessel**: an analytic cylinder wall ([`crate::dem::world::wall::WallShape::Cylinder`])
//!    of radius `R` and two platens at `z = 0` and `z = H`, frictionless and with no
//!    shear stiffness.
//! 2. **Cloud**: `N` radii drawn uniform in `[R_min, ratio R_min]` until their volume
//!    reaches `(1 − n) V_vessel`, then all scaled by one factor so the sum is exact: the
//!    target porosity `n = 1 − Σ V_ball / V_vessel` is met by construction. Centres
//!    uniform in the vessel (each ball's final sphere inside it), radii shrunk to a
//!    fraction `f₀` of the final ones, overlaps allowed.
//! 3. **Radius expansion** in `expansion_stages` steps back to the final radii,
//!    frictionless, local damping 0.7, velocities zeroed after each stage ("calm"),
//!    then cycles to the equilibrium ratio.
//! 4. **Floaters** (fewer than `floater_contacts` touching neighbours or walls) are
//!    grown until they touch that many (their radius grows by the gap to their k-th
//!    nearest surface); the few a growth cap leaves are deleted; re-equilibrate.
//! 5. **Rocks**: the rock layout ([`crate::specimen::rocks`], cell size searched for the
//!    rock volume fraction, no rock dropped) carves the packing: a ball wholly inside a
//!    rock polyhedron becomes phyllite and part of that rock, a rigid clump
//!    ([`crate::dem::world::clump`]) or a bonded cluster; every other ball is
//!    cement-tailings. The joint band and the gaps between rocks are therefore filled
//!    with cement-tailings balls, and no particle gap is narrower than the polyhedra's.
//!    With `genesis.ball_order = "spatial"` (the fine preset's) the ball table is then
//!    stored in Z-curve order ([`crate::dem::world::order`]): the same balls, cheaper to
//!    cycle at 20 000 balls.
//! 6. **Bonds** at gap `≤ install_gap_ratio · R_min`: phyllite bonds inside a cluster
//!    rock, cement-tailings bonds everywhere else (matrix, rock-matrix interface);
//!    pebbles of one clump are not bonded.
//! 7. **Release**: the vessel's cylinder is removed, the platens stay in place (they
//!    keep an axial stress of the order of the isotropic one, a few per cent of the
//!    UCS); the specimen is equilibrated, and displacements, time, step count and
//!    energy ledger restart from this reference state.
//!
//! Everything is seeded from `spec.seed` through [`crate::rng::Rng`] and iterates in
//! index order, so one seed gives a bitwise-identical specimen on any machine.

use crate::dem::world::ball::{Fixity, NO_ROCK};
use crate::dem::world::material::{Material, Stiffness};
use crate::dem::world::wall::Wall;
use crate::dem::world::{Settings, TimeStep, World};
use crate::error::{Error, Result};
use crate::monitor::LateralGauge;
use crate::rng::Rng;
use crate::specimen::report::{self, GenesisStats, SpecimenReport};
use crate::specimen::rocks::{
    JointGeometry, RockLayout, RockLayoutSpec, assign, layout_rocks_measured, trim_to_gaps,
};
use crate::specimen::spec::{BallOrder, RockModel, SpecimenSpec};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Material indices of a specimen world.
pub const CEMENT: u32 = 0;
/// Phyllite (waste-rock) particles.
pub const PHYLLITE: u32 = 1;
/// Vessel and platens.
pub const PLATEN: u32 = 2;
/// Bond material index of the cement-tailings bond.
pub const CEMENT_BOND: u32 = 0;
/// Bond material index of the phyllite bond.
pub const PHYLLITE_BOND: u32 = 1;

/// A built specimen: the world (balls, clumps, bonds, platens), what it was made from,
/// and its report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Specimen {
    /// The description it was built from.
    pub spec: SpecimenSpec,
    /// The state: platens are walls 0 (bottom, normal +z) and 1 (top, normal −z).
    pub world: World,
    /// The rock layout that carved it.
    pub layout: RockLayout,
    /// Lateral strain gauge (the outer balls).
    pub lateral: LateralGauge,
    /// Height between the platens in the reference state, m.
    pub height_ref_m: f64,
    /// The report.
    pub report: SpecimenReport,
}

/// Index of the bottom platen.
pub const BOTTOM: usize = 0;
/// Index of the top platen.
pub const TOP: usize = 1;

impl Specimen {
    /// Height between the platens of `w` (this specimen's world or a copy of it), m.
    pub fn height_of(&self, w: &World) -> f64 {
        (w.walls[TOP].point - w.walls[BOTTOM].point).dot(DVec3::Z)
    }
    /// Axial strain of `w` from the platens, positive in shortening.
    pub fn axial_strain_of(&self, w: &World) -> f64 {
        (self.height_ref_m - self.height_of(w)) / self.height_ref_m
    }
    /// Mean axial stress on the platens of `w`, Pa, compression positive.
    pub fn axial_stress_of(&self, w: &World) -> f64 {
        0.5 * (w.walls[BOTTOM].normal_force + w.walls[TOP].normal_force)
            / (PI * self.spec.radius_m.powi(2))
    }
    /// Current height between the platens, m.
    pub fn height(&self) -> f64 {
        self.height_of(&self.world)
    }
    /// Axial strain from the platens, positive in shortening.
    pub fn axial_strain(&self) -> f64 {
        self.axial_strain_of(&self.world)
    }
    /// Mean axial stress on the platens, Pa, compression positive.
    pub fn axial_stress(&self) -> f64 {
        self.axial_stress_of(&self.world)
    }
}

fn set_radius(w: &mut World, i: usize, r: f64) {
    let rho = w.materials[w.balls.material[i] as usize].density;
    let b = &mut w.balls;
    b.radius[i] = r;
    b.mass[i] = rho * 4.0 / 3.0 * PI * r * r * r;
    b.inertia[i] = 0.4 * b.mass[i] * r * r;
    w.neighbor.dirty = true;
}

fn calm(w: &mut World) {
    w.balls.vel.iter_mut().for_each(|v| *v = DVec3::ZERO);
    w.balls.spin.iter_mut().for_each(|v| *v = DVec3::ZERO);
    for c in &mut w.clumps {
        c.vel = DVec3::ZERO;
        c.set_spin(DVec3::ZERO);
    }
}

/// Neighbours of every ball that will hold it in the specimen: balls within surface gap
/// `gap` (they get bonded) and platens it touches (a ball near a platen but not on it
/// would not be held by it). A ball with fewer than `floater_contacts` of them is a
/// floater of the bonded material.
fn near(w: &World, gap: f64, reach: f64) -> Vec<u32> {
    let all: Vec<usize> = (0..w.balls.len()).collect();
    surface_gaps(w, &all, reach)
        .into_iter()
        .map(|g| {
            g.iter()
                .filter(|&&(x, wall)| if wall { x <= 0.0 } else { x <= gap })
                .count() as u32
        })
        .collect()
}

/// Ball neighbours of every ball within surface gap `gap` (its future bonds).
fn near_balls(w: &World, gap: f64, reach: f64) -> Vec<u32> {
    let all: Vec<usize> = (0..w.balls.len()).collect();
    surface_gaps(w, &all, reach)
        .into_iter()
        .map(|g| g.iter().filter(|&&(x, wall)| !wall && x <= gap).count() as u32)
        .collect()
}

/// Equilibrate to `loose` times the spec's equilibrium ratio; returns the cycles used.
fn settle(w: &mut World, spec: &SpecimenSpec, loose: f64) -> Result<u64> {
    let s0 = w.step;
    // Loose (intermediate) settles of the unbonded packing get a quarter of the cycles:
    // near jamming a frictionless packing creeps towards equilibrium very slowly, and
    // the bonded specimen is equilibrated tightly at the end anyway.
    let cap = if loose > 1.0 {
        spec.genesis.max_equilibrium_steps / 4
    } else {
        spec.genesis.max_equilibrium_steps
    };
    w.equilibrate(spec.genesis.equilibrium_ratio * loose, 50, cap)?;
    Ok(w.step - s0)
}

/// The sizes genesis works with, from the spec.
struct Sizes {
    /// Specimen (vessel) radius, m.
    rc: f64,
    /// Specimen height, m.
    h: f64,
    /// Vessel volume, m³.
    v_vessel: f64,
    /// Smallest ball radius, m.
    rmin: f64,
    /// Largest ball radius, m.
    rmax: f64,
}

impl Sizes {
    fn of(spec: &SpecimenSpec) -> Self {
        let (rc, h) = (spec.radius_m, spec.height_m);
        let v_vessel = PI * rc * rc * h;
        let rmin = spec.ball_radius_min_m;
        let rmax = rmin * spec.ball_radius_ratio;
        Sizes {
            rc,
            h,
            v_vessel,
            rmin,
            rmax,
        }
    }
}

/// Build the specimen `spec` describes: the steps of the module doc, in order.
pub fn build(spec: &SpecimenSpec) -> Result<Specimen> {
    build_on_packing_of(spec, spec)
}

/// [`build`] with the packing (steps 1-5: the cloud, radius expansion, the isotropic
/// stress, the rocks carved, floaters) made as `packing` describes, and the bonding and
/// release (steps 6-7) as `spec` does; the particle materials are switched to `spec`'s
/// between (contacts take their parameters afresh at the bonding). The two may differ
/// in their particles' stiffness and their bond materials only.
///
/// For calibrating micro-parameters ([`crate::procedure::calibrate_static`]): the
/// packing's dynamics depend on the particle stiffness (its overlaps at the isotropic
/// stress), and a packing run is chaotic, so a changed modulus would give another
/// packing, and a trial's change of E or UCS would be a change of specimen as much as of
/// the parameter. On one packing the trials of a seed see the same geometry.
///
/// Errors: `packing` differs from `spec` elsewhere ([`Error::Argument`]).
pub fn build_on_packing_of(spec: &SpecimenSpec, packing: &SpecimenSpec) -> Result<Specimen> {
    spec.validate("specimen")?;
    if !std::ptr::eq(spec, packing) {
        packing.validate("packing")?;
        let mut same = packing.clone();
        same.cement.stiffness = spec.cement.stiffness.clone();
        same.phyllite.stiffness = spec.phyllite.stiffness.clone();
        same.cement_bond = spec.cement_bond.clone();
        same.phyllite_bond = spec.phyllite_bond.clone();
        if same != *spec {
            return Err(Error::argument(
                "packing",
                "differs from the specimen beyond the particle stiffnesses and the bond \
                 materials; accepted: a description that differs only there",
            ));
        }
    }
    let sz = Sizes::of(spec);
    let mut rng = Rng::new(spec.seed);
    let radii = draw_radii(packing, &sz, &mut rng);
    let mut w = vessel(packing, &sz);
    place_cloud(&mut w, packing, &sz, &radii, &mut rng);
    expand_radii(&mut w, packing, &radii)?;
    let mut stats = GenesisStats::default();
    pack_to_stress(&mut w, packing, &sz, &mut stats)?;
    let layout = carve_rocks(&mut w, packing, &sz, &mut stats);
    delete_floaters(&mut w, packing, &sz, &mut stats);
    w.materials[CEMENT as usize] = spec.cement.clone();
    w.materials[PHYLLITE as usize] = spec.phyllite.clone();
    w.materials[PLATEN as usize] = platen_material(spec);
    prepare_bonding(&mut w, spec, &sz, &layout);
    install_bonds(&mut w, spec, &sz);
    release(&mut w, spec, &mut stats)?;
    let lateral = LateralGauge::outer_balls(&w, DVec3::ZERO, DVec3::Z, sz.rc, 2.0 * sz.rmax);
    let height_ref_m = (w.walls[TOP].point - w.walls[BOTTOM].point).dot(DVec3::Z);
    let report = report::report(&w, spec, &layout, stats);
    Ok(Specimen {
        spec: spec.clone(),
        world: w,
        layout,
        lateral,
        height_ref_m,
        report,
    })
}

/// Step 2, the radii: drawn until the exact target solid volume, then scaled to it.
fn draw_radii(spec: &SpecimenSpec, sz: &Sizes, rng: &mut Rng) -> Vec<f64> {
    let target = (1.0 - spec.porosity) * sz.v_vessel;
    let mut radii = Vec::new();
    let mut vol = 0.0;
    while vol < target {
        let r = rng.uniform_in(sz.rmin, sz.rmax);
        vol += 4.0 / 3.0 * PI * r * r * r;
        radii.push(r);
    }
    let scale = libm::cbrt(target / vol);
    radii.iter_mut().for_each(|r| *r *= scale);
    radii
}

/// Step 1, the vessel: a world with genesis settings, the frictionless cement, the phyllite
/// and the platen materials, the two platens and the cylinder.
fn vessel(spec: &SpecimenSpec, sz: &Sizes) -> World {
    let (rc, h) = (sz.rc, sz.h);
    let mut w = World::new(Settings {
        timestep: TimeStep::Auto {
            safety: spec.genesis.timestep_safety,
        },
        damping: 0.7,
        skin: 0.25 * sz.rmin,
        ..Settings::default()
    });
    let mut cement = spec.cement.clone();
    cement.friction = 0.0;
    w.materials.push(cement);
    w.materials.push(spec.phyllite.clone());
    w.materials.push(platen_material(spec));
    w.walls
        .push(Wall::new(1, DVec3::ZERO, DVec3::Z, DVec3::ZERO, PLATEN));
    w.walls.push(Wall::new(
        2,
        DVec3::new(0.0, 0.0, h),
        -DVec3::Z,
        DVec3::ZERO,
        PLATEN,
    ));
    w.walls
        .push(Wall::cylinder(3, DVec3::ZERO, DVec3::Z, rc, PLATEN));
    w
}

/// Vessel and platens: ball-facet stiffness π R E* with E* = (4/π) E_c of the stiffer
/// particle, i.e. the PFC4 ball spring 4 R E_c; no shear stiffness unless the platens
/// have friction.
fn platen_material(spec: &SpecimenSpec) -> Material {
    let e_wall = 4.0 / PI * stiffest_modulus(&spec.phyllite, &spec.cement);
    Material {
        name: "platen".into(),
        density: 0.0,
        friction: spec.platen_friction,
        stiffness: Stiffness::EffectiveModulus {
            emod_pa: e_wall,
            kratio: if spec.platen_friction > 0.0 { 1.0 } else { 0.0 },
        },
    }
}

/// Step 2, the cloud: centres uniform in the vessel (each final sphere inside it), radii
/// shrunk to the initial fraction.
fn place_cloud(w: &mut World, spec: &SpecimenSpec, sz: &Sizes, radii: &[f64], rng: &mut Rng) {
    let (rc, h) = (sz.rc, sz.h);
    let f0 = spec.genesis.initial_radius_fraction;
    for (k, &r) in radii.iter().enumerate() {
        let rho_max = rc - r;
        let rho = rho_max * libm::sqrt(rng.uniform());
        let phi = 2.0 * PI * rng.uniform();
        let z = r + (h - 2.0 * r) * rng.uniform();
        let x = DVec3::new(rho * libm::cos(phi), rho * libm::sin(phi), z);
        w.balls.push(
            k as u64 + 1,
            x,
            DVec3::ZERO,
            DVec3::ZERO,
            r * f0,
            spec.cement.density,
            CEMENT,
            Fixity::FREE,
        );
    }
}

/// Step 3, radius expansion: in stages back to the final radii, calm after each, then a
/// loose settle.
fn expand_radii(w: &mut World, spec: &SpecimenSpec, radii: &[f64]) -> Result<()> {
    let g = &spec.genesis;
    let f0 = g.initial_radius_fraction;
    w.prepare()?;
    for stage in 1..=g.expansion_stages {
        let f = f0 + (1.0 - f0) * stage as f64 / g.expansion_stages as f64;
        for (i, &r) in radii.iter().enumerate() {
            set_radius(w, i, r * f);
        }
        let mut done = 0;
        while done < g.steps_per_stage {
            w.run(5)?;
            done += 5;
        }
        calm(w);
    }
    settle(w, spec, 10.0)?;
    Ok(())
}

/// Steps 3b-4, grain scaling to the isotropic stress, then floaters grown; twice, as a
/// grown floater loads its neighbours; grain scaling once more; the stress and porosity
/// reached.
fn pack_to_stress(
    w: &mut World,
    spec: &SpecimenSpec,
    sz: &Sizes,
    stats: &mut GenesisStats,
) -> Result<()> {
    let need = spec.genesis.floater_contacts as usize;
    let install_gap = spec.install_gap_ratio * sz.rmin;
    let rmax = sz.rmax;
    scale_to_stress(w, spec, sz.v_vessel)?;
    for round in 0..3 {
        let t = near(w, install_gap, 2.0 * rmax);
        let floaters: Vec<usize> = (0..w.balls.len())
            .filter(|&i| (t[i] as usize) < need)
            .collect();
        if floaters.is_empty() || round == 2 {
            break;
        }
        let gaps = surface_gaps(w, &floaters, 2.0 * rmax);
        for (i, gs) in floaters.iter().zip(gaps) {
            if gs.len() >= need {
                let grow = (gs[need - 1].0 - 0.5 * install_gap).max(0.0);
                let r = w.balls.radius[*i] + grow;
                if r <= rmax * 1.25 {
                    set_radius(w, *i, r);
                    stats.floaters_grown += 1;
                }
            }
        }
        settle(w, spec, 10.0)?;
    }
    // Grown floaters load their neighbours (the packing ended at 0.24-0.5 MPa against
    // 0.1 MPa without this): grain scaling once more brings it back into the band.
    scale_to_stress(w, spec, sz.v_vessel)?;
    stats.isotropic_stress_pa = vessel_stress(w, sz.rc, sz.h);
    stats.porosity_before_release = 1.0
        - w.balls
            .radius
            .iter()
            .map(|r| 4.0 / 3.0 * PI * r * r * r)
            .sum::<f64>()
            / sz.v_vessel;
    Ok(())
}

/// Step 5, rocks: the layout searched for the carved balls' rock fraction, the carved balls
/// made phyllite and members of their rocks; the real cement material restored.
fn carve_rocks(
    w: &mut World,
    spec: &SpecimenSpec,
    sz: &Sizes,
    stats: &mut GenesisStats,
) -> RockLayout {
    let (rc, h) = (sz.rc, sz.h);
    let joint = JointGeometry::new(
        DVec3::new(0.0, 0.0, 0.5 * h),
        spec.joint_angle_from_axis(),
        0.0,
        spec.joint_thickness_m,
        spec.joint_penetration,
    );
    let layout_spec = RockLayoutSpec {
        radius: rc,
        height: h,
        joint,
        gap_min: spec.rock_gap_min_m,
        gap_max: spec.rock_gap_max_m,
        rock_size: spec.rock_size_m,
        rock_volume_fraction_target: spec.rock_volume_fraction,
        seed: spec.seed ^ 0x5eed_0f0c_u64,
        wall_margin: 0.5 * sz.rmin,
        wall_planes: 32,
        min_rock_volume_ratio: 0.15,
    };
    let wr: &World = w;
    // The carved rocks, kept to the gaps (rocks::trim_to_gaps), and the number trimmed.
    let carve = |layout: &RockLayout| {
        let mut rock_of = assign(layout, &wr.balls.pos, &wr.balls.radius);
        let trimmed = trim_to_gaps(
            layout,
            &joint,
            rc,
            h,
            spec.rock_gap_min_m,
            &wr.balls.pos,
            &wr.balls.radius,
            &mut rock_of,
        );
        (rock_of, trimmed)
    };
    // The fraction the search aims at is the carved balls' (rock-ball volume over all
    // ball volume), not the polyhedra's: trimming makes it the smaller.
    let layout = layout_rocks_measured(&layout_spec, |l| {
        let (rock_of, _) = carve(l);
        let vol = |i: usize| wr.balls.radius[i].powi(3);
        let all: f64 = (0..wr.balls.len()).map(vol).sum();
        let rock: f64 = (0..wr.balls.len())
            .filter(|&i| rock_of[i].is_some())
            .map(vol)
            .sum();
        rock / all
    });
    let (rock_of, trimmed) = carve(&layout);
    stats.rock_balls_trimmed = trimmed;
    w.materials[CEMENT as usize] = spec.cement.clone();
    for (i, r) in rock_of.iter().enumerate() {
        if let Some(r) = r {
            w.balls.rock[i] = *r;
            w.balls.material[i] = PHYLLITE;
            let rad = w.balls.radius[i];
            set_radius(w, i, rad);
        }
    }
    layout
}

/// Floaters left after growth are deleted now, with the positions the bonds will
/// see (no cycling between this check and the bonding). Here only bonding
/// neighbours count: a ball just touching a platen may lose that contact as the
/// specimen settles.
fn delete_floaters(w: &mut World, spec: &SpecimenSpec, sz: &Sizes, stats: &mut GenesisStats) {
    let need = spec.genesis.floater_contacts as usize;
    let install_gap = spec.install_gap_ratio * sz.rmin;
    // Deleting a floater can leave a neighbour with too few: repeat until none.
    loop {
        let t = near_balls(w, install_gap, 2.0 * sz.rmax);
        let keep: Vec<bool> = (0..w.balls.len())
            .map(|i| (t[i] as usize) >= need)
            .collect();
        let deleted = keep.iter().filter(|k| !**k).count();
        if deleted == 0 {
            break;
        }
        stats.floaters_deleted += deleted;
        retain_balls(w, &keep);
    }
}

/// Before bonding: the storage order from here on, contact lists dropped for the new
/// materials, and the clumps of a clump rock model.
fn prepare_bonding(w: &mut World, spec: &SpecimenSpec, sz: &Sizes, layout: &RockLayout) {
    // The storage order from here on (no bond, clump, load or servo exists yet).
    if spec.genesis.ball_order == BallOrder::Spatial {
        let order = crate::dem::world::order::spatial_order(&w.balls.pos, 2.0 * sz.rmax);
        w.reorder_balls(&order);
    }
    // New materials: contact parameters are taken afresh at the next build.
    w.contacts = Default::default();
    w.wall_contacts = Default::default();
    w.neighbor.dirty = true;
    w.initialized = false;

    if spec.rock_model == RockModel::Clump {
        make_clumps(w, layout, spec.phyllite.density);
    }
}

/// Step 6, bonds: phyllite inside a cluster rock, cement-tailings everywhere else.
fn install_bonds(w: &mut World, spec: &SpecimenSpec, sz: &Sizes) {
    w.bond_materials.push(spec.cement_bond.clone());
    w.bond_materials.push(spec.phyllite_bond.clone());
    let cluster = spec.rock_model == RockModel::Cluster;
    w.install_bonds_with(
        spec.install_gap_ratio * sz.rmin,
        spec.linear_at_bonding,
        spec.seed ^ 0xb00d5,
        |w, a, b| {
            let (ra, rb) = (w.balls.rock[a], w.balls.rock[b]);
            if cluster && ra != NO_ROCK && ra == rb {
                Some(PHYLLITE_BOND)
            } else {
                Some(CEMENT_BOND)
            }
        },
    );
}

/// Step 7, release: the cylinder removed, the specimen equilibrated and calmed, and the
/// reference state restarted from there.
fn release(w: &mut World, spec: &SpecimenSpec, stats: &mut GenesisStats) -> Result<()> {
    w.walls.truncate(2);
    w.wall_contacts = Default::default();
    w.neighbor.dirty = true;
    w.initialized = false;
    w.prepare()?;
    settle(w, spec, 1.0)?;
    calm(w);
    w.prepare()?;
    stats.final_equilibrium_ratio = w.equilibrium_ratio();
    stats.cycles = w.step;
    reset_reference(w);
    w.prepare()?;
    Ok(())
}

/// Grain scaling (FishTank, pfc-psc.md §5, 4b) until the vessel's mean stress is
/// within 50 % of the target (a packing this close to jamming is
/// fragile: a tighter tolerance costs many cycles and changes the porosity by < 1e-4): `α = 3 V (σ₀ − σ) / Σ_balls Σ_contacts ℓ k_n Φ`, all radii
/// × (1 + α) (−0.5 % ≤ α ≤ 0.2 % a round: a larger growth of a jammed packing
/// overlaps stiff balls so much that some are pushed through the vessel), re-settled after each round.
fn scale_to_stress(w: &mut World, spec: &SpecimenSpec, v_vessel: f64) -> Result<()> {
    let s0 = spec.isotropic_stress_pa;
    for _ in 0..30 {
        let sigma = vessel_stress(w, spec.radius_m, spec.height_m);
        if (sigma - s0).abs() <= 0.5 * s0 {
            break;
        }
        let denom = stiffness_moment(w);
        let alpha = if sigma < 0.5 * s0 || denom <= 0.0 {
            // Not jammed yet (the linear estimate needs a load-bearing network): grow
            // by a small fixed step.
            0.002
        } else {
            (3.0 * v_vessel * (s0 - sigma) / denom).clamp(-0.005, 0.002)
        };
        for i in 0..w.balls.len() {
            let r = w.balls.radius[i] * (1.0 + alpha);
            set_radius(w, i, r);
        }
        settle(w, spec, 10.0)?;
    }
    Ok(())
}

/// Mean stress on the vessel, `(2 σ_lateral + σ_axial) / 3`, Pa.
fn vessel_stress(w: &World, rc: f64, h: f64) -> f64 {
    let lateral = w.walls[2].normal_force / (2.0 * PI * rc * h);
    let axial = 0.5 * (w.walls[0].normal_force + w.walls[1].normal_force) / (PI * rc * rc);
    (2.0 * lateral + axial) / 3.0
}

/// `Σ_balls Σ_contacts ℓ k_n Φ` of the grain-scaling rule: ℓ the distance from the
/// ball's centre to the contact point, Φ = R_ball + R_other (ball-ball) or R_ball
/// (ball-wall); active contacts only.
fn stiffness_moment(w: &World) -> f64 {
    let b = &w.balls;
    let mut sum = 0.0;
    for k in 0..w.contacts.len() {
        if !w.contacts.rec[k].active {
            continue;
        }
        let (i, j) = (w.contacts.a[k] as usize, w.contacts.b[k] as usize);
        let d = (b.pos[j] - b.pos[i]).length();
        let overlap = b.radius[i] + b.radius[j] - d;
        let phi = b.radius[i] + b.radius[j];
        let kn = w.contacts.rec[k].params.kn;
        sum += kn * phi * ((b.radius[i] - 0.5 * overlap) + (b.radius[j] - 0.5 * overlap));
    }
    for k in 0..w.wall_contacts.len() {
        if !w.wall_contacts.rec[k].active {
            continue;
        }
        let i = w.wall_contacts.a[k] as usize;
        sum += w.wall_contacts.rec[k].params.kn * b.radius[i] * b.radius[i];
    }
    sum
}

fn stiffest_modulus(a: &Material, b: &Material) -> f64 {
    let e = |m: &Material| match m.stiffness {
        Stiffness::EffectiveModulus { emod_pa, .. } => emod_pa * PI / 4.0,
        Stiffness::BallModulus { emod_pa, .. } => emod_pa,
        Stiffness::Direct { .. } => 0.0,
    };
    e(a).max(e(b))
}

/// Make the current state the specimen's reference: displacements, DEM time and step
/// count zeroed, and the energy ledger restarted from the current energy (genesis
/// changes radii and materials, which no ledger can follow).
pub fn reset_reference(w: &mut World) {
    w.time = 0.0;
    w.step = 0;
    w.ledger = Default::default();
    w.initialized = false;
    w.balls.reset_displacements();
    for c in &mut w.clumps {
        c.disp = DVec3::ZERO;
    }
    for wall in &mut w.walls {
        wall.disp = DVec3::ZERO;
    }
}

/// For each ball of `which`, the gaps to the surfaces of balls and planar walls (the
/// platens) within `reach`, ascending, each flagged `true` for a wall.
fn surface_gaps(w: &World, which: &[usize], reach: f64) -> Vec<Vec<(f64, bool)>> {
    let mut nb = crate::dem::neighbor::Neighbor::default();
    nb.build(&w.balls, &w.walls, reach, &[]);
    let mut out: Vec<Vec<(f64, bool)>> = vec![Vec::new(); which.len()];
    let pos_of = |i: usize| which.binary_search(&i).ok();
    let b = &w.balls;
    for &(i, j) in &nb.keys_bb {
        let (i, j) = (i as usize, j as usize);
        let gap = (b.pos[j] - b.pos[i]).length() - b.radius[i] - b.radius[j];
        if let Some(k) = pos_of(i) {
            out[k].push((gap, false));
        }
        if let Some(k) = pos_of(j) {
            out[k].push((gap, false));
        }
    }
    for &(i, wi) in &nb.keys_bw {
        // The vessel's cylinder is removed at release: it holds no ball in the end.
        if w.walls[wi as usize].radius().is_some() {
            continue;
        }
        if let Some(k) = pos_of(i as usize) {
            let (_, hgt) = w.walls[wi as usize].geometry(b.pos[i as usize]);
            out[k].push((hgt - b.radius[i as usize], true));
        }
    }
    for g in &mut out {
        g.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

/// Keep only the balls flagged in `keep` (before any bond, clump or load exists).
fn retain_balls(w: &mut World, keep: &[bool]) {
    assert!(w.bonds.is_empty() && w.clumps.is_empty() && w.loads.is_empty());
    let old = std::mem::take(&mut w.balls);
    for (i, &k) in keep.iter().enumerate() {
        if k {
            w.balls.push(
                old.id[i],
                old.pos[i],
                old.vel[i],
                old.spin[i],
                old.radius[i],
                w.materials[old.material[i] as usize].density,
                old.material[i],
                old.fixity[i],
            );
            let last = w.balls.len() - 1;
            w.balls.rock[last] = old.rock[i];
        }
    }
    w.contacts = Default::default();
    w.wall_contacts = Default::default();
    w.neighbor.dirty = true;
    w.initialized = false;
}

/// Turn every rock's balls into a rigid clump (mass properties of the union of its
/// pebbles, overlaps counted once).
fn make_clumps(w: &mut World, layout: &RockLayout, density: f64) {
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); layout.rocks.len()];
    for i in 0..w.balls.len() {
        let r = w.balls.rock[i];
        if r != NO_ROCK {
            let k = layout
                .rocks
                .iter()
                .position(|rk| rk.id == r)
                .expect("assigned rock ids come from the layout");
            members[k].push(i as u32);
        }
    }
    for (k, pebbles) in members.into_iter().enumerate() {
        if pebbles.is_empty() {
            continue;
        }
        let centres: Vec<DVec3> = pebbles.iter().map(|&p| w.balls.pos[p as usize]).collect();
        let radii: Vec<f64> = pebbles
            .iter()
            .map(|&p| w.balls.radius[p as usize])
            .collect();
        let mp = crate::dem::world::mass::mass_properties(&centres, &radii, density, 0.01);
        let (moments, orient) = crate::dem::world::mass::principal_axes(mp.inertia);
        w.add_clump(
            layout.rocks[k].id as u64,
            pebbles,
            mp.mass,
            mp.centroid,
            moments,
            orient,
        );
    }
}

/// Read a specimen file written by [`save`].
pub fn load(path: &std::path::Path) -> Result<Specimen> {
    let s = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let f: SpecimenFile = serde_json::from_str(&s).map_err(|e| Error::Data {
        path: path.display().to_string(),
        message: format!("not a specimen file: {e}"),
    })?;
    if f.format != FORMAT {
        return Err(Error::Data {
            path: path.display().to_string(),
            message: format!("format `{}` is not `{FORMAT}`", f.format),
        });
    }
    Ok(f.specimen)
}

/// Write a specimen file (JSON, every number exact).
pub fn save(specimen: &Specimen, path: &std::path::Path) -> Result<()> {
    let f = SpecimenFileRef {
        format: FORMAT,
        crate_version: env!("CARGO_PKG_VERSION"),
        specimen,
    };
    let s = serde_json::to_string(&f).expect("a specimen of finite numbers serialises");
    std::fs::write(path, s).map_err(|e| Error::io(path, e))
}

const FORMAT: &str = "backfill-creep-specimen-1";

#[derive(Deserialize)]
struct SpecimenFile {
    format: String,
    #[allow(dead_code)]
    crate_version: String,
    specimen: Specimen,
}

#[derive(Serialize)]
struct SpecimenFileRef<'a> {
    format: &'a str,
    crate_version: &'a str,
    specimen: &'a Specimen,
}

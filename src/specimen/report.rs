//! The specimen report: what a built specimen is, measured from its particles.
//!
//! * porosity `1 − Σ V_ball / (π R² H)` (PFC's measure, overlaps ignored);
//! * mean coordination number `2 N_c / N_balls`, `N_c` the ball-ball pairs that touch or
//!   are bonded (pebbles of one clump are not pairs);
//! * bond counts per material pair;
//! * rock count and volume fraction (from the rock balls and from the polyhedra);
//! * the joint angle measured back from the particles: the rock balls of the two sides
//!   are separated by the joint band (and, beyond its end, by the set-back of the rocks
//!   from the joint plane); the plane that separates the two sides' ball centres with
//!   the largest margin is the measured joint plane, and its normal `n` gives the
//!   angle from the axis, `90° − acos|n·z|`;
//! * gaps between neighbouring rocks: the polyhedra's (exact, by construction) and the
//!   particles' (smallest surface-to-surface distance between the two rocks' balls).

use crate::dem::world::World;
use crate::dem::world::ball::NO_ROCK;
use crate::specimen::rocks::RockLayout;
use crate::specimen::spec::SpecimenSpec;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Statistics of a genesis run (part of the report; genesis fills them in).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct GenesisStats {
    /// Cycles of the whole genesis.
    pub cycles: u64,
    /// Floaters grown to touch their neighbours.
    pub floaters_grown: usize,
    /// Floaters deleted (growth capped).
    pub floaters_deleted: usize,
    /// Mean isotropic stress on the vessel before bonding, Pa.
    pub isotropic_stress_pa: f64,
    /// Porosity in the vessel before bonding.
    pub porosity_before_release: f64,
    /// Equilibrium ratio at the end.
    pub final_equilibrium_ratio: f64,
    /// Carved rock balls turned back to cement to keep the gaps and the joint band
    /// ([`crate::specimen::rocks::trim_to_gaps`]).
    #[serde(default)]
    pub rock_balls_trimmed: usize,
}

/// Summary statistics of a sample: count, min, mean, max.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Stats {
    /// Sample size.
    pub count: usize,
    /// Smallest value.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

impl Stats {
    /// Statistics of `v` (zeros if empty).
    pub fn of(v: &[f64]) -> Self {
        if v.is_empty() {
            return Stats::default();
        }
        Stats {
            count: v.len(),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// The report.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct SpecimenReport {
    /// Specimen type label.
    pub specimen_type: String,
    /// Seed.
    pub seed: u64,
    /// Balls (pebbles included).
    pub balls: usize,
    /// Balls that are parts of rocks.
    pub rock_balls: usize,
    /// Rigid clumps.
    pub clumps: usize,
    /// Rocks.
    pub rocks: usize,
    /// Porosity.
    pub porosity: f64,
    /// Target porosity.
    pub porosity_target: f64,
    /// Mean coordination number.
    pub coordination: f64,
    /// Bonds per material pair, `(pair, count)` in name order.
    pub bonds: Vec<(String, usize)>,
    /// Rock volume fraction from the rock balls' volume over all balls' volume.
    pub rock_volume_fraction_balls: f64,
    /// Rock volume fraction of the polyhedra over the specimen volume.
    pub rock_volume_fraction_polyhedra: f64,
    /// Joint angle from the axis, measured from the particles, degrees (none without
    /// rocks on both sides).
    pub joint_angle_measured_deg: Option<f64>,
    /// Joint angle from the axis asked for, degrees.
    pub joint_angle_target_deg: f64,
    /// Gaps between neighbouring rock polyhedra, m.
    pub gaps_polyhedra_m: Stats,
    /// Smallest particle gaps between neighbouring rocks, m.
    pub gaps_particles_m: Stats,
    /// Genesis statistics.
    pub genesis: GenesisStats,
}

/// Measure the report of world `w`.
pub fn report(
    w: &World,
    spec: &SpecimenSpec,
    layout: &RockLayout,
    genesis: GenesisStats,
) -> SpecimenReport {
    let b = &w.balls;
    let n = b.len();
    let height = (w.walls[1].point - w.walls[0].point).dot(DVec3::Z);
    let v_spec = PI * spec.radius_m * spec.radius_m * height;
    let vol = |i: usize| 4.0 / 3.0 * PI * b.radius[i].powi(3);
    let v_balls: f64 = (0..n).map(vol).sum();
    let v_rock: f64 = (0..n).filter(|&i| b.rock[i] != NO_ROCK).map(vol).sum();
    let rock_balls = (0..n).filter(|&i| b.rock[i] != NO_ROCK).count();
    // Coordination: touching or bonded pairs.
    let mut pairs = 0usize;
    for k in 0..w.contacts.len() {
        let m = w.contacts.rec[k].bond;
        let bonded = m != crate::dem::contacts::NO_BOND && w.bonds.rec[m as usize].intact;
        if w.contacts.rec[k].active || bonded {
            pairs += 1;
        }
    }
    // Bonds per material pair.
    let mut bonds: Vec<(String, usize)> = Vec::new();
    for m in 0..w.bonds.len() {
        if !w.bonds.rec[m].intact {
            continue;
        }
        let (ma, mb) = (
            &w.materials[b.material[w.bonds.a[m] as usize] as usize].name,
            &w.materials[b.material[w.bonds.b[m] as usize] as usize].name,
        );
        let key = if ma <= mb {
            format!("{ma}/{mb}")
        } else {
            format!("{mb}/{ma}")
        };
        match bonds.iter_mut().find(|(k, _)| *k == key) {
            Some(e) => e.1 += 1,
            None => bonds.push((key, 1)),
        }
    }
    bonds.sort();
    let v_poly: f64 = layout.rocks.iter().map(|r| r.poly.volume()).sum();
    let rocks = crate::monitor::distinct_rock_ids(w).len();
    SpecimenReport {
        specimen_type: spec.specimen_type.label().into(),
        seed: spec.seed,
        balls: n,
        rock_balls,
        clumps: w.clumps.len(),
        rocks,
        porosity: 1.0 - v_balls / v_spec,
        porosity_target: spec.porosity,
        coordination: if n > 0 {
            2.0 * pairs as f64 / n as f64
        } else {
            0.0
        },
        bonds,
        rock_volume_fraction_balls: if v_balls > 0.0 { v_rock / v_balls } else { 0.0 },
        rock_volume_fraction_polyhedra: v_poly / v_spec,
        joint_angle_measured_deg: measured_joint_angle(w, layout).map(f64::to_degrees),
        joint_angle_target_deg: spec.joint_angle_from_axis().to_degrees(),
        gaps_polyhedra_m: Stats::of(&crate::specimen::rocks::measured_gaps(layout)),
        gaps_particles_m: Stats::of(&particle_gaps(w, layout)),
        genesis,
    }
}

/// Side of each rock id (from the layout).
fn side_of(layout: &RockLayout, rock: u32) -> i8 {
    layout
        .rocks
        .iter()
        .find(|r| r.id == rock)
        .map_or(0, |r| r.side)
}

/// The joint angle from the axis (radians) measured from the particles (module doc).
pub fn measured_joint_angle(w: &World, layout: &RockLayout) -> Option<f64> {
    let b = &w.balls;
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    for i in 0..b.len() {
        if b.rock[i] == NO_ROCK {
            continue;
        }
        match side_of(layout, b.rock[i]) {
            s if s > 0 => plus.push(i),
            s if s < 0 => minus.push(i),
            _ => {}
        }
    }
    if plus.is_empty() || minus.is_empty() {
        return None;
    }
    // Largest-margin separating plane of the two sides' rock-ball centres: the
    // margin of a normal n is ½ (min_+ n·x − max_− n·x); maximise it over the upper
    // hemisphere of normals on a 1° grid, then refine twice by 10× around the best.
    let margin = |n: DVec3| -> f64 {
        let lo = plus
            .iter()
            .map(|&i| n.dot(b.pos[i]))
            .fold(f64::INFINITY, f64::min);
        let hi = minus
            .iter()
            .map(|&i| n.dot(b.pos[i]))
            .fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo - hi)
    };
    let dir = |polar: f64, az: f64| {
        DVec3::new(
            libm::sin(polar) * libm::cos(az),
            libm::sin(polar) * libm::sin(az),
            libm::cos(polar),
        )
    };
    let (mut best, mut bp, mut ba) = (f64::NEG_INFINITY, 0.0f64, 0.0f64);
    let deg = std::f64::consts::PI / 180.0;
    for ip in 0..=180 {
        for ia in 0..360 {
            let (p, a) = (ip as f64 * deg, ia as f64 * deg);
            let m = margin(dir(p, a));
            if m > best {
                (best, bp, ba) = (m, p, a);
            }
        }
    }
    for step in [0.1 * deg, 0.01 * deg] {
        let (cp, ca) = (bp, ba);
        for ip in -10..=10 {
            for ia in -10..=10 {
                let (p, a) = (cp + ip as f64 * step, ca + ia as f64 * step);
                let m = margin(dir(p, a));
                if m > best {
                    (best, bp, ba) = (m, p, a);
                }
            }
        }
    }
    let normal = dir(bp, ba);
    let from_axis_of_normal = normal.dot(DVec3::Z).abs().min(1.0).acos();
    Some(std::f64::consts::FRAC_PI_2 - from_axis_of_normal)
}

/// Smallest surface-to-surface distance between the balls of each pair of neighbouring
/// rocks.
pub fn particle_gaps(w: &World, layout: &RockLayout) -> Vec<f64> {
    let b = &w.balls;
    let mut members: Vec<(u32, Vec<usize>)> =
        layout.rocks.iter().map(|r| (r.id, Vec::new())).collect();
    members.sort_by_key(|m| m.0);
    for i in 0..b.len() {
        if b.rock[i] != NO_ROCK
            && let Ok(k) = members.binary_search_by_key(&b.rock[i], |m| m.0)
        {
            members[k].1.push(i);
        }
    }
    let mut out = Vec::new();
    for &(ra, rb, _) in &layout.pair_gaps {
        let (ia, ib) = (layout.rocks[ra].id, layout.rocks[rb].id);
        let (Ok(ka), Ok(kb)) = (
            members.binary_search_by_key(&ia, |m| m.0),
            members.binary_search_by_key(&ib, |m| m.0),
        ) else {
            continue;
        };
        let (a, bb) = (&members[ka].1, &members[kb].1);
        if a.is_empty() || bb.is_empty() {
            continue;
        }
        let mut best = f64::INFINITY;
        for &i in a {
            for &j in bb {
                best = best.min((b.pos[j] - b.pos[i]).length() - b.radius[i] - b.radius[j]);
            }
        }
        out.push(best);
    }
    out
}

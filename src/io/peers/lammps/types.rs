//! The LAMMPS type tables of an export: atom types (material, radius class), bond types
//! (bond material and the two atom types) with their mean properties, and the rigid
//! bodies of clumps with their density scaling.

use crate::dem::world::World;
use crate::dem::world::ball::Balls;
use crate::dem::world::material::ball_ball_params;
use crate::laws::linear::LinearParams;
use crate::laws::parallel_bond;
use glam::DVec3;
use std::collections::BTreeMap;

/// An atom type: a material at one radius (exact, or a radius class's mean).
pub(super) struct AtomType {
    pub(super) material: u32,
    pub(super) radius: f64,
}

/// Atom types (material, radius class) and each ball's type.
///
/// LAMMPS's `hooke` stiffness is per pair of atom types, not per radius, so a type is
/// a material at one radius: each distinct radius of a material is its own type while
/// the material has at most `max_radius_classes` of them; beyond that the material's
/// radius range is cut into that many equal-width classes, and a class's radius (so its
/// contact stiffness) is the mean radius of its balls. Types are 0-based here, in
/// material order and ascending radius within a material; LAMMPS numbers them from 1.
pub(super) struct AtomTypes {
    pub(super) types: Vec<AtomType>,
    /// Type of each ball.
    pub(super) of_ball: Vec<usize>,
}

impl AtomTypes {
    /// Types for the balls of `world`, with a note for each material put in classes.
    pub(super) fn classify(
        world: &World,
        max_radius_classes: usize,
        notes: &mut Vec<String>,
    ) -> Self {
        let b = &world.balls;
        let n = b.len();
        let nc = max_radius_classes.max(1);
        let mut at = AtomTypes {
            types: Vec::new(),
            of_ball: vec![0usize; n],
        };
        for m in 0..world.materials.len() as u32 {
            let members: Vec<usize> = (0..n).filter(|&i| b.material[i] == m).collect();
            if members.is_empty() {
                continue;
            }
            let mut radii: Vec<f64> = members.iter().map(|&i| b.radius[i]).collect();
            radii.sort_by(f64::total_cmp);
            radii.dedup();
            if radii.len() <= nc {
                at.exact(b, m, &members, &radii);
            } else {
                let classes = at.classes(b, m, &members, (radii[0], radii[radii.len() - 1]), nc);
                notes.push(format!(
                    "material `{}`: {} distinct radii put in {} radius classes; contact \
                     stiffness is the class mean's",
                    world.materials[m as usize].name,
                    radii.len(),
                    classes
                ));
            }
        }
        at
    }

    /// One type per distinct radius (`radii`, ascending) of material `m`'s `members`.
    pub(super) fn exact(&mut self, b: &Balls, m: u32, members: &[usize], radii: &[f64]) {
        let first = self.types.len();
        for &r in radii {
            self.types.push(AtomType {
                material: m,
                radius: r,
            });
        }
        for &i in members {
            let k = radii.iter().position(|&r| r == b.radius[i]).unwrap();
            self.of_ball[i] = first + k;
        }
    }

    /// `nc` equal-width classes over `(lo, hi)` for material `m`'s `members`, each at
    /// its balls' mean radius; empty classes get no type. Returns the classes used.
    pub(super) fn classes(
        &mut self,
        b: &Balls,
        m: u32,
        members: &[usize],
        (lo, hi): (f64, f64),
        nc: usize,
    ) -> usize {
        let class = |r: f64| (((r - lo) / (hi - lo) * nc as f64) as usize).min(nc - 1);
        let mut sum = vec![(0.0f64, 0usize); nc];
        for &i in members {
            let c = class(b.radius[i]);
            sum[c].0 += b.radius[i];
            sum[c].1 += 1;
        }
        let mut index = vec![usize::MAX; nc];
        for (c, &(total, count)) in sum.iter().enumerate() {
            if count > 0 {
                index[c] = self.types.len();
                self.types.push(AtomType {
                    material: m,
                    radius: total / count as f64,
                });
            }
        }
        for &i in members {
            self.of_ball[i] = index[class(b.radius[i])];
        }
        index.iter().filter(|&&x| x != usize::MAX).count()
    }

    /// The linear contact between types `ta` and `tb`: the native ball-ball law at the
    /// types' materials and radii (a `pair_coeff` line).
    pub(super) fn pair_params(&self, world: &World, ta: usize, tb: usize) -> LinearParams {
        let (a, c) = (&self.types[ta], &self.types[tb]);
        ball_ball_params(
            &world.materials[a.material as usize],
            a.radius,
            &world.materials[c.material as usize],
            c.radius,
        )
    }

    /// Largest relative normal-stiffness error that radius classes cause, over the
    /// world's actual contacts (0 when every radius has its own type).
    pub(super) fn contact_stiffness_error(&self, world: &World) -> f64 {
        let c = &world.contacts;
        let mut err = 0.0f64;
        for k in 0..c.len() {
            let (i, j) = (c.a[k] as usize, c.b[k] as usize);
            let exact = c.rec[k].params.kn;
            let typed = self.pair_params(world, self.of_ball[i], self.of_ball[j]).kn;
            if exact > 0.0 {
                err = err.max((typed - exact).abs() / exact);
            }
        }
        err
    }
}

/// A bond type: (bond material, lower atom type, higher atom type).
pub(super) type BondKey = (u32, usize, usize);

/// Sums over a bond type's bonds of its `bond_coeff` values (the coefficients written
/// are their means).
#[derive(Default)]
pub(super) struct BondAcc {
    pub(super) kr: f64,
    pub(super) ks: f64,
    pub(super) kt: f64,
    pub(super) kb: f64,
    pub(super) fcr: f64,
    pub(super) fcs: f64,
    pub(super) tct: f64,
    pub(super) tcb: f64,
    pub(super) count: usize,
}

/// Intact parallel bonds as `bond_style bpm/rotational` bonds.
///
/// Per bond of radius R̄ (area Ā, inertia Ī, polar J̄): stiffnesses `Kr = k̄nĀ, Ks = k̄sĀ,
/// Kt = k̄sJ̄, Kb = k̄nĪ` and break limits `Fcr = σ̄cĀ, Fcs = c̄Ā, Tct = c̄J̄/R̄, Tcb =
/// σ̄cĪ/R̄` (bpm/rotational breaks on the sum of the four ratios, which is not
/// Formula (1)); a bond type's coefficients are the means over its bonds. Types are
/// numbered from 1 in key order, bonds from 1 in the world's order; broken bonds are
/// left out.
pub(super) struct BondTypes {
    pub(super) types: BTreeMap<BondKey, BondAcc>,
    /// LAMMPS bond type of each key.
    pub(super) index: BTreeMap<BondKey, usize>,
    /// Intact bonds: type and the two balls (0-based).
    pub(super) rows: Vec<(BondKey, usize, usize)>,
}

impl BondTypes {
    /// Bond types of `world`'s intact bonds (balls typed by `of_ball`), with notes for
    /// broken bonds, bonds installed with `linear = "reset"` and strengths averaged
    /// over a type.
    pub(super) fn collect(world: &World, of_ball: &[usize], notes: &mut Vec<String>) -> Self {
        let bl = &world.bonds;
        let mut types: BTreeMap<BondKey, BondAcc> = BTreeMap::new();
        let mut rows = Vec::new();
        let mut reset = 0usize;
        let mut broken = 0usize;
        for m in 0..bl.len() {
            if !bl.rec[m].intact {
                broken += 1;
                continue;
            }
            if bl.rec[m].linear_ref != 0.0 {
                reset += 1;
            }
            let (i, j) = (bl.a[m] as usize, bl.b[m] as usize);
            let key = (
                bl.material[m],
                of_ball[i].min(of_ball[j]),
                of_ball[i].max(of_ball[j]),
            );
            let r = bl.rec[m].radius;
            let (area, inertia, polar) = (
                parallel_bond::area(r),
                parallel_bond::inertia(r),
                parallel_bond::polar(r),
            );
            let acc = types.entry(key).or_default();
            acc.kr += bl.rec[m].kn * area;
            acc.ks += bl.rec[m].ks * area;
            acc.kt += bl.rec[m].ks * polar;
            acc.kb += bl.rec[m].kn * inertia;
            acc.fcr += bl.rec[m].sigma_c * area;
            acc.fcs += bl.rec[m].cohesion * area;
            acc.tct += bl.rec[m].cohesion * polar / r;
            acc.tcb += bl.rec[m].sigma_c * inertia / r;
            acc.count += 1;
            rows.push((key, i, j));
        }
        let index = types
            .keys()
            .enumerate()
            .map(|(k, key)| (*key, k + 1))
            .collect();
        if broken > 0 {
            notes.push(format!("{broken} broken bonds are not exported"));
        }
        if reset > 0 {
            notes.push(format!(
                "{reset} bonds were installed with linear = \"reset\": LAMMPS has no reference \
                 gap, so their contact acts on the full overlap (native: overlap less the \
                 overlap at bonding)"
            ));
        }
        if types.values().any(|a| a.count > 1) {
            let spread = rows.len() > types.len();
            if spread
                && (0..bl.len()).any(|m| bl.rec[m].intact && bl.rec[m].sigma_c != bl.rec[0].sigma_c)
            {
                notes.push(
                    "bond strengths vary bond by bond: break limits are the bond type's mean"
                        .into(),
                );
            }
        }
        BondTypes { types, index, rows }
    }
}

/// Rigid clumps as `fix rigid` bodies (`bodystyle molecule`).
///
/// Molecule id = clump index + 1, free balls molecule 0. LAMMPS computes a body's mass
/// properties from its pebbles as separate spheres, which counts overlaps twice, so
/// each clump's pebble densities are scaled for their total to be the native clump
/// mass (the union's); the centroid and inertia then differ by the overlap lenses.
pub(super) struct ClumpBodies {
    /// Molecule id of each ball.
    pub(super) molecule: Vec<usize>,
    /// Factor on each ball's density (1 off clumps).
    pub(super) density_scale: Vec<f64>,
    /// Largest relative difference of LAMMPS's moment-of-inertia trace (spheres,
    /// parallel axes, scaled masses) from the native principal moments'.
    pub(super) max_inertia_error: f64,
}

impl ClumpBodies {
    pub(super) fn new(world: &World) -> Self {
        let b = &world.balls;
        let n = b.len();
        let mut bodies = ClumpBodies {
            molecule: vec![0usize; n],
            density_scale: vec![1.0f64; n],
            max_inertia_error: 0.0,
        };
        for (c, cl) in world.clumps.iter().enumerate() {
            let sum: f64 = cl.pebbles.iter().map(|&p| b.mass[p as usize]).sum();
            let k = if sum > 0.0 { cl.mass / sum } else { 1.0 };
            let mut com = DVec3::ZERO;
            for &p in &cl.pebbles {
                let p = p as usize;
                bodies.molecule[p] = c + 1;
                bodies.density_scale[p] = k;
                com += b.pos[p] * (b.mass[p] * k);
            }
            com /= cl.mass;
            let mut trace = 0.0;
            for &p in &cl.pebbles {
                let p = p as usize;
                let m = b.mass[p] * k;
                trace += 3.0 * 0.4 * m * b.radius[p].powi(2)
                    + 2.0 * m * (b.pos[p] - com).length_squared();
            }
            let native = cl.moments.x + cl.moments.y + cl.moments.z;
            if native > 0.0 {
                bodies.max_inertia_error = bodies
                    .max_inertia_error
                    .max((trace - native).abs() / native);
            }
        }
        bodies
    }

    /// Notes on what the `clumps` bodies approximate (none without clumps).
    pub(super) fn note(&self, clumps: usize, notes: &mut Vec<String>) {
        if clumps == 0 {
            return;
        }
        notes.push(format!(
            "{} clumps as fix rigid bodies (molecule ids); LAMMPS sums the pebbles as separate \
             spheres, so overlaps count twice: pebble densities are scaled to the native \
             clump mass, and the moments of inertia differ from the native ones by up to \
             {:.2e} (trace)",
            clumps, self.max_inertia_error
        ));
        notes.push(
            "fix rigid does not turn a pebble's bpm/sphere quaternion: the bending and \
             twisting springs of bonds on clump pebbles do not see the clump's rotation"
                .into(),
        );
    }
}

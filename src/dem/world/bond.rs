//! Parallel bonds: bond materials (parameters) and the bond list (state).
//!
//! Bonds are kept in a list sorted by `(a, b)` (ball indices, `a < b`) that never
//! reorders: a broken bond stays in the list, flagged, so its linear-contact reference
//! overlap (see [`BondRec::linear_ref`]) survives, as PFC keeps a contact's reference
//! gap after its bond breaks.

use crate::laws::parallel_bond::BondForce;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Parallel-bond stress-corrosion parameters (Potyondy 2007): the bond diameter
/// shrinks at `β₁ exp(β₂ σ̄/σ̄_c)` while `σ̄ ≥ σ_a`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PscParams {
    /// β₁, m/s (rate of diameter loss at zero stress).
    pub beta1_m_s: f64,
    /// β₂, dimensionless.
    pub beta2: f64,
    /// Activation (micro-activation) stress σ_a, Pa.
    pub sigma_a_pa: f64,
}

/// A bond material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondMaterial {
    /// Name.
    pub name: String,
    /// Bond modulus Ē, Pa.
    pub emod: f64,
    /// Bond stiffness ratio κ̄ = k̄_n/k̄_s (0: no shear stiffness).
    pub kratio: f64,
    /// Radius multiplier λ̄.
    pub radius_multiplier: f64,
    /// Mean tensile strength σ̄_c, Pa.
    pub tensile_strength: f64,
    /// Standard deviation of σ̄_c, Pa (0: uniform).
    pub tensile_strength_sd: f64,
    /// Mean cohesion c̄, Pa.
    pub cohesion: f64,
    /// Standard deviation of c̄, Pa.
    pub cohesion_sd: f64,
    /// Friction angle φ̄, degrees.
    pub friction_angle_deg: f64,
    /// Stress corrosion, if any.
    pub psc: Option<PscParams>,
}

/// All bonds, sorted by `(a, b)`: the keys, material and ball radius as columns (the
/// merge, the search and the set-up read them), everything the force loop reads of a
/// bond as one record ([`BondRec`]), one stream where it read ten columns. Files
/// (specimens, checkpoints) keep the column layout ([`BondColumns`]), so that a file
/// written before the record loads unchanged.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(try_from = "BondColumns", into = "BondColumns")]
pub struct BondList {
    /// Lower ball index.
    pub a: Vec<u32>,
    /// Higher ball index.
    pub b: Vec<u32>,
    /// Bond material index.
    pub material: Vec<u32>,
    /// `min(R_A, R_B)`, m (the radius multiplier is `radius / ball_radius`).
    pub ball_radius: Vec<f64>,
    /// The state and parameters of each bond.
    pub rec: Vec<BondRec>,
}

/// One bond's state and parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BondRec {
    /// Intact (not broken).
    pub intact: bool,
    /// Reference overlap of the pair's linear contact (the overlap at bonding when the
    /// linear part is reset; 0 otherwise): the linear law uses `overlap − linear_ref`.
    pub linear_ref: f64,
    /// Current bond radius R̄, m.
    pub radius: f64,
    /// Normal stiffness k̄_n, Pa/m.
    pub kn: f64,
    /// Shear stiffness k̄_s, Pa/m.
    pub ks: f64,
    /// Normal at the last step (A to B).
    pub normal: DVec3,
    /// Force and moment carried.
    pub force: BondForce,
    /// Tensile strength σ̄_c of this bond, Pa.
    pub sigma_c: f64,
    /// Cohesion c̄ of this bond, Pa.
    pub cohesion: f64,
    /// tan φ̄.
    pub tan_phi: f64,
}

/// The file layout of a [`BondList`]: one column per quantity, in this order (the
/// layout of the files written before [`BondRec`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BondColumns {
    a: Vec<u32>,
    b: Vec<u32>,
    material: Vec<u32>,
    radius: Vec<f64>,
    ball_radius: Vec<f64>,
    kn: Vec<f64>,
    ks: Vec<f64>,
    sigma_c: Vec<f64>,
    cohesion: Vec<f64>,
    tan_phi: Vec<f64>,
    force: Vec<BondForce>,
    normal: Vec<DVec3>,
    intact: Vec<bool>,
    linear_ref: Vec<f64>,
}

impl From<BondList> for BondColumns {
    fn from(l: BondList) -> Self {
        use crate::dem::contacts::column;
        let r = &l.rec;
        BondColumns {
            radius: column(r, |r| r.radius),
            kn: column(r, |r| r.kn),
            ks: column(r, |r| r.ks),
            sigma_c: column(r, |r| r.sigma_c),
            cohesion: column(r, |r| r.cohesion),
            tan_phi: column(r, |r| r.tan_phi),
            linear_ref: column(r, |r| r.linear_ref),
            force: column(r, |r| r.force),
            normal: column(r, |r| r.normal),
            intact: column(r, |r| r.intact),
            a: l.a,
            b: l.b,
            material: l.material,
            ball_radius: l.ball_radius,
        }
    }
}

impl TryFrom<BondColumns> for BondList {
    type Error = String;
    /// Columns of unequal length (a damaged or hand-edited file) are refused.
    fn try_from(c: BondColumns) -> Result<Self, String> {
        let n = c.a.len();
        let lens = [
            ("b", c.b.len()),
            ("material", c.material.len()),
            ("radius", c.radius.len()),
            ("ball_radius", c.ball_radius.len()),
            ("kn", c.kn.len()),
            ("ks", c.ks.len()),
            ("sigma_c", c.sigma_c.len()),
            ("cohesion", c.cohesion.len()),
            ("tan_phi", c.tan_phi.len()),
            ("force", c.force.len()),
            ("normal", c.normal.len()),
            ("intact", c.intact.len()),
            ("linear_ref", c.linear_ref.len()),
        ];
        crate::dem::contacts::equal_columns("bond", n, &lens)?;
        let rec = (0..n)
            .map(|k| BondRec {
                intact: c.intact[k],
                linear_ref: c.linear_ref[k],
                radius: c.radius[k],
                kn: c.kn[k],
                ks: c.ks[k],
                normal: c.normal[k],
                force: c.force[k],
                sigma_c: c.sigma_c[k],
                cohesion: c.cohesion[k],
                tan_phi: c.tan_phi[k],
            })
            .collect();
        Ok(BondList {
            a: c.a,
            b: c.b,
            material: c.material,
            ball_radius: c.ball_radius,
            rec,
        })
    }
}

impl BondList {
    /// Number of bonds (intact or broken).
    pub fn len(&self) -> usize {
        self.a.len()
    }
    /// No bonds?
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
    /// Number of intact bonds.
    pub fn intact_count(&self) -> usize {
        self.rec.iter().filter(|r| r.intact).count()
    }
    /// Restore the `(a, b)` order after appending (set-up only).
    pub fn sort(&mut self) {
        let n = self.len();
        if (1..n).all(|k| (self.a[k - 1], self.b[k - 1]) < (self.a[k], self.b[k])) {
            return;
        }
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by_key(|&k| (self.a[k], self.b[k]));
        fn permute<T: Clone>(v: &mut Vec<T>, idx: &[usize]) {
            *v = idx.iter().map(|&k| v[k].clone()).collect();
        }
        permute(&mut self.a, &idx);
        permute(&mut self.b, &idx);
        permute(&mut self.material, &idx);
        permute(&mut self.ball_radius, &idx);
        permute(&mut self.rec, &idx);
    }

    /// Position of the bond of pair `(a, b)`, if any.
    pub fn find(&self, a: u32, b: u32) -> Option<usize> {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let mut l = 0usize;
        let mut r = self.len();
        while l < r {
            let m = (l + r) / 2;
            match (self.a[m], self.b[m]).cmp(&(lo, hi)) {
                std::cmp::Ordering::Less => l = m + 1,
                std::cmp::Ordering::Greater => r = m,
                std::cmp::Ordering::Equal => return Some(m),
            }
        }
        None
    }
}

/// How the linear part of an overlapping pair is treated when the pair is bonded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearAtBonding {
    /// Keep the linear contact's overlap force (PFC's `bond` default).
    #[default]
    Keep,
    /// Reset the linear contact's reference gap to the current gap, so that the pair
    /// starts force-free (PFC's reference-gap option, `g_r = g`).
    Reset,
}

/// A rule that bonds every ball pair with gap `≤ gap`, optionally only between balls of
/// two given materials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondInstall {
    /// Bond material index.
    pub material: u32,
    /// Installation gap, m (pairs with `|x_B − x_A| − R_A − R_B ≤ gap` are bonded).
    pub gap: f64,
    /// If set, only pairs whose ball materials are these two (either order).
    pub between: Option<(u32, u32)>,
    /// Linear part at bonding.
    pub linear: LinearAtBonding,
}

impl crate::dem::world::World {
    /// Bond balls `i` and `j` (indices) with bond material `material`; strengths are
    /// drawn from the material's distributions with `rng` (truncated at 0, FishTank's
    /// rule). Returns `false` if the pair is already bonded.
    pub fn add_bond(
        &mut self,
        i: usize,
        j: usize,
        material: u32,
        linear: LinearAtBonding,
        rng: &mut crate::rng::Rng,
    ) -> bool {
        if self.bonded_or_same(i, j) {
            return false;
        }
        let strengths = self.draw_strengths(material, rng);
        self.add_bond_with_strengths(i, j, material, linear, strengths)
    }

    /// Are `i` and `j` one ball, or already bonded?
    fn bonded_or_same(&self, i: usize, j: usize) -> bool {
        i == j || self.bonds.find(i.min(j) as u32, i.max(j) as u32).is_some()
    }

    /// A bond's tensile strength and cohesion drawn from `material`'s distributions
    /// (truncated at 0, FishTank's rule), in that order.
    fn draw_strengths(&self, material: u32, rng: &mut crate::rng::Rng) -> (f64, f64) {
        let m = &self.bond_materials[material as usize];
        let sigma_c = rng.truncated_normal(m.tensile_strength, m.tensile_strength_sd, 0.0);
        let cohesion = rng.truncated_normal(m.cohesion, m.cohesion_sd, 0.0);
        (sigma_c, cohesion)
    }

    /// [`World::add_bond`](crate::dem::world::World::add_bond) with the strengths given.
    fn add_bond_with_strengths(
        &mut self,
        i: usize,
        j: usize,
        material: u32,
        linear: LinearAtBonding,
        (sigma_c, cohesion): (f64, f64),
    ) -> bool {
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        if self.bonded_or_same(a, b) {
            return false;
        }
        let m = &self.bond_materials[material as usize];
        let (ra, rb) = (self.balls.radius[a], self.balls.radius[b]);
        let rmin = ra.min(rb);
        let kn = m.emod / (ra + rb);
        let ks = if m.kratio == 0.0 { 0.0 } else { kn / m.kratio };
        let d = self.balls.pos[b] - self.balls.pos[a];
        let overlap = ra + rb - d.length();
        let linear_ref = match linear {
            LinearAtBonding::Reset if overlap > 0.0 => overlap,
            _ => 0.0,
        };
        let at = self.bonds.len();
        let l = &mut self.bonds;
        l.a.insert(at, a as u32);
        l.b.insert(at, b as u32);
        l.material.insert(at, material);
        l.ball_radius.insert(at, rmin);
        l.rec.insert(
            at,
            BondRec {
                intact: true,
                linear_ref,
                radius: m.radius_multiplier * rmin,
                kn,
                ks,
                normal: if d.length() > 0.0 {
                    d.normalize()
                } else {
                    DVec3::Z
                },
                force: BondForce::default(),
                sigma_c,
                cohesion,
                tan_phi: libm::tan(m.friction_angle_deg.to_radians()),
            },
        );
        // The list was sorted: only an out-of-order tail needs the full sort (so a
        // rule that adds pairs in key order costs O(1) per bond).
        if at > 0 && (l.a[at - 1], l.b[at - 1]) > (a as u32, b as u32) {
            l.sort();
        }
        self.neighbor.dirty = true;
        self.initialized = false;
        true
    }

    /// Apply an installation rule; strengths drawn from `seed` as in
    /// [`World::install_bonds_with`](crate::dem::world::World::install_bonds_with).
    /// Returns the number of bonds made.
    pub fn install_bonds(&mut self, rule: &BondInstall, seed: u64) -> usize {
        let between = rule.between;
        let material = rule.material;
        self.install_bonds_with(rule.gap, rule.linear, seed, |w, a, b| {
            if let Some((m1, m2)) = between {
                let (ma, mb) = (w.balls.material[a], w.balls.material[b]);
                if !((ma, mb) == (m1, m2) || (ma, mb) == (m2, m1)) {
                    return None;
                }
            }
            Some(material)
        })
    }

    /// Bond every pair (in key order) with gap `≤ gap` for which `choose(world, a, b)`
    /// names a bond material; strengths drawn from `seed` in the order of the pairs' ball
    /// ids (so independent of the balls' storage order). Pebbles of
    /// one clump are never bonded to each other. Returns the number of bonds made.
    pub fn install_bonds_with(
        &mut self,
        gap: f64,
        linear: LinearAtBonding,
        seed: u64,
        mut choose: impl FnMut(&Self, usize, usize) -> Option<u32>,
    ) -> usize {
        let mut pairs = Vec::new();
        let mut nb = crate::dem::neighbor::Neighbor::default();
        nb.build(&self.balls, &[], gap.max(0.0) + 1e-12, &[]);
        for &(a, b) in &nb.keys_bb {
            let (a, b) = (a as usize, b as usize);
            // The lower id's radius first: the same bits whatever the storage order
            // (`|x_b − x_a|` is symmetric; the subtraction order is not).
            let (lo, hi) = if self.balls.id[a] <= self.balls.id[b] {
                (a, b)
            } else {
                (b, a)
            };
            let g = (self.balls.pos[b] - self.balls.pos[a]).length()
                - self.balls.radius[lo]
                - self.balls.radius[hi];
            if g > gap {
                continue;
            }
            if let Some(m) = choose(self, a, b) {
                pairs.push((a, b, m));
            }
        }
        // Strengths are drawn in the order of the pairs' ball ids, and the bonds added
        // in index order: the same pair gets the same strengths whatever the storage
        // order of the balls (genesis's spatial order, `world::order`). Balls made in
        // order carry increasing ids, so there the two orders are one.
        let id = &self.balls.id;
        let id_pair = |&(a, b, _): &(usize, usize, u32)| {
            let (x, y) = (id[a], id[b]);
            (x.min(y), x.max(y))
        };
        let mut draw: Vec<usize> = (0..pairs.len()).collect();
        if !pairs.windows(2).all(|w| id_pair(&w[0]) < id_pair(&w[1])) {
            draw.sort_by_key(|&k| id_pair(&pairs[k]));
        }
        let mut rng = crate::rng::Rng::new(seed);
        let mut strengths = vec![None; pairs.len()];
        for k in draw {
            let (a, b, m) = pairs[k];
            if !self.bonded_or_same(a, b) {
                strengths[k] = Some(self.draw_strengths(m, &mut rng));
            }
        }
        let mut made = 0;
        for ((a, b, m), s) in pairs.into_iter().zip(strengths) {
            if let Some(s) = s
                && self.add_bond_with_strengths(a, b, m, linear, s)
            {
                made += 1;
            }
        }
        made
    }
}

/// The PSC parameter β₂ calibrated at the test resolution (the paper does not give β₂),
/// found by `backfill-creep calibrate-psc --type I --resolution test --stress-fraction 0.8
/// --target-time 1d --seeds 3`: with Table 1's β₁, a Type-I test-resolution specimen
/// under 80 % of its UCS fails in about one day of PSC time (seed geometric mean), the
/// scale of a laboratory creep stage (the paper's "short-time creep"). The record is
/// `validation/calibration/`; `tests/calibrate02_shipped_beta2.rs` checks that this
/// constant is its verified value (VALIDATION.md, "PSC time scale").
pub const BETA2_TEST_RESOLUTION: f64 = 54.8;

/// β₂ calibrated the same way at the default resolution (the main job's): record
/// `validation/calibration-default/`, checked by the same test. The time scale does not
/// survive a change of resolution at one β₂ (the default specimen's bonds sit at a lower
/// stress ratio), so each resolution preset carries its own calibrated β₂
/// ([`crate::specimen::spec::Resolution::calibrated_beta2`]); β₁ stays Table 1's.
pub const BETA2_DEFAULT_RESOLUTION: f64 = 61.4;

impl BondMaterial {
    /// The same material with PSC parameter β₂ set to `beta2` (no effect without PSC).
    pub fn with_beta2(mut self, beta2: f64) -> Self {
        if let Some(p) = self.psc.as_mut() {
            p.beta2 = beta2;
        }
        self
    }

    /// Table 1 of the paper, phyllite (waste rock) bonds: strengths read as MPa (the
    /// table prints KPa; see VALIDATION.md), material parameter = β₁ (m/s), crack
    /// initiation stress = σ_a. Bond modulus and stiffness ratio as the particles'. β₂ is the
    /// default resolution's calibrated value ([`BETA2_DEFAULT_RESOLUTION`]); the specimen
    /// presets set each resolution's own ([`BondMaterial::with_beta2`]).
    pub fn table1_phyllite() -> Self {
        BondMaterial {
            name: "phyllite".into(),
            emod: 33.5e9,
            kratio: 1.0,
            radius_multiplier: 1.0,
            tensile_strength: 62.5e6,
            tensile_strength_sd: 0.0,
            cohesion: 60.0e6,
            cohesion_sd: 0.0,
            friction_angle_deg: 0.0,
            psc: Some(PscParams {
                beta1_m_s: 6.5e-15,
                beta2: BETA2_DEFAULT_RESOLUTION,
                sigma_a_pa: 17.0e6,
            }),
        }
    }

    /// Table 1 of the paper, cement-tailings bonds (see [`BondMaterial::table1_phyllite`]).
    pub fn table1_cement_tailings() -> Self {
        BondMaterial {
            name: "cement-tailings".into(),
            emod: 7.0e9,
            kratio: 0.8,
            radius_multiplier: 1.0,
            tensile_strength: 6.0e6,
            tensile_strength_sd: 0.0,
            cohesion: 5.45e6,
            cohesion_sd: 0.0,
            friction_angle_deg: 0.0,
            psc: Some(PscParams {
                beta1_m_s: 4.0e-16,
                beta2: BETA2_DEFAULT_RESOLUTION,
                sigma_a_pa: 0.9e6,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_presets_activate_below_strength() {
        // The point of the MPa reading: σ_a < σ̄_c, so bonds can corrode before breaking.
        for m in [
            BondMaterial::table1_phyllite(),
            BondMaterial::table1_cement_tailings(),
        ] {
            let p = m.psc.unwrap();
            assert!(p.sigma_a_pa < m.tensile_strength);
        }
    }

    /// Bond strengths are drawn by ball id: the same packing stored in another order
    /// (a seeded shuffle) gets the same bonds with the same strengths, pair for pair, bit
    /// for bit; and the order of creation draws them in pair order, as before ids
    /// decided (the draw of the k-th bond is the k-th pair of draws of the seed).
    #[test]
    fn strengths_go_to_the_same_pairs_whatever_the_storage_order() {
        let mut m = crate::packing::unbreakable_bond_material(None);
        (m.tensile_strength, m.tensile_strength_sd) = (6e6, 1.2e6);
        (m.cohesion, m.cohesion_sd) = (6e6, 1.2e6);
        let by_id = |shuffle: bool| {
            let mut w = crate::packing::dense_packing(400, 0.001, 42);
            if shuffle {
                let order = crate::dem::world::order::shuffled_order(w.balls.len(), 3);
                w.reorder_balls(&order);
            }
            w.bond_materials.push(m.clone());
            let made = w.install_bonds(&crate::packing::BENCH_BONDING, 9);
            let (b, id) = (&w.bonds, &w.balls.id);
            let map: std::collections::BTreeMap<(u64, u64), (u64, u64)> = (0..b.len())
                .map(|k| {
                    let (x, y) = (id[b.a[k] as usize], id[b.b[k] as usize]);
                    (
                        (x.min(y), x.max(y)),
                        (b.rec[k].sigma_c.to_bits(), b.rec[k].cohesion.to_bits()),
                    )
                })
                .collect();
            assert_eq!(map.len(), made);
            (map, w)
        };
        let (plain, w) = by_id(false);
        let (shuffled, _) = by_id(true);
        assert!(plain.len() > 500, "{} bonds", plain.len());
        assert_eq!(plain, shuffled);
        // In the order of creation the k-th bond (in (a, b) order) has the k-th draws.
        let mut rng = crate::rng::Rng::new(9);
        for k in 0..w.bonds.len() {
            let s = rng.truncated_normal(6e6, 1.2e6, 0.0);
            let c = rng.truncated_normal(6e6, 1.2e6, 0.0);
            assert_eq!(
                (w.bonds.rec[k].sigma_c, w.bonds.rec[k].cohesion),
                (s, c),
                "bond {k}"
            );
        }
    }
}

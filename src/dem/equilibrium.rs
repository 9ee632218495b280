//! Static equilibrium of a world: the unbalanced-force ratios, cycling until one is
//! reached, and density scaling (the quasi-static device of PFC). Used by genesis
//! ([`crate::specimen::genesis`]), the creep experiment ([`crate::procedure::creep`])
//! and the PSC outer loop ([`crate::dem::corrosion`]).
//!
//! # Ratios (PFC5/6 `model solve ratio-average` / `ratio-maximum`;
//! `shared/reference/pfc-psc.md` §2.4)
//! Over the free bodies `b` (balls not in a clump and not fixed in all three
//! translations, and clumps), with `F_b` the unbalanced force (contact forces + weight +
//! applied load, fixed components left out) and `A_b = Σ|contact forces| + |weight| +
//! |applied load|` the applied force:
//!
//! ```text
//! average ratio  R_avg = Σ_b |F_b| / Σ_b A_b
//! maximum ratio  R_max = max_b |F_b| / (Σ_b A_b / N)      (N free bodies)
//! ```
//!
//! `R_max ≥ R_avg` always (`N max|F_b| ≥ Σ|F_b|`). A single body left with one contact
//! force `f` unbalanced, among bodies of coordination Z carrying forces of about `f`,
//! adds `≈ 1/(N Z)` to `R_avg` (invisible at 1e-4 once N Z > 10⁴) but `≈ 1/Z` to
//! `R_max`; the maximum ratio therefore sees a broken bond's load that has not been
//! redistributed, the average ratio does not.

use crate::dem::world::ball::NO_BODY;
use crate::dem::world::{TimeStep, World};
use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Both unbalanced-force ratios of a state (see the module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ratios {
    /// `Σ|F_b| / Σ A_b`.
    pub average: f64,
    /// `max|F_b| / (Σ A_b / N)`.
    pub maximum: f64,
}

/// Which ratio decides that a state is in equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// The average ratio at most its limit (psc.fis's test).
    #[default]
    Average,
    /// The maximum ratio at most its limit.
    Maximum,
    /// Both at most their limits.
    Both,
}

/// An equilibrium test: criterion, limits and cycle bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumTest {
    /// Which ratio decides.
    pub criterion: Criterion,
    /// Limit of the average ratio.
    pub average_limit: f64,
    /// Limit of the maximum ratio.
    pub maximum_limit: f64,
    /// Cycles before the first check.
    pub min_steps: u64,
    /// Cycles between checks.
    pub interval: u64,
    /// Cycles after which the equilibrium counts as not reached.
    pub max_steps: u64,
    /// Cycles that must pass after a bond breaks during this equilibration (or in
    /// the corrosion step just before it) before a check can pass: the released load's
    /// stress-wave crossing of the specimen. 0: none.
    pub settle_after_crack: u64,
}

impl EquilibriumTest {
    /// A plain test of a static state (no wave-crossing settle): `criterion` with its two
    /// limits, checked every 50 cycles after the first 10, given up after `max_steps`.
    pub fn cycled(
        criterion: Criterion,
        average_limit: f64,
        maximum_limit: f64,
        max_steps: u64,
    ) -> Self {
        EquilibriumTest {
            criterion,
            average_limit,
            maximum_limit,
            min_steps: 10,
            interval: 50,
            max_steps,
            settle_after_crack: 0,
        }
    }

    /// Whether `r` passes the criterion.
    pub fn passes(&self, r: &Ratios) -> bool {
        match self.criterion {
            Criterion::Average => r.average <= self.average_limit,
            Criterion::Maximum => r.maximum <= self.maximum_limit,
            Criterion::Both => r.average <= self.average_limit && r.maximum <= self.maximum_limit,
        }
    }
}

/// The result of cycling towards equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibration {
    /// Whether the criterion was met within the cycle cap.
    pub reached: bool,
    /// Cycles taken.
    pub cycles: u64,
    /// The ratios at the end.
    pub ratios: Ratios,
}

impl World {
    /// The average equilibrium ratio (see the module doc; PFC's `ratio-average`).
    pub fn equilibrium_ratio(&self) -> f64 {
        self.equilibrium_ratios().average
    }

    /// Both equilibrium ratios (see the module doc). Fixed degrees of freedom carry
    /// reactions and are left out of the unbalanced forces.
    pub fn equilibrium_ratios(&self) -> Ratios {
        let b = &self.balls;
        let g = self.settings.gravity;
        let mut num = 0.0;
        let mut den = 0.0;
        let mut largest = 0.0f64;
        let mut bodies = 0usize;
        let mut cursor = 0usize;
        for i in 0..b.len() {
            if b.body[i] != NO_BODY {
                continue;
            }
            let (lf, _) = self.loads_on(i, self.time, &mut cursor);
            let mut f = b.force[i] + g * b.mass[i] + lf;
            let fix = b.fixity[i];
            for c in 0..3 {
                if fix.translation(c) {
                    f[c] = 0.0;
                }
            }
            if fix.0 & 0b111 == 0b111 {
                continue;
            }
            let u = f.length();
            num += u;
            largest = largest.max(u);
            bodies += 1;
            den += b.force_mag[i] + (g * b.mass[i]).length() + lf.length();
        }
        if !self.clumps.is_empty() {
            let mut loads = Vec::new();
            self.gather_clump_loads(self.time, &mut loads);
            for (c, l) in self.clumps.iter().zip(&loads) {
                let w = g * c.mass;
                let u = (l.force + l.applied_force + w).length();
                num += u;
                largest = largest.max(u);
                bodies += 1;
                den += l.force_mag + w.length() + l.applied_force.length();
            }
        }
        if den > 0.0 {
            Ratios {
                average: num / den,
                maximum: largest * bodies as f64 / den,
            }
        } else {
            Ratios::default()
        }
    }

    /// Cycle until `test` passes (first checked after `min_steps` cycles, then every
    /// `interval`), or until `max_steps` cycles have passed.
    ///
    /// With `settle_after_crack > 0`, a check passes only once that many cycles have
    /// passed since the last crack recorded at or after the start (a crack's `step` is
    /// the cycle it broke at).
    pub fn equilibrate_by(&mut self, test: &EquilibriumTest) -> Result<Equilibration> {
        let start = self.step;
        self.run(test.min_steps)?;
        loop {
            let ratios = self.equilibrium_ratios();
            let settled = test.settle_after_crack == 0
                || self.cracks.last().is_none_or(|c| {
                    c.step < start || self.step - c.step >= test.settle_after_crack
                });
            if settled && test.passes(&ratios) {
                return Ok(Equilibration {
                    reached: true,
                    cycles: self.step - start,
                    ratios,
                });
            }
            if self.step - start >= test.max_steps {
                return Ok(Equilibration {
                    reached: false,
                    cycles: self.step - start,
                    ratios,
                });
            }
            self.run(test.interval.max(1))?;
        }
    }

    /// Cycle until the equilibrium ratio is at most `limit` (checked every
    /// `interval` steps, after at least 10). Returns `Ok(false)` if `max_steps` pass first.
    pub fn equilibrate(&mut self, limit: f64, interval: u64, max_steps: u64) -> Result<bool> {
        let start = self.step;
        self.run(10)?;
        loop {
            if self.equilibrium_ratio() <= limit {
                return Ok(true);
            }
            if self.step - start >= max_steps {
                return Ok(false);
            }
            self.run(interval.max(1))?;
        }
    }

    /// Raise light balls' inertial masses so every ball's critical step equals the
    /// largest (density scaling; see the module doc), and refresh the automatic step.
    pub fn apply_density_scaling(&mut self) -> Result<()> {
        if !self.initialized {
            self.prepare()?;
        }
        self.balls.mass_scale.iter_mut().for_each(|s| *s = 1.0);
        self.clumps.iter_mut().for_each(|c| c.mass_scale = 1.0);
        let (kt, kr) = self.ball_stiffness();
        let b = &self.balls;
        let mut t2 = 0.0f64;
        let clump_k: Vec<(f64, f64)> = self
            .clump_stiffness(&kt, &kr)
            .map(|(t, r, _)| (t, r))
            .collect();
        for (c, &(t, r)) in self.clumps.iter().zip(&clump_k) {
            if t > 0.0 {
                t2 = t2.max((c.mass / t).min(if r > 0.0 {
                    c.moments.min_element() / r
                } else {
                    f64::INFINITY
                }));
            }
        }
        for i in 0..b.len() {
            if b.body[i] != NO_BODY {
                continue;
            }
            if kt[i] > 0.0 {
                let mut d = b.mass[i] / kt[i];
                if kr[i] > 0.0 {
                    d = d.min(b.inertia[i] / kr[i]);
                }
                t2 = t2.max(d);
            }
        }
        for i in 0..b.len() {
            let mut s = 1.0f64;
            if kt[i] > 0.0 {
                s = s.max(kt[i] * t2 / self.balls.mass[i]);
            }
            if kr[i] > 0.0 {
                s = s.max(kr[i] * t2 / self.balls.inertia[i]);
            }
            self.balls.mass_scale[i] = s;
        }
        for (c, &(t, r)) in self.clumps.iter_mut().zip(&clump_k) {
            let mut s = 1.0f64;
            if t > 0.0 {
                s = s.max(t * t2 / c.mass);
            }
            if r > 0.0 {
                s = s.max(r * t2 / c.moments.min_element());
            }
            c.mass_scale = s;
            c.set_spin(c.spin);
        }
        if let TimeStep::Auto { safety } = self.settings.timestep {
            self.dt = safety * self.critical_timestep()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::world::Settings;
    use crate::dem::world::ball::Fixity;
    use glam::DVec3;

    /// Oracle: a hand-built state (no gravity, no loads; unbalanced and applied forces
    /// set directly) whose ratios follow from the definitions by hand:
    /// |F| = 3, 0, 4, 0 (the fourth ball fixed in all translations, so left out);
    /// A = 10, 20, 30 over the three free balls: R_avg = 7/60, R_max = 4·3/60 = 0.2.
    #[test]
    fn ratios_of_a_hand_built_unbalanced_state() {
        let mut w = World::new(Settings {
            gravity: DVec3::ZERO,
            ..Settings::default()
        });
        let f = [
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, -4.0),
            DVec3::new(100.0, 0.0, 0.0),
        ];
        let a = [10.0, 20.0, 30.0, 1000.0];
        for i in 0..4 {
            let fix = if i == 3 { Fixity(0b111) } else { Fixity(0) };
            w.balls.push(
                i as u64 + 1,
                DVec3::new(i as f64, 0.0, 0.0),
                DVec3::ZERO,
                DVec3::ZERO,
                0.1,
                1000.0,
                0,
                fix,
            );
            w.balls.force[i] = f[i];
            w.balls.force_mag[i] = a[i];
        }
        let r = w.equilibrium_ratios();
        assert!((r.average - 7.0 / 60.0).abs() < 1e-15, "{r:?}");
        assert!((r.maximum - 0.2).abs() < 1e-15, "{r:?}");
        assert_eq!(w.equilibrium_ratio(), r.average);
        // The maximum ratio is never below the average one.
        assert!(r.maximum >= r.average);
        let t = EquilibriumTest {
            criterion: Criterion::Maximum,
            average_limit: 1.0,
            maximum_limit: 0.19,
            min_steps: 10,
            interval: 50,
            max_steps: 100,
            settle_after_crack: 0,
        };
        assert!(!t.passes(&r));
        assert!(
            EquilibriumTest {
                criterion: Criterion::Average,
                average_limit: 0.12,
                ..t
            }
            .passes(&r)
        );
        assert!(
            !EquilibriumTest {
                criterion: Criterion::Both,
                average_limit: 0.12,
                ..t
            }
            .passes(&r)
        );
    }

    /// Oracle: the settle rule by counting. A lone free ball in zero gravity is in
    /// equilibrium from the start (both ratios 0), so without a crack the first check
    /// (after `min_steps` = 10 cycles) passes. With a crack recorded at the start, the
    /// checks at 10, 60 and 110 cycles are refused (fewer than 120 since the crack) and
    /// the one at 160 passes; a crack from before the start does not count.
    #[test]
    fn equilibrium_waits_a_settle_time_after_a_crack() {
        let mut w = World::new(Settings {
            gravity: DVec3::ZERO,
            ..Settings::default()
        });
        w.materials.push(crate::dem::world::material::Material {
            name: "m".into(),
            density: 1000.0,
            friction: 0.5,
            stiffness: crate::dem::world::material::Stiffness::EffectiveModulus {
                emod_pa: 1e8,
                kratio: 1.5,
            },
        });
        w.balls.push(
            1,
            DVec3::ZERO,
            DVec3::ZERO,
            DVec3::ZERO,
            0.1,
            1000.0,
            0,
            Fixity(0),
        );
        let t = EquilibriumTest {
            criterion: Criterion::Both,
            average_limit: 1e-4,
            maximum_limit: 1e-2,
            min_steps: 10,
            interval: 50,
            max_steps: 1000,
            settle_after_crack: 120,
        };
        let e = w.equilibrate_by(&t).unwrap();
        assert!(e.reached && e.cycles == 10, "{e:?}");
        let crack = |step| crate::dem::world::Crack {
            step,
            time: 0.0,
            psc_time: 0.0,
            id_a: 1,
            id_b: 2,
            mode: crate::laws::parallel_bond::FailureMode::Tension,
            position: DVec3::ZERO,
            normal: DVec3::Z,
            bond_radius: 0.0,
            energy: 0.0,
        };
        w.cracks.push(crack(w.step));
        let e = w.equilibrate_by(&t).unwrap();
        assert!(e.reached && e.cycles == 160, "{e:?}");
        w.cracks.push(crack(w.step - 1));
        let e = w.equilibrate_by(&t).unwrap();
        assert!(e.reached && e.cycles == 10, "{e:?}");
    }
}

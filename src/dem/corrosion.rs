//! Parallel-bond stress corrosion (PSC; Potyondy 2007, IJRMMS 44:677-691, as
//! implemented in Itasca's `psc.fis`; `shared/reference/pfc-psc.md` §3).
//!
//! # Rate law
//! Every intact bond whose peripheral tensile stress (Formula (1)) is at least the
//! activation stress, `σ̄ ≥ σ_a`, loses diameter at
//!
//! ```text
//! dD̄/dt = −β₁ exp(β₂ σ̄ / σ̄_c)        (so dR̄/dt = −½ β₁ exp(β₂ σ̄/σ̄_c))
//! ```
//!
//! and not at all below `σ_a` (the static-fatigue limit). β₁ (m/s), β₂ and σ_a belong to
//! the bond material; σ̄_c is the bond's own tensile strength.
//!
//! # Corrosion increment
//! Stresses are frozen over a PSC step Δt: each active bond's radius becomes
//! `β R̄` with `β = (R̄ − ½ γ Δt)/R̄`, and its stored forces are scaled by β² and moments by
//! β⁴ so that its *deformation* is unchanged (its stiffnesses k̄_n Ā, k̄_s Ā, k̄ J̄, k̄ Ī
//! scale the same way). The strain energy this removes is booked in the ledger
//! (`corrosion_release`). A bond whose radius falls below 0.01 of its balls' smaller
//! radius fails (tension, as psc.fis's zero-strength rule makes it).
//!
//! # Outer loop ([`run_psc`])
//! 1. equilibrate (loads and servos active) until the equilibrium ratio
//!    ([`crate::dem::equilibrium`]) is at most the limit; if that takes more than
//!    `max_eq_steps` the specimen has failed macroscopically and the current PSC time is
//!    its time to failure;
//! 2. stop if no bond is active (static-fatigue limit: infinite life) or at the time
//!    limit;
//! 3. choose Δt ([`StepControl`]), corrode, advance the PSC time, go to 1.
//!
//! PSC time is separate from DEM time: the DEM cycles only find the equilibria between
//! corrosion increments. For the same reason density scaling is offered
//! ([`PscSettings::density_scaling`]): every ball's inertial mass is raised so that its
//! critical step equals the largest one, so light balls beside heavy ones do not force a
//! tiny step; gravity keeps acting on the physical mass ([`World::apply_density_scaling`],
//! in [`crate::dem::equilibrium`]).

use crate::dem::equilibrium::{Criterion, Equilibration, EquilibriumTest, Ratios};
use crate::dem::implicit::{Fallback, ImplicitCounts, ImplicitSettings};
use crate::dem::world::{Crack, World};
use crate::error::{Error, Result};
use crate::laws::parallel_bond::{self, FailureMode};
use serde::{Deserialize, Serialize};

/// How the PSC step Δt is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum StepControl {
    /// psc.fis: after the start and after any bond break, Δt = (earliest estimated bond
    /// failure time) / `divisor`; every `divisor` steps Δt is multiplied by `growth`.
    PscFis {
        /// psc_dt_nc (4).
        divisor: u32,
        /// psc_dt_fs (2).
        growth: f64,
    },
    /// Accuracy-controlled: Δt bounds, for every active bond, the change of
    /// `β₂ σ̄/σ̄_c` (stresses frozen) and the relative radius change by `bound`, and never
    /// steps past the earliest estimated bond failure.
    Accuracy {
        /// The bound (e.g. 0.01).
        bound: f64,
    },
}

/// PSC run settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PscSettings {
    /// Which ratio decides equilibrium ([`crate::dem::equilibrium::Criterion`]).
    pub criterion: Criterion,
    /// Limit of the average equilibrium ratio (see [`crate::dem::equilibrium`]).
    pub ratio_limit: f64,
    /// Limit of the maximum equilibrium ratio (see [`crate::dem::equilibrium`]).
    pub max_ratio_limit: f64,
    /// Cycles before the first ratio check of an equilibrium (psc.fis: 10).
    pub min_eq_steps: u64,
    /// Steps between ratio checks.
    pub check_interval: u64,
    /// Steps after which an equilibrium not reached means macroscopic failure.
    pub max_eq_steps: u64,
    /// Cycles an equilibrium must run after a bond breaks before it can pass
    /// ([`EquilibriumTest::settle_after_crack`]; 0: none). The creep experiment sets it
    /// to a stress-wave crossing when `creep.eq_wave_floor = "after_crack"`; not a
    /// scenario field.
    #[serde(skip)]
    pub settle_after_crack: u64,
    /// How each equilibrium is found: by cycling (PFC's way, the default) or by the
    /// implicit quasi-static solve with the explicit cycle as fallback
    /// ([`crate::dem::implicit`]). Not a scenario field here: the creep experiment sets it
    /// from `creep.equilibrium`.
    #[serde(skip)]
    pub equilibrium: Equilibrium,
    /// Step control.
    pub control: StepControl,
    /// PSC time limit, s.
    pub time_limit: f64,
    /// Maximum number of corrosion steps (a guard).
    pub max_psc_steps: u64,
    /// Raise light balls' inertial masses so all critical steps are equal.
    pub density_scaling: bool,
}

impl PscSettings {
    /// The equilibrium test these settings define.
    pub fn equilibrium_test(&self) -> EquilibriumTest {
        EquilibriumTest {
            criterion: self.criterion,
            average_limit: self.ratio_limit,
            maximum_limit: self.max_ratio_limit,
            min_steps: self.min_eq_steps,
            interval: self.check_interval,
            max_steps: self.max_eq_steps,
            settle_after_crack: self.settle_after_crack,
        }
    }
}

impl Default for PscSettings {
    fn default() -> Self {
        PscSettings {
            criterion: Criterion::Average,
            ratio_limit: 1e-5,
            max_ratio_limit: 1e-2,
            min_eq_steps: 10,
            check_interval: 50,
            max_eq_steps: 50_000,
            settle_after_crack: 0,
            equilibrium: Equilibrium::Explicit,
            control: StepControl::Accuracy { bound: 0.01 },
            time_limit: f64::INFINITY,
            max_psc_steps: 1_000_000,
            density_scaling: false,
        }
    }
}

/// How the PSC loop finds each equilibrium.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "method")]
pub enum Equilibrium {
    /// Cycle until the equilibrium test passes.
    #[default]
    Explicit,
    /// The implicit solve ([`World::solve_static`]). A bond broken in the corrosion step
    /// or during the solve is redistributed by cycling first (the test with its settle
    /// time), then the solve finishes; any other fallback leaves the equilibrium to the
    /// cycle. Counted in [`World::implicit_counts`].
    Implicit(ImplicitSettings),
}

/// Why a PSC run ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PscEnd {
    /// Equilibrium was lost: macroscopic failure at the PSC time reached.
    Failure,
    /// No bond above σ_a: corrosion has stopped (infinite life).
    StaticFatigueLimit,
    /// The PSC time limit was reached.
    TimeLimit,
    /// The corrosion-step guard was reached.
    StepLimit,
    /// The observer ended the run ([`run_psc_until`]).
    Stopped,
}

/// The outcome of a PSC run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PscOutcome {
    /// Why it ended.
    pub end: PscEnd,
    /// PSC time at the end, s (the time to failure if `end` is `Failure`).
    pub psc_time: f64,
    /// Corrosion steps taken.
    pub corrosion_steps: u64,
    /// DEM steps taken.
    pub dem_steps: u64,
    /// Every equilibrium reached: its cycles and the ratios at the end (the lost one
    /// of a failure is not listed).
    pub equilibria: Vec<(u64, Ratios)>,
}

/// Corrosion state of one bond, stresses frozen.
struct Active {
    bond: usize,
    /// γ = −dD̄/dt, m/s.
    gamma: f64,
}

impl World {
    fn active_bonds(&self, out: &mut Vec<Active>) {
        out.clear();
        let l = &self.bonds;
        for m in 0..l.len() {
            let br = &l.rec[m];
            if !br.intact {
                continue;
            }
            let Some(p) = self.bond_materials[l.material[m] as usize].psc else {
                continue;
            };
            let (sigma, _) = parallel_bond::stresses(&br.force, br.radius);
            if sigma >= p.sigma_a_pa {
                out.push(Active {
                    bond: m,
                    gamma: p.beta1_m_s * libm::exp(p.beta2 * sigma / br.sigma_c),
                });
            }
        }
    }

    /// Estimated time to failure of bond `m` corroding at `gamma` with its forces held
    /// (psc.fis): the largest radius factor β at which Formula (1) reaches a strength,
    /// found by bisection (1e-10 relative), floored at the implosion radius.
    fn bond_failure_time(&self, m: usize, gamma: f64) -> f64 {
        let l = &self.bonds;
        let br = &l.rec[m];
        let (r, f) = (br.radius, br.force);
        let beta_min = (0.01 * l.ball_radius[m] / r).min(1.0);
        let (sc, c, tp) = (br.sigma_c, br.cohesion, br.tan_phi);
        let excess = |beta: f64| -> f64 {
            let rb = beta * r;
            let (s, t) = parallel_bond::stresses(&f, rb);
            let mean = (-f.fn_ / parallel_bond::area(rb)).min(sc);
            (s - sc).max(t - (c - mean * tp))
        };
        let mut beta_fail = beta_min;
        if excess(1.0) < 0.0 && excess(beta_min) >= 0.0 {
            let (mut lo, mut hi) = (beta_min, 1.0);
            while hi - lo > 1e-10 {
                let mid = 0.5 * (lo + hi);
                if excess(mid) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            beta_fail = lo;
        }
        2.0 * r * (1.0 - beta_fail) / gamma
    }

    /// The PSC step the accuracy control allows (see [`StepControl::Accuracy`]).
    fn accuracy_step(&self, active: &[Active], bound: f64) -> f64 {
        let l = &self.bonds;
        let mut dt = f64::INFINITY;
        for a in active {
            let m = a.bond;
            let (r, f, sigma_c) = (l.rec[m].radius, l.rec[m].force, l.rec[m].sigma_c);
            let p = self.bond_materials[l.material[m] as usize].psc.unwrap();
            let pi = std::f64::consts::PI;
            // dσ̄/dR̄ with forces held: σ̄ = −F̄n/(πR̄²) + 4|M̄b|/(πR̄³).
            let dsdr = 2.0 * f.fn_ / (pi * r * r * r) - 12.0 * f.mb.length() / (pi * r.powi(4));
            let dsdt = dsdr * (-0.5 * a.gamma);
            if p.beta2 > 0.0 && dsdt > 0.0 {
                dt = dt.min(bound * sigma_c / (p.beta2 * dsdt));
            }
            dt = dt.min(bound * 2.0 * r / a.gamma);
            dt = dt.min(self.bond_failure_time(m, a.gamma) * (1.0 + 1e-9));
        }
        dt
    }

    /// Apply a corrosion increment of `dt` PSC seconds to the `active` bonds.
    fn corrode(&mut self, active: &[Active], dt: f64) {
        let mut removed = 0.0;
        let mut released = 0.0;
        for a in active {
            let m = a.bond;
            let l = &mut self.bonds;
            let (i, j) = (l.a[m] as usize, l.b[m] as usize);
            let floor = 0.01 * l.ball_radius[m];
            let br = &mut l.rec[m];
            let r = br.radius;
            let beta = (r - 0.5 * a.gamma * dt) / r;
            let e0 = parallel_bond::strain_energy(&br.force, br.kn, br.ks, r);
            if beta * r < floor {
                released += e0;
                br.intact = false;
                br.force = Default::default();
                let n = br.normal;
                let b = &self.balls;
                let xc = b.pos[i]
                    + n * (b.radius[i]
                        - 0.5 * (b.radius[i] + b.radius[j] - (b.pos[j] - b.pos[i]).length()));
                self.cracks.push(Crack {
                    step: self.step,
                    time: self.time,
                    psc_time: self.psc_time + dt,
                    id_a: b.id[i],
                    id_b: b.id[j],
                    mode: FailureMode::Tension,
                    position: xc,
                    normal: n,
                    bond_radius: beta.max(0.0) * r,
                    energy: e0,
                });
                self.neighbor.dirty = true;
                continue;
            }
            let (b2, b4) = (beta * beta, beta * beta * beta * beta);
            let f = &mut br.force;
            f.fn_ *= b2;
            f.fs *= b2;
            f.mt *= b4;
            f.mb *= b4;
            br.radius = beta * r;
            removed += e0 - parallel_bond::strain_energy(&br.force, br.kn, br.ks, beta * r);
        }
        self.ledger.corrosion_release += removed;
        self.ledger.bond_break_release += released;
        self.psc_time += dt;
    }
}

/// Run the PSC outer loop on `world` (see the module doc). `observer` is called after
/// every equilibrium (including the first), with the world in equilibrium.
pub fn run_psc(
    world: &mut World,
    settings: &PscSettings,
    mut observer: impl FnMut(&World),
) -> Result<PscOutcome> {
    run_psc_until(world, settings, |w| {
        observer(w);
        false
    })
}

/// [`run_psc`] with an observer that may end the run: it is called at every
/// equilibrium (and at the last, failed one) and returns `true` to stop with
/// [`PscEnd::Stopped`] (a caller's own failure criterion, e.g. a strain limit).
pub fn run_psc_until(
    world: &mut World,
    settings: &PscSettings,
    mut observer: impl FnMut(&World) -> bool,
) -> Result<PscOutcome> {
    run_psc_from(world, settings, None, |w, _, _| observer(w))
}

/// The PSC outer loop's own state between two equilibria: with the world, what a
/// resumed loop needs to continue bit for bit ([`run_psc_from`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PscState {
    /// Corrosion steps taken in this loop.
    pub steps: u64,
    /// The psc.fis step Δt in force, s.
    pub dt_fis: f64,
    /// Corrosion steps since the last break (psc.fis's counter).
    pub n_c: u32,
    /// Cracks the step control has seen.
    pub cracks_seen: usize,
    /// DEM step at the loop's start.
    pub dem_start: u64,
    /// Every equilibrium reached so far: cycles and ratios.
    pub equilibria: Vec<(u64, Ratios)>,
    /// The world's implicit-solve counts when this state was seen (restored on resume).
    #[serde(default, skip_serializing_if = "ImplicitCounts::is_zero")]
    pub implicit: ImplicitCounts,
}

/// [`run_psc_until`], optionally resumed, with the loop state shown to the observer.
///
/// `observer(world, reached, state)` is called at every equilibrium (`reached`) and at
/// the last, failed one; `state` is the loop's state at that point. Saving the world
/// and a `state` seen with `reached` and a `false` return, and passing them back here
/// as `resume`, continues the loop from just after that call: the corrosion step that
/// follows, bit for bit the same as the loop that was not interrupted (the resumed
/// loop does not call the observer for the equilibrium it resumes from).
pub fn run_psc_from(
    world: &mut World,
    settings: &PscSettings,
    resume: Option<PscState>,
    mut observer: impl FnMut(&World, bool, &PscState) -> bool,
) -> Result<PscOutcome> {
    if !world.initialized {
        world.prepare()?;
    }
    // A resumed loop keeps the scaling in force when it was saved: the scaling depends
    // on the stiffnesses at the loop's start, which breaks have changed since.
    if settings.density_scaling && resume.is_none() {
        world.apply_density_scaling()?;
    }
    let mut active = Vec::new();
    let mut skip_equilibrium = resume.is_some();
    if let Some(r) = &resume {
        world.implicit_counts = r.implicit;
    }
    let mut s = resume.unwrap_or_else(|| PscState {
        steps: 0,
        dt_fis: 0.0,
        n_c: 0,
        cracks_seen: world.cracks.len(),
        dem_start: world.step,
        equilibria: Vec::new(),
        implicit: world.implicit_counts,
    });
    let test = settings.equilibrium_test();
    let outcome = |world: &World, end, s: &mut PscState| PscOutcome {
        end,
        psc_time: world.psc_time,
        corrosion_steps: s.steps,
        dem_steps: world.step - s.dem_start,
        equilibria: std::mem::take(&mut s.equilibria),
    };
    loop {
        if !skip_equilibrium {
            let cracked = world.cracks.len() != s.cracks_seen;
            let eq = equilibrate(world, settings.equilibrium, &test, cracked)?;
            let ok = eq.reached;
            if ok {
                s.equilibria.push((eq.cycles, eq.ratios));
            }
            s.implicit = world.implicit_counts;
            let stop = observer(world, ok, &s);
            if !ok {
                return Ok(outcome(world, PscEnd::Failure, &mut s));
            }
            if stop {
                return Ok(outcome(world, PscEnd::Stopped, &mut s));
            }
        }
        skip_equilibrium = false;
        if world.psc_time >= settings.time_limit {
            return Ok(outcome(world, PscEnd::TimeLimit, &mut s));
        }
        if s.steps >= settings.max_psc_steps {
            return Ok(outcome(world, PscEnd::StepLimit, &mut s));
        }
        world.active_bonds(&mut active);
        if active.is_empty() {
            return Ok(outcome(world, PscEnd::StaticFatigueLimit, &mut s));
        }
        let dt = next_psc_step(world, settings, &active, &mut s)?;
        world.corrode(&active, dt);
        s.steps += 1;
    }
}

/// One equilibrium of the loop by `method`; `cracked`: a bond broke since the last one.
fn equilibrate(
    world: &mut World,
    method: Equilibrium,
    test: &EquilibriumTest,
    cracked: bool,
) -> Result<Equilibration> {
    let Equilibrium::Implicit(set) = method else {
        return world.equilibrate_by(test);
    };
    let start = world.step;
    let mut cycle_first = cracked;
    // A cascade of breaks alternates the two; each round's cycling has the test's cap.
    for _ in 0..64 {
        if cycle_first {
            let eq = world.equilibrate_by(test)?;
            if !eq.reached {
                return Ok(Equilibration {
                    cycles: world.step - start,
                    ..eq
                });
            }
        }
        let solve = world.solve_static(&set)?;
        world.implicit_counts.add(&solve);
        match solve.fallback {
            None => {
                return Ok(Equilibration {
                    reached: true,
                    cycles: world.step - start,
                    ratios: world.equilibrium_ratios(),
                });
            }
            Some(Fallback::Crack) => cycle_first = true,
            Some(_) => break,
        }
    }
    let eq = world.equilibrate_by(test)?;
    Ok(Equilibration {
        cycles: world.step - start,
        ..eq
    })
}

/// The next corrosion step of the loop in state `s` over the `active` bonds: by the
/// settings' step control, cut at the time limit; the error if it is not a finite
/// positive step.
fn next_psc_step(
    world: &World,
    settings: &PscSettings,
    active: &[Active],
    s: &mut PscState,
) -> Result<f64> {
    if world.cracks.len() != s.cracks_seen {
        s.n_c = 0;
        s.cracks_seen = world.cracks.len();
    }
    let mut dt = match settings.control {
        StepControl::PscFis { divisor, growth } => {
            if s.n_c == 0 {
                let t_first = active
                    .iter()
                    .map(|a| world.bond_failure_time(a.bond, a.gamma))
                    .fold(f64::INFINITY, f64::min);
                s.dt_fis = t_first / divisor.max(1) as f64;
            } else if s.n_c % divisor.max(1) == 0 {
                s.dt_fis *= growth;
            }
            s.n_c += 1;
            s.dt_fis
        }
        StepControl::Accuracy { bound } => world.accuracy_step(active, bound),
    };
    dt = dt.min(settings.time_limit - world.psc_time);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Instability {
            step: world.step,
            time: world.time,
            what: format!("PSC step control produced a step of {dt:e} s"),
        });
    }
    Ok(dt)
}

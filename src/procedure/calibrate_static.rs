//! Static calibration (`backfill-creep calibrate-static`, issue 31): the micro-parameters
//! of one material (the cement-tailings matrix or the rock) that give a target UCS and
//! Young's modulus, and optionally Poisson's ratio, in the crate's own UCS test of a
//! homogeneous specimen of that material ([`crate::procedure::ucs`]), as the paper
//! matched its micro-parameters to the laboratory ("under static compression ... and the
//! value in laboratory tests", §2.2).
//!
//! # Unknowns
//! Three scale factors on a base material (Table 1's, or a material file's), so that
//! the calibrated set keeps the base's ratios (the choice among the many sets that give
//! one UCS and E: the one nearest the base's proportions):
//! - `s_E` multiplies every stiffness: the ball modulus (or the direct stiffnesses) and
//!   the bond modulus Ē;
//! - `s_σ` multiplies every strength: the bonds' σ̄_c and c̄ with their standard
//!   deviations, and the PSC activation stress σ_a (so that σ_a/σ̄_c stays the base's);
//! - `s_κ` (only when Poisson's ratio is a target) multiplies both stiffness ratios
//!   kn/ks (the particles' and the bonds').
//!
//! # Scalings (why the iteration is short)
//! In the quasi-static limit the bonded assembly is a network of linear springs with
//! Coulomb slip and strength limits. Multiplying every stiffness by `s_E` leaves the
//! forces at a given stress unchanged and divides the strains by `s_E`, so
//! `E ∝ s_E` and the UCS does not depend on `s_E`; multiplying every strength by `s_σ`
//! multiplies the stress at which each bond fails, so `UCS ∝ s_σ`, and E (measured
//! between 10 and 50 % of the peak) does not depend on it while bonds do not break
//! before half the peak. Both hold exactly only where the packing (genesis, at a low
//! isotropic stress whose overlaps depend on the stiffness) and the loading rate's
//! inertia do not matter; `tests/calibrate03_static.rs` measures how well they hold on
//! the crate's own runs. Poisson's ratio depends on kn/ks (and E with it), for which no
//! exact scaling exists; the random-packing estimate of Liao et al. (1997),
//! `ν = (κ − 1)/(4κ + 1)` and `E ∝ (2κ + 3)/(4κ + 1)` at fixed kn, gives only the first
//! guess of its derivatives.
//!
//! # Iteration (Broyden's method in logarithms)
//! Responses `y = (ln E, ln UCS, ν)` (seed means), unknowns `x = (ln s_E, ln s_σ, ln s_κ)`.
//! The first Jacobian is the scalings' (identity in the first two) with the Liao column
//! for `s_κ`; each step solves `J Δx = y* − y` (faer's LU), limits every component to
//! `ln 4`, keeps the unknowns within their ranges, and updates `J` by Broyden's rank-one
//! rule from the step taken. It stops when E and the UCS are within `tolerance`
//! (relative) and ν within `poisson_tolerance` (absolute) of the targets, or after
//! `max_iterations` evaluations. Every evaluation runs the same seeds on the same
//! packings (common random numbers): each seed's specimen is packed with the base
//! material and only then given the trial's ([`genesis::build_on_packing_of`]), because
//! a packing run is chaotic in the particle stiffness, and with a fresh packing per
//! trial the seed means jump by their seed scatter from one iterate to the next (on
//! 180-ball specimens, E by about 4 % for a 3.5 % change of `s_E`, which stalled the
//! iteration). So the seed means are smooth functions of the unknowns and the iteration
//! deterministic. The seed scatter at the solution is reported beside them, and a
//! held-out seed (one not used by the iteration), built with the calibrated material
//! from its own packing as every later specimen is, measures the calibrated set's
//! prediction error on a new specimen.
//!
//! # Reach
//! `s_E` and `s_σ` are kept within `[1e-3, 1e3]` of the base, kn/ks within
//! `[KRATIO_MIN, KRATIO_MAX]`. A target the iteration cannot reach inside them ends it
//! with `converged = false` and a note naming the target; the command then fails
//! naming the option.

use crate::dem::world::material::Stiffness;
use crate::error::{Error, Result};
use crate::procedure::calibrate::check_seeds_and_jobs;
use crate::procedure::parallel::map;
use crate::procedure::ucs::run_ucs;
use crate::results::static_calibration::{Iterate, StaticCalibration, StaticTargets, StaticTrial};
use crate::results::ucs::UcsSettings;
use crate::specimen::genesis;
use crate::specimen::material_file::MaterialFile;
use crate::specimen::spec::{HomogeneousMaterial, SpecimenSpec};
use crate::stats::{mean, sd};
use crate::validate::Range;
use faer::Mat;
use faer::linalg::solvers::Solve;
use std::time::Instant;

/// Smallest kn/ks the iteration may set (either material's).
pub const KRATIO_MIN: f64 = 0.25;
/// Largest kn/ks the iteration may set.
pub const KRATIO_MAX: f64 = 10.0;
/// Range of `s_E` and `s_σ` about the base.
const SCALE_RANGE: (f64, f64) = (1e-3, 1e3);
/// The largest step of any unknown per iteration, in its logarithm.
const MAX_STEP: f64 = 1.386_294_361_119_890_6; // ln 4

/// What to calibrate.
#[derive(Clone, Debug)]
pub struct StaticCalibrationSettings {
    /// The material's slot.
    pub role: HomogeneousMaterial,
    /// The description the homogeneous specimens are made from (geometry, resolution,
    /// genesis controls, and the base material in the slot of `role`).
    pub base: SpecimenSpec,
    /// The UCS test.
    pub ucs: UcsSettings,
    /// The targets.
    pub targets: StaticTargets,
    /// Seeds of the iteration.
    pub seeds: Vec<u64>,
    /// The held-out seed (none: no held-out test).
    pub held_out_seed: Option<u64>,
    /// Relative tolerance on E and UCS.
    pub tolerance: f64,
    /// Absolute tolerance on Poisson's ratio.
    pub poisson_tolerance: f64,
    /// Evaluations (iterations) at most.
    pub max_iterations: u32,
    /// Parallel trials.
    pub jobs: usize,
}

impl StaticCalibrationSettings {
    /// Check every field, naming it as the command line does: `--ucs` and `--modulus`
    /// `> 0` and finite (at most 1e10 and 1e12 Pa), `--poisson` in `[0, 0.5)`,
    /// `--tolerance` in `(0, 0.5)`, `--poisson-tolerance` in `(0, 0.1]`, the seeds and
    /// jobs as every calibration's, `--max-iterations` 1 to 50, the held-out
    /// seed not among the seeds; the description as every specimen's.
    pub fn check(&self, origin: &str) -> Result<()> {
        self.base.validate(origin)?;
        self.ucs.validate(origin)?;
        let bad = |name: &str, v: String, range: &str| {
            Err(Error::argument(
                name,
                format!("{v} is out of range; accepted: {range}"),
            ))
        };
        let t = &self.targets;
        if !Range::open_closed(0.0, 1e10).contains(t.ucs_pa) {
            return bad("--ucs", t.ucs_pa.to_string(), "(0, 1e10] Pa");
        }
        if !Range::open_closed(0.0, 1e12).contains(t.youngs_modulus_pa) {
            return bad("--modulus", t.youngs_modulus_pa.to_string(), "(0, 1e12] Pa");
        }
        if let Some(nu) = t.poisson_ratio
            && !Range::closed_open(0.0, 0.5).contains(nu)
        {
            return bad("--poisson", nu.to_string(), "[0, 0.5)");
        }
        if !Range::open(0.0, 0.5).contains(self.tolerance) {
            return bad("--tolerance", self.tolerance.to_string(), "(0, 0.5)");
        }
        if !Range::open_closed(0.0, 0.1).contains(self.poisson_tolerance) {
            return bad(
                "--poisson-tolerance",
                self.poisson_tolerance.to_string(),
                "(0, 0.1]",
            );
        }
        check_seeds_and_jobs(&self.seeds, self.jobs)?;
        if !(1..=50).contains(&self.max_iterations) {
            return bad(
                "--max-iterations",
                self.max_iterations.to_string(),
                "1 to 50",
            );
        }
        if let Some(h) = self.held_out_seed
            && self.seeds.contains(&h)
        {
            return Err(Error::argument(
                "--held-out-seed",
                format!("{h} is one of the calibration seeds; accepted: a seed not among them"),
            ));
        }
        Ok(())
    }
}

/// The base material scaled by `x = (ln s_E, ln s_σ, ln s_κ)` (module doc).
pub fn scaled_material(base: &MaterialFile, x: [f64; 3]) -> MaterialFile {
    let (se, ss, sk) = (x[0].exp(), x[1].exp(), x[2].exp());
    let mut m = base.clone();
    m.particles.stiffness = match m.particles.stiffness {
        Stiffness::BallModulus { emod_pa, kratio } => Stiffness::BallModulus {
            emod_pa: emod_pa * se,
            kratio: kratio * sk,
        },
        Stiffness::EffectiveModulus { emod_pa, kratio } => Stiffness::EffectiveModulus {
            emod_pa: emod_pa * se,
            kratio: kratio * sk,
        },
        Stiffness::Direct { kn_n_m, ks_n_m } => Stiffness::Direct {
            kn_n_m: kn_n_m * se,
            ks_n_m: ks_n_m * se / sk,
        },
    };
    let b = &mut m.bond;
    b.emod *= se;
    b.kratio *= sk;
    b.tensile_strength *= ss;
    b.tensile_strength_sd *= ss;
    b.cohesion *= ss;
    b.cohesion_sd *= ss;
    if let Some(p) = b.psc.as_mut() {
        p.sigma_a_pa *= ss;
    }
    m
}

/// The particles' kn/ks of a material (none for a direct stiffness without shear).
fn particle_kratio(m: &MaterialFile) -> Option<f64> {
    match m.particles.stiffness {
        Stiffness::BallModulus { kratio, .. } | Stiffness::EffectiveModulus { kratio, .. } => {
            Some(kratio)
        }
        Stiffness::Direct { kn_n_m, ks_n_m } => (ks_n_m > 0.0).then(|| kn_n_m / ks_n_m),
    }
}

/// The range of `ln s_κ` that keeps both kn/ks ratios in `[KRATIO_MIN, KRATIO_MAX]`.
fn kratio_range(base: &MaterialFile) -> (f64, f64) {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    for k in [particle_kratio(base), Some(base.bond.kratio)]
        .into_iter()
        .flatten()
        .filter(|k| *k > 0.0)
    {
        lo = lo.max((KRATIO_MIN / k).ln());
        hi = hi.min((KRATIO_MAX / k).ln());
    }
    (lo.min(0.0), hi.max(0.0))
}

/// One UCS test: the homogeneous specimen of `material` with `seed`.
fn trial(
    set: &StaticCalibrationSettings,
    material: &MaterialFile,
    x: [f64; 3],
    seed: u64,
    role: &str,
    iteration: u32,
) -> Result<StaticTrial> {
    let t0 = Instant::now();
    let homogeneous = |m: &MaterialFile| {
        let mut spec = set.base.clone();
        m.apply(&mut spec);
        let mut spec = spec.into_homogeneous(set.role);
        spec.seed = seed;
        spec
    };
    let spec = homogeneous(material);
    // The iterates of a seed share the base material's packing (module doc); the
    // held-out specimen is built as a user's would be, packed with its own material.
    let s = if role == "held-out" {
        genesis::build(&spec)?
    } else {
        genesis::build_on_packing_of(
            &spec,
            &homogeneous(&MaterialFile::from_spec(&set.base, set.role)),
        )?
    };
    let r = run_ucs(&s, &set.ucs)?;
    Ok(StaticTrial {
        role: role.into(),
        iteration,
        seed,
        scale_modulus: x[0].exp(),
        scale_strength: x[1].exp(),
        scale_kratio: x[2].exp(),
        ucs_pa: r.peak_stress_pa,
        youngs_modulus_pa: r.youngs_modulus_pa,
        poisson_ratio: r.poisson_ratio,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// Run the calibration (module doc). The trials of one evaluation run in parallel
/// over `jobs` threads; each is single-threaded and deterministic.
pub fn calibrate_static(
    set: &StaticCalibrationSettings,
    origin: &str,
) -> Result<StaticCalibration> {
    set.check(origin)?;
    let t0 = Instant::now();
    let base = MaterialFile::from_spec(&set.base, set.role);
    let with_nu = set.targets.poisson_ratio.is_some();
    let dim = if with_nu { 3 } else { 2 };
    let target = [
        set.targets.youngs_modulus_pa.ln(),
        set.targets.ucs_pa.ln(),
        set.targets.poisson_ratio.unwrap_or(0.0),
    ];
    // The first Jacobian: the scalings, and Liao et al.'s κ column at the base κ.
    let k0 = particle_kratio(&base).unwrap_or(base.bond.kratio).max(1e-6);
    let mut jac = Mat::<f64>::identity(dim, dim);
    if with_nu {
        jac[(0, 2)] = k0 * (2.0 / (2.0 * k0 + 3.0) - 4.0 / (4.0 * k0 + 1.0));
        jac[(2, 2)] = 5.0 * k0 / (4.0 * k0 + 1.0).powi(2);
    }
    let (klo, khi) = kratio_range(&base);
    let (slo, shi) = (SCALE_RANGE.0.ln(), SCALE_RANGE.1.ln());
    let mut x = [0.0f64; 3];
    let mut trials = Vec::new();
    let mut iterates: Vec<Iterate> = Vec::new();
    let mut prev: Option<([f64; 3], [f64; 3])> = None;
    let mut converged = false;
    let mut note = None;
    let mut unreached: Option<&'static str> = None;
    for it in 0..set.max_iterations {
        let m = scaled_material(&base, x);
        let runs = map(&set.seeds, set.jobs, |&seed| {
            trial(set, &m, x, seed, "iterate", it)
        });
        let runs: Vec<StaticTrial> = runs.into_iter().collect::<Result<_>>()?;
        let col = |f: fn(&StaticTrial) -> f64| runs.iter().map(f).collect::<Vec<f64>>();
        let (e, u, nu) = (
            col(|t| t.youngs_modulus_pa),
            col(|t| t.ucs_pa),
            col(|t| t.poisson_ratio),
        );
        let y = [mean(&e).ln(), mean(&u).ln(), mean(&nu)];
        let rel_e = mean(&e) / set.targets.youngs_modulus_pa - 1.0;
        let rel_u = mean(&u) / set.targets.ucs_pa - 1.0;
        let d_nu = set.targets.poisson_ratio.map(|t| mean(&nu) - t);
        iterates.push(Iterate {
            iteration: it,
            scale_modulus: x[0].exp(),
            scale_strength: x[1].exp(),
            scale_kratio: x[2].exp(),
            ucs_mean_pa: mean(&u),
            ucs_sd_pa: sd(&u),
            youngs_modulus_mean_pa: mean(&e),
            youngs_modulus_sd_pa: sd(&e),
            poisson_mean: mean(&nu),
            poisson_sd: sd(&nu),
            ucs_error: rel_u,
            modulus_error: rel_e,
            poisson_error: d_nu,
        });
        trials.extend(runs);
        eprintln!(
            "[{:7.1} s] calibrate-static: iteration {it}: s_E {:.4} s_σ {:.4} s_κ {:.4}: \
             UCS {:.4} MPa ({:+.2} %), E {:.4} GPa ({:+.2} %), ν {:.3}",
            t0.elapsed().as_secs_f64(),
            x[0].exp(),
            x[1].exp(),
            x[2].exp(),
            mean(&u) / 1e6,
            100.0 * rel_u,
            mean(&e) / 1e9,
            100.0 * rel_e,
            mean(&nu)
        );
        if rel_e.abs() <= set.tolerance
            && rel_u.abs() <= set.tolerance
            && d_nu.is_none_or(|d| d.abs() <= set.poisson_tolerance)
        {
            converged = true;
            break;
        }
        if let Some((px, py)) = prev {
            // Broyden's rank-one update from the step taken.
            let dx: Vec<f64> = (0..dim).map(|i| x[i] - px[i]).collect();
            let dy: Vec<f64> = (0..dim).map(|i| y[i] - py[i]).collect();
            let dd: f64 = dx.iter().map(|v| v * v).sum();
            if dd > 0.0 {
                for i in 0..dim {
                    let jdx: f64 = (0..dim).map(|j| jac[(i, j)] * dx[j]).sum();
                    for j in 0..dim {
                        jac[(i, j)] += (dy[i] - jdx) * dx[j] / dd;
                    }
                }
            }
        }
        let r = Mat::<f64>::from_fn(dim, 1, |i, _| target[i] - y[i]);
        let step = jac.partial_piv_lu().solve(&r);
        let mut nx = x;
        for i in 0..dim {
            let s = step[(i, 0)];
            let s = if s.is_finite() {
                s.clamp(-MAX_STEP, MAX_STEP)
            } else {
                0.0
            };
            nx[i] = x[i] + s;
        }
        nx[0] = nx[0].clamp(slo, shi);
        nx[1] = nx[1].clamp(slo, shi);
        if with_nu {
            nx[2] = nx[2].clamp(klo, khi);
            if nx[2] == x[2] && (x[2] == klo || x[2] == khi) {
                let d = d_nu.unwrap_or(0.0);
                unreached = Some("--poisson");
                note = Some(format!(
                    "--poisson {} is out of reach: kn/ks at its bound ({} to {}) gives a \
                     Poisson's ratio of {:.3}",
                    set.targets.poisson_ratio.unwrap_or(0.0),
                    KRATIO_MIN,
                    KRATIO_MAX,
                    set.targets.poisson_ratio.unwrap_or(0.0) + d
                ));
                break;
            }
        }
        if (nx[0] == x[0] && (x[0] == slo || x[0] == shi))
            || (nx[1] == x[1] && (x[1] == slo || x[1] == shi))
        {
            let e_stuck = nx[0] == x[0] && (x[0] == slo || x[0] == shi);
            unreached = Some(if e_stuck { "--modulus" } else { "--ucs" });
            note = Some(format!(
                "the targets are out of reach: a scale factor is at its bound ({} to {} of \
                 the base material)",
                SCALE_RANGE.0, SCALE_RANGE.1
            ));
            break;
        }
        prev = Some((x, y));
        x = nx;
    }
    if !converged && note.is_none() {
        note = Some(format!(
            "not converged in {} iterations (tolerances {} relative, {} in Poisson's ratio)",
            set.max_iterations, set.tolerance, set.poisson_tolerance
        ));
    }
    // The solution: the last evaluated set.
    let last = iterates.last().expect("at least one iteration");
    let xs = [
        last.scale_modulus.ln(),
        last.scale_strength.ln(),
        last.scale_kratio.ln(),
    ];
    let mut material = scaled_material(&base, xs);
    material.note = Some(format!(
        "calibrate-static: UCS {:.4e} Pa, E {:.4e} Pa{} over seeds {:?}; {}",
        set.targets.ucs_pa,
        set.targets.youngs_modulus_pa,
        set.targets
            .poisson_ratio
            .map_or(String::new(), |n| format!(", Poisson {n}")),
        set.seeds,
        if converged {
            "converged"
        } else {
            "NOT converged"
        }
    ));
    let held_out = match set.held_out_seed {
        Some(seed) => {
            let t = trial(set, &material, xs, seed, "held-out", last.iteration)?;
            trials.push(t.clone());
            Some(t)
        }
        None => None,
    };
    Ok(StaticCalibration {
        version: env!("CARGO_PKG_VERSION").into(),
        role: set.role.to_string(),
        resolution: format!("{:?}", set.base.resolution).to_lowercase(),
        targets: set.targets,
        seeds: set.seeds.clone(),
        tolerance: set.tolerance,
        poisson_tolerance: set.poisson_tolerance,
        converged,
        unreached: unreached.map(String::from),
        note,
        base_material: base,
        material,
        iterates,
        held_out_ucs_error: held_out
            .as_ref()
            .map(|t| t.ucs_pa / set.targets.ucs_pa - 1.0),
        held_out_modulus_error: held_out
            .as_ref()
            .map(|t| t.youngs_modulus_pa / set.targets.youngs_modulus_pa - 1.0),
        trials,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// A pressure: a number in Pa, or with a unit `Pa`, `kPa`, `MPa` or `GPa` (a space
/// between is allowed), finite.
pub fn parse_pressure(text: &str) -> std::result::Result<f64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let factor = match unit.trim() {
        "" | "Pa" => 1.0,
        "kPa" => 1e3,
        "MPa" => 1e6,
        "GPa" => 1e9,
        u => return Err(format!("unknown unit `{u}`; accepted: Pa, kPa, MPa, GPa")),
    };
    let v: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a pressure; accepted: e.g. 3.5MPa, 1.2 GPa, 2e6"))?;
    if !v.is_finite() {
        return Err(format!("`{text}` is not finite"));
    }
    Ok(v * factor)
}

//! Implicit quasi-static equilibrium: the static state of the bonded assembly under its
//! loads, found by Newton iterations on the tangent stiffness instead of by cycling
//! (issue 28). The explicit cycle ([`crate::dem::solver`]) stays the reference and the
//! fallback.
//!
//! # Unknowns
//! Six per body: the translation `u` and the small rotation `θ` of every free ball (not a
//! clump pebble; fixed components pinned), of every rigid clump (about its centroid; a
//! pebble at lever `ρ` moves by `u + θ × ρ`), and one for each servo-driven wall: its
//! displacement `z` along its normal `n_w`, under its constant target force `F*`.
//!
//! # Stiffness (the tangent of the force laws in their current state)
//! At a contact point `x_c` between bodies A and B (levers `r_A`, `r_B` from their
//! reference points), the relative displacement of B against A is
//! `δ = (u_B + θ_B × r_B) − (u_A + θ_A × r_A)`; a servo wall end contributes `−z n_w`. The
//! force on B changes by `ΔF = −C δ` with
//!
//! ```text
//! C = k_n n nᵀ + k_s (I − n nᵀ),
//! k_n = k_n,lin [active] + k̄_n Ā [bonded],   k_s = k_s,lin [active, sticking] + k̄_s Ā [bonded]
//! (+ k_s,lin (I − n nᵀ − t tᵀ) for a sliding contact)
//! ```
//!
//! (linear contact [`crate::laws::linear`]: a sliding contact keeps its normal stiffness
//! and, in the contact plane, its shear stiffness across the slip direction `t` only,
//! `k_s (I − n nᵀ − t tᵀ)` (the tangent of Coulomb sliding at the cone, where the force's
//! size is held at `μ F_n` and only its direction turns), scaled within a solve by the
//! return mapping's `μF_n/|T|` (`T` the elastic trial, step 3: the radial return's
//! consistent tangent, Simo & Hughes 1998 §2.2; the non-symmetric coupling `μ k_n t nᵀ`
//! of the normal displacement into the friction force is left out of the Cholesky
//! factor and left to the iteration); its friction force enters through the residual;
//! an open contact carries nothing;
//! parallel bond [`crate::laws::parallel_bond`] at its current radius R̄). The bond's
//! moment on B changes by `ΔM = −D (θ_B − θ_A)` with `D = k̄_s J̄ n nᵀ + k̄_n Ī (I − n nᵀ)`
//! (twist and bending). With `δ = G q` the element stiffness is `Gᵀ C G` plus the `D`
//! blocks; the sum over elements is symmetric positive semi-definite. The geometric
//! stiffness of the carried forces (rotation of the normals) is left out: it is
//! `O(F/L)` against `O(k)`, a relative `O(δ/L)` ≈ 1e-5, and the iteration below
//! removes its effect on the state, because the residual is always the force laws' own.
//!
//! # Iteration (modified Newton)
//! 1. The residual `R` is the unbalanced generalised force of the current state (its
//!    forces recomputed first, with no increment, so that a change made since the last
//!    force step, such as a corrosion increment, is seen): per
//!    body, the contact and bond forces and moments, weight and applied loads; per servo
//!    wall, `F* − (compression of the balls on it)`.
//! 2. `K Δq = R` is solved with faer's sparse Cholesky (AMD ordering; the symbolic
//!    analysis is kept while the pattern of body pairs is unchanged). Unbonded frictional
//!    balls have stiffness-free modes (a column of balls can roll without moving a
//!    contact point), so `K` is only semi-definite: each diagonal entry is raised by the
//!    relative 1e-9 before factoring. A mode without stiffness then takes the increment
//!    its residual asks for over 1e-9 of its diagonal, which is zero when it carries no
//!    load and far above the increment bound below when it does; every other mode
//!    converges at the rate 1e-9 per iteration. A degree of freedom
//!    with no stiffness at all (a ball's spin about the line of its only contacts) is
//!    pinned when it carries no load. The factor is kept from one solve to the next
//!    (a corrosion step changes the stiffness by a bond radius's shrinkage) and renewed
//!    only when three iterations in a row fail to bring the largest ratio 10 % below
//!    the best of the solve so far (sliding contacts that stick again, or a bond broken
//!    since, change the tangent; the accelerated iteration need not reduce the ratio at
//!    every step), at once when an iterate's largest ratio exceeds ten times the
//!    solve's best (the accelerated iteration diverging, as it does when many sliding
//!    contacts change state together: without this rule 874 of 1362 solves of a
//!    test-resolution creep run ran away to an increment above the bound below and fell
//!    back as singular, with it 102 of 1243), or when an increment from an older
//!    factor is too large (below; the solve is then repeated with a fresh one). The plain step `K₀⁻¹ R` of an older factor is accelerated by
//!    Anderson mixing over the solve's last eight iterates ([`anderson`]; for a linear
//!    map it is GMRES preconditioned by the factor), so a factor that is not the current
//!    tangent still converges at a Krylov rate. Measured on a test specimen's first 200
//!    corrosion steps (`examples/implicit_probe`, VALIDATION "Implicit quasi-static
//!    equilibrium"): a fresh factor at every solve and no acceleration took 30
//!    iterations per solve; the acceleration 11; keeping the factor as well cut the
//!    factorisations from one per solve to one in fifteen.
//!    Two alternatives were measured and rejected (session 27): keeping a sliding
//!    contact's full shear stiffness (2.5 times the iterations, half the solves
//!    unsettled) and giving it none (a third of the solves singular: with no shear
//!    stiffness a ball sliding at two contacts is a mechanism).
//! 3. The increment is applied *through the force laws*, as one step of the explicit
//!    cycle whose velocities are `Δq` and whose step is 1: positions, clump poses and the
//!    servo wall move, the neighbour lists are kept valid, and the contact and bond
//!    forces are updated incrementally by the same code as every cycle
//!    ([`World::cycle`]'s force step), except that the linear contacts' shear runs as a
//!    return mapping from the solve's start
//!    ([`crate::laws::linear::linear_force_return_map`]: the elastic trial is carried
//!    and projected on the Coulomb cone, so the shear force is a function of the total
//!    displacement since the start, as in a backward-Euler step of implicit plasticity,
//!    and an iterate that overshoots and comes back leaves no slip behind; the
//!    acceleration needs a map of the iterate alone), and that no bond is tested for
//!    failure at an iterate: an iterate is not a state the specimen passes through, and one that
//!    overshoots would break a bond the static state does not load to its strength. So
//!    the state it converges to is an equilibrium of the explicit solver's own laws;
//!    its bonds are then tested by a force step without increment, and a bond that
//!    fails there hands the state to the cycle (below).
//! 4. Converged when the unbalanced-force ratios of [`crate::dem::equilibrium`] (average
//!    and maximum), the moment ratio `Σ_b |M_b| / Σ_b A_b ℓ_b` (`ℓ_b` a ball's radius, a
//!    clump's radius of gyration) and each servo wall's `|F* − F| / F*` are all at most
//!    the tolerance ([`ImplicitSettings::tolerance`], 1e-9 by default: five orders below
//!    the explicit default 1e-4, and far above the round-off of the force sums, about
//!    1e-15), the maximum force ratio at 100 times the tolerance, as the explicit
//!    default holds its maximum ratio 100 times looser than its average (1e-2 against
//!    1e-4). The maximum ratio, one ball's unbalance against the mean, is the slowest
//!    to converge: held at the tolerance itself it took 12 iterations a solve where the
//!    others needed 8 (test specimen, `examples/implicit_probe`).
//!
//! # When it does not serve ([`Fallback`])
//! The caller cycles explicitly instead (and counts why), from the state the solve
//! started from (the iterates are undone; after a crack of the static state, from that
//! state): a bond of the static state
//! failed, or one failed in the corrosion step before (its dynamic redistribution is
//! left to the explicit cycle, PFC's way); the
//! contact states did not settle within the iteration cap; the factorisation failed or
//! gave an increment above a tenth of the smallest ball radius (a mechanism: a rattler
//! with a load, a free rotation); a degree of freedom has no stiffness but carries a
//! load; or a moving wall is not a servo, or a fixed component has a velocity (not a
//! static problem).
//!
//! # Energy
//! Before the first increment the explicit ledger's pending half-steps are closed (as
//! [`World::energy`] reports them) and the velocities set to zero, their kinetic energy
//! booked as damping dissipation (the implicit state is the limit of a fully damped
//! relaxation). Each increment's wall work is the trapezoid `½(F₀ + F₁)·Δx` (exact for
//! the linear laws), applied loads' work `L·Δq`; bond-break energies are booked by
//! the force laws as in every cycle, and a contact's slip by the return mapping as the
//! dissipation of the whole solve step ([`crate::laws::linear::return_map_dissipation`],
//! each iterate booking its change): the explicit law's trapezoid rule applied to one
//! step, exact for a contact that slides throughout and, for one that starts to slide
//! within the step, low by `½ (μF_n − |F₀|) × slip`, as the explicit law is per step.
//!
//! # Determinism
//! Bodies, elements and blocks are visited in index order and the blocks kept sorted;
//! the factor and solves are sequential. The cached symbolic analysis depends only on
//! the pattern. The factor carries over from solve to solve, so it is state: the creep
//! checkpoint saves the matrix it was made from ([`World::implicit_factor`]) and a
//! resumed run factors that matrix again ([`World::restore_implicit_factor`]), which
//! gives the same numbers bit for bit (`implicit02_specimen` resumes a loop through
//! JSON and compares it with the loop that was not interrupted; without the factor it
//! differs). A world read from any other file starts without a factor.

mod anderson;
mod assemble;
mod sparse;

use crate::dem::world::World;
use crate::dem::world::clump::{place_pebbles, rotation};
use crate::error::Result;
use assemble::{Blocks, BodyKind, Dofs, NONE, assemble, residual};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use sparse::Factor;
pub use sparse::FactorInputs;

/// The factor is renewed when an iteration reduces the largest ratio by less than this
/// (module doc, step 2).
const STALL: f64 = 0.9;

/// ... over this many iterations in a row (module doc, step 2): the accelerated
/// iteration need not reduce the largest ratio at every step.
const PATIENCE: u32 = 3;

/// An iterate whose largest ratio is this many times the solve's best so far is
/// diverging: the factor is renewed and the acceleration restarted at once.
const DIVERGE: f64 = 10.0;

/// The limit of each ratio (average force, maximum force, moment, servo walls) as a
/// multiple of the tolerance: the maximum ratio is held 100 times looser, as the
/// explicit default holds it (1e-2 against 1e-4; module doc, step 4).
const LIMIT_SCALE: [f64; 4] = [1.0, 100.0, 1.0, 1.0];

/// The relative raise of the stiffness's diagonal (module doc, step 2).
const SHIFT: f64 = 1e-9;

/// Settings of the implicit solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImplicitSettings {
    /// Limit of every ratio (module doc, step 4).
    pub tolerance: f64,
    /// Newton iterations before the contact states count as unsettled.
    pub max_iterations: u32,
}

impl Default for ImplicitSettings {
    fn default() -> Self {
        ImplicitSettings {
            tolerance: 1e-9,
            max_iterations: 100,
        }
    }
}

/// Why an implicit solve handed back to the explicit cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// A bond broke during the iteration.
    Crack,
    /// The contact states did not settle within the iteration cap.
    Unsettled,
    /// The factorisation failed, or the increment was too large (a mechanism).
    Singular,
    /// A loaded degree of freedom without stiffness, a moving non-servo wall or a fixed
    /// component with a velocity.
    NotCovered,
}

/// The counts of an implicit run (summed over its solves).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImplicitCounts {
    /// Solves attempted.
    pub solves: u64,
    /// Solves that converged.
    pub converged: u64,
    /// Newton iterations (increments applied).
    pub iterations: u64,
    /// Numeric factorisations.
    pub factorisations: u64,
    /// Symbolic analyses (pattern changes).
    pub analyses: u64,
    /// Fallbacks: a bond broke.
    pub fallback_crack: u64,
    /// Fallbacks: contact states unsettled.
    pub fallback_unsettled: u64,
    /// Fallbacks: singular.
    pub fallback_singular: u64,
    /// Fallbacks: not covered.
    pub fallback_not_covered: u64,
}

impl ImplicitCounts {
    /// Nothing counted yet?
    pub fn is_zero(&self) -> bool {
        *self == ImplicitCounts::default()
    }

    /// Count one solve's outcome.
    pub fn add(&mut self, s: &StaticSolve) {
        self.solves += 1;
        self.iterations += s.iterations as u64;
        self.factorisations += s.factorisations as u64;
        self.analyses += s.analyses as u64;
        match s.fallback {
            None => self.converged += 1,
            Some(Fallback::Crack) => self.fallback_crack += 1,
            Some(Fallback::Unsettled) => self.fallback_unsettled += 1,
            Some(Fallback::Singular) => self.fallback_singular += 1,
            Some(Fallback::NotCovered) => self.fallback_not_covered += 1,
        }
    }
}

/// The outcome of one implicit solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticSolve {
    /// `None`: converged; otherwise why the explicit cycle must take over.
    pub fallback: Option<Fallback>,
    /// Increments applied.
    pub iterations: u32,
    /// Numeric factorisations.
    pub factorisations: u32,
    /// Symbolic analyses.
    pub analyses: u32,
    /// The ratios at the end: (average force, maximum force, moment, servo walls).
    pub ratios: [f64; 4],
}

/// Buffers of the implicit solve, kept by the world between solves (not saved: the
/// numbers never depend on them).
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    dofs: Dofs,
    blocks: Blocks,
    factor: Factor,
    r: Vec<f64>,
    dq: Vec<f64>,
    scale: Vec<(f64, f64)>,
    /// Degrees of freedom pinned in the last factorisation.
    pinned: Vec<u8>,
    /// Clump loads of the last residual.
    clump_loads: Vec<crate::dem::world::clump::ClumpLoad>,
    /// Servo walls moved by the last increment: wall, its force before, its step.
    moved: Vec<(u32, DVec3, DVec3)>,
    /// The acceleration's history and its weights ([`anderson`]).
    acc: anderson::Anderson,
    weight: Vec<f64>,
    /// The state at the solve's start, restored when the solve hands over as
    /// unsettled or singular ([`Snapshot`]).
    start: Snapshot,
}

/// What the iterates change: the state a failed solve goes back to, so that the
/// explicit cycle continues from the last static state and not from an iterate
/// (an iterate is not a state the specimen passes through: module doc, step 3).
#[derive(Clone, Debug, Default)]
struct Snapshot {
    balls: crate::dem::world::ball::Balls,
    clumps: Vec<crate::dem::world::clump::Clump>,
    walls: Vec<crate::dem::world::wall::Wall>,
    contacts: crate::dem::contacts::ContactList,
    wall_contacts: crate::dem::contacts::ContactList,
    bonds: crate::dem::world::bond::BondList,
    neighbor: crate::dem::neighbor::Neighbor,
    ledger: crate::dem::energy::Ledger,
}

impl Snapshot {
    /// Take the world's state (into the buffers already held: no allocation once
    /// they have grown to the world's size).
    fn take(&mut self, w: &World) {
        self.balls.clone_from(&w.balls);
        self.clumps.clone_from(&w.clumps);
        self.walls.clone_from(&w.walls);
        self.contacts.clone_from(&w.contacts);
        self.wall_contacts.clone_from(&w.wall_contacts);
        self.bonds.clone_from(&w.bonds);
        self.neighbor.clone_from(&w.neighbor);
        self.ledger.clone_from(&w.ledger);
    }

    /// Put the state back.
    fn restore(&self, w: &mut World) {
        w.balls.clone_from(&self.balls);
        w.clumps.clone_from(&self.clumps);
        w.walls.clone_from(&self.walls);
        w.contacts.clone_from(&self.contacts);
        w.wall_contacts.clone_from(&self.wall_contacts);
        w.bonds.clone_from(&self.bonds);
        w.neighbor.clone_from(&self.neighbor);
        w.ledger.clone_from(&self.ledger);
    }
}

impl World {
    /// Find the static state of the current world by the implicit solve (module doc).
    /// On a fallback the world is left, velocities zero and forces consistent with
    /// positions, for the explicit cycle to continue from: after a crack in the state
    /// reached, otherwise in the state the solve started from.
    pub fn solve_static(&mut self, set: &ImplicitSettings) -> Result<StaticSolve> {
        if !self.initialized {
            self.prepare()?;
        }
        let mut ws = std::mem::take(&mut self.implicit);
        let out = self.solve_static_in(set, &mut ws);
        self.implicit = ws;
        Ok(out)
    }

    /// The matrix of the implicit solve's current factor, for a checkpoint: a resumed
    /// run that factors it again ([`World::restore_implicit_factor`]) continues bit for
    /// bit (module doc, "Determinism").
    pub fn implicit_factor(&self) -> Option<FactorInputs<'_>> {
        self.implicit.factor.inputs()
    }

    /// Factor a checkpoint's matrix again ([`World::implicit_factor`]).
    pub fn restore_implicit_factor(&mut self, f: &FactorInputs<'_>) -> Result<()> {
        self.implicit.factor.restore(f).map_err(|e| {
            crate::error::Error::argument(
                "checkpoint.implicit_factor",
                format!("the saved matrix does not factor ({e:?})"),
            )
        })
    }

    fn solve_static_in(&mut self, set: &ImplicitSettings, ws: &mut Workspace) -> StaticSolve {
        let mut out = StaticSolve {
            fallback: None,
            iterations: 0,
            factorisations: 0,
            analyses: 0,
            ratios: [0.0; 4],
        };
        if !self.static_problem() {
            out.fallback = Some(Fallback::NotCovered);
            return out;
        }
        self.close_explicit_ledger();
        // The forces of the current state: whatever changed it since the last force
        // step (a corrosion increment scales the bonds' forces) reaches the balls here,
        // as it would in the next cycle's force step.
        self.forces(0.0);
        self.return_map.start(&self.contacts, &self.wall_contacts);
        ws.start.take(self);
        ws.dofs = Dofs::of(self);
        let cracks = self.cracks.len();
        let mut primed = false;
        let analyses0 = ws.factor.analyses;
        // The factor of an earlier solve serves as long as it keeps the iterations
        // going (module doc, step 2); the acceleration starts afresh at every solve.
        let mut fresh = ws.factor.fits(6 * ws.dofs.kind.len());
        ws.acc.reset(6 * ws.dofs.kind.len());
        let (mut best, mut since_best) = (f64::INFINITY, 0u32);
        loop {
            residual(
                self,
                &ws.dofs,
                &mut ws.r,
                &mut ws.scale,
                &mut ws.clump_loads,
            );
            if !primed {
                // The acceleration's weights: a rotation counts by its lever.
                ws.weight.clear();
                for (body, kind) in ws.dofs.kind.iter().enumerate() {
                    let l2 = match kind {
                        BodyKind::Wall(..) => 0.0,
                        _ => ws.scale[body].1 * ws.scale[body].1,
                    };
                    ws.weight.extend([1.0, 1.0, 1.0, l2, l2, l2]);
                }
                primed = true;
            }
            out.ratios = self.implicit_ratios(ws);
            if out
                .ratios
                .iter()
                .zip(LIMIT_SCALE)
                .all(|(&x, f)| x <= f * set.tolerance)
            {
                // The static state found: now its bonds are tested (a force step with
                // no increment); one that fails hands over to the cycle.
                self.return_map.stop();
                self.forces(0.0);
                if self.cracks.len() != cracks {
                    out.fallback = Some(Fallback::Crack);
                }
                break;
            }
            if out.iterations >= set.max_iterations {
                out.fallback = Some(Fallback::Unsettled);
                break;
            }
            let worst = out.ratios.iter().copied().fold(0.0, f64::max);
            if worst < STALL * best {
                (best, since_best) = (worst, 0);
            } else {
                since_best += 1;
            }
            let renew = !fresh || since_best >= PATIENCE || worst > DIVERGE * best;
            if renew {
                if let Err(f) = self.refactor(ws) {
                    out.fallback = Some(f);
                    break;
                }
                out.factorisations += 1;
                fresh = true;
                ws.acc.reset(ws.r.len());
                (best, since_best) = (worst, 0);
            }
            ws.dq.clone_from(&ws.r);
            ws.factor.solve(&mut ws.dq);
            ws.acc.step(&mut ws.dq, &ws.weight);
            if !self.increment_is_small(ws) && !renew {
                // An older factor: renew it and solve again before calling the state
                // singular.
                if let Err(f) = self.refactor(ws) {
                    out.fallback = Some(f);
                    break;
                }
                out.factorisations += 1;
                ws.acc.reset(ws.r.len());
                ws.dq.clone_from(&ws.r);
                ws.factor.solve(&mut ws.dq);
                ws.acc.step(&mut ws.dq, &ws.weight);
            }
            if !self.increment_is_small(ws) {
                out.fallback = Some(Fallback::Singular);
                break;
            }
            self.hold_bonds = true;
            self.apply_increment(ws);
            self.hold_bonds = false;
            out.iterations += 1;
        }
        self.return_map.stop();
        if matches!(
            out.fallback,
            Some(Fallback::Unsettled | Fallback::Singular | Fallback::NotCovered)
        ) && out.iterations > 0
        {
            // Back to the start: the cycle relaxes from the last static state, not
            // from an iterate that went astray (whose slip would stay booked).
            ws.start.restore(self);
        }
        out.analyses = (ws.factor.analyses - analyses0) as u32;
        out
    }

    /// Whether the current state is a static problem the solve covers: every wall that
    /// moves is a servo's, and no fixed component has a velocity.
    fn static_problem(&self) -> bool {
        let servo_wall = |w: usize| self.servos.iter().any(|s| s.wall as usize == w);
        let walls_ok = self.walls.iter().enumerate().all(|(k, w)| {
            servo_wall(k)
                || (w.velocity == DVec3::ZERO
                    && match w.shape {
                        crate::dem::world::wall::WallShape::Plane => true,
                        crate::dem::world::wall::WallShape::Cylinder {
                            radial_velocity, ..
                        } => radial_velocity == 0.0,
                    })
        });
        let b = &self.balls;
        let fixed_ok = (0..b.len()).all(|i| {
            let f = b.fixity[i];
            (0..3).all(|c| {
                (!f.translation(c) || b.vel[i][c] == 0.0) && (!f.rotation(c) || b.spin[i][c] == 0.0)
            })
        });
        walls_ok && fixed_ok
    }

    /// The four ratios of the module doc, step 4, from the residual in `ws`.
    fn implicit_ratios(&self, ws: &Workspace) -> [f64; 4] {
        let (mut fsum, mut fmax, mut msum, mut asum, mut alsum) = (0.0, 0.0f64, 0.0, 0.0, 0.0);
        let mut wall = 0.0f64;
        let mut n = 0usize;
        for (body, kind) in ws.dofs.kind.iter().enumerate() {
            let r = &ws.r[6 * body..6 * body + 6];
            let (a, lever) = ws.scale[body];
            if let BodyKind::Wall(..) = kind {
                wall = wall.max(if a > 0.0 { r[0].abs() / a } else { r[0].abs() });
                continue;
            }
            let f = DVec3::new(r[0], r[1], r[2]).length();
            let m = DVec3::new(r[3], r[4], r[5]).length();
            fsum += f;
            fmax = fmax.max(f);
            msum += m;
            asum += a;
            alsum += a * lever;
            n += 1;
        }
        let ratio = |x: f64, d: f64| if d > 0.0 { x / d } else { x };
        [
            ratio(fsum, asum),
            ratio(fmax * n as f64, asum),
            ratio(msum, alsum),
            wall,
        ]
    }

    /// Assemble and factor the stiffness of the current state. Degrees of freedom
    /// without stiffness are pinned when they carry no load.
    fn refactor(&self, ws: &mut Workspace) -> std::result::Result<(), Fallback> {
        assemble(self, &ws.dofs, &mut ws.blocks);
        let mut pin_value = 0.0f64;
        ws.pinned.clone_from(&ws.dofs.pinned);
        let pinned = &mut ws.pinned;
        for (k, &(col, row)) in ws.blocks.keys.iter().enumerate() {
            if col != row {
                continue;
            }
            let body = col as usize;
            for c in 0..6 {
                pin_value = pin_value.max(ws.blocks.vals[k][c][c].abs());
            }
            let (a, lever) = ws.scale[body];
            for c in 0..6 {
                if pinned[body] & (1 << c) != 0 || ws.blocks.vals[k][c][c] > 0.0 {
                    continue;
                }
                let load = if c < 3 { a } else { a * lever };
                if ws.r[6 * body + c].abs() > 1e-12 * load.max(f64::MIN_POSITIVE) {
                    return Err(Fallback::NotCovered);
                }
                pinned[body] |= 1 << c;
                ws.r[6 * body + c] = 0.0;
            }
        }
        if pin_value == 0.0 {
            return Err(Fallback::NotCovered);
        }
        ws.factor
            .factor(&ws.blocks, &ws.pinned, pin_value, SHIFT)
            .map_err(|_| Fallback::Singular)
    }

    /// An increment is accepted when it is finite and moves no ball by more than a tenth
    /// of the smallest radius.
    fn increment_is_small(&self, ws: &Workspace) -> bool {
        let rmin = self
            .balls
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let limit = 0.1 * rmin;
        ws.dq.iter().all(|v| v.is_finite())
            && ws.dofs.kind.iter().enumerate().all(|(body, kind)| {
                let q = &ws.dq[6 * body..6 * body + 6];
                let lever = match kind {
                    BodyKind::Wall(..) => 0.0,
                    _ => ws.scale[body].1,
                };
                DVec3::new(q[0], q[1], q[2]).length()
                    + lever * DVec3::new(q[3], q[4], q[5]).length()
                    <= limit
            })
    }

    /// Close the explicit ledger's pending half-steps, book the kinetic energy as
    /// damping and stop every body (module doc, "Energy").
    fn close_explicit_ledger(&mut self) {
        let e = self.energy();
        let l = &mut self.ledger;
        l.work_walls = e.work_walls;
        l.work_loads = e.work_loads;
        l.work_fixity = e.work_fixity;
        l.damping_work = -e.damping_dissipation - e.kinetic_translational - e.kinetic_rotational;
        l.lead_walls = 0.0;
        l.lead_loads = 0.0;
        l.lead_fixity = 0.0;
        l.lead_damping = 0.0;
        self.stop_bodies();
        for w in &mut self.walls {
            w.last_step_disp = DVec3::ZERO;
            w.last_step_dr = 0.0;
        }
    }

    /// Zero every velocity and spin (balls, clumps and servo walls).
    fn stop_bodies(&mut self) {
        self.balls.vel.iter_mut().for_each(|v| *v = DVec3::ZERO);
        self.balls.spin.iter_mut().for_each(|v| *v = DVec3::ZERO);
        for c in &mut self.clumps {
            c.vel = DVec3::ZERO;
            c.spin = DVec3::ZERO;
            c.ang_mom = DVec3::ZERO;
        }
        for sv in &self.servos {
            self.walls[sv.wall as usize].velocity = DVec3::ZERO;
        }
    }

    /// Apply the increment `ws.dq` through the force laws (module doc, step 3).
    fn apply_increment(&mut self, ws: &mut Workspace) {
        let mut load_work = 0.0;
        let mut cursor = 0usize;
        let mut wall_before = std::mem::take(&mut ws.moved);
        wall_before.clear();
        if !self.loads.is_empty() && !self.clumps.is_empty() {
            load_work += self.pebble_load_work(ws);
        }
        for (body, kind) in ws.dofs.kind.iter().enumerate() {
            let q = &ws.dq[6 * body..6 * body + 6];
            let (du, dth) = (DVec3::new(q[0], q[1], q[2]), DVec3::new(q[3], q[4], q[5]));
            match *kind {
                BodyKind::Ball(i) => {
                    let i = i as usize;
                    let (lf, lm) = self.loads_on(i, self.time, &mut cursor);
                    load_work += lf.dot(du) + lm.dot(dth);
                    let b = &mut self.balls;
                    b.pos[i] += du;
                    b.disp[i] += du;
                    b.vel[i] = du;
                    b.spin[i] = dth;
                }
                BodyKind::Clump(c) => {
                    let cl = &mut self.clumps[c as usize];
                    cl.pos += du;
                    cl.disp += du;
                    cl.orient = (rotation(dth, 1.0) * cl.orient).normalize();
                    cl.vel = du;
                    cl.spin = dth;
                    place_pebbles(cl, &mut self.balls);
                }
                BodyKind::Wall(wi, _) => {
                    let w = &mut self.walls[wi as usize];
                    let step = w.normal * q[0];
                    wall_before.push((wi, w.force, step));
                    w.point += step;
                    w.disp += step;
                    w.velocity = step;
                }
            }
        }
        if self
            .neighbor
            .needs_rebuild(&self.balls, &self.walls, self.settings.skin)
        {
            // Keeps the contact history; an error (a ball gone to infinity) cannot
            // arise from an increment below a tenth of a radius.
            let _ = self.rebuild_contacts();
            if self.return_map.on {
                // The lists were merged anew: the return mapping starts again from
                // the current forces (the dissipation booked so far stays booked).
                self.return_map.start(&self.contacts, &self.wall_contacts);
            }
        }
        self.forces(1.0);
        let mut wall_work = 0.0;
        for &(wi, f0, step) in &wall_before {
            let f1 = self.walls[wi as usize].force;
            wall_work += -0.5 * (f0 + f1).dot(step);
        }
        ws.moved = wall_before;
        self.ledger.work_walls += wall_work;
        self.ledger.work_loads += load_work;
        self.stop_bodies();
    }

    /// The applied loads' work on clump pebbles over the increment `ws.dq`.
    fn pebble_load_work(&self, ws: &Workspace) -> f64 {
        let mut work = 0.0;
        let mut cursor = 0usize;
        for i in 0..self.balls.len() {
            let body = ws.dofs.ball_body[i];
            if body == NONE || !matches!(ws.dofs.kind[body as usize], BodyKind::Clump(_)) {
                continue;
            }
            let (lf, lm) = self.loads_on(i, self.time, &mut cursor);
            let q = &ws.dq[6 * body as usize..6 * body as usize + 6];
            let c = &self.clumps[match ws.dofs.kind[body as usize] {
                BodyKind::Clump(c) => c as usize,
                _ => unreachable!(),
            }];
            let dth = DVec3::new(q[3], q[4], q[5]);
            let du = DVec3::new(q[0], q[1], q[2]) + dth.cross(self.balls.pos[i] - c.pos);
            work += lf.dot(du) + lm.dot(dth);
        }
        work
    }
}

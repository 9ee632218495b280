//! Creep laws of the paper's section 3: the Nishihara model, eq (2), and the non-stationary
//! model, eq (7), in three variants because the paper is not self-consistent.
//!
//! Units are the user's, consistent (MPa and h, say): moduli and stresses in one stress unit,
//! viscosities eta2, eta3, eta4, eta40 in stress x time, eta30 in stress x time^alpha, k in
//! 1/time. Strain is dimensionless.
//!
//! # Models
//!
//! | model | third (Kelvin) element | viscoplastic element |
//! |---|---|---|
//! | `eq2` | `s/E3 (1 - e^(-E3 t/eta3))` | `<s - s_f> t/eta4` |
//! | `eq7` (default) | eq (4): `s/E3 (1 - exp(-E3 t^a/(eta30 a)))` | eq (6): `<s - s_f> t e^(kt)/eta40` |
//! | `eq7-printed` | printed eq (7): `s/E3 (1 - exp(-E3 t/(eta30 a)))` | eq (6) |
//! | `eq7-ode` | eq (4) | ODE with eq (5): `<s - s_f> (e^(kt) - 1)/(k eta40)` |
//!
//! All four add the elastic term `s/E1` and the first Kelvin element
//! `s/E2 (1 - e^(-E2 t/eta2))` of eq (2). `<x> = max(x, 0)`: at `s = s_f` the viscoplastic term
//! is zero, so eq (2)'s two branches agree there and the `s >= s_f` branch is used as
//! `<s - s_f>` without ambiguity.
//!
//! # Derivations
//!
//! **Eq (4) solves the Kelvin element with eq (3) exactly.** The element obeys
//! `eta3(t) de/dt + E3 e = s` with `eta3 = eta30 t^(1-a)` (eq 3). With `z = t^a`,
//! `dz/dt = a t^(a-1)`, so `eta30 t^(1-a) de/dt = eta30 t^(1-a) a t^(a-1) de/dz = eta30 a de/dz`:
//! in `z` it is an ordinary Kelvin element of viscosity `eta30 a`, and for a step `s` at
//! `t = 0`, `e = s/E3 (1 - exp(-E3 z/(eta30 a)))`, i.e. `s J3(t)` with `J3` of eq (4). So eq (4)
//! is an exact solution (not a substitution). Its rate `s t^(a-1)/eta30 exp(-E3 t^a/(eta30 a))`
//! is infinite at `t = 0` for `a < 1` (reported as `inf`) and `s/eta30` for `a = 1`.
//!
//! **Eq (6) is a substitution, not a solution.** The viscoplastic element obeys
//! `eta4(t) de/dt = <s - s_f>`; with eq (5), `de/dt = <s - s_f> e^(kt)/eta40`, whose integral is
//! `<s - s_f> (e^(kt) - 1)/(k eta40)` (`-> <s - s_f> t/eta40` as `k -> 0`). Eq (6),
//! `t e^(kt)/eta40`, is what one gets by putting eta4(t) into the stationary solution
//! `t/eta4`. It differs from the ODE solution at first order (`t(1 + kt)` vs `t(1 + kt/2)`).
//! `eq7-ode` uses the ODE form. `eq7` keeps eq (6); its rate is
//! `<s - s_f> (1 + kt) e^(kt)/eta40`, and that rate (the one whose constant-stress integral is
//! eq (6)) is what graded loading integrates.
//!
//! **The printed eq (7) drops the `t^a` of eq (4).** Its third exponent `-E3 t/(eta30 a)`
//! describes a stationary Kelvin element of viscosity `eta30 a`: (i) `alpha` and `eta30` enter
//! only as the product `alpha eta30`, so they are not separately identifiable (the fitter
//! holds alpha fixed and says so); (ii) `eta30 a` must then have units stress x time, not
//! the stress x time^alpha that eq (3) gives eta30, so the printed law is not invariant under a
//! change of time unit when eta30 is converted as eq (3) defines it (the exponent picks up a
//! factor `c^(1-a)`). `eq7` restores `t^a`, which makes eq (7) consistent with eqs (3)-(4).
//!
//! **Graded loading** ([`graded`]): superposition of stress increments for the linear
//! viscoelastic elements, in `z = t^a` for the non-stationary Kelvin element (its kernel depends
//! on absolute time); the viscoplastic strain integrated from its rate law over the stress
//! history. Re-zeroing the clock at each stage is not equivalent (see [`graded`]).
//!
//! # Numerical edges
//!
//! `1 - e^(-u)` is computed as `-expm1(-u)` (tiny t), `(e^(kt) - 1)/k` as `t expm1(kt)/(kt)`
//! with a series for tiny `kt` (and the exact `k = 0` limit); terms that are absent (no stress
//! increment, stress at or below `s_f`) are skipped rather than multiplied by zero, so no
//! `0 * inf = NaN` appears at huge t; `inf` is returned only where the strain really diverges
//! beyond the range of f64 (eq (6) and the ODE term at huge `kt`). `libm` provides every
//! transcendental function so results do not depend on the platform's maths library.
//!
//! # API
//!
//! * [`models::Params`], [`models::Model`]: validated parameters.
//! * [`models::strain`], [`models::strain_rate`]: constant stress.
//! * [`history::StressHistory`], [`graded::response`], [`graded::responses`]: graded loading.
//! * [`fit::fit`]: Levenberg-Marquardt fit returning a serialisable [`fit::FitReport`].
//! * [`record::fit_creep_record`]: both laws fitted to one creep record (whole curve and
//!   accelerating stage), reasons for any failure in words; what the creep job reports.
//!
//! # Layout
//!
//! Each file imports only from the ones above it in this list: [`history`] (the stress
//! staircase), `kernel` (crate-internal: the element laws in one form, their evaluation and
//! gradient), [`models`] (the four models and their parameters, mapped onto the kernel),
//! [`graded`] (checked evaluation), [`mod@fit`], [`record`], [`cli`].

pub mod cli;
pub mod fit;
pub mod graded;
pub mod history;
mod kernel;
pub mod models;
pub mod record;

pub use fit::{Curve, FitOptions, FitReport, Weights, fit};
pub use graded::{Response, response, responses};
pub use history::{Stage, StressHistory};
pub use models::{Model, Params, strain, strain_rate};
pub use record::{CreepFitReport, LawFit, StageBounds, fit_creep_record};

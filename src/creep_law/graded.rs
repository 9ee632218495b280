//! Graded (multi-stage) loading, and the evaluation of every model through it: the checked
//! entry points [`response`] and [`responses`]; the formulas below are implemented in the
//! crate-internal kernel (`creep_law/kernel.rs`).
//!
//! A [`StressHistory`] is a staircase: stress `S_i` acts from `T_i` on (`T_1 = 0`). Constant
//! stress is the one-stage case, so the closed forms of eq (2) and eq (7) are exactly the
//! `N = 1` case of the formulas below (with `T_1 = 0`: `t - 0 = t`, `t^a - 0^a = t^a`).
//!
//! * Elastic element: `S(t)/E1`.
//! * Stationary Kelvin element (E, eta): Boltzmann superposition of the increments
//!   `dS_i = S_i - S_(i-1)`: `sum dS_i/E (1 - exp(-E (t - T_i)/eta))` (eq (2)'s kernel shifted).
//! * Non-stationary Kelvin element, eta3(t) = eta30 t^(1-alpha) (eq 3): its kernel depends on
//!   absolute time, so the response to a step at `T_i` is **not** `J3(t - T_i)`. In
//!   `s = t^alpha` the ODE `eta3(t) de/dt + E3 e = S` becomes `eta30 alpha de/ds + E3 e = S`, an
//!   ordinary Kelvin element, whence
//!   `sum dS_i/E3 (1 - exp(-E3 (t^alpha - T_i^alpha)/(eta30 alpha)))`, which reduces to eq (4)
//!   for one stage.
//! * Printed eq (7) third term: a stationary Kelvin element of viscosity `eta30 alpha`.
//! * Viscoplastic element: integrated from its rate law over the stress history,
//!   `e4(t) = int_0^t <S(u) - s_f> r(u) du`, `<x> = max(x, 0)`, with `r = 1/eta4` (eq 2),
//!   `r = e^(k u)/eta40` (ODE with eq (5)), or `r = (1 + k u) e^(k u)/eta40` for eq (7), the rate
//!   whose constant-stress integral is eq (6). `r` depends on absolute time, so re-zeroing the
//!   clock at each stage (using `t - T_i`) is not equivalent: it would reset the degradation of
//!   eta4(t) (and restart the singular `t^(alpha-1)` rate of the third element) at every
//!   stage, as if the specimen were new at each load step.

use crate::creep_law::history::{StressHistory, check_time, check_times};
use crate::creep_law::kernel::eval_unchecked;
use crate::creep_law::models::Params;
use crate::error::Result;

/// Strain and strain rate at one time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Response {
    /// Time.
    pub t: f64,
    /// Strain.
    pub strain: f64,
    /// Strain rate (right-hand derivative; `inf` at t = 0 for eq (4) with alpha < 1).
    pub strain_rate: f64,
}

/// Strain and rate of `params` under `history` at time `t` (finite, >= 0).
pub fn response(params: &Params, history: &StressHistory, t: f64) -> Result<Response> {
    check_time(t)?;
    let (strain, strain_rate) = eval_unchecked(&params.core(), history, t);
    Ok(Response {
        t,
        strain,
        strain_rate,
    })
}

/// Responses at strictly increasing, finite, non-negative `times`.
pub fn responses(params: &Params, history: &StressHistory, times: &[f64]) -> Result<Vec<Response>> {
    check_times(times)?;
    let core = params.core();
    Ok(times
        .iter()
        .map(|&t| {
            let (strain, strain_rate) = eval_unchecked(&core, history, t);
            Response {
                t,
                strain,
                strain_rate,
            }
        })
        .collect())
}

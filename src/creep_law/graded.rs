//! Graded (multi-stage) loading, and the evaluation of every model through it.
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

use crate::creep_law::nishihara::{Core, Params, Third, Vp, phi1, phi2};
use crate::error::{Error, Result};

/// One load stage: `stress` acts from `start` on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stage {
    /// Stress of the stage (user's units; compression positive).
    pub stress: f64,
    /// Time at which the stage begins.
    pub start: f64,
}

/// A stress history: stages with strictly increasing start times, the first at t = 0.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StressHistory {
    stages: Vec<Stage>,
}

impl StressHistory {
    /// Constant stress applied at t = 0.
    pub fn constant(stress: f64) -> Result<StressHistory> {
        StressHistory::staged(&[(stress, 0.0)])
    }

    pub(crate) fn constant_unchecked(stress: f64) -> StressHistory {
        StressHistory {
            stages: vec![Stage { stress, start: 0.0 }],
        }
    }

    /// Stages as `(stress, start)` pairs; the first must start at 0, starts strictly
    /// increasing, stresses finite.
    pub fn staged(stages: &[(f64, f64)]) -> Result<StressHistory> {
        if stages.is_empty() {
            return Err(Error::argument(
                "stages",
                "at least one stage S@T is needed",
            ));
        }
        for (i, &(s, t)) in stages.iter().enumerate() {
            if !s.is_finite() {
                return Err(Error::argument(
                    "stress",
                    format!("stage {}: stress must be finite, got {s}", i + 1),
                ));
            }
            if !t.is_finite() {
                return Err(Error::argument(
                    "stages",
                    format!("stage {}: start time must be finite, got {t}", i + 1),
                ));
            }
            if i == 0 && t != 0.0 {
                return Err(Error::argument(
                    "stages",
                    format!("the first stage must start at T1 = 0, got {t}"),
                ));
            }
            if i > 0 && t <= stages[i - 1].1 {
                return Err(Error::argument(
                    "stages",
                    format!(
                        "stage start times must be strictly increasing: stage {} starts at {t}, \
                         not after {}",
                        i + 1,
                        stages[i - 1].1
                    ),
                ));
            }
        }
        Ok(StressHistory {
            stages: stages
                .iter()
                .map(|&(stress, start)| Stage { stress, start })
                .collect(),
        })
    }

    /// The stages.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// Stress acting at time `t` (stage `i` acts from its start on).
    pub fn stress_at(&self, t: f64) -> f64 {
        self.stages
            .iter()
            .rev()
            .find(|s| s.start <= t)
            .map_or(0.0, |s| s.stress)
    }

    /// The distinct stress levels, in order of appearance.
    pub fn levels(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for s in &self.stages {
            if !v.contains(&s.stress) {
                v.push(s.stress);
            }
        }
        v
    }
}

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

fn check_time(t: f64) -> Result<()> {
    if t.is_finite() && t >= 0.0 {
        Ok(())
    } else {
        Err(Error::argument(
            "times",
            format!("times must be finite and non-negative, got {t}"),
        ))
    }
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

/// Times must be finite, non-negative and strictly increasing.
pub fn check_times(times: &[f64]) -> Result<()> {
    if times.is_empty() {
        return Err(Error::argument("times", "at least one time is needed"));
    }
    for (i, &t) in times.iter().enumerate() {
        check_time(t)?;
        if i > 0 && t <= times[i - 1] {
            return Err(Error::argument(
                "times",
                format!(
                    "times must be strictly increasing: {t} (position {}) follows {}",
                    i + 1,
                    times[i - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// `x^a` with `x^1 = x` exactly and `0^a = 0` for `a > 0`.
pub(crate) fn powa(x: f64, a: f64) -> f64 {
    if a == 1.0 { x } else { libm::pow(x, a) }
}

/// `x^a ln x` with the limit 0 at x = 0.
fn powa_ln(x: f64, a: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        powa(x, a) * libm::log(x)
    }
}

/// Kelvin-type element in a time variable `z` (t, or t^alpha): stage increments `ds`, stage
/// variable offsets `zi = z(t) - z(T_i)`, relaxation rate `lam = E/c` where `c` is the viscosity
/// in that variable. Returns strain `sum ds/E (1 - e^(-lam zi))` and `sum ds e^(-lam zi)/c`
/// (the derivative with respect to `z`).
pub(crate) fn kelvin(e: f64, c: f64, incs: &[(f64, f64)]) -> (f64, f64) {
    let lam = e / c;
    let (mut strain, mut dz) = (0.0, 0.0);
    for &(ds, zi) in incs {
        if ds == 0.0 {
            continue;
        }
        let u = lam * zi;
        strain += ds / e * (-libm::expm1(-u));
        dz += ds / c * libm::exp(-u);
    }
    (strain, dz)
}

/// Stress increments `(dS_i, T_i)` of the stages that have begun by `t`.
pub(crate) fn increments(history: &StressHistory, t: f64) -> Vec<(f64, f64)> {
    let mut prev = 0.0;
    let mut out = Vec::with_capacity(history.stages.len());
    for s in &history.stages {
        if s.start > t {
            break;
        }
        out.push((s.stress - prev, s.start));
        prev = s.stress;
    }
    out
}

/// Viscoplastic pieces: `(excess <S_j - s_f>, a, b)` for the stages active before `t`
/// with positive excess, integrated over `[a, b] = [T_j, min(t, T_(j+1))]`.
pub(crate) fn vp_pieces(history: &StressHistory, sigma_f: f64, t: f64) -> Vec<(f64, f64, f64)> {
    let st = &history.stages;
    let mut out = Vec::new();
    for (j, s) in st.iter().enumerate() {
        if s.start >= t {
            break;
        }
        let excess = s.stress - sigma_f;
        if excess <= 0.0 {
            continue;
        }
        let b = st.get(j + 1).map_or(t, |n| n.start.min(t));
        out.push((excess, s.start, b));
    }
    out
}

/// Unit-viscosity integral `int_a^b r(u) du` of the viscoplastic rate kernel, with
/// `d = b - a >= 0` written so that nothing cancels:
/// eq (2): `d`; eq (6): `b e^(kb) - a e^(ka) = e^(ka) (b expm1(k d) + d)`;
/// ODE: `(e^(kb) - e^(ka))/k = e^(ka) d expm1(k d)/(k d)`.
pub(crate) fn vp_integral(vp: Vp, k: f64, a: f64, b: f64) -> f64 {
    let d = b - a;
    match vp {
        Vp::Constant => d,
        Vp::Eq6 => {
            let inner = b * libm::expm1(k * d) + d;
            if k == 0.0 {
                inner
            } else {
                libm::exp(k * a) * inner
            }
        }
        Vp::Ode => {
            let inner = d * phi1(k * d);
            if k == 0.0 {
                inner
            } else {
                libm::exp(k * a) * inner
            }
        }
    }
}

/// Unit-viscosity rate kernel `r(t)` (times eta).
pub(crate) fn vp_kernel(vp: Vp, k: f64, t: f64) -> f64 {
    match vp {
        Vp::Constant => 1.0,
        Vp::Eq6 => {
            if k == 0.0 {
                1.0
            } else {
                (1.0 + k * t) * libm::exp(k * t)
            }
        }
        Vp::Ode => {
            if k == 0.0 {
                1.0
            } else {
                libm::exp(k * t)
            }
        }
    }
}

/// `d/dk` of [`vp_integral`]: eq (6): `e^(ka) (b^2 expm1(kd) + d (a + b))`;
/// ODE: `int_a^b u e^(ku) du = e^(ka) (a d phi1(kd) + d^2 phi2(kd))`.
fn vp_integral_dk(vp: Vp, k: f64, a: f64, b: f64) -> f64 {
    let d = b - a;
    let inner = match vp {
        Vp::Constant => return 0.0,
        Vp::Eq6 => b * b * libm::expm1(k * d) + d * (a + b),
        Vp::Ode => a * d * phi1(k * d) + d * d * phi2(k * d),
    };
    if k == 0.0 {
        inner
    } else {
        libm::exp(k * a) * inner
    }
}

/// Variable of the third element for `t`: `t^alpha` for eq (4), `t` otherwise.
fn third_var(core: &Core, t: f64) -> f64 {
    match core.third {
        Third::Power => powa(t, core.p[5]),
        _ => t,
    }
}

/// Viscosity of the third element in its own variable: eta3; eta30*alpha (eq (4) in s and
/// printed eq (7)).
fn third_visc(core: &Core) -> f64 {
    match core.third {
        Third::Stationary => core.p[4],
        Third::Power | Third::Printed => core.p[4] * core.p[5],
    }
}

/// Strain and strain rate; no input checks. Absent terms are skipped, never multiplied
/// (no `0 * inf`).
pub(crate) fn eval_unchecked(core: &Core, history: &StressHistory, t: f64) -> (f64, f64) {
    let p = &core.p;
    let incs = increments(history, t);
    let stress = history.stress_at(t);
    // elastic
    let mut strain = stress / p[0];
    let mut rate = 0.0;
    // first Kelvin element
    let k2: Vec<(f64, f64)> = incs.iter().map(|&(ds, ti)| (ds, t - ti)).collect();
    let (e2, r2) = kelvin(p[1], p[2], &k2);
    strain += e2;
    rate += r2;
    // third element
    let z = third_var(core, t);
    let k3: Vec<(f64, f64)> = incs
        .iter()
        .map(|&(ds, ti)| (ds, z - third_var(core, ti)))
        .collect();
    let (e3, dz3) = kelvin(p[3], third_visc(core), &k3);
    strain += e3;
    if dz3 != 0.0 {
        rate += match core.third {
            // dz/dt = alpha t^(alpha - 1): infinite at t = 0 when alpha < 1
            Third::Power if p[5] != 1.0 => dz3 * p[5] * libm::pow(t, p[5] - 1.0),
            _ => dz3,
        };
    }
    // viscoplastic element
    for (excess, a, b) in vp_pieces(history, p[8], t) {
        strain += excess * vp_integral(core.vp, p[7], a, b) / p[6];
    }
    let excess = stress - p[8];
    if excess > 0.0 {
        rate += excess * vp_kernel(core.vp, p[7], t) / p[6];
    }
    (strain, rate)
}

/// Strain and its gradient with respect to the 9 core slots (see [`Core`]).
pub(crate) fn strain_gradient(core: &Core, history: &StressHistory, t: f64) -> (f64, [f64; 9]) {
    let p = &core.p;
    let mut g = [0.0; 9];
    let incs = increments(history, t);
    let stress = history.stress_at(t);
    let mut strain = stress / p[0];
    g[0] = -stress / (p[0] * p[0]);
    // first Kelvin element: f = ds/E (1 - e^-u), u = E tau/eta
    for &(ds, ti) in &incs {
        if ds == 0.0 {
            continue;
        }
        let (e, eta) = (p[1], p[2]);
        let u = e * (t - ti) / eta;
        let f = ds / e * (-libm::expm1(-u));
        let eu = libm::exp(-u);
        strain += f;
        g[1] += -f / e + ds / e * eu * u / e;
        g[2] += -ds / e * eu * u / eta;
    }
    // third element: f = ds/E3 (1 - e^-u), u = E3 zi / c
    let z = third_var(core, t);
    let (e3, c) = (p[3], third_visc(core));
    let alpha = p[5];
    for &(ds, ti) in &incs {
        if ds == 0.0 {
            continue;
        }
        let zi = z - third_var(core, ti);
        let u = e3 * zi / c;
        let f = ds / e3 * (-libm::expm1(-u));
        let eu = libm::exp(-u);
        strain += f;
        g[3] += -f / e3 + ds / e3 * eu * u / e3;
        // df/dc = -ds/E3 e^-u u/c
        let dfdc = -ds / e3 * eu * u / c;
        match core.third {
            Third::Stationary => g[4] += dfdc,
            Third::Printed => {
                g[4] += dfdc * alpha;
                g[5] += dfdc * p[4];
            }
            Third::Power => {
                g[4] += dfdc * alpha;
                // u = E3 (t^a - T^a)/(eta30 a): du/da = E3/(eta30 a) (s' - s/a)
                let sp = powa_ln(t, alpha) - powa_ln(ti, alpha);
                let duda = e3 / c * (sp - zi / alpha);
                g[5] += ds / e3 * eu * duda;
            }
        }
    }
    // viscoplastic element
    for (excess, a, b) in vp_pieces(history, p[8], t) {
        let i = vp_integral(core.vp, p[7], a, b);
        let f = excess * i / p[6];
        strain += f;
        g[6] += -f / p[6];
        g[7] += excess * vp_integral_dk(core.vp, p[7], a, b) / p[6];
        g[8] += -i / p[6];
    }
    (strain, g)
}

/// Unit-compliance basis columns for the fitter's linear start: the first Kelvin element
/// with time constant `tau` (E = 1, eta = tau).
pub(crate) fn unit_kelvin_t(history: &StressHistory, t: f64, tau: f64) -> f64 {
    let incs: Vec<(f64, f64)> = increments(history, t)
        .iter()
        .map(|&(ds, ti)| (ds, t - ti))
        .collect();
    kelvin(1.0, tau, &incs).0
}

/// Unit-compliance third element of eq (4) in `z = t^alpha` with `E3/(eta30 alpha) = tau^-alpha`.
pub(crate) fn unit_kelvin_pow(history: &StressHistory, t: f64, tau: f64, alpha: f64) -> f64 {
    let z = powa(t, alpha);
    let incs: Vec<(f64, f64)> = increments(history, t)
        .iter()
        .map(|&(ds, ti)| (ds, z - powa(ti, alpha)))
        .collect();
    kelvin(1.0, powa(tau, alpha), &incs).0
}

/// Unit-viscosity viscoplastic strain (eta = 1).
pub(crate) fn unit_vp(vp: Vp, history: &StressHistory, t: f64, k: f64, sigma_f: f64) -> f64 {
    vp_pieces(history, sigma_f, t)
        .iter()
        .map(|&(excess, a, b)| excess * vp_integral(vp, k, a, b))
        .sum()
}

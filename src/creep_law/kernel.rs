//! The model kernel: the element laws of eq (2)-(7) in one internal form ([`Core`]) and
//! their evaluation under a [`StressHistory`], with the analytic gradient the fitter uses and
//! the unit-compliance columns of its linear start.
//!
//! The formulas (superposition of stress increments, in `z = t^alpha` for the non-stationary
//! Kelvin element; the viscoplastic strain integrated from its rate law) are derived in
//! [`crate::creep_law::graded`]; [`crate::creep_law::models`] maps each model's parameters onto
//! [`Core`].

use crate::creep_law::history::StressHistory;

/// How the third (waste-rock) Kelvin element is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Third {
    /// Constant viscosity eta3 (eq 2).
    Stationary,
    /// eta3(t) = eta30 t^(1-alpha), solved exactly: eq (4).
    Power,
    /// Exponent -E3 t/(eta30 alpha) as printed in eq (7): a stationary Kelvin element with
    /// viscosity eta30*alpha.
    Printed,
}

/// How the viscoplastic element is formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Vp {
    /// Constant viscosity eta4: rate <s - s_f>/eta4 (eq 2).
    Constant,
    /// Compliance eq (6), t e^(kt)/eta40; rate <s - s_f>(1 + k t)e^(k t)/eta40.
    Eq6,
    /// ODE de/dt = <s - s_f> e^(k t)/eta40 with eta4(t) of eq (5).
    Ode,
}

/// Common internal form of the four models: eq (2) is eq (7)-ode with alpha = 1 and k = 0.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Core {
    /// Elastic modulus E1.
    pub e1: f64,
    /// Modulus E2 of the first Kelvin element.
    pub e2: f64,
    /// Viscosity eta2 of the first Kelvin element.
    pub eta2: f64,
    /// Modulus E3 of the third (waste-rock) Kelvin element.
    pub e3: f64,
    /// Its viscosity: eta3 (eq 2) or eta30 (eq 3).
    pub eta3: f64,
    /// The exponent alpha of eq (3) (1 for eq (2)).
    pub alpha: f64,
    /// Viscosity of the viscoplastic element: eta4 (eq 2) or eta40 (eq 5).
    pub eta4: f64,
    /// The rate k of eq (5) (0 for eq (2)).
    pub k: f64,
    /// The yield limit sigma_f.
    pub sigma_f: f64,
    /// How the third element is formed.
    pub third: Third,
    /// How the viscoplastic element is formed.
    pub vp: Vp,
}

/// Positions of the [`Core`] parameters in the gradient of [`strain_gradient`].
pub(crate) mod slot {
    /// E1.
    pub const E1: usize = 0;
    /// E2.
    pub const E2: usize = 1;
    /// eta2.
    pub const ETA2: usize = 2;
    /// E3.
    pub const E3: usize = 3;
    /// eta3 / eta30.
    pub const ETA3: usize = 4;
    /// alpha.
    pub const ALPHA: usize = 5;
    /// eta4 / eta40.
    pub const ETA4: usize = 6;
    /// k.
    pub const K: usize = 7;
    /// sigma_f.
    pub const SIGMA_F: usize = 8;
}

/// `expm1(x)/x`, accurate also for tiny and zero `x` (limit 1).
pub(crate) fn phi1(x: f64) -> f64 {
    if x.abs() < 1e-5 {
        1.0 + x * (0.5 + x / 6.0)
    } else {
        libm::expm1(x) / x
    }
}

/// `(e^x (x - 1) + 1)/x^2 = int_0^1 y e^(x y) dy`, limit 1/2 at x = 0.
pub(crate) fn phi2(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        0.5 + x * (1.0 / 3.0 + x * (1.0 / 8.0 + x / 30.0))
    } else {
        (libm::exp(x) * (x - 1.0) + 1.0) / (x * x)
    }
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
    let mut out = Vec::with_capacity(history.stages().len());
    for s in history.stages() {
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
    let st = history.stages();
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
        Third::Power => powa(t, core.alpha),
        _ => t,
    }
}

/// Viscosity of the third element in its own variable: eta3; eta30*alpha (eq (4) in s and
/// printed eq (7)).
fn third_visc(core: &Core) -> f64 {
    match core.third {
        Third::Stationary => core.eta3,
        Third::Power | Third::Printed => core.eta3 * core.alpha,
    }
}

/// Strain and strain rate; no input checks. Absent terms are skipped, never multiplied
/// (no `0 * inf`).
pub(crate) fn eval_unchecked(core: &Core, history: &StressHistory, t: f64) -> (f64, f64) {
    let incs = increments(history, t);
    let stress = history.stress_at(t);
    // elastic
    let mut strain = stress / core.e1;
    let mut rate = 0.0;
    // first Kelvin element
    let k2: Vec<(f64, f64)> = incs.iter().map(|&(ds, ti)| (ds, t - ti)).collect();
    let (e2, r2) = kelvin(core.e2, core.eta2, &k2);
    strain += e2;
    rate += r2;
    // third element
    let z = third_var(core, t);
    let k3: Vec<(f64, f64)> = incs
        .iter()
        .map(|&(ds, ti)| (ds, z - third_var(core, ti)))
        .collect();
    let (e3, dz3) = kelvin(core.e3, third_visc(core), &k3);
    strain += e3;
    if dz3 != 0.0 {
        rate += match core.third {
            // dz/dt = alpha t^(alpha - 1): infinite at t = 0 when alpha < 1
            Third::Power if core.alpha != 1.0 => dz3 * core.alpha * libm::pow(t, core.alpha - 1.0),
            _ => dz3,
        };
    }
    // viscoplastic element
    for (excess, a, b) in vp_pieces(history, core.sigma_f, t) {
        strain += excess * vp_integral(core.vp, core.k, a, b) / core.eta4;
    }
    let excess = stress - core.sigma_f;
    if excess > 0.0 {
        rate += excess * vp_kernel(core.vp, core.k, t) / core.eta4;
    }
    (strain, rate)
}

/// Strain and its gradient with respect to the 9 core parameters, indexed by [`slot`].
pub(crate) fn strain_gradient(core: &Core, history: &StressHistory, t: f64) -> (f64, [f64; 9]) {
    let mut g = [0.0; 9];
    let incs = increments(history, t);
    let stress = history.stress_at(t);
    let mut strain = stress / core.e1;
    g[slot::E1] = -stress / (core.e1 * core.e1);
    // first Kelvin element: f = ds/E (1 - e^-u), u = E tau/eta
    for &(ds, ti) in &incs {
        if ds == 0.0 {
            continue;
        }
        let (e, eta) = (core.e2, core.eta2);
        let u = e * (t - ti) / eta;
        let f = ds / e * (-libm::expm1(-u));
        let eu = libm::exp(-u);
        strain += f;
        g[slot::E2] += -f / e + ds / e * eu * u / e;
        g[slot::ETA2] += -ds / e * eu * u / eta;
    }
    // third element: f = ds/E3 (1 - e^-u), u = E3 zi / c
    let z = third_var(core, t);
    let (e3, c) = (core.e3, third_visc(core));
    let alpha = core.alpha;
    for &(ds, ti) in &incs {
        if ds == 0.0 {
            continue;
        }
        let zi = z - third_var(core, ti);
        let u = e3 * zi / c;
        let f = ds / e3 * (-libm::expm1(-u));
        let eu = libm::exp(-u);
        strain += f;
        g[slot::E3] += -f / e3 + ds / e3 * eu * u / e3;
        // df/dc = -ds/E3 e^-u u/c
        let dfdc = -ds / e3 * eu * u / c;
        match core.third {
            Third::Stationary => g[slot::ETA3] += dfdc,
            Third::Printed => {
                g[slot::ETA3] += dfdc * alpha;
                g[slot::ALPHA] += dfdc * core.eta3;
            }
            Third::Power => {
                g[slot::ETA3] += dfdc * alpha;
                // u = E3 (t^a - T^a)/(eta30 a): du/da = E3/(eta30 a) (s' - s/a)
                let sp = powa_ln(t, alpha) - powa_ln(ti, alpha);
                let duda = e3 / c * (sp - zi / alpha);
                g[slot::ALPHA] += ds / e3 * eu * duda;
            }
        }
    }
    // viscoplastic element
    for (excess, a, b) in vp_pieces(history, core.sigma_f, t) {
        let i = vp_integral(core.vp, core.k, a, b);
        let f = excess * i / core.eta4;
        strain += f;
        g[slot::ETA4] += -f / core.eta4;
        g[slot::K] += excess * vp_integral_dk(core.vp, core.k, a, b) / core.eta4;
        g[slot::SIGMA_F] += -i / core.eta4;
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

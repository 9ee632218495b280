//! The four creep models of the paper's section 3 and their parameters:
//!
//! * `eq2`, the stationary Nishihara model, eq (2): parameters [`EQ2_NAMES`];
//! * `eq7`, eq (7) with the third term of eq (4) (`t^alpha` restored) and the viscoplastic
//!   compliance of eq (6): parameters [`EQ7_NAMES`], like the next two;
//! * `eq7-printed`, eq (7) as printed (third exponent `-E3 t/(eta30 alpha)`), eq (6);
//! * `eq7-ode`, eq (4) and the viscoplastic element solved from its ODE with eq (5).
//!
//! See the module documentation of [`crate::creep_law`] for the table of terms and the
//! derivations. Each model is mapped onto the common kernel form (`Params::core`), so all
//! four are evaluated by the same code (the crate-internal `creep_law/kernel.rs`). Constant-stress
//! evaluation lives here ([`strain`], [`strain_rate`]); it is the one-stage case of the
//! graded-loading evaluation in [`crate::creep_law::graded`], so the two can never disagree.

use crate::creep_law::history::StressHistory;
use crate::creep_law::kernel::{self, Core, Third, Vp, slot};
use crate::error::{Error, Result};

/// Which creep law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// Stationary Nishihara model, eq (2).
    Eq2,
    /// Eq (7) with the `t^alpha` of eq (4) restored in the third term (consistent form; default).
    Eq7,
    /// Eq (7) exactly as printed: third exponent `-E3 t / (eta30 alpha)`. For comparison only.
    Eq7Printed,
    /// Both non-stationary elements solved from their differential equations
    /// (Kelvin element per eq (3)-(4); viscoplastic element from `de/dt = <s - s_f>/eta4(t)`, eq (5)).
    Eq7Ode,
}

/// Parameter names of eq (2), in order.
pub const EQ2_NAMES: [&str; 7] = ["E1", "E2", "eta2", "E3", "eta3", "eta4", "sigma_f"];
/// Parameter names of the eq (7) variants, in order.
pub const EQ7_NAMES: [&str; 9] = [
    "E1", "E2", "eta2", "E3", "eta30", "alpha", "eta40", "k", "sigma_f",
];

/// Kind of a parameter, which fixes its accepted range and its transform in the fitter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// An elastic modulus: (0, inf).
    Modulus,
    /// A viscosity coefficient (eta2, eta3, eta4, eta30, eta40): (0, inf).
    Viscosity,
    /// The exponent alpha of eq (3): (0, 1].
    Exponent,
    /// The rate k of eq (5): [0, inf).
    Rate,
    /// The yield limit sigma_f: [0, inf).
    Yield,
}

impl Model {
    /// Every model, in the order the CLI lists them.
    pub const ALL: [Model; 4] = [Model::Eq2, Model::Eq7, Model::Eq7Printed, Model::Eq7Ode];

    /// The model's CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Model::Eq2 => "eq2",
            Model::Eq7 => "eq7",
            Model::Eq7Printed => "eq7-printed",
            Model::Eq7Ode => "eq7-ode",
        }
    }

    /// Parse a CLI name.
    pub fn from_name(name: &str) -> Result<Model> {
        match name {
            "eq2" => Ok(Model::Eq2),
            "eq7" => Ok(Model::Eq7),
            "eq7-printed" => Ok(Model::Eq7Printed),
            "eq7-ode" => Ok(Model::Eq7Ode),
            other => Err(Error::argument(
                "model",
                format!("unknown model `{other}`; accepted: eq2, eq7, eq7-printed, eq7-ode"),
            )),
        }
    }

    /// The model's parameter names, in order.
    pub fn param_names(self) -> &'static [&'static str] {
        match self {
            Model::Eq2 => &EQ2_NAMES,
            _ => &EQ7_NAMES,
        }
    }

    /// Kind of parameter `i`.
    pub fn param_kind(self, i: usize) -> ParamKind {
        match self.param_names()[i] {
            "E1" | "E2" | "E3" => ParamKind::Modulus,
            "alpha" => ParamKind::Exponent,
            "k" => ParamKind::Rate,
            "sigma_f" => ParamKind::Yield,
            _ => ParamKind::Viscosity,
        }
    }

    /// Index of parameter `name`, if the model has it.
    pub fn param_index(self, name: &str) -> Option<usize> {
        self.param_names().iter().position(|n| *n == name)
    }

    /// Position of each of the model's parameters in the gradient of the kernel
    /// ([`kernel::strain_gradient`], indexed by [`slot`]).
    pub(crate) fn core_slots(self) -> &'static [usize] {
        use slot::*;
        match self {
            Model::Eq2 => &[E1, E2, ETA2, E3, ETA3, ETA4, SIGMA_F],
            _ => &[E1, E2, ETA2, E3, ETA3, ALPHA, ETA4, K, SIGMA_F],
        }
    }
}

impl std::fmt::Display for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The CLI / JSON names ([`Model::name`]), as [`Model::from_name`] accepts them.
impl std::str::FromStr for Model {
    type Err = Error;

    fn from_str(s: &str) -> Result<Model> {
        Model::from_name(s)
    }
}

/// Check one parameter value against its kind's accepted range.
pub(crate) fn check_param(name: &str, kind: ParamKind, v: f64) -> Result<()> {
    let ok = match kind {
        ParamKind::Modulus | ParamKind::Viscosity => v.is_finite() && v > 0.0,
        ParamKind::Exponent => v.is_finite() && v > 0.0 && v <= 1.0,
        ParamKind::Rate | ParamKind::Yield => v.is_finite() && v >= 0.0,
    };
    if ok {
        return Ok(());
    }
    let what = match kind {
        ParamKind::Modulus => "a modulus must be positive and finite: accepted range (0, inf)",
        ParamKind::Viscosity => "a viscosity must be positive and finite: accepted range (0, inf)",
        ParamKind::Exponent => "the exponent of eq (3) must lie in (0, 1]",
        ParamKind::Rate => "the rate k of eq (5) must be finite and non-negative: [0, inf)",
        ParamKind::Yield => "the yield limit must be finite and non-negative: [0, inf)",
    };
    Err(Error::argument(name, format!("{what}; got {v}")))
}

/// Validated parameters of one model.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    model: Model,
    values: Vec<f64>,
}

impl Params {
    /// Parameters in the model's order ([`Model::param_names`]); every value is range-checked.
    pub fn new(model: Model, values: &[f64]) -> Result<Params> {
        let names = model.param_names();
        if values.len() != names.len() {
            return Err(Error::argument(
                "params",
                format!(
                    "model {model} takes {} parameters ({}), got {}",
                    names.len(),
                    names.join(", "),
                    values.len()
                ),
            ));
        }
        for (i, (&n, &v)) in names.iter().zip(values).enumerate() {
            check_param(n, model.param_kind(i), v)?;
        }
        Ok(Params {
            model,
            values: values.to_vec(),
        })
    }

    /// Parameters from `(name, value)` pairs: every parameter exactly once, no unknown names.
    pub fn from_pairs(model: Model, pairs: &[(&str, f64)]) -> Result<Params> {
        let names = model.param_names();
        let mut values = vec![None; names.len()];
        for &(name, v) in pairs {
            let Some(i) = model.param_index(name) else {
                return Err(Error::argument(
                    name,
                    format!(
                        "unknown parameter for model {model}; accepted: {}",
                        names.join(", ")
                    ),
                ));
            };
            if values[i].is_some() {
                return Err(Error::argument(name, "parameter given twice"));
            }
            check_param(name, model.param_kind(i), v)?;
            values[i] = Some(v);
        }
        let missing: Vec<&str> = names
            .iter()
            .zip(&values)
            .filter(|(_, v)| v.is_none())
            .map(|(n, _)| *n)
            .collect();
        if !missing.is_empty() {
            return Err(Error::argument(
                missing[0],
                format!(
                    "missing parameter(s) {} for model {model} (pass --param NAME=VALUE)",
                    missing.join(", ")
                ),
            ));
        }
        let values: Vec<f64> = values.into_iter().map(|v| v.unwrap_or(0.0)).collect();
        Params::new(model, &values)
    }

    /// The model.
    pub fn model(&self) -> Model {
        self.model
    }

    /// Values in the model's parameter order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Value of parameter `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.model.param_index(name).map(|i| self.values[i])
    }

    /// `(name, value)` pairs in the model's order.
    pub fn pairs(&self) -> Vec<(&'static str, f64)> {
        self.model
            .param_names()
            .iter()
            .copied()
            .zip(self.values.iter().copied())
            .collect()
    }

    /// The common kernel form (eq (2) is eq (7)-ode with alpha = 1 and k = 0, which is exact:
    /// `t^1 = t` and the k -> 0 limits are taken analytically).
    pub(crate) fn core(&self) -> Core {
        let v = &self.values;
        // eq (2): [E1, E2, eta2, E3, eta3, eta4, sigma_f], alpha = 1, k = 0;
        // eq (7): [E1, E2, eta2, E3, eta30, alpha, eta40, k, sigma_f]
        let (alpha, eta4, k, sigma_f) = match self.model {
            Model::Eq2 => (1.0, v[5], 0.0, v[6]),
            _ => (v[5], v[6], v[7], v[8]),
        };
        let third = match self.model {
            Model::Eq2 => Third::Stationary,
            Model::Eq7 | Model::Eq7Ode => Third::Power,
            Model::Eq7Printed => Third::Printed,
        };
        let vp = match self.model {
            Model::Eq2 => Vp::Constant,
            Model::Eq7 | Model::Eq7Printed => Vp::Eq6,
            Model::Eq7Ode => Vp::Ode,
        };
        Core {
            e1: v[0],
            e2: v[1],
            eta2: v[2],
            e3: v[3],
            eta3: v[4],
            alpha,
            eta4,
            k,
            sigma_f,
            third,
            vp,
        }
    }
}

/// Strain under constant stress `stress` applied at t = 0 (a one-stage [`StressHistory`]).
/// Unchecked: `t` must be finite and non-negative (use [`crate::creep_law::graded::response`]
/// to check it).
pub fn strain(params: &Params, stress: f64, t: f64) -> f64 {
    kernel::eval_unchecked(
        &params.core(),
        &StressHistory::constant_unchecked(stress),
        t,
    )
    .0
}

/// Strain rate under constant stress (the right-hand rate at t = 0, which is infinite for
/// the power-law Kelvin element with alpha < 1).
pub fn strain_rate(params: &Params, stress: f64, t: f64) -> f64 {
    kernel::eval_unchecked(
        &params.core(),
        &StressHistory::constant_unchecked(stress),
        t,
    )
    .1
}

//! Deterministic start values for the fit (module doc of [`crate::creep_law::fit`], "Start"):
//! a grid over the nonlinear quantities (the two Kelvin time constants, alpha, k, sigma_f)
//! and, at each grid point, the exact non-negative least-squares solve ([`super::nnls`]) for
//! the linear coefficients (the compliances 1/E1, 1/E2, 1/E3 and the viscoplastic fluidity
//! 1/eta4).

use super::Point;
use super::nnls::nnls4;
use crate::creep_law::kernel::{self, Third, Vp};
use crate::creep_law::models::{Model, Params};
use crate::error::{Error, Result};

/// A grid candidate: `(chi2, [i2, i3, i4], coefficients)` (indices into `tau2s`, `c3key`,
/// `c4key` of the [`Grid`]).
type Cand = Option<(f64, [usize; 3], [f64; 4])>;

/// Deterministic start values: grid over the nonlinear quantities with an exact non-negative
/// least-squares solve for the linear coefficients at each grid point. The best grid point
/// overall, per k value and per alpha value are returned (duplicates dropped): LM is started
/// from each.
pub(super) fn start_values(
    model: Model,
    points: &[Point<'_>],
    levels: &[f64],
    fixed: &[Option<f64>],
) -> Result<Vec<Vec<f64>>> {
    let (t_lo, t_hi) = time_range(points)?;
    let core = Params::new(model, &default_values(model))?.core();
    let grid = Grid::new(model, fixed, levels, core.third, t_lo, t_hi);
    let gram = Gram::new(points, &grid, core.vp);
    // fixed linear coefficients
    let lin_fixed = [
        grid.fx("E1").map(|e| 1.0 / e),
        grid.fx("E2").map(|e| 1.0 / e),
        grid.fx("E3").map(|e| 1.0 / e),
        grid.fx(eta4_name(model)).map(|e| 1.0 / e),
    ];
    let (best, best_k, best_a) = search(&grid, &gram, &lin_fixed);
    if best.is_none() {
        return Err(Error::argument(
            "data",
            "no start values found (the data are degenerate)",
        ));
    }
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (_, [i2, i3, i4], c) in std::iter::once(best).chain(best_k).chain(best_a).flatten() {
        let v = grid.start_from(i2, i3, i4, c);
        if !starts.contains(&v) {
            starts.push(v);
        }
    }
    Ok(starts)
}

/// The smallest positive and the largest time of the data (an error without a positive time).
fn time_range(points: &[Point<'_>]) -> Result<(f64, f64)> {
    let t_hi = points.iter().map(|p| p.t).fold(0.0, f64::max);
    let t_lo = points
        .iter()
        .map(|p| p.t)
        .filter(|&t| t > 0.0)
        .fold(f64::INFINITY, f64::min);
    if t_hi <= 0.0 || !t_lo.is_finite() {
        return Err(Error::argument(
            "times",
            "the data need at least one positive time",
        ));
    }
    Ok((t_lo, t_hi))
}

/// Name of the third element's viscosity.
fn eta3_name(model: Model) -> &'static str {
    if model == Model::Eq2 { "eta3" } else { "eta30" }
}

/// Name of the viscoplastic viscosity.
fn eta4_name(model: Model) -> &'static str {
    if model == Model::Eq2 { "eta4" } else { "eta40" }
}

/// The grid over the nonlinear quantities, a single value where the user holds them.
struct Grid<'a> {
    model: Model,
    fixed: &'a [Option<f64>],
    levels: &'a [f64],
    third: Third,
    t_hi: f64,
    /// Time constants eta2/E2 of the first Kelvin element.
    tau2s: Vec<f64>,
    /// Number of alpha values.
    n_alpha: usize,
    /// Third-element columns: `(alpha index, alpha, tau3)`, tau3 the time at which the third
    /// exponent reaches 1.
    c3key: Vec<(usize, f64, f64)>,
    /// Number of k values.
    n_k: usize,
    /// Number of sigma_f values.
    n_sf: usize,
    /// Viscoplastic columns: `(k, sigma_f)`, k-major.
    c4key: Vec<(f64, f64)>,
}

impl<'a> Grid<'a> {
    fn new(
        model: Model,
        fixed: &'a [Option<f64>],
        levels: &'a [f64],
        third: Third,
        t_lo: f64,
        t_hi: f64,
    ) -> Grid<'a> {
        let mut grid = Grid {
            model,
            fixed,
            levels,
            third,
            t_hi,
            tau2s: Vec::new(),
            n_alpha: 0,
            c3key: Vec::new(),
            n_k: 0,
            n_sf: 0,
            c4key: Vec::new(),
        };
        let taus = logspace(t_lo / 2.0, 2.0 * t_hi, 20);
        grid.tau2s = match (grid.fx("E2"), grid.fx("eta2")) {
            (Some(e), Some(eta)) => vec![eta / e],
            _ => taus.clone(),
        };
        let alphas: Vec<f64> = match (third, grid.fx("alpha")) {
            (Third::Power, None) => vec![0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.0],
            (_, Some(a)) => vec![a],
            _ => vec![1.0],
        };
        for (ia, &a) in alphas.iter().enumerate() {
            let list = match grid.tau3_fixed(a) {
                Some(t) => vec![t],
                None => taus.clone(),
            };
            for tau in list {
                grid.c3key.push((ia, a, tau));
            }
        }
        let ks = grid.k_values();
        let sfs = grid.sigma_f_values();
        for &k in &ks {
            for &sf in &sfs {
                grid.c4key.push((k, sf));
            }
        }
        (grid.n_alpha, grid.n_k, grid.n_sf) = (alphas.len(), ks.len(), sfs.len());
        grid
    }

    /// The value at which parameter `name` is held, if it is.
    fn fx(&self, name: &str) -> Option<f64> {
        self.model.param_index(name).and_then(|i| self.fixed[i])
    }

    /// tau3 where E3 and eta3/eta30 are both held (for exponent `a`).
    fn tau3_fixed(&self, a: f64) -> Option<f64> {
        let (e3, eta) = (self.fx("E3")?, self.fx(eta3_name(self.model))?);
        Some(match self.third {
            Third::Stationary => eta / e3,
            Third::Printed => eta * a / e3,
            Third::Power => libm::pow(eta * a / e3, 1.0 / a),
        })
    }

    /// The k grid: 0 for eq (2), the held value, else multiples of 1/t_max.
    fn k_values(&self) -> Vec<f64> {
        match (self.model, self.fx("k")) {
            (Model::Eq2, _) => vec![0.0],
            (_, Some(k)) => vec![k],
            _ => [0.0, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 5.0]
                .iter()
                .map(|x| x / self.t_hi)
                .collect(),
        }
    }

    /// The sigma_f grid: the held value, else 0, half the lowest positive level and quarters
    /// between successive positive levels.
    fn sigma_f_values(&self) -> Vec<f64> {
        match self.fx("sigma_f") {
            Some(s) => vec![s],
            None => {
                let pos: Vec<f64> = self.levels.iter().copied().filter(|&l| l > 0.0).collect();
                let mut v = vec![0.0, 0.5 * pos[0]];
                for w in pos.windows(2) {
                    for f in [0.25, 0.5, 0.75] {
                        v.push(w[0] + f * (w[1] - w[0]));
                    }
                }
                v
            }
        }
    }

    /// Parameter values of grid point `(i2, i3, i4)` with linear coefficients `c`; zero
    /// coefficients (active constraints) are replaced by small positive ones, held parameters
    /// keep their values.
    fn start_from(&self, i2: usize, i3: usize, i4: usize, c: [f64; 4]) -> Vec<f64> {
        let t_hi = self.t_hi;
        let csum = c[0] + c[1] + c[2];
        let floor_c = if csum > 0.0 { 1e-3 * csum } else { 1.0 };
        // A coefficient at (or rounding to) zero is an active constraint: below 1e-9 of
        // its floor its reciprocal (a modulus or viscosity) could overflow to inf, which
        // no start may hold.
        let cc = |x: f64| if x > 1e-9 * floor_c { x } else { floor_c };
        let d_floor = 1e-3 * floor_c / t_hi;
        let d = if c[3] > 1e-9 * d_floor { c[3] } else { d_floor };
        let tau2 = self.tau2s[i2];
        let (_, alpha, tau3) = self.c3key[i3];
        let (k, sf) = self.c4key[i4];
        let (e1, e2, e3) = (1.0 / cc(c[0]), 1.0 / cc(c[1]), 1.0 / cc(c[2]));
        let eta3 = match self.third {
            Third::Stationary => tau3 * e3,
            Third::Printed => tau3 * e3 / alpha,
            Third::Power => e3 * libm::pow(tau3, alpha) / alpha,
        };
        let k = if k > 0.0 { k } else { 1e-3 / t_hi };
        let sf = if sf > 0.0 {
            sf
        } else {
            1e-3 * self
                .levels
                .iter()
                .copied()
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE)
        };
        let mut v = vec![0.0; self.model.param_names().len()];
        let set = |v: &mut Vec<f64>, name: &str, x: f64| {
            if let Some(i) = self.model.param_index(name) {
                v[i] = self.fx(name).unwrap_or(x);
            }
        };
        set(&mut v, "E1", e1);
        set(&mut v, "E2", e2);
        set(&mut v, "eta2", tau2 * e2);
        set(&mut v, "E3", e3);
        set(&mut v, eta3_name(self.model), eta3);
        set(&mut v, "alpha", alpha);
        set(&mut v, eta4_name(self.model), 1.0 / d);
        set(&mut v, "k", k);
        set(&mut v, "sigma_f", sf);
        v
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Gram blocks of the weighted data `y` and the weighted unit columns: `c1` the elastic one
/// (the stress), `c2` one per tau2, `c3` one per third-element key, `c4` one per
/// viscoplastic key.
struct Gram {
    yy: f64,
    g11: f64,
    y1: f64,
    y2: Vec<f64>,
    y3: Vec<f64>,
    y4: Vec<f64>,
    g12: Vec<f64>,
    g13: Vec<f64>,
    g14: Vec<f64>,
    g22: Vec<f64>,
    g33: Vec<f64>,
    g44: Vec<f64>,
    g23: Vec<Vec<f64>>,
    g24: Vec<Vec<f64>>,
    g34: Vec<Vec<f64>>,
}

impl Gram {
    fn new(points: &[Point<'_>], grid: &Grid<'_>, vp: Vp) -> Gram {
        let col = |f: &dyn Fn(&Point<'_>) -> f64| -> Vec<f64> {
            points.iter().map(|p| p.w * f(p)).collect()
        };
        let y: Vec<f64> = points.iter().map(|p| p.w * p.y).collect();
        let c1 = col(&|p| p.history.stress_at(p.t));
        let c2: Vec<Vec<f64>> = grid
            .tau2s
            .iter()
            .map(|&tau| col(&|p| kernel::unit_kelvin_t(p.history, p.t, tau)))
            .collect();
        let c3: Vec<Vec<f64>> = grid
            .c3key
            .iter()
            .map(|&(_, a, tau)| {
                col(&|p| match grid.third {
                    Third::Power => kernel::unit_kelvin_pow(p.history, p.t, tau, a),
                    _ => kernel::unit_kelvin_t(p.history, p.t, tau),
                })
            })
            .collect();
        let c4: Vec<Vec<f64>> = grid
            .c4key
            .iter()
            .map(|&(k, sf)| col(&|p| kernel::unit_vp(vp, p.history, p.t, k, sf)))
            .collect();
        let cross = |a: &[Vec<f64>], b: &[Vec<f64>]| -> Vec<Vec<f64>> {
            a.iter()
                .map(|a| b.iter().map(|b| dot(a, b)).collect())
                .collect()
        };
        Gram {
            yy: dot(&y, &y),
            g11: dot(&c1, &c1),
            y1: dot(&y, &c1),
            y2: c2.iter().map(|c| dot(&y, c)).collect(),
            y3: c3.iter().map(|c| dot(&y, c)).collect(),
            y4: c4.iter().map(|c| dot(&y, c)).collect(),
            g12: c2.iter().map(|c| dot(&c1, c)).collect(),
            g13: c3.iter().map(|c| dot(&c1, c)).collect(),
            g14: c4.iter().map(|c| dot(&c1, c)).collect(),
            g22: c2.iter().map(|c| dot(c, c)).collect(),
            g33: c3.iter().map(|c| dot(c, c)).collect(),
            g44: c4.iter().map(|c| dot(c, c)).collect(),
            g23: cross(&c2, &c3),
            g24: cross(&c2, &c4),
            g34: cross(&c3, &c4),
        }
    }

    /// The 4 x 4 Gram matrix and right-hand side of grid point `(i2, i3, i4)`.
    fn system(&self, i2: usize, i3: usize, i4: usize) -> ([[f64; 4]; 4], [f64; 4]) {
        let g = [
            [self.g11, self.g12[i2], self.g13[i3], self.g14[i4]],
            [
                self.g12[i2],
                self.g22[i2],
                self.g23[i2][i3],
                self.g24[i2][i4],
            ],
            [
                self.g13[i3],
                self.g23[i2][i3],
                self.g33[i3],
                self.g34[i3][i4],
            ],
            [
                self.g14[i4],
                self.g24[i2][i4],
                self.g34[i3][i4],
                self.g44[i4],
            ],
        ];
        (g, [self.y1, self.y2[i2], self.y3[i3], self.y4[i4]])
    }
}

/// The best grid point overall, per k value and per alpha value (k -> 0 and alpha are where
/// single starts get trapped: in log k the curve is flat once k t << 1). With more than one
/// value of each Kelvin time constant only points with tau2 < tau3 are tried (the order the
/// report uses).
fn search(
    grid: &Grid<'_>,
    gram: &Gram,
    lin_fixed: &[Option<f64>; 4],
) -> (Cand, Vec<Cand>, Vec<Cand>) {
    let order = grid.tau2s.len() > 1 && grid.c3key.len() > 1;
    let nsf = grid.n_sf;
    let mut best: Cand = None;
    let mut best_k: Vec<Cand> = vec![None; grid.n_k];
    let mut best_a: Vec<Cand> = vec![None; grid.n_alpha];
    let better = |slot: &Cand, chi2: f64| slot.is_none_or(|(bc, _, _)| chi2 < bc);
    for (i2, &tau2) in grid.tau2s.iter().enumerate() {
        for (i3, &(ia, _, tau3)) in grid.c3key.iter().enumerate() {
            if order && tau2 >= tau3 {
                continue;
            }
            for i4 in 0..grid.c4key.len() {
                let (g, b) = gram.system(i2, i3, i4);
                if let Some((chi2, c)) = nnls4(&g, &b, gram.yy, lin_fixed) {
                    let cand = Some((chi2, [i2, i3, i4], c));
                    if better(&best, chi2) {
                        best = cand;
                    }
                    if better(&best_k[i4 / nsf], chi2) {
                        best_k[i4 / nsf] = cand;
                    }
                    if better(&best_a[ia], chi2) {
                        best_a[ia] = cand;
                    }
                }
            }
        }
    }
    (best, best_k, best_a)
}

/// Parameter values at which [`Params::core`] gives the model's element forms.
fn default_values(model: Model) -> Vec<f64> {
    match model {
        Model::Eq2 => vec![1.0; 7],
        _ => vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0],
    }
}

/// Log-spaced grid of `m` points from `lo` to `hi`.
fn logspace(lo: f64, hi: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| lo * libm::pow(hi / lo, i as f64 / (m - 1) as f64))
        .collect()
}

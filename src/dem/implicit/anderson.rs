//! Anderson acceleration of the modified-Newton iteration (Anderson 1965, *J. ACM*
//! 12(4); in the form of Walker & Ni 2011, *SIAM J. Numer. Anal.* 49(4), "Anderson
//! acceleration for fixed-point iterations", §1, with mixing parameter 1).
//!
//! The modified-Newton step is a fixed-point map `q ↦ q + g(q)`, `g = K₀⁻¹ R(q)` with
//! the factor `K₀` of an earlier tangent. Its plain iteration converges linearly, at the
//! rate of the tangent's error (the friction coupling of sliding contacts, `∂F_s/∂δ_n =
//! μ k_n t`, is not symmetric and is left out of `K₀`). With the last `m` differences
//! `ΔQ_j = q_{j+1} − q_j` and `ΔG_j = g_{j+1} − g_j`, the accelerated step is
//!
//! ```text
//! γ = argmin ‖ g_k − Σ_j γ_j ΔG_j ‖_W,     q_{k+1} = q_k + g_k − Σ_j γ_j (ΔQ_j + ΔG_j),
//! ```
//!
//! which, for a linear map, is GMRES on `K₀⁻¹ K` (Walker & Ni, §2): the iterations then
//! converge at the Krylov rate instead of the stationary one. The norm `W` weighs a
//! rotation by the body's lever squared (so that `ℓ θ` counts as a length). The least
//! squares are solved by their normal equations (at most [`DEPTH`] unknowns, a Cholesky
//! on a fixed-size array, no allocation); a history whose Gram matrix is not positive
//! definite at the relative level 1e-14 loses its oldest entries until it is.
//!
//! The map is a function of `q` only because the contacts run as a return mapping from
//! the start of the solve ([`crate::laws::linear::linear_force_return_map`]); the
//! incremental law of the explicit cycle would make `g` depend on the iterates' path.
//! The history is cleared whenever the factor is renewed (then `g` is another map).

// Index loops over the small dense systems read more clearly than iterator chains.
#![allow(clippy::needless_range_loop)]

/// How many differences are kept.
pub(crate) const DEPTH: usize = 8;

/// The history of one solve.
#[derive(Clone, Debug, Default)]
pub(crate) struct Anderson {
    /// `ΔQ_j`, a ring of `DEPTH` buffers.
    dq: Vec<Vec<f64>>,
    /// `ΔG_j`, alongside.
    dg: Vec<Vec<f64>>,
    /// Entries in the ring.
    len: usize,
    /// Where the next entry goes.
    head: usize,
    /// `g` of the last iterate, and the step taken from it.
    g_prev: Vec<f64>,
    step_prev: Vec<f64>,
    has_prev: bool,
}

impl Anderson {
    /// Forget the history (a new solve, or a renewed factor), for vectors of length `n`.
    pub fn reset(&mut self, n: usize) {
        if self.dq.len() != DEPTH {
            self.dq = vec![Vec::new(); DEPTH];
            self.dg = vec![Vec::new(); DEPTH];
        }
        for v in self.dq.iter_mut().chain(self.dg.iter_mut()) {
            v.resize(n, 0.0);
        }
        self.g_prev.resize(n, 0.0);
        self.step_prev.resize(n, 0.0);
        self.len = 0;
        self.head = 0;
        self.has_prev = false;
    }

    /// Turn `g` (the plain step `K₀⁻¹ R` at the current iterate) into the accelerated
    /// step, in place; `w` is the weight of each entry (module doc).
    pub fn step(&mut self, g: &mut [f64], w: &[f64]) {
        let n = g.len();
        if self.has_prev {
            let h = self.head;
            for i in 0..n {
                self.dg[h][i] = g[i] - self.g_prev[i];
                self.dq[h][i] = self.step_prev[i];
            }
            self.head = (h + 1) % DEPTH;
            self.len = (self.len + 1).min(DEPTH);
        }
        self.g_prev.copy_from_slice(g);
        let gamma = self.coefficients(g, w);
        for (k, &c) in gamma.iter().enumerate().take(self.len) {
            if c == 0.0 {
                continue;
            }
            let j = self.slot(k);
            let (dq, dg) = (&self.dq[j], &self.dg[j]);
            for i in 0..n {
                g[i] -= c * (dq[i] + dg[i]);
            }
        }
        self.step_prev.copy_from_slice(g);
        self.has_prev = true;
    }

    /// The ring slot of the `k`-th newest entry (0 the newest).
    fn slot(&self, k: usize) -> usize {
        (self.head + DEPTH - 1 - k) % DEPTH
    }

    /// The least-squares coefficients over the newest `len` entries (module doc); the
    /// oldest are dropped until the Gram matrix factors.
    fn coefficients(&mut self, g: &[f64], w: &[f64]) -> [f64; DEPTH] {
        let mut gamma = [0.0; DEPTH];
        let m = self.len;
        if m == 0 {
            return gamma;
        }
        let mut a = [[0.0; DEPTH]; DEPTH];
        let mut b = [0.0; DEPTH];
        for p in 0..m {
            let dp = &self.dg[self.slot(p)];
            for q in 0..=p {
                let dqv = &self.dg[self.slot(q)];
                let s: f64 = (0..g.len()).map(|i| w[i] * dp[i] * dqv[i]).sum();
                a[p][q] = s;
                a[q][p] = s;
            }
            b[p] = (0..g.len()).map(|i| w[i] * dp[i] * g[i]).sum();
        }
        let mut used = m;
        while used > 0 {
            if let Some(x) = cholesky_solve(&a, &b, used) {
                gamma[..used].copy_from_slice(&x[..used]);
                break;
            }
            used -= 1;
        }
        self.len = used;
        gamma
    }
}

/// Solve the leading `m × m` block of `a x = b` by Cholesky; `None` when a pivot falls
/// below 1e-14 of its diagonal entry (the history is then nearly dependent).
fn cholesky_solve(a: &[[f64; DEPTH]; DEPTH], b: &[f64; DEPTH], m: usize) -> Option<[f64; DEPTH]> {
    let mut l = [[0.0; DEPTH]; DEPTH];
    for i in 0..m {
        for j in 0..=i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s.is_nan() || s <= 1e-14 * a[i][i] {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; DEPTH];
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; DEPTH];
    for i in (0..m).rev() {
        let mut s = y[i];
        for k in i + 1..m {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a linear map with a wrong preconditioner, the accelerated iteration reaches
    /// the fixed point in at most n + 1 steps (GMRES's finite termination, Walker & Ni
    /// §2), where the plain iteration, at the rate 0.9, is still far from it.
    #[test]
    fn linear_map_converges_like_gmres() {
        // K = diag(1..4) + coupling; K0 = 1.1 * diag(K): plain rate about 0.9.
        let k = [
            [1.0, 0.3, 0.0, 0.0],
            [0.0, 2.0, 0.5, 0.0],
            [0.0, 0.0, 3.0, 0.7],
            [0.2, 0.0, 0.0, 4.0],
        ];
        let f = [1.0, -2.0, 0.5, 3.0];
        let g_of = |q: &[f64; 4]| {
            let mut g = [0.0; 4];
            for i in 0..4 {
                let r = f[i] - (0..4).map(|j| k[i][j] * q[j]).sum::<f64>();
                g[i] = r / (1.1 * k[i][i]) * 0.15;
            }
            g
        };
        let w = [1.0; 4];
        let mut acc = Anderson::default();
        acc.reset(4);
        let mut q = [0.0; 4];
        for _ in 0..6 {
            let mut g = g_of(&q);
            acc.step(&mut g, &w);
            for i in 0..4 {
                q[i] += g[i];
            }
        }
        let r = g_of(&q);
        let res: f64 = r.iter().map(|x| x.abs()).sum();
        assert!(res < 1e-10, "accelerated residual {res}");
        let mut p = [0.0; 4];
        for _ in 0..6 {
            let g = g_of(&p);
            for i in 0..4 {
                p[i] += g[i];
            }
        }
        let plain: f64 = g_of(&p).iter().map(|x| x.abs()).sum();
        assert!(plain > 1e-3, "plain residual {plain}");
    }
}

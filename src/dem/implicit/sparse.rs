//! The stiffness as a scalar sparse matrix and its Cholesky factor (faer's sparse
//! `LLᵀ`, with its fill-reducing AMD ordering; faer is built without threads here, so
//! the factor is sequential and bitwise repeatable).

use super::assemble::Blocks;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::LltError;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Side};
use std::borrow::Cow;

/// The matrix of a factorisation, as a checkpoint keeps it ([`Factor::inputs`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct FactorInputs<'a> {
    n: usize,
    col_ptr: Cow<'a, [usize]>,
    row_idx: Cow<'a, [usize]>,
    val: Cow<'a, [f64]>,
    symbolic_keys: Cow<'a, [(u32, u32)]>,
}

/// The lower triangle in compressed columns, and the factor of the last matrix.
#[derive(Clone, Debug, Default)]
pub(crate) struct Factor {
    /// Order.
    pub n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    val: Vec<f64>,
    /// The block keys the symbolic factor was made for.
    symbolic_keys: Vec<(u32, u32)>,
    symbolic: Option<SymbolicLlt<usize>>,
    numeric: Option<Llt<usize, f64>>,
    /// Symbolic analyses made (the cache misses).
    pub analyses: u64,
}

impl Factor {
    /// Expand `blocks` to scalars (degrees of freedom in `pinned`, one bit per entry of
    /// the body's six, get a unit row and column scaled by `pin_value`), raise every
    /// other diagonal entry by the relative `shift`, and factor.
    pub fn factor(
        &mut self,
        blocks: &Blocks,
        pinned: &[u8],
        pin_value: f64,
        shift: f64,
    ) -> Result<(), LltError> {
        let nb = pinned.len();
        self.n = 6 * nb;
        self.col_ptr.clear();
        self.row_idx.clear();
        self.val.clear();
        self.col_ptr.push(0);
        let mut first = 0usize;
        for col in 0..nb {
            let mut last = first;
            while last < blocks.keys.len() && blocks.keys[last].0 as usize == col {
                last += 1;
            }
            for jc in 0..6 {
                let cpin = pinned[col] & (1 << jc) != 0;
                for k in first..last {
                    let row = blocks.keys[k].1 as usize;
                    let start = if row == col { jc } else { 0 };
                    for ic in start..6 {
                        let rpin = pinned[row] & (1 << ic) != 0;
                        let diag = row == col && ic == jc;
                        let v = if diag && cpin {
                            pin_value
                        } else if cpin || rpin {
                            0.0
                        } else if diag {
                            blocks.vals[k][ic][jc] * (1.0 + shift)
                        } else {
                            blocks.vals[k][ic][jc]
                        };
                        self.row_idx.push(6 * row + ic);
                        self.val.push(v);
                    }
                }
                self.col_ptr.push(self.row_idx.len());
            }
            first = last;
        }
        self.factor_expanded(&blocks.keys)
    }

    /// Factor the expanded matrix held (`col_ptr`, `row_idx`, `val`), analysing its
    /// pattern again unless it is that of `keys`' last analysis.
    fn factor_expanded(&mut self, keys: &[(u32, u32)]) -> Result<(), LltError> {
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        if self.symbolic.is_none() || self.symbolic_keys != keys {
            self.symbolic =
                Some(SymbolicLlt::try_new(sym, Side::Lower).map_err(LltError::Generic)?);
            self.symbolic_keys.clear();
            self.symbolic_keys.extend_from_slice(keys);
            self.analyses += 1;
        }
        let mat = SparseColMatRef::new(sym, &self.val);
        self.numeric = None;
        let symbolic = self.symbolic.clone().expect("analysed");
        self.numeric = Some(Llt::try_new_with_symbolic(symbolic, mat, Side::Lower)?);
        Ok(())
    }

    /// Is there a factor of order `n`?
    pub fn fits(&self, n: usize) -> bool {
        self.numeric.is_some() && self.n == n
    }

    /// The matrix of the last factorisation, for a checkpoint (`None`: no factor).
    pub fn inputs(&self) -> Option<FactorInputs<'_>> {
        self.numeric.as_ref()?;
        Some(FactorInputs {
            n: self.n,
            col_ptr: Cow::Borrowed(&self.col_ptr),
            row_idx: Cow::Borrowed(&self.row_idx),
            val: Cow::Borrowed(&self.val),
            symbolic_keys: Cow::Borrowed(&self.symbolic_keys),
        })
    }

    /// Factor the matrix of a checkpoint again: the same numbers as the factor it was
    /// taken from (the analysis and the factorisation are deterministic functions of
    /// the pattern and the values).
    pub fn restore(&mut self, f: &FactorInputs<'_>) -> Result<(), LltError> {
        self.n = f.n;
        self.col_ptr = f.col_ptr.to_vec();
        self.row_idx = f.row_idx.to_vec();
        self.val = f.val.to_vec();
        self.symbolic = None;
        self.factor_expanded(&f.symbolic_keys)
    }

    /// Solve `K x = b` in place with the last factor.
    pub fn solve(&self, b: &mut [f64]) {
        let llt = self.numeric.as_ref().expect("factored");
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs);
    }
}

//! The Hessian's sparsity pattern (3x3 blocks) and its sparse Cholesky factorisation (faer).
//!
//! The pattern depends only on the network's topology, so it and the symbolic analysis
//! (the fill-reducing ordering) are computed once per network and reused by every Newton
//! iteration and every warm-started solve.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use nalgebra::{Matrix3, Vector3};

use crate::energy::{ContactCurvature, End, HessianSink, System};

/// Upper-triangular block pattern of the Hessian and a reusable Cholesky factorisation.
///
/// Values are assembled in a block layout (3x3 blocks, CSC by node), then scattered into
/// the pattern permuted once by AMD, which faer factorises with the identity ordering: no
/// permutation or index check is repeated per factorisation.
pub struct SparseHessian {
    n: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    /// Value offsets of every scalar entry's column start, per block column.
    diag_offset: Vec<usize>,
    /// For each element between two free nodes: (higher free index, offset of the
    /// off-diagonal block within that node's columns); `None` otherwise.
    element_block: Vec<Option<(usize, usize)>>,
    /// Values of the upper triangle, in CSC order.
    pub values: Vec<f64>,
    symbolic: SymbolicCholesky<u32>,
    /// The permuted upper triangle: column pointers, row indices, values.
    perm_col_ptr: Vec<u32>,
    perm_row_idx: Vec<u32>,
    perm_values: Vec<f64>,
    /// Position in `perm_values` of each entry of `values`.
    scatter: Vec<usize>,
    /// Fill-reducing permutation: new index -> original degree of freedom.
    perm_fwd: Vec<usize>,
    l_values: Vec<f64>,
    factor_mem: MemBuffer,
    solve_mem: MemBuffer,
    flat: Vec<f64>,
    factorized: bool,
}

impl SparseHessian {
    /// Builds the pattern of `system` and its symbolic factorisation.
    pub fn new(system: &System) -> SparseHessian {
        let n = system.n_free();
        let mut lower: Vec<Vec<usize>> = vec![Vec::new(); n];
        for el in &system.elements {
            if let (End::Free(i), End::Free(j)) = (el.a, el.b) {
                let (lo, hi) = if i < j { (i, j) } else { (j, i) };
                if lo != hi {
                    lower[hi].push(lo);
                }
            }
        }
        for l in &mut lower {
            l.sort_unstable();
            l.dedup();
        }
        let mut col_ptr = Vec::with_capacity(3 * n + 1);
        let mut row_idx = Vec::new();
        let mut diag_offset = vec![0; n];
        col_ptr.push(0u32);
        for (jb, low) in lower.iter().enumerate() {
            for q in 0..3 {
                for &ib in low {
                    for p in 0..3 {
                        row_idx.push((3 * ib + p) as u32);
                    }
                }
                if q == 0 {
                    diag_offset[jb] = row_idx.len();
                }
                for p in 0..=q {
                    row_idx.push((3 * jb + p) as u32);
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        let element_block = system
            .elements
            .iter()
            .map(|el| match (el.a, el.b) {
                (End::Free(i), End::Free(j)) if i != j => {
                    let (lo, hi) = if i < j { (i, j) } else { (j, i) };
                    let pos = lower[hi].binary_search(&lo).expect("in pattern");
                    Some((hi, 3 * pos))
                }
                _ => None,
            })
            .collect();
        let dim = 3 * n;
        // AMD once on the block pattern, then the pattern permuted by it.
        let (perm_fwd, perm_inv): (Vec<usize>, Vec<usize>) = {
            let pattern = SymbolicSparseColMatRef::new_checked(dim, dim, &col_ptr, None, &row_idx);
            let amd = factorize_symbolic_cholesky(
                pattern,
                Side::Upper,
                SymmetricOrdering::Amd,
                CholeskySymbolicParams::default(),
            )
            .expect("symbolic analysis of a valid pattern");
            match amd.perm() {
                Some(p) => {
                    let (fwd, inv) = p.arrays();
                    (
                        fwd.iter().map(|&i| i as usize).collect(),
                        inv.iter().map(|&i| i as usize).collect(),
                    )
                }
                None => ((0..dim).collect(), (0..dim).collect()),
            }
        };
        let mut entries: Vec<(u32, u32, usize)> = Vec::with_capacity(row_idx.len());
        for c in 0..dim {
            for k in col_ptr[c] as usize..col_ptr[c + 1] as usize {
                let (a, b) = (perm_inv[row_idx[k] as usize], perm_inv[c]);
                entries.push((a.max(b) as u32, a.min(b) as u32, k));
            }
        }
        entries.sort_unstable();
        let mut perm_col_ptr = vec![0u32; dim + 1];
        let mut perm_row_idx = Vec::with_capacity(entries.len());
        let mut scatter = vec![0; entries.len()];
        for (pos, &(c, r, k)) in entries.iter().enumerate() {
            perm_col_ptr[c as usize + 1] += 1;
            perm_row_idx.push(r);
            scatter[k] = pos;
        }
        for c in 0..dim {
            perm_col_ptr[c + 1] += perm_col_ptr[c];
        }
        let symbolic = factorize_symbolic_cholesky(
            SymbolicSparseColMatRef::new_checked(dim, dim, &perm_col_ptr, None, &perm_row_idx),
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams::default(),
        )
        .expect("symbolic analysis of a valid pattern");
        let l_values = vec![0.0; symbolic.len_val()];
        let factor_mem = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let solve_mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let nnz = row_idx.len();
        SparseHessian {
            n,
            col_ptr,
            row_idx,
            diag_offset,
            element_block,
            values: vec![0.0; nnz],
            symbolic,
            perm_col_ptr,
            perm_row_idx,
            perm_values: vec![0.0; nnz],
            scatter,
            perm_fwd,
            l_values,
            factor_mem,
            solve_mem,
            flat: Vec::with_capacity(3 * n),
            factorized: false,
        }
    }

    /// Number of stored entries of the upper triangle.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Number of entries in the factor L.
    pub fn factor_nnz(&self) -> usize {
        self.l_values.len()
    }

    #[inline]
    fn diag_entry(&self, jb: usize, p: usize, q: usize) -> usize {
        // Column 3jb+q starts at col_ptr[3jb+q]; its diagonal block rows follow the
        // off-diagonal rows, whose count is the same (3 x neighbours) in all three columns.
        let col = 3 * jb + q;
        let off_rows = self.diag_offset[jb] - self.col_ptr[3 * jb] as usize;
        self.col_ptr[col] as usize + off_rows + p
    }

    fn add_diag(&mut self, jb: usize, h: &Matrix3<f64>) {
        for q in 0..3 {
            for p in 0..=q {
                let k = self.diag_entry(jb, p, q);
                self.values[k] += h[(p, q)];
            }
        }
    }

    /// Assembles the Hessian of `system` at `x`.
    pub fn assemble(
        &mut self,
        system: &System,
        x: &[nalgebra::Point3<f64>],
        contact: ContactCurvature,
        slack_coupling: f64,
    ) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
        let mut sink = Assembler { h: self, system };
        system.hessian_blocks(x, contact, slack_coupling, &mut sink);
    }

    /// Adds `shift` to every diagonal entry of the assembled matrix.
    pub fn add_to_diagonal(&mut self, shift: f64) {
        for jb in 0..self.n {
            for p in 0..3 {
                let k = self.diag_entry(jb, p, p);
                self.values[k] += shift;
            }
        }
    }

    /// Largest diagonal entry of the assembled matrix.
    pub fn max_diagonal(&self) -> f64 {
        (0..self.n)
            .flat_map(|jb| (0..3).map(move |p| (jb, p)))
            .map(|(jb, p)| self.values[self.diag_entry(jb, p, p)])
            .fold(0.0, f64::max)
    }

    /// Factorises the assembled matrix by Cholesky (L L^T). Returns `false` if the matrix is
    /// not positive definite (a pivot was not positive): the caller then shifts the diagonal
    /// and tries again (Nocedal and Wright, Alg. 3.3). The failure is the test of
    /// definiteness, which is why this is Cholesky and not LDL^T.
    pub fn factorize(&mut self) -> bool {
        for (&pos, &v) in self.scatter.iter().zip(&self.values) {
            self.perm_values[pos] = v;
        }
        let dim = 3 * self.n;
        // SAFETY: these arrays passed `new_checked` when they were built and are never
        // changed afterwards.
        let pattern = unsafe {
            SymbolicSparseColMatRef::new_unchecked(
                dim,
                dim,
                &self.perm_col_ptr,
                None,
                &self.perm_row_idx,
            )
        };
        let mat = SparseColMatRef::new(pattern, &self.perm_values);
        let ok = self
            .symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                mat,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.factor_mem),
                Default::default(),
            )
            .is_ok();
        self.factorized = ok;
        ok
    }

    /// Solves H p = rhs in place with the last factorisation.
    pub fn solve(&mut self, rhs: &mut [Vector3<f64>]) {
        assert!(self.factorized, "solve after a successful factorisation");
        let dim = 3 * self.n;
        self.flat.clear();
        self.flat
            .extend(self.perm_fwd.iter().map(|&old| rhs[old / 3][old % 3]));
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.flat, dim, 1),
            Par::Seq,
            MemStack::new(&mut self.solve_mem),
        );
        for (&old, &v) in self.perm_fwd.iter().zip(&self.flat) {
            rhs[old / 3][old % 3] = v;
        }
    }
}

struct Assembler<'a> {
    h: &'a mut SparseHessian,
    system: &'a System,
}

impl HessianSink for Assembler<'_> {
    fn element(&mut self, idx: usize, k: &Matrix3<f64>) {
        let el = &self.system.elements[idx];
        if let End::Free(i) = el.a {
            self.h.add_diag(i, k);
        }
        if let End::Free(j) = el.b {
            self.h.add_diag(j, k);
        }
        if let Some((hi, base)) = self.h.element_block[idx] {
            for q in 0..3 {
                let start = self.h.col_ptr[3 * hi + q] as usize + base;
                for p in 0..3 {
                    self.h.values[start + p] -= k[(p, q)];
                }
            }
        }
    }

    fn diagonal(&mut self, node: usize, h: &Matrix3<f64>) {
        self.h.add_diag(node, h);
    }
}

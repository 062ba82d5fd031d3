//! Sparse symmetric matrices and their factorization (faer), two-phase:
//! [`SparsePattern`] + [`SymbolicFactor`] once, [`NumericFactor::factor`] per Newton iteration.
//!
//! Storage: upper triangle (row ≤ column), compressed sparse columns, rows sorted.
//! Factorization: faer's sparse Cholesky `LLᵀ`; if the matrix is not positive definite the
//! same symbolic structure is used for an `LDLᵀ` factorization (no pivoting), which handles
//! the indefinite shifted matrices of the eigen-solver and mildly indefinite tangents.
//! Fill-reducing orderings: faer's AMD, or the nested dissection of [`nested_dissection`].

use crate::error::{FeError, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::sync::Arc;

/// Sparsity pattern of a symmetric matrix (upper triangle, CSC, sorted rows).
#[derive(Clone, Debug)]
pub struct SparsePattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
}

impl SparsePattern {
    /// Builds the pattern from groups of coupled equations (all pairs in each group couple)
    /// plus extra pairs; the diagonal is always present.
    pub fn from_groups<'a>(n: usize, groups: impl Iterator<Item = &'a [usize]>, extra: &[(usize, usize)]) -> Self {
        let mut cols: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        for g in groups {
            for &a in g {
                for &b in g {
                    if a <= b {
                        cols[b].push(a);
                    }
                }
            }
        }
        for &(a, b) in extra {
            let (i, j) = (a.min(b), a.max(b));
            cols[j].push(i);
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for c in cols.iter_mut() {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        Self { n, col_ptr, row_idx }
    }

    /// Number of stored entries (upper triangle).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry `(i, j)` (any order) in the value array.
    #[inline]
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        let s = self.col_ptr[c];
        let e = self.col_ptr[c + 1];
        self.row_idx[s..e].binary_search(&r).ok().map(|k| s + k)
    }

    /// True when every pair is present.
    pub fn contains_all(&self, pairs: &[(usize, usize)]) -> bool {
        pairs.iter().all(|&(a, b)| self.position(a, b).is_some())
    }

    /// Adjacency lists (without the diagonal) of the graph of the matrix.
    pub fn adjacency(&self) -> Vec<Vec<usize>> {
        let mut adj = vec![Vec::new(); self.n];
        for j in 0..self.n {
            for &i in &self.row_idx[self.col_ptr[j]..self.col_ptr[j + 1]] {
                if i != j {
                    adj[i].push(j);
                    adj[j].push(i);
                }
            }
        }
        adj
    }
}

/// Symmetric sparse matrix, upper triangle stored.
#[derive(Clone, Debug)]
pub struct SymMatrix {
    pub pattern: Arc<SparsePattern>,
    pub values: Vec<f64>,
}

impl SymMatrix {
    pub fn zeros(pattern: Arc<SparsePattern>) -> Self {
        let nnz = pattern.nnz();
        Self {
            pattern,
            values: vec![0.0; nnz],
        }
    }

    pub fn n(&self) -> usize {
        self.pattern.n
    }

    pub fn fill_zero(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds `v` to entry `(i, j)`; for `i ≠ j` call once per unordered pair of the upper
    /// triangle (the caller adds only `i ≤ j` of a symmetric element matrix).
    /// Returns false when the entry is not in the pattern.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) -> bool {
        match self.pattern.position(i, j) {
            Some(p) => {
                self.values[p] += v;
                true
            }
            None => false,
        }
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        let p = &self.pattern;
        for j in 0..p.n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                let a = self.values[k];
                y[i] += a * x[j];
                if i != j {
                    y[j] += a * x[i];
                }
            }
        }
    }

    /// `self += c · other` (same pattern).
    pub fn axpy(&mut self, c: f64, other: &SymMatrix) {
        debug_assert!(Arc::ptr_eq(&self.pattern, &other.pattern) || self.values.len() == other.values.len());
        for (a, b) in self.values.iter_mut().zip(&other.values) {
            *a += c * b;
        }
    }

    /// Entry `(i, j)` (0 when not stored).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.pattern.position(i, j).map(|p| self.values[p]).unwrap_or(0.0)
    }
}

/// Fill-reducing ordering.
#[derive(Clone, Debug, Default)]
pub enum Ordering {
    /// faer's approximate minimum degree.
    #[default]
    Amd,
    /// Nested dissection computed on the matrix graph ([`nested_dissection`]).
    NestedDissection,
    /// A user permutation (`perm[new] = old`).
    Custom(Vec<usize>),
}

/// A general (non-symmetric) sparse matrix on a symmetric pattern: `upper` holds `D_ij` for
/// i ≤ j at (i, j), `lower` holds `D_ji` for i < j at (i, j) (its diagonal stays zero).
#[derive(Clone, Debug)]
pub struct SplitMatrix {
    pub upper: SymMatrix,
    pub lower: SymMatrix,
}

impl SplitMatrix {
    pub fn zeros(pattern: Arc<SparsePattern>) -> Self {
        Self {
            upper: SymMatrix::zeros(pattern.clone()),
            lower: SymMatrix::zeros(pattern),
        }
    }

    pub fn fill_zero(&mut self) {
        self.upper.fill_zero();
        self.lower.fill_zero();
    }

    /// True when every entry is zero.
    pub fn is_zero(&self) -> bool {
        self.upper.values.iter().chain(&self.lower.values).all(|&v| v == 0.0)
    }

    /// Adds `v` to entry `(i, j)`; false when it is not in the pattern.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) -> bool {
        if i <= j {
            self.upper.add(i, j, v)
        } else {
            self.lower.add(j, i, v)
        }
    }

    /// `y += D x`.
    pub fn add_mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let p = &self.upper.pattern;
        for j in 0..p.n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                y[i] += self.upper.values[k] * x[j];
                if i != j {
                    y[j] += self.lower.values[k] * x[i];
                }
            }
        }
    }
}

/// Symbolic Cholesky factorization (computed once per sparsity pattern).
pub struct SymbolicFactor {
    pub pattern: Arc<SparsePattern>,
    symbolic: SymbolicCholesky<usize>,
}

impl SymbolicFactor {
    pub fn new(pattern: Arc<SparsePattern>, ordering: &Ordering) -> Result<Self> {
        let n = pattern.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let perm_storage;
        let ord = match ordering {
            Ordering::Amd => SymmetricOrdering::Amd,
            Ordering::NestedDissection | Ordering::Custom(_) => {
                let fwd = match ordering {
                    Ordering::Custom(p) => p.clone(),
                    _ => nested_dissection(&pattern.adjacency(), 64),
                };
                if fwd.len() != n {
                    return Err(FeError::LinearSolver(format!(
                        "ordering has length {} for a {n}×{n} matrix",
                        fwd.len()
                    )));
                }
                let mut inv = vec![usize::MAX; n];
                for (i, &p) in fwd.iter().enumerate() {
                    if p >= n || inv[p] != usize::MAX {
                        return Err(FeError::LinearSolver("ordering is not a permutation".into()));
                    }
                    inv[p] = i;
                }
                perm_storage = (fwd, inv);
                SymmetricOrdering::Custom(PermRef::new_checked(&perm_storage.0, &perm_storage.1, n))
            }
        };
        let symbolic = factorize_symbolic_cholesky(sym, Side::Upper, ord, CholeskySymbolicParams::default())
            .map_err(|e| symbolic_error(e, "symbolic Cholesky factorization", n))?;
        Ok(Self { pattern, symbolic })
    }

    /// Number of stored entries in the factor L.
    pub fn factor_nnz(&self) -> usize {
        self.symbolic.len_val()
    }
}

/// Numeric factorization with its own scratch memory, reused across iterations.
pub struct NumericFactor {
    values: Vec<f64>,
    buffer: MemBuffer,
    solve_buffer: MemBuffer,
    kind: FactorKind,
    /// Equation (original numbering) of the first non-positive pivot when `LLᵀ` failed.
    llt_pivot: Option<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FactorKind {
    None,
    Llt,
    Ldlt,
}

impl NumericFactor {
    pub fn new(sym: &SymbolicFactor) -> Self {
        let par = Par::Seq;
        let req_llt = sym
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let req_ldlt = sym
            .symbolic
            .factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
        let req = req_llt.or(req_ldlt);
        Self {
            values: vec![0.0; sym.symbolic.len_val()],
            buffer: MemBuffer::new(req),
            solve_buffer: MemBuffer::new(sym.symbolic.solve_in_place_scratch::<f64>(1, par)),
            kind: FactorKind::None,
            llt_pivot: None,
        }
    }

    /// Equation of the first non-positive pivot of the last factorization that fell back to
    /// `LDLᵀ` (None when the last factorization was `LLᵀ`).
    pub fn non_positive_pivot(&self) -> Option<usize> {
        if self.kind == FactorKind::Ldlt || self.kind == FactorKind::None {
            self.llt_pivot
        } else {
            None
        }
    }

    /// Kind of the last successful factorization.
    pub fn kind(&self) -> FactorKind {
        self.kind
    }

    /// Factorizes `a` (same pattern as the symbolic factor): `LLᵀ`, or `LDLᵀ` if `a` is not
    /// positive definite (or when `allow_indefinite_only` asks for it directly).
    pub fn factor(&mut self, sym: &SymbolicFactor, a: &SymMatrix, indefinite: bool) -> Result<()> {
        let n = a.n();
        let p = &a.pattern;
        let s = SymbolicSparseColMatRef::new_checked(n, n, &p.col_ptr, None, &p.row_idx);
        let mat = SparseColMatRef::new(s, &a.values);
        let par = Par::Seq;
        if self.values.len() != sym.symbolic.len_val() {
            self.values.resize(sym.symbolic.len_val(), 0.0);
        }
        if !indefinite {
            let r = sym.symbolic.factorize_numeric_llt::<f64>(
                &mut self.values,
                mat,
                Side::Upper,
                LltRegularization::default(),
                par,
                MemStack::new(&mut self.buffer),
                Default::default(),
            );
            match r {
                Ok(_) => {
                    self.kind = FactorKind::Llt;
                    self.llt_pivot = None;
                    return Ok(());
                }
                Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
                    // faer 0.24 counts the failing column from 1 in its simplicial factor and
                    // from 0 in its supernodal one
                    let k = match sym.symbolic.raw() {
                        faer::sparse::linalg::cholesky::SymbolicCholeskyRaw::Simplicial(_) => index.saturating_sub(1),
                        faer::sparse::linalg::cholesky::SymbolicCholeskyRaw::Supernodal(_) => index,
                    }
                    .min(n.saturating_sub(1));
                    self.llt_pivot = Some(match sym.symbolic.perm() {
                        Some(p) => p.arrays().0[k],
                        None => k,
                    });
                }
            }
        }
        let r = sym.symbolic.factorize_numeric_ldlt::<f64>(
            &mut self.values,
            mat,
            Side::Upper,
            LdltRegularization::default(),
            par,
            MemStack::new(&mut self.buffer),
            Default::default(),
        );
        match r {
            Ok(_) => {
                self.kind = FactorKind::Ldlt;
                Ok(())
            }
            Err(e) => {
                self.kind = FactorKind::None;
                Err(FeError::LinearSolver(format!(
                    "the tangent matrix ({n} equations) is singular ({e:?}); check the boundary conditions (rigid-body modes) and the contact penalties"
                )))
            }
        }
    }

    /// Solves `A x = b` in place.
    pub fn solve_in_place(&mut self, sym: &SymbolicFactor, b: &mut [f64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let stack = MemStack::new(&mut self.solve_buffer);
        match self.kind {
            FactorKind::Llt => faer::sparse::linalg::cholesky::LltRef::<usize, f64>::new(&sym.symbolic, &self.values)
                .solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack),
            FactorKind::Ldlt => faer::sparse::linalg::cholesky::LdltRef::<usize, f64>::new(&sym.symbolic, &self.values)
                .solve_in_place_with_conj(Conj::No, rhs, Par::Seq, stack),
            FactorKind::None => panic!("solve_in_place called without a factorization"),
        }
    }

    /// Bytes held by the factor values.
    pub fn bytes(&self) -> usize {
        self.values.len() * 8
    }
}

/// Sparse LU of a general matrix `A = K + D` (`K` a [`SymMatrix`], `D` a [`SplitMatrix`] on
/// the same symmetric pattern), two-phase as the Cholesky factor: the full (both triangles)
/// CSC pattern, the maps from the upper pattern to it and faer's symbolic LU (COLAMD column
/// ordering) once per pattern; values and the numeric LU (partial pivoting) per iteration.
/// For the non-symmetric consistent tangents of non-associative or hardening soils, where a
/// Krylov solve preconditioned by a symmetric factor can stagnate.
pub struct GeneralLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Full-pattern position of the upper entry `k = (i, j)`, `i ≤ j`.
    pos_upper: Vec<usize>,
    /// Full-pattern position of its transpose `(j, i)` (`usize::MAX` on the diagonal).
    pos_lower: Vec<usize>,
    values: Vec<f64>,
    symbolic: faer::sparse::linalg::lu::SymbolicLu<usize>,
    numeric: faer::sparse::linalg::lu::NumericLu<usize, f64>,
    buffer: MemBuffer,
    solve_buffer: MemBuffer,
    factored: bool,
}

impl GeneralLu {
    /// Symbolic phase for the symmetric pattern `p` (upper triangle).
    pub fn new(p: &SparsePattern) -> Result<Self> {
        let n = p.n;
        let mut count = vec![0usize; n];
        for j in 0..n {
            for k in p.col_ptr[j]..p.col_ptr[j + 1] {
                let i = p.row_idx[k];
                count[j] += 1;
                if i != j {
                    count[i] += 1;
                }
            }
        }
        let mut col_ptr = vec![0usize; n + 1];
        for j in 0..n {
            col_ptr[j + 1] = col_ptr[j] + count[j];
        }
        let nnz = col_ptr[n];
        let mut row_idx = vec![0usize; nnz];
        let mut next = col_ptr[..n].to_vec();
        let mut pos_upper = vec![0usize; p.nnz()];
        let mut pos_lower = vec![usize::MAX; p.nnz()];
        // column j: first its upper rows i ≤ j (sorted), then the rows c > j of the upper
        // entries (j, c), taken in increasing c: every column ends sorted
        for j in 0..n {
            let (lo, hi) = (p.col_ptr[j], p.col_ptr[j + 1]);
            for (pu, &r) in pos_upper[lo..hi].iter_mut().zip(&p.row_idx[lo..hi]) {
                row_idx[next[j]] = r;
                *pu = next[j];
                next[j] += 1;
            }
        }
        for c in 0..n {
            let (lo, hi) = (p.col_ptr[c], p.col_ptr[c + 1]);
            for (pl, &i) in pos_lower[lo..hi].iter_mut().zip(&p.row_idx[lo..hi]) {
                if i != c {
                    row_idx[next[i]] = c;
                    *pl = next[i];
                    next[i] += 1;
                }
            }
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = faer::sparse::linalg::lu::factorize_symbolic_lu(sym, Default::default())
            .map_err(|e| symbolic_error(e, "symbolic LU", n))?;
        let par = Par::Seq;
        let buffer = MemBuffer::new(symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default()));
        let solve_buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, par));
        Ok(Self {
            n,
            col_ptr,
            row_idx,
            pos_upper,
            pos_lower,
            values: vec![0.0; nnz],
            symbolic,
            numeric: faer::sparse::linalg::lu::NumericLu::new(),
            buffer,
            solve_buffer,
            factored: false,
        })
    }

    /// Numeric phase: factorizes `k + d` (both on the pattern given to [`Self::new`]).
    pub fn factor(&mut self, k: &SymMatrix, d: &SplitMatrix) -> Result<()> {
        for (e, &kv) in k.values.iter().enumerate() {
            self.values[self.pos_upper[e]] = kv + d.upper.values[e];
            let pl = self.pos_lower[e];
            if pl != usize::MAX {
                self.values[pl] = kv + d.lower.values[e];
            }
        }
        let n = self.n;
        let s = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let mat = SparseColMatRef::new(s, &self.values);
        self.factored = false;
        self.symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                mat,
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .map_err(|e| lu_error(e, n))?;
        self.factored = true;
        Ok(())
    }

    /// Solves `A x = b` in place with the last factorization.
    pub fn solve_in_place(&mut self, b: &mut [f64]) {
        assert!(self.factored, "GeneralLu::solve_in_place without a factorization");
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        faer::sparse::linalg::lu::LuRef::new_unchecked(&self.symbolic, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.solve_buffer),
        );
    }

    /// Entries of the full pattern (both triangles).
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Equations.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Whether a numeric factorization is held (solves are possible).
    pub fn is_factored(&self) -> bool {
        self.factored
    }
}

/// Stopping and restart parameters of [`gmres`].
#[derive(Clone, Copy, Debug)]
pub struct GmresParams {
    /// Relative residual `|b − A x| / |b|` to reach.
    pub tolerance: f64,
    /// Krylov vectors per cycle before a restart.
    pub restart: usize,
    /// Iterations in all (over the restarts) before giving up.
    pub max_iterations: usize,
}

/// Restarted GMRES with right preconditioning for a non-symmetric `A x = b`: solves
/// `A M⁻¹ y = b`, `x = M⁻¹ y` (modified Gram–Schmidt, Givens rotations), starting from the
/// preconditioner's own solution `x = M⁻¹ b`. Stops when `|b − A x| ≤ tol |b|` or after
/// `max_iter` iterations, leaving the last iterate in `x` (a Newton correction need not be
/// exact: the Newton loop checks the true residual). Returns the iterations taken and the
/// relative residual `|b − A x| / |b|` reached.
pub fn gmres(
    matvec: impl Fn(&[f64], &mut [f64]),
    mut precond: impl FnMut(&mut [f64]),
    b: &[f64],
    x: &mut [f64],
    params: GmresParams,
) -> (usize, f64) {
    let GmresParams {
        tolerance: tol,
        restart,
        max_iterations: max_iter,
    } = params;
    let n = b.len();
    let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(p, q)| p * q).sum::<f64>();
    let bnorm = dot(b, b).sqrt();
    x.copy_from_slice(b);
    precond(x);
    if bnorm == 0.0 {
        return (0, 0.0);
    }
    let m = restart.max(1);
    let mut its = 0;
    let mut r = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut v: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
    let mut z: Vec<Vec<f64>> = Vec::with_capacity(m);
    let mut h = vec![vec![0.0; m]; m + 1];
    let (mut cs, mut sn, mut g) = (vec![0.0; m], vec![0.0; m], vec![0.0; m + 1]);
    loop {
        matvec(x, &mut r);
        r.iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
        let beta = dot(&r, &r).sqrt();
        if beta <= tol * bnorm || its >= max_iter {
            return (its, beta / bnorm);
        }
        v.clear();
        z.clear();
        v.push(r.iter().map(|ri| ri / beta).collect());
        g.iter_mut().for_each(|gi| *gi = 0.0);
        g[0] = beta;
        let mut k = 0;
        while k < m && its < max_iter {
            let mut zk = v[k].clone();
            precond(&mut zk);
            matvec(&zk, &mut w);
            z.push(zk);
            for i in 0..=k {
                let hik = dot(&w, &v[i]);
                h[i][k] = hik;
                w.iter_mut().zip(&v[i]).for_each(|(wj, vj)| *wj -= hik * vj);
            }
            let hn = dot(&w, &w).sqrt();
            h[k + 1][k] = hn;
            for i in 0..k {
                let t = cs[i] * h[i][k] + sn[i] * h[i + 1][k];
                h[i + 1][k] = -sn[i] * h[i][k] + cs[i] * h[i + 1][k];
                h[i][k] = t;
            }
            let d = (h[k][k] * h[k][k] + hn * hn).sqrt();
            (cs[k], sn[k]) = if d > 0.0 { (h[k][k] / d, hn / d) } else { (1.0, 0.0) };
            h[k][k] = d;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            its += 1;
            k += 1;
            if g[k].abs() <= tol * bnorm || hn == 0.0 {
                break;
            }
            v.push(w.iter().map(|wj| wj / hn).collect());
        }
        // y = H⁻¹ g (upper triangular k×k), x += Z y
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let s: f64 = (i + 1..k).map(|j| h[i][j] * y[j]).sum();
            y[i] = if h[i][i] != 0.0 { (g[i] - s) / h[i][i] } else { 0.0 };
        }
        for (zi, yi) in z.iter().zip(&y) {
            x.iter_mut().zip(zi).for_each(|(xj, zj)| *xj += yi * zj);
        }
    }
}

/// The error of a factorization that ran out of memory: the solvers stop on it at once (a
/// smaller increment cannot help), and it says so instead of calling the matrix singular.
fn out_of_memory(what: &str, n: usize) -> FeError {
    FeError::OutOfMemory(format!(
        "the {what} of the {n}-equation tangent needs more memory than is available (a coarser mesh, e.g. --quick, or a smaller model)"
    ))
}

/// The error of a failed symbolic phase (`what`) of an `n`-equation tangent.
fn symbolic_error(e: faer::sparse::FaerError, what: &str, n: usize) -> FeError {
    match e {
        faer::sparse::FaerError::OutOfMemory => out_of_memory(what, n),
        e => FeError::LinearSolver(format!("{what} failed: {e:?}")),
    }
}

/// The error of a failed numeric LU of an `n`-equation tangent.
fn lu_error(e: faer::sparse::linalg::LuError, n: usize) -> FeError {
    match e {
        faer::sparse::linalg::LuError::Generic(faer::sparse::FaerError::OutOfMemory) => out_of_memory("sparse LU", n),
        e => FeError::LinearSolver(format!(
            "the non-symmetric tangent matrix ({n} equations) is singular ({e:?}); check the boundary conditions (rigid-body modes)"
        )),
    }
}

/// Nested dissection ordering of a graph (adjacency lists), returned as `perm[new] = old`.
///
/// Recursive bisection by breadth-first level structures rooted at a pseudo-peripheral
/// vertex: the middle level is the separator, both halves are ordered first (recursively),
/// the separator last. Parts below `leaf` vertices are ordered by reverse Cuthill–McKee.
pub fn nested_dissection(adj: &[Vec<usize>], leaf: usize) -> Vec<usize> {
    let n = adj.len();
    let mut order = Vec::with_capacity(n);
    let mut mark = vec![u32::MAX; n]; // subset id
    let mut level = vec![usize::MAX; n];
    let all: Vec<usize> = (0..n).collect();
    let mut next_id = 0u32;
    let mut stack: Vec<(Vec<usize>, bool)> = vec![(all, false)];
    // iterative post-order: (set, expanded)
    let mut out_stack: Vec<Vec<usize>> = Vec::new();
    // We emulate recursion: process set -> push separator marker then children.
    enum Task {
        Split(Vec<usize>),
        Emit(Vec<usize>),
    }
    let mut tasks = vec![Task::Split(stack.pop().unwrap().0)];
    let _ = &mut out_stack;
    while let Some(t) = tasks.pop() {
        match t {
            Task::Emit(v) => order.extend(v),
            Task::Split(set) => {
                if set.is_empty() {
                    continue;
                }
                let id = next_id;
                next_id += 1;
                for &v in &set {
                    mark[v] = id;
                }
                if set.len() <= leaf {
                    order.extend(rcm(adj, &set, &mark, id, &mut level));
                    continue;
                }
                // connected component from the first vertex
                let root = pseudo_peripheral(adj, set[0], &mark, id, &mut level);
                let levels = bfs_levels(adj, root, &mark, id, &mut level);
                let reached: usize = levels.iter().map(|l| l.len()).sum();
                if reached < set.len() {
                    // disconnected: split into this component and the rest
                    let comp: Vec<usize> = levels.into_iter().flatten().collect();
                    for &v in &comp {
                        level[v] = usize::MAX;
                    }
                    let mut in_comp = std::collections::HashSet::with_capacity(comp.len());
                    in_comp.extend(comp.iter().copied());
                    let rest: Vec<usize> = set.iter().copied().filter(|v| !in_comp.contains(v)).collect();
                    tasks.push(Task::Split(rest));
                    tasks.push(Task::Split(comp));
                    continue;
                }
                for l in &levels {
                    for &v in l {
                        level[v] = usize::MAX;
                    }
                }
                if levels.len() < 3 {
                    order.extend(rcm(adj, &set, &mark, id, &mut level));
                    continue;
                }
                let half = set.len() / 2;
                let mut acc = 0;
                let mut sep_level = 1;
                for (k, l) in levels.iter().enumerate() {
                    acc += l.len();
                    if acc >= half {
                        sep_level = k.clamp(1, levels.len() - 2);
                        break;
                    }
                }
                let a: Vec<usize> = levels[..sep_level].iter().flatten().copied().collect();
                let b: Vec<usize> = levels[sep_level + 1..].iter().flatten().copied().collect();
                let sep = levels[sep_level].clone();
                tasks.push(Task::Emit(sep));
                tasks.push(Task::Split(b));
                tasks.push(Task::Split(a));
            }
        }
    }
    debug_assert_eq!(order.len(), n);
    order
}

fn bfs_levels(adj: &[Vec<usize>], root: usize, mark: &[u32], id: u32, level: &mut [usize]) -> Vec<Vec<usize>> {
    let mut levels = vec![vec![root]];
    level[root] = 0;
    loop {
        let mut next = Vec::new();
        let cur = levels.last().unwrap();
        let d = levels.len();
        for &v in cur {
            for &w in &adj[v] {
                if mark[w] == id && level[w] == usize::MAX {
                    level[w] = d;
                    next.push(w);
                }
            }
        }
        if next.is_empty() {
            break;
        }
        levels.push(next);
    }
    levels
}

fn pseudo_peripheral(adj: &[Vec<usize>], start: usize, mark: &[u32], id: u32, level: &mut [usize]) -> usize {
    let mut root = start;
    let mut depth = 0;
    for _ in 0..4 {
        let levels = bfs_levels(adj, root, mark, id, level);
        for l in &levels {
            for &v in l {
                level[v] = usize::MAX;
            }
        }
        if levels.len() <= depth {
            break;
        }
        depth = levels.len();
        let last = levels.last().unwrap();
        // lowest-degree vertex of the last level
        root = *last.iter().min_by_key(|&&v| adj[v].len()).unwrap();
    }
    root
}

fn rcm(adj: &[Vec<usize>], set: &[usize], mark: &[u32], id: u32, level: &mut [usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(set.len());
    for &s in set {
        if level[s] != usize::MAX {
            continue;
        }
        let root = pseudo_peripheral(adj, s, mark, id, level);
        let levels = bfs_levels(adj, root, mark, id, level);
        out.extend(levels.into_iter().flatten());
    }
    for &v in &out {
        level[v] = usize::MAX;
    }
    // mark as visited for the caller's bookkeeping is not needed; reverse for RCM
    out.reverse();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sparse LU that runs out of memory is its own error (the solvers stop on it instead of
    /// cutting back), naming the equations; a singular matrix stays a linear-solver error.
    #[test]
    fn an_lu_out_of_memory_is_not_a_singular_matrix() {
        use faer::sparse::{FaerError, linalg::LuError};
        match lu_error(LuError::Generic(FaerError::OutOfMemory), 133_844) {
            FeError::OutOfMemory(m) => assert!(m.contains("133844-equation") && m.contains("sparse LU"), "{m}"),
            e => panic!("{e}"),
        }
        match lu_error(LuError::SymbolicSingular { index: 3 }, 10) {
            FeError::LinearSolver(m) => assert!(m.contains("singular"), "{m}"),
            e => panic!("{e}"),
        }
    }

    fn laplacian_3d(nx: usize, ny: usize, nz: usize) -> SymMatrix {
        let id = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let n = nx * ny * nz;
        let mut pairs = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if i + 1 < nx {
                        pairs.push((id(i, j, k), id(i + 1, j, k)));
                    }
                    if j + 1 < ny {
                        pairs.push((id(i, j, k), id(i, j + 1, k)));
                    }
                    if k + 1 < nz {
                        pairs.push((id(i, j, k), id(i, j, k + 1)));
                    }
                }
            }
        }
        let pat = Arc::new(SparsePattern::from_groups(n, std::iter::empty(), &pairs));
        let mut a = SymMatrix::zeros(pat);
        for i in 0..n {
            a.add(i, i, 6.1);
        }
        for &(i, j) in &pairs {
            a.add(i, j, -1.0);
        }
        a
    }

    #[test]
    fn cholesky_solves_with_amd_and_nested_dissection() {
        let a = laplacian_3d(12, 10, 8);
        let n = a.n();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b = vec![0.0; n];
        a.mul_vec(&x, &mut b);
        for ord in [Ordering::Amd, Ordering::NestedDissection] {
            let sym = SymbolicFactor::new(a.pattern.clone(), &ord).unwrap();
            let mut num = NumericFactor::new(&sym);
            num.factor(&sym, &a, false).unwrap();
            assert_eq!(num.kind(), FactorKind::Llt);
            let mut y = b.clone();
            num.solve_in_place(&sym, &mut y);
            let err = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-10, "{ord:?}: {err}");
        }
    }

    /// GMRES on `L + D` (L a 3D Laplacian, D a non-symmetric matrix on its pattern with
    /// entries up to 0.3), preconditioned by L's Cholesky factor: recovers a known solution
    /// to 1e-8 in a handful of iterations.
    #[test]
    fn gmres_solves_a_non_symmetric_system_preconditioned_by_a_symmetric_one() {
        let a = laplacian_3d(8, 7, 6);
        let n = a.n();
        let mut d = SplitMatrix::zeros(a.pattern.clone());
        for (k, v) in d.upper.values.iter_mut().enumerate() {
            *v = 0.3 * (k as f64 * 0.71).sin();
        }
        for (k, v) in d.lower.values.iter_mut().enumerate() {
            *v = 0.3 * (k as f64 * 1.37).cos();
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let matvec = |x: &[f64], y: &mut [f64]| {
            a.mul_vec(x, y);
            d.add_mul_vec(x, y);
        };
        let mut b = vec![0.0; n];
        matvec(&x, &mut b);
        let sym = SymbolicFactor::new(a.pattern.clone(), &Ordering::Amd).unwrap();
        let mut num = NumericFactor::new(&sym);
        num.factor(&sym, &a, false).unwrap();
        let mut y = vec![0.0; n];
        let (its, _) = gmres(
            matvec,
            |v: &mut [f64]| num.solve_in_place(&sym, v),
            &b,
            &mut y,
            GmresParams {
                tolerance: 1e-10,
                restart: 40,
                max_iterations: 200,
            },
        );
        let mut r = vec![0.0; n];
        matvec(&y, &mut r);
        let res = r.iter().zip(&b).map(|(p, q)| (p - q).powi(2)).sum::<f64>().sqrt()
            / b.iter().map(|q| q * q).sum::<f64>().sqrt();
        let err = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(
            res <= 1e-10 && err < 1e-8,
            "residual {res:e}, error {err:e} after {its} iterations"
        );
        assert!(its > 0 && its < 40, "{its} iterations");
        // the skew part matters: the symmetric solve alone is far off
        let mut y0 = b.clone();
        num.solve_in_place(&sym, &mut y0);
        let err0 = x.iter().zip(&y0).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(err0 > 1e-3, "{err0:e}");
    }

    /// The first non-positive pivot names the equation whose diagonal made the matrix
    /// indefinite, in faer's simplicial (small) and supernodal (large) factorizations alike.
    #[test]
    fn non_positive_pivot_names_its_equation() {
        use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
        for ((nx, ny, nz), supernodal) in [((3, 2, 2), false), ((14, 12, 10), true)] {
            let base = laplacian_3d(nx, ny, nz);
            for m in [0, base.n() / 3, base.n() - 1] {
                let mut a = base.clone();
                // every leading principal minor without m is positive definite, and m's pivot is
                // its diagonal (now ≈ −94) less a positive Schur complement term
                a.add(m, m, -100.0);
                let sym = SymbolicFactor::new(a.pattern.clone(), &Ordering::Amd).unwrap();
                assert_eq!(
                    matches!(sym.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
                    supernodal
                );
                let mut num = NumericFactor::new(&sym);
                num.factor(&sym, &a, false).unwrap();
                assert_eq!(num.non_positive_pivot(), Some(m), "n = {}, m = {m}", a.n());
            }
        }
    }

    #[test]
    fn indefinite_matrix_falls_back_to_ldlt() {
        let mut a = laplacian_3d(5, 4, 3);
        // shift to make it indefinite but non-singular
        for i in 0..a.n() {
            a.add(i, i, -6.0);
        }
        let n = a.n();
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.01).collect();
        let mut b = vec![0.0; n];
        a.mul_vec(&x, &mut b);
        let sym = SymbolicFactor::new(a.pattern.clone(), &Ordering::Amd).unwrap();
        let mut num = NumericFactor::new(&sym);
        num.factor(&sym, &a, false).unwrap();
        assert_eq!(num.kind(), FactorKind::Ldlt);
        let mut y = b.clone();
        num.solve_in_place(&sym, &mut y);
        let err = x.iter().zip(&y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-8, "{err}");
    }
}

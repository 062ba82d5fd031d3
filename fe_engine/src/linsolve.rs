//! The linear-solver policy of the Newton iterations: how the iteration matrix
//! `kmat + kcorr + Σ u vᵀ` of an assembly is solved. A symmetric tangent (`kmat` alone) gets a
//! sparse Cholesky (LDLᵀ) factorization; the rank-one terms `u vᵀ` of chattering contact nodes
//! and steady transport are added by the Woodbury formula. A tangent with a non-symmetric
//! material part (`kcorr`) is solved by sparse LU ([`NonsymmetricSolve::Lu`], the LU reused
//! over iterations and increments as the preconditioner of GMRES while that converges fast) or by
//! GMRES preconditioned with the Cholesky factor of the materials' symmetric preconditioner
//! tangents ([`NonsymmetricSolve::Gmres`]).
//!
//! It sits between [`crate::sparse`] (the factorizations and GMRES) and the simulation, whose
//! assembly fills the matrices and whose Newton solvers call [`LinearSolver::factor_and_solve`].

use crate::error::Result;
use crate::sparse::{
    GeneralLu, GmresParams, NumericFactor, Ordering, SparsePattern, SplitMatrix, SymMatrix, SymbolicFactor, gmres,
};
use std::sync::Arc;

/// Linear solver for a tangent with a non-symmetric material part (non-associative
/// Drucker–Prager, modified Cam-clay).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonsymmetricSolve {
    /// Sparse LU of the whole matrix (partial pivoting; the rank-one contact terms by
    /// Woodbury): exact, ≈ 2× the fill of the symmetric factor. An LU is kept over later
    /// iterations and increments as the preconditioner of GMRES on the new tangent, to a
    /// linear residual of 1e-6, until that takes many iterations (`LinearSolver::factor_and_solve`).
    #[default]
    Lu,
    /// As `Lu`, but factorizing at every solve (the reference for the reuse).
    LuEverySolve,
    /// Restarted GMRES preconditioned by the factor of the materials' symmetric
    /// preconditioner tangents (less memory; can stagnate when the tangent is far from
    /// symmetric, e.g. Cam-clay under a plate edge).
    Gmres,
}

impl NonsymmetricSolve {
    /// Every solver, the default first.
    pub const ALL: [NonsymmetricSolve; 3] = [
        NonsymmetricSolve::Lu,
        NonsymmetricSolve::LuEverySolve,
        NonsymmetricSolve::Gmres,
    ];

    /// The name on the command line (`regenerate --nonsymmetric`).
    pub fn name(self) -> &'static str {
        match self {
            NonsymmetricSolve::Lu => "lu",
            NonsymmetricSolve::LuEverySolve => "lu-every-solve",
            NonsymmetricSolve::Gmres => "gmres",
        }
    }

    /// The solver of a [`Self::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A rank-one term `u vᵀ` of the iteration matrix in equation space, both vectors sparse as
/// (equation, coefficient) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct RankOne {
    pub u: Vec<(usize, f64)>,
    pub v: Vec<(usize, f64)>,
}

/// The matrices of one linear solve: the symmetric `kmat`, the non-symmetric rest `kcorr` (a
/// material with a non-symmetric tangent) and the rank-one terms.
#[derive(Clone, Copy)]
pub(crate) struct IterationMatrix<'a> {
    pub kmat: &'a SymMatrix,
    pub kcorr: Option<&'a SplitMatrix>,
    pub low_rank: &'a [RankOne],
}

impl IterationMatrix<'_> {
    /// True when the tangent has a non-symmetric material part: the solves are GMRES.
    fn nonsymmetric(&self) -> bool {
        self.kcorr.is_some_and(|k| !k.is_zero())
    }
}

/// The work of the solves, added to the simulation's counters ([`crate::simulation::Stats`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SolveWork {
    pub factorizations: usize,
    pub krylov_iterations: usize,
    pub lu_factorizations: usize,
    pub lu_reuses: usize,
    pub lu_reuse_failures: usize,
}

/// The factorizations of the tangent and the state of the LU reuse.
pub(crate) struct LinearSolver {
    pub symbolic: Option<SymbolicFactor>,
    pub numeric: Option<NumericFactor>,
    /// LU of `kmat + kcorr` ([`NonsymmetricSolve::Lu`]): the last factorization, kept as the
    /// preconditioner of later solves ([`Self::factor_and_solve`]), also across a pattern
    /// change (then `lu_current` is false and the next factorization builds a new one).
    pub lu: Option<GeneralLu>,
    /// Whether `lu` was built on the current pattern.
    lu_current: bool,
    /// Solves to factorize directly before the next reuse of `lu` is tried: 1 after a reuse
    /// that needed many Krylov iterations, `lu_backoff` after a failed one.
    lu_skip: u32,
    /// Doubles (1, 2, 4, up to 8) with each failed reuse in a row, 0 after a successful one:
    /// where the tangent changes much between iterations (yield spreading, contact switching)
    /// a reuse mostly fails, and each failure costs most of a factorization.
    lu_backoff: u32,
}

impl LinearSolver {
    /// No factorization yet ([`Self::set_lu_pattern`] and [`Self::set_symbolic`] prepare them).
    pub fn new() -> Self {
        LinearSolver {
            symbolic: None,
            numeric: None,
            lu: None,
            lu_current: false,
            lu_skip: 0,
            lu_backoff: 0,
        }
    }

    /// The LU for a new sparsity `pattern` of `n_eq` equations when the model has a material with
    /// a non-symmetric tangent (`unsym`) and the solver is an LU: a factored LU of the old pattern
    /// stays the preconditioner (same equations); the symbolic LU of the new pattern is built at
    /// its first factorization.
    pub fn set_lu_pattern(
        &mut self,
        pattern: &Arc<SparsePattern>,
        n_eq: usize,
        unsym: bool,
        mode: NonsymmetricSolve,
    ) -> Result<()> {
        let wants_lu = unsym && mode != NonsymmetricSolve::Gmres;
        let keep = wants_lu && self.lu.as_ref().is_some_and(|l| l.is_factored() && l.n() == n_eq);
        if !keep {
            self.lu = match wants_lu {
                true => Some(GeneralLu::new(pattern)?),
                false => None,
            };
        }
        self.lu_current = !keep;
        Ok(())
    }

    /// The symbolic Cholesky factorization of a new sparsity pattern and its numeric factor's
    /// storage.
    pub fn set_symbolic(&mut self, pattern: &Arc<SparsePattern>, ordering: &Ordering) -> Result<()> {
        let sym = SymbolicFactor::new(pattern.clone(), ordering)?;
        self.numeric = Some(NumericFactor::new(&sym));
        self.symbolic = Some(sym);
        Ok(())
    }

    /// Solves `K x = b` with the current tangent (factorizing it): directly when it is the
    /// symmetric `kmat`, else by GMRES on `kmat + kcorr` (+ the contact's rank-one terms)
    /// preconditioned by `kmat`'s factor.
    ///
    /// The LU of a non-symmetric tangent is reused: GMRES on the current `kmat + kcorr` (+ the
    /// rank-one terms), right-preconditioned by the last LU, to [`LU_REUSE_TOLERANCE`]. The
    /// matrix is factorized again at the next solve after a reuse that took more than
    /// [`LU_REUSE_REFACTOR_AFTER`] iterations, and at once when a reuse fails within
    /// [`LU_REUSE_MAX_ITERATIONS`]; failures in a row back off (the next 1, 2, 4, 8 solves
    /// factorize). Between Newton iterations and increments only the elements that yield or
    /// unload and the contact nodes that switch change the tangent, so `A M⁻¹` is the identity
    /// plus a perturbation of low rank and GMRES converges in a few iterations, each one
    /// triangular solve with the LU: a fraction of a factorization.
    pub(crate) fn factor_and_solve(
        &mut self,
        a: IterationMatrix,
        pattern: &Arc<SparsePattern>,
        mode: NonsymmetricSolve,
        rhs: &mut [f64],
        work: &mut SolveWork,
    ) -> Result<()> {
        if self.lu.is_some()
            && let Some(kcorr) = a.kcorr.filter(|k| !k.is_zero())
        {
            let (kmat, low_rank) = (a.kmat, a.low_rank);
            let lu = self.lu.as_mut().expect("LU");
            if self.lu_skip == 0 && lu.is_factored() && mode == NonsymmetricSolve::Lu {
                // the right-hand side, kept to start over if the reuse fails
                let b = rhs.to_vec();
                let matvec = iteration_matvec(kmat, kcorr, low_rank);
                let t0 = std::time::Instant::now();
                let (its, rel) = gmres(
                    matvec,
                    |v: &mut [f64]| lu.solve_in_place(v),
                    &b,
                    rhs,
                    GmresParams {
                        tolerance: LU_REUSE_TOLERANCE,
                        restart: LU_REUSE_MAX_ITERATIONS,
                        max_iterations: LU_REUSE_MAX_ITERATIONS,
                    },
                );
                work.krylov_iterations += its;
                if crate::log::enabled() {
                    crate::log::line(
                        "linsolve",
                        format_args!(
                            "LU reused: {its} GMRES iterations, relative residual {rel:.1e} ({:.3} s)",
                            t0.elapsed().as_secs_f64()
                        ),
                    );
                }
                if rel <= LU_REUSE_TOLERANCE {
                    work.lu_reuses += 1;
                    self.lu_skip = (its > LU_REUSE_REFACTOR_AFTER) as u32;
                    self.lu_backoff = 0;
                    return Ok(());
                }
                work.lu_reuse_failures += 1;
                self.lu_backoff = (2 * self.lu_backoff).clamp(1, 8);
                self.lu_skip = self.lu_backoff + 1;
                rhs.copy_from_slice(&b);
            }
            self.lu_skip = self.lu_skip.saturating_sub(1);
            if !self.lu_current {
                *lu = GeneralLu::new(pattern)?;
                self.lu_current = true;
            }
            let t0 = std::time::Instant::now();
            lu.factor(kmat, kcorr)?;
            if crate::log::enabled() {
                crate::log::line(
                    "linsolve",
                    format_args!(
                        "LU factorized ({} entries, {:.3} s)",
                        lu.nnz(),
                        t0.elapsed().as_secs_f64()
                    ),
                );
            }
            work.factorizations += 1;
            work.lu_factorizations += 1;
            lu.solve_in_place(rhs);
            apply_woodbury(low_rank, rhs, |v| lu.solve_in_place(v));
            return Ok(());
        }
        let sym = self.symbolic.as_ref().expect("symbolic factor");
        let num = self.numeric.as_mut().expect("numeric factor");
        num.factor(sym, a.kmat, false)?;
        work.factorizations += 1;
        match a.kcorr.filter(|k| !k.is_zero()) {
            None => num.solve_in_place(sym, rhs),
            Some(kcorr) => {
                let b = rhs.to_vec();
                let (kmat, low_rank) = (a.kmat, a.low_rank);
                let matvec = iteration_matvec(kmat, kcorr, low_rank);
                let (its, rel) = gmres(
                    matvec,
                    |v: &mut [f64]| num.solve_in_place(sym, v),
                    &b,
                    rhs,
                    GmresParams {
                        tolerance: GMRES_TOLERANCE,
                        restart: GMRES_RESTART,
                        max_iterations: GMRES_MAX_ITERATIONS,
                    },
                );
                work.krylov_iterations += its;
                if crate::log::enabled() {
                    crate::log::line(
                        "linsolve",
                        format_args!(
                            "GMRES: {its} iterations, relative residual {rel:.1e} ({:?} preconditioner)",
                            num.kind()
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    /// Solves `(K + Σ u vᵀ) x = b` with the rank-one terms of `low_rank` (Woodbury: one extra
    /// solve per term with the factor of the symmetric `K`); as `factor_and_solve` when there
    /// are none, or when the small capacitance system is singular.
    pub(crate) fn factor_and_solve_corrected(
        &mut self,
        a: IterationMatrix,
        pattern: &Arc<SparsePattern>,
        mode: NonsymmetricSolve,
        rhs: &mut [f64],
        work: &mut SolveWork,
    ) -> Result<()> {
        self.factor_and_solve(a, pattern, mode, rhs, work)?;
        let m = a.low_rank.len();
        // the non-symmetric (GMRES) solve has already applied the rank-one terms
        if m == 0 || a.nonsymmetric() {
            return Ok(());
        }
        let sym = self.symbolic.as_ref().expect("symbolic factor");
        let num = self.numeric.as_mut().expect("numeric factor");
        apply_woodbury(a.low_rank, rhs, |v| num.solve_in_place(sym, v));
        Ok(())
    }
}

/// GMRES of the non-symmetric solves: relative residual, restart length, iteration cap.
/// An inexact Newton correction: a linear residual of 1e-5 of the right-hand side keeps the
/// Newton reduction per iteration ≈ 1e-5 or better (the Newton tolerances are 1e-3…1e-6 of
/// the force level), at about half the Krylov iterations that 1e-8 took.
const GMRES_TOLERANCE: f64 = 1e-5;
const GMRES_RESTART: usize = 40;
const GMRES_MAX_ITERATIONS: usize = 200;

/// Reuse of an earlier LU as the preconditioner ([`LinearSolver::factor_and_solve`]): the linear
/// residual asked of the Newton correction, far below the Newton tolerances (1e-3…1e-6 of the
/// force level), so that the iterates are those of the factorized solve; the Krylov iterations
/// allowed (one restart cycle) before the matrix is factorized after all; and the count past
/// which the next solve factorizes. A triangular solve with the LU costs a small fraction of
/// the factorization (Quick spindle test on soil: 26 732 equations), so a reuse of up to
/// 15 iterations is still the cheaper solve.
const LU_REUSE_TOLERANCE: f64 = 1e-6;
const LU_REUSE_MAX_ITERATIONS: usize = 20;
const LU_REUSE_REFACTOR_AFTER: usize = 10;

/// `y = (kmat + kcorr + Σ u vᵀ) x`: the whole iteration matrix, the contact's rank-one terms
/// included.
fn iteration_matvec<'a>(
    kmat: &'a SymMatrix,
    kcorr: &'a SplitMatrix,
    low_rank: &'a [RankOne],
) -> impl Fn(&[f64], &mut [f64]) + 'a {
    move |x: &[f64], y: &mut [f64]| {
        kmat.mul_vec(x, y);
        kcorr.add_mul_vec(x, y);
        for RankOne { u, v } in low_rank {
            let vx: f64 = v.iter().map(|&(e, c)| c * x[e]).sum();
            u.iter().for_each(|&(e, c)| y[e] += c * vx);
        }
    }
}

/// Woodbury update: given `x = K⁻¹ b` in `rhs` and `solve` = `K⁻¹`, turns it into
/// `(K + Σ u vᵀ)⁻¹ b` for the rank-one terms `low_rank` (one extra solve per term and an m×m
/// capacitance system); leaves `x` as it is when that system is singular.
fn apply_woodbury(low_rank: &[RankOne], rhs: &mut [f64], mut solve: impl FnMut(&mut [f64])) {
    let m = low_rank.len();
    if m == 0 {
        return;
    }
    let mut z = Vec::with_capacity(m);
    for RankOne { u, .. } in low_rank {
        let mut zj = vec![0.0; rhs.len()];
        for &(e, x) in u {
            zj[e] += x;
        }
        solve(&mut zj);
        z.push(zj);
    }
    let dot = |v: &[(usize, f64)], x: &[f64]| v.iter().map(|&(e, c)| c * x[e]).sum::<f64>();
    let cap = nalgebra::DMatrix::from_fn(m, m, |i, j| (i == j) as u8 as f64 + dot(&low_rank[i].v, &z[j]));
    let w = nalgebra::DVector::from_fn(m, |i, _| dot(&low_rank[i].v, rhs));
    if let Some(c) = cap.lu().solve(&w)
        && c.iter().all(|x| x.is_finite())
    {
        for (j, zj) in z.iter().enumerate() {
            for (r, zz) in rhs.iter_mut().zip(zj) {
                *r -= c[j] * zz;
            }
        }
    }
}

//! Prestressed modal analysis: `K_t φ = ω² M φ` about the current (converged) state, with
//! `K_t` the full tangent (material + geometric/prestress + contact penalty) and `M` the
//! mass matrix, by **shift-invert Lanczos** with full M-reorthogonalization.
//!
//! With the shift σ, the operator `OP = (K − σM)⁻¹ M` is self-adjoint in the M-inner
//! product; `m` Lanczos steps give `OP Q = Q T + β_m q_{m+1} e_mᵀ`; Ritz values θ of the
//! tridiagonal `T` map to `λ = σ + 1/θ`, with residual bound `|β_m s_m|/|θ|`. The factor of
//! `K − σM` is computed once (sparse `LLᵀ`, or `LDLᵀ` when σ lies inside the spectrum). The
//! basis grows (restart with twice the size) until the requested modes converge.

use crate::error::{FeError, Result};
use crate::simulation::{Coeffs, Simulation};
use crate::sparse::SymMatrix;

/// Eigen-solver options.
#[derive(Clone, Debug)]
pub struct EigenOptions {
    pub n_modes: usize,
    /// Shift σ [rad²/s²]; modes nearest to it are found (0: lowest modes of a supported
    /// structure; a small negative value for a free one).
    pub shift: f64,
    /// Tolerance on the relative Ritz residual `|β_m s_m|/|θ|` (the eigenvalue error is of
    /// the order of its square).
    pub tolerance: f64,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            n_modes: 10,
            shift: 0.0,
            tolerance: 1e-8,
        }
    }
}

/// Eigen-pairs, sorted by increasing ω².
#[derive(Clone, Debug)]
pub struct Modes {
    pub omega2: Vec<f64>,
    /// Natural frequencies (Hz) (`√ω²/2π`, negative ω² give a negative value).
    pub frequency: Vec<f64>,
    /// Mode shapes (node-DOF vectors, M-normalized), prescribed DOFs zero.
    pub shapes: Vec<Vec<f64>>,
    /// Mode shapes in equation space.
    pub eq_shapes: Vec<Vec<f64>>,
}

impl Simulation {
    /// Prestressed eigen-analysis about the converged state.
    pub fn eigen(&mut self, opts: &EigenOptions) -> Result<Modes> {
        let n = self.n_eq;
        let nev = opts.n_modes.min(n);
        if nev == 0 {
            return Err(FeError::Eigen("zero modes requested".into()));
        }
        let st = self.state.clone();
        for b in self.blocks.iter_mut() {
            b.hist_trial.copy_from_slice(&b.hist);
        }
        self.assemble(&st, Coeffs::stat(), true, None, None)?;
        let k = self.kmat.clone();
        let mut st_m = st.clone();
        st_m.a.iter_mut().for_each(|x| *x = 0.0);
        st_m.v.iter_mut().for_each(|x| *x = 0.0);
        self.assemble(
            &st_m,
            Coeffs {
                cm: 1.0,
                ck: 0.0,
                cc: 0.0,
                dynamic: true,
                damping_derivative: false,
            },
            true,
            None,
            None,
        )?;
        let m = self.kmat.clone();
        // the pattern may have been rebuilt between the two assemblies (contact growth)
        let k = if k.values.len() == m.values.len() {
            k
        } else {
            self.assemble(&st, Coeffs::stat(), true, None, None)?;
            self.kmat.clone()
        };
        let mut a = k.clone();
        a.axpy(-opts.shift, &m);
        self.kmat = a;
        {
            let sym = self.linear.symbolic.as_ref().unwrap();
            let num = self.linear.numeric.as_mut().unwrap();
            num.factor(sym, &self.kmat, false)?;
        }
        self.stats.factorizations += 1;
        let mut basis = (2 * nev + 20).max(40).min(n);
        loop {
            let (vals, vecs, conv) = self.lanczos(&m, basis, nev, opts)?;
            if conv || basis == n {
                if !conv {
                    return Err(FeError::Eigen(format!(
                        "{nev} modes did not converge with a basis of {basis} vectors"
                    )));
                }
                // map to node space
                self.compute_links_public(&st);
                let mut shapes = Vec::new();
                for v in &vecs {
                    shapes.push(self.eq_to_node(v));
                }
                let frequency = vals
                    .iter()
                    .map(|&w2: &f64| w2.signum() * w2.abs().sqrt() / (2.0 * std::f64::consts::PI))
                    .collect();
                self.kmat = k;
                return Ok(Modes {
                    omega2: vals,
                    frequency,
                    shapes,
                    eq_shapes: vecs,
                });
            }
            basis = (basis * 2).min(n);
        }
    }

    fn lanczos(
        &mut self,
        m: &SymMatrix,
        basis: usize,
        nev: usize,
        opts: &EigenOptions,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>, bool)> {
        let n = self.n_eq;
        let mut seed = 0x2545F4914F6CDD1Du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut mv = vec![0.0; n];
        let op = |sim: &mut Simulation, x: &[f64], mv: &mut Vec<f64>| -> Vec<f64> {
            m.mul_vec(x, mv);
            let mut y = mv.clone();
            let sym = sim.linear.symbolic.as_ref().unwrap();
            sim.linear.numeric.as_mut().unwrap().solve_in_place(sym, &mut y);
            y
        };
        let dotm = |x: &[f64], mx: &[f64]| -> f64 { x.iter().zip(mx).map(|(a, b)| a * b).sum() };
        let r0: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let mut r = op(self, &r0, &mut mv);
        let mut qs: Vec<Vec<f64>> = Vec::with_capacity(basis + 1);
        let mut mqs: Vec<Vec<f64>> = Vec::with_capacity(basis + 1);
        let mut alphas = Vec::new();
        let mut betas = Vec::new();
        let mut mr = vec![0.0; n];
        m.mul_vec(&r, &mut mr);
        let mut beta = dotm(&r, &mr).sqrt();
        if beta.is_nan() || beta <= 0.0 {
            return Err(FeError::Eigen("the mass matrix is zero on the free DOFs".into()));
        }
        for _j in 0..basis {
            let q: Vec<f64> = r.iter().map(|x| x / beta).collect();
            let mq: Vec<f64> = mr.iter().map(|x| x / beta).collect();
            qs.push(q);
            mqs.push(mq);
            let jq = qs.len() - 1;
            let mut w = op(self, &qs[jq], &mut mv);
            let alpha = dotm(&w, &mqs[jq]);
            for i in 0..n {
                w[i] -= alpha * qs[jq][i];
                if jq > 0 {
                    w[i] -= beta * qs[jq - 1][i];
                }
            }
            // full reorthogonalization (twice)
            for _ in 0..2 {
                for (qk, mqk) in qs.iter().zip(&mqs) {
                    let c = dotm(&w, mqk);
                    for i in 0..n {
                        w[i] -= c * qk[i];
                    }
                }
            }
            alphas.push(alpha);
            m.mul_vec(&w, &mut mr);
            let b = dotm(&w, &mr).max(0.0).sqrt();
            betas.push(b);
            r = w;
            beta = b;
            if b <= 1e-14 * alpha.abs() {
                break;
            }
        }
        let kdim = alphas.len();
        let mut t = nalgebra::DMatrix::<f64>::zeros(kdim, kdim);
        for i in 0..kdim {
            t[(i, i)] = alphas[i];
            if i + 1 < kdim {
                t[(i, i + 1)] = betas[i];
                t[(i + 1, i)] = betas[i];
            }
        }
        let eig = nalgebra::SymmetricEigen::new(t);
        let mut idx: Vec<usize> = (0..kdim).collect();
        idx.sort_by(|&a, &b| eig.eigenvalues[b].abs().partial_cmp(&eig.eigenvalues[a].abs()).unwrap());
        let bm = *betas.last().unwrap();
        let mut vals = Vec::new();
        let mut vecs = Vec::new();
        let mut conv = true;
        for &i in idx.iter().take(nev.min(kdim)) {
            let th = eig.eigenvalues[i];
            let s = eig.eigenvectors.column(i);
            let resid = (bm * s[kdim - 1]).abs() / th.abs();
            let lam = opts.shift + 1.0 / th;
            if resid > opts.tolerance && kdim < n {
                conv = false;
            }
            let mut v = vec![0.0; n];
            for (k, q) in qs.iter().enumerate().take(kdim) {
                let c = s[k];
                for ii in 0..n {
                    v[ii] += c * q[ii];
                }
            }
            vals.push(lam);
            vecs.push(v);
        }
        if vals.len() < nev {
            conv = false;
        }
        let mut order: Vec<usize> = (0..vals.len()).collect();
        order.sort_by(|&a, &b| vals[a].partial_cmp(&vals[b]).unwrap());
        let vals2 = order.iter().map(|&i| vals[i]).collect();
        let vecs2 = order.iter().map(|&i| vecs[i].clone()).collect();
        Ok((vals2, vecs2, conv))
    }
}

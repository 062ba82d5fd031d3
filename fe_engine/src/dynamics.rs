//! Implicit dynamics: the HHT-α method (Hilber–Hughes–Taylor).
//!
//! Equilibrium at `tₙ₊₁` with the α-weighted forces
//! `M aₙ₊₁ + (1+α) g(uₙ₊₁, vₙ₊₁, tₙ₊₁) − α g(uₙ, vₙ, tₙ) = 0`,
//! `g = f_int + f_contact + C v − f_ext`, `C = α_R M + Σ_blocks β K_e`
//! (Rayleigh; β from a loss factor η at ω: `β = η/ω`),
//! with the Newmark updates `aₙ₊₁ = (uₙ₊₁ − uₙ − Δt vₙ)/(βΔt²) − (1/(2β) − 1) aₙ`,
//! `vₙ₊₁ = vₙ + Δt((1−γ)aₙ + γ aₙ₊₁)`, `β = (1−α)²/4`, `γ = ½ − α`, `α ∈ [−⅓, 0]`.
//! `α = 0` is the trapezoidal rule (no numerical damping); the default `α = −0.05` damps the
//! unresolved high modes with a second-order error on the resolved ones.
//! Effective tangent (symmetric): `M/(βΔt²) + (1+α)(K + γ/(βΔt) C)`.

use crate::error::{FeError, Result};
use crate::simulation::{Coeffs, DofKind, Simulation};
use crate::solver::{CutBack, IncrementReport, Newmark, NewtonControl};
use std::ops::ControlFlow;

/// Dynamic step control.
#[derive(Clone, Debug)]
pub struct DynamicStep {
    pub t_end: f64,
    pub dt: f64,
    pub dt_min: f64,
    /// HHT α in [−1/3, 0].
    pub alpha: f64,
    pub max_iterations: usize,
    pub tolerance: f64,
    /// Compute the initial acceleration from `M a₀ = −g₀` (otherwise keep the state's).
    pub initial_acceleration: bool,
}

impl Default for DynamicStep {
    fn default() -> Self {
        DynamicStep {
            t_end: 1.0,
            dt: 1e-3,
            dt_min: 1e-8,
            alpha: -0.05,
            max_iterations: 20,
            tolerance: 1e-8,
            initial_acceleration: true,
        }
    }
}

impl Simulation {
    /// Transient solution from the current state to `step.t_end`.
    pub fn solve_dynamic(
        &mut self,
        step: &DynamicStep,
        mut on_increment: impl FnMut(&Simulation) -> Result<()>,
    ) -> Result<Vec<IncrementReport>> {
        self.solve_dynamic_until(step, |s| on_increment(s).map(|()| ControlFlow::Continue(())))
    }

    /// As [`Self::solve_dynamic`], ending early, at the end of the converged increment after
    /// which `on_increment` returns `ControlFlow::Break` (a test that has recorded what it
    /// measures).
    pub fn solve_dynamic_until(
        &mut self,
        step: &DynamicStep,
        mut on_increment: impl FnMut(&Simulation) -> Result<ControlFlow<()>>,
    ) -> Result<Vec<IncrementReport>> {
        if !(step.alpha >= -1.0 / 3.0 - 1e-12 && step.alpha <= 0.0) {
            return Err(FeError::InvalidModel(format!(
                "HHT alpha = {} must lie in [-1/3, 0]",
                step.alpha
            )));
        }
        let alpha = step.alpha;
        let beta = (1.0 - alpha).powi(2) / 4.0;
        let gamma = 0.5 - alpha;
        self.start_transient(step.initial_acceleration)?;
        let mut reports = Vec::new();
        let mut dt = step.dt;
        let eps = 1e-9 * step.dt;
        let mut inc = 0;
        while self.state.time < step.t_end - eps {
            inc += 1;
            let t0 = self.state.time;
            let h = dt.min(step.t_end - t0);
            let nm = Newmark { dt: h, beta, gamma };
            let co = Coeffs {
                cm: 1.0 / (beta * h * h),
                ck: 1.0 + alpha,
                cc: gamma / (beta * h),
                dynamic: true,
                damping_derivative: false,
            };
            let mut st = self.state.clone();
            st.time = t0 + h;
            for b in self.blocks.iter_mut() {
                b.hist_trial.copy_from_slice(&b.hist);
            }
            let g_old = self.g_committed.clone();
            match self.newton(
                &mut st,
                co,
                Some(&g_old),
                Some(nm),
                NewtonControl {
                    max_iter: step.max_iterations,
                    tol: step.tolerance,
                    line_search: true,
                },
            ) {
                Ok((its, res, asm)) => {
                    self.stats.increments += 1;
                    self.commit(st);
                    self.g_committed = asm.g_node;
                    // return towards the requested step after a cutback
                    dt = (h * 2.0).min(step.dt);
                    reports.push(IncrementReport {
                        increment: inc,
                        time: self.state.time,
                        dt: h,
                        iterations: its,
                        residual: res,
                        next_dt: dt,
                    });
                    if on_increment(self)?.is_break() {
                        break;
                    }
                }
                Err(f) => {
                    let cut = CutBack {
                        topic: "hht",
                        action: "step failed",
                        then: "halved",
                        factor: 0.5,
                        dt_min: step.dt_min,
                        tolerance: step.tolerance,
                    };
                    dt = self.cut_back(f, &cut, inc, t0, h)?;
                }
            }
        }
        Ok(reports)
    }

    /// Starts a transient from the converged state: the history term `g₀` (with the damping
    /// forces) and, when asked, the initial acceleration ([`Self::initial_acceleration`]).
    fn start_transient(&mut self, initial_acceleration: bool) -> Result<()> {
        // g at the initial state (dynamic: includes damping forces)
        let st0 = self.state.clone();
        for b in self.blocks.iter_mut() {
            b.hist_trial.copy_from_slice(&b.hist);
        }
        let init = self.assemble(
            &st0,
            Coeffs {
                cm: 0.0,
                ck: 1.0,
                cc: 0.0,
                dynamic: true,
                damping_derivative: false,
            },
            false,
            None,
            None,
        )?;
        self.g_committed = init.g_node.clone();
        if initial_acceleration {
            self.initial_acceleration()?;
        }
        Ok(())
    }

    /// Sets the converged state's acceleration from `M a₀ = −g₀` (the rigid bodies'
    /// coordinates included).
    fn initial_acceleration(&mut self) -> Result<()> {
        let mut st = self.state.clone();
        st.a.iter_mut().for_each(|a| *a = 0.0);
        st.qa.iter_mut().for_each(|a| *a = [0.0; 4]);
        self.update_dependent(&mut st);
        // r = M·0 + 0·g + g₀, K = M  ⇒  a₀ = −M⁻¹ g₀
        let g0 = self.g_committed.clone();
        let asm = self.assemble(
            &st,
            Coeffs {
                cm: 1.0,
                ck: 0.0,
                cc: 0.0,
                dynamic: true,
                damping_derivative: false,
            },
            true,
            None,
            Some(&g0),
        )?;
        let mut rhs: Vec<f64> = asm.r_eq.iter().map(|r| -r).collect();
        self.factor_and_solve(&mut rhs)?;
        for d in 0..st.u.len() {
            if let DofKind::Free(e) = self.kinds[d] {
                st.a[d] = rhs[e];
            }
        }
        for (b, eqs) in self.rigid_eq.iter().enumerate() {
            for (k, e) in eqs.iter().enumerate() {
                if let Some(e) = *e {
                    st.qa[b][k] = rhs[e];
                }
            }
        }
        self.update_dependent(&mut st);
        self.state = st;
        Ok(())
    }
}

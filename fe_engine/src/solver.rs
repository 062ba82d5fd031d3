//! Implicit static solution: incremental Newton–Raphson with line search and automatic
//! load-step cutback.
//!
//! Each increment `tₙ → tₙ₊₁` (pseudo-time = load factor through the amplitudes):
//! 1. predictor: `K Δu = −(R(uₙ, tₙ₊₁) + K_fp Δu_p)`, which carries the prescribed increments
//!    `Δu_p` into the free DOFs (no element distortion at the constrained boundary);
//! 2. Newton iterations `K Δu = −R`, with a line search on `s ↦ Δu·R(u + sΔu)` (secant,
//!    accepted when `|Δu·R(s)| ≤ 0.8 |Δu·R(0)|` or the residual norm decreased);
//! 3. convergence when `‖R‖∞ ≤ max(tol · F, F_floor)` (`F` = largest element/contact/external
//!    nodal force; `F_floor = 10³ ε_mach · max(modulus · element area)`, the round-off level
//!    of the internal forces),
//!    or when the Newton correction falls below 1e-11 of the displacements while
//!    `‖R‖∞ < 1e-4 F` (the residual floor of the total Lagrangian forces is `≈ E ε_mach h²`,
//!    which can exceed `tol · F` for very small loads).
//!
//! A failed increment (no convergence in `max_iterations`, an inverted element, a singular
//! tangent) is restarted from the last converged state with a quarter of the step; below
//! `dt_min` the solve stops with [`FeError::NonConvergence`] naming the increment, time and
//! residual. After an easy increment (≤ 5 iterations) the step grows by 1.5 up to `dt_max`.

use crate::error::{FeError, Result};
use crate::simulation::{Assembled, Coeffs, DofKind, Simulation, State};

/// Static step control.
#[derive(Clone, Debug)]
pub struct StaticStep {
    /// End of the step (pseudo-time; amplitudes are evaluated at it).
    pub t_end: f64,
    /// First increment.
    pub dt: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub max_iterations: usize,
    /// Relative residual tolerance.
    pub tolerance: f64,
    pub line_search: bool,
}

impl Default for StaticStep {
    fn default() -> Self {
        StaticStep {
            t_end: 1.0,
            dt: 0.1,
            dt_min: 1e-5,
            dt_max: 0.25,
            max_iterations: 25,
            tolerance: 1e-8,
            line_search: true,
        }
    }
}

impl StaticStep {
    /// One step `0 → t_end` in `n` equal increments.
    pub fn increments(t_end: f64, n: usize) -> Self {
        let dt = t_end / n as f64;
        StaticStep {
            t_end,
            dt,
            dt_min: dt * 1e-4,
            dt_max: dt,
            ..Default::default()
        }
    }
}

/// Summary of one converged increment.
#[derive(Clone, Debug)]
pub struct IncrementReport {
    pub increment: usize,
    pub time: f64,
    pub dt: f64,
    pub iterations: usize,
    /// Final relative residual.
    pub residual: f64,
    /// The increment the solver would try next (grown after an easy one), so that a caller
    /// stepping in chunks can carry the step size from one chunk into the next.
    pub next_dt: f64,
}

/// Why an increment failed.
#[derive(Clone, Debug)]
pub(crate) struct IncFail {
    pub iterations: usize,
    pub residual: f64,
    pub reason: String,
    /// A smaller increment cannot help (the factorization ran out of memory): the step stops.
    pub fatal: bool,
}

/// How a solver shortens its step after a failed increment: the log line's topic and words,
/// the factor on the step, and the step and tolerance of the error if it gets too short.
pub(crate) struct CutBack {
    pub topic: &'static str,
    pub action: &'static str,
    pub then: &'static str,
    pub factor: f64,
    pub dt_min: f64,
    pub tolerance: f64,
}

impl Simulation {
    /// After increment `inc` (from `t0`, of length `h`) failed with `f`: the failure counted,
    /// the trial state reset, and the shorter step `cut.factor · h` returned; the error of the
    /// step instead if the failure is fatal or the shorter step is below `cut.dt_min`.
    pub(crate) fn cut_back(&mut self, f: IncFail, cut: &CutBack, inc: usize, t0: f64, h: f64) -> Result<f64> {
        if f.fatal {
            return Err(FeError::OutOfMemory(f.reason));
        }
        if crate::log::enabled() {
            crate::log::line(
                cut.topic,
                format_args!(
                    "t = {:.6e}: {} after {} iterations ({}), {}",
                    t0 + h,
                    cut.action,
                    f.iterations,
                    f.reason,
                    cut.then
                ),
            );
        }
        self.stats.cutbacks += 1;
        self.stats.failed_iterations += f.iterations;
        self.reset_trial();
        let nh = h * cut.factor;
        if nh < cut.dt_min {
            return Err(FeError::NonConvergence {
                increment: inc,
                time: t0 + h,
                dt: h,
                iterations: f.iterations,
                residual: f.residual,
                tolerance: cut.tolerance,
                reason: format!("{}{}", f.reason, self.indefinite_note()),
            });
        }
        Ok(nh)
    }
}

/// Newmark data for the dynamic kinematic update.
#[derive(Clone, Copy)]
pub(crate) struct Newmark {
    pub dt: f64,
    pub beta: f64,
    pub gamma: f64,
}

/// Whether Newton is in a 2-cycle: the residual norm `rn` repeats the one two iterations back
/// (within 1 %) while the one in between differs by more than 20 %. That is the signature of a
/// contact node at the kink of its law (closed it is lifted off, open it falls back, see
/// `contact::CHATTER_SWITCHES`); a half step then lands between the two iterates. Only the
/// iteration changes, not the equations it solves.
fn two_cycle(rn: f64, prev: [f64; 2]) -> bool {
    (rn - prev[1]).abs() <= 0.01 * rn && (rn - prev[0]).abs() > 0.2 * rn.max(prev[0])
}

/// Relative residual below which a transient's Newton iteration adds the Rayleigh force's
/// `(∂K_e/∂u)[v]` term to the tangent: near the solution it restores quadratic convergence;
/// far from it (the first iterate's velocity is about −vₙ, contacts still switching) it
/// misleads more than it helps.
pub(crate) const KDV_ENGAGE: f64 = 1e-2;

/// Iteration limit, tolerance and line search of one increment's Newton iterations
/// ([`Simulation::newton`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct NewtonControl {
    pub max_iter: usize,
    /// Relative residual `‖R‖∞ / F` at which the increment has converged.
    pub tol: f64,
    pub line_search: bool,
}

/// What an increment's assemblies and state updates take: the coefficients of the effective
/// system (whose `damping_derivative` Newton switches on near the solution), the HHT history
/// term `g_n` and, in a transient, the Newmark update.
#[derive(Clone, Copy)]
struct IterationContext<'a> {
    co: Coeffs,
    g_old: Option<&'a [f64]>,
    nm: Option<Newmark>,
}

/// One Newton correction: from the iterate `base` (residual `‖R‖∞ = rn`) along `du`, with
/// `phi0 = Δu·R(base)`.
struct NewtonStep {
    base: State,
    du: Vec<f64>,
    phi0: f64,
    rn: f64,
}

/// An increment that failed after `it` iterations at relative residual `r`.
fn inc_fail(it: usize, r: f64, reason: String) -> IncFail {
    IncFail {
        iterations: it,
        residual: r,
        reason,
        fatal: false,
    }
}

/// An increment failed on an error: out of memory is fatal (a smaller increment cannot help).
fn inc_fail_on(it: usize, r: f64, e: FeError) -> IncFail {
    match e {
        FeError::OutOfMemory(reason) => IncFail {
            iterations: it,
            residual: r,
            reason,
            fatal: true,
        },
        e => inc_fail(it, r, e.to_string()),
    }
}

impl Simulation {
    /// Newmark update of velocities/accelerations of `st` from the converged state.
    pub(crate) fn newmark(&self, st: &mut State, nm: Newmark) {
        let old = &self.state;
        let (dt, b, g) = (nm.dt, nm.beta, nm.gamma);
        for d in 0..st.u.len() {
            if matches!(self.kinds[d], DofKind::Rigid(_) | DofKind::Tied(_)) {
                continue;
            }
            let a = (st.u[d] - old.u[d] - dt * old.v[d]) / (b * dt * dt) - (0.5 / b - 1.0) * old.a[d];
            st.a[d] = a;
            st.v[d] = old.v[d] + dt * ((1.0 - g) * old.a[d] + g * a);
        }
        for k in 0..st.q.len() {
            for c in 0..4 {
                let a = (st.q[k][c] - old.q[k][c] - dt * old.qv[k][c]) / (b * dt * dt) - (0.5 / b - 1.0) * old.qa[k][c];
                st.qa[k][c] = a;
                st.qv[k][c] = old.qv[k][c] + dt * ((1.0 - g) * old.qa[k][c] + g * a);
            }
        }
        self.update_dependent(st);
    }

    fn refresh(&self, st: &mut State, nm: Option<Newmark>) {
        match nm {
            Some(nm) => self.newmark(st, nm),
            None => self.update_dependent(st),
        }
    }

    /// Newton iterations for one increment; `st.time` is the target time.
    ///
    /// In a transient the tangent gets the Rayleigh force's `(∂K_e/∂u)[v]` term once the
    /// relative residual is below [`KDV_ENGAGE`].
    pub(crate) fn newton(
        &mut self,
        st: &mut State,
        co: Coeffs,
        g_old: Option<&[f64]>,
        nm: Option<Newmark>,
        control: NewtonControl,
    ) -> std::result::Result<(usize, f64, Assembled), IncFail> {
        let NewtonControl {
            max_iter,
            tol,
            line_search,
        } = control;
        for cs in self.contact_state.iter_mut() {
            for s in cs.iter_mut() {
                s.switches = 0;
            }
        }
        let mut ctx = IterationContext {
            co: Coeffs {
                damping_derivative: false,
                ..co
            },
            g_old,
            nm,
        };
        let mut asm = self.predictor(st, ctx)?;
        let mut rel = f64::NAN;
        // contact states of the previous iteration (log only: which slave nodes switch)
        let mut cs_log: Vec<Vec<(bool, bool, Option<usize>)>> = Vec::new();
        // residual norms of the last two iterations (2-cycle detection)
        let mut rn_prev = [f64::NAN; 2];
        for it in 0..=max_iter {
            let rn = inf_norm(&asm.r_eq);
            let cycling = two_cycle(rn, rn_prev);
            rn_prev = [rn, rn_prev[0]];
            let scale = asm.force_scale.max(1e-300);
            rel = rn / scale;
            if crate::log::enabled() {
                self.log_iteration(st, it, (rn, rel), &asm, &mut cs_log);
            }
            if !rel.is_finite() {
                return Err(inc_fail(it, rel, "the residual is not finite".into()));
            }
            if rn <= (tol * scale).max(self.force_floor) || rn == 0.0 {
                return Ok((it, rel, asm));
            }
            if it == max_iter {
                break;
            }
            self.stats.newton_iterations += 1;
            let mut du: Vec<f64> = asm.r_eq.iter().map(|r| -r).collect();
            self.factor_and_solve_corrected(&mut du)
                .map_err(|e| inc_fail_on(it, rel, e))?;
            if cycling {
                // a contact kink between the two iterates: take half the step
                if crate::log::enabled() {
                    crate::log::line(
                        "newton",
                        format_args!("t = {:.6e} iteration {it}: 2-cycle, half step", st.time),
                    );
                }
                du.iter_mut().for_each(|x| *x *= 0.5);
            }
            let phi0: f64 = du.iter().zip(&asm.r_eq).map(|(a, b)| a * b).sum();
            // round-off stagnation: a correction below 1e-11 of the displacement level
            let tiny_step = inf_norm(&du) <= 1e-11 * inf_norm(&st.u).max(inf_norm(&du).min(0.0) + 1e-300) && rel < 1e-4;
            let step = NewtonStep {
                base: st.clone(),
                du,
                phi0,
                rn,
            };
            // the Rayleigh force's (∂K_e/∂u)[v] term only near the solution: far from it the
            // iterate's velocity (at first −vₙ) makes that term a poor guide
            ctx.co.damping_derivative = rel < KDV_ENGAGE;
            let accepted = self
                .take_step(st, &step, ctx, line_search)
                .map_err(|()| inc_fail(it, rel, "an element inverted along the Newton direction".into()))?;
            asm = match accepted {
                Some(a) => a,
                None => self
                    .assemble(st, ctx.co, true, None, g_old)
                    .map_err(|e| inc_fail_on(it, rel, e))?,
            };
            if tiny_step {
                let r = inf_norm(&asm.r_eq) / asm.force_scale.max(1e-300);
                if crate::log::enabled() {
                    crate::log::line(
                        "newton",
                        format_args!(
                            "t = {:.6e}: converged to round-off (relative correction < 1e-11, residual {r:.3e})",
                            st.time
                        ),
                    );
                }
                return Ok((it + 1, r, asm));
            }
        }
        Err(inc_fail(
            max_iter,
            rel,
            format!("residual still above tolerance after {max_iter} iterations"),
        ))
    }

    /// The increment's predictor: when the prescribed values change over the increment,
    /// `K Δu = −(R + K_fp Δu_p)` carries their increments `Δu_p` into the free DOFs, and the
    /// prescribed DOFs take their new values. Returns the assembly (with the tangent) at the
    /// predicted state.
    fn predictor(&mut self, st: &mut State, ctx: IterationContext) -> std::result::Result<Assembled, IncFail> {
        let IterationContext { co, g_old, nm } = ctx;
        let mut up = st.u.clone();
        self.apply_prescribed(st.time, &mut up);
        let mut du_p = vec![0.0; up.len()];
        let mut any_p = false;
        for d in 0..up.len() {
            if matches!(self.kinds[d], DofKind::Prescribed) {
                du_p[d] = up[d] - st.u[d];
                any_p |= du_p[d] != 0.0;
            }
        }
        self.refresh(st, nm);
        let mut asm = self
            .assemble(st, co, true, if any_p { Some(&du_p) } else { None }, g_old)
            .map_err(|e| inc_fail_on(0, f64::NAN, e))?;
        if any_p {
            let kp = asm.kp.take().unwrap();
            let mut rhs: Vec<f64> = asm.r_eq.iter().zip(&kp).map(|(r, k)| -(r + k)).collect();
            self.factor_and_solve(&mut rhs)
                .map_err(|e| inc_fail_on(0, f64::NAN, e))?;
            self.add_increment(st, &rhs, 1.0);
            for (d, &ud) in up.iter().enumerate() {
                if matches!(self.kinds[d], DofKind::Prescribed) {
                    st.u[d] = ud;
                }
            }
            self.refresh(st, nm);
            asm = self
                .assemble(st, co, true, None, g_old)
                .map_err(|e| inc_fail_on(0, f64::NAN, e))?;
        }
        Ok(asm)
    }

    /// One iteration's log line: the residual `(|R|∞, relative)`, the equation where it is
    /// largest and the contact nodes that switched since the last iteration.
    fn log_iteration(
        &self,
        st: &State,
        it: usize,
        (rn, rel): (f64, f64),
        asm: &Assembled,
        cs_log: &mut Vec<Vec<(bool, bool, Option<usize>)>>,
    ) {
        let worst = asm
            .r_eq
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |a, (i, r)| if r.abs() > a.1 { (i, r.abs()) } else { a });
        crate::log::line(
            "newton",
            format_args!(
                "t = {:.6e} iteration {it}: |R|inf = {rn:.3e}, relative {rel:.3e} at {}{}",
                st.time,
                self.equation_name(worst.0),
                self.contact_changes(cs_log)
            ),
        );
    }

    /// Moves `st` from `step.base` along the Newton correction: the full step when it is
    /// accepted (or without line search), else the secant line search
    /// ([`Self::secant_line_search`]); when an element inverts, the step is halved until the
    /// elements are valid ([`Self::halve_until_valid`]). Returns the assembly at the new
    /// iterate when it was made with the tangent on the way, `None` when the iterate is yet to
    /// be assembled; `Err` when no step along the correction keeps the elements valid.
    fn take_step(
        &mut self,
        st: &mut State,
        step: &NewtonStep,
        ctx: IterationContext,
        line_search: bool,
    ) -> std::result::Result<Option<Assembled>, ()> {
        let IterationContext { co, g_old, nm } = ctx;
        let du = &step.du;
        self.add_increment(st, du, 1.0);
        self.refresh(st, nm);
        let a1 = self.assemble(st, co, true, None, g_old);
        let mut accepted = None;
        let mut bad = false;
        match a1 {
            Ok(a1) => {
                let phi1: f64 = du.iter().zip(&a1.r_eq).map(|(a, b)| a * b).sum();
                let rn1 = inf_norm(&a1.r_eq);
                if !line_search || phi1.abs() <= 0.8 * step.phi0.abs() || rn1 < step.rn {
                    accepted = Some(a1);
                } else if !phi1.is_finite() {
                    bad = true;
                } else {
                    self.secant_line_search(st, step, ctx, phi1);
                }
            }
            Err(_) => {
                bad = true;
            }
        }
        if bad {
            match self.halve_until_valid(st, step, ctx) {
                Some(a) => accepted = Some(a),
                None => return Err(()),
            }
        }
        Ok(accepted)
    }

    /// Secant line search on `φ(s) = Δu·R(u + sΔu)` from `φ(0) = step.phi0`, `φ(1) = phi1`:
    /// at most four trials, stopping at `|φ(s)| ≤ 0.8 |φ(0)|`; `st` is set to the base plus the
    /// best step found.
    fn secant_line_search(&mut self, st: &mut State, step: &NewtonStep, ctx: IterationContext, phi1: f64) {
        let IterationContext { co, g_old, nm } = ctx;
        let (du, base, phi0) = (&step.du, &step.base, step.phi0);
        let (mut s0, mut f0, mut s1, mut f1) = (0.0, phi0, 1.0, phi1);
        let mut best = (1.0, phi1.abs());
        for _ in 0..4 {
            let mut s = if (f1 - f0).abs() > 0.0 {
                s1 - f1 * (s1 - s0) / (f1 - f0)
            } else {
                0.5 * s1
            };
            if !(s > 0.05 && s < 1.0 && s.is_finite()) {
                s = 0.5 * best.0;
            }
            let mut trial = base.clone();
            self.add_increment(&mut trial, du, s);
            self.refresh(&mut trial, nm);
            match self.assemble(&trial, co, false, None, g_old) {
                Ok(a) => {
                    let f: f64 = du.iter().zip(&a.r_eq).map(|(x, y)| x * y).sum();
                    if f.abs() < best.1 {
                        best = (s, f.abs());
                    }
                    if f.abs() <= 0.8 * phi0.abs() {
                        break;
                    }
                    s0 = s1;
                    f0 = f1;
                    s1 = s;
                    f1 = f;
                }
                Err(_) => {
                    s1 = s;
                    f1 = f64::INFINITY;
                    let _ = (s0, f0);
                }
            }
        }
        *st = base.clone();
        self.add_increment(st, du, best.0);
        self.refresh(st, nm);
    }

    /// Halves the step along the correction (1/2 down to 1/64) until the elements are valid
    /// again; returns the assembly (with the tangent) there, `None` when none is.
    fn halve_until_valid(&mut self, st: &mut State, step: &NewtonStep, ctx: IterationContext) -> Option<Assembled> {
        let IterationContext { co, g_old, nm } = ctx;
        let mut s = 0.5;
        for _ in 0..6 {
            *st = step.base.clone();
            self.add_increment(st, &step.du, s);
            self.refresh(st, nm);
            if let Ok(a) = self.assemble(st, co, true, None, g_old) {
                return Some(a);
            }
            s *= 0.5;
        }
        None
    }

    /// Static solution from the current (converged) time to `step.t_end`; `on_increment`
    /// is called after each converged increment.
    pub fn solve_static(
        &mut self,
        step: &StaticStep,
        on_increment: impl FnMut(&Simulation) -> Result<()>,
    ) -> Result<Vec<IncrementReport>> {
        self.solve_static_with(step, |_, _| {}, on_increment)
    }

    /// As [`Simulation::solve_static`], with an initial guess: `predictor(sim, trial)` is called
    /// on every increment's trial state (a copy of the converged state whose `time` is the
    /// increment's end) before Newton, and may set its displacements. The converged state (the
    /// reference of friction slips and plastic history) is unchanged. When the guess already
    /// holds the prescribed values at the new time, the linear predictor step is skipped and
    /// Newton starts from the guess (e.g. steady rolling: the deformation field advected by the
    /// rolled angle).
    pub fn solve_static_with(
        &mut self,
        step: &StaticStep,
        mut predictor: impl FnMut(&Simulation, &mut State),
        mut on_increment: impl FnMut(&Simulation) -> Result<()>,
    ) -> Result<Vec<IncrementReport>> {
        let mut reports = Vec::new();
        let mut dt = step.dt.min(step.dt_max.max(step.dt));
        let t_end = step.t_end;
        let eps = 1e-12 * t_end.abs().max(1.0);
        let mut inc = 0;
        while self.state.time < t_end - eps {
            inc += 1;
            let t0 = self.state.time;
            let h = dt.min(t_end - t0);
            let mut st = self.state.clone();
            st.time = t0 + h;
            predictor(&*self, &mut st);
            for b in self.blocks.iter_mut() {
                b.hist_trial.copy_from_slice(&b.hist);
            }
            match self.newton(
                &mut st,
                Coeffs::stat(),
                None,
                None,
                NewtonControl {
                    max_iter: step.max_iterations,
                    tol: step.tolerance,
                    line_search: step.line_search,
                },
            ) {
                Ok((its, res, asm)) => {
                    self.stats.increments += 1;
                    self.commit(st);
                    self.g_committed = asm.g_node;
                    // grown from the step, not from `h`: a last increment cut short by t_end
                    // (the only one with h < dt) reports the step it was cut from
                    if its <= 5 {
                        dt = (dt * 1.5).min(step.dt_max);
                    }
                    reports.push(IncrementReport {
                        increment: inc,
                        time: self.state.time,
                        dt: h,
                        iterations: its,
                        residual: res,
                        next_dt: dt,
                    });
                    on_increment(self)?;
                }
                Err(f) => {
                    let cut = CutBack {
                        topic: "static",
                        action: "increment failed",
                        then: "cut back",
                        factor: 0.25,
                        dt_min: step.dt_min,
                        tolerance: step.tolerance,
                    };
                    dt = self.cut_back(f, &cut, inc, t0, h)?;
                }
            }
        }
        Ok(reports)
    }

    /// Log only: the slave nodes whose contact state (active, sliding, master segment) changed
    /// since the states in `prev` (then updated), as a short text.
    fn contact_changes(&self, prev: &mut Vec<Vec<(bool, bool, Option<usize>)>>) -> String {
        let now: Vec<Vec<(bool, bool, Option<usize>)>> = self
            .contact_state
            .iter()
            .map(|c| c.iter().map(|s| (s.active, s.sliding, s.segment)).collect())
            .collect();
        let mut out = String::new();
        if prev.len() == now.len() {
            let (mut na, mut ns, mut ng) = (0, 0, 0);
            let mut ex = Vec::new();
            for (ci, (p, n)) in prev.iter().zip(&now).enumerate() {
                for (k, (a, b)) in p.iter().zip(n).enumerate() {
                    na += (a.0 != b.0) as usize;
                    ns += (a.1 != b.1 && b.0) as usize;
                    ng += (a.2 != b.2 && a.2.is_some() && b.2.is_some()) as usize;
                    if (a.0 != b.0 || (a.2 != b.2 && a.2.is_some() && b.2.is_some())) && ex.len() < 4 {
                        ex.push(format!("{}:{}", ci, self.model.contacts[ci].slave_nodes[k]));
                    }
                }
            }
            out = format!(
                "; contact changes: active {na}, slip {ns}, segment {ng} [{}]",
                ex.join(" ")
            );
        }
        *prev = now;
        out
    }

    /// Restores trial history and contact state from the converged state.
    pub(crate) fn reset_trial(&mut self) {
        for b in self.blocks.iter_mut() {
            b.hist_trial.copy_from_slice(&b.hist);
        }
        for cs in self.contact_state.iter_mut() {
            for s in cs.iter_mut() {
                s.trial = s.traction;
            }
        }
    }
}

pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

//! Consistent identification: fit the ring model's parameters so that the model, run through the
//! same virtual tests, reproduces measured responses (FE or rig histories).
//!
//! The thesis identifies each damper with a single-mass formula; applied to a system that is a
//! rigid ring (several coupled modes) the method is biased (README, "Identification bias"). Here the
//! static stiffnesses stay as the static tests gave them and the dampers are found by least squares
//! on the responses: for parameters θ (log-scaled, so they stay positive), residuals
//! `r_k(θ) = (y_model,k(θ) − y_target,k) / rms_k` over each test's window, minimised by
//! Levenberg–Marquardt (Marquardt's diagonal scaling, forward-difference Jacobian, 3 × 3 … n × n
//! normal equations solved by Cholesky).
//!
//! | test | response | fitted parameters it informs |
//! |---|---|---|
//! | `tread-drop` | tread height | cvr |
//! | `drop` | hub height | cbz = cbx (with cvr) |
//! | `rotation` | sidewall twist after release | cbθ |
//! | `lateral` | belt lateral displacement after release | cby |
//! | `tilt` | belt tilt after release | cbγ |
//! | `spindle-lateral` | rim lateral displacement after release | cl (→ the contact damper c_cy), on soil cl,soil |
//!
//! Each test's residual is normalised by the RMS of its target's deviation from its final value, so
//! every test weighs the same whatever its units.

use crate::paramfile::{ParamSet, SurfaceTable};
use crate::params::{RigidParams, SoilParams, TireParams};
use crate::virtual_tests::{self as vt, Context, Report, TestError};

/// A test whose response the fit can use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FitTest {
    /// Tread drop (tread height).
    TreadDrop,
    /// Whole-tire drop (hub height).
    Drop,
    /// Rotation (twist).
    Rotation,
    /// Lateral (belt y).
    Lateral,
    /// Tilt (belt tilt).
    Tilt,
    /// Spindle lateral (rim y).
    SpindleLateral,
}

impl FitTest {
    /// All tests, in the order the thesis ran them.
    pub const ALL: [FitTest; 6] = [FitTest::TreadDrop, FitTest::Drop, FitTest::Rotation, FitTest::Lateral, FitTest::Tilt, FitTest::SpindleLateral];

    /// The test's name (as in `ringsim`).
    pub fn name(self) -> &'static str {
        match self {
            FitTest::TreadDrop => "tread-drop",
            FitTest::Drop => "drop",
            FitTest::Rotation => "rotation",
            FitTest::Lateral => "lateral",
            FitTest::Tilt => "tilt",
            FitTest::SpindleLateral => "spindle-lateral",
        }
    }

    /// By name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The history column the fit compares.
    pub fn channel(self) -> &'static str {
        match self {
            FitTest::TreadDrop => "tread_z_m",
            FitTest::Drop => "rim_z_m",
            FitTest::Rotation => "twist_rad",
            FitTest::Lateral => "belt_y_m",
            FitTest::Tilt => "tilt_rad",
            FitTest::SpindleLateral => "rim_y_m",
        }
    }

    /// Start of the window compared: after release for the release tests, from the start for drops.
    pub fn window_start(self, ctx: &Context) -> f64 {
        let c = &ctx.config;
        match self {
            FitTest::TreadDrop | FitTest::Drop => 0.0,
            FitTest::Rotation | FitTest::Lateral | FitTest::Tilt => c.sidewall.ramp + c.sidewall.hold,
            FitTest::SpindleLateral => c.spindle.ramp + c.spindle.hold,
        }
    }

    /// The parameter (key) this test informs most, on `soil` or not.
    pub fn parameter(self, soil: bool) -> &'static str {
        match self {
            FitTest::TreadDrop => "cvr",
            FitTest::Drop => "cbz",
            FitTest::Rotation => "cbtheta",
            FitTest::Lateral => "cby",
            FitTest::Tilt => "cbgamma",
            FitTest::SpindleLateral => {
                if soil {
                    "cl_soil"
                } else {
                    "cl"
                }
            }
        }
    }

    /// Run the test on the model of `ctx`.
    pub fn run(self, ctx: &Context) -> Result<Report, TestError> {
        match self {
            FitTest::TreadDrop => vt::tread_drop(ctx),
            FitTest::Drop => vt::drop(ctx),
            FitTest::Rotation => vt::rotation(ctx),
            FitTest::Lateral => vt::lateral(ctx),
            FitTest::Tilt => vt::tilt(ctx),
            FitTest::SpindleLateral => vt::spindle_lateral(ctx),
        }
    }
}

/// A measured response to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The test.
    pub test: FitTest,
    /// Surface it was measured on.
    pub surface: String,
    /// Times, s.
    pub time: Vec<f64>,
    /// Response (the test's channel, SI).
    pub value: Vec<f64>,
}

impl Target {
    /// The target a report of `test` holds (its channel).
    pub fn from_report(test: FitTest, r: &Report) -> Option<Self> {
        Some(Self { test, surface: r.surface.clone(), time: r.history.column("time_s")?.to_vec(), value: r.history.column(test.channel())?.to_vec() })
    }
}

impl Target {
    /// Write as CSV: header `time_s,<channel>`, one row per sample (the FE pipeline writes its
    /// virtual tests' responses this way; `ringsim identify --fit --targets DIR` reads them).
    pub fn to_csv(&self) -> String {
        let mut s = format!("time_s,{}\n", self.test.channel());
        for (t, v) in self.time.iter().zip(&self.value) {
            s.push_str(&format!("{t:?},{v:?}\n"));
        }
        s
    }

    /// The file name a target is stored under: `<surface>_<test>.csv`.
    pub fn file_name(test: FitTest, surface: &str) -> String {
        format!("{surface}_{}.csv", test.name())
    }

    /// Read a target written by [`Target::to_csv`].
    pub fn read_csv(path: &std::path::Path, test: FitTest, surface: &str) -> Result<Self, FitError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FitError::Input(format!("{file}: cannot read: {e}")))?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        let want = format!("time_s,{}", test.channel());
        if header.trim() != want {
            return Err(FitError::Input(format!("{file}: header `{header}`, expected `{want}`")));
        }
        let (mut time, mut value) = (Vec::new(), Vec::new());
        for (i, l) in lines.enumerate() {
            if l.trim().is_empty() {
                continue;
            }
            let mut it = l.split(',').map(|x| x.trim().parse::<f64>().ok().filter(|v| v.is_finite()));
            match (it.next().flatten(), it.next().flatten()) {
                (Some(t), Some(v)) if time.last().is_none_or(|&p| t > p) => {
                    time.push(t);
                    value.push(v);
                }
                _ => return Err(FitError::Input(format!("{file}:{}: expected increasing `time_s,value` numbers, found `{l}`", i + 2))),
            }
        }
        if time.len() < 10 {
            return Err(FitError::Input(format!("{file}: needs at least 10 samples")));
        }
        Ok(Self { test, surface: surface.to_string(), time, value })
    }
}

/// The targets the model of each context produces itself: every test on the first (rigid road)
/// context, the spindle test on the others (soils). What `ringsim identify --fit` fits without
/// `--targets`: the thesis-method values are then biased and the fit returns the set.
pub fn targets_from_model(contexts: &[Context]) -> Result<Vec<Target>, FitError> {
    let mut out = Vec::new();
    for (i, c) in contexts.iter().enumerate() {
        let tests: &[FitTest] = if i == 0 { &FitTest::ALL } else { &[FitTest::SpindleLateral] };
        for t in tests {
            let r = t.run(c)?;
            out.push(Target::from_report(*t, &r).ok_or_else(|| FitError::Input(format!("{} has no `{}` history", t.name(), t.channel())))?);
        }
    }
    Ok(out)
}

/// The parameters a set of targets can inform (each test's own parameter), in order.
pub fn parameters_for(targets: &[Target], contexts: &[Context]) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for t in targets {
        let soil = contexts.iter().find(|c| c.surface() == t.surface).is_some_and(|c| c.model.on_soil());
        let k = t.test.parameter(soil);
        if !(t.test == FitTest::Drop && soil) && !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParameter {
    /// Key.
    pub key: &'static str,
    /// Value the thesis's single-mass formulas give from the targets (where they apply).
    pub thesis_method: Option<f64>,
    /// Starting value.
    pub start: f64,
    /// Fitted value.
    pub fitted: f64,
}

/// How well the model reproduces one target.
#[derive(Debug, Clone, PartialEq)]
pub struct TestResidual {
    /// Test.
    pub test: FitTest,
    /// Surface.
    pub surface: String,
    /// RMS of (model − target) over the window, relative to the target's RMS deviation, at the start.
    pub start: f64,
    /// The same with the thesis-method parameters.
    pub thesis_method: f64,
    /// The same with the fitted parameters.
    pub fitted: f64,
}

/// The outcome of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Parameters.
    pub parameters: Vec<FittedParameter>,
    /// Residual per test.
    pub residuals: Vec<TestResidual>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// The set with the fitted values.
    pub set: ParamSet,
    /// The set with the thesis-method values.
    pub thesis_set: ParamSet,
}

/// A fit could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// A virtual test failed.
    #[error(transparent)]
    Test(#[from] TestError),
    /// Nothing to fit or inconsistent inputs.
    #[error("{0}")]
    Input(String),
}

/// Value of `key` in `set` at its first load (tire or the surface's group).
pub fn get_param(set: &ParamSet, surface: &str, key: &str) -> Option<f64> {
    if let Some(i) = TireParams::SPECS.iter().position(|s| s.key == key) {
        return Some(set.tire[0].to_array()[i]);
    }
    let s = set.surface(surface).ok()?;
    match &s.table {
        SurfaceTable::Rigid(v) => RigidParams::SPECS.iter().position(|s| s.key == key).map(|i| v[0].to_array()[i]),
        SurfaceTable::Soil { params, .. } => SoilParams::SPECS.iter().position(|s| s.key == key).map(|i| params[0].to_array()[i]),
    }
}

/// Set `key` to `value` at every load (tire group, or every surface holding the key). The paired
/// sidewall dampers move together: cbz sets cbx too (the thesis's cbx = cbz).
pub fn set_param(set: &mut ParamSet, key: &str, value: f64) -> bool {
    let mut done = false;
    let keys: &[&str] = if key == "cbz" { &["cbz", "cbx"] } else { std::slice::from_ref(&key) };
    for k in keys {
        if let Some(i) = TireParams::SPECS.iter().position(|s| s.key == *k) {
            for p in &mut set.tire {
                let mut a = p.to_array();
                a[i] = value;
                *p = TireParams::from_array(a);
            }
            done = true;
        }
        for s in &mut set.surfaces {
            match &mut s.table {
                SurfaceTable::Rigid(v) => {
                    if let Some(i) = RigidParams::SPECS.iter().position(|s| s.key == *k) {
                        for p in v.iter_mut() {
                            let mut a = p.to_array();
                            a[i] = value;
                            *p = RigidParams::from_array(a);
                        }
                        done = true;
                    }
                }
                SurfaceTable::Soil { params, .. } => {
                    if let Some(i) = SoilParams::SPECS.iter().position(|s| s.key == *k) {
                        for p in params.iter_mut() {
                            let mut a = p.to_array();
                            a[i] = value;
                            *p = SoilParams::from_array(a);
                        }
                        done = true;
                    }
                }
            }
        }
    }
    done
}

/// Linear interpolation of a history at `t`.
fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    if x <= t[0] {
        return y[0];
    }
    if x >= t[t.len() - 1] {
        return y[y.len() - 1];
    }
    let j = t.partition_point(|&v| v <= x);
    let i = j - 1;
    y[i] + (x - t[i]) / (t[j] - t[i]) * (y[j] - y[i])
}

/// Residual vector of one target for the model of `ctx`, and its relative RMS.
fn residual(ctx: &Context, target: &Target, out: &mut Vec<f64>) -> Result<f64, TestError> {
    let report = target.test.run(ctx)?;
    let (tm, ym) = (report.history.column("time_s").unwrap_or(&[]), report.history.column(target.test.channel()).unwrap_or(&[]));
    if tm.is_empty() {
        return Err(TestError::NoResult { test: "fit", reason: format!("{} has no `{}` history", target.test.name(), target.test.channel()) });
    }
    let t0 = target.test.window_start(ctx);
    let last = *target.value.last().unwrap_or(&0.0);
    let pts: Vec<(f64, f64)> = target.time.iter().zip(&target.value).filter(|(t, _)| **t >= t0).map(|(t, y)| (*t, *y)).collect();
    let scale = (pts.iter().map(|(_, y)| (y - last) * (y - last)).sum::<f64>() / pts.len().max(1) as f64).sqrt().max(1e-300);
    let n = (pts.len() as f64).sqrt();
    let mut ss = 0.0;
    for (t, y) in pts {
        let r = (interp(tm, ym, t) - y) / scale / n;
        ss += r * r;
        out.push(r);
    }
    Ok(ss.sqrt())
}

/// The free vibration the thesis reads from a response (its first two peaks): drops about
/// their final height (compression positive) from the first motion, release tests about zero
/// from the release. A release response too short for two peaks (a target that stops after 1.7
/// periods) is read from its first two troughs instead (half a period and one and a half after
/// the release): the same log decrement and period for a linear system.
pub fn free_response(tg: &Target, ctx: &Context) -> Option<crate::identify::FreeVibration> {
    free_response_of(tg, ctx, false).or_else(|| free_response_of(tg, ctx, true))
}

/// [`free_response`] from the peaks (`troughs` false) or from the troughs.
fn free_response_of(tg: &Target, ctx: &Context, troughs: bool) -> Option<crate::identify::FreeVibration> {
    let last = *tg.value.last()?;
    let t0 = tg.test.window_start(ctx);
    let (x, start): (Vec<f64>, f64) = match tg.test {
        FitTest::TreadDrop | FitTest::Drop => {
            if troughs {
                return None;
            }
            let top = tg.value[0];
            let start = tg.time.iter().zip(&tg.value).find(|(_, z)| **z < top - 1e-4).map(|(t, _)| *t).unwrap_or(t0);
            (tg.value.iter().map(|z| last - z).collect(), start)
        }
        _ if troughs => (tg.value.iter().map(|v| -v).collect(), t0),
        _ => (tg.value.clone(), t0),
    };
    crate::identify::free_vibration(&tg.time, &x, 0.0, start)
}

/// Frequency and decay of a free response (`free_response`): what a vehicle engineer compares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseShape {
    /// Damped frequency, Hz.
    pub frequency_hz: f64,
    /// Ratio of the second peak to the first (`e^{−δ}`).
    pub decay_ratio: f64,
}

impl ResponseShape {
    fn of(fv: &crate::identify::FreeVibration) -> Self {
        Self { frequency_hz: fv.frequency_hz(), decay_ratio: fv.x2 / fv.x1 }
    }
}

/// A measured response next to the model's with two parameter sets.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseMatch {
    pub test: FitTest,
    pub surface: String,
    /// The target's (the FE tire's).
    pub target: Option<ResponseShape>,
    /// The ring model's with the thesis-method set.
    pub thesis_method: Option<ResponseShape>,
    /// The ring model's with the fitted set.
    pub fitted: Option<ResponseShape>,
}

/// Runs each target's test on the thesis-method and the fitted sets of `result` (the settings of
/// `contexts`) and compares the frequency and decay of the responses with the target's.
pub fn response_matches(result: &FitResult, targets: &[Target], contexts: &[Context]) -> Result<Vec<ResponseMatch>, FitError> {
    let mut out = Vec::new();
    for tg in targets {
        let base = contexts.iter().find(|c| c.surface() == tg.surface).ok_or_else(|| FitError::Input(format!("no context for `{}`", tg.surface)))?;
        // the model's response is read like the target's (peaks, or troughs for a short target)
        let troughs = free_response_of(tg, base, false).is_none();
        let shape = |set: &ParamSet| -> Result<Option<ResponseShape>, FitError> {
            let ctx = Context::new(set, &tg.surface, base.load(), base.model.options, base.config.clone(), base.dt, base.max_step)?;
            let report = tg.test.run(&ctx)?;
            let Some(model) = Target::from_report(tg.test, &report) else { return Ok(None) };
            Ok(free_response_of(&model, &ctx, troughs).map(|fv| ResponseShape::of(&fv)))
        };
        out.push(ResponseMatch {
            test: tg.test,
            surface: tg.surface.clone(),
            target: free_response_of(tg, base, troughs).map(|fv| ResponseShape::of(&fv)),
            thesis_method: shape(&result.thesis_set)?,
            fitted: shape(&result.set)?,
        });
    }
    Ok(out)
}

/// The thesis's single-mass formulas applied to the targets: what the thesis would tabulate.
/// Uses the stiffnesses and masses of `set` (the static tests'). Returns (key, value) pairs.
pub fn thesis_method(set: &ParamSet, targets: &[Target], contexts: &[Context]) -> Vec<(&'static str, f64)> {
    use crate::identify::{damping_from_ratio, series_remainder};
    let mut out = Vec::new();
    let mut cvr = None;
    for tg in targets {
        let Some(ctx) = contexts.iter().find(|c| c.surface() == tg.surface) else { continue };
        let t = ctx.model.tire;
        let soil = ctx.model.on_soil();
        let Some(fv) = free_response(tg, ctx) else { continue };
        let _ = set;
        match tg.test {
            FitTest::TreadDrop => {
                let v = damping_from_ratio(fv.xi, t.kvr, t.mtread);
                cvr = Some(v);
                out.push(("cvr", v));
            }
            FitTest::Drop if !soil => {
                let ktot = crate::identify::series(t.kbz, t.kvr);
                let ctot = damping_from_ratio(fv.xi, ktot, t.ma + t.mb);
                let cv = cvr.unwrap_or(t.cvr);
                out.push(("cbz", series_remainder(ctot, cv)));
            }
            FitTest::Rotation => out.push(("cbtheta", fv.damping(t.iby))),
            FitTest::Lateral => out.push(("cby", fv.damping(t.mb))),
            FitTest::Tilt => out.push(("cbgamma", fv.damping(t.ibx))),
            FitTest::SpindleLateral => out.push((if soil { "cl_soil" } else { "cl" }, fv.damping(t.ma + t.mb))),
            FitTest::Drop => {}
        }
    }
    out
}

/// Fit `params` (keys) of `set` to `targets`. `contexts` give the scenario settings, steps and
/// options per surface (their own models are replaced by the fitted set's). Starts from
/// `start` values where given, else from the thesis-method values, else from the set.
pub fn fit(set: &ParamSet, targets: &[Target], params: &[&'static str], contexts: &[Context], start: &[(&str, f64)]) -> Result<FitResult, FitError> {
    if targets.is_empty() || params.is_empty() {
        return Err(FitError::Input("nothing to fit: give at least one target and one parameter".into()));
    }
    for t in targets {
        if !contexts.iter().any(|c| c.surface() == t.surface) {
            return Err(FitError::Input(format!("no context for the surface `{}` of the {} target", t.surface, t.test.name())));
        }
    }
    let thesis = thesis_method(set, targets, contexts);
    let initial: Vec<f64> = params
        .iter()
        .map(|k| {
            start
                .iter()
                .find(|(s, _)| s == k)
                .map(|(_, v)| *v)
                .or_else(|| thesis.iter().find(|(s, _)| s == k).map(|(_, v)| *v).filter(|v| v.is_finite() && *v > 0.0))
                .or_else(|| contexts.iter().find_map(|c| get_param(set, c.surface(), k)))
                .unwrap_or(1.0)
        })
        .collect();
    let build = |theta: &[f64]| -> ParamSet {
        let mut s = set.clone();
        for (k, v) in params.iter().zip(theta) {
            set_param(&mut s, k, v.exp());
        }
        s
    };
    let eval = |theta: &[f64], per_test: Option<&mut Vec<f64>>| -> Result<Vec<f64>, TestError> {
        let s = build(theta);
        let mut r = Vec::new();
        let mut rms = Vec::new();
        for tg in targets {
            let base = contexts.iter().find(|c| c.surface() == tg.surface).ok_or_else(|| TestError::Input("no context".into()))?;
            let ctx = Context::new(&s, &tg.surface, base.load(), base.model.options, base.config.clone(), base.dt, base.max_step)?;
            rms.push(residual(&ctx, tg, &mut r)?);
        }
        if let Some(p) = per_test {
            *p = rms;
        }
        Ok(r)
    };
    let mut theta: Vec<f64> = initial.iter().map(|v| v.max(1e-12).ln()).collect();
    let mut start_rms = Vec::new();
    let mut r = eval(&theta, Some(&mut start_rms))?;
    let cost = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let mut lambda = 1e-3;
    let n = theta.len();
    let mut iterations = 0;
    for _ in 0..40 {
        iterations += 1;
        let c0 = cost(&r);
        // Jacobian by forward differences in log space
        let h = 1e-4;
        let mut jac = vec![vec![0.0; r.len()]; n];
        for j in 0..n {
            let mut tp = theta.clone();
            tp[j] += h;
            let rp = eval(&tp, None)?;
            for (i, (a, b)) in rp.iter().zip(&r).enumerate() {
                jac[j][i] = (a - b) / h;
            }
        }
        let mut jtj = vec![vec![0.0; n]; n];
        let mut jtr = vec![0.0; n];
        for a in 0..n {
            for b in 0..n {
                jtj[a][b] = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum();
            }
            jtr[a] = jac[a].iter().zip(&r).map(|(x, y)| x * y).sum();
        }
        let mut improved = false;
        for _ in 0..12 {
            let mut m = jtj.clone();
            for a in 0..n {
                m[a][a] += lambda * jtj[a][a].max(1e-12);
            }
            let Some(step) = cholesky_solve(&m, &jtr.iter().map(|v| -v).collect::<Vec<_>>()) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = theta.iter().zip(&step).map(|(t, d)| t + d.clamp(-2.0, 2.0)).collect();
            let rt = eval(&trial, None)?;
            if cost(&rt) < c0 {
                let small = step.iter().all(|d| d.abs() < 1e-7);
                theta = trial;
                r = rt;
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                if small {
                    break;
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved || (c0 - cost(&r)).abs() <= 1e-14 * c0.max(1e-300) {
            break;
        }
    }
    let mut fitted_rms = Vec::new();
    eval(&theta, Some(&mut fitted_rms))?;
    let thesis_theta: Vec<f64> = params
        .iter()
        .zip(&initial)
        .map(|(k, v0)| thesis.iter().find(|(s, _)| s == k).map(|(_, v)| *v).filter(|v| v.is_finite() && *v > 0.0).unwrap_or(*v0).ln())
        .collect();
    let mut thesis_rms = Vec::new();
    eval(&thesis_theta, Some(&mut thesis_rms))?;
    let parameters = params
        .iter()
        .zip(&initial)
        .zip(&theta)
        .map(|((k, s0), t)| FittedParameter { key: k, thesis_method: thesis.iter().find(|(s, _)| s == k).map(|(_, v)| *v), start: *s0, fitted: t.exp() })
        .collect();
    let residuals = targets
        .iter()
        .enumerate()
        .map(|(i, tg)| TestResidual { test: tg.test, surface: tg.surface.clone(), start: start_rms[i], thesis_method: thesis_rms[i], fitted: fitted_rms[i] })
        .collect();
    Ok(FitResult { parameters, residuals, iterations, set: build(&theta), thesis_set: build(&thesis_theta) })
}

/// Solve the symmetric positive definite system `a x = b` (small, dense) by Cholesky.
fn cholesky_solve(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 0.0 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (y[i] - ((i + 1)..n).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    Some(x)
}

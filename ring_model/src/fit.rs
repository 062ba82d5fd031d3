//! Consistent identification: fit the ring model's parameters so that the model, run through the
//! same virtual tests, reproduces measured responses (FE or rig histories).
//!
//! The thesis identifies each damper with a single-mass formula; applied to a system that is a
//! rigid ring (several coupled modes) the method is biased (README, "Identification bias"). Here the
//! static stiffnesses stay as the static tests gave them and the dampers are found by least squares
//! on the responses, parameters θ log-scaled (so they stay positive), minimised by
//! Levenberg–Marquardt (Marquardt's diagonal scaling, forward-difference Jacobian, n × n normal
//! equations solved by Cholesky). Each test's residual is
//!
//! `r = [ (y_m(w(t_i)) − y(t_i)) / (rms √N) ]_i ⊕ [ 5 ln(τ_m/τ) ] ⊕ [ 3 ln(d_m/d) ]`
//!
//! with `w` the time warp that puts the model's period τ_m (from the crossings of the equilibrium)
//! on the target's τ, `rms` the target's RMS deviation from its final value over the window (every
//! test weighs the same whatever its units), and `d` the decay per period.
//!
//! | test | response | fitted parameters it informs |
//! |---|---|---|
//! | `tread-drop` | tread height | cvr (not with the split) |
//! | `drop` | hub height | cbz = cbx (with cvr); with [`VERTICAL_SPLIT`]: kvr/kbz at fixed ktot and cvr |
//! | `rotation` | sidewall twist after release | cbθ |
//! | `lateral` | belt lateral displacement after release | cby (not with [`LATERAL_SPLIT`]) |
//! | `tilt` | belt tilt after release | cbγ |
//! | `spindle-lateral` | rim lateral displacement after release | cl (→ the contact damper c_cy), on soil cl,soil; with [`LATERAL_SPLIT`]: kby at fixed kl |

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
    pub const ALL: [FitTest; 6] = [
        FitTest::TreadDrop,
        FitTest::Drop,
        FitTest::Rotation,
        FitTest::Lateral,
        FitTest::Tilt,
        FitTest::SpindleLateral,
    ];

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
        Some(Self {
            test,
            surface: r.surface.clone(),
            time: r.history.column("time_s")?.to_vec(),
            value: r.history.column(test.channel())?.to_vec(),
        })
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
            let mut it = l
                .split(',')
                .map(|x| x.trim().parse::<f64>().ok().filter(|v| v.is_finite()));
            match (it.next().flatten(), it.next().flatten()) {
                (Some(t), Some(v)) if time.last().is_none_or(|&p| t > p) => {
                    time.push(t);
                    value.push(v);
                }
                _ => {
                    return Err(FitError::Input(format!(
                        "{file}:{}: expected increasing `time_s,value` numbers, found `{l}`",
                        i + 2
                    )));
                }
            }
        }
        if time.len() < 10 {
            return Err(FitError::Input(format!("{file}: needs at least 10 samples")));
        }
        Ok(Self {
            test,
            surface: surface.to_string(),
            time,
            value,
        })
    }
}

/// The targets the model of each context produces itself: every test on the first (rigid road)
/// context, the spindle test on the others (soils). What `ringsim identify --fit` fits without
/// `--targets`: the thesis-method values are then biased and the fit returns the set.
pub fn targets_from_model(contexts: &[Context]) -> Result<Vec<Target>, FitError> {
    let mut out = Vec::new();
    for (i, c) in contexts.iter().enumerate() {
        let tests: &[FitTest] = if i == 0 {
            &FitTest::ALL
        } else {
            &[FitTest::SpindleLateral]
        };
        for t in tests {
            let r = t.run(c)?;
            out.push(
                Target::from_report(*t, &r)
                    .ok_or_else(|| FitError::Input(format!("{} has no `{}` history", t.name(), t.channel())))?,
            );
        }
    }
    Ok(out)
}

/// The parameters a set of targets can inform (each test's own parameter), in order.
pub fn parameters_for(targets: &[Target], contexts: &[Context]) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for t in targets {
        let soil = contexts
            .iter()
            .find(|c| c.surface() == t.surface)
            .is_some_and(|c| c.model.on_soil());
        let k = t.test.parameter(soil);
        if (t.test != FitTest::Drop || !soil) && !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

/// Which compliance splits a fit moves (see [`VERTICAL_SPLIT`], [`LATERAL_SPLIT`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Splits {
    /// kvr/kbz at fixed ktot, from the rigid-road drop.
    pub vertical: bool,
    /// kby/k_cy at fixed kl, from the rigid-road spindle test.
    pub lateral: bool,
}

impl Splits {
    /// Neither split: the static stiffnesses as the static tests gave them.
    pub const NONE: Splits = Splits {
        vertical: false,
        lateral: false,
    };
    /// Both splits: the loaded tire's responses divide its compliances.
    pub const BOTH: Splits = Splits {
        vertical: true,
        lateral: true,
    };
}

/// [`parameters_for`] with the splits of `splits` fitted where their tests are among the targets
/// on the rigid road: the vertical split ([`VERTICAL_SPLIT`]) and cvr from the drop, cbz and cbx
/// following cvr (so no `cbz` key; the tread drop then informs nothing); the lateral split
/// ([`LATERAL_SPLIT`]) from the spindle test, cby following kby (so no `cby` key; the lateral
/// test then informs nothing).
pub fn parameters_with_split(targets: &[Target], contexts: &[Context], splits: Splits) -> Vec<&'static str> {
    let mut out = parameters_for(targets, contexts);
    let on_road = |test: FitTest| {
        targets.iter().any(|t| {
            t.test == test
                && contexts
                    .iter()
                    .find(|c| c.surface() == t.surface)
                    .is_some_and(|c| !c.model.on_soil())
        })
    };
    if splits.lateral && on_road(FitTest::SpindleLateral) {
        out.retain(|k| *k != "cby");
        out.insert(0, LATERAL_SPLIT);
    }
    if splits.vertical && on_road(FitTest::Drop) {
        out.retain(|k| *k != "cbz" && *k != "cvr");
        out.splice(0..0, [VERTICAL_SPLIT, "cvr"]);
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
        SurfaceTable::Rigid(v) => RigidParams::SPECS
            .iter()
            .position(|s| s.key == key)
            .map(|i| v[0].to_array()[i]),
        SurfaceTable::Soil { params, .. } => SoilParams::SPECS
            .iter()
            .position(|s| s.key == key)
            .map(|i| params[0].to_array()[i]),
    }
}

/// Set `key` to `value` at every load (tire group, or every surface holding the key). The paired
/// sidewall dampers move together: cbz sets cbx too (the thesis's cbx = cbz).
pub fn set_param(set: &mut ParamSet, key: &str, value: f64) -> bool {
    let mut done = false;
    let keys: &[&str] = if key == "cbz" {
        &["cbz", "cbx"]
    } else {
        std::slice::from_ref(&key)
    };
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

/// The fit key of the vertical split: fitting `kvr` keeps each load's ktot = kbz ⊕ kvr (the
/// load–deflection test's) and moves the compliance between the sidewall (kbz) and the contact
/// zone (kvr); see [`set_vertical_split`]. No static test of the whole tire sees that split: the
/// thesis takes kvr from a tread band alone (the tread-only test), and MF-Swift takes kbz from
/// the belt's vertical mode; here the drop test's bounce frequency decides it.
pub const VERTICAL_SPLIT: &str = "kvr";

/// Sets `kvr / kbz = ratio` at every load, keeping each load's `ktot = kbz ⊕ kvr`:
/// `kvr = ktot (1 + ρ)`, `kbz = ktot (1 + 1/ρ)`. The sidewall dampers then follow the contact's
/// loss factor, `cbz = cvr kbz / kvr`, `cbx = cvr kbx / kvr` (one rubber loss factor, as in the
/// FE tire's Rayleigh damping; the drop test sees one decay, not three dampers). kbx stays.
pub fn set_vertical_split(set: &mut ParamSet, ratio: f64) {
    for p in &mut set.tire {
        let ktot = crate::identify::series(p.kbz, p.kvr);
        p.kvr = ktot * (1.0 + ratio);
        p.kbz = ktot * (1.0 + 1.0 / ratio);
        let loss = p.cvr / p.kvr;
        p.cbz = loss * p.kbz;
        p.cbx = loss * p.kbx;
    }
}

/// `kvr / kbz` of `set` at its first load.
fn vertical_ratio(set: &ParamSet) -> f64 {
    set.tire.first().map_or(f64::NAN, |p| p.kvr / p.kbz)
}

/// `kvr / kbz` of `set` at its first load if its kvr were `kvr` (ktot kept); NaN if `kvr` is not
/// stiffer than ktot.
fn ratio_for_kvr(set: &ParamSet, kvr: f64) -> f64 {
    set.tire.first().map_or(f64::NAN, |p| {
        let kbz = crate::identify::series_remainder(crate::identify::series(p.kbz, p.kvr), kvr);
        kvr / kbz
    })
}

/// The fit key of the lateral split: fitting `kby` keeps each surface's spindle lateral
/// stiffness kl (the spindle test's static value) and moves the compliance between the sidewall
/// (kby) and the contact (`k_cy = (1/kl − 1/kby − R_l²/kbγ)⁻¹`, derived by the model). The
/// thesis's lateral test holds the rim and makes the whole crown rigid; in the loaded tire the
/// belt bends near the patch and its lower part stays with the road while the rim moves, so
/// less of the tire's mass follows the rim than a ring on the crown-rigid kby carries. A rigid
/// ring can show that only by a softer sidewall and a stiffer contact at the same kl; here the
/// spindle test's free response decides the split. The rim-fixed lateral test is then not a
/// test of the fitted model (its frequency follows kby) and is left out of the fit.
pub const LATERAL_SPLIT: &str = "kby";

/// Scales kby at every load by `scale`; with `damper = Some(f)` cby follows as
/// `cby = f (cby/kby) kby_new` (f = 1: the loss factor cby/kby kept; see [`DamperLaw`]). kl and
/// kbγ stay.
pub fn set_lateral_split(set: &mut ParamSet, scale: f64, damper: Option<f64>) {
    for p in &mut set.tire {
        let loss = p.cby / p.kby;
        p.kby *= scale;
        if let Some(f) = damper {
            p.cby = f * loss * p.kby;
        }
    }
}

/// How the sidewall's lateral damper cby follows kby under the [`LATERAL_SPLIT`], once the
/// lateral test no longer informs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum DamperLaw {
    /// Viscous: cby/kby kept. Exact when the targets come from a ring model (viscous dampers).
    #[default]
    Viscous,
    /// Hysteretic: the rubber's loss factor `η = ω cby/kby` is what stays, as in the FE tire
    /// (Rayleigh `β = η/ω` at each test's frequency). The set's cby, a viscous equivalent at the
    /// lateral test's frequency, is taken to the spindle test's: cby/kby × `f_lateral /
    /// f_spindle` (the targets' frequencies on the rigid road; ×1 without both).
    Hysteretic,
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

/// Weight of a test's period term `ln(τ_model / τ_target)` in the residual (and of the drop's
/// frequency term in the objective of the vertical split), per unit log ratio: a 5 % frequency
/// error weighs as much as a 25 % RMS mismatch of the history's shape.
const FREQUENCY_WEIGHT: f64 = 5.0;
/// Weight of a test's decay term `ln(decay_model / decay_target)` (per period; and of the drop's
/// first-two-peaks decay in the objective of the vertical split).
const DECAY_WEIGHT: f64 = 3.0;

/// A time warp that puts the target's first two peaks on the model's: from the window start to
/// the first peak linearly, then `t_m = t_1,m + (t − t_1) τ_m/τ`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Warp {
    t0: f64,
    target_t1: f64,
    model_t1: f64,
    scale: f64,
}

impl Warp {
    /// From the first and third crossings of the equilibrium after the window start (one period)
    /// of the target and the model. Crossings, not peaks: a multi-mode response has shoulders
    /// near its peaks that turn into peaks as a damper moves, so the peak times jump, while the
    /// crossings of the main oscillation move smoothly.
    fn read(t0: f64, target: &[f64], model: &[f64]) -> Option<Self> {
        match (target, model) {
            ([a1, _, a3, ..], [b1, _, b3, ..]) => Some(Self {
                t0,
                target_t1: *a1,
                model_t1: *b1,
                scale: (b3 - b1) / (a3 - a1),
            }),
            _ => None,
        }
    }

    /// The model's time that corresponds to the target's time `t`.
    fn apply(&self, t: f64) -> f64 {
        if t >= self.target_t1 {
            self.model_t1 + (t - self.target_t1) * self.scale
        } else if self.target_t1 > self.t0 + 1e-12 {
            self.t0 + (t - self.t0) * (self.model_t1 - self.t0) / (self.target_t1 - self.t0)
        } else {
            t
        }
    }
}

/// Times at which a response crosses its equilibrium after `t0` (drops: their final height;
/// release tests: zero), linearly interpolated, with a hysteresis band of 10 % of the largest
/// excursion so that a ripple near the equilibrium is not a crossing.
fn crossings(tg: &Target, t0: f64) -> Vec<f64> {
    let eq = equilibrium(tg);
    let i0 = tg.time.partition_point(|t| *t < t0);
    let (t, x): (&[f64], Vec<f64>) = (&tg.time[i0..], tg.value[i0..].iter().map(|v| v - eq).collect());
    let band = 0.1 * x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut out = Vec::new();
    let mut state = 0.0f64;
    let mut last_zero = None;
    for i in 0..x.len() {
        if i > 0 && (x[i - 1] <= 0.0) != (x[i] <= 0.0) {
            last_zero = Some(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
        }
        if x[i].abs() > band && band > 0.0 {
            let sign = x[i].signum();
            if let Some(z) = last_zero.filter(|_| state != 0.0 && sign != state) {
                out.push(z);
            }
            state = sign;
        }
    }
    out
}

/// Decay per period from the crossings: the largest excursion between the first and second
/// crossings over that between the third and fourth (the same sign; for a release test the
/// first trough and the next), else from the window start to the first crossing over the second
/// to the third. The maximum over an interval whose ends move smoothly moves smoothly, unlike a
/// peak that a shoulder can overtake.
fn lobe_decay(tg: &Target, t0: f64, cross: &[f64]) -> Option<f64> {
    let eq = equilibrium(tg);
    let lobe = |a: f64, b: f64| {
        tg.time
            .iter()
            .zip(&tg.value)
            .filter(|(t, _)| **t >= a && **t <= b)
            .fold(0.0f64, |m, (_, v)| m.max((v - eq).abs()))
    };
    let (first, second) = match cross {
        [c1, c2, c3, c4, ..] => (lobe(*c1, *c2), lobe(*c3, *c4)),
        [c1, c2, c3] => (lobe(t0, *c1), lobe(*c2, *c3)),
        _ => return None,
    };
    (first > 0.0 && second > 0.0).then(|| second / first)
}

/// The equilibrium a response oscillates about: a drop's final height, zero for a release test.
fn equilibrium(tg: &Target) -> f64 {
    match tg.test {
        FitTest::TreadDrop | FitTest::Drop => *tg.value.last().unwrap_or(&0.0),
        _ => 0.0,
    }
}

/// Runs the target's test on the model of `ctx`, pushes its residual to `out` and returns the
/// plain relative RMS of model − target over the window (no warp: what [`TestResidual`]
/// reports). The residual: (1) the shape — the model's history at the target's times mapped
/// by the [`Warp`] that puts the model's period on the target's, minus the target, relative to
/// the target's RMS deviation from its final value, over the window; (2) the period,
/// `w_f ln(τ_m/τ)` (from the crossings; `w_f` if the model has none); (3) the decay per period,
/// `w_d ln(d_m/d)` ([`lobe_decay`]; `w_d` if the model has none).
///
/// Why the warp: a history whose frequency the fitted dampers cannot move (the ring model is
/// not the FE tire) would otherwise be fitted by over-damping it — an oscillation out of phase
/// misfits less when smaller. With the warp the shape term sees the decay, and the frequency
/// stays in the fit through its own term where a parameter can move it (a two-mode drop's
/// dampers, the vertical split).
fn residual(ctx: &Context, target: &Target, out: &mut Vec<f64>) -> Result<f64, TestError> {
    let report = target.test.run(ctx)?;
    let model = Target::from_report(target.test, &report)
        .filter(|m| !m.time.is_empty())
        .ok_or_else(|| TestError::NoResult {
            test: "fit",
            reason: format!("{} has no `{}` history", target.test.name(), target.test.channel()),
        })?;
    let t0 = target.test.window_start(ctx);
    let target_crossings = crossings(target, t0);
    let model_crossings = crossings(&model, t0);
    let warp = Warp::read(t0, &target_crossings, &model_crossings);
    let last = *target.value.last().unwrap_or(&0.0);
    let pts: Vec<(f64, f64)> = target
        .time
        .iter()
        .zip(&target.value)
        .filter(|(t, _)| **t >= t0)
        .map(|(t, y)| (*t, *y))
        .collect();
    let scale = (pts.iter().map(|(_, y)| (y - last) * (y - last)).sum::<f64>() / pts.len().max(1) as f64)
        .sqrt()
        .max(1e-300);
    let n = (pts.len() as f64).sqrt();
    let mut plain = 0.0;
    for (t, y) in pts {
        out.push((interp(&model.time, &model.value, warp.map_or(t, |w| w.apply(t))) - y) / scale / n);
        let r = (interp(&model.time, &model.value, t) - y) / scale / n;
        plain += r * r;
    }
    if target_crossings.len() >= 3 {
        out.push(FREQUENCY_WEIGHT * warp.map_or(1.0, |w| w.scale.ln()));
    }
    if let Some(d) = lobe_decay(target, t0, &target_crossings) {
        out.push(DECAY_WEIGHT * lobe_decay(&model, t0, &model_crossings).map_or(1.0, |m| (m / d).ln()));
    }
    Ok(plain.sqrt())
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
            let start = tg
                .time
                .iter()
                .zip(&tg.value)
                .find(|(_, z)| **z < top - 1e-4)
                .map(|(t, _)| *t)
                .unwrap_or(t0);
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
        Self {
            frequency_hz: fv.frequency_hz(),
            decay_ratio: fv.x2 / fv.x1,
        }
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
pub fn response_matches(
    result: &FitResult,
    targets: &[Target],
    contexts: &[Context],
) -> Result<Vec<ResponseMatch>, FitError> {
    let mut out = Vec::new();
    for tg in targets {
        let base = contexts
            .iter()
            .find(|c| c.surface() == tg.surface)
            .ok_or_else(|| FitError::Input(format!("no context for `{}`", tg.surface)))?;
        // the model's response is read like the target's (peaks, or troughs for a short target)
        let troughs = free_response_of(tg, base, false).is_none();
        let shape = |set: &ParamSet| -> Result<Option<ResponseShape>, FitError> {
            let ctx = base.with_set(set)?;
            let report = tg.test.run(&ctx)?;
            let Some(model) = Target::from_report(tg.test, &report) else {
                return Ok(None);
            };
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
        let Some(ctx) = contexts.iter().find(|c| c.surface() == tg.surface) else {
            continue;
        };
        let t = ctx.model.tire;
        let soil = ctx.model.on_soil();
        let Some(fv) = free_response(tg, ctx) else {
            continue;
        };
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
///
/// With [`VERTICAL_SPLIT`] among `params` the vertical split kvr/kbz is fitted at fixed ktot
/// (cbz and cbx follow cvr, [`set_vertical_split`]; a `cbz` in `params` is then overridden), and
/// the tread-drop targets are left out of the objective: the ring model's kvr is then the
/// contact zone's spring, not the tread band's, and the band's response is not the tire's. Their
/// residuals are still reported. With [`LATERAL_SPLIT`] likewise kby at fixed kl (cby follows
/// by the [`DamperLaw::Viscous`] law unless `cby` is among `params`), the lateral targets left
/// out.
pub fn fit(
    set: &ParamSet,
    targets: &[Target],
    params: &[&'static str],
    contexts: &[Context],
    start: &[(&str, f64)],
) -> Result<FitResult, FitError> {
    fit_with(set, targets, params, contexts, start, DamperLaw::Viscous)
}

/// [`fit`] with the lateral split's damper following `law`.
pub fn fit_with(
    set: &ParamSet,
    targets: &[Target],
    params: &[&'static str],
    contexts: &[Context],
    start: &[(&str, f64)],
    law: DamperLaw,
) -> Result<FitResult, FitError> {
    let used = targets_in_objective(set, targets, params, contexts)?;
    let split = params.contains(&VERTICAL_SPLIT);
    let lateral = params.contains(&LATERAL_SPLIT);
    let kby0 = set.tire.first().map_or(f64::NAN, |p| p.kby);
    let problem = Problem {
        set,
        targets,
        params,
        contexts,
        used,
        damper_factor: damper_factor(targets, contexts, law),
    };
    let thesis = thesis_method(set, targets, contexts);
    let initial = problem.initial(start, &thesis, kby0);
    let mut theta: Vec<f64> = initial.iter().map(|v| v.max(1e-12).ln()).collect();
    let start_rms = problem.plain(&problem.build(&theta))?;
    problem.fit_splits(&mut theta)?;
    let free: Vec<usize> = (0..params.len()).collect();
    let iterations = problem.lm(&mut theta, &free)?;
    let fitted_set = problem.build(&theta);
    let fitted_rms = problem.plain(&fitted_set)?;
    // the thesis-method set: its dampers (the tied cbz too), the set's own split
    let mut thesis_set = set.clone();
    for k in params
        .iter()
        .copied()
        .chain(split.then_some("cbz"))
        .chain(lateral.then_some("cby"))
    {
        if let Some(v) = usable(&thesis, k) {
            set_param(&mut thesis_set, k, v);
        }
    }
    let thesis_rms = problem.plain(&thesis_set)?;
    let parameters = fitted_parameters(set, params, &initial, &theta, &thesis, kby0);
    let residuals = targets
        .iter()
        .enumerate()
        .map(|(i, tg)| TestResidual {
            test: tg.test,
            surface: tg.surface.clone(),
            start: start_rms[i],
            thesis_method: thesis_rms[i],
            fitted: fitted_rms[i],
        })
        .collect();
    Ok(FitResult {
        parameters,
        residuals,
        iterations,
        set: fitted_set,
        thesis_set,
    })
}

/// The inputs checked (targets and parameters given, a context for every target's surface, the
/// set's kbz and kvr for the vertical split); which targets enter the objective: all but the
/// tread drop with the vertical split and the lateral test with the lateral split.
fn targets_in_objective(
    set: &ParamSet,
    targets: &[Target],
    params: &[&'static str],
    contexts: &[Context],
) -> Result<Vec<bool>, FitError> {
    if targets.is_empty() || params.is_empty() {
        return Err(FitError::Input(
            "nothing to fit: give at least one target and one parameter".into(),
        ));
    }
    for t in targets {
        if !contexts.iter().any(|c| c.surface() == t.surface) {
            return Err(FitError::Input(format!(
                "no context for the surface `{}` of the {} target",
                t.surface,
                t.test.name()
            )));
        }
    }
    let split = params.contains(&VERTICAL_SPLIT);
    if split && !(vertical_ratio(set).is_finite() && vertical_ratio(set) > 0.0) {
        return Err(FitError::Input("the vertical split needs the set's kbz and kvr".into()));
    }
    let lateral = params.contains(&LATERAL_SPLIT);
    let used: Vec<bool> = targets
        .iter()
        .map(|t| (!split || t.test != FitTest::TreadDrop) && (!lateral || t.test != FitTest::Lateral))
        .collect();
    if !used.iter().any(|u| *u) {
        return Err(FitError::Input(
            "nothing to fit: the tread-drop and lateral targets alone cannot inform the splits".into(),
        ));
    }
    Ok(used)
}

/// How the lateral split's damper cby follows kby: 1 for viscous dampers (cby/kby kept); for
/// hysteretic rubber (ω cby/kby kept) the ratio of the road targets' lateral-test frequency to
/// their spindle-test frequency, 1 if either is missing.
fn damper_factor(targets: &[Target], contexts: &[Context], law: DamperLaw) -> f64 {
    match law {
        DamperLaw::Viscous => 1.0,
        DamperLaw::Hysteretic => {
            let road_hz = |test: FitTest| {
                targets.iter().filter(|t| t.test == test).find_map(|t| {
                    let c = contexts
                        .iter()
                        .find(|c| c.surface() == t.surface)
                        .filter(|c| !c.model.on_soil())?;
                    free_response(t, c).map(|fv| fv.frequency_hz())
                })
            };
            match (road_hz(FitTest::Lateral), road_hz(FitTest::SpindleLateral)) {
                (Some(a), Some(b)) if a > 0.0 && b > 0.0 => a / b,
                _ => 1.0,
            }
        }
    }
}

/// The thesis-method value of `key` if it is a positive number.
fn usable(thesis: &[(&'static str, f64)], key: &str) -> Option<f64> {
    thesis
        .iter()
        .find(|(s, _)| *s == key)
        .map(|(_, v)| *v)
        .filter(|v| v.is_finite() && *v > 0.0)
}

/// The fitted parameters as reported: the splits as kvr and kby, the others as themselves.
fn fitted_parameters(
    set: &ParamSet,
    params: &[&'static str],
    initial: &[f64],
    theta: &[f64],
    thesis: &[(&'static str, f64)],
    kby0: f64,
) -> Vec<FittedParameter> {
    let kvr_at = |ratio: f64| {
        set.tire
            .first()
            .map_or(f64::NAN, |p| crate::identify::series(p.kbz, p.kvr) * (1.0 + ratio))
    };
    params
        .iter()
        .zip(initial)
        .zip(theta)
        .map(|((k, s0), t)| {
            if *k == VERTICAL_SPLIT {
                FittedParameter {
                    key: k,
                    thesis_method: set.tire.first().map(|p| p.kvr),
                    start: kvr_at(*s0),
                    fitted: kvr_at(t.exp()),
                }
            } else if *k == LATERAL_SPLIT {
                FittedParameter {
                    key: k,
                    thesis_method: Some(kby0),
                    start: kby0 * s0,
                    fitted: kby0 * t.exp(),
                }
            } else {
                FittedParameter {
                    key: k,
                    thesis_method: thesis.iter().find(|(s, _)| s == k).map(|(_, v)| *v),
                    start: *s0,
                    fitted: t.exp(),
                }
            }
        })
        .collect()
}

/// Sum of squares of residuals.
fn cost(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>()
}

/// One fit: the set, its targets, the keys fitted and which targets are in the objective. The
/// unknowns θ are the ln of each value; for the vertical split ln(kvr/kbz), for the lateral
/// one ln(kby/kby₀).
struct Problem<'a> {
    set: &'a ParamSet,
    targets: &'a [Target],
    params: &'a [&'static str],
    contexts: &'a [Context],
    /// Per target: whether it enters the objective.
    used: Vec<bool>,
    /// How cby follows kby in the lateral split ([`damper_factor`]).
    damper_factor: f64,
}

impl Problem<'_> {
    /// The starting values (not yet logarithms): `start` where given, else the thesis-method
    /// value, else the set's; for the splits the set's own ratio (or that of a given kvr, kby).
    fn initial(&self, start: &[(&str, f64)], thesis: &[(&'static str, f64)], kby0: f64) -> Vec<f64> {
        let set = self.set;
        let given = |k: &str| start.iter().find(|(s, _)| *s == k).map(|(_, v)| *v);
        self.params
            .iter()
            .map(|k| {
                if *k == VERTICAL_SPLIT {
                    return given(k)
                        .map(|v| ratio_for_kvr(set, v))
                        .filter(|r| r.is_finite() && *r > 0.0)
                        .unwrap_or_else(|| vertical_ratio(set));
                }
                if *k == LATERAL_SPLIT {
                    return given(k)
                        .map(|v| v / kby0)
                        .filter(|r| r.is_finite() && *r > 0.0)
                        .unwrap_or(1.0);
                }
                given(k)
                    .or_else(|| usable(thesis, k))
                    .or_else(|| self.contexts.iter().find_map(|c| get_param(set, c.surface(), k)))
                    .unwrap_or(1.0)
            })
            .collect()
    }

    /// The set at `theta`.
    fn build(&self, theta: &[f64]) -> ParamSet {
        let params = self.params;
        let mut s = self.set.clone();
        for (k, v) in params.iter().zip(theta) {
            if *k != VERTICAL_SPLIT && *k != LATERAL_SPLIT {
                set_param(&mut s, k, v.exp());
            }
        }
        // after cvr (and any cby), which the sidewall dampers follow
        if let Some(i) = params.iter().position(|k| *k == VERTICAL_SPLIT) {
            set_vertical_split(&mut s, theta[i].exp());
        }
        if let Some(i) = params.iter().position(|k| *k == LATERAL_SPLIT) {
            set_lateral_split(
                &mut s,
                theta[i].exp(),
                (!params.contains(&"cby")).then_some(self.damper_factor),
            );
        }
        s
    }

    /// Every target's RMS residual on `s`; the residuals of those in the objective appended to
    /// `r`.
    fn run_all(&self, s: &ParamSet, r: &mut Vec<f64>) -> Result<Vec<f64>, TestError> {
        let mut rms = Vec::with_capacity(self.targets.len());
        let mut one = Vec::new();
        for (i, tg) in self.targets.iter().enumerate() {
            let base = self
                .contexts
                .iter()
                .find(|c| c.surface() == tg.surface)
                .ok_or_else(|| TestError::Input("no context".into()))?;
            let ctx = base.with_set(s)?;
            one.clear();
            rms.push(residual(&ctx, tg, &mut one)?);
            if self.used[i] {
                r.extend_from_slice(&one);
            }
        }
        Ok(rms)
    }

    /// Every target's RMS residual on `s`.
    fn plain(&self, s: &ParamSet) -> Result<Vec<f64>, TestError> {
        self.run_all(s, &mut Vec::new())
    }

    /// A split's objective: the road targets of its test (the drop, or the spindle test): their
    /// shapes (each with its own warp), period and decay.
    fn split_cost(&self, theta: &[f64], test: FitTest) -> Result<f64, TestError> {
        let s = self.build(theta);
        let mut c = 0.0;
        let mut one = Vec::new();
        for (tg, u) in self.targets.iter().zip(&self.used) {
            if !*u || tg.test != test {
                continue;
            }
            let Some(base) = self
                .contexts
                .iter()
                .find(|c| c.surface() == tg.surface)
                .filter(|c| !c.model.on_soil())
            else {
                continue;
            };
            // a split the model or the test cannot run with (a contact spring that would have to
            // be negative, an integration blown up) is no candidate
            let Ok(ctx) = base.with_set(&s) else {
                return Ok(f64::INFINITY);
            };
            one.clear();
            if residual(&ctx, tg, &mut one).is_err() {
                return Ok(f64::INFINITY);
            }
            c += cost(&one);
        }
        Ok(c)
    }

    /// Levenberg–Marquardt on the unknowns `free` (log values), forward-difference Jacobian;
    /// returns the iterations done.
    fn lm(&self, theta: &mut Vec<f64>, free: &[usize]) -> Result<usize, TestError> {
        let mut lambda = 1e-3;
        let mut iterations = 0;
        let eval = |th: &[f64]| -> Result<Vec<f64>, TestError> {
            let mut r = Vec::new();
            self.run_all(&self.build(th), &mut r)?;
            Ok(r)
        };
        for _ in 0..40 {
            iterations += 1;
            let r = eval(theta)?;
            let c0 = cost(&r);
            // Jacobian by forward differences in log space
            let h = 1e-4;
            let mut jac = vec![vec![0.0; r.len()]; free.len()];
            for (j, &p) in free.iter().enumerate() {
                let mut tp = theta.clone();
                tp[p] += h;
                // backwards where the forward step leaves the model's range (a split at its edge)
                let (rp, hh) = match eval(&tp) {
                    Ok(v) => (v, h),
                    Err(_) => {
                        tp[p] -= 2.0 * h;
                        (eval(&tp)?, -h)
                    }
                };
                for (i, (a, b)) in rp.iter().zip(&r).enumerate() {
                    jac[j][i] = (a - b) / hh;
                }
            }
            let n = free.len();
            let mut jtj = vec![vec![0.0; n]; n];
            let mut jtr = vec![0.0; n];
            for a in 0..n {
                for b in 0..n {
                    jtj[a][b] = jac[a].iter().zip(&jac[b]).map(|(x, y)| x * y).sum();
                }
                jtr[a] = jac[a].iter().zip(&r).map(|(x, y)| x * y).sum();
            }
            let mut improved = None;
            for _ in 0..12 {
                let mut m = jtj.clone();
                for a in 0..n {
                    m[a][a] += lambda * jtj[a][a].max(1e-12);
                }
                let Some(step) = cholesky_solve(&m, &jtr.iter().map(|v| -v).collect::<Vec<_>>()) else {
                    lambda *= 10.0;
                    continue;
                };
                let mut trial = theta.clone();
                for (&p, d) in free.iter().zip(&step) {
                    trial[p] += d.clamp(-2.0, 2.0);
                }
                // a step out of the model's range is no improvement
                let ct = eval(&trial).map_or(f64::INFINITY, |r| cost(&r));
                if ct < c0 {
                    *theta = trial;
                    lambda = (lambda * 0.3).max(1e-9);
                    improved = Some(ct);
                    break;
                }
                lambda *= 10.0;
            }
            match improved {
                Some(ct) if (c0 - ct).abs() > 1e-14 * c0.max(1e-300) => {}
                _ => break,
            }
        }
        Ok(iterations)
    }

    /// Each split among the parameters: a derivative-free scan first (the response is not
    /// monotonic in it over decades: a stiff contact spring makes the hub bounce on the
    /// sidewall, a soft one the tire as one mass), before the dampers join in
    /// Levenberg–Marquardt. Its damper (cvr for the vertical, cl for the lateral split) sets the
    /// decay and moves the frequency too: the scan tries it over a factor of 64 at each split
    /// (the thesis method's damper is a single-mass value).
    fn fit_splits(&self, theta: &mut [f64]) -> Result<(), TestError> {
        let params = self.params;
        for (key, damper, test) in [
            (VERTICAL_SPLIT, "cvr", FitTest::Drop),
            (LATERAL_SPLIT, "cl", FitTest::SpindleLateral),
        ] {
            let Some(i) = params.iter().position(|k| *k == key) else {
                continue;
            };
            let damper_at = params.iter().position(|k| *k == damper);
            let d0 = damper_at.map(|j| theta[j]);
            let mut best = (f64::INFINITY, theta[i], d0);
            for m in [-3i32, -2, -1, 0, 1, 2, 3] {
                let mut t = theta.to_vec();
                if let (Some(j), Some(c0)) = (damper_at, d0) {
                    t[j] = c0 + m as f64 * 2f64.ln();
                } else if m != 0 {
                    continue;
                }
                let x = minimise_1d(
                    |x| {
                        let mut tt = t.clone();
                        tt[i] = x;
                        self.split_cost(&tt, test)
                    },
                    theta[i],
                )?;
                t[i] = x;
                let c = self.split_cost(&t, test)?;
                if c < best.0 {
                    best = (c, x, damper_at.map(|j| t[j]));
                }
            }
            if best.0.is_finite() {
                theta[i] = best.1;
                if let (Some(j), Some(c)) = (damper_at, best.2) {
                    theta[j] = c;
                    // the damper's grid is a factor 2 apart, and a misplaced damper can make a
                    // wrong split look best: refine the two in turn
                    let along = |t: &[f64], j: usize| {
                        let t = t.to_vec();
                        move |x: f64| {
                            let mut tt = t.clone();
                            tt[j] = x;
                            self.split_cost(&tt, test)
                        }
                    };
                    for _ in 0..3 {
                        let d = theta[j];
                        theta[j] = golden(&along(theta, j), d - 2f64.ln(), d + 2f64.ln())?;
                        theta[i] = minimise_1d(along(theta, i), theta[i])?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// Minimum of `f` over `x` (a log ratio): a scan over 0.01 … 100 in 49 points (factor 1.21; a
/// split near the edge of the model's range has a narrow valley) and `x0`, then golden-section
/// search in the bracket around the best point. Derivative-free: `f` reads peaks, which appear
/// and vanish as the parameter moves.
fn minimise_1d(f: impl Fn(f64) -> Result<f64, TestError>, x0: f64) -> Result<f64, TestError> {
    let (lo, hi, n) = (0.01f64.ln(), 100f64.ln(), 49);
    let step = (hi - lo) / (n - 1) as f64;
    let mut best = (f(x0)?, x0);
    for i in 0..n {
        let x = lo + step * i as f64;
        let v = f(x)?;

        if v < best.0 {
            best = (v, x);
        }
    }
    let x = golden(&f, best.1 - step, best.1 + step)?;
    let v = f(x)?;
    Ok(if v < best.0 { x } else { best.1 })
}

/// Golden-section search for a minimum of `f` in `[a, b]` (30 reductions: the bracket shrinks
/// by 0.618³⁰ ≈ 5e-7).
fn golden(f: &impl Fn(f64) -> Result<f64, TestError>, a: f64, b: f64) -> Result<f64, TestError> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..30 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    Ok(0.5 * (a + b))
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

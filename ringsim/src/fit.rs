//! `ringsim identify --fit`: the model-based fit of the dampers, its table, JSON and plots.

use crate::output::write_plot;
use ring_model::fit::{
    DamperLaw, FitResult, FitTest, Splits, Target, fit_with, parameters_for, parameters_with_split, targets_from_model,
};
use ring_model::paramfile::{ParamSet, display_unit};
use ring_model::virtual_tests::{Context, History, Plot, Report, find_spec, json_suffix};
use std::path::Path;

/// Run the fit on `targets_dir`'s histories (or the set's own responses) and write the plots.
pub fn run(
    set: &ParamSet,
    contexts: &[Context],
    targets_dir: Option<&Path>,
    plot_dir: Option<&Path>,
    split: bool,
    law: DamperLaw,
) -> Result<FitResult, String> {
    let targets = match targets_dir {
        None => targets_from_model(contexts).map_err(|e| e.to_string())?,
        Some(dir) => {
            let mut v = Vec::new();
            for c in contexts {
                for t in FitTest::ALL {
                    let p = dir.join(Target::file_name(t, c.surface()));
                    if p.is_file() {
                        v.push(Target::read_csv(&p, t, c.surface()).map_err(|e| e.to_string())?);
                    }
                }
            }
            if v.is_empty() {
                return Err(format!(
                    "{}: no target files (`<surface>_<test>.csv`, e.g. rigid_road_drop.csv)",
                    dir.display()
                ));
            }
            v
        }
    };
    let params = if split {
        parameters_with_split(&targets, contexts, Splits::BOTH)
    } else {
        parameters_for(&targets, contexts)
    };
    let result = fit_with(set, &targets, &params, contexts, &[], law).map_err(|e| e.to_string())?;
    if let Some(dir) = plot_dir {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        for tg in &targets {
            let base = contexts
                .iter()
                .find(|c| c.surface() == tg.surface)
                .ok_or("no context")?;
            let run = |s: &ParamSet| -> Result<Report, String> {
                let c = base.with_set(s).map_err(|e| e.to_string())?;
                tg.test.run(&c).map_err(|e| e.to_string())
            };
            let (thesis, fitted) = (run(&result.thesis_set)?, run(&result.set)?);
            let ch = tg.test.channel();
            let at = |r: &Report, t: f64| {
                let (tt, yy) = (
                    r.history.column("time_s").unwrap_or(&[]),
                    r.history.column(ch).unwrap_or(&[]),
                );
                let j = tt.partition_point(|v| *v <= t).clamp(1, tt.len().max(2) - 1);
                if tt.len() < 2 {
                    f64::NAN
                } else {
                    yy[j - 1] + (t - tt[j - 1]) / (tt[j] - tt[j - 1]) * (yy[j] - yy[j - 1])
                }
            };
            let mut h = History::new(&["time_s", "target", "thesis_method_model", "fitted_model"]);
            for (t, y) in tg.time.iter().zip(&tg.value) {
                h.push(&[*t, *y, at(&thesis, *t), at(&fitted, *t)]);
            }
            let report = Report {
                test: tg.test.name().into(),
                surface: tg.surface.clone(),
                quantities: Vec::new(),
                lists: Vec::new(),
                history: h,
                plot: Plot {
                    title: format!("{} on {}: {ch}", tg.test.name(), tg.surface),
                    x: "time_s".into(),
                    ys: vec!["target".into(), "thesis_method_model".into(), "fitted_model".into()],
                    ..Plot::default()
                },
                notes: Vec::new(),
            };
            write_plot(&dir.join(format!("fit_{}_{}.svg", tg.surface, tg.test.name())), &report)?;
        }
    }
    Ok(result)
}

fn human(key: &str, v: f64) -> String {
    match find_spec(key) {
        Some(s) => {
            let (u, f) = display_unit(s.dim);
            format!("{:.6} {u}", v / f)
        }
        None => format!("{v:.6}"),
    }
}

/// The fit table.
pub fn print(f: &FitResult) {
    println!(
        "\nModel-based fit ({} Levenberg–Marquardt iterations): the parameters that make the ring model reproduce the responses",
        f.iterations
    );
    println!(
        "{:<12} {:>24} {:>24} {:>10}",
        "parameter", "thesis method", "fitted", "thesis/fit"
    );
    for p in &f.parameters {
        let tm = p.thesis_method.filter(|v| v.is_finite());
        println!(
            "{:<12} {:>24} {:>24} {:>10}",
            p.key,
            tm.map(|v| human(p.key, v)).unwrap_or_else(|| "- (no answer)".into()),
            human(p.key, p.fitted),
            tm.map(|v| format!("{:.3}", v / p.fitted)).unwrap_or_default()
        );
    }
    println!(
        "{:<12} {:<16} {:>14} {:>14}   (RMS of model − target over the test's window, relative to the response)",
        "surface", "test", "thesis method", "fitted"
    );
    let has = |key: &str| f.parameters.iter().any(|p| p.key == key);
    let (split, lateral) = (
        has(ring_model::fit::VERTICAL_SPLIT),
        has(ring_model::fit::LATERAL_SPLIT),
    );
    for r in &f.residuals {
        let note = match r.test {
            FitTest::TreadDrop if split => {
                "   (not fitted: with the split, kvr is the contact zone's, not the tread band's)"
            }
            FitTest::Lateral if lateral => {
                "   (not fitted: with the lateral split, kby is the loaded tire's, not the crown-rigid test's)"
            }
            _ => "",
        };
        println!(
            "{:<12} {:<16} {:>14.3e} {:>14.3e}{note}",
            r.surface,
            r.test.name(),
            r.thesis_method,
            r.fitted
        );
    }
}

/// JSON entries: `fit_<key>`, `thesis_method_<key>`, `fit_residual_<surface>_<test>`, `thesis_method_residual_<surface>_<test>`.
pub fn json_entries(f: &FitResult) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for p in &f.parameters {
        let key = match find_spec(p.key) {
            Some(s) => format!("{}_{}", p.key, json_suffix(s.dim)),
            None => p.key.to_string(),
        };
        out.push((format!("fit_{key}"), p.fitted));
        out.push((format!("thesis_method_{key}"), p.thesis_method.unwrap_or(f64::NAN)));
    }
    for r in &f.residuals {
        let t = r.test.name().replace('-', "_");
        out.push((format!("fit_residual_{}_{t}", r.surface), r.fitted));
        out.push((format!("thesis_method_residual_{}_{t}", r.surface), r.thesis_method));
    }
    out.push(("fit_iterations".into(), f.iterations as f64));
    out
}

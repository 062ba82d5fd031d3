//! `fea_offline report`: a Markdown report of a regeneration: per parameter the FE-identified
//! value next to the thesis's published and the corrected value, the model-based fit, the
//! motion resistance of the soils, and one SVG figure per test (load–deflection, drop responses,
//! Fx–κ, Fy–α, Mz–α, pressure–sinkage vs Bekker, load–sinkage, …), with the VTK files listed.

use super::write_atomic;
use fe_tire::on_soil::SoilTest;
use outfiles::{Legend, LinePlot, Series, Style};
use ring_model::fit::FitTest;
use ring_model::paramfile::{ParamSet, Resolved, display_unit};
use ring_model::params::{RigidParams, Role, SoilParams, TireParams, all_specs};
use ring_model::virtual_tests::set_value;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The report's goals for the FE table against the corrected set: rigid-road stiffness-type
/// parameters within 15 %, soil ones within 25 %.
fn goal(key: &str) -> Option<f64> {
    let soil = key.ends_with("_soil") || key == SoilParams::KSOIL;
    let damper = key.starts_with('c') && key != SoilParams::COHESION;
    if damper
        || matches!(
            key,
            RigidParams::MU
                | TireParams::R0
                | TireParams::B
                | TireParams::MA
                | TireParams::IAY
                | TireParams::IAX
                | SoilParams::COHESION
                | SoilParams::FRICTION_ANGLE
        )
    {
        None
    } else if soil {
        Some(0.25)
    } else {
        Some(0.15)
    }
}

fn fmt(key: &str, v: Option<f64>) -> String {
    match (v, all_specs().find(|s| s.key == key)) {
        (Some(x), Some(s)) if x.is_finite() => {
            let (u, f) = display_unit(s.dim);
            format!("{:.4} {u}", x / f)
        }
        (Some(x), None) if x.is_finite() => format!("{x:.4}"),
        _ => "–".into(),
    }
}

fn resolved(set: &ParamSet, surface: &str, load: f64) -> Option<Resolved> {
    set.resolve(surface, load).ok()
}

/// Whether the fit `f` (an entry of the results' `fits`) fitted the parameter `key`.
fn fit_has(f: &Value, key: &str) -> bool {
    f["parameters"]
        .as_array()
        .into_iter()
        .flatten()
        .any(|p| p["key"].as_str() == Some(key))
}

/// Write `report.md` and its figures into `dir` from `results.json` and the regenerated table.
pub fn write_report(results_json: &Path, table: &Path, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let text =
        std::fs::read_to_string(results_json).map_err(|e| format!("{}: cannot read: {e}", results_json.display()))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not a results file: {e}", results_json.display()))?;
    let fe = ParamSet::from_file(table).map_err(|e| e.to_string())?;
    let thesis = ParamSet::builtin("rhd_315_80r22_5_thesis").map_err(|e| e.to_string())?;
    let corrected = ParamSet::default_set();
    // with a fitted split, its stiffnesses (kvr and kbz; kby) are compared like for like: the
    // FE's by the thesis method (its table sits next to the fitted one), the fitted value named
    // beside
    let fitted_key = |key: &str| doc["fits"].as_array().into_iter().flatten().any(|f| fit_has(f, key));
    let (vertical_fitted, lateral_fitted) = (
        fitted_key(ring_model::fit::VERTICAL_SPLIT),
        fitted_key(ring_model::fit::LATERAL_SPLIT),
    );
    let split_fitted = vertical_fitted || lateral_fitted;
    let like_for_like_key = |key: &str| {
        (vertical_fitted && matches!(key, TireParams::KVR | TireParams::KBZ))
            || (lateral_fitted && key == TireParams::KBY)
    };
    let thesis_method_fe = table
        .file_stem()
        .map(|st| table.with_file_name(format!("{}_thesis_method.toml", st.to_string_lossy())))
        .filter(|p| split_fitted && p.is_file())
        .and_then(|p| ParamSet::from_file(&p).ok());
    let mut out = String::new();
    let mut written = Vec::new();
    let _ = writeln!(out, "# FE regeneration report: {}\n", fe.name);
    let _ = writeln!(
        out,
        "Tire file `{}`, fidelity **{}**, dampers by **{}**; table `{}`.\n",
        doc["tire"].as_str().unwrap_or("?"),
        doc["fidelity"].as_str().unwrap_or("?"),
        doc["method"].as_str().unwrap_or("?"),
        table.display()
    );
    for (k, v) in &fe.provenance {
        if matches!(
            k.as_str(),
            "commit" | "identification" | "not_from_the_fe" | "calibration"
        ) || k.starts_with("note_")
        {
            let _ = writeln!(out, "- **{k}**: {v}");
        }
    }
    let _ = writeln!(out);
    parameter_sections(
        &mut out,
        &fe,
        &thesis,
        &corrected,
        thesis_method_fe.as_ref(),
        &like_for_like_key,
    );
    fit_section(&mut out, &mut written, dir, &doc)?;
    let results = doc["results"].as_array().cloned().unwrap_or_default();
    motion_resistance_section(&mut out, &results, &corrected);
    plate_section(&mut out, &mut written, dir, &results)?;
    test_sections(&mut out, &mut written, dir, &results)?;
    let path = dir.join("report.md");
    write_atomic(&path, &out)?;
    written.push(path);
    Ok(written)
}

/// Per table surface, at the thesis's load (or the table's nearest): every parameter of the FE
/// table next to the thesis's published and the corrected value, with its goal and where it
/// came from. `thesis_method_fe`: the FE's thesis-method table, whose values stand in for the
/// keys `like_for_like_key` names (a fitted split's, compared like for like).
fn parameter_sections(
    out: &mut String,
    fe: &ParamSet,
    thesis: &ParamSet,
    corrected: &ParamSet,
    thesis_method_fe: Option<&ParamSet>,
    like_for_like_key: &dyn Fn(&str) -> bool,
) {
    let nominal = fe_tire::tire::RATED_LOAD;
    // parameters, per surface, at the thesis's load (or the table's nearest)
    for surface in fe.surface_names() {
        let load = if fe.loads.iter().any(|l| (l - nominal).abs() < 1.0) {
            nominal
        } else {
            fe.nominal_load()
        };
        let (Some(rf), Some(rt), Some(rc)) = (
            resolved(fe, surface, load),
            resolved(thesis, surface, nominal),
            resolved(corrected, surface, nominal),
        ) else {
            continue;
        };
        let _ = writeln!(out, "## Parameters on `{surface}` at {load:.0} N\n");
        let _ = writeln!(
            out,
            "| parameter | symbol | FE | thesis (published) | corrected | FE vs corrected | goal |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|");
        let mut keys: Vec<&str> = Vec::new();
        // `mu` is both a rigid-road and a soil key: one row
        for k in all_specs()
            .filter(|s| s.role != Role::Rig || matches!(s.key, TireParams::MB | TireParams::MTREAD))
            .map(|s| s.key)
        {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let rtm = thesis_method_fe.and_then(|s| resolved(s, surface, load));
        for key in keys {
            let Some(fitted) = set_value(&rf, key) else {
                continue;
            };
            let like_for_like = like_for_like_key(key)
                .then(|| rtm.as_ref().and_then(|r| set_value(r, key)))
                .flatten();
            let v = like_for_like.unwrap_or(fitted);
            if matches!(
                key,
                RigidParams::KAPPA_PEAK
                    | RigidParams::ALPHA_PEAK
                    | RigidParams::SLIDE_RATIO
                    | RigidParams::KGAMMA
                    | SoilParams::CSOIL
            ) {
                continue;
            }
            let (t, c) = (set_value(&rt, key), set_value(&rc, key));
            let d = c.filter(|c| *c != 0.0).map(|c| v / c - 1.0);
            let g = goal(key);
            // a value the table took from the corrected set (the provenance notes say which)
            let from_note = |key: &str| {
                fe.provenance
                    .iter()
                    .any(|(k, n)| k.starts_with("note_") && super::table::note_borrows(n, key, surface, load))
            };
            // kl,soil is derived from kl,tot,soil
            let borrowed = from_note(key) || (key == SoilParams::KL_SOIL && from_note(SoilParams::KL_TOT_SOIL));
            // derived keys with a borrowed ingredient: kcx,soil = kk,soil/a_soil, σ_soil = kf,soil/kl,tot,soil
            let derived_from = match key {
                SoilParams::KCX_SOIL => [SoilParams::KK_SOIL, SoilParams::A_SOIL]
                    .into_iter()
                    .find(|k| from_note(k)),
                SoilParams::SIGMA_SOIL => [SoilParams::KF_SOIL, SoilParams::KL_TOT_SOIL]
                    .into_iter()
                    .find(|k| from_note(k)),
                _ => None,
            };
            let mut verdict = match (d, g) {
                _ if borrowed => "not from the FE (corrected set)".to_string(),
                _ if derived_from.is_some() => {
                    format!("derived from the corrected set's {}", derived_from.unwrap_or_default())
                }
                (Some(d), Some(g)) if d.abs() <= g => format!("within {:.0} %", g * 100.0),
                (Some(_), Some(g)) => format!("**beyond {:.0} %**", g * 100.0),
                _ => String::new(),
            };
            if like_for_like.is_some() {
                let _ = write!(
                    verdict,
                    " (FE by the thesis method; the table's fitted split: {})",
                    fmt(key, Some(fitted))
                );
            }
            let sym = all_specs().find(|s| s.key == key).map_or(key, |s| s.symbol);
            let _ = writeln!(
                out,
                "| `{key}` | {sym} | {} | {} | {} | {} | {verdict} |",
                fmt(key, Some(v)),
                fmt(key, t),
                fmt(key, c),
                d.map(|d| format!("{:+.1} %", d * 100.0)).unwrap_or_default()
            );
        }
        let _ = writeln!(out);
    }
}

/// The model-based fit per load: the fitted parameters, the residuals, the free responses'
/// frequency and decay next to the FE's, and a figure per fitted test.
fn fit_section(out: &mut String, written: &mut Vec<PathBuf>, dir: &Path, doc: &Value) -> Result<(), String> {
    // the fit
    if let Some(fits) = doc["fits"].as_array().filter(|a| !a.is_empty()) {
        let _ = writeln!(out, "## Model-based fit\n");
        let split_fitted = |f: &Value| fit_has(f, ring_model::fit::VERTICAL_SPLIT);
        let lateral_split = |f: &Value| fit_has(f, ring_model::fit::LATERAL_SPLIT);
        if fits.iter().any(split_fitted) {
            let _ = writeln!(
                out,
                "`kvr` is the vertical split fitted at the load–deflection test's ktot (kbz = ktot ⊖ kvr follows; \
                 cbz and cbx follow cvr at its loss factor; kbx stays the thesis method's kbz): the drop test's bounce \
                 frequency decides how the compliance divides between the sidewall and the contact zone, which no \
                 static test of the whole tire sees. The thesis method's kvr is the tread band's alone (tread-only \
                 test); the tread drop is then not a test of the fitted model and is left out of the fit.\n"
            );
        }
        if fits.iter().any(lateral_split) {
            let _ = writeln!(
                out,
                "`kby` is the lateral split fitted at the spindle test's kl (the contact spring \
                 k_cy = (1/kl − 1/kby − R²/kbγ)⁻¹ follows; cby follows kby at the rubber's loss factor, the \
                 lateral test's viscous value taken to the spindle's frequency, `DamperLaw::Hysteretic`): in \
                 the loaded tire the lower belt stays with the road while the rim moves, which a rigid ring \
                 shows only as a softer sidewall and a stiffer contact at the same kl; the spindle test's free \
                 response decides the split. The thesis method's kby is the rim-fixed, crown-rigid lateral \
                 test's; that test is then not a test of the fitted model and is left out of the fit.\n"
            );
        }
        for f in fits {
            let _ = writeln!(
                out,
                "At {:.0} N ({} iterations):\n",
                f["load_N"].as_f64().unwrap_or(0.0),
                f["iterations"]
            );
            let _ = writeln!(
                out,
                "| parameter | thesis method | fitted | thesis/fitted |\n|---|---|---|---|"
            );
            for p in f["parameters"].as_array().into_iter().flatten() {
                let key = p["key"].as_str().unwrap_or("?");
                let (tm, fv) = (p["thesis_method"].as_f64(), p["fitted"].as_f64());
                let ratio = match (tm, fv) {
                    (Some(a), Some(b)) if b != 0.0 => format!("{:.2}", a / b),
                    _ => String::new(),
                };
                let _ = writeln!(out, "| `{key}` | {} | {} | {ratio} |", fmt(key, tm), fmt(key, fv));
            }
            let _ = writeln!(
                out,
                "\n| test | surface | residual, thesis method | residual, fitted |\n|---|---|---|---|"
            );
            for r in f["residuals"].as_array().into_iter().flatten() {
                let _ = writeln!(
                    out,
                    "| {} | {} | {:.3} | {:.3} |",
                    r["test"].as_str().unwrap_or("?"),
                    r["surface"].as_str().unwrap_or("?"),
                    r["thesis_method"].as_f64().unwrap_or(f64::NAN),
                    r["fitted"].as_f64().unwrap_or(f64::NAN)
                );
            }
            let _ = writeln!(
                out,
                "\n(residual: RMS of ring model − FE over the test's window, relative to the FE response's RMS; the fit itself compares the histories with the model's period put on the FE's, plus the period and the decay per period, `ring_model::fit`.)\n"
            );
            let _ = writeln!(
                out,
                "Free responses (first two peaks; goal for the fitted model: frequency within 5 %, decay ratio within 10 % of the FE):\n"
            );
            let _ = writeln!(
                out,
                "| test | surface | FE f, Hz | FE decay | thesis-method f | thesis-method decay | fitted f | fitted decay | fitted vs FE |\n|---|---|---|---|---|---|---|---|---|"
            );
            for m in f["responses"].as_array().into_iter().flatten() {
                let g = |s: &Value, k: &str| s[k].as_f64();
                let cell = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into());
                let (fe, th, fi) = (&m["fe"], &m["thesis_method"], &m["fitted"]);
                let verdict = match (
                    g(fe, "frequency_hz"),
                    g(fi, "frequency_hz"),
                    g(fe, "decay_ratio"),
                    g(fi, "decay_ratio"),
                ) {
                    _ if m["test"].as_str() == Some(FitTest::TreadDrop.name()) && split_fitted(f) => {
                        "not fitted (the band alone; see above)".to_string()
                    }
                    _ if m["test"].as_str() == Some(FitTest::Lateral.name()) && lateral_split(f) => {
                        "not fitted (crown-rigid, rim fixed; see above)".to_string()
                    }
                    (Some(a), Some(b), Some(c), Some(d)) => {
                        let (df, dd) = (b / a - 1.0, d / c - 1.0);
                        format!(
                            "{:+.1} % / {:+.1} % {}",
                            df * 100.0,
                            dd * 100.0,
                            if df.abs() <= 0.05 && dd.abs() <= 0.10 {
                                "ok"
                            } else {
                                "**beyond**"
                            }
                        )
                    }
                    _ => String::new(),
                };
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {verdict} |",
                    m["test"].as_str().unwrap_or("?"),
                    m["surface"].as_str().unwrap_or("?"),
                    cell(g(fe, "frequency_hz")),
                    cell(g(fe, "decay_ratio")),
                    cell(g(th, "frequency_hz")),
                    cell(g(th, "decay_ratio")),
                    cell(g(fi, "frequency_hz")),
                    cell(g(fi, "decay_ratio"))
                );
            }
            let _ = writeln!(out);
            for c in f["curves"].as_array().into_iter().flatten() {
                let (t, srf) = (c["test"].as_str().unwrap_or("?"), c["surface"].as_str().unwrap_or("?"));
                let cs: Vec<&Value> = c["curves"].as_array().into_iter().flatten().collect();
                let file = dir
                    .join("figures")
                    .join(format!("fit_{t}_{srf}_{:.0}N.svg", f["load_N"].as_f64().unwrap_or(0.0)));
                plot(
                    &file,
                    &format!("{t} on {srf}: FE vs ring model (thesis method, fitted)"),
                    "time_s",
                    &cs,
                )?;
                let rel = file.strip_prefix(dir).unwrap_or(&file).display().to_string();
                let _ = writeln!(out, "![fit {t} {srf}]({rel})");
                written.push(file);
            }
            let _ = writeln!(out);
        }
    }
    Ok(())
}

/// The motion resistance of each surveyed soil (1.5 bar, 6 kN; Slade 2009, Table 3.3) and
/// the rigid road's.
fn motion_resistance_section(out: &mut String, results: &[Value], corrected: &ParamSet) {
    let nominal = fe_tire::tire::RATED_LOAD;
    // motion resistance and other info that tests report
    let mr: Vec<&Value> = results
        .iter()
        .filter(|r| r["test"].as_str() == Some(SoilTest::MotionResistance.name()))
        .collect();
    if !mr.is_empty() {
        let _ = writeln!(out, "## Motion resistance (1.5 bar, 6 kN, 25 km/h; thesis Table 3.3)\n");
        let _ = writeln!(
            out,
            "| surface | motion resistance | coefficient Fx/Fz | how |\n|---|---|---|---|"
        );
        let fr_road = resolved(corrected, "rigid_road", nominal).and_then(|r| set_value(&r, RigidParams::FR));
        let _ = writeln!(
            out,
            "| rigid_road | 0 (FE) | 0 (FE); corrected set fr = {} | the quasi-static FE tire has no hysteresis in rolling, so no rolling resistance on a rigid surface; the thesis's measured value is kept in the tables |",
            fr_road.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into())
        );
        for r in mr {
            let v = |k: &str| r["values"][k].as_f64();
            let how = r["notes"]
                .as_array()
                .and_then(|n| n.first())
                .and_then(|n| n.as_str())
                .unwrap_or("");
            let _ = writeln!(
                out,
                "| {} | {} | {} | {how} |",
                r["surface"].as_str().unwrap_or("?"),
                v("motion_resistance")
                    .map(|x| format!("{x:.0} N"))
                    .unwrap_or_else(|| "–".into()),
                v("motion_resistance_coefficient")
                    .map(|x| format!("{x:.4}"))
                    .unwrap_or_else(|| "–".into())
            );
        }
        let _ = writeln!(out);
    }
}

/// Per test: wall time and mesh, the identified values, the notes, a figure per abscissa and
/// the VTK files.
fn test_sections(out: &mut String, written: &mut Vec<PathBuf>, dir: &Path, results: &[Value]) -> Result<(), String> {
    // per test: figures, info, notes, VTK
    let figs = dir.join("figures");
    let _ = writeln!(out, "## Virtual tests\n");
    for r in results {
        let (test, surface, load) = (
            r["test"].as_str().unwrap_or("?"),
            r["surface"].as_str().unwrap_or("?"),
            r["load_N"].as_f64().unwrap_or(0.0),
        );
        let _ = writeln!(out, "### {test} on {surface}, {load:.0} N\n");
        let _ = writeln!(
            out,
            "{:.1} s wall time; mesh {} nodes, {} elements, {} equations ({}); solver: {}\n",
            r["wall_time_s"].as_f64().unwrap_or(0.0),
            r["mesh"]["nodes"],
            r["mesh"]["elements"],
            r["mesh"]["equations"],
            r["mesh"]["fidelity"].as_str().unwrap_or("?"),
            r["solver"].as_str().unwrap_or("")
        );
        let vals: Vec<String> = r["values"]
            .as_object()
            .into_iter()
            .flatten()
            .map(|(k, v)| format!("`{k}` = {}", fmt(k, v.as_f64())))
            .collect();
        if !vals.is_empty() {
            let _ = writeln!(out, "Identified: {}.\n", vals.join(", "));
        }
        let info: Vec<String> = r["info"]
            .as_object()
            .into_iter()
            .flatten()
            .map(|(k, v)| {
                format!(
                    "`{k}` = {}",
                    v.as_f64().map(|x| format!("{x:.5}")).unwrap_or_else(|| "–".into())
                )
            })
            .collect();
        if !info.is_empty() {
            let _ = writeln!(out, "Also: {}.\n", info.join(", "));
        }
        for n in r["notes"].as_array().into_iter().flatten() {
            let _ = writeln!(out, "- {}", n.as_str().unwrap_or(""));
        }
        let curves = r["curves"].as_array().cloned().unwrap_or_default();
        // one figure per x label (curves that share an abscissa go together)
        let mut groups: Vec<(String, Vec<&Value>)> = Vec::new();
        for c in &curves {
            let x = c["x_label"].as_str().unwrap_or("x").to_string();
            match groups.iter_mut().find(|g| g.0 == x) {
                Some(g) => g.1.push(c),
                None => groups.push((x, vec![c])),
            }
        }
        for (i, (x, cs)) in groups.iter().enumerate() {
            let file = figs.join(format!("{}_{}_{:.0}N_{i}.svg", test, surface, load));
            plot(&file, &format!("{test} on {surface}, {load:.0} N"), x, cs)?;
            let rel = file.strip_prefix(dir).unwrap_or(&file).display().to_string();
            let names: Vec<&str> = cs.iter().filter_map(|c| c["name"].as_str()).collect();
            let _ = writeln!(
                out,
                "\n![{test}: {}]({rel})\n\n*{}* (against `{x}`)",
                names.join("; "),
                names.join("; ")
            );
            written.push(file);
        }
        let vtk: Vec<String> = r["vtk"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|v| v.as_str().map(|s| format!("`{s}`")))
            .collect();
        if !vtk.is_empty() {
            let _ = writeln!(
                out,
                "\nVTK (ParaView; in the run's results directory): {}",
                vtk.join(", ")
            );
        }
        let _ = writeln!(out);
    }
    Ok(())
}

/// Acceptance goal of the plate test: the dense-sand FE curve within 20 % of
/// Wong's sandy-loam Bekker curve at 0.1–0.4 MPa.
const PLATE_GOAL: f64 = 0.20;

/// Per soil of the survey: a figure of the FE 15 cm plate p(z) with the soil's reference Bekker
/// curve and a table of the FE pressure at the sinkages where that curve reaches 0.1–0.4 MPa.
fn plate_section(out: &mut String, written: &mut Vec<PathBuf>, dir: &Path, results: &[Value]) -> Result<(), String> {
    let plates: Vec<&Value> = results
        .iter()
        .filter(|r| r["test"].as_str() == Some(SoilTest::Plate.name()))
        .collect();
    if plates.is_empty() {
        return Ok(());
    }
    let _ = writeln!(
        out,
        "## Plate pressure–sinkage (15 cm plate) vs Bekker
"
    );
    let _ = writeln!(
        out,
        "FE pressure under the rough rigid 15 cm plate (b = 0.075 m) at the sinkages where the soil's reference Bekker curve (Wong) reaches 0.1, 0.2, 0.3, 0.4 MPa. Goal (dense sand vs sandy loam): within {:.0} %.\n",
        PLATE_GOAL * 100.0
    );
    for r in plates {
        let surface = r["surface"].as_str().unwrap_or("?");
        let info = |k: String| r["info"][k.as_str()].as_f64();
        let curves: Vec<&Value> = r["curves"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|c| c["name"].as_str().is_some_and(|n| n.contains("b = 0.075")))
            .collect();
        let reference = curves
            .iter()
            .find_map(|c| c["name"].as_str().filter(|n| n.starts_with("Bekker")))
            .unwrap_or("Bekker");
        let _ = writeln!(out, "### {surface}: {reference}\n");
        let _ = writeln!(
            out,
            "| p Bekker | sinkage (Bekker) | p FE | FE vs Bekker | |\n|---|---|---|---|---|"
        );
        for p in [0.1, 0.2, 0.3, 0.4] {
            let z = info(format!("plate_bekker_sinkage_{p:.1}MPa_m"));
            let pfe = info(format!("plate_pressure_at_bekker_{p:.1}MPa_Pa"));
            let (cell, diff, verdict) = match pfe {
                Some(v) => {
                    let d = v / (p * 1e6) - 1.0;
                    let verdict = match surface {
                        "dense_sand" if d.abs() <= PLATE_GOAL => {
                            format!("within {:.0} %", PLATE_GOAL * 100.0)
                        }
                        "dense_sand" => format!("**beyond {:.0} %**", PLATE_GOAL * 100.0),
                        _ => String::new(),
                    };
                    (format!("{:.1} kPa", v / 1e3), format!("{:+.1} %", d * 100.0), verdict)
                }
                None => (
                    "–".into(),
                    String::new(),
                    "the FE curve stops before this sinkage".into(),
                ),
            };
            let _ = writeln!(
                out,
                "| {:.0} kPa | {} | {cell} | {diff} | {verdict} |",
                p * 1e3,
                z.map(|z| format!("{:.1} mm", z * 1e3)).unwrap_or_else(|| "–".into())
            );
        }
        let file = dir.join("figures").join(format!("plate_{surface}.svg"));
        plot(
            &file,
            &format!("15 cm plate on {surface}: FE vs Bekker"),
            "sinkage_m",
            &curves,
        )?;
        let rel = file.strip_prefix(dir).unwrap_or(&file).display().to_string();
        let _ = writeln!(
            out,
            "\n![plate {surface}]({rel})\n\n*{}* ({:.1} s wall time)\n",
            curves
                .iter()
                .filter_map(|c| c["name"].as_str())
                .collect::<Vec<_>>()
                .join("; "),
            r["wall_time_s"].as_f64().unwrap_or(0.0)
        );
        written.push(file);
    }
    Ok(())
}

/// One SVG figure of curves sharing an abscissa (ordinates on one axis each if the labels differ:
/// the first label on the left, the others on the right).
fn plot(path: &Path, title: &str, x_label: &str, curves: &[&Value]) -> Result<(), String> {
    let series = |c: &Value| {
        let (xs, ys) = (
            c["x"].as_array().cloned().unwrap_or_default(),
            c["y"].as_array().cloned().unwrap_or_default(),
        );
        Series {
            name: c["name"].as_str().unwrap_or("").to_string(),
            points: xs
                .iter()
                .zip(&ys)
                .filter_map(|(a, b)| Some((a.as_f64()?, b.as_f64()?)))
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect(),
        }
    };
    let y_label = |c: &Value| c["y_label"].as_str().unwrap_or("y").to_string();
    let left_label = curves.first().map_or("y".to_string(), |c| y_label(c));
    let (left, right): (Vec<&Value>, Vec<&Value>) = curves.iter().partition(|c| y_label(c) == left_label);
    let right_label = right.first().map_or(String::new(), |c| y_label(c));
    LinePlot {
        title,
        x_label,
        y_label: &left_label,
        y_label_right: &right_label,
        left: left.into_iter().map(series).collect(),
        right: right.into_iter().map(series).collect(),
        ..Default::default()
    }
    .write_svg(path, &FIGURE)
}

/// The report's figures: 900 × 540, a curve's colour in turn blue, red, green, magenta, cyan,
/// black.
pub(crate) const FIGURE: Style = Style {
    size: (900, 540),
    title_size: 18,
    margin: 12,
    x_label_area: 40,
    y_label_area: 80,
    palette: &[
        (0, 0, 255),
        (255, 0, 0),
        (0, 255, 0),
        (255, 0, 255),
        (0, 255, 255),
        (0, 0, 0),
    ],
    legend_line: 18,
    legend: Legend::MiddleRight,
    legend_opacity: 0.85,
    marker_radius: 3,
};

#[cfg(test)]
mod tests {
    use serde_json::json;

    /// A plate result gives a figure and a row per pressure level, with the dense-sand verdict.
    #[test]
    fn plate_section_has_a_table_and_a_figure() {
        let dir = std::env::temp_dir().join(format!("plate_section_{}", std::process::id()));
        let r = json!({"test": "plate", "surface": "dense_sand", "wall_time_s": 1.0,
            "info": {"plate_bekker_sinkage_0.1MPa_m": 0.0193, "plate_pressure_at_bekker_0.1MPa_Pa": 1.1e5,
                     "plate_bekker_sinkage_0.2MPa_m": 0.052, "plate_pressure_at_bekker_0.2MPa_Pa": 1.5e5,
                     "plate_bekker_sinkage_0.3MPa_m": 0.093, "plate_bekker_sinkage_0.4MPa_m": 0.14},
            "curves": [{"name": "plate b = 0.075 m, FE drucker_prager", "x_label": "sinkage_m", "y_label": "pressure_Pa", "x": [0.0, 0.06], "y": [0.0, 1.6e5]},
                       {"name": "Bekker sandy_loam (Wong), b = 0.075 m", "x_label": "sinkage_m", "y_label": "pressure_Pa", "x": [0.0, 0.06], "y": [0.0, 2.2e5]}]});
        let (mut out, mut written) = (String::new(), Vec::new());
        super::plate_section(&mut out, &mut written, &dir, &[r]).unwrap();
        assert!(
            out.contains("| 100 kPa | 19.3 mm | 110.0 kPa | +10.0 % | within 20 % |"),
            "{out}"
        );
        assert!(
            out.contains("| 200 kPa | 52.0 mm | 150.0 kPa | -25.0 % | **beyond 20 %** |"),
            "{out}"
        );
        assert!(out.contains("the FE curve stops before this sinkage"), "{out}");
        assert!(
            written
                .iter()
                .any(|p| p.ends_with("plate_dense_sand.svg") && p.is_file())
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

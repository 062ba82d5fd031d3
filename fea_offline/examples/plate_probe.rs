//! The plate test outside a regeneration.
//!
//! `cargo run --release -p fea_offline --example plate_probe -- [options]`: one rigid circular
//! plate pressed into a soil block, the pressure–sinkage curve printed (sinkage m, pressure Pa).
//! `--survey dense_sand,loose_sand` instead runs the survey's 15 cm plate (Quick) per soil and
//! writes `results.json` into `--out` (for `fea_offline report --results DIR`). `--fit
//! dense_sand,loose_sand` runs the plate test of two sizes (Quick: the 15 cm and 10 cm plates to
//! 150 mm) per soil and prints Bekker's n, kc and kφ fitted to both curves, the constants of the
//! soil library's Slade Table 3.1 soils (`param_sets/terrains/soils.toml`).

use clap::Parser;
use fe_tire::soil::{self, SoilModel, plate::PlateOptions};
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// Soil name or file.
    #[arg(long, default_value = "dense_sand")]
    soil: String,
    /// Soil material (j2, drucker_prager, mohr_coulomb, cam_clay); default: the file's.
    #[arg(long)]
    model: Option<String>,
    /// Plate radius, m.
    #[arg(long, default_value_t = 0.075)]
    radius: f64,
    /// Largest sinkage, m.
    #[arg(long, default_value_t = 0.05)]
    max_sinkage: f64,
    /// Sinkage increments.
    #[arg(long, default_value_t = 9)]
    increments: usize,
    /// Newton tolerance (default: the fidelity's).
    #[arg(long)]
    tolerance: Option<f64>,
    /// The Full mesh instead of Quick.
    #[arg(long)]
    full: bool,
    /// The soil's initial stress at rest (Jaky's K0) instead of none.
    #[arg(long)]
    at_rest: bool,
    /// Run the survey's plate on these soils (comma-separated) and write results.json.
    #[arg(long, value_delimiter = ',')]
    survey: Vec<String>,
    /// Fit Bekker's constants to the plate test of two sizes on these soils (comma-separated).
    #[arg(long, value_delimiter = ',')]
    fit: Vec<String>,
    /// Directory of the survey's results.json.
    #[arg(long, default_value = "plate_results")]
    out: PathBuf,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = Args::parse();
    let model = match &a.model {
        Some(m) => Some(
            SoilModel::from_name(m)
                .ok_or_else(|| format!("--model {m}: use j2, drucker_prager, mohr_coulomb or cam_clay"))?,
        ),
        None => None,
    };
    if !a.survey.is_empty() {
        return survey(&a.survey, model, &a.out);
    }
    if !a.fit.is_empty() {
        return fit(&a.fit, model);
    }
    let s = soil::load(&a.soil)?;
    let q = if a.full {
        PlateOptions::full()
    } else {
        PlateOptions::quick()
    };
    let o = PlateOptions {
        radii: vec![a.radius],
        max_sinkage: a.max_sinkage,
        increments: a.increments,
        tolerance: a.tolerance.unwrap_or(q.tolerance),
        at_rest: a.at_rest,
        ..q
    };
    let c = soil::plate::plate_curve(&s, model.unwrap_or(s.default_model), a.radius, &o)?;
    println!(
        "{}{}",
        c.stats.summary(),
        c.stopped.map(|s| format!("; {s}")).unwrap_or_default()
    );
    println!("sinkage_m pressure_Pa");
    for (z, p) in &c.points {
        println!("{z:.5} {p:.1}");
    }
    Ok(())
}

/// The survey's plate per soil, its results written as `out/results.json`.
fn survey(soils: &[String], model: Option<SoilModel>, out: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    let mut results = Vec::new();
    for name in soils {
        let s = soil::load(name)?;
        let m = model.unwrap_or(s.default_model);
        let r = soil::plate::plate_survey(&s, m, PlateOptions::quick(), "quick")?;
        println!("{name} ({}): {:.1} s; {}", m.name(), r.wall_time_s, r.notes.join(" | "));
        for (k, v) in &r.info {
            println!("  {k} = {v:.5}");
        }
        results.push(fea_offline::pipeline::regenerate::result_json(&r, Vec::new()));
    }
    let doc = serde_json::json!({"fidelity": "quick", "results": results, "fits": []});
    outfiles::write_atomic(&out.join("results.json"), serde_json::to_string_pretty(&doc)?)?;
    Ok(())
}

/// The plate test of two sizes per soil and the Bekker constants fitted to both curves.
fn fit(soils: &[String], model: Option<SoilModel>) -> Result<(), Box<dyn std::error::Error>> {
    for name in soils {
        let s = soil::load(name)?;
        let m = model.unwrap_or(s.default_model);
        let o = PlateOptions::quick();
        let r = soil::plate::plate_test(&s, m, &o, "quick")?;
        println!(
            "{name} ({}), plates b = {:?} m: {:.1} s",
            m.name(),
            o.radii,
            r.wall_time_s
        );
        for (k, v) in r.values.iter().chain(&r.info) {
            println!("  {k} = {v:.6e}");
        }
        for n in &r.notes {
            println!("  {n}");
        }
    }
    Ok(())
}

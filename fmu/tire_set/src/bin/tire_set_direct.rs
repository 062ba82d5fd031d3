//! Run `ring_model` directly (no FMI) on an input CSV of several wheels on one deformable
//! terrain, for comparison with `RigidRingTireSet`:
//!
//! `tire_set_direct SET.toml INPUT.csv OUTPUT.csv [--wheels N] [--soil S] [--soil-library FILE]
//!  [--cell-size M] [--height M] [--height-map FILE] [--static-load N] [--internal-step H] [--mu-scale M]`
//!
//! The input CSV has a `time` column and any of the FMU's per-wheel input columns
//! (`wheel[i].pos.x`, …); the step from row k to row k+1 holds row k's inputs. The output CSV
//! has `time` and the FMU's per-wheel Real output names, every value written so that it reads
//! back as the same f64.

use std::io::Write;
use tire_set_fmu::direct::{Settings, output_columns, read_inputs, run};

const USAGE: &str = "usage: tire_set_direct SET.toml INPUT.csv OUTPUT.csv [--wheels N] [--soil S] [--soil-library FILE] [--cell-size M] [--height M] [--height-map FILE] [--static-load N] [--internal-step H] [--mu-scale M]";

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn number(flag: &str, v: String) -> Result<f64, String> {
    v.parse().map_err(|e| format!("{flag}: {e}"))
}

fn real_main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut pos = Vec::new();
    let mut s = Settings::new(Default::default(), 2);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--wheels" => s.wheels = val()?.parse().map_err(|e| format!("--wheels: {e}"))?,
            "--soil" => s.soil = val()?,
            "--soil-library" => s.library = Some(val()?.into()),
            "--cell-size" => s.cell_size = number(a, val()?)?,
            "--height" => s.height = number(a, val()?)?,
            "--height-map" => s.height_map = Some(val()?.into()),
            "--static-load" => s.static_load = number(a, val()?)?,
            "--internal-step" => s.internal_step = number(a, val()?)?,
            "--mu-scale" => s.mu_scale = number(a, val()?)?,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            _ => pos.push(a.clone()),
        }
    }
    let [set, input, output] = pos.as_slice() else {
        return Err(format!("expected SET.toml INPUT.csv OUTPUT.csv\n{USAGE}"));
    };
    s.set_file = set.into();
    let rows = read_inputs(std::path::Path::new(input), s.wheels)?;
    let out = run(&s, &rows)?;
    let mut f = std::io::BufWriter::new(std::fs::File::create(output).map_err(|e| format!("{output}: {e}"))?);
    let mut w = |line: String| writeln!(f, "{line}").map_err(|e| e.to_string());
    w(format!("time,{}", output_columns(s.wheels).join(",")))?;
    for (r, o) in rows.iter().zip(&out) {
        let vals: Vec<String> = o.iter().map(|x| format!("{x:e}")).collect();
        w(format!("{:e},{}", r.time, vals.join(",")))?;
    }
    Ok(())
}

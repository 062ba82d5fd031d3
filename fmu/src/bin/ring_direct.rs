//! Run `ring_model` directly (no FMI) on an input CSV, for comparison with the FMU:
//!
//! `ring_direct SET.toml INPUT.csv OUTPUT.csv [--surface S] [--static-load N] [--inflation-pressure PA] [--internal-step H] [--mu-scale M]`
//!
//! The input CSV has a `time` column and any of the FMU's input columns; the step from row k
//! to row k+1 holds row k's inputs. The output CSV has `time` and the FMU's Real output names.

use ring_fmu::direct::{OUTPUT_COLUMNS, Settings, read_inputs, run};
use std::io::Write;

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn real_main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut pos = Vec::new();
    let mut s = Settings {
        set_file: Default::default(),
        surface: "rigid_road".into(),
        static_load: 0.0,
        inflation_pressure: 0.0,
        internal_step: ring_model::integrate::DEFAULT_INTERNAL_STEP,
        mu_scale: 1.0,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--surface" => s.surface = val()?,
            "--static-load" => s.static_load = val()?.parse().map_err(|e| format!("--static-load: {e}"))?,
            "--inflation-pressure" => {
                s.inflation_pressure = val()?.parse().map_err(|e| format!("--inflation-pressure: {e}"))?
            }
            "--internal-step" => s.internal_step = val()?.parse().map_err(|e| format!("--internal-step: {e}"))?,
            "--mu-scale" => s.mu_scale = val()?.parse().map_err(|e| format!("--mu-scale: {e}"))?,
            "-h" | "--help" => {
                println!(
                    "usage: ring_direct SET.toml INPUT.csv OUTPUT.csv [--surface S] [--static-load N] [--inflation-pressure PA] [--internal-step H] [--mu-scale M]"
                );
                return Ok(());
            }
            _ => pos.push(a.clone()),
        }
    }
    let [set, input, output] = pos.as_slice() else {
        return Err("expected SET.toml INPUT.csv OUTPUT.csv (see --help)".into());
    };
    s.set_file = set.into();
    let rows = read_inputs(std::path::Path::new(input))?;
    let out = run(&s, &rows)?;
    let mut f = std::io::BufWriter::new(std::fs::File::create(output).map_err(|e| format!("{output}: {e}"))?);
    let w = |f: &mut std::io::BufWriter<std::fs::File>, line: String| writeln!(f, "{line}").map_err(|e| e.to_string());
    w(&mut f, format!("time,{}", OUTPUT_COLUMNS.join(",")))?;
    for (r, o) in rows.iter().zip(&out) {
        let vals: Vec<String> = o.iter().map(|x| format!("{x:e}")).collect();
        w(&mut f, format!("{:e},{}", r.time, vals.join(",")))?;
    }
    Ok(())
}

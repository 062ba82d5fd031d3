//! The calibrated tire's load–deflection slope at Full fidelity against the calibration's
//! target (Slade 2009, ch. 2: ktot 765.85 kN/m at 18 911 N): prints ktot and its deviation and
//! exits with status 1 when it is off by more than 3 % (the calibration's tolerance plus the
//! test's own spread). ≈ 10 min on 2 cores.
//!
//! `cargo run --release -p fe_tire --example calibration_check [-- --tire FILE]`

use fe_tire::tire::*;

/// The thesis's total vertical stiffness at the rated load, N/m, when the file has no
/// calibration record.
const THESIS_KTOT: f64 = 765.85e3;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut tire_file = tires_dir().join("rhd_315_80r22_5_calibrated.toml");
    while let Some(a) = args.next() {
        match a.as_str() {
            "--tire" => tire_file = args.next().expect("--tire: expected a file").into(),
            s => {
                eprintln!("error: unknown argument {s} (--tire FILE)");
                std::process::exit(2)
            }
        }
    }
    let d = TireDescription::from_file(&tire_file).expect("tire file");
    let (target, load) = d
        .calibration
        .as_ref()
        .map(|c| (c.target_ktot, c.load))
        .unwrap_or((THESIS_KTOT, RATED_LOAD));
    let t = FeTire::build(&d, d.inflation_pressure, Fidelity::Full).expect("tire");
    let mut o = TestOptions::new(load, Fidelity::Full);
    o.verbose = true;
    let r = load_deflection(&t, &o).expect("load-deflection");
    let k = r.value("ktot").expect("ktot");
    let dev = k / target - 1.0;
    println!(
        "ktot {:.2} kN/m at {load:.0} N, target {:.2} kN/m: {:+.2} %",
        k / 1e3,
        target / 1e3,
        100.0 * dev
    );
    if dev.abs() > 0.03 {
        std::process::exit(1);
    }
}

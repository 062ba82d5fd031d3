//! Rigid-surface virtual tests on the FE tire for diagnosis, with the description's contact and
//! sidewall settings overridden from the command line; always verbose (the tests' progress
//! lines); `fea_offline test NAME` runs the same tests on the unchanged tire for users.
//!
//! `cargo run --release -p fe_tire --example tire_case -- <test>[,<test>…] [options]`
//!
//! Tests by name (`tire::road_test::names`: `load-deflection`, `footprint`, `drop`, …). Options:
//! `--full` (Full fidelity instead of Quick), `--tire FILE` (default: the uncalibrated tire),
//! `--load N` (static load, default the thesis's 18 911 N), `--friction MU`,
//! `--penalty-normal PA_PER_M`, `--penalty-tangent PA_PER_M`, `--membrane-sidewall` (the sidewall
//! parent sheet as membranes instead of a solid layer), `--sidewall-young-factor F` (the sidewall
//! membranes' parent-sheet modulus scaled), `--fit-width` (the mould corrected for the section
//! width too), `--curves` (print the curves), `--vtk DIR` (deformed states as VTK files).
//! `FEA_LOG=1` adds the solvers' iteration log.

use fe_tire::tire::desc::MembraneLocation;
use fe_tire::tire::*;
use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut tests: Option<String> = None;
    let mut fidelity = Fidelity::Quick;
    let mut tire_file = tires_dir().join("rhd_315_80r22_5.toml");
    let mut load = RATED_LOAD;
    let mut over = Overrides::default();
    let mut curves = false;
    let mut vtk: Option<PathBuf> = None;
    let num = |flag: &str, v: Option<String>| -> f64 {
        v.and_then(|s| s.parse().ok())
            .unwrap_or_else(|| fail(&format!("{flag}: expected a number")))
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--full" => fidelity = Fidelity::Full,
            "--tire" => tire_file = args.next().unwrap_or_else(|| fail("--tire: expected a file")).into(),
            "--load" => load = num("--load", args.next()),
            "--friction" => over.friction = Some(num("--friction", args.next())),
            "--penalty-normal" => over.penalty_normal = Some(num("--penalty-normal", args.next())),
            "--penalty-tangent" => over.penalty_tangent = Some(num("--penalty-tangent", args.next())),
            "--membrane-sidewall" => over.membrane_sidewall = true,
            "--sidewall-young-factor" => over.sidewall_young_factor = Some(num("--sidewall-young-factor", args.next())),
            "--fit-width" => over.fit_width = true,
            "--curves" => curves = true,
            "--vtk" => {
                vtk = Some(
                    args.next()
                        .unwrap_or_else(|| fail("--vtk: expected a directory"))
                        .into(),
                )
            }
            s if s.starts_with("--") => fail(&format!("unknown option {s}")),
            s => tests = Some(s.to_string()),
        }
    }
    let tests = tests.unwrap_or_else(|| fail(&format!("name the test(s): {}", road_test::names().join(", "))));
    let mut d = TireDescription::from_file(&tire_file).unwrap_or_else(|e| fail(&e.to_string()));
    over.apply(&mut d);
    let tire = FeTire::build(&d, d.inflation_pressure, fidelity).unwrap_or_else(|e| fail(&e.to_string()));
    eprintln!(
        "tire: r0 {:.5} m, section width {:.5} m, mass {:.2} kg",
        tire.r0, tire.section_width, tire.masses.total
    );
    let mut o = TestOptions::new(load, fidelity);
    o.verbose = true;
    o.out_dir = vtk;
    for name in tests.split(',') {
        let r = road_test::run_test(name, &tire, &o).unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        eprintln!(
            "== {} ({:.1} s)\nvalues {:?}\ninfo {:?}\nmesh {:?}\nsolver {}",
            r.test, r.wall_time_s, r.values, r.info, r.mesh, r.solver
        );
        for n in &r.notes {
            eprintln!("  {n}");
        }
        if curves {
            for c in &r.curves {
                eprintln!(
                    "  curve {} ({} / {}): {:?} / {:?}",
                    c.name, c.x_label, c.y_label, c.x, c.y
                );
            }
        }
        for t in &r.targets {
            eprintln!(
                "  target {:?}: {} samples, t {:.3}..{:.3} s",
                t.test,
                t.time.len(),
                t.time.first().copied().unwrap_or(0.0),
                t.time.last().copied().unwrap_or(0.0)
            );
        }
    }
}

/// The description's settings the command line overrides.
#[derive(Default)]
struct Overrides {
    friction: Option<f64>,
    penalty_normal: Option<f64>,
    penalty_tangent: Option<f64>,
    membrane_sidewall: bool,
    sidewall_young_factor: Option<f64>,
    fit_width: bool,
}

impl Overrides {
    fn apply(&self, d: &mut TireDescription) {
        if let Some(v) = self.friction {
            d.contact.friction = v;
        }
        if let Some(v) = self.penalty_normal {
            d.contact.penalty_normal = v;
        }
        if let Some(v) = self.penalty_tangent {
            d.contact.penalty_tangent = v;
        }
        if self.membrane_sidewall {
            d.geometry.sidewall_parent_as_solid = false;
        }
        if let Some(f) = self.sidewall_young_factor {
            for m in d.membranes.iter_mut() {
                if m.location == MembraneLocation::Sidewall {
                    m.parent_young *= f;
                }
            }
        }
        if self.fit_width {
            d.geometry.fit_inflated_width = true;
        }
    }
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

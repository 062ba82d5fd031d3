//! The tire's subcommands of the `fea_offline` binary (flattened into its command list):
//! `test NAME`, `calibrate`, `tire-info`, `new-tire`. Also the test dispatcher the pipeline uses.

use fe_engine::error::FeError;
use fe_tire::tire::*;
use fe_tire::vtest::{Fidelity, TestOptions, VirtualTestResult};
use ring_model::paramfile::{ParamSet, display_unit};
use ring_model::params::RigidParams;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Subcommand)]
pub enum TireCmd {
    /// Runs a virtual test of the FE tire on the rigid road or a soil (or `all` of a surface's)
    /// and prints the identified values next to the thesis's published and corrected values.
    Test {
        /// On rigid_road: masses, load-deflection, footprint, tread-only, tread-drop, drop,
        /// rotation, lateral, tilt, spindle-lateral, drum-slip, steering, modes. On a soil:
        /// plate, load-sinkage, spindle-lateral-soil, traction-soil, steering-soil,
        /// motion-resistance. Or all.
        name: String,
        /// Tire description file (fea_offline/tires/*.toml).
        #[arg(long)]
        tire: PathBuf,
        /// Coarse meshes and steps (CI).
        #[arg(long, conflicts_with = "fine")]
        quick: bool,
        /// The mesh-convergence check above Full: a 1.5× finer mesh, Full's steps.
        #[arg(long)]
        fine: bool,
        /// Static load, N.
        #[arg(long, default_value_t = fe_tire::tire::RATED_LOAD)]
        load: f64,
        /// rigid_road, or a soil file's name (fea_offline/soils/: dense_sand, loose_sand,
        /// silty_sand, sand_and_gravel).
        #[arg(long, default_value = "rigid_road")]
        surface: String,
        /// Soil material on a soil: j2, drucker_prager, mohr_coulomb or cam_clay (default: the soil file's).
        #[arg(long)]
        soil_model: Option<String>,
        /// Inflation pressure, Pa (default: the tire file's).
        #[arg(long)]
        pressure: Option<f64>,
        /// Output directory: VTK of the deformed states, CSV of the curves and fit targets.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Progress lines on stderr.
        #[arg(long)]
        verbose: bool,
        /// Directory for the rolling tests on soil to keep their checkpoints in (the pressed
        /// rig, each roll after every converged increment): the same command run again
        /// continues a killed test where it stopped. A test's files are removed once it
        /// has finished.
        #[arg(long)]
        checkpoints: Option<PathBuf>,
    },
    /// Calibrates the tire as the thesis did (one factor on the sidewall parent-sheet E and the
    /// undertread C10/C01) to the load–deflection slope at the test load, and/or one factor on
    /// the densities (but the steel's) to the tire's weighed mass, and writes the calibrated
    /// tire file. With neither --target nor --mass: the thesis's 765.85 kN/m.
    Calibrate {
        #[arg(long)]
        tire: PathBuf,
        /// Output tire file (default: `<input>_calibrated.toml`).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        quick: bool,
        /// Target slope, N/m.
        #[arg(long)]
        target: Option<f64>,
        #[arg(long, default_value_t = fe_tire::tire::RATED_LOAD)]
        load: f64,
        /// The tire's weighed mass without its rim, kg (calibrated first, when given).
        #[arg(long)]
        mass: Option<f64>,
    },
    /// Builds the inflated FE tire and prints its section, masses and 3D mesh.
    TireInfo {
        #[arg(long)]
        tire: PathBuf,
        #[arg(long, conflicts_with = "fine")]
        quick: bool,
        /// The Fine mesh (the mesh-convergence check above Full).
        #[arg(long)]
        fine: bool,
        /// Inflation pressure, Pa (default: the tire file's).
        #[arg(long)]
        pressure: Option<f64>,
    },
    /// Writes a tire file for a radial truck tire of any size: the template's construction (the
    /// RHD 315/80R22.5 of Slade 2009) scaled to the size by stated rules, written in the file
    /// (`fe_tire::tire::sizing`); the FE tire is built from it (Quick) before it is written.
    NewTire(NewTireArgs),
}

/// `fea_offline new-tire`.
#[derive(clap::Args)]
pub struct NewTireArgs {
    /// Size designation: `315/80R22.5` (metric) or `12R22.5` (inch-coded).
    pub designation: String,
    /// Output tire file.
    #[arg(long)]
    pub out: PathBuf,
    /// Rim width, inches (default: the standard rim nearest 0.74 x the section width).
    #[arg(long)]
    pub rim_width_in: Option<f64>,
    /// Load index (100–180), single fitment (recorded in the file; optional).
    #[arg(long, conflicts_with = "rated_load")]
    pub load_index: Option<u32>,
    /// Rated load, N (instead of the load index).
    #[arg(long)]
    pub rated_load: Option<f64>,
    /// Tread: rib, lug or mixed.
    #[arg(long, default_value = "lug")]
    pub tread: String,
    /// New tread depth, m (default: typical of the tread).
    #[arg(long)]
    pub tread_depth: Option<f64>,
    /// Reference inflation pressure, Pa (default: --ktot-pressure).
    #[arg(long)]
    pub pressure: Option<f64>,
    /// The maker's vertical stiffness, N/m (with --ktot-load and --ktot-pressure).
    #[arg(long, requires_all = ["ktot_load", "ktot_pressure"])]
    pub ktot: Option<f64>,
    /// Load of --ktot, N.
    #[arg(long, requires = "ktot")]
    pub ktot_load: Option<f64>,
    /// Inflation pressure of --ktot, Pa.
    #[arg(long, requires = "ktot")]
    pub ktot_pressure: Option<f64>,
    /// The tire's weighed mass, kg.
    #[arg(long)]
    pub mass: Option<f64>,
    /// The maker's unloaded outer diameter, m (default: the designation's nominal).
    #[arg(long)]
    pub outer_diameter: Option<f64>,
    /// Template tire file (default: fea_offline/tires/rhd_315_80r22_5.toml).
    #[arg(long)]
    pub template: Option<PathBuf>,
}

fn fmt_row(key: &str, v: f64, published: Option<f64>, corrected: Option<f64>) -> String {
    let spec = ring_model::params::all_specs().find(|s| s.key == key);
    // values that are not ring-model parameters: the motion resistance survey's
    let fallback = match key {
        "motion_resistance" => "N",
        k if k.ends_with("_coefficient") => "-",
        _ => "SI",
    };
    let (unit, f) = spec.map(|s| display_unit(s.dim)).unwrap_or((fallback, 1.0));
    let show = |x: Option<f64>| {
        x.map(|x| format!("{:>12.5}", x / f))
            .unwrap_or_else(|| format!("{:>12}", "-"))
    };
    let dev = corrected
        .map(|c| format!("{:>+8.1} %", 100.0 * (v / c - 1.0)))
        .unwrap_or_default();
    format!(
        "  {key:<10} {unit:<11} {:>12.5} {} {} {dev}",
        v / f,
        show(published),
        show(corrected)
    )
}

/// The published / corrected value of a key on `surface` (the thesis's sets have the rigid
/// road and dense sand).
fn reference(set: &Option<ParamSet>, surface: &str, key: &str) -> Option<f64> {
    set.as_ref().and_then(|s| ring_model::fit::get_param(s, surface, key))
}

fn write_outputs(dir: &Path, r: &VirtualTestResult) -> Result<(), FeError> {
    let io = |e: std::io::Error| FeError::Io {
        path: dir.display().to_string(),
        source: e,
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    for (k, c) in r.curves.iter().enumerate() {
        let name: String = c
            .name
            .chars()
            .map(|ch| if ch.is_ascii_alphanumeric() { ch } else { '_' })
            .collect();
        std::fs::write(dir.join(format!("{}_{k:02}_{name}.csv", r.test)), c.to_csv()).map_err(io)?;
    }
    for t in &r.targets {
        std::fs::write(
            dir.join(ring_model::fit::Target::file_name(t.test, &t.surface)),
            t.to_csv(),
        )
        .map_err(io)?;
    }
    Ok(())
}

fn print_result(r: &VirtualTestResult, published: &Option<ParamSet>, corrected: &Option<ParamSet>) {
    // the plate test has no tire load
    let at = if r.load > 0.0 {
        format!(" at {:.3} kN", r.load / 1e3)
    } else {
        String::new()
    };
    println!("== {} on {}{at} ({:.1} s)", r.test, r.surface, r.wall_time_s);
    println!(
        "  {:<10} {:<11} {:>12} {:>12} {:>12}   FE/corrected",
        "key", "unit", "FE", "published", "corrected"
    );
    for (k, v) in &r.values {
        println!(
            "{}",
            fmt_row(
                k,
                *v,
                reference(published, &r.surface, k),
                reference(corrected, &r.surface, k)
            )
        );
    }
    for (k, v) in &r.info {
        println!("  {k:<40} {v:>14.6e}");
    }
    println!(
        "  mesh: {} ({} nodes, {} elements, {} equations; section {} nodes, {} hoop sectors, fine {}° over {:?}°, coarse {}°)",
        r.mesh.fidelity,
        r.mesh.nodes,
        r.mesh.elements,
        r.mesh.equations,
        r.mesh.section_nodes,
        r.mesh.hoop_sectors,
        r.mesh.hoop_fine_deg,
        r.mesh.window_deg,
        r.mesh.hoop_coarse_deg
    );
    println!("  solver: {}", r.solver);
    for n in &r.notes {
        println!("  note: {n}");
    }
    for v in &r.vtk {
        println!("  vtk: {}", v.display());
    }
}

/// Runs a tire subcommand.
pub fn run(cmd: TireCmd) -> Result<ExitCode, Box<dyn std::error::Error>> {
    match cmd {
        TireCmd::Test {
            name,
            tire,
            quick,
            fine,
            load,
            surface,
            soil_model,
            pressure,
            out,
            verbose,
            checkpoints,
        } => {
            if !(load.is_finite() && load > 0.0) {
                return Err(format!("--load {load}: must be a finite number > 0").into());
            }
            // the surface, its material and the test names are checked before the tire is built
            let soil = soil_of(&surface, soil_model.as_deref())?;
            let names = test_names(&name, &surface, soil.is_some())?;
            let fid = Fidelity::from_flags(quick, fine);
            let desc = TireDescription::from_file(&tire)?;
            let pressure = pressure.unwrap_or(desc.inflation_pressure);
            let tag = checkpoint_tag(checkpoints.as_deref(), soil.as_ref().map(|(s, _)| s), &tire, pressure)?;
            // (--verbose: the mould fit's iterations too)
            let build_opts = TestOptions {
                verbose,
                ..TestOptions::new(load, fid)
            };
            let tire = FeTire::build_for(&desc, pressure, &build_opts)?;
            let mut opts = TestOptions {
                load,
                fidelity: fid,
                out_dir: out.clone(),
                dt: None,
                verbose,
                kl: None,
                ..Default::default()
            };
            if let (Some(dir), Some(tag)) = (&checkpoints, tag) {
                opts.checkpoints = Some(fe_tire::vtest::checkpoint::Checkpoints {
                    write: dir.clone(),
                    read: Vec::new(),
                    tag,
                });
            }
            let all = name == "all";
            run_tests(&names, all, &tire, soil.as_ref(), &mut opts, checkpoints.as_deref())
        }
        TireCmd::Calibrate {
            tire,
            out,
            quick,
            target,
            load,
            mass,
        } => calibrate_tire(&tire, out, quick, (target, load), mass),
        TireCmd::TireInfo {
            tire,
            quick,
            fine,
            pressure,
        } => tire_info(&tire, Fidelity::from_flags(quick, fine), pressure),
        TireCmd::NewTire(a) => new_tire(&a),
    }
}

/// `new-tire`: the sized description, checked by building its FE tire, then written.
fn new_tire(a: &NewTireArgs) -> Result<ExitCode, Box<dyn std::error::Error>> {
    use fe_tire::tire::sizing::{Designation, INCH, LoadRating, MakerData, TireSpec, TreadKind};
    let rating = match (a.load_index, a.rated_load) {
        (Some(i), _) => LoadRating::Index(i),
        (None, Some(l)) => LoadRating::Load(l),
        (None, None) => LoadRating::NotGiven,
    };
    let tread = TreadKind::from_name(&a.tread).ok_or_else(|| format!("--tread {}: use rib, lug or mixed", a.tread))?;
    let spec = TireSpec {
        designation: Designation::parse(&a.designation)?,
        rim_width: a.rim_width_in.map(|w| w * INCH),
        rating,
        tread,
        tread_depth: a.tread_depth,
        pressure: a.pressure,
        maker: MakerData {
            ktot: a
                .ktot
                .zip(a.ktot_load)
                .zip(a.ktot_pressure)
                .map(|((k, l), p)| (k, l, p)),
            mass: a.mass,
            outer_diameter: a.outer_diameter,
        },
    };
    let template = a
        .template
        .clone()
        .unwrap_or_else(|| tires_dir().join("rhd_315_80r22_5.toml"));
    let sized = spec.size(&TireDescription::from_file(&template)?)?;
    let text = sized.to_toml_string();
    let desc = TireDescription::from_toml_str(&text, &a.out.display().to_string())?;
    let t = FeTire::build(&desc, desc.inflation_pressure, Fidelity::Quick)?;
    outfiles::write_atomic(&a.out, text)?;
    println!("{} -> {}", desc.name, a.out.display());
    println!(
        "  inflated at {:.1} kPa (Quick): outer radius {:.4} m (designation {:.4}), overall width {:.4} m",
        t.pressure / 1e3,
        t.r0,
        0.5 * desc.geometry.outer_diameter,
        t.section_width
    );
    let maker = a
        .mass
        .map(|m| format!(", maker {m} kg ({:+.1} %)", 100.0 * (t.masses.total / m - 1.0)));
    println!("  FE tire mass {:.2} kg{}", t.masses.total, maker.unwrap_or_default());
    match sized.rated_load {
        Some(l) => println!("  rated load {l:.0} N"),
        None => println!("  rated load not given"),
    }
    let ktot = spec.maker.ktot.map(|(k, l, _)| format!(" --target {k} --load {l}"));
    let mass = spec.maker.mass.map(|m| format!(" --mass {m}"));
    if ktot.is_some() || mass.is_some() {
        println!(
            "  next: fea_offline calibrate --tire {}{}{}",
            a.out.display(),
            mass.unwrap_or_default(),
            ktot.unwrap_or_default()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The soil of `--surface` and its material (`--soil-model`, else the file's default), checked
/// to build; `None` on the rigid road.
fn soil_of(
    surface: &str,
    soil_model: Option<&str>,
) -> Result<Option<(fe_tire::soil::Soil, fe_tire::soil::SoilModel)>, Box<dyn std::error::Error>> {
    if surface == "rigid_road" {
        if let Some(m) = soil_model {
            return Err(format!("--soil-model {m}: only with a soil --surface").into());
        }
        return Ok(None);
    }
    let s = fe_tire::soil::load(surface).map_err(|e| format!("--surface {surface}: {e}"))?;
    let model = match soil_model {
        None => s.default_model,
        Some(m) => fe_tire::soil::SoilModel::from_name(m)
            .ok_or_else(|| format!("--soil-model {m}: use j2, drucker_prager, mohr_coulomb or cam_clay"))?,
    };
    // the soil's material must build (cam_clay needs the file's [cam_clay] data)
    s.material(model)
        .map_err(|e| format!("--surface {surface} --soil-model {}: {e}", model.name()))?;
    Ok(Some((s, model)))
}

/// The tests `name` stands for on `surface` (`all`: every test of its family); a test of the
/// other family or an unknown name is refused saying which.
fn test_names(name: &str, surface: &str, on_soil: bool) -> Result<Vec<&'static str>, String> {
    let (road_names, soil_names) = (road_test::names(), fe_tire::on_soil::soil_test::names());
    let known = if on_soil { &soil_names } else { &road_names };
    if name == "all" {
        return Ok(known.to_vec());
    }
    if let Some(&n) = known.iter().find(|n| **n == name) {
        return Ok(vec![n]);
    }
    let other = if on_soil {
        road_names.contains(&name).then_some("it runs on --surface rigid_road")
    } else {
        soil_names
            .contains(&name)
            .then_some("it needs a soil --surface, e.g. dense_sand")
    };
    Err(match other {
        Some(why) => format!("test {name} on {surface}: {why}"),
        None => format!("unknown test `{name}` on {surface} (known: {}, all)", known.join(", ")),
    })
}

/// The checkpoints' run tag: what a file must have been written by (the test adds its own
/// options and the rig's size); only the rolling tests on a soil keep checkpoints.
fn checkpoint_tag(
    checkpoints: Option<&Path>,
    soil: Option<&fe_tire::soil::Soil>,
    tire: &Path,
    pressure: f64,
) -> Result<Option<String>, String> {
    use crate::pipeline::provenance;
    match (checkpoints, soil) {
        (Some(_), Some(s)) => Ok(Some(fe_tire::vtest::checkpoint::Checkpoints::run_tag(
            provenance::source(),
            &provenance::file_fingerprint(tire)?,
            pressure,
            &provenance::file_fingerprint(Path::new(&s.file))?,
        ))),
        (Some(d), None) => Err(format!(
            "--checkpoints {}: only the rolling tests on a soil --surface keep checkpoints",
            d.display()
        )),
        (None, _) => Ok(None),
    }
}

/// Runs the tests `names` one after the other, printing each result next to the thesis's
/// and the corrected set's values; the spindle test's kl goes to the later tests. With `all`, a
/// failed test is reported and the others still run.
fn run_tests(
    names: &[&str],
    all: bool,
    tire: &FeTire,
    soil: Option<&(fe_tire::soil::Soil, fe_tire::soil::SoilModel)>,
    opts: &mut TestOptions,
    checkpoints: Option<&Path>,
) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let published = ParamSet::builtin("rhd_315_80r22_5_thesis").ok();
    let corrected = ParamSet::builtin("rhd_315_80r22_5_corrected").ok();
    let load = opts.load;
    let mut failed = Vec::new();
    for &n in names {
        let run = match soil {
            None => run_test(n, tire, opts),
            Some((s, model)) => fe_tire::on_soil::run_test(n, tire, s, *model, opts),
        };
        match run {
            Ok(r) => {
                if let Some(kl) = r.value(RigidParams::KL) {
                    opts.kl = Some(kl);
                }
                print_result(&r, &published, &corrected);
                if let Some(d) = &opts.out_dir {
                    write_outputs(d, &r)?;
                }
                // the test has finished: its checkpoints are no longer needed
                if let (Some(dir), Some((s, _))) = (checkpoints, soil) {
                    fe_tire::vtest::checkpoint::remove(dir, &fe_tire::vtest::checkpoint::test_prefix(n, &s.name, load))
                        .map_err(|e| {
                            format!(
                                "--checkpoints {}: the finished test's files could not be removed: {e}",
                                dir.display()
                            )
                        })?;
                }
            }
            Err(e) if all => {
                println!("== {n}: FAILED: {e}");
                failed.push(n);
            }
            Err(e) => return Err(format!("test {n}: {e}").into()),
        }
    }
    if failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Err(format!("tests failed: {}", failed.join(", ")).into())
    }
}

/// `fea_offline calibrate`: the tire file with its scaled quantities written next to it (or
/// to `out`): the densities to the weighed mass `mass` when given, then the moduli to the slope
/// `ktot.0` at the load `ktot.1` when a slope is given or no mass is (the thesis's 765.85 kN/m).
fn calibrate_tire(
    tire: &Path,
    out: Option<PathBuf>,
    quick: bool,
    ktot: (Option<f64>, f64),
    mass: Option<f64>,
) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let mut desc = TireDescription::from_file(tire)?;
    let original = std::fs::read_to_string(tire)?;
    let fid = if quick { Fidelity::Quick } else { Fidelity::Full };
    if let Some(m) = mass {
        let t0 = std::time::Instant::now();
        let res = calibrate_mass(&desc, m, fid)?;
        let (b, a) = (&res.before, &res.after);
        let scaled = res.desc.mass_calibration.as_ref().map_or("", |c| c.scaled.as_str());
        println!(
            "mass calibrated: factor {:.5} on {}; mb {:.3} -> {:.3} kg (weighed {m} kg), mtread {:.3} -> {:.3} kg, Iby {:.4} -> {:.4}, Ibx {:.4} -> {:.4} kg m^2, {:.0} s",
            res.factor,
            scaled,
            b.total,
            a.total,
            b.tread_band,
            a.tread_band,
            b.crown_iby,
            a.crown_iby,
            b.crown_ibx,
            a.crown_ibx,
            t0.elapsed().as_secs_f64()
        );
        desc = res.desc;
    }
    let target = match ktot.0 {
        Some(t) => Some(t),
        None if mass.is_none() => Some(765.85e3),
        None => None,
    };
    if let Some(target) = target {
        let res = calibrate(
            &desc,
            &CalibrateOptions {
                target_ktot: target,
                load: ktot.1,
                fidelity: fid,
                verbose: true,
                ..Default::default()
            },
        )?;
        println!(
            "calibrated: factor {:.5} on {}; ktot {:.2} -> {:.2} kN/m (target {:.2}, {:+.2} %), {} evaluations, {:.0} s",
            res.factor,
            calibrate::SCALED.join(" and "),
            res.ktot_before / 1e3,
            res.ktot_after / 1e3,
            target / 1e3,
            100.0 * (res.ktot_after / target - 1.0),
            res.history.len(),
            res.wall_time_s,
        );
        desc = res.desc;
    }
    let out = out.unwrap_or_else(|| {
        let stem = tire
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "tire".into());
        tire.with_file_name(format!("{stem}_calibrated.toml"))
    });
    outfiles::write_atomic(&out, desc.to_toml_string_over(&original))?;
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// `fea_offline tire-info`: the built tire's dimensions, masses and mesh.
fn tire_info(tire: &Path, fid: Fidelity, pressure: Option<f64>) -> Result<ExitCode, Box<dyn std::error::Error>> {
    let desc = TireDescription::from_file(tire)?;
    let t = FeTire::build(&desc, pressure.unwrap_or(desc.inflation_pressure), fid)?;
    println!("{} at {:.1} kPa, {} fidelity", desc.name, t.pressure / 1e3, fid.name());
    println!(
        "  inflated outer radius {:.5} m, overall width {:.5} m; mould {:?}",
        t.r0, t.section_width, t.mold
    );
    println!(
        "  mass {:.3} kg (tread band {:.3}, crown {:.3}); crown Iby {:.4}, Ibx {:.4} kg m^2",
        t.masses.total, t.masses.tread_band, t.masses.crown, t.masses.crown_iby, t.masses.crown_ibx
    );
    for (b, m) in &t.masses.parts {
        if *m > 0.0 {
            println!("    {b:<22} {m:>8.3} kg");
        }
    }
    if let Some(c) = &desc.mass_calibration {
        println!(
            "  densities calibrated to the weighed {} kg: factor {:.5} on {} ({} fidelity; {:.3} kg before)",
            c.weighed_mass, c.factor, c.scaled, c.fidelity, c.mass_before
        );
    }
    for n in &t.notes {
        println!("  {n}");
    }
    let t3 = t.model_3d(&Tire3dOptions::default())?;
    println!("  3D: {:?}", t3.stats);
    Ok(ExitCode::SUCCESS)
}

//! `ringsim`: the thesis's virtual tests, a quarter car over cleats and rough roads, and brake
//! and traction runs, on the rigid ring tire model. CSV out, summaries, JSON, plots.

mod bench;
mod drawbar;
mod fit;
mod multipass;
mod output;
mod rut;
mod soil;

use clap::{Parser, ValueEnum};
use ring_model::model::{ModelOptions, Resistance};
use ring_model::paramfile::{ParamSet, SurfaceTable};
use ring_model::virtual_tests::{self as vt, Context, Report, ScenarioConfig};
use std::path::PathBuf;
use std::process::ExitCode;

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Scenario {
    /// Drop test: tire held 20 mm above the surface, loaded, released (ktot, ξtot, Ctot)
    Drop,
    /// Tread drop: the tread alone on the residual spring, loaded, released (kvr, cvr)
    TreadDrop,
    /// Rotation test: rim fixed, tread rigid, free to rotate (kbθ, cbθ)
    Rotation,
    /// Lateral test: rim fixed, tread rigid, free laterally (kby, cby)
    Lateral,
    /// Tilt test: rim fixed, tread rigid, free to tilt (kbγ, cbγ)
    Tilt,
    /// Spindle lateral test on the surface (kl or kl,tot,soil, cl)
    SpindleLateral,
    /// Drum slip test: 3.4 m drum, 10 km/h (kk)
    DrumSlip,
    /// Traction test: spun up to 20 km/h and released (kk on the surface, motion resistance)
    Traction,
    /// Steady-state steering at 8 km/h, 0–20° (Fy(α), Mz(α); kf, kM, σ); `steer` is accepted as its former name
    #[value(alias = "steer")]
    Steering,
    /// Quarter car over a cleat (spindle forces, spectrum peaks, model modes)
    Cleat,
    /// Quarter car over an ISO 8608 road or a CSV profile (RMS acceleration, dynamic load coefficient)
    Road,
    /// Quarter car, brake-torque step (Fx(t), κ(t), peak)
    Brake,
    /// Deformable soil: the towed wheel over the same track N times (sinkage, motion resistance, rut per pass)
    Multipass,
    /// Deformable soil: drawbar pull and sinkage against slip, fresh soil per case, against the Mohr–Coulomb limit
    Drawbar,
    /// Every virtual test: parameter / set value / identified value / relative difference
    Identify,
    /// Benchmark of the model step (ns per step, per simulated 1 ms, real-time factor)
    Bench,
    /// Print the parameter table (every parameter, its unit, range and meaning)
    Params,
    /// Print the scenario settings with their defaults (a scenario file to edit)
    Defaults,
}

impl Scenario {
    fn name(self) -> &'static str {
        match self {
            Scenario::Drop => "drop",
            Scenario::TreadDrop => "tread-drop",
            Scenario::Rotation => "rotation",
            Scenario::Lateral => "lateral",
            Scenario::Tilt => "tilt",
            Scenario::SpindleLateral => "spindle-lateral",
            Scenario::DrumSlip => "drum-slip",
            Scenario::Traction => "traction",
            Scenario::Steering => "steering",
            Scenario::Cleat => "cleat",
            Scenario::Road => "road",
            Scenario::Brake => "brake",
            Scenario::Multipass => "multipass",
            Scenario::Drawbar => "drawbar",
            Scenario::Identify => "identify",
            Scenario::Bench => "bench",
            Scenario::Params => "params",
            Scenario::Defaults => "defaults",
        }
    }
}

/// How the sidewall's lateral damper follows kby under the lateral split (`ring_model::fit::DamperLaw`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FitDamperLaw {
    /// cby/kby kept: targets from a ring model (viscous dampers)
    Viscous,
    /// the loss factor ω cby/kby kept: targets from a tire with hysteretic rubber (the FE tire's, as `fea_offline regenerate`)
    Hysteretic,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SoilResistance {
    /// A horizontal force through the belt centre (a towed tire rolls at slip ≈ 0)
    Force,
    /// The thesis's rolling resistance moment on the belt
    Moment,
}

/// Rigid ring tire test rig (Slade 2009 off-road rigid ring model).
///
/// Runs on the embedded default parameter set (rhd_315_80r22_5_corrected) unless --params is
/// given. The quarter car is a truck drive-axle corner carrying the static load: unsprung mass
/// 250 kg (sprung mass = load/g − 250 kg), suspension 200 kN/m and 12 kN s/m, hub spin inertia
/// 7 kg m² on top of the rim's Iay; `ringsim defaults` prints every setting, `--scenario FILE`
/// changes them. SI units throughout (N, m, s, kg, rad).
#[derive(Debug, Parser)]
#[command(
    name = "ringsim",
    version,
    allow_negative_numbers = true,
    after_help = "Examples:\n  ringsim identify\n  ringsim cleat --speed 15 --out cleat.csv --plot cleat.svg\n  ringsim traction --surface dense_sand --json\n  ringsim identify --params rhd_315_80r22_5_thesis\n  ringsim multipass --soil dense_sand --rut-plot rut.svg\n  ringsim drawbar --soil dense_sand --json\n  ringsim identify --params param_sets/rhd_315_80r22_5_fe_pressures.toml --pressure 100psi"
)]
struct Cli {
    /// What to run.
    #[arg(value_enum)]
    scenario: Scenario,
    /// Parameter set: a built-in name or a .toml file [default: rhd_315_80r22_5_corrected].
    #[arg(long, value_name = "FILE|NAME")]
    params: Option<String>,
    /// Surface of the set [default: rigid_road; identify: rigid_road and every soil].
    #[arg(long, value_name = "NAME")]
    surface: Option<String>,
    /// Static vertical load, N [default: the set's nominal load].
    #[arg(long, value_name = "N")]
    load: Option<f64>,
    /// Inflation pressure, Pa, or with a unit (`85psi`, `586kPa`, `5.86bar`), for a set tabulated
    /// over pressure (refused outside its table) [default: the set's nominal pressure].
    #[arg(long, value_name = "PA", value_parser = parse_pressure)]
    pressure: Option<f64>,
    /// Speed of the scenario, m/s (cleat, road, brake, steering, drum-slip, traction, multipass, drawbar).
    #[arg(long, value_name = "M/S")]
    speed: Option<f64>,
    /// Output (host) time step, s.
    #[arg(long, value_name = "S", default_value_t = 1e-3)]
    dt: f64,
    /// Largest internal integration step, s.
    #[arg(long, value_name = "S", default_value_t = ring_model::integrate::DEFAULT_INTERNAL_STEP)]
    internal_step: f64,
    /// Length of the run, s (for the sidewall tests: the whole test).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Scenario settings (TOML; `ringsim defaults` prints the keys).
    #[arg(long, value_name = "FILE")]
    scenario_file: Option<PathBuf>,
    /// Write the time history as CSV (header row with units).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write a figure of the main curve (SVG).
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Print one flat JSON object (SI, snake_case keys) instead of the summary.
    #[arg(long)]
    json: bool,
    /// identify: also fit the dampers so the model reproduces the responses (model-based fit).
    #[arg(long)]
    fit: bool,
    /// identify --fit: responses to fit (`<surface>_<test>.csv`: `time_s,<channel>`); default: the set's own model.
    #[arg(long, value_name = "DIR", requires = "fit")]
    targets: Option<PathBuf>,
    /// identify --fit: write one SVG per test (target, thesis-method model, fitted model) here.
    #[arg(long, value_name = "DIR", requires = "fit")]
    plot_dir: Option<PathBuf>,
    /// identify --fit: also fit the compliance splits, as `fea_offline regenerate --identify fit`
    /// does: kvr/kbz at the set's ktot from the drop (cvr from the drop, cbz and cbx at its loss
    /// factor, the tread drop left out) and kby at the set's kl from the spindle test (cby at its
    /// loss factor, the lateral test left out).
    #[arg(long, requires = "fit")]
    fit_split: bool,
    /// identify --fit --fit-split: how cby follows kby.
    #[arg(long, value_enum, default_value_t = FitDamperLaw::Viscous, requires = "fit_split")]
    fit_damper_law: FitDamperLaw,
    /// The thesis's linear contact (no saturation).
    #[arg(long)]
    linear: bool,
    /// How motion resistance acts on soil.
    #[arg(long, value_enum, default_value_t = SoilResistance::Force)]
    soil_resistance: SoilResistance,
    /// multipass, drawbar: soil of the deformable terrain, a soil of the library [default:
    /// dense_sand]; bench: step the tire on this soil's deformable terrain.
    #[arg(long, value_name = "NAME")]
    soil: Option<String>,
    /// multipass, drawbar, bench --soil: soil library file [default: the built-in param_sets/terrains/soils.toml].
    #[arg(long, value_name = "LIBRARY.toml")]
    terrain_file: Option<String>,
    /// multipass, drawbar, bench --soil: side of the terrain's cells, m [default: 0.04, the terrain's default].
    #[arg(long, value_name = "M")]
    cell_size: Option<f64>,
    /// multipass, drawbar: distance the rim travels on each run, m [default: multipass 6, drawbar 3].
    #[arg(long, value_name = "M")]
    track_length: Option<f64>,
    /// multipass, drawbar: where the steady part of each run begins, m [default: multipass 2, drawbar 1.5].
    #[arg(long, value_name = "M")]
    steady_from: Option<f64>,
    /// multipass: passes over the track [default: 5].
    #[arg(long, value_name = "N")]
    passes: Option<usize>,
    /// drawbar: the slips i = 1 − V/(Ω Re), comma-separated [default: 0,0.05,0.1,0.2,…,0.8].
    #[arg(long, value_name = "I,I,…", value_delimiter = ',')]
    slips: Option<Vec<f64>>,
    /// multipass: write the height map of the terrain after the last pass (SVG).
    #[arg(long, value_name = "FILE.svg")]
    rut_plot: Option<PathBuf>,
    /// multipass: write the rut's depth along the track's centre line after each pass (SVG).
    #[arg(long, value_name = "FILE.svg")]
    rut_profile: Option<PathBuf>,
    /// multipass: write the rut's depth across the track at mid-track after each pass (SVG).
    #[arg(long, value_name = "FILE.svg")]
    rut_section: Option<PathBuf>,
}

fn parse_pressure(text: &str) -> Result<f64, String> {
    ring_model::units::Dim::Pressure.parse_value(text)
}

/// A failure, printed as one line.
struct Failure(String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure(e.to_string())
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        eprintln!(
            "ringsim: internal error: {msg} ({})",
            info.location().map(|l| l.to_string()).unwrap_or_default()
        );
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            let text = e.to_string();
            let first = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("invalid arguments")
                .trim_start_matches("error: ");
            eprintln!("ringsim: error: {first} (see ringsim --help)");
            return ExitCode::from(2);
        }
    };
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(msg)) => {
            eprintln!("ringsim: error: {}", msg.replace('\n', " "));
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> Result<(), Failure> {
    match cli.scenario {
        Scenario::Params => {
            output::print_params();
            return Ok(());
        }
        Scenario::Defaults => {
            print!("{}", ScenarioConfig::defaults_toml());
            return Ok(());
        }
        _ => {}
    }
    let set = match &cli.params {
        Some(p) => ParamSet::load(p)?,
        None => ParamSet::default_set(),
    };
    // every scenario runs on the set at one pressure (bilinear in load and pressure, see
    // `ParamSet::at_pressure`)
    let set = set.for_pressure(cli.pressure)?;
    let mut config = match &cli.scenario_file {
        Some(f) => ScenarioConfig::from_file(f)?,
        None => ScenarioConfig::default(),
    };
    apply_overrides(cli, &mut config)?;
    check_run_length(cli)?;
    check_soil_options(cli)?;
    config.validate("command line")?;
    let load = cli.load.unwrap_or_else(|| set.nominal_load());
    if !(load.is_finite() && load > 0.0) {
        return Err(Failure(format!("--load {load}: must be a positive number of newtons")));
    }
    let options = ModelOptions {
        saturation: !cli.linear,
        soil_resistance: match cli.soil_resistance {
            SoilResistance::Force => Resistance::CentreForce,
            SoilResistance::Moment => Resistance::Moment,
        },
        ..ModelOptions::default()
    };
    let context = |surface: &str| Context::new(&set, surface, load, options, config.clone(), cli.dt, cli.internal_step);
    let default_surface = set
        .surfaces
        .iter()
        .find(|s| matches!(s.table, SurfaceTable::Rigid(_)))
        .map(|s| s.name.clone())
        .unwrap_or_else(|| set.surfaces[0].name.clone());
    let surface = cli.surface.clone().unwrap_or(default_surface.clone());
    let meta = output::Meta {
        scenario: cli.scenario.name(),
        set: &set,
        load,
        dt: cli.dt,
        surface: &surface,
    };
    match cli.scenario {
        Scenario::Identify => {
            if cli.out.is_some() || cli.plot.is_some() {
                return Err(Failure(
                    "identify writes no history: run a single test for --out/--plot".into(),
                ));
            }
            let mut surfaces = vec![default_surface.clone()];
            match &cli.surface {
                Some(s) if *s != default_surface => surfaces.push(s.clone()),
                Some(_) => {}
                None => surfaces.extend(
                    set.surfaces
                        .iter()
                        .filter(|s| matches!(s.table, SurfaceTable::Soil { .. }))
                        .map(|s| s.name.clone()),
                ),
            }
            let contexts = surfaces.iter().map(|s| context(s)).collect::<Result<Vec<_>, _>>()?;
            let reports = vt::identify_all(&contexts)?;
            let fitted = if cli.fit {
                Some(fit::run(
                    &set,
                    &contexts,
                    cli.targets.as_deref(),
                    cli.plot_dir.as_deref(),
                    cli.fit_split,
                    match cli.fit_damper_law {
                        FitDamperLaw::Viscous => ring_model::fit::DamperLaw::Viscous,
                        FitDamperLaw::Hysteretic => ring_model::fit::DamperLaw::Hysteretic,
                    },
                )?)
            } else {
                None
            };
            if cli.json {
                output::print_json_with(
                    &meta,
                    &reports,
                    fitted.as_ref().map(fit::json_entries).unwrap_or_default(),
                );
            } else {
                output::print_identify(&meta, &reports);
                if let Some(f) = &fitted {
                    fit::print(f);
                }
            }
        }
        Scenario::Multipass | Scenario::Drawbar => {
            let ctx = context(&surface)?;
            run_on_soil(cli, &ctx, &meta)?;
        }
        Scenario::Bench if cli.soil.is_some() => {
            let ctx = context(&surface)?;
            let choice = soil_choice(cli)?;
            let result = bench::run_on_soil(&ctx, &choice)?;
            if cli.json {
                bench::print_soil_json(&meta, &choice, &result);
            } else {
                bench::print_soil(&meta, &choice, &result);
            }
        }
        Scenario::Bench => {
            let ctx = context(&surface)?;
            let result = bench::run(&ctx);
            if cli.json {
                bench::print_json(&meta, &result);
            } else {
                bench::print(&meta, &result);
            }
        }
        s => {
            let ctx = context(&surface)?;
            let report: Report = match s {
                Scenario::Drop => vt::drop(&ctx)?,
                Scenario::TreadDrop => vt::tread_drop(&ctx)?,
                Scenario::Rotation => vt::rotation(&ctx)?,
                Scenario::Lateral => vt::lateral(&ctx)?,
                Scenario::Tilt => vt::tilt(&ctx)?,
                Scenario::SpindleLateral => vt::spindle_lateral(&ctx)?,
                Scenario::DrumSlip => vt::drum_slip(&ctx)?,
                Scenario::Traction => vt::traction(&ctx)?,
                Scenario::Steering => vt::steering(&ctx, None)?,
                Scenario::Cleat => vt::cleat(&ctx)?,
                Scenario::Road => vt::road(&ctx)?,
                Scenario::Brake => vt::brake(&ctx)?,
                _ => unreachable!("handled above"),
            };
            write_files(cli, &report)?;
            if cli.json {
                output::print_json(&meta, std::slice::from_ref(&report));
            } else {
                output::print_report(&meta, &report);
            }
        }
    }
    Ok(())
}

/// `multipass` and `drawbar`: the soil, the track, the run and its outputs.
fn run_on_soil(cli: &Cli, ctx: &Context, meta: &output::Meta) -> Result<(), Failure> {
    let choice = soil_choice(cli)?;
    let soil_name = choice.soil.name.as_str();
    let meta = output::Meta {
        surface: &choice.soil.name,
        ..*meta
    };
    let report = if cli.scenario == Scenario::Multipass {
        let rig = soil::SoilRig::new(ctx, track(cli, multipass::TRACK)?)?;
        let m = multipass::run(&rig, &choice, cli.passes.unwrap_or(5))?;
        if let Some(p) = &cli.rut_plot {
            rut::write_map(p, &m, &rig, soil_name)?;
        }
        if let Some(p) = &cli.rut_profile {
            rut::write_profile(p, &m, soil_name)?;
        }
        if let Some(p) = &cli.rut_section {
            rut::write_section(p, &m, soil_name)?;
        }
        if !cli.json {
            multipass::print(&meta, &m, &rig, &choice);
        }
        multipass::report(&m, &rig, &choice)
    } else {
        let rig = soil::SoilRig::new(ctx, track(cli, drawbar::TRACK)?)?;
        let slips = cli.slips.clone().unwrap_or_else(|| drawbar::SLIPS.to_vec());
        let cases = drawbar::run(&rig, &choice, &slips)?;
        if !cli.json {
            drawbar::print(&meta, &cases, &rig, &choice);
        }
        drawbar::report(&cases, &rig, &choice)
    };
    write_files(cli, &report)?;
    if cli.json {
        output::print_json(&meta, std::slice::from_ref(&report));
    }
    Ok(())
}

/// `--out` (the report's history as CSV) and `--plot` (its main curve).
fn write_files(cli: &Cli, report: &Report) -> Result<(), Failure> {
    if let Some(path) = &cli.out {
        output::write_csv(path, report)?;
    }
    if let Some(path) = &cli.plot {
        output::write_plot(path, report)?;
    }
    Ok(())
}

/// The track of `defaults` with `--speed`, `--track-length`, `--steady-from`.
fn track(cli: &Cli, defaults: soil::Track) -> Result<soil::Track, Failure> {
    defaults.with(cli.speed, cli.track_length, cli.steady_from)
}

/// The soil of `--soil` (default dense_sand) from `--terrain-file`, cells of `--cell-size`.
fn soil_choice(cli: &Cli) -> Result<soil::SoilChoice, Failure> {
    let name = cli.soil.as_deref().unwrap_or("dense_sand");
    soil::SoilChoice::load(
        name,
        cli.terrain_file.as_deref(),
        cli.cell_size.unwrap_or(ring_model::deformable::Grid::DEFAULT_CELL),
    )
}

/// The options of the runs on a deformable terrain are refused elsewhere.
fn check_soil_options(cli: &Cli) -> Result<(), Failure> {
    let name = cli.scenario.name();
    let multipass_only = [
        ("--passes", cli.passes.is_some()),
        ("--rut-plot", cli.rut_plot.is_some()),
        ("--rut-profile", cli.rut_profile.is_some()),
        ("--rut-section", cli.rut_section.is_some()),
    ];
    for (flag, given) in multipass_only {
        if given && cli.scenario != Scenario::Multipass {
            return Err(Failure(format!("{flag} applies to `multipass`, not to `{name}`")));
        }
    }
    if cli.slips.is_some() && cli.scenario != Scenario::Drawbar {
        return Err(Failure(format!("--slips applies to `drawbar`, not to `{name}`")));
    }
    let track_flags = [
        ("--track-length", cli.track_length.is_some()),
        ("--steady-from", cli.steady_from.is_some()),
    ];
    for (flag, given) in track_flags {
        if given && !matches!(cli.scenario, Scenario::Multipass | Scenario::Drawbar) {
            return Err(Failure(format!(
                "{flag} applies to `multipass` and `drawbar`, not to `{name}`"
            )));
        }
    }
    let on_soil = matches!(cli.scenario, Scenario::Multipass | Scenario::Drawbar | Scenario::Bench);
    let soil_flags = [
        ("--soil", cli.soil.is_some()),
        ("--terrain-file", cli.terrain_file.is_some()),
        ("--cell-size", cli.cell_size.is_some()),
    ];
    for (flag, given) in soil_flags {
        if given && !on_soil {
            return Err(Failure(format!(
                "{flag} applies to `multipass`, `drawbar` and `bench`, not to `{name}`"
            )));
        }
    }
    Ok(())
}

/// The most internal steps one run of a test may take when its length is given (about a
/// minute of computing), and the number above which ringsim says the run will take a while.
const MAX_RUN_STEPS: f64 = 1e8;
/// The fastest scenario speed ringsim runs, m/s.
const MAX_SPEED: f64 = 100.0;
const LONG_RUN_STEPS: f64 = 1e6;

/// Refuse a --duration, --dt or --internal-step that would run for hours (or for ever), and say
/// so on stderr when a run will take a while.
fn check_run_length(cli: &Cli) -> Result<(), Failure> {
    if !(cli.internal_step.is_finite() && cli.internal_step >= 1e-6) {
        return Err(Failure(format!(
            "--internal-step {:e}: must be at least 1e-6 s (the model needs no finer steps; the FMU's range is the same)",
            cli.internal_step
        )));
    }
    if !(cli.dt.is_finite() && cli.dt >= 1e-6) {
        return Err(Failure(format!(
            "--dt {:e}: the time step must be at least 1e-6 s (every step of the history is recorded)",
            cli.dt
        )));
    }
    let Some(d) = cli.duration.filter(|d| d.is_finite() && *d > 0.0) else {
        return Ok(());
    };
    let steps = d / cli.internal_step.min(cli.dt);
    let name = cli.scenario.name();
    if steps > MAX_RUN_STEPS {
        return Err(Failure(format!(
            "--duration {d}: {steps:.1e} steps of {} s per run, more than {MAX_RUN_STEPS:.0e} (about a minute of computing); the tests settle within seconds",
            cli.internal_step.min(cli.dt)
        )));
    }
    if steps > LONG_RUN_STEPS {
        eprintln!("ringsim {name}: --duration {d} s is {steps:.1e} steps per run; this takes a while");
    }
    Ok(())
}

/// Apply --speed and --duration to the scenario's settings.
fn apply_overrides(cli: &Cli, c: &mut ScenarioConfig) -> Result<(), Failure> {
    let name = cli.scenario.name();
    if let Some(v) = cli.speed {
        if !(v.is_finite() && v > 0.0) {
            return Err(Failure(format!("--speed {v}: must be a positive number of m/s")));
        }
        if v > MAX_SPEED {
            return Err(Failure(format!(
                "--speed {v:e}: at most {MAX_SPEED} m/s (the contact's equations stay non-stiff for the internal step up to about 60 m/s, and a road's profile is laid out for the whole run)"
            )));
        }
        match cli.scenario {
            Scenario::Cleat => c.cleat.speed = v,
            Scenario::Road => c.road.speed = v,
            Scenario::Brake => c.brake.speed = v,
            Scenario::Steering => c.steering.speed = v,
            Scenario::DrumSlip => c.drum.speed = v,
            Scenario::Traction => c.traction.speed = v,
            // the runs on a deformable terrain take their track's speed (`soil::Track`)
            Scenario::Multipass | Scenario::Drawbar => {}
            _ => return Err(Failure(format!("--speed does not apply to `{name}`"))),
        }
    }
    if let Some(d) = cli.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(Failure(format!("--duration {d}: must be a positive number of seconds")));
        }
        match cli.scenario {
            Scenario::Drop | Scenario::TreadDrop => c.drop.duration = d,
            Scenario::Rotation | Scenario::Lateral | Scenario::Tilt => {
                let free = d - c.sidewall.ramp - c.sidewall.hold;
                if free <= 0.0 {
                    return Err(Failure(format!(
                        "--duration {d}: the {name} test needs more than ramp + hold = {} s",
                        c.sidewall.ramp + c.sidewall.hold
                    )));
                }
                c.sidewall.free = free;
            }
            Scenario::SpindleLateral => {
                let free = d - c.spindle.ramp - c.spindle.hold;
                if free <= 0.0 {
                    return Err(Failure(format!(
                        "--duration {d}: the spindle test needs more than ramp + hold = {} s",
                        c.spindle.ramp + c.spindle.hold
                    )));
                }
                c.spindle.free = free;
            }
            Scenario::DrumSlip => c.drum.duration = d,
            Scenario::Traction => c.traction.duration = d,
            Scenario::Steering => c.steering.settle = d,
            Scenario::Cleat => c.cleat.duration = d,
            Scenario::Road => c.road.duration = d,
            Scenario::Brake => c.brake.duration = d,
            _ => return Err(Failure(format!("--duration does not apply to `{name}`"))),
        }
    }
    Ok(())
}

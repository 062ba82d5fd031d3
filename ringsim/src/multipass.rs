//! `ringsim multipass`: the same towed wheel over the same track of soil N times, the terrain
//! kept between passes (see [`crate::soil`] for the rig). Per pass: the steady sinkage below the
//! undisturbed surface and below the surface the wheel met (the last pass's rut), the motion
//! resistance −Fx/Fz at the rim, the compaction resistance, and the rut depth the pass leaves.

use crate::Failure;
use crate::soil::{Drive, SoilChoice, SoilRig, Steady, Track, along, info, settings};
use ring_model::deformable::{DeformableTerrain, Grid};
use ring_model::virtual_tests::{History, Plot, Report};

/// The default track: 2 m/s over 6 m, steady beyond 2 m.
pub const TRACK: Track = Track {
    speed: 2.0,
    length: 6.0,
    settle: 2.0,
};

/// One pass's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pass {
    /// Means over the steady part.
    pub steady: Steady,
    /// Rut depth on the track's centre line before the pass (what the wheel met), m.
    pub rut_before: f64,
    /// Rut depth on the track's centre line after the pass, m.
    pub rut_after: f64,
}

impl Pass {
    /// Sinkage below the surface the wheel met, m.
    pub fn sinkage_below_met(&self) -> f64 {
        self.steady.sinkage - self.rut_before
    }
}

/// A multipass run: the passes and the terrain they leave.
pub struct Multipass {
    pub passes: Vec<Pass>,
    pub terrain: DeformableTerrain,
    /// The rut's centre-line depth along the track after each pass: (x, depth per pass), m.
    pub profile: Vec<(f64, Vec<f64>)>,
    /// The rut's cross-section at mid-track after each pass: (y, depth per pass), m.
    pub section: Vec<(f64, Vec<f64>)>,
}

/// Where the rut is measured: the steady part, short of the last contact patch (the soil under
/// the wheel where the run ends has not been rolled over).
fn rut_window(track: &Track, steady: &Steady) -> (f64, f64) {
    (track.settle, (track.length - steady.length).max(track.settle))
}

/// Half-width of the cross-section and the height map, m: the tire's width and a margin.
pub fn half_width(rig: &SoilRig) -> f64 {
    0.5 * rig.model.tire.b + 0.1
}

/// Run `passes` passes of `rig` on fresh soil of `choice`.
pub fn run(rig: &SoilRig, choice: &SoilChoice, passes: usize) -> Result<Multipass, Failure> {
    if !(1..=100).contains(&passes) {
        return Err(Failure(format!("--passes {passes}: must be within 1 … 100")));
    }
    let mut terrain = choice.terrain()?;
    let track = rig.track;
    let grid_x = |g: &Grid| {
        (g.index_of(-rig.model.tire.r0)..=g.index_of(track.length + rig.model.tire.r0))
            .map(|i| g.centre_of(i))
            .collect::<Vec<_>>()
    };
    let xs = grid_x(&terrain.grid);
    let w = half_width(rig);
    let ys: Vec<f64> = {
        let g = &terrain.grid;
        (g.index_of(-w)..=g.index_of(w)).map(|j| g.centre_of(j)).collect()
    };
    let x_mid = 0.5 * (track.settle + track.length);
    let mut profile: Vec<(f64, Vec<f64>)> = xs.iter().map(|&x| (x, Vec::new())).collect();
    let mut section: Vec<(f64, Vec<f64>)> = ys.iter().map(|&y| (y, Vec::new())).collect();
    let mut out = Vec::with_capacity(passes);
    let mut rut_before_window = None;
    for _ in 0..passes {
        let before = terrain.grid.clone();
        let steady = rig.roll(&mut terrain, Drive::Towed)?;
        let (a, b) = rut_window(&track, &steady);
        let window = *rut_before_window.get_or_insert((a, b));
        let depth = |g: &Grid, x: f64| g.rut_depth(x, 0.0);
        out.push(Pass {
            steady,
            rut_before: along(&before, window.0, window.1, depth),
            rut_after: along(&terrain.grid, window.0, window.1, depth),
        });
        for (x, d) in profile.iter_mut() {
            d.push(terrain.grid.rut_depth(*x, 0.0));
        }
        for (y, d) in section.iter_mut() {
            d.push(terrain.grid.rut_depth(x_mid, *y));
        }
    }
    Ok(Multipass {
        passes: out,
        terrain,
        profile,
        section,
    })
}

/// The per-pass columns: (CSV and JSON key, value of a pass).
type Column = (&'static str, fn(&Pass) -> f64);

const COLUMNS: [Column; 10] = [
    ("sinkage_m", |p| p.steady.sinkage),
    ("sinkage_below_met_surface_m", Pass::sinkage_below_met),
    ("rut_depth_m", |p| p.rut_after),
    ("motion_resistance", |p| p.steady.motion_resistance()),
    ("compaction_resistance_N", |p| -p.steady.compaction),
    ("fx_N", |p| p.steady.fx),
    ("fz_N", |p| p.steady.fz),
    ("contact_length_m", |p| p.steady.length),
    ("contact_area_m2", |p| p.steady.area),
    ("max_pressure_Pa", |p| p.steady.max_pressure),
];

/// The run as a [`Report`]: one history row per pass (CSV, plot), the columns as JSON lists
/// (index 0 the first pass), and the run's settings and the pass 2 : pass 1 ratios.
pub fn report(m: &Multipass, rig: &SoilRig, choice: &SoilChoice) -> Report {
    let mut names = vec!["pass"];
    names.extend(COLUMNS.iter().map(|c| c.0));
    let mut history = History::new(&names);
    for (i, p) in m.passes.iter().enumerate() {
        let mut row = vec![(i + 1) as f64];
        row.extend(COLUMNS.iter().map(|c| c.1(p)));
        history.push(&row);
    }
    let lists = COLUMNS
        .iter()
        .map(|(k, f)| (format!("pass_{k}"), m.passes.iter().map(f).collect()))
        .collect();
    let ratio = |f: fn(&Pass) -> f64| match m.passes.as_slice() {
        [a, b, ..] => f(b) / f(a),
        _ => f64::NAN,
    };
    let mut quantities = settings(&rig.track, choice);
    quantities.extend([
        info("passes", "N", "-", m.passes.len() as f64, "passes over the track"),
        info(
            "sinkage_ratio_pass2_to_pass1",
            "z2/z1",
            "-",
            ratio(|p| p.steady.sinkage),
            "steady sinkage below the undisturbed surface, pass 2 over pass 1",
        ),
        info(
            "motion_resistance_ratio_pass2_to_pass1",
            "R2/R1",
            "-",
            ratio(|p| p.steady.motion_resistance()),
            "motion resistance −Fx/Fz, pass 2 over pass 1",
        ),
        info(
            "terrain_memory_bytes_per_m",
            "M/L",
            "B/m",
            m.terrain.grid.memory_bytes() as f64 / rig.track.length,
            "the cells' memory per metre of track",
        ),
    ]);
    Report {
        test: "multipass".into(),
        surface: choice.soil.name.clone(),
        quantities,
        lists,
        history,
        plot: Plot {
            title: format!("Multipass on {}: sinkage and rut per pass", choice.soil.name),
            x: "pass".into(),
            ys: vec![
                "sinkage_m".into(),
                "sinkage_below_met_surface_m".into(),
                "rut_depth_m".into(),
            ],
            ys_right: vec!["motion_resistance".into()],
            points: true,
        },
        notes: Vec::new(),
    }
}

/// The summary: the run's settings and one line per pass.
pub fn print(meta: &crate::output::Meta, m: &Multipass, rig: &SoilRig, choice: &SoilChoice) {
    let n = m.passes.len();
    let what = format!("towed, {n} pass{}", if n == 1 { "" } else { "es" });
    rig.print_header(meta, choice, &what);
    println!(
        "  {:>4} {:>11} {:>15} {:>11} {:>10} {:>15} {:>11} {:>11}",
        "pass", "sinkage mm", "below met mm", "rut mm", "−Fx/Fz", "compaction N", "Fz N", "length mm"
    );
    for (i, p) in m.passes.iter().enumerate() {
        println!(
            "  {:>4} {:>11.2} {:>15.2} {:>11.2} {:>10.4} {:>15.1} {:>11.1} {:>11.1}",
            i + 1,
            1e3 * p.steady.sinkage,
            1e3 * p.sinkage_below_met(),
            1e3 * p.rut_after,
            p.steady.motion_resistance(),
            -p.steady.compaction,
            p.steady.fz,
            1e3 * p.steady.length
        );
    }
    println!(
        "  terrain memory {} bytes ({:.0} bytes per metre of track, {} tiles)",
        m.terrain.grid.memory_bytes(),
        m.terrain.grid.memory_bytes() as f64 / rig.track.length,
        m.terrain.grid.tiles()
    );
}

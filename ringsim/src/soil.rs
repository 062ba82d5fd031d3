//! `ringsim multipass` and `ringsim drawbar`: the tire on a deformable terrain
//! ([`ring_model::deformable`]), the soil from a soil library.
//!
//! Both runs use one rig: the rim moves along x at a constant speed (a towing carriage), is free
//! vertically with the static load applied to it, and the terrain's C frame is the global frame
//! (the track starts at x = 0 on the line y = 0). A constant speed gives every pass and every slip
//! case the same kinematics over the same cells, so the passes differ only by what the soil
//! remembers; a quarter car would add its sprung mass's motion and lose speed in the rut. Each
//! run starts with the wheel standing at x = 0 on the surface there, sinking in under its load
//! for [`START_HOLD`], before the rim speeds up to the track's speed over [`START_RAMP`].
//!
//! - `multipass`: the wheel towed (spin free, no torque) over the same track N times, the terrain
//!   kept between passes; each pass starts at x = 0 in the rut of the last.
//! - `drawbar`: the spin prescribed for each slip `i = 1 − V/(Ω R_e)` (Wong, *Theory of Ground
//!   Vehicles*, 4th ed., 2008, §2.5), each case on fresh soil; the drawbar pull is Fx at the rim,
//!   compared with the Mohr–Coulomb limit `A c + W tan φ` (A the patch's area, W the load).
//!
//! Each figure is a mean over the steady part of the run: the samples whose rim position lies
//! beyond the settling length, where the sinkage, the slip and the forces have settled.

use crate::Failure;
use ring_model::deformable::library::{NamedSoil, SoilLibrary};
use ring_model::deformable::{Base, DeformableTerrain, Grid};
use ring_model::model::{Constraints, RimState, TireModel};
use ring_model::on_terrain::WheelOnTerrain;
use ring_model::params::GRAVITY;
use ring_model::rig::{Dof, Rig, RigConfig, RigLoads, RigState, RimDofs, Spin};
use ring_model::terrain::Flat;
use ring_model::virtual_tests::{Context, Kind, Quantity};

/// The soil and how its terrain is built: `--soil`, `--terrain-file`, `--cell-size`.
pub struct SoilChoice {
    /// The soil.
    pub soil: NamedSoil,
    /// The library it was read from.
    pub library: String,
    /// Cell side, m.
    pub cell_size: f64,
}

impl SoilChoice {
    /// The soil `name` of the library `file` (the built-in one if `None`).
    pub fn load(name: &str, file: Option<&str>, cell_size: f64) -> Result<Self, Failure> {
        let library = SoilLibrary::load(file.unwrap_or("builtin"))?;
        let soil = library.get(name)?.clone();
        let (lo, hi) = Grid::CELL_RANGE;
        if !(cell_size.is_finite() && (lo..=hi).contains(&cell_size)) {
            return Err(Failure(format!(
                "--cell-size {cell_size}: must be within [{lo}, {hi}] m"
            )));
        }
        Ok(Self {
            soil,
            library: library.origin,
            cell_size,
        })
    }

    /// An untouched, level terrain of this soil.
    pub fn terrain(&self) -> Result<DeformableTerrain, Failure> {
        Ok(DeformableTerrain::new(Grid::new(
            self.soil.law,
            self.cell_size,
            Base::Flat(0.0),
        )?))
    }
}

/// The track of a run: its speed and length, and where its steady part begins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Rim speed along the track, m/s.
    pub speed: f64,
    /// Distance the rim travels, m.
    pub length: f64,
    /// Distance rolled before the steady part (the wheel sinks in and its slip settles), m.
    pub settle: f64,
}

impl Track {
    /// A track's defaults with `--speed`, `--track-length` and `--steady-from` where given;
    /// the steady part must not be empty.
    pub fn with(self, speed: Option<f64>, length: Option<f64>, settle: Option<f64>) -> Result<Self, Failure> {
        let t = Self {
            speed: speed.unwrap_or(self.speed),
            length: length.unwrap_or(self.length),
            settle: settle.unwrap_or(self.settle),
        };
        if !(t.speed.is_finite() && t.speed > 0.0) {
            return Err(Failure(format!(
                "--speed {}: must be a positive number of m/s",
                t.speed
            )));
        }
        if !(t.settle.is_finite() && t.settle >= 0.0 && t.length.is_finite() && t.length > t.settle) {
            return Err(Failure(format!(
                "--track-length {} m and --steady-from {} m: the steady part must begin at 0 or beyond and before the track ends",
                t.length, t.settle
            )));
        }
        Ok(t)
    }
}

/// Means over the steady part of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Steady {
    /// Sinkage of the tire below the undisturbed surface, m.
    pub sinkage: f64,
    /// Longitudinal force of the tire on the rim, N (+ forward).
    pub fx: f64,
    /// Vertical force of the tire on the rim, N (+ up).
    pub fz: f64,
    /// The soil's compaction resistance along the heading, N (− retarding).
    pub compaction: f64,
    /// Contact length, m.
    pub length: f64,
    /// Contact area, m².
    pub area: f64,
    /// Largest soil pressure, Pa.
    pub max_pressure: f64,
    /// Shear the patch can carry, Σ (c + p tan φ) A, N.
    pub shear_cap: f64,
    /// Kinematic slip ratio of the model, −V_sx/|V_x|.
    pub kappa: f64,
    /// Rim spin, rad/s.
    pub spin: f64,
    /// Rim height, m.
    pub rim_z: f64,
}

impl Steady {
    /// Every figure NaN: a run that failed.
    pub fn missing() -> Self {
        Self::default().scaled(f64::NAN)
    }

    /// Motion resistance −Fx/Fz.
    pub fn motion_resistance(&self) -> f64 {
        -self.fx / self.fz
    }

    /// Sum of `other` into `self` (for the mean).
    fn add(&mut self, o: &Self) {
        self.sinkage += o.sinkage;
        self.fx += o.fx;
        self.fz += o.fz;
        self.compaction += o.compaction;
        self.length += o.length;
        self.area += o.area;
        self.max_pressure += o.max_pressure;
        self.shear_cap += o.shear_cap;
        self.kappa += o.kappa;
        self.spin += o.spin;
        self.rim_z += o.rim_z;
    }

    fn scaled(&self, f: f64) -> Self {
        Self {
            sinkage: self.sinkage * f,
            fx: self.fx * f,
            fz: self.fz * f,
            compaction: self.compaction * f,
            length: self.length * f,
            area: self.area * f,
            max_pressure: self.max_pressure * f,
            shear_cap: self.shear_cap * f,
            kappa: self.kappa * f,
            spin: self.spin * f,
            rim_z: self.rim_z * f,
        }
    }
}

/// How the wheel spins along a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// Towed: free to spin, no torque.
    Towed,
    /// Spin prescribed, rad/s.
    Spin(f64),
}

/// The tire on the towing carriage over a deformable terrain.
pub struct SoilRig<'a> {
    /// The scenario (load, steps, the quarter car's hub inertia).
    pub ctx: &'a Context,
    /// The tire on the deformable terrain ([`TireModel::for_terrain`]).
    pub model: TireModel,
    /// The track.
    pub track: Track,
}

impl<'a> SoilRig<'a> {
    /// The rig for the tire of `ctx` (its surface must be a rigid road: the tire's values).
    pub fn new(ctx: &'a Context, track: Track) -> Result<Self, Failure> {
        let model = TireModel::for_terrain(&ctx.resolved, ctx.model.options)?;
        Ok(Self { ctx, model, track })
    }

    /// The summary's first line: the scenario, set, soil, load, `what` the wheel does, track.
    pub fn print_header(&self, meta: &crate::output::Meta, choice: &SoilChoice, what: &str) {
        println!(
            "ringsim {}: set {}, soil {} ({}), load {} N, {what}, {} m/s over {} m, steady beyond {} m, cells {} m",
            meta.scenario,
            meta.set.name,
            choice.soil.name,
            choice.library,
            meta.load,
            self.track.speed,
            self.track.length,
            self.track.settle,
            choice.cell_size
        );
    }

    fn config(&self, drive: Drive) -> RigConfig {
        let t = &self.model.tire;
        RigConfig {
            x: Dof::Velocity(self.track.speed),
            z: Dof::Free(t.ma),
            spin: match drive {
                Drive::Towed => Spin::Free(t.iay + self.ctx.config.quarter_car.hub_spin_inertia),
                Drive::Spin(_) => Spin::Prescribed,
            },
            ..RigConfig::fixed(Constraints::FREE)
        }
    }

    /// The start of a run at x = 0: the rim at rest carrying the load on a level road (the
    /// belt's static state), raised or lowered to the terrain's current surface there.
    fn start(&self, terrain: &DeformableTerrain) -> Result<RigState, Failure> {
        let targets = ring_model::equilibrium::Targets {
            wheel_load: Some(self.ctx.test_load()),
            drive_torque: None,
        };
        let (belt, r) = self.model.equilibrium(&RimState::default(), &Flat::GROUND, targets)?;
        Ok(RigState {
            belt,
            rim: RimDofs {
                z: r.z + terrain.grid.surface_height(0.0, 0.0),
                ..RimDofs::default()
            },
        })
    }

    /// The rim's speed and acceleration at time `t`: at rest while the wheel sinks in
    /// ([`START_HOLD`]), then a half-cosine ramp to the track's speed over [`START_RAMP`].
    fn speed(&self, t: f64) -> (f64, f64) {
        let (t0, t1) = (START_HOLD, START_HOLD + START_RAMP);
        let v = self.track.speed;
        let accel = if t > t0 && t < t1 {
            v * std::f64::consts::PI / (2.0 * START_RAMP) * (std::f64::consts::PI * (t - t0) / START_RAMP).sin()
        } else {
            0.0
        };
        (v * ring_model::virtual_tests::ramp(t, t0, t1), accel)
    }

    /// Roll the track once on `terrain` (which keeps what the wheel did to it) and return the
    /// means over the steady part. The wheel starts at rest at x = 0 and sinks in under the
    /// load before the rim moves, so that every run begins from the same static state and the
    /// slip builds up with the speed: a wheel set rolling onto virgin soil at a large slip
    /// starts the tread's slip states ringing, and they dig the wheel in (at 50 % slip on dense
    /// sand about half the pull and a third more sinkage than from a standing start). A run whose tread
    /// deflection leaves the tire's size (|u| > R0) or whose forces are not finite is an error,
    /// and so is a steady sinkage beyond R0 (the ring's circle then lies wholly in the soil).
    pub fn roll(&self, terrain: &mut DeformableTerrain, drive: Drive) -> Result<Steady, Failure> {
        let rig = Rig::new(&self.model, self.config(drive), &Flat::GROUND);
        let mut s = self.start(terrain)?;
        let applied = -(self.ctx.test_load() - self.model.tire.ma * GRAVITY);
        let loads = |t: f64, _: &RigState| {
            let (v, a) = self.speed(t);
            RigLoads {
                rim_force: [0.0, 0.0, applied],
                rim_accel: [a, 0.0, 0.0],
                // the slip held while the rim speeds up
                spin_target: match drive {
                    Drive::Towed => 0.0,
                    Drive::Spin(w) => w * v / self.track.speed,
                },
                ..RigLoads::default()
            }
        };
        let mut wheel = WheelOnTerrain::new(terrain, [0.0, 0.0], 0.0);
        let dt = self.ctx.dt;
        let t_end = START_HOLD + START_RAMP + self.track.length / self.track.speed;
        let (mut sum, mut count) = (Steady::default(), 0usize);
        let mut i = 0usize;
        while s.rim.x < self.track.length && (i as f64) * dt < t_end {
            let (out, _) = rig.step_on(&mut s, i as f64 * dt, dt, self.ctx.max_step, &loads, &mut wheel);
            i += 1;
            if !(s.rim.z.is_finite() && out.force.iter().all(|f| f.is_finite()) && out.u.abs() < self.model.tire.r0) {
                return Err(Failure(format!(
                    "the run diverged at x = {:.3} m (tread deflection {:.3e} m, slip state {:.3e})",
                    s.rim.x, out.u, out.kappa_transient
                )));
            }
            if s.rim.x >= self.track.settle {
                let p = &wheel.last;
                sum.add(&Steady {
                    sinkage: p.sinkage,
                    fx: out.force[0],
                    fz: out.force[2],
                    compaction: p.resistance,
                    length: p.length,
                    area: p.area,
                    max_pressure: p.max_pressure,
                    shear_cap: p.shear_cap,
                    kappa: out.kappa,
                    spin: s.rim.spin,
                    rim_z: s.rim.z,
                });
                count += 1;
            }
        }
        if count == 0 {
            return Err(Failure(format!(
                "the track of {} m has no steady part beyond its settling length of {} m",
                self.track.length, self.track.settle
            )));
        }
        let steady = sum.scaled(1.0 / count as f64);
        if steady.sinkage > self.model.tire.r0 {
            return Err(Failure(format!(
                "the wheel sinks {:.3} m, beyond the tire's radius R0 = {} m: the soil cannot carry the load (it has no firmer layer below)",
                steady.sinkage, self.model.tire.r0
            )));
        }
        Ok(steady)
    }
}

/// Time the wheel stands at the start of a run, sinking in under the load, s.
pub const START_HOLD: f64 = 0.3;
/// Time the rim takes to reach the track's speed from rest, s.
pub const START_RAMP: f64 = 0.5;

/// Mean of `f(grid, x)` over the centres of the cells from x = `from` to `to` (m).
pub fn along(grid: &Grid, from: f64, to: f64, f: impl Fn(&Grid, f64) -> f64) -> f64 {
    let (i0, i1) = (grid.index_of(from), grid.index_of(to));
    let n = (i1 - i0 + 1).max(1);
    (i0..=i1).map(|i| f(grid, grid.centre_of(i))).sum::<f64>() / n as f64
}

/// A figure reported for information (JSON key `key`, no set value).
pub fn info(key: &str, symbol: &str, unit: &str, value: f64, note: &str) -> Quantity {
    Quantity::other(key, symbol, unit, value, None, Kind::Info, note)
}

/// The settings of a run as reported figures: speed, track length, start of the steady part,
/// cell size.
pub fn settings(track: &Track, choice: &SoilChoice) -> Vec<Quantity> {
    vec![
        info("speed_m_per_s", "V", "m/s", track.speed, "rim speed"),
        info("track_length_m", "L", "m", track.length, "distance of each run"),
        info("steady_from_m", "x0", "m", track.settle, "the steady part begins"),
        info("cell_size_m", "d", "m", choice.cell_size, "terrain cell side"),
    ]
}

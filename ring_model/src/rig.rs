//! Test rigs: the tire on a rim whose motions are fixed, prescribed or free, optionally under a
//! quarter-car suspension or on a drum. Every virtual test and the quarter car of `ringsim` is a
//! [`RigConfig`]; the tire's equations are [`TireModel::rates`], integrated together with the rig's
//! own degrees of freedom by the same RK4 as everywhere else.
//!
//! Rig equations (C frame, z up):
//! - rim longitudinal (carriage) `m_x v̇_x = F_x,tire + F_x,ext` (or a prescribed velocity);
//! - rim lateral `m_y v̇_y = F_y,tire + F_y,ext`;
//! - rim vertical `m_z v̇_z = F_z,tire + F_z,ext − m_z g + F_susp`, with the suspension force on
//!   the rim `F_susp = −(m_s g − k_s (r − r0) − c_s ṙ)`, `r = z_s − z_a`, and the sprung mass
//!   `m_s z̈_s = m_s g − k_s (r − r0) − c_s ṙ − m_s g` (static at `r = r0`);
//! - rim spin `I_a Ω̇_a = M_y,tire + T_ext`;
//! - drum `(I_d / R_d²) V̇_d = F_x,contact` (the tire drives the drum surface).

use crate::deformable::SoilPatch;
use crate::integrate::{OdeState, rk4_with_k1, substeps};
use crate::model::{BeltLoads, BeltState, Constraints, RimState, TireModel, TireOutput, state_struct};
use crate::on_terrain::{NoSoil, PatchSource};
use crate::params::GRAVITY;
use crate::terrain::{Drum, Terrain, TerrainSample, WithPatch};

/// How a rim translation is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dof {
    /// Held at its initial position and velocity zero.
    Fixed,
    /// Moves at a prescribed velocity: this initial value, m/s, changed at the rate
    /// [`RigLoads::rim_accel`] gives.
    Velocity(f64),
    /// Free, with this mass, kg.
    Free(f64),
}

/// How the rim spin is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spin {
    /// Prescribed spin, rad/s (changed by the rig's load function through `spin_target`).
    Prescribed,
    /// Free, with this inertia about the axle, kg m².
    Free(f64),
}

/// Quarter-car suspension above the rim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Suspension {
    /// Sprung mass, kg.
    pub sprung_mass: f64,
    /// Spring stiffness, N/m.
    pub stiffness: f64,
    /// Damper, N s/m.
    pub damping: f64,
}

/// A drum under the tire (axle fixed in x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrumSpec {
    /// Radius, m.
    pub radius: f64,
    /// Inertia about its axis, kg m².
    pub inertia: f64,
}

/// The rig.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigConfig {
    /// Longitudinal rim motion.
    pub x: Dof,
    /// Lateral rim motion.
    pub y: Dof,
    /// Vertical rim motion.
    pub z: Dof,
    /// Rim spin.
    pub spin: Spin,
    /// Suspension and sprung mass, if any.
    pub suspension: Option<Suspension>,
    /// Drum, if any (replaces the terrain).
    pub drum: Option<DrumSpec>,
    /// Belt freedoms.
    pub constraints: Constraints,
}

impl RigConfig {
    /// A fixed rim, belt with the given freedoms, no contact.
    pub fn fixed(constraints: Constraints) -> Self {
        Self {
            x: Dof::Fixed,
            y: Dof::Fixed,
            z: Dof::Fixed,
            spin: Spin::Prescribed,
            suspension: None,
            drum: None,
            constraints,
        }
    }
}

state_struct! {
    /// The rig's own degrees of freedom.
    RimDofs {
        /// Rim position along x, m.
        x,
        /// Rim velocity along x, m/s.
        vx,
        /// Rim lateral position, m.
        y,
        /// Rim lateral velocity, m/s.
        vy,
        /// Rim height, m.
        z,
        /// Rim vertical velocity, m/s.
        vz,
        /// Rim spin, rad/s.
        spin,
        /// Sprung-mass height relative to its static position above the rim, m (r − r0).
        susp,
        /// Sprung-mass vertical velocity, m/s.
        vs,
        /// Drum surface speed, m/s.
        drum,
    }
}

/// Full rig state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RigState {
    /// Belt and contact.
    pub belt: BeltState,
    /// Rim, suspension, drum.
    pub rim: RimDofs,
}

impl OdeState for RigState {
    #[inline]
    fn axpy(&self, h: f64, d: &Self) -> Self {
        Self {
            belt: self.belt.axpy(h, &d.belt),
            rim: self.rim.axpy(h, &d.rim),
        }
    }
}

/// Loads the rig applies at an instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RigLoads {
    /// External force on the rim, C frame, N (e.g. the applied vertical load, downward negative).
    pub rim_force: [f64; 3],
    /// Torque on the rim about the axle, N m (+ drives forward).
    pub rim_torque: f64,
    /// Loads on the belt.
    pub belt: BeltLoads,
    /// Prescribed spin (with [`Spin::Prescribed`]), rad/s.
    pub spin_target: f64,
    /// Acceleration of the rim translations driven by [`Dof::Velocity`], m/s².
    pub rim_accel: [f64; 3],
}

/// What the rig reports each output step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigSample {
    /// Time, s.
    pub t: f64,
    /// State.
    pub state: RigState,
    /// Tire outputs.
    pub tire: TireOutput,
    /// Sprung-mass acceleration, m/s².
    pub sprung_accel: f64,
}

/// The terrain the rig's tire sees: the given one, or a drum moving at the rig's drum speed.
enum Ground<'a, T: ?Sized> {
    Terrain(&'a T),
    Drum(Drum),
}

impl<T: Terrain + ?Sized> Terrain for Ground<'_, T> {
    #[inline]
    fn sample(&self, x: f64, y: f64) -> TerrainSample {
        match self {
            Ground::Terrain(t) => t.sample(x, y),
            Ground::Drum(d) => d.sample(x, y),
        }
    }
}

/// How long a run lasts, its output step and the largest internal step, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPlan {
    /// End time, s.
    pub t_end: f64,
    /// Output step, s.
    pub dt: f64,
    /// Largest internal step, s.
    pub max_step: f64,
}

/// A tire on a rig over a terrain.
pub struct Rig<'a, T: ?Sized> {
    /// The tire.
    pub model: &'a TireModel,
    /// The rig.
    pub config: RigConfig,
    /// The terrain (ignored on a drum).
    pub terrain: &'a T,
}

impl<'a, T: Terrain + ?Sized> Rig<'a, T> {
    /// A rig.
    pub fn new(model: &'a TireModel, config: RigConfig, terrain: &'a T) -> Self {
        Self { model, config, terrain }
    }

    /// The rim as the tire sees it.
    #[inline]
    pub fn rim_state(&self, r: &RimDofs) -> RimState {
        RimState {
            x: r.x,
            y: r.y,
            z: r.z,
            vx: r.vx,
            vy: r.vy,
            vz: r.vz,
            spin: r.spin,
            camber: 0.0,
            camber_rate: 0.0,
        }
    }

    fn ground(&self, r: &RimDofs) -> Ground<'_, T> {
        match self.config.drum {
            Some(d) => Ground::Drum(Drum {
                radius: d.radius,
                top: 0.0,
                surface_speed: r.drum,
            }),
            None => Ground::Terrain(self.terrain),
        }
    }

    /// Rates of the whole rig, the tire outputs and the sprung-mass acceleration.
    #[inline]
    pub fn rates(&self, s: &RigState, loads: &RigLoads) -> (RigState, TireOutput, f64) {
        self.rates_impl::<true>(s, loads, None)
    }

    #[inline(always)]
    fn rates_impl<const FULL: bool>(
        &self,
        s: &RigState,
        loads: &RigLoads,
        patch: Option<SoilPatch>,
    ) -> (RigState, TireOutput, f64) {
        let c = &self.config;
        let r = &s.rim;
        let rim = self.rim_state(r);
        let base = self.ground(r);
        let ground = WithPatch { base: &base, patch };
        let (db, out) = if FULL {
            self.model.rates(&s.belt, &rim, &ground, &loads.belt, &c.constraints)
        } else {
            self.model
                .stage_rates(&s.belt, &rim, &ground, &loads.belt, &c.constraints)
        };
        let accel = |dof: Dof, f: f64, prescribed: f64| match dof {
            Dof::Free(m) => f / m,
            Dof::Velocity(_) => prescribed,
            Dof::Fixed => 0.0,
        };
        let (f_susp_rim, a_s) = match c.suspension {
            Some(sp) => {
                // force of the spring/damper on the sprung mass beyond its static share
                let f = -sp.stiffness * r.susp - sp.damping * (r.vs - r.vz);
                (-(f + sp.sprung_mass * GRAVITY), f / sp.sprung_mass)
            }
            None => (0.0, 0.0),
        };
        let gz = match c.z {
            Dof::Free(_) => GRAVITY,
            _ => 0.0,
        };
        let d = RimDofs {
            x: r.vx,
            vx: accel(c.x, out.force[0] + loads.rim_force[0], loads.rim_accel[0]),
            y: r.vy,
            vy: accel(c.y, out.force[1] + loads.rim_force[1], loads.rim_accel[1]),
            z: r.vz,
            vz: accel(c.z, out.force[2] + loads.rim_force[2] + f_susp_rim, loads.rim_accel[2]) - gz,
            spin: match c.spin {
                Spin::Free(i) => (out.moment[1] + loads.rim_torque) / i,
                Spin::Prescribed => 0.0,
            },
            susp: r.vs - r.vz,
            vs: a_s,
            drum: match c.drum {
                Some(dr) => out.fx_contact * dr.radius * dr.radius / dr.inertia,
                None => 0.0,
            },
        };
        (RigState { belt: db, rim: d }, out, a_s)
    }

    /// Advance `dt` in sub-steps of at most `max_step`; loads are evaluated at each stage time.
    /// Returns the outputs and sprung acceleration at the end.
    pub fn step(
        &self,
        s: &mut RigState,
        t: f64,
        dt: f64,
        max_step: f64,
        loads: &impl Fn(f64, &RigState) -> RigLoads,
    ) -> (TireOutput, f64) {
        self.step_on(s, t, dt, max_step, loads, &mut NoSoil)
    }

    /// [`Rig::step`] on a deformable terrain (a [`crate::on_terrain::WheelOnTerrain`] whose C frame is
    /// the rig's): the soil patch is solved and committed at the start of each sub-step.
    pub fn step_on<P: PatchSource>(
        &self,
        s: &mut RigState,
        t: f64,
        dt: f64,
        max_step: f64,
        loads: &impl Fn(f64, &RigState) -> RigLoads,
        soil: &mut P,
    ) -> (TireOutput, f64) {
        let n = substeps(dt, max_step);
        let h = dt / n as f64;
        let mut patch = None;
        for i in 0..n {
            let t0 = t + i as f64 * h;
            let l0 = loads(t0, s);
            if let Spin::Prescribed = self.config.spin {
                s.rim.spin = l0.spin_target;
            }
            if self.config.constraints.contact {
                patch = soil.begin_step(self.model, &s.belt, &self.rim_state(&s.rim));
            }
            let (k1, o1, _) = self.rates_impl::<false>(s, &l0, patch);
            let mut next = rk4_with_k1(t0, s, h, &k1, |tt, x| {
                self.rates_impl::<false>(x, &loads(tt, x), patch).0
            });
            self.model.post_step(&mut next.belt, &o1, h);
            *s = next;
        }
        let l = loads(t + dt, s);
        if let Spin::Prescribed = self.config.spin {
            s.rim.spin = l.spin_target;
        }
        let (_, out, a) = self.rates_impl::<true>(s, &l, patch);
        (out, a)
    }

    /// Run from `t = 0` to `t_end` with output step `dt`, calling `record` at t = 0 and after each step.
    pub fn run(
        &self,
        s: &mut RigState,
        t_end: f64,
        dt: f64,
        max_step: f64,
        loads: impl Fn(f64, &RigState) -> RigLoads,
        record: impl FnMut(&RigSample),
    ) {
        let plan = RunPlan { t_end, dt, max_step };
        self.run_on(s, plan, loads, &mut NoSoil, record)
    }

    /// [`Rig::run`] on a deformable terrain ([`Rig::step_on`]).
    pub fn run_on<P: PatchSource>(
        &self,
        s: &mut RigState,
        plan: RunPlan,
        loads: impl Fn(f64, &RigState) -> RigLoads,
        soil: &mut P,
        mut record: impl FnMut(&RigSample),
    ) {
        let RunPlan { t_end, dt, max_step } = plan;
        let l0 = loads(0.0, s);
        if let Spin::Prescribed = self.config.spin {
            s.rim.spin = l0.spin_target;
        }
        let (_, out, a) = self.rates(s, &l0);
        record(&RigSample {
            t: 0.0,
            state: *s,
            tire: out,
            sprung_accel: a,
        });
        let n = (t_end / dt).round() as usize;
        for i in 0..n {
            let t = i as f64 * dt;
            let (out, a) = self.step_on(s, t, dt, max_step, &loads, soil);
            record(&RigSample {
                t: t + dt,
                state: *s,
                tire: out,
                sprung_accel: a,
            });
        }
    }

    /// Jacobian of the rig's rates at `s` (forward differences), row-major, with the state
    /// laid out as belt states then rim states.
    pub fn jacobian(&self, s: &RigState, loads: &RigLoads) -> (usize, Vec<f64>) {
        const NB: usize = BeltState::LEN;
        const NR: usize = RimDofs::LEN;
        let n = NB + NR;
        let pack = |s: &RigState| -> Vec<f64> {
            s.belt
                .to_array()
                .iter()
                .chain(s.rim.to_array().iter())
                .copied()
                .collect()
        };
        let unpack = |v: &[f64]| -> RigState {
            let mut b = [0.0; NB];
            b.copy_from_slice(&v[..NB]);
            let mut r = [0.0; NR];
            r.copy_from_slice(&v[NB..]);
            RigState {
                belt: BeltState::from_array(b),
                rim: RimDofs::from_array(r),
            }
        };
        let x0 = pack(s);
        let f0 = pack(&self.rates(s, loads).0);
        let mut jac = vec![0.0; n * n];
        for j in 0..n {
            let h = 1e-7 * x0[j].abs().max(1e-3);
            let mut xp = x0.clone();
            xp[j] += h;
            let fp = pack(&self.rates(&unpack(&xp), loads).0);
            for i in 0..n {
                jac[i * n + j] = (fp[i] - f0[i]) / h;
            }
        }
        (n, jac)
    }
}

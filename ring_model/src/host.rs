//! The interface a host drives: wheel-centre kinematics and the terrain under the wheel in the
//! global frame (z up), wheel-centre force and moment out in the global frame.
//!
//! Each step the host gives the rim's position, velocity, orientation (spin axis) and angular
//! velocity; the tire builds its C frame (x along the heading: the spin axis × global z, y left
//! and horizontal, z up), holds the rim's velocity over the step (zero-order hold, as in
//! co-simulation) and integrates the belt at its internal step. The terrain is the plane the host
//! reports (height under the wheel centre, unit normal, friction scale). This module does
//! kinematics only; the physics is [`crate::model`].
//!
//! # Example
//!
//! A tire rolling at 10 m/s on level road, its axle held at the height that carries the static
//! load F at rest, z = R0 − F/kbz − (F + mb g)/kvr, and spinning at the free-rolling rate
//! Ω = V/Re (Re the effective rolling radius): after 0.1 s it still carries the load.
//!
//! ```
//! use ring_model::host::{TerrainInput, Tire, WheelKinematics};
//! use ring_model::integrate::DEFAULT_INTERNAL_STEP;
//! use ring_model::params::GRAVITY;
//! use ring_model::{ModelOptions, ParamSet, TireModel};
//!
//! let load = 18_911.0; // N
//! let set = ParamSet::default_set();
//! let model = TireModel::new(&set.resolve("rigid_road", load)?, ModelOptions::default())?;
//! let p = model.tire;
//! let z = p.r0 - load / p.kbz - (load + p.mb * GRAVITY) / p.kvr;
//! let (v, spin) = (10.0, 10.0 / model.contact.rr);
//! let wheel = |t: f64| WheelKinematics::from_heading([v * t, 0.0, z], [v, 0.0, 0.0], 0.0, 0.0, spin, 0.0, 0.0);
//! let road = TerrainInput::level(0.0);
//!
//! let mut tire = Tire::new(model, DEFAULT_INTERNAL_STEP);
//! tire.initialize(&wheel(0.0), &road)?;
//! let dt = 1e-3; // s, the host's step
//! let mut out = None;
//! for i in 0..100 {
//!     out = Some(tire.step(&wheel(i as f64 * dt), &road, dt)?);
//! }
//! let fz = out.unwrap().force[2]; // global z, N
//! assert!((fz / load - 1.0).abs() < 0.01, "Fz = {fz} N");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! `examples/cleat.rs` rolls the same tire over a cleat.

use crate::deformable::{DeformableTerrain, SoilPatch};
use crate::equilibrium::Targets;
use crate::integrate::{DEFAULT_INTERNAL_STEP, Drive, rk4_with_k1, substeps};
use crate::model::{BeltLoads, BeltState, Constraints, RimState, TireModel, TireOutput};
use crate::on_terrain::{NoSoil, PatchSource, WheelOnTerrain};
use crate::terrain::{Plane, WithPatch};

/// Wheel-centre kinematics in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelKinematics {
    /// Wheel-centre position, m.
    pub position: [f64; 3],
    /// Wheel-centre velocity, m/s.
    pub velocity: [f64; 3],
    /// Unit spin axis (the wheel's y axis, pointing left for a wheel heading forward).
    pub spin_axis: [f64; 3],
    /// Angular velocity of the wheel body, rad/s.
    pub angular_velocity: [f64; 3],
}

impl WheelKinematics {
    /// From heading ψ (yaw of the wheel's x axis from global x), camber γ, spin Ω about the
    /// spin axis, camber rate and yaw rate.
    pub fn from_heading(
        position: [f64; 3],
        velocity: [f64; 3],
        heading: f64,
        camber: f64,
        spin: f64,
        camber_rate: f64,
        yaw_rate: f64,
    ) -> Self {
        let (sp, cp) = heading.sin_cos();
        let (sg, cg) = camber.sin_cos();
        let x = [cp, sp, 0.0];
        let y = [-sp, cp, 0.0];
        // spin axis: y rotated by γ about x
        let a = [y[0] * cg, y[1] * cg, sg];
        let w = [
            spin * a[0] + camber_rate * x[0],
            spin * a[1] + camber_rate * x[1],
            spin * a[2] + yaw_rate,
        ];
        Self {
            position,
            velocity,
            spin_axis: a,
            angular_velocity: w,
        }
    }

    /// From a unit quaternion `[w, x, y, z]` giving the wheel body's orientation (body y = spin axis).
    pub fn from_quaternion(position: [f64; 3], velocity: [f64; 3], q: [f64; 4], angular_velocity: [f64; 3]) -> Self {
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
            .sqrt()
            .max(1e-300);
        let (w, x, y, z) = (q[0] / n, q[1] / n, q[2] / n, q[3] / n);
        // second column of the rotation matrix
        let a = [
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
        ];
        Self {
            position,
            velocity,
            spin_axis: a,
            angular_velocity,
        }
    }

    /// All components finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .chain(&self.spin_axis)
            .chain(&self.angular_velocity)
            .all(|v| v.is_finite())
    }
}

/// The terrain under the wheel, as the host reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainInput {
    /// Terrain height under the wheel centre, m.
    pub height: f64,
    /// Unit normal, global frame.
    pub normal: [f64; 3],
    /// Friction scale (1: the set's μ).
    pub mu_scale: f64,
}

impl TerrainInput {
    /// Level ground at `height`.
    pub const fn level(height: f64) -> Self {
        Self {
            height,
            normal: [0.0, 0.0, 1.0],
            mu_scale: 1.0,
        }
    }

    /// All components finite.
    pub fn is_finite(&self) -> bool {
        self.height.is_finite() && self.normal.iter().all(|v| v.is_finite()) && self.mu_scale.is_finite()
    }
}

/// The C frame of a wheel: x along the heading, y horizontal left, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelFrame {
    /// Heading ψ, rad.
    pub heading: f64,
    /// x axis (global).
    pub x: [f64; 3],
    /// y axis (global).
    pub y: [f64; 3],
}

impl WheelFrame {
    /// The frame of a spin axis; a vertical spin axis (wheel lying flat) keeps `fallback_heading`.
    pub fn of(spin_axis: [f64; 3], fallback_heading: f64) -> Self {
        let a = spin_axis;
        // x = a × z
        let (xr0, xr1) = (a[1], -a[0]);
        let len = (xr0 * xr0 + xr1 * xr1).sqrt();
        let heading = if len > 1e-9 { xr1.atan2(xr0) } else { fallback_heading };
        let (s, c) = heading.sin_cos();
        Self {
            heading,
            x: [c, s, 0.0],
            y: [-s, c, 0.0],
        }
    }

    /// Global vector in C components.
    #[inline]
    pub fn to_local(&self, v: [f64; 3]) -> [f64; 3] {
        [
            v[0] * self.x[0] + v[1] * self.x[1],
            v[0] * self.y[0] + v[1] * self.y[1],
            v[2],
        ]
    }

    /// C components to a global vector.
    #[inline]
    pub fn to_global(&self, v: [f64; 3]) -> [f64; 3] {
        [
            v[0] * self.x[0] + v[1] * self.y[0],
            v[0] * self.x[1] + v[1] * self.y[1],
            v[2],
        ]
    }

    /// The rim state in this frame (positions relative to the wheel centre, except height).
    pub fn rim_state(&self, k: &WheelKinematics) -> RimState {
        let v = self.to_local(k.velocity);
        let a = k.spin_axis;
        let a_y = a[0] * self.y[0] + a[1] * self.y[1];
        let w = k.angular_velocity;
        RimState {
            x: 0.0,
            y: 0.0,
            z: k.position[2],
            vx: v[0],
            vy: v[1],
            vz: v[2],
            spin: w[0] * a[0] + w[1] * a[1] + w[2] * a[2],
            camber: a[2].atan2(a_y),
            camber_rate: w[0] * self.x[0] + w[1] * self.x[1],
        }
    }
}

/// Outputs in the global frame, with the model's own outputs (C frame) alongside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostOutput {
    /// Force of the tire on the wheel at its centre, global, N.
    pub force: [f64; 3],
    /// Moment of the tire on the wheel, global, N m.
    pub moment: [f64; 3],
    /// Heading used, rad.
    pub heading: f64,
    /// Camber used, rad.
    pub camber: f64,
    /// Model outputs (C frame) and diagnostics.
    pub tire: TireOutput,
}

/// A step could not be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// An input is NaN or infinite.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// The step size is not a positive finite number.
    #[error("step size {0} s must be a positive finite number")]
    BadStep(f64),
    /// The state or the wheel loads became non-finite (the inputs drove the model outside its
    /// range).
    #[error("the tire state or its loads became non-finite at the end of the step")]
    Diverged,
}

/// Everything needed to restore a tire exactly (FMU get/set state), with the model(s) it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    /// Belt and contact state.
    pub belt: BeltState,
    /// Heading of the C frame the belt state is expressed in, rad.
    pub heading: f64,
    /// Progress of a surface transition, 0 … 1 (1: none under way).
    pub blend: f64,
}

impl Snapshot {
    /// Number of f64 values in [`Snapshot::to_array`].
    pub const LEN: usize = BeltState::LEN + 2;

    /// Flat values (for serialization).
    pub fn to_array(&self) -> [f64; Self::LEN] {
        let mut a = [0.0; Self::LEN];
        a[..BeltState::LEN].copy_from_slice(&self.belt.to_array());
        a[BeltState::LEN] = self.heading;
        a[BeltState::LEN + 1] = self.blend;
        a
    }

    /// From flat values.
    pub fn from_array(a: [f64; Self::LEN]) -> Self {
        let mut b = [0.0; BeltState::LEN];
        b.copy_from_slice(&a[..BeltState::LEN]);
        Self {
            belt: BeltState::from_array(b),
            heading: a[BeltState::LEN],
            blend: a[BeltState::LEN + 1],
        }
    }
}

/// A tire a host steps: model, state and internal step.
///
/// **Surface transitions.** [`Tire::switch_model`] (the tire rolls from one surface onto another)
/// does not swap the contact at once: over one contact length of travel, 2 max(a_from, a_to), the
/// patch lies partly on each surface, and the contact's rates and forces are those of the two
/// models weighted (1 − w, w) with w growing with the distance rolled. Switching instantly would
/// drop the whole load onto the soil spring in one step and make the wheel load ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tire {
    /// The model (the surface being rolled onto, during a transition).
    pub model: TireModel,
    /// Internal integration step, s.
    pub internal_step: f64,
    state: Snapshot,
    from: Option<TireModel>,
    soil_patch: SoilPatch,
}

impl Tire {
    /// A tire with the belt at rest on its rim; call [`Tire::initialize`] before stepping.
    pub fn new(model: TireModel, internal_step: f64) -> Self {
        let step = if internal_step.is_finite() && internal_step > 0.0 {
            internal_step
        } else {
            DEFAULT_INTERNAL_STEP
        };
        Self {
            model,
            internal_step: step,
            state: Snapshot {
                belt: BeltState::default(),
                heading: 0.0,
                blend: 1.0,
            },
            from: None,
            soil_patch: SoilPatch::default(),
        }
    }

    /// State for save/restore.
    pub fn snapshot(&self) -> Snapshot {
        self.state
    }

    /// Restore a saved state; a transition it was in is completed (use
    /// [`Tire::restore_transition`] to restore one exactly).
    pub fn restore(&mut self, s: Snapshot) {
        self.state = Snapshot { blend: 1.0, ..s };
        self.from = None;
    }

    /// Restore a saved state taken during a transition from the surface model `from`.
    pub fn restore_transition(&mut self, s: Snapshot, from: TireModel) {
        self.state = s;
        self.from = if s.blend < 1.0 { Some(from) } else { None };
    }

    /// The model being rolled off, while a transition is under way.
    pub fn transition_from(&self) -> Option<&TireModel> {
        self.from.as_ref()
    }

    /// Start rolling onto the surface of `to` (see the type's documentation). A transition under
    /// way is completed first.
    pub fn switch_model(&mut self, to: TireModel) {
        if to == self.model {
            return;
        }
        self.from = Some(self.model);
        self.model = to;
        self.state.blend = 0.0;
    }

    fn transition_length(&self) -> f64 {
        let a = self.from.map_or(0.0, |f| f.contact.a).max(self.model.contact.a);
        2.0 * a.max(1e-3)
    }

    fn terrain(frame: &WheelFrame, t: &TerrainInput) -> Plane {
        let n = frame.to_local(t.normal);
        Plane::from_normal(0.0, 0.0, t.height, n, t.mu_scale)
    }

    fn check(k: &WheelKinematics, t: &TerrainInput) -> Result<(), StepError> {
        if !k.is_finite() {
            return Err(StepError::NonFinite("wheel kinematics"));
        }
        if !t.is_finite() {
            return Err(StepError::NonFinite("terrain"));
        }
        Ok(())
    }

    /// Put the belt in its steady state for the given kinematics (static deflection under the
    /// current rim position, steady slip for the current velocities); if no steady state exists
    /// (e.g. a spinning wheel at standstill), the belt starts undeflected at the rim's motion.
    pub fn initialize(&mut self, k: &WheelKinematics, t: &TerrainInput) -> Result<HostOutput, StepError> {
        Self::check(k, t)?;
        let frame = WheelFrame::of(k.spin_axis, self.state.heading);
        let rim = frame.rim_state(k);
        let terrain = Self::terrain(&frame, t);
        let belt = match self.model.equilibrium(&rim, &terrain, Targets::default()) {
            Ok((b, _)) => b,
            Err(_) => BeltState {
                vx: rim.vx,
                vy: rim.vy,
                vz: rim.vz,
                spin: rim.spin,
                tilt_rate: rim.camber_rate,
                ..BeltState::default()
            },
        };
        self.state = Snapshot {
            belt,
            heading: frame.heading,
            blend: 1.0,
        };
        self.from = None;
        let out = self.model.output(&belt, &rim, &terrain);
        Ok(Self::global(&frame, &rim, out))
    }

    /// Advance by `dt` with the rim moving as `k` says (held over the step).
    pub fn step(&mut self, k: &WheelKinematics, t: &TerrainInput, dt: f64) -> Result<HostOutput, StepError> {
        self.step_with(k, t, dt, |_| NoSoil)
    }

    /// [`Tire::step`] on a deformable terrain (global frame; the model built with
    /// [`TireModel::for_terrain`]): each internal step presses the terrain's cells under the
    /// patch and keeps their plastic sinkage. `t` is then only what the wheel meets where the
    /// model is not on the terrain (a transition from a rigid surface).
    pub fn step_on(
        &mut self,
        k: &WheelKinematics,
        t: &TerrainInput,
        dt: f64,
        terrain: &mut DeformableTerrain,
    ) -> Result<HostOutput, StepError> {
        let origin = [k.position[0], k.position[1]];
        self.step_with(k, t, dt, |frame| WheelOnTerrain::new(terrain, origin, frame.heading))
    }

    /// The soil patch of the last internal step on a deformable terrain (sinkage, rut depth,
    /// contact length, pressures), or the default when the last step was not on one.
    pub fn soil_patch(&self) -> SoilPatch {
        self.soil_patch
    }

    fn step_with<P: PatchSource>(
        &mut self,
        k: &WheelKinematics,
        t: &TerrainInput,
        dt: f64,
        soil: impl FnOnce(&WheelFrame) -> P,
    ) -> Result<HostOutput, StepError> {
        Self::check(k, t)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StepError::BadStep(dt));
        }
        let frame = WheelFrame::of(k.spin_axis, self.state.heading);
        let mut belt = self.state.belt;
        // the belt's absolute velocity is kept when the frame yaws
        let dpsi = frame.heading - self.state.heading;
        if dpsi != 0.0 {
            let (s, c) = dpsi.sin_cos();
            let (vx, vy) = (belt.vx, belt.vy);
            belt.vx = c * vx + s * vy;
            belt.vy = -s * vx + c * vy;
        }
        let rim = frame.rim_state(k);
        let terrain = Self::terrain(&frame, t);
        let mut soil = soil(&frame);
        let (out, blend) = match self.from {
            Some(from) if self.state.blend < 1.0 => {
                // w grows with the distance rolled over one transition length
                let rate = rim.vx.abs() / self.transition_length();
                let blend = Blend {
                    from: &from,
                    w0: self.state.blend,
                    rate,
                    rim: &rim,
                    plane: &terrain,
                };
                let out = advance_blended(&blend, &self.model, &mut belt, &mut soil, dt, self.internal_step);
                (out, (self.state.blend + rate * dt).min(1.0))
            }
            _ => (
                self.model.advance_on(
                    &mut belt,
                    &Drive {
                        rim: &rim,
                        terrain: &terrain,
                        ext: &BeltLoads::default(),
                        cons: &Constraints::FREE,
                    },
                    &mut soil,
                    dt,
                    self.internal_step,
                ),
                1.0,
            ),
        };
        let global = Self::global(&frame, &rim.advanced(dt), out);
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(&belt.to_array()) && finite(&global.force) && finite(&global.moment)) {
            return Err(StepError::Diverged);
        }
        self.soil_patch = soil.last_patch().unwrap_or_default();
        self.state = Snapshot {
            belt,
            heading: frame.heading,
            blend,
        };
        if blend >= 1.0 {
            self.from = None;
        }
        Ok(global)
    }

    fn global(frame: &WheelFrame, rim: &RimState, out: TireOutput) -> HostOutput {
        HostOutput {
            force: frame.to_global(out.force),
            moment: frame.to_global(out.moment),
            heading: frame.heading,
            camber: rim.camber,
            tire: out,
        }
    }
}

/// The surface a transition leaves and how far it has gone: the weight of the new surface is
/// `w = min(1, w0 + rate·t)` at time t into the step.
struct Blend<'a> {
    /// The model on the surface being left.
    from: &'a TireModel,
    /// Weight of the new surface at the start of the step.
    w0: f64,
    /// Growth of the weight, 1/s.
    rate: f64,
    /// The rim at the start of the step (it moves at constant velocity).
    rim: &'a RimState,
    /// The surface plane the host reports.
    plane: &'a Plane,
}

/// [`TireModel::advance`] with the contact on two surfaces at once: rates and outputs are
/// `(1 − w)` those of `blend.from` plus `w` those of `to`, `w = min(1, w0 + rate·t)`.
/// On a deformable terrain the patch of each sub-step is the one of whichever model runs on it.
fn advance_blended<P: PatchSource>(
    blend: &Blend<'_>,
    to: &TireModel,
    s: &mut BeltState,
    soil: &mut P,
    dt: f64,
    max_step: f64,
) -> TireOutput {
    let Blend {
        from,
        w0,
        rate,
        rim,
        plane,
    } = *blend;
    let mut ground = WithPatch {
        base: plane,
        patch: None,
    };
    let (ext, cons) = (BeltLoads::default(), Constraints::FREE);
    let w = |t: f64| (w0 + rate * t).min(1.0);
    let n = substeps(dt, max_step);
    let h = dt / n as f64;
    for i in 0..n {
        let t0 = i as f64 * h;
        let r0 = rim.advanced(t0);
        ground.patch = soil.begin_step(to, s, &r0).or_else(|| soil.begin_step(from, s, &r0));
        let terrain = &ground;
        let f = |t: f64, x: &BeltState| {
            let r = rim.advanced(t);
            from.stage_rates(x, &r, terrain, &ext, &cons)
                .0
                .lerp(&to.stage_rates(x, &r, terrain, &ext, &cons).0, w(t))
        };
        let (ka, _) = from.stage_rates(s, &r0, terrain, &ext, &cons);
        let (kb, ob) = to.stage_rates(s, &r0, terrain, &ext, &cons);
        let k1 = ka.lerp(&kb, w(t0));
        let mut next = rk4_with_k1(t0, s, h, &k1, f);
        to.post_step(&mut next, &ob, h);
        *s = next;
    }
    let r = rim.advanced(dt);
    from.output(s, &r, &ground).lerp(&to.output(s, &r, &ground), w(dt))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_round_trip_and_angles() {
        let k = WheelKinematics::from_heading([1.0, 2.0, 0.5], [3.0, 4.0, 0.1], 0.3, 0.05, 12.0, 0.2, 0.1);
        let f = WheelFrame::of(k.spin_axis, 0.0);
        assert!((f.heading - 0.3).abs() < 1e-14);
        let r = f.rim_state(&k);
        assert!((r.camber - 0.05).abs() < 1e-14);
        // the yaw rate has a component r sin γ along a cambered spin axis
        assert!((r.spin - (12.0 + 0.1 * 0.05f64.sin())).abs() < 1e-12);
        assert!((r.camber_rate - 0.2).abs() < 1e-12);
        let v = f.to_global(f.to_local(k.velocity));
        for (vi, ki) in v.iter().zip(&k.velocity) {
            assert!((vi - ki).abs() < 1e-14);
        }
    }

    #[test]
    fn quaternion_of_a_yawed_wheel() {
        // yaw by 90°: the spin axis (body y) points to global −x; the heading is +y
        let h = std::f64::consts::FRAC_PI_4;
        let q = [h.cos(), 0.0, 0.0, h.sin()];
        let k = WheelKinematics::from_quaternion([0.0; 3], [0.0; 3], q, [0.0; 3]);
        assert!((k.spin_axis[0] + 1.0).abs() < 1e-14 && k.spin_axis[1].abs() < 1e-14);
        let f = WheelFrame::of(k.spin_axis, 0.0);
        assert!((f.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-14);
    }
}

//! Fixed-step integration.
//!
//! The stiffest parts of the model are the belt on the residual spring (kvr/m_b: ≈ 480 rad/s)
//! and the sidewall twist with a free rim (≈ 400 rad/s); the contact relaxation rates |V|/σ stay
//! below ≈ 200 s⁻¹ at 30 m/s. Classical RK4 with sub-steps of at most [`DEFAULT_INTERNAL_STEP`]
//! keeps ωh ≤ 0.25, where its amplitude and phase errors per cycle are below 1e-5, at four
//! derivative evaluations per sub-step and no heap allocation. The non-smooth events (contact
//! loss, friction limit) lower the local order but not the stability. Everything is evaluated in
//! a fixed order, so runs are bit-for-bit deterministic.

use crate::model::{BeltLoads, BeltState, Constraints, RimState, TireModel, TireOutput};
use crate::on_terrain::{NoSoil, PatchSource};
use crate::terrain::{Terrain, WithPatch};

/// Default internal step, s.
pub const DEFAULT_INTERNAL_STEP: f64 = 5e-4;

/// A state that RK4 can combine.
pub trait OdeState: Copy {
    /// `self + h d`.
    fn axpy(&self, h: f64, d: &Self) -> Self;
}

impl OdeState for BeltState {
    #[inline]
    fn axpy(&self, h: f64, d: &Self) -> Self {
        BeltState::axpy(self, h, d)
    }
}

/// Number of equal sub-steps of at most `max_step` that cover `dt`.
#[inline]
pub fn substeps(dt: f64, max_step: f64) -> usize {
    // a relative excess of 1e-6 over max_step is rounding noise in dt, not a reason for another step
    let n = (dt / max_step - 1e-6).ceil();
    if n.is_finite() && n >= 1.0 { n as usize } else { 1 }
}

/// One classical Runge–Kutta step of `h` from `(t, s)`; `f(t, s)` gives the rate.
#[inline]
pub fn rk4<S: OdeState>(t: f64, s: &S, h: f64, mut f: impl FnMut(f64, &S) -> S) -> S {
    let k1 = f(t, s);
    rk4_with_k1(t, s, h, &k1, f)
}

/// RK4 when the first stage `k1 = f(t, s)` is already known.
#[inline]
pub fn rk4_with_k1<S: OdeState>(t: f64, s: &S, h: f64, k1: &S, mut f: impl FnMut(f64, &S) -> S) -> S {
    let half = 0.5 * h;
    let k2 = f(t + half, &s.axpy(half, k1));
    let k3 = f(t + half, &s.axpy(half, &k2));
    let k4 = f(t + h, &s.axpy(h, &k3));
    s.axpy(h / 6.0, k1)
        .axpy(h / 3.0, &k2)
        .axpy(h / 3.0, &k3)
        .axpy(h / 6.0, &k4)
}

/// What acts on the belt over one step of [`TireModel::advance`]: the rim's motion (held from
/// its state at the step's start), the surface, the external belt loads and the constraints.
pub struct Drive<'a, T: Terrain + ?Sized> {
    /// Rim state at the start of the step; it moves at constant velocity over the step.
    pub rim: &'a RimState,
    /// The surface.
    pub terrain: &'a T,
    /// External loads on the belt.
    pub ext: &'a BeltLoads,
    /// Constrained belt degrees of freedom.
    pub cons: &'a Constraints,
}

impl TireModel {
    /// Advance the belt over `dt` with the rim moving at constant velocity from `drive.rim`
    /// (a host's zero-order hold), in sub-steps of at most `max_step`; returns the outputs at the
    /// end of the step. Allocation-free.
    pub fn advance<T: Terrain + ?Sized>(
        &self,
        s: &mut BeltState,
        drive: &Drive<'_, T>,
        dt: f64,
        max_step: f64,
    ) -> TireOutput {
        self.advance_on(s, drive, &mut NoSoil, dt, max_step)
    }

    /// [`TireModel::advance`] with a source of soil patches (a deformable terrain,
    /// [`crate::on_terrain::WheelOnTerrain`]): at the start of each sub-step the patch under the
    /// belt is solved, its plastic sinkage committed, and the sub-step integrated on it.
    pub fn advance_on<T: Terrain + ?Sized, P: PatchSource>(
        &self,
        s: &mut BeltState,
        drive: &Drive<'_, T>,
        soil: &mut P,
        dt: f64,
        max_step: f64,
    ) -> TireOutput {
        let Drive {
            rim,
            terrain,
            ext,
            cons,
        } = *drive;
        let n = substeps(dt, max_step);
        let h = dt / n as f64;
        let mut ground = WithPatch {
            base: terrain,
            patch: None,
        };
        for i in 0..n {
            let t0 = i as f64 * h;
            let rim0 = rim.advanced(t0);
            if cons.contact {
                ground.patch = soil.begin_step(self, s, &rim0);
            }
            let (k1, o1) = self.stage_rates(s, &rim0, &ground, ext, cons);
            let mut next = rk4_with_k1(t0, s, h, &k1, |t, x| {
                self.stage_rates(x, &rim.advanced(t), &ground, ext, cons).0
            });
            self.post_step(&mut next, &o1, h);
            *s = next;
        }
        self.rates(s, &rim.advanced(dt), &ground, ext, cons).1
    }

    /// Outputs for the current state (no time advance).
    pub fn output<T: Terrain + ?Sized>(&self, s: &BeltState, rim: &RimState, terrain: &T) -> TireOutput {
        self.rates(s, rim, terrain, &BeltLoads::default(), &Constraints::FREE).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy)]
    struct Osc {
        x: f64,
        v: f64,
    }
    impl OdeState for Osc {
        fn axpy(&self, h: f64, d: &Self) -> Self {
            Osc {
                x: self.x + h * d.x,
                v: self.v + h * d.v,
            }
        }
    }

    #[test]
    fn rk4_is_fourth_order_on_an_oscillator() {
        // x'' = −ω² x from x = 1: exact x(T) = cos ωT
        let w = 400.0;
        let err = |h: f64| {
            let n = (0.05 / h).round() as usize;
            let mut s = Osc { x: 1.0, v: 0.0 };
            for i in 0..n {
                s = rk4(i as f64 * h, &s, h, |_, s| Osc {
                    x: s.v,
                    v: -w * w * s.x,
                });
            }
            (s.x - (w * 0.05f64).cos()).abs()
        };
        let (e1, e2) = (err(5e-4), err(2.5e-4));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.3, "observed order {order}");
    }

    #[test]
    fn substeps_cover_the_step() {
        assert_eq!(substeps(1e-3, 5e-4), 2);
        assert_eq!(substeps(1e-3, 1e-3), 1);
        assert_eq!(substeps(1e-5, 5e-4), 1);
        assert_eq!(substeps(1.0000000001e-3, 5e-4), 2);
        assert_eq!(substeps(1.01e-3, 5e-4), 3);
    }
}

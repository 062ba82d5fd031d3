//! Analytic rigid surfaces, movable, and the penalty node-to-surface contact of a slave node
//! against them (the law in the [contact module](super)).
//!
//! - plane through `p(t) = p₀ + v t` with unit normal `n`: `g = (x − p(t)) · n`, `∂²g = 0`;
//! - cylinder (a drum) with axis `a` through `c(t) = c₀ + v t`, radius `R`: with
//!   `d = x − c(t)`, `d⊥ = d − a (a · d)`, `ρ = |d⊥|`, `e = d⊥/ρ`, outside `g = ρ − R`, `n = e`,
//!   `∂²g = (I − a⊗a − e⊗e)/ρ`; inside the signs of `g`, `n` and `∂²g` turn;
//! - the motion over `[t₀, t₁]` of the surface material point at `x₀` (friction's slip):
//!   `v (t₁ − t₀)` for the plane, `v (t₁ − t₀) + (R_a(ω (t₁ − t₀)) − I)(x₀ − c(t₀))` for the
//!   cylinder spinning at `ω` about its axis.

use super::{ContactLaw, Gap, NodeContact, SlaveState, node_law};
use nalgebra::{Matrix3, Vector3};

/// An analytic rigid surface.
#[derive(Clone, Debug, PartialEq)]
pub enum RigidSurface {
    /// Plane through `point + velocity·t` with unit `normal` pointing to the allowed side.
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
        velocity: [f64; 3],
    },
    /// Cylinder (a drum): axis through `center + velocity·t` along unit `axis`, radius
    /// `radius`; `outside = true` keeps nodes outside (a drum under a tire), `false` inside.
    /// `omega` is the spin about `axis` [rad/s] that moves the surface material (friction).
    Cylinder {
        center: [f64; 3],
        axis: [f64; 3],
        radius: f64,
        velocity: [f64; 3],
        omega: f64,
        outside: bool,
    },
}

impl RigidSurface {
    /// Gap `g`, unit normal `n` (pointing to the allowed side) and Hessian `∂²g/∂x²` at `x`, time `t`.
    pub fn gap(&self, x: &Vector3<f64>, t: f64) -> (f64, Vector3<f64>, Matrix3<f64>) {
        match self {
            RigidSurface::Plane {
                point,
                normal,
                velocity,
            } => {
                let n = Vector3::from(*normal).normalize();
                let p = Vector3::from(*point) + Vector3::from(*velocity) * t;
                ((x - p).dot(&n), n, Matrix3::zeros())
            }
            RigidSurface::Cylinder {
                center,
                axis,
                radius,
                velocity,
                outside,
                ..
            } => {
                let a = Vector3::from(*axis).normalize();
                let c = Vector3::from(*center) + Vector3::from(*velocity) * t;
                let d = x - c;
                let dp = d - a * a.dot(&d);
                let rho = dp.norm().max(1e-300);
                let e = dp / rho;
                let h = (Matrix3::identity() - a * a.transpose() - e * e.transpose()) / rho;
                if *outside {
                    (rho - radius, e, h)
                } else {
                    (radius - rho, -e, -h)
                }
            }
        }
    }

    /// Displacement over `[t0, t1]` of the surface material point located at `x0` at `t0`.
    pub fn material_motion(&self, x0: &Vector3<f64>, t0: f64, t1: f64) -> Vector3<f64> {
        match self {
            RigidSurface::Plane { velocity, .. } => Vector3::from(*velocity) * (t1 - t0),
            RigidSurface::Cylinder {
                center,
                axis,
                velocity,
                omega,
                ..
            } => {
                let a = Vector3::from(*axis).normalize();
                let c0 = Vector3::from(*center) + Vector3::from(*velocity) * t0;
                let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(a), omega * (t1 - t0));
                Vector3::from(*velocity) * (t1 - t0) + (rot * (x0 - c0) - (x0 - c0))
            }
        }
    }
}

/// Where a slave node is: `x` its current position at time `t`, `x_old` its position at the
/// last converged time `t_old`.
#[derive(Clone, Copy, Debug)]
pub struct NodeMotion<'a> {
    pub x: &'a Vector3<f64>,
    pub x_old: &'a Vector3<f64>,
    pub t: f64,
    pub t_old: f64,
}

/// Evaluates a slave node of area `area` moving by `motion` against a rigid surface.
pub fn node_rigid(
    surf: &RigidSurface,
    law: &ContactLaw,
    area: f64,
    motion: NodeMotion,
    st: &mut SlaveState,
) -> Option<NodeContact> {
    let NodeMotion { x, x_old, t, t_old } = motion;
    let (g, n, h) = surf.gap(x, t);
    let tn = Vector3::from(st.traction);
    node_law(
        law,
        area,
        Gap { g, n: &n, h: &h },
        st,
        |p| p * ((x - x_old) - surf.material_motion(x_old, t_old, t)),
        &tn,
    )
    .map(|(nc, _)| nc)
}

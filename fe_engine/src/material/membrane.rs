//! Layered orthotropic membrane (rubber parent sheet plus fibre layers), plane stress,
//! Saint Venant–Kirchhoff in the membrane Green–Lagrange strain `E_αβ = ½ (C_αβ − δ_αβ)` (2×2):
//!
//! - resultant (force per unit reference length) `N = D E`,
//!   `D = t Q_parent + Σ_k t_k T(θ_k)ᵀ Q_k T(θ_k)` (Voigt `[11, 22, 12]`, engineering shear);
//! - parent sheet `Q_parent = E/(1 − ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1 − ν)/2]]`;
//! - fibre layer `Q_k = [[E1, 0, 0], [0, E2, 0], [0, 0, G12]]` in its own axes (no layer
//!   Poisson coupling), at the fibre angle θ from the reference direction, with the strain
//!   rotation `T(θ) = [[c², s², cs], [s², c², −cs], [−2cs, 2cs, c² − s²]]`, `c = cos θ`, `s = sin θ`.

use super::{check_nonneg, check_poisson, check_positive};
use crate::error::{FeError, Result};

/// One fibre (rebar) layer of a layered membrane, orthotropic in its own axes.
#[derive(Clone, Debug, PartialEq)]
pub struct MembraneLayer {
    /// Fibre angle θ from the element's reference direction (rad).
    pub angle: f64,
    /// Modulus along the fibre E1 (Pa).
    pub e1: f64,
    /// Modulus across the fibre E2 (Pa).
    pub e2: f64,
    /// In-plane shear modulus G12 (Pa).
    pub g12: f64,
    /// Layer thickness (m) (the thesis's layers span the membrane thickness).
    pub thickness: f64,
}

/// Layered orthotropic membrane (rubber parent sheet plus fibre layers), plane stress,
/// Saint Venant–Kirchhoff in the membrane Green–Lagrange strain `E_αβ` (2×2).
/// Stress resultant (force per unit reference length):
/// `N = t Q_parent E + Σ_k t_k T(θ_k)ᵀ Q_k T(θ_k) E`,
/// `Q_parent = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]]`,
/// `Q_k = [[E1, 0, 0], [0, E2, 0], [0, 0, G12]]` in the fibre axes (no layer Poisson coupling),
/// rotated by the fibre angle θ_k measured from the reference direction (Voigt `[11, 22, 12]`,
/// engineering shear strain).
#[derive(Clone, Debug, PartialEq)]
pub struct LayeredMembrane {
    /// Parent sheet Young's modulus (Pa).
    pub parent_young: f64,
    /// Parent sheet Poisson ratio.
    pub parent_poisson: f64,
    /// Membrane thickness t (m).
    pub thickness: f64,
    /// Mass density [kg/m³] (mass per area = ρ t).
    pub density: f64,
    pub layers: Vec<MembraneLayer>,
}

impl LayeredMembrane {
    /// Parameter check; `name` is used in the error.
    pub fn validate(&self, name: &str) -> Result<()> {
        check_nonneg(name, "parent_young", self.parent_young)?;
        check_poisson(name, self.parent_poisson)?;
        check_positive(name, "thickness", self.thickness)?;
        check_nonneg(name, "density", self.density)?;
        for (k, l) in self.layers.iter().enumerate() {
            check_nonneg(name, &format!("layers[{k}].e1"), l.e1)?;
            check_nonneg(name, &format!("layers[{k}].e2"), l.e2)?;
            check_nonneg(name, &format!("layers[{k}].g12"), l.g12)?;
            check_nonneg(name, &format!("layers[{k}].thickness"), l.thickness)?;
        }
        let d = self.resultant_tangent();
        if !(d[(0, 0)] > 0.0 && d[(1, 1)] > 0.0 && d[(2, 2)] > 0.0) {
            return Err(FeError::InvalidMaterial {
                material: name.into(),
                key: "membrane stiffness".into(),
                value: d[(0, 0)].min(d[(1, 1)]).min(d[(2, 2)]),
                reason: "the layered membrane has no stiffness in some direction".into(),
            });
        }
        Ok(())
    }

    /// Resultant tangent `D` (3×3, Voigt `[11, 22, 12]`, engineering shear): `N = D E`.
    pub fn resultant_tangent(&self) -> nalgebra::Matrix3<f64> {
        let (e, nu, t) = (self.parent_young, self.parent_poisson, self.thickness);
        let f = e / (1.0 - nu * nu) * t;
        let mut d = nalgebra::Matrix3::new(f, f * nu, 0.0, f * nu, f, 0.0, 0.0, 0.0, f * (1.0 - nu) / 2.0);
        for l in &self.layers {
            let (c, s) = (l.angle.cos(), l.angle.sin());
            // strain transformation to fibre axes: e' = T e (engineering shear)
            let tm = nalgebra::Matrix3::new(
                c * c,
                s * s,
                c * s,
                s * s,
                c * c,
                -c * s,
                -2.0 * c * s,
                2.0 * c * s,
                c * c - s * s,
            );
            let q = nalgebra::Matrix3::new(l.e1, 0.0, 0.0, 0.0, l.e2, 0.0, 0.0, 0.0, l.g12);
            d += tm.transpose() * q * tm * l.thickness;
        }
        d
    }

    /// Membrane stress resultant `N` (2×2 PK2 per unit reference length) for the
    /// membrane right Cauchy–Green tensor `C` (2×2).
    pub fn resultant(&self, c: &nalgebra::Matrix2<f64>) -> (nalgebra::Matrix2<f64>, nalgebra::Matrix3<f64>) {
        let d = self.resultant_tangent();
        let e = [0.5 * (c[(0, 0)] - 1.0), 0.5 * (c[(1, 1)] - 1.0), c[(0, 1)]];
        let n = d * nalgebra::Vector3::new(e[0], e[1], e[2]);
        (nalgebra::Matrix2::new(n[0], n[2], n[2], n[1]), d)
    }
}

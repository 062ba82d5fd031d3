//! The soil's laws, per cell: Bekker–Wong pressure–sinkage with Wong's unloading and reloading,
//! and the Mohr–Coulomb / Janosi–Hanamoto shear strength.

use crate::params::{BekkerParams, TerrainParams};

/// A soil of the deformable terrain: Bekker's pressure–sinkage constants, the Mohr–Coulomb
/// strength and the [`TerrainParams`] (shear deformation modulus, unloading stiffness), SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilLaw {
    /// Bekker's n, kc, kφ.
    pub bekker: BekkerParams,
    /// Cohesion c, Pa.
    pub cohesion: f64,
    /// Internal friction angle φ, rad.
    pub friction_angle: f64,
    /// Janosi–Hanamoto K and Wong's k0, Au.
    pub terrain: TerrainParams,
}

/// The state one cell of soil remembers: how deep it has been pressed and how hard.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cell {
    /// Height of the undisturbed surface, m.
    pub h0: f64,
    /// Deepest sinkage reached on the virgin (Bekker) curve, below `h0`, m.
    pub z_max: f64,
    /// Pressure at `z_max`, Pa.
    pub p_max: f64,
}

impl SoilLaw {
    /// Bekker's modulus for a contact of width `b`: `k = kc/b + kφ`, N/m^(n+2).
    #[inline]
    pub fn modulus(&self, b: f64) -> f64 {
        self.bekker.kc / b + self.bekker.kphi
    }

    /// Wong's unloading–reloading stiffness per unit area `k_u = k0 + Au z_u` for unloading
    /// from sinkage `z_u`, N/m³.
    #[inline]
    pub fn unloading_stiffness(&self, z_u: f64) -> f64 {
        self.terrain.k0 + self.terrain.au * z_u
    }

    /// Pressure `p` (Pa) and its slope dp/dz (N/m³) on a cell whose surface is pressed to sinkage
    /// `z` below its undisturbed height, for a contact of Bekker modulus `k` (see [`SoilLaw::modulus`]):
    ///
    /// - beyond the cell's deepest sinkage, the virgin curve `p = k zⁿ` (Bekker; Wong, *Theory of
    ///   Ground Vehicles*, 4th ed., 2008, Eq. 2.44);
    /// - above it, the unloading–reloading line `p = p_max − k_u (z_max − z)`, `k_u = k0 + Au z_max`
    ///   (Wong 2008, §2.4.3, Eq. 2.53), down to zero pressure at the rebounded surface
    ///   `z_max − p_max/k_u`; reloading follows the same line back to the virgin curve. The
    ///   line never lies above the virgin curve: where Wong's k_u is softer than the curve's
    ///   secant `p_max/z_max` (k0 = 0 and a small sinkage on a soil with n < 1, heavy clay) the
    ///   soil unloads along the virgin curve itself and keeps no sinkage.
    ///
    /// Returns whether the point is on the virgin curve (the cell then remembers it when the
    /// step is committed, [`Cell::commit`]).
    #[inline]
    pub fn pressure(&self, cell: &Cell, z: f64, k: f64) -> (f64, f64, bool) {
        if z >= cell.z_max {
            if z <= 0.0 {
                return (0.0, 0.0, false);
            }
            let p = k * z.powf(self.bekker.n);
            return (p, self.bekker.n * p / z, true);
        }
        let k_u = self.unloading_stiffness(cell.z_max);
        let p = cell.p_max - k_u * (cell.z_max - z);
        if p <= 0.0 || z <= 0.0 {
            return (0.0, 0.0, false);
        }
        let virgin = k * z.powf(self.bekker.n);
        if virgin < p {
            (virgin, self.bekker.n * virgin / z, false)
        } else {
            (p, k_u, false)
        }
    }

    /// Mohr–Coulomb shear strength `τmax = c + p tan φ` at normal pressure `p`, Pa.
    #[inline]
    pub fn shear_strength(&self, p: f64, tan_phi: f64) -> f64 {
        self.cohesion + p * tan_phi
    }

    /// Whether a surface pressed to sinkage `z` meets the cell's soil, i.e. lies below where its
    /// surface rests ([`SoilLaw::rest_sinkage`], compared without its division).
    #[inline]
    pub fn can_press(&self, cell: &Cell, z: f64) -> bool {
        if z <= 0.0 {
            return false;
        }
        z >= cell.z_max || self.unloading_stiffness(cell.z_max) * (cell.z_max - z) < cell.p_max
    }

    /// The sinkage where the cell's surface rests after unloading, m (0 for an untouched cell).
    #[inline]
    pub fn rest_sinkage(&self, cell: &Cell) -> f64 {
        if cell.z_max <= 0.0 {
            return 0.0;
        }
        // the line reaches zero pressure above the undisturbed surface when k_u is below the secant
        let k_u = self.unloading_stiffness(cell.z_max);
        if k_u * cell.z_max > cell.p_max {
            cell.z_max - cell.p_max / k_u
        } else {
            0.0
        }
    }
}

impl Cell {
    /// An untouched cell at height `h0`.
    pub const fn fresh(h0: f64) -> Self {
        Self {
            h0,
            z_max: 0.0,
            p_max: 0.0,
        }
    }

    /// Remember a point of the virgin curve (sinkage `z`, pressure `p`) if it is deeper than
    /// any before: the plastic part of the sinkage stays.
    #[inline]
    pub fn commit(&mut self, z: f64, p: f64) {
        if z > self.z_max {
            self.z_max = z;
            self.p_max = p;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests_support {
    use super::*;

    /// Wong's sandy loam (LLL, 15 % moisture) with LETE sand's unloading, for tests.
    pub(crate) fn sandy_loam() -> SoilLaw {
        SoilLaw {
            bekker: BekkerParams {
                n: 0.7,
                kc: 5.27e3,
                kphi: 1515.04e3,
            },
            cohesion: 1.72e3,
            friction_angle: 29f64.to_radians(),
            terrain: TerrainParams {
                shear_k: 0.01,
                k0: 0.0,
                au: 5.03e8,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::sandy_loam;
    use super::*;

    #[test]
    fn a_plate_on_virgin_soil_follows_bekker_exactly() {
        let s = sandy_loam();
        let b = 0.075;
        let k = s.modulus(b);
        let cell = Cell::fresh(0.0);
        for z in [1e-4, 0.01, 0.05, 0.2] {
            let (p, dp, virgin) = s.pressure(&cell, z, k);
            assert!(virgin);
            assert_eq!(p, (5.27e3 / b + 1515.04e3) * z.powf(0.7));
            assert!((dp - 0.7 * p / z).abs() <= 1e-12 * dp);
        }
        assert_eq!(s.pressure(&cell, -0.01, k).0, 0.0);
    }

    #[test]
    fn unloading_keeps_the_plastic_sinkage_and_reloading_returns_to_the_virgin_curve() {
        let s = sandy_loam();
        let k = s.modulus(0.3);
        let mut cell = Cell::fresh(0.0);
        let z_u = 0.05;
        let (p_u, _, virgin) = s.pressure(&cell, z_u, k);
        assert!(virgin);
        cell.commit(z_u, p_u);
        let k_u = s.unloading_stiffness(z_u);
        // halfway up the unloading line
        let z = z_u - 0.5 * p_u / k_u;
        let (p, dp, v) = s.pressure(&cell, z, k);
        assert!(!v);
        assert!((p - 0.5 * p_u).abs() < 1e-9 * p_u && dp == k_u);
        // the rebounded surface carries nothing, and most of the sinkage is plastic
        let rest = s.rest_sinkage(&cell);
        assert!(s.pressure(&cell, rest - 1e-6, k).0 == 0.0);
        // LETE sand's Au: 15 % of the sinkage comes back
        assert!(
            rest > 0.8 * z_u && rest < z_u,
            "elastic rebound {:.4} of {z_u}",
            z_u - rest
        );
        // beyond z_max the virgin curve again
        let (p2, _, v2) = s.pressure(&cell, 0.06, k);
        assert!(v2 && p2 == k * 0.06f64.powf(0.7));
        // committing a shallower point changes nothing
        let before = cell;
        cell.commit(0.04, 1.0);
        assert_eq!(cell, before);
    }
}

//! A deformable terrain that remembers: plastic sinkage, ruts and multi-pass, shared by wheels.
//!
//! The thesis's soil (Slade 2009, §4) is a linear spring ksoil in series with the tread: it gives
//! back all its sinkage when unloaded and a second pass sinks as deep as the first. This module
//! is the soil a vehicle model needs off road: a grid of cells ([`Grid`]) holding the undisturbed
//! height and the compaction each cell has seen, pressed by each wheel's contact patch.
//!
//! **Normal pressure, per cell** ([`SoilLaw::pressure`]), z the sinkage below the undisturbed surface:
//! - loading on virgin soil, Bekker–Wong: `p = (kc/b + kφ) zⁿ` (Wong, *Theory of Ground
//!   Vehicles*, 4th ed., 2008, Eq. 2.44; b the tire's contact width);
//! - unloading and reloading, Wong's repetitive-loading relation (Wong 2008, §2.4.3):
//!   `p = p_u − k_u (z_u − z)`, `k_u = k0 + Au z_u`, from the deepest point `(z_u, p_u)` the cell
//!   reached on the virgin curve; the cell keeps `z_u − p_u/k_u` of its sinkage (the rut), and
//!   reloading follows the line back to the virgin curve, so a second pass sinks less.
//!
//! **The tire on the cells** ([`patch::solve`], once per integrator step): the rigid ring's circle
//! of radius R0 about the belt centre, lifted by the tread's residual compression ρ_t, presses
//! each cell under the tread width to `z = h0 + √(R0² − ξ²) − z_b − ρ_t` (ξ along the heading
//! from the belt centre). ρ_t solves `kvr ρ_t = Σ p(z) A` — the soil in series with the residual
//! spring, as the thesis's ksoil is, but now the soil is the integral of the cells' pressures —
//! and the normal force and its series stiffness `kvr k_s/(kvr + k_s)` (`k_s = Σ dp/dz A`) are
//! held over the step (`cvr (k_s/(kvr + k_s))²` the damping). A rigid ring is Wong's *rigid
//! mode* of a pneumatic tire, which holds while the soil's pressure stays below the tire's
//! ground pressure on a hard surface (inflation plus carcass), the usual case of a truck tire
//! on sand: [`SoilPatch::max_pressure`] tells. Camber does not tilt the patch.
//!
//! **Shear** (Mohr–Coulomb with Janosi–Hanamoto): each cell carries at most `τmax = c + p tan φ`,
//! reached as `τ = τmax (1 − e^(−j/K))` with the shear displacement `j = s d` growing with the
//! distance d from the patch's leading edge (s the slip ratio, or tan α across). Summed over
//! the patch this gives the cap `Σ τmax A`, the slip stiffness at zero slip `Σ τmax A d / K`
//! and the pneumatic trail of the shear's centroid; the steady characteristic is that of a
//! uniform patch, `F/F_cap = 1 − (1 − e^(−x))/x` with `x = s L/K` ([`crate::slip::janosi_shape`]),
//! which rises toward the Mohr–Coulomb limit without a peak. The ring model's tread spring and
//! slip damper carry it ([`crate::slip`]), so the tire relaxes to it over its relaxation length.
//!
//! **Compaction resistance**: the cells' pressure on the inclined front of the circle,
//! `R = −Σ p A dz/dξ`, the integral of Bekker's rigid-wheel resistance `b ∫ p dz`; it acts
//! through the belt centre along the heading. The tire's own rolling resistance (fr of the
//! road) acts as on the road. Bulldozing at the rut's front and soil flowing sideways are not modelled.
//!
//! Cells are created from the [`Base`] (flat or a height map) where a patch first reaches, kept in
//! tiles, and updated in a fixed order: runs are bit-for-bit deterministic, and the state
//! serializes ([`Grid::write_state`]) for an FMU's get/set state.

pub mod grid;
pub mod law;
pub mod library;
pub mod patch;

pub use grid::{Base, Grid, HeightMap};
pub use law::{Cell, SoilLaw};
pub use patch::{BeltPose, PatchScratch, SoilPatch, TireOnSoil};

/// Errors of building or restoring a terrain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// The cell size is out of range.
    #[error("terrain cell size {0} m must be within [{lo}, {hi}] m", lo = Grid::CELL_RANGE.0, hi = Grid::CELL_RANGE.1)]
    CellSize(f64),
    /// A height map that cannot be used.
    #[error("height map: {0}")]
    HeightMap(String),
    /// A serialized state that does not fit.
    #[error("terrain state: {0}")]
    State(String),
}

/// A terrain the wheels press: its cells and the scratch space of the patch solve.
#[derive(Debug, Clone)]
pub struct DeformableTerrain {
    /// The cells.
    pub grid: Grid,
    scratch: PatchScratch,
}

impl DeformableTerrain {
    /// An untouched terrain.
    pub fn new(grid: Grid) -> Self {
        Self {
            grid,
            scratch: PatchScratch::default(),
        }
    }

    /// Solve one wheel's patch at `pose` and commit its plastic sinkage ([`patch::solve`]).
    pub fn press(&mut self, tire: &TireOnSoil, pose: &BeltPose) -> SoilPatch {
        patch::solve(&mut self.grid, tire, pose, &mut self.scratch)
    }

    /// What the soil would answer at `pose`, nothing committed ([`patch::probe`]).
    pub fn probe(&mut self, tire: &TireOnSoil, pose: &BeltPose) -> SoilPatch {
        patch::probe(&mut self.grid, tire, pose, &mut self.scratch)
    }
}

impl PartialEq for DeformableTerrain {
    fn eq(&self, other: &Self) -> bool {
        self.grid == other.grid
    }
}

#[cfg(test)]
mod tests;

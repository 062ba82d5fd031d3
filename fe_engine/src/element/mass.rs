//! Consistent mass matrices `M_ab = ∫ ρ N_a N_b dV · I` of the solids and
//! `M_ab = ∫ ρ t N_a N_b dA · I` of the membranes (row-major, n_dof², accumulated).

use super::membrane::MembraneGeom;
use super::solid::SolidGeom;

/// Consistent mass matrix `M_ab = ∫ ρ N_a N_b dV · I` (row-major, n_dof²), accumulated.
pub fn solid_mass(geom: &SolidGeom, rho: f64, me: &mut [f64]) {
    let nn = geom.n_nodes();
    let ndf = geom.kind.dim().ndf();
    let nd = nn * ndf;
    for g in 0..geom.n_gp {
        let w = geom.w[g] * rho;
        for a in 0..nn {
            for b in 0..nn {
                let m = w * geom.n[g * nn + a] * geom.n[g * nn + b];
                for k in 0..ndf {
                    me[(a * ndf + k) * nd + b * ndf + k] += m;
                }
            }
        }
    }
}

/// Consistent membrane mass (ρ t per unit area).
pub fn membrane_mass(geom: &MembraneGeom, mass_per_area: f64, me: &mut [f64]) {
    let nn = geom.n_nodes();
    let ndf = geom.kind.dim().ndf();
    let nd = nn * ndf;
    for g in 0..geom.n_gp {
        let w = geom.w[g] * mass_per_area;
        for a in 0..nn {
            for b in 0..nn {
                let m = w * geom.n[g * nn + a] * geom.n[g * nn + b];
                for k in 0..ndf {
                    me[(a * ndf + k) * nd + b * ndf + k] += m;
                }
            }
        }
    }
}

//! Element kernels (total Lagrangian): internal force `f = ∂Π/∂u` and tangent `K = ∂f/∂u`.
//!
//! - [`solid`]: Hex8 and axisymmetric Quad4 solids, standard or mean-dilatation F-bar
//!   (the formulas in its docs), with the Hex8 path in 3-vector products in `solid::hex8`;
//! - [`membrane`]: Quad4/Tri3 membranes in 3D and the 2-node axisymmetric membrane;
//! - [`pressure`]: follower pressure on a face and the nodal areas of a face;
//! - [`mass`]: the consistent mass matrices of solids and membranes.
//!
//! The shape functions are the isoparametric bilinear/trilinear ones (`N_a = ⅛ (1 + ξ_a ξ)(1 +
//! η_a η)(1 + ζ_a ζ)` for the Hex8, `¼ (1 + ξ_a ξ)(1 + η_a η)` for the quads, linear for the
//! triangles and 2-node edges), integrated by 2-point Gauss rules per direction (one point for
//! the membrane triangle, three for the pressure triangle). Every type and function is
//! re-exported here (`element::SolidGeom`, `element::pressure_face`).

pub mod mass;
pub mod membrane;
pub mod pressure;
pub mod solid;

pub use mass::{membrane_mass, solid_mass};
pub use membrane::{MembraneGeom, MembraneStress, membrane_element};
pub use pressure::{face_nodal_areas, pressure_face};
pub use solid::{Formulation, GaussStress, SolidGeom, SolidOut, SolidScratch, solid_element};

use crate::material::{History, N_HIST};

const GP: f64 = 0.577_350_269_189_625_8;
/// Natural coordinates of the Hex8 nodes.
pub const HEX_NODES: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];
const QUAD_NODES: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Error from an element: the element turned inside out.
#[derive(Clone, Copy, Debug)]
pub struct Inverted {
    pub det: f64,
}

/// Initial history of an element (`n_gp` zeroed entries).
pub fn zero_history(n_gp: usize) -> Vec<History> {
    vec![[0.0; N_HIST]; n_gp]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mesh::ElementKind;

    pub(crate) use super::solid::tests::non_associative_yielding;

    /// A ring revolved from an axisymmetric section ([`crate::mesh::Mesh::revolve`], 12 flat
    /// sectors): the Hex8 volumes sum to the polygonal ring's `½ · 12 sin(30°) (R² − r²) h`.
    #[test]
    fn revolved_ring_volume() {
        use crate::mesh::{Mesh, linspace};
        let axi = Mesh::axi_grid(&linspace(1.0, 2.0, 2), &linspace(0.0, 0.5, 1), "s");
        let ang: Vec<f64> = (0..12).map(|k| k as f64 * std::f64::consts::PI / 6.0).collect();
        let r = axi.revolve(&ang, true).unwrap();
        let mut vol = 0.0;
        for e in 0..r.mesh.blocks[0].len() {
            let x: Vec<[f64; 3]> = r.mesh.blocks[0].element(e).iter().map(|&n| r.mesh.nodes[n]).collect();
            vol += SolidGeom::new(ElementKind::Hex8, &x).unwrap().volume();
        }
        let exact_polygon = 0.5 * 12.0 * (std::f64::consts::PI / 6.0).sin() * (4.0 - 1.0) * 0.5;
        assert!((vol - exact_polygon).abs() < 1e-12 * vol, "{vol} vs {exact_polygon}");
    }
}

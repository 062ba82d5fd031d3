//! Follower pressure on a face (3D quad or triangle, axisymmetric 2-node edge).
//!
//! `f_a = −p ∫ N_a n da` in the current configuration; its
//! load stiffness is returned in full by [`pressure_face`] (the assembly keeps its symmetric
//! part, exact for closed surfaces).

use super::{GP, QUAD_NODES};
use nalgebra::{Matrix3, Vector3};

/// Follower pressure on a face with current node positions `x` (3D quad/triangle: 3
/// components per node; axisymmetric edge: `(r, z)`). Returns the external force
/// `f_a = −p ∫ N_a n da` in `fe` (accumulated) and its derivative `∂f/∂x` in `ke`
/// (row-major, **not** symmetrized, accumulated) when asked.
pub fn pressure_face(x: &[[f64; 3]], axisym: bool, p: f64, fe: &mut [f64], mut ke: Option<&mut [f64]>) {
    if axisym {
        // 2-node edge, 2-point Gauss; n ds = (z_ξ, −r_ξ) dξ; full ring: 2π r
        let tp = 2.0 * std::f64::consts::PI;
        let rx = 0.5 * (x[1][0] - x[0][0]);
        let zx = 0.5 * (x[1][1] - x[0][1]);
        let dn = [-0.5, 0.5];
        for xi in [-GP, GP] {
            let nv = [0.5 * (1.0 - xi), 0.5 * (1.0 + xi)];
            let r = nv[0] * x[0][0] + nv[1] * x[1][0];
            for a in 0..2 {
                fe[2 * a] += -p * tp * nv[a] * r * zx;
                fe[2 * a + 1] += -p * tp * nv[a] * r * (-rx);
            }
            if let Some(k) = ke.as_deref_mut() {
                for a in 0..2 {
                    for b in 0..2 {
                        // ∂/∂r_b
                        let dfr_r = -p * tp * nv[a] * (nv[b] * zx);
                        let dfz_r = -p * tp * nv[a] * (nv[b] * (-rx) + r * (-dn[b]));
                        // ∂/∂z_b
                        let dfr_z = -p * tp * nv[a] * (r * dn[b]);
                        k[(2 * a) * 4 + 2 * b] += dfr_r;
                        k[(2 * a + 1) * 4 + 2 * b] += dfz_r;
                        k[(2 * a) * 4 + 2 * b + 1] += dfr_z;
                    }
                }
            }
        }
        return;
    }
    let nn = x.len();
    let nd = 3 * nn;
    let (pts, wts): (Vec<[f64; 2]>, Vec<f64>) = if nn == 4 {
        (
            QUAD_NODES.iter().map(|c| [c[0] * GP, c[1] * GP]).collect(),
            vec![1.0; 4],
        )
    } else {
        (
            vec![[1.0 / 6.0, 1.0 / 6.0], [2.0 / 3.0, 1.0 / 6.0], [1.0 / 6.0, 2.0 / 3.0]],
            vec![1.0 / 6.0; 3],
        )
    };
    for (g, pt) in pts.iter().enumerate() {
        let mut nv = [0.0; 4];
        let mut dn = [[0.0; 2]; 4];
        if nn == 4 {
            for a in 0..4 {
                let c = QUAD_NODES[a];
                let (s, t) = (1.0 + c[0] * pt[0], 1.0 + c[1] * pt[1]);
                nv[a] = 0.25 * s * t;
                dn[a] = [0.25 * c[0] * t, 0.25 * c[1] * s];
            }
        } else {
            nv[..3].copy_from_slice(&[1.0 - pt[0] - pt[1], pt[0], pt[1]]);
            dn[..3].copy_from_slice(&[[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]]);
        }
        let mut a1 = Vector3::zeros();
        let mut a2 = Vector3::zeros();
        for a in 0..nn {
            a1 += Vector3::from(x[a]) * dn[a][0];
            a2 += Vector3::from(x[a]) * dn[a][1];
        }
        let nvec = a1.cross(&a2);
        let w = wts[g];
        for a in 0..nn {
            for k in 0..3 {
                fe[3 * a + k] += -p * w * nv[a] * nvec[k];
            }
        }
        if let Some(km) = ke.as_deref_mut() {
            let skew = |v: &Vector3<f64>| Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0);
            let s1 = skew(&a1);
            let s2 = skew(&a2);
            for a in 0..nn {
                for b in 0..nn {
                    // ∂(a1×a2)/∂x_b = dN_b,ξ (−[a2]×) + dN_b,η [a1]×
                    let m = -s2 * dn[b][0] + s1 * dn[b][1];
                    for i in 0..3 {
                        for j in 0..3 {
                            km[(3 * a + i) * nd + 3 * b + j] += -p * w * nv[a] * m[(i, j)];
                        }
                    }
                }
            }
        }
    }
}

/// Reference area (3D) or full-ring area (axisymmetric) lumped to the nodes of a face.
pub fn face_nodal_areas(x: &[[f64; 3]], axisym: bool) -> Vec<f64> {
    let nn = x.len();
    let mut fe = vec![0.0; if axisym { 4 } else { 3 * nn }];
    pressure_face(x, axisym, -1.0, &mut fe, None);
    if axisym {
        (0..2)
            .map(|a| (fe[2 * a].powi(2) + fe[2 * a + 1].powi(2)).sqrt())
            .collect()
    } else {
        (0..nn)
            .map(|a| (fe[3 * a].powi(2) + fe[3 * a + 1].powi(2) + fe[3 * a + 2].powi(2)).sqrt())
            .collect()
    }
}

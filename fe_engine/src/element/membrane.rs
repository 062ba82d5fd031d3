//! Membrane elements: Quad4/Tri3 in 3D and the 2-node axisymmetric membrane.
//!
//! `F` is the 3×2 surface gradient in
//! a local orthonormal reference frame `(t1, t2)` (t1 = the section's reference direction
//! projected on the surface); `N = N(FᵀF)` from [`LayeredMembrane`], `P = F N`,
//! `𝔸_(iα)(kβ) = δ_ik N_αβ + F_iγ D_γαδβ F_kδ`.

use super::{GP, Inverted, QUAD_NODES};
use crate::material::LayeredMembrane;
use crate::mesh::ElementKind;
use nalgebra::{Matrix2, Matrix3, Vector3};

/// Reference data of a membrane element.
#[derive(Clone, Debug)]
pub struct MembraneGeom {
    pub kind: ElementKind,
    pub n_gp: usize,
    pub n: Vec<f64>,
    /// `dN/ds_α` in the local orthonormal reference frame, `[g][a][α]`.
    pub dnds: Vec<f64>,
    /// Area weights (times `2πR` for the axisymmetric membrane).
    pub w: Vec<f64>,
    /// Reference radius at the Gauss points (axisymmetric).
    pub r: Vec<f64>,
    /// Local frame `t1` at each Gauss point (3D), for output of fibre stresses.
    pub t1: Vec<[f64; 3]>,
}

impl MembraneGeom {
    /// `dir` is the reference direction from which fibre angles are measured (3D);
    /// ignored for the axisymmetric membrane (reference = meridian).
    pub fn new(kind: ElementKind, x: &[[f64; 3]], dir: [f64; 3]) -> Result<Self, Inverted> {
        match kind {
            ElementKind::Membrane4 | ElementKind::Membrane3 => {
                let (pts, wts, nn): (Vec<[f64; 2]>, Vec<f64>, usize) = if kind == ElementKind::Membrane4 {
                    (
                        QUAD_NODES.iter().map(|c| [c[0] * GP, c[1] * GP]).collect(),
                        vec![1.0; 4],
                        4,
                    )
                } else {
                    (vec![[1.0 / 3.0, 1.0 / 3.0]], vec![0.5], 3)
                };
                let ng = pts.len();
                let mut m = MembraneGeom {
                    kind,
                    n_gp: ng,
                    n: vec![0.0; ng * nn],
                    dnds: vec![0.0; ng * nn * 2],
                    w: vec![0.0; ng],
                    r: vec![0.0; ng],
                    t1: vec![[0.0; 3]; ng],
                };
                for (g, p) in pts.iter().enumerate() {
                    let mut dn = vec![[0.0; 2]; nn];
                    if nn == 4 {
                        for a in 0..4 {
                            let c = QUAD_NODES[a];
                            let (s, t) = (1.0 + c[0] * p[0], 1.0 + c[1] * p[1]);
                            m.n[g * nn + a] = 0.25 * s * t;
                            dn[a] = [0.25 * c[0] * t, 0.25 * c[1] * s];
                        }
                    } else {
                        m.n[g * 3] = 1.0 - p[0] - p[1];
                        m.n[g * 3 + 1] = p[0];
                        m.n[g * 3 + 2] = p[1];
                        dn = vec![[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
                    }
                    let mut g1 = Vector3::zeros();
                    let mut g2 = Vector3::zeros();
                    for a in 0..nn {
                        let xa = Vector3::from(x[a]);
                        g1 += xa * dn[a][0];
                        g2 += xa * dn[a][1];
                    }
                    let nrm = g1.cross(&g2);
                    let area = nrm.norm();
                    if area.is_nan() || area <= 0.0 {
                        return Err(Inverted { det: area });
                    }
                    let nv = nrm / area;
                    let d = Vector3::from(dir);
                    let mut t1 = d - nv * nv.dot(&d);
                    if t1.norm() < 1e-8 * d.norm().max(1e-300) {
                        t1 = g1;
                    }
                    let t1 = t1.normalize();
                    let t2 = nv.cross(&t1);
                    // j_αβ = t_α · G_β
                    let jm = Matrix2::new(t1.dot(&g1), t1.dot(&g2), t2.dot(&g1), t2.dot(&g2));
                    let det = jm.determinant();
                    let jinv = jm.try_inverse().ok_or(Inverted { det })?;
                    for (a, dna) in dn.iter().enumerate().take(nn) {
                        // dN/ds_α = Σ_β dN/dξ_β (j⁻¹)_βα
                        for al in 0..2 {
                            m.dnds[(g * nn + a) * 2 + al] = dna[0] * jinv[(0, al)] + dna[1] * jinv[(1, al)];
                        }
                    }
                    m.w[g] = wts[g] * det.abs();
                    m.t1[g] = [t1[0], t1[1], t1[2]];
                }
                Ok(m)
            }
            ElementKind::MembraneAxi2 => {
                let ng = 2;
                let mut m = MembraneGeom {
                    kind,
                    n_gp: ng,
                    n: vec![0.0; 4],
                    dnds: vec![0.0; 8],
                    w: vec![0.0; 2],
                    r: vec![0.0; 2],
                    t1: vec![[0.0; 3]; 2],
                };
                let dx = [x[1][0] - x[0][0], x[1][1] - x[0][1]];
                let len = (dx[0] * dx[0] + dx[1] * dx[1]).sqrt();
                if len.is_nan() || len <= 0.0 {
                    return Err(Inverted { det: len });
                }
                for (g, xi) in [-GP, GP].iter().enumerate() {
                    let n0 = 0.5 * (1.0 - xi);
                    let n1 = 0.5 * (1.0 + xi);
                    m.n[g * 2] = n0;
                    m.n[g * 2 + 1] = n1;
                    m.dnds[g * 4] = -1.0 / len;
                    m.dnds[g * 4 + 2] = 1.0 / len;
                    let r = n0 * x[0][0] + n1 * x[1][0];
                    if r.is_nan() || r <= 0.0 {
                        return Err(Inverted { det: r });
                    }
                    m.r[g] = r;
                    m.w[g] = 0.5 * len * 2.0 * std::f64::consts::PI * r;
                    m.t1[g] = [dx[0] / len, dx[1] / len, 0.0];
                }
                Ok(m)
            }
            _ => Err(Inverted { det: f64::NAN }),
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.kind.nodes()
    }
    pub fn n_dof(&self) -> usize {
        self.n_nodes() * self.kind.dim().ndf()
    }
    /// Reference area (axisymmetric: of the full surface of revolution).
    pub fn area(&self) -> f64 {
        self.w.iter().sum()
    }

    /// Surface gradient `F` (3×2, row-major 6-vector `3`×`2`: index `2i + α`) and `∂F/∂u_i`.
    fn kinematics(&self, g: usize, x: &[[f64; 3]], u: &[f64], dfs: &mut [[f64; 6]]) -> [f64; 6] {
        let nn = self.n_nodes();
        let mut f = [0.0; 6];
        match self.kind {
            ElementKind::MembraneAxi2 => {
                let r0 = self.r[g];
                let mut r = 0.0;
                for a in 0..nn {
                    let d = self.dnds[(g * nn + a) * 2];
                    let na = self.n[g * nn + a];
                    let xr = x[a][0] + u[2 * a];
                    let xz = x[a][1] + u[2 * a + 1];
                    f[0] += xr * d;
                    f[2] += xz * d;
                    r += na * xr;
                    let mut opr = [0.0; 6];
                    opr[0] = d;
                    opr[5] = na / r0;
                    let mut opz = [0.0; 6];
                    opz[2] = d;
                    dfs[2 * a] = opr;
                    dfs[2 * a + 1] = opz;
                }
                f[5] = r / r0;
            }
            _ => {
                for a in 0..nn {
                    let d = &self.dnds[(g * nn + a) * 2..(g * nn + a) * 2 + 2];
                    for k in 0..3 {
                        let xk = x[a][k] + u[3 * a + k];
                        let mut op = [0.0; 6];
                        for al in 0..2 {
                            f[2 * k + al] += xk * d[al];
                            op[2 * k + al] = d[al];
                        }
                        dfs[3 * a + k] = op;
                    }
                }
            }
        }
        f
    }
}

/// Membrane stress output at a Gauss point.
#[derive(Clone, Copy, Debug, Default)]
pub struct MembraneStress {
    /// Cauchy stress resultant (force per unit current length) in the current tangent
    /// plane, as a 3×3 spatial tensor `n = (1/j) F N Fᵀ`.
    pub resultant: Matrix3<f64>,
    /// Area ratio `j`.
    pub area_ratio: f64,
}

/// Internal force and tangent of a membrane element (accumulated).
pub fn membrane_element(
    geom: &MembraneGeom,
    x: &[[f64; 3]],
    u: &[f64],
    mat: &LayeredMembrane,
    fe: &mut [f64],
    mut ke: Option<&mut [f64]>,
    mut out: Option<&mut [MembraneStress]>,
) -> Result<(), Inverted> {
    let nd = geom.n_dof();
    let mut dfs = vec![[0.0f64; 6]; nd];
    for g in 0..geom.n_gp {
        let f = geom.kinematics(g, x, u, &mut dfs);
        let fm = nalgebra::Matrix3x2::from_row_slice(&f);
        let c = fm.transpose() * fm;
        let det = c.determinant();
        if det.is_nan() || det <= 0.0 {
            return Err(Inverted { det });
        }
        let (n, d) = mat.resultant(&c);
        let p = fm * n; // 3×2
        if let Some(o) = out.as_deref_mut() {
            let j = det.sqrt();
            o[g] = MembraneStress {
                resultant: p * fm.transpose() / j,
                area_ratio: j,
            };
        }
        let w = geom.w[g];
        for i in 0..nd {
            let mut s = 0.0;
            for k in 0..3 {
                for al in 0..2 {
                    s += p[(k, al)] * dfs[i][2 * k + al];
                }
            }
            fe[i] += w * s;
        }
        if let Some(ke) = ke.as_deref_mut() {
            // 𝔸_(iα)(kβ) = δ_ik N_αβ + Σ F_iγ D(γα, δβ) F_kδ
            let v2 = |a: usize, b: usize| if a == b { a } else { 2 };
            let mut a6 = [[0.0f64; 6]; 6];
            for i in 0..3 {
                for al in 0..2 {
                    for k in 0..3 {
                        for be in 0..2 {
                            let mut s = if i == k { n[(al, be)] } else { 0.0 };
                            for ga in 0..2 {
                                for de in 0..2 {
                                    s += fm[(i, ga)] * d[(v2(ga, al), v2(de, be))] * fm[(k, de)];
                                }
                            }
                            a6[2 * i + al][2 * k + be] = s;
                        }
                    }
                }
            }
            let mut ag = vec![[0.0f64; 6]; nd];
            for j in 0..nd {
                for r in 0..6 {
                    ag[j][r] = (0..6).map(|c| a6[r][c] * dfs[j][c]).sum();
                }
            }
            for i in 0..nd {
                for j in i..nd {
                    let v: f64 = w * (0..6).map(|r| dfs[i][r] * ag[j][r]).sum::<f64>();
                    ke[i * nd + j] += v;
                    if i != j {
                        ke[j * nd + i] += v;
                    }
                }
            }
        }
    }
    Ok(())
}

//! Element kernels (total Lagrangian): internal force `f = ∂Π/∂u` and tangent `K = ∂f/∂u`.
//!
//! **Solids** (Hex8, axisymmetric Quad4). With the deformation gradient `F(u)` linear in the
//! nodal displacements, `f_i = Σ_g w_g P : ∂_iF` and `K_ij = Σ_g w_g ∂_iF : 𝔸 : ∂_jF`
//! (`𝔸 = ∂P/∂F`). The locking-free option is the **mean-dilatation F-bar**
//! (`Formulation::FBar`): at every Gauss point `F̄ = (θ/J)^{1/3} F` with the element's mean
//! volume ratio `θ = (1/V) ∫ J dV`, and the element is treated as the function `u ↦ F̄_g(u)`:
//! `f_i = Σ w P(F̄) : ∂_iF̄`, `K_ij = Σ w [∂_iF̄ : 𝔸(F̄) : ∂_jF̄ + P(F̄) : ∂_ijF̄]`.
//! With `a = ln φ = ⅓ (ln θ − ln J)`: `∂_iF̄ = φ (∂_iF + F ∂_ia)` and
//! `P : ∂_ijF̄ = φ [s (∂_ia ∂_ja + ∂_ija) + ∂_ja p_i + ∂_ia p_j]`, `s = P:F`, `p_i = P:∂_iF`,
//! `∂_ia = ⅓ (∂_iθ/θ − g_i)`, `∂_ija = ⅓ (∂_ijθ/θ − ∂_iθ∂_jθ/θ² + h_ij)`,
//! `g_i = tr(F⁻¹∂_iF)`, `h_ij = tr(F⁻¹∂_iF F⁻¹∂_jF)`, `∂_iθ = (1/V)∫ J g_i`,
//! `∂_ijθ = (1/V)∫ J (g_i g_j − h_ij)`.
//! This is the exact linearization, so the tangent is **symmetric** whenever the material
//! tangent is (hyperelasticity, associative plasticity); for a non-symmetric material tangent
//! (non-associative Drucker–Prager) the element matrix is computed whole; for a hyperelastic material with the
//! isochoric/volumetric split it is the Simo–Taylor–Pister Q1/P0 mixed element with the
//! pressure condensed. For the Hex8, `∂_iF = e_k ⊗ ∇N_a` (i = 3a + k) has one nonzero row:
//! `g_i = (F⁻ᵀ∇N_a)_k`, `h_ij = g_(3a+l) g_(3b+k)` (j = 3b + l), and the tangent is formed from
//! 3-vector products (`hex_material`) rather than from the dense 9-component `∂_iF̄`.
//!
//! **Membranes** (Quad4/Tri3 in 3D, 2-node axisymmetric): `F` is the 3×2 surface gradient in
//! a local orthonormal reference frame `(t1, t2)` (t1 = the section's reference direction
//! projected on the surface); `N = N(FᵀF)` from [`LayeredMembrane`], `P = F N`,
//! `𝔸_(iα)(kβ) = δ_ik N_αβ + F_iγ D_γαδβ F_kδ`.
//!
//! **Follower pressure** on a face: `f_a = −p ∫ N_a n da` in the current configuration; its
//! load stiffness is returned in full by [`pressure_face`] (the assembly keeps its symmetric
//! part, exact for closed surfaces).

use crate::material::{History, LayeredMembrane, N_HIST, SolidMaterial, first_pk};
use crate::mesh::ElementKind;
use nalgebra::{Matrix2, Matrix3, Vector3};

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

/// Solid formulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Formulation {
    /// Standard displacement element (full integration).
    Standard,
    /// Mean-dilatation F-bar (locking-free for ν → 0.5 and for isochoric plastic flow).
    #[default]
    FBar,
}

/// Reference-configuration data of a solid element, computed once.
#[derive(Clone, Debug)]
pub struct SolidGeom {
    pub kind: ElementKind,
    pub n_gp: usize,
    /// Shape function values `N[g][a]`.
    pub n: Vec<f64>,
    /// Reference gradients `dN/dX[g][a][J]` (J = 0..3; for axisymmetric J = r, z).
    pub dndx: Vec<f64>,
    /// Integration weights (`w_g det J`, times `2πR` for axisymmetric).
    pub w: Vec<f64>,
    /// Reference radius at the Gauss points (axisymmetric).
    pub r: Vec<f64>,
}

/// Error from an element: the element turned inside out.
#[derive(Clone, Copy, Debug)]
pub struct Inverted {
    pub det: f64,
}

impl SolidGeom {
    /// Computes shape gradients and weights; `x` are the element's node coordinates.
    pub fn new(kind: ElementKind, x: &[[f64; 3]]) -> Result<Self, Inverted> {
        match kind {
            ElementKind::Hex8 => {
                let mut g = SolidGeom {
                    kind,
                    n_gp: 8,
                    n: vec![0.0; 64],
                    dndx: vec![0.0; 8 * 8 * 3],
                    w: vec![0.0; 8],
                    r: vec![0.0; 8],
                };
                for (gi, node) in HEX_NODES.iter().enumerate() {
                    let p = [node[0] * GP, node[1] * GP, node[2] * GP];
                    let mut dn = [[0.0; 3]; 8];
                    for a in 0..8 {
                        let c = HEX_NODES[a];
                        let (s, t, u) = (1.0 + c[0] * p[0], 1.0 + c[1] * p[1], 1.0 + c[2] * p[2]);
                        g.n[gi * 8 + a] = 0.125 * s * t * u;
                        dn[a] = [0.125 * c[0] * t * u, 0.125 * c[1] * s * u, 0.125 * c[2] * s * t];
                    }
                    let mut jac = Matrix3::<f64>::zeros(); // J_ij = ∂X_i/∂ξ_j
                    for a in 0..8 {
                        for i in 0..3 {
                            for j in 0..3 {
                                jac[(i, j)] += x[a][i] * dn[a][j];
                            }
                        }
                    }
                    let det = jac.determinant();
                    if det.is_nan() || det <= 0.0 {
                        return Err(Inverted { det });
                    }
                    let jinv = jac.try_inverse().ok_or(Inverted { det })?;
                    for (a, dna) in dn.iter().enumerate() {
                        for jj in 0..3 {
                            // dN/dX_J = Σ_j dN/dξ_j (J⁻¹)_jJ
                            let mut s = 0.0;
                            for j in 0..3 {
                                s += dna[j] * jinv[(j, jj)];
                            }
                            g.dndx[(gi * 8 + a) * 3 + jj] = s;
                        }
                    }
                    g.w[gi] = det;
                }
                Ok(g)
            }
            ElementKind::Quad4Axi => {
                let mut g = SolidGeom {
                    kind,
                    n_gp: 4,
                    n: vec![0.0; 16],
                    dndx: vec![0.0; 4 * 4 * 3],
                    w: vec![0.0; 4],
                    r: vec![0.0; 4],
                };
                for (gi, node) in QUAD_NODES.iter().enumerate() {
                    let p = [node[0] * GP, node[1] * GP];
                    let mut dn = [[0.0; 2]; 4];
                    let mut rr = 0.0;
                    for a in 0..4 {
                        let c = QUAD_NODES[a];
                        let (s, t) = (1.0 + c[0] * p[0], 1.0 + c[1] * p[1]);
                        g.n[gi * 4 + a] = 0.25 * s * t;
                        dn[a] = [0.25 * c[0] * t, 0.25 * c[1] * s];
                        rr += g.n[gi * 4 + a] * x[a][0];
                    }
                    let mut jac = Matrix2::<f64>::zeros();
                    for a in 0..4 {
                        for i in 0..2 {
                            for j in 0..2 {
                                jac[(i, j)] += x[a][i] * dn[a][j];
                            }
                        }
                    }
                    let det = jac.determinant();
                    if det.is_nan() || det <= 0.0 || rr.is_nan() || rr <= 0.0 {
                        return Err(Inverted { det: det.min(rr) });
                    }
                    let jinv = jac.try_inverse().ok_or(Inverted { det })?;
                    for (a, dna) in dn.iter().enumerate() {
                        for jj in 0..2 {
                            g.dndx[(gi * 4 + a) * 3 + jj] = dna[0] * jinv[(0, jj)] + dna[1] * jinv[(1, jj)];
                        }
                    }
                    g.r[gi] = rr;
                    g.w[gi] = det * 2.0 * std::f64::consts::PI * rr;
                }
                Ok(g)
            }
            _ => Err(Inverted { det: f64::NAN }),
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.kind.nodes()
    }

    /// Number of element DOFs.
    pub fn n_dof(&self) -> usize {
        self.n_nodes() * self.kind.dim().ndf()
    }

    /// Reference volume (axisymmetric: of the full ring).
    pub fn volume(&self) -> f64 {
        self.w.iter().sum()
    }

    /// `F` at Gauss point `g` and the operators `∂F/∂u_i` (row-major 9-vectors).
    /// (The Hex8 path of [`solid_element`] passes `with_dfs` false: it uses `dndx` directly.)
    fn kinematics(&self, g: usize, u: &[f64], dfs: &mut [[f64; 9]], with_dfs: bool) -> Matrix3<f64> {
        let nn = self.n_nodes();
        let mut f = Matrix3::identity();
        match self.kind {
            ElementKind::Hex8 => {
                for a in 0..nn {
                    let d = &self.dndx[(g * nn + a) * 3..(g * nn + a) * 3 + 3];
                    for k in 0..3 {
                        let mut op = [0.0; 9];
                        for jj in 0..3 {
                            op[3 * k + jj] = d[jj];
                            f[(k, jj)] += u[3 * a + k] * d[jj];
                        }
                        if with_dfs {
                            dfs[3 * a + k] = op;
                        }
                    }
                }
            }
            _ => {
                // axisymmetric, components (r, z, θ)
                let r = self.r[g];
                for a in 0..nn {
                    let d = &self.dndx[(g * nn + a) * 3..(g * nn + a) * 3 + 2];
                    let na = self.n[g * nn + a];
                    let mut opr = [0.0; 9];
                    opr[0] = d[0];
                    opr[1] = d[1];
                    opr[8] = na / r;
                    let mut opz = [0.0; 9];
                    opz[3] = d[0];
                    opz[4] = d[1];
                    let (ur, uz) = (u[2 * a], u[2 * a + 1]);
                    f[(0, 0)] += ur * d[0];
                    f[(0, 1)] += ur * d[1];
                    f[(2, 2)] += ur * na / r;
                    f[(1, 0)] += uz * d[0];
                    f[(1, 1)] += uz * d[1];
                    dfs[2 * a] = opr;
                    dfs[2 * a + 1] = opz;
                }
            }
        }
        f
    }
}

/// Per-thread scratch memory of the solid kernel.
#[derive(Default)]
pub struct SolidScratch {
    dfs: Vec<[f64; 9]>,
    g: Vec<f64>,
    h: Vec<f64>,
    dtheta: Vec<f64>,
    d2theta: Vec<f64>,
    gbar: Vec<[f64; 9]>,
    ag: Vec<[f64; 9]>,
    pi: Vec<f64>,
    da: Vec<f64>,
    fmats: Vec<Matrix3<f64>>,
    jac: Vec<f64>,
    ag_pre: Vec<[f64; 9]>,
    /// For a material with a non-symmetric tangent (the element's `ke` is then the whole,
    /// non-symmetric matrix) and [`Self::preconditioner`] set: the element matrix with the
    /// material's symmetric preconditioner tangent
    /// ([`SolidMaterial::stress_and_preconditioner`]), row-major n_dof².
    pub ke_pre: Vec<f64>,
    /// Form `ke_pre` beside `ke` (only the GMRES solve needs it: the sparse LU factors the
    /// whole matrix, and forming the preconditioner's cost ≈ 30 % of a yielding soil element).
    pub preconditioner: bool,
    /// Tests: the general 9-component path for a Hex8 too.
    #[cfg(test)]
    general: bool,
}

impl SolidScratch {
    /// Scratch of a kernel that forms the preconditioner's matrix (`ke_pre`) or not.
    pub fn new(preconditioner: bool) -> Self {
        SolidScratch {
            preconditioner,
            ..Default::default()
        }
    }

    #[cfg(test)]
    fn general(&self) -> bool {
        self.general
    }

    #[cfg(not(test))]
    fn general(&self) -> bool {
        false
    }
}

/// Solid element result at the Gauss points, for output.
#[derive(Clone, Copy, Debug, Default)]
pub struct GaussStress {
    /// Cauchy stress.
    pub cauchy: Matrix3<f64>,
    /// Volume ratio used by the material (θ for F-bar).
    pub jbar: f64,
}

/// What [`solid_element`] writes: the history at the end of the step (one [`History`] per
/// Gauss point), the internal force `fe` (length n_dof, accumulated), optionally the tangent
/// `ke` (n_dof², row-major, accumulated) and the Gauss points' stresses.
pub struct SolidOut<'a> {
    pub hist_new: &'a mut [History],
    pub fe: &'a mut [f64],
    pub ke: Option<&'a mut [f64]>,
    pub stress: Option<&'a mut [GaussStress]>,
}

/// Internal force and tangent ([`SolidOut`]) of a solid element with displacements `u`
/// (node-major) from the history `hist_old` (one [`History`] per Gauss point).
pub fn solid_element(
    geom: &SolidGeom,
    u: &[f64],
    mat: &SolidMaterial,
    form: Formulation,
    hist_old: &[History],
    out: SolidOut,
    sc: &mut SolidScratch,
) -> Result<(), Inverted> {
    let SolidOut {
        hist_new,
        fe,
        mut ke,
        stress: mut stress_out,
    } = out;
    let nd = geom.n_dof();
    let ng = geom.n_gp;
    sc.dfs.resize(nd * ng, [0.0; 9]);
    sc.g.resize(nd * ng, 0.0);
    sc.fmats.resize(ng, Matrix3::zeros());
    sc.jac.resize(ng, 0.0);
    let fbar = form == Formulation::FBar;
    let unsym = ke.is_some() && !mat.symmetric_tangent();
    // the preconditioner's matrix beside the whole one
    let pre = unsym && sc.preconditioner;
    // Hex8: `∂_iF = e_k ⊗ ∇N_a` in 3-vector products (∂_ijθ by node-pair cross products, `hex_material`) instead of 9-component ones
    let hex = geom.kind == ElementKind::Hex8 && !sc.general();
    if fbar {
        if !hex {
            sc.h.resize(nd * nd * ng, 0.0);
        }
        sc.dtheta.clear();
        sc.dtheta.resize(nd, 0.0);
        sc.d2theta.clear();
        sc.d2theta.resize(nd * nd, 0.0);
    }
    let mut vol = 0.0;
    let mut theta = 0.0;
    // Hex8 F-bar: Σ_g w J (G_a × G_b) per node pair a < b (index 8a + b)
    let mut cross = [[0.0f64; 3]; 64];
    for g in 0..ng {
        let f = geom.kinematics(g, u, &mut sc.dfs[g * nd..(g + 1) * nd], !hex);
        let j = f.determinant();
        if j.is_nan() || j <= 0.0 {
            return Err(Inverted { det: j });
        }
        sc.fmats[g] = f;
        sc.jac[g] = j;
        if !fbar {
            continue;
        }
        let finv = f.try_inverse().ok_or(Inverted { det: j })?;
        let w = geom.w[g];
        vol += w;
        theta += w * j;
        if hex {
            // ∂_iF = e_k ⊗ ∇N_a (i = 3a + k): g_i = (F⁻ᵀ∇N_a)_k and h_ij = g_(3a+l) g_(3b+k)
            let dn = &geom.dndx[g * nd..(g + 1) * nd];
            let gg = &mut sc.g[g * nd..(g + 1) * nd];
            for a in 0..nd / 3 {
                for k in 0..3 {
                    gg[3 * a + k] = (0..3).map(|p| dn[3 * a + p] * finv[(p, k)]).sum();
                }
            }
            // ∂_ijθ's Gauss-point sum w J (g_i g_j − h_ij): for i = 3a + k, j = 3b + l it is
            // w J (G_ak G_bl − G_al G_bk) with G_a = F⁻ᵀ∇N_a, the skew matrix of G_a × G_b (zero
            // for a = b): three sums per node pair, expanded after the loop
            let gg = &sc.g[g * nd..(g + 1) * nd];
            let wj = w * j;
            for (dt, gi) in sc.dtheta[..nd].iter_mut().zip(gg) {
                *dt += wj * gi;
            }
            for a in 0..8 {
                let ga = [gg[3 * a], gg[3 * a + 1], gg[3 * a + 2]];
                for b in a + 1..8 {
                    let gb = [gg[3 * b], gg[3 * b + 1], gg[3 * b + 2]];
                    let c = &mut cross[8 * a + b];
                    c[0] += wj * (ga[1] * gb[2] - ga[2] * gb[1]);
                    c[1] += wj * (ga[2] * gb[0] - ga[0] * gb[2]);
                    c[2] += wj * (ga[0] * gb[1] - ga[1] * gb[0]);
                }
            }
            continue;
        }
        // M_i = F⁻¹ ∂_iF
        let mut ms = vec![[0.0f64; 9]; nd];
        for (i, m) in ms.iter_mut().enumerate() {
            let d = &sc.dfs[g * nd + i];
            for p in 0..3 {
                for q in 0..3 {
                    let mut s = 0.0;
                    for k in 0..3 {
                        s += finv[(p, k)] * d[3 * k + q];
                    }
                    m[3 * p + q] = s;
                }
            }
            sc.g[g * nd + i] = m[0] + m[4] + m[8];
        }
        let hg = &mut sc.h[g * nd * nd..(g + 1) * nd * nd];
        for i in 0..nd {
            for jx in i..nd {
                let (mi, mj) = (&ms[i], &ms[jx]);
                let mut s = 0.0;
                for p in 0..3 {
                    for q in 0..3 {
                        s += mi[3 * p + q] * mj[3 * q + p];
                    }
                }
                hg[i * nd + jx] = s;
                hg[jx * nd + i] = s;
            }
        }
        for i in 0..nd {
            let gi = sc.g[g * nd + i];
            sc.dtheta[i] += w * j * gi;
            for jx in i..nd {
                let v = w * j * (gi * sc.g[g * nd + jx] - hg[i * nd + jx]);
                sc.d2theta[i * nd + jx] += v;
            }
        }
    }
    if fbar {
        theta /= vol;
        if theta.is_nan() || theta <= 0.0 {
            return Err(Inverted { det: theta });
        }
        if hex {
            // the blocks a < b (upper triangle) of ∂_ijθ: skew(c), c = Σ w J G_a × G_b
            for a in 0..8 {
                for b in a + 1..8 {
                    let c = cross[8 * a + b];
                    let (r0, r1, r2) = ((3 * a) * nd + 3 * b, (3 * a + 1) * nd + 3 * b, (3 * a + 2) * nd + 3 * b);
                    sc.d2theta[r0 + 1] = c[2];
                    sc.d2theta[r0 + 2] = -c[1];
                    sc.d2theta[r1] = -c[2];
                    sc.d2theta[r1 + 2] = c[0];
                    sc.d2theta[r2] = c[1];
                    sc.d2theta[r2 + 1] = -c[0];
                }
            }
        }
        for i in 0..nd {
            sc.dtheta[i] /= vol;
            for jx in i..nd {
                sc.d2theta[i * nd + jx] /= vol;
                sc.d2theta[jx * nd + i] = sc.d2theta[i * nd + jx];
            }
        }
    }
    // Hex8 F-bar: Σ_g w φ s ∂_ija / 3 has the Gauss-point-independent part
    // (∂_ijθ/θ − ∂_iθ∂_jθ/θ²) Σ_g w φ s / 3, added after the loop (`hex_geo`)
    let mut hex_geo = 0.0;
    sc.gbar.resize(nd, [0.0; 9]);
    sc.ag.resize(nd, [0.0; 9]);
    sc.pi.resize(nd, 0.0);
    sc.da.resize(nd, 0.0);
    let mut p9 = [0.0; 9];
    let mut a9 = [[0.0; 9]; 9];
    let mut a9_pre = [[0.0; 9]; 9];
    if pre {
        sc.ag_pre.resize(nd, [0.0; 9]);
        sc.ke_pre.clear();
        sc.ke_pre.resize(nd * nd, 0.0);
    }
    for g in 0..ng {
        let f = sc.fmats[g];
        let j = sc.jac[g];
        let w = geom.w[g];
        let phi = if fbar { (theta / j).cbrt() } else { 1.0 };
        let fb = f * phi;
        // a non-symmetric material tangent makes the element matrix non-symmetric: then it
        // is computed whole, and for GMRES (`pre`) a symmetric one with the preconditioner's
        // tangent beside it
        let (s, cv, cv_pre) = if pre {
            let (s, [c, c_pre]) = mat.stress_and_preconditioner(&fb, &hist_old[g], &mut hist_new[g]);
            (s, c, c_pre)
        } else if unsym {
            let (s, c) = mat.stress_full(&fb, &hist_old[g], &mut hist_new[g]);
            (s, c, c)
        } else {
            let (s, c) = mat.stress(&fb, &hist_old[g], &mut hist_new[g]);
            (s, c, c)
        };
        if let Some(so) = stress_out.as_deref_mut() {
            let jb = fb.determinant();
            so[g] = GaussStress {
                cauchy: fb * s * fb.transpose() / jb,
                jbar: jb,
            };
        }
        first_pk(&fb, &s, &cv, &mut p9, &mut a9);
        if pre {
            first_pk(&fb, &s, &cv_pre, &mut p9, &mut a9_pre);
        }
        let dfs = &sc.dfs[g * nd..(g + 1) * nd];
        if hex {
            let dn = &geom.dndx[g * nd..(g + 1) * nd];
            let fv: [f64; 9] = std::array::from_fn(|r| f[(r / 3, r % 3)]);
            let ssc: f64 = if fbar { (0..9).map(|k| p9[k] * fv[k]).sum() } else { 0.0 };
            let gg = &sc.g[g * nd..(g + 1) * nd];
            for i in 0..nd {
                let (a, k) = (i / 3, i % 3);
                let pi: f64 = (0..3).map(|q| p9[3 * k + q] * dn[3 * a + q]).sum();
                let da = if fbar {
                    (sc.dtheta[i] / theta - gg[i]) / 3.0
                } else {
                    0.0
                };
                sc.pi[i] = pi;
                sc.da[i] = da;
                fe[i] += w * phi * (pi + da * ssc);
            }
            if let Some(ke) = ke.as_deref_mut() {
                let hk = HexKin {
                    dn,
                    fv: &fv,
                    g: gg,
                    da: &sc.da,
                    pi: &sc.pi,
                    ssc,
                    phi,
                    fbar,
                };
                hex_material(&a9, &hk, w * phi * phi, unsym, ke);
                if pre {
                    hex_material(&a9_pre, &hk, w * phi * phi, false, &mut sc.ke_pre);
                }
                hex_geo += w * phi * ssc / 3.0;
            }
        } else if fbar {
            let fv = [
                f[(0, 0)],
                f[(0, 1)],
                f[(0, 2)],
                f[(1, 0)],
                f[(1, 1)],
                f[(1, 2)],
                f[(2, 0)],
                f[(2, 1)],
                f[(2, 2)],
            ];
            let ssc: f64 = (0..9).map(|k| p9[k] * fv[k]).sum();
            for i in 0..nd {
                let da = (sc.dtheta[i] / theta - sc.g[g * nd + i]) / 3.0;
                sc.da[i] = da;
                let mut gb = [0.0; 9];
                for k in 0..9 {
                    gb[k] = phi * (dfs[i][k] + fv[k] * da);
                }
                sc.gbar[i] = gb;
                sc.pi[i] = (0..9).map(|k| p9[k] * dfs[i][k]).sum();
                fe[i] += w * (0..9).map(|k| p9[k] * gb[k]).sum::<f64>();
            }
            if let Some(ke) = ke.as_deref_mut() {
                for i in 0..nd {
                    let gb = &sc.gbar[i];
                    let mut ag = [0.0; 9];
                    for r in 0..9 {
                        let mut s = 0.0;
                        for c in 0..9 {
                            s += a9[r][c] * gb[c];
                        }
                        ag[r] = s;
                    }
                    sc.ag[i] = ag;
                    if pre {
                        sc.ag_pre[i] = std::array::from_fn(|r| (0..9).map(|c| a9_pre[r][c] * gb[c]).sum());
                    }
                }
                let hg = &sc.h[g * nd * nd..(g + 1) * nd * nd];
                for i in 0..nd {
                    for jx in i..nd {
                        let mut m = 0.0;
                        for k in 0..9 {
                            m += sc.gbar[i][k] * sc.ag[jx][k];
                        }
                        let d2a = (sc.d2theta[i * nd + jx] / theta - sc.dtheta[i] * sc.dtheta[jx] / (theta * theta)
                            + hg[i * nd + jx])
                            / 3.0;
                        let geo =
                            phi * (ssc * (sc.da[i] * sc.da[jx] + d2a) + sc.da[jx] * sc.pi[i] + sc.da[i] * sc.pi[jx]);
                        let v = w * (m + geo);
                        ke[i * nd + jx] += v;
                        if jx != i {
                            let m_ji = if unsym {
                                (0..9).map(|k| sc.gbar[jx][k] * sc.ag[i][k]).sum()
                            } else {
                                m
                            };
                            ke[jx * nd + i] += w * (m_ji + geo);
                        }
                        if pre {
                            let m_pre: f64 = (0..9).map(|k| sc.gbar[i][k] * sc.ag_pre[jx][k]).sum();
                            sc.ke_pre[i * nd + jx] += w * (m_pre + geo);
                            if jx != i {
                                sc.ke_pre[jx * nd + i] += w * (m_pre + geo);
                            }
                        }
                    }
                }
            }
        } else {
            for i in 0..nd {
                fe[i] += w * (0..9).map(|k| p9[k] * dfs[i][k]).sum::<f64>();
            }
            if let Some(ke) = ke.as_deref_mut() {
                for (i, d) in dfs[..nd].iter().enumerate() {
                    let mut ag = [0.0; 9];
                    for r in 0..9 {
                        let mut s = 0.0;
                        for c in 0..9 {
                            if d[c] != 0.0 {
                                s += a9[r][c] * d[c];
                            }
                        }
                        ag[r] = s;
                    }
                    sc.ag[i] = ag;
                    if pre {
                        sc.ag_pre[i] = std::array::from_fn(|r| (0..9).map(|c| a9_pre[r][c] * d[c]).sum());
                    }
                }
                for i in 0..nd {
                    for jx in i..nd {
                        let mut m = 0.0;
                        for (d, a) in dfs[i].iter().zip(&sc.ag[jx]) {
                            m += d * a;
                        }
                        if pre {
                            let m_pre: f64 = (0..9).map(|k| dfs[i][k] * sc.ag_pre[jx][k]).sum();
                            sc.ke_pre[i * nd + jx] += w * m_pre;
                            if jx != i {
                                sc.ke_pre[jx * nd + i] += w * m_pre;
                            }
                        }
                        ke[i * nd + jx] += w * m;
                        if jx != i {
                            let m_ji = if unsym {
                                (0..9).map(|k| dfs[jx][k] * sc.ag[i][k]).sum()
                            } else {
                                m
                            };
                            ke[jx * nd + i] += w * m_ji;
                        }
                    }
                }
            }
        }
    }
    if let Some(ke) = ke
        && hex
        && fbar
    {
        for i in 0..nd {
            for jx in 0..nd {
                let v = hex_geo * (sc.d2theta[i * nd + jx] / theta - sc.dtheta[i] * sc.dtheta[jx] / (theta * theta));
                ke[i * nd + jx] += v;
                if pre {
                    sc.ke_pre[i * nd + jx] += v;
                }
            }
        }
    }
    Ok(())
}

/// A Hex8 Gauss point for [`hex_material`]: `dn` the `∇N_a` (`∂_iF = e_k ⊗ ∇N_a`, i = 3a + k),
/// `fv` = F row-major; `g`, `da` = the `∂_ia`, `pi` = the `p_i` and `ssc` = s of the F-bar
/// formulas (module docs), `phi` = φ.
struct HexKin<'a> {
    dn: &'a [f64],
    fv: &'a [f64; 9],
    g: &'a [f64],
    da: &'a [f64],
    pi: &'a [f64],
    ssc: f64,
    phi: f64,
    fbar: bool,
}

/// Adds `c/φ² (∂_iF̄ : 𝔸 : ∂_jF̄ + P : ∂_ijF̄)` of a Hex8 Gauss point to `ke` (row-major n_dof²),
/// without the Gauss-point-independent part of `∂_ija` (added by the caller). With
/// `∂_iF̄ / φ = ∂_iF + ∂_ia F` it is `c [∂_iF:𝔸:∂_jF + ∂_ja (∂_iF:𝔸:F + p_i/φ)
/// + ∂_ia (F:𝔸:∂_jF + p_j/φ) + ∂_ia ∂_ja (F:𝔸:F + s/φ) + s/φ h_ij/3]`, the first term from
/// `T_a[k][(l,s)] = Σ_q ∇N_a[q] 𝔸[(k,q)][(l,s)]` in 3-vector products; without F-bar only the
/// first. `full`: every entry (a non-symmetric 𝔸), otherwise the node blocks b ≥ a mirrored.
fn hex_material(a9: &[[f64; 9]; 9], hk: &HexKin, c: f64, full: bool, ke: &mut [f64]) {
    // fixed sizes: no bounds checks in the loops below
    let dn: &[f64; 24] = hk.dn.try_into().expect("Hex8 gradients");
    let ke: &mut [f64; 576] = ke.try_into().expect("Hex8 tangent");
    // row i = 3a + k of c Bᵀ𝔸: t_i = c Σ_q ∇N_aq 𝔸_(3k+q)(·)
    let mut t = [[0.0; 9]; 24];
    for a in 0..8 {
        let na = [c * dn[3 * a], c * dn[3 * a + 1], c * dn[3 * a + 2]];
        for k in 0..3 {
            let (r0, r1, r2) = (&a9[3 * k], &a9[3 * k + 1], &a9[3 * k + 2]);
            t[3 * a + k] = std::array::from_fn(|col| na[0] * r0[col] + na[1] * r1[col] + na[2] * r2[col]);
        }
    }
    // F-bar: c [∂_ja v_i + ∂_ia w_j + ∂_ia ∂_ja faf + sh h_ij] = ∂_ja v'_i + ∂_ia w'_j + gs_(3a+l) g_(3b+k)
    // with v_i = ∂_iF:𝔸:F + p_i/φ, w_i = F:𝔸:∂_iF + p_i/φ, faf = F:𝔸:F + s/φ, sh = s/(3φ),
    // v' = c (v + faf ∂a/2), w' = c (w + faf ∂a/2), gs = c sh g
    let (mut vp, mut wp, mut gs, mut da, mut g) = ([0.0; 24], [0.0; 24], [0.0; 24], [0.0; 24], [0.0; 24]);
    if hk.fbar {
        let fv = hk.fv;
        da.copy_from_slice(hk.da);
        g.copy_from_slice(hk.g);
        let af: [f64; 9] = std::array::from_fn(|r| (0..9).map(|col| a9[r][col] * fv[col]).sum());
        let fa: [f64; 9] = std::array::from_fn(|col| (0..9).map(|r| fv[r] * a9[r][col]).sum());
        let faf = (0..9).map(|r| fv[r] * af[r]).sum::<f64>() + hk.ssc / hk.phi;
        let sh = hk.ssc / (3.0 * hk.phi);
        for a in 0..8 {
            for k in 0..3 {
                let i = 3 * a + k;
                let pp = hk.pi[i] / hk.phi;
                let half = 0.5 * faf * da[i];
                vp[i] = c * ((0..3).map(|q| dn[3 * a + q] * af[3 * k + q]).sum::<f64>() + pp + half);
                wp[i] = c * ((0..3).map(|q| dn[3 * a + q] * fa[3 * k + q]).sum::<f64>() + pp + half);
                gs[i] = c * sh * g[i];
            }
        }
    }
    for a in 0..8 {
        for b in if full { 0 } else { a }..8 {
            let nb = [dn[3 * b], dn[3 * b + 1], dn[3 * b + 2]];
            for k in 0..3 {
                let i = 3 * a + k;
                let ti = &t[i];
                for l in 0..3 {
                    let j = 3 * b + l;
                    let mut m = ti[3 * l] * nb[0] + ti[3 * l + 1] * nb[1] + ti[3 * l + 2] * nb[2];
                    if hk.fbar {
                        // h_ij = g_(3a+l) g_(3b+k)
                        m += da[j] * vp[i] + da[i] * wp[j] + gs[3 * a + l] * g[3 * b + k];
                    }
                    ke[i * 24 + j] += m;
                    if !full && b != a {
                        ke[j * 24 + i] += m;
                    }
                }
            }
        }
    }
}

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

/// Initial history of an element (`n_gp` zeroed entries).
pub fn zero_history(n_gp: usize) -> Vec<History> {
    vec![[0.0; N_HIST]; n_gp]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::material::*;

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

    fn unit_hex(distort: f64) -> Vec<[f64; 3]> {
        HEX_NODES
            .iter()
            .enumerate()
            .map(|(a, c)| {
                let s = distort * ((a as f64) * 1.7).sin();
                [
                    0.5 * (c[0] + 1.0) + s * 0.1,
                    0.5 * (c[1] + 1.0) - s * 0.05,
                    0.5 * (c[2] + 1.0) + s * 0.07,
                ]
            })
            .collect()
    }

    fn fd_solid(
        kind: ElementKind,
        x: &[[f64; 3]],
        u: &[f64],
        mat: &SolidMaterial,
        form: Formulation,
        hist: &[History],
    ) -> f64 {
        let g = SolidGeom::new(kind, x).unwrap();
        let nd = g.n_dof();
        let mut sc = SolidScratch::default();
        let mut hn = hist.to_vec();
        let mut f0 = vec![0.0; nd];
        let mut k = vec![0.0; nd * nd];
        solid_element(
            &g,
            u,
            mat,
            form,
            hist,
            SolidOut {
                hist_new: &mut hn,
                fe: &mut f0,
                ke: Some(&mut k),
                stress: None,
            },
            &mut sc,
        )
        .unwrap();
        let h = 1e-7;
        let kmax = k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let mut err: f64 = 0.0;
        for j in 0..nd {
            let mut up = u.to_vec();
            let mut um = u.to_vec();
            up[j] += h;
            um[j] -= h;
            let mut fp = vec![0.0; nd];
            let mut fm = vec![0.0; nd];
            solid_element(
                &g,
                &up,
                mat,
                form,
                hist,
                SolidOut {
                    hist_new: &mut hn,
                    fe: &mut fp,
                    ke: None,
                    stress: None,
                },
                &mut sc,
            )
            .unwrap();
            solid_element(
                &g,
                &um,
                mat,
                form,
                hist,
                SolidOut {
                    hist_new: &mut hn,
                    fe: &mut fm,
                    ke: None,
                    stress: None,
                },
                &mut sc,
            )
            .unwrap();
            for i in 0..nd {
                err = err.max(((fp[i] - fm[i]) / (2.0 * h) - k[i * nd + j]).abs() / kmax);
            }
        }
        err
    }

    #[test]
    fn hex_tangent_fd_mooney_fbar() {
        let x = unit_hex(1.0);
        let u: Vec<f64> = (0..24).map(|i| 0.03 * ((i as f64) * 0.9).sin()).collect();
        let mat = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 1000.0));
        let e = fd_solid(ElementKind::Hex8, &x, &u, &mat, Formulation::FBar, &zero_history(8));
        assert!(e < 1e-6, "{e}");
        let e = fd_solid(ElementKind::Hex8, &x, &u, &mat, Formulation::Standard, &zero_history(8));
        assert!(e < 1e-6, "{e}");
    }

    /// Non-associative Drucker–Prager (ψ = 0) and a unit hex's displacements that compress it
    /// in z with shear: yielding on the cone, away from the apex.
    pub(crate) fn non_associative_yielding(x: &[[f64; 3]]) -> (SolidMaterial, Vec<f64>) {
        use crate::material::{DpMatch, DruckerPrager, StrainMeasure};
        let mat = SolidMaterial::DruckerPrager(DruckerPrager {
            young: 22e6,
            poisson: 0.25,
            cohesion: 2e3,
            friction_angle: 30f64.to_radians(),
            dilatancy_angle: 0.0,
            dilation_limit: f64::INFINITY,
            matching: DpMatch::PlaneStrain,
            density: 1.0,
            strain: StrainMeasure::Logarithmic,
        });
        let u: Vec<f64> = (0..24)
            .map(|i| {
                if i % 3 == 2 {
                    -0.02 * x[i / 3][2]
                } else {
                    0.01 * x[i / 3][2] * (1.0 + 0.3 * ((i as f64) * 0.9).sin())
                }
            })
            .collect();
        (mat, u)
    }

    /// Non-associative Drucker–Prager (ψ = 0) in a yielding, compressed element: the whole
    /// non-symmetric element matrix matches finite differences of the internal force.
    #[test]
    fn tangent_fd_non_associative_drucker_prager() {
        let x = unit_hex(1.0);
        let (mat, u) = non_associative_yielding(&x);
        for form in [Formulation::FBar, Formulation::Standard] {
            let e = fd_solid(ElementKind::Hex8, &x, &u, &mat, form, &zero_history(8));
            assert!(e < 1e-6, "{form:?}: {e}");
        }
        let xa = vec![[0.5, 0.0, 0.0], [0.8, 0.05, 0.0], [0.85, 0.3, 0.0], [0.45, 0.25, 0.0]];
        let ua: Vec<f64> = (0..8)
            .map(|i| {
                if i % 2 == 1 {
                    -0.02 * xa[i / 2][1]
                } else {
                    0.004 * ((i as f64) * 1.3).cos()
                }
            })
            .collect();
        let e = fd_solid(
            ElementKind::Quad4Axi,
            &xa,
            &ua,
            &mat,
            Formulation::FBar,
            &zero_history(4),
        );
        assert!(e < 1e-6, "axisymmetric: {e}");
    }

    /// The Hex8 3-vector path (`hex_material`, the cross-product ∂_ijθ) against the general 9-component one:
    /// force, tangent and preconditioner matrix agree to round-off.
    #[test]
    fn hex_fast_path_matches_general() {
        let mr = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 1000.0));
        let x = unit_hex(1.0);
        let u_mr: Vec<f64> = (0..24).map(|i| 0.03 * ((i as f64) * 0.9).sin()).collect();
        let (dp, u_dp) = non_associative_yielding(&x);
        let g = SolidGeom::new(ElementKind::Hex8, &x).unwrap();
        for (mat, u) in [(&mr, &u_mr), (&dp, &u_dp)] {
            for form in [Formulation::FBar, Formulation::Standard] {
                let run = |general: bool| {
                    let mut sc = SolidScratch {
                        general,
                        preconditioner: true,
                        ..Default::default()
                    };
                    let h = zero_history(8);
                    let mut hn = h.clone();
                    let mut f = vec![0.0; 24];
                    let mut k = vec![0.0; 576];
                    solid_element(
                        &g,
                        u,
                        mat,
                        form,
                        &h,
                        SolidOut {
                            hist_new: &mut hn,
                            fe: &mut f,
                            ke: Some(&mut k),
                            stress: None,
                        },
                        &mut sc,
                    )
                    .unwrap();
                    (f, k, sc.ke_pre.clone())
                };
                let (f0, k0, p0) = run(true);
                let (f1, k1, p1) = run(false);
                let rel = |a: &[f64], b: &[f64]| {
                    let m = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
                    a.iter().zip(b).fold(0.0f64, |e, (x, y)| e.max((x - y).abs() / m))
                };
                assert_eq!(p0.len(), p1.len());
                for (e, what) in [
                    (rel(&f0, &f1), "force"),
                    (rel(&k0, &k1), "tangent"),
                    (rel(&p0, &p1), "preconditioner"),
                ] {
                    assert!(e < 1e-12, "{form:?} {what}: {e}");
                }
            }
        }
    }

    #[test]
    fn axi_tangent_fd() {
        let x = vec![[0.5, 0.0, 0.0], [0.8, 0.05, 0.0], [0.85, 0.3, 0.0], [0.45, 0.25, 0.0]];
        let u: Vec<f64> = (0..8).map(|i| 0.02 * ((i as f64) * 1.3).cos()).collect();
        let mat = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.499, 1000.0));
        let e = fd_solid(ElementKind::Quad4Axi, &x, &u, &mat, Formulation::FBar, &zero_history(4));
        assert!(e < 1e-6, "{e}");
    }
}

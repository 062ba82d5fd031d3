//! Solid elements: Hex8 and axisymmetric Quad4.
//!
//! With the deformation gradient `F(u)` linear in the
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
//! [`solid_element`] runs in steps: the kinematics at the Gauss points with the mean dilatation
//! and its derivatives (`gauss_kinematics`), then at every Gauss point the material update at
//! `F̄` (`material_point`), `(P, 𝔸)` by [`first_pk`], and the point's force and tangent on the
//! Hex8 path (`hex8`), the general F-bar path (`fbar_point`) or the standard one
//! (`standard_point`).

mod hex8;

use super::{GP, HEX_NODES, Inverted, QUAD_NODES};
use crate::material::{History, SolidMaterial, first_pk};
use crate::mesh::ElementKind;
use nalgebra::{Matrix2, Matrix3, Matrix6};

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

/// The paths the kernel takes for an element: F-bar or not, a non-symmetric material tangent
/// (`unsym`: the element matrix is then computed whole), the preconditioner's matrix formed
/// beside it (`pre`), the Hex8 3-vector path (`hex`).
#[derive(Clone, Copy)]
struct Paths {
    fbar: bool,
    unsym: bool,
    pre: bool,
    hex: bool,
}

/// One Gauss point of the force and tangent loop: its index `g`, weight `w`, deformation
/// gradient `f`, the F-bar factor `phi` = φ and the mean volume ratio `theta` = θ, and at
/// `F̄ = φ F` the first Piola–Kirchhoff stress `p9` and the first elasticity tensors of the
/// material tangent (`a9`) and of the preconditioner's tangent (`a9_pre`, when formed).
#[derive(Clone, Copy)]
struct GaussPoint<'a> {
    g: usize,
    w: f64,
    f: Matrix3<f64>,
    phi: f64,
    theta: f64,
    p9: &'a [f64; 9],
    a9: &'a [[f64; 9]; 9],
    a9_pre: &'a [[f64; 9]; 9],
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
    let fbar = form == Formulation::FBar;
    let unsym = ke.is_some() && !mat.symmetric_tangent();
    // the preconditioner's matrix beside the whole one
    let pre = unsym && sc.preconditioner;
    // Hex8: `∂_iF = e_k ⊗ ∇N_a` in 3-vector products (∂_ijθ by node-pair cross products, `hex_material`) instead of 9-component ones
    let hex = geom.kind == ElementKind::Hex8 && !sc.general();
    let paths = Paths { fbar, unsym, pre, hex };
    let theta = gauss_kinematics(geom, u, paths, sc)?;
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
        let (s, cv, cv_pre) = material_point(mat, paths, &fb, &hist_old[g], &mut hist_new[g]);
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
        let gp = GaussPoint {
            g,
            w,
            f,
            phi,
            theta,
            p9: &p9,
            a9: &a9,
            a9_pre: &a9_pre,
        };
        if hex {
            hex8::add_point(geom, &gp, paths, sc, fe, ke.as_deref_mut(), &mut hex_geo);
        } else if fbar {
            fbar_point(nd, &gp, paths, sc, fe, ke.as_deref_mut());
        } else {
            standard_point(nd, &gp, paths, sc, fe, ke.as_deref_mut());
        }
    }
    if let Some(ke) = ke
        && hex
        && fbar
    {
        hex8::add_dilatation_term(nd, hex_geo, theta, pre, sc, ke);
    }
    Ok(())
}

/// `F` and `J` at every Gauss point (`fmats`, `jac`; the operators `∂_iF` in `dfs` on the
/// general path) and, for F-bar, the mean volume ratio θ (returned; 0 without F-bar) with its
/// derivatives `∂_iθ` (`dtheta`) and `∂_ijθ` (`d2theta`) and each Gauss point's `g_i` (and
/// `h_ij` on the general path), as in the module docs.
fn gauss_kinematics(geom: &SolidGeom, u: &[f64], paths: Paths, sc: &mut SolidScratch) -> Result<f64, Inverted> {
    let Paths { fbar, hex, .. } = paths;
    let nd = geom.n_dof();
    let ng = geom.n_gp;
    sc.dfs.resize(nd * ng, [0.0; 9]);
    sc.g.resize(nd * ng, 0.0);
    sc.fmats.resize(ng, Matrix3::zeros());
    sc.jac.resize(ng, 0.0);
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
            hex8::dilatation_point(geom, g, &finv, w, j, sc, &mut cross);
            continue;
        }
        general_dilatation_point(g, nd, &finv, w, j, sc);
    }
    if fbar {
        theta /= vol;
        if theta.is_nan() || theta <= 0.0 {
            return Err(Inverted { det: theta });
        }
        if hex {
            hex8::expand_cross(nd, &cross, sc);
        }
        for i in 0..nd {
            sc.dtheta[i] /= vol;
            for jx in i..nd {
                sc.d2theta[i * nd + jx] /= vol;
                sc.d2theta[jx * nd + i] = sc.d2theta[i * nd + jx];
            }
        }
    }
    Ok(theta)
}

/// One Gauss point's `g_i = tr(F⁻¹∂_iF)`, `h_ij = tr(F⁻¹∂_iF F⁻¹∂_jF)` and its terms of
/// `∂_iθ` and `∂_ijθ` (upper triangle), from the 9-component operators `∂_iF`.
fn general_dilatation_point(g: usize, nd: usize, finv: &Matrix3<f64>, w: f64, j: f64, sc: &mut SolidScratch) {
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

/// The material update at a Gauss point (`fb` = F̄): the stress `S` with the tangent the
/// element matrix needs: for GMRES (`pre`) the whole one and the preconditioner's, for a
/// non-symmetric tangent the whole one, else the symmetric one (twice).
fn material_point(
    mat: &SolidMaterial,
    paths: Paths,
    fb: &Matrix3<f64>,
    hist_old: &History,
    hist_new: &mut History,
) -> (Matrix3<f64>, Matrix6<f64>, Matrix6<f64>) {
    let Paths { unsym, pre, .. } = paths;
    // a non-symmetric material tangent makes the element matrix non-symmetric: then it
    // is computed whole, and for GMRES (`pre`) a symmetric one with the preconditioner's
    // tangent beside it
    if pre {
        let (s, [c, c_pre]) = mat.stress_and_preconditioner(fb, hist_old, hist_new);
        (s, c, c_pre)
    } else if unsym {
        let (s, c) = mat.stress_full(fb, hist_old, hist_new);
        (s, c, c)
    } else {
        let (s, c) = mat.stress(fb, hist_old, hist_new);
        (s, c, c)
    }
}

/// A Gauss point's force and tangent on the general F-bar path: `f_i += w P : ∂_iF̄` and
/// `K_ij += w [∂_iF̄ : 𝔸 : ∂_jF̄ + P : ∂_ijF̄]` (module docs), the preconditioner's matrix beside.
fn fbar_point(nd: usize, gp: &GaussPoint, paths: Paths, sc: &mut SolidScratch, fe: &mut [f64], ke: Option<&mut [f64]>) {
    let GaussPoint {
        g,
        w,
        f,
        phi,
        theta,
        p9,
        a9,
        a9_pre,
    } = *gp;
    let Paths { unsym, pre, .. } = paths;
    let dfs = &sc.dfs[g * nd..(g + 1) * nd];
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
    if let Some(ke) = ke {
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
                let geo = phi * (ssc * (sc.da[i] * sc.da[jx] + d2a) + sc.da[jx] * sc.pi[i] + sc.da[i] * sc.pi[jx]);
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
}

/// A Gauss point's force and tangent on the standard path: `f_i += w P : ∂_iF`,
/// `K_ij += w ∂_iF : 𝔸 : ∂_jF`, the preconditioner's matrix beside.
fn standard_point(
    nd: usize,
    gp: &GaussPoint,
    paths: Paths,
    sc: &mut SolidScratch,
    fe: &mut [f64],
    ke: Option<&mut [f64]>,
) {
    let GaussPoint {
        g, w, p9, a9, a9_pre, ..
    } = *gp;
    let Paths { unsym, pre, .. } = paths;
    let dfs = &sc.dfs[g * nd..(g + 1) * nd];
    for i in 0..nd {
        fe[i] += w * (0..9).map(|k| p9[k] * dfs[i][k]).sum::<f64>();
    }
    if let Some(ke) = ke {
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

#[cfg(test)]
pub(crate) mod tests {
    use super::super::zero_history;
    use super::*;
    use crate::material::*;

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

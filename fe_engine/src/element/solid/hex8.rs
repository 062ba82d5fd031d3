//! The Hex8 path of the solid kernel: with `∂_iF = e_k ⊗ ∇N_a` (i = 3a + k) every operator has
//! one nonzero row, so `g_i = (F⁻ᵀ∇N_a)_k`, `h_ij = g_(3a+l) g_(3b+k)` (j = 3b + l), the
//! Gauss-point sums of `∂_ijθ` are node-pair cross products `Σ w J G_a × G_b` (`G_a = F⁻ᵀ∇N_a`)
//! and the tangent is formed from 3-vector products instead of the 9-component `∂_iF̄` of the
//! general path (the F-bar formulas in the [solid module](super) docs).

use super::{GaussPoint, Paths, SolidGeom, SolidScratch};
use nalgebra::Matrix3;

/// A Gauss point's `g_i` and its terms of `∂_iθ` and of the cross sums `cross` (`Σ_g w J
/// (G_a × G_b)` per node pair a < b, index 8a + b) that make `∂_ijθ`.
pub(super) fn dilatation_point(
    geom: &SolidGeom,
    g: usize,
    finv: &Matrix3<f64>,
    w: f64,
    j: f64,
    sc: &mut SolidScratch,
    cross: &mut [[f64; 3]; 64],
) {
    let nd = geom.n_dof();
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
}

/// `∂_ijθ`'s node blocks a < b (upper triangle), before the division by the volume: the skew
/// matrices of the cross sums `c = Σ w J G_a × G_b`.
pub(super) fn expand_cross(nd: usize, cross: &[[f64; 3]; 64], sc: &mut SolidScratch) {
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

/// A Gauss point's force `f_i += w φ (p_i + ∂_ia s)` and (`hex_material`) tangent, with its
/// part of the Gauss-point-independent geometric term `Σ_g w φ s / 3` in `hex_geo`.
pub(super) fn add_point(
    geom: &SolidGeom,
    gp: &GaussPoint,
    paths: Paths,
    sc: &mut SolidScratch,
    fe: &mut [f64],
    ke: Option<&mut [f64]>,
    hex_geo: &mut f64,
) {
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
    let Paths { fbar, unsym, pre, .. } = paths;
    let nd = geom.n_dof();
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
    if let Some(ke) = ke {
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
        hex_material(a9, &hk, w * phi * phi, unsym, ke);
        if pre {
            hex_material(a9_pre, &hk, w * phi * phi, false, &mut sc.ke_pre);
        }
        *hex_geo += w * phi * ssc / 3.0;
    }
}

/// The Gauss-point-independent part of the F-bar geometric term,
/// `hex_geo (∂_ijθ/θ − ∂_iθ∂_jθ/θ²)`, added to `ke` (and to the preconditioner's matrix).
pub(super) fn add_dilatation_term(
    nd: usize,
    hex_geo: f64,
    theta: f64,
    pre: bool,
    sc: &mut SolidScratch,
    ke: &mut [f64],
) {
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

/// A Hex8 Gauss point for [`hex_material`]: `dn` the `∇N_a` (`∂_iF = e_k ⊗ ∇N_a`, i = 3a + k),
/// `fv` = F row-major; `g`, `da` = the `∂_ia`, `pi` = the `p_i` and `ssc` = s of the F-bar
/// formulas (the [solid module](super) docs), `phi` = φ.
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

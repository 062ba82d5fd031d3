//! Node-to-segment penalty contact with friction against a deformable master surface split in
//! triangles.
//!
//! - gap of the slave node `x_s` to the plane of the master triangle `(x₁, x₂, x₃)`:
//!   `g = (x_s − x₁) · n̂`, `n̂ = (x₂ − x₁) × (x₃ − x₁) / |(x₂ − x₁) × (x₃ − x₁)|`, with its exact
//!   gradient `∂g` and Hessian `∂²g` over the 12 coordinates (second-order dual numbers);
//! - normal force `f = ε_N A g ∂g` and tangent `ε_N A (∂g⊗∂g + g ∂²g)` while `g < 0`;
//! - friction on the slip of the slave node relative to the master point at the barycentric
//!   coordinates `λ` of its projection (node weights `(1, −λ₁, −λ₂, −λ₃)`), the return mapping
//!   of the [contact module](super), scattered to the four nodes by the same weights.

use super::{ContactLaw, SlaveState};
use nalgebra::{Matrix3, Vector3};

/// Second-order forward-mode dual number over 12 variables (value, gradient, Hessian),
/// used for the exact derivatives of the node-to-segment gap.
#[derive(Clone, Copy)]
struct Hd {
    v: f64,
    g: [f64; 12],
    h: [[f64; 12]; 12],
}

impl Hd {
    fn var(v: f64, i: usize) -> Self {
        let mut g = [0.0; 12];
        g[i] = 1.0;
        Hd {
            v,
            g,
            h: [[0.0; 12]; 12],
        }
    }
    fn add(&self, o: &Hd) -> Hd {
        let mut r = *self;
        r.v += o.v;
        for i in 0..12 {
            r.g[i] += o.g[i];
            for j in 0..12 {
                r.h[i][j] += o.h[i][j];
            }
        }
        r
    }
    fn sub(&self, o: &Hd) -> Hd {
        let mut r = *self;
        r.v -= o.v;
        for i in 0..12 {
            r.g[i] -= o.g[i];
            for j in 0..12 {
                r.h[i][j] -= o.h[i][j];
            }
        }
        r
    }
    fn mul(&self, o: &Hd) -> Hd {
        let mut r = Hd {
            v: self.v * o.v,
            g: [0.0; 12],
            h: [[0.0; 12]; 12],
        };
        for i in 0..12 {
            r.g[i] = self.g[i] * o.v + self.v * o.g[i];
            for j in 0..12 {
                r.h[i][j] = self.h[i][j] * o.v + self.v * o.h[i][j] + self.g[i] * o.g[j] + o.g[i] * self.g[j];
            }
        }
        r
    }
    /// f(self) for a scalar function with f, f', f''.
    fn chain(&self, f: f64, d1: f64, d2: f64) -> Hd {
        let mut r = Hd {
            v: f,
            g: [0.0; 12],
            h: [[0.0; 12]; 12],
        };
        for i in 0..12 {
            r.g[i] = d1 * self.g[i];
            for j in 0..12 {
                r.h[i][j] = d1 * self.h[i][j] + d2 * self.g[i] * self.g[j];
            }
        }
        r
    }
}

/// Signed distance of `xs` to the plane of triangle `(x1, x2, x3)` (normal by the right-hand
/// rule), with gradient and Hessian over the 12 coordinates `[xs, x1, x2, x3]`.
pub fn triangle_gap(
    xs: &Vector3<f64>,
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
    x3: &Vector3<f64>,
) -> (f64, [f64; 12], [[f64; 12]; 12]) {
    let v = |p: &Vector3<f64>, off: usize| [Hd::var(p[0], off), Hd::var(p[1], off + 1), Hd::var(p[2], off + 2)];
    let s = v(xs, 0);
    let a = v(x1, 3);
    let b = v(x2, 6);
    let c = v(x3, 9);
    let e1 = [b[0].sub(&a[0]), b[1].sub(&a[1]), b[2].sub(&a[2])];
    let e2 = [c[0].sub(&a[0]), c[1].sub(&a[1]), c[2].sub(&a[2])];
    let cr = [
        e1[1].mul(&e2[2]).sub(&e1[2].mul(&e2[1])),
        e1[2].mul(&e2[0]).sub(&e1[0].mul(&e2[2])),
        e1[0].mul(&e2[1]).sub(&e1[1].mul(&e2[0])),
    ];
    let d = [s[0].sub(&a[0]), s[1].sub(&a[1]), s[2].sub(&a[2])];
    let num = d[0].mul(&cr[0]).add(&d[1].mul(&cr[1])).add(&d[2].mul(&cr[2]));
    let nn = cr[0].mul(&cr[0]).add(&cr[1].mul(&cr[1])).add(&cr[2].mul(&cr[2]));
    // 1/sqrt(nn)
    let q = nn.v;
    let inv = nn.chain(q.powf(-0.5), -0.5 * q.powf(-1.5), 0.75 * q.powf(-2.5));
    let g = num.mul(&inv);
    (g.v, g.g, g.h)
}

/// A deformable master surface, split in triangles (quads are cut along a diagonal).
#[derive(Clone, Debug)]
pub struct MasterSurface {
    pub triangles: Vec<[usize; 3]>,
}

impl MasterSurface {
    pub fn from_faces(faces: &[Vec<usize>]) -> Self {
        let mut triangles = Vec::new();
        for f in faces {
            match f.len() {
                3 => triangles.push([f[0], f[1], f[2]]),
                4 => {
                    triangles.push([f[0], f[1], f[2]]);
                    triangles.push([f[0], f[2], f[3]]);
                }
                _ => {}
            }
        }
        Self { triangles }
    }
}

/// Result of a node-to-segment evaluation: nodes `[slave, m1, m2, m3]`, force (12) and
/// tangent (12×12 row-major).
pub struct SegmentContact {
    pub nodes: [usize; 4],
    pub f: [f64; 12],
    pub k: Vec<f64>,
}

/// How far (in barycentric coordinates, a fraction of the triangle's altitude) a slave node's
/// projection may lie outside the master triangle it used last before it changes segment.
/// Without such a hysteresis band a node near an edge of a kinked (plastically indented)
/// master surface flips between the two triangles from one Newton iteration to the next
/// (normal and friction direction jump by the kink) and Newton cycles at a relative residual of
/// ≈ 1e-3 (soil lateral test, SOIL.md). The gap is measured to the extended plane inside the
/// band: an error of ≈ band · altitude · kink angle (≈ 1 mm · 0.05 ≈ 0.05 mm at h = 40 mm).
pub const SEGMENT_KEEP: f64 = 0.03;

/// Finds the master triangle under a slave node: the projection must fall inside (with a
/// small tolerance; within `SEGMENT_KEEP` for the triangle used last, `prefer`) and the gap
/// lie within `[-depth, 0)`; the most "inside" triangle wins.
pub fn closest_triangle(
    xs: &Vector3<f64>,
    tris: &[[usize; 3]],
    pos: &dyn Fn(usize) -> Vector3<f64>,
    candidates: &[usize],
    depth: f64,
    prefer: Option<usize>,
) -> Option<(usize, f64, [f64; 3])> {
    let mut best: Option<(usize, f64, [f64; 3])> = None;
    let mut best_score = f64::NEG_INFINITY;
    let pref: Vec<usize> = prefer.into_iter().collect();
    for (pass, list) in [&pref[..], candidates].into_iter().enumerate() {
        if pass == 1 && best.is_some() {
            break;
        }
        for &ti in list {
            let t = tris[ti];
            let (x1, x2, x3) = (pos(t[0]), pos(t[1]), pos(t[2]));
            let e1 = x2 - x1;
            let e2 = x3 - x1;
            let n = e1.cross(&e2);
            let nn = n.norm();
            if nn == 0.0 {
                continue;
            }
            let n = n / nn;
            let d = xs - x1;
            let g = d.dot(&n);
            if g >= 0.0 || g < -depth {
                continue;
            }
            let p = d - n * g;
            let (a11, a12, a22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
            let (b1, b2) = (p.dot(&e1), p.dot(&e2));
            let det = a11 * a22 - a12 * a12;
            let l2 = (a22 * b1 - a12 * b2) / det;
            let l3 = (a11 * b2 - a12 * b1) / det;
            let l1 = 1.0 - l2 - l3;
            let score = l1.min(l2).min(l3);
            let band = if pass == 0 { SEGMENT_KEEP } else { 1e-3 };
            if score >= -band && score > best_score {
                best_score = score;
                best = Some((ti, g, [l1, l2, l3]));
            }
        }
    }
    best
}

/// A slave node's closest point on a master triangle: the slave node, the triangle's nodes and
/// the point's barycentric coordinates.
#[derive(Clone, Copy, Debug)]
pub struct SegmentPoint {
    pub slave: usize,
    pub tri: [usize; 3],
    pub bary: [f64; 3],
}

/// Node-to-segment penalty contact with friction for one slave node on its closest `point` of
/// a master triangle. `pos`/`pos_old`: current and converged node positions.
pub fn node_segment(
    point: SegmentPoint,
    law: &ContactLaw,
    area: f64,
    pos: &dyn Fn(usize) -> Vector3<f64>,
    pos_old: &dyn Fn(usize) -> Vector3<f64>,
    st: &mut SlaveState,
) -> Option<SegmentContact> {
    let SegmentPoint { slave, tri, bary } = point;
    let xs = pos(slave);
    let (g, dg, hg) = triangle_gap(&xs, &pos(tri[0]), &pos(tri[1]), &pos(tri[2]));
    if g >= 0.0 {
        st.active = false;
        st.pressure = 0.0;
        st.trial = [0.0; 3];
        return None;
    }
    let eps = law.penalty_normal * area;
    let mut f = [0.0; 12];
    let mut k = vec![0.0; 144];
    for i in 0..12 {
        f[i] = eps * g * dg[i];
        for j in 0..12 {
            k[i * 12 + j] = eps * (dg[i] * dg[j] + g * hg[i][j]);
        }
    }
    let pn = -law.penalty_normal * g;
    st.active = true;
    st.pressure = pn;
    let nrm = Vector3::new(dg[0], dg[1], dg[2]).normalize();
    st.normal = [nrm[0], nrm[1], nrm[2]];
    if law.friction > 0.0 && law.penalty_tangent > 0.0 {
        let n = nrm;
        let p = Matrix3::identity() - n * n.transpose();
        let wts = [1.0, -bary[0], -bary[1], -bary[2]];
        let nodes = [slave, tri[0], tri[1], tri[2]];
        let mut rel = Vector3::zeros();
        for (w, &nd) in wts.iter().zip(&nodes) {
            rel += (pos(nd) - pos_old(nd)) * *w;
        }
        let ttr = p * Vector3::from(st.traction) + p * rel * law.penalty_tangent;
        let lim = law.friction * pn;
        let tnorm = ttr.norm();
        let (t, kt) = if tnorm <= lim {
            st.sliding = false;
            (ttr, p * law.penalty_tangent)
        } else {
            st.sliding = true;
            let th = ttr / tnorm;
            (
                th * lim,
                (p - th * th.transpose()) * (law.penalty_tangent * lim / tnorm),
            )
        };
        st.trial = [t[0], t[1], t[2]];
        for a in 0..4 {
            for i in 0..3 {
                f[3 * a + i] += wts[a] * area * t[i];
                for b in 0..4 {
                    for j in 0..3 {
                        k[(3 * a + i) * 12 + 3 * b + j] += wts[a] * wts[b] * area * kt[(i, j)];
                    }
                }
            }
        }
    } else {
        st.trial = [0.0; 3];
    }
    Some(SegmentContact {
        nodes: [slave, tri[0], tri[1], tri[2]],
        f,
        k,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_gap_derivatives_match_fd() {
        let p = [
            Vector3::new(0.3, 0.2, -0.05),
            Vector3::new(0.0, 0.0, 0.01),
            Vector3::new(1.0, 0.1, 0.0),
            Vector3::new(0.1, 0.9, 0.03),
        ];
        let (g0, dg, hg) = triangle_gap(&p[0], &p[1], &p[2], &p[3]);
        assert!(g0 < 0.0);
        let h = 1e-6;
        for j in 0..12 {
            let mut pp = p;
            let mut pm = p;
            pp[j / 3][j % 3] += h;
            pm[j / 3][j % 3] -= h;
            let (gp, dgp, _) = triangle_gap(&pp[0], &pp[1], &pp[2], &pp[3]);
            let (gm, dgm, _) = triangle_gap(&pm[0], &pm[1], &pm[2], &pm[3]);
            assert!(((gp - gm) / (2.0 * h) - dg[j]).abs() < 1e-8);
            for i in 0..12 {
                assert!(((dgp[i] - dgm[i]) / (2.0 * h) - hg[i][j]).abs() < 1e-6, "{i} {j}");
            }
        }
    }
}

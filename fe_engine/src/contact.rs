//! Contact: penalty node-to-surface against analytic rigid surfaces (plane, cylinder/drum,
//! both movable), and node-to-segment against a deformable surface; regularized Coulomb
//! friction.
//!
//! **Normal law** (penalty, per slave node of tributary area `A`): with the signed gap `g`
//! (negative in penetration), the contact energy is `Π = ½ ε_N A ⟨−g⟩²`, so the node gets
//! the force `−ε_N A g n` and the tangent `ε_N A (n⊗n + g ∂²g)`, the exact Hessian
//! (symmetric). `ε_N` is a pressure per unit penetration [Pa/m].
//!
//! **Friction** (elastic-slip regularization of Coulomb, return mapping, per time increment):
//! the tangential slip increment since the last converged state is
//! `Δs = P [(x − xₙ) − (motion of the surface material point under the node)]`,
//! `P = I − n⊗n`; trial traction `t* = P tₙ + ε_T Δs`; stick if `|t*| ≤ μ p_N`
//! (`p_N = ε_N ⟨−g⟩`), else slip with `t = μ p_N t*/|t*|`. The node carries `A t`
//! (internal-force sign). Tangent: `ε_T A P` in stick (exact for a plane), and the symmetric
//! part `ε_T A (μ p_N/|t*|)(P − t̂⊗t̂)` in slip — the non-symmetric coupling `μ ε_N t̂⊗n` is
//! dropped to keep the system symmetric (Newton then converges linearly while slipping).

use nalgebra::{Matrix3, Vector3};

/// An analytic rigid surface.
#[derive(Clone, Debug, PartialEq)]
pub enum RigidSurface {
    /// Plane through `point + velocity·t` with unit `normal` pointing to the allowed side.
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
        velocity: [f64; 3],
    },
    /// Cylinder (a drum): axis through `center + velocity·t` along unit `axis`, radius
    /// `radius`; `outside = true` keeps nodes outside (a drum under a tire), `false` inside.
    /// `omega` is the spin about `axis` [rad/s] that moves the surface material (friction).
    Cylinder {
        center: [f64; 3],
        axis: [f64; 3],
        radius: f64,
        velocity: [f64; 3],
        omega: f64,
        outside: bool,
    },
}

impl RigidSurface {
    /// Gap `g`, unit normal `n` (pointing to the allowed side) and Hessian `∂²g/∂x²` at `x`, time `t`.
    pub fn gap(&self, x: &Vector3<f64>, t: f64) -> (f64, Vector3<f64>, Matrix3<f64>) {
        match self {
            RigidSurface::Plane {
                point,
                normal,
                velocity,
            } => {
                let n = Vector3::from(*normal).normalize();
                let p = Vector3::from(*point) + Vector3::from(*velocity) * t;
                ((x - p).dot(&n), n, Matrix3::zeros())
            }
            RigidSurface::Cylinder {
                center,
                axis,
                radius,
                velocity,
                outside,
                ..
            } => {
                let a = Vector3::from(*axis).normalize();
                let c = Vector3::from(*center) + Vector3::from(*velocity) * t;
                let d = x - c;
                let dp = d - a * a.dot(&d);
                let rho = dp.norm().max(1e-300);
                let e = dp / rho;
                let h = (Matrix3::identity() - a * a.transpose() - e * e.transpose()) / rho;
                if *outside {
                    (rho - radius, e, h)
                } else {
                    (radius - rho, -e, -h)
                }
            }
        }
    }

    /// Displacement over `[t0, t1]` of the surface material point located at `x0` at `t0`.
    pub fn material_motion(&self, x0: &Vector3<f64>, t0: f64, t1: f64) -> Vector3<f64> {
        match self {
            RigidSurface::Plane { velocity, .. } => Vector3::from(*velocity) * (t1 - t0),
            RigidSurface::Cylinder {
                center,
                axis,
                velocity,
                omega,
                ..
            } => {
                let a = Vector3::from(*axis).normalize();
                let c0 = Vector3::from(*center) + Vector3::from(*velocity) * t0;
                let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(a), omega * (t1 - t0));
                Vector3::from(*velocity) * (t1 - t0) + (rot * (x0 - c0) - (x0 - c0))
            }
        }
    }
}

/// Penalty and friction parameters of a contact pair.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactLaw {
    /// Normal penalty ε_N [Pa/m] (pressure per unit penetration).
    pub penalty_normal: f64,
    /// Tangential penalty ε_T [Pa/m] (shear traction per unit elastic slip).
    pub penalty_tangent: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

/// State of one slave node (committed and trial tangential traction).
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct SlaveState {
    pub traction: [f64; 3],
    pub trial: [f64; 3],
    /// Normal pressure `p_N` of the last evaluation.
    pub pressure: f64,
    pub active: bool,
    pub sliding: bool,
    /// Master triangle used last (node-to-segment): kept while the node stays over it, which
    /// avoids flip-flopping between the two sides of an edge of a non-flat master surface.
    pub segment: Option<usize>,
    /// Contact normal of the last evaluation (towards the slave side).
    pub normal: [f64; 3],
    /// Open/closed switches of the node within the current increment (reset by the solver at
    /// the start of every increment), see [`CHATTER_SWITCHES`].
    pub switches: u32,
}

/// A rigid-surface slave node that has switched between open and closed this many times within
/// an increment gets the exact slip tangent (the coupling `∂t/∂x ∋ −μ ε_N t̂⊗n` that the
/// symmetric slip tangent drops, added to the solve as a rank-one correction). Without it, a
/// node at the edge of the patch that slides when closed flips open/closed from one Newton
/// iteration to the next: closed, the linearization keeps its friction force constant and
/// the step lifts it off; open, it falls back in (a 2- or 6-cycle at a relative residual of
/// 1e-3–1e-2 until the increment is cut back). Only the iteration matrix changes: the
/// converged state satisfies the same residual.
pub const CHATTER_SWITCHES: u32 = 3;

/// Result of one node-to-rigid-surface evaluation.
pub struct NodeContact {
    /// Force on the node (internal-force sign: residual contribution).
    pub f: Vector3<f64>,
    /// Tangent (∂f/∂x), symmetric.
    pub k: Matrix3<f64>,
    /// While sliding: the dropped non-symmetric part of the exact tangent, `a ⊗ n`
    /// (`a = −μ ε_N A t̂`, `n` the normal), as `(a, n)`.
    pub slip_coupling: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// Where a slave node is: `x` its current position at time `t`, `x_old` its position at the
/// last converged time `t_old`.
#[derive(Clone, Copy, Debug)]
pub struct NodeMotion<'a> {
    pub x: &'a Vector3<f64>,
    pub x_old: &'a Vector3<f64>,
    pub t: f64,
    pub t_old: f64,
}

/// Evaluates a slave node of area `area` moving by `motion` against a rigid surface.
pub fn node_rigid(
    surf: &RigidSurface,
    law: &ContactLaw,
    area: f64,
    motion: NodeMotion,
    st: &mut SlaveState,
) -> Option<NodeContact> {
    let NodeMotion { x, x_old, t, t_old } = motion;
    let (g, n, h) = surf.gap(x, t);
    let tn = Vector3::from(st.traction);
    node_law(
        law,
        area,
        Gap { g, n: &n, h: &h },
        st,
        |p| p * ((x - x_old) - surf.material_motion(x_old, t_old, t)),
        &tn,
    )
    .map(|(nc, _)| nc)
}

/// A sliding node's traction direction `t̂` and return-mapping ratio `μ p_N / |t*|`.
type Sliding = (Vector3<f64>, f64);

/// The motion of a steady-transport surface's material: `(t, x, dθ) ↦ displacement`.
pub type SurfaceMotion = std::sync::Arc<dyn Fn(f64, &Vector3<f64>, f64) -> Vector3<f64> + Send + Sync>;

/// Where a point of a streamline sits between two of its nodes: (slave index, weight) twice
/// (a node itself: the second weight 0).
type Between = [(usize, f64); 2];

/// A stick run of a streamline: its anchor, the tangent basis of the coupling, and its
/// sticking members (slave index, projector `P`).
struct StickRun {
    anchor: Between,
    basis: [Vector3<f64>; 2],
    members: Vec<(usize, Matrix3<f64>)>,
}

/// A slave node's gap `g` to a rigid surface, the surface normal `n` and the gap's Hessian `h`.
struct Gap<'a> {
    g: f64,
    n: &'a Vector3<f64>,
    h: &'a Matrix3<f64>,
}

/// The contact law of one slave node with gap `g` (normal `n`, gap Hessian `h`): the normal
/// penalty and the friction return mapping from the upstream traction `tn` with the slip
/// increment `slip(P)` (already projected by `P = I − n⊗n`). Also returns, for a sliding
/// node, the traction's direction `t̂` and the ratio `μ p_N / |t*|` of the return mapping
/// (`None`: the node sticks).
fn node_law(
    law: &ContactLaw,
    area: f64,
    gap: Gap,
    st: &mut SlaveState,
    slip: impl FnOnce(&Matrix3<f64>) -> Vector3<f64>,
    tn: &Vector3<f64>,
) -> Option<(NodeContact, Option<Sliding>)> {
    let Gap { g, n, h } = gap;
    if st.active != (g < 0.0) {
        st.switches += 1;
    }
    if g >= 0.0 {
        st.active = false;
        st.sliding = false;
        st.pressure = 0.0;
        st.trial = [0.0; 3];
        return None;
    }
    let eps = law.penalty_normal * area;
    let mut f = n * (eps * g);
    let mut k = (n * n.transpose() + h * g) * eps;
    let pn = -law.penalty_normal * g;
    st.active = true;
    st.pressure = pn;
    st.normal = [n[0], n[1], n[2]];
    let mut slip_coupling = None;
    let mut sliding = None;
    if law.friction > 0.0 && law.penalty_tangent > 0.0 {
        let p = Matrix3::identity() - n * n.transpose();
        let ds = slip(&p);
        let ttr = p * tn + ds * law.penalty_tangent;
        let lim = law.friction * pn;
        let tnorm = ttr.norm();
        if tnorm <= lim {
            st.sliding = false;
            st.trial = [ttr[0], ttr[1], ttr[2]];
            f += ttr * area;
            k += p * (law.penalty_tangent * area);
        } else {
            st.sliding = true;
            let that = ttr / tnorm;
            let t = that * lim;
            st.trial = [t[0], t[1], t[2]];
            f += t * area;
            k += (p - that * that.transpose()) * (law.penalty_tangent * area * lim / tnorm);
            slip_coupling = Some((that * (-law.friction * law.penalty_normal * area), *n));
            sliding = Some((that, lim / tnorm));
        }
    } else {
        st.trial = [0.0; 3];
    }
    Some((NodeContact { f, k, slip_coupling }, sliding))
}

/// Steady-state transport of a rigid-surface contact (steady rolling in the axle frame, as
/// Abaqus's *STEADY STATE TRANSPORT does it for a rate-independent elastic tire): the mesh
/// stays put, the tire's material flows through it along the hoop streamlines while the tire
/// turns, and the surface material moves under it. A material point's friction traction is
/// then not history in time but history along its streamline: marching in the direction of
/// the flow, the return mapping of [`node_rigid`] takes the upstream node's traction as the
/// committed one and, as the slip increment, the material's motion from the upstream node
/// minus the surface's motion while the tire turns by the angle between them,
/// `Δs = P [(x_k − x_{k−1}) − m(x_{k−1}, Δθ_k)]`. A point touches down between an open and a
/// closed node (`touch_down`: a tangential approach) with zero traction. In stick the traction telescopes to
/// `t_k = ε_T P (x_k − x_a − m)` with `x_a` the touch-down point (or the last sliding node),
/// so the tangent couples every sticking node to that anchor: one rank-one term per
/// tangential direction and stick run, `−ε_T A_k P_k t̂ ⊗ t̂` summed over the run
/// ([`SteadyCoupling`]), which the solver applies by Woodbury. Inertia (centrifugal,
/// Coriolis) is neglected, as in the quasi-static Lagrangian rolling.
#[derive(Clone)]
pub struct SteadyTransport {
    /// Streamlines: slave-node indices in the order the material passes them, each with the
    /// tire's rotation angle from the previous entry to it [rad] (the first entry's is unused:
    /// a line starts away from the contact).
    pub lines: Vec<Vec<(usize, f64)>>,
    /// Displacement of the surface material at `x` while the tire turns by `dθ`, at time
    /// `t`: `motion(t, x, dθ)` (the road: its velocity times `dθ / Ω`); time ramps a change
    /// of the kinematics (slip) so that the solver can cut an increment back.
    pub motion: SurfaceMotion,
    /// Scale of the friction coefficient at time `t` (1: the pair's law): a continuation from
    /// a state whose tractions are not steady ones (the pressed tire) through nearly
    /// frictionless sliding, where Newton's first iterates would otherwise switch most of the
    /// patch between stick and slip at once.
    pub friction: std::sync::Arc<dyn Fn(f64) -> f64 + Send + Sync>,
}

impl std::fmt::Debug for SteadyTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SteadyTransport({} streamlines)", self.lines.len())
    }
}

/// One rank-one term of the steady-transport tangent: `∂f/∂x ∋ u ⊗ v`, `u` over the sticking
/// nodes of a run, `v` over its anchor (the touch-down point's two nodes, or a sliding node),
/// as (slave index, 3-vector) pairs.
#[derive(Clone, Debug, Default)]
pub struct SteadyCoupling {
    pub u: Vec<(usize, Vector3<f64>)>,
    pub v: Vec<(usize, Vector3<f64>)>,
}

/// The contact pair a streamline belongs to ([`steady_line`]): its rigid surface, law, steady
/// transport and slave areas.
#[derive(Clone, Copy)]
pub struct SteadyPair<'a> {
    pub surf: &'a RigidSurface,
    pub law: &'a ContactLaw,
    pub transport: &'a SteadyTransport,
    pub areas: &'a [f64],
}

/// Evaluates one streamline of a steady-transport contact at the positions `pos(k)` (slave
/// index `k`) and time `t`: the nodes in contact with their force and local tangent go to
/// `out`, the anchor couplings to `couplings` (see [`SteadyTransport`]).
pub fn steady_line(
    pair: SteadyPair,
    line: &[(usize, f64)],
    pos: &dyn Fn(usize) -> Vector3<f64>,
    t: f64,
    states: &mut [SlaveState],
    out: &mut Vec<(usize, NodeContact)>,
    couplings: &mut Vec<SteadyCoupling>,
) {
    let SteadyPair {
        surf,
        law,
        transport,
        areas,
    } = pair;
    // the previous node of the line: slave index, position, gap, closed
    let mut prev: Option<(usize, Vector3<f64>, f64, bool)> = None;
    // the gap of the node before `prev` and the angle between them (the approach's curvature)
    let mut prev2: Option<(f64, f64)> = None;
    let mut upstream = Vector3::zeros();
    // the current stick run: anchor (slave index, weight), its tangent basis, its members
    let mut run: Option<StickRun> = None;
    let law = &ContactLaw {
        friction: law.friction * (transport.friction)(t),
        ..law.clone()
    };
    let eps_t = law.penalty_tangent;
    let flush = |run: &mut Option<StickRun>, couplings: &mut Vec<SteadyCoupling>| {
        if let Some(StickRun { anchor, basis, members }) = run.take()
            && !members.is_empty()
            && eps_t > 0.0
        {
            for d in basis {
                let u = members
                    .iter()
                    .map(|(k, p)| (*k, p * d * (-eps_t * areas[*k])))
                    .collect();
                let v = anchor
                    .iter()
                    .filter(|(_, w)| *w != 0.0)
                    .map(|&(k, w)| (k, d * w))
                    .collect();
                couplings.push(SteadyCoupling { u, v });
            }
        }
    };
    for &(k, dth) in line {
        let x = pos(k);
        let (g, n, h) = surf.gap(&x, t);
        // where the material comes from: the upstream node if it was closed, else the
        // touch-down point between the open upstream node and this one
        // (`upstream_node`: the point the slip is counted from, `None` for a first node)
        let (from, dth_from, anchor, upstream_node): (_, _, Option<Between>, Option<Between>) = match prev {
            Some((kp, xp, _, true)) => (xp, dth, None, Some([(kp, 1.0), (k, 0.0)])),
            Some((kp, xp, gp, false)) if g < 0.0 => {
                let f = touch_down(gp, g, prev2, dth);
                let w = [(kp, 1.0 - f), (k, f)];
                (xp + (x - xp) * f, (1.0 - f) * dth, Some(w), Some(w))
            }
            _ => (x, 0.0, Some([(k, 1.0), (k, 0.0)]), None),
        };
        let tn = if anchor.is_some() { Vector3::zeros() } else { upstream };
        let slip = |p: &Matrix3<f64>| p * ((x - from) - (transport.motion)(t, &from, dth_from));
        match node_law(law, areas[k], Gap { g, n: &n, h: &h }, &mut states[k], slip, &tn) {
            None => {
                flush(&mut run, couplings);
                upstream = Vector3::zeros();
            }
            Some((nc, sliding)) => {
                let p = Matrix3::identity() - n * n.transpose();
                if let Some(a) = anchor {
                    flush(&mut run, couplings);
                    run = Some(StickRun {
                        anchor: a,
                        basis: tangent_basis(&n),
                        members: Vec::new(),
                    });
                }
                match sliding {
                    None => {
                        if let Some(r) = run.as_mut() {
                            r.members.push((k, p));
                        }
                    }
                    Some((that, ratio)) => {
                        // a sliding node anchors the stick run behind it; its own traction
                        // turns with the slip from the upstream point: `∂f/∂x_from` =
                        // `−A ε_T (μ p/|t*|) ŝ ⊗ ŝ`, `ŝ = n × t̂` (rank one)
                        flush(&mut run, couplings);
                        run = Some(StickRun {
                            anchor: [(k, 1.0), (k, 0.0)],
                            basis: tangent_basis(&n),
                            members: Vec::new(),
                        });
                        let sh = n.cross(&that);
                        if let Some(up) = upstream_node
                            && eps_t > 0.0
                        {
                            couplings.push(SteadyCoupling {
                                u: vec![(k, sh * (-areas[k] * eps_t * ratio))],
                                v: up
                                    .iter()
                                    .filter(|(_, w)| *w != 0.0)
                                    .map(|&(j, w)| (j, sh * w))
                                    .collect(),
                            });
                        }
                    }
                }
                upstream = Vector3::from(states[k].trial);
                out.push((k, nc));
            }
        }
        prev2 = prev.map(|(_, _, gp, _)| (gp, dth));
        prev = Some((k, x, g, g < 0.0));
    }
    flush(&mut run, couplings);
}

/// Where between an open node (gap `gp` > 0) and the closed one after it (gap `g` < 0, at the
/// angle `dth` from it) the material touches down, as a fraction of the way. The tread
/// meets the surface tangentially (a smooth profile), so the gap closes like `c d²` in the
/// distance `d` to the touch-down point: through the open node and the one before it
/// (`prev2`: its gap and the angle between them) `√g` is linear in the angle, and its root is
/// the touch-down point; the linear root of the two gaps, which puts it too late on a convex
/// approach, is the upper bound (and the rule when the gap does not fall towards the node).
/// Why it matters: the stick traction of the whole run is counted from this point, and a
/// touch-down error of `δ` offsets it by the slip times `δ`. Mesh study (Quick section, drum,
/// 18.911 kN, hoop spacing 5° / 2.5° / 1.25°): kk 256 / 242 / 249 kN with this rule, 204 / 220 /
/// 243 with the linear root, 302 / 285 / 253 with the touch-down at the open node.
fn touch_down(gp: f64, g: f64, prev2: Option<(f64, f64)>, dth: f64) -> f64 {
    let lin = (gp / (gp - g)).clamp(0.0, 1.0);
    match prev2 {
        Some((g2, h2)) if g2 > gp && gp > 0.0 && dth > 0.0 => {
            let d = h2 * gp.sqrt() / (g2.sqrt() - gp.sqrt());
            (d / dth).clamp(0.0, 1.0).min(lin)
        }
        _ => lin,
    }
}

/// Two unit vectors orthogonal to `n` and to each other.
fn tangent_basis(n: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let a = if n[0].abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = (a - n * n.dot(&a)).normalize();
    [t1, n.cross(&t1)]
}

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

/// Uniform grid of triangle bounding boxes for the node-to-segment search.
pub(crate) struct TriGrid {
    h: f64,
    cells: std::collections::HashMap<(i64, i64, i64), Vec<usize>>,
}

impl TriGrid {
    pub(crate) fn new(tris: &[[usize; 3]], pos: &dyn Fn(usize) -> Vector3<f64>) -> Self {
        let mut h: f64 = 0.0;
        for t in tris {
            let (a, b, c) = (pos(t[0]), pos(t[1]), pos(t[2]));
            h = h.max((b - a).norm()).max((c - a).norm()).max((c - b).norm());
        }
        let h = h.max(1e-12);
        let mut cells: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = std::collections::HashMap::new();
        for (i, t) in tris.iter().enumerate() {
            let ps = [pos(t[0]), pos(t[1]), pos(t[2])];
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in &ps {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let c = |v: f64| (v / h).floor() as i64;
            for x in c(lo[0])..=c(hi[0]) {
                for y in c(lo[1])..=c(hi[1]) {
                    for z in c(lo[2])..=c(hi[2]) {
                        cells.entry((x, y, z)).or_default().push(i);
                    }
                }
            }
        }
        TriGrid { h, cells }
    }

    pub(crate) fn candidates(&self, x: &Vector3<f64>) -> Vec<usize> {
        let c = |v: f64| (v / self.h).floor() as i64;
        let (cx, cy, cz) = (c(x[0]), c(x[1]), c(x[2]));
        let mut v = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(l) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) {
                        v.extend_from_slice(l);
                    }
                }
            }
        }
        v.sort_unstable();
        v.dedup();
        v
    }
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

    /// A straight streamline of `n` nodes on the plane z = 0, flowing towards −x at spacing
    /// `r dθ`; the first node is `lift` above the plane, the others penetrate by `pen`, with
    /// small lateral offsets `v`. The surface moves by `(−r, w_y, 0)` per radian (free rolling
    /// plus a lateral slip `w_y / r`).
    fn steady_fixture(pen: f64, w_y: f64) -> (RigidSurface, ContactLaw, SteadyTransport, Vec<Vector3<f64>>, Vec<f64>) {
        let (r, dth, n) = (0.5, 0.05, 7);
        let surf = RigidSurface::Plane {
            point: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            velocity: [0.0; 3],
        };
        let law = ContactLaw {
            penalty_normal: 1e9,
            penalty_tangent: 1e8,
            friction: 0.8,
        };
        let tr = SteadyTransport {
            lines: vec![(0..n).map(|k| (k, dth)).collect()],
            motion: std::sync::Arc::new(move |_t, _x, d| Vector3::new(-r * d, w_y * d, 0.0)),
            friction: std::sync::Arc::new(|_| 1.0),
        };
        let xs = (0..n)
            .map(|k| {
                Vector3::new(
                    -(k as f64) * r * dth,
                    1e-6 * ((k * 7 % 5) as f64 - 2.0),
                    if k == 0 { 3.0 * pen } else { -pen },
                )
            })
            .collect();
        (surf, law, tr, xs, vec![1e-3; n])
    }

    fn steady_eval(
        f: &(RigidSurface, ContactLaw, SteadyTransport, Vec<Vector3<f64>>, Vec<f64>),
        xs: &[Vector3<f64>],
    ) -> (Vec<(usize, NodeContact)>, Vec<SteadyCoupling>, Vec<SlaveState>) {
        let (surf, law, tr, _, areas) = f;
        let mut states = vec![SlaveState::default(); xs.len()];
        let (mut out, mut cp) = (Vec::new(), Vec::new());
        steady_line(
            SteadyPair {
                surf,
                law,
                transport: tr,
                areas,
            },
            &tr.lines[0],
            &|k| xs[k],
            0.0,
            &mut states,
            &mut out,
            &mut cp,
        );
        (out, cp, states)
    }

    /// The touch-down point of a tangential approach `g = c d²` is found exactly from the two
    /// open nodes before it, never later than the linear root, and the linear root is the rule
    /// without a second open node.
    #[test]
    fn touch_down_of_a_tangential_approach() {
        let (c, h, td) = (3.0, 0.05, 0.7);
        // nodes at s = 0, h, 2h; touch-down at s = h + td h; the closed node penetrates a little
        let gap = |s: f64| c * (h * (1.0 + td) - s).powi(2);
        let f = touch_down(gap(h), -1e-6, Some((gap(0.0), h)), h);
        assert!((f - td).abs() < 1e-9, "{f}");
        let lin = gap(h) / (gap(h) + 1e-6);
        assert!(lin > f);
        assert_eq!(touch_down(gap(h), -1e-6, None, h), lin);
        // a gap that does not fall towards the contact: the linear root
        assert_eq!(touch_down(gap(h), -1e-6, Some((0.5 * gap(h), h)), h), lin);
    }

    /// In stick on a plane the steady traction is the brush model's: the tangential
    /// stiffness times the slip accumulated since the touch-down point (linear in the gaps
    /// between the open first node and the second), `t_y(k) = ε_T (v_k − v_td − w_y θ_k)`.
    #[test]
    fn steady_stick_traction_is_the_accumulated_slip() {
        let (pen, w_y) = (1e-4, 1e-4);
        let f = steady_fixture(pen, w_y);
        let xs = f.3.clone();
        let (out, _, states) = steady_eval(&f, &xs);
        assert_eq!(out.len(), xs.len() - 1, "every node but the first is closed");
        // touch-down at a quarter of the way from node 0 to node 1 (gaps 3 pen and −pen)
        let frac = 0.75;
        let td = xs[0] + (xs[1] - xs[0]) * frac;
        for k in 1..xs.len() {
            let theta = (k as f64 - frac) * 0.05;
            let want = 1e8 * ((xs[k][1] - td[1]) - w_y * theta);
            let got = states[k].trial[1];
            assert!(!states[k].sliding);
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "node {k}: t_y {got} vs {want}"
            );
            // the longitudinal slip is zero: free rolling at the nodes' spacing
            assert!(states[k].trial[0].abs() < 1e-6 * want.abs().max(1.0));
        }
        // the Coulomb limit caps the traction where the accumulated slip is large
        let f2 = steady_fixture(pen, 0.1);
        let (_, _, st2) = steady_eval(&f2, &xs);
        let last = xs.len() - 1;
        assert!(st2[last].sliding);
        let t = Vector3::from(st2[last].trial).norm();
        assert!((t - 0.8 * 1e9 * pen).abs() < 1e-9 * t, "sliding traction {t} at μ p");
    }

    /// The tangent (local blocks plus the anchor couplings, u ⊗ v) is the derivative of the
    /// forces with respect to the tangential coordinates: exact in stick on a plane, and
    /// behind a sliding node for the nodes that stick (the sliding node's own traction
    /// direction is the symmetric slip tangent's: checked in stick only).
    #[test]
    fn steady_tangent_matches_finite_differences_in_stick() {
        let f = steady_fixture(1e-4, 1e-4);
        let xs = f.3.clone();
        let n = xs.len();
        let force = |xs: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
            let (out, _, _) = steady_eval(&f, xs);
            let mut fv = vec![Vector3::zeros(); n];
            for (k, nc) in out {
                fv[k] = nc.f;
            }
            fv
        };
        let (out, cp, _) = steady_eval(&f, &xs);
        let h = 1e-9;
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for j in 0..n {
            for d in 0..2 {
                let (mut xp, mut xm) = (xs.clone(), xs.clone());
                xp[j][d] += h;
                xm[j][d] -= h;
                let (fp, fm) = (force(&xp), force(&xm));
                for i in 0..n {
                    let fd = (fp[i] - fm[i]) / (2.0 * h);
                    // analytic column: local block if i == j, plus Σ u_i (v_j · e_d)
                    let mut col = Vector3::zeros();
                    for (k, nc) in &out {
                        if *k == i && i == j {
                            col += nc.k.column(d);
                        }
                    }
                    for c in &cp {
                        let vj: f64 = c.v.iter().filter(|(k, _)| *k == j).map(|(_, v)| v[d]).sum();
                        for (k, u) in &c.u {
                            if *k == i {
                                col += u * vj;
                            }
                        }
                    }
                    worst = worst.max((fd - col).norm());
                    scale = scale.max(col.norm());
                }
            }
        }
        assert!(scale > 1e4, "the tangent is not trivial: {scale}");
        assert!(
            worst <= 1e-5 * scale,
            "tangent vs finite differences: {worst} of {scale}"
        );
    }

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

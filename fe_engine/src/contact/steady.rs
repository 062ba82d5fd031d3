//! Steady-state transport of a rigid-surface contact: steady rolling in the axle frame, the
//! friction history marched along the material's streamlines instead of in time.
//!
//! Marching a streamline in the direction of the flow, node `k` takes the upstream node's
//! traction as the committed one and the slip increment
//! `Δs = P [(x_k − x_{k−1}) − m(x_{k−1}, Δθ_k)]` (`m`: the surface material's motion while the
//! tire turns by `Δθ_k`); a point touches down between an open and a closed node with zero
//! traction. In stick the traction telescopes to `t_k = ε_T P (x_k − x_a − m)` (`x_a` the
//! touch-down point or the last sliding node), and the tangent couples every sticking node to
//! that anchor by one rank-one term per tangential direction `t̂` and stick run,
//! `−ε_T A_k P_k t̂ ⊗ t̂` summed over the run ([`SteadyCoupling`]).

use super::{ContactLaw, Gap, NodeContact, RigidSurface, SlaveState, node_law};
use nalgebra::{Matrix3, Vector3};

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

/// Steady-state transport of a rigid-surface contact (steady rolling in the axle frame, as
/// Abaqus's *STEADY STATE TRANSPORT does it for a rate-independent elastic tire): the mesh
/// stays put, the tire's material flows through it along the hoop streamlines while the tire
/// turns, and the surface material moves under it. A material point's friction traction is
/// then not history in time but history along its streamline: marching in the direction of
/// the flow, the return mapping of [`node_rigid`](super::node_rigid) takes the upstream node's traction as the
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
    /// tire's rotation angle from the previous entry to it (rad) (the first entry's is unused:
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
}

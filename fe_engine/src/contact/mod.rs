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
//!
//! The laws and the slave-node state are here, with the normal and friction law of one node
//! shared by the rigid and the steady-state contact; [`rigid`]: the analytic rigid surfaces and
//! the node-to-surface evaluation; [`segment`]: node-to-segment contact on a deformable master
//! surface; [`steady`]: steady-state transport of the friction history along streamlines;
//! `grid` (crate-internal): the search grid of the master triangles. Every type and function
//! is re-exported here (`contact::RigidSurface`, `contact::node_segment`).

mod grid;
pub mod rigid;
pub mod segment;
pub mod steady;

pub(crate) use grid::TriGrid;
pub use rigid::{NodeMotion, RigidSurface, node_rigid};
pub use segment::{
    MasterSurface, SEGMENT_KEEP, SegmentContact, SegmentPoint, closest_triangle, node_segment, triangle_gap,
};
pub use steady::{SteadyCoupling, SteadyPair, SteadyTransport, SurfaceMotion, steady_line};

use nalgebra::{Matrix3, Vector3};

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

/// A sliding node's traction direction `t̂` and return-mapping ratio `μ p_N / |t*|`.
type Sliding = (Vector3<f64>, f64);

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

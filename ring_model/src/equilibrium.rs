//! Steady states: the belt and contact at rest relative to the rim (static load, steady rolling,
//! steady cornering), so that a run starts without a settling transient.
//!
//! Unknowns: the belt's sidewall deflections (dx, dy, dz), twist, tilt and the tread deflections
//! (u, v), with the belt moving with the rim; optionally the rim height (for a target wheel load)
//! and the spin (for a target drive torque, e.g. zero for free rolling). Residuals: the belt's
//! accelerations and the tread deflection rates (at standstill, where they vanish identically,
//! u = v = 0 instead) and the targets. Newton's method with a forward-difference Jacobian and a
//! dense 9×9 solve: no allocation.

use crate::model::{BeltLoads, BeltState, Constraints, RimState, TireModel};
use crate::params::GRAVITY;
use crate::terrain::Terrain;

/// What to hold fixed besides the given rim motion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Targets {
    /// Find the rim height at which the tire carries this wheel-centre load, N.
    pub wheel_load: Option<f64>,
    /// Find the spin at which the rim transmits this torque about the axle (0: free rolling), N m.
    pub drive_torque: Option<f64>,
}

/// A steady state could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EquilibriumError {
    /// Newton did not converge (e.g. a torque beyond what friction can carry).
    #[error("no steady state found after {iterations} Newton iterations (residual {residual:.3e})")]
    NoConvergence {
        /// Iterations.
        iterations: usize,
        /// Final residual norm.
        residual: f64,
    },
}

const N: usize = 9;

impl TireModel {
    /// Steady state of the belt for the rim motion `rim` (its velocities and spin are kept,
    /// except the unknowns named in `targets`). Returns the belt state and the rim (with the
    /// height and spin found).
    pub fn equilibrium<T: Terrain + ?Sized>(
        &self,
        rim: &RimState,
        terrain: &T,
        targets: Targets,
    ) -> Result<(BeltState, RimState), EquilibriumError> {
        let t = &self.tire;
        let standstill = {
            let s0 = BeltState::default();
            let o = self.output(&s0, rim, terrain);
            o.forward_speed.abs() < 1e-6
        };
        // initial guess: static vertical split, rolling at R_e
        let load = targets.wheel_load.unwrap_or(self.static_load);
        let mut rim = *rim;
        if let Some(w) = targets.wheel_load {
            let ground = terrain.sample(rim.x, rim.y).height;
            let kc = self.contact_vertical_stiffness();
            rim.z = ground + t.r0 - (w + t.mb * GRAVITY) / kc - w / t.kbz;
        }
        if targets.drive_torque.is_some() && !standstill {
            rim.spin = rim.vx / self.contact.rr;
        }
        let mut x = [0.0; N];
        x[2] = -load / t.kbz;
        x[7] = rim.z;
        x[8] = rim.spin;
        let unpack = |x: &[f64; N], rim0: &RimState| -> (BeltState, RimState) {
            let mut r = *rim0;
            if targets.wheel_load.is_some() {
                r.z = x[7];
            }
            if targets.drive_torque.is_some() {
                r.spin = x[8];
            }
            let s = BeltState {
                dx: x[0],
                dy: x[1],
                dz: x[2],
                twist: x[3],
                dtilt: x[4],
                u: x[5],
                v: x[6],
                vx: r.vx,
                vy: r.vy,
                vz: r.vz,
                spin: r.spin,
                tilt_rate: r.camber_rate,
                soil_zmax: 0.0,
            };
            (s, r)
        };
        let residual = |x: &[f64; N]| -> [f64; N] {
            let (s, r) = unpack(x, &rim);
            let (d, o) = self.rates(&s, &r, terrain, &BeltLoads::default(), &Constraints::FREE);
            let sc = 1.0 / self.contact.sigma_kappa;
            [
                d.vx,
                d.vy,
                d.vz,
                d.spin * t.iby / t.mb,
                d.tilt_rate * t.ibx / t.mb,
                if standstill { s.u * sc } else { d.u },
                if standstill { s.v * sc } else { d.v },
                match targets.wheel_load {
                    Some(w) => (o.force[2] - w) / t.mb,
                    None => x[7] - rim.z,
                },
                match targets.drive_torque {
                    Some(m) => (o.moment[1] - m) / (t.mb * t.r0),
                    None => x[8] - rim.spin,
                },
            ]
        };
        let scale = [1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-1];
        let norm = |r: &[f64; N]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut r = residual(&x);
        let mut iterations = 0;
        while iterations < 60 {
            if norm(&r) < 1e-9 {
                let (mut s, rr) = unpack(&x, &rim);
                let o = self.output(&s, &rr, terrain);
                s.soil_zmax = o.sinkage;
                return Ok((s, rr));
            }
            iterations += 1;
            let mut jac = [[0.0; N]; N];
            for j in 0..N {
                let h = 1e-7 * x[j].abs().max(scale[j]);
                let mut xp = x;
                xp[j] += h;
                let rp = residual(&xp);
                for i in 0..N {
                    jac[i][j] = (rp[i] - r[i]) / h;
                }
            }
            let mut dx = r.map(|v| -v);
            if !solve(&mut jac, &mut dx) {
                break;
            }
            // damped step: halve until the residual decreases
            let r0 = norm(&r);
            let mut lambda = 1.0;
            loop {
                let mut xn = x;
                for i in 0..N {
                    xn[i] += lambda * dx[i];
                }
                let rn = residual(&xn);
                if norm(&rn) < r0 || lambda < 1e-4 {
                    x = xn;
                    r = rn;
                    break;
                }
                lambda *= 0.5;
            }
        }
        Err(EquilibriumError::NoConvergence {
            iterations,
            residual: norm(&r),
        })
    }
}

/// Gaussian elimination with partial pivoting; `b` becomes the solution. False if singular.
fn solve(a: &mut [[f64; N]; N], b: &mut [f64; N]) -> bool {
    for k in 0..N {
        let p = (k..N)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap_or(k);
        if a[p][k].abs() < 1e-300 {
            return false;
        }
        a.swap(k, p);
        b.swap(k, p);
        for i in (k + 1)..N {
            let f = a[i][k] / a[k][k];
            let row_k = a[k];
            for (aij, akj) in a[i][k..].iter_mut().zip(&row_k[k..]) {
                *aij -= f * akj;
            }
            b[i] -= f * b[k];
        }
    }
    for k in (0..N).rev() {
        let mut s = b[k];
        for j in (k + 1)..N {
            s -= a[k][j] * b[j];
        }
        b[k] = s / a[k][k];
    }
    true
}

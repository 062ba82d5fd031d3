//! Steady-state force characteristics of the contact patch.
//!
//! The thesis's contact model is linear (F = kk κ, F = kf α). The project adds saturation:
//!
//! - **Rigid road**: a Magic-Formula curve
//!   `F(s) = D sin(C atan(B s − E (B s − atan(B s))))` with `D = μ F_z`,
//!   `C = 2 − (2/π) asin(r)` so that full sliding gives `r D` (r = `slide_ratio`),
//!   `B = k0 / (C D)` so that the slope at zero is the slip stiffness `k0` (kk or kf),
//!   and `E` chosen once, at the static load, so that the peak lies at `s_peak`
//!   (κ ≈ 0.2 for Fx, the thesis's observation), but never below `E_min = −(1 + C²/2)`: below
//!   it the curve is convex at zero (`F(s)/s` rises from `k0`), which no tire's is (the brush
//!   model's `F/s` falls from the first slip on). A stiffness too low for its peak at the given
//!   C takes a larger C (a rounder rising branch) with the same slope, peak and peak slip; the
//!   thesis's kk = 100.6 kN at μ F_z = 15.1 kN is below even C = 2's reach and peaks at
//!   κ = 0.215 ([`MfShape::fit`]). At other loads the peak slip scales with F_z / F_z,static,
//!   as it does for real tires.
//! - **Soil**: `F(s) = F_lim φ(k0 s / F_lim)` with `φ(z) = z/sqrt(1 + z²)`, rising without a peak
//!   toward the Janosi–Hanamoto shear limit `F_lim = min(μ F_z, A c + F_z tan φ)` (A = 2 a b, the
//!   contact area): the thesis's own observation that on sandy loam Fx keeps rising with slip
//!   ([`crate::slip::soil_shape`]).
//!
//! Both are odd functions of the slip. The model uses them through the contact's slip damper
//! ([`crate::slip`]), whose steady state they are.

use std::f64::consts::FRAC_PI_2;

/// Magic-Formula shape constants fixed at model construction: `C` and `E`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfShape {
    /// Shape factor C.
    pub c: f64,
    /// Curvature factor E (≤ 1).
    pub e: f64,
}

impl MfShape {
    /// Shape with slope `k0` at zero, peak `d0` at slip `s_peak` and sliding ratio `r`.
    ///
    /// `C = 2 − (2/π) asin(r)`; with `x_p = B s_peak`, `B = k0/(C d0)`, the peak condition
    /// `C atan(x_p − E (x_p − atan x_p)) = π/2` gives `E = (x_p − tan(π/(2C))) / (x_p − atan x_p)`,
    /// at most 1. `E` may not fall below `E_min(C) = −(1 + C²/2)`, where the cubic term of
    /// `F/D = C x − C ((1 + E)/3 + C²/6) x³ + …` (x = B s) vanishes: for `E ≥ E_min` the secant
    /// `F(s)/s` never rises above `k0` (a small-slip secant, the thesis's 0 → 1° for kf, reads
    /// `k0`); below it the curve would be convex at zero, which no tire's is. A stiffness too low
    /// for its peak at `r`'s C (`k0 s_peak / d0 < C x_min(C)`, with `x_min(C)` the peak of the
    /// `E_min` curve) takes the larger C, up to 2, at which the `E_min` curve peaks at `s_peak`:
    /// the slope, peak value and peak slip kept, the rising branch rounder. Below
    /// `2 x_min(2) = 1.432` no concave curve of the family peaks that early: C = 2, E = −3, and
    /// the peak lies at `1.432 d0 / k0` ([`MfShape::peak_slip`]).
    pub fn fit(k0: f64, d0: f64, s_peak: f64, r: f64) -> Self {
        let r = r.clamp(0.0, 1.0);
        let c = 2.0 - std::f64::consts::FRAC_2_PI * r.asin();
        if r >= 1.0 - 1e-12 || d0 <= 0.0 {
            // C = 1: monotone rise to D, no finite peak.
            return Self { c: 1.0, e: 0.0 };
        }
        let ratio = k0 * s_peak / d0;
        let xp = ratio / c;
        let t = (FRAC_PI_2 / c).tan();
        let e = (xp - t) / (xp - xp.atan());
        if e >= Self::e_min(c) {
            return Self { c, e: e.min(1.0) };
        }
        // C x_min(C) falls from C to 2 (2.094 at r = 0.9's C = 1.287, 1.432 at 2): bisection
        let reach = |c: f64| c * Self::peak_x(c, Self::e_min(c));
        let c = if reach(2.0) >= ratio {
            2.0
        } else {
            let (mut lo, mut hi) = (c, 2.0);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if reach(m) > ratio { lo = m } else { hi = m }
            }
            0.5 * (lo + hi)
        };
        Self { c, e: Self::e_min(c) }
    }

    /// The least curvature factor for shape factor `c`, `−(1 + c²/2)`: the curve is not convex at zero.
    pub fn e_min(c: f64) -> f64 {
        -(1.0 + 0.5 * c * c)
    }

    /// `x = B s` at the peak of the curve (C, E): the root of `x − E (x − atan x) = tan(π/(2C))`
    /// (bisection; the left side rises with x for E ≤ 1). Infinite for C ≤ 1.
    fn peak_x(c: f64, e: f64) -> f64 {
        if c <= 1.0 {
            return f64::INFINITY;
        }
        let t = (FRAC_PI_2 / c).tan();
        let g = |x: f64| x - e * (x - x.atan()) - t;
        let (mut lo, mut hi) = (0.0, 1.0);
        while g(hi) < 0.0 {
            hi *= 2.0;
        }
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if g(m) < 0.0 { lo = m } else { hi = m }
        }
        0.5 * (lo + hi)
    }

    /// The slip at which the curve peaks for slope `k0` and peak `d` (infinite for C = 1).
    pub fn peak_slip(&self, k0: f64, d: f64) -> f64 {
        if d <= 0.0 {
            return f64::INFINITY;
        }
        Self::peak_x(self.c, self.e) * self.c * d / k0
    }

    /// `F(s)` for peak `d` (= μ F_z) and slope `k0` at zero.
    #[inline]
    pub fn eval(&self, s: f64, k0: f64, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let b = k0 / (self.c * d);
        let x = b * s;
        let xe = x - self.e * (x - x.atan());
        d * (self.c * xe.atan()).sin()
    }
}

/// Pneumatic trail factor: the aligning moment is `M_z = −t(α) F_y`, `t = t0 / (1 + (α/α_t)²)`.
#[inline]
pub fn trail_factor(alpha: f64, alpha_t: f64) -> f64 {
    let q = alpha / alpha_t;
    1.0 / (1.0 + q * q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Slope `k0` at zero, the peak `d` where `peak_slip` says, `sin(C π/2) d` far out, odd, and the
    /// secant `F(s)/s` never above `k0` and falling.
    fn check_shape(k0: f64, d: f64, sp: f64, r: f64) -> MfShape {
        let shape = MfShape::fit(k0, d, sp, r);
        let h = 1e-7;
        let slope = (shape.eval(h, k0, d) - shape.eval(-h, k0, d)) / (2.0 * h);
        assert!((slope / k0 - 1.0).abs() < 1e-6, "slope {slope}");
        let n = 20000;
        let (mut smax, mut fmax, mut secant) = (0.0, 0.0, k0);
        for i in 1..n {
            let s = i as f64 / n as f64;
            let f = shape.eval(s, k0, d);
            assert!(f / s <= secant * (1.0 + 1e-9), "F/s rises at s = {s}");
            secant = f / s;
            if f > fmax {
                fmax = f;
                smax = s;
            }
        }
        assert!((smax - shape.peak_slip(k0, d)).abs() < 1e-3, "peak at {smax}");
        assert!((fmax / d - 1.0).abs() < 1e-7, "peak {fmax}"); // the grid misses it by ~(B Δs)²
        // far out r D, r = sin(C π/2) (the set's r unless C was raised; beyond the peak the
        // model holds the force at the cap, crate::slip)
        let far = (shape.c * FRAC_PI_2).sin();
        assert!((shape.eval(1e6, k0, d) / d - far).abs() < 1e-3);
        assert_eq!(shape.eval(-0.3, k0, d), -shape.eval(0.3, k0, d));
        shape
    }

    #[test]
    fn mf_slope_peak_and_sliding() {
        let (d, sp, r) = (0.8 * 18.911e3, 0.2, 0.9_f64);
        let c_r = 2.0 - std::f64::consts::FRAC_2_PI * r.asin();
        // the FE's kk at this load: r's C, E ≥ E_min, the peak at s_peak
        let shape = check_shape(255.8e3, d, sp, r);
        assert_eq!(shape.c, c_r);
        assert!(shape.e > MfShape::e_min(shape.c));
        assert!((shape.peak_slip(255.8e3, d) - sp).abs() < 1e-9);
        // a stiffness needing E < E_min at r's C: a larger C, E = E_min, the peak still at s_peak
        let shape = check_shape(140e3, d, sp, r);
        assert!(shape.c > c_r && shape.c < 2.0, "C {}", shape.c);
        assert_eq!(shape.e, MfShape::e_min(shape.c));
        assert!((shape.peak_slip(140e3, d) - sp).abs() < 1e-9);
        // the thesis's kk = 100.6 kN (k0 s_peak / D = 1.33 < 1.432): C = 2, E = −3, peak at 0.215
        let shape = check_shape(100.624e3, d, sp, r);
        assert_eq!((shape.c, shape.e), (2.0, -3.0));
        let s_peak = shape.peak_slip(100.624e3, d);
        assert!((s_peak - 1.4321 * d / 100.624e3).abs() < 1e-4, "peak at {s_peak}");
    }
}

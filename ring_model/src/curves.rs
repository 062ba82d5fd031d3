//! Steady-state force characteristics of the contact patch.
//!
//! The thesis's contact model is linear (F = kk κ, F = kf α). The project adds saturation:
//!
//! - **Rigid road**: a Magic-Formula curve
//!   `F(s) = D sin(C atan(B s − E (B s − atan(B s))))` with `D = μ F_z`,
//!   `C = 2 − (2/π) asin(r)` so that full sliding gives `r D` (r = `slide_ratio`),
//!   `B = k0 / (C D)` so that the slope at zero is the slip stiffness `k0` (kk or kf),
//!   and `E` chosen once, at the static load, so that the peak lies at `s_peak`
//!   (κ ≈ 0.2 for Fx, the thesis's observation). At other loads the peak slip scales with
//!   F_z / F_z,static, as it does for real tires.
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
    /// `C atan(x_p − E (x_p − atan x_p)) = π/2` gives `E = (x_p − tan(π/(2C))) / (x_p − atan x_p)`.
    pub fn fit(k0: f64, d0: f64, s_peak: f64, r: f64) -> Self {
        let r = r.clamp(0.0, 1.0);
        let c = 2.0 - std::f64::consts::FRAC_2_PI * r.asin();
        if r >= 1.0 - 1e-12 || d0 <= 0.0 {
            // C = 1: monotone rise to D, no finite peak.
            return Self { c: 1.0, e: 0.0 };
        }
        let b = k0 / (c * d0);
        let xp = b * s_peak;
        let t = (FRAC_PI_2 / c).tan();
        let e = (xp - t) / (xp - xp.atan());
        Self { c, e: e.min(1.0) }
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

    #[test]
    fn mf_slope_peak_and_sliding() {
        let (k0, d, sp, r) = (100.624e3, 0.8 * 18.911e3, 0.2, 0.9);
        let shape = MfShape::fit(k0, d, sp, r);
        // slope at zero
        let h = 1e-7;
        let slope = (shape.eval(h, k0, d) - shape.eval(-h, k0, d)) / (2.0 * h);
        assert!((slope / k0 - 1.0).abs() < 1e-6, "slope {slope}");
        // peak at s_peak with value d
        let n = 20000;
        let (mut smax, mut fmax) = (0.0, 0.0);
        for i in 1..n {
            let s = i as f64 / n as f64;
            let f = shape.eval(s, k0, d);
            if f > fmax {
                fmax = f;
                smax = s;
            }
        }
        assert!((smax - sp).abs() < 1e-3, "peak at {smax}");
        assert!((fmax / d - 1.0).abs() < 1e-9);
        // far sliding approaches r d
        assert!((shape.eval(1e6, k0, d) / d - r).abs() < 1e-3);
        // odd
        assert_eq!(shape.eval(-0.3, k0, d), -shape.eval(0.3, k0, d));
    }
}

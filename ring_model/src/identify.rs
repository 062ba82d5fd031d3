//! Identification: the thesis's formulas (Slade 2009, with the slips corrected) and the
//! time-history tools that apply them to a virtual test. Shared by `ringsim` and the FE
//! pipeline; depends on nothing but std.
//!
//! Free vibration from two consecutive peaks `x1, x2` (measured from the final equilibrium):
//! - log decrement `δ = ln(x1/x2)`;
//! - damping ratio `ξ = δ / sqrt(4π² + δ²)`;
//! - damped period `τd = t2 − t1`, `ωd = 2π/τd`, `ωn = ωd / sqrt(1 − ξ²)`;
//! - critical damping `Cc = 2 m ωn` (or `2 I ωn`), damping `C = ξ Cc`, equivalently
//!   `C = 2 ξ sqrt(k m)` when the stiffness is known.
//!
//! Springs and dampers in series: `1/k = 1/k1 + 1/k2`; solving for one element correctly
//! (`k2 = 1/(1/k − 1/k1)`) is where the thesis slipped for kbz.

use std::f64::consts::PI;

/// Log decrement `δ = ln(x1/x2)` of two consecutive peaks.
pub fn log_decrement(x1: f64, x2: f64) -> f64 {
    (x1 / x2).ln()
}

/// Damping ratio from the log decrement: `ξ = δ / sqrt(4π² + δ²)`.
pub fn damping_ratio(delta: f64) -> f64 {
    delta / (4.0 * PI * PI + delta * delta).sqrt()
}

/// Undamped natural frequency from the damped period and damping ratio:
/// `ωn = (2π/τd) / sqrt(1 − ξ²)`, rad/s.
pub fn natural_frequency(damped_period: f64, xi: f64) -> f64 {
    2.0 * PI / damped_period / (1.0 - xi * xi).sqrt()
}

/// Critical damping `Cc = 2 m ωn` (a mass or an inertia).
pub fn critical_damping(mass: f64, omega_n: f64) -> f64 {
    2.0 * mass * omega_n
}

/// Damping from ratio, stiffness and mass: `C = 2 ξ sqrt(k m)`.
pub fn damping_from_ratio(xi: f64, stiffness: f64, mass: f64) -> f64 {
    2.0 * xi * (stiffness * mass).sqrt()
}

/// Two elements in series: `1/(1/a + 1/b)` (springs or dampers).
pub fn series(a: f64, b: f64) -> f64 {
    1.0 / (1.0 / a + 1.0 / b)
}

/// Three elements in series.
pub fn series3(a: f64, b: f64, c: f64) -> f64 {
    1.0 / (1.0 / a + 1.0 / b + 1.0 / c)
}

/// The element that, in series with `part`, gives `total`: `1/(1/total − 1/part)`.
/// NaN if `part` is not stiffer than `total`.
pub fn series_remainder(total: f64, part: f64) -> f64 {
    let c = 1.0 / total - 1.0 / part;
    if c > 0.0 { 1.0 / c } else { f64::NAN }
}

/// A free vibration identified from two consecutive peaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeVibration {
    /// First peak (from equilibrium).
    pub x1: f64,
    /// Its time, s.
    pub t1: f64,
    /// Next peak.
    pub x2: f64,
    /// Its time, s.
    pub t2: f64,
    /// Log decrement δ.
    pub delta: f64,
    /// Damping ratio ξ.
    pub xi: f64,
    /// Damped period τd, s.
    pub period: f64,
    /// Damped circular frequency ωd, rad/s.
    pub omega_d: f64,
    /// Undamped circular frequency ωn, rad/s.
    pub omega_n: f64,
}

impl FreeVibration {
    /// From two consecutive peaks.
    pub fn from_peaks(x1: f64, t1: f64, x2: f64, t2: f64) -> Self {
        let delta = log_decrement(x1, x2);
        let xi = damping_ratio(delta);
        let period = t2 - t1;
        Self {
            x1,
            t1,
            x2,
            t2,
            delta,
            xi,
            period,
            omega_d: 2.0 * PI / period,
            omega_n: natural_frequency(period, xi),
        }
    }

    /// Critical damping for `mass` (or inertia): `2 m ωn`.
    pub fn critical_damping(&self, mass: f64) -> f64 {
        critical_damping(mass, self.omega_n)
    }

    /// Damping `ξ Cc` for `mass` (or inertia).
    pub fn damping(&self, mass: f64) -> f64 {
        self.xi * self.critical_damping(mass)
    }

    /// Damped frequency in Hz.
    pub fn frequency_hz(&self) -> f64 {
        1.0 / self.period
    }
}

/// Local maxima of `x − x_eq` with positive excursion, each refined by a parabola through the
/// sample and its neighbours: `(time, amplitude)`.
pub fn peaks(t: &[f64], x: &[f64], x_eq: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        let (a, b, c) = (x[i - 1] - x_eq, x[i] - x_eq, x[i + 1] - x_eq);
        if b > 0.0 && b >= a && b > c {
            let denom = a - 2.0 * b + c;
            let (dt, amp) = if denom < 0.0 {
                let p = 0.5 * (a - c) / denom;
                (p, b - 0.25 * (a - c) * p)
            } else {
                (0.0, b)
            };
            let h = t[i + 1] - t[i];
            out.push((t[i] + dt * h, amp));
        }
    }
    out
}

/// The free vibration of a history after `t_start`, from its first two positive peaks about
/// `x_eq` (the thesis read the first two peaks after release). `None` with fewer than two peaks.
pub fn free_vibration(t: &[f64], x: &[f64], x_eq: f64, t_start: f64) -> Option<FreeVibration> {
    let i0 = t.iter().position(|&v| v >= t_start)?;
    let p = peaks(&t[i0..], &x[i0..], x_eq);
    if p.len() < 2 {
        return None;
    }
    Some(FreeVibration::from_peaks(p[0].1, p[0].0, p[1].1, p[1].0))
}

/// Least-squares slope of `y` over `x` for the points with `lo ≤ x ≤ hi` (needs ≥ 2 points).
pub fn slope(x: &[f64], y: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&a, &b) in x.iter().zip(y) {
        if a >= lo && a <= hi {
            n += 1.0;
            sx += a;
            sy += b;
            sxx += a * a;
            sxy += a * b;
        }
    }
    let d = n * sxx - sx * sx;
    if n < 2.0 || d <= 0.0 {
        None
    } else {
        Some((n * sxy - sx * sy) / d)
    }
}

/// Slope at zero of `y(x)` from a quadratic least-squares fit `y = c0 + c1 x + c2 x²` over the
/// points with `lo ≤ x ≤ hi`: returns `c1`. The quadratic term absorbs the curvature of a
/// saturating curve, the constant an offset (e.g. rolling resistance). Needs ≥ 3 points.
pub fn slope_at_zero(x: &[f64], y: &[f64], lo: f64, hi: f64) -> Option<f64> {
    // normal equations in the scaled abscissa u = x / s for conditioning
    let s = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    let mut n = 0usize;
    for (&a, &b) in x.iter().zip(y) {
        if a >= lo && a <= hi {
            let u = a / s;
            let p = [1.0, u, u * u];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += p[i] * p[j];
                }
                r[i] += p[i] * b;
            }
            n += 1;
        }
    }
    if n < 3 {
        return None;
    }
    // Cramer's rule on the 3×3 system
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    if d.abs() < 1e-12 * m[0][0].powi(3) {
        return None;
    }
    let mut m1 = m;
    for i in 0..3 {
        m1[i][1] = r[i];
    }
    Some(det(&m1) / d / s)
}

/// Secant slope from the origin to the first point: `(y1 − y0)/(x1 − x0)`, the thesis's
/// "slope 0 → 1°" for kf and kM.
pub fn secant(x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    (y1 - y0) / (x1 - x0)
}

/// Mean of `x` over the samples with `t ≥ t_from`.
pub fn mean_after(t: &[f64], x: &[f64], t_from: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (&a, &b) in t.iter().zip(x) {
        if a >= t_from {
            s += b;
            n += 1;
        }
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// Relative difference `(value − reference)/reference`.
pub fn rel_diff(value: f64, reference: f64) -> f64 {
    (value - reference) / reference
}

#[cfg(test)]
mod tests {
    //! The thesis's raw readings (Slade 2009) must give the recomputed values to four
    //! significant figures.
    use super::*;

    fn sig4(value: f64, expected: f64) {
        let rel = ((value - expected) / expected).abs();
        assert!(rel < 5e-4, "{value} vs {expected} (rel {rel:.2e})");
    }

    #[test]
    fn vertical_chain_kbz_cvr_cbz() {
        let (ktot, kvr, mtot, mtread) = (765.85e3, 16910e3, 106.8, 31.18);
        sig4(series_remainder(ktot, kvr), 802.18e3);
        let xi_tot = damping_ratio(0.137706);
        sig4(xi_tot, 0.021911);
        let ctot = damping_from_ratio(xi_tot, ktot, mtot);
        sig4(ctot, 396.33);
        let xi_tread = damping_ratio(0.281280529);
        sig4(xi_tread, 0.044722395);
        let cvr = damping_from_ratio(xi_tread, kvr, mtread);
        sig4(cvr, 2053.83);
        sig4(series_remainder(ctot, cvr), 491.1);
        // the thesis's slip: combining ktot and kvr "in series" gives its published 732.67
        sig4(series(ktot, kvr), 732.67e3);
        // ktot from the published kbz and kvr is 702 kN/m, not 765.85
        sig4(series(732.67e3, kvr), 702.24e3);
    }

    #[test]
    fn rotation_kbtheta_cbtheta() {
        sig4(18.911e3 * 0.546 / 0.0268, 385.276e3);
        let fv = FreeVibration::from_peaks(0.024786, 1.031, 0.024224, 1.061);
        sig4(fv.xi, 0.003650);
        sig4(fv.omega_n, 209.44);
        sig4(fv.critical_damping(12.073), 5057.0);
        sig4(fv.damping(12.073), 18.46);
    }

    #[test]
    fn lateral_kby_cby_kbgamma_cbgamma() {
        sig4(30e3 / 0.0381, 787.4e3);
        let fv = FreeVibration::from_peaks(34.978, 0.448, 32.932, 0.490);
        sig4(fv.xi, 0.009593);
        sig4(fv.omega_n, 149.6);
        sig4(fv.critical_damping(72.0), 21.54e3);
        sig4(fv.damping(72.0), 206.6);
        sig4(2.0 * 15e3 * 0.546 / 0.0992, 165.1e3);
        let fg = FreeVibration::from_peaks(0.09098, 0.439, 0.08418, 0.473);
        sig4(fg.damping(6.840), 31.26);
    }

    #[test]
    fn spindle_kl_cl_and_soil() {
        let kl = 5e3 / 0.0202;
        sig4(kl, 247.5e3);
        let fv = FreeVibration::from_peaks(12.874, 1.1206, 8.397, 1.2388);
        sig4(fv.xi, 0.06786);
        sig4(fv.omega_n, 53.28);
        sig4(fv.critical_damping(106.8), 11.38e3);
        sig4(fv.damping(106.8), 772.2);
        let kl_tot_soil = 5e3 / 0.0248;
        sig4(kl_tot_soil, 201.6e3);
        sig4(series_remainder(kl_tot_soil, kl), 1087.0e3);
        let fs = FreeVibration::from_peaks(5.97, 0.5680, 4.20, 0.6727);
        sig4(fs.xi, 0.05588);
        sig4(fs.damping(106.8), 717.4);
    }

    #[test]
    fn contact_kcx_ktot_soil_sigma() {
        sig4(100.624e3 / 0.114, 882.67e3);
        let kbz = series_remainder(765.85e3, 16910e3);
        sig4(series3(321.624e3, kbz, 16910e3), 226.50e3);
        sig4(series3(321.624e3, 732.67e3, 16910e3), 220.59e3);
        sig4(167.2e3 / (5e3 / 0.0202), 0.6755);
        sig4(59.8e3 / (5e3 / 0.0248), 0.2966);
    }

    #[test]
    fn peaks_of_a_sampled_damped_sine() {
        // x = e^{−ζωt} cos(ωd t): the identified ξ and ωn match the analytic ones
        let (wn, zeta): (f64, f64) = (150.0, 0.02);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let dt = 2e-4;
        let t: Vec<f64> = (0..5000).map(|i| i as f64 * dt).collect();
        let x: Vec<f64> = t.iter().map(|&t| (-zeta * wn * t).exp() * (wd * t).cos()).collect();
        let fv = free_vibration(&t, &x, 0.0, 0.01).unwrap();
        assert!((fv.omega_n / wn - 1.0).abs() < 1e-3, "{}", fv.omega_n);
        assert!((fv.xi / zeta - 1.0).abs() < 1e-2, "{}", fv.xi);
    }

    #[test]
    fn quadratic_slope_at_zero_ignores_curvature_and_offset() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 2e-4).collect();
        let y: Vec<f64> = x.iter().map(|v| -500.0 + 1e5 * v - 3e6 * v * v).collect();
        let k = slope_at_zero(&x, &y, 0.0, 0.01).unwrap();
        assert!((k / 1e5 - 1.0).abs() < 1e-9, "{k}");
    }

    #[test]
    fn slope_of_a_line() {
        let x: Vec<f64> = (0..10).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v + 1.0).collect();
        assert!((slope(&x, &y, 0.0, 0.05).unwrap() - 3.0).abs() < 1e-12);
        assert!(slope(&x, &y, 0.5, 0.6).is_none());
    }
}

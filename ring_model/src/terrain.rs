//! What the tire stands on: a local plane under the belt centre.
//!
//! The model asks the terrain, at the belt centre's horizontal position, for the surface height,
//! its slopes, the surface's own velocity (a drum, a moving platform) and a friction scale.
//! Heights and positions are in the wheel's C frame (x along the heading, y left, z up).
//!
//! Short obstacles (cleats, rough roads) are seen through an **enveloping filter**
//! ([`Profile::enveloped`]): a rigid ring touching a road at one point would feel a step as an
//! impulse, while a real tire wraps around it over roughly its contact length. The filter is a
//! Hann-weighted mean of the raw profile over ±L, which gives a smooth effective height and slope
//! (basic functions of Zegelaar/Schmeitz, simplified to one window).

use crate::deformable::SoilPatch;

/// The terrain seen at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainSample {
    /// Surface height, m.
    pub height: f64,
    /// dz/dx of the surface along the heading.
    pub slope_x: f64,
    /// dz/dy of the surface, lateral.
    pub slope_y: f64,
    /// Velocity of the surface material itself (drum, belt), C frame, m/s.
    pub surface_velocity: [f64; 3],
    /// Scale on the friction coefficient μ (1 = the parameter set's value).
    pub mu_scale: f64,
}

impl TerrainSample {
    /// A level, fixed surface at `height` with the set's friction.
    pub const fn level(height: f64) -> Self {
        Self {
            height,
            slope_x: 0.0,
            slope_y: 0.0,
            surface_velocity: [0.0; 3],
            mu_scale: 1.0,
        }
    }
}

/// A surface the model can query at the belt centre's horizontal position `(x, y)`.
pub trait Terrain {
    /// The surface at `(x, y)`.
    fn sample(&self, x: f64, y: f64) -> TerrainSample;

    /// On a deformable terrain, the soil patch of the current integrator step
    /// ([`crate::deformable`]); a model built for a deformable terrain takes its normal force and
    /// grip from it.
    #[inline(always)]
    fn patch(&self) -> Option<&SoilPatch> {
        None
    }
}

/// A terrain with the soil patch of the current step on top (the integrators build it at the
/// start of each step on a deformable terrain).
pub struct WithPatch<'a, T: ?Sized> {
    /// The surface without the patch.
    pub base: &'a T,
    /// The patch, if the model runs on a deformable terrain.
    pub patch: Option<SoilPatch>,
}

impl<T: Terrain + ?Sized> Terrain for WithPatch<'_, T> {
    #[inline(always)]
    fn sample(&self, x: f64, y: f64) -> TerrainSample {
        self.base.sample(x, y)
    }

    #[inline(always)]
    fn patch(&self) -> Option<&SoilPatch> {
        self.patch.as_ref().or_else(|| self.base.patch())
    }
}

/// A level road at a fixed height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flat {
    /// Height, m.
    pub height: f64,
    /// Friction scale.
    pub mu_scale: f64,
}

impl Flat {
    /// Level road at height 0 with the set's friction.
    pub const GROUND: Flat = Flat {
        height: 0.0,
        mu_scale: 1.0,
    };
}

impl Terrain for Flat {
    #[inline]
    fn sample(&self, _x: f64, _y: f64) -> TerrainSample {
        TerrainSample {
            mu_scale: self.mu_scale,
            ..TerrainSample::level(self.height)
        }
    }
}

/// A plane through `(x0, y0, height)` with the given slopes: what a host reports each
/// communication step (terrain height and normal under the wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Reference point x, m.
    pub x0: f64,
    /// Reference point y, m.
    pub y0: f64,
    /// Height at the reference point, m.
    pub height: f64,
    /// dz/dx.
    pub slope_x: f64,
    /// dz/dy.
    pub slope_y: f64,
    /// Friction scale.
    pub mu_scale: f64,
}

impl Plane {
    /// The plane through `(x0, y0, height)` with unit normal `n` (C frame, n_z > 0).
    pub fn from_normal(x0: f64, y0: f64, height: f64, n: [f64; 3], mu_scale: f64) -> Self {
        let nz = n[2].max(1e-6);
        Self {
            x0,
            y0,
            height,
            slope_x: -n[0] / nz,
            slope_y: -n[1] / nz,
            mu_scale,
        }
    }
}

impl Terrain for Plane {
    #[inline]
    fn sample(&self, x: f64, y: f64) -> TerrainSample {
        TerrainSample {
            height: self.height + self.slope_x * (x - self.x0) + self.slope_y * (y - self.y0),
            slope_x: self.slope_x,
            slope_y: self.slope_y,
            surface_velocity: [0.0; 3],
            mu_scale: self.mu_scale,
        }
    }
}

/// A drum (cylinder, axis along y) under a fixed axle at x = 0, its surface moving backward at
/// `surface_speed` (the wheel rolls forward relative to the drum surface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drum {
    /// Drum radius, m.
    pub radius: f64,
    /// Height of the drum's top, m.
    pub top: f64,
    /// Speed of the drum surface, m/s (positive: the wheel rolls forward over it).
    pub surface_speed: f64,
}

impl Terrain for Drum {
    #[inline]
    fn sample(&self, x: f64, _y: f64) -> TerrainSample {
        let r = self.radius;
        let xc = x.clamp(-0.9 * r, 0.9 * r);
        let root = (r * r - xc * xc).sqrt();
        let height = self.top - r + root;
        let slope_x = -xc / root;
        // surface velocity tangent to the drum at the point, moving backward over the top
        let inv = 1.0 / (1.0 + slope_x * slope_x).sqrt();
        let v = -self.surface_speed;
        TerrainSample {
            height,
            slope_x,
            slope_y: 0.0,
            surface_velocity: [v * inv, 0.0, v * slope_x * inv],
            mu_scale: 1.0,
        }
    }
}

/// A longitudinal road profile sampled on a uniform grid, with precomputed effective
/// (enveloped) height and slope; flat beyond its ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    x0: f64,
    dx: f64,
    height: Vec<f64>,
    slope: Vec<f64>,
    /// Friction scale.
    pub mu_scale: f64,
}

impl Profile {
    /// Effective profile of `raw` on `[x_start, x_end]` with grid step `dx`, seen through a
    /// Hann window of half-length `half_length` (0: no filtering).
    ///
    /// `w(ξ) = (1 + cos(π ξ / L)) / (2L)` on `|ξ| ≤ L`; effective height
    /// `h(x) = ∫ z(x + ξ) w(ξ) dξ`, slope `h'(x)` by central differences of `h`.
    pub fn enveloped(raw: impl Fn(f64) -> f64, x_start: f64, x_end: f64, dx: f64, half_length: f64) -> Self {
        let n = (((x_end - x_start) / dx).ceil() as usize).max(2) + 1;
        // midpoint quadrature of the window on sub-intervals of dx/8, so that steps in the raw
        // profile (a cleat's edges) are resolved to an eighth of the grid
        const SUB: usize = 8;
        let dq = dx / SUB as f64;
        let m = if half_length > 0.0 {
            ((half_length / dq).ceil() as usize).max(8)
        } else {
            0
        };
        let l = m as f64 * dq;
        let weights: Vec<f64> = (0..2 * m)
            .map(|k| {
                let xi = (k as f64 + 0.5 - m as f64) * dq;
                0.5 * (1.0 + (std::f64::consts::PI * xi / l).cos())
            })
            .collect();
        let wsum: f64 = weights.iter().sum();
        let mut height = Vec::with_capacity(n);
        for i in 0..n {
            let x = x_start + i as f64 * dx;
            if m == 0 {
                height.push(raw(x));
                continue;
            }
            let acc: f64 = weights
                .iter()
                .enumerate()
                .map(|(k, w)| w * raw(x + (k as f64 + 0.5 - m as f64) * dq))
                .sum();
            height.push(acc / wsum);
        }
        let slope = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                (height[b] - height[a]) / ((b - a) as f64 * dx)
            })
            .collect();
        Self {
            x0: x_start,
            dx,
            height,
            slope,
            mu_scale: 1.0,
        }
    }

    /// Grid step, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Effective height at `x` (linear interpolation), m.
    pub fn height_at(&self, x: f64) -> f64 {
        self.interp(&self.height, x)
    }

    fn interp(&self, v: &[f64], x: f64) -> f64 {
        let s = (x - self.x0) / self.dx;
        if s <= 0.0 {
            return v[0];
        }
        let i = s.floor() as usize;
        if i + 1 >= v.len() {
            return v[v.len() - 1];
        }
        let t = s - i as f64;
        v[i] + t * (v[i + 1] - v[i])
    }
}

impl Terrain for Profile {
    #[inline]
    fn sample(&self, x: f64, _y: f64) -> TerrainSample {
        let s = (x - self.x0) / self.dx;
        let slope = if s <= 0.0 || s >= (self.height.len() - 1) as f64 {
            0.0
        } else {
            self.interp(&self.slope, x)
        };
        TerrainSample {
            height: self.interp(&self.height, x),
            slope_x: slope,
            slope_y: 0.0,
            surface_velocity: [0.0; 3],
            mu_scale: self.mu_scale,
        }
    }
}

/// Raw height of a rectangular cleat of `height` and `length` starting at `x_start`, m.
pub fn cleat(x: f64, x_start: f64, length: f64, height: f64) -> f64 {
    if x >= x_start && x <= x_start + length {
        height
    } else {
        0.0
    }
}

/// ISO 8608 displacement PSD at the reference spatial frequency n0 = 0.1 cycles/m for road
/// classes A–H (geometric mean of each class), m³: 16e-6 · 4^k.
pub fn iso8608_gd0(class: char) -> Option<f64> {
    let k = "ABCDEFGH".find(class.to_ascii_uppercase())?;
    Some(16e-6 * 4f64.powi(k as i32))
}

/// A random road of an ISO 8608 class as a sum of cosines with seeded random phases:
/// `z(x) = Σ √(2 G(nᵢ) Δn) cos(2π nᵢ x + φᵢ)`, `G(n) = G(n0) (n/n0)^−2`, nᵢ from `n_min` to
/// `n_max` in steps `dn`. Returns heights on `x = i dx`, `i = 0..count`. Deterministic for a seed.
/// Its variance is `Σ G(nᵢ) Δn` ([`iso8608_variance`]). Needs the feature `rigs`.
#[cfg(feature = "rigs")]
pub fn iso8608_profile(
    class: char,
    seed: u64,
    count: usize,
    dx: f64,
    n_min: f64,
    n_max: f64,
    dn: f64,
) -> Option<Vec<f64>> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    iso8608_profile_with(class, || rng.random::<f64>(), count, dx, n_min, n_max, dn)
}

/// [`iso8608_profile`] with the phases `φᵢ = 2π u()` from the caller's uniform numbers `u()` in
/// [0, 1), one per line in order of frequency.
pub fn iso8608_profile_with(
    class: char,
    mut u: impl FnMut() -> f64,
    count: usize,
    dx: f64,
    n_min: f64,
    n_max: f64,
    dn: f64,
) -> Option<Vec<f64>> {
    let gd0 = iso8608_gd0(class)?;
    let mut z = vec![0.0; count];
    let lines = ((n_max - n_min) / dn).floor() as usize + 1;
    for i in 0..lines {
        let n = n_min + i as f64 * dn;
        let amp = (2.0 * gd0 * (n / 0.1).powi(-2) * dn).sqrt();
        let phase: f64 = u() * std::f64::consts::TAU;
        // rotating phasor: cos(φ + k ω dx) by complex multiplication, re-anchored every 1024 points
        let w = std::f64::consts::TAU * n * dx;
        let (sw, cw) = w.sin_cos();
        let mut k = 0;
        while k < count {
            let (mut s, mut c) = (phase + k as f64 * w).sin_cos();
            let end = (k + 1024).min(count);
            for zj in &mut z[k..end] {
                *zj += amp * c;
                let c2 = c * cw - s * sw;
                s = s * cw + c * sw;
                c = c2;
            }
            k = end;
        }
    }
    Some(z)
}

/// Variance of [`iso8608_profile`]: `Σ G(nᵢ) Δn`, m².
pub fn iso8608_variance(class: char, n_min: f64, n_max: f64, dn: f64) -> Option<f64> {
    let gd0 = iso8608_gd0(class)?;
    let lines = ((n_max - n_min) / dn).floor() as usize + 1;
    Some(
        (0..lines)
            .map(|i| gd0 * ((n_min + i as f64 * dn) / 0.1).powi(-2) * dn)
            .sum(),
    )
}

/// Read a road profile CSV: a header row, then `x_m,z_m` rows with strictly increasing x.
pub fn read_profile_csv(path: &std::path::Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
    let (mut xs, mut zs) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let mut parts = line.split(',').map(str::trim);
        let parse = |p: Option<&str>| p.and_then(|v| v.parse::<f64>().ok()).filter(|v| v.is_finite());
        let (x, z) = match (parse(parts.next()), parse(parts.next())) {
            (Some(x), Some(z)) => (x, z),
            _ => {
                return Err(format!(
                    "{file}:{}: expected two numbers `x_m,z_m`, found `{line}`",
                    i + 1
                ));
            }
        };
        if xs.last().is_some_and(|&last| x <= last) {
            return Err(format!("{file}:{}: x = {x} m does not increase", i + 1));
        }
        xs.push(x);
        zs.push(z);
    }
    if xs.len() < 2 {
        return Err(format!("{file}: needs at least two rows of `x_m,z_m` after the header"));
    }
    Ok((xs, zs))
}

/// Linear interpolation in sampled data (flat beyond the ends).
pub fn interp_samples(xs: &[f64], zs: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return zs[0];
    }
    if x >= xs[xs.len() - 1] {
        return zs[zs.len() - 1];
    }
    let j = xs.partition_point(|&v| v <= x);
    let i = j - 1;
    zs[i] + (x - xs[i]) / (xs[j] - xs[i]) * (zs[j] - zs[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enveloping_preserves_area_and_is_smooth() {
        let (h, l) = (0.02, 0.05);
        let p = Profile::enveloped(|x| cleat(x, 1.0, l, h), 0.0, 3.0, 0.002, 0.2);
        // the window has unit weight, so the filtered cleat keeps its area h·l
        let area: f64 = (0..1500).map(|i| p.height_at(i as f64 * 0.002) * 0.002).sum();
        assert!((area / (h * l) - 1.0).abs() < 0.02, "area {area}");
        // effective height never exceeds the cleat and the slope is bounded (no step)
        let mut max_slope: f64 = 0.0;
        for i in 0..3000 {
            let s = p.sample(i as f64 * 0.001, 0.0);
            assert!(s.height <= h + 1e-12 && s.height >= -1e-12);
            max_slope = max_slope.max(s.slope_x.abs());
        }
        // Hann window of half-length L: peak slope of a short cleat ≈ h·l·max|w'| = h l π /(2 L²)
        let expect = h * l * std::f64::consts::PI / (2.0 * 0.2 * 0.2);
        assert!((max_slope / expect - 1.0).abs() < 0.05, "slope {max_slope} vs {expect}");
    }

    #[cfg(feature = "rigs")]
    #[test]
    fn iso_road_has_its_class_variance() {
        // class C: sample variance of a long realisation equals Σ G Δn within a few per cent
        let (n_min, n_max, dn) = (0.01, 10.0, 0.005);
        let z = iso8608_profile('C', 7, 200_000, 0.01, n_min, n_max, dn).unwrap();
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / z.len() as f64;
        let expect = iso8608_variance('C', n_min, n_max, dn).unwrap();
        assert!((var / expect - 1.0).abs() < 0.15, "{var} vs {expect}");
        // same seed, same road; other seed, other road
        assert_eq!(
            z[..100],
            iso8608_profile('C', 7, 100, 0.01, n_min, n_max, dn).unwrap()[..]
        );
        assert_ne!(
            z[..100],
            iso8608_profile('C', 8, 100, 0.01, n_min, n_max, dn).unwrap()[..]
        );
        assert_eq!(iso8608_gd0('D'), Some(1024e-6));
    }

    #[test]
    fn drum_top_is_level_and_curves_down() {
        let d = Drum {
            radius: 1.7,
            top: 0.0,
            surface_speed: 2.0,
        };
        let s0 = d.sample(0.0, 0.0);
        assert_eq!(s0.height, 0.0);
        assert_eq!(s0.slope_x, 0.0);
        assert_eq!(s0.surface_velocity[0], -2.0);
        let s1 = d.sample(0.1, 0.0);
        assert!((s1.height - ((1.7f64 * 1.7 - 0.01).sqrt() - 1.7)).abs() < 1e-15);
        assert!(s1.slope_x < 0.0);
    }

    #[test]
    fn plane_from_normal_has_that_normal() {
        let n = [-0.1f64, 0.05, (1.0f64 - 0.0125).sqrt()];
        let p = Plane::from_normal(0.0, 0.0, 1.0, n, 1.0);
        let s = p.sample(2.0, 0.0);
        let len = (s.slope_x * s.slope_x + s.slope_y * s.slope_y + 1.0).sqrt();
        assert!(((-s.slope_x / len) - n[0]).abs() < 1e-12);
        assert!((s.height - (1.0 + 2.0 * s.slope_x)).abs() < 1e-12);
    }
}

//! The tire description file (TOML): geometry, tread pattern, parts and materials, inflation,
//! rubber loss factor, contact law, mesh presets and the calibration record.
//!
//! Keys carry their SI unit in the name (`outer_diameter_m`, `c10_Pa`), like the project's
//! scenario files. Every key is required (the file documents the model completely); unknown keys
//! and out-of-range values are errors naming the file, the section, the key and the value.
//! [`TireDescription::to_toml_string`] writes a complete, commented file that reads back to the
//! same description (the shipped `tires/rhd_315_80r22_5.toml` is its output).

#![allow(non_snake_case)] // raw file keys carry their unit (`c10_Pa`)

use fe_engine::error::FeError;
use serde::Deserialize;
use std::path::Path;

/// Where a layered-membrane part sits in the cross-section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MembraneLocation {
    /// Along the carcass line from the bead (span fraction 0) to the shoulder (1).
    Sidewall,
    /// On the inner crown level (the carcass under the belts, and the inner belts).
    CrownInner,
    /// On the outer belt level.
    CrownOuter,
}

impl MembraneLocation {
    fn parse(s: &str) -> Option<Self> {
        match s {
            "sidewall" => Some(Self::Sidewall),
            "crown_inner" => Some(Self::CrownInner),
            "crown_outer" => Some(Self::CrownOuter),
            _ => None,
        }
    }
    /// The name used in the file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sidewall => "sidewall",
            Self::CrownInner => "crown_inner",
            Self::CrownOuter => "crown_outer",
        }
    }
}

/// A layered membrane part (thesis Table 2.3): rubber parent sheet plus two fibre layers.
#[derive(Clone, Debug, PartialEq)]
pub struct MembranePart {
    /// Part number of Table 2.3 (1–14).
    pub id: u32,
    pub location: MembraneLocation,
    /// Sidewall parts: `[s0, s1]`, fractions of the carcass meridian from the bead (0) to the
    /// shoulder (1). Crown parts: `[0, half width]` in metres.
    pub span: [f64; 2],
    pub density: f64,
    pub thickness: f64,
    pub parent_young: f64,
    pub parent_poisson: f64,
    /// Layer 1 (at 0° to the part's R-axis) modulus along its fibres.
    pub layer1_young: f64,
    /// Layer 2 (at 90° to the R-axis) modulus along its fibres.
    pub layer2_young: f64,
    /// Shear modulus of both layers.
    pub layer_shear: f64,
    /// Angle of the part's R-axis from the meridian, degrees (0: layer 1 along the meridian,
    /// layer 2 along the hoop; belts: ±20° puts their steel layer at ±20° to the hoop).
    pub reference_angle_deg: f64,
}

/// A Mooney–Rivlin solid part (thesis Table 2.2).
#[derive(Clone, Debug, PartialEq)]
pub struct SolidPart {
    pub density: f64,
    pub c10: f64,
    pub c01: f64,
    pub poisson: f64,
}

/// Section geometry. The outer diameter and section width are the *inflated* dimensions of
/// Table 2.1 at the reference pressure; the mould shape is corrected so that the inflated FE
/// tire has them.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub outer_diameter: f64,
    pub section_width: f64,
    pub bead_seat_diameter: f64,
    pub rim_width: f64,
    pub tread_width: f64,
    pub tread_depth: f64,
    pub crown_transverse_radius: f64,
    pub belt_spacing: f64,
    pub undertread_thickness: f64,
    pub shoulder_axial: f64,
    pub shoulder_drop: f64,
    pub carcass_shoulder_axial: f64,
    pub max_width_height_fraction: f64,
    pub bead_axial_inset: f64,
    pub bead_height: f64,
    pub bead_filler_thickness: f64,
    pub bead_filler_top_thickness: f64,
    pub bead_filler_span: f64,
    /// Model each sidewall part's parent sheet as a solid layer of its thickness (bending
    /// stiffness) with the cords as a membrane on the carcass line.
    pub sidewall_parent_as_solid: bool,
    /// Correct the mould's crown radius so that the inflated outer diameter is `outer_diameter`.
    pub fit_inflated_diameter: bool,
    /// Correct the mould's sidewall bulge so that the inflated width is `section_width`.
    pub fit_inflated_width: bool,
}

/// A circumferential groove (mirrored about the mid-plane).
#[derive(Clone, Debug, PartialEq)]
pub struct Groove {
    pub center: f64,
    pub width: f64,
}

/// Rubber damping: stiffness-proportional Rayleigh damping `β = η / (2π f_ref)` on the rubber.
#[derive(Clone, Debug, PartialEq)]
pub struct Damping {
    pub loss_factor: f64,
    pub reference_frequency: f64,
    pub cord_loss_factor: f64,
}

/// Tire–surface contact law.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSettings {
    pub friction: f64,
    pub penalty_normal: f64,
    pub penalty_tangent: f64,
}

/// How much finer the Fine preset is than Full's when a tire file does not give `[mesh.fine]`.
pub const FINE_REFINEMENT: f64 = 1.5;

/// Mesh preset of one fidelity.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSettings {
    pub hoop_fine_deg: f64,
    pub hoop_coarse_deg: f64,
    pub window_half_deg: f64,
    pub grading: f64,
    pub tread_layers: usize,
    pub axial_element: f64,
    pub sidewall_elements_per_part: usize,
    pub bead_filler_elements: usize,
}

impl MeshSettings {
    /// This preset `f` times finer: the hoop spacings and the axial element divided by `f`, the
    /// element counts through the tread, along each sidewall part and in the bead filler
    /// multiplied by `f` and rounded up; the contact window and the grading kept.
    pub fn refined(&self, f: f64) -> Self {
        let count = |n: usize| (n as f64 * f).ceil() as usize;
        MeshSettings {
            hoop_fine_deg: self.hoop_fine_deg / f,
            hoop_coarse_deg: self.hoop_coarse_deg / f,
            window_half_deg: self.window_half_deg,
            grading: self.grading,
            tread_layers: count(self.tread_layers),
            axial_element: self.axial_element / f,
            sidewall_elements_per_part: count(self.sidewall_elements_per_part),
            bead_filler_elements: count(self.bead_filler_elements),
        }
    }
}

/// The record the `calibrate` command writes.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationRecord {
    pub target_ktot: f64,
    pub load: f64,
    pub fidelity: String,
    pub factor: f64,
    pub quantities: Vec<String>,
    pub ktot_before: f64,
    pub ktot_after: f64,
    pub iterations: usize,
}

/// The record `fea_offline calibrate --mass` writes: one factor on the densities so that the FE
/// tire weighs what the tire does.
#[derive(Clone, Debug, PartialEq)]
pub struct MassCalibrationRecord {
    /// The tire's weighed mass without its rim, kg.
    pub weighed_mass: f64,
    pub fidelity: String,
    pub factor: f64,
    /// What was scaled.
    pub scaled: String,
    /// The FE tire's mass before and after, kg.
    pub mass_before: f64,
    pub mass_after: f64,
}

/// The complete tire description.
#[derive(Clone, Debug, PartialEq)]
pub struct TireDescription {
    pub name: String,
    pub description: String,
    pub geometry: Geometry,
    pub grooves: Vec<Groove>,
    /// Reference inflation pressure (the thesis's 85 psi), Pa. The mould shape is fitted at it.
    pub inflation_pressure: f64,
    pub rim_mass: f64,
    pub rim_spin_inertia: f64,
    pub rim_tilt_inertia: f64,
    pub tread: SolidPart,
    pub tread_shoulder: SolidPart,
    pub undertread: SolidPart,
    pub bead_filler: SolidPart,
    pub membranes: Vec<MembranePart>,
    pub damping: Damping,
    pub contact: ContactSettings,
    pub mesh_quick: MeshSettings,
    pub mesh_full: MeshSettings,
    /// `[mesh.fine]` when the file gives it; else [`MeshSettings::refined`] of Full's by
    /// [`FINE_REFINEMENT`].
    pub mesh_fine: Option<MeshSettings>,
    pub calibration: Option<CalibrationRecord>,
    pub mass_calibration: Option<MassCalibrationRecord>,
}

/// Comments for keys of a tire file, by `section.key` ([`TireDescription::to_toml_string_with`]).
pub type KeyNotes = std::collections::BTreeMap<String, String>;

// ------------------------------------------------------------------------------- raw file

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    tire: RawTire,
    geometry: RawGeometry,
    tread_pattern: RawPattern,
    inflation: RawInflation,
    rim: RawRim,
    solid: RawSolids,
    membrane: Vec<RawMembrane>,
    damping: RawDamping,
    contact: RawContact,
    mesh: RawMeshes,
    calibration: Option<RawCalibration>,
    mass_calibration: Option<RawMassCalibration>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTire {
    name: String,
    description: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    outer_diameter_m: f64,
    section_width_m: f64,
    bead_seat_diameter_m: f64,
    rim_width_m: f64,
    tread_width_m: f64,
    tread_depth_m: f64,
    crown_transverse_radius_m: f64,
    belt_spacing_m: f64,
    undertread_thickness_m: f64,
    shoulder_axial_m: f64,
    shoulder_drop_m: f64,
    carcass_shoulder_axial_m: f64,
    max_width_height_fraction: f64,
    bead_axial_inset_m: f64,
    bead_height_m: f64,
    bead_filler_thickness_m: f64,
    bead_filler_top_thickness_m: f64,
    bead_filler_span: f64,
    sidewall_parent_as_solid: bool,
    fit_inflated_diameter: bool,
    fit_inflated_width: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPattern {
    groove_centers_m: Vec<f64>,
    groove_widths_m: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInflation {
    pressure_Pa: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRim {
    mass_kg: f64,
    spin_inertia_kg_m2: f64,
    tilt_inertia_kg_m2: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolid {
    density_kg_m3: f64,
    c10_Pa: f64,
    c01_Pa: f64,
    poisson: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolids {
    tread: RawSolid,
    tread_shoulder: RawSolid,
    undertread: RawSolid,
    bead_filler: RawSolid,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMembrane {
    id: u32,
    location: String,
    span: [f64; 2],
    density_kg_m3: f64,
    thickness_m: f64,
    parent_young_Pa: f64,
    parent_poisson: f64,
    layer1_young_Pa: f64,
    layer2_young_Pa: f64,
    layer_shear_modulus_Pa: f64,
    reference_angle_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDamping {
    loss_factor: f64,
    reference_frequency_Hz: f64,
    cord_loss_factor: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    friction: f64,
    penalty_normal_Pa_per_m: f64,
    penalty_tangent_Pa_per_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    hoop_fine_deg: f64,
    hoop_coarse_deg: f64,
    window_half_deg: f64,
    grading: f64,
    tread_layers: usize,
    axial_element_m: f64,
    sidewall_elements_per_part: usize,
    bead_filler_elements: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMeshes {
    quick: RawMesh,
    full: RawMesh,
    fine: Option<RawMesh>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCalibration {
    target_ktot_N_per_m: f64,
    load_N: f64,
    fidelity: String,
    factor: f64,
    quantities: Vec<String>,
    ktot_before_N_per_m: f64,
    ktot_after_N_per_m: f64,
    iterations: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMassCalibration {
    weighed_mass_kg: f64,
    fidelity: String,
    factor: f64,
    scaled: String,
    mass_before_kg: f64,
    mass_after_kg: f64,
}

struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn err(&self, section: &str, key: &str, value: impl std::fmt::Display, rule: &str) -> FeError {
        FeError::Input {
            file: self.file.to_string(),
            message: format!("[{section}] `{key}` = {value}: {rule}"),
        }
    }
    fn pos(&self, section: &str, key: &str, v: f64) -> Result<f64, FeError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(section, key, v, "must be a finite number > 0"))
        }
    }
    fn nonneg(&self, section: &str, key: &str, v: f64) -> Result<f64, FeError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(section, key, v, "must be a finite number >= 0"))
        }
    }
    fn between(&self, section: &str, key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, FeError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(section, key, v, &format!("must lie within [{lo}, {hi}]")))
        }
    }
    fn solid(&self, name: &str, r: &RawSolid) -> Result<SolidPart, FeError> {
        let s = format!("solid.{name}");
        Ok(SolidPart {
            density: self.pos(&s, "density_kg_m3", r.density_kg_m3)?,
            c10: self.nonneg(&s, "c10_Pa", r.c10_Pa)?,
            c01: self.nonneg(&s, "c01_Pa", r.c01_Pa)?,
            poisson: if r.poisson.is_finite() && r.poisson > 0.0 && r.poisson < 0.5 {
                r.poisson
            } else {
                return Err(self.err(&s, "poisson", r.poisson, "must lie in (0, 0.5)"));
            },
        })
        .and_then(|p| {
            if p.c10 + p.c01 > 0.0 {
                Ok(p)
            } else {
                Err(self.err(&s, "c10_Pa + c01_Pa", p.c10 + p.c01, "must be > 0"))
            }
        })
    }
    fn mesh(&self, name: &str, r: &RawMesh) -> Result<MeshSettings, FeError> {
        let s = format!("mesh.{name}");
        let m = MeshSettings {
            hoop_fine_deg: self.between(&s, "hoop_fine_deg", r.hoop_fine_deg, 0.2, 20.0)?,
            hoop_coarse_deg: self.between(&s, "hoop_coarse_deg", r.hoop_coarse_deg, 0.2, 45.0)?,
            window_half_deg: self.between(&s, "window_half_deg", r.window_half_deg, 5.0, 170.0)?,
            grading: self.between(&s, "grading", r.grading, 1.0, 2.0)?,
            tread_layers: r.tread_layers,
            axial_element: self.between(&s, "axial_element_m", r.axial_element_m, 0.002, 0.1)?,
            sidewall_elements_per_part: r.sidewall_elements_per_part,
            bead_filler_elements: r.bead_filler_elements,
        };
        if !(1..=6).contains(&m.tread_layers) {
            return Err(self.err(&s, "tread_layers", m.tread_layers, "must be 1 … 6"));
        }
        if !(1..=8).contains(&m.sidewall_elements_per_part) {
            return Err(self.err(
                &s,
                "sidewall_elements_per_part",
                m.sidewall_elements_per_part,
                "must be 1 … 8",
            ));
        }
        if !(1..=8).contains(&m.bead_filler_elements) {
            return Err(self.err(&s, "bead_filler_elements", m.bead_filler_elements, "must be 1 … 8"));
        }
        if m.hoop_coarse_deg < m.hoop_fine_deg {
            return Err(self.err(&s, "hoop_coarse_deg", m.hoop_coarse_deg, "must be >= hoop_fine_deg"));
        }
        Ok(m)
    }

    /// `[geometry]`, each value in its range, the dimensions consistent with each other.
    fn geometry(&self, g: &RawGeometry) -> Result<Geometry, FeError> {
        let gs = "geometry";
        let geometry = Geometry {
            outer_diameter: self.between(gs, "outer_diameter_m", g.outer_diameter_m, 0.3, 4.0)?,
            section_width: self.between(gs, "section_width_m", g.section_width_m, 0.05, 2.0)?,
            bead_seat_diameter: self.between(gs, "bead_seat_diameter_m", g.bead_seat_diameter_m, 0.1, 3.0)?,
            rim_width: self.pos(gs, "rim_width_m", g.rim_width_m)?,
            tread_width: self.pos(gs, "tread_width_m", g.tread_width_m)?,
            tread_depth: self.between(gs, "tread_depth_m", g.tread_depth_m, 0.002, 0.2)?,
            crown_transverse_radius: self.pos(gs, "crown_transverse_radius_m", g.crown_transverse_radius_m)?,
            belt_spacing: self.between(gs, "belt_spacing_m", g.belt_spacing_m, 0.001, 0.05)?,
            undertread_thickness: self.between(gs, "undertread_thickness_m", g.undertread_thickness_m, 0.001, 0.05)?,
            shoulder_axial: self.pos(gs, "shoulder_axial_m", g.shoulder_axial_m)?,
            shoulder_drop: self.nonneg(gs, "shoulder_drop_m", g.shoulder_drop_m)?,
            carcass_shoulder_axial: self.pos(gs, "carcass_shoulder_axial_m", g.carcass_shoulder_axial_m)?,
            max_width_height_fraction: self.between(
                gs,
                "max_width_height_fraction",
                g.max_width_height_fraction,
                0.15,
                0.8,
            )?,
            bead_axial_inset: self.nonneg(gs, "bead_axial_inset_m", g.bead_axial_inset_m)?,
            bead_height: self.nonneg(gs, "bead_height_m", g.bead_height_m)?,
            bead_filler_thickness: self.pos(gs, "bead_filler_thickness_m", g.bead_filler_thickness_m)?,
            bead_filler_top_thickness: self.pos(gs, "bead_filler_top_thickness_m", g.bead_filler_top_thickness_m)?,
            bead_filler_span: self.between(gs, "bead_filler_span", g.bead_filler_span, 0.01, 0.6)?,
            sidewall_parent_as_solid: g.sidewall_parent_as_solid,
            fit_inflated_diameter: g.fit_inflated_diameter,
            fit_inflated_width: g.fit_inflated_width,
        };
        if geometry.bead_seat_diameter >= geometry.outer_diameter {
            return Err(self.err(
                gs,
                "bead_seat_diameter_m",
                geometry.bead_seat_diameter,
                "must be smaller than outer_diameter_m",
            ));
        }
        if geometry.tread_width >= geometry.section_width {
            return Err(self.err(
                gs,
                "tread_width_m",
                geometry.tread_width,
                "must be smaller than section_width_m",
            ));
        }
        if geometry.shoulder_axial <= geometry.tread_width / 2.0
            || geometry.shoulder_axial >= geometry.section_width / 2.0
        {
            return Err(self.err(
                gs,
                "shoulder_axial_m",
                geometry.shoulder_axial,
                "must lie between tread_width_m/2 and section_width_m/2",
            ));
        }
        if geometry.carcass_shoulder_axial <= geometry.tread_width / 2.0
            || geometry.carcass_shoulder_axial >= geometry.section_width / 2.0
        {
            return Err(self.err(
                gs,
                "carcass_shoulder_axial_m",
                geometry.carcass_shoulder_axial,
                "must lie between tread_width_m/2 and section_width_m/2",
            ));
        }
        if geometry.rim_width / 2.0 - geometry.bead_axial_inset <= 0.0 {
            return Err(self.err(
                gs,
                "bead_axial_inset_m",
                geometry.bead_axial_inset,
                "must be smaller than rim_width_m/2",
            ));
        }
        Ok(geometry)
    }

    /// `[tread_pattern]`: the grooves, sorted, not overlapping, inside the tread half-width.
    fn grooves(&self, p: &RawPattern, tread_width: f64) -> Result<Vec<Groove>, FeError> {
        if p.groove_centers_m.len() != p.groove_widths_m.len() {
            return Err(self.err(
                "tread_pattern",
                "groove_widths_m",
                format!("{:?}", p.groove_widths_m),
                "needs one width per groove centre",
            ));
        }
        let mut grooves = Vec::new();
        let half = tread_width / 2.0;
        let mut last = 0.0;
        for (k, (&cz, &w)) in p.groove_centers_m.iter().zip(&p.groove_widths_m).enumerate() {
            let cz = self.pos("tread_pattern", &format!("groove_centers_m[{k}]"), cz)?;
            let w = self.pos("tread_pattern", &format!("groove_widths_m[{k}]"), w)?;
            if cz - w / 2.0 <= last || cz + w / 2.0 >= half {
                return Err(self.err(
                    "tread_pattern",
                    &format!("groove_centers_m[{k}]"),
                    cz,
                    "grooves must be sorted, not overlap, and lie inside the tread half-width",
                ));
            }
            last = cz + w / 2.0;
            grooves.push(Groove { center: cz, width: w });
        }
        Ok(grooves)
    }

    /// The `[[membrane]]` parts, each valid for its location; the sidewall parts tile [0, 1]
    /// and one part is on the inner crown level.
    fn membranes(&self, raw: &[RawMembrane], carcass_shoulder_axial: f64) -> Result<Vec<MembranePart>, FeError> {
        let mut membranes = Vec::new();
        for (k, m) in raw.iter().enumerate() {
            let s = format!("membrane[{k}] (id {})", m.id);
            let location = MembraneLocation::parse(&m.location).ok_or_else(|| {
                self.err(
                    &s,
                    "location",
                    &m.location,
                    "must be \"sidewall\", \"crown_inner\" or \"crown_outer\"",
                )
            })?;
            if membranes.iter().any(|p: &MembranePart| p.id == m.id) {
                return Err(self.err(&s, "id", m.id, "is used twice"));
            }
            let span = m.span;
            match location {
                MembraneLocation::Sidewall => {
                    if !(span[0] >= 0.0 && span[1] > span[0] && span[1] <= 1.0) {
                        return Err(self.err(
                            &s,
                            "span",
                            format!("{span:?}"),
                            "sidewall span must be [s0, s1] with 0 <= s0 < s1 <= 1",
                        ));
                    }
                }
                _ => {
                    if !(span[0] == 0.0 && span[1] > 0.0 && span[1] <= carcass_shoulder_axial + 1e-12) {
                        return Err(self.err(
                            &s,
                            "span",
                            format!("{span:?}"),
                            "crown span must be [0, half width] with the half width <= carcass_shoulder_axial_m",
                        ));
                    }
                }
            }
            let part = MembranePart {
                id: m.id,
                location,
                span,
                density: self.pos(&s, "density_kg_m3", m.density_kg_m3)?,
                thickness: self.pos(&s, "thickness_m", m.thickness_m)?,
                parent_young: self.nonneg(&s, "parent_young_Pa", m.parent_young_Pa)?,
                parent_poisson: self.between(&s, "parent_poisson", m.parent_poisson, 0.0, 0.499)?,
                layer1_young: self.pos(&s, "layer1_young_Pa", m.layer1_young_Pa)?,
                layer2_young: self.pos(&s, "layer2_young_Pa", m.layer2_young_Pa)?,
                layer_shear: self.pos(&s, "layer_shear_modulus_Pa", m.layer_shear_modulus_Pa)?,
                reference_angle_deg: self.between(&s, "reference_angle_deg", m.reference_angle_deg, -90.0, 90.0)?,
            };
            membranes.push(part);
        }
        // the sidewall parts must tile [0, 1]
        let mut sw: Vec<&MembranePart> = membranes
            .iter()
            .filter(|m| m.location == MembraneLocation::Sidewall)
            .collect();
        sw.sort_by(|a, b| a.span[0].total_cmp(&b.span[0]));
        let mut s_end = 0.0;
        for m in &sw {
            if (m.span[0] - s_end).abs() > 1e-9 {
                return Err(self.err(
                    &format!("membrane (id {})", m.id),
                    "span",
                    format!("{:?}", m.span),
                    &format!(
                        "the sidewall parts must tile [0, 1] without gaps or overlaps (previous part ends at {s_end})"
                    ),
                ));
            }
            s_end = m.span[1];
        }
        if sw.is_empty() || (s_end - 1.0).abs() > 1e-9 {
            return Err(self.err(
                "membrane",
                "span",
                s_end,
                "the sidewall parts must reach the shoulder (1.0)",
            ));
        }
        if !membranes.iter().any(|m| m.location == MembraneLocation::CrownInner) {
            return Err(self.err(
                "membrane",
                "location",
                "crown_inner",
                "at least one part (the crown carcass) must be on the inner crown level",
            ));
        }
        Ok(membranes)
    }

    /// `[mass_calibration]`, when present.
    fn mass_calibration(&self, raw: Option<RawMassCalibration>) -> Result<Option<MassCalibrationRecord>, FeError> {
        const S: &str = "mass_calibration";
        Ok(match raw {
            None => None,
            Some(r) => Some(MassCalibrationRecord {
                weighed_mass: self.pos(S, "weighed_mass_kg", r.weighed_mass_kg)?,
                fidelity: r.fidelity,
                factor: self.pos(S, "factor", r.factor)?,
                scaled: r.scaled,
                mass_before: self.pos(S, "mass_before_kg", r.mass_before_kg)?,
                mass_after: self.pos(S, "mass_after_kg", r.mass_after_kg)?,
            }),
        })
    }

    /// `[calibration]`, when present.
    fn calibration(&self, raw: Option<RawCalibration>) -> Result<Option<CalibrationRecord>, FeError> {
        Ok(match raw {
            None => None,
            Some(r) => Some(CalibrationRecord {
                target_ktot: self.pos("calibration", "target_ktot_N_per_m", r.target_ktot_N_per_m)?,
                load: self.pos("calibration", "load_N", r.load_N)?,
                fidelity: r.fidelity,
                factor: self.pos("calibration", "factor", r.factor)?,
                quantities: r.quantities,
                ktot_before: self.pos("calibration", "ktot_before_N_per_m", r.ktot_before_N_per_m)?,
                ktot_after: self.pos("calibration", "ktot_after_N_per_m", r.ktot_after_N_per_m)?,
                iterations: r.iterations,
            }),
        })
    }
}

impl TireDescription {
    /// Reads and validates a tire file.
    pub fn from_file(path: &Path) -> Result<Self, FeError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FeError::Input {
            file: file.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses and validates TOML text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, FeError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| FeError::Input {
            file: file.into(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        let c = Checker { file };
        let geometry = c.geometry(&raw.geometry)?;
        let grooves = c.grooves(&raw.tread_pattern, geometry.tread_width)?;
        let inflation_pressure = c.pos("inflation", "pressure_Pa", raw.inflation.pressure_Pa)?;
        let rim_mass = c.pos("rim", "mass_kg", raw.rim.mass_kg)?;
        let rim_spin_inertia = c.pos("rim", "spin_inertia_kg_m2", raw.rim.spin_inertia_kg_m2)?;
        let rim_tilt_inertia = c.pos("rim", "tilt_inertia_kg_m2", raw.rim.tilt_inertia_kg_m2)?;
        let tread = c.solid("tread", &raw.solid.tread)?;
        let tread_shoulder = c.solid("tread_shoulder", &raw.solid.tread_shoulder)?;
        let undertread = c.solid("undertread", &raw.solid.undertread)?;
        let bead_filler = c.solid("bead_filler", &raw.solid.bead_filler)?;
        let membranes = c.membranes(&raw.membrane, geometry.carcass_shoulder_axial)?;
        let d = &raw.damping;
        let damping = Damping {
            loss_factor: c.between("damping", "loss_factor", d.loss_factor, 0.0, 2.0)?,
            reference_frequency: c.pos("damping", "reference_frequency_Hz", d.reference_frequency_Hz)?,
            cord_loss_factor: c.between("damping", "cord_loss_factor", d.cord_loss_factor, 0.0, 2.0)?,
        };
        let ct = &raw.contact;
        let contact = ContactSettings {
            friction: c.between("contact", "friction", ct.friction, 0.0, 3.0)?,
            penalty_normal: c.pos("contact", "penalty_normal_Pa_per_m", ct.penalty_normal_Pa_per_m)?,
            penalty_tangent: c.pos("contact", "penalty_tangent_Pa_per_m", ct.penalty_tangent_Pa_per_m)?,
        };
        let mesh_quick = c.mesh("quick", &raw.mesh.quick)?;
        let mesh_full = c.mesh("full", &raw.mesh.full)?;
        let mesh_fine = raw.mesh.fine.as_ref().map(|m| c.mesh("fine", m)).transpose()?;
        let calibration = c.calibration(raw.calibration)?;
        let mass_calibration = c.mass_calibration(raw.mass_calibration)?;
        Ok(TireDescription {
            name: raw.tire.name,
            description: raw.tire.description,
            geometry,
            grooves,
            inflation_pressure,
            rim_mass,
            rim_spin_inertia,
            rim_tilt_inertia,
            tread,
            tread_shoulder,
            undertread,
            bead_filler,
            membranes,
            damping,
            contact,
            mesh_quick,
            mesh_full,
            mesh_fine,
            calibration,
            mass_calibration,
        })
    }

    /// The mesh preset of a fidelity.
    pub fn mesh(&self, fidelity: super::Fidelity) -> MeshSettings {
        match fidelity {
            super::Fidelity::Quick => self.mesh_quick.clone(),
            super::Fidelity::Full => self.mesh_full.clone(),
            super::Fidelity::Fine => self
                .mesh_fine
                .clone()
                .unwrap_or_else(|| self.mesh_full.refined(FINE_REFINEMENT)),
        }
    }

    /// The membrane part with Table 2.3 id `id`.
    pub fn membrane(&self, id: u32) -> Option<&MembranePart> {
        self.membranes.iter().find(|m| m.id == id)
    }

    /// The complete, commented TOML file (reads back to `self`), section by section.
    pub fn to_toml_string(&self) -> String {
        self.to_toml_string_with(&KeyNotes::new())
    }

    /// [`TireDescription::to_toml_string`] with the comments of the keys in `notes` (`geometry.*`,
    /// `inflation.pressure_Pa`, `rim.*`, `tread_pattern`) replaced by the notes: a tire whose values
    /// come from other sources than the thesis's (`sizing`) says so key by key. With notes the
    /// header comment is left to the caller.
    pub fn to_toml_string_with(&self, notes: &KeyNotes) -> String {
        let mut s = String::new();
        if notes.is_empty() {
            s.push_str("# FE truck tire description for fea_offline (read by `fea_offline::tire::TireDescription`).\n");
            s.push_str(
                "# SI units, written in the key names. Source: J. Slade, MS thesis, Penn State 2009 (Slade 2009,\n",
            );
            s.push_str(
                "# Table 2.1 geometry, Table 2.2 Mooney-Rivlin solids, Table 2.3 layered membranes); every value\n",
            );
            s.push_str("# the thesis does not give is a documented choice (see TIRE.md).\n\n");
        }
        s.push_str("[tire]\n");
        s.push_str(&format!("name = {:?}\n", self.name));
        s.push_str(&format!("description = {:?}\n\n", self.description));
        self.write_geometry(&mut s, notes);
        self.write_pattern_inflation_rim(&mut s, notes);
        self.write_solids(&mut s);
        self.write_membranes(&mut s);
        self.write_damping_contact(&mut s);
        self.write_meshes(&mut s);
        self.write_calibration(&mut s);
        self.write_mass_calibration(&mut s);
        s
    }

    /// The description written again over a file it was read from, keeping that file's own
    /// words: for a file `new-tire` wrote (its header and each sized key's comment say where the
    /// value came from), the header and the per-key comments are carried over, so that a tool
    /// rewriting the file (`fea_offline calibrate`) does not put the template's sources on
    /// another tire's values. Any other file is written as [`Self::to_toml_string`] writes it.
    pub fn to_toml_string_over(&self, original: &str) -> String {
        if !original
            .lines()
            .next()
            .is_some_and(|l| l.starts_with('#') && l.contains("written by `fea_offline new-tire`"))
        {
            return self.to_toml_string();
        }
        let header: String = original
            .lines()
            .take_while(|l| l.starts_with('#') || l.trim().is_empty())
            .map(|l| format!("{l}\n"))
            .collect();
        header + &self.to_toml_string_with(&key_notes_of(original))
    }

    /// `[geometry]`: Table 2.1's dimensions and the shape choices.
    fn write_geometry(&self, s: &mut String, notes: &KeyNotes) {
        let g = &self.geometry;
        s.push_str("[geometry]\n");
        if notes.is_empty() {
            s.push_str(
                "# Table 2.1 (inflated dimensions; the mould is corrected so that the inflated FE tire has them)\n",
            );
        } else {
            s.push_str("# inflated dimensions (the mould is corrected so that the inflated FE tire has them)\n");
        }
        // `key = value`, the comment aligned as `key = {}` padded to `col` characters
        let line_at = |s: &mut String, col: usize, key: &str, value: String, comment: &str| {
            let c = notes
                .get(&format!("geometry.{key}"))
                .map(String::as_str)
                .unwrap_or(comment);
            let pad = " ".repeat(col.saturating_sub(key.len() + 5).max(1));
            s.push_str(&format!("{key} = {value}{pad}# {c}\n"));
        };
        let line = |s: &mut String, key: &str, value: String, comment: &str| line_at(s, 31, key, value, comment);
        line(
            s,
            "outer_diameter_m",
            num(g.outer_diameter),
            "Table 2.1 overall diameter (R0 = 0.546 m)",
        );
        line(
            s,
            "section_width_m",
            num(g.section_width),
            "Table 2.1 overall width (sidewall outer surface)",
        );
        line(
            s,
            "bead_seat_diameter_m",
            num(g.bead_seat_diameter),
            "22.5 in rim bead-seat diameter (published tire-design figure)",
        );
        line(s, "rim_width_m", num(g.rim_width), "Table 2.1 (9.00 in)");
        line(
            s,
            "tread_width_m",
            num(g.tread_width),
            "published tread width of this tire class",
        );
        line(
            s,
            "tread_depth_m",
            num(g.tread_depth),
            "Table 2.1; the grooves are full depth",
        );
        s.push_str("# choices (no thesis figure), see TIRE.md\n");
        line(
            s,
            "crown_transverse_radius_m",
            num(g.crown_transverse_radius),
            "transverse radius of the tread profile (truck drive tires 0.6-1.0 m)",
        );
        line(
            s,
            "belt_spacing_m",
            num(g.belt_spacing),
            "radial distance inner belt level (carcass, belts 11-12) -> outer level (belts 13-14)",
        );
        line(
            s,
            "undertread_thickness_m",
            num(g.undertread_thickness),
            "outer belt level -> tread base",
        );
        line(
            s,
            "shoulder_axial_m",
            num(g.shoulder_axial),
            "half-width of the tread-shoulder block at the tread base",
        );
        line(
            s,
            "shoulder_drop_m",
            num(g.shoulder_drop),
            "rounding of the shoulder's outer corner",
        );
        line(
            s,
            "carcass_shoulder_axial_m",
            num(g.carcass_shoulder_axial),
            "where the sidewall ply leaves the crown (half-width)",
        );
        line(
            s,
            "max_width_height_fraction",
            num(g.max_width_height_fraction),
            "height of the maximum section width above the bead seat / section height",
        );
        line(
            s,
            "bead_axial_inset_m",
            num(g.bead_axial_inset),
            "bead (rim contact) inside the rim flange",
        );
        line(s, "bead_height_m", num(g.bead_height), "bead point above the bead seat");
        line(
            s,
            "bead_filler_thickness_m",
            num(g.bead_filler_thickness),
            "bead filler (apex) thickness at the bead",
        );
        line(
            s,
            "bead_filler_top_thickness_m",
            num(g.bead_filler_top_thickness),
            "... at its top",
        );
        line(
            s,
            "bead_filler_span",
            num(g.bead_filler_span),
            "bead filler height as a fraction of the sidewall meridian",
        );
        line_at(
            s,
            30,
            "sidewall_parent_as_solid",
            g.sidewall_parent_as_solid.to_string(),
            "sidewall parts: parent sheet (E, nu, rho, thickness of Table 2.3) as a solid layer",
        );
        s.push_str("                                 # outside the carcass line, cords as membranes on it (bending stiffness: no wrinkling)\n");
        line(
            s,
            "fit_inflated_diameter",
            g.fit_inflated_diameter.to_string(),
            "correct the mould's crown radius so that the inflated outer diameter is outer_diameter_m",
        );
        line_at(
            s,
            30,
            "fit_inflated_width",
            g.fit_inflated_width.to_string(),
            "correct the sidewall bulge for section_width_m (false: the nominal section is the",
        );
        s.push_str("                                 # stress-free shape; with Table 2.3's carcass moduli the sidewall stretches ~10 % at 85 psi)\n\n");
    }

    /// `[tread_pattern]`, `[inflation]` and `[rim]`.
    fn write_pattern_inflation_rim(&self, s: &mut String, notes: &KeyNotes) {
        s.push_str("[tread_pattern]\n");
        match notes.get("tread_pattern") {
            Some(n) => s.push_str(&format!("# {n}\n")),
            None => {
                s.push_str(
                    "# The thesis's lug pattern (rectangular lugs, V grooves) simplified to full-depth circumferential\n",
                );
                s.push_str(
                    "# grooves (mirrored about the mid-plane): about 20 % void, as drive treads; no lateral grooves.\n",
                );
            }
        }
        s.push_str(&format!(
            "groove_centers_m = {:?}\n",
            self.grooves.iter().map(|g| g.center).collect::<Vec<_>>()
        ));
        s.push_str(&format!(
            "groove_widths_m = {:?}\n\n",
            self.grooves.iter().map(|g| g.width).collect::<Vec<_>>()
        ));
        let note = |key: &str, default: &str| notes.get(key).cloned().unwrap_or_else(|| default.to_string());
        s.push_str("[inflation]\n");
        s.push_str(&format!(
            "pressure_Pa = {}   # {}\n\n",
            num(self.inflation_pressure),
            note(
                "inflation.pressure_Pa",
                "85 psi, every rigid-ring test of the thesis (follower pressure on the cavity)"
            )
        ));
        s.push_str("[rim]\n");
        if notes.is_empty() {
            s.push_str("# rigid and not modelled (the beads are fixed to it); values of Slade 2009, Table 5.4\n");
            s.push_str(&format!("mass_kg = {}\n", num(self.rim_mass)));
            s.push_str(&format!("spin_inertia_kg_m2 = {}\n", num(self.rim_spin_inertia)));
            s.push_str(&format!("tilt_inertia_kg_m2 = {}\n\n", num(self.rim_tilt_inertia)));
            return;
        }
        s.push_str("# rigid and not modelled (the beads are fixed to it)\n");
        for (key, v) in [
            ("mass_kg", self.rim_mass),
            ("spin_inertia_kg_m2", self.rim_spin_inertia),
            ("tilt_inertia_kg_m2", self.rim_tilt_inertia),
        ] {
            s.push_str(&format!("{key} = {} # {}\n", num(v), note(&format!("rim.{key}"), "")));
        }
        s.push('\n');
    }

    /// The Mooney–Rivlin solids `[solid.*]` (Table 2.2).
    fn write_solids(&self, s: &mut String) {
        s.push_str(
            "# Mooney-Rivlin solids, Table 2.2 (C10, C01 printed in MPa; bulk modulus from the Poisson ratio)\n",
        );
        for (name, p) in [
            ("tread", &self.tread),
            ("tread_shoulder", &self.tread_shoulder),
            ("undertread", &self.undertread),
            ("bead_filler", &self.bead_filler),
        ] {
            s.push_str(&format!("[solid.{name}]\n"));
            s.push_str(&format!(
                "density_kg_m3 = {}\nc10_Pa = {}\nc01_Pa = {}\npoisson = {}\n\n",
                num(p.density),
                num(p.c10),
                num(p.c01),
                num(p.poisson)
            ));
        }
    }

    /// The layered membranes `[[membrane]]` (Table 2.3).
    fn write_membranes(&self, s: &mut String) {
        s.push_str("# Layered membranes, Table 2.3: rubber parent sheet (E, nu) plus layer 1 at 0 deg and layer 2 at 90 deg to\n");
        s.push_str(
            "# the part's R-axis, each layer spanning the membrane thickness. The R-axis is the meridian rotated by\n",
        );
        s.push_str(
            "# reference_angle_deg (0 for the carcass: layer 1 = radial cords; +-20 for the belts: their steel\n",
        );
        s.push_str(
            "# layer 2 at +-20 deg to the hoop, the thesis's working angle). Sidewall spans are fractions of the\n",
        );
        s.push_str(
            "# carcass meridian from the bead (0) to the shoulder (1); crown spans are [0, half width] in metres.\n",
        );
        for m in &self.membranes {
            s.push_str("\n[[membrane]]\n");
            s.push_str(&format!(
                "id = {}\nlocation = {:?}\nspan = [{}, {}]\n",
                m.id,
                m.location.name(),
                num(m.span[0]),
                num(m.span[1])
            ));
            s.push_str(&format!(
                "density_kg_m3 = {}\nthickness_m = {}\nparent_young_Pa = {}\nparent_poisson = {}\nlayer1_young_Pa = {}\nlayer2_young_Pa = {}\nlayer_shear_modulus_Pa = {}\nreference_angle_deg = {}\n",
                num(m.density),
                num(m.thickness),
                num(m.parent_young),
                num(m.parent_poisson),
                num(m.layer1_young),
                num(m.layer2_young),
                num(m.layer_shear),
                num(m.reference_angle_deg)
            ));
        }
    }

    /// `[damping]` and `[contact]`.
    fn write_damping_contact(&self, s: &mut String) {
        s.push_str("\n[damping]\n");
        s.push_str(
            "# No thesis figure. Rubber: stiffness-proportional Rayleigh beta = loss_factor / (2 pi f_ref) on every\n",
        );
        s.push_str(
            "# Mooney-Rivlin part and on the membranes' rubber parent sheet (tan delta ~ 0.1 of tread compounds at\n",
        );
        s.push_str("# 10-100 Hz; f_ref in the band of the sidewall modes, 13-35 Hz). Cord layers: cord_loss_factor.\n");
        s.push_str(&format!(
            "loss_factor = {}\nreference_frequency_Hz = {}\ncord_loss_factor = {}\n\n",
            num(self.damping.loss_factor),
            num(self.damping.reference_frequency),
            num(self.damping.cord_loss_factor)
        ));
        s.push_str("[contact]\n");
        s.push_str("# thesis: friction 0.8 everywhere. Penalties (no thesis figure): normal ~ 12x the compression stiffness per\n");
        s.push_str(
            "# area of the ribs (~1.6e9 Pa/m): penetration 0.025 mm at 0.5 MPa; tangential 9x the tread's shear\n",
        );
        s.push_str(
            "# stiffness per area (G/h ~ 2.3e8 Pa/m) and 100x the whole tire's contact shear stiffness per area (kcx\n",
        );
        s.push_str("# over the patch ~ 2e7 Pa/m): ~1 % extra compliance on kk, and it keeps Newton's stick/slip iterations short\n");
        s.push_str(&format!(
            "friction = {}\npenalty_normal_Pa_per_m = {}\npenalty_tangent_Pa_per_m = {}\n\n",
            num(self.contact.friction),
            num(self.contact.penalty_normal),
            num(self.contact.penalty_tangent)
        ));
    }

    /// The mesh presets `[mesh.quick]` and `[mesh.full]`.
    fn write_meshes(&self, s: &mut String) {
        s.push_str("# Mesh presets. Hoop: fine spacing over the contact window (centred at the bottom), graded to the coarse\n");
        s.push_str("# spacing elsewhere; the rolling tests extend the window forward by the rolled angle.\n");
        let meshes = [
            ("quick", Some(&self.mesh_quick)),
            ("full", Some(&self.mesh_full)),
            ("fine", self.mesh_fine.as_ref()),
        ];
        for (name, m) in meshes.iter().filter_map(|(n, m)| m.map(|m| (*n, m))) {
            s.push_str(&format!("[mesh.{name}]\n"));
            s.push_str(&format!(
                "hoop_fine_deg = {}\nhoop_coarse_deg = {}\nwindow_half_deg = {}\ngrading = {}\ntread_layers = {}\naxial_element_m = {}\nsidewall_elements_per_part = {}\nbead_filler_elements = {}\n\n",
                num(m.hoop_fine_deg),
                num(m.hoop_coarse_deg),
                num(m.window_half_deg),
                num(m.grading),
                m.tread_layers,
                num(m.axial_element),
                m.sidewall_elements_per_part,
                m.bead_filler_elements
            ));
        }
    }

    /// `[mass_calibration]`, when the densities were calibrated to a weighed mass.
    fn write_mass_calibration(&self, s: &mut String) {
        if let Some(c) = &self.mass_calibration {
            s.push_str("\n[mass_calibration]\n");
            s.push_str(
                "# written by `fea_offline calibrate --mass`: the densities named in `scaled` were multiplied by\n",
            );
            s.push_str("# `factor` so that the FE tire (no rim) weighs weighed_mass_kg; nothing else was tuned\n");
            s.push_str(&format!(
                "weighed_mass_kg = {}\nfidelity = {:?}\nfactor = {}\nscaled = {:?}\nmass_before_kg = {}\nmass_after_kg = {}\n",
                num(c.weighed_mass),
                c.fidelity,
                num(c.factor),
                c.scaled,
                num(c.mass_before),
                num(c.mass_after)
            ));
        }
    }

    /// `[calibration]`, when the tire was calibrated.
    fn write_calibration(&self, s: &mut String) {
        if let Some(c) = &self.calibration {
            s.push_str("[calibration]\n");
            s.push_str(
                "# written by `fea_offline calibrate`: the named quantities were scaled by `factor` so that the\n",
            );
            s.push_str(
                "# load-deflection slope at load_N equals target_ktot_N_per_m (Slade 2009, ch. 2; nothing else was tuned)\n",
            );
            s.push_str(&format!(
                "target_ktot_N_per_m = {}\nload_N = {}\nfidelity = {:?}\nfactor = {}\nquantities = {:?}\nktot_before_N_per_m = {}\nktot_after_N_per_m = {}\niterations = {}\n",
                num(c.target_ktot),
                num(c.load),
                c.fidelity,
                num(c.factor),
                c.quantities,
                num(c.ktot_before),
                num(c.ktot_after),
                c.iterations
            ));
        }
    }
}

/// The per-key comments of a tire file, as [`TireDescription::to_toml_string_with`] takes them:
/// `section.key` → the comment after `key = value`, and `tread_pattern` → the first comment line
/// of that section.
fn key_notes_of(text: &str) -> KeyNotes {
    let mut notes = KeyNotes::new();
    let mut section = "";
    let mut first_in_section = false;
    for line in text.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            section = name;
            first_in_section = true;
            continue;
        }
        if let Some(comment) = t.strip_prefix("# ") {
            if first_in_section && section == "tread_pattern" {
                notes.insert(section.to_string(), comment.to_string());
            }
            first_in_section = false;
            continue;
        }
        first_in_section = false;
        if let (Some((key, _)), Some((_, comment)), true) = (
            t.split_once(" = "),
            t.split_once(" # "),
            matches!(section, "geometry" | "inflation" | "rim"),
        ) {
            notes.insert(format!("{section}.{}", key.trim()), comment.trim().to_string());
        }
    }
    notes
}

/// A number as the file writes it (`{:?}`: the shortest text that reads back to the same value).
fn num(v: f64) -> String {
    format!("{v:?}")
}

//! Soil description files (`fea_offline/soils/*.toml`): the thesis's elastic–perfectly plastic
//! solid (Table 3.1) and a Drucker–Prager alternative, with the Bekker terrain the plate test
//! compares with. Units are in the key names; [`Soil`] holds SI values.
//!
//! ```toml
//! name = "dense_sand"
//! description = "dense sand / sandy loam (Slade 2009, Table 3.1)"
//! default_model = "cam_clay"       # "j2" | "drucker_prager" | "mohr_coulomb" | "cam_clay"
//! bekker_reference = "sandy_loam"  # dry_sand | sandy_loam | heavy_clay
//! [elastic]
//! bulk_modulus_MPa = 15.0
//! shear_modulus_MPa = 9.0
//! young_modulus_printed_MPa = 22.0 # checked against 9KG/(3K+G) within 5 %
//! density_kg_per_m3 = 1600.0
//! [j2]
//! yield_stress_kPa = 16.0
//! source = "…"
//! [drucker_prager]
//! cohesion_kPa = 1.72
//! friction_angle_deg = 29.0
//! dilatancy_angle_deg = 0.0        # plastic potential's angle, 0 ≤ ψ ≤ φ (ψ = φ: associative)
//! void_ratio = 0.905               # optional, with the next: the dilatancy cut-off
//! critical_void_ratio = 1.0        # dilation stops at εᵖᵥ = ln((1 + e_cs)/(1 + e₀))
//! matching = "plane_strain"        # plane_strain | outer_cone | inner_cone
//! source = "…"
//! [cam_clay]                        # optional: modified Cam-clay (compaction hardening)
//! compression_index_lambda = 0.125  # λ: normal compression line, specific volume per ln P
//! swelling_index_kappa = 0.046      # κ: unloading–reloading line
//! specific_volume = 1.905           # v = 1 + e at the reference state
//! preconsolidation_kPa = 36.5       # P_c0: the initial ellipse's compressive end
//! source = "…"
//! ```
//!
//! The Cam-clay critical-state line is the Mohr–Coulomb strength of the same file in triaxial
//! compression, where M is defined (`M = √3 η = 6 sin φ / (3 − sin φ)` with the outer cone's `η`,
//! tension strength `Pₜ = ξ c / η = c cot φ`): one strength.

use super::bekker::{BekkerTerrain, WongTerrain};
use fe_engine::error::{FeError, Result};
use fe_engine::material::{
    DpMatch, DruckerPrager, J2Plastic, ModifiedCamClay, MohrCoulomb, SolidMaterial, StrainMeasure,
};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Which constitutive model a soil test uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoilModel {
    /// The thesis's elastic–perfectly plastic von Mises solid (Table 3.1 yield stress).
    J2,
    /// Drucker–Prager with Mohr–Coulomb c, φ and the file's dilatancy angle ψ.
    DruckerPrager,
    /// Mohr–Coulomb itself (the hexagonal pyramid, no cone matching) with the same c, φ, ψ.
    MohrCoulomb,
    /// Modified Cam-clay (compaction hardening) on the file's c, φ in triaxial compression as
    /// critical-state line ([`Soil::critical_state`]); needs the file's optional `[cam_clay]`
    /// section.
    CamClay,
}

impl SoilModel {
    pub fn name(self) -> &'static str {
        match self {
            SoilModel::J2 => "j2",
            SoilModel::DruckerPrager => "drucker_prager",
            SoilModel::MohrCoulomb => "mohr_coulomb",
            SoilModel::CamClay => "cam_clay",
        }
    }
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "j2" => Some(SoilModel::J2),
            "drucker_prager" | "dp" => Some(SoilModel::DruckerPrager),
            "mohr_coulomb" | "mc" => Some(SoilModel::MohrCoulomb),
            "cam_clay" => Some(SoilModel::CamClay),
            _ => None,
        }
    }
}

/// A soil, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Soil {
    pub name: String,
    pub description: String,
    /// File it was read from (empty when built in code).
    pub file: String,
    pub default_model: SoilModel,
    pub bekker_reference: WongTerrain,
    /// Bulk modulus K (Pa).
    pub bulk: f64,
    /// Shear modulus G (Pa).
    pub shear: f64,
    /// Young's modulus as printed in Table 3.1 (Pa) (informative).
    pub young_printed: f64,
    /// Density [kg/m³].
    pub density: f64,
    /// J2 yield stress σy (Pa).
    pub yield_stress: f64,
    pub j2_source: String,
    /// Drucker–Prager cohesion c (Pa).
    pub cohesion: f64,
    /// Drucker–Prager friction angle φ (rad).
    pub friction_angle: f64,
    /// Drucker–Prager dilatancy angle ψ (rad) (the plastic potential's; ψ = φ: associative).
    pub dilatancy_angle: f64,
    /// Dilatancy cut-off, the plastic volumetric strain `ln((1 + e_cs)/(1 + e₀))` at which the
    /// soil, loosened from its void ratio e₀ to the critical one e_cs, stops dilating
    /// (`f64::INFINITY` when the file gives neither).
    pub dilation_limit: f64,
    pub matching: DpMatch,
    pub dp_source: String,
    /// Modified Cam-clay parameters, when the file has them.
    pub cam_clay: Option<CamClaySoil>,
}

/// The `[cam_clay]` section, SI.
#[derive(Clone, Debug, PartialEq)]
pub struct CamClaySoil {
    /// Compression index λ (specific volume per ln P on the normal compression line).
    pub lambda: f64,
    /// Swelling index κ (unloading–reloading line).
    pub kappa: f64,
    /// Specific volume v = 1 + e.
    pub specific_volume: f64,
    /// Initial preconsolidation pressure P_c0 (Pa).
    pub preconsolidation: f64,
    pub source: String,
}

impl CamClaySoil {
    /// Plastic compression index `λₚ = (λ − κ)/v` (plastic volumetric strain per ln P; the
    /// elastic part comes from the file's K).
    pub fn plastic_compression_index(&self) -> f64 {
        (self.lambda - self.kappa) / self.specific_volume
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamClay {
    compression_index_lambda: f64,
    swelling_index_kappa: f64,
    specific_volume: f64,
    preconsolidation_kpa: f64,
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawElastic {
    bulk_modulus_mpa: f64,
    shear_modulus_mpa: f64,
    young_modulus_printed_mpa: f64,
    density_kg_per_m3: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJ2 {
    yield_stress_kpa: f64,
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDp {
    cohesion_kpa: f64,
    friction_angle_deg: f64,
    dilatancy_angle_deg: f64,
    void_ratio: Option<f64>,
    critical_void_ratio: Option<f64>,
    matching: String,
    source: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSoil {
    name: String,
    description: String,
    default_model: String,
    bekker_reference: String,
    elastic: RawElastic,
    j2: RawJ2,
    drucker_prager: RawDp,
    cam_clay: Option<RawCamClay>,
}

/// Lower-cases the unit suffixes of keys (`bulk_modulus_MPa` → `bulk_modulus_mpa`) so that
/// the file may spell units as usual while serde matches one spelling.
fn lower_keys(v: toml::Value) -> toml::Value {
    match v {
        toml::Value::Table(t) => toml::Value::Table(
            t.into_iter()
                .map(|(k, v)| (k.to_ascii_lowercase(), lower_keys(v)))
                .collect(),
        ),
        other => other,
    }
}

impl Soil {
    /// Coefficient of earth pressure at rest, `K₀ = 1 − sin φ` (Jaky 1944) with the soil's
    /// friction angle: the horizontal over vertical stress of a level soil at rest
    /// ([`fe_engine::model::InitialStress`]).
    pub fn k0(&self) -> f64 {
        1.0 - self.friction_angle.sin()
    }

    /// The geostatic initial stress (at rest, [`Self::k0`]) of a soil block whose free surface
    /// is at `surface` along axis `vertical`. The tests use it only when asked
    /// (`RigOptions::at_rest`, `PlateOptions::at_rest`): by default they start stress-free and
    /// the soil settles elastically under its weight (K₀ = ν/(1 − ν)). The at-rest start was
    /// tested and not adopted: no measured benefit, and the loose-sand plate inverted an element
    /// at 57 mm (SOIL.md, "Common rig").
    pub fn initial_stress(&self, block: &str, vertical: usize, surface: f64) -> fe_engine::model::InitialStress {
        fe_engine::model::InitialStress {
            block: block.into(),
            vertical,
            surface,
            unit_weight: self.density * ring_model::params::GRAVITY,
            k0: self.k0(),
        }
    }

    /// Reads and validates a soil file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FeError::Input {
            file: file.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Parses a soil file's text; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let err = |m: String| FeError::Input {
            file: file.into(),
            message: m,
        };
        let value: toml::Value = toml::from_str(text).map_err(|e| err(e.to_string().replace('\n', " ")))?;
        let raw: RawSoil = lower_keys(value)
            .try_into()
            .map_err(|e: toml::de::Error| err(e.to_string().replace('\n', " ")))?;
        let default_model = SoilModel::from_name(&raw.default_model).ok_or_else(|| {
            err(format!(
                "key `default_model` = \"{}\": expected \"j2\", \"drucker_prager\" or \"cam_clay\"",
                raw.default_model
            ))
        })?;
        let bekker_reference = WongTerrain::from_name(&raw.bekker_reference).ok_or_else(|| {
            err(format!(
                "key `bekker_reference` = \"{}\": expected dry_sand, sandy_loam or heavy_clay",
                raw.bekker_reference
            ))
        })?;
        let matching = match raw.drucker_prager.matching.as_str() {
            "plane_strain" => DpMatch::PlaneStrain,
            "outer_cone" => DpMatch::OuterCone,
            "inner_cone" => DpMatch::InnerCone,
            m => {
                return Err(err(format!(
                    "key `drucker_prager.matching` = \"{m}\": expected plane_strain, outer_cone or inner_cone"
                )));
            }
        };
        let pos = |key: &str, v: f64| -> Result<f64> {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(format!("key `{key}` = {v}: must be positive and finite")))
            }
        };
        let e = &raw.elastic;
        let bulk = pos("elastic.bulk_modulus_MPa", e.bulk_modulus_mpa)? * 1e6;
        let shear = pos("elastic.shear_modulus_MPa", e.shear_modulus_mpa)? * 1e6;
        let young_printed = pos("elastic.young_modulus_printed_MPa", e.young_modulus_printed_mpa)? * 1e6;
        let density = pos("elastic.density_kg_per_m3", e.density_kg_per_m3)?;
        let raw_void_ratio = raw.drucker_prager.void_ratio;
        let soil = Soil {
            name: raw.name,
            description: raw.description,
            file: file.into(),
            default_model,
            bekker_reference,
            bulk,
            shear,
            young_printed,
            density,
            yield_stress: pos("j2.yield_stress_kPa", raw.j2.yield_stress_kpa)? * 1e3,
            j2_source: raw.j2.source,
            cohesion: {
                let c = raw.drucker_prager.cohesion_kpa;
                if !(c >= 0.0 && c.is_finite()) {
                    return Err(err(format!(
                        "key `drucker_prager.cohesion_kPa` = {c}: must be non-negative and finite"
                    )));
                }
                c * 1e3
            },
            friction_angle: {
                let p = raw.drucker_prager.friction_angle_deg;
                if !(0.0..60.0).contains(&p) {
                    return Err(err(format!(
                        "key `drucker_prager.friction_angle_deg` = {p}: must lie in [0, 60)"
                    )));
                }
                p.to_radians()
            },
            dilatancy_angle: {
                let (p, phi) = (raw.drucker_prager.dilatancy_angle_deg, raw.drucker_prager.friction_angle_deg);
                if !(p >= 0.0 && p <= phi) {
                    return Err(err(format!("key `drucker_prager.dilatancy_angle_deg` = {p}: must lie in [0, friction_angle_deg = {phi}]")));
                }
                p.to_radians()
            },
            dilation_limit: match (raw.drucker_prager.void_ratio, raw.drucker_prager.critical_void_ratio) {
                (None, None) => f64::INFINITY,
                (Some(e0), Some(ecs)) => {
                    if !(e0 > 0.0 && e0.is_finite()) {
                        return Err(err(format!("key `drucker_prager.void_ratio` = {e0}: must be positive and finite")));
                    }
                    if !(ecs > e0 && ecs.is_finite()) {
                        return Err(err(format!(
                            "key `drucker_prager.critical_void_ratio` = {ecs}: must exceed void_ratio = {e0} (the soil dilates from e0 to it)"
                        )));
                    }
                    ((1.0 + ecs) / (1.0 + e0)).ln()
                }
                (Some(_), None) => return Err(err("key `drucker_prager.void_ratio` given without `critical_void_ratio`: the dilatancy cut-off needs both".into())),
                (None, Some(_)) => return Err(err("key `drucker_prager.critical_void_ratio` given without `void_ratio`: the dilatancy cut-off needs both".into())),
            },
            matching,
            dp_source: raw.drucker_prager.source,
            cam_clay: match raw.cam_clay {
                None => None,
                Some(c) => {
                    let lambda = pos("cam_clay.compression_index_lambda", c.compression_index_lambda)?;
                    let kappa = c.swelling_index_kappa;
                    if !(kappa >= 0.0 && kappa < lambda) {
                        return Err(err(format!(
                            "key `cam_clay.swelling_index_kappa` = {kappa}: must lie in [0, compression_index_lambda = {lambda})"
                        )));
                    }
                    let v = c.specific_volume;
                    if !(v > 1.0 && v.is_finite()) {
                        return Err(err(format!("key `cam_clay.specific_volume` = {v}: must be > 1 (v = 1 + e)")));
                    }
                    Some(CamClaySoil {
                        lambda,
                        kappa,
                        specific_volume: v,
                        preconsolidation: pos("cam_clay.preconsolidation_kPa", c.preconsolidation_kpa)? * 1e3,
                        source: c.source,
                    })
                }
            },
        };
        if let (Some(e0), Some(c)) = (raw_void_ratio, &soil.cam_clay)
            && ((1.0 + e0) - c.specific_volume).abs() > 1e-3
        {
            return Err(err(format!(
                "key `cam_clay.specific_volume` = {}: the same soil state as `drucker_prager.void_ratio` = {e0} needs 1 + e0 = {}",
                c.specific_volume,
                1.0 + e0
            )));
        }
        if soil.default_model == SoilModel::CamClay && soil.cam_clay.is_none() {
            return Err(err(
                "key `default_model` = \"cam_clay\": the file has no [cam_clay] section".into(),
            ));
        }
        let ratio = soil.young() / soil.young_printed;
        if (ratio - 1.0).abs() > 0.05 {
            return Err(err(format!(
                "key `elastic.young_modulus_printed_MPa` = {}: differs from 9KG/(3K+G) = {:.2} MPa by more than 5 % (check K and G)",
                soil.young_printed / 1e6,
                soil.young() / 1e6
            )));
        }
        Ok(soil)
    }

    /// Young's modulus from K and G: `E = 9KG/(3K + G)`.
    pub fn young(&self) -> f64 {
        9.0 * self.bulk * self.shear / (3.0 * self.bulk + self.shear)
    }

    /// Poisson's ratio from K and G: `ν = (3K − 2G)/(2(3K + G))`.
    pub fn poisson(&self) -> f64 {
        (3.0 * self.bulk - 2.0 * self.shear) / (2.0 * (3.0 * self.bulk + self.shear))
    }

    /// Constrained (oedometric) modulus `M = K + 4G/3`.
    pub fn oedometric(&self) -> f64 {
        self.bulk + 4.0 * self.shear / 3.0
    }

    /// Undrained-type shear strength of the J2 soil, `σy/√3` (von Mises in pure shear).
    pub fn j2_shear_strength(&self) -> f64 {
        self.yield_stress / 3f64.sqrt()
    }

    /// The engine material for `model` (Hencky-strain plasticity: large strains, small
    /// elastic strains); an error for Cam-clay when the file has no `[cam_clay]` section.
    pub fn material(&self, model: SoilModel) -> Result<SolidMaterial> {
        Ok(match model {
            SoilModel::J2 => SolidMaterial::J2Plastic(J2Plastic {
                young: self.young(),
                poisson: self.poisson(),
                yield_stress: self.yield_stress,
                hardening: 0.0,
                density: self.density,
                strain: StrainMeasure::Logarithmic,
            }),
            SoilModel::DruckerPrager => SolidMaterial::DruckerPrager(DruckerPrager {
                young: self.young(),
                poisson: self.poisson(),
                cohesion: self.cohesion,
                friction_angle: self.friction_angle,
                dilatancy_angle: self.dilatancy_angle,
                dilation_limit: self.dilation_limit,
                matching: self.matching,
                density: self.density,
                strain: StrainMeasure::Logarithmic,
            }),
            SoilModel::MohrCoulomb => {
                if self.dilation_limit.is_finite() {
                    return Err(FeError::Input {
                        file: self.file.clone(),
                        message: format!(
                            "soil `{}`: keys `drucker_prager.void_ratio`, `critical_void_ratio` (the dilatancy cut-off) are implemented for the drucker_prager model only, not mohr_coulomb",
                            self.name
                        ),
                    });
                }
                SolidMaterial::MohrCoulomb(MohrCoulomb {
                    young: self.young(),
                    poisson: self.poisson(),
                    cohesion: self.cohesion,
                    friction_angle: self.friction_angle,
                    dilatancy_angle: self.dilatancy_angle,
                    density: self.density,
                    strain: StrainMeasure::Logarithmic,
                })
            }
            SoilModel::CamClay => {
                let c = self.cam_clay.as_ref().ok_or_else(|| FeError::Input {
                    file: self.file.clone(),
                    message: format!(
                        "soil `{}` has no [cam_clay] section: the cam_clay soil model needs compression_index_lambda, swelling_index_kappa, specific_volume, preconsolidation_kPa",
                        self.name
                    ),
                })?;
                let (slope, tension) = self.critical_state();
                SolidMaterial::ModifiedCamClay(ModifiedCamClay {
                    young: self.young(),
                    poisson: self.poisson(),
                    critical_state_slope: slope,
                    tension_strength: tension,
                    preconsolidation: c.preconsolidation,
                    plastic_compression_index: c.plastic_compression_index(),
                    density: self.density,
                    strain: StrainMeasure::Logarithmic,
                })
            }
        })
    }

    /// The material `model` of this soil in one line with units, for provenance records:
    /// the elasticity, then the model's strength (and flow, hardening) data.
    pub fn material_summary(&self, model: SoilModel) -> String {
        let el = format!(
            "K {:.3} MPa, G {:.3} MPa, density {:.0} kg/m^3",
            self.bulk / 1e6,
            self.shear / 1e6,
            self.density
        );
        let strength = match model {
            SoilModel::J2 => format!(
                "yield stress {:.3} kPa (von Mises, perfectly plastic)",
                self.yield_stress / 1e3
            ),
            SoilModel::MohrCoulomb => format!(
                "cohesion {:.3} kPa, friction angle {:.2} deg, dilatancy angle {:.2} deg (Mohr–Coulomb pyramid)",
                self.cohesion / 1e3,
                self.friction_angle.to_degrees(),
                self.dilatancy_angle.to_degrees()
            ),
            SoilModel::CamClay => match &self.cam_clay {
                Some(c) => format!(
                    "critical-state line M {:.4} (cohesion {:.3} kPa, friction angle {:.2} deg in triaxial compression); lambda {}, kappa {}, specific volume {}, preconsolidation {:.3} kPa",
                    self.critical_state().0,
                    self.cohesion / 1e3,
                    self.friction_angle.to_degrees(),
                    c.lambda,
                    c.kappa,
                    c.specific_volume,
                    c.preconsolidation / 1e3
                ),
                None => "no [cam_clay] section".into(),
            },
            SoilModel::DruckerPrager => {
                let cut = if self.dilation_limit.is_finite() {
                    format!(
                        "dilatancy cut-off at plastic volumetric strain {:.4}",
                        self.dilation_limit
                    )
                } else {
                    "no dilatancy cut-off".into()
                };
                let matching = match self.matching {
                    DpMatch::PlaneStrain => "plane_strain",
                    DpMatch::OuterCone => "outer_cone",
                    DpMatch::InnerCone => "inner_cone",
                };
                format!(
                    "cohesion {:.3} kPa, friction angle {:.2} deg, {matching} match, dilatancy angle {:.2} deg, {cut}",
                    self.cohesion / 1e3,
                    self.friction_angle.to_degrees(),
                    self.dilatancy_angle.to_degrees()
                )
            }
        };
        format!("{}; {el}; {strength}", model.name())
    }

    /// `(η, ξ)` of the file's Drucker–Prager cone (friction angle φ, its matching).
    pub fn cone(&self) -> (f64, f64) {
        self.matching.cone(self.friction_angle)
    }

    /// Modified Cam-clay's critical-state line from c, φ: `(M, Pₜ)`. M is the critical-state
    /// stress ratio Q/P where Roscoe & Burland define it, in triaxial compression (the outer
    /// cone's `√3 η` = 6 sin φ/(3 − sin φ), whatever the file's matching); the tension strength
    /// `Pₜ = ξ c / η = c cot φ` (0 at φ = 0).
    pub fn critical_state(&self) -> (f64, f64) {
        let (eta, xi) = DpMatch::OuterCone.cone(self.friction_angle);
        (
            3f64.sqrt() * eta,
            if eta > 0.0 { xi * self.cohesion / eta } else { 0.0 },
        )
    }

    /// The Bekker terrain the plate test compares with.
    pub fn bekker(&self) -> BekkerTerrain {
        self.bekker_reference.terrain()
    }
}

/// The directory of the shipped soil files (`fea_offline/soils`).
pub fn soils_dir() -> PathBuf {
    crate::workspace_dir().join("fea_offline").join("soils")
}

/// The four soils of Table 3.1, in the thesis's order.
pub const SOIL_NAMES: [&str; 4] = ["dense_sand", "loose_sand", "silty_sand", "sand_and_gravel"];

/// Reads a shipped soil by name (`dense_sand`, …) or a soil file by path.
pub fn load(name_or_path: &str) -> Result<Soil> {
    let p = Path::new(name_or_path);
    if p.extension().is_some() || p.components().count() > 1 {
        return Soil::from_file(p);
    }
    let f = soils_dir().join(format!("{name_or_path}.toml"));
    if !f.exists() {
        return Err(FeError::Input {
            file: f.display().to_string(),
            message: format!("no soil named `{name_or_path}` (shipped: {})", SOIL_NAMES.join(", ")),
        });
    }
    Soil::from_file(&f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped dense-sand file with its `dilatancy_angle_deg` line replaced by `lines`.
    fn dense_with_dilatancy_line(lines: &str) -> Result<Soil> {
        let path = soils_dir().join("dense_sand.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let start = text.find("dilatancy_angle_deg = ").unwrap();
        let end = start + text[start..].find('\n').unwrap();
        Soil::from_toml_str(&format!("{}{lines}{}", &text[..start], &text[end..]), "dense_sand.toml")
    }

    /// The shipped dense-sand file with its dilatancy angle replaced by `psi`.
    fn dense_with_dilatancy(psi: &str) -> Result<Soil> {
        dense_with_dilatancy_line(&format!("dilatancy_angle_deg = {psi}"))
    }

    /// The dilatancy cut-off: absent in the shipped file (no limit), `ln((1 + e_cs)/(1 + e₀))`
    /// when both void ratios are given, and each bad pair named by its key and value.
    #[test]
    fn dilatancy_cut_off_is_read_from_the_void_ratios() {
        // the shipped dilatancy angle (29°) with `keys` after it
        let with = |keys: &str| dense_with_dilatancy_line(&format!("dilatancy_angle_deg = 29.0\n{keys}"));
        assert_eq!(with("").unwrap().dilation_limit, f64::INFINITY);
        let s = with("void_ratio = 0.905\ncritical_void_ratio = 1.0").unwrap();
        assert!((s.dilation_limit - (2.0f64 / 1.905).ln()).abs() < 1e-15);
        let SolidMaterial::DruckerPrager(m) = s.material(SoilModel::DruckerPrager).unwrap() else {
            panic!()
        };
        assert_eq!(m.dilation_limit, s.dilation_limit);
        for (keys, named, value) in [
            (
                "void_ratio = 0.905\ncritical_void_ratio = 0.8",
                "drucker_prager.critical_void_ratio",
                "0.8",
            ),
            (
                "void_ratio = -0.1\ncritical_void_ratio = 1.0",
                "drucker_prager.void_ratio",
                "-0.1",
            ),
            ("void_ratio = 0.905", "critical_void_ratio", "without"),
            ("critical_void_ratio = 1.0", "void_ratio", "without"),
            (
                "void_ratio = 0.8\ncritical_void_ratio = 1.0",
                "cam_clay.specific_volume",
                "1.905",
            ),
        ] {
            let e = with(keys).unwrap_err().to_string();
            assert!(e.contains(named) && e.contains(value), "{keys}: {e}");
        }
    }

    /// The Mohr–Coulomb model takes the file's c, φ and ψ (no cone matching); the dilatancy
    /// cut-off, a Drucker–Prager feature, is refused for it by key.
    #[test]
    fn mohr_coulomb_takes_the_strength_section() {
        let s = dense_with_dilatancy("0.0").unwrap();
        let SolidMaterial::MohrCoulomb(m) = s.material(SoilModel::MohrCoulomb).unwrap() else {
            panic!()
        };
        assert_eq!(
            (m.cohesion, m.friction_angle, m.dilatancy_angle),
            (1720.0, 29f64.to_radians(), 0.0)
        );
        assert_eq!(SoilModel::from_name("mohr_coulomb"), Some(SoilModel::MohrCoulomb));
        assert!(s.material_summary(SoilModel::MohrCoulomb).starts_with("mohr_coulomb; "));
        let cut = dense_with_dilatancy_line("dilatancy_angle_deg = 0.0\nvoid_ratio = 0.905\ncritical_void_ratio = 1.2")
            .unwrap();
        let e = cut.material(SoilModel::MohrCoulomb).unwrap_err().to_string();
        assert!(e.contains("critical_void_ratio") && e.contains("mohr_coulomb"), "{e}");
    }

    #[test]
    fn dilatancy_angle_is_read_and_checked_against_the_friction_angle() {
        let s = dense_with_dilatancy("0.0").unwrap();
        assert_eq!(s.dilatancy_angle, 0.0);
        let SolidMaterial::DruckerPrager(m) = s.material(SoilModel::DruckerPrager).unwrap() else {
            panic!()
        };
        assert_eq!((m.dilatancy_angle, m.friction_angle), (0.0, s.friction_angle));
        for bad in ["-1.5", "35.5"] {
            let e = dense_with_dilatancy(bad).unwrap_err().to_string();
            assert!(
                e.contains("drucker_prager.dilatancy_angle_deg") && e.contains(bad),
                "{e}"
            );
        }
    }

    /// The `[cam_clay]` section: the material's M and Pₜ come from the file's c, φ in triaxial
    /// compression (φ 29°, c 1.72 kPa: M = 6 sin φ/(3 − sin φ) = 1.1565, Pₜ = c cot φ = 3.10 kPa, whatever the
    /// cone's matching), λₚ from
    /// (λ − κ)/v; a soil without the section names it when Cam-clay is asked for; a bad κ is
    /// named with its value.
    #[test]
    fn cam_clay_section_is_read_checked_and_tied_to_the_cone() {
        let path = soils_dir().join("dense_sand.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let s = Soil::from_toml_str(&text, "dense_sand.toml").unwrap();
        let SolidMaterial::ModifiedCamClay(m) = s.material(SoilModel::CamClay).unwrap() else {
            panic!()
        };
        let sf = 29f64.to_radians().sin();
        assert!(
            (m.critical_state_slope - 6.0 * sf / (3.0 - sf)).abs() < 1e-12,
            "M {}",
            m.critical_state_slope
        );
        assert!((m.tension_strength - 3103.0).abs() < 2.0, "Pt {}", m.tension_strength);
        assert!((m.plastic_compression_index - (0.125 - 0.046) / 1.905).abs() < 1e-12);
        assert_eq!(m.preconsolidation, 24.57e3);
        // the initial ellipse's top carries the Table 3.1 yield stress (16 kPa) within the
        // file's rounding of P_c0
        let top = m.critical_state_slope * (m.preconsolidation + m.tension_strength) / 2.0;
        assert!((top / s.yield_stress - 1.0).abs() < 2e-3, "ellipse top {top} Pa");
        let start = text.find("[cam_clay]").unwrap();
        // the shipped file's default model needs the section
        let e = Soil::from_toml_str(&text[..start], "x.toml").unwrap_err().to_string();
        assert!(e.contains("default_model") && e.contains("[cam_clay]"), "{e}");
        let without = Soil::from_toml_str(
            &text[..start].replace("default_model = \"cam_clay\"", "default_model = \"drucker_prager\""),
            "x.toml",
        )
        .unwrap();
        let e = without.material(SoilModel::CamClay).unwrap_err().to_string();
        assert!(e.contains("[cam_clay]") && e.contains("dense_sand"), "{e}");
        let bad = text.replace("swelling_index_kappa = 0.046", "swelling_index_kappa = 0.2");
        let e = Soil::from_toml_str(&bad, "x.toml").unwrap_err().to_string();
        assert!(e.contains("cam_clay.swelling_index_kappa") && e.contains("0.2"), "{e}");
    }
}

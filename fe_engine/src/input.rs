//! Material files (TOML, SI units, angles in degrees).
//!
//! ```toml
//! [materials.tread]
//! type = "mooney_rivlin"      # c10, c01 [Pa], bulk [Pa] or poisson, density [kg/m³]
//! c10 = 0.67e6
//! c01 = 2.46e6
//! poisson = 0.49
//! density = 693.3
//!
//! [materials.soil]
//! type = "j2"                 # young, poisson, yield_stress, hardening (optional), density,
//!                             # strain = "logarithmic" (default) | "green_lagrange"
//! young = 22e6
//! poisson = 0.25
//! yield_stress = 16e3
//! density = 1600.0
//!
//! [materials.belt]
//! type = "layered_membrane"   # parent_young, parent_poisson, thickness [m], density, layers
//! parent_young = 14e6
//! parent_poisson = 0.3
//! thickness = 0.015
//! density = 1067.0
//! layers = [ { angle_deg = 0.0, e1 = 20.2e6, e2 = 300.0, g12 = 100.0 } ]
//! ```
//! Other types: `linear_elastic` (young, poisson, density) and `drucker_prager` (young,
//! poisson, cohesion, friction_angle_deg, dilatancy_angle_deg (default: = friction_angle_deg,
//! associative), matching = "plane_strain" | "outer_cone" | "inner_cone", density). A layer's `thickness` defaults to the membrane thickness.

use crate::error::{FeError, Result};
use crate::material::*;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A material read from a file.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialDef {
    Solid(SolidMaterial),
    Membrane(LayeredMembrane),
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
enum Raw {
    LinearElastic {
        young: f64,
        poisson: f64,
        density: f64,
    },
    MooneyRivlin {
        c10: f64,
        c01: f64,
        bulk: Option<f64>,
        poisson: Option<f64>,
        density: f64,
    },
    J2 {
        young: f64,
        poisson: f64,
        yield_stress: f64,
        #[serde(default)]
        hardening: f64,
        density: f64,
        #[serde(default)]
        strain: Option<String>,
    },
    DruckerPrager {
        young: f64,
        poisson: f64,
        cohesion: f64,
        friction_angle_deg: f64,
        /// Dilatancy angle ψ (deg); absent: associative (ψ = φ).
        #[serde(default)]
        dilatancy_angle_deg: Option<f64>,
        #[serde(default)]
        matching: Option<String>,
        density: f64,
        #[serde(default)]
        strain: Option<String>,
    },
    LayeredMembrane {
        parent_young: f64,
        parent_poisson: f64,
        thickness: f64,
        density: f64,
        #[serde(default)]
        layers: Vec<RawLayer>,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayer {
    angle_deg: f64,
    e1: f64,
    e2: f64,
    g12: f64,
    thickness: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    materials: BTreeMap<String, toml::Value>,
}

/// Parses a material file; `file` names it in errors. Every material is validated.
pub fn parse_materials(text: &str, file: &str) -> Result<BTreeMap<String, MaterialDef>> {
    let err = |m: String| input_error(file, m);
    let mf: MaterialFile = toml::from_str(text).map_err(|e| err(e.to_string().replace('\n', " ")))?;
    let mut out = BTreeMap::new();
    for (name, value) in mf.materials {
        let raw: Raw = value
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| err(format!("material `{name}`: {}", e.to_string().replace('\n', " "))))?;
        // reject unknown keys (serde's deny_unknown_fields does not combine with the tag)
        let known = raw.known_keys();
        if let Some(t) = value.as_table()
            && let Some(k) = t.keys().find(|k| !known.contains(&k.as_str()))
        {
            return Err(err(format!("material `{name}`: unknown key `{k}`")));
        }
        let def = raw.into_material(&name, file)?;
        let v = match &def {
            MaterialDef::Solid(m) => m.validate(&name),
            MaterialDef::Membrane(m) => m.validate(&name),
        };
        v.map_err(|e| in_file(e, file))?;
        out.insert(name, def);
    }
    Ok(out)
}

/// An error in material file `file`.
fn input_error(file: &str, message: String) -> FeError {
    FeError::Input {
        file: file.into(),
        message,
    }
}

/// A material's validation error, naming the file it was read from.
fn in_file(e: FeError, file: &str) -> FeError {
    match e {
        FeError::InvalidMaterial {
            material,
            key,
            value,
            reason,
        } => FeError::InvalidMaterial {
            material,
            key,
            value,
            reason: format!("{reason}; file `{file}`"),
        },
        other => other,
    }
}

impl Raw {
    /// The keys a material of this type may have.
    fn known_keys(&self) -> &'static [&'static str] {
        match self {
            Raw::LinearElastic { .. } => &["type", "young", "poisson", "density"],
            Raw::MooneyRivlin { .. } => &["type", "c10", "c01", "bulk", "poisson", "density"],
            Raw::J2 { .. } => &[
                "type",
                "young",
                "poisson",
                "yield_stress",
                "hardening",
                "density",
                "strain",
            ],
            Raw::DruckerPrager { .. } => &[
                "type",
                "young",
                "poisson",
                "cohesion",
                "friction_angle_deg",
                "dilatancy_angle_deg",
                "matching",
                "density",
                "strain",
            ],
            Raw::LayeredMembrane { .. } => &[
                "type",
                "parent_young",
                "parent_poisson",
                "thickness",
                "density",
                "layers",
            ],
        }
    }

    /// The material `name` (of file `file`) these values define: angles in radians, a
    /// Mooney–Rivlin bulk modulus from its Poisson's ratio, the strain measure and the
    /// Drucker–Prager matching by name, a layer's thickness defaulting to the membrane's.
    fn into_material(self, name: &str, file: &str) -> Result<MaterialDef> {
        let err = |m: String| input_error(file, m);
        let def = match self {
            Raw::LinearElastic {
                young,
                poisson,
                density,
            } => MaterialDef::Solid(SolidMaterial::LinearElastic(LinearElastic {
                young,
                poisson,
                density,
            })),
            Raw::MooneyRivlin {
                c10,
                c01,
                bulk,
                poisson,
                density,
            } => {
                let m = match (bulk, poisson) {
                    (Some(k), None) => MooneyRivlin {
                        c10,
                        c01,
                        bulk: k,
                        density,
                    },
                    (None, Some(nu)) => {
                        if !(nu > -1.0 && nu < 0.5) {
                            return Err(FeError::InvalidMaterial {
                                material: name.into(),
                                key: "poisson".into(),
                                value: nu,
                                reason: format!("must lie in (-1, 0.5) (file `{file}`)"),
                            });
                        }
                        MooneyRivlin::from_poisson(c10, c01, nu, density)
                    }
                    _ => {
                        return Err(err(format!(
                            "material `{name}`: give exactly one of `bulk` and `poisson`"
                        )));
                    }
                };
                MaterialDef::Solid(SolidMaterial::MooneyRivlin(m))
            }
            Raw::J2 {
                young,
                poisson,
                yield_stress,
                hardening,
                density,
                strain,
            } => {
                let strain = strain_measure(strain.as_deref(), name).map_err(err)?;
                MaterialDef::Solid(SolidMaterial::J2Plastic(J2Plastic {
                    young,
                    poisson,
                    yield_stress,
                    hardening,
                    density,
                    strain,
                }))
            }
            Raw::DruckerPrager {
                young,
                poisson,
                cohesion,
                friction_angle_deg,
                dilatancy_angle_deg,
                matching,
                density,
                strain,
            } => {
                let strain = strain_measure(strain.as_deref(), name).map_err(err)?;
                let matching = match matching.as_deref().unwrap_or("plane_strain") {
                    "plane_strain" => DpMatch::PlaneStrain,
                    "outer_cone" => DpMatch::OuterCone,
                    "inner_cone" => DpMatch::InnerCone,
                    other => {
                        return Err(err(format!("material `{name}`: unknown matching `{other}`")));
                    }
                };
                MaterialDef::Solid(SolidMaterial::DruckerPrager(DruckerPrager {
                    young,
                    poisson,
                    cohesion,
                    friction_angle: friction_angle_deg.to_radians(),
                    dilatancy_angle: dilatancy_angle_deg.unwrap_or(friction_angle_deg).to_radians(),
                    dilation_limit: f64::INFINITY,
                    matching,
                    density,
                    strain,
                }))
            }
            Raw::LayeredMembrane {
                parent_young,
                parent_poisson,
                thickness,
                density,
                layers,
            } => MaterialDef::Membrane(LayeredMembrane {
                parent_young,
                parent_poisson,
                thickness,
                density,
                layers: layers
                    .into_iter()
                    .map(|l| MembraneLayer {
                        angle: l.angle_deg.to_radians(),
                        e1: l.e1,
                        e2: l.e2,
                        g12: l.g12,
                        thickness: l.thickness.unwrap_or(thickness),
                    })
                    .collect(),
            }),
        };
        Ok(def)
    }
}

fn strain_measure(s: Option<&str>, name: &str) -> std::result::Result<StrainMeasure, String> {
    match s.unwrap_or("logarithmic") {
        "logarithmic" => Ok(StrainMeasure::Logarithmic),
        "green_lagrange" => Ok(StrainMeasure::GreenLagrange),
        other => Err(format!(
            "material `{name}`: unknown strain measure `{other}` (logarithmic | green_lagrange)"
        )),
    }
}

/// Reads a material file.
pub fn read_materials(path: &std::path::Path) -> Result<BTreeMap<String, MaterialDef>> {
    let text = std::fs::read_to_string(path).map_err(|e| FeError::Input {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_materials(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[materials.tread]
type = "mooney_rivlin"
c10 = 0.67e6
c01 = 2.46e6
poisson = 0.49
density = 693.3

[materials.soil]
type = "j2"
young = 22e6
poisson = 0.25
yield_stress = 16e3
density = 1600.0

[materials.belt]
type = "layered_membrane"
parent_young = 14e6
parent_poisson = 0.3
thickness = 0.015
density = 1067.0
layers = [ { angle_deg = 0.0, e1 = 20.2e6, e2 = 300.0, g12 = 100.0 }, { angle_deg = 90.0, e1 = 10.7e9, e2 = 300.0, g12 = 100.0 } ]
"#;

    #[test]
    fn parses_the_thesis_materials() {
        let m = parse_materials(GOOD, "good.toml").unwrap();
        assert_eq!(m.len(), 3);
        match &m["tread"] {
            MaterialDef::Solid(SolidMaterial::MooneyRivlin(mr)) => {
                // K = 2μ(1+ν)/(3(1−2ν)), μ = 2(C10 + C01)
                let mu = 2.0 * (0.67e6 + 2.46e6);
                assert!((mr.bulk - 2.0 * mu * 1.49 / (3.0 * 0.02)).abs() < 1e-6 * mr.bulk);
            }
            _ => panic!("wrong type"),
        }
        match &m["belt"] {
            MaterialDef::Membrane(b) => {
                assert!((b.layers[1].angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15)
            }
            _ => panic!("wrong type"),
        }
    }

    #[test]
    fn bad_material_files_name_the_cause() {
        let neg = GOOD.replace("young = 22e6", "young = -22e6");
        let e = parse_materials(&neg, "neg.toml").unwrap_err().to_string();
        assert!(
            e.contains("soil") && e.contains("young") && e.contains("-22000000") && e.contains("neg.toml"),
            "{e}"
        );
        let typo = GOOD.replace("yield_stress", "yield_stres");
        let e = parse_materials(&typo, "typo.toml").unwrap_err().to_string();
        assert!(e.contains("soil") && e.contains("typo.toml"), "{e}");
        let unknown = GOOD.replace("type = \"j2\"", "type = \"j3\"");
        let e = parse_materials(&unknown, "u.toml").unwrap_err().to_string();
        assert!(e.contains("soil") && e.contains("j3"), "{e}");
        let nu = GOOD.replace("poisson = 0.49", "poisson = 0.5");
        let e = parse_materials(&nu, "nu.toml").unwrap_err().to_string();
        assert!(e.contains("tread") && e.contains("poisson"), "{e}");
        let extra = GOOD.replace("density = 1600.0", "density = 1600.0\ncohesion = 3.0");
        let e = parse_materials(&extra, "x.toml").unwrap_err().to_string();
        assert!(e.contains("unknown key `cohesion`"), "{e}");
        let syntax = "[materials.a\ntype=";
        let e = parse_materials(syntax, "s.toml").unwrap_err().to_string();
        assert!(e.contains("s.toml"), "{e}");
    }
}

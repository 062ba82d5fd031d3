//! Soil libraries: TOML files of named soils for the deformable terrain, each value with its
//! unit and its source.
//!
//! ```toml
//! [library]
//! description = "…"
//! [terrain.dense_sand]
//! description = "…"
//! source = "…"
//! n = { value = 0.7, unit = "-", note = "where the value comes from" }
//! kc = { value = 5.27, unit = "kN/m^(n+1)" }
//! kphi = { value = 1515.04, unit = "kN/m^(n+2)" }
//! cohesion = { value = 1.72, unit = "kPa" }
//! friction_angle = { value = 29, unit = "deg" }
//! shear_k = { value = 1.0, unit = "cm" }
//! k0 = { value = 0, unit = "kN/m^3" }
//! au = { value = 503000, unit = "kN/m^4" }
//! ```
//!
//! The keys are those of the one parameter table ([`crate::params`]: [`BekkerParams`], the
//! cohesion and friction angle of [`SoilParams`], [`TerrainParams`]), checked the same way as a
//! parameter set's (unit, range, unknown or missing key; errors name the file, section, key
//! and value). The built-in library is `param_sets/terrains/soils.toml`.

use super::law::SoilLaw;
use crate::paramfile::{ParamError, read_group, read_string};
use crate::params::{BekkerParams, ParamSpec, SoilParams, TerrainParams};
use std::path::Path;

/// The soil library built into the crate.
pub const BUILTIN: &str = include_str!("../../../param_sets/terrains/soils.toml");
const BUILTIN_ORIGIN: &str = "param_sets/terrains/soils.toml (built in)";

/// A soil of a library.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedSoil {
    /// Name (the section's).
    pub name: String,
    /// What the soil is.
    pub description: String,
    /// Where its values come from.
    pub source: String,
    /// The laws' constants, SI.
    pub law: SoilLaw,
}

/// Named soils from one file.
#[derive(Debug, Clone, PartialEq)]
pub struct SoilLibrary {
    /// The file they were read from.
    pub origin: String,
    /// The soils, in file order.
    pub soils: Vec<NamedSoil>,
}

/// The Mohr–Coulomb keys of a soil, defined once in [`SoilParams`].
fn strength_specs() -> [ParamSpec; 2] {
    let spec = |key: &str| {
        *SoilParams::SPECS
            .iter()
            .find(|s| s.key == key)
            .expect("SoilParams defines the key")
    };
    [spec(SoilParams::COHESION), spec(SoilParams::FRICTION_ANGLE)]
}

impl SoilLibrary {
    /// The built-in library.
    pub fn builtin() -> Self {
        Self::from_toml_str(BUILTIN, BUILTIN_ORIGIN).expect("the built-in soil library is valid")
    }

    /// The built-in library, or a library file by path.
    pub fn load(name_or_path: &str) -> Result<Self, ParamError> {
        if name_or_path.is_empty() || name_or_path == "builtin" {
            return Ok(Self::builtin());
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
            file: name_or_path.to_string(),
            source,
        })?;
        Self::from_toml_str(&text, name_or_path)
    }

    /// Parse a library; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamError> {
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| ParamError::Syntax {
            file: origin.to_string(),
            message: e.message().to_string(),
        })?;
        for k in root.keys() {
            if !matches!(k.as_str(), "library" | "terrain") {
                return Err(unknown(origin, "top level", k, &["library", "terrain"]));
            }
        }
        let soils_t = match root.get("terrain") {
            Some(toml::Value::Table(t)) if !t.is_empty() => t,
            _ => {
                return Err(ParamError::MissingKey {
                    file: origin.to_string(),
                    section: "top level".to_string(),
                    key: "terrain".to_string(),
                    meaning: "at least one [terrain.NAME] section".to_string(),
                    unit: "-".to_string(),
                });
            }
        };
        let mut soils = Vec::new();
        for (name, v) in soils_t {
            soils.push(read_soil(origin, name, v)?);
        }
        Ok(Self {
            origin: origin.to_string(),
            soils,
        })
    }

    /// The soil named `name`.
    pub fn get(&self, name: &str) -> Result<&NamedSoil, ParamError> {
        self.soils
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| ParamError::UnknownName {
                what: "soil",
                name: name.to_string(),
                available: self.names().join(", "),
            })
    }

    /// The soils' names, in file order.
    pub fn names(&self) -> Vec<&str> {
        self.soils.iter().map(|s| s.name.as_str()).collect()
    }
}

fn unknown(file: &str, section: &str, key: &str, known: &[&str]) -> ParamError {
    let hint = crate::paramfile::closest(key, known)
        .map(|k| format!(" (did you mean `{k}`?)"))
        .unwrap_or_default();
    ParamError::UnknownKey {
        file: file.to_string(),
        section: section.to_string(),
        key: key.to_string(),
        hint,
    }
}

/// One `[terrain.NAME]` section.
fn read_soil(origin: &str, name: &str, v: &toml::Value) -> Result<NamedSoil, ParamError> {
    let section = format!("terrain.{name}");
    let t = v.as_table().ok_or_else(|| ParamError::WrongType {
        file: origin.to_string(),
        section: "terrain".to_string(),
        key: name.to_string(),
        found: v.to_string(),
        expected: "a table of the soil's values".to_string(),
    })?;
    let strength = strength_specs();
    let keys = |specs: &[ParamSpec]| specs.iter().map(|s| s.key).collect::<Vec<_>>();
    let (b_keys, s_keys, t_keys) = (keys(&BekkerParams::SPECS), keys(&strength), keys(&TerrainParams::SPECS));
    let others = |mine: &[&'static str]| -> Vec<&'static str> {
        let mut all: Vec<&'static str> = vec!["description", "source"];
        for k in b_keys.iter().chain(&s_keys).chain(&t_keys) {
            if !mine.contains(k) {
                all.push(k);
            }
        }
        all
    };
    let bekker = BekkerParams::from_array(read_group(origin, t, &section, &BekkerParams::SPECS, &others(&b_keys))?);
    let [cohesion, friction_angle] = read_group(origin, t, &section, &strength, &others(&s_keys))?;
    let terrain = TerrainParams::from_array(read_group(
        origin,
        t,
        &section,
        &TerrainParams::SPECS,
        &others(&t_keys),
    )?);
    if terrain.k0 <= 0.0 && terrain.au <= 0.0 {
        return Err(ParamError::OutOfRange(Box::new(crate::paramfile::OutOfRange {
            file: origin.to_string(),
            section,
            key: TerrainParams::AU.to_string(),
            value: "0".to_string(),
            unit: "kN/m^4".to_string(),
            rule: "k0 and Au cannot both be 0: the soil must have an unloading stiffness k_u = k0 + Au z".to_string(),
        })));
    }
    Ok(NamedSoil {
        name: name.to_string(),
        description: read_string(origin, t, &section, "description", false)?,
        source: read_string(origin, t, &section, "source", true)?,
        law: SoilLaw {
            bekker,
            cohesion,
            friction_angle,
            terrain,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_library_has_the_thesis_soils_and_the_standard_terrains() {
        let lib = SoilLibrary::builtin();
        for name in [
            "dense_sand",
            "loose_sand",
            "silty_sand",
            "sand_and_gravel",
            "dry_sand",
            "sandy_loam",
            "clayey_soil",
            "heavy_clay",
            "snow",
        ] {
            let s = lib.get(name).unwrap();
            assert!(!s.source.is_empty(), "{name} has no source");
        }
        let d = lib.get("dense_sand").unwrap().law;
        assert_eq!(d.bekker.kphi, 627.67e3);
        assert!((d.friction_angle - 29f64.to_radians()).abs() < 1e-15 && d.terrain.shear_k == 0.01);
    }

    #[test]
    fn a_bad_soil_names_the_file_section_key_and_value() {
        let good = "[terrain.s]\nsource = \"x\"\nn = { value = 0.7, unit = \"-\" }\nkc = { value = 5, unit = \"kN/m^(n+1)\" }\nkphi = { value = 1500, unit = \"kN/m^(n+2)\" }\ncohesion = { value = 1, unit = \"kPa\" }\nfriction_angle = { value = 29, unit = \"deg\" }\nshear_k = { value = 1, unit = \"cm\" }\nk0 = { value = 0, unit = \"kN/m^3\" }\nau = { value = 5e5, unit = \"kN/m^4\" }\n";
        assert!(SoilLibrary::from_toml_str(good, "s.toml").is_ok());
        let missing = good.replace("kphi = { value = 1500, unit = \"kN/m^(n+2)\" }\n", "");
        let e = SoilLibrary::from_toml_str(&missing, "s.toml").unwrap_err().to_string();
        assert!(
            e.contains("s.toml") && e.contains("terrain.s") && e.contains("kphi"),
            "{e}"
        );
        let negative = good.replace("n = { value = 0.7", "n = { value = -0.7");
        let e = SoilLibrary::from_toml_str(&negative, "s.toml").unwrap_err().to_string();
        assert!(e.contains("`n`") && e.contains("-0.7"), "{e}");
        let no_unloading = good.replace("value = 5e5", "value = 0");
        let e = SoilLibrary::from_toml_str(&no_unloading, "s.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("k_u"), "{e}");
        let e = SoilLibrary::builtin().get("quicksand").unwrap_err().to_string();
        assert!(e.contains("quicksand") && e.contains("dense_sand"), "{e}");
    }
}

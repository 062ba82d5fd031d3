//! Scenario settings of the virtual tests and the quarter car, read from TOML.
//!
//! Keys carry their SI unit in their name (`suspension_stiffness_N_per_m`). The defaults describe
//! a truck drive-axle corner carrying the thesis's 18.911 kN and the thesis's test procedures
//! (Slade 2009); `examples/scenario_defaults.toml` lists every key with its default.

use serde::Deserialize;

macro_rules! section {
    ($(#[$m:meta])* $name:ident { $( $(#[$fm:meta])* $field:ident : $ty:ty = $default:expr, $key:literal; )* }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name { $( $(#[$fm])* #[serde(rename = $key)] pub $field: $ty, )* }
        impl Default for $name {
            fn default() -> Self { Self { $( $field: $default, )* } }
        }
        impl $name {
            /// (key, value) of every numeric setting, for validation and listing.
            pub fn numbers(&self) -> Vec<(&'static str, f64)> {
                [$( ($key, AsNumber::as_number(&self.$field)) ),*].into_iter().filter_map(|(k, v)| v.map(|v| (k, v))).collect()
            }
        }
    };
}

/// The numeric settings (validated and listed); text, integers and lists are handled apart.
trait AsNumber {
    fn as_number(&self) -> Option<f64>;
}
impl AsNumber for f64 {
    fn as_number(&self) -> Option<f64> {
        Some(*self)
    }
}
impl AsNumber for String {
    fn as_number(&self) -> Option<f64> {
        None
    }
}
impl AsNumber for u64 {
    fn as_number(&self) -> Option<f64> {
        None
    }
}
impl AsNumber for Vec<f64> {
    fn as_number(&self) -> Option<f64> {
        None
    }
}

section! {
    /// The quarter car: a truck drive-axle corner. The sprung mass is whatever makes the static
    /// wheel load equal the test load: `m_s = F/g − m_u`.
    QuarterCar {
        /// Unsprung mass: rim, hub, brake and the corner's share of the axle, kg.
        unsprung_mass: f64 = 250.0, "unsprung_mass_kg";
        /// Suspension stiffness (≈ 1.7 Hz sprung-mass frequency at 18.9 kN), N/m.
        suspension_stiffness: f64 = 200e3, "suspension_stiffness_N_per_m";
        /// Suspension damping (ζ ≈ 0.33), N s/m.
        suspension_damping: f64 = 12e3, "suspension_damping_Ns_per_m";
        /// Spin inertia of hub and brake added to the rim's Iay, kg m².
        hub_spin_inertia: f64 = 7.0, "hub_spin_inertia_kg_m2";
    }
}

section! {
    /// Quarter car over a rectangular cleat.
    Cleat {
        /// Cleat height, m.
        height: f64 = 0.02, "height_m";
        /// Cleat length, m.
        length: f64 = 0.05, "length_m";
        /// Forward speed, m/s.
        speed: f64 = 10.0, "speed_m_per_s";
        /// Half-length of the enveloping window, m.
        envelope: f64 = 0.2, "envelope_half_length_m";
        /// Time until the cleat's leading edge reaches the enveloping window, s.
        time_to_cleat: f64 = 0.1, "time_to_cleat_s";
        /// Run length, s.
        duration: f64 = 1.1, "duration_s";
    }
}

section! {
    /// Quarter car over a rough road: an ISO 8608 class with a seed, or a CSV profile.
    Road {
        /// ISO 8608 class A–H.
        class: String = "C".to_string(), "class";
        /// Seed of the random phases.
        seed: u64 = 1, "seed";
        /// CSV profile (`x_m,z_m` with a header row); empty: generate the ISO road.
        profile_csv: String = String::new(), "profile_csv";
        /// Forward speed, m/s.
        speed: f64 = 15.0, "speed_m_per_s";
        /// Run length, s.
        duration: f64 = 20.0, "duration_s";
        /// Lowest spatial frequency generated, cycles/m.
        n_min: f64 = 0.01, "n_min_cycles_per_m";
        /// Highest spatial frequency generated, cycles/m.
        n_max: f64 = 10.0, "n_max_cycles_per_m";
        /// Spacing of the frequency lines, cycles/m.
        dn: f64 = 0.005, "dn_cycles_per_m";
        /// Profile grid step, m.
        dx: f64 = 0.01, "dx_m";
        /// Half-length of the enveloping window, m.
        envelope: f64 = 0.2, "envelope_half_length_m";
    }
}

section! {
    /// Quarter car braking from speed: a brake-torque step.
    Brake {
        /// Brake torque, N m.
        torque: f64 = 5000.0, "torque_Nm";
        /// Initial speed, m/s.
        speed: f64 = 15.0, "speed_m_per_s";
        /// Time of the step, s.
        t_apply: f64 = 0.1, "t_apply_s";
        /// Run length, s.
        duration: f64 = 1.5, "duration_s";
        /// Spin below which the brake's friction torque fades (smoothed sign), rad/s.
        lock_spin: f64 = 2.0, "lock_spin_rad_per_s";
    }
}

section! {
    /// Drop test: whole tire held above the road, load applied, released.
    Drop {
        /// Height of the tread's lowest point above the road, m.
        height: f64 = 0.02, "height_m";
        /// Drop height of the tread-alone test, m. 0: the tread touches the surface and the load
        /// is applied at once; from the whole tire's 20 mm the stiff tread (kvr) bounces off the
        /// surface between impacts, and neither a log decrement nor a fit can use that.
        tread_height: f64 = 0.0, "tread_height_m";
        /// Run length, s.
        duration: f64 = 1.0, "duration_s";
    }
}

section! {
    /// The sidewall tests (rim fixed, tread rigid and free in one direction).
    Sidewall {
        /// Tangential force at the tread's bottom node in the rotation test (0: the test load), N.
        rotation_force: f64 = 0.0, "rotation_force_N";
        /// Total lateral force, top plus bottom node, N.
        lateral_force: f64 = 30e3, "lateral_force_N";
        /// Each of the two opposite forces of the tilt test, at ±R0, N.
        tilt_force: f64 = 15e3, "tilt_force_N";
        /// Smooth ramp of the force, s.
        ramp: f64 = 0.3, "ramp_s";
        /// Hold before release, s.
        hold: f64 = 0.3, "hold_s";
        /// Free vibration after release, s.
        free: f64 = 0.5, "free_s";
    }
}

section! {
    /// Spindle lateral test: loaded tire on the surface, lateral force at the spindle, released.
    Spindle {
        /// Lateral force, N.
        force: f64 = 5000.0, "force_N";
        /// Smooth ramp of the force, s.
        ramp: f64 = 0.3, "ramp_s";
        /// Hold before release, s.
        hold: f64 = 0.4, "hold_s";
        /// Free vibration after release, s.
        free: f64 = 1.0, "free_s";
    }
}

section! {
    /// Drum slip test: tire spun up to speed on a drum that lags.
    DrumTest {
        /// Drum radius (3.4 m drum), m.
        radius: f64 = 1.7, "radius_m";
        /// Tire surface speed after spin-up (10 km/h), m/s.
        speed: f64 = 10.0 / 3.6, "speed_m_per_s";
        /// Drum inertia over radius², kg: large, so the slip sweeps slowly through zero and the
        /// contact's relaxation (σκ/V) does not bias the slope.
        /// (480 t: a stiff contact, kk/kbθ ≈ 1 as on the FE tire, needs a sweep this slow for
        /// the slope to be within 2 %; 120 t biased it by 8 %.) At least this; a stiffer contact
        /// gets a heavier drum, so that the slip's time constant m V / kk stays 150 contact
        /// relaxation times σκ / V.
        equivalent_mass: f64 = 480e3, "equivalent_mass_kg";
        /// Spin-up time, s.
        spin_up: f64 = 0.05, "spin_up_s";
        /// Run length, s: at least this, and at least the time the saturated contact (μ Fz) takes
        /// to bring the drum to speed, m V / (μ Fz), plus five slip time constants m V / kk (at
        /// 10 kN with μ 0.8 the first alone is 167 s).
        duration: f64 = 160.0, "duration_s";
        /// Slip band for the slope at zero (quadratic least squares over 0 < κ ≤ band).
        slip_band: f64 = 0.01, "slip_band";
    }
}

section! {
    /// Traction test: the tire spun up to speed at standstill and released (free to spin on a
    /// flywheel) while its axle is towed from rest up to the tow speed: the slip sweeps from 100 %
    /// through zero to free rolling. The tow keeps the motion resistance from stalling the sweep
    /// on soft soil; the flywheel makes the sweep slow enough that the contact's relaxation
    /// (σκ/V) does not bias the slope.
    Traction {
        /// Spin-up speed (20 km/h), m/s.
        speed: f64 = 20.0 / 3.6, "speed_m_per_s";
        /// Tow speed of the axle (10 km/h), m/s.
        tow_speed: f64 = 10.0 / 3.6, "tow_speed_m_per_s";
        /// Time to reach the tow speed from rest, s.
        tow_ramp: f64 = 5.0, "tow_ramp_s";
        /// Flywheel inertia on the wheel, kg m².
        flywheel_inertia: f64 = 120e3, "flywheel_inertia_kg_m2";
        /// Run length, s.
        duration: f64 = 480.0, "duration_s";
        /// Slip band for the slope at zero.
        slip_band: f64 = 0.01, "slip_band";
    }
}

section! {
    /// Steady-state steering.
    Steering {
        /// Speed (8 km/h), m/s.
        speed: f64 = 8.0 / 3.6, "speed_m_per_s";
        /// Slip angles, deg.
        angles_deg: Vec<f64> = vec![0.0, 1.0, 4.0, 6.0, 8.0, 12.0, 20.0], "angles_deg";
        /// Run length at each angle, s.
        settle: f64 = 2.0, "settle_s";
    }
}

/// Every scenario setting.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Quarter car.
    pub quarter_car: QuarterCar,
    /// Cleat run.
    pub cleat: Cleat,
    /// Rough road run.
    pub road: Road,
    /// Brake run.
    pub brake: Brake,
    /// Drop test.
    pub drop: Drop,
    /// Sidewall tests.
    pub sidewall: Sidewall,
    /// Spindle lateral test.
    pub spindle: Spindle,
    /// Drum slip test.
    pub drum: DrumTest,
    /// Traction test.
    pub traction: Traction,
    /// Steering test (`[steering]`; `[steer]` is accepted as its former name).
    #[serde(alias = "steer")]
    pub steering: Steering,
}

/// A scenario file could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// Cannot read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File.
        file: String,
        /// Cause.
        message: String,
    },
    /// Bad TOML, unknown key or wrong type.
    #[error("{file}: {message}")]
    Parse {
        /// File.
        file: String,
        /// Parser message.
        message: String,
    },
    /// A value out of range.
    #[error("{file}: [{section}] `{key}` = {value}: {rule}")]
    Invalid {
        /// File.
        file: String,
        /// Section.
        section: &'static str,
        /// Key.
        key: &'static str,
        /// Value.
        value: String,
        /// Rule.
        rule: &'static str,
    },
}

impl ScenarioConfig {
    /// Parse and validate TOML text.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        let cfg: ScenarioConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_string(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        cfg.validate(file)?;
        Ok(cfg)
    }

    /// Read and validate a file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &file)
    }

    /// Every numeric setting must be finite; all but a few must be positive.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        let sections: [(&'static str, Vec<(&'static str, f64)>); 10] = [
            ("quarter_car", self.quarter_car.numbers()),
            ("cleat", self.cleat.numbers()),
            ("road", self.road.numbers()),
            ("brake", self.brake.numbers()),
            ("drop", self.drop.numbers()),
            ("sidewall", self.sidewall.numbers()),
            ("spindle", self.spindle.numbers()),
            ("drum", self.drum.numbers()),
            ("traction", self.traction.numbers()),
            ("steering", self.steering.numbers()),
        ];
        let may_be_zero = [
            "hub_spin_inertia_kg_m2",
            "rotation_force_N",
            "flywheel_inertia_kg_m2",
            "time_to_cleat_s",
            "torque_Nm",
            "t_apply_s",
            "height_m",
            "tread_height_m",
        ];
        for (section, nums) in sections {
            for (key, value) in nums {
                let ok = value.is_finite() && (value > 0.0 || (value == 0.0 && may_be_zero.contains(&key)));
                if !ok {
                    return Err(ConfigError::Invalid {
                        file: file.to_string(),
                        section,
                        key,
                        value: value.to_string(),
                        rule: if may_be_zero.contains(&key) {
                            "must be a finite number >= 0"
                        } else {
                            "must be a finite number > 0"
                        },
                    });
                }
            }
        }
        if self.road.n_max <= self.road.n_min {
            return Err(ConfigError::Invalid {
                file: file.to_string(),
                section: "road",
                key: "n_max_cycles_per_m",
                value: self.road.n_max.to_string(),
                rule: "must exceed n_min_cycles_per_m",
            });
        }
        if !matches!(self.road.class.as_str(), "A" | "B" | "C" | "D" | "E" | "F" | "G" | "H") {
            return Err(ConfigError::Invalid {
                file: file.to_string(),
                section: "road",
                key: "class",
                value: self.road.class.clone(),
                rule: "must be one of A, B, C, D, E, F, G, H",
            });
        }
        if self.steering.angles_deg.is_empty()
            || self
                .steering
                .angles_deg
                .iter()
                .any(|a| !a.is_finite() || a.abs() >= 89.0)
        {
            return Err(ConfigError::Invalid {
                file: file.to_string(),
                section: "steering",
                key: "angles_deg",
                value: format!("{:?}", self.steering.angles_deg),
                rule: "must be a non-empty list of angles within ±89°",
            });
        }
        Ok(())
    }

    /// The defaults as a documented TOML file (what `examples/scenario_defaults.toml` holds).
    pub fn defaults_toml() -> String {
        let d = ScenarioConfig::default();
        let mut s = String::from(
            "# Scenario settings of ringsim (all keys optional; these are the defaults). SI units, written in the key names.\n",
        );
        let mut sec = |name: &str, nums: Vec<(&'static str, f64)>, extra: &[(&str, String)]| {
            s.push_str(&format!("\n[{name}]\n"));
            for (k, v) in nums {
                s.push_str(&format!("{k} = {v:?}\n"));
            }
            for (k, v) in extra {
                s.push_str(&format!("{k} = {v}\n"));
            }
        };
        sec("quarter_car", d.quarter_car.numbers(), &[]);
        sec("cleat", d.cleat.numbers(), &[]);
        sec(
            "road",
            d.road.numbers(),
            &[
                ("class", format!("{:?}", d.road.class)),
                ("seed", d.road.seed.to_string()),
                ("profile_csv", "\"\"".into()),
            ],
        );
        sec("brake", d.brake.numbers(), &[]);
        sec("drop", d.drop.numbers(), &[]);
        sec("sidewall", d.sidewall.numbers(), &[]);
        sec("spindle", d.spindle.numbers(), &[]);
        sec("drum", d.drum.numbers(), &[]);
        sec("traction", d.traction.numbers(), &[]);
        sec(
            "steering",
            d.steering.numbers(),
            &[("angles_deg", format!("{:?}", d.steering.angles_deg))],
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_through_their_own_file() {
        let text = ScenarioConfig::defaults_toml();
        let back = ScenarioConfig::from_toml_str(&text, "defaults").unwrap();
        assert_eq!(back, ScenarioConfig::default());
    }

    /// `[steer]`, the steering section's former name, is read as `[steering]`; both at once is
    /// an error.
    #[test]
    fn steer_is_an_alias_of_the_steering_section() {
        let new = ScenarioConfig::from_toml_str("[steering]\nspeed_m_per_s = 3.0\n", "f.toml").unwrap();
        let old = ScenarioConfig::from_toml_str("[steer]\nspeed_m_per_s = 3.0\n", "f.toml").unwrap();
        assert_eq!(new.steering.speed, 3.0);
        assert_eq!(old, new);
        assert!(ScenarioConfig::from_toml_str("[steer]\n[steering]\n", "f.toml").is_err());
        assert!(ScenarioConfig::defaults_toml().contains("\n[steering]\n"));
    }

    #[test]
    fn bad_values_name_the_key() {
        let e = ScenarioConfig::from_toml_str("[quarter_car]\nsuspension_stiffness_N_per_m = -5.0\n", "f.toml")
            .unwrap_err();
        assert!(
            e.to_string().contains("suspension_stiffness_N_per_m") && e.to_string().contains("-5"),
            "{e}"
        );
        let e = ScenarioConfig::from_toml_str("[cleat]\nheigth_m = 0.01\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("heigth_m"), "{e}");
        let e = ScenarioConfig::from_toml_str("[road]\nclass = \"Z\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("class"), "{e}");
    }
}

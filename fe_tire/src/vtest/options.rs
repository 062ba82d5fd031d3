//! The soil rig's settings that a diagnosis varies; they travel in [`super::TestOptions`].

/// Normal penalty of the tire–soil contact as a multiple of the soil's constrained modulus per
/// element size `M / h`. The penetration `p h / (c M)` (0.25–0.5 mm at 100 kPa for h = 20–40 mm
/// on dense sand) is small next to the sinkage and is taken out of it (see `Sample::sinkage`);
/// a penalty stiffer than the soil's own element stiffness makes the contact set of a yielding
/// surface chatter between Newton iterations (dense sand, Quick: 45 iterations per load step
/// at c = 2, 23 at c = 1, 12 at c = 0.3).
pub const SOIL_PENALTY_FACTOR: f64 = 0.3;

/// Settings of the soil rig that the diagnosis varies. The defaults are the tests' documented
/// choices and make the tables: `regenerate` and `fea_offline test` never change them, and no
/// library code reads the environment for them; `examples/soil_case.rs` sets them from its
/// command-line options ([`RigOptions::from_settings`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RigOptions {
    /// Normal contact penalty as a multiple of `M / h` (default [`SOIL_PENALTY_FACTOR`]).
    pub penalty_factor: f64,
    /// The tire's sidewall faces take part in the soil contact (default: yes). Without them the
    /// soil heaved beside the shoulder is not held off the tire and Newton stalls earlier
    /// (dense sand, Quick: at 22 mm hub travel instead of 53 mm).
    pub sidewall_contact: bool,
    /// The soil starts at rest under its weight (geostatic stress, Jaky's K₀,
    /// `soil::Soil::initial_stress`) instead of stress-free, settling elastically (K₀ = ν/(1 − ν)).
    /// Default: stress-free; the at-rest start was tested and not adopted (SOIL.md).
    pub at_rest: bool,
    /// Rolled travel, m, and increments of the traction and steering rolls (default: by fidelity,
    /// `on_soil::traction::roll_plan`).
    pub roll: Option<(f64, usize)>,
    /// Driving torques of the traction cases as fractions of `Fz · R0` (default: by fidelity,
    /// `on_soil::traction::torque_fractions`).
    pub torques: Option<Vec<f64>>,
    /// Depth of the soil block's fine zone under the rolling rigs (traction, steering), m
    /// (default: `on_soil::traction::rolling_fine_depth`, `block_spec`'s depth scaled with the
    /// load above the thesis's).
    pub fine_depth: Option<f64>,
}

impl Default for RigOptions {
    fn default() -> Self {
        RigOptions {
            penalty_factor: SOIL_PENALTY_FACTOR,
            sidewall_contact: true,
            at_rest: false,
            roll: None,
            torques: None,
            fine_depth: None,
        }
    }
}

impl RigOptions {
    /// The defaults with the diagnosis's settings applied, each looked up by its name in `var`:
    /// `pf` (the contact penalty factor), `sidewall` (`0` or `1`), `k0` (`jaky` or `none`),
    /// `roll` (`<travel m>,<increments>`), `torques` (`<fraction>,…`), `fine-depth` (m);
    /// a value that does not parse is an error `--<name>=<value>: expected …`
    /// (`examples/soil_case.rs` passes its command-line options).
    pub fn from_settings(var: impl Fn(&str) -> Option<String>) -> std::result::Result<Self, String> {
        let bad = |k: &str, v: &str, want: &str| format!("--{k}={v}: expected {want}");
        let mut o = RigOptions::default();
        if let Some(v) = var("pf") {
            o.penalty_factor = v
                .trim()
                .parse()
                .ok()
                .filter(|x: &f64| *x > 0.0)
                .ok_or_else(|| bad("pf", &v, "a positive number"))?;
        }
        if let Some(v) = var("sidewall") {
            o.sidewall_contact = match v.trim() {
                "0" => false,
                "1" => true,
                _ => return Err(bad("sidewall", &v, "0 or 1")),
            };
        }
        if let Some(v) = var("k0") {
            o.at_rest = match v.trim() {
                "jaky" => true,
                "none" => false,
                _ => return Err(bad("k0", &v, "jaky or none")),
            };
        }
        if let Some(v) = var("roll") {
            let p: Vec<&str> = v.split(',').map(str::trim).collect();
            let parsed = match p.as_slice() {
                [t, n] => t
                    .parse::<f64>()
                    .ok()
                    .filter(|t| *t > 0.0)
                    .zip(n.parse::<usize>().ok().filter(|n| *n > 0)),
                _ => None,
            };
            o.roll = Some(parsed.ok_or_else(|| bad("roll", &v, "<travel m>,<increments>, both positive"))?);
        }
        if let Some(v) = var("torques") {
            let t: Option<Vec<f64>> = v.split(',').map(|x| x.trim().parse().ok()).collect();
            o.torques = Some(
                t.filter(|t| !t.is_empty())
                    .ok_or_else(|| bad("torques", &v, "comma-separated fractions of Fz R0"))?,
            );
        }
        if let Some(v) = var("fine-depth") {
            o.fine_depth = Some(
                v.trim()
                    .parse()
                    .ok()
                    .filter(|x: &f64| *x > 0.0)
                    .ok_or_else(|| bad("fine-depth", &v, "a positive depth in m"))?,
            );
        }
        Ok(o)
    }
}

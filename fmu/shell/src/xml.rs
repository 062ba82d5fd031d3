//! `modelDescription.xml`, generated from the model's variable table and info.
//!
//! The GUID is a hash of the description itself (with the GUID and date left out): it is the
//! same on every build of the same interface and changes whenever a variable, unit, start value
//! or capability changes.

use crate::log::CATEGORIES;
use crate::model::Model;
use crate::vars::{Causality, Kind, Start, Var};
use std::fmt::Write as _;

/// Escape text for an XML attribute.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' => o.push_str("&#10;"),
            c => o.push(c),
        }
    }
    o
}

/// Shortest text that reads back to the same f64 (valid `xs:double`).
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    format!("{x:?}")
}

fn fnv128(data: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in data {
        h ^= *b as u128;
        h = h.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
    }
    h
}

/// The GUID of model `M`: `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` from the description.
pub fn guid<M: Model>() -> String {
    guid_of(&render::<M>("", ""))
}

/// A GUID-formatted 128-bit hash of `text` (a description rendered without GUID and date).
pub fn guid_of(text: &str) -> String {
    let h = fnv128(text.as_bytes());
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

/// The full description with its GUID, generated at `date` (ISO 8601, UTC).
pub fn model_description<M: Model>(date: &str) -> String {
    render::<M>(&guid::<M>(), date)
}

fn variable(out: &mut String, i: usize, v: &Var) {
    let _ = write!(
        out,
        "    <!-- index {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{i}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        i + 1,
        esc(v.name),
        esc(v.description),
        v.causality.xml(),
        v.variability.xml()
    );
    if matches!(v.causality, Causality::Output | Causality::CalculatedParameter) {
        out.push_str(" initial=\"calculated\"");
    }
    out.push_str(">\n      <");
    out.push_str(v.kind.xml());
    match v.start {
        Start::Real(x) => {
            let _ = write!(out, " start=\"{}\"", num(x));
        }
        Start::Integer(x) => {
            let _ = write!(out, " start=\"{x}\"");
        }
        Start::Boolean(x) => {
            let _ = write!(out, " start=\"{x}\"");
        }
        Start::String(s) => {
            let _ = write!(out, " start=\"{}\"", esc(s));
        }
        Start::Calculated => {}
    }
    if v.kind == Kind::Real && !v.unit.is_empty() {
        let _ = write!(out, " unit=\"{}\"", esc(v.unit));
    }
    if matches!(v.kind, Kind::Real | Kind::Integer) {
        let fmt = |x: f64| {
            if v.kind == Kind::Integer {
                format!("{}", x as i64)
            } else {
                num(x)
            }
        };
        if let Some(m) = v.min {
            let _ = write!(out, " min=\"{}\"", fmt(m));
        }
        if let Some(m) = v.max {
            let _ = write!(out, " max=\"{}\"", fmt(m));
        }
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

fn render<M: Model>(guid: &str, date: &str) -> String {
    let info = M::info();
    let vars = M::variables();
    let mut o = String::with_capacity(16 * 1024);
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        o,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" description=\"{}\" author=\"{}\" version=\"{}\" license=\"{}\" generationTool=\"{}\" generationDateAndTime=\"{}\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">",
        esc(info.model_name),
        esc(guid),
        esc(info.description),
        esc(info.author),
        esc(info.version),
        esc(info.license),
        esc(info.generation_tool),
        esc(date)
    );
    let _ = writeln!(
        o,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\"/>",
        esc(info.model_identifier)
    );
    common_elements(&mut o, info);
    o.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        variable(&mut o, i, v);
    }
    o.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    if !outputs.is_empty() {
        o.push_str("    <Outputs>\n");
        for i in &outputs {
            let _ = writeln!(o, "      <Unknown index=\"{i}\"/>");
        }
        o.push_str("    </Outputs>\n");
    }
    let initial: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.causality, Causality::Output | Causality::CalculatedParameter))
        .map(|(i, _)| i + 1)
        .collect();
    if !initial.is_empty() {
        o.push_str("    <InitialUnknowns>\n");
        for i in &initial {
            let _ = writeln!(o, "      <Unknown index=\"{i}\"/>");
        }
        o.push_str("    </InitialUnknowns>\n");
    }
    o.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    o
}

/// The elements both standards write alike between the interface element and the variables:
/// `UnitDefinitions`, `LogCategories`, `DefaultExperiment`.
pub fn common_elements(o: &mut String, info: &crate::model::ModelInfo) {
    if !info.units.is_empty() {
        o.push_str("  <UnitDefinitions>\n");
        for u in info.units {
            let _ = write!(o, "    <Unit name=\"{}\">\n      <BaseUnit", esc(u.name));
            for (k, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
                if e != 0 {
                    let _ = write!(o, " {k}=\"{e}\"");
                }
            }
            o.push_str("/>\n    </Unit>\n");
        }
        o.push_str("  </UnitDefinitions>\n");
    }
    o.push_str("  <LogCategories>\n");
    for (name, desc) in CATEGORIES {
        let _ = writeln!(o, "    <Category name=\"{name}\" description=\"{}\"/>", esc(desc));
    }
    o.push_str("  </LogCategories>\n");
    let (t0, t1, h) = info.default_experiment;
    let _ = writeln!(
        o,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        num(t0),
        num(t1),
        num(h)
    );
}

/// `seconds` since the Unix epoch as `YYYY-MM-DDThh:mm:ssZ`.
pub fn iso8601_utc(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let rem = seconds % 86_400;
    // civil from days (H. Hinnant)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// The generation time: `SOURCE_DATE_EPOCH` if set (reproducible builds), else now.
pub fn generation_time() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0)
        });
    iso8601_utc(secs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_utc(1_700_000_000), "2023-11-14T22:13:20Z");
    }

    #[test]
    fn numbers_round_trip() {
        for x in [0.0, 5e-4, 1e-7, 18911.0, -0.3, 1.0 / 3.0] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x);
        }
    }
}

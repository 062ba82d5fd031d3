//! `modelDescription.xml` 3.0, generated from the model's variable table and info (the same
//! table as the 2.0 description, seen through [`crate::vars::table3`]).
//!
//! The instantiation token is a hash of the description itself (with the token and date left
//! out), like the 2.0 GUID: the same on every build of the same interface.

use crate::vars::{Kind3, Var3, table3};
use fmi2_shell::model::Model;
use fmi2_shell::vars::{Causality, Start, Var};
use fmi2_shell::xml::{common_elements, esc, guid_of, num};
use std::fmt::Write as _;

/// The instantiation token of model `M`.
pub fn instantiation_token<M: Model>() -> String {
    guid_of(&render::<M>("", ""))
}

/// The full description with its token, generated at `date` (ISO 8601, UTC).
pub fn model_description<M: Model>(date: &str) -> String {
    render::<M>(&instantiation_token::<M>(), date)
}

fn description(v: &Var3, elements: &[Var]) -> String {
    match elements {
        [] => "Simulation time".to_string(),
        [one] => one.description.to_string(),
        many => {
            let suffixes: Vec<&str> = many
                .iter()
                .map(|e| e.name.rsplit('.').next().unwrap_or(e.name))
                .collect();
            let parts: Vec<&str> = many.iter().map(|e| e.description).collect();
            format!("{} = [{}]: {}", v.name, suffixes.join(", "), parts.join("; "))
        }
    }
}

fn variable(out: &mut String, vr: usize, v: &Var3, table: &[Var], has_seconds: bool) {
    let elements = v.elements(table);
    let _ = write!(
        out,
        "    <{} name=\"{}\" valueReference=\"{vr}\" description=\"{}\"",
        v.kind.xml(),
        esc(&v.name),
        esc(&description(v, elements))
    );
    let Some(head) = elements.first() else {
        out.push_str(" causality=\"independent\" variability=\"continuous\"");
        if has_seconds {
            out.push_str(" unit=\"s\"");
        }
        out.push_str("/>\n");
        return;
    };
    let _ = write!(
        out,
        " causality=\"{}\" variability=\"{}\"",
        head.causality.xml(),
        head.variability.xml()
    );
    if matches!(head.causality, Causality::Output | Causality::CalculatedParameter) {
        out.push_str(" initial=\"calculated\"");
    }
    let starts: Vec<String> = elements
        .iter()
        .filter_map(|e| match e.start {
            Start::Real(x) => Some(num(x)),
            Start::Integer(x) => Some(x.to_string()),
            Start::Boolean(x) => Some(x.to_string()),
            Start::String(_) | Start::Calculated => None,
        })
        .collect();
    if !starts.is_empty() {
        let _ = write!(out, " start=\"{}\"", starts.join(" "));
    }
    if v.kind == Kind3::Float64 && !head.unit.is_empty() {
        let _ = write!(out, " unit=\"{}\"", esc(head.unit));
    }
    if matches!(v.kind, Kind3::Float64 | Kind3::Int32) {
        let fmt = |x: f64| {
            if v.kind == Kind3::Int32 {
                format!("{}", x as i64)
            } else {
                num(x)
            }
        };
        if let Some(m) = head.min {
            let _ = write!(out, " min=\"{}\"", fmt(m));
        }
        if let Some(m) = head.max {
            let _ = write!(out, " max=\"{}\"", fmt(m));
        }
    }
    let string_start = match head.start {
        Start::String(s) => Some(s),
        _ => None,
    };
    if !v.array && string_start.is_none() {
        out.push_str("/>\n");
        return;
    }
    out.push_str(">\n");
    if v.array {
        let _ = writeln!(out, "      <Dimension start=\"{}\"/>", v.len);
    }
    if let Some(s) = string_start {
        let _ = writeln!(out, "      <Start value=\"{}\"/>", esc(s));
    }
    let _ = writeln!(out, "    </{}>", v.kind.xml());
}

fn render<M: Model>(token: &str, date: &str) -> String {
    let info = M::info();
    let table = M::variables();
    let vars = table3(table);
    let mut o = String::with_capacity(16 * 1024);
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        o,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" description=\"{}\" author=\"{}\" version=\"{}\" license=\"{}\" generationTool=\"{}\" generationDateAndTime=\"{}\" variableNamingConvention=\"structured\">",
        esc(info.model_name),
        esc(token),
        esc(info.description),
        esc(info.author),
        esc(info.version),
        esc(info.license),
        esc(info.generation_tool),
        esc(date)
    );
    let _ = writeln!(
        o,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>",
        esc(info.model_identifier)
    );
    common_elements(&mut o, info);
    o.push_str("  <ModelVariables>\n");
    let has_seconds = info.units.iter().any(|u| u.name == "s");
    for (vr, v) in vars.iter().enumerate() {
        variable(&mut o, vr, v, table, has_seconds);
    }
    o.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let causality = |v: &Var3| v.elements(table).first().map(|e| e.causality);
    for (vr, v) in vars.iter().enumerate() {
        if causality(v) == Some(Causality::Output) {
            let _ = writeln!(o, "    <Output valueReference=\"{vr}\"/>");
        }
    }
    for (vr, v) in vars.iter().enumerate() {
        if matches!(causality(v), Some(Causality::Output | Causality::CalculatedParameter)) {
            let _ = writeln!(o, "    <InitialUnknown valueReference=\"{vr}\"/>");
        }
    }
    o.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    o
}

//! The model's variable table as FMI 3.0 variables.
//!
//! The table is `fmi2_shell`'s (one per model, the values live in its slots); FMI 3.0 sees it
//! with two differences, both derived, never written twice:
//! - a run of consecutive Real scalars of one causality, variability and unit named `p.x, p.y,
//!   p.z` or `p.e0, p.e1, p.e2, p.e3` is one `Float64` array `p` with `Dimension start="3"` (or
//!   4), its elements in that order;
//! - value reference 0 is the independent variable `time` (FMI 3.0 requires exactly one); the
//!   others follow in table order, so a 3.0 value reference is not the 2.0 one.

use fmi2_shell::vars::{Kind, Var};

/// What an FMI 3.0 variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind3 {
    /// The independent variable `time` (Float64, read only).
    Time,
    /// `Float64` (a scalar or an array of Real slots).
    Float64,
    /// `Int32` (an Integer slot).
    Int32,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
}

impl Kind3 {
    /// The element name in `modelDescription.xml` (and the type in messages).
    pub fn xml(self) -> &'static str {
        match self {
            Self::Time | Self::Float64 => "Float64",
            Self::Int32 => "Int32",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }
}

/// One FMI 3.0 variable over `len` consecutive slots of the table starting at `first`.
#[derive(Debug, Clone, PartialEq)]
pub struct Var3 {
    /// Name (`wheel.pos`; a scalar keeps its table name).
    pub name: String,
    /// Type.
    pub kind: Kind3,
    /// First slot in the model's table (unused for `time`).
    pub first: usize,
    /// Number of elements (1 for a scalar).
    pub len: usize,
    /// Whether it is declared as an array (with a `Dimension`).
    pub array: bool,
}

impl Var3 {
    /// The table entries of its elements (empty for `time`).
    pub fn elements<'a>(&self, table: &'a [Var]) -> &'a [Var] {
        if self.kind == Kind3::Time {
            &[]
        } else {
            &table[self.first..self.first + self.len]
        }
    }
}

/// Element suffixes of the arrays, longest first.
const RUNS: [&[&str]; 2] = [&["e0", "e1", "e2", "e3"], &["x", "y", "z"]];

fn run_at(table: &[Var], i: usize) -> Option<(String, usize)> {
    let head = &table[i];
    if head.kind != Kind::Real {
        return None;
    }
    for suffixes in RUNS {
        let Some(base) = head.name.strip_suffix(suffixes[0]).and_then(|b| b.strip_suffix('.')) else {
            continue;
        };
        let n = suffixes.len();
        let fits = i + n <= table.len()
            && table[i..i + n].iter().zip(suffixes).all(|(v, s)| {
                v.kind == Kind::Real
                    && v.causality == head.causality
                    && v.variability == head.variability
                    && v.unit == head.unit
                    && v.name.len() == base.len() + 1 + s.len()
                    && v.name.starts_with(base)
                    && v.name.ends_with(s)
                    && v.name.as_bytes()[base.len()] == b'.'
            });
        if fits {
            return Some((base.to_string(), n));
        }
    }
    None
}

/// The FMI 3.0 variables of `table`, by value reference.
pub fn table3(table: &[Var]) -> Vec<Var3> {
    let mut out = vec![Var3 {
        name: "time".into(),
        kind: Kind3::Time,
        first: 0,
        len: 1,
        array: false,
    }];
    let mut i = 0;
    while i < table.len() {
        if let Some((name, n)) = run_at(table, i) {
            out.push(Var3 {
                name,
                kind: Kind3::Float64,
                first: i,
                len: n,
                array: true,
            });
            i += n;
            continue;
        }
        let v = &table[i];
        let kind = match v.kind {
            Kind::Real => Kind3::Float64,
            Kind::Integer => Kind3::Int32,
            Kind::Boolean => Kind3::Boolean,
            Kind::String => Kind3::String,
        };
        out.push(Var3 {
            name: v.name.to_string(),
            kind,
            first: i,
            len: 1,
            array: false,
        });
        i += 1;
    }
    out
}

/// The FMI 3.0 value reference of the table slot `slot` and the element index in its variable.
pub fn vr3_of_slot(vars3: &[Var3], slot: usize) -> Option<(u32, usize)> {
    vars3
        .iter()
        .enumerate()
        .find(|(_, v)| v.kind != Kind3::Time && (v.first..v.first + v.len).contains(&slot))
        .map(|(vr, v)| (vr as u32, slot - v.first))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_shell::vars::Var;

    #[test]
    fn runs_of_xyz_and_quaternions_are_arrays() {
        let t = [
            Var::real_input("p.x", "m", 0.0, ""),
            Var::real_input("p.y", "m", 0.0, ""),
            Var::real_input("p.z", "m", 1.0, ""),
            Var::real_input("q.e0", "", 1.0, ""),
            Var::real_input("q.e1", "", 0.0, ""),
            Var::real_input("q.e2", "", 0.0, ""),
            Var::real_input("q.e3", "", 0.0, ""),
            // a unit change breaks the run: three scalars
            Var::real_input("v.x", "m/s", 0.0, ""),
            Var::real_input("v.y", "m", 0.0, ""),
            Var::real_input("v.z", "m/s", 0.0, ""),
            Var::real_output("f.x", "N", ""),
            Var::real_output("f.y", "N", ""),
            Var::integer_output("n", ""),
        ];
        let v3 = table3(&t);
        let names: Vec<(&str, usize)> = v3.iter().map(|v| (v.name.as_str(), v.len)).collect();
        assert_eq!(
            names,
            [
                ("time", 1),
                ("p", 3),
                ("q", 4),
                ("v.x", 1),
                ("v.y", 1),
                ("v.z", 1),
                ("f.x", 1),
                ("f.y", 1),
                ("n", 1)
            ]
        );
        assert_eq!(v3[2].first, 3);
        assert_eq!(vr3_of_slot(&v3, 5), Some((2, 2)));
        assert_eq!(v3[8].kind, Kind3::Int32);
    }
}

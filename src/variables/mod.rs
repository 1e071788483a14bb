//! The one variable table per co-simulation model: name, value reference, type, causality,
//! variability, initial, start, range, unit and description. It feeds the modelDescription.xml
//! writer, the FMU glue (which checks every get and set against it) and the zenoh bridge.
//!
//! Value references are stable: new variables are appended with new numbers, none is reused.
//! The GUID is a hash of the table, so any change to it gives the FMU a new GUID. SI units.

pub mod absorber;
pub mod building;
pub mod cantilever;

use crate::config::settings::Setting;
use crate::error::{Error, Result};

/// Where a variable's value comes from (FMI 2.0 causality).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before initialisation.
    Parameter,
    /// Computed from parameters during initialisation.
    CalculatedParameter,
    /// Set by the master at each communication point.
    Input,
    /// Computed by the model.
    Output,
}

/// When a variable's value may change (FMI 2.0 variability).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialisation.
    Fixed,
    /// Changes continuously in time.
    Continuous,
}

/// The value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real (f64).
    Real,
    /// fmi2Integer (i32).
    Integer,
}

/// One variable of a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Name, as the master sees it.
    pub name: &'static str,
    /// FMI value reference: unique per kind, stable across versions.
    pub vr: u32,
    /// Value type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value (parameters and inputs); outputs have none.
    pub start: Option<f64>,
    /// Smallest allowed value.
    pub min: Option<f64>,
    /// Largest allowed value.
    pub max: Option<f64>,
    /// SI unit, as a key of [`UNITS`] (None: dimensionless count).
    pub unit: Option<&'static str>,
    /// Preferred display unit, a key of that unit's display units.
    pub display_unit: Option<&'static str>,
    /// What it is, with its unit and meaning of special values.
    pub description: &'static str,
    /// The absorber setting a parameter exposes (start, range, unit and text come from it,
    /// and the co-simulation model maps the value to that configuration key); None for
    /// inputs, outputs and parameters of their own.
    pub setting: Option<&'static Setting>,
}

impl Variable {
    /// Checks a value against type and range; the error names the variable and the range.
    pub fn check(&self, value: f64) -> Result<()> {
        let bad = |allowed: String| Error::Variable {
            name: self.name.to_string(),
            value,
            allowed,
        };
        if !value.is_finite() {
            return Err(bad(format!("a finite number{}", self.range_text())));
        }
        if self.kind == Kind::Integer && value.fract() != 0.0 {
            return Err(bad(format!("an integer{}", self.range_text())));
        }
        if self.min.is_some_and(|m| value < m) || self.max.is_some_and(|m| value > m) {
            return Err(bad(format!("a value{}", self.range_text())));
        }
        Ok(())
    }

    /// The description as the modelDescription and the documentation page show it: outputs
    /// and calculated parameters say what they read before the model exists (before the
    /// co-simulation's initialisation ends).
    pub fn full_description(&self) -> std::borrow::Cow<'static, str> {
        if let Some(s) = self.setting {
            let absent = if s.default.is_none() && self.start == Some(0.0) && !s.absent.is_empty() {
                format!("; 0 leaves it out: {}", s.absent)
            } else {
                String::new()
            };
            return format!("{}{absent} ({}; configuration key {})", self.description, s.unit, s.key).into();
        }
        match self.causality {
            Causality::Output | Causality::CalculatedParameter => format!(
                "{} Reads 0 until initialisation ends and the model is built.",
                self.description
            )
            .into(),
            _ => self.description.into(),
        }
    }

    fn range_text(&self) -> String {
        let u = self.unit.map(|u| format!(" {u}")).unwrap_or_default();
        match (self.min, self.max) {
            (Some(a), Some(b)) => format!(" in [{a}, {b}]{u}"),
            (Some(a), None) => format!(" >= {a}{u}"),
            (None, Some(b)) => format!(" <= {b}{u}"),
            (None, None) => String::new(),
        }
    }
}

/// An SI unit as FMI 2.0 describes it: exponents of the base units, and display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Name used by variables, e.g. "m/s2".
    pub name: &'static str,
    /// Exponents of kg, m, s, rad.
    pub kg: i32,
    /// Exponent of metre.
    pub m: i32,
    /// Exponent of second.
    pub s: i32,
    /// Exponent of radian.
    pub rad: i32,
    /// Display units: (name, factor), as FMI 2.0 has it: value_display = factor * value_si.
    pub display: &'static [(&'static str, f64)],
}

/// Every unit the models use.
pub const UNITS: &[Unit] = &[
    Unit {
        name: "1",
        kg: 0,
        m: 0,
        s: 0,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "m",
        kg: 0,
        m: 1,
        s: 0,
        rad: 0,
        display: &[("mm", 1e3)],
    },
    Unit {
        name: "m/s",
        kg: 0,
        m: 1,
        s: -1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "m/s2",
        kg: 0,
        m: 1,
        s: -2,
        rad: 0,
        display: &[("g", 1.0 / crate::G)],
    },
    Unit {
        name: "N",
        kg: 1,
        m: 1,
        s: -2,
        rad: 0,
        display: &[("kN", 1e-3)],
    },
    Unit {
        name: "kg.m/s",
        kg: 1,
        m: 1,
        s: -1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "N/m",
        kg: 1,
        m: 0,
        s: -2,
        rad: 0,
        display: &[("kN/m", 1e-3)],
    },
    Unit {
        name: "N.s/m",
        kg: 1,
        m: 0,
        s: -1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "kg",
        kg: 1,
        m: 0,
        s: 0,
        rad: 0,
        display: &[("g", 1e3)],
    },
    Unit {
        name: "kg.m2",
        kg: 1,
        m: 2,
        s: 0,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "kg/m3",
        kg: 1,
        m: -3,
        s: 0,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "Hz",
        kg: 0,
        m: 0,
        s: -1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "s",
        kg: 0,
        m: 0,
        s: 1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "rad",
        kg: 0,
        m: 0,
        s: 0,
        rad: 1,
        display: &[("deg", 180.0 / std::f64::consts::PI)],
    },
    Unit {
        name: "rad/s",
        kg: 0,
        m: 0,
        s: -1,
        rad: 1,
        display: &[],
    },
    Unit {
        name: "Pa",
        kg: 1,
        m: -1,
        s: -2,
        rad: 0,
        display: &[("GPa", 1e-9)],
    },
    Unit {
        name: "rad/s2",
        kg: 0,
        m: 0,
        s: -2,
        rad: 1,
        display: &[],
    },
    Unit {
        name: "N.m",
        kg: 1,
        m: 2,
        s: -2,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "kg.m2/s",
        kg: 1,
        m: 2,
        s: -1,
        rad: 0,
        display: &[],
    },
    Unit {
        name: "J",
        kg: 1,
        m: 2,
        s: -2,
        rad: 0,
        display: &[("mJ", 1e3)],
    },
    Unit {
        name: "W",
        kg: 1,
        m: 2,
        s: -3,
        rad: 0,
        display: &[("mW", 1e3)],
    },
];

/// Looks a unit up by name.
pub fn unit(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

/// A co-simulation model: identity and variable table.
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// Model name and FMI modelIdentifier (the binary's file name).
    pub identifier: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Variables in modelDescription order (their 1-based index is the ModelStructure index).
    pub variables: &'static [Variable],
    /// Outputs that depend directly on inputs at the same instant: (output, inputs). Every
    /// other output depends on no input (it is computed in the step).
    pub feedthrough: &'static [(&'static str, &'static [&'static str])],
    /// Parameters that change no result (the thread count): a saved state restores into an
    /// instance whatever their values, and the instance keeps its own.
    pub result_neutral: &'static [&'static str],
    /// Default communication step for masters (s).
    pub default_step_s: f64,
    /// Default stop time for masters (s).
    pub default_stop_s: f64,
}

impl ModelInfo {
    /// The variable with this name.
    pub fn by_name(&self, name: &str) -> Option<(usize, &'static Variable)> {
        self.variables
            .iter()
            .enumerate()
            .find(|(_, v)| v.name == name)
    }

    /// The variable with this kind and value reference.
    pub fn by_vr(&self, kind: Kind, vr: u32) -> Option<(usize, &'static Variable)> {
        self.variables
            .iter()
            .enumerate()
            .find(|(_, v)| v.kind == kind && v.vr == vr)
    }

    /// Index of a variable known to exist (tables are checked by a test).
    pub fn index(&self, name: &str) -> usize {
        self.by_name(name)
            .unwrap_or_else(|| panic!("variable {name} not in {}", self.identifier))
            .0
    }

    /// Start values, one per variable (NaN for outputs until computed).
    pub fn start_values(&self) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| v.start.unwrap_or(0.0))
            .collect()
    }

    /// The GUID: an FNV-1a 128-bit hash of everything in the table, as 8-4-4-4-12 hex.
    pub fn guid(&self) -> String {
        let mut text = format!("{}|{}|", self.identifier, self.description);
        for v in self.variables {
            text.push_str(&format!("{v:?}|"));
        }
        for f in self.feedthrough {
            text.push_str(&format!("{f:?}|"));
        }
        let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
        for b in text.bytes() {
            h ^= b as u128;
            h = h.wrapping_mul(0x0000000001000000000000000000013B);
        }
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

    /// Checks the table: unique names and value references, units known, starts in range.
    pub fn check_table(&self) -> std::result::Result<(), String> {
        for (i, a) in self.variables.iter().enumerate() {
            for b in &self.variables[..i] {
                if a.name == b.name || (a.kind == b.kind && a.vr == b.vr) {
                    return Err(format!("{} and {} clash", a.name, b.name));
                }
            }
            if let Some(u) = a.unit {
                let Some(def) = unit(u) else {
                    return Err(format!("{}: unknown unit {u}", a.name));
                };
                if let Some(d) = a.display_unit
                    && !def.display.iter().any(|(n, _)| *n == d)
                {
                    return Err(format!("{}: unknown display unit {d}", a.name));
                }
            }
            let has_start = matches!(a.causality, Causality::Parameter | Causality::Input);
            if has_start != a.start.is_some() {
                return Err(format!(
                    "{}: start must be given exactly for parameters and inputs",
                    a.name
                ));
            }
            if let Some(s) = a.start {
                a.check(s).map_err(|e| e.to_string())?;
            }
        }
        for (out, ins) in self.feedthrough {
            if self.by_name(out).is_none() || ins.iter().any(|i| self.by_name(i).is_none()) {
                return Err(format!("feedthrough of {out} names an unknown variable"));
            }
        }
        Ok(())
    }
}

/// Log categories the FMUs offer.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Initialisation, steps refused, state get and set",
    ),
    ("logStatusWarning", "Calls that returned a warning"),
    ("logStatusDiscard", "Calls that were discarded"),
    (
        "logStatusError",
        "Calls refused with an error, with the reason",
    ),
    (
        "logStatusFatal",
        "Fatal errors (an internal error caught), with the reason",
    ),
    ("logProgress", "Progress of charge placement and settling"),
];

/// Every model gsa exports.
pub fn models() -> [&'static ModelInfo; 3] {
    [&absorber::MODEL, &building::MODEL, &cantilever::MODEL]
}

/// A variable with no start, range or unit: what the shorthand constructors fill in.
const fn base(
    name: &'static str,
    vr: u32,
    kind: Kind,
    causality: Causality,
    variability: Variability,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        kind,
        causality,
        variability,
        start: None,
        min: None,
        max: None,
        unit: None,
        display_unit: None,
        description,
        setting: None,
    }
}

/// A fixed parameter of `kind` with start and range.
const fn ranged(
    name: &'static str,
    vr: u32,
    kind: Kind,
    range: [f64; 3],
    description: &'static str,
) -> Variable {
    let mut v = base(
        name,
        vr,
        kind,
        Causality::Parameter,
        Variability::Fixed,
        description,
    );
    v.start = Some(range[0]);
    v.min = Some(range[1]);
    v.max = Some(range[2]);
    v
}

/// A fixed parameter `name` (value reference `vr`) that exposes the absorber setting `s`: its
/// start, range, unit and description are the setting's. An optional setting reads 0 when left
/// out, so its range starts at 0 there.
pub(crate) const fn setting(name: &'static str, vr: u32, s: &'static Setting) -> Variable {
    let (kind, unit) = if s.integer {
        (Kind::Integer, None)
    } else {
        (Kind::Real, Some(s.unit))
    };
    let (start, min) = match s.default {
        Some(d) => (d, s.min),
        None => (0.0, 0.0),
    };
    let mut v = ranged(name, vr, kind, [start, min, s.max], s.description);
    v.unit = unit;
    v.setting = Some(s);
    v
}

/// A fixed Real parameter with start, range and unit.
pub(crate) const fn param(
    name: &'static str,
    vr: u32,
    start: f64,
    min: f64,
    max: f64,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    let mut v = ranged(name, vr, Kind::Real, [start, min, max], description);
    v.unit = Some(unit);
    v
}

/// A fixed Integer parameter with start and range.
pub(crate) const fn int_param(
    name: &'static str,
    vr: u32,
    start: f64,
    min: f64,
    max: f64,
    description: &'static str,
) -> Variable {
    ranged(name, vr, Kind::Integer, [start, min, max], description)
}

/// A continuous Real input, start 0, within +-bound.
pub(crate) const fn input(
    name: &'static str,
    vr: u32,
    bound: f64,
    unit: &'static str,
    display_unit: &'static str,
    description: &'static str,
) -> Variable {
    let mut v = base(
        name,
        vr,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
        description,
    );
    v.start = Some(0.0);
    v.min = Some(-bound);
    v.max = Some(bound);
    v.unit = Some(unit);
    v.display_unit = Some(display_unit);
    v
}

/// A continuous Real output.
pub(crate) const fn output(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    display_unit: Option<&'static str>,
    description: &'static str,
) -> Variable {
    let mut v = base(
        name,
        vr,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
        description,
    );
    v.unit = Some(unit);
    v.display_unit = display_unit;
    v
}

/// A Real calculated parameter (computed when initialisation ends).
pub(crate) const fn calculated(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    let mut v = base(
        name,
        vr,
        Kind::Real,
        Causality::CalculatedParameter,
        Variability::Fixed,
        description,
    );
    v.unit = Some(unit);
    v
}

//! modelDescription.xml (FMI 2.0 Co-Simulation) written from a variable table with quick-xml,
//! and read back by the FMI host ([`reader`]).
//!
//! What the writer declares: parameters are fixed with initial exact and a start value;
//! calculated parameters are fixed, calculated, without start; inputs are continuous with a
//! start; outputs are continuous and calculated. ModelStructure lists every output with its
//! direct dependencies on inputs (none for the absorber), and every output and calculated
//! parameter as an initial unknown. The text is deterministic (no date) so a test can diff it
//! against the committed file.

pub mod reader;

use crate::variables::{Causality, Kind, LOG_CATEGORIES, ModelInfo, UNITS, Variability, Variable, unit};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

fn num(x: f64) -> String {
    format!("{x}")
}

/// The modelDescription.xml text of `info`.
pub fn write(info: &ModelInfo) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    ev(
        &mut w,
        Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)),
    );
    let guid = info.guid();
    let tool = format!("gsa {}", env!("CARGO_PKG_VERSION"));
    let mut root = BytesStart::new("fmiModelDescription");
    root.push_attribute(("fmiVersion", "2.0"));
    root.push_attribute(("modelName", info.identifier));
    root.push_attribute(("guid", guid.as_str()));
    root.push_attribute(("description", info.description));
    root.push_attribute(("generationTool", tool.as_str()));
    root.push_attribute(("version", env!("CARGO_PKG_VERSION")));
    root.push_attribute(("license", "MIT OR Apache-2.0"));
    root.push_attribute(("variableNamingConvention", "flat"));
    root.push_attribute(("numberOfEventIndicators", "0"));
    ev(&mut w, Event::Start(root));
    co_simulation(&mut w, info);
    unit_definitions(&mut w, info);
    log_categories(&mut w);
    default_experiment(&mut w, info);
    model_variables(&mut w, info);
    model_structure(&mut w, info);
    ev(&mut w, Event::End(BytesEnd::new("fmiModelDescription")));
    let mut s = String::from_utf8(w.into_inner()).expect("UTF-8");
    s.push('\n');
    s
}

type W = Writer<Vec<u8>>;

fn ev(w: &mut W, e: Event) {
    w.write_event(e).expect("writes to memory")
}

/// `<CoSimulation>`: the capability flags.
fn co_simulation(w: &mut W, info: &ModelInfo) {
    let mut cs = BytesStart::new("CoSimulation");
    for (k, v) in [
        ("modelIdentifier", info.identifier),
        ("needsExecutionTool", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "true"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "false"),
    ] {
        cs.push_attribute((k, v));
    }
    ev(w, Event::Empty(cs));
}

/// `<UnitDefinitions>`: the SI units the variables use, with their display units.
fn unit_definitions(w: &mut W, info: &ModelInfo) {
    ev(w, Event::Start(BytesStart::new("UnitDefinitions")));
    let mut used: Vec<&str> = info.variables.iter().filter_map(|v| v.unit).collect();
    used.sort_unstable();
    used.dedup();
    for u in UNITS.iter().filter(|u| used.contains(&u.name)) {
        let mut e = BytesStart::new("Unit");
        e.push_attribute(("name", u.name));
        ev(w, Event::Start(e));
        let mut b = BytesStart::new("BaseUnit");
        for (k, x) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if x != 0 {
                b.push_attribute((k, x.to_string().as_str()));
            }
        }
        ev(w, Event::Empty(b));
        for (name, factor) in u.display {
            let mut d = BytesStart::new("DisplayUnit");
            d.push_attribute(("name", *name));
            d.push_attribute(("factor", num(*factor).as_str()));
            ev(w, Event::Empty(d));
        }
        ev(w, Event::End(BytesEnd::new("Unit")));
    }
    ev(w, Event::End(BytesEnd::new("UnitDefinitions")));
}

/// `<LogCategories>`.
fn log_categories(w: &mut W) {
    ev(w, Event::Start(BytesStart::new("LogCategories")));
    for (name, text) in LOG_CATEGORIES {
        let mut c = BytesStart::new("Category");
        c.push_attribute(("name", *name));
        c.push_attribute(("description", *text));
        ev(w, Event::Empty(c));
    }
    ev(w, Event::End(BytesEnd::new("LogCategories")));
}

/// `<DefaultExperiment>`: start 0, the model's stop time and step.
fn default_experiment(w: &mut W, info: &ModelInfo) {
    let steps = format!("{}", info.default_step_s);
    let stop = format!("{}", info.default_stop_s);
    let mut de = BytesStart::new("DefaultExperiment");
    de.push_attribute(("startTime", "0"));
    de.push_attribute(("stopTime", stop.as_str()));
    de.push_attribute(("stepSize", steps.as_str()));
    ev(w, Event::Empty(de));
}

/// `<ModelVariables>`: one `<ScalarVariable>` per table entry, in table order.
fn model_variables(w: &mut W, info: &ModelInfo) {
    ev(w, Event::Start(BytesStart::new("ModelVariables")));
    for (i, v) in info.variables.iter().enumerate() {
        ev(
            w,
            Event::Comment(quick_xml::events::BytesText::new(&format!(
                " index {} ",
                i + 1
            ))),
        );
        scalar_variable(w, v);
    }
    ev(w, Event::End(BytesEnd::new("ModelVariables")));
}

/// FMI 2.0's causality, variability and initial attributes of a table entry.
fn kinds(v: &Variable) -> (&'static str, &'static str, Option<&'static str>) {
    match (v.causality, v.variability) {
        (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
        (Causality::CalculatedParameter, _) => ("calculatedParameter", "fixed", Some("calculated")),
        (Causality::Input, Variability::Continuous) => ("input", "continuous", None),
        (Causality::Input, Variability::Fixed) => ("input", "discrete", None),
        (Causality::Output, Variability::Fixed) => ("output", "discrete", Some("calculated")),
        (Causality::Output, Variability::Continuous) => ("output", "continuous", Some("calculated")),
    }
}

/// One `<ScalarVariable>` with its `<Real>` or `<Integer>` element.
fn scalar_variable(w: &mut W, v: &Variable) {
    let mut sv = BytesStart::new("ScalarVariable");
    sv.push_attribute(("name", v.name));
    sv.push_attribute(("valueReference", v.vr.to_string().as_str()));
    let description = v.full_description();
    sv.push_attribute(("description", description.as_ref()));
    let (causality, variability, initial) = kinds(v);
    sv.push_attribute(("causality", causality));
    sv.push_attribute(("variability", variability));
    if let Some(i) = initial {
        sv.push_attribute(("initial", i));
    }
    ev(w, Event::Start(sv));
    let mut t = BytesStart::new(match v.kind {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
    });
    if v.kind == Kind::Real {
        if let Some(u) = v.unit {
            debug_assert!(unit(u).is_some());
            t.push_attribute(("unit", u));
        }
        if let Some(d) = v.display_unit {
            t.push_attribute(("displayUnit", d));
        }
    }
    let fmt = |x: f64| match v.kind {
        Kind::Real => num(x),
        Kind::Integer => format!("{}", x as i64),
    };
    for (name, x) in [("min", v.min), ("max", v.max), ("start", v.start)] {
        if let Some(x) = x {
            t.push_attribute((name, fmt(x).as_str()));
        }
    }
    ev(w, Event::Empty(t));
    ev(w, Event::End(BytesEnd::new("ScalarVariable")));
}

/// `<ModelStructure>`: each output with the inputs it depends on at once (feedthrough), and
/// the initial unknowns.
fn model_structure(w: &mut W, info: &ModelInfo) {
    ev(w, Event::Start(BytesStart::new("ModelStructure")));
    ev(w, Event::Start(BytesStart::new("Outputs")));
    for (i, v) in info.variables.iter().enumerate() {
        if v.causality != Causality::Output {
            continue;
        }
        let deps: Vec<String> = info
            .feedthrough
            .iter()
            .find(|(o, _)| *o == v.name)
            .map(|(_, ins)| {
                ins.iter()
                    .map(|n| (info.index(n) + 1).to_string())
                    .collect()
            })
            .unwrap_or_default();
        let mut u = BytesStart::new("Unknown");
        u.push_attribute(("index", (i + 1).to_string().as_str()));
        u.push_attribute(("dependencies", deps.join(" ").as_str()));
        ev(w, Event::Empty(u));
    }
    ev(w, Event::End(BytesEnd::new("Outputs")));
    ev(w, Event::Start(BytesStart::new("InitialUnknowns")));
    for (i, v) in info.variables.iter().enumerate() {
        if matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        ) {
            let mut u = BytesStart::new("Unknown");
            u.push_attribute(("index", (i + 1).to_string().as_str()));
            ev(w, Event::Empty(u));
        }
    }
    ev(w, Event::End(BytesEnd::new("InitialUnknowns")));
    ev(w, Event::End(BytesEnd::new("ModelStructure")));
}

/// Short HTML documentation of a model, for the FMU's documentation/index.html.
pub fn documentation(info: &ModelInfo) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut h = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{d}</p>\n<p>FMI 2.0 Co-Simulation, generated by gsa {v}. GUID {g}. \
         SI units throughout; display units are offered for convenience.</p>\n\
         <table border=\"1\"><tr><th>name</th><th>causality</th><th>unit</th><th>start</th>\
         <th>range</th><th>description</th></tr>\n",
        id = info.identifier,
        d = esc(info.description),
        v = env!("CARGO_PKG_VERSION"),
        g = info.guid()
    );
    for v in info.variables {
        let c = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculated parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        let range = match (v.min, v.max) {
            (Some(a), Some(b)) => format!("[{a}, {b}]"),
            _ => String::new(),
        };
        h.push_str(&format!(
            "<tr><td>{}</td><td>{c}</td><td>{}</td><td>{}</td><td>{range}</td><td>{}</td></tr>\n",
            v.name,
            v.unit.unwrap_or(""),
            v.start.map(|s| s.to_string()).unwrap_or_default(),
            esc(&v.full_description())
        ));
    }
    h.push_str("</table>\n</body></html>\n");
    h
}

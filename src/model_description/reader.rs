//! Reads what an FMI 2.0 Co-Simulation importer needs from any modelDescription.xml: identity,
//! the Co-Simulation capabilities, the default experiment and the scalar variables.

use crate::error::{Error, Result};
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

/// A scalar variable as declared.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    /// Name.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// "Real", "Integer", "Boolean", "String" or "Enumeration".
    pub kind: String,
    /// Causality ("local" when not given).
    pub causality: String,
    /// Variability ("continuous" when not given).
    pub variability: String,
    /// Start value as written.
    pub start: Option<String>,
    /// Unit as written.
    pub unit: Option<String>,
    /// Description.
    pub description: String,
}

/// The parts of a modelDescription an importer uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Description {
    /// fmiVersion.
    pub fmi_version: String,
    /// modelName.
    pub model_name: String,
    /// guid.
    pub guid: String,
    /// CoSimulation modelIdentifier (None: no Co-Simulation interface).
    pub cs_identifier: Option<String>,
    /// CoSimulation attributes as written.
    pub cs_attributes: HashMap<String, String>,
    /// DefaultExperiment stepSize (s).
    pub default_step: Option<f64>,
    /// DefaultExperiment stopTime (s).
    pub default_stop: Option<f64>,
    /// Variables in order.
    pub variables: Vec<ScalarVariable>,
}

impl Description {
    /// The variable of this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

fn attrs(e: &BytesStart) -> Result<HashMap<String, String>> {
    let mut m = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|x| parse_err(x.to_string()))?;
        let k = a.key.as_ref().to_string();
        let v = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|x| parse_err(x.to_string()))?
            .into_owned();
        m.insert(k, v);
    }
    Ok(m)
}

fn parse_err(message: String) -> Error {
    Error::Parse {
        path: "modelDescription.xml".into(),
        message,
    }
}

/// Parses modelDescription.xml text.
pub fn parse(xml: &str) -> Result<Description> {
    let mut r = Reader::from_str(xml);
    r.config_mut().trim_text(true);
    let mut d = Description::default();
    let mut current: Option<ScalarVariable> = None;
    loop {
        let ev = r.read_event().map_err(|e| parse_err(e.to_string()))?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                if e.name().as_ref() == "ScalarVariable"
                    && let Some(v) = current.take()
                {
                    d.variables.push(v);
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let a = attrs(e)?;
        let get = |k: &str| a.get(k).cloned();
        match e.name().as_ref() {
            "fmiModelDescription" => {
                d.fmi_version = get("fmiVersion").unwrap_or_default();
                d.model_name = get("modelName").unwrap_or_default();
                d.guid = get("guid").unwrap_or_default();
            }
            "CoSimulation" => {
                d.cs_identifier = get("modelIdentifier");
                d.cs_attributes = a.clone();
            }
            "DefaultExperiment" => {
                d.default_step = get("stepSize").and_then(|s| s.parse().ok());
                d.default_stop = get("stopTime").and_then(|s| s.parse().ok());
            }
            "ScalarVariable" => {
                let vr = get("valueReference")
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| {
                        parse_err(format!("variable {:?} has no valueReference", get("name")))
                    })?;
                let v = ScalarVariable {
                    name: get("name").ok_or_else(|| parse_err("a variable has no name".into()))?,
                    vr,
                    kind: String::new(),
                    causality: get("causality").unwrap_or_else(|| "local".into()),
                    variability: get("variability").unwrap_or_else(|| "continuous".into()),
                    start: None,
                    unit: None,
                    description: get("description").unwrap_or_default(),
                };
                if empty {
                    d.variables.push(v);
                } else {
                    current = Some(v);
                }
            }
            k @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration") => {
                if let Some(v) = current.as_mut() {
                    v.kind = k.to_string();
                    v.start = get("start");
                    v.unit = get("unit");
                }
            }
            _ => {}
        }
    }
    if d.fmi_version != "2.0" {
        return Err(parse_err(format!(
            "fmiVersion {:?}: only FMI 2.0 is supported",
            d.fmi_version
        )));
    }
    Ok(d)
}

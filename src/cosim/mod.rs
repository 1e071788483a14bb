//! Co-simulation slaves over the variable tables: the one library API that the FMU glue and the
//! zenoh bridge drive. A [`Slave`] holds one value per variable of its table, checks every value
//! it is given against the table, builds its model from the parameters when initialisation
//! ends, and steps it. It knows nothing of C, FMI calling conventions or networks: the callers
//! decide which variables may be set in which phase.
//!
//! Input derivatives (m/s^3 for accelerations) make an input linear over the next step; setting
//! an input's value clears its derivative, so a stale ramp never outlives the value it went
//! with. SI units throughout.

mod absorber;
mod building;

pub use absorber::config as absorber_config;
pub use absorber::parameters_from_config as absorber_parameters;
pub use building::config as building_config;

use crate::error::{Error, Result};
use crate::variables::{Causality, ModelInfo, models};
use serde::{Deserialize, Serialize};

/// A model behind a slave: built from the parameter values, stepped over the input values.
pub(crate) trait Model: Send {
    /// Advances `h` (s), reading inputs from `values` (and their first derivatives from `ders`,
    /// per variable), writing outputs into `values`.
    fn step(&mut self, h: f64, values: &mut [f64], ders: &[f64]) -> Result<()>;
    /// Writes every output and calculated parameter for the current state and inputs.
    fn outputs(&self, values: &mut [f64]);
    /// The evolving state as bytes (exact round trip).
    fn save(&self) -> Vec<u8>;
    /// Restores bytes from `save` of a model with the same parameters.
    fn load(&mut self, bytes: &[u8]) -> Result<()>;
}

type Build = fn(&[f64], &mut (dyn FnMut(&str) + Send)) -> Result<Box<dyn Model>>;

fn builder(info: &ModelInfo) -> Build {
    match info.identifier {
        "GranularAbsorber" => absorber::build,
        "ShearBuilding" => building::build,
        other => unreachable!("no model behind table {other}"),
    }
}

/// The model whose GUID this is.
pub fn model_for_guid(guid: &str) -> Option<&'static ModelInfo> {
    models().into_iter().find(|m| m.guid() == guid)
}

/// The model with this identifier.
pub fn model_by_identifier(id: &str) -> Option<&'static ModelInfo> {
    models().into_iter().find(|m| m.identifier == id)
}

/// A co-simulation slave: variable values, model, time.
pub struct Slave {
    info: &'static ModelInfo,
    values: Vec<f64>,
    ders: Vec<f64>,
    time: f64,
    model: Option<Box<dyn Model>>,
}

/// A saved slave state, restorable bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SlaveState {
    model: String,
    time: f64,
    values: Vec<f64>,
    ders: Vec<f64>,
    initialised: bool,
    blob: Vec<u8>,
}

impl SlaveState {
    /// Serialises to bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("slave state serialises")
    }
    /// Reads bytes from `to_bytes`.
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        serde_json::from_slice(b).map_err(|e| Error::Parse {
            path: "serialized FMU state".into(),
            message: e.to_string(),
        })
    }
}

impl Slave {
    /// A slave of `info` at its start values, not yet initialised.
    pub fn new(info: &'static ModelInfo) -> Self {
        Slave {
            info,
            values: info.start_values(),
            ders: vec![0.0; info.variables.len()],
            time: 0.0,
            model: None,
        }
    }

    /// Its variable table.
    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    /// Whether initialisation has built the model.
    pub fn is_initialised(&self) -> bool {
        self.model.is_some()
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the start time (s), before initialisation.
    pub fn set_time(&mut self, t: f64) -> Result<()> {
        if !t.is_finite() {
            return Err(Error::Input {
                name: "start time",
                value: t,
                allowed: "finite (s)",
            });
        }
        self.time = t;
        Ok(())
    }

    /// Value of variable `index` (table order).
    pub fn get(&self, index: usize) -> f64 {
        self.values[index]
    }

    /// Sets variable `index` after checking it against the table; outputs with direct
    /// feedthrough are brought up to date.
    pub fn set(&mut self, index: usize, value: f64) -> Result<()> {
        let var = &self.info.variables[index];
        var.check(value)?;
        self.values[index] = value;
        self.ders[index] = 0.0;
        // Only outputs the table declares as depending on inputs follow them at once.
        if var.causality == Causality::Input
            && !self.info.feedthrough.is_empty()
            && let Some(m) = &self.model
        {
            m.outputs(&mut self.values);
        }
        Ok(())
    }

    /// Sets the first time derivative of input `index` over the next step (unit/s).
    pub fn set_derivative(&mut self, index: usize, order: i32, value: f64) -> Result<()> {
        self.check_derivative(index, order, value)?;
        self.ders[index] = value;
        Ok(())
    }

    /// Checks what [`Slave::set_derivative`] would set, changing nothing.
    pub fn check_derivative(&self, index: usize, order: i32, value: f64) -> Result<()> {
        let var = &self.info.variables[index];
        let bad = |allowed: &str| Error::Variable {
            name: format!("der({})", var.name),
            value,
            allowed: allowed.to_string(),
        };
        if var.causality != Causality::Input {
            return Err(bad("set on an input only"));
        }
        if order != 1 {
            return Err(bad("of order 1: the inputs are interpolated linearly"));
        }
        if !value.is_finite() || value.abs() > 1e9 {
            return Err(bad("finite, |value| <= 1e9 per second"));
        }
        Ok(())
    }

    /// Builds the model from the parameters (places and settles the charge for the absorber),
    /// reporting progress through `log`.
    pub fn initialise(&mut self, log: &mut (dyn FnMut(&str) + Send)) -> Result<()> {
        let model = builder(self.info)(&self.values, log)?;
        model.outputs(&mut self.values);
        self.model = Some(model);
        Ok(())
    }

    /// Steps from `t` (s, must match the slave's time) by `h` (s).
    pub fn step(&mut self, t: f64, h: f64) -> Result<()> {
        let Some(model) = self.model.as_mut() else {
            return Err(Error::State("the model is not initialised".into()));
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::Input {
                name: "communicationStepSize",
                value: h,
                allowed: "finite and > 0 (s)",
            });
        }
        let tol = 1e-9 * t.abs().max(1.0) + 1e-6 * h;
        if !t.is_finite() || (t - self.time).abs() > tol {
            return Err(Error::State(format!(
                "currentCommunicationPoint {t} s differs from the slave's time {} s",
                self.time
            )));
        }
        // Inputs are checked before anything moves; a divergence leaves the model unusable,
        // and the FMU glue then allows only reset, set-state or free.
        model.step(h, &mut self.values, &self.ders)?;
        self.time = t + h;
        Ok(())
    }

    /// Saves everything that evolves.
    pub fn state(&self) -> SlaveState {
        SlaveState {
            model: self.info.identifier.to_string(),
            time: self.time,
            values: self.values.clone(),
            ders: self.ders.clone(),
            initialised: self.model.is_some(),
            blob: self.model.as_ref().map(|m| m.save()).unwrap_or_default(),
        }
    }

    /// Restores a state saved by an initialised slave with the same parameters.
    pub fn set_state(&mut self, s: &SlaveState) -> Result<()> {
        if s.model != self.info.identifier || s.values.len() != self.values.len() {
            return Err(Error::State(format!(
                "the state belongs to model {}, not {}",
                s.model, self.info.identifier
            )));
        }
        let Some(model) = self.model.as_mut() else {
            return Err(Error::State(
                "a state can be restored into an initialised instance only".into(),
            ));
        };
        if !s.initialised {
            return Err(Error::State(
                "the state was saved before initialisation".into(),
            ));
        }
        let params_differ = self.info.variables.iter().enumerate().any(|(i, v)| {
            v.causality == Causality::Parameter && s.values[i].to_bits() != self.values[i].to_bits()
        });
        if params_differ {
            return Err(Error::State(
                "the state was saved by an instance with other parameters".into(),
            ));
        }
        model.load(&s.blob)?;
        self.time = s.time;
        self.values.clone_from(&s.values);
        self.ders.clone_from(&s.ders);
        Ok(())
    }

    /// Back to the start values, uninitialised (fmi2Reset).
    pub fn reset(&mut self) {
        *self = Slave::new(self.info);
    }
}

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
mod cantilever;

pub use absorber::config as absorber_config;
pub use absorber::parameters_from_config as absorber_parameters;
pub use building::config as building_config;
pub use cantilever::config as cantilever_config;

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
    /// The absorber behind the model, for pictures of its charge (None: no charge).
    fn absorber(&self) -> Option<&crate::absorber::Absorber> {
        None
    }
}

type Build = fn(&[f64], &mut (dyn FnMut(&str) + Send)) -> Result<Box<dyn Model>>;
type Restore = fn(&[f64], &[u8]) -> Result<Box<dyn Model>>;

/// How a table's model is built from parameters (placing and settling the charge), and rebuilt
/// from parameters and a saved state (no settling).
fn builder(info: &ModelInfo) -> (Build, Restore) {
    match info.identifier {
        "GranularAbsorber" => (absorber::build, absorber::restore),
        "ShearBuilding" => (building::build, building::restore),
        "Cantilever" => (cantilever::build, cantilever::restore),
        other => unreachable!("no model behind table {other}"),
    }
}

/// Restores a structure model's saved state into `s`: the bytes decoded as `what`, refused when
/// a displacement or velocity is not finite or their count is not `s`'s (`count` names it).
pub(crate) fn load_structure(
    s: &mut crate::structure::Structure,
    bytes: &[u8],
    what: &str,
    count: &str,
) -> Result<()> {
    let st: crate::structure::StructureState = decode(bytes, what)?;
    let finite = st.x.iter().chain(&st.v).all(|x| x.is_finite()) && st.time_s.is_finite();
    if !finite {
        return Err(Error::State("the state holds a non-finite displacement or velocity".into()));
    }
    if st.x.len() != s.floors() || st.v.len() != s.floors() {
        return Err(Error::State(format!("the state has another {count}")));
    }
    s.set_state(st);
    Ok(())
}

/// Decodes a model's postcard state, refusing short, malformed or over-long bytes.
pub(crate) fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8], what: &str) -> Result<T> {
    let bad = |m: String| Error::Parse {
        path: what.into(),
        message: m,
    };
    let (v, rest) = postcard::take_from_bytes(bytes).map_err(|e| bad(e.to_string()))?;
    if !rest.is_empty() {
        return Err(bad(format!("{} trailing bytes", rest.len())));
    }
    Ok(v)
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

/// A saved slave state, restorable bit for bit: every variable value (so every parameter, and
/// the model can be rebuilt from it in any instance of the same model), the input derivatives,
/// the time and the model's evolving state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SlaveState {
    guid: String,
    time: f64,
    values: Vec<f64>,
    ders: Vec<f64>,
    initialised: bool,
    blob: Vec<u8>,
}

/// The first bytes of a serialised state.
pub const STATE_MAGIC: &[u8; 8] = b"GSASTATE";
/// The format of serialised states: bumped whenever their layout changes, and checked.
pub const STATE_FORMAT: u32 = 4;

impl SlaveState {
    /// Serialises to bytes: [`STATE_MAGIC`], [`STATE_FORMAT`] (u32 little-endian), then the
    /// state in postcard's compact binary format.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(self.blob.len() + 8 * self.values.len() * 2 + 64);
        b.extend_from_slice(STATE_MAGIC);
        b.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        postcard::to_io(self, &mut b).expect("slave state serialises");
        b
    }
    /// Reads bytes from `to_bytes`, refusing foreign, truncated or other-format bytes.
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        let bad = |m: String| Error::Parse {
            path: "serialized FMU state".into(),
            message: m,
        };
        if b.len() < 12 || &b[..8] != STATE_MAGIC {
            return Err(bad(format!(
                "not a gsa state ({} bytes without the {:?} header)",
                b.len(),
                std::str::from_utf8(STATE_MAGIC).unwrap_or_default()
            )));
        }
        let format = u32::from_le_bytes([b[8], b[9], b[10], b[11]]);
        if format != STATE_FORMAT {
            return Err(bad(format!(
                "state format {format}, this gsa reads format {STATE_FORMAT}"
            )));
        }
        decode(&b[12..], "serialized FMU state")
    }
    /// The GUID of the model that saved it.
    pub fn guid(&self) -> &str {
        &self.guid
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
            return Err(Error::input("start time", t, "finite (s)"));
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
        let model = builder(self.info).0(&self.values, log)?;
        model.outputs(&mut self.values);
        self.model = Some(model);
        Ok(())
    }

    /// The absorber of an initialised GranularAbsorber slave, for pictures of its charge.
    pub fn absorber(&self) -> Option<&crate::absorber::Absorber> {
        self.model.as_ref().and_then(|m| m.absorber())
    }

    /// Steps from `t` (s, must match the slave's time) by `h` (s).
    pub fn step(&mut self, t: f64, h: f64) -> Result<()> {
        let Some(model) = self.model.as_mut() else {
            return Err(Error::State("the model is not initialised".into()));
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::input("communicationStepSize", h, "finite and > 0 (s)"));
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

    /// Saves everything that evolves, with every parameter.
    pub fn state(&self) -> SlaveState {
        SlaveState {
            guid: self.info.guid(),
            time: self.time,
            values: self.values.clone(),
            ders: self.ders.clone(),
            initialised: self.model.is_some(),
            blob: self.model.as_ref().map(|m| m.save()).unwrap_or_default(),
        }
    }

    fn is_neutral(&self, i: usize) -> bool {
        self.info.result_neutral.contains(&self.info.variables[i].name)
    }

    /// Checks a state against this slave's table: the model's GUID, one value and one
    /// derivative per variable, every value finite and every parameter in its range.
    pub fn check_state(&self, s: &SlaveState) -> Result<()> {
        let guid = self.info.guid();
        if s.guid != guid {
            return Err(Error::State(format!(
                "the state belongs to the model with GUID {}, not to {} ({guid})",
                s.guid, self.info.identifier
            )));
        }
        let n = self.info.variables.len();
        if s.values.len() != n || s.ders.len() != n {
            return Err(Error::State(format!(
                "the state has {} values and {} derivatives; {} has {n} variables",
                s.values.len(),
                s.ders.len(),
                self.info.identifier
            )));
        }
        if !s.time.is_finite() || s.ders.iter().any(|d| !d.is_finite()) {
            return Err(Error::State("the state's time or an input derivative is not finite".into()));
        }
        for (v, x) in self.info.variables.iter().zip(&s.values) {
            let checked = matches!(v.causality, Causality::Parameter | Causality::Input);
            if checked || !x.is_finite() {
                v.check(*x).map_err(|e| Error::State(format!("in the state: {e}")))?;
            }
        }
        if s.initialised == s.blob.is_empty() {
            // An initialised model always saves something, an uninitialised one nothing.
            if s.initialised {
                return Err(Error::State("the state is initialised but holds no model state".into()));
            }
            return Err(Error::State("the state is uninitialised but holds a model state".into()));
        }
        Ok(())
    }

    /// Restores a state saved by any slave of the same model, in any phase: the model is
    /// rebuilt from the state's parameters (without settling) unless this slave already runs
    /// with the same ones. Parameters that change no result (the thread count) keep this
    /// slave's values. A state that does not fit is refused and nothing changes.
    pub fn set_state(&mut self, s: &SlaveState) -> Result<()> {
        self.check_state(s)?;
        let mut values = s.values.clone();
        for i in 0..values.len() {
            if self.is_neutral(i) {
                values[i] = self.values[i];
            }
        }
        let same_parameters = self.info.variables.iter().enumerate().all(|(i, v)| {
            v.causality != Causality::Parameter || values[i].to_bits() == self.values[i].to_bits()
        });
        match (&mut self.model, s.initialised) {
            (_, false) => self.model = None,
            (Some(m), true) if same_parameters => m.load(&s.blob)?,
            _ => self.model = Some(builder(self.info).1(&values, &s.blob)?),
        }
        self.time = s.time;
        self.values = values;
        self.ders.clone_from(&s.ders);
        Ok(())
    }

    /// Back to the start values, uninitialised (fmi2Reset).
    pub fn reset(&mut self) {
        *self = Slave::new(self.info);
    }
}

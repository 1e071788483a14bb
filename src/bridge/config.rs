//! `gsa bridge` configuration (TOML): the key prefix, telemetry decimation and the instances,
//! each with parameters named as in the absorber's variable table (SI units). Example:
//!
//! ```toml
//! [bridge]
//! prefix = "gsa"          # keys are <prefix>/<id>/step, ...
//! telemetry_every = 10    # publish telemetry every N steps (0: never)
//! queue_capacity = 64     # requests waiting per instance before new ones are refused
//! max_state_bytes = 67108864   # largest state a `state` restore may carry (bytes)
//! snapshots_dir = "."     # where instances with snapshots_s > 0 write <id>.snapshots/
//!
//! [[instance]]
//! id = "roof"
//! parameters = { slice_length = 0.02, track_radius = 0.35 }
//!
//! [[instance]]
//! id = "prototype"
//! absorber_file = "examples/lab_prototype_1pct.toml"   # an absorber TOML of the CLI
//! parameters = { slice_length = 0.02 }                 # over the file's values
//! ```

use crate::error::ConfigError;
use crate::variables::{Causality, absorber::MODEL};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeConfig {
    /// Bridge-wide settings.
    #[serde(default)]
    pub bridge: BridgeSettings,
    /// The instances served. Default: one, `absorber`, at the table's defaults.
    #[serde(default = "default_instances")]
    pub instance: Vec<InstanceConfig>,
}

/// Bridge-wide settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeSettings {
    /// Key prefix. Default "gsa".
    pub prefix: String,
    /// Telemetry every N steps; 0 publishes none. Default 10.
    pub telemetry_every: u64,
    /// Requests that may wait per instance; one more is refused with "queue full", so a flood
    /// cannot grow the bridge's memory. Default 64, in [1, 65536].
    pub queue_capacity: usize,
    /// The largest state (bytes) a `state` restore may carry; larger payloads are refused
    /// before anything is allocated. Default 64 MiB, in [1 KiB, 4 GiB].
    pub max_state_bytes: usize,
    /// The folder under which an instance whose `snapshots_s` > 0 writes `<id>.snapshots/`
    /// (VTK snapshots and dissipation maps). Default ".", the bridge's working directory.
    pub snapshots_dir: std::path::PathBuf,
}

impl Default for BridgeSettings {
    fn default() -> Self {
        BridgeSettings {
            prefix: "gsa".into(),
            telemetry_every: 10,
            queue_capacity: 64,
            max_state_bytes: super::protocol::DEFAULT_MAX_STATE_BYTES,
            snapshots_dir: ".".into(),
        }
    }
}

/// One served absorber.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceConfig {
    /// Its id, the key segment after the prefix: letters, digits, '-' and '_'.
    pub id: String,
    /// An absorber TOML of the CLI (e.g. examples/lab_prototype_1pct.toml, a file with an
    /// `[absorber]` table or the absorber keys at the top), read first; relative to the
    /// working directory.
    #[serde(default)]
    pub absorber_file: Option<String>,
    /// Parameters by variable-table name (SI units), over the file's; the others keep their
    /// defaults.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
}

impl InstanceConfig {
    /// The parameters: the absorber file's (if any), then `parameters` over them.
    pub fn resolved(&self) -> crate::error::Result<BTreeMap<String, f64>> {
        let mut out = BTreeMap::new();
        if let Some(f) = &self.absorber_file {
            let text = std::fs::read_to_string(f).map_err(|e| crate::error::Error::Io {
                path: f.clone(),
                source: e,
            })?;
            #[derive(Deserialize)]
            struct Wrapped {
                absorber: crate::config::AbsorberConfig,
            }
            let cfg = crate::jobs::parse_toml::<Wrapped>(&text)
                .map(|w| w.absorber)
                .or_else(|_| crate::jobs::parse_toml::<crate::config::AbsorberConfig>(&text))
                .map_err(|m| crate::error::Error::Parse {
                    path: f.clone(),
                    message: m,
                })?;
            cfg.validate()?;
            for (k, v) in crate::cosim::absorber_parameters(&cfg)? {
                out.insert(k.to_string(), v);
            }
        }
        out.extend(self.parameters.iter().map(|(k, v)| (k.clone(), *v)));
        Ok(out)
    }
}

fn default_instances() -> Vec<InstanceConfig> {
    vec![InstanceConfig {
        id: "absorber".into(),
        ..InstanceConfig::default()
    }]
}

impl Default for BridgeConfig {
    fn default() -> Self {
        BridgeConfig {
            bridge: BridgeSettings::default(),
            instance: default_instances(),
        }
    }
}

fn segment_ok(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

impl BridgeConfig {
    /// Checks ids, the prefix and every parameter against the variable table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let p = &self.bridge.prefix;
        if p.split('/').any(|s| !segment_ok(s)) {
            return Err(ConfigError::new(
                "bridge.prefix",
                p,
                "must be '/'-separated segments of letters, digits, '-' and '_'",
            ));
        }
        let b = &self.bridge;
        if !(1..=65536).contains(&b.queue_capacity) {
            return Err(ConfigError::new(
                "bridge.queue_capacity",
                b.queue_capacity,
                "must be in [1, 65536]",
            ));
        }
        if !(1024..=(4usize << 30)).contains(&b.max_state_bytes) {
            return Err(ConfigError::new(
                "bridge.max_state_bytes",
                b.max_state_bytes,
                "must be in [1024, 4294967296] bytes",
            ));
        }
        if self.instance.is_empty() {
            return Err(ConfigError::new(
                "instance",
                "[]",
                "must list at least one instance",
            ));
        }
        for (k, i) in self.instance.iter().enumerate() {
            if !segment_ok(&i.id) {
                return Err(ConfigError::new(
                    format!("instance[{k}].id"),
                    &i.id,
                    "must be letters, digits, '-' and '_'",
                ));
            }
            if self.instance[..k].iter().any(|o| o.id == i.id) {
                return Err(ConfigError::new(
                    format!("instance[{k}].id"),
                    &i.id,
                    "must be unique",
                ));
            }
            for (name, value) in &i.parameters {
                let field = format!("instance[{k}].parameters.{name}");
                let Some((_, var)) = MODEL.by_name(name) else {
                    return Err(ConfigError::new(
                        field,
                        name,
                        "is not a parameter of GranularAbsorber (see `gsa fmu info`)",
                    ));
                };
                if var.causality != Causality::Parameter {
                    return Err(ConfigError::new(
                        field,
                        name,
                        "is not a parameter (an input, output or calculated value)",
                    ));
                }
                var.check(*value)
                    .map_err(|e| ConfigError::new(field, value, e.to_string()))?;
            }
        }
        Ok(())
    }
}

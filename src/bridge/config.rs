//! `gsa bridge` configuration (TOML): the key prefix, telemetry decimation and the instances,
//! each with parameters named as in the absorber's variable table (SI units). Example:
//!
//! ```toml
//! [bridge]
//! prefix = "gsa"          # keys are <prefix>/<id>/step, ...
//! telemetry_every = 10    # publish telemetry every N steps (0: never)
//!
//! [[instance]]
//! id = "roof"
//! parameters = { slice_length = 0.02, track_radius = 0.35 }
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
}

impl Default for BridgeSettings {
    fn default() -> Self {
        BridgeSettings {
            prefix: "gsa".into(),
            telemetry_every: 10,
        }
    }
}

/// One served absorber.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceConfig {
    /// Its id, the key segment after the prefix: letters, digits, '-' and '_'.
    pub id: String,
    /// Parameters by variable-table name (SI units); the others keep their defaults.
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
}

fn default_instances() -> Vec<InstanceConfig> {
    vec![InstanceConfig {
        id: "absorber".into(),
        parameters: BTreeMap::new(),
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

//! GranularAbsorber behind a slave: parameter values -> [`AbsorberConfig`], inputs -> one
//! [`Absorber::step`], step outputs -> output values. SI units.

use super::Model;
use crate::absorber::{Absorber, Input, Output, State};
use crate::config::settings::{self, Setting};
use crate::config::{AbsorberConfig, MotionConfig, TrackConfig};
use crate::error::{ConfigError, Error, Result};
use crate::variables::Variable;
use crate::variables::absorber::MODEL;

/// The parameters that expose an absorber setting: (table index, variable, setting).
fn exposed() -> impl Iterator<Item = (usize, &'static Variable, &'static Setting)> {
    MODEL
        .variables
        .iter()
        .enumerate()
        .filter_map(|(i, v)| Some((i, v, v.setting?)))
}

/// Errors name what the FMU user set: the parameter, then the configuration key.
fn rename(e: Error) -> Error {
    e.renamed(|key| {
        exposed()
            .find(|(_, _, s)| key == s.key)
            .map(|(_, v, s)| format!("parameter {} ({})", v.name, s.key))
            .unwrap_or_else(|| key.to_string())
    })
}

/// The absorber configuration the parameter values describe: each exposed setting set from
/// its parameter, 0 leaving an optional one out. The fill level is always given (0 is an empty
/// container), and a charge mass above 0 takes its place.
pub fn config(values: &[f64]) -> AbsorberConfig {
    // One JSON form for all the settings, not a round trip per setting.
    let mut json = serde_json::to_value(AbsorberConfig::default()).expect("a configuration serialises");
    for (i, _, s) in exposed() {
        let x = values[i];
        let absent = s.default.is_none() && x == 0.0 && s.key != settings::FILL_LEVEL.key;
        crate::config::assign(&mut json, s.key, (!absent).then_some(x))
            .expect("every exposed setting is a key of the default configuration");
    }
    let mut cfg: AbsorberConfig =
        serde_json::from_value(json).expect("the table's values form a configuration");
    if cfg.charge.charge_mass_kg.is_some() {
        cfg.charge.fill_level = None;
    }
    cfg
}

struct AbsorberModel {
    absorber: Absorber,
    last: Output,
    /// Inputs at the end of initialisation: the outputs before the first step are the force
    /// of the charge at rest under them.
    at_rest: bool,
    pendulum_length: f64,
}

pub(super) fn build(values: &[f64], log: &mut (dyn FnMut(&str) + Send)) -> Result<Box<dyn Model>> {
    let mut cfg = config(values);
    // The floor as the inputs hold it when initialisation ends is the floor the absorber rests
    // on; a master that sends no tilt before then (a bridge instance) gives it as initial_tilt.
    let theta = values[idx("theta")];
    let s = &settings::INITIAL_TILT;
    if theta != 0.0 {
        if !(theta >= s.min && theta <= s.max) {
            return Err(ConfigError::new(
                format!("input theta at the end of initialisation ({})", s.key),
                theta,
                format!("must be in [{}, {}] rad", s.min, s.max),
            )
            .into());
        }
        if cfg.initial.tilt_rad != 0.0 && cfg.initial.tilt_rad != theta {
            return Err(ConfigError::new(
                "parameter initial_tilt",
                cfg.initial.tilt_rad,
                format!("differs from the input theta ({theta} rad) the absorber rests on at the end of initialisation: set one"),
            )
            .into());
        }
        cfg.initial.tilt_rad = theta;
    }
    cfg.validate().map_err(|e| rename(e.into()))?;
    log(&format!(
        "placing and settling the charge (at most {} s of simulated time)",
        cfg.solver.settle_max_s
    ));
    let absorber = Absorber::with_progress(&cfg, &mut |r| {
        log(&format!(
            "settling: t = {:.4} s, rms grain speed {:.3e} m/s",
            r.time_s, r.rms_speed_m_s
        ))
    })
    .map_err(|e| rename(e.into()))?;
    let r = absorber.settle_report();
    log(&format!(
        "{} grains settled in {:.4} s simulated ({} steps, {:.1} s wall, rms speed {:.2e} m/s{})",
        absorber.particles(),
        r.time_s,
        r.steps,
        r.wall_time_s,
        r.rms_speed_m_s,
        if r.settled || absorber.particles() == 0 {
            ""
        } else {
            "; stopped at settle_max_time"
        }
    ));
    let pendulum_length = absorber.track().pendulum_length().unwrap_or(1.0);
    Ok(Box::new(AbsorberModel {
        absorber,
        last: Output::default(),
        at_rest: true,
        pendulum_length,
    }))
}

fn idx(name: &str) -> usize {
    MODEL.index(name)
}

impl Model for AbsorberModel {
    fn step(&mut self, h: f64, values: &mut [f64], ders: &[f64]) -> Result<()> {
        let (ix, iy, it) = (idx("a_x"), idx("a_y"), idx("theta_ddot"));
        let input = Input {
            a_x: values[ix],
            a_y: values[iy],
            da_x: ders[ix],
            da_y: ders[iy],
            theta: values[idx("theta")],
            theta_dot: values[idx("theta_dot")],
            theta_ddot: values[it],
            dtheta_ddot: ders[it],
        };
        self.last = self.absorber.step(h, &input)?;
        self.at_rest = false;
        self.outputs(values);
        Ok(())
    }

    fn outputs(&self, values: &mut [f64]) {
        let a = &self.absorber;
        let o = &self.last;
        let (f_x, f_y, m_z) = if self.at_rest {
            // Before the first step the charge rests in the container: its weight and
            // pseudo-force m_tot (g - a) act through its centre of mass.
            let acc = crate::V3::new(values[idx("a_x")], values[idx("a_y")], 0.0);
            let (f, m) = a.resting_load(acc, values[idx("theta")]);
            (f.x, f.y, m)
        } else {
            (o.f_x_n, o.f_y_n, o.m_z_n_m)
        };
        let set = |values: &mut [f64], name: &str, x: f64| values[idx(name)] = x;
        set(values, "F_x", f_x);
        set(values, "F_y", f_y);
        set(values, "M_z", m_z);
        let (fxi, fyi) = if self.at_rest {
            (f_x, f_y)
        } else {
            (o.f_x_inst_n, o.f_y_inst_n)
        };
        set(values, "F_x_inst", fxi);
        set(values, "F_y_inst", fyi);
        let st = a.state();
        set(values, "phi", st.s / self.pendulum_length);
        set(values, "phi_dot", st.s_dot / self.pendulum_length);
        set(values, "spin", st.spin);
        set(values, "charge_kinetic_energy", a.energy().kinetic_grains_j);
        set(values, "dissipated_energy", st.books.dissipated());
        set(values, "dissipation_power", o.dissipation_w);
        set(values, "wall_contact_fraction", o.wall_contact_fraction);
        let p = a.momentum();
        set(values, "momentum_x", p.x);
        set(values, "momentum_y", p.y);
        set(values, "angular_momentum_z", a.angular_momentum());
        set(values, "charge_mass", a.charge_mass());
        set(values, "grain_count", a.particles() as f64);
        set(values, "total_mass", a.total_mass());
        set(
            values,
            "container_frequency",
            a.container_frequency_hz().unwrap_or(0.0),
        );
        set(values, "dem_time_step_used", a.dem_dt());
    }

    fn save(&self) -> Vec<u8> {
        // The last step's outputs travel with the state: they are what getReal returns.
        postcard::to_stdvec(&(self.absorber.state(), self.last, self.at_rest))
            .expect("absorber state serialises")
    }

    fn load(&mut self, bytes: &[u8]) -> Result<()> {
        let (st, last, at_rest): (State, Output, bool) = super::decode(bytes, "GranularAbsorber state")?;
        self.absorber.restore_state(st).map_err(|e| rename(e.into()))?;
        self.last = last;
        self.at_rest = at_rest;
        Ok(())
    }

    fn absorber(&self) -> Option<&Absorber> {
        Some(&self.absorber)
    }
}

/// A model rebuilt from its parameter values and a saved state, without settling.
pub(super) fn restore(values: &[f64], bytes: &[u8]) -> Result<Box<dyn Model>> {
    let cfg = config(values);
    cfg.validate().map_err(|e| rename(e.into()))?;
    let (st, last, at_rest): (State, Output, bool) = super::decode(bytes, "GranularAbsorber state")?;
    let absorber = Absorber::from_state(&cfg, st).map_err(|e| rename(e.into()))?;
    let pendulum_length = absorber.track().pendulum_length().unwrap_or(1.0);
    Ok(Box::new(AbsorberModel {
        absorber,
        last,
        at_rest,
        pendulum_length,
    }))
}

/// The parameter values (by table name) that describe `cfg`, the inverse of [`config`]. The
/// co-simulation model has the circular track and the rolling container only; a setting it
/// does not expose must be at its default: the error names the first key it cannot carry.
pub fn parameters_from_config(cfg: &AbsorberConfig) -> Result<Vec<(&'static str, f64)>> {
    let no = |field: &str, why: &str| -> Error {
        ConfigError::new(field, "set", why.to_string()).into()
    };
    if !matches!(cfg.track, TrackConfig::Circular { .. }) {
        return Err(no("track.kind", "the co-simulation model has the circular track only"));
    }
    if cfg.motion != MotionConfig::Rolling {
        return Err(no("motion.kind", "the co-simulation model is the rolling container"));
    }
    // End caps of a given thickness are carried as the polar moment they give.
    let mut cfg = cfg.clone();
    if cfg.container.end_cap_thickness_m.is_some() {
        cfg.container.polar_moment_kg_m2 = Some(cfg.container.polar_moment());
        cfg.container.end_cap_thickness_m = None;
    }
    let (ours, defaults) = (
        serde_json::to_value(&cfg).expect("a configuration serialises"),
        serde_json::to_value(AbsorberConfig::default()).expect("a configuration serialises"),
    );
    let get = |v: &serde_json::Value, key: &str| crate::config::lookup(v, key);
    for s in settings::ALL {
        let carried = exposed().any(|(_, _, e)| e.key == s.key);
        if !carried && get(&ours, s.key) != get(&defaults, s.key) {
            return Err(no(
                s.key,
                "is not a parameter of the co-simulation model; leave it at its default",
            ));
        }
    }
    Ok(exposed()
        .map(|(_, v, s)| {
            // Left out, the fill level is 1 % (and a charge mass overrides it anyway).
            let absent = if s.key == settings::FILL_LEVEL.key { 0.01 } else { 0.0 };
            let x = get(&ours, s.key).unwrap_or(absent);
            (v.name, x)
        })
        .collect())
}

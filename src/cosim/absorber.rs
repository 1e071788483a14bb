//! GranularAbsorber behind a slave: parameter values -> [`AbsorberConfig`], inputs -> one
//! [`Absorber::step`], step outputs -> output values. SI units.

use super::Model;
use crate::absorber::{Absorber, Input, Output, State};
use crate::config::{
    AbsorberConfig, ChargeConfig, ContainerConfig, InitialConfig, MaterialConfig, SolverConfig,
    TrackConfig,
};
use crate::error::{ConfigError, Error, Result};
use crate::variables::absorber::MODEL;

/// Configuration field -> parameter name, so errors name what the FMU user set.
const FIELDS: &[(&str, &str)] = &[
    ("track.radius_m", "track_radius"),
    ("track.rolling_loss_n_s_m", "track_rolling_loss"),
    ("container.outer_radius_m", "outer_radius"),
    ("container.inner_radius_m", "inner_radius"),
    ("container.length_m", "length"),
    ("container.mass_kg", "container_mass"),
    ("container.polar_moment_kg_m2", "polar_moment"),
    ("charge.fill_level", "fill_level"),
    ("charge.charge_mass_kg", "charge_mass_set"),
    ("charge.diameter_min_m", "diameter_min"),
    ("charge.diameter_max_m", "diameter_max"),
    ("charge.density_kg_m3", "grain_density"),
    ("charge.bulk_density_kg_m3", "bulk_density"),
    ("charge.slice_length_m", "slice_length"),
    ("material.k_n_n_m", "k_n"),
    ("material.restitution", "restitution"),
    ("material.wall_restitution", "wall_restitution"),
    ("material.friction", "friction"),
    ("material.wall_friction", "wall_friction"),
    ("material.rolling_friction", "rolling_friction"),
    ("solver.dt_s", "dem_time_step"),
    ("solver.settle_max_s", "settle_max_time"),
    ("solver.settle_speed_m_s", "settle_speed"),
    ("solver.threads", "threads"),
    ("initial.angle_rad", "initial_angle"),
];

fn rename(e: Error) -> Error {
    match e {
        Error::Config(c) => {
            let field = FIELDS
                .iter()
                .find(|(f, _)| c.field == *f)
                .map(|(_, p)| format!("parameter {p} ({})", c.field))
                .unwrap_or(c.field);
            Error::Config(ConfigError { field, ..c })
        }
        other => other,
    }
}

fn positive_or_none(x: f64) -> Option<f64> {
    (x > 0.0).then_some(x)
}

/// The absorber configuration the parameter values describe.
pub fn config(values: &[f64]) -> AbsorberConfig {
    let p = |name: &str| values[MODEL.index(name)];
    let charge_mass = positive_or_none(p("charge_mass_set"));
    AbsorberConfig {
        container: ContainerConfig {
            outer_radius_m: p("outer_radius"),
            inner_radius_m: p("inner_radius"),
            length_m: p("length"),
            mass_kg: p("container_mass"),
            polar_moment_kg_m2: positive_or_none(p("polar_moment")),
            end_cap_thickness_m: None,
        },
        track: TrackConfig::Circular {
            radius_m: p("track_radius"),
            rolling_loss_n_s_m: p("track_rolling_loss"),
        },
        motion: Default::default(),
        charge: ChargeConfig {
            fill_level: if charge_mass.is_some() {
                None
            } else {
                Some(p("fill_level"))
            },
            charge_mass_kg: charge_mass,
            grain_count: None,
            diameter_min_m: p("diameter_min"),
            diameter_max_m: p("diameter_max"),
            density_kg_m3: p("grain_density"),
            bulk_density_kg_m3: p("bulk_density"),
            slice_length_m: positive_or_none(p("slice_length")),
            seed: p("seed") as u64,
        },
        material: MaterialConfig {
            k_n_n_m: p("k_n"),
            restitution: p("restitution"),
            wall_restitution: positive_or_none(p("wall_restitution")),
            friction: p("friction"),
            wall_friction: p("wall_friction"),
            rolling_friction: p("rolling_friction"),
            ..MaterialConfig::default()
        },
        solver: SolverConfig {
            dt_s: p("dem_time_step"),
            threads: p("threads") as usize,
            settle_max_s: p("settle_max_time"),
            settle_speed_m_s: p("settle_speed"),
            ..SolverConfig::default()
        },
        initial: InitialConfig {
            angle_rad: p("initial_angle"),
            speed_m_s: 0.0,
        },
    }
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
    let cfg = config(values);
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
    .map_err(rename)?;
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
        let (ix, iy) = (idx("a_x"), idx("a_y"));
        let input = Input {
            a_x: values[ix],
            a_y: values[iy],
            da_x: ders[ix],
            da_y: ders[iy],
        };
        self.last = self.absorber.step(h, &input)?;
        self.at_rest = false;
        self.outputs(values);
        Ok(())
    }

    fn outputs(&self, values: &mut [f64]) {
        let a = &self.absorber;
        let o = &self.last;
        let (f_x, f_y) = if self.at_rest {
            // Before the first step the charge rests in the container: F = m_tot g_eff.
            let m = a.total_mass();
            (
                -m * values[idx("a_x")],
                -m * (crate::G + values[idx("a_y")]),
            )
        } else {
            (o.f_x_n, o.f_y_n)
        };
        let set = |values: &mut [f64], name: &str, x: f64| values[idx(name)] = x;
        set(values, "F_x", f_x);
        set(values, "F_y", f_y);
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
        self.absorber.restore_state(st).map_err(rename)?;
        self.last = last;
        self.at_rest = at_rest;
        Ok(())
    }
}

/// A model rebuilt from its parameter values and a saved state, without settling.
pub(super) fn restore(values: &[f64], bytes: &[u8]) -> Result<Box<dyn Model>> {
    let cfg = config(values);
    cfg.validate().map_err(|e| rename(e.into()))?;
    let (st, last, at_rest): (State, Output, bool) = super::decode(bytes, "GranularAbsorber state")?;
    let absorber = Absorber::from_state(&cfg, st).map_err(rename)?;
    let pendulum_length = absorber.track().pendulum_length().unwrap_or(1.0);
    Ok(Box::new(AbsorberModel {
        absorber,
        last,
        at_rest,
        pendulum_length,
    }))
}

/// The parameter values (by table name) that describe `cfg`, the inverse of [`config`]. The
/// co-simulation model has the circular track and the rolling container only, and the solver
/// settings of the table: the error names the first key it cannot carry.
pub fn parameters_from_config(cfg: &AbsorberConfig) -> Result<Vec<(&'static str, f64)>> {
    let no = |field: &str, why: &str| -> Error {
        ConfigError::new(field, "set", why.to_string()).into()
    };
    let defaults = AbsorberConfig::default();
    let TrackConfig::Circular {
        radius_m,
        rolling_loss_n_s_m,
    } = cfg.track
    else {
        return Err(no(
            "track.kind",
            "the co-simulation model has the circular track only",
        ));
    };
    if cfg.motion != defaults.motion {
        return Err(no(
            "motion.kind",
            "the co-simulation model is the rolling container",
        ));
    }
    if cfg.charge.grain_count.is_some() {
        return Err(no(
            "charge.grain_count",
            "give fill_level or charge_mass_kg instead",
        ));
    }
    if cfg.material.k_t_ratio != defaults.material.k_t_ratio {
        return Err(no(
            "material.k_t_ratio",
            "is not a parameter of the co-simulation model",
        ));
    }
    let s = &cfg.solver;
    let d = &defaults.solver;
    for (f, a, b) in [
        ("solver.dt_fraction", s.dt_fraction, d.dt_fraction),
        ("solver.empty_dt_s", s.empty_dt_s, d.empty_dt_s),
        ("solver.skin_fraction", s.skin_fraction, d.skin_fraction),
        ("initial.speed_m_s", cfg.initial.speed_m_s, 0.0),
    ] {
        if a != b {
            return Err(no(
                f,
                "is not a parameter of the co-simulation model; leave it at its default",
            ));
        }
    }
    if cfg.charge.seed > i32::MAX as u64 {
        return Err(
            ConfigError::new("charge.seed", cfg.charge.seed, "must be <= 2147483647 here").into(),
        );
    }
    let c = &cfg.container;
    let polar = match (c.polar_moment_kg_m2, c.end_cap_thickness_m) {
        (None, None) => 0.0,
        _ => c.polar_moment(),
    };
    let m = &cfg.material;
    Ok(vec![
        ("track_radius", radius_m),
        ("track_rolling_loss", rolling_loss_n_s_m),
        ("outer_radius", c.outer_radius_m),
        ("inner_radius", c.inner_radius_m),
        ("length", c.length_m),
        ("container_mass", c.mass_kg),
        ("polar_moment", polar),
        ("fill_level", cfg.charge.fill_level.unwrap_or(0.01)),
        ("charge_mass_set", cfg.charge.charge_mass_kg.unwrap_or(0.0)),
        ("diameter_min", cfg.charge.diameter_min_m),
        ("diameter_max", cfg.charge.diameter_max_m),
        ("grain_density", cfg.charge.density_kg_m3),
        ("bulk_density", cfg.charge.bulk_density_kg_m3),
        ("k_n", m.k_n_n_m),
        ("restitution", m.restitution),
        ("wall_restitution", m.wall_restitution.unwrap_or(0.0)),
        ("friction", m.friction),
        ("wall_friction", m.wall_friction),
        ("rolling_friction", m.rolling_friction),
        ("dem_time_step", s.dt_s),
        ("slice_length", cfg.charge.slice_length_m.unwrap_or(0.0)),
        ("initial_angle", cfg.initial.angle_rad),
        ("settle_max_time", s.settle_max_s),
        ("settle_speed", s.settle_speed_m_s),
        ("seed", cfg.charge.seed as f64),
        ("threads", s.threads as f64),
    ])
}

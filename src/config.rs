//! Serde configuration of the absorber and the structures, with validation.
//!
//! Every struct denies unknown keys; every key names its SI unit in its name or doc and has a
//! default: the lab prototype of docs/model.md section 10 (container of radius 40 mm, 200 mm long,
//! 100 g, on the 0.7 m track, 1 % fill of 1.0-1.4 mm sand). `validate` names the first field
//! outside its allowed range.

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

type R = Result<(), ConfigError>;

fn finite(field: &str, x: f64) -> R {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "must be a finite number"))
    }
}
fn positive(field: &str, x: f64) -> R {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "must be > 0"))
    }
}
fn non_negative(field: &str, x: f64) -> R {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "must be >= 0"))
    }
}
fn within(field: &str, x: f64, lo: f64, hi: f64, text: &str) -> R {
    finite(field, x)?;
    if x >= lo && x <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, format!("must be in {text}")))
    }
}

/// Whole absorber: container, track, motion, charge, grain material, solver, initial state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AbsorberConfig {
    /// The rolling container.
    pub container: ContainerConfig,
    /// The track it rolls on.
    pub track: TrackConfig,
    /// Free rolling, or prescribed spin about a fixed centre (drum studies).
    pub motion: MotionConfig,
    /// The sand charge.
    pub charge: ChargeConfig,
    /// Contact law parameters.
    pub material: MaterialConfig,
    /// Numerical settings.
    pub solver: SolverConfig,
    /// Initial container state on the track.
    pub initial: InitialConfig,
}

/// Container geometry and mass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContainerConfig {
    /// Outer (rolling) radius R_o (m). Default 0.040.
    pub outer_radius_m: f64,
    /// Inner radius R_i of the grain space (m). Default 0.0389 (950 cm^3 over 200 mm).
    pub inner_radius_m: f64,
    /// Inner length between the end walls (m). Default 0.200.
    pub length_m: f64,
    /// Container mass m_c, shell plus end caps (kg). Default 0.100.
    pub mass_kg: f64,
    /// Polar moment I_c about the axis (kg m^2). Default: from the geometry, the mass spread
    /// over a shell R_i..R_o and two end caps of thickness `end_cap_thickness_m`.
    pub polar_moment_kg_m2: Option<f64>,
    /// End-cap thickness (m) for the default polar moment. Default R_o - R_i.
    pub end_cap_thickness_m: Option<f64>,
}

impl Default for ContainerConfig {
    fn default() -> Self {
        ContainerConfig {
            outer_radius_m: 0.040,
            inner_radius_m: 0.0389,
            length_m: 0.200,
            mass_kg: 0.100,
            polar_moment_kg_m2: None,
            end_cap_thickness_m: None,
        }
    }
}

impl ContainerConfig {
    /// Polar moment of inertia I_c (kg m^2), given or from the geometry.
    pub fn polar_moment(&self) -> f64 {
        if let Some(i) = self.polar_moment_kg_m2 {
            return i;
        }
        let (ro, ri, l) = (self.outer_radius_m, self.inner_radius_m, self.length_m);
        let t = self.end_cap_thickness_m.unwrap_or(ro - ri);
        let v_shell = std::f64::consts::PI * (ro * ro - ri * ri) * l;
        let v_caps = 2.0 * std::f64::consts::PI * ro * ro * t;
        let v = v_shell + v_caps;
        if v <= 0.0 {
            return 0.5 * self.mass_kg * ro * ro;
        }
        let m_shell = self.mass_kg * v_shell / v;
        let m_caps = self.mass_kg - m_shell;
        0.5 * m_shell * (ro * ro + ri * ri) + 0.5 * m_caps * ro * ro
    }

    /// Effective rolling mass m_eff = m_c + I_c / R_o^2 (kg).
    pub fn effective_mass(&self) -> f64 {
        self.mass_kg + self.polar_moment() / (self.outer_radius_m * self.outer_radius_m)
    }
}

/// The track under the container.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrackConfig {
    /// Concave circular arc of radius R_t, lowest point at the origin.
    Circular {
        /// Track radius R_t (m). Default 0.7.
        radius_m: f64,
        /// Rolling loss c_roll of container on track (N s/m). Default 0.
        #[serde(default)]
        rolling_loss_n_s_m: f64,
    },
    /// Straight incline descending in +x, a concave blend arc, then a flat floor at y = 0.
    Incline {
        /// Incline angle from the horizontal (degrees).
        angle_deg: f64,
        /// Height of the starting contact point above the floor (m).
        height_m: f64,
        /// Radius of the concave blend between incline and floor (m); must exceed R_o.
        #[serde(default = "default_blend")]
        blend_radius_m: f64,
        /// Rolling loss c_roll of container on track (N s/m). Default 0.
        #[serde(default)]
        rolling_loss_n_s_m: f64,
    },
}

fn default_blend() -> f64 {
    0.1
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig::Circular {
            radius_m: 0.7,
            rolling_loss_n_s_m: 0.0,
        }
    }
}

/// How the container moves.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionConfig {
    /// Rolls without slip on the track, two-way coupled with the charge (the absorber).
    #[default]
    Rolling,
    /// Centre held at the track's starting point; spin ramped linearly from 0 to `spin_rad_s`
    /// over `ramp_s` (drum studies).
    Spin {
        /// Final spin about +z (rad/s).
        spin_rad_s: f64,
        /// Ramp duration (s); 0 for a step.
        #[serde(default)]
        ramp_s: f64,
    },
}

/// The sand charge. Give at most one of `fill_level`, `charge_mass_kg`, `grain_count`; with
/// none, `fill_level` = 0.01.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChargeConfig {
    /// Bulk volume of the charge over the container's inner volume (-), in [0, 1].
    pub fill_level: Option<f64>,
    /// Charge mass in the whole container (kg).
    pub charge_mass_kg: Option<f64>,
    /// Number of grains simulated.
    pub grain_count: Option<usize>,
    /// Smallest grain diameter (m). Default 1.0e-3.
    pub diameter_min_m: f64,
    /// Largest grain diameter (m); diameters are uniform between the two. Default 1.4e-3.
    pub diameter_max_m: f64,
    /// Grain (solid) density (kg/m^3). Default 2645.
    pub density_kg_m3: f64,
    /// Loose bulk density of the charge (kg/m^3), converts fill level to mass. Default 1600.
    pub bulk_density_kg_m3: f64,
    /// Simulate only a slice of this length (m), periodic along the axis, standing in for the
    /// whole length: its forces, momentum and energies are scaled by length / slice.
    pub slice_length_m: Option<f64>,
    /// Seed of diameters and placement.
    pub seed: u64,
}

impl Default for ChargeConfig {
    fn default() -> Self {
        ChargeConfig {
            fill_level: None,
            charge_mass_kg: None,
            grain_count: None,
            diameter_min_m: 1.0e-3,
            diameter_max_m: 1.4e-3,
            density_kg_m3: 2645.0,
            bulk_density_kg_m3: 1600.0,
            slice_length_m: None,
            seed: 1,
        }
    }
}

/// Contact law parameters (docs/model.md section 6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialConfig {
    /// Normal stiffness k_n (N/m). Default 600.
    pub k_n_n_m: f64,
    /// Tangential stiffness over normal, k_t / k_n (-). Default 2/7.
    pub k_t_ratio: f64,
    /// Coefficient of restitution e, grain-grain (-), in (0, 1]. Default 0.75.
    pub restitution: f64,
    /// Restitution against the walls (-). Default: `restitution`.
    pub wall_restitution: Option<f64>,
    /// Grain-grain friction coefficient mu (-). Default 0.7.
    pub friction: f64,
    /// Grain-wall friction coefficient (-). Default 0.7.
    pub wall_friction: f64,
    /// Rolling friction coefficient mu_r (-), standing in for grain shape. Default 0 (spheres).
    pub rolling_friction: f64,
}

impl Default for MaterialConfig {
    fn default() -> Self {
        MaterialConfig {
            k_n_n_m: 600.0,
            k_t_ratio: 2.0 / 7.0,
            restitution: 0.75,
            wall_restitution: None,
            friction: 0.7,
            wall_friction: 0.7,
            rolling_friction: 0.0,
        }
    }
}

/// Numerical settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// DEM time step (s); 0 picks t_c / `dt_fraction` from the lightest pair. Default 0.
    pub dt_s: f64,
    /// Contact time over time step when automatic (-). Default 20.
    pub dt_fraction: f64,
    /// Time step without grains (s). Default 1e-4.
    pub empty_dt_s: f64,
    /// Neighbour-list skin over the largest diameter (-). Default 0.2.
    pub skin_fraction: f64,
    /// Worker threads; 0 uses all cores. Results do not depend on it. Default 0.
    pub threads: usize,
    /// Longest settling of the charge at start-up (s). Default 2.
    pub settle_max_s: f64,
    /// Settled when the RMS grain speed falls below this (m/s); then every grain is stopped.
    /// Default 1e-3.
    pub settle_speed_m_s: f64,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            dt_s: 0.0,
            dt_fraction: 20.0,
            empty_dt_s: 1e-4,
            skin_fraction: 0.2,
            threads: 0,
            settle_max_s: 2.0,
            settle_speed_m_s: 1e-3,
        }
    }
}

/// Initial container state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConfig {
    /// Initial angle on a circular track, phi = s / L (rad); on an incline, ignored. Default 0.
    pub angle_rad: f64,
    /// Initial speed of the centre along the track, s_dot (m/s). Default 0.
    pub speed_m_s: f64,
}

impl AbsorberConfig {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> R {
        let c = &self.container;
        positive("container.outer_radius_m", c.outer_radius_m)?;
        positive("container.inner_radius_m", c.inner_radius_m)?;
        if c.inner_radius_m > c.outer_radius_m {
            return Err(ConfigError::new(
                "container.inner_radius_m",
                c.inner_radius_m,
                "must be in (0, container.outer_radius_m]",
            ));
        }
        positive("container.length_m", c.length_m)?;
        positive("container.mass_kg", c.mass_kg)?;
        if let Some(i) = c.polar_moment_kg_m2 {
            positive("container.polar_moment_kg_m2", i)?;
        }
        if let Some(t) = c.end_cap_thickness_m {
            non_negative("container.end_cap_thickness_m", t)?;
        }
        match &self.track {
            TrackConfig::Circular {
                radius_m,
                rolling_loss_n_s_m,
            } => {
                positive("track.radius_m", *radius_m)?;
                if *radius_m <= c.outer_radius_m {
                    return Err(ConfigError::new(
                        "track.radius_m",
                        radius_m,
                        "must exceed container.outer_radius_m",
                    ));
                }
                non_negative("track.rolling_loss_n_s_m", *rolling_loss_n_s_m)?;
            }
            TrackConfig::Incline {
                angle_deg,
                height_m,
                blend_radius_m,
                rolling_loss_n_s_m,
            } => {
                within("track.angle_deg", *angle_deg, 0.0, 89.0, "(0, 89]")?;
                if *angle_deg <= 0.0 {
                    return Err(ConfigError::new(
                        "track.angle_deg",
                        angle_deg,
                        "must be in (0, 89]",
                    ));
                }
                positive("track.height_m", *height_m)?;
                positive("track.blend_radius_m", *blend_radius_m)?;
                if *blend_radius_m <= c.outer_radius_m {
                    return Err(ConfigError::new(
                        "track.blend_radius_m",
                        blend_radius_m,
                        "must exceed container.outer_radius_m",
                    ));
                }
                let theta = angle_deg.to_radians();
                if *height_m <= blend_radius_m * (1.0 - theta.cos()) {
                    return Err(ConfigError::new(
                        "track.height_m",
                        height_m,
                        "must exceed the blend arc's height, blend_radius_m (1 - cos angle)",
                    ));
                }
                non_negative("track.rolling_loss_n_s_m", *rolling_loss_n_s_m)?;
            }
        }
        if let MotionConfig::Spin { spin_rad_s, ramp_s } = &self.motion {
            within(
                "motion.spin_rad_s",
                *spin_rad_s,
                -1e4,
                1e4,
                "[-1e4, 1e4] rad/s",
            )?;
            non_negative("motion.ramp_s", *ramp_s)?;
        }
        let q = &self.charge;
        let given = q.fill_level.is_some() as u8
            + q.charge_mass_kg.is_some() as u8
            + q.grain_count.is_some() as u8;
        if given > 1 {
            return Err(ConfigError::new(
                "charge",
                "several amounts",
                "give at most one of fill_level, charge_mass_kg, grain_count",
            ));
        }
        if let Some(f) = q.fill_level {
            within("charge.fill_level", f, 0.0, 1.0, "[0, 1]")?;
        }
        if let Some(m) = q.charge_mass_kg {
            non_negative("charge.charge_mass_kg", m)?;
        }
        positive("charge.diameter_min_m", q.diameter_min_m)?;
        positive("charge.diameter_max_m", q.diameter_max_m)?;
        if q.diameter_max_m < q.diameter_min_m {
            return Err(ConfigError::new(
                "charge.diameter_max_m",
                q.diameter_max_m,
                "must be >= charge.diameter_min_m",
            ));
        }
        if q.diameter_max_m >= c.inner_radius_m {
            return Err(ConfigError::new(
                "charge.diameter_max_m",
                q.diameter_max_m,
                "must be below container.inner_radius_m: grains larger than the gap",
            ));
        }
        if q.diameter_max_m >= c.length_m {
            return Err(ConfigError::new(
                "charge.diameter_max_m",
                q.diameter_max_m,
                "must be below container.length_m: grains larger than the gap",
            ));
        }
        within(
            "charge.density_kg_m3",
            q.density_kg_m3,
            1.0,
            1e5,
            "[1, 1e5] kg/m^3",
        )?;
        within(
            "charge.bulk_density_kg_m3",
            q.bulk_density_kg_m3,
            1.0,
            q.density_kg_m3,
            "[1, charge.density_kg_m3] kg/m^3",
        )?;
        let skin = self.solver.skin_fraction * q.diameter_max_m;
        if let Some(s) = q.slice_length_m {
            positive("charge.slice_length_m", s)?;
            let min = 3.0 * (q.diameter_max_m + skin);
            if s < min || s > c.length_m {
                return Err(ConfigError::new(
                    "charge.slice_length_m",
                    s,
                    format!(
                        "must be in [{min:.3e}, container.length_m]: at least 3 cut-off lengths"
                    ),
                ));
            }
        }
        let m = &self.material;
        within(
            "material.k_n_n_m",
            m.k_n_n_m,
            1e-6,
            1e12,
            "[1e-6, 1e12] N/m",
        )?;
        within("material.k_t_ratio", m.k_t_ratio, 0.0, 10.0, "[0, 10]")?;
        // Below e(beta = 1/sqrt 2) the law would need a smaller step: refused, not clamped.
        let e_min = crate::dem::contact::min_restitution();
        let e_range = format!("[{e_min:.4}, 1] (lower needs a stiffer dashpot than t_c / 20 steps)");
        within("material.restitution", m.restitution, e_min, 1.0, &e_range)?;
        if let Some(e) = m.wall_restitution {
            within("material.wall_restitution", e, e_min, 1.0, &e_range)?;
        }
        within("material.friction", m.friction, 0.0, 10.0, "[0, 10]")?;
        within(
            "material.wall_friction",
            m.wall_friction,
            0.0,
            10.0,
            "[0, 10]",
        )?;
        within(
            "material.rolling_friction",
            m.rolling_friction,
            0.0,
            10.0,
            "[0, 10]",
        )?;
        let s = &self.solver;
        within(
            "solver.dt_s",
            s.dt_s,
            0.0,
            1e-2,
            "[0, 0.01] s (0 = automatic)",
        )?;
        within("solver.dt_fraction", s.dt_fraction, 5.0, 1e4, "[5, 1e4]")?;
        within(
            "solver.empty_dt_s",
            s.empty_dt_s,
            1e-7,
            1e-2,
            "[1e-7, 0.01] s",
        )?;
        within(
            "solver.skin_fraction",
            s.skin_fraction,
            0.01,
            2.0,
            "[0.01, 2]",
        )?;
        if s.threads > 1024 {
            return Err(ConfigError::new(
                "solver.threads",
                s.threads,
                "must be in [0, 1024]",
            ));
        }
        non_negative("solver.settle_max_s", s.settle_max_s)?;
        positive("solver.settle_speed_m_s", s.settle_speed_m_s)?;
        within(
            "initial.angle_rad",
            self.initial.angle_rad,
            -1.5,
            1.5,
            "[-1.5, 1.5] rad",
        )?;
        within(
            "initial.speed_m_s",
            self.initial.speed_m_s,
            -100.0,
            100.0,
            "[-100, 100] m/s",
        )?;
        Ok(())
    }
}

/// Damping of a shear building.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DampingConfig {
    /// The same damping ratio in every mode.
    Modal {
        /// Damping ratio zeta (-).
        ratio: f64,
    },
    /// Rayleigh damping C = a M + b K with `ratio` in modes `modes` (1-based).
    Rayleigh {
        /// Damping ratio zeta in the two modes (-).
        ratio: f64,
        /// The two modes (1-based). Default [1, 2].
        #[serde(default = "default_modes")]
        modes: [usize; 2],
    },
}

fn default_modes() -> [usize; 2] {
    [1, 2]
}

/// A linear structure carrying the absorber.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum StructureConfig {
    /// Single degree of freedom: mass, stiffness, damping ratio.
    Sdof {
        /// Modal mass m (kg).
        mass_kg: f64,
        /// Stiffness k (N/m).
        stiffness_n_m: f64,
        /// Damping ratio zeta (-).
        damping_ratio: f64,
    },
    /// n-storey linear shear building, floors numbered 1 (first) to n (roof).
    ShearBuilding {
        /// Floor masses, first floor to roof (kg).
        masses_kg: Vec<f64>,
        /// Storey stiffnesses, first storey to top (N/m).
        stiffnesses_n_m: Vec<f64>,
        /// Damping.
        damping: DampingConfig,
        /// Floor carrying the absorber (1-based). Default: the roof.
        #[serde(default)]
        absorber_floor: Option<usize>,
    },
}

impl Default for StructureConfig {
    /// The lab prototype's cantilevered steel strip: 10.5 kg, 142 N/m, zeta 0.001 (0.585 Hz).
    fn default() -> Self {
        StructureConfig::Sdof {
            mass_kg: 10.5,
            stiffness_n_m: 142.0,
            damping_ratio: 0.001,
        }
    }
}

impl StructureConfig {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> R {
        match self {
            StructureConfig::Sdof {
                mass_kg,
                stiffness_n_m,
                damping_ratio,
            } => {
                positive("structure.mass_kg", *mass_kg)?;
                positive("structure.stiffness_n_m", *stiffness_n_m)?;
                within(
                    "structure.damping_ratio",
                    *damping_ratio,
                    0.0,
                    0.99,
                    "[0, 0.99]",
                )?;
            }
            StructureConfig::ShearBuilding {
                masses_kg,
                stiffnesses_n_m,
                damping,
                absorber_floor,
            } => {
                if masses_kg.is_empty() || masses_kg.len() > 200 {
                    return Err(ConfigError::new(
                        "structure.masses_kg",
                        masses_kg.len(),
                        "must list 1 to 200 floors",
                    ));
                }
                if stiffnesses_n_m.len() != masses_kg.len() {
                    return Err(ConfigError::new(
                        "structure.stiffnesses_n_m",
                        stiffnesses_n_m.len(),
                        "must list one stiffness per floor in masses_kg",
                    ));
                }
                for (i, m) in masses_kg.iter().enumerate() {
                    positive(&format!("structure.masses_kg[{i}]"), *m)?;
                }
                for (i, k) in stiffnesses_n_m.iter().enumerate() {
                    positive(&format!("structure.stiffnesses_n_m[{i}]"), *k)?;
                }
                match damping {
                    DampingConfig::Modal { ratio } => {
                        within("structure.damping.ratio", *ratio, 0.0, 0.99, "[0, 0.99]")?
                    }
                    DampingConfig::Rayleigh { ratio, modes } => {
                        within("structure.damping.ratio", *ratio, 0.0, 0.99, "[0, 0.99]")?;
                        let n = masses_kg.len();
                        if n >= 2
                            && (modes[0] < 1
                                || modes[1] < 1
                                || modes[0] > n
                                || modes[1] > n
                                || modes[0] == modes[1])
                        {
                            return Err(ConfigError::new(
                                "structure.damping.modes",
                                format!("{modes:?}"),
                                format!("must be two different modes in [1, {n}]"),
                            ));
                        }
                    }
                }
                if let Some(f) = absorber_floor
                    && (*f < 1 || *f > masses_kg.len())
                {
                    return Err(ConfigError::new(
                        "structure.absorber_floor",
                        f,
                        format!("must be in [1, {}]", masses_kg.len()),
                    ));
                }
            }
        }
        Ok(())
    }
}

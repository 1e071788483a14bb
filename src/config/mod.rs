//! Serde configuration of the absorber and the structures, with validation.
//!
//! Every struct denies unknown keys; every key names its SI unit in its name or doc and has a
//! default: the lab prototype of docs/model.md section 10 (container of radius 40 mm, 200 mm long,
//! 100 g, on the 0.7 m track, 1 % fill of 1.0-1.4 mm sand). The absorber's scalar settings are
//! defined once in [`settings`] (key, default, range, unit, meaning): the defaults below and the
//! range checks of `validate` read them, [`AbsorberConfig::get`] and [`AbsorberConfig::set`]
//! reach them by key. `validate` names the first field outside its allowed range.

pub mod settings;

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};
use settings::default_of;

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
    /// Where the track sits on the structure.
    pub mount: MountConfig,
}

/// Where the track sits on the structure: the structure's motion is given at the mounting
/// point O, and the track turns with the floor about O.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MountConfig {
    /// Height h_t of the track's lowest point above O (m). Default 0.
    pub track_height_m: f64,
}

impl Default for MountConfig {
    fn default() -> Self {
        MountConfig {
            track_height_m: default_of("mount.track_height_m"),
        }
    }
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
            outer_radius_m: default_of("container.outer_radius_m"),
            inner_radius_m: default_of("container.inner_radius_m"),
            length_m: default_of("container.length_m"),
            mass_kg: default_of("container.mass_kg"),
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
            radius_m: default_of("track.radius_m"),
            rolling_loss_n_s_m: default_of("track.rolling_loss_n_s_m"),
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
    /// Grain shape: 0 spheres, 1 superquadrics of the same volumes ([`ShapeRanges`]).
    pub superquadric: u64,
    /// Shape ranges of superquadric grains.
    #[serde(flatten)]
    pub shape: ShapeRanges,
}

impl ChargeConfig {
    /// The largest grain's bounding diameter (m): the largest diameter for spheres; for
    /// superquadrics the corner-to-corner size of the most elongated box that holds the
    /// volume of that sphere.
    pub fn bounding_diameter_max(&self) -> f64 {
        if self.superquadric == 0 {
            return self.diameter_max_m;
        }
        let r = &self.shape;
        // The grain's volume a^3 k(b/a, c/a, n1, n2) = pi d^3 / 6, with k the volume of the
        // shape of unit a: a is largest where k is smallest, at the smallest aspects and
        // exponents, and so is the corner distance a |(1, b/a, c/a)| (it falls as the
        // aspects grow): that corner bounds every grain.
        let unit = |b: f64, c: f64, n1: f64, n2: f64| {
            crate::dem::superquadric::Superquadric::new(crate::V3::new(1.0, b, c), n1, n2)
                .map_or(f64::NAN, |s| s.volume())
        };
        let (b, c) = (r.aspect_b_min, r.aspect_c_min.min(r.aspect_b_min));
        let v = unit(b, c, r.blockiness_n1_min, r.blockiness_n2_min);
        let a = 0.5 * self.diameter_max_m * (std::f64::consts::PI / 6.0 * 8.0 / v).cbrt();
        2.0 * a * (1.0 + b * b + c * c).sqrt()
    }
}

/// Shapes of superquadric grains, each drawn uniform in its range from the charge's seed: the
/// half-axes a >= b >= c as ratios to the longest, the exponents of
/// (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 = 1, and the size from the drawn diameter (the
/// grain has the volume of that sphere). All 1 and 2: spheres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ShapeRanges {
    /// b / a, smallest (-), in [0.2, 1]. Default 1.
    pub aspect_b_min: f64,
    /// b / a, largest (-). Default 1.
    pub aspect_b_max: f64,
    /// c / a, smallest (-), in [0.2, 1]; drawn at most b / a. Default 1.
    pub aspect_c_min: f64,
    /// c / a, largest (-). Default 1.
    pub aspect_c_max: f64,
    /// n1, smallest (-), in [2, 10]. Default 2.
    pub blockiness_n1_min: f64,
    /// n1, largest (-). Default 2.
    pub blockiness_n1_max: f64,
    /// n2, smallest (-), in [2, 10]. Default 2.
    pub blockiness_n2_min: f64,
    /// n2, largest (-). Default 2.
    pub blockiness_n2_max: f64,
}

impl Default for ShapeRanges {
    fn default() -> Self {
        ShapeRanges {
            aspect_b_min: default_of("charge.aspect_b_min"),
            aspect_b_max: default_of("charge.aspect_b_max"),
            aspect_c_min: default_of("charge.aspect_c_min"),
            aspect_c_max: default_of("charge.aspect_c_max"),
            blockiness_n1_min: default_of("charge.blockiness_n1_min"),
            blockiness_n1_max: default_of("charge.blockiness_n1_max"),
            blockiness_n2_min: default_of("charge.blockiness_n2_min"),
            blockiness_n2_max: default_of("charge.blockiness_n2_max"),
        }
    }
}

impl ShapeRanges {
    /// True when every range is the sphere's (aspects 1, exponents 2).
    pub fn is_sphere(&self) -> bool {
        *self == ShapeRanges::default()
    }

    /// The ranges as (key of the smaller bound, min, max), for the checks.
    fn ranges(&self) -> [(&'static str, f64, f64); 4] {
        [
            ("charge.aspect_b_max", self.aspect_b_min, self.aspect_b_max),
            ("charge.aspect_c_max", self.aspect_c_min, self.aspect_c_max),
            ("charge.blockiness_n1_max", self.blockiness_n1_min, self.blockiness_n1_max),
            ("charge.blockiness_n2_max", self.blockiness_n2_min, self.blockiness_n2_max),
        ]
    }
}

impl Default for ChargeConfig {
    fn default() -> Self {
        ChargeConfig {
            fill_level: None,
            charge_mass_kg: None,
            grain_count: None,
            diameter_min_m: default_of("charge.diameter_min_m"),
            diameter_max_m: default_of("charge.diameter_max_m"),
            density_kg_m3: default_of("charge.density_kg_m3"),
            bulk_density_kg_m3: default_of("charge.bulk_density_kg_m3"),
            slice_length_m: None,
            seed: default_of("charge.seed") as u64,
            superquadric: default_of("charge.superquadric") as u64,
            shape: ShapeRanges::default(),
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
    /// Rolling friction coefficient mu_r (-), standing in for grain shape. Default 0.1, the
    /// sand calibration (`gsa repose`: 32.8 degrees against 24.3 for smooth spheres, mu_r = 0).
    pub rolling_friction: f64,
    /// Viscous damping ratio eta_r of the rolling resistance (-), Ai et al.'s model C. Default
    /// 0.3, Ai et al.'s recommendation, with which mu_r was calibrated.
    pub rolling_damping: f64,
}

impl Default for MaterialConfig {
    fn default() -> Self {
        MaterialConfig {
            k_n_n_m: default_of("material.k_n_n_m"),
            k_t_ratio: default_of("material.k_t_ratio"),
            restitution: default_of("material.restitution"),
            wall_restitution: None,
            friction: default_of("material.friction"),
            wall_friction: default_of("material.wall_friction"),
            rolling_friction: default_of("material.rolling_friction"),
            rolling_damping: default_of("material.rolling_damping"),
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
            dt_s: default_of("solver.dt_s"),
            dt_fraction: default_of("solver.dt_fraction"),
            empty_dt_s: default_of("solver.empty_dt_s"),
            skin_fraction: default_of("solver.skin_fraction"),
            threads: default_of("solver.threads") as usize,
            settle_max_s: default_of("solver.settle_max_s"),
            settle_speed_m_s: default_of("solver.settle_speed_m_s"),
        }
    }
}

/// Initial container state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConfig {
    /// Initial angle on a circular track from where the container rests, phi = s / L + theta_0
    /// (rad); on an incline, ignored. Default 0.
    pub angle_rad: f64,
    /// Initial speed of the centre along the track, s_dot (m/s). Default 0.
    pub speed_m_s: f64,
    /// Tilt theta_0 of the floor at rest before the start (rad), in [-0.5, 0.5]: on a circular
    /// track the container rests at the tilted track's lowest point (phi = -theta_0) plus
    /// `angle_rad`, the charge settled under the tilted gravity. Coupled runs set it from the
    /// structure at release. Default 0.
    #[serde(default)]
    pub tilt_rad: f64,
}

/// The number at the dotted `key` of a configuration as JSON; None when the key is absent,
/// null (an optional setting left out) or not a number.
pub fn lookup(v: &serde_json::Value, key: &str) -> Option<f64> {
    at_key(v, key)?.as_f64()
}

fn at_key<'a>(v: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    key.split('.').try_fold(v, |at, seg| at.get(seg))
}

/// Sets the dotted `key` of a configuration as JSON to `value` (None: null, an optional
/// setting left out); whole numbers are written as such. Refused when the key is not there (a
/// typo, or a key of another variant: `track.radius_m` on an incline) or holds no number.
pub fn assign(v: &mut serde_json::Value, key: &str, value: Option<f64>) -> R {
    assign_as(v, key, value, settings::by_key(key).is_some_and(|s| s.integer))
}

/// As [`assign`], with `integer` saying whether the key holds a whole number (for a key that
/// is not a setting's, or is one under a prefix: a study's `absorber.charge.seed`).
pub fn assign_as(v: &mut serde_json::Value, key: &str, value: Option<f64>, integer: bool) -> R {
    let missing = || ConfigError::new(key, "set", "is not a number key of this configuration");
    let (parent, leaf) = key.rsplit_once('.').unwrap_or(("", key));
    let mut at = v;
    for seg in parent.split('.').filter(|s| !s.is_empty()) {
        at = at.get_mut(seg).ok_or_else(missing)?;
    }
    let slot = at.as_object_mut().and_then(|o| o.get_mut(leaf)).ok_or_else(missing)?;
    let whole = slot.is_u64() || integer;
    *slot = match value {
        None => serde_json::Value::Null,
        Some(x) if whole => {
            if x.fract() != 0.0 || x < 0.0 || !x.is_finite() {
                return Err(ConfigError::new(key, x, "must be a whole number >= 0"));
            }
            serde_json::Value::from(x as u64)
        }
        Some(x) if slot.is_number() || slot.is_null() => serde_json::Value::from(x),
        Some(_) => return Err(missing()),
    };
    Ok(())
}

impl AbsorberConfig {
    /// The value of the setting `key` (dotted, see [`settings`]); None when it is left out or
    /// not part of this configuration (`track.radius_m` on an incline).
    pub fn get(&self, key: &str) -> Option<f64> {
        lookup(&serde_json::to_value(self).ok()?, key)
    }

    /// Sets the setting `key` to `value` (None: leave it out). The value is not checked here:
    /// [`AbsorberConfig::validate`] does that, naming the key.
    pub fn set(&mut self, key: &str, value: Option<f64>) -> R {
        let mut v = serde_json::to_value(&*self).expect("a configuration serialises");
        assign(&mut v, key, value)?;
        *self = serde_json::from_value(v)
            .map_err(|e| ConfigError::new(key, "set", format!("cannot be set: {e}")))?;
        Ok(())
    }

    /// Checks every field; the error names the first one out of range. The ranges of single
    /// settings come from [`settings`]; the rules between fields follow.
    pub fn validate(&self) -> R {
        self.check_settings()?;
        self.check_container_and_track()?;
        self.check_motion()?;
        self.check_charge()?;
        self.check_restitution()
    }

    /// Every setting of [`settings::ALL`] within its own range.
    fn check_settings(&self) -> R {
        let json = serde_json::to_value(self).expect("a configuration serialises");
        for st in settings::ALL {
            match at_key(&json, st.key) {
                Some(v) if v.is_number() => st.check(v.as_f64().unwrap_or(f64::NAN))?,
                // JSON writes NaN and infinities as null: a setting that always has a value
                // and reads null is not finite.
                Some(v) if v.is_null() && st.default.is_some() => st.check(f64::NAN)?,
                _ => {}
            }
        }
        // The optional settings read null when left out and when NaN: checked from the fields.
        let (c, q, m) = (&self.container, &self.charge, &self.material);
        for (key, value) in [
            ("container.polar_moment_kg_m2", c.polar_moment_kg_m2),
            ("container.end_cap_thickness_m", c.end_cap_thickness_m),
            ("charge.fill_level", q.fill_level),
            ("charge.charge_mass_kg", q.charge_mass_kg),
            ("charge.slice_length_m", q.slice_length_m),
            ("material.wall_restitution", m.wall_restitution),
        ] {
            if let Some(x) = value {
                settings::by_key(key).expect("a setting").check(x)?;
            }
        }
        Ok(())
    }

    /// The container fits its track; an incline's geometry closes.
    fn check_container_and_track(&self) -> R {
        let c = &self.container;
        if c.inner_radius_m > c.outer_radius_m {
            return Err(ConfigError::new(
                "container.inner_radius_m",
                c.inner_radius_m,
                "must be in (0, container.outer_radius_m]",
            ));
        }
        match &self.track {
            TrackConfig::Circular { radius_m, .. } => {
                if *radius_m <= c.outer_radius_m {
                    return Err(ConfigError::new(
                        "track.radius_m",
                        radius_m,
                        "must exceed container.outer_radius_m",
                    ));
                }
            }
            TrackConfig::Incline {
                angle_deg,
                height_m,
                blend_radius_m,
                ..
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
            }
        }
        Ok(())
    }

    /// A prescribed spin within its range.
    fn check_motion(&self) -> R {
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
        Ok(())
    }

    /// One amount of charge; grains that fit the gap and the slice.
    fn check_charge(&self) -> R {
        let c = &self.container;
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
        if q.bulk_density_kg_m3 > q.density_kg_m3 {
            return Err(ConfigError::new(
                "charge.bulk_density_kg_m3",
                q.bulk_density_kg_m3,
                "must be at most charge.density_kg_m3: a bulk is lighter than its grains",
            ));
        }
        for (key, lo, hi) in q.shape.ranges() {
            if hi < lo {
                return Err(ConfigError::new(key, hi, format!("must be >= {}", key.replace("_max", "_min"))));
            }
        }
        if q.superquadric == 0 && !q.shape.is_sphere() {
            return Err(ConfigError::new(
                "charge.superquadric",
                0,
                "must be 1 for the aspect and blockiness ranges to shape the grains (0: spheres, ranges left at 1 and 2)",
            ));
        }
        // The bounding diameter: a superquadric's reaches its box's corner.
        let d_bound = q.bounding_diameter_max();
        if q.superquadric == 1 && d_bound >= c.inner_radius_m.min(c.length_m) {
            return Err(ConfigError::new(
                "charge.diameter_max_m",
                q.diameter_max_m,
                format!("gives superquadric grains {d_bound:.3e} m across their corners: must be below container.inner_radius_m and container.length_m"),
            ));
        }
        let skin = self.solver.skin_fraction * d_bound;
        if let Some(s) = q.slice_length_m {
            // Two cut-offs: a pair is then within reach through one periodic image at most,
            // the nearest, which every stage takes (the cell grid meets a cell once).
            let min = 2.0 * (d_bound + skin);
            if s < min || s > c.length_m {
                return Err(ConfigError::new(
                    "charge.slice_length_m",
                    s,
                    format!(
                        "must be in [{min:.3e}, container.length_m]: at least 2 cut-off lengths"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Restitutions at or above the contact law's floor.
    fn check_restitution(&self) -> R {
        let m = &self.material;
        // The restitution's floor is the law's own (settings::RESTITUTION keeps the same
        // number for the tables): refused, never clamped.
        let e_min = crate::dem::contact::min_restitution();
        let e_range = format!("must be in [{e_min:.4}, 1] (lower needs a stiffer dashpot than t_c / 20 steps)");
        for (key, e) in [
            ("material.restitution", Some(m.restitution)),
            ("material.wall_restitution", m.wall_restitution),
        ] {
            if let Some(e) = e
                && e < e_min
            {
                return Err(ConfigError::new(key, e, e_range.clone()));
            }
        }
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
    /// A vertical cantilever clamped at its foot: Euler-Bernoulli beam elements (cubic
    /// Hermite, consistent mass) of a uniform rectangular strip, a tip mass with its rotary
    /// inertia; the absorber sits at the tip, which sways and tilts.
    Cantilever(CantileverConfig),
    /// A general linear structure from its matrices M, K (and C, or a damping rule), with a
    /// chosen pair of degrees of freedom carrying the absorber: one that sways (x, m) and,
    /// optionally, one that tilts (theta about +z, rad).
    Matrices(MatricesConfig),
}

/// A vertical cantilevered strip (docs/model.md section 8). SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CantileverConfig {
    /// Free length L_s from the clamp to the tip (m). Default 0.780.
    pub length_m: f64,
    /// Width b of the strip (m). Default 0.050.
    pub width_m: f64,
    /// Thickness t in the sway direction (m). Default 0.003.
    pub thickness_m: f64,
    /// Young's modulus E (Pa). Default 2.0e11 (mild steel).
    pub youngs_modulus_pa: f64,
    /// Density of the strip (kg/m^3). Default 7850.
    pub density_kg_m3: f64,
    /// Number of beam elements. Default 8.
    pub elements: usize,
    /// Mass at the tip: the platform, the track, and whatever else is not the absorber (kg).
    /// Default 4.570 (the lab strip at 0.585 Hz with the empty 0.1 kg absorber on it, the weight
    /// softening the strip; in bending alone it would take 10.138 kg, past buckling).
    pub tip_mass_kg: f64,
    /// Rotary inertia of the tip mass about the tip, z axis (kg m^2). Default 0.02 (a 10 kg
    /// platform about 0.15 m across; the thesis does not give it). It must be well above the
    /// absorber's own rotary inertia about the tip: the exchange is explicit, one step apart,
    /// and a lighter tip rotation would be driven unstable by the absorber's inertia (unless
    /// `decay.added_inertia` / `run.added_inertia` turns on the added-inertia partition).
    pub tip_rotary_inertia_kg_m2: f64,
    /// Damping. Default: modal, 0.001 in every mode.
    pub damping: DampingConfig,
    /// Whether the tip's rotation is exchanged with the absorber (its tilt in, its moment
    /// out). false: the absorber sees a level floor (the shear-building idealisation).
    /// Default true.
    pub tilt: bool,
    /// Whether the tip's drop as the strip bends (it keeps its length: y = -1/2 integral of
    /// w'^2 dy, about 0.6 x^2 / L, 3.3 mm at 65 mm) is handed to the absorber as its vertical
    /// acceleration a_y. false: the tip moves only sideways. Default true.
    pub rise: bool,
    /// Gravity along the upright strip (m/s^2): the weight above each section compresses it
    /// and softens its bending (P-delta, geometric stiffness); 0 leaves bending alone. Near the
    /// lab strip's buckling load (pi^2 E I / (4 L^2) = 91 N) this halves its stiffness.
    /// Default 9.80665.
    pub gravity_m_s2: f64,
    /// Mass riding on the tip that is neither `tip_mass_kg` nor in the beam's inertia: the
    /// absorber, whose inertia comes back through its force and moment but whose weight loads
    /// the strip (kg). Default: none given, which the coupled jobs (`decay`, `run`, `study`,
    /// `demo`) fill with the absorber's mass (container plus the charge asked for); elsewhere
    /// (the Cantilever FMU, a bare run) none.
    pub carried_mass_kg: Option<f64>,
}

impl Default for CantileverConfig {
    fn default() -> Self {
        CantileverConfig {
            length_m: 0.78,
            width_m: 0.05,
            thickness_m: 0.003,
            youngs_modulus_pa: 2.0e11,
            density_kg_m3: 7850.0,
            elements: 8,
            tip_mass_kg: 4.570,
            tip_rotary_inertia_kg_m2: 0.02,
            damping: DampingConfig::Modal { ratio: 0.001 },
            tilt: true,
            rise: true,
            gravity_m_s2: crate::G,
            carried_mass_kg: None,
        }
    }
}

/// A general linear structure M x'' + C x' + K x = -M r a_g + loads. SI units: rows of
/// degrees of freedom in metres or radians, masses in kg (kg m^2 for rotations).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatricesConfig {
    /// Mass matrix, rows (symmetric, positive definite).
    pub mass: Vec<Vec<f64>>,
    /// Stiffness matrix, rows (symmetric, positive definite once supported).
    pub stiffness: Vec<Vec<f64>>,
    /// Damping matrix, rows; absent: `damping_rule`.
    #[serde(default)]
    pub damping: Option<Vec<Vec<f64>>>,
    /// Damping rule when no matrix is given. Default: modal, 0.02.
    #[serde(default = "default_damping_rule")]
    pub damping_rule: DampingConfig,
    /// Ground influence vector r: 1 for a degree of freedom that moves with horizontal ground
    /// motion, 0 for one that does not (rotations). Default: all 1.
    #[serde(default)]
    pub ground_influence: Option<Vec<f64>>,
    /// Degree of freedom (1-based) that carries the absorber's horizontal force.
    pub sway_dof: usize,
    /// Degree of freedom (1-based) of the absorber floor's rotation about +z, if it tilts.
    #[serde(default)]
    pub tilt_dof: Option<usize>,
}

fn default_damping_rule() -> DampingConfig {
    DampingConfig::Modal { ratio: 0.02 }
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
    /// The configured damping ratio (the same in every mode for modal damping, in the two
    /// chosen modes for Rayleigh); None for a given damping matrix.
    pub fn damping_ratio(&self) -> Option<f64> {
        let rule = |d: &DampingConfig| match d {
            DampingConfig::Modal { ratio } | DampingConfig::Rayleigh { ratio, .. } => *ratio,
        };
        match self {
            StructureConfig::Sdof { damping_ratio, .. } => Some(*damping_ratio),
            StructureConfig::ShearBuilding { damping, .. } => Some(rule(damping)),
            StructureConfig::Cantilever(b) => Some(rule(&b.damping)),
            StructureConfig::Matrices(m) => m.damping.is_none().then(|| rule(&m.damping_rule)),
        }
    }

    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> R {
        match self {
            StructureConfig::Sdof {
                mass_kg,
                stiffness_n_m,
                damping_ratio,
            } => check_sdof(*mass_kg, *stiffness_n_m, *damping_ratio),
            StructureConfig::ShearBuilding {
                masses_kg,
                stiffnesses_n_m,
                damping,
                absorber_floor,
            } => check_shear_building(masses_kg, stiffnesses_n_m, damping, *absorber_floor),
            StructureConfig::Cantilever(b) => b.validate(),
            StructureConfig::Matrices(m) => m.validate(),
        }
    }
}

fn check_sdof(mass_kg: f64, stiffness_n_m: f64, damping_ratio: f64) -> R {
    positive("structure.mass_kg", mass_kg)?;
    positive("structure.stiffness_n_m", stiffness_n_m)?;
    within(
        "structure.damping_ratio",
        damping_ratio,
        0.0,
        0.99,
        "[0, 0.99]",
    )?;
    Ok(())
}

fn check_shear_building(
    masses_kg: &[f64],
    stiffnesses_n_m: &[f64],
    damping: &DampingConfig,
    absorber_floor: Option<usize>,
) -> R {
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
    if let Some(f) = &absorber_floor
        && (*f < 1 || *f > masses_kg.len())
    {
        return Err(ConfigError::new(
            "structure.absorber_floor",
            f,
            format!("must be in [1, {}]", masses_kg.len()),
        ));
    }
    Ok(())
}

impl CantileverConfig {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> R {
        let b = self;
        let lim = |f: &str, x: f64, lo: f64, hi: f64, unit: &str| {
            finite(f, x)?;
            if x > lo && x <= hi {
                Ok(())
            } else {
                Err(ConfigError::new(f, x, format!("must be in ({lo:e}, {hi:e}] {unit}")))
            }
        };
        lim("structure.length_m", b.length_m, 0.0, 1e3, "m")?;
        lim("structure.width_m", b.width_m, 0.0, 100.0, "m")?;
        lim("structure.thickness_m", b.thickness_m, 0.0, 100.0, "m")?;
        lim("structure.youngs_modulus_pa", b.youngs_modulus_pa, 0.0, 1e13, "Pa")?;
        lim("structure.density_kg_m3", b.density_kg_m3, 0.0, 1e5, "kg/m^3")?;
        if b.elements < 1 || b.elements > 200 {
            return Err(ConfigError::new(
                "structure.elements",
                b.elements,
                "must be a whole number in [1, 200]",
            ));
        }
        within("structure.tip_mass_kg", b.tip_mass_kg, 0.0, 1e9, "[0, 1e9] kg")?;
        within(
            "structure.tip_rotary_inertia_kg_m2",
            b.tip_rotary_inertia_kg_m2,
            0.0,
            1e9,
            "[0, 1e9] kg m^2",
        )?;
        within("structure.gravity_m_s2", b.gravity_m_s2, 0.0, 100.0, "[0, 100] m/s^2")?;
        if let Some(m) = b.carried_mass_kg {
            within("structure.carried_mass_kg", m, 0.0, 1e9, "[0, 1e9] kg")?;
        }
        check_damping(&b.damping, 2 * b.elements)?;
        Ok(())
    }
}

impl MatricesConfig {
    /// Checks every field; the error names the first one out of range.
    pub fn validate(&self) -> R {
        let m = self;
        let n = m.mass.len();
        if n == 0 || n > 400 {
            return Err(ConfigError::new("structure.mass", n, "must have 1 to 400 rows"));
        }
        let square = |f: &str, a: &Vec<Vec<f64>>| -> R {
            if a.len() != n || a.iter().any(|r| r.len() != n) {
                return Err(ConfigError::new(f, a.len(), format!("must be {n} x {n}")));
            }
            for (i, r) in a.iter().enumerate() {
                for (j, x) in r.iter().enumerate() {
                    finite(&format!("{f}[{i}][{j}]"), *x)?;
                    let t = a[j][i];
                    if (x - t).abs() > 1e-9 * (x.abs() + t.abs()) {
                        return Err(ConfigError::new(
                            format!("{f}[{i}][{j}]"),
                            x,
                            format!("must equal {f}[{j}][{i}] = {t} (symmetric)"),
                        ));
                    }
                }
            }
            Ok(())
        };
        square("structure.mass", &m.mass)?;
        square("structure.stiffness", &m.stiffness)?;
        if let Some(c) = &m.damping {
            square("structure.damping", c)?;
        } else {
            check_damping(&m.damping_rule, n)?;
        }
        if let Some(r) = &m.ground_influence {
            if r.len() != n {
                return Err(ConfigError::new(
                    "structure.ground_influence",
                    r.len(),
                    format!("must list {n} entries"),
                ));
            }
            for (i, x) in r.iter().enumerate() {
                finite(&format!("structure.ground_influence[{i}]"), *x)?;
            }
        }
        for (f, d) in [("structure.sway_dof", Some(m.sway_dof)), ("structure.tilt_dof", m.tilt_dof)] {
            if let Some(d) = d
                && (d < 1 || d > n)
            {
                return Err(ConfigError::new(f, d, format!("must be in [1, {n}]")));
            }
        }
        if m.tilt_dof == Some(m.sway_dof) {
            return Err(ConfigError::new(
                "structure.tilt_dof",
                m.sway_dof,
                "must differ from structure.sway_dof",
            ));
        }
        Ok(())
    }
}

/// Checks a damping rule for a structure of `n` modes.
fn check_damping(d: &DampingConfig, n: usize) -> R {
    match d {
        DampingConfig::Modal { ratio } => {
            within("structure.damping.ratio", *ratio, 0.0, 0.99, "[0, 0.99]")
        }
        DampingConfig::Rayleigh { ratio, modes } => {
            within("structure.damping.ratio", *ratio, 0.0, 0.99, "[0, 0.99]")?;
            if modes[0] < 1 || modes[1] < 1 || modes[0] > n || modes[1] > n || modes[0] == modes[1] {
                return Err(ConfigError::new(
                    "structure.damping.modes",
                    format!("{modes:?}"),
                    "must be two different modes, numbered from 1",
                ));
            }
            Ok(())
        }
    }
}

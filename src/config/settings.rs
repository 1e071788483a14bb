//! Every scalar setting of the absorber, defined once: its dotted configuration key, default,
//! allowed range, SI unit and meaning. The configuration's defaults and its range checks come
//! from here, and so do the co-simulation parameters (the variable table names the settings it
//! exposes and takes start, range, unit and text from them), the bridge's parameters, the
//! study keys and the names in error messages. A new setting is a [`Setting`] here, its field
//! in the configuration struct and, to expose it to FMI and the bridge, one line in the
//! variable table.
//!
//! Ranges are inclusive. A setting whose default is `None` is optional: absent unless given,
//! and [`Setting::absent`] says what absent means (0 stands for it where a number must be
//! given, as in an FMU). Cross-field rules (inner radius below outer, grains smaller than the
//! gap, ...) are checked by [`super::AbsorberConfig::validate`] after these.

/// One scalar setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setting {
    /// Dotted key in the absorber configuration, e.g. `material.friction`.
    pub key: &'static str,
    /// Default value; None: absent unless given.
    pub default: Option<f64>,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// A whole number.
    pub integer: bool,
    /// SI unit, as the variable table writes it ("m", "kg/m3", "N.s/m", "1" for none).
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// What leaving it out means (empty for settings that always have a value).
    pub absent: &'static str,
}

const fn real(
    key: &'static str,
    default: f64,
    min: f64,
    max: f64,
    unit: &'static str,
    description: &'static str,
) -> Setting {
    Setting {
        key,
        default: Some(default),
        min,
        max,
        integer: false,
        unit,
        description,
        absent: "",
    }
}

const fn optional(
    key: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    description: &'static str,
    absent: &'static str,
) -> Setting {
    Setting {
        key,
        default: None,
        min,
        max,
        integer: false,
        unit,
        description,
        absent,
    }
}

const fn whole(key: &'static str, default: f64, max: f64, description: &'static str) -> Setting {
    Setting {
        key,
        default: Some(default),
        min: 0.0,
        max,
        integer: true,
        unit: "1",
        description,
        absent: "",
    }
}

macro_rules! settings {
    ($($name:ident = $s:expr;)*) => {
        $(#[allow(missing_docs)] pub const $name: Setting = $s;)*
        /// Every setting, in the order the configuration lists them.
        pub const ALL: &[Setting] = &[$($name),*];
    };
}

settings! {
    TRACK_RADIUS = real("track.radius_m", 0.7, 0.001, 1000.0, "m",
        "Radius R_t of the concave circular track; tunes the pendulum");
    TRACK_ROLLING_LOSS = real("track.rolling_loss_n_s_m", 0.0, 0.0, 1e6, "N.s/m",
        "Viscous rolling loss c_roll of container on track");
    OUTER_RADIUS = real("container.outer_radius_m", 0.040, 1e-4, 100.0, "m",
        "Outer (rolling) radius R_o of the container");
    INNER_RADIUS = real("container.inner_radius_m", 0.0389, 1e-4, 100.0, "m",
        "Inner radius R_i of the grain space, at most the outer radius");
    LENGTH = real("container.length_m", 0.200, 1e-4, 100.0, "m",
        "Inner length of the container between its end walls");
    CONTAINER_MASS = real("container.mass_kg", 0.100, 1e-6, 1e9, "kg",
        "Container mass m_c, shell and end caps");
    POLAR_MOMENT = optional("container.polar_moment_kg_m2", 1e-15, 1e9, "kg.m2",
        "Container polar moment I_c about its axis",
        "derived from the geometry (shell and end caps)");
    END_CAP_THICKNESS = optional("container.end_cap_thickness_m", 0.0, 100.0, "m",
        "Thickness of the end caps, for the derived polar moment",
        "the shell's thickness, outer minus inner radius");
    FILL_LEVEL = optional("charge.fill_level", 0.0, 1.0, "1",
        "Bulk volume of the charge over the container's inner volume",
        "0.01, unless the charge mass or the grain count is given");
    CHARGE_MASS = optional("charge.charge_mass_kg", 0.0, 1e9, "kg",
        "Charge mass in the whole container (the lab's 1 % was a weighed 7 g)",
        "taken from the fill level");
    GRAIN_COUNT = Setting { integer: true, ..optional("charge.grain_count", 0.0, 1e8, "1",
        "Number of grains simulated", "taken from the fill level or the charge mass") };
    DIAMETER_MIN = real("charge.diameter_min_m", 1.0e-3, 1e-6, 1.0, "m",
        "Smallest grain diameter; diameters are uniform between min and max");
    DIAMETER_MAX = real("charge.diameter_max_m", 1.4e-3, 1e-6, 1.0, "m",
        "Largest grain diameter");
    GRAIN_DENSITY = real("charge.density_kg_m3", 2645.0, 1.0, 1e5, "kg/m3",
        "Solid density of the grains");
    BULK_DENSITY = real("charge.bulk_density_kg_m3", 1600.0, 1.0, 1e5, "kg/m3",
        "Loose bulk density of the charge, converts fill level to mass, at most the grain density");
    SLICE_LENGTH = optional("charge.slice_length_m", 1e-6, 100.0, "m",
        "Simulate a periodic axial slice of this length standing in for the whole length (at least two cut-offs)",
        "the whole length is simulated");
    SEED = whole("charge.seed", 1.0, 2147483647.0, "Seed of grain diameters and placement");
    SUPERQUADRIC = whole("charge.superquadric", 0.0, 1.0,
        "Grain shape: 0 spheres of the drawn diameters; 1 superquadrics of the same volumes, with the aspect and blockiness ranges below");
    ASPECT_B_MIN = real("charge.aspect_b_min", 1.0, 0.2, 1.0, "1",
        "Smallest middle over longest half-axis, b / a, of a superquadric grain; drawn uniform between min and max");
    ASPECT_B_MAX = real("charge.aspect_b_max", 1.0, 0.2, 1.0, "1",
        "Largest middle over longest half-axis, b / a");
    ASPECT_C_MIN = real("charge.aspect_c_min", 1.0, 0.2, 1.0, "1",
        "Smallest shortest over longest half-axis, c / a, at most b / a (drawn below it)");
    ASPECT_C_MAX = real("charge.aspect_c_max", 1.0, 0.2, 1.0, "1",
        "Largest shortest over longest half-axis, c / a");
    BLOCKINESS_N1_MIN = real("charge.blockiness_n1_min", 2.0, 2.0, 10.0, "1",
        "Smallest blockiness exponent n1 (along the shortest axis) of a superquadric grain: 2 round, 10 nearly a box; uniform between min and max");
    BLOCKINESS_N1_MAX = real("charge.blockiness_n1_max", 2.0, 2.0, 10.0, "1",
        "Largest blockiness exponent n1");
    BLOCKINESS_N2_MIN = real("charge.blockiness_n2_min", 2.0, 2.0, 10.0, "1",
        "Smallest blockiness exponent n2 (in the plane of the two longer axes)");
    BLOCKINESS_N2_MAX = real("charge.blockiness_n2_max", 2.0, 2.0, 10.0, "1",
        "Largest blockiness exponent n2");
    K_N = real("material.k_n_n_m", 600.0, 1e-6, 1e12, "N/m",
        "Normal contact stiffness k_n of the linear spring-dashpot law");
    K_T_RATIO = real("material.k_t_ratio", 2.0 / 7.0, 0.0, 10.0, "1",
        "Tangential over normal stiffness, k_t / k_n");
    RESTITUTION = real("material.restitution", 0.75, 0.2079, 1.0, "1",
        "Coefficient of restitution e, grain-grain; from 0.2079 (the clamped law's limit at damping ratio 1/sqrt 2) to 1");
    WALL_RESTITUTION = optional("material.wall_restitution", 0.2079, 1.0, "1",
        "Coefficient of restitution against the walls, 0.2079 to 1", "the grain-grain restitution");
    FRICTION = real("material.friction", 0.7, 0.0, 10.0, "1",
        "Grain-grain Coulomb friction coefficient mu");
    WALL_FRICTION = real("material.wall_friction", 0.7, 0.0, 10.0, "1",
        "Grain-wall Coulomb friction coefficient");
    ROLLING_FRICTION = real("material.rolling_friction", 0.1, 0.0, 10.0, "1",
        "Rolling friction coefficient mu_r, standing in for grain shape; 0.1 calibrated with gsa repose to a dynamic angle of repose of 33 degrees (dry sand: 30-35), 0 for smooth spheres");
    ROLLING_DAMPING = real("material.rolling_damping", 0.3, 0.0, 1.0, "1",
        "Viscous damping ratio eta_r of the rolling resistance (Ai et al. 2011, model C): dashpot 2 eta_r sqrt(I_r k_r), idle at the cap");
    DT = real("solver.dt_s", 0.0, 0.0, 1e-2, "s",
        "DEM time step; 0 picks t_c / dt_fraction from the lightest pair");
    DT_FRACTION = real("solver.dt_fraction", 20.0, 5.0, 1e4, "1",
        "Contact time over time step when the step is automatic");
    EMPTY_DT = real("solver.empty_dt_s", 1e-4, 1e-7, 1e-2, "s", "Time step without grains");
    SKIN_FRACTION = real("solver.skin_fraction", 0.2, 0.01, 2.0, "1",
        "Neighbour-list skin over the largest grain diameter");
    THREADS = whole("solver.threads", 0.0, 1024.0,
        "Worker threads; 0 uses all cores. Results do not depend on it");
    SETTLE_MAX = real("solver.settle_max_s", 2.0, 0.0, 1000.0, "s",
        "Longest settling of the charge at start-up");
    SETTLE_SPEED = real("solver.settle_speed_m_s", 1e-3, 1e-9, 1.0, "m/s",
        "Settling ends when the RMS grain speed falls below this; then every grain is stopped");
    INITIAL_ANGLE = real("initial.angle_rad", 0.0, -1.5, 1.5, "rad",
        "Initial container angle on a circular track, phi = s / L; the charge settles there, held");
    INITIAL_SPEED = real("initial.speed_m_s", 0.0, -100.0, 100.0, "m/s",
        "Initial speed of the container centre along the track");
    INITIAL_TILT = real("initial.tilt_rad", 0.0, -0.5, 0.5, "rad",
        "Tilt theta_0 of the floor the absorber rests on before the start: the container rests at the tilted track's lowest point, initial.angle_rad from it, and the charge settles under the tilted gravity; coupled runs take it from the structure at release, an FMU from its theta input when that is not 0");
    TRACK_HEIGHT = real("mount.track_height_m", 0.0, -10.0, 10.0, "m",
        "Height h_t of the track's lowest point above the mounting point O, about which the floor tilts");
}

/// The setting with this key.
pub fn by_key(key: &str) -> Option<&'static Setting> {
    ALL.iter().find(|s| s.key == key)
}

/// The default of the setting `key` (a programming error if there is none: the configuration
/// structs call this with their own keys, and a test builds every default).
pub fn default_of(key: &str) -> f64 {
    by_key(key)
        .and_then(|s| s.default)
        .unwrap_or_else(|| panic!("no setting {key} with a default"))
}

impl Setting {
    /// The allowed range in words, with the unit.
    pub fn range_text(&self) -> String {
        let unit = if self.unit == "1" {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let kind = if self.integer {
            "a whole number in"
        } else {
            "in"
        };
        let num = |x: f64| {
            if x != 0.0 && !(1e-3..1e5).contains(&x.abs()) {
                format!("{x:e}")
            } else {
                format!("{x}")
            }
        };
        format!(
            "must be {kind} [{}, {}]{unit}",
            num(self.min),
            num(self.max)
        )
    }

    /// Checks a value against the range; the error names the key and the range.
    pub fn check(&self, x: f64) -> Result<(), crate::error::ConfigError> {
        if !x.is_finite() {
            let text = self
                .range_text()
                .replacen("must be", "must be a finite number,", 1);
            return Err(crate::error::ConfigError::new(self.key, x, text));
        }
        if x >= self.min && x <= self.max && (!self.integer || x.fract() == 0.0) {
            Ok(())
        } else {
            Err(crate::error::ConfigError::new(
                self.key,
                x,
                self.range_text(),
            ))
        }
    }
}

//! Variable table of GranularAbsorber: the rolling container with its DEM charge on a circular
//! track. Inputs: the structure's absolute acceleration at the track; outputs: the absorber's
//! force on the structure and diagnostics. Defaults: the lab prototype of docs/model.md section 10
//! on the 0.7 m track at 1 % fill. SI units.

use super::{ModelInfo, Variable, calculated, input, output, param, setting};
use crate::config::settings;

/// Value references (Real unless noted). Stable: append, never renumber.
pub mod vr {
    #![allow(missing_docs)]
    pub const A_X: u32 = 1;
    pub const A_Y: u32 = 2;
    pub const THETA: u32 = 3;
    pub const THETA_DOT: u32 = 4;
    pub const THETA_DDOT: u32 = 5;
    pub const F_X: u32 = 10;
    pub const F_Y: u32 = 11;
    pub const PHI: u32 = 12;
    pub const PHI_DOT: u32 = 13;
    pub const SPIN: u32 = 14;
    pub const CHARGE_KINETIC: u32 = 15;
    pub const DISSIPATED: u32 = 16;
    pub const DISSIPATION_POWER: u32 = 17;
    pub const WALL_FRACTION: u32 = 18;
    pub const F_X_INST: u32 = 19;
    pub const F_Y_INST: u32 = 20;
    pub const MOMENTUM_X: u32 = 21;
    pub const MOMENTUM_Y: u32 = 22;
    pub const M_Z: u32 = 23;
    pub const ANGULAR_MOMENTUM: u32 = 24;
    pub const CHARGE_MASS: u32 = 30;
    pub const GRAIN_COUNT: u32 = 31;
    pub const TOTAL_MASS: u32 = 32;
    pub const CONTAINER_FREQUENCY: u32 = 33;
    pub const DEM_DT_USED: u32 = 34;
    pub const TRACK_RADIUS: u32 = 100;
    pub const TRACK_ROLLING_LOSS: u32 = 101;
    pub const OUTER_RADIUS: u32 = 102;
    pub const INNER_RADIUS: u32 = 103;
    pub const LENGTH: u32 = 104;
    pub const CONTAINER_MASS: u32 = 105;
    pub const POLAR_MOMENT: u32 = 106;
    pub const FILL_LEVEL: u32 = 107;
    pub const CHARGE_MASS_SET: u32 = 108;
    pub const DIAMETER_MIN: u32 = 109;
    pub const DIAMETER_MAX: u32 = 110;
    pub const GRAIN_DENSITY: u32 = 111;
    pub const BULK_DENSITY: u32 = 112;
    pub const K_N: u32 = 113;
    pub const RESTITUTION: u32 = 114;
    pub const FRICTION: u32 = 115;
    pub const WALL_FRICTION: u32 = 116;
    pub const ROLLING_FRICTION: u32 = 117;
    pub const DEM_DT: u32 = 118;
    pub const SLICE_LENGTH: u32 = 119;
    pub const INITIAL_ANGLE: u32 = 120;
    pub const WALL_RESTITUTION: u32 = 121;
    pub const SETTLE_MAX: u32 = 122;
    pub const SETTLE_SPEED: u32 = 123;
    pub const TRACK_HEIGHT: u32 = 124;
    pub const ROLLING_DAMPING: u32 = 125;
    pub const INITIAL_TILT: u32 = 126;
    pub const SNAPSHOTS: u32 = 127;
    pub const ASPECT_B_MIN: u32 = 128;
    pub const ASPECT_B_MAX: u32 = 129;
    pub const ASPECT_C_MIN: u32 = 130;
    pub const ASPECT_C_MAX: u32 = 131;
    pub const BLOCKINESS_N1_MIN: u32 = 132;
    pub const BLOCKINESS_N1_MAX: u32 = 133;
    pub const BLOCKINESS_N2_MIN: u32 = 134;
    pub const BLOCKINESS_N2_MAX: u32 = 135;
    /// Integer.
    pub const SEED: u32 = 0;
    /// Integer.
    pub const THREADS: u32 = 1;
    /// Integer.
    pub const SUPERQUADRIC: u32 = 2;
}

const fn with_display(mut v: Variable, d: &'static str) -> Variable {
    v.display_unit = Some(d);
    v
}

const fn no_display(mut v: Variable) -> Variable {
    v.display_unit = None;
    v
}


/// The table, in modelDescription order.
pub const VARIABLES: &[Variable] = &[
    input(
        "a_x",
        vr::A_X,
        1000.0,
        "m/s2",
        "g",
        "Absolute horizontal acceleration of the structure at the track, along the sway (m/s2)",
    ),
    input(
        "a_y",
        vr::A_Y,
        1000.0,
        "m/s2",
        "g",
        "Absolute vertical acceleration of the structure at the track, up positive, gravity excluded (m/s2)",
    ),
    input(
        "theta",
        vr::THETA,
        0.5,
        "rad",
        "deg",
        "Tilt of the structure's top at the mounting point about the cylinder axis, counter-clockwise seen from +z; 0 for a floor that stays level (rad)",
    ),
    no_display(input(
        "theta_dot",
        vr::THETA_DOT,
        100.0,
        "rad/s",
        "",
        "Rate of the tilt, d theta / dt (rad/s)",
    )),
    no_display(input(
        "theta_ddot",
        vr::THETA_DDOT,
        1e4,
        "rad/s2",
        "",
        "Angular acceleration of the tilt, held over the step (or linear through its input derivative); theta and theta_dot over the step follow from it (rad/s2)",
    )),
    output(
        "F_x",
        vr::F_X,
        "N",
        Some("kN"),
        "Horizontal force of the absorber on the structure, impulse-averaged over the last step (N)",
    ),
    output(
        "F_y",
        vr::F_Y,
        "N",
        Some("kN"),
        "Vertical force of the absorber on the structure, impulse-averaged over the last step; -m_tot g at rest (N)",
    ),
    output(
        "phi",
        vr::PHI,
        "rad",
        Some("deg"),
        "Container angle on the track, phi = s / (R_t - R_o), 0 at the lowest point (rad)",
    ),
    output(
        "phi_dot",
        vr::PHI_DOT,
        "rad/s",
        None,
        "Angular velocity of the container on the track, d phi / dt (rad/s)",
    ),
    output(
        "spin",
        vr::SPIN,
        "rad/s",
        None,
        "Container spin about its own axis, -s_dot / R_o when rolling without slip (rad/s)",
    ),
    output(
        "charge_kinetic_energy",
        vr::CHARGE_KINETIC,
        "J",
        Some("mJ"),
        "Kinetic energy of the sand charge, translation and rotation, in the track frame (J)",
    ),
    output(
        "dissipated_energy",
        vr::DISSIPATED,
        "J",
        Some("mJ"),
        "Energy dissipated by the charge and the track loss since initialisation (J)",
    ),
    output(
        "dissipation_power",
        vr::DISSIPATION_POWER,
        "W",
        Some("mW"),
        "Mean dissipation power over the last step (W)",
    ),
    output(
        "wall_contact_fraction",
        vr::WALL_FRACTION,
        "1",
        None,
        "Fraction of grains touching the cylindrical wall, mean over the last step (1)",
    ),
    output(
        "F_x_inst",
        vr::F_X_INST,
        "N",
        Some("kN"),
        "Horizontal force from the container's own force balance, mean over the DEM sub-steps of the last step (N)",
    ),
    output(
        "F_y_inst",
        vr::F_Y_INST,
        "N",
        Some("kN"),
        "Vertical force from the container's own force balance, mean over the DEM sub-steps (N)",
    ),
    output(
        "momentum_x",
        vr::MOMENTUM_X,
        "kg.m/s",
        None,
        "Momentum of container and charge relative to axes that move with the mounting point without turning, x: over a run, the sum of F_x h equals -m_tot times the integral of a_x minus its change (kg.m/s)",
    ),
    output(
        "momentum_y",
        vr::MOMENTUM_Y,
        "kg.m/s",
        None,
        "Momentum of container and charge relative to axes that move with the mounting point without turning, y (kg.m/s)",
    ),
    output(
        "M_z",
        vr::M_Z,
        "N.m",
        None,
        "Moment of the absorber on the structure about the mounting point, counter-clockwise seen from +z, impulse-averaged over the last step (N.m)",
    ),
    output(
        "angular_momentum_z",
        vr::ANGULAR_MOMENTUM,
        "kg.m2/s",
        None,
        "Angular momentum of container and charge about the mounting point, spins included, relative to axes that move with it without turning (kg.m2/s)",
    ),
    calculated(
        "charge_mass",
        vr::CHARGE_MASS,
        "kg",
        "Mass of the sand charge in the whole container (kg)",
    ),
    calculated(
        "grain_count",
        vr::GRAIN_COUNT,
        "1",
        "Number of grains simulated (in the slice when slice_length > 0) (1)",
    ),
    calculated(
        "total_mass",
        vr::TOTAL_MASS,
        "kg",
        "Container plus charge, m_tot (kg)",
    ),
    calculated(
        "container_frequency",
        vr::CONTAINER_FREQUENCY,
        "Hz",
        "Small-amplitude rolling frequency of the empty container on the track (Hz)",
    ),
    calculated(
        "dem_time_step_used",
        vr::DEM_DT_USED,
        "s",
        "DEM time step in use (s)",
    ),
    setting("track_radius", vr::TRACK_RADIUS, &settings::TRACK_RADIUS),
    setting("track_rolling_loss", vr::TRACK_ROLLING_LOSS, &settings::TRACK_ROLLING_LOSS),
    setting("outer_radius", vr::OUTER_RADIUS, &settings::OUTER_RADIUS),
    setting("inner_radius", vr::INNER_RADIUS, &settings::INNER_RADIUS),
    setting("length", vr::LENGTH, &settings::LENGTH),
    setting("container_mass", vr::CONTAINER_MASS, &settings::CONTAINER_MASS),
    setting("polar_moment", vr::POLAR_MOMENT, &settings::POLAR_MOMENT),
    // The FMU always gives a fill level (0: empty); charge_mass_set > 0 overrides it.
    Variable {
        start: Some(0.01),
        description: "Bulk volume of the charge over the container's inner volume, 0 for an \
                      empty container; charge_mass_set > 0 takes its place",
        ..setting("fill_level", vr::FILL_LEVEL, &settings::FILL_LEVEL)
    },
    setting("charge_mass_set", vr::CHARGE_MASS_SET, &settings::CHARGE_MASS),
    setting("diameter_min", vr::DIAMETER_MIN, &settings::DIAMETER_MIN),
    setting("diameter_max", vr::DIAMETER_MAX, &settings::DIAMETER_MAX),
    setting("grain_density", vr::GRAIN_DENSITY, &settings::GRAIN_DENSITY),
    setting("bulk_density", vr::BULK_DENSITY, &settings::BULK_DENSITY),
    setting("k_n", vr::K_N, &settings::K_N),
    setting("restitution", vr::RESTITUTION, &settings::RESTITUTION),
    setting("friction", vr::FRICTION, &settings::FRICTION),
    setting("wall_friction", vr::WALL_FRICTION, &settings::WALL_FRICTION),
    setting("rolling_friction", vr::ROLLING_FRICTION, &settings::ROLLING_FRICTION),
    setting("rolling_damping", vr::ROLLING_DAMPING, &settings::ROLLING_DAMPING),
    setting("dem_time_step", vr::DEM_DT, &settings::DT),
    setting("slice_length", vr::SLICE_LENGTH, &settings::SLICE_LENGTH),
    with_display(setting("initial_angle", vr::INITIAL_ANGLE, &settings::INITIAL_ANGLE), "deg"),
    setting("wall_restitution", vr::WALL_RESTITUTION, &settings::WALL_RESTITUTION),
    setting("settle_max_time", vr::SETTLE_MAX, &settings::SETTLE_MAX),
    setting("settle_speed", vr::SETTLE_SPEED, &settings::SETTLE_SPEED),
    setting("track_height", vr::TRACK_HEIGHT, &settings::TRACK_HEIGHT),
    setting("initial_tilt", vr::INITIAL_TILT, &settings::INITIAL_TILT),
    setting("seed", vr::SEED, &settings::SEED),
    setting("threads", vr::THREADS, &settings::THREADS),
    setting("superquadric", vr::SUPERQUADRIC, &settings::SUPERQUADRIC),
    setting("aspect_b_min", vr::ASPECT_B_MIN, &settings::ASPECT_B_MIN),
    setting("aspect_b_max", vr::ASPECT_B_MAX, &settings::ASPECT_B_MAX),
    setting("aspect_c_min", vr::ASPECT_C_MIN, &settings::ASPECT_C_MIN),
    setting("aspect_c_max", vr::ASPECT_C_MAX, &settings::ASPECT_C_MAX),
    setting("blockiness_n1_min", vr::BLOCKINESS_N1_MIN, &settings::BLOCKINESS_N1_MIN),
    setting("blockiness_n1_max", vr::BLOCKINESS_N1_MAX, &settings::BLOCKINESS_N1_MAX),
    setting("blockiness_n2_min", vr::BLOCKINESS_N2_MIN, &settings::BLOCKINESS_N2_MIN),
    setting("blockiness_n2_max", vr::BLOCKINESS_N2_MAX, &settings::BLOCKINESS_N2_MAX),
    // Not an absorber setting: what the FMU glue and the bridge write beside the run.
    param(
        "snapshots_s",
        vr::SNAPSHOTS,
        0.0,
        0.0,
        1e4,
        "s",
        "Simulated time between VTK snapshots of the charge, 0 for none: the FMU writes them, with the dissipation maps, into <instanceName>.snapshots/ in the master's working directory, the bridge into <id>.snapshots/ under its snapshots_dir (s)",
    ),
];

/// GranularAbsorber.
pub static MODEL: ModelInfo = ModelInfo {
    identifier: "GranularAbsorber",
    description: "Granular sloshing absorber: a sand-filled cylinder rolling on a circular track, \
                  DEM charge two-way coupled with the container (SI units)",
    variables: VARIABLES,
    // The force is the impulse of the step just taken: no output depends on an input at the
    // same instant, so masters need no algebraic loop.
    feedthrough: &[],
    result_neutral: &["threads", "snapshots_s"],
    default_step_s: 1e-3,
    default_stop_s: 10.0,
};

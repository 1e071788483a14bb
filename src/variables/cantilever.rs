//! Variable table of Cantilever: the core's vertical cantilevered strip of Euler-Bernoulli beam
//! elements (docs/model.md section 8), clamped at its foot, with a tip mass, under ground
//! acceleration, carrying the absorber at its tip: the absorber's force and moment in, the tip's
//! sway and tilt with their rates out. Defaults: the lab strip. SI units.
//!
//! The tip's absolute acceleration and angular acceleration depend directly on the absorber's
//! force and moment at the same instant: a master sets them, then reads `a_tip`, `theta_ddot`;
//! the tip's vertical acceleration `a_y_tip` (its drop as the strip bends) on the ground's too.

use super::{ModelInfo, Variable, input, int_param, output, param};

/// Value references (Real unless noted). Stable: append, never renumber.
pub mod vr {
    #![allow(missing_docs)]
    pub const A_G: u32 = 1;
    pub const F_ABSORBER: u32 = 2;
    pub const M_ABSORBER: u32 = 3;
    pub const A_TIP: u32 = 10;
    pub const X_TIP: u32 = 11;
    pub const V_TIP: u32 = 12;
    pub const THETA: u32 = 13;
    pub const THETA_DOT: u32 = 14;
    pub const THETA_DDOT: u32 = 15;
    pub const BASE_SHEAR: u32 = 16;
    pub const A_Y_TIP: u32 = 17;
    pub const Y_TIP: u32 = 18;
    pub const LENGTH: u32 = 100;
    pub const WIDTH: u32 = 101;
    pub const THICKNESS: u32 = 102;
    pub const YOUNGS_MODULUS: u32 = 103;
    pub const DENSITY: u32 = 104;
    pub const TIP_MASS: u32 = 105;
    pub const TIP_ROTARY_INERTIA: u32 = 106;
    pub const DAMPING_RATIO: u32 = 107;
    pub const INITIAL_TIP_DISPLACEMENT: u32 = 108;
    pub const GRAVITY: u32 = 109;
    pub const CARRIED_MASS: u32 = 110;
    /// Integer.
    pub const ELEMENTS: u32 = 0;
}

const fn no_display(mut v: Variable) -> Variable {
    v.display_unit = None;
    v
}

/// The table, in modelDescription order.
pub static VARIABLES: [Variable; 24] = [
    input(
        "a_g",
        vr::A_G,
        1000.0,
        "m/s2",
        "g",
        "Ground acceleration, horizontal (m/s2); linear over a step when its derivative is set",
    ),
    input(
        "F_absorber",
        vr::F_ABSORBER,
        1e12,
        "N",
        "kN",
        "Horizontal force of the absorber on the tip, held over the step (N)",
    ),
    no_display(input(
        "M_absorber",
        vr::M_ABSORBER,
        1e12,
        "N.m",
        "",
        "Moment of the absorber on the tip about +z (counter-clockwise), held over the step (N.m)",
    )),
    output(
        "a_tip",
        vr::A_TIP,
        "m/s2",
        Some("g"),
        "Absolute horizontal acceleration of the tip under the current F_absorber and M_absorber (m/s2)",
    ),
    output("x_tip", vr::X_TIP, "m", Some("mm"), "Tip displacement relative to the ground (m)"),
    output("v_tip", vr::V_TIP, "m/s", None, "Tip velocity relative to the ground (m/s)"),
    output(
        "theta",
        vr::THETA,
        "rad",
        Some("deg"),
        "Tilt of the tip about +z, counter-clockwise; -dw/dy, so a tip swayed to +x tilts clockwise (rad)",
    ),
    output("theta_dot", vr::THETA_DOT, "rad/s", None, "Rate of the tip's tilt (rad/s)"),
    output(
        "theta_ddot",
        vr::THETA_DDOT,
        "rad/s2",
        None,
        "Angular acceleration of the tip's tilt under the current F_absorber and M_absorber (rad/s2)",
    ),
    output(
        "a_y_tip",
        vr::A_Y_TIP,
        "m/s2",
        Some("g"),
        "Absolute vertical acceleration of the tip, from its drop as the strip bends at constant length, under the current F_absorber, M_absorber and a_g (m/s2)",
    ),
    output(
        "y_tip",
        vr::Y_TIP,
        "m",
        Some("mm"),
        "Vertical displacement of the tip, up positive: its drop -1/2 integral of (dw/dy)^2 dy as the strip bends (m)",
    ),
    output(
        "base_shear",
        vr::BASE_SHEAR,
        "N",
        Some("kN"),
        "Base shear: horizontal force of the strip on its clamp, r^T (K x + C v) (N)",
    ),
    param("length", vr::LENGTH, 0.78, 1e-3, 1e3, "m", "Free length of the strip from the clamp to the tip (m)"),
    param("width", vr::WIDTH, 0.05, 1e-4, 100.0, "m", "Width of the strip (m)"),
    param("thickness", vr::THICKNESS, 0.003, 1e-5, 100.0, "m", "Thickness of the strip in the sway direction (m)"),
    param("youngs_modulus", vr::YOUNGS_MODULUS, 2.0e11, 1e3, 1e13, "Pa", "Young's modulus of the strip (Pa)"),
    param("density", vr::DENSITY, 7850.0, 1.0, 1e5, "kg/m3", "Density of the strip (kg/m3)"),
    int_param("elements", vr::ELEMENTS, 8.0, 1.0, 200.0, "Number of Euler-Bernoulli beam elements"),
    param(
        "tip_mass",
        vr::TIP_MASS,
        4.570,
        0.0,
        1e9,
        "kg",
        "Mass at the tip other than the absorber: 4.570 kg puts the lab strip at 0.585 Hz with the empty 0.1 kg absorber on it, its weight softening the strip (kg)",
    ),
    param(
        "tip_rotary_inertia",
        vr::TIP_ROTARY_INERTIA,
        0.02,
        0.0,
        1e9,
        "kg.m2",
        "Rotary inertia of the tip mass about the tip; keep it well above the absorber's about the tip (kg.m2)",
    ),
    param("damping_ratio", vr::DAMPING_RATIO, 0.001, 0.0, 0.99, "1", "Modal damping ratio, the same in every mode (1)"),
    param(
        "gravity",
        vr::GRAVITY,
        crate::G,
        0.0,
        100.0,
        "m/s2",
        "Gravity along the upright strip: the weight above each section softens its bending (P-delta); 0 leaves bending alone (m/s2)",
    ),
    param(
        "carried_mass",
        vr::CARRIED_MASS,
        0.1,
        0.0,
        1e9,
        "kg",
        "Mass of the absorber riding on the tip: its weight loads the strip, its inertia comes back through F_absorber and M_absorber (kg)",
    ),
    param(
        "initial_tip_displacement",
        vr::INITIAL_TIP_DISPLACEMENT,
        0.0,
        -100.0,
        100.0,
        "m",
        "Released from rest in the first mode with the tip here, for free-decay tests (m)",
    ),
];

/// Cantilever.
pub static MODEL: ModelInfo = ModelInfo {
    identifier: "Cantilever",
    description: "Vertical cantilevered strip of Euler-Bernoulli beam elements with a tip mass, \
                  stepped exactly; ground acceleration and the absorber's force and moment in, \
                  the tip's sway and tilt out (SI units)",
    variables: &VARIABLES,
    feedthrough: &[
        ("a_tip", &["F_absorber", "M_absorber"]),
        ("theta_ddot", &["F_absorber", "M_absorber"]),
        ("a_y_tip", &["a_g", "F_absorber", "M_absorber"]),
    ],
    result_neutral: &[],
    default_step_s: 1e-3,
    default_stop_s: 10.0,
};

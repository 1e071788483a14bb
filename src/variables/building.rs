//! Variable table of ShearBuilding: the core's linear shear building (up to 10 storeys, modal
//! damping) under ground acceleration, with the absorber's force at the roof. SI units.
//!
//! The roof's absolute acceleration depends directly on the absorber force at the same
//! instant (a = M^-1 (-C v - K x + e F)): a master sets F, then reads a_roof.

use super::{ModelInfo, Variable, input, int_param, output, param};

/// Most storeys the FMU offers (FMI 2.0 has no arrays of variable length).
pub const MAX_STOREYS: usize = 10;

/// Value references (Real unless noted). Stable: append, never renumber.
pub mod vr {
    #![allow(missing_docs)]
    pub const A_G: u32 = 1;
    pub const F_ABSORBER: u32 = 2;
    pub const A_ROOF: u32 = 10;
    pub const X_ROOF: u32 = 11;
    pub const V_ROOF: u32 = 12;
    pub const BASE_SHEAR: u32 = 13;
    /// x_1 .. x_10 are X_1 + i.
    pub const X_1: u32 = 20;
    /// m_1 .. m_10 are M_1 + i.
    pub const M_1: u32 = 100;
    /// k_1 .. k_10 are K_1 + i.
    pub const K_1: u32 = 110;
    pub const DAMPING_RATIO: u32 = 120;
    pub const INITIAL_ROOF_DISPLACEMENT: u32 = 121;
    /// Integer.
    pub const STOREYS: u32 = 0;
}

macro_rules! floors {
    ($make:ident) => {
        [
            $make!(1),
            $make!(2),
            $make!(3),
            $make!(4),
            $make!(5),
            $make!(6),
            $make!(7),
            $make!(8),
            $make!(9),
            $make!(10),
        ]
    };
}

macro_rules! x {
    ($i:literal) => {
        output(
            concat!("x_", $i),
            vr::X_1 + $i - 1,
            "m",
            Some("mm"),
            concat!(
                "Displacement of floor ",
                $i,
                " relative to the ground; 0 above the roof (m)"
            ),
        )
    };
}
macro_rules! m {
    ($i:literal) => {
        param(
            concat!("m_", $i),
            vr::M_1 + $i - 1,
            2.0,
            1e-6,
            1e12,
            "kg",
            concat!("Mass of floor ", $i, " (kg)"),
        )
    };
}
macro_rules! k {
    ($i:literal) => {
        param(
            concat!("k_", $i),
            vr::K_1 + $i - 1,
            2500.0,
            1e-6,
            1e15,
            "N/m",
            concat!(
                "Stiffness of storey ",
                $i,
                ", between floor ",
                $i,
                " and the one below (N/m)"
            ),
        )
    };
}

const XS: [Variable; MAX_STOREYS] = floors!(x);
const MS: [Variable; MAX_STOREYS] = floors!(m);
const KS: [Variable; MAX_STOREYS] = floors!(k);

const fn table() -> [Variable; 9 + 3 * MAX_STOREYS] {
    let head = [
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
            "Horizontal force of the absorber on the roof, held over the step (N)",
        ),
        output(
            "a_roof",
            vr::A_ROOF,
            "m/s2",
            Some("g"),
            "Absolute horizontal acceleration of the roof under the current F_absorber (m/s2)",
        ),
        output(
            "x_roof",
            vr::X_ROOF,
            "m",
            Some("mm"),
            "Roof displacement relative to the ground (m)",
        ),
        output(
            "v_roof",
            vr::V_ROOF,
            "m/s",
            None,
            "Roof velocity relative to the ground (m/s)",
        ),
        output(
            "base_shear",
            vr::BASE_SHEAR,
            "N",
            Some("kN"),
            "Base shear: force of the structure on the ground, 1^T (K x + C v) (N)",
        ),
        int_param(
            "storeys",
            vr::STOREYS,
            5.0,
            1.0,
            MAX_STOREYS as f64,
            "Number of storeys n; floors above n are ignored",
        ),
        param(
            "damping_ratio",
            vr::DAMPING_RATIO,
            0.01,
            0.0,
            0.99,
            "1",
            "Modal damping ratio, the same in every mode (1)",
        ),
        param(
            "initial_roof_displacement",
            vr::INITIAL_ROOF_DISPLACEMENT,
            0.0,
            -100.0,
            100.0,
            "m",
            "Released from rest in the first mode with the roof here, for free-decay tests (m)",
        ),
    ];
    let mut out = [head[0]; 9 + 3 * MAX_STOREYS];
    let mut i = 0;
    while i < 9 {
        out[i] = head[i];
        i += 1;
    }
    let mut f = 0;
    while f < MAX_STOREYS {
        out[9 + f] = XS[f];
        out[9 + MAX_STOREYS + f] = MS[f];
        out[9 + 2 * MAX_STOREYS + f] = KS[f];
        f += 1;
    }
    out
}

/// The table, in modelDescription order.
pub static VARIABLES: [Variable; 9 + 3 * MAX_STOREYS] = table();

/// ShearBuilding.
pub static MODEL: ModelInfo = ModelInfo {
    identifier: "ShearBuilding",
    description: "Linear n-storey shear building with modal damping, stepped exactly; ground \
                  acceleration and the absorber's roof force in, roof acceleration out (SI units)",
    variables: &VARIABLES,
    feedthrough: &[("a_roof", &["F_absorber"])],
    result_neutral: &[],
    default_step_s: 1e-3,
    default_stop_s: 10.0,
};

//! `gsa cosim`: a structure (an FMU such as ShearBuilding, or the built-in structure) coupled
//! with an absorber FMU at a fixed communication step, the same exchange as
//! [`crate::coupling::run`]: per step [t, t + h] the absorber gets the floor's absolute
//! acceleration at t (under the previous step's force), returns the impulse-averaged force, and
//! the structure advances under it with the ground acceleration linear over the step. SI units.

use super::Instance;
use crate::error::Result;
use crate::structure::Structure;

/// The structure side of the coupling.
pub enum StructureSide<'a> {
    /// An FMU with inputs `a_g`, `F_absorber` and output `a_roof`, `x_roof` (ShearBuilding).
    Fmu(&'a mut Instance),
    /// The library's structure, stepped in process.
    Builtin(&'a mut Structure),
}

/// One communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Point {
    /// Time (s).
    pub t_s: f64,
    /// Ground acceleration (m/s^2).
    pub a_g_m_s2: f64,
    /// Absorber floor displacement relative to the ground (m).
    pub x_floor_m: f64,
    /// Absorber floor absolute acceleration (m/s^2).
    pub a_floor_m_s2: f64,
    /// Absorber force on the floor over the step ending at t (N).
    pub f_x_n: f64,
    /// Vertical absorber force (N).
    pub f_y_n: f64,
    /// Container angle on the track (rad).
    pub phi_rad: f64,
    /// Energy dissipated by the absorber (J).
    pub dissipated_j: f64,
}

impl Point {
    /// CSV header with units.
    pub const HEADER: [&'static str; 8] = [
        "t (s)",
        "a_g (m/s^2)",
        "x_floor (m)",
        "a_floor (m/s^2)",
        "F_x (N)",
        "F_y (N)",
        "phi (rad)",
        "dissipated (J)",
    ];
    /// The row for CSV.
    pub fn row(&self) -> Vec<f64> {
        vec![
            self.t_s,
            self.a_g_m_s2,
            self.x_floor_m,
            self.a_floor_m_s2,
            self.f_x_n,
            self.f_y_n,
            self.phi_rad,
            self.dissipated_j,
        ]
    }
}

/// Runs from t = 0 for `stop` (s) at step `h` (s). Both instances must be initialised (after
/// fmi2ExitInitializationMode). `ground(t)` gives a_g (m/s^2). Returns every point, t = 0 first.
pub fn run(
    absorber: &mut Instance,
    mut structure: StructureSide,
    ground: &dyn Fn(f64) -> f64,
    h: f64,
    stop: f64,
) -> Result<Vec<Point>> {
    let va = [absorber.vr("a_x")?];
    let vf = [
        absorber.vr("F_x")?,
        absorber.vr("F_y")?,
        absorber.vr("phi")?,
        absorber.vr("dissipated_energy")?,
    ];
    let vs = match &structure {
        StructureSide::Fmu(s) => Some((
            [s.vr("a_g")?, s.vr("F_absorber")?],
            [s.vr("a_roof")?, s.vr("x_roof")?],
        )),
        StructureSide::Builtin(_) => None,
    };
    let floor = |s: &mut StructureSide, f: f64| -> Result<(f64, f64)> {
        match s {
            StructureSide::Fmu(i) => {
                let (inp, out) = vs.expect("FMU side");
                i.set_real(&[inp[1]], &[f])?;
                let v = i.get_real(&out)?;
                Ok((v[0], v[1]))
            }
            StructureSide::Builtin(st) => Ok((st.floor_acceleration(f), st.floor_displacement())),
        }
    };
    let steps = (stop / h).round() as u64;
    let mut f = 0.0;
    let mut t = 0.0;
    let (a0, x0) = floor(&mut structure, f)?;
    let mut points = vec![Point {
        t_s: t,
        a_g_m_s2: ground(t),
        x_floor_m: x0,
        a_floor_m_s2: a0,
        ..Point::default()
    }];
    for k in 0..steps {
        let t1 = (k + 1) as f64 * h;
        let (ag0, ag1) = (ground(t), ground(t1));
        let (a_floor, _) = floor(&mut structure, f)?;
        absorber.set_real(&va, &[a_floor])?;
        absorber.do_step(t, h)?;
        let o = absorber.get_real(&vf)?;
        f = o[0];
        match &mut structure {
            StructureSide::Fmu(i) => {
                let (inp, _) = vs.expect("FMU side");
                i.set_real(&inp, &[ag0, f])?;
                i.set_input_derivatives(&inp[..1], &[(ag1 - ag0) / h])?;
                i.do_step(t, h)?;
            }
            StructureSide::Builtin(st) => st.step(h, ag0, ag1, f),
        }
        t = t1;
        let (a1, x1) = floor(&mut structure, f)?;
        points.push(Point {
            t_s: t,
            a_g_m_s2: ag1,
            x_floor_m: x1,
            a_floor_m_s2: a1,
            f_x_n: f,
            f_y_n: o[1],
            phi_rad: o[2],
            dissipated_j: o[3],
        });
    }
    Ok(points)
}

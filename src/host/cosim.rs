//! `gsa cosim`: a structure (an FMU such as ShearBuilding or Cantilever, or the built-in
//! structure) coupled with an absorber FMU at a fixed communication step, the same exchange as
//! [`crate::coupling::run`]: per step [t, t + h] the absorber gets the floor's absolute
//! acceleration at t (under the previous step's force) and, where the floor tilts, its tilt and
//! rates; it returns the impulse-averaged force (and moment), and the structure advances under
//! them with the ground acceleration linear over the step. SI units.
//!
//! A structure FMU names its floor `a_roof`/`x_roof` (ShearBuilding) or `a_tip`/`x_tip`
//! (Cantilever); the tilt is exchanged when it also has outputs `theta`, `theta_dot`,
//! `theta_ddot` and an input `M_absorber`, and the absorber has the tilt inputs.

use super::Instance;
use crate::error::{Error, Result};
use crate::structure::{Mount, Structure};

/// The structure side of the coupling.
pub enum StructureSide<'a> {
    /// An FMU with inputs `a_g`, `F_absorber` (and `M_absorber`) and floor outputs (see above).
    Fmu(&'a mut Instance),
    /// The library's structure, stepped in process.
    Builtin(&'a mut Structure),
}

/// Value references of a structure FMU's coupling variables.
#[derive(Clone, Copy)]
struct Ports {
    a_g: u32,
    force: u32,
    /// Floor acceleration and displacement outputs.
    floor: [u32; 2],
    /// `M_absorber` input and the `theta`, `theta_dot`, `theta_ddot` outputs.
    tilt: Option<(u32, [u32; 3])>,
    /// The floor's vertical acceleration output (a cantilever's `a_y_tip`), if it has one.
    rise: Option<u32>,
}

impl Ports {
    fn of(i: &Instance) -> Result<Ports> {
        let either = |a: &str, b: &str| i.vr(a).or_else(|_| i.vr(b));
        let floor = [either("a_roof", "a_tip")?, either("x_roof", "x_tip")?];
        let tilt = match (i.vr("M_absorber"), i.vr("theta"), i.vr("theta_dot"), i.vr("theta_ddot")) {
            (Ok(m), Ok(a), Ok(b), Ok(c)) => Some((m, [a, b, c])),
            _ => None,
        };
        Ok(Ports {
            a_g: i.vr("a_g")?,
            force: i.vr("F_absorber")?,
            floor,
            tilt,
            rise: i.vr("a_y_tip").ok(),
        })
    }
}

impl StructureSide<'_> {
    fn ports(&self) -> Result<Option<Ports>> {
        match self {
            StructureSide::Fmu(i) => Ports::of(i).map(Some),
            StructureSide::Builtin(_) => Ok(None),
        }
    }

    /// Whether the floor tilts and takes a moment.
    fn tilts(&self, ports: Option<Ports>) -> bool {
        match self {
            StructureSide::Fmu(_) => ports.is_some_and(|p| p.tilt.is_some()),
            StructureSide::Builtin(s) => s.tilts(),
        }
    }

    /// The floor's motion under the absorber's force `f` (N) and moment `m` (N m) with the
    /// ground accelerating at `a_g` (m/s^2), with its displacement relative to the ground (m).
    fn floor(&mut self, ports: Option<Ports>, f: f64, m: f64, a_g: f64) -> Result<(Mount, f64)> {
        match self {
            StructureSide::Fmu(i) => {
                let p = ports.ok_or_else(|| Error::State("structure FMU without ports".into()))?;
                i.set_real(&[p.force, p.a_g], &[f, a_g])?;
                let mut mount = Mount::default();
                if let Some((vm, vt)) = p.tilt {
                    i.set_real(&[vm], &[m])?;
                    let t = i.get_real(&vt)?;
                    (mount.theta, mount.theta_dot, mount.theta_ddot) = (t[0], t[1], t[2]);
                }
                if let Some(vy) = p.rise {
                    mount.a_y = i.get_real(&[vy])?[0];
                }
                let v = i.get_real(&p.floor)?;
                mount.a_x = v[0];
                Ok((mount, v[1]))
            }
            StructureSide::Builtin(s) => Ok((s.mount(f, m, a_g), s.floor_displacement())),
        }
    }

    fn step(&mut self, ports: Option<Ports>, t: f64, h: f64, ag: [f64; 2], f: f64, m: f64) -> Result<()> {
        match self {
            StructureSide::Fmu(i) => {
                let p = ports.ok_or_else(|| Error::State("structure FMU without ports".into()))?;
                i.set_real(&[p.a_g, p.force], &[ag[0], f])?;
                if let Some((vm, _)) = p.tilt {
                    i.set_real(&[vm], &[m])?;
                }
                i.set_input_derivatives(&[p.a_g], &[(ag[1] - ag[0]) / h])?;
                i.do_step(t, h)
            }
            StructureSide::Builtin(s) => {
                s.step_loaded(h, ag[0], ag[1], f, m);
                Ok(())
            }
        }
    }
}

/// What the absorber FMU must be given before its initialisation ends so that it starts at rest
/// on the structure's floor as it is: `a_x` and, where the floor tilts, `theta` (then its first
/// `M_z` is the weight's moment there). Call with the structure initialised.
pub fn absorber_start(structure: &mut StructureSide) -> Result<Vec<(String, f64)>> {
    let ports = structure.ports()?;
    let tilts = structure.tilts(ports);
    let (mount, _) = structure.floor(ports, 0.0, 0.0, 0.0)?;
    let mut set = vec![("a_x".to_string(), mount.a_x), ("a_y".to_string(), mount.a_y)];
    if tilts {
        set.push(("theta".to_string(), mount.theta));
    }
    Ok(set)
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
    /// Absorber floor tilt about +z (rad); 0 where the tilt is not exchanged.
    pub theta_floor_rad: f64,
    /// Absorber force on the floor over the step ending at t (N).
    pub f_x_n: f64,
    /// Vertical absorber force (N).
    pub f_y_n: f64,
    /// Absorber moment on the floor about the mounting point over the step (N m); 0 where the
    /// tilt is not exchanged.
    pub m_z_n_m: f64,
    /// Container angle on the track (rad).
    pub phi_rad: f64,
    /// Energy dissipated by the absorber (J).
    pub dissipated_j: f64,
}

impl Point {
    /// CSV header with units.
    pub const HEADER: [&'static str; 10] = [
        "t (s)",
        "a_g (m/s^2)",
        "x_floor (m)",
        "a_floor (m/s^2)",
        "theta_floor (rad)",
        "F_x (N)",
        "F_y (N)",
        "M_z (N.m)",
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
            self.theta_floor_rad,
            self.f_x_n,
            self.f_y_n,
            self.m_z_n_m,
            self.phi_rad,
            self.dissipated_j,
        ]
    }
}

/// Runs from t = 0 for `stop` (s) at step `h` (s). Both instances must be initialised (after
/// fmi2ExitInitializationMode; the absorber with [`absorber_start`]'s values where the floor
/// is not level at rest). `ground(t)` gives a_g (m/s^2). Returns every point, t = 0 first.
pub fn run(
    absorber: &mut Instance,
    mut structure: StructureSide,
    ground: &dyn Fn(f64) -> f64,
    h: f64,
    stop: f64,
) -> Result<Vec<Point>> {
    let ports = structure.ports()?;
    let tilts = structure.tilts(ports) && absorber.vr("theta").is_ok();
    let va = [absorber.vr("a_x")?, absorber.vr("a_y")?];
    let vt = if tilts {
        [absorber.vr("theta")?, absorber.vr("theta_dot")?, absorber.vr("theta_ddot")?]
    } else {
        [0; 3]
    };
    let mut vf = vec![
        absorber.vr("F_x")?,
        absorber.vr("F_y")?,
        absorber.vr("phi")?,
        absorber.vr("dissipated_energy")?,
    ];
    if tilts {
        vf.push(absorber.vr("M_z")?);
    }
    let steps = (stop / h).round() as u64;
    let mut f = 0.0;
    // The absorber's weight loads a tilting floor with its moment from the first instant.
    let mut m = if tilts { absorber.get_real(&[vf[4]])?[0] } else { 0.0 };
    let mut t = 0.0;
    let (mount, x0) = structure.floor(ports, f, m, ground(t))?;
    let mut points = vec![Point {
        t_s: t,
        a_g_m_s2: ground(t),
        x_floor_m: x0,
        a_floor_m_s2: mount.a_x,
        theta_floor_rad: mount.theta,
        m_z_n_m: m,
        ..Point::default()
    }];
    for k in 0..steps {
        let t1 = (k + 1) as f64 * h;
        let ag = [ground(t), ground(t1)];
        let (mount, _) = structure.floor(ports, f, m, ag[0])?;
        absorber.set_real(&va, &[mount.a_x, mount.a_y])?;
        if tilts {
            absorber.set_real(&vt, &[mount.theta, mount.theta_dot, mount.theta_ddot])?;
        }
        absorber.do_step(t, h)?;
        let o = absorber.get_real(&vf)?;
        f = o[0];
        if tilts {
            m = o[4];
        }
        structure.step(ports, t, h, ag, f, m)?;
        t = t1;
        let (mount, x1) = structure.floor(ports, f, m, ag[1])?;
        points.push(Point {
            t_s: t,
            a_g_m_s2: ag[1],
            x_floor_m: x1,
            a_floor_m_s2: mount.a_x,
            theta_floor_rad: mount.theta,
            f_x_n: f,
            f_y_n: o[1],
            m_z_n_m: m,
            phi_rad: o[2],
            dissipated_j: o[3],
        });
    }
    Ok(points)
}

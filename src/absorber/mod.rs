//! The absorber: a container rolling on a track in the structure's frame, its DEM charge, the
//! reaction force on the structure and the energy books (docs/model.md sections 2-5 and 7).
//!
//! Frame T translates with the structure at the track: x along the sway, y up, z along the
//! cylinder. Every body in T feels g_eff = (-a_x, -g - a_y, 0). The container has one degree of
//! freedom, the arc length s of its centre path, and rolls without slip (spin = -s_dot / R_o):
//!
//!   m_eff s_ddot = m_c g_eff . t + F_p . t - T_pz / R_o - c_roll s_dot,  m_eff = m_c + I_c / R_o^2
//!
//! with F_p, T_pz the force and z torque of the grains on the container. The force on the
//! structure over a communication step is the impulse the absorber exchanged, divided by the
//! step: F = m_tot mean(g_eff) - (P(t + dt) - P(t)) / dt. All quantities SI.

pub mod charge;
pub mod track;
mod view;

use crate::config::{AbsorberConfig, MotionConfig};
use crate::dem::contact::{ContactLaw, LinearSpringDashpot, Springs};
use crate::dem::{
    Backend, CylinderWalls, Dem, FrameRotation, Setup, StepEnv, StepTotals,
    WallMotion,
};
use crate::error::{ConfigError, SimError, SimResult};
use crate::{G, V3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
pub use track::Track;
pub use view::ChargeView;
use track::PathPoint;

/// Inputs over one communication step: the structure's motion at the mounting point O at the
/// step start. Accelerations are inertial, in the structure's fixed axes (x along the sway, y
/// up), linear over the step through their rates; the tilt theta of the floor about z and its
/// rates follow exactly from theta_ddot, linear over the step through its rate. All zero for a
/// floor that only translates (a shear building).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    /// Horizontal acceleration a_x of O (m/s^2).
    pub a_x: f64,
    /// Vertical acceleration a_y of O (m/s^2).
    pub a_y: f64,
    /// d a_x / dt over the step (m/s^3); 0 holds a_x constant.
    pub da_x: f64,
    /// d a_y / dt over the step (m/s^3).
    pub da_y: f64,
    /// Tilt theta of the floor about +z, counter-clockwise seen from +z (rad).
    pub theta: f64,
    /// Its rate theta_dot (rad/s).
    pub theta_dot: f64,
    /// Its angular acceleration theta_ddot (rad/s^2).
    pub theta_ddot: f64,
    /// d theta_ddot / dt over the step (rad/s^3); 0 holds theta_ddot constant.
    pub dtheta_ddot: f64,
}

impl Input {
    /// The frame's motion a time `tau` (s) into the step.
    fn at(&self, tau: f64) -> FrameState {
        let j = self.dtheta_ddot;
        FrameState {
            a: V3::new(self.a_x + self.da_x * tau, self.a_y + self.da_y * tau, 0.0),
            theta: self.theta
                + tau * (self.theta_dot + tau * (0.5 * self.theta_ddot + tau * j / 6.0)),
            rate: self.theta_dot + tau * (self.theta_ddot + 0.5 * tau * j),
            accel: self.theta_ddot + tau * j,
        }
    }
}

/// Largest tilt of the floor the track frame accepts (rad): a quarter turn would stand the
/// track on its side; 0.5 rad (29 degrees) is far beyond any floor that carries an absorber.
pub const MAX_TILT_RAD: f64 = 0.5;

/// Motion of the track frame at one instant.
#[derive(Clone, Copy, Debug, Default)]
struct FrameState {
    /// Inertial acceleration of O in fixed axes (m/s^2).
    a: V3,
    /// Tilt (rad), rate (rad/s), angular acceleration (rad/s^2).
    theta: f64,
    rate: f64,
    accel: f64,
}

impl FrameState {
    /// Gravity and O's acceleration turned into the track frame: R(-theta) (g - a) (m/s^2).
    fn uniform(&self) -> V3 {
        let d = V3::new(0.0, -G, 0.0) - self.a;
        if self.theta == 0.0 {
            return d;
        }
        let (sn, cs) = self.theta.sin_cos();
        V3::new(cs * d.x + sn * d.y, -sn * d.x + cs * d.y, 0.0)
    }
    /// The uniform acceleration of the frame as the DEM takes it: true gravity minus
    /// R(-theta) (g - a); exactly a with no tilt (m/s^2).
    fn frame_accel(&self) -> V3 {
        if self.theta == 0.0 {
            self.a
        } else {
            V3::new(0.0, -G, 0.0) - self.uniform()
        }
    }
    /// Turns a vector from the track frame into the fixed axes: R(theta) v.
    fn to_fixed(&self, v: V3) -> V3 {
        if self.theta == 0.0 {
            return v;
        }
        let (sn, cs) = self.theta.sin_cos();
        V3::new(cs * v.x - sn * v.y, sn * v.x + cs * v.y, v.z)
    }
}

/// Outputs at the end of a communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// Time at the end of the step (s).
    pub time_s: f64,
    /// Horizontal force of the absorber on the structure, step-averaged by impulse (N).
    pub f_x_n: f64,
    /// Vertical force of the absorber on the structure, step-averaged by impulse (N).
    pub f_y_n: f64,
    /// Horizontal force from the container's own balance m_c g_eff + F_p - m_c a_c, averaged
    /// over the step's DEM sub-steps (N).
    pub f_x_inst_n: f64,
    /// Vertical force from the container's own balance (N).
    pub f_y_inst_n: f64,
    /// Arc length of the container centre along its path (m).
    pub track_position_m: f64,
    /// Speed of the container centre along its path (m/s).
    pub track_speed_m_s: f64,
    /// Angle of the path tangent from horizontal: on a circular track, phi = s / L (rad).
    pub track_angle_rad: f64,
    /// Container spin about +z (rad/s).
    pub spin_rad_s: f64,
    /// Kinetic energy of the charge, translation and rotation (J).
    pub charge_kinetic_j: f64,
    /// Energy dissipated since the start (J).
    pub dissipated_j: f64,
    /// Mean dissipation power over the step (W).
    pub dissipation_w: f64,
    /// Fraction of grains touching the cylindrical wall, mean over the step (-).
    pub wall_contact_fraction: f64,
    /// Mean number of grain-grain contacts per grain, mean over the step (-).
    pub mean_neighbours: f64,
    /// Momentum of container and charge relative to axes that move with O without turning,
    /// in the fixed axes, x (kg m/s); with no tilt, the momentum in the track frame.
    pub momentum_x: f64,
    /// The same, y (kg m/s).
    pub momentum_y: f64,
    /// Moment M_z of the absorber on the structure about O, step-averaged by angular impulse
    /// (N m, counter-clockwise seen from +z).
    pub m_z_n_m: f64,
    /// Angular momentum about O of container and charge (spins included), relative to axes
    /// that move with O without turning (kg m^2/s).
    pub angular_momentum_z: f64,
}

/// Cumulative energy books (J), scaled to the whole container.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Books {
    /// Dissipated in grain-grain contacts (J).
    pub grain_grain: ByKind,
    /// Dissipated in grain-wall contacts, both sides (J).
    pub grain_wall: ByKind,
    /// Dissipated by the rolling loss of container on track (J).
    pub track: f64,
    /// Work of the frame on container and grains: the pseudo-force -m a, the turned part of
    /// gravity, and in a turning frame the Euler and centrifugal terms and the Euler torque (J).
    pub work_frame: f64,
    /// Work of the drive that prescribes the container's motion (J).
    pub work_drive: f64,
    /// Contact spring energy at the last step in grain-grain contacts (J).
    pub spring_grain_grain: Springs,
    /// Contact spring energy at the last step in grain-wall contacts (J).
    pub spring_grain_wall: Springs,
    /// Mechanical energy when the books were opened (J).
    pub energy_start: f64,
    /// Largest kinetic energy seen (J), the scale of the balance error.
    pub kinetic_peak: f64,
}

/// Energy dissipated by one family of contacts, by the kind of motion (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ByKind {
    /// Normal dashpot (J).
    pub normal: f64,
    /// Tangential: dashpot and sliding at the Coulomb cap (J).
    pub tangential: f64,
    /// Rolling resistance: dashpot and the rolling cap (J).
    pub rolling: f64,
}

impl Books {
    /// Total dissipated energy (J).
    pub fn dissipated(&self) -> f64 {
        let (a, b) = (&self.grain_grain, &self.grain_wall);
        [a.normal, a.tangential, a.rolling, b.normal, b.tangential, b.rolling]
            .iter()
            .sum::<f64>()
            + self.track
    }

    /// Spring energy in the contacts after the last step (J).
    fn spring_total(&self) -> f64 {
        let (a, b) = (&self.spring_grain_grain, &self.spring_grain_wall);
        [a.normal, a.tangential, a.rolling, b.normal, b.tangential, b.rolling]
            .iter()
            .sum::<f64>()
    }
}

/// Energy report (docs/model.md section 7), in J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyReport {
    /// Kinetic energy of the grains (J).
    pub kinetic_grains_j: f64,
    /// Kinetic energy of the container, translation and rotation (J); 0 under a drive.
    pub kinetic_container_j: f64,
    /// Potential energy in true gravity, m g y (J).
    pub potential_j: f64,
    /// Elastic energy in contact springs (J).
    pub spring_j: f64,
    /// Dissipated, by where and how.
    pub dissipated: Dissipated,
    /// Work done on the absorber by the frame's acceleration (J).
    pub work_frame_j: f64,
    /// Work done by a prescribed drive (J).
    pub work_drive_j: f64,
    /// E_kin + E_pot + E_spring + E_diss - W_in - E_start (J).
    pub balance_residual_j: f64,
    /// |residual| over max(dissipated, |W_in|, peak kinetic energy) (-).
    pub balance_rel_error: f64,
}

/// Dissipated energy split (J).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Dissipated {
    /// Normal dashpot, grain-grain (J).
    pub normal_grain_grain_j: f64,
    /// Tangential dashpot and sliding friction, grain-grain (J).
    pub tangential_grain_grain_j: f64,
    /// Rolling resistance, grain-grain (J).
    pub rolling_grain_grain_j: f64,
    /// Normal dashpot, grain-wall (J).
    pub normal_grain_wall_j: f64,
    /// Tangential, grain-wall (J).
    pub tangential_grain_wall_j: f64,
    /// Rolling resistance, grain-wall (J).
    pub rolling_grain_wall_j: f64,
    /// Container on track rolling loss (J).
    pub track_j: f64,
    /// Sum of all (J).
    pub total_j: f64,
}

/// How the charge settled at start-up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SettleReport {
    /// Simulated settling time (s).
    pub time_s: f64,
    /// DEM steps taken.
    pub steps: u64,
    /// Largest grain speed when settling stopped (m/s).
    pub max_speed_m_s: f64,
    /// RMS grain speed when settling stopped (m/s).
    pub rms_speed_m_s: f64,
    /// Reached the speed criterion (false: stopped at settle_max_s).
    pub settled: bool,
    /// Wall time of settling (s).
    pub wall_time_s: f64,
}

/// Prescribed spin state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Drive {
    target: f64,
    rate: f64,
}

/// The DEM solver that carries the charge: the one line a second backend (any
/// [`Backend`](crate::dem::Backend)) changes. The absorber reaches it only through that trait.
pub type Bed = Dem<LinearSpringDashpot>;

/// Everything that evolves: the snapshot is a copy of this.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    /// Simulated time since the end of settling (s).
    pub time_s: f64,
    /// Arc length of the container centre (m).
    pub s: f64,
    /// Its rate (m/s).
    pub s_dot: f64,
    /// Container spin (rad/s).
    pub spin: f64,
    /// Container angle about +z relative to the track frame since the end of settling, the
    /// integral of the spin (rad): the container frame of the dissipation maps.
    pub angle: f64,
    drive: Option<Drive>,
    /// Tilt of the track frame (rad) and its rate (rad/s) at the end of the last step.
    pub tilt: [f64; 2],
    /// The charge.
    pub dem: Bed,
    /// Energy books.
    pub books: Books,
}

/// A saved absorber state, restorable bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Snapshot {
    config: AbsorberConfig,
    state: State,
}

impl Snapshot {
    /// Serialises to compact bytes: the configuration as JSON text (it has tagged enums), then
    /// the state in postcard's binary format (floats bit for bit).
    pub fn to_bytes(&self) -> Vec<u8> {
        let cfg = serde_json::to_string(&self.config).expect("configuration serialises");
        postcard::to_stdvec(&(cfg, &self.state)).expect("snapshot serialises")
    }
    /// Serialises the evolving state alone (no configuration), e.g. to compare two runs.
    pub fn state_bytes(&self) -> Vec<u8> {
        self.state.to_bytes()
    }
    /// Reads bytes written by `to_bytes`; trailing bytes are refused.
    pub fn from_bytes(b: &[u8]) -> SimResult<Self> {
        let bad = SimError::State;
        let ((cfg, state), rest): ((String, State), _) =
            postcard::take_from_bytes(b).map_err(|e| bad(e.to_string()))?;
        if !rest.is_empty() {
            return Err(bad(format!("{} trailing bytes", rest.len())));
        }
        let config = serde_json::from_str(&cfg).map_err(|e| bad(e.to_string()))?;
        Ok(Snapshot { config, state })
    }
}

impl State {
    /// The state in postcard's compact binary format (floats bit for bit).
    pub fn to_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("state serialises")
    }
}

/// Fixed quantities derived from the configuration.
#[derive(Clone, Debug)]
struct Params {
    m_c: f64,
    m_eff: f64,
    r_o: f64,
    c_roll: f64,
    scale: f64,
    dt: f64,
    track: Track,
    /// The mounting point O in track coordinates (m): the track's lowest point is at
    /// (0, h_t) above O, and the track coordinates have their origin there.
    origin: V3,
    /// Container polar moment I_c (kg m^2).
    i_c: f64,
}

/// The granular absorber.
pub struct Absorber {
    cfg: AbsorberConfig,
    p: Params,
    st: State,
    pool: Option<Arc<rayon::ThreadPool>>,
    settle: SettleReport,
}

impl Absorber {
    /// Validates the configuration, places the charge and settles it at rest in the container
    /// held at its initial position.
    pub fn new(cfg: &AbsorberConfig) -> SimResult<Self> {
        Self::with_progress(cfg, &mut |_| {})
    }

    /// As [`Absorber::new`], calling `progress` every few thousand settling steps.
    pub fn with_progress(
        cfg: &AbsorberConfig,
        progress: &mut (dyn FnMut(&SettleReport) + Send),
    ) -> SimResult<Self> {
        cfg.validate()?;
        let pool = make_pool(cfg.solver.threads)?;
        let mut run = || Self::build(cfg, pool.clone(), progress);
        match &pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    fn build(
        cfg: &AbsorberConfig,
        pool: Option<Arc<rayon::ThreadPool>>,
        progress: &mut (dyn FnMut(&SettleReport) + Send),
    ) -> SimResult<Self> {
        let track = Track::new(&cfg.track, cfg.container.outer_radius_m);
        let tilt = cfg.initial.tilt_rad;
        let s0 = track.rest_start(cfg.initial.angle_rad, tilt);
        let centre = track.at(s0).c;
        let mut grains = charge::place(cfg, centre)?;
        if tilt != 0.0 {
            // Poured level in the world, not in the tilted frame: the bed placed below the
            // centre is turned about the axis to lie below it along the turned gravity.
            let (sn, cs) = (-tilt).sin_cos();
            for p in &mut grains.pos {
                let r = *p - centre;
                *p = centre + V3::new(cs * r.x - sn * r.y, sn * r.x + cs * r.y, r.z);
            }
        }
        let dem = Bed::build(grains, dem_setup(cfg));
        let st = State {
            time_s: 0.0,
            s: s0,
            s_dot: 0.0,
            spin: 0.0,
            angle: 0.0,
            drive: drive(cfg),
            tilt: [tilt, 0.0],
            dem,
            books: Books::default(),
        };
        let mut a = Absorber {
            cfg: cfg.clone(),
            p: params(cfg, track, &st.dem),
            st,
            pool,
            settle: SettleReport::default(),
        };
        a.settle_charge(centre, progress)?;
        if a.st.drive.is_none() {
            a.st.s_dot = cfg.initial.speed_m_s;
            a.st.spin = -a.st.s_dot / a.p.r_o;
        }
        a.open_books();
        Ok(a)
    }

    /// An absorber of configuration `cfg` in the saved state `st` (of an absorber of the same
    /// configuration, thread count aside), without placing or settling: what a restore into a
    /// fresh instance needs. A state that does not fit the configuration is refused.
    pub fn from_state(cfg: &AbsorberConfig, st: State) -> SimResult<Self> {
        cfg.validate()?;
        check_state(cfg, &st)?;
        let track = Track::new(&cfg.track, cfg.container.outer_radius_m);
        Ok(Absorber {
            cfg: cfg.clone(),
            p: params(cfg, track, &st.dem),
            st,
            pool: make_pool(cfg.solver.threads)?,
            settle: SettleReport::default(),
        })
    }

    /// An absorber of configuration `cfg` in the state of the snapshot `s`, as
    /// [`Self::from_state`]: to go on from a checkpoint in a new process, on its own thread
    /// count.
    pub fn from_snapshot(cfg: &AbsorberConfig, s: &Snapshot) -> SimResult<Self> {
        Self::from_state(cfg, s.state.clone())
    }

    fn settle_charge(
        &mut self,
        centre: V3,
        progress: &mut (dyn FnMut(&SettleReport) + Send),
    ) -> SimResult<()> {
        let t0 = std::time::Instant::now();
        // The settle is not booked and its path is not a result: it steps at a fifth of the
        // shortest contact time (the run's step when that is longer), which the explicit
        // spring-dashpot takes stably, and reaches rest in a quarter of the run step's steps.
        let dt = self
            .st
            .dem
            .auto_dt(SETTLE_DT_FRACTION)
            .map_or(self.p.dt, |d| d.max(self.p.dt));
        // At rest on a floor tilted by theta_0 the charge feels gravity turned into the track
        // frame, R(-theta_0) g.
        let at_rest = FrameState {
            theta: self.st.tilt[0],
            ..FrameState::default()
        };
        let env = StepEnv {
            drag: SETTLE_DRAG,
            gravity: at_rest.uniform(),
            ..StepEnv::held(centre, 0.0, dt)
        };
        let max_steps = (self.cfg.solver.settle_max_s / dt).ceil() as u64;
        let vtol = self.cfg.solver.settle_speed_m_s;
        let mut rep = SettleReport::default();
        let mut last = StepTotals::default();
        if !self.st.dem.grains().is_empty() {
            loop {
                last = self.st.dem.step(&env);
                rep.steps += 1;
                if rep.steps % 50 == 0 || rep.steps >= max_steps {
                    let g = self.st.dem.grains();
                    let v2: Vec<f64> = g.vel.iter().map(|v| v.norm_squared()).collect();
                    rep.max_speed_m_s = v2.iter().cloned().fold(0.0, f64::max).sqrt();
                    rep.rms_speed_m_s = (v2.iter().sum::<f64>() / v2.len() as f64).sqrt();
                    if !rep.max_speed_m_s.is_finite() {
                        return Err(SimError::Diverged {
                            time_s: 0.0,
                            detail:
                                "charge settling produced non-finite velocities; lower solver.dt_s"
                                    .into(),
                        });
                    }
                    // RMS, not maximum: a few rattlers on the free surface would hold the
                    // whole charge for long; they are stopped with the rest below.
                    if rep.rms_speed_m_s < vtol {
                        rep.settled = true;
                        break;
                    }
                    if rep.steps >= max_steps {
                        break;
                    }
                    if rep.steps % 5000 == 0 {
                        rep.time_s = rep.steps as f64 * dt;
                        progress(&rep);
                    }
                }
            }
        }
        rep.time_s = rep.steps as f64 * dt;
        rep.wall_time_s = t0.elapsed().as_secs_f64();
        self.st.dem.stop_all();
        let sc = self.p.scale;
        self.st.books.spring_grain_grain = scaled(&last.grain_grain.spring, sc);
        self.st.books.spring_grain_wall = scaled(&last.grain_wall.spring, sc);
        self.settle = rep;
        Ok(())
    }

    fn open_books(&mut self) {
        let b = &self.st.books;
        self.st.books = Books {
            spring_grain_grain: b.spring_grain_grain,
            spring_grain_wall: b.spring_grain_wall,
            ..Books::default()
        };
        let e = self.energy_parts();
        self.st.books.energy_start = e.0 + e.1 + e.2 + e.3;
        self.st.books.kinetic_peak = e.0 + e.1;
    }

    /// (kinetic grains, kinetic container, potential, spring) in J.
    fn energy_parts(&self) -> (f64, f64, f64, f64) {
        let sc = self.p.scale;
        let g = V3::new(0.0, -G, 0.0);
        let ke_g = sc * self.st.dem.kinetic_energy();
        let mut pe = sc * self.st.dem.potential_energy(g);
        let mut ke_c = 0.0;
        if self.st.drive.is_none() {
            ke_c = 0.5 * self.p.m_eff * self.st.s_dot * self.st.s_dot;
            pe += self.p.m_c * G * self.p.track.at(self.st.s).c.y;
        }
        let spring = self.st.books.spring_total();
        (ke_g, ke_c, pe, spring)
    }

    /// Energy books now (docs/model.md section 7).
    pub fn energy(&self) -> EnergyReport {
        let (ke_g, ke_c, pe, spring) = self.energy_parts();
        let b = &self.st.books;
        let d = Dissipated {
            normal_grain_grain_j: b.grain_grain.normal,
            tangential_grain_grain_j: b.grain_grain.tangential,
            rolling_grain_grain_j: b.grain_grain.rolling,
            normal_grain_wall_j: b.grain_wall.normal,
            tangential_grain_wall_j: b.grain_wall.tangential,
            rolling_grain_wall_j: b.grain_wall.rolling,
            track_j: b.track,
            total_j: b.dissipated(),
        };
        let w_in = b.work_frame + b.work_drive;
        let residual = ke_g + ke_c + pe + spring + d.total_j - w_in - b.energy_start;
        let scale = d.total_j.max(w_in.abs()).max(b.kinetic_peak).max(1e-300);
        EnergyReport {
            kinetic_grains_j: ke_g,
            kinetic_container_j: ke_c,
            potential_j: pe,
            spring_j: spring,
            dissipated: d,
            work_frame_j: b.work_frame,
            work_drive_j: b.work_drive,
            balance_residual_j: residual,
            balance_rel_error: residual.abs() / scale,
        }
    }

    /// The configuration this absorber was built from.
    pub fn config(&self) -> &AbsorberConfig {
        &self.cfg
    }
    /// DEM time step (s).
    pub fn dem_dt(&self) -> f64 {
        self.p.dt
    }
    /// Number of simulated grains.
    pub fn particles(&self) -> usize {
        self.st.dem.grains().len()
    }
    /// Mass of the charge in the whole container (kg).
    pub fn charge_mass(&self) -> f64 {
        self.p.scale * self.st.dem.mass()
    }
    /// Total absorber mass m_tot = m_c + charge (kg).
    pub fn total_mass(&self) -> f64 {
        self.p.m_c + self.charge_mass()
    }
    /// Effective rolling mass of the container m_eff = m_c + I_c / R_o^2 (kg).
    pub fn effective_mass(&self) -> f64 {
        self.p.m_eff
    }
    /// The centre path.
    pub fn track(&self) -> &Track {
        &self.p.track
    }
    /// Small-amplitude frequency of the container alone on a circular track, rolling inertia
    /// included: sqrt(m_c g / (m_eff L)) / 2 pi (Hz). None on other tracks.
    pub fn container_frequency_hz(&self) -> Option<f64> {
        container_frequency(&self.cfg)
    }
    /// How the charge settled.
    pub fn settle_report(&self) -> SettleReport {
        self.settle
    }
    /// DEM steps taken since construction (settling included).
    pub fn dem_steps(&self) -> u64 {
        self.st.dem.counters().steps
    }
    /// A superquadric charge's narrow-phase counts since the start (zero for spheres).
    pub fn midway_counts(&self) -> crate::dem::MidwayCounts {
        self.st.dem.counters().midway
    }
    /// Simulated time since the end of settling (s).
    pub fn time(&self) -> f64 {
        self.st.time_s
    }
    /// Read access to the state (grains, container, books).
    pub fn state(&self) -> &State {
        &self.st
    }
    /// Mean spin of the charge about the container axis (rad/s): its angular momentum over its
    /// moment of inertia about the axis.
    pub fn charge_spin(&self) -> f64 {
        let c = self.p.track.at(self.st.s).c;
        let (l, j) = self.st.dem.axial_spin(c);
        if j > 0.0 { l / j } else { 0.0 }
    }

    /// Centre of mass of the charge relative to the container's axis, in the track frame (m).
    pub fn charge_centroid(&self) -> V3 {
        let m = self.st.dem.mass();
        if m <= 0.0 {
            return V3::zeros();
        }
        self.st.dem.mass_moment() / m - self.p.track.at(self.st.s).c
    }

    /// The spin a prescribed drive is heading for (rad/s); None when the container rolls.
    pub fn drive_target(&self) -> Option<f64> {
        self.st.drive.map(|d| d.target)
    }

    /// Under a prescribed spin, ramps linearly to `spin_rad_s` over `ramp_s` (s).
    pub fn set_spin(&mut self, spin_rad_s: f64, ramp_s: f64) -> SimResult<()> {
        check_input("spin_rad_s", spin_rad_s, 1e4, "finite, |spin| <= 1e4 rad/s")?;
        match &mut self.st.drive {
            Some(d) => {
                d.target = spin_rad_s;
                d.rate = if ramp_s > 0.0 {
                    (spin_rad_s - self.st.spin).abs() / ramp_s
                } else {
                    f64::INFINITY
                };
                Ok(())
            }
            None => Err(ConfigError::new(
                "motion.kind",
                "rolling",
                "set_spin needs motion.kind = \"spin\"",
            )
            .into()),
        }
    }

    /// Saves the whole state.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            config: self.cfg.clone(),
            state: self.st.clone(),
        }
    }

    /// Restores a state saved by `snapshot` from an absorber of the same configuration.
    pub fn restore(&mut self, s: &Snapshot) -> SimResult<()> {
        // The thread count changes no result, so a state may move between thread counts.
        let mut theirs = s.config.clone();
        theirs.solver.threads = self.cfg.solver.threads;
        if theirs != self.cfg {
            return Err(ConfigError::new(
                "snapshot",
                "other configuration",
                "must come from an absorber with the same configuration",
            )
            .into());
        }
        self.restore_state(s.state.clone())
    }

    /// Restores an evolving state saved from an absorber of the same configuration; one that
    /// does not fit it (other grains, laws or walls, broken neighbour list) is refused and
    /// nothing changes.
    pub fn restore_state(&mut self, st: State) -> SimResult<()> {
        check_state(&self.cfg, &st)?;
        self.st = st;
        Ok(())
    }

    /// Momentum of container and charge relative to axes that move with O without turning, in
    /// the fixed axes, with the frame as it was at the end of the last step (kg m/s).
    pub fn momentum(&self) -> V3 {
        self.momenta(&self.last_frame()).0
    }

    /// The force (fixed axes, N) and the moment about O (N m) of the absorber at rest in the
    /// track frame, on a floor at tilt `theta` (rad) that accelerates at `a` (m/s^2) without
    /// turning: its weight and pseudo-force m_tot (g - a) through its centre of mass.
    pub fn resting_load(&self, a: V3, theta: f64) -> (V3, f64) {
        let m = self.total_mass();
        let f = V3::new(-m * a.x, -m * (G + a.y), 0.0);
        let frame = FrameState {
            theta,
            ..FrameState::default()
        };
        let (c, _, _) = self.container_motion();
        let r = frame.to_fixed(self.mass_moment(self.st.dem.mass_moment(), c)) / m;
        (f, r.x * f.y - r.y * f.x)
    }

    /// The absorber frozen into one rigid body, as the floor's sway x and tilt theta would
    /// carry it on a floor at tilt `theta` (rad): [[m, -m y], [-m y, J_O]] with m its mass, y
    /// the height of its centre of mass above O in fixed axes and J_O its rotary inertia about
    /// O (kg, kg m, kg m^2). The rolling container and its loose charge resist a sudden floor
    /// motion with less than this, never more: the coupling's added-inertia partition uses it.
    pub fn rigid_inertia(&self, theta: f64) -> [[f64; 2]; 2] {
        let (p, st) = (&self.p, &self.st);
        let m = self.total_mass();
        let frame = FrameState {
            theta,
            ..FrameState::default()
        };
        let (c, _, _) = self.container_motion();
        let y = frame.to_fixed(self.mass_moment(st.dem.mass_moment(), c)).y / m;
        let (_, j) = st.dem.axial_spin(p.origin);
        let d = c - p.origin;
        let j_o = p.scale * j + p.m_c * (d.x * d.x + d.y * d.y) + p.i_c;
        [[m, -m * y], [-m * y, j_o]]
    }

    /// Angular momentum about O, as [`Absorber::momentum`] (kg m^2/s).
    pub fn angular_momentum(&self) -> f64 {
        self.momenta(&self.last_frame()).1
    }

    /// The frame's tilt and rate as they were at the end of the last step.
    fn last_frame(&self) -> FrameState {
        FrameState {
            theta: self.st.tilt[0],
            rate: self.st.tilt[1],
            ..FrameState::default()
        }
    }

    /// The container's centre, velocity and spin in the track frame.
    fn container_motion(&self) -> (V3, V3, f64) {
        let pp = self.p.track.at(self.st.s);
        match self.st.drive {
            None => (pp.c, pp.t * self.st.s_dot, -self.st.s_dot / self.p.r_o),
            Some(_) => (pp.c, V3::zeros(), self.st.spin),
        }
    }

    /// Momentum P' and angular momentum H'_z about O of container and charge, relative to axes
    /// that move with O without turning, in the fixed axes, with the frame at tilt `f.theta`
    /// turning at `f.rate` (kg m/s, kg m^2/s). The frame velocity of a body at r is
    /// v + rate e_z x (r - O); spins count relative to the fixed axes.
    fn momenta(&self, f: &FrameState) -> (V3, f64) {
        let (p, st, sc) = (&self.p, &self.st, self.p.scale);
        let (c, v_c, spin_c) = self.container_motion();
        let mut mom = st.dem.momentum() * sc;
        if st.drive.is_none() {
            mom += self.p.track.at(st.s).t * (p.m_c * st.s_dot);
        }
        let (l, j) = st.dem.axial_spin(p.origin);
        let d = c - p.origin;
        let mut h = sc * l + p.m_c * (d.x * v_c.y - d.y * v_c.x) + p.i_c * spin_c;
        if f.rate != 0.0 {
            let mm = self.mass_moment(st.dem.mass_moment(), c);
            mom += V3::new(-mm.y, mm.x, 0.0) * f.rate;
            h += f.rate * (sc * j + p.m_c * (d.x * d.x + d.y * d.y) + p.i_c);
        }
        (f.to_fixed(mom), h)
    }

    /// First mass moment about O of charge (grain sum `grains`, kg m, simulated slice) and
    /// container (centre `c`), in the track frame (kg m).
    fn mass_moment(&self, grains: V3, c: V3) -> V3 {
        let p = &self.p;
        let m_g = p.scale * self.st.dem.mass();
        grains * p.scale - p.origin * m_g + (c - p.origin) * p.m_c
    }

    /// Advances one communication step of `dt` (s) under `input`.
    pub fn step(&mut self, dt: f64, input: &Input) -> SimResult<Output> {
        if !(dt.is_finite() && dt > 0.0 && dt <= 10.0) {
            return Err(SimError::Input {
                name: "dt",
                value: dt,
                allowed: "finite, in (0, 10] s",
            });
        }
        check_input("a_x", input.a_x, 1e3, "finite, |a| <= 1000 m/s^2")?;
        check_input("a_y", input.a_y, 1e3, "finite, |a| <= 1000 m/s^2")?;
        check_input("da_x", input.da_x, 1e6, "finite, |da/dt| <= 1e6 m/s^3")?;
        check_input("da_y", input.da_y, 1e6, "finite, |da/dt| <= 1e6 m/s^3")?;
        check_input("theta", input.theta, MAX_TILT_RAD, "finite, |theta| <= 0.5 rad")?;
        check_input("theta_dot", input.theta_dot, 100.0, "finite, |theta_dot| <= 100 rad/s")?;
        check_input(
            "theta_ddot",
            input.theta_ddot,
            1e4,
            "finite, |theta_ddot| <= 1e4 rad/s^2",
        )?;
        check_input(
            "dtheta_ddot",
            input.dtheta_ddot,
            1e7,
            "finite, |d theta_ddot/dt| <= 1e7 rad/s^3",
        )?;
        let end = input.at(dt);
        if end.theta.abs() > MAX_TILT_RAD || !end.theta.is_finite() {
            return Err(SimError::Input {
                name: "theta",
                value: end.theta,
                allowed: "|theta| <= 0.5 rad over the whole step (theta + theta_dot dt + ...)",
            });
        }
        let pool = self.pool.clone();
        match pool {
            Some(p) => p.install(|| self.step_inner(dt, input)),
            None => self.step_inner(dt, input),
        }
    }

    fn step_inner(&mut self, dt: f64, input: &Input) -> SimResult<Output> {
        let n = ((dt / self.p.dt) * (1.0 - 1e-12)).ceil().max(1.0) as u64;
        let h = dt / n as f64;
        let (p0, h0) = self.momenta(&input.at(0.0));
        let d0 = self.st.books.dissipated();
        let mut a_int = V3::zeros();
        let mut f_inst = V3::zeros();
        // Integral of the moment of gravity and O's pseudo-force, r_cm x m_tot (g - a) (N m s).
        let mut m_int = 0.0;
        let (mut wall, mut nbrs) = (0usize, 0usize);
        let g = V3::new(0.0, -G, 0.0);
        for k in 0..n {
            let fm = input.at((k as f64 + 0.5) * h);
            let (f, tot, mm) = self.substep(h, &fm);
            a_int += fm.a * h;
            f_inst += f;
            let r = fm.to_fixed(mm);
            let w = g - fm.a;
            m_int += (r.x * w.y - r.y * w.x) * h;
            wall += tot.wall_contacts;
            nbrs += tot.gg_contacts;
        }
        let end = input.at(dt);
        self.st.tilt = [end.theta, end.rate];
        let (p1, h1) = self.momenta(&end);
        let m_tot = self.total_mass();
        let g_mean = g - a_int / dt;
        let f = g_mean * m_tot - (p1 - p0) / dt;
        let m_z = m_int / dt - (h1 - h0) / dt;
        f_inst /= n as f64;
        let finite = f.iter().all(|x| x.is_finite()) && m_z.is_finite();
        if !(finite && self.st.s.is_finite() && self.st.s_dot.is_finite()) {
            return Err(SimError::Diverged {
                time_s: self.st.time_s,
                detail: "non-finite force or container state; lower solver.dt_s or the input"
                    .into(),
            });
        }
        let ng = self.particles().max(1) as f64;
        let pp = self.p.track.at(self.st.s);
        let d1 = self.st.books.dissipated();
        Ok(Output {
            time_s: self.st.time_s,
            f_x_n: f.x,
            f_y_n: f.y,
            f_x_inst_n: f_inst.x,
            f_y_inst_n: f_inst.y,
            track_position_m: self.st.s,
            track_speed_m_s: self.st.s_dot,
            track_angle_rad: pp.t.y.atan2(pp.t.x),
            spin_rad_s: self.st.spin,
            charge_kinetic_j: self.p.scale * self.st.dem.kinetic_energy(),
            dissipated_j: d1,
            dissipation_w: (d1 - d0) / dt,
            wall_contact_fraction: wall as f64 / (n as f64 * ng),
            mean_neighbours: 2.0 * nbrs as f64 / (n as f64 * ng),
            momentum_x: p1.x,
            momentum_y: p1.y,
            m_z_n_m: m_z,
            angular_momentum_z: h1,
        })
    }

    /// One DEM sub-step of `h` (s) with the frame's motion `fm` at its midpoint. Returns the
    /// container-balance force on the structure in the fixed axes (N), the DEM totals and the
    /// first mass moment about O of the whole absorber at the midpoint, in the track frame
    /// (kg m).
    fn substep(&mut self, h: f64, fm: &FrameState) -> (V3, StepTotals, V3) {
        // The frame's uniform part (O's acceleration and the turned part of gravity) and its
        // rotation about O: Euler, centrifugal and Coriolis terms.
        let frame = SubFrame {
            fa: fm.frame_accel(),
            rot: FrameRotation {
                rate: fm.rate,
                accel: fm.accel,
                origin: self.p.origin,
            },
        };
        let half = 0.5 * h;
        let (p, st) = (&self.p, &mut self.st);
        if st.drive.is_none() {
            st.s += st.s_dot * half;
        }
        let pp = p.track.at(st.s);
        let tot = st.dem.step(&StepEnv {
            gravity: V3::new(0.0, -G, 0.0),
            frame_accel: frame.fa,
            rotation: frame.rot,
            wall: wall_motion(p, st, &pp),
            dt: h,
            drag: 0.0,
        });
        let load = WallLoad::of(&tot, p.scale);
        let spin0 = st.spin;
        let (f, wall_damp) = match st.drive {
            None => roll_container(p, st, &pp, &load, &frame, h),
            Some(d) => drive_container(p, st, d, &load, &frame, &pp, h),
        };
        st.angle += 0.5 * (spin0 + st.spin) * h;
        book_contacts(&mut st.books, &tot, p.scale, wall_damp);
        st.time_s += h;
        let ke = p.scale * tot.kinetic
            + if st.drive.is_none() {
                0.5 * p.m_eff * st.s_dot * st.s_dot
            } else {
                0.0
            };
        st.books.kinetic_peak = st.books.kinetic_peak.max(ke);
        let mm = self.mass_moment(tot.mass_moment, pp.c);
        (fm.to_fixed(f), tot, mm)
    }
}


/// The frame as one DEM sub-step sees it: the uniform acceleration the DEM takes (gravity
/// less the turned gravity and O's acceleration) and the rotation about O.
struct SubFrame {
    fa: V3,
    rot: FrameRotation,
}

impl SubFrame {
    /// Per unit mass on the container centre: gravity with the frame's uniform part (m/s^2).
    fn g_c(&self) -> V3 {
        V3::new(0.0, -G, 0.0) - self.fa
    }
}

/// The DEM's walls: the container at the sub-step's midpoint, rolling or driven.
fn wall_motion(p: &Params, st: &State, pp: &PathPoint) -> WallMotion {
    match st.drive {
        None => WallMotion {
            centre: pp.c,
            velocity: pp.t * st.s_dot,
            spin: -st.s_dot / p.r_o,
        },
        Some(_) => WallMotion {
            centre: pp.c,
            velocity: V3::zeros(),
            spin: st.spin,
        },
    }
}

/// What the grains did to the container over a sub-step, scaled to the whole length: force
/// and z torque about its centre (N, N m), and their dashpot parts, normal and tangential,
/// and the rolling dashpots' torque.
struct WallLoad {
    force: V3,
    torque: f64,
    damp_force: [V3; 2],
    damp_torque: [f64; 2],
    damp_rolling_torque: f64,
}

impl WallLoad {
    fn of(tot: &StepTotals, sc: f64) -> Self {
        WallLoad {
            force: tot.wall_force * sc,
            torque: tot.wall_torque_z * sc,
            damp_force: [
                tot.wall_damp_force.normal * sc,
                tot.wall_damp_force.tangential * sc,
            ],
            damp_torque: [
                tot.wall_damp_torque_z.normal * sc,
                tot.wall_damp_torque_z.tangential * sc,
            ],
            damp_rolling_torque: tot.wall_damp_rolling_torque_z * sc,
        }
    }
}

/// The rolling container's kick over a sub-step of `h` (s) under the grains' load, the frame
/// and the track loss (docs/model.md section 4), with the frame's work and the track loss
/// booked. Returns the container's balance m_c g_T + F_p - m_c a_c in the track frame (N) and
/// the work of the dashpots on the wall side, normal, tangential, rolling (J).
fn roll_container(
    p: &Params,
    st: &mut State,
    pp: &PathPoint,
    load: &WallLoad,
    frame: &SubFrame,
    h: f64,
) -> (V3, [f64; 3]) {
    let (rot, g_c) = (&frame.rot, frame.g_c());
    let turning = rot.is_turning();
    // The frame's work terms per unit mass (Coriolis is normal to the path and does none).
    let mut excess = -frame.fa;
    if turning {
        excess += rot.at(pp.c);
    }
    let mut q = p.m_c * g_c.dot(&pp.t) + load.force.dot(&pp.t) - load.torque / p.r_o
        - p.c_roll * st.s_dot;
    if turning {
        q += p.m_c * rot.at(pp.c).dot(&pp.t) + p.i_c * rot.accel / p.r_o;
    }
    let s_ddot = q / p.m_eff;
    let sd1 = st.s_dot + s_ddot * h;
    let sdm = 0.5 * (st.s_dot + sd1);
    let mut wall_damp = [0.0; 3];
    for k in 0..2 {
        wall_damp[k] = (load.damp_force[k].dot(&pp.t) - load.damp_torque[k] / p.r_o) * sdm * h;
    }
    wall_damp[2] = -load.damp_rolling_torque / p.r_o * sdm * h;
    let b = &mut st.books;
    b.work_frame += (p.m_c * excess.dot(&pp.t) + p.i_c * rot.accel / p.r_o) * sdm * h;
    b.track += p.c_roll * st.s_dot * sdm * h;
    let normal = V3::new(-pp.t.y, pp.t.x, 0.0);
    let a_c = pp.t * s_ddot + normal * (pp.kappa * sdm * sdm);
    let mut f = g_c * p.m_c + load.force - a_c * p.m_c;
    if turning {
        let coriolis = normal * (-2.0 * rot.rate * sdm);
        f += (rot.at(pp.c) + coriolis) * p.m_c;
    }
    st.s_dot = sd1;
    st.spin = -sd1 / p.r_o;
    let half = 0.5 * h;
    st.s += sd1 * half;
    (f, wall_damp)
}

/// The driven container's spin ramp over a sub-step of `h` (s), the drive's work booked.
/// Returns the container's balance in the track frame (N) and the wall-side dashpot work (J).
fn drive_container(
    p: &Params,
    st: &mut State,
    d: Drive,
    load: &WallLoad,
    frame: &SubFrame,
    pp: &PathPoint,
    h: f64,
) -> (V3, [f64; 3]) {
    let dmax = d.rate * h;
    let sp1 = if (d.target - st.spin).abs() <= dmax {
        d.target
    } else {
        st.spin + dmax.copysign(d.target - st.spin)
    };
    let spm = 0.5 * (st.spin + sp1);
    let mut wall_damp = [0.0; 3];
    for k in 0..2 {
        wall_damp[k] = load.damp_torque[k] * spm * h;
    }
    wall_damp[2] = load.damp_rolling_torque * spm * h;
    // The drive supplies whatever work the grains do against the moving wall.
    st.books.work_drive -= load.torque * spm * h;
    let mut f = frame.g_c() * p.m_c + load.force;
    if frame.rot.is_turning() {
        f += frame.rot.at(pp.c) * p.m_c;
    }
    st.spin = sp1;
    (f, wall_damp)
}

/// Books a sub-step's contact dissipation, scaled to the whole length, with `wall_damp` the
/// wall side's dashpot work (normal, tangential, rolling), the springs and the frame's work on
/// the grains (J).
fn book_contacts(b: &mut Books, tot: &StepTotals, sc: f64, wall_damp: [f64; 3]) {
    let (gg, gw) = (&tot.grain_grain, &tot.grain_wall);
    b.grain_grain.normal -= gg.damp_normal * sc;
    b.grain_grain.tangential += gg.loss.sliding * sc - gg.damp_tangential * sc;
    b.grain_grain.rolling += gg.loss.rolling * sc - gg.damp_rolling * sc;
    b.grain_wall.normal -= gw.damp_normal * sc + wall_damp[0];
    b.grain_wall.tangential += gw.loss.sliding * sc - gw.damp_tangential * sc - wall_damp[1];
    b.grain_wall.rolling += gw.loss.rolling * sc - gw.damp_rolling * sc - wall_damp[2];
    b.spring_grain_grain = scaled(&gg.spring, sc);
    b.spring_grain_wall = scaled(&gw.spring, sc);
    b.work_frame += tot.frame_work * sc;
}

/// Viscous drag on the grains while the charge settles at start-up (1/s): damps the pile's
/// rattling within a few tens of milliseconds. The settled state is a static equilibrium of
/// the contact law alone (drag vanishes at rest) and the energy books open after it.
const SETTLE_DRAG: f64 = 40.0;

/// The settling step as a fraction of the shortest contact time: omega dt = pi / 5, well
/// inside the explicit scheme's limit of 2 (tangential and rolling springs are no stiffer).
/// Its settle reaches the criterion in the same simulated time as one at t_c / 20.
const SETTLE_DT_FRACTION: f64 = 5.0;

fn check_input(name: &'static str, x: f64, max: f64, allowed: &'static str) -> SimResult<()> {
    if x.is_finite() && x.abs() <= max {
        Ok(())
    } else {
        Err(SimError::Input {
            name,
            value: x,
            allowed,
        })
    }
}

/// Spring energies of a step, scaled to the whole container, in the books' order (normal,
/// tangential, rolling).
/// Spring energies of the simulated slice scaled to the whole length (J).
fn scaled(s: &Springs, scale: f64) -> Springs {
    Springs {
        normal: s.normal * scale,
        tangential: s.tangential * scale,
        rolling: s.rolling * scale,
    }
}

/// The contact laws, walls, period and neighbour skin a configuration gives its DEM.
fn dem_setup(cfg: &AbsorberConfig) -> Setup<LinearSpringDashpot> {
    let m = &cfg.material;
    let k_t = m.k_t_ratio * m.k_n_n_m;
    let law_gg = LinearSpringDashpot::new(
        m.k_n_n_m,
        k_t,
        m.restitution,
        m.friction,
        m.rolling_friction,
    )
    .with_rolling_damping(m.rolling_damping);
    let law_gw = LinearSpringDashpot::new(
        m.k_n_n_m,
        k_t,
        m.wall_restitution.unwrap_or(m.restitution),
        m.wall_friction,
        m.rolling_friction,
    )
    .with_rolling_damping(m.rolling_damping);
    let walls = CylinderWalls {
        radius: cfg.container.inner_radius_m,
        length: charge::simulated_length(cfg),
    };
    let skin = cfg.solver.skin_fraction * cfg.charge.bounding_diameter_max();
    Setup {
        law_gg,
        law_gw,
        walls: Some(walls),
        period_z: cfg.charge.slice_length_m,
        skin,
    }
}

/// The prescribed spin of a drum configuration (None: the container rolls).
fn drive(cfg: &AbsorberConfig) -> Option<Drive> {
    match cfg.motion {
        MotionConfig::Rolling => None,
        MotionConfig::Spin { spin_rad_s, ramp_s } => Some(Drive {
            target: spin_rad_s,
            rate: if ramp_s > 0.0 {
                spin_rad_s.abs() / ramp_s
            } else {
                f64::INFINITY
            },
        }),
    }
}

/// The fixed quantities of `cfg` with the charge `dem` (its lightest pair sets the step).
fn params(cfg: &AbsorberConfig, track: Track, dem: &Bed) -> Params {
    let c = &cfg.container;
    let c_roll = track.rolling_loss;
    let dt = if cfg.solver.dt_s > 0.0 {
        cfg.solver.dt_s
    } else {
        dem.auto_dt(cfg.solver.dt_fraction)
            .unwrap_or(cfg.solver.empty_dt_s)
    };
    Params {
        m_c: c.mass_kg,
        m_eff: c.effective_mass(),
        r_o: c.outer_radius_m,
        c_roll,
        scale: c.length_m / charge::simulated_length(cfg),
        dt,
        track,
        origin: V3::new(0.0, -cfg.mount.track_height_m, 0.0),
        i_c: c.polar_moment(),
    }
}

/// Whether a saved state fits `cfg`: the same laws, walls, period and skin, the same kind of
/// grains (spheres or superquadrics), a drive exactly when the configuration prescribes one,
/// and a consistent grain set and neighbour list (so a foreign or corrupted state is refused
/// here rather than failing later).
fn check_state(cfg: &AbsorberConfig, st: &State) -> SimResult<()> {
    let bad = |why: String| -> SimError {
        ConfigError::new("state", "does not fit", format!("must come from an absorber of this configuration: {why}")).into()
    };
    // Before the solver's own check, whose skin would differ too but say less.
    if st.dem.grains().shapes.is_some() != (cfg.charge.superquadric == 1) {
        return Err(bad(
            "grains of another kind (spheres against superquadrics)".into(),
        ));
    }
    st.dem.fits(&dem_setup(cfg)).map_err(bad)?;
    if st.drive.is_some() != drive(cfg).is_some() {
        return Err(bad("other container motion".into()));
    }
    let finite = [st.time_s, st.s, st.s_dot, st.spin, st.angle].iter().all(|x| x.is_finite());
    if !finite {
        return Err(bad("non-finite container state".into()));
    }
    Ok(())
}

fn make_pool(threads: usize) -> SimResult<Option<Arc<rayon::ThreadPool>>> {
    if threads == 0 {
        return Ok(None);
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(|p| Some(Arc::new(p)))
        .map_err(|e| {
            ConfigError::new(
                "solver.threads",
                threads,
                format!("could not start the thread pool: {e}"),
            )
            .into()
        })
}

/// Small-amplitude frequency of the empty container on a circular track, rolling inertia
/// included: sqrt(m_c g / (m_eff L)) / 2 pi with L = R_t - R_o (Hz). None on other tracks.
pub fn container_frequency(cfg: &AbsorberConfig) -> Option<f64> {
    let c = &cfg.container;
    Track::new(&cfg.track, c.outer_radius_m).frequency_hz(c.mass_kg, c.effective_mass())
}

/// Helper for tests and tools: the contact time of the lightest grain pair under `cfg` (s).
pub fn contact_time(cfg: &AbsorberConfig) -> f64 {
    let law = dem_setup(cfg).law_gg;
    let m_min = charge::mean_grain_mass(
        cfg.charge.diameter_min_m,
        cfg.charge.diameter_min_m,
        cfg.charge.density_kg_m3,
    );
    let r_min = 0.5 * cfg.charge.diameter_min_m;
    law.contact_time(&crate::dem::contact::Collision::lightest(0.5 * m_min, 0.5 * r_min))
}

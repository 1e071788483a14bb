//! Discrete element method for spherical grains inside an analytic cylinder.
//!
//! One step is a script of named stages (position Verlet, "drift-kick-drift"):
//! 1. [`Dem::drift`]: half drift of positions, displacement check;
//! 2. neighbour list rebuild when a grain moved more than half the skin;
//! 3. pair stage: every listed pair once; a pair in contact writes its forces to a slot and its
//!    spring history to the lists of the block of grains that owns it;
//! 4. gather stage: each grain sums its slots in a fixed order, adds wall contacts and gravity,
//!    kicks its velocity and drifts the second half.
//!
//! Forces are evaluated once per step at the midpoint, so the work a force does over the step is
//! exactly F . (v_n + v_{n+1}) / 2 dt: the energy books close to rounding plus bounded terms.
//! All sums run over fixed blocks and are combined in block order, so results are bit-identical
//! for any thread count. This module knows nothing of containers on tracks, FMI or zenoh.
//! SI units throughout.

pub mod backend;
pub mod contact;
mod lanes;
mod cpu;
pub use cpu::kernels;
mod gather;
pub mod midway;
pub mod narrow;
pub mod neighbours;
mod pairs;
#[cfg(target_arch = "x86_64")]
mod avx;
mod powers;
pub mod report;
pub mod rotation;
pub mod shaped;
mod shaped_stages;
pub mod superquadric;
pub mod walls;

use crate::V3;
use contact::{Collision, ContactHistory, ContactLaw, Losses, Springs};
use neighbours::{BLOCK, NeighbourList};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
pub use backend::{Backend, Setup};
pub use report::GrainReport;
pub use shaped_stages::{MidwayCounts, MidwayStart};
pub use walls::{CylinderWalls, WallMotion};

/// Index of the normal part in per-kind arrays.
pub const NORMAL: usize = 0;
/// Index of the tangential (shear: dashpot plus sliding friction) part.
pub const TANGENTIAL: usize = 1;
/// Index of the rolling-resistance part.
pub const ROLLING: usize = 2;

/// Grain state, struct of arrays indexed by grain.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Grains {
    /// Centre positions (m).
    pub pos: Vec<V3>,
    /// Velocities (m/s).
    pub vel: Vec<V3>,
    /// Angular velocities (rad/s).
    pub omega: Vec<V3>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Masses (kg).
    pub mass: Vec<f64>,
    /// Moments of inertia 2/5 m R^2 (kg m^2).
    pub inertia: Vec<f64>,
    /// 1 / mass (1/kg), so the kick multiplies.
    pub inv_mass: Vec<f64>,
    /// 1 / inertia (1/(kg m^2)).
    pub inv_inertia: Vec<f64>,
    /// Superquadric grains: their shapes and rotation state; None for spheres. With shapes,
    /// `radius` is each grain's bounding radius, `inertia` the mean of its principal moments
    /// (the rotation itself uses the full tensor) and `omega` follows the rotation state.
    #[serde(default)]
    pub shapes: Option<shaped::GrainShapes>,
}

impl Grains {
    /// Solid spheres of `density` (kg/m^3) at rest at `pos` with radii `radius` (m).
    pub fn new(pos: Vec<V3>, radius: Vec<f64>, density: f64) -> Self {
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .collect();
        let inertia: Vec<f64> = mass
            .iter()
            .zip(&radius)
            .map(|(m, r)| 0.4 * m * r * r)
            .collect();
        let n = pos.len();
        let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        let inv_inertia = inertia.iter().map(|i| 1.0 / i).collect();
        Grains {
            pos,
            vel: vec![V3::zeros(); n],
            omega: vec![V3::zeros(); n],
            radius,
            mass,
            inertia,
            inv_mass,
            inv_inertia,
            shapes: None,
        }
    }

    /// Superquadric grains of solid density `density` (kg/m^3) at rest at `pos` (m) in
    /// orientations `q` (body to fixed axes).
    pub fn shaped(
        pos: Vec<V3>,
        shape: Vec<superquadric::Superquadric>,
        q: Vec<nalgebra::UnitQuaternion<f64>>,
        density: f64,
    ) -> Self {
        let shapes = shaped::GrainShapes::at_rest(shape, q, density);
        let n = pos.len();
        let mass: Vec<f64> = shapes.shape.iter().map(|s| density * s.volume()).collect();
        let inertia: Vec<f64> = shapes.principal.iter().map(|p| p.sum() / 3.0).collect();
        Grains {
            pos,
            vel: vec![V3::zeros(); n],
            omega: vec![V3::zeros(); n],
            radius: shapes.shape.iter().map(|s| s.bounding_radius()).collect(),
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: inertia.iter().map(|i| 1.0 / i).collect(),
            mass,
            inertia,
            shapes: Some(shapes),
        }
    }
    /// Number of grains.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are no grains.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// No slot: the pair is not in contact this step.
const NO_SLOT: u32 = u32::MAX;

/// Contact forces on one grain with their dissipative parts (the books need them): a grain's
/// sum over its own pairs (j > i), summed by the pair stage in pair order, to which the gather
/// adds the pairs that name it as partner; and, as a pair's slot, what one contact does to
/// its partner j, with the partner's torque arm applied in the pair stage (it has the
/// contact's geometry; a shape other than a sphere needs the same), subtracted in the gather.
#[derive(Clone, Copy, Debug, Default)]
struct ForceParts {
    /// Force (N); in a slot, the force on i (j gets minus it).
    f: V3,
    /// Torque about the grain's centre (N m); in a slot, minus the torque on j.
    tq: V3,
    /// Normal dashpot part of `f` (N).
    d_n: V3,
    /// Tangential dashpot part of `f` (N).
    d_t: V3,
    /// The tangential dashpot's part of `tq` (N m).
    d_tq: V3,
    /// Rolling dashpot part of `tq` (N m).
    d_r: V3,
}

impl std::ops::SubAssign<&ForceParts> for ForceParts {
    fn sub_assign(&mut self, s: &ForceParts) {
        self.f -= s.f;
        self.tq -= s.tq;
        self.d_n -= s.d_n;
        self.d_t -= s.d_t;
        self.d_tq -= s.d_tq;
        self.d_r -= s.d_r;
    }
}

/// A grain's sum over its own pairs.
type OwnSum = ForceParts;
/// What one contact does to the partner.
type Slot = ForceParts;

/// The rotation of the frame the grains are simulated in, about +z through `origin`
/// (docs/model.md section 2). In it a grain at r with velocity v feels, per unit mass, the
/// Euler, centrifugal and Coriolis terms -alpha e_z x (r - o) + omega^2 (r - o)_xy
/// - 2 omega e_z x v, and its spin (relative to the frame) the terms -alpha e_z - omega e_z x w.
/// Zero rate and acceleration (the default) is a frame that only translates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameRotation {
    /// Angular velocity omega of the frame about +z (rad/s), at the step's midpoint.
    pub rate: f64,
    /// Angular acceleration alpha of the frame about +z (rad/s^2), at the step's midpoint.
    pub accel: f64,
    /// A point of the rotation axis, in the frame's coordinates (m).
    pub origin: V3,
}

impl FrameRotation {
    /// True when the frame turns or starts to.
    pub fn is_turning(&self) -> bool {
        self.rate != 0.0 || self.accel != 0.0
    }

    /// The position-dependent pseudo-acceleration at r: Euler plus centrifugal (m/s^2).
    #[inline]
    pub fn at(&self, r: V3) -> V3 {
        let d = V3::new(r.x - self.origin.x, r.y - self.origin.y, 0.0);
        V3::new(self.accel * d.y, -self.accel * d.x, 0.0) + d * (self.rate * self.rate)
    }

    /// Kick in the turning frame: the velocity and spin after `dt` under the acceleration `acc`
    /// and angular acceleration `ang` of the true forces plus the uniform and position terms.
    /// The Coriolis term (and its spin counterpart) is taken at the step's mean velocity, solved
    /// exactly: it turns the velocity and does no work, as in the continuous equations.
    #[inline]
    fn kick(&self, v0: V3, w0: V3, acc: V3, ang: V3, dt: f64) -> (V3, V3) {
        // x1 + c e_z x x1 = b  =>  x1 = (b - c e_z x b) / (1 + c^2) in the plane.
        let turn = |x0: V3, d: V3, c: f64| {
            let b = x0 + d * dt - V3::new(-x0.y, x0.x, 0.0) * c;
            let k = 1.0 / (1.0 + c * c);
            V3::new((b.x + c * b.y) * k, (b.y - c * b.x) * k, b.z)
        };
        let c = self.rate * dt;
        let v1 = turn(v0, acc, c);
        let w1 = turn(w0, ang - V3::new(0.0, 0.0, self.accel), 0.5 * c);
        (v1, w1)
    }
}

/// What the walls and the frame do in one step.
#[derive(Clone, Copy, Debug)]
pub struct StepEnv {
    /// True gravity (m/s^2), e.g. (0, -9.81, 0).
    pub gravity: V3,
    /// Uniform acceleration of the frame (m/s^2) at the step's midpoint; grains feel
    /// gravity - this (a turned frame also puts the turned part of gravity here).
    pub frame_accel: V3,
    /// The frame's rotation (none by default).
    pub rotation: FrameRotation,
    /// Wall pose at the midpoint and wall velocity at the step start.
    pub wall: WallMotion,
    /// Step (s).
    pub dt: f64,
    /// Viscous drag rate on every grain, force -m drag v (1/s). Only the start-up settling
    /// uses it, to reach rest sooner; 0 in every run whose energy is booked.
    pub drag: f64,
}

impl StepEnv {
    /// True gravity (0, -g, 0), no frame acceleration, no drag; walls held at `centre` and
    /// spinning at `spin` (rad/s).
    pub fn held(centre: V3, spin: f64, dt: f64) -> Self {
        StepEnv {
            gravity: V3::new(0.0, -crate::G, 0.0),
            frame_accel: V3::zeros(),
            rotation: FrameRotation::default(),
            wall: WallMotion {
                centre,
                velocity: V3::zeros(),
                spin,
            },
            dt,
            drag: 0.0,
        }
    }

    /// No gravity, no frame motion, no drag, walls at rest at the origin: grains alone in
    /// free space over steps of `dt` (s).
    pub fn free(dt: f64) -> Self {
        StepEnv {
            gravity: V3::zeros(),
            frame_accel: V3::zeros(),
            rotation: FrameRotation::default(),
            wall: WallMotion::default(),
            dt,
            drag: 0.0,
        }
    }
}

/// Sums over one step, combined in a fixed order.
///
/// Dissipation is booked from the dissipative parts of the contact forces alone (dashpots,
/// and the energy the Coulomb and rolling caps take from the springs), independently of the
/// springs and of the velocity update, so that the energy balance is a real check.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct StepTotals {
    /// What the grain-grain contacts did.
    pub grain_grain: ContactBooks,
    /// What the grain-wall contacts did, grain side only (the wall's side is in the wall
    /// force and torque below).
    pub grain_wall: ContactBooks,
    /// Force of the grains on the walls (N).
    pub wall_force: V3,
    /// z torque of the grains on the walls about the wall axis (N m).
    pub wall_torque_z: f64,
    /// Normal and tangential dashpot parts of `wall_force` (N).
    pub wall_damp_force: NormalTangential<V3>,
    /// Normal and tangential dashpot parts of `wall_torque_z` (N m).
    pub wall_damp_torque_z: NormalTangential<f64>,
    /// Rolling dashpot part of `wall_torque_z` (N m).
    pub wall_damp_rolling_torque_z: f64,
    /// Work of the frame's pseudo-forces on the grains: -m a, and in a turning frame the Euler
    /// and centrifugal terms and the Euler torque (J). Coriolis does none.
    pub frame_work: f64,
    /// First mass moment sum m_i r_i of the grains at the step's midpoint (kg m).
    pub mass_moment: V3,
    /// Grains touching the cylindrical wall.
    pub wall_contacts: usize,
    /// Grain-grain contacts (pairs).
    pub gg_contacts: usize,
    /// Kinetic energy of the grains after the step (J).
    pub kinetic: f64,
    /// Midway iterations of a shaped charge's pairs (zero for spheres).
    #[serde(default)]
    pub midway: MidwayCounts,
}

/// What one family of contacts (grain-grain or grain-wall) did over one step.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct ContactBooks {
    /// Work of the normal dashpot forces on the grains (J, negative: dissipated).
    pub damp_normal: f64,
    /// Work of the tangential dashpot forces and their torques on the grains (J, negative).
    pub damp_tangential: f64,
    /// Work of the rolling dashpot torques on the grains (J, negative).
    #[serde(default)]
    pub damp_rolling: f64,
    /// Energy the sliding and rolling caps took from the springs (J, positive).
    pub loss: Losses,
    /// Elastic energy in the contact springs after the step (J).
    pub spring: Springs,
}

impl ContactBooks {
    fn add(&mut self, o: &ContactBooks) {
        self.damp_normal += o.damp_normal;
        self.damp_tangential += o.damp_tangential;
        self.damp_rolling += o.damp_rolling;
        self.loss.add(&o.loss);
        self.spring.add(&o.spring);
    }
}

/// A quantity split into its normal and tangential parts.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct NormalTangential<T> {
    /// Normal part.
    pub normal: T,
    /// Tangential part.
    pub tangential: T,
}

impl<T: std::ops::AddAssign + Copy> NormalTangential<T> {
    fn add(&mut self, o: &NormalTangential<T>) {
        self.normal += o.normal;
        self.tangential += o.tangential;
    }
}

impl StepTotals {
    fn add(&mut self, o: &StepTotals) {
        self.grain_grain.add(&o.grain_grain);
        self.grain_wall.add(&o.grain_wall);
        self.wall_damp_force.add(&o.wall_damp_force);
        self.wall_damp_torque_z.add(&o.wall_damp_torque_z);
        self.wall_force += o.wall_force;
        self.wall_torque_z += o.wall_torque_z;
        self.wall_damp_rolling_torque_z += o.wall_damp_rolling_torque_z;
        self.frame_work += o.frame_work;
        self.mass_moment += o.mass_moment;
        self.wall_contacts += o.wall_contacts;
        self.gg_contacts += o.gg_contacts;
        self.kinetic += o.kinetic;
        self.midway.add(&o.midway);
    }
}

/// Grains below which a stage runs on the calling thread: waking the pool costs more than
/// it saves. Blocks and their order are the same either way, so results do not change.
const PARALLEL_MIN_GRAINS: usize = 3 * BLOCK;

/// Nearest periodic image of a separation `dz` with period `l` (m), for |dz| < 1.5 l.
#[inline(always)]
pub(crate) fn min_image(dz: f64, l: f64) -> f64 {
    if dz > 0.5 * l {
        dz - l
    } else if dz < -0.5 * l {
        dz + l
    } else {
        dz
    }
}

fn parallel(n: usize) -> bool {
    n >= PARALLEL_MIN_GRAINS && rayon::current_num_threads() > 1
}

fn sum_totals(parts: &[StepTotals]) -> StepTotals {
    parts.iter().fold(StepTotals::default(), |mut a, t| {
        a.add(t);
        a
    })
}

/// Counters of the solver's work.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Steps taken.
    pub steps: u64,
    /// Neighbour list builds.
    pub rebuilds: u64,
    /// Grain-grain contacts summed over steps (for the contact share of listed pairs).
    pub contacts: u64,
    /// Listed pairs summed over steps.
    pub listed: u64,
    /// Midway iterations of a shaped charge, summed over steps; its `unconverged` pairs are
    /// the narrow phase's fallbacks, reported with every job's summary.
    #[serde(default)]
    pub midway: MidwayCounts,
    /// Wall time per stage: not state, so a snapshot does not carry it.
    #[serde(skip)]
    pub timers: StageTimers,
}

/// Wall time spent in each stage of the step (s).
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimers {
    /// Drift stage.
    pub drift_s: f64,
    /// Neighbour-list rebuilds.
    pub rebuild_s: f64,
    /// Pair stage.
    pub pair_s: f64,
    /// Gather stage.
    pub gather_s: f64,
}

/// The DEM solver: grains, contact laws, optional cylinder walls, neighbour list, histories.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "L: Serialize + serde::de::DeserializeOwned")]
pub struct Dem<L: ContactLaw> {
    /// Grain state.
    pub grains: Grains,
    law_gg: L,
    law_gw: L,
    walls: Option<CylinderWalls>,
    period_z: Option<f64>,
    skin: f64,
    list: NeighbourList,
    /// Spring histories of the pairs in contact at the last step, one list per block of grains
    /// in pair order: only a sixth of the listed pairs touch, and only they have a history.
    hist: Vec<Vec<ContactHistory>>,
    /// Index of each listed pair in its block's lists (`hist`, `slots`), or `NO_SLOT` where it
    /// was not in contact at the last step.
    slot_of: Vec<u32>,
    /// Wall-contact histories of the grains that touched a wall at the last step, one list per
    /// block of grains in grain order: a few per cent of the grains touch a wall, and a history
    /// for each grain would hold 152 B of every grain's memory.
    wall_hist: Vec<Vec<walls::WallHistory>>,
    /// Index of each grain's wall history in its block's list, or `NO_SLOT` where it touched
    /// no wall at the last step.
    wall_slot: Vec<u32>,
    /// The wall histories this step's gather writes (swapped with `wall_hist` after it).
    #[serde(skip)]
    wall_hist_next: Vec<Vec<walls::WallHistory>>,
    /// The forces of this step's contacts, in pair order, one list per block of grains.
    #[serde(skip)]
    slots: Vec<Vec<Slot>>,
    /// The histories this step's pair stage writes (swapped with `hist` after it).
    #[serde(skip)]
    hist_next: Vec<Vec<ContactHistory>>,
    /// Each grain's sum over its own pairs, as the pair stage writes it; the gather turns it
    /// into the grain's whole pair sum in place (scratch of one step).
    #[serde(skip)]
    own: Vec<OwnSum>,
    /// A shaped charge's midway starts and sums (empty for spheres).
    #[serde(default)]
    shaped: shaped_stages::ShapedLists,
    /// Solver counters.
    pub counters: Counters,
}

/// Empties a list that a stage refills each step, with room for `last` entries (the count of
/// the step before) and an eighth more, taken exactly: grown by doubling, a list would hold up
/// to twice what it uses.
#[inline(always)]
pub(super) fn refill<T>(v: &mut Vec<T>, last: usize) {
    v.clear();
    let want = last + last / 8 + 4;
    if v.capacity() < want {
        v.reserve_exact(want);
    }
}

/// Shrinks a list whose capacity is over 1.5 times its length (and 64 entries) to 1.25 times its
/// length: memory held back for a busier past is given back, at the cost of a regrowth in the
/// rare case the contacts come back.
pub(super) fn trim<T>(v: &mut Vec<T>) {
    if v.capacity() > v.len() + v.len() / 2 + 64 {
        v.shrink_to(v.len() + v.len() / 4 + 16);
    }
}

impl<L: ContactLaw> Dem<L> {
    /// A solver over `grains` with laws for grain-grain and grain-wall contacts, optional
    /// walls, optional period along z (m) and neighbour skin (m).
    pub fn new(
        grains: Grains,
        law_gg: L,
        law_gw: L,
        walls: Option<CylinderWalls>,
        period_z: Option<f64>,
        skin: f64,
    ) -> Self {
        let n = grains.len();
        let mut dem = Dem {
            grains,
            law_gg,
            law_gw,
            walls,
            period_z,
            skin,
            list: NeighbourList::default(),
            hist: Vec::new(),
            slot_of: Vec::new(),
            wall_hist: vec![Vec::new(); n.div_ceil(BLOCK)],
            wall_slot: vec![NO_SLOT; n],
            wall_hist_next: Vec::new(),
            slots: Vec::new(),
            hist_next: Vec::new(),
            own: Vec::new(),
            shaped: Default::default(),
            counters: Counters::default(),
        };
        let origin = walls.map(|_| V3::zeros()).unwrap_or_default();
        dem.rebuild(origin);
        dem
    }

    /// The grain-grain contact law.
    pub fn law(&self) -> &L {
        &self.law_gg
    }
    /// The grain-wall contact law.
    pub fn wall_law(&self) -> &L {
        &self.law_gw
    }
    /// The walls, if any.
    pub fn walls(&self) -> Option<CylinderWalls> {
        self.walls
    }
    /// Period along z (m), if periodic.
    pub fn period_z(&self) -> Option<f64> {
        self.period_z
    }
    /// Neighbour-list skin (m).
    pub fn skin(&self) -> f64 {
        self.skin
    }
    /// Sets the neighbour-list skin to `skin` (m, finite and > 0); the list is built anew at
    /// the next step. Only the cost changes: a pair in contact is inside any skin.
    pub fn set_skin(&mut self, skin: f64) {
        assert!(skin.is_finite() && skin > 0.0, "skin must be finite and positive, got {skin}");
        self.skin = skin;
        self.list.block_start.clear();
    }
    /// Checks that a deserialised solver is whole: every per-grain array as long as the grain
    /// count, positive finite radii and masses, and a neighbour list whose indices all point
    /// inside (a broken one would fail out of bounds in the next step). The reason on failure.
    pub fn check_consistent(&self) -> std::result::Result<(), String> {
        let g = &self.grains;
        let n = g.len();
        let lens = [
            ("vel", g.vel.len()),
            ("omega", g.omega.len()),
            ("radius", g.radius.len()),
            ("mass", g.mass.len()),
            ("inertia", g.inertia.len()),
            ("inv_mass", g.inv_mass.len()),
            ("inv_inertia", g.inv_inertia.len()),
            ("wall history indices", self.wall_slot.len()),
            ("list reference positions", self.list.ref_pos.len()),
        ];
        if let Some((what, len)) = lens.iter().find(|(_, l)| *l != n) {
            return Err(format!("{what}: {len} entries for {n} grains"));
        }
        let positive = |x: &f64| x.is_finite() && *x > 0.0;
        if !(g.radius.iter().all(positive) && g.mass.iter().all(positive) && g.inertia.iter().all(positive)) {
            return Err("a grain radius, mass or inertia is not positive and finite".into());
        }
        let finite = |v: &V3| v.iter().all(|x| x.is_finite());
        if !(g.pos.iter().all(finite) && g.vel.iter().all(finite) && g.omega.iter().all(finite)) {
            return Err("a grain position or velocity is not finite".into());
        }
        let l = &self.list;
        let m = l.nbr.len();
        let csr = |start: &[u32], len: usize| {
            start.len() == n + 1
                && start[0] == 0
                && start[n] as usize == len
                && start.windows(2).all(|w| w[0] <= w[1])
        };
        if !csr(&l.start, m) || !csr(&l.rev_start, l.rev_pair.len()) || l.rev_pair.len() != m {
            return Err("the neighbour list's offsets do not match its pairs".into());
        }
        for i in 0..n {
            if l.nbr[l.pairs_of(i)].iter().any(|&j| j as usize <= i || j as usize >= n) {
                return Err(format!("grain {i} has a neighbour outside (i, {n})"));
            }
        }
        if l.rev_pair.iter().any(|&p| p as usize >= m) {
            return Err("the neighbour list's transpose names a pair it lacks".into());
        }
        let nb = n.div_ceil(BLOCK);
        if self.slot_of.len() != m || self.hist.len() != nb {
            return Err(format!(
                "{} contact indices for {m} pairs and {} history lists for {nb} blocks",
                self.slot_of.len(),
                self.hist.len()
            ));
        }
        if self.wall_hist.len() != nb {
            return Err(format!("{} wall history lists for {nb} blocks", self.wall_hist.len()));
        }
        for (i, &s) in self.wall_slot.iter().enumerate() {
            if s != NO_SLOT && s as usize >= self.wall_hist[i / BLOCK].len() {
                return Err(format!("grain {i} names a wall history its block lacks"));
            }
        }
        if let Some(s) = &g.shapes {
            let lens = [s.shape.len(), s.rot.len(), s.principal.len(), s.volume_radius.len()];
            if lens.iter().any(|&l| l != n) {
                return Err(format!("shape arrays of {lens:?} entries for {n} grains"));
            }
            if !s.shape.iter().all(superquadric::Superquadric::is_sound) {
                return Err("a grain shape has half-axes, exponents or a bounding radius out of range".into());
            }
            if !s.rot.iter().all(|r| r.pi.iter().all(|x| x.is_finite()) && (r.q.norm() - 1.0).abs() < 1e-9) {
                return Err("a grain orientation or angular momentum is not finite".into());
            }
            // The clearances read the turns' bounds: one below zero or infinite would pass
            // pairs untested.
            if !s.rot.iter().all(|r| r.turned.is_finite() && r.turned >= 0.0) {
                return Err("a grain's turned angle is negative or not finite".into());
            }
            let sl = &self.shaped;
            if sl.mid.len() != nb
                || sl.gap.len() != nb
                || sl.mid.iter().zip(&sl.gap).zip(&self.hist).any(|((m, g), h)| m.len() != h.len() || g.len() != h.len())
            {
                return Err("the midway starts do not match the contact histories".into());
            }
        }
        // The pairs of block b are those of its grains; each index must name one of its
        // histories.
        for b in 0..nb {
            let k = l.start[b * BLOCK] as usize..l.start[((b + 1) * BLOCK).min(n)] as usize;
            let len = self.hist[b].len();
            if self.slot_of[k].iter().any(|&s| s != NO_SLOT && s as usize >= len) {
                return Err(format!("a contact of block {b} names a history it lacks"));
            }
        }
        Ok(())
    }

    /// Heap memory held by grains, lists, contact histories and indices, slots and the per-grain
    /// sums of the pair stage (bytes).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let g = &self.grains;
        let v3 = size_of::<V3>();
        let l = &self.list;
        (g.pos.capacity() + g.vel.capacity() + g.omega.capacity() + l.ref_pos.capacity()) * v3
            + (g.radius.capacity()
                + g.mass.capacity()
                + g.inertia.capacity()
                + g.inv_mass.capacity()
                + g.inv_inertia.capacity())
                * 8
            + (l.start.capacity() + l.nbr.capacity() + l.rev_start.capacity() + l.rev_pair.capacity())
                * 4
            + self.hist.iter().chain(&self.hist_next).map(|h| h.capacity()).sum::<usize>()
                * size_of::<ContactHistory>()
            + self.slot_of.capacity() * 4
            + self.wall_hist.iter().chain(&self.wall_hist_next).map(|h| h.capacity()).sum::<usize>()
                * size_of::<walls::WallHistory>()
            + self.wall_slot.capacity() * 4
            + self.slots.iter().map(|s| s.capacity() * size_of::<Slot>()).sum::<usize>()
            + (l.block_start.capacity() + l.chunk_block.capacity()) * 4
            + self.own.capacity() * size_of::<OwnSum>()
            + self.grains.shapes.as_ref().map_or(0, |s| {
                s.shape.capacity() * size_of::<superquadric::Superquadric>()
                    + s.rot.capacity() * size_of::<rotation::Rotation>()
                    + (s.principal.capacity()) * v3
                    + s.volume_radius.capacity() * 8
            })
            + self.shaped.heap_bytes()
    }
    /// Grain i's wall-contact history from the last step (none where it touched no wall).
    pub(crate) fn wall_history(&self, i: usize) -> walls::WallHistory {
        match self.wall_slot[i] {
            NO_SLOT => walls::WallHistory::default(),
            s => self.wall_hist[i / BLOCK][s as usize],
        }
    }
    /// Neighbour-list pairs (each once).
    pub fn pairs(&self) -> usize {
        self.list.nbr.len()
    }

    /// Largest stable step: the contact time of the lightest grain pair divided by `fraction`
    /// (s). None without grains.
    pub fn auto_dt(&self, fraction: f64) -> Option<f64> {
        let m_min = self
            .grains
            .mass
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        if !m_min.is_finite() {
            return None;
        }
        let r_min = self.grains.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        Some(
            self.law_gg
                .contact_time(&Collision::lightest(0.5 * m_min, 0.5 * r_min))
                .min(self.law_gw.contact_time(&Collision::lightest(m_min, r_min)))
                / fraction,
        )
    }

    /// Sets all grain velocities and spins to zero (after settling). The contact histories are
    /// kept: the settled charge rests on its springs, and clearing them would release that
    /// load as a jolt.
    pub fn stop_all(&mut self) {
        self.grains.vel.iter_mut().for_each(|v| *v = V3::zeros());
        self.grains.omega.iter_mut().for_each(|v| *v = V3::zeros());
        if let Some(s) = self.grains.shapes.as_mut() {
            s.rot.iter_mut().for_each(|r| r.pi = V3::zeros());
        }
    }

    /// With `on`, a shaped charge's pairs that their clearance passes untested are tested
    /// as well, and those found touching counted in `Counters::midway.clearance_misses`: a
    /// check of the bound for the tests, at the cost of the whole narrow phase. No travel
    /// marks are set while it is on (the module `shaped_stages`'s Travel): every listed pair
    /// is tested each step, and the results are those with the marks, bit for bit.
    pub fn check_clearances(&mut self, on: bool) {
        self.shaped.check_clearance = on;
    }

    /// With `on`, a shaped charge's contacts are solved to rounding
    /// ([`midway::Precision::Exact`]) instead of to the solver's 1e-5 (with its unchecked
    /// last step): 2.1 Newton iterations a contact, each checked, and two searches for the
    /// surface points; for comparing paths with the sphere code, where a small difference in
    /// a normal grows from collision to collision.
    pub fn exact_midway(&mut self, on: bool) {
        self.shaped.exact = on;
    }

    /// A shaped charge's near pairs' records (histories and midway starts, kept in place
    /// between rebuilds) packed into the new `list`'s pair order, block by block, the freed
    /// places dropped: the pair stage then walks them in the order it meets the pairs.
    fn pack_shaped_records(&mut self, list: &NeighbourList) {
        let n = self.grains.len();
        let sl = &mut self.shaped;
        for (b, (hist, (gap, mid))) in self.hist.iter_mut().zip(sl.gap.iter_mut().zip(&mut sl.mid)).enumerate() {
            let k = list.start[b * BLOCK] as usize..list.start[((b + 1) * BLOCK).min(n)] as usize;
            let (mut h, mut g, mut m) =
                (Vec::with_capacity(hist.len()), Vec::with_capacity(gap.len()), Vec::with_capacity(mid.len()));
            for s in &mut self.slot_of[k] {
                if *s != NO_SLOT {
                    h.push(hist[*s as usize]);
                    g.push(gap[*s as usize]);
                    m.push(mid[*s as usize]);
                    *s = (h.len() - 1) as u32;
                }
            }
            (*hist, *gap, *mid) = (h, g, m);
        }
        self.shaped.free.iter_mut().for_each(Vec::clear);
    }

    fn rebuild(&mut self, origin: V3) {
        if let Some(l) = self.period_z {
            for p in &mut self.grains.pos {
                p.z = p.z.rem_euclid(l);
            }
        }
        let old = std::mem::take(&mut self.list);
        let old_slot_of = std::mem::take(&mut self.slot_of);
        let mut list = NeighbourList::build(
            &self.grains.pos,
            &self.grains.radius,
            self.skin,
            self.period_z,
            origin,
        );
        list.builds = old.builds + 1;
        // Carry each contact's index over to the pair's new place in the list: a pair in
        // contact is within the skin, so it is in the new list too, and its owner (the grain
        // with the lower index) and so its block and history list are the same.
        let mut slot_of = vec![NO_SLOT; list.nbr.len()];
        for i in 0..old.start.len().saturating_sub(1) {
            for ko in old.pairs_of(i) {
                if old_slot_of[ko] != NO_SLOT
                    && let Some(k) = list.find(i, old.nbr[ko])
                {
                    slot_of[k] = old_slot_of[ko];
                }
            }
        }
        self.slot_of = slot_of;
        self.hist.resize_with(self.grains.len().div_ceil(BLOCK), Vec::new);
        if self.grains.shapes.is_some() {
            self.shaped.mid.resize_with(self.grains.len().div_ceil(BLOCK), Vec::new);
            self.shaped.gap.resize_with(self.grains.len().div_ceil(BLOCK), Vec::new);
            self.pack_shaped_records(&list);
            self.shaped.new_list(&self.grains.pos, list.nbr.len());
        }
        self.list = list;
        // The per-block lists keep the capacity of their busiest step (the settle's packed
        // bed has twice the contacts of a spinning one): give back what is far above use.
        for v in self.hist.iter_mut().chain(&mut self.hist_next) {
            trim(v);
        }
        for v in &mut self.slots {
            trim(v);
        }
        for v in self.wall_hist.iter_mut().chain(&mut self.wall_hist_next) {
            trim(v);
        }
        self.shaped.trim();
        self.counters.rebuilds += 1;
    }

    /// One DEM step of `env.dt` (s). Walls, if any, are at `env.wall` at the midpoint.
    pub fn step(&mut self, env: &StepEnv) -> StepTotals {
        let half = 0.5 * env.dt;
        let t0 = Instant::now();
        // Stage 1: half drift; largest displacement since the last build (relative to the walls).
        let moved = self.drift(half, env.wall.centre);
        let shaped = self.grains.shapes.is_some();
        if shaped {
            self.turn_free(half);
        }
        let t1 = Instant::now();
        // Stage 2: rebuild when a pair may have closed the skin.
        if moved > 0.25 * self.skin * self.skin || self.list.block_start.is_empty() {
            self.rebuild(env.wall.centre);
        }
        let t2 = Instant::now();
        // Stages 3 and 4 on one thread: fused block by block (`pairs_and_gather`).
        if !parallel(self.grains.len()) {
            let (mut totals, gather, pair_s, gather_s) =
                if shaped { self.pairs_and_gather_shaped(env) } else { self.pairs_and_gather(env) };
            totals.add(&gather);
            return self.count_step(totals, [(t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64(), pair_s, gather_s]);
        }
        // Stage 3: pair forces.
        let mut totals = if shaped {
            self.pair_stage_shaped(env.dt)
        } else {
            self.pair_stage(env.dt)
        };
        let t3 = Instant::now();
        // Stage 4: gather, walls, kick, second half drift.
        totals.add(&if shaped {
            self.gather_stage_shaped(env)
        } else {
            self.gather_stage(env)
        });
        let t4 = Instant::now();
        let s = |a: Instant, b: Instant| (b - a).as_secs_f64();
        self.count_step(totals, [s(t0, t1), s(t1, t2), s(t2, t3), s(t3, t4)])
    }

    /// A step's counts and its stages' times (drift, rebuild, pairs, gather; s) booked.
    fn count_step(&mut self, totals: StepTotals, times: [f64; 4]) -> StepTotals {
        let c = &mut self.counters;
        c.steps += 1;
        c.timers.drift_s += times[0];
        c.timers.rebuild_s += times[1];
        c.timers.pair_s += times[2];
        c.timers.gather_s += times[3];
        c.contacts += totals.gg_contacts as u64;
        c.listed += self.list.nbr.len() as u64;
        c.midway.add(&totals.midway);
        totals
    }

    /// Moves every grain by v dt; returns the largest squared displacement since the last list
    /// build, measured relative to `origin`'s own displacement (m^2).
    fn drift(&mut self, dt: f64, origin: V3) -> f64 {
        let shift = origin - self.list.ref_origin;
        let refp = &self.list.ref_pos;
        let period = self.period_z;
        let body = |(b, (p, v)): (usize, (&mut [V3], &[V3]))| {
            let mut m = 0.0f64;
            for k in 0..p.len() {
                p[k] += v[k] * dt;
                let mut d = p[k] - refp[b * BLOCK + k] - shift;
                if let Some(l) = period {
                    d.z = min_image(d.z, l);
                }
                m = m.max(d.norm_squared());
            }
            m
        };
        let (pos, vel) = (&mut self.grains.pos, &self.grains.vel);
        let parts: Vec<f64> = if parallel(pos.len()) {
            pos.par_chunks_mut(BLOCK)
                .zip(vel.par_chunks(BLOCK))
                .enumerate()
                .map(body)
                .collect()
        } else {
            pos.chunks_mut(BLOCK)
                .zip(vel.chunks(BLOCK))
                .enumerate()
                .map(body)
                .collect()
        };
        parts.into_iter().fold(0.0, f64::max)
    }
}

impl<L: ContactLaw + PartialEq + Serialize + serde::de::DeserializeOwned> Backend for Dem<L> {
    type Law = L;

    fn build(grains: Grains, s: Setup<L>) -> Self {
        Dem::new(grains, s.law_gg, s.law_gw, s.walls, s.period_z, s.skin)
    }
    fn fits(&self, s: &Setup<L>) -> std::result::Result<(), String> {
        if self.law_gg != s.law_gg || self.law_gw != s.law_gw {
            return Err("other contact laws".into());
        }
        if self.walls != s.walls || self.period_z != s.period_z || self.skin.to_bits() != s.skin.to_bits() {
            return Err("other walls, period or neighbour skin".into());
        }
        self.check_consistent()
    }
    fn grains(&self) -> &Grains {
        &self.grains
    }
    fn step(&mut self, env: &StepEnv) -> StepTotals {
        Dem::step(self, env)
    }
    fn stop_all(&mut self) {
        Dem::stop_all(self)
    }
    fn auto_dt(&self, fraction: f64) -> Option<f64> {
        Dem::auto_dt(self, fraction)
    }
    fn counters(&self) -> &Counters {
        &self.counters
    }
    fn heap_bytes(&self) -> usize {
        Dem::heap_bytes(self)
    }
    fn kinetic_energy(&self) -> f64 {
        let g = &self.grains;
        match &g.shapes {
            None => (0..g.len())
                .map(|i| 0.5 * g.mass[i] * g.vel[i].norm_squared() + 0.5 * g.inertia[i] * g.omega[i].norm_squared())
                .sum(),
            Some(s) => (0..g.len())
                .map(|i| 0.5 * g.mass[i] * g.vel[i].norm_squared() + s.rot[i].energy(s.principal[i]))
                .sum(),
        }
    }
    fn axial_spin(&self, centre: V3) -> (f64, f64) {
        let g = &self.grains;
        let Some(s) = &g.shapes else {
            return backend::sphere_axial_spin(g, centre);
        };
        let (mut l, mut j) = (0.0, 0.0);
        for i in 0..g.len() {
            let r = g.pos[i] - centre;
            let tensor = s.inertia_tensor(i);
            l += g.mass[i] * (r.x * g.vel[i].y - r.y * g.vel[i].x) + s.rot[i].angular_momentum().z;
            j += g.mass[i] * (r.x * r.x + r.y * r.y) + tensor[(2, 2)];
        }
        (l, j)
    }
    fn grain_report(&self, wall: &WallMotion, dt: f64) -> Vec<GrainReport> {
        Dem::grain_report(self, wall, dt)
    }
}

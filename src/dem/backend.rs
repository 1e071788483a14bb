//! The seam between the absorber and a DEM solver: what the absorber asks of one (step the
//! charge in the container's frame, report the sums it books) and what builds one. The CPU
//! solver [`Dem`](super::Dem) is the backend today; a second one (a GPU solver, say)
//! implements [`Backend`] and becomes the absorber's [`Bed`](crate::absorber::Bed). SI units.

use super::contact::ContactLaw;
use super::{Counters, CylinderWalls, GrainReport, Grains, StepEnv, StepTotals, WallMotion};
use crate::V3;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Everything that fixes a solver besides its grains: the contact laws, the walls, the period
/// and the neighbour skin. A saved solver must match the setup its configuration gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup<L> {
    /// Grain-grain contact law.
    pub law_gg: L,
    /// Grain-wall contact law.
    pub law_gw: L,
    /// The container's walls, if any.
    pub walls: Option<CylinderWalls>,
    /// Period along z (m), for a periodic slice.
    pub period_z: Option<f64>,
    /// Neighbour-list skin (m).
    pub skin: f64,
}

/// A DEM solver as the absorber drives it. The grains are readable at every step boundary
/// (a device-side solver keeps a host copy current); the sums have default bodies over them.
/// Steps must be bit-identical for any thread count and the state serialisable bit for bit,
/// so snapshots restore exactly.
pub trait Backend: Clone + Send + Sync + Serialize + DeserializeOwned {
    /// The contact law family the solver evaluates.
    type Law: ContactLaw;

    /// A solver over `grains` with `setup`.
    fn build(grains: Grains, setup: Setup<Self::Law>) -> Self;
    /// Why a deserialised solver does not fit `setup` or is not whole; Ok when it does.
    fn fits(&self, setup: &Setup<Self::Law>) -> Result<(), String>;
    /// The grains at the last step boundary.
    fn grains(&self) -> &Grains;
    /// One step of `env.dt` (s) with walls, gravity and frame terms from `env`.
    fn step(&mut self, env: &StepEnv) -> StepTotals;
    /// Sets every grain velocity and spin to zero, keeping the contact springs.
    fn stop_all(&mut self);
    /// Largest stable step: the lightest pair's contact time divided by `fraction` (s); None
    /// without grains.
    fn auto_dt(&self, fraction: f64) -> Option<f64>;
    /// Solver counters (steps, rebuilds, contacts, stage timers).
    fn counters(&self) -> &Counters;
    /// Heap memory the solver holds (bytes).
    fn heap_bytes(&self) -> usize;
    /// Each grain's contacts and dissipation rates at the current state, the walls at `wall`
    /// and the next step `dt` (s): for pictures, not the books ([`super::report`]).
    fn grain_report(&self, wall: &WallMotion, dt: f64) -> Vec<GrainReport>;

    /// Kinetic energy of the grains, translation and rotation (J).
    fn kinetic_energy(&self) -> f64 {
        let g = self.grains();
        (0..g.len())
            .map(|i| {
                0.5 * g.mass[i] * g.vel[i].norm_squared()
                    + 0.5 * g.inertia[i] * g.omega[i].norm_squared()
            })
            .sum()
    }

    /// Potential energy -sum m g . x in the field `gravity` (J), zero at the origin.
    fn potential_energy(&self, gravity: V3) -> f64 {
        let g = self.grains();
        (0..g.len())
            .map(|i| -g.mass[i] * gravity.dot(&g.pos[i]))
            .sum()
    }

    /// Linear momentum of the grains (kg m/s).
    fn momentum(&self) -> V3 {
        let g = self.grains();
        (0..g.len()).fold(V3::zeros(), |p, i| p + g.vel[i] * g.mass[i])
    }

    /// First mass moment sum m_i r_i of the grains (kg m).
    fn mass_moment(&self) -> V3 {
        let g = self.grains();
        (0..g.len()).fold(V3::zeros(), |p, i| p + g.pos[i] * g.mass[i])
    }

    /// Total grain mass (kg).
    fn mass(&self) -> f64 {
        self.grains().mass.iter().sum()
    }

    /// Angular momentum of the grains about the z axis through `centre`, and their moment of
    /// inertia about it (kg m^2/s, kg m^2): their ratio is the charge's mean spin.
    fn axial_spin(&self, centre: V3) -> (f64, f64) {
        sphere_axial_spin(self.grains(), centre)
    }

    /// True when every grain state is finite.
    fn is_finite(&self) -> bool {
        let g = self.grains();
        g.pos
            .iter()
            .chain(&g.vel)
            .chain(&g.omega)
            .all(|v| v.iter().all(|x| x.is_finite()))
    }
}

/// The axial spin of sphere grains `g` about z through `centre` ([`Backend::axial_spin`]).
pub fn sphere_axial_spin(g: &Grains, centre: V3) -> (f64, f64) {
    let mut l = 0.0;
    let mut j = 0.0;
    for i in 0..g.len() {
        let r = g.pos[i] - centre;
        l += g.mass[i] * (r.x * g.vel[i].y - r.y * g.vel[i].x) + g.inertia[i] * g.omega[i].z;
        j += g.mass[i] * (r.x * r.x + r.y * r.y) + g.inertia[i];
    }
    (l, j)
}

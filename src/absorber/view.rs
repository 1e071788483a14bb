//! The charge and its container as pictures show them: every grain's state and report, the
//! container's axis and size, the track's centre path, at a communication-step boundary, in
//! the track frame T (x along the sway, y up, z along the axis; the frame tilts with a tilting
//! top). Lengths in m, velocities in m/s, spins in rad/s, rates in W.

use super::{Absorber, wall_motion};
use crate::V3;
use crate::dem::{Backend, GrainReport, Grains};

/// One picture of the absorber.
pub struct ChargeView<'a> {
    /// Simulated time since the end of settling (s).
    pub time_s: f64,
    /// The simulated grains (positions, velocities, spins, radii in frame T).
    pub grains: &'a Grains,
    /// Each grain's contacts and dissipation rates ([`crate::dem::report`]).
    pub report: Vec<GrainReport>,
    /// A point of the container's axis at z = 0 (m).
    pub centre: V3,
    /// The container's angle about +z from its start, relative to the track frame (rad).
    pub container_angle_rad: f64,
    /// Inner radius of the container (m).
    pub inner_radius_m: f64,
    /// Length of the simulated grain space along z (m): the slice, or the whole container.
    pub length_m: f64,
    /// The track's centre path around the container (101 points, m).
    pub path: Vec<V3>,
}

impl Absorber {
    /// The absorber now, for a picture (costs one pass over the contacts).
    pub fn view(&self) -> ChargeView<'_> {
        let (p, st) = (&self.p, &self.st);
        let pp = p.track.at(st.s);
        let wall = wall_motion(p, st, &pp);
        let reach = 0.25f64.max(2.0 * st.s.abs());
        let path = (0..=100)
            .map(|k| p.track.at(st.s + reach * (k as f64 / 50.0 - 1.0)).c)
            .collect();
        ChargeView {
            time_s: st.time_s,
            grains: st.dem.grains(),
            report: st.dem.grain_report(&wall, p.dt),
            centre: pp.c,
            container_angle_rad: st.angle,
            inner_radius_m: self.cfg.container.inner_radius_m,
            length_m: super::charge::simulated_length(&self.cfg),
            path,
        }
    }
}

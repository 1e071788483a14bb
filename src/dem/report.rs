//! What each grain is doing at a step boundary, for pictures (VTK snapshots) rather than the
//! books: its contact count and the rate at which its contacts dissipate energy, by kind.
//!
//! A separate pass over the contacts at the current state, with copies of the spring
//! histories, so the step is untouched and the pass costs nothing unless asked for. Each
//! contact's rate is Galilean invariant: minus the dissipative part of its force (or torque)
//! times the relative velocity (or spin) at the contact, plus what the Coulomb and rolling caps
//! remove over a step, divided by the step. A grain-grain contact's rate is shared half and
//! half by its grains; a wall contact's goes to its grain. Rates in W.
//!
//! The pass sees the contacts as the next step will, after its half drift (a history capped at
//! a step's midpoint must meet the overlap of a midpoint): the cap parts are then exactly what
//! that step books, and the dashpot parts its rate at the step's start. Integrated over an
//! oblique, sliding collision they give the books' dissipation by kind to 3 % (a test; 1.3 %
//! for the normal part at dt = t_c / 50).

use super::contact::{ContactForce, ContactInput, ContactLaw};
use super::narrow;
use super::shaped::{ShapedBody, shaped_pair_force, shaped_wall_forces};
use super::neighbours::BLOCK;
use super::walls::WallMotion;
use super::{Dem, NO_SLOT, min_image};
use crate::V3;

/// One grain at a step boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GrainReport {
    /// Contacts with other grains.
    pub contacts: u32,
    /// Contacts with the walls (cylinder and end walls).
    pub wall_contacts: u32,
    /// Dissipation rate by kind (W): normal dashpot; tangential dashpot and sliding; rolling
    /// dashpot and rolling cap ([`super::NORMAL`], [`super::TANGENTIAL`], [`super::ROLLING`]).
    pub dissipation_w: [f64; 3],
}

/// A contact's dissipation rate by kind (W) from the law's input `c` and force `f` over `dt`.
fn rates(c: &ContactInput, f: &ContactForce, dt: f64) -> [f64; 3] {
    let n = c.normal;
    let vn = c.v_rel.dot(&n);
    let v_t = c.v_rel - n * vn;
    let w_roll = c.w_rel - n * c.w_rel.dot(&n);
    [
        -f.f_n_damp * vn,
        -f.f_t_damp.dot(&v_t) + f.loss.sliding / dt,
        -f.m_r_damp.dot(&w_roll) + f.loss.rolling / dt,
    ]
}

impl<L: ContactLaw> Dem<L> {
    /// Every grain's contacts and dissipation rates at the current state, with the walls at
    /// `wall` and the step `dt` (s) the next step would take.
    pub fn grain_report(&self, wall: &WallMotion, dt: f64) -> Vec<GrainReport> {
        let g = &self.grains;
        let n = g.len();
        let mut out = vec![GrainReport::default(); n];
        if self.list.block_start.is_empty() {
            return out; // no list yet: nothing has touched
        }
        // The next step evaluates its contacts after a half drift: so does the report, or a
        // history capped at the step's midpoint would meet an overlap half a step away.
        let mid: Vec<V3> = g
            .pos
            .iter()
            .zip(&g.vel)
            .map(|(p, v)| p + v * (0.5 * dt))
            .collect();
        if g.shapes.is_some() {
            self.shaped_report(&mid, wall, dt, &mut out);
            return out;
        }
        for i in 0..n {
            let b = i / BLOCK;
            for k in self.list.pairs_of(i) {
                let j = self.list.nbr[k] as usize;
                let mut d = mid[i] - mid[j];
                if let Some(l) = self.period_z {
                    d.z = min_image(d.z, l);
                }
                let Some(c) = narrow::sphere_sphere(
                    d,
                    d.norm_squared(),
                    g.radius[i],
                    g.radius[j],
                    g.mass[i],
                    g.mass[j],
                ) else {
                    continue;
                };
                let mut h = match self.slot_of.get(k).copied().unwrap_or(NO_SLOT) {
                    NO_SLOT => Default::default(),
                    s => self.hist[b][s as usize],
                };
                let input = c.between_bodies(g.vel[i], g.vel[j], g.omega[i], g.omega[j], dt);
                let f = self.law_gg.force(&input, &mut h);
                let r = rates(&input, &f, dt);
                for p in [i, j] {
                    out[p].contacts += 1;
                    for (a, x) in out[p].dissipation_w.iter_mut().zip(r) {
                        *a += 0.5 * x;
                    }
                }
            }
        }
        let Some(cyl) = self.walls else { return out };
        let ends = self.period_z.is_none();
        let wall = WallMotion {
            centre: wall.centre + wall.velocity * (0.5 * dt),
            ..*wall
        };
        for (i, o) in out.iter_mut().enumerate() {
            let (p, r, m) = (mid[i], g.radius[i], g.mass[i]);
            let hist = self.wall_history(i);
            let mut touch = |k: usize, c: narrow::Contact, q: V3| {
                let mut h = hist.h[k];
                let input = c.against_wall(
                    g.vel[i],
                    g.omega[i],
                    wall.velocity_at(q),
                    V3::new(0.0, 0.0, wall.spin),
                    dt,
                );
                let f = self.law_gw.force(&input, &mut h);
                o.wall_contacts += 1;
                for (a, x) in o.dissipation_w.iter_mut().zip(rates(&input, &f, dt)) {
                    *a += x;
                }
            };
            if let Some((c, q)) = narrow::sphere_in_cylinder(p - wall.centre, r, m, cyl.radius) {
                touch(0, c, V3::new(wall.centre.x + q.x, wall.centre.y + q.y, p.z));
            }
            if ends {
                if let Some(c) = narrow::sphere_plane(r - p.z, V3::z(), r, m) {
                    touch(1, c, V3::new(p.x, p.y, 0.0));
                }
                if let Some(c) = narrow::sphere_plane(p.z + r - cyl.length, -V3::z(), r, m) {
                    touch(2, c, V3::new(p.x, p.y, cyl.length));
                }
            }
        }
        out
    }
}

impl<L: ContactLaw> Dem<L> {
    /// [`Dem::grain_report`] for a shaped charge at the half-drifted centres `mid` (m), each
    /// grain in its current orientation (the step turns it by half a step first: for pictures,
    /// that is close enough).
    fn shaped_report(&self, mid: &[V3], wall: &WallMotion, dt: f64, out: &mut [GrainReport]) {
        let g = &self.grains;
        let s = g.shapes.as_ref().expect("a shaped charge");
        let body = |i: usize, centre: V3| ShapedBody::of(g, s, i, centre);
        let period = self.period_z.unwrap_or(f64::INFINITY);
        for i in 0..g.len() {
            let b = i / BLOCK;
            for k in self.list.pairs_of(i) {
                let j = self.list.nbr[k] as usize;
                let mut d = mid[i] - mid[j];
                d.z = min_image(d.z, period);
                let reach = g.radius[i] + g.radius[j];
                if d.norm_squared() >= reach * reach {
                    continue;
                }
                let (a, bj) = (body(i, mid[i]), body(j, mid[i] - d));
                let (mut h, start, mut reach) =
                    match self.slot_of.get(k).copied().unwrap_or(NO_SLOT) {
                        NO_SLOT => (Default::default(), None, 0.0),
                        q => {
                            let m = self.shaped.mid[b][q as usize];
                            let start = m.start(mid[i], d);
                            (self.hist[b][q as usize], start, self.shaped.gap[b][q as usize].reach)
                        }
                    };
                let Some(f) =
                    shaped_pair_force(&self.law_gg, &a, &bj, start, &mut h, &mut reach, dt, self.shaped.precision()).0
                else {
                    continue;
                };
                let c = &f.contact;
                let (ra, rb) = (c.point - a.placed.centre, c.point - bj.placed.centre);
                let input = ContactInput {
                    overlap: f.overlap,
                    normal: c.normal,
                    v_rel: (a.vel + a.omega.cross(&ra)) - (bj.vel + bj.omega.cross(&rb)),
                    w_rel: a.omega - bj.omega,
                    m_eff: 0.0,
                    r_eff: 0.0,
                    i_roll: 0.0,
                    dt,
                };
                let r = rates(&input, &f.law, dt);
                for p in [i, j] {
                    out[p].contacts += 1;
                    for (acc, x) in out[p].dissipation_w.iter_mut().zip(r) {
                        *acc += 0.5 * x;
                    }
                }
            }
        }
        let Some(cyl) = self.walls else { return };
        let ends = self.period_z.is_none();
        let wall = WallMotion {
            centre: wall.centre + wall.velocity * (0.5 * dt),
            ..*wall
        };
        for (i, o) in out.iter_mut().enumerate() {
            let mut h = self.wall_history(i);
            let mut seen = |input: &ContactInput, f: &ContactForce| {
                o.wall_contacts += 1;
                for (a, x) in o.dissipation_w.iter_mut().zip(rates(input, f, dt)) {
                    *a += x;
                }
            };
            shaped_wall_forces(&self.law_gw, &cyl, &wall, &body(i, mid[i]), ends, &mut h, dt, Some(&mut seen));
        }
    }
}

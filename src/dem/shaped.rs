//! The force between two superquadric grains: the midway narrow phase ([`super::midway`])
//! hands its contact to the same [`ContactLaw`] the spheres use, with the relative velocity
//! of the two bodies at the contact point and the torques about each centre from the lever
//! arm to that point; and its contacts with the container's cylinder and end walls. Issue 14's
//! third step: tested on two bodies and on a grain against the walls, not yet called by the
//! solver. SI units.

use super::contact::{ContactForce, ContactHistory, ContactInput, ContactLaw};
use super::midway::{PairContact, Placed, cold_start, pair_contact_from};
use super::walls::{CylinderWalls, WallForces, WallHistory, WallMotion};
use crate::V3;

/// One superquadric grain as the pair force reads it.
#[derive(Clone, Copy, Debug)]
pub struct ShapedBody<'a> {
    /// Shape, centre (m) and orientation.
    pub placed: Placed<'a>,
    /// Velocity of the centre (m/s).
    pub vel: V3,
    /// Angular velocity, fixed axes (rad/s).
    pub omega: V3,
    /// Mass (kg).
    pub mass: f64,
    /// Radius of the sphere of the same volume (m): the law's effective radius (the rolling
    /// resistance's lever) is taken from it, as the shape itself resists rolling.
    pub radius: f64,
}

/// What one contact does to the pair: the force on A (B gets minus it) and the torques on
/// each about its own centre.
#[derive(Clone, Copy, Debug)]
pub struct ShapedForce {
    /// Force on A (N).
    pub force: V3,
    /// Torque on A about its centre (N m).
    pub torque_a: V3,
    /// Torque on B about its centre (N m).
    pub torque_b: V3,
    /// The law's answer (its parts feed the books).
    pub law: ContactForce,
    /// The narrow phase's contact.
    pub contact: PairContact,
}

/// The contact force between A and B over a step of `dt` (s), or None when they do not
/// overlap. `start` is where the midway iteration begins (the last step's midway point and
/// multiplier, or None for the line of centres). The history is the law's, at the contact.
pub fn shaped_pair_force<L: ContactLaw>(
    law: &L,
    a: &ShapedBody,
    b: &ShapedBody,
    start: Option<(V3, f64)>,
    hist: &mut ContactHistory,
    dt: f64,
) -> (Option<ShapedForce>, PairContact) {
    let (pa, pb) = (&a.placed, &b.placed);
    let (x0, mu0) = start.unwrap_or_else(|| cold_start(pa, pb));
    let c = pair_contact_from(pa, pb, x0, mu0);
    if c.overlap.is_nan() || c.overlap <= 0.0 {
        return (None, c);
    }
    let n = c.normal;
    let (ra, rb) = (c.point - pa.centre, c.point - pb.centre);
    let v_rel = (a.vel + a.omega.cross(&ra)) - (b.vel + b.omega.cross(&rb));
    let input = ContactInput {
        overlap: c.overlap,
        normal: n,
        v_rel,
        w_rel: a.omega - b.omega,
        m_eff: a.mass * b.mass / (a.mass + b.mass),
        r_eff: a.radius * b.radius / (a.radius + b.radius),
        i_roll: {
            let (ia, ib) = (a.mass * a.radius * a.radius, b.mass * b.radius * b.radius);
            1.4 * ia * ib / (ia + ib)
        },
        dt,
    };
    let f = law.force(&input, hist);
    let force = n * f.f_n + f.f_t;
    let out = ShapedForce {
        force,
        torque_a: ra.cross(&force) + f.m_r,
        torque_b: -rb.cross(&force) - f.m_r,
        law: f,
        contact: c,
    };
    (Some(out), c)
}

/// One wall contact of a shaped grain, added to `out`: the law at contact point `x_c` (m)
/// with normal `n` (from the wall into the grain) and overlap `overlap` (m), the wall's own
/// velocity there, the torques from the lever x_c - centre, and the books' parts (as the
/// sphere's wall contacts keep them).
#[allow(clippy::too_many_arguments)]
fn wall_touch<L: ContactLaw>(
    law: &L,
    wall: &WallMotion,
    g: &ShapedBody,
    x_c: V3,
    n: V3,
    overlap: f64,
    h: &mut ContactHistory,
    dt: f64,
    out: &mut WallForces,
) {
    let r = x_c - g.placed.centre;
    let input = ContactInput {
        overlap,
        normal: n,
        v_rel: g.vel + g.omega.cross(&r) - wall.velocity_at(x_c),
        w_rel: g.omega - V3::new(0.0, 0.0, wall.spin),
        m_eff: g.mass,
        r_eff: g.radius,
        i_roll: 1.4 * g.mass * g.radius * g.radius,
        dt,
    };
    let f = law.force(&input, h);
    let force = n * f.f_n + f.f_t;
    out.add(&f, n, r.cross(&force) + f.m_r, r.cross(&f.f_t_damp), x_c - wall.centre);
}

/// A shaped grain's contacts with the container: the cylinder of radius `cyl.radius` about
/// the walls' axis (its deepest point is the grain's point farthest from the axis,
/// [`Superquadric::farthest_from_axis`](super::superquadric::Superquadric::farthest_from_axis)),
/// and with `ends` the planes z = 0 and z = `cyl.length` (the support point against each).
/// The contact point is midway between the grain's deepest point and the wall. None when it
/// touches no wall; histories as the sphere's ([`WallHistory`]).
pub fn shaped_wall_forces<L: ContactLaw>(
    law: &L,
    cyl: &CylinderWalls,
    wall: &WallMotion,
    g: &ShapedBody,
    ends: bool,
    hist: &mut WallHistory,
    dt: f64,
) -> Option<WallForces> {
    let p = &g.placed;
    let reach = p.shape.bounding_radius();
    let rel = p.centre - wall.centre;
    let rho = (rel.x * rel.x + rel.y * rel.y).sqrt();
    let near_ends = ends && (p.centre.z < reach || p.centre.z + reach > cyl.length);
    if rho + reach < cyl.radius && !near_ends && hist.touching == 0 {
        return None;
    }
    let mut out = WallForces::default();
    // The cylinder, in the walls' frame (axis through wall.centre).
    let deepest = p.shape.farthest_from_axis(rel, &p.q);
    match deepest {
        Some((x, r)) if r > cyl.radius => {
            let radial = V3::new(x.x, x.y, 0.0) / r;
            let on_wall = V3::new(radial.x * cyl.radius, radial.y * cyl.radius, x.z);
            let x_c = wall.centre + (x + on_wall) * 0.5;
            hist.touching |= 1;
            wall_touch(law, wall, g, x_c, -radial, r - cyl.radius, &mut hist.h[0], dt, &mut out);
            out.touches_cylinder = true;
        }
        _ => hist.release(0),
    }
    if ends {
        for (k, n, z) in [(1, V3::z(), 0.0), (2, -V3::z(), cyl.length)] {
            // The grain's point farthest into the wall: the support point along -n.
            let s = p.centre + p.q * p.shape.support(p.q.inverse() * -n);
            let overlap = (V3::new(0.0, 0.0, z) - s).dot(&n);
            if overlap > 0.0 {
                hist.touching |= 1 << k;
                let x_c = V3::new(s.x, s.y, 0.5 * (s.z + z));
                wall_touch(law, wall, g, x_c, n, overlap, &mut hist.h[k], dt, &mut out);
            } else {
                hist.release(k);
            }
        }
    }
    Some(out)
}

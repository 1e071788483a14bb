//! The force between two superquadric grains: the midway narrow phase ([`super::midway`])
//! hands its contact to the same [`ContactLaw`] the spheres use, with the relative velocity
//! of the two bodies at the contact point and the torques about each centre from the lever
//! arm to that point. Issue 14's third step: tested on two bodies, not yet called by the
//! solver. SI units.

use super::contact::{ContactForce, ContactHistory, ContactInput, ContactLaw};
use super::midway::{PairContact, Placed, pair_contact_from};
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
    let (x0, mu0) = start.unwrap_or_else(|| {
        let (ra, rb) = (pa.shape.bounding_radius(), pb.shape.bounding_radius());
        (pa.centre + (pb.centre - pa.centre) * (ra / (ra + rb)), 1.0)
    });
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

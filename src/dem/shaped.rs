//! Superquadric grains in the solver: what a shaped grain carries besides the sphere's state
//! ([`GrainShapes`]), the force between two of them (the midway narrow phase of
//! [`super::midway`] handing its contact to the same [`ContactLaw`] the spheres use, with the
//! relative velocity at the contact point and the torques from the lever arms to it), and
//! their contacts with the container's cylinder and end walls. The stages that step them are
//! in [`super::shaped_stages`]. SI units.

use super::contact::{ContactForce, ContactHistory, ContactInput, ContactLaw};
use super::midway::{PairContact, Placed, Precision, pair_contact_or_restart};
use super::walls::{CylinderWalls, WallForces, WallHistory, WallMotion};
use super::rotation::Rotation;
use super::superquadric::Superquadric;
use crate::V3;
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};

/// The shape side of a charge of superquadric grains, one entry per grain (the positions,
/// velocities and masses are the [`Grains`](super::Grains)' as for spheres; their `radius` is
/// the bounding radius, which the neighbour list uses, and their `omega` the angular velocity
/// in fixed axes, kept current from the rotation state).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GrainShapes {
    /// Each grain's shape in its body frame.
    pub shape: Vec<Superquadric>,
    /// Orientation (body to fixed axes) and body-frame angular momentum (kg m^2/s).
    pub rot: Vec<Rotation>,
    /// Principal moments of inertia (kg m^2).
    pub principal: Vec<V3>,
    /// Radius of the sphere of the same volume (m): the law's effective radius.
    pub volume_radius: Vec<f64>,
}

impl GrainShapes {
    /// Shapes at rest in orientations `q`, of solid density `rho` (kg/m^3).
    pub fn at_rest(shape: Vec<Superquadric>, q: Vec<UnitQuaternion<f64>>, rho: f64) -> Self {
        let principal = shape.iter().map(|s| s.principal_inertia(rho)).collect();
        let volume_radius = shape
            .iter()
            .map(|s| (s.volume() * 3.0 / (4.0 * std::f64::consts::PI)).cbrt())
            .collect();
        let rot = q.into_iter().map(|q| Rotation::new(q, V3::zeros())).collect();
        GrainShapes {
            shape,
            rot,
            principal,
            volume_radius,
        }
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.shape.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.shape.is_empty()
    }

    /// Grain i's inertia tensor in fixed axes (kg m^2).
    pub fn inertia_tensor(&self, i: usize) -> nalgebra::Matrix3<f64> {
        self.rot[i].inertia_tensor(self.principal[i])
    }

    /// Grain i's angular velocity in fixed axes (rad/s).
    pub fn omega(&self, i: usize) -> V3 {
        self.rot[i].omega(self.principal[i])
    }
}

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

impl<'a> ShapedBody<'a> {
    /// Grain i of `g` (with shapes `s`) as a shaped body, its centre at `centre` (m): its own
    /// position, or the periodic image next to a partner.
    #[inline(always)]
    pub fn of(g: &'a super::Grains, s: &'a GrainShapes, i: usize, centre: V3) -> Self {
        ShapedBody {
            placed: Placed {
                shape: &s.shape[i],
                centre,
                q: s.rot[i].q,
            },
            vel: g.vel[i],
            omega: g.omega[i],
            mass: g.mass[i],
            radius: s.volume_radius[i],
        }
    }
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
    /// The law's answer (its parts feed the books), its normal force that of the potential.
    pub law: ContactForce,
    /// The overlap the law was given (m): (1 - lambda) times the contact's reach at its start.
    pub overlap: f64,
    /// The narrow phase's contact.
    pub contact: PairContact,
}

/// The contact force between A and B over a step of `dt` (s), or None when they do not
/// overlap. `start` is where the midway iteration begins (the last step's midway point and
/// multiplier, or None for the line of centres); should it not converge, it starts again
/// ([`pair_contact_or_restart`]), and if no start converges the contact is taken at the best
/// point found, marked (`converged` false) for the solver to count. The history is the
/// law's, at the contact, and `reach` the contact's reach (m) when it began: 0 for a new
/// contact, which sets it. `precision` is the narrow phase's ([`Precision::Solver`] in the
/// solver).
///
/// The normal spring is that of a potential: U = k_n delta^2 / 2 with delta = (1 - lambda)
/// rho, rho the reach when the contact began, held while it lasts. lambda is the min-max of
/// the two gauges, so (envelope theorem) its gradient with respect to either grain's pose is
/// the gauge's own at the midway point, weighted 1 / (1 + mu^2): the force on A is
/// k_n delta (rho / reach) n at the midway point (the contact point lies on the same normal
/// line), exactly the potential's, and its work is the spring's energy. The overlap along
/// the normal line, which the law would otherwise take, is the same to first order but no
/// potential's: with it an elastic, frictionless collision of two blocky grains lost 0.8 %
/// of its energy whatever the step (`examples/superquadric_elastic_collision.rs`).
pub fn shaped_pair_force<L: ContactLaw>(
    law: &L,
    a: &ShapedBody,
    b: &ShapedBody,
    start: Option<(V3, f64)>,
    hist: &mut ContactHistory,
    reach: &mut f64,
    dt: f64,
    precision: Precision,
) -> (Option<ShapedForce>, PairContact) {
    let c = pair_contact_or_restart(&a.placed, &b.placed, start, precision);
    shaped_force_at(law, a, b, c, hist, reach, dt)
}

/// [`shaped_pair_force`] at the narrow phase's contact `c` between A and B (found by the
/// caller: the solver finds its contacts four at a time, `midway::solver_contacts`).
#[inline(always)]
pub fn shaped_force_at<L: ContactLaw>(
    law: &L,
    a: &ShapedBody,
    b: &ShapedBody,
    c: PairContact,
    hist: &mut ContactHistory,
    reach: &mut f64,
    dt: f64,
) -> (Option<ShapedForce>, PairContact) {
    match shaped_contact_input(a, b, c, reach, dt) {
        Ok((input, levers)) => {
            let f = law.force(&input, hist);
            (Some(shaped_force_from(f, input.overlap, levers, c, *reach)), c)
        }
        Err(c) => (None, c),
    }
}

/// The law's input for the narrow phase's contact `c` between A and B over a step of `dt`
/// (s), with the contact point's levers from A's and B's centres (m), `reach` (m) set to the
/// contact's reach where it begins; or, for a pair apart or with no usable geometry, the
/// contact as the caller keeps it ([`shaped_force_at`] is this, the
/// law and [`shaped_force_from`]; the pair stage runs the law between, four contacts at a
/// time).
#[inline(always)]
pub fn shaped_contact_input(
    a: &ShapedBody,
    b: &ShapedBody,
    c: PairContact,
    reach: &mut f64,
    dt: f64,
) -> Result<(ContactInput, [V3; 2]), PairContact> {
    let (pa, pb) = (&a.placed, &b.placed);
    let finite = |v: V3| v.iter().all(|x| x.is_finite());
    // An unconverged contact is used only where its geometry is sane: a point within both
    // bounding spheres and an overlap below the smaller grain's size.
    let (ra, rb) = (pa.shape.bounding_radius(), pb.shape.bounding_radius());
    let sane = c.converged
        || ((c.point - pa.centre).norm() < ra
            && (c.point - pb.centre).norm() < rb
            && c.overlap < ra.min(rb));
    if !(c.overlap > 0.0
        && c.level < 1.0
        && c.overlap.is_finite()
        && c.reach.is_finite()
        && finite(c.normal)
        && finite(c.point)
        && sane)
    {
        // Apart, or (not converged, counted by the caller) no usable geometry.
        return Err(PairContact { converged: c.converged && c.overlap <= 0.0, ..c });
    }
    let n = c.normal;
    let (ra, rb) = (c.point - pa.centre, c.point - pb.centre);
    let v_rel = (a.vel + a.omega.cross(&ra)) - (b.vel + b.omega.cross(&rb));
    if !(*reach > 0.0) {
        *reach = c.reach;
    }
    let overlap = (1.0 - c.level) * *reach;
    let input = ContactInput {
        overlap,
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
    Ok((input, [ra, rb]))
}

/// The contact force from the law's answer `f` to an input of `overlap` (m) and the levers
/// `[ra, rb]` (m, [`shaped_contact_input`]) at the contact `c` between A and B, whose reach
/// began at `reach` (m).
#[inline(always)]
pub fn shaped_force_from(f: ContactForce, overlap: f64, levers: [V3; 2], c: PairContact, reach: f64) -> ShapedForce {
    let ContactForces { law, force, torque_a, torque_b } = contact_forces(f, levers, c.normal, c.reach, reach);
    ShapedForce { force, torque_a, torque_b, law, overlap, contact: c }
}

/// [`ShapedForce`]'s forces, from what they need of the contact: its normal and reach (m).
#[derive(Clone, Copy)]
pub(super) struct ContactForces {
    pub law: ContactForce,
    pub force: V3,
    pub torque_a: V3,
    pub torque_b: V3,
}

/// [`shaped_force_from`]'s forces alone, from the contact's `normal` (from B to A) and
/// `c_reach` (m, `PairContact::reach`): what the pair stage keeps of a contact while the law
/// runs.
#[inline(always)]
pub(super) fn contact_forces(mut f: ContactForce, [ra, rb]: [V3; 2], normal: V3, c_reach: f64, reach: f64) -> ContactForces {
    // The spring k_n delta scaled to the potential's gradient; the dashpot as the law has it,
    // and what a clamp at zero removes booked with it, as the law books its own clamp.
    let (s, spring) = (reach / c_reach, f.f_n - f.f_n_damp);
    let f_n = (f.f_n + (s - 1.0) * spring).max(0.0);
    f.f_n_damp = f_n - s * spring;
    f.f_n = f_n;
    let force = normal * f.f_n + f.f_t;
    ContactForces {
        force,
        torque_a: ra.cross(&force) + f.m_r,
        torque_b: -rb.cross(&force) - f.m_r,
        law: f,
    }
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
    seen: &mut Option<&mut dyn FnMut(&ContactInput, &ContactForce)>,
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
    if let Some(seen) = seen.as_mut() {
        seen(&input, &f);
    }
    let force = n * f.f_n + f.f_t;
    out.add(&f, n, r.cross(&force) + f.m_r, r.cross(&f.f_t_damp), x_c - wall.centre);
    out.add_normal_torque(r.cross(&(n * f.f_n_damp)));
}

/// The end walls: z = 0 facing +z and z = length facing -z.
fn end_walls(cyl: &CylinderWalls) -> [(usize, V3, f64); 2] {
    [(1, V3::z(), 0.0), (2, -V3::z(), cyl.length)]
}

/// Whether the bounding sphere of `p` reaches the end wall at z = `z` (m) facing `n`.
#[inline(always)]
fn end_in_reach(p: &Placed, n: V3, z: f64) -> bool {
    (V3::new(0.0, 0.0, z) - p.centre).dot(&n) + p.shape.bounding_radius() > 0.0
}

/// Whether the bounding sphere of `p` reaches the cylinder, or with `ends` an end wall: a
/// grain whose sphere stays off every wall cannot touch one ([`shaped_wall_forces`]).
#[inline(always)]
pub fn shaped_wall_reach(cyl: &CylinderWalls, wall: &WallMotion, p: &Placed, ends: bool) -> bool {
    let rel = p.centre - wall.centre;
    let rho = (rel.x * rel.x + rel.y * rel.y).sqrt();
    !(rho + p.shape.bounding_radius() < cyl.radius) || (ends && end_walls(cyl).iter().any(|&(_, n, z)| end_in_reach(p, n, z)))
}

/// A shaped grain's contacts with the container: the cylinder of radius `cyl.radius` about
/// the walls' axis (its deepest point is the grain's point farthest from the axis,
/// [`Superquadric::farthest_from_axis`](super::superquadric::Superquadric::farthest_from_axis)),
/// and with `ends` the planes z = 0 and z = `cyl.length` (the support point against each).
/// The contact point is midway between the grain's deepest point and the wall. None when it
/// touches no wall; histories as the sphere's ([`WallHistory`]). `seen`, when given, is
/// shown each contact's law input and answer (the grain report's dissipation rates).
#[allow(clippy::too_many_arguments)]
pub fn shaped_wall_forces<L: ContactLaw>(
    law: &L,
    cyl: &CylinderWalls,
    wall: &WallMotion,
    g: &ShapedBody,
    ends: bool,
    hist: &mut WallHistory,
    dt: f64,
    mut seen: Option<&mut dyn FnMut(&ContactInput, &ContactForce)>,
) -> Option<WallForces> {
    let p = &g.placed;
    let rel = p.centre - wall.centre;
    if hist.touching == 0 && !shaped_wall_reach(cyl, wall, p, ends) {
        hist.climb = Default::default();
        return None;
    }
    let mut out = WallForces::default();
    // The cylinder, in the walls' frame (axis through wall.centre).
    // The climbs to the deepest point only where the grain touched the cylinder at the last
    // step or the cheap bound leaves it a reach of the wall (the bound is over the climbs'
    // answer, so nothing else changes; a grain on the wall would pass it anyway).
    // They go on from where the last step's ended, but for a search from the radial
    // directions every few steps (`ClimbTrack`).
    let deepest = if hist.touching & 1 != 0 || p.shape.farthest_from_axis_bound(rel, &p.q) > cyl.radius {
        let turn = super::walls::ClimbTrack::turn(rel, g.vel - wall.velocity, g.omega, dt);
        let d = p.shape.farthest_from_axis_tracked(rel, &p.q, hist.climb.starts(turn));
        match d {
            Some(d) => hist.climb.after(d.ends, d.searched, turn),
            None => hist.climb = Default::default(),
        }
        d.map(|d| (d.point, d.distance))
    } else {
        hist.climb = Default::default();
        None
    };
    match deepest {
        Some((x, r)) if r > cyl.radius => {
            let radial = V3::new(x.x, x.y, 0.0) / r;
            let on_wall = V3::new(radial.x * cyl.radius, radial.y * cyl.radius, x.z);
            let x_c = wall.centre + (x + on_wall) * 0.5;
            hist.touching |= 1;
            wall_touch(law, wall, g, x_c, -radial, r - cyl.radius, &mut hist.h[0], dt, &mut out, &mut seen);
            out.touches_cylinder = true;
        }
        _ => hist.release(0),
    }
    if ends {
        for (k, n, z) in end_walls(cyl) {
            // The support point (six powers) only within the bounding sphere's reach.
            if !end_in_reach(p, n, z) {
                hist.release(k);
                continue;
            }
            // The grain's point farthest into the wall: the support point along -n.
            let s = p.centre + p.q * p.shape.support(p.q.inverse() * -n);
            let overlap = (V3::new(0.0, 0.0, z) - s).dot(&n);
            if overlap > 0.0 {
                hist.touching |= 1 << k;
                let x_c = V3::new(s.x, s.y, 0.5 * (s.z + z));
                wall_touch(law, wall, g, x_c, n, overlap, &mut hist.h[k], dt, &mut out, &mut seen);
            } else {
                hist.release(k);
            }
        }
    }
    Some(out)
}

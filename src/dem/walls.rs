//! Analytic container walls: the inner cylindrical surface (axis along z) and two end planes.
//!
//! The walls move rigidly: their axis passes through `centre`, which translates with
//! `velocity`, and they spin at `spin` about z. A grain-wall contact uses the wall's own velocity
//! at the contact point, v_c + omega x (q - c). Lengths in m, velocities in m/s.

use super::contact::{ContactForce, ContactHistory, ContactLaw, Losses, Springs};
use super::NormalTangential;
use super::narrow::{self, Contact};
use crate::V3;
use serde::{Deserialize, Serialize};

/// Geometry of the container's inside.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CylinderWalls {
    /// Inner radius (m).
    pub radius: f64,
    /// Inner length between the end walls at z = 0 and z = length (m).
    pub length: f64,
}

/// Rigid motion of the walls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WallMotion {
    /// A point of the axis at z = 0 (m).
    pub centre: V3,
    /// Velocity of the axis (m/s).
    pub velocity: V3,
    /// Spin about +z (rad/s).
    pub spin: f64,
}

impl WallMotion {
    /// Velocity of the wall material at point `q` (m/s).
    #[inline(always)]
    pub fn velocity_at(&self, q: V3) -> V3 {
        let r = q - self.centre;
        self.velocity + V3::new(-self.spin * r.y, self.spin * r.x, 0.0)
    }
}

/// One grain's wall contacts, summed.
#[derive(Clone, Copy, Debug, Default)]
pub struct WallForces {
    /// Contact force on the grain (N).
    pub f: V3,
    /// Contact torque on the grain (N m).
    pub torque: V3,
    /// Normal dashpot part of the force on the grain (N).
    pub damp_n: V3,
    /// Tangential dashpot part of the force on the grain (N).
    pub damp_t: V3,
    /// Torque of the tangential dashpot part on the grain (N m).
    pub damp_torque: V3,
    /// Torque of the normal dashpot part on the grain (N m): zero for a sphere, whose normal
    /// passes through its centre.
    pub damp_n_torque: V3,
    /// Force on the wall (N).
    pub on_wall: V3,
    /// z torque on the wall about its axis (N m).
    pub torque_on_wall: f64,
    /// Normal and tangential dashpot parts of the force on the wall (N).
    pub damp_on_wall: NormalTangential<V3>,
    /// Normal and tangential dashpot parts of the z torque on the wall (N m).
    pub damp_torque_on_wall: NormalTangential<f64>,
    /// Rolling dashpot torque on the grain (N m).
    pub damp_r: V3,
    /// Its reaction's z component on the walls (N m).
    pub damp_r_on_wall_z: f64,
    /// Elastic energy in the wall-contact springs, by kind (J).
    pub spring: Springs,
    /// Energy removed by the sliding and rolling caps (J).
    pub loss: Losses,
    /// The grain touches the cylindrical surface.
    pub touches_cylinder: bool,
}

/// Histories of one grain's contacts with the cylinder and the z = 0 and z = length walls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WallHistory {
    /// Contact histories: cylinder, z = 0 wall, z = length wall.
    pub h: [ContactHistory; 3],
    /// Bit k set while contact k is on (its history may be non-zero only then).
    pub touching: u8,
    /// A superquadric grain's climbs to its deepest point from the axis (unused for spheres).
    pub climb: ClimbTrack,
}

/// Where a superquadric grain's climbs to its point farthest from the axis ended at the last
/// step, for this step's to start from
/// ([`Superquadric::farthest_from_axis_tracked`](super::superquadric::Superquadric::farthest_from_axis_tracked)),
/// and since when. A deepest point born on a face turning flat against the wall is found only
/// by a search from the radial directions, so one is made once the grain has turned by
/// [`ClimbTrack::MOST_TURN`] about any axis relative to the wall's radial line since the
/// last, or after [`ClimbTrack::MOST_STEPS`] steps: a new deepest point is born shallower
/// than the one it will overtake, and overtakes it only after a further turn. In the test of
/// blocky grains tumbling at up to 1e-2 rad a step none is missed with a search every 2e-3 or
/// 3e-3 rad; every 4e-3, 6e-3 and 2e-2 rad the carried climbs fell short by up to 1.6e-8,
/// 1.3e-7 and 1.4e-6 m: the margin is a factor of 1.5 to 2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ClimbTrack {
    /// The deepest point's climb end and the other's (the same where there is one).
    pub ends: [super::superquadric::ClimbEnd; 2],
    /// Steps left before a search is due; 0 when `ends` hold nothing (a grain whose climbs
    /// did not run at the last step).
    pub warm_steps: u8,
    /// The turn since the last search (rad), by the bound [`ClimbTrack::turn`].
    pub turned: f32,
}

impl ClimbTrack {
    /// Most steps from one search to the next.
    pub const MOST_STEPS: u8 = 16;
    /// Most turn from one search to the next (rad).
    pub const MOST_TURN: f64 = 2e-3;

    /// How far a grain at `rel` (m, from the axis) moving at `v` (m/s, relative to the axis)
    /// and spinning at `omega` (rad/s) turns over `dt` (s) against the radial line through
    /// its centre, which turns about the axis at (rel x v)_z / rho^2 (rad): what moves its
    /// deepest points. A grain carried round with a spinning wall does not turn against it.
    pub fn turn(rel: V3, v: V3, omega: V3, dt: f64) -> f64 {
        let rho2 = (rel.x * rel.x + rel.y * rel.y).max(f64::MIN_POSITIVE);
        let about_axis = (rel.x * v.y - rel.y * v.x) / rho2;
        (omega - V3::new(0.0, 0.0, about_axis)).norm() * dt
    }

    /// Where this step's climbs start, for a turn `turn` (rad) over it: the last step's ends
    /// while they are carried, None when a search is due.
    pub fn starts(&self, turn: f64) -> Option<&[super::superquadric::ClimbEnd; 2]> {
        (self.warm_steps > 0 && self.turned as f64 + turn <= Self::MOST_TURN).then_some(&self.ends)
    }

    /// After this step's climbs, over a turn `turn` (rad): `searched` from the radial
    /// directions, or carried on.
    pub fn after(&mut self, ends: [super::superquadric::ClimbEnd; 2], searched: bool, turn: f64) {
        self.ends = ends;
        if searched {
            self.warm_steps = Self::MOST_STEPS - 1;
            self.turned = 0.0;
        } else {
            self.warm_steps -= 1;
            self.turned += turn as f32;
        }
    }

    /// Whether there is anything to carry to the next step.
    pub fn is_carried(&self) -> bool {
        self.warm_steps > 0
    }
}

impl WallHistory {
    /// Contact `k` is off: forget its history (only written when it was on).
    #[inline(always)]
    pub(crate) fn release(&mut self, k: usize) {
        if self.touching & (1 << k) != 0 {
            self.h[k] = ContactHistory::default();
            self.touching &= !(1 << k);
        }
    }
}

/// Grain state and step, as one wall contact needs them.
#[derive(Clone, Copy)]
struct GrainAt {
    v: V3,
    w: V3,
    dt: f64,
}

/// One contact `c` of grain `g` with a wall at point `q`: the law, then the sums.
#[inline(always)]
fn touch<L: ContactLaw>(
    law: &L,
    wall: &WallMotion,
    g: &GrainAt,
    h: &mut ContactHistory,
    c: &Contact,
    q: V3,
    out: &mut WallForces,
) {
    let input = c.against_wall(g.v, g.w, wall.velocity_at(q), V3::new(0.0, 0.0, wall.spin), g.dt);
    let f = law.force(&input, h);
    let n = c.normal;
    let torque = f.m_r - n.cross(&f.f_t) * c.arm_i;
    let damp_torque = -(n.cross(&f.f_t_damp) * c.arm_i);
    out.add(&f, n, torque, damp_torque, q - wall.centre);
}

impl WallForces {
    /// Adds one wall contact's answer `f` of the law, with normal `n` (from the wall into the
    /// grain), the torque on the grain about its centre and that torque's tangential dashpot
    /// part (N m), and the contact point's arm from the wall axis (m): the grain's sums, the
    /// wall's reactions and the books' parts. A sphere's normal passes through its centre; a
    /// shaped grain adds the normal dashpot's torque with [`WallForces::add_normal_torque`].
    #[inline(always)]
    pub(crate) fn add(&mut self, f: &ContactForce, n: V3, torque: V3, damp_torque: V3, arm: V3) {
        let force = n * f.f_n + f.f_t;
        let tz = |v: V3| arm.x * v.y - arm.y * v.x;
        self.f += force;
        self.torque += torque;
        let dn = n * f.f_n_damp;
        self.damp_n += dn;
        self.damp_t += f.f_t_damp;
        self.damp_torque += damp_torque;
        self.on_wall -= force;
        self.torque_on_wall -= tz(force) + f.m_r.z;
        self.damp_on_wall.normal -= dn;
        self.damp_on_wall.tangential -= f.f_t_damp;
        self.damp_torque_on_wall.normal -= tz(dn);
        self.damp_torque_on_wall.tangential -= tz(f.f_t_damp);
        self.damp_r += f.m_r_damp;
        self.damp_r_on_wall_z -= f.m_r_damp.z;
        self.spring.add(&f.spring);
        self.loss.add(&f.loss);
    }

    /// Adds the torque (N m) of a normal dashpot force whose line misses the grain's centre.
    #[inline(always)]
    pub(crate) fn add_normal_torque(&mut self, t: V3) {
        self.damp_n_torque += t;
    }
}

/// Contacts of one grain with the cylinder and (when `ends`) the end walls. `hist` holds the
/// history of the cylinder, z = 0 and z = length contacts. The geometry is the narrow phase's
/// ([`narrow`]); this function only routes each contact to the law and sums. None when the
/// grain touches no wall, as most grains do: their books then skip every wall term (all
/// zero, so the sums are the same to the bit).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn wall_contacts<L: ContactLaw>(
    cyl: &CylinderWalls,
    wall: &WallMotion,
    law: &L,
    p: V3,
    v: V3,
    w: V3,
    r: f64,
    m: f64,
    dt: f64,
    ends: bool,
    hist: &mut WallHistory,
) -> Option<WallForces> {
    let on_cylinder = narrow::sphere_in_cylinder(p - wall.centre, r, m, cyl.radius);
    if on_cylinder.is_none() && hist.touching == 0 && !(ends && (p.z < r || p.z + r > cyl.length)) {
        return None;
    }
    let mut out = WallForces::default();
    let g = GrainAt { v, w, dt };
    match on_cylinder {
        Some((c, q)) => {
            let q = V3::new(wall.centre.x + q.x, wall.centre.y + q.y, p.z);
            hist.touching |= 1;
            touch(law, wall, &g, &mut hist.h[0], &c, q, &mut out);
            out.touches_cylinder = true;
        }
        None => hist.release(0),
    }
    if ends {
        let planes = [
            (1, r - p.z, V3::z(), 0.0),
            (2, p.z + r - cyl.length, -V3::z(), cyl.length),
        ];
        for (k, overlap, n, z) in planes {
            match narrow::sphere_plane(overlap, n, r, m) {
                Some(c) => {
                    hist.touching |= 1 << k;
                    touch(law, wall, &g, &mut hist.h[k], &c, V3::new(p.x, p.y, z), &mut out);
                }
                None => hist.release(k),
            }
        }
    }
    Some(out)
}

//! The narrow phase: where two bodies touch. Each function takes the geometry of a pair the
//! broad phase (the neighbour list) proposed and returns the contact a law needs: the unit
//! normal, the overlap, the lever arms from each centre to the contact point, the contact point
//! on a wall, and the effective mass and radius of curvature. It holds no force model, so a
//! law ([`super::contact::ContactLaw`]) and a shape are changed apart: a superquadric narrow
//! phase returns the same [`Contact`] (its lever arms then leave the normal, see
//! [`Contact::arm_i`]), and the stages call it where they call these.
//!
//! Kinematics that turn a contact and the bodies' motion into the law's input live here too,
//! one function per kind of partner, so the force stages do no geometry. Lengths in m, masses
//! in kg, velocities in m/s.

use super::contact::ContactInput;
use crate::V3;

/// One contact, seen from body `i`.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// Unit normal from the partner towards body `i`.
    pub normal: V3,
    /// Overlap along the normal (m), > 0.
    pub overlap: f64,
    /// Distance from `i`'s centre to the contact point along -normal (m): the lever arm of
    /// a sphere, whose arm is -normal * arm_i. (A non-spherical shape adds an arm off the
    /// normal; the kinematics below are where it enters.)
    pub arm_i: f64,
    /// The partner's lever arm along +normal (m); 0 for a wall.
    pub arm_j: f64,
    /// Effective mass m_i m_j / (m_i + m_j) (kg); m_i against a wall.
    pub m_eff: f64,
    /// Effective radius of curvature R_i R_j / (R_i + R_j) (m); R_i against a flat or concave
    /// wall (its curvature is left out, as the law was calibrated).
    pub r_eff: f64,
    /// Effective rolling inertia 1 / (1 / I_i' + 1 / I_j') with I' = 7/5 m r^2, each sphere's
    /// moment of inertia about its contact point (kg m^2); I_i' against a wall.
    pub i_roll: f64,
}

/// Two spheres at separation `d` = p_i - p_j (periodic image already taken), `d2` = |d|^2,
/// radii `ri`, `rj` and masses `mi`, `mj`: the contact, or None when they do not overlap.
///
/// ```
/// use gsa::V3;
/// use gsa::dem::narrow::sphere_sphere;
/// let d = V3::new(1.5e-3, 0.0, 0.0); // centres 1.5 mm apart, radii 1 mm: 0.5 mm overlap
/// let c = sphere_sphere(d, d.norm_squared(), 1e-3, 1e-3, 2.0, 2.0).unwrap();
/// assert!((c.overlap - 0.5e-3).abs() < 1e-15 && (c.normal - V3::x()).norm() < 1e-15);
/// assert!((c.m_eff - 1.0).abs() < 1e-15 && (c.r_eff - 0.5e-3).abs() < 1e-18);
/// assert!(sphere_sphere(d * 2.0, 4.0 * d.norm_squared(), 1e-3, 1e-3, 2.0, 2.0).is_none());
/// ```
#[inline(always)]
pub fn sphere_sphere(d: V3, d2: f64, ri: f64, rj: f64, mi: f64, mj: f64) -> Option<Contact> {
    let rs = ri + rj;
    if d2 >= rs * rs {
        return None;
    }
    let dist = d2.sqrt();
    // One division gives 1/dist, m_eff and r_eff together.
    let (ms, inv) = (mi + mj, 1.0 / (dist * (mi + mj) * rs));
    Some(Contact {
        normal: d * (ms * rs * inv),
        overlap: rs - dist,
        arm_i: ri,
        arm_j: rj,
        m_eff: mi * mj * rs * dist * inv,
        r_eff: ri * rj * ms * dist * inv,
        i_roll: {
            let (a, b) = (mi * ri * ri, mj * rj * rj);
            1.4 * a * b / (a + b)
        },
    })
}

/// A sphere of radius `r`, mass `m`, at `rel` from the cylinder's axis point, inside a
/// cylinder of radius `radius` (axis along z): the contact and its point relative to the axis
/// point (x, y only; z is the sphere's), or None.
#[inline(always)]
pub fn sphere_in_cylinder(rel: V3, r: f64, m: f64, radius: f64) -> Option<(Contact, V3)> {
    let rho2 = rel.x * rel.x + rel.y * rel.y;
    let lim = radius - r;
    if lim > 0.0 && rho2 <= lim * lim {
        return None;
    }
    let rho = rho2.sqrt();
    let inv = 1.0 / rho;
    let u = V3::new(rel.x * inv, rel.y * inv, 0.0);
    let c = Contact {
        normal: -u,
        overlap: rho + r - radius,
        arm_i: r,
        arm_j: 0.0,
        m_eff: m,
        r_eff: r,
        i_roll: 1.4 * m * r * r,
    };
    Some((c, V3::new(u.x * radius, u.y * radius, 0.0)))
}

/// A sphere of radius `r`, mass `m` against a plane with unit normal `n` (pointing into the
/// grain space), `overlap` = r minus the centre's height above the plane (m): the contact,
/// or None when the overlap is not positive.
#[inline(always)]
pub fn sphere_plane(overlap: f64, n: V3, r: f64, m: f64) -> Option<Contact> {
    if overlap <= 0.0 {
        return None;
    }
    Some(Contact {
        normal: n,
        overlap,
        arm_i: r,
        arm_j: 0.0,
        m_eff: m,
        r_eff: r,
        i_roll: 1.4 * m * r * r,
    })
}

impl Contact {
    /// The law's input for a contact between two free bodies with velocities `vi`, `vj` and
    /// spins `wi`, `wj`, over a step `dt` (s).
    #[inline(always)]
    pub fn between_bodies(&self, vi: V3, vj: V3, wi: V3, wj: V3, dt: f64) -> ContactInput {
        ContactInput {
            overlap: self.overlap,
            normal: self.normal,
            v_rel: vi - vj - (wi * self.arm_i + wj * self.arm_j).cross(&self.normal),
            w_rel: wi - wj,
            m_eff: self.m_eff,
            r_eff: self.r_eff,
            i_roll: self.i_roll,
            dt,
        }
    }

    /// The law's input for a contact of a body (velocity `v`, spin `w`) with a rigid wall whose
    /// material moves at `v_wall` at the contact point and spins at `w_wall`, over `dt` (s).
    #[inline(always)]
    pub fn against_wall(&self, v: V3, w: V3, v_wall: V3, w_wall: V3, dt: f64) -> ContactInput {
        ContactInput {
            overlap: self.overlap,
            normal: self.normal,
            v_rel: v - (w * self.arm_i).cross(&self.normal) - v_wall,
            w_rel: w - w_wall,
            m_eff: self.m_eff,
            r_eff: self.r_eff,
            i_roll: self.i_roll,
            dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_pair_is_symmetric_and_its_kinematics_see_spin_at_the_contact_point() {
        let d = V3::new(0.3e-3, -0.4e-3, 1.2e-3);
        let (ri, rj, mi, mj) = (0.6e-3, 0.8e-3, 3e-6, 5e-6);
        let a = sphere_sphere(d, d.norm_squared(), ri, rj, mi, mj).unwrap();
        let b = sphere_sphere(-d, d.norm_squared(), rj, ri, mj, mi).unwrap();
        assert!((a.normal + b.normal).norm() < 1e-15);
        assert!((a.overlap - b.overlap).abs() < 1e-18);
        assert!((a.m_eff - mi * mj / (mi + mj)).abs() < 1e-20);
        assert!((a.r_eff - ri * rj / (ri + rj)).abs() < 1e-18);
        assert!((a.normal.norm() - 1.0).abs() < 1e-15);
        // Equal spins about the same axis: the contact points move together (pure rolling
        // of two gears is the opposite), so only the part along the normal is left out.
        let w = V3::new(0.0, 0.0, 100.0);
        let v = a.between_bodies(V3::zeros(), V3::zeros(), w, -w * (ri / rj), 1e-6);
        assert!(v.v_rel.norm() < 1e-15, "{}", v.v_rel);
    }

    #[test]
    fn walls_touch_only_inside_their_reach() {
        let (r, m, radius) = (1e-3, 1e-6, 10e-3);
        assert!(sphere_in_cylinder(V3::new(8.9e-3, 0.0, 0.0), r, m, radius).is_none());
        let (c, q) = sphere_in_cylinder(V3::new(0.0, -9.5e-3, 0.0), r, m, radius).unwrap();
        assert!((c.overlap - 0.5e-3).abs() < 1e-15);
        assert!((c.normal - V3::y()).norm() < 1e-15, "normal points inwards");
        assert!((q - V3::new(0.0, -radius, 0.0)).norm() < 1e-15);
        assert!(sphere_plane(0.0, V3::z(), r, m).is_none());
        let p = sphere_plane(0.2e-3, V3::z(), r, m).unwrap();
        assert_eq!((p.overlap, p.arm_i, p.arm_j), (0.2e-3, r, 0.0));
    }
}

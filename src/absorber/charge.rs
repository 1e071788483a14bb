//! Charge generation: grain count from fill level or mass, diameters and lattice placement
//! from a seed. Settling is done by the absorber, which owns the walls.

use crate::V3;
use crate::config::{AbsorberConfig, ChargeConfig};
use crate::dem::superquadric::Superquadric;
use nalgebra::UnitQuaternion;
use crate::dem::Grains;
use crate::error::ConfigError;
use crate::rng::Rng;

/// Mean mass of one grain (kg) for diameters uniform in [a, b] (m) and density `rho` (kg/m^3).
pub fn mean_grain_mass(a: f64, b: f64, rho: f64) -> f64 {
    // E[d^3] for d uniform on [a, b].
    let ed3 = if b > a {
        (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
    } else {
        a * a * a
    };
    rho * std::f64::consts::PI / 6.0 * ed3
}

/// Length of the simulated grain space (m): the slice if one is set, else the container.
pub fn simulated_length(cfg: &AbsorberConfig) -> f64 {
    cfg.charge.slice_length_m.unwrap_or(cfg.container.length_m)
}

/// Mass of the charge asked for in the whole container (kg): `charge_mass_kg`, or the fill
/// level at the bulk density, or the grain count at the mean grain mass; the grains placed
/// differ from it by a fraction of one grain.
pub fn asked_mass(cfg: &AbsorberConfig) -> f64 {
    let q = &cfg.charge;
    let c = &cfg.container;
    let share = simulated_length(cfg) / c.length_m;
    let m1 = mean_grain_mass(q.diameter_min_m, q.diameter_max_m, q.density_kg_m3);
    match (q.grain_count, q.charge_mass_kg, q.fill_level) {
        (Some(n), _, _) => n as f64 * m1 / share,
        (None, Some(m), _) => m,
        (None, None, f) => {
            let v = std::f64::consts::PI * c.inner_radius_m * c.inner_radius_m * c.length_m;
            f.unwrap_or(0.01) * v * q.bulk_density_kg_m3
        }
    }
}

/// Number of grains to simulate.
pub fn grain_count(cfg: &AbsorberConfig) -> usize {
    let q = &cfg.charge;
    if let Some(n) = q.grain_count {
        return n;
    }
    let share = simulated_length(cfg) / cfg.container.length_m;
    let m1 = mean_grain_mass(q.diameter_min_m, q.diameter_max_m, q.density_kg_m3);
    (asked_mass(cfg) * share / m1).round() as usize
}

/// Grains at rest on a lattice in the lowest part of the container whose axis passes through
/// `centre` (m), with seeded diameters and a small seeded jitter.
pub fn place(cfg: &AbsorberConfig, centre: V3) -> Result<Grains, ConfigError> {
    let q = &cfg.charge;
    let n = grain_count(cfg);
    let mut rng = Rng::new(q.seed);
    let radius: Vec<f64> = (0..n)
        .map(|_| 0.5 * rng.range(q.diameter_min_m, q.diameter_max_m.max(q.diameter_min_m)))
        .collect();
    let d = q.diameter_max_m;
    let gap = 0.02 * d;
    let s = d + gap;
    let ri = cfg.container.inner_radius_m;
    let length = simulated_length(cfg);
    let periodic = q.slice_length_m.is_some();
    // Hexagonal close packing: triangular layers stacked along the axis, alternately shifted
    // (ABAB), so the charge starts near its settled density and settles quickly.
    let layer = s * (2.0f64 / 3.0).sqrt();
    let (nz, dz, z0) = if periodic {
        let mut k = ((length / layer).floor() as usize).max(1);
        if k % 2 == 1 && k > 1 {
            k -= 1; // an even count keeps the ABAB stacking seamless across the period
        }
        (k, length / k as f64, 0.5 * length / k as f64)
    } else {
        (
            ((length - d - gap) / layer).floor() as usize + 1,
            layer,
            0.5 * d + gap,
        )
    };
    let rmax = ri - 0.5 * d - gap;
    let row_h = s * 3f64.sqrt() / 2.0;
    let mut sites: Vec<(f64, f64, usize)> = Vec::new();
    for k in 0..nz {
        let (ox, oy) = if k % 2 == 1 {
            (0.5 * s, s / (2.0 * 3f64.sqrt()))
        } else {
            (0.0, 0.0)
        };
        let mut row = 0usize;
        let mut y = -rmax;
        while y + oy <= rmax {
            let yy = y + oy;
            let off = if row % 2 == 1 { 0.5 * s } else { 0.0 } + ox;
            let half = (rmax * rmax - yy * yy).max(0.0).sqrt();
            let mut x = -((half + off) / s).floor() * s + off;
            while x <= half + 1e-15 {
                if x * x + yy * yy <= rmax * rmax {
                    sites.push((x, yy, k));
                }
                x += s;
            }
            y += row_h;
            row += 1;
        }
    }
    // Lowest first; within a height, outwards from the middle so the pile stays symmetric.
    sites.sort_by(|a, b| {
        a.1.total_cmp(&b.1)
            .then(a.0.abs().total_cmp(&b.0.abs()))
            .then(a.0.total_cmp(&b.0))
            .then(a.2.cmp(&b.2))
    });
    let capacity = sites.len();
    let jitter: Vec<(f64, f64)> = (0..capacity.min(n))
        .map(|_| (rng.range(-0.4, 0.4) * gap, rng.range(-0.4, 0.4) * gap))
        .collect();
    let at = |k: usize| {
        let (x, y, layer) = sites[k];
        let (jx, jz) = jitter.get(k).copied().unwrap_or((0.0, 0.0));
        V3::new(centre.x + x + jx, centre.y + y, z0 + layer as f64 * dz + jz)
    };
    if q.superquadric == 1 {
        let room = Room {
            centre,
            radius: ri,
            length,
            periodic,
            gap,
        };
        let sites: Vec<V3> = (0..capacity).map(at).collect();
        return place_shaped(cfg, &sites, &radius, &room);
    }
    if n > capacity {
        let cap_fill = cfg.charge.fill_level.unwrap_or(0.01) * capacity as f64 / n as f64;
        return Err(ConfigError::new(
            "charge",
            format!("{n} grains"),
            format!(
                "at most {capacity} grains fit the start-up lattice (about fill_level {cap_fill:.2}); lower the fill or the grain size"
            ),
        ));
    }
    let pos = (0..n).map(at).collect();
    Ok(Grains::new(pos, radius, q.density_kg_m3))
}

/// The grain space a charge is placed in: the cylinder of `radius` (m) about the axis through
/// `centre`, `length` (m) long from z = 0, periodic along z or closed by end walls.
struct Room {
    centre: V3,
    radius: f64,
    length: f64,
    periodic: bool,
    /// Clearance kept from walls and between grains at placement (m).
    gap: f64,
}

/// Superquadric grains placed one by one on the sphere lattice's `sites` (lowest first): each
/// takes the next site where, in one of a few seeded orientations, it clears the walls and
/// every grain placed before it. The midway scale lambda > 1 of a pair is an exact test that
/// two shapes are apart; a margin on it keeps them a little apart. Sites where no
/// orientation fits are left empty, so the charge starts looser than the spheres' and settles
/// a little further.
fn place_shaped(cfg: &AbsorberConfig, sites: &[V3], radius: &[f64], room: &Room) -> Result<Grains, ConfigError> {
    use crate::dem::midway::{Placed, pair_contact};
    let q = &cfg.charge;
    let n = radius.len();
    let (shape, mut orient) = shapes(q, radius);
    let mut rng = Rng::new(q.seed ^ 0x2545_f491_4f6c_dd1d);
    let reach = shape.iter().map(|s| s.bounding_radius()).fold(0.0, f64::max);
    // Grains placed so far, by cell of at least the largest bounding diameter; along a
    // periodic axis the cells divide the period, and neighbours wrap.
    let cell = 2.0 * reach + room.gap;
    let nz = if room.periodic { ((room.length / cell).floor() as i64).max(1) } else { i64::MAX };
    let cell_z = if room.periodic { room.length / nz as f64 } else { cell };
    let key = |p: V3| {
        let z = (p.z / cell_z).floor() as i64;
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64, if room.periodic { z.rem_euclid(nz) } else { z })
    };
    let period = if room.periodic { room.length } else { f64::INFINITY };
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = Default::default();
    let mut pos: Vec<V3> = Vec::with_capacity(n);
    let mut next_site = 0;
    const TRIES: usize = 6;
    for i in 0..n {
        let s = &shape[i];
        let mut placed = false;
        while !placed && next_site < sites.len() {
            let p = sites[next_site];
            next_site += 1;
            let (cx, cy, cz) = key(p);
            let zs: Vec<i64> = if nz < 3 {
                (0..nz).collect()
            } else if room.periodic {
                vec![(cz - 1).rem_euclid(nz), cz, (cz + 1).rem_euclid(nz)]
            } else {
                vec![cz - 1, cz, cz + 1]
            };
            let mut near: Vec<usize> = Vec::new();
            for x in cx - 1..=cx + 1 {
                for y in cy - 1..=cy + 1 {
                    for &z in &zs {
                        near.extend(grid.get(&(x, y, z)).into_iter().flatten());
                    }
                }
            }
            for t in 0..TRIES {
                let qi = if t == 0 { orient[i] } else { random_orientation(&mut rng) };
                let me = Placed { shape: s, centre: p, q: qi };
                if !clears_walls(&me, room) {
                    continue;
                }
                let clear = near.iter().all(|&j| {
                    let mut d = pos[j] - p;
                    d.z = crate::dem::min_image(d.z, period);
                    let other = Placed { shape: &shape[j], centre: p + d, q: orient[j] };
                    d.norm() > s.bounding_radius() + shape[j].bounding_radius() + room.gap
                        || pair_contact(&me, &other).level > 1.0 + room.gap / reach
                });
                if clear {
                    orient[i] = qi;
                    grid.entry((cx, cy, cz)).or_default().push(i);
                    pos.push(p);
                    placed = true;
                    break;
                }
            }
        }
        if !placed {
            let share = i as f64 / n as f64;
            return Err(ConfigError::new(
                "charge",
                format!("{n} grains"),
                format!(
                    "only {i} superquadric grains fit the start-up lattice ({:.0} % of the charge); lower the fill, the grain size or the elongation",
                    100.0 * share
                ),
            ));
        }
    }
    Ok(Grains::shaped(pos, shape, orient, q.density_kg_m3))
}

/// True when the placed shape `g` keeps the room's clearance from its cylinder and, when
/// closed, its end walls.
fn clears_walls(g: &crate::dem::midway::Placed, room: &Room) -> bool {
    let rel = g.centre - room.centre;
    let rho = g
        .shape
        .farthest_from_axis(rel, &g.q)
        .map_or((rel.x * rel.x + rel.y * rel.y).sqrt() + g.shape.bounding_radius(), |(_, r)| r);
    if rho > room.radius - room.gap {
        return false;
    }
    if room.periodic {
        return true;
    }
    let up = g.q * g.shape.support(g.q.inverse() * V3::z());
    let down = g.q * g.shape.support(g.q.inverse() * -V3::z());
    g.centre.z + down.z >= room.gap && g.centre.z + up.z <= room.length - room.gap
}

/// A rotation drawn uniform over all rotations (Shoemake's method).
fn random_orientation(rng: &mut Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3) = (rng.uniform(), rng.uniform(), rng.uniform());
    let tau = 2.0 * std::f64::consts::PI;
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        s2 * (tau * u3).cos(),
        s1 * (tau * u2).sin(),
        s1 * (tau * u2).cos(),
        s2 * (tau * u3).sin(),
    ))
}

/// Superquadric shapes of the volumes of spheres of radii `radius` (m), drawn from the ranges
/// of `q`, and random orientations (uniform over rotations, Shoemake's method), from a
/// stream of their own: the diameters and sites are those of the sphere charge of the same
/// seed.
pub fn shapes(q: &ChargeConfig, radius: &[f64]) -> (Vec<Superquadric>, Vec<UnitQuaternion<f64>>) {
    let r = &q.shape;
    let mut rng = Rng::new(q.seed ^ 0x5bd1_e995_0000_0001);
    let mut shape = Vec::with_capacity(radius.len());
    let mut orient = Vec::with_capacity(radius.len());
    for &rv in radius {
        let b = rng.range(r.aspect_b_min, r.aspect_b_max);
        let c = rng.range(r.aspect_c_min, r.aspect_c_max).min(b);
        let n1 = rng.range(r.blockiness_n1_min, r.blockiness_n1_max);
        let n2 = rng.range(r.blockiness_n2_min, r.blockiness_n2_max);
        let unit = Superquadric::new(V3::new(1.0, b, c), n1, n2).expect("ranges checked");
        // a^3 k = 4/3 pi r^3 with k the volume of the shape of unit a.
        let a = rv * (4.0 / 3.0 * std::f64::consts::PI / unit.volume()).cbrt();
        shape.push(Superquadric::new(V3::new(a, a * b, a * c), n1, n2).expect("ranges checked"));
        orient.push(random_orientation(&mut rng));
    }
    (shape, orient)
}

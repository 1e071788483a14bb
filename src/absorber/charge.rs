//! Charge generation: grain count from fill level or mass, diameters and lattice placement
//! from a seed. Settling is done by the absorber, which owns the walls.

use crate::V3;
use crate::config::AbsorberConfig;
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
    let mut pos = Vec::with_capacity(n);
    for &(x, y, k) in sites.iter().take(n) {
        let jx = rng.range(-0.4, 0.4) * gap;
        let jz = rng.range(-0.4, 0.4) * gap;
        pos.push(V3::new(
            centre.x + x + jx,
            centre.y + y,
            z0 + k as f64 * dz + jz,
        ));
    }
    Ok(Grains::new(pos, radius, q.density_kg_m3))
}

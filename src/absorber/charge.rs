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
    let ed3 = if b > a { (b.powi(4) - a.powi(4)) / (4.0 * (b - a)) } else { a * a * a };
    rho * std::f64::consts::PI / 6.0 * ed3
}

/// Length of the simulated grain space (m): the slice if one is set, else the container.
pub fn simulated_length(cfg: &AbsorberConfig) -> f64 {
    cfg.charge.slice_length_m.unwrap_or(cfg.container.length_m)
}

/// Number of grains to simulate.
pub fn grain_count(cfg: &AbsorberConfig) -> usize {
    let q = &cfg.charge;
    let c = &cfg.container;
    let share = simulated_length(cfg) / c.length_m;
    let m1 = mean_grain_mass(q.diameter_min_m, q.diameter_max_m, q.density_kg_m3);
    if let Some(n) = q.grain_count {
        return n;
    }
    let mass = match (q.charge_mass_kg, q.fill_level) {
        (Some(m), _) => m,
        (None, f) => {
            let v = std::f64::consts::PI * c.inner_radius_m * c.inner_radius_m * c.length_m;
            f.unwrap_or(0.01) * v * q.bulk_density_kg_m3
        }
    };
    (mass * share / m1).round() as usize
}

/// Grains at rest on a lattice in the lowest part of the container whose axis passes through
/// `centre` (m), with seeded diameters and a small seeded jitter.
pub fn place(cfg: &AbsorberConfig, centre: V3) -> Result<Grains, ConfigError> {
    let q = &cfg.charge;
    let n = grain_count(cfg);
    let mut rng = Rng::new(q.seed);
    let radius: Vec<f64> = (0..n).map(|_| 0.5 * rng.range(q.diameter_min_m, q.diameter_max_m.max(q.diameter_min_m))).collect();
    let d = q.diameter_max_m;
    let gap = 0.02 * d;
    let s = d + gap;
    let ri = cfg.container.inner_radius_m;
    let length = simulated_length(cfg);
    let periodic = q.slice_length_m.is_some();
    // Axial layers: spaced evenly over a period, or inside the end walls.
    let nz = if periodic { (length / s).floor() as usize } else { ((length - d - gap) / s).floor() as usize + 1 };
    let dz = if periodic { length / nz as f64 } else { s };
    let z0 = if periodic { 0.5 * dz } else { 0.5 * d + gap };
    // Triangular lattice in the cross-section, rows bottom up.
    let rmax = ri - 0.5 * d - gap;
    let row_h = s * 3f64.sqrt() / 2.0;
    let mut sites: Vec<(f64, f64)> = Vec::new();
    let mut y = -rmax;
    let mut row = 0usize;
    while y <= rmax {
        let off = if row % 2 == 1 { 0.5 * s } else { 0.0 };
        let half = (rmax * rmax - y * y).max(0.0).sqrt();
        let mut x = -((half - off) / s).floor() * s - off;
        while x <= half + 1e-15 {
            if x * x + y * y <= rmax * rmax {
                sites.push((x, y));
            }
            x += s;
        }
        y += row_h;
        row += 1;
    }
    // Lowest first; within a row, outwards from the middle so the pile stays symmetric.
    sites.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.abs().total_cmp(&b.0.abs())).then(a.0.total_cmp(&b.0)));
    let capacity = sites.len() * nz;
    if n > capacity {
        let cap_fill = cfg.charge.fill_level.unwrap_or(0.01) * capacity as f64 / n as f64;
        return Err(ConfigError::new(
            "charge",
            format!("{n} grains"),
            format!("at most {capacity} grains fit the start-up lattice (about fill_level {cap_fill:.2}); lower the fill or the grain size"),
        ));
    }
    let mut pos = Vec::with_capacity(n);
    'outer: for &(x, y) in &sites {
        for k in 0..nz {
            if pos.len() == n {
                break 'outer;
            }
            let jx = rng.range(-0.4, 0.4) * gap;
            let jz = rng.range(-0.4, 0.4) * gap;
            pos.push(V3::new(centre.x + x + jx, centre.y + y, z0 + k as f64 * dz + jz));
        }
    }
    Ok(Grains::new(pos, radius, q.density_kg_m3))
}

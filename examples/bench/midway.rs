//! Cost of the superquadric narrow phase (the midway point) per pair, beside the sphere's.
//! Pairs of turned blocky grains 0.8-1.4 mm across, each placed 2 % into its partner (the
//! common scale 0.98), as contacts in a settled bed are. Prints microseconds per pair, Newton
//! iterations, cold (from the line of centres) and warm (from the midway point of the step
//! before, the partner moved by 0.5 um and turned by 5e-5 rad, a step of 5e-6 s at 0.1 m/s and
//! 10 rad/s), and the sphere pair's figure on the same machine.
//! Run: cargo run --release --example midway_bench
use gsa::V3;
use gsa::dem::midway::{Placed, pair_contact, pair_contact_from};
use gsa::dem::narrow::sphere_sphere;
use gsa::dem::superquadric::Superquadric;
use nalgebra::UnitQuaternion;
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let mut seed = 2026u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let shapes: Vec<Superquadric> = (0..8)
        .map(|_| {
            let h = V3::new(0.55e-3 + 0.15e-3 * next(), 0.5e-3 + 0.1e-3 * next(), 0.4e-3 + 0.1e-3 * next());
            Superquadric::new(h, 5.0 + 3.0 * next(), 5.0 + 3.0 * next()).unwrap()
        })
        .collect();
    let mut pairs = Vec::new();
    for k in 0..400 {
        let (a, b) = (&shapes[k % 8], &shapes[(k * 3 + 1) % 8]);
        let qa = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let qb = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let dir = V3::new(next(), next(), next()).normalize();
        let pa = Placed { shape: a, centre: V3::zeros(), q: qa };
        let (mut lo, mut hi) = (0.0, 3e-3);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            let l = pair_contact(&pa, &Placed { shape: b, centre: dir * mid, q: qb }).level;
            if l < 0.98 { lo = mid } else { hi = mid }
        }
        pairs.push((pa, Placed { shape: b, centre: dir * lo, q: qb }));
    }
    let rounds = 50;
    let t0 = Instant::now();
    let (mut iterations, mut failed, mut overlap) = (0u64, 0u64, 0.0);
    for _ in 0..rounds {
        for (a, b) in &pairs {
            let c = pair_contact(black_box(a), black_box(b));
            iterations += c.iterations as u64;
            failed += (!c.converged) as u64;
            overlap += c.overlap;
        }
    }
    let n = (rounds * pairs.len()) as f64;
    let us = t0.elapsed().as_secs_f64() / n * 1e6;
    // Warm: the last step's midway point, the partner a step further on.
    let moved: Vec<_> = pairs
        .iter()
        .map(|(a, b)| {
            let c = pair_contact(a, b);
            let turn = UnitQuaternion::from_scaled_axis(V3::new(next(), next(), next()).normalize() * 5e-5);
            let b2 = Placed { centre: b.centre + V3::new(next(), next(), next()).normalize() * 0.5e-6, q: turn * b.q, ..*b };
            (*a, b2, c.midway, c.mu)
        })
        .collect();
    let t2 = Instant::now();
    let (mut warm_iterations, mut warm_failed) = (0u64, 0u64);
    for _ in 0..rounds {
        for (a, b, x, mu) in &moved {
            let c = pair_contact_from(black_box(a), black_box(b), *x, *mu);
            warm_iterations += c.iterations as u64;
            warm_failed += (!c.converged) as u64;
        }
    }
    let us_warm = t2.elapsed().as_secs_f64() / n * 1e6;
    // The sphere pair: the same count of calls of its narrow phase.
    let spheres: Vec<(V3, f64)> = (0..400).map(|_| (V3::new(next(), next(), next()) * 0.7e-3, 0.5e-3 + 0.2e-3 * next())).collect();
    let t1 = Instant::now();
    let mut s = 0.0;
    for _ in 0..rounds * 100 {
        for (d, r) in &spheres {
            if let Some(c) = sphere_sphere(black_box(*d), d.norm_squared(), *r, 0.6e-3, 1e-6, 1.2e-6) {
                s += c.overlap;
            }
        }
    }
    let us_s = t1.elapsed().as_secs_f64() / (n * 100.0) * 1e6;
    println!(
        "midway point: {:.2} us per pair, {:.1} Newton iterations on average, {failed} of {n} not converged (mean overlap {:.2} um)",
        us,
        iterations as f64 / n,
        overlap / n * 1e6
    );
    println!(
        "midway point, warm start: {:.2} us per pair, {:.1} Newton iterations on average, {warm_failed} of {n} not converged",
        us_warm,
        warm_iterations as f64 / n
    );
    println!("sphere pair: {:.4} us per pair ({:.0} times cheaper); checksum {s:.3e}", us_s, us / us_s);
}

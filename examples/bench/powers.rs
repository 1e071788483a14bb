//! The superquadric solver's powers, `gsa::dem::superquadric::power` (exp2(y log2 x)), against
//! libm's `pow` (`f64::powf`): nanoseconds a call over a loop of independent powers of the
//! gauges' kind (bases 0.05-0.95, an exponent of 1.37), one thread, and their largest
//! relative difference over 2e6 seeded random bases and exponents in [-2, 98], for bases in
//! [0.5, 1.5] (those that place a surface) and in [1e-3, 1].
//! Run: cargo run --release --example powers_bench
use gsa::dem::superquadric::power;
use std::hint::black_box;
use std::time::Instant;

fn ns_per_call(xs: &[f64], y: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
    let rounds = 2000;
    let t = Instant::now();
    let mut sum = 0.0;
    for _ in 0..rounds {
        for &x in black_box(xs) {
            sum += f(x, black_box(y));
        }
    }
    black_box(sum);
    t.elapsed().as_secs_f64() / (rounds * xs.len()) as f64 * 1e9
}

fn main() {
    let xs: Vec<f64> = (0..4096).map(|i| 0.05 + i as f64 * 0.9 / 4096.0).collect();
    for pass in 1..=2 {
        let p = ns_per_call(&xs, 1.37, f64::powf);
        let q = ns_per_call(&xs, 1.37, power);
        println!("pass {pass}: libm pow {p:.2} ns a call, exp2(y log2 x) {q:.2} ns ({:.0} % of pow's time)", 100.0 * q / p);
    }
    // xorshift64, seeded: the same samples on every run.
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut near, mut small) = (0.0f64, 0.0f64);
    for _ in 0..2_000_000 {
        let (a, y) = (next(), -2.0 + 100.0 * next());
        let rel = |x: f64| {
            let p = x.powf(y);
            if p == 0.0 || !p.is_finite() { 0.0 } else { ((power(x, y) - p) / p).abs() }
        };
        near = near.max(rel(0.5 + a));
        small = small.max(rel(10f64.powf(-3.0 * a)));
    }
    println!("largest relative difference from pow, exponents in [-2, 98]: {near:.2e} for bases in [0.5, 1.5], {small:.2e} in [1e-3, 1]");
}

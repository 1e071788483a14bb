//! What one fork-join of the DEM stages' kind costs on two rayon threads: 45 blocks (the
//! bench slice's 11 495 grains in blocks of 256) mapped in parallel and collected in block
//! order, as each stage does, with about 20 us and about 200 us of work in all (a two-thread
//! step's drift and gather stages are of these sizes). Prints the parallel time, the serial
//! time and half of it, the ideal, in microseconds; their difference is the fork-join's
//! cost, which a persistent worker team (one parallel region per step) could at best save.
//! Run: cargo run --release --example fork_join_bench
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

fn work(b: usize, n: usize) -> u64 {
    let mut x = b as u64;
    for i in 0..n {
        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(i as u64);
    }
    x
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool of two threads");
    let blocks: Vec<usize> = (0..45).collect();
    pool.install(|| {
        for (label, n) in [("about 20 us", 1500usize), ("about 200 us", 15_000)] {
            let reps = 5000;
            let t = Instant::now();
            for _ in 0..reps {
                let v: Vec<u64> = blocks.par_iter().map(|&b| work(b, black_box(n))).collect();
                black_box(v);
            }
            let par = t.elapsed().as_secs_f64() / reps as f64 * 1e6;
            let t = Instant::now();
            for _ in 0..reps {
                let v: Vec<u64> = blocks.iter().map(|&b| work(b, black_box(n))).collect();
                black_box(v);
            }
            let ser = t.elapsed().as_secs_f64() / reps as f64 * 1e6;
            println!(
                "{label} of work: parallel {par:.1} us, serial {ser:.1} us, ideal {:.1} us: the fork-join costs {:.1} us",
                ser / 2.0,
                par - ser / 2.0
            );
        }
    });
}

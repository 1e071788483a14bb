use gsa::absorber::{Absorber, Input};
fn main() {
    let mut c = gsa::jobs::bench::drum_slice();
    c.solver.settle_max_s = 0.5; let t=std::time::Instant::now();
    let mut a = Absorber::new(&c).unwrap();
    println!("settle {:?} in {:.1}s", a.settle_report(), t.elapsed().as_secs_f64()); a.step(0.02, &Input::default()).unwrap(); println!("pairs per grain {:.2}", a.state().dem.pairs() as f64 / a.particles() as f64);
    let mut best = 0.0f64;
    for _ in 0..3 {
        let c0 = a.state().dem.counters;
        let t0 = std::time::Instant::now();
        a.step(1000.0 * 5e-6, &Input::default()).unwrap();
        let el = t0.elapsed().as_secs_f64();
        let c1 = a.state().dem.counters;
        let ps = 1000.0 * a.particles() as f64 / el;
        best = best.max(ps);
        let n = 1000.0;
        println!("{:.3e} ps/s: drift {:.0} rebuild {:.0} pair {:.0} gather {:.0} us/step; contacts/listed {:.2}", ps, (c1.timers.drift_s-c0.timers.drift_s)/n*1e6, (c1.timers.rebuild_s-c0.timers.rebuild_s)/n*1e6, (c1.timers.pair_s-c0.timers.pair_s)/n*1e6, (c1.timers.gather_s-c0.timers.gather_s)/n*1e6, (c1.contacts-c0.contacts) as f64/(c1.listed-c0.listed) as f64);
    }
    println!("best {best:.3e} particle-steps/s ({} grains)", a.particles());
}

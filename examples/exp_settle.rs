use gsa::V3;
use gsa::dem::{StepEnv, WallMotion};
fn main() {
    let mut c = gsa::jobs::bench::drum_slice();
    c.solver.settle_max_s = 0.0;
    let drag: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(40.0);
    let mut a = gsa::absorber::Absorber::new(&c).unwrap();
    let centre = a.track().at(0.0).c;
    let mut dem = a.state().dem.clone();
    let env = StepEnv { gravity: V3::new(0.0, -9.81, 0.0), frame_accel: V3::zeros(), wall: WallMotion { centre, velocity: V3::zeros(), spin: 0.0 }, dt: 5e-6, drag };
    let t0 = std::time::Instant::now();
    for k in 0..60 {
        let mut t = Default::default();
        for _ in 0..1000 { t = dem.step(&env); }
        let g = &dem.grains;
        let vmax = g.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let vrms = (g.vel.iter().map(|v| v.norm_squared()).sum::<f64>() / g.len() as f64).sqrt();
        if k % 5 == 4 { println!("t {:.3} vmax {:.2e} vrms {:.2e} contacts/grain {:.2} wall {:.2}s", (k+1) as f64 * 5e-3, vmax, vrms, 2.0 * t.gg_contacts as f64 / g.len() as f64, t0.elapsed().as_secs_f64()); }
    }
}

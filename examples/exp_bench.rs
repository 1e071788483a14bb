use gsa::absorber::{Absorber, Input};
fn main() {
    let mut c = gsa::config::AbsorberConfig::default();
    c.container.outer_radius_m = 0.040; c.container.inner_radius_m = 0.0375; c.container.length_m = 0.140; c.container.mass_kg = 0.2;
    c.charge.fill_level = Some(0.2); c.charge.slice_length_m = Some(0.02);
    c.solver.dt_s = 5e-6; c.solver.settle_max_s = 0.02;
    c.motion = gsa::config::MotionConfig::Spin { spin_rad_s: 20.0, ramp_s: 0.0 };
    let t0 = std::time::Instant::now();
    let mut a = Absorber::new(&c).unwrap();
    println!("grains {} build {:.2}s settle {:?}", a.particles(), t0.elapsed().as_secs_f64(), a.settle_report());
    let t0 = std::time::Instant::now();
    let s0 = a.dem_steps();
    a.step(2000.0 * 5e-6, &Input::default()).unwrap();
    let el = t0.elapsed().as_secs_f64();
    let ps = (a.dem_steps() - s0) as f64 * a.particles() as f64 / el;
    println!("{:.3e} particle-steps/s, {:.1} us/step, rebuilds {}", ps, el / (a.dem_steps()-s0) as f64 * 1e6, a.state().dem.counters.rebuilds);
}

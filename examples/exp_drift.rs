use gsa::absorber::{Absorber, Input};
fn main() {
    for frac in [20.0, 50.0, 100.0] {
    let mut c = gsa::config::AbsorberConfig::default();
    c.container.outer_radius_m = 0.011; c.container.inner_radius_m = 0.010; c.container.length_m = 0.012; c.container.mass_kg = 0.02;
    c.charge.grain_count = Some(150); c.charge.diameter_min_m = 1.6e-3; c.charge.diameter_max_m = 2.0e-3;
    c.motion = gsa::config::MotionConfig::Spin { spin_rad_s: 0.0, ramp_s: 0.0 };
    c.material.restitution = 1.0; c.material.friction = 0.0; c.material.wall_friction = 0.0;
    c.solver.settle_max_s = 0.0; c.solver.dt_fraction = frac;
    let mut a = Absorber::new(&c).unwrap();
    let dt = a.dem_dt();
    let mut line = String::new();
    for k in 0..10 { a.step(dt * 10000.0, &Input::default()).unwrap(); let e = a.energy(); line += &format!(" {:.2e}", e.balance_residual_j / a.state().books.kinetic_peak); let _ = k; }
    println!("frac {frac} dt {dt:.2e}:{line}");
    }
}

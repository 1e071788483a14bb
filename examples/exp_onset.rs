use gsa::V3;
use gsa::dem::contact::LinearSpringDashpot;
use gsa::dem::{CylinderWalls, Dem, Grains, StepEnv, WallMotion};
fn main() {
    for frac in [20.0, 50.0] {
        let mut sum = 0.0; let mut sum2 = 0.0; let n = 200;
        for k in 0..n {
            let d = 1.2e-3;
            let off = k as f64 / n as f64;
            let mut g = Grains::new(vec![V3::new(-0.6 * d, 0.0, 0.0), V3::new(0.6 * d, 0.0, 0.0)], vec![0.5 * d; 2], 2645.0);
            g.vel[0] = V3::new(0.1, 0.0, 0.0); g.vel[1] = V3::new(-0.1, 0.0, 0.0);
            let l = LinearSpringDashpot::new(600.0, 600.0*2.0/7.0, 1.0, 0.0, 0.0);
            let mut dem = Dem::new(g, l.clone(), l, None::<CylinderWalls>, None, 0.2 * d);
            let dt = dem.auto_dt(frac).unwrap();
            // random phase: advance by a fraction of a step first
            dem.step(&StepEnv { gravity: V3::zeros(), frame_accel: V3::zeros(), wall: WallMotion::default(), dt: dt * off.max(1e-6) });
            let e0 = dem.kinetic_energy();
            for _ in 0..2000 { dem.step(&StepEnv { gravity: V3::zeros(), frame_accel: V3::zeros(), wall: WallMotion::default(), dt }); }
            let r = dem.kinetic_energy() / e0 - 1.0;
            sum += r; sum2 += r * r;
        }
        println!("frac {frac}: mean {:.3e} rms {:.3e}", sum / n as f64, (sum2 / n as f64).sqrt());
    }
}

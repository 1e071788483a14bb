//! An elastic (e = 1), frictionless, oblique collision of two superquadric grains, and of two
//! sphere-shaped ones, stepped by the solver at three steps: the kinetic energy they keep.
//! Both keep it to the integrator's error, which shrinks with the step: the normal spring of
//! a superquadric contact is a potential's (docs/model.md section 6). With the overlap along
//! the normal line instead, the blocky pair lost 0.8 % whatever the step.
//! Run: cargo run --release --example superquadric_elastic_collision
use gsa::V3;
use gsa::dem::backend::Backend;
use gsa::dem::contact::LinearSpringDashpot;
use gsa::dem::superquadric::Superquadric;
use gsa::dem::{CylinderWalls, Dem, Grains, StepEnv};
use nalgebra::UnitQuaternion;

fn main() {
    let blocky = [
        Superquadric::new(V3::new(0.8e-3, 0.5e-3, 0.4e-3), 3.0, 4.0).unwrap(),
        Superquadric::new(V3::new(0.7e-3, 0.55e-3, 0.45e-3), 3.5, 3.0).unwrap(),
    ];
    let round = [
        Superquadric::sphere(0.55e-3).unwrap(),
        Superquadric::sphere(0.5e-3).unwrap(),
    ];
    for (name, shapes) in [("blocky", blocky), ("spheres", round)] {
        for offset in [0.3e-3, 0.6e-3] {
            for dt in [2e-6, 1e-6, 5e-7] {
                // 0.4 m/s head-on speed, centres offset sideways by `offset` (m), turned.
                let mut g = Grains::shaped(
                    vec![V3::new(-1.0e-3, 0.0, 0.0), V3::new(1.0e-3, offset, 0.0)],
                    shapes.to_vec(),
                    vec![
                        UnitQuaternion::from_scaled_axis(V3::new(0.3, 0.5, 0.2)),
                        UnitQuaternion::from_scaled_axis(V3::new(-0.4, 0.1, 0.6)),
                    ],
                    2645.0,
                );
                g.vel[0] = V3::new(0.2, 0.0, 0.0);
                g.vel[1] = V3::new(-0.2, 0.0, 0.0);
                let law = LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, 1.0, 0.0, 0.0);
                let mut d = Dem::new(g, law.clone(), law, None::<CylinderWalls>, None, 0.3e-3);
                let env = StepEnv::free(dt);
                let e0 = d.kinetic_energy();
                let mut contact_steps = 0;
                for _ in 0..(0.012 / dt) as usize {
                    contact_steps += d.step(&env).gg_contacts;
                }
                println!(
                    "{name:>7}, offset {:.1} mm, dt {dt:.1e} s: {contact_steps} steps in contact, kinetic energy kept {:+.3e} of it",
                    offset * 1e3,
                    (d.kinetic_energy() - e0) / e0
                );
            }
        }
    }
}

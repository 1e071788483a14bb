//! Superquadric grains in the solver (issue 14): a sphere-shaped superquadric against the
//! sphere code, the free tumbling body stepped by the solver, the energy books of a shaped
//! charge in a spinning drum, the same results for any thread count, a snapshot that
//! restores, and a heap of blocky grains that stands steeper than one of spheres.
use crate::common::{free_env, law, small_drum};
use gsa::V3;
use gsa::dem::backend::Backend;
use gsa::dem::superquadric::Superquadric;
use gsa::dem::{CylinderWalls, Dem, Grains, StepEnv};
use nalgebra::UnitQuaternion;

/// Spheres, and the same grains as superquadrics of the sphere's shape, in a closed cylinder
/// under gravity.
fn twins(n: usize, mu: f64) -> (Dem<gsa::dem::contact::LinearSpringDashpot>, Dem<gsa::dem::contact::LinearSpringDashpot>) {
    let mut pos = Vec::new();
    let mut radius = Vec::new();
    let mut state = 7u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // A loose column of grains that falls onto the cylinder's floor.
    for k in 0..n {
        let (row, col) = (k / 4, k % 4);
        pos.push(V3::new(-3e-3 + 2e-3 * col as f64, -6e-3 + 2.1e-3 * row as f64, 3e-3 + 1e-4 * next()));
        radius.push(0.8e-3 + 0.15e-3 * next());
    }
    let mut spheres = Grains::new(pos.clone(), radius.clone(), 2645.0);
    let shapes: Vec<Superquadric> = radius.iter().map(|&r| Superquadric::sphere(r).unwrap()).collect();
    let mut shaped = Grains::shaped(pos, shapes, vec![UnitQuaternion::identity(); n], 2645.0);
    // Thrown down, and a little sideways, so that they meet the floor and each other soon.
    for (k, (a, b)) in spheres.vel.iter_mut().zip(shaped.vel.iter_mut()).enumerate() {
        *a = V3::new(0.05 * ((k % 3) as f64 - 1.0), -0.3, 0.0);
        *b = *a;
    }
    let l = law(0.75, mu, 0.0);
    let walls = Some(CylinderWalls { radius: 8e-3, length: 6e-3 });
    (
        Dem::new(spheres, l.clone(), l.clone(), walls, None, 0.4e-3),
        Dem::new(shaped, l.clone(), l, walls, None, 0.4e-3),
    )
}

fn gravity_env(dt: f64) -> StepEnv {
    StepEnv {
        gravity: V3::new(0.0, -9.81, 0.0),
        ..free_env(dt)
    }
}

/// Steps the twins for `steps`; returns the largest position difference (m), the contact-steps
/// of the spheres and the steps at which the contact counts differ.
fn follow(mu: f64, steps: usize, exact: bool) -> (f64, usize, usize, f64, f64) {
    let (mut a, mut b) = twins(24, mu);
    b.exact_midway(exact);
    for (ma, mb) in a.grains.mass.iter().zip(&b.grains.mass) {
        assert!((ma - mb).abs() < 1e-12 * ma, "{ma} vs {mb}");
    }
    let env = gravity_env(2e-6);
    let (mut worst_pos, mut contacts, mut differ) = (0.0f64, 0usize, 0usize);
    for step in 0..steps {
        let ta = a.step(&env);
        let tb = b.step(&env);
        // The same contacts are found (the midway test is exact for spheres), but for a
        // grazing one that rounding puts on the other side of zero overlap.
        if (ta.gg_contacts, ta.wall_contacts) != (tb.gg_contacts, tb.wall_contacts) {
            differ += 1;
            assert!(
                ta.gg_contacts.abs_diff(tb.gg_contacts) + ta.wall_contacts.abs_diff(tb.wall_contacts) <= 1,
                "step {step}: {} and {} pair contacts, {} and {} on the walls",
                ta.gg_contacts,
                tb.gg_contacts,
                ta.wall_contacts,
                tb.wall_contacts
            );
        }
        contacts += ta.gg_contacts + ta.wall_contacts;
        for i in 0..a.grains.len() {
            worst_pos = worst_pos.max((a.grains.pos[i] - b.grains.pos[i]).norm());
        }
    }
    assert_eq!(b.counters.midway.unconverged, 0);
    (worst_pos, contacts, differ, a.kinetic_energy(), b.kinetic_energy())
}

#[test]
fn a_sphere_shaped_superquadric_charge_follows_the_sphere_code() {
    // Frictionless, where the two differ only by rounding: the normal force acts along the
    // line of centres in both. The narrow phase solved to rounding (`Dem::exact_midway`).
    let (pos, contacts, differ, ka, kb) = follow(0.0, 15000, true);
    eprintln!("mu 0: {contacts} contact-steps, counts differ at {differ}; positions within {pos:.2e} m; kinetic energy {ka:.6e} J against {kb:.6e} J");
    assert!(contacts > 2000, "the grains met {contacts} times");
    assert!(differ <= 5, "the contact counts differ at {differ} steps");
    assert!(pos < 1e-9, "{pos} m");
    assert_eq!(differ, 0);
    assert!((ka - kb).abs() <= 1e-6 * ka, "{ka} vs {kb}");
    // With friction they differ where the contact point sits: the sphere code puts each
    // grain's lever at its own surface, the shaped code both at the middle of the overlap, so
    // a tangential torque differs by overlap / (2 R), about 1 % at these impacts; over the
    // first impacts (2000 steps) the paths part by micrometres, and contacts begin and end a
    // step apart.
    let (pos, contacts, differ, ka, kb) = follow(0.5, 2000, true);
    eprintln!("mu 0.5: {contacts} contact-steps, counts differ at {differ}; positions within {pos:.2e} m; kinetic energy {ka:.6e} J against {kb:.6e} J");
    assert!(contacts > 200 && differ < 200, "{contacts} {differ}");
    assert!(pos < 2e-5, "{pos} m");
    assert!((ka - kb).abs() <= 0.02 * ka, "{ka} vs {kb}");
    // At the solver's own precision (normals to 1e-5): the same paths to 1e-9 m over the
    // first impacts; later each collision amplifies the difference, and only the charge's
    // energy is still the same.
    let (pos, contacts, differ, ..) = follow(0.0, 2000, false);
    eprintln!("solver's precision, mu 0, 2000 steps: {contacts} contact-steps, counts differ at {differ}; positions within {pos:.2e} m");
    assert!(contacts > 1000 && differ == 0 && pos < 1e-9, "{contacts} {differ} {pos}");
    let (pos, contacts, differ, ka, kb) = follow(0.0, 15000, false);
    eprintln!("solver's precision, mu 0, 15000 steps: {contacts} contact-steps, counts differ at {differ}; positions within {pos:.2e} m; kinetic energy {ka:.6e} J against {kb:.6e} J");
    assert!((ka - kb).abs() <= 1e-2 * ka, "{ka} vs {kb}");
}

#[test]
fn a_tumbling_grain_stepped_by_the_solver_keeps_its_angular_momentum_and_energy() {
    let shape = Superquadric::new(V3::new(1.2e-3, 0.8e-3, 0.5e-3), 4.0, 3.0).unwrap();
    let mut g = Grains::shaped(vec![V3::zeros()], vec![shape], vec![UnitQuaternion::identity()], 2645.0);
    // Spun about the intermediate axis, nudged: it flips over and over.
    let s = g.shapes.as_mut().unwrap();
    s.rot[0].pi = s.principal[0].component_mul(&V3::new(1e-2, 300.0, 1e-2));
    g.omega[0] = s.omega(0);
    let l = law(0.75, 0.5, 0.0);
    let mut d = Dem::new(g, l.clone(), l, None, None, 0.2e-3);
    let (l0, e0) = (
        d.grains.shapes.as_ref().unwrap().rot[0].angular_momentum(),
        d.kinetic_energy(),
    );
    let env = free_env(1e-5);
    let mut flips = 0;
    let mut last = 1.0;
    for _ in 0..60000 {
        d.step(&env);
        let s = d.grains.shapes.as_ref().unwrap();
        let axis_y = (s.rot[0].q * V3::y()).dot(&V3::y());
        if axis_y.signum() != last {
            flips += 1;
            last = axis_y.signum();
        }
    }
    let s = d.grains.shapes.as_ref().unwrap();
    let dl = (s.rot[0].angular_momentum() - l0).norm() / l0.norm();
    let de = (d.kinetic_energy() - e0).abs() / e0;
    eprintln!("{flips} flips; angular momentum error {dl:.1e}, energy error {de:.1e}");
    assert!(flips >= 2, "{flips} flips about the intermediate axis");
    assert!(dl < 1e-12, "{dl}");
    assert!(de < 1e-3, "{de}");
}

/// A drum job of a small charge of superquadric sand.
fn shaped_drum(n: usize) -> gsa::config::AbsorberConfig {
    let mut a = small_drum(n, 0.0);
    a.charge.superquadric = 1;
    a.charge.shape = gsa::jobs::bench::sand_shapes();
    a.container.length_m = 0.016;
    a.material.rolling_friction = 0.0;
    a.material.rolling_damping = 0.0;
    a.solver.settle_max_s = 0.3;
    a
}

#[test]
fn a_shaped_charge_in_a_spinning_drum_closes_its_energy_balance_and_reports_no_fallback() {
    let job = gsa::jobs::DrumJob {
        absorber: shaped_drum(60),
        drum: gsa::jobs::DrumSettings {
            speeds_rad_s: vec![15.0],
            ramp_s: 0.05,
            settle_s: 0.1,
            measure_s: 0.1,
            ..Default::default()
        },
    };
    let (s, _) = gsa::jobs::drum(&job, &|_| {}).unwrap();
    eprintln!("{:#?}", s.stats);
    assert!(s.stats.energy_balance_rel_error < 0.01, "{}", s.stats.energy_balance_rel_error);
    assert!(s.speeds[0].dissipation_w > 0.0);
}

#[test]
fn a_shaped_charge_steps_the_same_on_one_and_two_threads_and_restores_from_a_snapshot() {
    let cfg = shaped_drum(60);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut a = gsa::absorber::Absorber::new(&cfg).unwrap();
            a.step(0.02, &gsa::absorber::Input::default()).unwrap();
            a.state().dem.clone()
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(postcard::to_stdvec(&one).unwrap(), postcard::to_stdvec(&two).unwrap());
    // A snapshot restores whole, and steps on bit for bit.
    let env = gravity_env(1e-5);
    let restored = |d: &gsa::absorber::Bed| {
        let back: gsa::absorber::Bed = postcard::from_bytes(&postcard::to_stdvec(d).unwrap()).unwrap();
        back.check_consistent().unwrap();
        back
    };
    let (mut orig, mut back) = (one.clone(), restored(&one));
    for _ in 0..200 {
        orig.step(&env);
        back.step(&env);
    }
    assert_eq!(postcard::to_stdvec(&orig).unwrap(), postcard::to_stdvec(&back).unwrap());
    // And stirred (each grain thrown at up to 0.3 m/s), so that pairs come near and leave
    // between rebuilds, and the snapshot holds freed places of the pairs' records (not
    // saved: the restored charge builds its neighbour list anew, which packs them). The
    // grains (positions, velocities, spins, orientations and their momenta) are compared at
    // every step, not the lists, which the two charges now build at different steps.
    for (i, v) in orig.grains.vel.iter_mut().enumerate() {
        let k = i as f64;
        *v = V3::new((k * 0.7).sin(), (k * 1.3).cos(), (k * 2.1).sin()) * 0.3;
    }
    for _ in 0..30 {
        orig.step(&env);
    }
    let mut back = restored(&orig);
    for step in 0..200 {
        orig.step(&env);
        back.step(&env);
        let same = postcard::to_stdvec(&orig.grains).unwrap() == postcard::to_stdvec(&back.grains).unwrap();
        assert!(same, "the restored charge's grains differ at step {step}");
    }
}

#[test]
fn an_elastic_frictionless_collision_of_two_blocky_grains_keeps_its_energy() {
    // Oblique and off-centre, so that the grains spin up: the normal spring's potential
    // (docs/model.md section 6) must hand back all it took, through forces and torques.
    let shapes = vec![
        Superquadric::new(V3::new(0.8e-3, 0.5e-3, 0.4e-3), 3.0, 4.0).unwrap(),
        Superquadric::new(V3::new(0.7e-3, 0.55e-3, 0.45e-3), 3.5, 3.0).unwrap(),
    ];
    for (dt, offset) in [(1e-6, 0.3e-3), (5e-7, 0.3e-3), (1e-6, 0.6e-3)] {
        let mut g = Grains::shaped(
            vec![V3::new(-1.0e-3, 0.0, 0.0), V3::new(1.0e-3, offset, 0.0)],
            shapes.clone(),
            vec![
                UnitQuaternion::from_scaled_axis(V3::new(0.3, 0.5, 0.2)),
                UnitQuaternion::from_scaled_axis(V3::new(-0.4, 0.1, 0.6)),
            ],
            2645.0,
        );
        g.vel[0] = V3::new(0.2, 0.0, 0.0);
        g.vel[1] = V3::new(-0.2, 0.0, 0.0);
        let l = law(1.0, 0.0, 0.0);
        let mut d = Dem::new(g, l.clone(), l, None, None, 0.3e-3);
        let e0 = d.kinetic_energy();
        let mut contact_steps = 0;
        for _ in 0..(0.012 / dt) as usize {
            contact_steps += d.step(&free_env(dt)).gg_contacts;
        }
        let spin = d.grains.shapes.as_ref().unwrap().rot[0]
            .energy(d.grains.shapes.as_ref().unwrap().principal[0]);
        let kept = (d.kinetic_energy() - e0) / e0;
        eprintln!(
            "dt {dt:e}, offset {offset:e}: {contact_steps} steps in contact, kinetic energy kept {kept:+.2e}, spin energy of A {:.2e} of it",
            spin / e0
        );
        assert!(
            contact_steps > 50 && spin > 1e-3 * e0,
            "a glancing, spinning collision: {contact_steps} steps"
        );
        assert!(
            kept.abs() < 1e-4,
            "{kept:e} of the kinetic energy gained or lost"
        );
    }
}

#[test]
fn two_blocky_grains_meeting_head_on_in_the_solver_rebound_with_the_restitution_asked_for() {
    use gsa::dem::contact::{Collision, ContactLaw};
    // Each grain turned about the line of approach (x), by a different angle: each is
    // symmetric under a half turn about its own x axis, so the pair is too, and its common
    // normal lies along x, through both centres: head-on. Unequal shapes, blocky and flat.
    let shapes = vec![
        Superquadric::new(V3::new(0.7e-3, 0.5e-3, 0.4e-3), 5.0, 3.0).unwrap(),
        Superquadric::new(V3::new(0.6e-3, 0.55e-3, 0.35e-3), 3.0, 6.0).unwrap(),
    ];
    let turns = [
        UnitQuaternion::from_scaled_axis(V3::new(0.3, 0.0, 0.0)),
        UnitQuaternion::from_scaled_axis(V3::new(1.1, 0.0, 0.0)),
    ];
    for e in [0.5, 0.75, 0.95] {
        let mut g = Grains::shaped(
            vec![V3::new(-0.7e-3 - 1e-6, 0.0, 0.0), V3::new(0.6e-3 + 1e-6, 0.0, 0.0)],
            shapes.clone(),
            turns.to_vec(),
            2645.0,
        );
        let (ma, mb) = (g.mass[0], g.mass[1]);
        g.vel[0] = V3::new(0.05, 0.0, 0.0);
        g.vel[1] = V3::new(-0.05 * ma / mb, 0.0, 0.0);
        let l = law(e, 0.5, 0.0);
        let m_eff = ma * mb / (ma + mb);
        let dt = l.contact_time(&Collision::lightest(m_eff, 0.5e-3)) / 100.0;
        let mut d = Dem::new(g, l.clone(), l, None, None, 0.3e-3);
        let approach = d.grains.vel[0].x - d.grains.vel[1].x;
        let mut contact_steps = 0;
        for _ in 0..400 {
            contact_steps += d.step(&free_env(dt)).gg_contacts;
        }
        let rebound = (d.grains.vel[1].x - d.grains.vel[0].x) / approach;
        let s = d.grains.shapes.as_ref().unwrap();
        let spin = s.rot.iter().map(|r| r.pi.norm()).fold(0.0, f64::max);
        let sideways = d.grains.vel.iter().map(|v| v.y.abs() + v.z.abs()).fold(0.0, f64::max);
        eprintln!("e {e}: rebound {rebound:.5} after {contact_steps} steps in contact; spin {spin:.1e} kg m^2/s, sideways {sideways:.1e} m/s");
        assert!((50..300).contains(&contact_steps), "e {e}: {contact_steps} steps in contact");
        assert!((rebound - e).abs() < 5e-3, "e {e}: rebound {rebound}");
        // Momentum kept, and no spin or sideways motion from a head-on blow.
        let p = d.grains.vel[0] * ma + d.grains.vel[1] * mb;
        assert!(p.norm() < 1e-12 * 0.05 * ma, "momentum {p:?}");
        assert!(spin < 1e-18 && sideways < 1e-12, "e {e}: spin {spin:e}, sideways {sideways:e}");
        assert_eq!(d.counters.midway.unconverged, 0);
    }
}

/// A loose column of `n` blocky, elongated grains over the floor of a closed cylinder, falling.
fn falling_column(n: usize) -> Dem<gsa::dem::contact::LinearSpringDashpot> {
    let mut next = {
        let mut state = 3u64;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    };
    let (mut pos, mut shapes, mut q) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let (row, col) = (k / 4, k % 4);
        pos.push(V3::new(
            -3.3e-3 + 2.2e-3 * col as f64,
            -6e-3 + 2.2e-3 * row as f64,
            3e-3,
        ));
        let h = V3::new(
            0.9e-3,
            (0.5 + 0.3 * next()) * 1e-3,
            (0.4 + 0.1 * next()) * 1e-3,
        );
        shapes.push(Superquadric::new(h, 2.0 + 4.0 * next(), 2.0 + 6.0 * next()).unwrap());
        q.push(UnitQuaternion::from_scaled_axis(
            V3::new(next(), next(), next()) * 3.0,
        ));
    }
    let mut g = Grains::shaped(pos, shapes, q, 2645.0);
    for v in g.vel.iter_mut() {
        *v = V3::new(0.0, -0.3, 0.0);
    }
    let l = law(0.3, 0.5, 0.0);
    let walls = Some(CylinderWalls {
        radius: 8e-3,
        length: 6e-3,
    });
    Dem::new(g, l.clone(), l, walls, None, 0.4e-3)
}

#[test]
fn pairs_left_untested_by_their_clearance_or_travel_mark_are_apart_and_the_marks_change_nothing() {
    // The column falls and comes to rest in a heap, with every pair that the clearance
    // passes tested as well; and again with the travel marks, which pass most listed pairs
    // without reading either grain: the two runs must keep the same grains, bit for bit.
    let mut d = falling_column(40);
    let mut marked = falling_column(40);
    d.check_clearances(true);
    let env = gravity_env(2e-6);
    for step in 1..=20000 {
        d.step(&env);
        marked.step(&env);
        if step % 1000 == 0 {
            let same = postcard::to_stdvec(&d.grains).unwrap() == postcard::to_stdvec(&marked.grains).unwrap();
            assert!(same, "the grains differ with the travel marks at step {step}");
        }
    }
    let m = d.counters.midway;
    eprintln!("{m:?}; {} rebuilds", d.counters.rebuilds);
    assert_eq!(
        m.clearance_misses, 0,
        "pairs passed by their clearance were touching"
    );
    assert!(
        m.cleared > m.pairs,
        "the clearance passed {} pairs against {} iterated",
        m.cleared,
        m.pairs
    );
    assert!(
        d.counters.contacts > 20000,
        "{} contact-steps",
        d.counters.contacts
    );
    // Without the check the same pairs are iterated and cleared, most of the listed pairs on
    // their marks alone; with it, none.
    let w = marked.counters.midway;
    eprintln!("with the marks: {w:?}; {} listed pair-steps", marked.counters.listed);
    assert_eq!(m.passed, 0);
    assert_eq!((w.pairs, w.iterations, w.cleared, w.separated, w.boxed), (m.pairs, m.iterations, m.cleared, m.separated, m.boxed));
    assert!(
        w.passed * 2 > marked.counters.listed,
        "the marks passed {} of {} listed pair-steps",
        w.passed,
        marked.counters.listed
    );
}

#[test]
fn a_saved_state_of_spheres_is_refused_by_a_superquadric_absorber_and_the_reverse() {
    // Sphere-shaped superquadrics (the default ranges) against spheres: the same sizes, laws
    // and walls (the skin differs by the bounding radius's margin), refused by name.
    let mut shaped = small_drum(30, 0.0);
    shaped.charge.superquadric = 1;
    shaped.container.length_m = 0.016;
    let mut spheres = shaped.clone();
    spheres.charge.superquadric = 0;
    let (mut a, mut b) = (
        gsa::absorber::Absorber::new(&shaped).unwrap(),
        gsa::absorber::Absorber::new(&spheres).unwrap(),
    );
    // A snapshot carries its configuration and is refused on that; the bare state (what the
    // FMU's serialized state and the bridge restore) is checked on its own.
    let (sa, sb) = (a.state().clone(), b.state().clone());
    for (from, into) in [(sa, &mut b), (sb, &mut a)] {
        let e = into.restore_state(from).unwrap_err().to_string();
        assert!(
            e.contains("state") && e.contains("spheres against superquadrics"),
            "{e}"
        );
    }
}

/// The dynamic angle of repose (deg) of a small drum's charge, spheres or superquadric sand,
/// both without rolling resistance: shape alone.
fn repose_angle(superquadric: bool) -> f64 {
    let mut a = if superquadric { shaped_drum(200) } else { small_drum(200, 0.0) };
    a.container.length_m = 0.016;
    a.material.rolling_friction = 0.0;
    a.material.rolling_damping = 0.0;
    a.solver.settle_max_s = 0.3;
    let s = crate::common::slow_drum_repose(a, 0.5, 0.5);
    eprintln!(
        "{}: angle {:.1} deg, {}, balance {:.1e}",
        if superquadric { "superquadric sand" } else { "spheres" },
        s.angle_of_repose_deg,
        s.drum.regime,
        s.stats.energy_balance_rel_error
    );
    // As tight for the blocky grains as for spheres (both about 5e-4): a grain lying on a
    // face against the cylinder once met it at a saddle of its depth, and the jumps from one
    // deepest point to another left 7.4e-3 at every step size.
    assert!(s.stats.energy_balance_rel_error < 2e-3);
    s.angle_of_repose_deg
}

#[test]
fn a_heap_of_superquadric_sand_stands_steeper_than_one_of_spheres() {
    let (spheres, sand) = (repose_angle(false), repose_angle(true));
    assert!(sand > spheres + 3.0, "superquadric sand {sand} deg against {spheres} deg for spheres");
}

/// The numbers of the DataArray named `name` in a VTU file.
fn vtu_array(xml: &str, name: &str) -> Vec<f64> {
    let at = xml.find(&format!("Name=\"{name}\"")).unwrap_or_else(|| panic!("no {name}"));
    let body = &xml[at..];
    let (open, close) = (body.find('>').unwrap() + 1, body.find("</DataArray>").unwrap());
    body[open..close].split_whitespace().map(|x| x.parse().unwrap()).collect()
}

/// A small drum of 40 superquadric grains for the CLI, snapshots every 0.02 s of its 0.06 s.
pub(crate) const SHAPED_DRUM: &str = "[absorber.container]\nouter_radius_m = 0.011\ninner_radius_m = 0.010\nlength_m = 0.016\n\
               mass_kg = 0.02\n[absorber.charge]\ngrain_count = 40\ndiameter_min_m = 1.6e-3\n\
               diameter_max_m = 2.0e-3\nsuperquadric = 1\naspect_b_min = 0.7\naspect_b_max = 0.9\n\
               aspect_c_min = 0.5\naspect_c_max = 0.7\nblockiness_n1_min = 2.5\nblockiness_n1_max = 4.0\n\
               blockiness_n2_min = 2.5\nblockiness_n2_max = 4.0\n[absorber.solver]\nsettle_max_s = 0.1\n\
               [drum]\nspeeds_rad_s = [10.0]\nramp_s = 0.02\nsettle_s = 0.02\nmeasure_s = 0.02\n";

#[test]
fn a_shaped_drum_through_the_cli_writes_orientation_and_shape_and_reports_its_narrow_phase() {
    let dir = std::env::temp_dir().join(format!("gsa-shaped-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("drum.toml"), SHAPED_DRUM).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["drum", "--config", "drum.toml", "--out", "out", "--snapshots", "0.02"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(said.contains("superquadric narrow phase"), "{said}");
    let xml = std::fs::read_to_string(dir.join("out/snapshots/grains_00001.vtu")).unwrap();
    let (q, axes, n, t) = (
        vtu_array(&xml, "orientation"),
        vtu_array(&xml, "half_axes_m"),
        vtu_array(&xml, "blockiness"),
        vtu_array(&xml, "shape_tensor_m"),
    );
    assert_eq!((q.len(), axes.len(), n.len(), t.len()), (4 * 40, 3 * 40, 2 * 40, 9 * 40));
    for k in 0..40 {
        let norm = (q[4 * k..4 * k + 4].iter().map(|x| x * x).sum::<f64>()).sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "grain {k}: |q| = {norm}");
        // The shape tensor's trace is the sum of its eigenvalues, the half-axes.
        let trace = t[9 * k] + t[9 * k + 4] + t[9 * k + 8];
        let sum: f64 = axes[3 * k..3 * k + 3].iter().sum();
        assert!((trace - sum).abs() < 1e-12 * sum, "grain {k}: trace {trace} against {sum}");
        assert!(axes[3 * k] >= axes[3 * k + 1] && axes[3 * k + 1] >= axes[3 * k + 2]);
        assert!(n[2 * k..2 * k + 2].iter().all(|x| (2.5..=4.0).contains(x)));
    }
}

#[test]
fn shape_settings_out_of_place_or_range_are_refused_by_name() {
    let refused = |f: &dyn Fn(&mut gsa::config::AbsorberConfig)| {
        let mut c = small_drum(40, 0.0);
        f(&mut c);
        c.validate().unwrap_err().to_string()
    };
    let e = refused(&|c| c.charge.shape.aspect_b_min = 0.5);
    assert!(e.contains("charge.superquadric"), "{e}");
    let e = refused(&|c| {
        c.charge.superquadric = 1;
        c.charge.shape.aspect_b_min = 0.8;
        c.charge.shape.aspect_b_max = 0.6;
    });
    assert!(e.contains("charge.aspect_b_max") && e.contains("charge.aspect_b_min"), "{e}");
    let e = refused(&|c| {
        c.charge.superquadric = 1;
        c.charge.shape.blockiness_n1_max = 12.0;
    });
    assert!(e.contains("charge.blockiness_n1_max") && e.contains("10"), "{e}");
    let e = refused(&|c| c.charge.superquadric = 2);
    assert!(e.contains("charge.superquadric"), "{e}");
    // Elongated grains whose corners reach across the gap are refused by their size.
    let e = refused(&|c| {
        c.charge.superquadric = 1;
        c.charge.diameter_max_m = 4e-3;
        c.charge.shape.aspect_b_min = 0.2;
        c.charge.shape.aspect_b_max = 0.2;
        c.charge.shape.aspect_c_min = 0.2;
        c.charge.shape.aspect_c_max = 0.2;
    });
    assert!(e.contains("charge.diameter_max_m") && e.contains("corners"), "{e}");
}

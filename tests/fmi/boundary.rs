//! The packed FMUs driven through the library's FMI host: the same numbers as the library,
//! physics through the boundary, state round trips, misuse, independence, memory.

use super::fmu;
use gsa::absorber::Absorber;
use gsa::config::{AbsorberConfig, StructureConfig};
use gsa::host::{Fmu, Instance, cosim};
use gsa::structure::Structure;
use std::sync::OnceLock;

/// A small charge (186 grains in a 6 mm slice) so each instance settles in about a second.
pub(super) const SMALL: &[(&str, f64)] = &[("slice_length", 0.006), ("initial_angle", 0.1)];

pub(super) fn small_config() -> AbsorberConfig {
    let mut c = AbsorberConfig::default();
    c.charge.fill_level = Some(0.01);
    c.charge.slice_length_m = Some(0.006);
    c.initial.angle_rad = 0.1;
    c
}

pub(super) fn absorber_fmu() -> &'static Fmu {
    static F: OnceLock<Fmu> = OnceLock::new();
    F.get_or_init(|| Fmu::open(fmu("GranularAbsorber")).unwrap())
}

pub(super) fn building_fmu() -> &'static Fmu {
    static F: OnceLock<Fmu> = OnceLock::new();
    F.get_or_init(|| Fmu::open(fmu("ShearBuilding")).unwrap())
}

pub(super) fn started(f: &Fmu, name: &str, set: &[(&str, f64)]) -> Instance {
    let mut i = f.instantiate(name, true).unwrap();
    i.setup_experiment(0.0).unwrap();
    i.enter_initialization_mode().unwrap();
    for (k, v) in set {
        i.set_by_name(k, *v).unwrap();
    }
    i.exit_initialization_mode().unwrap();
    i
}

pub(super) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The outputs that matter, after `n` steps of `h` under a_x = 0.3 sin(3 t) (with derivative).
pub(super) fn drive(i: &mut Instance, t0: f64, n: usize, h: f64) -> Vec<f64> {
    (0..n)
        .flat_map(|k| drive_one(i, t0 + k as f64 * h, h))
        .collect()
}

#[test]
fn packaged_absorber_matches_the_library_bit_for_bit() {
    let (h, n) = (1e-3, 300u64);
    // The library in process, coupled with the lab prototype's strip released from 20 mm.
    let mut a = Absorber::new(&small_config()).unwrap();
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_initial_displacement(0.02);
    let mut lib = Vec::new();
    gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, h, n as f64 * h, |p, _| {
        lib.push([p.floor_displacement_m, p.absorber.f_x_n, p.absorber.f_y_n]);
        true
    })
    .unwrap();
    // The same through the FMU and the host.
    let mut i = started(absorber_fmu(), "a", SMALL);
    let mut s = Structure::new(&StructureConfig::default()).unwrap();
    s.set_initial_displacement(0.02);
    let pts = cosim::run(
        &mut i,
        cosim::StructureSide::Builtin(&mut s),
        &|_| 0.0,
        h,
        n as f64 * h,
    )
    .unwrap();
    assert_eq!(pts.len(), lib.len());
    for (k, (p, l)) in pts.iter().zip(&lib).enumerate().skip(1) {
        assert_eq!(
            bits(&[p.x_floor_m, p.f_x_n, p.f_y_n]),
            bits(l),
            "step {k}: FMU {:?} vs library {l:?}",
            [p.x_floor_m, p.f_x_n, p.f_y_n]
        );
    }
    assert!(
        lib.last().unwrap()[1].abs() > 1e-3,
        "the run must move the absorber"
    );
}

#[test]
fn a_tilting_floor_through_the_fmu_matches_the_library_bit_for_bit() {
    // The FMU builds the absorber at rest on the floor its inputs describe when initialisation
    // ends: here tilted by 0.05 rad.
    let mut cfg = small_config();
    cfg.initial.tilt_rad = 0.05;
    let mut a = Absorber::new(&cfg).unwrap();
    // At rest on a tilted floor (the tilt set before initialisation ends) the moment is the
    // weight's, through the centre of mass.
    let mut set = SMALL.to_vec();
    set.push(("theta", 0.05));
    let mut i = started(absorber_fmu(), "tilt", &set);
    let at_rest = i.get_by_name("M_z").unwrap();
    let (f0, m0) = a.resting_load(gsa::V3::zeros(), 0.05);
    assert_eq!(at_rest.to_bits(), m0.to_bits(), "{at_rest} vs {m0}");
    assert_eq!(i.get_by_name("F_y").unwrap().to_bits(), f0.y.to_bits());
    let names = ["a_x", "theta", "theta_dot", "theta_ddot"];
    let ins: Vec<u32> = names.iter().map(|n| i.vr(n).unwrap()).collect();
    let outs: Vec<u32> = ["F_x", "F_y", "M_z"].iter().map(|n| i.vr(n).unwrap()).collect();
    let (h, w) = (1e-3, 2.0 * std::f64::consts::PI * 0.6);
    for k in 0..100 {
        let t = k as f64 * h;
        let (sn, cs) = (w * t).sin_cos();
        let inp = gsa::absorber::Input {
            a_x: 0.5 * cs,
            theta: 0.1 * sn,
            theta_dot: 0.1 * w * cs,
            theta_ddot: -0.1 * w * w * sn,
            ..Default::default()
        };
        i.set_real(&ins, &[inp.a_x, inp.theta, inp.theta_dot, inp.theta_ddot])
            .unwrap();
        i.do_step(t, h).unwrap();
        let got = i.get_real(&outs).unwrap();
        let o = a.step(h, &inp).unwrap();
        assert_eq!(
            bits(&got),
            bits(&[o.f_x_n, o.f_y_n, o.m_z_n_m]),
            "step {k}"
        );
    }
    assert!(a.state().s.abs() > 1e-5, "the tilt moved the container");
    // A tilt beyond the frame's range is refused by name, and the instance steps on.
    i.set_by_name("theta", 0.9).unwrap_err();
    i.set_by_name("theta", 0.0).unwrap();
    i.do_step(0.1, h).unwrap();
}

/// The tilting strip and the absorber as two FMUs under a master loop that does what
/// gsa::coupling does (tip motion, its drop's vertical acceleration included, in; force and
/// moment back, one step apart), against the
/// library's coupling: the same trajectory bit for bit.
#[test]
fn cantilever_and_absorber_fmus_couple_tilt_and_moment_as_the_library_does() {
    let (h, n, x0) = (1e-3, 300usize, 0.03);
    let strip = Fmu::open(fmu("Cantilever")).unwrap();
    let mut st = started(&strip, "strip", &[("initial_tip_displacement", x0)]);
    let get = |i: &mut Instance, names: &[&str]| -> Vec<f64> {
        names.iter().map(|n| i.get_by_name(n).unwrap()).collect()
    };
    let motion = ["a_tip", "a_y_tip", "theta", "theta_dot", "theta_ddot"];
    let m0 = get(&mut st, &motion);
    // The absorber rests on the tilted tip from the start: its inputs set before initialisation
    // ends, so its first M_z is the weight's moment there.
    let mut set = SMALL.to_vec();
    set.extend([("a_x", m0[0]), ("a_y", m0[1]), ("theta", m0[2])]);
    let mut ab = started(absorber_fmu(), "on-strip", &set);
    let (mut f, mut m) = (0.0, ab.get_by_name("M_z").unwrap());
    let mut via = Vec::new();
    for k in 0..n {
        let t = k as f64 * h;
        st.set_by_name("F_absorber", f).unwrap();
        st.set_by_name("M_absorber", m).unwrap();
        let mo = get(&mut st, &motion);
        for (name, v) in ["a_x", "a_y", "theta", "theta_dot", "theta_ddot"].iter().zip(&mo) {
            ab.set_by_name(name, *v).unwrap();
        }
        ab.do_step(t, h).unwrap();
        (f, m) = (ab.get_by_name("F_x").unwrap(), ab.get_by_name("M_z").unwrap());
        st.set_by_name("F_absorber", f).unwrap();
        st.set_by_name("M_absorber", m).unwrap();
        st.do_step(t, h).unwrap();
        via.push([st.get_by_name("x_tip").unwrap(), f, m]);
    }
    let values = gsa::variables::cantilever::MODEL.start_values();
    let mut s = Structure::new(&gsa::cosim::cantilever_config(&values)).unwrap();
    s.set_initial_displacement(x0);
    // At rest on the tilted tip, as the coupled jobs build it.
    let mut cfg = small_config();
    cfg.initial.tilt_rad = s.floor_tilt();
    let mut a = Absorber::new(&cfg).unwrap();
    let mut lib = Vec::new();
    gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, h, n as f64 * h, |p, _| {
        lib.push([p.floor_displacement_m, p.absorber.f_x_n, p.absorber.m_z_n_m]);
        true
    })
    .unwrap();
    lib.remove(0);
    assert_eq!(via.len(), lib.len());
    for (k, (v, l)) in via.iter().zip(&lib).enumerate() {
        assert_eq!(bits(v), bits(l), "step {k}: FMUs {v:?} vs library {l:?}");
    }
    assert!(s.floor_tilt().abs() > 0.01, "the tip tilts");
    assert!(s.floor_rise() < -1e-5, "the tip drops as the strip bends");
    assert!(lib.iter().any(|p| p[2].abs() > 1e-3), "the moment acts");
    // `gsa cosim`'s loop (the host's) exchanges the tilt and the moment the same way.
    let mut st = started(&strip, "strip2", &[("initial_tip_displacement", x0)]);
    let mut side = cosim::StructureSide::Fmu(&mut st);
    let mut set: Vec<(&str, f64)> = SMALL.to_vec();
    let start = cosim::absorber_start(&mut side).unwrap();
    assert_eq!(start.len(), 3, "a_x, a_y and theta: {start:?}");
    set.extend(start.iter().map(|(k, v)| (k.as_str(), *v)));
    let mut ab = started(absorber_fmu(), "host", &set);
    let pts = cosim::run(&mut ab, side, &|_| 0.0, h, n as f64 * h).unwrap();
    assert_eq!(pts.len(), lib.len() + 1);
    for (k, (p, l)) in pts[1..].iter().zip(&lib).enumerate() {
        assert_eq!(bits(&[p.x_floor_m, p.f_x_n, p.m_z_n_m]), bits(l), "host step {k}: {p:?} vs library {l:?}");
    }
    assert!(pts.iter().any(|p| p.theta_floor_rad.abs() > 0.01), "the host sees the tilt");
}

#[test]
fn shear_building_fmu_matches_the_library_structure_bit_for_bit() {
    let mut i = started(
        building_fmu(),
        "b",
        &[("storeys", 3.0), ("damping_ratio", 0.02)],
    );
    let cfg = StructureConfig::ShearBuilding {
        masses_kg: vec![2.0; 3],
        stiffnesses_n_m: vec![2500.0; 3],
        damping: gsa::config::DampingConfig::Modal { ratio: 0.02 },
        absorber_floor: None,
    };
    let mut s = Structure::new(&cfg).unwrap();
    let [va, vf] = [i.vr("a_g").unwrap(), i.vr("F_absorber").unwrap()];
    let vo = [
        i.vr("a_roof").unwrap(),
        i.vr("x_roof").unwrap(),
        i.vr("x_1").unwrap(),
    ];
    let h = 2e-3;
    let ag = |t: f64| 0.5 * (7.0 * t).sin();
    for k in 0..500 {
        let (t, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let f = 0.2 * (5.0 * t).cos();
        let der = (ag(t1) - ag(t)) / h;
        i.set_real(&[va, vf], &[ag(t), f]).unwrap();
        i.set_input_derivatives(&[va], &[der]).unwrap();
        i.do_step(t, h).unwrap();
        s.step(h, ag(t), ag(t) + der * h, f);
        let got = i.get_real(&vo).unwrap();
        let want = [s.floor_acceleration(f), s.state().x[2], s.state().x[0]];
        assert_eq!(bits(&got), bits(&want), "step {k}");
    }
    assert!(s.state().x[2].abs() > 1e-4);
}

#[test]
fn at_rest_the_absorber_pushes_its_weight_and_an_empty_container_the_rolling_reaction() {
    // Charge settled and at rest, no input: the force is the weight, before and after a step.
    // (Settled to 1e-6 m/s, and steps of 0.1 s, so the settling residue does not show.)
    let mut i = started(
        absorber_fmu(),
        "rest",
        &[
            ("slice_length", 0.006),
            ("settle_speed", 1e-6),
            ("settle_max_time", 5.0),
        ],
    );
    let m_tot = i.get_by_name("total_mass").unwrap();
    let w = m_tot * gsa::G;
    assert_eq!(i.get_by_name("F_y").unwrap(), -w);
    // The charge is not quite symmetric, so the container sways a little about its new
    // equilibrium (a few 1e-5 N here, with the pendulum's period).
    for k in 0..10 {
        i.do_step(k as f64 * 0.1, 0.1).unwrap();
        let fy = i.get_by_name("F_y").unwrap();
        let fx = i.get_by_name("F_x").unwrap();
        assert!((fy + w).abs() < 1e-6 * w, "F_y {fy} vs -m g {}", -w);
        assert!(fx.abs() < 1e-4 * w, "F_x {fx}");
    }

    // Empty container under a small constant a_x: at the first instant it rolls, so the
    // structure feels only the part of -m_c a_x that rolling does not take up:
    // F_x = -m_c a_x (I_c / R_o^2) / m_eff, F_y = -m_c g (both to O(a_x^2)).
    let mut e = started(absorber_fmu(), "empty", &[("fill_level", 0.0)]);
    let a_x = 0.05;
    e.set_by_name("a_x", a_x).unwrap();
    e.do_step(0.0, 1e-3).unwrap();
    let c = AbsorberConfig::default().container;
    let (m_c, i_r2) = (
        c.mass_kg,
        c.polar_moment() / (c.outer_radius_m * c.outer_radius_m),
    );
    let fx_expected = -m_c * a_x * i_r2 / (m_c + i_r2);
    let fx = e.get_by_name("F_x").unwrap();
    assert!(
        (fx - fx_expected).abs() < 1e-4 * fx_expected.abs(),
        "F_x {fx} vs {fx_expected}"
    );
    let fy = e.get_by_name("F_y").unwrap();
    assert!((fy + m_c * gsa::G).abs() < 1e-6 * m_c * gsa::G, "F_y {fy}");
    // Held container (the limit the issue states) would give -m_c a_x; rolling is not that.
    assert!(fx.abs() < 0.6 * m_c * a_x);
}

#[test]
fn impulse_is_conserved_through_the_fmi_boundary() {
    // sum F h = -m_tot sum mean(a) h - (p(T) - p(0)) in x; in y with g added.
    let mut i = started(absorber_fmu(), "impulse", SMALL);
    let m_tot = i.get_by_name("total_mass").unwrap();
    let p0 = [
        i.get_by_name("momentum_x").unwrap(),
        i.get_by_name("momentum_y").unwrap(),
    ];
    let h = 2e-3;
    let (mut jx, mut jy, mut ax_int, mut scale) = (0.0, 0.0, 0.0, 0.0);
    let va = [i.vr("a_x").unwrap()];
    for k in 0..250 {
        let t = k as f64 * h;
        let (a, da) = (2.0 * (4.0 * t).sin(), 8.0 * (4.0 * t).cos());
        i.set_real(&va, &[a]).unwrap();
        i.set_input_derivatives(&va, &[da]).unwrap();
        i.do_step(t, h).unwrap();
        let (fx, fy) = (i.get_by_name("F_x").unwrap(), i.get_by_name("F_y").unwrap());
        jx += fx * h;
        jy += fy * h;
        scale += fx.abs() * h;
        ax_int += (a + 0.5 * da * h) * h;
    }
    let p1 = [
        i.get_by_name("momentum_x").unwrap(),
        i.get_by_name("momentum_y").unwrap(),
    ];
    let t = 250.0 * h;
    let ex = jx - (-m_tot * ax_int - (p1[0] - p0[0]));
    let ey = jy - (-m_tot * gsa::G * t - (p1[1] - p0[1]));
    assert!(
        p1[0].abs() > 1e-4,
        "the run must move the charge: p_x {}",
        p1[0]
    );
    assert!(
        ex.abs() < 1e-9 * scale,
        "x impulse residual {ex:e} of {scale:e}"
    );
    assert!(
        ey.abs() < 1e-9 * m_tot * gsa::G * t,
        "y impulse residual {ey:e}"
    );
}

#[test]
fn fmu_state_get_set_and_serialisation_round_trip_bit_for_bit() {
    let h = 1e-3;
    let mut i = started(absorber_fmu(), "state", SMALL);
    drive(&mut i, 0.0, 30, h);
    let s = i.get_state().unwrap();
    let first = drive(&mut i, 30.0 * h, 40, h);
    // Restore in place: the same trajectory.
    i.set_state(&s).unwrap();
    assert_eq!(bits(&drive(&mut i, 30.0 * h, 40, h)), bits(&first));
    // Serialise, deserialise, restore: the same again, and the bytes survive a round trip.
    let bytes = i.serialize(&s).unwrap();
    let s2 = i.deserialize(&bytes).unwrap();
    assert_eq!(i.serialize(&s2).unwrap(), bytes);
    i.set_state(&s2).unwrap();
    assert_eq!(bits(&drive(&mut i, 30.0 * h, 40, h)), bits(&first));
    // Into another instance with the same parameters.
    let mut j = started(absorber_fmu(), "state2", SMALL);
    let s3 = j.deserialize(&bytes).unwrap();
    j.set_state(&s3).unwrap();
    assert_eq!(bits(&drive(&mut j, 30.0 * h, 40, h)), bits(&first));
    // Into one with other parameters: the state carries its own, so the instance becomes the
    // one that saved it.
    let mut k = started(absorber_fmu(), "other", &[("slice_length", 0.006)]);
    let s4 = k.deserialize(&bytes).unwrap();
    k.set_state(&s4).unwrap();
    assert_eq!(k.get_by_name("initial_angle").unwrap(), 0.1);
    assert_eq!(bits(&drive(&mut k, 30.0 * h, 40, h)), bits(&first));
    i.free_state(s).unwrap();
    i.free_state(s2).unwrap();
}

pub(super) fn refused(r: gsa::error::Result<()>, needle: &str) {
    match r {
        Err(e) => {
            let t = e.to_string();
            assert!(
                t.contains("status 3") && t.contains(needle),
                "expected fmi2Error about {needle:?}, got: {t}"
            );
        }
        Ok(()) => panic!("expected fmi2Error about {needle:?}, got fmi2OK"),
    }
}

#[test]
fn misuse_is_refused_with_a_logged_reason_and_the_instance_stays_usable() {
    let f = absorber_fmu();
    // Wrong GUID: no instance, and the log says why.
    let e = f
        .instantiate_with_guid("bad", "{00000000-0000-0000-0000-000000000000}", true)
        .err()
        .unwrap();
    assert!(e.to_string().contains("GUID"), "{e}");

    let mut i = f.instantiate("misuse", true).unwrap();
    refused(i.do_step(0.0, 1e-3), "not allowed in state Instantiated");
    refused(i.set_by_name("fill_level", 1.5), "fill_level");
    refused(i.set_by_name("a_x", f64::NAN), "a_x");
    refused(i.set_by_name("a_x", f64::INFINITY), "a_x");
    refused(i.set_real(&[9999], &[1.0]), "value reference 9999");
    refused(i.set_by_name("F_x", 1.0), "cannot be set");
    i.setup_experiment(0.0).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set_by_name("slice_length", 0.006).unwrap();
    i.exit_initialization_mode().unwrap();
    // Bad steps change nothing; a good one follows.
    refused(i.do_step(0.0, 0.0), "communicationStepSize");
    refused(i.do_step(0.0, -1e-3), "communicationStepSize");
    refused(i.do_step(0.0, f64::NAN), "communicationStepSize");
    refused(i.do_step(0.5, 1e-3), "differs from the slave's time");
    refused(i.set_by_name("a_x", f64::NAN), "a_x");
    refused(i.set_by_name("a_x", 1e6), "a_x");
    refused(i.set_by_name("k_n", 100.0), "fixed parameter");
    refused(
        i.set_input_derivatives(&[i.vr("F_x").unwrap()], &[1.0]),
        "input",
    );
    refused(i.call_plain("fmi2CancelStep"), "not allowed");
    refused(
        i.call_plain("fmi2EnterInitializationMode"),
        "not allowed in state StepComplete",
    );
    i.do_step(0.0, 1e-3).unwrap();
    assert!(i.get_by_name("F_y").unwrap() < 0.0);
    // Null pointers with a nonzero count.
    type GetReal = unsafe extern "C" fn(*mut std::ffi::c_void, *const u32, usize, *mut f64) -> i32;
    let get: GetReal = i.symbol("fmi2GetReal").unwrap();
    assert_eq!(
        unsafe { get(i.raw(), std::ptr::null(), 1, std::ptr::null_mut()) },
        3
    );
    assert_eq!(
        unsafe {
            get(
                std::ptr::null_mut(),
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
            )
        },
        3
    );
    assert!(i.take_log().iter().any(|r| r.text.contains("null")));
    i.do_step(1e-3, 1e-3).unwrap();

    // Parameters that cannot work fail initialisation with the parameter named; reset and
    // a good parameter set bring the instance back.
    let mut j = f.instantiate("bad-geometry", true).unwrap();
    j.enter_initialization_mode().unwrap();
    j.set_by_name("inner_radius", 0.05).unwrap();
    refused(j.exit_initialization_mode(), "inner_radius");
    refused(j.do_step(0.0, 1e-3), "not allowed in state Error");
    j.reset().unwrap();
    j.enter_initialization_mode().unwrap();
    j.set_by_name("diameter_max", 0.05).unwrap();
    j.set_by_name("diameter_min", 0.04).unwrap();
    refused(j.exit_initialization_mode(), "diameter");
    j.reset().unwrap();
    j.enter_initialization_mode().unwrap();
    j.set_by_name("fill_level", 0.0).unwrap();
    j.exit_initialization_mode().unwrap();
    j.do_step(0.0, 1e-3).unwrap();
}

#[test]
fn two_instances_in_one_process_stay_independent() {
    let h = 1e-3;
    let other = [
        ("slice_length", 0.006),
        ("initial_angle", -0.05),
        ("seed", 7.0),
    ];
    let solo_a = drive(&mut started(absorber_fmu(), "a", SMALL), 0.0, 60, h);
    let solo_b = drive(&mut started(absorber_fmu(), "b", &other), 0.0, 60, h);
    assert_ne!(bits(&solo_a), bits(&solo_b));
    let mut a = started(absorber_fmu(), "a2", SMALL);
    let mut b = started(absorber_fmu(), "b2", &other);
    let (mut ia, mut ib) = (Vec::new(), Vec::new());
    for k in 0..60 {
        let t = k as f64 * h;
        ia.extend(drive_one(&mut a, t, h));
        ib.extend(drive_one(&mut b, t, h));
    }
    assert_eq!(bits(&ia), bits(&solo_a));
    assert_eq!(bits(&ib), bits(&solo_b));
}

fn drive_one(i: &mut Instance, t: f64, h: f64) -> Vec<f64> {
    let vin = [i.vr("a_x").unwrap()];
    let vout: Vec<u32> = [
        "F_x",
        "F_y",
        "phi",
        "phi_dot",
        "dissipated_energy",
        "momentum_x",
    ]
    .iter()
    .map(|n| i.vr(n).unwrap())
    .collect();
    i.set_real(&vin, &[0.3 * (3.0 * t).sin()]).unwrap();
    i.set_input_derivatives(&vin, &[0.9 * (3.0 * t).cos()])
        .unwrap();
    i.do_step(t, h).unwrap();
    i.get_real(&vout).unwrap()
}

fn rss_bytes() -> u64 {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = s.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

#[test]
fn a_thousand_instantiate_free_cycles_leave_memory_bounded() {
    // RSS is per process and the other tests allocate too: measure in a child process that
    // runs this test alone.
    if std::env::var_os("GSA_MEMORY_CHILD").is_none() {
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "fmi::boundary::a_thousand_instantiate_free_cycles_leave_memory_bounded",
                "--nocapture",
                "--test-threads",
                "1",
            ])
            .env("GSA_MEMORY_CHILD", "1")
            .env("GSA_FMUS_DIR", super::fmus())
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && text.contains("RSS grew"),
            "child failed:\n{text}"
        );
        eprintln!(
            "{}",
            text.lines()
                .find(|l| l.contains("RSS grew"))
                .unwrap_or_default()
        );
        return;
    }
    let cycle = |k: usize| {
        let mut b = started(building_fmu(), "cycle", &[("storeys", 4.0)]);
        b.set_by_name("a_g", 0.1).unwrap();
        b.do_step(0.0, 1e-3).unwrap();
        let s = b.get_state().unwrap();
        let bytes = b.serialize(&s).unwrap();
        b.deserialize(&bytes).unwrap(); // left for fmi2FreeInstance to free
        let mut a = absorber_fmu().instantiate("cycle", false).unwrap();
        if k.is_multiple_of(100) {
            a.enter_initialization_mode().unwrap();
            a.set_by_name("fill_level", 0.0).unwrap();
            a.exit_initialization_mode().unwrap();
            a.do_step(0.0, 1e-3).unwrap();
        }
    };
    // Warm up: the first absorbers start rayon's worker threads and their malloc arenas (about
    // 16 MB, once per process).
    for k in 0..300 {
        cycle(k);
    }
    let before = rss_bytes();
    for k in 0..1000 {
        cycle(k);
    }
    let grown = rss_bytes().saturating_sub(before);
    eprintln!("RSS grew {} kB over 1000 cycles", grown / 1024);
    assert!(
        grown < 4 << 20,
        "RSS grew {} kB over 1000 cycles",
        grown / 1024
    );
}

/// `snapshots_s` through the FMU (driven by `gsa cosim`'s FMI host in a folder of its own): the
/// instance writes its snapshots and maps into `<instanceName>.snapshots/` of the working
/// directory, one every `snapshots_s`, and the forces are those of a run without them.
#[test]
fn the_absorber_fmu_writes_snapshots_into_the_working_directory_and_keeps_its_results() {
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu-snapshots");
    let _ = std::fs::remove_dir_all(&root);
    let run = |name: &str, extra: &[&str]| -> String {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
            .args(["cosim", "--absorber"])
            .arg(fmu("GranularAbsorber"))
            .args(["--step", "1e-3", "--stop", "0.05", "--set", "slice_length=0.006", "--set", "initial_angle=0.1"])
            .args(extra)
            .args(["--out", "."])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "gsa cosim: {}", String::from_utf8_lossy(&out.stderr));
        std::fs::read_to_string(dir.join("cosim.csv")).unwrap()
    };
    let plain = run("plain", &[]);
    let seen = run("seen", &["--set", "snapshots_s=0.01"]);
    assert_eq!(plain, seen, "snapshots changed the co-simulation");
    let dirs: Vec<_> = std::fs::read_dir(root.join("seen"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "snapshots"))
        .collect();
    assert_eq!(dirs.len(), 1, "{dirs:?}");
    let pvd = std::fs::read_to_string(dirs[0].join("snapshots.pvd")).unwrap();
    // t = 0 and every 0.01 s to 0.05 s.
    assert_eq!(pvd.matches("part=\"0\"").count(), 6, "{pvd}");
    for f in ["dissipation_map.csv", "dissipation_map_container.csv", "dissipation_rate.csv", "snapshots/grains_00005.vtu"] {
        assert!(dirs[0].join(f).exists(), "{f} missing");
    }
    assert!(!root.join("plain").read_dir().unwrap().any(|e| e.unwrap().path().extension().is_some_and(|e| e == "snapshots")));
}

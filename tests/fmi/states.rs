//! FMU states that restore anywhere (Instantiated, Initialization Mode, after a failed
//! initialisation, across thread counts), states refused when they do not fit, and the rest of
//! the FMI 2.0 surface: Terminate, the GetStatus family, SetDebugLogging, FreeInstance(NULL),
//! reset and rerun, and a logger called only from the caller's thread.

use super::boundary::{SMALL, absorber_fmu, bits, building_fmu, drive, refused, started};
use gsa::host::Instance;
use std::ffi::{c_char, c_int, c_void};

const H: f64 = 1e-3;

/// A run of 20 steps, its serialised state, and the 30 steps that follow it.
fn reference(name: &str, set: &[(&str, f64)]) -> (Vec<u8>, Vec<f64>) {
    let mut i = started(absorber_fmu(), name, set);
    drive(&mut i, 0.0, 20, H);
    let s = i.get_state().unwrap();
    let bytes = i.serialize(&s).unwrap();
    (bytes, drive(&mut i, 20.0 * H, 30, H))
}

fn restore(i: &mut Instance, bytes: &[u8]) -> gsa::error::Result<()> {
    let s = i.deserialize(bytes)?;
    i.set_state(&s)
}

#[test]
fn a_state_restores_in_instantiated_initialization_mode_and_after_a_failed_initialisation() {
    let (bytes, after) = reference("warm-ref", SMALL);
    // Warm start: instantiate -> DeSerializeFMUstate -> SetFMUstate -> DoStep.
    let mut a = absorber_fmu().instantiate("warm", true).unwrap();
    restore(&mut a, &bytes).unwrap();
    assert_eq!(
        a.get_by_name("slice_length").unwrap(),
        0.006,
        "parameters come with the state"
    );
    assert_eq!(bits(&drive(&mut a, 20.0 * H, 30, H)), bits(&after));
    // In Initialization Mode.
    let mut b = absorber_fmu().instantiate("in-init", true).unwrap();
    b.enter_initialization_mode().unwrap();
    restore(&mut b, &bytes).unwrap();
    assert_eq!(bits(&drive(&mut b, 20.0 * H, 30, H)), bits(&after));
    // After a failed initialisation (Error state): the state brings it back.
    let mut c = absorber_fmu().instantiate("failed", true).unwrap();
    c.enter_initialization_mode().unwrap();
    c.set_by_name("inner_radius", 0.05).unwrap();
    refused(c.exit_initialization_mode(), "inner_radius");
    restore(&mut c, &bytes).unwrap();
    assert_eq!(bits(&drive(&mut c, 20.0 * H, 30, H)), bits(&after));
    // A state saved before initialisation restores too: back to Instantiated, parameters set.
    let mut d = absorber_fmu().instantiate("early", true).unwrap();
    d.set_by_name("slice_length", 0.006).unwrap();
    let early = d.get_state().unwrap();
    let early = d.serialize(&early).unwrap();
    let mut e = absorber_fmu().instantiate("early2", true).unwrap();
    restore(&mut e, &early).unwrap();
    refused(e.do_step(0.0, H), "not allowed in state Instantiated");
    e.enter_initialization_mode().unwrap();
    assert_eq!(e.get_by_name("slice_length").unwrap(), 0.006);
    e.exit_initialization_mode().unwrap();
    e.do_step(0.0, H).unwrap();
}

#[test]
fn a_state_saved_with_one_thread_count_restores_with_another() {
    let one: Vec<(&str, f64)> = SMALL.iter().copied().chain([("threads", 1.0)]).collect();
    let two: Vec<(&str, f64)> = SMALL.iter().copied().chain([("threads", 2.0)]).collect();
    let (bytes, after) = reference("one-thread", &one);
    let mut j = started(absorber_fmu(), "two-threads", &two);
    restore(&mut j, &bytes).unwrap();
    assert_eq!(
        j.get_by_name("threads").unwrap(),
        2.0,
        "the instance keeps its thread count"
    );
    assert_eq!(bits(&drive(&mut j, 20.0 * H, 30, H)), bits(&after));
    // A fresh instance takes the threads value it was given, not the state's.
    let mut k = absorber_fmu().instantiate("fresh", true).unwrap();
    k.set_by_name("threads", 2.0).unwrap();
    restore(&mut k, &bytes).unwrap();
    assert_eq!(k.get_by_name("threads").unwrap(), 2.0);
    assert_eq!(bits(&drive(&mut k, 20.0 * H, 30, H)), bits(&after));
}

/// The body of a serialised state, as the library lays it out (postcard after a 12-byte
/// header): decoded here to forge inconsistent states.
#[derive(serde::Serialize, serde::Deserialize)]
struct Body {
    guid: String,
    time: f64,
    values: Vec<f64>,
    ders: Vec<f64>,
    initialised: bool,
    blob: Vec<u8>,
}

fn forge(bytes: &[u8], edit: impl FnOnce(&mut Body)) -> Vec<u8> {
    let mut b: Body = postcard::from_bytes(&bytes[12..]).unwrap();
    edit(&mut b);
    [&bytes[..12], &postcard::to_stdvec(&b).unwrap()[..]].concat()
}

#[test]
fn garbage_truncated_foreign_and_inconsistent_states_are_refused_with_a_message() {
    let (bytes, _) = reference("refuse-ref", SMALL);
    let mut i = started(absorber_fmu(), "refuser", SMALL);
    let mut building = started(building_fmu(), "building", &[]);
    let bs = building.get_state().unwrap();
    let building_bytes = building.serialize(&bs).unwrap();
    let mut other_format = bytes.clone();
    other_format[8] = 99;
    let n = bytes.len();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "garbage",
            b"certainly not a state".to_vec(),
            "not a gsa state",
        ),
        ("empty", Vec::new(), "not a gsa state"),
        ("header only", bytes[..12].to_vec(), "serialized FMU state"),
        ("truncated", bytes[..n / 2].to_vec(), "serialized FMU state"),
        (
            "one byte short",
            bytes[..n - 1].to_vec(),
            "serialized FMU state",
        ),
        ("trailing byte", [&bytes[..], &[0u8]].concat(), "trailing"),
        ("other format", other_format, "state format 99"),
        ("other model", building_bytes, "GUID"),
        (
            "short ders",
            forge(&bytes, |b| {
                b.ders.pop();
            }),
            "derivatives",
        ),
        (
            "long values",
            forge(&bytes, |b| b.values.push(0.0)),
            "values",
        ),
        (
            "NaN time",
            forge(&bytes, |b| b.time = f64::NAN),
            "not finite",
        ),
        (
            "parameter out of range",
            forge(&bytes, |b| {
                b.values[gsa::variables::absorber::MODEL.index("track_radius")] = -1.0
            }),
            "in the state",
        ),
        (
            "no model state",
            forge(&bytes, |b| b.blob.clear()),
            "holds no model state",
        ),
        (
            "cut model state",
            forge(&bytes, |b| {
                let k = b.blob.len() / 3;
                b.blob.truncate(k)
            }),
            "GranularAbsorber state",
        ),
    ];
    let before = i.get_state().unwrap();
    let before = i.serialize(&before).unwrap();
    for (label, b, needle) in cases {
        let r = restore(&mut i, &b);
        match r {
            Err(e) => assert!(
                e.to_string().contains("status 3") && e.to_string().contains(needle),
                "{label}: {e}"
            ),
            Ok(()) => panic!("{label}: accepted"),
        }
    }
    // Nothing of that changed the instance, and it steps on.
    let now = i.get_state().unwrap();
    assert!(
        i.serialize(&now).unwrap() == before,
        "a refused state changed the instance"
    );
    i.do_step(0.0, H).unwrap();
}

#[test]
fn serialize_into_a_short_buffer_is_refused() {
    let mut i = started(absorber_fmu(), "short-buffer", SMALL);
    let s = i.get_state().unwrap();
    let n = i.serialize(&s).unwrap().len();
    type Ser = unsafe extern "C" fn(*mut c_void, *mut c_void, *mut c_char, usize) -> c_int;
    type GetState = unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int;
    let get: GetState = i.symbol("fmi2GetFMUstate").unwrap();
    let ser: Ser = i.symbol("fmi2SerializeFMUstate").unwrap();
    let mut p: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { get(i.raw(), &mut p) }, 0);
    let mut buf = vec![0u8; n];
    assert_eq!(
        unsafe { ser(i.raw(), p, buf.as_mut_ptr() as *mut c_char, n - 1) },
        3
    );
    assert!(
        buf.iter().all(|&b| b == 0),
        "a refused serialisation wrote into the buffer"
    );
    assert!(
        i.take_log()
            .iter()
            .any(|r| r.text.contains("smaller than the state"))
    );
    assert_eq!(
        unsafe { ser(i.raw(), p, buf.as_mut_ptr() as *mut c_char, n) },
        0
    );
    assert_eq!(&buf[..8], gsa::cosim::STATE_MAGIC);
}

#[test]
fn reset_then_rerun_gives_the_same_trajectory() {
    let mut i = started(absorber_fmu(), "rerun", SMALL);
    let first = drive(&mut i, 0.0, 40, H);
    i.reset().unwrap();
    i.enter_initialization_mode().unwrap();
    for (k, v) in SMALL {
        i.set_by_name(k, *v).unwrap();
    }
    i.exit_initialization_mode().unwrap();
    assert_eq!(bits(&drive(&mut i, 0.0, 40, H)), bits(&first));
}

#[test]
fn terminate_the_status_family_debug_logging_and_free_instance_null() {
    let f = absorber_fmu();
    let mut i = f.instantiate("surface", true).unwrap();
    // Outputs read 0 before the model is built, as their descriptions say.
    i.enter_initialization_mode().unwrap();
    assert_eq!(i.get_by_name("F_y").unwrap(), 0.0);
    assert_eq!(i.get_by_name("charge_mass").unwrap(), 0.0);
    i.set_by_name("slice_length", 0.006).unwrap();
    i.exit_initialization_mode().unwrap();
    assert!(i.get_by_name("charge_mass").unwrap() > 0.0);
    i.do_step(0.0, H).unwrap();
    i.do_step(H, H).unwrap();

    type StatusI = unsafe extern "C" fn(*mut c_void, c_int, *mut c_int) -> c_int;
    type StatusR = unsafe extern "C" fn(*mut c_void, c_int, *mut f64) -> c_int;
    type StatusS = unsafe extern "C" fn(*mut c_void, c_int, *mut *const c_char) -> c_int;
    let (do_step_status, pending, last_time, terminated) = (0, 1, 2, 3);
    let st: StatusI = i.symbol("fmi2GetStatus").unwrap();
    let real: StatusR = i.symbol("fmi2GetRealStatus").unwrap();
    let boolean: StatusI = i.symbol("fmi2GetBooleanStatus").unwrap();
    let integer: StatusI = i.symbol("fmi2GetIntegerStatus").unwrap();
    let string: StatusS = i.symbol("fmi2GetStringStatus").unwrap();
    let c = i.raw();
    let (mut v, mut t, mut s) = (-1, -1.0, std::ptr::null());
    unsafe {
        assert_eq!(st(c, do_step_status, &mut v), 0);
        assert_eq!(v, 0, "fmi2DoStepStatus after a good step is fmi2OK");
        assert_eq!(
            st(c, pending, &mut v),
            3,
            "no pending status: nothing is asynchronous"
        );
        assert_eq!(real(c, last_time, &mut t), 0);
        assert_eq!(t, 2.0 * H);
        assert_eq!(real(c, do_step_status, &mut t), 3);
        assert_eq!(boolean(c, terminated, &mut v), 0);
        assert_eq!(v, 0, "the slave never asks to terminate");
        assert_eq!(integer(c, do_step_status, &mut v), 3);
        assert_eq!(string(c, pending, &mut s), 3);
        assert_eq!(st(c, do_step_status, std::ptr::null_mut()), 3);
    }

    // Debug logging: only the categories switched on; an unknown one is refused; off is off.
    i.take_log();
    i.set_debug_logging(true, &["logEvents"]).unwrap();
    let s1 = i.get_state().unwrap();
    assert!(i.take_log().iter().any(|r| r.category == "logEvents"));
    i.set_debug_logging(true, &["logStatusError"]).unwrap();
    i.set_state(&s1).unwrap();
    assert!(i.take_log().iter().all(|r| r.category != "logEvents"));
    refused(
        i.set_debug_logging(true, &["noSuchCategory"]),
        "unknown log category",
    );
    i.set_debug_logging(false, &[]).unwrap();
    i.take_log();
    i.do_step(2.0 * H, H).unwrap();
    i.free_state(s1).unwrap();
    assert!(i.take_log().is_empty(), "logging off still logged");

    // Terminate: no more steps, values still readable, a second terminate refused.
    i.terminate().unwrap();
    refused(i.do_step(3.0 * H, H), "not allowed in state Terminated");
    assert!(i.get_by_name("F_y").unwrap() < 0.0);
    refused(i.terminate(), "not allowed in state Terminated");
    unsafe {
        assert_eq!(boolean(i.raw(), terminated, &mut v), 0);
    }
    // Reset from Terminated works.
    i.reset().unwrap();

    // fmi2FreeInstance(NULL) does nothing (and does not crash).
    type Free = unsafe extern "C" fn(*mut c_void);
    let free: Free = i.symbol("fmi2FreeInstance").unwrap();
    unsafe { free(std::ptr::null_mut()) };
}

#[test]
fn the_logger_is_called_only_from_the_callers_thread_during_settling() {
    let f = absorber_fmu();
    let mut i = f.instantiate("threads", true).unwrap();
    i.set_debug_logging(true, &[]).unwrap();
    i.enter_initialization_mode().unwrap();
    for (k, v) in SMALL
        .iter()
        .copied()
        .chain([("threads", 2.0), ("settle_max_time", 0.3)])
    {
        i.set_by_name(k, v).unwrap();
    }
    i.exit_initialization_mode().unwrap();
    i.do_step(0.0, H).unwrap();
    let log = i.take_log();
    let me = std::thread::current().id();
    assert!(
        log.iter().any(|r| r.category == "logProgress"),
        "no progress was logged"
    );
    for r in &log {
        assert_eq!(r.thread, me, "logged from another thread: {}", r.text);
    }
}

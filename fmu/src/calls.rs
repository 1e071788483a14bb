//! What each FMI call does once the guard has let it through: convert, delegate to the slave,
//! move the state machine.

use crate::ffi::*;
use crate::glue::{Failure, Instance, Logger, Outcome, State, refuse, slice, slice_mut, text};
use gsa::cosim::SlaveState;
use gsa::variables::Kind;
use std::ffi::c_void;

pub fn set_debug_logging(
    i: &mut Instance,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> Outcome {
    let cats = slice(categories, n, "categories")?;
    let known: Vec<&str> = gsa::variables::LOG_CATEGORIES
        .iter()
        .map(|(c, _)| *c)
        .collect();
    let mut set = std::collections::HashSet::new();
    for &c in cats {
        let Some(c) = text(c) else {
            return refuse("a category is null");
        };
        let c = c.to_string_lossy().into_owned();
        if !known.contains(&c.as_str()) {
            return refuse(format!(
                "unknown log category {c:?}; known: {}",
                known.join(", ")
            ));
        }
        set.insert(c);
    }
    i.logging_on = on != FMI2_FALSE;
    i.categories = set;
    Ok(FMI2_OK)
}

pub fn setup_experiment(i: &mut Instance, start: f64) -> Outcome {
    i.slave
        .set_time(start)
        .map_err(|e| Failure::Refused(e.to_string()))?;
    Ok(FMI2_OK)
}

pub fn enter_initialization_mode(i: &mut Instance) -> Outcome {
    i.state = State::InitializationMode;
    Ok(FMI2_OK)
}

pub fn exit_initialization_mode(i: &mut Instance) -> Outcome {
    // Settling runs on the model's thread pool, and FMI 2.0 promises nothing of a logger
    // called from a thread the host does not know: progress is queued there and delivered
    // here, on the caller's thread, before the call returns.
    let mut queued: Vec<String> = Vec::new();
    let result = i.slave.initialise(&mut |m: &str| queued.push(m.to_string()));
    for m in &queued {
        i.log("logProgress", m);
    }
    match result {
        Ok(()) => {
            i.state = State::StepComplete;
            i.log("logEvents", "initialised");
            if let Some(dir) = i.start_snapshots()? {
                i.log("logEvents", &format!("VTK snapshots into {}", dir.display()));
            }
            Ok(FMI2_OK)
        }
        Err(e) => Err(Failure::Model(format!("initialisation failed: {e}"))),
    }
}

pub fn terminate(i: &mut Instance) -> Outcome {
    i.state = State::Terminated;
    Ok(FMI2_OK)
}

pub fn reset(i: &mut Instance) -> Outcome {
    i.slave.reset();
    i.snapshots = None;
    i.state = State::Instantiated;
    i.log("logEvents", "reset to the start values");
    Ok(FMI2_OK)
}

pub fn get_real(i: &mut Instance, vr: *const fmi2ValueReference, n: usize, v: *mut f64) -> Outcome {
    let (vr, v) = (slice(vr, n, "vr")?, slice_mut(v, n, "value")?);
    for (r, out) in vr.iter().zip(v) {
        *out = i.slave.get(i.index(Kind::Real, *r)?);
    }
    Ok(FMI2_OK)
}

pub fn get_integer(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Integer,
) -> Outcome {
    let (vr, v) = (slice(vr, n, "vr")?, slice_mut(v, n, "value")?);
    for (r, out) in vr.iter().zip(v) {
        *out = i.slave.get(i.index(Kind::Integer, *r)?) as fmi2Integer;
    }
    Ok(FMI2_OK)
}

fn set_values(i: &mut Instance, kind: Kind, vr: &[fmi2ValueReference], v: &[f64]) -> Outcome {
    // Check every value before setting any, so a refused call changes nothing.
    let mut idx = Vec::with_capacity(vr.len());
    for (r, x) in vr.iter().zip(v) {
        let k = i.index(kind, *r)?;
        i.check_settable(k)?;
        i.slave.info().variables[k]
            .check(*x)
            .map_err(|e| Failure::Refused(e.to_string()))?;
        idx.push(k);
    }
    for (k, x) in idx.into_iter().zip(v) {
        i.slave
            .set(k, *x)
            .map_err(|e| Failure::Refused(e.to_string()))?;
    }
    Ok(FMI2_OK)
}

pub fn set_real(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const f64,
) -> Outcome {
    let (vr, v) = (slice(vr, n, "vr")?, slice(v, n, "value")?);
    set_values(i, Kind::Real, vr, v)
}

pub fn set_integer(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> Outcome {
    let (vr, v) = (slice(vr, n, "vr")?, slice(v, n, "value")?);
    let v: Vec<f64> = v.iter().map(|&x| x as f64).collect();
    set_values(i, Kind::Integer, vr, &v)
}

/// Boolean and String: the models have none of either.
pub fn none_of(i: &mut Instance, kind: &str, vr: *const fmi2ValueReference, n: usize) -> Outcome {
    let vr = slice(vr, n, "vr")?;
    match vr.first() {
        None => Ok(FMI2_OK),
        Some(r) => refuse(format!(
            "{} has no {kind} variables (value reference {r})",
            i.slave.info().identifier
        )),
    }
}

pub fn set_input_derivatives(
    i: &mut Instance,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    v: *const f64,
) -> Outcome {
    let (vr, order, v) = (
        slice(vr, n, "vr")?,
        slice(order, n, "order")?,
        slice(v, n, "value")?,
    );
    // Check all before setting any, so a refused call changes nothing.
    let mut idx = Vec::with_capacity(n);
    for ((r, o), x) in vr.iter().zip(order).zip(v) {
        let k = i.index(Kind::Real, *r)?;
        i.slave
            .check_derivative(k, *o, *x)
            .map_err(|e| Failure::Refused(e.to_string()))?;
        idx.push(k);
    }
    for ((k, o), x) in idx.into_iter().zip(order).zip(v) {
        i.slave
            .set_derivative(k, *o, *x)
            .map_err(|e| Failure::Refused(e.to_string()))?;
    }
    Ok(FMI2_OK)
}

pub fn get_fmu_state(i: &mut Instance, out: *mut fmi2FMUstate) -> Outcome {
    if out.is_null() {
        return refuse("FMUstate is null");
    }
    let s = i.slave.state();
    // SAFETY: `out` is non-null and points to the host's fmi2FMUstate variable.
    let slot = unsafe { &mut *out };
    if !slot.is_null() {
        // Reuse the state the host passes in (FMI 2.0 section 2.1.8).
        i.fmu_state(*slot)?;
        // SAFETY: checked above: a live Box<SlaveState> of this instance.
        unsafe { *(*slot as *mut SlaveState) = s };
    } else {
        *slot = i.keep_state(s);
    }
    i.log("logEvents", "FMU state saved");
    Ok(FMI2_OK)
}

pub fn set_fmu_state(i: &mut Instance, s: fmi2FMUstate) -> Outcome {
    let st = i.fmu_state(s)?.clone();
    // The state carries every parameter: the slave rebuilds its model from it in any phase,
    // also after a failed initialisation.
    i.slave
        .set_state(&st)
        .map_err(|e| Failure::Refused(e.to_string()))?;
    i.state = match (i.slave.is_initialised(), i.state) {
        (true, _) => State::StepComplete,
        (false, State::InitializationMode) => State::InitializationMode,
        (false, _) => State::Instantiated,
    };
    i.log("logEvents", "FMU state restored");
    Ok(FMI2_OK)
}

pub fn free_fmu_state(i: &mut Instance, s: *mut fmi2FMUstate) -> Outcome {
    if s.is_null() {
        return Ok(FMI2_OK);
    }
    // SAFETY: non-null pointer to the host's fmi2FMUstate variable.
    let slot = unsafe { &mut *s };
    if slot.is_null() {
        return Ok(FMI2_OK);
    }
    i.drop_state(*slot)?;
    *slot = std::ptr::null_mut();
    Ok(FMI2_OK)
}

pub fn serialized_size(i: &mut Instance, s: fmi2FMUstate, size: *mut usize) -> Outcome {
    if size.is_null() {
        return refuse("size is null");
    }
    let n = i.fmu_state(s)?.to_bytes().len();
    // SAFETY: non-null pointer to the host's size_t.
    unsafe { *size = n };
    Ok(FMI2_OK)
}

pub fn serialize(i: &mut Instance, s: fmi2FMUstate, buf: *mut fmi2Byte, size: usize) -> Outcome {
    let bytes = i.fmu_state(s)?.to_bytes();
    if size < bytes.len() {
        return refuse(format!(
            "buffer of {size} bytes is smaller than the state ({} bytes)",
            bytes.len()
        ));
    }
    let out = slice_mut(buf as *mut u8, bytes.len(), "serializedState")?;
    out.copy_from_slice(&bytes);
    Ok(FMI2_OK)
}

pub fn deserialize(
    i: &mut Instance,
    buf: *const fmi2Byte,
    size: usize,
    out: *mut fmi2FMUstate,
) -> Outcome {
    if out.is_null() {
        return refuse("FMUstate is null");
    }
    let bytes = slice(buf as *const u8, size, "serializedState")?;
    let st = SlaveState::from_bytes(bytes).map_err(|e| Failure::Refused(e.to_string()))?;
    // Refuse another model's state here, not at the later fmi2SetFMUstate.
    i.slave
        .check_state(&st)
        .map_err(|e| Failure::Refused(e.to_string()))?;
    // SAFETY: non-null pointer to the host's fmi2FMUstate variable.
    let slot = unsafe { &mut *out };
    if !slot.is_null() && i.fmu_state(*slot).is_ok() {
        // SAFETY: a live Box<SlaveState> of this instance.
        unsafe { *(*slot as *mut SlaveState) = st };
    } else {
        *slot = i.keep_state(st);
    }
    Ok(FMI2_OK)
}

pub fn do_step(i: &mut Instance, t: f64, h: f64) -> Outcome {
    match i.slave.step(t, h) {
        Ok(()) => i.snapshot().map(|()| FMI2_OK),
        // Bad arguments change nothing: the master may retry with a correct step.
        Err(e) if e.is_refusal() => refuse(e.to_string()),
        Err(e) => Err(Failure::Model(e.to_string())),
    }
}

pub fn get_status(i: &mut Instance, kind: fmi2StatusKind, value: *mut fmi2Status) -> Outcome {
    if value.is_null() || kind != FMI2_DO_STEP_STATUS {
        return refuse("only fmi2DoStepStatus is a fmi2Status, into a non-null pointer");
    }
    // SAFETY: non-null pointer to the host's variable.
    unsafe {
        *value = if i.state == State::StepComplete {
            FMI2_OK
        } else {
            FMI2_ERROR
        }
    };
    Ok(FMI2_OK)
}

pub fn get_real_status(i: &mut Instance, kind: fmi2StatusKind, value: *mut f64) -> Outcome {
    if value.is_null() || kind != FMI2_LAST_SUCCESSFUL_TIME {
        return refuse("only fmi2LastSuccessfulTime is a Real status, into a non-null pointer");
    }
    // SAFETY: non-null pointer to the host's variable.
    unsafe { *value = i.slave.time() };
    Ok(FMI2_OK)
}

pub fn get_boolean_status(
    _: &mut Instance,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> Outcome {
    if value.is_null() || kind != FMI2_TERMINATED {
        return refuse("only fmi2Terminated is a Boolean status, into a non-null pointer");
    }
    // SAFETY: non-null pointer to the host's variable. The slave never asks to stop.
    unsafe { *value = FMI2_FALSE };
    Ok(FMI2_OK)
}

pub fn no_status(_: &mut Instance, what: &str, _kind: fmi2StatusKind) -> Outcome {
    refuse(format!(
        "no {what} status: doStep never returns fmi2Pending"
    ))
}

pub fn unsupported(_: &mut Instance, what: &str) -> Outcome {
    refuse(format!(
        "{what} is not provided (see the modelDescription capability flags)"
    ))
}

/// fmi2Instantiate: checks its arguments, finds the model by GUID, makes the instance.
pub fn instantiate(
    name: fmi2String,
    kind: fmi2Type,
    guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> *mut c_void {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null pointer to the host's callback struct, valid for the instance's life.
    let f = unsafe { &*functions };
    let logger = Logger::new(f.logger, f.component_environment);
    let name_c = text(name).map(|c| c.to_owned());
    let shown = name_c.clone().unwrap_or_else(|| c"(null)".to_owned());
    let fail = |msg: &str| {
        logger.send(
            &shown,
            FMI2_ERROR,
            "logStatusError",
            &format!("fmi2Instantiate: {msg}"),
        );
        std::ptr::null_mut()
    };
    let Some(name_c) = name_c else {
        return fail("instanceName is null");
    };
    if name_c.is_empty() {
        return fail("instanceName is empty");
    }
    if kind != FMI2_COSIMULATION {
        return fail("this FMU offers Co-Simulation only (fmuType must be fmi2CoSimulation)");
    }
    let Some(guid) = text(guid) else {
        return fail("GUID is null");
    };
    let guid = guid.to_string_lossy();
    let Some(info) = gsa::cosim::model_for_guid(&guid) else {
        let known: Vec<String> = gsa::variables::models()
            .iter()
            .map(|m| format!("{} {}", m.identifier, m.guid()))
            .collect();
        return fail(&format!(
            "GUID {guid} matches no model of this binary ({}): the modelDescription.xml \
             does not belong to it",
            known.join(", ")
        ));
    };
    let inst = Instance::new(name_c, logger, logging_on != FMI2_FALSE, info);
    inst.log(
        "logEvents",
        &format!("instantiated {} ({guid})", info.identifier),
    );
    Box::into_raw(Box::new(inst)) as *mut c_void
}

pub fn free_instance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: a non-null instance made by fmi2Instantiate; the host calls free once and never
    // uses the pointer again.
    let inst = unsafe { Box::from_raw(c as *mut Instance) };
    inst.log("logEvents", "freed");
    drop(inst);
}

pub static TYPES_PLATFORM: &std::ffi::CStr = c"default";
pub static VERSION: &std::ffi::CStr = c"2.0";

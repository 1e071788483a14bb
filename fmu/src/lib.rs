//! # gsa-fmu: FMI 2.0 Co-Simulation exports
//!
//! The 34 functions a Co-Simulation FMU exports (25 common, 9 Co-Simulation). Each is one call
//! into [`glue::guard`] (null check, state table, catch_unwind, status and logging) with the
//! body in [`calls`]. The physics is the gsa library's; this crate only converts. One binary
//! serves GranularAbsorber and ShearBuilding: fmi2Instantiate picks the model by GUID.

#![allow(non_snake_case, clippy::missing_safety_doc)]

mod calls;
mod ffi;
mod glue;

use ffi::*;
use glue::{Func, catch, guard};
use std::ffi::c_char;

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    calls::TYPES_PLATFORM.as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    calls::VERSION.as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    guard(c, Func::SetDebugLogging, |i| {
        calls::set_debug_logging(i, on, n, cats)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    name: fmi2String,
    kind: fmi2Type,
    guid: fmi2String,
    _resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    catch(std::ptr::null_mut(), || {
        calls::instantiate(name, kind, guid, functions, logging_on)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    catch((), || calls::free_instance(c))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tol_defined: fmi2Boolean,
    _tol: fmi2Real,
    start: fmi2Real,
    _stop_defined: fmi2Boolean,
    _stop: fmi2Real,
) -> fmi2Status {
    guard(c, Func::SetupExperiment, |i| {
        calls::setup_experiment(i, start)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(
        c,
        Func::EnterInitializationMode,
        calls::enter_initialization_mode,
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(
        c,
        Func::ExitInitializationMode,
        calls::exit_initialization_mode,
    )
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard(c, Func::Terminate, calls::terminate)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard(c, Func::Reset, calls::reset)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Func::GetValues, |i| calls::get_real(i, vr, n, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, Func::GetValues, |i| calls::get_integer(i, vr, n, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Func::GetValues, |i| calls::none_of(i, "Boolean", vr, n))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *mut fmi2String,
) -> fmi2Status {
    guard(c, Func::GetValues, |i| calls::none_of(i, "String", vr, n))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    guard(c, Func::SetValues, |i| calls::set_real(i, vr, n, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    guard(c, Func::SetValues, |i| calls::set_integer(i, vr, n, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *const fmi2Boolean,
) -> fmi2Status {
    guard(c, Func::SetValues, |i| calls::none_of(i, "Boolean", vr, n))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *const fmi2String,
) -> fmi2Status {
    guard(c, Func::SetValues, |i| calls::none_of(i, "String", vr, n))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Func::GetFMUstate, |i| calls::get_fmu_state(i, s))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    guard(c, Func::SetFMUstate, |i| calls::set_fmu_state(i, s))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, Func::FreeFMUstate, |i| calls::free_fmu_state(i, s))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    guard(c, Func::SerializedFMUstateSize, |i| {
        calls::serialized_size(i, s, size)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    s: fmi2FMUstate,
    buf: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard(c, Func::SerializeFMUstate, |i| {
        calls::serialize(i, s, buf, size)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    buf: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    guard(c, Func::DeSerializeFMUstate, |i| {
        calls::deserialize(i, buf, size, s)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _unknown: *const fmi2ValueReference,
    _nu: usize,
    _known: *const fmi2ValueReference,
    _nk: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Func::GetDirectionalDerivative, |i| {
        calls::unsupported(i, "fmi2GetDirectionalDerivative")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    order: *const fmi2Integer,
    v: *const fmi2Real,
) -> fmi2Status {
    guard(c, Func::SetRealInputDerivatives, |i| {
        calls::set_input_derivatives(i, vr, n, order, v)
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _v: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Func::GetRealOutputDerivatives, |i| {
        calls::unsupported(
            i,
            "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder = 0)",
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    guard(c, Func::DoStep, |i| calls::do_step(i, t, h))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard(c, Func::CancelStep, |i| {
        calls::unsupported(i, "fmi2CancelStep (doStep never pends)")
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Status,
) -> fmi2Status {
    guard(c, Func::GetStatus, |i| calls::get_status(i, k, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Real,
) -> fmi2Status {
    guard(c, Func::GetStatus, |i| calls::get_real_status(i, k, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, Func::GetStatus, |i| calls::no_status(i, "Integer", k))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, Func::GetStatus, |i| calls::get_boolean_status(i, k, v))
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2String,
) -> fmi2Status {
    guard(c, Func::GetStatus, |i| calls::no_status(i, "String", k))
}

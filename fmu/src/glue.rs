//! Generic FMI 2.0 Co-Simulation glue: the instance, the state machine checked from one table,
//! and the guard every export goes through (null checks, state check, panic capture, status
//! and logging). It holds no physics: values and steps go to a [`gsa::cosim::Slave`].

use crate::ffi::*;
use gsa::cosim::{Slave, SlaveState};
use gsa::variables::{Causality, Kind, ModelInfo};
use std::collections::HashSet;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// FMI 2.0 Co-Simulation states (section 4.2.4), one bit each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
    Fatal = 64,
}

const INST: u8 = State::Instantiated as u8;
const INIT: u8 = State::InitializationMode as u8;
const STEP: u8 = State::StepComplete as u8;
const FAIL: u8 = State::StepFailed as u8;
const TERM: u8 = State::Terminated as u8;
const ERR: u8 = State::Error as u8;
const FATAL: u8 = State::Fatal as u8;
const ANY_BUT_FATAL: u8 = INST | INIT | STEP | FAIL | TERM | ERR;

/// Each function that takes an instance, and the states it may be called in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

/// The state table (FMI 2.0 section 4.2.4), in one place.
const TABLE: &[(Func, &str, u8)] = &[
    (Func::SetDebugLogging, "fmi2SetDebugLogging", ANY_BUT_FATAL),
    (
        Func::FreeInstance,
        "fmi2FreeInstance",
        ANY_BUT_FATAL | FATAL,
    ),
    (Func::SetupExperiment, "fmi2SetupExperiment", INST),
    (
        Func::EnterInitializationMode,
        "fmi2EnterInitializationMode",
        INST,
    ),
    (
        Func::ExitInitializationMode,
        "fmi2ExitInitializationMode",
        INIT,
    ),
    (Func::Terminate, "fmi2Terminate", STEP | FAIL),
    (Func::Reset, "fmi2Reset", ANY_BUT_FATAL),
    (Func::GetValues, "fmi2Get*", INIT | STEP | FAIL | TERM | ERR),
    (Func::SetValues, "fmi2Set*", INST | INIT | STEP),
    (Func::GetFMUstate, "fmi2GetFMUstate", ANY_BUT_FATAL),
    (Func::SetFMUstate, "fmi2SetFMUstate", ANY_BUT_FATAL),
    (Func::FreeFMUstate, "fmi2FreeFMUstate", ANY_BUT_FATAL),
    (
        Func::SerializedFMUstateSize,
        "fmi2SerializedFMUstateSize",
        ANY_BUT_FATAL,
    ),
    (
        Func::SerializeFMUstate,
        "fmi2SerializeFMUstate",
        ANY_BUT_FATAL,
    ),
    (
        Func::DeSerializeFMUstate,
        "fmi2DeSerializeFMUstate",
        ANY_BUT_FATAL,
    ),
    (
        Func::GetDirectionalDerivative,
        "fmi2GetDirectionalDerivative",
        INIT | STEP | FAIL | TERM | ERR,
    ),
    (
        Func::SetRealInputDerivatives,
        "fmi2SetRealInputDerivatives",
        INST | INIT | STEP,
    ),
    (
        Func::GetRealOutputDerivatives,
        "fmi2GetRealOutputDerivatives",
        STEP | FAIL | TERM | ERR,
    ),
    (Func::DoStep, "fmi2DoStep", STEP),
    (Func::CancelStep, "fmi2CancelStep", 0),
    (Func::GetStatus, "fmi2Get*Status", STEP | FAIL | TERM),
];

fn entry(f: Func) -> (&'static str, u8) {
    let (_, name, mask) = TABLE
        .iter()
        .find(|(g, _, _)| *g == f)
        .expect("every Func is in the table");
    (name, *mask)
}

/// How a call failed.
pub enum Failure {
    /// Misuse or a rejected value: fmi2Error, and the instance keeps its state (nothing was
    /// changed), so the master may correct the call.
    Refused(String),
    /// The model failed (initialisation, a step): fmi2Error and the Error state.
    Model(String),
}

pub type Outcome = Result<fmi2Status, Failure>;

pub fn refuse<T>(msg: impl Into<String>) -> Result<T, Failure> {
    Err(Failure::Refused(msg.into()))
}

/// The host's logger and its environment. gsa calls it only on the host's own thread, during
/// a call into the FMU: messages raised on the model's pool threads are queued and sent by the
/// call before it returns (FMI 2.0 does not promise a logger that is safe from other threads).
#[derive(Clone, Copy)]
pub struct Logger {
    cb: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
}
// SAFETY: the FMI host owns both pointers for the instance's lifetime; gsa calls the logger
// only on the thread of a call the host made into the FMU (see above), never from the pool.
unsafe impl Send for Logger {}

impl Logger {
    pub fn new(cb: fmi2CallbackLogger, env: fmi2ComponentEnvironment) -> Self {
        Logger { cb, env }
    }

    /// Sends `msg` with "%s" as the format: no user text is ever read as a format string.
    pub fn send(&self, instance: &CStr, status: fmi2Status, category: &str, msg: &str) {
        let Some(cb) = self.cb else { return };
        let cat = CString::new(category).unwrap_or_default();
        let text = CString::new(msg.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the pointers are valid C strings for the duration of the call.
        unsafe {
            cb(
                self.env,
                instance.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            )
        }
    }
}

/// One FMU instance.
pub struct Instance {
    pub name: CString,
    pub logger: Logger,
    pub logging_on: bool,
    /// Categories switched on by fmi2SetDebugLogging (empty with logging on: all).
    pub categories: HashSet<String>,
    pub state: State,
    pub slave: Slave,
    /// FMU states handed out by fmi2GetFMUstate / fmi2DeSerializeFMUstate and not yet freed.
    pub states: HashSet<usize>,
    /// VTK snapshots of the charge, when the model has one and `snapshots_s` > 0.
    pub snapshots: Option<gsa::jobs::snapshots::SnapshotWriter>,
}

impl Instance {
    pub fn new(name: CString, logger: Logger, logging_on: bool, info: &'static ModelInfo) -> Self {
        Instance {
            name,
            logger,
            logging_on,
            categories: HashSet::new(),
            state: State::Instantiated,
            slave: Slave::new(info),
            states: HashSet::new(),
            snapshots: None,
        }
    }

    /// Starts the snapshots the parameter `snapshots_s` asks for (s; 0 for none) of an
    /// initialised model with a charge: into `<instanceName>.snapshots/` in the working
    /// directory (the name's characters other than letters, digits, '-', '_' and '.' become
    /// '_'), with the first at once. Returns the folder.
    pub fn start_snapshots(&mut self) -> Result<Option<std::path::PathBuf>, Failure> {
        let name: String = self
            .name
            .to_string_lossy()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' })
            .collect();
        let fail = |e: String| Failure::Model(format!("snapshots: {e}"));
        let dir = std::env::current_dir()
            .map_err(|e| fail(e.to_string()))?
            .join(format!("{name}.snapshots"));
        self.snapshots = gsa::jobs::snapshots::SnapshotWriter::for_slave(&self.slave, &dir)
            .map_err(|e| fail(e.to_string()))?;
        Ok(self.snapshots.is_some().then_some(dir))
    }

    /// Offers the model after a step to the snapshots, if any; a failed write fails the step
    /// (as it stops a `gsa` run), the step itself kept.
    pub fn snapshot(&mut self) -> Result<(), Failure> {
        if let (Some(w), Some(a)) = (self.snapshots.as_mut(), self.slave.absorber()) {
            w.offer(a).map_err(|e| Failure::Model(format!("snapshots: {e}")))?;
        }
        Ok(())
    }

    fn enabled(&self, category: &str) -> bool {
        self.logging_on && (self.categories.is_empty() || self.categories.contains(category))
    }

    /// Logs in `category` if the master switched it on.
    pub fn log(&self, category: &str, msg: &str) {
        if self.enabled(category) {
            self.logger.send(&self.name, FMI2_OK, category, msg);
        }
    }

    /// Errors are always reported: they are the only account of why a call failed.
    pub fn log_error(&self, status: fmi2Status, msg: &str) {
        let category = if status == FMI2_FATAL {
            "logStatusFatal"
        } else {
            "logStatusError"
        };
        self.logger.send(&self.name, status, category, msg);
    }

    /// Index of variable (kind, vr), or a refusal naming it.
    pub fn index(&self, kind: Kind, vr: fmi2ValueReference) -> Result<usize, Failure> {
        match self.slave.info().by_vr(kind, vr) {
            Some((i, _)) => Ok(i),
            None => refuse(format!(
                "no {kind:?} variable has value reference {vr} in {}",
                self.slave.info().identifier
            )),
        }
    }

    /// Whether variable `index` may be set now (FMI 2.0 section 4.2.4 and table of initial).
    pub fn check_settable(&self, index: usize) -> Result<(), Failure> {
        let v = &self.slave.info().variables[index];
        match (v.causality, self.state) {
            (Causality::Input, _) => Ok(()),
            (Causality::Parameter, State::Instantiated | State::InitializationMode) => Ok(()),
            (Causality::Parameter, _) => refuse(format!(
                "{} is a fixed parameter: set it before fmi2ExitInitializationMode",
                v.name
            )),
            _ => refuse(format!("{} is {:?}: it cannot be set", v.name, v.causality)),
        }
    }

    /// Looks up a state pointer handed out by this instance.
    pub fn fmu_state(&self, s: fmi2FMUstate) -> Result<&SlaveState, Failure> {
        if s.is_null() || !self.states.contains(&(s as usize)) {
            return refuse("the FMU state is null or was not made by this instance");
        }
        // SAFETY: in `states`, so it is a live Box<SlaveState> made by this instance.
        Ok(unsafe { &*(s as *const SlaveState) })
    }

    /// Hands out a new state pointer.
    pub fn keep_state(&mut self, s: SlaveState) -> fmi2FMUstate {
        let p = Box::into_raw(Box::new(s)) as fmi2FMUstate;
        self.states.insert(p as usize);
        p
    }

    /// Frees a state pointer handed out by this instance.
    pub fn drop_state(&mut self, s: fmi2FMUstate) -> Result<(), Failure> {
        self.fmu_state(s)?;
        self.states.remove(&(s as usize));
        // SAFETY: it was made by `keep_state` and is removed from the set, so freed once.
        drop(unsafe { Box::from_raw(s as *mut SlaveState) });
        Ok(())
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        for p in self.states.drain() {
            // SAFETY: each entry is a live Box<SlaveState> made by `keep_state`.
            drop(unsafe { Box::from_raw(p as *mut SlaveState) });
        }
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The one guard: instance null check, state check from [`TABLE`], the body under
/// catch_unwind, failures logged and turned into statuses.
pub fn guard(c: fmi2Component, f: Func, body: impl FnOnce(&mut Instance) -> Outcome) -> fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    // SAFETY: a non-null fmi2Component is the Box<Instance> made by fmi2Instantiate; the
    // standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Instance) };
    let (name, mask) = entry(f);
    if inst.state as u8 & mask == 0 {
        let msg = format!("{name} is not allowed in state {:?}", inst.state);
        inst.log_error(FMI2_ERROR, &msg);
        return if inst.state == State::Fatal {
            FMI2_FATAL
        } else {
            FMI2_ERROR
        };
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(status)) => status,
        Ok(Err(Failure::Refused(msg))) => {
            inst.log_error(FMI2_ERROR, &format!("{name}: {msg}"));
            FMI2_ERROR
        }
        Ok(Err(Failure::Model(msg))) => {
            inst.state = State::Error;
            inst.log_error(FMI2_ERROR, &format!("{name}: {msg}"));
            FMI2_ERROR
        }
        Err(p) => {
            inst.state = State::Fatal;
            inst.log_error(
                FMI2_FATAL,
                &format!("{name}: internal error (panic): {}", panic_text(&*p)),
            );
            FMI2_FATAL
        }
    }
}

/// Runs code that has no instance (fmi2Instantiate) under catch_unwind.
pub fn catch<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

/// A slice from a C array, refusing null with n > 0.
pub fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return refuse(format!("{what} is null with {n} entries"));
    }
    // SAFETY: the host passes an array of n elements (FMI 2.0 calling convention).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a C array, refusing null with n > 0.
pub fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return refuse(format!("{what} is null with {n} entries"));
    }
    // SAFETY: as in `slice`, and the host does not alias it during the call.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string, or None for null.
pub fn text<'a>(p: *const c_char) -> Option<&'a CStr> {
    // SAFETY: the host passes null or a NUL-terminated string.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn instance() -> fmi2Component {
        let logger = Logger::new(None, std::ptr::null_mut());
        let inst = Instance::new(
            c"t".to_owned(),
            logger,
            false,
            &gsa::variables::absorber::MODEL,
        );
        Box::into_raw(Box::new(inst)) as fmi2Component
    }

    #[test]
    fn a_panic_in_a_call_becomes_fmi2_fatal_and_only_free_instance_is_left() {
        let c = instance();
        let st = guard(c, Func::SetValues, |_| panic!("boom"));
        assert_eq!(st, FMI2_FATAL);
        // SAFETY: the instance made above, not yet freed.
        assert_eq!(unsafe { &*(c as *const Instance) }.state, State::Fatal);
        // Every later call but FreeInstance is refused with fmi2Fatal, without running.
        let st = guard(c, Func::GetValues, |_| unreachable!("ran in the Fatal state"));
        assert_eq!(st, FMI2_FATAL);
        assert_eq!(guard(c, Func::Reset, |_| unreachable!()), FMI2_FATAL);
        let freed = guard(c, Func::FreeInstance, |_| Ok(FMI2_OK));
        assert_eq!(freed, FMI2_OK);
        // SAFETY: made by `instance`, freed once.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }

    #[test]
    fn a_refusal_leaves_the_state_and_a_model_failure_moves_to_error() {
        let c = instance();
        let st = guard(c, Func::SetValues, |_| refuse("no"));
        assert_eq!(st, FMI2_ERROR);
        // SAFETY: as above.
        assert_eq!(unsafe { &*(c as *const Instance) }.state, State::Instantiated);
        let st = guard(c, Func::SetValues, |_| Err(Failure::Model("broke".into())));
        assert_eq!(st, FMI2_ERROR);
        assert_eq!(unsafe { &*(c as *const Instance) }.state, State::Error);
        assert_eq!(guard(std::ptr::null_mut(), Func::GetValues, |_| Ok(FMI2_OK)), FMI2_ERROR);
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }
}

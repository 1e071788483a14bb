//! An FMI 2.0 Co-Simulation importer: opens any FMU archive, reads its modelDescription, loads
//! its Linux binary with libloading, and drives instances through a safe API. Each status is
//! turned into a `Result` carrying the messages the FMU logged during the call; an instance is
//! freed on Drop, the unpacked archive removed when the last user of it goes.

pub mod cosim;
mod package;

pub use package::{PackageReport, package, package_ssp};

use crate::error::{Error, Result};
use crate::model_description::reader::{self, Description};
use libloading::Library;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub use crate::fmi2::FMI2_CS_FUNCTIONS;
use crate::fmi2::{
    fmi2CallbackFunctions as CallbackFunctions, fmi2Component as Component,
    fmi2Status as Status,
};

/// An FMI call of a loaded FMU that returned fmi2Discard, fmi2Error or fmi2Fatal, with what
/// the FMU logged during the call.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
#[error("{call} returned status {status}: {}", if log.is_empty() { "(nothing logged)".to_string() } else { log.join(" | ") })]
pub struct FmiError {
    /// The function.
    pub call: String,
    /// Its fmi2Status (2 Discard, 3 Error, 4 Fatal).
    pub status: i32,
    /// Messages logged during the call.
    pub log: Vec<String>,
}

unsafe extern "C" {
    /// The logger the FMU calls, printf-like: the C shim formats the message and hands it to
    /// the Sink's `log`.
    fn gsa_host_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        cat: *const c_char,
        fmt: *const c_char,
        ...
    );
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: libc calloc, as FMI 2.0 asks of the host.
    unsafe { libc_calloc(n, size) }
}
unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: pointer from `allocate` or null.
    unsafe { libc_free(p) }
}
unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

/// One message an FMU logged.
#[derive(Clone, Debug, PartialEq)]
pub struct LogRecord {
    /// fmi2Status of the message (0 OK ... 4 Fatal).
    pub status: i32,
    /// Log category.
    pub category: String,
    /// Text.
    pub text: String,
    /// The thread the FMU called the logger from (FMI 2.0 promises only the caller's).
    pub thread: std::thread::ThreadId,
}

/// The component environment: the C shim calls `log` first, so it must lead.
#[repr(C)]
struct Sink {
    log: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    records: Mutex<Vec<LogRecord>>,
    echo: bool,
}

unsafe extern "C" fn sink_log(
    sink: *mut c_void,
    _inst: *const c_char,
    status: c_int,
    cat: *const c_char,
    text: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the environment is the Sink this host made; strings are NUL-terminated.
        let sink = unsafe { &*(sink as *const Sink) };
        let s = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let r = LogRecord {
            status,
            category: s(cat),
            text: s(text),
            thread: std::thread::current().id(),
        };
        if sink.echo {
            eprintln!("[{}] {}", r.category, r.text);
        }
        if let Ok(mut v) = sink.records.lock() {
            v.push(r);
        }
    });
}

/// An unpacked FMU with its loaded binary.
pub struct Fmu {
    inner: Arc<Loaded>,
}

struct Loaded {
    desc: Description,
    dir: PathBuf,
    /// The private folder the archive was unpacked into (removed on Drop, after the library
    /// is unloaded); None for a folder the caller gave.
    owned_dir: Option<tempfile::TempDir>,
    lib: Option<Library>,
}

impl Drop for Loaded {
    fn drop(&mut self) {
        self.lib.take();
        self.owned_dir.take();
    }
}

fn load_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// The most an FMU archive may unpack to (bytes): a zip bomb stops here, not at a full disk.
pub const MAX_UNPACKED_BYTES: u64 = 2 << 30;
/// The most files an FMU archive may hold.
pub const MAX_ENTRIES: usize = 10_000;

/// Unpacks `zip` into `dir`, entry by entry: names that would leave the folder are refused,
/// and so is an archive that unpacks to more than `limit` bytes (counted as written, not as
/// the archive claims) or holds more than [`MAX_ENTRIES`] files.
pub fn unpack(path: &Path, file: std::fs::File, dir: &Path, limit: u64) -> Result<()> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| load_err(path, format!("not an FMU archive: {e}")))?;
    if zip.len() > MAX_ENTRIES {
        return Err(load_err(
            path,
            format!("{} files in the archive; at most {MAX_ENTRIES}", zip.len()),
        ));
    }
    let mut total = 0u64;
    for k in 0..zip.len() {
        let mut entry = zip
            .by_index(k)
            .map_err(|e| load_err(path, format!("cannot unpack: {e}")))?;
        let Some(name) = entry.enclosed_name() else {
            return Err(load_err(
                path,
                format!("entry {:?} would unpack outside its folder", entry.name()),
            ));
        };
        let target = dir.join(name);
        let io = |e: std::io::Error| Error::Io {
            path: target.display().to_string(),
            source: e,
        };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(io)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        let mut out = std::fs::File::create(&target).map_err(io)?;
        let room = limit - total;
        let n = std::io::copy(&mut (&mut entry).take(room + 1), &mut out).map_err(io)?;
        total += n;
        if total > limit {
            return Err(load_err(
                path,
                format!("unpacks to more than {limit} bytes: refused"),
            ));
        }
    }
    Ok(())
}

/// Whether `id` may be a modelIdentifier: FMI 2.0 makes it a C function prefix and a file
/// name, so letters, digits and '_' only, not starting with a digit.
pub fn valid_model_identifier(id: &str) -> bool {
    let mut chars = id.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && id.len() <= 200
}

impl Fmu {
    /// Unpacks `path` (a .fmu archive) into a fresh private folder (mode 0700, a new random
    /// name under the temporary directory), reads its modelDescription and loads
    /// binaries/linux64/<modelIdentifier>.so. At most [`MAX_UNPACKED_BYTES`] are unpacked.
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu> {
        Self::open_limited(path, MAX_UNPACKED_BYTES)
    }

    /// As [`Fmu::open`] with another limit on the unpacked size (bytes).
    pub fn open_limited(path: impl AsRef<Path>, limit: u64) -> Result<Fmu> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        // A random name, created fresh (one that exists is never reused), mode 0700 so no
        // other user can read or swap the binary before it is loaded.
        use std::os::unix::fs::PermissionsExt;
        let tmp = tempfile::Builder::new()
            .prefix("gsa-fmu-")
            .permissions(std::fs::Permissions::from_mode(0o700))
            .tempdir()
            .map_err(|e| Error::Io {
                path: std::env::temp_dir().display().to_string(),
                source: e,
            })?;
        unpack(path, file, tmp.path(), limit)?;
        let dir = tmp.path().to_path_buf();
        Self::from_dir(&dir, Some(tmp))
    }

    /// Uses an already unpacked FMU folder (kept on Drop).
    pub fn open_dir(dir: impl AsRef<Path>) -> Result<Fmu> {
        Self::from_dir(dir.as_ref(), None)
    }

    fn from_dir(dir: &Path, owned_dir: Option<tempfile::TempDir>) -> Result<Fmu> {
        let md = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md).map_err(|e| Error::Io {
            path: md.display().to_string(),
            source: e,
        })?;
        let desc = reader::parse(&xml).map_err(|e| load_err(&md, e.to_string()))?;
        let Some(id) = desc.cs_identifier.clone() else {
            return Err(load_err(&md, "the FMU has no CoSimulation interface"));
        };
        if !valid_model_identifier(&id) {
            return Err(load_err(
                &md,
                format!("modelIdentifier {id:?} is not a plain C name (letters, digits, '_')"),
            ));
        }
        let so = dir
            .join("binaries")
            .join("linux64")
            .join(format!("{id}.so"));
        // SAFETY: loading a shared library runs its initialisers; an FMU is trusted code.
        let lib = unsafe { Library::new(&so) }.map_err(|e| load_err(&so, e.to_string()))?;
        let missing: Vec<&str> = FMI2_CS_FUNCTIONS
            .iter()
            .filter(|f| unsafe { lib.get::<*const c_void>(f.as_bytes()) }.is_err())
            .copied()
            .collect();
        if !missing.is_empty() {
            return Err(load_err(
                &so,
                format!("missing FMI 2.0 functions: {}", missing.join(", ")),
            ));
        }
        Ok(Fmu {
            inner: Arc::new(Loaded {
                desc,
                dir: dir.to_path_buf(),
                owned_dir,
                lib: Some(lib),
            }),
        })
    }

    /// Its model description.
    pub fn description(&self) -> &Description {
        &self.inner.desc
    }

    /// The folder it was unpacked into.
    pub fn dir(&self) -> &Path {
        &self.inner.dir
    }

    /// A new Co-Simulation instance (fmi2Instantiate with the FMU's own GUID).
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance> {
        let guid = self.inner.desc.guid.clone();
        self.instantiate_with_guid(name, &guid, logging_on)
    }

    /// As `instantiate`, passing `guid` instead of the FMU's (to test GUID checks).
    pub fn instantiate_with_guid(
        &self,
        name: &str,
        guid: &str,
        logging_on: bool,
    ) -> Result<Instance> {
        let sink = Box::new(Sink {
            log: sink_log,
            records: Mutex::new(Vec::new()),
            echo: std::env::var_os("GSA_FMU_ECHO").is_some(),
        });
        let cb = Box::new(CallbackFunctions {
            logger: Some(gsa_host_logger),
            allocate_memory: Some(allocate),
            free_memory: Some(free),
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let c_name =
            CString::new(name).map_err(|_| Error::State("instance name has a NUL".into()))?;
        let c_guid = CString::new(guid).map_err(|_| Error::State("GUID has a NUL".into()))?;
        let res = format!("file://{}/resources", self.inner.dir.display());
        let c_res = CString::new(res).map_err(|_| Error::State("path has a NUL".into()))?;
        type Inst = unsafe extern "C" fn(
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const CallbackFunctions,
            c_int,
            c_int,
        ) -> Component;
        let f: Inst = self.sym("fmi2Instantiate")?;
        // SAFETY: arguments per FMI 2.0; `cb` and `sink` outlive the instance (owned by it).
        let c = unsafe {
            f(
                c_name.as_ptr(),
                1,
                c_guid.as_ptr(),
                c_res.as_ptr(),
                &*cb,
                0,
                logging_on as c_int,
            )
        };
        let inst = Instance {
            fmu: self.inner.clone(),
            c,
            _cb: cb,
            sink,
            name: name.to_string(),
        };
        if c.is_null() {
            let log = inst.take_log().into_iter().map(|r| r.text).collect();
            return Err(FmiError {
                call: "fmi2Instantiate".into(),
                status: 3,
                log,
            }
            .into());
        }
        Ok(inst)
    }

    fn sym<T: Copy>(&self, name: &str) -> Result<T> {
        self.inner.sym(name)
    }
}

impl Loaded {
    fn sym<T: Copy>(&self, name: &str) -> Result<T> {
        let lib = self
            .lib
            .as_ref()
            .expect("library loaded while the FMU lives");
        // SAFETY: T is the FMI 2.0 signature of `name`.
        unsafe { lib.get::<T>(name.as_bytes()) }
            .map(|s| *s)
            .map_err(|e| Error::State(format!("{name}: {e}")))
    }
}

/// A saved FMU state (fmi2FMUstate): freed by `free_state`, or by the FMU with its instance.
pub struct FmuState {
    ptr: *mut c_void,
}

/// One FMU instance.
pub struct Instance {
    fmu: Arc<Loaded>,
    c: Component,
    _cb: Box<CallbackFunctions>,
    sink: Box<Sink>,
    name: String,
}

macro_rules! call {
    ($self:ident, $name:literal, $ty:ty, $($arg:expr),*) => {{
        let f: $ty = $self.fmu.sym($name)?;
        // SAFETY: FMI 2.0 signature and arguments; the instance pointer is live.
        let st = unsafe { f($self.c, $($arg),*) };
        $self.check($name, st)
    }};
}

impl Instance {
    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Messages logged since the last call of this.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.sink
            .records
            .lock()
            .map(|mut v| std::mem::take(&mut *v))
            .unwrap_or_default()
    }

    fn check(&self, call: &str, st: Status) -> Result<()> {
        if st == 0 || st == 1 {
            return Ok(());
        }
        let log = self.take_log();
        Err(FmiError {
            call: call.into(),
            status: st,
            log: log.into_iter().map(|r| r.text).collect(),
        }
        .into())
    }

    /// Value reference of a variable by name.
    pub fn vr(&self, name: &str) -> Result<u32> {
        self.fmu.desc.variable(name).map(|v| v.vr).ok_or_else(|| {
            Error::State(format!("{}: no variable {name}", self.fmu.desc.model_name))
        })
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let c: Vec<CString> = categories
            .iter()
            .map(|s| CString::new(*s).unwrap_or_default())
            .collect();
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        call!(
            self,
            "fmi2SetDebugLogging",
            unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status,
            on as c_int,
            p.len(),
            p.as_ptr()
        )
    }

    /// fmi2SetupExperiment with a start time (s).
    pub fn setup_experiment(&mut self, start: f64) -> Result<()> {
        call!(
            self,
            "fmi2SetupExperiment",
            unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
            0,
            0.0,
            start,
            0,
            0.0
        )
    }
    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2EnterInitializationMode",
            unsafe extern "C" fn(Component) -> Status,
        )
    }
    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2ExitInitializationMode",
            unsafe extern "C" fn(Component) -> Status,
        )
    }
    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2Terminate",
            unsafe extern "C" fn(Component) -> Status,
        )
    }
    /// fmi2Reset.
    pub fn reset(&mut self) -> Result<()> {
        call!(self, "fmi2Reset", unsafe extern "C" fn(Component) -> Status,)
    }
    /// fmi2SetReal.
    pub fn set_real(&mut self, vr: &[u32], v: &[f64]) -> Result<()> {
        assert_eq!(vr.len(), v.len());
        call!(
            self,
            "fmi2SetReal",
            unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> Status,
            vr.as_ptr(),
            vr.len(),
            v.as_ptr()
        )
    }
    /// fmi2GetReal.
    pub fn get_real(&mut self, vr: &[u32]) -> Result<Vec<f64>> {
        let mut v = vec![0.0; vr.len()];
        call!(
            self,
            "fmi2GetReal",
            unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> Status,
            vr.as_ptr(),
            vr.len(),
            v.as_mut_ptr()
        )?;
        Ok(v)
    }
    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vr: &[u32], v: &[i32]) -> Result<()> {
        assert_eq!(vr.len(), v.len());
        call!(
            self,
            "fmi2SetInteger",
            unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> Status,
            vr.as_ptr(),
            vr.len(),
            v.as_ptr()
        )
    }
    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vr: &[u32]) -> Result<Vec<i32>> {
        let mut v = vec![0; vr.len()];
        call!(
            self,
            "fmi2GetInteger",
            unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> Status,
            vr.as_ptr(),
            vr.len(),
            v.as_mut_ptr()
        )?;
        Ok(v)
    }
    /// Sets a variable by name from a number, as Real or Integer per its declaration.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<()> {
        let v = self.fmu.desc.variable(name).cloned().ok_or_else(|| {
            Error::State(format!("{}: no variable {name}", self.fmu.desc.model_name))
        })?;
        match v.kind.as_str() {
            "Real" => self.set_real(&[v.vr], &[value]),
            "Integer" if value.fract() == 0.0 && value.abs() <= i32::MAX as f64 => {
                self.set_integer(&[v.vr], &[value as i32])
            }
            "Integer" => Err(Error::Variable {
                name: name.into(),
                value,
                allowed: "an integer".into(),
            }),
            k => Err(Error::State(format!(
                "{name}: {k} variables are not settable from a number"
            ))),
        }
    }
    /// Gets a Real variable by name.
    pub fn get_by_name(&mut self, name: &str) -> Result<f64> {
        let v = self.fmu.desc.variable(name).cloned().ok_or_else(|| {
            Error::State(format!("{}: no variable {name}", self.fmu.desc.model_name))
        })?;
        // An Integer's value reference names another variable among the Reals.
        match v.kind.as_str() {
            "Integer" => Ok(self.get_integer(&[v.vr])?[0] as f64),
            _ => Ok(self.get_real(&[v.vr])?[0]),
        }
    }
    /// fmi2SetRealInputDerivatives (order 1 for each).
    pub fn set_input_derivatives(&mut self, vr: &[u32], v: &[f64]) -> Result<()> {
        let order = vec![1 as c_int; vr.len()];
        call!(
            self,
            "fmi2SetRealInputDerivatives",
            unsafe extern "C" fn(
                Component,
                *const c_uint,
                usize,
                *const c_int,
                *const f64,
            ) -> Status,
            vr.as_ptr(),
            vr.len(),
            order.as_ptr(),
            v.as_ptr()
        )
    }
    /// fmi2DoStep from `t` by `h` (s).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        call!(
            self,
            "fmi2DoStep",
            unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
            t,
            h,
            // noSetFMUStatePriorToCurrentPoint: false, since this host lets its user set any
            // saved state, earlier ones included.
            0
        )
    }
    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> Result<FmuState> {
        let mut p: *mut c_void = std::ptr::null_mut();
        call!(
            self,
            "fmi2GetFMUstate",
            unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
            &mut p
        )?;
        Ok(FmuState { ptr: p })
    }
    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, s: &FmuState) -> Result<()> {
        call!(
            self,
            "fmi2SetFMUstate",
            unsafe extern "C" fn(Component, *mut c_void) -> Status,
            s.ptr
        )
    }
    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, mut s: FmuState) -> Result<()> {
        call!(
            self,
            "fmi2FreeFMUstate",
            unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
            &mut s.ptr
        )
    }
    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    pub fn serialize(&mut self, s: &FmuState) -> Result<Vec<u8>> {
        let mut n = 0usize;
        call!(
            self,
            "fmi2SerializedFMUstateSize",
            unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> Status,
            s.ptr,
            &mut n
        )?;
        let mut buf = vec![0u8; n];
        call!(
            self,
            "fmi2SerializeFMUstate",
            unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> Status,
            s.ptr,
            buf.as_mut_ptr() as *mut c_char,
            n
        )?;
        Ok(buf)
    }
    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<FmuState> {
        let mut p: *mut c_void = std::ptr::null_mut();
        call!(
            self,
            "fmi2DeSerializeFMUstate",
            unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> Status,
            bytes.as_ptr() as *const c_char,
            bytes.len(),
            &mut p
        )?;
        Ok(FmuState { ptr: p })
    }
    /// Calls any function of the form `fmi2Status f(fmi2Component)` by name: for tests of
    /// the state machine (e.g. fmi2CancelStep).
    pub fn call_plain(&mut self, name: &str) -> Result<()> {
        let f: unsafe extern "C" fn(Component) -> Status = self.fmu.sym(name)?;
        // SAFETY: the caller names a function with this signature.
        let st = unsafe { f(self.c) };
        self.check(name, st)
    }
    /// The raw fmi2Component (for tests that pass bad arguments on purpose).
    pub fn raw(&self) -> *mut c_void {
        self.c
    }
    /// Looks up a raw symbol of the FMU's binary (for tests).
    pub fn symbol<T: Copy>(&self, name: &str) -> Result<T> {
        self.fmu.sym(name)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.c.is_null() {
            return;
        }
        if let Ok(f) = self
            .fmu
            .sym::<unsafe extern "C" fn(Component)>("fmi2FreeInstance")
        {
            // SAFETY: live instance, freed once.
            unsafe { f(self.c) };
        }
        self.c = std::ptr::null_mut();
    }
}

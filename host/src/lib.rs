//! A small FMI 2.0 co-simulation master: loads an FMU and drives it through its C ABI.
//!
//! - [`Fmu::load`] unpacks an `.fmu` into a private directory under
//!   [`std::env::temp_dir`] (removed when the [`Fmu`] is dropped), parses
//!   `modelDescription.xml` and loads `binaries/<platform>/<modelIdentifier>`;
//!   [`Fmu::from_dir`] uses an unpacked FMU and [`Fmu::from_library`] a
//!   library plus the XML text. All 34 fmi2 functions are resolved at load
//!   (a missing one is an error, as in fmpy).
//! - [`Instance`] is one instantiated slave; its methods return
//!   `Result<_, HostError>`: `fmi2Error`/`fmi2Fatal` (and `fmi2Discard`, except
//!   from [`Instance::do_step`], where it is `Ok(Status::Discard)`) become a
//!   [`HostError::Call`] carrying the messages the FMU logged during the call.
//!   Dropping an instance frees the FMU states it still holds and calls
//!   `fmi2FreeInstance`.
//!
//! # The logger
//!
//! `fmi2CallbackLogger` is variadic, and stable Rust cannot define variadic
//! functions. The logger here is a non-variadic `extern "C"` function with the
//! five fixed parameters, stored in the callback struct as the variadic type.
//! This is deliberate: on the System V x86-64 and AAPCS64 (Linux) calling
//! conventions, and on Windows x64, the fixed arguments of a variadic call are
//! passed exactly as those of a non-variadic call, so the five fixed
//! arguments are read correctly; the variadic arguments are ignored. The
//! build refuses other architectures. Consequently the message is not
//! printf-formatted: only the escapes `%%` → `%` and `##` → `#` are undone
//! (an FMU that escapes its messages, as FMI asks, loses nothing).
//! Messages go to a per-instance `Mutex<Vec<LogMessage>>` reached through
//! `componentEnvironment`.

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
compile_error!(
    "host's non-variadic logger is only checked for the x86-64 and AArch64 calling conventions"
);

pub mod ffi;

use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fmt;
use std::path::{Path, PathBuf};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

pub use ffi::RawFunctions;

/// `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the enum (a broken FMU).
    Invalid(i32),
}

impl Status {
    pub fn from_raw(raw: c_int) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }

    pub fn to_raw(self) -> c_int {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
            Status::Pending => 5,
            Status::Invalid(x) => x,
        }
    }
}

/// One message the FMU sent to the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogMessage {
    pub status: Status,
    pub category: String,
    /// The message with `%%` and `##` unescaped.
    pub message: String,
    /// The message exactly as the FMU passed it.
    pub raw: String,
}

impl fmt::Display for LogMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{:?}] [{}] {}",
            self.status, self.category, self.message
        )
    }
}

/// Everything that can go wrong in the master.
#[derive(Debug)]
pub enum HostError {
    Io(String),
    Zip(String),
    Xml(String),
    Library(String),
    /// No variable of that name in the model description.
    UnknownVariable(String),
    /// Arguments the master itself refuses (e.g. slices of different length).
    Usage(String),
    /// fmi2Instantiate returned NULL.
    Instantiate {
        messages: Vec<LogMessage>,
    },
    /// An fmi2 function returned a status the call does not accept.
    Call {
        function: &'static str,
        status: Status,
        messages: Vec<LogMessage>,
    },
}

impl HostError {
    /// The FMU's messages attached to this error.
    pub fn messages(&self) -> &[LogMessage] {
        match self {
            HostError::Instantiate { messages } | HostError::Call { messages, .. } => messages,
            _ => &[],
        }
    }

    /// The status of a failed call, if it was one.
    pub fn status(&self) -> Option<Status> {
        match self {
            HostError::Call { status, .. } => Some(*status),
            _ => None,
        }
    }
}

impl fmt::Display for HostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HostError::Io(e) => write!(f, "I/O error: {e}"),
            HostError::Zip(e) => write!(f, "cannot unpack the FMU: {e}"),
            HostError::Xml(e) => write!(f, "modelDescription.xml: {e}"),
            HostError::Library(e) => write!(f, "cannot load the FMU's library: {e}"),
            HostError::UnknownVariable(n) => write!(f, "no variable named {n:?}"),
            HostError::Usage(e) => write!(f, "{e}"),
            HostError::Instantiate { messages } => {
                write!(f, "fmi2Instantiate returned NULL")?;
                for m in messages {
                    write!(f, "; {}", m.message)?;
                }
                Ok(())
            }
            HostError::Call {
                function,
                status,
                messages,
            } => {
                write!(f, "{function} returned {status:?}")?;
                for m in messages {
                    write!(f, "; {}", m.message)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for HostError {}

fn io<E: fmt::Display>(e: E) -> HostError {
    HostError::Io(e.to_string())
}

// ----- model description -----------------------------------------------------

/// One `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    /// "Real", "Integer", "Boolean", "String" or "Enumeration".
    pub var_type: String,
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub start: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// What the master needs from modelDescription.xml.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    /// From `<CoSimulation modelIdentifier>`.
    pub model_identifier: String,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub log_categories: Vec<String>,
    pub variables: Vec<ScalarVariable>,
    pub default_experiment: DefaultExperiment,
}

impl ModelDescription {
    /// Parses the XML text.
    pub fn parse(xml: &str) -> Result<ModelDescription, HostError> {
        let doc = roxmltree::Document::parse(xml).map_err(|e| HostError::Xml(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(HostError::Xml(format!(
                "root element is <{}>, not <fmiModelDescription>",
                root.tag_name().name()
            )));
        }
        let attr = |n: roxmltree::Node, a: &str| n.attribute(a).map(str::to_string);
        let required = |n: roxmltree::Node, a: &str| {
            attr(n, a).ok_or_else(|| {
                HostError::Xml(format!("<{}> has no {a} attribute", n.tag_name().name()))
            })
        };
        fn child<'a, 'i>(
            n: roxmltree::Node<'a, 'i>,
            name: &str,
        ) -> Option<roxmltree::Node<'a, 'i>> {
            n.children()
                .find(|c| c.is_element() && c.tag_name().name() == name)
        }
        let cs = child(root, "CoSimulation")
            .ok_or_else(|| HostError::Xml("no <CoSimulation> element".into()))?;
        let flag = |a: &str| cs.attribute(a) == Some("true");
        let float = |n: roxmltree::Node, a: &str| -> Result<Option<f64>, HostError> {
            n.attribute(a)
                .map(|s| {
                    s.trim()
                        .parse::<f64>()
                        .map_err(|e| HostError::Xml(format!("{a}={s:?}: {e}")))
                })
                .transpose()
        };
        let default_experiment = match child(root, "DefaultExperiment") {
            Some(d) => DefaultExperiment {
                start_time: float(d, "startTime")?,
                stop_time: float(d, "stopTime")?,
                tolerance: float(d, "tolerance")?,
                step_size: float(d, "stepSize")?,
            },
            None => DefaultExperiment::default(),
        };
        let log_categories = child(root, "LogCategories")
            .map(|l| {
                l.children()
                    .filter(|c| c.is_element())
                    .filter_map(|c| attr(c, "name"))
                    .collect()
            })
            .unwrap_or_default();
        let mut variables = Vec::new();
        if let Some(mv) = child(root, "ModelVariables") {
            for sv in mv
                .children()
                .filter(|c| c.is_element() && c.tag_name().name() == "ScalarVariable")
            {
                let name = required(sv, "name")?;
                let vr_text = required(sv, "valueReference")?;
                let value_reference = vr_text.trim().parse::<u32>().map_err(|e| {
                    HostError::Xml(format!("{name}: valueReference {vr_text:?}: {e}"))
                })?;
                let ty = sv
                    .children()
                    .find(|c| c.is_element())
                    .ok_or_else(|| HostError::Xml(format!("{name}: no type element")))?;
                variables.push(ScalarVariable {
                    name,
                    value_reference,
                    var_type: ty.tag_name().name().to_string(),
                    causality: attr(sv, "causality").unwrap_or_else(|| "local".into()),
                    variability: attr(sv, "variability").unwrap_or_else(|| "continuous".into()),
                    initial: attr(sv, "initial"),
                    start: attr(ty, "start"),
                });
            }
        }
        Ok(ModelDescription {
            fmi_version: required(root, "fmiVersion")?,
            model_name: required(root, "modelName")?,
            guid: required(root, "guid")?,
            model_identifier: required(cs, "modelIdentifier")?,
            can_get_and_set_fmu_state: flag("canGetAndSetFMUstate"),
            can_serialize_fmu_state: flag("canSerializeFMUstate"),
            log_categories,
            variables,
            default_experiment,
        })
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

// ----- the FMU ----------------------------------------------------------------

/// A directory removed (recursively) on drop.
#[derive(Debug)]
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> Result<TempDir, HostError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("host-fmu-{}-{n}-{nanos:x}", std::process::id()));
        std::fs::create_dir(&dir).map_err(|e| HostError::Io(format!("{}: {e}", dir.display())))?;
        Ok(TempDir(dir))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The platform folder and library suffix of `binaries/`.
pub fn platform() -> (&'static str, &'static str) {
    if cfg!(target_os = "windows") {
        ("win64", "dll")
    } else if cfg!(target_os = "macos") {
        ("darwin64", "dylib")
    } else {
        ("linux64", "so")
    }
}

/// A loaded FMU.
pub struct Fmu {
    description: ModelDescription,
    functions: RawFunctions,
    // Dropped after `functions` is unusable (fields drop in order): the
    // library, then the unpacked directory.
    _library: libloading::Library,
    _dir: Option<TempDir>,
    dir: Option<PathBuf>,
    /// Live FMU states (instance id, state pointer), so that a state freed
    /// through any instance is not freed again when its maker is dropped.
    live_states: Mutex<Vec<(u64, usize)>>,
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("model_identifier", &self.description.model_identifier)
            .field("guid", &self.description.guid)
            .field("dir", &self.dir)
            .finish()
    }
}

impl Fmu {
    /// Unpacks an `.fmu` archive into a private temporary directory and loads it.
    pub fn load(fmu_zip: &Path) -> Result<Fmu, HostError> {
        let file = std::fs::File::open(fmu_zip)
            .map_err(|e| HostError::Io(format!("{}: {e}", fmu_zip.display())))?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| HostError::Zip(e.to_string()))?;
        let tmp = TempDir::new()?;
        for i in 0..archive.len() {
            let mut entry = archive
                .by_index(i)
                .map_err(|e| HostError::Zip(e.to_string()))?;
            let rel = entry.enclosed_name().ok_or_else(|| {
                HostError::Zip(format!("entry {:?} leaves the archive", entry.name()))
            })?;
            let out = tmp.0.join(rel);
            if entry.is_dir() {
                std::fs::create_dir_all(&out).map_err(io)?;
                continue;
            }
            if let Some(parent) = out.parent() {
                std::fs::create_dir_all(parent).map_err(io)?;
            }
            let mut f = std::fs::File::create(&out).map_err(io)?;
            std::io::copy(&mut entry, &mut f).map_err(|e| HostError::Zip(e.to_string()))?;
        }
        let mut fmu = Fmu::from_dir(&tmp.0)?;
        fmu._dir = Some(tmp);
        Ok(fmu)
    }

    /// Loads an unpacked FMU (a directory with modelDescription.xml and binaries/).
    pub fn from_dir(dir: &Path) -> Result<Fmu, HostError> {
        let xml_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| HostError::Io(format!("{}: {e}", xml_path.display())))?;
        let md = ModelDescription::parse(&xml)?;
        let (plat, ext) = platform();
        let so = dir
            .join("binaries")
            .join(plat)
            .join(format!("{}.{ext}", md.model_identifier));
        let mut fmu = Fmu::with_description(&so, md)?;
        fmu.dir = Some(dir.to_path_buf());
        Ok(fmu)
    }

    /// Loads a shared library with the given model description (for tests
    /// that have the library and the XML but no archive).
    pub fn from_library(so: &Path, model_description_xml: &str) -> Result<Fmu, HostError> {
        Fmu::with_description(so, ModelDescription::parse(model_description_xml)?)
    }

    fn with_description(so: &Path, description: ModelDescription) -> Result<Fmu, HostError> {
        if description.fmi_version != "2.0" {
            return Err(HostError::Xml(format!(
                "fmiVersion is {:?}, this master runs FMI 2.0",
                description.fmi_version
            )));
        }
        // SAFETY: loading an FMU runs its initializers; that is what an FMU is for.
        let library = unsafe { libloading::Library::new(so) }
            .map_err(|e| HostError::Library(format!("{}: {e}", so.display())))?;
        // SAFETY: an FMI 2.0 library exports these symbols with these types.
        let functions = unsafe { RawFunctions::load(&library) }
            .map_err(|e| HostError::Library(format!("{}: missing symbol {e}", so.display())))?;
        Ok(Fmu {
            description,
            functions,
            _library: library,
            _dir: None,
            dir: None,
            live_states: Mutex::new(Vec::new()),
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.description
    }

    /// The directory the FMU was unpacked in (or loaded from).
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The resolved fmi2 functions.
    pub fn functions(&self) -> &RawFunctions {
        &self.functions
    }

    /// The value reference of the variable `name`.
    pub fn vr(&self, name: &str) -> Result<u32, HostError> {
        self.description
            .variable(name)
            .map(|v| v.value_reference)
            .ok_or_else(|| HostError::UnknownVariable(name.to_string()))
    }

    /// `fmi2GetTypesPlatform` and `fmi2GetVersion`.
    pub fn types_platform_and_version(&self) -> (String, String) {
        // SAFETY: both return static NUL-terminated strings.
        unsafe {
            let s = |p: *const c_char| {
                if p.is_null() {
                    String::new()
                } else {
                    CStr::from_ptr(p).to_string_lossy().into_owned()
                }
            };
            (
                s((self.functions.fmi2GetTypesPlatform)()),
                s((self.functions.fmi2GetVersion)()),
            )
        }
    }

    /// Instantiates a co-simulation slave with the model description's GUID.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance<'_>, HostError> {
        let guid = self.description.guid.clone();
        self.instantiate_with(name, &guid, ffi::FMI2_CO_SIMULATION, logging_on)
    }

    /// Instantiates with an explicit GUID and fmuType (for tests of refusals).
    pub fn instantiate_with(
        &self,
        name: &str,
        guid: &str,
        fmu_type: ffi::FmuType,
        logging_on: bool,
    ) -> Result<Instance<'_>, HostError> {
        let log: Box<Mutex<Vec<LogMessage>>> = Box::new(Mutex::new(Vec::new()));
        let env = &*log as *const Mutex<Vec<LogMessage>> as *mut c_void;
        // SAFETY: the non-variadic logger reads only the five fixed
        // arguments, which every supported calling convention passes like a
        // non-variadic call (see the crate documentation).
        let logger: ffi::CallbackLogger =
            unsafe { std::mem::transmute::<LoggerFn, ffi::CallbackLogger>(logger as LoggerFn) };
        let callbacks = ffi::CallbackFunctions {
            logger: Some(logger),
            allocateMemory: Some(allocate_memory),
            freeMemory: Some(free_memory),
            stepFinished: None,
            componentEnvironment: env,
        };
        let cname = CString::new(name).map_err(|e| HostError::Usage(e.to_string()))?;
        let cguid = CString::new(guid).map_err(|e| HostError::Usage(e.to_string()))?;
        let resources = match &self.dir {
            Some(d) => format!("file://{}/resources", d.display()),
            None => String::new(),
        };
        let cres = CString::new(resources).map_err(|e| HostError::Usage(e.to_string()))?;
        // SAFETY: valid NUL-terminated strings and a callback struct that
        // outlives the call (the FMU copies it; `log` lives as long as the instance).
        let c = unsafe {
            (self.functions.fmi2Instantiate)(
                if name.is_empty() {
                    ptr::null()
                } else {
                    cname.as_ptr()
                },
                fmu_type,
                cguid.as_ptr(),
                cres.as_ptr(),
                &callbacks,
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            let messages = log.lock().map(|m| m.clone()).unwrap_or_default();
            return Err(HostError::Instantiate { messages });
        }
        static NEXT_ID: AtomicU64 = AtomicU64::new(0);
        Ok(Instance {
            fmu: self,
            c,
            log,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            seen: Cell::new(0),
        })
    }
}

type LoggerFn = unsafe extern "C" fn(
    ffi::ComponentEnvironment,
    ffi::FmiString,
    ffi::RawStatus,
    ffi::FmiString,
    ffi::FmiString,
);

/// Undoes the FMU's printf escapes `%%` and `##`.
pub fn unescape(message: &str) -> String {
    message.replace("%%", "%").replace("##", "#")
}

unsafe extern "C" fn logger(
    env: ffi::ComponentEnvironment,
    _instance_name: ffi::FmiString,
    status: ffi::RawStatus,
    category: ffi::FmiString,
    message: ffi::FmiString,
) {
    if env.is_null() {
        return;
    }
    let text = |p: ffi::FmiString| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let raw = text(message);
    let entry = LogMessage {
        status: Status::from_raw(status),
        category: text(category),
        message: unescape(&raw),
        raw,
    };
    let log = &*(env as *const Mutex<Vec<LogMessage>>);
    if let Ok(mut v) = log.lock() {
        v.push(entry);
    }
}

unsafe extern "C" fn allocate_memory(nobj: usize, size: usize) -> *mut c_void {
    libc_calloc(nobj, size)
}

unsafe extern "C" fn free_memory(obj: *mut c_void) {
    libc_free(obj)
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(nobj: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(obj: *mut c_void);
}

// ----- instances ----------------------------------------------------------------

/// An FMU state obtained from [`Instance::get_fmu_state`] or
/// [`Instance::deserialize_fmu_state`]. Free it with
/// [`Instance::free_fmu_state`] (through any instance of the same FMU);
/// states not freed are freed when the instance that made them is dropped,
/// so do not use a state after its maker is gone.
#[derive(Debug, PartialEq, Eq)]
pub struct FmuState(ffi::FMUstate);

impl FmuState {
    pub fn as_ptr(&self) -> ffi::FMUstate {
        self.0
    }
}

/// One instantiated co-simulation slave.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    c: ffi::Component,
    log: Box<Mutex<Vec<LogMessage>>>,
    id: u64,
    seen: Cell<usize>,
}

// SAFETY: FMI 2.0 allows an instance to be used from any thread as long as
// calls on it do not overlap; `&mut self`/`&self` plus !Sync guarantee that.
// The log is behind a Mutex.
unsafe impl Send for Instance<'_> {}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        let f = &self.fmu.functions;
        let mine: Vec<usize> = match self.fmu.live_states.lock() {
            Ok(mut live) => {
                let mine = live
                    .iter()
                    .filter(|(id, _)| *id == self.id)
                    .map(|(_, p)| *p)
                    .collect();
                live.retain(|(id, _)| *id != self.id);
                mine
            }
            Err(_) => Vec::new(),
        };
        // SAFETY: the states are live (registered, not freed) and the
        // component came from this FMU.
        unsafe {
            for p in mine {
                let mut s = p as ffi::FMUstate;
                (f.fmi2FreeFMUstate)(self.c, &mut s);
            }
            (f.fmi2FreeInstance)(self.c);
        }
    }
}

impl<'a> Instance<'a> {
    pub fn fmu(&self) -> &'a Fmu {
        self.fmu
    }

    /// The component pointer and the functions, for raw (also illegal) calls.
    pub fn raw(&self) -> (ffi::Component, &'a RawFunctions) {
        (self.c, &self.fmu.functions)
    }

    /// Every message logged so far.
    pub fn messages(&self) -> Vec<LogMessage> {
        self.log.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// Forgets the messages logged so far.
    pub fn clear_messages(&self) {
        if let Ok(mut m) = self.log.lock() {
            m.clear();
        }
        self.seen.set(0);
    }

    fn mark(&self) -> usize {
        self.log.lock().map(|m| m.len()).unwrap_or(0)
    }

    fn since(&self, start: usize) -> Vec<LogMessage> {
        self.log
            .lock()
            .map(|m| m.get(start..).map(<[_]>::to_vec).unwrap_or_default())
            .unwrap_or_default()
    }

    /// OK and Warning pass; anything else is an error with the call's messages.
    fn check(&self, function: &'static str, start: usize, raw: c_int) -> Result<(), HostError> {
        match Status::from_raw(raw) {
            Status::Ok | Status::Warning => Ok(()),
            status => Err(HostError::Call {
                function,
                status,
                messages: self.since(start),
            }),
        }
    }

    fn same_len(a: usize, b: usize, what: &str) -> Result<(), HostError> {
        if a == b {
            Ok(())
        } else {
            Err(HostError::Usage(format!(
                "{what}: {a} value references but {b} values"
            )))
        }
    }

    /// fmi2SetDebugLogging (`categories` empty: all).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), HostError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).map_err(|e| HostError::Usage(e.to_string())))
            .collect::<Result<_, _>>()?;
        let ptrs: Vec<ffi::FmiString> = owned.iter().map(|c| c.as_ptr()).collect();
        let m = self.mark();
        // SAFETY: valid component and array of `ptrs.len()` strings.
        let r = unsafe {
            (self.fmu.functions.fmi2SetDebugLogging)(self.c, on as c_int, ptrs.len(), ptrs.as_ptr())
        };
        self.check("fmi2SetDebugLogging", m, r)
    }

    /// fmi2SetupExperiment without tolerance.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), HostError> {
        let m = self.mark();
        // SAFETY: valid component.
        let r = unsafe {
            (self.fmu.functions.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", m, r)
    }

    fn simple(&mut self, name: &'static str, f: ffi::ComponentFn) -> Result<(), HostError> {
        let m = self.mark();
        // SAFETY: valid component.
        let r = unsafe { f(self.c) };
        self.check(name, m, r)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), HostError> {
        self.simple(
            "fmi2EnterInitializationMode",
            self.fmu.functions.fmi2EnterInitializationMode,
        )
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), HostError> {
        self.simple(
            "fmi2ExitInitializationMode",
            self.fmu.functions.fmi2ExitInitializationMode,
        )
    }

    pub fn terminate(&mut self) -> Result<(), HostError> {
        self.simple("fmi2Terminate", self.fmu.functions.fmi2Terminate)
    }

    pub fn reset(&mut self) -> Result<(), HostError> {
        self.simple("fmi2Reset", self.fmu.functions.fmi2Reset)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), HostError> {
        Self::same_len(vrs.len(), values.len(), "set_real")?;
        let m = self.mark();
        // SAFETY: arrays of equal length.
        let r = unsafe {
            (self.fmu.functions.fmi2SetReal)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", m, r)
    }

    pub fn get_real(&self, vrs: &[u32]) -> Result<Vec<f64>, HostError> {
        let mut out = vec![0.0; vrs.len()];
        let m = self.mark();
        // SAFETY: arrays of equal length.
        let r = unsafe {
            (self.fmu.functions.fmi2GetReal)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", m, r)?;
        Ok(out)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), HostError> {
        Self::same_len(vrs.len(), values.len(), "set_boolean")?;
        let raw: Vec<c_int> = values.iter().map(|&b| b as c_int).collect();
        let m = self.mark();
        // SAFETY: arrays of equal length.
        let r = unsafe {
            (self.fmu.functions.fmi2SetBoolean)(self.c, vrs.as_ptr(), vrs.len(), raw.as_ptr())
        };
        self.check("fmi2SetBoolean", m, r)
    }

    pub fn get_boolean(&self, vrs: &[u32]) -> Result<Vec<bool>, HostError> {
        let mut out = vec![0 as c_int; vrs.len()];
        let m = self.mark();
        // SAFETY: arrays of equal length.
        let r = unsafe {
            (self.fmu.functions.fmi2GetBoolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", m, r)?;
        Ok(out.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2SetRealInputDerivatives with one order for all.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        order: i32,
        values: &[f64],
    ) -> Result<(), HostError> {
        Self::same_len(vrs.len(), values.len(), "set_real_input_derivatives")?;
        let orders = vec![order as c_int; vrs.len()];
        let m = self.mark();
        // SAFETY: arrays of equal length.
        let r = unsafe {
            (self.fmu.functions.fmi2SetRealInputDerivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", m, r)
    }

    /// fmi2DoStep: OK, Warning, Discard and Pending are `Ok`, Error/Fatal `Err`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, HostError> {
        let m = self.mark();
        // SAFETY: valid component.
        let raw = unsafe { (self.fmu.functions.fmi2DoStep)(self.c, t, h, 1) };
        match Status::from_raw(raw) {
            s @ (Status::Ok | Status::Warning | Status::Discard | Status::Pending) => Ok(s),
            status => Err(HostError::Call {
                function: "fmi2DoStep",
                status,
                messages: self.since(m),
            }),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> Result<f64, HostError> {
        let mut t = f64::NAN;
        let m = self.mark();
        // SAFETY: valid component and out pointer.
        let r = unsafe {
            (self.fmu.functions.fmi2GetRealStatus)(self.c, ffi::FMI2_LAST_SUCCESSFUL_TIME, &mut t)
        };
        self.check("fmi2GetRealStatus", m, r)?;
        Ok(t)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> Result<bool, HostError> {
        let mut b: c_int = 0;
        let m = self.mark();
        // SAFETY: valid component and out pointer.
        let r = unsafe {
            (self.fmu.functions.fmi2GetBooleanStatus)(self.c, ffi::FMI2_TERMINATED, &mut b)
        };
        self.check("fmi2GetBooleanStatus", m, r)?;
        Ok(b != 0)
    }

    /// fmi2GetStatus(fmi2DoStepStatus).
    pub fn do_step_status(&self) -> Result<Status, HostError> {
        let mut s: c_int = -1;
        let m = self.mark();
        // SAFETY: valid component and out pointer.
        let r =
            unsafe { (self.fmu.functions.fmi2GetStatus)(self.c, ffi::FMI2_DO_STEP_STATUS, &mut s) };
        self.check("fmi2GetStatus", m, r)?;
        Ok(Status::from_raw(s))
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, HostError> {
        let mut s: ffi::FMUstate = ptr::null_mut();
        let m = self.mark();
        // SAFETY: valid component; *s is NULL, so the FMU allocates.
        let r = unsafe { (self.fmu.functions.fmi2GetFMUstate)(self.c, &mut s) };
        self.check("fmi2GetFMUstate", m, r)?;
        self.register(s);
        Ok(FmuState(s))
    }

    fn register(&self, s: ffi::FMUstate) {
        if let Ok(mut live) = self.fmu.live_states.lock() {
            live.push((self.id, s as usize));
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), HostError> {
        let m = self.mark();
        // SAFETY: valid component; the state came from this FMU.
        let r = unsafe { (self.fmu.functions.fmi2SetFMUstate)(self.c, state.0) };
        self.check("fmi2SetFMUstate", m, r)
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<(), HostError> {
        let mut p = state.0;
        let m = self.mark();
        // SAFETY: valid component; the state came from this FMU.
        let r = unsafe { (self.fmu.functions.fmi2FreeFMUstate)(self.c, &mut p) };
        if let Ok(mut live) = self.fmu.live_states.lock() {
            live.retain(|(_, s)| *s != state.0 as usize);
        }
        self.check("fmi2FreeFMUstate", m, r)?;
        if !p.is_null() {
            return Err(HostError::Usage(
                "fmi2FreeFMUstate did not set the state to NULL".into(),
            ));
        }
        Ok(())
    }

    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    pub fn serialize_fmu_state(&self, state: &FmuState) -> Result<Vec<u8>, HostError> {
        let mut size = 0usize;
        let m = self.mark();
        // SAFETY: valid component, state and out pointer.
        let r =
            unsafe { (self.fmu.functions.fmi2SerializedFMUstateSize)(self.c, state.0, &mut size) };
        self.check("fmi2SerializedFMUstateSize", m, r)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: a buffer of `size` bytes.
        let r = unsafe {
            (self.fmu.functions.fmi2SerializeFMUstate)(
                self.c,
                state.0,
                bytes.as_mut_ptr() as *mut ffi::Byte,
                size,
            )
        };
        self.check("fmi2SerializeFMUstate", m, r)?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate: a new state (set it with [`Instance::set_fmu_state`]).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, HostError> {
        let mut s: ffi::FMUstate = ptr::null_mut();
        let m = self.mark();
        // SAFETY: a buffer of bytes.len() bytes and an out pointer.
        let r = unsafe {
            (self.fmu.functions.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const ffi::Byte,
                bytes.len(),
                &mut s,
            )
        };
        self.check("fmi2DeSerializeFMUstate", m, r)?;
        self.register(s);
        Ok(FmuState(s))
    }

    /// Messages logged since the previous call of this function.
    pub fn new_messages(&self) -> Vec<LogMessage> {
        let start = self.seen.get();
        let v = self.since(start);
        self.seen.set(start + v.len());
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g-1">
  <CoSimulation modelIdentifier="Lib" canGetAndSetFMUstate="true"/>
  <LogCategories><Category name="logA"/><Category name="logB"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2.5" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input"><Real start="0.5"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Boolean start="false"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn parses_what_the_master_needs() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!(md.guid, "g-1");
        assert_eq!(md.model_identifier, "Lib");
        assert!(md.can_get_and_set_fmu_state && !md.can_serialize_fmu_state);
        assert_eq!(md.log_categories, ["logA", "logB"]);
        assert_eq!(md.default_experiment.stop_time, Some(2.5));
        assert_eq!(md.variables.len(), 3);
        let u = md.variable("u").unwrap();
        assert_eq!((u.value_reference, u.var_type.as_str()), (1, "Real"));
        assert_eq!(u.start.as_deref(), Some("0.5"));
        let b = md.variable("b").unwrap();
        assert_eq!(
            (b.var_type.as_str(), b.causality.as_str()),
            ("Boolean", "parameter")
        );
    }

    #[test]
    fn refuses_broken_descriptions() {
        assert!(ModelDescription::parse("<x/>").is_err());
        assert!(ModelDescription::parse(&XML.replace(" guid=\"g-1\"", "")).is_err());
        assert!(ModelDescription::parse(
            &XML.replace("valueReference=\"1\"", "valueReference=\"-1\"")
        )
        .is_err());
        assert!(ModelDescription::parse(&XML.replace("<CoSimulation", "<ModelExchange")).is_err());
    }

    #[test]
    fn unescapes_printf_escapes() {
        assert_eq!(unescape("50%% ##r1##"), "50% #r1#");
        assert_eq!(Status::from_raw(2), Status::Discard);
        assert_eq!(Status::from_raw(9), Status::Invalid(9));
    }

    #[test]
    fn a_temp_dir_is_removed_on_drop() {
        let t = TempDir::new().unwrap();
        let p = t.0.clone();
        std::fs::write(p.join("f"), b"x").unwrap();
        drop(t);
        assert!(!p.exists());
    }
}

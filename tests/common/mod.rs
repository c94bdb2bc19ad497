//! Shared helpers of the C-ABI integration tests: a recording logger and a thin, safe wrapper
//! around one FMU instance that calls ONLY the exported `fmi2*` C functions (never the safe
//! Rust API), returning raw status codes so tests can assert them.
#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;

use quadrotor_fmu::fmi2 as f;
#[allow(unused_imports)]
pub use quadrotor_fmu::fmi2::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2FMUstate, fmi2String};
#[allow(unused_imports)]
pub use quadrotor_fmu::generated::quadrotor_plant::{vr, GUID, VARIABLES};

// fmi2Status codes, written out from fmi2FunctionTypes.h (not taken from the crate).
pub const OK: i32 = 0;
pub const WARNING: i32 = 1;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;
pub const FATAL: i32 = 4;
pub const PENDING: i32 = 5;

// fmi2StatusKind codes.
pub const DO_STEP_STATUS: i32 = 0;
pub const PENDING_STATUS: i32 = 1;
pub const LAST_SUCCESSFUL_TIME: i32 = 2;
pub const TERMINATED_KIND: i32 = 3;

/// The 12 outputs (the plant state), in state-vector order.
pub const OUTPUTS: [u32; 12] = [
    vr::x,
    vr::y,
    vr::z,
    vr::phi,
    vr::theta,
    vr::psi,
    vr::x_dot,
    vr::y_dot,
    vr::z_dot,
    vr::phi_dot,
    vr::theta_dot,
    vr::psi_dot,
];
pub const INPUTS: [u32; 4] = [vr::U1, vr::U2, vr::U3, vr::U4];

/// fmi2Warning is a success with a log line under logStatusWarning (SmcBpController's one-time
/// warnings, docs/equations.md §8.9): `status` with fmi2Warning read as fmi2OK, and `logs`
/// without the warning lines, for harnesses whose oracle knows fmi2OK and fmi2Error only.
pub fn warnings_as_ok(status: i32, logs: Vec<LogEntry>) -> (i32, Vec<LogEntry>) {
    let logs: Vec<LogEntry> = logs.into_iter().filter(|l| l.category != "logStatusWarning").collect();
    (if status == WARNING { OK } else { status }, logs)
}

/// One logger call as the FMU made it.
#[derive(Clone, Debug, PartialEq)]
pub struct LogEntry {
    pub instance: String,
    pub status: i32,
    pub category: String,
    pub message: String,
}

/// Per-instance log storage, reached by the logger through `componentEnvironment`.
#[derive(Default, Debug)]
pub struct LogSink {
    entries: Mutex<Vec<LogEntry>>,
}

impl LogSink {
    pub fn entries(&self) -> Vec<LogEntry> {
        self.entries.lock().unwrap().clone()
    }
    pub fn clear(&self) {
        self.entries.lock().unwrap().clear();
    }
    pub fn take(&self) -> Vec<LogEntry> {
        std::mem::take(&mut *self.entries.lock().unwrap())
    }
}

unsafe fn cstr_or(p: *const c_char, null: &str) -> String {
    if p.is_null() {
        null.to_string()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The recording logger. The FMU always calls it with format "%s" and exactly one `const char*`
/// variadic argument, which this fixed-argument function receives as `msg`.
unsafe extern "C" fn test_logger(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    fmt: *const c_char,
    msg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: every componentEnvironment handed to the FMU by these tests is a `*const LogSink`
    // pointing into a Box that outlives the instance (see `Fmu`).
    let sink = unsafe { &*(env as *const LogSink) };
    // SAFETY: the strings are NUL-terminated and valid during the call (FMI contract).
    let (instance, category, fmt) =
        unsafe { (cstr_or(name, "<NULL>"), cstr_or(category, "<NULL>"), cstr_or(fmt, "<NULL>")) };
    let message = if fmt == "%s" {
        // SAFETY: with format "%s" the single variadic argument is a `const char*`.
        unsafe { cstr_or(msg, "<NULL>") }
    } else {
        // Do not read `msg`: its type is unknown for another format.
        format!("<unexpected logger format {fmt:?}>")
    };
    sink.entries.lock().unwrap().push(LogEntry { instance, status, category, message });
}

type FixedLogger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);

/// The recording logger as the FMI callback type.
pub fn logger() -> fmi2CallbackLogger {
    // SAFETY: on x86_64 System V (the only target these tests build the FMU for) a call through
    // a variadic function pointer whose variadic arguments are one pointer passes every argument
    // in the same integer registers as a call to this fixed-argument function with a sixth
    // pointer parameter (the extra %al vector-count register is ignored by the callee), so the
    // two function types are ABI-compatible for the calls the FMU makes ("%s", const char*).
    unsafe { std::mem::transmute::<FixedLogger, fmi2CallbackLogger>(test_logger as FixedLogger) }
}

/// Callback struct with the recording logger bound to `sink`.
pub fn callbacks_for(sink: &LogSink) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger()),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: sink as *const LogSink as *mut c_void,
    }
}

/// A raw `fmi2Instantiate` call; returns the component (maybe NULL) — the caller frees it.
pub fn instantiate_raw(
    name: Option<&str>,
    fmu_type: i32,
    guid: Option<&str>,
    resource_location: Option<&str>,
    callbacks: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    let name = name.map(|s| CString::new(s).unwrap());
    let guid = guid.map(|s| CString::new(s).unwrap());
    let res = resource_location.map(|s| CString::new(s).unwrap());
    let p = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |c| c.as_ptr());
    // SAFETY: every pointer is NULL or a valid NUL-terminated string / callbacks struct that
    // lives for the duration of the call; the FMU copies what it keeps.
    unsafe { f::fmi2Instantiate(p(&name), fmu_type, p(&guid), p(&res), callbacks, 0, logging_on as c_int) }
}

/// One FMU instance driven through the C API.
pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<LogSink>,
    callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: an instance is only ever used from the thread that owns the `Fmu` (one at a time).
unsafe impl Send for Fmu {}

impl Fmu {
    /// Instantiate the plant as Co-Simulation, resourceLocation NULL, debug logging off.
    pub fn new() -> Fmu {
        Fmu::with_logging(false)
    }

    pub fn with_logging(logging_on: bool) -> Fmu {
        let log = Box::new(LogSink::default());
        let callbacks = Box::new(callbacks_for(&log));
        let c = instantiate_raw(Some("plant"), f::fmi2CoSimulation, Some(GUID), None, &*callbacks, logging_on);
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", log.entries());
        Fmu { c, log, callbacks }
    }

    /// Instantiated → SetupExperiment(start 0, no stop) → Enter → Exit: state StepComplete.
    pub fn initialized() -> Fmu {
        let fmu = Fmu::new();
        fmu.init(0.0, None);
        fmu
    }

    /// SetupExperiment + Enter + Exit, asserting every status.
    pub fn init(&self, start: f64, stop: Option<f64>) {
        assert_eq!(self.setup(None, start, stop), OK, "{:?}", self.logs());
        assert_eq!(self.enter_init(), OK, "{:?}", self.logs());
        assert_eq!(self.exit_init(), OK, "{:?}", self.logs());
    }

    /// Free the instance now (fmi2FreeInstance); Drop then does nothing.
    pub fn free(mut self) {
        // SAFETY: `c` is a live component of this library, freed exactly once.
        unsafe { f::fmi2FreeInstance(self.c) };
        self.c = ptr::null_mut();
    }

    pub fn logs(&self) -> Vec<LogEntry> {
        self.log.entries()
    }
    pub fn clear_logs(&self) {
        self.log.clear()
    }
    pub fn take_logs(&self) -> Vec<LogEntry> {
        self.log.take()
    }
    /// Messages of the Error entries logged so far.
    pub fn errors(&self) -> Vec<String> {
        self.logs().into_iter().filter(|e| e.status == ERROR).map(|e| e.message).collect()
    }

    // --- common functions -------------------------------------------------------------------

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> i32 {
        let cs: Vec<CString> = categories.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ps` holds `ps.len()` valid C strings.
        unsafe { f::fmi2SetDebugLogging(self.c, on as c_int, ps.len(), ps.as_ptr()) }
    }
    pub fn setup(&self, tol: Option<f64>, start: f64, stop: Option<f64>) -> i32 {
        f::fmi2SetupExperiment(
            self.c,
            tol.is_some() as c_int,
            tol.unwrap_or(0.0),
            start,
            stop.is_some() as c_int,
            stop.unwrap_or(0.0),
        )
    }
    pub fn enter_init(&self) -> i32 {
        f::fmi2EnterInitializationMode(self.c)
    }
    pub fn exit_init(&self) -> i32 {
        f::fmi2ExitInitializationMode(self.c)
    }
    pub fn terminate(&self) -> i32 {
        f::fmi2Terminate(self.c)
    }
    pub fn reset(&self) -> i32 {
        f::fmi2Reset(self.c)
    }

    // --- get / set --------------------------------------------------------------------------

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both slices hold `vrs.len()` elements.
        unsafe { f::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![f64::from_bits(0x7ff8_dead_beef_0000); vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        let s = unsafe { f::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// One Real, asserting fmi2OK.
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, OK, "fmi2GetReal({vr}): {:?}", self.logs());
        v[0]
    }
    /// All 12 outputs, asserting fmi2OK.
    pub fn outputs(&self) -> [f64; 12] {
        let (s, v) = self.get_real(&OUTPUTS);
        assert_eq!(s, OK, "fmi2GetReal(outputs): {:?}", self.logs());
        v.try_into().unwrap()
    }
    pub fn set_inputs(&self, u: [f64; 4]) {
        assert_eq!(self.set_real(&INPUTS, &u), OK, "fmi2SetReal(inputs): {:?}", self.logs());
    }
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> i32 {
        // SAFETY: both slices hold `vrs.len()` elements.
        unsafe { f::fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_integer(&self, vrs: &[u32]) -> (i32, Vec<i32>) {
        let mut out = vec![-12345; vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        let s = unsafe { f::fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn set_boolean(&self, vrs: &[u32], values: &[i32]) -> i32 {
        // SAFETY: both slices hold `vrs.len()` elements.
        unsafe { f::fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn get_boolean(&self, vrs: &[u32]) -> (i32, Vec<i32>) {
        let mut out = vec![-7; vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        let s = unsafe { f::fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> i32 {
        let cs: Vec<CString> = values.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        assert_eq!(vrs.len(), ps.len());
        // SAFETY: both slices hold `vrs.len()` elements.
        unsafe { f::fmi2SetString(self.c, vrs.as_ptr(), vrs.len(), ps.as_ptr()) }
    }
    pub fn get_string(&self, vrs: &[u32]) -> i32 {
        let mut out: Vec<fmi2String> = vec![ptr::null(); vrs.len()];
        // SAFETY: both slices hold `vrs.len()` elements.
        unsafe { f::fmi2GetString(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }

    // --- stepping and status ----------------------------------------------------------------

    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        f::fmi2DoStep(self.c, t, h, 1)
    }
    /// A step that must succeed: fmi2OK, or fmi2Warning with its log line (the step was
    /// done; e.g. SmcBpController's one-time warning that its measured inputs were never set,
    /// docs/equations.md §8.9).
    pub fn step_ok(&self, t: f64, h: f64) {
        let s = self.do_step(t, h);
        assert!(
            s == OK || s == WARNING && self.logs().iter().any(|l| l.status == WARNING),
            "fmi2DoStep({t}, {h}) = {s}: {:?}",
            self.logs()
        );
    }
    /// Set one Real, asserting fmi2OK (the logs on failure).
    pub fn set_real_ok(&self, vr: u32, v: f64) {
        assert_eq!(self.set_real(&[vr], &[v]), OK, "{:?}", self.logs());
    }
    /// Set one Integer, asserting fmi2OK.
    pub fn set_integer_ok(&self, vr: u32, v: i32) {
        assert_eq!(self.set_integer(&[vr], &[v]), OK, "{:?}", self.logs());
    }
    /// The Reals `vrs`, asserting fmi2OK.
    pub fn reals_ok(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, v) = self.get_real(vrs);
        assert_eq!(s, OK, "{:?}", self.logs());
        v
    }
    /// Run `n` communication steps of `h` from the current time, recording `vrs` at each
    /// point (the first row is the current one).
    pub fn record(&self, vrs: &[u32], n: usize, h: f64) -> Vec<Vec<f64>> {
        let mut rows = vec![self.reals_ok(vrs)];
        for _ in 0..n {
            self.step_ok(self.time(), h);
            rows.push(self.reals_ok(vrs));
        }
        rows
    }
    pub fn real_status(&self, kind: i32) -> (i32, f64) {
        let mut v = f64::NAN;
        // SAFETY: `v` is writable.
        let s = unsafe { f::fmi2GetRealStatus(self.c, kind, &mut v) };
        (s, v)
    }
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime), asserting fmi2OK.
    pub fn time(&self) -> f64 {
        let (s, t) = self.real_status(LAST_SUCCESSFUL_TIME);
        assert_eq!(s, OK, "fmi2GetRealStatus: {:?}", self.logs());
        t
    }

    // --- FMU state --------------------------------------------------------------------------

    pub fn get_state(&self, slot: &mut fmi2FMUstate) -> i32 {
        // SAFETY: `slot` is a valid slot holding NULL or a state of this library.
        unsafe { f::fmi2GetFMUstate(self.c, slot) }
    }
    pub fn set_state(&self, s: fmi2FMUstate) -> i32 {
        // SAFETY: `s` is NULL or a live state of this library.
        unsafe { f::fmi2SetFMUstate(self.c, s) }
    }
    pub fn free_state(&self, slot: &mut fmi2FMUstate) -> i32 {
        // SAFETY: `slot` holds NULL or a live state of this library.
        unsafe { f::fmi2FreeFMUstate(self.c, slot) }
    }
    pub fn state_size(&self, s: fmi2FMUstate) -> (i32, usize) {
        let mut n = usize::MAX;
        // SAFETY: `s` is a live state; `n` is writable.
        let st = unsafe { f::fmi2SerializedFMUstateSize(self.c, s, &mut n) };
        (st, n)
    }
    /// Serialize state `s` into a buffer of exactly `buf.len()` bytes.
    pub fn serialize_into(&self, s: fmi2FMUstate, buf: &mut [u8]) -> i32 {
        // SAFETY: `buf` has `buf.len()` writable bytes.
        unsafe { f::fmi2SerializeFMUstate(self.c, s, buf.as_mut_ptr() as *mut c_char, buf.len()) }
    }
    /// Serialize state `s` (size query + serialize), asserting fmi2OK.
    pub fn serialize_state(&self, s: fmi2FMUstate) -> Vec<u8> {
        let (st, n) = self.state_size(s);
        assert_eq!(st, OK, "fmi2SerializedFMUstateSize: {:?}", self.logs());
        let mut buf = vec![0u8; n];
        assert_eq!(self.serialize_into(s, &mut buf), OK, "fmi2SerializeFMUstate: {:?}", self.logs());
        buf
    }
    pub fn deserialize(&self, bytes: &[u8], slot: &mut fmi2FMUstate) -> i32 {
        // SAFETY: `bytes` has `bytes.len()` readable bytes; `slot` holds NULL or a live state.
        unsafe { f::fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const c_char, bytes.len(), slot) }
    }
    /// The instance's complete state as bytes: fmi2GetFMUstate + fmi2SerializedFMUstateSize +
    /// fmi2SerializeFMUstate (+ fmi2FreeFMUstate). Must log nothing (debug logging off).
    pub fn snapshot(&self) -> Vec<u8> {
        let n_logs = self.logs().len();
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(self.get_state(&mut s), OK, "fmi2GetFMUstate: {:?}", self.logs());
        assert!(!s.is_null());
        let bytes = self.serialize_state(s);
        assert_eq!(self.free_state(&mut s), OK);
        assert!(s.is_null(), "fmi2FreeFMUstate must null the pointer");
        assert_eq!(self.logs().len(), n_logs, "taking a snapshot logged: {:?}", self.logs());
        bytes
    }
    /// Restore the instance from serialized bytes (fmi2DeSerializeFMUstate + fmi2SetFMUstate).
    pub fn restore(&self, bytes: &[u8]) {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(self.deserialize(bytes, &mut s), OK, "fmi2DeSerializeFMUstate: {:?}", self.logs());
        assert_eq!(self.set_state(s), OK, "fmi2SetFMUstate: {:?}", self.logs());
        assert_eq!(self.free_state(&mut s), OK);
    }

    /// Assert a call was rejected: status fmi2Error, exactly one new log entry (status Error,
    /// category logStatusError) containing every `needle`, and the instance state `before`
    /// byte-identical afterwards. Clears the log.
    #[track_caller]
    pub fn assert_rejected(&self, what: &str, status: i32, needles: &[&str], before: &[u8]) {
        let logs = self.take_logs();
        assert_eq!(status, ERROR, "{what}: expected fmi2Error, got {status}; log {logs:?}");
        assert_eq!(logs.len(), 1, "{what}: expected exactly one log entry, got {logs:?}");
        let e = &logs[0];
        assert_eq!(e.status, ERROR, "{what}: log status {e:?}");
        assert_eq!(e.category, "logStatusError", "{what}: log category {e:?}");
        assert_eq!(e.instance, "plant", "{what}: instance name in log {e:?}");
        for n in needles {
            assert!(e.message.contains(n), "{what}: log message {:?} does not contain {n:?}", e.message);
        }
        let after = self.snapshot();
        assert!(after == before, "{what}: the rejected call changed the instance state");
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: `c` is a live component of this library, freed exactly once.
            unsafe { f::fmi2FreeInstance(self.c) };
            self.c = ptr::null_mut();
        }
        let _ = &self.callbacks;
    }
}

/// Current time of an instance in StepComplete and one further valid step of `h`.
pub fn step_still_works(fmu: &Fmu, h: f64) {
    let t = fmu.time();
    fmu.step_ok(t, h);
    let t1 = fmu.time();
    assert!((t1 - (t + h)).abs() <= 1e-12 * t1.abs().max(1.0), "time {t1} after a step of {h} from {t}");
}

/// Deterministic xorshift64* generator (no dependencies).
pub struct Rng(pub u64);
impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub fn byte(&mut self) -> u8 {
        (self.next_u64() >> 56) as u8
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    /// A value of random sign and a magnitude from 1e-6 to 10^top, log-uniform over the
    /// scales, or exactly 0 (one draw in eight).
    pub fn up_to(&mut self, top: f64) -> f64 {
        if self.next_u64().is_multiple_of(8) {
            return 0.0;
        }
        let sign = if self.next_u64().is_multiple_of(2) { 1.0 } else { -1.0 };
        sign * 10f64.powf(-6.0 + self.uniform(0.0, 1.0) * (top + 6.0))
    }
}

// ---------------------------------------------------------------------------------------------
// Any model of the library (added for the robustness suites tests/robust_*.rs)
// ---------------------------------------------------------------------------------------------

/// Generic helpers of the robustness suites: every model of the registry, reachable states,
/// argument variants, a three-FMU closed loop over the C API.
pub mod robust;

impl Fmu {
    /// Instantiate any model this library serves, by GUID, as Co-Simulation under instance name
    /// `name` (resourceLocation NULL).
    pub fn of(guid: &str, name: &str, logging_on: bool) -> Fmu {
        let log = Box::new(LogSink::default());
        let callbacks = Box::new(callbacks_for(&log));
        let c = instantiate_raw(Some(name), f::fmi2CoSimulation, Some(guid), None, &*callbacks, logging_on);
        assert!(!c.is_null(), "fmi2Instantiate({name}, {guid}) failed: {:?}", log.entries());
        Fmu { c, log, callbacks }
    }
}

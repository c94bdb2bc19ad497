//! The generic FMI 2.0 Co-Simulation instance: state machine, variable access, time keeping,
//! FMU state. Plain safe Rust; [`crate::ffi`] is the thin C shim in front of it.
#![forbid(unsafe_code)]

use crate::model::{all_finite, Access, Causality, HostSet, Model, VarInfo, VarStore, VarType};

/// fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

/// The FMI 2.0 Co-Simulation states (FMI 2.0 §4.2.4). `StepInProgress` is never entered: every
/// `fmi2DoStep` completes synchronously.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum FmiState {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 3,
    StepInProgress = 4,
    StepFailed = 5,
    StepCanceled = 6,
    Terminated = 7,
    Error = 8,
    Fatal = 9,
}

impl FmiState {
    pub const ALL: [FmiState; 9] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepInProgress,
        FmiState::StepFailed,
        FmiState::StepCanceled,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];
    const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    fn from_u8(v: u8) -> Option<FmiState> {
        FmiState::ALL.iter().copied().find(|s| *s as u8 == v)
    }
}

/// Every function of the FMI 2.0 common + Co-Simulation API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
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
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    pub const ALL: [Call; 34] = [
        Call::GetTypesPlatform,
        Call::GetVersion,
        Call::SetDebugLogging,
        Call::Instantiate,
        Call::FreeInstance,
        Call::SetupExperiment,
        Call::EnterInitializationMode,
        Call::ExitInitializationMode,
        Call::Terminate,
        Call::Reset,
        Call::GetReal,
        Call::GetInteger,
        Call::GetBoolean,
        Call::GetString,
        Call::SetReal,
        Call::SetInteger,
        Call::SetBoolean,
        Call::SetString,
        Call::GetFMUstate,
        Call::SetFMUstate,
        Call::FreeFMUstate,
        Call::SerializedFMUstateSize,
        Call::SerializeFMUstate,
        Call::DeSerializeFMUstate,
        Call::GetDirectionalDerivative,
        Call::SetRealInputDerivatives,
        Call::GetRealOutputDerivatives,
        Call::DoStep,
        Call::CancelStep,
        Call::GetStatus,
        Call::GetRealStatus,
        Call::GetIntegerStatus,
        Call::GetBooleanStatus,
        Call::GetStringStatus,
    ];

    /// The C name, e.g. `fmi2DoStep`.
    pub fn name(self) -> &'static str {
        match self {
            Call::GetTypesPlatform => "fmi2GetTypesPlatform",
            Call::GetVersion => "fmi2GetVersion",
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::Instantiate => "fmi2Instantiate",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }
}

/// The FMI 2.0 Co-Simulation calling-sequence table (FMI 2.0 §4.2.4): in which states each
/// instance function may be called. Two deliberate choices: `fmi2FreeInstance` is accepted in
/// every state, Fatal included, so a host can always release the memory; `fmi2GetTypesPlatform`,
/// `fmi2GetVersion` and `fmi2Instantiate` take no instance and are not in the table.
#[inline]
pub fn allowed(call: Call, state: FmiState) -> bool {
    allowed_states(call) & state.bit() != 0
}

/// The states in which `call` is allowed, one bit each ([`allowed`]); computed at compile time
/// for every call that an instance checks.
#[inline(always)]
const fn allowed_states(call: Call) -> u16 {
    use FmiState::*;
    const fn b(s: &[FmiState]) -> u16 {
        let (mut m, mut i) = (0, 0);
        while i < s.len() {
            m |= s[i].bit();
            i += 1;
        }
        m
    }
    const EVERY: u16 = b(&FmiState::ALL);
    match call {
        Call::GetTypesPlatform | Call::GetVersion | Call::Instantiate | Call::FreeInstance => EVERY,
        Call::SetDebugLogging => b(&[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ]),
        Call::SetupExperiment | Call::EnterInitializationMode => b(&[Instantiated]),
        Call::ExitInitializationMode => b(&[InitializationMode]),
        Call::Terminate => b(&[StepComplete, StepFailed]),
        Call::Reset
        | Call::GetFMUstate
        | Call::SetFMUstate
        | Call::FreeFMUstate
        | Call::SerializedFMUstateSize
        | Call::SerializeFMUstate
        | Call::DeSerializeFMUstate => {
            b(&[Instantiated, InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error])
        }
        Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString | Call::GetDirectionalDerivative => {
            b(&[InitializationMode, StepComplete, StepFailed, StepCanceled, Terminated, Error])
        }
        Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString | Call::SetRealInputDerivatives => {
            b(&[Instantiated, InitializationMode, StepComplete])
        }
        Call::GetRealOutputDerivatives => b(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]),
        Call::DoStep => b(&[StepComplete]),
        Call::CancelStep => b(&[StepInProgress]),
        Call::GetStatus
        | Call::GetRealStatus
        | Call::GetIntegerStatus
        | Call::GetBooleanStatus
        | Call::GetStringStatus => b(&[StepComplete, StepInProgress, StepFailed, Terminated]),
    }
}

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_i32(v: i32) -> Option<StatusKind> {
        match v {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// Receives log messages: (status, category, message).
pub type Logger = Box<dyn Fn(Status, &str, &str) + Send>;

/// The face of an instance that the C shim calls, as `dyn Component`. Every method but
/// [`Component::check_call`] assumes the call was already checked against [`allowed`] by it.
pub trait Component: Send {
    fn state(&self) -> FmiState;
    fn guid(&self) -> &'static str;
    /// Log a message (errors are always logged; other statuses only with debug logging on).
    fn log(&self, status: Status, msg: &str);
    /// Refuse (and log) a call that the state machine does not allow in the current state.
    #[inline(always)]
    fn check_call(&self, call: Call) -> Result<(), Status> {
        if allowed(call, self.state()) {
            Ok(())
        } else {
            self.log(Status::Error, &format!("{}: not allowed in state {:?}", call.name(), self.state()));
            Err(Status::Error)
        }
    }
    /// Refuse (and log) a NULL pointer argument.
    #[cold]
    fn null_argument(&self, call: Call, what: &str) -> Status {
        self.log(Status::Error, &format!("{}: argument {what} is NULL", call.name()));
        Status::Error
    }
    /// Mark the instance Fatal (after a panic was caught).
    fn set_fatal(&mut self);
    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status;
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_s: f64, stop_s: Option<f64>) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    fn terminate(&mut self) -> Status;
    fn reset(&mut self) -> Status;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status;
    /// String variables: none are declared, so any value reference is unknown.
    fn check_string_vrs(&self, call: Call, vrs: &[u32]) -> Status {
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => {
                self.log(
                    Status::Error,
                    &format!("{}: unknown value reference {vr} (this FMU declares no String variables)", call.name()),
                );
                Status::Error
            }
        }
    }
    fn do_step(&mut self, t_s: f64, h_s: f64) -> Status;
    /// The instance's state in the versioned byte format ([`FORMAT_VERSION`]).
    fn serialize(&self) -> Vec<u8>;
    /// Check bytes without applying them.
    fn check_serialized(&self, bytes: &[u8]) -> Result<(), String>;
    /// Restore from bytes; on error nothing changes.
    fn deserialize(&mut self, bytes: &[u8]) -> Status;
    fn real_status(&self, kind: StatusKind) -> Result<f64, String>;
    fn boolean_status(&self, kind: StatusKind) -> Result<bool, String>;
    /// Current communication time.
    fn time(&self) -> f64;
}

/// Time as `anchor + n·h`: no drift from repeated addition; re-anchored when `h` changes.
/// The current time and the time one more step of the same `h` gives are kept with it
/// (computed once per step, read by every call).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    pub start_s: f64,
    anchor_s: f64,
    /// Steps since the anchor, at most [`Clock::MAX_STEPS`] (so it converts to f64 as a
    /// signed integer, one instruction, with the same value as an unsigned conversion).
    n: u64,
    h_s: f64,
    /// `anchor_s + n·h_s`.
    now_s: f64,
    /// `anchor_s + (n + 1)·h_s`: the time after a step of `h_s` (unused, and `now_s`, from
    /// MAX_STEPS - 1 on, where the next step re-anchors).
    next_s: f64,
    /// The bits of the step size whose next step goes to `next_s` without re-anchoring:
    /// `h_s`'s, or 0 (+0.0, never a valid step) from MAX_STEPS - 1 on. One comparison decides.
    same_step_bits: u64,
}

impl Clock {
    /// The largest step count since an anchor: re-anchored before it would pass this.
    pub const MAX_STEPS: u64 = i64::MAX as u64;

    pub fn new(start_s: f64) -> Clock {
        Clock::with(start_s, start_s, 0, 0.0)
    }
    /// The clock with these parts, if the step count is in range.
    pub fn from_parts(start_s: f64, anchor_s: f64, n: u64, h_s: f64) -> Option<Clock> {
        (n <= Clock::MAX_STEPS).then(|| Clock::with(start_s, anchor_s, n, h_s))
    }
    #[inline(always)]
    fn with(start_s: f64, anchor_s: f64, n: u64, h_s: f64) -> Clock {
        let now_s = Clock::at(anchor_s, n, h_s);
        let next_s = if n < Clock::MAX_STEPS { Clock::at(anchor_s, n + 1, h_s) } else { now_s };
        Clock { start_s, anchor_s, n, h_s, now_s, next_s, same_step_bits: Clock::same_step_bits(n, h_s) }
    }
    /// The value of the `same_step_bits` field at step count `n`.
    #[inline(always)]
    fn same_step_bits(n: u64, h_s: f64) -> u64 {
        if n < Clock::MAX_STEPS - 1 {
            h_s.to_bits()
        } else {
            0
        }
    }
    #[inline(always)]
    fn at(anchor_s: f64, n: u64, h_s: f64) -> f64 {
        // n <= MAX_STEPS: the signed conversion is exact where the unsigned one is.
        anchor_s + (n as i64) as f64 * h_s
    }
    #[inline(always)]
    pub fn now(&self) -> f64 {
        self.now_s
    }
    /// Re-anchor on a new step size, and before the step count would pass MAX_STEPS (a
    /// restored FMU state may carry any count up to it): time must never jump back.
    #[inline(always)]
    fn reanchors(&self, h_s: f64) -> bool {
        h_s.to_bits() != self.same_step_bits
    }
    /// The time [`Clock::advance`] by `h_s` would give (`self` is unchanged).
    #[inline]
    pub fn time_after(&self, h_s: f64) -> f64 {
        if self.reanchors(h_s) {
            Clock::at(self.now_s, 1, h_s)
        } else {
            self.next_s
        }
    }
    #[inline]
    pub fn advance(&mut self, h_s: f64) {
        *self = if self.reanchors(h_s) {
            Clock::with(self.start_s, self.now_s, 1, h_s)
        } else {
            let n = self.n + 1;
            Clock {
                n,
                now_s: self.next_s,
                next_s: Clock::at(self.anchor_s, n + 1, h_s),
                same_step_bits: Clock::same_step_bits(n, h_s),
                ..*self
            }
        };
    }
    /// Tolerance on a host's communication point: hosts accumulate `t += h`.
    #[inline]
    pub fn tolerance(&self) -> f64 {
        Clock::tolerance_at(self.now())
    }
    /// [`Clock::tolerance`] at time `now_s` (already computed).
    #[inline]
    pub fn tolerance_at(now_s: f64) -> f64 {
        1e-9 * now_s.abs().max(1.0)
    }
}

/// Serialized FMU-state byte format version. Version 2 added, after the variables, the
/// [`HostSet`] bits (ceil(count/8) bytes: which variables the host set).
pub const FORMAT_VERSION: u16 = 2;
const MAGIC: &[u8; 4] = b"QFMU";
const END: &[u8; 4] = b"END1";

/// A generic instance of model `M`.
pub struct Instance<M: Model> {
    logger: Logger,
    logging_on: bool,
    /// Bit i set: `LOG_CATEGORIES[i]` is enabled for debug logging.
    categories_on: u64,
    state: FmiState,
    vars: M::Vars,
    model: Option<M>,
    /// Parameters set since the model was last configured.
    params_dirty: bool,
    /// Inputs, time or internal state changed since the calculated outputs were computed.
    outputs_dirty: bool,
    /// The [`Model::ON_DEMAND`] outputs were computed after the other calculated outputs were
    /// last computed.
    on_demand_current: bool,
    clock: Clock,
    stop_s: Option<f64>,
    /// Scratch for the model's internal values in the finiteness check of a step (allocated
    /// once, at instantiation, as `saved`: stepping allocates nothing).
    internal: Vec<f64>,
    /// The model's internal values ([`Model::save`]) before the next step, once `saved_current`:
    /// the model's half of the step's backup. A failed step rebuilds the model from the
    /// parameters and these, as fmi2SetFMUstate rebuilds it. Each successful step's finiteness
    /// check saves the values it leaves, so they become the next step's backup at no cost.
    saved: Vec<f64>,
    saved_current: bool,
    /// The model declares calculated variables (`initial = calculated`), which
    /// [`Model::compute_outputs`] writes.
    has_calculated: bool,
    /// The [`Model::warning`] conditions reported since instantiation or reset (one bit each).
    warned: u64,
    /// A warning was logged during the current call: it returns `fmi2Warning`.
    warning_pending: bool,
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, logging_on: bool) -> Self {
        Instance {
            logger,
            logging_on,
            categories_on: u64::MAX,
            state: FmiState::Instantiated,
            vars: M::Vars::default(),
            model: None,
            params_dirty: true,
            outputs_dirty: true,
            on_demand_current: false,
            clock: Clock::new(0.0),
            stop_s: None,
            internal: Vec::with_capacity(M::N_INTERNAL),
            saved: Vec::with_capacity(M::N_INTERNAL),
            saved_current: false,
            has_calculated: M::Vars::access().iter().any(|a| a.flags & Access::CALCULATED != 0),
            warned: 0,
            warning_pending: false,
        }
    }

    /// The variable values (for tests and in-process hosts).
    pub fn vars(&self) -> &M::Vars {
        &self.vars
    }

    #[cold]
    fn err(&self, msg: String) -> Status {
        self.log(Status::Error, &msg);
        Status::Error
    }

    fn category_on(&self, category: &str) -> bool {
        match M::Vars::LOG_CATEGORIES.iter().position(|c| *c == category) {
            Some(i) => self.categories_on & (1u64 << i.min(63)) != 0,
            None => false,
        }
    }

    fn debug(&self, msg: impl FnOnce() -> String) {
        if self.logging_on && self.category_on("logAll") {
            (self.logger)(Status::Ok, "logAll", &msg());
        }
    }

    // The per-value checks below run for every value of every get/set call (the hot path of a
    // co-simulation): the fast path is inlined, the refusals are out of line.
    #[inline]
    fn lookup(&self, call: Call, vr: u32, ty: VarType) -> Result<&'static VarInfo, Status> {
        match M::Vars::info(vr) {
            Some(info) if info.ty == ty => Ok(info),
            found => Err(self.lookup_failed(call, vr, ty, found)),
        }
    }

    #[cold]
    #[inline(never)]
    fn lookup_failed(&self, call: Call, vr: u32, ty: VarType, found: Option<&VarInfo>) -> Status {
        match found {
            None => self.err(format!("{}: unknown value reference {vr}", call.name())),
            Some(info) => self.err(format!(
                "{}: variable {} (value reference {vr}) is of type {:?}, not {:?}",
                call.name(),
                info.name,
                info.ty,
                ty
            )),
        }
    }

    #[inline]
    fn check_settable(&self, call: Call, info: &VarInfo) -> Result<(), Status> {
        let ok = match self.state {
            FmiState::Instantiated => info.settable_instantiated(),
            FmiState::InitializationMode => info.settable_initialization(),
            FmiState::StepComplete => info.settable_step(),
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(self.not_settable(call, info))
        }
    }

    #[cold]
    #[inline(never)]
    fn real_rejected(&self, info: &VarInfo, v: f64) -> Status {
        if !v.is_finite() {
            self.err(format!("fmi2SetReal: variable {} = {v} rejected: the value must be finite", info.name))
        } else {
            self.err(format!("fmi2SetReal: variable {} = {v} rejected: {}", info.name, info.range_rule()))
        }
    }

    #[cold]
    #[inline(never)]
    fn not_settable(&self, call: Call, info: &VarInfo) -> Status {
        self.err(format!(
            "{}: variable {} (causality {:?}, variability {:?}) cannot be set in state {:?}",
            call.name(),
            info.name,
            info.causality,
            info.variability,
            self.state
        ))
    }

    fn mark_set(&mut self, info: &VarInfo) {
        self.vars.set_by_host_mut().insert(info.vr);
        match info.causality {
            Causality::Parameter => {
                self.params_dirty = true;
                self.outputs_dirty = true;
            }
            _ => self.outputs_dirty = true,
        }
    }

    /// True when one of `vrs` (known, checked) is a parameter.
    fn sets_parameter(&self, vrs: &[u32]) -> bool {
        vrs.iter().any(|&vr| M::Vars::info(vr).is_some_and(|i| matches!(i.causality, Causality::Parameter)))
    }

    /// A set that includes a tunable parameter during stepping (state StepComplete), its
    /// values already checked one by one (type, settable, finite, declared range): `apply`
    /// writes them, then the model is re-configured at once with [`Model::reconfigure`], which
    /// checks the rules between parameters and keeps the internal state (a tuner's adapted
    /// gains). The new values act from the current communication point on. Refused, the
    /// values are taken back and the instance is as before the call, byte for byte (its FMU
    /// state); the message names the variables and values that break the rule (those set, if
    /// the model names none).
    ///
    /// Set several related parameters (e.g. `c_min` and `c_max`) in one call: each call is
    /// checked as a whole.
    #[cold]
    #[inline(never)]
    fn set_while_stepping(&mut self, call: Call, vrs: &[u32], apply: impl FnOnce(&mut M::Vars)) -> Status {
        let before = self.vars.clone();
        apply(&mut self.vars);
        for &vr in vrs {
            self.vars.set_by_host_mut().insert(vr);
        }
        // A model configured for the current parameters carries its state over. Without one
        // (an FMU state restored with parameters pending, as older versions wrote them), the
        // state is gone already: configure afresh, which checks the same rules.
        let result = match self.model.as_ref().filter(|_| !self.params_dirty) {
            Some(m) => m.reconfigure(&self.vars),
            None => M::configure(&self.vars),
        };
        match result {
            Ok(m) => {
                self.model = Some(m);
                self.saved_current = false;
                self.params_dirty = false;
                self.outputs_dirty = true;
                let t = self.clock.now();
                self.debug(|| format!("{}: parameters changed while stepping, acting from t = {t} s", call.name()));
                Status::Ok
            }
            Err(mut e) => {
                if e.vrs.is_empty() {
                    e.vrs = vrs.to_vec();
                }
                let msg = e.describe(&self.vars);
                self.vars = before;
                self.err(format!("{}: {msg}", call.name()))
            }
        }
    }

    /// The [`Access`] flag a variable needs to be settable in the current state (all bits in
    /// a state where nothing is settable: no variable has them all).
    #[inline]
    fn settable_flag(&self) -> u16 {
        match self.state {
            FmiState::Instantiated => Access::SET_INSTANTIATED,
            FmiState::InitializationMode => Access::SET_INITIALIZATION,
            FmiState::StepComplete => Access::SET_STEP,
            // No variable has every flag: refused below with the state named.
            _ => u16::MAX,
        }
    }

    /// The refusal of a `set_real` call that the checks did not accept: the first value refused,
    /// naming the reason (an unknown reference, another type, not settable in this state, not
    /// finite, out of its declared range).
    #[cold]
    #[inline(never)]
    fn set_real_refused(&self, vrs: &[u32], values: &[f64]) -> Status {
        for (&vr, &v) in vrs.iter().zip(values) {
            let info = match self.lookup(Call::SetReal, vr, VarType::Real) {
                Ok(info) => info,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(Call::SetReal, info) {
                return s;
            }
            if !(v.is_finite() && info.in_range(v)) {
                return self.real_rejected(info, v);
            }
        }
        // Not reached: the checks of `set_real` and these agree.
        self.err("fmi2SetReal: refused".into())
    }

    /// Check the value references of a get call (known, of type `ty`), and bring the
    /// calculated outputs up to date if one of them is one. Returns the OR of their access
    /// flags.
    #[inline]
    fn check_gets(&mut self, call: Call, vrs: &[u32], flag: u16, ty: VarType) -> Result<u16, Status> {
        let table = M::Vars::access();
        let (mut all_flags, mut any_flags) = (u16::MAX, 0);
        let mut known = true;
        for &vr in vrs {
            match table.get(vr as usize) {
                Some(a) => {
                    all_flags &= a.flags;
                    any_flags |= a.flags;
                }
                None => known = false,
            }
        }
        if !known || all_flags & flag == 0 {
            // Name the first reference that is unknown or of another type.
            for &vr in vrs {
                self.lookup(call, vr, ty)?;
            }
        }
        if any_flags & Access::CALCULATED != 0 {
            self.refresh_outputs(call, false)?;
        }
        Ok(any_flags)
    }

    /// Make sure the calculated outputs are up to date, and with `on_demand` the
    /// [`Model::ON_DEMAND`] ones too. On failure nothing changed.
    fn refresh_outputs(&mut self, call: Call, on_demand: bool) -> Result<(), Status> {
        if !self.outputs_dirty && (!on_demand || self.on_demand_current) {
            return Ok(());
        }
        let (backup, dirty_before) = (self.vars.computed(), self.outputs_dirty);
        let result = if self.outputs_dirty { self.compute_outputs() } else { Ok(()) };
        // Asked after compute_outputs, which makes them stale.
        match result.and_then(|()| if on_demand && !self.on_demand_current { self.compute_on_demand() } else { Ok(()) })
        {
            Ok(()) => Ok(()),
            Err(msg) => {
                self.vars.restore_computed(&backup);
                self.outputs_dirty = dirty_before;
                self.on_demand_current = false;
                self.warning_pending = false;
                Err(self.err(format!("{}: {msg}", call.name())))
            }
        }
    }

    /// [`Model::compute_on_demand`], the other calculated outputs being current; kept only if
    /// every computed value is finite (the caller holds the backup).
    #[cold]
    #[inline(never)]
    fn compute_on_demand(&mut self) -> Result<(), String> {
        let t_s = self.clock.now();
        match self.model.as_ref().filter(|_| !self.params_dirty) {
            Some(model) => model.compute_on_demand(&mut self.vars, t_s)?,
            None => match M::configure(&self.vars) {
                Ok(m) => m.compute_on_demand(&mut self.vars, t_s)?,
                Err(e) => return Err(e.describe(&self.vars)),
            },
        }
        Self::first_non_finite(&self.vars, None, &mut self.internal).map_or(Ok(()), Err)?;
        self.on_demand_current = true;
        Ok(())
    }

    /// [`Model::compute_outputs`] at the current time, kept only if every computed value is
    /// finite (a host never reads a NaN or an infinity with fmi2OK, and a saved FMU state never
    /// holds one); the caller holds the backup. With parameters changed since the model was
    /// configured, a model configured afresh computes them (only `configure` keeps one).
    fn compute_outputs(&mut self) -> Result<(), String> {
        let t = self.clock.now();
        let result = match self.model.as_ref().filter(|_| !self.params_dirty) {
            Some(model) => model.compute_outputs(&mut self.vars, t),
            None => match M::configure(&self.vars) {
                Ok(m) => m.compute_outputs(&mut self.vars, t),
                Err(e) => Err(e.describe(&self.vars)),
            },
        };
        result.and_then(|()| Self::first_non_finite(&self.vars, None, &mut self.internal).map_or(Ok(()), Err))?;
        self.outputs_dirty = false;
        self.on_demand_current = false;
        self.check_warning();
        Ok(())
    }

    /// Log the configured model's [`Model::warning`], if one not reported yet holds: once per
    /// condition and instance, whatever the debug logging (as errors), and the call returns
    /// `fmi2Warning`.
    #[inline]
    fn check_warning(&mut self) {
        let Some(model) = self.model.as_ref().filter(|_| !self.params_dirty) else {
            return;
        };
        if let Some((bit, msg)) = model.warning(&self.vars, self.warned) {
            self.warned |= 1u64 << (bit % 64);
            self.warning_pending = true;
            (self.logger)(Status::Warning, "logStatusWarning", &msg);
        }
    }

    /// `fmi2OK`, or `fmi2Warning` when the call logged a warning.
    #[inline]
    fn ok_or_warning(&mut self) -> Status {
        if std::mem::take(&mut self.warning_pending) {
            Status::Warning
        } else {
            Status::Ok
        }
    }

    /// One step of the configured model from `t_s`: the calculated outputs at `t_s` first (the
    /// model steps on them), then [`Model::do_step`], then the finiteness check of every
    /// computed value and internal value. The caller holds the backup.
    fn step_model(&mut self, t_s: f64, h_s: f64) -> Result<(), String> {
        if self.has_calculated && self.outputs_dirty {
            self.compute_outputs()?;
        }
        let model = self.model.as_mut().expect("configured at initialization");
        model.do_step(&mut self.vars, t_s, h_s)?;
        Self::first_non_finite(&self.vars, Some(model), &mut self.internal).map_or(Ok(()), Err)
    }

    /// A message naming the first computed Real variable (or internal value of `model`) that
    /// is not finite, if any. The other variables are finite already (fmi2SetReal and the
    /// FMU-state restore refuse anything else, and models do not write them). `internal` is
    /// scratch space for the model's values (reused: no allocation once it has
    /// `M::N_INTERNAL` capacity).
    #[inline]
    fn first_non_finite(vars: &M::Vars, model: Option<&M>, internal: &mut Vec<f64>) -> Option<String> {
        // The common case in one straight-line test; the search names the culprit.
        if !vars.computed_reals_finite() {
            for info in M::Vars::variables() {
                if info.ty == VarType::Real {
                    let v = vars.get_real(info.vr).unwrap_or(0.0);
                    if !v.is_finite() {
                        return Some(format!("variable {} would be {v} (not finite)", info.name));
                    }
                }
            }
        }
        if let Some(m) = model {
            if M::N_INTERNAL > 0 {
                internal.clear();
                m.save(internal);
                if !crate::model::all_finite(internal) {
                    if let Some((i, v)) = internal.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        return Some(format!("internal value #{i} of the model would be {v} (not finite)"));
                    }
                }
            }
        }
        None
    }

    /// The refusal of a `fmi2DoStep` whose arguments the fast test in `do_step` did not
    /// accept: the first failed check, named and logged.
    #[cold]
    #[inline(never)]
    fn step_refused(&self, t_s: f64, h_s: f64) -> Status {
        if !(h_s.is_finite() && h_s > 0.0) {
            return self.err(format!("fmi2DoStep: communicationStepSize = {h_s} rejected: it must be finite and > 0"));
        }
        let now = self.clock.now();
        let tolerance = Clock::tolerance_at(now);
        if !t_s.is_finite() || (t_s - now).abs() > tolerance {
            return self.err(format!(
                "fmi2DoStep: currentCommunicationPoint = {t_s} does not match the FMU's time {now} (tolerance {tolerance:e})"
            ));
        }
        if let Some(stop) = self.stop_s {
            // Written negated so that a NaN is refused too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if !(now + h_s <= stop + tolerance.max(1e-9 * h_s)) {
                return self.err(format!(
                    "fmi2DoStep: a step to {} passes the stopTime {stop} set by fmi2SetupExperiment",
                    now + h_s
                ));
            }
        }
        // The time after the step must be finite: a clock at +inf could never step again and
        // its FMU state could not be restored.
        let then = self.clock.time_after(h_s);
        if !then.is_finite() {
            return self
                .err(format!("fmi2DoStep: a step of {h_s} s from t = {now} s would end at t = {then} s (not finite)"));
        }
        // The fast test and these checks accept the same arguments; kept an error regardless.
        self.err(format!("fmi2DoStep: step from t = {now} s with h = {h_s} s refused"))
    }

    fn configure(&mut self, call: Call) -> Result<(), Status> {
        match M::configure(&self.vars) {
            Ok(m) => {
                self.model = Some(m);
                self.saved_current = false;
                self.params_dirty = false;
                self.outputs_dirty = true;
                Ok(())
            }
            Err(e) => Err(self.err(format!("{}: {}", call.name(), e.describe(&self.vars)))),
        }
    }

    fn write_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(64 + 9 * M::Vars::variables().len() + 8 * M::N_INTERNAL);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        let g = M::Vars::GUID.as_bytes();
        out.extend_from_slice(&(g.len() as u16).to_le_bytes());
        out.extend_from_slice(g);
        out.push(self.state as u8);
        // With parameters set since the model was configured, the model is stale: every use
        // re-configures it first (refresh_outputs, exit_initialization_mode, do_step). It is
        // not saved: its parameters are gone, and re-building it from the new ones (which may
        // fail a cross-parameter check) would make the state impossible to restore.
        let model = self.model.as_ref().filter(|_| !self.params_dirty);
        let flags = (self.outputs_dirty as u8)
            | (self.params_dirty as u8) << 1
            | (model.is_some() as u8) << 2
            | (self.stop_s.is_some() as u8) << 3;
        out.push(flags);
        for v in [self.clock.start_s, self.clock.anchor_s] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.clock.n.to_le_bytes());
        out.extend_from_slice(&self.clock.h_s.to_le_bytes());
        out.extend_from_slice(&self.stop_s.unwrap_or(0.0).to_le_bytes());
        let vars = M::Vars::variables();
        out.extend_from_slice(&(vars.len() as u32).to_le_bytes());
        for info in vars {
            match info.ty {
                VarType::Real => out.extend_from_slice(&self.vars.get_real(info.vr).unwrap_or(0.0).to_le_bytes()),
                VarType::Integer => out.extend_from_slice(&self.vars.get_integer(info.vr).unwrap_or(0).to_le_bytes()),
                VarType::Boolean => out.push(self.vars.get_boolean(info.vr).unwrap_or(false) as u8),
            }
        }
        self.vars.set_by_host().to_bytes(vars.len(), &mut out);
        let mut internal = Vec::with_capacity(M::N_INTERNAL);
        if let Some(m) = model {
            m.save(&mut internal);
        }
        out.extend_from_slice(&(internal.len() as u32).to_le_bytes());
        for v in internal {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(END);
        out
    }

    /// Parse bytes into a complete new instance state; nothing is applied here.
    fn read_bytes(&self, bytes: &[u8]) -> Result<Restored<M>, String> {
        let mut r = Reader { b: bytes, pos: 0 };
        if r.take(4)? != MAGIC {
            return Err("not a quadrotor-fmu FMU state (bad magic)".into());
        }
        let version = r.u16()?;
        if version != FORMAT_VERSION {
            return Err(format!("FMU state format version {version} is not supported (expected {FORMAT_VERSION})"));
        }
        let glen = r.u16()? as usize;
        let guid = r.take(glen)?;
        if guid != M::Vars::GUID.as_bytes() {
            return Err(format!(
                "FMU state belongs to another model (GUID {}), this is {} {}",
                String::from_utf8_lossy(guid),
                M::Vars::MODEL_NAME,
                M::Vars::GUID
            ));
        }
        let st = r.u8()?;
        let state = FmiState::from_u8(st).ok_or_else(|| format!("invalid FMI state code {st}"))?;
        if matches!(state, FmiState::StepInProgress | FmiState::Fatal) {
            return Err(format!("FMU state records state {state:?}, which cannot be restored"));
        }
        let flags = r.u8()?;
        if flags & !0x0f != 0 {
            return Err(format!("invalid flags byte {flags:#x}"));
        }
        let start_s = r.f64()?;
        let anchor_s = r.f64()?;
        let n = r.u64()?;
        let h_s = r.f64()?;
        let stop = r.f64()?;
        for (name, v) in [("start time", start_s), ("time anchor", anchor_s), ("step size", h_s), ("stop time", stop)] {
            if !v.is_finite() {
                return Err(format!("{name} {v} is not finite"));
            }
        }
        if h_s < 0.0 {
            return Err(format!("step size {h_s} is negative"));
        }
        let clock = Clock::from_parts(start_s, anchor_s, n, h_s)
            .ok_or_else(|| format!("step count {n} is out of range (at most {})", Clock::MAX_STEPS))?;
        if !clock.now().is_finite() {
            return Err("time is not finite".into());
        }
        let infos = M::Vars::variables();
        let count = r.u32()? as usize;
        if count != infos.len() {
            return Err(format!("FMU state holds {count} variables, the model declares {}", infos.len()));
        }
        let mut vars = M::Vars::default();
        for info in infos {
            match info.ty {
                VarType::Real => {
                    let v = r.f64()?;
                    if !v.is_finite() {
                        return Err(format!("variable {} = {v} is not finite", info.name));
                    }
                    // The range fmi2SetReal checks (a computed variable stays in its range too:
                    // the model's step fails first).
                    if !info.in_range(v) {
                        return Err(format!(
                            "variable {} = {v} is outside its declared range: {}",
                            info.name,
                            info.range_rule()
                        ));
                    }
                    vars.set_real(info.vr, v);
                }
                VarType::Integer => {
                    let v = r.i32()?;
                    if !info.in_range(v as f64) {
                        return Err(format!(
                            "variable {} = {v} is outside its declared range: {}",
                            info.name,
                            info.range_rule()
                        ));
                    }
                    if !info.enum_items.is_empty() && !info.enum_items.iter().any(|(_, iv)| *iv == v) {
                        return Err(format!("variable {} = {v} is not an item of its enumeration", info.name));
                    }
                    vars.set_integer(info.vr, v);
                }
                VarType::Boolean => {
                    let v = r.u8()?;
                    if v > 1 {
                        return Err(format!("variable {} has invalid boolean byte {v}", info.name));
                    }
                    vars.set_boolean(info.vr, v == 1);
                }
            }
        }
        *vars.set_by_host_mut() = HostSet::from_bytes(infos.len(), r.take(infos.len().div_ceil(8))?)?;
        let n_internal = r.u32()? as usize;
        let configured = flags & 4 != 0;
        let params_dirty = flags & 2 != 0;
        // The model these parameters build: it says how many values it saves (the count may
        // depend on them), and it takes them below.
        let fresh = match configured && !params_dirty {
            true => Some(M::configure(&vars).map_err(|e| e.describe(&vars))?),
            false => None,
        };
        let expected = match &fresh {
            Some(m) => {
                let mut probe = Vec::with_capacity(M::N_INTERNAL);
                m.save(&mut probe);
                probe.len()
            }
            // A stale model, dropped below: any count up to the bound.
            None if configured => n_internal.min(M::N_INTERNAL),
            None => 0,
        };
        if n_internal != expected {
            return Err(format!("FMU state holds {n_internal} internal values, expected {expected}"));
        }
        let mut internal = Vec::with_capacity(n_internal);
        for _ in 0..n_internal {
            let v = r.f64()?;
            if !v.is_finite() {
                return Err(format!("internal value {v} is not finite"));
            }
            internal.push(v);
        }
        if r.take(4)? != END {
            return Err("bad end marker".into());
        }
        if r.pos != bytes.len() {
            return Err(format!("{} trailing bytes", bytes.len() - r.pos));
        }
        // A model saved while its parameters were dirty (older writers did that) is stale:
        // checked above for shape, then dropped, as `write_bytes` would have.
        let model = match fresh {
            Some(mut m) => {
                m.load(&internal)?;
                Some(m)
            }
            None => None,
        };
        if model.is_none() && !params_dirty && !matches!(state, FmiState::Instantiated) {
            return Err(format!("FMU state in state {state:?} has no configured model"));
        }
        Ok(Restored {
            state,
            vars,
            model,
            outputs_dirty: true,
            params_dirty,
            clock,
            stop_s: if flags & 8 != 0 { Some(stop) } else { None },
        })
    }
}

struct Restored<M: Model> {
    state: FmiState,
    vars: M::Vars,
    model: Option<M>,
    outputs_dirty: bool,
    params_dirty: bool,
    clock: Clock,
    stop_s: Option<f64>,
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.b.len()).ok_or_else(|| {
            format!("FMU state is truncated ({} bytes, needed {} at offset {})", self.b.len(), n, self.pos)
        })?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn arr<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.arr()?))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.arr()?))
    }
    fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.arr()?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.arr()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.arr()?))
    }
}

/// 0, 1, 2, ...: the value references of a run, which a list is compared with in one go.
static CONSECUTIVE: [u32; 4096] = {
    let mut a = [0; 4096];
    let mut i = 0;
    while i < a.len() {
        a[i] = i as u32;
        i += 1;
    }
    a
};

/// The leading run of `vrs`: the access of `vrs[0]` and how many references from the first
/// one on are in its run ([`Access::run`]: the next value references, the next slots, the
/// same flags). `None` when `vrs` is empty or its first reference unknown.
#[inline(always)]
fn leading_run(table: &'static [Access], vrs: &[u32]) -> Option<(&'static Access, usize)> {
    let first = *vrs.first()?;
    let a = table.get(first as usize)?;
    let run = vrs.get(..(a.run as usize).min(vrs.len()))?;
    // Hosts pass whole runs: compared at once, counted only if not.
    let (from, to) = (first as usize, first as usize + run.len());
    let len = if CONSECUTIVE.get(from..to) == Some(run) {
        run.len()
    } else {
        run.iter().zip(first..).take_while(|&(&vr, want)| vr == want).count()
    };
    Some((a, len))
}

/// True when each of `values` lies in the declared range of its variable, the value references
/// `first, first + 1, ...`.
#[inline]
fn in_ranges(table: &[Access], first: u32, values: &[f64]) -> bool {
    values.iter().enumerate().all(|(j, &v)| table.get(first as usize + j).is_some_and(|a| v >= a.min && v <= a.max))
}

impl<M: Model> Component for Instance<M> {
    fn state(&self) -> FmiState {
        self.state
    }

    fn guid(&self) -> &'static str {
        M::Vars::GUID
    }

    fn log(&self, status: Status, msg: &str) {
        let category = match status {
            Status::Error | Status::Fatal => "logStatusError",
            Status::Warning | Status::Discard => "logStatusWarning",
            _ => "logAll",
        };
        // Errors are always reported; anything else only with debug logging on for its category.
        if status >= Status::Error || (self.logging_on && self.category_on(category)) {
            (self.logger)(status, category, msg);
        }
    }

    fn set_fatal(&mut self) {
        self.state = FmiState::Fatal;
    }

    fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        for c in categories {
            if !M::Vars::LOG_CATEGORIES.contains(c) {
                return self.err(format!(
                    "fmi2SetDebugLogging: unknown log category '{c}' (declared: {})",
                    M::Vars::LOG_CATEGORIES.join(", ")
                ));
            }
        }
        self.logging_on = on;
        // FMI 2.0 §2.1.5: no categories means all of them.
        self.categories_on = if categories.is_empty() {
            u64::MAX
        } else {
            categories.iter().fold(0u64, |m, c| {
                let i = M::Vars::LOG_CATEGORIES.iter().position(|k| k == c).unwrap_or(63);
                m | 1u64 << i.min(63)
            })
        };
        Status::Ok
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_s: f64, stop_s: Option<f64>) -> Status {
        if !start_s.is_finite() {
            return self.err(format!("fmi2SetupExperiment: startTime = {start_s} is not finite"));
        }
        if let Some(stop) = stop_s {
            if !stop.is_finite() || stop < start_s {
                return self.err(format!(
                    "fmi2SetupExperiment: stopTime = {stop} must be finite and >= startTime = {start_s}"
                ));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.err(format!("fmi2SetupExperiment: tolerance = {tol} must be finite and > 0"));
            }
        }
        self.clock = Clock::new(start_s);
        self.stop_s = stop_s;
        self.debug(|| format!("fmi2SetupExperiment: start {start_s} s, stop {stop_s:?}"));
        Status::Ok
    }

    fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.configure(Call::EnterInitializationMode) {
            return s;
        }
        self.state = FmiState::InitializationMode;
        Status::Ok
    }

    fn exit_initialization_mode(&mut self) -> Status {
        if self.params_dirty || self.model.is_none() {
            if let Err(s) = self.configure(Call::ExitInitializationMode) {
                return s;
            }
        }
        self.state = FmiState::StepComplete;
        Status::Ok
    }

    fn terminate(&mut self) -> Status {
        self.state = FmiState::Terminated;
        Status::Ok
    }

    fn reset(&mut self) -> Status {
        self.vars = M::Vars::default();
        self.model = None;
        self.saved_current = false;
        self.params_dirty = true;
        self.outputs_dirty = true;
        self.clock = Clock::new(0.0);
        self.stop_s = None;
        self.state = FmiState::Instantiated;
        self.warned = 0;
        Status::Ok
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        let n = vrs.len().min(out.len());
        let (vrs, out) = (&vrs[..n], &mut out[..n]);
        // Every reference a known Real, a run at a time ([`Access::run`]). The first run (often
        // the whole call) is kept for the copy.
        let table = M::Vars::access();
        let mut any_flags = 0;
        let mut on_demand = false;
        let mut first = (0, 0);
        let mut i = 0;
        while i < n {
            match leading_run(table, &vrs[i..]) {
                Some((a, len)) if a.flags & Access::REAL != 0 => {
                    if i == 0 {
                        first = (a.slot as usize, len);
                    }
                    any_flags |= a.flags;
                    if let Some(r) = &M::ON_DEMAND {
                        // The run vrs[i] .. vrs[i] + len - 1 meets the range.
                        on_demand |= vrs[i] <= *r.end() && vrs[i] + len as u32 > *r.start();
                    }
                    i += len;
                }
                // Name the first reference that is unknown or of another type.
                _ => {
                    return vrs
                        .iter()
                        .find_map(|&vr| self.lookup(Call::GetReal, vr, VarType::Real).err())
                        .unwrap_or(Status::Error)
                }
            }
        }
        if any_flags & Access::CALCULATED != 0 {
            if let Err(s) = self.refresh_outputs(Call::GetReal, on_demand) {
                return s;
            }
        }
        let reals = self.vars.reals();
        let (slot, len) = first;
        if let (Some(dst), Some(src)) = (out.get_mut(..len), reals.get(slot..slot + len)) {
            dst.copy_from_slice(src);
        }
        let mut i = len;
        while let Some((a, len)) = leading_run(table, &vrs[i..]) {
            let slot = a.slot as usize;
            if let (Some(dst), Some(src)) = (out.get_mut(i..i + len), reals.get(slot..slot + len)) {
                dst.copy_from_slice(src);
            }
            i += len;
        }
        self.ok_or_warning()
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        if let Err(s) = self.check_gets(Call::GetInteger, vrs, Access::INTEGER, VarType::Integer) {
            return s;
        }
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = self.vars.get_integer(*vr).unwrap_or(0);
        }
        self.ok_or_warning()
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        if let Err(s) = self.check_gets(Call::GetBoolean, vrs, Access::BOOLEAN, VarType::Boolean) {
            return s;
        }
        for (o, vr) in out.iter_mut().zip(vrs) {
            *o = self.vars.get_boolean(*vr).unwrap_or(false);
        }
        self.ok_or_warning()
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        // Check every value first: a refused call changes nothing. Each needs a known Real that
        // is settable in this state, a finite value and, if its range is declared, a value in it;
        // a run of references at a time ([`Access::run`]: their flags are the same). The first
        // run (often the whole call) is kept for the copy.
        let need = Access::REAL | self.settable_flag();
        let table = M::Vars::access();
        let n = vrs.len().min(values.len());
        let (vrs, values) = (&vrs[..n], &values[..n]);
        let mut any_flags = 0;
        let mut first = (0, 0);
        let mut i = 0;
        while i < n {
            let accepted = leading_run(table, &vrs[i..]).is_some_and(|(a, len)| {
                let run = &values[i..i + len];
                let ok = a.flags & need == need
                    && all_finite(run)
                    && (a.flags & Access::BOUNDED == 0 || in_ranges(table, vrs[i], run));
                if i == 0 {
                    first = (a.slot as usize, len);
                }
                any_flags |= a.flags;
                i += len;
                ok
            });
            if !accepted {
                return self.set_real_refused(vrs, values);
            }
        }
        if any_flags & Access::PARAMETER != 0 && self.state == FmiState::StepComplete {
            return self.set_while_stepping(Call::SetReal, vrs, |vars| {
                for (&vr, &v) in vrs.iter().zip(values) {
                    vars.set_real(vr, v);
                }
            });
        }
        let reals = self.vars.reals_mut();
        let (slot, len) = first;
        if let (Some(dst), Some(src)) = (reals.get_mut(slot..slot + len), values.get(..len)) {
            dst.copy_from_slice(src);
        }
        let mut i = len;
        while let Some((a, len)) = leading_run(table, &vrs[i..]) {
            let slot = a.slot as usize;
            if let (Some(dst), Some(src)) = (reals.get_mut(slot..slot + len), values.get(i..i + len)) {
                dst.copy_from_slice(src);
            }
            i += len;
        }
        if n > 0 {
            self.outputs_dirty = true;
            self.params_dirty |= any_flags & Access::PARAMETER != 0;
            let set = self.vars.set_by_host_mut();
            for &vr in vrs {
                set.insert(vr);
            }
        }
        Status::Ok
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        for (vr, v) in vrs.iter().zip(values) {
            let info = match self.lookup(Call::SetInteger, *vr, VarType::Integer) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(Call::SetInteger, info) {
                return s;
            }
            if !info.enum_items.is_empty() && !info.enum_items.iter().any(|(_, iv)| iv == v) {
                let items: Vec<String> = info.enum_items.iter().map(|(n, iv)| format!("{iv} = {n}")).collect();
                return self.err(format!(
                    "fmi2SetInteger: variable {} = {v} rejected: not an item of its enumeration ({})",
                    info.name,
                    items.join(", ")
                ));
            }
            if !info.in_range(*v as f64) {
                return self.err(format!(
                    "fmi2SetInteger: variable {} = {v} rejected: {}",
                    info.name,
                    info.range_rule()
                ));
            }
        }
        if self.state == FmiState::StepComplete && self.sets_parameter(vrs) {
            return self.set_while_stepping(Call::SetInteger, vrs, |vars| {
                for (vr, v) in vrs.iter().zip(values) {
                    vars.set_integer(*vr, *v);
                }
            });
        }
        for (vr, v) in vrs.iter().zip(values) {
            self.vars.set_integer(*vr, *v);
            self.mark_set(M::Vars::info(*vr).expect("checked"));
        }
        Status::Ok
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        for vr in vrs {
            let info = match self.lookup(Call::SetBoolean, *vr, VarType::Boolean) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if let Err(s) = self.check_settable(Call::SetBoolean, info) {
                return s;
            }
        }
        if self.state == FmiState::StepComplete && self.sets_parameter(vrs) {
            return self.set_while_stepping(Call::SetBoolean, vrs, |vars| {
                for (vr, v) in vrs.iter().zip(values) {
                    vars.set_boolean(*vr, *v);
                }
            });
        }
        for (vr, v) in vrs.iter().zip(values) {
            self.vars.set_boolean(*vr, *v);
            self.mark_set(M::Vars::info(*vr).expect("checked"));
        }
        Status::Ok
    }

    fn do_step(&mut self, t_s: f64, h_s: f64) -> Status {
        let now = self.clock.now();
        let tolerance = Clock::tolerance_at(now);
        // The accepted case in one test (each comparison is false for a NaN); anything else
        // goes through the checks one by one, which name the reason.
        let ok = h_s > 0.0
            && self.clock.time_after(h_s).is_finite()
            && (t_s - now).abs() <= tolerance
            && self.stop_s.is_none_or(|stop| now + h_s <= stop + tolerance.max(1e-9 * h_s));
        if !ok {
            return self.step_refused(t_s, h_s);
        }
        if self.params_dirty {
            if let Err(s) = self.configure(Call::DoStep) {
                return s;
            }
        }
        // The backup: the computed variables and the model's internal values (a few dozen f64).
        // The step is kept only if it succeeded and left every value finite; otherwise the
        // variables are restored and the model is rebuilt as it was, so a failed step keeps the
        // state before it exactly (readable, restorable).
        if M::N_INTERNAL > 0 && !self.saved_current {
            self.saved.clear();
            if let Some(m) = &self.model {
                m.save(&mut self.saved);
            }
            self.saved_current = true;
        }
        let (vars_before, dirty_before) = (self.vars.computed(), self.outputs_dirty);
        match self.step_model(now, h_s) {
            Ok(()) => {
                // The check saved the model's new internal values: the next step's backup.
                std::mem::swap(&mut self.internal, &mut self.saved);
                self.clock.advance(h_s);
                self.outputs_dirty = true;
                self.check_warning();
                self.ok_or_warning()
            }
            Err(msg) => {
                self.vars.restore_computed(&vars_before);
                self.outputs_dirty = dirty_before;
                self.warning_pending = false;
                let s = self.err(format!("fmi2DoStep: step from t = {now} s with h = {h_s} s failed: {msg}"));
                self.state = FmiState::Error;
                match M::configure(&self.vars)
                    .map_err(|e| e.describe(&self.vars))
                    .and_then(|mut m| m.load(&self.saved).map(|()| m))
                {
                    Ok(m) => self.model = Some(m),
                    // Cannot happen (the same parameters configured this model before, and
                    // `save` output is what `load` takes); if it did, nothing can be trusted.
                    Err(e) => {
                        self.log(
                            Status::Fatal,
                            &format!("fmi2DoStep: the state before the failed step cannot be rebuilt: {e}"),
                        );
                        self.state = FmiState::Fatal;
                        return Status::Fatal;
                    }
                }
                s
            }
        }
    }

    fn serialize(&self) -> Vec<u8> {
        self.write_bytes()
    }

    fn check_serialized(&self, bytes: &[u8]) -> Result<(), String> {
        self.read_bytes(bytes).map(|_| ())
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Status {
        match self.read_bytes(bytes) {
            Ok(r) => {
                self.state = r.state;
                self.vars = r.vars;
                self.model = r.model;
                self.saved_current = false;
                self.outputs_dirty = r.outputs_dirty;
                self.params_dirty = r.params_dirty;
                self.clock = r.clock;
                self.stop_s = r.stop_s;
                Status::Ok
            }
            Err(msg) => self.err(format!("fmi2SetFMUstate: {msg}")),
        }
    }

    fn real_status(&self, kind: StatusKind) -> Result<f64, String> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.clock.now()),
            k => Err(format!("fmi2GetRealStatus: status kind {k:?} is not a Real status")),
        }
    }

    fn boolean_status(&self, kind: StatusKind) -> Result<bool, String> {
        match kind {
            StatusKind::Terminated => Ok(false),
            k => Err(format!("fmi2GetBooleanStatus: status kind {k:?} is not a Boolean status")),
        }
    }

    fn time(&self) -> f64 {
        self.clock.now()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn clock_counts_steps_without_drift() {
        let mut c = Clock::new(0.0);
        for _ in 0..1_000_000 {
            c.advance(1e-3);
        }
        assert_eq!(c.now(), 1_000_000.0 * 1e-3);
        c.advance(0.5);
        assert_eq!(c.now(), 1000.5);
    }

    #[test]
    fn clock_reanchors_at_the_end_of_its_step_count() {
        assert!(Clock::from_parts(0.0, 0.0, Clock::MAX_STEPS + 1, 1.0).is_none());
        // 2^63 - 1 steps of 2^-60 s from t = 0: t = 8 - 2^-60, which is 8.0 in f64.
        let h = 2f64.powi(-60);
        let mut c = Clock::from_parts(0.0, 0.0, Clock::MAX_STEPS, h).unwrap();
        assert_eq!(c.now(), Clock::MAX_STEPS as f64 * h);
        let before = c.now();
        c.advance(h);
        assert_eq!(c.n, 1);
        assert_eq!(c.anchor_s, before);
        assert_eq!(c.now(), before + h);
        c.advance(h);
        assert_eq!(c.now(), before + 2.0 * h);
        // Two steps before the end: one more step counts on, the next one re-anchors.
        let mut c = Clock::from_parts(0.0, 0.0, Clock::MAX_STEPS - 2, 1.0).unwrap();
        c.advance(1.0);
        assert_eq!((c.n, c.anchor_s), (Clock::MAX_STEPS - 1, 0.0));
        let t = c.now();
        c.advance(1.0);
        assert_eq!((c.n, c.anchor_s), (1, t));
    }

    #[test]
    fn clock_time_after_is_the_time_advance_gives() {
        let mut c = Clock::new(0.25);
        for h in [1e-3, 1e-3, 1e-3, 0.1, 0.1, 1e-3, 7.0, 7.0] {
            let then = c.time_after(h);
            c.advance(h);
            assert_eq!(then.to_bits(), c.now().to_bits(), "h = {h}");
        }
        let mut c = Clock::from_parts(0.0, 1.0, Clock::MAX_STEPS, 1e-3).unwrap();
        let then = c.time_after(1e-3);
        c.advance(1e-3);
        assert_eq!(then.to_bits(), c.now().to_bits());
    }
}

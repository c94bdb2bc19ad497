//! Generic helpers of the robustness suites (tests/robust_*.rs).
//!
//! Everything here works from the registry (`quadrotor_fmu::fmus::REGISTRY`) and the generated
//! variable tables only, so a model added to the registry is covered without touching the
//! suites. All FMU calls go through the exported C functions (via [`super::Fmu`]).

use std::ptr;

use super::*;
use fmi2_slave::instance::FmiState;
use fmi2_slave::model::{Causality, Start, VarInfo, VarType};
use quadrotor_fmu::fmus::{FmuKind, REGISTRY};

/// The communication step used by the suites.
pub const H: f64 = 1e-3;

/// Every model the library serves (the default registry; test-only models are not in it).
pub fn kinds() -> &'static [FmuKind] {
    REGISTRY
}

/// A registry entry by model name (panics if absent).
pub fn kind(name: &str) -> &'static FmuKind {
    REGISTRY.iter().find(|k| k.model_name == name).unwrap_or_else(|| panic!("no model {name} in the registry"))
}

/// A fresh instance of `kind`, instance name = model name, debug logging off.
pub fn new_fmu(kind: &FmuKind) -> Fmu {
    Fmu::of(kind.guid, kind.model_name, false)
}

/// A declared variable by name (panics if absent).
pub fn var(kind: &FmuKind, name: &str) -> &'static VarInfo {
    kind.variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} declares no variable {name}", kind.model_name))
}

/// The value reference of variable `name`.
pub fn vr_of(kind: &FmuKind, name: &str) -> u32 {
    var(kind, name).vr
}

/// Value references of the variables of `kind` matching `pred`.
pub fn vrs_where(kind: &FmuKind, pred: impl Fn(&VarInfo) -> bool) -> Vec<u32> {
    kind.variables.iter().filter(|v| pred(v)).map(|v| v.vr).collect()
}

/// Every Real variable.
pub fn real_vrs(kind: &FmuKind) -> Vec<u32> {
    vrs_where(kind, |v| v.ty == VarType::Real)
}

/// Every Real output.
pub fn real_outputs(kind: &FmuKind) -> Vec<u32> {
    vrs_where(kind, |v| v.ty == VarType::Real && v.causality == Causality::Output)
}

/// The start value of a Real variable (0 when it has none, e.g. a calculated output).
pub fn start_real(info: &VarInfo) -> f64 {
    match info.start {
        Start::Real(v) => v,
        _ => 0.0,
    }
}

/// The start value of an Integer variable (0 when it has none).
pub fn start_int(info: &VarInfo) -> i32 {
    match info.start {
        Start::Integer(v) => v,
        _ => 0,
    }
}

/// FMI 2.0 §2.2.7, generic: may the variable be set in `state`? (Written from the standard's
/// rules on causality/variability/initial; compared with the FMU's own answer by the suites.)
pub fn settable(info: &VarInfo, state: FmiState) -> bool {
    match state {
        FmiState::Instantiated => info.settable_instantiated(),
        FmiState::InitializationMode => info.settable_initialization(),
        FmiState::StepComplete => info.settable_step(),
        _ => false,
    }
}

/// Is an `fmi2Get*` of this variable served by `compute_outputs` (can fail, e.g. the tilt)?
pub fn is_calculated(info: &VarInfo) -> bool {
    info.initial == fmi2_slave::model::Initial::Calculated
}

/// The name the FMU uses for a state in its messages.
pub fn state_name(s: FmiState) -> String {
    format!("{s:?}")
}

/// Offset of the FMI-state code byte in a serialized FMU state (after magic, version, GUID).
pub fn state_byte_offset(bytes: &[u8]) -> usize {
    8 + u16::from_le_bytes([bytes[6], bytes[7]]) as usize
}

/// An instance brought into some state, with its current communication time.
pub struct Reached {
    pub fmu: Fmu,
    pub t: f64,
}

/// SetupExperiment(start 0, no stop) + Enter + Exit, returning the first failure.
pub fn try_init(fmu: &Fmu) -> Result<(), String> {
    for (what, s) in [("setup", fmu.setup(None, 0.0, None)), ("enter", fmu.enter_init()), ("exit", fmu.exit_init())] {
        if s != OK {
            return Err(format!("{what}: status {s}, {:?}", fmu.logs()));
        }
    }
    Ok(())
}

/// How to make the first step of a model fail.
#[derive(Clone, Copy, Debug)]
pub enum ErrorRecipe {
    /// Set this Real input (after initialization) to this value.
    Input(u32, f64),
    /// Set this Real parameter (before initialization) to this value.
    Parameter(u32, f64),
}

impl ErrorRecipe {
    /// Initialize `fmu` with the recipe applied (OK statuses asserted); the next step from t = 0
    /// with h = [`H`] fails.
    pub fn apply(self, fmu: &Fmu) {
        match self {
            ErrorRecipe::Input(vr, v) => {
                try_init(fmu).unwrap();
                assert_eq!(fmu.set_real(&[vr], &[v]), OK, "{:?}", fmu.logs());
            }
            ErrorRecipe::Parameter(vr, v) => {
                assert_eq!(fmu.set_real(&[vr], &[v]), OK, "{:?}", fmu.logs());
                try_init(fmu).unwrap();
            }
        }
    }
}

/// A recipe that makes the first step fail (fmi2Error), found by trying extreme values on each
/// Real input in turn, then 1e300 on each Real parameter (never tiny values: a tiny max_step
/// would make the plant's step take forever); `None` if nothing does.
pub fn error_recipe(kind: &FmuKind) -> Option<ErrorRecipe> {
    static FOUND: std::sync::Mutex<Vec<(&'static str, Option<ErrorRecipe>)>> = std::sync::Mutex::new(Vec::new());
    if let Some((_, r)) = FOUND.lock().unwrap().iter().find(|(g, _)| *g == kind.guid) {
        return *r;
    }
    let r = search_error_recipe(kind);
    FOUND.lock().unwrap().push((kind.guid, r));
    r
}

fn search_error_recipe(kind: &FmuKind) -> Option<ErrorRecipe> {
    let inputs = vrs_where(kind, |v| v.ty == VarType::Real && v.causality == Causality::Input);
    let params = vrs_where(kind, |v| v.ty == VarType::Real && v.causality == Causality::Parameter);
    let mut candidates = Vec::new();
    for vr in inputs {
        for value in [1e300, -1e300, std::f64::consts::FRAC_PI_2, 1e12, -1e12] {
            candidates.push(ErrorRecipe::Input(vr, value));
        }
    }
    candidates.extend(params.into_iter().map(|vr| ErrorRecipe::Parameter(vr, 1e300)));
    for r in candidates {
        let fmu = new_fmu(kind);
        let ok = match r {
            ErrorRecipe::Input(vr, v) => try_init(&fmu).is_ok() && fmu.set_real(&[vr], &[v]) == OK,
            ErrorRecipe::Parameter(vr, v) => fmu.set_real(&[vr], &[v]) == OK && try_init(&fmu).is_ok(),
        };
        if ok && fmu.do_step(0.0, H) == ERROR {
            return Some(r);
        }
    }
    None
}

/// A fresh instance of `kind` brought into `state`, logs cleared; `Err(reason)` if this model
/// cannot reach it:
/// - StepComplete: initialized with defaults and one step of [`H`] taken (t = H).
/// - Terminated: the same, then fmi2Terminate.
/// - Error: a step driven to fail by an extreme input or parameter ([`error_recipe`]).
/// - StepFailed / StepCanceled: never entered by fmi2DoStep (it is synchronous and never
///   returns fmi2Discard), but a serialized FMU state may record them: reached by restoring the
///   StepComplete state with its state byte patched (if the FMU accepts that).
/// - StepInProgress, Fatal: not reachable (Fatal only after a caught panic: tests/robust_panic.rs).
pub fn reach(kind: &FmuKind, state: FmiState) -> Result<Reached, String> {
    let fmu = new_fmu(kind);
    let t = match state {
        FmiState::Instantiated => 0.0,
        FmiState::InitializationMode => {
            assert_eq!(fmu.setup(None, 0.0, None), OK, "{:?}", fmu.logs());
            assert_eq!(fmu.enter_init(), OK, "{}: enter with defaults: {:?}", kind.model_name, fmu.logs());
            0.0
        }
        FmiState::StepComplete | FmiState::Terminated => {
            try_init(&fmu).unwrap_or_else(|e| panic!("{}: init with defaults: {e}", kind.model_name));
            fmu.step_ok(0.0, H);
            if state == FmiState::Terminated {
                assert_eq!(fmu.terminate(), OK);
            }
            H
        }
        FmiState::Error => {
            let recipe =
                error_recipe(kind).ok_or_else(|| "no extreme input or parameter makes a step fail".to_string())?;
            recipe.apply(&fmu);
            assert_eq!(fmu.do_step(0.0, H), ERROR, "{recipe:?}");
            0.0
        }
        FmiState::StepFailed | FmiState::StepCanceled => {
            try_init(&fmu).unwrap();
            fmu.step_ok(0.0, H);
            let mut b = fmu.snapshot();
            let at = state_byte_offset(&b);
            b[at] = state as u8;
            let mut s: fmi2FMUstate = ptr::null_mut();
            if fmu.deserialize(&b, &mut s) != OK {
                return Err(format!("an FMU state recording {state:?} is refused: {:?}", fmu.logs()));
            }
            assert_eq!(fmu.set_state(s), OK, "{:?}", fmu.logs());
            assert_eq!(fmu.free_state(&mut s), OK);
            H
        }
        FmiState::StepInProgress | FmiState::Fatal => return Err(format!("{state:?} is not reachable")),
    };
    fmu.clear_logs();
    Ok(Reached { fmu, t })
}

/// The states the suites try to reach, in order.
pub const STATES: [FmiState; 9] = FmiState::ALL;

// ---------------------------------------------------------------------------------------------
// The three-FMU closed loop over the C API
// ---------------------------------------------------------------------------------------------

/// Parameters applied (by name, in state Instantiated) before a closed loop initializes.
#[derive(Clone, Debug, Default)]
pub struct LoopParams {
    pub plant: Vec<(&'static str, f64)>,
    pub controller_real: Vec<(&'static str, f64)>,
    pub controller_int: Vec<(&'static str, i32)>,
    pub trajectory: Vec<(&'static str, f64)>,
}

/// Why a closed loop stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopError {
    /// Sample index k (t = k·h) at which a call failed.
    pub k: usize,
    /// "QuadrotorPlant", ... and the C function.
    pub who: String,
    pub call: &'static str,
    pub status: i32,
    /// The error messages the failing instance logged.
    pub messages: Vec<String>,
}

/// A closed loop of the three FMUs driven through the C API in the sampling order of
/// docs/equations.md §6: at t_k the reference (trajectory outputs) and the measured state (plant
/// outputs) are read and set on the controller, its U1..U4 read and set on the plant, then every
/// FMU steps by h.
pub struct ClosedLoop {
    pub plant: Fmu,
    pub controller: Fmu,
    pub trajectory: Fmu,
    traj_out: Vec<u32>,
    ctrl_ref_in: Vec<u32>,
    plant_out: Vec<u32>,
    ctrl_state_in: Vec<u32>,
    ctrl_out: Vec<u32>,
    ctrl_u: Vec<u32>,
    plant_u: Vec<u32>,
    pub h: f64,
    pub k: usize,
    /// Every value read with fmi2OK (bit patterns), for bit-identity comparisons.
    pub trace: Vec<u64>,
    /// Largest |value| read so far (every one of them finite).
    pub max_abs: f64,
}

impl ClosedLoop {
    pub fn new(p: &LoopParams, h: f64) -> Result<ClosedLoop, String> {
        let (pk, ck, tk) = (kind("QuadrotorPlant"), kind("SmcBpController"), kind("ReferenceTrajectory"));
        let plant = new_fmu(pk);
        let controller = new_fmu(ck);
        let trajectory = new_fmu(tk);
        for (f, kd, list) in
            [(&plant, pk, &p.plant), (&controller, ck, &p.controller_real), (&trajectory, tk, &p.trajectory)]
        {
            for (n, v) in list {
                if f.set_real(&[vr_of(kd, n)], &[*v]) != OK {
                    return Err(format!("{} {n} = {v}: {:?}", kd.model_name, f.logs()));
                }
            }
        }
        for (n, v) in &p.controller_int {
            if controller.set_integer(&[vr_of(ck, n)], &[*v]) != OK {
                return Err(format!("controller {n} = {v}: {:?}", controller.logs()));
            }
        }
        for f in [&plant, &controller, &trajectory] {
            try_init(f)?;
        }
        let names = |kd: &FmuKind, pred: &dyn Fn(&VarInfo) -> bool| -> Vec<&'static str> {
            kd.variables.iter().filter(|v| pred(v)).map(|v| v.name).collect()
        };
        let traj_names = names(tk, &|v| v.causality == Causality::Output);
        // The plant's 12 state outputs, the controller's measured-state inputs (the plant's
        // other outputs, body rates, quaternion, measurements, ..., are not wired).
        let plant_names = &names(pk, &|v| v.causality == Causality::Output)[..12];
        let u_names = ["U1", "U2", "U3", "U4"];
        Ok(ClosedLoop {
            traj_out: traj_names.iter().map(|n| vr_of(tk, n)).collect(),
            ctrl_ref_in: traj_names.iter().map(|n| vr_of(ck, n)).collect(),
            plant_out: plant_names.iter().map(|n| vr_of(pk, n)).collect(),
            ctrl_state_in: plant_names.iter().map(|n| vr_of(ck, n)).collect(),
            ctrl_out: real_outputs(ck),
            ctrl_u: u_names.iter().map(|n| vr_of(ck, n)).collect(),
            plant_u: u_names.iter().map(|n| vr_of(pk, n)).collect(),
            plant,
            controller,
            trajectory,
            h,
            k: 0,
            trace: Vec::new(),
            max_abs: 0.0,
        })
    }

    fn fail(&self, who: &Fmu, name: &str, call: &'static str, status: i32) -> LoopError {
        LoopError { k: self.k, who: name.to_string(), call, status, messages: who.errors() }
    }

    /// fmi2GetReal that must return only finite values when it answers fmi2OK.
    fn read(&mut self, which: u8, vrs: &[u32]) -> Result<Vec<f64>, LoopError> {
        let (f, name) = match which {
            0 => (&self.plant, "QuadrotorPlant"),
            1 => (&self.controller, "SmcBpController"),
            _ => (&self.trajectory, "ReferenceTrajectory"),
        };
        let (s, v) = f.get_real(vrs);
        if s != OK {
            return Err(self.fail(f, name, "fmi2GetReal", s));
        }
        for (vr, x) in vrs.iter().zip(&v) {
            assert!(x.is_finite(), "{name}: fmi2GetReal returned fmi2OK with vr {vr} = {x} at sample {}", self.k);
        }
        for x in &v {
            self.trace.push(x.to_bits());
            self.max_abs = self.max_abs.max(x.abs());
        }
        Ok(v)
    }

    /// One sample and step t_k → t_{k+1}.
    pub fn step(&mut self) -> Result<(), LoopError> {
        let t = self.k as f64 * self.h;
        let r = self.read(2, &self.traj_out.clone())?;
        if self.controller.set_real(&self.ctrl_ref_in, &r) != OK {
            return Err(self.fail(&self.controller, "SmcBpController", "fmi2SetReal", ERROR));
        }
        let x = self.read(0, &self.plant_out.clone())?;
        if self.controller.set_real(&self.ctrl_state_in, &x) != OK {
            return Err(self.fail(&self.controller, "SmcBpController", "fmi2SetReal", ERROR));
        }
        let _diag = self.read(1, &self.ctrl_out.clone())?;
        let u = self.read(1, &self.ctrl_u.clone())?;
        if self.plant.set_real(&self.plant_u, &u) != OK {
            return Err(self.fail(&self.plant, "QuadrotorPlant", "fmi2SetReal", ERROR));
        }
        for (which, name) in [(1u8, "SmcBpController"), (0, "QuadrotorPlant"), (2, "ReferenceTrajectory")] {
            let f = match which {
                0 => &self.plant,
                1 => &self.controller,
                _ => &self.trajectory,
            };
            let s = f.do_step(t, self.h);
            if s != OK {
                return Err(self.fail(f, name, "fmi2DoStep", s));
            }
        }
        self.k += 1;
        Ok(())
    }

    /// Run `n` steps or until the first failure.
    pub fn run(&mut self, n: usize) -> Result<(), LoopError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }
}

/// FNV-1a over a trace of bit patterns.
pub fn fnv(trace: &[u64]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in trace {
        for b in w.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

/// KNOWN BUG guard: the plant (and QuadrotorClosedLoop) split a step into ceil(h/max_step) RK4
/// sub-steps without an upper bound, and QuadrotorClosedLoop runs h/control_period samples per
/// step (up to 1e15), so a step with a tiny max_step or control_period practically never
/// returns. True if `fmu` (not in Instantiated) has `max_step` or `control_period` below 1e-6 s,
/// i.e. a step of [`H`] would take more than 1000 sub-steps or samples: the suites then do not
/// step it.
pub fn step_would_hang(kind: &FmuKind, fmu: &Fmu) -> bool {
    kind.variables.iter().filter(|v| v.name == "max_step" || v.name == "control_period").any(|info| {
        let (s, v) = fmu.get_real(&[info.vr]);
        s == OK && v[0] < 1e-6
    })
}

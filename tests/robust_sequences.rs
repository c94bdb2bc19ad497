//! Random call sequences (proptest) against an oracle, for EVERY model in the registry.
//!
//! A sequence mixes fmi2SetupExperiment, Enter/ExitInitializationMode, Set/GetReal and
//! Set/GetInteger with random value references (declared ones and any u32) and values (start
//! values, NaN, ±Inf, ±1e308, subnormal, random bit patterns, scaled start values), fmi2DoStep
//! with random communication points and step sizes, Get/Set/Free FMU state, Serialize /
//! DeSerialize, fmi2Reset, fmi2Terminate and fmi2GetRealStatus.
//!
//! The oracle models the FMI state, the clock (start + n·h, re-anchored when h changes), the stop
//! time, the values of every parameter and input, the saved FMU states and serialized buffers.
//! Per call it knows whether the call is allowed ([`allowed`]) and whether the arguments are
//! structurally valid (value reference declared, type, settable in the state, finite, within the
//! declared range, step size and communication point, stop time). It expects:
//! - not allowed or structurally invalid: fmi2Error, one log line, FMU state byte-identical;
//! - valid, and every value set so far equal to its start value ("pristine"): fmi2OK;
//! - valid but model-dependent (a parameter's meaning, a cross-parameter check, a step that may
//!   diverge): fmi2OK or fmi2Error; the oracle follows the answer (a failed step: state Error
//!   and every variable as before the step);
//! - every fmi2OK fmi2GetReal: finite values, parameters/inputs equal to the oracle's values;
//!   fmi2GetRealStatus(LastSuccessfulTime) equal to the oracle's clock, bit for bit;
//! - the FMI state after every call equal to the oracle's; never fmi2Fatal or another status.
//!
//! After every sequence: fmi2Reset gives a state byte-identical to a fresh instance's, and a
//! valid initialization plus 10 steps give bit-identical outputs to a fresh instance.
//!
//! Step sizes stay <= 0.05 s and parameters never get tiny positive values: the plant splits a
//! step into ceil(h/max_step) RK4 sub-steps without an upper bound, so a huge h or a tiny
//! max_step makes one fmi2DoStep run practically forever (see tests/robust_numeric.rs).
//!
//! Cases per model: ROBUST_SEQ_CASES (default 3000); ROBUST_SEQ_SEED=<u64> picks another fixed
//! seed (default: a fixed one, so CI runs are reproducible).

mod common;

use std::cell::RefCell;
use std::collections::HashMap;
use std::ptr;

use common::robust::*;
use common::*;
use fmi2_slave::instance::{allowed, Call, FmiState};
use fmi2_slave::model::{Causality, VarInfo, VarType};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use quadrotor_fmu::fmus::FmuKind;

const SLOTS: usize = 3;

#[derive(Clone, Copy, Debug)]
enum VrPick {
    Var(usize),
    Raw(u32),
}

#[derive(Clone, Copy, Debug)]
enum RealPick {
    Start,
    Nan,
    PosInf,
    NegInf,
    /// start · f (f when the start value is 0)
    Factor(f64),
    Value(f64),
    Subnormal,
    Bits(u64),
}

#[derive(Clone, Copy, Debug)]
enum IntPick {
    Start,
    Item(usize),
    Value(i32),
}

#[derive(Clone, Copy, Debug)]
enum TPick {
    Now,
    NowPlusRounding,
    Offset(f64),
    Nan,
}

#[derive(Clone, Copy, Debug)]
enum HPick {
    Typical,
    Multiple(u32),
    Random(f64),
    Zero,
    Negative,
    Nan,
    Inf,
}

#[derive(Clone, Debug)]
enum Op {
    Setup { tol: Option<f64>, start: f64, stop: Option<f64> },
    Enter,
    Exit,
    Terminate,
    Reset,
    SetReal(Vec<(VrPick, RealPick)>),
    GetReal(Vec<VrPick>),
    SetInteger(Vec<(VrPick, IntPick)>),
    GetInteger(Vec<VrPick>),
    DoStep(TPick, HPick),
    GetState(usize),
    SetState(usize),
    FreeState(usize),
    Serialize(usize),
    Deserialize(usize, usize),
    RealStatus,
}

fn vr_pick() -> impl Strategy<Value = VrPick> {
    prop_oneof![8 => any::<usize>().prop_map(VrPick::Var), 1 => any::<u32>().prop_map(VrPick::Raw)]
}

fn real_pick() -> impl Strategy<Value = RealPick> {
    prop_oneof![
        6 => Just(RealPick::Start),
        1 => Just(RealPick::Nan),
        1 => Just(RealPick::PosInf),
        1 => Just(RealPick::NegInf),
        3 => prop::sample::select(vec![-1.0, 0.0, 0.1, 0.5, 2.0, 10.0]).prop_map(RealPick::Factor),
        1 => prop::sample::select(vec![1e308, -1e308, f64::MAX, -0.0, std::f64::consts::FRAC_PI_2]).prop_map(RealPick::Value),
        1 => Just(RealPick::Subnormal),
        2 => any::<u64>().prop_map(RealPick::Bits),
    ]
}

fn int_pick() -> impl Strategy<Value = IntPick> {
    prop_oneof![
        3 => Just(IntPick::Start),
        3 => any::<usize>().prop_map(IntPick::Item),
        2 => prop_oneof![Just(0), Just(-1), Just(i32::MIN), Just(i32::MAX), any::<i32>(), 1..12i32].prop_map(IntPick::Value),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    let opt = |s: BoxedStrategy<f64>| prop_oneof![1 => Just(None), 2 => s.prop_map(Some)];
    let start = prop_oneof![4 => Just(0.0), 1 => Just(1.5), 1 => Just(-3.0), 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => Just(1e300)];
    let tol = opt(prop_oneof![Just(1e-6), Just(0.0), Just(f64::NAN), Just(-1.0)].boxed());
    let stop_off = opt(prop_oneof![Just(10.0), Just(0.01), Just(-1.0), Just(f64::NAN), Just(0.0)].boxed());
    let setup =
        (tol, start, stop_off).prop_map(|(tol, start, off)| Op::Setup { tol, start, stop: off.map(|o| start + o) });
    let t = prop_oneof![6 => Just(TPick::Now), 1 => Just(TPick::NowPlusRounding), 1 => (-2.0..2.0f64).prop_map(TPick::Offset), 1 => Just(TPick::Nan)];
    let h = prop_oneof![
        6 => Just(HPick::Typical),
        3 => (1u32..=50).prop_map(HPick::Multiple),
        2 => (1e-6..0.05f64).prop_map(HPick::Random),
        1 => Just(HPick::Zero),
        1 => Just(HPick::Negative),
        1 => Just(HPick::Nan),
        1 => Just(HPick::Inf),
    ];
    let slot = 0..SLOTS;
    prop_oneof![
        2 => setup,
        3 => Just(Op::Enter),
        3 => Just(Op::Exit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        5 => prop::collection::vec((vr_pick(), real_pick()), 0..5).prop_map(Op::SetReal),
        4 => prop::collection::vec(vr_pick(), 0..6).prop_map(Op::GetReal),
        2 => prop::collection::vec((vr_pick(), int_pick()), 0..3).prop_map(Op::SetInteger),
        1 => prop::collection::vec(vr_pick(), 0..3).prop_map(Op::GetInteger),
        10 => (t, h).prop_map(|(t, h)| Op::DoStep(t, h)),
        2 => slot.clone().prop_map(Op::GetState),
        2 => slot.clone().prop_map(Op::SetState),
        1 => slot.clone().prop_map(Op::FreeState),
        1 => slot.clone().prop_map(Op::Serialize),
        1 => (slot.clone(), slot).prop_map(|(b, s)| Op::Deserialize(b, s)),
        1 => Just(Op::RealStatus),
    ]
}

/// The instance's clock, as FMI 2.0 and the FMU define it (start + n·h, re-anchored).
#[derive(Clone, Copy, Debug)]
struct Clock {
    anchor: f64,
    n: u64,
    h: f64,
}

impl Clock {
    fn new(start: f64) -> Clock {
        Clock { anchor: start, n: 0, h: 0.0 }
    }
    fn now(&self) -> f64 {
        self.anchor + self.n as f64 * self.h
    }
    fn advanced(&self, h: f64) -> Clock {
        let mut c = *self;
        if h.to_bits() != c.h.to_bits() || c.n == u64::MAX {
            c.anchor = c.now();
            c.n = 0;
            c.h = h;
        }
        c.n += 1;
        c
    }
    fn tolerance(&self) -> f64 {
        1e-9 * self.now().abs().max(1.0)
    }
}

/// The oracle's picture of one instance.
#[derive(Clone, Debug)]
struct Oracle {
    state: FmiState,
    clock: Clock,
    stop: Option<f64>,
    /// Values of every Real/Integer parameter and input (they only change by a set call, a
    /// reset or a restored FMU state).
    reals: HashMap<u32, f64>,
    ints: HashMap<u32, i32>,
    /// Every value set so far was its start value.
    pristine: bool,
}

impl Oracle {
    fn fresh(kind: &FmuKind) -> Oracle {
        let tracked = |v: &&VarInfo| matches!(v.causality, Causality::Parameter | Causality::Input);
        Oracle {
            state: FmiState::Instantiated,
            clock: Clock::new(0.0),
            stop: None,
            reals: kind
                .variables
                .iter()
                .filter(tracked)
                .filter(|v| v.ty == VarType::Real)
                .map(|v| (v.vr, start_real(v)))
                .collect(),
            ints: kind
                .variables
                .iter()
                .filter(tracked)
                .filter(|v| v.ty == VarType::Integer)
                .map(|v| (v.vr, start_int(v)))
                .collect(),
            pristine: true,
        }
    }
}

#[derive(Default, Debug)]
struct Stats {
    cases: usize,
    calls: usize,
    ok: usize,
    error: usize,
    not_allowed: usize,
    invalid: usize,
    model_refused: usize,
    failed_steps: usize,
    states: HashMap<String, usize>,
}

fn resolve_vr(kind: &FmuKind, p: VrPick) -> u32 {
    match p {
        VrPick::Var(i) => kind.variables[i % kind.variables.len()].vr,
        VrPick::Raw(v) => v,
    }
}

fn resolve_real(info: Option<&VarInfo>, p: RealPick) -> f64 {
    let start = info.map_or(0.0, start_real);
    let param = info.is_some_and(|i| i.causality == Causality::Parameter);
    let v = match p {
        RealPick::Start => start,
        RealPick::Nan => f64::NAN,
        RealPick::PosInf => f64::INFINITY,
        RealPick::NegInf => f64::NEG_INFINITY,
        RealPick::Factor(f) => {
            if start == 0.0 {
                f
            } else {
                start * f
            }
        }
        RealPick::Value(v) => v,
        RealPick::Subnormal => 5e-324,
        RealPick::Bits(b) => f64::from_bits(b),
    };
    // No tiny positive parameter values: a tiny max_step makes the plant's step endless.
    if param && v.is_finite() && v != 0.0 && v.abs() < 1e-3 {
        start
    } else {
        v
    }
}

fn resolve_int(info: Option<&VarInfo>, p: IntPick) -> i32 {
    match (p, info) {
        (IntPick::Start, Some(i)) => start_int(i),
        (IntPick::Item(k), Some(i)) if !i.enum_items.is_empty() => i.enum_items[k % i.enum_items.len()].1,
        (IntPick::Item(k), Some(i)) => (i.min.max(-1e6) as i64 + (k as i64 % 12)) as i32,
        (IntPick::Value(v), _) => v,
        (_, None) => 1,
    }
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Assert the one-log-line rule for an fmi2Error and the no-warning rule for an fmi2OK.
fn check_logs(what: &str, status: i32, logs: &[LogEntry], needle: Option<&str>) -> Result<(), TestCaseError> {
    match status {
        OK => {
            if logs.iter().any(|e| e.status >= WARNING) {
                return Err(fail(format!("{what}: fmi2OK but logged {logs:?}")));
            }
        }
        ERROR => {
            if logs.len() != 1 || logs[0].status != ERROR || logs[0].category != "logStatusError" {
                return Err(fail(format!("{what}: fmi2Error must log exactly one error line, got {logs:?}")));
            }
            if let Some(n) = needle {
                if !logs[0].message.contains(n) {
                    return Err(fail(format!("{what}: log {:?} does not contain {n:?}", logs[0].message)));
                }
            }
        }
        s => return Err(fail(format!("{what}: status {s} (only fmi2OK / fmi2Error are possible)"))),
    }
    Ok(())
}

/// Run one sequence; the oracle's verdict per call as described in the module doc.
fn run_sequence(kind: &'static FmuKind, ops: &[Op], stats: &mut Stats) -> Result<(), TestCaseError> {
    let fmu = new_fmu(kind);
    let mut o = Oracle::fresh(kind);
    let mut slots: [fmi2FMUstate; SLOTS] = [ptr::null_mut(); SLOTS];
    let mut saved: [Option<Oracle>; SLOTS] = Default::default();
    let mut buffers: [Option<(Vec<u8>, Oracle)>; SLOTS] = Default::default();
    let info = |vr: u32| kind.variables.get(vr as usize);
    let mut before = fmu.snapshot();
    stats.cases += 1;

    for (i, op) in ops.iter().enumerate() {
        let what = format!("{} op #{i} {op:?} in {:?}", kind.model_name, o.state);
        let call = match op {
            Op::Setup { .. } => Call::SetupExperiment,
            Op::Enter => Call::EnterInitializationMode,
            Op::Exit => Call::ExitInitializationMode,
            Op::Terminate => Call::Terminate,
            Op::Reset => Call::Reset,
            Op::SetReal(_) => Call::SetReal,
            Op::GetReal(_) => Call::GetReal,
            Op::SetInteger(_) => Call::SetInteger,
            Op::GetInteger(_) => Call::GetInteger,
            Op::DoStep(..) => Call::DoStep,
            Op::GetState(_) => Call::GetFMUstate,
            Op::SetState(_) => Call::SetFMUstate,
            Op::FreeState(_) => Call::FreeFMUstate,
            Op::Serialize(_) => Call::SerializedFMUstateSize,
            Op::Deserialize(..) => Call::DeSerializeFMUstate,
            Op::RealStatus => Call::GetRealStatus,
        };
        if let Op::Deserialize(b, _) = op {
            if buffers[*b].is_none() {
                continue;
            }
        }
        let is_allowed = allowed(call, o.state);
        // Some(true): must be fmi2OK; Some(false): must be fmi2Error (invalid arguments);
        // None: model-dependent.
        let mut expect_ok: Option<bool> = Some(true);
        let mut needle: Option<String> = None;
        let mut next = o.clone();
        let mut step_failure_allowed = false;
        let status;
        let mut reals_read: Option<(Vec<u32>, Vec<f64>)> = None;
        let mut time_read = None;
        match op {
            Op::Setup { tol, start, stop } => {
                let valid = start.is_finite()
                    && stop.is_none_or(|s| s.is_finite() && s >= *start)
                    && tol.is_none_or(|t| t.is_finite() && t > 0.0);
                expect_ok = Some(valid);
                status = fmu.setup(*tol, *start, *stop);
                next.clock = Clock::new(*start);
                next.stop = *stop;
            }
            Op::Enter => {
                if !o.pristine {
                    expect_ok = None;
                }
                status = fmu.enter_init();
                next.state = FmiState::InitializationMode;
            }
            Op::Exit => {
                if !o.pristine {
                    expect_ok = None;
                }
                status = fmu.exit_init();
                next.state = FmiState::StepComplete;
            }
            Op::Terminate => {
                status = fmu.terminate();
                next.state = FmiState::Terminated;
            }
            Op::Reset => {
                status = fmu.reset();
                next = Oracle::fresh(kind);
            }
            Op::SetReal(list) => {
                let vrs: Vec<u32> = list.iter().map(|(p, _)| resolve_vr(kind, *p)).collect();
                let vals: Vec<f64> = list.iter().zip(&vrs).map(|((_, v), vr)| resolve_real(info(*vr), *v)).collect();
                let mut all_start = true;
                for (vr, x) in vrs.iter().zip(&vals) {
                    let ok = match info(*vr) {
                        Some(inf) => {
                            inf.ty == VarType::Real
                                && settable(inf, o.state)
                                && x.is_finite()
                                && *x >= inf.min
                                && *x <= inf.max
                        }
                        None => false,
                    };
                    if !ok {
                        expect_ok = Some(false);
                        break;
                    }
                    if x.to_bits() != start_real(info(*vr).unwrap()).to_bits() {
                        all_start = false;
                    }
                }
                if expect_ok == Some(true) && !all_start {
                    expect_ok = None;
                    next.pristine = false;
                }
                for (vr, x) in vrs.iter().zip(&vals) {
                    if let Some(slot) = next.reals.get_mut(vr) {
                        *slot = *x;
                    }
                }
                status = fmu.set_real(&vrs, &vals);
            }
            Op::SetInteger(list) => {
                let vrs: Vec<u32> = list.iter().map(|(p, _)| resolve_vr(kind, *p)).collect();
                let vals: Vec<i32> = list.iter().zip(&vrs).map(|((_, v), vr)| resolve_int(info(*vr), *v)).collect();
                let mut all_start = true;
                for (vr, x) in vrs.iter().zip(&vals) {
                    let ok = match info(*vr) {
                        Some(inf) => {
                            inf.ty == VarType::Integer
                                && settable(inf, o.state)
                                && (inf.enum_items.is_empty() || inf.enum_items.iter().any(|(_, v)| v == x))
                                && (*x as f64) >= inf.min
                                && (*x as f64) <= inf.max
                        }
                        None => false,
                    };
                    if !ok {
                        expect_ok = Some(false);
                        break;
                    }
                    if *x != start_int(info(*vr).unwrap()) {
                        all_start = false;
                    }
                }
                if expect_ok == Some(true) && !all_start {
                    expect_ok = None;
                    next.pristine = false;
                }
                for (vr, x) in vrs.iter().zip(&vals) {
                    if let Some(slot) = next.ints.get_mut(vr) {
                        *slot = *x;
                    }
                }
                status = fmu.set_integer(&vrs, &vals);
            }
            Op::GetReal(list) => {
                let vrs: Vec<u32> = list.iter().map(|p| resolve_vr(kind, *p)).collect();
                if vrs.iter().any(|vr| info(*vr).is_none_or(|i| i.ty != VarType::Real)) {
                    expect_ok = Some(false);
                } else if !o.pristine && vrs.iter().any(|vr| is_calculated(info(*vr).unwrap())) {
                    expect_ok = None;
                }
                let (s, v) = fmu.get_real(&vrs);
                status = s;
                reals_read = Some((vrs, v));
            }
            Op::GetInteger(list) => {
                let vrs: Vec<u32> = list.iter().map(|p| resolve_vr(kind, *p)).collect();
                if vrs.iter().any(|vr| info(*vr).is_none_or(|i| i.ty != VarType::Integer)) {
                    expect_ok = Some(false);
                } else if !o.pristine && vrs.iter().any(|vr| is_calculated(info(*vr).unwrap())) {
                    expect_ok = None;
                }
                let (s, v) = fmu.get_integer(&vrs);
                status = s;
                if s == OK {
                    for (vr, x) in vrs.iter().zip(&v) {
                        if let Some(e) = o.ints.get(vr) {
                            if e != x {
                                return Err(fail(format!("{what}: vr {vr} = {x}, the oracle holds {e}")));
                            }
                        }
                    }
                }
            }
            Op::DoStep(tp, hp) => {
                let now = o.clock.now();
                let h = match hp {
                    HPick::Typical => H,
                    HPick::Multiple(k) => *k as f64 * H,
                    HPick::Random(h) => *h,
                    HPick::Zero => 0.0,
                    HPick::Negative => -H,
                    HPick::Nan => f64::NAN,
                    HPick::Inf => f64::INFINITY,
                };
                let t = match tp {
                    TPick::Now => now,
                    TPick::NowPlusRounding => now + 1e-12 * now.abs().max(1.0),
                    TPick::Offset(d) => now + d,
                    TPick::Nan => f64::NAN,
                };
                let end = o.clock.advanced(h);
                let valid = h.is_finite()
                    && h > 0.0
                    && t.is_finite()
                    && (t - now).abs() <= o.clock.tolerance()
                    && o.stop.is_none_or(|s| now + h <= s + o.clock.tolerance().max(1e-9 * h))
                    && end.now().is_finite();
                expect_ok = Some(valid);
                if valid && !(o.pristine && matches!(hp, HPick::Typical | HPick::Multiple(_))) {
                    expect_ok = None;
                    // A model may refuse a valid step (divergence, ...): the instance then goes
                    // to state Error, keeping every variable.
                    step_failure_allowed = is_allowed;
                }
                status = fmu.do_step(t, h);
                next.clock = end;
                next.state = FmiState::StepComplete;
            }
            Op::GetState(k) => {
                let old = slots[*k];
                status = fmu.get_state(&mut slots[*k]);
                if status == OK {
                    if !old.is_null() && slots[*k] != old {
                        return Err(fail(format!("{what}: fmi2GetFMUstate did not reuse the state it was given")));
                    }
                    saved[*k] = Some(o.clone());
                }
            }
            Op::SetState(k) => {
                match &saved[*k] {
                    Some(s) => next = s.clone(),
                    None => {
                        expect_ok = Some(false);
                        needle = Some("argument FMUstate".into());
                    }
                }
                status = fmu.set_state(slots[*k]);
            }
            Op::FreeState(k) => {
                status = fmu.free_state(&mut slots[*k]);
                if status == OK {
                    if !slots[*k].is_null() {
                        return Err(fail(format!("{what}: pointer not set to NULL")));
                    }
                    saved[*k] = None;
                }
            }
            Op::Serialize(k) => {
                if saved[*k].is_none() {
                    expect_ok = Some(false);
                    status = fmu.state_size(slots[*k]).0;
                } else {
                    let (s, n) = fmu.state_size(slots[*k]);
                    status = s;
                    if s == OK {
                        let mut buf = vec![0u8; n];
                        let s2 = fmu.serialize_into(slots[*k], &mut buf);
                        if s2 != OK {
                            return Err(fail(format!("{what}: fmi2SerializeFMUstate {s2}: {:?}", fmu.logs())));
                        }
                        buffers[*k] = Some((buf, saved[*k].clone().unwrap()));
                    }
                }
            }
            Op::Deserialize(b, k) => {
                let (bytes, orc) = buffers[*b].clone().unwrap();
                let old = slots[*k];
                status = fmu.deserialize(&bytes, &mut slots[*k]);
                if status == OK {
                    if !old.is_null() && slots[*k] != old {
                        return Err(fail(format!("{what}: fmi2DeSerializeFMUstate did not reuse the state")));
                    }
                    saved[*k] = Some(orc);
                }
            }
            Op::RealStatus => {
                let (s, t) = fmu.real_status(LAST_SUCCESSFUL_TIME);
                status = s;
                time_read = Some(t);
            }
        }
        stats.calls += 1;
        let (status, logs) = warnings_as_ok(status, fmu.take_logs());
        let outcome: &str;
        if !is_allowed {
            stats.not_allowed += 1;
            outcome = "not allowed";
            let msg = format!("{}: not allowed in state {:?}", call.name(), o.state);
            if status != ERROR {
                return Err(fail(format!("{what}: not allowed, but status {status}")));
            }
            check_logs(&what, status, &logs, Some(&msg))?;
        } else {
            match expect_ok {
                Some(true) if status != OK => {
                    return Err(fail(format!("{what}: expected fmi2OK, got {status}: {logs:?}")))
                }
                Some(false) if status != ERROR => {
                    return Err(fail(format!("{what}: invalid arguments, but status {status}")))
                }
                _ => {}
            }
            check_logs(&what, status, &logs, needle.as_deref())?;
            outcome = match (expect_ok, status) {
                (Some(false), _) => "invalid",
                (None, ERROR) => "model refused",
                _ => "ok",
            };
            if outcome == "invalid" {
                stats.invalid += 1;
            }
            if outcome == "model refused" {
                stats.model_refused += 1;
            }
        }
        if status == OK {
            stats.ok += 1;
            if let Some((vrs, vals)) = &reals_read {
                for (vr, x) in vrs.iter().zip(vals) {
                    if !x.is_finite() {
                        return Err(fail(format!("{what}: fmi2GetReal returned fmi2OK with vr {vr} = {x}")));
                    }
                    if let Some(e) = o.reals.get(vr) {
                        if e.to_bits() != x.to_bits() {
                            return Err(fail(format!("{what}: vr {vr} = {x}, the oracle holds {e}")));
                        }
                    }
                }
            }
            if let Some(t) = time_read {
                if t.to_bits() != o.clock.now().to_bits() {
                    return Err(fail(format!("{what}: LastSuccessfulTime {t}, oracle {}", o.clock.now())));
                }
            }
            o = next;
        } else {
            stats.error += 1;
            if step_failure_allowed {
                stats.failed_steps += 1;
                o.state = FmiState::Error;
            }
        }
        let after = fmu.snapshot();
        let code = after[state_byte_offset(&after)];
        if code != o.state as u8 {
            return Err(fail(format!(
                "{what}: the FMU is in state code {code}, the oracle in {:?} ({outcome})",
                o.state
            )));
        }
        if status != OK {
            // Refused: nothing changed, except the state Error after a failed step.
            let mut expected = before.clone();
            if step_failure_allowed {
                let at = state_byte_offset(&expected);
                expected[at] = FmiState::Error as u8;
            }
            if after != expected {
                return Err(fail(format!("{what}: refused ({outcome}) but the FMU state changed")));
            }
        }
        *stats.states.entry(format!("{:?}", o.state)).or_default() += 1;
        before = after;
    }

    // Epilogue: reset, then a valid initialization and 10 steps equal a fresh instance's.
    for (k, slot) in slots.iter_mut().enumerate() {
        if fmu.free_state(slot) != OK {
            return Err(fail(format!("free slot {k}: {:?}", fmu.logs())));
        }
    }
    if fmu.reset() != OK {
        return Err(fail(format!("{}: reset after the sequence: {:?}", kind.model_name, fmu.logs())));
    }
    let fresh = new_fmu(kind);
    if fmu.snapshot() != fresh.snapshot() {
        return Err(fail(format!(
            "{}: after fmi2Reset the FMU state differs from a fresh instance's",
            kind.model_name
        )));
    }
    let reals = real_vrs(kind);
    let ints = vrs_where(kind, |v| v.ty == VarType::Integer);
    for f in [&fmu, &fresh] {
        try_init(f).map_err(fail)?;
    }
    for k in 0..10 {
        for f in [&fmu, &fresh] {
            if warnings_as_ok(f.do_step(k as f64 * H, H), vec![]).0 != OK {
                return Err(fail(format!("{}: step {k} after reset: {:?}", kind.model_name, f.logs())));
            }
        }
        let (a, b) = (fmu.get_real(&reals), fresh.get_real(&reals));
        let (ai, bi) = (fmu.get_integer(&ints), fresh.get_integer(&ints));
        let ok = |s| warnings_as_ok(s, vec![]).0 == OK;
        if !ok(a.0) || !ok(b.0) || a.1.iter().map(|x| x.to_bits()).ne(b.1.iter().map(|x| x.to_bits())) || ai != bi {
            return Err(fail(format!("{}: step {k} after reset differs from a fresh instance", kind.model_name)));
        }
    }
    Ok(())
}

#[test]
fn random_call_sequences_follow_the_oracle() {
    let cases: u32 = std::env::var("ROBUST_SEQ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(3000);
    let seed: u64 = std::env::var("ROBUST_SEQ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_0ff3);
    let mut summary = Vec::new();
    for kind in kinds() {
        let stats = RefCell::new(Stats::default());
        let config = Config { cases, failure_persistence: None, max_shrink_iters: 2000, ..Config::default() };
        let mut seed_bytes = [0u8; 32];
        seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
        seed_bytes[8..16].copy_from_slice(&(kind.guid.len() as u64 ^ kind.variables.len() as u64).to_le_bytes());
        let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes));
        // Half of the sequences start with a valid initialization, so that more of them spend
        // time stepping (StepComplete, Error, Terminated).
        let strategy = (any::<bool>(), prop::collection::vec(op(), 1..80)).prop_map(|(init, ops)| {
            let prefix =
                if init { vec![Op::Setup { tol: None, start: 0.0, stop: None }, Op::Enter, Op::Exit] } else { vec![] };
            prefix.into_iter().chain(ops).collect::<Vec<Op>>()
        });
        let result = runner.run(&strategy, |ops| {
            let mut s = stats.borrow_mut();
            run_sequence(kind, &ops, &mut s)
        });
        if let Err(e) = result {
            panic!("{}: {e}", kind.model_name);
        }
        let s = stats.into_inner();
        let mut states: Vec<_> = s.states.iter().collect();
        states.sort();
        summary.push(format!(
            "{}: {} sequences, {} calls: {} OK, {} Error ({} not allowed, {} invalid arguments, {} refused by the model, {} failed steps); states visited {states:?}",
            kind.model_name, s.cases, s.calls, s.ok, s.error, s.not_allowed, s.invalid, s.model_refused, s.failed_steps
        ));
    }
    eprintln!("{}", summary.join("\n"));
}

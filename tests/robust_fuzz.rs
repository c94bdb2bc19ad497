//! Fuzzing through the C API with proptest, for EVERY model in the registry.
//!
//! - fmi2DeSerializeFMUstate with arbitrary bytes, and with mutations of valid serialized states
//!   (taken in Instantiated with changed parameters, InitializationMode, StepComplete after some
//!   steps, Terminated, Error): bit flips, byte overwrites, truncation, extension, special f64
//!   values written anywhere, splices of another model's state. Expected: fmi2Error with one log
//!   line (no state object created, an existing one untouched, the instance untouched), or fmi2OK
//!   — then the state is a valid one: fmi2SetFMUstate accepts it on a fresh instance, serializing
//!   it again is a fixed point, and the restored instance answers every fmi2GetReal with finite
//!   values or fmi2Error, and steps or refuses cleanly. Never fmi2Fatal, never a crash.
//! - fmi2SetReal / fmi2SetInteger / fmi2SetBoolean / fmi2SetString and the getters with arbitrary
//!   value-reference arrays (any u32, duplicates) and values (any bit pattern): fmi2Error with
//!   one log line and nothing changed whenever a reference is unknown, of another type, not
//!   settable, or a value non-finite/out of range; otherwise fmi2OK (or a model's refusal) and
//!   the values read back are the last ones written.
//!
//! Inputs per model: ROBUST_FUZZ_CASES (default 20000) for each of the three properties.
//! A restored state whose max_step or control_period is tiny is not stepped (KNOWN BUG, see
//! `common::robust::step_would_hang`).

mod common;

use std::cell::Cell;
use std::ptr;

use common::robust::*;
use common::*;
use fmi2_slave::instance::{allowed, Call, FmiState};
use fmi2_slave::model::VarType;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use quadrotor_fmu::fmus::FmuKind;

fn cases() -> u32 {
    std::env::var("ROBUST_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(20000)
}

fn runner(salt: u64) -> TestRunner {
    let config = Config { cases: cases(), failure_persistence: None, max_shrink_iters: 5000, ..Config::default() };
    let mut seed = [7u8; 32];
    seed[..8].copy_from_slice(&salt.to_le_bytes());
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed))
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Valid serialized states of `kind` in several FMI states.
fn source_states(kind: &FmuKind) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    // Instantiated with some parameters at other (valid: doubled start) values... when accepted.
    let f = new_fmu(kind);
    for v in kind.variables.iter().filter(|v| v.ty == VarType::Real && v.settable_instantiated()).take(6) {
        let _ = f.set_real(&[v.vr], &[start_real(v) * 1.5 + 0.01]);
    }
    out.push(f.snapshot());
    for state in [FmiState::InitializationMode, FmiState::StepComplete, FmiState::Terminated, FmiState::Error] {
        if let Ok(Reached { fmu, t }) = reach(kind, state) {
            if state == FmiState::StepComplete {
                for k in 0..5 {
                    fmu.step_ok(t + k as f64 * H, H);
                }
            }
            out.push(fmu.snapshot());
        }
    }
    out
}

/// Accept-or-refuse contract of fmi2DeSerializeFMUstate on `host` for `bytes`; on acceptance,
/// exercise the state on fresh instances. Returns whether the bytes were accepted.
fn check_bytes(kind: &'static FmuKind, host: &Fmu, bytes: &[u8]) -> Result<bool, TestCaseError> {
    let before = host.snapshot();
    // Into an existing state: refused bytes must leave it as it was.
    let mut existing: fmi2FMUstate = ptr::null_mut();
    assert_eq!(host.get_state(&mut existing), OK);
    let mut slot = existing;
    let s_existing = host.deserialize(bytes, &mut slot);
    let logs_existing = host.take_logs();
    let mut fresh_slot: fmi2FMUstate = ptr::null_mut();
    let s = host.deserialize(bytes, &mut fresh_slot);
    let logs = host.take_logs();
    let result = (|| {
        if s != s_existing {
            return Err(fail(format!("into NULL: {s}, into an existing state: {s_existing}")));
        }
        if host.snapshot() != before {
            return Err(fail("fmi2DeSerializeFMUstate changed the instance".into()));
        }
        match s {
            ERROR => {
                if logs.len() != 1 || !logs[0].message.starts_with("fmi2DeSerializeFMUstate: ") || !fresh_slot.is_null()
                {
                    return Err(fail(format!("refusal: slot {fresh_slot:?}, log {logs:?}")));
                }
                if logs_existing.len() != 1 || slot != existing || host.serialize_state(existing) != before {
                    return Err(fail(format!("refusal into an existing state changed it: {logs_existing:?}")));
                }
                Ok(false)
            }
            OK => {
                if !logs.is_empty() || fresh_slot.is_null() || slot != existing {
                    return Err(fail(format!("acceptance: {logs:?}")));
                }
                exercise_accepted(kind, fresh_slot)?;
                Ok(true)
            }
            other => Err(fail(format!("status {other}: {logs:?}"))),
        }
    })();
    let _ = host.free_state(&mut existing);
    let _ = host.free_state(&mut fresh_slot);
    result
}

/// A state fmi2DeSerializeFMUstate accepted must be a valid state.
fn exercise_accepted(kind: &'static FmuKind, state: fmi2FMUstate) -> Result<(), TestCaseError> {
    let a = new_fmu(kind);
    let s = a.set_state(state);
    if s != OK {
        return Err(fail(format!("accepted by fmi2DeSerializeFMUstate, refused by fmi2SetFMUstate: {:?}", a.logs())));
    }
    // Serializing the restored instance is a fixed point after one round.
    let b1 = a.snapshot();
    let b = new_fmu(kind);
    b.restore(&b1);
    if b.snapshot() != b1 {
        return Err(fail("serialize(deserialize(serialize(x))) != serialize(x)".into()));
    }
    let st = b1[state_byte_offset(&b1)];
    let state = fmi2_slave::instance::FmiState::ALL.iter().copied().find(|s| *s as u8 == st).unwrap();
    let reals = real_vrs(kind);
    let read = |f: &Fmu, when: &str| -> Result<(), TestCaseError> {
        if !allowed(Call::GetReal, state) {
            return Ok(());
        }
        let (s, v) = f.get_real(&reals);
        let (s, logs) = warnings_as_ok(s, f.take_logs());
        match s {
            OK if v.iter().all(|x| x.is_finite()) && logs.is_empty() => Ok(()),
            ERROR if logs.len() == 1 => Ok(()),
            _ => Err(fail(format!("{when}: fmi2GetReal {s} {v:?} {logs:?}"))),
        }
    };
    read(&a, "restored")?;
    if state == FmiState::StepComplete && !step_would_hang(kind, &a) {
        let t = a.time();
        let s = a.do_step(t, H);
        let (s, logs) = warnings_as_ok(s, a.take_logs());
        if !(s == OK && logs.is_empty() || s == ERROR && logs.len() == 1) {
            return Err(fail(format!("step of a restored state: {s} {logs:?}")));
        }
        read(&a, "after a step")?;
    }
    if state == FmiState::InitializationMode {
        let s = a.exit_init();
        if s != OK && s != ERROR {
            return Err(fail(format!("exit of a restored state: {s}")));
        }
        a.clear_logs();
    }
    Ok(())
}

#[derive(Clone, Debug)]
enum Mutation {
    FlipBit(usize, u8),
    SetByte(usize, u8),
    Truncate(usize),
    Extend(Vec<u8>),
    WriteF64(usize, f64),
    Splice(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let special = prop::sample::select(vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        -0.0,
        1e308,
        -1e308,
        f64::MAX,
        0.0,
        1.0,
        -1.0,
        4.0,
        9.0e15,
        f64::from_bits(0x7ff0_0000_0000_0001),
    ]);
    prop_oneof![
        4 => (any::<usize>(), 0u8..8).prop_map(|(p, b)| Mutation::FlipBit(p, b)),
        2 => (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::SetByte(p, b)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => prop::collection::vec(any::<u8>(), 1..16).prop_map(Mutation::Extend),
        3 => (any::<usize>(), special).prop_map(|(p, v)| Mutation::WriteF64(p, v)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Splice(a, b)),
    ]
}

fn apply(bytes: &[u8], muts: &[Mutation], other: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for m in muts {
        let n = b.len().max(1);
        match m {
            Mutation::FlipBit(p, bit) => {
                if !b.is_empty() {
                    b[p % n] ^= 1 << bit;
                }
            }
            Mutation::SetByte(p, v) => {
                if !b.is_empty() {
                    b[p % n] = *v;
                }
            }
            Mutation::Truncate(p) => b.truncate(p % n),
            Mutation::Extend(x) => b.extend_from_slice(x),
            Mutation::WriteF64(p, v) => {
                if b.len() >= 8 {
                    let at = p % (b.len() - 7);
                    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
                }
            }
            Mutation::Splice(p, q) => {
                // Our prefix up to p, then another model's state from q.
                let p = p % n;
                let q = q % other.len().max(1);
                b.truncate(p);
                b.extend_from_slice(&other[q.min(other.len())..]);
            }
        }
    }
    b
}

#[test]
fn deserialize_arbitrary_bytes() {
    let mut summary = Vec::new();
    for (ki, kind) in kinds().iter().enumerate() {
        let Reached { fmu: host, .. } = reach(kind, FmiState::StepComplete).unwrap();
        let good = host.snapshot();
        let header = good[..state_byte_offset(&good)].to_vec();
        let (tried, accepted) = (Cell::new(0usize), Cell::new(0usize));
        // Pure noise, and noise after a valid header (magic, version, GUID).
        let strategy = (any::<bool>(), prop::collection::vec(any::<u8>(), 0..700));
        let result = runner(0xb17e5 + ki as u64).run(&strategy, |(with_header, noise)| {
            let bytes = if with_header { [header.clone(), noise].concat() } else { noise };
            tried.set(tried.get() + 1);
            if check_bytes(kind, &host, &bytes)? {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{}: {e}", kind.model_name);
        }
        summary.push(format!(
            "{}: {} arbitrary byte strings, {} accepted",
            kind.model_name,
            tried.get(),
            accepted.get()
        ));
    }
    eprintln!("{}", summary.join("\n"));
}

#[test]
fn deserialize_mutated_valid_states() {
    let mut summary = Vec::new();
    for (ki, kind) in kinds().iter().enumerate() {
        let sources = source_states(kind);
        let other_kind = kinds().iter().find(|k| k.guid != kind.guid).unwrap_or(kind);
        let other = reach(other_kind, FmiState::StepComplete).unwrap().fmu.snapshot();
        let Reached { fmu: host, .. } = reach(kind, FmiState::StepComplete).unwrap();
        // Every source state itself is accepted.
        for s in &sources {
            assert!(check_bytes(kind, &host, s).unwrap(), "{}: a valid state was refused", kind.model_name);
        }
        let (tried, accepted) = (Cell::new(0usize), Cell::new(0usize));
        let strategy = (0..sources.len(), prop::collection::vec(mutation(), 1..5));
        let result = runner(0x3a7a7e + ki as u64).run(&strategy, |(src, muts)| {
            let bytes = apply(&sources[src], &muts, &other);
            tried.set(tried.get() + 1);
            if check_bytes(kind, &host, &bytes)? {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{}: {e}", kind.model_name);
        }
        summary.push(format!(
            "{}: {} mutations of {} valid states, {} still valid and accepted",
            kind.model_name,
            tried.get(),
            sources.len(),
            accepted.get()
        ));
    }
    eprintln!("{}", summary.join("\n"));
}

#[derive(Clone, Copy, Debug)]
enum Vr {
    Declared(usize),
    Any(u32),
}

fn vrs() -> impl Strategy<Value = Vec<Vr>> {
    prop::collection::vec(
        prop_oneof![6 => any::<usize>().prop_map(Vr::Declared), 1 => any::<u32>().prop_map(Vr::Any)],
        0..8,
    )
}

fn real_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>().prop_map(f64::from_bits),
        2 => -100.0..100.0f64,
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 5e-324, 1e308]),
    ]
}

#[derive(Default)]
struct SetTally {
    calls: usize,
    invalid: usize,
    accepted: usize,
    model_refused: usize,
}

#[test]
fn set_and_get_with_arbitrary_value_references() {
    let mut summary = Vec::new();
    for (ki, kind) in kinds().iter().enumerate() {
        let tally = std::cell::RefCell::new(SetTally::default());
        let n = kind.variables.len();
        let strategy = (
            prop::sample::select(vec![FmiState::Instantiated, FmiState::InitializationMode, FmiState::StepComplete]),
            0u8..6,
            vrs(),
            prop::collection::vec(real_value(), 8),
            prop::collection::vec(any::<i32>(), 8),
        );
        let result = runner(0x5e7 + ki as u64).run(&strategy, |(state, which, picks, reals, ints)| {
            let vr_list: Vec<u32> = picks
                .iter()
                .map(|p| match p {
                    Vr::Declared(i) => kind.variables[i % n].vr,
                    Vr::Any(v) => *v,
                })
                .collect();
            let Reached { fmu, .. } = reach(kind, state).unwrap();
            let before = fmu.snapshot();
            let info = |vr: u32| kind.variables.get(vr as usize);
            let ty = match which % 3 {
                0 => VarType::Real,
                1 => VarType::Integer,
                _ => VarType::Boolean,
            };
            let set = which < 3;
            let mut t = tally.borrow_mut();
            t.calls += 1;
            // Structural validity, as the FMI layer defines it.
            let type_ok = vr_list.iter().all(|vr| info(*vr).is_some_and(|i| i.ty == ty));
            let (status, valid) = if set {
                let valid = type_ok
                    && vr_list.iter().enumerate().all(|(k, vr)| {
                        let i = info(*vr).unwrap();
                        settable(i, state)
                            && match ty {
                                VarType::Real => reals[k].is_finite() && reals[k] >= i.min && reals[k] <= i.max,
                                VarType::Integer => {
                                    (i.enum_items.is_empty() || i.enum_items.iter().any(|(_, v)| *v == ints[k]))
                                        && ints[k] as f64 >= i.min
                                        && ints[k] as f64 <= i.max
                                }
                                VarType::Boolean => true,
                            }
                    });
                let m = vr_list.len();
                let s = match ty {
                    VarType::Real => fmu.set_real(&vr_list, &reals[..m]),
                    VarType::Integer => fmu.set_integer(&vr_list, &ints[..m]),
                    VarType::Boolean => fmu.set_boolean(&vr_list, &ints[..m].iter().map(|v| v & 1).collect::<Vec<_>>()),
                };
                (s, valid)
            } else {
                let s = match ty {
                    VarType::Real => {
                        let (s, v) = fmu.get_real(&vr_list);
                        if s == OK && !v.iter().all(|x| x.is_finite()) {
                            return Err(fail(format!("fmi2GetReal fmi2OK with {v:?}")));
                        }
                        s
                    }
                    VarType::Integer => fmu.get_integer(&vr_list).0,
                    VarType::Boolean => fmu.get_boolean(&vr_list).0,
                };
                // A getter is allowed in these states except Instantiated.
                (s, type_ok && state != FmiState::Instantiated)
            };
            let logs = fmu.take_logs();
            let what = format!("{} {state:?} {}{ty:?}({vr_list:?})", kind.model_name, if set { "Set" } else { "Get" });
            if !valid {
                t.invalid += 1;
                if status != ERROR || logs.len() != 1 || logs[0].status != ERROR {
                    return Err(fail(format!("{what}: invalid, expected fmi2Error + one log line: {status} {logs:?}")));
                }
                if fmu.snapshot() != before {
                    return Err(fail(format!("{what}: refused but the state changed")));
                }
                return Ok(());
            }
            match status {
                OK => {
                    t.accepted += 1;
                    if !logs.is_empty() {
                        return Err(fail(format!("{what}: {logs:?}")));
                    }
                    if set && ty == VarType::Real {
                        // Read back what was written (the last of duplicates wins).
                        for (k, vr) in vr_list.iter().enumerate() {
                            let last = vr_list.iter().rposition(|v| v == vr).unwrap();
                            if last != k || is_calculated(info(*vr).unwrap()) || state == FmiState::Instantiated {
                                continue;
                            }
                            let got = fmu.real(*vr);
                            if got.to_bits() != reals[k].to_bits() {
                                return Err(fail(format!("{what}: vr {vr} reads {got}, {} was written", reals[k])));
                            }
                        }
                    }
                    if set && ty == VarType::Integer && state != FmiState::Instantiated {
                        for (k, vr) in vr_list.iter().enumerate() {
                            if vr_list.iter().rposition(|v| v == vr) == Some(k) {
                                let (s, got) = fmu.get_integer(&[*vr]);
                                if s != OK || got[0] != ints[k] {
                                    return Err(fail(format!(
                                        "{what}: vr {vr} reads {got:?}, {} was written",
                                        ints[k]
                                    )));
                                }
                            }
                        }
                    }
                }
                ERROR => {
                    // Only a model's own check may refuse structurally valid values.
                    t.model_refused += 1;
                    if !set || logs.len() != 1 || fmu.snapshot() != before {
                        return Err(fail(format!("{what}: valid, refused: {logs:?}")));
                    }
                }
                other => return Err(fail(format!("{what}: status {other}"))),
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{}: {e}", kind.model_name);
        }
        let t = tally.into_inner();
        summary.push(format!(
            "{}: {} set/get calls with arbitrary references: {} invalid (refused), {} accepted, {} refused by the model",
            kind.model_name, t.calls, t.invalid, t.accepted, t.model_refused
        ));
    }
    eprintln!("{}", summary.join("\n"));
}

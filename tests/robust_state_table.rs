//! Table-driven conformance of EVERY model in the registry: every exported instance function ×
//! every reachable FMI state × valid and invalid argument variants, through the C API.
//!
//! For each (model, state, function, variant) a fresh instance is brought into the state and the
//! one call is made. Expected:
//! - the call is not allowed in the state (`fmi2_slave::instance::allowed`, which
//!   tests/c_abi_state_machine.rs compares with the FMI 2.0 table): fmi2Error, exactly one log
//!   line "<fmi2Name>: not allowed in state <State>" (status Error, category logStatusError,
//!   the instance's name), and the serialized FMU state byte-identical afterwards;
//! - allowed, invalid arguments: fmi2Error, exactly one log line naming the problem, state
//!   byte-identical (and an FMU state object passed in unchanged);
//! - allowed, valid arguments: fmi2OK without any warning/error log (or, for the functions that
//!   are not implemented, fmi2Error + "<fmi2Name>: not supported"), and the state transition of
//!   FMI 2.0 §4.2.4.
//!
//! States: Instantiated, InitializationMode, StepComplete, Terminated, Error (when some extreme
//! input/parameter makes a step fail), and StepFailed/StepCanceled (only via a restored FMU
//! state, if the model accepts one recording them). StepInProgress and Fatal are not reachable
//! here (Fatal: tests/robust_panic.rs).

mod common;

use std::ffi::{c_char, c_int, CString};
use std::ptr;

use common::robust::*;
use common::*;
use fmi2_slave::instance::{allowed, Call, FmiState};
use fmi2_slave::model::{VarInfo, VarType};
use quadrotor_fmu::fmi2 as f;
use quadrotor_fmu::fmus::FmuKind;

/// What a variant expects when the call is allowed.
#[derive(Clone, Debug)]
enum Expect {
    Ok,
    /// fmi2Error + "<name>: not supported".
    Unsupported,
    /// fmi2Error, one log line containing every needle.
    Rejected(Vec<String>),
}

/// What a call needs besides the instance.
struct Ctx {
    fmu: Fmu,
    t: f64,
    /// An FMU state of this instance taken in the reached state, and its bytes.
    st: fmi2FMUstate,
    own: Vec<u8>,
    /// An FMU state and its bytes of another model (None with a one-model registry).
    foreign: Option<(fmi2FMUstate, Vec<u8>)>,
}

type Run = Box<dyn Fn(&mut Ctx) -> (i32, Option<String>)>;

struct Variant {
    label: String,
    expect: Expect,
    run: Run,
}

fn v(label: impl Into<String>, expect: Expect, run: impl Fn(&mut Ctx) -> (i32, Option<String>) + 'static) -> Variant {
    Variant { label: label.into(), expect, run: Box::new(run) }
}

fn rejected(needles: &[&str]) -> Expect {
    Expect::Rejected(needles.iter().map(|s| s.to_string()).collect())
}

/// Plain status, no extra check.
fn st(s: i32) -> (i32, Option<String>) {
    (s, None)
}

fn first_var(kind: &FmuKind, pred: impl Fn(&VarInfo) -> bool) -> Option<&'static VarInfo> {
    kind.variables.iter().find(|v| pred(v))
}

fn set_debug(c: fmi2Component, on: bool, cats: &[Option<&str>], n: usize, null_array: bool) -> i32 {
    let cs: Vec<Option<CString>> = cats.iter().map(|c| c.map(|s| CString::new(s).unwrap())).collect();
    let ps: Vec<*const c_char> = cs.iter().map(|c| c.as_ref().map_or(ptr::null(), |c| c.as_ptr())).collect();
    let p = if null_array { ptr::null() } else { ps.as_ptr() };
    // SAFETY: `p` is NULL or holds `n` (= ps.len()) entries.
    unsafe { f::fmi2SetDebugLogging(c, on as c_int, n, p) }
}

/// The argument variants of `call` for `kind` in `state`.
fn variants(kind: &'static FmuKind, call: Call, state: FmiState) -> Vec<Variant> {
    let n_vars = kind.variables.len() as u32;
    let real = first_var(kind, |v| v.ty == VarType::Real && !is_calculated(v))
        .or_else(|| first_var(kind, |v| v.ty == VarType::Real));
    let int = first_var(kind, |v| v.ty == VarType::Integer && !is_calculated(v));
    let real_vr = real.map(|v| v.vr);
    let settable_real = first_var(kind, |v| v.ty == VarType::Real && settable(v, state));
    let settable_input = first_var(kind, |v| {
        v.ty == VarType::Real && settable(v, state) && v.causality == fmi2_slave::model::Causality::Input
    });
    let unsettable_real = first_var(kind, |v| v.ty == VarType::Real && !settable(v, state));
    let settable_int = first_var(kind, |v| v.ty == VarType::Integer && settable(v, state));
    let sname = state_name(state);
    let mut out = Vec::new();
    match call {
        Call::GetTypesPlatform | Call::GetVersion | Call::Instantiate => {}
        Call::FreeInstance => out.push(v("free", Expect::Ok, |cx| {
            // SAFETY: a live component, freed once (the context forgets it).
            unsafe { f::fmi2FreeInstance(cx.fmu.c) };
            cx.fmu.c = ptr::null_mut();
            st(OK)
        })),
        Call::SetDebugLogging => {
            out.push(v("off, [logStatusError]", Expect::Ok, |cx| {
                st(set_debug(cx.fmu.c, false, &[Some("logStatusError")], 1, false))
            }));
            out.push(v("off, no categories", Expect::Ok, |cx| st(set_debug(cx.fmu.c, false, &[], 0, false))));
            out.push(v(
                "unknown category",
                rejected(&["fmi2SetDebugLogging", "unknown log category 'logNoSuchThing'"]),
                |cx| st(set_debug(cx.fmu.c, true, &[Some("logStatusError"), Some("logNoSuchThing")], 2, false)),
            ));
            out.push(v("NULL array, n = 2", rejected(&["fmi2SetDebugLogging: argument categories is NULL"]), |cx| {
                st(set_debug(cx.fmu.c, true, &[], 2, true))
            }));
            out.push(v("NULL entry", rejected(&["fmi2SetDebugLogging: argument categories[i] is NULL"]), |cx| {
                st(set_debug(cx.fmu.c, true, &[Some("logAll"), None], 2, false))
            }));
        }
        Call::SetupExperiment => {
            out.push(v("tol 1e-6, 0..100", Expect::Ok, |cx| st(cx.fmu.setup(Some(1e-6), 0.0, Some(100.0)))));
            out.push(v("start NaN", rejected(&["startTime = NaN is not finite"]), |cx| {
                st(cx.fmu.setup(None, f64::NAN, None))
            }));
            out.push(v("start -inf", rejected(&["startTime = -inf is not finite"]), |cx| {
                st(cx.fmu.setup(None, f64::NEG_INFINITY, None))
            }));
            out.push(v("stop < start", rejected(&["stopTime = 0.5", "startTime = 1"]), |cx| {
                st(cx.fmu.setup(None, 1.0, Some(0.5)))
            }));
            out.push(v("stop NaN", rejected(&["stopTime = NaN"]), |cx| st(cx.fmu.setup(None, 0.0, Some(f64::NAN)))));
            out.push(v("tolerance 0", rejected(&["tolerance = 0 must be finite and > 0"]), |cx| {
                st(cx.fmu.setup(Some(0.0), 0.0, None))
            }));
            out.push(v("tolerance NaN", rejected(&["tolerance = NaN"]), |cx| {
                st(cx.fmu.setup(Some(f64::NAN), 0.0, None))
            }));
        }
        Call::EnterInitializationMode => out.push(v("", Expect::Ok, |cx| st(cx.fmu.enter_init()))),
        Call::ExitInitializationMode => out.push(v("", Expect::Ok, |cx| st(cx.fmu.exit_init()))),
        Call::Terminate => out.push(v("", Expect::Ok, |cx| st(cx.fmu.terminate()))),
        Call::Reset => out.push(v("", Expect::Ok, |cx| st(cx.fmu.reset()))),
        Call::GetReal => {
            if let Some(info) = real {
                let vr = info.vr;
                out.push(v(format!("[{}]", info.name), Expect::Ok, move |cx| {
                    let (s, val) = cx.fmu.get_real(&[vr]);
                    let bad =
                        (s == OK && !val[0].is_finite()).then(|| format!("fmi2OK with a non-finite value {}", val[0]));
                    (s, bad)
                }));
            }
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.get_real(&[]).0)));
            for bad in [n_vars, u32::MAX] {
                out.push(v(
                    format!("unknown vr {bad}"),
                    rejected(&["fmi2GetReal", &format!("unknown value reference {bad}")]),
                    move |cx| st(cx.fmu.get_real(&[bad]).0),
                ));
            }
            if let Some(i) = int {
                let (vr, name) = (i.vr, i.name);
                out.push(v(
                    "Integer vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Integer, not Real")]),
                    move |cx| st(cx.fmu.get_real(&[vr]).0),
                ));
            }
            out.push(v("NULL vr", rejected(&["fmi2GetReal: argument vr or value is NULL"]), |cx| {
                let mut o = [0.0];
                // SAFETY: NULL vr with nvr 1 is what is being tested; `o` is writable.
                st(unsafe { f::fmi2GetReal(cx.fmu.c, ptr::null(), 1, o.as_mut_ptr()) })
            }));
            if let Some(vr) = real_vr {
                out.push(v("NULL value", rejected(&["fmi2GetReal: argument vr or value is NULL"]), move |cx| {
                    // SAFETY: NULL output with nvr 1 is what is being tested.
                    st(unsafe { f::fmi2GetReal(cx.fmu.c, [vr].as_ptr(), 1, ptr::null_mut()) })
                }));
            }
        }
        Call::GetInteger => {
            if let Some(i) = int {
                let vr = i.vr;
                out.push(v(format!("[{}]", i.name), Expect::Ok, move |cx| st(cx.fmu.get_integer(&[vr]).0)));
            }
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.get_integer(&[]).0)));
            out.push(v(
                "unknown vr",
                rejected(&["fmi2GetInteger", &format!("unknown value reference {n_vars}")]),
                move |cx| st(cx.fmu.get_integer(&[n_vars]).0),
            ));
            if let Some(info) = real {
                let (vr, name) = (info.vr, info.name);
                out.push(v(
                    "Real vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Real, not Integer")]),
                    move |cx| st(cx.fmu.get_integer(&[vr]).0),
                ));
            }
            out.push(v("NULL vr", rejected(&["fmi2GetInteger: argument vr or value is NULL"]), |cx| {
                let mut o = [0];
                // SAFETY: NULL vr with nvr 1 is what is being tested.
                st(unsafe { f::fmi2GetInteger(cx.fmu.c, ptr::null(), 1, o.as_mut_ptr()) })
            }));
        }
        Call::GetBoolean => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.get_boolean(&[]).0)));
            out.push(v("unknown vr", rejected(&["fmi2GetBoolean", "unknown value reference 4294967295"]), |cx| {
                st(cx.fmu.get_boolean(&[u32::MAX]).0)
            }));
            if let Some(info) = real {
                let (vr, name) = (info.vr, info.name);
                out.push(v(
                    "Real vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Real, not Boolean")]),
                    move |cx| st(cx.fmu.get_boolean(&[vr]).0),
                ));
            }
            out.push(v("NULL value", rejected(&["fmi2GetBoolean: argument vr or value is NULL"]), |cx| {
                // SAFETY: NULL output with nvr 1 is what is being tested.
                st(unsafe { f::fmi2GetBoolean(cx.fmu.c, [0u32].as_ptr(), 1, ptr::null_mut()) })
            }));
        }
        Call::GetString => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.get_string(&[]))));
            out.push(v(
                "vr 0",
                rejected(&["fmi2GetString: unknown value reference 0 (this FMU declares no String variables)"]),
                |cx| st(cx.fmu.get_string(&[0])),
            ));
            out.push(v("NULL vr", rejected(&["fmi2GetString: argument vr or value is NULL"]), |cx| {
                let mut o: [fmi2String; 1] = [ptr::null()];
                // SAFETY: NULL vr with nvr 1 is what is being tested.
                st(unsafe { f::fmi2GetString(cx.fmu.c, ptr::null(), 1, o.as_mut_ptr()) })
            }));
        }
        Call::SetReal => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.set_real(&[], &[]))));
            if let Some(info) = settable_real {
                let (vr, name, x) = (info.vr, info.name, start_real(info));
                out.push(v(format!("{name} = start {x}"), Expect::Ok, move |cx| st(cx.fmu.set_real(&[vr], &[x]))));
                out.push(v(format!("{name} twice"), Expect::Ok, move |cx| st(cx.fmu.set_real(&[vr, vr], &[x, x]))));
                for (bad, txt) in [(f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")] {
                    out.push(v(
                        format!("{name} = {txt}"),
                        rejected(&[&format!(
                            "fmi2SetReal: variable {name} = {txt} rejected: the value must be finite"
                        )]),
                        move |cx| st(cx.fmu.set_real(&[vr], &[bad])),
                    ));
                }
            }
            if let Some(info) = settable_input {
                // A valid new value first, then an unknown reference: nothing may be applied.
                let (vr, x) = (info.vr, start_real(info) + 0.25);
                out.push(v(
                    "valid change + unknown vr (atomic)",
                    rejected(&[&format!("unknown value reference {n_vars}")]),
                    move |cx| st(cx.fmu.set_real(&[vr, n_vars], &[x, 1.0])),
                ));
            }
            if let Some(info) = unsettable_real {
                let (vr, name, x) = (info.vr, info.name, start_real(info));
                out.push(v(
                    format!("not settable: {name}"),
                    rejected(&[&format!("fmi2SetReal: variable {name} ("), &format!("cannot be set in state {sname}")]),
                    move |cx| st(cx.fmu.set_real(&[vr], &[x])),
                ));
            }
            for bad in [n_vars, u32::MAX] {
                out.push(v(
                    format!("unknown vr {bad}"),
                    rejected(&["fmi2SetReal", &format!("unknown value reference {bad}")]),
                    move |cx| st(cx.fmu.set_real(&[bad], &[0.0])),
                ));
            }
            if let Some(i) = int {
                let (vr, name) = (i.vr, i.name);
                out.push(v(
                    "Integer vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Integer, not Real")]),
                    move |cx| st(cx.fmu.set_real(&[vr], &[1.0])),
                ));
            }
            out.push(v("NULL value", rejected(&["fmi2SetReal: argument vr or value is NULL"]), |cx| {
                // SAFETY: NULL values with nvr 1 is what is being tested.
                st(unsafe { f::fmi2SetReal(cx.fmu.c, [0u32].as_ptr(), 1, ptr::null()) })
            }));
        }
        Call::SetInteger => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.set_integer(&[], &[]))));
            if let Some(info) = settable_int {
                let (vr, name, x) = (info.vr, info.name, start_int(info));
                out.push(v(format!("{name} = start {x}"), Expect::Ok, move |cx| st(cx.fmu.set_integer(&[vr], &[x]))));
                out.push(v(
                    format!("{name} = i32::MIN"),
                    rejected(&[&format!("fmi2SetInteger: variable {name} = -2147483648 rejected")]),
                    move |cx| st(cx.fmu.set_integer(&[vr], &[i32::MIN])),
                ));
            }
            out.push(v("unknown vr", rejected(&["fmi2SetInteger", "unknown value reference 4294967295"]), |cx| {
                st(cx.fmu.set_integer(&[u32::MAX], &[1]))
            }));
            if let Some(info) = real {
                let (vr, name) = (info.vr, info.name);
                out.push(v(
                    "Real vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Real, not Integer")]),
                    move |cx| st(cx.fmu.set_integer(&[vr], &[1])),
                ));
            }
            out.push(v("NULL vr", rejected(&["fmi2SetInteger: argument vr or value is NULL"]), |cx| {
                // SAFETY: NULL vr with nvr 1 is what is being tested.
                st(unsafe { f::fmi2SetInteger(cx.fmu.c, ptr::null(), 1, [1].as_ptr()) })
            }));
        }
        Call::SetBoolean => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.set_boolean(&[], &[]))));
            out.push(v(
                "unknown vr",
                rejected(&["fmi2SetBoolean", &format!("unknown value reference {n_vars}")]),
                move |cx| st(cx.fmu.set_boolean(&[n_vars], &[1])),
            ));
            if let Some(info) = real {
                let (vr, name) = (info.vr, info.name);
                out.push(v(
                    "Real vr",
                    rejected(&[&format!("variable {name} (value reference {vr}) is of type Real, not Boolean")]),
                    move |cx| st(cx.fmu.set_boolean(&[vr], &[1])),
                ));
            }
            out.push(v("NULL value", rejected(&["fmi2SetBoolean: argument vr or value is NULL"]), |cx| {
                // SAFETY: NULL values with nvr 1 is what is being tested.
                st(unsafe { f::fmi2SetBoolean(cx.fmu.c, [0u32].as_ptr(), 1, ptr::null()) })
            }));
        }
        Call::SetString => {
            out.push(v("nvr = 0", Expect::Ok, |cx| st(cx.fmu.set_string(&[], &[]))));
            out.push(v(
                "vr 0",
                rejected(&["fmi2SetString: unknown value reference 0 (this FMU declares no String variables)"]),
                |cx| st(cx.fmu.set_string(&[0], &["x"])),
            ));
            out.push(v("NULL value", rejected(&["fmi2SetString: argument vr or value is NULL"]), |cx| {
                // SAFETY: NULL values with nvr 1 is what is being tested.
                st(unsafe { f::fmi2SetString(cx.fmu.c, [0u32].as_ptr(), 1, ptr::null()) })
            }));
        }
        Call::GetFMUstate => {
            out.push(v("new state", Expect::Ok, |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let r = cx.fmu.get_state(&mut s);
                let bad = if r == OK && s.is_null() { Some("no state returned".to_string()) } else { None };
                let bytes = if r == OK { Some(cx.fmu.serialize_state(s)) } else { None };
                let _ = cx.fmu.free_state(&mut s);
                let bad = bad.or_else(|| {
                    (bytes.as_deref().is_some_and(|b| b != cx.own.as_slice()))
                        .then(|| "the new state differs from the instance's".into())
                });
                (r, bad)
            }));
            out.push(v("reuse the existing state", Expect::Ok, |cx| {
                let mut s = cx.st;
                let r = cx.fmu.get_state(&mut s);
                ((r), (s != cx.st).then(|| "fmi2GetFMUstate did not reuse the state it was given".into()))
            }));
            out.push(v("NULL slot", rejected(&["fmi2GetFMUstate: argument FMUstate is NULL"]), |cx| {
                // SAFETY: NULL slot is what is being tested.
                st(unsafe { f::fmi2GetFMUstate(cx.fmu.c, ptr::null_mut()) })
            }));
        }
        Call::SetFMUstate => {
            out.push(v("own state", Expect::Ok, |cx| st(cx.fmu.set_state(cx.st))));
            out.push(v(
                "NULL",
                rejected(&["fmi2SetFMUstate: argument FMUstate (or it is not an FMU state of this library) is NULL"]),
                |cx| st(cx.fmu.set_state(ptr::null_mut())),
            ));
            out.push(v("not a state of this library", rejected(&["not an FMU state of this library"]), |cx| {
                let mut fake = [0u64; 16];
                st(cx.fmu.set_state(fake.as_mut_ptr() as fmi2FMUstate))
            }));
            out.push(v(
                "another model's state",
                rejected(&["fmi2SetFMUstate: FMU state belongs to another model"]),
                |cx| match &cx.foreign {
                    Some((s, _)) => st(cx.fmu.set_state(*s)),
                    None => st(ERROR),
                },
            ));
        }
        Call::FreeFMUstate => {
            out.push(v("a new state", Expect::Ok, |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                assert_eq!(cx.fmu.get_state(&mut s), OK);
                let r = cx.fmu.free_state(&mut s);
                (r, (r == OK && !s.is_null()).then(|| "the pointer was not set to NULL".into()))
            }));
            out.push(v("slot holding NULL", Expect::Ok, |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                st(cx.fmu.free_state(&mut s))
            }));
            out.push(v("NULL slot", Expect::Ok, |cx| {
                // SAFETY: a NULL slot is allowed (nothing to free).
                st(unsafe { f::fmi2FreeFMUstate(cx.fmu.c, ptr::null_mut()) })
            }));
        }
        Call::SerializedFMUstateSize => {
            out.push(v("own state", Expect::Ok, |cx| {
                let (r, n) = cx.fmu.state_size(cx.st);
                (r, (r == OK && n != cx.own.len()).then(|| format!("size {n}, expected {}", cx.own.len())))
            }));
            out.push(v("NULL state", rejected(&["fmi2SerializedFMUstateSize: argument FMUstate is NULL"]), |cx| {
                st(cx.fmu.state_size(ptr::null_mut()).0)
            }));
            out.push(v("NULL size", rejected(&["fmi2SerializedFMUstateSize: argument size is NULL"]), |cx| {
                // SAFETY: NULL size is what is being tested.
                st(unsafe { f::fmi2SerializedFMUstateSize(cx.fmu.c, cx.st, ptr::null_mut()) })
            }));
        }
        Call::SerializeFMUstate => {
            for extra in [0usize, 64] {
                out.push(v(format!("buffer of size + {extra}"), Expect::Ok, move |cx| {
                    let mut buf = vec![0xa5u8; cx.own.len() + extra];
                    let r = cx.fmu.serialize_into(cx.st, &mut buf);
                    let bad = (r == OK && buf[..cx.own.len()] != cx.own[..]).then(|| "wrong bytes".to_string());
                    let bad = bad.or_else(|| {
                        (buf[cx.own.len()..].iter().any(|b| *b != 0xa5)).then(|| "wrote past the state".into())
                    });
                    (r, bad)
                }));
            }
            out.push(v(
                "buffer 1 byte too small",
                rejected(&["fmi2SerializeFMUstate: buffer of", "bytes is too small"]),
                |cx| {
                    let mut buf = vec![0u8; cx.own.len() - 1];
                    st(cx.fmu.serialize_into(cx.st, &mut buf))
                },
            ));
            out.push(v("NULL state", rejected(&["fmi2SerializeFMUstate: argument FMUstate is NULL"]), |cx| {
                let mut buf = vec![0u8; cx.own.len()];
                st(cx.fmu.serialize_into(ptr::null_mut(), &mut buf))
            }));
            out.push(v("NULL buffer", rejected(&["fmi2SerializeFMUstate: argument serializedState is NULL"]), |cx| {
                // SAFETY: NULL buffer is what is being tested.
                st(unsafe { f::fmi2SerializeFMUstate(cx.fmu.c, cx.st, ptr::null_mut(), cx.own.len()) })
            }));
        }
        Call::DeSerializeFMUstate => {
            out.push(v("own bytes, new state", Expect::Ok, |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let r = cx.fmu.deserialize(&cx.own.clone(), &mut s);
                let bad =
                    (r == OK && cx.fmu.serialize_state(s) != cx.own).then(|| "round trip changed the bytes".into());
                let _ = cx.fmu.free_state(&mut s);
                (r, bad)
            }));
            out.push(v("own bytes into the existing state", Expect::Ok, |cx| {
                let mut s = cx.st;
                let r = cx.fmu.deserialize(&cx.own.clone(), &mut s);
                (r, (s != cx.st).then(|| "did not reuse the state".into()))
            }));
            out.push(v("NULL slot", rejected(&["fmi2DeSerializeFMUstate: argument FMUstate is NULL"]), |cx| {
                // SAFETY: NULL slot is what is being tested.
                st(unsafe {
                    f::fmi2DeSerializeFMUstate(
                        cx.fmu.c,
                        cx.own.as_ptr() as *const c_char,
                        cx.own.len(),
                        ptr::null_mut(),
                    )
                })
            }));
            out.push(v("NULL bytes", rejected(&["fmi2DeSerializeFMUstate: argument serializedState is NULL"]), |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                // SAFETY: NULL bytes with size > 0 is what is being tested.
                st(unsafe { f::fmi2DeSerializeFMUstate(cx.fmu.c, ptr::null(), 10, &mut s) })
            }));
            out.push(v(
                "garbage into the existing state",
                rejected(&["fmi2DeSerializeFMUstate: not a quadrotor-fmu FMU state (bad magic)"]),
                |cx| {
                    let mut s = cx.st;
                    let r = cx.fmu.deserialize(b"garbage garbage garbage", &mut s);
                    (r, (s != cx.st).then(|| "the slot changed".into()))
                },
            ));
            out.push(v("truncated", rejected(&["fmi2DeSerializeFMUstate: FMU state is truncated"]), |cx| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                let n = cx.own.len() - 5;
                let r = cx.fmu.deserialize(&cx.own[..n], &mut s);
                (r, (!s.is_null()).then(|| "a state was created".into()))
            }));
            out.push(v(
                "another model's bytes",
                rejected(&["fmi2DeSerializeFMUstate: FMU state belongs to another model"]),
                |cx| match &cx.foreign {
                    Some((_, b)) => {
                        let mut s: fmi2FMUstate = ptr::null_mut();
                        st(cx.fmu.deserialize(&b.clone(), &mut s))
                    }
                    None => st(ERROR),
                },
            ));
        }
        Call::GetDirectionalDerivative => out.push(v("", Expect::Unsupported, |cx| {
            let (vr, mut o) = ([0u32], [0.0]);
            st(f::fmi2GetDirectionalDerivative(
                cx.fmu.c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                [1.0].as_ptr(),
                o.as_mut_ptr(),
            ))
        })),
        Call::SetRealInputDerivatives => out.push(v("", Expect::Unsupported, |cx| {
            st(f::fmi2SetRealInputDerivatives(cx.fmu.c, [0u32].as_ptr(), 1, [1].as_ptr(), [0.0].as_ptr()))
        })),
        Call::GetRealOutputDerivatives => out.push(v("", Expect::Unsupported, |cx| {
            let mut o = [0.0];
            st(f::fmi2GetRealOutputDerivatives(cx.fmu.c, [0u32].as_ptr(), 1, [1].as_ptr(), o.as_mut_ptr()))
        })),
        Call::DoStep => {
            out.push(v("t, h", Expect::Ok, |cx| st(cx.fmu.do_step(cx.t, H))));
            out.push(v("t + 1e-13 (host rounding), h", Expect::Ok, |cx| st(cx.fmu.do_step(cx.t + 1e-13, H))));
            for (h, txt) in [(0.0, "0"), (-H, "-0.001"), (f64::NAN, "NaN"), (f64::INFINITY, "inf")] {
                out.push(v(
                    format!("h = {txt}"),
                    rejected(&[&format!("fmi2DoStep: communicationStepSize = {txt} rejected")]),
                    move |cx| st(cx.fmu.do_step(cx.t, h)),
                ));
            }
            out.push(v(
                "t + 1",
                rejected(&["fmi2DoStep: currentCommunicationPoint =", "does not match the FMU's time"]),
                |cx| st(cx.fmu.do_step(cx.t + 1.0, H)),
            ));
            out.push(v("t NaN", rejected(&["fmi2DoStep: currentCommunicationPoint = NaN does not match"]), |cx| {
                st(cx.fmu.do_step(f64::NAN, H))
            }));
        }
        Call::CancelStep => out.push(v("", Expect::Unsupported, |cx| st(f::fmi2CancelStep(cx.fmu.c)))),
        Call::GetStatus => {
            out.push(v("DoStepStatus", Expect::Unsupported, |cx| {
                let mut o = -1;
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetStatus(cx.fmu.c, DO_STEP_STATUS, &mut o) })
            }));
            out.push(v("kind 99", rejected(&["fmi2GetStatus: unknown fmi2StatusKind 99"]), |cx| {
                let mut o = -1;
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetStatus(cx.fmu.c, 99, &mut o) })
            }));
        }
        Call::GetRealStatus => {
            out.push(v("LastSuccessfulTime", Expect::Ok, |cx| {
                let (r, t) = cx.fmu.real_status(LAST_SUCCESSFUL_TIME);
                (r, (r == OK && t.to_bits() != cx.t.to_bits()).then(|| format!("time {t}, expected {}", cx.t)))
            }));
            out.push(v(
                "DoStepStatus",
                rejected(&["fmi2GetRealStatus: not supported", "is not a Real status"]),
                |cx| st(cx.fmu.real_status(DO_STEP_STATUS).0),
            ));
            out.push(v("kind -1", rejected(&["fmi2GetRealStatus: unknown fmi2StatusKind -1"]), |cx| {
                st(cx.fmu.real_status(-1).0)
            }));
            out.push(v("NULL value", rejected(&["fmi2GetRealStatus: argument value is NULL"]), |cx| {
                // SAFETY: NULL value is what is being tested.
                st(unsafe { f::fmi2GetRealStatus(cx.fmu.c, LAST_SUCCESSFUL_TIME, ptr::null_mut()) })
            }));
        }
        Call::GetIntegerStatus => {
            out.push(v("DoStepStatus", Expect::Unsupported, |cx| {
                let mut o = -1;
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetIntegerStatus(cx.fmu.c, DO_STEP_STATUS, &mut o) })
            }));
            out.push(v("kind 4", rejected(&["fmi2GetIntegerStatus: unknown fmi2StatusKind 4"]), |cx| {
                let mut o = -1;
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetIntegerStatus(cx.fmu.c, 4, &mut o) })
            }));
        }
        Call::GetBooleanStatus => {
            out.push(v("Terminated", Expect::Ok, |cx| {
                let mut o = -1;
                // SAFETY: `o` is writable.
                let r = unsafe { f::fmi2GetBooleanStatus(cx.fmu.c, TERMINATED_KIND, &mut o) };
                (r, (r == OK && o != 0).then(|| format!("fmi2Terminated = {o}, expected fmi2False")))
            }));
            out.push(v(
                "LastSuccessfulTime",
                rejected(&["fmi2GetBooleanStatus: not supported", "is not a Boolean status"]),
                |cx| {
                    let mut o = -1;
                    // SAFETY: `o` is writable.
                    st(unsafe { f::fmi2GetBooleanStatus(cx.fmu.c, LAST_SUCCESSFUL_TIME, &mut o) })
                },
            ));
            out.push(v("NULL value", rejected(&["fmi2GetBooleanStatus: argument value is NULL"]), |cx| {
                // SAFETY: NULL value is what is being tested.
                st(unsafe { f::fmi2GetBooleanStatus(cx.fmu.c, TERMINATED_KIND, ptr::null_mut()) })
            }));
        }
        Call::GetStringStatus => {
            out.push(v("PendingStatus", Expect::Unsupported, |cx| {
                let mut o: fmi2String = ptr::null();
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetStringStatus(cx.fmu.c, PENDING_STATUS, &mut o) })
            }));
            out.push(v("kind 1000", rejected(&["fmi2GetStringStatus: unknown fmi2StatusKind 1000"]), |cx| {
                let mut o: fmi2String = ptr::null();
                // SAFETY: `o` is writable.
                st(unsafe { f::fmi2GetStringStatus(cx.fmu.c, 1000, &mut o) })
            }));
        }
    }
    out
}

/// FMI 2.0 §4.2.4: the state after a successful call with valid arguments, made in `from`
/// (`restored` = the state recorded in the FMU state object passed to fmi2SetFMUstate).
fn next_state(call: Call, from: FmiState) -> FmiState {
    match call {
        Call::EnterInitializationMode => FmiState::InitializationMode,
        Call::ExitInitializationMode => FmiState::StepComplete,
        Call::Terminate => FmiState::Terminated,
        Call::Reset => FmiState::Instantiated,
        Call::DoStep => FmiState::StepComplete,
        _ => from,
    }
}

fn state_of_snapshot(bytes: &[u8]) -> u8 {
    bytes[state_byte_offset(bytes)]
}

/// Every function × every variant for one model in one state; returns (calls made, failures).
fn check(kind: &'static FmuKind, state: FmiState) -> (usize, Vec<String>) {
    let sname = state_name(state);
    let mut calls = 0;
    let mut failures = Vec::new();
    let foreign_kind = kinds().iter().find(|k| k.guid != kind.guid);
    for call in Call::ALL {
        for var in variants(kind, call, state) {
            let Reached { fmu, t } = reach(kind, state).expect("reachable");
            let what = format!("{} in {sname}: {}({})", kind.model_name, call.name(), var.label);
            let own = fmu.snapshot();
            let mut stt: fmi2FMUstate = ptr::null_mut();
            assert_eq!(fmu.get_state(&mut stt), OK);
            // A second instance (another model) owns the foreign state; freed at the end.
            let other = foreign_kind.map(new_fmu);
            let foreign = other.as_ref().map(|o| {
                let mut s: fmi2FMUstate = ptr::null_mut();
                assert_eq!(o.get_state(&mut s), OK);
                (s, o.serialize_state(s))
            });
            fmu.clear_logs();
            let mut cx = Ctx { fmu, t, st: stt, own: own.clone(), foreign };
            let (status, extra) = (var.run)(&mut cx);
            calls += 1;
            let logs = cx.fmu.take_logs();
            let name_ok = logs.iter().all(|e| e.instance == kind.model_name);
            let one_error = |needles: &[String]| {
                logs.len() == 1
                    && logs[0].status == ERROR
                    && logs[0].category == "logStatusError"
                    && needles.iter().all(|n| logs[0].message.contains(n.as_str()))
            };
            if !name_ok {
                failures.push(format!("{what}: a log line carries another instance name: {logs:?}"));
            }
            if let Some(e) = extra {
                failures.push(format!("{what}: {e}"));
            }
            if !allowed(call, state) {
                let msg = format!("{}: not allowed in state {sname}", call.name());
                if status != ERROR || !one_error(std::slice::from_ref(&msg)) || logs[0].message != msg {
                    failures.push(format!("{what}: expected fmi2Error + {msg:?}, got {status} {logs:?}"));
                }
            } else {
                match &var.expect {
                    Expect::Ok => {
                        if status != OK || logs.iter().any(|e| e.status >= WARNING) {
                            failures.push(format!("{what}: expected fmi2OK, got {status} {logs:?}"));
                        }
                    }
                    Expect::Unsupported => {
                        let n = format!("{}: not supported", call.name());
                        if status != ERROR || !one_error(std::slice::from_ref(&n)) || !logs[0].message.starts_with(&n) {
                            failures.push(format!("{what}: expected fmi2Error + {n:?}, got {status} {logs:?}"));
                        }
                    }
                    Expect::Rejected(needles) => {
                        if status != ERROR || !one_error(needles) {
                            failures.push(format!("{what}: expected fmi2Error + {needles:?}, got {status} {logs:?}"));
                        }
                    }
                }
            }
            let refused = status != OK;
            if cx.fmu.c.is_null() {
                if call != Call::FreeInstance {
                    failures.push(format!("{what}: the instance was freed"));
                }
                // FMU states outlive their instance; any instance of the library frees them.
                let mut s = cx.st;
                assert_eq!(new_fmu(kind).free_state(&mut s), OK);
            } else {
                let after = cx.fmu.snapshot();
                if refused {
                    if after != own {
                        failures.push(format!("{what}: refused, but the serialized FMU state changed"));
                    }
                    // An FMU state object passed in must be untouched too.
                    if cx.fmu.serialize_state(cx.st) != own {
                        failures.push(format!("{what}: refused, but the FMU state object passed in changed"));
                    }
                } else {
                    let expected = next_state(call, state) as u8;
                    if state_of_snapshot(&after) != expected {
                        failures.push(format!(
                            "{what}: state code {} after the call, expected {expected}",
                            state_of_snapshot(&after)
                        ));
                    }
                }
                let mut s = cx.st;
                assert_eq!(cx.fmu.free_state(&mut s), OK, "{what}: {:?}", cx.fmu.logs());
            }
            if let (Some(o), Some((mut s, _))) = (other, cx.foreign.take()) {
                assert_eq!(o.free_state(&mut s), OK);
            }
        }
    }
    (calls, failures)
}

#[test]
fn every_function_every_state_every_model() {
    let mut total = 0;
    let mut failures = Vec::new();
    let mut report = Vec::new();
    for kind in kinds() {
        for state in STATES {
            match reach(kind, state) {
                Err(why) => report.push(format!("{} {state:?}: not reachable ({why})", kind.model_name)),
                Ok(_) => {
                    let (n, f) = check(kind, state);
                    report.push(format!("{} {state:?}: {n} calls", kind.model_name));
                    total += n;
                    failures.extend(f);
                }
            }
        }
    }
    eprintln!("state table: {total} calls\n  {}", report.join("\n  "));
    assert!(
        failures.is_empty(),
        "{} failure(s):\n  {}",
        failures.len(),
        failures.iter().take(60).cloned().collect::<Vec<_>>().join("\n  ")
    );
    // The three paper FMUs reach at least these states.
    for name in ["QuadrotorPlant", "SmcBpController", "ReferenceTrajectory"] {
        for s in [FmiState::Instantiated, FmiState::InitializationMode, FmiState::StepComplete, FmiState::Terminated] {
            assert!(reach(kind(name), s).is_ok(), "{name} {s:?}");
        }
    }
    for name in ["QuadrotorPlant", "SmcBpController"] {
        assert!(reach(kind(name), FmiState::Error).is_ok(), "{name} reaches Error");
    }
}

/// Every instance function with a NULL component: fmi2Error (or nothing for the void
/// fmi2FreeInstance), no crash, nothing logged anywhere.
#[test]
fn null_component_everywhere() {
    let c: fmi2Component = ptr::null_mut();
    let (mut r, mut i, mut s) = (0.0, 0, ptr::null_mut::<std::ffi::c_void>());
    let mut str_: fmi2String = ptr::null();
    let vr = [0u32];
    // SAFETY: NULL component; the other pointers are valid.
    let statuses = unsafe {
        f::fmi2FreeInstance(c);
        [
            f::fmi2SetDebugLogging(c, 0, 0, ptr::null()),
            f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            f::fmi2EnterInitializationMode(c),
            f::fmi2ExitInitializationMode(c),
            f::fmi2Terminate(c),
            f::fmi2Reset(c),
            f::fmi2GetReal(c, vr.as_ptr(), 1, &mut r),
            f::fmi2GetInteger(c, vr.as_ptr(), 1, &mut i),
            f::fmi2GetBoolean(c, vr.as_ptr(), 1, &mut i),
            f::fmi2GetString(c, vr.as_ptr(), 1, &mut str_),
            f::fmi2SetReal(c, vr.as_ptr(), 1, &r),
            f::fmi2SetInteger(c, vr.as_ptr(), 1, &i),
            f::fmi2SetBoolean(c, vr.as_ptr(), 1, &i),
            f::fmi2SetString(c, vr.as_ptr(), 1, &str_),
            f::fmi2GetFMUstate(c, &mut s),
            f::fmi2SetFMUstate(c, s),
            f::fmi2FreeFMUstate(c, &mut s),
            f::fmi2SerializedFMUstateSize(c, s, &mut 0usize),
            f::fmi2SerializeFMUstate(c, s, ptr::null_mut(), 0),
            f::fmi2DeSerializeFMUstate(c, ptr::null(), 0, &mut s),
            f::fmi2GetDirectionalDerivative(c, vr.as_ptr(), 1, vr.as_ptr(), 1, &r, &mut r),
            f::fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, &i, &r),
            f::fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, &i, &mut r),
            f::fmi2DoStep(c, 0.0, 1e-3, 1),
            f::fmi2CancelStep(c),
            f::fmi2GetStatus(c, 0, &mut i),
            f::fmi2GetRealStatus(c, 2, &mut r),
            f::fmi2GetIntegerStatus(c, 0, &mut i),
            f::fmi2GetBooleanStatus(c, 3, &mut i),
            f::fmi2GetStringStatus(c, 1, &mut str_),
        ]
    };
    assert_eq!(statuses.len(), 30);
    assert!(statuses.iter().all(|s| *s == ERROR), "{statuses:?}");
    assert!(s.is_null());
}

/// fmi2Instantiate for every model: every GUID of the registry works; wrong type/GUID/name
/// fail with one log line; 100 instances of each model at once are independent.
#[test]
fn instantiate_every_model_and_many_at_once() {
    for k in kinds() {
        let sink = Box::new(LogSink::default());
        let cb = callbacks_for(&sink);
        for (name, ty, guid, needle) in [
            (Some("a"), 0, Some(k.guid), "Model Exchange"),
            (Some("a"), 1, Some("{nope}"), "unknown GUID {nope}"),
            (None, 1, Some(k.guid), "instanceName is NULL"),
            (Some("a"), 1, None, "fmuGUID is NULL"),
        ] {
            let c = instantiate_raw(name, ty, guid, None, &cb, false);
            assert!(c.is_null());
            let logs = sink.take();
            assert!(logs.len() == 1 && logs[0].status == ERROR && logs[0].message.contains(needle), "{logs:?}");
        }
        let many: Vec<Fmu> = (0..100).map(|i| Fmu::of(k.guid, &format!("{}#{i}", k.model_name), false)).collect();
        for (i, m) in many.iter().enumerate() {
            try_init(m).unwrap();
            if i % 2 == 0 {
                m.step_ok(0.0, H);
                m.take_logs();
            }
            // A rejected call logs to this instance only, under its own name.
            assert_eq!(m.do_step(-1.0, H), ERROR);
        }
        for (i, m) in many.iter().enumerate() {
            let logs = m.take_logs();
            assert_eq!(logs.len(), 1, "{logs:?}");
            assert_eq!(logs[0].instance, format!("{}#{i}", k.model_name));
            assert_eq!(m.time(), if i % 2 == 0 { H } else { 0.0 });
        }
    }
}

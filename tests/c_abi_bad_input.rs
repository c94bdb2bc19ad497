//! Bad input of every kind, through the exported C functions.
//!
//! Each rejected call must answer fmi2Error, log exactly one clear message (status Error,
//! category logStatusError) and leave the instance's serialized FMU state byte-identical; a
//! valid step must still work afterwards.

mod common;

use std::ffi::{c_char, CString};
use std::ptr;

use common::*;
use fmi2_slave::model::VarType;
use quadrotor_fmu::fmi2 as f;

const H: f64 = 1e-3;

/// The three states in which variables can be set.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
}

const PHASES: [Phase; 3] = [Phase::Instantiated, Phase::InitializationMode, Phase::StepComplete];

/// A fresh instance in `phase` (StepComplete after one step, so the time is not 0).
fn fmu_in(phase: Phase) -> Fmu {
    let fmu = Fmu::new();
    match phase {
        Phase::Instantiated => {}
        Phase::InitializationMode => {
            assert_eq!(fmu.setup(None, 0.0, None), OK);
            assert_eq!(fmu.enter_init(), OK);
        }
        Phase::StepComplete => {
            fmu.init(0.0, None);
            fmu.set_inputs([10.78, 0.01, -0.02, 0.03]);
            fmu.step_ok(0.0, H);
        }
    }
    fmu.clear_logs();
    fmu
}

/// Bring an instance from `phase` to StepComplete and check that a valid step works.
fn valid_step_after(fmu: &Fmu, phase: Phase) {
    match phase {
        Phase::Instantiated => fmu.init(0.0, None),
        Phase::InitializationMode => assert_eq!(fmu.exit_init(), OK, "{:?}", fmu.logs()),
        Phase::StepComplete => {}
    }
    step_still_works(fmu, H);
    assert!(fmu.errors().is_empty(), "{:?}", fmu.logs());
}

/// Run `call` on a fresh instance in `phase`; it must be rejected with a message containing
/// every needle, change nothing, and a valid step must work afterwards.
#[track_caller]
fn expect_rejected(phase: Phase, what: &str, needles: &[&str], call: impl FnOnce(&Fmu) -> i32) {
    let fmu = fmu_in(phase);
    let before = fmu.snapshot();
    let status = call(&fmu);
    fmu.assert_rejected(&format!("{what} in {phase:?}"), status, needles, &before);
    valid_step_after(&fmu, phase);
}

// ---------------------------------------------------------------------------------------------
// fmi2Instantiate
// ---------------------------------------------------------------------------------------------

/// Instantiate with the recording logger; the component must be NULL and exactly one error
/// containing `needle` logged.
#[track_caller]
fn instantiate_fails(name: Option<&str>, fmu_type: i32, guid: Option<&str>, needle: &str) {
    let sink = Box::new(LogSink::default());
    let cb = callbacks_for(&sink);
    let c = instantiate_raw(name, fmu_type, guid, None, &cb, false);
    assert!(c.is_null(), "fmi2Instantiate({name:?}, {fmu_type}, {guid:?}) must fail");
    let logs = sink.entries();
    assert_eq!(logs.len(), 1, "{logs:?}");
    assert_eq!(logs[0].status, ERROR);
    assert_eq!(logs[0].category, "logStatusError");
    assert!(logs[0].message.starts_with("fmi2Instantiate: "), "{logs:?}");
    assert!(logs[0].message.contains(needle), "{:?} does not contain {needle:?}", logs[0].message);
}

#[test]
fn instantiate_rejects_wrong_guid() {
    instantiate_fails(
        Some("p"),
        1,
        Some("{00000000-0000-0000-0000-000000000000}"),
        "unknown GUID {00000000-0000-0000-0000-000000000000}",
    );
    instantiate_fails(Some("p"), 1, Some(""), "unknown GUID");
    // One character off.
    let mut g: Vec<char> = GUID.chars().collect();
    g[1] = if g[1] == 'a' { 'b' } else { 'a' };
    let g: String = g.into_iter().collect();
    instantiate_fails(Some("p"), 1, Some(&g), "unknown GUID");
    // The message names the GUIDs the library serves.
    instantiate_fails(Some("p"), 1, Some("nope"), GUID);
}

#[test]
fn instantiate_rejects_null_guid() {
    instantiate_fails(Some("p"), 1, None, "fmuGUID is NULL");
}

#[test]
fn instantiate_rejects_null_instance_name() {
    instantiate_fails(None, 1, Some(GUID), "instanceName is NULL");
}

#[test]
fn instantiate_rejects_model_exchange_and_other_types() {
    instantiate_fails(Some("p"), 0, Some(GUID), "Model Exchange");
    instantiate_fails(Some("p"), 2, Some(GUID), "fmuType = 2");
    instantiate_fails(Some("p"), -1, Some(GUID), "fmuType = -1");
}

#[test]
fn instantiate_rejects_null_callbacks_and_null_logger() {
    let c = instantiate_raw(Some("p"), 1, Some(GUID), None, ptr::null(), false);
    assert!(c.is_null(), "NULL callbacks must fail");
    let sink = Box::new(LogSink::default());
    let mut cb = callbacks_for(&sink);
    cb.logger = None;
    let c = instantiate_raw(Some("p"), 1, Some(GUID), None, &cb, true);
    assert!(c.is_null(), "a NULL logger must fail");
    assert!(sink.entries().is_empty());
}

#[test]
fn instantiate_works_with_null_or_given_resource_location() {
    for res in [None, Some("file:///tmp/QuadrotorPlant/resources")] {
        for logging in [false, true] {
            let sink = Box::new(LogSink::default());
            let cb = callbacks_for(&sink);
            let c = instantiate_raw(Some("p"), 1, Some(GUID), res, &cb, logging);
            assert!(!c.is_null(), "{:?}", sink.entries());
            assert!(sink.entries().iter().all(|e| e.status == OK), "{:?}", sink.entries());
            // SAFETY: a live component, freed once.
            unsafe { f::fmi2FreeInstance(c) };
        }
    }
    // Freeing NULL is harmless.
    // SAFETY: NULL is accepted.
    unsafe { f::fmi2FreeInstance(ptr::null_mut()) };
}

// ---------------------------------------------------------------------------------------------
// Get / Set
// ---------------------------------------------------------------------------------------------

#[test]
fn unknown_value_references_are_rejected_for_every_type() {
    let n = VARIABLES.len() as u32;
    for bad in [n, 999, u32::MAX] {
        let needle = format!("unknown value reference {bad}");
        for phase in PHASES {
            expect_rejected(phase, "fmi2SetReal", &["fmi2SetReal", &needle], |f| f.set_real(&[bad], &[1.0]));
            // A mixed call is refused as a whole: U1 must not change.
            expect_rejected(phase, "fmi2SetReal mixed", &["fmi2SetReal", &needle], |f| {
                f.set_real(&[vr::U1, bad], &[5.0, 1.0])
            });
            expect_rejected(phase, "fmi2SetInteger", &["fmi2SetInteger", &needle], |f| f.set_integer(&[bad], &[1]));
            expect_rejected(phase, "fmi2SetBoolean", &["fmi2SetBoolean", &needle], |f| f.set_boolean(&[bad], &[1]));
            expect_rejected(phase, "fmi2SetString", &["fmi2SetString", &needle], |f| f.set_string(&[bad], &["a"]));
            if phase == Phase::Instantiated {
                continue; // fmi2GetXXX is not allowed before initialization
            }
            expect_rejected(phase, "fmi2GetReal", &["fmi2GetReal", &needle], |f| f.get_real(&[bad]).0);
            expect_rejected(phase, "fmi2GetReal mixed", &["fmi2GetReal", &needle], |f| f.get_real(&[vr::z, bad]).0);
            expect_rejected(phase, "fmi2GetInteger", &["fmi2GetInteger", &needle], |f| f.get_integer(&[bad]).0);
            expect_rejected(phase, "fmi2GetBoolean", &["fmi2GetBoolean", &needle], |f| f.get_boolean(&[bad]).0);
            expect_rejected(phase, "fmi2GetString", &["fmi2GetString", &needle], |f| f.get_string(&[bad]));
        }
    }
}

#[test]
fn wrong_type_access_is_rejected() {
    for phase in PHASES {
        expect_rejected(phase, "SetInteger on U1", &["fmi2SetInteger", "U1", "Real"], |f| {
            f.set_integer(&[vr::U1], &[1])
        });
        expect_rejected(phase, "SetBoolean on m", &["fmi2SetBoolean", "m", "Real"], |f| f.set_boolean(&[vr::m], &[1]));
        expect_rejected(phase, "SetString on U1", &["fmi2SetString", &format!("value reference {}", vr::U1)], |f| {
            f.set_string(&[vr::U1], &["1.0"])
        });
        if phase == Phase::Instantiated {
            continue;
        }
        expect_rejected(
            phase,
            "GetInteger on z",
            &["fmi2GetInteger", "z", &format!("value reference {}", vr::z), "Real"],
            |f| f.get_integer(&[vr::z]).0,
        );
        expect_rejected(phase, "GetBoolean on z", &["fmi2GetBoolean", "z", "Real"], |f| f.get_boolean(&[vr::z]).0);
        expect_rejected(phase, "GetString on z", &["fmi2GetString", &format!("value reference {}", vr::z)], |f| {
            f.get_string(&[vr::z])
        });
    }
}

#[test]
fn non_finite_values_are_rejected_naming_variable_and_value() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let shown = format!("{v}"); // "NaN", "inf", "-inf"
        for phase in PHASES {
            // An input, in every phase.
            let n = format!("U1 = {shown}");
            expect_rejected(phase, "U1", &["fmi2SetReal", &n, "finite"], |f| f.set_real(&[vr::U1], &[v]));
            if phase == Phase::StepComplete {
                continue; // parameters are fixed after initialization (tested below)
            }
            for (name, r) in [("m", vr::m), ("Ix", vr::Ix), ("max_step", vr::max_step), ("g", vr::g)] {
                let n = format!("{name} = {shown}");
                expect_rejected(phase, name, &["fmi2SetReal", &n, "finite"], |f| f.set_real(&[r], &[v]));
            }
            // A state start value (initial="exact" output).
            let n = format!("phi = {shown}");
            expect_rejected(phase, "phi", &["fmi2SetReal", &n, "finite"], |f| f.set_real(&[vr::phi], &[v]));
        }
    }
    // The literal spelling of NaN in the message.
    expect_rejected(Phase::StepComplete, "U2 NaN", &["variable U2 = NaN"], |f| f.set_real(&[vr::U2], &[f64::NAN]));
}

#[test]
fn non_positive_parameters_are_rejected() {
    let params = [
        ("m", vr::m),
        ("l", vr::l),
        ("Ix", vr::Ix),
        ("Iy", vr::Iy),
        ("Iz", vr::Iz),
        ("g", vr::g),
        ("d", vr::d),
        ("k", vr::k),
        ("max_step", vr::max_step),
    ];
    for phase in [Phase::Instantiated, Phase::InitializationMode] {
        for (name, r) in params {
            for v in [0.0, -0.0, -1.0, -1e-300, f64::MIN] {
                let n = format!("{name} = {v}");
                expect_rejected(phase, name, &["fmi2SetReal", &n, "must be > 0"], |f| f.set_real(&[r], &[v]));
            }
        }
        // A multi-value call with one bad value changes nothing (m stays 1.1).
        expect_rejected(phase, "m ok + Ix bad", &["Ix = 0"], |f| f.set_real(&[vr::m, vr::Ix], &[2.0, 0.0]));
    }
    // Positive control: a positive value is accepted and used.
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[vr::m, vr::Ix, vr::max_step], &[2.0, 0.5, 1e-4]), OK);
    fmu.init(0.0, None);
    assert_eq!(fmu.get_real(&[vr::m, vr::Ix, vr::max_step]).1, vec![2.0, 0.5, 1e-4]);
}

/// A set call on an instance, returning its status.
type Setter = Box<dyn FnOnce(&Fmu) -> i32>;

#[test]
fn parameters_cannot_be_set_after_initialization() {
    for info in VARIABLES.iter().filter(|v| format!("{:?}", v.causality) == "Parameter") {
        let needle = format!("variable {} ", info.name);
        // A value within the declared range of each type, so that only the state refuses it.
        let (call, set): (&str, Setter) = match info.ty {
            VarType::Real => ("fmi2SetReal", Box::new(|f| f.set_real(&[info.vr], &[2.5]))),
            VarType::Integer => {
                ("fmi2SetInteger", Box::new(|f| f.set_integer(&[info.vr], &[info.min.max(1.0) as i32])))
            }
            VarType::Boolean => ("fmi2SetBoolean", Box::new(|f| f.set_boolean(&[info.vr], &[1]))),
        };
        expect_rejected(Phase::StepComplete, info.name, &[call, &needle, "cannot be set in state StepComplete"], set);
    }
    // And not in Terminated either (there the state machine refuses fmi2SetReal as a whole).
    let fmu = fmu_in(Phase::StepComplete);
    assert_eq!(fmu.terminate(), OK);
    let before = fmu.snapshot();
    let s = fmu.set_real(&[vr::m], &[2.0]);
    fmu.assert_rejected("m in Terminated", s, &["fmi2SetReal: not allowed in state Terminated"], &before);
}

#[test]
fn outputs_cannot_be_set_in_step_complete() {
    for r in OUTPUTS {
        let name = VARIABLES[r as usize].name;
        let needle = format!("variable {name} ");
        expect_rejected(
            Phase::StepComplete,
            name,
            &["fmi2SetReal", &needle, "Output", "cannot be set in state StepComplete"],
            |f| f.set_real(&[r], &[0.5]),
        );
    }
    // Positive control: the initial="exact" outputs are start values before/during initialization.
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&[vr::z], &[5.0]), OK);
    assert_eq!(fmu.setup(None, 0.0, None), OK);
    assert_eq!(fmu.enter_init(), OK);
    assert_eq!(fmu.set_real(&[vr::x], &[-2.0]), OK);
    assert_eq!(fmu.exit_init(), OK);
    assert_eq!(fmu.get_real(&[vr::x, vr::z]).1, vec![-2.0, 5.0]);
}

#[test]
fn null_pointers_with_nonzero_count_are_rejected() {
    let vrs = [vr::U1];
    let a = CString::new("a").unwrap();
    let cstrs = [a.as_ptr()];
    let nv: *const u32 = ptr::null();
    for phase in [Phase::InitializationMode, Phase::StepComplete] {
        type Call<'a> = Box<dyn Fn(&Fmu) -> i32 + 'a>;
        // SAFETY (every closure): the non-NULL pointers are valid for one element; the NULL
        // ones must be rejected by the FMU before any access.
        let calls: Vec<(&str, Call)> = vec![
            ("fmi2GetReal", Box::new(|f| unsafe { f::fmi2GetReal(f.c, nv, 1, [0.0f64].as_mut_ptr()) })),
            ("fmi2GetReal", Box::new(|f| unsafe { f::fmi2GetReal(f.c, vrs.as_ptr(), 1, ptr::null_mut()) })),
            ("fmi2SetReal", Box::new(|f| unsafe { f::fmi2SetReal(f.c, nv, 1, [1.0f64].as_ptr()) })),
            ("fmi2SetReal", Box::new(|f| unsafe { f::fmi2SetReal(f.c, vrs.as_ptr(), 1, ptr::null()) })),
            ("fmi2GetInteger", Box::new(|f| unsafe { f::fmi2GetInteger(f.c, nv, 1, [0i32].as_mut_ptr()) })),
            ("fmi2GetInteger", Box::new(|f| unsafe { f::fmi2GetInteger(f.c, vrs.as_ptr(), 1, ptr::null_mut()) })),
            ("fmi2SetInteger", Box::new(|f| unsafe { f::fmi2SetInteger(f.c, nv, 1, [1i32].as_ptr()) })),
            ("fmi2SetInteger", Box::new(|f| unsafe { f::fmi2SetInteger(f.c, vrs.as_ptr(), 1, ptr::null()) })),
            ("fmi2GetBoolean", Box::new(|f| unsafe { f::fmi2GetBoolean(f.c, nv, 1, [0i32].as_mut_ptr()) })),
            ("fmi2GetBoolean", Box::new(|f| unsafe { f::fmi2GetBoolean(f.c, vrs.as_ptr(), 1, ptr::null_mut()) })),
            ("fmi2SetBoolean", Box::new(|f| unsafe { f::fmi2SetBoolean(f.c, nv, 1, [1i32].as_ptr()) })),
            ("fmi2SetBoolean", Box::new(|f| unsafe { f::fmi2SetBoolean(f.c, vrs.as_ptr(), 1, ptr::null()) })),
            (
                "fmi2GetString",
                Box::new(|f| unsafe { f::fmi2GetString(f.c, nv, 1, [ptr::null::<c_char>()].as_mut_ptr()) }),
            ),
            ("fmi2GetString", Box::new(|f| unsafe { f::fmi2GetString(f.c, vrs.as_ptr(), 1, ptr::null_mut()) })),
            ("fmi2SetString", Box::new(|f| unsafe { f::fmi2SetString(f.c, nv, 1, cstrs.as_ptr()) })),
            ("fmi2SetString", Box::new(|f| unsafe { f::fmi2SetString(f.c, vrs.as_ptr(), 1, ptr::null()) })),
        ];
        for (name, call) in &calls {
            let needle = format!("{name}: argument vr or value is NULL");
            expect_rejected(phase, name, &[&needle], |f| call(f));
        }
        // nvr = 0 with NULL pointers is a valid no-op.
        let fmu = fmu_in(phase);
        let before = fmu.snapshot();
        // SAFETY: nvr = 0: the pointers are not accessed.
        unsafe {
            assert_eq!(f::fmi2GetReal(fmu.c, nv, 0, ptr::null_mut()), OK);
            assert_eq!(f::fmi2SetReal(fmu.c, nv, 0, ptr::null()), OK);
            assert_eq!(f::fmi2GetInteger(fmu.c, nv, 0, ptr::null_mut()), OK);
            assert_eq!(f::fmi2SetInteger(fmu.c, nv, 0, ptr::null()), OK);
            assert_eq!(f::fmi2GetBoolean(fmu.c, nv, 0, ptr::null_mut()), OK);
            assert_eq!(f::fmi2SetBoolean(fmu.c, nv, 0, ptr::null()), OK);
            assert_eq!(f::fmi2GetString(fmu.c, nv, 0, ptr::null_mut()), OK);
            assert_eq!(f::fmi2SetString(fmu.c, nv, 0, ptr::null()), OK);
        }
        assert!(fmu.logs().is_empty(), "{:?}", fmu.logs());
        assert!(fmu.snapshot() == before);
    }
}

#[test]
fn debug_logging_rejects_unknown_category_and_null_array() {
    expect_rejected(
        Phase::StepComplete,
        "unknown category",
        &["fmi2SetDebugLogging", "unknown log category 'logBogus'"],
        |f| f.set_debug_logging(true, &["logAll", "logBogus"]),
    );
    expect_rejected(Phase::Instantiated, "NULL categories", &["fmi2SetDebugLogging", "NULL"], |f| unsafe {
        // SAFETY: NULL with a non-zero count must be rejected before any access.
        f::fmi2SetDebugLogging(f.c, 1, 2, ptr::null())
    });
    // Debug logging on: Ok-status messages reach the logger (category logAll).
    let fmu = Fmu::new();
    assert_eq!(fmu.set_debug_logging(true, &[]), OK);
    assert_eq!(fmu.setup(None, 0.0, None), OK);
    assert!(fmu.logs().iter().any(|e| e.status == OK && e.category == "logAll"), "{:?}", fmu.logs());
}

// ---------------------------------------------------------------------------------------------
// fmi2SetupExperiment / fmi2DoStep
// ---------------------------------------------------------------------------------------------

#[test]
fn setup_experiment_rejects_bad_times_and_tolerance() {
    let p = Phase::Instantiated;
    expect_rejected(p, "start NaN", &["fmi2SetupExperiment", "startTime = NaN"], |f| f.setup(None, f64::NAN, None));
    expect_rejected(p, "start inf", &["fmi2SetupExperiment", "startTime = inf"], |f| {
        f.setup(None, f64::INFINITY, None)
    });
    expect_rejected(p, "stop < start", &["fmi2SetupExperiment", "stopTime = 1"], |f| f.setup(None, 2.0, Some(1.0)));
    expect_rejected(p, "stop NaN", &["fmi2SetupExperiment", "stopTime = NaN"], |f| f.setup(None, 0.0, Some(f64::NAN)));
    expect_rejected(p, "tol 0", &["fmi2SetupExperiment", "tolerance = 0"], |f| f.setup(Some(0.0), 0.0, None));
    expect_rejected(p, "tol -1", &["fmi2SetupExperiment", "tolerance = -1"], |f| f.setup(Some(-1.0), 0.0, None));
    // Undefined tolerance/stop values are ignored, whatever they hold.
    let fmu = Fmu::new();
    assert_eq!(f::fmi2SetupExperiment(fmu.c, 0, f64::NAN, 0.0, 0, f64::NAN), OK);
}

#[test]
fn do_step_rejects_bad_step_sizes() {
    for h in [0.0, -0.0, -1e-3, -f64::MIN_POSITIVE, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let needle = format!("communicationStepSize = {h}");
        expect_rejected(Phase::StepComplete, "bad h", &["fmi2DoStep", &needle, "finite and > 0"], |f| f.do_step(H, h));
    }
}

#[test]
fn do_step_rejects_a_mismatching_communication_point() {
    // The FMU's time is 1e-3 after one step.
    for t in [0.0, 2e-3, 1e-3 + 1e-6, 1e-3 - 1e-6, -1.0, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let needle = format!("currentCommunicationPoint = {t}");
        expect_rejected(
            Phase::StepComplete,
            "bad t",
            &["fmi2DoStep", &needle, "does not match the FMU's time 0.001"],
            |f| f.do_step(t, H),
        );
    }
    // Within rounding of the FMU's time: accepted.
    let fmu = fmu_in(Phase::StepComplete);
    fmu.step_ok(1e-3 + 1e-15, H);
}

#[test]
fn do_step_rejects_a_step_beyond_the_stop_time() {
    let fmu = Fmu::new();
    fmu.init(0.0, Some(0.0105));
    // One big step across stopTime.
    let before = fmu.snapshot();
    let s = fmu.do_step(0.0, 0.02);
    fmu.assert_rejected("step to 0.02", s, &["fmi2DoStep", "passes the stopTime 0.0105"], &before);
    // Ten valid steps, host-accumulated time.
    let mut t = 0.0;
    for _ in 0..10 {
        fmu.step_ok(t, H);
        t += H;
    }
    let before = fmu.snapshot();
    let s = fmu.do_step(t, H);
    fmu.assert_rejected("11th step", s, &["fmi2DoStep", "passes the stopTime"], &before);
    // The remaining half step, landing on stopTime, is valid.
    fmu.step_ok(t, 5e-4);
    assert!((fmu.time() - 0.0105).abs() < 1e-15);
    // stopTime not defined: no limit.
    let fmu = Fmu::new();
    assert_eq!(f::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 1e-3), OK);
    assert_eq!(fmu.enter_init(), OK);
    assert_eq!(fmu.exit_init(), OK);
    fmu.step_ok(0.0, 0.5);
}

#[test]
fn status_queries_reject_bad_kind_and_null_value() {
    expect_rejected(Phase::StepComplete, "kind 99", &["fmi2GetRealStatus", "unknown fmi2StatusKind 99"], |f| {
        f.real_status(99).0
    });
    expect_rejected(Phase::StepComplete, "real status of a Boolean kind", &["fmi2GetRealStatus"], |f| {
        f.real_status(TERMINATED_KIND).0
    });
    expect_rejected(Phase::StepComplete, "NULL value", &["fmi2GetRealStatus", "argument value is NULL"], |f| unsafe {
        // SAFETY: NULL must be rejected before any write.
        f::fmi2GetRealStatus(f.c, LAST_SUCCESSFUL_TIME, ptr::null_mut())
    });
    expect_rejected(
        Phase::StepComplete,
        "NULL bool value",
        &["fmi2GetBooleanStatus", "argument value is NULL"],
        |f| unsafe {
            // SAFETY: as above.
            f::fmi2GetBooleanStatus(f.c, TERMINATED_KIND, ptr::null_mut())
        },
    );
    let fmu = fmu_in(Phase::StepComplete);
    let mut b = -1;
    // SAFETY: `b` is writable.
    assert_eq!(unsafe { f::fmi2GetBooleanStatus(fmu.c, TERMINATED_KIND, &mut b) }, OK);
    assert_eq!(b, 0, "fmi2Terminated status: the slave does not ask to terminate");
}

#[test]
fn null_component_is_rejected_without_crashing() {
    let c: fmi2Component = ptr::null_mut();
    let mut v = 0.0;
    assert_eq!(f::fmi2DoStep(c, 0.0, H, 1), ERROR);
    assert_eq!(f::fmi2Terminate(c), ERROR);
    assert_eq!(f::fmi2Reset(c), ERROR);
    assert_eq!(f::fmi2EnterInitializationMode(c), ERROR);
    // SAFETY: NULL component must be rejected before any access.
    assert_eq!(unsafe { f::fmi2GetReal(c, [0u32].as_ptr(), 1, &mut v) }, ERROR);
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

#[test]
fn fmu_state_functions_reject_null_pointers() {
    let p = Phase::StepComplete;
    expect_rejected(p, "GetFMUstate(NULL)", &["fmi2GetFMUstate: argument FMUstate is NULL"], |f| unsafe {
        // SAFETY: NULL must be rejected before any write.
        f::fmi2GetFMUstate(f.c, ptr::null_mut())
    });
    expect_rejected(p, "SetFMUstate(NULL)", &["fmi2SetFMUstate: argument FMUstate"], |f| f.set_state(ptr::null_mut()));
    expect_rejected(
        p,
        "SerializedFMUstateSize(NULL state)",
        &["fmi2SerializedFMUstateSize: argument FMUstate is NULL"],
        |f| {
            let (s, n) = f.state_size(ptr::null_mut());
            assert_eq!(n, usize::MAX, "size written on error");
            s
        },
    );
    expect_rejected(
        p,
        "SerializedFMUstateSize(NULL size)",
        &["fmi2SerializedFMUstateSize: argument size is NULL"],
        |f| {
            let mut st: fmi2FMUstate = ptr::null_mut();
            assert_eq!(f.get_state(&mut st), OK);
            // SAFETY: a live state; NULL size must be rejected before any write.
            let s = unsafe { f::fmi2SerializedFMUstateSize(f.c, st, ptr::null_mut()) };
            let _ = f.free_state(&mut st);
            s
        },
    );
    expect_rejected(p, "SerializeFMUstate(NULL state)", &["fmi2SerializeFMUstate: argument FMUstate is NULL"], |f| {
        let mut buf = vec![0xA5u8; 4096];
        let s = f.serialize_into(ptr::null_mut(), &mut buf);
        assert!(buf.iter().all(|b| *b == 0xA5));
        s
    });
    expect_rejected(
        p,
        "SerializeFMUstate(NULL buffer)",
        &["fmi2SerializeFMUstate: argument serializedState is NULL"],
        |f| {
            let mut st: fmi2FMUstate = ptr::null_mut();
            assert_eq!(f.get_state(&mut st), OK);
            let (_, n) = f.state_size(st);
            // SAFETY: a live state; the NULL buffer must be rejected before any write.
            let s = unsafe { f::fmi2SerializeFMUstate(f.c, st, ptr::null_mut(), n) };
            let _ = f.free_state(&mut st);
            s
        },
    );
    expect_rejected(
        p,
        "DeSerializeFMUstate(NULL bytes)",
        &["fmi2DeSerializeFMUstate: argument serializedState is NULL"],
        |f| {
            let mut st: fmi2FMUstate = ptr::null_mut();
            // SAFETY: NULL bytes with a non-zero size must be rejected before any read.
            let s = unsafe { f::fmi2DeSerializeFMUstate(f.c, ptr::null(), 100, &mut st) };
            assert!(st.is_null());
            s
        },
    );
    expect_rejected(
        p,
        "DeSerializeFMUstate(NULL slot)",
        &["fmi2DeSerializeFMUstate: argument FMUstate is NULL"],
        |f| {
            let bytes = f.snapshot();
            // SAFETY: valid bytes; the NULL slot must be rejected before any write.
            unsafe { f::fmi2DeSerializeFMUstate(f.c, bytes.as_ptr() as *const c_char, bytes.len(), ptr::null_mut()) }
        },
    );
    // fmi2FreeFMUstate with a NULL pointer, or a pointer to NULL, is ignored (FMI 2.0 §2.1.8).
    let fmu = fmu_in(p);
    let before = fmu.snapshot();
    // SAFETY: NULL is accepted.
    assert_eq!(unsafe { f::fmi2FreeFMUstate(fmu.c, ptr::null_mut()) }, OK);
    let mut null_state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(fmu.free_state(&mut null_state), OK);
    assert!(fmu.logs().is_empty());
    assert!(fmu.snapshot() == before);
    step_still_works(&fmu, H);
}

#[test]
fn serialize_into_a_too_small_buffer_is_rejected() {
    let fmu = fmu_in(Phase::StepComplete);
    let mut st: fmi2FMUstate = ptr::null_mut();
    assert_eq!(fmu.get_state(&mut st), OK);
    let good = fmu.serialize_state(st);
    let len = good.len();
    let before = fmu.snapshot();
    for size in [0, 1, len / 2, len - 1] {
        let mut buf = vec![0xA5u8; len + 16];
        let s = fmu.serialize_into(st, &mut buf[..size]);
        let needle = format!("buffer of {size} bytes is too small, {len} needed");
        fmu.assert_rejected(&format!("size {size}"), s, &["fmi2SerializeFMUstate", &needle], &before);
        assert!(buf.iter().all(|b| *b == 0xA5), "size {size}: buffer written");
    }
    // Exactly the size, and larger: fine; bytes beyond the state are untouched.
    let mut buf = vec![0xA5u8; len + 16];
    assert_eq!(fmu.serialize_into(st, &mut buf[..len]), OK);
    assert_eq!(&buf[..len], &good[..]);
    let mut buf = vec![0xA5u8; len + 16];
    assert_eq!(fmu.serialize_into(st, &mut buf), OK);
    assert_eq!(&buf[..len], &good[..]);
    assert!(buf[len..].iter().all(|b| *b == 0xA5));
    assert_eq!(fmu.free_state(&mut st), OK);
    step_still_works(&fmu, H);
}

/// Field offsets of the serialized FMU-state format (version 2), as the tests understand it:
/// "QFMU", u16 version, u16 GUID length, GUID, u8 state, u8 flags, f64 start, f64 anchor,
/// u64 n, f64 h, f64 stop, u32 count, the variables in value-reference order (Real f64,
/// Integer i32, Boolean u8), ceil(count/8) bytes of host-set bits, u32 n_internal,
/// n_internal f64, "END1"; little endian.
struct Layout {
    state: usize,
    flags: usize,
    start: usize,
    anchor: usize,
    n: usize,
    h: usize,
    stop: usize,
    count: usize,
    /// (name, offset, type) per variable.
    vars: Vec<(&'static str, usize, VarType)>,
    /// The first byte of the host-set bits.
    host_set: usize,
    n_internal: usize,
    end: usize,
}

fn layout(bytes: &[u8]) -> Layout {
    assert_eq!(&bytes[..4], b"QFMU");
    assert_eq!(u16::from_le_bytes([bytes[4], bytes[5]]), 2, "format version");
    let glen = u16::from_le_bytes([bytes[6], bytes[7]]) as usize;
    assert_eq!(&bytes[8..8 + glen], GUID.as_bytes());
    let o = 8 + glen;
    let count = o + 42;
    assert_eq!(u32::from_le_bytes(bytes[count..count + 4].try_into().unwrap()) as usize, VARIABLES.len());
    let mut p = count + 4;
    let mut vars = Vec::new();
    for v in VARIABLES.iter() {
        vars.push((v.name, p, v.ty));
        p += match v.ty {
            VarType::Real => 8,
            VarType::Integer => 4,
            VarType::Boolean => 1,
        };
    }
    let host_set = p;
    p += VARIABLES.len().div_ceil(8);
    let n_internal = p;
    let ni = u32::from_le_bytes(bytes[p..p + 4].try_into().unwrap()) as usize;
    let end = p + 4 + 8 * ni;
    assert_eq!(&bytes[end..], b"END1");
    Layout {
        state: o,
        flags: o + 1,
        start: o + 2,
        anchor: o + 10,
        n: o + 18,
        h: o + 26,
        stop: o + 34,
        count,
        vars,
        host_set,
        n_internal,
        end,
    }
}

fn with_f64(bytes: &[u8], at: usize, v: f64) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
    b
}

fn with_guid(bytes: &[u8], guid: &[u8]) -> Vec<u8> {
    let glen = u16::from_le_bytes([bytes[6], bytes[7]]) as usize;
    let mut b = bytes[..6].to_vec();
    b.extend_from_slice(&(guid.len() as u16).to_le_bytes());
    b.extend_from_slice(guid);
    b.extend_from_slice(&bytes[8 + glen..]);
    b
}

/// Every malformed byte string must be refused by fmi2DeSerializeFMUstate, both into a NULL
/// slot and into an existing state (which must keep its content), changing nothing.
#[test]
fn deserialize_rejects_malformed_bytes() {
    let fmu = fmu_in(Phase::StepComplete);
    // An existing FMU state, taken at t = 1 ms, before two more steps.
    let mut existing: fmi2FMUstate = ptr::null_mut();
    assert_eq!(fmu.get_state(&mut existing), OK);
    let existing_bytes = fmu.serialize_state(existing);
    fmu.step_ok(1e-3, H);
    fmu.step_ok(2e-3, H);
    let good = fmu.snapshot();
    assert!(good != existing_bytes);
    let lay = layout(&good);
    let len = good.len();

    let mut cases: Vec<(String, Vec<u8>, Vec<String>)> = Vec::new();
    let mut add = |what: String, b: Vec<u8>, needles: &[&str]| {
        cases.push((what, b, needles.iter().map(|s| s.to_string()).collect()))
    };

    for n in 0..len {
        add(format!("truncated to {n} bytes"), good[..n].to_vec(), &["truncated"]);
    }
    add("one trailing byte".into(), [&good[..], &[0u8]].concat(), &["1 trailing bytes"]);
    add("8 trailing bytes".into(), [&good[..], &[0u8; 8]].concat(), &["8 trailing bytes"]);
    for i in 0..4 {
        let mut b = good.clone();
        b[i] ^= 0xff;
        add(format!("magic byte {i} flipped"), b, &["bad magic"]);
    }
    for v in [0u16, 1, 3, 0xffff] {
        let mut b = good.clone();
        b[4..6].copy_from_slice(&v.to_le_bytes());
        add(format!("version {v}"), b, &[&format!("format version {v} is not supported")]);
    }
    // Another model's GUID: one character changed, empty, every other model the library serves.
    let mut g = GUID.as_bytes().to_vec();
    g[1] = if g[1] == b'a' { b'b' } else { b'a' };
    add("GUID with one character changed".into(), with_guid(&good, &g), &["belongs to another model"]);
    add("empty GUID".into(), with_guid(&good, b""), &["belongs to another model"]);
    add(
        "foreign GUID".into(),
        with_guid(&good, b"{deadbeef-0000-0000-0000-000000000000}"),
        &["belongs to another model", "deadbeef"],
    );
    for kind in quadrotor_fmu::fmus::REGISTRY.iter().filter(|k| k.guid != GUID) {
        add(
            format!("GUID of {}", kind.model_name),
            with_guid(&good, kind.guid.as_bytes()),
            &["belongs to another model", kind.guid],
        );
    }
    let mut b = good.clone();
    b[6..8].copy_from_slice(&u16::MAX.to_le_bytes());
    add("GUID length beyond the end".into(), b, &["truncated"]);
    for (code, needle) in [
        (0u8, "invalid FMI state code 0"),
        (4, "cannot be restored"),
        (9, "cannot be restored"),
        (10, "invalid FMI state code 10"),
        (255, "invalid FMI state code 255"),
    ] {
        let mut b = good.clone();
        b[lay.state] = code;
        add(format!("state code {code}"), b, &[needle]);
    }
    for flags in [0x10u8, 0x80, 0xff] {
        let mut b = good.clone();
        b[lay.flags] = flags;
        add(format!("flags {flags:#x}"), b, &["invalid flags"]);
    }
    // "Configured" flag cleared in a StepComplete state (and, to match, no internal values).
    let mut b = good.clone();
    b[lay.flags] &= !4;
    b[lay.n_internal..lay.n_internal + 4].copy_from_slice(&0u32.to_le_bytes());
    b.drain(lay.n_internal + 4..lay.end);
    add("StepComplete state without a configured model".into(), b, &["has no configured model"]);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (name, at) in
            [("start time", lay.start), ("time anchor", lay.anchor), ("step size", lay.h), ("stop time", lay.stop)]
        {
            add(format!("{name} = {bad}"), with_f64(&good, at, bad), &[name, "not finite"]);
        }
        for (name, at, _) in lay.vars.iter().filter(|v| v.2 == VarType::Real) {
            add(
                format!("variable {name} = {bad}"),
                with_f64(&good, *at, bad),
                &[&format!("variable {name} = {bad}"), "not finite"],
            );
        }
    }
    // A NaN with a payload, and a signalling NaN.
    for bits in [0x7ff8_0000_dead_beefu64, 0x7ff0_0000_0000_0001, 0xfff8_0000_0000_0000] {
        let at = lay.vars[2].1; // z
        add(format!("z = NaN bits {bits:#x}"), with_f64(&good, at, f64::from_bits(bits)), &["variable z = NaN"]);
    }
    add("negative step size".into(), with_f64(&good, lay.h, -1e-3), &["step size", "negative"]);
    // A finite anchor and step whose time overflows.
    let mut b = with_f64(&good, lay.anchor, f64::MAX);
    b[lay.n..lay.n + 8].copy_from_slice(&(i64::MAX as u64).to_le_bytes());
    add("time overflows".into(), with_f64(&b, lay.h, f64::MAX), &["time is not finite"]);
    // A step count above the clock's range (it re-anchors before reaching one).
    for n in [i64::MAX as u64 + 1, u64::MAX] {
        let mut b = good.clone();
        b[lay.n..lay.n + 8].copy_from_slice(&n.to_le_bytes());
        add(format!("step count {n}"), b, &[&format!("step count {n} is out of range")]);
    }
    for count in [0u32, VARIABLES.len() as u32 - 1, VARIABLES.len() as u32 + 1, u32::MAX] {
        let mut b = good.clone();
        b[lay.count..lay.count + 4].copy_from_slice(&count.to_le_bytes());
        add(format!("variable count {count}"), b, &[&format!("holds {count} variables")]);
    }
    // Parameters that fmi2SetReal would refuse.
    let param_at = |name: &str| lay.vars.iter().find(|v| v.0 == name).unwrap().1;
    for (name, v) in [("m", 0.0), ("m", -1.1), ("Ix", 0.0), ("max_step", -1e-3), ("g", -9.8)] {
        add(format!("{name} = {v}"), with_f64(&good, param_at(name), v), &[&format!("{name} = {v}"), "must be > 0"]);
    }
    let mut b = good.clone();
    b[lay.n_internal..lay.n_internal + 4].copy_from_slice(&1u32.to_le_bytes());
    add("one internal value too many".into(), b, &["internal values"]);
    let mut b = good.clone();
    b[lay.end..].copy_from_slice(b"END2");
    add("bad end marker".into(), b, &["end marker"]);
    // A host-set bit beyond the declared variables (format version 2).
    let n_vars = VARIABLES.len();
    if !n_vars.is_multiple_of(8) {
        let mut b = good.clone();
        b[lay.host_set + n_vars / 8] |= 1 << (n_vars % 8);
        add("host-set bit beyond the variables".into(), b, &["host-set bit", "is set"]);
    }
    // Random garbage, and random bytes after a valid header.
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for i in 0..300 {
        let n = (rng.next_u64() % 400) as usize;
        let b: Vec<u8> = (0..n).map(|_| rng.byte()).collect();
        add(format!("random garbage #{i} ({n} bytes)"), b, &[]);
    }
    for i in 0..300 {
        let n = (rng.next_u64() % 300) as usize;
        let mut b = good[..lay.state].to_vec();
        b.extend((0..n).map(|_| rng.byte()));
        add(format!("valid header + random tail #{i} ({n} bytes)"), b, &[]);
    }

    let mut failures = Vec::new();
    for (what, bytes, needles) in &cases {
        // Into a NULL slot.
        let mut slot: fmi2FMUstate = ptr::null_mut();
        let s = fmu.deserialize(bytes, &mut slot);
        let logs = fmu.take_logs();
        let msg_ok = logs.len() == 1
            && logs[0].status == ERROR
            && logs[0].message.starts_with("fmi2DeSerializeFMUstate: ")
            && needles.iter().all(|n| logs[0].message.contains(n.as_str()));
        if s != ERROR || !msg_ok || !slot.is_null() {
            failures.push(format!("{what} (NULL slot): status {s}, slot {slot:?}, log {logs:?}, wanted {needles:?}"));
        }
        // Into the existing state: it must keep its pointer and content.
        let mut slot = existing;
        let s = fmu.deserialize(bytes, &mut slot);
        let logs = fmu.take_logs();
        if s != ERROR || logs.len() != 1 || slot != existing {
            failures.push(format!("{what} (existing slot): status {s}, log {logs:?}"));
        }
        if failures.len() > 20 {
            break;
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} malformed inputs not refused properly:\n  {}",
        failures.len(),
        cases.len(),
        failures.join("\n  ")
    );
    assert!(fmu.serialize_state(existing) == existing_bytes, "the existing FMU state changed");
    assert!(fmu.snapshot() == good, "the instance changed");
    step_still_works(&fmu, H);

    // The untouched bytes still deserialize and restore (a 3 ms state onto a 4 ms instance).
    let mut slot = existing;
    assert_eq!(fmu.deserialize(&good, &mut slot), OK, "{:?}", fmu.logs());
    assert_eq!(slot, existing, "deserializing into an existing state reuses it");
    assert_eq!(fmu.set_state(slot), OK);
    assert!(fmu.snapshot() == good);
    assert_eq!(fmu.free_state(&mut existing), OK);
    assert!(existing.is_null());
    step_still_works(&fmu, H);
}

/// Single-byte corruptions anywhere: the FMU may accept some (e.g. a different finite value),
/// but it must never panic (fmi2Fatal), and a refusal changes nothing.
#[test]
fn deserialize_survives_every_single_byte_corruption() {
    let fmu = fmu_in(Phase::StepComplete);
    let good = fmu.snapshot();
    let mut rng = Rng(12345);
    let mut accepted = 0;
    for pos in 0..good.len() {
        for _ in 0..4 {
            let mut b = good.clone();
            b[pos] ^= rng.byte() | 1;
            let mut slot: fmi2FMUstate = ptr::null_mut();
            let s = fmu.deserialize(&b, &mut slot);
            let logs = fmu.take_logs();
            match s {
                ERROR => {
                    assert!(slot.is_null());
                    assert_eq!(logs.len(), 1, "{logs:?}");
                }
                OK => {
                    accepted += 1;
                    assert!(!slot.is_null());
                    assert!(logs.is_empty(), "{logs:?}");
                    // Restoring an accepted state on a scratch instance must work.
                    let scratch = Fmu::new();
                    assert_eq!(scratch.set_state(slot), OK, "byte {pos}: {:?}", scratch.logs());
                    assert_eq!(fmu.free_state(&mut slot), OK);
                }
                other => panic!("byte {pos}: status {other}, {logs:?}"),
            }
        }
    }
    assert!(fmu.snapshot() == good);
    eprintln!("single-byte corruptions accepted as another valid state: {accepted} of {}", 4 * good.len());
    step_still_works(&fmu, H);
}

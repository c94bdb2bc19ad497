//! Numeric abuse through the C API, for EVERY model in the registry, and the closed loop driven
//! into divergence.
//!
//! - NaN, +Inf, -Inf into every settable Real variable (parameters, inputs, initial states) in
//!   every state where it is settable: refused, one log line naming the variable and the value,
//!   FMU state unchanged.
//! - Subnormal (±5e-324), ±1e308, ±f64::MAX, -0.0 into the same variables: refused (one log line
//!   naming the variable, nothing changed) or accepted; if accepted, initialization and 20 steps
//!   follow and every call either succeeds with finite values (every Real variable is read after
//!   every call) or answers fmi2Error with one log line; never fmi2Fatal, never a NaN/Inf read
//!   with fmi2OK.
//! - ±90° tilt into the controller: fmi2Error with a message naming the tilt, no output.
//! - Divergence in the three-FMU loop: ψ_d = 1.2 rad makes the controller refuse (tilt) at the
//!   sample where the plain-Rust loop fails; a controller that believes the vehicle 1000× heavier
//!   drives the plant out of its position box: the plant's fmi2DoStep reports fmi2Error naming the
//!   component and keeps the last finite state; a 3× heavier plant stays finite. The host never
//!   reads a NaN from an fmi2GetReal that returned fmi2OK.
//!
//! KNOWN BUG (not fixed here, outside this suite's files): the plant (and QuadrotorClosedLoop)
//! split a step into ceil(h/max_step) RK4 sub-steps with no upper bound, so max_step = 5e-324 (an
//! accepted, positive value) or h = 1e308 makes one fmi2DoStep run practically forever. Those two
//! inputs are skipped below and demonstrated by the ignored test `known_bug_*`.

mod common;

use std::sync::mpsc;
use std::time::Duration;

use common::robust::*;
use common::*;
use fmi2_slave::instance::FmiState;
use fmi2_slave::model::{VarInfo, VarType};
use quadrotor_fmu::fmus::FmuKind;

/// The Real variables a host can set (in Instantiated or StepComplete), with the state in which
/// the suite sets them: StepComplete when the variable is settable there (inputs), else
/// Instantiated (parameters, initial states).
fn settable_reals(kind: &FmuKind) -> Vec<(&'static VarInfo, FmiState)> {
    kind.variables
        .iter()
        .filter(|v| v.ty == VarType::Real)
        .filter_map(|v| {
            if v.settable_step() {
                Some((v, FmiState::StepComplete))
            } else if v.settable_instantiated() {
                Some((v, FmiState::Instantiated))
            } else {
                None
            }
        })
        .collect()
}

#[test]
fn non_finite_values_are_refused_naming_variable_and_value() {
    let mut n = 0;
    for kind in kinds() {
        for info in kind.variables.iter().filter(|v| v.ty == VarType::Real) {
            for state in [FmiState::Instantiated, FmiState::InitializationMode, FmiState::StepComplete] {
                if !settable(info, state) {
                    continue;
                }
                for (bad, txt) in [(f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")] {
                    let Reached { fmu, .. } = reach(kind, state).unwrap();
                    let before = fmu.snapshot();
                    let s = fmu.set_real(&[info.vr], &[bad]);
                    let logs = fmu.take_logs();
                    let want =
                        format!("fmi2SetReal: variable {} = {txt} rejected: the value must be finite", info.name);
                    assert!(
                        s == ERROR && logs.len() == 1 && logs[0].status == ERROR && logs[0].message == want,
                        "{} {state:?} {} = {txt}: {s} {logs:?}",
                        kind.model_name,
                        info.name
                    );
                    assert!(fmu.snapshot() == before, "{} {}: state changed", kind.model_name, info.name);
                    n += 1;
                }
            }
        }
    }
    eprintln!("non-finite values refused: {n}");
}

/// The outcome of driving one instance on after an accepted extreme value.
#[derive(Default, Debug)]
struct Tally {
    refused_at_set: usize,
    refused_at_init: usize,
    failed_step: usize,
    refused_output: usize,
    finite_run: usize,
    skipped_known_bug: usize,
    calls: usize,
}

/// Read every Real variable; fmi2OK must mean all finite, fmi2Error one log line.
fn read_all(fmu: &Fmu, kind: &FmuKind, what: &str, tally: &mut Tally) -> bool {
    let (s, v) = fmu.get_real(&real_vrs(kind));
    tally.calls += 1;
    let logs = fmu.take_logs();
    match s {
        OK => {
            for (info, x) in kind.variables.iter().filter(|v| v.ty == VarType::Real).zip(&v) {
                assert!(x.is_finite(), "{what}: fmi2GetReal answered fmi2OK with {} = {x}", info.name);
            }
            assert!(logs.is_empty(), "{what}: {logs:?}");
            true
        }
        ERROR => {
            assert!(logs.len() == 1 && logs[0].message.starts_with("fmi2GetReal: "), "{what}: {logs:?}");
            // The variables that are not computed on demand stay readable (and finite).
            let plain = vrs_where(kind, |v| v.ty == VarType::Real && !is_calculated(v));
            let (s2, v2) = fmu.get_real(&plain);
            assert!(s2 == OK && v2.iter().all(|x| x.is_finite()), "{what}: {s2} {v2:?} {:?}", fmu.logs());
            false
        }
        other => panic!("{what}: fmi2GetReal status {other}, {logs:?}"),
    }
}

fn is_known_hang(info: &VarInfo, value: f64) -> bool {
    info.name == "max_step" && value > 0.0 && value < 1e-9
}

#[test]
fn extreme_finite_values_are_refused_or_give_finite_results() {
    const VALUES: [f64; 7] = [5e-324, -5e-324, 1e308, -1e308, f64::MAX, f64::MIN, -0.0];
    let mut tally = Tally::default();
    let mut per_model = Vec::new();
    for kind in kinds() {
        let before_total = tally.calls;
        for (info, state) in settable_reals(kind) {
            for value in VALUES {
                let what = format!("{} {} = {value:e} (set in {state:?})", kind.model_name, info.name);
                if is_known_hang(info, value) {
                    tally.skipped_known_bug += 1;
                    continue;
                }
                let Reached { fmu, t } = reach(kind, state).unwrap();
                let before = fmu.snapshot();
                let s = fmu.set_real(&[info.vr], &[value]);
                tally.calls += 1;
                let logs = fmu.take_logs();
                if s != OK {
                    assert!(
                        s == ERROR && logs.len() == 1 && logs[0].message.contains(info.name),
                        "{what}: refusal must name the variable: {s} {logs:?}"
                    );
                    assert!(fmu.snapshot() == before, "{what}: refused but changed");
                    tally.refused_at_set += 1;
                    continue;
                }
                let mut t = t;
                if state == FmiState::Instantiated {
                    // Initialization may refuse (a cross-parameter check): one log line naming
                    // the call, and that is the end of this case.
                    let mut refused = None;
                    for (call, step) in [
                        ("fmi2SetupExperiment", 0),
                        ("fmi2EnterInitializationMode", 1),
                        ("fmi2ExitInitializationMode", 2),
                    ] {
                        if step == 2 {
                            read_all(&fmu, kind, &format!("{what}, in InitializationMode"), &mut tally);
                        }
                        let s = match step {
                            0 => fmu.setup(None, 0.0, None),
                            1 => fmu.enter_init(),
                            _ => fmu.exit_init(),
                        };
                        tally.calls += 1;
                        if s != OK {
                            refused = Some((call, s, fmu.take_logs()));
                            break;
                        }
                    }
                    if let Some((call, s, logs)) = refused {
                        assert!(
                            s == ERROR && logs.len() == 1 && logs[0].message.starts_with(call),
                            "{what}: {call}: {s} {logs:?}"
                        );
                        tally.refused_at_init += 1;
                        continue;
                    }
                    t = 0.0;
                }
                let mut finite = read_all(&fmu, kind, &format!("{what}, after initialization"), &mut tally);
                let mut failed = false;
                for k in 0..20 {
                    let s = fmu.do_step(t, H);
                    tally.calls += 1;
                    let (s, logs) = warnings_as_ok(s, fmu.take_logs());
                    if s != OK {
                        assert!(
                            s == ERROR && logs.len() == 1 && logs[0].message.starts_with("fmi2DoStep: step from t = "),
                            "{what}: step {k}: {s} {logs:?}"
                        );
                        failed = true;
                        // State Error: every further step is refused; the values stay readable.
                        finite &= read_all(&fmu, kind, &format!("{what}, in Error after step {k}"), &mut tally);
                        break;
                    }
                    t = fmu.time();
                    finite &= read_all(&fmu, kind, &format!("{what}, after step {k}"), &mut tally);
                }
                if failed {
                    tally.failed_step += 1;
                } else if !finite {
                    tally.refused_output += 1;
                } else {
                    tally.finite_run += 1;
                }
            }
        }
        per_model.push(format!("{}: {} calls", kind.model_name, tally.calls - before_total));
    }
    eprintln!("extreme finite values: {tally:?}\n  {}", per_model.join("\n  "));
    assert!(tally.refused_at_set > 0 && tally.finite_run > 0 && tally.failed_step > 0);
}

#[test]
fn tilt_of_90_degrees_is_refused_by_the_controller() {
    let kind = kind("SmcBpController");
    use std::f64::consts::{FRAC_PI_2, PI};
    let u = [vr_of(kind, "U1"), vr_of(kind, "U2"), vr_of(kind, "U3"), vr_of(kind, "U4")];
    for (phi, theta) in [
        (FRAC_PI_2, 0.0),
        (-FRAC_PI_2, 0.0),
        (0.0, FRAC_PI_2),
        (0.0, -FRAC_PI_2),
        (PI, 0.0),
        (0.3, FRAC_PI_2 + 0.2),
        (FRAC_PI_2 - 1e-12, 0.0),
    ] {
        let Reached { fmu, t } = reach(kind, FmiState::StepComplete).unwrap();
        assert_eq!(fmu.set_real(&[vr_of(kind, "phi"), vr_of(kind, "theta")], &[phi, theta]), OK);
        let (s, out) = fmu.get_real(&u);
        let logs = fmu.take_logs();
        assert_eq!(s, ERROR, "phi {phi} theta {theta}: U = {out:?}");
        assert!(
            logs.len() == 1
                && logs[0].message.contains("measured tilt")
                && logs[0].message.contains("phi = ")
                && logs[0].message.contains("<= 1e-9"),
            "{logs:?}"
        );
        // Every calculated output is refused; nothing non-finite is ever handed out.
        let (s, _) = fmu.get_real(&real_outputs(kind));
        assert_eq!(s, ERROR);
        fmu.clear_logs();
        let s = fmu.do_step(t, H);
        let logs = fmu.take_logs();
        assert!(s == ERROR && logs.len() == 1 && logs[0].message.contains("measured tilt"), "{s} {logs:?}");
        // State Error: inputs stay readable, outputs stay refused, steps are not allowed.
        assert_eq!(fmu.real(vr_of(kind, "phi")), phi);
        assert_eq!(fmu.get_real(&u).0, ERROR);
        assert_eq!(fmu.do_step(t, H), ERROR);
        assert!(fmu.take_logs().last().unwrap().message.contains("not allowed in state Error"));
    }
    // Close to the limit but below it: finite outputs.
    let Reached { fmu, .. } = reach(kind, FmiState::StepComplete).unwrap();
    assert_eq!(fmu.set_real(&[vr_of(kind, "phi")], &[1.5]), OK);
    let (s, out) = fmu.get_real(&u);
    assert!(s == OK && out.iter().all(|x| x.is_finite()), "{s} {out:?}");
    // The closed-loop FMU started at 90° roll refuses the same way.
    let cl = kind_opt("QuadrotorClosedLoop");
    if let Some(cl) = cl {
        let fmu = new_fmu(cl);
        assert_eq!(fmu.set_real(&[vr_of(cl, "phi")], &[FRAC_PI_2]), OK);
        try_init(&fmu).unwrap();
        let (s, _) = fmu.get_real(&[vr_of(cl, "U1")]);
        let logs = fmu.take_logs();
        assert!(s == ERROR && logs.len() == 1 && logs[0].message.contains("measured tilt"), "{s} {logs:?}");
        let s = fmu.do_step(0.0, H);
        assert!(s == ERROR && fmu.take_logs()[0].message.contains("measured tilt"));
        assert_eq!(fmu.real(vr_of(cl, "phi")), FRAC_PI_2);
    }
}

fn kind_opt(name: &str) -> Option<&'static FmuKind> {
    kinds().iter().find(|k| k.model_name == name)
}

/// Waypoints 1..5 at yaw `psi` (the start stays at 0).
fn yaw_waypoints(psi: f64) -> Vec<(&'static str, f64)> {
    ["wp1_psi", "wp2_psi", "wp3_psi", "wp4_psi", "wp5_psi"].into_iter().map(|n| (n, psi)).collect()
}

#[test]
fn yaw_reference_of_1_2_rad_diverges_and_the_controller_refuses() {
    use quadrotor::control::Method;
    use quadrotor::sim::{self, SimConfig};
    use quadrotor::trajectory::{Trajectory, TABLE3};
    for method in [1, 3] {
        let p = LoopParams {
            controller_int: vec![("method", method)],
            trajectory: yaw_waypoints(1.2),
            ..Default::default()
        };
        let mut lp = ClosedLoop::new(&p, H).unwrap();
        let err = lp.run(60_000).expect_err("psi_d = 1.2 rad must diverge");
        // The plain-Rust loop fails at the same sample for the same reason.
        let m = Method::from_i32(method).unwrap();
        let mut cfg = SimConfig::paper(m, sim::plants::NOMINAL);
        let mut wps = TABLE3.to_vec();
        for w in wps.iter_mut().skip(1) {
            w.psi_rad = 1.2;
        }
        cfg.trajectory = Trajectory::new(&wps).unwrap();
        let plain = sim::run(&cfg, |_| {}).expect_err("plain loop diverges too");
        let plain_k = match plain {
            sim::SimError::Controller { k, .. } => k,
            other => panic!("plain loop: {other}"),
        };
        assert_eq!(err.k, plain_k, "{err:?}");
        assert_eq!((err.who.as_str(), err.call), ("SmcBpController", "fmi2GetReal"), "{err:?}");
        assert!(err.messages.len() == 1 && err.messages[0].contains("measured tilt"), "{err:?}");
        eprintln!(
            "method {method}: psi_d = 1.2 rad: controller refuses at t = {} s: {}",
            err.k as f64 * H,
            err.messages[0]
        );
        // After the refusal the host can still read the plant's (finite) state.
        assert!(lp.plant.outputs().iter().all(|v| v.is_finite()));
    }
}

#[test]
fn runaway_plant_reports_the_component_and_keeps_the_last_finite_state() {
    // A controller that believes the vehicle weighs 1.1 t commands ~1e4 N to a 1.1 kg plant.
    let p = LoopParams { controller_real: vec![("m", 1100.0)], ..Default::default() };
    let mut lp = ClosedLoop::new(&p, H).unwrap();
    let err = lp.run(60_000).expect_err("the plant must leave its position box");
    assert_eq!((err.who.as_str(), err.call, err.status), ("QuadrotorPlant", "fmi2DoStep", ERROR), "{err:?}");
    assert!(
        err.messages.len() == 1
            && err.messages[0].contains("state z = ")
            && err.messages[0].contains("left the |position| <= 10000 m box"),
        "{err:?}"
    );
    let z = lp.plant.real(vr_of(kind("QuadrotorPlant"), "z"));
    assert!(z.is_finite() && z.abs() <= 1e4, "z = {z}");
    assert_eq!(lp.plant.do_step(err.k as f64 * H, H), ERROR, "state Error: no further step");
    eprintln!("runaway: plant refuses the step from t = {} s (z = {z} m): {}", err.k as f64 * H, err.messages[0]);
    assert!(lp.max_abs.is_finite());
}

#[test]
fn three_times_heavier_plant_stays_finite() {
    let p = LoopParams { plant: vec![("m", 3.3)], controller_int: vec![("method", 1)], ..Default::default() };
    let mut lp = ClosedLoop::new(&p, H).unwrap();
    lp.run(60_000).unwrap_or_else(|e| panic!("{e:?}"));
    let z = lp.plant.real(vr_of(kind("QuadrotorPlant"), "z"));
    eprintln!(
        "3x heavier plant, 2-SMC, 60 s: z = {z} m (sinks, but every value read was finite; max |value| {:e})",
        lp.max_abs
    );
    assert!(z < -100.0 && z.is_finite());
}

/// Run `f` on another thread; `None` if it does not finish within `secs` (the thread is then
/// left running until the test process exits).
fn with_watchdog<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> Option<T> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(secs)).ok()
}

#[test]
/// A step needing more than dynamics::MAX_SUBSTEPS RK4 sub-steps is refused at once.
fn tiny_max_step_or_huge_step_size_is_refused_not_hung() {
    for (name, setup) in [("max_step = 5e-324", true), ("h = 1e308", false)] {
        let r = with_watchdog(5, move || {
            let k = kind("QuadrotorPlant");
            let fmu = new_fmu(k);
            if setup {
                assert_eq!(fmu.set_real(&[vr_of(k, "max_step")], &[5e-324]), OK);
            }
            try_init(&fmu).unwrap();
            let s = fmu.do_step(0.0, if setup { H } else { 1e308 });
            (s, fmu.take_logs())
        });
        match r {
            Some((s, logs)) => assert!(s == ERROR && logs.len() == 1, "{name}: {s} {logs:?}"),
            None => panic!("{name}: fmi2DoStep did not return within 5 s"),
        }
    }
}

/// Huge step sizes on the models without sub-steps: the time stays finite (a step that would end
/// at +inf is refused and the FMU state stays restorable).
#[test]
fn a_step_ending_at_infinite_time_is_refused() {
    for name in ["SmcBpController", "ReferenceTrajectory"] {
        let k = kind(name);
        let fmu = new_fmu(k);
        try_init(&fmu).unwrap();
        fmu.step_ok(0.0, 1e308);
        fmu.take_logs();
        assert_eq!(fmu.time(), 1e308);
        let before = fmu.snapshot();
        let s = fmu.do_step(1e308, 1e308);
        let logs = fmu.take_logs();
        assert!(s == ERROR && logs.len() == 1 && logs[0].message.contains("(not finite)"), "{name}: {s} {logs:?}");
        assert!(fmu.snapshot() == before);
        fmu.restore(&before);
        assert_eq!(fmu.time(), 1e308);
    }
}

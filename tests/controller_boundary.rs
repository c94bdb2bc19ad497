//! The controller FMU's boundary to a plant of another convention (docs/own-plant.md): the
//! defaults leave U1..U4 exactly the law's, `frame = ned` is the same law seen through a half
//! turn about x, `rate_input = body_rates` converts p q r, and the mixer outputs rotor thrusts
//! and speeds that give U1 and the torques, reporting saturation.

use std::sync::{Arc, Mutex};

use fmi2_slave::instance::{Component, Instance, Logger, Status};
use quadrotor::control::frames::{body_rates_from_euler, Frame};
use quadrotor::control::{Controller, ControllerConfig, Method};
use quadrotor::dynamics::State;
use quadrotor::trajectory::Reference;
use quadrotor_fmu::fmus::controller::SmcBpControllerFmu;
use quadrotor_fmu::generated::smc_bp_controller::{vr, REFERENCE_VRS, STATE_VRS};

type Log = Arc<Mutex<Vec<String>>>;

fn controller() -> (Instance<SmcBpControllerFmu>, Log) {
    let log: Log = Arc::default();
    let sink = log.clone();
    let logger: Logger = Box::new(move |_, _, m| sink.lock().unwrap().push(m.to_string()));
    let mut i = Instance::new(logger, false);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    (i, log)
}

fn start(i: &mut Instance<SmcBpControllerFmu>) {
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
}

/// A measured state and reference away from every special value (small tilts and rates).
fn sample() -> (State, Reference) {
    let x = State::from_column_slice(&[0.1, -0.2, 0.35, 0.002, -0.003, 0.2, 0.005, -0.004, 0.01, 0.001, -0.002, 0.003]);
    let r = Reference {
        x: [0.101, 0.006, 0.001, -0.002, 0.0003],
        y: [-0.199, -0.003, 0.002, 0.001, -0.0002],
        z: [0.351, 0.012, -0.001, 0.003, 0.0001],
        psi: [0.201, 0.004, -0.002],
    };
    (x, r)
}

fn set_inputs(i: &mut Instance<SmcBpControllerFmu>, x: &State, r: &Reference) {
    assert_eq!(i.set_real(&STATE_VRS, x.as_slice()), Status::Ok);
    let refs: Vec<f64> = r.x.iter().chain(&r.y).chain(&r.z).chain(&r.psi).copied().collect();
    assert_eq!(i.set_real(&REFERENCE_VRS, &refs), Status::Ok);
}

fn reals(i: &mut Instance<SmcBpControllerFmu>, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    assert_eq!(i.get_real(vrs, &mut out), Status::Ok);
    out
}

const U: [u32; 4] = [vr::U1, vr::U2, vr::U3, vr::U4];

#[test]
fn defaults_give_the_laws_u_bit_for_bit_and_a_consistent_mixer() {
    let (mut i, _) = controller();
    start(&mut i);
    let (x, r) = sample();
    set_inputs(&mut i, &x, &r);
    let u = reals(&mut i, &U);
    let law = Controller::new(ControllerConfig::paper(Method::ImprovedBp)).output(&r, &x).unwrap().u;
    assert_eq!(u.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), law.map(f64::to_bits).to_vec());
    // The torques are l·U2, l·U3, d·U4 (Table 1: l = 0.21 m, d = 1 m), and the rotor thrusts of
    // the plus layout give U1 and those torques back.
    let tau = reals(&mut i, &[vr::tau_x, vr::tau_y, vr::tau_z]);
    assert_eq!(tau, vec![0.21 * u[1], 0.21 * u[2], u[3]]);
    let t = reals(&mut i, &[vr::T1, vr::T2, vr::T3, vr::T4]);
    let scale = u[0].abs();
    assert!((t.iter().sum::<f64>() - u[0]).abs() < 1e-14 * scale);
    // Plus layout: 1 left (+y), 2 back, 3 right, 4 front; 1 and 3 counter-clockwise.
    assert!((0.21 * (t[0] - t[2]) - tau[0]).abs() < 1e-14 * scale, "{t:?} {tau:?} {u:?}");
    assert!((0.21 * (t[1] - t[3]) - tau[1]).abs() < 1e-14 * scale);
    assert!(((-t[0] + t[1] - t[2] + t[3]) - tau[2]).abs() < 1e-14 * scale);
    let w = reals(&mut i, &[vr::w1, vr::w2, vr::w3, vr::w4]);
    for k in 0..4 {
        assert_eq!(w[k], (t[k] / 1e-5).sqrt());
    }
    assert_eq!(reals(&mut i, &[vr::mixer_saturated]), vec![0.0]);
}

#[test]
fn ned_is_the_same_law_seen_through_a_half_turn() {
    let (x, r) = sample();
    let (mut zup, _) = controller();
    start(&mut zup);
    set_inputs(&mut zup, &x, &r);
    let (mut ned, _) = controller();
    assert_eq!(ned.set_integer(&[vr::frame], &[2]), Status::Ok);
    start(&mut ned);
    set_inputs(&mut ned, &Frame::Ned.state(&x), &Frame::Ned.reference(&r));
    // Sign flips only: the law sees the same numbers, so U is bit-identical.
    assert_eq!(reals(&mut zup, &U), reals(&mut ned, &U));
    let (a, b) =
        (reals(&mut zup, &[vr::tau_x, vr::tau_y, vr::tau_z]), reals(&mut ned, &[vr::tau_x, vr::tau_y, vr::tau_z]));
    assert_eq!(b, vec![a[0], -a[1], -a[2]]);
    let (a, b) = (reals(&mut zup, &[vr::phi_d, vr::theta_d]), reals(&mut ned, &[vr::phi_d, vr::theta_d]));
    assert_eq!(b, vec![a[0], -a[1]]);
}

#[test]
fn body_rates_are_converted_to_euler_rates() {
    let (x, r) = sample();
    let (mut euler, _) = controller();
    start(&mut euler);
    set_inputs(&mut euler, &x, &r);
    let (mut body, _) = controller();
    assert_eq!(body.set_integer(&[vr::rate_input], &[2]), Status::Ok);
    start(&mut body);
    let mut no_rates = x;
    for k in 9..12 {
        no_rates[k] = 123.0; // not read with body rates
    }
    set_inputs(&mut body, &no_rates, &r);
    let pqr = body_rates_from_euler(x[3], x[4], [x[9], x[10], x[11]]);
    assert_eq!(body.set_real(&[vr::p, vr::q, vr::r], &pqr), Status::Ok);
    let (a, b) = (reals(&mut euler, &U), reals(&mut body, &U));
    for k in 0..4 {
        // The round trip Euler rates -> body rates -> Euler rates costs a few ulps of the rates
        // (~1e-17 rad/s), which the law scales by its gains (at most ~1e2).
        assert!((a[k] - b[k]).abs() <= 1e-13 * (1.0 + a[k].abs()), "U{}: {} vs {}", k + 1, a[k], b[k]);
    }
}

#[test]
fn saturated_rotors_are_reported() {
    let (mut i, _) = controller();
    // At most 2 N a rotor: 8 N in all, below U1 ≈ 10.8 N.
    assert_eq!(i.set_real(&[vr::rotor_thrust_max], &[2.0]), Status::Ok);
    start(&mut i);
    let (x, r) = sample();
    set_inputs(&mut i, &x, &r);
    assert_eq!(reals(&mut i, &[vr::mixer_saturated]), vec![1.0]);
    let t = reals(&mut i, &[vr::T1, vr::T2, vr::T3, vr::T4]);
    assert!(t.iter().all(|v| (0.0..=2.0).contains(v)), "{t:?}");
}

#[test]
fn an_unusable_rotor_geometry_is_refused_naming_it() {
    let (mut i, log) = controller();
    // 0 lies inside the declared range -1..1, but a rotor spins one way or the other: the
    // model's validation refuses it when the parameters are taken (entering initialization).
    assert_eq!(i.set_integer(&[vr::rotor2_dir], &[0]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    assert!(log.lock().unwrap().iter().any(|m| m.contains("rotor2_dir = 0")), "{:?}", log.lock().unwrap());
    // Put right, the same instance goes on.
    assert_eq!(i.set_integer(&[vr::rotor2_dir], &[-1]), Status::Ok);
    start(&mut i);
    let (mut i, log) = controller();
    // Every rotor on the x axis: no roll torque.
    assert_eq!(
        i.set_real(&[vr::rotor1_x, vr::rotor1_y, vr::rotor3_x, vr::rotor3_y], &[0.1, 0.0, -0.1, 0.0]),
        Status::Ok
    );
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    let logs = log.lock().unwrap().clone();
    assert!(logs.iter().any(|m| m.contains("singular") && m.contains("rotor1_y = 0")), "{logs:?}");
}

/// The torques, thrusts, speeds and saturation flag are computed only when read (the paper loop
/// reads none of them), yet they are always those of the current inputs and tuner state, whatever
/// was read, set, stepped or restored before: compared bit for bit with a fresh instance that
/// reads them at once.
#[test]
fn mixer_outputs_are_current_whatever_was_read_before() {
    const PHYS: [u32; 12] = [
        vr::tau_x,
        vr::tau_y,
        vr::tau_z,
        vr::T1,
        vr::T2,
        vr::T3,
        vr::T4,
        vr::w1,
        vr::w2,
        vr::w3,
        vr::w4,
        vr::mixer_saturated,
    ];
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    let (x, r) = sample();
    let mut x2 = x;
    x2[2] += 0.05;
    x2[3] -= 0.01;
    // A fresh instance for inputs (x, r) after `steps` steps, reading the mixer outputs first.
    let fresh = |x: &State, steps: usize| {
        let (mut i, _) = controller();
        start(&mut i);
        for k in 0..steps {
            set_inputs(&mut i, &sample().0, &sample().1);
            assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
        }
        set_inputs(&mut i, x, &r);
        bits(reals(&mut i, &PHYS))
    };
    let (mut i, _) = controller();
    start(&mut i);
    set_inputs(&mut i, &x, &r);
    reals(&mut i, &U);
    assert_eq!(bits(reals(&mut i, &PHYS)), fresh(&x, 0), "after a read of U alone");
    // New inputs: U read first, then one mixer output with U in the same call, then all.
    set_inputs(&mut i, &x2, &r);
    reals(&mut i, &U);
    let mixed = reals(&mut i, &[vr::U1, vr::w3]);
    assert_eq!(mixed[1].to_bits(), fresh(&x2, 0)[9]);
    assert_eq!(bits(reals(&mut i, &PHYS)), fresh(&x2, 0));
    // A step (the tuner moves), an FMU state taken after a read of U only, new inputs, restore.
    set_inputs(&mut i, &x, &r);
    reals(&mut i, &U);
    assert_eq!(i.do_step(0.0, 1e-3), Status::Ok);
    set_inputs(&mut i, &x2, &r);
    reals(&mut i, &U);
    let saved = i.serialize();
    set_inputs(&mut i, &x, &r);
    assert_eq!(bits(reals(&mut i, &PHYS)), fresh(&x, 1), "after a step");
    assert_eq!(i.deserialize(&saved), Status::Ok);
    assert_eq!(bits(reals(&mut i, &PHYS)), fresh(&x2, 1), "after a restore");
}

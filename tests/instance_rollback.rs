//! The runtime keeps every call atomic: a failed fmi2DoStep leaves the instance's state exactly
//! as it was before the step (the runtime restores the computed variables and the model from
//! its backup), so the FMU state serialized after the failure equals the one serialized just
//! before it (apart from the FMI state byte, now Error), also for models with internal state far
//! from its start. A refused fmi2SetReal changes nothing, and fmi2GetReal brings calculated
//! outputs up to date; reading the outputs never changes what a step does.
//!
//! (Moved from tests/step_rollback.rs, whose tests of the models' own atomicity claims went with
//! the claims.)

mod common;

use common::Rng;
use fmi2_slave::instance::{Component, Instance, Status};
use fmi2_slave::model::{Model, VarStore};
use quadrotor_fmu::fmus::closed_loop::ClosedLoop;
use quadrotor_fmu::fmus::controller::SmcBpControllerFmu;
use quadrotor_fmu::fmus::plant::Plant;

fn instance<M: Model>() -> Instance<M> {
    Instance::<M>::new(Box::new(|_, _, _| {}), false)
}

fn vr<M: Model>(name: &str) -> u32 {
    M::Vars::variables().iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// The serialized state with the FMI state byte masked (magic, version, GUID length, GUID,
/// then the state byte).
fn state_bytes<M: Model>(inst: &Instance<M>) -> Vec<u8> {
    let mut b = inst.serialize();
    let at = 4 + 2 + 2 + M::Vars::GUID.len();
    b[at] = 0;
    b
}

fn init<M: Model>(inst: &mut Instance<M>) {
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
}

/// A host that wires the controller sets every measured input (else the first output warns
/// that they were never set: docs/equations.md §8.9).
fn set_measured_inputs(inst: &mut Instance<SmcBpControllerFmu>) {
    type C = SmcBpControllerFmu;
    let names = ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"];
    let vrs: Vec<u32> = names.iter().map(|n| vr::<C>(n)).collect();
    assert_eq!(inst.set_real(&vrs, &[0.0; 12]), Status::Ok);
}

#[test]
fn controller_step_refused_after_tuning_leaves_the_state_as_before() {
    type C = SmcBpControllerFmu;
    let mut inst = instance::<C>();
    init(&mut inst);
    set_measured_inputs(&mut inst);
    let (z_d, phi, u1) = (vr::<C>("z_d"), vr::<C>("phi"), vr::<C>("U1"));
    let mut u = [0.0];
    // A climb demand the gains tune on for 2 s (the plant is not in the loop: z stays 0).
    for k in 0..2000 {
        assert_eq!(inst.set_real(&[z_d], &[0.5]), Status::Ok);
        assert_eq!(inst.get_real(&[u1], &mut u), Status::Ok);
        assert_eq!(inst.do_step(k as f64 * 1e-3, 1e-3), Status::Ok, "k = {k}");
    }
    let fresh = {
        let mut f = instance::<C>();
        init(&mut f);
        set_measured_inputs(&mut f);
        state_bytes(&f)
    };
    // A measured tilt of 90 degrees: the control law, so the step, is refused.
    assert_eq!(inst.set_real(&[phi], &[std::f64::consts::FRAC_PI_2]), Status::Ok);
    let before = state_bytes(&inst);
    assert_ne!(before, fresh, "2 s of tuning moved the gains");
    assert_eq!(inst.do_step(2.0, 1e-3), Status::Error);
    assert_eq!(state_bytes(&inst), before);
    assert_eq!(inst.time(), 2.0);
}

#[test]
fn closed_loop_step_failing_midway_leaves_the_state_as_before() {
    type L = ClosedLoop;
    let mut inst = instance::<L>();
    // psi_d = 1.2 rad on waypoints 1..5: the loop diverges and the controller refuses a sample
    // some seconds in (tests/robust_numeric.rs).
    for name in ["wp1_psi", "wp2_psi", "wp3_psi", "wp4_psi", "wp5_psi"] {
        assert_eq!(inst.set_real(&[vr::<L>(name)], &[1.2]), Status::Ok);
    }
    init(&mut inst);
    let h = 1.0;
    let mut k = 0;
    let failed_at = loop {
        let before = state_bytes(&inst);
        match inst.do_step(k as f64 * h, h) {
            Status::Ok => k += 1,
            s => {
                assert_eq!(s, Status::Error);
                assert_eq!(state_bytes(&inst), before, "the failed step at t = {k} s changed the state");
                break k;
            }
        }
        assert!(k < 60, "psi_d = 1.2 rad did not make the loop fail");
    };
    assert!(failed_at > 0, "the failure came after some successful steps, so the state had moved");
    assert_eq!(inst.time(), failed_at as f64 * h);
}

#[test]
fn plant_step_failing_leaves_the_state_as_before() {
    let mut inst = instance::<Plant>();
    init(&mut inst);
    let (u1, z) = (vr::<Plant>("U1"), vr::<Plant>("z"));
    for k in 0..500 {
        assert_eq!(inst.set_real(&[u1], &[20.0]), Status::Ok);
        assert_eq!(inst.do_step(k as f64 * 1e-3, 1e-3), Status::Ok, "k = {k}");
    }
    let before = state_bytes(&inst);
    let mut z_before = [0.0];
    assert_eq!(inst.get_real(&[z], &mut z_before), Status::Ok);
    assert!(z_before[0] > 0.1, "0.5 s of climbing moved the plant");
    // A thrust that overflows the acceleration: the step is refused.
    assert_eq!(inst.set_real(&[u1], &[1e308]), Status::Ok);
    let before_step = state_bytes(&inst);
    assert_ne!(before_step, before);
    assert_eq!(inst.do_step(0.5, 1e-3), Status::Error);
    assert_eq!(state_bytes(&inst), before_step, "the failed step changed the state");
    let mut z_after = [0.0];
    assert_eq!(inst.get_real(&[z], &mut z_after), Status::Ok);
    assert_eq!(z_after, z_before);
    assert_eq!(inst.time(), 0.5);
}

/// fmi2SetReal of the same references again and again, in several lists and orders, sets exactly
/// its values and refuses a non-finite one anywhere in the list, changing nothing.
#[test]
fn repeated_set_real_of_the_same_inputs_still_refuses_non_finite_values() {
    type C = SmcBpControllerFmu;
    let mut inst = instance::<C>();
    init(&mut inst);
    let inputs: Vec<u32> =
        <C as Model>::Vars::variables().iter().filter(|v| is_state_or_reference_input(v)).map(|v| v.vr).collect();
    assert_eq!(inputs.len(), 30);
    let vals: Vec<f64> = (0..30).map(|i| 0.01 * i as f64).collect();
    let mut back = vec![0.0; 30];
    for round in 0..3 {
        let v: Vec<f64> = vals.iter().map(|x| x + round as f64).collect();
        assert_eq!(inst.set_real(&inputs, &v), Status::Ok);
        assert_eq!(inst.get_real(&inputs, &mut back), Status::Ok);
        assert_eq!(back, v, "round {round}");
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut v = back.clone();
        v[17] = bad;
        let before = inst.vars().clone();
        assert_eq!(inst.set_real(&inputs, &v), Status::Error, "{bad}");
        assert_eq!(*inst.vars(), before, "a refused set changes nothing");
    }
    // The same references, in another order.
    let rev: Vec<u32> = inputs.iter().rev().copied().collect();
    let v: Vec<f64> = (0..30).map(|i| -0.5 * i as f64).collect();
    assert_eq!(inst.set_real(&rev, &v), Status::Ok);
    assert_eq!(inst.set_real(&rev, &v), Status::Ok);
    assert_eq!(inst.get_real(&rev, &mut back), Status::Ok);
    assert_eq!(back, v);
    // Several lists in turn (a master sets one per connection): each sets exactly its own
    // values and refuses a NaN.
    let lists: Vec<Vec<u32>> = (0..6).map(|k| inputs[k * 5..k * 5 + 5].to_vec()).collect();
    for round in 0..4 {
        for (k, l) in lists.iter().enumerate() {
            let v: Vec<f64> = (0..5).map(|i| (100 * round + 10 * k + i) as f64).collect();
            assert_eq!(inst.set_real(l, &v), Status::Ok);
            let mut got = vec![0.0; 5];
            assert_eq!(inst.get_real(l, &mut got), Status::Ok);
            assert_eq!(got, v, "round {round}, list {k}");
            let mut bad = v.clone();
            bad[k % 5] = f64::NAN;
            assert_eq!(inst.set_real(l, &bad), Status::Error, "round {round}, list {k}");
            assert_eq!(inst.get_real(l, &mut got), Status::Ok);
            assert_eq!(got, v, "a refused set changes nothing");
        }
    }
    // An output among them is refused (it is not settable), however often the inputs were set.
    let mut with_output = inputs.clone();
    with_output[3] = vr::<C>("U1");
    assert_eq!(inst.set_real(&with_output, &vals), Status::Error);
}

/// fmi2GetReal of the same list again and again brings the calculated outputs up to date each
/// time, and a list with one unknown or non-Real reference is refused.
#[test]
fn repeated_get_real_still_recomputes_calculated_outputs_and_refuses_bad_references() {
    type C = SmcBpControllerFmu;
    let mut inst = instance::<C>();
    init(&mut inst);
    set_measured_inputs(&mut inst);
    let (z_d, u1, u4) = (vr::<C>("z_d"), vr::<C>("U1"), vr::<C>("U4"));
    let mut seen = Vec::new();
    for k in 0..4 {
        assert_eq!(inst.set_real(&[z_d], &[0.1 * k as f64]), Status::Ok);
        let mut u = [0.0; 2];
        assert_eq!(inst.get_real(&[u1, u4], &mut u), Status::Ok);
        seen.push(u[0]);
    }
    assert!(seen.windows(2).all(|w| w[1] > w[0]), "U1 follows the altitude demand: {seen:?}");
    let mut u = [0.0; 2];
    assert_eq!(inst.get_real(&[u1, 9999], &mut u), Status::Error);
    let method = vr::<C>("method"); // an Enumeration, not a Real
    assert_eq!(inst.get_real(&[u1, method], &mut u), Status::Error);
    assert_eq!(inst.get_real(&[u1, u4], &mut u), Status::Ok);
}

/// The controller FMU tunes on the sample at the step's start, which its outputs hold (the
/// runtime computes them before the step when they are not current). Whatever a host read
/// before (outputs for other inputs, an FMU state restored after a read), the step tunes on the
/// present inputs: a controller that reads U at random moments ends every step with the same
/// gains as one that never does.
#[test]
fn controller_tunes_on_the_present_inputs_whatever_was_read_before() {
    type C = SmcBpControllerFmu;
    let inputs: Vec<u32> =
        <C as Model>::Vars::variables().iter().filter(|v| is_state_or_reference_input(v)).map(|v| v.vr).collect();
    let outs: Vec<u32> =
        ["U1", "U2", "U3", "U4", "c_z", "eps_z", "c_psi", "eps_psi"].iter().map(|n| vr::<C>(n)).collect();
    let (mut reader, mut plain) = (instance::<C>(), instance::<C>());
    init(&mut reader);
    init(&mut plain);
    let mut rng = Rng(0xfeed_beef_0000_0042);
    // Moderate inputs (a climb and turn demand around hover): every step succeeds.
    let sample = |rng: &mut Rng| -> Vec<f64> { (0..30).map(|_| 0.2 * (rng.uniform(0.0, 1.0) - 0.5)).collect() };
    let mut snapshot: Option<Vec<u8>> = None;
    let (mut u_r, mut u_p) = (vec![0.0; outs.len()], vec![0.0; outs.len()]);
    for k in 0..600 {
        let x = sample(&mut rng);
        let restored = match rng.next_u64() % 4 {
            // Read U, then set other inputs: the output read is stale.
            0 => {
                assert_eq!(reader.set_real(&inputs, &sample(&mut rng)), Status::Ok);
                assert_eq!(reader.get_real(&outs, &mut u_r), Status::Ok);
                assert_eq!(reader.set_real(&inputs, &x), Status::Ok);
                false
            }
            // Read U on the inputs stepped on: the output read is current.
            1 => {
                assert_eq!(reader.set_real(&inputs, &x), Status::Ok);
                assert_eq!(reader.get_real(&outs, &mut u_r), Status::Ok);
                false
            }
            // Read U, then restore on both an earlier FMU state, taken right after a read (so
            // restored with its outputs current, but not the output read here); both step on
            // the restored inputs.
            2 if snapshot.is_some() => {
                assert_eq!(reader.set_real(&inputs, &x), Status::Ok);
                assert_eq!(reader.get_real(&outs, &mut u_r), Status::Ok);
                let s = snapshot.as_ref().unwrap();
                assert_eq!(reader.deserialize(s), Status::Ok);
                assert_eq!(plain.deserialize(s), Status::Ok);
                true
            }
            _ => {
                assert_eq!(reader.set_real(&inputs, &x), Status::Ok);
                false
            }
        };
        if !restored {
            assert_eq!(plain.set_real(&inputs, &x), Status::Ok);
        }
        if rng.next_u64().is_multiple_of(50) {
            assert_eq!(reader.get_real(&outs, &mut u_r), Status::Ok);
            snapshot = Some(reader.serialize());
        }
        let now = reader.time();
        assert_eq!(plain.time(), now, "k = {k}");
        assert_eq!(reader.do_step(now, 1e-3), Status::Ok, "k = {k}");
        assert_eq!(plain.do_step(now, 1e-3), Status::Ok, "k = {k}");
        // The same gains now: the same outputs on the same inputs, bit for bit.
        let probe = sample(&mut rng);
        assert_eq!(reader.set_real(&inputs, &probe), Status::Ok);
        assert_eq!(plain.set_real(&inputs, &probe), Status::Ok);
        assert_eq!(reader.get_real(&outs, &mut u_r), Status::Ok);
        assert_eq!(plain.get_real(&outs, &mut u_p), Status::Ok);
        assert_eq!(
            u_r.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            u_p.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "k = {k}"
        );
    }
}

/// The controller's 30 inputs of the paper loop: the 12 measured states and the 18 references
/// (not the body rates p, q, r, read only with `rate_input = body_rates`).
fn is_state_or_reference_input(v: &fmi2_slave::model::VarInfo) -> bool {
    v.causality == fmi2_slave::model::Causality::Input && !["p", "q", "r"].contains(&v.name)
}

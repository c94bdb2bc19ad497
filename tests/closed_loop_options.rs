//! QuadrotorClosedLoop with the plant options of issue 14 (docs/plant-options.md §13), through
//! the C ABI only:
//! - the defaults are the paper loop `quadrotor::sim::run`, sample for sample, bit for bit;
//! - a configured run (rigid body, rotors with motor lag, drag, gust and turbulence, sensor
//!   noise and delay, its own control period and RK4 step) is `quadrotor::flight::fly` of the
//!   same `FlightConfig`, bit for bit; the FlightConfig is written out here from the domain
//!   types, not taken from the adapter;
//! - an FMU state saved mid-gust with noise and turbulence on continues bit for bit, in the
//!   same instance and in a fresh one (serialized);
//! - the running max/min/saturation metrics are exactly their recomputation from the
//!   per-sample outputs;
//! - invalid values are refused naming the variable and the value, the instance untouched.
//!
//! Every comparison is exact: the FMU runs the same code on the same numbers in the same order.

mod common;

use common::*;
use quadrotor::control::{ControllerConfig, Method};
use quadrotor::dynamics::drag::DragParams;
use quadrotor::dynamics::plant::{Actuation, Dynamics, PlantOptions};
use quadrotor::dynamics::sensors::SensorParams;
use quadrotor::dynamics::vehicles::paper_table1;
use quadrotor::dynamics::wind::{DrydenForm, DrydenParams, GustParams, WindParams};
use quadrotor::dynamics::{PlantParams, State};
use quadrotor::flight::{fly, FlightConfig, FlightSample};
use quadrotor::sim::{run, SimConfig};
use quadrotor::trajectory::Trajectory;
use quadrotor_fmu::generated::quadrotor_closed_loop as cl;
use std::ptr;

use cl::vr;

/// What is compared at every communication point: the true state, the reference, the
/// controller outputs and gains, the new outputs of the options.
const RECORDED: [u32; 50] = [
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
    vr::x_d,
    vr::y_d,
    vr::z_d,
    vr::psi_d,
    vr::U1,
    vr::U2,
    vr::U3,
    vr::U4,
    vr::s_z,
    vr::s_phi,
    vr::s_theta,
    vr::s_psi,
    vr::c_z,
    vr::eps_z,
    vr::c_psi,
    vr::eps_psi,
    vr::alpha_z,
    vr::alpha_psi,
    vr::phi_d,
    vr::theta_d,
    vr::w1,
    vr::w2,
    vr::w3,
    vr::w4,
    vr::rotor1_speed,
    vr::rotor2_speed,
    vr::rotor3_speed,
    vr::rotor4_speed,
    vr::rotors_saturated,
    vr::ise_x,
    vr::ise_y,
    vr::ise_z,
    vr::max_abs_ex,
    vr::max_abs_ey,
    vr::max_abs_ez,
    vr::min_z,
    vr::sat_fraction,
    vr::n_samples,
];

/// Index of `v` in [`RECORDED`].
fn at(v: u32) -> usize {
    RECORDED.iter().position(|r| *r == v).unwrap()
}

/// The first 32 recorded values of a sample of the loop: state, reference, controller outputs.
fn core(state: &State, s_ref: &quadrotor::trajectory::Reference, o: &quadrotor::control::ControlOutput) -> Vec<f64> {
    let mut v: Vec<f64> = state.iter().copied().collect();
    v.extend([s_ref.x[0], s_ref.y[0], s_ref.z[0], s_ref.psi[0]]);
    v.extend(o.u);
    v.extend([o.s_z, o.s_phi, o.s_theta, o.s_psi]);
    v.extend([o.gains.c_z, o.gains.eps_z, o.gains.c_psi, o.gains.eps_psi, o.alpha_z, o.alpha_psi, o.phi_d, o.theta_d]);
    v
}

fn flight_row(s: &FlightSample) -> Vec<f64> {
    let mut v = core(&s.state, &s.reference, &s.output);
    v.extend(s.w_cmd);
    v.extend(s.rotor_speeds);
    v.push(f64::from(u8::from(s.rotors_saturated)));
    v
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A closed-loop instance named "plant" (the name `assert_rejected` expects), parameters set
/// by `setup` before initialization, initialized at t = 0.
fn instance(setup: &dyn Fn(&Fmu)) -> Fmu {
    let f = Fmu::of(cl::GUID, "plant", false);
    setup(&f);
    f.init(0.0, None);
    f
}

#[test]
fn the_defaults_are_sim_run_sample_for_sample() {
    let mut sim = SimConfig::paper(Method::ImprovedBp, PlantParams::TABLE1);
    sim.t_end_s = 3.0;
    let mut want = Vec::new();
    run(&sim, |s| want.push(core(&s.state, &s.reference, &s.output))).unwrap();
    let f = instance(&|_| {});
    let got = f.record(&RECORDED, want.len() - 1, 1e-3);
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(bits(&g[..32]), bits(w), "sample {k}");
        // Direct actuation: no rotor commands, speeds or saturation.
        assert!(g[32..41].iter().all(|v| *v == 0.0), "sample {k}: {:?}", &g[32..41]);
        assert_eq!(g[at(vr::n_samples)], (k + 1) as f64);
    }
    // The body rates and attitude are those of the paper state.
    let (s, pq) = f.get_real(&[vr::p, vr::q, vr::r, vr::q0, vr::q1, vr::q2, vr::q3]);
    assert_eq!(s, OK);
    let q = pq[3..].iter().map(|v| v * v).sum::<f64>();
    assert!((q - 1.0).abs() < 1e-15, "|q|^2 = {q}");
}

/// Rigid body, rotors with a 20 ms motor lag, drag, a gust from 0.5 s to 1.5 s and turbulence,
/// sensor noise and a delay of one period, control period 2 ms, RK4 step 0.5 ms: the
/// FlightConfig, written out from the domain types.
fn configured() -> FlightConfig {
    let mut airframe = paper_table1();
    airframe.rotors.tau_motor_s = 0.02;
    airframe.drag = DragParams { linear: [0.3, 0.3, 0.4], quadratic: [0.05, 0.05, 0.08], angular: [0.01, 0.01, 0.02] };
    FlightConfig {
        controller: ControllerConfig::paper(Method::ImprovedBp),
        plant: PlantOptions {
            dynamics: Dynamics::RigidBody,
            actuation: Actuation::Rotors,
            airframe,
            wind: WindParams {
                mean: [1.0, 0.5, 0.0],
                gust: GustParams { start_s: 0.5, duration_s: 1.0, amplitude: [2.0, -1.0, 0.5] },
                turbulence: DrydenParams {
                    sigma: [0.5, 0.4, 0.3],
                    length_m: [50.0, 60.0, 40.0],
                    airspeed_m_s: 3.0,
                    sample_s: 0.01,
                    seed: 4_294_967_295,
                    form: DrydenForm::MilF8785c,
                },
            },
            sensors: SensorParams {
                sigma_pos: 1e-3,
                sigma_angle: 2e-3,
                sigma_vel: 3e-3,
                sigma_rate: 4e-3,
                delay: 1,
                seed: 7,
                ..SensorParams::PERFECT
            },
            ground: false,
            max_step_s: 0.5e-3,
            initial_rotor_speeds: None,
        },
        trajectory: Trajectory::table3(),
        period_s: 2e-3,
        x0: State::zeros(),
    }
}

/// The FMU parameters of [`configured`].
fn set_configured(f: &Fmu) {
    f.set_integer_ok(vr::dynamics, 2);
    f.set_integer_ok(vr::actuation, 2);
    f.set_real_ok(vr::tau_motor, 0.02);
    for (v, x) in [
        (vr::drag_lin_x, 0.3),
        (vr::drag_lin_y, 0.3),
        (vr::drag_lin_z, 0.4),
        (vr::drag_quad_x, 0.05),
        (vr::drag_quad_y, 0.05),
        (vr::drag_quad_z, 0.08),
        (vr::drag_ang_x, 0.01),
        (vr::drag_ang_y, 0.01),
        (vr::drag_ang_z, 0.02),
        (vr::wind_mean_x, 1.0),
        (vr::wind_mean_y, 0.5),
        (vr::gust_start, 0.5),
        (vr::gust_duration, 1.0),
        (vr::gust_amp_x, 2.0),
        (vr::gust_amp_y, -1.0),
        (vr::gust_amp_z, 0.5),
        (vr::turb_sigma_u, 0.5),
        (vr::turb_sigma_v, 0.4),
        (vr::turb_sigma_w, 0.3),
        (vr::turb_length_u, 50.0),
        (vr::turb_length_v, 60.0),
        (vr::turb_length_w, 40.0),
        (vr::turb_airspeed, 3.0),
        (vr::turb_sample, 0.01),
        (vr::noise_pos, 1e-3),
        (vr::noise_angle, 2e-3),
        (vr::noise_vel, 3e-3),
        (vr::noise_rate, 4e-3),
        (vr::control_period, 2e-3),
        (vr::max_step, 0.5e-3),
    ] {
        f.set_real_ok(v, x);
    }
    // -1 is the seed 2^32 - 1 (its 32-bit pattern).
    f.set_integer_ok(vr::turb_seed, -1);
    f.set_integer_ok(vr::turb_form, 1);
    f.set_integer_ok(vr::sensor_delay, 1);
    f.set_integer_ok(vr::sensor_seed, 7);
}

#[test]
fn a_configured_run_is_flight_fly_bit_for_bit() {
    let cfg = configured();
    let mut want = Vec::new();
    fly(&cfg, 3.0, |s| want.push(flight_row(s))).unwrap();
    assert_eq!(want.len(), 1501);
    // Communication step 10 ms = 5 control periods: every fifth sample is seen.
    let f = instance(&set_configured);
    let got = f.record(&RECORDED, 300, 1e-2);
    for (i, g) in got.iter().enumerate() {
        assert_eq!(bits(&g[..41]), bits(&want[5 * i]), "communication point {i} (sample {})", 5 * i);
    }
    // The options act: the rotors lag, the noisy controller differs from the paper loop.
    let last = got.last().unwrap();
    assert!(last[at(vr::rotor1_speed)] != last[at(vr::w1)]);
    assert!(last[at(vr::rotor1_speed)] > 100.0);
}

#[test]
fn a_state_saved_mid_gust_continues_bit_for_bit() {
    let f = instance(&set_configured);
    // Host wind too, held over each step.
    assert_eq!(f.set_real(&[vr::wind_x, vr::wind_y, vr::wind_z], &[0.3, -0.2, 0.1]), OK);
    f.record(&RECORDED, 100, 1e-2); // to t = 1.0 s, mid-gust
    let mut s: fmi2FMUstate = ptr::null_mut();
    assert_eq!(f.get_state(&mut s), OK, "{:?}", f.logs());
    let bytes = f.serialize_state(s);
    let want = f.record(&RECORDED, 50, 1e-2);
    // Rewind the same instance.
    assert_eq!(f.set_state(s), OK, "{:?}", f.logs());
    assert_eq!(bits(&want.concat()), bits(&f.record(&RECORDED, 50, 1e-2).concat()), "rewound instance");
    assert_eq!(f.free_state(&mut s), OK);
    // A fresh instance from the serialized bytes.
    let g = Fmu::of(cl::GUID, "fresh", false);
    g.restore(&bytes);
    assert_eq!(g.time(), 1.0);
    let got = g.record(&RECORDED, 50, 1e-2);
    for (i, (a, b)) in got.iter().zip(&want).enumerate() {
        assert_eq!(bits(a), bits(b), "communication point {i} after the restore");
    }
    // A different host wind changes the continuation (the input is used and not saved as state).
    let h = Fmu::of(cl::GUID, "other wind", false);
    h.restore(&bytes);
    assert_eq!(h.set_real(&[vr::wind_x], &[-3.0]), OK);
    let other = h.record(&RECORDED, 50, 1e-2);
    assert_ne!(bits(&other.last().unwrap()[..12]), bits(&want.last().unwrap()[..12]));
}

#[test]
fn the_running_max_min_and_saturation_metrics_are_their_recomputation() {
    // Rotor speed limits just above hover (519 rad/s), so that the mixer saturates at times.
    let f = instance(&|f| {
        set_configured(f);
        f.set_real_ok(vr::w_max, 560.0);
    });
    let h = 2e-3; // one control period: every sample is seen
    let rows = f.record(&RECORDED, 1500, h);
    let (mut max_e, mut min_z, mut n_sat) = ([0.0f64; 3], f64::INFINITY, 0.0);
    for (k, r) in rows.iter().enumerate() {
        for (i, (d, a)) in [(vr::x_d, vr::x), (vr::y_d, vr::y), (vr::z_d, vr::z)].into_iter().enumerate() {
            max_e[i] = max_e[i].max((r[at(d)] - r[at(a)]).abs());
        }
        min_z = min_z.min(r[at(vr::z)]);
        n_sat += r[at(vr::rotors_saturated)];
        let got = [r[at(vr::max_abs_ex)], r[at(vr::max_abs_ey)], r[at(vr::max_abs_ez)], r[at(vr::min_z)]];
        assert_eq!(bits(&got), bits(&[max_e[0], max_e[1], max_e[2], min_z]), "sample {k}");
        assert_eq!(r[at(vr::sat_fraction)].to_bits(), (n_sat / (k + 1) as f64).to_bits(), "sample {k}");
    }
    let frac = rows.last().unwrap()[at(vr::sat_fraction)];
    assert!(frac > 0.0 && frac < 1.0, "sat_fraction {frac}: the test should see both");
    assert!(min_z < 0.0, "the start sinks a little: min_z {min_z}");
}

#[test]
fn invalid_values_are_refused_naming_variable_and_value() {
    let f = Fmu::of(cl::GUID, "plant", false);
    let before = f.snapshot();
    let st = f.set_integer(&[vr::vehicle], &[9]);
    f.assert_rejected("vehicle = 9", st, &["vehicle", "9"], &before);
    let st = f.set_real(&[vr::tau_motor], &[-1.0]);
    f.assert_rejected("tau_motor = -1", st, &["tau_motor", "-1"], &before);
    let st = f.set_integer(&[vr::sensor_delay], &[101]);
    f.assert_rejected("sensor_delay = 101", st, &["sensor_delay", "101"], &before);
    let st = f.set_real(&[vr::noise_pos], &[f64::NAN]);
    f.assert_rejected("noise_pos = NaN", st, &["noise_pos", "NaN"], &before);

    // Cross-parameter rules: checked when entering initialization, naming both values.
    assert_eq!(f.set_real(&[vr::w_min, vr::w_max], &[600.0, 600.0]), OK);
    let before = f.snapshot();
    let st = f.enter_init();
    f.assert_rejected("w_min = w_max", st, &["w_min = 600", "w_max = 600", "w_min must be below w_max"], &before);
    assert_eq!(f.set_real(&[vr::w_min, vr::w_max], &[0.0, 10000.0]), OK);
    // A gust needs a duration: declared min > 0, as in QuadrotorPlant.
    let before = f.snapshot();
    let st = f.set_real(&[vr::gust_duration], &[0.0]);
    f.assert_rejected("gust_duration = 0", st, &["gust_duration", "0"], &before);
    assert_eq!(f.set_integer(&[vr::rotor3_dir], &[0]), OK);
    let before = f.snapshot();
    let st = f.enter_init();
    f.assert_rejected("rotor3_dir = 0", st, &["rotor3_dir = 0"], &before);
    // A singular rotor geometry under rotor actuation: all rotors on the x axis.
    assert_eq!(f.set_integer(&[vr::rotor3_dir, vr::actuation], &[1, 2]), OK);
    assert_eq!(f.set_real(&[vr::rotor1_y, vr::rotor3_y], &[0.0, 0.0]), OK);
    let before = f.snapshot();
    let st = f.enter_init();
    f.assert_rejected("singular rotors", st, &["rotor1_y = 0", "k_thrust"], &before);
    // Set right, it initializes and steps.
    assert_eq!(f.set_real(&[vr::rotor1_y, vr::rotor3_y], &[0.21, -0.21]), OK);
    f.init(0.0, None);
    f.step_ok(0.0, 1e-2);

    // A preset ignores the explicit parameters: refused ones included.
    let g = instance(&|g| {
        g.set_integer_ok(vr::vehicle, 3);
        g.set_real_ok(vr::w_min, 50.0);
        g.set_real_ok(vr::w_max, 10.0);
    });
    g.step_ok(0.0, 1e-2);
}

/// A preset flies its own airframe with the controller's nominal model set to it: the
/// Crazyflie with rigid-body dynamics and rotors tracks the path (no model error), and the
/// explicit airframe parameters do not matter.
#[test]
fn a_preset_flies_without_model_error() {
    let fly_cf = |extra: &dyn Fn(&Fmu)| {
        let f = instance(&|f| {
            f.set_integer_ok(vr::vehicle, 3);
            f.set_integer_ok(vr::dynamics, 2);
            f.set_integer_ok(vr::actuation, 2);
            extra(f);
        });
        f.record(&RECORDED, 200, 1e-2)
    };
    let a = fly_cf(&|_| {});
    let b = fly_cf(&|f| {
        for v in [vr::m, vr::Ix, vr::ctrl_m, vr::ctrl_Ix, vr::k_thrust] {
            f.set_real_ok(v, 3.0);
        }
    });
    assert_eq!(bits(&a.concat()), bits(&b.concat()));
    let last = a.last().unwrap();
    let ez = (last[at(vr::z_d)] - last[at(vr::z)]).abs();
    assert!(ez < 0.05, "Crazyflie height error after 2 s: {ez} m");
    // Hover of the Crazyflie: about 1733 rad/s.
    assert!((1000.0..2500.0).contains(&last[at(vr::rotor1_speed)]), "{}", last[at(vr::rotor1_speed)]);
}

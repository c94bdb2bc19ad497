//! The plant options of issue 14 through the exported C functions (docs/plant-options.md):
//! the defaults are the paper plant bit for bit, every Enumeration value and option is accepted
//! and acts as documented, FMU states carry the generators, and invalid values are refused.

mod common;

use common::*;
use quadrotor::control::frames::body_rates_from_euler;
use quadrotor::control::mixer::{Mixer, MixerParams};
use quadrotor::dynamics::plant::{Actuation, PlantInputs, PlantOptions, Vehicle};
use quadrotor::dynamics::vehicles::Preset;
use quadrotor::dynamics::{advance, PlantParams, State};

const H: f64 = 1e-3;

/// The 15 measured outputs, in the domain's channel order.
const MEAS: [u32; 15] = [
    vr::meas_x,
    vr::meas_y,
    vr::meas_z,
    vr::meas_phi,
    vr::meas_theta,
    vr::meas_psi,
    vr::meas_x_dot,
    vr::meas_y_dot,
    vr::meas_z_dot,
    vr::meas_phi_dot,
    vr::meas_theta_dot,
    vr::meas_psi_dot,
    vr::meas_p,
    vr::meas_q,
    vr::meas_r,
];
const PQR: [u32; 3] = [vr::p, vr::q, vr::r];
const QUAT: [u32; 4] = [vr::q0, vr::q1, vr::q2, vr::q3];
const SPEEDS: [u32; 4] = [vr::rotor1_speed, vr::rotor2_speed, vr::rotor3_speed, vr::rotor4_speed];
const WIND_MODEL: [u32; 3] = [vr::wind_model_x, vr::wind_model_y, vr::wind_model_z];
const W_CMD: [u32; 4] = [vr::w1, vr::w2, vr::w3, vr::w4];

/// Parameter values to set before initialization.
#[derive(Default, Clone)]
struct Setup {
    ints: Vec<(u32, i32)>,
    reals: Vec<(u32, f64)>,
    bools: Vec<(u32, bool)>,
}

// The builder takes `&self` and returns a copy: consuming `mut self` builders called inside
// closures that take a `Setup` by value were miscompiled by rustc 1.95.0 at opt-level 3 (a
// use after free of the Vec buffers, seen with valgrind; fine at opt-level 1).
impl Setup {
    fn int(&self, vr: u32, v: i32) -> Setup {
        let mut s = self.clone();
        s.ints.push((vr, v));
        s
    }
    fn real(&self, vr: u32, v: f64) -> Setup {
        let mut s = self.clone();
        s.reals.push((vr, v));
        s
    }
    fn bool(&self, vr: u32, v: bool) -> Setup {
        let mut s = self.clone();
        s.bools.push((vr, v));
        s
    }
    /// Set the values on an instantiated FMU.
    fn apply(&self, fmu: &Fmu) {
        for &(vr, v) in &self.ints {
            assert_eq!(fmu.set_integer(&[vr], &[v]), OK, "set integer {vr} = {v}: {:?}", fmu.logs());
        }
        for &(vr, v) in &self.reals {
            assert_eq!(fmu.set_real(&[vr], &[v]), OK, "set real {vr} = {v}: {:?}", fmu.logs());
        }
        for &(vr, v) in &self.bools {
            assert_eq!(fmu.set_boolean(&[vr], &[v as i32]), OK, "set boolean {vr} = {v}: {:?}", fmu.logs());
        }
    }
    /// A plant with these values, initialized at t = 0.
    fn fmu(&self) -> Fmu {
        let fmu = Fmu::new();
        self.apply(&fmu);
        fmu.init(0.0, None);
        fmu
    }
}

fn reals(fmu: &Fmu, vrs: &[u32]) -> Vec<f64> {
    let (s, v) = fmu.get_real(vrs);
    assert_eq!(s, OK, "fmi2GetReal: {:?}", fmu.logs());
    v
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// A manoeuvre with thrust near the weight and torques on every axis.
fn manoeuvre(t: f64, p: &PlantParams, a: f64) -> [f64; 4] {
    [
        p.m_kg * p.g * (1.0 + 0.05 * (0.7 * t).sin()),
        a * (3.0 * t).sin(),
        a * 0.7 * (2.0 * t).cos(),
        a * 1.5 * (1.5 * t).sin(),
    ]
}

/// Every Real output of the FMU after each of `n` steps of `h`, `inputs(t)` set before each.
fn trace(fmu: &Fmu, n: usize, h: f64, inputs: impl Fn(f64) -> Vec<(u32, f64)>) -> Vec<Vec<f64>> {
    let outs: Vec<u32> =
        VARIABLES.iter().filter(|v| v.causality == fmi2_slave::model::Causality::Output).map(|v| v.vr).collect();
    let t0 = fmu.time();
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let t = t0 + k as f64 * h;
        for (vr, v) in inputs(t) {
            assert_eq!(fmu.set_real(&[vr], &[v]), OK, "{:?}", fmu.logs());
        }
        fmu.step_ok(fmu.time(), h);
        rows.push(reals(fmu, &outs));
    }
    rows
}

/// The position of output `name` in a row of [`trace`].
fn output_index(name: &str) -> usize {
    VARIABLES
        .iter()
        .filter(|v| v.causality == fmi2_slave::model::Causality::Output)
        .position(|v| v.name == name)
        .unwrap()
}

fn u_inputs(u: [f64; 4]) -> Vec<(u32, f64)> {
    INPUTS.iter().copied().zip(u).collect()
}

// -------------------------------------------------------------------------------------------
// Defaults
// -------------------------------------------------------------------------------------------

#[test]
fn the_defaults_are_the_paper_plant_bit_for_bit() {
    let p = PlantParams::TABLE1;
    let x0 = [0.5, -0.2, 1.0, 0.05, -0.03, 0.2, 0.1, 0.0, -0.1, 0.02, 0.01, -0.05];
    let fmu = Fmu::new();
    assert_eq!(fmu.set_real(&OUTPUTS, &x0), OK);
    fmu.init(0.0, None);
    let mut x = State::from_column_slice(&x0);
    // Step sizes 1 ms and 2.5 ms (three sub-steps), so that the sub-stepping is the same too.
    let mut t = 0.0;
    for k in 0..2000 {
        let h = if k % 7 == 3 { 2.5e-3 } else { H };
        let u = manoeuvre(t, &p, 0.3);
        fmu.set_inputs(u);
        fmu.step_ok(fmu.time(), h);
        advance(&p, &mut x, &u, fmu.time() - h, h, 1e-3).unwrap();
        t = fmu.time();
        let out = fmu.outputs();
        assert_eq!(bits(&out), bits(x.as_slice()), "step {k}: the default plant left dynamics::advance");
        // The measurements are the truth, the rotors do not turn, no internal wind.
        let meas = reals(&fmu, &MEAS);
        assert_eq!(bits(&meas[..12]), bits(&out), "step {k}: meas_* are not the state");
        let pqr = body_rates_from_euler(out[3], out[4], [out[9], out[10], out[11]]);
        assert_eq!(bits(&reals(&fmu, &PQR)), bits(&pqr), "step {k}: p q r");
        assert_eq!(bits(&meas[12..]), bits(&pqr), "step {k}: meas_p meas_q meas_r");
        assert_eq!(reals(&fmu, &SPEEDS), [0.0; 4]);
        assert_eq!(reals(&fmu, &WIND_MODEL), [0.0; 3]);
    }
    let q = reals(&fmu, &QUAT);
    let norm: f64 = q.iter().map(|v| v * v).sum();
    assert!((norm - 1.0).abs() < 1e-15, "quaternion norm² {norm}");
}

#[test]
fn the_defaults_equal_the_domain_vehicle_with_default_options() {
    // Every explicit default parameter is the domain's paper preset (vehicle 1 + rotors is the
    // documented paper rotor model): the same trace bit for bit, rotors on.
    let fmu = Setup::default().int(vr::actuation, 2).fmu();
    let opts = PlantOptions { actuation: Actuation::Rotors, ..PlantOptions::paper() };
    assert_eq!(opts.airframe, Preset::PaperTable1.airframe());
    let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
    let hover = v.rotor_speeds();
    assert_eq!(bits(&reals(&fmu, &SPEEDS)), bits(&hover), "initial speeds are the hover speeds");
    for k in 0..1000 {
        let t = k as f64 * H;
        let w = [0, 1, 2, 3].map(|i| hover[i] * (1.0 + 0.01 * (t * (i + 1) as f64).sin()));
        assert_eq!(fmu.set_real(&W_CMD, &w), OK);
        fmu.step_ok(t, H);
        v.step(t, H, &PlantInputs { w_cmd: w, ..Default::default() }).unwrap();
        assert_eq!(bits(&fmu.outputs()), bits(v.state12().as_slice()), "step {k}");
        assert_eq!(bits(&reals(&fmu, &SPEEDS)), bits(&v.rotor_speeds()), "step {k}");
    }
}

// -------------------------------------------------------------------------------------------
// Each option
// -------------------------------------------------------------------------------------------

#[test]
fn rigid_body_hover_holds_still_and_a_manoeuvre_departs_from_the_paper_model() {
    let p = PlantParams::TABLE1;
    let fmu = Setup::default().int(vr::dynamics, 2).real(vr::z, 1.0).fmu();
    fmu.set_inputs([p.m_kg * p.g, 0.0, 0.0, 0.0]);
    for k in 0..2000 {
        fmu.step_ok(k as f64 * H, H);
    }
    let out = fmu.outputs();
    // (m g)/m may differ from g by an ulp: only rounding remains (docs/plant-options.md §10).
    assert!((out[2] - 1.0).abs() < 1e-12 && out[8].abs() < 1e-12, "hover drifted: {out:?}");
    for i in [0, 1, 3, 4, 5, 6, 7, 9, 10, 11] {
        assert_eq!(out[i], 0.0, "output {i} moved in hover: {out:?}");
    }
    assert_eq!(reals(&fmu, &QUAT), [1.0, 0.0, 0.0, 0.0]);

    // Under torques on every axis the two models differ at second order in the amplitude.
    let run = |dynamics| {
        let fmu = Setup::default().int(vr::dynamics, dynamics).fmu();
        trace(&fmu, 2000, H, |t| u_inputs(manoeuvre(t, &p, 0.3))).pop().unwrap()
    };
    let (paper, rigid) = (run(1), run(2));
    let diff = (0..12).map(|i| (paper[i] - rigid[i]).abs()).fold(0.0, f64::max);
    let scale = (0..12).map(|i| paper[i].abs()).fold(0.0, f64::max);
    assert!(diff > 1e-6 * scale && diff < 0.05 * scale, "rigid body vs paper: {diff} (scale {scale})");
    // p q r are the body rates of the rigid state, and its quaternion is a unit one.
    let fmu = Setup::default().int(vr::dynamics, 2).fmu();
    trace(&fmu, 500, H, |t| u_inputs(manoeuvre(t, &p, 0.3)));
    let (out, pqr) = (fmu.outputs(), reals(&fmu, &PQR));
    let from_euler = body_rates_from_euler(out[3], out[4], [out[9], out[10], out[11]]);
    for i in 0..3 {
        assert!((pqr[i] - from_euler[i]).abs() < 1e-12, "p q r {pqr:?} vs Euler rates {from_euler:?}");
    }
    let norm: f64 = reals(&fmu, &QUAT).iter().map(|v| v * v).sum();
    assert!((norm - 1.0).abs() < 1e-14);
}

#[test]
fn rotors_without_lag_equal_direct_actuation_with_the_mixers_speeds() {
    let p = PlantParams::TABLE1;
    let mixer = Mixer::new(MixerParams { thrust_max_n: 1e6, ..MixerParams::plus(p.l_m, p.d, 1e-5) }).unwrap();
    for dynamics in [1, 2] {
        let direct = Setup::default().int(vr::dynamics, dynamics).fmu();
        let rotors = Setup::default().int(vr::dynamics, dynamics).int(vr::actuation, 2).fmu();
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let t = k as f64 * H;
            let u = manoeuvre(t, &p, 0.3);
            let mix = mixer.mix(u[0], [p.l_m * u[1], p.l_m * u[2], p.d * u[3]]);
            assert!(!mix.saturated);
            direct.set_inputs(u);
            assert_eq!(rotors.set_real(&W_CMD, &mix.speed_rad_s), OK);
            direct.step_ok(t, H);
            rotors.step_ok(t, H);
            // No lag, within the limits: the rotors turn at the command.
            assert_eq!(bits(&reals(&rotors, &SPEEDS)), bits(&mix.speed_rad_s));
            let (a, b) = (direct.outputs(), rotors.outputs());
            for i in 0..12 {
                worst = worst.max((a[i] - b[i]).abs() / (1.0 + a[i].abs()));
            }
        }
        // sqrt then square per rotor: rounding of 1e-16 relative in U per step, accumulated.
        assert!(worst < 1e-11, "dynamics {dynamics}: rotors vs direct differ by {worst}");
        assert!(worst > 0.0 || dynamics == 1, "expected some rounding difference");
    }
}

#[test]
fn the_motor_lag_follows_its_exponential() {
    let tau = 0.05;
    let fmu = Setup::default().int(vr::actuation, 2).real(vr::tau_motor, tau).fmu();
    let w0 = reals(&fmu, &SPEEDS);
    let c = [600.0, 500.0, 450.0, 700.0];
    assert_eq!(fmu.set_real(&W_CMD, &c), OK);
    for k in 0..100 {
        fmu.step_ok(k as f64 * H, H);
    }
    let w = reals(&fmu, &SPEEDS);
    let e = (-0.1f64 / tau).exp();
    for i in 0..4 {
        let want = c[i] + (w0[i] - c[i]) * e;
        assert!((w[i] - want).abs() < 1e-10 * c[i], "rotor {i}: {} vs {want}", w[i]);
    }
    // Clamped to w_max.
    let fmu = Setup::default().int(vr::actuation, 2).real(vr::w_max, 550.0).fmu();
    assert_eq!(fmu.set_real(&W_CMD, &c), OK);
    fmu.step_ok(0.0, H);
    assert_eq!(reals(&fmu, &SPEEDS), [550.0, 500.0, 450.0, 550.0]);
}

#[test]
fn a_gust_moves_a_vehicle_with_drag_and_not_one_without() {
    let p = PlantParams::TABLE1;
    let gust = Setup::default()
        .real(vr::gust_start, 0.5)
        .real(vr::gust_duration, 1.0)
        .real(vr::gust_amp_x, 3.0)
        .real(vr::gust_amp_y, -1.0);
    let run = |s: Setup| {
        let fmu = s.fmu();
        let rows = trace(&fmu, 2000, H, |_| u_inputs([p.m_kg * p.g, 0.0, 0.0, 0.0]));
        (fmu, rows)
    };
    let (with_drag, rows) = run(gust.clone().real(vr::drag_lin_x, 0.5).real(vr::drag_lin_y, 0.5));
    let (ix, iy, iwx) = (output_index("x"), output_index("y"), output_index("wind_model_x"));
    // Still before the gust, the internal wind at its peak (t = 1 s, after step 1000) is the
    // amplitude, moved along the gust afterwards.
    assert_eq!(rows[498][ix], 0.0);
    assert!((rows[999][iwx] - 3.0).abs() < 1e-12, "wind at the gust peak {}", rows[999][iwx]);
    assert_eq!(rows[1999][iwx], 0.0);
    let out = with_drag.outputs();
    assert!(out[0] > 0.1 && out[6] > 0.05, "the gust did not push along x: {out:?}");
    assert!(out[1] < -0.03 && rows[1999][iy] == out[1], "the gust did not push along y: {out:?}");
    // Without drag the wind has no effect.
    let (without, _) = run(gust);
    assert_eq!(without.outputs()[0], 0.0);
    // The host's wind input acts as the mean wind, bit for bit.
    let drag = Setup::default().real(vr::drag_lin_x, 0.5).real(vr::drag_quad_x, 0.1);
    let (mean, _) = run(drag.clone().real(vr::wind_mean_x, 2.0));
    let host = drag.fmu();
    trace(&host, 2000, H, |_| {
        let mut i = u_inputs([p.m_kg * p.g, 0.0, 0.0, 0.0]);
        i.push((vr::wind_x, 2.0));
        i
    });
    assert_eq!(bits(&mean.outputs()), bits(&host.outputs()));
    assert!(mean.outputs()[6] > 0.5);
}

#[test]
fn angular_drag_damps_the_rotation() {
    let fmu = Setup::default().real(vr::drag_ang_z, 0.5).real(vr::psi_dot, 1.0).fmu();
    for k in 0..1000 {
        fmu.step_ok(k as f64 * H, H);
    }
    // Iz ψ̈ = −k ψ̇ (level): ψ̇ = e^(−k t/Iz).
    let want = (-0.5f64 / 2.2).exp();
    assert!((fmu.outputs()[11] - want).abs() < 1e-10, "{} vs {want}", fmu.outputs()[11]);
}

#[test]
fn turbulence_is_reproducible_per_seed_and_form() {
    let turb = |seed: i32, form: i32| {
        let fmu = Setup::default()
            .real(vr::turb_sigma_u, 1.0)
            .real(vr::turb_sigma_v, 0.8)
            .real(vr::turb_sigma_w, 0.5)
            .real(vr::turb_length_u, 20.0)
            .real(vr::turb_airspeed, 5.0)
            .real(vr::turb_sample, 0.01)
            .real(vr::drag_lin_x, 0.3)
            .real(vr::drag_lin_z, 0.3)
            .int(vr::turb_seed, seed)
            .int(vr::turb_form, form)
            .fmu();
        let rows = trace(&fmu, 1000, H, |_| u_inputs([PlantParams::TABLE1.m_kg * 9.8, 0.0, 0.0, 0.0]));
        rows.into_iter().flatten().collect::<Vec<f64>>()
    };
    let a = turb(7, 1);
    assert_eq!(bits(&a), bits(&turb(7, 1)), "same seed, same run");
    assert_ne!(bits(&a), bits(&turb(8, 1)), "another seed");
    assert_ne!(bits(&a), bits(&turb(-7, 1)), "a negative seed is another seed");
    assert_ne!(bits(&a), bits(&turb(7, 2)), "the first-order form");
    // The internal wind changes every sample (10 steps) and is held in between.
    let fmu = Setup::default().real(vr::turb_sigma_u, 1.0).fmu();
    let mut winds = Vec::new();
    for k in 0..40 {
        fmu.step_ok(k as f64 * H, H);
        winds.push(reals(&fmu, &WIND_MODEL));
    }
    assert_eq!(winds[0], winds[8]);
    assert_ne!(winds[8], winds[9]);
    assert_eq!(winds[9], winds[18]);
    assert_ne!(winds[18], winds[19]);
}

fn noisy(seed: i32, delay: i32) -> Setup {
    Setup::default()
        .real(vr::noise_pos, 0.01)
        .real(vr::noise_angle, 0.002)
        .real(vr::noise_vel, 0.05)
        .real(vr::noise_rate, 0.003)
        .int(vr::sensor_seed, seed)
        .int(vr::sensor_delay, delay)
}

/// The measurements and the truth (12 states, p q r) after each of `n` steps of a manoeuvre.
fn measure(s: &Setup, n: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let fmu = s.fmu();
    let p = PlantParams::TABLE1;
    let (mut meas, mut truth) = (vec![reals(&fmu, &MEAS)], vec![]);
    let mut t0 = fmu.outputs().to_vec();
    t0.extend(reals(&fmu, &PQR));
    truth.push(t0);
    for k in 0..n {
        let t = k as f64 * H;
        fmu.set_inputs(manoeuvre(t, &p, 0.3));
        fmu.step_ok(t, H);
        meas.push(reals(&fmu, &MEAS));
        let mut x = fmu.outputs().to_vec();
        x.extend(reals(&fmu, &PQR));
        truth.push(x);
    }
    (meas, truth)
}

#[test]
fn sensor_noise_reproduces_per_seed_and_has_its_sigma() {
    let n = 4000;
    let (a, truth) = measure(&noisy(5, 0), n);
    let (b, truth_b) = measure(&noisy(5, 0), n);
    assert_eq!(a, b, "same seed, same measurements");
    let (c, truth_c) = measure(&noisy(6, 0), n);
    assert_ne!(a, c, "another seed, other measurements");
    // The noise does not feed back: the truth is the noise-free plant's.
    let (_, clean) = measure(&Setup::default(), n);
    assert_eq!(truth, truth_b);
    assert_eq!(truth, truth_c);
    assert_eq!(truth, clean);
    // The sample standard deviation per channel, within 4.5 standard errors σ/√(2N).
    let sigma = [0.01, 0.01, 0.01, 0.002, 0.002, 0.002, 0.05, 0.05, 0.05, 0.003, 0.003, 0.003, 0.003, 0.003, 0.003];
    for ch in 0..15 {
        let e: Vec<f64> = (0..=n).map(|k| a[k][ch] - truth[k][ch]).collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let sd = (e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt();
        let se = sigma[ch] / (2.0 * e.len() as f64).sqrt();
        assert!((sd - sigma[ch]).abs() < 4.5 * se, "channel {ch}: sd {sd} vs σ {}", sigma[ch]);
        assert!(mean.abs() < 4.5 * sigma[ch] / (e.len() as f64).sqrt(), "channel {ch}: mean {mean}");
    }
    // A bias shifts its channel only.
    let (biased, _) = measure(&Setup::default().real(vr::bias_q, 0.25).real(vr::bias_z, -1.0), 10);
    let (plain, _) = measure(&Setup::default(), 10);
    for k in 0..=10 {
        for ch in 0..15 {
            let shift = match ch {
                2 => -1.0,
                13 => 0.25,
                _ => 0.0,
            };
            assert_eq!(biased[k][ch], plain[k][ch] + shift, "sample {k} channel {ch}");
        }
    }
}

#[test]
fn a_sensor_delay_of_n_shifts_the_measurements_by_n_samples() {
    for delay in [1, 3, 100] {
        for seed_noise in [false, true] {
            let s = |d| if seed_noise { noisy(9, d) } else { Setup::default().int(vr::sensor_delay, d) };
            let (undelayed, truth) = measure(&s(0), 300);
            let (delayed, _) = measure(&s(delay), 300);
            let n = delay as usize;
            for k in 0..=300usize {
                let want = &undelayed[k.saturating_sub(n)];
                assert_eq!(bits(&delayed[k]), bits(want), "delay {delay}, noise {seed_noise}, sample {k}");
            }
            if !seed_noise {
                assert_eq!(undelayed, truth);
            }
        }
    }
}

#[test]
fn the_floor_keeps_z_at_or_above_zero() {
    let fall = |ground| {
        let fmu = Setup::default().real(vr::z, 1.0).bool(vr::ground, ground).fmu();
        let mut lowest = f64::MAX;
        for k in 0..1500 {
            fmu.step_ok(k as f64 * H, H);
            lowest = lowest.min(fmu.outputs()[2]);
        }
        (fmu.outputs(), lowest)
    };
    let (on_floor, lowest) = fall(true);
    assert_eq!(lowest, 0.0);
    assert_eq!((on_floor[2], on_floor[8]), (0.0, 0.0), "the vehicle rests on the floor: {on_floor:?}");
    let (b, _) = fall(false);
    assert!(b[2] < -5.0, "without the floor it falls through: {b:?}");
    let fmu = Setup::default().bool(vr::ground, true).fmu();
    assert_eq!(fmu.get_boolean(&[vr::ground]), (OK, vec![1]));
}

#[test]
fn the_presets_replace_the_explicit_airframe() {
    // vehicle = 2: 1 kg, so U1 = 9.8 N hovers (the explicit m = 1.1 kg would sink).
    let hover = |s: Setup| {
        let fmu = s.real(vr::z, 1.0).fmu();
        fmu.set_inputs([9.8, 0.0, 0.0, 0.0]);
        for k in 0..1000 {
            fmu.step_ok(k as f64 * H, H);
        }
        fmu.outputs()[2]
    };
    assert!((hover(Setup::default().int(vr::vehicle, 2)) - 1.0).abs() < 1e-12);
    assert!(hover(Setup::default()) < 0.9);
    // The explicit m, inertia, rotor and drag parameters are ignored with a preset; g is not.
    for vehicle in [2, 3] {
        let run = |s: Setup| {
            let fmu = s.int(vr::vehicle, vehicle).int(vr::actuation, 2).int(vr::dynamics, 2).fmu();
            let w0 = reals(&fmu, &SPEEDS);
            trace(&fmu, 500, H, |t| {
                let w = w0.iter().enumerate().map(|(i, w)| w * (1.0 + 0.02 * (3.0 * t + i as f64).sin()));
                W_CMD.iter().copied().zip(w).collect()
            })
        };
        let base = run(Setup::default());
        let ignored = Setup::default()
            .real(vr::m, 5.0)
            .real(vr::Ix, 3.0)
            .real(vr::k_thrust, 1.0)
            .real(vr::tau_motor, 1.0)
            .real(vr::w_max, 1.0)
            .real(vr::drag_lin_x, 9.0)
            .real(vr::rotor1_x, 1.0)
            .int(vr::rotor1_dir, -1);
        assert_eq!(base, run(ignored), "vehicle {vehicle}: an explicit airframe parameter was used");
        assert_ne!(base, run(Setup::default().real(vr::g, 9.81)), "vehicle {vehicle}: g must act");
    }
    // The Crazyflie hovers at its hover speeds under rigid-body dynamics, with its motor lag.
    let fmu = Setup::default().int(vr::vehicle, 3).int(vr::actuation, 2).int(vr::dynamics, 2).real(vr::z, 1.0).fmu();
    let w = reals(&fmu, &SPEEDS);
    let k = 2.3e-8;
    let hover_w = (0.0282f64 * 9.8 / (4.0 * k)).sqrt();
    for wi in &w {
        assert!((wi - hover_w).abs() < 1e-9 * hover_w, "hover speed {wi} vs {hover_w}");
    }
    assert_eq!(fmu.set_real(&W_CMD, &w), OK);
    for k in 0..2000 {
        fmu.step_ok(k as f64 * H, H);
    }
    let out = fmu.outputs();
    assert!((out[2] - 1.0).abs() < 1e-9 && out[3].abs() < 1e-9 && out[4].abs() < 1e-9, "{out:?}");
}

// -------------------------------------------------------------------------------------------
// FMU state, reset, start values, start time
// -------------------------------------------------------------------------------------------

fn everything(dynamics: i32) -> Setup {
    noisy(3, 4)
        .int(vr::dynamics, dynamics)
        .int(vr::actuation, 2)
        .real(vr::tau_motor, 0.03)
        .real(vr::drag_lin_x, 0.4)
        .real(vr::drag_lin_y, 0.4)
        .real(vr::drag_quad_z, 0.1)
        .real(vr::drag_ang_x, 0.01)
        .real(vr::wind_mean_x, 1.0)
        .real(vr::gust_start, 0.2)
        .real(vr::gust_duration, 0.6)
        .real(vr::gust_amp_y, 2.0)
        .real(vr::turb_sigma_u, 0.7)
        .real(vr::turb_sigma_v, 0.7)
        .real(vr::turb_sigma_w, 0.3)
        .real(vr::turb_sample, 2.5e-3)
        .int(vr::turb_seed, 11)
        .real(vr::bias_x, 0.1)
        .bool(vr::ground, true)
        .real(vr::z, 0.5)
}

fn wiggle(t: f64) -> Vec<(u32, f64)> {
    let w = [0, 1, 2, 3].map(|i| 520.0 + 15.0 * (2.0 * t + i as f64).sin());
    let mut v: Vec<(u32, f64)> = W_CMD.iter().copied().zip(w).collect();
    v.push((vr::wind_z, 0.3 * t));
    v
}

#[test]
fn save_mid_gust_and_restore_continues_bit_for_bit() {
    for dynamics in [1, 2] {
        let s = everything(dynamics);
        let fmu = s.fmu();
        trace(&fmu, 500, H, wiggle); // t = 0.5 s: in the gust
        let snap = fmu.snapshot();
        let t = fmu.time();
        let first = trace(&fmu, 400, H, wiggle);
        // The same instance, restored.
        fmu.restore(&snap);
        assert_eq!(fmu.time(), t);
        assert_eq!(first, trace(&fmu, 400, H, wiggle), "dynamics {dynamics}: restored in place");
        // A fresh instance of the same options, restored.
        let other = s.fmu();
        trace(&other, 3, H, wiggle);
        other.restore(&snap);
        assert_eq!(first, trace(&other, 400, H, wiggle), "dynamics {dynamics}: restored elsewhere");
        // And a run that never saved.
        let straight = s.fmu();
        trace(&straight, 500, H, wiggle);
        assert_eq!(first, trace(&straight, 400, H, wiggle), "dynamics {dynamics}: never saved");
    }
}

#[test]
fn reset_start_values_and_start_time() {
    // Reset after an options run: the defaults again, as a fresh instance.
    let fmu = everything(2).fmu();
    trace(&fmu, 100, H, wiggle);
    assert_eq!(fmu.reset(), OK);
    fmu.init(0.0, None);
    let fresh = Fmu::initialized();
    let p = PlantParams::TABLE1;
    assert_eq!(
        trace(&fmu, 300, H, |t| u_inputs(manoeuvre(t, &p, 0.3))),
        trace(&fresh, 300, H, |t| u_inputs(manoeuvre(t, &p, 0.3)))
    );

    // A start value set during initialization, after the model was configured, is the start.
    let fmu = Fmu::new();
    assert_eq!(fmu.set_integer(&[vr::dynamics], &[2]), OK);
    assert_eq!(fmu.setup(None, 0.0, None), OK);
    assert_eq!(fmu.enter_init(), OK);
    assert_eq!(fmu.set_real(&[vr::z, vr::psi], &[3.0, 0.5]), OK);
    assert_eq!(reals(&fmu, &QUAT)[0], (0.25f64).cos());
    assert_eq!(fmu.exit_init(), OK);
    fmu.set_inputs([p.m_kg * p.g, 0.0, 0.0, 0.0]);
    fmu.step_ok(0.0, H);
    let out = fmu.outputs();
    assert!((out[2] - 3.0).abs() < 1e-12 && (out[5] - 0.5).abs() < 1e-15, "{out:?}");

    // A start time other than 0: the gust and the turbulence are at absolute times, and the
    // vehicle starts at the first step's time.
    let gusty = Setup::default().real(vr::gust_start, 10.5).real(vr::gust_amp_x, 2.0).real(vr::turb_sigma_u, 0.5);
    let late = Fmu::new();
    gusty.apply(&late);
    late.init(10.0, None);
    let w0 = reals(&late, &WIND_MODEL);
    let rows = trace(&late, 1000, H, |_| vec![]);
    let first = Fmu::new();
    gusty.apply(&first);
    first.init(10.0, None);
    assert_eq!(bits(&reals(&first, &WIND_MODEL)), bits(&w0));
    assert_eq!(rows, trace(&first, 1000, H, |_| vec![]));
    // The gust peaks at 11 s (after step 1000): the same turbulence without it, 2 m/s less.
    let calm = Fmu::new();
    Setup::default().real(vr::turb_sigma_u, 0.5).apply(&calm);
    calm.init(10.0, None);
    let calm_rows = trace(&calm, 1000, H, |_| vec![]);
    let iwx = output_index("wind_model_x");
    assert_eq!(rows[400][iwx], calm_rows[400][iwx], "before the gust");
    assert!((rows[999][iwx] - calm_rows[999][iwx] - 2.0).abs() < 1e-12, "the gust's peak at 11 s");
}

// -------------------------------------------------------------------------------------------
// Invalid values
// -------------------------------------------------------------------------------------------

#[test]
fn invalid_values_are_refused_naming_the_variable_and_value() {
    let fmu = Fmu::new();
    let before = fmu.snapshot();
    let s = fmu.set_integer(&[vr::vehicle], &[7]);
    fmu.assert_rejected("vehicle = 7", s, &["vehicle", "7"], &before);
    for (vr, v, name) in
        [(vr::dynamics, 0, "dynamics"), (vr::actuation, 3, "actuation"), (vr::turb_form, 3, "turb_form")]
    {
        let s = fmu.set_integer(&[vr], &[v]);
        fmu.assert_rejected(name, s, &[name, &v.to_string()], &before);
    }
    let s = fmu.set_integer(&[vr::sensor_delay], &[101]);
    fmu.assert_rejected("sensor_delay = 101", s, &["sensor_delay", "101"], &before);
    let s = fmu.set_integer(&[vr::sensor_delay], &[-1]);
    fmu.assert_rejected("sensor_delay = -1", s, &["sensor_delay", "-1"], &before);
    let s = fmu.set_integer(&[vr::rotor2_dir], &[2]);
    fmu.assert_rejected("rotor2_dir = 2", s, &["rotor2_dir", "2"], &before);
    for (vr, v, name) in [
        (vr::tau_motor, -1.0, "tau_motor"),
        (vr::noise_pos, f64::NAN, "noise_pos"),
        (vr::drag_quad_y, -0.1, "drag_quad_y"),
        (vr::turb_sigma_w, -1.0, "turb_sigma_w"),
        (vr::turb_length_v, 0.0, "turb_length_v"),
        (vr::gust_duration, 0.0, "gust_duration"),
        (vr::wind_mean_x, f64::INFINITY, "wind_mean_x"),
        (vr::bias_r, f64::NAN, "bias_r"),
        (vr::w_max, -5.0, "w_max"),
    ] {
        let s = fmu.set_real(&[vr], &[v]);
        fmu.assert_rejected(name, s, &[name, &format!("{v}")], &before);
    }
    // An input while stepping.
    let stepping = Fmu::initialized();
    stepping.step_ok(0.0, H);
    let before = stepping.snapshot();
    let s = stepping.set_real(&[vr::wind_y], &[f64::NAN]);
    stepping.assert_rejected("wind_y = NaN", s, &["wind_y", "NaN"], &before);
    let s = stepping.set_integer(&[vr::vehicle], &[2]);
    assert_eq!(s, ERROR, "a fixed parameter while stepping");
    stepping.take_logs();
    assert_eq!(stepping.snapshot(), before);

    // Rules between parameters, when initialization starts.
    for (setup, needles) in [
        (Setup::default().real(vr::w_min, 10.0).real(vr::w_max, 5.0), vec!["w_min = 10", "w_max = 5"]),
        (Setup::default().int(vr::rotor3_dir, 0), vec!["rotor3_dir = 0", "spins one way"]),
        (
            // All four rotors at the centre: no torque authority, cannot hover with zero torque.
            Setup::default()
                .int(vr::actuation, 2)
                .real(vr::rotor1_y, 0.0)
                .real(vr::rotor2_x, 0.0)
                .real(vr::rotor3_y, 0.0)
                .real(vr::rotor4_x, 0.0),
            vec!["actuation = 2", "rotor1_x = 0", "hover"],
        ),
    ] {
        let fmu = Fmu::new();
        setup.apply(&fmu);
        assert_eq!(fmu.setup(None, 0.0, None), OK);
        let before = fmu.snapshot();
        let s = fmu.enter_init();
        fmu.assert_rejected("enter initialization", s, &needles, &before);
    }
}

//! The controller options of issue 15 in SmcBpController and QuadrotorClosedLoop, through the
//! C ABI only (docs/equations.md §8, §8.10):
//! - `profile = deployable` is `ControllerConfig::deployable(nominal, T)`: the closed loop is
//!   `quadrotor::flight::fly` of the same FlightConfig bit for bit, and the controller FMU fed
//!   that flight's measurements gives the domain's outputs bit for bit, T from its step;
//! - a parameter the host sets overrides the profile, in both directions;
//! - method 4 (se3) is the domain's `Method::Se3`;
//! - the health outputs are their recomputation from the per-sample flags, and survive an FMU
//!   state (with the host-set record the profile rule reads);
//! - the warnings fire once, change no value, and a reset re-arms them;
//! - bad values are refused naming the variable and value, the instance untouched; a changed
//!   step size is refused when an option uses T.
//!
//! Every comparison is exact: the FMUs run the same code on the same numbers in the same order.

mod common;

use common::*;
use quadrotor::control::{ControlOutput, Controller, ControllerConfig, Method, NominalParams};
use quadrotor::dynamics::plant::{Actuation, Dynamics, PlantOptions};
use quadrotor::dynamics::sensors::SensorParams;
use quadrotor::dynamics::{PlantParams, State};
use quadrotor::flight::{fly, FlightConfig, FlightSample};
use quadrotor::trajectory::{Reference, Trajectory};
use quadrotor_fmu::generated::quadrotor_closed_loop as cl;
use quadrotor_fmu::generated::smc_bp_controller as ctl;
use std::ptr;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn flag(b: bool) -> f64 {
    f64::from(u8::from(b))
}

/// The outputs compared per sample: U, sliding variables, gains, learning rates, desired
/// angles, then the three health flags.
fn domain_row(o: &ControlOutput) -> Vec<f64> {
    let mut v = o.u.to_vec();
    v.extend([o.s_z, o.s_phi, o.s_theta, o.s_psi]);
    v.extend([o.gains.c_z, o.gains.eps_z, o.gains.c_psi, o.gains.eps_psi, o.alpha_z, o.alpha_psi, o.phi_d, o.theta_d]);
    v.extend([flag(o.thrust_limited), flag(o.tilt_limited), flag(o.tuning_frozen)]);
    v
}

/// The controller outputs both FMUs share, as value references of `$vr` (one FMU's `vr`).
macro_rules! controller_outputs {
    ($vr:ident) => {
        [
            $vr::U1,
            $vr::U2,
            $vr::U3,
            $vr::U4,
            $vr::s_z,
            $vr::s_phi,
            $vr::s_theta,
            $vr::s_psi,
            $vr::c_z,
            $vr::eps_z,
            $vr::c_psi,
            $vr::eps_psi,
            $vr::alpha_z,
            $vr::alpha_psi,
            $vr::phi_d,
            $vr::theta_d,
            $vr::thrust_limited,
            $vr::tilt_limited,
            $vr::tuning_frozen,
            $vr::thrust_limited_fraction,
            $vr::tilt_limited_fraction,
            $vr::tuning_frozen_fraction,
        ]
    };
}

// --- QuadrotorClosedLoop -----------------------------------------------------------------------

mod closed_loop {
    use super::*;
    use cl::vr;

    const RECORDED: [u32; 22] = controller_outputs!(vr);

    fn set_b(f: &Fmu, vr: u32, v: bool) {
        assert_eq!(f.set_boolean(&[vr], &[i32::from(v)]), OK, "{:?}", f.logs());
    }

    pub const PERIOD: f64 = 2e-3;

    /// The paper vehicle with rigid-body dynamics, rotors with a 30 ms lag, sensor noise and
    /// one sample of delay, a mean wind; T = 2 ms; `controller` as given.
    pub fn flight(controller: ControllerConfig) -> FlightConfig {
        let mut plant = PlantOptions::paper();
        plant.dynamics = Dynamics::RigidBody;
        plant.actuation = Actuation::Rotors;
        plant.airframe.rotors.tau_motor_s = 0.03;
        plant.wind.mean = [1.0, 0.5, 0.0];
        plant.sensors = SensorParams {
            sigma_pos: 2e-3,
            sigma_angle: 2e-3,
            sigma_vel: 1e-2,
            sigma_rate: 1e-2,
            delay: 1,
            seed: 5,
            ..SensorParams::PERFECT
        };
        FlightConfig { controller, plant, trajectory: Trajectory::table3(), period_s: PERIOD, x0: State::zeros() }
    }

    /// The FMU parameters of [`flight`] (the controller's left to the caller).
    fn set_flight(f: &Fmu) {
        f.set_integer_ok(vr::dynamics, 2);
        f.set_integer_ok(vr::actuation, 2);
        f.set_real_ok(vr::tau_motor, 0.03);
        f.set_real_ok(vr::wind_mean_x, 1.0);
        f.set_real_ok(vr::wind_mean_y, 0.5);
        for (v, x) in [(vr::noise_pos, 2e-3), (vr::noise_angle, 2e-3), (vr::noise_vel, 1e-2), (vr::noise_rate, 1e-2)] {
            f.set_real_ok(v, x);
        }
        f.set_integer_ok(vr::sensor_delay, 1);
        f.set_integer_ok(vr::sensor_seed, 5);
        f.set_real_ok(vr::control_period, PERIOD);
    }

    fn instance(setup: &dyn Fn(&Fmu)) -> Fmu {
        let f = Fmu::of(cl::GUID, "plant", false);
        set_flight(&f);
        setup(&f);
        f.init(0.0, None);
        f
    }

    /// `fly` of `cfg` for `t` s: the rows the FMU records, every sample (fractions recomputed).
    pub fn domain(cfg: &FlightConfig, t: f64) -> Vec<Vec<f64>> {
        let mut rows = Vec::new();
        let mut n = [0.0f64; 3];
        fly(cfg, t, |s: &FlightSample| {
            let mut r = domain_row(&s.output);
            for i in 0..3 {
                n[i] += r[16 + i];
            }
            r.extend(n.map(|c| c / (s.k + 1) as f64));
            rows.push(r);
        })
        .unwrap();
        rows
    }

    fn assert_same(got: &[Vec<f64>], want: &[Vec<f64>]) {
        assert_eq!(got.len(), want.len());
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(bits(g), bits(w), "sample {k}: {g:?} vs {w:?}");
        }
    }

    const N: usize = 1500; // 3 s

    #[test]
    fn profile_deployable_is_the_domain_deployable_bit_for_bit() {
        let want = domain(&flight(ControllerConfig::deployable(PlantParams::TABLE1, PERIOD)), 3.0);
        let f = instance(&|f| f.set_integer_ok(vr::profile, 2));
        let got = f.record(&RECORDED, N, PERIOD);
        assert_same(&got, &want);
        // The profile acts: not the paper's loop, and the health outputs move.
        let paper = domain(&flight(ControllerConfig { ..ControllerConfig::paper(Method::ImprovedBp) }), 3.0);
        assert_ne!(bits(&got[N][..16]), bits(&paper[N][..16]));
    }

    #[test]
    fn method_4_is_the_domain_se3() {
        let want = domain(&flight(ControllerConfig::paper(Method::Se3)), 3.0);
        let f = instance(&|f| f.set_integer_ok(vr::method, 4));
        assert_same(&f.record(&RECORDED, N, PERIOD), &want);
    }

    /// Under the paper profile, options switched on one by one; under the deployable one, some
    /// switched off, or set to the paper's value, explicitly: the set values win either way.
    #[test]
    fn an_explicitly_set_parameter_overrides_the_profile_in_both_directions() {
        let mut on = ControllerConfig::paper(Method::ImprovedBp);
        on.options.sample_period_s = PERIOD;
        on.options.anti_windup = true;
        on.options.integral.k_iz = 2.0;
        on.options.limits.thrust_max_n = 10.9;
        on.options.limits.tilt_max_rad = 0.4;
        on.options.any_heading = true;
        let want = domain(&flight(on), 3.0);
        let f = instance(&|f| {
            set_b(f, vr::anti_windup, true);
            f.set_real_ok(vr::k_iz, 2.0);
            f.set_real_ok(vr::thrust_max, 10.9);
            f.set_real_ok(vr::tilt_max, 0.4);
            set_b(f, vr::any_heading, true);
        });
        let got = f.record(&RECORDED, N, PERIOD);
        assert_same(&got, &want);
        // The health outputs see both states (so their fractions are tested).
        let last = got.last().unwrap();
        assert!(last[19] > 0.0 && last[19] < 1.0, "thrust_limited_fraction {}", last[19]);

        let mut off = ControllerConfig::deployable(PlantParams::TABLE1, PERIOD);
        off.options.anti_windup = false;
        off.options.integral.k_ixy = 0.0;
        off.options.limits.thrust_min_n = f64::NEG_INFINITY;
        off.options.limits.torque_max_nm[2] = f64::INFINITY;
        off.smc.beta_z = 0.3;
        off.tuning.c_max = 10.0;
        let want = domain(&flight(off), 3.0);
        let f = instance(&|f| {
            f.set_integer_ok(vr::profile, 2);
            // Each set to its start value (the paper's): set, so kept.
            set_b(f, vr::anti_windup, false);
            f.set_real_ok(vr::k_ixy, 0.0);
            f.set_real_ok(vr::thrust_min, 0.0);
            f.set_real_ok(vr::torque_max_z, 0.0);
            f.set_real_ok(vr::beta_z, 0.3);
            f.set_real_ok(vr::c_max, 10.0);
        });
        assert_same(&f.record(&RECORDED, N, PERIOD), &want);
    }

    /// An FMU state saved mid-run under the deployable profile continues bit for bit in a
    /// fresh instance: the host-set record travels with it, and the health counts.
    #[test]
    fn a_state_under_the_profile_continues_bit_for_bit_in_a_fresh_instance() {
        let f = instance(&|f| {
            f.set_integer_ok(vr::profile, 2);
            set_b(f, vr::anti_windup, false);
        });
        f.record(&RECORDED, 250, PERIOD);
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(f.get_state(&mut s), OK, "{:?}", f.logs());
        let bytes = f.serialize_state(s);
        assert_eq!(f.free_state(&mut s), OK);
        let want = f.record(&RECORDED, 250, PERIOD);
        let g = Fmu::of(cl::GUID, "fresh", false);
        g.restore(&bytes);
        let got = g.record(&RECORDED, 250, PERIOD);
        assert_same(&got, &want);
    }

    #[test]
    fn bad_values_are_refused_naming_variable_and_value() {
        let f = Fmu::of(cl::GUID, "plant", false);
        let before = f.snapshot();
        let st = f.set_real(&[vr::thrust_max], &[-1.0]);
        f.assert_rejected("thrust_max = -1", st, &["thrust_max", "-1"], &before);
        let st = f.set_real(&[vr::tilt_max], &[2.0]);
        f.assert_rejected("tilt_max = 2", st, &["tilt_max", "2"], &before);
        let st = f.set_integer(&[vr::profile], &[3]);
        f.assert_rejected("profile = 3", st, &["profile", "3"], &before);
        let st = f.set_integer(&[vr::method], &[5]);
        f.assert_rejected("method = 5", st, &["method", "5"], &before);
        let st = f.set_real(&[vr::rate_filter_tau], &[f64::NAN]);
        f.assert_rejected("rate_filter_tau = NaN", st, &["rate_filter_tau", "NaN"], &before);
        // Under deployable, thrust_max not set is 1.8 m g = 19.4 N: a thrust_min of 25 N is
        // refused when the model is configured, naming both.
        assert_eq!(f.set_integer(&[vr::profile], &[2]), OK);
        assert_eq!(f.set_real(&[vr::thrust_min], &[25.0]), OK);
        let before = f.snapshot();
        let st = f.enter_init();
        f.assert_rejected(
            "thrust_min above the profile's thrust_max",
            st,
            &["thrust_min = 25", "thrust_max = 0"],
            &before,
        );
        // A tuning bound set below the profile's start gain (c_z0 = 4 in effect): the message
        // gives the values in effect.
        assert_eq!(f.set_real(&[vr::thrust_min, vr::c_max], &[0.0, 3.0]), OK);
        let before = f.snapshot();
        let st = f.enter_init();
        f.assert_rejected("c_max below the profile's c_z0", st, &["c_max = 3", "in effect: c_z0 = 4"], &before);
    }
}

// --- SmcBpController ---------------------------------------------------------------------------

mod controller {
    use super::*;
    use ctl::vr;

    /// The generated groups of the measured state and the reference.
    const MEASURED: [u32; 12] = ctl::STATE_VRS;
    const REFERENCE: [u32; 18] = ctl::REFERENCE_VRS;
    const OUT: [u32; 22] = controller_outputs!(vr);

    fn reference_values(r: &Reference) -> Vec<f64> {
        [&r.x[..], &r.y[..], &r.z[..], &r.psi[..]].concat()
    }

    fn set_inputs(f: &Fmu, measured: &State, r: &Reference) {
        assert_eq!(f.set_real(&MEASURED, measured.as_slice()), OK, "{:?}", f.logs());
        assert_eq!(f.set_real(&REFERENCE, &reference_values(r)), OK, "{:?}", f.logs());
    }

    fn instance(setup: &dyn Fn(&Fmu)) -> Fmu {
        let f = Fmu::of(ctl::GUID, "plant", false);
        setup(&f);
        f.init(0.0, None);
        f
    }

    /// The controller FMU fed the measurements and references of a `fly` run of `cfg`,
    /// stepping with h = T: its outputs at every sample against the domain's (fractions
    /// recomputed). Before its first step the FMU does not know T: at sample 0 the learning
    /// rates it shows are α0 at the paper's 1 ms (U and every other output do not depend on T
    /// there; docs/equations.md §8.10); from the first step on they are the domain's.
    fn replay(cfg: ControllerConfig, setup: &dyn Fn(&Fmu)) {
        let flight = closed_loop::flight(cfg);
        let mut samples = Vec::new();
        fly(&flight, 2.0, |s| samples.push(*s)).unwrap();
        let f = instance(setup);
        let mut n = [0.0f64; 3];
        for s in &samples {
            set_inputs(&f, &s.measured, &s.reference);
            let (st, got) = f.get_real(&OUT);
            assert_eq!(st, OK, "{:?}", f.logs());
            let mut want = domain_row(&s.output);
            for i in 0..3 {
                n[i] += want[16 + i];
            }
            want.extend(n.map(|c| c / (s.k + 1) as f64));
            if s.k == 0 && cfg.per_sample_tuning() != cfg.tuning {
                let at_1ms = ControllerConfig {
                    options: quadrotor::control::ControlOptions { sample_period_s: 1e-3, ..cfg.options },
                    ..cfg
                };
                let t = at_1ms.per_sample_tuning();
                [want[12], want[13]] = [t.alpha_z0, t.alpha_psi0];
            }
            assert_eq!(bits(&got), bits(&want), "sample {}: {got:?} vs {want:?}", s.k);
            f.step_ok(f.time(), closed_loop::PERIOD);
        }
    }

    /// An FMU state saved after 300 samples under the deployable profile continues bit for
    /// bit in a fresh instance: T, the integrators and filter, the health counts and the
    /// host-set record (which the profile rule reads when the state is restored) travel with it.
    #[test]
    fn a_state_under_the_profile_continues_bit_for_bit_in_a_fresh_instance() {
        let cfg = ControllerConfig::deployable(NominalParams::TABLE1, closed_loop::PERIOD);
        let mut samples = Vec::new();
        fly(&closed_loop::flight(cfg), 1.0, |s| samples.push(*s)).unwrap();
        let f = instance(&|f| {
            assert_eq!(f.set_integer(&[vr::profile], &[2]), OK);
            assert_eq!(f.set_boolean(&[vr::anti_windup], &[0]), OK);
        });
        let run = |f: &Fmu, from: usize, to: usize| -> Vec<f64> {
            let mut out = Vec::new();
            for s in &samples[from..to] {
                set_inputs(f, &s.measured, &s.reference);
                let (st, v) = f.get_real(&OUT);
                assert_eq!(st, OK, "{:?}", f.logs());
                out.extend(v);
                f.step_ok(f.time(), closed_loop::PERIOD);
            }
            out
        };
        run(&f, 0, 300);
        let bytes = f.snapshot();
        let want = run(&f, 300, 500);
        let g = Fmu::of(ctl::GUID, "fresh", false);
        g.restore(&bytes);
        assert_eq!(bits(&run(&g, 300, 500)), bits(&want));
    }

    #[test]
    fn profile_deployable_with_t_from_the_step_is_the_domain() {
        replay(ControllerConfig::deployable(NominalParams::TABLE1, closed_loop::PERIOD), &|f| {
            assert_eq!(f.set_integer(&[vr::profile], &[2]), OK);
        });
    }

    #[test]
    fn method_4_is_the_domain_se3() {
        replay(ControllerConfig::paper(Method::Se3), &|f| {
            assert_eq!(f.set_integer(&[vr::method], &[4]), OK);
        });
    }

    #[test]
    fn an_option_set_under_the_paper_profile_is_the_domains() {
        let mut c = ControllerConfig::paper(Method::ImprovedBp);
        c.options.sample_period_s = closed_loop::PERIOD;
        c.options.per_second_tuning = true;
        c.options.rate_filter_tau_s = 0.01;
        c.options.wrap_yaw_error = true;
        c.options.limits.torque_max_nm = [1.0, 1.0, 0.5];
        replay(c, &|f| {
            assert_eq!(f.set_boolean(&[vr::per_second_tuning, vr::wrap_yaw_error], &[1, 1]), OK);
            assert_eq!(
                f.set_real(
                    &[vr::rate_filter_tau, vr::torque_max_x, vr::torque_max_y, vr::torque_max_z],
                    &[0.01, 1.0, 1.0, 0.5]
                ),
                OK
            );
        });
    }

    /// With an option that uses T, a step of another size is refused (the state kept); with the
    /// paper's options the step size may change, as before.
    #[test]
    fn a_changed_step_size_is_refused_when_an_option_uses_t() {
        let f = instance(&|f| assert_eq!(f.set_integer(&[vr::profile], &[2]), OK));
        set_inputs(&f, &State::zeros(), &Reference::default());
        f.step_ok(0.0, 2e-3);
        f.take_logs();
        assert_eq!(f.do_step(2e-3, 1e-3), ERROR);
        let logs = f.take_logs();
        assert!(
            logs.len() == 1 && logs[0].message.contains("h = 0.001 s") && logs[0].message.contains("T = 0.002 s"),
            "{logs:?}"
        );
        let g = instance(&|_| {});
        set_inputs(&g, &State::zeros(), &Reference::default());
        g.step_ok(0.0, 2e-3);
        g.step_ok(2e-3, 1e-3);
    }

    /// Measured inputs never set: fmi2Warning at the first step, once, naming them; the
    /// outputs are those of an instance that set them to the same (start) values; a reset
    /// re-arms the warning.
    #[test]
    fn the_inputs_warning_fires_once_and_changes_nothing() {
        let quiet = instance(&|_| {});
        set_inputs(&quiet, &State::zeros(), &Reference::default());
        let f = instance(&|_| {});
        assert_eq!(f.set_real(&REFERENCE, &reference_values(&Reference::default())), OK);
        for k in 0..5 {
            let t = k as f64 * 1e-3;
            let s = f.do_step(t, 1e-3);
            let logs = f.take_logs();
            if k == 0 {
                assert_eq!(s, WARNING, "{logs:?}");
                assert!(
                    logs.len() == 1
                        && logs[0].category == "logStatusWarning"
                        && logs[0].message.contains("x, y, z, phi, theta, psi"),
                    "{logs:?}"
                );
            } else {
                assert!(s == OK && logs.is_empty(), "step {k}: {s} {logs:?}");
            }
            quiet.step_ok(t, 1e-3);
            assert!(quiet.take_logs().is_empty());
            assert_eq!(bits(&f.get_real(&OUT).1), bits(&quiet.get_real(&OUT).1), "step {k}");
        }
        assert_eq!(f.reset(), OK);
        f.init(0.0, None);
        assert_eq!(f.do_step(0.0, 1e-3), WARNING);
    }

    /// A roll beyond pi (degrees passed as radians?): fmi2Warning at the first output that
    /// sees it, naming phi and its value, once; the outputs are the domain's.
    #[test]
    fn the_angle_warning_fires_once_and_changes_nothing() {
        let f = instance(&|_| {});
        let mut x = State::zeros();
        x[3] = 6.0; // roll 6 rad (6 degrees?): cos 6 > 0, an input the law takes
        set_inputs(&f, &x, &Reference::default());
        let (s, got) = f.get_real(&OUT[..16]);
        let logs = f.take_logs();
        assert_eq!(s, WARNING, "{logs:?}");
        assert!(logs.len() == 1 && logs[0].message.contains("phi = 6 rad"), "{logs:?}");
        let want = Controller::new(ControllerConfig::default()).output(&Reference::default(), &x);
        match want {
            Ok(o) => assert_eq!(bits(&got), bits(&domain_row(&o)[..16])),
            Err(e) => panic!("the domain refuses this input: {e}"),
        }
        x[3] = 6.1;
        set_inputs(&f, &x, &Reference::default());
        let (s, _) = f.get_real(&OUT[..16]);
        assert!(s == OK && f.take_logs().is_empty(), "once");
    }

    #[test]
    fn bad_values_are_refused_naming_variable_and_value() {
        let f = Fmu::of(ctl::GUID, "plant", false);
        let before = f.snapshot();
        let st = f.set_real(&[vr::torque_max_y], &[-0.5]);
        f.assert_rejected("torque_max_y = -0.5", st, &["torque_max_y", "-0.5"], &before);
        let st = f.set_real(&[vr::dec_per_s], &[1.0]);
        f.assert_rejected("dec_per_s = 1", st, &["dec_per_s", "1"], &before);
        let st = f.set_real(&[vr::k_iz], &[-1.0]);
        f.assert_rejected("k_iz = -1", st, &["k_iz", "-1"], &before);
        assert_eq!(f.set_real(&[vr::thrust_min, vr::thrust_max], &[20.0, 10.0]), OK);
        let before = f.snapshot();
        let st = f.enter_init();
        f.assert_rejected("thrust_min > thrust_max", st, &["thrust_min = 20", "thrust_max = 10"], &before);
    }
}

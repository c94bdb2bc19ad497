//! The combined realistic case of issue 15 and its goal figures (docs/equations.md §8.10):
//! the paper's trajectory (Table 3) flown by [`crate::flight::fly`] on a rigid-body PX4-SIH
//! quad-X (`Preset::Px4SihQuadX`) with rotor actuation (30 ms motor lag, the preset's thrust
//! limits, about 2× hover), medium sensor noise, a one-sample measurement delay, a 2 ms
//! controller period, a mean wind with Dryden turbulence, and an unknown payload (the true
//! mass `mass_scale` × the nominal one, 1.1 for the 10 % payload). Seeded: the sensor noise
//! and the turbulence draw from `seed`.
#![forbid(unsafe_code)]

use crate::control::{ControllerConfig, Method};
use crate::dynamics::plant::{Actuation, Dynamics, PlantOptions};
use crate::dynamics::vehicles::Preset;
use crate::dynamics::wind::DrydenParams;
use crate::dynamics::{idx, State};
use crate::flight::{fly, FlightConfig, FlightError};
use crate::trajectory::Trajectory;

/// The controller sample period of the case \[s\].
pub const PERIOD_S: f64 = 2e-3;

/// The case's vehicle and options for a true mass of `mass_scale` × nominal.
pub fn plant(seed: u64, mass_scale: f64) -> PlantOptions {
    let mut p = PlantOptions::preset(Preset::Px4SihQuadX);
    p.dynamics = Dynamics::RigidBody;
    p.actuation = Actuation::Rotors;
    p.airframe.rotors.tau_motor_s = 0.03;
    p.airframe.plant.m_kg *= mass_scale;
    // Medium noise: 2 mm, 2 mrad, 1 cm/s, 0.01 rad/s (1σ); one sample of delay.
    p.sensors.sigma_pos = 2e-3;
    p.sensors.sigma_angle = 2e-3;
    p.sensors.sigma_vel = 1e-2;
    p.sensors.sigma_rate = 1e-2;
    p.sensors.delay = 1;
    p.sensors.seed = seed;
    // Wind: 1 m/s mean (x), 0.5 m/s (y), Dryden turbulence of a light breeze at 1 m
    // (MIL-F-8785C low altitude with W20 = 2 m/s).
    p.wind.mean = [1.0, 0.5, 0.0];
    let (sigma, length_m) = DrydenParams::mil_f_8785c_low_altitude(1.0, 2.0);
    p.wind.turbulence = DrydenParams {
        sigma,
        length_m,
        airspeed_m_s: 1.1,
        sample_s: PERIOD_S,
        seed: seed ^ 0x9e37,
        ..DrydenParams::NONE
    };
    p
}

/// The flight of `controller` on the case.
pub fn case(controller: ControllerConfig, seed: u64, mass_scale: f64) -> FlightConfig {
    FlightConfig {
        controller,
        plant: plant(seed, mass_scale),
        trajectory: Trajectory::table3(),
        period_s: PERIOD_S,
        x0: State::zeros(),
    }
}

/// The deployable profile for the case's nominal vehicle, with `method`.
pub fn deployable(method: Method) -> ControllerConfig {
    let n = PlantOptions::preset(Preset::Px4SihQuadX).airframe.plant;
    ControllerConfig { method, ..ControllerConfig::deployable(n, PERIOD_S) }
}

/// The goal figures of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figures {
    /// The loop failed (controller or plant error) or left the reference by more than 1 m.
    pub diverged: bool,
    /// Fraction of samples with the mixer saturated.
    pub saturated: f64,
    /// RMS of the 3-D position error \[m\].
    pub rms_pos_m: f64,
    /// max |e_z| \[m\]
    pub max_ez_m: f64,
    /// RMS of U1 above 5 Hz \[N\] (docs/metrics.md).
    pub hf_u1_n: f64,
    /// Fractions of samples with U1 limited, a tilt limited, the tuning frozen.
    pub thrust_limited: f64,
    pub tilt_limited: f64,
    pub tuning_frozen: f64,
}

/// Fly `cfg` for `t_end_s` and measure.
pub fn measure(cfg: &FlightConfig, t_end_s: f64) -> Figures {
    let (mut n, mut sat, mut sq, mut max_ez, mut far) = (0usize, 0usize, 0.0, 0.0f64, false);
    let (mut thr, mut tilt, mut frozen) = (0usize, 0usize, 0usize);
    let mut u1 = Vec::new();
    let res: Result<_, FlightError> = fly(cfg, t_end_s, |s| {
        let r = &s.reference;
        let e = [r.x[0] - s.state[idx::X], r.y[0] - s.state[idx::Y], r.z[0] - s.state[idx::Z]];
        let e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        far |= e2.is_nan() || e2 >= 1.0;
        sq += e2;
        max_ez = max_ez.max(e[2].abs());
        n += 1;
        sat += usize::from(s.rotors_saturated);
        thr += usize::from(s.output.thrust_limited);
        tilt += usize::from(s.output.tilt_limited);
        frozen += usize::from(s.output.tuning_frozen);
        u1.push(s.output.u[0]);
    });
    let f = |k: usize| k as f64 / n.max(1) as f64;
    Figures {
        diverged: res.is_err() || far,
        saturated: f(sat),
        rms_pos_m: (sq / n.max(1) as f64).sqrt(),
        max_ez_m: max_ez,
        hf_u1_n: crate::metrics::high_frequency_rms(&u1, cfg.period_s, 5.0),
        thrust_limited: f(thr),
        tilt_limited: f(tilt),
        tuning_frozen: f(frozen),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A short seeded run of the case: the deployable profile and SE(3) with the same options
    /// fly it without diverging (the full figures: `cargo run --release --example deployable`).
    #[test]
    fn the_deployable_profile_flies_the_realistic_case() {
        for method in [Method::ImprovedBp, Method::Se3] {
            let f = measure(&case(deployable(method), 1, 1.1), 12.0);
            assert!(!f.diverged && f.rms_pos_m < 0.1 && f.saturated < 0.05, "{method:?}: {f:?}");
        }
    }

    /// With every option on, the options' state (integrators, filter) is saved with the
    /// loop: a restored flight continues bit for bit.
    #[test]
    fn the_deployable_profile_saves_and_restores_bit_for_bit() {
        use crate::flight::test_support::{advance_n, assert_restore_continues};
        use crate::flight::Flight;
        let cfg = case(deployable(Method::ImprovedBp), 3, 1.1);
        let mut f = Flight::new(cfg.clone(), 0.0).unwrap();
        advance_n(&mut f, 1500, [0.0; 3]);
        assert!(f.controller().option_state().int_z != 0.0 && f.controller().option_state().rates[0] != 0.0);
        assert_restore_continues(&mut f, cfg, 500, [0.0; 3]);
    }
}

//! The closed loop on the composed plant [`Vehicle`] (docs/plant-options.md): the sampling
//! order of docs/equations.md §6 with a controller sample period of its own, the controller
//! reading the plant's *measured* outputs, and, under rotor actuation, the controller's output
//! turned into rotor speed commands by the mixer (docs/equations.md §7).
//!
//! At each sample t_k = t_0 + k·T (T: the controller sample period):
//! 1. reference = trajectory(t_k);
//! 2. U_k = controller output(reference, measured X_k) — the plant's sensor outputs
//!    `meas_x … meas_psi_dot` (the true state under transparent sensors);
//! 3. under rotor actuation, w_k = mixer(U1, l·U2, l·U3, d·U4) with the controller's nominal
//!    l and d and the vehicle's rotor geometry, constants and thrust limits;
//! 4. the tuning step on sample k (G_k → G_{k+1});
//! 5. the vehicle over T with U_k (or w_k) held, in RK4 sub-steps of at most `max_step`.
//!
//! With the paper's plant options and T = h this is [`crate::sim::run`] bit for bit (tested):
//! the vehicle's step is then `dynamics::advance` and its measurement the true state.
#![forbid(unsafe_code)]

use crate::control::mixer::{Mixer, MixerParams};
use crate::control::{ControlError, ControlOutput, Controller, ControllerConfig};
use crate::dynamics::plant::{Actuation, PlantInputs, PlantOptions, Vehicle};
use crate::dynamics::{State, StepError};
use crate::trajectory::{Reference, Trajectory};

/// A closed-loop flight: controller, vehicle options, trajectory, sample period.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightConfig {
    /// The controller (its `method` and nominal model: the model error is the difference
    /// between `controller.nominal` and `plant.airframe.plant`).
    pub controller: ControllerConfig,
    /// The true vehicle and its options (dynamics, actuation, drag, wind, sensors, floor).
    pub plant: PlantOptions,
    pub trajectory: Trajectory,
    /// Controller sample period T \[s\]; the vehicle integrates each period in RK4 sub-steps
    /// of at most `plant.max_step_s`.
    pub period_s: f64,
    /// Start state X0 (the paper's 12 components).
    pub x0: State,
}

impl FlightConfig {
    /// The paper scenario (docs/equations.md §6) on the paper's plant: equal to
    /// [`crate::sim::SimConfig::paper`] with the true plant `PlantOptions::paper()`.
    pub fn paper(method: crate::control::Method) -> FlightConfig {
        FlightConfig {
            controller: ControllerConfig::paper(method),
            plant: PlantOptions::paper(),
            trajectory: Trajectory::table3(),
            period_s: 1e-3,
            x0: State::zeros(),
        }
    }
}

/// One sample k of the loop, as computed before its step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FlightSample {
    pub k: u64,
    /// t_k \[s\]
    pub t_s: f64,
    /// The true state X_k (12 components).
    pub state: State,
    /// What the controller read: the measured state (12 components).
    pub measured: State,
    pub reference: Reference,
    pub output: ControlOutput,
    /// The rotor speed commands w_k [rad/s] (rotor actuation; zeros otherwise).
    pub w_cmd: [f64; 4],
    /// True when the mixer could not meet U_k within the rotor thrust limits (rotor
    /// actuation only; docs/equations.md §7).
    pub rotors_saturated: bool,
    /// The true motor speeds at t_k [rad/s] (rotor actuation; zeros otherwise).
    pub rotor_speeds: [f64; 4],
}

/// Why the loop could not go on.
#[derive(Clone, Debug, PartialEq)]
pub enum FlightError {
    /// Invalid configuration (sample period, plant options, mixer geometry).
    Config(String),
    /// The controller refused sample k.
    Controller { k: u64, t_s: f64, error: ControlError },
    /// The vehicle's step from sample k failed.
    Plant { k: u64, t_s: f64, error: StepError },
}

impl std::fmt::Display for FlightError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FlightError::Config(m) => write!(f, "invalid flight configuration: {m}"),
            FlightError::Controller { k, t_s, error } => write!(f, "controller at sample {k} (t = {t_s} s): {error}"),
            FlightError::Plant { k, t_s, error } => write!(f, "plant step from sample {k} (t = {t_s} s): {error}"),
        }
    }
}

impl std::error::Error for FlightError {}

/// The configured loop and its progress (sample index k, the tuner, the vehicle).
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    config: FlightConfig,
    controller: Controller,
    vehicle: Vehicle,
    /// The mixer of rotor actuation.
    mixer: Option<Mixer>,
    /// Index of the current sample.
    k: u64,
    /// Time of sample 0 \[s\].
    t0_s: f64,
}

impl Flight {
    /// Number of f64 values of [`Flight::save`].
    pub const N_SAVE_F64: usize = 2 + Controller::N_STATE_F64 + Vehicle::N_SAVE_F64;

    /// The loop at sample 0, time `t0_s`.
    pub fn new(config: FlightConfig, t0_s: f64) -> Result<Flight, FlightError> {
        let t = config.period_s;
        if !(t.is_finite() && t > 0.0) {
            return Err(FlightError::Config(format!("control period {t} s must be finite and > 0")));
        }
        if !t0_s.is_finite() {
            return Err(FlightError::Config(format!("start time {t0_s} s is not finite")));
        }
        let vehicle = Vehicle::new(config.plant, &config.x0, t0_s).map_err(FlightError::Config)?;
        let mixer = match config.plant.actuation {
            Actuation::Direct => None,
            Actuation::Rotors => {
                Some(Mixer::new(rotor_mixer(&config.plant)).map_err(|e| FlightError::Config(e.to_string()))?)
            }
        };
        Ok(Flight { controller: Controller::new(config.controller), config, vehicle, mixer, k: 0, t0_s })
    }

    pub fn config(&self) -> &FlightConfig {
        &self.config
    }

    /// The loop that continues from this one with a new controller configuration (a
    /// tunable parameter changed between samples): the tuner keeps its adapted state,
    /// projected onto new bounds that exclude it ([`Controller::retuned`]); the sample index,
    /// the vehicle and its generators are kept.
    pub fn retuned(&self, controller: ControllerConfig) -> Flight {
        let mut next = self.clone();
        next.controller = self.controller.retuned(controller);
        next.config.controller = controller;
        next
    }

    /// This loop back at sample 0, from state `x0` at time `t0_s`, with its controller as it
    /// is (for a loop whose start state and time are known only when it first steps).
    pub fn restarted(&self, x0: &State, t0_s: f64) -> Result<Flight, FlightError> {
        let mut next = Flight::new(FlightConfig { x0: *x0, ..self.config.clone() }, t0_s)?;
        next.controller = self.controller;
        Ok(next)
    }

    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// Index k of the current sample.
    pub fn k(&self) -> u64 {
        self.k
    }

    /// t_k = t_0 + k·T (a product, not a running sum).
    pub fn time(&self) -> f64 {
        self.t0_s + self.k as f64 * self.config.period_s
    }

    /// Sample k: reference, controller output on the measured state, rotor commands. Pure.
    pub fn sample(&self) -> Result<FlightSample, FlightError> {
        let mut s = FlightSample::default();
        self.sample_into(&mut s)?;
        Ok(s)
    }

    /// [`Flight::sample`] written into `s` (a loop that keeps one sample avoids moving it
    /// around); on error `s` is partly written.
    #[inline]
    pub fn sample_into(&self, s: &mut FlightSample) -> Result<(), FlightError> {
        let (k, t_s) = (self.k, self.time());
        s.k = k;
        s.t_s = t_s;
        s.state = self.vehicle.state12();
        // Transparent sensors measure the true state (what `Vehicle::measured` gives then).
        s.measured = if self.vehicle.sensors_transparent() {
            s.state
        } else {
            State::from_column_slice(&self.vehicle.measured()[..12])
        };
        s.reference = self.config.trajectory.update(t_s);
        s.output = self.controller.output(&s.reference, &s.measured).map_err(|error| FlightError::Controller {
            k,
            t_s,
            error,
        })?;
        (s.w_cmd, s.rotors_saturated) = match &self.mixer {
            None => ([0.0; 4], false),
            Some(mixer) => {
                let (n, u) = (&self.config.controller.nominal, &s.output.u);
                let mix = mixer.mix(u[0], [n.l_m * u[1], n.l_m * u[2], n.d * u[3]]);
                (mix.speed_rad_s, mix.saturated)
            }
        };
        s.rotor_speeds = self.vehicle.rotor_speeds();
        Ok(())
    }

    /// Tune on `s` (which must be [`Flight::sample`] of the current sample) and step the
    /// vehicle over one sample period with its inputs held; host wind `wind` [m/s, world].
    /// On error nothing changes.
    pub fn advance(&mut self, s: &FlightSample, wind: [f64; 3]) -> Result<(), FlightError> {
        let (k, t_s) = (self.k, self.time());
        // Both steps are atomic (on error nothing changed); a failed vehicle step puts the
        // tuner back.
        let before = self.controller.adaptive_state();
        self.controller.tune(&s.output).map_err(|error| FlightError::Controller { k, t_s, error })?;
        let inputs = PlantInputs { u: s.output.u, w_cmd: s.w_cmd, wind };
        if let Err(error) = self.vehicle.step(t_s, self.config.period_s, &inputs) {
            self.controller.restore(before);
            return Err(FlightError::Plant { k, t_s, error });
        }
        self.k += 1;
        Ok(())
    }

    /// The values [`Flight::save`] writes (at most [`Flight::N_SAVE_F64`]).
    pub fn save_len(&self) -> usize {
        2 + Controller::N_STATE_F64 + self.vehicle.save_len()
    }

    /// Append the progress as [`Flight::save_len`] finite values: k, t_0, the tuner, the
    /// vehicle (generators included).
    pub fn save(&self, out: &mut Vec<f64>) {
        out.push(self.k as f64);
        out.push(self.t0_s);
        let mut c = [0.0; Controller::N_STATE_F64];
        // The tuner's state is finite by construction (its steps refuse non-finite gains).
        if self.controller.to_f64s(&mut c).is_ok() {
            out.extend(c);
        } else {
            out.extend([f64::NAN; Controller::N_STATE_F64]);
        }
        self.vehicle.save(out);
    }

    /// Restore what [`Flight::save`] wrote, into a loop with the same configuration. On error
    /// nothing changes.
    pub fn load(&mut self, v: &[f64]) -> Result<(), String> {
        if v.len() != self.save_len() {
            return Err(format!("flight state: {} values, expected {}", v.len(), self.save_len()));
        }
        let (k, t0) = (v[0], v[1]);
        if !((0.0..9e15).contains(&k) && k.fract() == 0.0 && t0.is_finite()) {
            return Err(format!("flight state: sample index {k} / start time {t0} invalid"));
        }
        let (c, p) = v[2..].split_at(Controller::N_STATE_F64);
        let mut next = self.clone();
        next.controller.set_from_f64s(c).map_err(|e| e.to_string())?;
        next.vehicle.load(p)?;
        next.k = k as u64;
        next.t0_s = t0;
        *self = next;
        Ok(())
    }
}

/// The mixer of rotor actuation: the vehicle's rotor geometry and constants, with its motor
/// speed limits as thrust limits k·w².
pub fn rotor_mixer(plant: &PlantOptions) -> MixerParams {
    let r = &plant.airframe.rotors;
    let k = r.geometry.k_thrust;
    MixerParams { thrust_min_n: k * r.w_min * r.w_min, thrust_max_n: k * r.w_max * r.w_max, ..r.geometry }
}

/// Run `cfg` from t = 0 for samples k = 0..=round(t_end/T), calling `on_sample` for each
/// (the last one is recorded without a step), with no host wind. Returns the loop at its last
/// sample.
pub fn fly(cfg: &FlightConfig, t_end_s: f64, mut on_sample: impl FnMut(&FlightSample)) -> Result<Flight, FlightError> {
    if !(t_end_s.is_finite() && t_end_s >= 0.0 && t_end_s / cfg.period_s <= 1e12) {
        return Err(FlightError::Config(format!("t_end = {t_end_s} s must be finite, >= 0 and at most 1e12 periods")));
    }
    let n = (t_end_s / cfg.period_s).round() as u64 + 1;
    let mut flight = Flight::new(cfg.clone(), 0.0)?;
    for k in 0..n {
        let s = flight.sample()?;
        on_sample(&s);
        if k + 1 == n {
            break;
        }
        flight.advance(&s, [0.0; 3])?;
    }
    Ok(flight)
}

/// Helpers of the save/restore tests here and in `realistic`.
#[cfg(test)]
pub(crate) mod test_support {
    use super::*;

    /// Sample and advance `f` `n` times with host wind `wind` [m/s, world].
    pub(crate) fn advance_n(f: &mut Flight, n: usize, wind: [f64; 3]) {
        for _ in 0..n {
            let s = f.sample().unwrap();
            f.advance(&s, wind).unwrap();
        }
    }

    /// Save `f`, restore the save into a fresh loop of `cfg`, and check that the next `n`
    /// samples of both are identical; returns the save.
    pub(crate) fn assert_restore_continues(f: &mut Flight, cfg: FlightConfig, n: usize, wind: [f64; 3]) -> Vec<f64> {
        let mut saved = Vec::new();
        f.save(&mut saved);
        assert_eq!(saved.len(), f.save_len());
        assert!(saved.len() <= Flight::N_SAVE_F64);
        let mut g = Flight::new(cfg, 0.0).unwrap();
        g.load(&saved).unwrap();
        for _ in 0..n {
            let (a, b) = (f.sample().unwrap(), g.sample().unwrap());
            assert_eq!(a, b);
            f.advance(&a, wind).unwrap();
            g.advance(&b, wind).unwrap();
        }
        saved
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;
    use crate::control::Method;
    use crate::dynamics::plant::Dynamics;
    use crate::dynamics::vehicles::Preset;
    use crate::sim::{run, SimConfig};

    /// The paper options reproduce `sim::run` bit for bit (state, reference, outputs).
    #[test]
    fn paper_options_equal_sim_run() {
        for method in [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp] {
            let mut a = Vec::new();
            let mut sim = SimConfig::paper(method, crate::dynamics::PlantParams::TABLE1);
            sim.t_end_s = 5.0;
            run(&sim, |s| a.push((s.state, s.reference, s.output))).unwrap();
            let mut b = Vec::new();
            fly(&FlightConfig::paper(method), 5.0, |s| b.push((s.state, s.reference, s.output))).unwrap();
            assert_eq!(a.len(), 5001);
            assert_eq!(a, b, "{method:?}");
        }
    }

    /// Save mid-run (with noise, turbulence and rotors), restore into a fresh loop: the rest
    /// of the run is identical.
    #[test]
    fn save_load_continues_bit_for_bit() {
        let mut cfg = FlightConfig::paper(Method::ImprovedBp);
        cfg.plant = PlantOptions { dynamics: Dynamics::RigidBody, actuation: Actuation::Rotors, ..cfg.plant };
        cfg.plant.sensors.sigma_pos = 1e-3;
        cfg.plant.sensors.delay = 2;
        cfg.plant.sensors.seed = 7;
        let mut f = Flight::new(cfg.clone(), 0.0).unwrap();
        advance_n(&mut f, 300, [0.1, 0.0, 0.0]);
        let saved = assert_restore_continues(&mut f, cfg.clone(), 300, [0.1, 0.0, 0.0]);
        let mut g = Flight::new(cfg, 0.0).unwrap();
        assert!(g.load(&saved[1..]).is_err());
    }

    /// Rotor actuation with no lag and no limits flies the paper scenario as direct actuation
    /// does, to rounding: the mixer and the rotor map are exact inverses up to the allocation
    /// matrix's rounding (relative 1e-15 per step; over 2 s of the loop the traces stay
    /// within 1e-9 m).
    #[test]
    fn rotors_without_lag_follow_direct_actuation() {
        let direct = FlightConfig::paper(Method::ImprovedBp);
        let mut rotors = direct.clone();
        rotors.plant.actuation = Actuation::Rotors;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        fly(&direct, 2.0, |s| a.push(s.state)).unwrap();
        let f = fly(&rotors, 2.0, |s| {
            assert!(!s.rotors_saturated);
            b.push(s.state)
        })
        .unwrap();
        assert!(f.vehicle().rotor_speeds().iter().all(|w| *w > 0.0));
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).amax()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "largest difference {worst}");
    }

    /// A controller that reads measurements delayed by n samples sees X_(k−n).
    #[test]
    fn the_controller_reads_the_delayed_measurement() {
        let mut cfg = FlightConfig::paper(Method::TwoSmc);
        cfg.plant.sensors.delay = 3;
        let mut samples = Vec::new();
        fly(&cfg, 0.05, |s| samples.push(*s)).unwrap();
        for k in 3..samples.len() {
            assert_eq!(samples[k].measured, samples[k - 3].state, "k = {k}");
        }
        assert_eq!(samples[1].measured, samples[0].state);
    }

    #[test]
    fn bad_configurations_are_refused() {
        let mut cfg = FlightConfig::paper(Method::TwoSmc);
        cfg.period_s = 0.0;
        assert!(matches!(Flight::new(cfg.clone(), 0.0), Err(FlightError::Config(_))));
        cfg.period_s = 1e-3;
        assert!(Flight::new(cfg.clone(), f64::NAN).is_err());
        cfg.plant = PlantOptions::preset(Preset::Crazyflie2);
        cfg.plant.max_step_s = -1.0;
        assert!(Flight::new(cfg, 0.0).is_err());
    }
}

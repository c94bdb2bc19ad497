//! The composed plant with every option of issue 14 (docs/plant-options.md): [`Vehicle`].
//!
//! - `dynamics`: the paper's Euler-angle-rate model ([`crate::dynamics::rhs`]) or the
//!   Newton–Euler quaternion model ([`super::rigid_body`]);
//! - `actuation`: U1..U4 directly, or rotor speed commands w1..w4 through the motor model
//!   ([`super::rotors`]);
//! - drag ([`super::drag`]) against the air-relative velocity, with wind from the host's inputs
//!   and the internal model ([`super::wind`]);
//! - measured outputs ([`super::sensors`]);
//! - an optional floor at z = 0.
//!
//! With the default options ([`PlantOptions::paper`]) a step IS [`crate::dynamics::advance`]
//! (the same call), so the paper plant's results are unchanged bit for bit; every option is a
//! separate code path. Everything is deterministic from the seeds, and [`Vehicle::save`] /
//! [`Vehicle::load`] carry the whole state (generators included) as a fixed-length list of
//! finite f64.
//!
//! A step (communication step h from t0, inputs held): `ceil(h/max_step)` RK4 sub-steps of
//! dt. At the start of each sub-step the turbulence is brought to its sample in force; the
//! rotor command is clamped to the speed limits and the motor speeds follow the exact
//! exponential of the first-order lag (each RK4 stage reads the speed at its own time); the gust
//! is evaluated at each stage's time. After each sub-step the quaternion is renormalised, the
//! floor applied, and the state checked (finite, |position| ≤ 1e4 m). Then the sensors take one
//! sample (unless they are transparent: no noise, bias or delay). On error nothing changes.
#![forbid(unsafe_code)]

use super::rigid_body::{
    self as rb, check_finite_box, euler_from_quat, from_paper_state, paper_outputs, quat_from_euler, rb_idx, rk4,
    rotation, rotation_from_euler, RbState, RB_STATE_NAMES,
};
use super::rotors::RotorParams;
use super::sensors::{SensorParams, Sensors, N_CHANNELS};
use super::vehicles::{Airframe, Preset};
use super::wind::{Wind, WindParams};
use super::{advance, check_state, idx, substeps, Input, State, StepError, MAX_SUBSTEPS};
use crate::control::frames::body_rates_from_euler;

/// The `dynamics` Enumeration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dynamics {
    /// 1: the paper's Euler-angle-rate model (the default).
    Paper,
    /// 2: Newton–Euler with body rates and a quaternion.
    RigidBody,
}

impl Dynamics {
    pub fn from_i32(v: i32) -> Option<Dynamics> {
        match v {
            1 => Some(Dynamics::Paper),
            2 => Some(Dynamics::RigidBody),
            _ => None,
        }
    }
}

/// The `actuation` Enumeration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuation {
    /// 1: U1..U4 act directly (the default).
    Direct,
    /// 2: rotor speed commands w1..w4 through the motor model.
    Rotors,
}

impl Actuation {
    pub fn from_i32(v: i32) -> Option<Actuation> {
        match v {
            1 => Some(Actuation::Direct),
            2 => Some(Actuation::Rotors),
            _ => None,
        }
    }
}

/// Every option of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOptions {
    pub dynamics: Dynamics,
    pub actuation: Actuation,
    /// Mass, inertia, l, d, g, rotors and drag (see [`Preset`]).
    pub airframe: Airframe,
    pub wind: WindParams,
    pub sensors: SensorParams,
    /// A floor at z = 0.
    pub ground: bool,
    /// Largest RK4 sub-step \[s\].
    pub max_step_s: f64,
    /// Motor speeds at the start [rad/s]; `None`: the speeds that hold the weight
    /// ([`RotorParams::hover_speeds`]). Only used with rotor actuation.
    pub initial_rotor_speeds: Option<[f64; 4]>,
}

impl Default for PlantOptions {
    fn default() -> Self {
        PlantOptions::paper()
    }
}

impl PlantOptions {
    /// The paper's plant: Table 1, paper dynamics, direct actuation, no drag, wind, noise or
    /// floor, 1 ms sub-steps.
    pub fn paper() -> PlantOptions {
        PlantOptions::preset(Preset::PaperTable1)
    }

    /// The given vehicle with every other option at its default.
    pub fn preset(p: Preset) -> PlantOptions {
        PlantOptions {
            dynamics: Dynamics::Paper,
            actuation: Actuation::Direct,
            airframe: p.airframe(),
            wind: WindParams::NONE,
            sensors: SensorParams::PERFECT,
            ground: false,
            max_step_s: 1e-3,
            initial_rotor_speeds: None,
        }
    }

    /// True when a step is exactly the paper plant's [`advance`].
    pub fn is_paper_path(&self) -> bool {
        self.dynamics == Dynamics::Paper
            && self.actuation == Actuation::Direct
            && !self.airframe.drag.has_translational()
            && !self.airframe.drag.has_angular()
            && !self.ground
    }

    pub fn validate(&self) -> Result<(), String> {
        let p = &self.airframe.plant;
        for (name, v) in [
            ("m", p.m_kg),
            ("l", p.l_m),
            ("Ix", p.ix),
            ("Iy", p.iy),
            ("Iz", p.iz),
            ("g", p.g),
            ("d", p.d),
            ("max_step", self.max_step_s),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("{name} = {v} must be finite and > 0"));
            }
        }
        self.airframe.rotors.validate()?;
        self.airframe.drag.validate()?;
        self.wind.validate()?;
        self.sensors.validate()?;
        if let Some(w) = self.initial_rotor_speeds {
            if !w.iter().all(|v| v.is_finite()) {
                return Err(format!("initial rotor speeds {w:?} must be finite"));
            }
        }
        Ok(())
    }
}

/// The inputs held over one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    /// U1..U4 (direct actuation).
    pub u: Input,
    /// Rotor speed commands w1..w4 [rad/s] (rotor actuation).
    pub w_cmd: [f64; 4],
    /// The host's wind, world frame [m/s].
    pub wind: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Body {
    Paper(State),
    Rigid(RbState),
}

/// Everything a host reads after a step (or after [`Vehicle::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// The true state in the paper's 12 outputs x … ψ̇ (Euler angles ZYX, unwrapped to stay
    /// continuous, and their rates).
    pub state: State,
    /// Body rates p, q, r [rad/s].
    pub pqr: [f64; 3],
    /// Attitude quaternion q0..q3 (scalar first).
    pub quat: [f64; 4],
    /// Motor speeds w1..w4 [rad/s] (the clamped initial speeds under direct actuation: 0).
    pub rotor_speeds: [f64; 4],
    /// The internal wind at the current time (mean + gust + turbulence), world [m/s]; the
    /// host's wind input comes on top.
    pub wind: [f64; 3],
    /// The measured outputs `meas_x … meas_psi_dot meas_p meas_q meas_r`.
    pub measured: [f64; N_CHANNELS],
}

const MOTOR_NAMES: [&str; 4] = ["w1", "w2", "w3", "w4"];

/// The composed plant: options, state, generators.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    opts: PlantOptions,
    paper_path: bool,
    /// The sensors measure the truth (no noise, bias or delay): cached from the options.
    transparent: bool,
    body: Body,
    motors: [f64; 4],
    /// Output Euler angles (rigid body: unwrapped from the quaternion's).
    euler: [f64; 3],
    wind: Wind,
    sensors: Sensors,
    t_s: f64,
}

/// Add a multiple of 2π to `raw` to bring it nearest to `prev`.
#[inline]
fn unwrap(raw: f64, prev: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    raw + two_pi * ((prev - raw) / two_pi).round()
}

impl Vehicle {
    /// Values [`Vehicle::save`] writes (fixed, whatever the options).
    pub const N_SAVE_F64: usize = 1 + 13 + 4 + 3 + Wind::N_SAVE_F64 + Sensors::N_SAVE_F64;

    /// The plant at time `t0_s` in the paper state `x0` (position, Euler angles, velocity,
    /// Euler-angle rates), the sensors primed with a first sample.
    pub fn new(opts: PlantOptions, x0: &State, t0_s: f64) -> Result<Vehicle, String> {
        opts.validate()?;
        if !x0.iter().all(|v| v.is_finite()) || !t0_s.is_finite() {
            return Err("the start state and time must be finite".into());
        }
        let body = match opts.dynamics {
            Dynamics::Paper => Body::Paper(*x0),
            Dynamics::RigidBody => Body::Rigid(from_paper_state(x0)),
        };
        let rotors = &opts.airframe.rotors;
        let motors = match (opts.actuation, opts.initial_rotor_speeds) {
            (Actuation::Direct, _) => [0.0; 4],
            (Actuation::Rotors, Some(w)) => rotors.clamp(&w),
            (Actuation::Rotors, None) => {
                let weight = opts.airframe.plant.m_kg * opts.airframe.plant.g;
                rotors.hover_speeds(weight).ok_or("the rotor geometry cannot hover (singular, or a rotor would need negative thrust): give initial rotor speeds")?
            }
        };
        let euler = [x0[idx::PHI], x0[idx::THETA], x0[idx::PSI]];
        let wind = Wind::new(opts.wind, t0_s);
        let mut v = Vehicle {
            opts,
            paper_path: opts.is_paper_path(),
            transparent: opts.sensors.is_transparent(),
            body,
            motors,
            euler,
            wind,
            // Placeholder until the true state is known (perfect sensors draw nothing).
            sensors: Sensors::new(SensorParams::PERFECT, &[0.0; N_CHANNELS]),
            t_s: t0_s,
        };
        v.sensors = Sensors::new(opts.sensors, &v.truth());
        Ok(v)
    }

    pub fn options(&self) -> &PlantOptions {
        &self.opts
    }

    /// Time of the current state \[s\].
    pub fn time(&self) -> f64 {
        self.t_s
    }

    /// The paper's 12 outputs of the true state.
    pub fn state12(&self) -> State {
        match &self.body {
            Body::Paper(x) => *x,
            Body::Rigid(x) => paper_outputs(x, self.euler),
        }
    }

    /// Body rates p, q, r.
    pub fn body_rates(&self) -> [f64; 3] {
        match &self.body {
            Body::Paper(x) => {
                body_rates_from_euler(x[idx::PHI], x[idx::THETA], [x[idx::PHI_DOT], x[idx::THETA_DOT], x[idx::PSI_DOT]])
            }
            Body::Rigid(x) => rb::body_rates(x),
        }
    }

    /// Attitude quaternion (scalar first).
    pub fn quaternion(&self) -> [f64; 4] {
        match &self.body {
            Body::Paper(x) => quat_from_euler(x[idx::PHI], x[idx::THETA], x[idx::PSI]),
            Body::Rigid(x) => rb::quat(x),
        }
    }

    /// Motor speeds w1..w4 [rad/s].
    pub fn rotor_speeds(&self) -> [f64; 4] {
        self.motors
    }

    /// Total thrust \[N\] and body torque [N·m] of the current motor speeds.
    pub fn rotor_wrench(&self) -> (f64, [f64; 3]) {
        self.opts.airframe.rotors.forward(&self.motors)
    }

    /// True when the sensors measure the truth (no noise, bias or delay).
    #[inline]
    pub fn sensors_transparent(&self) -> bool {
        self.transparent
    }

    /// The current (delayed, noisy) measurement. With transparent sensors (no noise, bias or
    /// delay) it is the truth, and no sample is taken in a step.
    pub fn measured(&self) -> [f64; N_CHANNELS] {
        if self.transparent {
            self.truth()
        } else {
            *self.sensors.measured()
        }
    }

    /// The internal wind at the current time.
    pub fn wind_internal(&self) -> [f64; 3] {
        self.wind.at(self.t_s)
    }

    pub fn outputs(&self) -> Outputs {
        Outputs {
            state: self.state12(),
            pqr: self.body_rates(),
            quat: self.quaternion(),
            rotor_speeds: self.motors,
            wind: self.wind_internal(),
            measured: self.measured(),
        }
    }

    /// The true values of the sensor channels.
    fn truth(&self) -> [f64; N_CHANNELS] {
        let x = self.state12();
        let pqr = self.body_rates();
        let mut t = [0.0; N_CHANNELS];
        t[..12].copy_from_slice(x.as_slice());
        t[12..].copy_from_slice(&pqr);
        t
    }

    /// Advance over one communication step `h` from `t0_s` with the inputs held. On error
    /// nothing changes (state, generators, sensors).
    pub fn step(&mut self, t0_s: f64, h: f64, inp: &PlantInputs) -> Result<(), StepError> {
        let max_step = self.opts.max_step_s;
        let ratio = h / max_step;
        if ratio.is_nan() || ratio > MAX_SUBSTEPS as f64 {
            return Err(StepError::TooManySubsteps { h_s: h, max_step_s: max_step });
        }
        if self.paper_path {
            // The paper plant feels no wind: only a turbulence generator has state to advance
            // (the others nothing to copy).
            let Body::Paper(x) = &self.body else { unreachable!("the paper path has a paper state") };
            let mut next = *x;
            advance(&self.opts.airframe.plant, &mut next, &inp.u, t0_s, h, max_step)?;
            if self.wind.has_turbulence() {
                let mut wind = self.wind;
                wind.advance_to(t0_s + h)?;
                self.wind = wind;
            }
            self.body = Body::Paper(next);
        } else {
            let mut wind = self.wind;
            let (body, motors) = self.integrate(&mut wind, t0_s, h, inp)?;
            wind.advance_to(t0_s + h)?;
            // Commit.
            self.body = body;
            self.motors = motors;
            self.wind = wind;
            if let Body::Rigid(x) = &self.body {
                let raw = euler_from_quat(rb::quat(x));
                self.euler = [unwrap(raw[0], self.euler[0]), raw[1], unwrap(raw[2], self.euler[2])];
            }
        }
        self.t_s = t0_s + h;
        if !self.transparent {
            let truth = self.truth();
            self.sensors.sample(&truth);
        }
        Ok(())
    }

    /// The extended path: RK4 sub-steps with motors, drag, wind and floor.
    fn integrate(&self, wind: &mut Wind, t0_s: f64, h: f64, inp: &PlantInputs) -> Result<(Body, [f64; 4]), StepError> {
        let n = substeps(h, self.opts.max_step_s);
        let dt = h / n as f64;
        let Airframe { plant: p, rotors, drag } = self.opts.airframe;
        let rotor_actuation = self.opts.actuation == Actuation::Rotors;
        let cmd = rotors.clamp(&inp.w_cmd);
        let (e_half, e_full) = rotors.decay(dt);
        let e_start = if rotors.tau_motor_s > 0.0 { 1.0 } else { 0.0 };
        let gust = self.opts.wind.gust;
        let mut body = self.body;
        let mut motors = self.motors;
        for i in 0..n {
            let ts = t0_s + i as f64 * dt;
            wind.advance_to(ts)?;
            let held = wind.held();
            let held = [inp.wind[0] + held[0], inp.wind[1] + held[1], inp.wind[2] + held[2]];
            let w0 = motors;
            let speeds = |s: f64| {
                let e = if s == 0.0 {
                    e_start
                } else if s == dt {
                    e_full
                } else {
                    e_half
                };
                RotorParams::speed_at(&w0, &cmd, e)
            };
            let wind_at = |s: f64| {
                let g = gust.velocity(ts + s);
                [held[0] + g[0], held[1] + g[1], held[2] + g[2]]
            };
            let at = ts + dt;
            body = match body {
                Body::Rigid(x) => {
                    let f = |s: f64, x: &RbState| {
                        let (thrust, mut torque) =
                            if rotor_actuation { rotors.forward(&speeds(s)) } else { rb::direct_wrench(&p, &inp.u) };
                        if drag.has_angular() {
                            let d = drag.torque_body(rb::body_rates(x));
                            torque = [torque[0] + d[0], torque[1] + d[1], torque[2] + d[2]];
                        }
                        let force = if drag.has_translational() {
                            let v = [x[rb_idx::VX], x[rb_idx::VY], x[rb_idx::VZ]];
                            drag.force_world(&rotation(rb::quat(x)), v, wind_at(s))
                        } else {
                            [0.0; 3]
                        };
                        rb::rhs(&p, x, thrust, torque, force)
                    };
                    let mut y = rk4(&x, dt, f);
                    rb::normalize_quat(&mut y);
                    if self.opts.ground && y[rb_idx::Z] <= 0.0 {
                        y[rb_idx::Z] = 0.0;
                        y[rb_idx::VZ] = y[rb_idx::VZ].max(0.0);
                    }
                    check_finite_box(y.as_slice(), &RB_STATE_NAMES, [rb_idx::X, rb_idx::Y, rb_idx::Z], at)?;
                    Body::Rigid(y)
                }
                Body::Paper(x) => {
                    let f = |s: f64, x: &State| {
                        let mut u = if rotor_actuation {
                            let (thrust, tau) = rotors.forward(&speeds(s));
                            [thrust, tau[0] / p.l_m, tau[1] / p.l_m, tau[2] / p.d]
                        } else {
                            inp.u
                        };
                        if drag.has_angular() {
                            let pqr = body_rates_from_euler(
                                x[idx::PHI],
                                x[idx::THETA],
                                [x[idx::PHI_DOT], x[idx::THETA_DOT], x[idx::PSI_DOT]],
                            );
                            let d = drag.torque_body(pqr);
                            u[1] += d[0] / p.l_m;
                            u[2] += d[1] / p.l_m;
                            u[3] += d[2] / p.d;
                        }
                        let mut dx = super::rhs(&p, x, &u);
                        if drag.has_translational() {
                            let r = rotation_from_euler(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
                            let v = [x[idx::X_DOT], x[idx::Y_DOT], x[idx::Z_DOT]];
                            let fw = drag.force_world(&r, v, wind_at(s));
                            dx[idx::X_DOT] += fw[0] / p.m_kg;
                            dx[idx::Y_DOT] += fw[1] / p.m_kg;
                            dx[idx::Z_DOT] += fw[2] / p.m_kg;
                        }
                        dx
                    };
                    let mut y = rk4(&x, dt, f);
                    if self.opts.ground && y[idx::Z] <= 0.0 {
                        y[idx::Z] = 0.0;
                        y[idx::Z_DOT] = y[idx::Z_DOT].max(0.0);
                    }
                    check_state(&y, at)?;
                    Body::Paper(y)
                }
            };
            if rotor_actuation {
                motors = RotorParams::speed_at(&w0, &cmd, e_full);
                if let Some(i) = motors.iter().position(|w| !w.is_finite()) {
                    return Err(StepError::NonFinite { component: MOTOR_NAMES[i], value: motors[i], at_s: at });
                }
            }
        }
        Ok((body, motors))
    }

    /// The values [`Vehicle::save`] writes with these options (at most [`Vehicle::N_SAVE_F64`]:
    /// the sensors' delay line has `delay + 1` samples).
    pub fn save_len(&self) -> usize {
        21 + Wind::N_SAVE_F64 + self.sensors.save_len()
    }

    /// Append the whole state as [`Vehicle::save_len`] finite values: time, body (13 slots;
    /// the paper state uses 12), motor speeds, output Euler angles, wind/turbulence generator,
    /// sensors (generator, delay line).
    pub fn save(&self, out: &mut Vec<f64>) {
        // Slices, not element by element: the runtime saves this after every step.
        out.push(self.t_s);
        match &self.body {
            Body::Paper(x) => {
                out.extend_from_slice(x.as_slice());
                out.push(0.0);
            }
            Body::Rigid(x) => out.extend_from_slice(x.as_slice()),
        }
        out.extend_from_slice(&self.motors);
        out.extend_from_slice(&self.euler);
        self.wind.save(out);
        self.sensors.save(out);
    }

    /// Restore what [`Vehicle::save`] wrote, into a vehicle built with the same options. On
    /// error nothing changes.
    pub fn load(&mut self, v: &[f64]) -> Result<(), String> {
        if v.len() != self.save_len() {
            return Err(format!("plant state: {} values, expected {}", v.len(), self.save_len()));
        }
        if !v[..21].iter().all(|x| x.is_finite()) {
            return Err("plant state: non-finite value".into());
        }
        let mut next = self.clone();
        next.t_s = v[0];
        next.body = match self.body {
            Body::Paper(_) => Body::Paper(State::from_column_slice(&v[1..13])),
            Body::Rigid(_) => Body::Rigid(RbState::from_column_slice(&v[1..14])),
        };
        next.motors.copy_from_slice(&v[14..18]);
        next.euler.copy_from_slice(&v[18..21]);
        let (w, s) = v[21..].split_at(Wind::N_SAVE_F64);
        next.wind.load(w)?;
        next.sensors.load(s)?;
        *self = next;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::mixer::{Mixer, MixerParams};
    use crate::dynamics::drag::DragParams;
    use crate::dynamics::wind::{DrydenForm, DrydenParams, GustParams};
    use crate::dynamics::PlantParams;

    fn manoeuvre(t: f64, p: &PlantParams) -> Input {
        [
            p.m_kg * p.g * (1.0 + 0.05 * (0.7 * t).sin()),
            0.3 * (3.0 * t).sin(),
            0.2 * (2.0 * t).cos(),
            0.5 * (1.5 * t).sin(),
        ]
    }

    fn run(v: &mut Vehicle, inputs: impl Fn(f64) -> PlantInputs, t_end: f64, h: f64) {
        let n = (t_end / h).round() as u64;
        let t0 = v.time();
        for k in 0..n {
            let t = t0 + k as f64 * h;
            v.step(t, h, &inputs(t)).unwrap();
        }
    }

    fn bits(x: &[f64]) -> Vec<u64> {
        x.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn the_default_plant_is_the_paper_plant_bit_for_bit() {
        let opts = PlantOptions::default();
        assert!(opts.is_paper_path());
        let p = opts.airframe.plant;
        assert_eq!(p, PlantParams::TABLE1);
        let mut x0 = State::zeros();
        x0[idx::Z] = 0.3;
        let mut v = Vehicle::new(opts, &x0, 0.0).unwrap();
        let mut x = x0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let u = manoeuvre(t, &p);
            v.step(t, 1e-3, &PlantInputs { u, ..Default::default() }).unwrap();
            advance(&p, &mut x, &u, t, 1e-3, 1e-3).unwrap();
            assert_eq!(bits(v.state12().as_slice()), bits(x.as_slice()), "k = {k}");
            // Perfect sensors: the measurement is the state.
            assert_eq!(v.measured()[..12], x.as_slice()[..]);
        }
    }

    /// Demand (F, τ) mixed by the controller's mixer; the plant fed the rotor speeds must move
    /// as the plant fed U = (F, τx/l, τy/l, τz/d) of the mixer's own forward map.
    #[test]
    fn rotors_without_lag_or_limits_equal_direct_actuation() {
        for dynamics in [Dynamics::Paper, Dynamics::RigidBody] {
            let mut opts = PlantOptions::preset(Preset::Px4SihQuadX);
            opts.airframe.drag = DragParams::NONE;
            opts.airframe.rotors.tau_motor_s = 0.0;
            opts.airframe.rotors.w_max = 1e5;
            opts.dynamics = dynamics;
            let p = opts.airframe.plant;
            let mixer = Mixer::new(MixerParams { thrust_max_n: 1e6, ..opts.airframe.rotors.geometry }).unwrap();
            let demand = |t: f64| {
                mixer.mix(
                    p.m_kg * p.g * (1.0 + 0.1 * t.sin()),
                    [0.02 * (3.0 * t).sin(), 0.015 * (2.0 * t).cos(), 0.004 * t.sin()],
                )
            };
            let direct_opts = PlantOptions { actuation: Actuation::Direct, ..opts };
            let rotor_opts = PlantOptions { actuation: Actuation::Rotors, ..opts };
            let mut a = Vehicle::new(direct_opts, &State::zeros(), 0.0).unwrap();
            let mut b = Vehicle::new(rotor_opts, &State::zeros(), 0.0).unwrap();
            run(
                &mut a,
                |t| {
                    let m = demand(t);
                    PlantInputs {
                        u: [m.total_n, m.torque_nm[0] / p.l_m, m.torque_nm[1] / p.l_m, m.torque_nm[2] / p.d],
                        ..Default::default()
                    }
                },
                3.0,
                1e-3,
            );
            run(&mut b, |t| PlantInputs { w_cmd: demand(t).speed_rad_s, ..Default::default() }, 3.0, 1e-3);
            let (xa, xb) = (a.state12(), b.state12());
            // The rotor thrusts pass through sqrt and square (a few ulp of F per step): over
            // 3000 steps the states agree to ~1e-12 of their scale.
            let scale = xa.amax().max(1.0);
            assert!((xa - xb).amax() < 1e-11 * scale, "{dynamics:?}: {}", (xa - xb).amax());
            assert!(xa.amax() > 0.1, "the manoeuvre moved the vehicle");
            assert_eq!(b.rotor_speeds(), demand(3.0 - 1e-3).speed_rad_s);
        }
    }

    #[test]
    fn motor_lag_and_limits_act() {
        let mut opts = PlantOptions::preset(Preset::Px4SihQuadX);
        opts.actuation = Actuation::Rotors;
        opts.dynamics = Dynamics::RigidBody;
        let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
        let w0 = v.rotor_speeds()[0];
        // A command above w_max is clamped; the speed approaches w_max with τ = 50 ms.
        run(&mut v, |_| PlantInputs { w_cmd: [5000.0; 4], ..Default::default() }, 0.05, 1e-3);
        let exact = 1000.0 + (w0 - 1000.0) * (-1.0f64).exp();
        assert!((v.rotor_speeds()[0] - exact).abs() < 1e-9, "{} vs {exact}", v.rotor_speeds()[0]);
    }

    /// Free fall from rest, body level, drag along z: v(t) closed forms.
    fn fall(dynamics: Dynamics, k: f64, c: f64, t_end: f64) -> (Vehicle, PlantParams) {
        let mut opts = PlantOptions::paper();
        opts.dynamics = dynamics;
        opts.airframe.drag = DragParams { linear: [0.0, 0.0, k], quadratic: [0.0, 0.0, c], angular: [0.0; 3] };
        let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
        run(&mut v, |_| PlantInputs::default(), t_end, 1e-3);
        (v, opts.airframe.plant)
    }

    #[test]
    fn drag_gives_the_closed_form_fall_and_terminal_velocity() {
        for dynamics in [Dynamics::Paper, Dynamics::RigidBody] {
            // Linear: v(t) = −(m g/k)(1 − e^(−k t/m)).
            let (k, t) = (2.0, 3.0);
            let (v, p) = fall(dynamics, k, 0.0, t);
            let exact = -(p.m_kg * p.g / k) * (1.0 - (-k * t / p.m_kg).exp());
            // RK4 global error ~ (k dt/m)⁴ relative: ≪ 1e-12; rounding over 3000 steps ~1e-12.
            assert!(
                (v.state12()[idx::Z_DOT] - exact).abs() < 1e-10,
                "{dynamics:?}: {} vs {exact}",
                v.state12()[idx::Z_DOT]
            );
            // Quadratic: v(t) = −v_t tanh(g t/v_t), v_t = √(m g/c).
            let (c, t) = (0.5, 3.0);
            let (v, p) = fall(dynamics, 0.0, c, t);
            let vt = (p.m_kg * p.g / c).sqrt();
            let exact = -vt * (p.g * t / vt).tanh();
            assert!(
                (v.state12()[idx::Z_DOT] - exact).abs() < 1e-10,
                "{dynamics:?}: {} vs {exact}",
                v.state12()[idx::Z_DOT]
            );
            // Both: the terminal speed is the positive root of k v + c v² = m g. After 20 s
            // (≥ 25 time constants) the transient is below 1e-10.
            let (k, c) = (0.4, 0.3);
            let (v, p) = fall(dynamics, k, c, 20.0);
            let vt = DragParams::terminal_speed(p.m_kg * p.g, k, c);
            assert!((v.state12()[idx::Z_DOT] + vt).abs() < 1e-9, "{dynamics:?}: {} vs {vt}", v.state12()[idx::Z_DOT]);
        }
    }

    #[test]
    fn a_steady_wind_carries_the_vehicle_at_its_speed() {
        // Hover thrust, linear drag k, wind W along x: v_x(t) = W (1 − e^(−k t/m)); the host's
        // wind input and the internal mean wind are the same wind (bit for bit).
        for dynamics in [Dynamics::Paper, Dynamics::RigidBody] {
            let mut opts = PlantOptions::paper();
            opts.dynamics = dynamics;
            opts.airframe.drag.linear = [0.8; 3];
            let p = opts.airframe.plant;
            let hover = PlantInputs { u: [p.m_kg * p.g, 0.0, 0.0, 0.0], ..Default::default() };
            let mut a = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
            run(&mut a, |_| PlantInputs { wind: [1.5, 0.0, 0.0], ..hover }, 4.0, 1e-3);
            let mut with_mean = opts;
            with_mean.wind.mean = [1.5, 0.0, 0.0];
            let mut b = Vehicle::new(with_mean, &State::zeros(), 0.0).unwrap();
            run(&mut b, |_| hover, 4.0, 1e-3);
            assert_eq!(bits(a.state12().as_slice()), bits(b.state12().as_slice()));
            let exact = 1.5 * (1.0 - (-0.8 * 4.0 / p.m_kg).exp());
            assert!((a.state12()[idx::X_DOT] - exact).abs() < 1e-10, "{} vs {exact}", a.state12()[idx::X_DOT]);
            assert_eq!(b.wind_internal(), [1.5, 0.0, 0.0]);
        }
    }

    #[test]
    fn the_floor_holds_the_vehicle_without_bounce() {
        for dynamics in [Dynamics::Paper, Dynamics::RigidBody] {
            let mut opts = PlantOptions::paper();
            opts.dynamics = dynamics;
            opts.ground = true;
            let p = opts.airframe.plant;
            // Resting with half the weight as thrust: stays at z = 0 with zero velocity.
            let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
            run(&mut v, |_| PlantInputs { u: [0.5 * p.m_kg * p.g, 0.0, 0.0, 0.0], ..Default::default() }, 2.0, 1e-3);
            assert_eq!((v.state12()[idx::Z], v.state12()[idx::Z_DOT]), (0.0, 0.0));
            // Dropped from 1 m: lands (at t = √(2/g) ≈ 0.45 s) and stays, no bounce.
            let mut x0 = State::zeros();
            x0[idx::Z] = 1.0;
            let mut v = Vehicle::new(opts, &x0, 0.0).unwrap();
            let mut landed_at = None;
            for k in 0..2000 {
                let t = k as f64 * 1e-3;
                v.step(t, 1e-3, &PlantInputs::default()).unwrap();
                let x = v.state12();
                assert!(x[idx::Z] >= 0.0);
                if x[idx::Z] == 0.0 && landed_at.is_none() {
                    landed_at = Some(t + 1e-3);
                }
                if landed_at.is_some() {
                    assert_eq!((x[idx::Z], x[idx::Z_DOT]), (0.0, 0.0), "t = {t}");
                }
            }
            let t_land = (2.0 / p.g).sqrt();
            assert!((landed_at.unwrap() - t_land).abs() <= 1e-3, "{landed_at:?} vs {t_land}");
            // Take-off from the floor: with thrust 1.2 m g, z = ½ (0.2 g) t² exactly as in free
            // space (RK4 is exact for constant acceleration).
            let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
            run(&mut v, |_| PlantInputs { u: [1.2 * p.m_kg * p.g, 0.0, 0.0, 0.0], ..Default::default() }, 1.0, 1e-3);
            let a = 1.2 * p.m_kg * p.g / p.m_kg - p.g;
            assert!((v.state12()[idx::Z] - 0.5 * a).abs() < 1e-12, "{}", v.state12()[idx::Z]);
        }
    }

    #[test]
    fn rigid_body_yaw_angle_stays_continuous_past_pi() {
        let mut opts = PlantOptions::paper();
        opts.dynamics = Dynamics::RigidBody;
        let p = opts.airframe.plant;
        let u4 = 1.0;
        let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
        run(&mut v, |_| PlantInputs { u: [p.m_kg * p.g, 0.0, 0.0, u4], ..Default::default() }, 4.0, 1e-3);
        let psi = p.d * u4 * 16.0 / (2.0 * p.iz); // 3.64 rad > π
        assert!(psi > std::f64::consts::PI);
        assert!((v.state12()[idx::PSI] - psi).abs() < 1e-10, "{} vs {psi}", v.state12()[idx::PSI]);
        assert!((v.state12()[idx::PSI_DOT] - u4 * 4.0 / p.iz).abs() < 1e-12);
    }

    /// Every option at once: rigid body, rotors with lag and limits, drag, host wind, mean
    /// wind, a gust, turbulence, noisy delayed sensors, the floor.
    fn everything() -> PlantOptions {
        let mut opts = PlantOptions::preset(Preset::Px4SihQuadX);
        opts.dynamics = Dynamics::RigidBody;
        opts.actuation = Actuation::Rotors;
        opts.airframe.drag.quadratic = [0.05, 0.05, 0.1];
        opts.ground = true;
        opts.wind = WindParams {
            mean: [1.0, 0.5, 0.0],
            gust: GustParams { start_s: 0.5, duration_s: 1.0, amplitude: [2.0, -1.0, 0.5] },
            turbulence: DrydenParams {
                sigma: [0.8, 0.6, 0.3],
                length_m: [20.0, 20.0, 5.0],
                airspeed_m_s: 1.2,
                sample_s: 2e-3,
                seed: 5,
                form: DrydenForm::MilF8785c,
            },
        };
        opts.sensors = SensorParams {
            sigma_pos: 0.005,
            sigma_angle: 0.0087,
            sigma_vel: 0.03,
            sigma_rate: 0.02,
            bias: [0.001; N_CHANNELS],
            delay: 3,
            seed: 8,
        };
        opts
    }

    fn everything_inputs(t: f64) -> PlantInputs {
        let w = 700.0 + 30.0 * (5.0 * t).sin();
        PlantInputs { w_cmd: [w + 5.0, w - 5.0, w + 3.0 * t, w], wind: [0.2 * t, 0.0, -0.1], ..Default::default() }
    }

    #[test]
    fn save_mid_gust_restore_and_continue_bit_for_bit() {
        for dynamics in [Dynamics::RigidBody, Dynamics::Paper] {
            let opts = PlantOptions { dynamics, ..everything() };
            let mut x0 = State::zeros();
            x0[idx::Z] = 1.0;
            let mut v = Vehicle::new(opts, &x0, 0.0).unwrap();
            let h = 1e-3;
            let mut k = 0u64;
            // Into the gust (0.5 .. 1.5 s).
            while k < 800 {
                v.step(k as f64 * h, h, &everything_inputs(k as f64 * h)).unwrap();
                k += 1;
            }
            assert!(v.wind_internal() != [1.0, 0.5, 0.0]);
            let mut saved = Vec::new();
            v.save(&mut saved);
            // docs/plant-options.md §7 gives the layout: 38 + 26 + 15 (delay + 1), delay 3 here.
            assert_eq!(saved.len(), 38 + 26 + 15 * 4);
            assert_eq!(Vehicle::N_SAVE_F64, 38 + 26 + 15 * 101);
            assert!(saved.iter().all(|x| x.is_finite()));
            let k_saved = k;
            let mut trace_a = Vec::new();
            while k < 1600 {
                v.step(k as f64 * h, h, &everything_inputs(k as f64 * h)).unwrap();
                let o = v.outputs();
                trace_a.extend(o.state.iter().chain(&o.measured).chain(&o.rotor_speeds).chain(&o.wind).copied());
                k += 1;
            }
            // A fresh vehicle with the same options, restored, continues identically.
            let mut w = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
            w.load(&saved).unwrap();
            let mut trace_b = Vec::new();
            for k in k_saved..1600 {
                w.step(k as f64 * h, h, &everything_inputs(k as f64 * h)).unwrap();
                let o = w.outputs();
                trace_b.extend(o.state.iter().chain(&o.measured).chain(&o.rotor_speeds).chain(&o.wind).copied());
            }
            assert_eq!(bits(&trace_a), bits(&trace_b), "{dynamics:?}");
            assert_eq!(w, v);
            // Measured differs from the truth (noise is on), and the run is deterministic.
            assert!(v.measured()[0] != v.state12()[0]);
        }
    }

    #[test]
    fn runs_are_deterministic_and_seeds_matter() {
        let go = |opts: PlantOptions| {
            let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
            run(&mut v, everything_inputs, 1.0, 1e-3);
            let mut s = Vec::new();
            v.save(&mut s);
            bits(&s)
        };
        assert_eq!(go(everything()), go(everything()));
        let mut other = everything();
        other.wind.turbulence.seed = 6;
        assert_ne!(go(everything()), go(other));
    }

    #[test]
    fn a_failed_step_changes_nothing() {
        let mut v = Vehicle::new(everything(), &State::zeros(), 0.0).unwrap();
        run(&mut v, everything_inputs, 0.1, 1e-3);
        let mut before = Vec::new();
        v.save(&mut before);
        let bad = PlantInputs { w_cmd: [f64::NAN, 700.0, 700.0, 700.0], ..Default::default() };
        assert!(matches!(v.step(0.1, 1e-3, &bad), Err(StepError::NonFinite { .. })));
        let bad_wind = PlantInputs { wind: [f64::INFINITY, 0.0, 0.0], ..everything_inputs(0.1) };
        assert!(v.step(0.1, 1e-3, &bad_wind).is_err());
        let mut after = Vec::new();
        v.save(&mut after);
        assert_eq!(bits(&before), bits(&after));
        // A wrong-length or corrupt state is refused, also without a change.
        assert!(v.load(&before[1..]).is_err());
        let mut corrupt = before.clone();
        corrupt[21] = 0.5; // turbulence sample index
        assert!(v.load(&corrupt).is_err());
        let mut again = Vec::new();
        v.save(&mut again);
        assert_eq!(bits(&before), bits(&again));
    }

    #[test]
    fn invalid_options_are_refused() {
        let mut o = PlantOptions::paper();
        o.airframe.plant.m_kg = 0.0;
        assert!(Vehicle::new(o, &State::zeros(), 0.0).is_err());
        let mut o = PlantOptions::paper();
        o.airframe.drag.linear[0] = -1.0;
        assert!(Vehicle::new(o, &State::zeros(), 0.0).is_err());
        let mut o = PlantOptions::paper();
        o.wind.turbulence.sigma = [1.0; 3];
        o.wind.turbulence.airspeed_m_s = 0.0;
        assert!(Vehicle::new(o, &State::zeros(), 0.0).is_err());
        assert_eq!(Dynamics::from_i32(2), Some(Dynamics::RigidBody));
        assert_eq!(Actuation::from_i32(3), None);
    }
}

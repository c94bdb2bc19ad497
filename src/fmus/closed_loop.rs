//! QuadrotorClosedLoop FMU: trajectory → controller → plant in one instance, behind the
//! generated variable table of `modelDescription/QuadrotorClosedLoop.xml`.
//!
//! The loop is [`quadrotor::flight::Flight`]: at every internal sample
//! t_k = t_0 + k·control_period the reference, the controller output U_k on the measured state,
//! under rotor actuation the mixer's rotor speed commands, the tuning step, then the plant
//! [`quadrotor::dynamics::plant::Vehicle`] over one control period with its inputs held (RK4
//! sub-steps of at most `max_step`). A communication step h must be a whole number of control
//! periods (within 1e-9 relative); `fmi2DoStep(t, h)` runs h/control_period samples. The
//! outputs read at a communication point are the sample there (true state X_K, reference,
//! U_K, ...). With the default plant options this is the paper loop of
//! [`quadrotor::sim::run`] bit for bit, and so the three-FMU co-simulation at the same control
//! period. The plant options and the `vehicle` preset rule: docs/plant-options.md §13.
#![forbid(unsafe_code)]

use super::control_options::option_params_of;
use super::control_options::{self, OptionParams, Profile};
use super::plant_options::{self as shared, choices_of};
use super::TuningVrs;
use crate::generated::quadrotor_closed_loop::{vr, Vars};
use fmi2_slave::model::{Model, ParamError};
use quadrotor::control::mixer::Mixer;
use quadrotor::control::{ControlOutput, ControllerConfig, NominalParams};
use quadrotor::dynamics::plant::{Actuation, PlantOptions};
use quadrotor::dynamics::sensors::N_CHANNELS;
use quadrotor::dynamics::vehicles::{Airframe, Preset};
use quadrotor::dynamics::State;
use quadrotor::flight::{rotor_mixer, Flight, FlightConfig, FlightSample};
use quadrotor::trajectory::{Waypoint, MAX_WAYPOINTS};

/// Relative tolerance on "h is a whole number of control periods".
pub const PERIOD_TOLERANCE: f64 = 1e-9;

/// Running metrics over the samples already stepped (k = 0..K−1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Metrics {
    /// Σ e² · control_period for e = x_d − x, y_d − y, z_d − z [m²·s]
    pub ise: [f64; 3],
    /// Σ |U_k − U_(k−1)| over k = 1.. \[N\]
    pub tv: [f64; 4],
    /// U of the last stepped sample (k − 1); meaningless while no sample was stepped
    pub u_prev: [f64; 4],
    /// max |e| for e = x_d − x, y_d − y, z_d − z \[m\]
    pub max_abs_e: [f64; 3],
    /// min z \[m\]; meaningless while no sample was stepped
    pub min_z: f64,
    /// Number of samples at which the mixer saturated
    pub n_saturated: f64,
    /// Numbers of samples with U1 limited, a tilt limited, a tuning channel frozen
    /// (docs/equations.md §8.9)
    pub n_health: [f64; 3],
}

impl Metrics {
    /// Number of f64 values of [`Metrics::save`].
    const N_F64: usize = 19;

    /// The metrics with sample `s` (number `s.k`, true state, reference, output) added.
    #[inline]
    fn with(&self, s: &FlightSample, period: f64) -> Metrics {
        let (r, x, u) = (&s.reference, &s.state, &s.output.u);
        let mut m = *self;
        for (i, d) in [r.x[0] - x[0], r.y[0] - x[1], r.z[0] - x[2]].into_iter().enumerate() {
            m.ise[i] += d * d * period;
            m.max_abs_e[i] = m.max_abs_e[i].max(d.abs());
        }
        if s.k > 0 {
            for ((tv, u), prev) in m.tv.iter_mut().zip(u).zip(&self.u_prev) {
                *tv += (u - prev).abs();
            }
            m.min_z = m.min_z.min(x[2]);
        } else {
            m.min_z = x[2];
        }
        m.u_prev = *u;
        m.n_saturated += f64::from(u8::from(s.rotors_saturated));
        for (n, flag) in m.n_health.iter_mut().zip(s.output.health()) {
            *n += flag;
        }
        m
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.ise);
        out.extend_from_slice(&self.tv);
        out.extend_from_slice(&self.u_prev);
        out.extend_from_slice(&self.max_abs_e);
        out.push(self.min_z);
        out.push(self.n_saturated);
        out.extend_from_slice(&self.n_health);
    }

    fn load(m: &[f64]) -> Result<Metrics, String> {
        if m[..7].iter().chain(&m[11..14]).any(|v| *v < 0.0) {
            return Err("negative ISE, total variation or largest error".into());
        }
        for n in [m[15], m[16], m[17], m[18]] {
            if !(n >= 0.0 && n.fract() == 0.0) {
                return Err(format!("sample count {n} (saturated, limited or frozen) is not a whole number >= 0"));
            }
        }
        let n = m[15];
        Ok(Metrics {
            ise: [m[0], m[1], m[2]],
            tv: [m[3], m[4], m[5], m[6]],
            u_prev: [m[7], m[8], m[9], m[10]],
            max_abs_e: [m[11], m[12], m[13]],
            min_z: m[14],
            n_saturated: n,
            n_health: [m[16], m[17], m[18]],
        })
    }
}

/// The configured loop and its progress.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The loop at sample K (samples 0..K−1 have been stepped). Before the first step its start
    /// is provisional: the first step (and the outputs read before it) restart it from the state
    /// outputs at the first communication point ([`Flight::restarted`]).
    flight: Flight,
    /// Metrics over samples 0..K−1.
    metrics: Metrics,
    /// Sample K, computed at the end of the last step (derived state, not saved).
    cached: Option<FlightSample>,
}

/// The option parameters' values (docs/equations.md §8; names as in SmcBpController).
pub fn option_params(v: &Vars) -> OptionParams {
    option_params_of!(v)
}

/// The controller configuration described by the parameter values (names as in
/// SmcBpController; the nominal model with the `ctrl_` prefix, or a preset's, see
/// [`nominal`]) under `profile` (docs/equations.md §8.10), at T = `control_period`.
pub fn controller_config(v: &Vars) -> ControllerConfig {
    let (smc, tuning, thrust_floor) = control_options::gains(v.gains());
    let given = ControllerConfig {
        method: control_options::method(v.method),
        nominal: nominal(v),
        smc,
        tuning,
        thrust_floor,
        options: option_params(v).options(v.control_period),
    };
    control_options::resolve(v, given, Profile::from_i32(v.profile))
}

/// The controller's nominal model: `ctrl_m ctrl_l ctrl_Ix ctrl_Iy ctrl_Iz ctrl_g ctrl_d`, or
/// under a preset vehicle the preset's m, l, Ix, Iy, Iz, d (no model error) with `ctrl_g`.
pub fn nominal(v: &Vars) -> NominalParams {
    match shared::preset(v.vehicle) {
        Preset::PaperTable1 => NominalParams {
            m_kg: v.ctrl_m,
            l_m: v.ctrl_l,
            ix: v.ctrl_Ix,
            iy: v.ctrl_Iy,
            iz: v.ctrl_Iz,
            g: v.ctrl_g,
            d: v.ctrl_d,
        },
        p => NominalParams { g: v.ctrl_g, ..p.airframe().plant },
    }
}

/// The true vehicle: the explicit parameters (`vehicle` = paper) or the preset's airframe,
/// with `g` from its parameter either way.
pub fn airframe(v: &Vars) -> Airframe {
    shared::airframe(v.plant_options(), &choices_of!(v, [0.0; N_CHANNELS]))
}

/// The plant options described by the parameter values (docs/plant-options.md §13; no
/// sensor biases in this FMU).
pub fn plant_options(v: &Vars) -> PlantOptions {
    shared::plant_options(v.plant_options(), &choices_of!(v, [0.0; N_CHANNELS]))
}

/// The value references of the parameters the controller's tuning rules relate.
const TUNING: TuningVrs = TuningVrs {
    thrust_min: vr::thrust_min,
    thrust_max: vr::thrust_max,
    c_min: vr::c_min,
    c_max: vr::c_max,
    eps_min: vr::eps_min,
    eps_max: vr::eps_max,
    c_z0: vr::c_z0,
    c_psi0: vr::c_psi0,
    eps_z0: vr::eps_z0,
    eps_psi0: vr::eps_psi0,
};

/// The explicit rotor model's parameters, for the rules that relate them.
const ROTOR_VRS: [u32; 16] = [
    vr::rotor1_x,
    vr::rotor1_y,
    vr::rotor1_dir,
    vr::rotor2_x,
    vr::rotor2_y,
    vr::rotor2_dir,
    vr::rotor3_x,
    vr::rotor3_y,
    vr::rotor3_dir,
    vr::rotor4_x,
    vr::rotor4_y,
    vr::rotor4_dir,
    vr::k_thrust,
    vr::k_torque,
    vr::w_min,
    vr::w_max,
];

/// The plant options' rules that relate several parameters (each one's own range is its
/// declared `min`/`max`): rotor spins ±1 and w_min < w_max for the explicit airframe, a rotor geometry the mixer can invert and that can hover. The domain's
/// own check ([`PlantOptions::validate`], through [`Flight::new`]) comes after, as a backstop.
fn check_options(v: &Vars, opts: &PlantOptions) -> Result<(), ParamError> {
    let explicit = shared::preset(v.vehicle) == Preset::PaperTable1;
    if explicit {
        shared::check_rotor_dirs([
            (v.rotor1_dir, vr::rotor1_dir),
            (v.rotor2_dir, vr::rotor2_dir),
            (v.rotor3_dir, vr::rotor3_dir),
            (v.rotor4_dir, vr::rotor4_dir),
        ])?;
        if v.w_min >= v.w_max {
            return Err(ParamError::new(&[vr::w_min, vr::w_max], "w_min must be below w_max"));
        }
    }
    if opts.actuation == Actuation::Rotors {
        let rotor_vrs: &[u32] = if explicit { &ROTOR_VRS } else { &[vr::vehicle] };
        Mixer::new(rotor_mixer(opts)).map_err(|e| ParamError::new(rotor_vrs, e.to_string()))?;
        let weight = opts.airframe.plant.m_kg * opts.airframe.plant.g;
        if opts.airframe.rotors.hover_speeds(weight).is_none() {
            return Err(ParamError::new(
                rotor_vrs,
                "the rotors cannot hold the weight without torque (a rotor would need a negative thrust)",
            ));
        }
    }
    Ok(())
}

/// Refuse a loop whose start state is not finite: the first draw of the sensor noise or of
/// the turbulence overflows (intensities near the largest double). The state must be finite
/// to be saved, and restored when a step fails.
fn check_start(flight: &Flight) -> Result<(), ParamError> {
    let mut saved = Vec::with_capacity(Flight::N_SAVE_F64);
    flight.save(&mut saved);
    if saved.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    // The only other draw at the start is the turbulence's.
    let (vrs, what) = if flight.vehicle().measured().iter().all(|m| m.is_finite()) {
        (&[vr::turb_sigma_u, vr::turb_sigma_v, vr::turb_sigma_w][..], "turbulence")
    } else {
        (&[vr::noise_pos, vr::noise_angle, vr::noise_vel, vr::noise_rate][..], "sensor noise")
    };
    Err(ParamError::new(vrs, format!("too large: the first draw of the {what} is not finite")))
}

/// The waypoint slots of the variable table, in order.
pub fn waypoints(v: &Vars) -> [Waypoint; MAX_WAYPOINTS] {
    [
        Waypoint::new(v.wp0_t, v.wp0_x, v.wp0_y, v.wp0_z, v.wp0_psi),
        Waypoint::new(v.wp1_t, v.wp1_x, v.wp1_y, v.wp1_z, v.wp1_psi),
        Waypoint::new(v.wp2_t, v.wp2_x, v.wp2_y, v.wp2_z, v.wp2_psi),
        Waypoint::new(v.wp3_t, v.wp3_x, v.wp3_y, v.wp3_z, v.wp3_psi),
        Waypoint::new(v.wp4_t, v.wp4_x, v.wp4_y, v.wp4_z, v.wp4_psi),
        Waypoint::new(v.wp5_t, v.wp5_x, v.wp5_y, v.wp5_z, v.wp5_psi),
        Waypoint::new(v.wp6_t, v.wp6_x, v.wp6_y, v.wp6_z, v.wp6_psi),
        Waypoint::new(v.wp7_t, v.wp7_x, v.wp7_y, v.wp7_z, v.wp7_psi),
        Waypoint::new(v.wp8_t, v.wp8_x, v.wp8_y, v.wp8_z, v.wp8_psi),
        Waypoint::new(v.wp9_t, v.wp9_x, v.wp9_y, v.wp9_z, v.wp9_psi),
    ]
}

/// The waypoint times, for the rule that they increase.
const WAYPOINT_T: [u32; MAX_WAYPOINTS] =
    [vr::wp0_t, vr::wp1_t, vr::wp2_t, vr::wp3_t, vr::wp4_t, vr::wp5_t, vr::wp6_t, vr::wp7_t, vr::wp8_t, vr::wp9_t];

/// The plant state X (the outputs x .. psi_dot).
fn state(v: &Vars) -> State {
    State::from(v.state().to_array())
}

fn set_state(v: &mut Vars, s: &State) {
    v.state_mut().as_array_mut().copy_from_slice(s.as_slice());
}

/// The controller outputs of one sample (named as SmcBpController's).
fn set_controller_outputs(v: &mut Vars, o: &ControlOutput) {
    [v.U1, v.U2, v.U3, v.U4] = o.u;
    [v.s_z, v.s_phi, v.s_theta, v.s_psi] = [o.s_z, o.s_phi, o.s_theta, o.s_psi];
    [v.c_z, v.eps_z, v.c_psi, v.eps_psi] = [o.gains.c_z, o.gains.eps_z, o.gains.c_psi, o.gains.eps_psi];
    [v.alpha_z, v.alpha_psi] = [o.alpha_z, o.alpha_psi];
    [v.phi_d, v.theta_d] = [o.phi_d, o.theta_d];
}

/// The current sample of `flight`, refused when its reference is not finite.
#[inline]
fn sample(flight: &Flight) -> Result<FlightSample, String> {
    let mut s = FlightSample::default();
    sample_into(flight, &mut s)?;
    Ok(s)
}

/// [`sample`] written into `s`.
#[inline]
fn sample_into(flight: &Flight, s: &mut FlightSample) -> Result<(), String> {
    flight.sample_into(s).map_err(|e| e.to_string())?;
    if !s.reference.is_finite() {
        return Err(format!("the reference at t = {} s is not finite", s.t_s));
    }
    Ok(())
}

/// Most RK4 sub-steps (control periods × sub-steps per period) one doStep may take.
pub const MAX_RK4_STEPS_PER_DO_STEP: f64 = 1e7;

/// How many control periods make up `h`, or why `h` is refused.
pub fn periods_in(h_s: f64, period_s: f64) -> Result<u64, String> {
    let n = h_s / period_s;
    let r = n.round();
    if (1.0..1e15).contains(&r) && (n - r).abs() <= PERIOD_TOLERANCE * r {
        Ok(r as u64)
    } else {
        Err(format!(
            "the communication step {h_s} s is not a whole multiple of control_period = {period_s} s \
             (h/control_period = {n}; allowed: an integer >= 1 within {PERIOD_TOLERANCE:e} relative)"
        ))
    }
}

impl Model for ClosedLoop {
    type Vars = Vars;

    /// The controller's tuning rules, increasing waypoint times and the plant options' rules
    /// (rotor spins, w_min < w_max, a mixer geometry that inverts and
    /// hovers, a finite start state); every other limit is a declared range.
    fn configure(v: &Vars) -> Result<Self, ParamError> {
        let controller = controller_config(v);
        control_options::check_rules(&controller, &TUNING, Profile::from_i32(v.profile))?;
        let trajectory = super::trajectory_of(&waypoints(v), v.n_waypoints, vr::n_waypoints, &WAYPOINT_T)?;
        let plant = plant_options(v);
        check_options(v, &plant)?;
        let config = FlightConfig { controller, plant, trajectory, period_s: v.control_period, x0: state(v) };
        // Not reached once the rules above hold (the domain checks the same and the ranges).
        let flight = Flight::new(config, 0.0)
            .map_err(|e| ParamError::new(&[vr::vehicle, vr::dynamics, vr::actuation], e.to_string()))?;
        check_start(&flight)?;
        Ok(ClosedLoop { flight, metrics: Metrics::default(), cached: None })
    }

    /// A tunable controller parameter set between steps (the nominal ctrl_m, ctrl_Ix, ctrl_Iy,
    /// ctrl_Iz, the Table 2 gains, the tuning constants and bounds; every other parameter is
    /// fixed): the same rules as `configure`, then the loop carries on from sample K with
    /// the new controller configuration. The tuner keeps its adapted state, projected onto new
    /// bounds that exclude it ([`Flight::retuned`]); K, t_0, the plant and the metrics are kept;
    /// sample K is computed afresh with the new configuration.
    fn reconfigure(&self, v: &Vars) -> Result<Self, ParamError> {
        let fresh = Self::configure(v)?;
        let flight = self.flight.retuned(fresh.flight.config().controller);
        Ok(ClosedLoop { flight, metrics: self.metrics, cached: None })
    }

    /// The sample at the current communication point (sample K). The state outputs x .. psi_dot
    /// are written by the steps (before the first, they are the start values).
    fn compute_outputs(&self, v: &mut Vars, time_s: f64) -> Result<(), String> {
        let restarted;
        let flight = if self.flight.k() == 0 {
            restarted = self.flight.restarted(&state(v), time_s).map_err(|e| e.to_string())?;
            &restarted
        } else {
            &self.flight
        };
        let s = match self.cached {
            Some(s) => s,
            None => sample(flight)?,
        };
        let r = &s.reference;
        [v.x_d, v.y_d, v.z_d, v.psi_d] = [r.x[0], r.y[0], r.z[0], r.psi[0]];
        set_controller_outputs(v, &s.output);
        let vehicle = flight.vehicle();
        [v.p, v.q, v.r] = vehicle.body_rates();
        [v.q0, v.q1, v.q2, v.q3] = vehicle.quaternion();
        [v.rotor1_speed, v.rotor2_speed, v.rotor3_speed, v.rotor4_speed] = s.rotor_speeds;
        [v.w1, v.w2, v.w3, v.w4] = s.w_cmd;
        v.rotors_saturated = f64::from(u8::from(s.rotors_saturated));
        let m = self.metrics.with(&s, flight.config().period_s);
        [v.ise_x, v.ise_y, v.ise_z] = m.ise;
        [v.tv_U1, v.tv_U2, v.tv_U3, v.tv_U4] = m.tv;
        [v.max_abs_ex, v.max_abs_ey, v.max_abs_ez] = m.max_abs_e;
        v.min_z = m.min_z;
        // Whole numbers, exact as f64 below 2^53 (`load` refuses K >= 9e15).
        let n = s.k.saturating_add(1) as f64;
        v.n_samples = n;
        v.sat_fraction = m.n_saturated / n;
        [v.thrust_limited, v.tilt_limited, v.tuning_frozen] = s.output.health();
        [v.thrust_limited_fraction, v.tilt_limited_fraction, v.tuning_frozen_fraction] = m.n_health.map(|c| c / n);
        Ok(())
    }

    /// `h / control_period` samples of the loop, the host's wind held. On error the runtime
    /// restores the state before the step.
    fn do_step(&mut self, v: &mut Vars, t_s: f64, h_s: f64) -> Result<(), String> {
        let FlightConfig { period_s, plant, .. } = self.flight.config();
        let (period_s, max_step_s) = (*period_s, plant.max_step_s);
        let n = periods_in(h_s, period_s)?;
        // Bound the work of one doStep (as the plant FMU bounds its sub-steps): a host asking
        // for more is refused at once instead of waiting (practically) forever.
        let rk4_per_period = (period_s / max_step_s).ceil().max(1.0);
        if n as f64 * rk4_per_period > MAX_RK4_STEPS_PER_DO_STEP {
            return Err(format!(
                "a step of h = {h_s} s needs {n} control periods x {rk4_per_period} RK4 sub-steps, more than \
                 {MAX_RK4_STEPS_PER_DO_STEP:e}; use a smaller communication step, or a larger control_period/max_step"
            ));
        }
        if self.flight.k() == 0 {
            self.flight = self.flight.restarted(&state(v), t_s).map_err(|e| e.to_string())?;
        }
        let wind = [v.wind_x, v.wind_y, v.wind_z];
        let mut metrics = self.metrics;
        // One sample, written in place at every period (it is large: moving it costs).
        let mut s = FlightSample::default();
        match self.cached.take() {
            Some(c) => s = c,
            None => sample_into(&self.flight, &mut s)?,
        }
        for i in 0..n {
            if i > 0 {
                sample_into(&self.flight, &mut s)?;
            }
            metrics = metrics.with(&s, period_s);
            self.flight.advance(&s, wind).map_err(|e| e.to_string())?;
        }
        // Prepare sample K (the next step's first); a failure there shows when the outputs are
        // read (as the controller FMU of the three-FMU loop would report it).
        set_state(v, &self.flight.vehicle().state12());
        self.metrics = metrics;
        self.cached = sample_into(&self.flight, &mut s).ok().map(|()| s);
        Ok(())
    }

    /// The metrics (ISE ×3, TV ×4, U_(K−1) ×4, max |e| ×3, min z, saturated count), then the
    /// loop ([`Flight::save`]: K, t_0, the tuner, the plant with its generators).
    const N_INTERNAL: usize = Metrics::N_F64 + Flight::N_SAVE_F64;

    fn save(&self, out: &mut Vec<f64>) {
        self.metrics.save(out);
        self.flight.save(out);
    }

    fn load(&mut self, values: &[f64]) -> Result<(), String> {
        let expected = Metrics::N_F64 + self.flight.save_len();
        if values.len() != expected {
            return Err(format!("{} internal values, expected {expected}", values.len()));
        }
        let (m, f) = values.split_at(Metrics::N_F64);
        let metrics = Metrics::load(m)?;
        let mut flight = self.flight.clone();
        flight.load(f)?;
        if metrics.n_saturated.max(metrics.n_health.iter().fold(0.0, |a: f64, b| a.max(*b))) > flight.k() as f64 {
            return Err(format!(
                "a sample count (saturated {}, limited or frozen {:?}) exceeds the {} samples stepped",
                metrics.n_saturated,
                metrics.n_health,
                flight.k()
            ));
        }
        *self = ClosedLoop { flight, metrics, cached: None };
        Ok(())
    }
}

/// Equations for the FMU's documentation page.
pub const DOC_HTML: &str = r#"
<p>The three FMUs ReferenceTrajectory &rarr; SmcBpController &rarr; QuadrotorPlant in one instance,
with the same code and in the same order as the three-FMU co-simulation (docs/equations.md &sect;6
of the quadrotor-fmu sources). At every internal sample t_k = t_0 + k&middot;control_period
(t_0: the first communication point):</p>
<pre>
1. reference r_k = trajectory(t_k)                 (waypoints wp0..wp9, n_waypoints)
2. U_k = controller output(r_k, measured X_k) with gains G_k (method, nominal ctrl_*, Table 2, tuning,
   the options beyond the paper and profile of SmcBpController, T = control_period)
3. actuation = rotors: w_k = mixer(U1, ctrl_l U2, ctrl_l U3, ctrl_d U4) within [w_min, w_max]
4. metrics: ise_a += (a_d,k &minus; a_k)&sup2; &middot; control_period, max_abs_ea = max |a_d,k &minus; a_k|  (a = x, y, z);
   min_z = min z_k;  tv_Ui += |Ui_k &minus; Ui_(k&minus;1)|  (k &ge; 1);  sat_fraction = saturated samples / (K + 1)
5. tuning step on sample k: G_k &rarr; G_(k+1)
6. plant: X_k &rarr; X_(k+1) over control_period with U_k (or w_k) and the host's wind held, in
   ceil(control_period/max_step) RK4 sub-steps; the sensors take one sample
</pre>
<p>With the default plant options (dynamics = paper, actuation = direct, vehicle = paper, no drag,
wind, noise, delay or floor) the plant is the paper's (true m, l, Ix, Iy, Iz, g, d), the
controller reads the true state, and the trace is bit-identical to the three-FMU co-simulation.
The options are those of QuadrotorPlant (docs/plant-options.md); the measured state the
controller reads is truth + noise (noise_*), delayed by sensor_delay control periods; the outputs
x .. psi_dot are the true state. A preset vehicle (2 px4_sih_1kg, 3 crazyflie2) replaces the
explicit airframe parameters (m l Ix Iy Iz d, rotors, drag) AND the controller's nominal ctrl_m
ctrl_l ctrl_Ix ctrl_Iy ctrl_Iz ctrl_d by the preset's values; g, ctrl_g and max_step stay the
parameters' (docs/plant-options.md &sect;12).</p>
<p>A communication step h must be a whole number N of control periods (|h/control_period &minus; N| &le;
10<sup>&minus;9</sup> N), else fmi2DoStep returns fmi2Error with a message; fmi2DoStep(t, h) runs N
samples. The outputs at a communication point t_K are the sample K there: the state X_K, the
reference, U_K with its diagnostics and gains G_K, the rotor commands and speeds, and the metrics
over the samples k = 0..K (n_samples = K + 1), exactly what a host of the three FMUs records at
t_K with communication step control_period. A failed sample (non-finite reference, controller
refusal, plant runaway) fails the step with fmi2Error and a message; the state before the step
is kept.</p>
"#;

#[cfg(test)]
mod tests {
    use super::*;
    use quadrotor::dynamics::PlantParams;

    #[test]
    // The Reals sit behind `Vars`' Deref, so they cannot be set in a struct literal.
    #[allow(clippy::field_reassign_with_default)]
    fn a_step_needing_too_much_work_is_refused_and_changes_nothing() {
        let mut v = Vars::default();
        v.max_step = 1e-9;
        let mut m = ClosedLoop::configure(&v).unwrap();
        let before = v.clone();
        let e = m.do_step(&mut v, 0.0, 1.0).unwrap_err();
        assert!(e.contains("RK4 sub-steps"), "{e}");
        assert_eq!(v, before);
    }

    #[test]
    fn periods_must_divide_the_step() {
        assert_eq!(periods_in(1e-3, 1e-3), Ok(1));
        assert_eq!(periods_in(0.01, 1e-3), Ok(10));
        assert_eq!(periods_in(60.0, 1e-3), Ok(60_000));
        assert!(periods_in(1.5e-3, 1e-3).is_err());
        assert!(periods_in(5e-4, 1e-3).is_err());
        assert!(periods_in(0.01 + 1e-12, 1e-3).is_ok());
        assert!(periods_in(0.01 + 1e-9, 1e-3).is_err());
    }

    /// The default parameters are the paper loop: the paper's plant options and controller.
    #[test]
    fn the_defaults_are_the_paper_options() {
        let v = Vars::default();
        assert_eq!(plant_options(&v), PlantOptions::paper());
        assert_eq!(controller_config(&v), ControllerConfig::paper(quadrotor::control::Method::ImprovedBp));
    }

    /// A preset sets the true airframe and the controller's nominal model; g stays the
    /// parameters'.
    #[test]
    #[allow(clippy::field_reassign_with_default)]
    fn a_preset_sets_the_airframe_and_the_nominal_model() {
        let mut v = Vars::default();
        v.vehicle = 3;
        v.m = 5.0;
        v.ctrl_m = 7.0;
        v.g = 9.81;
        let a = airframe(&v);
        let cf = Preset::Crazyflie2.airframe();
        assert_eq!(a.plant, PlantParams { g: 9.81, ..cf.plant });
        assert_eq!((a.rotors, a.drag), (cf.rotors, cf.drag));
        assert_eq!(nominal(&v), PlantParams { g: v.ctrl_g, ..cf.plant });
    }
}

//! QuadrotorClosedLoop FMU: trajectory → controller → plant in one instance, behind the
//! generated variable table of `modelDescription/QuadrotorClosedLoop.xml`.
//!
//! The loop runs at an internal sample period `control_period` in exactly the order of
//! [`quadrotor::sim::run`] (docs/equations.md §6), with the same code: at every internal sample
//! t_k = t_0 + k·control_period, reference = [`Trajectory::update`]`(t_k)`,
//! U_k = [`Controller::output`], the tuning step [`Controller::step`], then
//! [`dynamics::advance`] over one control period with U_k held. A communication step h must be a
//! whole number of control periods (within 1e-9 relative); `fmi2DoStep(t, h)` runs
//! h/control_period samples. The outputs read at a communication point are the sample there
//! (state X_K, reference, U_K, ...), as a host of the three separate FMUs reads them, so the trace
//! is bit-identical to that co-simulation at the same control period.
#![forbid(unsafe_code)]

use super::TuningVrs;
use crate::generated::quadrotor_closed_loop::{vr, Vars};
use fmi2_slave::model::{Model, ParamError};
use quadrotor::control::{ControlOutput, Controller, ControllerConfig, Method, NominalParams, SmcParams, TuningParams};
use quadrotor::dynamics::{self, PlantParams, State};
use quadrotor::trajectory::{Reference, Trajectory, Waypoint, MAX_WAYPOINTS};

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
}

impl Metrics {
    /// The metrics with sample `k` (state `x`, reference `r`, output `u`) added.
    #[inline]
    fn with(&self, k: u64, period: f64, r: &Reference, x: &State, u: &[f64; 4]) -> Metrics {
        let mut m = *self;
        for (i, d) in [r.x[0] - x[0], r.y[0] - x[1], r.z[0] - x[2]].into_iter().enumerate() {
            m.ise[i] += d * d * period;
        }
        if k > 0 {
            for ((tv, u), prev) in m.tv.iter_mut().zip(u).zip(&self.u_prev) {
                *tv += (u - prev).abs();
            }
        }
        m.u_prev = *u;
        m
    }
}

/// One sample of the loop: the reference at t_k and the controller output for (reference, X_k).
#[derive(Clone, Copy, Debug, PartialEq)]
struct SampleOut {
    reference: Reference,
    output: ControlOutput,
}

/// The configured loop and its progress.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    pub plant: PlantParams,
    pub max_step_s: f64,
    pub controller: Controller,
    pub trajectory: Trajectory,
    pub period_s: f64,
    /// Index K of the current sample (samples 0..K−1 have been stepped).
    pub k: u64,
    /// Time of sample 0 (the first communication point), set by the first step.
    pub t0_s: f64,
    /// Metrics over samples 0..K−1.
    pub metrics: Metrics,
    /// Sample K, computed at the end of the last step (derived state, not saved).
    cached: Option<SampleOut>,
}

/// The controller configuration described by the parameter values (names as in
/// SmcBpController; the nominal model with the `ctrl_` prefix).
pub fn controller_config(v: &Vars) -> ControllerConfig {
    ControllerConfig {
        // Within the enumeration's items (checked when set).
        method: Method::from_i32(v.method).unwrap_or_default(),
        nominal: NominalParams {
            m_kg: v.ctrl_m,
            l_m: v.ctrl_l,
            ix: v.ctrl_Ix,
            iy: v.ctrl_Iy,
            iz: v.ctrl_Iz,
            g: v.ctrl_g,
            d: v.ctrl_d,
        },
        smc: SmcParams {
            beta_z: v.beta_z,
            beta_psi: v.beta_psi,
            beta_phi: v.beta_phi,
            beta_theta: v.beta_theta,
            eps_phi: v.eps_phi,
            eps_theta: v.eps_theta,
            c_z0: v.c_z0,
            eps_z0: v.eps_z0,
            c_psi0: v.c_psi0,
            eps_psi0: v.eps_psi0,
            c3: v.c3,
            c4: v.c4,
            c7: v.c7,
            c8: v.c8,
            k_pos: v.k_pos,
            k_vel: v.k_vel,
        },
        tuning: TuningParams {
            alpha_z0: v.alpha_z0,
            alpha_psi0: v.alpha_psi0,
            k_inc: v.k_inc,
            k_dec: v.k_dec,
            alpha_max: v.alpha_max,
            eta: v.eta,
            c_min: v.c_min,
            c_max: v.c_max,
            eps_min: v.eps_min,
            eps_max: v.eps_max,
        },
        thrust_floor: v.thrust_floor,
        // The options beyond the paper are not wired into this FMU yet: the paper law.
        options: quadrotor::control::ControlOptions::default(),
    }
}

/// The value references of the parameters the controller's tuning rules relate.
const TUNING: TuningVrs = TuningVrs {
    c_min: vr::c_min,
    c_max: vr::c_max,
    eps_min: vr::eps_min,
    eps_max: vr::eps_max,
    c_z0: vr::c_z0,
    c_psi0: vr::c_psi0,
    eps_z0: vr::eps_z0,
    eps_psi0: vr::eps_psi0,
};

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
    State::from_column_slice(&[
        v.x,
        v.y,
        v.z,
        v.phi,
        v.theta,
        v.psi,
        v.x_dot,
        v.y_dot,
        v.z_dot,
        v.phi_dot,
        v.theta_dot,
        v.psi_dot,
    ])
}

fn set_state(v: &mut Vars, s: &State) {
    [v.x, v.y, v.z, v.phi, v.theta, v.psi, v.x_dot, v.y_dot, v.z_dot, v.phi_dot, v.theta_dot, v.psi_dot] =
        [s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11]];
}

/// The controller outputs of one sample (named as SmcBpController's).
fn set_controller_outputs(v: &mut Vars, o: &ControlOutput) {
    [v.U1, v.U2, v.U3, v.U4] = o.u;
    [v.s_z, v.s_phi, v.s_theta, v.s_psi] = [o.s_z, o.s_phi, o.s_theta, o.s_psi];
    [v.c_z, v.eps_z, v.c_psi, v.eps_psi] = [o.gains.c_z, o.gains.eps_z, o.gains.c_psi, o.gains.eps_psi];
    [v.alpha_z, v.alpha_psi] = [o.alpha_z, o.alpha_psi];
    [v.phi_d, v.theta_d] = [o.phi_d, o.theta_d];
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

impl ClosedLoop {
    /// Time of sample `k`. Sample 0 is the first communication point; later samples are
    /// t_0 + k·control_period (a product, as the three-FMU loop's clocks compute it).
    #[inline]
    fn time_of(&self, k: u64, t0_s: f64) -> f64 {
        t0_s + k as f64 * self.period_s
    }

    /// Reference and controller output at time `t` for state `x`.
    #[inline]
    fn sample(&self, controller: &Controller, t: f64, x: &State) -> Result<SampleOut, String> {
        let reference = self.trajectory.update(t);
        if !reference.is_finite() {
            return Err(format!("the reference at t = {t} s is not finite"));
        }
        let output = controller.output(&reference, x).map_err(|e| format!("controller at t = {t} s: {e}"))?;
        Ok(SampleOut { reference, output })
    }
}

impl Model for ClosedLoop {
    type Vars = Vars;

    /// The controller's tuning rules and increasing waypoint times; every other limit is a
    /// declared range.
    fn configure(v: &Vars) -> Result<Self, ParamError> {
        let config = controller_config(v);
        super::check_tuning(&config, &TUNING)?;
        let trajectory = super::trajectory_of(&waypoints(v), v.n_waypoints, vr::n_waypoints, &WAYPOINT_T)?;
        Ok(ClosedLoop {
            plant: PlantParams { m_kg: v.m, l_m: v.l, ix: v.Ix, iy: v.Iy, iz: v.Iz, g: v.g, d: v.d },
            max_step_s: v.max_step,
            controller: Controller::new(config),
            trajectory,
            period_s: v.control_period,
            k: 0,
            t0_s: 0.0,
            metrics: Metrics::default(),
            cached: None,
        })
    }

    /// A tunable controller parameter set between steps (the nominal ctrl_m, ctrl_Ix, ctrl_Iy,
    /// ctrl_Iz, the Table 2 gains, the tuning constants and bounds; every other parameter is
    /// fixed): the same rules as `configure`, then the loop carries on from sample K with
    /// the new controller configuration. The tuner keeps its adapted state, projected onto new
    /// bounds that exclude it ([`Controller::retuned`]); K, t_0 and the metrics are kept; sample
    /// K is computed afresh with the new configuration.
    fn reconfigure(&self, v: &Vars) -> Result<Self, ParamError> {
        let fresh = Self::configure(v)?;
        Ok(ClosedLoop { controller: self.controller.retuned(*fresh.controller.config()), cached: None, ..self.clone() })
    }

    /// The sample at the current communication point (sample K).
    fn compute_outputs(&self, v: &mut Vars, time_s: f64) -> Result<(), String> {
        let x = state(v);
        let s = match self.cached {
            Some(s) => s,
            None => {
                let t = if self.k == 0 { time_s } else { self.time_of(self.k, self.t0_s) };
                self.sample(&self.controller, t, &x)?
            }
        };
        let (r, o) = (&s.reference, &s.output);
        v.x_d = r.x[0];
        v.y_d = r.y[0];
        v.z_d = r.z[0];
        v.psi_d = r.psi[0];
        set_controller_outputs(v, o);
        let m = self.metrics.with(self.k, self.period_s, r, &x, &o.u);
        [v.ise_x, v.ise_y, v.ise_z] = m.ise;
        [v.tv_U1, v.tv_U2, v.tv_U3, v.tv_U4] = m.tv;
        // A whole number, exact as an f64 below 2^53 (`load` refuses K >= 9e15).
        v.n_samples = self.k.saturating_add(1) as f64;
        Ok(())
    }

    /// `h / control_period` samples of the docs/equations.md §6 loop. Works on copies: on error
    /// nothing changes (the state before the step stays readable).
    fn do_step(&mut self, v: &mut Vars, t_s: f64, h_s: f64) -> Result<(), String> {
        let n = periods_in(h_s, self.period_s)?;
        // Bound the work of one doStep (as the plant FMU bounds its sub-steps): a host asking
        // for more is refused at once instead of waiting (practically) forever.
        let rk4_per_period = (self.period_s / self.max_step_s).ceil().max(1.0);
        if n as f64 * rk4_per_period > MAX_RK4_STEPS_PER_DO_STEP {
            return Err(format!(
                "a step of h = {h_s} s needs {n} control periods x {rk4_per_period} RK4 sub-steps, more than \
                 {MAX_RK4_STEPS_PER_DO_STEP:e}; use a smaller communication step, or a larger control_period/max_step"
            ));
        }
        let t0 = if self.k == 0 { t_s } else { self.t0_s };
        let mut x = state(v);
        let mut ctl = self.controller;
        let mut metrics = self.metrics;
        let mut next = self.cached.take();
        let mut k = self.k;
        for _ in 0..n {
            let t = self.time_of(k, t0);
            let s = match next.take() {
                Some(s) => s,
                None => self.sample(&ctl, t, &x)?,
            };
            metrics = metrics.with(k, self.period_s, &s.reference, &x, &s.output.u);
            ctl.tune(&s.output).map_err(|e| format!("controller tuning step at t = {t} s: {e}"))?;
            dynamics::advance(&self.plant, &mut x, &s.output.u, t, self.period_s, self.max_step_s)
                .map_err(|e| format!("plant: {e}"))?;
            k += 1;
        }
        // Commit, then prepare sample K (the next step's first); a failure there shows when the
        // outputs are read (as the controller FMU of the three-FMU loop would report it).
        set_state(v, &x);
        self.controller = ctl;
        self.metrics = metrics;
        self.k = k;
        self.t0_s = t0;
        self.cached = self.sample(&ctl, self.time_of(k, t0), &x).ok();
        Ok(())
    }

    /// Controller state, then K, t_0, the metrics (ISE ×3, TV ×4, U_(K−1) ×4).
    const N_INTERNAL: usize = Controller::N_STATE_F64 + 13;

    fn save(&self, out: &mut Vec<f64>) {
        let mut buf = [0.0; Controller::N_STATE_F64];
        // The buffer has exactly N_STATE_F64 slots, so this cannot fail.
        let _ = self.controller.to_f64s(&mut buf);
        out.extend_from_slice(&buf);
        out.push(self.k as f64);
        out.push(self.t0_s);
        out.extend_from_slice(&self.metrics.ise);
        out.extend_from_slice(&self.metrics.tv);
        out.extend_from_slice(&self.metrics.u_prev);
    }

    fn load(&mut self, values: &[f64]) -> Result<(), String> {
        if values.len() != Self::N_INTERNAL {
            return Err(format!("{} internal values, expected {}", values.len(), Self::N_INTERNAL));
        }
        let (c, rest) = values.split_at(Controller::N_STATE_F64);
        let k = rest[0];
        if !(k >= 0.0 && k.fract() == 0.0 && k < 9.0e15) {
            return Err(format!("sample index {k} is not a whole number >= 0"));
        }
        let m = &rest[2..];
        if m[..7].iter().any(|v| *v < 0.0) {
            return Err("negative ISE or total variation".into());
        }
        self.controller.set_from_f64s(c).map_err(|e| e.to_string())?;
        self.k = k as u64;
        self.t0_s = rest[1];
        self.metrics =
            Metrics { ise: [m[0], m[1], m[2]], tv: [m[3], m[4], m[5], m[6]], u_prev: [m[7], m[8], m[9], m[10]] };
        self.cached = None;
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
2. U_k = controller output(r_k, X_k) with gains G_k (method, nominal ctrl_*, Table 2, tuning)
3. metrics: ise_a += (a_d,k &minus; a_k)&sup2; &middot; control_period  (a = x, y, z);  tv_Ui += |Ui_k &minus; Ui_(k&minus;1)|  (k &ge; 1)
4. tuning step on sample k: G_k &rarr; G_(k+1)
5. plant: X_k &rarr; X_(k+1), RK4 over control_period with U_k held (true m, l, Ix, Iy, Iz, g, d;
   ceil(control_period/max_step) sub-steps)
</pre>
<p>A communication step h must be a whole number N of control periods (|h/control_period &minus; N| &le;
10<sup>&minus;9</sup> N), else fmi2DoStep returns fmi2Error with a message; fmi2DoStep(t, h) runs N
samples. The outputs at a communication point t_K are the sample K there: the state X_K, the
reference, U_K with its diagnostics and gains G_K, and the metrics over the samples k = 0..K
(n_samples = K + 1), exactly what a host of the three FMUs records at t_K with communication step
control_period. The trace is bit-identical to that co-simulation. A failed sample (non-finite
reference, controller refusal, plant runaway) fails the step with fmi2Error and a message; the
state before the step is kept.</p>
"#;

#[cfg(test)]
mod tests {
    use super::*;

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
}

//! Sliding-mode controller with online BP tuning (docs/equations.md §3–§6).
//!
//! - [`config`]: [`Method`], [`ControllerConfig`] (Tables 1–2, docs/equations.md §5
//!   defaults).
//! - [`desired`]: desired roll/pitch of Eq 6–7 with exact derivatives (second-order duals).
//! - [`law`]: the control law of docs/equations.md §4 ([`control_law`]).
//! - [`boundary`]: the inputs into the paper's frame, U into torques and rotors (docs/own-plant.md).
//! - [`frames`]: NED/FRD and body-rate conventions at the controller's boundary.
//! - [`mixer`]: total thrust and torques to rotor thrusts and speeds, with priority saturation.
//! - [`tuning`]: the online tuning of docs/equations.md §5 ([`TunerState`]).
//! - [`Controller`]: config + tuner as a sampled-data controller (docs/equations.md §6):
//!   [`Controller::output`] is the direct-feedthrough output U_k for the current inputs,
//!   [`Controller::step`] runs the tuning on that sample (G_k → G_{k+1}).
//!
//! No per-sample path allocates.
#![forbid(unsafe_code)]

pub mod boundary;
pub mod config;
pub mod desired;
pub mod frames;
pub mod law;
pub mod mixer;
pub mod options;
pub mod se3;
pub mod tuning;

pub use config::{
    ControlOptions, ControllerConfig, IntegralGains, Limits, Method, NominalParams, RateTuning, SmcParams, TuningParams,
};
pub use desired::{desired_angles, DesiredAngles, Jet2};
pub use law::{control_law, control_law_with, ControlOutput, TuningInput};
pub use options::{OptionSample, OptionState};
pub use tuning::{gradients, Gains, TunerState, TuningSample, N_STATE_F64};

use crate::dynamics::State;
use crate::trajectory::Reference;

/// Why the controller could not produce an output or a tuning step.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlError {
    /// A serialized state could not be restored.
    InvalidState(String),
    /// A measured or reference input is NaN or infinite.
    NonFiniteInput { name: &'static str, value: f64 },
    /// The measured tilt makes cos φ cos θ ≤ 1e-9 (U1 = m(…)/(cosθ cosφ) undefined).
    Tilt { phi: f64, theta: f64, cos_product: f64 },
    /// Method 4 (SE(3)): no desired attitude for this reference and state.
    Degenerate(&'static str),
    /// |cos ψ| ≤ 1e-9: c1, c2, c5, c6 divide by cos ψ.
    YawCos { psi: f64, cos_psi: f64 },
    /// |z̈_d + g| too small for the desired angles of Eq 6–7.
    DesiredAngleDenominator { z_ddot_d: f64, g: f64 },
    /// An output would be NaN or infinite.
    NonFiniteOutput { name: &'static str, value: f64 },
    /// A tuned gain (or the error energy the next step compares with) would become NaN or
    /// infinite.
    NonFiniteTuning { channel: &'static str, gain: &'static str, value: f64 },
}

impl std::fmt::Display for ControlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ControlError::InvalidState(m) => write!(f, "invalid controller state: {m}"),
            ControlError::NonFiniteInput { name, value } => {
                write!(f, "controller input {name} = {value} is not finite")
            }
            ControlError::Tilt { phi, theta, cos_product } => write!(
                f,
                "measured tilt phi = {phi} rad, theta = {theta} rad gives cos(phi)cos(theta) = \
                 {cos_product} <= 1e-9: thrust U1 = m(...)/(cos(theta)cos(phi)) is undefined"
            ),
            ControlError::Degenerate(what) => write!(f, "SE(3) controller: {what}"),
            ControlError::YawCos { psi, cos_psi } => write!(
                f,
                "measured yaw psi = {psi} rad gives |cos(psi)| = {} <= 1e-9: the x/y \
                 coefficients c1, c2, c5, c6 divide by cos(psi)",
                cos_psi.abs()
            ),
            ControlError::DesiredAngleDenominator { z_ddot_d, g } => {
                write!(f, "desired angles (Eq 6-7) undefined: z_d_ddot + g = {z_ddot_d} + {g} = {} is ~0", z_ddot_d + g)
            }
            ControlError::NonFiniteOutput { name, value } => {
                write!(f, "controller output {name} would be {value} (not finite)")
            }
            ControlError::NonFiniteTuning { channel, gain, value } => {
                write!(f, "tuning of the {channel} channel: {gain} would become {value} (not finite)")
            }
        }
    }
}

impl std::error::Error for ControlError {}

/// A sampled-data controller: configuration plus tuner state (docs/equations.md §6), plus the
/// state of the options beyond the paper (integrators, filtered rates; docs/equations.md §8),
/// which stays zero with them off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controller {
    config: ControllerConfig,
    tuner: TunerState,
    extra: OptionState,
}

impl Controller {
    /// Number of f64 values of [`Controller::to_f64s`]: the tuner's
    /// ([`tuning::STATE_F64_NAMES`]) then the options' ([`options::OPTION_STATE_F64_NAMES`]).
    pub const N_STATE_F64: usize = tuning::N_STATE_F64 + options::N_OPTION_STATE_F64;

    /// Start the tuner of `config` at its start gains. The configuration must be meaningful
    /// (positive masses, c_min <= c_z0 <= c_max, ...): the FMUs declare and check those limits.
    pub fn new(config: ControllerConfig) -> Self {
        Controller { config, tuner: TunerState::new(&config), extra: OptionState::ZERO }
    }

    /// The options' state (integrators, filtered rates).
    pub fn option_state(&self) -> &OptionState {
        &self.extra
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    pub fn tuner(&self) -> &TunerState {
        &self.tuner
    }

    /// The controller with `config` that continues from this one: the tuner state (gains,
    /// learning rates, momentum, previous error, sample count) is kept, not restarted, so that
    /// gains and nominal parameters can change between samples (a tunable parameter set
    /// during a run). The start gains and `method` of `config` are not used: the tuner is past
    /// its start, and a change of method mid-run is not meant (the FMUs keep it fixed).
    ///
    /// Where `config`'s bounds exclude the current state, it is projected onto them
    /// ([`TunerState::project`]): c_z, c_ψ onto [c_min, c_max], ε_z, ε_ψ onto [eps_min, eps_max],
    /// α_z, α_ψ onto [α0, alpha_max·α0]; the momentum steps stay as they were.
    pub fn retuned(&self, config: ControllerConfig) -> Controller {
        let mut tuner = self.tuner;
        tuner.project(&config);
        Controller { config, tuner, extra: self.extra }
    }

    /// Back to the start gains (as after [`Controller::new`]), integrators and filter cleared.
    pub fn reset(&mut self) {
        self.tuner = TunerState::new(&self.config);
        self.extra = OptionState::ZERO;
    }

    /// The gains G_k that produce the current output.
    pub fn gains(&self) -> Gains {
        self.tuner.gains()
    }

    /// Current learning rates (α_z, α_ψ).
    pub fn alphas(&self) -> (f64, f64) {
        (self.tuner.alpha_z, self.tuner.alpha_psi)
    }

    /// Outputs U_k and diagnostics for the current inputs (direct feedthrough,
    /// docs/equations.md §6 item 2).
    /// Pure: does not change the controller.
    pub fn output(&self, reference: &Reference, state: &State) -> Result<ControlOutput, ControlError> {
        control_law_with(&self.config, &self.tuner, &self.extra, reference, state)
    }

    /// Run the tuning of docs/equations.md §5 on the sample (reference, state) at t_k
    /// (docs/equations.md §6 item 4): G_k → G_{k+1}. On error the controller is unchanged.
    pub fn step(&mut self, reference: &Reference, state: &State) -> Result<(), ControlError> {
        let out = self.output(reference, state)?;
        self.tune(&out)
    }

    /// [`Controller::step`] on an output already computed: `out` must be what
    /// [`Controller::output`] returned for this sample with the current gains (a sampled-data
    /// loop has it at hand, and the control law is the costliest part of a step). Identical
    /// to `step(reference, state)` for that sample. An output computed with other gains or
    /// learning rates (a stale one) is refused. On error the controller is unchanged.
    pub fn tune(&mut self, out: &ControlOutput) -> Result<(), ControlError> {
        self.tune_on(&out.tuning_input())
    }

    /// [`Controller::tune`] on the part of an output it uses ([`ControlOutput::tuning_input`]).
    pub fn tune_on(&mut self, t: &TuningInput) -> Result<(), ControlError> {
        if t.gains != self.tuner.gains() || (t.alpha_z, t.alpha_psi) != (self.tuner.alpha_z, self.tuner.alpha_psi) {
            return Err(ControlError::InvalidState(format!(
                "tuning on an output computed with other gains ({:?}, alpha {} / {}) than the current ({:?}, alpha {} / {})",
                t.gains, t.alpha_z, t.alpha_psi, self.tuner.gains(), self.tuner.alpha_z, self.tuner.alpha_psi
            )));
        }
        self.tuner.step(&self.config, &t.sample)?;
        // docs/equations.md §8.4, §8.1: the integrators and the rate filter (unchanged with
        // those options off).
        self.extra = self.extra.advanced(&self.config.options, &t.options);
        Ok(())
    }

    /// The adapting part (tuner and option state), to put back with [`Controller::restore`]:
    /// a loop that must undo a tuning step keeps this instead of a copy of the controller.
    pub(crate) fn adaptive_state(&self) -> (TunerState, OptionState) {
        (self.tuner, self.extra)
    }

    /// Put back what [`Controller::adaptive_state`] returned.
    pub(crate) fn restore(&mut self, (tuner, extra): (TunerState, OptionState)) {
        self.tuner = tuner;
        self.extra = extra;
    }

    /// Serialize the internal state (bit-exact) into `out[..N_STATE_F64]`.
    pub fn to_f64s(&self, out: &mut [f64]) -> Result<(), ControlError> {
        if out.len() < Self::N_STATE_F64 {
            return Err(ControlError::InvalidState(format!(
                "serialized controller state needs {} values, buffer has {}",
                Self::N_STATE_F64,
                out.len()
            )));
        }
        self.tuner.to_f64s(&mut out[..tuning::N_STATE_F64])?;
        out[tuning::N_STATE_F64..Self::N_STATE_F64].copy_from_slice(&self.extra.to_f64s());
        Ok(())
    }

    /// Restore a state written by [`Controller::to_f64s`]; the gains and learning rates must lie
    /// within this configuration's bounds. On error the controller is unchanged.
    pub fn set_from_f64s(&mut self, v: &[f64]) -> Result<(), ControlError> {
        if v.len() != Self::N_STATE_F64 {
            return Err(ControlError::InvalidState(format!(
                "serialized controller state must have {} values, got {}",
                Self::N_STATE_F64,
                v.len()
            )));
        }
        let (a, b) = v.split_at(tuning::N_STATE_F64);
        let t = TunerState::from_f64s(a)?;
        t.check_bounds(&self.config)?;
        let extra = OptionState::from_f64s(b)?;
        self.tuner = t;
        self.extra = extra;
        Ok(())
    }

    /// A controller with `config` and a restored state.
    pub fn from_f64s(config: ControllerConfig, v: &[f64]) -> Result<Self, ControlError> {
        let mut c = Controller::new(config);
        c.set_from_f64s(v)?;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{advance, idx, PlantParams};
    use crate::trajectory::{Trajectory, Waypoint};

    fn at_rest(x: f64, y: f64, z: f64, psi: f64) -> (Reference, State) {
        let r = Reference::hold(&Waypoint::new(0.0, x, y, z, psi));
        let mut s = State::zeros();
        s[idx::X] = x;
        s[idx::Y] = y;
        s[idx::Z] = z;
        s[idx::PSI] = psi;
        (r, s)
    }

    #[test]
    fn hover_at_reference_gives_weight_and_zero_moments() {
        for method in [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp] {
            let c = Controller::new(ControllerConfig::paper(method));
            let (r, s) = at_rest(0.3, 0.6, 0.6, 0.5);
            let o = c.output(&r, &s).unwrap();
            let p = PlantParams::TABLE1;
            assert!((o.u[0] - p.m_kg * p.g).abs() < 1e-12, "{:?}", o.u);
            assert_eq!(&o.u[1..], &[0.0, 0.0, 0.0]);
            assert_eq!((o.s_z, o.s_phi, o.s_theta, o.s_psi), (0.0, 0.0, 0.0, 0.0));
            assert_eq!((o.phi_d, o.theta_d), (0.0, 0.0));
        }
    }

    #[test]
    fn hover_with_measured_tilt_gives_weight_over_cos_product() {
        let c = Controller::new(ControllerConfig::default());
        let (r, mut s) = at_rest(0.0, 0.0, 1.0, 0.0);
        s[idx::PHI] = 0.2;
        s[idx::THETA] = -0.3;
        let o = c.output(&r, &s).unwrap();
        let p = PlantParams::TABLE1;
        let want = p.m_kg * p.g / (0.2f64.cos() * 0.3f64.cos());
        assert!((o.u[0] - want).abs() < 1e-12, "{} vs {want}", o.u[0]);
        assert!((o.b_z - p.m_kg / (0.2f64.cos() * 0.3f64.cos())).abs() < 1e-15);
    }

    #[test]
    fn output_is_pure_and_step_changes_only_gains() {
        let mut c = Controller::new(ControllerConfig::default());
        let (r, mut s) = at_rest(0.0, 0.0, 1.0, 0.0);
        s[idx::Z] = 0.5;
        let o1 = c.output(&r, &s).unwrap();
        let o2 = c.output(&r, &s).unwrap();
        assert_eq!(o1, o2);
        c.step(&r, &s).unwrap();
        assert!(c.gains().c_z > o1.gains.c_z && c.gains().eps_z > o1.gains.eps_z);
        let o3 = c.output(&r, &s).unwrap();
        assert_eq!(o3.gains, c.gains());
        assert!(o3.u[0] > o1.u[0], "larger gains push harder upwards");
    }

    #[test]
    fn ninety_degree_tilt_is_an_error_not_nan() {
        let c = Controller::new(ControllerConfig::default());
        let (r, mut s) = at_rest(0.0, 0.0, 1.0, 0.0);
        s[idx::THETA] = std::f64::consts::FRAC_PI_2;
        let e = c.output(&r, &s).unwrap_err();
        assert!(matches!(e, ControlError::Tilt { .. }), "{e}");
        assert!(e.to_string().contains("theta = 1.57"), "{e}");
        s[idx::THETA] = 0.0;
        s[idx::PHI] = 3.0; // upside down
        assert!(matches!(c.output(&r, &s), Err(ControlError::Tilt { .. })));
        s[idx::PHI] = 0.0;
        s[idx::PSI] = std::f64::consts::FRAC_PI_2;
        let e = c.output(&r, &s).unwrap_err();
        assert!(matches!(e, ControlError::YawCos { .. }), "{e}");
        // and step refuses too, leaving the state untouched
        let mut c2 = c;
        assert!(c2.step(&r, &s).is_err());
        assert_eq!(c2, c);
    }

    #[test]
    fn non_finite_input_is_an_error_naming_it() {
        let c = Controller::new(ControllerConfig::default());
        let (mut r, mut s) = at_rest(0.0, 0.0, 1.0, 0.0);
        s[idx::Y_DOT] = f64::NAN;
        let e = c.output(&r, &s).unwrap_err();
        assert_eq!(e.to_string(), "controller input y_dot = NaN is not finite");
        s[idx::Y_DOT] = 0.0;
        r.z[3] = f64::INFINITY;
        assert!(c.output(&r, &s).unwrap_err().to_string().contains("z_d_dddot"));
        // a huge but finite error overflows U1 -> error, not inf
        let (r, mut s) = at_rest(0.0, 0.0, 0.0, 0.0);
        s[idx::Z] = -1e308;
        s[idx::Z_DOT] = -1.75e308;
        assert!(matches!(c.output(&r, &s), Err(ControlError::NonFiniteOutput { .. })));
    }

    #[test]
    fn controller_state_save_and_restore_is_bit_exact() {
        let mut c = Controller::new(ControllerConfig::default());
        let tr = Trajectory::table3();
        let mut s = State::zeros();
        s[idx::Z] = -0.1;
        for k in 0..200 {
            c.step(&tr.update(k as f64 * 0.01), &s).unwrap();
        }
        let mut buf = [0.0; Controller::N_STATE_F64];
        c.to_f64s(&mut buf).unwrap();
        let c2 = Controller::from_f64s(*c.config(), &buf).unwrap();
        assert_eq!(c2, c);
        let r = tr.update(2.5);
        assert_eq!(c2.output(&r, &s).unwrap(), c.output(&r, &s).unwrap());
        let mut bad = buf;
        bad[0] = 100.0; // c_z above c_max
        let mut c3 = c;
        assert!(c3.set_from_f64s(&bad).is_err());
        assert_eq!(c3, c);
    }

    #[test]
    fn retuned_keeps_the_tuner_and_projects_it_onto_new_bounds() {
        let mut c = Controller::new(ControllerConfig::default());
        let tr = Trajectory::table3();
        let mut s = State::zeros();
        s[idx::Z] = -0.1;
        for k in 0..200 {
            c.step(&tr.update(k as f64 * 0.01), &s).unwrap();
        }
        let adapted = *c.tuner();
        assert!(adapted.c_z > 0.1 && adapted.samples == 200, "{adapted:?}");
        // A new gain: the tuner carries on untouched, the output uses the new gain.
        let mut cfg = *c.config();
        cfg.smc.beta_z = 3.0;
        let r = c.retuned(cfg);
        assert_eq!((*r.tuner(), *r.config()), (adapted, cfg));
        let rf = tr.update(2.0);
        assert!(r.output(&rf, &s).unwrap().u[0] != c.output(&rf, &s).unwrap().u[0]);
        // Bounds that exclude the adapted gain and learning rate: projected onto them, the
        // momentum and the rest kept; a restored state of it passes the bound check.
        let mut cfg = *c.config();
        cfg.tuning.c_max = 0.5 * (adapted.c_z + cfg.smc.c_z0);
        cfg.tuning.alpha_max = 1.0;
        let r = c.retuned(cfg);
        let t = r.tuner();
        assert_eq!(t.c_z, cfg.tuning.c_max);
        assert_eq!((t.alpha_z, t.alpha_psi), (cfg.tuning.alpha_z0, cfg.tuning.alpha_psi0));
        assert_eq!(
            (t.delta_c_z, t.e_prev_z, t.samples, t.eps_z),
            (adapted.delta_c_z, adapted.e_prev_z, 200, adapted.eps_z)
        );
        let mut buf = [0.0; Controller::N_STATE_F64];
        r.to_f64s(&mut buf).unwrap();
        assert_eq!(Controller::from_f64s(cfg, &buf).unwrap(), r);
    }

    #[test]
    fn desired_angles_are_zero_for_baselines_and_used_by_proposed() {
        let tr = Trajectory::table3();
        let r = tr.update(3.0);
        let s = State::zeros();
        for m in [Method::TwoSmc, Method::StandardBp] {
            let o = Controller::new(ControllerConfig::paper(m)).output(&r, &s).unwrap();
            assert_eq!(o.desired, DesiredAngles::default());
        }
        let o = Controller::new(ControllerConfig::default()).output(&r, &s).unwrap();
        let d = desired_angles(&r, 9.8).unwrap();
        assert_eq!(o.desired, d);
        assert!(o.phi_d != 0.0 && o.theta_d != 0.0);
    }

    /// Sliding variables recomputed at x_{k+1} with the coefficients (gains c_z, c_ψ and
    /// c1, c2, c5, c6) frozen at sample k, so that their difference quotient measures ṡ alone.
    fn frozen_s(o: &ControlOutput, cfg: &ControllerConfig, r: &Reference, x: &State) -> [f64; 4] {
        let d = if cfg.method.uses_desired_angles() {
            desired_angles(r, cfg.nominal.g).unwrap()
        } else {
            DesiredAngles::default()
        };
        let [c1, c2, c5, c6] = o.c_xy;
        let s_z = o.gains.c_z * (r.z[0] - x[idx::Z]) + (r.z[1] - x[idx::Z_DOT]);
        let s_psi = o.gains.c_psi * (r.psi[0] - x[idx::PSI]) + (r.psi[1] - x[idx::PSI_DOT]);
        let s_phi = c1 * (r.y[0] - x[idx::Y])
            + c2 * (r.y[1] - x[idx::Y_DOT])
            + SmcParams::TABLE2.c3 * (d.phi_d[0] - x[idx::PHI])
            + SmcParams::TABLE2.c4 * (d.phi_d[1] - x[idx::PHI_DOT]);
        let s_theta = c5 * (r.x[0] - x[idx::X])
            + c6 * (r.x[1] - x[idx::X_DOT])
            + SmcParams::TABLE2.c7 * (d.theta_d[0] - x[idx::THETA])
            + SmcParams::TABLE2.c8 * (d.theta_d[1] - x[idx::THETA_DOT]);
        [s_z, s_phi, s_theta, s_psi]
    }

    /// Closed loop on the nominal plant at sample period `h`, with the plant advanced in two
    /// halves so that s is also known at t_k + h/2 (coefficients frozen at sample k).
    /// For each of s_z, s_φ, s_θ, s_ψ returns, as maxima over the run:
    /// - `r1` = |q − f(s_k)| with q = (s_{k+1} − s_k)/h and f = −ε tanh s − β s the reaching law;
    /// - `bound` = max h·|s̈| with s̈ ≈ (s_{k+1} − 2 s_{k+½} + s_k)/(h/2)² (U held over the step);
    /// - `r2` = |q − f(s_k) − (h/2) s̈|, the residual left after the first-order term.
    ///
    /// Taylor: q = ṡ(t_k) + (h/2) s̈ + O(h²) and ṡ(t_k) = f(s_k) exactly if the law inverts
    /// the nominal plant, so r1 ≤ (h/2)|s̈| + O(h²) and r2 = O(h²).
    fn reaching_law_residuals(method: Method, h: f64) -> [[f64; 4]; 3] {
        let cfg = ControllerConfig::paper(method);
        let mut ctl = Controller::new(cfg);
        let plant = PlantParams::TABLE1;
        let tr = Trajectory::new(&[
            Waypoint::ORIGIN,
            Waypoint::new(2.0, 0.5, -0.4, 0.6, 0.4),
            Waypoint::new(4.0, 0.2, 0.3, 0.2, -0.3),
        ])
        .unwrap();
        let mut x = State::zeros();
        x[idx::X] = 0.05;
        x[idx::Y] = -0.04;
        x[idx::Z] = -0.2;
        x[idx::PHI] = 0.03;
        x[idx::THETA] = -0.02;
        x[idx::PSI] = 0.1;
        x[idx::Z_DOT] = 0.1;
        let n = (5.0 / h).round() as usize;
        let mut r1 = [0.0f64; 4];
        let mut r2 = [0.0f64; 4];
        let mut bound = [0.0f64; 4];
        let sp = cfg.smc;
        for k in 0..n {
            let t = k as f64 * h;
            let r = tr.update(t);
            let o = ctl.output(&r, &x).unwrap();
            let g = o.gains;
            let s = [o.s_z, o.s_phi, o.s_theta, o.s_psi];
            let eps = [g.eps_z, sp.eps_phi, sp.eps_theta, g.eps_psi];
            let beta = [sp.beta_z, sp.beta_phi, sp.beta_theta, sp.beta_psi];
            ctl.step(&r, &x).unwrap();
            advance(&plant, &mut x, &o.u, t, h / 2.0, 1e-3).unwrap();
            let s_half = frozen_s(&o, &cfg, &tr.update(t + h / 2.0), &x);
            advance(&plant, &mut x, &o.u, t + h / 2.0, h / 2.0, 1e-3).unwrap();
            let s_next = frozen_s(&o, &cfg, &tr.update(t + h), &x);
            for i in 0..4 {
                let law = -eps[i] * s[i].tanh() - beta[i] * s[i];
                let q = (s_next[i] - s[i]) / h;
                let sdd = (s_next[i] - 2.0 * s_half[i] + s[i]) / (h * h / 4.0);
                r1[i] = r1[i].max((q - law).abs());
                r2[i] = r2[i].max((q - law - 0.5 * h * sdd).abs());
                bound[i] = bound[i].max(h * sdd.abs());
            }
        }
        [r1, bound, r2]
    }

    #[test]
    fn sliding_variables_obey_reaching_law_on_nominal_plant() {
        let names = ["s_z", "s_phi", "s_theta", "s_psi"];
        for method in [Method::TwoSmc, Method::ImprovedBp] {
            let h = 1e-3;
            let [r1, bound, r2] = reaching_law_residuals(method, h);
            let [r1h, boundh, r2h] = reaching_law_residuals(method, h / 2.0);
            for i in 0..4 {
                let tag = format!("{method:?} {}", names[i]);
                // within the discretisation error (h/2)|s̈| of a held input (bound uses h|s̈|)
                assert!(r1[i] <= bound[i], "{tag}: |ds/dt − law| = {} > h|s̈| = {}", r1[i], bound[i]);
                assert!(r1h[i] <= boundh[i], "{tag} (h/2): {} > {}", r1h[i], boundh[i]);
                // ... and entirely the held-input term: what remains is second order
                assert!(r2[i] < 0.05 * r1[i], "{tag}: r2 = {} vs r1 = {}", r2[i], r1[i]);
                assert!(r2h[i] < 0.05 * r1h[i], "{tag} (h/2): r2 = {} vs r1 = {}", r2h[i], r1h[i]);
                if method != Method::TwoSmc {
                    // tuning once per sample makes the closed-loop path itself depend on h,
                    // so the convergence orders are only checked with fixed gains
                    continue;
                }
                // the residual is first order in h ...
                let order1 = r1[i] / r1h[i];
                assert!((1.7..2.3).contains(&order1), "{tag}: r1 ratio {order1} ({} / {})", r1[i], r1h[i]);
                // ... and the remainder second order
                let order2 = r2[i] / r2h[i];
                assert!(order2 > 3.0, "{tag}: r2 ratio {order2} ({} / {})", r2[i], r2h[i]);
            }
        }
    }

    #[test]
    fn tuning_on_the_computed_output_equals_a_step_and_refuses_a_stale_one() {
        let traj = Trajectory::table3();
        for method in [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp] {
            let p = PlantParams::TABLE1;
            let mut a = Controller::new(ControllerConfig::paper(method));
            let mut b = a;
            let mut x = State::zeros();
            for k in 0..3000u32 {
                let t = f64::from(k) * 1e-3;
                let r = traj.update(t);
                let out = b.output(&r, &x).unwrap();
                a.step(&r, &x).unwrap();
                b.tune(&out).unwrap();
                assert_eq!(a.tuner(), b.tuner(), "{method:?} at k = {k}");
                advance(&p, &mut x, &out.u, t, 1e-3, 1e-3).unwrap();
                if method == Method::TwoSmc {
                    continue;
                }
                // `out` was computed with the gains before this tuning step: now stale.
                if a.gains() != out.gains {
                    let before = *b.tuner();
                    assert!(matches!(b.tune(&out), Err(ControlError::InvalidState(_))), "{method:?} at k = {k}");
                    assert_eq!(*b.tuner(), before, "a refused tuning changes nothing");
                }
            }
        }
    }
}

#[cfg(test)]
mod options_tests;

//! SmcBpController FMU: [`quadrotor::control::Controller`] behind the generated variable table of
//! `modelDescription/SmcBpController.xml`.
//!
//! Sampled data (docs/equations.md §6): the outputs are a direct function of the current inputs and
//! the tuner state, computed when read; `fmi2DoStep` runs the tuning on the sample at the step's
//! start, which the outputs and the locals `e_z`, `b_z`, `e_psi`, `b_psi` hold (the runtime
//! computes them before the step when they are not current).
#![forbid(unsafe_code)]

use super::control_options::option_params_of;
use super::control_options::{self, OptionParams, Profile};
use super::TuningVrs;
use crate::generated::smc_bp_controller::{vr, Vars};
use fmi2_slave::model::{Model, ParamError};
use quadrotor::control::boundary::Boundary;
use quadrotor::control::frames::{Frame, RateInput};
use quadrotor::control::mixer::Rotor;
use quadrotor::control::{
    ControlOutput, Controller, ControllerConfig, Gains, NominalParams, TuningInput, TuningSample,
};
use quadrotor::dynamics::State;
use quadrotor::trajectory::Reference;

#[derive(Clone, Debug)]
pub struct SmcBpControllerFmu {
    pub controller: Controller,
    /// Frame, rate convention and rotor mixer at the boundary to the plant (docs/own-plant.md).
    pub boundary: Boundary,
    /// The sample period T: the communication step of the first step (None before it; the
    /// controller then holds the paper's 1 ms, which no output depends on before a step).
    period: Option<f64>,
    /// Health over the samples stepped so far.
    health: Health,
}

/// Counts of the samples stepped (k = 0..K−1) and of those with each health flag.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Health {
    n: f64,
    /// In the order of [`ControlOutput::health`].
    counts: [f64; 3],
}

impl Health {
    /// With the flags of one more sample.
    fn with(self, o: &ControlOutput) -> Health {
        let h = o.health();
        Health { n: self.n + 1.0, counts: [0, 1, 2].map(|i| self.counts[i] + h[i]) }
    }
}

/// Relative tolerance on "the communication step is still T".
pub const PERIOD_TOLERANCE: f64 = 1e-9;

/// The boundary described by the parameter values: frame, rate input, rotor geometry and
/// limits; a geometry that cannot give thrust and three torques independently is refused.
pub fn boundary(v: &Vars) -> Result<Boundary, ParamError> {
    let rotor_vrs = [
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
    ];
    let dirs = [
        (v.rotor1_dir, vr::rotor1_dir),
        (v.rotor2_dir, vr::rotor2_dir),
        (v.rotor3_dir, vr::rotor3_dir),
        (v.rotor4_dir, vr::rotor4_dir),
    ];
    for (dir, at) in dirs {
        if dir == 0 {
            return Err(ParamError::new(
                &[at],
                "a rotor spins one way: +1 counter-clockwise seen from above, -1 clockwise",
            ));
        }
    }
    let rotor = |x_m, y_m, dir: i32| Rotor { x_m, y_m, dir: f64::from(dir) };
    let rotors = [
        rotor(v.rotor1_x, v.rotor1_y, v.rotor1_dir),
        rotor(v.rotor2_x, v.rotor2_y, v.rotor2_dir),
        rotor(v.rotor3_x, v.rotor3_y, v.rotor3_dir),
        rotor(v.rotor4_x, v.rotor4_y, v.rotor4_dir),
    ];
    // Within the enumerations' items (checked when set).
    let frame = Frame::from_i32(v.frame).unwrap_or(Frame::ZUp);
    let rate_input = RateInput::from_i32(v.rate_input).unwrap_or(RateInput::EulerRates);
    if v.rotor_thrust_min >= v.rotor_thrust_max {
        return Err(ParamError::new(
            &[vr::rotor_thrust_min, vr::rotor_thrust_max],
            "rotor_thrust_min must be below rotor_thrust_max",
        ));
    }
    Boundary::new(frame, rate_input, rotors, v.k_thrust, v.k_torque, v.rotor_thrust_min, v.rotor_thrust_max, v.l, v.d)
        .map_err(|e| ParamError::new(&rotor_vrs, e.to_string()))
}

/// The option parameters' values (docs/equations.md §8).
pub fn option_params(v: &Vars) -> OptionParams {
    option_params_of!(v)
}

/// The controller configuration described by the parameter values under `profile`
/// (docs/equations.md §8.10), at the paper's sample period (the first step sets T).
pub fn config(v: &Vars) -> ControllerConfig {
    let (smc, tuning, thrust_floor) = control_options::gains(v.gains());
    let given = ControllerConfig {
        method: control_options::method(v.method),
        nominal: NominalParams { m_kg: v.m, l_m: v.l, ix: v.Ix, iy: v.Iy, iz: v.Iz, g: v.g, d: v.d },
        smc,
        tuning,
        thrust_floor,
        options: option_params(v).options(quadrotor::control::config::PAPER_SAMPLE_PERIOD_S),
    };
    control_options::resolve(v, given, Profile::from_i32(v.profile))
}

/// `c` at the sample period `t_s`.
fn at_period(c: &ControllerConfig, t_s: f64) -> ControllerConfig {
    let mut c = *c;
    c.options.sample_period_s = t_s;
    c
}

/// The value references of the parameters the tuning rules relate.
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

/// The measured state X (inputs, plant outputs).
fn state(v: &Vars) -> State {
    State::from(v.state().to_array())
}

/// The reference (inputs, trajectory outputs).
fn reference(v: &Vars) -> Reference {
    Reference {
        x: [v.x_d, v.x_d_dot, v.x_d_ddot, v.x_d_dddot, v.x_d_ddddot],
        y: [v.y_d, v.y_d_dot, v.y_d_ddot, v.y_d_dddot, v.y_d_ddddot],
        z: [v.z_d, v.z_d_dot, v.z_d_ddot, v.z_d_dddot, v.z_d_ddddot],
        psi: [v.psi_d, v.psi_d_dot, v.psi_d_ddot],
    }
}

/// The outputs (and locals) of one sample.
fn set_outputs(v: &mut Vars, o: &ControlOutput) {
    [v.U1, v.U2, v.U3, v.U4] = o.u;
    [v.s_z, v.s_phi, v.s_theta, v.s_psi] = [o.s_z, o.s_phi, o.s_theta, o.s_psi];
    [v.c_z, v.eps_z, v.c_psi, v.eps_psi] = [o.gains.c_z, o.gains.eps_z, o.gains.c_psi, o.gains.eps_psi];
    [v.alpha_z, v.alpha_psi] = [o.alpha_z, o.alpha_psi];
    [v.phi_d, v.theta_d] = [o.phi_d, o.theta_d];
    [v.e_z, v.b_z, v.e_psi, v.b_psi] = [o.e_z, o.b_z, o.e_psi, o.b_psi];
}

/// What the tuning step uses of the sample the outputs hold.
fn tuning_input(v: &Vars) -> TuningInput {
    TuningInput {
        sample: TuningSample {
            e_z: v.e_z,
            s_z: v.s_z,
            b_z: v.b_z,
            e_psi: v.e_psi,
            s_psi: v.s_psi,
            b_psi: v.b_psi,
            ..Default::default()
        },
        gains: Gains { c_z: v.c_z, eps_z: v.eps_z, c_psi: v.c_psi, eps_psi: v.eps_psi },
        alpha_z: v.alpha_z,
        alpha_psi: v.alpha_psi,
        // With the options off (the only case this is used for) no integrator or filter state.
        options: Default::default(),
    }
}

/// The measured inputs the controller reads (the rates by `rate_input`).
fn measured_inputs(v: &Vars) -> [u32; 12] {
    let rates = if v.rate_input == 2 { [vr::p, vr::q, vr::r] } else { [vr::phi_dot, vr::theta_dot, vr::psi_dot] };
    [vr::x, vr::y, vr::z, vr::phi, vr::theta, vr::psi, vr::x_dot, vr::y_dot, vr::z_dot, rates[0], rates[1], rates[2]]
}

/// The warnings of [`SmcBpControllerFmu::warning`], by number.
const WARN_ANGLE: u32 = 0;
const WARN_INPUTS: u32 = 1;

impl Model for SmcBpControllerFmu {
    type Vars = Vars;

    fn configure(v: &Vars) -> Result<Self, ParamError> {
        let config = config(v);
        control_options::check_rules(&config, &TUNING, Profile::from_i32(v.profile))?;
        Ok(SmcBpControllerFmu {
            controller: Controller::new(config),
            boundary: boundary(v)?,
            period: None,
            health: Health::default(),
        })
    }

    /// A tunable parameter set between steps (the nominal m, Ix, Iy, Iz, the Table 2 gains,
    /// the tuning constants and bounds, thrust_floor): the same rules as `configure`, and the
    /// tuner carries on from its adapted state, projected onto new bounds that exclude it
    /// ([`Controller::retuned`]). The next outputs are computed with the new values.
    fn reconfigure(&self, v: &Vars) -> Result<Self, ParamError> {
        let fresh = Self::configure(v)?;
        let config = at_period(fresh.controller.config(), self.controller.config().options.sample_period_s);
        Ok(SmcBpControllerFmu {
            controller: self.controller.retuned(config),
            period: self.period,
            health: self.health,
            ..fresh
        })
    }

    /// U_k and the diagnostics for the current inputs (docs/equations.md §4).
    /// The inputs are taken into the paper's frame first, and the outputs back into the
    /// plant's (with the defaults both are the identity).
    fn compute_outputs(&self, v: &mut Vars, _time_s: f64) -> Result<(), String> {
        let b = &self.boundary;
        let x = b.measured(&state(v), [v.p, v.q, v.r]);
        let o = self.controller.output(&b.reference(&reference(v)), &x).map_err(|e| e.to_string())?;
        set_outputs(v, &o);
        (v.phi_d, v.theta_d) = b.desired_angles_out(o.phi_d, o.theta_d);
        let h = self.health.with(&o);
        [v.thrust_limited, v.tilt_limited, v.tuning_frozen] = o.health();
        [v.thrust_limited_fraction, v.tilt_limited_fraction, v.tuning_frozen_fraction] = h.counts.map(|c| c / h.n);
        Ok(())
    }

    /// The torques, rotor thrusts and speeds: only when a host reads one of them (the paper
    /// loop reads none).
    const ON_DEMAND: Option<std::ops::RangeInclusive<u32>> = Some(vr::tau_x..=vr::mixer_saturated);

    /// The physical outputs of the U that [`Model::compute_outputs`] wrote.
    fn compute_on_demand(&self, v: &mut Vars, _t_s: f64) -> Result<(), String> {
        let phys = self.boundary.physical([v.U1, v.U2, v.U3, v.U4]);
        [v.tau_x, v.tau_y, v.tau_z] = phys.torque_nm;
        [v.T1, v.T2, v.T3, v.T4] = phys.thrust_n;
        [v.w1, v.w2, v.w3, v.w4] = phys.speed_rad_s;
        v.mixer_saturated = if phys.mixer_saturated { 1.0 } else { 0.0 };
        Ok(())
    }

    /// The tuning step on the sample at the step's start (docs/equations.md §5): G_k -> G_k+1,
    /// and the options' integrators and filter (§8). The first step's h is the sample period
    /// T; with an option that uses T (per-second tuning, integral action, the rate filter) a
    /// later step of another size is refused (docs/equations.md §8.10).
    fn do_step(&mut self, v: &mut Vars, _t_s: f64, h_s: f64) -> Result<(), String> {
        let first = self.period.is_none();
        match self.period {
            None => {
                // No tuning step yet: the controller at T = h from its start.
                self.controller = Controller::new(at_period(self.controller.config(), h_s));
                self.period = Some(h_s);
            }
            Some(t)
                if (h_s - t).abs() > PERIOD_TOLERANCE * t && self.controller.config().options.uses_sample_period() =>
            {
                return Err(format!(
                    "the communication step h = {h_s} s differs from the sample period T = {t} s the first step set: \
                     per_second_tuning, k_iz, k_ixy and rate_filter_tau need a constant step (docs/equations.md section 8.10)"
                ));
            }
            Some(_) => {}
        }
        if !first && self.controller.config().options.is_paper() {
            // The paper law: the sample the outputs hold is all the tuning needs.
            self.controller.tune_on(&tuning_input(v)).map_err(|e| e.to_string())?;
            self.health.n += 1.0;
            return Ok(());
        }
        let b = &self.boundary;
        let x = b.measured(&state(v), [v.p, v.q, v.r]);
        let o = self.controller.output(&b.reference(&reference(v)), &x).map_err(|e| e.to_string())?;
        self.controller.tune(&o).map_err(|e| e.to_string())?;
        self.health = self.health.with(&o);
        Ok(())
    }

    /// The controller's state, then T (0 before the first step) and the health counts.
    const N_INTERNAL: usize = Controller::N_STATE_F64 + 5;

    fn save(&self, out: &mut Vec<f64>) {
        let mut buf = [0.0; Controller::N_STATE_F64];
        // The buffer has exactly N_STATE_F64 slots, so this cannot fail.
        let _ = self.controller.to_f64s(&mut buf);
        out.extend_from_slice(&buf);
        let h = &self.health;
        out.extend_from_slice(&[self.period.unwrap_or(0.0), h.n]);
        out.extend_from_slice(&h.counts);
    }

    fn load(&mut self, values: &[f64]) -> Result<(), String> {
        if values.len() != Self::N_INTERNAL {
            return Err(format!("{} internal values, expected {}", values.len(), Self::N_INTERNAL));
        }
        let (c, rest) = values.split_at(Controller::N_STATE_F64);
        let (t, n, counts) = (rest[0], rest[1], [rest[2], rest[3], rest[4]]);
        if t < 0.0 {
            return Err(format!("sample period {t} s is negative"));
        }
        for count in [n, counts[0], counts[1], counts[2]] {
            if !(count >= 0.0 && count.fract() == 0.0 && count <= n) {
                return Err(format!("health count {count} is not a whole number in [0, {n}]"));
            }
        }
        let mut controller = Controller::new(at_period(self.controller.config(), if t > 0.0 { t } else { 1e-3 }));
        controller.set_from_f64s(c).map_err(|e| e.to_string())?;
        self.controller = controller;
        self.period = (t > 0.0).then_some(t);
        self.health = Health { n, counts };
        Ok(())
    }

    /// Once each (docs/equations.md §8.9): a measured roll or pitch beyond ±π (no Euler angle
    /// of the paper's convention is: degrees passed as radians?), and, from the first step on,
    /// measured inputs the host never set (their start values 0 were used). Yaw is not
    /// checked: a plant may integrate it past π. Outputs read before the first step (the gains,
    /// say, before the inputs are wired) do not count.
    fn warning(&self, v: &Vars, warned: u64) -> Option<(u32, String)> {
        if warned & (1 << WARN_ANGLE) == 0 {
            for (name, a) in [("phi", v.phi), ("theta", v.theta)] {
                if a.abs() > std::f64::consts::PI {
                    return Some((
                        WARN_ANGLE,
                        format!(
                            "input {name} = {a} rad has a magnitude beyond pi: degrees passed as radians? \
                             (the controller uses it as given; reported once)"
                        ),
                    ));
                }
            }
        }
        if warned & (1 << WARN_INPUTS) == 0 && self.period.is_some() {
            // The names are collected only when one is unset: this runs after every step.
            let inputs = measured_inputs(v);
            let unset = |r: &u32| !v.set_by_host.contains(*r);
            if inputs.iter().any(unset) {
                let names: Vec<&str> = inputs
                    .iter()
                    .filter(|r| unset(r))
                    .filter_map(|&r| crate::generated::smc_bp_controller::VARIABLES.get(r as usize).map(|i| i.name))
                    .collect();
                return Some((
                    WARN_INPUTS,
                    format!(
                        "measured inputs never set before the first step: {} (their start values were used; reported once)",
                        names.join(", ")
                    ),
                ));
            }
        }
        None
    }
}

/// Equations for the FMU's documentation page.
pub const DOC_HTML: &str = r#"
<p>Inputs: the measured plant state (x, y, z, &phi;, &theta;, &psi; and their rates) and the reference
(x_d, y_d, z_d with four derivatives, &psi;_d with two). Outputs U1..U4 and the diagnostics are a direct
function of the current inputs and the tuner state (direct feedthrough: read them right after setting
the inputs); fmi2DoStep runs the online tuning on the sample at the step's start.</p>
<pre>
Desired angles (method 3 only; Eq 6-7; exact derivatives from jerk and snap):
  &theta;_d = atan((x_d'' cos&psi;_d + y_d'' sin&psi;_d)/(z_d'' + g))
  &phi;_d = atan(cos&theta;_d (x_d'' sin&psi;_d &minus; y_d'' cos&psi;_d)/(z_d'' + g))
Control law (Eq 8-11, corrected), errors e = desired &minus; measured:
  s_z = c_z e_z + e_z'
  U1  = m (c_z e_z' + z_d'' + g + &epsilon;_z tanh s_z + &beta;_z s_z)/(cos&theta; cos&phi;)
  s_&psi; = c_&psi; e_&psi; + e_&psi;'
  U4  = (Iz/d)(c_&psi; e_&psi;' + &psi;_d'' &minus; (Ix&minus;Iy)/Iz &phi;'&theta;' + &epsilon;_&psi; tanh s_&psi; + &beta;_&psi; s_&psi;)
  T = max(U1, thrust_floor m g);  c1 = &minus;k_pos m/(T cos&psi;), c2 = &minus;k_vel m/(T cos&psi;),
  c5 = k_pos m/(T cos&phi; cos&psi;), c6 = k_vel m/(T cos&phi; cos&psi;)
  s_&phi; = c1 e_y + c2 e_y' + c3 e_&phi; + c4 e_&phi;'
  U2  = Ix/(l c4) [c1 e_y' + c2 (y_d'' &minus; y&#770;'') + c3 e_&phi;' + c4 &phi;_d'' &minus; c4 (Iy&minus;Iz)/Ix &theta;'&psi;' + &epsilon;_&phi; tanh s_&phi; + &beta;_&phi; s_&phi;]
  s_&theta; = c5 e_x + c6 e_x' + c7 e_&theta; + c8 e_&theta;'
  U3  = Iy/(l c8) [c5 e_x' + c6 (x_d'' &minus; x&#770;'') + c7 e_&theta;' + c8 &theta;_d'' &minus; c8 (Iz&minus;Ix)/Iy &phi;'&psi;' + &epsilon;_&theta; tanh s_&theta; + &beta;_&theta; s_&theta;]
  with x&#770;'', y&#770;'' the accelerations the model predicts for the measured attitude and U1.
Online tuning of (c_z, &epsilon;_z) and (c_&psi;, &epsilon;_&psi;), E = e&sup2;/2, b_z = m/(cos&theta; cos&phi;), b_&psi; = Iz/d:
  g_&epsilon; = &minus;e b tanh s,   g_c = &minus;e&sup2; b (&epsilon; sech&sup2; s + &beta;)
  method 1 (two_smc): no tuning.  method 2 (standard_bp): &theta; &larr; &Pi;(&theta; &minus; &alpha;0 g).
  method 3 (improved_bp): &alpha;_k = clip(&alpha;_(k&minus;1)&middot;(k_inc if E_k &le; E_(k&minus;1) else k_dec), &alpha;0, alpha_max &alpha;0);
     &Delta;' = &eta; &Delta;_k &minus; &alpha;_k (1 &minus; &eta;) g;  &theta; &larr; &Pi;(&theta; + &Delta;');  &Delta;_(k+1) = applied step.
  &Pi; projects c to [c_min, c_max] and &epsilon; to [eps_min, eps_max].
</pre>
<p>Beyond the paper (docs/equations.md &sect;8; every option off by default, and then the above is
exact): method 4 se3 (Lee, Leok and McClamroch 2010), limits on thrust, tilt and torques, anti-windup,
integral action, per-second tuning (T = the first communication step; with such an option the step
size must stay T), any heading, the yaw error on the circle, a rate filter; profile = deployable gives
every controller parameter the host did not set the value of the deployable profile. Health outputs
thrust_limited, tilt_limited, tuning_frozen and their fractions. fmi2Warning, once, for a measured
roll or pitch beyond &pi; and for measured inputs never set by the first step.</p>
<p>A measured tilt with cos&phi; cos&theta; &le; 10<sup>&minus;9</sup> (at or beyond &plusmn;90&deg;), or any
non-finite result, is refused with fmi2Error and a message; no NaN or infinite output is ever produced.</p>
"#;

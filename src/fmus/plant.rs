//! QuadrotorPlant FMU: [`quadrotor::dynamics::plant::Vehicle`] behind the generated variable
//! table of `modelDescription/QuadrotorPlant.xml`. With the default options the vehicle's step
//! is the paper plant's `dynamics::advance` (docs/plant-options.md); every option is a
//! parameter, all off by default.
//!
//! The vehicle owns the state. The state outputs x .. psi_dot are written after each step; their
//! start values are the initial state. A host may set them until initialization ends, and the
//! start time is not known when the model is configured, so the vehicle starts at the first
//! step, from the state variables at that step's time (until then the outputs are computed from
//! the same start).
#![forbid(unsafe_code)]

use super::plant_options::{self as shared, choices_of};
use crate::generated::quadrotor_plant::{vr, Vars};
use fmi2_slave::model::{Model, ParamError};
use quadrotor::dynamics::plant::{Outputs, PlantInputs, PlantOptions, Vehicle};
use quadrotor::dynamics::vehicles::Preset;
use quadrotor::dynamics::wind::Wind;
use quadrotor::dynamics::State;

/// The configured plant.
#[derive(Clone, Debug)]
pub struct Plant {
    pub options: PlantOptions,
    /// The vehicle, once started (before: the configured one, at t = 0).
    vehicle: Vehicle,
    /// False until the first step: the vehicle then starts afresh from the state variables.
    started: bool,
}

/// The rotor parameters' value references, in the order rotor1_x, rotor1_y, rotor1_dir, ...
const ROTOR_VRS: [u32; 12] = [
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

/// The plant options described by the parameter values (docs/plant-options.md §12), after
/// the rules the explicit rotor model must meet whatever the vehicle: rotor spins ±1 and
/// w_min ≤ w_max. The Enumerations are within their items (checked when set).
pub fn options(v: &Vars) -> Result<PlantOptions, ParamError> {
    shared::check_rotor_dirs([
        (v.rotor1_dir, vr::rotor1_dir),
        (v.rotor2_dir, vr::rotor2_dir),
        (v.rotor3_dir, vr::rotor3_dir),
        (v.rotor4_dir, vr::rotor4_dir),
    ])?;
    if v.w_min > v.w_max {
        return Err(ParamError::new(&[vr::w_min, vr::w_max], "w_min must not exceed w_max"));
    }
    let bias = [
        v.bias_x,
        v.bias_y,
        v.bias_z,
        v.bias_phi,
        v.bias_theta,
        v.bias_psi,
        v.bias_x_dot,
        v.bias_y_dot,
        v.bias_z_dot,
        v.bias_phi_dot,
        v.bias_theta_dot,
        v.bias_psi_dot,
        v.bias_p,
        v.bias_q,
        v.bias_r,
    ];
    Ok(shared::plant_options(v.plant_options(), &choices_of!(v, bias)))
}

/// The state variables (the outputs x .. psi_dot) as a [`State`].
fn state(v: &Vars) -> State {
    State::from(v.state().to_array())
}

/// A vehicle with `opts` starting at `t_s` from the state variables. The only rule the
/// declared ranges and [`options`] leave to it: the rotors must be able to hover.
fn start(opts: PlantOptions, v: &Vars, t_s: f64) -> Result<Vehicle, ParamError> {
    Vehicle::new(opts, &state(v), t_s).map_err(|e| {
        let mut vrs = vec![vr::vehicle, vr::actuation];
        if shared::preset(v.vehicle) == Preset::PaperTable1 {
            vrs.extend(ROTOR_VRS);
        }
        ParamError::new(&vrs, e)
    })
}

/// Refuse parameter values whose start is not finite (e.g. turb_sigma_u = 1e308 overflows the
/// turbulence filter): every saved value and output must be, or a failed step could not be
/// rolled back to it. Names the wind or the sensor parameters, whichever part overflows.
fn check_finite_start(vehicle: &Vehicle) -> Result<(), ParamError> {
    let mut saved = Vec::with_capacity(Vehicle::N_SAVE_F64);
    vehicle.save(&mut saved);
    let o = vehicle.outputs();
    let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
    // Vehicle::save: time, body, motors, Euler angles (21), the wind's, then the sensors'.
    let (wind, sensors) = saved[21..].split_at(Wind::N_SAVE_F64);
    if !finite(wind) || !finite(&o.wind) {
        let vrs = [
            vr::wind_mean_x,
            vr::wind_mean_y,
            vr::wind_mean_z,
            vr::gust_amp_x,
            vr::gust_amp_y,
            vr::gust_amp_z,
            vr::turb_sigma_u,
            vr::turb_sigma_v,
            vr::turb_sigma_w,
        ];
        return Err(ParamError::new(&vrs, "the wind model would not be finite"));
    }
    if !finite(sensors) || !finite(&o.measured) {
        let vrs = [vr::noise_pos, vr::noise_angle, vr::noise_vel, vr::noise_rate];
        return Err(ParamError::new(&vrs, "the sensor model would not be finite (noise or bias too large)"));
    }
    Ok(())
}

impl Model for Plant {
    type Vars = Vars;

    /// Each parameter's own range is declared in the XML; the rules here are the rotor spins
    /// (±1), w_min ≤ w_max, and a rotor geometry that can hover (actuation = rotors).
    fn configure(v: &Vars) -> Result<Self, ParamError> {
        let options = options(v)?;
        let vehicle = start(options, v, 0.0)?;
        check_finite_start(&vehicle)?;
        Ok(Plant { options, vehicle, started: false })
    }

    /// The outputs beside the state (body rates, quaternion, rotor speeds, internal wind and
    /// the measurements): computed only when a host reads one of them (the paper loop reads
    /// the state alone, which each step writes).
    const ON_DEMAND: Option<std::ops::RangeInclusive<u32>> = Some(vr::p..=vr::meas_r);

    fn compute_on_demand(&self, v: &mut Vars, t_s: f64) -> Result<(), String> {
        let o = if self.started {
            self.vehicle.outputs()
        } else {
            start(self.options, v, t_s).map_err(|e| e.describe(v))?.outputs()
        };
        set_outputs(v, &o);
        Ok(())
    }

    /// One step of the vehicle with the inputs held (docs/plant-options.md section 9).
    fn do_step(&mut self, v: &mut Vars, t_s: f64, h_s: f64) -> Result<(), String> {
        if !self.started {
            self.vehicle = start(self.options, v, t_s).map_err(|e| e.describe(v))?;
            self.started = true;
        }
        let inputs = PlantInputs {
            u: [v.U1, v.U2, v.U3, v.U4],
            w_cmd: [v.w1, v.w2, v.w3, v.w4],
            wind: [v.wind_x, v.wind_y, v.wind_z],
        };
        self.vehicle.step(t_s, h_s, &inputs).map_err(|e| e.to_string())?;
        v.state_mut().as_array_mut().copy_from_slice(self.vehicle.state12().as_slice());
        Ok(())
    }

    /// The start flag, then the vehicle's state ([`Vehicle::save`]: generators and delay line
    /// included).
    const N_INTERNAL: usize = 1 + Vehicle::N_SAVE_F64;

    fn save(&self, out: &mut Vec<f64>) {
        out.push(if self.started { 1.0 } else { 0.0 });
        self.vehicle.save(out);
    }

    fn load(&mut self, values: &[f64]) -> Result<(), String> {
        let Some((&flag, rest)) = values.split_first() else {
            return Err("plant state: no values".into());
        };
        if flag != 0.0 && flag != 1.0 {
            return Err(format!("plant state: start flag {flag} is neither 0 nor 1"));
        }
        self.vehicle.load(rest)?;
        self.started = flag == 1.0;
        Ok(())
    }
}

/// The calculated outputs of `o` (the state outputs are written by the step).
fn set_outputs(v: &mut Vars, o: &Outputs) {
    [v.p, v.q, v.r] = o.pqr;
    [v.q0, v.q1, v.q2, v.q3] = o.quat;
    [v.rotor1_speed, v.rotor2_speed, v.rotor3_speed, v.rotor4_speed] = o.rotor_speeds;
    [v.wind_model_x, v.wind_model_y, v.wind_model_z] = o.wind;
    let m = &o.measured;
    [v.meas_x, v.meas_y, v.meas_z, v.meas_phi, v.meas_theta, v.meas_psi] = [m[0], m[1], m[2], m[3], m[4], m[5]];
    [v.meas_x_dot, v.meas_y_dot, v.meas_z_dot] = [m[6], m[7], m[8]];
    [v.meas_phi_dot, v.meas_theta_dot, v.meas_psi_dot, v.meas_p, v.meas_q, v.meas_r] =
        [m[9], m[10], m[11], m[12], m[13], m[14]];
}

/// Equations for the FMU's documentation page.
pub const DOC_HTML: &str = r#"
<p>State X = [x, y, z, &phi;, &theta;, &psi;, &#7819;, &#7823;, &#380;, &phi;&#775;, &theta;&#775;, &psi;&#775;]
(inertial position, z up; Euler angles roll, pitch, yaw and their rates). Inputs U1..U4 act directly
(paper Eq 2 with the gyroscopic terms of Eq 5):</p>
<pre>
x''     = (U1/m)(sin&psi; sin&phi; + cos&psi; sin&theta; cos&phi;)
y''     = (U1/m)(&minus;cos&psi; sin&phi; + sin&psi; sin&theta; cos&phi;)
z''     = (U1/m) cos&theta; cos&phi; &minus; g
&phi;''  = (Iy &minus; Iz)/Ix &middot; &theta;'&psi;' + (l/Ix) U2
&theta;''  = (Iz &minus; Ix)/Iy &middot; &phi;'&psi;' + (l/Iy) U3
&psi;''  = (Ix &minus; Iy)/Iz &middot; &phi;'&theta;' + (d/Iz) U4
</pre>
<p>Integration over one communication step h: classical RK4 with the inputs held, in
ceil(h/max_step) equal sub-steps. Time is kept as start + n&middot;h. A non-finite state, or
|x|, |y| or |z| above 10<sup>4</sup> m, ends the step with fmi2Error and a log message naming the
component; the state before the step is kept (readable with fmi2GetReal, restorable with
fmi2SetFMUstate or fmi2Reset).</p>
<p>Options, all off by default (the defaults are the model above, bit for bit):
<code>dynamics</code> = 2 rigid_body (Newton&ndash;Euler with body rates and a quaternion);
<code>actuation</code> = 2 rotors (inputs w1..w4, rotor speed commands, through a first-order motor
lag and the rotor geometry); <code>vehicle</code> = 2 px4_sih_1kg or 3 crazyflie2 (the preset's
airframe replaces m, l, Ix, Iy, Iz, d, the rotor parameters and the drag coefficients; g and
max_step stay the parameters'); drag against the air-relative velocity; wind from the inputs
wind_x, wind_y, wind_z plus a mean wind, a 1&minus;cosine gust and Dryden turbulence; measured
outputs meas_* with noise, bias and delay; a floor at z = 0 (<code>ground</code>). Seeds are FMI
Integers, used as the unsigned 64-bit value of their 32-bit pattern. The outputs p, q, r (body
rates), q0..q3 (attitude quaternion), rotor1_speed..rotor4_speed and wind_model_x..z are computed
from the vehicle's state. Equations: docs/plant-options.md.</p>
"#;

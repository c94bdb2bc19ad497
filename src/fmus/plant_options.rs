//! The plant options that QuadrotorPlant and QuadrotorClosedLoop share (docs/plant-options.md
//! §12, §13): both declare the Real group `plant_options` ([`PlantOptionReals`]), so one
//! builder turns it and the few Integer, Boolean and Enumeration options into
//! [`PlantOptions`].
#![forbid(unsafe_code)]

pub use crate::generated::groups::PlantOptionReals;
use fmi2_slave::model::ParamError;
use quadrotor::control::mixer::{MixerParams, Rotor};
use quadrotor::dynamics::drag::DragParams;
use quadrotor::dynamics::plant::{Actuation, Dynamics, PlantOptions};
use quadrotor::dynamics::rotors::RotorParams;
use quadrotor::dynamics::sensors::{SensorParams, N_CHANNELS};
use quadrotor::dynamics::vehicles::{Airframe, Preset};
use quadrotor::dynamics::wind::{DrydenForm, DrydenParams, GustParams, WindParams};
use quadrotor::dynamics::PlantParams;

/// The options that are not Reals, as each FMU declares them (the Enumerations are within
/// their items, checked when set), and the plant's own Reals outside the group.
#[derive(Clone, Copy, Debug)]
pub struct Choices {
    pub dynamics: i32,
    pub actuation: i32,
    pub vehicle: i32,
    pub ground: bool,
    /// `rotor1_dir .. rotor4_dir`, each ±1 (checked by [`check_rotor_dirs`]).
    pub rotor_dir: [i32; 4],
    pub turb_form: i32,
    pub turb_seed: i32,
    /// Within 0..=100 (its declared range).
    pub sensor_delay: i32,
    pub sensor_seed: i32,
    /// The explicit airframe `m l Ix Iy Iz g d` (`g` is used with a preset too).
    pub plant: PlantParams,
    pub max_step_s: f64,
    /// Per-channel sensor bias (QuadrotorPlant; zeros in the closed loop).
    pub bias: [f64; N_CHANNELS],
}

/// An FMI Integer seed as the generators' u64: its 32-bit two's-complement pattern
/// (0 ..= 2^32 − 1; −1 is 4294967295), so distinct values give distinct seeds.
pub fn seed(v: i32) -> u64 {
    u64::from(v as u32)
}

/// The preset of a `vehicle` value (1 paper = the explicit parameters; within the
/// enumeration's items, checked when set).
pub fn preset(vehicle: i32) -> Preset {
    Preset::from_i32(vehicle).unwrap_or(Preset::PaperTable1)
}

/// A rotor spins one way: `dirs` pairs each `rotorN_dir` with its value reference.
pub fn check_rotor_dirs(dirs: [(i32, u32); 4]) -> Result<(), ParamError> {
    match dirs.iter().find(|(dir, _)| *dir == 0) {
        Some(&(_, at)) => {
            Err(ParamError::new(&[at], "a rotor spins one way: +1 counter-clockwise seen from above, -1 clockwise"))
        }
        None => Ok(()),
    }
}

/// The true vehicle: the explicit parameters (`vehicle` = paper) or the preset's airframe,
/// with `g` from its parameter either way.
pub fn airframe(r: &PlantOptionReals, c: &Choices) -> Airframe {
    match preset(c.vehicle) {
        Preset::PaperTable1 => {
            let [d1, d2, d3, d4] = c.rotor_dir.map(f64::from);
            let rotor = |x_m, y_m, dir| Rotor { x_m, y_m, dir };
            let k = r.k_thrust;
            let geometry = MixerParams {
                rotors: [
                    rotor(r.rotor1_x, r.rotor1_y, d1),
                    rotor(r.rotor2_x, r.rotor2_y, d2),
                    rotor(r.rotor3_x, r.rotor3_y, d3),
                    rotor(r.rotor4_x, r.rotor4_y, d4),
                ],
                k_thrust: k,
                k_torque: r.k_torque,
                // As the presets set them (the plant does not use them; the mixer does).
                thrust_min_n: k * r.w_min * r.w_min,
                thrust_max_n: k * r.w_max * r.w_max,
            };
            Airframe {
                plant: c.plant,
                rotors: RotorParams { geometry, tau_motor_s: r.tau_motor, w_min: r.w_min, w_max: r.w_max },
                drag: DragParams {
                    linear: [r.drag_lin_x, r.drag_lin_y, r.drag_lin_z],
                    quadratic: [r.drag_quad_x, r.drag_quad_y, r.drag_quad_z],
                    angular: [r.drag_ang_x, r.drag_ang_y, r.drag_ang_z],
                },
            }
        }
        p => {
            let mut a = p.airframe();
            a.plant.g = c.plant.g;
            a
        }
    }
}

/// The plant options described by the parameter values (docs/plant-options.md §12).
pub fn plant_options(r: &PlantOptionReals, c: &Choices) -> PlantOptions {
    PlantOptions {
        dynamics: Dynamics::from_i32(c.dynamics).unwrap_or(Dynamics::Paper),
        actuation: Actuation::from_i32(c.actuation).unwrap_or(Actuation::Direct),
        airframe: airframe(r, c),
        wind: WindParams {
            mean: [r.wind_mean_x, r.wind_mean_y, r.wind_mean_z],
            gust: GustParams {
                start_s: r.gust_start,
                duration_s: r.gust_duration,
                amplitude: [r.gust_amp_x, r.gust_amp_y, r.gust_amp_z],
            },
            turbulence: DrydenParams {
                sigma: [r.turb_sigma_u, r.turb_sigma_v, r.turb_sigma_w],
                length_m: [r.turb_length_u, r.turb_length_v, r.turb_length_w],
                airspeed_m_s: r.turb_airspeed,
                sample_s: r.turb_sample,
                seed: seed(c.turb_seed),
                form: DrydenForm::from_i32(c.turb_form).unwrap_or(DrydenForm::MilF8785c),
            },
        },
        sensors: SensorParams {
            sigma_pos: r.noise_pos,
            sigma_angle: r.noise_angle,
            sigma_vel: r.noise_vel,
            sigma_rate: r.noise_rate,
            bias: c.bias,
            delay: usize::try_from(c.sensor_delay).unwrap_or(0),
            seed: seed(c.sensor_seed),
        },
        ground: c.ground,
        max_step_s: c.max_step_s,
        initial_rotor_speeds: None,
    }
}

/// The [`Choices`] of a generated `Vars` that declares the plant options (QuadrotorPlant's and
/// QuadrotorClosedLoop's have the same field names but are different types), with `bias`.
macro_rules! choices_of {
    ($v:expr, $bias:expr) => {{
        let v = $v;
        $crate::fmus::plant_options::Choices {
            dynamics: v.dynamics,
            actuation: v.actuation,
            vehicle: v.vehicle,
            ground: v.ground,
            rotor_dir: [v.rotor1_dir, v.rotor2_dir, v.rotor3_dir, v.rotor4_dir],
            turb_form: v.turb_form,
            turb_seed: v.turb_seed,
            sensor_delay: v.sensor_delay,
            sensor_seed: v.sensor_seed,
            plant: quadrotor::dynamics::PlantParams {
                m_kg: v.m,
                l_m: v.l,
                ix: v.Ix,
                iy: v.Iy,
                iz: v.Iz,
                g: v.g,
                d: v.d,
            },
            max_step_s: v.max_step,
            bias: $bias,
        }
    }};
}
pub(crate) use choices_of;

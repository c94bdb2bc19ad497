//! Who flies a study run: the closed-loop FMU through the importer ([`FmuRunner`]), or the
//! plain Rust loop ([`DomainRunner`], `quadrotor::flight`), behind one interface.
//!
//! Both visit the samples k = 0..=round(t_end/T) of the loop of `quadrotor::flight` (the
//! closed-loop FMU is built on it) and feed each to a [`MetricsAcc`]: the true position error
//! p_d − p, U1 and whether the mixer saturated. A run stops at divergence (the error bound, or
//! a step the loop refuses).
#![forbid(unsafe_code)]

use std::path::PathBuf;

use quadrotor::control::{ControllerConfig, Method};
use quadrotor::dynamics::plant::{Actuation, Dynamics};
use quadrotor::dynamics::wind::DrydenForm;
use quadrotor::dynamics::State;
use quadrotor::flight::{Flight, FlightConfig};
use quadrotor::trajectory::Trajectory;
use quadrotor_fmu_host::{Fmu, FmuSlave, VarType};

use super::metrics::{MetricsAcc, RunMetrics};

/// Flies one study run.
pub trait Runner: Sync {
    /// A short name for the report ("closed-loop FMU", "plain Rust loop").
    fn name(&self) -> String;
    /// Fly `cfg` for 0 ≤ t ≤ t_end_s; set-up errors are `Err`, divergence is in the metrics.
    fn run(&self, cfg: &FlightConfig, t_end_s: f64) -> Result<RunMetrics, String>;
}

/// Number of samples k = 0..n−1 of a run, as `quadrotor::flight::fly` counts them.
pub fn n_samples(cfg: &FlightConfig, t_end_s: f64) -> u64 {
    (t_end_s / cfg.period_s).round() as u64 + 1
}

/// The plain Rust loop, `quadrotor::flight::Flight`.
pub struct DomainRunner;

impl Runner for DomainRunner {
    fn name(&self) -> String {
        "plain Rust loop (quadrotor::flight)".into()
    }

    fn run(&self, cfg: &FlightConfig, t_end_s: f64) -> Result<RunMetrics, String> {
        let n = n_samples(cfg, t_end_s);
        let mut flight = Flight::new(cfg.clone(), 0.0).map_err(|e| e.to_string())?;
        let mut acc = MetricsAcc::new(cfg.period_s, cfg.plant.actuation == Actuation::Rotors);
        for k in 0..n {
            let s = match flight.sample() {
                Ok(s) => s,
                Err(e) => {
                    acc.refused(k, &e.to_string());
                    break;
                }
            };
            let (p, r) = (&s.state, &s.reference);
            let e = [r.x[0] - p[0], r.y[0] - p[1], r.z[0] - p[2]];
            if !acc.push(k, e, s.output.u[0], s.rotors_saturated) || k + 1 == n {
                break;
            }
            if let Err(e) = flight.advance(&s, [0.0; 3]) {
                acc.refused(k, &e.to_string());
                break;
            }
        }
        Ok(acc.finish())
    }
}

/// One FMU parameter setting.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// The QuadrotorClosedLoop parameter settings that make the FMU fly `cfg`: method, control
/// period, the true vehicle (dynamics, actuation, airframe, rotors, drag, wind, sensors, floor,
/// sub-step), the controller's nominal model, and every gain and option of the controller
/// (docs/equations.md §8), each set explicitly, so that `profile` (left at paper) plays no
/// part. The study changes nothing else, so anything else must be at the FMU's default
/// (Table 3, start at rest): a config that departs there, or that the parameters cannot
/// express, is refused rather than flown wrongly.
pub fn fmu_parameters(cfg: &FlightConfig) -> Result<Vec<(String, ParamValue)>, String> {
    let c = &cfg.controller;
    let o = &c.options;
    if o.uses_sample_period() && o.sample_period_s != cfg.period_s {
        return Err(format!(
            "the controller's sample period {} s is not the control period {} s (the FMU's T)",
            c.options.sample_period_s, cfg.period_s
        ));
    }
    if cfg.trajectory != Trajectory::table3() || cfg.x0 != State::zeros() {
        return Err("the study's FMU runner flies Table 3 from rest only".into());
    }
    let p = &cfg.plant;
    if p.sensors.bias.iter().any(|b| *b != 0.0) || p.initial_rotor_speeds.is_some() {
        return Err("the study's FMU runner sets no sensor bias or initial rotor speeds".into());
    }
    let mut v: Vec<(String, ParamValue)> = Vec::new();
    let mut real = |n: &str, x: f64| v.push((n.to_string(), ParamValue::Real(x)));
    real("control_period", cfg.period_s);
    real("max_step", p.max_step_s);
    let a = &p.airframe.plant;
    for (n, x) in [("m", a.m_kg), ("l", a.l_m), ("Ix", a.ix), ("Iy", a.iy), ("Iz", a.iz), ("g", a.g), ("d", a.d)] {
        real(n, x);
    }
    let nm = &c.nominal;
    for (n, x) in [
        ("ctrl_m", nm.m_kg),
        ("ctrl_l", nm.l_m),
        ("ctrl_Ix", nm.ix),
        ("ctrl_Iy", nm.iy),
        ("ctrl_Iz", nm.iz),
        ("ctrl_g", nm.g),
        ("ctrl_d", nm.d),
    ] {
        real(n, x);
    }
    controller_parameters(c, &mut real)?;
    let r = &p.airframe.rotors;
    let mut dirs = Vec::new();
    for (i, rot) in r.geometry.rotors.iter().enumerate() {
        real(&format!("rotor{}_x", i + 1), rot.x_m);
        real(&format!("rotor{}_y", i + 1), rot.y_m);
        if rot.dir != 1.0 && rot.dir != -1.0 {
            return Err(format!("rotor {} spin {} is not ±1", i + 1, rot.dir));
        }
        dirs.push((format!("rotor{}_dir", i + 1), ParamValue::Integer(rot.dir as i32)));
    }
    for (n, x) in [
        ("k_thrust", r.geometry.k_thrust),
        ("k_torque", r.geometry.k_torque),
        ("tau_motor", r.tau_motor_s),
        ("w_min", r.w_min),
        ("w_max", r.w_max),
    ] {
        real(n, x);
    }
    let dr = &p.airframe.drag;
    for (i, ax) in ["x", "y", "z"].iter().enumerate() {
        real(&format!("drag_lin_{ax}"), dr.linear[i]);
        real(&format!("drag_quad_{ax}"), dr.quadratic[i]);
        real(&format!("drag_ang_{ax}"), dr.angular[i]);
        real(&format!("wind_mean_{ax}"), p.wind.mean[i]);
        real(&format!("gust_amp_{ax}"), p.wind.gust.amplitude[i]);
    }
    real("gust_start", p.wind.gust.start_s);
    real("gust_duration", p.wind.gust.duration_s);
    let tu = &p.wind.turbulence;
    for (i, ax) in ["u", "v", "w"].iter().enumerate() {
        real(&format!("turb_sigma_{ax}"), tu.sigma[i]);
        real(&format!("turb_length_{ax}"), tu.length_m[i]);
    }
    real("turb_airspeed", tu.airspeed_m_s);
    real("turb_sample", tu.sample_s);
    let s = &p.sensors;
    for (n, x) in [
        ("noise_pos", s.sigma_pos),
        ("noise_angle", s.sigma_angle),
        ("noise_vel", s.sigma_vel),
        ("noise_rate", s.sigma_rate),
    ] {
        real(n, x);
    }
    let int = |x: u64, what: &str| i32::try_from(x).map_err(|_| format!("{what} = {x} does not fit an FMI Integer"));
    let ints = [
        ("method", c.method.as_i32()),
        ("dynamics", if p.dynamics == Dynamics::Paper { 1 } else { 2 }),
        ("actuation", if p.actuation == Actuation::Direct { 1 } else { 2 }),
        ("vehicle", 1),
        ("turb_form", if tu.form == DrydenForm::MilF8785c { 1 } else { 2 }),
        ("turb_seed", int(tu.seed, "turb_seed")?),
        ("sensor_delay", int(s.delay as u64, "sensor_delay")?),
        ("sensor_seed", int(s.seed, "sensor_seed")?),
    ];
    // `vehicle` first: it selects the preset the explicit airframe values then override.
    let mut out: Vec<(String, ParamValue)> = vec![("vehicle".into(), ParamValue::Integer(1))];
    out.extend(ints.iter().filter(|(n, _)| *n != "vehicle").map(|(n, x)| (n.to_string(), ParamValue::Integer(*x))));
    out.push(("ground".into(), ParamValue::Boolean(p.ground)));
    let o = &c.options;
    for (n, b) in [
        ("anti_windup", o.anti_windup),
        ("per_second_tuning", o.per_second_tuning),
        ("any_heading", o.any_heading),
        ("wrap_yaw_error", o.wrap_yaw_error),
    ] {
        out.push((n.into(), ParamValue::Boolean(b)));
    }
    out.extend(v);
    out.extend(dirs);
    Ok(out)
}

/// The Real parameters of the controller's gains, tuning and options (docs/equations.md §8;
/// a limit of ±∞ is the parameter 0).
fn controller_parameters(c: &ControllerConfig, real: &mut impl FnMut(&str, f64)) -> Result<(), String> {
    let (s, t, o) = (&c.smc, &c.tuning, &c.options);
    for (n, x) in [
        ("beta_z", s.beta_z),
        ("beta_psi", s.beta_psi),
        ("beta_phi", s.beta_phi),
        ("beta_theta", s.beta_theta),
        ("eps_phi", s.eps_phi),
        ("eps_theta", s.eps_theta),
        ("c_z0", s.c_z0),
        ("eps_z0", s.eps_z0),
        ("c_psi0", s.c_psi0),
        ("eps_psi0", s.eps_psi0),
        ("c3", s.c3),
        ("c4", s.c4),
        ("c7", s.c7),
        ("c8", s.c8),
        ("k_pos", s.k_pos),
        ("k_vel", s.k_vel),
        ("alpha_z0", t.alpha_z0),
        ("alpha_psi0", t.alpha_psi0),
        ("k_inc", t.k_inc),
        ("k_dec", t.k_dec),
        ("alpha_max", t.alpha_max),
        ("eta", t.eta),
        ("c_min", t.c_min),
        ("c_max", t.c_max),
        ("eps_min", t.eps_min),
        ("eps_max", t.eps_max),
        ("thrust_floor", c.thrust_floor),
        ("k_iz", o.integral.k_iz),
        ("k_ixy", o.integral.k_ixy),
        ("alpha_z0_per_s", o.rate_tuning.alpha_z0_per_s),
        ("alpha_psi0_per_s", o.rate_tuning.alpha_psi0_per_s),
        ("inc_per_s", o.rate_tuning.inc_per_s),
        ("dec_per_s", o.rate_tuning.dec_per_s),
        ("momentum_tau", o.rate_tuning.momentum_tau_s),
        ("rate_filter_tau", o.rate_filter_tau_s),
    ] {
        real(n, x);
    }
    let l = &o.limits;
    let thrust_min = match l.thrust_min_n {
        x if x == f64::NEG_INFINITY => 0.0,
        x if x > 0.0 && x.is_finite() => x,
        x => return Err(format!("thrust_min_n = {x} N: the FMU takes a lower thrust limit > 0 or none")),
    };
    real("thrust_min", thrust_min);
    let upper = [
        ("thrust_max", l.thrust_max_n),
        ("tilt_max", l.tilt_max_rad),
        ("torque_max_x", l.torque_max_nm[0]),
        ("torque_max_y", l.torque_max_nm[1]),
        ("torque_max_z", l.torque_max_nm[2]),
    ];
    for (n, x) in upper {
        match x {
            x if x == f64::INFINITY => real(n, 0.0),
            x if x > 0.0 && x.is_finite() => real(n, x),
            x => return Err(format!("{n} = {x}: the FMU takes a limit > 0 or none")),
        }
    }
    Ok(())
}

/// The QuadrotorClosedLoop FMU through the importer: one instance per run, parameters set by
/// name ([`fmu_parameters`]), a communication step of one control period, outputs read at
/// every communication point.
pub struct FmuRunner {
    /// QuadrotorClosedLoop.fmu
    path: PathBuf,
}

thread_local! {
    /// The FMU unpacked once per thread (an unpacked FMU is not shared between threads), with
    /// the path it came from.
    static UNPACKED: std::cell::RefCell<Option<(PathBuf, Fmu)>> = const { std::cell::RefCell::new(None) };
}

impl FmuRunner {
    /// A runner of `path` (QuadrotorClosedLoop.fmu, only read); checks that it opens.
    pub fn open(path: PathBuf) -> Result<FmuRunner, String> {
        Fmu::open(&path).map_err(|e| e.to_string())?;
        Ok(FmuRunner { path })
    }

    /// A new instance, from this thread's unpacked copy.
    fn instantiate(&self, name: &str) -> Result<FmuSlave, String> {
        UNPACKED.with(|u| {
            let mut u = u.borrow_mut();
            if u.as_ref().is_none_or(|(p, _)| *p != self.path) {
                *u = Some((self.path.clone(), Fmu::open(&self.path).map_err(|e| e.to_string())?));
            }
            let (_, fmu) = u.as_ref().expect("just set");
            fmu.instantiate(name).map_err(|e| e.to_string())
        })
    }
}

/// Outputs read at each communication point.
const OUTPUTS: [&str; 7] = ["x", "y", "z", "x_d", "y_d", "z_d", "U1"];

impl Runner for FmuRunner {
    fn name(&self) -> String {
        format!("closed-loop FMU {}", self.path.display())
    }

    fn run(&self, cfg: &FlightConfig, t_end_s: f64) -> Result<RunMetrics, String> {
        let params = fmu_parameters(cfg)?;
        let name = format!("study_{}", std::process::id());
        let mut s = self.instantiate(&name)?;
        for (n, v) in &params {
            let ty = s.variable(n).map_err(|e| e.to_string())?.ty;
            let r = match (ty, v) {
                (VarType::Real, ParamValue::Real(x)) => s.set_real(n, *x),
                (VarType::Real, ParamValue::Integer(i)) => s.set_real(n, f64::from(*i)),
                (VarType::Integer | VarType::Enumeration, ParamValue::Integer(i)) => s.set_integer(n, *i),
                (VarType::Integer | VarType::Enumeration, ParamValue::Boolean(b)) => s.set_integer(n, i32::from(*b)),
                (VarType::Boolean, ParamValue::Boolean(b)) => s.set_boolean(n, *b),
                (VarType::Boolean, ParamValue::Integer(i)) => s.set_boolean(n, *i != 0),
                (ty, v) => return Err(format!("parameter {n}: cannot set {v:?} on a {ty:?} variable")),
            };
            r.map_err(|e| format!("setting {n} = {v:?}: {e}"))?;
        }
        let rotors = cfg.plant.actuation == Actuation::Rotors;
        let mut outputs: Vec<&str> = OUTPUTS.to_vec();
        if rotors {
            outputs.push("rotors_saturated");
        }
        let refs = s.real_refs(&outputs).map_err(|e| e.to_string())?;
        let n = n_samples(cfg, t_end_s);
        let h = cfg.period_s;
        s.initialize(0.0, Some((n - 1) as f64 * h)).map_err(|e| e.to_string())?;
        let mut row = vec![0.0; outputs.len()];
        let mut acc = MetricsAcc::new(h, rotors);
        for k in 0..n {
            if let Err(e) = s.get_reals(&refs, &mut row) {
                acc.refused(k, &e.to_string());
                break;
            }
            let e = [row[3] - row[0], row[4] - row[1], row[5] - row[2]];
            let sat = rotors && row[7] > 0.5;
            if !acc.push(k, e, row[6], sat) || k + 1 == n {
                break;
            }
            if let Err(e) = s.do_step(k as f64 * h, h) {
                acc.refused(k, &e.to_string());
                break;
            }
        }
        let _ = s.terminate();
        Ok(acc.finish())
    }
}

/// The methods in report order.
pub const METHODS: [Method; 3] = [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::conditions::CONDITIONS;

    /// The combined condition sets every plant option by name, each once, with the values of
    /// the config; a config the mapping cannot express is refused.
    #[test]
    fn fmu_parameters_name_every_option_once() {
        let cfg = CONDITIONS.iter().find(|c| c.name == "combined").unwrap().config(0, Method::StandardBp);
        let p = fmu_parameters(&cfg).unwrap();
        let mut names: Vec<&str> = p.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names[0], "vehicle");
        let get = |n: &str| p.iter().find(|(m, _)| m == n).map(|(_, v)| v.clone()).unwrap();
        assert_eq!(get("method"), ParamValue::Integer(2));
        assert_eq!(get("dynamics"), ParamValue::Integer(2));
        assert_eq!(get("actuation"), ParamValue::Integer(2));
        assert_eq!(get("control_period"), ParamValue::Real(2e-3));
        assert_eq!(get("sensor_delay"), ParamValue::Integer(1));
        assert_eq!(get("tau_motor"), ParamValue::Real(0.03));
        assert_eq!(get("m"), ParamValue::Real(cfg.plant.airframe.plant.m_kg));
        assert_eq!(get("ctrl_m"), ParamValue::Real(1.1));
        assert_eq!(get("ctrl_Ix"), ParamValue::Real(0.02));
        assert_eq!(get("turb_seed"), ParamValue::Integer(cfg.plant.wind.turbulence.seed as i32));
        assert_eq!(get("ground"), ParamValue::Boolean(false));
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "a name set twice");
        // ... plus the controller's 16 gains, 10 tuning values, thrust_floor, 14 Real and 4
        // Boolean options.
        assert_eq!(n, 1 + 7 + 1 + 2 + 14 + 12 + 5 + 15 + 2 + 8 + 4 + 16 + 10 + 1 + 14 + 4);
        assert_eq!(get("thrust_max"), ParamValue::Real(0.0));
        assert_eq!(get("anti_windup"), ParamValue::Boolean(false));
        let mut dep = cfg.clone();
        dep.controller = ControllerConfig::deployable(dep.controller.nominal, dep.period_s);
        let q = fmu_parameters(&dep).unwrap();
        let get = |n: &str| q.iter().find(|(m, _)| m == n).map(|(_, v)| v.clone()).unwrap();
        assert_eq!(get("thrust_max"), ParamValue::Real(dep.controller.options.limits.thrust_max_n));
        assert_eq!(get("k_iz"), ParamValue::Real(4.0));
        assert_eq!(get("beta_z"), ParamValue::Real(5.0));
        assert_eq!(get("any_heading"), ParamValue::Boolean(true));
        let mut bad = cfg.clone();
        bad.controller.options.limits.thrust_min_n = -1.0;
        assert!(fmu_parameters(&bad).is_err());
        let mut bad = cfg.clone();
        bad.controller.options.sample_period_s = 1e-3;
        bad.controller.options.per_second_tuning = true;
        assert!(fmu_parameters(&bad).is_err());
        let mut bad = cfg;
        bad.plant.sensors.seed = u64::MAX;
        assert!(fmu_parameters(&bad).is_err());
    }
}

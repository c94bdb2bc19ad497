//! The controller options beyond the paper (docs/equations.md §8) as FMU parameters, the same
//! names in SmcBpController and QuadrotorClosedLoop, and the `profile` rule of
//! docs/equations.md §8.10: under `profile = deployable` every controller parameter takes the
//! value of [`ControllerConfig::deployable`] for the nominal vehicle, except those the host set
//! (since instantiation or reset), which keep their own value. Under `profile = paper` every
//! parameter is its own value (the start values are the paper's).
#![forbid(unsafe_code)]

use super::TuningVrs;
use crate::generated::groups::ControllerGainReals;
use fmi2_slave::model::{ParamError, VarStore};
use quadrotor::control::{
    ControlOptions, ControllerConfig, IntegralGains, Limits, Method, RateTuning, SmcParams, TuningParams,
};

/// The Enumeration parameter `profile`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// The paper: every parameter its own value (the default).
    Paper = 1,
    /// [`ControllerConfig::deployable`] for each parameter the host did not set.
    Deployable = 2,
}

impl Profile {
    /// Within the enumeration's items (checked when set); anything else is the paper.
    pub fn from_i32(v: i32) -> Profile {
        if v == 2 {
            Profile::Deployable
        } else {
            Profile::Paper
        }
    }
}

/// The `method` parameter: 1..=4 (4 = SE(3), docs/equations.md §8.8).
pub fn method(v: i32) -> Method {
    // Within the enumeration's items (checked when set).
    Method::from_value(v).unwrap_or_default()
}

/// The values of the option parameters, as the host gave them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionParams {
    /// `thrust_min`, `thrust_max`, `tilt_max`, `torque_max_x/y/z`: 0 = no limit
    pub thrust_min: f64,
    pub thrust_max: f64,
    pub tilt_max: f64,
    pub torque_max: [f64; 3],
    pub anti_windup: bool,
    pub k_iz: f64,
    pub k_ixy: f64,
    pub per_second_tuning: bool,
    /// `alpha_z0_per_s`, `alpha_psi0_per_s`, `inc_per_s`, `dec_per_s`, `momentum_tau`
    pub rate_tuning: RateTuning,
    pub any_heading: bool,
    pub wrap_yaw_error: bool,
    pub rate_filter_tau: f64,
}

/// A limit parameter: 0 means none.
fn limit(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        f64::INFINITY
    }
}

impl OptionParams {
    /// The options these values describe at the sample period `t_s`.
    pub fn options(&self, t_s: f64) -> ControlOptions {
        ControlOptions {
            sample_period_s: t_s,
            limits: Limits {
                thrust_min_n: if self.thrust_min > 0.0 { self.thrust_min } else { f64::NEG_INFINITY },
                thrust_max_n: limit(self.thrust_max),
                tilt_max_rad: limit(self.tilt_max),
                torque_max_nm: self.torque_max.map(limit),
            },
            anti_windup: self.anti_windup,
            integral: IntegralGains { k_iz: self.k_iz, k_ixy: self.k_ixy },
            per_second_tuning: self.per_second_tuning,
            rate_tuning: self.rate_tuning,
            any_heading: self.any_heading,
            wrap_yaw_error: self.wrap_yaw_error,
            rate_filter_tau_s: self.rate_filter_tau,
        }
    }
}

/// The gains of both FMUs' shared group `gains` (docs/equations.md §3–§5): the Table 2 gains
/// and start gains, the tuning constants and bounds, and the thrust floor.
pub fn gains(g: &ControllerGainReals) -> (SmcParams, TuningParams, f64) {
    let smc = SmcParams {
        beta_z: g.beta_z,
        beta_psi: g.beta_psi,
        beta_phi: g.beta_phi,
        beta_theta: g.beta_theta,
        eps_phi: g.eps_phi,
        eps_theta: g.eps_theta,
        c_z0: g.c_z0,
        eps_z0: g.eps_z0,
        c_psi0: g.c_psi0,
        eps_psi0: g.eps_psi0,
        c3: g.c3,
        c4: g.c4,
        c7: g.c7,
        c8: g.c8,
        k_pos: g.k_pos,
        k_vel: g.k_vel,
    };
    let tuning = TuningParams {
        alpha_z0: g.alpha_z0,
        alpha_psi0: g.alpha_psi0,
        k_inc: g.k_inc,
        k_dec: g.k_dec,
        alpha_max: g.alpha_max,
        eta: g.eta,
        c_min: g.c_min,
        c_max: g.c_max,
        eps_min: g.eps_min,
        eps_max: g.eps_max,
    };
    (smc, tuning, g.thrust_floor)
}

/// Whether the host set the variable called `name` (since instantiation or reset).
fn set_by_host<V: VarStore>(v: &V, name: &str) -> bool {
    V::variables().iter().find(|i| i.name == name).is_some_and(|i| v.set_by_host().contains(i.vr))
}

/// The controller parameters the profile gives defaults to, by name, with the field each one
/// sets (docs/equations.md §8.10). The nominal model, `method` and the boundary are not among
/// them: they describe the vehicle and the wiring, and keep their own values.
macro_rules! profile_fields {
    ($m:ident) => {
        $m! {
            "beta_z" => smc.beta_z, "beta_psi" => smc.beta_psi, "beta_phi" => smc.beta_phi,
            "beta_theta" => smc.beta_theta, "eps_phi" => smc.eps_phi, "eps_theta" => smc.eps_theta,
            "c_z0" => smc.c_z0, "eps_z0" => smc.eps_z0, "c_psi0" => smc.c_psi0, "eps_psi0" => smc.eps_psi0,
            "c3" => smc.c3, "c4" => smc.c4, "c7" => smc.c7, "c8" => smc.c8,
            "k_pos" => smc.k_pos, "k_vel" => smc.k_vel,
            "alpha_z0" => tuning.alpha_z0, "alpha_psi0" => tuning.alpha_psi0, "k_inc" => tuning.k_inc,
            "k_dec" => tuning.k_dec, "alpha_max" => tuning.alpha_max, "eta" => tuning.eta,
            "c_min" => tuning.c_min, "c_max" => tuning.c_max, "eps_min" => tuning.eps_min,
            "eps_max" => tuning.eps_max, "thrust_floor" => thrust_floor,
            "thrust_min" => options.limits.thrust_min_n, "thrust_max" => options.limits.thrust_max_n,
            "tilt_max" => options.limits.tilt_max_rad, "anti_windup" => options.anti_windup,
            "k_iz" => options.integral.k_iz, "k_ixy" => options.integral.k_ixy,
            "per_second_tuning" => options.per_second_tuning,
            "alpha_z0_per_s" => options.rate_tuning.alpha_z0_per_s,
            "alpha_psi0_per_s" => options.rate_tuning.alpha_psi0_per_s,
            "inc_per_s" => options.rate_tuning.inc_per_s, "dec_per_s" => options.rate_tuning.dec_per_s,
            "momentum_tau" => options.rate_tuning.momentum_tau_s,
            "any_heading" => options.any_heading, "wrap_yaw_error" => options.wrap_yaw_error,
            "rate_filter_tau" => options.rate_filter_tau_s,
        }
    };
}

/// Names of the parameters the profile gives defaults to (the torque limits included).
pub const PROFILE_PARAMETERS: &[&str] = {
    macro_rules! names {
        ($($name:literal => $($f:ident).+),* $(,)?) => {
            &[$($name,)* "torque_max_x", "torque_max_y", "torque_max_z"]
        };
    }
    profile_fields!(names)
};

/// The configuration the parameter values `given` describe under `profile`: `given` itself
/// (paper), or [`ControllerConfig::deployable`] for `given.nominal` at `given`'s sample period
/// with every parameter the host set in `v` taken from `given` (docs/equations.md §8.10).
pub fn resolve<V: VarStore>(v: &V, given: ControllerConfig, profile: Profile) -> ControllerConfig {
    if profile == Profile::Paper {
        return given;
    }
    let mut c = ControllerConfig {
        method: given.method,
        ..ControllerConfig::deployable(given.nominal, given.options.sample_period_s)
    };
    macro_rules! keep {
        ($($name:literal => $($f:ident).+),* $(,)?) => {
            $(if set_by_host(v, $name) {
                c.$($f).+ = given.$($f).+;
            })*
        };
    }
    profile_fields!(keep);
    for (i, name) in ["torque_max_x", "torque_max_y", "torque_max_z"].into_iter().enumerate() {
        if set_by_host(v, name) {
            c.options.limits.torque_max_nm[i] = given.options.limits.torque_max_nm[i];
        }
    }
    c
}

/// The rules between the controller parameters, on the values in effect: the tuning rules
/// ([`crate::fmus::check_tuning`]; under `profile = deployable` the message names the values
/// in effect, since a parameter not set is the profile's, not the value the host sees) and a
/// thrust range that is not empty.
pub(crate) fn check_rules(c: &ControllerConfig, vrs: &TuningVrs, profile: Profile) -> Result<(), ParamError> {
    super::check_tuning(c, vrs).map_err(|e| in_effect(e, c, profile))?;
    let l = &c.options.limits;
    if l.thrust_min_n >= l.thrust_max_n {
        return Err(ParamError::new(
            &[vrs.thrust_min, vrs.thrust_max],
            format!(
                "thrust_min must be below thrust_max (in effect {} N and {} N; under profile = deployable \
                 one not set is 0.2 m g or 1.8 m g)",
                l.thrust_min_n, l.thrust_max_n
            ),
        ));
    }
    Ok(())
}

/// `e` with the tuning values in effect named, under `profile = deployable`.
fn in_effect(mut e: ParamError, c: &ControllerConfig, profile: Profile) -> ParamError {
    if profile == Profile::Deployable {
        let (s, t) = (&c.smc, &c.tuning);
        e.rule = format!(
            "{} (under profile = deployable, in effect: c_z0 = {}, c_psi0 = {}, eps_z0 = {}, eps_psi0 = {}, \
             c_min = {}, c_max = {}, eps_min = {}, eps_max = {})",
            e.rule, s.c_z0, s.c_psi0, s.eps_z0, s.eps_psi0, t.c_min, t.c_max, t.eps_min, t.eps_max
        );
    }
    e
}

/// The [`OptionParams`] of a generated `Vars` that declares the option parameters
/// (SmcBpController's and QuadrotorClosedLoop's have the same field names but are different
/// types).
macro_rules! option_params_of {
    ($v:expr) => {{
        let v = $v;
        $crate::fmus::control_options::OptionParams {
            thrust_min: v.thrust_min,
            thrust_max: v.thrust_max,
            tilt_max: v.tilt_max,
            torque_max: [v.torque_max_x, v.torque_max_y, v.torque_max_z],
            anti_windup: v.anti_windup,
            k_iz: v.k_iz,
            k_ixy: v.k_ixy,
            per_second_tuning: v.per_second_tuning,
            rate_tuning: quadrotor::control::RateTuning {
                alpha_z0_per_s: v.alpha_z0_per_s,
                alpha_psi0_per_s: v.alpha_psi0_per_s,
                inc_per_s: v.inc_per_s,
                dec_per_s: v.dec_per_s,
                momentum_tau_s: v.momentum_tau,
            },
            any_heading: v.any_heading,
            wrap_yaw_error: v.wrap_yaw_error,
            rate_filter_tau: v.rate_filter_tau,
        }
    }};
}
pub(crate) use option_params_of;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generated::{quadrotor_closed_loop, smc_bp_controller};

    /// Every parameter the profile names is declared, as a parameter, by both FMUs.
    #[test]
    fn the_profile_names_parameters_of_both_fmus() {
        for name in PROFILE_PARAMETERS {
            for vars in [&smc_bp_controller::VARIABLES[..], &quadrotor_closed_loop::VARIABLES[..]] {
                let v = vars.iter().find(|v| v.name == *name);
                assert!(
                    v.is_some_and(|v| v.causality == fmi2_slave::model::Causality::Parameter),
                    "{name} is not a parameter"
                );
            }
        }
    }

    /// The defaults of the per-second rates are the paper's, bit for bit.
    #[test]
    fn the_default_rates_are_the_papers() {
        let v = smc_bp_controller::Vars::default();
        assert_eq!(crate::fmus::controller::option_params(&v).rate_tuning, RateTuning::paper());
        assert_eq!(crate::fmus::controller::config(&v), ControllerConfig::default());
    }
}

//! Controller configuration: method, nominal model (Table 1), SMC gains (Table 2), tuning
//! parameters and bounds (docs/equations.md §4, §5). The limits of each value are declared
//! where the values come from: the FMUs' modelDescription (`min`/`max`, checked by the FMI
//! runtime) and, for the rules that relate several values, the FMU adapters.
#![forbid(unsafe_code)]

use crate::dynamics::PlantParams;

/// Which controller (the Enumeration parameter `method`, docs/equations.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[repr(i32)]
pub enum Method {
    /// 2-SMC baseline: fixed gains, φ_d = θ_d = 0 (docs/equations.md §7 item 13).
    TwoSmc = 1,
    /// Standard BP tuning (Eq 15), φ_d = θ_d = 0.
    StandardBp = 2,
    /// Proposed: improved BP tuning (Eq 18–20) and desired angles of Eq 6–7 (the default).
    #[default]
    ImprovedBp = 3,
    /// Not part of the paper: the geometric SE(3) tracking controller of Lee, Leok and
    /// McClamroch ([`crate::control::se3`], docs/equations.md §8.8), same inputs and outputs,
    /// no tuning.
    Se3 = 4,
}

impl Method {
    /// Every method, in value order.
    pub const ALL: [Method; 4] = [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp, Method::Se3];

    /// From the paper's method values 1, 2, 3. Method 4 ([`Method::Se3`]) is not the paper's:
    /// see [`Method::from_value`], which the FMUs' `method` enumeration (items 1–4) uses.
    pub fn from_i32(v: i32) -> Option<Method> {
        match v {
            1 => Some(Method::TwoSmc),
            2 => Some(Method::StandardBp),
            3 => Some(Method::ImprovedBp),
            _ => None,
        }
    }

    /// From any method value 1 ..= 4 (method 4 included).
    pub fn from_value(v: i32) -> Option<Method> {
        match v {
            4 => Some(Method::Se3),
            _ => Method::from_i32(v),
        }
    }

    /// The FMI enumeration value.
    pub fn as_i32(self) -> i32 {
        self as i32
    }

    /// Short name as used in the FMI enumeration items.
    pub fn name(self) -> &'static str {
        match self {
            Method::TwoSmc => "two_smc",
            Method::StandardBp => "standard_bp",
            Method::ImprovedBp => "improved_bp",
            Method::Se3 => "se3",
        }
    }

    /// Whether the method uses the desired roll/pitch of Eq 6–7.
    pub fn uses_desired_angles(self) -> bool {
        self == Method::ImprovedBp
    }

    /// Whether the method tunes its gains online (standard and improved BP).
    pub fn tunes(self) -> bool {
        matches!(self, Method::StandardBp | Method::ImprovedBp)
    }
}

/// The controller's own model of the vehicle (may differ from the plant's). Same fields as
/// [`PlantParams`]: m \[kg\], l \[m\], Ix, Iy, Iz [kg·m²], g [m/s²], d \[m\].
pub type NominalParams = PlantParams;

/// Sliding-mode gains (paper Table 2) and the start values of the tuned gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcParams {
    /// β_z [1/s], β_ψ [1/s], β_φ, β_θ [1/s]: linear reaching-law gains
    pub beta_z: f64,
    pub beta_psi: f64,
    pub beta_phi: f64,
    pub beta_theta: f64,
    /// ε_φ, ε_θ: tanh reaching-law gains of the roll/pitch manifolds
    pub eps_phi: f64,
    pub eps_theta: f64,
    /// start values of the tuned gains c_z [1/s], ε_z [m/s²], c_ψ [1/s], ε_ψ [rad/s²]
    pub c_z0: f64,
    pub eps_z0: f64,
    pub c_psi0: f64,
    pub eps_psi0: f64,
    /// roll/pitch manifold coefficients c3 = c7 [1/s] and c4 = c8 [-] (Eq 10, Table 2)
    pub c3: f64,
    pub c4: f64,
    pub c7: f64,
    pub c8: f64,
    /// numerators of c1 = −k_pos·m/(T cosψ), c5 = k_pos·m/(T cosφ cosψ) and
    /// c2 = −k_vel·m/(T cosψ), c6 = k_vel·m/(T cosφ cosψ) (Eq 10, Table 2: 6 and 11)
    pub k_pos: f64,
    pub k_vel: f64,
}

impl SmcParams {
    /// Paper Table 2.
    pub const TABLE2: SmcParams = SmcParams {
        beta_z: 0.3,
        beta_psi: 2.0,
        beta_phi: 5.0,
        beta_theta: 5.0,
        eps_phi: 0.5,
        eps_theta: 0.5,
        c_z0: 0.1,
        eps_z0: 0.1,
        c_psi0: 0.1,
        eps_psi0: 0.1,
        c3: 6.0,
        c4: 1.0,
        c7: 6.0,
        c8: 1.0,
        k_pos: 6.0,
        k_vel: 11.0,
    };
}

impl Default for SmcParams {
    fn default() -> Self {
        Self::TABLE2
    }
}

/// Online-tuning parameters (docs/equations.md §5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TuningParams {
    /// base learning rates α_z0, α_ψ0
    pub alpha_z0: f64,
    pub alpha_psi0: f64,
    /// learning-rate factors of Eq 18 when E falls (k_inc ≥ 1) or rises (0 < k_dec < 1)
    pub k_inc: f64,
    pub k_dec: f64,
    /// α is clipped to [α0, alpha_max·α0] (docs/equations.md §7 item 9)
    pub alpha_max: f64,
    /// momentum factor η ∈ [0, 1) (Eq 19–20, docs/equations.md §7 item 10)
    pub eta: f64,
    /// projection bounds (docs/equations.md §7 item 11): c ∈ [c_min, c_max],
    /// ε ∈ [eps_min, eps_max]
    pub c_min: f64,
    pub c_max: f64,
    pub eps_min: f64,
    pub eps_max: f64,
}

impl TuningParams {
    /// The defaults of docs/equations.md §5.
    pub const DEFAULT: TuningParams = TuningParams {
        alpha_z0: 0.01,
        alpha_psi0: 0.1,
        k_inc: 1.1,
        k_dec: 0.9,
        alpha_max: 10.0,
        eta: 0.5,
        c_min: 0.05,
        c_max: 10.0,
        eps_min: 0.0,
        eps_max: 10.0,
    };
}

impl Default for TuningParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Default thrust floor of docs/equations.md §4 and §7 item 6 (fraction of m g).
pub const THRUST_FLOOR_DEFAULT: f64 = 0.5;

/// The paper's sample period T_ref = 1 ms \[s\]: the period its per-sample tuning constants
/// were chosen at (docs/equations.md §6).
pub const PAPER_SAMPLE_PERIOD_S: f64 = 1e-3;

/// Limits of docs/equations.md §8.5. Every limit is off at its default (±∞).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// U1 ∈ [thrust_min_n, thrust_max_n] \[N\]
    pub thrust_min_n: f64,
    pub thrust_max_n: f64,
    /// |φ_c|, |θ_c| ≤ tilt_max_rad \[rad\]: the commanded roll and pitch (the desired angles
    /// plus the x/y channels' position terms), docs/equations.md §8.5
    pub tilt_max_rad: f64,
    /// |l·U2| ≤ τ_x, |l·U3| ≤ τ_y, |d·U4| ≤ τ_z [N·m]
    pub torque_max_nm: [f64; 3],
}

impl Limits {
    /// No limit.
    pub const NONE: Limits = Limits {
        thrust_min_n: f64::NEG_INFINITY,
        thrust_max_n: f64::INFINITY,
        tilt_max_rad: f64::INFINITY,
        torque_max_nm: [f64::INFINITY; 3],
    };
}

impl Default for Limits {
    fn default() -> Self {
        Limits::NONE
    }
}

/// Learning rates and momentum per second (docs/equations.md §8.7), the per-sample values of
/// the tuning at the sample period T being
/// α0 = α0_per_s·T, k_inc = exp(inc_per_s·T), k_dec = exp(dec_per_s·T), η = exp(−T/τ_η).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateTuning {
    /// α_z0, α_ψ0 per second (the gain moves at −α0_per_s·g per second)
    pub alpha_z0_per_s: f64,
    pub alpha_psi0_per_s: f64,
    /// ln k_inc and ln k_dec per second \[1/s\] (≥ 0 and < 0)
    pub inc_per_s: f64,
    pub dec_per_s: f64,
    /// momentum time constant τ_η \[s\] (0: no momentum)
    pub momentum_tau_s: f64,
}

impl RateTuning {
    /// The per-second values equal to the per-sample `t` at the sample period `t_ref_s`:
    /// α0_per_s = α0/T_ref, inc_per_s = ln k_inc/T_ref, dec_per_s = ln k_dec/T_ref,
    /// τ_η = −T_ref/ln η (0 for η = 0).
    pub fn from_per_sample(t: &TuningParams, t_ref_s: f64) -> RateTuning {
        RateTuning {
            alpha_z0_per_s: t.alpha_z0 / t_ref_s,
            alpha_psi0_per_s: t.alpha_psi0 / t_ref_s,
            inc_per_s: crate::fmath::ln(t.k_inc) / t_ref_s,
            dec_per_s: crate::fmath::ln(t.k_dec) / t_ref_s,
            momentum_tau_s: if t.eta > 0.0 { -t_ref_s / crate::fmath::ln(t.eta) } else { 0.0 },
        }
    }

    /// The paper's constants (docs/equations.md §5) per second, from T_ref = 1 ms: α_z0 = 10/s,
    /// α_ψ0 = 100/s, ln 1.1/ms, ln 0.9/ms, τ_η = 1 ms/ln 2 ≈ 1.44 ms.
    pub fn paper() -> RateTuning {
        RateTuning::from_per_sample(&TuningParams::DEFAULT, PAPER_SAMPLE_PERIOD_S)
    }

    /// The per-sample tuning constants at sample period `t_s`: `base` with α0, k_inc, k_dec
    /// and η replaced (the bounds and alpha_max kept).
    pub fn per_sample(&self, base: &TuningParams, t_s: f64) -> TuningParams {
        TuningParams {
            alpha_z0: self.alpha_z0_per_s * t_s,
            alpha_psi0: self.alpha_psi0_per_s * t_s,
            k_inc: crate::fmath::exp(self.inc_per_s * t_s),
            k_dec: crate::fmath::exp(self.dec_per_s * t_s),
            eta: if self.momentum_tau_s > 0.0 { crate::fmath::exp(-t_s / self.momentum_tau_s) } else { 0.0 },
            ..*base
        }
    }
}

/// Integral action of docs/equations.md §8.4 (0 = off).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct IntegralGains {
    /// k_iz \[1/s²\]: s_z = c_z e_z + ė_z + k_iz ∫e_z
    pub k_iz: f64,
    /// k_ixy \[1/s\]: the x/y position terms act on e + k_ixy ∫e
    pub k_ixy: f64,
}

/// The options of issue 15 that go beyond the paper (docs/equations.md §8). The default is
/// the paper: every option off, and then the controller is the paper's bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOptions {
    /// The controller's sample period T \[s\] (the FMUs set it from their step). Used by the
    /// per-second tuning, the integrators and the rate filter; unused with all of those off.
    pub sample_period_s: f64,
    /// §8.5: thrust, tilt and torque limits.
    pub limits: Limits,
    /// §8.6: freeze the tuning and the integrators of a channel while its output is limited.
    pub anti_windup: bool,
    /// §8.4: integral action on z and x/y.
    pub integral: IntegralGains,
    /// §8.7: read the tuning's learning rates and momentum per second from `rate_tuning`.
    pub per_second_tuning: bool,
    pub rate_tuning: RateTuning,
    /// §8.3: the x/y channels in the yaw frame, valid at every heading (no division by cos ψ).
    pub any_heading: bool,
    /// §8.2: the yaw error taken on the circle, wrapped to (−π, π].
    pub wrap_yaw_error: bool,
    /// §8.1: time constant τ \[s\] of a first-order low-pass on φ̇, θ̇, ψ̇ (0 = off).
    pub rate_filter_tau_s: f64,
}

impl Default for ControlOptions {
    fn default() -> Self {
        ControlOptions {
            sample_period_s: PAPER_SAMPLE_PERIOD_S,
            limits: Limits::NONE,
            anti_windup: false,
            integral: IntegralGains::default(),
            per_second_tuning: false,
            rate_tuning: RateTuning::paper(),
            any_heading: false,
            wrap_yaw_error: false,
            rate_filter_tau_s: 0.0,
        }
    }
}

impl ControlOptions {
    /// True when every option is off (the paper's controller).
    pub fn is_paper(&self) -> bool {
        let d = ControlOptions::default();
        ControlOptions { sample_period_s: d.sample_period_s, rate_tuning: d.rate_tuning, ..*self } == d
    }

    /// True when an option uses the sample period T (per-second tuning §8.7, integral action
    /// §8.4, the rate filter §8.1): then T must be the loop's actual period.
    pub fn uses_sample_period(&self) -> bool {
        self.per_second_tuning
            || self.integral.k_iz != 0.0
            || self.integral.k_ixy != 0.0
            || self.rate_filter_tau_s > 0.0
    }
}

/// The starting gains of [`ControllerConfig::deployable`] (docs/equations.md §8.10 says how
/// they were chosen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeployableGains {
    pub beta_z: f64,
    pub beta_psi: f64,
    pub beta_att: f64,
    pub eps_att: f64,
    pub c_z0: f64,
    pub eps_z0: f64,
    pub c_psi0: f64,
    pub eps_psi0: f64,
    pub c_att: f64,
    pub k_pos: f64,
    pub k_vel: f64,
    pub c_max: f64,
    pub eps_max: f64,
    pub k_iz: f64,
    pub k_ixy: f64,
    pub rate_filter_tau_s: f64,
}

/// The values [`ControllerConfig::deployable`] uses.
pub const DEPLOYABLE: DeployableGains = DeployableGains {
    beta_z: 5.0,
    beta_psi: 5.0,
    beta_att: 20.0,
    eps_att: 0.5,
    c_z0: 4.0,
    eps_z0: 0.5,
    c_psi0: 2.0,
    eps_psi0: 0.5,
    c_att: 12.0,
    k_pos: 192.0,
    k_vel: 76.8,
    c_max: 6.0,
    eps_max: 3.0,
    k_iz: 4.0,
    k_ixy: 1.0,
    rate_filter_tau_s: 0.005,
};

/// Complete controller configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    pub method: Method,
    pub nominal: NominalParams,
    pub smc: SmcParams,
    pub tuning: TuningParams,
    /// T = max(U1, thrust_floor·m·g) in c1, c2, c5, c6 (docs/equations.md §4),
    /// thrust_floor ∈ (0, 1]
    pub thrust_floor: f64,
    /// Departures beyond the paper (docs/equations.md §8); the default turns all off.
    pub options: ControlOptions,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        ControllerConfig {
            method: Method::ImprovedBp,
            nominal: PlantParams::TABLE1,
            smc: SmcParams::TABLE2,
            tuning: TuningParams::DEFAULT,
            thrust_floor: THRUST_FLOOR_DEFAULT,
            options: ControlOptions::default(),
        }
    }
}

impl ControllerConfig {
    /// Paper configuration for `method` (every option off).
    pub fn paper(method: Method) -> Self {
        ControllerConfig { method, ..Default::default() }
    }

    /// Every option on, with starting gains for a realistic vehicle (docs/equations.md §8.10):
    /// the proposed method (improved BP, desired angles), the yaw-frame x/y channels, the
    /// wrapped yaw error, integral action on z and x/y with anti-windup, per-second tuning at
    /// `sample_period_s`, a rate filter, and limits scaled by the nominal mass and inertia.
    ///
    /// The law's gains are accelerations per unit error (it multiplies by m and the inertia
    /// itself), so they carry over between vehicles; what scales with `nominal` are the limits:
    /// thrust [0.2, 1.8]·m g, tilt 0.5 rad, torques Ix·20, Iy·20 [rad/s²], Iz·3 [rad/s²].
    pub fn deployable(nominal: NominalParams, sample_period_s: f64) -> ControllerConfig {
        let (m, g) = (nominal.m_kg, nominal.g);
        let smc = SmcParams {
            beta_z: DEPLOYABLE.beta_z,
            beta_psi: DEPLOYABLE.beta_psi,
            beta_phi: DEPLOYABLE.beta_att,
            beta_theta: DEPLOYABLE.beta_att,
            eps_phi: DEPLOYABLE.eps_att,
            eps_theta: DEPLOYABLE.eps_att,
            c_z0: DEPLOYABLE.c_z0,
            eps_z0: DEPLOYABLE.eps_z0,
            c_psi0: DEPLOYABLE.c_psi0,
            eps_psi0: DEPLOYABLE.eps_psi0,
            c3: DEPLOYABLE.c_att,
            c4: 1.0,
            c7: DEPLOYABLE.c_att,
            c8: 1.0,
            k_pos: DEPLOYABLE.k_pos,
            k_vel: DEPLOYABLE.k_vel,
        };
        let tuning = TuningParams { c_max: DEPLOYABLE.c_max, eps_max: DEPLOYABLE.eps_max, ..TuningParams::DEFAULT };
        let options = ControlOptions {
            sample_period_s,
            limits: Limits {
                thrust_min_n: 0.2 * m * g,
                thrust_max_n: 1.8 * m * g,
                tilt_max_rad: 0.5,
                torque_max_nm: [20.0 * nominal.ix, 20.0 * nominal.iy, 3.0 * nominal.iz],
            },
            anti_windup: true,
            integral: IntegralGains { k_iz: DEPLOYABLE.k_iz, k_ixy: DEPLOYABLE.k_ixy },
            per_second_tuning: true,
            rate_tuning: RateTuning::paper(),
            any_heading: true,
            wrap_yaw_error: true,
            rate_filter_tau_s: DEPLOYABLE.rate_filter_tau_s,
        };
        ControllerConfig {
            method: Method::ImprovedBp,
            nominal,
            smc,
            tuning,
            thrust_floor: THRUST_FLOOR_DEFAULT,
            options,
        }
    }

    /// The per-sample tuning constants the tuner uses: `tuning` itself, or with the per-second
    /// option those of `options.rate_tuning` at `options.sample_period_s` (§8.7).
    pub fn per_sample_tuning(&self) -> TuningParams {
        if self.options.per_second_tuning {
            self.options.rate_tuning.per_sample(&self.tuning, self.options.sample_period_s)
        } else {
            self.tuning
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_tables_1_and_2_and_valid() {
        let c = ControllerConfig::default();
        assert_eq!(c.method, Method::ImprovedBp);
        assert_eq!(c.nominal, PlantParams::TABLE1);
        assert_eq!(c.smc.beta_z, 0.3);
        assert_eq!(c.smc.beta_psi, 2.0);
        assert_eq!(c.tuning.alpha_psi0, 0.1);
        assert_eq!(c.thrust_floor, 0.5);
    }

    #[test]
    fn method_round_trips_through_i32() {
        for m in [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp] {
            assert_eq!(Method::from_i32(m.as_i32()), Some(m));
        }
        assert_eq!(Method::from_i32(0), None);
        assert_eq!(Method::from_i32(4), None);
    }
}

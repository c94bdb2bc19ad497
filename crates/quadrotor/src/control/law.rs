//! The sliding-mode control law (docs/equations.md §4; paper Eq 8–11 as corrected in
//! docs/equations.md §7 items 4–6).
#![forbid(unsafe_code)]

use super::config::{ControllerConfig, Method};
use super::desired::{desired_angles, DesiredAngles};
use super::options::{clamp_flag, filter_rates, limit_tilt, wrap_angle, OptionSample, OptionState};
use super::tuning::{Gains, TunerState, TuningSample};
use super::ControlError;
use crate::dynamics::{idx, State, STATE_NAMES};
use crate::trajectory::Reference;

/// Smallest accepted cos φ · cos θ (measured tilt) and |cos ψ| in the denominators of
/// U1 and c1, c2, c5, c6.
pub const MIN_COS: f64 = 1e-9;

/// Everything the controller outputs at one sample (docs/equations.md §6 item 2), plus the
/// internals the tuning step needs. All values are finite.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ControlOutput {
    /// U1 \[N\], U2 \[N\], U3 \[N\], U4 [N·m/d]
    pub u: [f64; 4],
    /// sliding variables s_z [m/s], s_φ, s_θ, s_ψ [rad/s]
    pub s_z: f64,
    pub s_phi: f64,
    pub s_theta: f64,
    pub s_psi: f64,
    /// desired roll and pitch \[rad\] (zero for methods 1 and 2)
    pub phi_d: f64,
    pub theta_d: f64,
    /// desired angles with their first two derivatives
    pub desired: DesiredAngles,
    /// tracking errors e_z = z_d − z \[m\], e_ψ = ψ_d − ψ \[rad\]
    pub e_z: f64,
    pub e_psi: f64,
    /// input gains of the tuned channels: b_z = m/(cosθ cosφ) \[kg\], b_ψ = Iz/d [kg·m]
    pub b_z: f64,
    pub b_psi: f64,
    /// thrust T = max(U1, thrust_floor·m·g) used in c1, c2, c5, c6 \[N\]
    pub thrust_t: f64,
    /// the coupling coefficients [c1, c2, c5, c6] of this sample (Eq 10)
    pub c_xy: [f64; 4],
    /// the gains that produced this output (G_k)
    pub gains: Gains,
    /// the learning rates currently held by the tuner (those that produced G_k)
    pub alpha_z: f64,
    pub alpha_psi: f64,
    /// Health of this sample (docs/equations.md §8.9): U1 was limited (§8.5), a commanded
    /// roll or pitch was limited, the tuning of a channel is frozen by the anti-windup (§8.6).
    /// All false with the options off.
    pub thrust_limited: bool,
    pub tilt_limited: bool,
    pub tuning_frozen: bool,
    /// What the options' state update uses of this sample (§8.4, §8.1, §8.6).
    pub options: OptionSample,
}

/// The part of a [`ControlOutput`] one tuning step needs (small enough to keep).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TuningInput {
    pub sample: TuningSample,
    /// The gains and learning rates the output was computed with.
    pub gains: Gains,
    pub alpha_z: f64,
    pub alpha_psi: f64,
    /// What the options' state (integrators, rate filter) needs; the default with them off.
    pub options: OptionSample,
}

impl ControlOutput {
    /// The health flags of this sample (docs/equations.md §8.9) as 0 or 1, in the order
    /// thrust_limited, tilt_limited, tuning_frozen (the FMUs' outputs and counts).
    pub fn health(&self) -> [f64; 3] {
        [self.thrust_limited, self.tilt_limited, self.tuning_frozen].map(|b| f64::from(u8::from(b)))
    }

    /// What [`crate::control::Controller::tune`] uses of this output: the tuning sample and
    /// the gains and learning rates it was computed with.
    pub fn tuning_input(&self) -> TuningInput {
        TuningInput {
            sample: self.tuning_sample(),
            gains: self.gains,
            alpha_z: self.alpha_z,
            alpha_psi: self.alpha_psi,
            options: self.options,
        }
    }

    /// The quantities of this sample that the tuning of docs/equations.md §5 uses.
    pub fn tuning_sample(&self) -> TuningSample {
        TuningSample {
            e_z: self.e_z,
            s_z: self.s_z,
            b_z: self.b_z,
            e_psi: self.e_psi,
            s_psi: self.s_psi,
            b_psi: self.b_psi,
            z_frozen: self.options.z_frozen,
            psi_frozen: self.options.psi_frozen,
        }
    }
}

fn check_inputs(r: &Reference, x: &State) -> Result<(), ControlError> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ControlError::NonFiniteInput { name: STATE_NAMES[i], value: *v });
        }
    }
    const XN: [&str; 5] = ["x_d", "x_d_dot", "x_d_ddot", "x_d_dddot", "x_d_ddddot"];
    const YN: [&str; 5] = ["y_d", "y_d_dot", "y_d_ddot", "y_d_dddot", "y_d_ddddot"];
    const ZN: [&str; 5] = ["z_d", "z_d_dot", "z_d_ddot", "z_d_dddot", "z_d_ddddot"];
    const PN: [&str; 3] = ["psi_d", "psi_d_dot", "psi_d_ddot"];
    let groups: [(&[f64], &[&'static str]); 4] = [(&r.x, &XN), (&r.y, &YN), (&r.z, &ZN), (&r.psi, &PN)];
    for (vals, names) in groups {
        for (v, name) in vals.iter().zip(names.iter()) {
            if !v.is_finite() {
                return Err(ControlError::NonFiniteInput { name, value: *v });
            }
        }
    }
    Ok(())
}

/// docs/equations.md §4: the four control inputs from the reference `r`, the measured state `x`,
/// the current gains of `tuner` (c_z, ε_z, c_ψ, ε_ψ) and the nominal model of `cfg`. Pure and
/// allocation-free. For methods 1 and 2, φ_d = θ_d = 0 with zero derivatives.
///
/// ```text
/// s_z = c_z e_z + ė_z,   U1 = m (c_z ė_z + z̈_d + g + ε_z tanh s_z + β_z s_z) / (cosθ cosφ)
/// s_ψ = c_ψ e_ψ + ė_ψ,   U4 = (Iz/d)(c_ψ ė_ψ + ψ̈_d − (Ix − Iy)/Iz φ̇θ̇ + ε_ψ tanh s_ψ + β_ψ s_ψ)
/// T = max(U1, thrust_floor m g)
/// c1 = −6m/(T cosψ), c2 = −11m/(T cosψ), c5 = 6m/(T cosφ cosψ), c6 = 11m/(T cosφ cosψ)
/// s_φ = c1 e_y + c2 ė_y + c3 e_φ + c4 ė_φ
/// U2 = Ix/(l c4)[c1 ė_y + c2 (ÿ_d − ÿ̂) + c3 ė_φ + c4 φ̈_d − c4 (Iy − Iz)/Ix θ̇ψ̇ + ε_φ tanh s_φ + β_φ s_φ]
/// s_θ = c5 e_x + c6 ė_x + c7 e_θ + c8 ė_θ
/// U3 = Iy/(l c8)[c5 ė_x + c6 (ẍ_d − ẍ̂) + c7 ė_θ + c8 θ̈_d − c8 (Iz − Ix)/Iy φ̇ψ̇ + ε_θ tanh s_θ + β_θ s_θ]
/// ```
/// with ẍ̂, ÿ̂ the translational accelerations of the nominal model under U1 (Eq 2).
///
/// Errors (never NaN/Inf outputs): non-finite inputs; cos φ cos θ ≤ [`MIN_COS`];
/// |cos ψ| ≤ [`MIN_COS`]; |z̈_d + g| too small for Eq 6–7; any non-finite output.
///
/// With options ([`ControllerConfig::options`], docs/equations.md §8) use
/// [`control_law_with`]; this is it with the options' state at zero, and with every option
/// off it is the paper's law.
pub fn control_law(
    cfg: &ControllerConfig,
    tuner: &TunerState,
    r: &Reference,
    x: &State,
) -> Result<ControlOutput, ControlError> {
    control_law_with(cfg, tuner, &OptionState::ZERO, r, x)
}

/// [`control_law`] with the options of docs/equations.md §8 and their state `st`, in three
/// steps: pre-processing of the measured state (§8.1 rate filter), the law (§4, with the
/// departures of §8.2 wrapped yaw error, §8.3 any heading, §8.4 integral action, each in its
/// own `if`, and U1's limit applied where U1 is computed so that the x/y channels use the
/// thrust actually commanded), post-processing (§8.5 tilt and torque limits, §8.6 the
/// anti-windup flags). Method 4 ([`Method::Se3`], §8.8) replaces the law by
/// [`crate::control::se3::se3_output`] between the same pre- and post-processing.
pub fn control_law_with(
    cfg: &ControllerConfig,
    tuner: &TunerState,
    st: &OptionState,
    r: &Reference,
    x_measured: &State,
) -> Result<ControlOutput, ControlError> {
    check_inputs(r, x_measured)?;
    let opt = &cfg.options;
    // Pre-processing (§8.1): φ̇, θ̇, ψ̇ low-pass filtered.
    let (x_filtered, rates) = filter_rates(opt, st, tuner.samples == 0, x_measured);
    let x = &x_filtered;
    if cfg.method == Method::Se3 {
        return se3_law(cfg, tuner, r, x, rates);
    }
    let n = &cfg.nominal;
    let sp = &cfg.smc;
    let lim = &opt.limits;
    let gains = tuner.gains();
    let (m, g) = (n.m_kg, n.g);

    let (phi, theta, psi) = (x[idx::PHI], x[idx::THETA], x[idx::PSI]);
    let (dphi, dtheta, dpsi) = (x[idx::PHI_DOT], x[idx::THETA_DOT], x[idx::PSI_DOT]);
    let (sphi, cphi) = crate::fmath::sin_cos(phi);
    let (stheta, ctheta) = crate::fmath::sin_cos(theta);
    let (spsi, cpsi) = crate::fmath::sin_cos(psi);

    let cos_product = ctheta * cphi;
    if cos_product.is_nan() || cos_product <= MIN_COS {
        return Err(ControlError::Tilt { phi, theta, cos_product });
    }
    // The yaw-frame mapping of §8.3 does not divide by cos ψ.
    if !opt.any_heading && (cpsi.is_nan() || cpsi.abs() <= MIN_COS) {
        return Err(ControlError::YawCos { psi, cos_psi: cpsi });
    }

    // Altitude channel (Eq 8; §8.4 integral action: s_z gains k_iz ∫e_z, U1 its derivative).
    let e_z = r.z[0] - x[idx::Z];
    let de_z = r.z[1] - x[idx::Z_DOT];
    let k_iz = opt.integral.k_iz;
    let b_z = m / cos_product;
    // Two branches, not `+ k_iz * ∫e_z` with k_iz = 0: adding 0·x is not the identity in
    // floating point (−0 + 0 = +0), and the options off must give the paper's bits.
    let (s_z, u1_law) = if k_iz != 0.0 {
        let s_z = gains.c_z * e_z + de_z + k_iz * st.int_z;
        let v = gains.c_z * de_z + k_iz * e_z + r.z[2] + g + gains.eps_z * crate::fmath::tanh(s_z) + sp.beta_z * s_z;
        (s_z, b_z * v)
    } else {
        let s_z = gains.c_z * e_z + de_z;
        (s_z, b_z * (gains.c_z * de_z + r.z[2] + g + gains.eps_z * crate::fmath::tanh(s_z) + sp.beta_z * s_z))
    };
    // §8.5: U1 within [thrust_min, thrust_max].
    let (u1, thrust_limited) = clamp_flag(u1_law, lim.thrust_min_n, lim.thrust_max_n);

    // Yaw channel (Eq 9; §8.2 the error on the circle).
    let e_psi = if opt.wrap_yaw_error { wrap_angle(r.psi[0] - psi) } else { r.psi[0] - psi };
    let de_psi = r.psi[1] - dpsi;
    let s_psi = gains.c_psi * e_psi + de_psi;
    let b_psi = n.iz / n.d;
    let u4_law = b_psi
        * (gains.c_psi * de_psi + r.psi[2] - (n.ix - n.iy) / n.iz * dphi * dtheta
            + gains.eps_psi * crate::fmath::tanh(s_psi)
            + sp.beta_psi * s_psi);

    // Coupled x/y – roll/pitch channels (Eq 10–11, docs/equations.md §7 items 5–6).
    let thrust_t = u1.max(cfg.thrust_floor * m * g);
    let a = u1 / m;
    let e_x = r.x[0] - x[idx::X];
    let de_x = r.x[1] - x[idx::X_DOT];
    let e_y = r.y[0] - x[idx::Y];
    let de_y = r.y[1] - x[idx::Y_DOT];
    // The channels' errors, reference and predicted accelerations and error integrals:
    // roll acts on "lat" (y in the paper), pitch on "fwd" (x in the paper).
    let (c1, c2, c5, c6);
    let (e_lat, de_lat, acc_lat_d, acc_lat_hat, int_lat);
    let (e_fwd, de_fwd, acc_fwd_d, acc_fwd_hat, int_fwd);
    if opt.any_heading {
        // §8.3: the horizontal errors in the yaw frame of the measured ψ (forward, left);
        // there ẍ̂_fwd = (U1/m) sinθ cosφ and ÿ̂_left = −(U1/m) sinφ for every ψ.
        let fwd = |vx: f64, vy: f64| cpsi * vx + spsi * vy;
        let left = |vx: f64, vy: f64| -spsi * vx + cpsi * vy;
        c1 = -sp.k_pos * m / thrust_t;
        c2 = -sp.k_vel * m / thrust_t;
        c5 = sp.k_pos * m / (thrust_t * cphi);
        c6 = sp.k_vel * m / (thrust_t * cphi);
        (e_lat, de_lat, acc_lat_d, acc_lat_hat) = (left(e_x, e_y), left(de_x, de_y), left(r.x[2], r.y[2]), -a * sphi);
        (e_fwd, de_fwd, acc_fwd_d, acc_fwd_hat) =
            (fwd(e_x, e_y), fwd(de_x, de_y), fwd(r.x[2], r.y[2]), a * (stheta * cphi));
        (int_lat, int_fwd) = (left(st.int_x, st.int_y), fwd(st.int_x, st.int_y));
    } else {
        c1 = -sp.k_pos * m / (thrust_t * cpsi);
        c2 = -sp.k_vel * m / (thrust_t * cpsi);
        c5 = sp.k_pos * m / (thrust_t * cphi * cpsi);
        c6 = sp.k_vel * m / (thrust_t * cphi * cpsi);
        let xdd_hat = a * (spsi * sphi + cpsi * stheta * cphi);
        let ydd_hat = a * (-cpsi * sphi + spsi * stheta * cphi);
        (e_lat, de_lat, acc_lat_d, acc_lat_hat, int_lat) = (e_y, de_y, r.y[2], ydd_hat, st.int_y);
        (e_fwd, de_fwd, acc_fwd_d, acc_fwd_hat, int_fwd) = (e_x, de_x, r.x[2], xdd_hat, st.int_x);
    }

    let desired = if cfg.method.uses_desired_angles() { desired_angles(r, g)? } else { DesiredAngles::default() };

    // The position terms P and their derivatives Ṗ (§8.4: with k_ixy, e + k_ixy ∫e).
    let k_ixy = opt.integral.k_ixy;
    let (mut p_phi, mut dp_phi) = (c1 * e_lat + c2 * de_lat, c1 * de_lat + c2 * (acc_lat_d - acc_lat_hat));
    let (mut p_theta, mut dp_theta) = (c5 * e_fwd + c6 * de_fwd, c5 * de_fwd + c6 * (acc_fwd_d - acc_fwd_hat));
    if k_ixy != 0.0 {
        p_phi += c1 * k_ixy * int_lat;
        dp_phi += c1 * k_ixy * e_lat;
        p_theta += c5 * k_ixy * int_fwd;
        dp_theta += c5 * k_ixy * e_fwd;
    }
    // §8.5: the commanded roll φ_d + P_φ/c3 and pitch θ_d + P_θ/c7 within ±tilt_max.
    let (pd, p_phi, dp_phi, roll_limited) = limit_tilt(desired.phi_d, p_phi, dp_phi, sp.c3, lim.tilt_max_rad);
    let (td, p_theta, dp_theta, pitch_limited) =
        limit_tilt(desired.theta_d, p_theta, dp_theta, sp.c7, lim.tilt_max_rad);
    let desired = DesiredAngles { phi_d: pd, theta_d: td };

    let e_phi = pd[0] - phi;
    let de_phi = pd[1] - dphi;
    let s_phi = p_phi + sp.c3 * e_phi + sp.c4 * de_phi;
    let u2_law = n.ix / (n.l_m * sp.c4)
        * (dp_phi + sp.c3 * de_phi + sp.c4 * pd[2] - sp.c4 * (n.iy - n.iz) / n.ix * dtheta * dpsi
            + sp.eps_phi * crate::fmath::tanh(s_phi)
            + sp.beta_phi * s_phi);

    let e_theta = td[0] - theta;
    let de_theta = td[1] - dtheta;
    let s_theta = p_theta + sp.c7 * e_theta + sp.c8 * de_theta;
    let u3_law = n.iy / (n.l_m * sp.c8)
        * (dp_theta + sp.c7 * de_theta + sp.c8 * td[2] - sp.c8 * (n.iz - n.ix) / n.iy * dphi * dpsi
            + sp.eps_theta * crate::fmath::tanh(s_theta)
            + sp.beta_theta * s_theta);

    // Post-processing (§8.5): the torques; (§8.6) the anti-windup flags.
    let ([u2, u3, u4], yaw_limited) = limit_torques(cfg, [u2_law, u3_law, u4_law]);
    let tilt_limited = roll_limited || pitch_limited;
    let options = anti_windup(cfg, e_x, e_y, e_z, rates, thrust_limited, tilt_limited, yaw_limited);

    let out = ControlOutput {
        u: [u1, u2, u3, u4],
        s_z,
        s_phi,
        s_theta,
        s_psi,
        phi_d: pd[0],
        theta_d: td[0],
        desired,
        e_z,
        e_psi,
        b_z,
        b_psi,
        thrust_t,
        c_xy: [c1, c2, c5, c6],
        gains,
        alpha_z: tuner.alpha_z,
        alpha_psi: tuner.alpha_psi,
        thrust_limited,
        tilt_limited,
        tuning_frozen: cfg.method.tunes() && (options.z_frozen || options.psi_frozen),
        options,
    };
    let checks = [
        ("U1", u1),
        ("U2", u2),
        ("U3", u3),
        ("U4", u4),
        ("s_z", s_z),
        ("s_phi", s_phi),
        ("s_theta", s_theta),
        ("s_psi", s_psi),
        ("b_z", b_z),
    ];
    for (name, value) in checks {
        if !value.is_finite() {
            return Err(ControlError::NonFiniteOutput { name, value });
        }
    }
    Ok(out)
}

/// §8.5: |l·U2| ≤ τ_x, |l·U3| ≤ τ_y, |d·U4| ≤ τ_z. Returns U2, U3, U4 and whether U4 was
/// limited.
fn limit_torques(cfg: &ControllerConfig, u: [f64; 3]) -> ([f64; 3], bool) {
    let (n, tm) = (&cfg.nominal, &cfg.options.limits.torque_max_nm);
    if tm.iter().all(|t| *t >= f64::INFINITY) {
        return (u, false);
    }
    let scale = [n.l_m, n.l_m, n.d];
    let mut out = u;
    let mut yaw = false;
    for i in 0..3 {
        let b = tm[i] / scale[i];
        let (v, limited) = clamp_flag(u[i], -b, b);
        out[i] = v;
        yaw |= i == 2 && limited;
    }
    (out, yaw)
}

/// §8.6: the sample's option data with the anti-windup's freeze flags (all false without
/// anti-windup).
#[allow(clippy::too_many_arguments)]
fn anti_windup(
    cfg: &ControllerConfig,
    e_x: f64,
    e_y: f64,
    e_z: f64,
    rates: [f64; 3],
    thrust_limited: bool,
    tilt_limited: bool,
    yaw_limited: bool,
) -> OptionSample {
    let aw = cfg.options.anti_windup;
    OptionSample {
        e_x,
        e_y,
        e_z,
        rates,
        z_frozen: aw && thrust_limited,
        psi_frozen: aw && yaw_limited,
        xy_frozen: aw && (thrust_limited || tilt_limited),
    }
}

/// §8.8: method 4, the SE(3) law of [`crate::control::se3`] on the (pre-processed) state,
/// with the thrust and torque limits of §8.5 after it. No tuning, no integrators; the
/// diagnostics of the sliding-mode law are zero.
fn se3_law(
    cfg: &ControllerConfig,
    tuner: &TunerState,
    r: &Reference,
    x: &State,
    rates: [f64; 3],
) -> Result<ControlOutput, ControlError> {
    use super::se3::{se3_output, Se3Error, Se3Gains};
    let n = &cfg.nominal;
    let o = se3_output(n, &Se3Gains::for_vehicle(n), r, x).map_err(|e| match e {
        Se3Error::NonFinite { name, value } => ControlError::NonFiniteOutput { name, value },
        Se3Error::Degenerate(what) => ControlError::Degenerate(what),
    })?;
    let lim = &cfg.options.limits;
    let (u1, thrust_limited) = clamp_flag(o.u[0], lim.thrust_min_n, lim.thrust_max_n);
    let ([u2, u3, u4], yaw_limited) = limit_torques(cfg, [o.u[1], o.u[2], o.u[3]]);
    let (e_x, e_y, e_z) = (r.x[0] - x[idx::X], r.y[0] - x[idx::Y], r.z[0] - x[idx::Z]);
    let mut options = anti_windup(cfg, e_x, e_y, e_z, rates, thrust_limited, false, yaw_limited);
    // Nothing to integrate: method 4 has no integrators.
    (options.z_frozen, options.xy_frozen) = (true, true);
    Ok(ControlOutput {
        u: [u1, u2, u3, u4],
        phi_d: o.phi_d,
        theta_d: o.theta_d,
        e_z,
        e_psi: r.psi[0] - x[idx::PSI],
        gains: tuner.gains(),
        alpha_z: tuner.alpha_z,
        alpha_psi: tuner.alpha_psi,
        thrust_limited,
        options,
        ..Default::default()
    })
}

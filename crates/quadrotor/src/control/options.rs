//! The steps around the paper's law that the options of docs/equations.md §8 add (issue 15):
//! the state they keep (integrators, filtered rates), the pre-processing of the measured rates
//! (§8.1), the yaw error on the circle (§8.2), the tilt limit of the x/y channels (§8.5) and the
//! update of their state after a sample (§8.4, §8.6). With every option off none of them runs.
#![forbid(unsafe_code)]

use super::config::ControlOptions;
use super::ControlError;
use crate::dynamics::{idx, State};

/// The options' state: integrals of the position errors and the low-pass filtered rates.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OptionState {
    /// ∫e_z dt \[m·s\] (§8.4)
    pub int_z: f64,
    /// ∫e_x dt, ∫e_y dt \[m·s\], world frame (§8.4)
    pub int_x: f64,
    pub int_y: f64,
    /// The filtered φ̇, θ̇, ψ̇ of the last sample \[rad/s\] (§8.1)
    pub rates: [f64; 3],
}

/// Number of f64 values of [`OptionState::to_f64s`].
pub const N_OPTION_STATE_F64: usize = 6;

/// Names of the serialized values, in order.
pub const OPTION_STATE_F64_NAMES: [&str; N_OPTION_STATE_F64] =
    ["int_z", "int_x", "int_y", "rate_phi_dot", "rate_theta_dot", "rate_psi_dot"];

impl OptionState {
    pub const ZERO: OptionState = OptionState { int_z: 0.0, int_x: 0.0, int_y: 0.0, rates: [0.0; 3] };

    pub fn to_f64s(&self) -> [f64; N_OPTION_STATE_F64] {
        [self.int_z, self.int_x, self.int_y, self.rates[0], self.rates[1], self.rates[2]]
    }

    /// Inverse of [`OptionState::to_f64s`]; every value must be finite.
    pub fn from_f64s(v: &[f64]) -> Result<OptionState, ControlError> {
        if v.len() != N_OPTION_STATE_F64 {
            return Err(ControlError::InvalidState(format!(
                "serialized option state must have {N_OPTION_STATE_F64} values, got {}",
                v.len()
            )));
        }
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(ControlError::InvalidState(format!(
                    "serialized {} = {x} is not finite",
                    OPTION_STATE_F64_NAMES[i]
                )));
            }
        }
        Ok(OptionState { int_z: v[0], int_x: v[1], int_y: v[2], rates: [v[3], v[4], v[5]] })
    }

    /// The state after sample `a` (§8.4, §8.1): the integrators take one forward-Euler step
    /// of T unless frozen (§8.6) or off, the filter keeps this sample's filtered rates.
    pub fn advanced(&self, opt: &ControlOptions, a: &OptionSample) -> OptionState {
        let mut next = *self;
        let t = opt.sample_period_s;
        if opt.integral.k_iz != 0.0 && !a.z_frozen {
            next.int_z += t * a.e_z;
        }
        if opt.integral.k_ixy != 0.0 && !a.xy_frozen {
            next.int_x += t * a.e_x;
            next.int_y += t * a.e_y;
        }
        if opt.rate_filter_tau_s > 0.0 {
            next.rates = a.rates;
        }
        next
    }
}

/// What the options' state update needs from one sample (part of the output).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OptionSample {
    /// e_x, e_y, e_z = desired − measured \[m\]
    pub e_x: f64,
    pub e_y: f64,
    pub e_z: f64,
    /// The filtered φ̇, θ̇, ψ̇ this sample used (the measured ones with the filter off)
    pub rates: [f64; 3],
    /// Anti-windup (§8.6): freeze the z channel (U1 limited), the ψ channel (U4 limited), the
    /// x/y integrators (a commanded tilt or U1 limited).
    pub z_frozen: bool,
    pub psi_frozen: bool,
    pub xy_frozen: bool,
}

/// §8.1: the measured state with φ̇, θ̇, ψ̇ replaced by their low-pass filtered values
/// y_k = a y_{k−1} + (1 − a) u_k, a = exp(−T/τ), y_0 = u_0 (bumpless: the first sample, and
/// every sample after a reset, starts the filter at the measurement). The measurement u_k is
/// read as the value held over the period that ends at t_k, for which this is the exact
/// discretisation of τ ẏ + y = u. With the filter off, the state itself.
pub fn filter_rates(opt: &ControlOptions, st: &OptionState, first: bool, x: &State) -> (State, [f64; 3]) {
    let u = [x[idx::PHI_DOT], x[idx::THETA_DOT], x[idx::PSI_DOT]];
    if opt.rate_filter_tau_s <= 0.0 {
        return (*x, u);
    }
    let y = if first {
        u
    } else {
        let a = crate::fmath::exp(-opt.sample_period_s / opt.rate_filter_tau_s);
        [0, 1, 2].map(|i| a * st.rates[i] + (1.0 - a) * u[i])
    };
    let mut xf = *x;
    xf[idx::PHI_DOT] = y[0];
    xf[idx::THETA_DOT] = y[1];
    xf[idx::PSI_DOT] = y[2];
    (xf, y)
}

/// §8.2: an angle on the circle, in (−π, π]; a value already there is returned unchanged.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - TAU * ((a + PI) / TAU).floor();
    // w ∈ [−π, π) up to rounding; −π (and anything rounding below it) maps to +π's side.
    if w <= -PI {
        w + TAU
    } else if w > PI {
        w - TAU
    } else {
        w
    }
}

/// §8.5, one x/y channel: limit the commanded angle a_c = a_d + P/c (c = c3 or c7 > 0) to
/// [−tilt_max, tilt_max]. `desired` = (a_d, ȧ_d, ä_d), `p` the position term and `p_dot` its
/// derivative as the law uses it. Returns the (limited) desired angle, position term and its
/// derivative, and whether a limit acted: a_d beyond the limit is held at it (derivatives 0);
/// P beyond c(±tilt_max − a_d) is held at that bound, whose derivative is −c ȧ_d.
pub fn limit_tilt(desired: [f64; 3], p: f64, p_dot: f64, c: f64, tilt_max: f64) -> ([f64; 3], f64, f64, bool) {
    if tilt_max >= f64::INFINITY {
        return (desired, p, p_dot, false);
    }
    let mut d = desired;
    let mut limited = false;
    if d[0] > tilt_max {
        d = [tilt_max, 0.0, 0.0];
        limited = true;
    } else if d[0] < -tilt_max {
        d = [-tilt_max, 0.0, 0.0];
        limited = true;
    }
    let (lo, hi) = (c * (-tilt_max - d[0]), c * (tilt_max - d[0]));
    if p > hi {
        return (d, hi, -c * d[1], true);
    }
    if p < lo {
        return (d, lo, -c * d[1], true);
    }
    (d, p, p_dot, limited)
}

/// §8.5: `v` clamped to [lo, hi]; the flag says whether it moved. With infinite bounds `v`
/// itself (bit for bit).
#[inline]
pub fn clamp_flag(v: f64, lo: f64, hi: f64) -> (f64, bool) {
    if v > hi {
        (hi, true)
    } else if v < lo {
        (lo, true)
    } else {
        (v, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_is_the_identity_inside_and_periodic_outside() {
        for a in [0.0, 1.0, -3.0, PI, -PI + 1e-12] {
            assert_eq!(wrap_angle(a).to_bits(), a.to_bits());
        }
        assert_eq!(wrap_angle(-PI), PI);
        for (a, want) in [(4.0, 4.0 - 2.0 * PI), (-4.0, 2.0 * PI - 4.0), (7.0 * PI + 0.5, -PI + 0.5)] {
            let w = wrap_angle(a);
            assert!((w - want).abs() < 1e-12 && w > -PI && w <= PI, "{a}: {w} vs {want}");
        }
    }

    #[test]
    fn tilt_limit_holds_the_commanded_angle() {
        // a_c = 0.1 + 3/6 = 0.6 > 0.5: P held at 6(0.5 − 0.1) = 2.4, its derivative −6·ȧ_d
        let (d, p, pd, lim) = limit_tilt([0.1, 0.2, 0.3], 3.0, 9.0, 6.0, 0.5);
        assert!(lim && d == [0.1, 0.2, 0.3] && (p - 2.4).abs() < 1e-15 && (pd + 1.2).abs() < 1e-15);
        let (d, p, _, lim) = limit_tilt([-0.7, 0.2, 0.3], 1.0, 9.0, 6.0, 0.5);
        assert!(lim && d == [-0.5, 0.0, 0.0] && p == 1.0);
        assert_eq!(limit_tilt([0.1, 0.2, 0.3], 1.0, 9.0, 6.0, f64::INFINITY), ([0.1, 0.2, 0.3], 1.0, 9.0, false));
    }

    #[test]
    fn the_rate_filter_is_exact_for_a_held_input() {
        let opt = ControlOptions { rate_filter_tau_s: 0.02, sample_period_s: 0.002, ..Default::default() };
        let mut x = State::zeros();
        x[idx::PHI_DOT] = 1.0;
        let (_, y0) = filter_rates(&opt, &OptionState::ZERO, true, &x);
        assert_eq!(y0, [1.0, 0.0, 0.0], "bumpless start");
        let mut st = OptionState::ZERO;
        for _ in 0..10 {
            let (_, y) = filter_rates(&opt, &st, false, &x);
            st.rates = y;
        }
        // the step response of τ ẏ + y = u after 10 T = 20 ms: 1 − e^(−1)
        assert!((st.rates[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-14, "{:?}", st.rates);
    }
}

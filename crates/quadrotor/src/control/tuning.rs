//! Online tuning of c_z, ε_z, c_ψ, ε_ψ (docs/equations.md §5; paper Section 4, Eq 15–20 as
//! corrected in docs/equations.md §7 items 8–11).
#![forbid(unsafe_code)]

use super::config::{ControllerConfig, Method, TuningParams};
use super::ControlError;

/// The four tuned gains: manifold slopes c_z, c_ψ [1/s] and tanh reaching gains ε_z [m/s²],
/// ε_ψ [rad/s²].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Gains {
    pub c_z: f64,
    pub eps_z: f64,
    pub c_psi: f64,
    pub eps_psi: f64,
}

/// What one tuning step needs from a sample (all computed with the gains of that sample).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TuningSample {
    /// e_z = z_d − z \[m\], s_z [m/s], b_z = m/(cosθ cosφ) \[kg\]
    pub e_z: f64,
    pub s_z: f64,
    pub b_z: f64,
    /// e_ψ = ψ_d − ψ \[rad\], s_ψ [rad/s], b_ψ = Iz/d [kg·m]
    pub e_psi: f64,
    pub s_psi: f64,
    pub b_psi: f64,
    /// Anti-windup (docs/equations.md §8.6): the z (ψ) channel's tuning is frozen on this
    /// sample because U1 (U4) was limited. Always false with the options off.
    pub z_frozen: bool,
    pub psi_frozen: bool,
}

/// σ = sign(∂z/∂U1) = sign(∂ψ/∂U4) = +1 (docs/equations.md §7 item 8).
pub const SIGMA: f64 = 1.0;

/// Gradients of E = e²/2 with respect to ε and c (Eq 16–17, 23–24):
/// `g_ε = −e σ b tanh s`, `g_c = −e² σ b (ε sech² s + β)`, sech² s = 1 − tanh² s.
/// Returns `(g_eps, g_c)`.
#[inline]
pub fn gradients(e: f64, s: f64, b: f64, eps: f64, beta: f64) -> (f64, f64) {
    let th = crate::fmath::tanh(s);
    let g_eps = -e * SIGMA * b * th;
    let g_c = -e * e * SIGMA * b * (eps * (1.0 - th * th) + beta);
    (g_eps, g_c)
}

/// Projection Π onto [lo, hi] (no panic on any input; callers check finiteness first).
#[inline]
fn project(v: f64, lo: f64, hi: f64) -> f64 {
    v.max(lo).min(hi)
}

/// Internal state of the tuner: current gains G_k, learning rates, momentum steps Δ, the
/// previous sample's E per channel and the number of samples processed so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TunerState {
    pub c_z: f64,
    pub eps_z: f64,
    pub c_psi: f64,
    pub eps_psi: f64,
    /// learning rates α_z, α_ψ (those used by the last update; α0 before the first)
    pub alpha_z: f64,
    pub alpha_psi: f64,
    /// momentum Δ_k = θ_k − θ_{k−1} of each gain (Δ_0 = 0)
    pub delta_c_z: f64,
    pub delta_eps_z: f64,
    pub delta_c_psi: f64,
    pub delta_eps_psi: f64,
    /// E_{k−1} = e²/2 of the previous sample, per channel
    pub e_prev_z: f64,
    pub e_prev_psi: f64,
    /// number of samples tuned on so far (k)
    pub samples: u64,
}

/// Number of f64 values in [`TunerState::to_f64s`].
pub const N_STATE_F64: usize = 13;

/// Names of the serialized values, in order.
pub const STATE_F64_NAMES: [&str; N_STATE_F64] = [
    "c_z",
    "eps_z",
    "c_psi",
    "eps_psi",
    "alpha_z",
    "alpha_psi",
    "delta_c_z",
    "delta_eps_z",
    "delta_c_psi",
    "delta_eps_psi",
    "e_prev_z",
    "e_prev_psi",
    "samples",
];

/// One channel's parameters for an update.
struct Channel {
    e: f64,
    s: f64,
    b: f64,
    beta: f64,
    alpha0: f64,
    frozen: bool,
}

/// One channel's state.
#[derive(Clone, Copy)]
struct ChannelState {
    c: f64,
    eps: f64,
    alpha: f64,
    d_c: f64,
    d_eps: f64,
    e_prev: f64,
}

impl TunerState {
    /// Start values of docs/equations.md §5: gains from `smc.*0`, α = α0, Δ = 0, no previous
    /// sample.
    pub fn new(cfg: &ControllerConfig) -> Self {
        let tuning = cfg.per_sample_tuning();
        TunerState {
            c_z: cfg.smc.c_z0,
            eps_z: cfg.smc.eps_z0,
            c_psi: cfg.smc.c_psi0,
            eps_psi: cfg.smc.eps_psi0,
            alpha_z: tuning.alpha_z0,
            alpha_psi: tuning.alpha_psi0,
            delta_c_z: 0.0,
            delta_eps_z: 0.0,
            delta_c_psi: 0.0,
            delta_eps_psi: 0.0,
            e_prev_z: 0.0,
            e_prev_psi: 0.0,
            samples: 0,
        }
    }

    /// Current gains G_k.
    pub fn gains(&self) -> Gains {
        Gains { c_z: self.c_z, eps_z: self.eps_z, c_psi: self.c_psi, eps_psi: self.eps_psi }
    }

    /// One tuning step on the sample at t_k (docs/equations.md §5, §6 item 4): G_k → G_{k+1}.
    ///
    /// - 2-SMC: gains unchanged.
    /// - Standard BP (Eq 15): θ_{k+1} = Π(θ_k − α0 g_θ).
    /// - Improved BP: from the second sample on,
    ///   α_k = clip(α_{k−1}·(k_inc if E_k ≤ E_{k−1} else k_dec), α0, alpha_max·α0) (Eq 18);
    ///   then Δ' = η Δ_k − α_k (1 − η) g_θ, θ_{k+1} = Π(θ_k + Δ'), Δ_{k+1} = θ_{k+1} − θ_k
    ///   (Eq 19–20).
    ///
    /// Both gradients use the gains of sample k. Allocation-free. On a non-finite result the
    /// state is left unchanged and an error is returned.
    ///
    /// A channel whose sample is marked frozen (anti-windup, docs/equations.md §8.6) keeps its
    /// gains, learning rate and momentum; only its E_{k−1} moves on to this sample.
    /// With the per-second option the constants are those at the option's sample period
    /// ([`ControllerConfig::per_sample_tuning`], §8.7).
    pub fn step(&mut self, cfg: &ControllerConfig, x: &TuningSample) -> Result<(), ControlError> {
        let t = cfg.per_sample_tuning();
        let z = Channel { e: x.e_z, s: x.s_z, b: x.b_z, beta: cfg.smc.beta_z, alpha0: t.alpha_z0, frozen: x.z_frozen };
        let p = Channel {
            e: x.e_psi,
            s: x.s_psi,
            b: x.b_psi,
            beta: cfg.smc.beta_psi,
            alpha0: t.alpha_psi0,
            frozen: x.psi_frozen,
        };
        let zs = ChannelState {
            c: self.c_z,
            eps: self.eps_z,
            alpha: self.alpha_z,
            d_c: self.delta_c_z,
            d_eps: self.delta_eps_z,
            e_prev: self.e_prev_z,
        };
        let ps = ChannelState {
            c: self.c_psi,
            eps: self.eps_psi,
            alpha: self.alpha_psi,
            d_c: self.delta_c_psi,
            d_eps: self.delta_eps_psi,
            e_prev: self.e_prev_psi,
        };
        let first = self.samples == 0;
        let zn = Self::channel_step(cfg.method, &t, &z, zs, first, "z")?;
        let pn = Self::channel_step(cfg.method, &t, &p, ps, first, "psi")?;
        self.c_z = zn.c;
        self.eps_z = zn.eps;
        self.alpha_z = zn.alpha;
        self.delta_c_z = zn.d_c;
        self.delta_eps_z = zn.d_eps;
        self.e_prev_z = zn.e_prev;
        self.c_psi = pn.c;
        self.eps_psi = pn.eps;
        self.alpha_psi = pn.alpha;
        self.delta_c_psi = pn.d_c;
        self.delta_eps_psi = pn.d_eps;
        self.e_prev_psi = pn.e_prev;
        self.samples = self.samples.saturating_add(1);
        Ok(())
    }

    fn channel_step(
        method: Method,
        t: &TuningParams,
        ch: &Channel,
        st: ChannelState,
        first: bool,
        name: &'static str,
    ) -> Result<ChannelState, ControlError> {
        let e_k = 0.5 * ch.e * ch.e;
        // Kept for the next step's comparison (Eq 18): an error so large that E overflows is
        // refused like a non-finite gain, so a successful step leaves every value finite.
        check(name, "E", e_k)?;
        let (g_eps, g_c) = gradients(ch.e, ch.s, ch.b, st.eps, ch.beta);
        let mut out = st;
        out.e_prev = e_k;
        if ch.frozen {
            return Ok(out);
        }
        match method {
            Method::TwoSmc | Method::Se3 => {}
            Method::StandardBp => {
                let eps = st.eps - ch.alpha0 * g_eps;
                let c = st.c - ch.alpha0 * g_c;
                check(name, "eps", eps)?;
                check(name, "c", c)?;
                out.eps = project(eps, t.eps_min, t.eps_max);
                out.c = project(c, t.c_min, t.c_max);
                out.alpha = ch.alpha0;
            }
            Method::ImprovedBp => {
                // Eq 18 (causal, bounded; docs/equations.md §7 item 9)
                let mut alpha = st.alpha;
                if !first {
                    let factor = if e_k <= st.e_prev { t.k_inc } else { t.k_dec };
                    alpha = project(alpha * factor, ch.alpha0, t.alpha_max * ch.alpha0);
                }
                // Eq 19–20, standard momentum form (docs/equations.md §7 item 10)
                let step_eps = t.eta * st.d_eps - alpha * (1.0 - t.eta) * g_eps;
                let step_c = t.eta * st.d_c - alpha * (1.0 - t.eta) * g_c;
                let eps_raw = st.eps + step_eps;
                let c_raw = st.c + step_c;
                check(name, "eps", eps_raw)?;
                check(name, "c", c_raw)?;
                out.eps = project(eps_raw, t.eps_min, t.eps_max);
                out.c = project(c_raw, t.c_min, t.c_max);
                out.d_eps = out.eps - st.eps;
                out.d_c = out.c - st.c;
                out.alpha = alpha;
            }
        }
        Ok(out)
    }

    /// Serialize into `out[..N_STATE_F64]` in [`STATE_F64_NAMES`] order (bit-exact; the sample
    /// count is stored as an f64, exact below 2⁵³).
    pub fn to_f64s(&self, out: &mut [f64]) -> Result<(), ControlError> {
        if out.len() < N_STATE_F64 {
            return Err(ControlError::InvalidState(format!(
                "serialized controller state needs {N_STATE_F64} values, buffer has {}",
                out.len()
            )));
        }
        let v = [
            self.c_z,
            self.eps_z,
            self.c_psi,
            self.eps_psi,
            self.alpha_z,
            self.alpha_psi,
            self.delta_c_z,
            self.delta_eps_z,
            self.delta_c_psi,
            self.delta_eps_psi,
            self.e_prev_z,
            self.e_prev_psi,
            self.samples as f64,
        ];
        out[..N_STATE_F64].copy_from_slice(&v);
        Ok(())
    }

    /// Inverse of [`TunerState::to_f64s`]. Rejects a wrong length, non-finite values,
    /// non-positive learning rates, negative E and a sample count that is not a non-negative
    /// integer.
    pub fn from_f64s(v: &[f64]) -> Result<Self, ControlError> {
        if v.len() != N_STATE_F64 {
            return Err(ControlError::InvalidState(format!(
                "serialized controller state must have {N_STATE_F64} values, got {}",
                v.len()
            )));
        }
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(ControlError::InvalidState(format!(
                    "serialized {} = {x} is not finite",
                    STATE_F64_NAMES[i]
                )));
            }
        }
        for i in [4, 5] {
            if v[i] <= 0.0 {
                return Err(ControlError::InvalidState(format!(
                    "serialized {} = {} must be > 0",
                    STATE_F64_NAMES[i], v[i]
                )));
            }
        }
        for i in [10, 11] {
            if v[i] < 0.0 {
                return Err(ControlError::InvalidState(format!(
                    "serialized {} = {} must be >= 0",
                    STATE_F64_NAMES[i], v[i]
                )));
            }
        }
        let n = v[12];
        if n < 0.0 || n.fract() != 0.0 || n > 9.007_199_254_740_992e15 {
            return Err(ControlError::InvalidState(format!("serialized samples = {n} is not a non-negative integer")));
        }
        Ok(TunerState {
            c_z: v[0],
            eps_z: v[1],
            c_psi: v[2],
            eps_psi: v[3],
            alpha_z: v[4],
            alpha_psi: v[5],
            delta_c_z: v[6],
            delta_eps_z: v[7],
            delta_c_psi: v[8],
            delta_eps_psi: v[9],
            e_prev_z: v[10],
            e_prev_psi: v[11],
            samples: n as u64,
        })
    }

    /// Bring the state within `cfg`'s bounds, the ones [`TunerState::check_bounds`] checks:
    /// each gain and learning rate outside its interval moves to the nearer end (the gains
    /// are what the tuning's projection Π would make of them). Nothing else changes: the
    /// momentum steps Δ are the last steps the tuning applied, not this move.
    pub fn project(&mut self, cfg: &ControllerConfig) {
        let t = &cfg.per_sample_tuning();
        self.c_z = project(self.c_z, t.c_min, t.c_max);
        self.c_psi = project(self.c_psi, t.c_min, t.c_max);
        self.eps_z = project(self.eps_z, t.eps_min, t.eps_max);
        self.eps_psi = project(self.eps_psi, t.eps_min, t.eps_max);
        self.alpha_z = project(self.alpha_z, t.alpha_z0, t.alpha_max * t.alpha_z0);
        self.alpha_psi = project(self.alpha_psi, t.alpha_psi0, t.alpha_max * t.alpha_psi0);
    }

    /// Check that the gains lie within the projection bounds of `cfg` and the learning rates
    /// within [α0, alpha_max·α0].
    pub fn check_bounds(&self, cfg: &ControllerConfig) -> Result<(), ControlError> {
        let t = &cfg.per_sample_tuning();
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v >= lo && v <= hi {
                Ok(())
            } else {
                Err(ControlError::InvalidState(format!("{name} = {v} lies outside [{lo}, {hi}]")))
            }
        };
        within("c_z", self.c_z, t.c_min, t.c_max)?;
        within("c_psi", self.c_psi, t.c_min, t.c_max)?;
        within("eps_z", self.eps_z, t.eps_min, t.eps_max)?;
        within("eps_psi", self.eps_psi, t.eps_min, t.eps_max)?;
        within("alpha_z", self.alpha_z, t.alpha_z0, t.alpha_max * t.alpha_z0)?;
        within("alpha_psi", self.alpha_psi, t.alpha_psi0, t.alpha_max * t.alpha_psi0)?;
        Ok(())
    }
}

fn check(channel: &'static str, gain: &'static str, v: f64) -> Result<(), ControlError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ControlError::NonFiniteTuning { channel, gain, value: v })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::config::ControllerConfig;

    fn sample(e_z: f64, s_z: f64, e_psi: f64, s_psi: f64) -> TuningSample {
        TuningSample { e_z, s_z, b_z: 1.1, e_psi, s_psi, b_psi: 2.2, ..Default::default() }
    }

    #[test]
    fn two_smc_never_changes_gains() {
        let cfg = ControllerConfig::paper(Method::TwoSmc);
        let mut t = TunerState::new(&cfg);
        let g0 = t.gains();
        for k in 0..100 {
            t.step(&cfg, &sample(0.3 * k as f64, 1.0, -0.2, 0.5)).unwrap();
        }
        assert_eq!(t.gains(), g0);
        assert_eq!(t.samples, 100);
    }

    #[test]
    fn standard_bp_moves_each_gain_along_minus_gradient() {
        let cfg = ControllerConfig::paper(Method::StandardBp);
        for (e, s) in [(0.4, 0.7), (-0.4, 0.7), (0.4, -0.7), (-0.4, -0.7)] {
            let mut t = TunerState::new(&cfg);
            let before = t;
            let x = sample(e, s, e, s);
            t.step(&cfg, &x).unwrap();
            let (ge, gc) = gradients(e, s, 1.1, before.eps_z, cfg.smc.beta_z);
            let want_eps = (before.eps_z - 0.01 * ge).clamp(0.0, 10.0);
            let want_c = (before.c_z - 0.01 * gc).clamp(0.05, 10.0);
            assert_eq!(t.eps_z, want_eps);
            assert_eq!(t.c_z, want_c);
            // direction of −gradient
            assert!((t.eps_z - before.eps_z) * ge <= 0.0);
            assert!((t.c_z - before.c_z) * gc <= 0.0);
            assert!(t.c_z > before.c_z, "g_c <= 0 so c grows");
            let (ge, gc) = gradients(e, s, 2.2, before.eps_psi, cfg.smc.beta_psi);
            assert!((t.eps_psi - before.eps_psi) * ge <= 0.0);
            assert!((t.c_psi - before.c_psi) * gc < 0.0);
        }
    }

    #[test]
    fn improved_bp_first_step_is_minus_alpha0_one_minus_eta_gradient() {
        let cfg = ControllerConfig::paper(Method::ImprovedBp);
        let mut t = TunerState::new(&cfg);
        let x = sample(0.5, 0.8, 0.3, -0.2);
        t.step(&cfg, &x).unwrap();
        let (ge, gc) = gradients(0.5, 0.8, 1.1, 0.1, 0.3);
        assert_eq!(t.alpha_z, 0.01);
        assert!((t.eps_z - (0.1 - 0.01 * 0.5 * ge)).abs() < 1e-15);
        assert!((t.c_z - (0.1 - 0.01 * 0.5 * gc)).abs() < 1e-15);
        assert_eq!(t.delta_eps_z, t.eps_z - 0.1);
        assert_eq!(t.e_prev_z, 0.125);
        // second sample with a smaller error: α grows by k_inc, momentum carries the last step
        let before = t;
        let x2 = sample(0.4, 0.8, 0.3, -0.2);
        t.step(&cfg, &x2).unwrap();
        assert!((t.alpha_z - 0.011).abs() < 1e-15);
        let (ge2, _) = gradients(0.4, 0.8, 1.1, before.eps_z, 0.3);
        let want = before.eps_z + 0.5 * before.delta_eps_z - 0.011 * 0.5 * ge2;
        assert!((t.eps_z - want).abs() < 1e-15);
        t.step(&cfg, &sample(0.3, 0.8, 0.3, -0.2)).unwrap();
        assert!((t.alpha_z - 0.0121).abs() < 1e-15);
        // larger error: α shrinks by k_dec but never below α0
        t.step(&cfg, &sample(0.9, 0.8, 0.3, -0.2)).unwrap();
        assert!((t.alpha_z - 0.0121 * 0.9).abs() < 1e-15);
        t.step(&cfg, &sample(1.9, 0.8, 0.3, -0.2)).unwrap();
        assert_eq!(t.alpha_z, 0.01);
    }

    #[test]
    fn tuning_moves_gains_against_gradient_and_never_leaves_bounds() {
        for method in [Method::StandardBp, Method::ImprovedBp] {
            let cfg = ControllerConfig::paper(method);
            let tp = cfg.tuning;
            let mut t = TunerState::new(&cfg);
            // a deterministic pseudo-random sequence of large errors
            let mut r: u64 = 0x2545F4914F6CDD1D;
            let mut next = || {
                r ^= r << 13;
                r ^= r >> 7;
                r ^= r << 17;
                (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            };
            let mut saw_c_max = false;
            for _ in 0..20_000 {
                let x = sample(5.0 * next(), 5.0 * next(), 3.0 * next(), 3.0 * next());
                let before = t;
                t.step(&cfg, &x).unwrap();
                for (v, lo, hi) in [
                    (t.c_z, tp.c_min, tp.c_max),
                    (t.c_psi, tp.c_min, tp.c_max),
                    (t.eps_z, tp.eps_min, tp.eps_max),
                    (t.eps_psi, tp.eps_min, tp.eps_max),
                    (t.alpha_z, tp.alpha_z0, tp.alpha_max * tp.alpha_z0),
                    (t.alpha_psi, tp.alpha_psi0, tp.alpha_max * tp.alpha_psi0),
                ] {
                    assert!(v >= lo && v <= hi, "{method:?}: {v} outside [{lo}, {hi}]");
                }
                saw_c_max |= t.c_z == tp.c_max;
                if method == Method::StandardBp {
                    let (ge, gc) = gradients(x.e_z, x.s_z, x.b_z, before.eps_z, cfg.smc.beta_z);
                    assert!((t.eps_z - before.eps_z) * ge <= 0.0);
                    assert!((t.c_z - before.c_z) * gc <= 0.0);
                }
            }
            assert!(saw_c_max, "{method:?}: large errors drive c_z to its bound");
        }
    }

    #[test]
    fn improved_bp_without_momentum_moves_against_gradient() {
        let mut cfg = ControllerConfig::paper(Method::ImprovedBp);
        cfg.tuning.eta = 0.0;
        let mut t = TunerState::new(&cfg);
        for k in 0..50 {
            let e = 0.1 + 0.01 * k as f64;
            let x = sample(e, -0.5, -e, 0.5);
            let before = t;
            t.step(&cfg, &x).unwrap();
            let (ge, gc) = gradients(x.e_z, x.s_z, x.b_z, before.eps_z, cfg.smc.beta_z);
            assert!((t.eps_z - before.eps_z) * ge <= 0.0);
            assert!((t.c_z - before.c_z) * gc <= 0.0);
            let (ge, gc) = gradients(x.e_psi, x.s_psi, x.b_psi, before.eps_psi, cfg.smc.beta_psi);
            assert!((t.eps_psi - before.eps_psi) * ge <= 0.0);
            assert!((t.c_psi - before.c_psi) * gc <= 0.0);
        }
    }

    #[test]
    fn state_round_trips_bit_exactly_through_f64s() {
        let cfg = ControllerConfig::paper(Method::ImprovedBp);
        let mut t = TunerState::new(&cfg);
        for k in 0..37 {
            t.step(&cfg, &sample(0.01 * k as f64, 0.3, 0.02, -0.1)).unwrap();
        }
        let mut buf = [0.0; N_STATE_F64];
        t.to_f64s(&mut buf).unwrap();
        let back = TunerState::from_f64s(&buf).unwrap();
        assert_eq!(back, t);
        for (a, b) in [back.c_z, back.eps_z, back.delta_c_z].iter().zip([t.c_z, t.eps_z, t.delta_c_z]) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        let mut bad = buf;
        bad[12] = 1.5;
        assert!(TunerState::from_f64s(&bad).is_err());
        bad = buf;
        bad[0] = f64::NAN;
        assert!(TunerState::from_f64s(&bad).unwrap_err().to_string().contains("c_z"));
        assert!(TunerState::from_f64s(&buf[..5]).is_err());
        assert!(t.to_f64s(&mut [0.0; 3]).is_err());
    }

    #[test]
    fn non_finite_sample_is_an_error_and_keeps_state() {
        let cfg = ControllerConfig::paper(Method::ImprovedBp);
        let mut t = TunerState::new(&cfg);
        let before = t;
        let e = t.step(&cfg, &sample(f64::NAN, 0.0, 0.0, 0.0)).unwrap_err();
        assert!(matches!(e, ControlError::NonFiniteTuning { channel: "z", .. }), "{e}");
        assert_eq!(t, before);
    }
}

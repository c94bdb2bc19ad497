//! Measured outputs (docs/plant-options.md §5): the 12 paper states and the body rates p q r,
//! each `truth + bias + σ·n` with n a seeded standard normal, then delayed by `delay` samples.
//!
//! Channels, in this order (the FMU names `meas_x … meas_psi_dot meas_p meas_q meas_r`):
//! `x y z φ θ ψ ẋ ẏ ż φ̇ θ̇ ψ̇ p q r`; σ is given per group (position, angle, velocity,
//! rate), the bias per channel. One sample is taken per communication point; each sample with
//! any σ > 0 draws exactly 15 normals in channel order (channels with σ = 0 draw too, so that
//! changing one group's σ leaves the other channels' noise unchanged). The delay line is a
//! ring buffer of `delay + 1` samples, primed with the first sample: the first `delay` outputs
//! repeat it, then output k is sample k − delay.
#![forbid(unsafe_code)]

use super::rng::Rng;

/// Number of measured channels.
pub const N_CHANNELS: usize = 15;
/// Longest delay, in samples, a [`Sensors`] accepts (it bounds the saved state).
pub const MAX_DELAY_SAMPLES: usize = 100;

/// Channel names (FMU output names without the `meas_` prefix).
pub const CHANNEL_NAMES: [&str; N_CHANNELS] =
    ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot", "p", "q", "r"];

/// Sensor parameters. The default (all zero) measures the truth exactly, without delay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorParams {
    /// Noise standard deviations: position \[m\], angle \[rad\], velocity [m/s], rate [rad/s]
    /// (the last for φ̇ θ̇ ψ̇ and p q r).
    pub sigma_pos: f64,
    pub sigma_angle: f64,
    pub sigma_vel: f64,
    pub sigma_rate: f64,
    /// Constant bias per channel, in channel order.
    pub bias: [f64; N_CHANNELS],
    /// Delay in samples (0 ..= [`MAX_DELAY_SAMPLES`]).
    pub delay: usize,
    pub seed: u64,
}

impl SensorParams {
    pub const PERFECT: SensorParams = SensorParams {
        sigma_pos: 0.0,
        sigma_angle: 0.0,
        sigma_vel: 0.0,
        sigma_rate: 0.0,
        bias: [0.0; N_CHANNELS],
        delay: 0,
        seed: 1,
    };

    /// σ of each channel.
    pub fn sigmas(&self) -> [f64; N_CHANNELS] {
        let mut s = [0.0; N_CHANNELS];
        for (i, si) in s.iter_mut().enumerate() {
            *si = match i {
                0..=2 => self.sigma_pos,
                3..=5 => self.sigma_angle,
                6..=8 => self.sigma_vel,
                _ => self.sigma_rate,
            };
        }
        s
    }

    pub fn is_noisy(&self) -> bool {
        self.sigmas().iter().any(|s| *s != 0.0)
    }

    /// True when the measurement is the truth: no noise, no bias, no delay.
    pub fn is_transparent(&self) -> bool {
        !self.is_noisy() && self.bias.iter().all(|b| *b == 0.0) && self.delay == 0
    }

    /// The same bias for the channels of one group (0 position, 1 angle, 2 velocity, 3 rate).
    pub fn with_group_bias(mut self, group: usize, bias: f64) -> SensorParams {
        let range = match group {
            0 => 0..3,
            1 => 3..6,
            2 => 6..9,
            _ => 9..15,
        };
        for i in range {
            self.bias[i] = bias;
        }
        self
    }

    pub fn validate(&self) -> Result<(), String> {
        if !self.sigmas().iter().all(|s| *s >= 0.0 && s.is_finite()) {
            return Err("sensor noise σ must be finite and >= 0".into());
        }
        if !self.bias.iter().all(|b| b.is_finite()) {
            return Err("sensor biases must be finite".into());
        }
        if self.delay > MAX_DELAY_SAMPLES {
            return Err(format!("sensor delay = {} samples exceeds the maximum {MAX_DELAY_SAMPLES}", self.delay));
        }
        Ok(())
    }
}

/// The sensor model's state: generator, delay line and the current output.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensors {
    params: SensorParams,
    sigma: [f64; N_CHANNELS],
    noisy: bool,
    rng: Rng,
    buffer: Vec<[f64; N_CHANNELS]>,
    head: usize,
    current: [f64; N_CHANNELS],
}

impl Sensors {
    /// The most values [`Sensors::save`] writes (a delay line of the maximum length).
    pub const N_SAVE_F64: usize = Rng::N_SAVE_F64 + 1 + N_CHANNELS * (MAX_DELAY_SAMPLES + 2);

    /// The values [`Sensors::save`] writes for these parameters: the generator, the head, the
    /// current output and the delay line of `delay + 1` samples.
    pub fn save_len(&self) -> usize {
        Rng::N_SAVE_F64 + 1 + N_CHANNELS * (self.buffer.len() + 1)
    }

    /// The sensors primed with a first sample of `truth`. `params` must be valid.
    pub fn new(params: SensorParams, truth: &[f64; N_CHANNELS]) -> Sensors {
        let mut s = Sensors {
            params,
            sigma: params.sigmas(),
            noisy: params.is_noisy(),
            rng: Rng::new(params.seed),
            buffer: vec![[0.0; N_CHANNELS]; params.delay + 1],
            head: 0,
            current: [0.0; N_CHANNELS],
        };
        let first = s.corrupt(truth);
        s.buffer.fill(first);
        s.current = first;
        s
    }

    #[inline]
    fn corrupt(&mut self, truth: &[f64; N_CHANNELS]) -> [f64; N_CHANNELS] {
        let mut m = *truth;
        for ((mi, bias), sigma) in m.iter_mut().zip(&self.params.bias).zip(&self.sigma) {
            *mi += bias;
            if self.noisy {
                *mi += sigma * self.rng.normal();
            }
        }
        m
    }

    /// Take a sample of `truth`; returns (and keeps) the delayed measurement.
    #[inline]
    pub fn sample(&mut self, truth: &[f64; N_CHANNELS]) -> [f64; N_CHANNELS] {
        let m = self.corrupt(truth);
        let len = self.buffer.len();
        self.buffer[self.head] = m;
        // With len = delay + 1, the slot after the one just written is the oldest.
        self.head = (self.head + 1) % len;
        self.current = self.buffer[self.head];
        self.current
    }

    /// The current (delayed) measurement.
    #[inline]
    pub fn measured(&self) -> &[f64; N_CHANNELS] {
        &self.current
    }

    pub fn params(&self) -> &SensorParams {
        &self.params
    }

    pub fn save(&self, out: &mut Vec<f64>) {
        self.rng.save(out);
        out.push(self.head as f64);
        out.extend_from_slice(&self.current);
        out.extend_from_slice(self.buffer.as_flattened());
    }

    /// Restore what [`Sensors::save`] wrote into sensors built with the same parameters.
    pub fn load(&mut self, v: &[f64]) -> Result<(), String> {
        if v.len() != self.save_len() {
            return Err(format!("sensor state: {} values, expected {}", v.len(), self.save_len()));
        }
        let (rng, rest) = v.split_at(Rng::N_SAVE_F64);
        let rng = Rng::load(rng)?;
        let head = rest[0];
        if !(head >= 0.0 && head.fract() == 0.0 && (head as usize) < self.buffer.len()) {
            return Err(format!("sensor state: ring buffer index {head} out of range"));
        }
        if !rest[1..].iter().all(|x| x.is_finite()) {
            return Err("sensor state: non-finite value".into());
        }
        self.rng = rng;
        self.head = head as usize;
        self.current.copy_from_slice(&rest[1..1 + N_CHANNELS]);
        let len = self.buffer.len();
        for (i, b) in self.buffer.iter_mut().enumerate().take(len) {
            let at = 1 + N_CHANNELS * (i + 1);
            b.copy_from_slice(&rest[at..at + N_CHANNELS]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(k: usize) -> [f64; N_CHANNELS] {
        let mut t = [0.0; N_CHANNELS];
        for (i, ti) in t.iter_mut().enumerate() {
            *ti = (k as f64 * 0.01 + i as f64).sin();
        }
        t
    }

    fn noisy(seed: u64, delay: usize) -> SensorParams {
        SensorParams {
            sigma_pos: 0.005,
            sigma_angle: 0.0087,
            sigma_vel: 0.03,
            sigma_rate: 0.02,
            bias: [0.0; N_CHANNELS],
            delay,
            seed,
        }
    }

    fn run(p: SensorParams, n: usize) -> Vec<[f64; N_CHANNELS]> {
        let mut s = Sensors::new(p, &truth(0));
        let mut out = vec![*s.measured()];
        for k in 1..n {
            out.push(s.sample(&truth(k)));
        }
        out
    }

    fn bits(v: &[[f64; N_CHANNELS]]) -> Vec<u64> {
        v.iter().flatten().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn perfect_sensors_measure_the_truth() {
        let out = run(SensorParams::PERFECT, 50);
        for (k, m) in out.iter().enumerate() {
            assert_eq!(*m, truth(k));
        }
    }

    #[test]
    fn seeds_reproduce_and_different_seeds_differ() {
        assert_eq!(bits(&run(noisy(5, 0), 200)), bits(&run(noisy(5, 0), 200)));
        let (a, b) = (run(noisy(5, 0), 200), run(noisy(6, 0), 200));
        assert!(a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| x != y));
    }

    #[test]
    fn sample_mean_and_variance_match_bias_and_sigma() {
        // On a constant truth, each channel's n samples are iid N(truth + bias, σ²): the mean
        // has standard error σ/√n and the variance σ²·√(2/n). Tolerance 4.5 standard errors
        // per channel (15 channels × 2 checks: chance failure ~1e-4 for a random seed; the
        // seed is fixed, so the test is deterministic).
        let n = 200_000;
        let p = SensorParams { bias: [0.01; N_CHANNELS], ..noisy(77, 3) }.with_group_bias(3, -0.05);
        let sig = p.sigmas();
        let t = truth(0);
        let mut s = Sensors::new(p, &t);
        let mut s1 = [0.0; N_CHANNELS];
        let mut s2 = [0.0; N_CHANNELS];
        for _ in 0..n {
            let m = s.sample(&t);
            for i in 0..N_CHANNELS {
                let e = m[i] - t[i];
                s1[i] += e;
                s2[i] += e * e;
            }
        }
        let nf = n as f64;
        for i in 0..N_CHANNELS {
            let mean = s1[i] / nf;
            let var = s2[i] / nf - mean * mean;
            let se = sig[i] / nf.sqrt();
            assert!((mean - p.bias[i]).abs() < 4.5 * se, "{}: mean {mean} vs bias {}", CHANNEL_NAMES[i], p.bias[i]);
            assert!(
                (var - sig[i] * sig[i]).abs() < 4.5 * sig[i] * sig[i] * (2.0 / nf).sqrt(),
                "{}: var {var}",
                CHANNEL_NAMES[i]
            );
        }
        assert_eq!(p.bias[9..], [-0.05; 6]);
    }

    #[test]
    fn delay_shifts_by_exactly_n_samples() {
        for d in [1usize, 2, 7] {
            let a = run(noisy(9, 0), 100);
            let b = run(noisy(9, d), 100);
            for k in 0..100 {
                // Sample k of the delayed sensor is sample k − d of the undelayed one, bit for
                // bit (the same noise draws), and the primed first sample before that.
                assert_eq!(bits(&b[k..k + 1]), bits(&a[k.saturating_sub(d)..k.saturating_sub(d) + 1]), "d={d} k={k}");
            }
        }
    }

    #[test]
    fn save_and_load_continue_bit_for_bit() {
        let p = noisy(21, 4);
        let mut s = Sensors::new(p, &truth(0));
        for k in 1..37 {
            s.sample(&truth(k));
        }
        let mut saved = Vec::new();
        s.save(&mut saved);
        assert_eq!(saved.len(), 11 + 15 * (4 + 2));
        assert!(saved.len() <= Sensors::N_SAVE_F64);
        let mut back = Sensors::new(p, &truth(0));
        back.load(&saved).unwrap();
        assert_eq!(back, s);
        for k in 37..80 {
            assert_eq!(bits(&[s.sample(&truth(k))]), bits(&[back.sample(&truth(k))]));
        }
        let mut bad = saved.clone();
        bad[Rng::N_SAVE_F64] = 99.0;
        assert!(back.load(&bad).is_err());
        assert!(SensorParams { delay: MAX_DELAY_SAMPLES + 1, ..p }.validate().is_err());
    }
}

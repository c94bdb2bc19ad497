//! The study's per-run metrics (docs/metrics.md, "Study"), accumulated sample by sample.
#![forbid(unsafe_code)]

/// A run is counted as diverged, and stopped, at the first sample whose 3-D position error
/// |p_d − p| exceeds this \[m\] (more than ten times the extent of the Table 3 path).
pub const DIVERGENCE_BOUND_M: f64 = 10.0;
/// The high-pass corner of the chattering metric \[Hz\].
pub const HF_CORNER_HZ: f64 = 5.0;
/// Samples with t below this are filtered but not counted in the chattering metric \[s\].
pub const HF_SETTLE_S: f64 = 1.0;

/// A second-order Butterworth high-pass, discretised by the bilinear transform with the
/// corner pre-warped (so the digital filter is exactly −3 dB at the corner), run causally
/// (direct form II transposed) from zero state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Highpass2 {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Highpass2 {
    /// Corner `f_c_hz` at sample period `period_s` (f_c below the Nyquist frequency).
    pub fn new(f_c_hz: f64, period_s: f64) -> Highpass2 {
        let k = (std::f64::consts::PI * f_c_hz * period_s).tan();
        let r2 = std::f64::consts::SQRT_2;
        let n = 1.0 / (1.0 + r2 * k + k * k);
        Highpass2 { b: [n, -2.0 * n, n], a: [2.0 * (k * k - 1.0) * n, (1.0 - r2 * k + k * k) * n], z: [0.0; 2] }
    }

    /// The next output for input `x`.
    pub fn push(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// |H(e^{iωT})| at frequency `f_hz` (sample period `period_s`).
    pub fn gain(&self, f_hz: f64, period_s: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz * period_s;
        // H = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²), z⁻¹ = e^{−iw}
        let poly = |c0: f64, c1: f64, c2: f64| {
            let re = c0 + c1 * w.cos() + c2 * (2.0 * w).cos();
            let im = -c1 * w.sin() - c2 * (2.0 * w).sin();
            (re * re + im * im).sqrt()
        };
        poly(self.b[0], self.b[1], self.b[2]) / poly(1.0, self.a[0], self.a[1])
    }
}

/// The metrics of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunMetrics {
    /// Samples recorded (up to and including the divergence sample).
    pub samples: u64,
    /// RMS over the samples of the 3-D position error |p_d − p| \[m\].
    pub rms_e: f64,
    /// max |z_d − z| \[m\].
    pub max_ez: f64,
    /// RMS of the high-passed U1 over the samples with t ≥ 1 s \[N\] (NaN if none).
    pub hf_u1: f64,
    /// Fraction of samples at which the mixer saturated (None under direct actuation).
    pub sat_fraction: Option<f64>,
    /// Time of divergence \[s\] and why (the error bound, or a refused step).
    pub diverged: Option<(f64, String)>,
}

/// Accumulates [`RunMetrics`] over the samples of one run.
pub struct MetricsAcc {
    period_s: f64,
    rotors: bool,
    n: u64,
    sum_e2: f64,
    max_ez: f64,
    hp: Highpass2,
    hf_n: u64,
    hf_sum2: f64,
    sat: u64,
    diverged: Option<(f64, String)>,
}

impl MetricsAcc {
    /// For a run at sample period `period_s`; `rotors`: rotor actuation (saturation counted).
    pub fn new(period_s: f64, rotors: bool) -> MetricsAcc {
        MetricsAcc {
            period_s,
            rotors,
            n: 0,
            sum_e2: 0.0,
            max_ez: 0.0,
            hp: Highpass2::new(HF_CORNER_HZ, period_s),
            hf_n: 0,
            hf_sum2: 0.0,
            sat: 0,
            diverged: None,
        }
    }

    /// Sample k at t_k = k·T: error p_d − p (true position), U1, mixer saturated. Returns false
    /// when the run has diverged (|e| > [`DIVERGENCE_BOUND_M`]) and must stop.
    pub fn push(&mut self, k: u64, e: [f64; 3], u1: f64, saturated: bool) -> bool {
        let t = k as f64 * self.period_s;
        let e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        self.n += 1;
        self.sum_e2 += e2;
        self.max_ez = self.max_ez.max(e[2].abs());
        let y = self.hp.push(u1);
        if t >= HF_SETTLE_S {
            self.hf_n += 1;
            self.hf_sum2 += y * y;
        }
        self.sat += u64::from(saturated);
        let ok = e2.sqrt() <= DIVERGENCE_BOUND_M;
        if !ok {
            self.diverged = Some((t, format!("|e| = {:.3e} m > {DIVERGENCE_BOUND_M} m", e2.sqrt())));
        }
        ok
    }

    /// The loop refused the step after sample k.
    pub fn refused(&mut self, k: u64, why: &str) {
        self.diverged = Some((k as f64 * self.period_s, format!("step refused: {why}")));
    }

    pub fn finish(self) -> RunMetrics {
        let n = self.n.max(1) as f64;
        RunMetrics {
            samples: self.n,
            rms_e: (self.sum_e2 / n).sqrt(),
            max_ez: self.max_ez,
            hf_u1: if self.hf_n == 0 { f64::NAN } else { (self.hf_sum2 / self.hf_n as f64).sqrt() },
            sat_fraction: self.rotors.then(|| self.sat as f64 / n),
            diverged: self.diverged,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DC gain 0 (exactly: b0 + b1 + b2 = 0), −3 dB at the corner (pre-warped: exact to
    /// rounding, 1e-12), and gain 1 well above it: at 100 Hz the analogue Butterworth gives
    /// 1/√(1 + (5/100)⁴) = 1 − 3.1e-6 and the warped digital filter is nearer 1 still, so
    /// within 1e-5. Checked at each study sample period.
    #[test]
    fn highpass_gain_at_dc_corner_and_well_above() {
        for period in [1e-3, 2e-3, 4e-3] {
            let f = Highpass2::new(5.0, period);
            assert_eq!(f.b[0] + f.b[1] + f.b[2], 0.0);
            assert!(f.gain(0.0, period) < 1e-15);
            assert!((f.gain(5.0, period) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "{period}");
            assert!((f.gain(100.0, period) - 1.0).abs() < 1e-5, "{}", f.gain(100.0, period));
            assert!(f.gain(0.5, period) < 0.011); // (0.5/5)² = 0.01, to first order
        }
    }

    /// The same in the time domain: a constant is removed, a 5 Hz sine comes out at 1/√2 of
    /// its RMS and a 100 Hz sine at its RMS (after a 2 s transient; 3e-3 covers the
    /// discretisation of the RMS over whole periods sampled at 1 kHz).
    #[test]
    fn highpass_filters_sines_as_its_gain_says() {
        let period = 1e-3;
        for (f_hz, want) in [(0.0, 0.0), (5.0, std::f64::consts::FRAC_1_SQRT_2), (100.0, 1.0)] {
            let mut hp = Highpass2::new(5.0, period);
            let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
            for k in 0..6000 {
                let t = k as f64 * period;
                let x = if f_hz == 0.0 { 3.0 } else { (2.0 * std::f64::consts::PI * f_hz * t).sin() };
                let y = hp.push(x);
                if k >= 2000 {
                    sx += x * x;
                    sy += y * y;
                    n += 1;
                }
            }
            let ratio = (sy / n as f64).sqrt() / (sx / n as f64).sqrt();
            assert!((ratio - want).abs() < 3e-3, "{f_hz} Hz: {ratio}");
        }
    }

    #[test]
    fn accumulator_stops_at_the_bound_and_counts_saturation() {
        let mut a = MetricsAcc::new(0.5, true);
        assert!(a.push(0, [3.0, 4.0, 0.0], 1.0, true));
        assert!(a.push(1, [0.0, 0.0, -2.0], 1.0, false));
        assert!(!a.push(2, [0.0, 0.0, 11.0], 1.0, false));
        let m = a.finish();
        assert_eq!(m.samples, 3);
        assert_eq!(m.rms_e, ((25.0 + 4.0 + 121.0) / 3.0f64).sqrt());
        assert_eq!(m.max_ez, 11.0);
        assert_eq!(m.sat_fraction, Some(1.0 / 3.0));
        assert_eq!(m.diverged.as_ref().map(|d| d.0), Some(1.0));
        assert_eq!(MetricsAcc::new(1e-3, false).finish().sat_fraction, None);
    }
}

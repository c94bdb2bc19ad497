//! Wind (docs/plant-options.md §4): the host's inputs `wind_x wind_y wind_z` plus an internal
//! model, all in the WORLD frame [m/s]:
//!
//! ```text
//! w(t) = w_host + w_mean + w_gust(t) + w_turb(t)
//! w_gust(t) = A/2 · (1 − cos(2π (t − t_g)/d_g))   for t_g ≤ t ≤ t_g + d_g, else 0   (per axis A)
//! ```
//!
//! Turbulence is Dryden, MIL-F-8785C form, with intensity σ and length scale L per component
//! (u longitudinal, v lateral, w vertical) and the speed V at which the frozen turbulence field
//! passes the vehicle (for a hovering vehicle: the mean wind speed). Autocorrelations in time
//! (ξ = V|τ|/L):
//!
//! ```text
//! R_u(τ) = σ_u² e^(−ξ)                    (first order:  H_u(s) ∝ 1/(1 + T s),  T = L_u/V)
//! R_v(τ) = σ_v² e^(−ξ) (1 − ξ/2)          (second order: H_v(s) ∝ (1 + √3 T s)/(1 + T s)²)
//! R_w(τ) likewise with σ_w, L_w
//! ```
//!
//! Discretisation: EXACT for a fixed sample step Δ (parameter `sample_s`). The first-order
//! component is the AR(1) process `x ← e^(−aΔ) x + σ √(1 − e^(−2aΔ)) n` (a = V/L). The
//! second-order one is the state-space filter `ẋ1 = −a x1 + a x2, ẋ2 = −a x2 + η`,
//! `y = σ √a [(1 − √3) x1 + √3 x2]`, discretised with `Φ = e^(AΔ)` and the exact noise
//! covariance `Q = ∫₀^Δ e^(As) B Bᵀ e^(Aᵀs) ds` (Cholesky factor, two normals a sample), so
//! the samples have exactly the autocorrelations above at lags kΔ. Both start from a draw of
//! the stationary distribution (no transient). [`DrydenForm::FirstOrder`] uses the
//! first-order form for all three components instead. Samples are held between sample times:
//! the value at time t is sample ⌊t/Δ⌋.
#![forbid(unsafe_code)]

use super::rng::Rng;
use super::StepError;

/// A 1 − cosine gust (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GustParams {
    /// Start time t_g \[s\].
    pub start_s: f64,
    /// Duration d_g \[s\] (> 0 when any amplitude is non-zero).
    pub duration_s: f64,
    /// Peak velocity per world axis [m/s], reached at t_g + d_g/2.
    pub amplitude: [f64; 3],
}

impl GustParams {
    pub const NONE: GustParams = GustParams { start_s: 0.0, duration_s: 1.0, amplitude: [0.0; 3] };

    pub fn is_active(&self) -> bool {
        self.amplitude.iter().any(|a| *a != 0.0)
    }

    /// The gust velocity at time `t` \[s\].
    #[inline]
    pub fn velocity(&self, t: f64) -> [f64; 3] {
        let s = (t - self.start_s) / self.duration_s;
        if !(0.0..=1.0).contains(&s) || !self.is_active() {
            return [0.0; 3];
        }
        let shape = 0.5 * (1.0 - crate::fmath::cos(2.0 * std::f64::consts::PI * s));
        self.amplitude.map(|a| a * shape)
    }
}

/// Which shaping filters the Dryden turbulence uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DrydenForm {
    /// 1: MIL-F-8785C: first order for u, second order for v and w (the default).
    MilF8785c,
    /// 2: first order for all three (R(τ) = σ² e^(−V|τ|/L) on each axis).
    FirstOrder,
}

impl DrydenForm {
    pub fn from_i32(v: i32) -> Option<DrydenForm> {
        match v {
            1 => Some(DrydenForm::MilF8785c),
            2 => Some(DrydenForm::FirstOrder),
            _ => None,
        }
    }
}

/// Dryden turbulence parameters. All σ = 0 (the default) turns turbulence off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenParams {
    /// Intensities σ_u, σ_v, σ_w [m/s].
    pub sigma: [f64; 3],
    /// Length scales L_u, L_v, L_w \[m\].
    pub length_m: [f64; 3],
    /// Speed V of the turbulence field past the vehicle [m/s].
    pub airspeed_m_s: f64,
    /// Sample step Δ \[s\].
    pub sample_s: f64,
    pub seed: u64,
    pub form: DrydenForm,
}

impl DrydenParams {
    pub const NONE: DrydenParams = DrydenParams {
        sigma: [0.0; 3],
        length_m: [100.0; 3],
        airspeed_m_s: 5.0,
        sample_s: 1e-2,
        seed: 1,
        form: DrydenForm::MilF8785c,
    };

    pub fn is_active(&self) -> bool {
        self.sigma.iter().any(|s| *s != 0.0)
    }

    pub fn validate(&self) -> Result<(), String> {
        if !self.sigma.iter().all(|s| *s >= 0.0 && s.is_finite()) {
            return Err(format!("turbulence intensities {:?} m/s must be finite and >= 0", self.sigma));
        }
        if !self.is_active() {
            return Ok(());
        }
        if !self.length_m.iter().all(|l| *l > 0.0 && l.is_finite()) {
            return Err(format!("turbulence length scales {:?} m must be finite and > 0", self.length_m));
        }
        if !(self.airspeed_m_s > 0.0 && self.airspeed_m_s.is_finite()) {
            return Err(format!("turbulence airspeed V = {} m/s must be finite and > 0", self.airspeed_m_s));
        }
        if !(self.sample_s > 0.0 && self.sample_s.is_finite()) {
            return Err(format!("turbulence sample step = {} s must be finite and > 0", self.sample_s));
        }
        Ok(())
    }

    /// MIL-F-8785C low-altitude intensities and scales (valid for 10 ft < h < 1000 ft; h is
    /// clamped to that range) at height `height_m` with wind speed `w20_m_s` at 20 ft:
    /// `L_w = h`, `L_u = L_v = h/(0.177 + 0.000823 h)^1.2`, `σ_w = 0.1 W20`,
    /// `σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4` (h in feet in the formulas).
    pub fn mil_f_8785c_low_altitude(height_m: f64, w20_m_s: f64) -> ([f64; 3], [f64; 3]) {
        const FT: f64 = 0.3048;
        let h = (height_m / FT).clamp(10.0, 1000.0);
        let base = 0.177 + 0.000823 * h;
        let l_uv = h / crate::fmath::powf(base, 1.2) * FT;
        let sigma_w = 0.1 * w20_m_s;
        let sigma_uv = sigma_w / crate::fmath::powf(base, 0.4);
        ([sigma_uv, sigma_uv, sigma_w], [l_uv, l_uv, h * FT])
    }
}

/// Everything of the wind model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindParams {
    /// Mean wind [m/s], world frame.
    pub mean: [f64; 3],
    pub gust: GustParams,
    pub turbulence: DrydenParams,
}

impl WindParams {
    pub const NONE: WindParams = WindParams { mean: [0.0; 3], gust: GustParams::NONE, turbulence: DrydenParams::NONE };

    pub fn validate(&self) -> Result<(), String> {
        if !self.mean.iter().all(|v| v.is_finite()) {
            return Err(format!("mean wind {:?} must be finite", self.mean));
        }
        let g = &self.gust;
        if !(g.start_s.is_finite() && g.amplitude.iter().all(|a| a.is_finite())) {
            return Err("gust start and amplitudes must be finite".into());
        }
        if g.is_active() && !(g.duration_s > 0.0 && g.duration_s.is_finite()) {
            return Err(format!("gust duration = {} s must be finite and > 0", g.duration_s));
        }
        self.turbulence.validate()
    }
}

/// One shaping filter, discretised for the sample step: x ← Φ x + C n, y = o·x, where n has
/// `order` standard normal components.
#[derive(Clone, Copy, Debug, PartialEq)]
struct AxisFilter {
    order: usize,
    phi: [[f64; 2]; 2],
    chol: [[f64; 2]; 2],
    /// Cholesky factor of the stationary covariance (for the first draw).
    chol0: [[f64; 2]; 2],
    out: [f64; 2],
}

/// g_j(x) = ∫₀¹ u^j e^(−x u) du for j = 0, 1, 2 (series below 0.5, closed form above: no
/// cancellation either way).
fn moment_integrals(x: f64) -> [f64; 3] {
    if x < 0.5 {
        let mut g = [0.0; 3];
        let mut term = 1.0; // (−x)^k / k!
        for k in 0..40 {
            for (j, gj) in g.iter_mut().enumerate() {
                *gj += term / (k + j + 1) as f64;
            }
            term *= -x / (k + 1) as f64;
        }
        g
    } else {
        let e = crate::fmath::exp(-x);
        [(1.0 - e) / x, (1.0 - e * (1.0 + x)) / (x * x), (2.0 - e * (x * x + 2.0 * x + 2.0)) / (x * x * x)]
    }
}

impl AxisFilter {
    fn first_order(sigma: f64, a: f64, dt: f64) -> AxisFilter {
        let e = crate::fmath::exp(-a * dt);
        let gain = sigma * (-crate::fmath::exp_m1(-2.0 * a * dt)).sqrt();
        AxisFilter {
            order: 1,
            phi: [[e, 0.0], [0.0, 0.0]],
            chol: [[gain, 0.0], [0.0, 0.0]],
            chol0: [[sigma, 0.0], [0.0, 0.0]],
            out: [1.0, 0.0],
        }
    }

    fn second_order(sigma: f64, a: f64, dt: f64) -> AxisFilter {
        let e = crate::fmath::exp(-a * dt);
        // Q = ∫₀^Δ e^(−2as) [[a²s², as], [as, 1]] ds, with s = Δu.
        let g = moment_integrals(2.0 * a * dt);
        let q11 = a * a * dt * dt * dt * g[2];
        let q12 = a * dt * dt * g[1];
        let q22 = dt * g[0];
        let l11 = q11.sqrt();
        let l21 = q12 / l11;
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        // Stationary covariance (1/(4a)) [[1, 1], [1, 2]]: Cholesky c·[[1, 0], [1, 1]].
        let c = 0.5 / a.sqrt();
        let k = sigma * a.sqrt();
        let s3 = 3f64.sqrt();
        AxisFilter {
            order: 2,
            phi: [[e, e * a * dt], [0.0, e]],
            chol: [[l11, 0.0], [l21, l22]],
            chol0: [[c, 0.0], [c, c]],
            out: [k * (1.0 - s3), k * s3],
        }
    }

    #[inline]
    fn draw(&self, rng: &mut Rng, chol: &[[f64; 2]; 2]) -> [f64; 2] {
        if self.order == 1 {
            [chol[0][0] * rng.normal(), 0.0]
        } else {
            let (n1, n2) = (rng.normal(), rng.normal());
            [chol[0][0] * n1, chol[1][0] * n1 + chol[1][1] * n2]
        }
    }

    #[inline]
    fn step(&self, x: &mut [f64; 2], rng: &mut Rng) {
        let n = self.draw(rng, &self.chol);
        let x0 = self.phi[0][0] * x[0] + self.phi[0][1] * x[1] + n[0];
        let x1 = self.phi[1][0] * x[0] + self.phi[1][1] * x[1] + n[1];
        *x = [x0, x1];
    }

    #[inline]
    fn output(&self, x: &[f64; 2]) -> f64 {
        self.out[0] * x[0] + self.out[1] * x[1]
    }
}

/// Most turbulence samples one step may generate (a bound on the work, like
/// [`super::MAX_SUBSTEPS`]).
pub const MAX_TURBULENCE_SAMPLES_PER_STEP: i64 = 10_000_000;

/// Index of the turbulence sample in force at time `t` (⌊t/Δ⌋, with a relative slack so that
/// t = kΔ computed as a product or a sum of steps lands on k).
#[inline]
fn sample_index(t: f64, dt: f64) -> i64 {
    (t / dt + 1e-9).floor() as i64
}

/// The Dryden turbulence generator: three shaping filters, a seeded generator and the index of
/// the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turbulence {
    params: DrydenParams,
    filters: [AxisFilter; 3],
    /// Filter states of u, v, w.
    x: [[f64; 2]; 3],
    n: i64,
    rng: Rng,
}

impl Turbulence {
    /// Values [`Turbulence::save`] writes.
    pub const N_SAVE_F64: usize = 1 + 6 + Rng::N_SAVE_F64;

    /// The generator at time `t0`: sample ⌊t0/Δ⌋ drawn from the stationary distribution.
    pub fn new(params: DrydenParams, t0: f64) -> Turbulence {
        let dt = params.sample_s;
        let filters = [0, 1, 2].map(|i| {
            let a = params.airspeed_m_s / params.length_m[i];
            if i == 0 || params.form == DrydenForm::FirstOrder {
                AxisFilter::first_order(params.sigma[i], a, dt)
            } else {
                AxisFilter::second_order(params.sigma[i], a, dt)
            }
        });
        let mut rng = Rng::new(params.seed);
        let x = [0, 1, 2].map(|i| filters[i].draw(&mut rng, &filters[i].chol0));
        Turbulence { params, filters, x, n: sample_index(t0, dt), rng }
    }

    /// The current sample (u, v, w) [m/s].
    #[inline]
    pub fn components(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.filters[i].output(&self.x[i]))
    }

    /// Index of the current sample.
    pub fn sample(&self) -> i64 {
        self.n
    }

    /// Generate the next sample.
    #[inline]
    pub fn next(&mut self) {
        for i in 0..3 {
            self.filters[i].step(&mut self.x[i], &mut self.rng);
        }
        self.n += 1;
    }

    /// Bring the generator to the sample in force at time `t` (never backwards).
    pub fn advance_to(&mut self, t: f64) -> Result<(), StepError> {
        let target = sample_index(t, self.params.sample_s);
        if target - self.n > MAX_TURBULENCE_SAMPLES_PER_STEP {
            return Err(StepError::TooManySubsteps {
                h_s: t - self.n as f64 * self.params.sample_s,
                max_step_s: self.params.sample_s,
            });
        }
        while self.n < target {
            self.next();
        }
        Ok(())
    }

    pub fn save(&self, out: &mut Vec<f64>) {
        out.push(self.n as f64);
        out.extend_from_slice(self.x.as_flattened());
        self.rng.save(out);
    }

    /// Restore what [`Turbulence::save`] wrote into a generator built with the same parameters.
    pub fn load(&mut self, v: &[f64]) -> Result<(), String> {
        if v.len() != Self::N_SAVE_F64 {
            return Err(format!("turbulence state: {} values, expected {}", v.len(), Self::N_SAVE_F64));
        }
        if !(v[0].fract() == 0.0 && v[0].abs() < 9.0e15 && v[1..7].iter().all(|x| x.is_finite())) {
            return Err("turbulence state: bad sample index or filter state".into());
        }
        self.n = v[0] as i64;
        self.x = [[v[1], v[2]], [v[3], v[4]], [v[5], v[6]]];
        self.rng = Rng::load(&v[7..])?;
        Ok(())
    }
}

/// The internal wind model: mean, gust and (optional) turbulence, with the turbulence axes
/// turned to the heading of the horizontal mean wind (u along it, v to its left, w up; world x
/// when there is no horizontal mean wind).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    pub params: WindParams,
    heading: (f64, f64),
    turbulence: Option<Turbulence>,
}

impl Wind {
    /// Values [`Wind::save`] writes (the same with or without turbulence).
    pub const N_SAVE_F64: usize = Turbulence::N_SAVE_F64;

    pub fn new(params: WindParams, t0: f64) -> Wind {
        let [mx, my, _] = params.mean;
        let hn = (mx * mx + my * my).sqrt();
        let heading = if hn > 0.0 { (mx / hn, my / hn) } else { (1.0, 0.0) };
        let turbulence = params.turbulence.is_active().then(|| Turbulence::new(params.turbulence, t0));
        Wind { params, heading, turbulence }
    }

    pub fn turbulence(&self) -> Option<&Turbulence> {
        self.turbulence.as_ref()
    }

    /// True when there is turbulence to advance (the rest of the wind has no state).
    #[inline]
    pub fn has_turbulence(&self) -> bool {
        self.turbulence.is_some()
    }

    /// Bring the turbulence to time `t`.
    #[inline]
    pub fn advance_to(&mut self, t: f64) -> Result<(), StepError> {
        match &mut self.turbulence {
            Some(tb) => tb.advance_to(t),
            None => Ok(()),
        }
    }

    /// The current turbulence sample in the world frame [m/s].
    #[inline]
    pub fn turbulence_world(&self) -> [f64; 3] {
        match &self.turbulence {
            Some(tb) => {
                let [u, v, w] = tb.components();
                let (c, s) = self.heading;
                [c * u - s * v, s * u + c * v, w]
            }
            None => [0.0; 3],
        }
    }

    /// Mean plus the current turbulence sample: the part held over an integration step.
    #[inline]
    pub fn held(&self) -> [f64; 3] {
        let t = self.turbulence_world();
        [0, 1, 2].map(|i| self.params.mean[i] + t[i])
    }

    /// The internal wind at time `t` (mean + gust(t) + turbulence in force).
    pub fn at(&self, t: f64) -> [f64; 3] {
        let h = self.held();
        let g = self.params.gust.velocity(t);
        [h[0] + g[0], h[1] + g[1], h[2] + g[2]]
    }

    pub fn save(&self, out: &mut Vec<f64>) {
        match &self.turbulence {
            Some(tb) => tb.save(out),
            None => out.extend_from_slice(&[0.0; Self::N_SAVE_F64]),
        }
    }

    pub fn load(&mut self, v: &[f64]) -> Result<(), String> {
        match &mut self.turbulence {
            Some(tb) => tb.load(v),
            None if v.len() == Self::N_SAVE_F64 => Ok(()),
            None => Err(format!("wind state: {} values, expected {}", v.len(), Self::N_SAVE_F64)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gust_is_one_minus_cosine() {
        let g = GustParams { start_s: 2.0, duration_s: 1.0, amplitude: [3.0, 0.0, -1.0] };
        assert_eq!(g.velocity(1.99), [0.0; 3]);
        assert_eq!(g.velocity(3.01), [0.0; 3]);
        let peak = g.velocity(2.5);
        assert!((peak[0] - 3.0).abs() < 1e-15 && (peak[2] + 1.0).abs() < 1e-15);
        let q = g.velocity(2.25); // a quarter: (1 − cos(π/2))/2 = 1/2
        assert!((q[0] - 1.5).abs() < 1e-15, "{q:?}");
        assert!(g.velocity(2.0)[0].abs() < 1e-15 && g.velocity(3.0)[0].abs() < 1e-15);
    }

    #[test]
    fn moment_integrals_series_and_closed_form_agree() {
        // At the switch-over both forms are accurate: compare them there, and the series
        // against the x → 0 limits 1, 1/2, 1/3.
        let x: f64 = 0.5;
        let e = (-x).exp();
        let closed =
            [(1.0 - e) / x, (1.0 - e * (1.0 + x)) / (x * x), (2.0 - e * (x * x + 2.0 * x + 2.0)) / (x * x * x)];
        let series = moment_integrals(0.5 - 1e-300);
        for j in 0..3 {
            assert!((closed[j] - series[j]).abs() < 1e-14, "{j}: {} vs {}", closed[j], series[j]);
        }
        let zero = moment_integrals(0.0);
        assert_eq!(zero, [1.0, 0.5, 1.0 / 3.0]);
    }

    #[test]
    fn discrete_noise_covariance_keeps_the_stationary_covariance() {
        // Exactness of the discretisation: with P the stationary covariance of the continuous
        // filter, P = Φ P Φᵀ + C Cᵀ must hold.
        for (a, dt) in [(0.05, 0.1), (2.0, 0.3), (0.5, 1e-3)] {
            let f = AxisFilter::second_order(1.0, a, dt);
            let p = [[0.25 / a, 0.25 / a], [0.25 / a, 0.5 / a]];
            let mul = |x: [[f64; 2]; 2], y: [[f64; 2]; 2]| {
                [
                    [x[0][0] * y[0][0] + x[0][1] * y[1][0], x[0][0] * y[0][1] + x[0][1] * y[1][1]],
                    [x[1][0] * y[0][0] + x[1][1] * y[1][0], x[1][0] * y[0][1] + x[1][1] * y[1][1]],
                ]
            };
            let tr = |x: [[f64; 2]; 2]| [[x[0][0], x[1][0]], [x[0][1], x[1][1]]];
            let pp = mul(mul(f.phi, p), tr(f.phi));
            let cc = mul(f.chol, tr(f.chol));
            for i in 0..2 {
                for j in 0..2 {
                    let err = (pp[i][j] + cc[i][j] - p[i][j]).abs();
                    assert!(err < 1e-12 * p[1][1], "a={a} dt={dt} [{i}][{j}]: {err}");
                }
            }
            // And the output variance of the stationary covariance is σ² = 1.
            let o = f.out;
            let var = o[0] * o[0] * p[0][0] + 2.0 * o[0] * o[1] * p[0][1] + o[1] * o[1] * p[1][1];
            assert!((var - 1.0).abs() < 1e-14, "{var}");
        }
    }

    /// Sample autocorrelation at the given lags, and the sample variance, of a series.
    fn acf(x: &[f64], lags: &[usize]) -> (f64, Vec<f64>) {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let c0 = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        let r = lags
            .iter()
            .map(|&m| (0..n - m).map(|k| (x[k] - mean) * (x[k + m] - mean)).sum::<f64>() / n as f64 / c0)
            .collect();
        (c0, r)
    }

    /// Bartlett's large-sample variances, from the true autocorrelation ρ(j) (j in samples),
    /// of the sample variance relative to σ² (2/N Σ ρ_j²) and of the sample autocorrelation at
    /// lag m (1/N Σ_j [ρ_j² + ρ_{j+m} ρ_{j−m} − 4 ρ_m ρ_j ρ_{j−m} + 2 ρ_j² ρ_m²]).
    fn bartlett(rho: impl Fn(i64) -> f64, m: i64, n: usize, jmax: i64) -> (f64, f64) {
        let mut sv = 0.0;
        let mut sr = 0.0;
        let rm = rho(m);
        for j in -jmax..=jmax {
            let rj = rho(j);
            sv += rj * rj;
            sr += rj * rj + rho(j + m) * rho(j - m) - 4.0 * rm * rj * rho(j - m) + 2.0 * rj * rj * rm * rm;
        }
        (2.0 * sv / n as f64, sr / n as f64)
    }

    fn series(params: DrydenParams, n: usize) -> [Vec<f64>; 3] {
        let mut tb = Turbulence::new(params, 0.0);
        let mut out = [Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n)];
        for _ in 0..n {
            let c = tb.components();
            for i in 0..3 {
                out[i].push(c[i]);
            }
            tb.next();
        }
        out
    }

    /// The statistical test of the Dryden output: variance σ² and the autocorrelation at lag
    /// L/V (e^(−1) for first order, e^(−1)/2 for the second-order form) and 2L/V (0 for the
    /// second-order form), each within 4.5 Bartlett standard errors computed from the true
    /// correlation and the sample size. A 4.5σ bound fails by chance with probability ~7e-6
    /// per check; the seed is fixed, so the test is deterministic, and a wrong filter (e.g.
    /// a factor 2 in L or √2 in σ) misses by tens of standard errors.
    #[test]
    fn dryden_output_has_the_specified_variance_and_correlation_length() {
        let n = 1_000_000;
        let (v, dt) = (5.0, 0.1);
        for form in [DrydenForm::MilF8785c, DrydenForm::FirstOrder] {
            let params = DrydenParams {
                sigma: [1.5, 1.0, 0.7],
                length_m: [10.0, 10.0, 5.0],
                airspeed_m_s: v,
                sample_s: dt,
                seed: 2024,
                form,
            };
            let s = series(params, n);
            for (i, s_i) in s.iter().enumerate() {
                let sigma = params.sigma[i];
                let lag = (params.length_m[i] / v / dt).round() as i64; // L/V in samples (20 or 10)
                let a = v * dt / params.length_m[i];
                let second = i > 0 && form == DrydenForm::MilF8785c;
                let rho = move |j: i64| {
                    let xi = a * j.abs() as f64;
                    if second {
                        (-xi).exp() * (1.0 - 0.5 * xi)
                    } else {
                        (-xi).exp()
                    }
                };
                let (c0, r) = acf(s_i, &[lag as usize, 2 * lag as usize]);
                let (var_rel, var_rho) = bartlett(rho, lag, n, 2000);
                let (_, var_rho2) = bartlett(rho, 2 * lag, n, 2000);
                let tol_var = 4.5 * var_rel.sqrt();
                assert!(
                    (c0 / (sigma * sigma) - 1.0).abs() < tol_var,
                    "{form:?} axis {i}: variance {c0} vs {} (tol {tol_var})",
                    sigma * sigma
                );
                let expect = if second { (-1.0f64).exp() * 0.5 } else { (-1.0f64).exp() };
                assert!((rho(lag) - expect).abs() < 1e-15);
                assert!(
                    (r[0] - expect).abs() < 4.5 * var_rho.sqrt(),
                    "{form:?} axis {i}: ρ(L/V) = {} vs {expect} (se {})",
                    r[0],
                    var_rho.sqrt()
                );
                assert!(
                    (r[1] - rho(2 * lag)).abs() < 4.5 * var_rho2.sqrt(),
                    "{form:?} axis {i}: ρ(2L/V) = {} vs {}",
                    r[1],
                    rho(2 * lag)
                );
            }
        }
    }

    #[test]
    fn samples_are_held_and_advanced_by_time() {
        let params = DrydenParams {
            sigma: [1.0; 3],
            length_m: [50.0; 3],
            airspeed_m_s: 5.0,
            sample_s: 0.01,
            seed: 3,
            form: DrydenForm::MilF8785c,
        };
        let mut a = Turbulence::new(params, 0.0);
        let mut b = a;
        // 1 ms steps: the sample changes every 10 steps (k·1e-3 lands on multiples of 0.01).
        let mut changes = 0;
        let mut last = a.components();
        for k in 1..=1000 {
            a.advance_to(k as f64 * 1e-3).unwrap();
            if a.components() != last {
                changes += 1;
                last = a.components();
            }
        }
        assert_eq!((changes, a.sample()), (100, 100));
        // Jumping there in one step gives the same state.
        b.advance_to(1.0).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn low_altitude_helper_follows_mil_f_8785c() {
        // At 1000 ft the formulas give L_u = L_v = L_w = 1000 ft and σ_u = σ_v = σ_w.
        let (s, l) = DrydenParams::mil_f_8785c_low_altitude(304.8, 15.0);
        for i in 0..3 {
            assert!((l[i] - 304.8).abs() < 1e-9 && (s[i] - 1.5).abs() < 1e-12, "{s:?} {l:?}");
        }
        // At 50 ft (15.24 m): L_w = 15.24 m, L_u = 50/(0.177 + 0.04115)^1.2 ft ≈ 311 ft.
        let (s, l) = DrydenParams::mil_f_8785c_low_altitude(15.24, 10.0);
        assert!((l[2] - 15.24).abs() < 1e-12);
        let lu = 50.0 / (0.177f64 + 0.000823 * 50.0).powf(1.2) * 0.3048;
        assert!((l[0] - lu).abs() < 1e-12 && (lu / 0.3048 - 311.3).abs() < 1.0, "{lu}");
        assert!((s[2] - 1.0).abs() < 1e-15 && s[0] > s[2]);
    }

    #[test]
    fn save_and_load_continue_bit_for_bit() {
        let params = WindParams {
            mean: [2.0, 1.0, 0.0],
            gust: GustParams::NONE,
            turbulence: DrydenParams {
                sigma: [1.0, 0.8, 0.5],
                length_m: [30.0, 30.0, 10.0],
                airspeed_m_s: 2.2,
                sample_s: 0.005,
                seed: 11,
                form: DrydenForm::MilF8785c,
            },
        };
        let mut w = Wind::new(params, 0.0);
        w.advance_to(0.123).unwrap();
        let mut saved = Vec::new();
        w.save(&mut saved);
        assert_eq!(saved.len(), Wind::N_SAVE_F64);
        let mut back = Wind::new(params, 0.0);
        back.load(&saved).unwrap();
        assert_eq!(back, w);
        w.advance_to(0.5).unwrap();
        back.advance_to(0.5).unwrap();
        assert_eq!(w.at(0.5).map(f64::to_bits), back.at(0.5).map(f64::to_bits));
        // The turbulence axes follow the mean wind's heading: u along (2, 1)/√5.
        let [u, v, ww] = w.turbulence().unwrap().components();
        let t = w.turbulence_world();
        let (c, s) = (2.0 / 5f64.sqrt(), 1.0 / 5f64.sqrt());
        assert!((t[0] - (c * u - s * v)).abs() < 1e-15 && (t[1] - (s * u + c * v)).abs() < 1e-15 && t[2] == ww);
    }
}

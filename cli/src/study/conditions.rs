//! The study's condition matrix (issue 14): each flight condition as data, a name, a
//! description and a function from (seeds of one run, method) to the
//! [`FlightConfig`] flown. docs/metrics.md ("Study") lists them with their values.
#![forbid(unsafe_code)]

use quadrotor::control::{ControllerConfig, Method};
use quadrotor::dynamics::drag::DragParams;
use quadrotor::dynamics::plant::{Actuation, Dynamics, PlantOptions};
use quadrotor::dynamics::sensors::SensorParams;
use quadrotor::dynamics::wind::{DrydenForm, DrydenParams, GustParams, WindParams};
use quadrotor::dynamics::{PlantParams, State};
use quadrotor::flight::FlightConfig;
use quadrotor::trajectory::Trajectory;

/// The generator seeds of one run, derived from the condition's name and the seed index by
/// [`RunSeeds::derive`]. The three methods of one (condition, seed index) fly the same seeds,
/// so they meet the same noise and turbulence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSeeds {
    /// The seed index 0..N (`--seeds N`).
    pub index: u32,
    /// Sensor noise generator.
    pub sensors: u64,
    /// Dryden turbulence generator.
    pub turbulence: u64,
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// SplitMix64's finaliser.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl RunSeeds {
    /// `seed = mix(fnv1a(condition) ⊕ mix(2·index + stream)) mod 2³¹` for stream 0 (sensors)
    /// and 1 (turbulence): deterministic, distinct per condition, index and stream, and within
    /// the range of an FMI Integer.
    pub fn derive(condition: &str, index: u32) -> RunSeeds {
        let h = fnv1a(condition.as_bytes());
        let s = |stream: u64| mix(h ^ mix(2 * u64::from(index) + stream)) & 0x7fff_ffff;
        RunSeeds { index, sensors: s(0), turbulence: s(1) }
    }
}

/// One flight condition.
pub struct Condition {
    pub name: &'static str,
    pub description: &'static str,
    /// Whether the paper's "robustness to model error" claim is judged on it.
    pub model_error: bool,
    pub build: fn(RunSeeds, Method) -> FlightConfig,
}

impl Condition {
    /// The flight of `method` under this condition with the seeds of index `index`.
    pub fn config(&self, index: u32, method: Method) -> FlightConfig {
        (self.build)(RunSeeds::derive(self.name, index), method)
    }
}

/// High sensor noise (σ per group): 5 mm, 0.5°, 3 cm/s, 0.02 rad/s.
pub const NOISE_HIGH: [f64; 4] = [5e-3, 0.5 * std::f64::consts::PI / 180.0, 0.03, 0.02];
/// Realistic inertia of a 1.1 kg quadrotor: Ix = Iy = 0.02, Iz = 0.04 kg·m².
pub const REALISTIC_INERTIA: [f64; 3] = [0.02, 0.02, 0.04];

fn paper(method: Method) -> FlightConfig {
    FlightConfig {
        controller: ControllerConfig::paper(method),
        plant: PlantOptions::paper(),
        trajectory: Trajectory::table3(),
        period_s: 1e-3,
        x0: State::zeros(),
    }
}

fn noise(sigma: [f64; 4], scale: f64, delay: usize, seeds: RunSeeds) -> SensorParams {
    SensorParams {
        sigma_pos: sigma[0] * scale,
        sigma_angle: sigma[1] * scale,
        sigma_vel: sigma[2] * scale,
        sigma_rate: sigma[3] * scale,
        delay,
        seed: seeds.sensors,
        ..SensorParams::PERFECT
    }
}

/// PX4 SIH's drag (docs/plant-options.md §8): linear 1.0 N/(m/s), rotational 0.025 N·m/(rad/s).
const DRAG: DragParams = DragParams { linear: [1.0; 3], quadratic: [0.0; 3], angular: [0.025; 3] };

/// Mean wind 1 m/s along world x; a 1 − cos gust of 2 m/s along world y from t = 25 s for 2 s;
/// MIL-F-8785C low-altitude Dryden turbulence at 3 m height with W20 = 2 m/s (σ_u = σ_v ≈
/// 0.39, σ_w = 0.2 m/s; L_u = L_v ≈ 23 m, L_w ≈ 3 m), frozen field passing at the mean wind
/// speed, 10 ms samples.
fn wind(seeds: RunSeeds) -> WindParams {
    let (sigma, length_m) = DrydenParams::mil_f_8785c_low_altitude(3.0, 2.0);
    WindParams {
        mean: [1.0, 0.0, 0.0],
        gust: GustParams { start_s: 25.0, duration_s: 2.0, amplitude: [0.0, 2.0, 0.0] },
        turbulence: DrydenParams {
            sigma,
            length_m,
            airspeed_m_s: 1.0,
            sample_s: 1e-2,
            seed: seeds.turbulence,
            form: DrydenForm::MilF8785c,
        },
    }
}

fn with_inertia(p: PlantParams) -> PlantParams {
    let [ix, iy, iz] = REALISTIC_INERTIA;
    PlantParams { ix, iy, iz, ..p }
}

fn rotors(cfg: &mut FlightConfig, tau_s: f64) {
    cfg.plant.actuation = Actuation::Rotors;
    cfg.plant.airframe.rotors.tau_motor_s = tau_s;
}

fn mass(cfg: &mut FlightConfig, factor: f64) {
    cfg.plant.airframe.plant.m_kg *= factor;
}

/// The condition matrix: each factor alone, then all of them together.
pub const CONDITIONS: &[Condition] = &[
    Condition {
        name: "baseline",
        description: "the paper scenario: Table 1 plant, 1 ms period, perfect sensors",
        model_error: false,
        build: |_, m| paper(m),
    },
    Condition {
        name: "period_2ms",
        description: "controller sample period 2 ms (plant sub-steps stay 1 ms)",
        model_error: false,
        build: |_, m| FlightConfig { period_s: 2e-3, ..paper(m) },
    },
    Condition {
        name: "period_4ms",
        description: "controller sample period 4 ms",
        model_error: false,
        build: |_, m| FlightConfig { period_s: 4e-3, ..paper(m) },
    },
    Condition {
        name: "delay_1",
        description: "measurements one sample (1 ms) late",
        model_error: false,
        build: |s, m| {
            let mut c = paper(m);
            c.plant.sensors = noise(NOISE_HIGH, 0.0, 1, s);
            c
        },
    },
    Condition {
        name: "lag_20ms",
        description: "rotor actuation (paper airframe's rotor model) with 20 ms motor lag",
        model_error: false,
        build: |_, m| {
            let mut c = paper(m);
            rotors(&mut c, 0.02);
            c
        },
    },
    Condition {
        name: "lag_50ms",
        description: "rotor actuation with 50 ms motor lag",
        model_error: false,
        build: |_, m| {
            let mut c = paper(m);
            rotors(&mut c, 0.05);
            c
        },
    },
    Condition {
        name: "noise_low",
        description: "sensor noise σ 0.5 mm, 0.05°, 3 mm/s, 0.002 rad/s",
        model_error: false,
        build: |s, m| {
            let mut c = paper(m);
            c.plant.sensors = noise(NOISE_HIGH, 0.1, 0, s);
            c
        },
    },
    Condition {
        name: "noise_high",
        description: "sensor noise σ 5 mm, 0.5°, 3 cm/s, 0.02 rad/s",
        model_error: false,
        build: |s, m| {
            let mut c = paper(m);
            c.plant.sensors = noise(NOISE_HIGH, 1.0, 0, s);
            c
        },
    },
    Condition {
        name: "drag",
        description: "body drag 1.0 N/(m/s) per axis, rotational damping 0.025 N·m/(rad/s) (PX4 SIH)",
        model_error: false,
        build: |_, m| {
            let mut c = paper(m);
            c.plant.airframe.drag = DRAG;
            c
        },
    },
    Condition {
        name: "wind",
        description: "the drag above, with 1 m/s mean wind, a 2 m/s gust at 25 s and Dryden turbulence",
        model_error: false,
        build: |s, m| {
            let mut c = paper(m);
            c.plant.airframe.drag = DRAG;
            c.plant.wind = wind(s);
            c
        },
    },
    Condition {
        name: "realistic_inertia",
        description: "Ix = Iy = 0.02, Iz = 0.04 kg·m² for vehicle and controller, the rest Table 1",
        model_error: false,
        build: |_, m| {
            let mut c = paper(m);
            c.plant.airframe.plant = with_inertia(c.plant.airframe.plant);
            c.controller.nominal = with_inertia(c.controller.nominal);
            c
        },
    },
    Condition {
        name: "mass_minus30",
        description: "true mass −30 % (0.77 kg), controller nominal Table 1",
        model_error: true,
        build: |_, m| {
            let mut c = paper(m);
            mass(&mut c, 0.7);
            c
        },
    },
    Condition {
        name: "mass_plus30",
        description: "true mass +30 % (1.43 kg), controller nominal Table 1",
        model_error: true,
        build: |_, m| {
            let mut c = paper(m);
            mass(&mut c, 1.3);
            c
        },
    },
    Condition {
        name: "combined",
        description: "rigid body, realistic inertia, rotors (30 ms lag, thrust limit 2× hover), medium noise, \
                      1-sample delay, 2 ms period, drag + wind + turbulence, +10 % unknown payload",
        model_error: true,
        build: combined,
    },
    Condition {
        name: "realistic",
        description:
            "issue 15's realistic case (quadrotor::realistic): PX4 SIH quad-X, rigid body, rotors with 30 ms \
                      lag, medium noise, 1-sample delay, 2 ms, wind + turbulence, +10 % payload; the paper's controller",
        model_error: true,
        build: |s, m| realistic(s, ControllerConfig { nominal: px4_nominal(), ..ControllerConfig::paper(m) }),
    },
    Condition {
        name: "realistic_deployable",
        description: "the realistic case with the deployable profile (docs/equations.md §8.10) for each method",
        model_error: true,
        build: |s, m| realistic(s, quadrotor::realistic::deployable(m)),
    },
];

/// The nominal model of the realistic case (the PX4 SIH preset's, without the payload).
fn px4_nominal() -> PlantParams {
    PlantOptions::preset(quadrotor::dynamics::vehicles::Preset::Px4SihQuadX).airframe.plant
}

/// [`quadrotor::realistic::case`] flown by `controller`, with the run's seeds.
fn realistic(s: RunSeeds, controller: ControllerConfig) -> FlightConfig {
    let mut c = quadrotor::realistic::case(controller, s.sensors, 1.1);
    c.plant.wind.turbulence.seed = s.turbulence;
    c
}

/// Every factor at once. Rotor limits: w_max such that k·w_max² = 2 × the hover thrust per
/// rotor of the vehicle without payload (m g / 4 at m = 1.1 kg: w_max ≈ 734 rad/s); medium
/// noise is half the high noise; the payload adds 10 % to the true mass only.
fn combined(s: RunSeeds, m: Method) -> FlightConfig {
    let mut c = paper(m);
    c.period_s = 2e-3;
    c.plant.dynamics = Dynamics::RigidBody;
    c.plant.airframe.plant = with_inertia(c.plant.airframe.plant);
    c.controller.nominal = with_inertia(c.controller.nominal);
    rotors(&mut c, 0.03);
    let p = c.plant.airframe.plant;
    let r = &mut c.plant.airframe.rotors;
    r.w_max = (2.0 * p.m_kg * p.g / 4.0 / r.geometry.k_thrust).sqrt();
    c.plant.sensors = noise(NOISE_HIGH, 0.5, 1, s);
    c.plant.airframe.drag = DRAG;
    c.plant.wind = wind(s);
    mass(&mut c, 1.1);
    c
}

/// The conditions named in `names` (in the table's order), or an error naming the unknown ones.
pub fn select(names: &[String]) -> Result<Vec<&'static Condition>, String> {
    if names.is_empty() || names.iter().any(|n| n == "all") {
        return Ok(CONDITIONS.iter().collect());
    }
    let unknown: Vec<&String> = names.iter().filter(|n| !CONDITIONS.iter().any(|c| c.name == *n)).collect();
    if !unknown.is_empty() {
        let all: Vec<&str> = CONDITIONS.iter().map(|c| c.name).collect();
        return Err(format!(
            "unknown condition(s) {}: use all or some of {}",
            unknown.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "),
            all.join(", ")
        ));
    }
    Ok(CONDITIONS.iter().filter(|c| names.iter().any(|n| n == c.name)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadrotor::flight::Flight;

    #[test]
    fn seeds_are_deterministic_and_distinct() {
        assert_eq!(RunSeeds::derive("wind", 0), RunSeeds::derive("wind", 0));
        let mut all = std::collections::BTreeSet::new();
        for c in CONDITIONS {
            for i in 0..5 {
                let s = RunSeeds::derive(c.name, i);
                assert!(s.sensors <= i32::MAX as u64 && s.turbulence <= i32::MAX as u64);
                assert!(all.insert(s.sensors) && all.insert(s.turbulence), "{} {i}", c.name);
            }
        }
    }

    #[test]
    fn every_condition_builds_a_valid_flight_and_names_are_unique() {
        let mut names = std::collections::BTreeSet::new();
        for c in CONDITIONS {
            assert!(names.insert(c.name));
            for m in [Method::TwoSmc, Method::ImprovedBp] {
                let cfg = c.config(1, m);
                assert_eq!(cfg.controller.method, m);
                Flight::new(cfg, 0.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
            }
        }
        assert_eq!(select(&["baseline".into()]).unwrap().len(), 1);
        assert!(select(&["nope".into()]).is_err());
        let c = combined(RunSeeds::derive("combined", 0), Method::ImprovedBp);
        let r = c.plant.airframe.rotors;
        let hover_empty = 1.1 * 9.8 / 4.0;
        assert!((r.geometry.k_thrust * r.w_max * r.w_max / hover_empty - 2.0).abs() < 1e-12);
        assert!((c.plant.airframe.plant.m_kg - 1.21).abs() < 1e-12);
        assert_eq!(c.controller.nominal.m_kg, 1.1);
    }
}

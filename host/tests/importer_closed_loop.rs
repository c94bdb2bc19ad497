//! The three packaged FMUs (trajectory -> controller -> plant) through the `fmi` importer and
//! the [`CoSimulation`] master, against the plain-Rust loop of `quadrotor::sim` (the same
//! sampling of docs/equations.md §6, no FMI).
//!
//! Needs target/fmu/*.fmu: run `cargo run --release -- package` first.

use std::path::PathBuf;

use quadrotor::control::Method;
use quadrotor::sim::{self, plants, SimConfig};
use quadrotor_fmu_host::{CoSimulation, FmuSlave, Recording, Stage};

const STATES: [&str; 12] =
    ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"];
const DIAG: [&str; 8] = ["U1", "U2", "U3", "U4", "c_z", "eps_z", "phi_d", "theta_d"];

fn fmu_path(model: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu").join(format!("{model}.fmu"));
    assert!(
        p.is_file(),
        "{} not found: run `cargo run --release -- package` first (at the repository root)",
        p.display()
    );
    p
}

/// The closed loop through the FMUs; the plant's parameters set by name.
fn cosim(method: i32, plant_params: &[(&str, f64)], t_end: f64) -> (CoSimulation, Recording) {
    let traj = FmuSlave::load(fmu_path("ReferenceTrajectory"), "trajectory").unwrap();
    let ctrl = FmuSlave::load(fmu_path("SmcBpController"), "controller").unwrap();
    let plant = FmuSlave::load(fmu_path("QuadrotorPlant"), "plant").unwrap();
    let mut sim = CoSimulation::new(vec![traj, ctrl, plant]).unwrap();
    let from_traj = sim.connect_matching("trajectory", "controller").unwrap();
    assert_eq!(from_traj.len(), 18);
    sim.connect("plant", "controller", &STATES).unwrap();
    sim.connect("controller", "plant", &["U1", "U2", "U3", "U4"]).unwrap();
    // Every input the paper loop uses is connected; the body rates p q r are read only with
    // the controller's rate_input = body_rates.
    assert_eq!(sim.unconnected_inputs("controller").unwrap(), ["p", "q", "r"]);
    // The plant's option inputs (rotor commands, wind) are not read with its default options.
    assert_eq!(sim.unconnected_inputs("plant").unwrap(), ["w1", "w2", "w3", "w4", "wind_x", "wind_y", "wind_z"]);
    assert_eq!(
        sim.schedule().unwrap(),
        vec![
            Stage::ReadOutputs(vec!["trajectory".into(), "plant".into()]),
            Stage::Feedthrough("controller".into()),
            Stage::SetInputs(vec!["plant".into()]),
        ]
    );
    sim.slave_mut("controller").unwrap().set_integer("method", method).unwrap();
    for (n, v) in plant_params {
        sim.slave_mut("plant").unwrap().set_real(n, *v).unwrap();
    }
    sim.record_all("plant", &STATES).unwrap();
    sim.record_all("controller", &DIAG).unwrap();
    sim.record("trajectory", "x_d").unwrap();
    sim.initialize(0.0, Some(t_end)).unwrap();
    let n = quadrotor_fmu_host::steps_between(0.0, t_end, 1e-3).unwrap();
    let rec = sim.run(0.0, 1e-3, n).unwrap();
    (sim, rec)
}

/// Largest |FMU - plain| over every sample and column; the plain loop's rows in `rec`'s order.
fn compare(rec: &Recording, cfg: &SimConfig) -> f64 {
    let mut plain: Vec<Vec<f64>> = Vec::new();
    sim::run(cfg, |s| {
        let mut row = vec![s.t_s];
        row.extend(s.state.iter().copied());
        row.extend(s.output.u);
        row.extend([s.output.gains.c_z, s.output.gains.eps_z, s.output.phi_d, s.output.theta_d]);
        row.push(s.reference.x[0]);
        plain.push(row);
    })
    .unwrap();
    assert_eq!(plain.len(), rec.len());
    let mut worst: f64 = 0.0;
    for (k, (a, b)) in rec.rows().zip(&plain).enumerate() {
        assert_eq!(a[0], b[0], "t at sample {k}");
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            let d = (x - y).abs();
            assert!(d <= 1e-9 * (1.0 + y.abs()), "{} at t = {}: FMU {x} vs plain {y}", rec.header[j], a[0]);
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn improved_bp_nominal_matches_the_plain_loop() {
    let (mut sim, rec) = cosim(3, &[], 10.0);
    assert_eq!(rec.len(), 10_001);
    let cfg = SimConfig { t_end_s: 10.0, ..SimConfig::paper(Method::ImprovedBp, plants::NOMINAL) };
    let worst = compare(&rec, &cfg);
    eprintln!("improved BP, nominal, 10 s: max |FMU - plain| = {worst:e}");
    sim.terminate().unwrap();
}

#[test]
fn standard_bp_heavy_plant_set_by_name_matches_the_plain_loop() {
    let p = plants::heavy();
    let params = [("m", p.m_kg), ("Ix", p.ix), ("Iy", p.iy), ("Iz", p.iz)];
    let (_sim, rec) = cosim(2, &params, 5.0);
    let cfg = SimConfig { t_end_s: 5.0, ..SimConfig::paper(Method::StandardBp, p) };
    let worst = compare(&rec, &cfg);
    eprintln!("standard BP, heavy, 5 s: max |FMU - plain| = {worst:e}");
}

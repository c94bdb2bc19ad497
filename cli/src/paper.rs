//! The paper scenario through the packaged FMUs: trajectory → controller → plant wired by name,
//! stepped by [`CoSimulation`] in the order of docs/equations.md §6, recorded into a
//! [`quadrotor::sim::Recording`] for the report.
#![forbid(unsafe_code)]

use std::path::Path;

use crate::report::paper::Run;
use quadrotor::control::Method;
use quadrotor::dynamics::PlantParams;
use quadrotor::sim::Recording;
use quadrotor::trajectory::TABLE3;

use quadrotor_fmu_host::{steps_between, CoSimulation, FmuSlave, HostError, Result};

/// A true plant: Table 1 scaled by factors (the controller keeps Table 1).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantCase {
    pub name: String,
    /// factor on m
    pub mass: f64,
    /// factor on Ix and Iy
    pub inertia_xy: f64,
    /// factor on Iz
    pub inertia_z: f64,
}

impl PlantCase {
    pub fn new(name: &str, mass: f64, inertia_xy: f64, inertia_z: f64) -> PlantCase {
        PlantCase { name: name.into(), mass, inertia_xy, inertia_z }
    }
    /// Table 1.
    pub fn nominal() -> PlantCase {
        PlantCase::new("nominal", 1.0, 1.0, 1.0)
    }
    /// m, Ix, Iy ×1.2, Iz ×0.8.
    pub fn heavy() -> PlantCase {
        PlantCase::new("heavy", 1.2, 1.2, 0.8)
    }
    /// m, Ix, Iy ×0.8, Iz ×1.2.
    pub fn light() -> PlantCase {
        PlantCase::new("light", 0.8, 0.8, 1.2)
    }

    /// `nominal`, `heavy`, `light`, or `NAME=MASS,IXY,IZ` (factors on Table 1).
    pub fn parse(s: &str) -> std::result::Result<PlantCase, String> {
        match s {
            "nominal" => return Ok(PlantCase::nominal()),
            "heavy" => return Ok(PlantCase::heavy()),
            "light" => return Ok(PlantCase::light()),
            _ => {}
        }
        let bad = || {
            format!(
                "plant '{s}': expected nominal, heavy, light or NAME=MASS,IXY,IZ (factors, e.g. heavy2=1.5,1.5,0.7)"
            )
        };
        let (name, f) = s.split_once('=').ok_or_else(bad)?;
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad());
        }
        let v: Vec<f64> =
            f.split(',').map(|x| x.trim().parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(|_| bad())?;
        if v.len() != 3 || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(format!("plant '{s}': the three factors must be finite and > 0"));
        }
        Ok(PlantCase::new(name, v[0], v[1], v[2]))
    }

    /// The true plant parameters.
    pub fn params(&self) -> PlantParams {
        let t = PlantParams::TABLE1;
        PlantParams {
            m_kg: t.m_kg * self.mass,
            ix: t.ix * self.inertia_xy,
            iy: t.iy * self.inertia_xy,
            iz: t.iz * self.inertia_z,
            ..t
        }
    }
}

/// The measured state, in [`Recording::state`] order.
pub const STATES: [&str; 12] =
    ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"];
/// QuadrotorPlant's inputs that only its options read (docs/plant-options.md §12): the rotor
/// speed commands (actuation = rotors) and the host's wind (which acts through drag). With the
/// default options they are not read, so they may stay at their start value 0.
pub const PLANT_OPTION_INPUTS: [&str; 7] = ["w1", "w2", "w3", "w4", "wind_x", "wind_y", "wind_z"];
/// The controller outputs the report records: U1..U4 then the [`Recording`] internals.
pub const CONTROLLER_OUT: [&str; 16] = [
    "U1",
    "U2",
    "U3",
    "U4",
    "s_z",
    "s_phi",
    "s_theta",
    "s_psi",
    "c_z",
    "eps_z",
    "c_psi",
    "eps_psi",
    "alpha_z",
    "alpha_psi",
    "phi_d",
    "theta_d",
];
/// The reference the report records.
pub const REFERENCE: [&str; 4] = ["x_d", "y_d", "z_d", "psi_d"];

/// Run one method on one plant through the three packaged FMUs in `fmu_dir`, for
/// `0 ≤ t ≤ t_end_s` with communication step `h_s`. `progress(t)` is called every simulated
/// second. A run that stops early (e.g. the plant diverges) returns the samples up to there and
/// the error in [`Run::outcome`]; set-up errors are returned as `Err`.
pub fn run_case(
    fmu_dir: &Path,
    method: Method,
    plant: &PlantCase,
    h_s: f64,
    t_end_s: f64,
    mut progress: impl FnMut(f64),
) -> Result<Run> {
    let load = |model: &str, name: &str| FmuSlave::load(fmu_dir.join(format!("{model}.fmu")), name);
    let traj = load("ReferenceTrajectory", "trajectory")?;
    let ctrl = load("SmcBpController", "controller")?;
    let plnt = load("QuadrotorPlant", "plant")?;
    let mut sim = CoSimulation::new(vec![traj, ctrl, plnt])?;
    sim.connect_matching("trajectory", "controller")?;
    sim.connect("plant", "controller", &STATES)?;
    sim.connect("controller", "plant", &["U1", "U2", "U3", "U4"])?;
    for inst in ["controller", "plant"] {
        // The controller's body rates p q r are read only with rate_input = body_rates; the
        // paper's plant reports Euler-angle rates. The plant's option inputs are not read with
        // its default options.
        let open: Vec<String> = sim
            .unconnected_inputs(inst)?
            .into_iter()
            .filter(|n| !(inst == "controller" && ["p", "q", "r"].contains(&n.as_str())))
            .filter(|n| !(inst == "plant" && PLANT_OPTION_INPUTS.contains(&n.as_str())))
            .collect();
        if !open.is_empty() {
            return Err(HostError::Config(format!("{inst} inputs left unconnected: {open:?}")));
        }
    }
    sim.slave_mut("controller")?.set_integer("method", method.as_i32())?;
    let p = plant.params();
    let ps = sim.slave_mut("plant")?;
    for (n, v) in [("m", p.m_kg), ("Ix", p.ix), ("Iy", p.iy), ("Iz", p.iz)] {
        ps.set_real(n, v)?;
    }
    let cols = ReportColumns::record(&mut sim, "plant", "trajectory")?;
    let n = steps_between(0.0, t_end_s, h_s)?;
    sim.initialize(0.0, Some(t_end_s))?;
    let mut rec = Recording::with_capacity(n as usize + 1);
    let per_second = (1.0 / h_s).round().max(1.0) as u64;
    let result = sim.run_with(0.0, h_s, n, |k, t, row| {
        cols.push(&mut rec, t, row);
        if k % per_second == 0 {
            progress(t);
        }
        Ok(())
    });
    let outcome = match result {
        Ok(_) => sim.terminate().map_err(|e| e.to_string()),
        Err(e) => Err(e.to_string()),
    };
    Ok(Run { plant: plant.name.clone(), method, rec, outcome, waypoints: TABLE3.to_vec(), h_s })
}

/// Where the report's columns sit in a row of [`CoSimulation`]'s recording.
pub struct ReportColumns {
    state: Vec<usize>,
    reference: Vec<usize>,
    out: Vec<usize>,
}

impl ReportColumns {
    /// Record [`STATES`] of `state_from`, [`REFERENCE`] of `reference_from` and
    /// [`CONTROLLER_OUT`] of `controller`, under their own names.
    pub fn record(sim: &mut CoSimulation, state_from: &str, reference_from: &str) -> Result<ReportColumns> {
        sim.record_all(state_from, &STATES)?;
        sim.record_all(reference_from, &REFERENCE)?;
        sim.record_all("controller", &CONTROLLER_OUT)?;
        let header = sim.header();
        let col = |name: &str| header.iter().position(|h| h == name).expect("recorded column");
        Ok(ReportColumns {
            state: STATES.iter().map(|n| col(n)).collect(),
            reference: REFERENCE.iter().map(|n| col(n)).collect(),
            out: CONTROLLER_OUT.iter().map(|n| col(n)).collect(),
        })
    }

    /// Append the sample `row` at `t` to `rec`.
    pub fn push(&self, rec: &mut Recording, t: f64, row: &[f64]) {
        rec.t.push(t);
        for (i, c) in self.state.iter().enumerate() {
            rec.state[i].push(row[*c]);
        }
        for (v, c) in [&mut rec.x_d, &mut rec.y_d, &mut rec.z_d, &mut rec.psi_d].into_iter().zip(&self.reference) {
            v.push(row[*c]);
        }
        let o: Vec<f64> = self.out.iter().map(|c| row[*c]).collect();
        for (u, x) in rec.u.iter_mut().zip(&o) {
            u.push(*x);
        }
        let outs = [
            &mut rec.s_z,
            &mut rec.s_phi,
            &mut rec.s_theta,
            &mut rec.s_psi,
            &mut rec.c_z,
            &mut rec.eps_z,
            &mut rec.c_psi,
            &mut rec.eps_psi,
            &mut rec.alpha_z,
            &mut rec.alpha_psi,
            &mut rec.phi_d,
            &mut rec.theta_d,
        ];
        for (v, x) in outs.into_iter().zip(&o[4..]) {
            v.push(*x);
        }
    }
}

//! The 60 s paper scenario (improved BP, nominal plant, h = 1 ms: 60 001 communication points)
//! through the Rust master (`CoSimulation`, the `fmi` crate's importer, the three packaged
//! FMUs) against the plain loop `quadrotor::sim::run` (no FMI), and through the single
//! QuadrotorClosedLoop FMU (one doStep of 60 s at control_period = 1 ms), in the same run.
//!
//!     cargo bench -p quadrotor-fmu-cli --bench cosim [-- --warm-up-time 1 --measurement-time 3]
//!
//! Needs target/fmu/*.fmu (`cargo run --release -- package`); QUADROTOR_FMU_DIR overrides.
//! FMU loading (unzip, dlopen) is outside the timed region: every iteration resets the
//! instances, initializes them and runs the whole scenario. Prints a Markdown table of medians
//! and ratios, and the cost per closed-loop step.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::SamplingMode;
use quadrotor::control::Method;
use quadrotor::sim::{self, SimConfig};
use quadrotor_fmu_cli::paper::{CONTROLLER_OUT, REFERENCE, STATES};
use quadrotor_fmu_host::{CoSimulation, FmuSlave};

#[path = "../../benches/support/report.rs"]
mod report;

const H: f64 = 1e-3;
const T_END: f64 = 60.0;
const STEPS: u64 = 60_000;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fmu_dir() -> PathBuf {
    let d = std::env::var_os("QUADROTOR_FMU_DIR").map(PathBuf::from).unwrap_or_else(|| workspace().join("target/fmu"));
    assert!(d.join("QuadrotorClosedLoop.fmu").is_file(), "{}: run `cargo run --release -- package` first", d.display());
    d
}

/// The three FMUs wired as `paper::run_case` wires them; `record`: the same 32 channels.
fn three_fmus(record: bool) -> CoSimulation {
    let dir = fmu_dir();
    let load = |model: &str, name: &str| FmuSlave::load(dir.join(format!("{model}.fmu")), name).unwrap();
    let mut sim = CoSimulation::new(vec![
        load("ReferenceTrajectory", &format!("trajectory_{record}")),
        load("SmcBpController", &format!("controller_{record}")),
        load("QuadrotorPlant", &format!("plant_{record}")),
    ])
    .unwrap();
    let (t, c, p) = (format!("trajectory_{record}"), format!("controller_{record}"), format!("plant_{record}"));
    sim.connect_matching(&t, &c).unwrap();
    sim.connect(&p, &c, &STATES).unwrap();
    sim.connect(&c, &p, &["U1", "U2", "U3", "U4"]).unwrap();
    if record {
        sim.record_all(&p, &STATES).unwrap();
        sim.record_all(&t, &REFERENCE).unwrap();
        sim.record_all(&c, &CONTROLLER_OUT).unwrap();
    }
    sim
}

/// One whole scenario on already loaded slaves: reset, initialize, 60 000 steps.
fn run_scenario(sim: &mut CoSimulation) -> usize {
    for s in sim.slaves_mut() {
        s.reset().unwrap();
    }
    let c = sim.slaves()[1].instance_name().to_string();
    sim.slave_mut(&c).unwrap().set_integer("method", Method::ImprovedBp.as_i32()).unwrap();
    sim.initialize(0.0, Some(T_END)).unwrap();
    let rec = sim.run(0.0, H, STEPS).unwrap();
    assert_eq!(rec.len(), STEPS as usize + 1);
    rec.len()
}

/// The scenario variants as [`report::Routine`]s (each iteration: one whole 60 s scenario).
fn routines() -> Vec<(&'static str, report::Routine<'static>)> {
    let cfg = SimConfig::paper(Method::ImprovedBp, sim::plants::NOMINAL);
    let mut bare = three_fmus(false);
    let mut recorded = three_fmus(true);
    let mut cl = FmuSlave::load(fmu_dir().join("QuadrotorClosedLoop.fmu"), "closed_loop").unwrap();
    let state = cl.real_refs(&STATES).unwrap();
    let time = |mut f: Box<dyn FnMut()>| -> report::Routine<'static> {
        Box::new(move |iters| {
            let t0 = std::time::Instant::now();
            for _ in 0..iters {
                f();
            }
            t0.elapsed()
        })
    };
    vec![
        (
            "sim_run",
            time(Box::new(move || {
                let mut last = 0.0;
                let s = sim::run(black_box(&cfg), |smp| last = smp.state[2]).unwrap();
                black_box((s, last));
            })),
        ),
        (
            "sim_run_recorded",
            time(Box::new(move || {
                let (rec, res) = sim::run_recorded(black_box(&cfg));
                res.unwrap();
                black_box(rec.len());
            })),
        ),
        (
            "master_three_fmus",
            time(Box::new(move || {
                black_box(run_scenario(&mut bare));
            })),
        ),
        (
            "master_three_fmus_recorded",
            time(Box::new(move || {
                black_box(run_scenario(&mut recorded));
            })),
        ),
        (
            "closed_loop_fmu_one_step",
            time(Box::new(move || {
                let mut x = [0.0; 12];
                cl.reset().unwrap();
                cl.set_integer("method", Method::ImprovedBp.as_i32()).unwrap();
                cl.set_real("control_period", H).unwrap();
                cl.initialize(0.0, Some(T_END)).unwrap();
                cl.do_step(0.0, T_END).unwrap();
                cl.get_reals(&state, &mut x).unwrap();
                black_box(x);
            })),
        ),
    ]
}

fn main() {
    let root = workspace();
    let mut rs = routines();
    let mut find = |id: &str| rs.iter().position(|(name, _)| *name == id).map(|i| rs.swap_remove(i).1);
    if report::run_one_from_env(&mut find) {
        return;
    }
    let mut c = report::criterion(&root);
    {
        let mut g = c.benchmark_group("scenario");
        g.sampling_mode(SamplingMode::Flat);
        g.sample_size(10);
        for (id, r) in rs.iter_mut() {
            g.bench_function(*id, |b| b.iter_custom(&mut *r));
        }
        g.finish();
    }
    c.final_summary();
    if report::measuring() {
        use report::Row;
        let row = |label, baseline, measured, target| Row { label, group: "scenario", baseline, measured, target };
        let rows = [
            row("master, 3 FMUs, no recording", "sim_run", "master_three_fmus", "<= 1.25"),
            row("master, 3 FMUs, 32 channels recorded", "sim_run_recorded", "master_three_fmus_recorded", ""),
            row("QuadrotorClosedLoop, one 60 s doStep", "sim_run", "closed_loop_fmu_one_step", ""),
        ];
        report::print_ratios(
            &root,
            "60 s paper scenario, 60 001 communication points (criterion medians per scenario)",
            &rows,
        );
        const ROUNDS: usize = 41;
        report::interleaved_header("60 s paper scenario (per scenario)", ROUNDS);
        let mut per_step = Vec::new();
        let mut ratios = Vec::new();
        for r in &rows {
            let a = rs.iter().position(|(id, _)| *id == r.baseline).unwrap();
            let b = rs.iter().position(|(id, _)| *id == r.measured).unwrap();
            let (mut ra, mut rb) = (
                std::mem::replace(&mut rs[a].1, Box::new(|_| std::time::Duration::ZERO)),
                std::mem::replace(&mut rs[b].1, Box::new(|_| std::time::Duration::ZERO)),
            );
            let m = report::interleaved(&mut ra, &mut rb, 1, ROUNDS);
            report::interleaved_row(r.label, r.baseline, m, r.target);
            ratios.push((format!("{}/{}.ratio", r.measured, r.baseline), m.2));
            per_step.push((r.baseline, m.0));
            per_step.push((r.measured, m.1));
            rs[a].1 = ra;
            rs[b].1 = rb;
        }
        println!();
        for (id, ns) in per_step {
            println!(
                "{id}: {:.0} ns per closed-loop step ({:.2} ms per scenario, interleaved median)",
                ns / STEPS as f64,
                ns / 1e6
            );
            // For scripts/performance.sh (a routine in two rows gives two lines).
            report::figure(&format!("{id}.ns_per_step"), ns / STEPS as f64);
        }
        for (key, r) in &ratios {
            report::figure(key, *r);
        }
    }
}

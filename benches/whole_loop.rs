//! The whole 60 s paper loop (improved BP, nominal plant, h = 1 ms: 60 001 samples) three ways,
//! side by side in one run, against straight-line C of the same loop (issue 11: the
//! QuadrotorClosedLoop FMU at most 1.3× the C):
//!
//! - `c_loop`: benches/c_baseline/closed_loop.c (C99, `-O2 -ffp-contract=off`), the baseline;
//! - `sim_run`: the plain Rust loop, `quadrotor::sim::run` (no FMI);
//! - `closed_loop_fmu_one_step`: the QuadrotorClosedLoop FMU in-process through its exported C
//!   functions (`quadrotor_fmu::fmi2::*`, what a host calls after loading the library): reset,
//!   initialize, one fmi2DoStep of 60 s (control_period = 1 ms), get the 12 states;
//! - `closed_loop_fmu_1ms_steps`: the same FMU driven as a host records it: 60 000 fmi2DoStep of
//!   1 ms, each followed by an fmi2GetReal of all its Real outputs.
//!
//!     cargo bench --bench whole_loop [-- --warm-up-time 1 --measurement-time 3]
//!
//! Every iteration is one whole scenario; set-up (instantiation) is outside the timed region,
//! reset and initialization inside, as in cli/benches/cosim.rs (which measures the three-FMU
//! master against the same plain loop). Before measuring, each routine's final state is checked
//! against `sim::run`'s, so the four do the same work. Prints criterion's medians, then the
//! interleaved figures (41 rounds, each running the four routines back to back in a rotating
//! order; the medians of the per-round ratios are the robust figures on a shared machine), the
//! cost per closed-loop step, and `figure` lines for scripts/performance.sh.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::SamplingMode;
use fmi2_slave::model::{Causality, VarType};
use quadrotor::control::Method;
use quadrotor::dynamics::State;
use quadrotor::sim::{self, SimConfig};
use quadrotor_c_baseline as cbase;
use quadrotor_fmu::generated::quadrotor_closed_loop as cl;

#[path = "support/capi.rs"]
mod capi;
#[path = "support/report.rs"]
mod report;

use report::Routine;

const H: f64 = 1e-3;
const T_END: f64 = 60.0;
/// Closed-loop steps per scenario (60 001 samples, 60 000 plant steps), the divisor of the
/// per-step figures (as in cli/benches/cosim.rs).
const STEPS: u64 = 60_000;

const STATES: [u32; 12] = [
    cl::vr::x,
    cl::vr::y,
    cl::vr::z,
    cl::vr::phi,
    cl::vr::theta,
    cl::vr::psi,
    cl::vr::x_dot,
    cl::vr::y_dot,
    cl::vr::z_dot,
    cl::vr::phi_dot,
    cl::vr::theta_dot,
    cl::vr::psi_dot,
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `iters` whole scenarios of `f`.
fn scenarios<'a>(mut f: impl FnMut() + 'a) -> Routine<'a> {
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            f();
        }
        t0.elapsed()
    })
}

fn paper() -> SimConfig {
    SimConfig::paper(Method::ImprovedBp, sim::plants::NOMINAL)
}

fn c_final_state() -> State {
    let o = cbase::run(&cbase::Config::paper()).expect("the C loop stopped early");
    State::from_column_slice(&o.state)
}

fn sim_final_state() -> State {
    sim::run(&paper(), |_| {}).unwrap().final_state
}

fn c_loop() -> Routine<'static> {
    // Parameters as run-time values: the C is compiled apart and reads them through a pointer.
    let cfg = black_box(cbase::Config::paper());
    scenarios(move || {
        black_box(cbase::run(black_box(&cfg)).unwrap());
    })
}

fn sim_run() -> Routine<'static> {
    let cfg = paper();
    scenarios(move || {
        let mut last = 0.0;
        let s = sim::run(black_box(&cfg), |smp| last = smp.state[2]).unwrap();
        black_box((s, last));
    })
}

/// The closed-loop FMU, reset and initialized for the paper scenario.
fn start(fmu: &mut capi::Instance) {
    fmu.reset_to_instantiated();
    fmu.set_integer(&[cl::vr::method], &[Method::ImprovedBp.as_i32()]);
    fmu.set_real(&[cl::vr::control_period], &[H]);
    fmu.initialize();
}

fn fmu_one_step_final_state(fmu: &mut capi::Instance) -> State {
    start(fmu);
    fmu.do_step_at(0.0, T_END);
    let mut x = [0.0; 12];
    fmu.get_real(&STATES, &mut x);
    State::from_column_slice(&x)
}

/// All the Real outputs, in declaration order.
fn real_outputs() -> Vec<u32> {
    cl::VARIABLES.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real).map(|v| v.vr).collect()
}

/// 60 000 steps of 1 ms with a get of every Real output after each; returns the final state.
fn fmu_1ms_steps_final_state(fmu: &mut capi::Instance, outs: &[u32], vals: &mut [f64]) -> State {
    start(fmu);
    for k in 0..STEPS {
        fmu.do_step_at(k as f64 * H, H);
        fmu.get_real(outs, vals);
        black_box(&*vals);
    }
    let mut x = [0.0; 12];
    fmu.get_real(&STATES, &mut x);
    State::from_column_slice(&x)
}

fn closed_loop_fmu_one_step() -> Routine<'static> {
    let mut fmu = capi::Instance::new(cl::GUID, "closed_loop_one_step");
    scenarios(move || {
        black_box(fmu_one_step_final_state(&mut fmu));
    })
}

fn closed_loop_fmu_1ms_steps() -> Routine<'static> {
    let mut fmu = capi::Instance::new(cl::GUID, "closed_loop_1ms_steps");
    let outs = real_outputs();
    let mut vals = vec![0.0; outs.len()];
    scenarios(move || {
        black_box(fmu_1ms_steps_final_state(&mut fmu, &outs, &mut vals));
    })
}

type Make = fn() -> Routine<'static>;

const ROUTINES: [(&str, Make); 4] = [
    ("c_loop", c_loop),
    ("sim_run", sim_run),
    ("closed_loop_fmu_one_step", closed_loop_fmu_one_step),
    ("closed_loop_fmu_1ms_steps", closed_loop_fmu_1ms_steps),
];

struct Pair {
    label: &'static str,
    /// key of the `figure` line of the ratio
    key: &'static str,
    baseline: &'static str,
    measured: &'static str,
    target: &'static str,
}

const PAIRS: [Pair; 4] = [
    Pair {
        label: "plain Rust loop (sim::run)",
        key: "sim_run/c_loop",
        baseline: "c_loop",
        measured: "sim_run",
        target: "",
    },
    Pair {
        label: "QuadrotorClosedLoop, one 60 s doStep",
        key: "closed_loop_fmu_one_step/c_loop",
        baseline: "c_loop",
        measured: "closed_loop_fmu_one_step",
        target: "<= 1.3",
    },
    Pair {
        label: "QuadrotorClosedLoop, 60 000 doSteps of 1 ms + get all outputs",
        key: "closed_loop_fmu_1ms_steps/c_loop",
        baseline: "c_loop",
        measured: "closed_loop_fmu_1ms_steps",
        target: "",
    },
    Pair {
        label: "QuadrotorClosedLoop, one 60 s doStep",
        key: "closed_loop_fmu_one_step/sim_run",
        baseline: "sim_run",
        measured: "closed_loop_fmu_one_step",
        target: "",
    },
];

fn make(id: &str) -> Option<Routine<'static>> {
    ROUTINES.iter().find(|(name, _)| *name == id).map(|(_, m)| m())
}

/// The four routines compute the same loop: the same final state as `sim::run` (bit for bit
/// here; within the C test's 1e-12 anywhere, benches/c_baseline/tests/matches_rust.rs).
fn check_same_work() {
    let want = sim_final_state();
    let mut fmu = capi::Instance::new(cl::GUID, "closed_loop_check");
    let outs = real_outputs();
    assert!(outs.len() > 12, "QuadrotorClosedLoop's Real outputs: the 12 states and more");
    let mut vals = vec![0.0; outs.len()];
    for (name, got) in [
        ("c_loop", c_final_state()),
        ("closed_loop_fmu_one_step", fmu_one_step_final_state(&mut fmu)),
        ("closed_loop_fmu_1ms_steps", fmu_1ms_steps_final_state(&mut fmu, &outs, &mut vals)),
    ] {
        let d = (got - want).amax();
        assert!(d <= 1e-12, "{name}: final state differs from sim::run's by {d:e}");
        println!("check: {name} final state vs sim::run: largest |difference| {d:e}");
    }
}

fn main() {
    let mut find = |id: &str| make(id);
    if report::run_one_from_env(&mut find) {
        return;
    }
    check_same_work();
    let mut c = report::criterion(root());
    {
        let mut g = c.benchmark_group("whole_loop");
        g.sampling_mode(SamplingMode::Flat);
        g.sample_size(10);
        for (id, m) in ROUTINES {
            let mut r = m();
            g.bench_function(id, |b| b.iter_custom(&mut r));
        }
        g.finish();
    }
    c.final_summary();
    if !report::measuring() {
        return;
    }
    let rows: Vec<report::Row> = PAIRS
        .iter()
        .map(|p| report::Row {
            label: p.label,
            group: "whole_loop",
            baseline: p.baseline,
            measured: p.measured,
            target: p.target,
        })
        .collect();
    report::print_ratios(root(), "60 s paper scenario against straight-line C (criterion medians per scenario)", &rows);
    const ROUNDS: usize = 41;
    report::interleaved_header_with(
        "60 s paper scenario against straight-line C (per scenario)",
        &format!("median over {ROUNDS} rounds, each running the four routines back to back in a rotating order"),
    );
    let mut rs: Vec<Routine> = ROUTINES.iter().map(|(_, m)| m()).collect();
    let rounds = report::round_robin(&mut rs, 1, ROUNDS);
    let index = |id: &str| ROUTINES.iter().position(|(name, _)| *name == id).unwrap();
    let mut figures = Vec::new();
    for p in &PAIRS {
        let m = rounds.pair(index(p.baseline), index(p.measured));
        report::interleaved_row(p.label, p.baseline, m, p.target);
        figures.push((p.key, m.2));
    }
    println!();
    for (i, (id, _)) in ROUTINES.iter().enumerate() {
        let ns = rounds.median_ns(i);
        println!(
            "{id}: {:.0} ns per closed-loop step ({:.2} ms per scenario, median of the rounds)",
            ns / STEPS as f64,
            ns / 1e6
        );
        report::figure(&format!("{id}.ns_per_step"), ns / STEPS as f64);
    }
    for (key, r) in figures {
        report::figure(&format!("{key}.ratio"), r);
    }
}

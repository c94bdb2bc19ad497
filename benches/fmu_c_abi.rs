//! Cost of the FMI layer: each FMU driven in-process through its exported C functions
//! (`quadrotor_fmu::fmi2::fmi2DoStep` etc., exactly what a host calls after loading the shared
//! library) against the same computation called directly in Rust, in the same run.
//!
//!     cargo bench --bench fmu_c_abi [-- --warm-up-time 1 --measurement-time 3]
//!
//! - plant: `fmi2DoStep(h = 1 ms)` vs `dynamics::advance` (same state, same input, parameters
//!   as run-time values; a spinning hover so the state stays bounded); also set U1..U4 + doStep
//!   + get the 12 states;
//! - controller: set its 30 inputs + get U1..U4 + doStep vs `Controller::output` + `tune`
//!   (the plain loop's sample: the output, then the tuning on it);
//! - trajectory: doStep + get its 18 outputs vs `Trajectory::update`; also doStep + a get of no
//!   variables, the floor of the two calls a host makes per point without the model's work.
//!
//! Each timed batch restarts at t = 0 every 60 000 steps (the paper scenario's length), outside
//! the timed region, on both sides. At the end two tables are printed: criterion's medians and
//! their ratios, and ratios measured interleaved (baseline and FMU back to back, many rounds,
//! median ratio), which is the robust figure on a shared machine.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use fmi2_slave::model::Causality;
use quadrotor::control::{Controller, ControllerConfig, Method};
use quadrotor::dynamics::{self, idx, PlantParams, State};
use quadrotor::sim::{self, SimConfig};
use quadrotor::trajectory::{Reference, Trajectory};
use quadrotor_fmu::generated::{quadrotor_plant as qp, reference_trajectory as rt, smc_bp_controller as sc};

#[path = "support/capi.rs"]
mod capi;
#[path = "support/report.rs"]
mod report;

use report::Routine;

const H: f64 = 1e-3;
const RESTART: u64 = 60_000;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Time `iters` calls of `step(state, k)`, k = 0.. restarting (untimed `restart(state)`)
/// every RESTART steps.
fn timed<S>(
    iters: u64,
    state: &mut S,
    restart: &mut impl FnMut(&mut S),
    step: &mut impl FnMut(&mut S, u64),
) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(RESTART);
        restart(state);
        let t0 = Instant::now();
        for k in 0..n {
            step(state, k);
        }
        total += t0.elapsed();
        left -= n;
    }
    total
}

/// A [`Routine`] owning its state.
fn routine<'a, S: 'a>(
    mut state: S,
    mut restart: impl FnMut(&mut S) + 'a,
    mut step: impl FnMut(&mut S, u64) + 'a,
) -> Routine<'a> {
    Box::new(move |iters| timed(iters, &mut state, &mut restart, &mut step))
}

const PLANT_STATE: [u32; 12] = [
    qp::vr::x,
    qp::vr::y,
    qp::vr::z,
    qp::vr::phi,
    qp::vr::theta,
    qp::vr::psi,
    qp::vr::x_dot,
    qp::vr::y_dot,
    qp::vr::z_dot,
    qp::vr::phi_dot,
    qp::vr::theta_dot,
    qp::vr::psi_dot,
];
const PLANT_U: [u32; 4] = [qp::vr::U1, qp::vr::U2, qp::vr::U3, qp::vr::U4];

/// Hover thrust while spinning about z: the state stays bounded and ψ keeps changing.
fn plant_start() -> (State, [f64; 4]) {
    let p = PlantParams::TABLE1;
    let mut x = State::zeros();
    x[idx::X] = 1.0;
    x[idx::Z] = 2.0;
    x[idx::PSI_DOT] = 1.0;
    (x, [p.m_kg * p.g, 0.0, 0.0, 0.0])
}

fn plant_direct() -> Routine<'static> {
    let (x0, u) = plant_start();
    // Parameters, step and sub-step as run-time values (as the FMU has them), not constants the
    // compiler could fold into the integrator.
    let (p, h, max_step) = (black_box(PlantParams::TABLE1), black_box(H), black_box(H));
    routine(
        x0,
        move |x| *x = x0,
        move |x, k| {
            dynamics::advance(&p, black_box(x), black_box(&u), k as f64 * h, h, max_step).unwrap();
        },
    )
}

fn plant_fmu(set_and_get: bool) -> Routine<'static> {
    let (x0, u) = plant_start();
    let fmu = capi::Instance::new(qp::GUID, if set_and_get { "plant_sg" } else { "plant" });
    let mut out = [0.0; 12];
    routine(
        fmu,
        move |fmu| {
            fmu.reset_to_instantiated();
            fmu.set_real(&PLANT_STATE, x0.as_slice());
            fmu.set_real(&PLANT_U, &u);
            fmu.initialize();
        },
        move |fmu, k| {
            if set_and_get {
                fmu.set_real(&PLANT_U, black_box(&u));
                fmu.do_step_at(k as f64 * H, H);
                fmu.get_real(&PLANT_STATE, &mut out);
                black_box(&out);
            } else {
                fmu.do_step_at(black_box(k as f64 * H), H);
            }
        },
    )
}

/// A realistic sample: the paper run (improved BP, nominal plant) at t = 15 s, mid-move.
fn sample_at_15s() -> (Reference, State) {
    let cfg = SimConfig { t_end_s: 15.0, ..SimConfig::paper(Method::ImprovedBp, sim::plants::NOMINAL) };
    let mut last = None;
    sim::run(&cfg, |s| last = Some((s.reference, s.state))).unwrap();
    last.unwrap()
}

fn controller_direct() -> Routine<'static> {
    let (r, x) = sample_at_15s();
    let ctl = Controller::new(black_box(ControllerConfig::paper(Method::ImprovedBp)));
    routine(
        ctl,
        |ctl| ctl.reset(),
        move |ctl, _| {
            let o = ctl.output(black_box(&r), black_box(&x)).unwrap();
            ctl.tune(&o).unwrap();
            black_box(o.u);
        },
    )
}

fn controller_fmu() -> Routine<'static> {
    let (r, x) = sample_at_15s();
    // The 30 inputs the paper loop drives, in declaration order: the 12 measured states, then
    // the reference (the body rates p q r are read only with rate_input = body_rates).
    let vrs: Vec<u32> = sc::VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input && !matches!(v.name, "p" | "q" | "r"))
        .map(|v| v.vr)
        .collect();
    let mut vals: Vec<f64> = x.iter().copied().collect();
    for part in [&r.x[..], &r.y[..], &r.z[..], &r.psi[..]] {
        vals.extend_from_slice(part);
    }
    assert_eq!((vrs.len(), vals.len()), (30, 30));
    let u_vrs = [sc::vr::U1, sc::vr::U2, sc::vr::U3, sc::vr::U4];
    let mut u = [0.0; 4];
    routine(
        capi::Instance::new(sc::GUID, "controller"),
        |fmu| fmu.reset(),
        move |fmu, k| {
            fmu.set_real(&vrs, black_box(&vals));
            fmu.get_real(&u_vrs, &mut u);
            fmu.do_step_at(k as f64 * H, H);
            black_box(&u);
        },
    )
}

fn trajectory_direct() -> Routine<'static> {
    let traj = black_box(Trajectory::table3());
    routine(
        (),
        |_| {},
        move |_, k| {
            black_box(traj.update(black_box((k + 1) as f64 * H)));
        },
    )
}

fn trajectory_fmu() -> Routine<'static> {
    let outs: Vec<u32> = rt::VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect();
    assert_eq!(outs.len(), 18);
    let mut out = [0.0; 18];
    routine(
        capi::Instance::new(rt::GUID, "trajectory"),
        |fmu| fmu.reset(),
        move |fmu, k| {
            fmu.do_step_at(k as f64 * H, H);
            fmu.get_real(&outs, &mut out);
            black_box(&out);
        },
    )
}

/// The floor of the two calls a host makes per point, without the model's work: the
/// trajectory's doStep (its clock) and an fmi2GetReal of no variables.
fn trajectory_fmu_calls_only() -> Routine<'static> {
    let mut none = [0.0; 0];
    routine(
        capi::Instance::new(rt::GUID, "trajectory_floor"),
        |fmu| fmu.reset(),
        move |fmu, k| {
            fmu.do_step_at(k as f64 * H, H);
            fmu.get_real(&[], &mut none);
            black_box(&none);
        },
    )
}

struct Pair {
    label: &'static str,
    group: &'static str,
    baseline: (&'static str, fn() -> Routine<'static>),
    measured: (&'static str, fn() -> Routine<'static>),
    target: &'static str,
}

fn pairs() -> Vec<Pair> {
    vec![
        Pair {
            label: "plant doStep, h = 1 ms",
            group: "plant",
            baseline: ("direct_advance", plant_direct),
            measured: ("c_abi_do_step", || plant_fmu(false)),
            target: "<= 1.10",
        },
        Pair {
            label: "plant set U + doStep + get X",
            group: "plant",
            baseline: ("direct_advance", plant_direct),
            measured: ("c_abi_set_step_get", || plant_fmu(true)),
            target: "",
        },
        Pair {
            label: "controller set 30 + get U + doStep",
            group: "controller",
            baseline: ("direct_output_step", controller_direct),
            measured: ("c_abi_set_get_step", controller_fmu),
            target: "",
        },
        Pair {
            label: "trajectory doStep + get 18",
            group: "trajectory",
            baseline: ("direct_update", trajectory_direct),
            measured: ("c_abi_step_get", trajectory_fmu),
            target: "",
        },
        Pair {
            label: "trajectory doStep + get none (the calls alone)",
            group: "trajectory",
            baseline: ("direct_update", trajectory_direct),
            measured: ("c_abi_calls_only", trajectory_fmu_calls_only),
            target: "",
        },
    ]
}

fn main() {
    let pairs = pairs();
    let mut find = |id: &str| {
        pairs.iter().flat_map(|p| [p.baseline, p.measured]).find(|(name, _)| *name == id).map(|(_, make)| make())
    };
    if report::run_one_from_env(&mut find) {
        return;
    }
    let mut c = report::criterion(root());
    let mut done: Vec<(&str, &str)> = Vec::new();
    for p in &pairs {
        let mut g = c.benchmark_group(p.group);
        for (id, make) in [p.baseline, p.measured] {
            if done.contains(&(p.group, id)) {
                continue;
            }
            done.push((p.group, id));
            let mut r = make();
            g.bench_function(id, |b| b.iter_custom(&mut r));
        }
        g.finish();
    }
    c.final_summary();
    if report::measuring() {
        let rows: Vec<report::Row> = pairs
            .iter()
            .map(|p| report::Row {
                label: p.label,
                group: p.group,
                baseline: p.baseline.0,
                measured: p.measured.0,
                target: p.target,
            })
            .collect();
        report::print_ratios(root(), "FMI C ABI vs direct Rust (criterion medians)", &rows);
        const ROUNDS: usize = 41;
        report::interleaved_header("FMI C ABI vs direct Rust", ROUNDS);
        for p in &pairs {
            let (mut a, mut b) = ((p.baseline.1)(), (p.measured.1)());
            let batch = if p.group == "trajectory" { 200_000 } else { 20_000 };
            report::interleaved_row(
                p.label,
                p.baseline.0,
                report::interleaved(&mut a, &mut b, batch, ROUNDS),
                p.target,
            );
        }
        println!();
    }
}

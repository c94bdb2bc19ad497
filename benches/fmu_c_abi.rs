//! Cost of the FMI layer: each FMU driven in-process through its exported C functions
//! (`quadrotor_fmu::fmi2::fmi2DoStep` etc., exactly what a host calls after loading the shared
//! library) against the same computation called directly in Rust, in the same run.
//!
//!     cargo bench --bench fmu_c_abi [-- --warm-up-time 1 --measurement-time 3]
//!
//! Prints a Markdown table of medians and ratios (measured / direct) at the end.
//!
//! - plant: `fmi2DoStep(h = 1 ms)` vs `dynamics::advance` (same state, same input; a spinning
//!   hover so the state stays bounded); also set U1..U4 + doStep + get the 12 states;
//! - controller: set its 30 inputs + get U1..U4 + doStep vs `Controller::output` + `step`;
//! - trajectory: doStep + get its 18 outputs vs `Trajectory::update`.
//!
//! Each timed batch restarts at t = 0 every 60 000 steps (the paper scenario's length), outside
//! the timed region, on both sides.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::Criterion;
use quadrotor_fmu::control::{Controller, ControllerConfig, Method};
use quadrotor_fmu::dynamics::{self, idx, PlantParams, State};
use quadrotor_fmu::model::generated::{quadrotor_plant as qp, reference_trajectory as rt, smc_bp_controller as sc};
use quadrotor_fmu::sim::{self, SimConfig};
use quadrotor_fmu::trajectory::{Reference, Trajectory};

#[path = "support/capi.rs"]
mod capi;
#[path = "support/report.rs"]
mod report;

const H: f64 = 1e-3;
const RESTART: u64 = 60_000;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Time `iters` calls of `step(state, k)`, k = 0.. restarting (untimed `restart(state)`)
/// every RESTART steps.
fn timed<S>(iters: u64, state: &mut S, mut restart: impl FnMut(&mut S), mut step: impl FnMut(&mut S, u64)) -> Duration {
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

fn bench_plant(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant");
    let p = PlantParams::TABLE1;
    let (x0, u) = plant_start();
    g.bench_function("direct_advance", |b| {
        // Parameters, step and sub-step as run-time values (as the FMU has them), not constants
        // the compiler could fold into the integrator.
        let (p, h, max_step) = (black_box(p), black_box(H), black_box(H));
        let mut x = x0;
        b.iter_custom(|iters| {
            timed(iters, &mut x, |x| *x = x0, |x, k| {
                dynamics::advance(&p, black_box(x), black_box(&u), k as f64 * h, h, max_step).unwrap();
            })
        })
    });
    let mut fmu = capi::Instance::new(qp::GUID, "plant");
    let restart = |fmu: &mut capi::Instance| {
        fmu.reset_to_instantiated();
        fmu.set_real(&PLANT_STATE, x0.as_slice());
        fmu.set_real(&PLANT_U, &u);
        fmu.initialize();
    };
    g.bench_function("c_abi_do_step", |b| {
        b.iter_custom(|iters| {
            let fmu = &mut fmu;
            let mut t = 0.0;
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(RESTART);
                restart(fmu);
                let t0 = Instant::now();
                for k in 0..n {
                    t = k as f64 * H;
                    fmu.do_step_at(black_box(t), H);
                }
                total += t0.elapsed();
                left -= n;
            }
            black_box(t);
            total
        })
    });
    g.bench_function("c_abi_set_step_get", |b| {
        b.iter_custom(|iters| {
            let fmu = &mut fmu;
            let mut out = [0.0; 12];
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(RESTART);
                restart(fmu);
                let t0 = Instant::now();
                for k in 0..n {
                    fmu.set_real(&PLANT_U, black_box(&u));
                    fmu.do_step_at(k as f64 * H, H);
                    fmu.get_real(&PLANT_STATE, &mut out);
                    black_box(&out);
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
    g.finish();
}

/// The controller's 30 inputs in declaration order (12 measured states, then the reference).
fn controller_inputs() -> Vec<u32> {
    sc::VARIABLES.iter().filter(|v| v.causality == quadrotor_fmu::model::Causality::Input).map(|v| v.vr).collect()
}

fn input_values(r: &Reference, x: &State) -> Vec<f64> {
    let mut v: Vec<f64> = x.iter().copied().collect();
    v.extend_from_slice(&r.x);
    v.extend_from_slice(&r.y);
    v.extend_from_slice(&r.z);
    v.extend_from_slice(&r.psi);
    v
}

/// A realistic sample: the paper run (improved BP, nominal plant) at t = 15 s, mid-move.
fn sample_at_15s() -> (Reference, State) {
    let cfg = SimConfig { t_end_s: 15.0, ..SimConfig::paper(Method::ImprovedBp, sim::plants::NOMINAL) };
    let mut last = None;
    sim::run(&cfg, |s| last = Some((s.reference, s.state))).unwrap();
    last.unwrap()
}

fn bench_controller(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller");
    let (r, x) = sample_at_15s();
    let cfg = black_box(ControllerConfig::paper(Method::ImprovedBp));
    g.bench_function("direct_output_step", |b| {
        let mut ctl = Controller::new(cfg).unwrap();
        b.iter_custom(|iters| {
            timed(iters, &mut ctl, |ctl| ctl.reset(), |ctl, _| {
                let o = ctl.output(black_box(&r), black_box(&x)).unwrap();
                ctl.step(&r, &x).unwrap();
                black_box(o.u);
            })
        })
    });
    let vrs = controller_inputs();
    let vals = input_values(&r, &x);
    assert_eq!(vrs.len(), 30);
    assert_eq!(vrs.len(), vals.len());
    let u_vrs = [sc::vr::U1, sc::vr::U2, sc::vr::U3, sc::vr::U4];
    let mut fmu = capi::Instance::new(sc::GUID, "controller");
    g.bench_function("c_abi_set_get_step", |b| {
        let mut u = [0.0; 4];
        b.iter_custom(|iters| {
            let fmu = &mut fmu;
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(RESTART);
                fmu.reset();
                let t0 = Instant::now();
                for k in 0..n {
                    fmu.set_real(&vrs, black_box(&vals));
                    fmu.get_real(&u_vrs, &mut u);
                    fmu.do_step_at(k as f64 * H, H);
                    black_box(&u);
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
    g.finish();
}

fn bench_trajectory(c: &mut Criterion) {
    let mut g = c.benchmark_group("trajectory");
    let traj = black_box(Trajectory::table3());
    g.bench_function("direct_update", |b| {
        b.iter_custom(|iters| {
            timed(iters, &mut (), |_| {}, |_, k| {
                black_box(traj.update(black_box((k + 1) as f64 * H)));
            })
        })
    });
    let outs: Vec<u32> = rt::VARIABLES.iter().filter(|v| v.causality == quadrotor_fmu::model::Causality::Output).map(|v| v.vr).collect();
    assert_eq!(outs.len(), 18);
    let mut fmu = capi::Instance::new(rt::GUID, "trajectory");
    g.bench_function("c_abi_step_get", |b| {
        let mut out = [0.0; 18];
        b.iter_custom(|iters| {
            let fmu = &mut fmu;
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let n = left.min(RESTART);
                fmu.reset();
                let t0 = Instant::now();
                for k in 0..n {
                    fmu.do_step_at(k as f64 * H, H);
                    fmu.get_real(&outs, &mut out);
                    black_box(&out);
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
    g.finish();
}

fn main() {
    let mut c = report::criterion(root());
    bench_plant(&mut c);
    bench_controller(&mut c);
    bench_trajectory(&mut c);
    c.final_summary();
    if report::measuring() {
        use report::Row;
        report::print_ratios(
            root(),
            "FMI C ABI vs direct Rust (median per call sequence)",
            &[
                Row { label: "plant doStep, h = 1 ms", group: "plant", baseline: "direct_advance", measured: "c_abi_do_step", target: "<= 1.10" },
                Row { label: "plant set U + doStep + get X", group: "plant", baseline: "direct_advance", measured: "c_abi_set_step_get", target: "" },
                Row { label: "controller set 30 + get U + doStep", group: "controller", baseline: "direct_output_step", measured: "c_abi_set_get_step", target: "" },
                Row { label: "trajectory doStep + get 18", group: "trajectory", baseline: "direct_update", measured: "c_abi_step_get", target: "" },
            ],
        );
    }
}

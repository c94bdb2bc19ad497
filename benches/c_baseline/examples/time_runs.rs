//! Times whole runs of the straight-line C loop (`qc_run` of the paper scenario: improved BP,
//! nominal plant, 60 s at 1 ms), the baseline of the Monte Carlo throughput bound
//! (scripts/montecarlo-throughput.sh: 2 cores ÷ the cost of one run).
//!
//!     cargo run --release -p quadrotor-c-baseline --example time_runs -- [RUNS] [THREADS]
//!
//! RUNS runs (default 20) one after the other on each of THREADS threads (default 1) started
//! together; prints the median and the fastest run, the median CPU time of a run (the thread's
//! own, which other jobs on a shared machine do not inflate; Linux only), the runs per second of
//! all threads together, then `figure NAME VALUE` lines for the script. One run is checked before
//! timing (it must complete: 60 001 samples).

use std::time::Instant;

use quadrotor_c_baseline::{run, Config};

/// This thread's CPU time in s (CLOCK_THREAD_CPUTIME_ID), NaN where it is not available.
#[cfg(target_os = "linux")]
fn thread_cpu_s() -> f64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec (two 64-bit fields on 64-bit Linux), which
    // clock_gettime fills; it keeps no pointer to it.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc == 0 {
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    } else {
        f64::NAN
    }
}

#[cfg(not(target_os = "linux"))]
fn thread_cpu_s() -> f64 {
    f64::NAN
}

/// Run `n` whole scenarios; the (wall, CPU) seconds of each.
fn time_runs(cfg: &Config, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|_| {
            let (t0, c0) = (Instant::now(), thread_cpu_s());
            let out = run(std::hint::black_box(cfg)).expect("the paper scenario completes");
            std::hint::black_box(out);
            (t0.elapsed().as_secs_f64(), thread_cpu_s() - c0)
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().map(|a| a.parse().expect("RUNS: a whole number")).unwrap_or(20).max(1);
    let threads: usize = args.next().map(|a| a.parse().expect("THREADS: a whole number")).unwrap_or(1).max(1);
    let cfg = Config::paper();
    let check = run(&cfg).expect("the paper scenario completes");
    assert_eq!(check.samples, 60_001, "samples of the paper scenario");

    let t0 = Instant::now();
    let all: Vec<(f64, f64)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads).map(|_| s.spawn(|| time_runs(&cfg, runs))).collect();
        handles.into_iter().flat_map(|h| h.join().expect("a timing thread panicked")).collect()
    });
    let wall = t0.elapsed().as_secs_f64();
    let n = all.len();
    let mut walls: Vec<f64> = all.iter().map(|r| r.0).collect();
    let mut cpus: Vec<f64> = all.iter().map(|r| r.1).collect();
    let med = median(&mut walls);
    let best = walls[0];
    let cpu = median(&mut cpus);
    let rate = n as f64 / wall;
    println!(
        "straight-line C, paper scenario (60 001 samples): {n} runs on {threads} thread(s): \
         median {:.2} ms, fastest {:.2} ms per run, median CPU time {:.2} ms; {rate:.1} runs/s together",
        med * 1e3,
        best * 1e3,
        cpu * 1e3
    );
    println!("figure c_run_ms_median {:.4}", med * 1e3);
    println!("figure c_run_ms_min {:.4}", best * 1e3);
    println!("figure c_run_cpu_ms_median {:.4}", cpu * 1e3);
    println!("figure c_runs_per_s_{threads}_threads {rate:.3}");
}

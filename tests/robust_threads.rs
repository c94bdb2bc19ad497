//! Instances on many threads at once through the C API give bit-identical results to running
//! them one by one, and their log lines never cross.
//!
//! Four different three-FMU closed loops (methods 1/2/3, nominal and heavier plant, another yaw
//! reference), 5 s at h = 1 ms each, plus the QuadrotorClosedLoop FMU when the registry has it:
//! run sequentially for a reference trace (every value read with fmi2OK, as bit patterns), then
//! all at once on their own threads (instantiated concurrently after a barrier), twice, and eight
//! copies of one loop at once. Every thread also keeps an instance of its own name that makes
//! refused calls; each log line must reach that thread's logger with that name.

mod common;

use std::sync::{Arc, Barrier};
use std::thread;

use common::robust::*;
use common::*;

const STEPS: usize = 5000;

fn configs() -> Vec<LoopParams> {
    vec![
        LoopParams { controller_int: vec![("method", 3)], ..Default::default() },
        LoopParams { controller_int: vec![("method", 2)], plant: vec![("m", 2.2)], ..Default::default() },
        LoopParams { controller_int: vec![("method", 1)], ..Default::default() },
        LoopParams {
            controller_int: vec![("method", 3)],
            trajectory: vec![("wp1_psi", 0.8), ("wp1_x", 0.5), ("wp1_t", 3.0)],
            ..Default::default()
        },
    ]
}

/// One run: the trace of every value read, plus the count of log lines of a noisy neighbour.
fn run(p: &LoopParams, tag: &str) -> Vec<u64> {
    let mut lp = ClosedLoop::new(p, H).unwrap();
    let noisy = Fmu::of(kind("QuadrotorPlant").guid, tag, false);
    let mut refused = 0;
    for k in 0..STEPS {
        lp.step().unwrap_or_else(|e| panic!("{tag}: {e:?}"));
        if k % 250 == 0 {
            assert_eq!(noisy.do_step(1.0, H), ERROR);
            refused += 1;
        }
    }
    let logs = noisy.take_logs();
    assert_eq!(logs.len(), refused, "{tag}: {logs:?}");
    assert!(
        logs.iter().all(|e| e.instance == tag && e.message == "fmi2DoStep: not allowed in state Instantiated"),
        "{tag}: {logs:?}"
    );
    for f in [&lp.plant, &lp.controller, &lp.trajectory] {
        assert!(f.logs().is_empty(), "{tag}: {:?}", f.logs());
    }
    lp.trace
}

/// The closed-loop FMU, 5 s in steps of 10 ms, reading every Real output after each.
fn run_closed_loop_fmu(tag: &str) -> Vec<u64> {
    let Some(k) = kinds().iter().find(|k| k.model_name == "QuadrotorClosedLoop") else {
        return Vec::new();
    };
    let f = Fmu::of(k.guid, tag, false);
    try_init(&f).unwrap();
    let outs = real_outputs(k);
    let mut trace = Vec::new();
    for i in 0..(STEPS / 10) {
        f.step_ok(i as f64 * 0.01, 0.01);
        let (s, v) = f.get_real(&outs);
        assert_eq!(s, OK);
        assert!(v.iter().all(|x| x.is_finite()));
        trace.extend(v.iter().map(|x| x.to_bits()));
    }
    trace
}

#[test]
fn parallel_closed_loops_are_bit_identical_to_sequential_ones() {
    let cfgs = configs();
    let sequential: Vec<Vec<u64>> = cfgs.iter().enumerate().map(|(i, p)| run(p, &format!("seq{i}"))).collect();
    let cl_seq = run_closed_loop_fmu("cl-seq");
    for (i, t) in sequential.iter().enumerate() {
        assert!(t.len() > STEPS * 40, "loop {i}: trace of {} values", t.len());
    }
    // The four loops differ from each other (so a mix-up would show).
    for i in 0..cfgs.len() {
        for j in i + 1..cfgs.len() {
            assert!(sequential[i] != sequential[j], "loops {i} and {j} give the same trace");
        }
    }
    for round in 0..2 {
        let n = cfgs.len() + 1;
        let barrier = Arc::new(Barrier::new(n));
        let mut handles = Vec::new();
        for (i, p) in cfgs.iter().cloned().enumerate() {
            let b = barrier.clone();
            handles.push(thread::spawn(move || {
                b.wait();
                run(&p, &format!("par{round}-{i}"))
            }));
        }
        let b = barrier.clone();
        let cl = thread::spawn(move || {
            b.wait();
            run_closed_loop_fmu(&format!("cl-par{round}"))
        });
        let results: Vec<Vec<u64>> = handles.into_iter().map(|h| h.join().expect("thread panicked")).collect();
        for (i, (par, seq)) in results.iter().zip(&sequential).enumerate() {
            assert!(
                par == seq,
                "round {round}: loop {i} on a thread differs from its sequential run (hash {:x} vs {:x})",
                fnv(par),
                fnv(seq)
            );
        }
        assert!(cl.join().unwrap() == cl_seq, "round {round}: the closed-loop FMU on a thread differs");
    }
    // Eight copies of one loop at once.
    let barrier = Arc::new(Barrier::new(8));
    let handles: Vec<_> = (0..8)
        .map(|i| {
            let b = barrier.clone();
            let p = cfgs[0].clone();
            thread::spawn(move || {
                b.wait();
                run(&p, &format!("copy{i}"))
            })
        })
        .collect();
    for (i, h) in handles.into_iter().enumerate() {
        assert!(h.join().unwrap() == sequential[0], "copy {i} differs");
    }
    eprintln!(
        "threads: {} loops x {STEPS} steps, hashes {:x?}; closed-loop FMU {} values",
        cfgs.len(),
        sequential.iter().map(|t| fnv(t)).collect::<Vec<_>>(),
        cl_seq.len()
    );
}

/// Many instances created and freed concurrently (fmi2Instantiate / fmi2FreeInstance from many
/// threads), each stepping and saving/restoring its own state.
#[test]
fn concurrent_instantiate_step_save_restore_free() {
    let handles: Vec<_> = (0..8)
        .map(|i| {
            thread::spawn(move || {
                for round in 0..50 {
                    for k in kinds() {
                        let f = Fmu::of(k.guid, &format!("t{i}-{round}"), false);
                        try_init(&f).unwrap();
                        f.step_ok(0.0, H);
                        let b = f.snapshot();
                        f.step_ok(H, H);
                        f.restore(&b);
                        assert_eq!(f.time(), H);
                        assert!(f.snapshot() == b);
                        // Nothing but SmcBpController's one-time warning that its inputs were never set.
                        assert!(warnings_as_ok(OK, f.logs()).1.is_empty());
                        f.free();
                    }
                }
            })
        })
        .collect();
    for h in handles {
        h.join().expect("thread panicked");
    }
}

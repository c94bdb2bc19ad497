//! One simulated hour of the plant at h = 1 ms (3.6e6 fmi2DoStep calls) through the C API,
//! hovering (U1 = m·g): the FMU's time is exactly start + n·h at the end (fmi2GetRealStatus
//! LastSuccessfulTime == 3600.0 == n·h, bit for bit, and equal to the same product at every
//! checkpoint), and the state stays finite and at hover.

mod common;

use std::time::Instant;

use common::robust::*;
use common::*;

#[test]
fn one_hour_at_1_ms_keeps_exact_time_and_stays_finite() {
    let kind = kind("QuadrotorPlant");
    let fmu = new_fmu(kind);
    let (m, g) = (start_real(var(kind, "m")), start_real(var(kind, "g")));
    // stopTime = 3600 exactly: the last step must still be accepted.
    fmu.init(0.0, Some(3600.0));
    let u = [vr_of(kind, "U1"), vr_of(kind, "U2"), vr_of(kind, "U3"), vr_of(kind, "U4")];
    assert_eq!(fmu.set_real(&u, &[m * g, 0.0, 0.0, 0.0]), OK);
    let outputs = real_outputs(kind);
    let mut states = outputs[..12].to_vec();
    states.extend(["p", "q", "r"].map(|n| vr_of(kind, n)));
    let h = 1e-3;
    let n: u64 = 3_600_000;
    let started = Instant::now();
    let mut t = 0.0f64;
    for k in 0..n {
        // A host's communication point: its own k·h (the FMU accepts it within tolerance).
        let s = fmu.do_step(t, h);
        if s != OK {
            panic!("step {k} at t = {t}: status {s}, {:?}", fmu.logs());
        }
        t = (k + 1) as f64 * h;
        if (k + 1) % 100_000 == 0 {
            let now = fmu.time();
            assert_eq!(now.to_bits(), ((k + 1) as f64 * h).to_bits(), "after {} steps", k + 1);
            let (s, x) = fmu.get_real(&outputs);
            assert_eq!(s, OK);
            assert!(x.iter().all(|v| v.is_finite()), "after {} steps: {x:?}", k + 1);
            // At hover: the 12 states (the first outputs) and the body rates stay near 0.
            let (s, x) = fmu.get_real(&states);
            assert_eq!(s, OK);
            assert!(x.iter().all(|v| v.abs() < 1e-3), "after {} steps: {x:?}", k + 1);
        }
    }
    let elapsed = started.elapsed();
    let end = fmu.time();
    assert_eq!(end, 3600.0, "LastSuccessfulTime after one hour");
    assert_eq!(end.to_bits(), (n as f64 * h).to_bits(), "LastSuccessfulTime == n·h");
    // The stop time is reached: one more step is refused, naming the stop time.
    let before = fmu.snapshot();
    let s = fmu.do_step(end, h);
    let logs = fmu.take_logs();
    assert!(s == ERROR && logs.len() == 1 && logs[0].message.contains("passes the stopTime 3600"), "{s} {logs:?}");
    assert!(fmu.snapshot() == before);
    let z = fmu.real(vr_of(kind, "z"));
    eprintln!(
        "one hour: {n} steps in {:.2} s ({:.0} ns/step through the C API); z(3600 s) = {z:e} m",
        elapsed.as_secs_f64(),
        elapsed.as_nanos() as f64 / n as f64
    );
    assert!(fmu.errors().is_empty());
}

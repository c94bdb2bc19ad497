//! `quadrotor-fmu study`: its tables for a small condition set against an independent
//! recomputation from `quadrotor::flight::fly` runs of the same flight configurations;
//! reproducibility from the seeds; the --out safety rule.

use std::path::PathBuf;
use std::process::Command;

use quadrotor::control::Method;
use quadrotor::dynamics::plant::Actuation;
use quadrotor::flight::fly;
use quadrotor_fmu_cli::study::conditions::{select, RunSeeds};
use quadrotor_fmu_cli::study::metrics::{Highpass2, RunMetrics, HF_CORNER_HZ, HF_SETTLE_S};
use quadrotor_fmu_cli::study::summary::{runs_csv, summarize, summary_csv, RunRow};

const CONDITIONS: &str = "baseline,noise_high,lag_20ms";
const SEEDS: u32 = 2;
const DURATION: f64 = 2.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A fresh folder under target/test-scratch (removed first if a previous run left it).
fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.parent().unwrap()).unwrap();
    d
}

fn study(out: &PathBuf, extra: &[&str]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_quadrotor-fmu"));
    c.current_dir(root()).args(["study", "--quiet", "--out"]).arg(out).args([
        "--conditions",
        CONDITIONS,
        "--seeds",
        &SEEDS.to_string(),
        "--duration",
        &DURATION.to_string(),
    ]);
    c.args(extra).output().unwrap()
}

fn ok(o: &std::process::Output) {
    assert!(
        o.status.success(),
        "study failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The metrics of one run recomputed from the samples of `flight::fly`, written out here:
/// e = reference − true position, RMS over all samples, max |e_z|, the 5 Hz high-pass of U1
/// over the samples with t ≥ 1 s, the fraction of saturated samples.
fn recompute(cfg: &quadrotor::flight::FlightConfig) -> RunMetrics {
    let (mut e2, mut max_ez, mut u1, mut sat, mut n) = (0.0, 0.0f64, Vec::new(), 0u64, 0u64);
    fly(cfg, DURATION, |s| {
        let e = [s.reference.x[0] - s.state[0], s.reference.y[0] - s.state[1], s.reference.z[0] - s.state[2]];
        e2 += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        max_ez = max_ez.max(e[2].abs());
        u1.push(s.output.u[0]);
        sat += u64::from(s.rotors_saturated);
        n += 1;
    })
    .unwrap();
    let mut hp = Highpass2::new(HF_CORNER_HZ, cfg.period_s);
    let y: Vec<f64> = u1.iter().map(|u| hp.push(*u)).collect();
    let kept: Vec<f64> =
        y.iter().enumerate().filter(|(k, _)| *k as f64 * cfg.period_s >= HF_SETTLE_S).map(|(_, v)| *v).collect();
    let hf = (kept.iter().map(|v| v * v).sum::<f64>() / kept.len() as f64).sqrt();
    assert_eq!(n as f64, (DURATION / cfg.period_s).round() + 1.0);
    RunMetrics {
        samples: n,
        rms_e: (e2 / n as f64).sqrt(),
        max_ez,
        hf_u1: hf,
        sat_fraction: (cfg.plant.actuation == Actuation::Rotors).then(|| sat as f64 / n as f64),
        diverged: None,
    }
}

/// The study's study.csv and summary.csv equal, byte for byte, the tables made from the
/// recomputed runs: the runner visits the same samples of the same loop, so the sums are the
/// same sums in the same order and no tolerance is needed.
fn tables_equal_recomputation(runner: &str, extra: &[&str]) {
    let out = scratch(&format!("study_vs_fly_{runner}"));
    let mut args = vec!["--runner", runner];
    args.extend(extra);
    ok(&study(&out, &args));
    let names: Vec<String> = CONDITIONS.split(',').map(String::from).collect();
    let conds = select(&names).unwrap();
    let mut rows = Vec::new();
    for c in &conds {
        for i in 0..SEEDS {
            for m in [Method::TwoSmc, Method::StandardBp, Method::ImprovedBp] {
                let s = RunSeeds::derive(c.name, i);
                rows.push(RunRow {
                    condition: c.name.into(),
                    method: m,
                    seed_index: i,
                    sensor_seed: s.sensors,
                    turbulence_seed: s.turbulence,
                    metrics: recompute(&c.config(i, m)),
                });
            }
        }
    }
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    assert_eq!(read("study.csv"), runs_csv(&rows));
    let summary = summarize(&rows, &conds.iter().map(|c| (c.name, c.model_error)).collect::<Vec<_>>());
    assert_eq!(read("summary.csv"), summary_csv(&summary));
    // Noise makes the seeds differ; the rotor condition reports saturation (none here).
    let noisy: Vec<&RunRow> = rows.iter().filter(|r| r.condition == "noise_high").collect();
    assert_ne!(noisy[0].metrics.rms_e, noisy[3].metrics.rms_e);
    assert!(read("summary.md").contains("| lag_20ms | improved_bp |"));
}

#[test]
fn domain_runner_tables_equal_recomputation_from_flight_fly() {
    tables_equal_recomputation("domain", &[]);
}

/// The default runner: QuadrotorClosedLoop.fmu through the importer, stepped at the control
/// period. Needs target/fmu (`cargo run --release -- package`).
#[test]
fn fmu_runner_tables_equal_recomputation_from_flight_fly() {
    let fmu = root().join("target/fmu/QuadrotorClosedLoop.fmu");
    assert!(fmu.is_file(), "{}: run `cargo run --release -- package` first", fmu.display());
    tables_equal_recomputation("fmu", &["--fmu", fmu.to_str().unwrap()]);
}

/// Same seeds → identical files, whatever the number of threads.
#[test]
fn same_seeds_give_identical_outputs() {
    let (a, b) = (scratch("study_repro_a"), scratch("study_repro_b"));
    ok(&study(&a, &["--runner", "domain", "--jobs", "2"]));
    ok(&study(&b, &["--runner", "domain", "--jobs", "1"]));
    for f in ["study.csv", "summary.csv", "summary.md", "rms_error.svg"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
    // A previous study's folder may be written again.
    ok(&study(&a, &["--runner", "domain"]));
}

/// An existing folder that is not a study's output is refused and left as it was.
#[test]
fn an_unrelated_out_folder_is_refused_and_untouched() {
    let d = scratch("study_unrelated");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("summary.csv"), "mine\n").unwrap();
    let o = study(&d, &["--runner", "domain"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("not a study's output"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let entries: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("summary.csv")]);
    assert_eq!(std::fs::read_to_string(d.join("summary.csv")).unwrap(), "mine\n");
    // A study folder holding a file of ours that the study did not write: refused too.
    let s = scratch("study_foreign_file");
    ok(&study(&s, &["--runner", "domain"]));
    std::fs::write(s.join(".quadrotor-fmu-study"), "study.csv\n").unwrap();
    let o = study(&s, &["--runner", "domain"]);
    assert!(!o.status.success());
}

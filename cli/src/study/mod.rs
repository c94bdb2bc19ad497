//! `quadrotor-fmu study` (issue 14): the three methods over a matrix of flight conditions
//! ([`conditions::CONDITIONS`]), several seeds each, flown by a [`runner::Runner`]; per-run
//! metrics ([`metrics`]), the summary over seeds with a verdict on each of the paper's claims
//! per condition ([`summary`]), written as CSV, Markdown and SVG figures. Definitions in
//! docs/metrics.md ("Study").
#![forbid(unsafe_code)]

pub mod conditions;
pub mod metrics;
pub mod runner;
pub mod summary;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use conditions::{Condition, RunSeeds};
use runner::{Runner, METHODS};
use summary::{summarize, RunRow, SummaryRow};

use crate::report::svg::{render, Panel, Series, COLORS};

/// What to study.
pub struct StudyOptions {
    pub conditions: Vec<&'static Condition>,
    /// Seed indices 0..seeds.
    pub seeds: u32,
    /// Flight duration \[s\].
    pub duration_s: f64,
    /// Worker threads.
    pub jobs: usize,
    /// Progress on stderr.
    pub progress: bool,
}

/// Fly every (condition, method, seed) of `opts` with `runner`, `opts.jobs` at a time. The
/// rows come back in the order condition, seed, method, whatever the threads' timing.
pub fn run_study(opts: &StudyOptions, runner: &dyn Runner) -> Result<Vec<RunRow>, String> {
    let mut jobs = Vec::new();
    for c in &opts.conditions {
        for i in 0..opts.seeds {
            for m in METHODS {
                jobs.push((*c, i, m));
            }
        }
    }
    let total = jobs.len();
    let results: Mutex<Vec<Option<Result<RunRow, String>>>> = Mutex::new(vec![None; total]);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let started = Instant::now();
    let worker = || loop {
        let j = next.fetch_add(1, Ordering::SeqCst);
        let Some(&(c, i, m)) = jobs.get(j) else { break };
        let cfg = c.config(i, m);
        let seeds = RunSeeds::derive(c.name, i);
        let r = runner.run(&cfg, opts.duration_s).map(|metrics| RunRow {
            condition: c.name.to_string(),
            method: m,
            seed_index: i,
            sensor_seed: seeds.sensors,
            turbulence_seed: seeds.turbulence,
            metrics,
        });
        let r = r.map_err(|e| format!("{} / {} / seed {i}: {e}", c.name, m.name()));
        let failed = r.is_err();
        results.lock().expect("results lock")[j] = Some(r);
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        if opts.progress {
            let el = started.elapsed().as_secs_f64();
            let eta = el / n as f64 * (total - n) as f64;
            eprintln!("study: {n}/{total} runs ({} / {} / seed {i}), {el:.0} s, ETA {eta:.0} s", c.name, m.name());
        }
        if failed {
            // Stop handing out work: a set-up error will not go away on the next run.
            next.store(total, Ordering::SeqCst);
        }
    };
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1) {
            s.spawn(worker);
        }
    });
    let results = results.into_inner().expect("results lock");
    let mut rows = Vec::with_capacity(total);
    for r in results.into_iter().flatten() {
        rows.push(r?);
    }
    if rows.len() != total {
        return Err(format!("only {} of {total} runs completed", rows.len()));
    }
    Ok(rows)
}

/// The file that marks a folder as a study's output, listing the files the study wrote there.
pub const MARKER: &str = ".quadrotor-fmu-study";

/// The files a study writes into its folder (besides [`MARKER`]).
pub const OUTPUTS: [&str; 6] = ["study.csv", "summary.csv", "summary.md", "rms_error.svg", "max_ez.svg", "hf_u1.svg"];

/// Check `out` before anything is run: a new folder, an empty one, or a previous study's
/// (with [`MARKER`]), whose files of the same names the study wrote itself. Anything else is
/// refused and left untouched.
pub fn check_out(out: &Path) -> Result<(), String> {
    if !out.exists() {
        return Ok(());
    }
    if !out.is_dir() {
        return Err(format!("--out {}: exists and is not a folder", out.display()));
    }
    let entries: Vec<String> = std::fs::read_dir(out)
        .map_err(|e| format!("--out {}: {e}", out.display()))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    let marker = out.join(MARKER);
    let Ok(listed) = std::fs::read_to_string(&marker) else {
        return Err(format!(
            "--out {}: the folder exists and is not a study's output (no {MARKER}); choose a new folder",
            out.display()
        ));
    };
    let listed: Vec<&str> = listed.lines().collect();
    for f in OUTPUTS {
        if out.join(f).exists() && !listed.contains(&f) {
            return Err(format!(
                "--out {}: {f} is there and was not written by a study; not replacing it",
                out.display()
            ));
        }
    }
    Ok(())
}

/// Write the study's files into `out` (after [`check_out`]): the marker first, then study.csv,
/// summary.csv, summary.md and the figures. Returns the summary rows.
pub fn write_outputs(
    out: &Path,
    opts: &StudyOptions,
    rows: &[RunRow],
    runner: &str,
) -> Result<Vec<SummaryRow>, String> {
    check_out(out)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, text: &str| -> Result<(), String> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    let mut listed = String::new();
    for f in OUTPUTS {
        listed.push_str(f);
        listed.push('\n');
    }
    write(MARKER, &listed)?;
    let conds: Vec<(&str, bool)> = opts.conditions.iter().map(|c| (c.name, c.model_error)).collect();
    let desc: Vec<(&str, &str)> = opts.conditions.iter().map(|c| (c.name, c.description)).collect();
    let summary = summarize(rows, &conds);
    write("study.csv", &summary::runs_csv(rows))?;
    write("summary.csv", &summary::summary_csv(&summary))?;
    let index: Vec<String> = conds.iter().enumerate().map(|(i, (n, _))| format!("{} {n}", i + 1)).collect();
    let md = format!(
        "# Study: the three methods in flight conditions\n\n`quadrotor-fmu study`: {} conditions × 3 methods × {} \
         seeds, {} s each, flown by the {runner}. Median [min – max] over seeds; definitions and verdict rules in \
         docs/metrics.md (\"Study\"); one row per run in study.csv.\n\n\
         In short (medians over seeds, 2-SMC / standard BP / improved BP; \"diverged\": the median run \
         diverged):\n\n{}\nPer method, with the range over seeds:\n\n{}\n\
         Figures (x axis: condition number, {}): rms_error.svg, max_ez.svg, hf_u1.svg.\n",
        conds.len(),
        opts.seeds,
        opts.duration_s,
        summary::compact_markdown(&summary),
        summary::summary_markdown(&summary, &desc),
        index.join(", ")
    );
    write("summary.md", &md)?;
    for (file, title, label, f) in [
        (
            "rms_error.svg",
            "RMS 3-D position error",
            "log10 RMS error [mm]",
            (|r: &SummaryRow| r.rms_e.0) as fn(&_) -> _,
        ),
        ("max_ez.svg", "max |e_z|", "log10 max |e_z| [mm]", |r: &SummaryRow| r.max_ez.0),
        ("hf_u1.svg", "HF RMS of U1 (> 5 Hz)", "log10 HF RMS U1 [mN]", |r: &SummaryRow| r.hf_u1.0),
    ] {
        let x: Vec<f64> = (1..=conds.len()).map(|i| i as f64).collect();
        let ys: Vec<Vec<f64>> = METHODS
            .iter()
            .map(|m| summary.iter().filter(|r| r.method == *m).map(|r| (f(r) * 1e3).log10()).collect::<Vec<f64>>())
            .collect();
        let series = METHODS
            .iter()
            .zip(&ys)
            .enumerate()
            .map(|(i, (m, y))| Series { label: m.name(), color: COLORS[i], x: &x, y, dashed: false })
            .collect();
        let panel = Panel {
            title: format!("{title}, median over seeds (gaps: diverged)"),
            x_label: "condition (numbered as in summary.md)",
            y_label: label.to_string(),
            series,
        };
        write(file, &render(&format!("Study: {title}"), &[panel], 1))?;
    }
    Ok(summary)
}

/// The default folder of `study`.
pub fn default_out() -> PathBuf {
    PathBuf::from("results/study")
}

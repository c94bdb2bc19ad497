#!/usr/bin/env bash
# Monte Carlo throughput against straight-line C, measured in one run (issue 14):
#
#     bash scripts/montecarlo-throughput.sh [RUNS_PER_METHOD (default 1000)] [WORKERS (default 2)]
#
# 1. times the straight-line C loop (benches/c_baseline, `qc_run` of the paper scenario: improved
#    BP, nominal plant, 60 s at 1 ms) on one thread, 20 runs: the median is the cost of one run;
#    and on WORKERS threads at once (what the machine gives WORKERS parallel loops right now);
# 2. runs the dask study of RUNS plants x 3 methods on an embedded LocalCluster of WORKERS worker
#    processes (python -m quadrotor_fmu.montecarlo, default communication step), timed from the
#    command's start to its end as well as the study's own figure (first task to last result);
# 3. times the C loop again (the machine is shared: its load can change during the study) and
#    serially in this process 30 runs of the study's own function (`simulate_run`), split into
#    the FMU's doSteps and the rest, to say where the time goes;
# then prints runs/s, the bound WORKERS cores / C cost (the median of both C timings), the ratio
# (target >= 0.6), the wall time (target < 40 s for 3000 runs), the ratio against the C loops
# run in parallel, and the split (the tasks' own wall and CPU time, from study.json; the serial
# runs' doStep time). Output kept in
# target/montecarlo-throughput/. A benchmark, not a test: the test suite never runs it.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
RUNS="${1:-1000}"
WORKERS="${2:-2}"
PY="${PYTHON:-$ROOT/.venv/bin/python}"
OUT="$ROOT/target/montecarlo-throughput"
mkdir -p "$OUT"

log() { printf 'montecarlo-throughput: %s\n' "$*" >&2; }

log "build: the FMUs (cargo build --release, package) and the C timing example"
cargo build --release -q >&2
cargo run --release -q -- package >&2
cargo build --release -q -p quadrotor-c-baseline --example time_runs >&2
C_TIMER="$ROOT/target/release/examples/time_runs"

log "straight-line C, before the study"
"$C_TIMER" 20 1 | tee "$OUT/c_before.txt" >&2
"$C_TIMER" 20 "$WORKERS" | tee "$OUT/c_par_before.txt" >&2

log "the study: $RUNS plants x 3 methods on $WORKERS workers"
# The command's wall time and the CPU time of all its processes (scheduler, nannies, workers:
# RUSAGE_CHILDREN once it has exited and waited for them).
"$PY" - "$OUT/command.json" env PYTHONPATH="$ROOT/python" "$PY" -m quadrotor_fmu.montecarlo --runs "$RUNS" \
    --methods all --seed 1 --workers "$WORKERS" --no-plots --quiet --out "$OUT/study" <<'RUSAGE' | tee "$OUT/study.txt" >&2
import json, resource, subprocess, sys, time
t0 = time.perf_counter()
rc = subprocess.call(sys.argv[2:])
wall = time.perf_counter() - t0
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
json.dump({"rc": rc, "wall_s": wall, "cpu_s": ru.ru_utime + ru.ru_stime}, open(sys.argv[1], "w"))
sys.exit(rc)
RUSAGE

log "straight-line C, after the study"
"$C_TIMER" 20 1 | tee "$OUT/c_after.txt" >&2
"$C_TIMER" 20 "$WORKERS" | tee "$OUT/c_par_after.txt" >&2

log "where the time goes: 30 runs serially in this process"
PYTHONPATH="$ROOT/python" "$PY" - "$OUT" "$RUNS" "$WORKERS" <<'EOF' | tee "$OUT/report.md"
import json, statistics, sys, time
from pathlib import Path

from quadrotor_fmu import montecarlo as mc

out, runs, workers = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
command = json.loads((out / "command.json").read_text())

def c_figure(name, key):
    for line in open(out / name):
        p = line.split()
        if len(p) == 3 and p[0] == "figure" and p[1] == key:
            return float(p[2])
    raise SystemExit(f"no C figure {key} in {name}")

c_before, c_after = c_figure("c_before.txt", "c_run_ms_median"), c_figure("c_after.txt", "c_run_ms_median")
c_cpu = statistics.median([c_figure("c_before.txt", "c_run_cpu_ms_median"), c_figure("c_after.txt", "c_run_cpu_ms_median")])
par_key = f"c_runs_per_s_{workers}_threads"
par = statistics.median([c_figure("c_par_before.txt", par_key), c_figure("c_par_after.txt", par_key)])
c_run = statistics.median([c_before, c_after])
study = json.loads((out / "study" / "study.json").read_text())
tasks, wall, start = study["tasks"], study["wall_s"], study["startup_s"]
task_wall, task_cpu = study["task_wall_s"], study["task_cpu_s"]
rate = tasks / wall
whole, study_cpu = command["wall_s"], command["cpu_s"]
bound = workers / (c_run / 1e3)

# Serial split: the same function the workers run, with the FMU's fmi2DoStep calls timed apart.
cfg = mc.StudyConfig(fmu=study["config"]["fmu"])
blob = mc.FmuBlob.from_path(cfg.fmu)
fmu = mc.load_fmu(blob)
inner = fmu.do_step
spent = [0.0]

def timed(*a):
    s = time.perf_counter()
    try:
        return inner(*a)
    finally:
        spent[0] += time.perf_counter() - s

fmu.do_step = timed
samples = mc.sample_runs(10, cfg.mass_spread, cfg.inertia_spread, cfg.seed)
s0 = time.perf_counter()
for s in samples:
    for m in (1, 2, 3):
        mc.simulate_run(blob, s, m, cfg.duration, cfg.output_interval)
serial = time.perf_counter() - s0
fmu.do_step = inner
n = 3 * len(samples)
per_run, step_ms = serial / n * 1e3, spent[0] / n * 1e3

print(f"# Monte Carlo throughput, {time.strftime('%Y-%m-%d %H:%M')}")
print()
print(f"| figure | value |")
print(f"|---|---|")
print(f"| straight-line C, one paper run (median of 20, before / after the study) | {c_before:.1f} / {c_after:.1f} ms |")
print(f"| bound: {workers} cores / C cost | {bound:.1f} runs/s |")
print(f"| study: {runs} plants x 3 methods = {tasks} runs on {workers} workers | {rate:.1f} runs/s ({wall:.1f} s, first task to last result) |")
print(f"| ratio runs/s / bound (target >= 0.6) | {rate / bound:.2f} ({'met' if rate / bound >= 0.6 else 'missed'}) |")
print(f"| whole command wall time, cluster start and outputs included (target < 40 s) | {whole:.1f} s ({'met' if whole < 40 else 'missed'}); cluster start {start:.1f} s |")
print(f"| CPU time: the C loop's, one run (median) / the whole study's, all its processes, per run | {c_cpu:.1f} / {study_cpu / tasks * 1e3:.1f} ms: the study reaches {c_cpu / (study_cpu / tasks * 1e3):.2f} of the bound in CPU terms |")
print(f"| if the {workers} cores were the study's alone: its CPU time / {workers} | {study_cpu / workers:.1f} s for {tasks} runs, {tasks * workers / study_cpu:.1f} runs/s |")
print(f"| the same against {workers} C loops run at once, {par:.1f} runs/s together (before / after, median) | {rate / par:.2f} |")
print(f"| in the workers, per run: task wall / CPU time (mean of {tasks}) | {task_wall / tasks * 1e3:.1f} / {task_cpu / tasks * 1e3:.1f} ms (CPU = {task_cpu / tasks * 1e3 / c_cpu:.2f} x the C loop's CPU time) |")
print(f"| workers busy: summed task wall / ({workers} x study wall) | {task_wall / (workers * wall):.2f} (the rest: dask, idle, result handling) |")
print(f"| serially in-process, one run (mean of {n}, 3 methods) | {per_run:.1f} ms: fmi2DoStep {step_ms:.1f} ms (= {step_ms / c_run:.2f} x C), the rest {per_run - step_ms:.1f} ms |")
print(f"| ideal {workers}-worker rate from that (no dask overhead) | {workers * 1e3 / per_run:.1f} runs/s; the study reached {rate / (workers * 1e3 / per_run):.2f} of it |")
EOF

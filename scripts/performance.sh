#!/usr/bin/env bash
# The current whole-loop figures of docs/performance.md (issue 11's two targets), as a Markdown
# table on standard output:
#
#     bash scripts/performance.sh [criterion options, e.g. --measurement-time 3]
#
# Runs the two whole-loop benchmarks, each measuring its routines side by side in one run
# (interleaved rounds, median ratio):
#   - cargo bench --bench whole_loop: straight-line C (benches/c_baseline), the plain Rust loop
#     (sim::run) and the QuadrotorClosedLoop FMU through its C ABI in-process;
#   - cargo bench -p quadrotor-fmu-cli --bench cosim: the three packaged FMUs through the Rust
#     master against the plain Rust loop (and the closed-loop .fmu through the importer).
# Their whole output is kept in target/performance/. About 1-2 minutes once built (the first
# build of the benches takes a few more). A benchmark, not a test: the test suite never runs it.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

log() { printf 'performance: %s\n' "$*" >&2; }

bash scripts/setup.sh --rust-only >&2
# The FMUs measured are the shipped ones: the dist binaries (fat LTO, one codegen unit; the
# benches are built the same way, profile.bench).
log "build the shipped binaries, package the FMUs with them (cosim loads target/fmu/*.fmu)"
bash scripts/build-binaries.sh >&2
TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
DIST_DLL="$TARGET_DIR/x86_64-pc-windows-gnu/dist/quadrotor_fmu.dll"
[ -f "$DIST_DLL" ] || DIST_DLL=none
cargo run --release -q -- package --linux64 "$TARGET_DIR/x86_64-unknown-linux-gnu/dist/libquadrotor_fmu.so" --win64 "$DIST_DLL" >&2

OUT="$ROOT/target/performance"
mkdir -p "$OUT"
START=$SECONDS
log "cargo bench --bench whole_loop (output: $OUT/whole_loop.txt)"
cargo bench -q --bench whole_loop -- "$@" >"$OUT/whole_loop.txt"
log "cargo bench -p quadrotor-fmu-cli --bench cosim (output: $OUT/cosim.txt)"
cargo bench -q -p quadrotor-fmu-cli --bench cosim -- "$@" >"$OUT/cosim.txt"
log "benchmarks done in $((SECONDS - START)) s"

python3 - "$OUT/whole_loop.txt" "$OUT/cosim.txt" "$(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo '+changes')" <<'EOF'
import datetime, os, statistics, sys

def figures(path):
    f = {}
    for line in open(path):
        p = line.split()
        if len(p) == 3 and p[0] == "figure":
            f.setdefault(p[1], []).append(float(p[2]))
    return {k: statistics.median(v) for k, v in f.items()}

wl, co, rev = figures(sys.argv[1]), figures(sys.argv[2]), sys.argv[3]
STEPS = 60_000

def ns(f, routine):
    v = f.get(routine + ".ns_per_step")
    return "(not run)" if v is None else f"{v:.0f} ns"

def ms(f, routine):
    v = f.get(routine + ".ns_per_step")
    return "" if v is None else f"{v * STEPS / 1e6:.1f} ms"

def ratio(f, key, target=None):
    v = f.get(key + ".ratio")
    if v is None:
        return ""
    s = f"{v:.2f}"
    if target is not None:
        s += " (meets <= %.2f)" % target if v <= target else " (**misses** <= %.2f)" % target
    return s

cpu = ""
try:
    cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
except (OSError, StopIteration):
    pass
print(f"## Current figures ({datetime.date.today()}, {rev}; {os.cpu_count()} cores{', ' + cpu if cpu else ''})")
print()
print("The 60 s paper scenario (improved BP, nominal plant, 60 001 samples of 1 ms); per step = per")
print("scenario / 60 000. `whole_loop` (`cargo bench --bench whole_loop`): 41 rounds, each running its")
print("four routines back to back in a rotating order; times are the medians of the rounds, ratios the")
print("medians of the per-round ratios. `cosim` (`cargo bench -p quadrotor-fmu-cli --bench cosim`):")
print("41 rounds per pair, baseline and measured back to back (its plain loop is in two pairs: the")
print("time shown is the median of the two). Ratios compare routines of the same bench only.")
print()
print("| loop | bench | per step | per scenario | / straight-line C | / plain Rust loop |")
print("|---|---|---|---|---|---|")
rows = [
    ("straight-line C (benches/c_baseline, `cc -O2`)", "whole_loop", wl, "c_loop", "1", ""),
    ("plain Rust loop (`sim::run`)", "whole_loop", wl, "sim_run", ratio(wl, "sim_run/c_loop"), "1"),
    ("QuadrotorClosedLoop, one 60 s doStep (C ABI, in-process)", "whole_loop", wl, "closed_loop_fmu_one_step",
     ratio(wl, "closed_loop_fmu_one_step/c_loop", 1.3), ratio(wl, "closed_loop_fmu_one_step/sim_run")),
    ("QuadrotorClosedLoop, 60 000 doSteps of 1 ms + get all outputs", "whole_loop", wl, "closed_loop_fmu_1ms_steps",
     ratio(wl, "closed_loop_fmu_1ms_steps/c_loop"), ""),
    ("plain Rust loop (`sim::run`)", "cosim", co, "sim_run", "", "1"),
    ("QuadrotorClosedLoop.fmu through the importer, one 60 s doStep", "cosim", co, "closed_loop_fmu_one_step", "",
     ratio(co, "closed_loop_fmu_one_step/sim_run")),
    ("three FMUs through the Rust master", "cosim", co, "master_three_fmus", "",
     ratio(co, "master_three_fmus/sim_run", 1.25)),
    ("plain Rust loop recording 32 channels (`sim::run_recorded`)", "cosim", co, "sim_run_recorded", "", ""),
    ("three FMUs through the master, 32 channels recorded", "cosim", co, "master_three_fmus_recorded", "",
     ratio(co, "master_three_fmus_recorded/sim_run_recorded") + " (vs the recording loop)"),
]
for label, bench, f, routine, vs_c, vs_rust in rows:
    print(f"| {label} | {bench} | {ns(f, routine)} | {ms(f, routine)} | {vs_c} | {vs_rust} |")
print()
print("Targets (issue 11): the three-FMU master at most 1.25x the plain Rust loop; the")
print("QuadrotorClosedLoop FMU at most 1.3x straight-line C of the same loop.")
EOF

#!/usr/bin/env bash
# Memory check of the FMU library under valgrind memcheck.
#
#   scripts/valgrind.sh [N]      N cycles of the workload (default 200: the full check)
#
# The workload is the test binary of tests/robust_memcheck.rs (in-process, through the exported
# fmi2* C functions): per cycle every model is instantiated (one with debug logging on), the
# three-FMU closed loop runs 100 steps, FMU states are got/reused/serialized/deserialized/set/
# freed (one after its instance was freed), refused calls log, and everything is terminated,
# reset, re-initialized and freed. scripts/test.sh runs a smoke version (N=5) when valgrind is
# installed.
#
# Second workload: tests/robust_panic.rs built with the feature test-models (in target/test-models,
# as scripts/test.sh does): every panic of the test-only model unwinds to fmi2Fatal.
#
# Fails (exit 1) on any memcheck error (invalid read/write, uninitialized value, invalid free)
# and on any definitely or indirectly lost block; prints the error count and the lost bytes.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
N="${1:-200}"

if ! command -v valgrind >/dev/null 2>&1; then
    echo "valgrind is not installed (apt-get install valgrind)" >&2
    exit 2
fi

# The executable of the test target built by `cargo test --release ARGS... --no-run`.
executable() {
    cargo test --release "$@" --no-run --message-format=json 2>/dev/null \
        | grep -o '"executable":"[^"]*"' | tail -n 1 | cut -d'"' -f4
}

LOG="$(mktemp "${TMPDIR:-/tmp}/valgrind-quadrotor-fmu.XXXXXX")"
trap 'rm -f "$LOG"' EXIT
FAILED=0

# memcheck WHAT BIN ARGS...: run one workload, print its numbers, remember a failure.
memcheck() {
    local what="$1" bin="$2"
    shift 2
    if [ -z "$bin" ] || [ ! -x "$bin" ]; then
        echo "$what: could not build the workload" >&2
        FAILED=1
        return
    fi
    echo "valgrind memcheck: $what ($(basename "$bin")) ..."
    local rc
    set +e
    valgrind \
        --error-exitcode=1 \
        --leak-check=full \
        --errors-for-leak-kinds=definite,indirect \
        --show-leak-kinds=definite,indirect \
        --log-file="$LOG" \
        "$bin" "$@" --test-threads=1 >/dev/null 2>&1
    rc=$?
    set -e
    local errors definite indirect
    errors="$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$LOG" | tail -n 1)"
    definite="$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$LOG" | tail -n 1)"
    indirect="$(sed -n 's/.*indirectly lost: \([0-9,]*\) bytes.*/\1/p' "$LOG" | tail -n 1)"
    if grep -q "All heap blocks were freed" "$LOG"; then
        definite=0
        indirect=0
    fi
    echo "valgrind memcheck, $what: ${errors:-?} errors, definitely lost ${definite:-?} bytes, indirectly lost ${indirect:-?} bytes (exit $rc)"
    if [ "$rc" -ne 0 ]; then
        cat "$LOG" >&2
        FAILED=1
    fi
}

# 1. The instantiate/simulate/save/restore/free workload, N cycles.
export ROBUST_MEMCHECK_N="$N"
# (Built exactly as `cargo test --release` builds it, so the library is not rebuilt.)
memcheck "$N cycles" "$(executable --test robust_memcheck)" --exact memcheck_cycles

# 2. The panic boundary: every panic of the test-only model PanicProbe unwinds to fmi2Fatal
#    without leaking (feature test-models, in its own target directory as in scripts/test.sh).
memcheck "panic boundary (robust_panic, feature test-models)" \
    "$(CARGO_TARGET_DIR="$ROOT/target/test-models" executable -p quadrotor-fmu --features test-models --test robust_panic)"

exit "$FAILED"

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

# Build the workload and find its executable.
BIN="$(cargo test --release --test robust_memcheck --no-run --message-format=json 2>/dev/null \
    | grep -o '"executable":"[^"]*"' | tail -n 1 | cut -d'"' -f4)"
if [ -z "$BIN" ] || [ ! -x "$BIN" ]; then
    echo "could not build tests/robust_memcheck.rs" >&2
    exit 1
fi

LOG="$(mktemp "${TMPDIR:-/tmp}/valgrind-quadrotor-fmu.XXXXXX")"
trap 'rm -f "$LOG"' EXIT
echo "valgrind memcheck: $N cycles of $(basename "$BIN") ..."
set +e
ROBUST_MEMCHECK_N="$N" valgrind \
    --error-exitcode=1 \
    --leak-check=full \
    --errors-for-leak-kinds=definite,indirect \
    --show-leak-kinds=definite,indirect \
    --log-file="$LOG" \
    "$BIN" --exact memcheck_cycles --test-threads=1 >/dev/null
rc=$?
set -e

errors="$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$LOG" | tail -n 1)"
definite="$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$LOG" | tail -n 1)"
indirect="$(sed -n 's/.*indirectly lost: \([0-9,]*\) bytes.*/\1/p' "$LOG" | tail -n 1)"
if grep -q "All heap blocks were freed" "$LOG"; then
    definite=0
    indirect=0
fi
echo "valgrind memcheck, $N cycles: ${errors:-?} errors, definitely lost ${definite:-?} bytes, indirectly lost ${indirect:-?} bytes (exit $rc)"
if [ "$rc" -ne 0 ]; then
    cat "$LOG" >&2
    exit 1
fi

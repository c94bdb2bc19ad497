#!/usr/bin/env bash
# The main job, from a fresh clone: install what the build needs (libclang for the `fmi`
# importer), build and package the FMUs, and run the paper scenario through them:
#   bash scripts/paper.sh [paper options]      (options: cargo run --release -- paper --help)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh --rust-only
exec cargo run --release -- paper "$@"

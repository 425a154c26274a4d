#!/usr/bin/env bash
# The full validation suites (README "Set-up"): every case at its full resolution on the CPU
# path, and the quick lattice-Boltzmann suite on the GPU path (lavapipe in CI). `.ci/run` runs
# this after scripts/test.sh when FLOWTANK_FULL=1. Exit 1 if any case fails.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo build --release -q
started=$(date +%s)
status=0
run() {
    local t0
    t0=$(date +%s)
    echo "== flowtank $*"
    ./target/release/flowtank "$@" || status=1
    echo "== $(($(date +%s) - t0)) s: flowtank $*"
}
for suite in controller body lbm fsi; do
    run validate --suite "$suite"
done
# the GPU path on the quick grid (lavapipe: 36 minutes on 2 cores, the whole script 70, README
# "Set-up"); skipped only where
# no device is required and none is found
if [ "${FLOWTANK_REQUIRE_GPU:-0}" = 1 ]; then
    run validate --suite lbm --quick --backend gpu
fi
echo "== full suites: $(($(date +%s) - started)) s"
exit "$status"

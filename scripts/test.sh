#!/usr/bin/env bash
# The test command of flowtank (README "Set-up"). CI runs exactly this, through .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all --check
cargo clippy --workspace --all-targets --release -- -D warnings
# The controller crate must stay no_std (+ alloc) for the real-time target.
cargo build --release -p flowtank-controller --no-default-features
cargo test --workspace --release
# The quick validation suites, through the CLI users run.
cargo run --release -q -- validate --quick
# The quick lattice-Boltzmann suite on the GPU path where a device is required (CI: lavapipe,
# about 10 minutes there); on a machine without a driver the GPU tests above skipped.
if [ "${FLOWTANK_REQUIRE_GPU:-0}" = 1 ]; then
    cargo run --release -q -- validate --suite lbm --quick --backend gpu
fi

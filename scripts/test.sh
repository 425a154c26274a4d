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
# The paper's campaign with the fish in the lattice-Boltzmann tank, quick variant, on the CPU
# path (10 trials, about 3-5 minutes on 2 cores); exit 1 if any trial fails.
lbm_out="$(mktemp -d)"
cargo run --release -q -- run scenarios/paper-flow-sweep-lbm-quick.toml --backend cpu \
    --out "$lbm_out" --json > "$lbm_out/stdout.json"
rm -rf "$lbm_out"
# The GPU path is tested here by the GPU tests above (every kernel against the CPU oracle, on
# lavapipe in CI); its validation suite is part of scripts/test-full.sh (FLOWTANK_FULL=1).

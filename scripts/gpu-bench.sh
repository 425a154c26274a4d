#!/usr/bin/env bash
# The GPU benchmarks (2D and 3D lattices; the 3D CPU kernel beside them) and the GPU validation
# suite on a lent device machine (run there from the
# repository root with the release binary carried over: `target/release/flowtank`). Writes its
# JSON to $OUT (the device tool's output folder) or ./gpu-bench-out.
set -euo pipefail
out="${OUT:-gpu-bench-out}"
mkdir -p "$out"
bin=./target/release/flowtank
nvidia-smi --query-gpu=name,memory.total,clocks.max.memory --format=csv > "$out/gpu.csv" 2>&1 || true
"$bin" bench lbm --backend gpu --json > "$out/bench-lbm-gpu.json"
"$bin" validate --suite lbm --quick --backend gpu --json > "$out/validate-lbm-gpu.json" || true
"$bin" bench lbm3d --backend gpu --json > "$out/bench-lbm3d-gpu.json"
"$bin" bench lbm3d --json > "$out/bench-lbm3d-cpu.json"

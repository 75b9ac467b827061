#!/usr/bin/env bash
# The main job on its built-in default: sets up, builds (release preset) and runs the MLP-RAEKF
# (the paper's technique II) on the committed example log, a 10 s sinusoidal steer simulated
# with the Magic Formula truth model at mu 0.8. No hardware, root or CAN needed (root or sudo
# only to install missing packages).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target vse-estimate
mkdir -p build/demo
build/release/tools/vse-estimate --filter ekf --adapt mlp \
  --input tests/data/example_sine.csv --output build/demo/estimates.csv
echo "estimates written to build/demo/estimates.csv"

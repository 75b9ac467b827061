#!/usr/bin/env bash
# The main job on its built-in default, software in the loop: sets up, builds (release preset),
# simulates an ISO 3888-1 double lane change at 30 m/s on a wet road (mu 0.4, Magic Formula
# tires, ESC-class sensor noise), runs the MLP-RAEKF (the paper's technique II) on the simulated
# sensors, prints the summary with beta and r RMSE against the simulation's truth, and writes the
# plot. No hardware, root or CAN needed (root or sudo only to install missing packages).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target vse-sim vse-estimate
out=build/demo
mkdir -p "$out"
build/release/tools/vse-sim --maneuver dlc --mu 0.4 --truth magic-formula --seed 1 \
  --output "$out/dlc_wet_sensors.csv"
build/release/tools/vse-estimate --filter ekf --adapt mlp \
  --input "$out/dlc_wet_sensors.csv" --output "$out/dlc_wet_estimates.csv"
/usr/bin/python3 tools/plot_estimate.py "$out/dlc_wet_sensors.csv" "$out/dlc_wet_estimates.csv" \
  "$out/dlc_wet.png" "MLP-RAEKF, double lane change, mu 0.4, 30 m/s"
echo "sensors, estimates and plot in $out/ (dlc_wet.png)"

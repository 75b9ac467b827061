#!/usr/bin/env bash
# Regenerates docs/results.md and its plots: builds vse-eval (release preset), runs the study
# (3 seeds, both truth modes) and draws the figures with Debian's matplotlib.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target vse-eval
build/release/tools/vse-eval --seeds "${SEEDS:-3}" --output docs/results.md --data docs/results
/usr/bin/python3 tools/plot_results.py docs/results
rm -f docs/results/series_*.csv  # the plots are kept; the series are regenerated with them

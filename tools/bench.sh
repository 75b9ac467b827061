#!/usr/bin/env bash
# Builds vse-bench (preset bench: -O2 -march=x86-64-v2, or the preset given) and prints the
# table: the median of 5 repetitions of each benchmark, ns per iteration.
#   bash tools/bench.sh [bench|bench-native] [Google Benchmark options, e.g. --benchmark_filter=step]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-bench}
shift || true
bash tools/setup.sh >/dev/null
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" >/dev/null
"build/$preset/tools/vse-bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_display_aggregates_only=true "$@" 2>&1 | grep -E -v '_(mean|stddev|cv)\b'

#!/usr/bin/env bash
# Instructions per iteration of every vse-bench benchmark (or those matching a regex), counted
# by callgrind: each benchmark runs twice, for N1 and N2 iterations, and the difference of the
# two totals divided by N2 - N1 is the cost of one iteration (start-up, the simulation of the
# input data and the runner's set-up cancel). Repeatable to the instruction on any machine load.
#
#   tools/callgrind.sh [BUILD_DIR] [REGEX]      (default build/bench, all benchmarks)
# Writes "name,instructions" lines to standard output.
set -euo pipefail
build=${1:-build/bench}
regex=${2:-.}
bench="$build/tools/vse-bench"
n1=${VSE_CALLGRIND_N1:-2000}
n2=${VSE_CALLGRIND_N2:-12000}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
total() {  # total instructions of one run
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$bench" --count "$1" "$2" \
    > /dev/null 2> "$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  sed -n 's/^summary: //p' "$tmp/out"
}
echo "benchmark,instructions_per_iteration"
"$bench" --list | grep -E -- "$regex" | while read -r name; do
  a=$(total "$name" "$n1")
  b=$(total "$name" "$n2")
  echo "$name,$(( (b - a + (n2 - n1) / 2) / (n2 - n1) ))"
done

#!/usr/bin/env bash
# Times formation_sim batch on the Scenario 1 Monte Carlo campaign
# (config/batch/scenario1_monte_carlo.yaml: rbf_bsmc and bsmc, 3 UAVs, 20 s, summaries only)
# at several run counts, and prints the wall time and the rate of each: the time should grow
# linearly with the runs.
#
#   scripts/time_batch.sh [--bin PATH] [--jobs N] [RUNS ...]      (default RUNS: 250 500 1000)
#
#   --bin PATH   default: build/apps/formation_sim under the repository root
#   --jobs N     default: formation_sim's (every CPU this process may use)
# The batches run in a temporary folder that is removed afterwards. Not a ctest test: the
# figures depend on the machine and on what else runs on it.
set -euo pipefail

prog=time_batch.sh
script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$script_dir/.." && pwd)"
bin="$root/build/apps/formation_sim"
jobs=()
runs=()
die() { local status="$1"; shift; echo "$prog: error: $*" >&2; exit "$status"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --bin) [ $# -ge 2 ] || die 2 "--bin needs a path"; bin="$2"; shift 2 ;;
    --jobs) [ $# -ge 2 ] || die 2 "--jobs needs a number"; jobs=(--jobs "$2"); shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) [[ "$1" =~ ^[1-9][0-9]*$ ]] || die 2 "expected a number of runs, got '$1'"; runs+=("$1"); shift ;;
  esac
done
[ ${#runs[@]} -gt 0 ] || runs=(250 500 1000)
[ -x "$bin" ] || die 2 "no program at $bin (build first, or give --bin)"
template="$root/config/batch/scenario1_monte_carlo.yaml"
[ -f "$template" ] || die 2 "no $template"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cpus=$(nproc 2> /dev/null || echo "?")
echo "formation_sim batch, Scenario 1 Monte Carlo (rbf_bsmc, bsmc; 3 UAVs; 20 s at dt 0.01), $cpus CPU(s) ${jobs[*]:-}"
printf "%8s %10s %10s %14s\n" runs "wall[s]" "runs/s" "ms/run/thread"
for r in "${runs[@]}"; do
  # The campaign with `runs: R` and the base scenario by absolute path.
  sed -e "s|^  runs: .*|  runs: $r|" -e "s|^scenario: .*|scenario: $root/config/scenario1.yaml|" \
    "$template" > "$tmp/batch_$r.yaml"
  start=$(date +%s.%N)
  "$bin" batch "$tmp/batch_$r.yaml" --out "$tmp/out_$r" --quiet "${jobs[@]}" 2> "$tmp/err_$r.txt" ||
    { cat "$tmp/err_$r.txt" >&2; die 1 "the batch of $r runs failed"; }
  end=$(date +%s.%N)
  lines=$(($(wc -l < "$tmp/out_$r/runs.csv") - 1))
  [ "$lines" -eq $((r * 6)) ] || die 1 "runs.csv of $r runs has $lines rows, expected $((r * 6))"
  threads="${jobs[1]:-$cpus}"
  awk -v r="$r" -v s="$start" -v e="$end" -v t="$threads" \
    'BEGIN { w = e - s; printf "%8d %10.2f %10.1f %14.2f\n", r, w, r / w, 1000 * w * t / r }'
done

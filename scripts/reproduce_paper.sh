#!/usr/bin/env bash
# Runs formation_sim on every scenario of the paper and makes the figures and the metrics table.
#
#   scripts/reproduce_paper.sh [--out DIR] [--bin PATH] [--no-plots]
#
# Scenarios: config/*.yaml, config/as_printed/*.yaml and config/physical/*.yaml (not config/batch/).
# Each runs into DIR/<prefix><name>: config/scenario1.yaml -> DIR/scenario1,
# config/as_printed/scenario1.yaml -> DIR/as_printed_scenario1, config/physical/x.yaml -> DIR/physical_x.
# Then plot_results.py draws DIR/<run>/figures/*.png and metrics_table.py writes DIR/metrics.md.
#   --out DIR    default: results/paper under the repository root
#   --bin PATH   default: build/apps/formation_sim under the repository root
#   --no-plots   skip the figures (no matplotlib needed)
# A run that diverges (formation_sim exit status 3) is a finding, not a failure: it is recorded,
# its traces up to the divergence are plotted, and the script goes on. Any other failure stops it.
# Exit status: 0 done (diverged runs included); 2 usage or missing pieces; 1 a run or a script failed.
set -euo pipefail

prog=reproduce_paper.sh
script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$script_dir/.." && pwd)"
out="$root/results/paper"
bin="$root/build/apps/formation_sim"
plots=1

die() { local status="$1"; shift; echo "$prog: error: $*" >&2; exit "$status"; }
usage() { echo "usage: $prog [--out DIR] [--bin PATH] [--no-plots]"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] && [ -n "$2" ] || die 2 "--out needs a folder ($(usage))"; out="$2"; shift 2 ;;
    --out=*) out="${1#--out=}"; [ -n "$out" ] || die 2 "--out needs a folder"; shift ;;
    --bin) [ $# -ge 2 ] && [ -n "$2" ] || die 2 "--bin needs a path ($(usage))"; bin="$2"; shift 2 ;;
    --bin=*) bin="${1#--bin=}"; [ -n "$bin" ] || die 2 "--bin needs a path"; shift ;;
    --no-plots) plots=0; shift ;;
    -h|--help) usage; sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die 2 "unknown argument '$1' ($(usage))" ;;
  esac
done

[ -f "$bin" ] && [ -x "$bin" ] || \
  die 2 "formation_sim not found at $bin; build it first (cmake -S . -B build && cmake --build build) or pass --bin PATH"

# A python3 for the scripts: the one on PATH (plot_results.py re-runs itself under
# /usr/bin/python3 when that one lacks matplotlib), else Debian's.
if command -v python3 >/dev/null 2>&1; then py=python3
elif [ -x /usr/bin/python3 ]; then py=/usr/bin/python3
else die 2 "python3 not found (needed for the figures and the metrics table)"
fi

# Figures need matplotlib somewhere; say so now rather than after the simulations.
if [ "$plots" = 1 ] && ! { "$py" -c 'import matplotlib' 2>/dev/null || \
                            { [ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; }; }; then
  die 2 "matplotlib is not available; install it with: sudo bash scripts/install_deps.sh --plots (or pass --no-plots)"
fi

shopt -s nullglob
scenarios=("$root"/config/*.yaml "$root"/config/as_printed/*.yaml "$root"/config/physical/*.yaml)
shopt -u nullglob
[ ${#scenarios[@]} -gt 0 ] || die 2 "no scenario files in $root/config (*.yaml, as_printed/*.yaml, physical/*.yaml)"

mkdir -p "$out" || die 1 "cannot create $out"
out="$(cd "$out" && pwd)"

echo "$prog: ${#scenarios[@]} scenario(s) -> $out (formation_sim: $bin)"
runs=()
diverged=()
for f in "${scenarios[@]}"; do
  name="$(basename "$f" .yaml)"
  sub="$(basename "$(dirname "$f")")"
  if [ "$(dirname "$f")" = "$root/config" ]; then run="$name"; else run="${sub}_${name}"; fi
  dir="$out/$run"
  rel="${f#"$root"/}"
  echo "$prog: running $rel -> $dir"
  status=0
  "$bin" "$f" --out "$dir" --quiet || status=$?
  case "$status" in
    0) ;;
    3) echo "$prog: note: $rel diverged (exit status 3); see $dir/summary.csv"
       diverged+=("$run") ;;
    *) die 1 "formation_sim failed on $rel with exit status $status (see the message above)" ;;
  esac
  [ -f "$dir/summary.csv" ] || die 1 "formation_sim wrote no $dir/summary.csv for $rel"
  runs+=("$dir")
done

if [ "$plots" = 1 ]; then
  for dir in "${runs[@]}"; do
    "$py" "$script_dir/plot_results.py" "$dir" >/dev/null || \
      die 1 "plot_results.py failed on $dir (see the message above)"
    echo "$prog: figures -> $dir/figures/"
  done
fi

"$py" "$script_dir/metrics_table.py" "${runs[@]}" --out "$out/metrics.md" >/dev/null || \
  die 1 "metrics_table.py failed (see the message above)"

echo
echo "$prog: done: ${#runs[@]} run(s) in $out/"
for dir in "${runs[@]}"; do
  if [ "$plots" = 1 ]; then echo "  $dir/  (figures: $dir/figures/*.png)"; else echo "  $dir/"; fi
done
echo "  metrics table: $out/metrics.md"
if [ ${#diverged[@]} -gt 0 ]; then
  echo "  diverged (a finding, not a failure): ${diverged[*]}"
  grep -h '^Diverged:' "$out/metrics.md" | sed 's/^/    /' || true
fi

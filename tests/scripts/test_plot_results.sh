#!/usr/bin/env bash
# ctest driver for scripts/plot_results.py.
#
#   tests/scripts/test_plot_results.sh RESULTS_DIR SCRATCH_DIR
#
# RESULTS_DIR: a formation_sim output folder; SCRATCH_DIR: a folder the test may fill.
# Checks that plot_results.py writes every figure, each a real PNG of non-trivial size (and the
# mission figures only when EXTRA_FIGURE names them), and
# that bad input (a missing folder, a missing file, a wrong header) gives exit status 2 with
# one line on stderr. Exits 77 (ctest's SKIP, set SKIP_RETURN_CODE 77) when neither
# /usr/bin/python3 nor python3 can import matplotlib.
set -euo pipefail

prog=test_plot_results.sh
if [ $# -lt 2 ]; then
  echo "usage: $prog RESULTS_DIR SCRATCH_DIR [EXTRA_FIGURE...]" >&2
  exit 2
fi
results="$1"
scratch="$2"
shift 2
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script="$here/../../scripts/plot_results.py"
figures=(trajectories_3d.png errors.png disturbance.png wind.png errors_norm.png "$@")
min_bytes=10000     # an empty 100-dpi matplotlib figure is a few kB
soft_max=200000     # the figures are meant to stay below this: a warning, not a failure

failures=0
fail() { echo "$prog: FAIL: $*" >&2; failures=$((failures + 1)); }

[ -f "$script" ] || { echo "$prog: FAIL: $script not found" >&2; exit 1; }
[ -d "$results" ] || { echo "$prog: FAIL: results folder $results not found (did the run that makes it fail?)" >&2; exit 1; }

have_mpl=0
for py in /usr/bin/python3 python3; do
  if command -v "$py" >/dev/null 2>&1 && "$py" -c 'import matplotlib' >/dev/null 2>&1; then have_mpl=1; break; fi
done
if [ "$have_mpl" = 0 ]; then
  echo "$prog: SKIP: matplotlib is not importable by /usr/bin/python3 nor python3" \
       "(install it with: sudo bash scripts/install_deps.sh --plots)"
  exit 77
fi

# The way a user runs it: by its shebang when executable (python3 on PATH may lack
# matplotlib: the script then re-runs itself under /usr/bin/python3), else with python3.
if [ -x "$script" ]; then run=("$script"); else run=(python3 "$script"); fi

mkdir -p "$scratch"
scratch="$(cd "$scratch" && pwd)"
out="$scratch/figures"
rm -rf "$out"

# ---- 1. the figures ------------------------------------------------------------------------
status=0
"${run[@]}" "$results" --out "$out" >"$scratch/plot.stdout" 2>"$scratch/plot.stderr" || status=$?
if [ "$status" -ne 0 ]; then
  fail "plot_results.py $results exited with $status:"
  sed 's/^/    /' "$scratch/plot.stderr" >&2
else
  for f in "${figures[@]}"; do
    p="$out/$f"
    if [ ! -f "$p" ]; then fail "$f was not written"; continue; fi
    magic="$(head -c 8 "$p" | od -An -tx1 | tr -d ' \n')"
    [ "$magic" = "89504e470d0a1a0a" ] || fail "$f is not a PNG (first bytes $magic)"
    size=$(wc -c <"$p" | tr -d ' ')
    if [ "$size" -lt "$min_bytes" ]; then fail "$f is only $size bytes"; fi
    if [ "$size" -gt "$soft_max" ]; then echo "$prog: warning: $f is $size bytes (> $soft_max)"; fi
    echo "$prog: ok: $f ($size bytes)"
  done
  # the mission figures only for a mission (a take-off, a formation change or a scene)
  for f in mission_3d.png phases_errors.png; do
    if [[ " ${figures[*]} " != *" $f "* ]] && [ -e "$out/$f" ]; then fail "$f drawn for a scenario that is not a mission"; fi
  done
fi

# ---- 2. bad input: exit status 2, one line on stderr -----------------------------------------
expect_input_error() {  # WHAT FOLDER
  local what="$1" dir="$2" st=0 lines
  "${run[@]}" "$dir" --out "$scratch/unused" >"$scratch/bad.stdout" 2>"$scratch/bad.stderr" || st=$?
  lines=$(wc -l <"$scratch/bad.stderr" | tr -d ' ')
  if [ "$st" -ne 2 ]; then fail "$what: exit status $st, expected 2"; fi
  if [ "$lines" -ne 1 ]; then fail "$what: $lines lines on stderr, expected 1:"; sed 's/^/    /' "$scratch/bad.stderr" >&2; fi
  if ! grep -q '^plot_results.py: error: ' "$scratch/bad.stderr"; then fail "$what: stderr does not start with 'plot_results.py: error: '"; fi
  if [ "$st" -eq 2 ] && [ "$lines" -eq 1 ]; then echo "$prog: ok: $what -> $(cat "$scratch/bad.stderr")"; fi
}

expect_input_error "missing folder" "$scratch/no_such_folder"

rm -rf "$scratch/incomplete" "$scratch/bad_header"
mkdir -p "$scratch/incomplete" "$scratch/bad_header"
for f in summary.csv disturbance.csv states.csv; do head -n 3 "$results/$f" >"$scratch/incomplete/$f"; done
expect_input_error "missing errors.csv" "$scratch/incomplete"

for f in errors.csv summary.csv disturbance.csv states.csv; do head -n 3 "$results/$f" >"$scratch/bad_header/$f"; done
sed -i '1s/^controller,uav,t,ex,/controller,uav,t,e_x,/' "$scratch/bad_header/errors.csv"
expect_input_error "wrong columns in errors.csv" "$scratch/bad_header"

if [ "$failures" -gt 0 ]; then
  echo "$prog: $failures check(s) failed" >&2
  exit 1
fi
echo "$prog: PASS (figures in $out)"

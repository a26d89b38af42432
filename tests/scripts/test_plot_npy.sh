#!/usr/bin/env bash
# ctest driver: scripts/plot_results.py on a `--format npy` output folder draws exactly the
# figures (byte for byte) it draws from the CSV folder of the same run, and a broken .npy is a
# one-line error with exit status 2.
#
#   tests/scripts/test_plot_npy.sh CSV_RESULTS_DIR NPY_RESULTS_DIR SCRATCH_DIR
#
# Exits 77 (ctest's SKIP) when /usr/bin/python3 cannot import matplotlib and numpy.
set -euo pipefail
prog=test_plot_npy.sh
[ $# -eq 3 ] || { echo "usage: $prog CSV_RESULTS_DIR NPY_RESULTS_DIR SCRATCH_DIR" >&2; exit 2; }
csv="$1" npy="$2" scratch="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script="$here/../../scripts/plot_results.py"
py=/usr/bin/python3
"$py" -c 'import matplotlib, numpy' > /dev/null 2>&1 || { echo "$prog: SKIP: $py cannot import matplotlib and numpy"; exit 77; }
[ -f "$npy/errors.npy" ] && [ ! -f "$npy/errors.csv" ] || { echo "$prog: FAIL: $npy is not an npy output folder" >&2; exit 1; }
rm -rf "$scratch" && mkdir -p "$scratch"
"$py" "$script" "$csv" --out "$scratch/from_csv" > /dev/null
"$py" "$script" "$npy" --out "$scratch/from_npy" > /dev/null
failures=0
n=0
for f in "$scratch"/from_csv/*.png; do
  n=$((n + 1))
  cmp -s "$f" "$scratch/from_npy/$(basename "$f")" || { echo "$prog: FAIL: $(basename "$f") differs" >&2; failures=$((failures + 1)); }
done
[ "$n" -ge 5 ] || { echo "$prog: FAIL: only $n figures" >&2; failures=$((failures + 1)); }
# A broken binary trace: exit 2, one line naming the file.
cp -r "$npy" "$scratch/broken"
head -c 100 "$npy/errors.npy" > "$scratch/broken/errors.npy"
set +e
err=$("$py" "$script" "$scratch/broken" --out "$scratch/broken_fig" 2>&1 > /dev/null)
rc=$?
set -e
if [ "$rc" -ne 2 ] || [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ] || [[ "$err" != *"errors.npy"* ]]; then
  echo "$prog: FAIL: broken errors.npy: exit $rc, stderr: $err" >&2
  failures=$((failures + 1))
fi
[ "$failures" -eq 0 ] && echo "$prog: $n figures identical from CSV and npy; broken .npy refused: $err"
[ "$failures" -eq 0 ]

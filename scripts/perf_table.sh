#!/usr/bin/env bash
# Measures the figures of the README's performance table and prints them as Markdown, each a
# median of repeated runs with the command that gives it:
#   - closed-loop steps, the RBF update alone, and whole runs on the ideal and on the physical
#     plant with every feature on (bench/bench_closed_loop, Google Benchmark
#     --benchmark_repetitions: the medians of wall and CPU time);
#   - config/scenario1.yaml, all four controllers, CSV written, whole formation_sim process on
#     2 and 1 threads, and with the npy traces (--format npy) on 2 threads (hyperfine);
#   - the Scenario 1 Monte Carlo campaign (config/batch/scenario1_monte_carlo.yaml, summaries
#     only) at 200 and 1000 runs on 1 and 2 jobs (hyperfine; the output folder is removed before
#     each run so that nothing is resumed);
#   - with --rotorpy DIR: scripts/compare_rotorpy.py against RotorPy's source in DIR.
#
#   scripts/perf_table.sh [--build DIR] [--reps N] [--rotorpy DIR] [--quick]
#
#   --build DIR    the build folder (default: build under the repository root)
#   --reps N       repetitions of every figure (default 5; the batches of 1000 runs: 3)
#   --quick        skip the 1000-run batches
# Needs hyperfine (Debian package, scripts/install_deps.sh installs it). Not a ctest test:
# the figures depend on the machine and on what else runs on it; the load average is printed,
# and the CPU time is given beside each wall time (on a loaded machine the wall time mostly
# measures the wait for a core; hyperfine's CPU figure is the mean of user + system).
set -euo pipefail

prog=perf_table.sh
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
reps=5
rotorpy=""
quick=0
die() { echo "$prog: error: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) [ $# -ge 2 ] || die "--build needs a folder"; build="$2"; shift 2 ;;
    --reps) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--reps needs a positive integer"; reps="$2"; shift 2 ;;
    --rotorpy) [ $# -ge 2 ] || die "--rotorpy needs RotorPy's source folder"; rotorpy="$2"; shift 2 ;;
    --quick) quick=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
sim="$build/apps/formation_sim"
bench="$build/bench/bench_closed_loop"
[ -x "$sim" ] || die "no $sim (build first)"
[ -x "$bench" ] || die "no $bench (build the benchmarks first)"
command -v hyperfine > /dev/null || die "hyperfine is not installed (apt-get install hyperfine)"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "Measured $(date -u '+%Y-%m-%d %H:%M UTC') on $(nproc) CPU(s) ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| what | median wall (CPU: user + system) | command |"
echo "|---|---:|---|"

# Google Benchmark: the medians of wall and CPU time per iteration of each benchmark.
"$bench" --benchmark_filter='BM_ClosedLoopStep|BM_RbfUpdate|BM_ScenarioFile' --benchmark_repetitions="$reps" \
  --benchmark_report_aggregates_only=true --benchmark_format=json 2> /dev/null > "$tmp/bench.json"
/usr/bin/python3 - "$tmp/bench.json" "$reps" << 'PY'
import json, sys
reps = sys.argv[2]
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    name = b["run_name"]
    per = ""
    if name.startswith("BM_ScenarioFile") and b.get("items_per_second"):
        per = "; %.0f ns CPU per UAV step" % (1e9 / b["items_per_second"])
    print('| `%s` | %.0f %s (CPU %.0f %s%s) | `build/bench/bench_closed_loop --benchmark_filter="%s" --benchmark_repetitions=%s` |'
          % (name, b["real_time"], b["time_unit"], b["cpu_time"], b["time_unit"], per, name, reps))
PY

# hyperfine: median of whole-process wall times. $1 label, $2 runs, $3 prepare, $4 command.
hf() {
  hyperfine --style none --runs "$2" --prepare "$3" --export-json "$tmp/hf.json" "$4" > /dev/null 2>&1 ||
    { echo "$prog: error: '$4' failed" >&2; exit 1; }
  local shown="${4//$root\//}"
  shown="${shown//$tmp/\$TMP}"
  /usr/bin/python3 - "$tmp/hf.json" "$1" "$2" "$shown" << 'PY'
import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
fmt = lambda x: "%.1f ms" % (x * 1000) if x < 1 else "%.2f s" % x
print('| %s | %s (CPU %s) | `hyperfine --runs %s "%s"` |' % (sys.argv[2], fmt(r["median"]), fmt(r["user"] + r["system"]), sys.argv[3], sys.argv[4]))
PY
}

hf "config/scenario1.yaml, 4 controllers x 3 UAVs, CSV written, 2 threads (whole process)" "$reps" \
  "rm -rf $tmp/s1" "$sim $root/config/scenario1.yaml --out $tmp/s1 --quiet --threads 2"
hf "the same, 1 thread" "$reps" "rm -rf $tmp/s1" "$sim $root/config/scenario1.yaml --out $tmp/s1 --quiet --threads 1"
hf "the same with binary traces (--format npy), 2 threads" "$reps" \
  "rm -rf $tmp/s1" "$sim $root/config/scenario1.yaml --out $tmp/s1 --quiet --threads 2 --format npy"

counts=(200)
[ "$quick" = 1 ] || counts+=(1000)
for r in "${counts[@]}"; do
  sed -e "s|^  runs: .*|  runs: $r|" -e "s|^scenario: .*|scenario: $root/config/scenario1.yaml|" \
    "$root/config/batch/scenario1_monte_carlo.yaml" > "$tmp/mc_$r.yaml"
  n=$reps
  [ "$r" -lt 1000 ] || n=$(( reps < 3 ? reps : 3 ))
  for j in 1 2; do
    hf "Monte Carlo of Scenario 1, $r runs (rbf_bsmc + bsmc, 3 UAVs, summaries only), $j job(s)" "$n" \
      "rm -rf $tmp/mc" "$sim batch $tmp/mc_$r.yaml --out $tmp/mc --quiet --jobs $j"
  done
done
echo
echo "Load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

if [ -n "$rotorpy" ]; then
  echo
  /usr/bin/python3 "$root/scripts/compare_rotorpy.py" --bin "$sim" --rotorpy-src "$rotorpy" --reps "$reps" --markdown
fi

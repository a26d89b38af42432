#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a given time on the
# committed seed corpus (fuzz/corpus/TARGET/) with the dictionary fuzz/formation.dict.
#
#   fuzz/run_fuzz.sh [--seconds N] [--build DIR] [--jobs J] [--one-by-one] [TARGET...]
#
#   --seconds N   per target (default 60)
#   --jobs J      build jobs (default 2)
#   --one-by-one  run the targets one after the other (default: all at once, sharing the
#                 cores: four targets on two cores take N seconds in all)
#   --build DIR   the fuzzing build folder (default build-fuzz/ at the repository root)
#   TARGET        scenario, batch, merge and/or series (default: all four)
#
# Exit 0 when no target found anything; 1 on a crash, a sanitizer report, a timeout (an input
# taking more than 10 s) or an input using more than 2048 MB (libFuzzer's -rss_limit_mb). The
# offending input is kept in DIR/artifacts/; add it under tests/ as a regression input.
# New inputs found go to DIR/corpus/TARGET/ (the committed corpus is not changed). The last
# line per target gives the inputs run and the inputs per second.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=60 build="$root/build-fuzz" jobs=2 targets=() together=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --one-by-one) together=0; shift ;;
    scenario | batch | merge | series) targets+=("$1"); shift ;;
    *) echo "run_fuzz.sh: unknown argument '$1' (see the header of fuzz/run_fuzz.sh)" >&2; exit 2 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(scenario batch merge series)
case "$seconds" in '' | *[!0-9]*) echo "run_fuzz.sh: --seconds: expected a whole number, got '$seconds'" >&2; exit 2 ;; esac
case "$jobs" in '' | 0 | *[!0-9]*) echo "run_fuzz.sh: --jobs: expected a positive whole number, got '$jobs'" >&2; exit 2 ;; esac
clang=$(command -v clang++-14 || command -v clang++ || true)
[ -n "$clang" ] || { echo "run_fuzz.sh: clang++ not found (scripts/install_deps.sh installs clang-14)" >&2; exit 2; }
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
mkdir -p "$build"
# -O1 -g1 instead of RelWithDebInfo's -O2 -g: 70 s against 89 s to build both targets here (no
# ccache), line tables kept for the reports.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_CXX_COMPILER="$clang" "${launcher[@]}" \
  -DFORMATION_BUILD_FUZZERS=ON -DFORMATION_BUILD_TESTS=OFF -DFORMATION_BUILD_BENCHMARKS=OFF -DFORMATION_INSTALL=OFF > "$build/fuzz.configure.log" 2>&1 ||
  { cat "$build/fuzz.configure.log" >&2; exit 1; }
cmake --build "$build" -j"$jobs" --target "${targets[@]/#/fuzz_}" > "$build/fuzz.build.log" 2>&1 || { tail -30 "$build/fuzz.build.log" >&2; exit 1; }

mkdir -p "$build/artifacts" "$build/batch_dir"
cp "$root/tests/batch/tiny_scenario.yaml" "$build/batch_dir/"
# The targets run at once (each libFuzzer process is one thread; with more targets than cores
# they share them), unless --one-by-one.
run_target() {
  local t="$1" work="$build/corpus/$1" log="$build/fuzz_$1.log" rc
  mkdir -p "$work"
  set +e
  FUZZ_BATCH_DIR="$build/batch_dir" UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build/fuzz/fuzz_$t" "$work" "$root/fuzz/corpus/$t" -dict="$root/fuzz/formation.dict" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/${t}-" > "$log" 2>&1
  rc=$?
  set -e
  echo "$rc" > "$build/fuzz_$t.rc"
}
if [ "$together" -eq 1 ]; then
  pids=()
  for t in "${targets[@]}"; do run_target "$t" & pids+=($!); done
  wait "${pids[@]}"
else
  for t in "${targets[@]}"; do run_target "$t"; done
fi
status=0
for t in "${targets[@]}"; do
  log="$build/fuzz_$t.log"
  rc=$(cat "$build/fuzz_$t.rc" 2> /dev/null || echo 1)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    echo "run_fuzz.sh: fuzz_$t FAILED (exit $rc): see $log and $build/artifacts/" >&2
    grep -E "^==[0-9]+==ERROR|runtime error|ALARM|out-of-memory|Test unit written" "$log" | head -5 >&2 || true
    status=1
  fi
  echo "run_fuzz.sh: fuzz_$t: ${runs:-?} inputs in ${seconds} s, ${rate:-?} inputs/s, exit $rc"
done
exit $status

#!/usr/bin/env bash
# ctest driver for `formation_sim batch` and `formation_sim merge`.
#
#   tests/batch/batch_test.sh CASE FORMATION_SIM WORK_DIR [ARG]
#
# CASE:
#   jobs        --jobs 1 and --jobs 2 give byte-identical runs.csv and aggregate.csv
#   shards      --shard 1/3, 2/3, 3/3 merged == the single-machine run, byte for byte
#   network_shards  a batch of a scenario with a network, coupling and a loss (network.yaml):
#               --shard 1/3, 2/3, 3/3 merged == the single-machine run at --jobs 1, byte for byte
#   slurm       scripts/slurm_batch.sh as three array tasks (SLURM_ARRAY_* set by hand, ids 4..6)
#               plus its --merge step == the single-machine run
#   slurm_gapped  a gapped array (--array=1,5,9: ids 1, 5, 9 with MIN 1, MAX 9, STEP 1, COUNT 3)
#               through scripts/slurm_batch.sh: every task is refused (exit 2, one
#               SLURM_ARRAY_TASK_MAX:1:1: error: line) before any work (no shard folder), task 1
#               too; an evenly spaced array with a step (--array=0-4:2) runs
#   slurm_resubmit  the resubmission the script's header gives: tasks 4..6 of --array=4-6, one
#               of them cut short (its runs.csv and 3 records gone), the whole range submitted
#               again: the cut task runs only its missing runs, the others none, and the merge ==
#               the single-machine run; resubmitting only the failed id (--array=5) instead makes
#               it shard 1/1, which the merge refuses (exit 2)
#   slurm_header  the header's submission lines: the merge asks for one CPU (--cpus-per-task=1,
#               not the array's 4 inherited from "#SBATCH --cpus-per-task"), and the advice is
#               to resubmit the whole range, not only the failed ids
#   parallel    scripts/parallel_batch.sh (3 local shards + merge) == the single-machine run;
#               exit 77 (skipped) where GNU parallel is not installed
#   resume      a finished batch with 3 run records deleted: run again, it says "skipped 21
#               finished runs" and writes the same files
#   records_missing  the helper records() on a folder not created yet: 0, not a silent exit 1
#   interrupt   a batch stopped by SIGTERM part way, then run again: skips the finished runs and
#               writes the same files as an uninterrupted run
#   traces      --traces: runs/<id>/ holds the normal outputs; the run's scenario.yaml, run as a
#               scenario, gives the same summary; runs.csv is the same as without --traces
#   traces_npy  --traces --format npy: runs/<id>/ holds errors.npy, disturbance.npy, states.npy
#               (no CSV traces), byte for byte those of its scenario.yaml run with --format npy;
#               runs.csv the same; the same folder run again with CSV traces re-traces every run
#               in CSV; --format without --traces and a bad --format are usage errors (exit 2)
#   kill_at_rename  the batch folder as a set: a batch with CSV traces, then the same batch
#               with npy traces into that folder, SIGKILLed by strace at each rename, renameat and
#               renameat2 in turn, while it runs and at the swap: the folder holds the complete
#               old set (runs.csv, aggregate.csv, runs/) or the complete new one, never a mix,
#               and the user's figures/; the next run leaves the new set, figures/ and no
#               temporaries. Then the same for a merge into the folder of its shard folders,
#               which stay there throughout (exit 77 without strace)
#   merge_errors  a missing shard, a shard given twice, shards of another batch: exit 2, one
#               FILE:LINE:COLUMN: error: line, nothing written
#   bad NAME    tests/batch/bad/NAME.yaml (its first line: "# expect: LINE:COLUMN: TEXT"):
#               exit 2, exactly one line on stderr, FILE:LINE:COLUMN: error: with TEXT in it,
#               and no output folder
#   bad_shard SPEC   --shard SPEC (e.g. 0/3): exit 2, one usage-error line (formation_sim: error:
#               --shard: ...), nothing written
#   merge_fields  a shard's runs.csv with a field changed (a non-number, a renamed controller, a
#               negative RMSE, a draw that is not a number): exit 2 naming runs.csv, the row's line
#               and the field's column, nothing written; the unchanged shards merge
#   series_identity  the batch's identity covers a series file's bytes: shards of two versions
#               of the file are refused by merge, a resume after it changed is refused (exit 2);
#               the shards of one version merge into the single-machine run
#   jitter_ground  initial-position jitter on a plant.ground base: a warning says starts below
#               the ground are put on it; every run's scenario.yaml loads, no start below z = 0
#   test_controller  a test build's pd_test (tests/controllers/formation_test_controllers.hpp) in
#               a batch of tiny_scenario.yaml beside bsmc over gains.position.c2 (pd_test's kp =
#               c2 (lambda + gamma)): runs.csv and aggregate.csv have its rows, and its settled
#               error falls as kp rises (c2 = 8 against 2) for every UAV
#   concurrent_traces  two identical `batch --traces` started together into an --out that does
#               not exist yet, in 8 rounds: both succeed every time (the second waits for the first,
#               holding the folder's lock .NAME.lock, then finds every run done), the folder is the
#               single writer's (runs.csv byte for byte, every run folder), nothing left beside it
set -euo pipefail

prog=batch_test.sh
[ $# -ge 3 ] || { echo "usage: $prog CASE FORMATION_SIM WORK_DIR [ARG]" >&2; exit 2; }
case_name="$1"
bin="$2"
work="$3"
arg="${4:-}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
small="$here/small.yaml"

fail() { echo "$prog $case_name: FAIL: $*" >&2; exit 1; }
same() {  # same FILE_A FILE_B
  cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$1 and $2 differ"; }
}
same_results() {  # same_results DIR_A DIR_B
  same "$1/runs.csv" "$2/runs.csv"
  same "$1/aggregate.csv" "$2/aggregate.csv"
}
reference() {  # the single-machine run of small.yaml into $work/single
  "$bin" batch "$small" --out "$work/single" --quiet || fail "the single-machine run failed"
}
other_batch() {  # $work/other/small.yaml: small.yaml with another seed (another hash)
  mkdir -p "$work/other"
  cp "$here/tiny_scenario.yaml" "$work/other/"
  sed 's/^seed: 7$/seed: 8/' "$small" > "$work/other/small.yaml"
}
records() {  # records DIR: the number of run records in DIR/.partial (0 before it exists)
  # Under `set -euo pipefail`, `find` on a folder the batch has not created yet fails the
  # pipeline, and `n=$(records ...)` then ended the script with exit 1 and no message.
  [ -d "$1/.partial" ] || { echo 0; return 0; }
  find "$1/.partial" -maxdepth 1 -name '[0-9]*.csv' 2> /dev/null | wc -l || true
}
one_error_line() {  # one_error_line STDERR_FILE PATTERN
  local lines
  lines=$(wc -l < "$1")
  [ "$lines" -eq 1 ] || { cat "$1" >&2; fail "expected one line on stderr, got $lines"; }
  grep -Eq "$2" "$1" || { cat "$1" >&2; fail "stderr does not match /$2/"; }
}

rm -rf "$work"
mkdir -p "$work"

case "$case_name" in
  test_controller)
    cp "$here/tiny_scenario.yaml" "$work/"
    printf 'name: pd\nscenario: tiny_scenario.yaml\nseed: 7\ncontrollers: [pd_test, bsmc]\ngrid:\n  gains.position.c2: [2, 8]\n' \
      > "$work/pd.yaml"
    "$bin" batch "$work/pd.yaml" --out "$work/out" --quiet || fail "the batch with pd_test failed"
    [ "$(grep -c '^[0-9]*,[0-9]*,pd_test,' "$work/out/runs.csv")" -eq 4 ] || fail "runs.csv: expected 2 grid points x 2 UAVs pd_test rows"
    [ "$(grep -c '^[0-9]*,pd_test,' "$work/out/aggregate.csv")" -eq 2 ] || fail "aggregate.csv: expected 2 pd_test rows"
    for uav in 1 2; do
      awk -F, -v u="$uav" 'NR > 1 && $3 == "pd_test" && $4 == u { e[$2] = $6 } END { exit !(e[8] < e[2] / 2) }' \
        "$work/out/runs.csv" || fail "UAV $uav: pd_test's rmse_settled with c2 = 8 is not below half that with c2 = 2"
    done
    ;;

  jobs)
    "$bin" batch "$small" --out "$work/j1" --jobs 1 --quiet
    "$bin" batch "$small" --out "$work/j2" --jobs 2 --quiet
    same_results "$work/j1" "$work/j2"
    [ "$(wc -l < "$work/j1/runs.csv")" -eq 97 ] || fail "runs.csv: expected 1 + 24 runs x 2 controllers x 2 UAVs lines"
    [ "$(wc -l < "$work/j1/aggregate.csv")" -eq 17 ] || fail "aggregate.csv: expected 1 + 8 grid points x 2 controllers lines"
    ;;

  shards)
    reference
    for i in 1 2 3; do
      "$bin" batch "$small" --shard "$i/3" --out "$work/shard-$i" --jobs 2 --quiet
      [ -f "$work/shard-$i/shard.yaml" ] || fail "shard $i wrote no shard.yaml"
      [ ! -e "$work/shard-$i/aggregate.csv" ] || fail "a shard of 3 wrote aggregate.csv"
    done
    grep -q '^run_ids: \[1, 4, 7, 10, 13, 16, 19, 22\]$' "$work/shard-2/shard.yaml" || fail "shard 2/3's run ids"
    # Given in any order; the default output folder is the one holding the first shard folder.
    "$bin" merge "$work/shard-3" "$work/shard-1" "$work/shard-2" --quiet
    same_results "$work" "$work/single"
    "$bin" merge "$work"/shard-* --out "$work/merged" --quiet
    same_results "$work/merged" "$work/single"
    ;;

  network_shards)
    network="$here/network.yaml"
    "$bin" batch "$network" --out "$work/single" --jobs 1 --quiet || fail "the single-machine run failed"
    for i in 1 2 3; do
      "$bin" batch "$network" --shard "$i/3" --out "$work/shard-$i" --jobs 2 --quiet
    done
    "$bin" merge "$work"/shard-* --out "$work/merged" --quiet
    same_results "$work/merged" "$work/single"
    [ "$(wc -l < "$work/single/runs.csv")" -eq 37 ] || fail "runs.csv: expected 1 + 6 runs x 2 controllers x 3 UAVs lines"
    ;;

  slurm)
    reference
    script="$root/scripts/slurm_batch.sh"
    bash -n "$script" || fail "scripts/slurm_batch.sh is not valid bash"
    # An array submitted as --array=4-6: task ids 4, 5, 6 are shards 1/3, 2/3, 3/3.
    for id in 4 5 6; do
      env SLURM_ARRAY_JOB_ID=99 SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=4 SLURM_ARRAY_TASK_MAX=6 \
        SLURM_ARRAY_TASK_STEP=1 SLURM_ARRAY_TASK_COUNT=3 FORMATION_SIM="$bin" \
        bash "$script" "$small" "$work/shared" > "$work/task-$id.log" 2>&1 || { cat "$work/task-$id.log" >&2; fail "task $id"; }
    done
    grep -q '^shard: 2$' "$work/shared/shard-5/shard.yaml" || fail "task id 5 of --array=4-6 is not shard 2"
    env -u SLURM_ARRAY_TASK_ID FORMATION_SIM="$bin" bash "$script" --merge "$work/shared" > "$work/merge.log" 2>&1 ||
      { cat "$work/merge.log" >&2; fail "the merge step"; }
    same_results "$work/shared" "$work/single"
    ;;

  slurm_gapped)
    script="$root/scripts/slurm_batch.sh"
    for id in 1 5 9; do
      set +e
      env SLURM_ARRAY_JOB_ID=98 SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=9 \
        SLURM_ARRAY_TASK_STEP=1 SLURM_ARRAY_TASK_COUNT=3 FORMATION_SIM="$bin" \
        bash "$script" "$small" "$work/shared" > "$work/task-$id.out" 2> "$work/task-$id.err"
      status=$?
      set -e
      [ $status -eq 2 ] || { cat "$work/task-$id.err" >&2; fail "task $id of --array=1,5,9: exit $status, expected 2"; }
      one_error_line "$work/task-$id.err" '^SLURM_ARRAY_TASK_MAX:1:1: error: .*not one evenly spaced range.*MIN \+ \(COUNT - 1\) \* STEP = 3\)'
      [ ! -e "$work/shared/shard-$id" ] || fail "task $id of a gapped array wrote its shard folder"
    done
    # --array=0-4:2: ids 0, 2, 4 (MIN 0, MAX 4, STEP 2, COUNT 3) are shards 1..3; merged == one machine.
    reference
    for id in 0 2 4; do
      env SLURM_ARRAY_JOB_ID=97 SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=4 \
        SLURM_ARRAY_TASK_STEP=2 SLURM_ARRAY_TASK_COUNT=3 FORMATION_SIM="$bin" \
        bash "$script" "$small" "$work/stepped" > "$work/step-$id.log" 2>&1 || { cat "$work/step-$id.log" >&2; fail "task $id of 0-4:2"; }
    done
    grep -q '^shard: 3$' "$work/stepped/shard-4/shard.yaml" || fail "task id 4 of --array=0-4:2 is not shard 3"
    FORMATION_SIM="$bin" bash "$script" --merge "$work/stepped" > "$work/merge.log" 2>&1 || { cat "$work/merge.log" >&2; fail "merge"; }
    same_results "$work/stepped" "$work/single"
    ;;

  slurm_resubmit)
    reference
    script="$root/scripts/slurm_batch.sh"
    task() {  # task ID MIN MAX COUNT LOG: one array task of the script
      env SLURM_ARRAY_JOB_ID=96 SLURM_ARRAY_TASK_ID=$1 SLURM_ARRAY_TASK_MIN=$2 SLURM_ARRAY_TASK_MAX=$3 \
        SLURM_ARRAY_TASK_STEP=1 SLURM_ARRAY_TASK_COUNT=$4 FORMATION_SIM="$bin" \
        bash "$script" "$small" "$work/shared" > "$5" 2>&1
    }
    for id in 4 5 6; do task $id 4 6 3 "$work/first-$id.log" || { cat "$work/first-$id.log" >&2; fail "task $id"; }; done
    # Task 5 (shard 2/3, runs 1, 4, ..., 22) as if cancelled part way: 3 of its 8 records and runs.csv gone.
    rm "$work/shared/shard-5/runs.csv" "$work/shared/shard-5/.partial/4.csv" "$work/shared/shard-5/.partial/13.csv" \
      "$work/shared/shard-5/.partial/22.csv"
    # What the header says: the whole range again, then the merge.
    for id in 4 5 6; do task $id 4 6 3 "$work/again-$id.log" || { cat "$work/again-$id.log" >&2; fail "resubmitted task $id"; }; done
    grep -q "skipped 5 finished runs" "$work/again-5.log" || { cat "$work/again-5.log" >&2; fail "task 5 did not skip its 5 finished runs"; }
    grep -q "3 to run" "$work/again-5.log" || { cat "$work/again-5.log" >&2; fail "task 5 did not run exactly its 3 missing runs"; }
    for id in 4 6; do grep -q "all finished already" "$work/again-$id.log" || fail "the finished task $id ran again"; done
    FORMATION_SIM="$bin" bash "$script" --merge "$work/shared" > "$work/merge.log" 2>&1 || { cat "$work/merge.log" >&2; fail "merge"; }
    same_results "$work/shared" "$work/single"
    # Why not only the failed id: --array=5 alone is a range of one task, shard 1/1, the whole
    # batch in shard-5/, which the merge refuses beside the shards of 3.
    rm -rf "$work/shared/shard-5" "$work/shared/runs.csv" "$work/shared/aggregate.csv"
    task 5 5 5 1 "$work/alone-5.log" || { cat "$work/alone-5.log" >&2; fail "task 5 of --array=5"; }
    grep -q '^shards: 1$' "$work/shared/shard-5/shard.yaml" || fail "task 5 of --array=5 is not shard 1/1"
    set +e
    FORMATION_SIM="$bin" bash "$script" --merge "$work/shared" > /dev/null 2> "$work/merge-alone.err"
    status=$?
    set -e
    [ $status -eq 2 ] || fail "merge with a shard 1/1 beside shards of 3: exit $status, expected 2"
    one_error_line "$work/merge-alone.err" 'shard\.yaml:1:1: error: .*differs'
    [ ! -e "$work/shared/runs.csv" ] || fail "a refused merge wrote runs.csv"
    ;;

  slurm_header)
    script="$root/scripts/slurm_batch.sh"
    # The submission lines of the header (the array's sbatch line runs over two lines).
    merge_line=$(grep -E '^#   sbatch .*slurm_batch\.sh --merge ' "$script") || fail "no merge sbatch line in the header"
    case "$merge_line" in
      *--cpus-per-task=1\ *) ;;
      *) fail "the header's merge line does not ask for one CPU: $merge_line" ;;
    esac
    grep -q '^#SBATCH --cpus-per-task=' "$script" || fail "no #SBATCH --cpus-per-task default (the case the merge line guards against)"
    grep -q 'Submit the whole array again, with the same --array range' "$script" ||
      fail "the header does not say to resubmit the whole range"
    if grep -E '^#.*(resubmit|submit).*only the failed ids, e\.g\.' "$script"; then
      fail "the header still advises resubmitting only the failed ids"
    fi
    ;;

  parallel)
    script="$root/scripts/parallel_batch.sh"
    bash -n "$script" || fail "scripts/parallel_batch.sh is not valid bash"
    if ! command -v parallel > /dev/null || ! parallel --version 2> /dev/null | grep -q GNU; then
      echo "$prog: GNU parallel is not installed: skipped (the script's syntax was checked)"
      exit 77
    fi
    reference
    FORMATION_SIM="$bin" bash "$script" "$small" "$work/par" 3 > "$work/par.log" 2>&1 || { cat "$work/par.log" >&2; fail "parallel_batch.sh"; }
    same_results "$work/par" "$work/single"
    ;;

  resume)
    reference
    cp "$work/single/runs.csv" "$work/single/aggregate.csv" "$work/"
    [ "$(records "$work/single")" -eq 24 ] || fail "expected 24 run records"
    rm "$work/single/.partial/3.csv" "$work/single/.partial/10.csv" "$work/single/.partial/17.csv"
    rm "$work/single/runs.csv" "$work/single/aggregate.csv"
    "$bin" batch "$small" --out "$work/single" --jobs 2 > /dev/null 2> "$work/err.txt"
    grep -q "skipped 21 finished runs" "$work/err.txt" || { cat "$work/err.txt" >&2; fail "no 'skipped 21 finished runs'"; }
    grep -q "3 to run" "$work/err.txt" || { cat "$work/err.txt" >&2; fail "expected 3 runs to run"; }
    same_results "$work" "$work/single"
    # Run again once more: nothing to run, same files.
    "$bin" batch "$small" --out "$work/single" > /dev/null 2> "$work/err2.txt"
    grep -q "skipped 24 finished runs" "$work/err2.txt" || fail "no 'skipped 24 finished runs'"
    same_results "$work" "$work/single"
    # Another batch's records in the folder are not used: exit 2, nothing changed.
    other_batch
    set +e
    "$bin" batch "$work/other/small.yaml" --out "$work/single" --quiet 2> "$work/err3.txt"
    status=$?
    set -e
    [ $status -eq 2 ] || fail "another batch into the same folder: exit $status, expected 2"
    one_error_line "$work/err3.txt" 'batch\.hash:1:1: error: .*holds finished runs of another batch'
    same_results "$work" "$work/single"
    ;;

  records_missing)
    # records() on a batch folder that does not exist yet (the race the interrupt case meets
    # under load or with a slower binary): 0, not the end of the script.
    n=$(records "$work/not_yet")
    [ "$n" -eq 0 ] || fail "records of a missing folder: $n"
    mkdir -p "$work/later/.partial" && touch "$work/later/.partial/3.csv" "$work/later/.partial/batch.hash"
    n=$(records "$work/later")
    [ "$n" -eq 1 ] || fail "records: $n, expected 1"
    ;;

  interrupt)
    # slow.yaml: 200 runs of 20 s: long enough to be stopped part way on one thread.
    slow="$here/slow.yaml"
    "$bin" batch "$slow" --out "$work/full" --jobs 2 --quiet
    "$bin" batch "$slow" --out "$work/cut" --jobs 1 --quiet &
    pid=$!
    for _ in $(seq 1 400); do  # up to 20 s for 5 records
      n=$(records "$work/cut")
      [ "$n" -ge 5 ] && break
      kill -0 "$pid" 2> /dev/null || break
      sleep 0.05
    done
    # SIGTERM (what Slurm sends at the time limit); a background job of a script ignores SIGINT.
    kill -TERM "$pid" 2> /dev/null || true
    set +e
    wait "$pid"
    status=$?
    set -e
    done_before=$(records "$work/cut")
    if [ $status -eq 0 ]; then
      echo "$prog: note: the batch finished before the signal; checking the rerun only"
    else
      [ $status -eq 143 ] || fail "interrupted batch: exit $status, expected 143 (ended by SIGTERM)"
      [ ! -e "$work/cut/runs.csv" ] || fail "an interrupted batch wrote runs.csv"
      [ "$(find "$work/cut/.partial" -name '*.tmp.*' | wc -l)" -eq 0 ] || fail "temporary files left in .partial"
    fi
    "$bin" batch "$slow" --out "$work/cut" --jobs 2 > /dev/null 2> "$work/err.txt"
    grep -q "skipped $done_before finished runs" "$work/err.txt" || { cat "$work/err.txt" >&2; fail "no 'skipped $done_before finished runs'"; }
    same_results "$work/full" "$work/cut"
    ;;

  traces)
    reference
    "$bin" batch "$small" --out "$work/tr" --traces --jobs 2 --quiet
    same_results "$work/tr" "$work/single"
    for f in errors.csv disturbance.csv states.csv summary.csv scenario.yaml; do
      [ -s "$work/tr/runs/7/$f" ] || fail "runs/7/$f missing"
    done
    [ "$(find "$work/tr/runs" -mindepth 1 -maxdepth 1 -type d | wc -l)" -eq 24 ] || fail "expected 24 run folders"
    # The run's echoed scenario (drawn values, scaled wind, jittered start, seed) reproduces it.
    "$bin" "$work/tr/runs/7/scenario.yaml" --out "$work/rerun7" --quiet
    same "$work/rerun7/summary.csv" "$work/tr/runs/7/summary.csv"
    # Run 7's rows from the controller column on (the grid's vector value holds quoted commas).
    grep '^7,' "$work/tr/runs.csv" | sed -E 's/^.*,(rbf_bsmc|bsmc),/\1,/' > "$work/rows7.txt"
    tail -n +2 "$work/tr/runs/7/summary.csv" > "$work/summary7.txt"
    same "$work/rows7.txt" "$work/summary7.txt"
    ;;

  traces_npy)
    reference
    "$bin" batch "$small" --out "$work/tr" --traces --format npy --jobs 2 --quiet
    same_results "$work/tr" "$work/single"
    [ "$(find "$work/tr/runs" -mindepth 1 -maxdepth 1 -type d | wc -l)" -eq 24 ] || fail "expected 24 run folders"
    [ "$(find "$work/tr/runs" -name '*.npy' | wc -l)" -eq 72 ] || fail "expected 3 npy files in each of the 24 run folders"
    [ "$(find "$work/tr/runs" -name 'errors.csv' -o -name 'disturbance.csv' -o -name 'states.csv' | wc -l)" -eq 0 ] ||
      fail "CSV traces written with --format npy"
    "$bin" "$work/tr/runs/7/scenario.yaml" --out "$work/rerun7" --quiet --format npy
    for f in errors.npy disturbance.npy states.npy summary.csv; do same "$work/rerun7/$f" "$work/tr/runs/7/$f"; done
    # The same folder with CSV traces: the records are kept, every run is traced again in CSV.
    "$bin" batch "$small" --out "$work/tr" --traces --jobs 2 --quiet
    same_results "$work/tr" "$work/single"
    [ "$(find "$work/tr/runs" -name '*.npy' | wc -l)" -eq 0 ] || fail "npy traces left after a CSV-traced run"
    [ "$(find "$work/tr/runs" -name 'states.csv' | wc -l)" -eq 24 ] || fail "expected states.csv in every run folder"
    set +e
    "$bin" batch "$small" --out "$work/nt" --format npy --quiet 2> "$work/err.txt"
    status=$?
    set -e
    [ "$status" -eq 2 ] || fail "--format without --traces: exit $status, expected 2"
    one_error_line "$work/err.txt" "^formation_sim: error: batch: --format is the format of the traces: give --traces too$"
    set +e
    "$bin" batch "$small" --out "$work/nt" --traces --format hdf5 --quiet 2> "$work/err.txt"
    status=$?
    set -e
    [ "$status" -eq 2 ] || fail "--format hdf5: exit $status, expected 2"
    one_error_line "$work/err.txt" "^formation_sim: error: --format: expected csv or npy, got 'hdf5'$"
    [ ! -e "$work/nt" ] || fail "a refused batch wrote $work/nt"
    ;;

  kill_at_rename)
    command -v strace > /dev/null || { echo "$prog: strace is not installed: skipped"; exit 77; }
    strace -o /dev/null -e inject=rename:signal=KILL:when=9999 true 2> /dev/null ||
      { echo "$prog: strace cannot inject signals here (no ptrace): skipped"; exit 77; }
    pair="$here/pair.yaml"
    "$bin" batch "$pair" --out "$work/old" --traces --quiet
    "$bin" batch "$pair" --out "$work/new" --traces --format npy --quiet
    same_set() {  # same_set DIR REF: runs.csv, aggregate.csv and the whole runs/ tree
      cmp -s "$1/runs.csv" "$2/runs.csv" && cmp -s "$1/aggregate.csv" "$2/aggregate.csv" &&
        diff -r "$1/runs" "$2/runs" > /dev/null 2>&1
    }
    ! same_set "$work/old" "$work/new" || fail "the old and the new set cannot be told apart"
    out="$work/out"
    # strace counts each system call of each thread on its own: with --jobs 1 the runs' renames
    # are the worker thread's; the swap's are the main thread's, reached with nothing left to
    # run (the npy traces already in .partial, the folder still the old set).
    kills=0
    for phase in runs swap; do
      for n in 1 2 3 4 5 6 7 8; do
        killed=0
        for sc in rename renameat renameat2; do
          rm -rf "$out" && cp -a "$work/old" "$out" && mkdir "$out/figures" && echo png > "$out/figures/a.png"
          if [ $phase = swap ]; then rm -rf "$out/.partial/runs" && cp -a "$work/new/.partial/runs" "$out/.partial/runs"; fi
          set +e
          strace -f -o /dev/null -e trace=$sc -e inject=$sc:signal=KILL:when=$n \
            "$bin" batch "$pair" --out "$out" --traces --format npy --jobs 1 --quiet > /dev/null 2>&1
          rc=$?
          set -e
          [ $rc -eq 137 ] || continue
          killed=1 kills=$((kills + 1))
          same_set "$out" "$work/old" || same_set "$out" "$work/new" ||
            fail "killed at $sc $n ($phase): the folder holds neither the old nor the new set"
          [ -f "$out/figures/a.png" ] || fail "killed at $sc $n ($phase): figures/ is missing"
          "$bin" batch "$pair" --out "$out" --traces --format npy --quiet || fail "killed at $sc $n: the next run failed"
          same_set "$out" "$work/new" || fail "killed at $sc $n ($phase): the next run did not leave the new set"
          [ -f "$out/figures/a.png" ] || fail "killed at $sc $n ($phase): figures/ is lost after the next run"
          left=$(find "$work" -maxdepth 1 -name '.*'; find "$out" -name '*.staging-*' -o -name '*.old-*' -o -name '*.tmp.*')
          [ -z "$left" ] || fail "killed at $sc $n ($phase): temporaries survive the next run: $left"
        done
        [ $killed -eq 1 ] || break  # no call had an n-th invocation: every rename was tried
      done
    done
    # The runs: 2 swaps of a run folder and 2 records; the swap of the folder: 1.
    [ $kills -ge 5 ] || fail "the writer was killed at $kills renames, expected at least 5"
    # The merge into the folder of the shards: runs.csv and aggregate.csv together, the shard
    # folders there at every instant (the next merge's shard-* finds them all).
    for i in 1 2; do "$bin" batch "$small" --shard "$i/2" --out "$work/m/shard-$i" --quiet; done
    "$bin" merge "$work/m"/shard-* --quiet
    reference
    same_results "$work/m" "$work/single"
    echo stale > "$work/m/runs.csv" && echo stale > "$work/m/aggregate.csv"
    cp -a "$work/m" "$work/m_old"
    kills=0
    for n in 1 2 3 4; do
      killed=0
      for sc in rename renameat renameat2; do
        rm -rf "$work/m" && cp -a "$work/m_old" "$work/m"
        set +e
        strace -f -o /dev/null -e trace=$sc -e inject=$sc:signal=KILL:when=$n \
          "$bin" merge "$work/m"/shard-* --quiet > /dev/null 2>&1
        rc=$?
        set -e
        [ $rc -eq 137 ] || continue
        killed=1 kills=$((kills + 1))
        if [ "$(cat "$work/m/runs.csv")" = stale ] && [ "$(cat "$work/m/aggregate.csv")" = stale ]; then :
        elif cmp -s "$work/m/runs.csv" "$work/single/runs.csv" && cmp -s "$work/m/aggregate.csv" "$work/single/aggregate.csv"; then :
        else fail "merge killed at $sc $n: neither the old nor the new runs.csv and aggregate.csv"; fi
        [ "$(ls -d "$work/m"/shard-* | wc -l)" -eq 2 ] || fail "merge killed at $sc $n: a shard folder is missing"
        "$bin" merge "$work/m"/shard-* --quiet || fail "merge killed at $sc $n: the next merge failed"
        same_results "$work/m" "$work/single"
        diff -r "$work/m/shard-1" "$work/m_old/shard-1" > /dev/null || fail "merge killed at $sc $n: shard-1 changed"
        left=$(find "$work" -maxdepth 1 -name '.*')
        [ -z "$left" ] || fail "merge killed at $sc $n: temporaries survive the next merge: $left"
      done
      [ $killed -eq 1 ] || break
    done
    [ $kills -ge 1 ] || fail "the merge was never killed at a rename"
    ;;

  merge_errors)
    for i in 1 2 3; do "$bin" batch "$small" --shard "$i/3" --out "$work/s$i" --quiet; done
    other_batch
    "$bin" batch "$work/other/small.yaml" --shard 3/3 --out "$work/other3" --quiet
    check_merge() {  # check_merge PATTERN DIR...
      local pattern="$1"
      shift
      set +e
      "$bin" merge "$@" --out "$work/out" --quiet 2> "$work/err.txt"
      local status=$?
      set -e
      [ $status -eq 2 ] || fail "merge $*: exit $status, expected 2"
      one_error_line "$work/err.txt" "$pattern"
      [ ! -e "$work/out" ] || fail "merge $*: wrote $work/out"
    }
    check_merge 'shard\.yaml:1:1: error: shard 3/3 is missing' "$work/s1" "$work/s2"
    check_merge 'shard\.yaml:1:1: error: shard 2/3 is given twice' "$work/s1" "$work/s2" "$work/s2" "$work/s3"
    check_merge 'other3/shard\.yaml:1:1: error: batch_hash .* differs' "$work/s1" "$work/s2" "$work/other3"
    check_merge 'shard\.yaml:1:1: error: not a batch shard folder' "$work/s1" "$work/s2" "$work/nowhere"
    ;;

  merge_fields)
    for i in 1 2; do "$bin" batch "$small" --shard "$i/2" --out "$work/s$i" --quiet; done
    "$bin" merge "$work/s1" "$work/s2" --out "$work/ok" --quiet || fail "the unchanged shards do not merge"
    cp "$work/s1/runs.csv" "$work/runs.orig"
    header=$(head -n 1 "$work/runs.orig")
    # The columns counted from the end (a quoted grid value such as "[0, 0, 5]" holds commas):
    # ... gains.rbf.eta, wind_scale, controller, uav, rmse, rmse_settled, max_settled, ...
    back() {  # back NAME: the field's place from the last one (0: min_separation)
      case "$1" in
        gains.rbf.eta) echo 9 ;; controller) echo 7 ;; uav) echo 6 ;; rmse) echo 5 ;; rmse_settled) echo 4 ;;
      esac
    }
    [ "$(echo "$header" | awk -F, '{ print $(NF - 9) "," $(NF - 7) "," $(NF - 4) }')" = "gains.rbf.eta,controller,rmse_settled" ] ||
      fail "runs.csv's header is not the one this case edits: $header"
    # corrupt ROW FIELD VALUE PATTERN: field FIELD of data row ROW set to VALUE, merged.
    corrupt() {
      local row="$1" field="$2" value="$3" pattern="$4" b
      b=$(back "$field")
      awk -F, -v OFS=, -v r=$((row + 1)) -v b="$b" -v v="$value" 'NR == r { $(NF - b) = v } { print }' "$work/runs.orig" > "$work/s1/runs.csv"
      set +e
      "$bin" merge "$work/s1" "$work/s2" --out "$work/out" --quiet 2> "$work/err.txt"
      local status=$?
      set -e
      [ $status -eq 2 ] || { cat "$work/err.txt" >&2; fail "$field = $value: exit $status, expected 2"; }
      one_error_line "$work/err.txt" "$pattern"
      [ ! -e "$work/out" ] || fail "$field = $value: wrote $work/out"
    }
    start() {  # start ROW FIELD: the column (1-based) where the field starts in that row
      awk -F, -v r=$((1 + $1)) -v b="$(back "$2")" 'NR == r { n = 1; for (k = 1; k < NF - b; ++k) n += length($k) + 1; print n }' "$work/runs.orig"
    }
    corrupt 1 rmse_settled garbage "s1/runs\.csv:2:$(start 1 rmse_settled): error: row of run 0, column 'rmse_settled': expected a number >= 0 or nothing, got 'garbage'"
    corrupt 2 controller xxx "s1/runs\.csv:3:$(start 2 controller): error: row of run 0, column 'controller': expected the controller"
    corrupt 3 rmse -5 "s1/runs\.csv:4:$(start 3 rmse): error: row of run 0, column 'rmse': expected a number >= 0 or nothing, got '-5'"
    corrupt 5 gains.rbf.eta nan "s1/runs\.csv:6:$(start 5 gains.rbf.eta): error: row of run 2, column 'gains.rbf.eta': expected a finite number"
    corrupt 6 uav 7 "s1/runs\.csv:7:$(start 6 uav): error: row of run 2, column 'uav': expected UAV"
    ;;

  series_identity)
    # The batch's identity covers the bytes of the series files its scenario reads: shards run
    # on two versions of the file do not merge, and a resume after the file changed reuses none
    # of the old records (each exit 2 naming the hash; nothing written).
    cp "$here/series_wind_scenario.yaml" "$work/base.yaml"
    printf 'name: mix\nscenario: base.yaml\nmonte_carlo:\n  runs: 6\n  wind_scale: {uniform: [0.005, 0.015]}\n' > "$work/b.yaml"
    printf 't,x,y,z\n0,0.1,0.2,0.3\n1,0.2,0.1,0\n2,0,0,0\n' > "$work/series_wind.csv"
    "$bin" batch "$work/b.yaml" --out "$work/old" --quiet
    "$bin" batch "$work/b.yaml" --out "$work/s1" --shard 1/2 --quiet
    printf 't,x,y,z\n0,3,2,1\n1,2,1,0\n2,0,0,0\n' > "$work/series_wind.csv"  # the file is replaced
    "$bin" batch "$work/b.yaml" --out "$work/s2" --shard 2/2 --quiet
    set +e
    "$bin" merge "$work/s1" "$work/s2" --out "$work/merged" --quiet 2> "$work/err.txt"
    status=$?
    set -e
    [ $status -eq 2 ] || { cat "$work/err.txt" >&2; fail "merge of shards of two versions of the series file: exit $status, expected 2"; }
    one_error_line "$work/err.txt" "^$work/s2/shard.yaml:1:1: error: batch_hash '[0-9a-f]{16}' differs from $work/s1/shard.yaml"
    [ ! -e "$work/merged" ] || fail "the refused merge wrote $work/merged"
    # The same file again: the shards of one version merge into the single-machine run.
    "$bin" batch "$work/b.yaml" --out "$work/s1_new" --shard 1/2 --quiet
    "$bin" batch "$work/b.yaml" --out "$work/new" --quiet
    "$bin" merge "$work/s1_new" "$work/s2" --out "$work/merged" --quiet
    same_results "$work/merged" "$work/new"
    # Resume: a folder of the old file's runs, one record removed, run on the new file.
    rm "$work/old/.partial/1.csv"
    set +e
    "$bin" batch "$work/b.yaml" --out "$work/old" --quiet 2> "$work/err.txt"
    status=$?
    set -e
    [ $status -eq 2 ] || { cat "$work/err.txt" >&2; fail "resume on a changed series file: exit $status, expected 2"; }
    one_error_line "$work/err.txt" "^$work/old/.partial/batch.hash:1:1: error: the folder .* holds finished runs of another batch"
    ;;

  jitter_ground)
    cp "$here/ground_scenario.yaml" "$work/"
    printf 'name: jitter_ground\nscenario: ground_scenario.yaml\nseed: 3\nmonte_carlo:\n  runs: 4\n  initial_position_jitter: {normal: 0.3}\n' > "$work/b.yaml"
    set +e
    "$bin" batch "$work/b.yaml" --out "$work/out" --traces --quiet 2> "$work/err.txt"
    status=$?
    set -e
    [ $status -eq 0 ] || { cat "$work/err.txt" >&2; fail "exit $status"; }
    grep -q "b.yaml:6:28: warning: monte_carlo.initial_position_jitter: the base scenario has plant.ground: true; a jittered start below the ground is put on it (z = 0)" "$work/err.txt" ||
      { cat "$work/err.txt" >&2; fail "no warning that jittered starts are put on the ground"; }
    for id in 0 1 2 3; do
      set +e
      "$bin" "$work/out/runs/$id/scenario.yaml" --out "$work/rerun" --max-steps 1 2> "$work/err.txt" > /dev/null
      set -e
      grep -q "error: duration: the run takes .* above the budget of 1 steps" "$work/err.txt" ||
        { cat "$work/err.txt" >&2; fail "run $id's scenario.yaml does not load"; }
      awk '/initial_positions:/ { on = 1; next } on && /^    - / { gsub(/[][,]/, " "); if ($4 + 0 < 0) bad = 1; next } on { on = 0 } END { exit bad }' \
        "$work/out/runs/$id/scenario.yaml" || fail "run $id starts below the ground"
    done
    ;;

  bad)
    file="$here/bad/$arg.yaml"
    [ -f "$file" ] || fail "no $file"
    expect=$(sed -n '1s/^# expect: //p' "$file")
    [ -n "$expect" ] || fail "$file has no '# expect: LINE:COLUMN: TEXT' first line"
    place="${expect%%: *}"
    text="${expect#*: }"
    set +e
    "$bin" batch "$file" --out "$work/out" 2> "$work/err.txt" > "$work/out.txt"
    status=$?
    set -e
    [ $status -eq 2 ] || { cat "$work/err.txt" >&2; fail "exit $status, expected 2"; }
    one_error_line "$work/err.txt" "^[^:]+:[0-9]+:[0-9]+: error: "
    line=$(cat "$work/err.txt")
    [ "${line%%: error: *}" = "$file:$place" ] || fail "reported at '${line%%: error: *}', expected '$file:$place'"
    grep -qF -- "$text" "$work/err.txt" || fail "the message '$line' does not contain '$text'"
    [ ! -e "$work/out" ] || fail "an output folder was written"
    [ ! -s "$work/out.txt" ] || fail "something was printed on stdout"
    ;;

  bad_shard)
    set +e
    "$bin" batch "$small" --shard "$arg" --out "$work/out" 2> "$work/err.txt" > /dev/null
    status=$?
    set -e
    [ $status -eq 2 ] || fail "--shard $arg: exit $status, expected 2"
    one_error_line "$work/err.txt" "^formation_sim: error: --shard: expected I/N"  # a usage error
    [ ! -e "$work/out" ] || fail "an output folder was written"
    # The same from a Slurm array whose ids do not map onto shards (a list with gaps).
    set +e
    env SLURM_ARRAY_TASK_ID=9 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=3 SLURM_ARRAY_TASK_COUNT=3 \
      "$bin" batch "$small" --out "$work/out" 2> "$work/err.txt" > /dev/null
    status=$?
    set -e
    [ $status -eq 2 ] || fail "SLURM_ARRAY_TASK_ID=9 of 3: exit $status, expected 2"
    one_error_line "$work/err.txt" "^SLURM_ARRAY_TASK_ID:1:1: error: "
    [ ! -e "$work/out" ] || fail "an output folder was written"
    ;;

  concurrent_traces)
    cp "$here/tiny_scenario.yaml" "$work/"
    printf 'name: cb\nscenario: tiny_scenario.yaml\ncontrollers: [bsmc]\nmonte_carlo:\n  runs: 12\n  initial_position_jitter: {normal: 0.1}\n' > "$work/cb.yaml"
    "$bin" batch "$work/cb.yaml" --out "$work/single" --traces --quiet || fail "the single writer failed"
    for round in 1 2 3 4 5 6 7 8; do
      rm -rf "$work/both"
      set +e
      "$bin" batch "$work/cb.yaml" --out "$work/both" --traces --quiet 2> "$work/e1.txt" & p1=$!
      "$bin" batch "$work/cb.yaml" --out "$work/both" --traces --quiet 2> "$work/e2.txt" & p2=$!
      wait $p1; r1=$?
      wait $p2; r2=$?
      set -e
      [ "$r1$r2" = 00 ] || { cat "$work/e1.txt" "$work/e2.txt" >&2; fail "round $round: exits $r1 and $r2, expected 0 and 0"; }
      same "$work/both/runs.csv" "$work/single/runs.csv"
      [ "$(find "$work/both/runs" -mindepth 1 -maxdepth 1 -type d | wc -l)" -eq 12 ] || fail "round $round: expected 12 run folders"
      for id in 0 5 11; do same "$work/both/runs/$id/summary.csv" "$work/single/runs/$id/summary.csv"; done
      left=$(find "$work" -maxdepth 1 -name '.both*' | wc -l)
      [ "$left" -eq 0 ] || { find "$work" -maxdepth 1 -name '.both*' >&2; fail "round $round: $left entries left beside the folder"; }
      [ "$(find "$work/both/.partial" -mindepth 1 -name '.*' | wc -l)" -eq 0 ] || fail "round $round: temporaries left in .partial"
    done
    ;;

  *)
    fail "unknown case"
    ;;
esac
echo "$prog $case_name: ok"

#!/usr/bin/env bash
# ctest driver for `formation_sim tune`.
#
#   tests/tune/tune_test.sh CASE FORMATION_SIM WORK_DIR [ARG]
#
# CASE:
#   optimum     tests/tune/offset.yaml, whose answer is known: BSMC against a constant wind
#               settles at e = (D - c1) / (c2 (gamma + lambda)), least at the ranges' largest c1
#               and c2 (1.5, 3: 0.0333 m); the tune finds them to 1e-3 and that error to 0.5 %,
#               and the start's held-out error is the formula's (0.3 m at c1 0.5, c2 1); one
#               progress line per evaluation, none with --quiet
#   jobs        --jobs 1 and --jobs 2: tuned.yaml, validation.csv and evaluations.csv (but its
#               wall_time column) byte for byte
#   resume      a tune killed (SIGKILL) after 12 evaluations flown, its journal's last line cut
#               short as a kill mid-write leaves it, then run again: it replays the 12 without
#               flying them and ends with the files of an uninterrupted tune; run once more, it
#               replays every evaluation and writes the same files again; another tune into that
#               folder is refused (exit 2) and leaves it alone
#   reload      tuned.yaml runs as a scenario (exit 0) and flies the tuned offset, 0.0333 m
#   no_matplotlib  matplotlib made unimportable (a package of that name that raises ImportError,
#               first on PYTHONPATH): the tune writes its other files, leaves out convergence.png
#               (an old one goes with the old set) and says why in one note
#   budget      --max-steps below the tune's steps: exit 2, one line at search.evaluations, the
#               budget's figures in it, nothing written
#   algorithms  every global (crs2, isres, esch, direct, none) with every local (bobyqa,
#               neldermead, sbplx, none), 40 evaluations of one run: never more than 40 in evaluations.csv,
#               evaluation 1 the start, the best no worse than it; with a local algorithm the
#               known optimum (c1 1.5, c2 3) to 1e-3
#   usage       tune --help (exit 0, every option); no tune file, two tune files, an unknown
#               option, a bad --jobs: exit 2, one `formation_sim: error:` line, nothing written
#   bad NAME    tests/tune/bad/NAME.yaml (its first line: "# expect: LINE:COLUMN: TEXT"):
#               exit 2, exactly one line on stderr, FILE:LINE:COLUMN: error: with TEXT in it,
#               and no output folder
set -euo pipefail

prog=tune_test.sh
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=../support/command_test.sh
. "$here/../support/command_test.sh"  # case_name, bin, work, arg: the arguments
offset="$here/offset.yaml"
same_results() {  # same_results DIR_A DIR_B: the set, evaluations.csv without its wall_time column
  same "$1/tuned.yaml" "$2/tuned.yaml"
  same "$1/validation.csv" "$2/validation.csv"
  sed 's/,[^,]*$//' "$1/evaluations.csv" > "$work/a.csv"
  sed 's/,[^,]*$//' "$2/evaluations.csv" > "$work/b.csv"
  same "$work/a.csv" "$work/b.csv"
}
value() {  # value FILE QUANTITY COLUMN: a field of validation.csv
  awk -F, -v q="$2" -v c="$3" '$1 == q { print $c }' "$1"
}
near() {  # near X Y TOL: |X - Y| <= TOL
  awk -v x="$1" -v y="$2" -v t="$3" 'BEGIN { d = x - y; if (d < 0) d = -d; exit !(d <= t) }'
}

rm -rf "$work"
mkdir -p "$work"

case "$case_name" in
  optimum)
    "$bin" tune "$offset" --out "$work/t" --jobs 2 > "$work/out.txt" 2> "$work/err.txt"
    v="$work/t/validation.csv"
    c1=$(value "$v" gains.position.c1 3); c2=$(value "$v" gains.position.c2 3)
    near "$c1" 1.5 1e-3 || fail "best c1 $c1, expected 1.5 (the range's top)"
    near "$c2" 3 1e-3 || fail "best c2 $c2, expected 3 (the range's top)"
    best=$(value "$v" objective 3); start=$(value "$v" objective 2)
    near "$best" 0.033333 0.00017 || fail "held-out error $best at the best, expected (2 - 1.5) / (3 x 5) = 0.0333 m"
    near "$start" 0.3 0.0015 || fail "held-out error $start at the start, expected (2 - 0.5) / (1 x 5) = 0.3 m"
    [ "$(value "$v" diverged 3)" = 0 ] || fail "diverged pairs at the best"
    evaluations=$(($(wc -l < "$work/t/evaluations.csv") - 1))
    [ "$evaluations" -eq 40 ] || fail "$evaluations evaluations in evaluations.csv, expected 40 (search.evaluations)"
    head -1 "$work/t/evaluations.csv" | grep -qx 'evaluation,phase,gains.position.c1,gains.position.c2,objective,rmse_settled_mean,rmse_settled_median,rmse_settled_p95,rmse_settled_max,pairs,diverged,saturated_fraction,feasible,wall_time' \
      || fail "evaluations.csv's header: $(head -1 "$work/t/evaluations.csv")"
    [ "$(sed -n 2p "$work/t/evaluations.csv" | cut -d, -f2-4)" = "start,0.5,1" ] || fail "evaluation 1 is not the scenario's own values"
    # The budget before anything flies, then one progress line per evaluation with the best so far.
    head -1 "$work/err.txt" | grep -q '^formation_sim: tune tune_offset: bsmc of 2 parameter(s), 40 evaluations x 3 runs x 800 steps x 1 UAV(s), then 2 x 4 validation runs' \
      || fail "no budget line first: $(head -1 "$work/err.txt")"
    [ "$(grep -c '^formation_sim: tune tune_offset: [0-9]*/40 (\(start\|global\|local\)): objective .*; best .* (evaluation [0-9]*)$' "$work/err.txt")" -eq 40 ] \
      || { cat "$work/err.txt" >&2; fail "expected 40 progress lines"; }
    grep -q '^  gains.position.c1: 1.5' "$work/out.txt" || fail "stdout does not give the best c1"
    [ -s "$work/t/convergence.png" ] || [ -n "$(grep 'convergence.png not drawn' "$work/err.txt")" ] || fail "no convergence.png and no note"
    "$bin" tune "$offset" --out "$work/q" --jobs 2 --quiet > "$work/qout.txt" 2> "$work/qerr.txt"
    [ ! -s "$work/qout.txt" ] && [ ! -s "$work/qerr.txt" ] || fail "--quiet printed something"
    same_results "$work/t" "$work/q"
    ;;

  jobs)
    "$bin" tune "$offset" --out "$work/j1" --jobs 1 --quiet
    "$bin" tune "$offset" --out "$work/j2" --jobs 2 --quiet
    same_results "$work/j1" "$work/j2"
    ;;

  resume)
    "$bin" tune "$offset" --out "$work/whole" --jobs 2 --quiet
    set +e
    FORMATION_TUNE_KILL_AFTER=12 "$bin" tune "$offset" --out "$work/t" --jobs 2 --quiet
    status=$?
    set -e
    [ $status -eq 137 ] || fail "the killed tune exited $status, expected 137 (SIGKILL)"
    [ ! -e "$work/t/tuned.yaml" ] || fail "a killed tune wrote tuned.yaml"
    rows=$(wc -l < "$work/t/.partial/evaluations.csv")
    [ "$rows" -eq 12 ] || fail "the journal holds $rows rows, expected 12"
    printf '13,global,0.9' >> "$work/t/.partial/evaluations.csv"  # a row cut short by the kill
    "$bin" tune "$offset" --out "$work/t" --jobs 1 > /dev/null 2> "$work/err.txt"
    grep -q '^formation_sim: replayed 12 evaluations' "$work/err.txt" || { cat "$work/err.txt" >&2; fail "did not replay 12 evaluations"; }
    [ "$(grep -c '\[replayed\]$' "$work/err.txt")" -eq 12 ] || fail "expected 12 replayed progress lines"
    same_results "$work/whole" "$work/t"
    "$bin" tune "$offset" --out "$work/t" --jobs 2 > /dev/null 2> "$work/err2.txt"
    grep -q '^formation_sim: replayed 40 evaluations' "$work/err2.txt" || fail "a finished tune run again did not replay its 40 evaluations"
    same_results "$work/whole" "$work/t"
    sed 's/evaluations: 40/evaluations: 30/' "$offset" > "$here/.other_$$.yaml"
    set +e
    "$bin" tune "$here/.other_$$.yaml" --out "$work/t" --quiet 2> "$work/err3.txt"
    status=$?
    set -e
    rm -f "$here/.other_$$.yaml"
    [ $status -eq 2 ] || fail "another tune into the folder exited $status, expected 2"
    one_error_line "$work/err3.txt" "tune.hash:1:1: error: the folder holds the evaluations of another tune"
    same_results "$work/whole" "$work/t"
    ;;

  reload)
    "$bin" tune "$offset" --out "$work/t" --jobs 2 --quiet
    "$bin" "$work/t/tuned.yaml" --out "$work/run" --quiet
    rmse=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "rmse_settled") c = i } NR == 2 { print $c }' "$work/run/summary.csv")
    near "$rmse" 0.033333 0.00017 || fail "tuned.yaml flies $rmse m, expected 0.0333 m"
    grep -q '^controllers: \[bsmc\]' "$work/run/scenario.yaml" || fail "tuned.yaml does not fly the tuned controller alone"
    ;;

  no_matplotlib)
    "$bin" tune "$offset" --out "$work/t" --jobs 2 --quiet
    [ -s "$work/t/convergence.png" ] || { echo "$prog $case_name: no matplotlib here: skipped" >&2; exit 77; }
    mkdir -p "$work/shadow/matplotlib"
    echo 'raise ImportError("matplotlib made unimportable by tune_test.sh")' > "$work/shadow/matplotlib/__init__.py"
    PYTHONPATH="$work/shadow" "$bin" tune "$offset" --out "$work/t" --jobs 2 > /dev/null 2> "$work/err.txt"
    grep -qx 'formation_sim: note: convergence.png not drawn: matplotlib is missing (Debian: apt-get install python3-matplotlib)' "$work/err.txt" \
      || { cat "$work/err.txt" >&2; fail "no note that matplotlib is missing"; }
    [ ! -e "$work/t/convergence.png" ] || fail "the old convergence.png is still in the new set"
    for f in tuned.yaml evaluations.csv validation.csv; do [ -s "$work/t/$f" ] || fail "no $f"; done
    ;;

  budget)
    set +e
    "$bin" tune "$offset" --out "$work/t" --max-steps 100000 2> "$work/err.txt" > "$work/out.txt"
    status=$?
    set -e
    [ $status -eq 2 ] || fail "exit $status, expected 2"
    one_error_line "$work/err.txt" "^$offset:16:52: error: search.evaluations: the tune takes 1.02e\+05 steps \(40 evaluations x 3 runs \+ 2 x 4 validation runs, each 800 steps x 1 UAV\(s\)\), above the budget of 100000 steps"
    [ ! -e "$work/t" ] || fail "an output folder was written"
    ;;

  algorithms)
    for g in crs2 isres esch direct none; do
      for l in bobyqa neldermead sbplx none; do
        sed -e "s/^search: .*/search: {global: $g, local: $l, evaluations: 40}/" -e "s|^scenario: .*|scenario: $here/offset_scenario.yaml|" \
          -e "s/^  runs: 3/  runs: 1/" -e "s/^validation: .*/validation: {runs: 1, seed: 2}/" "$offset" > "$work/alg.yaml"
        "$bin" tune "$work/alg.yaml" --out "$work/t" --jobs 2 --quiet || fail "$g/$l: exit $?"
        n=$(($(wc -l < "$work/t/evaluations.csv") - 1))
        [ "$n" -ge 1 ] && [ "$n" -le 40 ] || fail "$g/$l: $n evaluations, expected 1 to 40"
        [ "$(sed -n 2p "$work/t/evaluations.csv" | cut -d, -f2)" = start ] || fail "$g/$l: evaluation 1 is not the start"
        v="$work/t/validation.csv"
        awk -v a="$(value "$v" objective 3)" -v b="$(value "$v" objective 2)" 'BEGIN { exit !(a <= b) }' \
          || fail "$g/$l: the best is worse than the start on the held-out draws"
        if [ "$l" != none ]; then
          near "$(value "$v" gains.position.c1 3)" 1.5 1e-3 && near "$(value "$v" gains.position.c2 3)" 3 1e-3 \
            || fail "$g/$l: best c1 $(value "$v" gains.position.c1 3), c2 $(value "$v" gains.position.c2 3), expected 1.5 and 3"
        fi
        rm -rf "$work/t"
      done
    done
    ;;

  usage)
    "$bin" tune --help > "$work/help.txt"
    for opt in --out --jobs --quiet --max-steps; do
      grep -q -- "$opt" "$work/help.txt" || fail "tune --help does not mention $opt"
    done
    "$bin" --help | grep -q '^  formation_sim tune TUNE.yaml' || fail "formation_sim --help does not show the tune command"
    for args in "" "$offset $offset" "$offset --frobnicate" "$offset --jobs 0"; do
      set +e
      # shellcheck disable=SC2086  # the arguments split on purpose
      "$bin" tune $args --out "$work/out" > /dev/null 2> "$work/err.txt"
      status=$?
      set -e
      [ $status -eq 2 ] || fail "tune $args: exit $status, expected 2"
      one_error_line "$work/err.txt" "^formation_sim: error: "
      [ ! -e "$work/out" ] || fail "tune $args wrote an output folder"
    done
    ;;

  bad)
    bad_input tune
    ;;

  *)
    fail "unknown case '$case_name'"
    ;;
esac
echo "$prog $case_name: PASS"

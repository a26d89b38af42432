#!/usr/bin/env bash
# The command-line tests of formation_sim (INTERFACES.md "Command line", "Output files"),
# one CASE per ctest test (tests/cli/CMakeLists.txt registers them):
#
#   cli_tests.sh --sim FORMATION_SIM --compare COMPARE_SUMMARY --work DIR CASE [ARG...]
#
# Every case runs in its own scratch folder DIR (emptied first, removed when the case passes,
# kept for a look when it fails). Exit 0 pass, 1 fail, 77 skipped.
#
# Test files describe themselves in leading comments:
#   # expect: LINE:COLUMN TEXT   the one stderr line is FILE:LINE:COLUMN: error: ... TEXT ...
#   # expect: usage TEXT         the one stderr line is formation_sim: error: ... TEXT ... (bad/:
#                                an error in an argument such as --controllers or --set)
#                                (warn/: a FILE:LINE:COLUMN: warning: line containing TEXT)
#   # args: ...                  extra command-line arguments
#   # file: NAME                 the FILE part of the message, when not the scenario's path
#   # status: N                  the expected exit status (warn/)
#   # expect-rows: controllers=C uavs=U samples=S   (scenarios/)
#   # diverges: CONTROLLER/UAV ...                   (diverge/)
set -u -o pipefail
export LC_ALL=C

SIM="" COMPARE="" WORK=""
CLI_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
while [[ $# -gt 0 ]]; do
  case "$1" in
    --sim) SIM=$2; shift 2 ;;
    --compare) COMPARE=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    *) break ;;
  esac
done
[[ -n $SIM && -n $WORK && $# -ge 1 ]] || { echo "usage: $0 --sim BIN [--compare BIN] --work DIR CASE [ARG...]" >&2; exit 2; }
CASE=$1
shift

rm -rf "$WORK" && mkdir -p "$WORK/cwd" || exit 1
WORK=$(cd "$WORK" && pwd)
# The program runs in $WORK/cwd: make the paths given relative to here absolute.
absolute() { if [[ $1 != /* && ($1 == */* || -e $1) ]]; then echo "$PWD/$1"; else echo "$1"; fi; }
SIM=$(absolute "$SIM")
[[ -z $COMPARE ]] || COMPARE=$(absolute "$COMPARE")
ARGS=()
for a in "$@"; do ARGS+=("$(absolute "$a")"); done
set -- "${ARGS[@]}"

# The headers of INTERFACES.md, exactly.
declare -A HEADER=(
  [errors.csv]="controller,uav,t,ex,ey,ez,norm"
  [disturbance.csv]="controller,uav,t,dx,dy,dz,dhat_x,dhat_y,dhat_z"
  [states.csv]="controller,uav,t,x,y,z,vx,vy,vz,phi,theta,psi,x_ref,y_ref,z_ref,psi_ref,ft,tau_phi,tau_theta,tau_psi"
  [summary.csv]="controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_separation"
  [phases.csv]="controller,uav,phase,kind,start,end,samples,rmse,mean,max"
  [separation.csv]="controller,uav_a,uav_b,t,distance"
  [downwash.csv]="controller,uav,time_in_wake,peak_force"
  [clearance.csv]="controller,uav,box,min_clearance,t_min"
  [safety.csv]="controller,uav,active_time,max_correction,infeasible_steps"
  [network.csv]="controller,uav,link,sent,received,lost,mean_age,max_age"
  [formation.csv]="controller,uav,shape_rmse,shape_max,lost_at,reassigned_at"
)
OUTPUTS="errors.csv disturbance.csv states.csv summary.csv phases.csv scenario.yaml"
TRACES="errors.csv disturbance.csv states.csv"

# ---- helpers -------------------------------------------------------------------------------

FAILURES=0
fail() {
  echo "FAIL [$CASE]: $*" >&2
  FAILURES=$((FAILURES + 1))
}
finish() {
  if [[ $FAILURES -gt 0 ]]; then
    echo "$FAILURES check(s) failed; the scratch folder is kept: $WORK" >&2
    exit 1
  fi
  rm -rf "$WORK"
  echo "PASS [$CASE]"
  exit 0
}
skip() {
  echo "SKIPPED [$CASE]: $*"
  rm -rf "$WORK"
  exit 77
}

# run ARG...: runs formation_sim in $WORK/cwd; sets RC, OUT (stdout file), ERR (stderr file).
RUNS=0
run() {
  RUNS=$((RUNS + 1))
  OUT=$WORK/stdout.$RUNS ERR=$WORK/stderr.$RUNS
  (cd "$WORK/cwd" && "$SIM" "$@") >"$OUT" 2>"$ERR"
  RC=$?
}
show_run() { echo "  stdout: $(head -c 2000 "$OUT")" >&2; echo "  stderr: $(head -c 2000 "$ERR")" >&2; }

expect_status() {
  if [[ $RC -ne $1 ]]; then
    fail "exit status $RC, expected $1"
    show_run
  fi
}
expect_empty_stdout() { [[ ! -s $OUT ]] || fail "stdout is not empty: $(head -c 300 "$OUT")"; }
expect_empty_stderr() { [[ ! -s $ERR ]] || fail "stderr is not empty: $(head -c 300 "$ERR")"; }
# expect_one_stderr_line PREFIX TEXT: stderr is exactly one line, starting with PREFIX
# (taken literally) and containing TEXT (literally).
expect_one_stderr_line() {
  local n line
  n=$(wc -l <"$ERR")
  line=$(head -n 1 "$ERR")
  if [[ $n -ne 1 || $(wc -c <"$ERR") -ne $((${#line} + 1)) ]]; then
    fail "stderr has $n line(s), expected exactly one:"
    sed 's/^/    /' "$ERR" >&2
  fi
  [[ $line == "$1"* ]] || fail "stderr line does not start with '$1': $line"
  [[ $line == *"$2"* ]] || fail "stderr line does not contain '$2': $line"
}
# The working directory is untouched: no results/ folder, no output files, nothing.
expect_nothing_written() {
  local left
  left=$(cd "$WORK/cwd" && find . -mindepth 1 | head -n 5)
  [[ -z $left ]] || fail "files were written: $left"
}
# expect_outputs DIR [EXTRA]: the six output files (and EXTRA, e.g. separation.csv) and
# nothing else, no temporaries, exact headers.
expect_outputs() {
  local dir=$1 f listing expected
  [[ -d $dir ]] || { fail "no output folder $dir"; return; }
  for f in $OUTPUTS ${2:-}; do [[ -f $dir/$f ]] || fail "missing $dir/$f"; done
  listing=$(cd "$dir" && ls -A | sort | tr '\n' ' ')
  expected=$(printf '%s\n' $OUTPUTS ${2:-} | sort | tr '\n' ' ')
  [[ $listing == "$expected" ]] ||
    fail "the output folder holds [$listing], expected exactly [$expected]"
  for f in "${!HEADER[@]}"; do
    [[ -f $dir/$f ]] || continue
    [[ $(head -n 1 "$dir/$f") == "${HEADER[$f]}" ]] ||
      fail "$f header is '$(head -n 1 "$dir/$f")', expected '${HEADER[$f]}'"
  done
}
# scene_files FILE: the output files a scenario adds by its keys: clearance.csv when it has a
# scene (its boxes).
scene_files() { if grep -q '^scene:' "$1"; then echo clearance.csv; fi; }
# network_files FILE: the output files a scenario adds by network, formation.coupling or faults
# (network.csv and formation.csv), once the runner writes them (their headers are in HEADER).
network_files() {
  [[ -n ${HEADER[network.csv]:-} ]] || return 0
  if grep -qE '^(network|faults):|^  coupling:' "$1"; then echo network.csv formation.csv; fi
}
# yaml_value FILE KEY: the value of a top-level `KEY: value` line.
yaml_value() { sed -n "s/^$2: *//p" "$1" | head -n 1; }
# header_value FILE KEY: the text after `# KEY: ` in the file's comments.
header_value() { sed -n "s/^# $2: //p" "$1" | head -n 1; }
data_rows() { echo $(($(wc -l <"$1") - 1)); }

# check_trace FILE OUTPUT_DT DURATION SAMPLES PAIRS [DIVERGED]: every row has the header's number
# of cells, all numeric; the rows are grouped by controller and UAV in the order of PAIRS
# ("CTRL,UAV ..."); per pair the samples are t = 0, output_dt, ... (< duration), SAMPLES of them
# (or, for a pair listed in DIVERGED as CTRL,UAV=T, ending within one output_dt before T).
check_trace() {
  local problems
  [[ -n $2 && -n $3 ]] || { fail "$(basename "$1"): no output_dt or duration in the echoed scenario.yaml to check the times"; return; }
  problems=$(awk -F, -v odt="$2" -v T="$3" -v S="$4" -v pairs="$5" -v div="${6:-}" '
    BEGIN { num = "^-?[0-9]+(\\.[0-9]+)?([eE][-+]?[0-9]+)?$"
            n = split(div, d, " "); for (i = 1; i <= n; i++) { split(d[i], kv, "="); dat[kv[1]] = kv[2] } }
    NR == 1 { nf = NF; next }
    {
      if (NF != nf) { print "line " NR ": " NF " cells, the header has " nf; exit }
      for (i = 3; i <= NF; i++) if ($i !~ num) { print "line " NR ": cell " i " is not a finite number: " $i; exit }
      key = $1 "," $2
      if (!(key in count)) { order[++keys] = key; count[key] = 0 }
      expect_t = count[key] * odt
      if ($3 - expect_t > 1e-9 * (1 + expect_t) || expect_t - $3 > 1e-9 * (1 + expect_t)) {
        print "line " NR ": " key " sample " count[key] " at t = " $3 ", expected " expect_t; exit }
      count[key]++; last[key] = $3
    }
    END {
      got = ""; for (k = 1; k <= keys; k++) got = got (k > 1 ? " " : "") order[k]
      want = ""; n = split(pairs, p, " ")
      for (k = 1; k <= n; k++) if (!(p[k] in dat) || dat[p[k]] > 0) want = want (want != "" ? " " : "") p[k]
      if (got != want) print "the rows are for [" got "], expected [" want "] in that order"
      for (k = 1; k <= keys; k++) {
        key = order[k]
        if (key in dat) {
          if (!(last[key] < dat[key] && last[key] >= dat[key] - odt - 1e-9))
            print key ": diverged at " dat[key] " but the trace ends at t = " last[key]
        } else {
          if (count[key] != S) print key ": " count[key] " samples, expected " S
          if (last[key] >= T) print key ": a sample at t = " last[key] " >= duration " T
        }
      }
    }' "$1")
  [[ -z $problems ]] || fail "$(basename "$1"): $problems"
}

# ---- the cases -----------------------------------------------------------------------------

# An input error in a test file of tests/cli/bad/: exit 2, one FILE:LINE:COLUMN: error: line,
# nothing on stdout, nothing written (the default output folder results/<name>/ included).
case_bad() {
  local file=$1 expect place text where args
  expect=$(header_value "$file" expect)
  [[ -n $expect ]] || { fail "$file has no '# expect: LINE:COLUMN TEXT' line"; return; }
  place=${expect%% *} text=${expect#* }
  where=$(header_value "$file" file)
  where=${where:-$file}
  args=$(header_value "$file" args)
  # shellcheck disable=SC2086 # args are words
  run "$file" $args
  expect_status 2
  expect_empty_stdout
  if [[ $place == usage ]]; then  # an error in an argument: no place in a file
    expect_one_stderr_line "formation_sim: error: " "$text"
  else
    expect_one_stderr_line "$where:$place: error: " "$text"
  fi
  expect_nothing_written
}

# An input error that is not in the file's content: exit 2, one line, nothing written.
case_file() {
  local kind=$1 path
  case "$kind" in
    missing)
      path=$WORK/no_such_scenario.yaml
      run "$path"; expect_one_stderr_line "$path:1:1: error: " "no such file" ;;
    directory)
      path=$WORK/a_folder.yaml; mkdir "$path"
      run "$path"; expect_one_stderr_line "$path:1:1: error: " "is a directory" ;;
    empty)
      path=$WORK/empty.yaml; : >"$path"
      run "$path"; expect_one_stderr_line "$path:1:1: error: " "the file is empty" ;;
    blank)
      path=$WORK/blank.yaml; printf '  \n\n\t\n' >"$path"
      run "$path"; expect_one_stderr_line "$path:1:1: error: " "the file is empty" ;;
    comments_only)
      path=$WORK/comments.yaml; printf '# a scenario\n# to be written\n' >"$path"
      run "$path"; expect_one_stderr_line "$path:1:1: error: " "the file is empty" ;;
    unreadable)
      [[ $(id -u) -ne 0 ]] || skip "running as root, where chmod 000 does not stop reading"
      path=$WORK/unreadable.yaml; cp "$2" "$path"; chmod 000 "$path"
      run "$path"; chmod 644 "$path"
      expect_one_stderr_line "$path:1:1: error: " "cannot open the scenario file" ;;
    no_argument)
      run; expect_one_stderr_line "formation_sim: error: " "no scenario file given" ;;
    unknown_option)
      run "$2" --frobnicate; expect_one_stderr_line "formation_sim: error: " "unknown option '--frobnicate'" ;;
    option_without_value)
      run "$2" --out; expect_one_stderr_line "formation_sim: error: " "--out needs a value" ;;
    bad_threads)
      run "$2" --threads 0; expect_one_stderr_line "formation_sim: error: " "--threads" ;;
    two_scenarios)
      run "$2" "$2"; expect_one_stderr_line "formation_sim: error: " "more than one scenario file" ;;
    bad_format)
      run "$2" --format xml; expect_one_stderr_line "formation_sim: error: " "--format: expected csv or npy, got 'xml'" ;;
    format_without_value)
      run "$2" --format; expect_one_stderr_line "formation_sim: error: " "--format needs a value" ;;
    *) fail "unknown file case '$kind'"; return ;;
  esac
  expect_status 2
  expect_empty_stdout
  expect_nothing_written
}

case_help() {
  local help names opt opts=() accepted test_controllers=("$@")  # a test build's controllers
  run --help
  expect_status 0
  expect_empty_stderr
  help=$OUT
  grep -q "formation_sim SCENARIO.yaml" "$help" || fail "--help shows no usage line"
  for opt in --out --controllers --quiet --help --version; do
    grep -q -- "$opt" "$help" || fail "--help does not mention $opt"
  done
  # Every controller of the registry (the list the program refuses an unknown name with) is in
  # the --controllers line.
  run "$CLI_DIR/scenarios/spiral_step.yaml" --controllers no_such_controller
  names=$(sed -n "s/.*expected one of: //p" "$ERR" | tr -d ',')
  [[ $(wc -w <<<"$names") -eq $((6 + ${#test_controllers[@]})) ]] ||
    fail "the registry's controllers: '$names', expected the library's 6 and [${test_controllers[*]}]"
  for c in "${test_controllers[@]}"; do
    [[ " $names " == *" $c "* ]] || fail "the registry's controllers '$names' do not end with the test build's $c"
  done
  for c in $names; do
    grep -q -- "--controllers LIST .*[ ,]$c\(,\|$\)" "$help" || fail "--help's --controllers line does not list $c"
  done
  # Every option the parser accepts (its table's spellings, and each one the handler compares a
  # name with) is in the synopsis and in the option list, and every option of the list is
  # accepted (not "unknown option").
  accepted=$({ grep -oE '(a|name) == "-[-a-z]*"' "$CLI_DIR/../../src/cli.cpp" | sed -E 's/^(a|name) == "//; s/"$//'
               grep -oE '^ *\{"-[-a-z]*", "(-[a-z]+)?"' "$CLI_DIR/../../src/cli.cpp" | grep -oE '"-[-a-z]+"' | tr -d '"'
             } | sort -u)
  [[ -n $accepted ]] || fail "no options found in src/cli.cpp"
  for opt in $accepted; do
    grep -Eq -- "^  $opt[ ,]|^  --[a-z-]+, $opt( |$)" "$help" || fail "--help's option list does not describe $opt"
    [[ $opt == --help || $opt == --version || $opt == -h || $opt == -q ]] && continue
    sed -n '/^usage:/,/^$/p' "$help" | grep -q -- "\[$opt[] ]" || fail "--help's synopsis does not show $opt"
  done
  mapfile -t opts < <(sed -n 's/^  \(--[a-z-]*\).*/\1/p' "$help")
  [[ ${#opts[@]} -ge 12 ]] || fail "--help lists ${#opts[@]} options"
  for opt in "${opts[@]}"; do
    run "$opt"
    ! grep -q "unknown option" "$ERR" || fail "--help lists $opt, which is refused as unknown"
  done
  run --no-such-option
  expect_status 2
  expect_one_stderr_line "formation_sim: error: " "unknown option '--no-such-option' (see --help)"
  rm -rf "$WORK/cwd/results"
  expect_nothing_written
}

# --set KEY=VALUE: any scenario key by its dotted path, the value parsed as YAML and checked as
# the file's own key; repeatable (the last of a key wins); the echo has the values and reloads
# to the same run; the folder follows the name; an error names the --set argument.
case_set() {
  local file=$1 out=$WORK/out f
  # The run with overrides is the run of the file edited the same way.
  sed -e 's/^name: .*/name: c1_5/' -e 's/^duration: .*/duration: 2.0/' "$file" >"$WORK/edited.yaml"
  printf 'gains:\n  position: {lambda: 3, gamma: 2, c1: 5, c2: 2, epsilon: 0.05}\n' >>"$WORK/edited.yaml"
  run "$WORK/edited.yaml" --out "$WORK/edited" --quiet
  expect_status 0
  run "$file" --set gains.position.c1=7 --set name=c1_5 --set duration=2 --set gains.position.c1=5 --quiet
  expect_status 0
  expect_empty_stderr
  out=$WORK/cwd/results/c1_5
  expect_outputs "$out"
  for f in $TRACES summary.csv phases.csv; do
    cmp -s "$out/$f" "$WORK/edited/$f" || fail "--set: $f differs from the run of the edited file"
  done
  [[ $(yaml_value "$out/scenario.yaml" name) == c1_5 ]] || fail "the echo's name is $(yaml_value "$out/scenario.yaml" name)"
  grep -q '^  position: {.*c1: 5\.0,' "$out/scenario.yaml" || fail "the echo does not have gains.position.c1 = 5"
  grep -q '^duration: 2\.0$' "$out/scenario.yaml" || fail "the echo does not have duration 2"
  run "$out/scenario.yaml" --out "$WORK/again" --quiet
  expect_status 0
  for f in $TRACES summary.csv phases.csv scenario.yaml; do
    cmp -s "$out/$f" "$WORK/again/$f" || fail "the echo of the --set run reloads to another run ($f)"
  done
  # A list by its key, a mapping, a string: values are YAML.
  run "$file" --set 'formation.offsets=[[2, 0, 0], [0, 0, 2], [0, 0, -2.5]]' --set 'gains.smc={lambda: 2}' \
    --set 'description=a b' --out "$WORK/yaml" --quiet --controllers smc
  expect_status 0
  grep -A3 '^  offsets:$' "$WORK/yaml/scenario.yaml" | tail -n 1 | grep -qx -- '    - \[0\.0, 0\.0, -2\.5\]' ||
    fail "the echo does not have the offsets set"
  grep -q '^  smc: {lambda: 2\.0,' "$WORK/yaml/scenario.yaml" || fail "the echo does not have gains.smc.lambda = 2"
  # Errors: one line naming the argument, exit 2, nothing written.
  rm -rf "$WORK/cwd/results"
  local -a cases=(
    "gains.position.c1=abc|--set gains.position.c1=abc: gains.position.c1: expected a number, got 'abc'"
    "gains.position.c1=-1|--set gains.position.c1=-1: gains.position.c1: expected a number > 0, got -1"
    "gains.position.c9=5|--set gains.position.c9=5: unknown key 'gains.position.c9' (did you mean 'c1'?)"
    "gains.position.c1|--set gains.position.c1: expected KEY=VALUE"
    "gains..c1=5|--set gains..c1=5: 'gains..c1' is not a dotted scenario key"
    "gains.position.c1=|--set gains.position.c1=: gains.position.c1: expected a value after '='"
    "gains.position.c1=[1|--set gains.position.c1=[1: the value is not YAML: "
    "formation.offsets.x=1|--set formation.offsets.x=1: 'formation.offsets' is a list in the scenario, not a mapping"
    "formation.offsets=[[1, 0, 0]]|--set formation.offsets=[[1, 0, 0]]: formation.initial_positions: 3 positions for 1 offsets"
  )
  local c
  for c in "${cases[@]}"; do
    run "$file" --set "${c%%|*}"
    expect_status 2
    expect_empty_stdout
    expect_one_stderr_line "formation_sim: error: " "${c#*|}"
  done
  run "$file" --set
  expect_one_stderr_line "formation_sim: error: " "--set needs a value"
  # The file's own errors stay the file's: reported at their place, before any override.
  printf 'name: broken\nduration: -1\n' >"$WORK/broken.yaml"
  run "$WORK/broken.yaml" --set duration=2
  expect_status 2
  expect_one_stderr_line "$WORK/broken.yaml:2:11: error: " "duration"
  expect_nothing_written
}

# The notes of what the steps counted: one line per controller (the counts over its UAVs),
# each UAV's lines with --verbose, none with --quiet.
case_notes() {
  local file=$1 c v
  run "$file" --out "$WORK/out" --verbose
  v=$ERR
  run "$file" --out "$WORK/out"
  c=$ERR
  grep -q '^formation_sim: note: .* UAV [0-9]*: ' "$v" || fail "--verbose gave no note for a UAV"
  [[ $(grep -c '^formation_sim: note: ' "$v") -gt $(grep -c '^formation_sim: note: ' "$c") ]] ||
    fail "--verbose gave no more notes than the default"
  local controller sum_tilt sum_rotor line
  for controller in $(grep -o '^formation_sim: note: [a-z_]* UAV' "$v" | awk '{print $3}' | sort -u); do
    [[ $(grep -c "^formation_sim: note: $controller, " "$c") -eq 1 ]] || fail "not one note line for $controller"
    line=$(grep "^formation_sim: note: $controller, " "$c")
    sum_tilt=$(sed -n "s/^formation_sim: note: $controller UAV [0-9]*: \([0-9]*\) steps with the commanded tilt.*/\1/p" "$v" | awk '{s += $1} END {print s + 0}')
    sum_rotor=$(sed -n "s/^formation_sim: note: $controller UAV [0-9]*: .*, \([0-9]*\) with a saturated rotor.*/\1/p" "$v" | awk '{s += $1} END {print s + 0}')
    if [[ $sum_tilt -gt 0 ]]; then
      grep -q "[ ,]$sum_tilt\( steps (of dt)\)\? with the tilt limited (vehicle.max_tilt)" <<<"$line" ||
        fail "$controller: the note does not give the $sum_tilt tilt-limited steps of its UAVs: $line"
    fi
    if [[ $sum_rotor -gt 0 ]]; then
      grep -q "[ ,]$sum_rotor\( steps (of dt)\)\? with a rotor saturated in a substep (plant.rotors)" <<<"$line" ||
        fail "$controller: the note does not give the $sum_rotor steps with a saturated rotor: $line"
    fi
  done
  [[ $(grep -c '^formation_sim: note: ' "$c") -le 6 ]] || fail "more than one note per controller"
  run "$file" --out "$WORK/out" --quiet
  ! grep -q '^formation_sim: note: ' "$ERR" || fail "--quiet printed notes"
}

case_version() {
  run --version
  expect_status 0
  expect_empty_stderr
  grep -Eqx "formation_sim [0-9]+\.[0-9]+\.[0-9]+" "$OUT" || fail "--version printed '$(cat "$OUT")'"
  expect_nothing_written
}

# A small valid scenario of tests/cli/scenarios/: exit 0, nothing on stderr, the five files
# with the contract's headers, controllers x UAVs x samples rows, the summary table on stdout.
case_e2e() {
  local file=$1 rows c u s out odt dur
  rows=$(header_value "$file" expect-rows)
  [[ $rows =~ controllers=([0-9]+)\ uavs=([0-9]+)\ samples=([0-9]+) ]] ||
    { fail "$file has no '# expect-rows: controllers=C uavs=U samples=S' line"; return; }
  c=${BASH_REMATCH[1]} u=${BASH_REMATCH[2]} s=${BASH_REMATCH[3]}
  out=$WORK/out
  run "$file" --out "$out"
  expect_status 0
  expect_empty_stderr
  expect_outputs "$out" "$(scene_files "$file")"
  [[ -f $out/summary.csv && -f $out/errors.csv ]] || return
  odt=$(yaml_value "$out/scenario.yaml" output_dt 2>/dev/null) dur=$(yaml_value "$out/scenario.yaml" duration 2>/dev/null)
  for f in $TRACES; do
    [[ $(data_rows "$out/$f") -eq $((c * u * s)) ]] ||
      fail "$f has $(data_rows "$out/$f") rows, expected $c controllers x $u UAVs x $s samples = $((c * u * s))"
    check_trace "$out/$f" "$odt" "$dur" "$s" "$(tail -n +2 "$out/summary.csv" | cut -d, -f1,2 | tr '\n' ' ')"
  done
  # summary.csv: one row per controller and UAV, all finished, dhat only where an estimator is.
  local problems
  problems=$(awk -F, -v n=$((c * u)) '
    NR == 1 { next }
    NF != 8 { print "line " NR ": " NF " cells"; next }
    $7 != "" { print "line " NR ": diverged_at is filled: " $7 }
    $3 == "" || $4 == "" || $5 == "" { print "line " NR ": an rmse cell is empty" }
    ($1 == "rbf_bsmc") != ($6 != "") { print "line " NR ": dhat_rmse_settled is \"" $6 "\" for " $1 }
    (u > 1) != ($8 != "") { print "line " NR ": min_separation is \"" $8 "\" with " u " UAV(s)" }
    $8 != "" && !($8 > 0) { print "line " NR ": min_separation " $8 " is not positive" }
    END { if (NR - 1 != n) print NR - 1 " rows, expected " n }' u="$u" "$out/summary.csv")
  [[ -z $problems ]] || fail "summary.csv: $problems"
  # min_separation: per controller, the smallest value belongs to a pair, so it appears twice.
  if [[ $u -gt 1 ]]; then
    problems=$(awk -F, 'NR > 1 { if (!($1 in m) || $8 + 0 < m[$1]) { m[$1] = $8 + 0 } v[NR] = $8 + 0; c[NR] = $1 }
      END { for (i in v) if (v[i] == m[c[i]]) k[c[i]]++; for (x in m) if (k[x] < 2) print x }' "$out/summary.csv")
    [[ -z $problems ]] || fail "summary.csv: the smallest min_separation of [$problems] is not shared by a pair"
  fi
  # phases.csv: every controller and UAV has the same phases, which tile [0, duration) and
  # hold every sample once.
  problems=$(awk -F, -v n=$((c * u)) -v s="$s" -v T="$dur" '
    NR == 1 { next }
    { key = $1 "," $2; if (!(key in last)) { keys++; last[key] = 0; if ($5 != 0) print key ": starts at " $5 } }
    $5 != last[key] { print key " " $3 ": starts at " $5 ", the previous phase ended at " last[key] }
    { last[key] = $6; total[key] += $7 }
    END { if (keys != n) print keys " controller/UAV pairs, expected " n
          for (k in last) { if (last[k] != T) print k ": ends at " last[k] ", not " T
                            if (total[k] != s) print k ": " total[k] " samples, expected " s } }' "$out/phases.csv")
  [[ -z $problems ]] || fail "phases.csv: $problems"
  # The table on stdout: the summary's columns, one row per controller and UAV, in its order.
  for col in rmse rmse_settled max_settled dhat_rmse_settled diverged_at min_separation; do
    grep -Eq "(^| )$col(\[|\s|$)" "$OUT" || fail "the summary table has no column $col"
  done
  local table expected
  table=$(grep -E '^(rbf_bsmc|bsmc|smc|mpc) +[0-9]+ ' "$OUT" | awk '{print $1 "," $2}')
  expected=$(tail -n +2 "$out/summary.csv" | cut -d, -f1,2)
  [[ $table == "$expected" ]] || fail "the summary table's rows [$(echo $table)] are not summary.csv's [$(echo $expected)]"
}

# --separation adds separation.csv: every pair of UAVs of a controller at every sample, whose
# smallest distance per UAV is summary.csv's min_separation.
case_separation() {
  local file=$1 out=$WORK/out problems
  run "$file" --out "$out" --quiet --separation
  expect_status 0
  expect_outputs "$out" "separation.csv $(scene_files "$file")"
  [[ -f $out/separation.csv ]] || return
  problems=$(awk -F, '
    FNR == 1 { next }
    FILENAME ~ /separation/ { pairs[$1 "," $2 "," $3]++; for (k = 2; k <= 3; k++) { key = $1 "," $k
                              if (!(key in m) || $5 + 0 < m[key]) m[key] = $5 + 0 } ; next }
    { u[$1]++; want[$1 "," $2] = $8 }
    END { for (k in want) if (!(k in m) || (m[k] - want[k]) ^ 2 > (1e-9 * want[k]) ^ 2)
            print k ": separation.csv gives " m[k] ", summary.csv " want[k]
          for (c in u) { n = 0; for (p in pairs) if (index(p, c ",") == 1) n++
                         if (n != u[c] * (u[c] - 1) / 2) print c ": " n " pairs, expected " u[c] * (u[c] - 1) / 2 } }
    ' "$out/separation.csv" "$out/summary.csv")
  [[ -z $problems ]] || fail "$problems"
  # safety.min_separation: one warning per controller, at the first sample closer than it.
  run "$CLI_DIR/separation_close.yaml" --out "$WORK/close" --quiet
  expect_status 0
  [[ $(grep -c '^formation_sim: warning: ' "$ERR") -eq 2 && $(wc -l <"$ERR") -eq 2 ]] ||
    fail "expected two warnings on stderr, got: $(cat "$ERR")"
  for c in bsmc smc; do
    grep -qx "formation_sim: warning: $c: UAVs 1 and 2 came within 0.4 m of each other at t = 0 s (safety.min_separation: 0.5 m)" "$ERR" ||
      fail "no separation warning for $c: $(cat "$ERR")"
  done
}

# The clearance to the scene's boxes (INTERFACES.md "Clearance to the scene"): clearance.csv, one
# row per controller, UAV and box, each minimum no larger than the one the output samples of
# states.csv give (the check runs at every substep) and close to it; one safety.min_clearance
# warning per UAV that comes closer; the same files with another thread count and from the
# echoed scenario.yaml (whose schedule gives at_waypoint and its resolved start); the budget
# names clearance.csv.
case_clearance() {
  local file=$1 out=$WORK/out problems f
  run "$file" --out "$out"
  expect_status 0
  expect_outputs "$out" clearance.csv
  [[ -f $out/clearance.csv ]] || return
  grep -q "^wrote $out/{errors,disturbance,states,summary,phases,clearance}.csv, scenario.yaml$" "$OUT" ||
    fail "stdout does not name clearance.csv: $(tail -n 1 "$OUT")"
  [[ $(data_rows "$out/clearance.csv") -eq 8 ]] || fail "clearance.csv has $(data_rows "$out/clearance.csv") rows, expected 2 x 2 x 2"
  # The wall [1, 5] x [1, 1.2] x [0, 3] from the output samples, less the 0.27 m radius.
  problems=$(awk -F, '
    FNR == 1 { next }
    FILENAME ~ /clearance/ { if ($3 == "wall") csv[$1 "," $2] = $4 + 0; n++; next }
    { dx = ($4 < 1 ? 1 - $4 : ($4 > 5 ? $4 - 5 : 0)); dy = ($5 < 1 ? 1 - $5 : ($5 > 1.2 ? $5 - 1.2 : 0))
      dz = ($6 < 0 ? -$6 : ($6 > 3 ? $6 - 3 : 0)); c = sqrt(dx * dx + dy * dy + dz * dz) - 0.27
      k = $1 "," $2; if (!(k in smp) || c < smp[k]) smp[k] = c }
    END { for (k in smp) { if (!(k in csv)) { print k ": no wall row"; continue }
                           if (csv[k] > smp[k] + 1e-12) print k ": clearance.csv " csv[k] " > the samples give " smp[k]
                           if (csv[k] < smp[k] - 0.01) print k ": clearance.csv " csv[k] " far below the samples " smp[k] } }
    ' "$out/clearance.csv" "$out/states.csv")
  [[ -z $problems ]] || fail "$problems"
  for c in bsmc smc; do
    [[ $(grep -cE "^formation_sim: warning: $c: UAV 1 came within 0\.[0-9]+ m of the box wall at t = [0-9.]+ s \(safety.min_clearance: 0.3 m\)$" "$ERR") -eq 1 ]] ||
      fail "no clearance warning for $c UAV 1: $(cat "$ERR")"
  done
  [[ $(grep -c '^formation_sim: warning: ' "$ERR") -eq 2 ]] || fail "expected two warnings on stderr, got: $(cat "$ERR")"
  grep -qx '      at_waypoint: 1' "$out/scenario.yaml" && grep -qx '      start: 3.0625' "$out/scenario.yaml" ||
    fail "scenario.yaml does not give at_waypoint and its resolved start: $(grep -A4 schedule: "$out/scenario.yaml")"
  run "$file" --out "$WORK/one" --quiet --threads 1
  expect_status 0
  run "$out/scenario.yaml" --out "$WORK/echo" --quiet
  expect_status 0
  for f in $OUTPUTS clearance.csv; do
    cmp -s "$out/$f" "$WORK/one/$f" || fail "$f depends on the thread count"
    cmp -s "$out/$f" "$WORK/echo/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
  run "$file" --out "$WORK/small" --max-output 1K
  expect_status 2
  expect_one_stderr_line "$file:$(grep -n '^duration:' "$file" | cut -d: -f1):11: error: " "of csv traces and clearance.csv ("
}

# --controllers restricts the run (and overrides the file's list).
case_controllers() {
  local file=$1 out=$WORK/out u s
  run "$file" --out "$out" --controllers smc,bsmc --quiet
  expect_status 0
  expect_outputs "$out"
  [[ -f $out/summary.csv ]] || return
  for f in $TRACES summary.csv; do
    local names
    names=$(tail -n +2 "$out/$f" | cut -d, -f1 | sort -u | tr '\n' ' ')
    [[ $names == "bsmc smc " ]] || fail "$f has controllers [$names], expected only bsmc and smc"
  done
  [[ $(yaml_value "$out/scenario.yaml" controllers) == "[smc, bsmc]" ]] ||
    fail "scenario.yaml echoes controllers: $(yaml_value "$out/scenario.yaml" controllers)"
  u=$(awk -F, 'NR > 1 && $1 == "bsmc"' "$out/summary.csv" | wc -l)
  s=$(awk -F, 'NR > 1 && $1 == "bsmc" && $2 == 1' "$out/errors.csv" | wc -l)
  [[ $(data_rows "$out/errors.csv") -eq $((2 * u * s)) && $s -gt 0 ]] ||
    fail "errors.csv has $(data_rows "$out/errors.csv") rows, expected 2 x $u x $s"
  run "$file" --out "$WORK/out_one" --controllers bsmc --quiet
  expect_status 0
  [[ $(tail -n +2 "$WORK/out_one/states.csv" | cut -d, -f1 | sort -u) == bsmc ]] ||
    fail "--controllers bsmc: states.csv has other controllers"
}

# A test build's pd_test (tests/controllers/formation_test_controllers.hpp), a plain PD law, from
# a scenario file beside bsmc: every output written, no estimate, the echo reloads to the same
# summary, and on the ideal model (commanded coupling) e_pd - e_bsmc stays within c1 / kp =
# 2 / 10 m on each axis at every sample (both start together; bsmc without its estimate is the
# same linear law plus c1 sg(s)), close to it once the wind's steps have pushed s to one sign.
case_test_controller() {
  local base=$1 out=$WORK/out file=$WORK/pd_test.yaml worst
  { grep -v '^# expect' "$base"; echo 'controllers: [pd_test, bsmc]'; } >"$file"
  run "$file" --out "$out" --quiet
  expect_status 0
  expect_outputs "$out"
  [[ -f $out/summary.csv ]] || return
  [[ $(yaml_value "$out/scenario.yaml" controllers) == "[pd_test, bsmc]" ]] ||
    fail "scenario.yaml echoes controllers: $(yaml_value "$out/scenario.yaml" controllers)"
  [[ $(awk -F, 'NR > 1 && $1 == "pd_test"' "$out/summary.csv" | wc -l) -eq 3 ]] || fail "summary.csv: not 3 pd_test rows"
  awk -F, 'NR > 1 && $1 == "pd_test" && ($7 != 0 || $8 != 0 || $9 != 0) { bad = 1 } END { exit bad }' \
    "$out/disturbance.csv" || fail "disturbance.csv: pd_test has a nonzero estimate"
  worst=$(awk -F, 'NR > 1 { k = $2 "," $3; if ($1 == "pd_test") { x[k] = $4; y[k] = $5; z[k] = $6 }
                   else if ($1 == "bsmc") { d[1] = x[k] - $4; d[2] = y[k] - $5; d[3] = z[k] - $6
                     for (i = 1; i <= 3; ++i) { a = d[i] < 0 ? -d[i] : d[i]; if (a > m) m = a } } }
                   END { printf "%.12f", m }' "$out/errors.csv")
  awk -v w="$worst" 'BEGIN { exit !(w <= 0.2 + 1e-9 && w > 0.15) }' ||
    fail "the largest |e_pd - e_bsmc| is $worst m, expected at most c1 / kp = 0.2 m and above 0.15 m"
  run "$out/scenario.yaml" --out "$WORK/again" --quiet
  expect_status 0
  cmp -s "$out/summary.csv" "$WORK/again/summary.csv" || fail "the echo flies to another summary.csv"
  run "$file" --out "$WORK/option" --controllers pd_test --quiet
  expect_status 0
  [[ $(tail -n +2 "$WORK/option/summary.csv" | cut -d, -f1 | sort -u) == pd_test ]] ||
    fail "--controllers pd_test: summary.csv has other controllers"
}

# --quiet: nothing on stdout (and nothing on stderr for a clean scenario), files still written.
case_quiet() {
  run "$1" --out "$WORK/out" --quiet
  expect_status 0
  expect_empty_stdout
  expect_empty_stderr
  expect_outputs "$WORK/out"
}

# Without --out the files go to results/<name>/ under the working directory, nowhere else.
case_default_out() {
  local name
  name=$(yaml_value "$1" name)
  run "$1" --quiet
  expect_status 0
  expect_outputs "$WORK/cwd/results/$name"
  local other
  other=$(cd "$WORK/cwd" && find . -mindepth 1 -not -path ./results -not -path "./results/$name" \
    -not -path "./results/$name/*")
  [[ -z $other ]] || fail "files outside results/$name/: $other"
}

# A valid but questionable scenario of tests/cli/warn/: the status of its '# status:' line, a
# FILE:LINE:COLUMN: warning: line on stderr, no error line.
case_warn() {
  local file=$1 expect place text status
  expect=$(header_value "$file" expect) status=$(header_value "$file" status)
  place=${expect%% *} text=${expect#* }
  text=${text#warning: }
  run "$file" --out "$WORK/out" --quiet
  expect_status "${status:-0}"
  expect_one_stderr_line "$file:$place: warning: " "$text"
  expect_outputs "$WORK/out" "$(header_value "$file" outputs) $(network_files "$file")"  # '# outputs: FILE': one its keys add
}

# A scenario of tests/cli/diverge/ that diverges: exit 3; the traces are written up to the
# divergence; summary.csv's diverged_at is filled exactly for the listed controller/UAV
# pairs; stderr names each of them with the same time.
case_diverge() {
  local file=$1 out=$WORK/out expected got odt dur s
  expected=$(header_value "$file" diverges | tr ' ' '\n' | sed '/^$/d' | sort | tr '\n' ' ')
  run "$file" --out "$out" --quiet
  expect_status 3
  expect_outputs "$out" "$(scene_files "$file")"
  [[ -f $out/summary.csv ]] || return
  got=$(awk -F, 'NR > 1 && $7 != "" {print $1 "/" $2}' "$out/summary.csv" | sort | tr '\n' ' ')
  [[ $got == "$expected" ]] || fail "summary.csv says [$got] diverged, expected [$expected]"
  local pair ctrl uav at said div=""
  for pair in $got; do
    ctrl=${pair%/*} uav=${pair#*/}
    at=$(awk -F, -v c="$ctrl" -v u="$uav" '$1 == c && $2 == u {print $7}' "$out/summary.csv")
    said=$(sed -n "s/^formation_sim: $ctrl UAV $uav diverged at t = \([^ ]*\) s.*/\1/p" "$ERR")
    if [[ -z $said ]]; then
      fail "stderr does not say that $ctrl UAV $uav diverged"
    elif ! awk -v a="$at" -v b="$said" 'BEGIN { exit !((a - b) ^ 2 <= (1e-5 * a) ^ 2 + 1e-12) }'; then
      fail "stderr says $ctrl UAV $uav diverged at $said s, summary.csv at $at s"
    fi
    div="$div $ctrl,$uav=$at"
  done
  local reason
  reason=$(header_value "$file" reason)
  if [[ -n $reason ]]; then
    [[ $(grep -c " diverged at t = [^ ]* s: $reason" "$ERR") -eq $(echo $got | wc -w) ]] ||
      fail "stderr does not give the reason '$reason' for every divergence: $(cat "$ERR")"
  fi
  [[ $(grep -c ' diverged at t = ' "$ERR") -eq $(echo $got | wc -w) ]] ||
    fail "stderr reports $(grep -c ' diverged at t = ' "$ERR") divergences, summary.csv $(echo $got | wc -w)"
  odt=$(yaml_value "$out/scenario.yaml" output_dt) dur=$(yaml_value "$out/scenario.yaml" duration)
  s=$(awk -v T="$dur" -v o="$odt" 'BEGIN { n = 0; while (n * o < T - 1e-9 * o) n++; print n }')
  local pairs
  pairs=$(tail -n +2 "$out/summary.csv" | cut -d, -f1,2 | tr '\n' ' ')
  for f in $TRACES; do check_trace "$out/$f" "$odt" "$dur" "$s" "$pairs" "$div"; done
}

# The echoed scenario.yaml repeats the run: same results, same echo.
case_echo() {
  run "$1" --out "$WORK/first" --quiet
  expect_status 0
  [[ -f $WORK/first/scenario.yaml ]] || { fail "no scenario.yaml written"; return; }
  run "$WORK/first/scenario.yaml" --out "$WORK/second" --quiet
  expect_status 0
  expect_empty_stderr
  for f in $OUTPUTS; do
    cmp -s "$WORK/first/$f" "$WORK/second/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
}

# The network, coupling and faults keys in the echo: scenario.yaml has every section given, each
# key written in the loader's form, and the echo run again writes the same scenario.yaml.
case_network_echo() {
  local echo=$WORK/first/scenario.yaml line
  run "$1" --out "$WORK/first" --quiet
  expect_status 0
  [[ -f $echo ]] || { fail "no scenario.yaml written"; return; }
  for line in "network:" "  leader:" "    burst: {p_enter: 0.01, p_leave: 0.2, loss: 0.9}" "    origin: [1.0, 2.0, 3.0]" \
              "  neighbours:" "    range: .inf" "  prediction: extrapolate" "  coupling:" \
              "    graph: {edges: [[1, 2], [3, 2]]}" "  on_loss: close_ranks" "faults:" \
              "  - {uav: 1, at: 1.0, type: rotor, rotor: 3, efficiency: 0.6}"; do
    grep -qxF -- "$line" "$echo" || fail "scenario.yaml has no line '$line'"
  done
  run "$echo" --out "$WORK/second" --quiet
  expect_status 0
  expect_empty_stderr
  cmp -s "$echo" "$WORK/second/scenario.yaml" || fail "the echo of the echoed scenario.yaml differs from it"
}

# A run with a network, coupling and faults: network.csv and formation.csv written (and named on
# stdout), every file the same at --threads 1 and 2 and from the echo, a row per link the
# scenario has, UAV 2 lost at its fault's time and not diverged, sent = received + lost + in
# flight; the same scenario without those keys writes neither file.
case_network_run() {
  local f problems
  run "$1" --out "$WORK/threads_1" --threads 1
  expect_status 0
  grep -q ',network,formation}.csv' "$OUT" || fail "stdout does not name network.csv and formation.csv"
  run "$1" --out "$WORK/threads_2" --quiet --threads 2
  expect_status 0
  expect_outputs "$WORK/threads_1" "network.csv formation.csv"
  for f in $OUTPUTS network.csv formation.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/threads_2/$f" || fail "$f differs between --threads 1 and --threads 2"
  done
  run "$WORK/threads_1/scenario.yaml" --out "$WORK/echo" --quiet
  expect_status 0
  for f in $OUTPUTS network.csv formation.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/echo/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
  [[ $(tail -n +2 "$WORK/threads_1/network.csv" | cut -d, -f1-3 | tr '\n' ' ') == \
     "bsmc,1,leader bsmc,1,neighbours bsmc,2,leader bsmc,2,neighbours bsmc,3,leader bsmc,3,neighbours " ]] ||
    fail "network.csv's rows are not one per UAV and link"
  problems=$(awk -F, 'NR > 1 && (NF != 8 || $5 + $6 > $4 || $4 - $5 - $6 > 3) { print "line " NR ": " $0 }' "$WORK/threads_1/network.csv")
  [[ -z $problems ]] || fail "network.csv: $problems"
  [[ $(sed -n 3p "$WORK/threads_1/formation.csv" | cut -d, -f1,2,5) == "bsmc,2,1.5" ]] || fail "formation.csv: UAV 2 not lost at 1.5 s"
  [[ $(sed -n 3p "$WORK/threads_1/summary.csv" | cut -d, -f7) == "" ]] || fail "summary.csv: the lost UAV is counted as diverged"
  grep -v '^network:\|^  leader:\|^  neighbours:\|^    \|^  prediction:\|^  coupling:\|^faults:\|^  - {uav' "$1" > "$WORK/plain.yaml"
  run "$WORK/plain.yaml" --out "$WORK/plain" --quiet
  expect_status 0
  expect_outputs "$WORK/plain"
}

# The result does not depend on the thread count.
case_threads() {
  local n
  for n in 1 2 3; do
    run "$1" --out "$WORK/threads_$n" --quiet --threads $n
    expect_status 0
  done
  for n in 2 3; do
    for f in $OUTPUTS; do
      cmp -s "$WORK/threads_1/$f" "$WORK/threads_$n/$f" || fail "$f differs between --threads 1 and --threads $n"
    done
  done
}

# The output folder is replaced as a set: no temporaries remain after a run, after a
# rerun into the same folder, or after a run whose writing fails; a failed run leaves the old
# set untouched; entries that are not output files (a figures/ folder) are kept.
case_atomic() {
  local out=$WORK/out left
  run "$1" --out "$out" --quiet
  expect_status 0
  mkdir -p "$out/figures" && echo png >"$out/figures/a.png"
  run "$1" --out "$out" --quiet --controllers smc
  expect_status 0
  [[ -f $out/figures/a.png ]] || fail "a rerun removed figures/ from the output folder"
  rm -rf "$out/figures"
  expect_outputs "$out"
  [[ $(tail -n +2 "$out/summary.csv" | cut -d, -f1 | sort -u) == smc ]] || fail "the rerun's set was not swapped in"
  left=$(find "$WORK" -maxdepth 1 -name '.*')
  [[ -z $left ]] || fail "temporaries left behind: $left"
  # A write that fails part way (file size limit: EFBIG): exit 1, the old set as it was.
  cp -a "$out" "$WORK/before"
  (trap '' XFSZ; cd "$WORK/cwd" && prlimit --fsize=20000 -- "$SIM" "$1" --out "$out" --quiet) >"$WORK/fsize.out" 2>"$WORK/fsize.err"
  RC=$? OUT=$WORK/fsize.out ERR=$WORK/fsize.err
  expect_status 1
  expect_one_stderr_line "formation_sim: error: " "error while writing"
  diff -r "$WORK/before" "$out" >/dev/null || fail "a failed run changed the old output set"
  left=$(find "$WORK" -maxdepth 1 -name '.*')
  [[ -z $left ]] || fail "temporaries left behind after a failed write: $left"
  # The output folder is a regular file: exit 1, the file untouched, before any simulation.
  echo "not a folder" >"$WORK/a_file"
  run "$1" --out "$WORK/a_file" --quiet
  expect_status 1
  expect_one_stderr_line "formation_sim: error: " "cannot create the output folder"
  [[ $(cat "$WORK/a_file") == "not a folder" ]] || fail "--out FILE changed the file"
  left=$(find "$WORK" -maxdepth 1 -name '.*')
  [[ -z $left ]] || fail "temporaries left behind: $left"
}

# SIGKILL at each rename of a second run into the same --out (strace injects the signal at the
# N-th rename system call): the folder holds the complete old set or the complete new set,
# never a mix; the next run into it leaves the new set, the figures/ folder and no temporaries.
case_kill_at_rename() {
  command -v strace >/dev/null || skip "strace is not installed (scripts/install_deps.sh installs it)"
  strace -o /dev/null -e inject=rename:signal=KILL:when=9999 true 2>/dev/null || skip "strace cannot inject signals here (no ptrace)"
  local out=$WORK/out n f got rc
  run "$1" --out "$WORK/old" --quiet
  expect_status 0
  run "$1" --out "$WORK/new" --quiet --controllers smc,bsmc
  expect_status 0
  # strace counts each system call on its own: kill at the n-th rename, the n-th renameat2, ...
  local sc kills=0 killed
  for n in 1 2 3 4; do
    killed=0
    for sc in rename renameat renameat2; do
      rm -rf "$out" && cp -a "$WORK/old" "$out" && mkdir "$out/figures" && echo png >"$out/figures/a.png"
      (cd "$WORK/cwd" && strace -f -o /dev/null -e trace=$sc -e inject=$sc:signal=KILL:when=$n \
        "$SIM" "$1" --out "$out" --quiet --controllers smc,bsmc) >/dev/null 2>"$WORK/kill.err"
      rc=$?
      [[ $rc -eq 137 ]] && killed=1 kills=$((kills + 1))
      got=none
      for ref in old new; do
        local same=1
        for f in $OUTPUTS; do cmp -s "$WORK/$ref/$f" "$out/$f" || same=0; done
        [[ $same -eq 1 ]] && got=$ref
      done
      [[ $got != none ]] || fail "killed at $sc $n: the folder holds neither the old nor the new set"
      # The next run cleans up what the killed one left.
      run "$1" --out "$out" --quiet --controllers smc,bsmc
      expect_status 0
      [[ -f $out/figures/a.png ]] || fail "killed at $sc $n: figures/ is lost after the next run"
      rm -rf "$out/figures"
      expect_outputs "$out"
      for f in $OUTPUTS; do cmp -s "$WORK/new/$f" "$out/$f" || fail "killed at $sc $n: $f is not the new run's after the next run"; done
      left=$(find "$WORK" -maxdepth 1 -name '.*')
      [[ -z $left ]] || fail "killed at $sc $n: temporaries survive the next run: $left"
    done
    [[ $killed -eq 1 ]] || break  # no call had an n-th invocation: every rename was tried
  done
  [[ $kills -ge 2 ]] || fail "the writer was killed at $kills renames, expected at least 2 (the swap, the carried figures/)"
}

# --out "" is refused like other bad paths; an unwritable --out is reported before the
# simulation (a 2000-second scenario would take minutes to fly).
case_bad_out() {
  run "$1" --out ""
  expect_status 2
  expect_one_stderr_line "formation_sim: error: " "--out: expected a folder"
  expect_nothing_written
  echo "not a folder" >"$WORK/a_file"
  sed 's/^duration: .*/duration: 2000.0/' "$1" >"$WORK/long.yaml"
  (cd "$WORK/cwd" && timeout -s KILL 20 "$SIM" "$WORK/long.yaml" --out "$WORK/a_file/sub" --quiet) >"$WORK/o" 2>"$WORK/e"
  RC=$? OUT=$WORK/o ERR=$WORK/e
  [[ $RC -ne 137 ]] || fail "an unwritable --out was not reported before the simulation (killed after 20 s)"
  expect_status 1
  expect_one_stderr_line "formation_sim: error: " "cannot create the output folder"
}

# The resource budget: a run past --max-output is refused before it starts (exit 2, one line
# naming the file, duration's place and the limit, nothing written); raising it lets it run.
case_budget() {
  local place
  place=$(grep -n '^duration:' "$1" | cut -d: -f1)
  run "$1" --out "$WORK/out" --max-output 64K
  expect_status 2
  expect_one_stderr_line "$1:$place:11: error: " "duration: the run would write about"
  grep -q "above the budget of 64 KiB (--max-output)" "$ERR" || fail "the message does not name the budget: $(cat "$ERR")"
  [[ ! -e $WORK/out ]] || fail "a refused run wrote $WORK/out"
  run "$1" --out "$WORK/out" --max-steps 10
  expect_status 2
  expect_one_stderr_line "$1:$place:11: error: " "above the budget of 10 steps (--max-steps)"
  run "$1" --out "$WORK/out" --max-output 64M --max-steps 100000000 --quiet
  expect_status 0
  expect_outputs "$WORK/out"
  run "$1" --max-output 12Q
  expect_status 2
  expect_one_stderr_line "formation_sim: error: " "--max-output: expected a size"
}

# Long runs stream their traces: a run whose traces held in memory (plus the CSV text) would
# need several hundred MB runs within a 160 MB address-space cap, and gives the same files as
# with no cap.
case_streaming() {
  sed -e 's/^duration: .*/duration: 400.0/' -e 's/^controllers: .*/controllers: [bsmc]/' "$1" >"$WORK/long.yaml"
  (cd "$WORK/cwd" && prlimit --as=$((160 << 20)) -- "$SIM" "$WORK/long.yaml" --out "$WORK/capped" --quiet --threads 1) \
    >"$WORK/o" 2>"$WORK/e"
  RC=$? OUT=$WORK/o ERR=$WORK/e
  expect_status 0
  expect_outputs "$WORK/capped"
  run "$WORK/long.yaml" --out "$WORK/free" --quiet --threads 2
  expect_status 0
  for f in $OUTPUTS; do cmp -s "$WORK/capped/$f" "$WORK/free/$f" || fail "$f differs with and without the memory cap"; done
}

# --format npy (INTERFACES.md "Binary traces"): the three trace files are .npy instead of .csv,
# the other files the same bytes as the CSV run's; np.load of each (Debian's numpy under
# /usr/bin/python3, skipped where it is missing) equals the CSV run's values bit for bit; the
# budget's estimate is the files' exact size (--max-output at it runs, one byte less refuses,
# exit 2, nothing written); a folder of CSV traces run again with npy holds no CSV traces after.
NPY_OUTPUTS="errors.npy disturbance.npy states.npy summary.csv phases.csv scenario.yaml"
expect_npy_outputs() {
  local dir=$1 listing expected
  listing=$(cd "$dir" && ls -A | sort | tr '\n' ' ')
  expected=$(printf '%s\n' $NPY_OUTPUTS ${2:-} | sort | tr '\n' ' ')
  [[ $listing == "$expected" ]] || fail "the output folder holds [$listing], expected exactly [$expected]"
  for f in errors disturbance states; do
    [[ $(head -c 6 "$dir/$f.npy" | od -An -c | tr -d ' ') == '223NUMPY' ]] || fail "$f.npy does not start with the npy magic"
  done
}
# npy_values CSV_DIR NPY_DIR: the npy files hold the CSV files' values (exit 77 without numpy).
npy_values() {
  [[ -x /usr/bin/python3 ]] || skip "no /usr/bin/python3 (Debian's python3 with numpy)"
  /usr/bin/python3 "$CLI_DIR/npy_check.py" "$1" "$2" >"$WORK/npy_check.out" 2>"$WORK/npy_check.err"
  local rc=$?
  [[ $rc -ne 77 ]] || skip "$(cat "$WORK/npy_check.out")"
  [[ $rc -eq 0 ]] || fail "the npy traces differ from the CSV traces: $(head -c 2000 "$WORK/npy_check.err")"
}
case_npy() {
  local f size
  run "$1" --out "$WORK/csv" --quiet
  expect_status 0
  run "$1" --out "$WORK/npy" --format npy
  expect_status 0
  expect_empty_stderr
  grep -q "^wrote $WORK/npy/{errors,disturbance,states}.npy, {summary,phases}.csv, scenario.yaml$" "$OUT" ||
    fail "stdout does not say which files were written: $(tail -n 1 "$OUT")"
  expect_npy_outputs "$WORK/npy"
  for f in summary.csv phases.csv scenario.yaml; do cmp -s "$WORK/csv/$f" "$WORK/npy/$f" || fail "$f differs between csv and npy"; done
  # The thread count changes nothing.
  run "$1" --out "$WORK/npy1" --format npy --quiet --threads 1
  for f in errors disturbance states; do cmp -s "$WORK/npy/$f.npy" "$WORK/npy1/$f.npy" || fail "$f.npy depends on the thread count"; done
  # The budget: exact for npy.
  size=$(($(stat -c %s "$WORK/npy/errors.npy") + $(stat -c %s "$WORK/npy/disturbance.npy") + $(stat -c %s "$WORK/npy/states.npy")))
  run "$1" --out "$WORK/exact" --format npy --max-output "$size" --quiet
  expect_status 0
  run "$1" --out "$WORK/short" --format npy --max-output $((size - 1)) --quiet
  expect_status 2
  expect_one_stderr_line "$1:$(grep -n '^duration:' "$1" | cut -d: -f1):11: error: " "duration: the run would write up to"
  grep -q "of npy traces (.*), above the budget of .* (--max-output)" "$ERR" ||
    fail "the message does not give the npy budget: $(cat "$ERR")"
  [[ ! -e $WORK/short ]] || fail "a refused run wrote $WORK/short"
  # CSV traces replaced by npy ones as a set; other entries kept.
  cp -r "$WORK/csv" "$WORK/swap" && mkdir "$WORK/swap/figures"
  run "$1" --out "$WORK/swap" --format npy --quiet
  expect_status 0
  expect_npy_outputs "$WORK/swap" figures
  [[ -z $(find "$WORK" -maxdepth 1 -name '.*staging*') ]] || fail "a staging folder was left"
  npy_values "$WORK/csv" "$WORK/npy"
}

# --format npy on runs that diverge early: the header's shape is the number of rows written
# (fewer than the estimate), the values those of the CSV run.
case_npy_diverge() {
  local f rows
  run "$1" --out "$WORK/csv" --quiet
  expect_status 3
  run "$1" --out "$WORK/npy" --quiet --format npy
  expect_status 3
  expect_npy_outputs "$WORK/npy"
  for f in errors disturbance states; do
    rows=$(head -c 4096 "$WORK/npy/$f.npy" | grep -ao "'shape': ([0-9]*,)" | tr -cd '0-9')
    [[ $rows == "$(data_rows "$WORK/csv/$f.csv")" ]] || fail "$f.npy's shape says $rows rows, the CSV has $(data_rows "$WORK/csv/$f.csv")"
  done
  npy_values "$WORK/csv" "$WORK/npy"
}

# A scenario of config/ against its golden summary (tests/golden/NAME.csv, NAME.status).
case_golden() {
  local file=$1 golden=$2 status
  [[ -f $golden.csv && -f $golden.status ]] ||
    { fail "no golden $golden.csv/.status: run scripts/update_goldens.sh --yes BUILD_DIR and review"; return; }
  status=$(tr -d '[:space:]' <"$golden.status")
  run "$file" --out "$WORK/out" --quiet
  expect_status "$status"
  [[ -f $WORK/out/summary.csv ]] || { fail "no summary.csv written"; return; }
  [[ -n $COMPARE ]] || { fail "no --compare program"; return; }
  "$COMPARE" "$golden.csv" "$WORK/out/summary.csv" --rel 1e-6 --abs 1e-9 ||
    fail "summary.csv differs from the golden $golden.csv (if intended: scripts/update_goldens.sh, and justify the diff)"
  # The echo reloads to the same run: its scenario.yaml run again gives every file byte for
  # byte (the echo of the echo included).
  run "$WORK/out/scenario.yaml" --out "$WORK/again" --quiet
  expect_status "$status"
  for f in $OUTPUTS; do
    cmp -s "$WORK/out/$f" "$WORK/again/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
}

# Names YAML would read as something else (null, a boolean, a number, a block entry '-') as the
# scenario's, the formation's, a formation change's and a box's name: the run works and its
# echoed scenario.yaml runs again to the same files.
case_echo_names() {
  local n k=0
  for n in null Null NULL - -- -a true False yes No on OFF y n 1 007 1e3 0x1f 0o17 1_000 inf nan 12e; do
    k=$((k + 1))
    cat >"$WORK/n$k.yaml" <<YAML
name: "$n"
duration: 1.0
dt: 0.01
settle_time: 0.2
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 2], yaw: 0.0}
formation:
  name: "$n"
  offsets: [[-1, 0, 0], [1, 0, 0]]
  initial_positions: [[-1, 0, 1.5], [1, 0, 1.5]]
  schedule:
    - {name: "x$n", start: 0.5, transition: 0.2, offsets: [[0, -1, 0], [0, 1, 0]]}
scene:
  boxes:
    - {name: "$n", min: [0, 0, 0], max: [1, 1, 1]}
controllers: [bsmc]
YAML
    run "$WORK/n$k.yaml" --out "$WORK/first$k" --quiet
    expect_status 0
    run "$WORK/first$k/scenario.yaml" --out "$WORK/second$k" --quiet
    expect_status 0
    expect_empty_stderr
    for f in $OUTPUTS; do
      cmp -s "$WORK/first$k/$f" "$WORK/second$k/$f" || fail "name '$n': $f differs when the echoed scenario.yaml is run"
    done
  done
}

# A metric of summary.csv is finite, or the run is marked diverged: UAVs that start 20 m off
# drive the RBF estimate to about 1e243 N (finite); its RMS error was inf, with diverged_at empty.
case_metrics_finite() {
  local row
  run "$1" --out "$WORK/out" --quiet
  [[ $RC -eq 0 || $RC -eq 3 ]] || { fail "exit status $RC"; show_run; return; }
  while IFS=, read -r -a row; do
    [[ ${row[0]} == controller ]] && continue
    for c in 2 3 4 5 6 7; do
      [[ ${row[c]:-} != *inf* && ${row[c]:-} != *nan* ]] || fail "summary.csv: ${row[0]} UAV ${row[1]}: column $c is ${row[c]}"
    done
  done <"$WORK/out/summary.csv"
  grep -q ',,' "$WORK/out/summary.csv" || true
  # The large estimate is there: the RMS estimate error of UAV 2 is above 1e100 N.
  awk -F, 'NR > 1 && $2 == 2 && $6 != "" && $6 + 0 > 1e100 { found = 1 } END { exit !found }' "$WORK/out/summary.csv" ||
    fail "the case no longer drives the estimate far off (UAV 2's dhat_rmse_settled is not above 1e100): $(cat "$WORK/out/summary.csv")"
}

# separation.csv is in the --max-output budget (the run is refused before it starts) and
# streamed: 150 UAVs give an 80 MB file, written under a 160 MB address-space cap (built in one
# string it needed more than twice its size).
case_separation_budget() {
  local n=150 i offsets="" starts=""
  for ((i = 0; i < n; ++i)); do
    offsets+="[$((i % 15 * 2)), $((i / 15 * 2)), 0], "
    starts+="[$((i % 15 * 2)), $((i / 15 * 2)), 4], "
  done
  cat >"$WORK/many.yaml" <<YAML
name: many
duration: 2.0
dt: 0.01
settle_time: 0.5
plant: {attitude_coupling: commanded}
leader: {type: hover, position: [0, 0, 5], yaw: 0.0}
formation:
  offsets: [${offsets%, }]
  initial_positions: [${starts%, }]
controllers: [bsmc]
YAML
  run "$WORK/many.yaml" --out "$WORK/refused" --separation --max-output 60M --quiet
  expect_status 2
  expect_one_stderr_line "$WORK/many.yaml:2:11: error: " "of separation.csv"
  [[ ! -e $WORK/refused ]] || fail "a refused run wrote its folder"
  run "$WORK/many.yaml" --out "$WORK/traces_only" --max-output 60M --quiet
  expect_status 0
  (cd "$WORK/cwd" && prlimit --as=$((160 << 20)) -- "$SIM" "$WORK/many.yaml" --out "$WORK/capped" --separation --quiet \
    --threads 1) >"$WORK/o" 2>"$WORK/e"
  RC=$? OUT=$WORK/o ERR=$WORK/e
  expect_status 0
  expect_outputs "$WORK/capped" separation.csv
  local size rows
  size=$(wc -c <"$WORK/capped/separation.csv")
  [[ $size -gt $((70 << 20)) ]] || fail "separation.csv is only $size bytes (the case expects about 80 MB)"
  rows=$(data_rows "$WORK/capped/separation.csv")
  [[ $rows -eq $((n * (n - 1) / 2 * 200)) ]] || fail "separation.csv has $rows rows, expected $((n * (n - 1) / 2 * 200))"
  rm -rf "$WORK/capped" "$WORK/traces_only"
}

# plant.downwash (docs/downwash.md): downwash.csv beside the six files, one row per controller
# and UAV in summary.csv's order, times within the run and forces >= 0, the top UAV in no wake;
# every file the same on 1 and 2 threads and when the echoed scenario.yaml is run; without the
# key, no downwash.csv.
case_downwash() {
  local file=$1 n f problems
  for n in 1 2; do
    run "$file" --out "$WORK/threads_$n" --quiet --threads $n
    expect_status 0
    expect_empty_stderr
  done
  expect_outputs "$WORK/threads_1" downwash.csv
  [[ -f $WORK/threads_1/downwash.csv ]] || return
  for f in $OUTPUTS downwash.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/threads_2/$f" || fail "$f differs between --threads 1 and --threads 2"
  done
  run "$WORK/threads_1/scenario.yaml" --out "$WORK/echo" --quiet
  expect_status 0
  for f in $OUTPUTS downwash.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/echo/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
  [[ $(tail -n +2 "$WORK/threads_1/downwash.csv" | cut -d, -f1,2) == $(tail -n +2 "$WORK/threads_1/summary.csv" | cut -d, -f1,2) ]] ||
    fail "downwash.csv's rows are not summary.csv's controllers and UAVs"
  problems=$(awk -F, -v T="$(yaml_value "$WORK/threads_1/scenario.yaml" duration)" '
    NR == 1 { next }
    NF != 4 { print "line " NR ": " NF " cells"; next }
    !($3 >= 0 && $3 <= T) { print "line " NR ": time_in_wake " $3 " not in [0, " T "]" }
    !($4 >= 0) { print "line " NR ": peak_force " $4 " < 0" }
    $2 == 1 && ($3 != 0 || $4 != 0) { print "line " NR ": the top UAV was in a wake" }
    $2 == 3 && !($3 > 0 && $4 > 0) { print "line " NR ": the lowest UAV was in no wake" }' "$WORK/threads_1/downwash.csv")
  [[ -z $problems ]] || fail "downwash.csv: $problems"
  sed 's/^  downwash: {/  downwash_off: {/; /^  downwash_off: {/,/}$/d' "$file" >"$WORK/off.yaml"
  grep -q downwash: "$WORK/off.yaml" && { fail "could not take plant.downwash out of $file"; return; }
  run "$WORK/off.yaml" --out "$WORK/off" --quiet
  expect_status 0
  expect_outputs "$WORK/off"
}

# safety.filter (docs/safety.md): safety.csv beside the six files, one row per controller and
# UAV in summary.csv's order, active_time within the run, corrections >= 0, whole infeasible
# counts; every UAV kept at least the filter's min_separation from the others (summary.csv's
# last column, at the output samples); every file the same on 1 and 2 threads and when the
# echoed scenario.yaml is run. With `--set safety.filter.type=none` no safety.csv, and the same
# pair comes closer than two vehicle radii (they collide). The step budget counts the filter.
case_safety() {
  local file=$1 n f problems d
  for n in 1 2; do
    run "$file" --out "$WORK/threads_$n" --quiet --threads $n
    expect_status 0
    expect_empty_stderr
  done
  expect_outputs "$WORK/threads_1" safety.csv
  [[ -f $WORK/threads_1/safety.csv ]] || return
  for f in $OUTPUTS safety.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/threads_2/$f" || fail "$f differs between --threads 1 and --threads 2"
  done
  run "$WORK/threads_1/scenario.yaml" --out "$WORK/echo" --quiet
  expect_status 0
  for f in $OUTPUTS safety.csv; do
    cmp -s "$WORK/threads_1/$f" "$WORK/echo/$f" || fail "$f differs when the echoed scenario.yaml is run"
  done
  grep -q '^  filter:$' "$WORK/threads_1/scenario.yaml" || fail "the echo has no safety.filter"
  [[ $(tail -n +2 "$WORK/threads_1/safety.csv" | cut -d, -f1,2) == $(tail -n +2 "$WORK/threads_1/summary.csv" | cut -d, -f1,2) ]] ||
    fail "safety.csv's rows are not summary.csv's controllers and UAVs"
  problems=$(awk -F, -v T="$(yaml_value "$WORK/threads_1/scenario.yaml" duration)" '
    NR == 1 { next }
    NF != 5 { print "line " NR ": " NF " cells"; next }
    !($3 > 0 && $3 <= T) { print "line " NR ": active_time " $3 " not in (0, " T "]" }
    !($4 > 0) { print "line " NR ": max_correction " $4 " <= 0" }
    $5 !~ /^[0-9]+$/ { print "line " NR ": infeasible_steps " $5 " is not a count" }' "$WORK/threads_1/safety.csv")
  [[ -z $problems ]] || fail "safety.csv: $problems"
  d=$(sed -n 's/^    min_separation: //p' "$WORK/threads_1/scenario.yaml")
  problems=$(awk -F, -v d="$d" 'NR > 1 && !($8 >= d) { print $1 " UAV " $2 ": " $8 " m" }' "$WORK/threads_1/summary.csv")
  [[ -z $problems ]] || fail "closer than safety.filter.min_separation ($d m) with the filter: $problems"
  run "$file" --out "$WORK/off" --quiet --set safety.filter.type=none
  expect_status 0
  expect_outputs "$WORK/off"
  d=$(sed -n 's/^  radius: //p' "$WORK/threads_1/scenario.yaml")
  problems=$(awk -F, -v d="$d" 'NR > 1 && $8 >= 2 * d { print $1 " UAV " $2 ": " $8 " m" }' "$WORK/off/summary.csv")
  [[ -z $problems ]] || fail "without the filter the pair kept apart (2 * vehicle.radius = $(awk -v d="$d" 'BEGIN { print 2 * d }') m): $problems"
  # The step budget counts the filter's QPs: 4000 steps, about 1.6e4 weighted with it.
  run "$file" --out "$WORK/budget" --max-steps 10000
  expect_status 2
  expect_one_stderr_line "$file:$(grep -n "^duration:" "$file" | cut -d: -f1):11: error: " "for safety.filter: a QP at every step of every UAV"
  grep -q "fly fewer UAVs with safety.filter" "$ERR" || fail "the budget message gives no advice for the filter: $(cat "$ERR")"
  run "$file" --out "$WORK/budget" --max-steps 10000 --quiet --set safety.filter.type=none
  expect_status 0
}

# compare_summary itself: what it must accept and what it must reject.
case_compare() {
  local g=$WORK/golden.csv
  printf '%s\n' "${HEADER[summary.csv]}" "rbf_bsmc,1,0.5,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5" >"$g"
  # expect_compare STATUS WHAT ROW1 ROW2: compare_summary on the golden and these two rows.
  expect_compare() {
    printf '%s\n' "${HEADER[summary.csv]}" "$3" "$4" >"$WORK/actual.csv"
    "$COMPARE" "$g" "$WORK/actual.csv" >/dev/null 2>"$WORK/compare.err"
    local rc=$?
    [[ $rc -eq $1 ]] || fail "compare_summary: $2: exit status $rc, expected $1 ($(head -n 1 "$WORK/compare.err"))"
  }
  expect_compare 0 "identical" "rbf_bsmc,1,0.5,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 0 "relative 5e-7, other spellings" "rbf_bsmc,1,0.50000025,1.0e-12,2,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 0 "absolute 5e-10 near zero" "rbf_bsmc,1,0.5,5e-10,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "relative 2e-6" "rbf_bsmc,1,0.500001,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "absolute 2e-9 near zero" "rbf_bsmc,1,0.5,2e-9,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "a filled cell empty" "rbf_bsmc,1,0.5,1e-12,2.0,," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "an empty cell filled" "rbf_bsmc,1,0.5,1e-12,2.0,1.25,0" "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "another uav" "rbf_bsmc,2,0.5,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "another controller" "rbf_bsmc,1,0.5,1e-12,2.0,1.25," "smc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "uav spelled differently" "rbf_bsmc,1.0,0.5,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "a cell missing" "rbf_bsmc,1,0.5,1e-12,2.0,1.25" "bsmc,1,0.75,0.25,3.0,,1.5"
  expect_compare 1 "nan for a number" "rbf_bsmc,1,nan,1e-12,2.0,1.25," "bsmc,1,0.75,0.25,3.0,,1.5"
  printf '%s\n' "${HEADER[summary.csv]}" "rbf_bsmc,1,0.5,1e-12,2.0,1.25," >"$WORK/short.csv"
  "$COMPARE" "$g" "$WORK/short.csv" >/dev/null 2>&1 && fail "compare_summary: a missing row is accepted"
  sed '1s/rmse,/rmse_all,/' "$g" >"$WORK/header.csv"
  "$COMPARE" "$g" "$WORK/header.csv" >/dev/null 2>&1 && fail "compare_summary: another header is accepted"
  "$COMPARE" "$g" "$WORK/no_such.csv" >/dev/null 2>&1
  [[ $? -eq 2 ]] || fail "compare_summary: an unreadable file does not give exit status 2"
}

# staging_namespaces SCENARIO: two writers into one --out whose PIDs live in different PID
# namespaces (as two hosts sharing a file system do): a long writer A here and a short writer B in
# a new PID namespace (`unshare --pid`, root), where A's PID does not exist. B must not take A's
# live staging folder for a killed writer's leftover: both succeed, the later set (A's) wins.
# Skipped where unshare cannot make a PID namespace.
case_staging_namespaces() {
  unshare --pid --fork --mount-proc true 2>/dev/null || skip "unshare --pid is not allowed here"
  sed 's/^duration: .*/duration: 60.0/; s/^output_dt: .*//' "$1" >"$WORK/slow.yaml"
  sed 's/^name: .*/name: fast/; s/^duration: .*/duration: 2.0/' "$1" >"$WORK/fast.yaml"
  mkdir -p "$WORK/cwd/nsout"
  (cd "$WORK/cwd" && "$SIM" "$WORK/slow.yaml" --out nsout --quiet --threads 1) 2>"$WORK/a.err" &
  local a=$! n=0
  while [[ -z $(cd "$WORK/cwd" && ls -A | grep 'staging-[0-9]*$') && $n -lt 200 ]]; do sleep 0.05; n=$((n + 1)); done
  [[ -n $(cd "$WORK/cwd" && ls -A | grep 'staging-[0-9]*$') ]] || fail "writer A made no staging folder"
  (cd "$WORK/cwd" && unshare --pid --fork --mount-proc "$SIM" "$WORK/fast.yaml" --out nsout --quiet) 2>"$WORK/b.err"
  local rb=$?
  [[ $rb -eq 0 ]] || fail "writer B (another PID namespace): exit $rb: $(head -c 300 "$WORK/b.err")"
  [[ $(yaml_value "$WORK/cwd/nsout/scenario.yaml" name) == fast ]] || fail "B's set is not in nsout after B"
  wait $a
  local ra=$?
  [[ $ra -eq 0 ]] || fail "writer A: exit $ra (its staging folder was taken for a leftover): $(head -c 300 "$WORK/a.err")"
  [[ $(yaml_value "$WORK/cwd/nsout/scenario.yaml" name) == $(yaml_value "$1" name) ]] || fail "A's set is not in nsout after A"
  local left
  left=$(cd "$WORK/cwd" && ls -A | grep -v '^nsout$')
  [[ -z $left ]] || fail "left beside the folder: $left"
}

# write_errors: on a full file system (a 1 MiB tmpfs, root) a failed write names the file and
# the reason: 5 UAVs and 1000 boxes, whose clearance.csv (5000 rows, 200 KB) does not fit in the
# 256 KiB left (the traces of 3 samples and the echo, 130 KiB, do): exit 1, nothing of the set left.
# Skipped where a tmpfs cannot be mounted.
case_write_errors() {
  mkdir -p "$WORK/full"
  mount -t tmpfs -o size=1m tmpfs "$WORK/full" 2>/dev/null || skip "cannot mount a tmpfs here (not root)"
  {
    printf 'name: boxes\nduration: 1.0\ndt: 0.01\nsettle_time: 0.5\noutput_dt: 0.5\n'
    printf 'leader: {type: hover, position: [0, 0, 5], yaw: 0}\n'
    awk 'BEGIN { printf "formation:\n  offsets: ["; for (i = 0; i < 5; ++i) printf "%s[%d, 0, 0]", i ? ", " : "", i
                 printf "]\n  initial_positions: ["; for (i = 0; i < 5; ++i) printf "%s[%d, 0, 5]", i ? ", " : "", i; printf "]\n" }'
    printf 'controllers: [bsmc]\nscene:\n  boxes:\n'
    awk 'BEGIN { for (b = 0; b < 1000; ++b) printf "    - {min: [%d, 0, 0], max: [%d, 1, 1]}\n", 1000 + 3 * b, 1001 + 3 * b }'
  } >"$WORK/boxes.yaml"
  head -c $(($(df --output=avail -B1 "$WORK/full" | tail -n 1) - 262144)) /dev/zero >"$WORK/full/filler" 2>/dev/null
  run "$WORK/boxes.yaml" --out "$WORK/full/out" --quiet
  expect_status 1
  expect_one_stderr_line "formation_sim: error: " "clearance.csv: No space left on device"
  local left
  left=$(ls -A "$WORK/full" | grep -v '^filler$')
  [[ -z $left ]] || fail "left on the full file system: $left"
  umount "$WORK/full"
}

case "$CASE" in
  bad | file | help | version | e2e | controllers | quiet | default_out | warn | diverge | echo | threads | atomic | \
    kill_at_rename | bad_out | budget | streaming | golden | compare | separation | npy | npy_diverge | echo_names | \
    metrics_finite | separation_budget | downwash | safety | clearance | staging_namespaces | write_errors | set | notes | \
    test_controller | network_echo | network_run)
    "case_$CASE" "$@" ;;
  *) fail "unknown case '$CASE'" ;;
esac
finish

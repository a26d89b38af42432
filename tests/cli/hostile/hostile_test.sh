#!/usr/bin/env bash
# Hostile and huge inputs: each case must end quickly, within a memory cap, with
# exit 2 and one `FILE:LINE:COLUMN: error: ...` line naming the limit, and nothing written.
#
#   hostile_test.sh SIM WORK CASE [FILE]
#
# CASE file FILE   a committed input of this folder; its leading comments say what to expect:
#                    # expect: LINE:COLUMN TEXT    (the FILE part is FILE itself, or `# file:`)
#                    # command: batch             (run as `formation_sim batch FILE`)
#                    # args: ...                  extra arguments
# CASE NAME        a generated input (long names, /dev/zero, a FIFO, a huge file, huge grids):
#                  see the cases below.
# Every run is capped: `timeout` (20 s) and `prlimit --as` (1 GiB of address space).
set -u -o pipefail
export LC_ALL=C
SIM=$1 WORK=$2 CASE=$3 FILE=${4:-}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
TINY=$(cd "$HERE/../../batch" && pwd)/tiny_scenario.yaml
TIME_LIMIT=20 MEMORY_LIMIT=$((1 << 30))

rm -rf "$WORK" && mkdir -p "$WORK/cwd" "$WORK/in" || exit 1
WORK=$(cd "$WORK" && pwd)
FAILURES=0
fail() { echo "FAIL [$CASE]: $*" >&2; FAILURES=$((FAILURES + 1)); }

# refused EXPECT_FILE PLACE TEXT ARG...: formation_sim ARG... exits 2 within the caps, with one
# stderr line `EXPECT_FILE:PLACE: error: ...TEXT...`, nothing on stdout, nothing written.
refused() {
  local where=$1 place=$2 text=$3 rc line n
  shift 3
  (cd "$WORK/cwd" && timeout -s KILL "$TIME_LIMIT" prlimit --as=$MEMORY_LIMIT -- "$SIM" "$@") \
    >"$WORK/stdout" 2>"$WORK/stderr"
  rc=$?
  [[ $rc -ne 137 ]] || fail "killed: more than $TIME_LIMIT s (the time cap)"
  [[ $rc -ne 134 ]] || fail "aborted (exit 134): out of memory within the $MEMORY_LIMIT-byte cap, or a crash"
  [[ $rc -eq 2 ]] || fail "exit status $rc, expected 2"
  n=$(wc -l <"$WORK/stderr")
  line=$(head -n 1 "$WORK/stderr")
  [[ $n -eq 1 ]] || fail "stderr has $n lines, expected one: $(head -c 500 "$WORK/stderr")"
  [[ $line == "$where:$place: error: "* ]] || fail "stderr does not start with '$where:$place: error: ': $line"
  [[ $line == *"$text"* ]] || fail "stderr does not contain '$text': $line"
  [[ ${#line} -le 400 ]] || fail "the error line is ${#line} characters long"
  # No raw control character reaches the terminal (ESC sequences, BEL): they are escaped.
  ! LC_ALL=C grep -q $'[\x01-\x09\x0b-\x1f\x7f]' "$WORK/stderr" || fail "stderr holds raw control characters: $(od -c "$WORK/stderr" | head -3)"
  [[ ! -s $WORK/stdout ]] || fail "stdout is not empty: $(head -c 200 "$WORK/stdout")"
  local left
  left=$(cd "$WORK/cwd" && find . -mindepth 1 | head -n 3)
  [[ -z $left ]] || fail "files were written: $left"
}

header_value() { sed -n "s/^# $2: //p" "$1" | head -n 1; }
# batch_on BASE: a batch file in $WORK/in whose base scenario is BASE; prints its path.
batch_on() {
  printf 'name: hostile\nscenario: %s\nmonte_carlo:\n  runs: 2\n' "$1" >"$WORK/in/batch.yaml"
  echo "$WORK/in/batch.yaml"
}
long_word() { head -c "$1" /dev/zero | tr '\0' "$2"; }

case "$CASE" in
  file)
    expect=$(header_value "$FILE" expect)
    [[ -n $expect ]] || { echo "$FILE has no '# expect:' line" >&2; exit 1; }
    where=$(header_value "$FILE" file)
    [[ -z $where ]] || where=$(dirname "$FILE")/$where
    args=$(header_value "$FILE" args)
    if [[ $(header_value "$FILE" command) == batch ]]; then
      # shellcheck disable=SC2086
      refused "${where:-$FILE}" "${expect%% *}" "${expect#* }" batch "$FILE" $args
    else
      # shellcheck disable=SC2086
      refused "${where:-$FILE}" "${expect%% *}" "${expect#* }" "$FILE" $args
    fi ;;
  long_name)  # row 2: a 30,000-character name (std::regex_match overflowed the stack)
    { echo "name: $(long_word 30000 a)x y"; sed 1,2d "$TINY"; } >"$WORK/in/s.yaml"
    refused "$WORK/in/s.yaml" 1:7 "name: expected letters, digits, '_' or '-' only" "$WORK/in/s.yaml" ;;
  long_batch_name)
    printf 'name: %sx y\nscenario: %s\nmonte_carlo: {runs: 2}\n' "$(long_word 30000 b)" "$TINY" >"$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 1:7 "name: expected letters, digits, '_' or '-' only" batch "$WORK/in/b.yaml" ;;
  long_grid_key)
    # An explicit key ('? KEY'): an implicit one is limited to 1024 characters by YAML itself.
    printf 'name: g\nscenario: %s\ngrid:\n  ? %s.x y\n  : [1, 2]\n' "$TINY" "$(long_word 30000 c)" >"$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 4:5 "is not a dotted scenario key" batch "$WORK/in/b.yaml" ;;
  series_comma_line)  # a series file of one 64 MiB line of commas: counted, not split into 67 million fields
    printf 'name: commas\nduration: 2.0\nsettle_time: 0.5\ndt: 0.01\nleader: {type: hover, position: [0, 0, 5], yaw: 0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\nwind:\n  - {type: series, file: w.csv, kind: force}\n' >"$WORK/in/s.yaml"
    { printf 't,x,y,z\n0,0,0,0\n'; head -c $((64 * 1024 * 1024 - 100)) /dev/zero | tr '\0' ','; echo; } >"$WORK/in/w.csv"
    refused "$WORK/in/w.csv" 3:5 "wind[0]: expected 4 values (t,x,y,z), got 67108765" "$WORK/in/s.yaml"
    # The header line too: at most one field more than the widest header is kept.
    { head -c $((64 * 1024 * 1024 - 100)) /dev/zero | tr '\0' ','; echo; echo 0,0,0,0; } >"$WORK/in/w.csv"
    refused "$WORK/in/w.csv" 1:1 "wind[0]: expected the header t,x,y,z, got ',,,,,," "$WORK/in/s.yaml" ;;
  load_out_of_memory)  # memory exhausted while loading (a valid 1,000,000-row series under a 60 MB cap): exit 1, one line
    printf 'name: big\nduration: 2.0\nsettle_time: 0.5\ndt: 0.01\nleader: {type: hover, position: [0, 0, 5], yaw: 0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\nwind:\n  - {type: series, file: w.csv, kind: force}\n' >"$WORK/in/s.yaml"
    awk 'BEGIN { print "t,x,y,z"; for (i = 0; i < 1000000; ++i) printf "%d.%03d,0,0,0\n", i / 1000, i % 1000 }' >"$WORK/in/w.csv"
    (cd "$WORK/cwd" && timeout -s KILL "$TIME_LIMIT" prlimit --as=60000000 -- "$SIM" "$WORK/in/s.yaml" --out o --quiet) \
      >"$WORK/stdout" 2>"$WORK/stderr"
    rc=$?
    [[ $rc -ne 134 ]] || fail "aborted (exit 134): std::bad_alloc while loading reached std::terminate"
    [[ $rc -eq 1 ]] || fail "exit status $rc, expected 1"
    [[ $(cat "$WORK/stderr") == "formation_sim: error: out of memory" ]] || fail "stderr is not the one out-of-memory line: $(head -c 300 "$WORK/stderr")"
    [[ -z $(cd "$WORK/cwd" && find . -mindepth 1 | head -n 3) ]] || fail "files were written" ;;
  nul_in_value)  # a NUL byte in a quoted value is escaped as \x00: the message is not cut there
    printf 'name: nul\nduration: 2.0\nsettle_time: 0.5\ndt: 0.01\nleader: {type: hover, position: [0, 0, 5], yaw: 0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\nwind:\n  - {type: series, file: w.csv, kind: force}\n' >"$WORK/in/s.yaml"
    printf 't,x,y,z\n0,1\0,2,3\n1,2,3,4\n' >"$WORK/in/w.csv"
    refused "$WORK/in/w.csv" 2:3 "wind[0]: column x: expected a number, got '1\\x00'" "$WORK/in/s.yaml"
    [[ $(cat "$WORK/stderr") == *"got '1\\x00'" ]] || fail "the message does not end with the quoted value: $(cat -A "$WORK/stderr")"
    sed '1s/.*/name: "a\\0b\\x07c"/; /^wind:/,$d' "$WORK/in/s.yaml" >"$WORK/in/n.yaml"
    refused "$WORK/in/n.yaml" 1:7 "name: expected letters, digits, '_' or '-' only, got 'a\\x00b\\x07c'" "$WORK/in/n.yaml" ;;
  dev_zero)  # row 7: endless devices, FIFOs and huge files, as a scenario and as a base scenario
    refused /dev/zero 1:1 "not a regular file" /dev/zero ;;
  fifo)
    mkfifo "$WORK/in/fifo.yaml"
    refused "$WORK/in/fifo.yaml" 1:1 "not a regular file" "$WORK/in/fifo.yaml" ;;
  huge_file)
    { sed -n 1,30p "$TINY"; head -c $((5 << 20)) /dev/zero | tr '\0' '#'; } >"$WORK/in/huge.yaml"
    refused "$WORK/in/huge.yaml" 1:1 "above the limit of 4194304 bytes" "$WORK/in/huge.yaml" ;;
  base_dev_zero)
    b=$(batch_on /dev/zero)
    refused "$b" 2:11 "not a regular file" batch "$b" ;;
  base_fifo)
    mkfifo "$WORK/in/fifo.yaml"
    b=$(batch_on fifo.yaml)
    refused "$b" 2:11 "not a regular file" batch "$b" ;;
  base_huge)
    head -c $((5 << 20)) /dev/zero | tr '\0' '#' >"$WORK/in/huge.yaml"
    b=$(batch_on huge.yaml)
    refused "$b" 2:11 "above the limit of 4194304 bytes" batch "$b" ;;
  batch_file_fifo)
    mkfifo "$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 1:1 "not a regular file" batch "$WORK/in/b.yaml" ;;
  grid_1e6)  # row 8: a 1000 x 1000 grid: 200 s and 1.4 GB of silent loading before any run
    values=$(seq -s ', ' 1 1000)
    printf 'name: g\nscenario: %s\ngrid:\n  gains.rbf.neurons: [%s]\n  seed_not_used.x: [%s]\n' "$TINY" "$values" "$values" >"$WORK/in/b.yaml"
    sed -i 's/seed_not_used.x/gains.mpc.horizon/' "$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 5:3 "grid: more than 10000 grid points (at 'grid.gains.mpc.horizon'), above the limit of 10000" batch "$WORK/in/b.yaml" ;;
  long_name_no_out)  # a valid name of 200,000 letters and no --out: results/<name>/ cannot be created
    { echo "name: $(long_word 200000 b)"; sed 1,2d "$TINY"; } >"$WORK/in/s.yaml"
    refused "$WORK/in/s.yaml" 1:7 "name: at most 200 characters (it names a folder), got 200000" "$WORK/in/s.yaml"
    # 200 characters load (refused only by the step budget, at duration), 201 do not.
    { echo "name: $(long_word 200 b)"; sed 1,2d "$TINY"; } >"$WORK/in/s200.yaml"
    refused "$WORK/in/s200.yaml" 2:11 "above the budget of 1 steps (--max-steps)" "$WORK/in/s200.yaml" --max-steps 1
    { echo "name: $(long_word 201 b)"; sed 1,2d "$TINY"; } >"$WORK/in/s201.yaml"
    refused "$WORK/in/s201.yaml" 1:7 "name: at most 200 characters" "$WORK/in/s201.yaml" ;;
  long_out)  # an --out of 100,000 characters: one short line (exit 1: the folder cannot be made)
    (cd "$WORK/cwd" && timeout -s KILL "$TIME_LIMIT" "$SIM" "$TINY" --out "$(long_word 100000 d)/x" --quiet) \
      >"$WORK/stdout" 2>"$WORK/stderr"
    rc=$?
    [[ $rc -eq 1 ]] || fail "exit status $rc, expected 1"
    [[ $(wc -l <"$WORK/stderr") -eq 1 ]] || fail "stderr is not one line: $(head -c 300 "$WORK/stderr")"
    line=$(head -n 1 "$WORK/stderr")
    [[ $line == "formation_sim: error: cannot "*"..."* ]] || fail "not a shortened error line: ${line:0:300}"
    [[ ${#line} -le 400 ]] || fail "the error line is ${#line} characters long" ;;
  integer_keys)  # every integer key of docs/INTERFACES.md "Limits", past each end, at 2^31, 2^32 + 50, -1
    doc=$(cd "$HERE/../../.." && pwd)/docs/INTERFACES.md
    keys=$(sed -n '/^- Limits/,/^- Command line/p' "$doc" | grep -oE '(batch )?`[a-z_.]+` -?[0-9]+\.\.[0-9]+' | tr -d '`' | awk '!seen[$0]++')
    [[ $(echo "$keys" | grep -c .) -ge 9 ]] || fail "found $(echo "$keys" | grep -c .) integer keys in $doc, expected at least 9: $keys"
    printf 'name: one\nduration: 0.02\ndt: 0.01\nsettle_time: 0.0\nleader: {type: hover, position: [0, 0, 5], yaw: 0.0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\n' >"$WORK/in/one.yaml"
    # One line per case: batch(0/1) key min max value inside(0/1), the arithmetic on 64-bit
    # values done once (Debian's python3: bash's arithmetic stops at 2^63 - 1).
    cases=$(echo "$keys" | /usr/bin/python3 -c '
import sys
for line in sys.stdin:
    line = line.strip()
    if not line: continue
    batch = line.startswith("batch ")
    key, rng = line[6:].split() if batch else line.split()
    lo, hi = map(int, rng.split(".."))
    for v in dict.fromkeys([lo - 1, hi + 1, 2**31, 2**32 + 50, -1, hi]):
        print(int(batch), key, lo, hi, v, int(lo <= v <= hi))')
    while read -r batch key min max v inside; do
      if [[ $batch -eq 1 ]]; then
        if [[ $key == monte_carlo.runs ]]; then body="monte_carlo:\n  runs: $v\n"; place=4:9
        else body="$key: $v\nmonte_carlo:\n  runs: 2\n"; place=3:$((${#key} + 3)); fi
        printf "name: walk\nscenario: one.yaml\n$body" >"$WORK/in/b.yaml"
        if [[ $inside -eq 1 ]]; then
          [[ $key == monte_carlo.runs ]] || place=5:9
          refused "$WORK/in/b.yaml" "$place" "above the budget of 1 steps (--max-steps)" batch "$WORK/in/b.yaml" --max-steps 1
        else
          refused "$WORK/in/b.yaml" "$place" "$key: expected an integer from $min to $max, got $v" batch "$WORK/in/b.yaml"
        fi
        continue
      fi
      # A scenario: the key at its dotted place (one.yaml has none of them), and as a grid value.
      IFS=. read -r -a parts <<<"$key"
      yaml="" indent=""
      for ((k = 0; k < ${#parts[@]} - 1; ++k)); do yaml+="$indent${parts[k]}:\n"; indent+="  "; done
      yaml+="$indent${parts[-1]}: $v\n"
      { cat "$WORK/in/one.yaml"; printf "$yaml"; } >"$WORK/in/s.yaml"
      place="$((8 + ${#parts[@]} - 1)):$((${#indent} + ${#parts[-1]} + 3))"
      if [[ $inside -eq 1 ]]; then  # loads: refused only by the step budget, at duration
        refused "$WORK/in/s.yaml" 2:11 "above the budget of 1 steps (--max-steps)" "$WORK/in/s.yaml" --max-steps 1
      else
        refused "$WORK/in/s.yaml" "$place" "$key: expected an integer from $min to $max, got $v" "$WORK/in/s.yaml"
        if [[ $key != seed ]]; then  # a grid value (the seed is the runner's)
          printf "name: walk\nscenario: one.yaml\ngrid:\n  $key: [$v]\n" >"$WORK/in/g.yaml"
          refused "$WORK/in/g.yaml" "4:$((${#key} + 6))" "grid.$key: value 1 ($v): " batch "$WORK/in/g.yaml"
        fi
      fi
    done <<<"$cases" ;;
  grid_large_base)  # a 1000-value grid over a base of 9,000 scene boxes (within their limit of 10,000): each point loads the whole base
    { cat "$TINY"; echo "scene:"; echo "  boxes:"; for i in $(seq 1 9000); do echo "    - {name: b$i, min: [0, 0, 0], max: [1, 1, 1]}"; done; } >"$WORK/in/base.yaml"
    printf 'name: g\nscenario: base.yaml\ngrid:\n  plant.mass: [%s]\n' "$(seq -s ', ' 1 1000)" >"$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 4:3 "grid: 1000 grid points over a base scenario of" batch "$WORK/in/b.yaml" ;;
  batch_1e8_draws)  # 1e8 one-step runs with a key draw: within 1e10 steps, hours of loading
    printf 'name: one\nduration: 0.01\ndt: 0.01\nsettle_time: 0.0\nleader: {type: hover, position: [0, 0, 5], yaw: 0.0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\n' >"$WORK/in/one.yaml"
    printf 'scenario: one.yaml\nseed: 1\nmonte_carlo:\n  runs: 100000000\n  draws:\n    vehicle.mass: {uniform: [0.6, 0.8]}\n' >"$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 4:9 "monte_carlo.runs: the batch takes 1e+08 steps and 100000000 runs, each costing about" batch "$WORK/in/b.yaml" ;;
  boxes_substeps)  # 10,000 boxes checked at each of 10,000 substeps of 3 UAVs: 15,000 steps, 1.5e10 box checks (hours)
    { echo "name: boxes"; echo "duration: 50.0"; echo "dt: 0.01"; echo "attitude_substeps: 10000"; echo "settle_time: 0.5"
      echo "output_dt: 10.0"; echo "leader: {type: hover, position: [0, 0, 0], yaw: 0}"
      echo "formation: {offsets: [[0, 0, 0], [1, 0, 0], [0, 1, 0]], initial_positions: [[0, 0, 5], [1, 0, 5], [0, 1, 5]]}"
      echo "controllers: [bsmc]"; echo "scene:"; echo "  boxes:"
      awk 'BEGIN { for (b = 0; b < 10000; ++b) printf "    - {min: [%d, %d, 0], max: [%d, %d, 1]}\n", 1000 + (b % 100) * 3, 1000 + int(b / 100) * 3, 1001 + (b % 100) * 3, 1001 + int(b / 100) * 3 }'
    } >"$WORK/in/s.yaml"
    refused "$WORK/in/s.yaml" 2:11 "duration: the run takes 15000 steps (3 runs x 5000), about 1.5e+10 weighted (1.5e+10 for scene.boxes: 10000 boxes checked at every substep of every UAV (attitude_substeps 10000))" "$WORK/in/s.yaml" ;;
  downwash_pairs)  # 1000 UAVs in each other's wakes over 10,000 s: 1e9 steps (within 1e10), 5e11 pair evaluations (hours)
    { echo "name: dw"; echo "duration: 10000.0"; echo "dt: 0.01"; echo "settle_time: 0.5"; echo "output_dt: 5000.0"
      echo "plant: {downwash: {range: 1e6, wake_radius: 100}}"; echo "leader: {type: hover, position: [0, 0, 0], yaw: 0}"
      awk 'BEGIN { printf "formation:\n  offsets: ["; for (i = 0; i < 1000; ++i) printf "%s[%g, %g, %g]", i ? ", " : "", (i % 10) * 0.5, (int(i / 10) % 10) * 0.5, int(i / 100) * 0.5
                   printf "]\n  initial_positions: ["; for (i = 0; i < 1000; ++i) printf "%s[%g, %g, %g]", i ? ", " : "", (i % 10) * 0.5, (int(i / 10) % 10) * 0.5, 5 + int(i / 100) * 0.5
                   printf "]\n" }'
      echo "controllers: [bsmc]"; } >"$WORK/in/s.yaml"
    refused "$WORK/in/s.yaml" 2:11 "(2.5e+10 for plant.downwash: 5e+05 pairs of UAVs evaluated at every substep (attitude_substeps 1)), above the budget of 10000000000 steps" "$WORK/in/s.yaml" ;;
  batch_series_rows)  # 100,000 runs with a key draw over a base with a 200,000-row series file: each run parses it twice (hours before the first run)
    awk 'BEGIN { print "t,x,y,z"; for (i = 0; i < 200000; ++i) printf "%d.%03d,0,0,0\n", int(i / 1000), i % 1000 }' >"$WORK/in/w.csv"
    printf 'name: base_big\nduration: 0.02\nsettle_time: 0.01\ndt: 0.01\nleader: {type: hover, position: [0, 0, 5], yaw: 0}\nformation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\nwind:\n  - {type: series, file: w.csv, kind: force}\n' >"$WORK/in/base.yaml"
    printf 'name: b1e5\nscenario: base.yaml\nmonte_carlo:\n  runs: 100000\n  draws:\n    gains.position.lambda: {uniform: [2, 4]}\n' >"$WORK/in/b.yaml"
    refused "$WORK/in/b.yaml" 4:9 "record, and 2e+05 to parse its series' 2e+05 rows twice (2.06e+10 in all)" batch "$WORK/in/b.yaml" ;;
  *) echo "unknown case '$CASE'" >&2; exit 1 ;;
esac
if [[ $FAILURES -gt 0 ]]; then
  echo "$FAILURES check(s) failed; kept $WORK" >&2
  exit 1
fi
rm -rf "$WORK"
echo "PASS [$CASE]"

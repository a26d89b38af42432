#!/usr/bin/env bash
# Hostile and huge inputs (issue 12): each case must end quickly, within a memory cap, with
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
  *) echo "unknown case '$CASE'" >&2; exit 1 ;;
esac
if [[ $FAILURES -gt 0 ]]; then
  echo "$FAILURES check(s) failed; kept $WORK" >&2
  exit 1
fi
rm -rf "$WORK"
echo "PASS [$CASE]"

# What the ctest drivers of formation_sim's subcommands share (tests/batch/batch_test.sh,
# tests/tune/tune_test.sh), sourced by them after they set prog (the script's name) and here
# (its folder): their arguments `CASE FORMATION_SIM WORK_DIR [ARG]` read into case_name, bin,
# work and arg, and the helpers below.

[ $# -ge 3 ] || { echo "usage: $prog CASE FORMATION_SIM WORK_DIR [ARG]" >&2; exit 2; }
case_name="$1"
bin="$2"
work="$3"
arg="${4:-}"

fail() { echo "$prog $case_name: FAIL: $*" >&2; exit 1; }
same() {  # same FILE_A FILE_B
  cmp -s "$1" "$2" || { diff "$1" "$2" | head -5 >&2; fail "$1 and $2 differ"; }
}
one_error_line() {  # one_error_line STDERR_FILE PATTERN
  local lines
  lines=$(wc -l < "$1")
  [ "$lines" -eq 1 ] || { cat "$1" >&2; fail "expected one line on stderr, got $lines"; }
  grep -Eq "$2" "$1" || { cat "$1" >&2; fail "stderr does not match /$2/"; }
}
# bad_input SUBCOMMAND: `formation_sim SUBCOMMAND $here/bad/$arg.yaml`, whose first line is
# `# expect: LINE:COLUMN: TEXT`, exits 2 with one error line at FILE:LINE:COLUMN that contains
# TEXT, and writes nothing (no output folder, nothing on stdout).
bad_input() {
  local file expect place text status line
  file="$here/bad/$arg.yaml"
  [ -f "$file" ] || fail "no $file"
  expect=$(sed -n '1s/^# expect: //p' "$file")
  [ -n "$expect" ] || fail "$file has no '# expect: LINE:COLUMN: TEXT' first line"
  place="${expect%%: *}"
  text="${expect#*: }"
  set +e
  "$bin" "$1" "$file" --out "$work/out" 2> "$work/err.txt" > "$work/out.txt"
  status=$?
  set -e
  [ $status -eq 2 ] || { cat "$work/err.txt" >&2; fail "exit $status, expected 2"; }
  one_error_line "$work/err.txt" "^[^:]+:[0-9]+:[0-9]+: error: "
  line=$(cat "$work/err.txt")
  [ "${line%%: error: *}" = "$file:$place" ] || fail "reported at '${line%%: error: *}', expected '$file:$place'"
  grep -qF -- "$text" "$work/err.txt" || fail "the message '$line' does not contain '$text'"
  [ ! -e "$work/out" ] || fail "an output folder was written"
  [ ! -s "$work/out.txt" ] || fail "something was printed on stdout"
}

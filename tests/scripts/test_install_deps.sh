#!/usr/bin/env bash
# ctest driver for scripts/install_deps.sh's package sets (its --list option: nothing installed).
#
#   tests/scripts/test_install_deps.sh
#
# Checks one install line per purpose: --program is exactly what formation_sim needs, --plots
# exactly Debian's python3, matplotlib and numpy, the default everything (the 3-D viewer's
# packages included, --no-viewer and the other opt-outs leaving theirs out), no package listed
# twice; usage errors are one line on stderr with exit status 2. Where apt's package lists are
# present, every package of the default set must have an installation candidate (a misspelt
# name fails here, not on a fresh CI machine).
set -euo pipefail

prog=test_install_deps.sh
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
script="$here/../../scripts/install_deps.sh"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
failures=0
fail() { echo "$prog: FAIL: $*" >&2; failures=$((failures + 1)); }

list() { bash "$script" --list "$@"; }
expect_set() {  # WHAT EXPECTED -- OPTIONS...
  local what="$1" want="$2" got
  shift 2
  got="$(list "$@")" || { fail "$what: --list $* exited with $?"; return; }
  if [ "$got" = "$want" ]; then echo "$prog: ok: $what: $got"; else fail "$what: got '$got', expected '$want'"; fi
}
has() { [[ " $1 " == *" $2 "* ]]; }

program="cmake g++ make libeigen3-dev libyaml-cpp-dev libjs-three"
plots="python3 python3-matplotlib python3-numpy"
viewer="chromium libjs-three ffmpeg python3-pil python3-yaml jupyter-nbconvert python3-nbconvert python3-ipykernel"
expect_set "--program" "$program" --program
expect_set "--plots" "$plots" --plots
expect_set "--program --plots" "$program $plots" --program --plots
expect_set "--plots --program" "$program $plots" --plots --program

all="$(list)"
for p in $program $plots $viewer catch2 pybind11-dev python3-pytest gcc-arm-none-eabi qemu-system-arm parallel libnlopt-cxx-dev; do
  has "$all" "$p" || fail "the default set lacks $p"
done
dups="$(tr ' ' '\n' <<<"$all" | sort | uniq -d | tr '\n' ' ')"
[ -z "$dups" ] || fail "the default set lists twice: $dups"
[ "$(list --plot)" = "$all" ] || fail "--plot (the default, for older instructions) changes the set"

no_viewer="$(list --no-viewer)"
for p in $viewer; do has "$program" "$p" && continue; has "$no_viewer" "$p" && fail "--no-viewer keeps $p"; done
has "$no_viewer" python3-matplotlib || fail "--no-viewer drops the plotting packages"
no_plot="$(list --no-plot)"
has "$no_plot" python3-matplotlib && fail "--no-plot keeps python3-matplotlib"
has "$no_plot" chromium || fail "--no-plot drops the viewer"
has "$(list --no-python)" pybind11-dev && fail "--no-python keeps pybind11-dev"
has "$(list --no-cortex-m7)" qemu-system-arm && fail "--no-cortex-m7 keeps qemu-system-arm"
echo "$prog: ok: the default set and its opt-outs"

expect_usage_error() {  # WHAT PATTERN -- OPTIONS...
  local what="$1" pattern="$2" st=0 lines
  shift 2
  bash "$script" "$@" >"$scratch/out" 2>"$scratch/err" || st=$?
  lines=$(wc -l <"$scratch/err" | tr -d ' ')
  [ "$st" -eq 2 ] || fail "$what: exit status $st, expected 2"
  [ "$lines" -eq 1 ] || { fail "$what: $lines lines on stderr, expected 1"; sed 's/^/    /' "$scratch/err" >&2; }
  grep -q "^install_deps.sh: .*$pattern" "$scratch/err" || fail "$what: stderr does not say '$pattern': $(cat "$scratch/err")"
  [ -s "$scratch/out" ] && fail "$what: wrote to stdout: $(cat "$scratch/out")"
  echo "$prog: ok: $what -> $(cat "$scratch/err")"
}
expect_usage_error "unknown option" "unknown option '--plotz'.*--plots" --plotz
expect_usage_error "--plots --no-plot" "contradict" --plots --no-plot

# Every name is one Debian can install (where apt's lists are there to ask).
if command -v apt-cache >/dev/null 2>&1 && apt-cache policy cmake 2>/dev/null | grep -q 'Candidate: [^(]'; then
  # shellcheck disable=SC2086
  apt-cache policy $all >"$scratch/policy" 2>/dev/null || true
  for p in $all; do
    cand="$(awk -v p="$p:" '$1 == p {f = 1; next} f && /^[^ ]/ {f = 0} f && $1 == "Candidate:" {print $2; exit}' "$scratch/policy")"
    if [ -z "$cand" ] || [ "$cand" = "(none)" ]; then fail "$p: no installation candidate (apt-cache policy $p)"; fi
  done
  echo "$prog: ok: every package of the default set has an installation candidate"
else
  echo "$prog: note: apt's package lists are absent: the package names were not checked against them"
fi

if [ "$failures" -gt 0 ]; then
  echo "$prog: $failures check(s) failed" >&2
  exit 1
fi
echo "$prog: PASS"

#!/usr/bin/env bash
# Regenerates the golden summaries of the regression tests (ctest: cli_golden_*):
#
#   scripts/update_goldens.sh --yes [BUILD_DIR]
#
# For every scenario of config/ (config/*.yaml and config/*/*.yaml, not config/batch/ nor config/tune/) it runs
# BUILD_DIR/apps/formation_sim (default BUILD_DIR: build) and stores
#   config/NAME.yaml     -> tests/golden/config_NAME.csv    (its summary.csv)
#   config/SUB/NAME.yaml -> tests/golden/SUB_NAME.csv          and .status (its exit status)
# A run that diverges (exit status 3) is a golden like any other: the status is recorded.
# Any other status stops the script with nothing changed.
#
# It refuses to run without --yes: a golden is the project's record of its results, and every
# change to one must be reviewed (git diff tests/golden) and justified in the commit message.
# Exit status: 0 done; 2 usage or missing pieces; 1 a run failed.
set -euo pipefail

prog=update_goldens.sh
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
yes=0
build=""
die() { local status="$1"; shift; echo "$prog: error: $*" >&2; exit "$status"; }
usage() { echo "usage: $prog --yes [BUILD_DIR]"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --yes) yes=1; shift ;;
    -h|--help) usage; sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die 2 "unknown option '$1' ($(usage))" ;;
    *) [ -z "$build" ] || die 2 "more than one build folder given ($(usage))"; build="$1"; shift ;;
  esac
done
[ "$yes" = 1 ] || die 2 "this rewrites the goldens in tests/golden/; if that is what you want, run it with --yes ($(usage))"
build="${build:-$root/build}"
sim="$build/apps/formation_sim"
[ -x "$sim" ] || die 2 "no formation_sim at $sim (build it first, or give the build folder)"

golden="$root/tests/golden"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/new"

shopt -s nullglob
count=0
for f in "$root"/config/*.yaml "$root"/config/*/*.yaml; do
  sub="$(basename "$(dirname "$f")")"
  [ "$sub" = batch ] && continue
  [ "$sub" = tune ] && continue  # tune files (formation_sim tune), not scenarios
  name="${sub}_$(basename "$f" .yaml)"
  status=0
  "$sim" "$f" --quiet --out "$scratch/run/$name" 2>"$scratch/$name.stderr" || status=$?
  if [ "$status" != 0 ] && [ "$status" != 3 ]; then
    cat "$scratch/$name.stderr" >&2
    die 1 "formation_sim exited with status $status on ${f#"$root"/}; no golden was changed"
  fi
  cp "$scratch/run/$name/summary.csv" "$scratch/new/$name.csv"
  echo "$status" >"$scratch/new/$name.status"
  printf '%-28s <- %s (exit status %s)\n' "$name.csv" "${f#"$root"/}" "$status" >&2
  count=$((count + 1))
done
[ "$count" -gt 0 ] || die 2 "no scenario found under $root/config"

mkdir -p "$golden"
cp "$scratch"/new/* "$golden"/
for g in "$golden"/*.csv; do
  [ -f "$scratch/new/$(basename "$g")" ] ||
    echo "$prog: note: ${g#"$root"/} has no scenario in config/ any more; remove it if that is intended" >&2
done

cat >&2 <<EOF

################################################################################
##  $prog REWROTE $count GOLDEN SUMMARIES in tests/golden/.
##  Review the change before committing it:   git diff --stat tests/golden
##                                            git diff tests/golden
##  and justify EVERY changed number in the commit message (what changed in the
##  model or the scenario, and why the new values are right).
################################################################################
EOF

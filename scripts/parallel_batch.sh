#!/usr/bin/env bash
# Runs a formation_sim batch as N shards with GNU parallel, on this machine or over ssh, then
# merges the shards into the single-machine outputs.
#
#   scripts/parallel_batch.sh BATCH.yaml OUT_DIR N [--hosts HOST,HOST,...] [--jobs-per-shard J]
#
# Each shard I (1..N) runs
#   formation_sim batch BATCH.yaml --shard I/N --out OUT_DIR/shard-I --jobs J --quiet
# and at the end
#   formation_sim merge OUT_DIR/shard-* --out OUT_DIR
# writes OUT_DIR/runs.csv and OUT_DIR/aggregate.csv, byte for byte what one run without shards
# writes. Locally the N shards run at once (J defaults to the CPUs / N, at least 1); one
# formation_sim with --jobs would do the same on one machine: shards are for several machines.
#
# Over ssh (--hosts a,b,c): GNU parallel starts the shards on those hosts (one shard at a time
# per host unless SLOTS_PER_HOST is set; J defaults to 1 per shard there, set --jobs-per-shard
# to the hosts' cores). Each host must see the same paths: this folder, BATCH.yaml, its base
# scenario and OUT_DIR on a shared file system (NFS), and formation_sim at the same path (or on
# PATH); the merge runs here. Without a shared file system, copy the shard folders back
# (e.g. with rsync) and run the merge by hand.
#
# Interrupted? Run the same command again: every shard skips the runs it has finished.
# Environment: FORMATION_SIM   the program (default: formation_sim on PATH, else
#                              build/apps/formation_sim of this repository)
#              SLOTS_PER_HOST  shards at once per ssh host (default 1)
# Needs GNU parallel (the moreutils "parallel" is another program and is refused).
# Exit status: 0 done; 2 usage; 1 a shard or the merge failed.
set -euo pipefail

prog=parallel_batch.sh
script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$script_dir/.." && pwd)"
die() { local status="$1"; shift; echo "$prog: error: $*" >&2; exit "$status"; }
usage="usage: $prog BATCH.yaml OUT_DIR N [--hosts HOST,HOST,...] [--jobs-per-shard J]"

[ $# -ge 3 ] || die 2 "$usage"
batch="$1"
out="$2"
n="$3"
shift 3
hosts=""
per_shard=""
while [ $# -gt 0 ]; do
  case "$1" in
    --hosts) { [ $# -ge 2 ] && [ -n "$2" ]; } || die 2 "--hosts needs a list"; hosts="$2"; shift 2 ;;
    --jobs-per-shard) [ $# -ge 2 ] || die 2 "--jobs-per-shard needs a number"; per_shard="$2"; shift 2 ;;
    *) die 2 "unknown argument '$1' ($usage)" ;;
  esac
done
[[ "$n" =~ ^[1-9][0-9]*$ ]] || die 2 "N: expected a number of shards >= 1, got '$n'"
[ -z "$per_shard" ] || [[ "$per_shard" =~ ^[1-9][0-9]*$ ]] || die 2 "--jobs-per-shard: expected a number >= 1"
[ -f "$batch" ] || die 2 "no batch file $batch"
if ! command -v parallel > /dev/null || ! parallel --version 2> /dev/null | grep -q GNU; then
  die 2 "GNU parallel is not installed (Debian: apt-get install parallel)"
fi

bin="${FORMATION_SIM:-}"
if [ -z "$bin" ]; then
  if command -v formation_sim > /dev/null; then bin="$(command -v formation_sim)"; else bin="$root/build/apps/formation_sim"; fi
fi
[ -x "$bin" ] || die 2 "formation_sim not found at '$bin': build it or set FORMATION_SIM"

# Absolute paths, so that the command means the same on every host.
abs() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
batch="$(abs "$batch")"
out="$(abs "$out")"
case "$bin" in */*) bin="$(abs "$bin")" ;; esac
mkdir -p "$out"

if [ -z "$hosts" ]; then
  cpus=$(nproc 2> /dev/null || echo 1)
  [ -n "$per_shard" ] || per_shard=$(( cpus / n > 0 ? cpus / n : 1 ))
  where=(--jobs "$n")
else
  [ -n "$per_shard" ] || per_shard=1
  where=(--sshlogin "$hosts" --jobs "${SLOTS_PER_HOST:-1}")
fi

# -q: the command's words reach formation_sim as they are (paths with spaces included);
# --halt now,fail=1: one failed shard stops the others (their finished runs are kept).
parallel -q "${where[@]}" --halt now,fail=1 --tagstring 'shard {}' \
  "$bin" batch "$batch" --shard "{}/$n" --out "$out/shard-{}" --jobs "$per_shard" --quiet \
  ::: $(seq 1 "$n") || die 1 "a shard failed (run the same command again to resume)"

shards=()
for i in $(seq 1 "$n"); do shards+=("$out/shard-$i"); done
"$bin" merge "${shards[@]}" --out "$out" || die 1 "the merge failed"

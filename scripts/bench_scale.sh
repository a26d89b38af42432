#!/usr/bin/env bash
# How formation_sim scales with the number of UAVs flown together: 10, 100 and 1000 UAVs on the
# realistic plant (config/realistic/scenario1.yaml's vehicle, rotors, drag, mass and inertia
# errors, sensors, robust attitude design; no wind), offsets on a grid 2 m apart about a hovering
# leader, each UAV starting on its reference, 10 s (dt 0.01, 5 attitude substeps), controllers:
# [bsmc], `--format npy`. Three cases:
#   none       no downwash, no network (each UAV flown on its own, one job per UAV)
#   downwash   plant.downwash: true (the UAVs flown together, substep by substep)
#   network    downwash and a 5 m neighbour link (network: {neighbours: {rate: 20, range: 5}});
#              skipped, with the program's message, when the binary refuses the key
# Each case is timed over whole formation_sim processes (/usr/bin/time: wall, user + system CPU,
# peak resident memory), the median of --reps runs, and printed as one Markdown row: per-UAV
# step time (CPU / (UAVs x 1000 steps)), the real-time factor (10 s simulated / wall time; and
# from the CPU time on the threads the run can use: every core for UAVs flown on their own, one
# for UAVs flown together, the one job of a controller; on a machine shared with other work the
# wall time mostly measures the wait for a core, the CPU figure does not), the
# exit status, the peak memory, and the program's own count of the run's steps (the budget it
# checks before the run, at most --max-steps, 1e10 by default; the outputs' estimate is checked
# against --max-output, 2G by default: a run past either exits 2 and is shown skipped).
#
#   scripts/bench_scale.sh [--bin PROGRAM] [--reps N] [--uavs "10 100 1000"] [--layout plane|lattice]
#                          [--cases "none downwash network"] [--work DIR] [--threads N]
#
#   --bin PROGRAM   formation_sim to time (default build/apps/formation_sim)
#   --reps N        runs per figure, the median kept (default 3)
#   --layout        plane: the UAVs on a square grid in one horizontal plane (default); lattice:
#                   a cube of layers 2 m apart (every UAV in the wakes of those above it)
#   --threads N     formation_sim --threads (default: the program's, every core)
#   --work DIR      where the scenarios and outputs go (default: a temporary folder, removed)
# Built by nothing and run by nobody but its user (not a ctest test, not in CI): the figures
# depend on the machine and on what else runs on it; the load average is printed with them.
set -euo pipefail

prog=bench_scale.sh
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build/apps/formation_sim"
reps=3
uavs="10 100 1000"
layout=plane
cases="none downwash network"
work=""
threads=""
die() { echo "$prog: error: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) [ $# -ge 2 ] || die "--bin needs a program"; bin="$2"; shift 2 ;;
    --reps) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--reps needs a positive integer"; reps="$2"; shift 2 ;;
    --uavs) [[ "${2:-}" =~ ^[0-9\ ]+$ ]] || die "--uavs needs counts, e.g. \"10 100 1000\""; uavs="$2"; shift 2 ;;
    --layout) [[ "${2:-}" =~ ^(plane|lattice)$ ]] || die "--layout needs plane or lattice"; layout="$2"; shift 2 ;;
    --cases) [[ "${2:-}" =~ ^((none|downwash|network)\ ?)+$ ]] || die "--cases needs some of none downwash network"; cases="$2"; shift 2 ;;
    --threads) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--threads needs a positive integer"; threads="$2"; shift 2 ;;
    --work) [ $# -ge 2 ] || die "--work needs a folder"; work="$2"; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown argument '$1'" ;;
  esac
done
[ -x "$bin" ] || die "no program at $bin (build it: cmake --build build --target formation_sim, or give --bin)"
[ -x /usr/bin/time ] || die "needs /usr/bin/time (Debian package time)"
for n in $uavs; do [ "$n" -ge 1 ] && [ "$n" -le 1000 ] || die "--uavs: $n is not in 1..1000 (the program's limit)"; done
if [ -z "$work" ]; then
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"

duration=10
steps=1000  # duration / dt

# The scenario of n UAVs for one case, to stdout.
scenario() {
  local n="$1" case="$2" a=1 i x y z offsets="" starts="" alt=20
  if [ "$layout" = plane ]; then
    while [ $((a * a)) -lt "$n" ]; do a=$((a + 1)); done
  else
    while [ $((a * a * a)) -lt "$n" ]; do a=$((a + 1)); done
  fi
  for ((i = 0; i < n; i++)); do
    x=$(( 2 * (i % a) - (a - 1) ))
    y=$(( 2 * ((i / a) % a) - (a - 1) ))
    if [ "$layout" = plane ]; then z=0; else z=$(( (a - 1) - 2 * (i / (a * a)) )); fi
    offsets+="${offsets:+, }[$x, $y, $z]"
    starts+="${starts:+, }[$x, $y, $((alt + z))]"
  done
  cat <<EOF
name: scale_${n}_${case}
description: >-
  $n UAVs on the realistic plant (config/realistic/scenario1.yaml), offsets 2 m apart ($layout),
  hovering; scripts/bench_scale.sh, case $case.
duration: $duration
dt: 0.01
attitude_substeps: 5
output_dt: 0.05
seed: 1
settle_time: 2.0
controllers: [bsmc]
gains:
  attitude: {design: robust}
vehicle:
  mass: 0.68
  gravity: 9.81
  inertia: [0.007, 0.007, 0.012]
  arm_length: 0.17
  max_tilt: 0.7853981633974483
plant:
  attitude_coupling: actual
  rotational: rigid_body
  rotors:
    configuration: plus
    thrust_coefficient: 8.54858e-06
    torque_coefficient: 1.3677728e-07
    max_speed: 838.0
    time_constant: 0.0125
  drag: [0.142, 0.142, 0.071]
  mass: 0.78
  inertia: [0.0077, 0.0077, 0.0132]
EOF
  [ "$case" = none ] || echo "  downwash: true"
  cat <<EOF
sensors:
  position_noise: 0.01
  velocity_noise: 0.02
  euler_noise: 0.005
  rate_noise: 0.02
  delay: 0.01
leader: {type: hover, position: [0, 0, $alt], yaw: 0}
formation:
  offsets: [$offsets]
  initial_positions: [$starts]
EOF
  [ "$case" != network ] || printf 'network:\n  neighbours: {rate: 20, range: 5}\n'
}

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

echo "# $prog: $("$bin" --version 2>/dev/null | head -1 || echo formation_sim), layout $layout, $reps runs per figure (median)"
echo "# $(nproc) cores; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| UAVs | case | wall (s) | CPU (s) | per-UAV step (us CPU) | real-time factor (wall) | real-time factor (CPU) | peak memory (MiB) | exit | the program's estimates |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for n in $uavs; do
  for case in $cases; do
    yaml="$work/scale_${n}_${case}.yaml"
    scenario "$n" "$case" > "$yaml"
    out="$work/out_${n}_${case}"
    args=("$yaml" --out "$out" --format npy --quiet)
    [ -z "$threads" ] || args+=(--threads "$threads")
    walls=() cpus=() mems=() status=0 estimate=""
    for ((r = 0; r < reps; r++)); do
      rm -rf "$out"
      set +e
      /usr/bin/time -f '%e %U %S %M' -o "$work/time" "$bin" "${args[@]}" > "$work/stdout" 2> "$work/stderr"
      status=$?
      set -e
      if [ "$status" = 2 ]; then
        # an input error: the key refused (network before the program has it) or a limit
        echo "| $n | $case | skipped: $(grep -m1 'error' "$work/stderr" | cut -c1-200) | | | | | 2 | |"
        continue 2
      fi
      read -r wall user sys mem < <(tail -1 "$work/time")
      walls+=("$wall")
      cpus+=("$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%.3f", u + s}')")
      mems+=("$mem")
    done
    # the program's estimates before the run (its budget checks), from runs refused at once: the
    # steps weighted by the work that grows with the UAVs (a budget of the plain steps refuses
    # exactly those: only where there is such work, a run without it would be flown whole), and
    # the traces' size (a budget of 1 byte)
    estimate=""
    if [ "$case" != none ] && [ "$n" -ge 2 ]; then
      estimate="$("$bin" "$yaml" --out "$work/est" --format npy --quiet --max-steps $((n * steps)) 2>&1 || true)"
    fi
    if [[ "$estimate" == *weighted* ]]; then
      estimate="$(sed -n 's/.*, \(about [^ ]* weighted\).*/\1/p' <<< "$estimate" | head -1) steps"
    else
      estimate="$((n * steps)) steps"
    fi
    traces="$("$bin" "$yaml" --out "$work/est" --format npy --quiet --max-output 1 2>&1 | sed -n 's/.*would write \(up to [^ ]* [^ ]*\).*/\1/p' | head -1 || true)"
    estimate="$estimate, $traces"
    wall=$(printf '%s\n' "${walls[@]}" | median)
    cpu=$(printf '%s\n' "${cpus[@]}" | median)
    mem=$(printf '%s\n' "${mems[@]}" | median)
    # the threads the run can use: one job per UAV alone, one job for the controller's UAVs flown together
    used=$(nproc)
    [ -z "$threads" ] || used=$threads
    if [ "$case" != none ] && [ "$used" -gt 1 ]; then used=1; fi
    awk -v n="$n" -v c="$case" -v w="$wall" -v cpu="$cpu" -v m="$mem" -v st="$status" -v e="$estimate" \
        -v steps="$steps" -v d="$duration" -v used="$used" \
        'BEGIN {printf "| %d | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.0f | %d | %s |\n", n, c, w, cpu, 1e6 * cpu / (n * steps), d / w, d * used / cpu, m / 1024, st, e}'
  done
done
echo
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

#!/usr/bin/env bash
# src/ one way: every file of src/ includes only the project headers of its own layer or of the
# layers before it (the order is the one src/CMakeLists.txt states). Fails naming each arrow
# back up, and each file whose layer is not in the list (a new file must be placed in it).
set -u
src=${1:?usage: test_layers.sh SRC_DIR}
order=(text diagnostics npy yaml_reader series_file scenario clearance run separation run_recorder formation_network
       safety_neighbours
       simulation output flight_view budget options batch tune cli)
rank() {
  local m=$1 i
  [[ $m == batch_run || $m == batch_merge || $m == batch_folder ]] && m=batch
  [[ $m == scenario_safety ]] && m=scenario
  [[ $m == scenario_network ]] && m=scenario
  [[ $m == scenario_echo ]] && m=scenario
  for i in "${!order[@]}"; do [[ ${order[$i]} == "$m" ]] && { echo "$i"; return; }; done
  echo -1
}
fail=0
for f in "$src"/*.hpp "$src"/*.cpp; do
  base=$(basename "$f"); mod=${base%.*}
  r=$(rank "$mod")
  if [[ $r -lt 0 ]]; then echo "FAIL: $base is in no layer (add it to tests/scripts/test_layers.sh and src/CMakeLists.txt)"; fail=1; continue; fi
  while read -r dep; do
    d=$(rank "${dep%.hpp}")
    if [[ $d -lt 0 ]]; then echo "FAIL: $base includes $dep, which is in no layer"; fail=1
    elif [[ $d -gt $r ]]; then echo "FAIL: $base (layer ${order[$r]}) includes $dep (layer ${order[$d]}, above it)"; fail=1; fi
  done < <(grep -o '^#include "[a-z_]*\.hpp"' "$f" | sed 's/#include "//; s/"//')
done
[[ $fail -eq 0 ]] && echo "PASS: src/ includes go one way (${#order[@]} layers)"
exit $fail

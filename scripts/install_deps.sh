#!/usr/bin/env bash
# Installs, idempotently, the Debian packages that building, testing, benchmarking and
# plotting need. Run as root on a fresh Debian machine (CI does), or as a user with sudo.
# One line per purpose:
#   bash scripts/install_deps.sh --program    # only what formation_sim needs (cmake, g++, make,
#                                             # Eigen, yaml-cpp): enough for
#                                             # cmake --build build --target formation_sim
#   bash scripts/install_deps.sh --plots      # only the figures' packages (Debian's python3,
#                                             # matplotlib, numpy): scripts/plot_results.py
#   bash scripts/install_deps.sh              # everything CI needs
# and, with the default, opt-outs:
#   bash scripts/install_deps.sh --no-plot    # without the plotting packages
#   bash scripts/install_deps.sh --no-python  # without the Python module's packages (pybind11, pytest)
#   bash scripts/install_deps.sh --no-cortex-m7  # without the Arm toolchain and QEMU (scripts/cortex_m7.sh)
#   bash scripts/install_deps.sh --no-viewer  # without the 3-D viewer's packages (a headless
#                                             # browser, three.js, ffmpeg, Pillow, Jupyter's nbconvert)
#   bash scripts/install_deps.sh --list ...   # print the packages the other options select, one
#                                             # line, and install nothing
# --program and --plots together install both sets. --plot (the default) is accepted for older
# instructions.
# clang-14 and libclang-rt-14-dev: the libFuzzer targets of fuzz/ (and their sanitizer runtime);
# strace: the test that kills the writer at each rename; util-linux (prlimit): the hostile-input
# suite's memory cap; parallel (GNU parallel): scripts/parallel_batch.sh and its test.
set -euo pipefail

# libjs-three: Debian's three.js, embedded at build time for formation_sim --view (the flight viewer).
program=(cmake g++ make libeigen3-dev libyaml-cpp-dev libjs-three)
# libnlopt-cxx-dev: NLopt, the optimiser of `formation_sim tune` (the program builds without it, and
# the command then refuses; CI configures with -DFORMATION_REQUIRE_NLOPT=ON).
packages=("${program[@]}" catch2 libbenchmark-dev clang-14 libclang-rt-14-dev strace
          util-linux ccache hyperfine parallel libnlopt-cxx-dev)
plot=(python3 python3-matplotlib python3-numpy)
# The Python module formation (python/): pybind11 and the headers of Debian's python3, numpy, pytest;
# venv, pip, setuptools and wheel for `pip install --no-build-isolation .` (ctest python_pip_install).
python=(python3 python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
        python3-venv python3-pip python3-setuptools python3-wheel)
# scripts/cortex_m7.sh: the bare-metal Arm toolchain, newlib (the C library and libm), the C++
# library's headers, and QEMU's Arm system emulator. Not libstdc++-arm-none-eabi-newlib (the
# C++ library's archives for every multilib, 1.6 GB installed): the program links no part of it.
cortex_m7=(gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-dev qemu-system-arm)
# The 3-D viewer: a headless browser that renders the page (chromium) with Debian's three.js
# (libjs-three), ffmpeg for the video, Pillow for the frames, and Jupyter's nbconvert and a
# Python kernel to run the notebook; PyYAML for scripts/flight_view.py without the module.
viewer=(chromium libjs-three ffmpeg python3-pil python3-yaml jupyter-nbconvert python3-nbconvert python3-ipykernel)
known="--program, --plots, --no-plot, --no-python, --no-cortex-m7, --no-viewer, --plot, --list"
only_program=0
only_plots=0
no_plot=0
list=0
for arg in "$@"; do
  case "$arg" in
    --program) only_program=1 ;;
    --plots) only_plots=1 ;;
    --no-plot) no_plot=1 ;;
    --no-python) python=() ;;
    --no-cortex-m7) cortex_m7=() ;;
    --no-viewer) viewer=() ;;
    --plot) ;;  # the default; accepted for older instructions
    --list) list=1 ;;
    *) echo "install_deps.sh: unknown option '$arg' (known: $known)" >&2; exit 2 ;;
  esac
done
if [ $only_plots -eq 1 ] && [ $no_plot -eq 1 ]; then
  echo "install_deps.sh: --plots and --no-plot contradict each other (--plots installs only the plotting packages)" >&2
  exit 2
fi
if [ $only_program -eq 1 ] || [ $only_plots -eq 1 ]; then
  packages=()
  if [ $only_program -eq 1 ]; then packages+=("${program[@]}"); fi
  if [ $only_plots -eq 1 ]; then packages+=("${plot[@]}"); fi
else
  if [ $no_plot -eq 1 ]; then plot=(); fi
  packages+=("${plot[@]}" "${python[@]}" "${cortex_m7[@]}" "${viewer[@]}")
fi

unique=()
declare -A seen=()
for p in "${packages[@]}"; do
  if [ -n "${seen[$p]:-}" ]; then continue; fi  # python3 and numpy are in two sets
  seen[$p]=1
  unique+=("$p")
done
packages=("${unique[@]}")
if [ $list -eq 1 ]; then
  echo "${packages[*]}"
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps.sh: all packages present (${packages[*]})"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps.sh: installing ${missing[*]}"
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"

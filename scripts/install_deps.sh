#!/usr/bin/env bash
# Installs, idempotently, the Debian packages that building, testing and plotting need.
# Run as root on a fresh Debian machine (CI does), or with sudo.
#   bash scripts/install_deps.sh            # build + test + benchmarks
#   bash scripts/install_deps.sh --plot     # also python3-matplotlib for the figures
set -euo pipefail

packages=(cmake g++ make libeigen3-dev libyaml-cpp-dev catch2 libbenchmark-dev)
for arg in "$@"; do
  case "$arg" in
    --plot) packages+=(python3-matplotlib python3-numpy) ;;
    *) echo "install_deps.sh: unknown option '$arg' (known: --plot)" >&2; exit 2 ;;
  esac
done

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

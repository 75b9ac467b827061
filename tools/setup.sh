#!/usr/bin/env bash
# Installs what vse needs to build and test, from Debian's archive. Run as root (CI) or with
# sudo; without either it only lists what is missing.
set -euo pipefail
packages=(cmake ninja-build g++ clang libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
          python3-numpy python3-matplotlib valgrind clang-format
          user-mode-linux kmod can-utils iproute2 python3-can
          g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
          gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
elif command -v sudo >/dev/null 2>&1; then
  sudo apt-get update -qq
  sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: missing packages: ${missing[*]}" >&2
  echo "setup: install them with: apt-get install ${missing[*]}" >&2
  exit 1
fi

#!/usr/bin/env bash
# Installs the Debian packages semloc needs (only the missing ones), then configures
# and builds it in build/. Idempotent: a second run installs nothing and rebuilds only
# what changed. Usage: scripts/bootstrap.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ccache pkg-config
          libeigen3-dev libopencv-dev libbullet-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
          libtorch-dev zlib1g-dev libminizip-dev libboost-math-dev
          librosbag-storage-dev libsensor-msgs-dev libnav-msgs-dev libtf2-msgs-dev libstd-msgs-dev
          clang libclang-rt-14-dev
          libgtest-dev libbenchmark-dev python3 chromium parallel
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs"

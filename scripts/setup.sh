#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages probe needs (skipped when present) and builds a preset.
#   scripts/setup.sh [PRESET [TARGET...]]   PRESET = release (default), ci, asan, fuzz; default: all targets
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
shift || true
targets=("$@")

packages=(
  g++ cmake ninja-build pkg-config
  libopenexr-dev openexr libopenimageio-dev openimageio-tools libopencolorio-dev opencolorio-tools
  libglm-dev libcli11-dev nlohmann-json3-dev libtinygltf-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev libstb-dev libosmesa6-dev python3-glad python3 clang-format clang-tidy
  scdoc make dpkg-dev glslang-tools libfilament-tools
)
# the libFuzzer build: clang 14 and its fuzzer and sanitizer runtimes
[[ $preset == fuzz ]] && packages+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

cmake --preset "$preset" >&2
if ((${#targets[@]})); then
  cmake --build --preset "$preset" -j 2 --target "${targets[@]}" >&2
else
  cmake --build --preset "$preset" -j 2 >&2
fi

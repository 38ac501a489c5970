#!/usr/bin/env bash
# Installs every Debian 12 package Coddyac needs to build, test, benchmark and fuzz.
# Idempotent: packages already present are left alone, and apt is only called when one is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git xz-utils jq
  libtinygltf-dev libglm-dev libeigen3-dev libzstd-dev libstb-dev
  libvulkan-dev vulkan-validationlayers mesa-vulkan-drivers glslang-tools vulkan-tools
  libglfw3-dev xvfb xauth
  libgtest-dev libgmock-dev libbenchmark-dev
  libdraco-dev libmeshoptimizer-dev
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  # Through env: sudo's env_reset would drop a variable set in front of it.
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

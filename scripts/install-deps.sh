#!/usr/bin/env bash
# Installs the Debian 12 packages mpca builds and tests with, when missing.
# Safe to re-run: it calls apt-get only if a package is absent.
#   install-deps.sh              what the build and the tests need
#   install-deps.sh --hardening  also clang and its sanitizer/libFuzzer runtimes
set -euo pipefail
packages=(build-essential cmake pkg-config libeigen3-dev libdraco-dev libzstd-dev zstd
          libtinygltf-dev nlohmann-json3-dev libstb-dev libgtest-dev libgmock-dev googletest
          libbenchmark-dev libcli11-dev xz-utils tar)
if [ "${1:-}" = "--hardening" ]; then
  packages+=(clang-14 clang libclang-rt-14-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

#!/usr/bin/env bash
# Installs the Debian 12 packages gransol needs (docs/dependencies.md says why each is there).
# Safe to run repeatedly: apt-get installs only what is missing.
set -euo pipefail
PKGS="build-essential cmake pkg-config git clang libclang-rt-14-dev libomp-dev libeigen3-dev libsundials-dev libhdf5-dev catch2 libtoml11-dev libcli11-dev python3 python3-matplotlib python3-h5py python3-numpy"
missing=""
for p in $PKGS; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

#!/usr/bin/env bash
# Installs vibrobed's build dependencies from Debian 12 packages (as root, or with sudo).
# Idempotent and quiet: does nothing when every package is already installed.
set -euo pipefail
packages=(build-essential cmake pkg-config git libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libhdf5-dev
          libfmt-dev libgtest-dev libgmock-dev googletest libbenchmark-dev libsqlite3-dev libgsl-dev
          python3-matplotlib python3-h5py parallel slurmctld slurmd slurm-client munge
          python3-dev pybind11-dev python3-numpy python3-pytest python3-nbclient python3-nbformat
          python3-ipykernel lammps openmpi-bin clang libclang-rt-14-dev lld)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null

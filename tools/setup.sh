#!/usr/bin/env bash
# Installs the Debian 12 packages fdemcl needs (DESIGN.md "Dependencies"). Idempotent: it asks
# apt only for what is missing, so a second run costs a few dpkg queries.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libeigen3-dev gmsh libgmsh-dev libhdf5-dev libvtk9-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev nlohmann-json3-dev libgtest-dev
  python3-numpy python3-matplotlib python3-h5py python3-vtk9
  python3-distributed python3-dask # tools/sweep.py (dask-jobqueue for Slurm: pip, docs/sweeps.md)
  clang-15 libclc-15 # kernels for NVIDIA, AMD, SPIR: test_portability, tools/kernel_resources.py
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

#!/usr/bin/env bash
# Installs the Debian bookworm packages GraspDreamer Bench builds against.
# Installs only what is missing, so a second run does nothing; works as root
# (no sudo needed) or through sudo when run as another user.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libmujoco-dev libqhull-dev libgl-dev libopengl-dev libegl-dev libegl1 libgl1-mesa-dri
  libeigen3-dev liburdfdom-dev libassimp-dev libnlopt-cxx-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libfcl-dev libembree-dev
  libtinyxml2-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  libsqlite3-dev libtbb-dev libzip-dev
  libgtest-dev libgmock-dev libbenchmark-dev python3-numpy
  texlive-latex-recommended libcairo2-dev
  clang libclang-rt-14-dev
  chromium
  munge slurmctld slurmd slurm-client
  libhdf5-dev python3-h5py
  pybind11-dev python3-dev
)
# The Slurm test starts its own private munged, slurmctld and slurmd
# (tests/harness/slurm_cluster.sh); the packages' system services are left
# as Debian installs them.
# The survey's browser test drives Chromium from Node (playwright-core, which
# the build installs with npm). Node may come from elsewhere (e.g. NodeSource):
# take Debian's only when there is none.
command -v node >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"

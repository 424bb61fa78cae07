#!/usr/bin/env bash
# Install runout's build and run dependencies from Debian packages only.
# Idempotent: packages already installed are skipped; apt-get runs only when something is missing.
# Usage: scripts/install-deps.sh            (as root, or with sudo available)
set -euo pipefail

# Why each package is here:
#   build-essential cmake pkg-config  - the C++17 toolchain and build system
#   liblammps-dev lammps              - LAMMPS 29Sep2021 with GRANULAR (the DEM); headers + library (+ binary for checks)
#   libopenmpi-dev openmpi-bin        - the MPI LAMMPS is built against (find_package(LAMMPS) needs it)
#   libfmt-dev                        - system fmt, wrapped by our shim so LAMMPS headers compile (docs/LAMMPS.md)
#   libeigen3-dev                     - small dense linear algebra (fits in report/analysis)
#   nlohmann-json3-dev                - case/study JSON
#   libsqlite3-dev sqlite3            - results database
#   libgtest-dev                      - unit and physics tests
#   libcli11-dev                      - the runout command-line interface
#   python3                           - scripts/ helpers in the test-suite (no pip packages)
#   python3-vtk9                      - a real VTK reader for the test of lbmcore's .vti output (ParaView reads the same)
#   libvalijson-dev                   - JSON Schema validation of study files (campaigns/study.schema.json)
#   python3-matplotlib                - the report's figures (report/figures.py reads the results database)
#   slurmctld slurmd slurm-client munge - a real Slurm for the test of `runout run --executor slurm` (ctest label
#                                       slurm): the test starts a private single-node Slurm and munged in a
#                                       temporary directory (22.05.8 in Debian 12) and never uses or configures
#                                       the system's (on a machine with systemd the packages enable their own
#                                       services, as any install of them does; docs/CLUSTER.md)
packages=(
  build-essential cmake pkg-config
  liblammps-dev lammps
  libopenmpi-dev openmpi-bin
  libfmt-dev
  libeigen3-dev nlohmann-json3-dev
  libsqlite3-dev sqlite3
  libgtest-dev libcli11-dev
  python3 python3-vtk9
  libvalijson-dev python3-matplotlib
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

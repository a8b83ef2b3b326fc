#!/usr/bin/env bash
# One command on a fresh Debian machine: install the dependencies, build, and run the
# default scene on 2 ranks (output in out/<scene name>/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
make -j2
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
scene=${1:-runs/street.ini}
mpirun -n 2 ./inletsph "$scene"

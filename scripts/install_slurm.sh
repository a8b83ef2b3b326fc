#!/usr/bin/env bash
# Install SLURM (slurm-wlm: slurmctld, slurmd, the client commands) and munge from Debian's
# packages, for the SLURM job scripts' tests (tests/slurm/run_slurm_tests.sh). The packages'
# services are not started (the tests start their own daemons, without systemd).
set -euo pipefail
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
echo "inletsph: slurm-wlm $(dpkg-query -W -f='${Version}' slurm-wlm) and munge installed"

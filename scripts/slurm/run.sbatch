#!/bin/bash
# One inletsph scene as a SLURM batch job that continues itself to t_end.
#
#   sbatch scripts/slurm/run.sbatch SCENE.ini [-P section.key=value ...] [-o DIR] [-q]
#   sbatch -n 16 -t 12:00:00 -J street scripts/slurm/run.sbatch runs/street.ini -P time.t_end=5
#
# Submit from the repository root (the folder holding ./inletsph; or set INLETSPH=PATH and
# INLETSPH_HOME=REPO). The ranks start with srun --mpi=pmix (INLETSPH_LAUNCHER=mpirun:
# mpirun inside the allocation instead). 300 s before the time limit SLURM sends SIGUSR1 to
# this batch shell (B:), which passes it on to the ranks: every rank finishes its step, the
# checkpoint is written, and the job requeues itself and continues from it, in the same
# output folder (-o DIR, default out/JOBNAME_JOBID), until t_end. A bad scene (exit 1), an
# unstable run (exit 2) or an internal error (exit 3) is not requeued; the job ends FAILED
# with that exit code. The rules are in scripts/slurm/job.sh; docs/cluster.md has the rest.
#SBATCH --job-name=inletsph
#SBATCH --ntasks=2
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
exec "${INLETSPH_HOME:-$SLURM_SUBMIT_DIR}/scripts/slurm/job.sh" "$@"

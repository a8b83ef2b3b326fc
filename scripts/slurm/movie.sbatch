#!/bin/bash
# A movie of a finished run: frames drawn from its snapshots by a SLURM job array, then
# encoded by a job that depends on the array.
#
# Submit (from the repository root; not through sbatch):
#   scripts/slurm/movie.sbatch [--after JOBID] [--tasks N] [--fps F] RUNDIR SCENE.ini [-P render...]
#   e.g. run=$(sbatch --parsable -J street scripts/slurm/run.sbatch runs/street.ini -o out/street)
#        scripts/slurm/movie.sbatch --after "$run" out/street runs/street.ini -P render.camera=inlet
# 1. N render tasks (default 4; after job JOBID succeeded, --dependency=afterok, if given):
#    task K draws snapshots K, K + N, K + 2N, ... of RUNDIR/snap_*.h5 (in step order) with
#    one `./inletsph --render SNAP ... -o RUNDIR/movie/part_K SCENE.ini` and renames its frames
#    to RUNDIR/movie/frames/CAM_IIIIII.png, I the snapshot's place in step order.
# 2. One encoding task (afterok on the whole array): scripts/make_movie.sh RUNDIR/movie F
#    (default 25 frames per second) writes RUNDIR/movie/CAM.mp4 for every camera.
# SCENE.ini and the -P overrides give the cameras ([render]); the snapshots hold particles
# only, the solids are drawn from the scene. Job options from MOVIE_SBATCH (both jobs).
#SBATCH --job-name=movie
#SBATCH --ntasks=1
#SBATCH --time=01:00:00
set -u

usage() {
    echo "usage: scripts/slurm/movie.sbatch [--after JOBID] [--tasks N] [--fps F] RUNDIR SCENE.ini [-P ...]" >&2
    exit 1
}

if [ -z "${SLURM_JOB_ID:-}" ]; then # submit: the render array, then the encoding job
    after="" ntask=4 fps=25
    while [ $# -gt 0 ]; do
        case "$1" in
            --after) after=${2:?}; shift 2 ;;
            --tasks) ntask=${2:?}; shift 2 ;;
            --fps) fps=${2:?}; shift 2 ;;
            *) break ;;
        esac
    done
    [ $# -ge 2 ] || usage
    here=$(cd "$(dirname "$0")" && pwd)
    dep=()
    [ -n "$after" ] && dep=(--dependency=afterok:"$after")
    mkdir -p "$1/movie" || exit 1
    # shellcheck disable=SC2086
    arr=$(sbatch --parsable "${dep[@]}" --array=0-$((ntask - 1)) -o "$1/movie/render-%A_%a.out" \
        ${MOVIE_SBATCH:-} "$here/movie.sbatch" render "$@") || exit 1
    # shellcheck disable=SC2086
    enc=$(sbatch --parsable --dependency=afterok:"$arr" -J encode -o "$1/movie/encode-%j.out" \
        ${MOVIE_SBATCH:-} "$here/movie.sbatch" encode "$1" "$fps") || exit 1
    echo "movie: $ntask render tasks in job array $arr${after:+ after job $after}, encoded by job $enc into $1/movie/"
    exit 0
fi

root=${INLETSPH_HOME:-$SLURM_SUBMIT_DIR}
mode=$1
shift
if [ "$mode" = encode ]; then
    exec "$root/scripts/make_movie.sh" "$1/movie" "$2"
fi
[ "$mode" = render ] || usage
run=$1
scene=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?movie: a render task runs in an array}
count=${SLURM_ARRAY_TASK_COUNT:-1}
shopt -s nullglob
snaps=("$run"/snap_[0-9]*.h5) # zero-padded steps: this is step order
[ ${#snaps[@]} -gt 0 ] || { echo "movie: no snapshots in $run" >&2; exit 1; }
mine=() index=()
for ((i = task; i < ${#snaps[@]}; i += count)); do
    mine+=(--render "${snaps[i]}")
    index+=("$i")
done
[ ${#index[@]} -gt 0 ] || { echo "movie: task $task: nothing to draw"; exit 0; }
part=$run/movie/part_$task
rm -rf "$part"
mkdir -p "$run/movie/frames" || exit 1
case "${INLETSPH_LAUNCHER:-srun}" in
    srun) launch=(srun -n 1 --mpi="${INLETSPH_SRUN_MPI:-pmix}") ;;
    *) launch=(mpirun -n 1) ;;
esac
"${launch[@]}" "${INLETSPH:-./inletsph}" "$@" "${mine[@]}" -o "$part" "$scene" || exit $?
# frame j of this task is snapshot index[j]
for f in "$part"/*_[0-9][0-9][0-9][0-9][0-9][0-9].png; do
    b=$(basename "$f" .png)
    j=$((10#${b##*_}))
    mv "$f" "$run/movie/frames/${b%_*}_$(printf %06d "${index[j]}").png" || exit 1
done
rm -rf "$part"
echo "movie: task $task drew ${#index[@]} of ${#snaps[@]} snapshots"

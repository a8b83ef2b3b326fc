#!/usr/bin/env bash
# One attempt of an inletsph run inside a SLURM batch job, continued by requeueing the job
# until t_end. Called by exec from run.sbatch and sweep.sbatch, so that this shell is the
# job's batch shell and receives `--signal=B:USR1@LEAD`.
#
# Usage (inside a job): scripts/slurm/job.sh SCENE.ini [inletsph options: -P ..., -o DIR, -q]
#
#  1. The output folder is -o DIR if given, else out/${SLURM_JOB_NAME}_${SLURM_JOB_ID}; it
#     stays the same when the job is requeued (the job keeps its id). If it holds a
#     checkpoint.h5, the run continues from it (--restart), on any rank count.
#  2. The ranks are started with srun (INLETSPH_LAUNCHER=srun, the default; the MPI plugin
#     is INLETSPH_SRUN_MPI, default pmix, the one Debian's Open MPI 4.1 and SLURM 22.05
#     share) or with mpirun inside the allocation (INLETSPH_LAUNCHER=mpirun), in the
#     background of this shell.
#  3. SIGUSR1 (the --signal lead) or SIGTERM (the time limit) to this shell is passed on to
#     the launcher as SIGUSR1: srun forwards it to every task, mpirun to every rank, and each
#     rank finishes its step, writes checkpoint.h5 and exits 0. SIGTERM is not passed on as
#     is: mpirun would end the ranks itself, possibly in the middle of the checkpoint. The
#     ranks ignore SIGUSR1 until they step (below), so it is repeated every 10 s.
#  4. Then:
#       program status 1, 2, 3 (bad input, unstable, internal error): exit with it, no
#         requeue (the job ends FAILED);
#       status 0 and series.csv's last time equal to params.ini's time.t_end: done, exit 0
#         (COMPLETED);
#       status 0 before t_end (stopped by the signal) with a checkpoint written by this
#         attempt: `scontrol requeue` this job, which starts again at step 1 with the same
#         arguments and continues from the checkpoint;
#       anything else (no new checkpoint, requeue refused, INLETSPH_MAX_REQUEUES reached,
#         default 50): exit 75; the run continues when the same command is submitted again
#         with the same -o.
#
# Environment: INLETSPH (the program, default ./inletsph of the submit folder),
# INLETSPH_LAUNCHER, INLETSPH_SRUN_MPI, INLETSPH_MAX_REQUEUES.
set -u

say() { echo "job.sh: $*"; }

usage_error() {
    say "$*"
    say "usage: sbatch scripts/slurm/run.sbatch SCENE.ini [-P section.key=value ...] [-o DIR]"
    exit 1
}

# t_end of the scene the last attempt ran (params.ini, written at every start, in seconds).
scene_t_end() {
    awk '/^\[/ { sec = $1 } sec == "[time]" && $1 == "t_end" { print $3; exit }' "$1/params.ini" 2> /dev/null
}

# Whether the run in DIR reached t_end: series.csv's last row is at params.ini's t_end
# (the run lands on t_end exactly; both are printed rounded, hence the 1e-9 margin).
run_is_done() {
    local dir=$1 t_end last
    t_end=$(scene_t_end "$dir")
    [ -n "$t_end" ] && [ -f "$dir/series.csv" ] || return 1
    last=$(tail -n 1 "$dir/series.csv" | cut -d, -f1)
    awk -v a="$last" -v b="$t_end" 'BEGIN { exit !(a ~ /^[0-9.eE+-]+$/ && a + 0 >= b * (1 - 1e-9)) }'
}

[ -n "${SLURM_JOB_ID:-}" ] || usage_error "not inside a SLURM job (submit with sbatch)"
[ $# -ge 1 ] || usage_error "no scene given"
scene=$1
shift
[ -f "$scene" ] || usage_error "no scene file $scene (paths are relative to the submit folder $PWD)"
out=""
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
    case "${args[i]}" in
        -o) out=${args[i + 1]:-} ;;
        --restart) usage_error "--restart is added by the job itself (from -o DIR/checkpoint.h5)" ;;
    esac
done
if [ -z "$out" ]; then
    out=out/${SLURM_JOB_NAME}_${SLURM_JOB_ID}
    args+=(-o "$out")
fi
bin=${INLETSPH:-./inletsph}
attempt=${SLURM_RESTART_COUNT:-0}
max_requeues=${INLETSPH_MAX_REQUEUES:-50}
mkdir -p "$out" || exit 1
restart=()
[ -f "$out/checkpoint.h5" ] && restart=(--restart "$out/checkpoint.h5")

case "${INLETSPH_LAUNCHER:-srun}" in
    srun) launch=(srun --mpi="${INLETSPH_SRUN_MPI:-pmix}" --kill-on-bad-exit=1) ;;
    mpirun) launch=(mpirun) ;;
    *) usage_error "INLETSPH_LAUNCHER must be srun or mpirun" ;;
esac

pid=""
signalled=""
sent=0
forward() { # the signal's name
    signalled=$1
    say "SIG$1 at $(date +%T): passing SIGUSR1 to the ranks (checkpoint, then stop)"
    resend
}
resend() {
    [ -n "$pid" ] && kill -USR1 "$pid" 2> /dev/null
    sent=$(date +%s)
}
trap 'forward USR1' USR1
trap 'forward TERM' TERM

stamp=$out/.attempt_start
touch "$stamp"
say "job $SLURM_JOB_ID attempt $attempt on ${SLURM_NTASKS:-1} task(s), output $out${restart:+, continuing from $out/checkpoint.h5}"
# The ranks start with SIGUSR1 ignored (a disposition exec keeps) until inletsph installs
# its handler, just before its first step: a signal during the set-up is then lost instead
# of killing the rank, so it is sent again every 10 s until the ranks have ended.
"${launch[@]}" bash -c 'trap "" USR1; exec "$@"' inletsph "$bin" "${args[@]}" "${restart[@]}" "$scene" &
pid=$!
[ -n "$signalled" ] && resend
while kill -0 "$pid" 2> /dev/null; do
    [ -n "$signalled" ] && [ $(($(date +%s) - sent)) -ge 10 ] && resend
    sleep 1 &
    wait $! # a trapped signal ends this wait early
done
wait "$pid"
rc=$?

if [ "$rc" -eq 0 ] && run_is_done "$out"; then
    rm -f "$stamp"
    say "done: t_end = $(scene_t_end "$out") s reached after $attempt requeue(s); output in $out"
    exit 0
fi
if [ "$rc" -ge 1 ] && [ "$rc" -le 3 ] || { [ "$rc" -ne 0 ] && [ -z "$signalled" ]; }; then
    rm -f "$stamp"
    say "inletsph exited with status $rc (1 bad input, 2 unstable, 3 internal error): not requeued"
    exit "$rc"
fi
if [ "$rc" -ne 0 ] || [ ! "$out/checkpoint.h5" -nt "$stamp" ]; then
    say "stopped by SIG$signalled without a new checkpoint (status $rc): not requeued;" \
        "submit the same command with -o $out to continue from its last checkpoint"
    exit 75
fi
if [ "$attempt" -ge "$max_requeues" ]; then
    say "checkpoint written, but $attempt requeues reached INLETSPH_MAX_REQUEUES: not requeued;" \
        "submit the same command with -o $out to continue"
    exit 75
fi
say "checkpoint written before t_end: requeueing job $SLURM_JOB_ID to continue"
if ! scontrol requeue "$SLURM_JOB_ID"; then
    say "scontrol requeue failed (submitted without --requeue, or the time limit was already" \
        "reached): submit the same command with -o $out to continue"
    exit 75
fi
exit 0

#!/bin/bash
# A sweep of one scene as a SLURM job array: one task per line of a table, each a run of its
# own that continues itself to t_end like run.sbatch (scripts/slurm/job.sh), then a
# dependent job that gathers the tasks' capture efficiencies (scripts/slurm/gather.py).
#
# Submit (from the repository root; not through sbatch: it counts the table's lines):
#   scripts/slurm/sweep.sbatch TABLE SCENE.ini [-P common overrides ...] [-o DIR]
#   e.g. scripts/slurm/sweep.sbatch studies/cluster_sizing/flow_sweep.txt runs/street.ini \
#        -P time.t_end=3
# It submits the array (sbatch options from SWEEP_SBATCH, e.g. "-n 4 -t 6:00:00") and the
# gather job (afterany: a failed task leaves its row marked, the others are still
# gathered), prints both job ids, and copies TABLE into DIR (default out/sweep_TABLENAME).
#
# TABLE: one task per line, in order (the first line is array index zero): a name (letters, digits, _ . -), then
# the task's own overrides as section.key=value words; a value with a space in it is
# quoted as in the shell. Blank lines and lines starting with # are skipped. Example:
#   # name   overrides
#   q050     "inflow.g0.velocity=0.5"
#   q100     "inflow.street.flow_rate=100 l/min" grate.inlet.blockage=0.2
# Task NAME writes into DIR/NAME; gather.py reads DIR/table.txt and DIR/*/inlet_summary.csv.
#SBATCH --job-name=sweep
#SBATCH --ntasks=1
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
set -u

# table_words TABLE: the number of tasks; table_words TABLE N: task N's words (its name,
# then its overrides; shell quoting), each ended by a NUL.
table_words() {
    python3 -c '
import shlex, sys
tasks = [shlex.split(l) for l in open(sys.argv[1]) if l.strip() and not l.lstrip().startswith("#")]
if len(sys.argv) < 3:
    print(len(tasks))
elif int(sys.argv[2]) < len(tasks):
    sys.stdout.write("".join(w + "\0" for w in tasks[int(sys.argv[2])]))' "$@"
}

if [ -z "${SLURM_JOB_ID:-}" ]; then # submit: the array, then the gather job
    table=${1:?usage: scripts/slurm/sweep.sbatch TABLE SCENE.ini [-P ...] [-o DIR]}
    scene=${2:?usage: scripts/slurm/sweep.sbatch TABLE SCENE.ini [-P ...] [-o DIR]}
    shift 2
    [ -f "$table" ] && [ -f "$scene" ] || { echo "sweep: no file $table or $scene" >&2; exit 1; }
    ntask=$(table_words "$table") || exit 1
    [ "$ntask" -ge 1 ] || { echo "sweep: $table names no task" >&2; exit 1; }
    dir=out/sweep_$(basename "${table%.*}")
    args=("$@")
    for ((i = 0; i < ${#args[@]}; i++)); do [ "${args[i]}" = -o ] && dir=${args[i + 1]:-$dir}; done
    mkdir -p "$dir" && cp "$table" "$dir/table.txt" || exit 1
    here=$(cd "$(dirname "$0")" && pwd)
    # shellcheck disable=SC2086
    arr=$(sbatch --parsable --array=0-$((ntask - 1)) -J "sweep_$(basename "$dir")" ${SWEEP_SBATCH:-} \
        "$here/sweep.sbatch" "$dir/table.txt" "$scene" "$@") || exit 1
    gat=$(sbatch --parsable --dependency=afterany:"$arr" -J gather -n 1 -o "$dir/gather-%j.out" \
        --wrap "'$here/gather.py' '$dir'") || exit 1
    echo "sweep: $ntask tasks in job array $arr, gathered by job $gat into $dir/sweep.csv, .md, .png"
    exit 0
fi

# one array task: its line of the table, its folder, then the run as run.sbatch does it
table=$1
scene=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?sweep: not an array task}
mapfile -d '' -t words < <(table_words "$table" "$task")
name=${words[0]:-}
case "$name" in *[!A-Za-z0-9_.-]* | "") echo "sweep: task $task: bad name '$name'" >&2; exit 1 ;; esac
dir=$(dirname "$table")
ov=()
for w in "${words[@]:1}"; do ov+=(-P "$w"); done
# the common arguments without their -o (the task's folder replaces it)
common=()
while [ $# -gt 0 ]; do
    if [ "$1" = -o ]; then shift 2; continue; fi
    common+=("$1")
    shift
done
echo "sweep: task $task '$name': ${words[*]:1}"
exec "${INLETSPH_HOME:-$SLURM_SUBMIT_DIR}/scripts/slurm/job.sh" "$scene" "${common[@]}" "${ov[@]}" -o "$dir/$name"

#!/usr/bin/env bash
# The SLURM job scripts (scripts/slurm/) on a real one-node SLURM (tests/slurm/cluster.sh:
# Debian's slurm-wlm and munge, started and stopped here, state in a temporary folder):
#  1. a 2-task job of a short dam break ends COMPLETED, and its series.csv is the one of the
#     same run under mpirun -n 2, byte for byte (with srun and with mpirun inside the job);
#  2. a job whose time limit (1 minute, SIGUSR1 20 s before) comes mid-run checkpoints,
#     requeues itself, continues and finishes COMPLETED; its series.csv, its snapshots and
#     its last checkpoint (by particle id) are those of an uninterrupted run, bit for bit;
#     a movie of it, drawn by a 2-task array that waits for it (afterok) and encoded by a
#     job that waits for the array, has a frame per snapshot;
#  3. a 3-task array of tiny inlet runs (one flow rate each) and the gather job's table;
#  4. a bad scene ends FAILED with exit code 1 and an unstable run FAILED with 2, neither
#     requeued.
# Every wait on a job is bounded. Run from anywhere, as root (slurmd starts the job steps);
# needs ./inletsph built (make slurmtest builds it). Without the packages it tries
# scripts/install_slurm.sh; if they cannot be installed (or not as root) it prints
# "SLURM tests SKIPPED: why" and exits 0, unless SLURM_TESTS_REQUIRED=1 (CI), which makes
# that a failure. KEEP=1 keeps the state folder (logs, job outputs).
set -u
cd "$(dirname "$0")/../.." || exit 2
root=$PWD
start=$(date +%s)

skip() {
    echo "SLURM tests SKIPPED: $*"
    [ "${SLURM_TESTS_REQUIRED:-0}" = 1 ] && { echo "(SLURM_TESTS_REQUIRED=1: a skip is a failure)"; exit 1; }
    exit 0
}

[ -x ./inletsph ] || { echo "run_slurm_tests: build ./inletsph first (make)"; exit 2; }
[ "$(id -u)" -eq 0 ] || skip "not root (slurmd must start job steps as the submitting user)"
need() { command -v sbatch && command -v slurmctld && command -v slurmd && command -v munged; } > /dev/null 2>&1
if ! need; then
    echo "run_slurm_tests: slurm-wlm or munge missing: scripts/install_slurm.sh"
    scripts/install_slurm.sh > /dev/null 2>&1 || skip "slurm-wlm and munge could not be installed (scripts/install_slurm.sh failed)"
    need || skip "slurm-wlm and munge still missing after scripts/install_slurm.sh"
fi
/usr/bin/python3 -c 'import h5py, numpy' 2> /dev/null || skip "python3-h5py missing (scripts/install_deps.sh)"

# shellcheck source=tests/slurm/cluster.sh
. tests/slurm/cluster.sh
state=$(mktemp -d /tmp/inletsph_slurm.XXXXXX)
w=$state/work
mkdir -p "$w"
cleanup() {
    slurm_cluster_down "$state"
    if [ "${KEEP:-0}" = 1 ]; then echo "state kept in $state"; else rm -rf "$state"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
slurm_cluster_up "$state" || { echo "FAILED: the test cluster did not start (logs: $state/log)"; KEEP=1; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "SLURM $(sinfo -V | cut -d' ' -f2) up in $(($(date +%s) - start)) s: $(sinfo -h -N -o '%N %c CPUs %m MB')"

pass=0
fail=0
check() { # WHAT CONDITION...
    local what=$1
    shift
    if "$@"; then
        echo "  ok: $what"
        pass=$((pass + 1))
    else
        echo "  FAILED: $what"
        fail=$((fail + 1))
    fi
}

# A field of a job (its first array task for arrays): JobState, ExitCode, Restarts, ...
job_field() { scontrol -o show job "$1" 2> /dev/null | head -n 1 | tr ' ' '\n' | sed -n "s/^$2=//p"; }

# Wait until every task of job $1 is in a final state, at most $2 s; prints the states.
# Status 1 on timeout (the job is cancelled). Other states (PENDING, RUNNING, REQUEUED,
# COMPLETING, SIGNALING, ...) pass.
wait_job() {
    local id=$1 limit=$2 t0 states s final
    t0=$(date +%s)
    while :; do
        states=$(scontrol -o show job "$id" 2> /dev/null | tr ' ' '\n' | sed -n 's/^JobState=//p' | sort -u | paste -sd' ')
        final=${states:+1}
        for s in $states; do
            case "$s" in
                COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE | PREEMPTED) ;;
                *) final="" ;;
            esac
        done
        [ -n "$final" ] && { echo "$states"; return 0; }
        if [ $(($(date +%s) - t0)) -ge "$limit" ]; then
            echo "TIMEOUT after ${limit}s: $states"
            scancel "$id"
            return 1
        fi
        sleep 1
    done
}

submit() { sbatch --parsable "$@" || echo "submit-failed"; }

echo "== 1. a 2-task job equals mpirun -n 2"
j1=$(submit -n 2 -J t1 -o "$w/t1.out" scripts/slurm/run.sbatch tests/scenes/dambreak_2d.ini -q -P time.t_end=0.02 -o "$w/t1")
j1m=$(INLETSPH_LAUNCHER=mpirun submit -n 2 -J t1m -o "$w/t1m.out" scripts/slurm/run.sbatch \
    tests/scenes/dambreak_2d.ini -q -P time.t_end=0.02 -o "$w/t1m")
s1=$(wait_job "$j1" 180)
s1m=$(wait_job "$j1m" 180)
mpirun -n 2 ./inletsph -q -P time.t_end=0.02 -o "$w/t1_ref" tests/scenes/dambreak_2d.ini > "$w/t1_ref.out" 2>&1
check "srun job COMPLETED, exit 0 ($s1, $(job_field "$j1" ExitCode))" [ "$s1 $(job_field "$j1" ExitCode)" = "COMPLETED 0:0" ]
check "mpirun job COMPLETED ($s1m)" [ "$s1m" = "COMPLETED" ]
check "series.csv of the srun job = mpirun -n 2's" cmp -s "$w/t1/series.csv" "$w/t1_ref/series.csv"
check "series.csv of the mpirun job = mpirun -n 2's" cmp -s "$w/t1m/series.csv" "$w/t1_ref/series.csv"
check "final checkpoint of the srun job = mpirun -n 2's (by id)" tests/slurm/same_by_id.py "$w/t1/checkpoint.h5" "$w/t1_ref/checkpoint.h5"

echo "== 4. a bad scene and an unstable run fail and are not requeued"
j4=$(submit -n 1 -J t4 -o "$w/t4.out" scripts/slurm/run.sbatch tests/bad/negative_dx.ini -o "$w/t4")
j4u=$(submit -n 1 -J t4u -o "$w/t4u.out" scripts/slurm/run.sbatch tests/scenes/dambreak_2d.ini -q -P time.dt_min=0.001 -o "$w/t4u")
s4=$(wait_job "$j4" 120)
s4u=$(wait_job "$j4u" 120)
check "bad scene: FAILED, exit 1, no restart ($s4, $(job_field "$j4" ExitCode), restarts $(job_field "$j4" Restarts))" \
    [ "$s4 $(job_field "$j4" ExitCode) $(job_field "$j4" Restarts)" = "FAILED 1:0 0" ]
check "unstable run: FAILED, exit 2, no restart ($s4u, $(job_field "$j4u" ExitCode), restarts $(job_field "$j4u" Restarts))" \
    [ "$s4u $(job_field "$j4u" ExitCode) $(job_field "$j4u" Restarts)" = "FAILED 2:0 0" ]

echo "== 2. the time limit: checkpoint, requeue, continue, finish bit for bit"
# a run of about 100 s on this machine, scaled from the wall time of 0.02 s of the dam break
# under mpirun -n 2 (a third of the difference between a 0.08 s and a 0.02 s run: no
# start-up, no scheduling in it). slurmctld looks at time limits every 30 s and sends the
# signal at the first look within lead + 30 s of the limit, so 10-40 s into each attempt;
# the limit itself ends the job 60-90 s in. The run must outlast 40 s of one attempt on
# any machine, so its simulated time is not bounded by the scene's own t_end (0.25 s; a
# fast machine needs several seconds of sloshing). The snapshot interval grows with it
# (a decimal multiple of 0.01 s) so that the movie stays near 25 frames.
wall_of() {
    local a b
    a=$(date +%s.%N)
    mpirun -n 2 ./inletsph -q -P time.t_end="$1" -o "$w/t2_rate" tests/scenes/dambreak_2d.ini > /dev/null 2>&1
    b=$(date +%s.%N)
    awk -v a="$a" -v b="$b" 'BEGIN { print b - a }'
}
wall1=$(awk -v a="$(wall_of 0.02)" -v b="$(wall_of 0.08)" 'BEGIN { printf "%.2f", (b - a) / 3 }')
read -r t_end snap_dt < <(awk -v w="$wall1" 'BEGIN { if (w < 0.1) w = 0.1;
    k = int(100 * 0.02 * 100 / w + 0.5); if (k < 6) k = 6; if (k > 1000) k = 1000;
    print k / 100, int((k + 24) / 25) / 100 }')
echo "  t_end = $t_end s, snapshots every $snap_dt s (mpirun -n 2 took $wall1 s for 0.02 s)"
t2=$(date +%s)
j2=$(submit -n 2 -J t2 --time=1 --signal=B:USR1@20 -o "$w/t2.out" scripts/slurm/run.sbatch \
    tests/scenes/dambreak_2d.ini -q -P time.t_end="$t_end" -P output.snapshot_dt="$snap_dt" -o "$w/t2")
movie=$(scripts/slurm/movie.sbatch --after "$j2" --tasks 2 "$w/t2" tests/scenes/dambreak_2d.ini)
echo "  $movie"
jenc=$(echo "$movie" | sed -n 's/.*encoded by job \([0-9]*\).*/\1/p')
jarr=$(echo "$movie" | sed -n 's/.*job array \([0-9]*\).*/\1/p')
# an idle machine finishes it in 5-8 min of attempts and requeues; the wait allows for one
# that slows down after the rate above was measured (two more runs started on the same
# 2 cores after it left the job still running after 900 s and 30 requeues)
s2=$(wait_job "$j2" 1800)
echo "  job $j2: $s2 after $(($(date +%s) - t2)) s, $(job_field "$j2" Restarts) requeue(s)"
senc=$(wait_job "${jenc:-0}" 300)
mpirun -n 2 ./inletsph -q -P time.t_end="$t_end" -P output.snapshot_dt="$snap_dt" -o "$w/t2_ref" tests/scenes/dambreak_2d.ini > "$w/t2_ref.out" 2>&1
check "COMPLETED, exit 0 ($s2, $(job_field "$j2" ExitCode))" [ "$s2 $(job_field "$j2" ExitCode)" = "COMPLETED 0:0" ]
check "requeued at least once ($(job_field "$j2" Restarts))" [ "$(job_field "$j2" Restarts)" -ge 1 ]
check "every attempt but the last stopped by the signal with a checkpoint" \
    [ "$(grep -c '^inletsph: stopped by signal 10' "$w/t2.out")" -eq "$(job_field "$j2" Restarts)" ]
check "series.csv = the uninterrupted run's" cmp -s "$w/t2/series.csv" "$w/t2_ref/series.csv"
check "last checkpoint = the uninterrupted run's (by id)" tests/slurm/same_by_id.py "$w/t2/checkpoint.h5" "$w/t2_ref/checkpoint.h5"
snaps_same() {
    local f n=0
    for f in "$w/t2_ref"/snap_[0-9]*.h5; do
        tests/slurm/same_by_id.py "$f" "$w/t2/$(basename "$f")" || return 1
        n=$((n + 1))
    done
    [ "$n" -gt 0 ] && [ "$(ls "$w/t2"/snap_[0-9]*.h5 | wc -l)" -eq "$n" ]
}
check "every snapshot = the uninterrupted run's (by id)" snaps_same
nsnap=$(ls "$w/t2"/snap_[0-9]*.h5 | wc -l)
check "movie: render array and encoding COMPLETED after the run ($(wait_job "${jarr:-0}" 5)$senc)" [ "$senc" = "COMPLETED" ]
movie_made() { [ -s "$w/t2/movie/side.mp4" ] && [ "$(ls "$w/t2/movie/frames"/side_*.png 2> /dev/null | wc -l)" -eq "$nsnap" ]; }
check "movie: side.mp4 with a frame per snapshot ($nsnap)" movie_made

echo "== 3. a 3-task sweep array and its gathered table"
cat > "$w/flows.txt" << 'EOF'
# name  overrides (tests/scenes/inlet_coarse.ini's street inflow)
q050  "inflow.street.flow_rate=50 l/min"
q100  "inflow.street.flow_rate=100 l/min"
q150  "inflow.street.flow_rate=150 l/min"
EOF
sweep=$(SWEEP_SBATCH="-o $w/t3_%A_%a.out" scripts/slurm/sweep.sbatch "$w/flows.txt" tests/scenes/inlet_coarse.ini \
    -q -P time.t_end=0.04 -P grate.g.steady_from=0.02 -o "$w/t3")
echo "  $sweep"
jsw=$(echo "$sweep" | sed -n 's/.*job array \([0-9]*\).*/\1/p')
jga=$(echo "$sweep" | sed -n 's/.*gathered by job \([0-9]*\).*/\1/p')
ssw=$(wait_job "${jsw:-0}" 300)
sga=$(wait_job "${jga:-0}" 120)
check "3 array tasks COMPLETED ($ssw, $(scontrol -o show job "$jsw" 2> /dev/null | grep -c JobState=COMPLETED) tasks)" \
    [ "$ssw $(scontrol -o show job "$jsw" | grep -c JobState=COMPLETED)" = "COMPLETED 3" ]
check "gather job COMPLETED ($sga)" [ "$sga" = "COMPLETED" ]
rows() { grep -c ',done,' "$w/t3/sweep.csv" 2> /dev/null; }
check "sweep.csv: 3 finished tasks with E ($(rows))" [ "$(rows)" = 3 ]
flows_read() { # the swept key as each run resolved it (m3/s)
    awk -F, '$1 == "q050" && $2 > 0.000833 && $2 < 0.000834 { n++ } $1 == "q100" && $2 > 0.001666 &&
        $2 < 0.001667 { n++ } $1 == "q150" && $2 > 0.002499 && $2 < 0.002501 { n++ } END { exit n != 3 }' "$w/t3/sweep.csv"
}
check "sweep.csv: the flow rates 50, 100, 150 l/min from each task's params.ini" flows_read
outputs_made() { [ -s "$w/t3/sweep.md" ] && [ -s "$w/t3/sweep.png" ]; }
check "sweep.md and sweep.png written" outputs_made
[ -f "$w/t3/sweep.md" ] && sed 's/^/    /' "$w/t3/sweep.md"

if [ "$fail" -gt 0 ]; then
    echo "(job outputs and daemon logs kept in $state)"
    KEEP=1
fi
echo
echo "[slurm] $pass passed, $fail failed ($(($(date +%s) - start)) s)"
[ "$fail" -eq 0 ]

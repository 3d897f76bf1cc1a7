#!/usr/bin/env bash
# The sharded generation against a real SLURM (no mock): a single-node cluster on this machine runs the
# job arrays of scripts/slurm/generate.sbatch and the dependent merges of scripts/slurm/merge.sbatch, as
# scripts/slurm/submit.sh submits them, for a small cart-pole and a small quadrotor-maze dataset; the
# merged datasets must be byte-identical (cmp) to single-process `mom generate` runs. On the way:
#   - cart-pole: one running task is killed and requeued by SLURM (`scontrol requeue`) once it has
#     checkpointed; it must resume from its checkpoint, and the merge still runs on the array's success;
#   - quadrotor: the `mom` process of one running task is killed with SIGKILL (the task fails, the merge
#     is cancelled as its dependency can no longer be met); that task alone is resubmitted
#     (TASKS=I scripts/slurm/submit.sh), resumes from its checkpoint, and its merge runs.
#
# Usage (as root, on Debian or Ubuntu):
#   scripts/slurm/ci-test.sh [PATH/TO/mom]
# The mom binary: the argument, else $MOM, else `cargo build --release -p memory-of-motion --bin mom`.
# It installs Debian's slurm-wlm and munge with apt-get when they are missing, starts munged, slurmctld
# and slurmd directly (no systemd) with every file under one temporary folder, and stops every daemon it
# started through their pid files when it exits, passing or failing. SLURM_CI_TIMEOUT (seconds, default
# 150) bounds the waits for the jobs, from their submission; SLURM_CI_KEEP=1 keeps the temporary folder.
# About 45-50 s on 2 busy cores, plus 10-20 s for the packages when they are not installed.
set -euo pipefail

started=$(date +%s)
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
timeout_s=${SLURM_CI_TIMEOUT:-150}
say() { echo "slurm-ci [$(($(date +%s) - started)) s]: $*"; }
die() {
    echo "slurm-ci FAILED: $*" >&2
    exit 1
}

if [ "$(id -u)" -ne 0 ]; then
    die "must run as root (it installs packages and starts slurmd, which launches jobs as their user)"
fi

# --- the mom binary -------------------------------------------------------------------------------------
mom=${1:-${MOM:-}}
if [ -z "$mom" ]; then
    say "building mom (cargo build --release -p memory-of-motion --bin mom)"
    (cd "$repo" && cargo build --release -p memory-of-motion --bin mom)
    mom=${CARGO_TARGET_DIR:-$repo/target}/release/mom
fi
[ -x "$mom" ] || die "no executable mom at $mom"
mom=$(realpath "$mom")

# --- SLURM and munge ------------------------------------------------------------------------------------
need=(slurmctld slurmd munged sbatch squeue scontrol sinfo)
missing() {
    for c in "${need[@]}"; do
        command -v "$c" > /dev/null || return 0
    done
    return 1
}
if missing; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -qq --no-install-recommends slurm-wlm munge > /dev/null ||
        { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge > /dev/null; }
    missing && die "slurm-wlm and munge installed, but some of ${need[*]} are still missing"
fi
say "$(slurmctld -V), munge $(munged -V 2>&1 | awk '{print $1}' | head -1)"

# --- the cluster: one node, everything under one temporary folder ---------------------------------------
tmp=$(mktemp -d /tmp/mom-slurm-ci.XXXXXX)
chmod 755 "$tmp" # munged wants its socket's folders searchable by all
mkdir -p "$tmp"/{etc,run,log,state,spool,work}
mkdir -m 700 "$tmp/munge"
export SLURM_CONF=$tmp/etc/slurm.conf

stop_daemon() { # name: TERM through its pid file, KILL after 10 s
    local f=$tmp/run/$1.pid pid
    [ -f "$f" ] || return 0
    pid=$(cat "$f")
    [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null || return 0
    kill "$pid" 2> /dev/null || true
    for _ in $(seq 100); do
        kill -0 "$pid" 2> /dev/null || return 0
        sleep 0.1
    done
    echo "slurm-ci: $1 (pid $pid) did not stop, killing it" >&2
    kill -9 "$pid" 2> /dev/null || true
}
cleanup() {
    local rc=$?
    set +e
    [ -n "${watcher:-}" ] && kill "$watcher" 2> /dev/null
    if [ -f "$tmp/run/slurmctld.pid" ]; then
        # Jobs first (their slurmstepd would outlive slurmd), then the daemons.
        timeout 10 scancel --quiet --user="$(id -un)" 2> /dev/null
        for _ in $(seq 50); do
            [ -z "$(timeout 5 squeue -h -t running,completing 2> /dev/null)" ] && break
            sleep 0.2
        done
    fi
    stop_daemon slurmd
    stop_daemon slurmctld
    stop_daemon munged
    if [ "$rc" -ne 0 ]; then
        for f in "$tmp"/log/*.log "$tmp"/work/*/logs/*.out; do
            [ -f "$f" ] || continue
            echo "----- $f (tail)" >&2
            tail -n 25 "$f" >&2
        done
    fi
    if [ "${SLURM_CI_KEEP:-0}" = 1 ]; then
        echo "slurm-ci: kept $tmp" >&2
    else
        rm -rf "$tmp"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

free_port() { # a TCP port nobody listens on, from a pseudo-random start
    local p=$((20000 + (RANDOM * 7 + $$) % 20000))
    while (echo > "/dev/tcp/127.0.0.1/$p") 2> /dev/null; do p=$((p + 1)); done
    echo "$p"
}

dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --key-file="$tmp/munge/munge.key" --socket="$tmp/run/munge.socket" \
    --pid-file="$tmp/run/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/seed"
munge -S "$tmp/run/munge.socket" -n | unmunge -S "$tmp/run/munge.socket" > /dev/null ||
    die "munged does not answer"

node=$(hostname -s)
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$slurmd_port" = "$ctld_port" ] && slurmd_port=$((ctld_port + 1))
cpus=$(nproc)
cat > "$SLURM_CONF" << EOF
ClusterName=momci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/run/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SlurmdParameters=config_overrides
ReturnToService=2
InactiveLimit=0
KillWait=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N "$node"
for _ in $(seq 100); do
    state=$(timeout 5 sinfo -h -o %T 2> /dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || die "the node is not idle (sinfo: '$state')"
say "cluster up: node $node with $cpus CPUs, slurmctld port $ctld_port, slurmd port $slurmd_port"

# --- helpers --------------------------------------------------------------------------------------------
deadline=$(($(date +%s) + timeout_s)) # set again when the jobs are submitted
check_time() { [ "$(date +%s)" -lt "$deadline" ] || die "timed out (SLURM_CI_TIMEOUT=$timeout_s s): $1"; }

job_states() { # the states of a job (one line per array task)
    timeout 10 scontrol -o show job "$1" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'
}
wait_ended() { # job...: until none is pending, running or completing
    local j
    while :; do
        check_time "waiting for jobs $*"
        local busy=0
        for j in "$@"; do
            job_states "$j" | grep -qE 'PENDING|RUNNING|CONFIGURING|COMPLETING|REQUEUE|SUSPENDED' && busy=1
        done
        [ $busy = 0 ] && return 0
        sleep 0.2
    done
}
expect_state() { # job state: every task of the job ended in the state
    local s
    s=$(job_states "$1" | sort -u | tr '\n' ' ')
    [ "$s" = "$2 " ] || die "job $1 ended as '$s', expected $2"
}
task_job_id() { # array_job task: the job id of the task
    timeout 10 scontrol -o show job "$1_$2" | sed -n 's/^JobId=\([0-9]*\) .*/\1/p' | head -1
}
wait_for_file() { # path what
    while [ ! -e "$1" ]; do
        check_time "waiting for $2"
        sleep 0.02
    done
}

# --- the two runs: single-process references, then the arrays ------------------------------------------
export MOM=$mom SHARDS=4 SEED=7 CHECKPOINT_EVERY=0 THREADS=1
cp_dir=$tmp/work/cartpole
q_dir=$tmp/work/quadrotor
cp_args="--max-iter 60"
q_args="--max-iter 100"
say "single-process references"
# shellcheck disable=SC2086 # the options lists
"$mom" generate paper-cartpole --starts 80 --seed 7 --threads 2 $cp_args --out "$tmp/work/cartpole-ref.momd" \
    2> "$tmp/log/ref-cartpole.log"
# shellcheck disable=SC2086
"$mom" generate quadrotor-maze --starts 64 --seed 7 --threads 2 $q_args --out "$tmp/work/quadrotor-ref.momd" \
    2> "$tmp/log/ref-quadrotor.log"

deadline=$(($(date +%s) + timeout_s))
say "submitting the cart-pole array (4 tasks) and its merge"
read -r cp_array cp_merge < <(FAMILY=paper-cartpole STARTS=80 OUTDIR=$cp_dir GENERATE_ARGS=$cp_args \
    "$repo/scripts/slurm/submit.sh")
say "submitting the quadrotor array (4 tasks) and its merge"
read -r q_array q_merge < <(FAMILY=quadrotor-maze STARTS=64 OUTDIR=$q_dir GENERATE_ARGS=$q_args \
    "$repo/scripts/slurm/submit.sh")
if [ -z "${cp_merge:-}" ] || [ -z "${q_merge:-}" ]; then die "submit.sh did not print the job ids"; fi
say "jobs: cart-pole $cp_array (merge $cp_merge), quadrotor $q_array (merge $q_merge)"

# Quadrotor task 2 (watched in the background, as on a machine with many cores it runs at the same time
# as cart-pole task 1): once it has checkpointed, its mom process is killed with SIGKILL.
q_ckpt=$q_dir/shards/shard-2-of-4.momshard.checkpoint
kill_quadrotor_task() {
    wait_for_file "$q_ckpt" "the checkpoint of quadrotor task 2"
    local task pid='' p
    task=$(task_job_id "$q_array" 2)
    for _ in $(seq 100); do
        for p in $(timeout 10 scontrol listpids "$task" 2> /dev/null | awk 'NR > 1 {print $1}'); do
            [ "$(cat "/proc/$p/comm" 2> /dev/null)" = mom ] && pid=$p
        done
        [ -n "$pid" ] && break
        sleep 0.02
    done
    [ -n "$pid" ] || die "no mom process in quadrotor task 2 (job $task)"
    [ -e "$q_dir/shards/shard-2-of-4.momshard" ] && die "quadrotor task 2 finished before its kill"
    kill -9 "$pid"
    echo "$task" > "$tmp/run/killed-task"
    say "quadrotor task 2 (job $task): mom (pid $pid) killed with SIGKILL after its checkpoint"
}
kill_quadrotor_task &
watcher=$!

# Cart-pole task 1: once it has checkpointed, SLURM kills and requeues it.
cp_ckpt=$cp_dir/shards/shard-1-of-4.momshard.checkpoint
wait_for_file "$cp_ckpt" "the checkpoint of cart-pole task 1"
[ -e "$cp_dir/shards/shard-1-of-4.momshard" ] && die "cart-pole task 1 finished before its requeue"
timeout 10 scontrol requeue "${cp_array}_1"
# A requeued job waits 2 minutes before it is eligible again; here it may start at once (once it is
# pending again: an earlier begin time is overwritten by the requeue).
while [ "$(job_states "${cp_array}_1")" != PENDING ]; do
    check_time "waiting for cart-pole task 1 to be pending again"
    sleep 0.05
done
timeout 10 scontrol update jobid="${cp_array}_1" StartTime=now
say "cart-pole task 1 requeued after its checkpoint"
wait "$watcher" || die "the kill of quadrotor task 2 failed"
q_task=$(cat "$tmp/run/killed-task")

wait_ended "$cp_array" "$cp_merge" "$q_array" "$q_merge"
expect_state "$cp_array" COMPLETED
expect_state "$cp_merge" COMPLETED
grep -q "resuming from .*shard-1-of-4.momshard.checkpoint" "$cp_dir"/logs/generate-"${cp_array}"_1.out ||
    die "requeued cart-pole task 1 did not resume from its checkpoint"
[ "$(job_states "$q_task")" = FAILED ] || die "quadrotor task 2 ended as $(job_states "$q_task"), expected FAILED"
[ "$(job_states "$q_merge")" = CANCELLED ] ||
    die "the quadrotor merge ended as $(job_states "$q_merge"), expected CANCELLED (its dependency failed)"
[ -e "$q_dir/dataset.momd" ] && die "a quadrotor dataset was merged with a shard missing"
[ -s "$q_ckpt" ] || die "the killed quadrotor task left no checkpoint"
say "cart-pole merged; quadrotor task 2 failed and its merge was cancelled; rerunning task 2 only"

read -r q_rerun q_merge2 < <(TASKS=2 FAMILY=quadrotor-maze STARTS=64 OUTDIR=$q_dir GENERATE_ARGS=$q_args \
    "$repo/scripts/slurm/submit.sh")
[ -n "${q_merge2:-}" ] || die "submit.sh did not print the job ids of the rerun"
wait_ended "$q_rerun" "$q_merge2"
expect_state "$q_rerun" COMPLETED
expect_state "$q_merge2" COMPLETED
grep -q "resuming from .*shard-2-of-4.momshard.checkpoint" "$q_dir"/logs/generate-"${q_rerun}"_2.out ||
    die "the rerun quadrotor task 2 did not resume from its checkpoint"

# --- the merged datasets are the single-process ones, byte for byte --------------------------------------
cmp "$tmp/work/cartpole-ref.momd" "$cp_dir/dataset.momd" || die "cart-pole: merged != single process"
cmp "$tmp/work/quadrotor-ref.momd" "$q_dir/dataset.momd" || die "quadrotor: merged != single process"
for d in "$cp_dir" "$q_dir"; do
    leftovers=$(find "$d/shards" -name '*checkpoint*')
    [ -z "$leftovers" ] || die "checkpoints left behind: $leftovers"
done
say "PASSED: both merged datasets are byte-identical to single-process runs" \
    "($(stat -c %s "$cp_dir/dataset.momd") and $(stat -c %s "$q_dir/dataset.momd") bytes)"

#!/usr/bin/env bash
# The Slurm job array of docs/runs.md §3.1 against Slurm itself: a one-node cluster on this machine runs
# slurm/evolve-array.sbatch as a user submits it, with small settings, and the merged run must
# equal one process running all populations, byte for byte, although
#   - task 0 is requeued mid-run (`scontrol requeue`) and continues from its checkpoint,
#   - task 1 is sent SIGTERM mid-run (`scancel --full --signal=TERM`), leaves a resumable
#     checkpoint and exits 143, and is submitted again,
#   - task 2 first fails (a bad flag): `spikewalk merge` then exits non-zero naming exactly
#     population 2 as missing; once task 2 has run, merge completes.
#
# Usage (as root: it installs Slurm with apt-get if missing and runs munged as the munge user):
#   cargo build && bash tests/slurm/run.sh
# SPIKEWALK_BIN overrides the binary [target/debug/spikewalk]; SPIKEWALK_SLURM_KEEP=1 keeps the
# scratch directory (cluster logs, job logs, run directories) for a look afterwards.
#
# The cluster is private to this script: its own munged socket and key, slurm.conf, spool,
# state and logs in a scratch directory and free ports, so it cannot meet a site's Slurm. Every
# daemon it starts is stopped on exit, however it exits. If the cluster cannot start, the
# script fails; it never skips.
set -Eeuo pipefail
cd "$(dirname "$0")/../.."
repo="$PWD"
started=$SECONDS

bin="${SPIKEWALK_BIN:-target/debug/spikewalk}"
case "$bin" in /*) ;; *) bin="$repo/$bin" ;; esac
job_file="$repo/slurm/evolve-array.sbatch"

# Small settings: a few seconds per task in a debug build on 2 shared cores, but several
# generations long, so that a requeue or a SIGTERM lands mid-run.
seed=7
populations=3
generations=20
flags=(--populations "$populations" --generations "$generations" --popsize 4 --steps 300 --no-viz)

say() { echo "== slurm test ($((SECONDS - started)) s): $*"; }
fail() {
    trap - ERR
    echo "FAILED: slurm test: $*" >&2
    diagnostics >&2 || true
    exit 1
}
trap 'fail "line $LINENO: \`$BASH_COMMAND\` exited $?"' ERR

[ -x "$bin" ] || fail "no spikewalk binary at $bin: run cargo build first (or set SPIKEWALK_BIN)"
[ "$(id -u)" = 0 ] || fail "needs root: it installs Slurm with apt-get if missing and runs munged as the munge user"
command -v python3 >/dev/null || fail "needs python3 (to pick free ports and compare manifests)"

# --- Slurm, installed where it is missing -------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    say "installing Slurm (apt-get install slurmctld slurmd slurm-client munge)"
    export DEBIAN_FRONTEND=noninteractive
    # The packages would start system-wide daemons (which this script would then leave
    # running, or whose failure to start without a slurm.conf fails the install): a
    # policy-rc.d that forbids starting services, for the install only, as in containers.
    policy=""
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        policy=/usr/sbin/policy-rc.d
        printf '#!/bin/sh\n# tests/slurm/run.sh: no service starts while it installs Slurm\nexit 101\n' >"$policy"
        chmod 755 "$policy"
    fi
    installed=0
    apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        slurmctld slurmd slurm-client munge >/dev/null && installed=1
    [ -z "$policy" ] || rm -f "$policy"
    [ "$installed" = 1 ] || fail "apt-get install of Slurm failed"
fi
id munge >/dev/null 2>&1 || fail "no munge user after installing munge"

# --- scratch directory and cleanup ----------------------------------------------------------
scratch="$(mktemp -d "${TMPDIR:-/tmp}/spikewalk-slurm.XXXXXX")"
chmod 755 "$scratch" # the munge user must reach its socket directory
conf="$scratch/slurm.conf"
munge_dir="$scratch/munge"
logs="$scratch/logs"
mkdir -p "$munge_dir" "$scratch/state" "$scratch/spool" "$logs" "$scratch/jobs"
export SLURM_CONF="$conf"

# Slurm commands, never left hanging on an unresponsive controller.
sl() { timeout 30 "$@"; }

diagnostics() {
    [ -n "${scratch:-}" ] && [ -d "$scratch" ] || return 0
    if ctld_alive; then
        echo "--- node and queue"
        timeout 5 sinfo -N -o '%N %t %E' 2>&1 || true
        timeout 5 squeue -a -o '%i %T %r %M' 2>&1 || true
    fi
    for log in "$logs"/*.log "$scratch"/jobs/*.out; do
        [ -f "$log" ] || continue
        echo "--- $log (last 30 lines)"
        tail -n 30 "$log"
    done
}

# Only what this script started: by the pids its daemons wrote, and job processes by the
# SLURM_CONF of this cluster in their environment.
daemon_pid() { [ -f "$1" ] && cat "$1" 2>/dev/null || true; }
ctld_alive() {
    local pid
    pid="$(daemon_pid "$scratch/slurmctld.pid")"
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null
}
ours() {
    local dir pid
    for dir in /proc/[0-9]*; do
        pid="${dir#/proc/}"
        [ "$pid" = "$$" ] && continue
        if grep -qzxF "SLURM_CONF=$conf" "$dir/environ" 2>/dev/null; then
            echo "$pid"
        fi
    done
}
stop_pid() { # pid: TERM, then KILL after 10 s
    local pid="$1" i
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null || return 0
    for ((i = 0; i < 50; i++)); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    kill -KILL "$pid" 2>/dev/null || true
}
cleanup() {
    local status=$? pid i
    trap - EXIT ERR
    set +e
    if ctld_alive; then
        timeout 10 scancel --quiet --user=root >/dev/null 2>&1
        for ((i = 0; i < 50; i++)); do
            [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    stop_pid "$(daemon_pid "$scratch/slurmd.pid")"
    stop_pid "$(daemon_pid "$scratch/slurmctld.pid")"
    for pid in $(ours); do stop_pid "$pid"; done
    stop_pid "$(daemon_pid "$munge_dir/munged.pid")"
    if [ "${SPIKEWALK_SLURM_KEEP:-}" = 1 ] || [ "$status" != 0 ]; then
        echo "slurm test: scratch directory kept: $scratch"
    else
        rm -rf "$scratch"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# --- the single-process reference, while the cluster starts --------------------------------
say "reference: one process runs all $populations populations"
"$bin" evolve --preset paper --seed "$seed" --threads 1 --out "$scratch/single" "${flags[@]}" \
    >"$logs/single.log" 2>&1 &
single_pid=$!

# --- a one-node cluster -------------------------------------------------------------------
say "starting munged, slurmctld and slurmd"
chown munge:munge "$munge_dir"
head -c 1024 /dev/urandom >"$munge_dir/munge.key"
chown munge:munge "$munge_dir/munge.key"
chmod 400 "$munge_dir/munge.key"
runuser -u munge -- munged --key-file="$munge_dir/munge.key" --socket="$munge_dir/socket" \
    --pid-file="$munge_dir/munged.pid" --log-file="$munge_dir/munged.log" \
    --seed-file="$munge_dir/munged.seed" ||
    fail "munged did not start: $(tail -n 5 "$munge_dir/munged.log" 2>/dev/null)"

read -r ctld_port slurmd_port < <(python3 -c '
import socket
sockets = [socket.socket() for _ in range(2)]
for s in sockets:
    s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in sockets))')
host="$(hostname -s 2>/dev/null || uname -n)"
host="${host%%.*}"
cat >"$conf" <<EOF
ClusterName=spikewalk-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$munge_dir/socket
CredType=cred/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$logs/slurmctld.log
SlurmdLogFile=$logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$conf" || fail "slurmctld did not start"
slurmd -f "$conf" || fail "slurmd did not start"

# wait_for SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s; fails naming WHAT on timeout.
wait_for() {
    local limit=$1 what=$2 deadline=$((SECONDS + $1))
    shift 2
    until "$@"; do
        ((SECONDS < deadline)) || fail "timed out after $limit s waiting for $what"
        sleep 0.2
    done
}
node_idle() { [ "$(timeout 10 sinfo -h -N -o %t 2>/dev/null)" = idle ]; }
wait_for 60 "the node to be idle" node_idle
say "cluster up: node $host, controller port $ctld_port"

# --- the job array --------------------------------------------------------------------------
export SPIKEWALK_PRESET=paper SPIKEWALK_SEED="$seed" SPIKEWALK_OUT="$scratch/array" SPIKEWALK_BIN="$bin"
out="$SPIKEWALK_OUT"
submit() { # sbatch options..., then --, then extra evolve flags; prints the job id
    local options=()
    while [ "$1" != -- ]; do options+=("$1"); shift; done
    shift
    sl sbatch --parsable --cpus-per-task=1 --output="$scratch/jobs/%A_%a.out" "${options[@]}" \
        "$job_file" "$@" | cut -d';' -f1
}
job_gone() { [ -z "$(timeout 10 squeue -h -j "$1" -o %i 2>/dev/null)" ]; }
state_of() { sl scontrol show job "$1" | grep -o -m 1 'JobState=[A-Z_]*' | cut -d= -f2; }
exit_of() { sl scontrol show job "$1" | grep -o -m 1 ' ExitCode=[0-9:]*' | cut -d= -f2; }
rows() { # generation rows in population $1's run_<i>.csv
    local file="$out/run_$1.csv"
    [ -f "$file" ] && echo $(($(wc -l <"$file") - 1)) || echo 0
}
has_rows() { (($(rows "$1") >= 1)); }
task_log() { echo "$scratch/jobs/${1}_$2.out"; } # job id, array index
manifest_field() { # population, python expression on the task manifest `m`
    python3 -c 'import json, sys; m = json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' \
        "$out/population_$1/manifest.json" "$2"
}

say "task 2 with a bad flag: it must fail before writing anything"
bad=$(submit --array=2 -- "${flags[@]}" --no-such-flag)
wait_for 60 "the bad task $bad to end" job_gone "$bad"
[ "$(state_of "${bad}_2")" = FAILED ] && [ "$(exit_of "${bad}_2")" = 2:0 ] ||
    fail "the bad task ended $(state_of "${bad}_2") with ExitCode $(exit_of "${bad}_2"), not FAILED with 2:0"
grep -q -- "--no-such-flag" "$(task_log "$bad" 2)" || fail "the bad task's log does not name its bad flag"
[ ! -e "$out/population_2" ] || fail "the bad task left $out/population_2"

say "tasks 0 and 1: the array, one CPU each"
array=$(submit --array=0-1 -- "${flags[@]}")
# Each is stopped as soon as its first generation is on disk.
requeued_at="" signalled_at="" deadline=$((SECONDS + 120))
until [ -n "$requeued_at" ] && [ -n "$signalled_at" ]; do
    ((SECONDS < deadline)) || fail "timed out after 120 s waiting for a generation of tasks 0 and 1"
    if [ -z "$requeued_at" ] && has_rows 0; then
        requeued_at=$(rows 0)
        sl scontrol requeue "${array}_0"
    fi
    if [ -z "$signalled_at" ] && has_rows 1; then
        signalled_at=$(rows 1)
        sl scancel --full --signal=TERM "${array}_1"
    fi
    sleep 0.2
done
say "requeued task 0 at generation $requeued_at of $generations, sent SIGTERM to task 1 at $signalled_at"
for at in "$requeued_at" "$signalled_at"; do
    ((at < generations)) || fail "a task finished before it could be stopped: make the test's tasks longer"
done

# Task 1 stops at its next generation boundary with 143 and a resumable checkpoint.
task1_done() { [ "$(state_of "${array}_1")" != RUNNING ]; }
wait_for 120 "task 1 to stop after SIGTERM" task1_done
wait_for 30 "task 1 to leave the queue" job_gone "${array}_1"
[ "$(exit_of "${array}_1")" = 143:0 ] ||
    fail "task 1 ended with ExitCode $(exit_of "${array}_1") after SIGTERM, not 143:0"
[ -f "$out/population_1/checkpoint" ] || fail "task 1 left no checkpoint"
[ "$(manifest_field 1 'm["status"]')" = interrupted ] ||
    fail "task 1's manifest says $(manifest_field 1 'm["status"]'), not interrupted"
grep -q "resume with: .* evolve --resume --out .* --population-index 1" "$(task_log "$array" 1)" ||
    fail "task 1's log does not give the resume command"
stopped_at=$(manifest_field 1 'm["completed_generations"]')
((stopped_at >= 1 && stopped_at < generations)) ||
    fail "task 1 stopped at generation $stopped_at, not mid-run"

say "task 1 stopped at generation $stopped_at with status 143; submitting it again"
again=$(submit --array=1 -- "${flags[@]}")

# Task 0 is requeued by Slurm itself; Slurm holds a requeued job for about two minutes
# (BeginTime), which the test shortens as an administrator would.
requeued() { [ "$(state_of "${array}_0")" = PENDING ]; }
wait_for 120 "task 0 to be pending again after the requeue" requeued
sl scontrol update JobId="${array}_0" StartTime=now || [ "$(state_of "${array}_0")" != PENDING ]

wait_for 240 "the resumed tasks to end" job_gone "$array"
wait_for 240 "the resubmitted task 1 to end" job_gone "$again"
for task in "${array}_0" "${again}_1"; do
    [ "$(state_of "$task")" = COMPLETED ] || fail "task $task ended $(state_of "$task")"
done
grep -q "DUE TO JOB REQUEUE" "$(task_log "$array" 0)" || fail "task 0's log shows no requeue"
grep -q "restart 1) .*(--resume" "$(task_log "$array" 0)" ||
    fail "task 0 did not continue with --resume after its requeue"
for index in 0 1; do
    sessions=$(manifest_field "$index" '" ".join("%s:%s" % (s["first_generation"], s["status"]) for s in m["sessions"])')
    case "$sessions" in
    "0:interrupted "[1-9]*:complete) ;;
    *) fail "population $index's sessions are [$sessions], not an interrupted one and a resumed one" ;;
    esac
    say "population $index sessions (first generation:status): $sessions"
done

say "merge without population 2: must fail and name it"
merge_status=0
merge_output=$("$bin" merge "$out" 2>&1) || merge_status=$?
echo "$merge_output" | sed 's/^/    merge: /'
[ "$merge_status" = 1 ] || fail "merge of an incomplete run exited $merge_status, not 1"
problems=$(echo "$merge_output" | sed -n 's/.*is incomplete: //p')
case "$problems" in
"population(s) 2 have no task files "*"; run those tasks"*) ;;
*) fail "merge did not list exactly population 2 as missing: $problems" ;;
esac
if echo "$problems" | grep -q "population [01]"; then
    fail "merge lists a complete population: $problems"
fi

say "task 2 submitted again with good flags"
fixed=$(submit --array=2 --cpus-per-task=2 -- "${flags[@]}")
wait_for 240 "task 2 to end" job_gone "$fixed"
[ "$(state_of "${fixed}_2")" = COMPLETED ] || fail "task 2 ended $(state_of "${fixed}_2")"
"$bin" merge "$out" >"$logs/merge.log" 2>&1 || fail "merge of the complete run failed: $(cat "$logs/merge.log")"

say "waiting for the reference run"
wait "$single_pid" || fail "the single-process reference failed: $(tail -n 5 "$logs/single.log")"
same_as_single() { # what: the merged files equal the single-process run's
    local file
    for file in summary.csv best.json $(cd "$scratch/single" && ls run_*.csv); do
        cmp "$scratch/single/$file" "$out/$file" || fail "$1: $file differs from the single-process run's"
    done
    python3 - "$scratch/single/manifest.json" "$out/manifest.json" <<'EOF' ||
import json, sys
single, merged = (json.load(open(path)) for path in sys.argv[1:])
for manifest in (single, merged):
    manifest.pop("sessions")
if single != merged:
    for key in sorted(set(single) | set(merged)):
        if single.get(key) != merged.get(key):
            print(f"manifest.{key}: single {single.get(key)!r}, merged {merged.get(key)!r}")
    sys.exit(1)
EOF
        fail "$1: the merged manifest differs from the single-process run's beyond its sessions"
}
same_as_single "after the merge"
say "run_0..$((populations - 1)).csv, summary.csv and best.json are byte-identical to one process's; the manifests agree apart from their sessions"

# The commands of docs/runs.md §3.1 as they are: the whole array submitted again (finished tasks return
# at once) and the merge as a job that depends on it.
# Where the job file finds spikewalk by itself, it is left to do so.
default_bin=target/debug/spikewalk
if [ -x target/release/spikewalk ]; then default_bin=target/release/spikewalk; fi
if [ "$default_bin" -ef "$bin" ]; then
    say "the whole array submitted again (the job file finds $default_bin), and merge as a dependent job"
    all=$(SPIKEWALK_BIN="" submit --array=0-$((populations - 1)) -- "${flags[@]}")
else
    say "the whole array submitted again, and merge as a dependent job"
    all=$(submit --array=0-$((populations - 1)) -- "${flags[@]}")
fi
merge_job=$(sl sbatch --parsable --dependency=afterany:"$all" --output="$scratch/jobs/merge-%j.out" \
    --wrap "$(printf '%q merge %q' "$bin" "$out")")
wait_for 120 "the array submitted again and the merge job to end" job_gone "$merge_job"
for task in $(seq 0 $((populations - 1))); do
    [ "$(state_of "${all}_$task")" = COMPLETED ] || fail "task $task, submitted again, ended $(state_of "${all}_$task")"
done
[ "$(state_of "$merge_job")" = COMPLETED ] ||
    fail "the merge job ended $(state_of "$merge_job"): $(cat "$scratch/jobs/merge-$merge_job.out")"
same_as_single "after the array ran again"
say "passed in $((SECONDS - started)) s"

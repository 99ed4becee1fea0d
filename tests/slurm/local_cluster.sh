#!/usr/bin/env bash
# Start/stop a private one-node Slurm cluster on localhost for tests.
#
#   local_cluster.sh install               apt-get install slurm-wlm + munge
#   local_cluster.sh start STATE_DIR       write config, start munged/slurmctld/slurmd
#   local_cluster.sh env   STATE_DIR       print exports for clients: eval "$(... env DIR)"
#   local_cluster.sh wait  STATE_DIR ID [SECS]   poll squeue until job ID is gone
#   local_cluster.sh stop  STATE_DIR       stop the daemons started by `start`
#
# Everything (slurm.conf, munge key/socket, spool, logs, pid files) lives in
# STATE_DIR; nothing under /etc, /run or /var is read or written, so a system
# munged/slurm (if any) is left alone. The daemons run as the invoking user
# (SlurmUser = SlurmdUser = that user, root not required), so jobs must be
# submitted by that user. No cgroups, no accounting, no systemd: works in
# plain containers. Tested with Debian bookworm's Slurm 22.05 / munge 0.5.15.
set -euo pipefail

START_TIMEOUT=${LOCAL_SLURM_START_TIMEOUT:-60}   # seconds to wait for an idle node
STOP_TIMEOUT=${LOCAL_SLURM_STOP_TIMEOUT:-30}     # seconds to wait for the daemons to exit

die() { echo "local_cluster: $*" >&2; exit 1; }
log() { echo "local_cluster: $*" >&2; }

usage() {
    sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
}

# Absolute path of the existing directory STATE_DIR.
state_dir() {
    [[ -n ${1:-} ]] || usage
    [[ -d $1 ]] || die "no such directory: $1"
    (cd "$1" && pwd -P)
}

# ---------------------------------------------------------------- install
cmd_install() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        log "slurm and munge already installed"
        return 0
    fi
    local sudo=()
    [[ $(id -u) -eq 0 ]] || sudo=(sudo)
    # The packages' postinst may start system munge/slurm services where systemd
    # runs; that is harmless (they use /etc and default sockets, we do not).
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y \
        --no-install-recommends slurm-wlm munge
}

# ---------------------------------------------------------------- helpers
# Print the last lines of every log in STATE_DIR/log (for failure reports).
dump_logs() {
    local f
    for f in "$S"/log/*; do
        [[ -s $f ]] || continue
        echo "----- tail of $f -----" >&2
        tail -n 25 "$f" >&2
    done
}

# Exit trap of `start`: on failure show the logs and stop what was started.
on_start_exit() {
    (($1 == 0)) && return
    trap - EXIT
    dump_logs
    stop_daemons || true
    exit "$1"
}

fail() {
    log "$*"
    exit 1
}

# True if TCP port $1 on localhost is unused (nobody listening, not in ss).
port_free() {
    local p=$1
    if command -v ss >/dev/null; then
        ss -Htan "( sport = :$p )" 2>/dev/null | grep -q . && return 1
    fi
    # A successful connect means someone listens there.
    if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then return 1; fi
    return 0
}

# Pick a random free port in 20000..59999, different from $1 (if given).
pick_port() {
    local p
    for _ in $(seq 1 100); do
        p=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
        [[ $p != "${1:-}" ]] && port_free "$p" && { echo "$p"; return 0; }
    done
    die "no free TCP port found"
}

# pid recorded in pid file $1 if that process is alive AND was started for this
# STATE_DIR (its command line names a file in $S); guards against stale or
# reused pids, so `stop` never signals anything it did not start.
live_pid() {
    local pidf=$1 pid
    [[ -s $pidf ]] || return 1
    pid=$(tr -dc '0-9' <"$pidf")
    [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null || return 1
    tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qF -- "$S/" || return 1
    echo "$pid"
}

# Wait (at most 10 s) until the pid file $1 names a live process of ours.
wait_pidfile() {
    local t0=$SECONDS
    while ((SECONDS - t0 < 10)); do
        live_pid "$1" >/dev/null && return 0
        sleep 0.1
    done
    return 1
}

# SIGTERM the daemons named by the pid files "$@" (all at once: each takes
# ~2 s to exit), wait up to STOP_TIMEOUT s, then SIGKILL what is left.
stop_pids() {
    local pidf pid pids=()
    for pidf in "$@"; do
        if pid=$(live_pid "$pidf"); then
            pids+=("$pid")
            kill -TERM "$pid" 2>/dev/null || true
        fi
    done
    for _ in $(seq 1 $((STOP_TIMEOUT * 10))); do
        for pid in "${pids[@]}" ""; do
            [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null && break
        done
        [[ -z $pid ]] && break      # none alive
        sleep 0.1
    done
    for pid in "${pids[@]}"; do
        if kill -0 "$pid" 2>/dev/null; then
            log "pid $pid ignored SIGTERM for ${STOP_TIMEOUT}s, sending SIGKILL"
            kill -KILL "$pid" 2>/dev/null || true
        fi
    done
    rm -f "$@"
}

stop_daemons() {
    # Cancel our jobs first so slurmd can clean up their slurmstepd processes
    # (those are not tracked by pid files).
    if live_pid "$S/run/slurmctld.pid" >/dev/null; then
        local jobs
        jobs=$(SLURM_CONF="$S/slurm.conf" timeout 10 squeue -h -o %A 2>/dev/null || true)
        if [[ -n $jobs ]]; then
            # shellcheck disable=SC2086
            SLURM_CONF="$S/slurm.conf" timeout 10 scancel $jobs 2>/dev/null || true
            for _ in $(seq 1 50); do
                [[ -z $(SLURM_CONF="$S/slurm.conf" timeout 5 squeue -h -o %A 2>/dev/null) ]] && break
                sleep 0.2
            done
        fi
    fi
    stop_pids "$S/run/slurmd.pid" "$S/run/slurmctld.pid" "$S/run/munged.pid"
}

# ---------------------------------------------------------------- start
cmd_start() {
    [[ -n ${1:-} ]] || usage
    mkdir -p "$1"
    S=$(state_dir "$1")
    for b in munged mungekey slurmctld slurmd sinfo; do
        command -v "$b" >/dev/null || die "$b not found (run: $0 install)"
    done
    if live_pid "$S/run/slurmctld.pid" >/dev/null || live_pid "$S/run/munged.pid" >/dev/null ||
        live_pid "$S/run/slurmd.pid" >/dev/null; then
        die "a cluster is already running in $S (run: $0 stop $S)"
    fi

    local user host ctld_port slurmd_port
    user=$(id -un)
    host=$(hostname -s 2>/dev/null || uname -n | cut -d. -f1)
    [[ -n $host ]] || die "cannot determine the host name"
    # slurm.conf cannot quote paths; unix socket paths are limited to 108 bytes.
    [[ $S != *[[:space:]]* ]] || die "STATE_DIR must not contain whitespace: $S"
    ((${#S} <= 80)) || die "STATE_DIR path too long for the munge socket (max 80 chars): $S"

    ctld_port=$(pick_port)
    slurmd_port=$(pick_port "$ctld_port")

    # From here on, any failure (also an unexpected one under set -e) prints
    # the daemons' logs and stops what was already started.
    trap 'on_start_exit $?' EXIT

    # Fresh state each start (a stale StateSaveLocation could resurrect jobs).
    rm -rf "$S/munge" "$S/spool" "$S/run" "$S/log" "$S/slurm.conf"
    mkdir -p "$S/munge" "$S/spool/ctld" "$S/spool/d" "$S/run" "$S/log"
    # munged refuses dirs writable by group/other, and its socket dir must be
    # searchable by all (0755); the key itself is 0400.
    chmod 0755 "$S" "$S/munge" "$S/run" "$S/spool" "$S/log"

    # --- munge: private key, socket, pid, log and seed file ---------------
    mungekey --create --keyfile="$S/munge/munge.key" >/dev/null 2>&1 ||
        dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none
    chmod 0400 "$S/munge/munge.key"
    local sock="$S/munge/munge.socket"
    # munged forks and its parent exits only after the socket is ready.
    # --force: munged otherwise refuses a socket whose parent dirs are not all
    # world-searchable ("Socket is inaccessible: execute permissions for all
    # required"), e.g. any STATE_DIR under `mktemp -d` (0700); only the
    # daemons and jobs of this user need the socket, so a warning is enough.
    if ! munged --force --key-file="$S/munge/munge.key" --socket="$sock" \
        --pid-file="$S/run/munged.pid" --log-file="$S/log/munged.log" \
        --seed-file="$S/munge/munged.seed" </dev/null >>"$S/log/munged.out" 2>&1; then
        fail "munged failed to start"
    fi
    wait_pidfile "$S/run/munged.pid" || fail "munged did not write its pid file"

    # --- node size ---------------------------------------------------------
    # Only CPUs and RealMemory are configured (no Sockets/Cores/Threads): with
    # a topology and ThreadsPerCore>1 Slurm allocates whole cores, so on a
    # 2-vCPU hyperthreaded CI runner only one job would run at a time. The
    # values must not exceed what slurmd detects (`slurmd -C`), or the node is
    # drained ("Low RealMemory"/"Low CPUs"); nproc and a cgroup memory limit
    # lower them further inside a restricted container.
    local hw cpus mem lim
    hw=$(slurmd -C 2>/dev/null | head -n1 || true)
    cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$hw")
    mem=$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"$hw")
    [[ -n $cpus ]] || cpus=$(nproc)
    [[ -n $mem ]] || mem=$(awk '/^MemTotal:/ {print int($2 / 1024)}' /proc/meminfo)
    ((cpus <= $(nproc))) || cpus=$(nproc)
    lim=$(cat /sys/fs/cgroup/memory.max /sys/fs/cgroup/memory/memory.limit_in_bytes 2>/dev/null |
        grep -m1 -x '[0-9]*' || true)
    [[ -n $lim ]] && ((lim / 1048576 < mem)) && mem=$((lim / 1048576))

    # --- slurm.conf -------------------------------------------------------
    cat >"$S/slurm.conf" <<EOF
# Generated by tests/slurm/local_cluster.sh -- private one-node test cluster.
ClusterName=localtest
# Explicit address: works even if the hostname does not resolve.
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
# Private munged socket (used by auth/munge and cred/munge).
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$S/spool/ctld
SlurmdSpoolDir=$S/spool/d
SlurmctldPidFile=$S/run/slurmctld.pid
SlurmdPidFile=$S/run/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups, no accounting: nothing that needs root, systemd or a database.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
# No mail(1) installed: avoids "error: Configured MailProg is invalid".
MailProg=/bin/true
MpiDefault=none
SwitchType=switch/none
# Schedule single CPUs and memory (default select/linear gives each job the
# whole node). Without DefMemPerCPU a job without --mem gets all the node's
# memory, so jobs would again run one at a time.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
DefMemPerCPU=$((mem / cpus))
# Node comes back by itself; short timeouts so tests do not wait long.
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MessageTimeout=10
InactiveLimit=0
KillWait=5
MinJobAge=300
SchedulerParameters=sched_interval=1
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF="$S/slurm.conf"

    # --- slurmctld + slurmd (they daemonize and write their pid files) -----
    # -f names the config on the command line so `stop` can recognise them.
    slurmctld -f "$SLURM_CONF" </dev/null >>"$S/log/slurmctld.out" 2>&1 ||
        fail "slurmctld failed to start"
    wait_pidfile "$S/run/slurmctld.pid" || fail "slurmctld exited during startup"
    slurmd -f "$SLURM_CONF" -N "$host" </dev/null >>"$S/log/slurmd.out" 2>&1 ||
        fail "slurmd failed to start"
    wait_pidfile "$S/run/slurmd.pid" || fail "slurmd exited during startup"

    # --- wait until the node is idle --------------------------------------
    local t0=$SECONDS state=""
    while ((SECONDS - t0 < START_TIMEOUT)); do
        live_pid "$S/run/slurmctld.pid" >/dev/null || fail "slurmctld died"
        live_pid "$S/run/slurmd.pid" >/dev/null || fail "slurmd died"
        state=$(timeout 10 sinfo -h -n "$host" -o %T 2>/dev/null | head -n1 || true)
        case $state in
        idle) trap - EXIT
            log "cluster up in $S (node $host, ${cpus} CPUs, ${mem} MB," \
            "ports $ctld_port/$slurmd_port, $((SECONDS - t0))s)"
            return 0 ;;
        drain* | down* | fail* | inval*)
            fail "node $host is $state: $(timeout 10 sinfo -h -R 2>/dev/null || true)" ;;
        esac
        sleep 0.5
    done
    fail "node $host not idle after ${START_TIMEOUT}s (state: '${state}')"
}

# ---------------------------------------------------------------- env/wait/stop
cmd_env() {
    S=$(state_dir "${1:-}")
    [[ -f $S/slurm.conf ]] || die "no cluster config in $S (run: $0 start $S)"
    # Clients find munged's socket via AuthInfo=socket=... in slurm.conf.
    printf 'export SLURM_CONF=%q\n' "$S/slurm.conf"
}

# Wait until job ID (array or single) has left the queue, then print one line
# per job/array task: "JobId=.. [ArrayTaskId=..] JobState=.. ExitCode=.."
# (scontrol keeps finished jobs for MinJobAge=300 s). Fails on timeout, when
# slurmctld is gone, or when the node got drained/downed (a job whose launch
# fails is reported COMPLETED/0:0 by Slurm 22.05 but drains the node, so
# also check the job's output files).
cmd_wait() {
    S=$(state_dir "${1:-}")
    local id=${2:?job id} limit=${3:-120} t0=$SECONDS out reason gone=0
    export SLURM_CONF="$S/slurm.conf"
    while ((SECONDS - t0 < limit)); do
        live_pid "$S/run/slurmctld.pid" >/dev/null || die "slurmctld is not running ($S/log)"
        reason=$(timeout 10 sinfo -h -R -o %E 2>/dev/null || true)
        [[ -z $reason ]] || die "node drained/down: $reason (see $S/log/slurmd.log)"
        if out=$(timeout 10 squeue -h -j "$id" -o %A 2>&1); then
            [[ -z $out ]] && { gone=1; break; }  # no longer pending/running
        elif [[ $out == *"Invalid job id"* ]]; then
            gone=1; break                        # already purged
        fi
        sleep 0.5
    done
    ((gone)) || die "job $id still queued/running after ${limit}s"
    timeout 10 scontrol -o show job "$id" 2>/dev/null | awk '{
        out = ""
        for (i = 1; i <= NF; i++)
            if ($i ~ /^(JobId|ArrayTaskId|JobState|ExitCode)=/) out = out " " $i
        print substr(out, 2) }' || true
}

cmd_stop() {
    [[ -n ${1:-} ]] || usage
    [[ -d $1 ]] || { log "nothing to stop in $1"; return 0; }
    S=$(state_dir "$1")
    stop_daemons
    log "cluster in $S stopped"
}

case ${1:-} in
install) cmd_install ;;
start) cmd_start "${2:-}" ;;
env) cmd_env "${2:-}" ;;
wait) shift; [[ $# -ge 2 ]] || usage; cmd_wait "$@" ;;
stop) cmd_stop "${2:-}" ;;
*) usage ;;
esac

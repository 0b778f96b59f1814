#!/usr/bin/env bash
# README's Slurm job array, run for real on this machine (issue 35 items 5 and 6): a one-node
# Slurm cluster of our own (munged, slurmctld, slurmd; no systemd, no cgroups), then
#
#   sbatch --wait --job-name=wbc-sweep --chdir=REPO --output=WORK/log/task-%a.out \
#       --array=1-4 --cpus-per-task=1 WORK/shard.sbatch
#
# whose script is README's one line, `wbc sweep SPEC -o WORK/parts --shard "$SLURM_ARRAY_TASK_ID/4"`
# (no --jobs: wbc's default, the CPUs the task may use, honours SLURM_CPUS_PER_TASK), then
# `wbc sweep merge WORK/merged WORK/parts/shard-*-of-4.json`, one unsharded
# `wbc sweep SPEC -o WORK/serial`, and `cmp` of the two results.csv. On success it prints one line:
#
#   slurm-sweep: 4 array tasks, 32 plays, merged results.csv == serial results.csv (cmp), 25 s
#
#   scripts/slurm-sweep.sh [WBC] [SPEC]      # as root on Debian 12 (CI: .ci/run)
#
# WBC:  the wbc binary (or env WBC; default ./target/release/wbc)
# SPEC: the sweep (or env SPEC; default sweeps/mass_mismatch.toml, 32 plays)
# env:  WORK     work dir, wiped at the start (default target/slurm-sweep)
#       TASKS    array tasks (default 4)
#       TIMEOUT  hard limit in seconds on everything but the apt-get install (default 240)
#       SLURMCTLD_PORT, SLURMD_PORT (default 16817, 16818: not a system Slurm's 6817/6818)
#
# Installs slurm-wlm and munge with apt-get when missing (log: WORK/log/apt.log). Everything
# else lives in WORK: slurm.conf (clients find it through SLURM_CONF; /etc/slurm is not read),
# the munge key, socket, seed and log (a munged of our own; the system's /etc/munge and
# /run/munge are neither needed nor touched), the controller's state, slurmd's spool, the logs.
# Whatever happens (error, timeout, Ctrl-C, TERM), the exit trap cancels the job, stops the
# daemons it started and kills any job step left behind. A re-run first does the same to a
# previous run's leftovers in WORK (even one killed with SIGKILL), then wipes WORK.
#
# Gotchas this handles:
# - Stopping slurmd does not end running job steps (slurmstepd outlives it by design): jobs are
#   cancelled first, stray steps killed after.
# - `sbatch --wait` polls 2 s after submitting, 8 s later, then every 32 s (a job done in 12 s
#   returns at 42 s), unless MinJobAge <= 5: then every 2 s. (MinJobAge=0, "never purge", is
#   refused: "MinJobAge must be at least 2".)
# - Without accounting (no slurmdbd) there is no sacct: each task's exit code is read from
#   slurmctld.log (sbatch --wait gives only the highest).
# - Debian's packages ship no slurm.conf and their services (munge, slurmctld, slurmd) may or
#   may not start on install (policy-rc.d, systemd): ours use none of them, nor /etc/munge's key.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repo="$(pwd -P)"
t0=$(date +%s)
export PATH="$PATH:/usr/sbin:/sbin"

wbc="${1:-${WBC:-./target/release/wbc}}"
spec="${2:-${SPEC:-sweeps/mass_mismatch.toml}}"
work="${WORK:-target/slurm-sweep}"
tasks="${TASKS:-4}"
timeout_s="${TIMEOUT:-240}"
ctld_port="${SLURMCTLD_PORT:-16817}"
d_port="${SLURMD_PORT:-16818}"

log_dir=""      # set once WORK exists: progress and failure reports read it
child=""        # the bounded command running now (killed by the trap)
job=""          # the job array's id
deadline=""     # epoch seconds: TIMEOUT after the install

die() { echo "slurm-sweep: error: $*" >&2; exit 1; }
elapsed() { echo $(($(date +%s) - t0)); }
say() { [ -z "$log_dir" ] || echo "[$(elapsed) s] $*" >>"$log_dir/progress.log"; }

[ "$(id -u)" -eq 0 ] || die "run as root (it installs packages and runs Slurm's daemons)"
[ -x "$wbc" ] || die "no wbc binary at $wbc (build it: make build, or pass WBC)"
[ -f "$spec" ] || die "no sweep spec $spec"
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || die "TASKS=$tasks is not a positive integer"
[[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || die "TIMEOUT=$timeout_s is not a positive integer"
wbc="$(cd "$(dirname "$wbc")" && pwd -P)/$(basename "$wbc")"
spec="$(cd "$(dirname "$spec")" && pwd -P)/$(basename "$spec")"
mkdir -p "$work"
work="$(cd "$work" && pwd -P)"
case "$work" in
  / | "$repo" | "$HOME" | /tmp | /root) die "refusing to use $work as the work dir (it is wiped)" ;;
  *[[:space:]]*) die "the work dir may not contain spaces (slurm.conf): $work" ;;
esac
sock="$work/munge/munge.socket"
[ ${#sock} -lt 100 ] || die "munge socket path too long for a Unix socket: $sock (set WORK)"
conf="$work/slurm.conf"

# --- our processes, found by what they hold in WORK (not by name) --------------------------
# Daemons: munged, slurmctld (and its slurmscriptd), slurmd whose command line names WORK/.
# Job steps: slurmstepd with a file open in WORK/ (its log, the task's output); each step runs
# in a session of its own with the job's processes (wbc), which die with it.
# (Bash builtins only: a scan of /proc forks nothing.)
stat_field() {  # stat_field PID N: field N after the command name in /proc/PID/stat (1: state, 4: session)
  local s a
  { read -r s <"/proc/$1/stat"; } 2>/dev/null || return 1
  read -r -a a <<<"${s##*) }"
  echo "${a[$(($2 - 1))]}"
}
scan() {  # scan: our_munged, our_slurmctld, our_slurmd, our_steps := the pids of ours
  local p comm fd args
  our_munged=() our_slurmctld=() our_slurmd=() our_steps=()
  for p in /proc/[0-9]*; do
    { read -r comm <"$p/comm"; } 2>/dev/null || continue
    case "$comm" in
      munged | slurmctld | slurmd)
        { mapfile -d '' -t args <"$p/cmdline"; } 2>/dev/null || continue
        [[ " ${args[*]} " == *"$work/"* ]] || continue
        eval "our_$comm+=(\"\${p#/proc/}\")"
        ;;
      slurmstepd)
        for fd in "$p"/fd/*; do
          if [[ "$(readlink "$fd" 2>/dev/null)" == "$work/"* ]]; then our_steps+=("${p#/proc/}"); break; fi
        done
        ;;
    esac
  done
}
alive() { local st; st="$(stat_field "$1" 1)" && [ "$st" != Z ]; }
stop_pids() {  # stop_pids PID...: TERM, up to 10 s, then KILL
  local p i left
  [ $# -gt 0 ] || return 0
  kill "$@" 2>/dev/null || true
  for i in $(seq 50); do
    left=()
    for p in "$@"; do alive "$p" && left+=("$p"); done
    [ ${#left[@]} -gt 0 ] || return 0
    sleep 0.2
  done
  kill -9 "${left[@]}" 2>/dev/null || true
}
# Cancel every job of our cluster (it has only ours) and wait for their steps to end.
cancel_jobs() {
  local i
  [ -f "$conf" ] && [ ${#our_slurmctld[@]} -gt 0 ] && [ ${#our_munged[@]} -gt 0 ] || return 0
  SLURM_CONF="$conf" timeout 10 scancel --quiet --user=root 2>/dev/null || true
  for i in $(seq 50); do
    [ -z "$(SLURM_CONF="$conf" timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
    sleep 0.2
  done
}
stop_all() {
  local p s sid own sessions=()
  scan
  cancel_jobs
  # slurmd first, munged last (the others talk through it while they stop).
  stop_pids "${our_slurmd[@]}"
  stop_pids "${our_slurmctld[@]}"
  stop_pids "${our_munged[@]}"
  scan
  [ ${#our_steps[@]} -gt 0 ] || return 0
  own="$(stat_field $$ 4)"
  for p in "${our_steps[@]}"; do
    sid="$(stat_field "$p" 4)" && [ "$sid" -gt 1 ] && [ "$sid" != "$own" ] && sessions+=("$sid")
  done
  for p in /proc/[0-9]*; do
    sid="$(stat_field "${p#/proc/}" 4)" || continue
    for s in "${sessions[@]}"; do [ "$sid" != "$s" ] || kill -9 "${p#/proc/}" 2>/dev/null; done
  done
  kill -9 "${our_steps[@]}" 2>/dev/null || true
  return 0
}

tasks_shown=""  # set once a failed array's task outputs are on stderr
tail_logs() {  # the end of every log, for a failure report
  local f d
  for f in progress munged slurmctld slurmd sbatch merge serial $(cd "$log_dir" && ls task-*.out 2>/dev/null); do
    case "$f" in
      task-*) [ -z "$tasks_shown" ] || continue; f="$log_dir/$f" ;;
      # The daemons' stderr (-D) repeats their log; it matters only if they died before opening it.
      munged | slurmctld | slurmd) d="$f"; f="$log_dir/$d.log"; [ -s "$f" ] || f="$log_dir/$d.out" ;;
      progress) f="$log_dir/$f.log" ;;
      *) f="$log_dir/$f.out" ;;
    esac
    [ -s "$f" ] || continue
    echo "--- tail $f" >&2
    tail -n 10 "$f" | sed 's/^/  | /' >&2
  done
}
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  set +e
  if [ -n "$child" ]; then kill "$child" 2>/dev/null; wait "$child" 2>/dev/null; fi
  stop_all
  if [ "$rc" -ne 0 ]; then
    if [ -n "$log_dir" ] && [ -d "$log_dir" ]; then tail_logs; fi
    echo "slurm-sweep: FAILED (exit $rc) after $(elapsed) s; logs in ${log_dir:-$work}" >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'echo "slurm-sweep: error: interrupted (SIGINT)" >&2; exit 130' INT
trap 'echo "slurm-sweep: error: terminated (SIGTERM)" >&2; exit 143' TERM

# bounded LOG CMD...: run CMD within what is left of TIMEOUT, output to LOG, in the background
# so that a signal reaches the trap at once. Returns CMD's exit code (124: out of time).
bounded() {
  local out="$1" left rc=0
  shift
  left=$((deadline - $(date +%s)))
  [ "$left" -gt 0 ] || die "out of time (TIMEOUT=$timeout_s s) before: $*"
  timeout -k 5 "$left" "$@" >"$out" 2>&1 &
  child=$!
  wait "$child" || rc=$?
  child=""
  return "$rc"
}
check_time() { [ "$(date +%s)" -lt "$deadline" ] || die "out of time (TIMEOUT=$timeout_s s) $*"; }

# --- a previous run's leftovers, then a clean WORK ------------------------------------------
stop_all
rm -rf "$work"
mkdir -p "$work"/{run,log,munge,ctld,spool,parts}
log_dir="$work/log"
say "work dir $work wiped"

# --- packages -----------------------------------------------------------------------------
need=(slurmctld slurmd sbatch squeue scancel sinfo munged munge unmunge)
missing=()
for cmd in "${need[@]}"; do command -v "$cmd" >/dev/null 2>&1 || missing+=("$cmd"); done
install_s=0
if [ ${#missing[@]} -gt 0 ]; then
  say "installing slurm-wlm munge (missing: ${missing[*]})"
  t_install=$(date +%s)
  export DEBIAN_FRONTEND=noninteractive
  {
    timeout 900 apt-get install -y -q slurm-wlm munge \
      || { timeout 300 apt-get update -q && timeout 900 apt-get install -y -q slurm-wlm munge; }
  } >"$log_dir/apt.log" 2>&1 || die "apt-get install slurm-wlm munge failed: $(tail -5 "$log_dir/apt.log")"
  for cmd in "${need[@]}"; do
    command -v "$cmd" >/dev/null 2>&1 || die "$cmd still missing after apt-get install slurm-wlm munge"
  done
  install_s=$(($(date +%s) - t_install))
  say "installed in $install_s s"
fi
deadline=$(($(date +%s) + timeout_s))

# --- slurm.conf ---------------------------------------------------------------------------
host="$(hostname -s)"
cpus="$(nproc)"
for port in "$ctld_port" "$d_port"; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
    die "port $port is in use (another Slurm?); set SLURMCTLD_PORT / SLURMD_PORT"
  fi
done
cat >"$conf" <<EOF
# Written by scripts/slurm-sweep.sh: one node, no cgroups, root, all state in $work.
ClusterName=wbcsweep
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$work/ctld
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$work/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
# Start the next array tasks as soon as cores free up (the default may wait 3 s).
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
# At most 5 (at least 2): sbatch --wait polls every 2 s instead of backing off to 8 s, then 32 s
# (it quadruples its sleep while that is under MinJobAge/2, integer division). A task's exit code stays in
# slurmctld.log whether or not its record is purged.
MinJobAge=5
MailProg=/bin/true
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
: >"$work/plugstack.conf"
export SLURM_CONF="$conf"

# --- daemons ------------------------------------------------------------------------------
# munged of our own: key, socket, seed, pid and log in WORK. --force: the checkout may sit
# under group-writable dirs.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$work/munge/munge.key"
munged -F --force --key-file="$work/munge/munge.key" --socket="$sock" \
  --pid-file="$work/run/munged.pid" --log-file="$log_dir/munged.log" \
  --seed-file="$work/munge/munged.seed" >>"$log_dir/munged.out" 2>&1 &
munged_pid=$!
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.2; done
[ -S "$sock" ] || die "munged did not start (no socket $sock)"
munge -S "$sock" -n | unmunge -S "$sock" >/dev/null 2>&1 \
  || die "munge credential round trip through $sock failed"
say "munged up"

slurmctld -D -c -f "$conf" >>"$log_dir/slurmctld.out" 2>&1 &
slurmctld_pid=$!
slurmd -D -f "$conf" -N "$host" >>"$log_dir/slurmd.out" 2>&1 &
slurmd_pid=$!

state=""
while :; do
  for d in munged slurmctld slurmd; do
    pid="${d}_pid"
    alive "${!pid}" || die "$d exited at start-up"
  done
  state="$(timeout 5 sinfo -h -N -n "$host" -o '%T' 2>/dev/null | head -1 || true)"
  [ "$state" = idle ] && break
  check_time "waiting for node $host to come up idle (sinfo says '${state:-nothing}')"
  sleep 0.3
done
say "slurm up: node $host idle with $cpus CPUs"

# --- the job array (README's) -------------------------------------------------------------
cat >"$work/shard.sbatch" <<EOF
#!/bin/sh
#SBATCH --array=1-$tasks
#SBATCH --cpus-per-task=1
exec "$wbc" sweep "$spec" -o "$work/parts" --shard "\$SLURM_ARRAY_TASK_ID/$tasks"
EOF
sbatch_cmd=(sbatch --wait --job-name=wbc-sweep --chdir="$repo" --output="$log_dir/task-%a.out"
  --array="1-$tasks" --cpus-per-task=1 "$work/shard.sbatch")
say "${sbatch_cmd[*]}"
t_array=$(date +%s)
# sbatch --wait prints the job id, then returns once every task has ended, with the highest of
# their exit codes. In the background, so that the job id is known while it waits and a signal
# reaches the trap at once.
sbatch_rc=0
left=$((deadline - $(date +%s)))
[ "$left" -gt 0 ] || die "out of time (TIMEOUT=$timeout_s s) before sbatch"
timeout -k 5 "$left" "${sbatch_cmd[@]}" >"$log_dir/sbatch.out" 2>&1 &
child=$!
for _ in $(seq 100); do
  job="$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$log_dir/sbatch.out" 2>/dev/null)"
  [ -n "$job" ] && break
  [ -d "/proc/$child" ] || break
  sleep 0.1
done
wait "$child" || sbatch_rc=$?
child=""
[ -n "$job" ] || job="$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$log_dir/sbatch.out")"
[ -n "$job" ] || die "sbatch refused the job array (exit $sbatch_rc): $(cat "$log_dir/sbatch.out")"
[ "$sbatch_rc" -ne 124 ] || die "job array $job not done within TIMEOUT=$timeout_s s"
array_s=$(($(date +%s) - t_array))
say "job array $job done in $array_s s (sbatch exit $sbatch_rc)"
# Every task's own exit code, from the controller's log (no accounting here to ask).
failed=()
for k in $(seq "$tasks"); do
  grep -q "_job_complete: JobId=${job}_${k}(.*) WEXITSTATUS 0\$" "$log_dir/slurmctld.log" \
    && [ -s "$work/parts/shard-$k-of-$tasks.json" ] || failed+=("$k")
done
if [ "$sbatch_rc" -ne 0 ] || [ ${#failed[@]} -gt 0 ]; then
  for k in "${failed[@]}"; do
    echo "slurm-sweep: array task $k ($(grep -o "_job_complete: JobId=${job}_${k}(.*) W[A-Z]* [0-9]*" \
      "$log_dir/slurmctld.log" | sed 's/.*) //' || echo 'no exit status')), output:" >&2
    sed 's/^/  | /' "$log_dir/task-$k.out" >&2 2>/dev/null || echo "  | (none)" >&2
  done
  tasks_shown=1
  die "job array $job failed (sbatch --wait exit $sbatch_rc; tasks without exit 0 and a part: ${failed[*]:-none})"
fi
job=""

# --- merge, the unsharded run, cmp --------------------------------------------------------
bounded "$log_dir/merge.out" "$wbc" sweep merge "$work/merged" "$work"/parts/shard-*-of-"$tasks".json \
  || die "wbc sweep merge failed: $(tail -5 "$log_dir/merge.out")"
say "merged"
bounded "$log_dir/serial.out" "$wbc" sweep "$spec" -o "$work/serial" \
  || die "unsharded wbc sweep failed: $(tail -5 "$log_dir/serial.out")"
say "unsharded run done"
for f in merged/results.csv serial/results.csv; do
  [ -s "$work/$f" ] || die "no $work/$f"
done
cmp "$work/merged/results.csv" "$work/serial/results.csv" >&2 \
  || die "merged results.csv differs from the unsharded one: diff $work/merged/results.csv $work/serial/results.csv"
plays=$(($(wc -l <"$work/serial/results.csv") - 1))
extra=""
[ "$install_s" -eq 0 ] || extra=" (+ $install_s s apt-get install slurm-wlm munge)"
say "ok"
echo "slurm-sweep: $tasks array tasks, $plays plays, merged results.csv == serial results.csv (cmp), $(($(elapsed) - install_s)) s$extra"

# shellcheck shell=bash disable=SC2034 # slurm_why and slurm_dir are read by the caller
# A private one-node SLURM on loopback, for tests of jobs/ (sourced by bash scripts).
#
#   source tests/slurm/one_node_slurm.sh
#   slurm_install || skip ...      # the Debian packages, only if missing
#   slurm_start DIR CPUS || skip   # munged, slurmctld, slurmd; exports SLURM_CONF
#   ...                            # sbatch, squeue, scontrol
#   slurm_stop                     # cancels what is left, stops the three daemons by their PIDs
#
# Everything lives in DIR: the configuration, state, spool, logs, and a munged of its own on its
# own socket; the two SLURM ports are picked free; so it runs beside another such cluster or a
# real SLURM on the same machine. See shared/notes/slurm-on-one-machine.md for the settings.
# Needs root (slurmd runs jobs as their users, munged runs as user munge).

slurm_packages=(slurmctld slurmd slurm-client munge)

# 0 when the programs are there or could be installed; otherwise 1 with a reason in slurm_why.
slurm_install() {
  slurm_why=
  local missing=() p
  for p in slurmctld slurmd sbatch munged; do
    command -v "$p" >/dev/null 2>&1 || [ -x "/usr/sbin/$p" ] || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    slurm_why="${missing[*]} missing, and no apt-get as root to install ${slurm_packages[*]}"
    return 1
  fi
  echo "installing ${slurm_packages[*]} (missing: ${missing[*]})"
  local log
  log=$(mktemp)
  if ! DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${slurm_packages[@]}" >"$log" 2>&1; then
    # A machine whose package lists were never fetched knows no such packages yet.
    if ! { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y \
      --no-install-recommends "${slurm_packages[@]}"; } >"$log" 2>&1; then
      slurm_why="apt-get install ${slurm_packages[*]} failed: $(tail -n 3 "$log" | tr '\n' ' ')"
      rm -f "$log"
      return 1
    fi
  fi
  rm -f "$log"
}

# A TCP port nobody listens on now (bound and released at once).
free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 30000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return 0
    fi
  done
  return 1
}

# slurm_start DIR CPUS: 0 when the node is idle; otherwise 1 with a reason in slurm_why.
slurm_start() {
  local dir=$1 cpus=$2 sbin=/usr/sbin
  slurm_dir=$dir slurm_pids=() slurm_why='' slurm_munge=''
  mkdir -p "$dir"/{state,spool,log}
  # munged (user munge) refuses a socket folder that others cannot enter, or any folder above
  # it; where DIR lies in such a folder (a private TMPDIR), munged's folder goes to /tmp.
  chmod 0755 "$dir"
  slurm_munge=$dir/munge
  if ! runuser -u munge -- test -x "$dir"; then
    slurm_munge=$(mktemp -d /tmp/sphero-munge.XXXXXX) || return 1
  fi
  mkdir -p "$slurm_munge"
  chmod 0755 "$slurm_munge"
  chown munge:munge "$slurm_munge" 2>/dev/null
  if ! runuser -u munge -- test -x "$slurm_munge"; then
    slurm_why="user munge cannot enter $slurm_munge (a folder above it is closed to others)"
    return 1
  fi
  if ! runuser -u munge -- "$sbin/munged" --socket="$slurm_munge/socket" \
    --pid-file="$slurm_munge/munged.pid" --log-file="$slurm_munge/munged.log" \
    --seed-file="$slurm_munge/munged.seed" >"$dir/log/munged.out" 2>&1; then
    slurm_why="munged did not start: $(tail -n 2 "$slurm_munge/munged.log" "$dir/log/munged.out" 2>/dev/null | tr '\n' ' ')"
    return 1
  fi
  slurm_pids+=("$(cat "$slurm_munge/munged.pid")")
  local ctld_port slurmd_port
  if ! ctld_port=$(free_port) || ! slurmd_port=$(free_port) || [ "$ctld_port" = "$slurmd_port" ]; then
    slurm_why="no two free ports found"
    return 1
  fi
  cat >"$dir/slurm.conf" <<EOF
ClusterName=sphero-test
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire=5: a requeued job waits about cred_expire + 2 s before it runs again (default 120).
AuthInfo=socket=$slurm_munge/socket,cred_expire=5
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# CPUs only (memory not consumable), or array elements run one after another.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerParameters=sched_interval=5,bf_interval=5
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# More CPUs than the machine has, so that the test's jobs run side by side.
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$dir/slurm.conf
  if ! "$sbin/slurmctld" -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1; then
    slurm_why="slurmctld did not start: $(tail -n 3 "$dir/log/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
    return 1
  fi
  if ! "$sbin/slurmd" -f "$SLURM_CONF" -N localhost >"$dir/log/slurmd.out" 2>&1; then
    slurm_why="slurmd did not start: $(tail -n 3 "$dir/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
    return 1
  fi
  local state=
  for _ in $(seq 100); do
    state=$(sinfo -h -n localhost -o %T 2>/dev/null)
    [ "$state" = idle ] && break
    sleep 0.2
  done
  # The PIDs now: slurmd removes its pid file soon after it starts.
  local f
  for f in "$dir/slurmctld.pid" "$dir/slurmd.pid"; do
    [ -r "$f" ] && slurm_pids+=("$(cat "$f")")
  done
  if [ "$state" != idle ]; then
    slurm_why="the node did not become idle in 20 s (state '$state'): $(tail -n 3 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
    return 1
  fi
}

# Cancels the jobs left, waits for them to go, stops the daemons (TERM, then KILL after 10 s).
slurm_stop() {
  if [ -n "${SLURM_CONF:-}" ] && command -v squeue >/dev/null 2>&1; then
    local left
    left=$(squeue -h -o %i 2>/dev/null)
    if [ -n "$left" ]; then
      # shellcheck disable=SC2086 # one id a word
      scancel $left 2>/dev/null
      for _ in $(seq 30); do
        [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.5
      done
    fi
  fi
  local pid alive
  # slurmd first, then slurmctld, then munged: the reverse of their start.
  for ((k = ${#slurm_pids[@]} - 1; k >= 0; --k)); do
    kill -TERM "${slurm_pids[k]}" 2>/dev/null
  done
  for _ in $(seq 40); do
    alive=0
    for pid in "${slurm_pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && break
    sleep 0.25
  done
  for pid in "${slurm_pids[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  slurm_pids=()
  case ${slurm_munge:-} in /tmp/sphero-munge.*) rm -rf "$slurm_munge" ;; esac
}

# A private Slurm on this machine for the tests (sourced): munged, slurmctld and slurmd of
# Debian 12's slurm-wlm 22.05, run as root with their own key, socket, ports, state and
# spool folders under $SLURM_DIR, so they touch nothing of a Slurm the machine may have.
#   slurm_start DIR     start all three (exports SLURM_CONF, waits until the node is idle)
#   slurm_stop          stop what slurm_start started, by pid
# ProctrackType=proctrack/linuxproc and TaskPlugin=task/none need no cgroups, so this runs
# in containers too.

slurm_pids=()

vw_free_port() { # a TCP port nothing listens on, from a range of our own
  local p
  for _ in $(seq 1 50); do
    p=$((20000 + RANDOM % 20000))
    ss -Hltn "sport = :$p" 2>/dev/null | grep -q . || { echo "$p"; return; }
  done
  return 1
}

slurm_start() {
  SLURM_DIR="$1"
  mkdir -p "$SLURM_DIR"/{state,spool,log,munge}
  chmod 711 "$SLURM_DIR/munge"
  local node host ctl_port d_port
  host=$(hostname -s)
  node=vwnode
  ctl_port=$(vw_free_port) && d_port=$(vw_free_port) || return 1
  # munge: a fresh key and a socket of our own
  dd if=/dev/urandom of="$SLURM_DIR/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$SLURM_DIR/munge/munge.key"
  munged --force --foreground --key-file="$SLURM_DIR/munge/munge.key" \
    --socket="$SLURM_DIR/munge/munge.socket" --pid-file="$SLURM_DIR/munge/munged.pid" \
    --log-file="$SLURM_DIR/log/munged.log" --seed-file="$SLURM_DIR/munge/munge.seed" \
    > "$SLURM_DIR/log/munged.out" 2>&1 &
  slurm_pids+=($!)
  local cpus mem
  cpus=$(nproc)
  mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
  cat > "$SLURM_DIR/slurm.conf" <<CONF
ClusterName=vwtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SLURM_DIR/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$SLURM_DIR/state
SlurmdSpoolDir=$SLURM_DIR/spool/%n
SlurmctldPidFile=$SLURM_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_DIR/slurmd.pid
SlurmctldLogFile=$SLURM_DIR/log/slurmctld.log
SlurmdLogFile=$SLURM_DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
KillWait=5
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=vwtest Nodes=$node Default=YES MaxTime=60 State=UP OverSubscribe=NO
CONF
  export SLURM_CONF="$SLURM_DIR/slurm.conf"
  for _ in $(seq 1 50); do [ -S "$SLURM_DIR/munge/munge.socket" ] && break; sleep 0.1; done
  slurmctld -D -i -f "$SLURM_CONF" > "$SLURM_DIR/log/slurmctld.out" 2>&1 &
  slurm_pids+=($!)
  slurmd -D -N "$node" -f "$SLURM_CONF" > "$SLURM_DIR/log/slurmd.out" 2>&1 &
  slurm_pids+=($!)
  local state=""
  for _ in $(seq 1 120); do
    state=$(sinfo -h -N -o %t 2>/dev/null || true)
    [ "$state" = idle ] && return 0
    sleep 0.25
  done
  echo "slurm: the node did not become idle (state '$state'); logs in $SLURM_DIR/log" >&2
  return 1
}

slurm_stop() {
  local i
  for ((i = ${#slurm_pids[@]} - 1; i >= 0; i--)); do # slurmd, slurmctld, munged
    kill "${slurm_pids[$i]}" 2>/dev/null || true
  done
  for pid in "${slurm_pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  slurm_pids=()
}

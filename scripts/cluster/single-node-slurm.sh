# Sourced by scripts/cluster/test-cluster (and by hand for development):
#   . scripts/cluster/single-node-slurm.sh; slurm_up /tmp/somewhere; ...; slurm_down
# starts a real single-node Slurm as root on this machine — Debian's munged, slurmctld and
# slurmd, configured in WORK — and exports SLURM_CONF for sbatch, squeue, scontrol, scancel.
# The node offers 8 CPUs whatever the machine has (config_overrides), so a learner and its
# actors, or a 3-task array, run at once on a 2-core machine (slowly: they share the cores).
slurm_pids=()

slurm_up() {
  local work=$1
  for p in munge slurmctld slurmd slurm-client; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || local missing="${missing:-} $p"
  done
  if [ -n "${missing:-}" ]; then
    echo "slurm: installing$missing"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing > /dev/null
  fi
  mkdir -p "$work/munge" "$work/spool" "$work/state"
  chmod 755 "$work"
  dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
  chmod 700 "$work/munge"
  chmod 400 "$work/munge/munge.key"
  munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
    --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
  slurm_pids+=("$(cat "$work/munge/munged.pid")")
  local host
  host=$(hostname -s)
  cat > "$work/slurm.conf" <<CONF
ClusterName=lakewatch-test
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool/slurmd-%n
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
KillWait=10
MinJobAge=3600
NodeName=$host CPUs=8 State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$work/slurm.conf"
  slurmctld -f "$SLURM_CONF" -i
  slurmd -f "$SLURM_CONF"
  sleep 1
  slurm_pids+=("$(cat "$work/slurmctld.pid")" "$(cat "$work/slurmd.pid")")
  for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 1
  done
  sinfo -h -o "%P %T %c" | sed 's/^/slurm: sinfo: /'
}

slurm_down() {
  # The daemons are not this shell's children: wait until each is gone.
  for pid in "${slurm_pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${slurm_pids[@]}"; do
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
  slurm_pids=()
}

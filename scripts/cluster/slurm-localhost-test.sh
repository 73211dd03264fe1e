#!/usr/bin/env bash
# Test the Slurm path on a one-node cluster on this machine: install Debian's slurm-wlm and
# munge if missing, start munged, slurmctld and slurmd (as root, a private config and state
# under a temporary directory, ports 6817/6818), run a small study through study-slurm.sh
# (a job array of 3 shards and the dependent merge), and check that its summary is the same
# bytes as one process's. Stops the daemons it started. `make test-slurm` runs it.
set -euo pipefail
cd "$(dirname "$0")/../.."
log() { printf '[slurm-test] %s\n' "$*"; }
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  log "installing Debian's slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq slurm-wlm munge >/dev/null
fi
cargo build -q --release --offline -p xytune-rig
xytune=$PWD/target/release/xytune
dir=$(mktemp -d /tmp/xytune-slurm.XXXXXX)
host=$(hostname)
export SLURM_CONF=$dir/slurm.conf
mkdir -p "$dir"/{state,spool,log}
cat > "$SLURM_CONF" <<CONF
ClusterName=xytune-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
started=()
stop() {
  for p in "${started[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${started[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.2; done
    kill -9 "$p" 2>/dev/null || true
  done
}
trap stop EXIT
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  log "starting munged"
  mkdir -p /run/munge && chown munge:munge /run/munge
  runuser -u munge -- /usr/sbin/munged
  sleep 1
  started+=("$(pgrep -n -u munge munged)")
fi
log "starting slurmctld and slurmd ($SLURM_CONF)"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
sleep 1
started+=("$(cat "$dir/slurmctld.pid")" "$(cat "$dir/slurmd.pid")")
for _ in $(seq 30); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo
"$xytune" study preset reproduction-c1-sweep |
  sed 's/"duration": 10.0/"duration": 0.4/' > "$dir/study.json"
grep -q '"duration": 0.4' "$dir/study.json"
log "a job array of 3 shards and the merge"
XYTUNE=$xytune scripts/cluster/study-slurm.sh --wait "$dir/study.json" 3 "$dir/out"
"$xytune" study run "$dir/study.json" --out "$dir/one.jsonl" 2>/dev/null
"$xytune" study merge "$dir/one.jsonl" --json > "$dir/one.json"
cmp "$dir/out/summary.json" "$dir/one.json"
log "ok: the Slurm summary of 3 shards is the same bytes as one process's ($dir)"

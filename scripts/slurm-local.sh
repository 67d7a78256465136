#!/bin/bash
# docs/scale-out.md's Slurm job array, run end to end on a one-node Slurm brought up on
# this machine: installs Debian's slurm-wlm and munge when missing, starts munged,
# slurmctld and slurmd on localhost with a private configuration under WORK (nothing in
# /etc is touched), submits the documented array over SWEEP -- once with one array task at
# a time and once with two -- merges each array's shards, and checks that every merged
# file is byte for byte that of one `semloc sweep` on one machine. Prints the cells per
# hour of each. The daemons are stopped on exit.
#   scripts/slurm-local.sh [SWEEP [WORK]]
# SWEEP defaults to a 16-cell sweep written into WORK (the classroom's 180 s, feature
# points on and off, 8 seeds); WORK to out/slurm-local. Needs root (the daemons run as root) and
# build/bin/semloc (scripts/bootstrap.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mkdir -p "${2:-$root/out/slurm-local}" && cd "${2:-$root/out/slurm-local}" && pwd)
semloc=$root/build/bin/semloc
[ -x "$semloc" ] || { echo "slurm-local.sh: $semloc missing: run scripts/bootstrap.sh first" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "slurm-local.sh: run as root (slurmd and munged run as root here)" >&2; exit 2; }

missing=()
for p in slurm-wlm munge; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm-local.sh: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" > "$work/apt.log"
fi

if [ -z "${1:-}" ]; then
  sweep=$work/sweep.yaml
  cat > "$sweep" <<YAML
name: slurm_local
scenarios: [$root/scenarios/classroom.yaml]
seeds: 8
grid:
  localization.feature_points: [true, false]
YAML
else
  sweep=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
fi
cells=$("$semloc" sweep "$sweep" --list | tail -n 1 | sed -n 's/.*: \([0-9]*\) cells$/\1/p')
[ -n "$cells" ] || { echo "slurm-local.sh: cannot count the cells of $sweep" >&2; exit 2; }

# munge: a fresh key and a private socket.
m=$work/munge
rm -rf "$m" && mkdir -p "$m" && chmod 700 "$m"
dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none && chmod 400 "$m/munge.key"
munged --force --key-file="$m/munge.key" --socket="$m/munge.socket" --pid-file="$m/munged.pid" \
  --log-file="$m/munged.log" --seed-file="$m/munged.seed"

host=$(hostname -s)
s=$work/slurm
rm -rf "$s" && mkdir -p "$s/state" "$s/spool"
cat > "$s/slurm.conf" <<CONF
ClusterName=semloc
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$m/munge.socket
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/slurmctld.log
SlurmdLogFile=$s/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$s/slurm.conf
cleanup() {
  for pid in "$s/slurmd.pid" "$s/slurmctld.pid" "$m/munged.pid"; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2> /dev/null || true
  done
}
trap cleanup EXIT
slurmctld
slurmd
for _ in $(seq 60); do sinfo -h -o %T 2> /dev/null | grep -qE "^(idle|mixed|allocated)" && break; sleep 1; done
sinfo -h -o %T | grep -qE "^(idle|mixed|allocated)" || { echo "slurm-local.sh: the node did not come up ($s/slurmd.log)" >&2; exit 1; }

# One machine, one command: the reference.
rm -rf "$work/single"
start=$(date +%s.%N)
"$semloc" sweep "$sweep" -o "$work/single" -j "$(nproc)" -q
end=$(date +%s.%N)
awk -v c="$cells" -v a="$start" -v b="$end" -v j="$(nproc)" \
  'BEGIN { printf "slurm-local.sh: one semloc sweep -j %d: %d cells in %.1f s, %.0f cells/hour\n", j, c, b - a, c * 3600 / (b - a) }'

# The documented array (docs/scale-out.md), TASKS shards, at most AT_ONCE running,
# each with CPUS cores; then merged and compared with the reference.
run_array() {
  local name=$1 tasks=$2 at_once=$3 cpus=$4
  local out=$work/$name
  rm -rf "$out" && mkdir -p "$out"
  cat > "$out/array.sh" <<JOB
#!/bin/bash
#SBATCH --job-name=semloc-sweep
#SBATCH --array=0-$((tasks - 1))%$at_once
#SBATCH --cpus-per-task=$cpus
#SBATCH --time=00:30:00
#SBATCH --output=$out/task-%a.log
echo "start \$(date +%s.%N)"
$semloc sweep $sweep -o $out/shard\$SLURM_ARRAY_TASK_ID \\
  --shard \$SLURM_ARRAY_TASK_ID/\$SLURM_ARRAY_TASK_COUNT -j \$SLURM_CPUS_PER_TASK -q
echo "end \$(date +%s.%N)"
JOB
  sbatch --wait --chdir="$out" "$out/array.sh" > "$out/sbatch.log"
  # The array's span, from its first task's start to its last task's end (sbatch --wait
  # itself polls, in steps of seconds).
  local start end
  start=$(cat "$out"/task-*.log | awk '$1 == "start" { print $2 }' | sort -n | head -n 1)
  end=$(cat "$out"/task-*.log | awk '$1 == "end" { print $2 }' | sort -n | tail -n 1)
  "$semloc" sweep merge "$out"/shard* -o "$out/merged" -q
  for f in results.csv summary.csv summary.md summary.json sweep.json; do
    cmp "$out/merged/$f" "$work/single/$f" ||
      { echo "slurm-local.sh: $name: $f differs between the merged shards and one sweep" >&2; exit 1; }
  done
  awk -v c="$cells" -v a="$start" -v b="$end" -v n="$name" \
    'BEGIN { printf "slurm-local.sh: %s: %d cells in %.1f s, %.0f cells/hour; merged: the same bytes as one sweep\n", n, c, b - a, c * 3600 / (b - a) }'
}
# Four shards of one core each, one at a time and two at a time.
run_array one-worker 4 1 1
run_array two-workers 4 2 1

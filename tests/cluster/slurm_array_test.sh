#!/usr/bin/env bash
# A sweep run as a real Slurm job array (single node: munged, slurmctld and slurmd started
# here with a private configuration, ports and socket) gives the same store content as the
# local worker pool: same run ids, identical observables apart from the timing fields. Then
# a task requeued while it runs (`scontrol requeue`, as on preemption) checkpoints its runs
# on SIGTERM, resumes them when it starts again, and stores what an uninterrupted sweep does.
# Usage: slurm_array_test.sh VIBROBED_CLI
set -euo pipefail
cli=$1
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool not installed (scripts/setup-debian.sh installs it)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: the private Slurm needs root"; exit 77; }

work=$(mktemp -d /tmp/vibrobed-slurm.XXXXXX)
cleanup() {
  for p in slurmd slurmctld munged; do
    [ -f "$work/$p.pid" ] && kill "$(cat "$work/$p.pid")" 2>/dev/null || true
  done
  sleep 1
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$work"/{spool,state,log,munge}

# munge with its own key and socket.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
       --pid-file="$work/munged.pid" --log-file="$work/log/munged.log" \
       --seed-file="$work/munge/munge.seed"

host=$(hostname -s)
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=vibrobedtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/spool
StateSaveLocation=$work/state
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmUser=root
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=30 State=UP
CONF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break
  sleep 1
done
sinfo -h -o %T | grep -qE '^idle' || { echo "FAIL: the Slurm node did not come up"; tail -n 20 "$work"/log/*.log; exit 1; }

# A small sweep: 8 points, fast runs.
cd "$work"
cat > base.toml <<'TOML'
seed = 3
[particles]
count = 20
diameter = 1e-3
[box]
width = 8e-3
[drive]
frequency = 50.0
acceleration = 8.0
[contact]
restitution = 0.9
contact_time = 5e-5
[run]
transient_cycles = 5
measure_cycles = 10
samples_per_cycle = 4
TOML
cat > sweep.toml <<'TOML'
base = "base.toml"
engines = ["md", "ed"]
[vary]
"drive.acceleration" = [4.0, 8.0]
"contact.restitution" = [0.8, 0.9]
TOML

"$cli" sweep slurm sweep.toml --out cluster --tasks 3 >/dev/null
timeout 600 sbatch --wait --quiet cluster/sweep.sbatch || {
  echo "FAIL: the array job did not succeed; the tasks' output and the Slurm logs:"
  for f in cluster/slurm/*; do echo "== $f"; tail -n 20 "$f"; done
  tail -n 20 "$work"/log/*.log
  exit 1
}
[ ! -e cluster/sweep.sqlite ] || { echo "FAIL: a Slurm task wrote the store"; exit 1; }
"$cli" sweep collect cluster >/dev/null
"$cli" sweep sweep.toml --out local --jobs 2 --quiet >/dev/null

python3 - cluster local <<'PY'
import json, os, sys
def load(d):
    out = {}
    for rid in sorted(os.listdir(os.path.join(d, "runs"))):
        s = json.load(open(os.path.join(d, "runs", rid, "summary.json")))
        for k in ("wall_seconds", "events_per_wall_second"):
            s.pop(k, None)
        out[rid] = s
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) == 8, f"cluster path stored {len(a)} runs, expected 8"
assert sorted(a) == sorted(b), "run ids differ between the Slurm array and the local pool"
for rid in a:
    assert a[rid] == b[rid], f"run {rid} differs between the Slurm array and the local pool"
print("OK: the Slurm array and the local pool stored the same 8 runs")
PY

# Requeue while running: 2 runs of ~10 s each in one task.
sed -e 's/measure_cycles = 10/measure_cycles = 300/' base.toml > base2.toml
printf '[output]\ncheckpoint_interval = 50\n' >> base2.toml
cat > sweep2.toml <<'TOML'
base = "base2.toml"
engines = ["md"]
[vary]
"drive.acceleration" = [6.0, 9.0]
TOML
"$cli" sweep slurm sweep2.toml --out requeue --tasks 1 >/dev/null
jobid=$(sbatch --parsable requeue/sweep.sbatch)
jobid=${jobid%%;*}
for _ in $(seq 1 1200); do
  ls requeue/runs/*/checkpoint >/dev/null 2>&1 && break
  sleep 0.1
done
ls requeue/runs/*/checkpoint >/dev/null 2>&1 || { echo "FAIL: no checkpoint appeared"; cat requeue/slurm/* || true; exit 1; }
scontrol requeue "${jobid}_0"
# Slurm holds a requeued job back by a begin time two to three minutes ahead; once it is
# pending again, that begin time is brought forward so that the task starts at once.
for _ in $(seq 1 300); do
  [ "$(squeue -h -j "$jobid" -o %T 2>/dev/null)" = PENDING ] && break
  sleep 0.2
done
scontrol update JobId="${jobid}_0" StartTime=now 2>/dev/null || true
for _ in $(seq 1 600); do
  [ -z "$(squeue -h -j "$jobid" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$jobid" 2>/dev/null)" ] || { echo "FAIL: the requeued task did not finish"; squeue; exit 1; }
grep -q "stopped by signal 15" requeue/slurm/*.err || { echo "FAIL: the task was not stopped by SIGTERM"; cat requeue/slurm/*; exit 1; }
grep -Eq "\(([1-9][0-9]*) of those that ran resumed from checkpoints\)" requeue/slurm/*.out \
  || { echo "FAIL: the requeued task did not resume from checkpoints"; cat requeue/slurm/*; exit 1; }
"$cli" sweep collect requeue >/dev/null
"$cli" sweep sweep2.toml --out requeue-local --jobs 2 --quiet >/dev/null
python3 - requeue requeue-local <<'PY'
import json, os, sys
def load(d):
    out = {}
    for rid in sorted(os.listdir(os.path.join(d, "runs"))):
        s = json.load(open(os.path.join(d, "runs", rid, "summary.json")))
        for k in ("wall_seconds", "events_per_wall_second"):
            s.pop(k, None)
        final = open(os.path.join(d, "runs", rid, "final.csv")).read()
        out[rid] = (s, final)
    return out
a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) == 2 and sorted(a) == sorted(b), "run ids differ after the requeue"
for rid in a:
    assert a[rid] == b[rid], f"run {rid} differs after the requeue from the uninterrupted sweep"
print("OK: the requeued task resumed its runs and stored the same 2 runs as an uninterrupted sweep")
PY

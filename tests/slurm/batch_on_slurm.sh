#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `vmp capture --manifest` on a real Slurm: starts a single-node cluster from Debian's slurm-wlm and
# munge packages (its own munged, slurmctld and slurmd, configured in a scratch folder, on free
# ports, so it neither needs nor touches a system cluster), makes five short videos and one broken
# file, captures them once sequentially, then as `sbatch --array=0-3`, and checks:
#   - every good video's outputs equal the sequential run's, byte for byte;
#   - the broken file is reported as failed in its task's summary, and the batch went on;
#   - resubmitting the array captures nothing again (every good video "complete", no file rewritten).
# A cluster that does not start fails the test and prints the daemons' logs. Without the packages the
# test skips, and with VMP_REQUIRE_ALL=1 (CI) that skip is a failure (tests/skip.h's rule, tag slurm).
#   bash tests/slurm/batch_on_slurm.sh VMP_BINARY WORK_DIR
set -euo pipefail
vmp="$(realpath "$1")"
work="$2"

source "$(dirname "$0")/../skip.sh"
for tool in munged mungekey slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$tool" > /dev/null ||
    vmp_skip slurm "$tool is not installed (Debian's slurm-wlm and munge; .ci/install-deps installs them)"
done

rm -rf "$work" && mkdir -p "$work" && cd "$work"
cluster="$work/cluster"
mkdir -p "$cluster"/{state,spool,log,munge}
chmod 700 "$cluster" "$cluster/munge"

fail() {
  echo "FAILED: $*" >&2
  for f in "$cluster"/log/*.log; do
    [ -f "$f" ] && { echo "---- $f (last 30 lines)" >&2; tail -30 "$f" >&2; }
  done
  exit 1
}
stop_cluster() {
  if [ -f "$cluster/slurm.conf" ]; then SLURM_CONF="$cluster/slurm.conf" scontrol shutdown > /dev/null 2>&1 || true; fi
  for pid in "$cluster/slurmd.pid" "$cluster/slurmctld.pid" "$cluster/munge/munged.pid"; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2> /dev/null || true
  done
}
trap stop_cluster EXIT

# The inputs: five one-second clips of the bundled walk (each from another start), one file that is
# no video, and a tiny random-init model (the test is about the batch, not the model's quality).
source_clip="$(dirname "$(realpath "$0")")/../../vmp/data/walk_131_01.npz"
"$vmp" init-model -o model > /dev/null
for i in 0 1 2 3 4; do
  "$vmp" render "$source_clip" -o "clip$i.mp4" --width 160 --height 120 --start "0.$((2 * i))" --seconds 1 -q > /dev/null
done
echo "not a video" > broken.mp4
printf '# five clips and one broken file\nclip0.mp4\nclip1.mp4\nbroken.mp4\nclip2.mp4\nclip3.mp4\nclip4.mp4\n' > videos.txt

echo "sequential run"
set +e
"$vmp" capture --manifest videos.txt -o sequential --model model -q > sequential.log 2>&1
status=$?
set -e
[ $status -eq 1 ] || { cat sequential.log; fail "the sequential run should exit 1 (one video failed), got $status"; }

# The cluster: munged with its own key and socket, one controller, one node.
ports=($(python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])'))
mungekey -c -k "$cluster/munge/munge.key" > /dev/null 2>&1 || fail "mungekey could not make a key"
chmod 400 "$cluster/munge/munge.key"
munged --socket="$cluster/munge/munge.socket" --key-file="$cluster/munge/munge.key" \
  --pid-file="$cluster/munge/munged.pid" --log-file="$cluster/log/munged.log" --seed-file="$cluster/munge/munged.seed" \
  --force || fail "munged did not start"
cat > "$cluster/slurm.conf" <<CONF
ClusterName=vmptest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$cluster/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=vmpnode NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=vmp Nodes=vmpnode Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$cluster/slurm.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" -N vmpnode || fail "slurmd did not start"
for _ in $(seq 60); do
  [ "$(sinfo -h -n vmpnode -o %t 2> /dev/null)" = idle ] && break
  sleep 1
done
[ "$(sinfo -h -n vmpnode -o %t 2> /dev/null)" = idle ] || fail "the node did not come up idle: $(sinfo 2>&1)"

cat > job.sh <<JOB
#!/bin/bash
# One array task: its shard from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT.
exec "$vmp" capture --manifest videos.txt -o parallel --model model -q
JOB
submit() {  # waits for the array; tasks with a failed video exit 1, so sbatch's own status is not the check
  sbatch --wait --array=0-3 --cpus-per-task=1 --chdir="$work" -o "$work/task-%a-$1.log" job.sh > "sbatch-$1.log" 2>&1 || true
  grep -q "Submitted batch job" "sbatch-$1.log" || { cat "sbatch-$1.log"; fail "sbatch did not take the array"; }
}
echo "array run"
submit first

summary_field() {  # summary_field FIELD: that field of the four tasks' summaries, one line per task
  python3 - "$1" parallel/summary-{0,1,2,3}-of-4.json <<'PY'
import json, sys
for f in sys.argv[2:]:
    print(json.load(open(f))[sys.argv[1]])
PY
}
total() { awk '{ s += $1 } END { print s + 0 }'; }
for i in 0 1 2 3; do
  [ -f "parallel/summary-$i-of-4.json" ] || { cat task-$i-first.log; fail "task $i wrote no summary"; }
done
good=0
for dir in sequential/*/; do
  name="$(basename "$dir")"
  [ -f "sequential/$name/motion.npz" ] || continue
  for f in motion.npz motion.json motion.bvh; do
    cmp -s "sequential/$name/$f" "parallel/$name/$f" || fail "$name/$f differs between the sequential and the array run"
  done
  good=$((good + 1))
done
[ $good -eq 5 ] || fail "expected 5 captured videos in the sequential run, found $good"
python3 - <<'PY' || fail "the broken video is not reported as it should be"
import glob, json
failed = [(f, v) for f in sorted(glob.glob("parallel/summary-*-of-4.json")) for v in json.load(open(f))["videos"]
          if v["status"] == "failed"]
assert len(failed) == 1 and failed[0][1]["input"].endswith("broken.mp4"), failed
assert "not a video" in failed[0][1]["error"], failed
print("broken.mp4 reported in", failed[0][0] + ":", failed[0][1]["error"])
PY
[ "$(summary_field captured | total)" -eq 5 ] || fail "the array captured $(summary_field captured | total) videos, not 5"

echo "array run again"
find parallel -name 'motion.*' -printf '%p %T@\n' | sort > times-before.txt
submit again
find parallel -name 'motion.*' -printf '%p %T@\n' | sort > times-after.txt
cmp -s times-before.txt times-after.txt || fail "the second array run rewrote outputs: $(diff times-before.txt times-after.txt)"
[ "$(summary_field captured | total)" -eq 0 ] || fail "the second array run captured again"
[ "$(summary_field skipped_complete | total)" -eq 5 ] || fail "the second array run did not skip the 5 complete videos"
echo "batch_on_slurm: 5 videos equal to the sequential run over 4 array tasks, the broken one reported, the rerun did nothing again"

#!/usr/bin/env bash
# A sweep through a real one-node Slurm cluster (fea_offline/SWEEPS.md), on a fresh Debian
# machine as root: installs Debian's slurm-wlm and munge if they are missing, starts munged,
# slurmctld and slurmd on localhost (its own slurm.conf and state in a temporary directory, no
# cgroups), plans a small Quick sweep, submits it with `fea_offline submit --slurm`, requeues
# one array task while it runs (as Slurm does when a node fails: `--requeue`), cancels another
# (scancel), submits again (only the missing case runs), waits for the collect job and checks
# the collected tables against a local run of the same manifest (`submit --local`).
# Usage: tests/slurm/run_slurm_test.sh [path/to/fea_offline]   (KEEP=1: keep its directory)
#
# The sweep: the rigid-road table at 10 and 18.911 kN at Quick. Its cheap cases (masses,
# load-deflection, tread-only: ≈ 1–10 s each) run as FE tests on the cluster; the
# expensive ones are taken from the committed run (param_sets/rhd_315_80r22_5_fe_results,
# `plan --reuse`) with those cheap tests' entries removed, so that every case is an array task
# and the cheap ones are real FE runs.
#
# The tables are compared byte for byte except the tests' wall times (the `<t> s; commit`
# figure of each test in the table's provenance and `wall_time_s` in results.json: two runs of
# the same FE test take different times) and results.json's `table`, the path each run wrote
# its table to; every identified value, note and target history is equal.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$(pwd)
T0=$(date +%s)
say() { echo "[slurm test +$(($(date +%s) - T0)) s] $*"; }
if [ "$(id -u)" != 0 ]; then
    echo "run as root (it installs packages and starts the Slurm daemons)" >&2
    exit 2
fi
if [ $# -ge 1 ]; then
    BIN=$(realpath "$1")
else
    # (a fresh clone: the release binary is built first; cargo does nothing if it is up to date)
    say "building fea_offline (release)"
    cargo build --release -q -p fea_offline
    BIN=$ROOT/target/release/fea_offline
fi

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    (apt-get install -y -q slurm-wlm munge >/dev/null 2>&1) ||
        (apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null)
fi

T_CLUSTER=$(date +%s) # (the binary built and the packages installed)
W=$(mktemp -d -t fea_slurm.XXXXXX)
chmod 755 "$W" # munged runs as the munge user
export SLURM_CONF=$W/etc/slurm.conf
HOST=$(hostname -s)
cleanup() {
    set +e
    for p in slurmd slurmctld munged; do
        [ -f "$W/$p.pid" ] && kill "$(cat "$W/$p.pid")" 2>/dev/null
    done
    sleep 1
    if [ "${KEEP:-0}" = 1 ]; then echo "kept $W"; else rm -rf "$W"; fi
}
trap cleanup EXIT

# ---- munge: the key the package made (or a new one), its own socket in $W
mkdir -p "$W/etc" "$W/state" "$W/spool" "$W/munge"
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 2>/dev/null
fi
chown -R munge:munge /etc/munge "$W/munge"
chmod 700 /etc/munge
chmod 755 "$W/munge" # its socket must be reachable
chmod 400 /etc/munge/munge.key
SOCKET=$W/munge/munge.socket
runuser -u munge -- /usr/sbin/munged --socket="$SOCKET" --pid-file="$W/munge/munged.pid" \
    --log-file="$W/munge/munged.log" --seed-file="$W/munge/seed"
cp "$W/munge/munged.pid" "$W/munged.pid"

# ---- slurm.conf: one node with this machine's CPUs and memory, no cgroups
CPUS=$(nproc)
MEM_MB=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512))
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("",0)); print(s.getsockname()[1])'; }
cat >"$SLURM_CONF" <<EOF
ClusterName=fea
SlurmctldHost=$HOST
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=600
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
say "starting slurmctld and slurmd ($HOST: $CPUS CPUs, $MEM_MB MB)"
slurmctld -f "$SLURM_CONF" || { cat "$W/slurmctld.log" >&2; exit 1; }
slurmd -f "$SLURM_CONF" || { cat "$W/slurmd.log" >&2; exit 1; }
for _ in $(seq 1 60); do
    state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
if [ "$state" != idle ]; then
    echo "the node is not idle (state \`$state\`)" >&2
    tail -20 "$W/slurmctld.log" "$W/slurmd.log" >&2
    exit 1
fi
say "node $HOST idle"

# ---- the sweep: the cheap cases run, the rest from the committed run
COMMITTED=param_sets/rhd_315_80r22_5_fe_results
REUSE=$W/reuse
mkdir -p "$REUSE"
python3 - "$COMMITTED/results.json" "$REUSE/results.json" <<'EOF'
import json, sys
doc = json.load(open(sys.argv[1]))
cheap = {"masses", "load-deflection", "tread-only"}
doc["results"] = [r for r in doc["results"] if not (r["surface"] == "rigid_road" and r["test"] in cheap)]
json.dump(doc, open(sys.argv[2], "w"))
EOF
ln -s "$ROOT/$COMMITTED/targets" "$REUSE/targets"
M=$W/manifest.json
"$BIN" plan --quick --surfaces rigid_road --loads 10,18.911 --survey none --reuse "$REUSE" --manifest "$M"
N=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['cases']))" "$M")

say "submitting the $N cases"
SUB=$("$BIN" submit --slurm --manifest "$M" --results "$W/slurm_results" --out "$W/slurm_tables/table.toml" --throttle "$CPUS")
echo "$SUB"
CASES_JOB=$(echo "$SUB" | awk '/^cases/ {print $2; exit}')
COLLECT_JOB=$(echo "$SUB" | awk '/^collect/ {print $2}')
# the same manifest on the local back-end, meanwhile
"$BIN" submit --local --jobs "$CPUS" --manifest "$M" --results "$W/local_results" \
    --out "$W/local_tables/table.toml" >"$W/local.log" 2>&1 &
LOCAL=$!

case_index() {
    python3 -c "import json,sys; print([c['index'] for c in json.load(open(sys.argv[1]))['cases'] if c['test']==sys.argv[2] and c['load_N']==float(sys.argv[3])][0])" "$M" "$1" "$2"
}
wait_running() {
    for _ in $(seq 1 240); do
        st=$(squeue -h -j "$1" -o %T 2>/dev/null || true)
        [ "$st" = RUNNING ] && return 0
        sleep 0.5
    done
    echo "$1 never ran (state \`$st\`)" >&2
    return 1
}
# the load-deflection case at 10 kN is requeued while it runs (its process killed, the task
# back in the queue: what Slurm does when a node fails); it runs again and the collect job's
# dependency still holds
REQUEUED=$(case_index load-deflection 10000)
wait_running "${CASES_JOB}_${REQUEUED}"
sleep 3
say "requeueing array task ${CASES_JOB}_${REQUEUED} (case $REQUEUED) while it runs"
scontrol requeue "${CASES_JOB}_${REQUEUED}"
# (a requeued job waits before it is eligible again, about 2 min: not here)
for _ in $(seq 1 100); do
    st=$(squeue -h -j "${CASES_JOB}_${REQUEUED}" -o "%T %r" 2>/dev/null || true)
    [ "$st" = "PENDING BeginTime" ] && break
    sleep 0.1
done
say "task ${CASES_JOB}_${REQUEUED}: $st"
scontrol update JobId="${CASES_JOB}_${REQUEUED}" StartTime=now
# the one at 18.911 kN is cancelled while it runs: the collect job's dependency can then never
# be met (it is removed), the case has no result, and `submit` again runs only it
VICTIM=$(case_index load-deflection 18911)
wait_running "${CASES_JOB}_${VICTIM}"
sleep 3
say "cancelling array task ${CASES_JOB}_${VICTIM} (case $VICTIM) while it runs"
scancel "${CASES_JOB}_${VICTIM}"
wait_gone() {
    for _ in $(seq 1 600); do
        [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ] && return 0
        sleep 0.5
    done
    echo "job $1 still queued after 5 min" >&2
    squeue >&2
    return 1
}
wait_gone "$CASES_JOB"
wait_gone "$COLLECT_JOB"
STARTS=$(grep -c "building the" "$W/slurm_results/slurm/case-$REQUEUED.out" || true)
say "requeued case $REQUEUED: started $STARTS times"
"$BIN" status --manifest "$M" --results "$W/slurm_results" | tail -1
STATE=$("$BIN" status --manifest "$M" --results "$W/slurm_results" | awk -v c="case $VICTIM:" 'index($0, c) {print $1}')
[ "$STATE" = missing ] || { echo "the cancelled case is \`$STATE\`, not missing" >&2; exit 1; }
[ ! -e "$W/slurm_tables/table.toml" ] || { echo "a table was collected with a case missing" >&2; exit 1; }
say "case $VICTIM missing after the cancel, no table; submitting again"
SUB=$("$BIN" submit --slurm --manifest "$M" --results "$W/slurm_results" --out "$W/slurm_tables/table.toml" --throttle "$CPUS")
echo "$SUB"
echo "$SUB" | grep -q "^cases .* (1 tasks: $VICTIM)" || { echo "the second submission is not the one missing case" >&2; exit 1; }
wait_gone "$(echo "$SUB" | awk '/^collect/ {print $2}')"
[ -s "$W/slurm_tables/table.toml" ] || { echo "no table collected:" >&2; cat "$W/slurm_results/slurm/collect.out" >&2; exit 1; }
T_SLURM=$(($(date +%s) - T_CLUSTER))
say "collected through Slurm"

wait "$LOCAL" || { cat "$W/local.log" >&2; exit 1; }
say "collected locally"
mask() {
    sed -E -e 's/= "[0-9.]+ s; commit/= "(time) s; commit/' -e 's/"wall_time_s": [0-9.e+-]+/"wall_time_s": (time)/' \
        -e 's#^  "table": ".*",$#  "table": (path),#' "$1"
}
for f in table.toml table_thesis_method.toml; do
    cmp <(mask "$W/slurm_tables/$f") <(mask "$W/local_tables/$f") || { diff <(mask "$W/slurm_tables/$f") <(mask "$W/local_tables/$f") | head >&2; exit 1; }
done
cmp <(mask "$W/slurm_results/results.json") <(mask "$W/local_results/results.json")
diff -r "$W/slurm_results/targets" "$W/local_results/targets"
say "equal: the tables, results.json and targets of Slurm and of the local run ($N cases; ${T_SLURM} s from starting the cluster to the tables collected through it)"

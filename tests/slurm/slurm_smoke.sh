#!/usr/bin/env bash
# slurm.smoke: the figure pipeline through a real Slurm, against a local run, bit for bit.
#
#   tests/slurm/slurm_smoke.sh VDWGRAN
#
# 1. with Debian's slurm-wlm and munge (make test-deps installs them), starts a one-node Slurm on localhost
#    in a temporary folder (cluster/local-slurm: munged, slurmctld, slurmd, generated slurm.conf);
# 2. makes Fig. 3 at SCALE=smoke twice, locally and with LAUNCH=cluster/slurm-run (make -j3, one
#    job per state point), and requires the same state hash and the same summary.json bytes for
#    every state point, every run to have been a Slurm job, and a second make to submit nothing;
# 3. runs one longer state point through cluster/slurm-run and meanwhile kills the launcher (the
#    job must go on, and a second launcher must wait for it, not submit another), preempts the
#    job (scontrol requeue: Slurm restarts it, it resumes from its checkpoint) and sends it the
#    signal its time limit would (scancel --signal=TERM --batch: vdwgran checkpoints, the
#    launcher submits the next job with --resume); the final state must equal a local run's;
# 4. stops the daemons (also on failure).
# Exit 0 passed, 1 failed, 77 skipped (no root, the packages not installed, or the daemons would
# not start here): CTest shows 77 as skipped, never as passed.
set -euo pipefail

SKIP=77
TMP=
VDWGRAN=$(realpath "${1:?usage: slurm_smoke.sh VDWGRAN}")
REPO=$(cd "$(dirname "$0")/../.." && pwd)
T0=$(date +%s)

say() { echo "[slurm.smoke $(($(date +%s) - T0)) s] $*"; }
skip() { echo "SKIPPED: $*"; exit "$SKIP"; }
fail() {
  echo "FAILED: $*"
  for f in "$TMP"/cluster/log/slurmctld.log "$TMP"/cluster/log/slurmd.log; do
    [ -f "$f" ] && { echo "--- $f (last lines)"; tail -n 20 "$f"; }
  done
  exit 1
}

# -- 1. packages and daemons --------------------------------------------------------------
[ "$(id -u)" = 0 ] || skip "needs root: apt-get, and slurmd starts jobs as their user"
missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed' || missing+=("$p")
done
# Installing is the Makefile's (make test-deps, part of make test), never the test's.
[ ${#missing[@]} -eq 0 ] || skip "${missing[*]} not installed: make test-deps installs them"

TMP=$(mktemp -d /tmp/vdwgran-slurm-test.XXXXXX)
PIDS=()
cleanup() {
  local rc=$?
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  if [ -f "$TMP/cluster/etc/slurm.conf" ]; then
    "$REPO/cluster/local-slurm" stop "$TMP/cluster" || true
    say "daemons stopped"
  fi
  if [ "${KEEP_SLURM_TEST:-}" = 1 ]; then echo "kept $TMP"; else rm -rf "$TMP"; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# One copy of the executable for both sides: the same bits, even if the build changes meanwhile.
cp "$VDWGRAN" "$TMP/vdwgran"
VDWGRAN=$TMP/vdwgran

say "starting munged, slurmctld, slurmd in $TMP/cluster"
if ! start_log=$("$REPO/cluster/local-slurm" start "$TMP/cluster" 2>&1); then
  echo "$start_log"
  skip "the Slurm daemons cannot run on this machine (see above)"
fi
export SLURM_CONF=$TMP/cluster/etc/slurm.conf
sinfo
export VDWGRAN_SLURM_POLL=0.5

cd "$REPO"
make_fig3() {  # DATA_DIR, then more make arguments
  local data=$1
  shift
  make --no-print-directory fig3 SCALE=smoke VDWGRAN="$VDWGRAN" PYTHON=/usr/bin/python3 \
    DATA_DIR="$data" FIG_DIR="$data/figures" PIPE_DIR="$data/pipe" "$@"
}
submissions() { cat "$TMP"/"$1"/runs/*.slurm/history.jsonl 2>/dev/null | grep -c '"submitted"' || true; }

# -- 2. a smoke figure, locally and through Slurm ---------------------------------------------
say "fig3 SCALE=smoke, local"
make_fig3 "$TMP/local" >"$TMP/local.log" 2>&1 || { cat "$TMP/local.log"; fail "local make fig3"; }
say "fig3 SCALE=smoke, LAUNCH=cluster/slurm-run, make -j3"
make_fig3 "$TMP/slurm" -j3 LAUNCH=cluster/slurm-run >"$TMP/slurm.log" 2>&1 ||
  { cat "$TMP/slurm.log"; fail "make fig3 through Slurm"; }
[ -f "$TMP/slurm/figures/fig3.pdf" ] || fail "no fig3.pdf from the Slurm make"

/usr/bin/python3 - "$TMP" <<'EOF' || fail "the Slurm results differ from the local ones (above)"
import json, subprocess, sys
from pathlib import Path
import h5py
tmp = Path(sys.argv[1])
local = sorted(p for p in (tmp / "local/runs").iterdir() if p.is_dir())
problems = []
if not local:
    problems.append("the local make ran no state point")
for run in local:
    h, other = run.name, tmp / "slurm/runs" / run.name
    a = json.loads((run / "done.json").read_text())
    try:
        b = json.loads((other / "done.json").read_text())
    except OSError:
        problems.append(f"{h}: no Slurm run")
        continue
    if a["state_hash"] != b["state_hash"]:
        problems.append(f"{h}: state hash local {a['state_hash']}, Slurm {b['state_hash']}")
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (run, other))
    sa.pop("input"), sb.pop("input")  # the path analysed
    if sa != sb:
        problems.append(f"{h}: summary.json differs")
    with h5py.File(run / "traj.h5", "r") as fa, h5py.File(other / "traj.h5", "r") as fb:
        names = []
        for group in ("particles", "observables"):
            fa[group].visit(lambda n, g=group: names.append(f"{g}/{n}")
                            if isinstance(fa[f"{g}/{n}"], h5py.Dataset) else None)
        unequal = [n for n in names if n not in fb
                   or fa[n][()].tobytes() != fb[n][()].tobytes()]
        if unequal or not names:
            problems.append(f"{h}: traj.h5 datasets differ: {unequal or 'none found'}")
    if b.get("launch") != "cluster/slurm-run":
        problems.append(f"{h}: the Slurm run's done.json says launch {b.get('launch')!r}")
    hist = [json.loads(l) for l in (tmp / "slurm/runs" / f"{h}.slurm/history.jsonl")
            .read_text().splitlines()]
    jobs = [e["job"] for e in hist if e["event"] == "submitted"]
    if len(jobs) != 1 or hist[-1]["event"] != "collected":
        problems.append(f"{h}: expected one job, submitted and collected: {hist}")
        continue
    show = subprocess.run(["scontrol", "-o", "show", "job", jobs[0]], capture_output=True,
                          text=True).stdout
    if "JobState=COMPLETED" not in show:
        problems.append(f"{h}: job {jobs[0]} is not COMPLETED: {show.strip()}")
    print(f"  {h}: job {jobs[0]}, state {b['state_hash']}, {len(names)} trajectory datasets")
for p in problems:
    print(f"  {p}")
if not problems:
    print(f"  {len(local)} state points: same state hash, summary.json and trajectory bytes")
sys.exit(1 if problems else 0)
EOF

before=$(submissions slurm)
make_fig3 "$TMP/slurm" -j3 LAUNCH=cluster/slurm-run >"$TMP/slurm2.log" 2>&1 ||
  { cat "$TMP/slurm2.log"; fail "second make fig3 through Slurm"; }
[ "$(submissions slurm)" = "$before" ] || fail "a second make submitted jobs again"
say "second make: nothing submitted"

# -- 3. killed launcher, preemption, time limit, resume -----------------------------------------
RUN_ARGS=(run paper/scene.toml --threads 1 -q --set 'box.size_d=[16.0,10.0,18.5]'
  --set run.steps=300000 --set run.snapshot_every=10000 --set run.thermo_every=1000
  --set drive.amplitude_d=0.4)
"$VDWGRAN" "${RUN_ARGS[@]}" -o "$TMP/reference" >"$TMP/reference.log" 2>&1 &
PIDS+=($!)
ref_pid=$!
WORK=$TMP/resume/run.slurm
EVENTS=$WORK/run/events.jsonl
count() {
  local n
  n=$(grep -c "\"event\":\"$1\"" "$EVENTS" 2>/dev/null) || true
  echo "${n:-0}"
}
wait_for() {  # SECONDS DESCRIPTION COMMAND...
  local limit=$1 what=$2
  shift 2
  for _ in $(seq $((limit * 5))); do "$@" && return 0; sleep 0.2; done
  fail "waited $limit s for $what"
}
job_state() { scontrol -o show job "$1" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }
has_events() { [ "$(count "$1")" -ge "$2" ]; }  # EVENT AT_LEAST
in_state() { [ "$(job_state "$1")" = "$2" ]; }  # JOB STATE

cluster/slurm-run "$VDWGRAN" "${RUN_ARGS[@]}" -o "$TMP/resume/run" 2>"$TMP/launcher1.log" &
PIDS+=($!)
launcher1=$!
wait_for 60 "the job to start vdwgran" has_events start 1
job=$(cat "$WORK/job.id")
kill -TERM "$launcher1"
rc=0
wait "$launcher1" || rc=$?
[ "$rc" = 143 ] || fail "the stopped launcher exited $rc, not 143"
[ "$(job_state "$job")" = RUNNING ] || fail "job $job did not go on without its launcher"
say "launcher stopped, job $job still running"

cluster/slurm-run "$VDWGRAN" "${RUN_ARGS[@]}" -o "$TMP/resume/run" 2>"$TMP/launcher2.log" &
PIDS+=($!)
launcher2=$!
wait_for 30 "the second launcher to attach" grep -q '"attached"' "$WORK/history.jsonl"
[ "$(grep -c '"submitted"' "$WORK/history.jsonl")" = 1 ] || fail "the second launcher submitted a job"
say "second launcher waits for job $job"

scontrol requeue "$job"
wait_for 30 "vdwgran to checkpoint on preemption" has_events interrupted 1
# A requeued job may start again only after a fixed delay (BeginTime); release it now.
wait_for 30 "job $job to be pending again" in_state "$job" PENDING
scontrol update jobid="$job" StartTime=now
wait_for 60 "the requeued job to resume" has_events resume 1
say "preempted job $job resumed from its checkpoint"

scancel --signal=TERM --batch "$job"
wait_for 30 "vdwgran to checkpoint at the time-limit signal" has_events interrupted 2
rc=0
wait "$launcher2" || rc=$?
[ "$rc" = 0 ] || { cat "$TMP/launcher2.log"; fail "the launcher exited $rc"; }
wait "$ref_pid" || fail "the local reference run failed: $(cat "$TMP/reference.log")"
cat "$TMP/launcher2.log"

/usr/bin/python3 - "$TMP" <<'EOF' || fail "the resumed run is not the local run (above)"
import json, sys
from pathlib import Path
tmp = Path(sys.argv[1])
def events(path):
    return [json.loads(l) for l in path.read_text().splitlines() if l.strip()]
ref = [e for e in events(tmp / "reference/events.jsonl") if e["event"] == "end"][-1]
run = events(tmp / "resume/run/events.jsonl")
hist = events(tmp / "resume/run.slurm/history.jsonl")
kinds = [e["event"] for e in run]
subs = [e for e in hist if e["event"] == "submitted"]
problems = []
if [e["resume"] for e in subs] != [False, True]:
    problems.append(f"expected two jobs, the second resuming a checkpoint: {subs}")
if kinds.count("interrupted") != 2 or kinds.count("resume") != 2:
    problems.append(f"expected two interruptions and two resumes: {kinds}")
end = [e for e in run if e["event"] == "end"]
if not end or end[-1]["state_hash"] != ref["state_hash"] or end[-1]["steps"] != ref["steps"]:
    problems.append(f"final state {end[-1] if end else None} != local {ref['state_hash']}")
for p in problems:
    print(f"  {p}")
if not problems:
    print(f"  jobs {[e['job'] for e in subs]}, events {kinds}: state {ref['state_hash']} "
          f"after {ref['steps']} steps, as the uninterrupted local run")
sys.exit(1 if problems else 0)
EOF

say "PASSED"

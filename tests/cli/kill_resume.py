#!/usr/bin/env python3
"""Kill-and-resume: a run killed at random moments (SIGTERM, SIGINT, SIGKILL) and resumed each
time ends in the state and the trajectory of a run that went through, bit for bit.

usage: kill_resume.py VDWGRAN SCRATCH_DIR [SECONDS_OF_KILLING] [SEED]
After every kill: checkpoint.h5 and traj.h5 (when there) open with h5py, traj.h5 reaches at
least the checkpoint's step, and SIGTERM/SIGINT exit 143/130 with a checkpoint at the step the
events.jsonl 'interrupted' line names. Thread counts alternate between 1 and 2.
"""
import json
import pathlib
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

SCENE = """[particles]
count = 600
[box]
size_d = [20.0, 10.0, 12.0]
[drive]
amplitude_d = 0.45
[run]
seed = 9
steps = 30000
thermo_every = 100
snapshot_every = 700
checkpoint_every = 1900
"""


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("parameters/provenance"):
                out[name] = obj[()]
        f.visititems(visit)
        out["@complete"] = int(f["parameters"].attrs["complete"])
    return out


def same(a, b):
    if a.keys() != b.keys():
        return [f"datasets differ: {sorted(set(a) ^ set(b))}"]
    bad = []
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.shape != y.shape or x.tobytes() != y.tobytes():
            bad.append(f"{k}: {x.shape} vs {y.shape}")
    return bad


def state_hash(stdout):
    for word in stdout.split():
        if len(word) == 16 and all(c in "0123456789abcdef" for c in word):
            return word
    return None


def takes_stop_signals(pid, timeout=30.0):
    """Wait until the process has passed the start of main, where vdwgran blocks SIGINT and
    SIGTERM until `run` catches them (/proc/PID/status: SigBlk or SigCgt). A signal before that,
    while the loader still runs, kills any program; on a loaded machine that window can outlast
    the shortest delay drawn below. False if the process ended first."""
    mask = (1 << (signal.SIGTERM - 1)) | (1 << (signal.SIGINT - 1))
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            lines = pathlib.Path(f"/proc/{pid}/status").read_text().splitlines()
        except (FileNotFoundError, ProcessLookupError):
            return False
        fields = dict(line.split(":\t", 1) for line in lines if ":\t" in line)
        if (int(fields["SigBlk"], 16) | int(fields["SigCgt"], 16)) & mask == mask:
            return True
        time.sleep(0.001)
    return False


def main():
    vdwgran, scratch = sys.argv[1], pathlib.Path(sys.argv[2])
    budget = float(sys.argv[3]) if len(sys.argv) > 3 else 20.0
    rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 6)
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    scene = scratch / "scene.toml"
    scene.write_text(SCENE)

    t0 = time.monotonic()
    ref = subprocess.run([vdwgran, "run", str(scene), "-o", str(scratch / "through"), "-q", "--threads", "1"],
                         capture_output=True, text=True, check=True)
    ref_hash, ref_seconds = state_hash(ref.stdout), time.monotonic() - t0
    print(f"uninterrupted: {ref_hash} in {ref_seconds:.2f} s")

    rd = scratch / "killed"
    kills = {"SIGTERM": 0, "SIGINT": 0, "SIGKILL": 0}
    failures, rounds, deadline, final = [], 0, time.monotonic() + budget, None
    while final is None:
        rounds += 1
        resume = (rd / "checkpoint.h5").exists()
        cmd = [vdwgran, "run", str(scene), "-o", str(rd), "-q", "--threads", str(1 + rounds % 2)]
        if resume:
            cmd.append("--resume")
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        sig = None
        if time.monotonic() < deadline:
            delay = rng.uniform(0.02, min(0.8, 0.5 * ref_seconds))
            sig = rng.choice([signal.SIGTERM, signal.SIGKILL, signal.SIGKILL, signal.SIGINT])
            if sig != signal.SIGKILL:  # a SIGKILL may land anywhere, even in the loader
                takes_stop_signals(p.pid)
            time.sleep(delay)
            p.send_signal(sig)
        out, err = p.communicate(timeout=300)
        if p.returncode == 0:
            final = state_hash(out)
            break
        name = signal.Signals(sig).name if sig else "none"
        kills[name] = kills.get(name, 0) + 1
        expected = {"SIGTERM": 143, "SIGINT": 130, "SIGKILL": -9}.get(name)
        if p.returncode != expected:
            failures.append(f"round {rounds}: {name} gave exit {p.returncode}, expected {expected}: {err.strip()[:300]}")
            if p.returncode not in (130, 143, -9):
                break
        # What is left must be readable and consistent.
        ck_step = None
        if (rd / "checkpoint.h5").exists():
            with h5py.File(rd / "checkpoint.h5", "r") as f:
                ck_step = int(f.attrs["step"])
        if (rd / "traj.h5").exists():
            with h5py.File(rd / "traj.h5", "r") as f:
                last = int(f["parameters"].attrs["last_step"])
                steps = f["particles/all/position/step"][()]
                if len(steps) == 0 or steps[-1] > last or (ck_step is not None and last < ck_step):
                    failures.append(f"round {rounds}: traj.h5 last_step {last}, frames to {steps[-1:]}, checkpoint {ck_step}")
        if name in ("SIGTERM", "SIGINT"):
            events = [json.loads(l) for l in (rd / "events.jsonl").read_text().splitlines()]
            stop = [e for e in events if e["event"] == "interrupted"][-1]
            if stop["step"] != ck_step or stop["exit"] != expected:
                failures.append(f"round {rounds}: interrupted at {stop['step']} (exit {stop['exit']}), checkpoint {ck_step}")
        if rounds > 200:
            failures.append("no end after 200 rounds")
            break
    print(f"{rounds} rounds, kills: {kills}, final {final}")
    if final != ref_hash:
        failures.append(f"final state hash {final} != uninterrupted {ref_hash}")
    diff = same(datasets(rd / "traj.h5"), datasets(scratch / "through" / "traj.h5"))
    failures += [f"traj.h5 {d}" for d in diff]
    if kills["SIGKILL"] + kills["SIGTERM"] + kills["SIGINT"] < 3:
        failures.append(f"too few kills to mean anything: {kills}")
    leftovers = [p.name for p in rd.iterdir() if p.suffix in (".part", ".tmp")]
    if leftovers:
        print(f"temporaries left from kills (harmless, overwritten): {leftovers}")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

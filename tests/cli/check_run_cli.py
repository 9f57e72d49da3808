#!/usr/bin/env python3
"""Exit statuses and messages of `vdwgran run` (CONTRACT.md): 3 and the guard's message for a
run that goes bad, with the last good checkpoint kept; 2 for a resume with another scene, for
a fresh run into a run directory, for --resume with nothing to resume; 0 and 'already
complete' for resuming a finished run; 2 and the nearest option for a mistyped option.

usage: check_run_cli.py VDWGRAN SCRATCH_DIR
"""
import pathlib
import shutil
import subprocess
import sys

import h5py

# 1 m/s into the top wall: the wall spring cannot stop it.
BAD_SCENE = """[box]
size_d = [10.0, 10.0, 18.5]
[vdw]
model = "off"
[init]
mode = "explicit"
positions_d = [[5.0, 5.0, 16.5], [5.0, 5.0, 10.0]]
velocities = [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
[run]
steps = 400
thermo_every = 10
checkpoint_every = 20
snapshot_every = 20
"""

SMALL = """[particles]
count = 200
[box]
size_d = [12.0, 10.0, 10.0]
[run]
steps = 300
thermo_every = 50
snapshot_every = 100
checkpoint_every = 150
"""


def main():
    vdwgran, scratch = sys.argv[1], pathlib.Path(sys.argv[2])
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    failures = []

    def run(args, rc, *fragments):
        p = subprocess.run([vdwgran] + args, capture_output=True, text=True, timeout=120)
        text = p.stdout + p.stderr
        if p.returncode != rc:
            failures.append(f"{' '.join(args)}: exit {p.returncode}, expected {rc}: {text.strip()[:300]}")
        for f in fragments:
            if f not in text:
                failures.append(f"{' '.join(args)}: output lacks '{f}': {text.strip()[:300]}")
        return text

    bad = scratch / "wall.toml"
    bad.write_text(BAD_SCENE)
    text = run(["run", str(bad), "-o", str(scratch / "wall"), "-q"], 3,
               "simulation stopped", "particle 0 overlaps the top wall by", "last good checkpoint is step")
    stopped = int(text.split("simulation stopped: step ")[1].split()[0]) if "stopped: step " in text else -1
    with h5py.File(scratch / "wall" / "checkpoint.h5", "r") as f:
        ck = int(f.attrs["step"])
    with h5py.File(scratch / "wall" / "traj.h5", "r") as f:
        frames = list(f["particles/all/position/step"][()])
    if not (0 < ck < stopped) or frames[-1] >= stopped or frames[-1] < ck:
        failures.append(f"stopped at {stopped}: checkpoint {ck}, frames {frames}: not the last good ones")

    small = scratch / "small.toml"
    small.write_text(SMALL)
    rd = str(scratch / "small")
    run(["run", str(small), "-o", rd, "-q", "--resume"], 2, "nothing to resume")
    run(["run", str(small), "-o", rd, "-q"], 0, "state_hash")
    run(["run", str(small), "-o", rd, "-q"], 2, "already holds a run", "--resume")
    run(["run", str(small), "-o", rd, "-q", "--resume"], 0, "already complete")
    run(["run", str(small), "-o", rd, "-q", "--resume", "--set", "contact.restitution=0.8"], 2,
        "contact.restitution: 0.9 -> 0.8")
    run(["run", str(small), "-o", rd, "-q", "--resume", "--set", "run.steps=600"], 2, "run.steps: 300 -> 600")
    # A mistyped option is named with the nearest one (run and analyze alike).
    run(["run", str(small), "-o", rd, "--resme"], 2, "unknown option --resme", "did you mean --resume?")
    run(["analyze", rd, "--rcc", "1.2"], 2, "unknown option --rcc", "did you mean --rc?")
    for f in failures:
        print("FAIL", f)
    print(f"{len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Every crafted HDF5 input of the corpus is refused as it says, by `vdwgran analyze`.

usage: check_bad_h5.py VDWGRAN CORPUS_DIR SCRATCH_DIR
Each CORPUS_DIR/*.py starts with '# expect: CODE WORD...' (the exit status and what the message
must contain) and may have '# args: ...' (more analyze options). It defines mutate(f), given
an h5py File (r+) of a copy of a small fresh vdwgran trajectory, or mutate_bytes(path) for
byte-level damage; h5py, numpy and random are in scope. The runner checks the exit status and
the message, that nothing crashed or reported an internal error, that the input is unchanged
and that no output (or half of one) is left behind.
"""
import hashlib
import pathlib
import random
import shlex
import shutil
import subprocess
import sys

import h5py
import numpy

SMALL = """[particles]
count = 200
[box]
size_d = [12.0, 10.0, 10.0]
[run]
steps = 300
thermo_every = 50
snapshot_every = 100
checkpoint_every = 300
"""


def base_trajectory(vdwgran, scratch):
    scene = scratch / "small.toml"
    scene.write_text(SMALL)
    p = subprocess.run([vdwgran, "run", str(scene), "-o", str(scratch / "base"), "-q"], capture_output=True,
                       text=True, timeout=120)
    if p.returncode != 0:
        sys.exit(f"cannot make the base trajectory: {p.stderr}")
    return scratch / "base" / "traj.h5"


def header(lines, tag):
    return [l.removeprefix(tag).strip() for l in lines if l.startswith(tag)]


def main():
    vdwgran, corpus, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    base = base_trajectory(vdwgran, scratch)
    failures, cases = [], sorted(corpus.glob("*.py"))
    for case in cases:
        text = case.read_text()
        lines = text.splitlines()
        code, *words = header(lines, "# expect: ")[0].split(" ", 1)
        words = words[0] if words else ""
        args = [a for l in header(lines, "# args: ") for a in shlex.split(l)]
        work = scratch / case.stem
        work.mkdir()
        traj = work / "traj.h5"
        shutil.copy(base, traj)
        scope = {"h5py": h5py, "numpy": numpy, "random": random}
        exec(compile(text, str(case), "exec"), scope)
        if "mutate" in scope:
            with h5py.File(traj, "r+") as f:
                scope["mutate"](f)
        else:
            scope["mutate_bytes"](traj)
        before = hashlib.sha256(traj.read_bytes()).hexdigest()
        out = work / "out"
        cmd = [vdwgran, "analyze", str(traj), "-o", str(out), "-q"] + args
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=60)
        except subprocess.TimeoutExpired:
            failures.append(f"{case.name}: no answer within 60 s (a hang)")
            continue
        err = p.stdout + p.stderr
        problems = []
        if p.returncode != int(code):
            problems.append(f"exit {p.returncode}, expected {code}")
        if words not in err:
            problems.append(f"message lacks '{words}'")
        if "internal error" in err or p.returncode < 0:
            problems.append("crash or internal error")
        if len(err) > 2000:
            problems.append(f"a message of {len(err)} bytes")
        if hashlib.sha256(traj.read_bytes()).hexdigest() != before:
            problems.append("the input changed")
        left = sorted(x.name for x in out.glob("*")) if out.exists() else []
        if p.returncode != 0 and left:
            problems.append(f"left {left}")
        if problems:
            failures.append(f"{case.name}: {'; '.join(problems)}\n    output: {err.strip()[:400]}")
    print(f"{len(cases)} crafted HDF5 inputs checked")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

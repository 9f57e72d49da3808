#!/usr/bin/env python3
"""Fuzzes the H5MD reader of `vdwgran analyze` through files damaged from a seed.

usage: fuzz_reader.py VDWGRAN SCRATCH_DIR SEED COUNT
COUNT copies of a small fresh trajectory, each damaged by one mutation drawn from SEED: bytes
overwritten or the file cut short, an object deleted, a dataset replaced by one of another
shape, type or dataspace, values made non-finite or huge, attributes of the wrong type. Each
copy must be analysed (exit 0) or refused (exit 2) within 30 s, without a crash, a hang or an
internal error. A failing case prints its seed and index; rerun with those to reproduce it.
"""
import pathlib
import random
import shutil
import subprocess
import sys

import h5py
import numpy

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from check_bad_h5 import base_trajectory  # noqa: E402

DATASETS = ["particles/all/position/value", "particles/all/position/step", "particles/all/position/time",
            "particles/all/box/edges", "particles/all/velocity/value"]
GROUPS = ["h5md", "particles", "particles/all", "particles/all/box", "particles/all/position", "parameters",
          "parameters/derived"]


def replacement(rng, shape):
    kind = rng.randrange(7)
    if kind == 0:
        return h5py.Empty(rng.choice(["i8", "f8"]))
    if kind == 1:
        return numpy.float64(rng.choice([0.0, -1.0, 1e300, numpy.inf, numpy.nan]))
    if kind == 2:
        return numpy.zeros(tuple(max(0, s + rng.choice([-1, 1])) for s in shape))
    if kind == 3:
        return numpy.array([b"text"] * max(1, shape[0] if shape else 1))
    if kind == 4:
        return numpy.zeros((0,) + tuple(shape[1:]))
    if kind == 5:
        return numpy.full(shape, rng.choice([numpy.nan, numpy.inf, -1e300, 1e300, 0.0]))
    return numpy.zeros(tuple(shape) + (2,))


def mutate(path, rng):
    kind = rng.randrange(6)
    if kind == 0:  # bytes overwritten
        data = bytearray(path.read_bytes())
        at = rng.randrange(len(data))
        for k in range(at, min(len(data), at + rng.choice([1, 8, 64, 512]))):
            data[k] = rng.randrange(256)
        path.write_bytes(bytes(data))
        return f"bytes at {at}"
    if kind == 1:  # cut short
        data = path.read_bytes()
        cut = rng.randrange(len(data))
        path.write_bytes(data[:cut])
        return f"cut at {cut}"
    with h5py.File(path, "r+") as f:
        if kind == 2:
            name = rng.choice(DATASETS + GROUPS)
            del f[name]
            return f"deleted {name}"
        if kind == 3:
            name = rng.choice(DATASETS)
            shape = f[name].shape
            del f[name]
            f[name] = replacement(rng, shape)
            return f"replaced {name}"
        if kind == 4:
            name = rng.choice(["particles/all/box/edges", "particles/all/position/value"])
            v = f[name]
            index = tuple(rng.randrange(s) for s in v.shape)
            v[index] = rng.choice([numpy.nan, numpy.inf, -numpy.inf, 1e300, -1e300, 0.0, 1e-300])
            return f"value {name}{list(index)}"
        name, attr = rng.choice([("h5md", "version"), ("particles/all/box", "boundary"),
                                 ("particles/all/box", "dimension"), ("parameters/derived", "diameter")])
        f[name].attrs[attr] = rng.choice([numpy.float64(numpy.nan), numpy.array([1, 2, 3]), "text",
                                          numpy.float64(-1.0), numpy.array([b"none"] * 3, dtype="S4")])
        return f"attribute {name}@{attr}"


def main():
    vdwgran, scratch, seed, count = sys.argv[1], pathlib.Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    base = base_trajectory(vdwgran, scratch)
    failures, codes = [], {}
    for k in range(count):
        rng = random.Random(seed * 100003 + k)
        traj = scratch / f"case{k}.h5"
        shutil.copy(base, traj)
        what = mutate(traj, rng)
        cmd = [vdwgran, "analyze", str(traj), "-o", str(scratch / f"out{k}"), "-q", "--frames", "0:"]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=30)
        except subprocess.TimeoutExpired:
            failures.append(f"case {k} (seed {seed}, {what}): no answer within 30 s")
            continue
        codes[p.returncode] = codes.get(p.returncode, 0) + 1
        err = p.stderr.strip()
        if p.returncode not in (0, 2) or "internal error" in err:
            failures.append(f"case {k} (seed {seed}, {what}): exit {p.returncode}: {err[:300]}")
        elif p.returncode == 2 and not err:
            failures.append(f"case {k} (seed {seed}, {what}): exit 2 without a message")
        traj.unlink()
        shutil.rmtree(scratch / f"out{k}", ignore_errors=True)
    print(f"{count} damaged trajectories (seed {seed}): exit statuses {dict(sorted(codes.items()))}")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

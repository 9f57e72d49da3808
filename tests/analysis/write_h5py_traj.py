"""Writes an H5MD 1.1 trajectory with h5py, as another program would: variable-length
string attributes, float32 positions, a time-dependent box, no /parameters (so the
diameter must come from the command line). An FCC slab plus a dilute gas: PC-gas.

usage: /usr/bin/python3 write_h5py_traj.py OUT.h5
"""
import sys

import h5py
import numpy as np

D = 70e-6
A = np.sqrt(2.0)
LX, LY, LZ = 40.0, 7 * A, 10.0


def fcc_slab():
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for k in range(6) for j in range(7) for i in range(8)], float)
    points = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) * A
    return points + np.array([0.2, 0.0, 0.8])


def gas(rng, existing, n):
    points = list(existing)
    added = []
    while len(added) < n:
        p = np.array([rng.uniform(15, 37), rng.uniform(0, LY), rng.uniform(0.5, 9.5)])
        d = np.array(points) - p
        d[:, 1] -= LY * np.round(d[:, 1] / LY)
        if np.min(np.einsum("ij,ij->i", d, d)) >= 1.3**2:
            points.append(p)
            added.append(p)
    return np.array(added)


def main(path):
    rng = np.random.default_rng(4)
    slab = fcc_slab()
    frames = [np.vstack([slab, gas(rng, slab, 150)]) for _ in range(2)]
    with h5py.File(path, "w") as f:
        h5md = f.create_group("h5md")
        h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
        h5md.create_group("author").attrs["name"] = "someone"
        creator = h5md.create_group("creator")
        creator.attrs["name"] = "h5py-writer"
        creator.attrs["version"] = "1.0"
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = ["periodic", "periodic", "none"]
        edges = box.create_group("edges")
        edges["step"] = np.array([0, 500], dtype=np.int64)
        edges["time"] = np.array([0.0, 0.5])
        edges["value"] = np.array([[LX, LY, LZ]] * 2) * D
        pos = part.create_group("position")
        pos["step"] = np.array([0, 500], dtype=np.int64)
        pos["time"] = np.array([0.0, 0.5])
        pos.create_dataset("value", data=np.array(frames, dtype=np.float32) * np.float32(D))
        pos["value"].attrs["unit"] = "m"


if __name__ == "__main__":
    main(sys.argv[1])

#!/usr/bin/env python3
"""`vdwgran export` read back by the tools it is for.

  check_export.py VDWGRAN SCRATCH ase         ASE reads every extended-XYZ frame with the
                                              trajectory's cell, pbc, positions, velocities,
                                              step, time and walls, and the analysed frame's
                                              q6 / coordination / crystalline / cluster; the
                                              option errors, --force and the temporary name
  check_export.py VDWGRAN SCRATCH mdanalysis  MDAnalysis reads the LAMMPS dump: positions,
                                              velocities, box and steps of every frame
  check_export.py VDWGRAN SCRATCH xdmf        the XDMF sidecar (ParaView): parsed with
                                              xml.etree, every HDF5 path it names resolved
                                              with h5py relative to the .xdmf, dimensions,
                                              number types, hyperslab start/stride/count and
                                              times against the datasets; no data copied;
                                              frame selection, option errors, --force
Exits 77 (skipped, with the reason) when the Python package is missing.
"""
import xml.etree.ElementTree as ET
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

SCENE = """
[particles]
count = 300
[box]
size_d = [12.0, 12.0, 10.0]
[drive]
amplitude_d = 0.4
[run]
steps = 2000
thermo_every = 100
snapshot_every = 500
"""
SKIP = 77
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def vdwgran(exe, *args, expect=0):
    p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    check(p.returncode == expect, f"vdwgran {' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n"
          f"{p.stdout}{p.stderr}")
    return p


def make_run(exe, scratch):
    """A small run, analysed on frames 1..3 (so /last_frame is frame 3 of 5)."""
    scratch.mkdir(parents=True, exist_ok=True)
    rd = scratch / "run"
    if not (rd / "analysis.h5").exists():
        (scratch / "scene.toml").write_text(SCENE)
        subprocess.run(["rm", "-rf", str(rd)], check=True)
        vdwgran(exe, "run", scratch / "scene.toml", "-o", rd, "-q", "--threads", "1")
        vdwgran(exe, "analyze", rd, "-q", "--frames", "1:3")
    return rd


def reference(rd):
    with h5py.File(rd / "traj.h5", "r") as f:
        d = float(f["parameters/derived"].attrs["diameter"])
        ref = {"d": d, "edges": f["particles/all/box/edges"][()],
               "pos": f["particles/all/position/value"][()], "vel": f["particles/all/velocity/value"][()],
               "step": f["particles/all/position/step"][()], "time": f["particles/all/position/time"][()],
               "walls": f["observables/wall_position/value"][()]}
    with h5py.File(rd / "analysis.h5", "r") as a:
        lf = a["last_frame"]
        ref["analysed"] = int(lf.attrs["index"])
        ref["q6"], ref["z"] = lf["q6"][()], lf["z"][()]
        ref["crystalline"], ref["cluster"] = lf["crystalline"][()], lf["cluster_label"][()]
    return ref


def check_ase(exe, scratch):
    try:
        import ase.io
    except ImportError as e:
        print(f"SKIP: ASE is not installed ({e}); Debian: apt-get install python3-ase (make deps)")
        return SKIP
    rd = make_run(exe, scratch)
    ref = reference(rd)
    n_frames = len(ref["step"])
    for unit, scale in (("d", 1 / ref["d"]), ("m", 1.0)):
        out = scratch / f"traj_{unit}.xyz"
        vdwgran(exe, "export", rd, "-o", out, "--length-unit", unit, "--force", "-q")
        frames = ase.io.read(out, index=":", format="extxyz")
        check(len(frames) == n_frames, f"{out}: ASE reads {len(frames)} frames, the trajectory has {n_frames}")
        tol = 1e-10 * 20 / (ref["d"] * scale) if unit == "m" else 2e-10
        for i, atoms in enumerate(frames):
            where = f"{out.name} frame {i}"
            check(np.allclose(atoms.cell.array, np.diag(ref["edges"] * scale), rtol=1e-11, atol=0), f"{where}: cell")
            check(list(atoms.pbc) == [True, True, False], f"{where}: pbc {atoms.pbc}")
            check(len(atoms) == ref["pos"].shape[1], f"{where}: {len(atoms)} particles")
            check(np.allclose(atoms.positions, ref["pos"][i] * scale, rtol=1e-11, atol=tol * scale if unit == "m" else tol),
                  f"{where}: positions differ by {np.abs(atoms.positions - ref['pos'][i] * scale).max():.3g}")
            check(np.allclose(atoms.arrays["velo"], ref["vel"][i] * scale, rtol=1e-10, atol=1e-12 * scale),
                  f"{where}: velocities")
            check(np.allclose(atoms.arrays["radius"], 0.5 * ref["d"] * scale, rtol=1e-11), f"{where}: radius")
            check(atoms.info["step"] == ref["step"][i], f"{where}: step {atoms.info.get('step')}")
            check(np.isclose(atoms.info["Time"], ref["time"][i], rtol=1e-11, atol=0), f"{where}: Time")
            check(np.isclose(atoms.info["wall_z_bottom"], ref["walls"][i, 0] * scale, rtol=1e-10, atol=1e-12 * scale)
                  and np.isclose(atoms.info["wall_z_top"], ref["walls"][i, 1] * scale, rtol=1e-10), f"{where}: walls")
            analysed = i == ref["analysed"]
            check(("q6" in atoms.arrays) == analysed, f"{where}: analysis columns {'missing' if analysed else 'present'}")
            if analysed:
                check(np.allclose(atoms.arrays["q6"], ref["q6"], rtol=1e-11, atol=1e-12), f"{where}: q6")
                check(np.array_equal(atoms.arrays["coordination"], ref["z"]), f"{where}: coordination")
                check(np.array_equal(atoms.arrays["crystalline"], ref["crystalline"]), f"{where}: crystalline")
                check(np.array_equal(atoms.arrays["cluster"], ref["cluster"]), f"{where}: cluster")

    # Frame selection as in analyze, and what a bad option says.
    out = scratch / "sel.xyz"
    vdwgran(exe, "export", rd, "-o", out, "--frames", "-2:", "--force", "-q")
    sel = ase.io.read(out, index=":", format="extxyz")
    check([a.info["step"] for a in sel] == list(ref["step"][-2:]), "--frames -2: does not select the last two frames")
    for args, words in ((["--format", "pdb"], ["--format", "pdb", "xyz", "lammps"]),
                        (["--length-unit", "cm"], ["--length-unit", "cm", "um"]),
                        (["--frames", "7:9"], ["--frames", "7:9", "FIRST:LAST"]),
                        (["--stride", "0"], ["--stride", "0", ">= 1"]),
                        (["-o", scratch / "x.lammpstrj", "--format", "xyz"], ["--format", "xyz", "lammps"])):
        p = vdwgran(exe, "export", rd, "-o", scratch / "bad.xyz", *args, expect=2) if args[0] != "-o" else \
            vdwgran(exe, "export", rd, *args, expect=2)
        check(all(w in p.stderr for w in words), f"export {args}: the message {p.stderr!r} does not name {words}")
        check("Traceback" not in p.stderr and "terminate" not in p.stderr, f"export {args}: crashed")
    check(not (scratch / "bad.xyz").exists(), "a refused export left its output")
    before = out.read_bytes()
    p = vdwgran(exe, "export", rd, "-o", out, expect=2)
    check("--force" in p.stderr and out.read_bytes() == before, "an existing output was overwritten without --force")
    vdwgran(exe, "export", rd, "-o", out, "--force", "-q")
    check(len(ase.io.read(out, index=":", format="extxyz")) == n_frames, "--force did not rewrite the output")
    check(not list(scratch.glob("*.tmp")), "a temporary file was left")
    # Without the analysis: no columns anywhere.
    vdwgran(exe, "export", rd, "-o", scratch / "plain.xyz", "--no-analysis", "--force", "-q")
    check(all("q6" not in a.arrays for a in ase.io.read(scratch / "plain.xyz", index=":", format="extxyz")),
          "--no-analysis still wrote q6")
    return report(f"ASE {ase.__version__} reads {n_frames} frames in d and in m")


def check_mdanalysis(exe, scratch):
    try:
        import warnings
        warnings.simplefilter("ignore")
        import MDAnalysis as mda
    except ImportError as e:
        print(f"SKIP: MDAnalysis is not installed ({e}); Debian: apt-get install python3-mdanalysis (make deps)")
        return SKIP
    rd = make_run(exe, scratch)
    ref = reference(rd)
    out = scratch / "traj.lammpstrj"
    vdwgran(exe, "export", rd, "-o", out, "--force", "-q")
    u = mda.Universe(str(out), format="LAMMPSDUMP")
    check(len(u.trajectory) == len(ref["step"]), f"MDAnalysis reads {len(u.trajectory)} frames")
    check(len(u.atoms) == ref["pos"].shape[1], f"MDAnalysis reads {len(u.atoms)} atoms")
    edges_d = ref["edges"] / ref["d"]
    for i, ts in enumerate(u.trajectory):
        where = f"{out.name} frame {i}"
        # MDAnalysis keeps float32 coordinates (1e-6 relative) and puts the origin at the box's
        # lower corner: its z is measured from the bottom wall (the dump's zlo).
        expected = (ref["pos"][i] - [0.0, 0.0, ref["walls"][i, 0]]) / ref["d"]
        check(np.allclose(u.atoms.positions, expected, rtol=1e-6, atol=1e-5),
              f"{where}: positions differ by {np.abs(u.atoms.positions - expected).max():.3g}")
        check(np.allclose(ts.dimensions, [*edges_d, 90, 90, 90], rtol=1e-6), f"{where}: box {ts.dimensions}")
        check(ts.data["step"] == ref["step"][i], f"{where}: step {ts.data.get('step')}")
        if check(ts.has_velocities, f"{where}: MDAnalysis found no velocities"):
            check(np.allclose(u.atoms.velocities, ref["vel"][i] / ref["d"], rtol=1e-5, atol=1e-4), f"{where}: velocities")
    return report(f"MDAnalysis {mda.__version__} reads {len(u.trajectory)} frames of the LAMMPS dump")


def resolve(xdmf, item, where):
    """The h5py dataset an HDF DataItem names (FILE:/path, FILE relative to the .xdmf)."""
    text = item.text.strip()
    file, _, path = text.partition(":")
    check(not Path(file).is_absolute(), f"{where}: {text} is not relative to the .xdmf")
    h5 = xdmf.parent / file
    if not check(h5.exists(), f"{where}: {text}: no file {h5}"):
        return None
    f = h5py.File(h5, "r")
    if not check(path in f and isinstance(f[path], h5py.Dataset), f"{where}: {text}: no dataset"):
        return None
    ds = f[path]
    dims = tuple(int(x) for x in item.get("Dimensions").split())
    check(dims == ds.shape, f"{where}: {text}: Dimensions {dims}, the dataset is {ds.shape}")
    kind = {"f": "Float", "i": "Int", "u": "UInt"}[ds.dtype.kind]
    if ds.dtype.itemsize == 1:
        kind = {"Int": "Char", "UInt": "UChar"}[kind]
    check(item.get("NumberType") == kind and int(item.get("Precision")) == ds.dtype.itemsize,
          f"{where}: {text}: NumberType {item.get('NumberType')} Precision {item.get('Precision')}, "
          f"the dataset is {ds.dtype}")
    return ds


def slab_of(xdmf, parent, where):
    """The (start, stride, count) and dataset of a HyperSlab DataItem under parent."""
    slab = parent.find("DataItem")
    if not check(slab is not None and slab.get("ItemType") == "HyperSlab", f"{where}: no HyperSlab DataItem"):
        return None, None
    sel, data = slab.findall("DataItem")
    check(sel.get("Format") == "XML" and sel.get("Dimensions") == "3 3", f"{where}: the selection is not 3 x 3 XML")
    start, stride, count = np.array(sel.text.split(), dtype=int).reshape(3, 3)
    ds = resolve(xdmf, data, where)
    check(np.prod([int(x) for x in slab.get("Dimensions").split()]) == np.prod(count),
          f"{where}: HyperSlab Dimensions {slab.get('Dimensions')} is not the count {count}")
    return (tuple(start), tuple(stride), tuple(count)), ds


def check_xdmf(exe, scratch):
    rd = make_run(exe, scratch)
    ref = reference(rd)
    n_frames, n = ref["pos"].shape[:2]

    def read(xdmf, frames, analysed):
        root = ET.parse(xdmf).getroot()
        check(root.tag == "Xdmf" and root.get("Version") in ("2.0", "3.0"), f"{xdmf}: root {root.tag} {root.attrib}")
        series = root.find("Domain/Grid")
        check(series.get("GridType") == "Collection" and series.get("CollectionType") == "Temporal",
              f"{xdmf}: the top Grid is not a Temporal Collection")
        grids = series.findall("Grid")
        check(len(grids) == len(frames), f"{xdmf}: {len(grids)} grids, {len(frames)} frames expected")
        for i, g in zip(frames, grids):
            where = f"{xdmf.name} grid of frame {i}"
            check(float(g.find("Time").get("Value")) == ref["time"][i],
                  f"{where}: Time {g.find('Time').get('Value')} is not position/time {ref['time'][i]!r}")
            topo = g.find("Topology")
            check(topo.get("TopologyType") == "Polyvertex" and int(topo.get("NumberOfElements")) == n,
                  f"{where}: Topology {topo.attrib}")
            geo = g.find("Geometry")
            check(geo.get("GeometryType") == "XYZ", f"{where}: GeometryType {geo.get('GeometryType')}")
            for name, parent, key in (("position", geo, "pos"),
                                      ("velocity", g.find("Attribute[@Name='velocity']"), "vel")):
                if not check(parent is not None, f"{where}: no {name}"):
                    continue
                sel, ds = slab_of(xdmf, parent, f"{where} {name}")
                check(ds is not None and ds.name == f"/particles/all/{name}/value", f"{where}: {name} names {ds and ds.name}")
                check(sel == ((i, 0, 0), (1, 1, 1), (1, n, 3)), f"{where}: {name} selects {sel}")
                if ds is not None and sel is not None:
                    (s0, _, _), _, (c0, c1, c2) = sel
                    check(np.array_equal(ds[s0:s0 + c0, :c1, :c2][0], ref[key][i]), f"{where}: {name} slab is not frame {i}")
            att = {a.get("Name"): a for a in g.findall("Attribute")}
            check(att["velocity"].get("AttributeType") == "Vector", f"{where}: velocity is not a Vector")
            fn = att["radius"].find("DataItem")
            check(fn.get("ItemType") == "Function" and fn.get("Function").replace(" ", "") == "$0/2",
                  f"{where}: radius is not $0 / 2 of the diameter")
            diam = resolve(xdmf, fn.find("DataItem"), f"{where} radius")
            check(diam is not None and np.allclose(diam[()] / 2, ref["d"] / 2, rtol=1e-12), f"{where}: radius")
            names = {"q6": "/last_frame/q6", "coordination": "/last_frame/z",
                     "crystalline": "/last_frame/crystalline", "cluster": "/last_frame/cluster_label"}
            here = analysed is not None and i == ref["analysed"]
            for name, path in names.items():
                if not check((name in att) == here, f"{where}: {name} {'missing' if here else 'present'}"):
                    continue
                if here:
                    ds = resolve(xdmf, att[name].find("DataItem"), f"{where} {name}")
                    check(ds is not None and ds.name == path and Path(ds.file.filename).resolve() == Path(analysed).resolve(),
                          f"{where}: {name} is not {analysed}:{path}")
            check(set(att) <= {"velocity", "radius", *names}, f"{where}: attributes {sorted(att)}")
        return len(grids)

    out = rd / "traj.xdmf"
    out.unlink(missing_ok=True)
    vdwgran(exe, "export", rd, "--format", "xdmf", "-q")
    check(out.exists(), f"export --format xdmf wrote no {out}")
    read(out, range(n_frames), rd / "analysis.h5")
    check(out.stat().st_size < 20000 + 3000 * n_frames, f"{out}: {out.stat().st_size} bytes (data copied?)")
    # Another directory: the paths are relative to the .xdmf; the extension picks the format.
    other = scratch / "elsewhere" / "sel.xmf"
    other.parent.mkdir(exist_ok=True)
    vdwgran(exe, "export", rd / "traj.h5", "-o", other, "--frames", "-2:", "--force", "-q")
    read(other, range(n_frames)[-2:], rd / "analysis.h5")
    check("../run/traj.h5:" in other.read_text(), f"{other}: traj.h5 is not named relative to it")
    vdwgran(exe, "export", rd, "-o", scratch / "plain.xdmf", "--no-analysis", "--stride", "2", "--force", "-q")
    read(scratch / "plain.xdmf", range(0, n_frames, 2), None)
    for args, words in ((["--length-unit", "d"], ["--length-unit", "d", "xdmf", "m"]),
                        (["--time-item"], ["--time-item", "xdmf", "lammps"]),
                        (["--format", "vtk"], ["--format", "vtk", "xdmf"]),
                        (["--frames", "7:9"], ["--frames", "7:9", "FIRST:LAST"])):
        fmt = [] if args[0] == "--format" else ["--format", "xdmf"]
        p = vdwgran(exe, "export", rd, "-o", scratch / "bad.xdmf", *fmt, *args, expect=2)
        check(all(w in p.stderr for w in words), f"export {args}: the message {p.stderr!r} does not name {words}")
        check("Traceback" not in p.stderr and "terminate" not in p.stderr, f"export {args}: crashed")
    check(not (scratch / "bad.xdmf").exists(), "a refused export left its output")
    before = out.read_bytes()
    p = vdwgran(exe, "export", rd, "--format", "xdmf", expect=2)
    check("--force" in p.stderr and out.read_bytes() == before, "an existing traj.xdmf was overwritten without --force")
    vdwgran(exe, "export", rd, "--format", "xdmf", "--force", "-q")
    check(not list(rd.glob("*.tmp")) and not list(scratch.rglob("*.tmp")), "a temporary file was left")
    return report(f"the XDMF sidecar of {n_frames} frames x {n} points resolves into traj.h5 and analysis.h5")


def report(ok_line):
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("OK:", ok_line)
    return 1 if failures else 0


if __name__ == "__main__":
    exe, scratch, what = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
    sys.exit({"ase": check_ase, "mdanalysis": check_mdanalysis, "xdmf": check_xdmf}[what](exe, scratch))

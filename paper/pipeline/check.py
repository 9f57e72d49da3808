"""`make check`: rerun every smoke state point and compare with the committed references.

The references are the committed smoke results DATA/results/FIG/H.json. The simulation state
must match exactly (the simulator's state hash); the analysis numbers within the tolerances
below (the analysis is deterministic too, so these only absorb libm differences between
machines). Every difference is named: figure, state point, quantity, reference and new value.
"""
import concurrent.futures
import shutil
import tempfile
from pathlib import Path

import numpy as np

from common import read_json
import steps
import sweep

SCALARS = ["dense_fraction", "crystalline_fraction.dense", "crystalline_fraction.overall",
           "mean_Z", "mean_Z_dense", "mean_q6", "mean_q6_dense", "mean_local_phi"]
ARRAYS = ["histograms.q6", "histograms.q6_dense", "histograms.z", "histograms.z_dense",
          "rdf.g", "x_profile.phi"]
ABS_TOL = 1e-6
REL_TOL = 1e-6


def dig(d, dotted):
    for k in dotted.split("."):
        d = d[k]
    return d


def compare(ref, new_done, new_summary):
    """Differences between a reference result and a fresh run, as readable strings."""
    diffs = []
    if ref["run"]["state_hash"] != new_done["state_hash"]:
        diffs.append(f"state hash {ref['run']['state_hash']} -> {new_done['state_hash']} "
                     f"(reference made by simulator {ref['run']['simulator']['commit']}, now "
                     f"{new_done['simulator']['commit']})")
    rs = ref["summary"]
    if rs["phase"] != new_summary["phase"]:
        diffs.append(f"phase {rs['phase']} -> {new_summary['phase']}")
    for key in SCALARS:
        a, b = dig(rs, key), dig(new_summary, key)
        if abs(a - b) > ABS_TOL + REL_TOL * abs(a):
            diffs.append(f"{key} {a:.9g} -> {b:.9g}")
    for key in ARRAYS:
        a, b = np.asarray(dig(rs, key), float), np.asarray(dig(new_summary, key), float)
        if a.shape != b.shape:
            diffs.append(f"{key} has {a.size} values -> {b.size}")
        elif a.size and np.max(np.abs(a - b) - REL_TOL * np.abs(a)) > ABS_TOL:
            i = int(np.argmax(np.abs(a - b)))
            diffs.append(f"{key}[{i}] {a[i]:.9g} -> {b[i]:.9g} (max difference "
                         f"{np.max(np.abs(a - b)):.3g})")
    return diffs


def check(args):
    points = {}
    for figure in sweep.FIGURES:
        for pts in sweep.expand(args.paper, figure, "smoke", args.vdwgran).values():
            for p in pts:
                points.setdefault(p["hash"], (p, []))[1].append(figure)
    tmp = Path(tempfile.mkdtemp(prefix="vdwgran-check-"))

    def rerun(item):
        p, figures = item
        steps.simulate(p, tmp, args.vdwgran, args.launch, threads=1)
        steps.analyze(p, tmp, args.vdwgran)
        rd = tmp / "runs" / p["hash"]
        new_done, new_summary = read_json(rd / "done.json"), read_json(rd / "summary.json")
        problems = []
        for figure in figures:
            ref_path = Path(args.data) / "results" / figure / f"{p['hash']}.json"
            state = ", ".join(f"{k}={v}" for k, v in p["state"].items())
            where = f"{figure} {p['hash']} ({state})"
            if not ref_path.exists():
                problems.append(f"{where}: no committed reference {ref_path} (make {figure} "
                                f"SCALE=smoke RERUN=1 makes one)")
                continue
            problems += [f"{where}: {d}" for d in compare(read_json(ref_path), new_done,
                                                          new_summary)]
        return problems

    try:
        with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
            problems = [x for batch in pool.map(rerun, points.values()) for x in batch]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if problems:
        print(f"check: FAILED, {len(problems)} difference(s) from the committed references:")
        for line in problems:
            print(f"  {line}")
        print("If the change is intended, remake the references with "
              "`make figures SCALE=smoke RERUN=1 FIG_DIR=build/smoke-figures` (the smoke figures "
              "share the quick ones' names) and commit data/results.")
        return 1
    print(f"check: OK, {len(points)} smoke state points reproduce their committed references "
          f"(state hash exact, analysis within {ABS_TOL:g} abs + {REL_TOL:g} rel)")
    return 0

"""Draw one figure from its committed results, then write its provenance (FIG.prov.json)."""
import os
import subprocess
import sys
import time
from pathlib import Path

from common import append_event, dumps, git_state, read_json, sha256_file, utc_now, write_atomic


def plot(spec_path, data_dir):
    spec = read_json(spec_path)
    out = spec["outputs"]
    Path(out["pdf"]).parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(Path(__file__).parent),
               SOURCE_DATE_EPOCH="0")
    print(f"plot     {spec['variant']} ({spec['scale']}, {len(spec['points'])} state points)",
          flush=True)
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, spec["plot_script"], str(spec_path)], env=env)
    seconds = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit(f"pipeline: {spec['plot_script']} failed (exit {proc.returncode})")
    runs = []
    for p in spec["points"]:
        r = read_json(p["result"])
        runs.append({"scene_hash": p["hash"], "state": p["state"], "result": p["result"],
                     "result_sha256": sha256_file(p["result"]),
                     "state_hash": r["run"]["state_hash"], "phase": r["summary"]["phase"],
                     "simulator_commit": r["run"]["simulator"]["commit"],
                     "simulator_dirty": r["run"]["simulator"]["dirty"],
                     "made": r["run"]["finished"]})
    commit, dirty = git_state()
    prov = {"figure": spec["figure"], "variant": spec["variant"], "scale": spec["scale"],
            "hshift": spec["hshift"], "drawn": utc_now(), "git_commit": commit, "dirty": dirty,
            "plot_script": spec["plot_script"],
            "plot_script_sha256": sha256_file(spec["plot_script"]),
            "outputs": {k: {"path": v, "sha256": sha256_file(v)} for k, v in out.items()
                        if k != "prov.json"},
            "simulator_commits": sorted({str(r["simulator_commit"]) for r in runs}),
            "runs": runs}
    write_atomic(out["prov.json"], dumps(prov))
    append_event(data_dir, "plot", spec["variant"],
                 {"plot_script_sha256": prov["plot_script_sha256"],
                  "results": {r["scene_hash"]: r["result_sha256"] for r in runs}},
                 {k: v["sha256"] for k, v in prov["outputs"].items()}, seconds,
                 figure=spec["figure"], scale=spec["scale"])
    print(f"wrote    {out['pdf']} {out['png']} {out['prov.json']}", flush=True)


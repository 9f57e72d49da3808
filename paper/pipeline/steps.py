"""The pipeline's steps: per state point simulate, analyse and collect the committed result;
per figure plot it from its results."""
import fcntl
import json
import os
import shlex
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

from common import append_event, dumps, git_state, read_json, sha256_file, utc_now, write_atomic

RESULT_SCHEMA = "vdwgran-pipeline-result/1"


def describe(point):
    state = " ".join(f"{k}={v}" for k, v in point["state"].items())
    return f"{point['figure']} {point['scale']} {point['hash']} {state}"


def run_dir(data_dir, point):
    return Path(data_dir) / "runs" / point["hash"]


def read_run_events(path):
    events = {}
    for line in Path(path).read_text().splitlines():
        if line.strip():
            e = json.loads(line)
            events[e.get("event")] = e
    return events


def simulate(point, data_dir, vdwgran, launch="", threads=1, force=True):
    """vdwgran run into DATA/runs/H, then DATA/runs/H/done.json.

    The executable that starts a run is copied into it (DATA/runs/H/vdwgran, its SHA-256 in
    DATA/runs/H/simulator.json): a run that was cut off (a checkpoint and no done.json) is
    continued with --resume by that copy, which gives the bits of an uncut run however the
    checkout was rebuilt since (a 100 s run survives the commits made while it computes); one
    without its copy is continued only by the very executable that started it, and otherwise
    emptied and run afresh, as is every run with `force` (RERUN=1). Holds DATA/runs/H.lock meanwhile, so two makes sharing a state point (make fig3
    & make fig5) never write one run directory at once; without `force`, a run another make
    finished while this one waited is kept."""
    rd = run_dir(data_dir, point)
    rd.parent.mkdir(parents=True, exist_ok=True)
    with open(rd.parent / f"{point['hash']}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not force and (rd / "done.json").exists() and (rd / "traj.h5").exists():
            print(f"run      {describe(point)}: made meanwhile by another make", flush=True)
            return
        resume = None if force else cut_off_at(point, rd, vdwgran)
        if resume is None:
            _simulate(point, data_dir, vdwgran, launch, threads)
        else:
            _simulate(point, data_dir, resume[1], launch, threads, resume[0])


def simulator_identity(vdwgran):
    """The SHA-256 of the vdwgran executable: the build that starts a run (a version string
    does not tell two builds of an edited checkout apart)."""
    return sha256_file(shutil.which(vdwgran) or vdwgran)


def kept_executable(rd):
    """The copy of the executable that started the run in rd, when it is intact, or None."""
    kept = rd / "vdwgran"
    try:
        started_by = read_json(rd / "simulator.json")["sha256"]
    except (OSError, ValueError, KeyError):
        return None
    return kept if kept.exists() and sha256_file(kept) == started_by else None


def cut_off_at(point, rd, vdwgran):
    """(step of the last checkpoint, executable to continue with) of a run of this point that
    stopped before its end (interrupted, killed, machine gone), or None: continued by the
    copy of the executable that started it, or, without one, only by that very executable."""
    events_path = rd / "events.jsonl"
    if (rd / "done.json").exists() or not (rd / "checkpoint.h5").exists() or not events_path.exists():
        return None
    try:
        started_by = read_json(rd / "simulator.json")["sha256"]
    except (OSError, ValueError, KeyError):
        return None
    try:
        lines = [json.loads(line) for line in events_path.read_text().splitlines() if line.strip()]
    except ValueError:  # a line cut in the middle: start afresh
        return None
    start = next((e for e in lines if e.get("event") == "start"), {})
    checkpoints = [e["step"] for e in lines if e.get("event") == "checkpoint"]
    if start.get("scene_hash") != point["hash"] or not checkpoints:
        return None
    if checkpoints[-1] >= point["steps"] and not any(e.get("event") == "end" for e in lines):
        return None  # cut between its last checkpoint and its end line: nothing to continue
    kept = kept_executable(rd)
    if kept is not None:
        return checkpoints[-1], str(kept.resolve())
    if started_by != simulator_identity(vdwgran):
        return None
    return checkpoints[-1], vdwgran


def _simulate(point, data_dir, vdwgran, launch, threads, resume_from=None):
    rd = run_dir(data_dir, point)
    if resume_from is None:
        for child in rd.glob("*") if rd.exists() else []:
            if child.name != "analyze.args.json":
                shutil.rmtree(child) if child.is_dir() else child.unlink()
    rd.mkdir(parents=True, exist_ok=True)
    if resume_from is None:  # which build started it: it is kept, and only it may continue it
        exe = Path(shutil.which(vdwgran) or vdwgran)
        tmp = rd / "vdwgran.tmp"
        shutil.copy2(exe, tmp)
        tmp.replace(rd / "vdwgran")
        write_atomic(rd / "simulator.json", dumps({"sha256": sha256_file(rd / "vdwgran"),
                                                   "copied_from": str(exe)}))
        vdwgran = str((rd / "vdwgran").resolve())
    cmd = shlex.split(launch) + [vdwgran, "run", point["template"], "-o", str(rd),
                                 "--threads", str(threads), "-q"]
    for s in point["sets"]:
        cmd += ["--set", s]
    if resume_from is None:
        print(f"run      {describe(point)} (N = {point['N']}, {point['steps']} steps)", flush=True)
    else:
        cmd.append("--resume")
        print(f"resume   {describe(point)} (N = {point['N']}, from step {resume_from} of "
              f"{point['steps']}: it was cut off)", flush=True)
    seconds = run_checked(cmd)
    ev = read_run_events(rd / "events.jsonl")
    start, end = ev.get("start", {}), ev.get("end", {})
    if start.get("scene_hash") != point["hash"]:
        sys.exit(f"pipeline: {rd}: the run's scene hash {start.get('scene_hash')} is not the "
                 f"key {point['hash']} that vdwgran info gave")
    done = {"scene_hash": point["hash"], "state_hash": end.get("state_hash"),
            "steps": end.get("steps"), "N": start.get("N"),
            "simulator": {"commit": start.get("git_commit"), "dirty": start.get("git_dirty"),
                          "version": start.get("version"), "compiler": start.get("compiler"),
                          "flags": start.get("flags")},
            "threads": end.get("threads"), "wall_seconds": end.get("wall_seconds"),
            "ns_per_particle_step": end.get("ns_per_particle_step"),
            "host": start.get("host", socket.gethostname()), "launch": launch,
            "finished": end.get("time")}
    if end.get("resumed_from"):  # wall_seconds and ns_per_particle_step: of the part after it
        done["resumed_from"] = end["resumed_from"]
    write_atomic(rd / "done.json", dumps(done))
    append_event(data_dir, "run", describe(point), {"scene_hash": point["hash"]},
                 {"state_hash": done["state_hash"], "run_dir": str(rd)}, seconds,
                 figure=point["figure"], scale=point["scale"],
                 simulator_commit=done["simulator"]["commit"],
                 simulator_dirty=done["simulator"]["dirty"],
                 ns_per_particle_step=done["ns_per_particle_step"], N=done["N"],
                 steps=done["steps"], **({"resumed_from": done["resumed_from"]} if "resumed_from" in done else {}))


def run_checked(cmd):
    """Runs cmd; stops the pipeline with its stderr when it fails; returns the seconds taken."""
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"pipeline: {' '.join(map(shlex.quote, cmd))} failed (exit {proc.returncode}):"
                 f"\n{proc.stderr.strip()}")
    return time.monotonic() - t0


def analyze(point, data_dir, vdwgran):
    rd = run_dir(data_dir, point)
    cmd = [vdwgran, "analyze", str(rd), "-q"] + point["analyze_args"]
    print(f"analyze  {describe(point)}", flush=True)
    seconds = run_checked(cmd)
    done = read_json(rd / "done.json")
    append_event(data_dir, "analyze", describe(point),
                 {"state_hash": done["state_hash"], "analyze_args": point["analyze_args"]},
                 {"summary_sha256": sha256_file(rd / "summary.json")}, seconds,
                 figure=point["figure"], scale=point["scale"], scene_hash=point["hash"])


def last_frame_particles(rd, summary):
    """Positions (in d), q6 and Z of the last analysed frame: small enough to commit."""
    import h5py
    import numpy as np
    d = summary["diameter_m"]
    frame = summary["frames"]["last"]
    with h5py.File(rd / "traj.h5", "r") as t:
        pos = t["particles/all/position/value"][frame] / d
        time_s = float(t["particles/all/position/time"][frame])
    with h5py.File(rd / "analysis.h5", "r") as a:
        q6 = a["last_frame/q6"][()]
        z = a["last_frame/z"][()]
    return {"frame": frame, "time_s": time_s,
            "x_d": np.round(pos[:, 0], 3).tolist(), "y_d": np.round(pos[:, 1], 3).tolist(),
            "z_d": np.round(pos[:, 2], 3).tolist(), "q6": np.round(q6, 4).tolist(),
            "Z": [int(v) for v in z],
            "contents": "last analysed frame; positions in d from the box corner (bottom "
                        "wall at rest at z = 0), q6 and Z within rc_d"}


def collect(point, data_dir):
    """DATA/results/FIG/H.json: the run's summary and provenance (and particles if asked)."""
    rd = run_dir(data_dir, point)
    summary = read_json(rd / "summary.json")
    summary.pop("input", None)  # a local path; the result names its run by hash
    result = {"schema": RESULT_SCHEMA, "figure": point["figure"], "scale": point["scale"],
              "scene_hash": point["hash"], "state": point["state"], "sets": point["sets"],
              "analyze_args": point["analyze_args"], "run": read_json(rd / "done.json"),
              "summary": summary}
    if point["particles"]:
        result["particles"] = last_frame_particles(rd, summary)
    out = Path(data_dir) / "results" / point["figure"] / f"{point['hash']}.json"
    write_atomic(out, json.dumps(result, sort_keys=True, separators=(",", ":")) + "\n")
    print(f"result   {out} ({summary['phase']})", flush=True)


def adopt(point, source, data_dir):
    """DATA/results/FIG/H.json from another figure's result for the same run (same scene hash,
    same analysis): its run and summary under this figure's state and sets."""
    shared = read_json(source)
    result = {key: shared[key] for key in ("schema", "analyze_args", "run", "summary")}
    result.update({"figure": point["figure"], "scale": point["scale"],
                   "scene_hash": point["hash"], "state": point["state"], "sets": point["sets"],
                   "adopted_from": f"results/{Path(source).parent.name}/{Path(source).name}"})
    if point["particles"]:
        result["particles"] = shared["particles"]
    out = Path(data_dir) / "results" / point["figure"] / f"{point['hash']}.json"
    write_atomic(out, json.dumps(result, sort_keys=True, separators=(",", ":")) + "\n")
    print(f"result   {out} ({result['summary']['phase']}, from {source})", flush=True)


def plot(spec_path, data_dir):
    """Draw one figure from its committed results, then write its provenance (FIG.prov.json)."""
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


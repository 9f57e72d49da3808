"""Figure pipeline tests, one case per CTest test (tests/pipeline/CMakeLists.txt).

Every case runs `make` in the project root with DATA_DIR, FIG_DIR and PIPE_DIR (and, where it
edits figure definitions, PAPER_DIR) in a fresh temporary folder, so the committed data/ and
paper/ are never touched. Fig. 3 at SCALE=smoke (three state points) is the figure under test.

    test_pipeline.py CASE --repo SOURCE_DIR --vdwgran BUILD/vdwgran
"""
import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FIGURE = "fig3"


class Pipeline:
    def __init__(self, repo, vdwgran, tmp, paper_copy=False):
        self.repo = Path(repo)
        self.vdwgran = vdwgran
        self.tmp = Path(tmp)
        self.data = self.tmp / "data"
        self.figs = self.tmp / "figures"
        self.paper = self.repo / "paper"
        if paper_copy:
            self.paper = self.tmp / "paper"
            shutil.copytree(self.repo / "paper", self.paper,
                            ignore=shutil.ignore_patterns("figures", "pipeline", "__pycache__"))
        self.vars = [f"VDWGRAN={vdwgran}", f"DATA_DIR={self.data}", f"FIG_DIR={self.figs}",
                     f"PIPE_DIR={self.tmp / 'pipe'}", f"PAPER_DIR={self.paper}", "SCALE=smoke"]

    def make(self, *targets, expect=0):
        env = {k: v for k, v in os.environ.items()
               if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
        cmd = ["make", "--no-print-directory", "-C", str(self.repo), *targets, *self.vars]
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        out = proc.stdout + proc.stderr
        print(f"$ {' '.join(cmd)}\n{out}")
        if proc.returncode != expect:
            fail(f"exit {proc.returncode}, expected {expect}")
        return out

    def events(self):
        path = self.data / "events.jsonl"
        if not path.exists():
            return []
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]

    def kinds(self, since=0):
        ev = self.events()[since:]
        return {k: sum(e["kind"] == k for e in ev) for k in ("run", "analyze", "plot")}

    def figure(self, ext="pdf"):
        return self.figs / f"{FIGURE}.{ext}"


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def expect_equal(what, got, want):
    if got != want:
        fail(f"{what}: got {got}, expected {want}")


def smoke_from_nothing(p):
    """From an empty data folder, `make fig3 SCALE=smoke` simulates, analyses and plots."""
    p.make(FIGURE)
    for ext in ("pdf", "png", "prov.json"):
        if not p.figure(ext).exists() or p.figure(ext).stat().st_size == 0:
            fail(f"{p.figure(ext)} was not written")
    results = sorted((p.data / "results" / FIGURE).glob("*.json"))
    expect_equal("committed results", len(results), 3)
    prov = json.loads(p.figure("prov.json").read_text())
    expect_equal("runs named in prov.json", sorted(r["scene_hash"] for r in prov["runs"]),
                 sorted(r.stem for r in results))
    for r in results:
        res = json.loads(r.read_text())
        if not res["run"]["simulator"]["commit"] or not res["run"]["state_hash"]:
            fail(f"{r}: no simulator commit or state hash recorded")
        if r.stat().st_size > 1_000_000:
            fail(f"{r}: {r.stat().st_size} bytes, too big to commit")
    expect_equal("events", p.kinds(), {"run": 3, "analyze": 3, "plot": 1})


def second_make_does_nothing(p):
    """A second `make` runs nothing and draws nothing."""
    p.make(FIGURE)
    n, mtime = len(p.events()), p.figure().stat().st_mtime_ns
    out = p.make(FIGURE)
    expect_equal("new events", len(p.events()) - n, 0)
    expect_equal("figure time stamp", p.figure().stat().st_mtime_ns, mtime)
    if "0 simulations to run" not in out or "Nothing to be done" not in out:
        fail("the second make did not report that nothing was to be done")


def touch_plot_replots_only(p):
    """Touching the plot script redraws the figure and reruns nothing."""
    p.make(FIGURE)
    n = len(p.events())
    time.sleep(1.1)
    (p.paper / FIGURE / "plot.py").touch()
    p.make(FIGURE)
    expect_equal("events after touching plot.py", p.kinds(n), {"run": 0, "analyze": 0, "plot": 1})


def one_new_sweep_value_one_run(p):
    """Changing one sweep value simulates exactly that one new state point."""
    p.make(FIGURE)
    n = len(p.events())
    sweep = p.paper / FIGURE / "sweep.toml"
    text = sweep.read_text()
    old = '[scales.smoke.axes]\n"drive.amplitude_d" = [0.36, 0.40, 0.50]'
    if old not in text:
        fail(f"{sweep}: the smoke axis is not {old!r}; update this test")
    sweep.write_text(text.replace(old, old.replace("0.40", "0.45")))
    p.make(FIGURE)
    expect_equal("events after changing one value", p.kinds(n),
                 {"run": 1, "analyze": 1, "plot": 1})
    new = [e for e in p.events()[n:] if e["kind"] == "run"][0]
    if "drive.amplitude_d=0.45" not in new["what"]:
        fail(f"the new run is {new['what']!r}, expected A = 0.45")


def hshift_grid_and_scale_dt(p):
    """An H_shift variant runs the sweep's hshift_axes subset; a scale's dt reaches the scene."""
    sweep = p.paper / FIGURE / "sweep.toml"
    sweep.write_text(sweep.read_text() +
                     '\n[scales.smoke.hshift_axes]\n"drive.amplitude_d" = [0.40]\n')
    scales = p.paper / "scales.toml"
    text = scales.read_text()
    if "[smoke]\n" not in text:
        fail(f"{scales}: no [smoke] table; update this test")
    scales.write_text(text.replace("[smoke]\n", "[smoke]\ndt = 2e-6\n", 1))
    p.make(FIGURE, "HSHIFT=energy")
    expect_equal("events of one H_shift variant on a one-value grid", p.kinds(),
                 {"run": 1, "analyze": 1, "plot": 1})
    results = list((p.data / "results" / FIGURE).glob("*.json"))
    expect_equal("results", len(results), 1)
    sets = json.loads(results[0].read_text())["sets"]
    for want in ("drive.amplitude_d=0.4", 'vdw.shift_scale="energy"', "run.dt=2e-06"):
        if want not in sets:
            fail(f"the variant's scene overrides are {sets}: {want!r} missing")
    if not (p.figs / f"{FIGURE}-hshift-energy.pdf").exists():
        fail("no figure fig3-hshift-energy.pdf")


def reproduction_checks(p):
    """make reproduction-checks: every check of checks.toml runs once, its result names the
    check and claim, the crystal seed is crystalline, a second make runs nothing."""
    import tomllib
    checks = tomllib.loads((p.paper / "checks" / "checks.toml").read_text())
    p.make("reproduction-checks")
    results = [json.loads(f.read_text()) for f in (p.data / "results" / "checks").glob("*.json")]
    expect_equal("check results", sorted(r["check"] for r in results), sorted(checks))
    for r in results:
        if r["claim"] != checks[r["check"]]["claim"]:
            fail(f"{r['check']}: claim {r['claim']!r} is not the one in checks.toml")
        if "crystal_seed" in checks[r["check"]] and r["summary"]["crystalline_fraction"]["dense"] < 0.15:
            fail(f"{r['check']}: a seeded FCC plug after 4 ms has crystalline fraction "
                 f"{r['summary']['crystalline_fraction']['dense']:.3f} (< 0.15)")
    if not (p.figs / "checks.png").exists():
        fail("no figure checks.png")
    n = len(p.events())
    p.make("reproduction-checks")
    expect_equal("events of a second make", p.kinds(n), {"run": 0, "analyze": 0, "plot": 0})


def reproduction_tables(p):
    """make thresholds and make steadiness redraw from the committed results alone (no run
    directories): every committed quick Fig. 3 point is in the thresholds table."""
    shutil.copytree(p.repo / "data" / "results", p.data / "results")
    p.vars = [v for v in p.vars if not v.startswith("SCALE=")] + ["SCALE=quick"]
    out = p.make("thresholds", "steadiness")
    table = json.loads((p.data / "results" / "thresholds.json").read_text())
    fig3 = [k for k in table if k.startswith("fig3") and "3.125e+05" in k]
    if len(fig3) != 1:
        fail(f"thresholds.json: no single default-H_shift fig3 path in {sorted(table)}")
    committed = [json.loads(f.read_text()) for f in (p.repo / "data" / "results" / "fig3").glob("*.json")]
    n_quick = len({r["state"]["drive.amplitude_d"] for r in committed
                   if r["scale"] == "quick" and "vdw.shift_scale" not in r["state"]})
    expect_equal("fig3 points in the table", len(table[fig3[0]]["points"]), n_quick)
    if "A0 (cluster -> RCP-gas) = 0.385 d" not in out:
        fail("the table does not print the paper's A0")
    if not (p.figs / "steadiness.png").exists():
        fail("no steadiness.png")


def event_log(p):
    """Each run, analysis and plot appends one complete JSON line; `make log` prints them."""
    p.make(FIGURE)
    events = p.events()
    expect_equal("event lines", len(events), 7)
    keys = {"time", "kind", "what", "inputs", "outputs", "git_commit", "dirty", "seconds",
            "host"}
    for e in events:
        missing = keys - e.keys()
        if missing:
            fail(f"event {e} lacks {sorted(missing)}")
    runs = [e for e in events if e["kind"] == "run"]
    analyses = [e for e in events if e["kind"] == "analyze"]
    expect_equal("analysed states", sorted(e["inputs"]["state_hash"] for e in analyses),
                 sorted(e["outputs"]["state_hash"] for e in runs))
    plot = [e for e in events if e["kind"] == "plot"][0]
    expect_equal("plotted results", sorted(plot["inputs"]["results"]),
                 sorted(e["inputs"]["scene_hash"] for e in runs))
    out = p.make("log")
    expect_equal("lines of make log naming runs", out.count(" run "), 3)


def check_fails_on_altered_reference(p):
    """`make check` fails, naming the point and the quantity, when a reference is altered."""
    shutil.copytree(p.repo / "data" / "results", p.data / "results")
    refs = sorted((p.data / "results" / FIGURE).glob("*.json"))
    smoke = [r for r in refs if json.loads(r.read_text())["scale"] == "smoke"]
    if not smoke:
        fail(f"no committed smoke reference for {FIGURE}")
    ref = json.loads(smoke[0].read_text())
    ref["summary"]["dense_fraction"] += 0.01
    smoke[0].write_text(json.dumps(ref))
    out = p.make("check", expect=2)
    if smoke[0].stem not in out or "dense_fraction" not in out:
        fail(f"check did not name {smoke[0].stem} and dense_fraction")


def resume_cut_off_run(p):
    """A make stopped by Ctrl-C mid-run: the next make continues the cut-off run from its
    checkpoint (the others run afresh) and gets the bits of an uncut run, with the copy of the
    executable that started it, although the build it names now is another (a rebuild)."""
    scales = p.paper / "scales.toml"
    text = scales.read_text()
    scales.write_text(text.replace("steps = 4000\n", "steps = 60000\n", 1))  # about 2 s a run
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    make = subprocess.Popen(["make", "--no-print-directory", "-C", str(p.repo), FIGURE, *p.vars],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    started = []
    while not started and time.monotonic() < deadline and make.poll() is None:
        time.sleep(0.05)
        started = [e.parent for e in (p.data / "runs").glob("*/events.jsonl")
                   if '"event":"start"' in e.read_text().replace(" ", "")]
    if not started:
        fail("no run started within two minutes")
    time.sleep(0.5)
    os.killpg(make.pid, signal.SIGINT)  # what Ctrl-C does: every process of the make
    print(make.communicate()[0])
    cut = started[0]
    events = [json.loads(line) for line in (cut / "events.jsonl").read_text().splitlines() if line.strip()]
    if (cut / "done.json").exists() or not any(e["event"] == "interrupted" for e in events):
        fail(f"{cut}: the run was not cut off (make exited {make.returncode})")
    kept = cut / "vdwgran"
    started_by = json.loads((cut / "simulator.json").read_text())["sha256"]
    if not kept.exists() or hashlib.sha256(kept.read_bytes()).hexdigest() != started_by:
        fail(f"{cut}: no intact copy of the executable that started the run")
    # `make progress` lists the cut-off run and its figure, with the two runs still waiting.
    out = p.make("progress")
    if cut.name not in out or f"{FIGURE} (smoke): 0 of 3 results made, 0 running, 1 cut off, " \
                               "2 waiting" not in out:
        fail("make progress does not list the cut-off run and its figure's runs left")
    rebuilt = p.tmp / "rebuilt-vdwgran"  # another executable (same code, one byte more)
    rebuilt.write_bytes(Path(p.vdwgran).read_bytes() + b"\0")
    rebuilt.chmod(0o755)
    p.vars = [v if not v.startswith("VDWGRAN=") else f"VDWGRAN={rebuilt}" for v in p.vars]
    out = p.make(FIGURE)
    if f"resume   {FIGURE}" not in out or "it was cut off" not in out:
        fail("the second make did not say that it continues the cut-off run")
    events = [json.loads(line) for line in (cut / "events.jsonl").read_text().splitlines() if line.strip()]
    expect_equal("resume events", sum(e["event"] == "resume" for e in events), 1)
    done = json.loads((cut / "done.json").read_text())
    if not done.get("resumed_from"):
        fail(f"{cut}/done.json does not say where the run was resumed")
    # The same point uncut, in a directory of its own: the same final state.
    point = json.loads((p.tmp / "pipe" / "points" / FIGURE / f"{cut.name}.json").read_text())
    fresh = p.tmp / "fresh"
    cmd = [p.vdwgran, "run", point["template"], "-o", str(fresh), "-q"]
    for s in point["sets"]:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, capture_output=True)
    end = [json.loads(line) for line in (fresh / "events.jsonl").read_text().splitlines()
           if '"end"' in line][-1]
    expect_equal("state hash of the resumed run", done["state_hash"], end["state_hash"])


def search_listed_points(p):
    """The search's [[points]]: the listed combinations the scale's axes keep run, in order,
    every frame analysed, and the search plot is drawn; a listed value outside the axes is
    refused naming the point."""
    p.make("search")
    results = sorted((p.data / "results" / "search").glob("*.json"))
    expect_equal("search results", len(results), 2)
    states = sorted((r["state"]["run.seed"], r["summary"]["frames"]["count"],
                     r["summary"]["frames"]["in_file"])
                    for r in (json.loads(f.read_text()) for f in results))
    expect_equal("seeds, analysed and stored frames", states, [(1, 9, 9), (2, 9, 9)])
    if not (p.figs / "search.png").exists():
        fail("search.png was not drawn")
    sweep = p.paper / "search" / "sweep.toml"
    sweep.write_text(sweep.read_text().replace('"run.seed" = 3\n', '"run.seed" = 4\n', 1))
    out = p.make("search", expect=2)
    if "points[3].run.seed = 4 is not in axes.run.seed" not in out:
        fail("a listed value outside the axes was not refused by name")


def scale_points_beside_grid(p):
    """A scale's own points ([[scales.<scale>.points]]) run beside its grid: Fig. 6 at
    SCALE=smoke is 2 x 2 points, and one more restitution at one amplitude makes it 5, the
    added point last, its result under its own state, the plot drawn; a point the grid has, a
    value outside the axes and an unknown key of the scale are refused by name."""
    sweep = p.paper / "fig6" / "sweep.toml"
    text = sweep.read_text()
    added = ('\n[[scales.smoke.points]]\n"contact.restitution" = 0.70\n'
             '"particles.filling_fraction" = 0.20\n"drive.amplitude_d" = 0.90\n')
    sweep.write_text(text + added)
    out = p.make("estimate", "fig6")
    if "fig6:   5 state points" not in out or "to run 5," not in out:
        fail("make estimate fig6 did not count the grid's 4 points and the added one")
    p.make("fig6")
    states = [json.loads(f.read_text())["state"]
              for f in (p.data / "results" / "fig6").glob("*.json")]
    expect_equal("fig6 states", sorted((s["contact.restitution"], s["drive.amplitude_d"])
                                       for s in states),
                 [(0.7, 0.9), (0.8, 0.4), (0.8, 0.5), (0.9, 0.4), (0.9, 0.5)])
    mk = (p.tmp / "pipe" / "fig6.mk").read_text()
    if "contact.restitution=0.7, particles.filling_fraction=0.2, drive.amplitude_d=0.9" not in \
            mk.split("# fig6 ")[-1]:
        fail("the added point is not the last of fig6.mk")
    if not (p.figs / "fig6.png").exists():
        fail("fig6.png was not drawn")
    for edit, message in (
            (added.replace("0.70", "0.80").replace("0.90\n", "0.40\n"),
             "scales.smoke.points[0] = {'contact.restitution': 0.8, 'particles.filling_fraction'"
             ": 0.2, 'drive.amplitude_d': 0.4} is already a point of the scale's sweep"),
            (added.replace("0.90\n", "0.95\n"),
             "scales.smoke.points[0].drive.amplitude_d = 0.95 is not in axes.drive.amplitude_d"),
            (added.replace("[[scales.smoke.points]]", "[[scales.smoke.point]]"),
             "scales.smoke.point: allowed axes, hshift_axes, run, plot, points")):
        sweep.write_text(text + edit)
        out = p.make("fig6", expect=2)
        if message not in out:
            fail(f"not refused by name: {message}")


def named_figures_one_graph(p):
    """Two figures named at once are one make graph: `make -j2 fig3 fig6` at SCALE=smoke plans
    fig3's 3 points and fig6's 4 (2 of them fig3's) in one fig3+fig6.mk, runs each of the 5
    distinct points once, two at a time, and draws both figures."""
    n = len(p.events())
    out = p.make("-j2", FIGURE, "fig6")
    plans = [line for line in out.splitlines() if line.startswith("pipeline: ")]
    expect_equal("plans", plans, [f"pipeline: {FIGURE} fig6 at SCALE=smoke: 5 state points, "
                                  f"5 results to make, 5 simulations to run"])
    if "jobserver unavailable" in out:
        fail("the figures' make did not get the job slots (-j2)")
    if not (p.tmp / "pipe" / f"{FIGURE}+fig6.mk").exists():
        fail(f"no {FIGURE}+fig6.mk")
    runs = [e["inputs"]["scene_hash"] for e in p.events()[n:] if e["kind"] == "run"]
    expect_equal("distinct runs", (len(runs), len(set(runs))), (5, 5))
    for figure in (FIGURE, "fig6"):
        if not (p.figs / f"{figure}.png").exists():
            fail(f"{figure}.png was not drawn")


def width_sets_the_box(p):
    """A sweep whose axis is the box (paper/width/) runs in that box, not the scale's: at
    SCALE=smoke (box 16 x 10 d) its two points are 40 x 10 and 40 x 20 d (N = 2827 and 5653),
    every frame analysed, and the plot is drawn."""
    p.make("width")
    got = sorted((r["summary"]["box_d"], r["summary"]["N"], r["summary"]["frames"]["count"])
                 for r in (json.loads(f.read_text())
                           for f in (p.data / "results" / "width").glob("*.json")))
    expect_equal("boxes, N and analysed frames", got,
                 [([40.0, 10.0, 18.5], 2827, 9), ([40.0, 20.0, 18.5], 5653, 9)])
    if not (p.figs / "width.png").exists():
        fail("width.png was not drawn")


def duration_runs_longer(p):
    """A sweep with its own length at a scale (paper/duration/, [scales.long.run]): at
    SCALE=long its points run 5e7 steps with a frame every 250000, where the scale's own
    figures run 1.5e7; at SCALE=smoke it keeps the scale's 4000 steps, every frame analysed, and
    the plot is drawn."""
    main = [sys.executable, str(p.repo / "paper" / "pipeline" / "main.py"), "--paper",
            str(p.paper), "--data", str(p.data), "--figures", str(p.figs), "--pipe",
            str(p.tmp / "pipe"), "--vdwgran", p.vdwgran, "--launch", "", "--threads", "1"]
    mk = p.tmp / "pipe" / "long.mk"
    subprocess.run(main + ["generate", "--scale", "long", "--hshift", "", "-o", str(mk),
                           "duration", "fig3"], check=True, capture_output=True)
    steps = {}
    for line in mk.read_text().splitlines():
        if line.startswith("# duration ") or line.startswith("# fig3 "):
            steps.setdefault(line.split()[1], set()).add(int(line.split(", ")[-1].split()[0]))
    expect_equal("steps per sweep at SCALE=long", steps,
                 {"duration": {50000000}, "fig3": {15000000}})
    point = next((p.tmp / "pipe" / "points" / "duration").glob("*.json"))
    if "run.snapshot_every=250000" not in json.loads(point.read_text())["sets"]:
        fail("the duration point does not keep the scale's frame interval")
    p.make("duration")
    got = sorted((r["run"]["steps"], r["summary"]["frames"]["count"])
                 for r in (json.loads(f.read_text())
                           for f in (p.data / "results" / "duration").glob("*.json")))
    expect_equal("steps and analysed frames at SCALE=smoke", got, [(4000, 9), (4000, 9)])
    if not (p.figs / "duration.png").exists():
        fail("duration.png was not drawn")


def timestep_keeps_durations(p):
    """A point that sets run.dt keeps the scale's physical durations: at SCALE=smoke (4000
    steps of 1e-6 s, a frame every 500), dt = 2e-6 and 5e-6 s run 2000 and 800 steps with a
    frame every 250 and 100; the ensemble plot is drawn; a dt that does not divide the scale's
    intervals is refused by name."""
    p.make("timestep")
    runs = {}
    for f in (p.data / "results" / "timestep").glob("*.json"):
        r = json.loads(f.read_text())
        scene = (p.data / "runs" / r["scene_hash"] / "scene.toml").read_text()
        runs[r["state"]["run.dt"]] = (r["run"]["steps"], "snapshot_every = " +
                                      scene.split("snapshot_every = ")[1].split()[0])
    expect_equal("steps and frame interval per dt", runs,
                 {2e-6: (2000, "snapshot_every = 250"), 5e-6: (800, "snapshot_every = 100")})
    if not (p.figs / "timestep.png").exists():
        fail("timestep.png was not drawn")
    sweep = p.paper / "timestep" / "sweep.toml"
    text = sweep.read_text().replace('"run.dt" = [1e-6, 2e-6, 5e-6]', '"run.dt" = [3e-6]')
    text = text.replace('"run.dt" = [2e-6, 5e-6]', '"run.dt" = [3e-6]')
    text = "\n".join(line for line in text.splitlines()
                     if not line.startswith(('[[points]]', '"run.dt" = ', '"run.seed" = '))
                     or line.startswith('"run.dt" = [') or line.startswith('"run.seed" = ['))
    sweep.write_text(text + "\n")
    out = p.make("timestep", expect=2)
    if "run.dt = 3e-06 makes run.steps 4000" not in out:
        fail("a time step that does not divide the scale's steps was not refused by name")


def growth_from_given_states(p):
    """A sweep whose template axis names starting states (paper/growth/): at SCALE=smoke each
    start runs at dt = 2e-6 and 5e-6 s in the start's own box (16 x 10 d, not the scale's),
    for the scale's duration (2000 and 800 steps), and the paired plot is drawn; a template
    naming no file is refused by name."""
    p.make("growth")
    runs = {}
    for f in (p.data / "results" / "growth").glob("*.json"):
        r = json.loads(f.read_text())
        runs[(r["state"]["template"], r["state"]["run.dt"])] = (r["run"]["steps"],
                                                                 r["summary"]["box_d"][:2])
    expect_equal("steps and box per start and dt", runs,
                 {("starts/smoke.toml", 2e-6): (2000, [16.0, 10.0]),
                  ("starts/smoke.toml", 5e-6): (800, [16.0, 10.0])})
    if not (p.figs / "growth.png").exists():
        fail("growth.png was not drawn")
    # `make progress` on a run of a given state cut off part-way (its folder without done.json).
    run = next(r for r in (p.data / "runs").iterdir() if (r / "done.json").exists())
    cut = p.data / "runs" / "0123456789abcdef"
    shutil.copytree(run, cut)
    (cut / "done.json").unlink()
    out = p.make("progress")
    if "0123456789abcdef" not in out or "given state of 1131 particles" not in out:
        fail("make progress does not list the cut-off run of a given state")
    shutil.rmtree(cut)
    sweep = p.paper / "growth" / "sweep.toml"
    sweep.write_text(sweep.read_text().replace('template = ["starts/smoke.toml"]',
                                               'template = ["starts/gone.toml"]').replace(
        '"starts/smoke.toml"]', '"starts/smoke.toml", "starts/gone.toml"]', 1))
    out = p.make("growth", expect=2)
    if "template = 'starts/gone.toml': no file" not in out:
        fail("a template naming no file was not refused by name")


def shared_results_adopted(p):
    """A fresh clone has the committed results but not the runs: a figure that shares state
    points with another's committed results adopts them without a run (Fig. 6's eps = 0.9
    points at A = 0.40 and 0.50 d are Fig. 3's), under its own figure and state."""
    p.make(FIGURE)
    shutil.rmtree(p.data / "runs")
    out = p.make("estimate", "fig6")
    if "fig6:   4 state points" not in out or "to run 2," not in out:
        fail("make estimate fig6 did not count 4 points, 2 of them left to run")
    n = len(p.events())
    out = p.make("fig6")
    if "4 results to make, 2 simulations to run" not in out:
        fail("fig6 did not plan 2 runs and 2 adopted results")
    expect_equal("events of fig6", p.kinds(n), {"run": 2, "analyze": 2, "plot": 1})
    adopted = 0
    for r in sorted((p.data / "results" / "fig6").glob("*.json")):
        res = json.loads(r.read_text())
        expect_equal(f"{r.name}: figure", res["figure"], "fig6")
        if "contact.restitution" not in res["state"]:
            fail(f"{r.name}: the state {res['state']} lacks fig6's axis")
        if "adopted_from" in res:
            adopted += 1
            own = json.loads((p.data / "results" / FIGURE / r.name).read_text())
            expect_equal(f"{r.name}: summary", res["summary"], own["summary"])
            expect_equal(f"{r.name}: run", res["run"], own["run"])
    expect_equal("adopted results", adopted, 2)
    out = p.make("fig6")
    if "0 results to make, 0 simulations to run" not in out:
        fail("a second make of fig6 found results to make")


def reanalyse_kept_runs(p):
    """REANALYSE=1 analyses again every run kept in DATA/runs and remakes its result, without
    simulating; a result whose run is not here is left as it is, and a plain make after it
    does nothing."""
    p.make(FIGURE)
    results = sorted((p.data / "results" / FIGURE).glob("*.json"))
    lost, kept = results[0], results[1:]
    shutil.rmtree(p.data / "runs" / lost.stem)
    lost_bytes = lost.read_bytes()
    tampered = json.loads(kept[0].read_text())
    truth = tampered["summary"]["phase"]
    tampered["summary"]["phase"] = "made with another analysis"
    kept[0].write_text(json.dumps(tampered))
    n = len(p.events())
    out = p.make(FIGURE, "REANALYSE=1")
    if f"{len(results)} state points, {len(kept)} results to make, 0 simulations to run" not in out:
        fail("REANALYSE did not plan to remake the kept runs' results only")
    if f"REANALYSE: {len(kept)} runs kept here" not in out:
        fail("REANALYSE did not say how many runs it analyses again")
    expect_equal("events of REANALYSE", p.kinds(n), {"run": 0, "analyze": len(kept), "plot": 1})
    expect_equal("the remade result's phase", json.loads(kept[0].read_text())["summary"]["phase"],
                 truth)
    expect_equal("the result whose run is gone", lost.read_bytes(), lost_bytes)
    out = p.make(FIGURE)
    if "0 results to make, 0 simulations to run" not in out:
        fail("a plain make after REANALYSE found results to make")


def committed_results_current(p):
    """The committed results are those of today's sweeps: a change to the paper's scene, to a
    figure's [fixed] values or to a scale that moved a committed state point's hash would make
    it run again (quick and smoke: every figure; long: Figs. 2-7 and the searches). A key both
    fixed and swept is refused by name."""
    shutil.copytree(p.repo / "data" / "results", p.data / "results")
    main = [sys.executable, str(p.repo / "paper" / "pipeline" / "main.py"), "--paper",
            str(p.paper), "--data", str(p.data), "--figures", str(p.figs), "--pipe",
            str(p.tmp / "pipe"), "--vdwgran", p.vdwgran, "--launch", "", "--threads", "1"]
    figures = [f"fig{n}" for n in range(1, 8)]
    for scale, targets in (("quick", figures), ("smoke", figures),
                           ("long", ["search", "growth", "timestep", "width", "duration",
                                     *figures[1:]])):
        proc = subprocess.run(main + ["generate", "--scale", scale, "--hshift", "", "-o",
                                      str(p.tmp / "pipe" / "all.mk"), *targets],
                              capture_output=True, text=True)
        print(proc.stdout + proc.stderr)
        if proc.returncode != 0 or " 0 results to make, 0 simulations to run" not in proc.stdout:
            fail(f"SCALE={scale} {' '.join(targets)}: the committed results are not current")
    sweep = p.paper / "fig4" / "sweep.toml"
    sweep.write_text(sweep.read_text().replace(
        '[fixed]\n', '[fixed]\n"drive.amplitude_d" = 0.5\n', 1))
    out = p.make("fig4", expect=2)
    if "drive.amplitude_d is both fixed and an axis" not in out:
        fail("a key both fixed and swept was not refused by name")


CASES = {f.__name__: f for f in (smoke_from_nothing, second_make_does_nothing,
                                 touch_plot_replots_only, one_new_sweep_value_one_run,
                                 hshift_grid_and_scale_dt, reproduction_checks,
                                 reproduction_tables, event_log,
                                 check_fails_on_altered_reference, resume_cut_off_run,
                                 search_listed_points, scale_points_beside_grid,
                                 named_figures_one_graph, width_sets_the_box,
                                 duration_runs_longer,
                                 committed_results_current,
                                 timestep_keeps_durations, growth_from_given_states,
                                 shared_results_adopted, reanalyse_kept_runs)}
NEEDS_PAPER_COPY = {"touch_plot_replots_only", "one_new_sweep_value_one_run",
                    "hshift_grid_and_scale_dt", "resume_cut_off_run", "search_listed_points",
                    "scale_points_beside_grid",
                    "committed_results_current", "timestep_keeps_durations",
                    "growth_from_given_states"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=sorted(CASES))
    ap.add_argument("--repo", required=True)
    ap.add_argument("--vdwgran", required=True)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix=f"vdwgran-{a.case}-") as tmp:
        CASES[a.case](Pipeline(a.repo, a.vdwgran, tmp, a.case in NEEDS_PAPER_COPY))
    print(f"PASS: {a.case}")


if __name__ == "__main__":
    main()

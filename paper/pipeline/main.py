"""The figure pipeline's one entry point; paper/pipeline.mk calls it, and so do the rules it
generates. `main.py --help` lists the steps."""
import argparse
import shlex
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from common import read_json  # noqa: E402
import check  # noqa: E402
import eventlog  # noqa: E402
import generate  # noqa: E402
import steps  # noqa: E402
import sweep  # noqa: E402


def parser():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--paper", default="paper", help="folder of the figure definitions")
    ap.add_argument("--data", default="data", help="runs, results and the event log")
    ap.add_argument("--figures", dest="figures_dir", default="paper/figures",
                    help="where the figures go")
    ap.add_argument("--pipe", default="build/pipeline", help="generated rules and stamps")
    ap.add_argument("--vdwgran", default="build/vdwgran")
    ap.add_argument("--launch", default="", help="prefix for every simulation command")
    ap.add_argument("--threads", type=int, default=1, help="threads per simulation")
    sub = ap.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate", help="write the make rules for figures at a scale")
    g.add_argument("figures", nargs="+", choices=sweep.TARGETS)
    g.add_argument("--scale", default="quick", choices=sweep.SCALES)
    g.add_argument("--hshift", default="", help='H_shift readings, e.g. "energy 3.125e5"')
    g.add_argument("--rerun", action="store_true", help="recompute every state point")
    g.add_argument("--reanalyse", action="store_true",
                   help="analyse every run kept here again and remake its result")
    g.add_argument("-o", "--output", required=True)
    r = sub.add_parser("run", help="simulate one state point")
    r.add_argument("point")
    r.add_argument("--force", action="store_true", help="even if another make just did")
    for name, text in [("analyze", "analyse it"), ("collect", "write its committed result")]:
        sub.add_parser(name, help=text).add_argument("point")
    ad = sub.add_parser("adopt", help="its result from another figure's, same run")
    ad.add_argument("point")
    ad.add_argument("source")
    sub.add_parser("plot", help="draw a figure from its spec").add_argument("spec")
    c = sub.add_parser("check", help="rerun the smoke points, compare with the references")
    c.add_argument("--jobs", type=int, default=2)
    e = sub.add_parser("estimate", help="simulation cost of each figure at a scale")
    e.add_argument("--scale", default="paper", choices=sweep.SCALES)
    e.add_argument("--ns", type=float, default=0.0,
                   help="ns per particle-step (default: the median of this data's run events)")
    # (no choices=: argparse rejects an empty list against choices with nargs="*")
    e.add_argument("figures", nargs="*", help="fig1 .. fig7; default: all")
    sub.add_parser("progress", help="the runs under way or cut off: step, pace, ETA")
    lg = sub.add_parser("log", help="print the event log")
    lg.add_argument("--last", type=int, default=0, help="only the last N events")
    return ap


def pipeline_command(a):
    """The command line the generated rules call back with: the same folders and options."""
    words = [sys.executable, str(Path(__file__)), "--paper", a.paper, "--data", a.data,
             "--figures", a.figures_dir, "--pipe", a.pipe, "--vdwgran", a.vdwgran,
             "--launch", a.launch, "--threads", str(a.threads)]
    return " ".join(shlex.quote(str(w)) for w in words).replace("$", "$$")


def main():
    a = parser().parse_args()
    try:
        if a.command == "generate":
            a.pipeline_command = pipeline_command(a)
            generate.generate(a)
        elif a.command == "run":
            steps.simulate(read_json(a.point), a.data, a.vdwgran, a.launch, a.threads, a.force)
        elif a.command == "analyze":
            steps.analyze(read_json(a.point), a.data, a.vdwgran)
        elif a.command == "collect":
            steps.collect(read_json(a.point), a.data)
        elif a.command == "adopt":
            steps.adopt(read_json(a.point), a.source, a.data)
        elif a.command == "plot":
            steps.plot(a.spec, a.data)
        elif a.command == "check":
            return check.check(a)
        elif a.command == "estimate":
            eventlog.estimate(a)
        elif a.command == "progress":
            eventlog.progress(Path(a.data) / "runs", Path(a.pipe))
        elif a.command == "log":
            eventlog.show(Path(a.data) / "events.jsonl", a.last)
    except sweep.SweepError as e:
        sys.exit(f"pipeline: {e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

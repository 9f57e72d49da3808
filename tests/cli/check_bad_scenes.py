#!/usr/bin/env python3
"""Every scene of the malformed corpus is refused with exit 2 and a message naming the key.

usage: check_bad_scenes.py VDWGRAN CORPUS_DIR SCRATCH_DIR
Each CORPUS_DIR/*.toml starts with '# expect: TEXT' (what the message must contain) and may
have '# set: KEY=VALUE' lines (passed as --set) and '# run-only' (a check only `run` makes). Both `run` and `info` must refuse it, without
a crash, a sanitizer report or an internal error, and `run` must leave no run directory files.
"""
import pathlib
import shutil
import subprocess
import sys


def main():
    vdwgran, corpus, scratch = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    shutil.rmtree(scratch, ignore_errors=True)
    failures, n = [], 0
    for scene in sorted(corpus.glob("*.toml")):
        lines = scene.read_bytes().decode("utf-8", "replace").splitlines()
        expect = lines[0].removeprefix("# expect: ").strip()
        sets = [a for l in lines if l.startswith("# set: ") for a in ("--set", l.removeprefix("# set: ").strip())]
        out = scratch / scene.stem
        commands = [["run", str(scene), "-o", str(out), "-q"] + sets, ["info", str(scene)] + sets]
        if any(l.startswith("# run-only") for l in lines):
            commands.pop()
        for cmd in commands:
            n += 1
            p = subprocess.run([vdwgran] + cmd, capture_output=True, text=True, errors="replace", timeout=60)
            err = p.stderr
            problems = []
            if p.returncode != 2:
                problems.append(f"exit {p.returncode}, expected 2")
            if expect not in err:
                problems.append(f"message lacks '{expect}'")
            if "internal error" in err or "Sanitizer" in err or "runtime error" in err:
                problems.append("internal error or sanitizer report")
            if cmd[0] == "run" and any((out / f).exists() for f in ("checkpoint.h5", "traj.h5", "events.jsonl")):
                problems.append("left run files behind")
            if problems:
                failures.append(f"{scene.name} ({cmd[0]}): {'; '.join(problems)}\n    stderr: {err.strip()[:400]}")
    print(f"{n} refusals checked over {len(list(corpus.glob('*.toml')))} scenes")
    for f in failures:
        print("FAIL", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

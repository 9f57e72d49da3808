#!/usr/bin/env python3
"""The second round of bad input (issue 19), one class of failure per call.

usage: check_second_round.py VDWGRAN SCRATCH_DIR CLASS
CLASS: overwrite (nothing overwritten: analyze's outputs, an edited scene.toml on --resume),
write_failure (a file cannot be written: exit 2 with the reason, no half files, the old
outputs kept, --resume afterwards bit-identical), crash_hang (no crash or hang: threads that
cannot start, OMP_NUM_THREADS, a sparse gas in a big box), wrong_answers (a directory as the
scene, a --set with a line break), exit_codes (exit 2 naming the key or option: too many
particles, too little memory, -o into a file or a read-only place, info /dev/zero), messages
(coincident particles, a 5 MB key). The crafted HDF5 inputs are in tests/h5/bad.
"""
import hashlib
import os
import pathlib
import resource
import shutil
import signal
import subprocess
import sys
import time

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
checkpoint_every = 150
"""

# Above kParallelMin (1024 particles): the loops run on a team of threads.
THREADED = """[particles]
count = 1500
[box]
size_d = [20.0, 20.0, 10.0]
[run]
steps = 20
thermo_every = 10
snapshot_every = 10
checkpoint_every = 20
"""

failures = []


def digest(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def limits(address_space=None, file_size=None):
    def apply():
        if address_space:
            # 8 MB thread stacks (glibc takes ulimit -s), whatever the caller's stack limit.
            hard = resource.getrlimit(resource.RLIMIT_STACK)[1]
            stack = 8 << 20 if hard == resource.RLIM_INFINITY else min(8 << 20, hard)
            resource.setrlimit(resource.RLIMIT_STACK, (stack, hard))
            resource.setrlimit(resource.RLIMIT_AS, (address_space, address_space))
        if file_size:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))
    return apply


def call(vdwgran, args, rc, *fragments, timeout=120, env=None, preexec=None, max_seconds=None):
    start = time.monotonic()
    try:
        p = subprocess.run([vdwgran] + args, capture_output=True, text=True, errors="replace", timeout=timeout,
                           env=env, preexec_fn=preexec)
    except subprocess.TimeoutExpired:
        failures.append(f"{' '.join(args)[:200]}: no answer within {timeout} s (a hang)")
        return ""
    seconds = time.monotonic() - start
    text = p.stdout + p.stderr
    where = ' '.join(args)[:200]
    if p.returncode != rc:
        failures.append(f"{where}: exit {p.returncode}, expected {rc}: {text.strip()[:400]}")
    for f in fragments:
        if f not in text:
            failures.append(f"{where}: output lacks '{f}': {text.strip()[:400]}")
    if "internal error" in text:
        failures.append(f"{where}: internal error: {text.strip()[:400]}")
    if max_seconds and seconds > max_seconds:
        failures.append(f"{where}: took {seconds:.1f} s (at most {max_seconds})")
    return text


def small_run(vdwgran, scratch, name="real", scene=SMALL):
    path = scratch / f"{name}.toml"
    path.write_text(scene)
    call(vdwgran, ["run", str(path), "-o", str(scratch / name), "-q"], 0, "state_hash")
    return path, scratch / name


def leftovers(directory):
    return sorted(p.name for p in pathlib.Path(directory).glob("*") if p.suffix in (".part", ".tmp"))


def overwrite(vdwgran, scratch):
    scene, real = small_run(vdwgran, scratch)
    before = {f: digest(real / f) for f in ("traj.h5", "checkpoint.h5", "scene.toml", "events.jsonl")}
    a = ["analyze", str(real), "-q"]
    call(vdwgran, a + ["--summary", str(real / "traj.h5")], 2, "--summary", "would overwrite the input")
    call(vdwgran, a + ["-o", str(real / "checkpoint.h5")], 2, "checkpoint.h5", "not an analysis.h5")
    call(vdwgran, a + ["--summary", str(real / "scene.toml")], 2, "scene.toml", "not a summary.json")
    call(vdwgran, a + ["-o", str(real / "events.jsonl")], 2, "events.jsonl")
    call(vdwgran, a + ["-o", str(scratch / "x.h5"), "--summary", str(scratch / "x.h5")], 2, "two different files")
    for f, h in before.items():
        if digest(real / f) != h:
            failures.append(f"analyze changed {f}")
    if (scratch / "x.h5").exists():
        failures.append("x.h5 was written")
    call(vdwgran, a, 0)
    call(vdwgran, a + ["--frames", "0:"], 0)  # its own outputs may be replaced

    # --resume with an edited scene.toml: refused, the edit left as it is; a deleted one is
    # written again.
    edited = (real / "scene.toml").read_text().replace("restitution = 0.9", "restitution = 0.5")
    (real / "scene.toml").write_text(edited)
    call(vdwgran, ["run", str(scene), "-o", str(real), "-q", "--resume"], 2, "scene.toml",
         "contact.restitution", "not the scene of this run")
    if (real / "scene.toml").read_text() != edited:
        failures.append("--resume rewrote the edited scene.toml")
    (real / "scene.toml").unlink()
    call(vdwgran, ["run", str(scene), "-o", str(real), "-q", "--resume"], 0, "already complete")
    if not (real / "scene.toml").exists() or digest(real / "scene.toml") != before["scene.toml"]:
        failures.append("--resume did not write scene.toml again as it was")


# Long enough for traj.h5 (1.2 MB empty: chunked observables) to grow past 2.5 MB, with
# checkpoints before that.
LONG = SMALL.replace("count = 200", "count = 400").replace("steps = 300", "steps = 20000") \
    .replace("snapshot_every = 100", "snapshot_every = 200").replace("checkpoint_every = 150", "checkpoint_every = 2000")


def check_cut_run(vdwgran, scene, cut, whole, reason, preexec=None, make_room=None):
    call(vdwgran, ["run", str(scene), "-o", str(cut), "-q"], 2, reason, "last checkpoint is step", "--resume",
         preexec=preexec)
    if leftovers(cut):
        failures.append(f"a failed write left {leftovers(cut)}")
    events = (cut / "events.jsonl").read_text() if (cut / "events.jsonl").exists() else ""
    if '"event":"error"' not in events:
        failures.append(f"no error event in {cut}/events.jsonl after a failed write")
    if make_room:
        make_room()
    resumed = call(vdwgran, ["run", str(scene), "-o", str(cut), "-q", "--resume"], 0, "state_hash")
    if whole.split()[:2] != resumed.split()[:2]:
        failures.append(f"--resume after a failed write is not bit-identical: {whole.split()[:2]} {resumed.split()[:2]}")


def write_failure(vdwgran, scratch):
    scene = scratch / "long.toml"
    scene.write_text(LONG)
    whole = call(vdwgran, ["run", str(scene), "-o", str(scratch / "whole"), "-q"], 0, "state_hash")
    # A file may grow to 2.5 MB only (ulimit -f): traj.h5.part outgrows it half way (EFBIG).
    check_cut_run(vdwgran, scene, scratch / "cut", whole, "File too large", preexec=limits(file_size=2_500_000))

    # analyze: a failed write keeps the old analysis.h5 and summary.json, both.
    a = ["analyze", str(scratch / "whole"), "-q"]
    call(vdwgran, a, 0)
    h5, js = scratch / "whole" / "analysis.h5", scratch / "whole" / "summary.json"
    old = (digest(h5), digest(js))
    small, big = sorted([h5.stat().st_size, js.stat().st_size])
    call(vdwgran, a + ["--frames", "0:"], 2, "cannot write", "File too large",
         preexec=limits(file_size=(small + big) // 2))
    if (digest(h5), digest(js)) != old:
        failures.append("a failed analyze replaced analysis.h5 or summary.json")
    if leftovers(scratch / "whole"):
        failures.append(f"a failed analyze left {leftovers(scratch / 'whole')}")
    disk_full(vdwgran, scratch, scene, whole)


# The real thing where this process may mount a small tmpfs (root); skipped, saying so, elsewhere.
def disk_full(vdwgran, scratch, scene, whole):
    small = scratch / "small_disk"
    small.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(small)],
                                           capture_output=True).returncode != 0:
        print("disk_full: skipped (cannot mount a tmpfs here); the ulimit -f cases above cover the write failures")
        return
    try:
        check_cut_run(vdwgran, scene, small / "r", whole, "No space left on device",
                      make_room=lambda: subprocess.run(["mount", "-o", "remount,size=64m", str(small)], check=True))
        # Full to the last 40 kB: analyze cannot write its outputs.
        free = os.statvfs(small).f_bavail * os.statvfs(small).f_frsize
        (small / "filler").write_bytes(b"\0" * max(0, free - 40_000))
        call(vdwgran, ["analyze", str(scratch / "whole"), "-o", str(small / "a"), "-q"], 2, "No space left on device")
        if leftovers(small / "a"):
            failures.append(f"analyze on a full disk left {leftovers(small / 'a')}")
        print("disk_full: checked on a tmpfs")
    finally:
        subprocess.run(["umount", str(small)])


def crash_hang(vdwgran, scratch):
    path = scratch / "threaded.toml"
    path.write_text(THREADED)
    # 400 threads' stacks (8 MB each) do not fit in 2 GB of address space.
    call(vdwgran, ["run", str(path), "-o", str(scratch / "t"), "-q", "--threads", "400"], 2, "threads",
         timeout=60, preexec=limits(address_space=2_000_000_000))
    env = dict(os.environ, OMP_NUM_THREADS="100000")
    call(vdwgran, ["run", str(path), "-o", str(scratch / "omp"), "-q"], 2, "OMP_NUM_THREADS", env=env)

    # Analysis cost follows N, not the box: 1000 particles in a periodic 250^3 d box, and 100
    # with one of them at z = 5000 d in a 1100 x 1100 d slab.
    rng = numpy.random.default_rng(19)
    for name, edges, points, boundary in [
            ("sparse", [250.0] * 3, rng.uniform(0, 250, (1000, 3)), [b"periodic"] * 3),
            ("far", [1100.0, 1100.0, 18.5],
             numpy.vstack([rng.uniform([0, 0, 1], [1100, 1100, 17.5], (99, 3)), [[5.0, 5.0, 5000.0]]]),
             [b"periodic", b"periodic", b"none"])]:
        traj = scratch / f"{name}.h5"
        with h5py.File(traj, "w") as f:
            f.create_group("h5md").attrs["version"] = numpy.array([1, 1], dtype="i4")
            box = f.create_group("particles/all/box")
            box.attrs["dimension"] = 3
            box.attrs["boundary"] = numpy.array(boundary, dtype="S8")
            box["edges"] = numpy.array(edges)
            pos = f.create_group("particles/all/position")
            pos["value"] = points[None, :, :]
            pos["step"] = numpy.array([0], dtype="i8")
            pos["time"] = numpy.array([0.0])
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        call(vdwgran, ["analyze", str(traj), "--diameter", "1", "-q", "-o", str(scratch / name)], 0,
             timeout=60, max_seconds=10)
        rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        if rss > max(before, 400_000):  # kB
            failures.append(f"analyze of {name}.h5 used {rss // 1000} MB")


def wrong_answers(vdwgran, scratch):
    (scratch / "d.toml").mkdir()
    call(vdwgran, ["run", str(scratch / "d.toml"), "-o", str(scratch / "x"), "-q"], 2, "d.toml", "a directory")
    call(vdwgran, ["info", str(scratch / "d.toml")], 2, "a directory")
    if (scratch / "x").exists() and any((scratch / "x").iterdir()):
        failures.append("a directory as the scene left run files")
    scene = scratch / "small.toml"
    scene.write_text(SMALL)
    call(vdwgran, ["info", str(scene), "--set", "run.steps=10\nrun.seed = 5"], 2, "--set", "line break")
    call(vdwgran, ["info", str(scene), "--set", "drive.amplitude_d=0.2\n"], 2, "line break")


def exit_codes(vdwgran, scratch):
    scene = scratch / "small.toml"
    scene.write_text(SMALL)
    call(vdwgran, ["info", str(scene), "--set", "box.size_d=[1e6,1e6,18.5]"], 2, "box.size_d", "neighbour cells")
    huge = scratch / "huge.toml"
    huge.write_text("[particles]\nfilling_fraction = 0.2\n[box]\nsize_d = [1e6, 1e6, 18.5]\n")
    call(vdwgran, ["info", str(huge)], 2, "particles.filling_fraction", "at most")
    many = scratch / "many.toml"
    many.write_text("[particles]\ncount = 100000000\n[box]\nsize_d = [1000.0, 1000.0, 160.0]\n[run]\nsteps = 1\n")
    call(vdwgran, ["run", str(many), "-o", str(scratch / "many"), "-q"], 2, "particles.count", "bytes of memory",
         preexec=limits(address_space=4_000_000_000), max_seconds=20)
    _, real = small_run(vdwgran, scratch)
    events = digest(real / "events.jsonl")
    call(vdwgran, ["run", str(scene), "-o", str(real / "events.jsonl"), "-q"], 2, "-o", "events.jsonl")
    if digest(real / "events.jsonl") != events:
        failures.append("run -o real/events.jsonl changed it")
    call(vdwgran, ["run", str(scene), "-o", "/proc/vdwgran-run", "-q"], 2, "-o", "/proc/vdwgran-run")
    call(vdwgran, ["analyze", str(real), "-o", "/proc/vdwgran-analysis", "-q"], 2, "-o", "/proc/vdwgran-analysis")
    call(vdwgran, ["info", "/dev/zero"], 2, "/dev/zero", "not a regular file", timeout=20)


def messages(vdwgran, scratch):
    twin = scratch / "twin.toml"
    twin.write_text('[box]\nsize_d = [10.0, 10.0, 18.5]\n[init]\nmode = "explicit"\n'
                    'positions_d = [[5.0, 5.0, 9.0], [2.0, 2.0, 4.0], [5.0, 5.0, 9.0]]\n[run]\nsteps = 10\n')
    text = call(vdwgran, ["run", str(twin), "-o", str(scratch / "twin"), "-q"], 2, "init.positions_d[2]",
                "init.positions_d[0]", "apart")
    if "nan" in text or "run.dt" in text:
        failures.append(f"coincident particles still reported as a time step problem: {text[:300]}")
    key = scratch / "key.toml"
    key.write_text("[run]\n" + "k" * 5_000_000 + " = 1\n")
    text = call(vdwgran, ["info", str(key)], 2, "unknown key run.kkkk", "bytes")
    if len(text) > 2000:
        failures.append(f"a 5 MB key gave a message of {len(text)} bytes")


def main():
    vdwgran, scratch, which = sys.argv[1], pathlib.Path(sys.argv[2]), sys.argv[3]
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    globals()[which](vdwgran, scratch)
    for f in failures:
        print("FAIL", f)
    print(f"{which}: {'FAILED' if failures else 'ok'}")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

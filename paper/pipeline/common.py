"""Small shared pieces of the figure pipeline: file I/O, provenance, the event log."""
import fcntl
import hashlib
import json
import os
import socket
import subprocess
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def read_json(path):
    with open(path) as f:
        return json.load(f)


def dumps(obj):
    return json.dumps(obj, indent=1, sort_keys=True) + "\n"


def write_atomic(path, text):
    """Write to a temporary name and rename, so a killed step never leaves a half file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_if_changed(path, text):
    """Write only when the content differs, so make sees a new time stamp only on a change."""
    path = Path(path)
    if path.exists() and path.read_text() == text:
        return False
    write_atomic(path, text)
    return True


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def git_state():
    """(commit, dirty) of the checkout the pipeline runs from; dirty ignores untracked files."""
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], check=True,
                                capture_output=True, text=True).stdout.strip()
        status = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain",
                                 "--untracked-files=no"], check=True, capture_output=True,
                                text=True).stdout
        return commit, bool(status.strip())
    except (OSError, subprocess.CalledProcessError):
        return None, None


def utc_now():
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def append_event(data_dir, kind, what, inputs, outputs, seconds, **extra):
    """Append one JSON line to DATA/events.jsonl (locked: make -j runs steps side by side)."""
    commit, dirty = git_state()
    event = {"time": utc_now(), "kind": kind, "what": what, "inputs": inputs,
             "outputs": outputs, "git_commit": commit, "dirty": dirty,
             "seconds": round(seconds, 3), "host": socket.gethostname()}
    event.update(extra)
    path = Path(data_dir) / "events.jsonl"
    path.parent.mkdir(parents=True, exist_ok=True)
    line = json.dumps(event, sort_keys=True) + "\n"
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        f.write(line)
        f.flush()
        fcntl.flock(f, fcntl.LOCK_UN)
    return event

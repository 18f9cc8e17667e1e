"""DIR's files: runs.jsonl (one record per finished run), campaign.json (the spec it was started with), the lock.

runs.jsonl is the campaign's only state: a run is done exactly when its line is complete in the file. Each line
goes out in one ``write`` on an O_APPEND descriptor and is fsynced before the next run is counted, so a kill at any
moment leaves at most a partial last line, which :func:`repair` cuts off before a resume (that run then runs again).
"""
from __future__ import annotations

import datetime as _dt
import fcntl
import json
import math
import os
from pathlib import Path
from typing import Any, Iterator

RUNS = "runs.jsonl"
CAMPAIGN = "campaign.json"
LOCK = ".lock"
#: Metrics that differ between two runs of the same task (timing, the temporary config path).
VOLATILE_METRICS = ("wall_time", "config")


def _jsonable(x: Any) -> Any:
    # Keep non-finite numbers (an error of inf is information) the way Python's json writes and reads them.
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if hasattr(x, "item") and callable(x.item):  # numpy scalars
        return x.item()
    return x


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def append(path: Path, record: dict[str, Any]) -> None:
    """Appends one record as one line, in one write, and flushes it to disk."""
    data = (json.dumps(_jsonable(record), sort_keys=False) + "\n").encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        view = memoryview(data)
        while view:  # a regular file takes it in one write; the loop is for the pathological short write
            n = os.write(fd, view)
            view = view[n:]
        os.fsync(fd)
    finally:
        os.close(fd)


def repair(path: Path) -> bool:
    """Cuts a partial last line (a kill during a write); True when something was cut."""
    if not path.is_file() or path.stat().st_size == 0:
        return False
    data = path.read_bytes()
    if data.endswith(b"\n"):
        return False
    with open(path, "rb+") as f:
        f.truncate(data.rfind(b"\n") + 1)
        f.flush()
        os.fsync(f.fileno())
    return True


def read_runs(path: Path) -> list[dict[str, Any]]:
    """Every record of runs.jsonl, in file order. A partial last line is skipped (its run is not done); a bad line
    elsewhere is an error naming its line number."""
    if not path.is_file():
        return []
    lines = path.read_bytes().split(b"\n")
    out = []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            if i == len(lines) - 1:  # no newline after it: cut short by a kill
                continue
            raise ValueError(f"{path}:{i + 1}: not a JSON record (the file was edited or corrupted)") from None
    return out


def done_ids(records: list[dict[str, Any]]) -> set[str]:
    return {r["run_id"] for r in records}


def write_json(path: Path, data: Any) -> None:
    """Writes a JSON file atomically (a temporary file renamed over it)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(_jsonable(data), indent=2) + "\n")
    os.replace(tmp, path)


def read_campaign(out: Path) -> dict[str, Any]:
    path = Path(out) / CAMPAIGN
    if not path.is_file():
        raise FileNotFoundError(f"{out} is not a campaign folder: {CAMPAIGN} not found")
    return json.loads(path.read_text())


class Lock:
    """An exclusive lock on DIR (released by the OS when the process dies, SIGKILL included)."""

    def __init__(self, out: Path):
        self.path = Path(out) / LOCK
        self.fd: int | None = None

    def __enter__(self) -> "Lock":
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = os.read(self.fd, 64).decode(errors="replace").strip()
            os.close(self.fd)
            raise ValueError(f"{self.path.parent} is in use by another campaign (pid {other or '?'}); wait for it "
                             "or use another --out") from None
        os.ftruncate(self.fd, 0)
        os.write(self.fd, str(os.getpid()).encode())
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


def iter_numeric(metrics: dict[str, Any] | None) -> Iterator[tuple[str, float]]:
    """The scalar numeric metrics of a summary (booleans, tables and lists left out)."""
    for k, v in (metrics or {}).items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            yield k, float(v)
        elif v is None:
            yield k, math.nan

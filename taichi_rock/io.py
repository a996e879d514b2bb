"""Results folder I/O: summary.json and curves.csv, written atomically (temp file + rename)."""
from __future__ import annotations

import csv
import io
import json
import os
import pathlib
import tempfile

import numpy as np


def atomic_write(path, write, binary: bool = False) -> None:
    """Call ``write(file)`` on a temporary file next to ``path``, fsync it, then rename it
    over ``path``: readers see the old file or the complete new one, never a torn one."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb" if binary else "w") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str) -> None:
    atomic_write(path, lambda fh: fh.write(text))


def _jsonable(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (set, tuple)):
        return list(o)
    if isinstance(o, pathlib.Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o)}")


def write_json(path, data: dict) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, default=_jsonable, sort_keys=False) + "\n")


def write_curves(path, columns: dict) -> None:
    """Write equal-length columns {name: sequence} as CSV."""
    names = list(columns)
    n = len(columns[names[0]]) if names else 0
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(names)
    for k in range(n):
        w.writerow([repr(float(columns[c][k])) if isinstance(columns[c][k], (float, np.floating)) else columns[c][k]
                    for c in names])
    atomic_write_text(path, buf.getvalue())


def read_curves(path) -> dict:
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no curves file at {path}; is this a taichi-rock results folder?")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path} is empty (an interrupted run?)")
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[i]) for r in body]) for i, h in enumerate(head)}


def read_summary(folder) -> dict:
    p = pathlib.Path(folder) / "summary.json"
    if not p.exists():
        raise FileNotFoundError(f"{folder} has no summary.json: not a finished taichi-rock results folder")
    with open(p) as fh:
        return json.load(fh)

"""Checkpoints: every Taichi field of the model, solver and creep state, plus the driving
loop's own (JSON-able) state, in one ``.npz`` written atomically (temporary file + rename).

Restoring writes the arrays back into freshly built objects of the same specimen (same
rock, seed and resolution give the same assembly), so a resumed run continues from the
exact bits it stopped at: on the CPU the result is identical to an uninterrupted run.
"""
import json
import pathlib

import numpy as np
from taichi.lang.field import Field

from . import io
from .params import ParameterError
from .storage import live_shape


def fields_of(obj) -> dict:
    """The Taichi fields held as attributes of ``obj`` (name -> field), in a fixed order."""
    return {k: v for k, v in sorted(vars(obj).items()) if isinstance(v, Field)}


def snapshot(objects: dict) -> dict:
    """In-memory copies of every Taichi field of ``objects`` (prefix -> object)."""
    return {(p, k): f.to_numpy() for p, o in objects.items() for k, f in fields_of(o).items()}


def restore(objects: dict, snap: dict) -> None:
    """Write a ``snapshot`` back into the same objects."""
    for p, o in objects.items():
        for k, f in fields_of(o).items():
            f.from_numpy(snap[(p, k)])


def save(path, objects: dict, state: dict) -> pathlib.Path:
    """Write every field of each object in ``objects`` (prefix -> object) and ``state``."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {f"{p}.{k}": f.to_numpy() for p, o in objects.items() for k, f in fields_of(o).items()}
    arrays["__state__"] = np.frombuffer(json.dumps(state).encode(), dtype=np.uint8)
    io.atomic_write(path, lambda fh: np.savez(fh, **arrays), binary=True)
    return path


# fields a model fixes when it is built and never changes: a checkpoint whose values differ was
# written by a model built otherwise (other options or code), and must not be resumed as this one
BUILD_CONSTANTS = ("model.kn", "model.ks", "model.clen", "model.mass_real")


def load(path, objects: dict, hint: str = "") -> dict:
    """Restore the fields of ``objects`` from ``path``; returns the saved loop state. Refuses
    (ParameterError, nothing restored) a checkpoint whose ``BUILD_CONSTANTS`` differ from the
    rebuilt objects'; ``hint`` is added to that message (which option may explain it)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise ParameterError(f"checkpoint {path} does not exist (nothing to resume)")
    with np.load(path) as z:
        _check_build_constants(path, z, objects, hint)
        for p, o in objects.items():
            for k, f in fields_of(o).items():
                key = f"{p}.{k}"
                if key not in z.files:
                    raise ParameterError(f"checkpoint {path} has no {key}: it was written by another scenario")
                a = z[key]
                shape = live_shape(f)
                if a.shape != shape and a.shape[: len(shape)] != shape:
                    raise ParameterError(f"checkpoint {path}: {key} has shape {a.shape}, the rebuilt model "
                                         f"{shape}; rock, seed, resolution or options differ from the run")
                f.from_numpy(a)
        return json.loads(bytes(z["__state__"]).decode())


def _check_build_constants(path, z, objects, hint):
    for key in BUILD_CONSTANTS:
        p, k = key.split(".")
        if p not in objects or key not in z.files or not isinstance(getattr(objects[p], k, None), Field):
            continue
        now, saved = getattr(objects[p], k).to_numpy(), z[key]
        if saved.shape == now.shape and not np.array_equal(saved, now):
            n = int(np.count_nonzero(saved != now))
            raise ParameterError(f"checkpoint {path}: {key} differs from the rebuilt model's in {n} of {now.size} "
                                 f"values: the run was built with other options or code than this resume"
                                 + (f" ({hint})" if hint else ""))

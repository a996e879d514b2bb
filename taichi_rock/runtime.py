"""Taichi initialisation, done once per process on request (never at import time)."""
from __future__ import annotations

import taichi as ti

_state = {"arch": None, "precision": None}
_on_reset = []  # callbacks run when Taichi is reset (its fields and kernels are then gone)


def on_reset(callback) -> None:
    """Call ``callback()`` whenever ``init`` resets Taichi."""
    _on_reset.append(callback)


def init(arch: str = "cpu", precision: str = "f64", threads: int | None = None) -> None:
    """Initialise Taichi for ``arch`` ('cpu' or 'gpu') and ``precision`` ('f64' or 'f32').

    Calling again with the same settings does nothing; different settings reset Taichi,
    which invalidates every model built before.
    """
    if arch not in ("cpu", "gpu"):
        raise ValueError(f"arch = {arch!r}; valid: 'cpu', 'gpu'")
    if precision not in ("f64", "f32"):
        raise ValueError(f"precision = {precision!r}; valid: 'f64', 'f32'")
    if _state["arch"] == arch and _state["precision"] == precision:
        return
    if _state["arch"] is not None:
        ti.reset()
        for callback in _on_reset:
            callback()
    kw = {}
    if threads:
        kw["cpu_max_num_threads"] = int(threads)
    import contextlib
    import sys
    with contextlib.redirect_stdout(sys.stderr):  # keep Taichi's banner off stdout (JSON outputs)
        _ti_init(arch, precision, kw)
    _state.update(arch=arch, precision=precision)


def _ti_init(arch, precision, kw):
    ti.init(arch=ti.cpu if arch == "cpu" else ti.gpu, default_fp=ti.f64 if precision == "f64" else ti.f32,
            default_ip=ti.i32, random_seed=0, offline_cache=True, log_level=ti.WARN, **kw)


def current() -> dict:
    return dict(_state)


def ensure() -> None:
    if _state["arch"] is None:
        init()

"""Taichi initialisation, done once per process on request (never at import time).

Floating point is IEEE-strict by default (Taichi's ``fast_math=False``): LLVM may then neither
reassociate nor fuse (FMA) floating-point operations, whatever vector width it picks for the host
CPU, so the same seed should give the same numbers on any x86-64 CPU with the same C library (its
sin, exp, pow); not yet checked on a second CPU kind (session 25 had one machine). Taichi's own
default, fast math, lets the compiler reorder sums for the host CPU, and a model's failure
sequence amplifies those round-off differences into another realisation (session 25: the main
job gave 127.7 MPa on an Intel Xeon VM and 124.6 MPa on an AMD EPYC one, both with fast math).
``fast_math=True``, or the environment variable ``TAICHI_ROCK_FAST_MATH=1`` (which sweep workers
inherit), switches it back on: a few per cent faster on large models (``docs/performance.md``),
reproducible on the same CPU model only.

``arch='gpu'`` means CUDA, else Vulkan, probed before Taichi is initialised: Taichi's own ``ti.gpu``
also probes OpenGL, and that probe crashed the process (segmentation fault) on a machine without a
GPU (session 26), where a clear error is wanted. The backend Taichi runs on is read back and kept in
the run's provenance (``backend``, with the GPU's name where ``nvidia-smi`` gives it).
"""
from __future__ import annotations

import os

import taichi as ti

from .params import ParameterError

_state = {"arch": None, "precision": None, "fast_math": None, "backend": None}
_on_reset = []  # callbacks run when Taichi is reset (its fields and kernels are then gone)


def on_reset(callback) -> None:
    """Call ``callback()`` whenever ``init`` resets Taichi."""
    _on_reset.append(callback)


FAST_MATH_ENV = "TAICHI_ROCK_FAST_MATH"


def default_fast_math() -> bool:
    """``True`` where the environment variable ``TAICHI_ROCK_FAST_MATH`` is 1 / true / yes."""
    value = os.environ.get(FAST_MATH_ENV, "").strip().lower()
    if value in ("", "0", "false", "no"):
        return False
    if value in ("1", "true", "yes"):
        return True
    raise ValueError(f"{FAST_MATH_ENV} = {value!r}; valid: 0 / false / no (IEEE-strict, the default) or "
                     "1 / true / yes (fast math)")


def init(arch: str = "cpu", precision: str = "f64", threads: int | None = None,
         fast_math: bool | None = None) -> None:
    """Initialise Taichi for ``arch`` ('cpu' or 'gpu') and ``precision`` ('f64' or 'f32');
    ``fast_math`` None takes ``default_fast_math()``.

    Calling again with the same settings does nothing; different settings reset Taichi,
    which invalidates every model built before.
    """
    if arch not in ("cpu", "gpu"):
        raise ParameterError(f"arch = {arch!r}; valid: 'cpu', 'gpu'")
    if precision not in ("f64", "f32"):
        raise ParameterError(f"precision = {precision!r}; valid: 'f64', 'f32'")
    fast_math = default_fast_math() if fast_math is None else bool(fast_math)
    if _state["arch"] == arch and _state["precision"] == precision and _state["fast_math"] == fast_math:
        return
    if _state["arch"] is not None:
        ti.reset()
        for callback in _on_reset:
            callback()
    kw = {"fast_math": fast_math}
    if threads:
        kw["cpu_max_num_threads"] = int(threads)
    import contextlib
    import sys
    with contextlib.redirect_stdout(sys.stderr):  # keep Taichi's banner off stdout (JSON outputs)
        _ti_init(ti.cpu if arch == "cpu" else gpu_backend(), precision, kw)
    from taichi._lib import core
    from taichi.lang import impl
    cfg = impl.current_cfg()
    # what Taichi compiles with and on, read back (Taichi 1.7.4 lets the argument win over
    # TI_FAST_MATH; the backend is Taichi's name for it: 'x64', 'arm64', 'cuda', 'vulkan')
    _state.update(arch=arch, precision=precision, fast_math=bool(cfg.fast_math), backend=core.arch_name(cfg.arch))


def gpu_backend():
    """The Taichi arch ``arch='gpu'`` runs on: CUDA where a CUDA driver answers, else Vulkan; a
    ``ParameterError`` where neither does (Taichi would fall back to the CPU, or crash probing OpenGL)."""
    from taichi.lang.misc import is_arch_supported
    for candidate in (ti.cuda, ti.vulkan):
        if is_arch_supported(candidate):
            return candidate
    raise ParameterError("arch = 'gpu': this machine has no usable GPU backend (neither a CUDA driver nor a "
                         "Vulkan device answered); valid here: 'cpu'")


def _ti_init(ti_arch, precision, kw):
    ti.init(arch=ti_arch, default_fp=ti.f64 if precision == "f64" else ti.f32,
            default_ip=ti.i32, random_seed=0, offline_cache=True, log_level=ti.WARN, **kw)


def current() -> dict:
    return dict(_state)


def provenance() -> dict:
    """What made a run's numbers besides its inputs: the Taichi settings, the library versions
    and the CPU (a realisation is reproducible bit for bit with all of these the same)."""
    import platform

    import numpy
    import scipy
    import shapely
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    out = {**current(), "taichi": ".".join(map(str, ti.__version__)), "numpy": numpy.__version__,
           "scipy": scipy.__version__, "shapely": shapely.__version__, "python": platform.python_version(),
           "cpu": cpu}
    if _state["backend"] == "cuda":
        out["gpu"] = _nvidia_gpu_name()
    return out


def _nvidia_gpu_name() -> str:
    """The first GPU's name and driver version from ``nvidia-smi`` ('unknown' where it is missing
    or fails)."""
    import subprocess
    try:
        r = subprocess.run(["nvidia-smi", "--query-gpu=name,driver_version", "--format=csv,noheader"],
                           capture_output=True, text=True, timeout=20, check=False)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    lines = r.stdout.strip().splitlines()
    return lines[0].strip() if r.returncode == 0 and lines else "unknown"


def ensure() -> None:
    if _state["arch"] is None:
        init()

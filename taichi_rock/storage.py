"""Pooled Taichi fields of a model, so that a process compiles the step once per model size.

Taichi compiles a kernel for each set of fields it reads, with the loop bounds as constants.
Built with fields of its own, every model compiled every kernel again: 4-6 s of a 6.5-11 s
coarse run (docs/performance.md), and 20 MB of kernels kept per run. Here a model's fields
are allocated at *capacities* (its sizes rounded up to the series 2^(k/3), at most 26 % more
than needed), the kernels read the live sizes from ``counts``, and a storage whose model no
longer exists serves the next model that fits in it (every size within its capacity, with at
most ``REUSE_SPARE`` = 2 times the room a storage made for that model would have), whose
kernels (the step, and Taichi's own copies to and from NumPy) are then already compiled. So
the seeds of one test, and a triaxial test beside a UCS test of the same specimen, share one
storage. A reused storage is zeroed first, so a model computes the same bits on a reused
storage as on a new one.

A pooled field shows NumPy only its live rows: ``to_numpy`` returns them, ``from_numpy`` takes
them (or a full-capacity array) and leaves the rows beyond zero. So the code outside sees the
exact sizes it saw before. A field belongs to its model: it must not be used after the model
is gone.
"""
from __future__ import annotations

import gc
import math
import threading
import weakref

import numpy as np
import taichi as ti

from . import runtime

# index of each live size in ``Store.counts``
NODES, ZONES, CONTACTS, PLATEN_NODES, SEGMENTS, PLATENS = range(6)

# name, components (0 scalar, k vector, -k k x k matrix), dtype ('f' default float, 'i' i32,
# 'l' i64), rows: a size name with a multiplier / offset, or a fixed number of rows (0: 0-d)
_MODEL = [
    *[(n, 2, "f", "N") for n in ("X", "x", "v", "f")],
    *[(n, 0, "f", "N") for n in ("mass", "mass_real", "w_ext", "d_damp")],
    ("fix", 0, "i", "N"),
    ("zn", 3, "i", "Z"), ("Bm", -2, "f", "Z"), ("stress", -2, "f", "Z"),
    *[(n, 0, "f", "Z") for n in ("area0", "lam", "mu", "szz")],
    ("zf", 2, "f", "3Z"),
    *[(n, 0, "i", "C") for n in ("ca", "cb", "cprev", "cnext", "state", "fail_step")],
    *[(n, 0, "f", "C") for n in ("clen", "kn", "ks", "jt", "coh", "tanphi", "jt_r", "coh_r", "tanphi_r",
                                 "sn", "tau", "un", "us", "d_contact", "gap0")],
    ("cf", 2, "f", "C"), ("fric_soft", 0, "f", 0),
    ("pn_node", 0, "i", "P"), ("pn_which", 0, "i", "P"),
    *[(n, 0, "f", "P") for n in ("pn_len", "pn_fn", "pn_ft")],
    ("pn_force", 2, "f", "P"),
    *[(n, 0, "f", 2) for n in ("plat_level", "plat_vel", "plat_kp", "plat_mu", "plat_target", "plat_gain",
                               "plat_vmax", "plat_work")],
    ("plat_mode", 0, "i", 2), ("plat_force", 2, "f", 2), ("plat_normal", 2, "f", 2),
    ("sg_nodes", 2, "i", "S"), ("sg_p", 0, "f", "S"), ("sg_tr", 2, "f", "S"), ("sg_f", 2, "f", "S"),
    ("gravity", 2, "f", 0), ("step_count", 0, "l", 0), ("dt", 0, "f", 0),
    ("nz_ptr", 0, "i", "N+1"), ("nz_idx", 0, "i", "3Z"), ("nc_ptr", 0, "i", "N+1"), ("nc_idx", 0, "i", "2C"),
    ("ns_ptr", 0, "i", "N+1"), ("ns_idx", 0, "i", "2S"), ("np_ptr", 0, "i", "N+1"), ("np_idx", 0, "i", "P"),
]
# the solver's own state (quasi-static predictor, energy account, nodal force sums)
_SOLVER = [("energy_out", 0, "f", 8), ("x_eq", 2, "f", "N"), ("dx_pred", 2, "f", "N"), ("level_eq", 0, "f", 2),
           ("dl_pred", 0, "f", 2), ("predictor_energy", 0, "f", 0), ("fsum", 2, "f", "N")]
MODEL_FIELDS = tuple(r[0] for r in _MODEL)
SOLVER_FIELDS = tuple(r[0] for r in _SOLVER)

_SIZE = {"N": NODES, "Z": ZONES, "C": CONTACTS, "P": PLATEN_NODES, "S": SEGMENTS}


def capacity(n: int) -> int:
    """The smallest ceil(2^(k/3)), k = 0, 1, ..., not below ``n`` (and at least 1)."""
    n = max(int(n), 1)
    k = max(math.floor(3 * math.log2(n)) - 1, 0)
    while math.ceil(2.0 ** (k / 3.0)) < n:
        k += 1
    return math.ceil(2.0 ** (k / 3.0))


def _rows(spec, sizes):
    """Rows of a field for ``sizes`` (a dict N, Z, C, P, S -> count)."""
    if isinstance(spec, int):
        return spec
    if spec == "N+1":
        return sizes["N"] + 1
    mult = int(spec[:-1]) if len(spec) > 1 else 1
    return mult * sizes[spec[-1]]


def _dtype(code):
    return {"f": float, "i": ti.i32, "l": ti.i64}[code]


def _new_field(comps, code, rows):
    shape = () if rows == 0 else rows
    if comps > 0:
        return ti.Vector.field(comps, dtype=_dtype(code), shape=shape)
    if comps < 0:
        return ti.Matrix.field(-comps, -comps, dtype=_dtype(code), shape=shape)
    return ti.field(dtype=_dtype(code), shape=shape)


def _live_rows(fld):
    """Make ``fld``'s ``to_numpy`` / ``from_numpy`` work on its first ``fld.live_rows`` rows."""
    to_full, from_full = fld.to_numpy, fld.from_numpy
    cap = fld.shape[0]

    def to_numpy(*args, **kwargs):
        return to_full(*args, **kwargs)[: fld.live_rows]

    def from_numpy(arr):
        arr = np.asarray(arr)
        if arr.shape[:1] == (cap,):
            return from_full(arr)
        if arr.shape[:1] != (fld.live_rows,):
            raise ValueError(f"array of {arr.shape[0] if arr.ndim else 0} rows for a field of "
                             f"{fld.live_rows} (capacity {cap})")
        full = np.zeros((cap,) + arr.shape[1:], dtype=arr.dtype)
        full[: len(arr)] = arr
        return from_full(full)

    fld.to_numpy, fld.from_numpy = to_numpy, from_numpy


def _groups(items, n=16):
    return [items[k:k + n] for k in range(0, len(items), n)]


def live_shape(fld) -> tuple:
    """The shape NumPy sees of a (pooled or plain) field."""
    rows = getattr(fld, "live_rows", None)
    return tuple(fld.shape) if rows is None else (rows,) + tuple(fld.shape[1:])


@ti.data_oriented
class Store:
    """Every per-model field at the capacities ``caps`` (N, Z, C, P, S), the live sizes in
    ``counts``, the local damping coefficient in ``damping``, and the solver's kernels once a
    solver has compiled them (``kernels``)."""

    def __init__(self, caps: dict):
        self.caps = dict(caps)
        self.counts = ti.field(ti.i32, shape=8)
        self.damping = ti.field(float, shape=())
        self._sized = []
        self._rows_scalar, self._rows_vector, self._rows_matrix, self._one_scalar, self._one_vector = \
            [], [], [], [], []
        for name, comps, code, spec in _MODEL + _SOLVER:
            fld = _new_field(comps, code, max(_rows(spec, caps), 1) if spec != 0 else 0)
            setattr(self, name, fld)
            if isinstance(spec, str):
                _live_rows(fld)
                self._sized.append((fld, spec))
            if spec == 0:
                (self._one_vector if comps else self._one_scalar).append(fld)
            else:
                (self._rows_scalar, self._rows_vector, self._rows_matrix)[(comps > 0) + 2 * (comps < 0)].append(fld)
        self.kernels = None
        self.owner = None

    @ti.kernel
    def _zero(self):
        """Every model and solver field to zero (one kernel: compiled once per storage)."""
        for group in ti.static(_groups(self._rows_scalar)):  # unrolled, at most 16 at a time
            for fld in ti.static(group):
                for i in fld:
                    fld[i] = 0
        for fld in ti.static(self._rows_vector):
            for i in fld:
                for d in ti.static(range(fld.n)):
                    fld[i][d] = 0
        for fld in ti.static(self._rows_matrix):
            for i in fld:
                for a in ti.static(range(fld.n)):
                    for b in ti.static(range(fld.m)):
                        fld[i][a, b] = 0
        for fld in ti.static(self._one_scalar):
            fld[None] = 0
        for fld in ti.static(self._one_vector):
            for d in ti.static(range(fld.n)):
                fld[None][d] = 0

    def bind(self, owner, sizes: dict, n_platens: int) -> None:
        """Zero every field (a new one is zero) and set the live sizes for the model ``owner``
        (held weakly)."""
        if self.owner is not None:
            self._zero()
        for fld, spec in self._sized:
            fld.live_rows = _rows(spec, sizes)
        self.counts.fill(0)
        for key, idx in _SIZE.items():
            self.counts[idx] = sizes[key]
        self.counts[PLATENS] = n_platens
        self.damping[None] = 0.0
        self.owner = weakref.ref(owner)


_POOL: dict = {}  # (arch, precision) -> [Store]
REUSE_SPARE = 2.0  # a storage serves a model whose sizes need capacities down to 1 / this of its own
_LOCK = threading.Lock()  # a worker with several threads must not hand one storage out twice


def _clear():
    _POOL.clear()


runtime.on_reset(_clear)


def _fits(store, sizes: dict) -> bool:
    """Whether ``store`` can hold a model of ``sizes`` without more than twice the spare room
    of a storage made for it."""
    return all(capacity(n) <= store.caps[k] <= REUSE_SPARE * capacity(n) for k, n in sizes.items())


def acquire(owner, sizes: dict, n_platens: int) -> Store:
    """A zeroed storage for ``owner`` with ``sizes`` (N, Z, C, P, S): the smallest free one of
    this process that fits (``_fits``; after a garbage collection if none is free, since a model
    and its solver refer to each other), else a new one at ``capacity`` of each size."""
    rt = runtime.current()
    key = (rt["arch"], rt["precision"])
    with _LOCK:
        stores = _POOL.setdefault(key, [])
        for attempt in range(2):
            free = [s for s in stores if s.owner() is None and _fits(s, sizes)]
            if free:
                s = min(free, key=lambda st: sum(st.caps.values()))
                s.bind(owner, sizes, n_platens)
                return s
            if not any(_fits(s, sizes) for s in stores):
                break
            gc.collect()
        s = Store({k: capacity(v) for k, v in sizes.items()})
        stores.append(s)
        s.bind(owner, sizes, n_platens)
        return s


def pool_size() -> int:
    """How many storages this process holds (for tests and diagnostics)."""
    return sum(len(v) for v in _POOL.values())

"""Pooled model storage: capacities, live rows, reuse without recompiling, same bits on reuse."""
import gc

import numpy as np
import pytest

from scenarios.compression import UniaxialCompression
from taichi_rock import storage
from taichi_rock.bench import build_model
from taichi_rock.solver import Solver


def test_capacity_is_the_next_step_of_the_series():
    assert storage.capacity(0) == storage.capacity(1) == 1
    caps = [storage.capacity(n) for n in range(1, 20000)]
    assert all(c >= n for n, c in zip(range(1, 20000), caps))
    assert caps == sorted(caps)
    steps = sorted(set(caps))
    assert max(b / a for a, b in zip(steps, steps[1:]) if a >= 50) < 1.27  # at most 26 % spare
    assert storage.capacity(1000) == 1024 and storage.capacity(1025) == 1291


def test_numpy_sees_the_live_rows_only():
    _, model = build_model(40)
    cap = model._store.caps["N"]
    assert model.x.shape[0] == cap >= model.N
    assert model.x.to_numpy().shape == (model.N, 2)
    assert model.state.to_numpy().shape == (model.C,)
    assert model.nz_ptr.to_numpy().shape == (model.N + 1,)
    assert model.zf.to_numpy().shape == (3 * model.Z, 2)
    assert storage.live_shape(model.Bm) == (model.Z,) and storage.live_shape(model.dt) == ()
    x = model.x.to_numpy()
    model.x.from_numpy(x + 1.0)
    assert np.array_equal(model.x.to_numpy(), x + 1.0)
    with pytest.raises(ValueError, match="rows for a field of"):
        model.x.from_numpy(x[:-1])


def _ucs(seed=3):
    return UniaxialCompression(rock="coconino", resolution="coarse", seed=seed,
                               options={"max_axial_strain": 0.004, "sample_every": 500})


def test_a_reused_storage_gives_the_same_bits_and_compiles_nothing():
    first = _ucs()
    s1 = first.run(progress=False)
    held = first.model  # alive: the next model must get a storage of its own
    second = _ucs()
    s2 = second.run(progress=False)
    assert second.model._store is not held._store
    assert _physics(s1) == _physics(s2)
    assert np.array_equal(first.model.positions(), second.model.positions())
    stores = (first.model._store, second.model._store)
    kernels = (first.model._solver.k, second.model._solver.k)
    x_ref = first.model.positions()
    del first, second, held
    gc.collect()
    n_pool = storage.pool_size()
    third = _ucs()
    s3 = third.run(progress=False)
    assert storage.pool_size() == n_pool  # no new storage ...
    assert third.model._store in stores and third.model._solver.k in kernels  # ... nor kernels
    assert _physics(s3) == _physics(s1)
    assert np.array_equal(third.model.positions(), x_ref)


def _physics(summary):
    return {k: v for k, v in summary.items() if "wall" not in k and "time_s" not in k}


def test_a_reused_storage_starts_from_zero():
    _, m1 = build_model(40)
    sol = Solver(m1)
    sol.set_platen_velocity(0, 1.0)
    sol.advance(300)
    assert sol.steps == 300 and np.abs(m1.w_ext.to_numpy()).sum() > 0
    store = m1._store
    del m1, sol
    gc.collect()
    _, m2 = build_model(40)
    assert m2._store is store
    assert int(m2.step_count[None]) == 0
    assert not m2.w_ext.to_numpy().any() and not m2.v.to_numpy().any()
    assert not m2.state.to_numpy().any() and not m2.sn.to_numpy().any()
    assert not m2._store.fsum.to_numpy().any()


class _Owner:
    """Stands for a model: the pool holds its owner weakly."""


def test_a_storage_serves_a_smaller_model_that_fits_and_no_other():
    sizes = {"N": 5000, "Z": 4100, "C": 3900, "P": 70, "S": 90}  # no other test's size
    first = _Owner()
    store = storage.acquire(first, sizes, 2)
    assert store.caps == {k: storage.capacity(n) for k, n in sizes.items()}
    busy = storage.acquire(_Owner(), sizes, 2)  # ``first`` still exists: another storage
    assert busy is not store
    del first
    smaller = {k: int(0.8 * n) for k, n in sizes.items()}
    second = _Owner()
    assert storage.acquire(second, smaller, 2) is store  # fits: the smallest free storage
    assert store.x.live_rows == smaller["N"] and store.counts[storage.ZONES] == smaller["Z"]
    del second
    third = _Owner()
    assert storage.acquire(third, {k: n // 3 for k, n in sizes.items()}, 2) is not store  # too much room
    assert storage.acquire(_Owner(), {**sizes, "C": 5000}, 2) is not store  # does not fit

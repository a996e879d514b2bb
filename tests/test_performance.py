"""The stepping loop's launch strategies, memory order and the bench command (issue #6).

* The serial launch sums zone and contact forces into the nodes (scatter, in a fixed order);
  the parallel launch gathers them through CSR indices. Both must give the same numbers bit
  for bit, and each must repeat itself.
* Grains are stored along a Hilbert curve: grains next to each other in memory are next to
  each other in the specimen.
* ``taichi-rock bench --json`` prints one JSON object and nothing else on stdout; its floor
  timing leaves the model as it was.
* (slow) step time grows linearly with model size.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

from taichi_rock import bench, geometry, rocks, runtime
from taichi_rock.geometry.ordering import hilbert_index, hilbert_order
from taichi_rock.loading import Loading, flat_platens
from taichi_rock.model import Model
from taichi_rock.params import SolverSettings
from taichi_rock.solver import Solver


def test_hilbert_curve_visits_every_cell_once_through_neighbours():
    order = 4
    n = 1 << order
    ix, iy = (a.ravel() for a in np.meshgrid(np.arange(n), np.arange(n), indexing="ij"))
    d = hilbert_index(ix, iy, order)
    assert np.array_equal(np.sort(d), np.arange(n * n))
    pos = np.empty((n * n, 2), int)
    pos[d] = np.c_[ix, iy]
    assert np.all(np.abs(np.diff(pos, axis=0)).sum(1) == 1)


def test_hilbert_order_is_a_permutation_and_keeps_neighbours_close():
    rng = np.random.default_rng(3)
    p = rng.random((2000, 2))
    o = hilbert_order(p)
    assert np.array_equal(np.sort(o), np.arange(len(p)))
    step_sorted = np.linalg.norm(np.diff(p[o], axis=0), axis=1).mean()
    step_random = np.linalg.norm(np.diff(p, axis=0), axis=1).mean()
    assert step_sorted < 0.1 * step_random


def test_grains_are_stored_in_space_filling_order():
    rock = rocks.load("coconino")
    tess = geometry.tessellate(geometry.rectangle(0.05, 0.1), 2 * rock.grain_edge_m, seed=0, lloyd_iterations=3)
    c = np.array([tess.vertices[loop].mean(0) for loop in tess.cells])
    mean_step = np.linalg.norm(np.diff(c, axis=0), axis=1).mean()
    # consecutive grains are about one grain apart (random order: about a third of the specimen)
    assert mean_step < 2.5 * 2 * rock.grain_edge_m


def _loaded_model(parallel: bool):
    runtime.ensure()
    rock = rocks.load("coconino")
    asm = geometry.build(geometry.rectangle(0.03, 0.06), rock, seed=1, d1=2 * rock.grain_edge_m, d2=None,
                         lloyd_iterations=3)
    model = Model(asm, Loading(platens=flat_platens(asm)), SolverSettings(parallel=parallel))
    solver = Solver(model)
    solver.set_platen_velocity(0, 1e-8)  # 3000 steps: 1e-3 strain, elastic (past damage round-off grows)
    solver.set_platen_velocity(1, 1e-8)
    return model, solver


def test_serial_scatter_and_parallel_gather_are_bit_identical():
    """Each node sums its zone forces, then its contacts as node a, then as node b, in index order
    in both launch modes: the same additions in the same order. (Round-off alone would not do:
    the sign switches of the local damping amplify a 1e-24 difference to 0.1 % in 3000 steps.)"""
    out = {}
    for parallel in (False, True):
        model, solver = _loaded_model(parallel)
        solver.advance(3000)
        out[parallel] = (model.positions() - model.assembly.node_ref, solver.platen_load(0), solver.n_failed())
    (u_s, load_s, nf_s), (u_p, load_p, nf_p) = out[False], out[True]
    assert np.abs(u_s).max() > 0 and load_s > 0
    assert np.array_equal(u_s, u_p) and load_s == load_p and nf_s == nf_p


def test_serial_launch_repeats_itself_bit_for_bit():
    runs = []
    for _ in range(2):
        model, solver = _loaded_model(False)
        solver.advance(1500)
        runs.append(model.positions())
    assert np.array_equal(runs[0], runs[1])


def test_floor_timing_leaves_the_model_state_unchanged():
    """The floor step (``bench.floor_phase_times``) runs on the solver's own fields with dt = 0
    and restores the contact state it wrote: the run goes on bit for bit as without it."""
    runs = []
    for floor in (False, True):
        model, solver = _loaded_model(False)
        solver.advance(800)
        if floor:
            ft = bench.floor_phase_times(model, 5)
            assert set(ft) == {"zones_small_strain", "subcontacts_fixed_normal", "subcontacts_elastic",
                               "nodes_undamped"} and min(ft.values()) > 0
        solver.advance(800)
        runs.append((model.positions(), solver.platen_load(0)))
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1] == runs[1][1]


def test_bench_prints_only_json_with_the_documented_keys():
    p = subprocess.run([sys.executable, "-m", "taichi_rock.cli", "bench", "--grains", "300", "--steps", "50", "--json"],
                       capture_output=True, text=True, check=True)
    r = json.loads(p.stdout)
    for k in ("grains", "zones", "nodes", "subcontacts", "steps", "wall_s", "step_time_s", "subcontact_updates_per_s",
              "zone_updates_per_s", "grain_steps_per_s", "bytes_per_step", "achieved_bandwidth_gb_s", "backend",
              "threads"):
        assert k in r, k
    assert r["steps"] == 50 and r["subcontact_updates_per_s"] == pytest.approx(r["subcontacts"] / r["step_time_s"])
    assert r["bytes_per_step"] == bench.BYTES["zone"] * r["zones"] + bench.BYTES["subcontact"] * r["subcontacts"] + \
        bench.BYTES["node"] * r["nodes"]


@pytest.mark.slow
def test_step_time_grows_linearly_with_model_size():
    """With the launch the solver picks (serial below 60,000 nodes, parallel above). Measured:
    serial alone gives 1.12 here (1.17 up to 1e5 grains on the performance page): its working set
    leaves the caches; the automatic choice 1.04 on the page."""
    sizes = [1000, 4000, 16000, 32000]
    t = [bench.bench(n, bench_steps, phases=False)["step_time_s"]
         for n, bench_steps in zip(sizes, (400, 100, 40, 20))]
    exponent = np.polyfit(np.log(sizes), np.log(t), 1)[0]
    assert exponent < 1.1


def test_performance_page_makes_its_output_folder_and_names_a_missing_json(tmp_path):
    """The page is drawn from a saved measurement into a folder that does not exist yet (a
    measurement takes ten minutes and must not be lost for want of one); a missing JSON is
    named."""
    import pathlib

    from viz import performance_page
    saved = pathlib.Path(performance_page.ROOT) / "docs" / "performance_measured.json"
    out = tmp_path / "new" / "docs"
    assert performance_page.main(["--from-json", str(saved), "--out", str(out)]) == 0
    page = (out / "performance_measured.md").read_text()
    assert "sub-contact updates/s" in page and any((out / "figures").glob("*.png"))
    with pytest.raises(SystemExit, match="--from-json .*nothing.json: no such file"):
        performance_page.main(["--from-json", str(tmp_path / "nothing.json"), "--out", str(out)])

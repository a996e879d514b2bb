"""Dask sweeps: a local cluster, an existing scheduler by address, failures reported."""
import pytest

pytest.importorskip("dask.distributed")

from taichi_rock.sweep import RunSpec, run_sweep

FAST = {"max_axial_strain": 0.0015, "sample_every": 500, "equilibrium_ratio": 0.0}


def test_local_cluster_sweep_with_a_failing_run(tmp_path, monkeypatch):
    specs = [RunSpec("ucs", seed=s, options=FAST) for s in range(3)]
    specs.append(RunSpec("ucs", seed=0, options={**FAST, "width_m": -1.0}, name="bad"))
    said = []
    rows = run_sweep(specs, n_workers=2, retries=1, out_root=tmp_path, table=tmp_path / "table.csv",
                     progress=said.append)
    assert said[0] == "sweep: 4 run(s) to do" and said[-1].startswith("sweep: 4/4 runs done (100 %, 1 failed)")
    assert [r["status"] for r in rows[:3]] == ["ok"] * 3
    assert rows[3]["status"] == "failed" and "width_m" in rows[3]["error"]
    assert len({r["worker_pid"] for r in rows[:3]}) >= 1
    assert len({r["n_grains"] for r in rows[:3]}) > 1  # different seeds, different tessellations
    assert (tmp_path / "table.csv").read_text().count("\n") == 5
    again = run_sweep(specs[:3], n_workers=1, out_root=tmp_path, progress=said.append)  # resumed: nothing re-run
    assert all(r["status"].startswith("skipped") for r in again) and len(said) == 5  # and nothing said
    from taichi_rock import sweep
    with monkeypatch.context() as m:  # every run done: no cluster is started for nothing
        m.setattr(sweep, "_client", lambda *a: pytest.fail("a cluster was started for runs all done"))
        assert all(r["status"].startswith("skipped") for r in run_sweep(specs[:3], out_root=tmp_path))
    import json  # a finished run whose rock has changed since is run again, not reused
    f = tmp_path / specs[0].key() / "summary.json"
    f.write_text(json.dumps({**json.loads(f.read_text()), "rock_digest": "0" * 12}))
    again = run_sweep(specs[:2], n_workers=1, out_root=tmp_path)
    assert [r["status"][:7] for r in again] == ["ok", "skipped"]


def test_sweep_against_a_scheduler_address():
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rows = run_sweep([RunSpec("ucs", seed=5, options=FAST)], scheduler=cluster.scheduler_address)
    assert rows[0]["status"] == "ok" and rows[0]["seed"] == 5


def test_killed_worker_is_survived(tmp_path):
    """8 runs; one worker process is SIGKILLed after the first run finished: Dask re-runs its
    task elsewhere (the nanny restarts the worker) and every run is in the table."""
    import os
    import signal
    import threading
    import time

    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        killed = {}

        def killer():
            with Client(cluster.scheduler_address) as c:
                t0 = time.time()
                while not list(tmp_path.glob("*/summary.json")) and time.time() - t0 < 120:
                    time.sleep(0.05)
                pids = sorted(c.run(os.getpid).values())
                killed["pid"] = pids[0]
                os.kill(pids[0], signal.SIGKILL)

        th = threading.Thread(target=killer)
        th.start()
        rows = run_sweep([RunSpec("ucs", seed=s, options=FAST) for s in range(8)], scheduler=cluster.scheduler_address,
                         retries=2, out_root=tmp_path, table=tmp_path / "table.csv")
        th.join()
    assert "pid" in killed
    assert [r["status"] for r in rows] == ["ok"] * 8, [r.get("error") for r in rows]
    assert sorted(r["seed"] for r in rows) == list(range(8))


def test_a_rock_changing_effect_does_not_force_a_rerun():
    """A run with breakable grains records the digest of its cut rock; resuming must reuse it."""
    from taichi_rock import rocks
    from taichi_rock.gap import effects as fx
    from taichi_rock.sweep import _rock_changed
    spec = RunSpec("ucs", rock="kirchberg", effects={"breakable_grains": 0.5})
    cut = fx.apply_rock(rocks.load("kirchberg"), {"breakable_grains": 0.5}).digest()
    assert not _rock_changed(spec, {"rock_digest": cut})
    assert _rock_changed(spec, {"rock_digest": rocks.load("kirchberg").digest()})


def test_workers_past_the_memory_limit_are_restarted_and_no_run_is_lost(tmp_path, capfd):
    """recycle_rss_mb = 1 MB: every finished run's worker is over it and is restarted (a run it
    had begun is run again elsewhere); every run still comes back once, with its own seed."""
    specs = [RunSpec("ucs", seed=s, options=FAST) for s in range(4)]
    rows = run_sweep(specs, n_workers=2, retries=2, out_root=tmp_path, recycle_rss_mb=1.0)
    assert [r["status"] for r in rows] == ["ok"] * 4 and [r["seed"] for r in rows] == [0, 1, 2, 3]
    assert all(r["worker_rss_mb"] > 1.0 for r in rows) and all("worker_address" not in r for r in rows)
    assert "restarted" in capfd.readouterr().err
    assert len({r["worker_pid"] for r in rows}) >= 3  # restarted workers are new processes


def test_a_run_from_another_results_version_or_float_mode_is_rerun():
    """A finished run is reused only if it was made by the same numbers: same results_version
    and the same floating-point mode (fast math gives another realisation of the seed)."""
    from taichi_rock import RESULTS_VERSION, runtime
    from taichi_rock.sweep import _stale
    spec = RunSpec("ucs", rock="coconino")
    same = {"results_version": RESULTS_VERSION, "provenance": {"fast_math": runtime.default_fast_math()}}
    assert _stale(spec, same) is None
    assert "results_version 2" in _stale(spec, {**same, "results_version": 2})
    assert "fast_math" in _stale(spec, {**same, "provenance": {"fast_math": not runtime.default_fast_math()}})


def test_a_run_made_before_its_scenario_gained_an_option_is_rerun():
    """The tunnel gained ``graded_stiffness`` (default on: other numbers) in session 27; a finished
    tunnel run whose recorded options lack it must not stand for a run with the new default."""
    import scenarios
    from taichi_rock import RESULTS_VERSION, runtime
    from taichi_rock.sweep import _stale
    spec = RunSpec("tunnel", rock="kirchberg", resolution="coarse", options={"k0": 1.0})
    now = scenarios.get("tunnel").resolve_options({"k0": 1.0})
    same = {"results_version": RESULTS_VERSION, "provenance": {"fast_math": runtime.default_fast_math()},
            "options": now}
    assert _stale(spec, same) is None
    old = {**same, "options": {k: v for k, v in now.items() if k != "graded_stiffness"}}
    assert "graded_stiffness" in _stale(spec, old)
    assert _stale(spec, {k: v for k, v in same.items() if k != "options"}) is None  # nothing recorded


def test_a_deterministic_failure_is_kept_and_not_rerun_until_it_goes_stale(tmp_path, monkeypatch):
    """A numerical instability is kept as failed.json and reported again without a rerun; a lost
    worker or a bad option is not kept; a kept failure from another results version is retried."""
    import json

    from dask.distributed import Client

    from taichi_rock import sweep
    from taichi_rock.solver import NumericalError
    log = tmp_path / "calls.txt"  # (the task may run on a copy of this function: count in a file)

    def calls():
        return sorted(int(x) for x in log.read_text().split()) if log.exists() else []

    def unstable(spec, out_root=None):
        with open(log, "a") as fh:
            fh.write(f"{spec['seed']}\n")
        if spec["seed"] == 1:
            raise RuntimeError("worker lost (not deterministic)")
        raise NumericalError(f"after step 137850: node 12 moves too far (seed {spec['seed']})")

    monkeypatch.setattr(sweep, "run_one", unstable)
    specs = [RunSpec("ucs", seed=s, options=FAST) for s in (0, 1)]

    def run(specs_):
        """One sweep on a fresh in-process client (a client may answer a key it has just seen
        fail with that old error instead of running it again)."""
        with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=None) as client:
            return run_sweep(specs_, client=client, retries=0, out_root=tmp_path)

    first = run(specs)
    assert [r["status"] for r in first] == ["failed", "failed"] and calls() == [0, 1]
    kept = tmp_path / specs[0].key() / "failed.json"
    assert kept.exists() and not (tmp_path / specs[1].key() / "failed.json").exists()
    rec = json.loads(kept.read_text())
    assert "137850" in rec["error"] and rec["rock_digest"] and "max_axial_strain" in rec["options"]
    log.unlink()
    again = run(specs)
    assert calls() == [1]  # the instability is not run again; the lost worker is
    assert again[0]["status"] == "failed" and again[0]["cached_failure"] and "137850" in again[0]["error"]
    kept.write_text(json.dumps({**rec, "results_version": 0}))
    log.unlink()
    run(specs[:1])
    assert calls() == [0]  # stale: tried again


def test_progress_lines_come_at_each_tenth_and_once_a_minute_with_the_time_left():
    from taichi_rock.sweep import SweepProgress
    t, said = [0.0], []
    meter = SweepProgress(20, already=3, report=said.append, every_s=60.0, clock=lambda: t[0])
    meter.start()
    for k in range(20):
        t[0] = 5.0 * (k + 1)  # 5 s a run
        meter.finished(failed=k == 4)
    assert said[0] == "sweep: 20 run(s) to do (3 already in the cache)"
    assert said[1] == "sweep: 1/20 runs done (5 %), 5 s elapsed, about 95 s left"
    assert said[2] == "sweep: 2/20 runs done (10 %), 10 s elapsed, about 90 s left"  # a tenth passed
    assert said[3] == "sweep: 4/20 runs done (20 %), 20 s elapsed, about 80 s left"
    assert said[-1] == "sweep: 20/20 runs done (100 %, 1 failed), 100 s elapsed, about 0 s left"
    assert len(said) == 1 + 1 + 10  # start, the first run, each tenth (the end among them)
    t[0], said[:] = 0.0, []
    slow = SweepProgress(1000, report=said.append, every_s=60.0, clock=lambda: t[0])
    slow.start()
    for k in range(25):  # 40 s a run: a line every other run, once a minute has passed
        t[0] = 40.0 * (k + 1)
        slow.finished()
    assert said[-1] == "sweep: 25/1000 runs done (2 %), 17 min elapsed, about 650 min left"
    assert len(said) == 2 + 12  # start, run 1, then runs 3, 5, ..., 25 (80 s after the line before)

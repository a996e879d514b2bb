"""The gap diagnosis's up-front wall time: runs priced by their kind from the cache, the bound
from the diagnoses logged on this machine."""
import json
import os

import pytest

from taichi_rock.gap import data, diagnose, simulators, synth, wall
from taichi_rock.gap.simulators import AnalyticSimulator, DEMSimulator
from taichi_rock.gap.wall import CostModel, Run, cost_kind


def _row(test, s3=0.0, lr=None, obs="peak_axial_stress"):
    return {"id": f"{test} {s3} {lr}", "test": test, "s3_pa": s3, "load_ratio": lr, "theta_deg": 0.0,
            "observable": obs}


def _cached(sim, name, scenario, wall, options=None, effects=None, t=1e9, **extra):
    d = sim.cache / "runs" / name
    d.mkdir(parents=True, exist_ok=True)
    f = d / "summary.json"
    f.write_text(json.dumps({"scenario": scenario, "wall_time_s": wall, "options": options or {},
                             "effects": effects or {}, **extra}))
    os.utime(f, (t, t))


def test_cost_kind_is_the_test_its_condition_and_the_acting_effects():
    a = cost_kind("triaxial", {"confining_pa": 10e6, "width_m": 0.05}, {"breakable_grains": 0.5, "placebo": 0.0})
    assert a == ("triaxial", (10e6, None, None, None), ("breakable_grains",))
    assert cost_kind("triaxial", {"confining_pa": 30e6}, {}) != cost_kind("triaxial", {"confining_pa": 10e6}, {})
    # the strength of an effect and the knobs (which make the preset) are not part of it
    assert cost_kind("triaxial", {"confining_pa": 10e6}, {"breakable_grains": 1.0}) == a


def test_cost_model_prices_a_run_from_its_own_kind_then_coarser_ones():
    t30 = cost_kind("triaxial", {"confining_pa": 30e6})
    t10 = cost_kind("triaxial", {"confining_pa": 10e6})
    bg10 = cost_kind("triaxial", {"confining_pa": 10e6}, {"breakable_grains": 1.0})
    costs = [Run(k, t30, 20.0) for k in range(3)] + [Run(10 + k, t10, 10.0) for k in range(3)]
    costs += [Run(20 + k, bg10, 4.0) for k in range(wall.RECENT_RUNS + 1)]  # the latest runs are cheap ones
    m = CostModel(costs)
    assert m.wall_s(t30) == pytest.approx(20.0)  # not the 40 latest triaxial runs' 4 s
    assert m.wall_s(t10) == pytest.approx(10.0)
    assert m.wall_s(bg10) == pytest.approx(4.0)
    # an effect never run at 30 MPa: the 30 MPa runs whatever acted
    assert m.wall_s(cost_kind("triaxial", {"confining_pa": 30e6}, {"platen_friction": 1.0})) == pytest.approx(20.0)
    # a condition never run: the test's latest runs
    assert m.wall_s(cost_kind("triaxial", {"confining_pa": 20e6})) == pytest.approx(4.0)
    # fewer than MIN_RUNS of a kind do not count; an unknown test: the defaults
    few = CostModel([Run(0, t30, 99.0)] * (wall.MIN_RUNS - 1))
    assert few.wall_s(t30) == wall.RUN_WALL_S["triaxial"]
    assert CostModel([]).wall_s(cost_kind("ucs", {})) == wall.RUN_WALL_S["ucs"]


def test_a_kind_is_priced_by_its_latest_runs(tmp_path):
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path)
    ucs = cost_kind("ucs", {})
    assert CostModel(sim.cached_costs()).wall_s(ucs) == wall.RUN_WALL_S["ucs"]  # empty cache: the defaults
    n_old = wall.RECENT_RUNS + 5
    for k in range(n_old + wall.RECENT_RUNS):  # older runs first: 9 s, then the code got faster
        _cached(sim, f"ucs_{k:03d}", "ucs", 9.0 if k < n_old else 3.0, t=1e9 + k)
    assert CostModel(sim.cached_costs()).wall_s(ucs) == pytest.approx(3.0)


def test_replay_prices_each_batch_from_the_runs_before_it():
    ucs = cost_kind("ucs", {})
    costs = [Run(k, ucs, 10.0) for k in range(3)] + [Run(100 + k, ucs, 5.0) for k in range(4)]
    costs += [Run(300 + k, ucs, 8.0) for k in range(2)]  # a batch under ``least``
    assert wall.replay(costs, least=3) == [(4, 20.0, 40.0)]  # the first has nothing before it


def test_dem_prediction_prices_each_condition_and_skips_finished_runs(tmp_path):
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path, n_workers=1)
    for k in range(3):
        _cached(sim, f"old30_{k}", "triaxial", 30.0, {"confining_pa": 30e6}, t=1e9 + k)
        _cached(sim, f"old10_{k}", "triaxial", 10.0, {"confining_pa": 10e6}, t=1e9 + 10 + k)
    rows = [_row("triaxial", 10e6), _row("triaxial", 30e6)]
    p = simulators.point(seed=7)
    assert sim.predict_wall_s([p], rows) == pytest.approx(40.0)
    assert sim.predict_wall_s([p], rows, extra_points=2) == pytest.approx(120.0)
    assert DEMSimulator("kirchberg", cache_dir=tmp_path, n_workers=2).predict_wall_s([p], rows) == pytest.approx(20.0)
    (name30,) = [n for n, s in sim._specs(p, [rows[1]]).items()]
    _cached(sim, name30, "triaxial", 31.0, {"confining_pa": 30e6}, t=1e9 + 20)  # that run is done
    assert sim.predict_wall_s([p], rows) == pytest.approx(10.0)


def test_dem_prediction_counts_the_short_term_run_of_a_creep_test(tmp_path):
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path, n_workers=1)
    for k in range(3):
        _cached(sim, f"u{k}", "ucs", 8.0, t=1e9 + k)
        _cached(sim, f"c{k}", "creep-ucs", 12.0, {"load_ratio": 0.8}, t=1e9 + 10 + k)
    rows = [_row("creep-ucs", lr=0.8, obs="lifetime")]
    p = simulators.point(seed=3)
    assert sim.predict_wall_s([p], rows) == pytest.approx(20.0)  # the short-term UCS, then the creep run
    (st,) = sim._short_term_specs(p, rows).values()
    _cached(sim, st.name, "ucs", 8.0, peak_load_n_per_m=9.0e6, t=1e9 + 20)
    assert sim.predict_wall_s([p], rows) == pytest.approx(12.0)
    # once its short-term load is known, the creep run is found in the cache by its name
    (creep,) = sim._specs(dict(p, short_term={"creep-ucs": 9.0e6}), rows)
    _cached(sim, creep, "creep-ucs", 12.0, {"load_ratio": 0.8}, t=1e9 + 30)
    assert sim.predict_wall_s([p], rows) == pytest.approx(0.0)


def test_wall_band_is_the_worst_logged_diagnosis(tmp_path):
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path)
    assert sim.wall_band() == (wall.WALL_BAND, 0)
    sim.log_wall(100.0, 120.0, 10)
    sim.log_wall(10.0, 100.0, 1)  # predicted under BAND_MIN_S: not counted
    sim.log_wall(900.0, 70.0, 0)  # no new run (everything was cached): not counted
    sim.log_wall(200.0, 150.0, 20)
    assert sim.wall_band() == (wall.WALL_BAND, 2)  # the default while few are logged ...
    sim.log_wall(100.0, 190.0, 30)
    assert sim.wall_band() == (pytest.approx(1.9), 3)  # ... unless one of them was worse
    for _ in range(wall.BAND_MIN_LOGGED - 3):
        sim.log_wall(100.0, 105.0, 5)
    assert sim.wall_band() == (pytest.approx(1.9), wall.BAND_MIN_LOGGED)
    for _ in range(wall.BAND_DIAGNOSES - 1):  # only the latest count, and never below 1
        sim.log_wall(100.0, 50.0, 5)
    sim.log_wall(100.0, 105.0, 5)
    assert sim.wall_band() == (pytest.approx(1.05), wall.BAND_DIAGNOSES)
    for _ in range(wall.BAND_DIAGNOSES):
        sim.log_wall(100.0, 50.0, 5)
    assert sim.wall_band() == (1.0, wall.BAND_DIAGNOSES)


def test_diagnosis_states_its_bound_and_logs_its_wall_time():
    logged = []

    class Logged(AnalyticSimulator):
        def predict_wall_s(self, points, rows, workers=None, extra_points=0):
            return 100.0

        def wall_band(self):
            return 1.25, 4

        def log_wall(self, predicted_s, wall_s, new_runs, bound_s=None):
            logged.append((predicted_s, wall_s, new_runs, bound_s))

    sim = Logged()
    rows = synth.synthesize(sim, "kirchberg", "standard", {}, 1)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    n0 = sim.n_runs
    res = diagnose.diagnose(sim, cal, held, candidates=["platen_friction", "placebo"], progress=lambda m: None)
    assert res["predicted_wall_bound_s"] == pytest.approx(1.25 * res["predicted_wall_s"])
    assert res["predicted_wall_s"] == pytest.approx(100.0 + res["predicted_wall_s_parts"]["fits"])
    (entry,) = logged
    assert entry[0] == res["predicted_wall_s"] and entry[1] == pytest.approx(res["wall_s"], abs=0.5)
    assert entry[2] == sim.n_runs - n0 > 0 and entry[3] == res["predicted_wall_bound_s"]
    from taichi_rock.gap import report
    res["run_log"] = [{"runs": 30, "new": 4, "wall_s": 12.0, "predicted_s": 10.0}]
    md = report.markdown(res)
    assert "| design | 30 | 4 | 10 | 12 |" in md
    assert f"predicted {res['predicted_wall_s']:.0f} s up front (stated bound {1.25 * res['predicted_wall_s']:.0f} s)" in md


def test_wall_command_replays_the_cache_and_names_a_missing_one(tmp_path, capsys):
    from taichi_rock import cli
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path)
    for k in range(3):
        _cached(sim, f"a{k}", "ucs", 10.0, t=1e9 + k)
    for k in range(4):
        _cached(sim, f"b{k}", "ucs", 5.0, t=1e9 + 100 + k)
    sim.log_wall(100.0, 90.0, 4, bound_s=150.0)
    assert cli.main(["gap", "wall", "--cache", str(tmp_path), "--least", "3"]) == 0
    out = capsys.readouterr().out
    assert "4 runs: took       20 s, priced       40 s, took / priced 0.50" in out
    assert "predicted 100 s, stated bound 150 s, took 90 s" in out and "predicted x 1.50: the worst" in out
    assert cli.main(["gap", "wall", "--cache", str(tmp_path / "nowhere")]) == 2
    assert "--cache" in (e := capsys.readouterr().err) and "no runs folder" in e


def test_a_repeated_diagnosis_prices_the_points_its_fits_found(tmp_path, monkeypatch):
    """Iteration cubes and verification points depend on the fits; a diagnosis of the same rows
    and design finds them again, so the up-front price uses the earlier one's (``wall.remember``)."""
    calls = []

    class Cached(AnalyticSimulator):
        cache = tmp_path

        def predict_wall_s(self, points, rows, workers=None, extra_points=0):
            calls.append((len(points), extra_points))
            return 0.0

    sim = Cached()
    rows = synth.synthesize(sim, "kirchberg", "standard", {"platen_friction": 1.0}, 3)

    def run(iterations, **kw):
        calls.clear()
        cal, held = data.split(rows, "test=triaxial,s3>=20MPa")  # a split scores its withheld rows once
        res = diagnose.diagnose(sim, cal, held, iterations=iterations, verify_seeds=1, progress=lambda m: None,
                                candidates=["platen_friction", "placebo"], **kw)
        run.gn = res["gauss_newton"]
        return res["plan"], calls[0]
    plan, (n_design, extra) = run(1)
    lhs, verify = plan["lhs_points"], 2 * plan["verify_seeds"]
    assert extra == lhs + verify  # nothing known yet: priced as the preset's runs
    assert run(1)[1] == (n_design + lhs + verify, 0)  # the same diagnosis again: every point known
    assert run(2)[1] == (n_design + lhs, lhs + verify)  # one more iteration: its cube and the verification not
    assert run(2)[1] == (n_design + 2 * lhs + verify, 0)
    assert run(1)[1] == (n_design + lhs + verify, 0)  # the shorter diagnosis's verification is kept
    # a Gauss-Newton that stops early (here: converged) ran fewer cubes than it was allowed, and a
    # diagnosis allowed more runs no more of them: the price knows it once one has stopped
    run(8)
    k = len(run.gn["iterations"])
    assert run.gn["status"] == "converged" and 2 < k < 8
    assert run(8)[1] == (n_design + k * lhs + verify, 0)
    assert run(12)[1] == (n_design + k * lhs + verify, 0)
    # another design (one more noise seed) shares nothing
    assert run(1, noise_seeds=4)[1][1] == lhs + verify
    # nor does another version of the code that decides where the fits lead
    assert len(diagnose.fits_code()) == 12
    monkeypatch.setattr(diagnose, "fits_code", lambda: "another code")
    assert run(1)[1] == (n_design, lhs + verify)


def test_busy_machine_is_named(monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    monkeypatch.setattr(os, "getloadavg", lambda: (0.4, 0.0, 0.0))
    assert wall.busy_note() == ""
    monkeypatch.setattr(os, "getloadavg", lambda: (2.3, 0.0, 0.0))
    assert "busy (load average 2.3 on 2 cores)" in wall.busy_note()

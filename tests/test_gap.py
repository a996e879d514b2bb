"""Gap diagnosis: data, selectors, the withheld split, and the statistics on the analytic stand-in."""
import json

import numpy as np
import pytest

from taichi_rock import cli
from taichi_rock.gap.cli import lab_path
from taichi_rock.gap import data, diagnose, synth
from taichi_rock.gap.simulators import AnalyticSimulator
from taichi_rock.params import ParameterError


def _rows(effects, seed=1, tests="standard"):
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", tests, effects, seed)
    return sim, rows


def test_selectors_with_units_and_alternatives():
    _, rows = _rows({})
    hi = data.select(rows, "test=triaxial,s3>=20MPa")
    assert {r["s3_pa"] for r in hi} == {20e6, 30e6} and len(hi) == 8
    assert len(data.select(rows, "test=ucs|test=brazilian")) == 5
    assert len(data.select(rows, "observable=K_Ic")) == 1
    assert len(data.select(rows, "s3<10MPa,test=triaxial")) == 0
    for bad, msg in (("", "empty"), ("test", "expected key=value"), ("colour=red", "unknown"),
                     ("s3>=20 furlongs", "unknown unit"), ("test>=ucs", "compares text")):
        with pytest.raises(ParameterError, match=msg):
            data.select(rows, bad)


def test_split_declares_withheld_rows_and_scores_them_once():
    _, rows = _rows({})
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    assert len(cal) + len(held) == len(rows) == 18
    assert all("value" not in c for c in held.conditions)  # conditions visible, values hidden
    n = held.score(lambda rs: len(rs), who="test")
    assert n == 8 and held.log[0]["by"] == "test"
    with pytest.raises(RuntimeError, match="already scored"):
        held.score(lambda rs: 0, who="again")
    with pytest.raises(ParameterError, match="selects no row"):
        data.split(rows, "test=creep-ucs")
    with pytest.raises(ParameterError, match="selects every row"):
        data.split(rows, "rock=kirchberg")


def test_tests_spec_parsing():
    assert len(synth.parse_tests("standard")) == 18
    rows = synth.parse_tests("creep-ucs:lr=0.8/0.85,triaxial:s3=5/15MPa")
    assert [r["load_ratio"] for r in rows[:2]] == [0.8, 0.85] and rows[2]["s3_pa"] == 5e6
    for bad, msg in (("bend", "unknown"), ("triaxial", "needs s3"), ("creep-ucs", "need lr"),
                     ("triaxial:s3=10parsecs", "unknown unit"), ("ucs:colour=1", "KEY=V1/V2")):
        with pytest.raises(ParameterError, match=msg):
            synth.parse_tests(bad)


def test_synthetic_csv_round_trips_through_the_lab_table_loader(tmp_path):
    _, rows = _rows({"platen_friction": 1.0})
    p = tmp_path / "lab.csv"
    synth.write_csv(p, rows)
    back, skipped = data.load_rows(p)
    assert not skipped and len(back) == 18
    a = {r["id"]: r["value"] for r in rows}
    for r in back:
        assert r["value"] == pytest.approx(a[r["id"]], rel=1e-12)


def test_shipped_kirchberg_rows_are_usable():
    rows, skipped = data.load_rows(lab_path("thesis"), "kirchberg")
    ids = {r["id"] for r in rows}
    assert {"ucs peak_axial_stress", "brazilian tensile_strength", "ccnbd K_Ic",
            "triaxial peak_axial_stress s3=30MPa", "creep-ucs lifetime LR=0.73"} <= ids
    k = next(r for r in rows if r["id"] == "ccnbd K_Ic")
    assert k["value"] == pytest.approx(1.1333e6, rel=1e-4)  # mean of the three CCNBD tests
    assert any("repeats the ucs row" in why for _, why in skipped)


def test_noise_only_control_finds_no_significant_gap():
    verdicts = []
    for seed in range(5):
        sim, rows = _rows({}, seed=20 + seed)
        cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
        verdicts.append(diagnose.diagnose(sim, cal, held, progress=lambda m: None)["verdict"])
    assert verdicts.count("no significant gap") >= 4, verdicts


@pytest.mark.parametrize("effect,withhold", [("platen_friction", "test=triaxial,s3>=20MPa"),
                                             ("friction_softening", "test=triaxial,s3>=20MPa"),
                                             ("open_microcracks", "test=ucs")])
def test_hidden_effect_is_found_and_closes_the_withheld_gap(effect, withhold):
    sim, rows = _rows({effect: 1.0}, seed=3)
    cal, held = data.split(rows, withhold)
    res = diagnose.diagnose(sim, cal, held, progress=lambda m: None)
    assert res["ranking"][0]["effect"] == effect, res["ranking"][:3]
    assert res["verdict"] != "no significant gap"  # the gap is found (separating it from the placebo may fail)
    before, after = res["gap_before"]["withheld"], res["gap_after"]["withheld"]
    assert after <= 0.7 * before, (before, after)
    # the withheld rows were scored exactly once, for every candidate
    assert len(res["withheld_log"]) == 1
    assert set(res["residuals"]["withheld_by_candidate"]) >= {c["effect"] for c in res["ranking"]}


def test_budget_trims_the_plan_and_refuses_an_impossible_one():
    p = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=None)
    full = p.runs
    small = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=full - 30)
    assert small.runs <= full - 30 and small.fits
    tiny = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=5)
    assert not tiny.fits
    sim, rows = _rows({})
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    with pytest.raises(ValueError, match="budget 5 runs is too small"):
        diagnose.diagnose(sim, cal, held, budget=5, progress=lambda m: None)


def test_cli_synth_and_diagnose_write_the_documented_files(tmp_path, capsys):
    lab = tmp_path / "lab.csv"
    assert cli.main(["gap", "synth", "--simulator", "analytic", "--effect", "platen_friction=1", "--seed", "3",
                     "--out", str(lab)]) == 0
    out = tmp_path / "diag"
    assert cli.main(["gap", "diagnose", "--simulator", "analytic", "--lab", str(lab), "--withhold",
                     "test=triaxial,s3>=20MPa", "--out", str(out)]) == 0
    d = json.loads((out / "diagnosis.json").read_text())
    for k in ("ranking", "verdict", "gap_before", "gap_after", "noise_floor"):
        assert k in d
    assert {"calibration", "withheld"} <= set(d["gap_before"]) and {"calibration", "withheld"} <= set(d["gap_after"])
    assert all({"effect", "score"} <= set(r) for r in d["ranking"])
    text = (out / "report.md").read_text()
    assert "## Where it lies" in text and "## Which effect" in text and "placebo" in text
    capsys.readouterr()
    assert cli.main(["gap", "effects", "--json"]) == 0
    eff = json.loads(capsys.readouterr().out)
    assert all({"name", "parameters", "description"} <= set(e) for e in eff)
    assert cli.main(["gap", "synth", "--simulator", "analytic", "--effect", "platen_friction=2", "--out",
                     str(lab)]) == 2
    assert cli.main(["gap", "diagnose", "--simulator", "analytic", "--lab", str(tmp_path / "missing.csv"),
                     "--withhold", "test=ucs", "--out", str(out)]) == 2


def test_effect_degenerate_with_a_knob_is_not_claimed():
    """The environment factor multiplies the crack velocity exactly as the creep_rate knob
    does: calibration absorbs it, and the diagnosis must not claim it."""
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", "creep-ucs:lr=0.74/0.78/0.82/0.86/0.9", {"environment": 1.0}, 2)
    cal, held = data.split(rows, "test=creep-ucs,load_ratio<=0.78")
    res = diagnose.diagnose(sim, cal, held, progress=lambda m: None)
    assert res["baseline"]["factors"].keys() == {"creep_rate", "creep_sensitivity"}
    assert res["baseline"]["factors"]["creep_rate"] > 30  # the knob took it (x1000 hidden; lifetime sd 1 decade)
    env = next(c for c in res["ranking"] if c["effect"] == "environment")
    assert env["chi2"] == pytest.approx(res["baseline"]["chi2"], abs=0.05)
    assert res["verdict"] == "no significant gap"


def test_gauss_newton_iteration_recentres_the_emulator_and_counts_its_runs():
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    n0 = sim.n_runs
    res = diagnose.diagnose(sim, cal, held, iterations=1, verify_seeds=1, progress=lambda m: None)
    per = 6  # runs (conditions) per parameter set
    assert res["plan"]["iterations"] == 1
    # 3 noise seeds, 5 knobs, 8 candidates (7 physical + placebo) at 2 strengths, 2 verification, 1 iteration
    assert sim.n_runs - n0 == res["plan"]["runs"] == per * (3 + 5 + 8 * 2 + 2 * 1 + 1 * (1 + 5))
    # the stand-in is linear in ln(knob factor): recentring changes nothing, so the emulator is exact there
    assert res["emulator_check"]["baseline_rms_ln_error"] < 0.1


def test_signature_of_an_effect_cancels_the_seed_noise():
    """``gap signature`` on the analytic stand-in: each seed's effect run is set against the same
    seed's baseline, so the seed noise cancels and the ln ratios are the stand-in's own table."""
    from taichi_rock.gap.cli import signature
    rows = synth.parse_tests("ucs,triaxial:s3=20MPa")
    res = signature(AnalyticSimulator(), rows, "platen_friction", (0.5, 1.0), seeds=2)
    peak = {r["test"]: r for r in res if r["observable"] == "peak_axial_stress"}
    assert peak["ucs"]["ln_ratio"]["1"] == pytest.approx(0.45, abs=1e-12)
    assert peak["ucs"]["ln_ratio"]["0.5"] == pytest.approx(0.5 ** 1.3 * 0.45, abs=1e-12)
    assert peak["triaxial"]["ln_ratio"]["1"] == pytest.approx(0.22, abs=1e-12)
    assert peak["ucs"]["baseline"] > 0


def test_synthetic_rows_the_simulation_could_not_measure_are_left_out():
    class Holey(AnalyticSimulator):
        def value(self, point, r):
            return float("nan") if r["observable"] == "poisson_ratio" else super().value(point, r)
    full = synth.synthesize(AnalyticSimulator(), "kirchberg", "standard", {}, 3)
    holey = synth.synthesize(Holey(), "kirchberg", "standard", {}, 3)
    assert len(holey) == len(full) - 4 and all(r["observable"] != "poisson_ratio" for r in holey)
    keep = {r["id"]: r["value"] for r in full}
    assert all(r["value"] == keep[r["id"]] for r in holey)  # same noise draws for the other rows

"""Gap diagnosis: data, selectors, the withheld split, and the statistics on the analytic stand-in."""
import json
import math

import numpy as np
import pytest

from taichi_rock import cli
from taichi_rock.gap.cli import lab_path
from taichi_rock.gap import data, diagnose, report, synth
from taichi_rock.gap.simulators import AnalyticSimulator
from taichi_rock.params import ParameterError


def _rows(effects, seed=1, tests="standard"):
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", tests, effects, seed)
    return sim, rows


def test_selectors_with_units_and_alternatives():
    _, rows = _rows({})
    hi = data.select(rows, "test=triaxial,s3>=20MPa")
    assert {r["s3_pa"] for r in hi} == {20e6, 30e6} and len(hi) == 10
    assert len(data.select(rows, "test=ucs|test=brazilian")) == 6
    assert len(data.select(rows, "observable=K_Ic")) == 1
    assert len(data.select(rows, "s3<10MPa,test=triaxial")) == 0
    for bad, msg in (("", "empty"), ("test", "expected key=value"), ("colour=red", "unknown"),
                     ("s3>=20 furlongs", "unknown unit"), ("test>=ucs", "compares text")):
        with pytest.raises(ParameterError, match=msg):
            data.select(rows, bad)


def test_split_declares_withheld_rows_and_scores_them_once():
    _, rows = _rows({})
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    assert len(cal) + len(held) == len(rows) == 22
    assert all("value" not in c for c in held.conditions)  # conditions visible, values hidden
    n = held.score(lambda rs: len(rs), who="test")
    assert n == 10 and held.log[0]["by"] == "test"
    with pytest.raises(RuntimeError, match="already scored"):
        held.score(lambda rs: 0, who="again")
    with pytest.raises(ParameterError, match="selects no row"):
        data.split(rows, "test=creep-ucs")
    with pytest.raises(ParameterError, match="selects every row"):
        data.split(rows, "rock=kirchberg")


def test_tests_spec_parsing():
    assert len(synth.parse_tests("standard")) == 22
    rows = synth.parse_tests("creep-ucs:lr=0.8/0.85,triaxial:s3=5/15MPa")
    assert [r["load_ratio"] for r in rows[:2]] == [0.8, 0.85] and rows[2]["s3_pa"] == 5e6
    for bad, msg in (("bend", "unknown"), ("triaxial", "needs s3"), ("creep-ucs", "need lr"),
                     ("triaxial:s3=10parsecs", "unknown unit"), ("ucs:colour=1", "KEY=V1/V2")):
        with pytest.raises(ParameterError, match=msg):
            synth.parse_tests(bad)


def test_extended_tests_give_the_ucs_and_triaxial_tests_the_same_observables_and_keep_the_standard_rows():
    ext = synth.parse_tests("extended")
    assert len(ext) == 30 and ext == synth.parse_tests("ucs+,brazilian,cstbd:theta=0,triaxial+:s3=10/20/30MPa")
    per = {t: {r["observable"] for r in ext if r["test"] == t} for t in ("ucs", "triaxial")}
    assert per["ucs"] == per["triaxial"] and len(per["ucs"]) == 7
    with pytest.raises(ParameterError, match="brazilian"):
        synth.parse_tests("brazilian+")
    # the extra rows draw their lab noise from a stream of their own: every standard row keeps its value
    std = {r["id"]: r["value"] for r in _rows({"open_microcracks": 0.5}, seed=6)[1]}
    ext_rows = {r["id"]: r["value"] for r in _rows({"open_microcracks": 0.5}, seed=6, tests="extended")[1]}
    assert len(std) == 22 and len(ext_rows) == 30 and all(ext_rows[i] == v for i, v in std.items())


def test_synthetic_csv_round_trips_through_the_lab_table_loader(tmp_path):
    _, rows = _rows({"platen_friction": 1.0})
    p = tmp_path / "lab.csv"
    synth.write_csv(p, rows)
    back, skipped = data.load_rows(p)
    assert not skipped and len(back) == 22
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


# gap_found: the calibration rows alone show a significant gap. Friction softening's calibration
# signature (UCS and 10 MPa peaks a little low) is absorbed by the knobs: "no significant gap" in
# 5 of 6 lab seeds (1-6) with or without the crack initiation rows (session 21); its gap is in
# the withheld high-confinement rows, which the right effect still closes.
@pytest.mark.parametrize("effect,withhold,gap_found", [("platen_friction", "test=triaxial,s3>=20MPa", True),
                                                       ("friction_softening", "test=triaxial,s3>=20MPa", False),
                                                       ("open_microcracks", "test=ucs", True)])
def test_hidden_effect_is_found_and_closes_the_withheld_gap(effect, withhold, gap_found):
    sim, rows = _rows({effect: 1.0}, seed=3)
    cal, held = data.split(rows, withhold)
    res = diagnose.diagnose(sim, cal, held, progress=lambda m: None)
    assert res["ranking"][0]["effect"] == effect, res["ranking"][:3]
    if gap_found:  # the gap is found (separating it from the placebo may fail)
        assert res["verdict"] != "no significant gap"
    before, after = res["gap_before"]["withheld"], res["gap_after"]["withheld"]
    assert after <= 0.7 * before, (before, after)
    # the withheld rows were scored exactly once, for every candidate
    assert len(res["withheld_log"]) == 1
    assert set(res["residuals"]["withheld_by_candidate"]) >= {c["effect"] for c in res["ranking"]}


def test_twin_truth_is_scored_with_the_candidates_and_sits_near_the_noise_floor():
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    res = diagnose.diagnose(sim, cal, held, truth=("platen_friction", 1.0), progress=lambda m: None)
    tr = res["truth"]
    assert tr["in_emulator"] and tr["effect"] == "platen_friction"
    assert tr["withheld"] < 0.5 * res["gap_before"]["withheld"] and tr["withheld"] < 2.0, (tr, res["gap_before"])
    assert len(res["withheld_log"]) == 1  # the truth went through the one scoring of the withheld rows
    assert diagnose.TRUTH not in res["residuals"]["withheld_by_candidate"]
    few = ["platen_friction", "placebo"]  # (a short candidate list keeps the two checks below cheap)
    ctl = diagnose.diagnose(sim, cal, data.split(rows, "test=triaxial,s3>=20MPa")[1], candidates=few,
                            truth=(None, 0.0), progress=lambda m: None)["truth"]
    assert ctl["withheld"] > tr["withheld"]  # the baseline at the preset misses a platen-friction lab
    unknown = diagnose.diagnose(sim, cal, data.split(rows, "test=triaxial,s3>=20MPa")[1], candidates=few,
                                truth=("loading_rate", 1.0), progress=lambda m: None)["truth"]
    assert unknown == {"effect": "loading_rate", "strength": 1.0, "in_emulator": False}


def test_interpolated_emulator_variance_changes_the_fits_between_design_strengths_only():
    """``emulator_sd="interpolated"`` on the analytic stand-in, a lab made with platen friction at
    0.5: the effect's fit, which moves between the design strengths, changes; a point at a design
    strength (the known answer evaluated at strength 1) scores the same calibration and withheld
    gaps as with ``include`` (the variances agree there), and so does the baseline (strength 0);
    the report names the option, and an unknown value names the valid ones."""
    sim, rows = _rows({"platen_friction": 0.5}, seed=3)
    few = ["platen_friction", "placebo"]
    out = {}
    for mode in ("include", "interpolated"):
        cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
        out[mode] = diagnose.diagnose(sim, cal, held, candidates=few, truth=("platen_friction", 1.0),
                                      emulator_sd=mode, progress=lambda m: None)
        assert out[mode]["emulator_sd"] == mode
    a, b = out["include"], out["interpolated"]
    assert b["truth"]["calibration"] == pytest.approx(a["truth"]["calibration"], rel=1e-12)
    assert b["truth"]["withheld"] == pytest.approx(a["truth"]["withheld"], rel=1e-12)
    assert b["baseline"]["deviance"] == pytest.approx(a["baseline"]["deviance"], rel=1e-9)
    fa, fb = ({c["effect"]: c for c in r["ranking"]}["platen_friction"] for r in (a, b))
    assert 0 < fb["strength"] < 1 and fb["deviance"] != pytest.approx(fa["deviance"], rel=1e-9)
    from taichi_rock.gap import report
    assert "`--emulator-sd interpolated`" in report.markdown(b)
    cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
    with pytest.raises(ParameterError, match="valid: include, interpolated, ignore"):
        diagnose.diagnose(sim, cal, held, candidates=few, emulator_sd="both", progress=lambda m: None)


def test_design_knob_bound_keeps_fits_inside_the_emulator_design():
    """A lab far from the preset (tensile strength x 0.2): with the design bound the baseline stops on the
    hypercube's edge (x/ 1.5) and says so; with the wide bound it goes beyond; a bad value names the option."""
    import math
    sim, rows = _rows({}, seed=4)
    for r in rows:
        if r["observable"] in ("tensile_strength", "K_Ic"):
            r["value"] *= 0.2
    few = ["platen_friction", "placebo"]
    out = {}
    for kb in ("design", "wide"):
        cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
        out[kb] = diagnose.diagnose(sim, cal, held, candidates=few, knob_bound=kb, progress=lambda m: None)
        assert out[kb]["knob_bound"] == kb
    lo = math.log(out["design"]["baseline"]["factors"]["tensile"])
    assert lo == pytest.approx(-diagnose.HALF_WIDTH, abs=1e-6) and "tensile" in out["design"]["baseline"]["knobs_at_bound"]
    assert all(abs(math.log(f)) <= diagnose.HALF_WIDTH + 1e-9 for f in out["design"]["baseline"]["factors"].values())
    assert math.log(out["wide"]["baseline"]["factors"]["tensile"]) < lo - 0.5
    assert out["wide"]["baseline"]["knobs_at_bound"] == []
    from taichi_rock.gap import report
    assert "edge of the emulator's design" in report.markdown(out["design"])
    assert "edge of the emulator's design" not in report.markdown(out["wide"])
    cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
    with pytest.raises(ParameterError, match="knob-bound"):
        diagnose.diagnose(sim, cal, held, knob_bound="tight", progress=lambda m: None)


def test_budget_trims_the_plan_and_refuses_an_impossible_one():
    p = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=None)
    full = p.runs
    small = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=full - 30)
    assert small.runs <= full - 30 and small.fits
    tiny = diagnose.Plan(["stiffness", "tensile"], ["placebo", "platen_friction"], n_conditions=6, budget=5)
    assert not tiny.fits
    sim, rows = _rows({})
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    with pytest.raises(ParameterError, match="budget 5 runs is too small"):
        diagnose.diagnose(sim, cal, held, budget=5, progress=lambda m: None)


def test_cli_synth_and_diagnose_write_the_documented_files(tmp_path, capsys):
    lab = tmp_path / "lab.csv"
    assert cli.main(["gap", "synth", "--simulator", "analytic", "--effect", "platen_friction=1", "--seed", "3",
                     "--out", str(lab)]) == 0
    out = tmp_path / "diag"
    assert cli.main(["gap", "diagnose", "--simulator", "analytic", "--lab", str(lab), "--withhold",
                     "test=triaxial,s3>=20MPa", "--out", str(out), "--no-identify"]) == 0
    d = json.loads((out / "diagnosis.json").read_text())
    for k in ("ranking", "verdict", "gap_before", "gap_after", "noise_floor"):
        assert k in d
    assert {"calibration", "withheld"} <= set(d["gap_before"]) and {"calibration", "withheld"} <= set(d["gap_after"])
    assert all({"effect", "score"} <= set(r) for r in d["ranking"])
    text = (out / "report.md").read_text()
    assert "## Where it lies" in text and "## Which effect" in text and "placebo" in text
    # the table of what the rows can tell apart (on by default, tests/test_gap_identify.py) left out
    assert "tell apart" not in text and d["identifiability"] == {}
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
    assert env["deviance"] == pytest.approx(res["baseline"]["deviance"], abs=0.05)
    assert res["verdict"] == "no significant gap"


def test_gauss_newton_iteration_recentres_the_emulator_and_counts_its_runs():
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    n0 = sim.n_runs
    res = diagnose.diagnose(sim, cal, held, iterations=1, verify_seeds=1, progress=lambda m: None)
    per = 6  # runs (conditions) per parameter set
    assert res["plan"]["iterations"] == 1
    # 3 noise seeds, a hypercube of 4 x 5 knobs + 4 points, 8 candidates (7 physical + placebo) at 2 strengths
    # on 3 seeds each, 2 verification sets, 1 iteration (a new hypercube)
    assert res["plan"]["lhs_points"] == 24 and res["plan"]["effect_seeds"] == 3
    assert sim.n_runs - n0 == res["plan"]["runs"] == per * (3 + 24 + 8 * 2 * 3 + 2 * 1 + 1 * 24)
    # the stand-in is nearly linear in ln(knob factor): recentring changes little, so the emulator is exact
    # there up to the realisation noise of the one verification seed (was < 0.1 absolute: 0.098 with the
    # wide knob bounds, 0.108 with the design bounds; the noise sd of one run is 0.059 here)
    sd = np.array(list(res["noise_floor"]["sim_sd_ln"].values()))
    assert res["emulator_check"]["baseline_rms_ln_error"] < 2.5 * float(np.sqrt(np.mean(sd ** 2)))
    # the report says where the step went and whether its runs kept it
    from taichi_rock.gap import report
    md = report.markdown(res)
    step = res["gauss_newton"]["iterations"][0]
    assert f"- iteration 1: to stiffness x{step['centre']['stiffness']:.3g}" in md
    assert ("kept." if step["kept"] else "not kept.") in md and "Status: " in md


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


def test_regression_emulator_recovers_knob_slopes_effect_changes_and_noise():
    """``diagnose.regress``: exact on noise-free data; with noise of known sd the residual sd
    comes out near it and the slopes within a few standard errors."""
    rng = np.random.default_rng(0)
    n_rows, k = 4, 3
    J = rng.normal(size=(n_rows, k))
    a = rng.normal(size=n_rows)
    d = {"fx": rng.normal(size=n_rows)}
    theta = np.vstack([np.zeros((3, k)), rng.uniform(-0.4, 0.4, size=(16, k)), np.zeros((3, k))])
    groups = [-1] * 19 + [0] * 3
    Y = a + theta @ J.T + np.outer(np.array(groups) == 0, d["fx"])
    obs = ["p", "p", "e", "e"]
    a_, J_, d_, sd, dof = diagnose.regress(Y, theta, groups, ["fx"], obs)
    assert np.allclose(a_, a, atol=1e-12) and np.allclose(J_, J, atol=1e-12) and np.allclose(d_["fx"], d["fx"], atol=1e-12)
    assert dof == 22 - (1 + k + 1) and np.all(sd == diagnose.SD_FLOOR)
    big = np.vstack([theta] * 20)
    gb = groups * 20
    Yn = a + big @ J.T + np.outer(np.array(gb) == 0, d["fx"]) + rng.normal(scale=[0.2, 0.2, 0.05, 0.05],
                                                                            size=(len(gb), n_rows))
    a_, J_, d_, sd, dof = diagnose.regress(Yn, big, gb, ["fx"], obs)
    assert sd[:2] == pytest.approx([0.2, 0.2], rel=0.1) and sd[2:] == pytest.approx([0.05, 0.05], rel=0.1)
    assert np.abs(J_ - J).max() < 0.1 and np.abs(d_["fx"] - d["fx"]).max() < 0.1
    # centred on another point: the same slopes, the intercept moves to the centre
    c = np.array([0.1, -0.2, 0.3])
    a_c, J_c, _, _, _ = diagnose.regress(Y, theta, groups, ["fx"], obs, centre=c)
    assert np.allclose(J_c, J, atol=1e-12) and np.allclose(a_c, a + J @ c, atol=1e-12)


def test_plan_hypercube_is_seeded_and_its_realisations_are_new():
    p = diagnose.Plan(["stiffness", "tensile"], ["placebo"], n_conditions=1, budget=None)
    cube = p.hypercube(0.4)
    assert cube.shape == (12, 2) and np.abs(cube).max() <= 0.4
    assert np.array_equal(cube, diagnose.Plan(["stiffness", "tensile"], ["placebo"], 1, None).hypercube(0.4))
    # Latin hypercube: every one of the 12 strata of each knob holds one point
    strata = np.floor((cube + 0.4) / 0.8 * 12).astype(int)
    assert all(sorted(strata[:, j]) == list(range(12)) for j in range(2))
    with pytest.raises(ParameterError, match="--lhs-points 101: valid range 0-100"):
        diagnose.Plan(["stiffness"], ["placebo"], 1, None, lhs_points=101)
    with pytest.raises(ParameterError, match="--effect-seeds 0: valid range 1-100"):
        diagnose.Plan(["stiffness"], ["placebo"], 1, None, effect_seeds=0)
    seeds = [pt["seed"] for kind, _, pt in p.design_points(0.4) if kind == "knob"]
    others = [pt["seed"] for kind, _, pt in p.design_points(0.4) if kind != "knob"]
    assert len(set(seeds)) == 12 and not set(seeds) & set(others)


def test_the_candidates_realisations_can_be_drawn_anew():
    """--effect-seed-start moves every candidate's design runs onto new realisations (the
    baseline's and the hypercube's stay), keeps them below the hypercube's seeds, and is named in
    the plan only where it is set (the cache's remembered plans of the default stay valid)."""
    def effect_seeds(plan):
        return sorted({pt["seed"] for kind, _, pt in plan.design_points(0.4) if kind == "effect"})

    def others(plan):
        return [(kind, pt["seed"]) for kind, _, pt in plan.design_points(0.4) if kind != "effect"]
    p0 = diagnose.Plan(["stiffness"], ["placebo", "platen_friction"], 1, None, effect_seeds=5)
    p5 = diagnose.Plan(["stiffness"], ["placebo", "platen_friction"], 1, None, effect_seeds=5, effect_seed_start=5)
    assert effect_seeds(p0) == [0, 1, 2, 3, 4] and effect_seeds(p5) == [5, 6, 7, 8, 9]
    assert others(p0) == others(p5) and p0.runs == p5.runs
    assert "effect_seed_start" not in p0.as_dict() and p5.as_dict()["effect_seed_start"] == 5
    assert diagnose.Plan(["stiffness"], ["placebo"], 1, None, effect_seeds=5, effect_seed_start=95).fits
    with pytest.raises(ParameterError, match="--effect-seed-start 96: valid range 0-95 with 5 effect seeds"):
        diagnose.Plan(["stiffness"], ["placebo"], 1, None, effect_seeds=5, effect_seed_start=96)
    with pytest.raises(ParameterError, match="--effect-seed-start -1: valid range 0-97"):
        diagnose.Plan(["stiffness"], ["placebo"], 1, None, effect_seed_start=-1)


def test_new_effect_realisations_change_the_emulated_effect_and_the_report_says_which():
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", "ucs,brazilian,triaxial:s3=10/20/30MPa", {"platen_friction": 1.0}, 3)
    res = {}
    for start in (0, 10):  # withheld rows are scored once per split: one split each
        cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
        res[start] = diagnose.diagnose(sim, cal, held, verify_seeds=0, effect_seed_start=start, progress=lambda m: None)
    sig = {start: np.array([v for row in r["signatures"].values() for v in row.values()
                            if isinstance(v, (int, float))]) for start, r in res.items()}
    assert sig[0].shape == sig[10].shape and not np.allclose(sig[0], sig[10])  # other realisations, another D_e
    assert res[10]["plan"]["effect_seed_start"] == 10 and "effect_seed_start" not in res[0]["plan"]
    assert "on 3 realisations (seeds 10-12)" in report._plan_text(res[10]["plan"])
    assert "(seeds" not in report._plan_text(res[0]["plan"])


def test_an_effect_that_cannot_reach_a_row_changes_it_by_exactly_zero_and_its_runs_count_as_baseline_runs():
    """``regress(acts=...)``: on a row the effect cannot reach (its runs are the baseline's there),
    d = 0 exactly with no variance, and its runs join the baseline's: with no knobs the
    intercept is then the mean of all runs of that row, not of the baseline's alone."""
    rng = np.random.default_rng(1)
    Y = rng.normal(size=(9, 2))  # 3 baseline runs, 6 of the effect; row 1 out of its reach
    theta = np.zeros((9, 0))
    groups = [-1] * 3 + [0] * 6
    acts = np.array([[True, False]])
    a, _, d, sd, _, cov, gsd = diagnose.regress(Y, theta, groups, ["fx"], ["p", "q"], cov=True, group_sd=True,
                                                acts=acts)
    assert d["fx"][1] == 0.0 and np.all(cov[1][1, :] == 0.0) and np.all(cov[1][:, 1] == 0.0)
    assert a[1] == pytest.approx(Y[:, 1].mean(), abs=1e-14) and a[0] == pytest.approx(Y[:3, 0].mean(), abs=1e-14)
    assert d["fx"][0] == pytest.approx(Y[3:, 0].mean() - Y[:3, 0].mean(), abs=1e-14)
    assert cov[1][0, 0] == pytest.approx(1 / 9) and gsd["fx"][1] == sd[1]
    em = diagnose.Emulator(["r0", "r1"], a, sd, np.zeros((2, 0)), {"fx": [d["fx"]]}, (1.0,), cov=cov)
    assert em.var(np.zeros(0), "fx", 1.0)[1] == pytest.approx(em.var(np.zeros(0))[1], abs=1e-15)


def test_a_run_the_design_repeats_on_a_row_counts_once_there():
    """``repeated_runs``: an effect that cannot reach a row runs the baseline there, so its run at
    seed r (at every design strength) is the baseline's noise seed r again; ``regress(keep=...)``
    then fits exactly what the runs without the repeats give (intercept, its variance, the sd)."""
    from taichi_rock.gap.simulators import point
    pts = [point(seed=s) for s in range(3)] + [point(effects={"fx": st}, seed=s) for st in (0.5, 1.0)
                                               for s in range(4)]
    groups = [-1] * 3 + [0] * 4 + [1] * 4
    acts = np.array([[True, False], [True, False]])  # both strengths reach row 0 only
    rep = diagnose.repeated_runs(pts, groups, acts)
    assert not rep[:, 0].any()  # on row 0 every run is its own
    # row 1: seeds 0-2 repeat the noise seeds at both strengths, seed 3 at strength 1 repeats strength 0.5's
    assert [i for i in range(11) if rep[i, 1]] == [3, 4, 5, 7, 8, 9, 10]
    knob = [point(factors={"k": 1.1}, seed=s) for s in (100, 101, 100)]
    assert diagnose.repeated_runs(knob, [-1] * 3, np.zeros((0, 1), bool))[:, 0].tolist() == [False, False, True]
    rng = np.random.default_rng(2)
    y = rng.normal(size=4)  # the baseline at seeds 0-3 on row 1: what every run there measures
    Y = np.column_stack([rng.normal(size=11), np.concatenate([y[:3], y, y])])
    names = [("fx", 0.5), ("fx", 1.0)]
    a, _, d, sd, _, cov = diagnose.regress(Y, np.zeros((11, 0)), groups, names, ["p", "q"], cov=True, acts=acts,
                                           keep=~rep)
    assert a[1] == pytest.approx(y.mean(), abs=1e-14) and cov[1][0, 0] == pytest.approx(1 / 4)
    assert sd[1] == pytest.approx(max(y.std(ddof=1), diagnose.SD_FLOOR))
    a_all, _, _, _, _, cov_all = diagnose.regress(Y, np.zeros((11, 0)), groups, names, ["p", "q"], cov=True, acts=acts)
    assert cov_all[1][0, 0] == pytest.approx(1 / 11)  # counted as 11 realisations: the variance 2.75 x too small


def test_a_creep_law_factor_ties_the_baseline_on_short_term_rows():
    """The environment effect (a factor on the crack velocity) cannot change a UCS, Brazilian,
    K_Ic or triaxial row: fitted on them it is the baseline plus one parameter, Delta AIC +2,
    whatever noise its design runs carry."""
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    res = diagnose.diagnose(sim, cal, held, verify_seeds=0, progress=lambda m: None)
    env = next(r for r in res["ranking"] if r["effect"] == "environment")
    assert env["delta_aic_vs_baseline"] == pytest.approx(2.0, abs=1e-4)


def test_a_failed_design_run_drops_out_of_the_regression_only_where_it_did_not_measure():
    class OneLost(AnalyticSimulator):
        def value(self, point, r):
            if point["seed"] == Plan_seed and r["observable"] == "tensile_strength":  # the row of the fewest dof
                return float("nan")
            return super().value(point, r)
    Plan_seed = diagnose.Plan.lhs_seed(0, 3)  # (the Brazilian row: platen friction and the environment factor
    # cannot reach it, so their runs there repeat the baseline's and count once)
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    full = diagnose.diagnose(sim, cal, held, verify_seeds=0, progress=lambda m: None)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    lost = diagnose.diagnose(OneLost(), cal, held, verify_seeds=0, progress=lambda m: None)
    assert lost["regression_dof"] == full["regression_dof"] - 1
    assert lost["verdict"] == full["verdict"] and lost["ranking"][0]["effect"] == full["ranking"][0]["effect"]


def test_synthetic_specimens_are_merged_into_their_mean_and_weigh_in_by_their_number():
    sim = AnalyticSimulator()
    one = synth.synthesize(sim, "kirchberg", "standard", {}, 4)
    three = synth.synthesize(sim, "kirchberg", "standard", {}, 4, specimens=3)
    assert len(three) == 3 * len(one)  # specimen 0 does not depend on the count:
    assert [(r["id"], r["value"]) for r in three[:len(one)]] == [(r["id"], r["value"]) for r in one]
    merged = data.merge_repeats(three)
    assert len(merged) == len(one) and all(r["n_specimens"] == 3 for r in merged)
    peak = next(r for r in merged if r["id"] == one[0]["id"])
    vals = [r["value"] for r in three if r["id"] == one[0]["id"]]
    assert peak["value"] == pytest.approx(np.mean(vals), rel=1e-12)
    assert peak["scatter"] / peak["value"] == pytest.approx(one[0]["scatter"] / one[0]["value"], rel=1e-12)
    assert data.specimens(peak) == 3 and data.specimens(one[0]) == 1
    # the z-scores of a mean of three are those of one specimen over sqrt(3)
    cal, held = data.split(merged, "test=triaxial,s3>=20MPa")
    fitter = diagnose.Fitter(
        diagnose.Emulator([r["id"] for r in merged], np.zeros(len(merged)), np.full(len(merged), 0.2),
                          np.zeros((len(merged), 0)), {}, ()), cal, np.full(len(cal), 0.05))
    assert fitter.sd == pytest.approx(np.full(len(cal), np.sqrt((0.05 ** 2 + 0.2 ** 2) / 3)))
    assert fitter.sd_run == pytest.approx(np.sqrt(fitter.sd ** 2 + 0.2 ** 2))
    with pytest.raises(ParameterError, match="specimens"):
        synth.synthesize(sim, "kirchberg", "standard", {}, 4, specimens=0)


def test_creep_sensitivity_spans_a_narrow_hypercube_and_lifetimes_have_a_floor():
    """beta_2 sigma ~ 40-80 makes ln t 40-80 x as sensitive to the stress-sensitivity factor as
    to the rate factor: its design half-width is 1/20 of the others'. A lifetime of 1e-40 s
    (failure on loading) counts as the 1 s floor, a missing one too; other values pass."""
    from taichi_rock.gap.simulators import LIFETIME_FLOOR_S, simulated_value
    p = diagnose.Plan(["creep_rate", "creep_sensitivity"], ["placebo"], n_conditions=1, budget=None)
    cube = p.hypercube(0.4)
    assert np.isclose(np.abs(cube[:, 0]).max(), 0.4, atol=0.04) and np.abs(cube[:, 1]).max() <= 0.02 + 1e-12
    assert np.abs(cube[:, 1]).max() > 0.015
    assert simulated_value("lifetime", 1e-40) == LIFETIME_FLOOR_S == simulated_value("lifetime", None) == 1.0
    assert simulated_value("lifetime", 3.5e6) == 3.5e6
    assert np.isnan(simulated_value("peak_axial_stress", None)) and simulated_value("K_Ic", 1e6) == 1e6


def test_emulator_variance_is_the_error_of_the_emulated_mean():
    """``Emulator.var``: the regression's own error at the emulated point. Exact on a design of
    10 baseline runs and 3 runs of one effect at strength 1: var(a) = s^2 / 10 at s = 0,
    var(a + d) = s^2 / 3 at s = 1, and at s = 0.5 the two halves add (0.25 / 10 + 0.25 / 3) s^2.
    A knob marked exact adds nothing away from the centre; another grows like a slope error."""
    rng = np.random.default_rng(1)
    groups = [-1] * 10 + [0] * 3
    theta = np.column_stack([np.r_[np.linspace(-0.4, 0.4, 10), np.zeros(3)],
                             np.r_[np.linspace(0.4, -0.4, 10) ** 2, np.zeros(3)]])
    Y = rng.normal(size=(13, 2))
    a, J, d, sd, dof, cov = diagnose.regress(Y, theta, groups, [("fx", 1.0)], ["p", "q"], cov=True)
    em = diagnose.Emulator(["p", "q"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,), cov=cov, exact=[True, False])
    X = np.column_stack([np.ones(13), theta, np.array(groups) == 0])
    M = np.linalg.inv(X.T @ X)
    for t, e, s, x in [((0, 0), None, 0.0, [1, 0, 0, 0]), ((0, 0), "fx", 1.0, [1, 0, 0, 1]),
                       ((0, 0), "fx", 0.5, [1, 0, 0, 0.5]), ((2.0, 0.1), None, 0.0, [1, 0, 0.1, 0])]:
        assert em.var(np.array(t, float), e, s) == pytest.approx(sd ** 2 * (np.array(x) @ M @ np.array(x)), rel=1e-9)
    # without knobs the design's closed form
    a, J, d, sd, dof, cov = diagnose.regress(Y, np.zeros((13, 0)), groups, [("fx", 1.0)], ["p", "q"], cov=True)
    em = diagnose.Emulator(["p", "q"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,), cov=cov)
    assert em.var([], None, 0.0) == pytest.approx(sd ** 2 / 10, rel=1e-9)
    assert em.var([], "fx", 1.0) == pytest.approx(sd ** 2 / 3, rel=1e-9)
    assert em.var([], "fx", 0.5) == pytest.approx(sd ** 2 * (0.25 / 10 + 0.25 / 3), rel=1e-9)
    assert np.all(diagnose.Emulator(["p", "q"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,)).var([], "fx", 1) == 0)


def test_interpolated_emulator_variance_does_not_dip_between_design_strengths():
    """10 baseline runs, 3 of one effect at 0.5 and 4 at 1, no knobs: the three group means are
    independent (variances 1/10, 1/3, 1/4 of sd^2). The emulated estimate at 0.75 is the mean of
    the two effect groups, variance (1/3 + 1/4) / 4: half of either end's. Interpolated, it is
    (1/3 + 1/4) / 2, the plain one plus w (1 - w)(v_a + v_b); at 0.25 (1/10 + 1/3) / 2 against
    (1/10 + 1/3) / 4; at the design strengths and for the baseline the two agree."""
    rng = np.random.default_rng(2)
    groups = [-1] * 10 + [0] * 3 + [1] * 4
    Y = rng.normal(size=(17, 2))
    names = [("fx", 0.5), ("fx", 1.0)]
    a, J, d, sd, _, cov = diagnose.regress(Y, np.zeros((17, 0)), groups, names, ["p", "q"], cov=True)
    args = (["p", "q"], a, sd, J, {"fx": [d[n] for n in names]}, (0.5, 1.0))
    plain = diagnose.Emulator(*args, cov=cov)
    interp = diagnose.Emulator(*args, cov=cov, interpolate_var=True)
    v = sd ** 2
    assert plain.var([], "fx", 0.75) == pytest.approx(v * (1 / 3 + 1 / 4) / 4, rel=1e-9)
    assert interp.var([], "fx", 0.75) == pytest.approx(v * (1 / 3 + 1 / 4) / 2, rel=1e-9)
    assert plain.var([], "fx", 0.25) == pytest.approx(v * (1 / 10 + 1 / 3) / 4, rel=1e-9)
    assert interp.var([], "fx", 0.25) == pytest.approx(v * (1 / 10 + 1 / 3) / 2, rel=1e-9)
    for e, s in [(None, 0.0), ("fx", 0.5), ("fx", 1.0)]:
        assert interp.var([], e, s) == pytest.approx(plain.var([], e, s), rel=1e-12)
    ss = np.linspace(0.5, 1.0, 11)  # no dip: between the design strengths it runs from one end's to the other's
    vi = np.array([interp.var([], "fx", s) for s in ss])
    assert np.all(np.diff(vi, axis=0) * np.sign(vi[-1] - vi[0]) >= -1e-15)


def test_with_the_emulator_variance_the_known_answer_scores_the_noise_floor():
    """The mean of 3 synthetic specimens against an effect emulated from 3 realisations: with
    the data's sd alone E[z^2] = 2 at the truth (both carry s^2 / 3); with the emulator's
    variance added it is 1 (Monte Carlo over 4000 designs, the noise sd estimated each time)."""
    rng = np.random.default_rng(2)
    groups = [-1] * 27 + [0] * 3
    z_ignore, z_include = [], []
    for _ in range(4000):
        Y = 0.2 * rng.normal(size=(30, 1)) + 0.3 * (np.array(groups) == 0)[:, None]
        a, J, d, sd, _, cov = diagnose.regress(Y, np.zeros((30, 0)), groups, [("fx", 1.0)], ["p"], cov=True)
        em = diagnose.Emulator(["p"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,), cov=cov)
        lab = 0.3 + 0.2 * rng.normal(size=3).mean()
        resid = float(em.ln([], "fx", 1.0)[0] - lab)
        sd_data = float(sd[0]) / np.sqrt(3)
        z_ignore.append(resid / sd_data)
        z_include.append(resid / np.sqrt(sd_data ** 2 + float(em.var([], "fx", 1.0)[0])))
    assert np.mean(np.square(z_ignore)) == pytest.approx(2.0, abs=0.15)
    assert np.mean(np.square(z_include)) == pytest.approx(1.0, abs=0.08)


def test_per_effect_realisation_sd_is_the_spread_of_the_effects_own_runs():
    """``regress(group_sd=True)``: per group, sum of its residuals^2 / (n - 1) per row, pooled
    over the rows of an observable; ``Emulator.sd_at`` interpolates the variance in s from the
    common sd at s = 0. The variance is sum(r^2) / (nu - 2), nu the dof of the pool. Exact on a
    design whose group runs in two rows are 0 +- 1 and 1 +- 3, 4 runs each (per row sum of
    residuals^2 4 and 36 on 3 dof): pooled (4 + 36) / (6 - 2) = 10, apart 4 / 1 and 36 / 1."""
    groups = [-1] * 4 + [0] * 4
    Y = np.array([[0.1, 0.0], [-0.1, 0.0], [0.1, 0.0], [-0.1, 0.0],
                  [1.0, 4.0], [-1.0, -2.0], [1.0, 4.0], [-1.0, -2.0]])
    *_, gsd = diagnose.regress(Y, np.zeros((8, 0)), groups, [("fx", 1.0)], ["p", "p"], group_sd=True)
    assert gsd[("fx", 1.0)] == pytest.approx([10 ** 0.5] * 2)
    a, J, d, sd, dof, cov, gsd = diagnose.regress(Y, np.zeros((8, 0)), groups, [("fx", 1.0)], ["p", "q"], cov=True,
                                                  group_sd=True)
    assert gsd[("fx", 1.0)] == pytest.approx([2.0, 6.0])
    em = diagnose.Emulator(["p", "q"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,), cov=cov, group_sd=gsd)
    assert em.sd_at("fx", 1.0) == pytest.approx(gsd[("fx", 1.0)])
    assert em.sd_at("fx", 0.25) == pytest.approx(np.sqrt(0.75 * sd ** 2 + 0.25 * gsd[("fx", 1.0)] ** 2))
    assert em.sd_at(None, 0.0) is sd and em.sd_at("fx", 0.0) is sd
    assert em.var([], "fx", 1.0) == pytest.approx(gsd[("fx", 1.0)] ** 2 / 4, rel=1e-9)
    # two runs in one row: 1 dof, too few for a spread of its own: the common sd
    *_, gsd = diagnose.regress(Y[:6], np.zeros((6, 0)), groups[:6], [("fx", 1.0)], ["p", "q"], group_sd=True)
    assert gsd[("fx", 1.0)] == pytest.approx(diagnose.regress(Y[:6], np.zeros((6, 0)), groups[:6], [("fx", 1.0)],
                                                              ["p", "q"])[3])


def test_against_its_own_spread_a_scattered_effect_scores_the_noise_floor():
    """The known answer when the effect triples the realisation sd (0.6 against 0.2): judged
    against the pooled sd its E[z^2] is far above 1, against the effect's own spread
    (``sim_sd="per-effect"``: z's denominator from ``Emulator.sd_at``) it is 1 (Monte Carlo over
    3000 designs of 27 baseline and 5 effect runs, the lab the mean of 5 specimens)."""
    rng = np.random.default_rng(3)
    groups = [-1] * 27 + [0] * 5
    g = np.array(groups) == 0
    z_pooled, z_own = [], []
    for _ in range(3000):
        Y = (np.where(g, 0.6, 0.2) * rng.normal(size=32) + 0.3 * g)[:, None]
        a, J, d, sd, _, cov, gsd = diagnose.regress(Y, np.zeros((32, 0)), groups, [("fx", 1.0)], ["p"], cov=True,
                                                    group_sd=True)
        lab = 0.3 + 0.6 * rng.normal(size=5).mean()
        for group_sd, out in ((None, z_pooled), (gsd, z_own)):
            em = diagnose.Emulator(["p"], a, sd, J, {"fx": [d[("fx", 1.0)]]}, (1.0,), cov=cov, group_sd=group_sd)
            s_data = float(em.sd_at("fx", 1.0)[0]) / np.sqrt(5)
            out.append(float(em.ln([], "fx", 1.0)[0] - lab) / np.sqrt(s_data ** 2 + float(em.var([], "fx", 1.0)[0])))
    assert np.mean(np.square(z_pooled)) > 4.0
    assert np.mean(np.square(z_own)) == pytest.approx(1.0, abs=0.25)


def test_twin_summary_scores_the_known_answer_over_effect_trials_and_controls():
    from taichi_rock.gap import twins
    rows = [{"kind": "effect", "ranked_first": True, "right_effect_shrinkage": 0.8, "right_effect_withheld_gap": 1.0,
             "shrink_attainable": True, "truth_calibration_gap": 1.0, "verdict": "explained"},
            {"kind": "effect", "ranked_first": False, "right_effect_shrinkage": 0.1, "right_effect_withheld_gap": 2.0,
             "shrink_attainable": False, "truth_calibration_gap": 7 ** 0.5, "verdict": "unexplained"},
            {"kind": "control", "truth_calibration_gap": 0.5, "verdict": "no significant gap"},
            {"kind": "unlisted", "truth_calibration_gap": None, "verdict": "unexplained"}]
    s = twins.summary(rows)
    assert s["truth_calibration_rms"] == pytest.approx({"effects": 2.0, "controls": 0.5})
    assert (s["ranked_first"], s["shrink_criterion_met"], s["shrink_attainable"], s["controls_no_gap"]) == (1, 1, 1, 1)
    assert twins.summary([])["truth_calibration_rms"] == {"effects": None, "controls": None}


def test_twin_replicates_add_new_synthetic_labs_to_effect_trials_only():
    """``--replicates 3``: each effect trial twice more on lab seeds seed + 20 and seed + 40, no
    lab seed or specimen realisation shared with another trial, the first replicate the trial
    itself; controls and the unlisted cause once."""
    from taichi_rock.gap import synth, twins
    from taichi_rock.params import ParameterError
    one, three = twins.trial_list(1), twins.trial_list(3)
    assert one == twins.TRIALS and three[:len(one)] == one
    effect = [t for t in one if twins._kind(t[0]) == "effect"]
    assert len(three) == len(one) + 2 * len(effect) == 42
    extra = {t[0]: t for t in three[len(one):]}
    for name, eff, withhold, seed in effect:
        assert extra[f"{name}#2"][1:] == (eff, withhold, seed + 20) and extra[f"{name}#3"][3] == seed + 40
    seeds = [t[3] for t in three]
    assert len(set(seeds)) == len(seeds)
    realisations = [synth.specimen_seed(s, j) for s in seeds for j in range(5)]
    assert len(set(realisations)) == len(realisations)
    assert [twins.lab_of(n) for n in ("control-0", "platen_friction@0.5", "out_of_plane@1.0#3")] == [1, 1, 3]
    for bad in (0, 11, 1.5):
        with pytest.raises(ParameterError, match="--replicates"):
            twins.trial_list(bad)


def test_twin_summary_counts_per_lab_with_the_exact_binomial_interval():
    """7 of 8 ranked first over two labs: per lab 4 of 4 and 3 of 4; Clopper-Pearson for 7 / 8
    is [0.4735, 0.9968] (the Beta quantiles B(0.025; 7, 2), B(0.975; 8, 1) = 0.975 ** (1 / 8))."""
    from taichi_rock.gap import twins
    rows = [{"trial": f"e{k}" + ("" if k < 4 else "#2"), "kind": "effect", "ranked_first": k != 6,
             "right_effect_shrinkage": 0.8 if k in (0, 5) else 0.1, "right_effect_withheld_gap": 1.0,
             "verdict": "explained"} for k in range(8)]
    s = twins.summary(rows)
    assert (s["ranked_first"], s["effect_trials"]) == (7, 8)
    assert s["by_lab"] == {1: {"effect_trials": 4, "ranked_first": 4, "shrink_criterion_met": 1},
                           2: {"effect_trials": 4, "ranked_first": 3, "shrink_criterion_met": 1}}
    assert s["ranked_first_ci95"] == pytest.approx([0.4735, 0.975 ** (1 / 8)], abs=1e-4)
    assert twins.rate_ci(0, 0) is None


def test_twin_summary_gives_the_median_fitted_strength_against_the_hidden_one():
    """Fitted 0.25 / 0.5, 0.5 / 1.0, 1.0 / 1.0 and 0.3 / 0.5: ratios 0.5, 0.5, 1, 0.6, median 0.55,
    3 below; emulated 0.5, 0.9, 1.0 (one trial without the Monte Carlo): median 0.9."""
    from taichi_rock.gap import twins
    rows = [{"trial": f"e{k}", "kind": "effect", "ranked_first": True, "strength": h, "right_effect_strength": s,
             "emulated_strength": m, "right_effect_shrinkage": None, "right_effect_withheld_gap": None,
             "verdict": "explained"}
            for k, (h, s, m) in enumerate([(0.5, 0.25, 0.25), (1.0, 0.5, 0.9), (1.0, 1.0, 1.0), (0.5, 0.3, None)])]
    s = twins.summary(rows)["strength_ratio_median"]
    assert s == {"fitted": pytest.approx(0.55), "emulated": pytest.approx(0.9), "fitted_below": 3}
    by = twins.summary(rows)["strength_median_by_hidden"]  # per hidden strength: 0.5 -> 0.25, 0.3; 1 -> 0.5, 1
    assert by == {"fitted": {0.5: pytest.approx(0.275), 1.0: pytest.approx(0.75)},
                  "emulated": {0.5: pytest.approx(0.25), 1.0: pytest.approx(0.95)}}
    text = twins.table([dict(r, withheld="test=ucs", top="x", rank_of_hidden=1, delta_aic_top=-3.0, gap_before_cal=1.0,
                             gap_before_withheld=2.0, gap_after_withheld=1.0, chosen="x") for r in rows], "X", "cmd", 1.0)
    assert ("median over the effect trials: **0.55** (3 of 4 below); median fitted strength at hidden 0.5: "
            "**0.28** (in the emulator's own world, fitted to the noisy copies of each truth: 0.25), at hidden 1: "
            "**0.75** (in the emulator's own world") in text
    assert "| 0.50 / 0.90 |" in text


def test_crack_initiation_stress_is_the_first_failure_of_the_loading_and_recomputed_for_old_runs(tmp_path):
    from taichi_rock.analysis.thresholds import crack_initiation_stress
    from taichi_rock.gap.simulators import DEMSimulator
    stress = [0.0, 10e6, 20e6, 30e6, 40e6, 50e6, 45e6]
    rows = {"axial_stress_pa": stress, "failed_tension": [2, 2, 2, 3, 4, 8, 30], "failed_shear": [0, 0, 0, 0, 1, 4, 9]}
    # 2 contacts failed before loading (e.g. open microcracks) do not count; 10 new ones up to the peak
    assert crack_initiation_stress(rows) == 30e6  # the first new failure (thesis 'a1')
    assert crack_initiation_stress(rows, fraction=0.5) == 50e6  # 5 of the 10
    assert crack_initiation_stress(dict(rows, failed_tension=[2] * 7, failed_shear=[0] * 6 + [5])) is None
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path)
    run = tmp_path / "runs" / "ucs_old"
    run.mkdir(parents=True)
    lines = ["axial_stress_pa,failed_tension,failed_shear"] + [
        f"{s!r},{t},{h}" for s, t, h in zip(stress, rows["failed_tension"], rows["failed_shear"])]
    (run / "curves.csv").write_text("\n".join(lines) + "\n")
    assert sim._from_curves("ucs_old", "crack_initiation_stress_pa", {"options": {}}) == 30e6
    assert sim._from_curves("ucs_old", "peak_stress_pa", {}) is None
    assert sim._from_curves("missing", "crack_initiation_stress_pa", {}) is None


def test_a_ucs_run_s_volumetric_reversal_is_recomputed_from_its_curves_as_the_triaxial_summary_has_it(tmp_path):
    from taichi_rock.gap.simulators import DEMSimulator
    stress = [0.0, 40e6, 80e6, 120e6, 150e6, 140e6]
    # compaction positive: dilatancy from the 4th sample; the value after the peak is not read
    vol = [0.0, 4e-4, 7e-4, 8e-4, 6e-4, 9e-4]
    sim = DEMSimulator("kirchberg", cache_dir=tmp_path)
    run = tmp_path / "runs" / "ucs_vol"
    run.mkdir(parents=True)
    (run / "curves.csv").write_text("axial_stress_pa,volumetric_strain\n"
                                    + "".join(f"{s!r},{v!r}\n" for s, v in zip(stress, vol)))
    assert sim._from_curves("ucs_vol", "volumetric_reversal_stress_pa", {"options": {}}) == 120e6
    assert sim._from_curves("ucs_vol", "volumetric_strain_at_reversal", {"options": {}}) == 8e-4
    (run / "curves.csv").unlink()  # a finished run's value is read once
    assert sim._from_curves("ucs_vol", "volumetric_reversal_stress_pa", {"options": {}}) == 120e6


def test_noise_pool_per_test_separates_the_ucs_and_triaxial_realisation_sd():
    sim, rows = _rows({}, seed=21)
    sds = {}
    for pool in ("observable", "test"):
        cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
        res = diagnose.diagnose(sim, cal, held, candidates=["platen_friction", "placebo"], noise_pool=pool,
                                progress=lambda m: None)
        assert res["noise_pool"] == pool
        sds[pool] = res["noise_floor"]["sim_sd_ln"]
    ucs, tx = "ucs crack_initiation_stress", "triaxial crack_initiation_stress s3=10MPa"
    assert sds["observable"][ucs] == sds["observable"][tx]  # one sd per observable
    assert sds["test"][ucs] != sds["test"][tx]
    assert sds["test"][tx] == sds["test"]["triaxial crack_initiation_stress s3=20MPa"]  # pooled within the test
    cal, held = data.split([dict(r) for r in rows], "test=triaxial,s3>=20MPa")
    with pytest.raises(ParameterError, match="noise-pool"):
        diagnose.diagnose(sim, cal, held, noise_pool="row", progress=lambda m: None)


def test_added_observables_leave_the_other_rows_noise_unchanged(monkeypatch):
    _, rows = _rows({"platen_friction": 0.5}, seed=4)
    new = {r["id"]: r["value"] for r in rows}
    old = {t: tuple(o for o in obs if o not in synth.NOISE_STREAM) for t, obs in synth.OBSERVED.items()}
    monkeypatch.setattr(synth, "OBSERVED", old)
    _, before = _rows({"platen_friction": 0.5}, seed=4)
    assert len(before) == 18 and len(new) == 22
    assert all(new[r["id"]] == r["value"] for r in before)


def _curved_problem(iterations, response=lambda t: math.sinh(3 * t) / 3, lab=-1.5):
    """One knob, two rows, ln y = ln y0 + response(t), lab values at response = ``lab``. The
    default, sinh(3 t) / 3 (slope 1 at the preset, steepening away from it) at -1.5: the linear
    emulator of the preset's hypercube overshoots the optimum t* = asinh(-4.5) / 3 = -0.735 by far."""
    knobs = ["tensile"]
    rows = [{"id": f"r{j}", "observable": "tensile_strength", "value": 10e6 * math.exp(lab), "censored": False,
             "scatter": 0.05 * 10e6 * math.exp(lab)} for j in range(2)]
    plan = diagnose.Plan(knobs, [], 2, None, noise_seeds=0, verify_seeds=0, iterations=iterations)

    def observe(points):
        return np.array([[math.log(10e6) + response(math.log(p["factors"]["tensile"]))] * 2 for p in points])
    theta = plan.hypercube(diagnose.HALF_WIDTH)
    Y = observe([{"factors": {"tensile": math.exp(t[0])}} for t in theta])
    a, J, _, sd, _, cov = diagnose.regress(Y, theta, [-1] * len(theta), [], ["tensile_strength"] * 2, cov=True)
    em = diagnose.Emulator([r["id"] for r in rows], a, sd, J, {}, (1.0,), cov=cov)
    sd_lab = np.array([0.05, 0.05])
    fit = diagnose.Fitter(em, rows, sd_lab, knobs, trust=np.array([diagnose.HALF_WIDTH]))
    step = diagnose.Fitter(em, rows, sd_lab, knobs)
    return plan, knobs, em, fit, step, observe


def test_gauss_newton_backtracks_from_an_overshooting_step_and_stops_when_converged():
    plan, knobs, em, fit, step, observe = _curved_problem(iterations=8)
    dev0 = fit.deviance(np.zeros(1))
    found, log, status = diagnose.gauss_newton(plan, knobs, diagnose.HALF_WIDTH, em, fit, step, observe,
                                               ["tensile_strength"] * 2, progress=lambda m: None)
    t_star = math.asinh(-4.5) / 3
    # the first step goes to the linear emulator's optimum, past t* and to a worse fit: not kept
    assert math.log(log[0]["centre"]["tensile"]) < t_star - 0.2
    assert not log[0]["kept"] and log[0]["deviance_at_centre"] > dev0
    # the next goes half as far, and is kept; every kept design fits better than the one before
    assert log[1]["damping"] == 0.5 and log[1]["kept"]
    kept = [e["deviance_at_centre"] for e in log if e["kept"]]
    assert kept == sorted(kept, reverse=True) and kept[0] < dev0
    # the emulator ends at the last kept design, near t*, and the iterations stop there
    assert status == "converged" and len(found) == len(log) < 8
    assert em.centre[0] == pytest.approx(math.log(next(e for e in reversed(log) if e["kept"])["centre"]["tensile"]))
    # (a linear regression over a hypercube of half-width 0.4 on a curved response is biased by
    # the curvature: its optimum is -0.665 here)
    assert em.centre[0] == pytest.approx(t_star, abs=0.1)
    assert fit.fit()[0][0] == pytest.approx(t_star, abs=0.1)


def test_gauss_newton_without_backtracking_would_have_kept_the_overshoot():
    """The control of the test above: the first step alone (one iteration) is run, found worse and
    not kept, so the emulator stays the preset's and its fit the one before any iteration."""
    plan, knobs, em, fit, step, observe = _curved_problem(iterations=1)
    before = fit.fit()[0]
    found, log, status = diagnose.gauss_newton(plan, knobs, diagnose.HALF_WIDTH, em, fit, step, observe,
                                               ["tensile_strength"] * 2, progress=lambda m: None)
    assert len(found) == 1 and not log[0]["kept"] and status == "iteration limit"
    assert em.centre[0] == 0.0 and fit.fit()[0] == pytest.approx(before)


def test_a_step_not_kept_leaves_the_fits_as_before():
    """A rejected Gauss-Newton step restores the kept emulator: every fit is the same as without
    that step, to the last few digits (``Emulator.restore``: not bit for bit, a known wart)."""
    sim, rows = _rows({"platen_friction": 1.0}, seed=3)
    res = []
    for it in (2, 3):
        cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
        res.append(diagnose.diagnose(sim, cal, held, iterations=it, verify_seeds=1, progress=lambda m: None,
                                     candidates=["platen_friction", "placebo"]))
    assert [e["kept"] for e in res[1]["gauss_newton"]["iterations"]] == [True, True, False]
    assert res[1]["gauss_newton"]["kept_centre"] == res[0]["gauss_newton"]["kept_centre"]
    assert res[1]["baseline"]["chi2"] == pytest.approx(res[0]["baseline"]["chi2"], rel=1e-8)
    for a, b in zip(res[1]["ranking"], res[0]["ranking"]):
        assert a["effect"] == b["effect"]
        assert a["strength"] == pytest.approx(b["strength"], rel=1e-8, abs=1e-10)
        assert a["deviance"] == pytest.approx(b["deviance"], rel=1e-8)


def test_gauss_newton_stops_when_no_shorter_step_fits_better():
    """ln y = ln y0 + 0.3 t - t^2 peaks near the preset (t = 0.15) and the lab lies above it: the
    preset's hypercube sees a slope of 0.3 and points far out, where every shorter and shorter
    step fits worse; after three the iterations stop and the emulator is the preset's again."""
    plan, knobs, em, fit, step, observe = _curved_problem(8, response=lambda t: 0.3 * t - t * t, lab=0.5)
    found, log, status = diagnose.gauss_newton(plan, knobs, diagnose.HALF_WIDTH, em, fit, step, observe,
                                               ["tensile_strength"] * 2, progress=lambda m: None)
    assert status == "no better design" and [e["kept"] for e in log] == [False] * 3 and len(found) == 3
    assert [e["damping"] for e in log] == [1.0, 0.5, 0.25]
    assert em.centre[0] == 0.0

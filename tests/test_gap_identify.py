"""Separability of the candidate effects (``taichi_rock.gap.identify``) against exact answers.

A linear emulator with one knob that scales every row: an effect whose signature lies in the
knob's span is absorbed by recalibration (lambda 0); one orthogonal to it leaves its whole
signature, lambda = sum (delta / sd)^2; an effect with twice the signature at strength 1 is
the first one at strength 0.5 (confounded, P = 1/2)."""
import math

import numpy as np
import pytest

from taichi_rock.gap import diagnose, identify

SD_LAB, SD_SIM = 0.05, 0.1
SD = math.sqrt(SD_LAB ** 2 + SD_SIM ** 2)  # one specimen per row
ORTHO = np.array([0.2, -0.2, 0.2, -0.2, 0.0, 0.0])  # orthogonal to the knob's uniform scale
OTHER = np.array([0.0, 0.0, 0.15, 0.15, -0.15, -0.15])  # orthogonal to both


def _fitter(deltas):
    ids = [f"r{i}" for i in range(6)]
    rows = [{"id": i, "value": 1.0, "censored": False, "observable": "peak_axial_stress"} for i in ids]
    J = np.full((6, 1), 1.0)
    em = diagnose.Emulator(ids, np.zeros(6), np.full(6, SD_SIM), J, {e: [d] for e, d in deltas.items()}, (1.0,))
    return diagnose.Fitter(em, rows, np.full(6, SD_LAB), ["stiffness"], emulator_sd=False)


def _phi(x):
    return 0.5 * (1 + math.erf(x / math.sqrt(2)))


def test_p_beats_is_the_normal_tail_of_the_deviance_difference():
    assert identify.p_beats(4.0, 4.0) == pytest.approx(_phi(1.0), rel=1e-12)
    assert identify.p_beats(-1.0, 4.0) == pytest.approx(_phi(-0.25), rel=1e-12)
    assert identify.p_beats(0.0, 0.0) == 0.5 and identify.p_beats(1.0, 0.0) == 1.0


def test_an_effect_in_the_knobs_span_is_absorbed_and_an_orthogonal_one_is_not():
    deltas = {"inspan": np.full(6, 0.3), "ortho": ORTHO, "twin": 2 * ORTHO, "other": OTHER}
    fit = _fitter(deltas)
    cands = list(deltas)
    absorbed = identify.separability(fit, cands, "inspan", 1.0)["rivals"]["baseline"]
    assert absorbed["lambda"] == pytest.approx(0.0, abs=1e-8) and absorbed["p_beats"] == pytest.approx(0.5, abs=1e-3)
    sep = identify.separability(fit, cands, "ortho", 1.0)
    lam = float(np.sum(np.square(ORTHO / SD)))  # 12.8
    assert sep["rivals"]["baseline"]["lambda"] == pytest.approx(lam, rel=1e-6)
    assert sep["rivals"]["baseline"]["chi2"] == pytest.approx(lam, rel=1e-6)
    assert sep["rivals"]["baseline"]["p_beats"] == pytest.approx(_phi(math.sqrt(lam) / 2), rel=1e-6)
    # "twin" at strength 0.5 is "ortho" at 1: the closest rival, not separable at all
    assert sep["closest"] == "twin" and sep["rivals"]["twin"]["lambda"] == pytest.approx(0.0, abs=1e-8)
    # "other" can do no better than its own strength 0: the baseline's misfit
    assert sep["rivals"]["other"]["lambda"] == pytest.approx(lam, rel=1e-6)
    assert sep["p_beats_all"] == pytest.approx(np.prod([sep["rivals"][c]["p_beats"] for c in ("inspan", "twin", "other")]))


def _exact_p_first(da, db, draws=40000, seed=11):
    """The same ranking computed independently: signatures orthogonal to the knob, so the knob fits
    the same component for both and s = clip(<y, d> / |d|^2, 0, 1) in closed form."""
    rng = np.random.default_rng(seed)
    a, b = da / SD, db / SD  # in z units
    y = a + rng.standard_normal((draws, len(a)))
    y -= y.mean(axis=1, keepdims=True)  # the uniform knob takes the mean

    def dev(d):
        s = np.clip(y @ d / (d @ d), 0.0, 1.0)
        return np.sum(np.square(y - s[:, None] * d), axis=1)
    da, db = dev(a), dev(b)
    tie = np.abs(da - db) <= 1e-7  # both at strength 0: the same model, half a win each
    return float(np.mean(np.where(tie, 0.5, da < db)))


def test_the_monte_carlo_ranking_matches_an_independent_computation():
    """Two candidates with orthogonal signatures, lambda = 1.15 against each other: the share of
    noisy copies in which the truth fits better, by the diagnosis's fits and in closed form. (The
    normal approximation Phi(sqrt(lambda) / 2) = 0.70 lies below it: the bounds of s in [0, 1] let
    the rival, whose best s is 0, fit less of the noise than the truth does.)"""
    da, db = 0.3 * ORTHO, 0.6 * OTHER
    fit = _fitter({"a": da, "b": db})
    cands = ["a", "b"]
    sep = identify.separability(fit, cands, "a", 1.0)
    lam = float(np.sum(np.square(da / SD)))
    assert sep["rivals"]["b"]["lambda"] == pytest.approx(lam, rel=1e-6)
    assert sep["rivals"]["b"]["p_beats"] == pytest.approx(_phi(math.sqrt(lam) / 2), rel=1e-6)
    exact = _exact_p_first(da, db)
    mc = identify.rank_first_probability(fit, cands, "a", 1.0, draws=400, seed=3)
    assert mc["draws"] == 400 and sum(mc["top_counts"].values()) == 400
    assert abs(mc["p_first"] - exact) < 3 * math.sqrt(exact * (1 - exact) / 400), (mc, exact)
    assert exact > sep["rivals"]["b"]["p_beats"] + 0.03
    # the same seed gives the same draws
    assert identify.rank_first_probability(fit, cands, "a", 1.0, draws=50, seed=3) == \
        identify.rank_first_probability(fit, cands, "a", 1.0, draws=50, seed=3)
    with pytest.raises(ValueError, match="draws"):
        identify.rank_first_probability(fit, cands, "a", 1.0, draws=0)


def test_the_monte_carlo_reports_the_truths_own_fitted_strength():
    """The truth's effect refitted to its noisy copies: with a signature orthogonal to the knob,
    s = <y, d> / |d|^2 is normal about the truth (0.5) with sd 1 / |d| in z units (0.31 here),
    so the median is 0.5 and the quartiles 0.5 -+ 0.674 x 0.31 (3 standard errors of 400 draws)."""
    d = 3 * ORTHO
    fit = _fitter({"a": d, "b": 0.6 * OTHER})
    mc = identify.rank_first_probability(fit, ["a", "b"], "a", 0.5, draws=400, seed=5)
    sd = 1 / math.sqrt(float(np.sum(np.square(d / SD))))
    got = mc["strength_fitted"]
    assert got["median"] == pytest.approx(0.5, abs=3 * 1.2533 * sd / 20)
    for q, sign in zip(got["quartiles"], (-1, 1)):
        assert q == pytest.approx(0.5 + sign * 0.6745 * sd, abs=3 * 1.36 * sd / 20)


def test_the_diagnosis_reports_what_its_calibration_rows_can_tell_apart(tmp_path):
    """On the analytic stand-in: platen friction at strength 1 is detectable on the calibration
    rows (UCS, Brazilian, K_Ic, 10 MPa triaxial) with lambda > 50; the placebo, whose emulated
    change is the noise of its 3 realisations, has a tenth of that (P = 0.86 against the
    baseline: the scale of what estimation noise alone makes look separable). The report has
    the table, and the Monte Carlo runs on the known answer."""
    from taichi_rock.gap import data, report, synth
    from taichi_rock.gap.simulators import AnalyticSimulator
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", "standard", {"platen_friction": 1.0}, 3)
    cal, held = data.split(rows, "test=triaxial,s3>=20MPa")
    few = ["platen_friction", "placebo"]
    res = diagnose.diagnose(sim, cal, held, candidates=few, truth=("platen_friction", 1.0), identify=True,
                            identify_draws=3, progress=lambda m: None)
    tab = {(t["effect"], t["strength"]): t for t in res["identifiability"]["table"]}
    assert set(tab) == {(e, s) for e in few for s in (0.5, 1.0)}
    strong, placebo = (tab[(e, 1.0)]["rivals"]["baseline"] for e in few)
    assert strong["p_beats"] > 0.999 and strong["lambda"] > 50
    # the placebo's emulated change is realisation noise (3 runs), taken at face value: small, not zero
    assert placebo["lambda"] < 0.1 * strong["lambda"] and placebo["p_beats"] < 0.9
    mc = res["identifiability"]["rank_first"]
    assert mc["effect"] == "platen_friction" and mc["draws"] == 3
    assert "## What these calibration rows can tell apart" in report.markdown(res)
    off = diagnose.diagnose(sim, cal, data.split(rows, "test=triaxial,s3>=20MPa")[1], candidates=few,
                            progress=lambda m: None)
    assert off["identifiability"] == {} and "tell apart" not in report.markdown(off)
    from taichi_rock.params import ParameterError
    with pytest.raises(ParameterError, match="--identify-draws -1: valid range 0-10000"):
        diagnose.diagnose(sim, cal, held, candidates=few, identify_draws=-1, progress=lambda m: None)


def test_the_up_front_prediction_counts_every_fit_the_diagnosis_makes(monkeypatch):
    """fit_calls (the fits' share of the predicted wall time) against the least_squares calls a
    diagnosis makes, with and without the leave-one-out refits, the table and the Monte Carlo."""
    from taichi_rock.gap import data, synth
    from taichi_rock.gap.simulators import AnalyticSimulator
    real = diagnose.optimize.least_squares
    n = {"calls": 0}

    def counted(*a, **k):
        n["calls"] += 1
        return real(*a, **k)
    monkeypatch.setattr(diagnose.optimize, "least_squares", counted)
    sim = AnalyticSimulator()
    rows = synth.synthesize(sim, "kirchberg", "standard", {}, 2)
    few = ["platen_friction", "placebo"]
    for use, ident, draws in (("test=ucs|test=triaxial", True, 2), ("test=ucs,observable=peak_axial_stress|"
                                                                    "test=triaxial,observable=peak_axial_stress",
                                                                    False, 0)):
        cal, held = data.split(data.select(rows, use), "test=triaxial,s3>=20MPa")
        n["calls"] = 0
        res = diagnose.diagnose(sim, cal, held, candidates=few, identify=ident, identify_draws=draws,
                                progress=lambda m: None)
        kb = len(res["baseline"]["factors"])
        assert n["calls"] == diagnose.fit_calls(len(cal), kb, len(few), 2, 0, ident, draws), (use, len(cal), kb)
        assert res["predicted_wall_s_parts"]["fits"] == pytest.approx(diagnose.LSQ_CALL_S * n["calls"])


def test_the_report_opens_with_the_diagnosis_in_short():
    """``report.in_short``: the rows 2 or more noise units off after calibration (largest first),
    the best candidate with its Delta AIC and significance, its rivals within 2 in AIC (not one
    fitted at strength 0), the withheld gap before and after, and what the rows can detect."""
    from taichi_rock.gap import report
    res = {"verdict": "unexplained",
           "residuals": {"calibration": {"ucs peak": {"baseline": -1.2}, "brazilian": {"baseline": 2.5}},
                         "withheld": {"triaxial s3=30MPa": {"baseline": -3.1}}},
           "ranking": [{"effect": "breakable_grains", "strength": 0.41, "delta_aic_vs_baseline": -0.58},
                       {"effect": "friction_softening", "strength": 0.47, "delta_aic_vs_baseline": 0.27},
                       {"effect": "placebo", "strength": 0.8, "delta_aic_vs_baseline": 1.0},
                       {"effect": "open_microcracks", "strength": 0.0, "delta_aic_vs_baseline": 1.0}],
           "best_effect_p_value": 0.865, "gap_after": {"effect": "breakable_grains", "withheld": 0.84,
                                                       "verified": {"withheld": {"mean": 1.03, "sd": 0.58, "n": 2}}},
           "gap_before": {"withheld": 2.21, "verified": {"withheld": {"mean": 1.58, "sd": 0.13, "n": 2}}},
           "identifiability": {"table": [
               {"effect": e, "strength": s, "rivals": {"baseline": {"p_beats": p}}}
               for e, s, p in (("platen_friction", 0.5, 0.91), ("breakable_grains", 0.5, 0.56),
                               ("breakable_grains", 1.0, 0.63), ("placebo", 1.0, 0.95))]}}
    text = "\n".join(report.in_short(res))
    assert "- Verdict: **unexplained**." in text
    assert ("2 rows are 2 or more noise units off: triaxial s3=30MPa (withheld), model below the lab by 3.1; "
            "brazilian, model above the lab by 2.5.") in text
    assert "**breakable_grains** at strength 0.41, Delta AIC -0.58" in text and "p = 0.86, not significant" in text
    assert "Within 2 of it in AIC (the data barely prefer one to the other): friction_softening (+0.27)." in text
    assert "goes from 1.58 +- 0.13 to 1.03 +- 0.58 with it (real runs, 2 seeds)" in text
    assert "of 3 candidates, platen_friction would beat a recalibrated model" in text
    res["residuals"]["withheld"]["triaxial s3=30MPa"]["baseline"] = 0.4
    res["residuals"]["calibration"]["brazilian"]["baseline"] = 0.3
    del res["gap_after"]["verified"]
    text = "\n".join(report.in_short(res))
    assert "no row is 2 noise units off (the largest: ucs peak, model below the lab by 1.2)" in text
    assert "goes from 2.21 to 0.84 with it (emulated)" in text
    res["identifiability"] = {}
    assert "What these rows can tell" not in "\n".join(report.in_short(res))


def test_within_run_noise_correlation_decorrelates_the_z_of_one_run_and_only_those():
    """``--noise-corr within-run``: exact answers on two runs of two rows each."""
    R = np.array([[1.0, 2.0, 1.0], [2.0, 4.0, -2.0]])  # runs x rows
    C = diagnose.residual_correlation(R)
    assert C[0, 1] == pytest.approx(1.0) and C[0, 2] == pytest.approx(-0.6) and np.allclose(np.diag(C), 1.0)
    rows = [{"test": "ucs", "s3_pa": 0.0, "load_ratio": None, "theta_deg": None},
            {"test": "ucs", "s3_pa": 0.0, "load_ratio": None, "theta_deg": None},
            {"test": "triaxial", "s3_pa": 10e6, "load_ratio": None, "theta_deg": None}]
    assert diagnose.within_run(C, rows)[0, 2] == 0.0 and diagnose.within_run(C, rows)[0, 1] == pytest.approx(1.0)
    ids = ["a", "b", "c", "d"]
    rho = np.array([[1, 0.8, 0, 0], [0.8, 1, 0, 0], [0, 0, 1, -0.5], [0, 0, -0.5, 1.0]])
    em = diagnose.Emulator(ids, np.zeros(4), np.full(4, SD_SIM), np.full((4, 1), 1.0), {}, (1.0,), corr=rho)
    lab = [{"id": i, "value": math.exp(v), "censored": False, "observable": "peak_axial_stress"}
           for i, v in zip(ids, (0.1, -0.05, 0.2, 0.02))]
    # no lab scatter: the z correlation is the realisations' own
    fit = diagnose.Fitter(em, lab, np.zeros(4), ["stiffness"], emulator_sd=False)
    assert np.allclose(fit.zcorr, rho)
    z = fit.z(np.zeros(1))
    assert fit.chi2(np.zeros(1)) == pytest.approx(float(z @ np.linalg.solve(rho, z)), rel=1e-6)
    # lab scatter as large as the realisations': half of each z's variance is correlated
    fit = diagnose.Fitter(em, lab, np.full(4, SD_SIM), ["stiffness"], emulator_sd=False)
    assert np.allclose(fit.zcorr, 0.5 * rho + 0.5 * np.eye(4))
    draws = np.array([fit.noise(np.random.default_rng(k), np.full(4, 2.0)) for k in range(4000)])
    assert np.corrcoef(draws.T)[0, 1] == pytest.approx(0.4, abs=0.04) and np.std(draws) == pytest.approx(2.0, rel=0.05)
    # without it nothing changes: z as it is
    em.corr = None
    fit = diagnose.Fitter(em, lab, np.zeros(4), ["stiffness"], emulator_sd=False)
    assert fit.zcorr is None and fit.chi2(np.zeros(1)) == pytest.approx(float(np.sum(fit.z(np.zeros(1)) ** 2)))


def test_an_unknown_noise_correlation_is_refused_naming_the_option():
    from taichi_rock.gap import data, synth
    from taichi_rock.gap.simulators import AnalyticSimulator
    from taichi_rock.params import ParameterError
    rows = synth.synthesize(AnalyticSimulator(), "kirchberg", "standard", {}, 1)
    cal, held = data.split(rows, "test=ucs")
    with pytest.raises(ParameterError, match="--noise-corr 'per-row'"):
        diagnose.diagnose(AnalyticSimulator(), cal, held, noise_corr="per-row", progress=lambda m: None)

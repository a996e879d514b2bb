"""Where a hidden effect shows most (``taichi_rock.gap.regime``), on the analytic stand-in."""
import math

import numpy as np
import pytest

from taichi_rock.gap import regime, synth, twins
from taichi_rock.gap.data import DEFAULT_COV
from taichi_rock.gap.simulators import AnalyticSimulator, point

DESIGN = {"strengths": (0.5, 1.0), "lhs_points": None, "effect_seeds": 3, "effect_seed_start": 0}
ROWS = synth.parse_tests("standard")


def test_the_noise_free_lab_is_the_geometric_mean_of_the_effects_design_realisations():
    sim = AnalyticSimulator()
    rows = regime.noise_free_lab(sim, ROWS, twins.design_plan(**DESIGN), "breakable_grains", 1.0, 5)
    runs = [sim.observe([point(effects={"breakable_grains": 1.0}, seed=k)], ROWS)[0] for k in range(3)]
    assert [r["id"] for r in rows] == [r["id"] for r in ROWS]
    for r in rows:
        assert r["value"] == pytest.approx(math.exp(np.mean([math.log(v[r["id"]]) for v in runs])), rel=1e-12)
        assert r["scatter"] / r["value"] == pytest.approx(DEFAULT_COV[r["observable"]])
        assert r["n_specimens"] == 5 and not r["censored"]
    with pytest.raises(ValueError, match="no design runs"):
        regime.noise_free_lab(sim, ROWS, twins.design_plan(**DESIGN), "breakable_grains", 0.7, 5)


def test_an_effect_shows_most_where_its_signature_is_and_the_baseline_nowhere():
    """Breakable grains cap the confined peaks (ln y -1.03 at s3 = 20 MPa, -1.06 at 30 in the stand-in,
    Poisson's ratio -2.1 and -5.0): their gap is largest at high confinement and far above the criterion's
    3.2; the baseline's own realisations leave a gap of noise size (< 1) in every regime."""
    sim = AnalyticSimulator()
    regimes = ("test=ucs", regime.HIGH_S3, "test=triaxial")
    bg = regime.regime_gaps(sim, ROWS, DESIGN, "breakable_grains", 1.0, 5, regimes=regimes)
    assert bg["test=triaxial"] is None  # 15 of the 22 rows withheld: 7 left, too few to calibrate 5 knobs on
    assert regime.shows_most(bg) == regime.HIGH_S3 and bg[regime.HIGH_S3] > 3 * regime.ATTAINABLE_G
    base = regime.regime_gaps(sim, ROWS, DESIGN, None, 1.0, 5, regimes=regimes)
    assert all(g < 1.0 for g in base.values() if g is not None)


def test_shows_most_takes_the_largest_gap_skips_regimes_without_enough_rows_and_breaks_ties_in_order():
    assert regime.shows_most({"a": 1.0, "b": None, "c": 2.5, "d": 2.0}) == "c"
    assert regime.shows_most({"a": 2.0, "b": 2.0}) == "a"
    assert regime.ATTAINABLE_G == pytest.approx(math.sqrt(1 / 0.09 - 1))  # sqrt(g^2 + 1) = 1 / 0.3
    # the committed DEM table's breakable grains at 1: 3.68 withheld, 3.66 next (a near tie); 3.04 and 2.12 not
    assert regime.runner_up_share({"a": 3.68, "b": None, "c": 3.66, "d": 2.5}) == pytest.approx(3.66 / 3.68)
    tie = regime.runner_up_share({"a": 2.51, "b": 2.56})
    assert regime.runner_up_share({"a": 3.04, "b": 2.12}) < regime.NEAR_TIE <= tie
    assert regime.runner_up_share({"a": 2.0, "b": None}) is None
    assert regime.runner_up_share({"a": 0.0, "b": 0.0}) is None
    with pytest.raises(ValueError):
        regime.shows_most({"a": None})


def test_the_table_header_marks_a_split_whose_runner_up_regime_is_a_near_tie():
    tied = {"hidden": "breakable_grains", "strength": 1.0, "withheld": regime.HIGH_S3,
            "regime_gaps": {"test=brazilian": 3.66, regime.HIGH_S3: 3.68}}
    clear = {"hidden": "platen_friction", "strength": 1.0, "withheld": "test=ucs",
             "regime_gaps": {"test=ucs": 3.62, regime.HIGH_S3: 2.02}}
    text = twins._split_text([tied, clear])
    assert "breakable_grains@1: `test=triaxial,s3>=20MPa` (brazilian 3.66, triaxial,s3>=20MPa 3.68, a near tie: " \
           "the runner-up at 0.99 of it)" in text
    assert "platen_friction@1: `test=ucs` (ucs 3.62, triaxial,s3>=20MPa 2.02)" in text


def test_twins_reject_an_unknown_split():
    from taichi_rock.params import ParameterError
    with pytest.raises(ParameterError, match="--split"):
        twins.run(AnalyticSimulator(), "/nonexistent/t.md", split="by-hand")


def test_an_interrupted_twin_table_resumes_at_the_first_unfinished_trial_and_reads_what_it_computed(tmp_path,
                                                                                                  monkeypatch):
    """The second call finds both trials finished with the same settings and code: it diagnoses
    nothing (``diagnose`` would raise) and writes the same rows; a changed setting diagnoses again."""
    sim = AnalyticSimulator()
    out = tmp_path / "t.md"
    trials = ["strength_heterogeneity@1.0", "control-0"]
    first = twins.run(sim, out, only=trials, split="shows-most", progress=lambda m: None)
    assert first[0]["withheld"] == regime.shows_most(first[0]["regime_gaps"])

    def no_diagnosis(*a, **k):
        raise AssertionError("a finished trial was diagnosed again")
    monkeypatch.setattr(twins, "diagnose", no_diagnosis)
    monkeypatch.setattr(regime, "diagnose", no_diagnosis)
    said = []
    again = twins.run(sim, out, only=trials, split="shows-most", progress=said.append)
    assert again == first and sum("resumed" in m for m in said) == 2
    with pytest.raises(AssertionError, match="diagnosed again"):  # other settings: not the same trial
        twins.run(sim, out, only=trials[1:], split="shows-most", specimens=2, progress=lambda m: None)

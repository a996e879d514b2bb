"""Study drivers (comparison table, creep series, trend sweep): their data lookups and
pure helpers; the runs themselves are the committed docs the drivers regenerate."""
import math

import pytest

from scenarios import comparison, creep_series, trend_sweep


def test_reference_values_pick_the_right_rows():
    tri20 = next(m for m in comparison.MEASURES["kirchberg"] if m.where.get("s3_pa") == 20e6)
    assert [v for v, _ in comparison.reference_values(tri20, "thesis_lab_data.csv")] == [389.06e6]
    assert [v for v, _ in comparison.reference_values(tri20, "thesis_udec_results.csv")] == [385.06e6]
    kic = next(m for m in comparison.MEASURES["coconino"] if m.observable == "K_Ic")
    assert sorted(v for v, _ in comparison.reference_values(kic, "thesis_lab_data.csv")) == [0.592e6, 0.651e6]
    ldb = next(m for m in comparison.MEASURES["ldb"] if m.observable == "peak_axial_stress")
    assert comparison.reference_values(ldb, "thesis_lab_data.csv") == []  # Table 3.5 is not in the text
    assert comparison._fmt([1e6, 3e6], 1e-6) == "2 +- 1.4"


def test_specs_are_unique_per_seed():
    sp = comparison.specs(["coconino", "kirchberg"], [0, 1, 2], "coarse")
    assert len({s.key() for s in sp}) == len(sp) == 3 * (4 + 7)


def test_lab_creep_tables():
    ucs, cst = creep_series.lab_lifetimes("creep-ucs"), creep_series.lab_lifetimes("creep-cstbd")
    assert [r["load_ratio"] for r in ucs] == [0.73, 0.75, 0.78, 0.81, 0.84, 0.89]
    assert [r["censored"] for r in ucs] == [True, True, True, False, True, False]
    assert [r["lifetime_s"] for r in cst][-1] == 60.0 and sum(r["censored"] for r in cst) == 3


def test_trend_slopes_recover_exact_laws():
    s = [1e6, 2e6, 4e6]
    assert trend_sweep.slope("charles", s, [x ** -16 for x in s]) == pytest.approx(-16)
    assert trend_sweep.slope("hillig-charles", s, [math.exp(-4.5e-6 * x) for x in s]) == pytest.approx(
        -4.5e-6 * 1e6 / math.log(10))
    assert len(trend_sweep.specs()) == 2 * 2 * 5 * 3

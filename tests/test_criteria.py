"""Failure-criterion fits (taichi_rock.analysis.criteria) against Table 3.9 and exact answers."""

import numpy as np
import pytest

from taichi_rock.analysis import criteria

DATA = {"Ki-II": criteria.KIRCHBERG_II, "IL-A": criteria.INDIANA_LIMESTONE_A,
        "IL-B": criteria.INDIANA_LIMESTONE_B}

# Table 3.9: general form (B1, B2, r2), Hoek-Brown (m_i, r2), simple form (B1, r2).
TABLE_3_9 = {
    "Ki-II": dict(general=(35.82, -87.92, 0.998), hoek_brown=(22.34, 0.964), simple=(24.77, 0.969)),
    "IL-A": dict(general=(7.20, -0.08, 1.000), hoek_brown=(5.01, 0.997), simple=(7.17, 1.000)),
    "IL-B": dict(general=(7.07, -0.74, 0.999), hoek_brown=(2.65, 0.939), simple=(6.20, 0.995)),
}


def _close(value, printed, decimals):
    """Within 1 %, or within the table's rounding (half a unit in the last printed digit).

    The rounding allowance matters only for IL-A's B2 = -0.08 (fit: -0.0817).
    """
    return abs(value - printed) <= max(0.01 * abs(printed), 0.5 * 10.0 ** -decimals)


@pytest.mark.parametrize("rock", list(DATA))
def test_table_3_9_general_energy_criterion(rock):
    d = DATA[rock]
    b1, b2, r2 = criteria.fit_energy_criterion(d.sigma3_pa, d.sigma1_pa, d.poisson_ratio, d.ucs_pa)
    t_b1, t_b2, t_r2 = TABLE_3_9[rock]["general"]
    assert _close(b1, t_b1, 2) and _close(b2, t_b2, 2) and _close(r2, t_r2, 3), (b1, b2, r2)


@pytest.mark.parametrize("rock", list(DATA))
def test_table_3_9_simple_energy_criterion(rock):
    d = DATA[rock]
    b1, b2, r2 = criteria.fit_energy_criterion(d.sigma3_pa, d.sigma1_pa, d.poisson_ratio, d.ucs_pa,
                                               simple=True)
    t_b1, t_r2 = TABLE_3_9[rock]["simple"]
    assert b2 == 0.0
    assert _close(b1, t_b1, 2) and _close(r2, t_r2, 3), (b1, r2)


@pytest.mark.parametrize("rock", list(DATA))
def test_table_3_9_hoek_brown(rock):
    d = DATA[rock]
    m_i, r2 = criteria.fit_hoek_brown(d.sigma3_pa, d.sigma1_pa, d.ucs_pa)
    t_m, t_r2 = TABLE_3_9[rock]["hoek_brown"]
    assert _close(m_i, t_m, 2) and _close(r2, t_r2, 3), (m_i, r2)


def test_table_3_8_data_and_groups():
    assert criteria.KIRCHBERG_II.sigma1_pa[0] == criteria.KIRCHBERG_II.ucs_pa
    assert criteria.INDIANA_LIMESTONE.sigma1_pa[0] == criteria.INDIANA_LIMESTONE.ucs_pa
    assert criteria.INDIANA_LIMESTONE_A.sigma3_pa.size == 4       # s3 < 0.5 sc = 22 MPa
    assert criteria.INDIANA_LIMESTONE_B.sigma3_pa.size == 11
    assert np.all(np.diff(criteria.INDIANA_LIMESTONE.sigma1_pa) > 0)
    with pytest.raises(ValueError):
        criteria.KIRCHBERG_II.sigma1_pa[0] = 0.0                   # constants are read-only


def test_fit_is_unit_independent():
    d = criteria.KIRCHBERG_II
    in_pa = criteria.fit_energy_criterion(d.sigma3_pa, d.sigma1_pa, d.poisson_ratio, d.ucs_pa)
    in_mpa = criteria.fit_energy_criterion(d.sigma3_pa / 1e6, d.sigma1_pa / 1e6, d.poisson_ratio,
                                           d.ucs_pa / 1e6)
    # the least-squares minimum is flat in B2 to ~1e-8: round-off alone (the same data in Pa and in
    # MPa) moves the fitted B2 by 1.1e-8 relative with scipy 1.17.1; a unit error moves it by O(1)
    np.testing.assert_allclose(in_pa, in_mpa, rtol=1e-6)


def test_energy_criterion_satisfies_energy_balance_eq_3_21():
    """s1 of Eq. 3.22 makes the stored energy equal (sc^2 + B1 sc s3 + B2 s3^2)/(2E)."""
    sc, mu, b1, b2, e = 150e6, 0.25, 20.0, -10.0, 50e9
    s3 = np.linspace(0, 40e6, 9)
    s1 = criteria.energy_criterion_s1(s3, sc, mu, b1, b2)
    u_stored = (s1 ** 2 + 2 * (1 - mu) * s3 ** 2 - 4 * mu * s1 * s3) / (2 * e)
    u_crit = (sc ** 2 + b1 * sc * s3 + b2 * s3 ** 2) / (2 * e)
    np.testing.assert_allclose(u_stored, u_crit, rtol=1e-12)
    assert s1[0] == sc


def test_fits_recover_exact_parameters():
    sc, mu = 120.0, 0.2
    s3 = np.array([0.0, 5.0, 10.0, 20.0, 30.0, 40.0])
    s1 = criteria.energy_criterion_s1(s3, sc, mu, 12.5, -3.25)
    b1, b2, r2 = criteria.fit_energy_criterion(s3, s1, mu, sc)
    assert b1 == pytest.approx(12.5, rel=1e-9) and b2 == pytest.approx(-3.25, rel=1e-8)
    assert r2 == pytest.approx(1.0, abs=1e-14)
    b1s, _, _ = criteria.fit_energy_criterion(s3, criteria.energy_criterion_s1(s3, sc, mu, 9.0),
                                              mu, sc, simple=True)
    assert b1s == pytest.approx(9.0, rel=1e-10)
    m_i, r2 = criteria.fit_hoek_brown(s3, criteria.hoek_brown_s1(s3, sc, 17.0), sc)
    assert m_i == pytest.approx(17.0, rel=1e-10) and r2 == pytest.approx(1.0, abs=1e-14)


def test_hoek_brown_closed_form():
    # s3 = sc: s1 = sc + sc sqrt(m + 1); m = 8 gives 4 sc.
    assert criteria.hoek_brown_s1(50.0, 50.0, 8.0) == pytest.approx(200.0, rel=1e-15)
    assert criteria.hoek_brown_s1(0.0, 50.0, 8.0) == 50.0


@pytest.mark.parametrize("call, match", [
    (lambda: criteria.fit_energy_criterion([0, 10], [100, 150, 180], 0.2, 100), "equal length"),
    (lambda: criteria.fit_energy_criterion([0, 10, 20], [100, 150, 180], 0.5, 100), "poisson_ratio"),
    (lambda: criteria.fit_energy_criterion([0, 10, 20], [100, 150, 180], 0.2, -100), "sigma_c"),
    (lambda: criteria.fit_energy_criterion([0, -10, 20], [100, 150, 180], 0.2, 100), "s3"),
    (lambda: criteria.fit_energy_criterion([0, 10], [100, 150], 0.2, 100), "s3 > 0"),
    (lambda: criteria.fit_hoek_brown([0, 0], [100, 110], 100), "s3 > 0"),
    (lambda: criteria.fit_hoek_brown([0, 10], [100, 100], 100), "r\\^2"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()

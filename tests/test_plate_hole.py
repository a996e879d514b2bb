"""The finite plate's continuum reference (taichi_rock.analysis.plate_hole) against exact answers.

* W / D = 40 is nearly an infinite plate: the wall values must be Kirsch's (sidewall -(3 - k0) s0,
  crown -(3 k0 - 1) s0, tension positive).
* Any W / D: the stress resultant across the plate's horizontal mid-section (the ligaments beside
  the hole) must carry the vertical pressure on the full width, and across the vertical one the
  horizontal pressure (statics, exact whatever the plate's size).

Measured (W / D = 4, the thesis's tunnel plate, default mesh): wall / Kirsch 1.195 / 1.476 at
k0 = 0, 1.169 / 2.32 at k0 = 0.25, 1.101 / 0.970 at k0 = 0.75, 1.054 / 1.054 at k0 = 1.
"""
import numpy as np
from scipy.integrate import trapezoid
import pytest

from taichi_rock.analysis.plate_hole import FinitePlateHole, unit_plate
from taichi_rock.params import ParameterError


@pytest.mark.parametrize("k0", [0.0, 1.0])
def test_a_large_plate_gives_kirsch_at_the_wall(k0):
    f = unit_plate(40.0, k0)
    assert f.wall("sidewall") == pytest.approx(-(3.0 - k0), rel=0.01)
    assert f.wall("crown") == pytest.approx(-(3.0 * k0 - 1.0), rel=0.01)


def test_the_mid_sections_carry_the_applied_forces():
    W, D, s0, k0 = 4.0, 1.0, 1.0, 0.25
    f = unit_plate(W / D, k0)
    x = np.linspace(0.5 * D, 0.5 * W, 4001)[1:-1]
    pts = np.column_stack([x, np.zeros_like(x)])
    syy = f.stress(pts)[:, 1, 1]
    sxx = f.stress(pts[:, ::-1])[:, 0, 0]  # the same points on the vertical section
    assert trapezoid(syy, x) == pytest.approx(-s0 * 0.5 * W, rel=2e-3)
    assert trapezoid(sxx, x) == pytest.approx(-k0 * s0 * 0.5 * W, rel=2e-3)


def test_the_finite_plate_concentrates_more_than_kirsch():
    """The thesis's plate W0 / D0 = 4 at k0 = 0.25: the sidewall 17 % above Kirsch and the crown's
    small tension (-0.25 s0 in the infinite plate) more than twice Kirsch's."""
    f = unit_plate(4.0, 0.25)
    assert f.wall("sidewall") / -2.75 == pytest.approx(1.169, abs=0.01)
    assert f.wall("crown") / 0.25 == pytest.approx(2.32, abs=0.03)


def test_the_field_scales_and_does_not_depend_on_size():
    """Lengths scale with D and stresses with s0 (the tunnel uses the unit plate so)."""
    big = FinitePlateHole(0.05, 0.0125, 60e6, 0.75)
    unit = unit_plate(4.0, 0.75)
    for where in ("sidewall", "crown"):
        assert big.wall(where) == pytest.approx(60e6 * unit.wall(where), rel=1e-6)
    p = np.array([[0.009, 0.004], [-0.002, 0.011]])
    assert big.tangential(p) == pytest.approx(60e6 * unit.tangential(p / 0.0125), rel=1e-6)


def test_bad_geometry_is_refused():
    with pytest.raises(ParameterError, match="diameter"):
        FinitePlateHole(0.05, 0.06, 1.0, 0.0)
    with pytest.raises(ParameterError, match="width"):
        FinitePlateHole(-0.05, 0.01, 1.0, 0.0)
    with pytest.raises(ParameterError, match="n_theta"):
        FinitePlateHole(0.05, 0.01, 1.0, 0.0, n_theta=100)

"""Slow tests: each lab-test scenario at the thesis resolution (run with ``pytest -m slow``).

Bounds are physical plausibility around the lab values and the seed scatter measured in
docs/comparison.md (Coconino, thesis resolution, seeds 0-2: sigma_c 144 +- 16 MPa, E 30.2 GPa,
nu 0.38, sigma_t 8.4 +- 1.1 MPa, K_Ic 0.88 +- 0.14 MPa m^0.5); they would fail with the
elasticity or the contact law removed (zero or unbounded strength).
"""
import pytest

import scenarios

pytestmark = pytest.mark.slow


def run(name, rock="coconino", **opts):
    return scenarios.get(name)(rock=rock, seed=0, resolution="thesis", options=opts).run(progress=False)


def test_ucs_thesis():
    s = run("ucs")
    assert 100e6 < s["peak_stress_pa"] < 190e6 and 25e9 < s["youngs_modulus_pa"] < 35e9
    assert 0.3 < s["poisson_ratio"] < 0.45 and s["stopped_by"] != "max_axial_strain"


def test_brazilian_thesis():
    s = run("brazilian", diameter_m=0.05)
    assert 5e6 < s["tensile_strength_pa"] < 12e6


def test_cstbd_thesis():
    s = run("cstbd", diameter_m=0.05, alpha=0.3, theta_deg=0.0)
    assert 0.4e6 < s["k_ic_pa_sqrt_m"] < 1.5e6 and abs(s["k_iic_pa_sqrt_m"]) < 0.2 * s["k_ic_pa_sqrt_m"]


def test_triaxial_thesis():
    s = run("triaxial", rock="kirchberg", confining_pa=10e6)
    u = run("ucs", rock="kirchberg")
    assert s["peak_stress_pa"] > u["peak_stress_pa"] + 10e6  # confinement adds at least s3


def test_creep_ucs_thesis():
    s = run("creep-ucs", rock="kirchberg", load_ratio=0.8, checkpoint_every_s=0.0)
    assert s["lifetime_s"] > 0 and s["short_term_load_n_per_m"] > 0

"""Failure-mode statistics (taichi_rock.analysis.failure_modes), the nonlinearity index
(taichi_rock.analysis.nonlinearity) and the fracture-pattern scenario.

The statistics are checked on hand-made contact segments whose failed ones form known
lines, where the answer is exact; the scenario by one coarse two-angle run."""
import json
import math

import numpy as np
import pytest

from taichi_rock.analysis import failure_modes as fm
from taichi_rock.analysis import nonlinearity as nl
from taichi_rock.params import ParameterError

from helpers import rock as make_rock
from helpers import two_squares


def _line(p0, p1, n):
    """n sub-contacts along the straight line p0 -> p1 (one per piece, at its centre)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    f = np.arange(n + 1) / n
    pts = p0 + f[:, None] * (p1 - p0)
    return pts[:-1], pts[1:]


def _geometry(*groups):
    """ContactGeometry and state from groups (p0, p1, state_code)."""
    p0 = np.vstack([g[0] for g in groups])
    p1 = np.vstack([g[1] for g in groups])
    st = np.concatenate([np.full(len(g[0]), g[2]) for g in groups])
    return fm.ContactGeometry.from_segments(p0, p1), st


def _scatter(n, box, seed=0):
    """n short intact segments at random places and orientations inside box (x0, y0, x1, y1)."""
    rng = np.random.default_rng(seed)
    c = rng.uniform(box[:2], box[2:], size=(n, 2))
    a = rng.uniform(0, math.pi, n)
    h = 0.005 * np.column_stack([np.cos(a), np.sin(a)])
    return c - h, c + h, fm.INTACT


def test_state_codes_match_the_contact_law():
    from taichi_rock.laws import contact
    assert (fm.INTACT, fm.TENSION, fm.SHEAR) == (contact.INTACT, contact.TENSION, contact.SHEAR)


# ------------------------------------------------------------------ orientations
def test_orientations_and_histogram_exact():
    vert = _line((0, 0), (0, 3), 3)            # 3 x length 1, parallel to the vertical load
    diag = _line((0, 0), (1, 1), 1)            # length sqrt 2, 45 deg from x: -45 deg from the axis
    steep = _line((0, 0), (-1, math.sqrt(3)), 1)  # 120 deg from x: +30 deg from the axis, length 2
    horiz = _line((0, 0), (4, 0), 4)           # intact, perpendicular to the load
    g, st = _geometry(vert + (fm.TENSION,), diag + (fm.SHEAR,), steep + (fm.TENSION,), horiz + (fm.INTACT,))
    o = fm.failed_contact_orientations(g, st)
    np.testing.assert_allclose(o["tension"]["angle_deg"], [0, 0, 0, 30], atol=1e-12)
    np.testing.assert_allclose(o["shear"]["angle_deg"], [-45], atol=1e-12)
    np.testing.assert_allclose(o["failed"]["length_m"].sum(), 5 + math.sqrt(2))
    h = fm.orientation_histogram(g, st, bin_width_deg=10, within_deg=30)
    tot = 5 + math.sqrt(2)
    assert h["failed"]["fraction_within"] == pytest.approx(5 / tot)  # 0 and 30 deg are within 30
    assert h["tension"]["fraction_within"] == pytest.approx(1.0)
    assert h["shear"]["fraction_within"] == pytest.approx(0.0)
    assert h["shear"]["dominant_angle_deg"] == pytest.approx(-45.0)
    assert h["shear"]["anisotropy"] == pytest.approx(1.0)
    np.testing.assert_allclose(h["tension"]["histogram"], [0.6, 0, 0, 0.4, 0, 0, 0, 0, 0], atol=1e-12)
    assert h["failed"]["histogram"].sum() == pytest.approx(1.0)
    assert h["all"]["fraction_within"] == pytest.approx(5 / (tot + 4))
    assert h["axial_enrichment"] == pytest.approx((5 / tot) / (5 / (tot + 4)))
    # doubled-angle mean of the tension set: 3 x e^{0} + 2 x e^{i 60 deg}
    z = 3 + 2 * np.exp(1j * math.radians(60))
    assert h["tension"]["dominant_angle_deg"] == pytest.approx(0.5 * math.degrees(np.angle(z)))
    assert h["tension"]["anisotropy"] == pytest.approx(abs(z) / 5)
    # a horizontal loading axis turns the same contacts by 90 deg
    hx = fm.orientation_histogram(g, st, axis_angle_deg=0.0)
    assert hx["tension"]["fraction_within"] == pytest.approx(0.0)
    assert hx["all"]["fraction_within"] == pytest.approx(4 / (tot + 4))


def test_orientation_of_an_assembly_edge():
    asm = two_squares(make_rock(), size=0.01)    # one vertical shared edge
    st = np.full(asm.n_subcontacts, fm.TENSION)
    o = fm.failed_contact_orientations(asm, st)
    np.testing.assert_allclose(np.abs(o["failed"]["angle_deg"]), 0.0, atol=1e-9)
    assert o["failed"]["length_m"].sum() == pytest.approx(0.01)
    assert fm.contact_geometry(asm).edge_length_m == pytest.approx(0.01)
    with pytest.raises(ValueError, match="entries"):
        fm.orientation_histogram(asm, st[:-1])


# ------------------------------------------------------------------ Brazilian
def test_crack_distance_from_diameter_exact():
    on = _line((0, -1), (0, 1), 20)
    off = _line((0.5, -0.8), (0.5, 0.8), 16)
    g, st = _geometry(on + (fm.TENSION,), off + (fm.INTACT,))
    d = fm.crack_distance_from_diameter(g, st, radius=1.0)
    assert d["mean"] == pytest.approx(0.0, abs=1e-15)
    assert d["all"] == pytest.approx(0.5 * 1.6 / 3.6)
    g2, st2 = _geometry(on + (fm.INTACT,), off + (fm.SHEAR,))
    assert fm.crack_distance_from_diameter(g2, st2, radius=1.0)["mean"] == pytest.approx(0.5)
    assert fm.crack_distance_from_diameter(g2, st2, radius=2.0)["mean"] == pytest.approx(0.25)
    assert fm.crack_distance_from_diameter(g2, st2, radius=1.0, mode="tension")["count"] == 0
    # horizontal loading axis: distance is |y|
    g3, st3 = _geometry(_line((-1, 0.25), (1, 0.25), 10) + (fm.TENSION,))
    assert fm.crack_distance_from_diameter(g3, st3, axis_angle_deg=0.0, radius=1.0)["mean"] == pytest.approx(0.25)


# ------------------------------------------------------------------ CSTBD notch tips
def test_mts_kink_angle():
    assert fm.mts_kink_angle_deg(1.0, 0.0) == 0.0
    assert fm.mts_kink_angle_deg(0.0, 1.0) == pytest.approx(-math.degrees(2 * math.atan(math.sqrt(2) / 2)))
    assert fm.mts_kink_angle_deg(0.0, 1.0) == pytest.approx(-70.5288, abs=1e-4)
    assert fm.mts_kink_angle_deg(-2.0, 1.0) == fm.mts_kink_angle_deg(0.0, 1.0)  # closed crack
    assert fm.mts_kink_angle_deg(0.0, -1.0) == pytest.approx(70.5288, abs=1e-4)
    assert math.isnan(fm.mts_kink_angle_deg(-2.0, 1e-16))  # theta = 90: nothing drives a kink
    for ki, kii in ((1.0, 0.3), (0.4, 1.0), (2.0, -0.7)):
        t = math.radians(fm.mts_kink_angle_deg(ki, kii))
        assert ki * math.sin(t) + kii * (3 * math.cos(t) - 1) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("theta,kink", [(30.0, 40.0), (60.0, -70.0), (0.0, 0.0)])
def test_notch_tip_crack_angle_exact(theta, kink):
    a = 1.0
    th = math.radians(theta)
    d = np.array([-math.sin(th), math.cos(th)])
    k = math.radians(kink)
    u = np.array([d[0] * math.cos(k) - d[1] * math.sin(k), d[0] * math.sin(k) + d[1] * math.cos(k)])
    groups = []
    for sg in (+1, -1):                       # point-symmetric pair of tip cracks
        tip = sg * a * d
        groups.append(_line(tip + sg * 0.02 * u, tip + sg * 0.6 * u, 29) + (fm.TENSION,))
        far = tip - sg * 0.5 * d + sg * 0.5 * np.array([d[1], -d[0]])  # beyond the radius: ignored
        groups.append(_line(far, far + 0.1 * d, 5) + (fm.SHEAR,))
    groups.append(_scatter(200, (-1.5, -1.5, 1.5, 1.5)))
    g, st = _geometry(*groups)
    r = fm.notch_tip_crack_angle(g, st, (0, 0), 2 * a, theta)       # radius 0.4 a
    assert r["radius_m"] == pytest.approx(0.4)
    for tip in r["tips"]:
        assert tip["kink_angle_deg"] == pytest.approx(kink, abs=1e-9)
        assert tip["linearity"] == pytest.approx(1.0)
        assert tip["ray_kink_angle_deg"] == pytest.approx(kink, abs=1e-9)
        assert tip["coherence"] == pytest.approx(1.0)
        assert tip["count"] > 5
        line = theta + kink                   # crack direction from the loading axis, as a line
        assert tip["angle_from_axis_deg"] == pytest.approx((line + 90) % 180 - 90, abs=1e-9)
    assert r["mean_abs_kink_deg"] == pytest.approx(abs(kink), abs=1e-9)
    assert r["mean_kink_deg"] == pytest.approx(kink, abs=1e-9)
    np.testing.assert_allclose(r["tips"][0]["tip"], a * d)
    # nothing failed near the tips
    none = fm.notch_tip_crack_angle(g, np.zeros_like(st), (0, 0), 2 * a, theta)
    assert math.isnan(none["mean_abs_kink_deg"]) and none["tips"][0]["count"] == 0


def test_notch_tip_crack_that_starts_behind_the_tip():
    """A crack leaving the notch flank just behind a blunt tip at 70 deg to the notch: the
    principal direction finds the 70 deg, the ray from the tip is pulled backwards."""
    a, theta = 1.0, 90.0                       # horizontal notch; T+ = (-1, 0), continuation -x
    k = math.radians(-70.0)
    d = np.array([-1.0, 0.0])
    u = np.array([d[0] * math.cos(k) - d[1] * math.sin(k), d[0] * math.sin(k) + d[1] * math.cos(k)])
    start = np.array([-1.0, 0.0]) + np.array([0.1, 0.02])   # 0.1 behind the tip, on the flank
    g, st = _geometry(_line(start, start + 0.5 * u, 25) + (fm.TENSION,))
    tip = fm.notch_tip_crack_angle(g, st, (0, 0), 2 * a, theta, radius=0.6)["tips"][0]
    assert tip["kink_angle_deg"] == pytest.approx(-70.0, abs=1e-9)
    assert tip["ray_kink_angle_deg"] < -75.0


def test_crack_notch_intersection_exact():
    # horizontal notch (theta = 90): along x from -0.5 to 0.5; s = -x
    a, R = 0.5, 1.0
    centre_crack = _line((0.2, -1.0), (0.2, 1.0), 100)   # crosses the notch at x = 0.2
    tip_crack = _line((-0.5, 0.0), (-0.5, 0.9), 45)      # leaves the tip x = -0.5 upwards
    stub = _line((0.52, 0.0), (0.56, 0.0), 2)            # tip damage that goes nowhere
    g, st = _geometry(centre_crack + (fm.TENSION,), tip_crack + (fm.SHEAR,), stub + (fm.TENSION,),
                      _scatter(100, (-0.9, -0.9, 0.9, 0.9)))
    r = fm.crack_notch_intersection(g, st, (0, 0), 2 * a, 90.0, radius=R, band=0.1, link=0.05)
    assert r["n_cracks"] == 2
    got = sorted((round(x["s_over_a"], 12), round(x["length_m"], 12)) for x in r["intersections"])
    assert got == [(-0.4, 0.2), (1.0, 0.1)]                # 10 and 5 in-band sub-contacts of 0.02
    assert r["mean_abs_s_over_a"] == pytest.approx((0.4 * 0.2 + 1.0 * 0.1) / 0.3)
    assert r["reach_m"] == pytest.approx(0.25)
    # only the crack through the notch's centre region
    st2 = st.copy()
    st2[100:145] = fm.INTACT
    r2 = fm.crack_notch_intersection(g, st2, (0, 0), 2 * a, 90.0, radius=R, band=0.1, link=0.05)
    assert r2["n_cracks"] == 1 and r2["mean_abs_s_over_a"] == pytest.approx(0.4)
    # the stub alone is not a crack from the notch
    st3 = np.zeros_like(st)
    st3[145:147] = fm.TENSION
    r3 = fm.crack_notch_intersection(g, st3, (0, 0), 2 * a, 90.0, radius=R, band=0.1, link=0.05)
    assert r3["n_cracks"] == 0 and math.isnan(r3["mean_abs_s_over_a"])


def test_failed_clusters():
    lab = fm.failed_clusters([[0, 0], [0.9, 0], [1.8, 0], [5, 0]], 1.0)
    assert lab[0] == lab[1] == lab[2] != lab[3]


# ------------------------------------------------------------------ shear band
@pytest.mark.parametrize("beta", [30.0, -45.0, 0.0])
def test_shear_band_finds_the_line(beta):
    e = np.array([math.cos(math.radians(90 + beta)), math.sin(math.radians(90 + beta))])
    c = np.array([0.5, 1.0])
    band = _line(c - 0.45 * e, c + 0.45 * e, 45)
    # intact background, point-symmetric about c so that the centroid of all contacts is c
    bg = _scatter(150, (0.0, 0.0, 1.0, 2.0), seed=3)
    bg2 = (2 * c - bg[0], 2 * c - bg[1], fm.INTACT)
    g, st = _geometry(band + (fm.SHEAR,), bg, bg2)
    r = fm.shear_band(g, st, half_width=0.005)
    assert r["best"]["angle_deg"] == pytest.approx(beta)
    assert r["best"]["fraction"] == pytest.approx(1.0)
    assert r["best"]["offset_m"] == pytest.approx(0.0, abs=1e-9)
    assert r["best"]["enrichment"] > 3  # the failed line is 0.9 of the 3.9 m of contacts
    np.testing.assert_allclose(r["centroid_m"], c, atol=1e-12)
    if beta == 0.0:
        assert r["axial"]["angle_deg"] == 0.0 and r["inclined_over_axial"] < 0.5
    else:
        assert r["inclined"]["angle_deg"] == pytest.approx(beta) and r["inclined_over_axial"] > 2
    # a parallel band moved sideways by 0.2 m
    g2, st2 = _geometry((band[0] + 0.2 * np.array([-e[1], e[0]]), band[1] + 0.2 * np.array([-e[1], e[0]]),
                         fm.TENSION), bg, bg2)
    r2 = fm.shear_band(g2, st2, half_width=0.005)
    assert r2["best"]["angle_deg"] == pytest.approx(beta)
    # offsets are from the centroid of all contacts, which the moved line drags by 0.2 x 0.9 / 3.9
    assert r2["best"]["offset_m"] == pytest.approx(0.2 * (1 - 0.9 / 3.9), abs=1e-9)


# ------------------------------------------------------------------ nonlinearity
def test_nonlinearity_linear_is_zero():
    e = np.linspace(1e-5, 1e-3, 50)
    s = 60e9 * e
    s_post = np.concatenate([s, [0.5 * s[-1]]])       # a post-peak drop is ignored
    assert nl.chord_area_index(e, s) == pytest.approx(0.0, abs=1e-12)
    assert nl.secant_tangent_index(e, s) == pytest.approx(0.0, abs=1e-12)
    assert nl.chord_area_index(np.append(e, 1.1e-3), s_post) == pytest.approx(0.0, abs=1e-12)
    # a straight line that does not pass through the origin is not linear from the origin
    assert nl.chord_area_index(e, s + 5e6) > 0
    assert nl.chord_area_index(e, s + 5e6, origin=False) == pytest.approx(0.0, abs=1e-12)


def test_nonlinearity_bilinear_exact():
    e = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.2, 1.6, 1.8])
    s = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0, 0.7])  # slope 1 to 0.8, then 0.25 to the peak
    assert nl.chord_area_index(e, s) == pytest.approx((1.04 - 0.8) / 0.8)
    assert nl.secant_tangent_index(e, s) == pytest.approx(1 - 0.625)
    d = nl.nonlinearity_indices(e, s)
    assert d["secant_modulus_at_peak_pa"] == pytest.approx(0.625) and d["pre_peak_samples"] == 7


def test_nonlinearity_smooth_curves():
    x = np.linspace(0, 1, 4001)
    for n in (0.5, 0.8):
        assert nl.chord_area_index(x, x ** n) == pytest.approx((1 - n) / (1 + n), rel=2e-3)
    assert nl.chord_area_index(x, 2 * x - x * x) == pytest.approx(1 / 3, rel=1e-5)
    assert nl.secant_tangent_index(x, 2 * x - x * x, window=0.01) == pytest.approx(1 - 1 / math.sqrt(2), abs=1e-3)
    with pytest.raises(ValueError):
        nl.chord_area_index([0.0, 1.0], [0.0, 0.0])


def test_single_mineral_rock():
    from taichi_rock import rocks
    ldb = rocks.load("ldb")
    bt = nl.single_mineral_rock(ldb, "biotite")
    assert [m.name for m in bt.minerals] == ["biotite"] and bt.minerals[0].volume_fraction == 1.0
    assert bt.contact_for(0, 0) == ldb.minerals[ldb.mineral_index("biotite")].contact
    assert bt.grain_edge_m == ldb.grain_edge_m and bt.contact_pairs == ()
    assert nl.single_mineral_rock(ldb, "plagioclase").minerals[0].youngs_modulus_pa == pytest.approx(69e9)
    with pytest.raises(ParameterError, match="no mineral"):
        nl.single_mineral_rock(ldb, "olivine")


# ------------------------------------------------------------------ scenario
def test_fracture_pattern_options_are_checked():
    import scenarios
    cls = scenarios.get("fracture-pattern")
    assert cls.parse_angles("0, 19.5,90") == [0.0, 19.5, 90.0]
    for bad in ("abc", "100", "", "30,30"):
        with pytest.raises(ParameterError, match="angles_deg"):
            cls(options={"angles_deg": bad})
    sc = cls()
    assert sc.rock.name == "eibenstock" and sc.opts["alpha"] == 0.61 and sc.angles[-1] == 90.0


def test_fracture_pattern_coarse_two_angles(tmp_path):
    import scenarios
    from taichi_rock import io
    # a faster platen than the default keeps this smoke test short; it also checks that the
    # CSTBD options pass through
    sc = scenarios.get("fracture-pattern")(resolution="coarse", seed=0,
                                           options={"angles_deg": "0,90", "axial_strain_per_step": 2e-7})
    s = sc.run(out=tmp_path, progress=False)
    assert [r["theta_deg"] for r in s["per_angle"]] == [0.0, 90.0]
    top = json.loads((tmp_path / "summary.json").read_text())
    assert top["scenario"] == "fracture-pattern" and len(top["per_angle"]) == 2
    table = io.read_curves(tmp_path / "fracture_pattern.csv")
    np.testing.assert_allclose(table["theta_deg"], [0, 90])
    for r in s["per_angle"]:
        sub = io.read_summary(tmp_path / r["folder"])  # CSTBD's own outputs
        assert sub["scenario"] == "cstbd" and sub["theta_deg"] == r["theta_deg"] and sub["alpha"] == 0.61
        assert sub["options"]["axial_strain_per_step"] == 2e-7 and sub["options"]["diameter_m"] == 0.0741
        assert r["peak_load_n_per_m"] == sub["peak_load_n_per_m"] > 0
        assert r["lab_specimens"] == 2 and r["lab_load_n_per_m_mean"] > 0
    r0, r90 = s["per_angle"]
    assert r0["k_i_pa_sqrt_m"] > 0 and r0["k_ii_pa_sqrt_m"] == 0.0 and r90["k_i_pa_sqrt_m"] < 0
    assert r0["mts_kink_angle_deg"] == 0.0 and math.isnan(r90["mts_kink_angle_deg"])
    # theta = 0: the cracks run along the loading diameter, much closer than chance
    d = r0["crack_distance_from_diameter"]
    assert d["mean"] < 0.5 * d["all_contacts"]


def test_load_path_by_orientation_exact():
    # two vertical (along the load) contacts, failed; three horizontal ones, intact, one of them
    # twice as long; a 45 deg one failed
    p0 = [(0, 0), (1, 0), (0, 0), (0, 1), (0, 2), (0, 0)]
    p1 = [(0, 1), (1, 1), (1, 0), (1, 1), (2, 2), (1, 1)]
    g = fm.ContactGeometry.from_segments(p0, p1)
    state = [2, 1, 0, 0, 0, 2]
    sn = np.array([-1.0, -3.0, -10.0, -20.0, -40.0, -5.0])
    r = fm.load_path_by_orientation(g, state, sn, bin_width_deg=30.0)
    b0, b1, b2 = r["bins"]
    assert b0["intact_fraction"] == 0.0 and b0["failed_normal_stress_pa"] == pytest.approx(-2.0)
    assert math.isnan(b0["intact_normal_stress_pa"])
    assert b1["length_m"] == pytest.approx(math.sqrt(2)) and b1["intact_fraction"] == 0.0
    assert b2["intact_fraction"] == 1.0
    assert b2["intact_normal_stress_pa"] == pytest.approx((-10 - 20 - 80) / 4.0)  # length-weighted
    assert r["intact_fraction_along"] == 0.0 and r["intact_fraction_across"] == 1.0
    assert r["locked_columns"] == float("inf")
    with pytest.raises(ValueError, match="normal_stress has 2 entries"):
        fm.load_path_by_orientation(g, state, sn[:2])

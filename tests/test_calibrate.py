"""Calibration: target parsing, preset scaling (exact elastic scaling), TOML round trip,
and (slow) an end-to-end fit of E and nu."""
import math

import numpy as np
import pytest

from taichi_rock import calibrate as cal
from taichi_rock import rocks
from taichi_rock.params import ParameterError


def test_parse_targets_units_and_errors():
    t = cal.parse_targets("sigma_c=118MPa,E=24.8GPa,nu=0.392,K_Ic=0.59MPa*m^0.5", "coconino")
    assert t == {"sigma_c": 118e6, "E": 24.8e9, "nu": 0.392, "K_Ic": 0.59e6}
    assert cal.parse_targets("lab", "kirchberg")["sigma_c"] == 193.35e6
    assert cal.parse_targets("E,nu", "coconino") == {"E": 24.8e9, "nu": 0.392}
    for bad, msg in (("E=-3GPa", "positive"), ("E=3furlongs", "unit"), ("Q=3", "unknown"), ("lab", "no shipped"),
                     ("E=abc", "number")):
        with pytest.raises(ParameterError, match=msg):
            cal.parse_targets(bad, "ldb")


def test_scaled_preset_applies_every_factor_to_every_mineral_and_pair():
    d, _ = rocks.load_dict("ldb")
    f = {"stiffness": 2.0, "shear_ratio": 0.5, "tensile": 1.5, "cohesion": 0.8, "friction": 1.2}
    s = cal.scaled_preset(d, f)
    for m0, m1 in zip(d["minerals"], s["minerals"]):
        for k in ("bulk_modulus_pa", "shear_modulus_pa", "youngs_modulus_pa"):
            if k in m0:
                assert m1[k] == pytest.approx(2.0 * m0[k])
    for c0, c1 in [(a["contact"], b["contact"]) for a, b in zip(d["minerals"], s["minerals"])] + \
            list(zip(d["contact_pairs"], s["contact_pairs"])):
        assert c1["normal_stiffness_pa_per_m"] == pytest.approx(2.0 * c0["normal_stiffness_pa_per_m"])
        assert c1["shear_stiffness_pa_per_m"] == pytest.approx(1.0 * c0["shear_stiffness_pa_per_m"])
        assert c1["tensile_strength_pa"] == pytest.approx(1.5 * c0["tensile_strength_pa"])
        assert c1["cohesion_pa"] == pytest.approx(0.8 * c0["cohesion_pa"])
        assert math.tan(math.radians(c1["friction_angle_deg"])) == pytest.approx(
            1.2 * math.tan(math.radians(c0["friction_angle_deg"])))
    r = rocks.from_dict(__import__("tomllib").loads(rocks.dumps(s)))  # valid preset after a TOML round trip
    assert len(r.minerals) == 4 and d["minerals"][0]["contact"] != s["minerals"][0]["contact"]


def test_halving_stress_knob_and_triaxial_targets():
    d, _ = rocks.load_dict("kirchberg")
    with pytest.raises(ParameterError, match="knob halving_stress .* has none"):
        cal.scaled_preset(d, {"halving_stress": 0.5})
    d["friction_halving_stress_pa"] = 4e8
    s = cal.scaled_preset(d, {"halving_stress": 0.5, "friction": 1.1})
    assert s["friction_halving_stress_pa"] == 2e8 and rocks.from_dict(s).friction_halving_stress_pa == 2e8
    t = cal.parse_targets("lab", "kirchberg")
    assert (t["sigma_1_10MPa"], t["sigma_1_20MPa"], t["sigma_1_30MPa"]) == (312.09e6, 389.06e6, 417.02e6)
    assert cal.parse_targets("sigma_1_20MPa=400MPa", "kirchberg") == {"sigma_1_20MPa": 400e6}
    assert cal.parse_targets("sigma_c", "kirchberg-calibrated-confined") == {"sigma_c": 193.35e6}
    assert cal.base_rock("/x/kirchberg-calibrated.toml") == cal.base_rock("kirchberg") == "kirchberg"
    # recalibrating a calibrated preset never overwrites the other calibrated preset of that rock
    assert cal.calibrated_name("kirchberg") == "kirchberg-calibrated"
    assert cal.calibrated_name("kirchberg-calibrated-confined") == "kirchberg-calibrated-confined"
    assert "friction" in cal.default_knobs({"sigma_c": 1.0, "sigma_1_10MPa": 1.0})
    specs = cal._specs("kirchberg.toml", "kirchberg", ["sigma_c", "sigma_1_10MPa", "sigma_1_30MPa"], (0,), "coarse")
    assert sorted((s.scenario, s.options.get("confining_pa")) for s in specs) == [
        ("triaxial", 10e6), ("triaxial", 30e6), ("ucs", None)]
    rows = [{"peak_stress_pa": {None: 1.0, 10e6: 2.0, 30e6: 3.0}[s.options.get("confining_pa")]} for s in specs]
    assert cal._observe(rows, specs, ["sigma_c", "sigma_1_10MPa", "sigma_1_30MPa"], "kirchberg") == {
        "sigma_c": 1.0, "sigma_1_10MPa": 2.0, "sigma_1_30MPa": 3.0}


def test_grain_scale_scales_every_grain_size_and_the_default_d1():
    d, _ = rocks.load_dict("kirchberg")
    s = cal.scaled_preset(d, {**{k: 1.0 for k in cal.KNOBS}, "grain_scale": 0.5})
    assert (s["grain_edge_m"], s["zone_edge_m"], s["coarse_grain_edge_m"]) == pytest.approx(
        (0.5 * d["grain_edge_m"], 0.5 * d["zone_edge_m"], 0.5 * d["coarse_grain_edge_m"]))
    d.pop("grain_edge_m"), d.pop("zone_edge_m")  # absent: the 2 mm default is scaled
    assert cal.scaled_preset(d, {**{k: 1.0 for k in cal.KNOBS}, "grain_scale": 0.5})["grain_edge_m"] == 0.001


def test_stiffness_factor_scales_elastic_response_exactly():
    """Linear elasticity: all grain moduli and contact stiffnesses x f => every stress x f at
    the same strain. Checked on a coarse specimen under a fixed small platen strain."""
    from taichi_rock import geometry
    from taichi_rock.loading import Loading, flat_platens
    from taichi_rock.model import Model
    from taichi_rock.solver import Solver
    d, _ = rocks.load_dict("coconino")
    loads = []
    for f in (1.0, 3.0):
        rock = rocks.from_dict(cal.scaled_preset(d, {"stiffness": f}))
        asm = geometry.build(geometry.rectangle(0.02, 0.04), rock, seed=3, d1=0.005)
        model = Model(asm, Loading(platens=flat_platens(asm, 0.0), fixed={int(asm.nodes_tagged("bottom")[0]): 1}))
        s = Solver(model)
        for k in (0, 1):
            s.set_platen_velocity(k, 1e-9 * 0.04)
        s.advance(2000)
        for k in (0, 1):
            s.set_platen_velocity(k, 0.0)
        s.relax(1e-9, 40000, watch_failures=False)
        loads.append(0.5 * (s.platen_load(0) + s.platen_load(1)))
    assert loads[1] / loads[0] == pytest.approx(3.0, rel=1e-5)


@pytest.mark.slow
def test_calibration_fits_e_and_nu(tmp_path):
    targets = {"E": 20e9, "nu": 0.30}
    r = cal.calibrate("coconino", targets, resolution="coarse", out=tmp_path, max_evals=6, verify_seeds=2,
                      save_preset=False, progress=print)
    for t in targets:
        assert abs(r["fit_residuals"][t]) < 0.03, r["fit_residuals"]
    assert (tmp_path / "coconino-calibrated.toml").exists() and np.isfinite(r["wall_time_s"])


def test_grain_scale_scales_both_edges_and_parse_factors_validates():
    d, _ = rocks.load_dict("coconino")
    s = cal.scaled_preset(d, {"grain_scale": 0.62})
    assert s["grain_edge_m"] == pytest.approx(0.62 * d["grain_edge_m"])
    assert s["zone_edge_m"] == pytest.approx(0.62 * d["zone_edge_m"])
    assert s["minerals"][0]["contact"] == d["minerals"][0]["contact"]  # nothing else moves
    assert cal.parse_factors("grain_scale=0.62, tensile=0.9") == {"grain_scale": 0.62, "tensile": 0.9}
    for bad, msg in (("size=2", "knob=factor"), ("tensile=-1", r"\(0, inf\)"), ("tensile=x", "not a number"),
                     ("tensile", "knob=factor")):
        with pytest.raises(ParameterError, match=msg):
            cal.parse_factors(bad)
    with pytest.raises(ParameterError, match="both fitted and fixed"):
        cal.calibrate("coconino", {"E": 24.8e9}, knobs=["stiffness"], fixed={"stiffness": 2.0}, out="/nonexistent")


def test_shipped_calibrated_preset_records_its_resolution_and_warns_elsewhere(capsys):
    from scenarios.compression import UniaxialCompression
    r = rocks.load("coconino-calibrated")
    cal_ = r.extra["calibration"]
    assert cal_["resolution"] == "thesis" and cal_["factors"]["grain_scale"] == pytest.approx(0.62)
    assert r.grain_edge_m == pytest.approx(0.62 * rocks.load("coconino").grain_edge_m)
    UniaxialCompression(rock="coconino-calibrated", resolution="coarse")
    assert "was calibrated at resolution 'thesis'" in capsys.readouterr().err
    UniaxialCompression(rock="coconino-calibrated", resolution="thesis")
    assert "calibrated at" not in capsys.readouterr().err


def test_confined_preset_is_the_calibrated_one_with_softened_friction():
    """kirchberg-calibrated-confined = kirchberg-calibrated with tan(phi) x 1.15 and sigma_h = 400 MPa
    (docs/calibration.md, session 13), and nothing else changed."""
    g, c = rocks.load("kirchberg-calibrated"), rocks.load("kirchberg-calibrated-confined")
    assert g.friction_halving_stress_pa is None and c.friction_halving_stress_pa == 4e8
    assert c.extra["calibration"]["resolution"] == "thesis"
    assert cal.base_rock(c.name) == "kirchberg"
    for i in range(len(g.minerals)):
        for j in range(len(g.minerals)):
            a, b = g.contact_for(i, j), c.contact_for(i, j)
            for k in ("normal_stiffness_pa_per_m", "shear_stiffness_pa_per_m", "tensile_strength_pa", "cohesion_pa"):
                assert getattr(a, k) == getattr(b, k)
            for k in ("friction_angle_deg", "residual_friction_angle_deg"):
                assert math.tan(math.radians(getattr(b, k))) == pytest.approx(
                    1.15 * math.tan(math.radians(getattr(a, k))), rel=1e-12)
    assert [m.youngs_modulus_pa for m in g.minerals] == [m.youngs_modulus_pa for m in c.minerals]

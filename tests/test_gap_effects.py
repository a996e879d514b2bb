"""Unmodelled-physics effects (taichi_rock.gap.effects) against exact answers on two grains."""
import math

import numpy as np
import pytest

from helpers import fixed_model, rock, set_positions, two_squares
from taichi_rock.gap import effects as fx
from taichi_rock.laws.contact import TENSION
from taichi_rock.params import ParameterError

KN, KS, C, PHI = 1e13, 5e12, 10e6, 30.0


def _pair():
    asm = two_squares(rock(kn=KN, ks=KS, c=C, phi=PHI, c_r=0.0, phi_r=20.0), size=0.01)
    model, solver = fixed_model(asm)
    return asm, model, solver, asm.node_grain == 1


def _shear_cap(model, solver, asm, right, sn_pa):
    """Slide the right grain upwards under normal compression sn_pa; the largest |tau| reached."""
    x = asm.node_ref.copy()
    x[right, 0] -= sn_pa / KN
    set_positions(model, x)
    v = np.zeros_like(x)
    v[right, 1] = 5e-9  # 25 kPa of shear stress per step
    model.v.from_numpy(v)
    best = 0.0
    for _ in range(3000):
        solver.advance(1)
        tau = np.abs(model.tau.to_numpy()[: model.C]).max()
        if model.contact_states().max() > 0:
            break
        best = max(best, tau)
    return best


def test_friction_softening_divides_tan_phi_by_one_plus_sigma_n_over_sigma_h():
    sn = 40e6
    for s in (0.0, 0.5, 1.0):
        asm, model, solver, right = _pair()
        fx.apply_model(model, fx.resolve({"friction_softening": s}))
        sigma_h = fx.values("friction_softening", s)["friction_halving_stress_pa"]
        cap = C + sn * math.tan(math.radians(PHI)) / (1 + (sn / sigma_h if s else 0.0))
        got = _shear_cap(model, solver, asm, right, sn)
        assert got == pytest.approx(cap, rel=2e-3), s  # within one shear increment of the cap
    assert fx.values("friction_softening", 1.0)["friction_halving_stress_pa"] == 300e6


def test_rock_friction_halving_stress_bends_the_shear_cap_and_adds_to_the_effect():
    """A preset's friction_halving_stress_pa gives the cap c + sigma tan(phi) / (1 + sigma / sigma_h)
    exactly (the same law as the gap effect); with the effect on too, the 1 / sigma_h add."""
    from dataclasses import replace
    sn, sh = 40e6, 50e6
    tp = math.tan(math.radians(PHI))
    for effect, inv in ((0.0, 1 / sh), (1.0, 1 / sh + 1 / 300e6)):
        asm = two_squares(replace(rock(kn=KN, ks=KS, c=C, phi=PHI, c_r=0.0, phi_r=20.0),
                                  friction_halving_stress_pa=sh), size=0.01)
        model, solver = fixed_model(asm)
        assert model.fric_soft[None] == pytest.approx(1 / sh, rel=1e-15)
        fx.apply_model(model, fx.resolve({"friction_softening": effect}))
        assert model.fric_soft[None] == pytest.approx(inv, rel=1e-12)
        got = _shear_cap(model, solver, asm, asm.node_grain == 1, sn)
        assert got == pytest.approx(C + sn * tp / (1 + sn * inv), rel=2e-3), effect


def test_friction_halving_stress_is_validated_and_survives_a_preset_round_trip(tmp_path):
    from dataclasses import replace
    from taichi_rock import rocks
    base = rock()
    for bad in (-1.0, 0.0, float("inf")):
        with pytest.raises(ParameterError, match=r"friction_halving_stress_pa = .* valid range|"
                                                 r"friction_halving_stress_pa must be finite"):
            replace(base, friction_halving_stress_pa=bad)
    d, _ = rocks.load_dict("kirchberg-calibrated")
    plain = rocks.load("kirchberg-calibrated")
    d["friction_halving_stress_pa"] = 2.5e8
    f = tmp_path / "soft.toml"
    f.write_text(rocks.dumps(d))
    soft = rocks.load(f)
    assert soft.friction_halving_stress_pa == 2.5e8 and plain.friction_halving_stress_pa is None
    assert soft.digest() != plain.digest()
    # constant friction hashes as before the parameter existed (run caches stay valid): the digest
    # every run of kirchberg-calibrated recorded since session 12
    assert plain.digest() == "3e4c2c0d3cb8"


def test_open_microcrack_carries_nothing_until_its_aperture_has_closed():
    asm, model, solver, right = _pair()
    closure = 5e6
    fx.EFFECTS["open_microcracks"].model(model, {"cracked_fraction": 1.0, "closure_stress_pa": closure},
                                         np.random.default_rng(0))
    assert (model.contact_states() == TENSION).all()
    g = closure / KN
    np.testing.assert_allclose(model.gap0.to_numpy()[: model.C], g, rtol=1e-15)
    L = 0.01
    for overlap, force in ((0.5 * g, 0.0), (g, 0.0), (3 * g, KN * 2 * g * L)):
        x = asm.node_ref.copy()
        x[right, 0] -= overlap
        set_positions(model, x)
        solver.advance(1)
        fx_right = model.cf.to_numpy()[: model.C, 0].sum()
        assert fx_right == pytest.approx(force, rel=1e-9, abs=1e-9 * KN * g * L)


def test_open_microcracks_fraction_of_grain_edges():
    from taichi_rock import geometry, rocks
    from taichi_rock.loading import Loading
    from taichi_rock.model import Model
    r = rocks.load("kirchberg")
    asm = geometry.build(geometry.rectangle(0.05, 0.1), r, seed=0, d1=0.004, d2=None)
    m = Model(asm, Loading())
    fx.apply_model(m, {"open_microcracks": 1.0})
    edges = asm.sc_edge
    cracked = np.unique(edges[m.contact_states() == TENSION])
    frac = len(cracked) / len(np.unique(edges))
    assert abs(frac - 0.1) < 0.03
    # every sub-contact of a cracked edge is cracked, none of an intact one
    st = m.contact_states()
    for e in cracked[:20]:
        assert (st[edges == e] == TENSION).all()


def test_out_of_plane_blends_lambda_to_plane_stress_exactly():
    asm, model, solver, right = _pair()
    lam0, mu = model.lam.to_numpy().copy(), model.mu.to_numpy()
    fx.apply_model(model, {"out_of_plane": 0.5})
    lam_ps = 2 * lam0 * mu / (lam0 + 2 * mu)
    np.testing.assert_allclose(model.lam.to_numpy(), 0.5 * lam0 + 0.5 * lam_ps, rtol=1e-15)


def test_weibull_factors_have_mean_one_and_the_stated_cov():
    w = fx.weibull_factors(200_000, 0.3, np.random.default_rng(1))
    assert w.mean() == pytest.approx(1.0, abs=0.005)
    assert w.std() / w.mean() == pytest.approx(0.3, rel=0.02)
    assert (fx.weibull_factors(10, 0.0, np.random.default_rng(1)) == 1.0).all()


def test_heterogeneity_scales_each_grain_edge_by_one_factor_and_is_seeded():
    asm, model, solver, right = _pair()
    jt0 = model.jt.to_numpy().copy()
    fx.apply_model(model, {"strength_heterogeneity": 1.0})
    ratio = model.jt.to_numpy() / jt0
    for e in np.unique(asm.sc_edge):
        assert np.ptp(ratio[asm.sc_edge == e]) == 0.0
    asm2, model2, _, _ = _pair()
    fx.apply_model(model2, {"strength_heterogeneity": 1.0})
    np.testing.assert_array_equal(model2.jt.to_numpy(), model.jt.to_numpy())


def test_environment_multiplies_the_crack_velocity():
    from taichi_rock import rocks
    from taichi_rock.creep import law_from_preset
    r = rocks.load("kirchberg")
    law = law_from_preset(r, "HC-1")
    out = fx.apply_law(law, {"environment": 1.0})
    assert out.beta_1t_pa_per_s == pytest.approx(1000 * law.beta_1t_pa_per_s)
    assert out.beta_2t_per_pa == law.beta_2t_per_pa
    assert fx.apply_law(law, {}) is law


def test_registry_and_parsing():
    names = {e["name"] for e in fx.describe()}
    assert {"platen_friction", "strength_heterogeneity", "friction_softening", "open_microcracks",
            "out_of_plane", "environment", "placebo"} <= names
    assert "loading_rate" not in fx.candidates() and "placebo" in fx.candidates()
    for e in fx.EFFECTS.values():
        for p in e.parameters:  # strength 0 is the off value exactly
            assert p.at(0.0) == p.off
    assert fx.parse("none") == {}
    assert fx.parse("platen_friction=0.5") == {"platen_friction": 0.5}
    with pytest.raises(ParameterError, match=r"strength of effect platen_friction.*\[0, 1\]"):
        fx.parse("platen_friction=1.5")
    with pytest.raises(ParameterError, match="unknown; valid"):
        fx.parse("humidity=0.5")
    with pytest.raises(ParameterError, match="NAME=STRENGTH"):
        fx.parse("platen_friction")


def test_scenarios_without_effect_hooks_refuse_effects():
    import scenarios
    with pytest.raises(ParameterError, match="does not take unmodelled-physics effects"):
        scenarios.get("tunnel")(rock="kirchberg", resolution="coarse", effects={"placebo": 0.5})


def test_platen_friction_sets_the_platen_option_of_compression_tests_only():
    import scenarios
    u = scenarios.get("ucs")(rock="kirchberg", resolution="coarse", effects={"platen_friction": 1.0})
    assert u.opts["platen_friction_deg"] == 15.0
    b = scenarios.get("brazilian")(rock="kirchberg", resolution="coarse", effects={"platen_friction": 1.0})
    assert b.opts["platen_friction_deg"] == 0.0
    p = scenarios.get("ucs")(rock="kirchberg", resolution="coarse", seed=3, effects={"placebo": 0.5})
    assert p.seed == 3 + 500_000


def test_placebo_realisations_never_redraw_a_synthetic_specimen():
    """The placebo fits only noise if its realisations are new: none of them may be a specimen
    of the synthetic lab data (``synth.specimen_seed``) or a design realisation."""
    from taichi_rock.gap import diagnose, synth
    specimens = {synth.specimen_seed(s, j) for s in range(100) for j in range(10)}
    design = {diagnose.Plan.lhs_seed(b, i) for b in range(10) for i in range(100)} | set(range(100))
    for strength in (0.25, 0.5, 1.0):
        placebo = {s + fx.seed_offset({"placebo": strength}) for s in range(100)}
        assert not placebo & specimens and not placebo & design


def test_placebo_runs_are_cached_under_their_realised_seed(tmp_path, monkeypatch):
    """A placebo run's cache name holds the seed it realises, so a new offset never reuses a run
    made with another (its strength alone does not say which realisation it drew)."""
    from taichi_rock.gap import simulators
    sim = simulators.DEMSimulator("kirchberg", cache_dir=tmp_path)
    row = [{"test": "ucs", "observable": "peak_axial_stress", "s3_pa": 0.0, "load_ratio": None, "theta_deg": 0.0}]
    p = simulators.point(effects={"placebo": 1.0}, seed=1)
    before = set(sim._specs(p, row))
    monkeypatch.setattr(simulators.fx, "seed_offset", lambda e: 1000 if e.get("placebo") else 0)
    assert set(sim._specs(p, row)) != before
    assert set(sim._specs(simulators.point(seed=1), row)) == set(
        simulators.DEMSimulator("kirchberg", cache_dir=tmp_path)._specs(simulators.point(seed=1), row))


def test_the_simulators_say_which_rows_an_effect_can_reach_and_share_the_runs_it_cannot(tmp_path):
    """``acts_on``: where an effect's mechanism is not in a row's test (a creep-law factor on a
    UCS row, platen friction on a Brazilian disc) the DEM run is the baseline's (one cache
    name), and both simulators say the effect cannot reach the row; everywhere else it can."""
    from taichi_rock.gap import simulators

    def row(test, obs, **kw):
        return {"test": test, "observable": obs, "s3_pa": kw.get("s3", 0.0), "load_ratio": kw.get("lr"),
                "theta_deg": 0.0}
    dem, ana = simulators.DEMSimulator("kirchberg", cache_dir=tmp_path), simulators.AnalyticSimulator()
    cases = {("environment", "ucs"): False, ("environment", "creep-ucs"): True, ("platen_friction", "brazilian"): False,
             ("platen_friction", "triaxial"): True, ("platen_friction", "creep-ucs"): True,
             ("open_microcracks", "cstbd"): True, ("placebo", "brazilian"): True}
    obs = {"ucs": "peak_axial_stress", "creep-ucs": "lifetime", "brazilian": "tensile_strength",
           "triaxial": "peak_axial_stress", "cstbd": "K_Ic"}
    for (effect, test), reach in cases.items():
        r = row(test, obs[test], s3=10e6 if test == "triaxial" else 0.0, lr=0.85 if test == "creep-ucs" else None)
        assert dem.acts_on(effect, r) is reach and ana.acts_on(effect, r) is reach, (effect, test)
        same = set(dem._specs(simulators.point(effects={effect: 1.0}, seed=2), [r])) == set(
            dem._specs(simulators.point(seed=2), [r]))
        assert same is (not reach), (effect, test)

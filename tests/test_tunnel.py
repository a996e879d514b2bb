"""Tunnel scenario (thesis Sec. 5.3): elastic Kirsch check, creep runs, strength modes, bad input.

Measured at coarse resolution (Kirchberg II, seed 0, 298 grains, 0.5 mm grains at the wall),
simulated / Kirsch (infinite plate) tangential wall stress, and simulated / the finite plate's
own continuum field (``taichi_rock.analysis.plate_hole``, finite elements; session 36):

* thesis plate W0 / D0 = 50 / 12.5 = 4: k0 = 1.0: sidewall 1.036, crown 1.173 x Kirsch;
  0.985, 1.114 x the finite plate (which is 1.054 x Kirsch at both). k0 = 0.25: sidewall
  1.103, crown 2.42 x Kirsch (Kirsch -0.25 s0 tension, model about -0.60 s0); 0.967, 1.163 x
  the finite plate (1.169 and 2.32 x Kirsch). So the square plate, not the model, is what
  puts k0 = 0.25 outside 10 % of Kirsch: the vertical load alone concentrates 3.58 s0 at the
  sidewall and 1.48 s0 tension at the crown instead of 3 and 1 (finite elements), and the
  crown value is the small difference of two such terms. The 10 % check against Kirsch holds
  for k0 = 1 at the sidewall only (strict xfails for the rest, so a change shows up); against
  the finite plate the sidewalls hold at both k0, and the crown (~30 zones of three minerals)
  is 11-16 % high in seed 0; over 12 seeds see docs/tunnel_elastic.md.
* the same coarse mesh in a plate of W / D = 12 (width 0.15 m), k0 = 0.25: sidewall 0.984,
  crown 1.26 x Kirsch (seed 0): the sidewall holds when the plate is large enough, the small
  crown tension scatters with the mineral map (strict xfail).
"""
import pathlib

import numpy as np
import pytest

from scenarios import get
from scenarios.base import Progress
from scenarios.tunnel import Tunnel, kirsch_tangential, kirsch_wall
from taichi_rock.params import ParameterError


def elastic(k0, rock="kirchberg", **opts):
    sc = Tunnel(rock=rock, resolution="coarse", options={"k0": k0, **opts})
    sc.init_runtime()
    spec, tess, d2, hmin, c, a = sc.geometry()
    res = sc.elastic_check(spec, tess, d2, hmin, c, a, Progress(False))
    print(f"\nk0 = {k0} {opts}: sidewall {res['kirsch_sidewall_ratio']:.4f} crown {res['kirsch_crown_ratio']:.4f} "
          f"x Kirsch, {res['plate_sidewall_ratio']:.4f} / {res['plate_crown_ratio']:.4f} x the finite plate "
          f"({res['elastic_steps']} steps, unbalanced {res['elastic_unbalanced_ratio']:.2e})")
    assert res["elastic_failed"] == 0
    return res


def test_kirsch_formula_wall_values():
    c, a, s0 = np.zeros(2), 1.0, 1.0
    for k0 in (0.0, 0.25, 1.0):
        side, _, _ = kirsch_tangential(np.array([[a, 0.0], [-a, 0.0]]), c, a, s0, k0)
        crown, _, _ = kirsch_tangential(np.array([[0.0, a], [0.0, -a]]), c, a, s0, k0)
        assert side == pytest.approx(kirsch_wall(s0, k0, "sidewall"))
        assert crown == pytest.approx(kirsch_wall(s0, k0, "crown"))
    assert kirsch_wall(60e6, 0.25, "crown") == pytest.approx(15e6)  # tension, 0.25 s0


@pytest.fixture(scope="module")
def k0_1():
    return elastic(1.0)


def test_kirsch_k0_1_sidewall(k0_1):
    assert k0_1["kirsch_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)


@pytest.mark.xfail(strict=True, reason="measured 1.173: finite plate (1.054, finite elements) + mineral scatter "
                                       "in the ~30 crown zones of the coarse mesh")
def test_kirsch_k0_1_crown(k0_1):
    assert k0_1["kirsch_crown_ratio"] == pytest.approx(1.0, abs=0.10)


def test_the_elastic_stage_reads_the_finite_plate_at_k0_1(k0_1):
    """Against the finite plate's own continuum field (scikit-fem, W0 / D0 = 4: 1.054 x Kirsch at
    sidewall and crown) the model's own error: sidewall 0.985, crown 1.114 (seed 0; the crown's
    ~30 zones scatter with the mineral map, docs/tunnel_elastic.md)."""
    assert k0_1["plate_kirsch_sidewall_ratio"] == pytest.approx(1.054, abs=0.005)
    assert k0_1["plate_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)
    assert k0_1["plate_crown_ratio"] == pytest.approx(1.0, abs=0.20)


@pytest.fixture(scope="module")
def k0_025_run(tmp_path_factory):
    """k0 = 0.25 through ``mode elastic`` (the elastic stage alone), from the command line, rendered."""
    import json

    from taichi_rock import cli
    out = tmp_path_factory.mktemp("tunnel_elastic")
    assert cli.main(["run", "tunnel", "--set", "mode=elastic", "--set", "k0=0.25", "--resolution", "coarse",
                     "--quiet", "--out", str(out), "--render"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    print(f"\nk0 = 0.25 (mode elastic): sidewall {summary['kirsch_sidewall_ratio']:.4f} crown "
          f"{summary['kirsch_crown_ratio']:.4f} x Kirsch, {summary['plate_sidewall_ratio']:.4f} / "
          f"{summary['plate_crown_ratio']:.4f} x the finite plate")
    assert summary["elastic_failed"] == 0
    return summary, out


@pytest.fixture(scope="module")
def k0_025(k0_025_run):
    return k0_025_run[0]


def test_mode_elastic_writes_the_wall_profile_and_a_snapshot(k0_025_run):
    from taichi_rock.io import read_curves
    from viz.plots import wall_profile
    summary, out = k0_025_run
    assert summary["mode"] == "elastic" and summary["n_grains"] > 100
    c = read_curves(out / "curves.csv")
    assert len(c["position_deg"]) == len(c["tangential_plate_pa"]) > 50
    side = np.abs(c["position_deg"]) < 12  # right sidewall: compression, above Kirsch's there
    assert np.all(c["tangential_plate_pa"][side] < 0)
    assert np.mean(c["tangential_plate_pa"][side]) < np.mean(c["tangential_kirsch_pa"][side])
    assert list(out.glob("**/*.vtu"))
    assert (out / "pictures" / "crack_pattern_final.png").exists()  # taichi-rock render
    assert (out / "pictures" / "wall_profile.png").exists()
    assert pathlib.Path(wall_profile(out, out / "profile_again.png")).stat().st_size > 10_000


@pytest.mark.xfail(strict=True, reason="W0/D0 = 4 is a finite plate: measured sidewall 1.103, crown 2.42 x Kirsch; "
                                       "the plate's own continuum field is 1.169 / 2.32 x Kirsch")
def test_kirsch_k0_025_thesis_plate(k0_025):
    assert k0_025["kirsch_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)
    assert k0_025["kirsch_crown_ratio"] == pytest.approx(1.0, abs=0.10)


def test_the_elastic_stage_reads_the_finite_plate_at_k0_025(k0_025):
    """The same model against the finite plate's continuum field instead of Kirsch's infinite
    plate: the sidewall within 10 % (0.967), the crown's small tension, 2.42 x Kirsch's, within
    20 % (1.163, seed 0)."""
    assert k0_025["plate_kirsch_crown_ratio"] == pytest.approx(2.32, abs=0.03)
    assert k0_025["plate_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)
    assert k0_025["plate_crown_ratio"] == pytest.approx(1.0, abs=0.20)


def test_kirsch_tractions_make_the_thesis_plate_kirsch_s_problem(k0_025):
    """``boundary = kirsch``: the 50 mm plate's sides carry the tractions of Kirsch's field, so
    Kirsch is the plate's exact continuum answer and model / Kirsch is the model's own error. It
    is the same error as model / finite plate under the thesis's uniform pressures, two different
    exact references agreeing (seed 0, k0 = 0.25: sidewall 0.963 and 0.963, crown 1.220 and 1.167;
    12 seeds: docs/tunnel_elastic_kirsch.md). Uniform pressures read 1.10 / 2.4 x Kirsch here."""
    kb = elastic(0.25, boundary="kirsch")
    assert kb["plate_kirsch_sidewall_ratio"] == 1.0 and kb["plate_kirsch_crown_ratio"] == 1.0
    assert kb["kirsch_sidewall_ratio"] == pytest.approx(k0_025["plate_sidewall_ratio"], abs=0.02)
    assert kb["kirsch_crown_ratio"] == pytest.approx(k0_025["plate_crown_ratio"], abs=0.10)
    assert kb["kirsch_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)
    assert kb["kirsch_crown_ratio"] == pytest.approx(1.0, abs=0.30)  # 0.25 s0 of tension: 0.075 s0
    assert k0_025["kirsch_crown_ratio"] > 2.0


@pytest.fixture(scope="module")
def k0_025_large():
    return elastic(0.25, width_m=0.15)


def test_kirsch_k0_025_large_plate_sidewall(k0_025_large):
    assert k0_025_large["kirsch_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)


@pytest.mark.xfail(strict=True, reason="the crown tension (-0.25 s0) is the small difference of two terms and "
                                       "scatters with the mineral map over ~30 zones: 1.26 for seed 0 (session 36; "
                                       "1.30 / 1.37 / 1.11 for seeds 0-2 in session 7)")
def test_kirsch_k0_025_large_plate_crown(k0_025_large):
    assert k0_025_large["kirsch_crown_ratio"] == pytest.approx(1.0, abs=0.10)


def test_a_fine_wall_reads_kirsch_only_with_graded_contact_stiffness():
    """Wall grains of 0.125 mm (d1 / 32) at coarse: with one kn the fine ring is softer than the
    rock and sheds hoop stress (measured 0.931 x Kirsch at the sidewall); with kn, ks x d1 / h
    (``graded_stiffness``, the default) it reads the finite plate's concentration (1.050)."""
    fine = {"wall_grain_ratio": 0.03125, "grading": 0.5}
    off = elastic(1.0, graded_stiffness=False, **fine)["kirsch_sidewall_ratio"]
    on = elastic(1.0, **fine)["kirsch_sidewall_ratio"]
    assert off < 0.95
    assert on == pytest.approx(1.0, abs=0.10) and on > off + 0.08


def test_coconino_reads_the_finite_plate_only_with_the_measured_joint_density():
    """Coconino's contacts are only 2.1 x stiffer than its grains at coarse (kn x 4 mm = 119 GPa
    against E = 56 GPa; Kirchberg's 44 x), so a wrong contact stiffness in the graded ring shows. The
    grading asked for (d1 / h) overstates the wall ring's joint density, and it read 1.122 / 1.124 x
    the finite plate at k0 = 0 (seed 0; 1.10-1.13 for seeds 0-3 and k0 = 0, 1); with the density
    measured on the tessellation (default) 1.037 / 1.065, and with uniform 2 mm grains, no grading,
    1.015 / 1.019 (session 37)."""
    measured = elastic(0.0, rock="coconino")
    asked = elastic(0.0, rock="coconino", stiffness_grading="size-function")
    assert asked["plate_sidewall_ratio"] > 1.09 and asked["plate_crown_ratio"] > 1.09
    assert measured["plate_sidewall_ratio"] == pytest.approx(1.0, abs=0.06)
    assert measured["plate_crown_ratio"] == pytest.approx(1.0, abs=0.08)
    assert measured["plate_sidewall_ratio"] < asked["plate_sidewall_ratio"] - 0.05
    with pytest.raises(ParameterError, match="stiffness_grading .*one of joint-density, size-function"):
        Tunnel(rock="coconino", resolution="coarse", options={"stiffness_grading": "requested"})


def test_hole_larger_than_plate():
    with pytest.raises(ParameterError, match="hole_diameter_m"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"hole_diameter_m": 0.06})
    with pytest.raises(ParameterError, match="k0"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"k0": 1.5})


def test_stop_and_resume_is_bit_identical(tmp_path):
    """k0 = 0.25 with a time limit of 1e18 s (coarse, seed 0: 38 creep failures in 16 creep
    steps, then censored; without the limit it collapses at 4.6e21 s after 166 creep steps):
    stopping after 2 creep steps and resuming gives the same lifetime, failures and final
    positions as one uninterrupted run; resuming it with another contact stiffness is refused."""
    import numpy as np

    from scenarios.creep import RunInterrupted
    opts = {"k0": 0.25, "checkpoint_every_s": 0.0, "t_max_s": 1e18}
    ref = get("tunnel")(rock="kirchberg", resolution="coarse", options=opts)
    s_ref = ref.run(out=tmp_path / "ref", progress=False)
    print(f"\ncreep steps {s_ref['creep_steps']}, failed {s_ref['failed_contacts']}, censored {s_ref['censored']}")
    assert s_ref["creep_steps"] > 2 and s_ref["censored"] and s_ref["lifetime_s"] == pytest.approx(1e18)
    with pytest.raises(RunInterrupted):
        get("tunnel")(rock="kirchberg", resolution="coarse", options={**opts, "stop_after_creep_steps": 2}).run(
            out=tmp_path / "cut", progress=False)
    with pytest.raises(ParameterError, match="model.kn differs .*graded_stiffness"):  # another stiffness
        get("tunnel")(rock="kirchberg", resolution="coarse", options={**opts, "resume": True,
                                                                     "graded_stiffness": False}).run(
            out=tmp_path / "cut", progress=False)
    assert (tmp_path / "cut" / "checkpoint.npz").exists()  # refused, and nothing lost
    again = get("tunnel")(rock="kirchberg", resolution="coarse", options={**opts, "resume": True})
    s = again.run(out=tmp_path / "cut", progress=False)
    assert s["lifetime_s"] == s_ref["lifetime_s"] and s["failed_contacts"] == s_ref["failed_contacts"]
    assert np.array_equal(again.model.positions(), ref.model.positions())
    assert s["kirsch_sidewall_ratio"] == s_ref["kirsch_sidewall_ratio"]


def test_time_independent_k0_0_collapses_by_two_vertical_tensile_fractures(tmp_path):
    """Mode `strength` (s0 raised with k0 fixed until the opening collapses). Measured at coarse,
    seed 0, 2.5 % increments: collapse at s0 = 78 MPa, 86 tension / 44 shear failures, 56 % of
    the failed length within 30 deg of vertical, 94 % of it near the wall at crown and invert."""
    sc = Tunnel(rock="kirchberg", resolution="coarse", options={"k0": 0.0, "mode": "strength",
                                                                 "strength_increment": 0.25, "max_load_factor": 3.0})
    s = sc.run(out=tmp_path, progress=False)
    lo, hi = s["strength_bracket_pa"]
    print(f"\ncollapse at s0 = {s['failure_stress_pa'] / 1e6:.1f} MPa (stable {lo / 1e6:.1f}), "
          f"failed {s['failed_contacts']}, orientation {s['orientation']['fraction_within_30deg_of_vertical']:.2f}")
    assert not s["strength_censored"] and hi == s["failure_stress_pa"] and hi - lo == pytest.approx(15e6)
    assert 30e6 < s["failure_stress_pa"] < 150e6
    o = s["orientation"]
    assert o["fraction_within_30deg_of_vertical"] > 0.45  # random orientations: about 1/3
    assert o["near_wall_crown_fraction"] > 0.5 and o["near_wall_sidewall_fraction"] < 0.2
    assert "lifetime_s" not in s and (tmp_path / "curves.csv").exists()


@pytest.fixture(scope="module")
def k0_1_creep(tmp_path_factory):
    out = tmp_path_factory.mktemp("k0_1_creep")
    s = get("tunnel")(rock="kirchberg", resolution="coarse", options={"k0": 1.0, "checkpoint_every_s": 0.0}).run(
        out=out, progress=False)
    return s, out


def test_creep_run_writes_its_summary_and_results(k0_1_creep):
    s, out = k0_1_creep
    for k in ("k0", "s0_pa", "kirsch_sidewall_ratio", "kirsch_crown_ratio", "failed_contacts", "orientation",
              "law_parameters", "lifetime_s", "censored"):
        assert k in s
    assert s["law_set"] == "HC-1" and s["law"] == "hillig-charles"
    assert s["kirsch_sidewall_ratio"] == pytest.approx(1.0, abs=0.10)
    assert (out / "summary.json").exists() and (out / "curves.csv").exists()
    assert (out / "contacts.pvd").exists()


def test_k0_1_creeps_to_collapse_by_a_shear_ring(k0_1_creep):
    """Under the held s0 = 60 MPa, k0 = 1 (wall stress ~120 MPa, 0.6 of the UCS) the HC-1 creep
    collapses the opening only after a geologic time (coarse, seed 0: 7.0e26 s since session 38's
    creep step control; 1.1e29 s before it, 2.7e24 s with the grading's d1 / h before session 37); the
    damage is mostly shear failures with no preferred direction, unlike the vertical tensile
    fractures of k0 = 0 (docs/tunnel.md). Seed 0: 86 % shear, 68 % of the failed length within one
    radius of the wall (12-seed mean 82 %; that ring is 15 % of the plate's area)."""
    s = k0_1_creep[0]
    assert not s["censored"] and 1e22 < s["lifetime_s"] < 1e30  # default t_max_s 1e60: the run ends in collapse
    o = s["orientation"]
    assert o["shear_length_fraction"] > 0.7
    assert o["near_wall_length_fraction"] > 0.3  # twice the ring's share of the area
    assert abs(o["fraction_within_30deg_of_vertical"] - o["all_contacts_within_30deg_of_vertical"]) < 0.05


def test_series_orders_censored_lifetimes_as_lower_bounds():
    from scenarios.tunnel_series import compare, rises_with_k0
    assert compare((10.0, False), (1e16, True)) == "rises"  # a censored run above a failure
    assert compare((1e16, True), (1e16, True)) == "unresolved"
    assert compare((1e16, True), (5.0, False)) == "falls"
    assert compare((5.0, False), (5.0, False)) == "falls"
    run = lambda t, c: {"lifetime_s": t, "censored": c}  # noqa: E731
    table = {0.0: [run(33.0, False), run(7e9, False)], 0.25: [run(1e16, True), run(1e16, True)],
             1.0: [run(1e16, True), run(1e16, True)]}
    verdict, pairs = rises_with_k0(table)
    assert verdict == "not resolved" and pairs[0]["rises"] == 2 and pairs[1]["unresolved"] == 2
    assert pairs[0]["sign_test_p"] == 0.25 and pairs[0]["order"] == "tie"  # 2 of 2 seeds rise: (1/2)^2
    table[1.0][0] = run(1.0, False)  # one fall of one resolved seed: not evidence of a fall
    assert rises_with_k0(table)[0] == "not resolved"
    # six seeds each rising: 'holds' (p = 1/64); one pair with 4 rises and 2 falls is a tie
    six = {k: [run(10.0 ** (k * 10 + s), False) for s in range(6)] for k in (0.0, 0.5, 1.0)}
    assert rises_with_k0(six)[0] == "holds"
    six[1.0] = [run(10.0 ** (6 + s), False) for s in range(4)] + [run(1.0, False), run(1.0, False)]
    verdict, pairs = rises_with_k0(six)
    assert verdict == "not resolved" and (pairs[1]["rises"], pairs[1]["falls"], pairs[1]["order"]) == (4, 2, "tie")
    assert abs(pairs[1]["sign_test_p"] - 22 / 64) < 1e-12 and abs(pairs[1]["fall_p"] - 57 / 64) < 1e-12
    six[1.0] = [run(1.0, False)] * 6  # every seed falls: p = 1/64
    verdict, pairs = rises_with_k0(six)
    assert verdict == "does not hold" and pairs[1]["order"] == "falls" and pairs[1]["fall_p"] == 1 / 64


def test_strength_reduction_k0_0_fails_in_tension_near_the_load_factor(tmp_path):
    """Mode `srm` (J_T, J_C, tan(phi) / F at the held s0 = 60 MPa). At k0 = 0 the opening fails
    by the crown and invert tension, which scales with J_T: the factor of safety should sit near
    the strength mode's collapse load factor (coarse, seed 0: s0 = 78 MPa, 1.30 x s0; SRM
    measured 1.33 at tolerance 0.05) and the pattern should be the same vertical tensile one.
    Measured (session 37, tolerance 0.1): F = 1.406 in [1.375, 1.438]; at the smallest failed F
    tension 0.449 of the failed length (12-seed mean 0.54, docs/tunnel.md), 0.507 within 30 deg of
    vertical (random orientations: about 1/3), near the wall 0.399 at crown and invert against 0.211
    at the sidewalls (1/3 each if uniform). Before session 37 (the grading's d1 / h) seed 0 read
    above 0.5 tension and 0.5 at crown and invert; the 12-seed means barely moved (tension 0.52 ->
    0.54, crown and invert 0.52 -> 0.53)."""
    s = Tunnel(rock="kirchberg", resolution="coarse",
               options={"k0": 0.0, "mode": "srm", "srm_tolerance": 0.1}).run(out=tmp_path, progress=False)
    lo, hi = s["fos_bracket"]
    o = s["orientation"]
    print(f"\nFoS {s['factor_of_safety']:.3f} [{lo:.4g}, {hi:.4g}], {len(s['trials'])} trials, "
          f"failed {s['failed_contacts']}, tension share {o['tension_length_fraction']:.3f}, within 30 deg of "
          f"vertical {o['fraction_within_30deg_of_vertical']:.3f}, near the wall at crown and invert "
          f"{o['near_wall_crown_fraction']:.3f} / sidewalls {o['near_wall_sidewall_fraction']:.3f}")
    assert not s["failed_on_loading"] and not s["fos_censored"] and hi - lo <= 0.1
    assert 1.1 < lo < hi < 1.6
    assert {t["trial_factor"]: t["failed"] for t in s["trials"]}[lo] is False
    assert s["critical"]["trial_factor"] == hi and s["last_stable"]["trial_factor"] == lo
    assert o["tension_length_fraction"] > 0.4
    assert o["fraction_within_30deg_of_vertical"] > 0.45  # random orientations: about 1/3
    assert o["near_wall_crown_fraction"] > o["near_wall_sidewall_fraction"] + 0.15
    assert o["near_wall_sidewall_fraction"] < 0.25
    assert (tmp_path / "curves.csv").exists() and (tmp_path / "summary.json").exists()


def test_reduce_strengths_divides_every_strength_and_restores(tmp_path):
    from taichi_rock.srm import STRENGTH_FIELDS, base_strengths, reduce_strengths
    sc = Tunnel(rock="kirchberg", resolution="coarse", options={"k0": 0.0})
    spec, tess, d2, hmin, c, a = sc.geometry()
    from taichi_rock import geometry
    from taichi_rock.model import Model
    asm = geometry.assemble(spec, sc.rock, tess, 0, d2)
    model = Model(asm, sc.loading(asm, c), sc.settings)
    base = base_strengths(model)
    reduce_strengths(model, base, 4.0)
    for k in STRENGTH_FIELDS:
        assert np.array_equal(getattr(model, k).to_numpy(), base[k] / 4.0)
    reduce_strengths(model, base, 1.0)
    assert all(np.array_equal(getattr(model, k).to_numpy(), base[k]) for k in STRENGTH_FIELDS)
    with pytest.raises(ValueError, match="factor"):
        reduce_strengths(model, base, 0.0)


def test_srm_options_are_checked():
    with pytest.raises(ParameterError, match="srm_f_start = 8 .*srm_f_max = 4"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "srm", "srm_f_start": 8, "srm_f_max": 4})
    with pytest.raises(ParameterError, match="srm_tolerance"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "srm", "srm_tolerance": 0})
    with pytest.raises(ParameterError, match="resume"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "srm", "resume": True})
    with pytest.raises(ParameterError, match="mode"):
        Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "collapse"})


def test_series_orders_factors_of_safety_and_writes_their_table():
    from scenarios.tunnel_series import factor_of_safety_of, rises_with_k0, srm_section
    orient = {"fraction_within_30deg_of_vertical": 0.5, "tension_length_fraction": 0.4,
              "near_wall_length_fraction": 0.6, "near_wall_sidewall_fraction": 0.3, "near_wall_crown_fraction": 0.4}

    def run(F, censored=False, on_loading=False):
        return {"factor_of_safety": None if on_loading else F, "fos_censored": censored,
                "failed_on_loading": on_loading, "srm_tolerance": 0.05, "wall_time_s": 10.0,
                "failed_contacts": {"tension": 3, "shear": 4}, "orientation": orient}

    assert factor_of_safety_of(run(0, on_loading=True)) == (0.0, False)  # collapsed on loading: below 1
    table = {0.0: [run(1.3), run(0, on_loading=True), run(1.2)], 1.0: [run(5.0), run(4.0), run(64.0, True)]}
    verdict, pairs = rises_with_k0(table, value=factor_of_safety_of)
    assert (pairs[0]["rises"], pairs[0]["falls"], pairs[0]["unresolved"]) == (3, 0, 0)
    assert verdict == "not resolved" and pairs[0]["order"] == "tie"  # 3 of 3: p = 1/8
    text = "\n".join(srm_section(table))
    assert "| 0 | 1.3, < 1, 1.2 | 0.83 |" in text and "> 64" in text and "**not resolved**" in text


def test_series_ranks_lifetimes_by_factor_of_safety_and_checks_its_k0_subset():
    from scenarios.tunnel_series import K0, figure_tag, parse_k0, safety_predicts_lifetime_section
    srm = {0.75: [{"factor_of_safety": f, "fos_censored": False} for f in (2.0, 3.0, 4.0, 5.0)],
           1.0: [{"factor_of_safety": f, "fos_censored": False} for f in (2.0, 3.0, 4.0, 5.0)]}
    table = {0.75: [{"lifetime_s": t} for t in (1e2, 1e5, 1e9, 1e20)],  # same order as F
             1.0: [{"lifetime_s": t} for t in (1e20, 1e9, 1e5, 1e2)]}  # reversed
    text = "\n".join(safety_predicts_lifetime_section(table, srm))
    assert "| 0.75 | 4 | +1.00 |" in text and "| 1 | 4 | -1.00 |" in text and "| all | 8 |" in text
    assert parse_k0("1, 0.75") == (0.75, 1.0)
    assert figure_tag(parse_k0("1, 0.75")) == "_075_1" and figure_tag(parse_k0("0,0.25,0.75,1")) == ""
    assert figure_tag(parse_k0("0.75,1"), "thesis") == "_thesis_075_1" and figure_tag(K0, "0.002") == "_0002"
    # --set options name the figures too: a variant never overwrites the thesis series' pictures
    assert figure_tag(parse_k0("0.75,1"), "coarse", ["boundary=kirsch"]) == "_boundary_kirsch_075_1"
    assert figure_tag(K0, "coarse", ["boundary=kirsch"]) == "_boundary_kirsch"
    assert parse_k0("0.85,0.75") == (0.75, 0.85)  # values between the thesis's resolve the curve
    for bad in ("1.5,1", "1", "one", "-0.1,0.5"):
        with pytest.raises(ParameterError, match="--k0"):
            parse_k0(bad)


def test_series_set_checks_its_options_and_pages_say_how_the_stiffness_was_set():
    from scenarios.tunnel_series import parse_sets, stiffness_note
    assert parse_sets(["graded_stiffness=false", "grading=0.2"]) == {"graded_stiffness": False, "grading": 0.2}
    for bad, says in ((["k0=1"], "set by the series"), (["grading=-1"], "grading"), (["kn=1"], "unknown option")):
        with pytest.raises(SystemExit, match=says):
            parse_sets(bad)
    assert "d1 / h" in stiffness_note({"options": {"graded_stiffness": True}})  # a run made before session 37
    assert "d1 / h" in stiffness_note({"options": {"graded_stiffness": True, "stiffness_grading": "size-function"}})
    assert "measured on the tessellation" in stiffness_note({"options": {"graded_stiffness": True,
                                                                         "stiffness_grading": "joint-density"}})
    assert "one contact stiffness" in stiffness_note({"options": {"k0": 1.0}})  # a run made before the option


def test_elastic_study_names_its_variants_and_checks_its_options(tmp_path):
    import argparse

    from scenarios.tunnel_elastic_study import figure_tag, main, specs
    a = argparse.Namespace(resolution="coarse", rock="kirchberg", set=[])
    assert figure_tag(a) == ""
    a = argparse.Namespace(resolution="thesis", rock="coconino", set=["stiffness_grading=size-function"])
    assert figure_tag(a) == "_thesis_coconino_stiffness_grading_size-function"
    run = specs((0.0, 1.0), 2, rock="coconino", options={"stiffness_grading": "size-function"})[-1]
    assert run.rock == "coconino" and run.options == {"stiffness_grading": "size-function", "k0": 1.0,
                                                      "mode": "elastic"}
    for bad, says in ((["k0=1"], "use --k0"), (["stiffness_grading=area"], "stiffness_grading")):
        with pytest.raises(SystemExit, match=says):
            main(["--seeds", "1", "--out", str(tmp_path), *[x for it in bad for x in ("--set", it)]])
    assert not any(tmp_path.iterdir())  # refused before any run

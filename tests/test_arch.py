"""Landscape arch (thesis Sec. 5.2): outline validation, gravity equilibrium against the
exact total reaction, strength-reduction bracketing on a real small arch, lifetime vs the
initial microcrack length, bad input.

The small arch (24 m long, 8 m high, 3 m crown, 1.5 m grains: 27 grains) keeps the whole
file within ~1 minute; its gravity is raised (option gravity_m_s2) where a test needs
failures within a few thousand steps: a heavier rock, the same physics.
"""
import json

import numpy as np
import pytest

from scenarios import get
from scenarios.arch import Arch, arch_specimen, parametric_outline, read_outline_csv
from taichi_rock.srm import strength_reduction
from scenarios.base import Progress
from taichi_rock.cli import main as cli
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver

SMALL = {"span_m": 24.0, "height_m": 8.0, "crown_thickness_m": 3.0, "foot_width_m": 5.0, "end_height_m": 5.0,
         "spring_height_m": 0.0}


def write_csv(tmp_path, rows, header="x,y"):
    p = tmp_path / "outline.csv"
    p.write_text((header + "\n" if header else "") + "\n".join(f"{x},{y}" for x, y in rows) + "\n")
    return p


# ------------------------------------------------------------------ outline
def test_parametric_outline_dimensions():
    pts = parametric_outline(132.0, 28.0, 6.0, 20.0, 14.0, 0.5)
    spec = arch_specimen(pts)
    x0, y0, x1, y1 = spec.polygon.bounds
    assert (x0, y0, x1, y1) == pytest.approx((0.0, 0.0, 132.0, 28.0), abs=1e-9)
    assert spec.size["support_length_m"] == pytest.approx(40.0)  # two 20 m feet
    # vertical thickness at the crown = crown_thickness_m
    crown = spec.polygon.intersection(__import__("shapely").geometry.LineString([(66.0, -1), (66.0, 30)]))
    assert crown.length == pytest.approx(6.0, rel=1e-6)


def test_spring_height_raises_the_intrados_onto_vertical_inner_faces():
    import shapely.geometry as sg
    L, H, t, w, he, hs = 132.0, 28.0, 6.0, 20.0, 20.0, 16.0
    spec = arch_specimen(parametric_outline(L, H, t, w, he, 0.5, hs))
    assert spec.polygon.is_valid and spec.polygon.bounds == pytest.approx((0.0, 0.0, L, H), abs=1e-9)
    assert spec.size["support_length_m"] == pytest.approx(2 * w)  # the feet still stand on the ground
    # the crown keeps its thickness; the opening under it now starts at the springing height
    assert spec.polygon.intersection(sg.LineString([(66.0, -1), (66.0, 30)])).length == pytest.approx(t, rel=1e-6)
    # the foot's inner face is vertical from the ground to the springing: rock on its outer side,
    # opening on its inner side, at every height below the springing
    for y in (0.5, 0.5 * hs, hs - 0.5):
        assert spec.polygon.contains(sg.Point(w - 0.25, y)) and not spec.polygon.contains(sg.Point(w + 0.25, y))
    assert sg.LineString([(w + 0.5, -1), (w + 0.5, 30)]).intersection(spec.polygon).bounds[1] > hs
    # the opening grows by the integral of hs u^2 over the clear span: (L - 2 w) hs / 3
    base = arch_specimen(parametric_outline(L, H, t, w, he, 0.5))
    assert base.area - spec.area == pytest.approx((L - 2 * w) * hs / 3, rel=1e-3)


def test_outline_csv_roundtrip(tmp_path):
    rows = [(0, 0), (10, 0), (10, 2), (6, 2), (6, 1), (4, 1), (4, 2), (0, 2)]
    pts = read_outline_csv(write_csv(tmp_path, rows + [rows[0]]))  # closing point repeated
    assert len(pts) == len(rows)
    spec = arch_specimen(pts)
    assert spec.area == pytest.approx(20.0 - 2.0)
    assert spec.size["support_length_m"] == pytest.approx(10.0)


@pytest.mark.parametrize("rows, pattern", [
    ([(0, 0), (1, 0)], "at least 3"),
    ([(0, 0), (4, 0), (0, 3), (4, 3)], "self-intersecting"),  # a bow tie
    ([(0, 0), (4, 1), (2, 3)], "no horizontal edge"),
])
def test_outline_csv_rejected(tmp_path, rows, pattern):
    p = write_csv(tmp_path, rows)
    with pytest.raises(ParameterError, match="outline_csv.*" + pattern):
        Arch(options={"outline_csv": str(p)}, resolution=1.0)


def test_outline_csv_missing_and_garbled(tmp_path):
    with pytest.raises(ParameterError, match="outline_csv.*no such file"):
        Arch(options={"outline_csv": str(tmp_path / "none.csv")})
    p = tmp_path / "bad.csv"
    p.write_text("x,y\n0,0\n1,zero\n")
    with pytest.raises(ParameterError, match="outline_csv.*line 3"):
        Arch(options={"outline_csv": str(p)})


# ------------------------------------------------------------------ gravity equilibrium
def test_gravity_reaction_equals_weight():
    """Exact: at equilibrium the fixed supports carry the whole weight, sum(m_i) g, and no
    net horizontal force. Checked to 1e-6 of the weight."""
    sc = Arch(resolution=1.5, options={**SMALL, "equilibrium_ratio": 5e-8, "gravity_steps": 600000})
    sc.init_runtime()
    asm, loading, support = sc.build()
    model = Model(asm, loading, sc.settings)
    solver = Solver(model)
    steps = sc.equilibrate(model, solver, Progress(False))
    g = sc.gravity_summary(model, solver, support, steps, sc.monitoring_nodes(asm))
    rho = sc.rock.minerals[0].density_kg_m3
    assert g["weight_n_per_m"] == pytest.approx(rho * 9.81 * asm.zone_areas().sum(), rel=1e-12)
    assert g["weight_n_per_m"] == pytest.approx(rho * 9.81 * sc.specimen.area, rel=1e-9)  # zones tile the outline
    assert abs(g["reaction_weight_error"]) < 1e-6
    assert abs(g["support_reaction_n_per_m"][0]) < 1e-6 * g["weight_n_per_m"]
    assert g["gravity_failed_contacts"]["intact"] == model.C
    # the feet are the only support: every fixed node lies on the ground
    assert np.allclose(asm.node_ref[support, 1], 0.0)
    # symmetric outline: the crown sags, the quarter points move less
    d = g["dead_weight_monitor_displacement_m"]
    assert d["crown"] > max(d["quarter_left"], d["quarter_right"]) > 0


# ------------------------------------------------------------------ strength reduction
def test_srm_trial_cap_follows_the_gravity_equilibrium():
    # default: twice the gravity equilibrium's steps, never below 100,000; an explicit cap wins
    assert Arch().srm_cap(390_000) == 780_000
    assert Arch().srm_cap(20_000) == 100_000
    assert Arch(options={"srm_relaxation_times": 0.5}).srm_cap(390_000) == 195_000
    assert Arch(options={"srm_steps": 40_000}).srm_cap(390_000) == 40_000


def test_bisection_logic_on_a_step_function():
    """strength_reduction on a known threshold: bracket, tolerance, trial order."""
    seen = []
    res = strength_reduction(lambda F: seen.append(F) or F > 5.3, tolerance=0.1, f_start=2.0, f_max=64.0)
    lo, hi = res["fos_bracket"]
    assert lo < 5.3 <= hi and hi - lo <= 0.1
    assert seen[:3] == [2.0, 4.0, 8.0]
    assert res["factor_of_safety"] == pytest.approx(0.5 * (lo + hi))
    censored = strength_reduction(lambda F: False, 0.1, 2.0, 16.0)
    assert censored["fos_censored"] and censored["fos_bracket"] == [16.0, None]


@pytest.fixture(scope="module")
def srm_small(tmp_path_factory):
    out = tmp_path_factory.mktemp("arch_srm")
    sc = Arch(resolution=1.5, options={**SMALL, "gravity_m_s2": 981.0, "srm_tolerance": 0.25, "srm_steps": 40000})
    return sc.run(out=out, progress=False), out


def test_srm_bracket_on_a_real_arch(srm_small):
    s, out = srm_small
    lo, hi = s["fos_bracket"]
    assert 1.0 < lo < hi and hi - lo <= 0.25
    assert lo <= s["factor_of_safety"] <= hi
    trials = s["trials"]
    stable = [t["trial_factor"] for t in trials if not t["failed"]]
    failed = [t["trial_factor"] for t in trials if t["failed"]]
    assert max(stable) == lo and min(failed) == hi  # every stable F below every failed F
    runaway = 5.0 * max(s["dead_weight_monitor_displacement_m"].values())  # srm_runaway_ratio default
    for t in trials:  # the stated criterion, and nothing else, decides
        assert t["failed"] == (not t["converged"] or t["monitor_increment_m"] > runaway)
    # a failed trial fails more contacts than any stable one
    worst_stable = max(t["new_failed_tension"] + t["new_failed_shear"] for t in trials if not t["failed"])
    least_failed = min(t["new_failed_tension"] + t["new_failed_shear"] for t in trials if t["failed"])
    assert least_failed > worst_stable
    loc = s["failure_location"]["centroid_m"]
    assert 0 < loc[0] < 24 and 0 < loc[1] < 8
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["fos_bracket"] == [lo, hi]
    assert (out / "curves.csv").read_text().startswith("trial,trial_factor,failed")
    assert (out / "contacts.pvd").exists()


def test_srm_independent_trials(srm_small):
    """Trials restore the equilibrated state: a repeated factor gives the same trial."""
    s, _ = srm_small
    hi = s["fos_bracket"][1]
    sc = Arch(resolution=1.5, options={**SMALL, "gravity_m_s2": 981.0, "srm_tolerance": 100.0,
                                       "srm_steps": 40000, "srm_f_start": hi, "srm_f_max": hi})
    again = sc.run(out=None, progress=False)["trials"][0]
    first = next(t for t in s["trials"] if t["trial_factor"] == s["fos_bracket"][1])
    for k in ("failed", "steps", "new_failed_tension", "new_failed_shear", "max_displacement_m"):
        assert again[k] == first[k]


# ------------------------------------------------------------------ lifetime
def test_lifetime_longer_for_shorter_microcracks():
    """Charles law: smaller initial cracks grow slower (v ~ (K/K_Ic)^n, K ~ sqrt(a)):
    the lifetime of the same arch rises as a0 falls."""
    lives = []
    # measured (seed 0, 24 m arch at 20 g), lifetimes in s for a0 = 0.05 / 0.04 / 0.03 / 0.025 / 0.02 /
    # 0.015 m: IEEE-strict (the default since session 25) 0 (breaks at creep start), 4.1e14, 3.7e15,
    # 1.7e16, 4263, > 1e17; fast math (session 24's VM kind) 8.6e13, 7.6, 3.8e15, 1.7e16, 8.6e16,
    # > 1e17. The trend holds in both, but at this size one realisation in six can collapse early,
    # a different one in each: so the test compares the medians of the three longer and the three
    # shorter cracks, not two single runs
    for a0 in (0.05, 0.04, 0.03, 0.025, 0.02, 0.015):
        sc = Arch(resolution=1.5, options={**SMALL, "mode": "lifetime", "gravity_m_s2": 196.0, "a0_mean_m": a0,
                                           "checkpoint_every_s": 0, "relax_steps": 10000, "collapse_steps": 20000,
                                           "t_max_s": 1e17})
        s = sc.run(out=None, progress=False)
        assert s["a0_mean_realised_m"] == pytest.approx(a0, rel=0.3)
        assert s["initial_crack_ratio_C"] == pytest.approx(2 * a0 / s["mean_subcontact_length_m"])
        lives.append(s["lifetime_s"])
    # lifetime_s of a censored run is the horizon: a lower bound, so the check holds either way
    longer, shorter = np.median(lives[:3]), np.median(lives[3:])
    assert shorter > 10 * longer > 0, lives


@pytest.mark.slow  # three runs, ~10-25 s (kernel compilation per model dominates); run with -m slow
def test_lifetime_stop_and_resume_is_bit_for_bit(tmp_path):
    """A lifetime run stopped after 5 creep steps and resumed from its checkpoint writes the
    same curves as the uninterrupted run (CPU, deterministic)."""
    opts = {**SMALL, "mode": "lifetime", "gravity_m_s2": 196.0, "a0_mean_m": 0.03, "relax_steps": 10000,
            "collapse_steps": 20000, "t_max_s": 10.0, "checkpoint_every_s": 0}
    Arch(resolution=1.5, options=opts).run(out=tmp_path / "whole", progress=False)
    with pytest.raises(KeyboardInterrupt, match="stopped at creep step 5"):
        Arch(resolution=1.5, options={**opts, "stop_after_creep_steps": 5}).run(out=tmp_path / "cut", progress=False)
    assert (tmp_path / "cut" / "checkpoint.npz").exists() and not (tmp_path / "cut" / "summary.json").exists()
    s = Arch(resolution=1.5, options={**opts, "resume": True}).run(out=tmp_path / "cut", progress=False)
    assert s["resumed_at_s"] > 0
    assert (tmp_path / "cut" / "curves.csv").read_text() == (tmp_path / "whole" / "curves.csv").read_text()
    assert not (tmp_path / "cut" / "checkpoint.npz").exists()


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("opts, pattern", [
    ({"span_m": -5}, r"option span_m = -5 m is outside its valid range \(0, inf\) m"),
    ({"height_m": 200}, r"option height_m = 200 m is outside its valid range \(0, span_m = 132\) m"),
    ({"crown_thickness_m": 30}, r"option crown_thickness_m = 30 m is outside its valid range \(0, height_m = 28\)"),
    ({"foot_width_m": 70}, r"option foot_width_m = 70 m is outside its valid range \(0, span_m / 2 = 66\)"),
    ({"a0_mean_m": 0}, r"option a0_mean_m = 0 m is outside its valid range \(0, inf\) m"),
    ({"a0_mean_m": -0.01}, r"option a0_mean_m"),
    ({"mode": "creep"}, r"option mode = 'creep'; valid: srm, lifetime"),
    ({"srm_tolerance": 0}, r"option srm_tolerance"),
    ({"srm_f_start": 100}, r"option srm_f_start"),
    ({"resume": True}, r"option resume: only mode lifetime checkpoints"),
    ({"end_height_m": 29}, r"option end_height_m = 29 m is outside its valid range \(0, height_m = 28\] m"),
    ({"spring_height_m": 23}, r"option spring_height_m = 23 m is outside its valid range \(0, height_m - crown_thickness_m = 22\) m"),
    ({"spring_height_m": 21.5, "end_height_m": 14},
     r"option spring_height_m = 21.5 m is outside its valid range \(0, extrados height above the feet's inner faces = 21.199"),
    ({"gravity_m_s2": -9.81}, r"option gravity_m_s2 = -9.81 m/s\^2 is outside its valid range \(0, inf\)"),
])
def test_bad_options(opts, pattern):
    with pytest.raises(ParameterError, match=pattern):
        Arch(options=opts)


def test_a0_longer_than_contacts():
    sc = Arch(resolution=1.5, options={**SMALL, "mode": "lifetime", "a0_mean_m": 5.0})
    sc.init_runtime()
    asm, _, _ = sc.build()
    with pytest.raises(ParameterError, match=r"option a0_mean_m = 5 m is outside its valid range \(0, .*\) m: below half the mean"):
        sc.law(asm)


def test_cli_mode_flags(capsys):
    assert get("arch") is Arch
    assert cli(["run", "brazilian", "--srm", "--out", "/nonexistent/never"]) == 2
    assert "--srm: scenario 'brazilian' has no mode 'srm' (valid for: arch, tunnel)" in capsys.readouterr().err
    assert cli(["run", "arch", "--lifetime", "--set", "mode=srm", "--out", "/nonexistent/never"]) == 2
    assert "--lifetime contradicts --set mode=srm" in capsys.readouterr().err

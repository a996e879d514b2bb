"""Creep scenarios (creep-ucs, creep-cstbd): lifetime vs load ratio, creep stages, and
checkpoint / resume that reproduces an uninterrupted run bit for bit (SIGINT, SIGKILL,
stop after N creep steps)."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import scenarios
from scenarios.creep import RunInterrupted
from taichi_rock.params import ParameterError

# Kirchberg II, coarse, seed 0: short-term UCS peak load of this specimen (measured once by
# the scenario itself; given here so that the tests do not repeat the short-term run)
P_ST = 9.3389256556e6
# lifetimes of this specimen (HC-1, coarse, seed 0): 0.80 and 0.85 censored (> 1e10 s), 0.88 6.3e9 s,
# 0.90 6.9e8 s, 0.92 2e-4 s, 0.95 6.9e7 s: steep and not even monotone at this size (one realisation;
# the creep-series doc quotes lifetimes over seeds). On session 24's VM (AMD EPYC, fast math) the
# same seed gave 0.90 9.9e8 s and 0.92 3.2e8 s: not the library versions, as that session thought,
# but the CPU's code generation under fast math (session 25, taichi_rock.runtime). A 1e-3 fall was
# one realisation's, so the test asks only that the lifetime falls
BASE = dict(load_ratio=0.9, short_term_load_n_per_m=P_ST, checkpoint_every_s=0)


def creep_ucs(**opts):
    return scenarios.get("creep-ucs")(rock="kirchberg", resolution="coarse", options={**BASE, **opts})


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    sc = creep_ucs()
    s = sc.run(out=tmp_path_factory.mktemp("ref"), progress=False)
    return s, sc.model.positions(), sc.curves


def test_lifetime_finite_and_falls_with_load_ratio(reference):
    s, _, curves = reference
    assert not s["censored"] and 1e2 < s["lifetime_s"] < 1e10, s["lifetime_s"]
    assert s["law_set"] == "HC-1" and s["stress_pa"] == pytest.approx(0.9 * P_ST / 0.05)
    higher = creep_ucs(load_ratio=0.92).run(progress=False)
    assert higher["lifetime_s"] < s["lifetime_s"]
    # strain only grows under the constant load; the damage index runs 0 -> 1
    e = np.array(curves["axial_strain"])
    assert np.all(np.diff(e) >= -1e-9) and e[-1] > e[0]
    assert curves["damage_index"][0] == 0 and curves["damage_index"][-1] == 1
    # the servo holds the load within 1 % while the specimen stands
    P = np.array(curves["load_n_per_m"])[:-2]  # the last two: the collapse
    assert np.all(np.abs(P / (0.9 * P_ST) - 1) < 0.01)


def test_stop_and_resume_is_bit_identical(reference, tmp_path):
    s_ref, x_ref, curves_ref = reference
    with pytest.raises(RunInterrupted):
        creep_ucs(stop_after_creep_steps=3).run(out=tmp_path, progress=False)
    assert (tmp_path / "checkpoint.npz").exists() and not (tmp_path / "summary.json").exists()
    sc = creep_ucs(resume=True)
    s = sc.run(out=tmp_path, progress=False)
    assert s["lifetime_s"] == s_ref["lifetime_s"] and s["resumed_at_s"] > 0
    assert np.array_equal(sc.model.positions(), x_ref)
    assert sc.curves["time_s"] == curves_ref["time_s"]
    assert not (tmp_path / "checkpoint.npz").exists()


def _cli(out, *extra):
    env = dict(os.environ, ENABLE_TAICHI_HEADER_PRINT="False")
    return [sys.executable, "-m", "taichi_rock.cli", "run", *extra], env


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_killed_cli_run_resumes_to_the_same_lifetime(reference, tmp_path, sig):
    s_ref = reference[0]
    out = tmp_path / "run"
    cmd, env = _cli(out, "creep-ucs", "--rock", "kirchberg", "--resolution", "coarse", "--quiet", "--out",
                    str(out), "--checkpoint-every", "1e-9",
                    *[a for k, v in BASE.items() if k != "checkpoint_every_s" for a in ("--set", f"{k}={v}")])
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    t0 = time.time()
    while not (out / "checkpoint.npz").exists() and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.02)
    assert p.poll() is None, "the run ended before it could be interrupted"
    p.send_signal(sig)
    p.wait(60)
    assert p.returncode == (130 if sig == signal.SIGINT else -signal.SIGKILL)
    assert not (out / "summary.json").exists()  # nothing that looks complete
    cmd, env = _cli(out, "--resume", str(out), "--quiet")
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["lifetime_s"] == s_ref["lifetime_s"] and s["resumed_at_s"] is not None


def test_creep_cstbd_short(tmp_path):
    """CSTBD Mode-I creep, coarse: the load ratio refers to the short-term CSTBD peak of
    the same disc, measured first and reused on a rerun."""
    sc = scenarios.get("creep-cstbd")(rock="kirchberg", resolution="coarse",
                                      options=dict(load_ratio=0.9, diameter_m=0.05, checkpoint_every_s=0))
    s = sc.run(out=tmp_path, progress=False)
    assert (tmp_path / "short-term" / "summary.json").exists()
    st = json.loads((tmp_path / "short-term" / "summary.json").read_text())
    assert s["short_term_load_n_per_m"] == st["peak_load_n_per_m"] and s["load_n_per_m"] == pytest.approx(
        0.9 * st["peak_load_n_per_m"])
    assert s["lifetime_s"] >= 0 and isinstance(s["censored"], bool)


def test_bad_creep_input(tmp_path):
    with pytest.raises(ParameterError, match="law"):
        creep_ucs(law="C-9").run(progress=False)
    with pytest.raises(ParameterError, match="resume"):
        creep_ucs(resume=True).run(out=tmp_path, progress=False)
    with pytest.raises(ParameterError, match="load_ratio"):
        creep_ucs(load_ratio=-0.5)

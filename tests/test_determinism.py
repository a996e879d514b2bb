"""The same seed gives identical results on the CPU; a different seed does not."""
import os

import numpy as np

from scenarios.compression import UniaxialCompression


def _run(seed):
    ucs = UniaxialCompression(rock="coconino", resolution="coarse", seed=seed,
                              options={"max_axial_strain": 0.004, "sample_every": 500})
    s = ucs.run(progress=False)
    return s, ucs.model.positions(), ucs.model.contact_states()


def test_same_seed_identical():
    s1, x1, c1 = _run(7)
    s2, x2, c2 = _run(7)
    assert np.array_equal(x1, x2)
    assert np.array_equal(c1, c2)
    assert s1["peak_stress_pa"] == s2["peak_stress_pa"]
    assert s1["steps"] == s2["steps"]
    s3, x3, _ = _run(8)
    assert s3["n_grains"] != s1["n_grains"] or not np.array_equal(x3, x1)


def test_floating_point_is_ieee_strict_by_default():
    """No fast math unless asked for: (1 + 1e16) - 1e16 is 0 in IEEE f64 (1 is lost in the sum);
    a compiler allowed to reassociate folds it to 1. Fast math made the same seed another
    realisation on another CPU (taichi_rock.runtime)."""
    import taichi as ti

    from taichi_rock import runtime
    assert runtime.current()["fast_math"] is False
    a, c = ti.field(ti.f64, shape=()), ti.field(ti.f64, shape=())

    @ti.kernel
    def lost_in_sum() -> ti.f64:
        return (a[None] + c[None]) - c[None]

    a[None], c[None] = 1.0, 1e16
    assert lost_in_sum() == 0.0


def test_fast_math_switch_reads_the_environment(monkeypatch):
    import pytest

    from taichi_rock import runtime
    for value, expected in (("", False), ("0", False), ("no", False), ("1", True), ("TRUE", True)):
        monkeypatch.setenv(runtime.FAST_MATH_ENV, value)
        assert runtime.default_fast_math() is expected
    monkeypatch.setenv(runtime.FAST_MATH_ENV, "maybe")
    with pytest.raises(ValueError, match="TAICHI_ROCK_FAST_MATH = 'maybe'.*valid"):
        runtime.default_fast_math()


def test_summary_records_what_made_the_numbers(tmp_path):
    import json

    import numpy
    ucs = UniaxialCompression(rock="coconino", resolution="coarse", seed=3,
                              options={"max_axial_strain": 0.001, "sample_every": 500})
    ucs.run(out=tmp_path, progress=False)
    prov = json.loads((tmp_path / "summary.json").read_text())["provenance"]
    assert prov["fast_math"] is False and prov["arch"] == "cpu" and prov["precision"] == "f64"
    assert prov["backend"] in ("x64", "arm64") and "gpu" not in prov  # the backend read back from Taichi
    assert prov["numpy"] == numpy.__version__ and prov["taichi"] == "1.7.4" and prov["cpu"]


def test_gpu_without_a_gpu_is_a_clear_error_not_a_crash():
    """On a machine without CUDA or Vulkan, ``--arch gpu`` names the parameter and its valid value
    (Taichi's own ti.gpu probed OpenGL there and crashed the process with a segmentation fault).
    Run in a subprocess, so that a crash fails this test and not the worker."""
    import subprocess
    import sys

    import pytest

    from taichi_rock import runtime
    from taichi_rock.params import ParameterError
    try:
        runtime.gpu_backend()
    except ParameterError:
        pass
    else:
        pytest.skip("this machine has a GPU backend")
    r = subprocess.run([sys.executable, "-m", "taichi_rock.cli", "bench", "--grains", "20", "--steps", "10",
                        "--arch", "gpu"], capture_output=True, text=True, timeout=300, check=False)
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "error: arch = 'gpu'" in r.stderr and "valid here: 'cpu'" in r.stderr


def test_resume_keeps_the_float_mode_the_folder_was_made_with(tmp_path, monkeypatch, capsys):
    """A results folder records fast_math in run.json; one written before session 25 has none and
    ran with fast math. Resuming sets the mode from the folder, whatever the environment says, for
    that command only: the environment is as before once ``main`` returns (a test that resumed an
    old folder had switched fast math on for every later test in its process)."""
    import json

    import scenarios
    from taichi_rock import cli, runtime
    from taichi_rock.params import ParameterError
    seen = []

    def get(name):  # the scenario lookup comes right after the float mode is set
        seen.append(runtime.default_fast_math())
        raise ParameterError("stopped before building")

    monkeypatch.setattr(scenarios, "get", get)
    spec = {"scenario": "ucs", "rock": "coconino", "seed": 0, "resolution": "coarse", "arch": "cpu",
            "precision": "f64", "options": {}}
    for recorded, env, expected in ((None, "0", True), (False, "1", False), (True, "0", True)):
        monkeypatch.setenv(runtime.FAST_MATH_ENV, env)
        folder = tmp_path / f"run_{recorded}"
        folder.mkdir()
        (folder / "run.json").write_text(json.dumps(spec if recorded is None else {**spec, "fast_math": recorded}))
        assert cli.main(["run", "--resume", str(folder)]) == 2
        assert "stopped before building" in capsys.readouterr().err
        assert seen.pop() is expected
        assert os.environ[runtime.FAST_MATH_ENV] == env
    monkeypatch.delenv(runtime.FAST_MATH_ENV)
    assert cli.main(["run", "--resume", str(tmp_path / "run_None")]) == 2 and seen.pop() is True
    assert runtime.FAST_MATH_ENV not in os.environ

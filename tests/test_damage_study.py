"""Damage study (issue #7, item 3): interpolation at a stress level, the confinement verdict and the
study driver's pure parts, on synthetic curves with exact answers."""
import json
import math

import numpy as np
import pytest

from taichi_rock.analysis.confinement import (VERDICTS, confinement_verdict, value_at_stress,
                                              values_at_stresses)


# --------------------------------------------------------------------- value_at_stress
def test_value_at_stress_linear_interpolation_is_exact():
    s = np.array([0.0, 100.0, 200.0, 300.0])
    dn = np.array([0.0, 0.1, 0.5, 1.0])
    assert value_at_stress(s, dn, 150.0) == pytest.approx(0.3)
    assert value_at_stress(s, dn, 250.0) == pytest.approx(0.75)
    assert value_at_stress(s, dn, 200.0) == pytest.approx(0.5)   # on a sample
    assert value_at_stress(s, dn, 0.0) == 0.0                    # the first sample
    assert value_at_stress(s, dn, 300.0) == 1.0                  # the peak


def test_value_at_stress_takes_the_first_upward_crossing_and_ignores_post_peak():
    # a stress drop before the peak: 0, 100, 200, 150, 250 (peak), then post-peak 100
    s = np.array([0.0, 100.0, 200.0, 150.0, 250.0, 100.0])
    v = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    # 175 is crossed first between samples 1 and 2 (not again between 3 and 4)
    assert value_at_stress(s, v, 175.0) == pytest.approx(1.75)
    # 100 first reached at sample 1; the post-peak sample 5 (also 100) is never used
    assert value_at_stress(s, v, 100.0) == pytest.approx(1.0)


def test_value_at_stress_nan_outside_the_pre_peak_range():
    s = np.array([10.0, 20.0, 30.0, 25.0])
    v = np.array([0.0, 0.5, 1.0, 1.0])
    assert math.isnan(value_at_stress(s, v, 5.0))    # below the first sample (triaxial: below s3)
    assert math.isnan(value_at_stress(s, v, 31.0))   # above the peak: not reached
    assert math.isnan(value_at_stress(s, v, float("nan")))
    np.testing.assert_allclose(values_at_stresses(s, v, [15.0, 30.0, 40.0]), [0.25, 1.0, np.nan])


def test_value_at_stress_rejects_mismatched_arrays():
    with pytest.raises(ValueError):
        value_at_stress([1.0, 2.0], [1.0], 1.5)


# --------------------------------------------------------------------- confinement_verdict
def _curves(s3_mpa, shift_mpa):
    """Dn(s1) = clip((s1 - 100 - shift)/400, 0, 1): damage delayed by ``shift`` MPa; samples every 1 MPa
    (on the kinks, so linear interpolation is exact)."""
    s = np.linspace(s3_mpa, 600.0, int(round(600.0 - s3_mpa)) + 1) * 1e6
    return s, np.clip((s / 1e6 - 100.0 - shift_mpa) / 400.0, 0.0, 1.0)


def test_constructed_curves_higher_confinement_less_damage_holds():
    by = {}
    for s3, shift in ((10e6, 0.0), (20e6, 50.0), (30e6, 100.0)):
        s, dn = _curves(s3 / 1e6, shift)
        by[s3] = {seed: value_at_stress(s, dn + 0.01 * seed, 300e6) for seed in range(3)}
    v = confinement_verdict(by, 300e6)
    assert v.verdict == "holds"
    # exact: (300 - 100 - shift)/400 + mean(0, 0.01, 0.02)
    np.testing.assert_allclose(v.mean, [0.5 + 0.01, 0.375 + 0.01, 0.25 + 0.01])
    assert v.confining_pa == [10e6, 20e6, 30e6]
    assert (v.seeds_strict, v.seeds_weak, v.seeds_paired) == (3, 3, 3)
    assert v.sd[0] == pytest.approx(0.01)


def test_verdict_categories():
    assert confinement_verdict({10: [0.3], 20: [0.2], 30: [0.1]}).verdict == "holds"
    assert confinement_verdict({10: [0.3], 20: [0.1], 30: [0.1]}).verdict == "holds weakly"
    assert confinement_verdict({10: [0.3], 20: [0.4], 30: [0.1]}).verdict == "partly"
    assert confinement_verdict({10: [0.0], 20: [0.0], 30: [0.0]}).verdict == "no difference"
    assert confinement_verdict({10: [0.1], 20: [0.2], 30: [0.3]}).verdict == "does not hold"
    assert confinement_verdict({10: [0.1], 20: [0.0], 30: [0.1]}).verdict == "does not hold"
    assert confinement_verdict({10: [0.1], 20: [float("nan")]}).verdict == "no data"
    assert set(VERDICTS) >= {"holds", "holds weakly", "partly", "no difference", "does not hold", "no data"}


def test_verdict_orders_pressures_and_uses_means():
    # keys given out of order; means 0.2, 0.15, 0.1 -> holds although one seed rises
    v = confinement_verdict({30e6: {0: 0.1, 1: 0.1}, 10e6: {0: 0.3, 1: 0.1}, 20e6: {0: 0.1, 1: 0.2}})
    assert v.confining_pa == [10e6, 20e6, 30e6]
    np.testing.assert_allclose(v.mean, [0.2, 0.15, 0.1])
    assert v.verdict == "holds"
    assert (v.seeds_strict, v.seeds_weak, v.seeds_paired) == (0, 1, 2)  # seed 0: 0.3, 0.1, 0.1 (weak)


def test_verdict_tolerance_turns_noise_into_ties():
    by = {10: [0.01], 20: [-0.01], 30: [0.0]}
    assert confinement_verdict(by).verdict == "partly"
    assert confinement_verdict(by, atol=0.02).verdict == "no difference"
    assert confinement_verdict({10: [0.4], 20: [-0.01], 30: [0.0]}, atol=0.02).verdict == "holds weakly"
    with pytest.raises(ValueError):
        confinement_verdict(by, atol=-1.0)


def test_verdict_drops_missing_values_and_pairs_only_complete_seeds():
    v = confinement_verdict({10: {0: 0.3, 1: 0.4}, 20: {0: 0.2, 1: float("nan")}, 30: {0: 0.1, 1: 0.2}})
    assert v.n == [2, 1, 2]
    assert v.seeds_paired == 1 and v.seeds_strict == 1
    v = confinement_verdict({10e6: [0.3], 20e6: [0.2], 30e6: [float("nan")]})
    assert v.confining_pa == [10e6, 20e6] and "30 MPa" in v.note


# --------------------------------------------------------------------- driver
def test_group_id_and_statistics():
    from scenarios import damage_study as ds
    assert ds.group_id("ucs_coconino_s1_coarse") == "ucs_coconino_coarse"
    assert ds.group_id("triaxial_kirchberg_s2_coarse_confining_pa=1e7") == "triaxial_kirchberg_coarse_confining_pa=1e7"
    m, sd, n = ds.mean_sd([1.0, 2.0, 3.0, None, float("nan")])
    assert (m, sd, n) == (2.0, 1.0, 3)
    assert ds.fmt_ms([0.1, 0.3], of=3) == "0.2 +- 0.14 (2/3)"
    assert ds.fmt_ms([], of=3) == "not found"


def test_references_match_the_thesis_tables():
    from scenarios import damage_study as ds
    r = ds.references("coconino", "cstbd", theta_deg=27.2, alpha=0.3)
    assert [v for v, k, _ in r["crack_initiation_ratio"] if k == "UDEC"] == [0.691]
    r = ds.references("kirchberg", "triaxial", s3_pa=20e6)
    assert [v for v, k, _ in r["damage_Dn_at_volumetric_reversal"]] == [0.11]
    assert [v for v, k, _ in r["damage_DW_at_volumetric_reversal"] if k == "lab"] == [0.22]  # mean over s3
    r = ds.references("ldb", "ucs", s3_pa=0.0)
    assert [v for v, k, _ in r["crack_initiation_stress_ratio"]] == [0.39]
    assert [v for v, k, _ in r["crack_damage_stress_ratio"]] == [0.75]


def _run(s3, seed, shift, dw_min=0.0):
    s, dn = _curves(s3 / 1e6, shift)
    dw = dn.copy()
    dw[1] = dw_min
    return {"scenario": "triaxial", "excluded": None, "s3_pa": s3, "seed": seed,
            "series": {"axial_stress_pa": s, "Dn": dn, "failed_fraction": 0.5 * dn, "DW": dw}}


def test_confinement_study_on_constructed_runs():
    from scenarios import damage_study as ds
    runs = [_run(s3, seed, shift + 5 * seed, dw_min=-0.03 if seed == 1 else 0.0)
            for s3, shift in ((10e6, 0.0), (20e6, 50.0), (30e6, 100.0)) for seed in range(3)]
    runs.append({**_run(0.0, 0, 0.0), "excluded": "no peak"})  # excluded runs are left out
    assert ds.dw_noise_floor(runs) == pytest.approx(0.03)
    study = ds.confinement_study(runs, [150e6, 300e6], atol={"DW": 0.03})
    v150, v300 = study["Dn"]
    # at 150 MPa: 10 MPa: (50 - 5 seed)/400 -> mean 0.1125; 20 MPa: 0 (shift 50 + 5 seed); 30 MPa: 0
    np.testing.assert_allclose(v150.mean, [0.1125, 0.0, 0.0])
    assert v150.verdict == "holds weakly" and v150.seeds_strict == 0 and v150.seeds_weak == 3
    np.testing.assert_allclose(v300.mean, [0.4875, 0.3625, 0.2375])
    assert v300.verdict == "holds" and v300.seeds_strict == 3
    assert study["failed_fraction"][1].mean == pytest.approx([0.24375, 0.18125, 0.11875])
    assert study["DW"][1].atol == 0.03


def _write_run(folder, scenario, stopped_by, n=101):
    """A synthetic results folder: load rising linearly to its peak at the last-but-one sample."""
    from taichi_rock import io
    folder.mkdir()
    load = np.concatenate([np.linspace(0.0, 1e6, n - 1), [0.5e6]])
    failed = np.zeros(n)
    failed[40:] = np.linspace(1.0, 100.0, n - 40).round()  # first failure at sample 40 (P = 0.4 Pmax)
    failed[n - 2] = 100.0
    failed[n - 1] = 120.0
    io.write_curves(folder / "curves.csv", {"step": np.arange(n), "axial_strain": np.linspace(0, 1e-3, n),
                                            "lateral_strain": np.zeros(n), "load_n_per_m": load,
                                            "axial_stress_pa": load / 0.05, "failed_tension": failed,
                                            "failed_shear": np.zeros(n)})
    summary = {"scenario": scenario, "rock": "coconino", "seed": 0, "resolution": "coarse", "n_subcontacts": 400,
               "options": {"diameter_m": 0.05, "max_axial_strain": 0.03}, "peak_load_n_per_m": 1e6,
               "stopped_by": stopped_by}
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def test_analyse_run_disc_thresholds_and_exclusion(tmp_path):
    from scenarios import damage_study as ds
    r = ds.analyse_run(_write_run(tmp_path / "brazilian_coconino_s0_coarse", "brazilian", "post-peak drop"))
    assert r["excluded"] is None
    m = r["metrics"]
    # CI: first growth by max(1, ceil(0.005 * 100)) = 1 contact, at sample 40, P = 40/99 Pmax
    assert m["ci_ratio"] == pytest.approx(40 / 99)
    assert m["dn_ci"] == pytest.approx(0.01)
    assert r["nc_peak"] == 100
    assert m["dn_rev"] is None  # no volumetric strain for a disc
    r = ds.analyse_run(_write_run(tmp_path / "brazilian_coconino_s1_coarse", "brazilian", "max_axial_strain"))
    assert r["excluded"] and "max_axial_strain" in r["excluded"]
    assert all(v is None for v in r["metrics"].values())


def test_a_run_unstable_only_after_its_peak_is_used_one_unstable_before_is_not(tmp_path):
    from scenarios import damage_study as ds
    after = "numerical instability after the peak: node 7 moves 1e-5 m per step"
    r = ds.analyse_run(_write_run(tmp_path / "brazilian_coconino_s0_coarse", "brazilian", after))
    assert r["excluded"] is None and r["metrics"]["ci_ratio"] == pytest.approx(40 / 99)
    r = ds.analyse_run(_write_run(tmp_path / "brazilian_coconino_s1_coarse", "brazilian",
                                  "numerical instability before the peak: node 7 moves 1e-5 m per step"))
    assert r["excluded"] and "no peak" in r["excluded"]

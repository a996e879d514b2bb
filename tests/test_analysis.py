"""Damage indices, energy densities and crack thresholds (taichi_rock.analysis) against exact answers.

Synthetic curves with closed-form energies and known kinks, Table 3.7's fit forms, and one
coarse simulated triaxial test whose curve-based energy densities are compared with the
solver's own energy account.
"""
import json

import numpy as np
import pytest

from taichi_rock.analysis import cli_analyse, damage, energy, irrecoverable, thresholds

E3, MU = 60e9, 0.25          # 3D lab rock
E2, NU2 = 40e9, 0.30         # apparent plane-strain constants of a 2D run
RTOL = 64 * np.finfo(float).eps


def hooke_curve(s3, dimension, n=101, s1_max=200e6):
    """Exact linear-elastic triaxial curve from the hydrostatic state s1 = s3 to s1_max.

    Strains are absolute (from the unloaded state), compression positive axially, the
    lateral strain extension positive.
    """
    s1 = np.linspace(s3, s1_max, n)
    if dimension == 3:
        e1 = (s1 - 2 * MU * s3) / E3
        e3 = (s3 - MU * (s1 + s3)) / E3
        return s1, e1, -e3, E3, MU
    e1 = (s1 - NU2 * s3) / E2
    e3 = (s3 - NU2 * s1) / E2
    return s1, e1, -e3, E2, NU2


# --------------------------------------------------------------------- energy: exact answers
@pytest.mark.parametrize("dimension", [2, 3])
@pytest.mark.parametrize("s3", [0.0, 10e6])
def test_linear_elastic_curve_stores_all_work(dimension, s3):
    s1, e1, el, E, mu = hooke_curve(s3, dimension)
    en = energy.energy_densities(e1, el, s1, s3, E, mu, dimension)
    scale = en.outer_work[-1]
    np.testing.assert_allclose(en.outer_work, en.elastic, rtol=0, atol=RTOL * scale)
    np.testing.assert_allclose(en.dissipated, 0.0, atol=RTOL * scale)
    # Eq. 3.15 (and its 2D form) is 1/2 sum(s_i e_i) over the loaded directions
    n_lat = 2 if dimension == 3 else 1
    np.testing.assert_allclose(en.elastic, 0.5 * (s1 * e1 - n_lat * s3 * el), rtol=1e-12)


@pytest.mark.parametrize("dimension", [2, 3])
def test_elastic_constants_and_tangent_of_a_linear_curve(dimension):
    s1, e1, el, E, mu = hooke_curve(10e6, dimension)
    E_fit, mu_fit = energy.elastic_constants_from_curve(e1, el, s1, 10e6)
    assert E_fit == pytest.approx(E, rel=1e-10) and mu_fit == pytest.approx(mu, rel=1e-10)
    et = damage.tangent_modulus(e1, s1)
    np.testing.assert_allclose(et, E, rtol=1e-9)
    de = damage.modulus_damage_index(et, damage.reference_modulus(et))
    np.testing.assert_allclose(de, 0.0, atol=1e-9)


def test_uniaxial_elastic_energy_is_s_squared_over_2E():
    assert energy.elastic_energy_density(193.35e6, 0.0, E3, MU) == pytest.approx(193.35e6 ** 2 / (2 * E3))
    # s2 = s3 form of the isotropic energy: [s1^2 + 2 s3^2 - 2 mu (2 s1 s3 + s3^2)]/(2E)
    s1, s3 = 300e6, 20e6
    expect = (s1 ** 2 + 2 * s3 ** 2 - 2 * MU * (2 * s1 * s3 + s3 ** 2)) / (2 * E3)
    assert energy.elastic_energy_density(s1, s3, E3, MU) == pytest.approx(expect, rel=1e-14)


def bilinear_ucs(n1=41, n2=41):
    """Elastic (E = 50 GPa) to 100 MPa, then hardening at 10 GPa to 4e-3 strain; kink on a sample."""
    E, Eh, ey, e_end = 50e9, 10e9, 2e-3, 4e-3
    e = np.concatenate([np.linspace(0.0, ey, n1), np.linspace(ey, e_end, n2)[1:]])
    s = np.where(e <= ey, E * e, E * ey + Eh * (e - ey))
    return e, s, E, Eh, ey


def test_bilinear_curve_has_the_closed_form_dissipation():
    e, s, E, Eh, ey = bilinear_ucs()
    en = energy.energy_densities(e, np.zeros_like(e), s, 0.0, E, 0.2, dimension=3)
    sy = E * ey
    uf = np.where(e <= ey, 0.5 * E * e ** 2, 0.5 * E * ey ** 2 + sy * (e - ey) + 0.5 * Eh * (e - ey) ** 2)
    ud = uf - s ** 2 / (2 * E)  # unloading along the initial modulus
    np.testing.assert_allclose(en.outer_work, uf, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(en.dissipated, ud, rtol=1e-10, atol=1e-6)
    # at the end: U_F = 1e5 + 2e5 + 2e4, U_E = (120 MPa)^2/(2 x 50 GPa) = 1.44e5, U_D = 1.76e5 J/m^3
    assert en.outer_work[-1] == pytest.approx(3.2e5, rel=1e-12)
    assert en.dissipated[-1] == pytest.approx(1.76e5, rel=1e-12)
    dw = damage.dissipation_damage_index(en.dissipated, len(e) - 1)
    assert dw[-1] == 1.0 and np.all(dw[e <= ey] == pytest.approx(0.0, abs=1e-12))
    # DE = 1 - Eh/E = 0.8 once the tangent window no longer straddles the kink
    h = 2
    et = damage.tangent_modulus(e, s, half_window=h)
    de = damage.modulus_damage_index(et, damage.reference_modulus(et))
    k = int(np.argmax(e >= ey))
    np.testing.assert_allclose(de[: k - h + 1], 0.0, atol=1e-9)
    np.testing.assert_allclose(de[k + h:], 0.8, atol=1e-9)


# --------------------------------------------------------------------- fits (Eq. 3.17, 3.18)
def test_eq_3_17_fit_recovers_table_3_7_parameters():
    """Data generated from Table 3.7 (U_D, s3 = 10 MPa); A2 held at the table's value."""
    p = energy.thesis_table_3_7()[("U_D", "10 MPa")]
    s1 = np.linspace(20e6, 312.09e6, 40)
    y = energy.eq_3_17(s1, p["A1"], p["A2"], p["A3"], p["A4"])
    f = energy.fit_eq_3_17(s1, y, a2_pa=p["A2"])
    for k in ("A1", "A3", "A4"):
        assert f.params[k] == pytest.approx(p[k], rel=1e-6), k
    assert f.r2 == pytest.approx(1.0, abs=1e-10)
    # A1 and A2 only enter as A1 exp(-A2/A3): another A2 fits as well, with the same amplitude
    g = energy.fit_eq_3_17(s1, y, a2_pa=0.0)
    assert g.r2 == pytest.approx(1.0, abs=1e-10)
    assert g.amplitude == pytest.approx(f.amplitude, rel=1e-6)


def test_eq_3_18_fit_recovers_table_3_7_all_data_parameters():
    p = energy.thesis_table_3_7()[("E_T", "all")]
    s1, s3 = [], []
    for c, peak in ((10e6, 312.09e6), (20e6, 389.06e6), (30e6, 417.02e6)):
        s = np.linspace(140e6, peak, 15)
        s1.append(s)
        s3.append(np.full_like(s, c))
    s1, s3 = np.concatenate(s1), np.concatenate(s3)
    y = energy.eq_3_18(s1, s3, p["A5"], p["A6"], p["A7"], p["A8"], p["A9"])
    f = energy.fit_eq_3_18(s1, s3, y, a7_pa=p["A7"])
    for k in ("A5", "A6", "A8", "A9"):
        assert f.params[k] == pytest.approx(p[k], rel=1e-5), k
    assert f.r2 == pytest.approx(1.0, abs=1e-10)


def test_table_3_7_tangent_fits_give_the_thesis_damage_at_peak():
    """DE at the peak from the Eq. 3.17 E_T fits, E_T0 = mean vertical intercept (Section 3.4.1.2).

    The thesis quotes DE = 0.65 at the peak for the Eq. 3.17 fits; the printed parameters give
    0.62 (0.53, 0.67, 0.65 at s3 = 10, 20, 30 MPa), within the rounding of Table 3.7 and of the
    peak at which the thesis evaluates.
    """
    t = energy.thesis_table_3_7()
    peaks = {"10 MPa": 312.09e6, "20 MPa": 389.06e6, "30 MPa": 417.02e6}
    f = lambda lab, s: energy.eq_3_17(s, *(t[("E_T", lab)][k] for k in ("A1", "A2", "A3", "A4")))  # noqa: E731
    et0 = np.mean([f(lab, 0.0) for lab in peaks])
    de = [1 - f(lab, s) / et0 for lab, s in peaks.items()]
    assert np.mean(de) == pytest.approx(0.65, abs=0.04)


# --------------------------------------------------------------------- damage indices
def test_contact_damage_index_is_monotone_in_unit_interval():
    rng = np.random.default_rng(7)
    counts = np.cumsum(rng.poisson(3.0, 80))
    ipk = 60
    dn = damage.contact_damage_index(counts, ipk)
    assert dn[ipk] == 1.0 and dn[0] >= 0
    assert np.all(np.diff(dn[: ipk + 1]) >= 0) and np.all((dn[: ipk + 1] >= 0) & (dn[: ipk + 1] <= 1))
    assert damage.contact_damage_index(counts)[-1] == 1.0  # Eq. 4.18: normalised at the last sample
    assert np.all(damage.contact_damage_index(np.zeros(5), 3) == 0.0)


def test_acoustic_emission_index_is_one_at_the_crack_damage_stress():
    s = np.linspace(0, 100e6, 101)
    n_ae = (s / 100e6) ** 3 * 1000
    dae = damage.acoustic_emission_damage_index(n_ae, s, 75e6)
    assert dae[75] == pytest.approx(1.0) and dae[0] == 0.0


# --------------------------------------------------------------------- thresholds
def kinked_lab_curve(s_ci=0.4, s_cd=0.75, n=201, peak=200e6, axial_ratio=0.0):
    """3D UCS, linear elastic up to s_ci; beyond it extra strains c (s - s_ci)^2 laterally and
    axial_ratio x that axially, with c placing the volumetric-strain maximum exactly at s_cd
    (fractions of the peak)."""
    s = np.linspace(0.0, peak, n)
    # e_v = (1 - 2 mu) s/E - (2 - r) c (s - s_ci)^2 beyond s_ci; d e_v/ds = 0 at s_cd
    c = (1 - 2 * MU) / E3 / (2 * (2 - axial_ratio) * (s_cd - s_ci) * peak)
    extra = c * np.maximum(s - s_ci * peak, 0.0) ** 2
    return s, s / E3 + axial_ratio * extra, MU * s / E3 + extra


def test_thresholds_on_a_curve_with_a_known_kink():
    s, e1, el = kinked_lab_curve()
    ds = s[1] - s[0]
    ev = thresholds.volumetric_strain(e1, el, 3)
    rev = thresholds.volumetric_reversal(s, ev)
    assert rev.found and abs(rev.stress_pa - 0.75 * s[-1]) <= ds
    ci = thresholds.crack_initiation_from_lateral_strain(s, el, tolerance=1e-12)
    assert ci.found and ci.index == int(round(0.4 * (len(s) - 1))) + 1  # first sample past the kink
    # the default tolerance (0.2 % of the lateral strain range) detects it a little later
    ci_default = thresholds.crack_initiation_from_lateral_strain(s, el)
    assert 0.4 < ci_default.fraction_of_peak < 0.5


def test_damage_thresholds_from_failed_contacts():
    s = np.linspace(0, 100e6, 101)
    # no failure before 30 MPa, slow linear growth to 80 MPa (Dn = 0.1), then fast
    dn_true = np.where(s < 30e6, 0.0, np.where(s <= 80e6, 0.1 * (s - 30e6) / 50e6, 0.1 + 0.9 * (s - 80e6) / 20e6))
    counts = np.round(dn_true * 2000)
    ci = thresholds.crack_initiation_from_failures(s, counts)
    # 0.5 % of the 2000 failures up to the peak = 10: reached at 33 MPa (8 at 32, 12 at 33)
    assert ci.found and s[ci.index] == pytest.approx(33e6)
    dn = damage.contact_damage_index(counts, len(s) - 1)
    cd = thresholds.crack_damage_from_damage_index(s, dn, ci.index)
    assert cd.found and cd.stress_pa == pytest.approx(80e6)
    assert cd.fraction_of_peak == pytest.approx(0.8)


# --------------------------------------------------------------------- simulation
@pytest.fixture(scope="module")
def triaxial_run(tmp_path_factory):
    """Coarse Coconino triaxial test, s3 = 10 MPa, stopped soon after the peak."""
    import scenarios
    from taichi_rock import io
    out = tmp_path_factory.mktemp("triaxial")
    sc = scenarios.get("triaxial")(rock="coconino", resolution="coarse", seed=0,
                                   options={"confining_pa": 10e6, "post_peak_drop": 0.1, "post_peak_strain": 5e-4,
                                            "unload_probe_every_pa": 100e6, "unload_probe_peak": True})
    sc.run(out=out, progress=False)
    return out, io.read_curves(out / "curves.csv"), io.read_summary(out)


def test_simulated_damage_index_is_monotone_to_the_peak(triaxial_run):
    _, c, _ = triaxial_run
    ipk = int(np.argmax(c["axial_stress_pa"]))
    dn = damage.contact_damage_index(c["failed_tension"] + c["failed_shear"], ipk)[: ipk + 1]
    assert np.all(np.diff(dn) >= 0) and dn.min() >= 0 and dn[-1] == 1.0


def test_curve_energy_matches_solver_account_up_to_the_peak(triaxial_run):
    """Measured (coarse Coconino, s3 = 10 MPa, seed 0): work from the specimen gauge -0.04 % at the
    peak; from the platens -0.2 % with the platen-spring correction, +2.1 % without it (the platen
    displacement includes the penalty springs); elastic -0.7 % at the peak."""
    _, c, s = triaxial_run
    r = energy.compare_with_solver(c, s)
    assert r["axial_strain_source"] == "specimen gauge" and r["elastic_constants"] == "unloading probes"
    assert abs(r["rel_work_at_peak"]) < 1e-3
    assert r["max_abs_rel_work"] < 0.05
    assert r["max_abs_rel_elastic"] < 0.05
    # U_D is a difference of two nearly equal numbers: judge the gap against the work
    assert abs(r["dissipated_gap_over_work_at_peak"]) < 0.05
    plat = energy.compare_with_solver(c, s, axial_strain="platens")
    assert plat["platen_stiffness_source"] == "rock preset"
    raw = energy.compare_with_solver(c, s, axial_strain="platens", platen_correction=False)
    assert abs(raw["rel_work_at_peak"]) > abs(plat["rel_work_at_peak"]) > abs(r["rel_work_at_peak"])


def test_unloading_probes_recover_the_stored_energy(triaxial_run):
    """The curve's U_E with each probe's unloading E_u, nu_u against the stored strain energy of the
    probed state: measured -0.2 / -0.3 / -0.1 / -0.2 % at 100 / 201 / 301 / 337 MPa (peak 338 MPa). Where
    the damage is large enough to judge (solver U_D > 1 % of the work: the 301 and 337 MPa probes) U_D
    agrees to +1.9 / +3.4 %, against +102 / +131 % with the loading E and nu (Eq. 3.15 as the thesis
    applies it)."""
    _, c, s = triaxial_run
    probes = s["unload_probes"]
    assert len(probes) >= 3 and all(p["end_axial_stress_pa"] < 0.1 * p["axial_stress_pa"] + 10e6 for p in probes)
    assert all(p["unloading_modulus_pa"] < s["unload_probes"][0]["unloading_modulus_pa"] * 1.001 for p in probes)
    r = energy.compare_with_solver(c, s)
    assert np.max(np.abs(r["probe_rel_elastic"])) < 0.005
    k = r["probe_samples"]
    judged = r["solver_dissipated"][k] > 0.01 * r["solver_work"][k]
    assert judged.any()
    assert np.all(np.abs(r["probe_rel_dissipated"][judged]) < 0.05)
    loading = energy.compare_with_solver(c, s, unloading=False)
    assert np.all(loading["rel_dissipated"][k[judged]] > 0.5)


def test_curve_dissipation_at_the_peak_with_unloading_probes(triaxial_run):
    """Measured on this run: U_D at the peak +3.1 % with the probes (the peak probe falls back to the
    maximum at 336.9 MPa, the peak state itself breaks contacts when unloaded), +131 % with the loading
    E and nu. Over the 7 coarse runs of docs/energy_probes.md it holds in 2 of 7 (+3.0, +3.1 %; the
    others -24 to +139 %): issue #7 item 2 is not met in general."""
    _, c, s = triaxial_run
    r = energy.compare_with_solver(c, s)
    assert r["probe_samples"][-1] >= r["peak_index"] - 2
    assert abs(r["rel_dissipated_at_peak"]) < 0.05
    assert energy.compare_with_solver(c, s, unloading=False)["rel_dissipated_at_peak"] > 0.5


def test_unloading_probes_leave_the_loading_path_unchanged():
    """A probe unloads a copy of the state and restores it bit for bit: the curves with and without probes
    are identical (CPU, same seed)."""
    import scenarios
    opts = {"max_axial_strain": 2e-3}
    runs = []
    for probe in (0.0, 25e6):
        sc = scenarios.get("ucs")(rock="coconino", resolution="coarse", seed=1,
                                  options={**opts, "unload_probe_every_pa": probe})
        summary = sc.run(out=None, progress=False)
        runs.append((sc.curves, summary))
    (c0, s0), (c1, s1) = runs
    assert "unload_probes" not in s0 and len(s1["unload_probes"]) >= 2
    for k in c0:
        assert np.array_equal(np.asarray(c0[k]), np.asarray(c1[k])), k
    assert s1["unload_probes"][0]["strain_source"] == "specimen"


def test_unloading_constants_and_damaged_elastic_energy():
    """Exact answers: a branch of slope E and lateral slope nu; and a curve whose elastic energy
    follows an unloading modulus falling with stress gives U_E = s^2/(2 E_u(s)) exactly."""
    e = np.linspace(1e-3, 0, 21)
    assert energy.unloading_constants(e, 0.3 * e, 40e9 * e) == pytest.approx((40e9, 0.3))
    with pytest.raises(ValueError, match="three samples"):
        energy.unloading_constants(e[:2], e[:2], e[:2])
    with pytest.raises(ValueError, match="non-positive slope"):
        energy.unloading_constants(e, e, -e)
    E_k, nu_k = energy.constants_along_loading([0, 50e6, 100e6, 150e6], 40e9, 0.2, [100e6], [30e9], [0.4])
    assert E_k == pytest.approx([40e9, 35e9, 30e9, 30e9]) and nu_k == pytest.approx([0.2, 0.3, 0.4, 0.4])
    s = np.linspace(0, 100e6, 101)
    Eu = np.interp(s, [0, 100e6], [40e9, 30e9])
    en = energy.energy_densities(s / Eu, np.zeros_like(s), s, 0.0, 40e9, 0.0, dimension=2,
                                 unloading=([100e6], [30e9], [0.0]))
    assert en.elastic == pytest.approx(s ** 2 / (2 * Eu), rel=1e-12)
    assert en.youngs_modulus_pa == 40e9


def _elastic_run_with_one_probe(locked_j_per_m3=0.0, hysteresis_j_per_m3=0.0):
    """A plane-strain elastic triaxial curve (s3 = 10 MPa to 200 MPa) with the solver's columns
    made of Eq. 3.15, and one unloading branch back along it whose stored energy carries a
    constant locked-in part and, at its start only, energy that the first increment dissipates."""
    s3, A = 10e6, 0.05 * 0.1
    s1, e1, el, E, nu = hooke_curve(s3, 2, n=41)
    ue = energy.elastic_energy_density(s1, s3, E, nu, 2)
    uf = ue[0] + energy.outer_work_density(e1, el, s1, s3, dimension=2)
    zeros = np.zeros_like(s1)
    curves = {"axial_stress_pa": s1, "specimen_axial_strain": e1, "axial_strain": e1, "lateral_strain": el,
              "external_work_j_per_m": uf * A, "zone_strain_energy_j_per_m": ue * A,
              "contact_strain_energy_j_per_m": zeros, "contact_dissipated_j_per_m": zeros,
              "damping_dissipated_j_per_m": zeros, "kinetic_energy_j_per_m": zeros}
    back = slice(None, None, -1)
    stored = ue[back] + locked_j_per_m3
    stored[0] += hysteresis_j_per_m3
    unloading = {"probe": np.zeros(len(s1), int), "axial_stress_pa": s1[back], "specimen_axial_strain": e1[back],
                 "lateral_strain": el[back], "zone_strain_energy_j_per_m": stored * A,
                 "contact_strain_energy_j_per_m": np.zeros(len(s1)), "contact_dissipated_j_per_m": np.zeros(len(s1))}
    summary = {"confining_pa": s3, "options": {"width_m": 0.05, "height_m": 0.1},
               "unload_probes": [{"from_sample": len(s1) - 1, "axial_stress_pa": s1[-1], "unloading_modulus_pa": E,
                                  "unloading_poisson_ratio": nu, "strain_source": "specimen"}]}
    return unloading, curves, summary, ue[-1]


def test_unloading_budget_of_an_elastic_branch_is_exact():
    """Exact answers: an elastic branch gives back all it stored (nothing locked in or dissipated); a
    constant locked-in energy L and a hysteresis H in the solver's stored energy come out as L and H,
    and the curves, which see neither, still call the state undamaged."""
    u, c, s, ue_peak = _elastic_run_with_one_probe()
    b, = irrecoverable.unloading_budget(u, c, s)
    tol = 1e-9 * ue_peak
    assert b["released"] + b["elastic_end"] == pytest.approx(ue_peak, abs=tol)
    assert abs(b["locked_in"]) < tol and abs(b["dissipated_unloading"]) < tol
    assert abs(b["solver_irrecoverable"]) < tol and abs(b["curve_dissipated_released"]) < tol
    L, H = 1e3, 2e3
    b, = irrecoverable.unloading_budget(*_elastic_run_with_one_probe(L, H)[:3])
    assert b["locked_in"] == pytest.approx(L, abs=tol) and b["dissipated_unloading"] == pytest.approx(H, abs=tol)
    assert b["solver_irrecoverable"] == pytest.approx(L + H, abs=tol)
    assert abs(b["curve_dissipated_released"]) < tol
    with pytest.raises(ValueError, match="unload_probes"):
        irrecoverable.unloading_budget(u, c, {**s, "unload_probes": []})


def test_unloading_budget_of_the_simulated_triaxial_test(triaxial_run):
    """Measured on this run (docs/energy.md): at the 100 MPa probe, before damage, nothing is locked in
    (0.05 % of the work); at the last probe (336.9 MPa) the solver's dissipation D is 2.6 % of the work,
    22.2 % of D more is stored there but dissipated while unloading (18.9 % of D by contact sliding) and
    2.9 % of D stays locked in. U_D read off the unloading branch: -2.0 % of the irrecoverable energy,
    +22.6 % of D."""
    out, c, s = triaxial_run
    from taichi_rock import io
    budget = irrecoverable.unloading_budget(io.read_curves(out / "unloading.csv"), c, s)
    first, last = budget[0], budget[-1]
    assert first["axial_stress_pa"] < 0.4 * s["peak_stress_pa"]
    assert abs(first["locked_in"]) < 2e-3 * first["solver_work"]
    D = last["solver_dissipated"]
    assert D > 0.01 * last["solver_work"]
    assert 0.01 * D < last["locked_in"] < 0.1 * D
    assert last["dissipated_unloading"] > 0.1 * D and last["contact_dissipated_unloading"] > 0.1 * D
    assert abs(last["curve_dissipated_released"] / last["solver_irrecoverable"] - 1) < 0.05
    assert last["curve_dissipated_released"] / D - 1 > 0.1


# --------------------------------------------------------------------- command line
def _run_cli(argv):
    import argparse
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="command", required=True)
    cli_analyse.add_parser(sub)
    args = p.parse_args(["analyse", *argv])
    return args.func(args)


def test_cli_writes_analysis_of_a_results_folder(triaxial_run, capsys):
    out, _, summary = triaxial_run
    assert _run_cli([str(out)]) == 0
    a = json.loads((out / "analysis.json").read_text())
    assert a["dimension"] == 2 and a["confining_pa"] == 10e6
    assert a["peak_stress_pa"] == pytest.approx(summary["peak_stress_pa"])
    for k in ("crack_initiation_failures", "crack_damage_damage_index", "volumetric_reversal",
              "crack_initiation_lateral_strain"):
        assert k in a["thresholds"]
    assert a["damage_at"]["peak"]["Dn"] == 1.0 and a["damage_at"]["peak"]["DW"] == 1.0
    assert a["thresholds"]["volumetric_reversal"]["stress_pa"] == pytest.approx(
        summary["volumetric_reversal_stress_pa"])
    assert abs(a["solver_comparison"]["rel_work_at_peak"]) < 0.05
    assert a["solver_comparison"]["elastic_constants"] == "unloading probes"
    budget = a["solver_comparison"]["unloading_budget"]["probes"]
    assert len(budget) == len(summary["unload_probes"]) and budget[-1]["locked_in"] > 0
    d_eu = a["unloading"]["D_Eu"]  # damage from the unloading modulus grows on the way to the peak
    assert len(d_eu) == len(summary["unload_probes"]) and np.all(np.diff(d_eu) > 0) and 0 < d_eu[-1] < 0.2
    assert (out / "pictures" / "damage.png").stat().st_size > 0
    assert (out / "pictures" / "energy_densities.png").stat().st_size > 0
    printed = capsys.readouterr().out
    assert "MPa" in printed and "locked in" in printed


def test_cli_keeps_the_analysis_when_the_unloading_branches_are_damaged(triaxial_run, tmp_path):
    """An unloading.csv that lacks probes gives the reason under unloading_budget; the rest is written."""
    import shutil
    out, _, _ = triaxial_run
    folder = tmp_path / "run"
    shutil.copytree(out, folder)
    lines = (folder / "unloading.csv").read_text().splitlines()
    (folder / "unloading.csv").write_text("\n".join([lines[0]] + [r for r in lines[1:] if r.startswith("0,")]) + "\n")
    assert _run_cli([str(folder)]) == 0
    a = json.loads((folder / "analysis.json").read_text())
    assert "no rows of probe 1" in a["solver_comparison"]["unloading_budget"]["error"]
    assert a["solver_comparison"]["elastic_constants"] == "unloading probes"


def test_cli_analyses_a_lab_csv(tmp_path):
    s, e1, el = kinked_lab_curve(axial_ratio=0.5)
    path = tmp_path / "lab.csv"
    lines = ["# synthetic 3D UCS curve, CI at 0.4 and CD at 0.75 of the peak",
             "axial_strain,lateral_strain,axial_stress_mpa,ae_hits"]
    hits = np.diff(np.concatenate([[0.0], (s / s[-1]) ** 4 * 500]))
    lines += [f"{a:.17g},{b:.17g},{c / 1e6:.17g},{h:.17g}" for a, b, c, h in zip(e1, el, s, hits)]
    path.write_text("\n".join(lines) + "\n")
    assert _run_cli([str(path), "--youngs-gpa", "60", "--poisson", "0.25"]) == 0
    a = json.loads((tmp_path / "lab_analysis" / "analysis.json").read_text())
    assert a["dimension"] == 3
    assert a["thresholds"]["volumetric_reversal"]["fraction_of_peak"] == pytest.approx(0.75, abs=0.01)
    assert a["damage_at"]["volumetric_reversal"]["DAE"] == pytest.approx(1.0)
    assert "Dn" not in a["damage_at"]["peak"]
    # the extra axial strain beyond the kink is irrecoverable under E = 60 GPa: U_D > 0 there only
    assert a["energy_at_peak_j_per_m3"]["dissipated"] > 0 and a["damage_at"]["peak"]["DW"] == 1.0
    ud = np.array(a["series"]["dissipated_j_per_m3"])
    assert np.all(np.abs(ud[s <= 0.4 * s[-1]]) < 1e-9 * ud[-1])
    ci = a["thresholds"]["crack_initiation_lateral_strain"]
    assert 0.4 < ci["fraction_of_peak"] < 0.5

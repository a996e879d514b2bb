"""Subcritical crack growth at a single contact under constant stress: simulated lifetime
against the closed form (Hillig-Charles) and quadrature (Charles) of taichi_rock.theory."""
import dataclasses
import math

import numpy as np
import pytest
import taichi as ti

from taichi_rock import theory
from taichi_rock.creep import CharlesParams, Creep, HilligCharlesParams, run_to_failure
from taichi_rock.laws.subcritical import charles_stress_intensities
from taichi_rock.loading import Loading
from taichi_rock.model import Model
from taichi_rock.params import ParameterError
from taichi_rock.solver import Solver
from helpers import fixed_model, rock, set_positions, two_squares

JT, L_SUB, A0 = 15e6, 0.005, 2e-4
CHARLES = CharlesParams(1e-4, 16.0, 1e-4, 16.0, 0.6e6, 0.6e6, initial_crack_length_m=A0)
HC = HilligCharlesParams(1e-5, 4.5e-6, 1e-5, 1e-6)


@pytest.fixture(scope="module")
def pair():
    r = rock(kn=2.5e14, ks=5e13, jt=JT, c=25e6, phi=40.0, phi_r=20.0)
    return two_squares(r, 0.01)  # the shared 10 mm edge carries two sub-contacts of 5 mm


def lifetime(asm, sigma, law, scheme="error-controlled", **kw):
    left = np.nonzero(asm.node_grain == 0)[0]
    model = Model(asm, Loading(pressures={"right": 0.0}, fixed={int(i): 3 for i in left}))
    solver = Solver(model)
    for k in range(1, 21):  # apply the constant tension gradually (no dynamic overshoot)
        model.set_pressure("right", -sigma * k / 20)
        solver.relax(1e-7, 2000)
    creep = Creep(model, law)
    res = run_to_failure(solver, creep, lambda s, c: s.m.failed_counts()["intact"] == 0, t_max=1e14,
                         scheme=scheme, relax_steps=3000, **kw)
    return res


@pytest.mark.parametrize("sigma", [4e6, 6e6, 10e6, 12e6])
def test_charles_tension_lifetime_matches_quadrature(pair, sigma):
    res = lifetime(pair, sigma, CHARLES)
    exact = theory.charles_tension_lifetime(sigma, L_SUB, A0, 1e-4, 16.0, 0.6e6, JT)
    print(f"\nCharles sigma={sigma / 1e6:.0f} MPa: simulated {res['lifetime_s']:.5e} s, theory {exact:.5e} s, "
          f"ratio {res['lifetime_s'] / exact:.5f}, creep steps {res['creep_steps']}")
    assert not res["censored"]
    assert res["lifetime_s"] == pytest.approx(exact, rel=0.01)


def test_centre_crack_stress_intensity_is_the_thesis_eq_4_6(pair):
    """K = s sqrt(pi a / 2) (K_crack_length_factor 0.5, Eq. 4.6 as printed): the lifetime of the
    quadrature with both toughnesses times sqrt(2), and at least 2^(n/2) = 256 x the default's."""
    centre = dataclasses.replace(CHARLES, K_crack_length_factor=0.5)
    res = lifetime(pair, 6e6, centre)
    exact = theory.charles_tension_lifetime(6e6, L_SUB, A0, 1e-4, 16.0, 0.6e6 * np.sqrt(2.0), JT)
    full = theory.charles_tension_lifetime(6e6, L_SUB, A0, 1e-4, 16.0, 0.6e6, JT)
    print(f"\ncentre crack at 6 MPa: simulated {res['lifetime_s']:.5e} s, theory {exact:.5e} s, "
          f"full-length crack {full:.5e} s")
    assert res["lifetime_s"] == pytest.approx(exact, rel=0.01)
    assert exact / full >= 2.0 ** 8 * (1 - 1e-9)  # K^-n: 2^(n/2), more if the crack must grow further


@ti.kernel
def _stress_intensities(a: ti.f64, L: ti.f64, s: ti.f64, tau: ti.f64, f: ti.f64, m: ti.f64) -> ti.types.vector(2, ti.f64):
    kI, kII = charles_stress_intensities(a, L, s, tau, f, m)
    return ti.Vector([kI, kII])


@pytest.mark.parametrize("s,tau", [(3e6, 0.0), (3e6, 4e6), (1e6, -5e6), (-2e6, 3e6), (0.0, 3e6)])
def test_mixed_mode_inclination_is_eq_4_6_as_printed(s, tau):
    """m = 1: Tada's inclined crack under sigma_m = |F| / (L - a) at beta, sin(beta) = F_n / |F|
    (Eq. 4.6) in tension and shear; Eq. 4.4's pure Mode II in compression; m = 0: the contact's
    own stresses (SPEC-NOTES)."""
    a, L, f = 1e-3, 5e-3, 0.5
    root, lig = math.sqrt(math.pi * f * a), L / (L - a)
    k0 = _stress_intensities(a, L, s, tau, f, 0.0)
    assert k0[0] == pytest.approx(max(s, 0.0) * lig * root, rel=1e-13)
    assert k0[1] == pytest.approx(abs(tau) * lig * root, rel=1e-13)
    k1 = _stress_intensities(a, L, s, tau, f, 1.0)
    if s > 0:
        sigma_m, beta = math.hypot(s, tau) * lig, math.atan2(s, abs(tau))
        assert k1[0] == pytest.approx(sigma_m * root * math.sin(beta) ** 2, rel=1e-13)
        assert k1[1] == pytest.approx(sigma_m * root * math.sin(beta) * math.cos(beta), rel=1e-13, abs=1e-9)
    else:
        assert k1[0] == 0.0 and k1[1] == pytest.approx(abs(tau) * lig * root, rel=1e-13)


def test_mixed_mode_inclination_lifetime_under_tension_and_shear():
    """A contact held at tension s and shear tau, failing by its strength (toughness out of
    reach): Eq. 4.6's form grows the crack sin(beta)^-n times slower, so it lives exactly
    (|F| / F_n)^n times longer; pure tension lives as long with either form."""
    kn, ks, jt = 1e13, 5e12, 5e6
    asm = two_squares(rock(kn=kn, ks=ks, jt=jt, c=10e6, phi=30.0), size=0.01)
    right = asm.node_grain == 1
    n = 8.0

    def held(s, tau, m):
        model, solver = fixed_model(asm)
        x = asm.node_ref.copy()
        x[right, 0] += s / kn
        set_positions(model, x)
        if tau:
            v = np.zeros_like(x)
            v[right, 1] = tau / ks / 100
            model.v.from_numpy(v)
            solver.advance(100)
            model.v.from_numpy(np.zeros_like(x))
        solver.advance(1)
        stress = model.sn.to_numpy()[: model.C], model.tau.to_numpy()[: model.C]
        law = CharlesParams(1e-4, n, 1e-4, n, 1e6, 1e6, initial_crack_length_m=A0, mixed_mode_inclination=m)
        res = run_to_failure(solver, Creep(model, law), lambda s_, c: s_.m.failed_counts()["intact"] == 0,
                             t_max=1e30, relax_steps=10)
        return res, stress

    for tau in (0.0, 2e6):
        (r0, (sn, tn)), (r1, _) = held(3e6, tau, 0), held(3e6, tau, 1)
        assert not r0["censored"] and not r1["censored"]
        assert sn == pytest.approx(3e6, rel=1e-9) and np.abs(tn) == pytest.approx(tau, rel=1e-6, abs=1e-3)
        expected = (math.hypot(sn[0], tn[0]) / sn[0]) ** n
        print(f"\ntau = {tau / 1e6:g} MPa: lifetime {r0['lifetime_s']:.6e} s (m = 0), {r1['lifetime_s']:.6e} s "
              f"(m = 1), ratio {r1['lifetime_s'] / r0['lifetime_s']:.6f}, (|F|/F_n)^n = {expected:.6f}")
        assert r1["lifetime_s"] / r0["lifetime_s"] == pytest.approx(expected, rel=1e-3)


def test_charles_lifetimes_span_six_decades():
    t = [theory.charles_tension_lifetime(s, L_SUB, A0, 1e-4, 16.0, 0.6e6, JT) for s in (4e6, 12e6)]
    assert np.log10(t[0] / t[1]) > 6


@pytest.mark.parametrize("sigma", [3e6, 7e6, 11e6])
def test_hillig_charles_lifetime_exact(pair, sigma):
    res = lifetime(pair, sigma, HC)
    exact = theory.hillig_charles_tension_lifetime(sigma, JT, 1e-5, 4.5e-6)
    print(f"\nHillig-Charles sigma={sigma / 1e6:.0f} MPa: simulated {res['lifetime_s']:.5e} s, exact {exact:.5e} s")
    assert res["lifetime_s"] == pytest.approx(exact, rel=0.01)


def test_thesis_scheme_reaches_failure_later_or_equal(pair):
    res = lifetime(pair, 10e6, CHARLES, scheme="thesis", dt_min=1.0, dt_max=1e4)
    exact = theory.charles_tension_lifetime(10e6, L_SUB, A0, 1e-4, 16.0, 0.6e6, JT)
    assert res["lifetime_s"] >= exact * (1 - 1e-3)
    assert res["creep_steps"] > 10  # doubling from dt_min needs many steps


def test_bad_law_parameters():
    with pytest.raises(ParameterError, match="n_I"):
        CharlesParams(1e-4, 0.0, 1e-4, 16, 0.6e6, 0.6e6, initial_crack_length_m=1e-4)
    with pytest.raises(ParameterError, match="exactly one"):
        CharlesParams(1e-4, 16, 1e-4, 16, 0.6e6, 0.6e6)
    with pytest.raises(ParameterError, match="K_crack_length_factor"):
        CharlesParams(1e-4, 16, 1e-4, 16, 0.6e6, 0.6e6, initial_crack_length_m=1e-4, K_crack_length_factor=0.0)
    with pytest.raises(ParameterError, match="mixed_mode_inclination = 0.5 is not valid"):
        CharlesParams(1e-4, 16, 1e-4, 16, 0.6e6, 0.6e6, initial_crack_length_m=1e-4, mixed_mode_inclination=0.5)
    with pytest.raises(ParameterError, match="beta_2t_per_pa"):
        HilligCharlesParams(1e-5, -1.0, 1e-5, 1e-6)


def test_tension_lifetime_scenario_trend_and_censoring(tmp_path):
    import scenarios
    cls = scenarios.get("tension-lifetime")
    lo = cls(rock="single_contact", options={"stress_pa": 9e6}).run(progress=False)
    hi = cls(rock="single_contact", options={"stress_pa": 11e6}).run(out=tmp_path, progress=False)
    assert not lo["censored"] and not hi["censored"]
    assert hi["lifetime_s"] < lo["lifetime_s"]
    # end stress concentrations: the line fails before its shortest contact would alone at the nominal stress
    L_end = float(np.min(cls(rock="single_contact").build()[0].sc_length))
    assert hi["lifetime_s"] < theory.charles_tension_lifetime(11e6, L_end, A0, 1e-4, 16.0, 0.6e6, JT)
    cen = cls(rock="single_contact", options={"stress_pa": 9e6, "t_max_s": 1.0}).run(progress=False)
    assert cen["censored"] and cen["lifetime_s"] == pytest.approx(1.0)
    assert (tmp_path / "summary.json").exists()


def test_hillig_charles_shear_step_uses_the_rock_normal_stress_dependent_friction():
    """Next failure time of a compressed, sheared contact: (c + |sigma| tan(phi) / (1 + |sigma| / sigma_h)
    - |tau|) / (beta_1s exp(beta_2s |tau|)), exactly; with constant friction (|sigma| tan(phi)) too,
    although |tau| < |sigma| tan(phi): J_C falls below zero (no floor, session 38; before it: inf)."""
    import math
    from dataclasses import replace
    c, phi, sh, sn, tau = 25e6, 40.0, 50e6, -40e6, 20e6
    base = rock(kn=2.5e14, ks=5e13, jt=JT, c=c, phi=phi, phi_r=20.0)
    for r, expected in ((replace(base, friction_halving_stress_pa=sh),
                         (c - sn * math.tan(math.radians(phi)) / (1 - sn / sh) - tau) / (1e-5 * math.exp(1e-6 * tau))),
                        (base, (c - sn * math.tan(math.radians(phi)) - tau) / (1e-5 * math.exp(1e-6 * tau)))):
        model = Model(two_squares(r, 0.01), Loading())
        model.sn.from_numpy(np.full(model.sn.shape[0], sn))
        model.tau.from_numpy(np.full(model.tau.shape[0], tau))
        dt = Creep(model, HC).next_step()
        assert dt == pytest.approx(expected, rel=1e-12) if math.isfinite(expected) else dt == math.inf


def test_hillig_charles_schedules_compressed_contacts_below_their_friction():
    """J_C has no floor (``taichi_rock.creep``'s docstring): a compressed contact with |tau| <
    |sigma| tan(phi) fails once J_C has fallen to |tau| - |sigma| tan(phi) < 0, at the time of
    theory.hillig_charles_shear_lifetime, and the step control goes exactly there. Until session
    38 the step control left such contacts out (it went to the other contact's 2,760 s) while the
    failure test failed them at the end of that step, 1e8 x too late."""
    c, phi = 25e6, 40.0
    r = rock(kn=2.5e14, ks=5e13, jt=JT, c=c, phi=phi, phi_r=20.0)
    model = Model(two_squares(r, 0.01), Loading())
    assert model.C >= 2
    sn = np.full(model.sn.shape[0], -80e6)  # friction 67 MPa > |tau| = 40 MPa
    tau = np.full(model.tau.shape[0], 40e6)
    sn[0], tau[0] = -10e6, 20e6  # friction 8.4 MPa < |tau| = 20 MPa
    model.sn.from_numpy(sn)
    model.tau.from_numpy(tau)
    late = theory.hillig_charles_shear_lifetime(20e6, c, 1e-5, 1e-6, -10e6, phi)
    early = theory.hillig_charles_shear_lifetime(40e6, c, 1e-5, 1e-6, -80e6, phi)
    tp = math.tan(math.radians(phi))
    assert early == pytest.approx((c + 80e6 * tp - 40e6) / (1e-5 * math.exp(1e-6 * 40e6)), rel=1e-14)
    assert late == pytest.approx(2760.09, rel=1e-5) and early < 1e-4
    creep = Creep(model, HC)
    assert creep.next_step() == pytest.approx(early, rel=1e-12)
    creep.advance(creep.next_step())
    state, coh = model.contact_states(), model.coh.to_numpy()[: model.C]
    assert state[0] == 0 and np.all(state[1:] == 2)  # the compressed ones fail first, at their time
    assert np.all(coh[1:] < 0)  # J_C went below zero: friction alone did not hold them
    assert creep.time + creep.next_step() == pytest.approx(late, rel=1e-9)

"""Lifetime theory (taichi_rock.theory) against the thesis's Tables 4.2/4.3 and exact answers."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from taichi_rock import theory

# Coconino sandstone, Section 4.4.2: 25 mm wide strip, Lee (2007) parameters.
WIDTH_M = 0.025
A_I = 1e-4          # m/s
N_I = 16.0
K_IC = 0.592e6      # Pa m^0.5
SEGMENT_M = 1e-4    # 0.1 mm, as in the thesis

# Table 4.2 (2 MPa): a0 (mm), Y0, critical length (mm), segments, lifetime (s).
TABLE_4_2 = [
    (2.5, 1.185728, 8.5, 60, 4.427e7),
    (3.5, 1.248539, 8.5, 50, 1.596e6),
    (4.5, 1.327521, 8.5, 40, 9.014e4),
    (5.5, 1.421804, 8.5, 30, 6.504e3),
    (6.5, 1.532383, 8.5, 20, 5.350e2),
    (7.5, 1.662124, 8.5, 10, 4.344e1),
]
# Table 4.3 (a0 = 2.5 mm): load (MPa), Y0, critical length (mm), segments, lifetime (s).
TABLE_4_3 = [
    (2.0, 1.185728, 8.5, 60, 4.427e7),
    (2.5, 1.185728, 7.0, 45, 1.246e6),
    (3.0, 1.185728, 5.9, 34, 6.739e4),
    (3.5, 1.185728, 4.9, 24, 5.717e3),
    (4.0, 1.185728, 4.2, 17, 6.723e2),
    (4.5, 1.185728, 3.6, 11, 9.987e1),
]
TABLE_ROWS = ([(2.0e6, a0 * 1e-3, y0, acr, n, t) for a0, y0, acr, n, t in TABLE_4_2]
              + [(s * 1e6, 2.5e-3, y0, acr, n, t) for s, y0, acr, n, t in TABLE_4_3])
ROW_IDS = ([f"T4.2-a0={r[0]}mm" for r in TABLE_4_2] + [f"T4.3-s={r[0]}MPa" for r in TABLE_4_3])


# ---------------------------------------------------------------- one-edged crack

@pytest.mark.parametrize("stress, a0, y0, acr_mm, n_seg, t_table", TABLE_ROWS, ids=ROW_IDS)
def test_edge_crack_piecewise_reproduces_tables_4_2_and_4_3(stress, a0, y0, acr_mm, n_seg, t_table):
    t = theory.edge_crack_lifetime(stress, a0, WIDTH_M, A_I, N_I, K_IC)
    assert t == pytest.approx(t_table, rel=5e-3)
    assert theory.edge_crack_geometry_factor(a0, WIDTH_M) == pytest.approx(y0, abs=1e-6)
    # The table lists a_cr rounded to the 0.1 mm grid.
    a_cr = theory.edge_crack_critical_length(stress, WIDTH_M, K_IC)
    assert abs(a_cr * 1e3 - acr_mm) < 0.1
    n = theory.edge_crack_segment_count(stress, a0, WIDTH_M, K_IC, SEGMENT_M)
    # 2.5 MPa: a_cr = 7.009 mm, so whole segments need n = 46; the thesis lists 7.0 mm and
    # 45 (its iteration stopped just short). The 46th segment changes t by < 1e-6.
    assert n == (46 if (stress == 2.5e6 and n_seg == 45) else n_seg)


def test_edge_crack_piecewise_max_table_error_is_small():
    errors = [abs(theory.edge_crack_lifetime(s, a0, WIDTH_M, A_I, N_I, K_IC) / t - 1)
              for s, a0, _, _, _, t in TABLE_ROWS]
    # Table values are printed to 4 digits: agreement is at the rounding level.
    assert max(errors) < 2e-4


def test_edge_crack_critical_length_solves_eq_4_15():
    a_cr = theory.edge_crack_critical_length(2e6, WIDTH_M, K_IC)
    assert a_cr == pytest.approx(8.484e-3, rel=1e-4)  # SPEC-NOTES: 8.48 mm at 2 MPa
    y = theory.edge_crack_geometry_factor(a_cr, WIDTH_M)
    assert y * 2e6 * math.sqrt(math.pi * a_cr) == pytest.approx(K_IC, rel=1e-12)


@pytest.mark.parametrize("stress, a0, y0, acr_mm, n_seg, t_table", TABLE_ROWS, ids=ROW_IDS)
def test_edge_crack_exact_is_shorter_than_piecewise(stress, a0, y0, acr_mm, n_seg, t_table):
    t_pw = theory.edge_crack_lifetime(stress, a0, WIDTH_M, A_I, N_I, K_IC, method="piecewise")
    t_ex = theory.edge_crack_lifetime(stress, a0, WIDTH_M, A_I, N_I, K_IC, method="exact")
    # Y grows along the path; freezing it at segment starts under-estimates K_I, so the
    # thesis's values are 3.6-6.9 % too long at 0.1 mm segments.
    assert 0.92 < t_ex / t_pw < 0.97


@pytest.mark.parametrize("stress, a0", [(2e6, 2.5e-3), (2e6, 7.5e-3), (4.5e6, 2.5e-3)])
def test_edge_crack_piecewise_converges_to_exact(stress, a0):
    """The segment scheme is first order in the segment length and tends to the quadrature."""
    t_ex = theory.edge_crack_lifetime(stress, a0, WIDTH_M, A_I, N_I, K_IC, method="exact")
    errs = [theory.edge_crack_lifetime(stress, a0, WIDTH_M, A_I, N_I, K_IC, segment_m=h) / t_ex - 1
            for h in (1e-6, 1e-7)]
    assert 0 < errs[1] < 2e-4
    assert errs[0] / errs[1] == pytest.approx(10.0, rel=0.1)


def test_edge_crack_exact_value_from_spec_notes():
    t_ex = theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, A_I, N_I, K_IC, method="exact")
    assert t_ex == pytest.approx(4.266e7, rel=1e-3)


def test_edge_crack_exact_matches_ode_integration():
    """Independent check: integrate da/dt = A (K/K_Ic)^n to the K_I = K_Ic event."""
    s, a0 = 3e6, 2.5e-3

    def k_i(a):
        x = a / WIDTH_M
        y = 1.122 - 0.231 * x + 10.55 * x ** 2 - 21.71 * x ** 3 + 30.382 * x ** 4
        return y * s * math.sqrt(math.pi * a)

    event = lambda t, a: k_i(a[0]) - K_IC
    event.terminal, event.direction = True, 1
    sol = solve_ivp(lambda t, a: [A_I * (k_i(a[0]) / K_IC) ** N_I], (0, 1e12), [a0],
                    events=event, rtol=1e-11, atol=1e-18)
    t_ex = theory.edge_crack_lifetime(s, a0, WIDTH_M, A_I, N_I, K_IC, method="exact")
    assert sol.t_events[0][0] == pytest.approx(t_ex, rel=1e-7)


def test_edge_crack_instant_failure_when_k_exceeds_toughness():
    assert theory.edge_crack_lifetime(20e6, 5e-3, WIDTH_M, A_I, N_I, K_IC) == 0.0
    assert theory.edge_crack_lifetime(20e6, 5e-3, WIDTH_M, A_I, N_I, K_IC, method="exact") == 0.0


# ---------------------------------------------------------------- single contact, Charles

L_M = 2e-3
A0_M = 2e-4


def _ode_lifetime(stress, length, a0, A, n, k_c, strength0, friction=0.0, check="nominal"):
    """Integrate da/dt = A (K/K_c)^n with terminal events for K = K_c and strength."""
    k = lambda a: stress * length * math.sqrt(math.pi * a) / (length - a)

    def rhs(t, y):
        return [A * (k(min(y[0], length * (1 - 1e-12))) / k_c) ** n]

    def ev_toughness(t, y):
        return k(y[0]) - k_c

    def ev_strength(t, y):
        a = y[0]
        acting = stress if check == "nominal" else stress * length / (length - a)
        return acting - (strength0 * (length - a) / (length - a0) + friction)

    for ev in (ev_toughness, ev_strength):
        ev.terminal, ev.direction = True, 1
    sol = solve_ivp(rhs, (0.0, 1e30), [a0], method="RK45", events=(ev_toughness, ev_strength),
                    rtol=1e-11, atol=1e-18)
    assert sol.status == 1, "no failure event reached"
    fired = [name for name, te in zip(("toughness", "strength"), sol.t_events) if len(te)]
    return sol.t[-1], fired[0]


@pytest.mark.parametrize("k_c, strength0, A, stresses, mode", [
    (0.3e6, 15e6, 1e-4, np.geomspace(4.0e6, 9.8e6, 7), "toughness"),
    (1.0e6, 10e6, 1e-1, np.geomspace(4.5e6, 9.9e6, 7), "strength"),
], ids=["toughness-governed", "strength-governed"])
def test_charles_tension_lifetime_matches_ode(k_c, strength0, A, stresses, mode):
    lifetimes = []
    for s in stresses:
        t_q = theory.charles_tension_lifetime(s, L_M, A0_M, A, 16, k_c, strength0)
        t_ode, fired = _ode_lifetime(s, L_M, A0_M, A, 16, k_c, strength0)
        assert t_q == pytest.approx(t_ode, rel=1e-7)
        assert fired == mode
        assert theory.charles_tension_failure_length(s, L_M, A0_M, k_c, strength0)[1] == mode
        lifetimes.append(t_q)
    assert np.all(np.diff(lifetimes) < 0)  # higher load, shorter life
    if mode == "toughness":
        assert math.log10(lifetimes[0] / lifetimes[-1]) > 6.0


def test_charles_tension_ligament_reading_matches_ode_and_is_shorter():
    s, k_c, jt = 6e6, 1.0e6, 10e6
    t_lig = theory.charles_tension_lifetime(s, L_M, A0_M, 1e-1, 16, k_c, jt, strength_check="ligament")
    t_ode, fired = _ode_lifetime(s, L_M, A0_M, 1e-1, 16, k_c, jt, check="ligament")
    assert t_lig == pytest.approx(t_ode, rel=1e-7) and fired == "strength"
    assert t_lig < theory.charles_tension_lifetime(s, L_M, A0_M, 1e-1, 16, k_c, jt)


@pytest.mark.parametrize("n", [2.0, 4.0])
def test_charles_tension_lifetime_closed_form(n):
    """For integer n, integral (L - a)^n a^(-n/2) da is elementary."""
    s, k_c, jt, A = 3e6, 0.3e6, 15e6, 1e-4
    a_f, mode = theory.charles_tension_failure_length(s, L_M, A0_M, k_c, jt)
    assert mode == "toughness"
    r = math.sqrt(a_f)
    assert s * L_M * math.sqrt(math.pi) * r / (L_M - a_f) == pytest.approx(k_c, rel=1e-12)
    L = L_M
    if n == 2.0:
        F = lambda a: L * L * math.log(a) - 2 * L * a + a * a / 2
    else:  # (L-a)^4 / a^2 = L^4/a^2 - 4L^3/a + 6L^2 - 4L a + a^2
        F = lambda a: -L ** 4 / a - 4 * L ** 3 * math.log(a) + 6 * L * L * a - 2 * L * a * a + a ** 3 / 3
    expected = (k_c / (s * L * math.sqrt(math.pi))) ** n / A * (F(a_f) - F(A0_M))
    assert theory.charles_tension_lifetime(s, L, A0_M, A, n, k_c, jt) == pytest.approx(expected, rel=1e-9)


def test_charles_tension_limits():
    args = dict(length_m=L_M, a0_m=A0_M, A_I=1e-4, n_I=16, K_Ic=1e6, tensile_strength_pa=10e6)
    assert theory.charles_tension_lifetime(0.0, **args) == math.inf
    # Nominal reading: the contact's short-term strength is J_T0 itself.
    assert theory.charles_tension_lifetime(10e6, **args) == 0.0
    assert theory.charles_tension_lifetime(9.99e6, **args) > 0.0
    # Ligament reading fails at once already at J_T0 (1 - a0/L) = 9 MPa.
    assert theory.charles_tension_lifetime(9.0e6, strength_check="ligament", **args) == 0.0
    # K_I(a0) >= K_Ic fails at once too.
    assert theory.charles_tension_lifetime(9e6, L_M, A0_M, 1e-4, 16, 0.2e6, 15e6) == 0.0


def test_charles_shear_lifetime_matches_ode_with_friction():
    sn, phi = -2e6, 30.0
    friction = -sn * math.tan(math.radians(phi))
    for tau, k_c, c0, mode in [(6e6, 0.3e6, 25e6, "toughness"), (12e6, 2e6, 15e6, "strength")]:
        A = 1e-4 if mode == "toughness" else 10.0
        t_q = theory.charles_shear_lifetime(tau, L_M, 3e-4, A, 16, k_c, c0,
                                            normal_stress_pa=sn, friction_angle_deg=phi)
        t_ode, fired = _ode_lifetime(tau, L_M, 3e-4, A, 16, k_c, c0, friction=friction)
        assert fired == mode
        assert t_q == pytest.approx(t_ode, rel=1e-7)


def test_charles_shear_reduces_to_tension_form_without_friction():
    """With sigma_n = 0 the Mode-II model is the Mode-I one with K_IIc, c0 in place."""
    t_s = theory.charles_shear_lifetime(5e6, L_M, A0_M, 1e-4, 25, 0.4e6, 20e6)
    t_t = theory.charles_tension_lifetime(5e6, L_M, A0_M, 1e-4, 25, 0.4e6, 20e6)
    assert t_s == pytest.approx(t_t, rel=1e-12)
    # Compression raises the strength: lifetime cannot decrease.
    t_c = theory.charles_shear_lifetime(9.5e6, L_M, A0_M, 1e-1, 16, 2e6, 10e6,
                                        normal_stress_pa=-5e6, friction_angle_deg=30)
    assert t_c > theory.charles_shear_lifetime(9.5e6, L_M, A0_M, 1e-1, 16, 2e6, 10e6)


# ---------------------------------------------------------------- Hillig-Charles

def _ode_hillig_charles(stress, strength0, beta_1, beta_2, friction=0.0):
    """Integrate Eq. 4.9, dJ/dt = -beta_1 exp(beta_2 sigma), until sigma reaches J + friction."""
    ev = lambda t, y: y[0] + friction - stress
    ev.terminal, ev.direction = True, -1
    sol = solve_ivp(lambda t, y: [-beta_1 * math.exp(beta_2 * stress)], (0, 1e30), [strength0],
                    events=ev, rtol=1e-12, atol=1e-6)
    return sol.t_events[0][0]


@pytest.mark.parametrize("stress", [1e6, 5e6, 10e6, 14e6])
def test_hillig_charles_tension_exact(stress):
    # Section 4.3.2 values: beta_1t = 1e-5 Pa/s, beta_2t = 4.5e-6 1/Pa; J_T = 15 MPa (Table 4.1).
    t = theory.hillig_charles_tension_lifetime(stress, 15e6, 1e-5, 4.5e-6)
    assert t == pytest.approx((15e6 - stress) / (1e-5 * math.exp(4.5e-6 * stress)), rel=1e-14)
    assert t == pytest.approx(_ode_hillig_charles(stress, 15e6, 1e-5, 4.5e-6), rel=1e-9)


def test_hillig_charles_tension_reference_value():
    # 5 MPa: (15 - 5) MPa / (1e-5 Pa/s * e^22.5) = 169.19 s.
    assert theory.hillig_charles_tension_lifetime(5e6, 15e6, 1e-5, 4.5e-6) == pytest.approx(169.18979, rel=1e-6)
    assert theory.hillig_charles_tension_lifetime(15e6, 15e6, 1e-5, 4.5e-6) == 0.0


def test_hillig_charles_shear_exact_with_friction():
    sn, phi, c0 = -4e6, 40.0, 25e6   # Table 4.1: J_C = 25 MPa, phi = 40 deg
    friction = -sn * math.tan(math.radians(phi))
    for tau in (5e6, 15e6, 25e6):
        t = theory.hillig_charles_shear_lifetime(tau, c0, 1e-5, 1e-6, normal_stress_pa=sn,
                                                 friction_angle_deg=phi)
        assert t == pytest.approx((c0 + friction - tau) / (1e-5 * math.exp(1e-6 * tau)), rel=1e-14)
        assert t == pytest.approx(_ode_hillig_charles(tau, c0, 1e-5, 1e-6, friction), rel=1e-9)
    assert theory.hillig_charles_shear_lifetime(c0 + friction, c0, 1e-5, 1e-6, sn, phi) == 0.0
    # Below the frictional part alone the contact fails too: J_C has no floor at zero (session 38)
    tau = 0.5 * friction
    assert theory.hillig_charles_shear_lifetime(tau, c0, 1e-5, 1e-6, sn, phi) == pytest.approx(
        (c0 + friction - tau) / (1e-5 * math.exp(1e-6 * tau)), rel=1e-14)
    assert theory.hillig_charles_shear_lifetime(tau, c0, 1e-5, 1e-6, sn, phi) == pytest.approx(
        _ode_hillig_charles(tau, c0, 1e-5, 1e-6, friction), rel=1e-9)
    assert theory.hillig_charles_shear_lifetime(0.0, c0, 1e-5, 1e-6, sn, phi) == math.inf


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize("call, name", [
    (lambda: theory.edge_crack_lifetime(-1e6, 2.5e-3, WIDTH_M, A_I, N_I, K_IC), "stress_pa"),
    (lambda: theory.edge_crack_lifetime(2e6, 0.025, WIDTH_M, A_I, N_I, K_IC), "a0_m"),
    (lambda: theory.edge_crack_lifetime(2e6, 0.0, WIDTH_M, A_I, N_I, K_IC), "a0_m"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, -1.0, A_I, N_I, K_IC), "width_m"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, 0.0, N_I, K_IC), "A_I"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, A_I, -16, K_IC), "n_I"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, A_I, N_I, float("nan")), "K_Ic"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, A_I, N_I, K_IC, segment_m=0), "segment_m"),
    (lambda: theory.edge_crack_lifetime(2e6, 2.5e-3, WIDTH_M, A_I, N_I, K_IC, method="midpoint"), "method"),
    (lambda: theory.edge_crack_critical_length(1e4, WIDTH_M, K_IC), "stress_pa"),
    (lambda: theory.charles_tension_lifetime(-1.0, L_M, A0_M, 1e-4, 16, 1e6, 1e7), "stress_pa"),
    (lambda: theory.charles_tension_lifetime(1e6, L_M, L_M, 1e-4, 16, 1e6, 1e7), "a0_m"),
    (lambda: theory.charles_tension_lifetime(1e6, L_M, A0_M, 1e-4, 16, 1e6, 0.0), "tensile_strength_pa"),
    (lambda: theory.charles_tension_lifetime(1e6, L_M, A0_M, 1e-4, 16, 1e6, 1e7, strength_check="x"),
     "strength_check"),
    (lambda: theory.charles_shear_lifetime(1e6, L_M, A0_M, 1e-4, 16, 1e6, 1e7, normal_stress_pa=1e6),
     "normal_stress_pa"),
    (lambda: theory.charles_shear_lifetime(1e6, L_M, A0_M, 1e-4, 16, 1e6, 1e7, friction_angle_deg=90),
     "friction_angle_deg"),
    (lambda: theory.hillig_charles_tension_lifetime(1e6, 15e6, -1e-5, 4.5e-6), "beta_1t"),
    (lambda: theory.hillig_charles_shear_lifetime(1e6, 25e6, 1e-5, -1e-6), "beta_2s"),
])
def test_bad_input_names_parameter(call, name):
    with pytest.raises(ValueError, match=name) as info:
        call()
    assert "range" in str(info.value) or "valid" in str(info.value)

"""Subcritical crack growth at contacts: Charles (power law) and Hillig-Charles (exponential).

Both act on contacts only (grains stay elastic), tension positive, SI units. See
SPEC-NOTES "Missing in the text" for the reconstruction of Eq. 4.1-4.9.

Charles (Eq. 4.3-4.7), per contact of length L with a crack of length a (a0 <= a < L):
  ligament stresses s_i = F_n/(L - a) = s L/(L - a) (tensile part), t_i = |tau| L/(L - a);
  K_I = s_i sqrt(pi f a), K_II = t_i sqrt(pi f a), f = ``K_crack_length_factor``: 1 (default,
  SPEC-NOTES' reconstruction by analogy) or 1/2 (Eq. 4.6 as printed, "sqrt(pi a_i / 2)": a
  crack of length a_i through the middle of the contact, half-length a_i / 2, Tada et al. 2000);
  v = da/dt = A_I (K_I/K_Ic)^n_I + A_II (K_II/K_IIc)^n_II;
  J_T(a) = J_T0 (L - a)/(L - a0), c(a) = c0 (L - a)/(L - a0) (lambda_1,2 = J_T0, c0 over L - a0);
  failure (Eq. 4.7) at a >= L, K_I >= K_Ic, K_II >= K_IIc, or when the nominal stress reaches
  the degraded strength (s >= J_T(a), or |tau| >= c(a) - s tan(phi)).
Hillig-Charles (Eq. 4.8-4.9): dJ_T/dt = -beta_1t exp(beta_2t s) while 0 < s < J_T;
  dJ_C/dt = -beta_1s exp(beta_2s |tau|) while |tau| < c - s tan(phi); failure when reached.
"""
import math

import taichi as ti

PI = math.pi


@ti.func
def charles_velocity(a, L, s, tau, A1, n1, K1c, A2, n2, K2c, f):
    """Crack velocity (m/s) of a contact with crack a under nominal stresses s (normal), tau;
    f is the factor on a in K = stress sqrt(pi f a)."""
    lig = L / ti.max(L - a, 1e-30)
    root = ti.sqrt(PI * f * a)
    kI = ti.max(s, 0.0) * lig * root
    kII = ti.abs(tau) * lig * root
    return A1 * ti.pow(kI / K1c, n1) + A2 * ti.pow(kII / K2c, n2)


@ti.func
def charles_margin(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f):
    """max of the failure ratios (>= 1 means failed): K_I/K_Ic, K_II/K_IIc, s/J_T(a),
    |tau|/(c(a) - s tan(phi)), a/L."""
    lig = L / ti.max(L - a, 1e-30)
    root = ti.sqrt(PI * f * a)
    r = a / L
    r = ti.max(r, ti.max(s, 0.0) * lig * root / K1c)
    r = ti.max(r, ti.abs(tau) * lig * root / K2c)
    keep = (L - a) / (L - a0)
    if s > 0:
        r = ti.max(r, s / ti.max(jt0 * keep, 1e-30))
    cap = c0 * keep - s * tanphi
    if ti.abs(tau) > 0:
        r = ti.max(r, ti.abs(tau) / ti.max(cap, 1e-30))
    return r


@ti.func
def charles_failure_length(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f):
    """Crack length at which the contact fails under frozen stresses (bisection on [a, L])."""
    lo, hi = a, L
    if charles_margin(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f) >= 1.0:
        hi = a
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if charles_margin(mid, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f) >= 1.0:
            hi = mid
        else:
            lo = mid
    return hi


@ti.func
def hillig_charles_rates(s, tau, b1t, b2t, b1s, b2s):
    """(dJ_T/dt, dJ_C/dt) in Pa/s (both <= 0) under nominal stresses s, tau (Eq. 4.9)."""
    rt = 0.0
    if s > 0:
        rt = -b1t * ti.exp(b2t * s)
    rs = 0.0
    if ti.abs(tau) > 0:
        rs = -b1s * ti.exp(b2s * ti.abs(tau))
    return rt, rs

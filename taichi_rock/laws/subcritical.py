"""Subcritical crack growth at contacts: Charles (power law) and Hillig-Charles (exponential).

Both act on contacts only (grains stay elastic), tension positive, SI units. See
SPEC-NOTES "Missing in the text" for the reconstruction of Eq. 4.1-4.9.

Charles (Eq. 4.3-4.7), per contact of length L with a crack of length a (a0 <= a < L):
  ligament stresses s_i = F_n/(L - a) = s L/(L - a) (tensile part), t_i = |tau| L/(L - a);
  K_I = s_i sqrt(pi f a), K_II = t_i sqrt(pi f a), f = ``K_crack_length_factor``: 1 (default,
  SPEC-NOTES' reconstruction by analogy) or 1/2 (Eq. 4.6 as printed, "sqrt(pi a_i / 2)": a
  crack of length a_i through the middle of the contact, half-length a_i / 2, Tada et al. 2000);
  with ``mixed_mode_inclination`` m = 1 (Eq. 4.6 as printed) a contact in tension and shear
  takes Tada's inclined-crack form instead: sigma_m = sqrt(F_n^2 + F_s^2)/(L - a), sin(beta) =
  F_n / |F|, K_I = sigma_m sqrt(pi f a) sin^2 beta, K_II = sigma_m sqrt(pi f a) sin beta cos beta,
  i.e. both of the default's K times sin(beta) (pure tension and contacts in compression, Eq.
  4.4's pure Mode II, are unchanged; K_II drops to 0 as the normal stress falls to 0+);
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
def inclination_factor(s, tau, m):
    """sin(beta) = F_n / |F| of a contact in tension and shear when m = 1 (Eq. 4.6 as printed:
    both K times it), else 1."""
    g = 1.0
    if m > 0 and s > 0 and tau != 0:
        g = s / ti.sqrt(s * s + tau * tau)
    return g


@ti.func
def charles_stress_intensities(a, L, s, tau, f, m):
    """(K_I, K_II) in Pa m^0.5 of a contact's crack a under nominal stresses s (normal), tau:
    f is the factor on a in K = stress sqrt(pi f a), m the mixed-mode form (module docstring)."""
    scale = L / ti.max(L - a, 1e-30) * ti.sqrt(PI * f * a) * inclination_factor(s, tau, m)
    return ti.max(s, 0.0) * scale, ti.abs(tau) * scale


@ti.func
def charles_velocity(a, L, s, tau, A1, n1, K1c, A2, n2, K2c, f, m):
    """Crack velocity (m/s) of a contact with crack a under nominal stresses s (normal), tau."""
    kI, kII = charles_stress_intensities(a, L, s, tau, f, m)
    return A1 * ti.pow(kI / K1c, n1) + A2 * ti.pow(kII / K2c, n2)


@ti.func
def charles_margin(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f, m):
    """max of the failure ratios (>= 1 means failed): K_I/K_Ic, K_II/K_IIc, s/J_T(a),
    |tau|/(c(a) - s tan(phi)), a/L."""
    kI, kII = charles_stress_intensities(a, L, s, tau, f, m)
    r = a / L
    r = ti.max(r, kI / K1c)
    r = ti.max(r, kII / K2c)
    keep = (L - a) / (L - a0)
    if s > 0:
        r = ti.max(r, s / ti.max(jt0 * keep, 1e-30))
    cap = c0 * keep - s * tanphi
    if ti.abs(tau) > 0:
        r = ti.max(r, ti.abs(tau) / ti.max(cap, 1e-30))
    return r


@ti.func
def charles_failure_length(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f, m):
    """Crack length at which the contact fails under frozen stresses (bisection on [a, L])."""
    lo, hi = a, L
    if charles_margin(a, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f, m) >= 1.0:
        hi = a
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if charles_margin(mid, L, a0, s, tau, jt0, c0, tanphi, K1c, K2c, f, m) >= 1.0:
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

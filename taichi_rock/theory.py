"""Closed-form and quadrature lifetimes of subcritical crack growth (thesis Ch. 4).

These are the analytic references the DEM's time-dependent runs are checked against:

* one-edged crack in a strip under constant tension (Section 4.4.1, Eq. 4.10-4.16),
  both the thesis's segment-wise scheme (which produces Tables 4.2 and 4.3) and an
  exact adaptive quadrature of ``dt = da / v(a)``;
* a single contact under a frozen (constant) force, degraded by the Charles law
  (Mode I, Eq. 4.1-4.3 by analogy with the surviving Mode-II Eq. 4.4) or by the
  Hillig-Charles law (Eq. 4.8-4.9).

Conventions
-----------
* SI units throughout: stresses and strengths in Pa, lengths in m, times in s,
  fracture toughness in Pa m^0.5, crack velocity prefactors ``A_I``, ``A_II`` in m/s.
* Stress sign: tension positive (the package convention). The driving stresses
  ``stress_pa`` (tensile) and ``shear_stress_pa`` are non-negative magnitudes; the
  normal stress acting on a sheared contact, ``normal_stress_pa``, is tension
  positive and must be <= 0 (compression or zero), so the Mohr-Coulomb strength
  ``c - normal_stress_pa * tan(phi)`` grows with compression.
* Charles exponents ``n_I``, ``n_II`` and toughnesses are the thesis symbols; every
  public function's docstring maps them.

Single-contact model (Charles, Mode I)
--------------------------------------
A contact of length ``L`` carries a tensile normal force per unit thickness
``F = s L`` (``s`` = nominal contact stress, what the contact law reports as
force / contact length). An initial crack ``a0`` grows along it. The intact
ligament ``L - a`` carries the force, so the crack sees the ligament stress
``s_i = F / (L - a)`` and ``K_I = s_i sqrt(pi a)``; it grows at
``v = A_I (K_I / K_Ic)^n_I``. The tensile strength degrades with crack growth,
``dJ_T/dt = -lambda_1 v`` (Eq. 4.3), i.e. ``J_T(a) = J_T0 - lambda_1 (a - a0)`` with
``lambda_1 = J_T0 / (L - a0)``, so the strength vanishes exactly when the crack
spans the contact (SPEC-NOTES).

Which stress meets the strength: ``J_T`` is a *nominal* strength (force capacity per
contact length); its degradation ``J_T0 (L - a)/(L - a0)`` already accounts for the
lost ligament area. The contact law (tension cut-off, Eq. 3.1-3.2) therefore compares
the nominal stress ``F / L`` with ``J_T(a)`` -- the same stress ``sigma_i = F_ni / L_i``
that Eq. 4.8-4.9 compare with ``J_T`` in the Hillig-Charles scheme. Comparing the
ligament stress ``F/(L - a)`` with the degraded ``J_T(a)`` would count the area loss
twice and would make the contact fail at once under ``s = J_T0 (1 - a0/L) < J_T0``,
i.e. below its own calibrated short-term strength. The default
``strength_check="nominal"`` is this reading; ``"ligament"`` is offered for comparison.

Failure (Eq. 4.7 plus the contact law) is the first of ``a >= L``, ``K >= K_c`` or
``stress >= strength(a)``. For a positive load ``K`` diverges as ``a -> L``, so ``a = L``
is never reached first; it is kept for completeness.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

__all__ = [
    "edge_crack_geometry_factor",
    "edge_crack_stress_intensity",
    "edge_crack_critical_length",
    "edge_crack_segment_count",
    "edge_crack_lifetime",
    "charles_tension_failure_length",
    "charles_shear_failure_length",
    "charles_tension_lifetime",
    "charles_shear_lifetime",
    "hillig_charles_tension_lifetime",
    "hillig_charles_shear_lifetime",
]

# Eq. 4.10 as printed in the thesis (Tada et al. 2000, single-edge-notched strip in
# tension). These coefficients give Y(0.1) = 1.185728, the Y0 column of Tables 4.2/4.3;
# the rounder 1.12/-21.72/30.39 variant gives 1.18372 and does not.
_EDGE_CRACK_Y_COEFFS = (1.122, -0.231, 10.55, -21.71, 30.382)


def _check(name, value, lo=None, hi=None, lo_open=False, hi_open=False, unit=""):
    """Return ``float(value)``; raise ValueError naming ``name`` and its valid range."""
    u = f" {unit}" if unit else ""
    valid = (f"{'(' if lo_open or lo is None else '['}{'-inf' if lo is None else f'{lo:g}'}, "
             f"{'inf' if hi is None else f'{hi:g}'}{')' if hi_open or hi is None else ']'}{u}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in the valid range {valid}, "
                         f"got {value!r}") from None
    bad = not math.isfinite(v) or (lo is not None and (v < lo or (lo_open and v == lo))) or (
        hi is not None and (v > hi or (hi_open and v == hi)))
    if bad:
        raise ValueError(f"{name} = {value!r}{u} is outside its valid range {valid}")
    return v


def _segment_time_factor(a_start, a_end, n):
    """Integral of a^(-n/2) da from a_start to a_end (the a-dependence of Eq. 4.13)."""
    if n == 2.0:
        return np.log(a_end / a_start)
    p = 1.0 - 0.5 * n
    return (a_end ** p - a_start ** p) / p


# --------------------------------------------------------------------------------------
# One-edged crack in a strip (Section 4.4.1)
# --------------------------------------------------------------------------------------

def edge_crack_geometry_factor(a_m, width_m):
    """Geometry factor ``Y(a/W)`` of a single edge crack in a strip under tension, Eq. 4.10.

    ``Y = 1.122 - 0.231 x + 10.55 x^2 - 21.71 x^3 + 30.382 x^4``, ``x = a/W``
    (Tada et al. 2000; quoted accuracy 0.5 % for ``x <= 0.6``). Accepts arrays.
    """
    x = np.asarray(a_m, dtype=float) / float(width_m)
    c0, c1, c2, c3, c4 = _EDGE_CRACK_Y_COEFFS
    y = c0 + x * (c1 + x * (c2 + x * (c3 + x * c4)))
    return float(y) if np.ndim(y) == 0 else y


def edge_crack_stress_intensity(stress_pa, a_m, width_m):
    """Mode-I stress intensity ``K_I = Y(a/W) s sqrt(pi a)`` (Eq. 4.10), Pa m^0.5."""
    a = np.asarray(a_m, dtype=float)
    k = edge_crack_geometry_factor(a, width_m) * float(stress_pa) * np.sqrt(np.pi * a)
    return float(k) if np.ndim(k) == 0 else k


def edge_crack_critical_length(stress_pa, width_m, K_Ic):
    """Critical crack length where ``Y(a/W) s sqrt(pi a) = K_Ic`` (Eq. 4.15), in m.

    ``K_I(a)`` increases monotonically over ``0 < a <= W`` for the Eq. 4.10 polynomial,
    so the root is unique. Raises ValueError when the stress is too low for ``K_I`` to
    reach ``K_Ic`` before the crack crosses the strip.

    Parameters: ``stress_pa`` remote tension (Pa, > 0), ``width_m`` strip width W (m),
    ``K_Ic`` Mode-I fracture toughness (Pa m^0.5).
    """
    s = _check("stress_pa", stress_pa, 0.0, None, lo_open=True, unit="Pa")
    w = _check("width_m", width_m, 0.0, None, lo_open=True, unit="m")
    kc = _check("K_Ic", K_Ic, 0.0, None, lo_open=True, unit="Pa m^0.5")
    k_full = edge_crack_stress_intensity(s, w, w)
    if k_full < kc:
        s_min = s * kc / k_full
        raise ValueError(f"stress_pa = {s:g} Pa is too low: K_I stays below K_Ic = {kc:g} "
                         f"Pa m^0.5 across the whole strip; valid range is stress_pa > {s_min:g} Pa")
    return brentq(lambda a: edge_crack_stress_intensity(s, a, w) - kc, 0.0, w,
                  xtol=1e-15, rtol=4 * np.finfo(float).eps)


def edge_crack_segment_count(stress_pa, a0_m, width_m, K_Ic, segment_m=1e-4):
    """Number of segments ``n`` of Eq. 4.16: whole segments from ``a0`` until ``a_cr`` is reached.

    The thesis sums whole segments of length ``segment_m``; the last one ends at or
    past ``a_cr`` (Table 4.3's 3.52 mm critical length appears as 3.6 mm, n = 11).
    """
    a_cr = edge_crack_critical_length(stress_pa, width_m, K_Ic)
    a0 = _check("a0_m", a0_m, 0.0, float(width_m), lo_open=True, hi_open=True, unit="m")
    h = _check("segment_m", segment_m, 0.0, None, lo_open=True, unit="m")
    if a0 >= a_cr:
        return 0
    # A tolerance of 1e-9 segment keeps an a_cr that falls on a grid point from gaining
    # a spurious extra segment through round-off.
    return int(math.ceil((a_cr - a0) / h - 1e-9))


def edge_crack_lifetime(stress_pa, a0_m, width_m, A_I, n_I, K_Ic, method="piecewise",
                        segment_m=1e-4):
    """Lifetime (s) of a one-edged crack in a strip under constant tension, Eq. 4.10-4.16.

    The crack grows from ``a0`` at ``v = A_I (K_I/K_Ic)^n_I`` (Eq. 4.11, 2.38) with
    ``K_I = Y(a/W) s sqrt(pi a)`` until ``K_I = K_Ic`` (Eq. 4.15).

    method
        ``"piecewise"``: the thesis's scheme (Eq. 4.13-4.16). The crack path is cut into
        segments of ``segment_m``; over segment i, Y is frozen at its start value
        ``Y_(i-1)`` and ``a^(-n/2)`` is integrated exactly,
        ``t_i = K_Ic^n (a_(i-1)^(1-n/2) - a_i^(1-n/2)) / (A_I Y_(i-1)^n s^n pi^(n/2) (n/2-1))``;
        whole segments are summed until ``a_cr`` is reached (see
        :func:`edge_crack_segment_count`). This reproduces Tables 4.2 and 4.3.
        Because Y increases along the path, freezing it at the segment start
        under-estimates K and over-estimates the lifetime (by ~4 % at 0.1 mm).
        ``"exact"``: adaptive quadrature of ``integral da / v(a)`` from ``a0`` to ``a_cr``.

    Parameters
    ----------
    stress_pa : remote tensile stress s (Pa, > 0).
    a0_m : initial crack length a_m0 (m), 0 < a0 < width.
    width_m : strip width W (m).
    A_I : crack velocity at K_I = K_Ic (m/s, > 0).
    n_I : subcritical crack growth (Charles) exponent (> 0, dimensionless).
    K_Ic : Mode-I fracture toughness (Pa m^0.5).
    segment_m : segment length of the piecewise scheme (m); the thesis uses 0.1 mm.

    Returns 0.0 when ``K_I(a0) >= K_Ic`` (instant failure).
    """
    s = _check("stress_pa", stress_pa, 0.0, None, lo_open=True, unit="Pa")
    w = _check("width_m", width_m, 0.0, None, lo_open=True, unit="m")
    a0 = _check("a0_m", a0_m, 0.0, w, lo_open=True, hi_open=True, unit="m")
    a_vel = _check("A_I", A_I, 0.0, None, lo_open=True, unit="m/s")
    n = _check("n_I", n_I, 0.0, None, lo_open=True)
    kc = _check("K_Ic", K_Ic, 0.0, None, lo_open=True, unit="Pa m^0.5")
    h = _check("segment_m", segment_m, 0.0, None, lo_open=True, unit="m")
    if method not in ("piecewise", "exact"):
        raise ValueError(f"method = {method!r} is not valid; use 'piecewise' or 'exact'")

    a_cr = edge_crack_critical_length(s, w, kc)
    if a0 >= a_cr:
        return 0.0

    if method == "piecewise":
        n_seg = edge_crack_segment_count(s, a0, w, kc, h)
        edges = a0 + h * np.arange(n_seg + 1)
        y_start = edge_crack_geometry_factor(edges[:-1], w)
        # K_Ic^n / (A s^n pi^(n/2) Y^n), formed as a power of a ratio to avoid overflow.
        prefactor = (kc / (y_start * s * np.sqrt(np.pi))) ** n / a_vel
        return float(np.sum(prefactor * _segment_time_factor(edges[:-1], edges[1:], n)))

    # Exact: t = integral of da / v in x = ln a (smooths the steep a^(-n/2) decay); the
    # integrand is scaled by its value at a0 so quad works on O(1) numbers.
    def log_inv_v(a):
        k = edge_crack_stress_intensity(s, a, w)
        return -math.log(a_vel) - n * math.log(k / kc)

    g0 = log_inv_v(a0) + math.log(a0)
    val, _ = quad(lambda x: math.exp(log_inv_v(math.exp(x)) + x - g0),
                  math.log(a0), math.log(a_cr), epsabs=0.0, epsrel=1e-11, limit=400)
    return float(math.exp(g0) * val)


# --------------------------------------------------------------------------------------
# Single contact, Charles law (Eq. 4.1-4.7)
# --------------------------------------------------------------------------------------

def _charles_failure(driving_pa, length_m, a0_m, toughness, strength0_pa, friction_pa,
                     strength_check):
    """Failure crack length and mode for the single-contact Charles model.

    Strength at crack length a: ``strength0 (L - a)/(L - a0) + friction_pa``
    (friction_pa = -sigma_n tan(phi) >= 0 for shear, 0 for tension). Returns
    ``(a_f, mode)`` with mode in {"toughness", "strength", "length"}.
    """
    L, a0, s = length_m, a0_m, driving_pa
    if s == 0.0:
        return L, "length"  # no driving stress: no growth, reported as never failing
    # Instant failure, tested directly so round-off in the roots below cannot turn it
    # into a vanishingly short but non-zero lifetime.
    if s * L * math.sqrt(math.pi * a0) / (L - a0) >= toughness:
        return a0, "toughness"
    stress_at_a0 = s if strength_check == "nominal" else s * L / (L - a0)
    if stress_at_a0 >= strength0_pa + friction_pa:
        return a0, "strength"
    # K = s L sqrt(pi a) / (L - a) = Kc  ->  Kc r^2 + s L sqrt(pi) r - Kc L = 0, r = sqrt(a);
    # the positive root in its cancellation-free form.
    b = s * L * math.sqrt(math.pi)
    r = 2.0 * toughness * L / (b + math.sqrt(b * b + 4.0 * toughness * toughness * L))
    candidates = [(r * r, "toughness"), (L, "length")]
    if strength_check == "nominal":
        # s >= S0 (L - a)/(L - a0) + f
        if s > friction_pa:
            candidates.append((L - (s - friction_pa) * (L - a0) / strength0_pa, "strength"))
    else:
        # s L/u >= q u + f with u = L - a, q = S0/(L - a0)  ->  q u^2 + f u - s L <= 0
        q = strength0_pa / (L - a0)
        u = 2.0 * s * L / (friction_pa + math.sqrt(friction_pa ** 2 + 4.0 * q * s * L))
        candidates.append((L - u, "strength"))
    a_f, mode = min(candidates, key=lambda c: c[0])
    return max(a_f, a0), mode


def _charles_lifetime(driving_pa, length_m, a0_m, A, n, toughness, strength0_pa, friction_pa,
                      strength_check):
    """Integral of da / v(a) from a0 to the failure length for the single-contact model."""
    L, a0, s = length_m, a0_m, driving_pa
    if s == 0.0:
        return math.inf
    a_f, _ = _charles_failure(s, L, a0, toughness, strength0_pa, friction_pa, strength_check)
    if a_f <= a0:
        return 0.0

    # 1/v = (Kc (L - a) / (s L sqrt(pi a)))^n / A; integrate in x = ln a, scaled by the
    # value at a0 (1/v decreases monotonically in a, so that is the maximum).
    def log_inv_v(a):
        return n * (math.log(toughness) + math.log(L - a)
                    - math.log(s * L) - 0.5 * math.log(math.pi * a)) - math.log(A)

    g0 = log_inv_v(a0) + math.log(a0)
    val, _ = quad(lambda x: math.exp(log_inv_v(math.exp(x)) + x - g0),
                  math.log(a0), math.log(a_f), epsabs=0.0, epsrel=1e-11, limit=400)
    log_t = g0 + math.log(val)
    return math.inf if log_t > 709.0 else math.exp(log_t)


def _check_contact(length_m, a0_m):
    L = _check("length_m", length_m, 0.0, None, lo_open=True, unit="m")
    # a0 = 0 would mean K = 0 and no growth at all (infinite lifetime for n > 2).
    a0 = _check("a0_m", a0_m, 0.0, L, lo_open=True, hi_open=True, unit="m")
    return L, a0


def _check_strength_check(strength_check):
    if strength_check not in ("nominal", "ligament"):
        raise ValueError(f"strength_check = {strength_check!r} is not valid; "
                         "use 'nominal' (default) or 'ligament'")


def _friction_pa(normal_stress_pa, friction_angle_deg):
    sn = _check("normal_stress_pa", normal_stress_pa, None, 0.0, unit="Pa (tension positive)")
    phi = _check("friction_angle_deg", friction_angle_deg, 0.0, 90.0, hi_open=True, unit="deg")
    return -sn * math.tan(math.radians(phi))


def charles_tension_failure_length(stress_pa, length_m, a0_m, K_Ic, tensile_strength_pa,
                                   strength_check="nominal"):
    """Crack length (m) at which a contact under frozen tension fails, and why.

    Returns ``(a_f, mode)``; mode is ``"toughness"`` (``K_I = K_Ic``), ``"strength"``
    (stress reaches the degraded ``J_T(a)``) or ``"length"`` (``a = L``; only for zero
    load). Model and reading of the strength check: module docstring.
    """
    s = _check("stress_pa", stress_pa, 0.0, None, unit="Pa")
    L, a0 = _check_contact(length_m, a0_m)
    kc = _check("K_Ic", K_Ic, 0.0, None, lo_open=True, unit="Pa m^0.5")
    jt = _check("tensile_strength_pa", tensile_strength_pa, 0.0, None, lo_open=True, unit="Pa")
    _check_strength_check(strength_check)
    return _charles_failure(s, L, a0, kc, jt, 0.0, strength_check)


def charles_tension_lifetime(stress_pa, length_m, a0_m, A_I, n_I, K_Ic, tensile_strength_pa,
                             strength_check="nominal"):
    """Lifetime (s) of one contact under a frozen tensile force, Charles law (Eq. 4.1-4.3, 4.7).

    ``K_I = s_i sqrt(pi a)``, ``s_i = s L/(L - a)``, ``da/dt = A_I (K_I/K_Ic)^n_I``,
    ``J_T(a) = J_T0 (L - a)/(L - a0)``; failure at the first of ``K_I >= K_Ic``,
    strength reached (see module docstring for which stress: ``strength_check``) or
    ``a >= L``. Lifetime = integral of ``da / v`` to the failure length (adaptive
    quadrature in ``ln a``; the integrand is smooth and finite for ``0 < a0 < L``).

    Parameters
    ----------
    stress_pa : nominal tensile contact stress s = F/L (Pa, >= 0); 0 gives ``inf``.
    length_m : contact length L (m).
    a0_m : initial crack length (m), 0 < a0 < L.
    A_I : crack velocity at K_I = K_Ic (m/s).
    n_I : Charles exponent (dimensionless, > 0).
    K_Ic : Mode-I fracture toughness (Pa m^0.5).
    tensile_strength_pa : initial contact tensile strength J_T0 (Pa).
    strength_check : ``"nominal"`` (F/L vs J_T(a), default) or ``"ligament"``
        (F/(L - a) vs J_T(a)).

    Returns 0.0 when the contact fails at once, ``inf`` for zero load (or beyond the
    float range).
    """
    s = _check("stress_pa", stress_pa, 0.0, None, unit="Pa")
    L, a0 = _check_contact(length_m, a0_m)
    a_vel = _check("A_I", A_I, 0.0, None, lo_open=True, unit="m/s")
    n = _check("n_I", n_I, 0.0, None, lo_open=True)
    kc = _check("K_Ic", K_Ic, 0.0, None, lo_open=True, unit="Pa m^0.5")
    jt = _check("tensile_strength_pa", tensile_strength_pa, 0.0, None, lo_open=True, unit="Pa")
    _check_strength_check(strength_check)
    return _charles_lifetime(s, L, a0, a_vel, n, kc, jt, 0.0, strength_check)


def charles_shear_failure_length(shear_stress_pa, length_m, a0_m, K_IIc, cohesion_pa,
                                 normal_stress_pa=0.0, friction_angle_deg=0.0,
                                 strength_check="nominal"):
    """Crack length (m) at which a sheared contact fails, and why: ``(a_f, mode)``.

    Mode-II analogue of :func:`charles_tension_failure_length`; the strength is
    ``c(a) - normal_stress_pa tan(phi)`` with ``c(a) = c0 (L - a)/(L - a0)``.
    """
    tau = _check("shear_stress_pa", shear_stress_pa, 0.0, None, unit="Pa")
    L, a0 = _check_contact(length_m, a0_m)
    kc = _check("K_IIc", K_IIc, 0.0, None, lo_open=True, unit="Pa m^0.5")
    c0 = _check("cohesion_pa", cohesion_pa, 0.0, None, lo_open=True, unit="Pa")
    f = _friction_pa(normal_stress_pa, friction_angle_deg)
    _check_strength_check(strength_check)
    return _charles_failure(tau, L, a0, kc, c0, f, strength_check)


def charles_shear_lifetime(shear_stress_pa, length_m, a0_m, A_II, n_II, K_IIc, cohesion_pa,
                           normal_stress_pa=0.0, friction_angle_deg=0.0,
                           strength_check="nominal"):
    """Lifetime (s) of one contact under a frozen shear force, Charles law (Eq. 4.4, 4.7).

    ``K_II = tau_i sqrt(pi a)``, ``tau_i = tau L/(L - a)``, ``da/dt = A_II (K_II/K_IIc)^n_II``,
    cohesion ``c(a) = c0 (L - a)/(L - a0)`` (``lambda_2 = c0/(L - a0)``), Mohr-Coulomb
    strength ``c(a) - sigma_n tan(phi)`` (sigma_n tension positive, <= 0). Failure at the
    first of ``K_II >= K_IIc``, ``tau >= c(a) - sigma_n tan(phi)`` (nominal reading; with
    ``strength_check="ligament"``, ``tau_i``), or ``a >= L``.

    Parameters
    ----------
    shear_stress_pa : nominal shear stress tau = F_s/L (Pa, magnitude >= 0).
    length_m, a0_m : contact length L and initial crack length, 0 < a0 < L (m).
    A_II : crack velocity at K_II = K_IIc (m/s).
    n_II : Charles exponent (dimensionless, > 0).
    K_IIc : Mode-II fracture toughness (Pa m^0.5).
    cohesion_pa : initial contact cohesion c0 = J_C0 (Pa).
    normal_stress_pa : normal stress on the contact (Pa, tension positive, <= 0).
    friction_angle_deg : contact friction angle (deg, [0, 90)); the frictional part is
        not degraded (only J_C is, Eq. 4.4).
    """
    tau = _check("shear_stress_pa", shear_stress_pa, 0.0, None, unit="Pa")
    L, a0 = _check_contact(length_m, a0_m)
    a_vel = _check("A_II", A_II, 0.0, None, lo_open=True, unit="m/s")
    n = _check("n_II", n_II, 0.0, None, lo_open=True)
    kc = _check("K_IIc", K_IIc, 0.0, None, lo_open=True, unit="Pa m^0.5")
    c0 = _check("cohesion_pa", cohesion_pa, 0.0, None, lo_open=True, unit="Pa")
    f = _friction_pa(normal_stress_pa, friction_angle_deg)
    _check_strength_check(strength_check)
    return _charles_lifetime(tau, L, a0, a_vel, n, kc, c0, f, strength_check)


# --------------------------------------------------------------------------------------
# Single contact, Hillig-Charles law (Eq. 4.8-4.9)
# --------------------------------------------------------------------------------------

def hillig_charles_tension_lifetime(stress_pa, tensile_strength_pa, beta_1t, beta_2t):
    """Lifetime (s) of a contact under frozen tension, Hillig-Charles law (Eq. 4.9).

    ``dJ_T/dt = -beta_1t exp(beta_2t sigma)`` while ``sigma < J_T``; with sigma constant
    the strength falls linearly and meets it at
    ``t_f = (J_T0 - sigma) / (beta_1t exp(beta_2t sigma))``.

    Units (Eq. 4.8): ``beta_1t = lambda_1 v0 exp(-E0/(R0 T))`` is a strength rate in
    Pa/s; ``beta_2t = V/(R0 T)`` (activation volume over R0 T) is in 1/Pa (m^3/J).
    The thesis's Section 4.3.2 values are beta_1t = 1e-5 Pa/s, beta_2t = 4.5e-6 1/Pa.

    Parameters: ``stress_pa`` nominal tensile contact stress sigma = F_n/L (Pa, >= 0),
    ``tensile_strength_pa`` J_T0 (Pa, > 0). Returns 0.0 if ``sigma >= J_T0``.
    """
    s = _check("stress_pa", stress_pa, 0.0, None, unit="Pa")
    jt = _check("tensile_strength_pa", tensile_strength_pa, 0.0, None, lo_open=True, unit="Pa")
    b1 = _check("beta_1t", beta_1t, 0.0, None, lo_open=True, unit="Pa/s")
    b2 = _check("beta_2t", beta_2t, 0.0, None, unit="1/Pa")
    if s >= jt:
        return 0.0
    return (jt - s) / (b1 * math.exp(b2 * s))


def hillig_charles_shear_lifetime(shear_stress_pa, cohesion_pa, beta_1s, beta_2s,
                                  normal_stress_pa=0.0, friction_angle_deg=0.0):
    """Lifetime (s) of a contact under frozen shear, Hillig-Charles law (Eq. 4.9).

    ``dJ_C/dt = -beta_1s exp(beta_2s tau)`` while ``tau < tau_max = J_C - sigma_n tan(phi)``
    (sigma_n tension positive, <= 0), hence
    ``t_f = (J_C0 - sigma_n tan(phi) - tau) / (beta_1s exp(beta_2s tau))``.
    ``beta_1s`` in Pa/s, ``beta_2s`` in 1/Pa (see
    :func:`hillig_charles_tension_lifetime`). Returns 0.0 if ``tau >= tau_max(0)`` and ``inf``
    for tau = 0 (no shear, no degradation). J_C has no floor at zero (``taichi_rock.creep``'s
    docstring says why), so a contact with ``tau < -sigma_n tan(phi)`` fails too, once J_C has
    fallen to ``tau + sigma_n tan(phi) < 0``.
    """
    tau = _check("shear_stress_pa", shear_stress_pa, 0.0, None, unit="Pa")
    c0 = _check("cohesion_pa", cohesion_pa, 0.0, None, lo_open=True, unit="Pa")
    b1 = _check("beta_1s", beta_1s, 0.0, None, lo_open=True, unit="Pa/s")
    b2 = _check("beta_2s", beta_2s, 0.0, None, unit="1/Pa")
    friction = _friction_pa(normal_stress_pa, friction_angle_deg)
    tau_max = c0 + friction
    if tau >= tau_max:
        return 0.0
    if tau == 0.0:
        return math.inf  # Eq. 4.9 degrades J_C only under shear (as taichi_rock.creep)
    return (tau_max - tau) / (b1 * math.exp(b2 * tau))

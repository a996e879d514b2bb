"""Strength reduction method (thesis Sec. 5.2.2, after Zienkiewicz et al. 1975; Dawson et al. 1999).

A model in equilibrium under its loads is given trial strengths J_T / F, J_C / F and
tan(phi) / F (peak and residual values of every sub-contact); it fails at F if it no longer
comes to equilibrium (the criterion belongs to the scenario: an unbalanced force that does not
converge, or a displacement run-away). The factor of safety is the F that separates stable from
failed trials, found by doubling from ``f_start`` and bisecting to a stated tolerance.

No kernels: the reduction writes the contact strength fields of :class:`taichi_rock.model.Model`
from copies of their unreduced values.
"""
import numpy as np

STRENGTH_FIELDS = ("jt", "coh", "tanphi", "jt_r", "coh_r", "tanphi_r")


def base_strengths(model) -> dict:
    """Copies of the unreduced strength fields (J_T, J_C, tan(phi), residual ones) of ``model``."""
    return {k: getattr(model, k).to_numpy() for k in STRENGTH_FIELDS}


def reduce_strengths(model, base: dict, factor: float) -> None:
    """Divide every sub-contact's J_T, J_C, tan(phi) (peak and residual) in ``base`` by
    ``factor`` and write them to ``model`` (thesis Sec. 5.2.2: J_trial = J / F,
    tan(phi_trial) = tan(phi) / F)."""
    if not factor > 0:
        raise ValueError(f"strength reduction factor = {factor!r} must be > 0")
    for k in STRENGTH_FIELDS:
        getattr(model, k).from_numpy(np.asarray(base[k]) / factor)


def strength_reduction(trial, tolerance: float, f_start: float = 2.0, f_max: float = 64.0) -> dict:
    """Bracket and bisect the factor of safety. ``trial(F)`` returns True if the model fails at
    F. F = f_start, doubled while stable (beyond f_max: censored), then bisection until the
    bracket [stable, failed] is at most ``tolerance`` wide; F = 1 is the equilibrated state.
    Returns {factor_of_safety, fos_bracket, fos_censored, order: [(F, failed)]}."""
    lo, hi, order = 1.0, None, []
    F = f_start
    while hi is None and F <= f_max * (1 + 1e-12):
        failed = bool(trial(F))
        order.append((F, failed))
        if failed:
            hi = F
        else:
            lo, F = F, 2.0 * F
    if hi is None:
        return {"factor_of_safety": lo, "fos_bracket": [lo, None], "fos_censored": True, "order": order}
    while hi - lo > tolerance:
        F = 0.5 * (lo + hi)
        failed = bool(trial(F))
        order.append((F, failed))
        if failed:
            hi = F
        else:
            lo = F
    return {"factor_of_safety": 0.5 * (lo + hi), "fos_bracket": [lo, hi], "fos_censored": False, "order": order}

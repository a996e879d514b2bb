"""Pre-peak nonlinearity of a stress-strain curve, and single-mineral rocks to compare with
(thesis Section 3.3.2, Figure 3.11: "The homogeneous models [only biotite or plagioclase]
show strongly linear regime up to the peak load, whereas the heterogeneous model
(granite) reveals non-linearity already well before the peak load is reached").

Two indices of the pre-peak curve (samples up to the maximum stress; the origin (0, 0) is
prepended unless the curve starts there, since lab and simulated curves start unloaded):

* ``chord_area_index`` (the headline one): the area between the pre-peak curve and its
  chord from the origin to the peak, over the area of the triangle under the chord,
      NL_A = int_0^eps_p (sigma - sigma_p eps / eps_p) d eps / (sigma_p eps_p / 2).
  0 for a straight line; sigma = sigma_p (eps/eps_p)^n gives (1 - n)/(1 + n), the
  parabola sigma_p (2x - x^2) gives 1/3, elastic-perfectly plastic tends to 1. Negative
  for a concave-up (crack-closure) curve. It integrates the whole pre-peak path, so it is
  insensitive to sample-to-sample noise.
* ``secant_tangent_index``: NL_E = 1 - E_sec(peak) / E_tan(f sigma_p), the secant modulus
  sigma_p / eps_p over the tangent modulus at ``f`` (default 50 %) of the peak (the
  modulus of Eq. 3.3's load level), E_tan being the least-squares slope of the pre-peak
  samples with stress within +-``window``/2 of f sigma_p (at least the two samples
  bracketing it). 0 for a straight line, 1 - 1/sqrt(2) for the parabola.

Both are trapezoid/least-squares exact on piecewise-linear data. Conventions: compressive
stress and shortening positive (the axial columns of a compression curve).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..params import Rock

__all__ = ["pre_peak_curve", "chord_area_index", "secant_tangent_index", "nonlinearity_indices",
           "single_mineral_rock"]


def pre_peak_curve(strain, stress, origin=True):
    """(strain, stress) up to the maximum stress, with (0, 0) prepended when ``origin`` and
    the first sample is not already there."""
    e = np.asarray(strain, float).ravel()
    s = np.asarray(stress, float).ravel()
    if e.shape != s.shape or len(e) < 2:
        raise ValueError("strain and stress must be 1D arrays of the same length >= 2")
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(s))):
        raise ValueError("strain and stress must be finite")
    k = int(np.argmax(s))
    e, s = e[: k + 1], s[: k + 1]
    if origin and not (e[0] == 0.0 and s[0] == 0.0):
        e, s = np.concatenate([[0.0], e]), np.concatenate([[0.0], s])
    if len(e) < 2 or not s[-1] > s[0]:
        raise ValueError("the curve must rise to a positive peak after its first sample")
    if not e[-1] > e[0]:
        raise ValueError("the strain at the peak must exceed the strain at the start")
    return e, s


def chord_area_index(strain, stress, origin=True) -> float:
    """NL_A: area between the pre-peak curve and its start-to-peak chord over the area under
    the chord (module docstring). Trapezoid rule on the samples."""
    e, s = pre_peak_curve(strain, stress, origin)
    e0, s0, ep, sp = e[0], s[0], e[-1], s[-1]
    chord = s0 + (sp - s0) * (e - e0) / (ep - e0)
    y = s - chord
    area = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(e)))
    return area / (0.5 * (sp - s0) * (ep - e0))


def secant_tangent_index(strain, stress, fraction=0.5, window=0.2, origin=True) -> float:
    """NL_E = 1 - E_sec(peak) / E_tan(fraction x peak) (module docstring)."""
    if not 0 < fraction < 1:
        raise ValueError(f"fraction must lie in (0, 1), got {fraction!r}")
    e, s = pre_peak_curve(strain, stress, origin)
    sp, ep = s[-1], e[-1]
    e_sec = (sp - s[0]) / (ep - e[0])
    target = fraction * sp
    k = max(int(np.argmax(s >= target)), 1)  # first sample at or above the target
    sel = np.abs(s - target) <= 0.5 * window * sp
    sel[k - 1] = sel[k] = True
    x, y = e[sel], s[sel]
    xm = x - x.mean()
    den = float(np.sum(xm * xm))
    if not den > 0:
        raise ValueError("cannot form a tangent: the samples near the target stress share one strain")
    e_tan = float(np.sum(xm * (y - y.mean())) / den)
    if not e_tan > 0:
        raise ValueError(f"tangent modulus at {fraction:.0%} of the peak is not positive ({e_tan:g})")
    return 1.0 - e_sec / e_tan


def nonlinearity_indices(strain, stress, origin=True) -> dict:
    """Both indices plus the peak, the secant modulus and the number of pre-peak samples."""
    e, s = pre_peak_curve(strain, stress, origin)
    return {"chord_area_index": chord_area_index(strain, stress, origin),
            "secant_tangent_index": secant_tangent_index(strain, stress, origin=origin),
            "peak_stress_pa": float(s[-1]), "strain_at_peak": float(e[-1]),
            "secant_modulus_at_peak_pa": float((s[-1] - s[0]) / (e[-1] - e[0])), "pre_peak_samples": int(len(e))}


def single_mineral_rock(rock: Rock, mineral: str) -> Rock:
    """An 'artificial equivalent homogeneous' rock (thesis Fig. 3.11): only ``mineral`` of
    ``rock``, at volume fraction 1, with its intra-mineral contact set (an explicit
    same-mineral pair of ``rock.contact_pairs`` is kept; mixed pairs are dropped). Grain and
    zone sizes, subcritical parameters and the rest are those of ``rock``."""
    i = rock.mineral_index(mineral)
    m = replace(rock.minerals[i], volume_fraction=1.0)
    pairs = tuple(p for p in rock.contact_pairs if p[0] == mineral and p[1] == mineral)
    return replace(rock, name=f"{rock.name}-{mineral}-only", minerals=(m,), contact_pairs=pairs,
                   description=f"{rock.name} with {mineral} only (homogeneous equivalent)",
                   provenance=f"{rock.provenance}; single-mineral variant: {mineral} only, volume fraction 1")

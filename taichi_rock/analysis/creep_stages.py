"""Creep stages from a strain-time curve and the damage index of a creep run.

A creep curve under constant load has a primary stage (strain rate falling), a secondary
stage (rate about constant, its minimum) and a tertiary stage (rate rising to failure).
Definition used here, chosen because lifetimes span many decades and simulated curves
are sampled at irregular times (one sample per creep step):

* the creep strain is the strain minus its value at the first sample (end of loading);
* the mean strain rate is taken over windows equally spaced in *log* time between the
  first positive sample time and the lifetime (``n_windows`` windows); a window without a
  sample borrows its rate from the chord across it, so gaps do not read as zero rate;
* primary rate = the first window's rate, secondary = the minimum window rate, tertiary =
  the last window's rate. The curve shows the three stages when the minimum lies strictly
  inside and both ends exceed it by ``factor``.
"""
from __future__ import annotations

import numpy as np


def damage_index(failed_counts) -> np.ndarray:
    """Dn(t) = Nc(t) / Nc(tf) (Eq. 4.18), counting contacts failed since the first sample."""
    n = np.asarray(failed_counts, float)
    n = n - n[0]
    return n / n[-1] if n[-1] > 0 else np.zeros_like(n)


def creep_stages(time_s, strain, n_windows: int = 8, factor: float = 1.5) -> dict:
    """Primary / secondary / tertiary strain rates (1/s) of a creep curve; see module doc."""
    t = np.asarray(time_s, float)
    e = np.asarray(strain, float)
    if t.size < 4 or t[-1] <= 0:
        return {"stages_found": False, "reason": "fewer than 4 samples or zero lifetime"}
    e = e - e[0]
    pos = t[t > 0]
    t0, tf = pos.min(), t[-1]
    if tf <= t0:
        return {"stages_found": False, "reason": "all samples at one time"}
    edges = np.geomspace(t0, tf, n_windows + 1)
    edges[0] = 0.0  # the first window starts at the end of loading
    strain_at = np.interp(edges, t, e)  # piecewise-linear strain between samples
    rates = np.diff(strain_at) / np.diff(edges)
    k = int(np.argmin(rates))
    r1, r2, r3 = float(rates[0]), float(rates[k]), float(rates[-1])
    found = 0 < k < n_windows - 1 and r1 > factor * max(r2, 0) and r3 > factor * max(r2, 0)
    return {"stages_found": bool(found), "primary_rate_per_s": r1, "secondary_rate_per_s": r2,
            "tertiary_rate_per_s": r3, "secondary_window": [float(edges[k]), float(edges[k + 1])],
            "window_rates_per_s": [float(r) for r in rates], "window_edges_s": [float(x) for x in edges]}

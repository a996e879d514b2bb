"""Damage at a common axial stress under different confining pressures (thesis Section 3.5.4).

The thesis states, for its Kirchberg II triaxial simulations and lab tests, that "specimens
subjected to higher confining pressure show less damage under the same vertical load"
(Section 3.5.4, Figure 3.42; conclusions of Chapter 3). Checking this by numbers needs two
things the other analysis modules do not provide:

* ``value_at_stress``: a damage index (or any per-sample quantity) read off a test curve at
  a given axial stress, by linear interpolation at the *first upward crossing* of that
  stress on the pre-peak branch (samples up to the maximum stress). A curve that never
  reaches the level, or starts above it, gives NaN: nothing is extrapolated.
* ``confinement_verdict``: given the values at one stress level per confining pressure (one
  value per specimen/seed), whether the damage falls as the confinement rises.

Verdict (means over the specimens of each confining pressure, pressures in ascending order;
differences of at most ``atol`` count as ties, default 0 = exact):

==================  ===========================================================================
``holds``           the means fall strictly from each pressure to the next
``holds weakly``    the means never rise and the highest pressure's is below the lowest's (ties)
``partly``          the highest pressure's mean is below the lowest's, but the means rise somewhere
``no difference``   all the means are equal (e.g. no contact has failed yet at any pressure)
                    or, with ``atol`` > 0, lie within ``atol`` of each other
``does not hold``   the highest pressure's mean is not below the lowest's (and the means differ)
``no data``         fewer than two pressures have a value at this level
==================  ===========================================================================

Specimens that share a seed share the grain geometry across pressures, so the comparison can
also be made seed by seed (paired): ``seeds_strict`` counts the seeds whose values fall strictly
with pressure ("holds" for that seed alone), ``seeds_weak`` those that fall weakly or strictly
("holds" or "holds weakly"), out of ``seeds_paired`` seeds that have a value at every pressure.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["value_at_stress", "values_at_stresses", "confinement_verdict", "ConfinementVerdict", "VERDICTS"]

VERDICTS = ("holds", "holds weakly", "partly", "no difference", "does not hold", "no data")


def value_at_stress(axial_stress_pa, values, level_pa):
    """``values`` at the first upward crossing of ``level_pa`` on the pre-peak curve [NaN if none].

    axial_stress_pa, values : (n,) samples of one test; only samples up to the maximum stress
        are used. The value is interpolated linearly between the last sample below the level
        and the first sample at or above it. A level below the first sample's stress or above
        the peak gives NaN; a level equal to the first sample gives the first value.
    """
    s = np.asarray(axial_stress_pa, float)
    v = np.asarray(values, float)
    if s.ndim != 1 or s.shape != v.shape or len(s) == 0:
        raise ValueError("axial_stress_pa and values must be 1D arrays of the same non-zero length")
    ipk = int(np.argmax(s))
    s, v = s[: ipk + 1], v[: ipk + 1]
    level = float(level_pa)
    if not math.isfinite(level) or level < s[0] or level > s[-1]:
        return float("nan")
    k = int(np.argmax(s >= level))  # first sample at or above the level (exists: s[-1] >= level)
    if k == 0 or s[k] == level:
        return float(v[k])
    w = (level - s[k - 1]) / (s[k] - s[k - 1])
    return float(v[k - 1] + w * (v[k] - v[k - 1]))


def values_at_stresses(axial_stress_pa, values, levels_pa):
    """``value_at_stress`` for each of ``levels_pa``; returns an array."""
    return np.array([value_at_stress(axial_stress_pa, values, lv) for lv in levels_pa], float)


@dataclass
class ConfinementVerdict:
    """Damage at one axial stress level per confining pressure and the verdict (module doc).

    confining_pa : pressures with at least one finite value, ascending; mean, sd, n : per
    pressure (sd of the specimens, ddof = 1; NaN for one specimen); verdict : one of
    ``VERDICTS``; seeds_strict, seeds_weak / seeds_paired : paired seed-by-seed counts;
    atol : the tie tolerance used.
    """
    level_pa: float
    confining_pa: list
    mean: list
    sd: list
    n: list
    verdict: str
    seeds_strict: int = 0
    seeds_paired: int = 0
    seeds_weak: int = 0
    atol: float = 0.0
    note: str = ""
    values: dict = field(default_factory=dict)

    def as_dict(self):
        return asdict(self)


def _as_mapping(vals):
    if isinstance(vals, Mapping):
        return {k: float(x) for k, x in vals.items()}
    return {i: float(x) for i, x in enumerate(vals)}


def _classify(means, atol=0.0):
    """Verdict for values ordered by ascending confinement (module doc)."""
    means = np.asarray(means, float)
    if len(means) < 2:
        return "no data"
    d = np.diff(means)
    drop = means[-1] - means[0] < -atol
    if means.max() - means.min() <= atol:
        return "no difference"
    if np.all(d < -atol):
        return "holds"
    if np.all(d <= atol) and drop:
        return "holds weakly"
    if drop:
        return "partly"
    return "does not hold"


def confinement_verdict(values_by_confinement, level_pa=float("nan"), atol=0.0):
    """Does the damage at one axial stress fall as the confinement rises? (module doc)

    values_by_confinement : {confining pressure [Pa]: values}, values either a mapping
        {seed: value} (paired across pressures by seed) or a sequence (paired by position).
        NaN values (level not reached) are left out.
    level_pa : the axial stress level, recorded only.
    atol : differences of at most this are ties (e.g. the noise floor of the measure).
    """
    atol = float(atol)
    if not atol >= 0:
        raise ValueError(f"atol must be >= 0, got {atol}")
    clean = {}
    for s3, vals in values_by_confinement.items():
        m = {k: x for k, x in _as_mapping(vals).items() if math.isfinite(x)}
        if m:
            clean[float(s3)] = m
    p = sorted(clean)
    means = [float(np.mean(list(clean[s].values()))) for s in p]
    sds = [float(np.std(list(clean[s].values()), ddof=1)) if len(clean[s]) > 1 else float("nan") for s in p]
    ns = [len(clean[s]) for s in p]
    verdict = _classify(means, atol)
    seeds = set.intersection(*(set(clean[s]) for s in p)) if len(p) >= 2 else set()
    per_seed = [_classify([clean[s][k] for s in p], atol) for k in seeds]
    strict = sum(v == "holds" for v in per_seed)
    weak = sum(v in ("holds", "holds weakly") for v in per_seed)
    dropped = sorted(set(map(float, values_by_confinement)) - set(p))
    note = f"no value at {', '.join(f'{s / 1e6:g}' for s in dropped)} MPa" if dropped else ""
    return ConfinementVerdict(float(level_pa), p, means, sds, ns, verdict, strict, len(seeds), weak, atol, note,
                              {s: dict(clean[s]) for s in p})

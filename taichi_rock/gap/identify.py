"""What the calibration rows can tell apart: the separability of the candidate effects.

From the emulator and the calibration rows' sds (and, for real data, the calibrated
baseline's knobs; never a withheld value), how far each candidate's signature reaches beyond
what a recalibration of the knobs (or another candidate) can imitate on the calibration rows.
A model "effect e at strength s at the knobs theta" is taken as the truth (theta: the preset
for a twin experiment, whose synthetic lab is made there; the calibrated baseline's knobs for
real data, where the model the lab is near is the calibrated one). Its noise-free data
y* = ln y(theta, e, s) are fitted by the baseline and by every candidate f exactly as
``Fitter.fit`` fits lab data (the same bounds, starts and sds). Then

    lambda_f = deviance_f(y*) - deviance_e,s(y*)

is the deviance by which f fails to imitate e (without the normalising terms of the
emulator's variance it is the noncentrality of the likelihood-ratio statistic). With noise
the difference D_f - D_e scatters about lambda_f with sd about 2 sqrt(chi2_f), chi2_f the
rival's noise-free misfit, so e beats f with probability about Phi(lambda_f / (2 sqrt(chi2_f)))
(Phi(sqrt(lambda) / 2) when lambda = chi2: 0.69 at 1, 0.84 at 4, 0.98 at 16). A baseline
lambda below ~8 (the chi^2(1) critical value, Bonferroni-corrected for eight candidates)
means that at this strength the effect is usually not even detected; a rival with p near 1/2
is confounded with it on these rows (an "ambiguous" verdict is the honest answer there); a
negative lambda means the rival is preferred even without noise, because the truth's model
pays more for the emulator's variance than its fit saves.

``rank_first_probability`` is the Monte Carlo of the same question with noise: data drawn
about the truth with the sd of its own z's denominator (data sd and the emulator's variance),
every candidate refitted, the share of draws in which the truth's effect has the least
deviance (candidates tied within ``TIE``, e.g. several fitted at strength 0 and so all the
baseline, share the draw). It is the ranking a diagnosis would achieve if the emulator were
the world: the attainable rate that the measured one should be compared with. The emulator's error is drawn
independently per row (in the regression it is shared through the coefficients), or, with the
diagnosis's ``noise_corr`` "within-run", correlated across the rows of one run as the fits take
it (``Fitter.noise``), and the
other candidates' emulated changes are taken as exact: an estimate, not a bound.
"""
from __future__ import annotations

import copy
import math

import numpy as np


def _with_lab(fit, ln_lab):
    """The same fitter on other (ln) lab values: sds, bounds, rows and censoring kept."""
    f = copy.copy(fit)
    f.lab = np.asarray(ln_lab, float)
    return f


def _knobs(fit, theta):
    return np.zeros(fit.em.J.shape[1]) if theta is None else np.asarray(theta, float)


def _truth_ln(fit, effect, s, theta=None):
    return fit.em.ln(_knobs(fit, theta), effect, s)[fit.sel]


def separability(fit, candidates, effect, s, theta=None) -> dict:
    """lambda of the baseline and of every other candidate against the truth (effect, s) at the
    knobs ``theta`` (log factors; None: the preset), with chi2 (the rival's noise-free sum of
    z^2, which sets the spread of D_rival - D_truth) and p (the chance that the truth fits
    better, ``p_beats``)."""
    th = _knobs(fit, theta)
    f = _with_lab(fit, _truth_ln(fit, effect, s, th))
    d_true = f.deviance(th, effect, s)
    rivals = {"baseline": f.fit()}
    rivals.update({c: f.fit(c) for c in candidates if c != effect})
    out = {c: {"lambda": r[3] - d_true, "chi2": r[2], "p_beats": p_beats(r[3] - d_true, r[2])}
           for c, r in rivals.items()}
    others = [c for c in out if c != "baseline"]
    closest = min(others, key=lambda c: out[c]["p_beats"]) if others else None
    return {"effect": effect, "strength": float(s), "rivals": out, "closest": closest,
            "p_beats_all": float(np.prod([out[c]["p_beats"] for c in others])) if others else None}


def p_beats(lam, chi2):
    """P(D_rival - D_truth > 0) for a noise-free difference ``lam`` whose noise part is the
    rival's misfit ``chi2``: the difference is about normal with mean lam and sd 2 sqrt(chi2)
    (Phi(sqrt(lam) / 2) when lam = chi2, i.e. no normalising terms). A negative lam (the rival
    pays less for its emulator variance than the truth's misfit saves) gives p < 1/2."""
    if chi2 <= 1e-12:
        return 0.5 if abs(lam) <= 1e-9 else float(lam > 0)
    return 0.5 * (1.0 + math.erf(lam / (2.0 * math.sqrt(chi2)) / math.sqrt(2.0)))


def table(fit, candidates, strengths, theta=None) -> list:
    """``separability`` for every candidate at every design strength, at the knobs ``theta``."""
    return [separability(fit, candidates, e, s, theta) for e in candidates for s in strengths]


def rank_first_probability(fit, candidates, effect, s, draws, seed=0, theta=None) -> dict:
    """Share of ``draws`` noisy copies of the truth (effect, s at the knobs ``theta``, None: the
    preset) in which ``effect`` fits best."""
    if draws <= 0:
        raise ValueError(f"draws must be >= 1 (got {draws})")
    rng = np.random.default_rng(seed)
    th = _knobs(fit, theta)
    y0 = _truth_ln(fit, effect, s, th)
    sd = fit.sd_total(th, effect, s)
    tops, own = {}, []
    for _ in range(draws):
        f = _with_lab(fit, y0 + fit.noise(rng, sd))
        fits = {c: f.fit(c) for c in candidates}
        dev = {c: r[3] for c, r in fits.items()}
        if effect in fits:
            own.append(fits[effect][1])
        best = min(dev.values())
        tied = [c for c, d in dev.items() if d <= best + TIE]
        for c in tied:  # candidates that all fell back to strength 0 are the same model: shared credit
            tops[c] = tops.get(c, 0.0) + 1.0 / len(tied)
    return {"effect": effect, "strength": float(s), "draws": int(draws), "seed": int(seed),
            "p_first": tops.get(effect, 0.0) / draws,
            # the truth's own effect fitted to its noisy copies: the fit's bias in the emulator's world
            "strength_fitted": None if not own else {"median": float(np.median(own)),
                                                     "quartiles": [float(q) for q in np.quantile(own, [0.25, 0.75])]},
            "top_counts": {c: round(v, 3) for c, v in sorted(tops.items(), key=lambda kv: -kv[1])}}


TIE = 1e-7  # deviances closer than this are one fit (e.g. two candidates both fitted at strength 0)

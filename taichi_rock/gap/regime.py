"""Where a hidden effect shows most: the withheld regime of a twin experiment, chosen before
any synthetic lab value is seen (issue #9: "the withheld rows being the regime where the effect
shows most").

For each candidate regime (a selector on the data columns, ``REGIMES``) the effect's own design
realisations at the preset knobs stand in for a lab without noise: their geometric mean per row
(what the emulator takes the effect to do there), with the synthetic lab's stated scatter and
number of specimens. The baseline is calibrated on the other rows exactly as ``gap diagnose``
calibrates it, and its RMS standardised residual on the regime's rows is the gap the effect
leaves there *before* any noise: ``g``. With lab noise the expected gap before is about
sqrt(g^2 + 1), and a correct model scores about 1, so the shrinkage criterion (>= 70 % down and
to <= 1.5) can only be met where g >= sqrt(1 / 0.3^2 - 1) = 3.2. The regime with the largest
``g`` is where the effect shows most. Nothing here reads a synthetic lab: only the design runs
that every diagnosis shares.
"""
from __future__ import annotations

import math

import numpy as np

from .data import DEFAULT_COV, split
from .diagnose import HALF_WIDTH, diagnose

HIGH_S3 = "test=triaxial,s3>=20MPa"
# the regimes a twin experiment may withhold: one test, or the triaxial tests' low or high confinement
REGIMES = ("test=ucs", "test=brazilian", "test=cstbd", "test=triaxial,s3<=10MPa", HIGH_S3)
MIN_CALIBRATION_ROWS = 8  # with 5 knobs: enough rows left for the baseline's chi^2 and a candidate's fit
ATTAINABLE_G = math.sqrt(1 / 0.3 ** 2 - 1)  # noise-free gap before that the shrinkage criterion needs
# a runner-up regime at >= this share of the largest gap is a near tie: a small change of the design or
# of the regression can move the split (rule 16 of docs/gap/strength_bias/rules.md: friction softening
# at 0.5 on the analytic stand-in, 2.54 / 2.42 -> 2.51 / 2.56, moved all three labs)
NEAR_TIE = 0.95


def noise_free_lab(sim, cond_rows, plan, effect, strength, specimens, rock="kirchberg") -> list:
    """Lab rows whose values are the geometric mean of the effect's design realisations at the
    preset (``effect`` None: the baseline's), with the synthetic lab's relative scatter
    (``DEFAULT_COV``) and ``specimens`` specimens each; rows no realisation measured are left out."""
    pts = [p for kind, what, p in plan.design_points(HALF_WIDTH)
           if (kind == "effect" and what == (effect, strength)) or (effect is None and kind == "noise")]
    if not pts:
        raise ValueError(f"no design runs of {effect} at strength {strength}")
    vals = sim.observe(pts, cond_rows, allow_failed=True)
    rows = []
    for r in cond_rows:
        v = np.array([x[r["id"]] for x in vals], float)
        v = v[np.isfinite(v) & (v > 0)]
        if not len(v):
            continue
        gm = float(np.exp(np.mean(np.log(v))))
        rows.append(dict(r, rock=rock, value=gm, scatter=DEFAULT_COV.get(r["observable"], 0.1) * gm,
                         source="noise-free: the design's realisations", note="", n_specimens=int(specimens)))
    return rows


def regime_gaps(sim, cond_rows, plan_kwargs, effect, strength, specimens, regimes=REGIMES, **diagnose_kwargs) -> dict:
    """{regime: noise-free gap before on its rows, or None where too few rows would be left to
    calibrate on}, for ``effect`` at ``strength`` (``plan_kwargs``: strengths, lhs_points,
    effect_seeds, effect_seed_start of the shared design)."""
    from .twins import design_plan
    rows = noise_free_lab(sim, cond_rows, design_plan(**plan_kwargs), effect, strength, specimens)
    out = {}
    for reg in regimes:
        cal, held = split([dict(r) for r in rows], reg)
        if len(cal) < MIN_CALIBRATION_ROWS:
            out[reg] = None
            continue
        res = diagnose(sim, cal, held, verify_seeds=0, truth=(effect, strength), identify=False,
                       progress=lambda m: None, **plan_kwargs, **diagnose_kwargs)
        out[reg] = float(res["gap_before"]["withheld"])
    return out


def shows_most(gaps: dict) -> str:
    """The regime of the largest noise-free gap (ties: the earlier in ``REGIMES``)."""
    ok = {k: v for k, v in gaps.items() if v is not None}
    return max(ok, key=lambda k: (ok[k], -list(gaps).index(k)))


def runner_up_share(gaps: dict):
    """The second-largest noise-free gap over the largest (None with fewer than two regimes or a
    largest gap of zero): at ``NEAR_TIE`` or more the split ``shows_most`` picks is a near tie."""
    ok = sorted((v for v in gaps.values() if v is not None), reverse=True)
    return ok[1] / ok[0] if len(ok) >= 2 and ok[0] > 0 else None

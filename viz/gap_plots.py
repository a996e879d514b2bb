"""Plots of the gap diagnosis: residual map and before/after on the withheld rows."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .plots import _save  # noqa: E402


def residual_map(res: dict, png) -> str:
    """Standardised residuals per row: preset, calibrated baseline, after the chosen effect;
    calibration rows left of the dashed line, withheld rows right of it."""
    cal, wh = res["residuals"]["calibration"], res["residuals"]["withheld"]
    ids = list(cal) + list(wh)
    x = np.arange(len(ids))
    fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(ids) + 2), 4.2), dpi=150)
    base = [cal[i]["baseline"] for i in cal] + [wh[i]["baseline"] for i in wh]
    after = [cal[i]["after"] for i in cal] + [wh[i]["after"] for i in wh]
    ax.bar(x - 0.2, base, 0.4, color="tab:red", label="baseline (calibrated, effects off)")
    ax.bar(x + 0.2, after, 0.4, color="tab:blue",
           label=f"with {res['gap_after']['effect']} (refitted on calibration rows)")
    ax.axhspan(-1, 1, color="0.9", zorder=-1, label="noise floor (|z| < 1)")
    ax.axvline(len(cal) - 0.5, color="k", ls="--", lw=0.8)
    ax.text(len(cal) - 0.4, ax.get_ylim()[1] * 0.9, "withheld ->", fontsize=7)
    ax.set_xticks(x)
    ax.set_xticklabels(ids, rotation=70, ha="right", fontsize=6)
    ax.set_ylabel("standardised residual z = (ln sim - ln lab) / sd")
    ax.set_title(f"verdict: {res['verdict']}", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, png)


def candidate_scores(res: dict, png) -> str:
    """Delta AIC vs the baseline (calibration rows) and the withheld gap, every candidate."""
    rk = res["ranking"]
    names = [r["effect"] for r in rk]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4), dpi=150)
    ax[0].barh(names, [r["delta_aic_vs_baseline"] for r in rk], color="tab:gray")
    ax[0].axvline(-2, color="k", ls=":", lw=0.8)
    ax[0].set_xlabel("Delta AIC vs baseline (calibration rows; < -2: better)")
    ax[0].invert_yaxis()
    ax[1].barh(names, [r["withheld_gap"] for r in rk], color="tab:green")
    ax[1].axvline(res["gap_before"]["withheld"], color="tab:red", ls="--", lw=1, label="baseline")
    ax[1].axvline(1.0, color="k", ls=":", lw=0.8, label="noise floor")
    ax[1].set_xlabel("withheld gap (RMS z), emulated")
    ax[1].invert_yaxis()
    ax[1].legend(fontsize=7)
    return _save(fig, png)

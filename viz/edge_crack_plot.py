"""One-edged crack lifetimes, DEM against theory (thesis Fig. 4.20), from the rows of
``scenarios.edge_crack_series`` (dicts or its CSV).

Three panels, lifetimes on log axes: (a) against the initial crack length at 2 MPa
(Table 4.2), (b) against the tensile stress at a_m0 = 2.5 mm (Table 4.3), (c) simulated
against exact theory for both series with the 1:1 line. Theory is drawn twice: the thesis's
piecewise scheme (0.1 mm segments, = the tables) and the exact quadrature. A run whose
specimen already broke while the load was applied (lifetime 0) cannot sit on a log axis: it
is drawn as an open downward triangle on the lower edge. Censored runs (time limit reached)
are upward triangles (lower bounds).
"""
from __future__ import annotations

import csv
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_table(path) -> list[dict]:
    """Rows of ``edge_crack_series.csv`` with numbers and booleans converted."""
    rows = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            d = {}
            for k, v in r.items():
                if v in ("True", "False"):
                    d[k] = v == "True"
                else:
                    try:
                        d[k] = float(v)
                    except ValueError:
                        d[k] = v
            rows.append(d)
    return rows


def _sim_points(ax, x, rows, floor):
    t = np.array([r["sim_lifetime_s"] for r in rows], float)
    cen = np.array([bool(r.get("censored")) for r in rows])
    zero = t <= 0
    ok = ~zero & ~cen
    ax.plot(x[ok], t[ok], "ko", ms=5, label="DEM (this code)")
    if cen.any():
        ax.plot(x[cen], t[cen], "k^", mfc="none", ms=6, label="DEM, censored (lower bound)")
    if zero.any():
        ax.plot(x[zero], np.full(zero.sum(), floor), "kv", mfc="none", ms=7, clip_on=False,
                label="DEM failed while loading (t = 0)")


def _panel(ax, rows, key, scale, xlabel, title, thesis_dem=None):
    rows = sorted(rows, key=lambda r: r[key])
    x = np.array([r[key] for r in rows], float) * scale
    pw = np.array([r["theory_lifetime_s_piecewise"] for r in rows], float)
    ex = np.array([r["theory_lifetime_s_exact"] for r in rows], float)
    sim = np.array([r["sim_lifetime_s"] for r in rows], float)
    pos = np.concatenate([pw[pw > 0], ex[ex > 0], sim[sim > 0]])
    floor = 10 ** np.floor(np.log10(pos.min()) - 0.5) if len(pos) else 1e-3
    ax.semilogy(x, pw, "b-", lw=1.2, label="theory, piecewise 0.1 mm (Tables 4.2/4.3)")
    ax.semilogy(x, ex, "g--", lw=1.2, label="theory, exact quadrature")
    _sim_points(ax, x, rows, floor)
    if thesis_dem:
        xd = np.array([d[key] for d in thesis_dem], float) * scale
        ax.plot(xd, [d["lifetime_s"] for d in thesis_dem], "rs", mfc="none", ms=7,
                label="thesis UDEC (Fig. 4.21, a_i0 = 0.27 mm)")
    ax.set_ylim(bottom=floor)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("lifetime (s)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="major", alpha=0.3)


def edge_crack_series(rows, png, thesis_dem=None) -> str:
    """Draw the series (list of row dicts, or the path of the series CSV) into ``png``;
    ``thesis_dem``: optional thesis UDEC points (dicts with a0_m, stress_pa, lifetime_s)."""
    if isinstance(rows, (str, pathlib.Path)):
        rows = read_table(rows)
    a_rows = [r for r in rows if r["series"] == "table_4.2"]
    s_rows = [r for r in rows if r["series"] == "table_4.3"]
    fig, ax = plt.subplots(1, 3, figsize=(13.5, 4.2), dpi=150)
    dem_a = [d for d in thesis_dem or [] if abs(d["stress_pa"] - 2e6) < 1]
    dem_s = [d for d in thesis_dem or [] if abs(d["a0_m"] - 2.5e-3) < 1e-9]
    if a_rows:
        _panel(ax[0], a_rows, "a0_m", 1e3, "initial crack length a_m0 (mm)", "(a) stress 2 MPa (Table 4.2)",
               dem_a)
    if s_rows:
        _panel(ax[1], s_rows, "stress_pa", 1e-6, "tensile stress (MPa)", "(b) a_m0 = 2.5 mm (Table 4.3)", dem_s)
    ax[0].legend(fontsize=6.5, loc="lower left")
    if any(r["sim_lifetime_s"] <= 0 for r in s_rows):
        ax[1].legend(fontsize=6.5, loc="upper right")
    # (c) parity: simulated against exact theory
    c = ax[2]
    for series, style, name in ((a_rows, "o", "Table 4.2 (a_m0 series)"), (s_rows, "s", "Table 4.3 (load series)")):
        ex = np.array([r["theory_lifetime_s_exact"] for r in series], float)
        sim = np.array([r["sim_lifetime_s"] for r in series], float)
        ok = (ex > 0) & (sim > 0)
        c.loglog(ex[ok], sim[ok], style, mfc="none", ms=6, label=name)
    allx = [r["theory_lifetime_s_exact"] for r in rows if r["theory_lifetime_s_exact"] > 0]
    if allx:
        lo, hi = min(allx) / 10, max(allx) * 10
        g = np.array([lo, hi])
        c.loglog(g, g, "k-", lw=0.8, label="sim = theory")
        c.loglog(g, 2 * g, "k:", lw=0.6, label="factor 2")
        c.loglog(g, g / 2, "k:", lw=0.6)
        c.set_xlim(lo, hi)
        c.set_ylim(lo, hi)
    n_zero = sum(1 for r in rows if r["sim_lifetime_s"] <= 0)
    c.set_xlabel("theory lifetime, exact quadrature (s)")
    c.set_ylabel("DEM lifetime (s)")
    c.set_title("(c) DEM vs theory" + (f" ({n_zero} point(s) with t = 0 not drawn)" if n_zero else ""),
                fontsize=9)
    c.grid(True, which="major", alpha=0.3)
    c.legend(fontsize=7, loc="upper left")
    from viz.plots import _save
    return _save(fig, png)

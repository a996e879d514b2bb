"""Tunnel (thesis Sec. 5.3) for k0 = 0, 0.25, 0.75, 1.0 over several seeds: lifetimes under the
held boundary stresses, the crack pattern statistics, and pictures. Regenerate with

    python -m scenarios.tunnel_series --seeds 12 --srm-seeds 12 --out results/tunnel --doc docs/tunnel.md

1. ``tunnel`` at ``--resolution`` (default coarse) for every k0 and seed, through the Dask
   sweep layer (finished runs in OUT are reused), time limit ``--t-max``.
2. ``tunnel --set mode=strength`` (the time-independent test: s0 raised until collapse) for
   every k0 and ``--strength-seeds`` seeds, and ``tunnel --srm`` (strength reduction at the held
   s0: a factor of safety and the crack pattern at failure) for ``--srm-seeds`` seeds.
3. docs/tunnel.md: lifetimes per k0 and seed (censored runs as lower bounds), whether they rise
   with k0, the crack-orientation statistic (failed length within 30 deg of vertical, tension /
   shear split), the Kirsch check of the elastic stage, a lifetime-vs-k0 plot and crack
   pictures for k0 = 0 and 1.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import shutil

import numpy as np

from taichi_rock import io
from taichi_rock.sweep import RunSpec, run_sweep

from .base import series_options
from .tunnel import Tunnel

K0 = (0.0, 0.25, 0.75, 1.0)


def parse_k0(text) -> tuple:
    """The k0 values of ``--k0`` ('0.75,1'): at least two in [0, 1]. The thesis's are 0, 0.25,
    0.75, 1 (``K0``); others resolve the curve between them."""
    from taichi_rock.params import ParameterError
    try:
        k0s = tuple(sorted({float(x) for x in str(text).split(",") if x.strip()}))
    except ValueError:
        raise ParameterError(f"--k0 {text!r}: give a comma list of numbers in [0, 1], e.g. 0.75,1") from None
    if len(k0s) < 2 or not all(0.0 <= k <= 1.0 for k in k0s):
        raise ParameterError(f"--k0 {text!r}: give at least two values in [0, 1] (the thesis's: 0, 0.25, 0.75, 1)")
    return k0s


def figure_tag(k0s, resolution="coarse", sets=()) -> str:
    """Suffix of the figure names of a k0 subset, a resolution other than ``coarse`` or ``--set``
    options ('_075_1' for 0.75, 1 at coarse; '_thesis_075_1' at thesis; '_thesis' for all four at
    thesis; '_boundary_kirsch_075_1' with --set boundary=kirsch): such a page leaves the figures of
    the coarse full series (``docs/tunnel.md``) and of other variants alone. Empty for that series."""
    k0 = "" if tuple(k0s) == K0 else "_" + "_".join(f"{k:g}".replace(".", "") for k in k0s)
    return resolution_tag(resolution) + options_tag(sets) + k0


def options_tag(sets) -> str:
    """Figure-name suffix of ``--set`` items ('NAME=VALUE' strings): '_boundary_kirsch'."""
    return "".join("_" + str(it).replace("=", "_").replace(".", "") for it in sets)


def resolution_tag(resolution) -> str:
    """Figure-name suffix of a resolution other than ``coarse`` ('_thesis', '_15' for 1.5 m)."""
    return "" if str(resolution) == "coarse" else "_" + str(resolution).replace(".", "")


def geometric_mean(values):
    v = np.asarray(values, float)
    return float(np.exp(np.log(v).mean()))


def compare(a, b):
    """Order of two lifetimes (t, censored) of the same seed at a lower and a higher k0:
    'rises', 'falls' or 'unresolved'. A censored lifetime is a lower bound."""
    (ta, ca), (tb, cb) = a, b
    if tb > ta and not ca:
        return "rises"
    if tb < ta and not cb:
        return "falls"
    if tb == ta and not (ca or cb):
        return "falls"  # equal is not a rise
    return "unresolved"


def sign_test_p(rises, falls):
    """One-sided sign test: the chance of at least ``rises`` rises among rises + falls seeds if
    a rise and a fall were equally likely (1 when no seed is resolved)."""
    n = rises + falls
    if n == 0:
        return 1.0
    from scipy.stats import binomtest
    return float(binomtest(rises, n, 0.5, alternative="greater").pvalue)


def lifetime_of(run):
    """(lifetime, censored) of a ``lifetime`` run."""
    return run["lifetime_s"], bool(run["censored"])


def factor_of_safety_of(run):
    """(factor of safety, censored) of an ``srm`` run; collapsed on loading counts as 0."""
    if run.get("failed_on_loading"):
        return 0.0, False
    return run["factor_of_safety"], bool(run["fos_censored"])


def rises_with_k0(table, alpha=0.05, value=lifetime_of):
    """Per pair of consecutive k0 values, how many seeds rise / fall / are unresolved (both
    censored) in ``value(run)`` (a (number, censored) pair; default the lifetime), the one-sided
    sign tests of the rises (``sign_test_p``) and of the falls (``fall_p``), and the pair's
    ``order``: 'rises' or 'falls' where that test gives p < ``alpha``, else 'tie'. Verdict:
    'holds' if every pair rises and none has unresolved seeds; 'does not hold' if some pair
    falls; else 'not resolved' (some pair is a tie or has censored seeds)."""
    ks = sorted(table)
    pairs = []
    for lo, hi in zip(ks, ks[1:]):
        res = [compare(value(a), value(b)) for a, b in zip(table[lo], table[hi])]
        c = {k: res.count(k) for k in ("rises", "falls", "unresolved")}
        p_rise, p_fall = sign_test_p(c["rises"], c["falls"]), sign_test_p(c["falls"], c["rises"])
        order = "rises" if p_rise < alpha else "falls" if p_fall < alpha else "tie"
        pairs.append({"k0": (lo, hi), **c, "sign_test_p": p_rise, "fall_p": p_fall, "order": order})
    if any(p["order"] == "falls" for p in pairs):
        verdict = "does not hold"
    elif all(p["order"] == "rises" and not p["unresolved"] for p in pairs):
        verdict = "holds"
    else:
        verdict = "not resolved"
    return verdict, pairs


def _mean(values):
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def _f(v, fmt=".2f"):
    return "-" if v is None else format(v, fmt)


def _pattern_cells(rows):
    """Table cells shared by both tables: failed counts per seed, then the seed means of the
    failed length within 30 deg of vertical and of the tension share."""
    fc = ", ".join(f"{r['failed_contacts']['tension']}/{r['failed_contacts']['shear']}" for r in rows)
    ov = [r["orientation"] for r in rows]
    return (fc, _f(_mean([o["fraction_within_30deg_of_vertical"] for o in ov])),
            _f(_mean([o["tension_length_fraction"] for o in ov])))


def _near_wall_cells(rows):
    """Seed means of the failed length within one radius of the wall, and of where it lies round
    the opening ('sidewalls / crown and invert')."""
    ov = [r["orientation"] for r in rows]
    m = lambda k: _f(_mean([o.get(k) for o in ov]))  # noqa: E731
    return m("near_wall_length_fraction"), f"{m('near_wall_sidewall_fraction')} / {m('near_wall_crown_fraction')}"


def plot_vs_k0(table, png, value=lifetime_of, ylabel="lifetime (s)", log=True):
    """Per seed ``value(run)`` vs k0 (censored runs as open triangles, lower bounds) and the
    mean over seeds (geometric for a log axis)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from viz.plots import _save
    fig, ax = plt.subplots(figsize=(4.8, 3.6), dpi=150)
    floor = 1e-12 if log else -np.inf
    for k0, rows in sorted(table.items()):
        for r in rows:
            v, c = value(r)
            ax.plot([k0], [max(v, floor)], "k^" if c else "ko", mfc="none" if c else "k", ms=5)
    ks = sorted(table)
    vals = [[max(value(r)[0], floor) for r in table[k]] for k in ks]
    mean = geometric_mean if log else (lambda v: float(np.mean(v)))
    ax.plot(ks, [mean(v) for v in vals], "C0-",
            label=f"{'geometric ' if log else ''}mean over seeds (censored at their bound)")
    if log:
        ax.set_yscale("log")
    ax.plot([], [], "ko", label="one seed")
    ax.plot([], [], "k^", mfc="none", label="censored (lower bound)")
    ax.set_xlabel("k0 = horizontal / vertical boundary stress")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    return _save(fig, png)


def decisive_wait(curves) -> dict:
    """When a creep lifetime is decided: the longest wait between two creep steps (the error-
    controlled scheme steps from one contact failure to the next), its share of the lifetime, the
    failed contacts when it begins and at the end, and the time of the first creep failure."""
    t = np.asarray(curves["time_s"], float)
    nf = np.asarray(curves["failed_tension"], float) + np.asarray(curves["failed_shear"], float)
    if len(t) < 2 or t[-1] <= 0:
        return {"share": float("nan"), "failed_before": float("nan"), "failed_end": float(nf[-1]),
                "first_failure_s": float("nan")}
    gaps = np.diff(t)
    i = int(np.argmax(gaps))
    return {"share": float(gaps[i] / t[-1]), "failed_before": float(nf[i]), "failed_end": float(nf[-1]),
            "first_failure_s": float(t[1])}


def decisive_wait_section(table, out) -> list[str]:
    """Table: per k0, medians over the seeds of ``decisive_wait``, and the rank correlation of the
    lifetime with the first failure's time (an elastic-stage, weakest-contact reading of the
    lifetime would make it high)."""
    from scipy import stats
    L = ["## When the lifetime is decided (creep runs, from `curves.csv`)\n",
         "| k0 | longest wait between two creep failures: share of the lifetime (median) | failed contacts when it "
         "begins / at collapse (medians) | Spearman of log lifetime with log time of the first failure |",
         "|---|---|---|---|"]
    for k0, rows in sorted(table.items()):
        w = [decisive_wait(io.read_curves(pathlib.Path(out) / r["run"] / "curves.csv")) for r in rows]
        life = [math.log(max(r["lifetime_s"], 1e-12)) for r in rows]
        first = [math.log(x["first_failure_s"]) if x["first_failure_s"] > 0 else float("nan") for x in w]
        ok = [(a, b) for a, b in zip(life, first) if math.isfinite(b)]
        rho = stats.spearmanr(*zip(*ok))[0] if len(ok) >= 3 else float("nan")
        L.append(f"| {k0:g} | {np.nanmedian([x['share'] for x in w]):.2f} | "
                 f"{np.nanmedian([x['failed_before'] for x in w]):.0f} / {np.nanmedian([x['failed_end'] for x in w]):.0f} "
                 f"| {rho:+.2f} |")
    L.append("")
    return L


def _pairs_text(pairs):
    return "; ".join(f"k0 {p['k0'][0]:g} -> {p['k0'][1]:g}: **{p['order']}**, {p['rises']} rise, {p['falls']} "
                     f"fall, {p['unresolved']} unresolved (one-sided sign test of the rises p = "
                     f"{p['sign_test_p']:.2g}, of the falls p = {p['fall_p']:.2g})" for p in pairs)


def srm_section(srm) -> list[str]:
    """Lines of the strength-reduction table: factor of safety per k0 and seed, its order with
    k0, and the crack pattern at the smallest failed factor."""
    verdict, pairs = rises_with_k0(srm, value=factor_of_safety_of)
    L = ["## Time-independent test at the held stresses (mode `srm`)\n",
         "Strength reduction as for the arch (thesis Sec. 5.2.2): the tunnel loaded to s0, k0 s0 and "
         "equilibrated, then J_T, J_C and tan(phi) of every contact divided by a trial factor F until the "
         "opening collapses by the creep runs' criterion (`scenarios/tunnel.py`, `run_srm`); bisection to "
         f"{next(iter(srm.values()))[0]['srm_tolerance']:g}. Creep lowers the same strengths, contact by "
         "contact where they are loaded; strength reduction lowers them everywhere at once. The crack "
         "pattern is the one at the smallest failed F.\n",
         f"Factor of safety rises with k0: **{verdict}**. Seed by seed: {_pairs_text(pairs)}.\n",
         "| k0 | factor of safety per seed | mean | failed contacts at the smallest failed F (tension / shear) | "
         "failed length within 30 deg of vertical | tension share of failed length | share of failed length "
         "within one radius of the wall (sidewalls / crown and invert) | wall time (s) |",
         "|---|---|---|---|---|---|---|---|"]
    for k0, rows in sorted(srm.items()):
        fos = [factor_of_safety_of(r) for r in rows]
        cells = ", ".join("< 1" if r.get("failed_on_loading") else (f"> {f:.3g}" if c else f"{f:.3g}")
                          for r, (f, c) in zip(rows, fos))
        fc, vert, tens = _pattern_cells([r for r in rows if r.get("orientation")] or rows)
        near, where = _near_wall_cells([r for r in rows if r.get("orientation")] or rows)
        L.append(f"| {k0:g} | {cells} | {np.mean([f for f, _ in fos]):.2f} | {fc} | {vert} | {tens} | "
                 f"{near} ({where}) | {sum(r['wall_time_s'] for r in rows):.0f} |")
    L.append("")
    return L


def lifetime_section(table) -> list[str]:
    """Lines of the creep-lifetime table: lifetime per k0 and seed, its order with k0 (sign tests
    over the seeds), the crack pattern statistics and the Kirsch check."""
    verdict, pairs = rises_with_k0(table)
    L = []
    L.append("## Lifetime vs k0 (mode `lifetime`)\n")
    L.append("Thesis (Sec. 5.3.2): \"the elapsed time for collapse or failure of the tunnel increases with "
             f"increasing lateral stress\" (no values printed). Here: **{verdict}** (a pair rises or falls where its "
             "one-sided sign test over the seeds gives p < 0.05, else it is a tie). Seed by seed (a censored "
             "lifetime is a lower bound, so two censored runs are not ordered): " + _pairs_text(pairs) +
             ". Geometric means over the seeds (censored runs at their bound): " +
             ", ".join(f"k0 {k:g}: {geometric_mean([max(r['lifetime_s'], 1e-12) for r in rows]):.3g} s"
                       for k, rows in sorted(table.items())) + ".\n")
    L.append("| k0 | lifetime per seed (s) | creep steps | failed contacts at the end (tension / shear) | "
             "failed length within 30 deg of vertical | tension share of failed length | share of failed length "
             "within one radius of the wall (of that: sidewalls / crown and invert, 1/3 each if uniform) | "
             "Kirsch ratio sidewall / crown (seed means) | wall time (s) |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for k0, rows in sorted(table.items()):
        life = ", ".join(f"> {r['lifetime_s']:.3g}" if r["censored"] else f"{r['lifetime_s']:.3g}" for r in rows)
        fc, vert, tens = _pattern_cells(rows)
        near, where = _near_wall_cells(rows)
        wall = f"{near} ({where})"
        L.append(f"| {k0:g} | {life} | {', '.join(str(r['creep_steps']) for r in rows)} | {fc} | {vert} | {tens} | "
                 f"{wall} | {_f(_mean([r['kirsch_sidewall_ratio'] for r in rows]), '.3f')} / "
                 f"{_f(_mean([r.get('kirsch_crown_ratio') for r in rows]), '.3f')} | "
                 f"{sum(r['wall_time_s'] for r in rows):.0f} |")
    L.append("")
    return L


def safety_predicts_lifetime_section(table, srm) -> list[str]:
    """Spearman rank correlation over the seeds of the factor of safety with log(lifetime), per k0
    and over all (k0, seed) pairs: whether a strength-reduction run ranks grain structures as
    the creep runs do."""
    from scipy import stats
    L = ["## Does the factor of safety rank the lifetimes?\n",
         "Spearman rank correlation of the factor of safety (`srm`) with log(lifetime) (`lifetime`) over the "
         "seeds that have both (censored values at their bound).\n",
         "| k0 | seeds | Spearman rho | p |", "|---|---|---|---|"]
    pooled = []
    for k0 in sorted(set(table) & set(srm)):
        pairs = [(factor_of_safety_of(f)[0], math.log(max(t["lifetime_s"], 1e-12)))
                 for t, f in zip(table[k0], srm[k0])]
        pooled += pairs
        rho, pv = stats.spearmanr(*zip(*pairs)) if len(pairs) >= 3 else (float("nan"), float("nan"))
        L.append(f"| {k0:g} | {len(pairs)} | {rho:+.2f} | {pv:.2g} |")
    if len(set(table) & set(srm)) > 1:
        rho, pv = stats.spearmanr(*zip(*pooled))
        L.append(f"| all | {len(pooled)} | {rho:+.2f} | {pv:.2g} |")
    L.append("")
    return L


def stiffness_note(run) -> str:
    """How the run's contact stiffness was set in the graded ring round the opening."""
    opts = run.get("options", {})
    if opts.get("graded_stiffness", False):
        if opts.get("stiffness_grading", "size-function") == "joint-density":
            return ("contact stiffnesses x the grain-boundary density measured on the tessellation over that of "
                    "uniform grains of edge d1 in the graded ring (`graded_stiffness`, the default since session 27; "
                    "`stiffness_grading=joint-density`, the default since session 37)")
        return ("contact stiffnesses x d1 / h in the graded ring, h the grain edge asked for (`graded_stiffness`, "
                "the default since session 27; `stiffness_grading=size-function`, sessions 27-36: the wall ring "
                "comes out stiffer than the rock, `--set stiffness_grading=size-function` reproduces it)")
    return ("one contact stiffness throughout (`graded_stiffness` off, or a run made before session 27; the fine "
            "wall ring is softer than the rock: `--set graded_stiffness=false` reproduces it)")


def boundary_note(run) -> str:
    """How the plate's sides were loaded, where not by the thesis's uniform pressures."""
    if run.get("options", {}).get("boundary", "uniform") == "kirsch":
        return (" as the far field of Kirsch's infinite plate: the four sides carry the tractions of Kirsch's "
                "field, normal and shear (`--set boundary=kirsch`; the thesis loads them by uniform pressures)")
    return ""


def write_doc(doc, table, strength, pictures, a, srm=None, notes=None):
    """The series page: lifetimes, the decisive waits, strength reduction and the time-independent
    test, the pictures, then ``notes`` (default the hand-written ``NOTES`` of the full series)."""
    srm = srm or {}
    runs = ([r for rows in table.values() for r in rows] + [r for rows in strength.values() for r in rows] +
            [r for rows in srm.values() for r in rows])
    n = len(next(iter(table.values())))
    L = ["# Tunnel under constant stress: lifetime and crack pattern vs k0 (thesis Section 5.3)\n"]
    k0_arg = "" if tuple(sorted(table)) == K0 else f" --k0 {','.join(f'{k:g}' for k in sorted(table))}"
    sets = "".join(f" --set {it}" for it in getattr(a, "set", []) or [])
    L.append(f"Regenerate with `python -m scenarios.tunnel_series{k0_arg} --resolution {a.resolution} --seeds {a.seeds} "
             f"--t-max {a.t_max:g} --strength-seeds {a.strength_seeds} --srm-seeds {a.srm_seeds}{sets} --out {a.out} "
             f"--doc {a.doc}` ({len(runs)} runs; their own wall times add up to "
             f"{sum(r['wall_time_s'] for r in runs):.0f} s on this 2-core machine, two Dask workers at once and "
             "other jobs beside them: upper bounds; finished runs in the output folder are reused). Scenario "
             "`tunnel` (`scenarios/tunnel.py`; its docstring states the geometry, the Kirsch check and the "
             "collapse criteria).\n")
    r0 = table[min(table)][0]
    L.append(f"Model: Kirchberg II granite (Tables 3.15, 3.16), square plate {r0['width_m'] * 1e3:g} mm with a "
             f"{r0['hole_diameter_m'] * 1e3:g} mm opening, s0 = {r0['s0_pa'] / 1e6:g} MPa vertical and k0 s0 "
             f"horizontal held constant{boundary_note(r0)}, Hillig-Charles set {r0['law_set']} (Table 4.6), resolution "
             f"`{a.resolution}` ({r0['n_grains']} grains for seed 0 at k0 = {min(table):g}, grain edge "
             f"{r0['wall_grain_edge_m'] * 1e3:g} mm at the wall), {stiffness_note(r0)}, time limit {a.t_max:g} s. "
             f"Seeds 0..{n - 1} (the same seed is the same grain structure at every k0).\n")
    L += lifetime_section(table)
    L += decisive_wait_section(table, a.out)
    if srm:
        L += srm_section(srm)
        L += safety_predicts_lifetime_section(table, srm)
    if strength:
        L.append("## Time-independent test (mode `strength`)\n")
        L.append("The boundary stresses rise with k0 fixed until the opening collapses (the thesis compares its "
                 "creep patterns with such time-independent ones, Fig. 5.6 right, after Zhu et al. 2005).\n")
        L.append("| k0 | collapse s0 per seed (MPa) | failed contacts (tension / shear) | failed length within 30 deg "
                 "of vertical | tension share | failed length near the wall at the sidewalls / crown (within 30 deg) "
                 "| wall time (s) |")
        L.append("|---|---|---|---|---|---|---|")
        for k0, rows in sorted(strength.items()):
            st = ", ".join(f"> {r['strength_bracket_pa'][0] / 1e6:.4g}" if r["strength_censored"] else
                           f"{r['failure_stress_pa'] / 1e6:.4g}" for r in rows)
            fc, vert, tens = _pattern_cells(rows)
            L.append(f"| {k0:g} | {st} | {fc} | {vert} | {tens} | {_near_wall_cells(rows)[1]} | "
                     f"{sum(r['wall_time_s'] for r in rows):.0f} |")
        L.append("")
    L.append("Orientation statistic (`taichi_rock.analysis.failure_modes.orientation_histogram` about the "
             "vertical axis, weighted by failed sub-contact length, means over seeds): a pattern dominated by "
             "two vertical tensile fractures from crown and invert (the thesis's k0 = 0) has most failed length "
             "within 30 deg of vertical and mostly in tension; shear cracks around the opening (the thesis's "
             "k0 = 1) would spread over all orientations with a larger shear share. Random orientations give "
             "about 1/3 within 30 deg.\n")
    L.append("## Pictures\n")
    for title, p in pictures:
        L.append(f"![{title}]({p})\n")
    L.append(NOTES if notes is None else notes)
    doc = pathlib.Path(doc)
    doc.parent.mkdir(parents=True, exist_ok=True)
    io.atomic_write_text(doc, "\n".join(L) + "\n")
    return doc


SUBSET_NOTES = """## Notes

A subset of the series' k0 values (`--k0`), a resolution other than `coarse` or other options
(`--set`), run to resolve one pair's order with more seeds, a finer mesh or another model; the
coarse full series, its pictures and its discussion are in `docs/tunnel.md`.
"""

NOTES = """## What the lifetimes mean

- **From 0.75 to 1 the lifetime falls: resolved on 48 seeds (session 39,
  [tunnel_075_1_s48.md](tunnel_075_1_s48.md)).** The same model and options, seeds 0-47 (0-11
  are this page's runs): 34 of 48 fall (one-sided sign test p = 0.0028; Wilcoxon on log
  lifetime p = 0.00086), geometric means 1.9e25 -> 6.1e24 s, a factor of 3.1 (mean change of
  log10 lifetime -0.49 +- 0.14). Blocks of 12 seeds fall in 9, 7, 8 and 10, so this page's tie
  is twelve seeds' chance. **The thesis's rise from 0.75 to 1 is contradicted by this model.**
  Between the thesis's values (rerun with the creep fix, [tunnel_k0_fine.md](tunnel_k0_fine.md),
  12 seeds): geometric means 1.7e25, 4.2e25, 2.7e25, 1.7e25, 1.3e25, 9.2e24 s at k0 = 0.5, 0.65,
  0.75, 0.85, 0.95, 1; 0.5 -> 0.65 rises (10 of 12, p = 0.019), every later step is a tie; the
  one-step fall 0.75 -> 0.85 (11 of 12) measured before the fix has gone with it. So above 0.65
  the lifetime declines slowly, by a factor of about 3 per 0.25 of k0: in HC-1 terms (rate
  proportional to exp(beta_2s |tau|), beta_2s = 4e-7 / Pa) 2.8 MPa more shear stress on the
  deciding contacts, while Kirsch's largest wall stress falls from 2.25 s0 to 2 s0 and the
  length of wall that carries it grows to the whole circumference. At the start of creep k0 = 1
  has more intact contacts above 50 MPa of shear than 0.75 in 48 of 48 seeds (medians 31 and
  21), most of them 2-3.5 radii from the centre, in the body of the plate: the higher mean stress
  raises the grain-scale shear stresses, and HC-1's shear rate answers to |tau| alone
  (`docs/tunnel_shear_probe.py`; it does not rank single seeds' changes, Spearman +0.12).
- **Since session 38 the creep step control schedules every sheared contact
  (`taichi_rock/creep.py`'s docstring).** Hillig-Charles lowers J_C with no floor at zero (Eq.
  4.9), so a compressed contact whose friction alone exceeds its shear stress fails too, once J_C
  has fallen far enough. The step control used to leave such contacts out while its failure test
  failed them, at the end of the next other contact's step: too late. The 48 creep runs are rerun
  (strength reduction and the time-independent test have no creep: their figures are the same to
  the printed digits). What changed:
  - **Lifetimes.** Geometric means 2.0e5, 3.5e22, 2.7e25 and 9.2e24 s for k0 = 0, 0.25, 0.75, 1
    (before: 1.3e5, 8.2e22, 2.0e26, 5.1e25 s). The rises from 0 to 0.25 and from 0.25 to 0.75 stay
    12 of 12; **from 0.75 to 1 it is a tie again**, 9 of 12 fall (p = 0.073; before the fix 10 of
    12, p = 0.019).
  - **The long decisive waits were the step control's.** The longest wait between two creep
    failures was a median 0.32-0.46 of the lifetime at k0 >= 0.25 and is now 0.07-0.09: contacts
    that should have failed during it had waited for its end.
  - **Creep steps** rose from 73-394 to 167-596 per run at k0 >= 0.25.
  - **Patterns, unchanged.** Tension share of the failed length 0.63 at k0 = 0 and 0.22 at
    k0 = 1 (before 0.63, 0.19); within 30 deg of vertical 0.58 and 0.34 (before 0.58, 0.34).
  - Strength reduction still ranks the lifetimes: Spearman +0.92 over the 48 pairs.
  - The k0 = 1, seed 0 run lives 7.0e26 s (before 1.1e29 s).
  The bullet after next and the older bullets were measured before this fix.
- **Kirsch's far field does not change the order (session 38, with the creep fix above,
  [tunnel_kirsch_075_1.md](tunnel_kirsch_075_1.md)).** With the plate's sides loaded by the
  tractions of Kirsch's infinite plate instead of uniform pressures (`--set boundary=kirsch`), the
  elastic stage reads Kirsch (model / Kirsch 1.016 / 1.002 at k0 = 0.75, 1.014 / 1.012 at k0 = 1,
  12 seeds), and from 0.75 to 1 the lifetime is a tie as here, 9 of 12 seeds fall (p = 0.073;
  geometric means 5.2e25 -> 1.6e25 s; before the fix 11 of 12 fell); strength reduction 5.56 ->
  5.31, 9 of 12 fall (p = 0.073). So the finite plate's boundary loads and stress concentrations
  are not what hides the thesis's rise.
- **Between the thesis's k0 values (session 38, before the creep fix above; that page is rerun
  with the fix, first bullet).** At
  k0 = 0.5, 0.65, 0.75, 0.85, 0.95 and 1 (12 seeds each) the geometric-mean lifetimes are 6.9e25,
  1.4e26, 2.0e26, 6.8e25, 8.2e25 and 5.1e25 s: above 0.5 a plateau within a factor of 4 (in
  Hillig-Charles HC-1 terms about 3.5 MPa of shear stress on the deciding contacts), with its
  maximum at 0.75 (0.65 -> 0.75 rises in 10 of 12 seeds, p = 0.019) and the fall just above it
  (0.75 -> 0.85: 11 of 12 fall, p = 0.0032; 0.85 -> 0.95 -> 1 ties). The fall is not a property of
  the all-round stress of k0 = 1.
- **Since session 37 the graded ring's contact stiffness follows the grains that were made
  (`stiffness_grading=joint-density`).** Sessions 27-36 scaled kn, ks by d1 / h, h the grain edge
  the grading asked for; the density-weighted Lloyd relaxation does not deliver that grading (at
  `coarse` the cells next to the wall come out larger than asked, those further out smaller), so
  the wall ring was stiffer than its grains needed. The scale is now the grain-boundary length per
  unit area measured on the tessellation over that of uniform grains of edge d1
  (`taichi_rock/geometry/grading.py`). In Kirchberg II, whose contacts are 44 x stiffer than its
  grains at `coarse` (kn x 4 mm against E), the wall stresses moved by 0.2-0.9 %
  ([tunnel_elastic.md](tunnel_elastic.md)); in Coconino sandstone, whose contacts are only 2.1 x
  stiffer, the wall read 1.08-1.12 x the finite plate
  and now 1.00-1.03, as uniform grains do ([tunnel_elastic_coconino.md](tunnel_elastic_coconino.md)).
  The tables above are the new model (all 100 runs rerun, 7,618 s of run walls). What changed:
  - **Lifetime, 0.75 -> 1: from a tie to a fall.** It falls in 10 of 12 seeds (p = 0.019; d1 / h:
    9 of 12, p = 0.073). Geometric means 1.3e5, 8.2e22, 2.0e26, 5.1e25 s for k0 = 0, 0.25, 0.75, 1
    (d1 / h: 1.6e7, 8.0e22, 1.2e26, 3.6e25 s). Single seeds move by a median 0.17-0.74 orders of
    magnitude, at most 0.5-1.1 at k0 = 0.25 and 0.75, 4.6 at k0 = 1 (seed 0: 2.7e24 -> 1.1e29 s)
    and 13.8 at k0 = 0 (seed 7: 9.4e7 -> 1.4e-6 s, 8 creep steps: its crown cracks on loading).
    The rises from 0 to 0.25 and from 0.25 to 0.75 stay 12 of 12.
  - **Strength reduction: unchanged in the mean.** Factors of safety 1.24, 3.10, 5.41, 5.28 (d1 / h:
    1.24, 3.10, 5.50, 5.22); 0.75 -> 1 still a tie (9 of 12 fall, p = 0.073; d1 / h: 8 of 12). Over
    the 48 pairs the factor ranks the lifetimes with Spearman +0.92 (d1 / h: +0.94).
  - **The patterns: unchanged.** Tension share of the failed length 0.63 at k0 = 0 and 0.19 at
    k0 = 1, within 30 deg of vertical 0.58 and 0.34 (d1 / h: 0.63, 0.19; 0.59, 0.34).
  - The time-independent test at k0 = 0: collapse at s0 = 79.5 MPa (d1 / h: 81 MPa).

  The bullets below were written for the d1 / h model (sessions 27-36); their figures are that
  model's (`--set stiffness_grading=size-function` reproduces them), and "the tables above" in them
  means the tables of those sessions.
- **Since session 27 the contact stiffness follows the grain size (`graded_stiffness`).** The
  grains are graded round the opening (0.5 mm at the wall at `coarse`, 0.135 mm at `thesis`, d1 =
  4 mm and 1.08 mm away from it). With one contact stiffness kn (Pa/m) every grain boundary adds a
  compliance 1 / kn and a path through fine grains crosses more of them: the wall ring was softer
  than the rock and shed hoop stress. On the unbreakable elastic copy at the thesis resolution
  (k0 = 1, seed 0) the tangential stress at the sidewall was 0.89 x Kirsch within 0.27 mm of the
  wall, 0.93-0.94 out to 1 mm and 1.00-1.08 beyond; with kn, ks x d1 / h (h the local grain edge)
  it is 1.06-1.10 within 1 mm and 1.05 beyond, the finite plate's concentration (the far field
  carries 62.7 MPa for the 60 MPa applied). Kirsch ratios at k0 = 1, thesis resolution, seeds 0-3:
  sidewall 1.069, 1.046, 1.037, 1.123 (mean 1.069; 0.886 before), crown 1.110, 1.123, 1.018, 0.948
  (mean 1.050). A fine wall at `coarse` (0.125 mm, `--set wall_grain_ratio=0.03125 --set
  grading=0.5`, tests/test_tunnel.py) reads 0.931 x Kirsch with one kn and 1.050 with the scaling,
  and 0.5 mm grains with one kn have 0.53 x the modulus of 2 mm grains, 0.95 x with kn x 4
  (tests/test_graded_stiffness.py). The tables above are the graded model; the one-kn series of
  sessions 14-26 and its discussion are [tunnel_one_kn.md](tunnel_one_kn.md) (`--set
  graded_stiffness=false`).
- **The order with k0 is unchanged by it (session 27, 12 seeds, strict).** From 0 to 0.25 and from
  0.25 to 0.75 the lifetime rises in every one of 12 seeds, as before; from 0.75 to 1 it falls in 9
  of 12 (one-sided sign test of the falls p = 0.073; one kn: 8 of 12, session 15, and 28 of 48,
  session 25, [tunnel_k0_075_1.md](tunnel_k0_075_1.md)): a tie leaning to a fall. Geometric
  means 1.6e7, 8.0e22, 1.2e26 and 3.6e25 s for k0 = 0, 0.25, 0.75, 1 (one kn: 3.8e6, 1.1e23,
  9.8e25, 3.3e25 s): the stiffer wall moves single seeds by up to two orders of magnitude (k0 =
  0.75, seed 0: 2.2e25 -> 1.4e27 s), not the means. The thesis's rise from 0.75 to 1 is still not
  reproduced, so the soft wall ring was not its cause.
- **The pattern is unchanged too** (means over 12 seeds, table above): tension share of the
  failed length 0.63 at k0 = 0 and 0.19 at k0 = 1 (one kn: 0.60, 0.20), share within 30 deg of
  vertical 0.59 and 0.34 (0.58, 0.34; all contacts 0.33): two vertical tensile fractures from
  crown and invert at k0 = 0, shear cracks all round the opening at k0 = 1 (pictures below).
- **At the thesis resolution too (session 27, seeds 0-1,
  [tunnel_thesis_graded_075_1.md](tunnel_thesis_graded_075_1.md)).** 1423-1469 grains; lifetimes
  1.4e23 -> 6.4e22 and 2.3e22 -> 2.0e22 s from k0 = 0.75 to 1 (2 falls; one kn, seeds 0-3: 2
  rises and 2 falls), 886-1302 creep steps, 30-60 min a run with four runs on two cores. The
  Kirsch ratios of these runs: sidewall 1.105 / 1.058 and crown 1.037 / 1.116 at k0 = 0.75 / 1.
- **Strength reduction gives the same order without any creep law (session 28, graded, 12
  seeds; tables above).** Factors of safety at the held s0: means 1.24, 3.10, 5.50, 5.22 for k0 =
  0, 0.25, 0.75, 1 (one kn, session 15: 1.27, 3.30, 5.73, 5.33), rising in 12 of 12 seeds from 0 to
  0.25 and from 0.25 to 0.75, falling from 0.75 to 1 in 8 of 12 (p = 0.19; one kn 9 of 12). Seed by
  seed the factor ranks the creep lifetimes: Spearman +0.62, +0.82, +0.80 at k0 = 0.25, 0.75, 1
  (+0.41 at k0 = 0, where the crown cracks open on loading), +0.94 over the 48 pairs. So a one-minute
  strength-reduction run says what the creep run says, and where k0 = 1 lives less long than
  0.75 it is also less safe with no time passing: the fall is a property of the model's strength
  round the opening, not of the Hillig-Charles law. The 48 creep runs of this page were run again
  for it on another VM (2.1 x the speed of session 27's) and gave every lifetime, creep-step count
  and failure count of session 27 to the printed digits.
- **The factors of safety and the lifetimes at k0 >= 0.75 are the 50 mm plate's (session 28).** In a 150 mm plate (`--set
  width_m=0.15`, W0 / D0 = 12 instead of 4; 731-799 grains; seeds 0-3, `taichi-rock run tunnel
  --srm --rock kirchberg --resolution coarse --set k0=K --set width_m=0.15 --seed S`, 89-233 s
  each, two at a time) strength reduction collapses the opening at F = 13.7 (k0 = 0.75, seed 2),
  14.95 and 8.48 (k0 = 1, seeds 0 and 2), and the five other runs stand up to the largest trial
  factor, 64 (censored); in the 50 mm plate the same seeds fail at 3.98-8.27. At F = 64 (k0 =
  0.75, seed 0) 4,346 of 4,408 sub-contacts have failed in shear and the plate still settles, the
  wall 0.28 mm in: under all-round compression a tiling of unbreakable convex grains is held by its
  geometry more than by its contact strengths (the confinement excess below), and in the 50 mm
  plate the damaged ring round the opening is close enough to the loaded edges to move out (an
  interpretation, not isolated by a run). Where
  the wide plate resolves the pair, 0.75 -> 1 falls too (seeds 0 and 2; seeds 1 and 3 are > 64 at
  both; the runs and their trials: [tunnel_wide_plate.json](tunnel_wide_plate.json)). Creep in the same wide plates (`taichi-rock run tunnel --rock kirchberg --resolution coarse
  --set k0=K --set width_m=0.15 --seed S`, 79-112 s each): seven of the eight runs still stand at
  the time limit, 1e60 s, after 124-279 creep steps with 1,483-2,754 contacts failed, and k0 = 1,
  seed 0 collapses at 3.1e29 s (50 mm plate: 2.7e24 s; its k0 = 0.75 twin stands): the one
  resolved pair falls again. So at k0 >= 0.75 this model's opening owes its collapse, by creep or
  by strength reduction, mostly to the plate's small size (the run-away of the damaged ring in a
  wide plate was not traced); a rock mass round a real opening would stand longer still. The thesis's plate is the 50 mm one, so the page keeps it.
- **Before session 27 (one kn, [tunnel_one_kn.md](tunnel_one_kn.md)).** The same order at the
  thesis resolution (seeds 0-3, strict: 2 rises and 2 falls from 0.75 to 1,
  [tunnel_thesis_075_1.md](tunnel_thesis_075_1.md)) and in strength reduction (above). The
  interpretation kept there: at k0 = 1 the damaged zone is a whole ring with no less-loaded part to
  carry the load round it, while at k0 = 0.75 crown and invert carry 1.25 s0; not isolated by a
  run.
- **What such lifetimes are.** Hillig-Charles is exponential in the contact stress and HC-1 was
  calibrated against lab creep tests that lasted minutes to two months at 0.73-0.89 of the UCS
  (Table 4.5, [creep.md](creep.md)).
  At the k0 >= 0.25 walls it is extrapolated to 2e21-3e27 s (table above; one kn: 5e21-5e27 s),
  beyond the age of the universe
  (4.4e17 s): the model says these openings do not creep to failure in any engineering time, and
  the thesis's ordering survives, up to k0 = 0.75, as an ordering of those extrapolations (the
  thesis printed no lifetimes). Uniaxial creep at the k0 = 1 wall's stress gives the same picture (sessions 10 and
  14): the wall carries about 2 s0 = 120 MPa, 0.6 of the model's UCS, and creep-UCS of the same
  model (coarse, seed 0, UCS 186.8 MPa) fails at 1.47e18 s at R = 0.55 and at 1.43e16 s at
  R = 0.62 (`taichi-rock run creep-ucs --rock kirchberg --resolution coarse --set load_ratio=R
  --set t_max_s=1e100`, 24-30 s each; session 10 stopped both at 1e16 s). The lab specimens ran
  out at 0.73-0.84 within 1-2 months (Table 4.5), consistent with either. The opening at k0 = 1
  lives about 2e9 times longer (one kn, geometric mean over 12 seeds, against R = 0.62) than a uniaxial
  specimen at its wall stress:
  that stress falls off within a radius of the wall, and the rock round it confines the damaged ring.

## What this does not show

- **At `coarse`, confinement makes this model far too strong when the load is raised** (measured
  with one kn, sessions 7-15; not rerun with `graded_stiffness`). With
  k0 >= 0.25 the opening does not collapse up to s0 = 300 MPa in the mode `strength` test, and at
  k0 = 0.75 and 1 almost no contact fails there (the wall's tangential stress is then about
  2 s0 = 600 MPa, three times the UCS of the same model). Raised further (seed 0, `--set max_load_factor=30 --set
  strength_increment=1`, 12-19 s each), none collapses up to s0 = 1.8 GPa: 376, 18 and 23 failed
  contacts at k0 = 0.25, 0.75, 1 (session 15; the run-away test of mode `strength` now discounts
  the elastic part of u_w, which alone passes 5 % of the radius near 1.5 GPa and had flagged
  'collapses' at 1.1-1.5 GPa). So raising the load does not
  give the thesis's (Zhu et al.'s) ring of shear cracks at k0 = 1; lowering the strengths does
  (strength reduction, above), and so does creep. The same
  excess shows in the triaxial tests and falls with the grain size (Kirchberg II, s3 = 20 MPa,
  seed 0: 662 MPa at `coarse`, 471 MPa at 2 mm grains, 405 MPa at 1.24 mm; lab 389 MPa; README,
  Known limits). For the tunnel a 2 mm mesh is not enough: at 2 mm far-field
  grains (0.25 mm at the wall, 619 grains, seed 0; what `thesis` meant for Kirchberg II before its
  grain edge was derived from the thesis's contact length, now `--resolution 0.002`) k0 = 1 still
  does not collapse up to s0 = 300 MPa (12 tension, 87 shear failures; `taichi-rock run tunnel
  --resolution 0.002 --set mode=strength --set k0=1 --set strength_increment=0.1`, 58 s). At the
  Kirchberg preset's present `thesis` resolution (1.08 mm far-field grains from the thesis's
  contact length, 0.135 mm at the wall; 1423 grains, 26,540 zones, 10,625 contacts; session 7,
  444 s beside other runs) it does not collapse up to 300 MPa either: 446 failures (38 tension,
  408 shear; 93 % of the failed length in shear, 98 % within the near-wall band, spread round the
  opening: 28 % sidewall, 40 % crown), so the shear damage round the opening forms but does not
  coalesce; the elastic check there gave Kirsch ratios 0.895 (sidewall) and 0.924 (crown), the soft
  wall ring that `graded_stiffness` removes (1.07 / 1.05 now, above). Real rock spalls at a wall
  stress well below this; spalling needs extension cracks parallel to the wall, which this
  model's unbreakable grains barely produce there (cause not isolated). Breakable grains
  ([column_lock.md](column_lock.md)) do not change this at `coarse`. k0 = 1, seed 0, grains cut
  in two with intra-granular strength factor 1 or 2: still not collapsed at 300 MPa, with 2 shear
  failures and no intra-granular one (`taichi-rock run tunnel --rock FILE --resolution coarse
  --set mode=strength --set k0=1`, FILE = the Kirchberg preset plus `[intra_granular]`,
  131-134 s with two runs side by side). A likely reason, not measured: near the wall, the
  contacts' friction (tan(phi) 1.2 and more) holds whatever shear the wall's stress state gives
  them, on grain boundaries and on chords alike.

- **Softened contact friction does not make it collapse either (session 13, one kn).** The preset fitted to
  the triaxial peaks at the thesis resolution, `kirchberg-calibrated-confined` (tan(phi) / (1 +
  sigma_n / 400 MPa); triaxial peaks within 5 % of the lab at s3 = 10-30 MPa, docs/calibration.md),
  in the time-independent test at the thesis resolution (1423 grains, 10,625 contacts, seed 0;
  `taichi-rock run tunnel --rock kirchberg-calibrated-confined --resolution thesis --set mode=strength
  --set k0=K`): k0 = 0.25 does not collapse up to s0 = 300 MPa (688 failed contacts, 68 tension / 620
  shear, wall displacement 75 um; 564 s beside three other runs); k0 = 1 does not either (156 failed contacts, 8 tension / 148 shear, 66 um; Kirsch ratios 0.896 / 0.923; 779 s), fewer failures than the thesis's parameters gave (446). So the over-strength of the
  opening is not the triaxial over-strength of the contacts: a model whose confined strength matches
  the lab still carries a wall stress of about 3 x 300 MPa at k0 = 0.25. What a real wall does there,
  spalling by extension cracks parallel to the free face, is still missing.
- The thesis prints no tunnel lifetimes, only their order with k0 and the fracture patterns
  (Fig. 5.6); the numbers here cannot be compared with it, only the order and the pattern.
- The plate is finite (W0 / D0 = 4): the wall stresses exceed Kirsch's (the sidewall ratio in the
  table), as in the thesis's own model of the same size. `--set boundary=kirsch` poses Kirsch's
  problem in the same plate instead ([tunnel_elastic_kirsch.md](tunnel_elastic_kirsch.md)).
- At `coarse` the grains away from the opening are 4 mm, so a crack crossing the plate passes only
  a dozen grains; lifetimes scatter over seeds by orders of magnitude (Hillig-Charles: the crack
  velocity is exponential in the contact stress).
"""


def parse_sets(items) -> dict:
    """``--set NAME=VALUE`` items as tunnel options, checked (k0, mode and t_max_s are the series')."""
    why = "set by the series (use --k0, --t-max)"
    return series_options(Tunnel, items, {"k0": why, "mode": why, "t_max_s": why})


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scenarios.tunnel_series", description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--t-max", type=float, default=1e60)
    p.add_argument("--out", default="results/tunnel")
    p.add_argument("--doc", default="docs/tunnel.md")
    p.add_argument("--strength-seeds", type=int, default=1, help="seeds of the time-independent test (0: none)")
    p.add_argument("--srm-seeds", type=int, default=0, help="seeds of the strength reduction test (0: none)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--k0", default=",".join(f"{k:g}" for k in K0),
                   help="comma list of k0 values in [0, 1] (default the thesis's four, 0,0.25,0.75,1; other "
                        "values write their page without the full series' notes and pictures, as does a "
                        "--resolution other than coarse)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="tunnel option for every run (not k0, mode, t_max_s); the run folders' names carry it")
    a = p.parse_args(argv)
    k0s = parse_k0(a.k0)
    sets = parse_sets(a.set)
    out = pathlib.Path(a.out)
    common = dict(rock="kirchberg", resolution=a.resolution)
    sfx = "".join(f"_{k}={v}" for k, v in sorted(sets.items()))  # runs with other options: other folders
    specs = [RunSpec("tunnel", seed=s, options={**sets, "k0": k0, "t_max_s": a.t_max, "checkpoint_every_s": 0.0},
                     name=f"k0_{k0:g}_s{s}{sfx}", **common) for k0 in k0s for s in range(a.seeds)]
    specs += [RunSpec("tunnel", seed=s, options={**sets, "k0": k0, "mode": "strength"},
                      name=f"strength_k0_{k0:g}_s{s}{sfx}", **common) for k0 in k0s for s in range(a.strength_seeds)]
    specs += [RunSpec("tunnel", seed=s, options={**sets, "k0": k0, "mode": "srm"}, name=f"srm_k0_{k0:g}_s{s}{sfx}",
                      **common) for k0 in k0s for s in range(a.srm_seeds)]
    rows = run_sweep(specs, n_workers=a.workers, out_root=out, table=str(out / "runs.csv"))
    bad = [r for r in rows if r["status"] == "failed"]
    if bad:
        raise SystemExit(f"runs failed: {[(r['run'], r['error']) for r in bad]}")
    pick = lambda mode, k0: [r for r, s in zip(rows, specs)  # noqa: E731
                             if s.options.get("mode", "lifetime") == mode and s.options["k0"] == k0]
    table = {k0: pick("lifetime", k0) for k0 in k0s}
    strength = {k0: pick("strength", k0) for k0 in k0s if a.strength_seeds}
    srm = {k0: pick("srm", k0) for k0 in k0s if a.srm_seeds}
    doc = pathlib.Path(a.doc)
    fig = doc.parent / "figures"
    tag = figure_tag(k0s, a.resolution, a.set)
    pics = [("lifetime vs k0", plot_vs_k0(table, fig / f"tunnel_lifetime_vs_k0{tag}.png"))]
    if srm:
        pics.append(("factor of safety (strength reduction at s0) vs k0",
                     plot_vs_k0(srm, fig / f"tunnel_fos_vs_k0{tag}.png", factor_of_safety_of, "factor of safety",
                                log=False)))
    relative = lambda pics: [(t, str(pathlib.Path(p).resolve().relative_to(doc.parent.resolve())))  # noqa: E731
                             for t, p in pics]
    if tag:
        print(f"wrote {write_doc(doc, table, strength, relative(pics), a, srm, notes=SUBSET_NOTES)}")
        return 0
    from viz import render
    folders = [(f"k0_{k0:g}_s0", f"k0 = {k0:g}, seed 0, creep") for k0 in (0.0, 1.0)]
    if a.strength_seeds:
        folders += [(f"strength_k0_{k0:g}_s0", f"k0 = {k0:g}, seed 0, time-independent") for k0 in (0.0, 1.0)]
    if a.srm_seeds:
        folders += [(f"srm_k0_{k0:g}_s0", f"k0 = {k0:g}, seed 0, strength reduction, smallest failed F")
                    for k0 in (0.0, 1.0)]
    for name, label in folders:
        r = render.render_folder(out / f"{name}{sfx}")
        dst = fig / f"tunnel_{name}_final.png"
        shutil.copyfile(r.get("peak", r["final"]) if name.startswith("srm") else r["final"], dst)
        pics.append((f"{label}: final crack pattern", str(dst)))
    print(f"wrote {write_doc(doc, table, strength, relative(pics), a, srm)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

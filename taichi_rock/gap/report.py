"""diagnosis.json + report.md (+ plots from ``viz.gap_plots``) of a gap diagnosis."""
from __future__ import annotations

import json
import math
import pathlib

from ..io import atomic_write_text
from . import effects as fx
from .data import DEFAULT_COV
from .diagnose import GN_STOPPED_EARLY


def fmt(x, d=2):
    """x with d decimals; "-" for a missing value (None or nan)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{d}f}"


def write(out, res: dict) -> None:
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "diagnosis.json", json.dumps(res, indent=1, default=_jsonable))
    figs = []
    try:
        from viz import gap_plots
        figs.append(gap_plots.residual_map(res, out / "residual_map.png"))
        figs.append(gap_plots.candidate_scores(res, out / "candidates.png"))
    except ImportError:  # plotting is optional for the report text
        pass
    atomic_write_text(out / "report.md", markdown(res, [pathlib.Path(f).name for f in figs]))


def _knob_text(knobs):
    if not knobs or all(abs(v - 1.0) < 1e-9 for v in knobs.values()):
        return "of the preset"
    return "of the calibrated baseline, " + _factors_text(knobs)


def _factors_text(knobs):
    return ", ".join(f"{k} x{v:.3g}" for k, v in knobs.items())


def _identifiability(ident) -> list:
    """The section on what the calibration rows can tell apart (``taichi_rock.gap.identify``)."""
    if not ident or not ident.get("table"):
        return []
    L = ["", "## What these calibration rows can tell apart", "",
         "Computed from the emulator and the rows' sds alone: each candidate at each design strength taken as "
         f"the truth (noise-free, at the knobs {_knob_text(ident.get('knobs'))}) and fitted by the recalibrated "
         "baseline and by every other candidate. lambda = the rival's deviance minus the truth's; P = the chance "
         "that with noise the truth still fits better, Phi(lambda / (2 sqrt(chi2))), chi2 the rival's noise-free "
         "misfit. P near 0.5: these rows cannot tell the two apart, whatever the lab values; an effect with a "
         "low P against the baseline would usually not be detected at that strength.", "",
         "| candidate @ strength | lambda vs baseline | P(beats baseline) | closest rival | lambda | P(beats it) |",
         "|---|---|---|---|---|---|"]
    for t in ident["table"]:
        b, c = t["rivals"]["baseline"], t["rivals"].get(t["closest"], {})
        L.append(f"| {t['effect']} @ {t['strength']:g} | {b['lambda']:+.2f} | {fmt(b['p_beats'])} | "
                 f"{t['closest'] or '-'} | {c.get('lambda', float('nan')):+.2f} | {fmt(c.get('p_beats'))} |")
    mc = ident.get("rank_first")
    if mc:
        counts = ", ".join(f"{k} {v}" for k, v in mc["top_counts"].items())
        L += ["", f"Monte Carlo of the ranking: {mc['draws']} noisy copies of {mc['effect']} at strength "
              f"{mc['strength']:.2f} (the data's sd and the emulator's variance; seed {mc['seed']}), every "
              f"candidate refitted: ranked first in **{100 * mc['p_first']:.0f} %** (top of each copy: {counts})."]
    return L


def _jsonable(x):
    if hasattr(x, "tolist"):
        return x.tolist()
    return str(x)


VERDICT_TEXT = {
    "no significant gap": "the calibrated baseline model fits the calibration rows within their noise: there is no "
                          "gap to explain on these rows",
    "unexplained": "there is a gap, but no candidate effect explains the calibration rows better than the baseline "
                   "and the placebo control do, or the best one narrows the gap without fitting the calibration "
                   "rows within their noise: its cause is not in the candidate list (or the data cannot tell)",
    "ambiguous": "there is a gap, and more than one candidate explains it about equally well (Delta AIC < 2): the "
                 "data cannot tell them apart",
    "explained": "there is a gap, and one candidate effect explains it clearly better than the others and the placebo",
}


DETECTABLE_P = 0.9  # "In short": a candidate these rows can detect beats a recalibrated baseline with P >= this
OFF_Z = 2.0  # "In short": a row this many noise units off (|z|) is named as where the gap lies


def in_short(r: dict) -> list:
    """The report's first section: the diagnosis in a few sentences for a reader who has not seen
    the code (where the gap lies, the best candidate and whether it is significant, how far the
    withheld gap shrinks, which candidates these calibration rows could detect at all)."""
    L = ["## In short", "", f"- Verdict: **{r['verdict']}**."]
    z = {**{i: v["baseline"] for i, v in r["residuals"]["calibration"].items()},
         **{f"{i} (withheld)": v["baseline"] for i, v in r["residuals"]["withheld"].items()}}
    z = {i: v for i, v in z.items() if v is not None and not math.isnan(v)}
    off = sorted((i for i in z if abs(z[i]) >= OFF_Z), key=lambda i: -abs(z[i]))

    def where(i):
        return f"{i}, model {'above' if z[i] > 0 else 'below'} the lab by {abs(z[i]):.1f}"
    if off:
        L.append("- Where the gap lies: after calibrating the model without any effect, "
                 + ("1 row is" if len(off) == 1 else f"{len(off)} rows are")
                 + f" {OFF_Z:g} or more noise units off: " + "; ".join(where(i) for i in off) + ".")
    elif z:
        worst = max(z, key=lambda i: abs(z[i]))
        L.append(f"- Where the gap lies: after calibrating the model without any effect, no row is {OFF_Z:g} noise "
                 f"units off (the largest: {where(worst)}).")
    ga = r["gap_after"]
    best = next((c for c in r["ranking"] if c["effect"] == ga.get("effect")), None)
    if best is not None:
        p = r.get("best_effect_p_value")
        L.append(f"- Which effect: the best candidate is **{best['effect']}** at strength {best['strength']:.2f}, "
                 f"Delta AIC {best['delta_aic_vs_baseline']:+.2f} against the calibrated model without it (below 0: "
                 "better, below -2: clearly)"
                 + (f"; likelihood-ratio p = {p:.2g}, " + ("significant" if p < 0.05 else "not significant")
                    + " (significant: p < 0.05 after correcting for the number of candidates)" if p is not None else "")
                 + ".")
        close = [c for c in r["ranking"] if c is not best and c["effect"] != "placebo" and c["strength"] > 0.01
                 and abs(c["delta_aic_vs_baseline"] - best["delta_aic_vs_baseline"]) < 2]
        if close:
            L.append("  Within 2 of it in AIC (the data barely prefer one to the other): "
                     + ", ".join(f"{c['effect']} ({c['delta_aic_vs_baseline']:+.2f})" for c in close) + ".")
        gb, vb, va = r["gap_before"], r["gap_before"].get("verified"), ga.get("verified")
        if vb and va:
            w0, w1 = vb["withheld"], va["withheld"]
            change = (f"{fmt(w0['mean'])} +- {fmt(w0['sd'])} to {fmt(w1['mean'])} +- {fmt(w1['sd'])} with it "
                      f"(real runs, {w0['n']} seeds)")
        else:
            change = f"{fmt(gb['withheld'])} to {fmt(ga['withheld'])} with it (emulated)"
        L.append(f"- How far it shrinks: on the withheld rows the gap (RMS of z; 1 = the noise) goes from {change}.")
    table = (r.get("identifiability") or {}).get("table") or []
    if table:
        seen = {}
        for t in table:
            seen[t["effect"]] = max(seen.get(t["effect"], 0.0), t["rivals"]["baseline"]["p_beats"])
        can = [e for e, p in seen.items() if p >= DETECTABLE_P and e != "placebo"]
        L.append(f"- What these rows can tell: of {len(seen)} candidates, "
                 + (", ".join(can) if can else "none") + f" would beat a recalibrated model at some design strength "
                 f"with P >= {DETECTABLE_P:g} whatever the lab values; the others would usually go undetected here, "
                 "so their absence from the top is no evidence against them (table below).")
    return L + [""]


def _emulator_check_text(check: dict) -> str:
    if not check:
        return "not run (no verification runs)"
    names = {"baseline_rms_ln_error": "calibrated baseline", "chosen_rms_ln_error": "with the chosen effect"}
    return ", ".join(f"{names.get(k, k)} {v:.2f}" for k, v in check.items())


def effect_seed_text(plan: dict) -> str:
    """' (seeds a-b)' where the candidates' realisations do not start at seed 0, else ''."""
    start = plan.get("effect_seed_start", 0)
    return f" (seeds {start}-{start + plan['effect_seeds'] - 1})" if start else ""


def _plan_text(plan: dict) -> str:
    strengths = ", ".join(f"{s:g}" for s in plan["strengths"])
    return (f"Plan: {plan['runs']} runs{'' if plan['fits_budget'] else ' (over the budget)'}. Knobs "
            f"{', '.join(plan['knobs'])}; {plan['noise_seeds']} realisations at the preset, a Latin hypercube of "
            f"{plan['lhs_points']} knob settings, every candidate at strength(s) {strengths} on {plan['effect_seeds']} "
            f"realisations{effect_seed_text(plan)}, {plan['iterations']} Gauss-Newton iteration(s) of "
            f"{plan['lhs_points']} settings each, "
            f"{plan['verify_seeds']} verification seed(s); one run per test and condition of each.")


GN_STATUS_TEXT = {
    "converged": "converged: the next step was shorter than a quarter of the design's half-width in every knob, "
                 "or it promised, or the last kept step gained, less than 1 in deviance",
    "no better design": "stopped: three shorter and shorter steps in a row fitted worse than the kept design",
    "iteration limit": "the iteration limit was reached: more `--iterations` may still move the design",
}


def _gauss_newton_lines(gn: dict) -> list:
    """The Gauss-Newton iterations as sentences: where each moved the design, whether its own
    runs fitted better than the kept design, and why the iterations stopped."""
    its = gn.get("iterations") or []
    if not its and gn.get("status") != "converged":
        return []
    L = ["**Gauss-Newton iterations** (each samples a new hypercube where the linear emulator puts the baseline's "
         "optimum, and is kept only where its own runs fit the calibration rows better at its centre than the kept "
         "design did; after a step that is not kept the next goes half as far):", ""]
    for e in its:
        L.append(f"- iteration {e['iteration']}: to {_factors_text(e['centre'])} ({e['step']:.2f} x the design's "
                 f"half-width), deviance at its centre {e['deviance_at_centre']:.2f} against "
                 f"{e['kept_deviance_before']:.2f}: " + ("kept." if e["kept"] else "not kept."))
    L += ["", f"Status: {GN_STATUS_TEXT.get(gn['status'], gn['status'])}. The fits below use the design centred at "
          f"{_factors_text(gn['kept_centre'])}.", ""]
    return L


def _run_log_lines(r: dict) -> list:
    """The run log as a table: each stage's runs, new runs, price and wall time, and the
    whole diagnosis's predicted time, stated bound and wall time."""
    log, plan = r.get("run_log") or [], r["plan"]
    ran = len(r["gauss_newton"]["iterations"]) if "gauss_newton" in r else plan["iterations"]
    stages = ["design", *(f"iteration {i + 1}" for i in range(ran))]
    stages += ["verification"] * max(len(log) - len(stages), 0)
    L = ["| stage | runs | new | priced (s) | took (s) |", "|---|---|---|---|---|"]
    for stage, e in zip(stages, log):
        priced = e.get("predicted_s")
        L.append(f"| {stage} | {e['runs']} | {e['new']} | {'-' if priced is None else f'{priced:.0f}'} | "
                 f"{e['wall_s']:.0f} |")
    bound = r.get("predicted_wall_bound_s")
    L += ["", f"Whole diagnosis: predicted {r['predicted_wall_s']:.0f} s up front"
          + (f" (stated bound {bound:.0f} s)" if bound else "") + f", took {r['wall_s']:.0f} s. A stage's price "
          "is the mean wall time of the cached runs of each new run's kind over the workers; a stage whose points "
          "came from fits was priced up front as runs at the preset unless an earlier diagnosis of the same rows "
          "and design had found them.", ""]
    return L


# how the "Which effect" section's deviance treats the emulator's variance, per --emulator-sd
EMULATOR_SD_TEXT = {
    "include": ", as every z here does",
    "interpolated": ", as every z here does (its variance interpolated linearly between the emulator's design "
                    "strengths, `--emulator-sd interpolated`)",
    "ignore": ": here left out, `--emulator-sd ignore`, so deviance = chi^2"}


def markdown(r: dict, figs=()) -> str:
    ga, gb = r["gap_after"], r["gap_before"]
    L = [f"# Sim-to-real gap diagnosis: {r.get('rock', '')}", "",
         f"Lab data: `{r.get('lab', '')}`; withheld rows: `{r['withheld_selector']}` "
         f"({len(r['withheld_rows'])} rows, scored once: {r['withheld_log']}); {len(r['calibration_rows'])} "
         f"calibration rows. Simulator: {r['simulator']}, {r['runs']} runs, {r['wall_s']:.0f} s wall "
         f"(predicted up front: {r['predicted_wall_s']:.0f} s"
         + (f", stated bound {r['predicted_wall_bound_s']:.0f} s" if r.get("predicted_wall_bound_s") else "") + ").", "",
         *in_short(r), "## Verdict", "", f"**{r['verdict']}**: {VERDICT_TEXT[r['verdict']]}.", ""]
    if r["verdict"] != "no significant gap" or True:
        L += [f"Kind of gap on the calibration rows: **{r['gap_kind']}** (preset: chi^2 p = "
              f"{r['baseline']['preset_p_value']:.3g}; after calibrating the knobs: chi^2 = {r['baseline']['chi2']:.2f} "
              f"on {r['baseline']['dof']} dof, p = {r['baseline']['p_value']:.3g}; 'structural' = no knob setting fits "
              "within the noise, 'parametric' = calibration removes it).", ""]
    gn = r.get("gauss_newton") or {}
    edge = r["baseline"].get("knobs_at_bound")
    if edge and r.get("knob_bound") == "design":
        settled = gn.get("status") in GN_STOPPED_EARLY
        L += [f"**The calibrated baseline stops at the edge of the emulator's design** for {', '.join(edge)}: the "
              "best fit lies outside the region the design runs sampled, so 'structural' may only mean 'not reached "
              "yet'. " + ("The Gauss-Newton iterations found no better design nearby (below), so the edge is where "
                          "the runs, not the linear emulator, put the best fit." if settled else
                          "Rerun with more `--iterations` (each moves the design towards the fitted point) before "
                          "reading the verdict."), ""]
    L += _gauss_newton_lines(gn)
    if r.get("best_effect_fit_p_value") is not None and ga.get("effect"):
        L += [f"Best real effect **{ga['effect']}**: likelihood-ratio p = {r['best_effect_p_value']:.3g} against the "
              f"baseline (Bonferroni-corrected); goodness of fit on the calibration rows with it: chi^2 p = "
              f"{r['best_effect_fit_p_value']:.3g} (an explanation needs p >= 0.05 here).", ""]
    L += ["## How far it shrinks", "",
          "Gap = RMS of the standardised residuals z (1.0 = the noise floor: a correct model with the stated noise).",
          "", "| | calibration rows | withheld rows |", "|---|---|---|",
          f"| baseline (effects off, calibrated) | {fmt(gb['calibration'])} | {fmt(gb['withheld'])} |",
          f"| with **{ga['effect']}** (refitted on calibration rows) | {fmt(ga['calibration'])} | {fmt(ga['withheld'])} |"]
    if "verified" in ga:
        vb, va = gb["verified"], ga["verified"]
        L += [f"| baseline, real runs (mean +- sd over {vb['withheld']['n']} seeds) | {fmt(vb['calibration']['mean'])} "
              f"+- {fmt(vb['calibration']['sd'])} | {fmt(vb['withheld']['mean'])} +- {fmt(vb['withheld']['sd'])} |",
              f"| with {ga['effect']}, real runs | {fmt(va['calibration']['mean'])} +- {fmt(va['calibration']['sd'])} | "
              f"{fmt(va['withheld']['mean'])} +- {fmt(va['withheld']['sd'])} |"]
    sh = r.get("withheld_shrinkage")
    L += ["", f"Withheld gap reduced by {fmt(100 * sh, 0) if sh is not None else '-'} % "
          f"({'real runs' if 'verified' in ga else 'emulated'}). Emulator check (RMS error of ln y at the refitted "
          f"points, real runs against the emulator): {_emulator_check_text(r['emulator_check'])}.", ""]
    L += ["## Which effect", "",
          "Every candidate refitted with the knobs on the calibration rows only. Score: AIC = deviance + 2k (lower "
          "is better; deviance = chi^2 + sum ln(sd_total^2 / sd^2), where sd_total adds the emulator's own variance "
          "to the data's sd" + EMULATOR_SD_TEXT[r.get("emulator_sd", "include")] +
          "); CV: mean z^2 of leave-one-out predictions of the calibration rows. Withheld gap: the refitted "
          "candidate on the withheld rows (emulated), for every candidate, not only the winner.", "",
          "| rank | effect | Delta AIC vs baseline | chi^2 | deviance | CV | strength | withheld gap |",
          "|---|---|---|---|---|---|---|---|",
          f"| - | baseline | 0 | {fmt(r['baseline']['chi2'])} | {fmt(r['baseline'].get('deviance'))} | "
          f"{fmt(r['baseline']['cv_mean_z2'])} | - | {fmt(gb['withheld'])} |"]
    for k, c in enumerate(r["ranking"], 1):
        L.append(f"| {k} | {c['effect']} | {c['delta_aic_vs_baseline']:+.2f} | {fmt(c['chi2'])} | {fmt(c.get('deviance'))} | "
                 f"{fmt(c['cv_mean_z2'])} | {c['strength']:.2f} | {fmt(c['withheld_gap'])} |")
    L += _identifiability(r.get("identifiability"))
    L += ["", "## Where it lies", "",
          "Standardised residuals z per row (positive: the simulation is above the lab):", "",
          "| row | lab | z at preset | z calibrated baseline | z with the chosen effect |", "|---|---|---|---|---|"]
    lab = r["lab_values"]
    for i, z in r["residuals"]["calibration"].items():
        L.append(f"| {i} | {lab[i]:.4g} | {fmt(z['preset'])} | {fmt(z['baseline'])} | {fmt(z['after'])} |")
    for i, z in r["residuals"]["withheld"].items():
        L.append(f"| {i} (withheld) | {lab[i]:.4g} | - | {fmt(z['baseline'])} | {fmt(z['after'])} |")
    L += ["", "## Signatures", "",
          "Change of each simulated value (%) when the effect is switched on at strength 1 at the preset knobs "
          "(the emulator's regression: the effect's realisations against the baseline's mean):", ""]
    sig = r["signatures"]
    names = list(sig)
    L += ["| row | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for i in next(iter(sig.values())):
        L.append(f"| {i} | " + " | ".join(f"{100 * (math.exp(sig[e][i]) - 1):+.1f}" for e in names) + " |")
    L += ["", "## Candidate effects", ""]
    for n in names:
        e = fx.EFFECTS[n]
        L.append(f"- **{n}**: {e.description} Parameters: " +
                 ", ".join(f"{p.name} {p.at(0)} (off) .. {p.at(1):g} {p.unit}" for p in e.parameters) + ".")
    nf = r["noise_floor"]
    L += ["", "## Noise floor", "",
          "Simulated spread: the residual sd of ln value of the emulator's regression over every design run "
          f"({r.get('regression_dof', '?')} residual degrees of freedom; each run is its own realisation: "
          f"{r['plan']['noise_seeds']} at the preset, {r['plan'].get('lhs_points', 0)} knob settings, "
          f"{r['plan'].get('effect_seeds', 1)} per candidate and strength), pooled over the rows of one observable; "
          f"and the lab scatter (sd of ln value). Combined RMS over the calibration rows {100 * nf['relative_rms']:.1f} %. "
          "Rows without a stated "
          f"scatter use the assumed relative sd {DEFAULT_COV} (lifetimes: in ln units).", "",
          "| row | simulated sd (ln) | lab sd (ln) |", "|---|---|---|"]
    for i, s in nf["sim_sd_ln"].items():
        L.append(f"| {i} | {s:.3f} | {nf['lab_sd_ln'].get(i, float('nan')):.3f} |")
    failed = r.get("failed_design_runs") or []
    L += ["", "## Plan and run log", "", _plan_text(r["plan"]), ""]
    if failed:
        L += [f"Design runs that failed ({len(failed)}; left out of the regression for the rows they did not "
              "measure):", ""] + [f"- `{f['run']}`: {f['error']}" for f in failed] + [""]
    L += _run_log_lines(r)
    for f in figs:
        L += [f"![{f}]({f})", ""]
    return "\n".join(L) + "\n"

"""Twin experiments: synthetic lab data with a known hidden effect (or none, or one outside
the candidate list), diagnosed without being told; one table of all trials.

``taichi-rock gap twins --out docs/gap_twins.md`` (DEM, coarse; ``--simulator analytic`` for
the closed-form stand-in). The withheld rows of each trial are the regime where its hidden
effect shows most. Criteria (issue #9): the hidden effect ranked first in >= 80 % of the
effect trials; the withheld gap reduced by >= 70 % and to <= 1.5 x the noise floor with the
right effect; "no significant gap" in >= 4 of 5 controls; "unexplained" or "ambiguous" when
the hidden effect is not a candidate. ``--replicates R`` gives each effect trial R synthetic labs
(lab seeds ``seed + REPLICATE_STRIDE r``), so the share ranked first is measured on R x 12 trials
with its binomial confidence interval, not read off 12.
"""
from __future__ import annotations

import hashlib
import json
import pathlib
import time

import numpy as np

from ..io import atomic_write_text
from ..params import ParameterError
from . import data, regime, synth, wall
from .diagnose import HALF_WIDTH, Plan, diagnose, fits_code, rms
from .report import effect_seed_text, fmt

HIGH_S3 = regime.HIGH_S3
SPLITS = ("fixed", "shows-most")  # which rows a trial withholds: ``run``
SPECIMENS = 3  # synthetic specimens per condition, as a lab campaign tests three or more
# (name, hidden effects, withheld selector, synthetic-lab seed)
TRIALS = [
    *[(f"platen_friction@{s}", {"platen_friction": s}, HIGH_S3, 1 + k) for k, s in enumerate((0.5, 1.0))],
    *[(f"friction_softening@{s}", {"friction_softening": s}, HIGH_S3, 3 + k) for k, s in enumerate((0.5, 1.0))],
    *[(f"open_microcracks@{s}", {"open_microcracks": s}, "test=ucs", 5 + k) for k, s in enumerate((0.5, 1.0))],
    *[(f"strength_heterogeneity@{s}", {"strength_heterogeneity": s}, "test=cstbd", 7 + k)
      for k, s in enumerate((0.5, 1.0))],
    *[(f"out_of_plane@{s}", {"out_of_plane": s}, HIGH_S3, 9 + k) for k, s in enumerate((0.5, 1.0))],
    *[(f"control-{k}", {}, HIGH_S3, 11 + k) for k in range(5)],
    ("unlisted:loading_rate@1.0", {"loading_rate": 1.0}, HIGH_S3, 17),
    *[(f"breakable_grains@{s}", {"breakable_grains": s}, HIGH_S3, 18 + k) for k, s in enumerate((0.5, 1.0))],
]


REPLICATE_STRIDE = 20  # lab seed of replicate r (0, 1, ...) of a trial: its seed + 20 r
assert max(t[3] for t in TRIALS) < REPLICATE_STRIDE, "trial seeds must stay below REPLICATE_STRIDE"


def trial_list(replicates=1) -> list:
    """TRIALS with ``replicates`` synthetic labs per effect trial. Replicate r >= 1 of trial NAME
    is NAME#(r + 1) on lab seed seed + REPLICATE_STRIDE r (its specimens' realisations,
    ``synth.specimen_seed``, are then new too); controls and the unlisted cause run once. The
    first replicate of every trial is the trial itself, so a table with more labs keeps the old rows."""
    if not isinstance(replicates, int) or not 1 <= replicates <= 10:
        raise ParameterError(f"--replicates {replicates!r}: valid range 1-10 (synthetic labs per effect trial)")
    out = list(TRIALS)
    for r in range(1, replicates):
        out += [(f"{name}#{r + 1}", eff, withhold, seed + REPLICATE_STRIDE * r)
                for name, eff, withhold, seed in TRIALS if _kind(name) == "effect"]
    return out


def lab_of(name) -> int:
    """Which synthetic lab (1, 2, ...) a trial name is: NAME#k is lab k, NAME lab 1."""
    return int(name.rsplit("#", 1)[1]) if "#" in name else 1


def _kind(name):
    return "control" if name.startswith("control") else "unlisted" if name.startswith("unlisted") else "effect"


def design_plan(strengths=(0.5, 1.0), lhs_points=None, effect_seeds=3, effect_seed_start=0) -> Plan:
    """The design every trial's diagnosis shares (it depends on knobs and candidates only)."""
    from . import effects as fx
    return Plan(["stiffness", "shear_ratio", "tensile", "cohesion", "friction"], fx.candidates(), 1, None,
                strengths=strengths, lhs_points=lhs_points, effect_seeds=effect_seeds,
                effect_seed_start=effect_seed_start)


def run(sim, out, verify_seeds=0, only=None, command="", rock="kirchberg", tests="standard", strengths=(0.5, 1.0),
        lhs_points=None, effect_seeds=3, effect_seed_start=0, specimens=SPECIMENS, knob_bound="design",
        emulator_sd="include", noise_pool="observable", sim_sd="pooled", identify=False, identify_draws=0, replicates=1,
        split="fixed", noise_corr="none", progress=print) -> list:
    """Every trial (``only``: those named), the table at ``out`` and ``trials.json`` beside it.
    ``split``: "fixed" withholds each trial's ``TRIALS`` selector; "shows-most" withholds, for an
    effect trial, the regime where its hidden effect at its strength shows most before any lab
    value is seen (``regime``: the largest noise-free gap before over ``regime.REGIMES``, from the
    shared design runs), the controls and the unlisted cause keeping theirs."""
    if split not in SPLITS:
        raise ParameterError(f"--split {split!r}: valid: {', '.join(SPLITS)}")
    t0 = time.time()
    every = trial_list(replicates)
    if only is not None and set(only) - {t[0] for t in every}:
        raise ParameterError(f"--trials: unknown {sorted(set(only) - {t[0] for t in every})}; valid: "
                             f"{', '.join(t[0] for t in every)}")
    trials = [t for t in every if only is None or t[0] in only]
    cond_rows = synth.parse_tests(tests)
    # warm the simulator's cache in two big batches (every run side by side): the design of the
    # diagnosis (the same for every trial: it depends on knobs and candidates only) and the synthetic labs
    plan = design_plan(strengths, lhs_points, effect_seeds, effect_seed_start)
    sim.observe([p for _, _, p in plan.design_points(HALF_WIDTH)], cond_rows, allow_failed=True)
    from .simulators import point
    sim.observe([point(effects=e, seed=synth.specimen_seed(s, j)) for _, e, _, s in trials for j in range(specimens)],
                cond_rows, allow_failed=True)
    results = []
    folder = pathlib.Path(out).with_suffix("")
    opts = {"knob_bound": knob_bound, "emulator_sd": emulator_sd, "noise_pool": noise_pool, "sim_sd": sim_sd,
            "noise_corr": noise_corr}
    design = {"strengths": strengths, "lhs_points": lhs_points, "effect_seeds": effect_seeds,
              "effect_seed_start": effect_seed_start}
    regimes = {}  # (effect, strength) -> {regime: noise-free gap before}, computed once per run
    settings = [type(sim).__name__, getattr(sim, "rock", None), str(getattr(sim, "resolution", None)),
                str(getattr(sim, "cache", None)), rock, tests, specimens, design, opts, verify_seeds, identify,
                identify_draws, split, _code_digest()]
    for name, eff, withhold, seed in trials:
        hidden = next(iter(eff), None)
        path = folder / f"{name.replace(':', '_').replace('@', '_').replace('#', '_lab')}.json"
        resume_key = wall.memo_key([*settings, name, eff, withhold, seed])
        res = _finished(path, resume_key)
        if res is not None:  # this trial's diagnosis, by this code with these settings, finished before
            withhold = res["withheld_selector"]
            if res.get("regime_gaps"):
                regimes.setdefault((hidden, eff[hidden]), res["regime_gaps"])
            progress(f"{name}: resumed from {path}")
        else:
            if split == "shows-most" and _kind(name) == "effect":
                key = (hidden, eff[hidden])
                if key not in regimes:
                    regimes[key] = regime.regime_gaps(sim, cond_rows, design, *key, specimens, **opts)
                    progress(f"{hidden}@{eff[hidden]:g}: noise-free gaps before "
                             + ", ".join(f"{k} {fmt(v)}" for k, v in regimes[key].items()))
                withhold = regime.shows_most(regimes[key])
            rows = synth.synthesize(sim, rock, tests, eff, seed, specimens=specimens)
            for r in rows:  # as gap diagnose reads them from a CSV: no hidden-effect note, specimens merged
                r["note"] = ""
            rows = data.merge_repeats(rows)
            cal, held = data.split([dict(r) for r in rows], withhold)
            res = diagnose(sim, cal, held, verify_seeds=verify_seeds, **design, truth=(hidden, eff.get(hidden, 0.0)),
                           **opts, identify=identify, identify_draws=identify_draws, progress=lambda m: None)
            res["twins_resume_key"] = resume_key
            res["regime_gaps"] = regimes.get((hidden, eff.get(hidden))) if split == "shows-most" else None
            # json as written, so that a resumed trial reads exactly what a fresh one computed
            res = json.loads(json.dumps(res, default=str))
            folder.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, json.dumps(res, indent=1))
        top = res["ranking"][0]["effect"]
        right = next((c for c in res["ranking"] if c["effect"] == hidden), None)
        row = {"trial": name, "lab": lab_of(name), "kind": _kind(name), "hidden": hidden, "strength": eff.get(hidden),
               "withheld": withhold,
               "regime_gaps": res.get("regime_gaps"),
               "verdict": res["verdict"], "top": top, "ranked_first": top == hidden,
               "rank_of_hidden": None if right is None else 1 + [c["effect"] for c in res["ranking"]].index(hidden),
               "gap_before_cal": res["gap_before"]["calibration"], "gap_before_withheld": res["gap_before"]["withheld"],
               "gap_after_withheld": res["gap_after"]["withheld"], "chosen": res["gap_after"]["effect"],
               "right_effect_withheld_gap": None if right is None else right["withheld_gap"],
               "right_effect_strength": None if right is None else right["strength"],
               "delta_aic_top": res["ranking"][0]["delta_aic_vs_baseline"], "p_baseline": res["baseline"]["p_value"]}
        g0, g1 = row["gap_before_withheld"], row["right_effect_withheld_gap"]
        row["right_effect_shrinkage"] = None if g1 is None or not g0 else 1 - g1 / g0
        tr = res.get("truth") or {}
        row["truth_withheld_gap"] = tr.get("withheld")
        row["truth_calibration_gap"] = tr.get("calibration")
        # could a perfect diagnosis meet the shrinkage criterion? its withheld gap is the truth's
        row["shrink_attainable"] = (None if row["kind"] != "effect" or tr.get("withheld") is None else
                                    bool(tr["withheld"] <= min(0.3 * g0, 1.5)))
        # could a perfect diagnosis rank it first? separability on this trial's calibration rows
        ident = res.get("identifiability") or {}
        sep = next((t for t in ident.get("table", []) if row["kind"] == "effect" and t["effect"] == hidden
                    and abs(t["strength"] - row["strength"]) < 1e-9), None)
        row["separability"] = None if sep is None else {
            "p_detect": sep["rivals"]["baseline"]["p_beats"], "closest": sep["closest"],
            "p_beats_closest": sep["rivals"][sep["closest"]]["p_beats"] if sep["closest"] else None}
        mc = ident.get("rank_first") if row["kind"] == "effect" else None
        row["p_first_emulated"] = None if mc is None else mc["p_first"]
        row["identify_draws"] = None if mc is None else mc["draws"]
        row["emulated_strength"] = None if mc is None else (mc.get("strength_fitted") or {}).get("median")
        results.append(row)
        progress(f"{name}: {res['verdict']}, top {top}, withheld gap {g0:.2f} -> "
                 f"{'-' if g1 is None else f'{g1:.2f}'}")
    atomic_write_text(pathlib.Path(out), table(results, type(sim).__name__, command, time.time() - t0, strengths,
                                               plan.as_dict(), specimens, emulator_sd, cond_rows, noise_pool, sim_sd,
                                               split, noise_corr))
    atomic_write_text(folder / "trials.json", json.dumps(results, indent=1))
    return results


def _code_digest() -> str:
    """The code a twin trial's result rests on: the diagnosis's fits (``diagnose.fits_code``) and
    this module and ``regime``, which choose the withheld rows and build the row."""
    here = pathlib.Path(__file__).parent
    return fits_code() + hashlib.sha1(b"".join((here / f).read_bytes() for f in ("twins.py", "regime.py",
                                                                                 "synth.py"))).hexdigest()[:12]


def _finished(path, key):
    """The diagnosis a trial's file holds if an earlier run wrote it with the same resume key
    (same simulator, cache, settings, trial and code), else None: an interrupted table resumes at
    the first trial it had not finished; any change of settings or code diagnoses again."""
    try:
        res = json.loads(pathlib.Path(path).read_text())
    except (OSError, ValueError):
        return None
    return res if isinstance(res, dict) and res.get("twins_resume_key") == key else None


def _split_text(results) -> str:
    """The header's sentence on ``--split shows-most``: each effect's regime and its noise-free gaps."""
    seen = {}
    for r in results:
        if r.get("regime_gaps"):
            seen.setdefault(f"{r['hidden']}@{r['strength']:g}", (r["withheld"], r["regime_gaps"]))

    def tie(gaps):
        share = regime.runner_up_share(gaps)
        near = share is not None and share >= regime.NEAR_TIE
        return f", a near tie: the runner-up at {share:.2f} of it" if near else ""
    per = "; ".join(f"{k}: `{w}` (" + ", ".join(f"{reg.replace('test=', '')} {fmt(g)}" for reg, g in gaps.items())
                    + tie(gaps) + ")" for k, (w, gaps) in seen.items())
    return ("Withheld rows (`--split shows-most`, `taichi_rock.gap.regime`): for each hidden effect and strength "
            "the regime where it shows most, chosen before any lab value is seen: the largest gap the calibrated "
            "baseline leaves on a regime's rows when the lab is the effect's own design realisations without "
            f"noise (the criterion needs >= {regime.ATTAINABLE_G:.1f}); controls and the unlisted cause withhold "
            f"`{HIGH_S3}`; a runner-up at >= {regime.NEAR_TIE:.2f} of the largest gap is marked a near tie (a small "
            f"change of the design can move such a split). {per}.")


def _sep(sep):
    if not sep:
        return "-"
    return f"{fmt(sep['p_detect'])} / {sep['closest']} ({fmt(sep['p_beats_closest'])})"


def _rms_of(rows, key):
    """RMS of a per-trial gap over the trials that have it (None if none)."""
    xs = [float(r[key]) for r in rows if r.get(key) is not None]
    return rms(xs) if xs else None


def rate_ci(k, n, confidence=0.95):
    """Clopper-Pearson interval of a share k / n (scipy's exact binomial test); None for n = 0."""
    if not n:
        return None
    from scipy.stats import binomtest
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return [float(ci.low), float(ci.high)]


def _shrunk(r) -> bool:
    """The shrinkage criterion: the right effect cuts the withheld gap by >= 70 % and to <= 1.5."""
    return (r["right_effect_shrinkage"] is not None and r["right_effect_shrinkage"] >= 0.7
            and r["right_effect_withheld_gap"] <= 1.5)


def _median_ratio(rows, key):
    """Median over the effect trials of a fitted strength / the hidden one (None if none has it)."""
    xs = [r[key] / r["strength"] for r in rows if r.get(key) is not None and r.get("strength")]
    return float(np.median(xs)) if xs else None


def _median_by_strength(rows, key):
    """{hidden strength: median of a fitted strength} over the effect trials that have it. (Per
    strength: a fit drawn to the middle of the range overshoots at 0.5 and undershoots at 1, which
    a median of ratios over both would hide.)"""
    out = {}
    for h in sorted({r["strength"] for r in rows if r.get("strength")}):
        xs = [r[key] for r in rows if r.get("strength") == h and r.get(key) is not None]
        if xs:
            out[h] = float(np.median(xs))
    return out


def summary(results) -> dict:
    eff = [r for r in results if r["kind"] == "effect"]
    ctl = [r for r in results if r["kind"] == "control"]
    unl = [r for r in results if r["kind"] == "unlisted"]
    ok_shrink = [r for r in eff if _shrunk(r)]
    first = sum(r["ranked_first"] for r in eff)
    by_lab = {}
    for r in eff:  # one pass, labs in order
        b = by_lab.setdefault(lab_of(r.get("trial", "")), {"effect_trials": 0, "ranked_first": 0,
                                                           "shrink_criterion_met": 0})
        b["effect_trials"] += 1
        b["ranked_first"] += bool(r["ranked_first"])
        b["shrink_criterion_met"] += _shrunk(r)
    by_lab = dict(sorted(by_lab.items()))
    return {"effect_trials": len(eff), "ranked_first": first, "ranked_first_ci95": rate_ci(first, len(eff)),
            "by_lab": by_lab, "shrink_criterion_met": len(ok_shrink),
            "shrink_attainable": sum(bool(r.get("shrink_attainable")) for r in eff),
            "shrink_met_where_attainable": sum(bool(r.get("shrink_attainable")) for r in ok_shrink),
            "expected_ranked_first": (sum(r["p_first_emulated"] for r in eff)
                                      if eff and all(r.get("p_first_emulated") is not None for r in eff) else None),
            "identify_draws": next((r["identify_draws"] for r in eff if r.get("identify_draws")), None),
            "strength_ratio_median": {"fitted": _median_ratio(eff, "right_effect_strength"),
                                      "emulated": _median_ratio(eff, "emulated_strength"),
                                      "fitted_below": sum(r["right_effect_strength"] < r["strength"] for r in eff
                                                          if r.get("right_effect_strength") is not None)},
            "strength_median_by_hidden": {"fitted": _median_by_strength(eff, "right_effect_strength"),
                                          "emulated": _median_by_strength(eff, "emulated_strength")},
            "truth_calibration_rms": {"effects": _rms_of(eff, "truth_calibration_gap"),
                                      "controls": _rms_of(ctl, "truth_calibration_gap")},
            "controls": len(ctl), "controls_no_gap": sum(r["verdict"] == "no significant gap" for r in ctl),
            "unlisted": len(unl), "unlisted_not_confident": sum(r["verdict"] in ("unexplained", "ambiguous", "no significant gap")
                                                                for r in unl)}


def _strength_lines(s) -> list:
    """The summary's line on the right effect's fitted strength (none without fitted strengths)."""
    ratio, by = s["strength_ratio_median"], s["strength_median_by_hidden"]
    if ratio["fitted"] is None:
        return []
    emulated = by["emulated"]
    per = ", ".join(f"at hidden {h:g}: **{v:.2f}**" + (
        "" if h not in emulated else
        f" (in the emulator's own world, fitted to the noisy copies of each truth: {emulated[h]:.2f})")
        for h, v in by["fitted"].items())
    return [f"- the right effect's fitted strength / the hidden one, median over the effect trials: "
            f"**{ratio['fitted']:.2f}** ({ratio['fitted_below']} of {s['effect_trials']} below); median fitted "
            f"strength {per}"]


def table(results, simulator, command, wall, strengths=(0.5, 1.0), plan=None, specimens=1, emulator_sd=None,
          rows=None, noise_pool="observable", sim_sd="pooled", split="fixed", noise_corr="none") -> str:
    s = summary(results)
    rows = synth.parse_tests("standard") if rows is None else rows
    per_test = {}  # test -> its observables, in order (dict keys as an ordered set)
    for r in rows:
        per_test.setdefault(r["test"], {})[r["observable"]] = None
    observed = "; ".join(f"{t}: {', '.join(o)}" for t, o in per_test.items())
    tc = s["truth_calibration_rms"]
    L = ["# Gap diagnosis: twin experiments", "",
         f"Generated by `{command or 'taichi-rock gap twins'}` ({simulator}, {wall:.0f} s wall). Synthetic lab data: "
         f"the simulator with the hidden effect on {specimens} realisation(s) per condition (1000 + seed, 2000 + seed, "
         "...), each plus lab-like noise, the diagnosis seeing their mean "
         "(`taichi_rock.gap.synth`), tests ucs, brazilian, cstbd (theta 0), triaxial s3 = 10/20/30 MPa "
         f"({len(rows)} rows; {observed}); `gap diagnose` is not told the effect. Gap = RMS of standardised residuals (noise floor 1.0). "
         f"Emulator design strengths: {', '.join(map(str, strengths))} (linear in between)"
         + (f"; the emulator is a regression over {plan['noise_seeds']} baseline realisations, a Latin hypercube of "
            f"{plan['lhs_points']} knob settings and {plan['effect_seeds']} realisations per candidate and strength"
            f"{effect_seed_text(plan)} (`taichi_rock.gap.diagnose`)" if plan else "") + "."
         + ("" if split == "fixed" else " " + _split_text(results)), "",
         f"- hidden effect ranked first: **{s['ranked_first']} of {s['effect_trials']}** effect trials "
         f"(criterion >= 80 %)" + ("" if s["expected_ranked_first"] is None else
                                   f"; attainable (the same fits on {s['identify_draws']} noisy copies of each truth "
                                   "drawn from the emulator, `taichi_rock.gap.identify`): "
                                   f"**{s['expected_ranked_first']:.1f} of {s['effect_trials']}** expected"),
         *([] if len(s["by_lab"]) < 2 else [
             f"- over {len(s['by_lab'])} synthetic labs per effect trial (`--replicates`): ranked first "
             + ", ".join(f"{b['ranked_first']} of {b['effect_trials']} in lab {k}" for k, b in s["by_lab"].items())
             + f"; the share {100 * s['ranked_first'] / s['effect_trials']:.0f} %, 95 % interval "
             f"{100 * s['ranked_first_ci95'][0]:.0f}-{100 * s['ranked_first_ci95'][1]:.0f} % (Clopper-Pearson); "
             "shrinkage criterion met " + ", ".join(f"{b['shrink_criterion_met']} of {b['effect_trials']} in lab {k}"
                                                   for k, b in s["by_lab"].items())]),
         f"- withheld gap reduced >= 70 % and to <= 1.5 x noise floor by the right effect: "
         f"**{s['shrink_criterion_met']} of {s['effect_trials']}**; attainable at all (the truth itself, emulated "
         f"at the preset knobs with the hidden effect at its strength, has a withheld gap <= 0.3 x before and <= "
         f"1.5): **{s['shrink_attainable']} of {s['effect_trials']}**, met in {s['shrink_met_where_attainable']} "
         "of those",
         *_strength_lines(s),
         f"- controls (no hidden effect) with verdict 'no significant gap': **{s['controls_no_gap']} of {s['controls']}** "
         "(criterion >= 4 of 5)",
         f"- hidden effect not in the candidate list, verdict not a confident wrong 'explained': "
         f"**{s['unlisted_not_confident']} of {s['unlisted']}**",
         f"- the known answer's calibration gap, RMS over the effect trials / the controls (a perfect diagnosis "
         f"scores 1): {fmt(tc['effects'])} / {fmt(tc['controls'])}"
         + ("" if emulator_sd is None else f" (the emulator's own variance in every z: `--emulator-sd {emulator_sd}`)")
         + ("" if noise_pool == "observable" else "; the realisation sd pooled per observable within each test "
            "(`--noise-pool test`)")
         + ("" if sim_sd == "pooled" else "; a model with an effect judged against the realisation sd of that "
            "effect's own design runs (`--sim-sd per-effect`)")
         + ("" if noise_corr == "none" else "; the z of the observables of one run correlated as the design's "
            "realisations are, in every fit, deviance and noisy copy (`--noise-corr within-run`)"),
         "",
         "| trial | withheld | verdict | ranked first | rank of hidden | Delta AIC (top) | gap cal. | gap withheld "
         "before | after (chosen) | after (right effect) | shrinkage (right effect) | truth: gap cal. / withheld | "
         "separable: P(beats baseline) / closest rival (P(beats it)) | P(first), emulated | "
         "right effect's strength: fitted / emulated |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    f = fmt

    def pct(x):
        return "-" if x is None else f"{100 * x:.0f} %"
    for r in results:
        L.append(f"| {r['trial']} | `{r['withheld']}` | {r['verdict']} | {r['top']} | {r['rank_of_hidden'] or '-'} | "
                 f"{r['delta_aic_top']:+.1f} | {f(r['gap_before_cal'])} | {f(r['gap_before_withheld'])} | "
                 f"{f(r['gap_after_withheld'])} ({r['chosen']}) | {f(r['right_effect_withheld_gap'])} | "
                 f"{pct(r['right_effect_shrinkage'])} | {f(r.get('truth_calibration_gap'))} / "
                 f"{f(r.get('truth_withheld_gap'))} | {_sep(r.get('separability'))} | {f(r.get('p_first_emulated'))} | "
                 f"{f(r.get('right_effect_strength'))} / {f(r.get('emulated_strength'))} |")
    if any(r.get("separability") for r in results):
        L += ["", "Separable: for the hidden effect at its strength as the truth, noise-free data fitted by the "
              "recalibrated baseline and by every other candidate on the trial's calibration rows; P = the chance "
              "that the truth's deviance is the smaller, Phi(lambda / (2 sqrt(chi2))) (`taichi_rock.gap.identify`). "
              "P(first), emulated: the share of noisy copies of the truth in which the diagnosis's own fits rank "
              "the hidden effect first. Right effect's strength: its fit to the trial's lab data / the median of "
              "its fits to those noisy copies (a fit without bias in its own world gives the hidden strength)."]
    return "\n".join(L) + "\n"

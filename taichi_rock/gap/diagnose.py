"""The gap diagnosis: noise floor, baseline calibration, where the gap lies, which effect
explains it, and how far it shrinks on the calibration and the withheld rows.

Statistics (all on ln values; every row i has a lab sd s_lab,i of ln(value) and a simulated
sd s_sim,i over seeds; z_i = (ln sim_i - ln lab_i) / sqrt(s_lab,i^2 + s_sim,i^2); for a
censored lab row (a run-out, a lower bound) z_i = min(z_i, 0)):

* **Emulator** (separable, linear in the knobs): ln y(theta, e, s) = ybar + J theta +
  D_e(s). ybar: mean over the noise-floor seeds of the baseline; J: forward differences
  of ln y in the log knob factors theta (step ``h``), D_e(s): the change of ln y when effect
  e is switched on at strength s, piecewise linear through the design strengths (D_e(0) =
  0). J and D_e come from runs with seed 0 against the seed-0 baseline (common random
  numbers: the realisation noise cancels in the differences). The emulator is checked
  against real runs at the refitted points (``verify``).
* **Fits** by ``scipy.optimize.least_squares`` (bounded: |theta| <= 2.5, s in [0, 1]),
  several starts in s. Gap = RMS of z. A perfect model with the stated noise has E[z^2] = 1:
  that is the **noise floor** (1.0 in these units; in relative units it is RMS of the
  combined sd, reported beside it).
* **Score**: AIC = chi^2_min + 2 k (k = knobs + 1 per effect) on the calibration rows, and
  leave-one-out cross-validation (mean z^2 of each calibration row predicted by a fit
  without it) beside it. Ranking by AIC.
* **Verdict**: the best real (non-placebo) effect is *significant* if the likelihood-ratio
  test against the baseline (chi^2_base - chi^2_effect ~ chi^2(1)) gives p < ``alpha``
  after a Bonferroni correction for the number of candidates. "explained": significant
  and better than the placebo by Delta AIC >= 2, with no other real effect within Delta
  AIC < 2 ("ambiguous" if there is one). "unexplained": the baseline's chi^2 shows a gap
  (p < ``alpha``, n - k_base dof) or the best effect is significant but no better than the
  placebo. Otherwise "no significant gap".
"""
from __future__ import annotations

import math
import time

import numpy as np
from scipy import optimize, stats

from . import effects as fx
from .data import sigma_ln
from .simulators import point

BOUND = 2.5  # |ln factor| of a knob: x/ 12 (the preset is a calibrated starting point)
KNOB_BOUND = {"creep_rate": math.log(1e4)}  # a rate spans decades


def default_knobs(rows):
    """One knob per observable family present in the calibration rows."""
    obs = {r["observable"] for r in rows}
    tests = {r["test"] for r in rows}
    k = []
    if "lifetime" in obs:  # creep: the law's rate and stress sensitivity; strengths cancel in the load ratio
        k += ["creep_rate", "creep_sensitivity"]
        if obs == {"lifetime"}:
            return k
    if "youngs_modulus" in obs:
        k.append("stiffness")
    if "poisson_ratio" in obs:
        k.append("shear_ratio")
    if obs & {"tensile_strength", "K_Ic"}:
        k.append("tensile")
    if obs & {"peak_axial_stress", "K_IIc", "volumetric_reversal_stress"}:
        k.append("cohesion")
    if "triaxial" in tests and len({r["s3_pa"] for r in rows if r["test"] == "triaxial"} - {0.0, None}) >= 1:
        k.append("friction")
    return k


class Plan:
    """Which simulator points the diagnosis needs, trimmed to the run budget."""

    def __init__(self, knobs, candidates, n_conditions, budget, noise_seeds=3, strengths=(0.5, 1.0), verify_seeds=2,
                 iterations=0):
        self.knobs, self.candidates = list(knobs), list(candidates)
        self.iterations = int(iterations)
        self.noise_seeds, self.strengths, self.verify_seeds = int(noise_seeds), tuple(strengths), int(verify_seeds)
        per = max(n_conditions, 1)

        def runs():
            n = self.noise_seeds + len(self.knobs) + len(self.candidates) * len(self.strengths)
            return per * (n + 2 * self.verify_seeds + self.iterations * (1 + len(self.knobs)))
        # trim in this order until it fits: verification seeds, noise seeds (>= 2), strengths (keep 1.0)
        while budget is not None and runs() > budget:
            if self.verify_seeds > 1:
                self.verify_seeds -= 1
            elif self.noise_seeds > 2:
                self.noise_seeds -= 1
            elif len(self.strengths) > 1:
                self.strengths = (self.strengths[-1],)
            elif self.verify_seeds > 0:
                self.verify_seeds = 0
            else:
                break
        self.runs = runs()
        self.fits = budget is None or self.runs <= budget

    def design_points(self, h):
        pts = [("noise", None, point(seed=s)) for s in range(self.noise_seeds)]
        for i, k in enumerate(self.knobs):
            pts.append(("knob", k, point(factors={k: math.exp(h)})))
        for e in self.candidates:
            for s in self.strengths:
                pts.append(("effect", (e, s), point(effects={e: s})))
        return pts

    def as_dict(self):
        return {"knobs": self.knobs, "candidates": self.candidates, "noise_seeds": self.noise_seeds,
                "strengths": list(self.strengths), "verify_seeds": self.verify_seeds, "iterations": self.iterations,
                "runs": self.runs,
                "fits_budget": self.fits}


class Emulator:
    def __init__(self, ids, ybar, sd_sim, J, deltas, strengths):
        self.ids, self.ybar, self.sd_sim, self.J = list(ids), ybar, sd_sim, J
        self.deltas, self.strengths = deltas, (0.0, *strengths)
        self.centre = np.zeros(J.shape[1])  # log knob factors where J was taken (moved by recentre)

    def recentre(self, centre, y_centre, J, seed_offset):
        """Gauss-Newton step of the emulator: J re-taken at ``centre`` (seed 0), the seed-mean
        offset of the noise floor kept; the effect changes D_e stay those measured at the preset."""
        self.centre, self.J = np.asarray(centre, float), J
        self.ybar = y_centre + seed_offset

    def delta(self, effect, s):
        if effect is None or s <= 0:
            return np.zeros(len(self.ids))
        tab = np.vstack([np.zeros(len(self.ids)), *self.deltas[effect]])
        return np.array([np.interp(s, self.strengths, tab[:, i]) for i in range(len(self.ids))])

    def ln(self, theta, effect=None, s=0.0):
        return self.ybar + self.J @ (np.asarray(theta, float) - self.centre) + self.delta(effect, s)

    def signature(self, effect):
        """Change of ln y at strength 1 (the largest design strength)."""
        return self.deltas[effect][-1]


SD_FLOOR = 0.005  # 0.5 %: below this the seed spread of a few seeds is not resolved


def pooled_sd(noise, observables):
    """Simulated sd of ln y over seeds, pooled over the rows of one observable (e.g. the
    triaxial peaks at every s3 share one relative spread): n_seeds - 1 dof per row."""
    var = noise.var(axis=0, ddof=1)
    obs = np.array(observables)
    out = np.empty(len(obs))
    for o in set(observables):
        sel = obs == o
        out[sel] = math.sqrt(float(np.mean(var[sel])))
    return np.maximum(out, SD_FLOOR)


def z_scores(ln_sim, ln_lab, sd, censored):
    z = (ln_sim - ln_lab) / sd
    return np.where(censored, np.minimum(z, 0.0), z)


def rms(z):
    return float(np.sqrt(np.mean(np.square(z)))) if len(z) else float("nan")


class Fitter:
    """Least-squares fits of (theta, s) on a subset of rows through the emulator."""

    def __init__(self, em: Emulator, rows, sd_lab, knobs=()):
        idx = {i: k for k, i in enumerate(em.ids)}
        self.bound = np.array([KNOB_BOUND.get(k, BOUND) for k in knobs]) if len(knobs) else BOUND * np.ones(
            em.J.shape[1])
        self.em = em
        self.sel = np.array([idx[r["id"]] for r in rows], int)
        self.lab = np.log([r["value"] for r in rows])
        self.cens = np.array([bool(r["censored"]) for r in rows])
        self.sd = np.sqrt(np.square(sd_lab) + np.square(em.sd_sim[self.sel]))

    def z(self, theta, effect=None, s=0.0, keep=None):
        z = z_scores(self.em.ln(theta, effect, s)[self.sel], self.lab, self.sd, self.cens)
        return z if keep is None else z[keep]

    def fit(self, effect=None, keep=None):
        nk = self.em.J.shape[1]
        best = None
        starts = [0.0] if effect is None else [0.15, 0.5, 0.9]
        for s0 in starts:
            if effect is None:
                x0, lo, hi = np.clip(self.em.centre, -self.bound, self.bound), -self.bound, self.bound
                res = optimize.least_squares(lambda x: self.z(x, keep=keep), x0, bounds=(lo, hi))
                theta, s = res.x, 0.0
            else:
                x0 = np.append(np.clip(self.em.centre, -self.bound, self.bound), s0)
                lo, hi = np.append(-self.bound, 0.0), np.append(self.bound, 1.0)
                res = optimize.least_squares(lambda x: self.z(x[:nk], effect, x[nk], keep=keep), x0, bounds=(lo, hi),
                                             diff_step=1e-4)
                theta, s = res.x[:nk], float(res.x[nk])
            chi2 = float(np.sum(np.square(self.z(theta, effect, s, keep))))
            if best is None or chi2 < best[2] - 1e-12:
                best = (theta, s, chi2)
        return best

    def loo(self, effect=None):
        n = len(self.sel)
        errs = []
        for i in range(n):
            keep = np.arange(n) != i
            theta, s, _ = self.fit(effect, keep)
            errs.append(float(self.z(theta, effect, s)[i] ** 2))
        return float(np.mean(errs))


def diagnose(sim, cal_rows, withheld, budget=None, candidates=None, knobs=None, h=0.15, noise_seeds=3,
             strengths=(0.5, 1.0), verify_seeds=2, alpha=0.05, iterations=0, progress=print):
    """Run the whole diagnosis; returns the result dict (``diagnosis.json``)."""
    t0 = time.time()
    candidates = list(candidates or fx.candidates())
    knobs = list(knobs or default_knobs(cal_rows))
    bad = [k for k in knobs if k not in sim.knobs]
    if bad:
        raise ValueError(f"knobs {bad} not offered by the simulator ({sim.knobs})")
    all_rows = list(cal_rows) + list(withheld.conditions)
    ids = [r["id"] for r in all_rows]
    n_cond = len({(r["test"], r.get("s3_pa"), r.get("load_ratio"), r.get("theta_deg"), r["observable"] == "K_IIc")
                  for r in all_rows})
    plan = Plan(knobs, candidates, n_cond, budget, noise_seeds, strengths, verify_seeds, iterations)
    pts = plan.design_points(h)
    predicted = sim.predict_wall_s([p for _, _, p in pts], all_rows,
                                   extra_points=2 * plan.verify_seeds + plan.iterations * (1 + len(knobs)))
    progress(f"gap diagnose: {len(cal_rows)} calibration rows, {len(withheld)} withheld, knobs {knobs}, "
             f"{len(candidates)} candidates; plan {plan.runs} runs (budget {budget}, runs already in the cache "
             f"are reused); predicted wall time {predicted:.0f} s")
    if not plan.fits:
        raise ValueError(f"budget {budget} runs is too small: the smallest plan needs {plan.runs} "
                         f"({n_cond} runs per parameter set)")
    vals = sim.observe([p for _, _, p in pts], all_rows)
    Y, noise = {}, []
    for (kind, what, _), v in zip(pts, vals):
        y = np.log([v[i] for i in ids])
        if kind == "noise":
            noise.append(y)
        else:
            Y[(kind, what)] = y
    noise = np.array(noise)
    ybar, sd_sim = noise.mean(axis=0), pooled_sd(noise, [r["observable"] for r in all_rows])
    y0 = noise[0]
    J = np.column_stack([(Y[("knob", k)] - y0) / h for k in knobs]) if knobs else np.zeros((len(ids), 0))
    deltas = {e: [Y[("effect", (e, s))] - y0 for s in plan.strengths] for e in candidates}
    em = Emulator(ids, ybar, sd_sim, J, deltas, plan.strengths)
    sd_lab_cal = np.array([sigma_ln(r) for r in cal_rows])
    fit = Fitter(em, cal_rows, sd_lab_cal, knobs)
    n, kb = len(cal_rows), len(knobs)
    # where the gap lies: at the preset and after calibrating the baseline
    z_preset = fit.z(np.zeros(kb))  # (before any recentring: J at the preset)
    th_b, _, chi2_b = fit.fit()
    for it in range(plan.iterations):  # Gauss-Newton: re-take the knob Jacobian at the fitted baseline
        c = np.array(th_b, float)
        pts_c = [point(factors=_factors(knobs, c))] + [point(factors=_factors(knobs, c + h * np.eye(kb)[i]))
                                                       for i in range(kb)]
        vc = [np.log([v[i] for i in ids]) for v in sim.observe(pts_c, all_rows)]
        em.recentre(c, vc[0], np.column_stack([(vc[i + 1] - vc[0]) / h for i in range(kb)]), ybar - y0)
        th_b, _, chi2_b = fit.fit()
        progress(f"  iteration {it + 1}: baseline chi2 {chi2_b:.2f} at factors "
                 f"{ {k: round(v, 3) for k, v in _factors(knobs, th_b).items()} }")
    z_base = fit.z(th_b)
    dof = max(n - kb, 1)
    p_base = float(stats.chi2.sf(chi2_b, dof))
    preset_p = float(stats.chi2.sf(float(np.sum(z_preset ** 2)), n))
    kind = ("none" if preset_p >= alpha else "parametric") if p_base >= alpha else "structural"
    # candidates
    cand = []
    for e in candidates:
        th, s, chi2 = fit.fit(e)
        cand.append({"effect": e, "strength": s, "theta": th, "chi2": chi2, "aic": chi2 + 2 * (kb + 1),
                     "cv": fit.loo(e) if n > kb + 2 else None})
    cand.sort(key=lambda c: c["aic"])
    base_aic = chi2_b + 2 * kb
    base_cv = fit.loo() if n > kb + 1 else None
    best = cand[0]
    placebo = next((c for c in cand if c["effect"] == "placebo"), None)
    real = [c for c in cand if c["effect"] != "placebo"]
    # likelihood-ratio test of the best real effect against the baseline (1 extra parameter),
    # Bonferroni-corrected for the number of candidates tried
    r1 = real[0] if real else None
    p_effect = float(stats.chi2.sf(max(chi2_b - r1["chi2"], 0.0), 1)) * len(candidates) if r1 else 1.0
    beats_placebo = r1 is not None and (placebo is None or r1["aic"] <= placebo["aic"] - 2)
    if r1 is not None and p_effect < alpha and beats_placebo:
        verdict = "ambiguous" if len(real) > 1 and real[1]["aic"] - r1["aic"] < 2 else "explained"
    elif p_base < alpha or (r1 is not None and p_effect < alpha):
        verdict = "unexplained"
    else:
        verdict = "no significant gap"
    chosen = r1
    progress(f"  baseline chi2 {chi2_b:.2f} (p {p_base:.3g}, {kind}); best {best['effect']} (dAIC vs baseline "
             f"{best['aic'] - base_aic:+.2f}); verdict {verdict}")
    # verification runs: baseline fit and the chosen effect's fit, real simulator, several seeds
    verified = {}
    if plan.verify_seeds and chosen is not None:
        vp = []
        for s in range(plan.verify_seeds):
            vp.append(("baseline", point(factors=_factors(knobs, th_b), seed=s)))
            vp.append(("chosen", point(factors=_factors(knobs, chosen["theta"]),
                                       effects={chosen["effect"]: chosen["strength"]} if chosen["strength"] > 0 else {},
                                       seed=s)))
        vv = sim.observe([p for _, p in vp], all_rows)
        for (label, _), v in zip(vp, vv):
            verified.setdefault(label, []).append(np.log([v[i] for i in ids]))
    # scores on the withheld rows: every candidate, once
    wid = [r["id"] for r in withheld.conditions]
    widx = np.array([ids.index(i) for i in wid], int)

    def scorer(wrows):
        lab = np.log([r["value"] for r in wrows])
        cens = np.array([bool(r["censored"]) for r in wrows])
        sd = np.sqrt(np.square([sigma_ln(r) for r in wrows]) + np.square(sd_sim[widx]))
        out = {"baseline": z_scores(em.ln(th_b)[widx], lab, sd, cens)}
        for c in cand:
            out[c["effect"]] = z_scores(em.ln(c["theta"], c["effect"], c["strength"])[widx], lab, sd, cens)
        ver = {lab_: [z_scores(y[widx], lab, sd, cens) for y in ys] for lab_, ys in verified.items()}
        return out, ver, [r["value"] for r in wrows], [sigma_ln(r) for r in wrows]

    wz, wver, wvals, wsd_lab = withheld.score(scorer, who="gap.diagnose")
    ver_cal = {lab_: [rms(z_scores(y[fit.sel], fit.lab, fit.sd, fit.cens)) for y in ys] for lab_, ys in verified.items()}
    ver_w = {lab_: [rms(z) for z in zs] for lab_, zs in wver.items()}

    def mean_sd(xs):
        return {"mean": float(np.mean(xs)), "sd": float(np.std(xs, ddof=1)) if len(xs) > 1 else 0.0, "n": len(xs)}

    gap_before = {"calibration": rms(z_base), "withheld": rms(wz["baseline"]), "preset_calibration": rms(z_preset)}
    gap_after = {"effect": chosen["effect"] if chosen else None,
                 "calibration": rms(fit.z(chosen["theta"], chosen["effect"], chosen["strength"])) if chosen else None,
                 "withheld": rms(wz[chosen["effect"]]) if chosen else None}
    if verified:
        gap_before["verified"] = {"calibration": mean_sd(ver_cal["baseline"]), "withheld": mean_sd(ver_w["baseline"])}
        gap_after["verified"] = {"calibration": mean_sd(ver_cal["chosen"]), "withheld": mean_sd(ver_w["chosen"])}
    shrink = None
    if chosen and gap_before["withheld"] > 0:
        src_b = gap_before.get("verified", {}).get("withheld", {}).get("mean", gap_before["withheld"])
        src_a = gap_after.get("verified", {}).get("withheld", {}).get("mean", gap_after["withheld"])
        shrink = 1 - src_a / src_b if src_b > 0 else None
    rel_noise = float(np.sqrt(np.mean(np.square(fit.sd))))
    result = {
        "verdict": verdict,
        "gap_kind": kind,
        "ranking": [{"effect": c["effect"], "score": c["aic"], "delta_aic_vs_baseline": c["aic"] - base_aic,
                     "chi2": c["chi2"], "cv_mean_z2": c["cv"], "strength": c["strength"],
                     "factors": _factors(knobs, c["theta"]), "withheld_gap": rms(wz[c["effect"]])} for c in cand],
        "best_effect_p_value": min(p_effect, 1.0),
        "baseline": {"aic": base_aic, "chi2": chi2_b, "dof": dof, "p_value": p_base, "cv_mean_z2": base_cv,
                     "factors": _factors(knobs, th_b), "preset_p_value": preset_p},
        "gap_before": gap_before, "gap_after": gap_after, "withheld_shrinkage": shrink,
        "noise_floor": {"rms_z": 1.0, "relative_rms": rel_noise,
                        "sim_sd_ln": dict(zip(ids, map(float, sd_sim))),
                        "lab_sd_ln": {r["id"]: float(s) for r, s in zip(cal_rows, sd_lab_cal)} |
                        {i: float(s) for i, s in zip(wid, wsd_lab)}},
        "residuals": {"calibration": {r["id"]: {"preset": float(zp), "baseline": float(zb),
                                                "after": float(za)}
                                      for r, zp, zb, za in zip(cal_rows, z_preset, z_base,
                                                               fit.z(chosen["theta"], chosen["effect"],
                                                                     chosen["strength"]) if chosen else z_base)},
                      "withheld": {i: {"baseline": float(b), "after": float(a)} for i, b, a in
                                   zip(wid, wz["baseline"], wz[chosen["effect"]] if chosen else wz["baseline"])},
                      "withheld_by_candidate": {e: {i: float(x) for i, x in zip(wid, z)} for e, z in wz.items()}},
        "signatures": {e: {i: float(d) for i, d in zip(ids, em.signature(e))} for e in candidates},
        "knob_jacobian": {k: {i: float(d) for i, d in zip(ids, J[:, j])} for j, k in enumerate(knobs)},
        "emulator_check": _emulator_check(em, verified, th_b, chosen, ids),
        "plan": plan.as_dict(), "predicted_wall_s": predicted,
        "withheld_selector": withheld.selector, "withheld_log": withheld.log,
        "calibration_rows": [r["id"] for r in cal_rows], "withheld_rows": wid,
        "lab_values": {r["id"]: r["value"] for r in cal_rows} | dict(zip(wid, wvals)),
        "simulator": type(sim).__name__, "runs": getattr(sim, "n_runs", None), "run_log": getattr(sim, "run_log", []),
        "wall_s": time.time() - t0,
    }
    return result


def _factors(knobs, theta):
    return {k: float(math.exp(t)) for k, t in zip(knobs, theta)}


def _emulator_check(em, verified, th_b, chosen, ids):
    """RMS of (real - emulated) ln y at the verified points (seed-averaged)."""
    out = {}
    if "baseline" in verified:
        out["baseline_rms_ln_error"] = rms(np.mean(verified["baseline"], axis=0) - em.ln(th_b))
    if "chosen" in verified and chosen:
        out["chosen_rms_ln_error"] = rms(np.mean(verified["chosen"], axis=0) -
                                         em.ln(chosen["theta"], chosen["effect"], chosen["strength"]))
    return out

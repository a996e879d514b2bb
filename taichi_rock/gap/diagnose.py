"""The gap diagnosis: noise floor, baseline calibration, where the gap lies, which effect
explains it, and how far it shrinks on the calibration and the withheld rows.

Statistics (all on ln values; every row i has a lab sd s_lab,i of ln(value), a simulated
realisation sd s_sim,i and a number n_i of specimens whose mean the lab value is;
z_i = (ln sim_i - ln lab_i) / sqrt((s_lab,i^2 + s_sim,i^2) / n_i), ln sim_i the emulated
mean over realisations; a single simulated run (verification) adds s_sim,i^2 under the root;
for a censored lab row (a run-out, a lower bound) z_i = min(z_i, 0)):

* **Emulator** (separable, linear in the knobs): ln y(theta, e, s) = a + J theta + D_e(s),
  theta the log knob factors. One least-squares regression per row over every design run:
  the noise seeds at the preset, a Latin-hypercube sample of knob settings (|theta_k| <=
  ``half_width``, each run on its own realisation) and each candidate at its design
  strengths on ``effect_seeds`` realisations (an indicator column per effect and strength).
  So a (the seed-mean baseline at the preset), J and D_e(s) (piecewise linear through the
  design strengths, D_e(0) = 0) are estimated with the realisation noise averaged over many
  runs, and the residual sd of the same regression is the simulated noise (pooled over the
  rows of one observable). Why not forward differences on common random numbers: at coarse
  resolution a knob step of 15 % changes the failure path, so the seed-0 differences carried
  that path noise into J (Kirchberg, coarse: a triaxial peak's sd over seeds is 25 %, and a
  forward difference then has an error of about 2 in d ln y / d ln f). The emulator is
  checked against real runs at the refitted points (``verify``). Where an effect cannot reach
  a row (its mechanism is not in the row's test, ``sim.acts_on``: a crack-velocity factor on
  a UCS row, platen friction on a Brazilian disc; the simulator then runs the baseline) its
  D_e on that row is zero by construction, not estimated: its runs count as baseline runs of
  that row (``regress(acts=...)``). Until session 39 it was estimated, as the difference
  between the effect's realisations and the baseline's, so such an effect fitted the
  realisation noise of the rows it cannot change like a free offset. Such a run is the same
  run as the baseline's noise seed of its seed, and as its other design strength's: it counts
  once on that row (``repeated_runs``; until session 45 every copy counted as a realisation of
  its own, and the baseline's intercept looked 1.5-2.4 x better known than it was).
* **Fits** by ``scipy.optimize.least_squares`` (bounded: theta within the emulator's design
  hypercube around its centre, ``knob_bound="design"``, or |theta| <= 2.5 with ``"wide"``;
  s in [0, 1]), several starts in s. Gap = RMS of z. A perfect model with the stated noise has E[z^2] = 1:
  that is the **noise floor** (1.0 in these units; in relative units it is RMS of the
  combined sd, reported beside it).
* **Emulator uncertainty** (``emulator_sd="include"``, the default since session 17): the
  emulated ln sim_i carries the error of the regression's coefficients, above all that of
  D_e(s), measured on ``effect_seeds`` realisations; its variance (``Emulator.var``) is added
  under z's root, and the fits minimise the deviance chi^2 + sum ln(sd_total,i^2 / sd_i^2), so
  that a fit cannot lower z by moving where the emulator is less certain. Without it the
  known answer of a twin experiment scored a gap near sqrt(2) (session 16: RMS 1.35 over the
  12 effect trials) where a perfect diagnosis should score 1. Between two design strengths
  the variance of the interpolated D_e(s) dips (to half midway), and the normalising term
  draws the fits to the dips; ``emulator_sd="interpolated"`` interpolates the variance itself
  instead, which adds the interpolation's own error and removes the dips (``Emulator.var``).
* **Score**: AIC = deviance_min + 2 k (k = knobs + 1 per effect) on the calibration rows, and
  leave-one-out cross-validation (mean z^2 of each calibration row predicted by a fit
  without it) beside it. Ranking by AIC.
* **Verdict**: the best real (non-placebo) effect is *significant* if the likelihood-ratio
  test against the baseline (deviance_base - deviance_effect ~ chi^2(1)) gives p < ``alpha``
  after a Bonferroni correction for the number of candidates. "explained": significant
  and better than the placebo by Delta AIC >= 2, with no other real effect within Delta
  AIC < 2 ("ambiguous" if there is one), and with it the calibration rows must be fitted
  within their noise (chi^2 test, p >= ``alpha`` on n - k_base - 1 dof). "unexplained": the
  baseline's chi^2 shows a gap (p < ``alpha``, n - k_base dof), or the best effect is
  significant but no better than the placebo, or it narrows the gap without closing it.
  Otherwise "no significant gap".
"""
from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

import numpy as np
from scipy import linalg, optimize, stats

from ..params import ParameterError
from . import effects as fx
from . import wall
from .data import sigma_ln, specimens
from .identify import rank_first_probability
from .identify import table as separability_table
from .simulators import point

BOUND = 2.5  # |ln factor| of a knob: x/ 12 (the preset is a calibrated starting point)
KNOB_BOUND = {"creep_rate": math.log(1e4)}  # a rate spans decades
# half-width of a knob in the design hypercube, relative to ``half_width``: the stress
# sensitivity beta_2 of the Hillig-Charles law enters exp(beta_2 sigma), beta_2 sigma ~ 40-80 at
# the contacts (HC-1: 4e-6 / Pa at 10-20 MPa), so d ln t / d ln f ~ -40 .. -80 and x/ 1.5 would
# span some 30 in ln t, far beyond the linear range (measured, Kirchberg creep split: residual
# sd 25 in ln t over such a design); x/ 1.02 spans about +-1, like the other knobs' +-0.4
KNOB_SPAN = {"creep_sensitivity": 0.05}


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
    """Which simulator points the diagnosis needs, trimmed to the run budget.

    Per parameter set one run per condition: ``noise_seeds`` baseline realisations at the
    preset, ``lhs_points`` knob settings of a Latin hypercube, every candidate at every design
    strength on ``effect_seeds`` realisations, 2 x ``verify_seeds`` verification sets and, per
    Gauss-Newton iteration, a new hypercube of ``lhs_points`` around the fitted baseline."""

    def __init__(self, knobs, candidates, n_conditions, budget, noise_seeds=3, strengths=(0.5, 1.0), verify_seeds=2,
                 iterations=0, lhs_points=None, effect_seeds=3, effect_seed_start=0):
        self.knobs, self.candidates = list(knobs), list(candidates)
        self.iterations = int(iterations)
        self.noise_seeds, self.strengths, self.verify_seeds = int(noise_seeds), tuple(strengths), int(verify_seeds)
        k = len(self.knobs)
        self.lhs_points = int(lhs_points if lhs_points is not None else (4 * k + 4 if k else 0))
        self.effect_seeds, self.effect_seed_start = int(effect_seeds), int(effect_seed_start)
        if not 0 <= self.lhs_points <= 100:
            raise ParameterError(f"--lhs-points {self.lhs_points}: valid range 0-100 (the realisations of one "
                                 "hypercube must not reach the next one's)")
        if not 1 <= self.effect_seeds <= 100:
            raise ParameterError(f"--effect-seeds {self.effect_seeds}: valid range 1-100 (the effect realisations "
                                 "must not reach the hypercube's)")
        if not 0 <= self.effect_seed_start <= 100 - self.effect_seeds:
            raise ParameterError(f"--effect-seed-start {self.effect_seed_start}: valid range 0-"
                                 f"{100 - self.effect_seeds} with {self.effect_seeds} effect seeds (the effect "
                                 "realisations must stay below the hypercube's, which start at 100)")
        per = max(n_conditions, 1)

        def runs():
            n = (self.noise_seeds + self.lhs_points + len(self.candidates) * len(self.strengths) * self.effect_seeds)
            return per * (n + 2 * self.verify_seeds + self.iterations * self.lhs_points)
        # trim in this order until it fits: verification seeds, effect seeds (>= 2), hypercube
        # points (>= 2 k + 2), noise seeds (>= 2), strengths (keep 1.0), verification, effect seeds
        while budget is not None and runs() > budget:
            if self.verify_seeds > 1:
                self.verify_seeds -= 1
            elif self.effect_seeds > 2:
                self.effect_seeds -= 1
            elif self.lhs_points > 2 * k + 2:
                self.lhs_points -= 1
            elif self.noise_seeds > 2:
                self.noise_seeds -= 1
            elif len(self.strengths) > 1:
                self.strengths = (self.strengths[-1],)
            elif self.verify_seeds > 0:
                self.verify_seeds = 0
            elif self.effect_seeds > 1:
                self.effect_seeds -= 1
            else:
                break
        self.runs = runs()
        self.fits = budget is None or self.runs <= budget

    def hypercube(self, half_width, centre=None, batch=0):
        """``lhs_points`` log knob settings, |theta_k - centre_k| <= half_width x KNOB_SPAN[k]
        (1 for most knobs; scipy's Latin hypercube, seeded by the batch: the same plan gives the
        same points)."""
        k = len(self.knobs)
        if not k or not self.lhs_points:
            return np.zeros((0, k))
        from scipy.stats import qmc
        u = qmc.LatinHypercube(d=k, seed=1234 + batch).random(self.lhs_points)
        c = np.zeros(k) if centre is None else np.asarray(centre, float)
        hw = half_width * np.array([KNOB_SPAN.get(kn, 1.0) for kn in self.knobs])
        return c + hw * (2 * u - 1)

    @staticmethod
    def lhs_seed(batch, i):
        """Realisation of hypercube point i of a batch: 100 + 100 batch + i, never a noise or
        effect seed (those count from 0) while a batch has at most 100 points."""
        return 100 + 100 * batch + i

    def design_points(self, half_width):
        pts = [("noise", None, point(seed=s)) for s in range(self.noise_seeds)]
        for i, th in enumerate(self.hypercube(half_width)):
            pts.append(("knob", tuple(th), point(factors=_factors(self.knobs, th), seed=self.lhs_seed(0, i))))
        for e in self.candidates:
            for s in self.strengths:
                for r in self.effect_seed_range():
                    pts.append(("effect", (e, s), point(effects={e: s}, seed=r)))
        return pts

    def effect_seed_range(self):
        """The realisations of every candidate at every design strength: ``effect_seed_start``,
        ... (default 0, 1, ...: the first ones are the baseline's noise seeds too)."""
        return range(self.effect_seed_start, self.effect_seed_start + self.effect_seeds)

    def as_dict(self):
        return {"knobs": self.knobs, "candidates": self.candidates, "noise_seeds": self.noise_seeds,
                "lhs_points": self.lhs_points, "effect_seeds": self.effect_seeds,
                "strengths": list(self.strengths), "verify_seeds": self.verify_seeds, "iterations": self.iterations,
                "runs": self.runs,
                "fits_budget": self.fits,
                # only where it is set, so that the cache's remembered plans of the default design still match
                **({"effect_seed_start": self.effect_seed_start} if self.effect_seed_start else {})}


def regress(Y, theta, groups, group_names, observables, centre=None, cov=False, group_sd=False, acts=None,
            corr=False, keep=None):
    """Least squares per row: ln y = a + J (theta - centre) + sum_g d_g [run in group g].

    ``acts`` (groups x rows, bool; None: all True): whether group g's effect reaches row j at
    all. Where it does not (an effect whose mechanism the row's test does not contain, e.g. a
    creep-law factor on a UCS row; the simulator then runs it as the baseline), d_g is zero
    by construction, not a coefficient to estimate: the group's runs count as baseline runs of
    that row, d_g = 0 exactly, with no variance, and its own sd is the common one.

    ``keep`` (runs x rows, bool; None: all True): the runs that count on each row; a run left
    out there (``repeated_runs``: the same simulator run as an earlier one on that row) drops
    out of the row like a failed run, so that one run is not counted as two realisations.

    ``Y`` (runs x rows) ln values, ``theta`` (runs x knobs), ``groups`` the group index of
    each run (-1: baseline). Returns a, J (rows x knobs), {name: d (rows)} and the residual sd
    of ln y per row, pooled over the rows of one observable (``SD_FLOOR`` at least), and the
    residual dof; with ``cov`` also (X^T X)^-1 per row (rows x p x p, p = 1 + knobs + groups),
    which times sd^2 is the covariance of that row's coefficients; with ``group_sd`` also
    {name: sd} the residual sd of each group's own runs (its indicator takes its mean, so n - 1
    dof per row), pooled like the common one over the rows of one observable: the realisation
    spread of the model with that effect at that strength. With nu dof in all it is sum(r^2) /
    (nu - 2), the variance of a t with nu dof, so that a residual standardised by it has unit
    variance (5 runs of one row: nu = 4, twice the plain estimate); nu <= 2: the common sd.
    With ``corr`` the last element is also the correlation of the rows' residuals over the runs
    (rows x rows; ``within_run``): how one realisation moves the observables it gives together."""
    Y, theta = np.asarray(Y, float), np.asarray(theta, float)
    n, k = theta.shape
    c = np.zeros(k) if centre is None else np.asarray(centre, float)
    G = np.zeros((n, len(group_names)))
    for i, g in enumerate(groups):
        if g >= 0:
            G[i, g] = 1.0
    X = np.column_stack([np.ones(n), theta - c, G])
    acts = np.ones((len(group_names), Y.shape[1]), bool) if acts is None else np.asarray(acts, bool)
    ok = np.isfinite(Y)  # a failed design run (NaN) drops out of the rows it did not measure
    if keep is not None:
        ok &= np.asarray(keep, bool)
    coef = np.zeros((X.shape[1], Y.shape[1]))
    var = np.zeros(Y.shape[1])
    M = np.zeros((Y.shape[1], X.shape[1], X.shape[1]))
    R = np.zeros(Y.shape)  # residuals (0 where a run did not measure)
    dofs = []
    for j in range(Y.shape[1]):
        Xa = X.copy()
        Xa[:, 1 + k:] *= acts[:, j]  # a group that cannot reach row j: its runs are baseline runs there
        Xj, yj = Xa[ok[:, j]], Y[ok[:, j], j]
        coef[:, j] = np.linalg.lstsq(Xj, yj, rcond=None)[0]
        R[ok[:, j], j] = yj - Xj @ coef[:, j]
        M[j] = np.linalg.pinv(Xj.T @ Xj)
        dof_j = max(len(yj) - np.linalg.matrix_rank(Xj), 1)
        var[j] = float(np.sum(R[:, j] ** 2)) / dof_j
        dofs.append(dof_j)
    dof = min(dofs) if dofs else 1
    obs = np.array(observables)
    sd = np.empty(len(obs))
    for o in set(observables):
        sel = obs == o
        sd[sel] = math.sqrt(float(np.mean(var[sel])))
    d = {name: coef[1 + k + j] for j, name in enumerate(group_names)}
    out = coef[0], coef[1:1 + k].T, d, np.maximum(sd, SD_FLOOR), dof
    out = (*out, M) if cov else out
    tail = (residual_correlation(R),) if corr else ()
    if not group_sd:
        return (*out, *tail)
    gsd = {}
    for j, name in enumerate(group_names):
        mine = G[:, j] > 0
        ss = np.sum(np.square(R[mine]), axis=0) * acts[j]
        dof_g = np.maximum(np.sum(ok[mine], axis=0) - 1, 0) * acts[j]
        s = np.full(len(obs), np.nan)
        for o in set(observables):
            sel = obs == o
            nu = float(np.sum(dof_g[sel]))
            if nu > 2:  # nu / (nu - 2): the variance of a t with nu dof, so that z has unit variance
                s[sel] = math.sqrt(float(np.sum(ss[sel])) / (nu - 2))
        gsd[name] = np.where(np.isfinite(s) & acts[j], np.maximum(s, SD_FLOOR), sd)
    return (*out, gsd, *tail)


def residual_correlation(R) -> np.ndarray:
    """Correlation of the columns of the residual matrix ``R`` (runs x rows; 0 where a run did not
    measure a row) over the runs: sum r_i r_j / sqrt(sum r_i^2 sum r_j^2), 1 on the diagonal."""
    R = np.asarray(R, float)
    ss = np.sqrt(np.sum(np.square(R), axis=0))
    ss = np.where(ss > 0, ss, 1.0)
    C = (R.T @ R) / np.outer(ss, ss)
    np.fill_diagonal(C, 1.0)
    return C


NOISE_CORR = ("none", "within-run")  # ``diagnose(noise_corr=...)``, the CLI's --noise-corr


def within_run(C, rows) -> np.ndarray:
    """``C`` kept where two rows come from one run (one test at one condition: its observables
    share the specimen realisation), 0 across runs."""
    from .data import condition_key
    keys = [condition_key(r) for r in rows]
    same = np.array([[a == b for b in keys] for a in keys], bool)
    return np.where(same, C, 0.0)


class Emulator:
    """ln y(theta, e, s) = a + J (theta - centre) + D_e(s), and its own uncertainty.

    ``cov`` (rows x p x p, p = 1 + knobs + candidates x strengths, from ``regress(cov=True)``;
    None: no uncertainty) makes ``var`` the variance of the emulated ln y of each row, sd_sim^2
    x^T (X^T X)^-1 x with x = (1, theta - centre, interpolation weights of D_e(s)): the error
    of the regression's coefficients, mostly that of D_e, which rests on ``effect_seeds``
    realisations (with 3 its variance is a third of one realisation's, as large as that of
    the mean of three synthetic specimens). Knobs marked ``exact`` (``LINEAR_KNOBS``, which the
    fits may take far outside the design) add no slope uncertainty: their extrapolation is
    trusted, as the fits' bounds already trust it."""

    def __init__(self, ids, ybar, sd_sim, J, deltas, strengths, cov=None, exact=None, group_sd=None,
                 interpolate_var=False, corr=None):
        self.ids, self.ybar, self.sd_sim, self.J = list(ids), ybar, sd_sim, J
        self.corr = None if corr is None else np.asarray(corr, float)  # rows x rows: ``within_run`` or None
        self.interpolate_var = bool(interpolate_var)  # ``var``: between design strengths, see there
        self.group_sd = group_sd  # {(effect, strength): sd per row} or None: one sd for every model
        self.deltas, self.strengths = deltas, (0.0, *strengths)
        self.centre = np.zeros(J.shape[1])  # log knob factors where J was taken (moved by recentre)
        self.cov = None if cov is None else np.array(cov, float)
        self.groups = [(e, s) for e in deltas for s in strengths]  # the column order of regress
        self.exact = np.zeros(J.shape[1], bool) if exact is None else np.asarray(exact, bool)

    def recentre(self, centre, y_centre, J, cov_base=None):
        """Gauss-Newton step of the emulator: a and J re-estimated around ``centre``; the
        effect changes D_e stay those measured at the preset. ``cov_base`` ((X^T X)^-1 of the
        new regression, rows x (1 + knobs) x (1 + knobs)) replaces the knob block of ``cov``;
        the new runs are independent of the old, so the cross terms with D_e are dropped."""
        self.centre, self.J = np.asarray(centre, float), J
        self.ybar = y_centre
        if self.cov is not None and cov_base is not None:
            nb = 1 + self.J.shape[1]
            self.cov[:, :nb, :] = 0.0
            self.cov[:, :, :nb] = 0.0
            self.cov[:, :nb, :nb] = cov_base

    def state(self):
        """What ``recentre`` changes, copied (for ``restore``)."""
        return (self.centre.copy(), np.array(self.J, float), np.array(self.ybar, float),
                None if self.cov is None else self.cov.copy())

    def restore(self, state):
        """Back to a design kept by ``state`` (a rejected Gauss-Newton step). The copies are
        C-ordered where the regression's J was a transposed view, so the restored emulator
        agrees with the kept one to the last few digits, not bit for bit (a known wart: the
        fits after a rejected step, and the verification points they give, differ in their
        last digits from those without that step; the documented diagnoses took this path)."""
        c, J, y, cov = state
        self.centre, self.J, self.ybar = c.copy(), J.copy(), y.copy()
        self.cov = None if cov is None else cov.copy()

    def weights(self, effect, s):
        """Interpolation weights of D_e(s) on the design strengths (the regression's group columns)."""
        w = np.zeros(len(self.groups))
        if effect is None or s <= 0:
            return w
        for j, st in enumerate(self.strengths[1:]):
            unit = np.zeros(len(self.strengths))
            unit[j + 1] = 1.0
            w[self.groups.index((effect, st))] = float(np.interp(s, self.strengths, unit))
        return w

    def sd_at(self, effect=None, s=0.0):
        """One realisation's sd of ln y per row for the model with ``effect`` at ``s``: the common
        ``sd_sim`` or, with ``group_sd``, the variance interpolated in s between the common one
        (s = 0) and that of the effect's runs at each design strength."""
        if self.group_sd is None or effect is None or s <= 0 or effect not in self.deltas:
            return self.sd_sim
        w = self.weights(effect, s)
        var = (1.0 - float(np.sum(w))) * np.square(self.sd_sim)
        for wj, g in zip(w, self.groups):
            if wj:
                var = var + wj * np.square(self.group_sd[g])
        return np.sqrt(var)

    def var(self, theta, effect=None, s=0.0):
        """Variance of the emulated ln y per row (zeros without ``cov``).

        Plain, it is the variance of the interpolated estimate D_e(s) = sum w_j D_j: with two
        independent design estimates it dips between them (w^2 + (1 - w)^2: half midway, a
        quarter at half the first design strength), and a fit whose likelihood carries it is
        drawn to those dips (session 34: in the emulator's own world the fits of truths at 0.5
        and 1 came out at a median 0.69 and 0.79). With ``interpolate_var`` the variance is
        interpolated linearly between its values at the neighbouring design strengths
        (strength 0: the baseline's), so it does not dip: the plain one plus the interpolation's
        own error, w (1 - w)(v_a + v_b) for independent estimates, as for a Brownian bridge
        pinned by the two. At a design strength the two agree."""
        if self.cov is None:
            return np.zeros(len(self.ids))
        if self.interpolate_var and effect is not None and s > 0:
            st = self.strengths
            s_ = min(float(s), st[-1])
            j = min(int(np.searchsorted(st, s_, side="right")) - 1, len(st) - 2)
            t = (s_ - st[j]) / (st[j + 1] - st[j])
            return (1.0 - t) * self._var_at(theta, effect, st[j]) + t * self._var_at(theta, effect, st[j + 1])
        return self._var_at(theta, effect, s)

    def _var_at(self, theta, effect, s):
        """sd^2 x^T (X^T X)^-1 x at (theta, effect, s): the variance of the emulated estimate."""
        dt = np.where(self.exact, 0.0, np.asarray(theta, float) - self.centre)
        x = np.concatenate([[1.0], dt, self.weights(effect, s)])
        return np.square(self.sd_at(effect, s)) * np.einsum("i,rij,j->r", x, self.cov, x)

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


def effect_reach(sim, effects, rows) -> np.ndarray:
    """(effects x rows) bool: whether each effect can change each row at all, as the simulator
    declares (``sim.acts_on(effect, row)``; a simulator without it: everywhere)."""
    acts_on = getattr(sim, "acts_on", None)
    if acts_on is None:
        return np.ones((len(effects), len(rows)), bool)
    return np.array([[bool(acts_on(e, r)) for r in rows] for e in effects], bool).reshape(len(effects), len(rows))


def repeated_runs(points, groups, acts) -> np.ndarray:
    """(runs x rows) bool: True where a design run is, on that row, the same simulator run as an
    earlier one. ``points`` the design's simulator points, ``groups`` each run's group index (-1:
    baseline), ``acts`` (groups x rows) whether the group's effect reaches the row. Where it does
    not, the simulator runs the baseline (``DEMSimulator.acts_on``: the same run folder), so the
    runs of an effect that cannot reach a row at seed r, at every design strength, and the
    baseline's noise seed r are one run there (coarse Kirchberg design, seeds 0-19: 23 repeats of
    347 runs on a UCS or triaxial row, the environment factor's; 63 on the Brazilian and CSTBD
    rows, platen friction's too). Until session 45 the regression counted each as a realisation
    of its own, which overstated how well it knew the baseline's intercept."""
    acts = np.asarray(acts, bool)
    out = np.zeros((len(points), acts.shape[1]), bool)
    seen = [set() for _ in range(acts.shape[1])]
    for i, (p, g) in enumerate(zip(points, groups)):
        base = (tuple(sorted((k, float(v)) for k, v in p["factors"].items() if float(v) != 1.0)), int(p["seed"]))
        for j in range(acts.shape[1]):
            key = (*base, g if g >= 0 and acts[g, j] else -1)
            out[i, j] = key in seen[j]
            seen[j].add(key)
    return out


SD_FLOOR = 0.005  # 0.5 %: below this the seed spread of a few seeds is not resolved


def combined_sd(rows, sd_lab, sd_sim):
    """The sd of z's denominator per row: a lab value that is the mean of n specimens against
    the simulated mean, the lab sd and one realisation's sd both over n; and the same for a
    single simulated run (verification), which adds its own realisation sd."""
    n = np.array([specimens(r) for r in rows], float)
    sd_sim = np.asarray(sd_sim, float)
    sd = np.sqrt((np.square(sd_lab) + np.square(sd_sim)) / n)
    return sd, np.sqrt(np.square(sd) + np.square(sd_sim))


def z_scores(ln_sim, ln_lab, sd, censored):
    z = (ln_sim - ln_lab) / sd
    return np.where(censored, np.minimum(z, 0.0), z)


def rms(z):
    return float(np.sqrt(np.mean(np.square(z)))) if len(z) else float("nan")


def sd_with_emulator(sd, em, theta, effect, s, rows, include=True):
    """z's denominator on ``rows`` (indices into the emulator's outputs): the data's ``sd`` and,
    with ``include``, the emulator's own variance at (theta, effect, s)."""
    return np.sqrt(np.square(sd) + em.var(theta, effect, s)[rows]) if include else sd


class Fitter:
    """Least-squares fits of (theta, s) on a subset of rows through the emulator.

    ``trust`` (per knob, ln factor): the fit stays within ``centre +- trust`` of the emulator's
    design centre, the region its runs sampled (a linear emulator extrapolated far beyond its
    design is not evidence); None: the wide bounds ``BOUND`` / ``KNOB_BOUND`` around the preset."""

    def __init__(self, em: Emulator, rows, sd_lab, knobs=(), trust=None, emulator_sd=True):
        idx = {i: k for k, i in enumerate(em.ids)}
        self.emulator_sd = bool(emulator_sd)
        self.bound = np.array([KNOB_BOUND.get(k, BOUND) for k in knobs]) if len(knobs) else BOUND * np.ones(
            em.J.shape[1])
        self.trust = None if trust is None else np.asarray(trust, float)
        self.em = em
        self.sel = np.array([idx[r["id"]] for r in rows], int)
        self.lab = np.log([r["value"] for r in rows])
        self.cens = np.array([bool(r["censored"]) for r in rows])
        self.rows, self.sd_lab = rows, sd_lab
        self.sd, self.sd_run = combined_sd(rows, sd_lab, em.sd_sim[self.sel])
        self.zcorr = None if em.corr is None else self._z_correlation()
        self._chol = {}  # rows kept -> Cholesky factor of their z correlation

    def _z_correlation(self):
        """Correlation of the rows' z (``noise_corr`` "within-run"): the realisation part of each
        z's variance (the simulated mean's sd_sim^2 / n and the emulator's variance, both from
        realisations) correlated across the rows of one run as the design's residuals are
        (``Emulator.corr``); the lab noise independent. Fixed at the preset's variances."""
        n = np.array([specimens(r) for r in self.rows], float)
        v = self.em.var(np.zeros(self.em.J.shape[1]))[self.sel] if self.emulator_sd else 0.0
        a = np.sqrt(np.square(self.em.sd_sim[self.sel]) / n + v)
        tot = np.sqrt(np.square(self.sd) + v)
        d = a / tot
        C = self.em.corr[np.ix_(self.sel, self.sel)] * np.outer(d, d)
        np.fill_diagonal(C, 1.0)
        return C

    def whiten(self, z, keep=None):
        """z decorrelated (L^-1 z, C = L L^T the z correlation of the rows kept); z itself without
        ``noise_corr``. Sums of its squares are the chi^2 and deviance of correlated rows."""
        if self.zcorr is None:
            return z
        return linalg.solve_triangular(self._factor(keep), z, lower=True)

    def _factor(self, keep=None):
        """Cholesky factor L of the z correlation of the rows kept (all: None), computed once."""
        k = tuple(range(len(self.sel))) if keep is None else tuple(np.flatnonzero(keep))
        if k not in self._chol:
            self._chol[k] = np.linalg.cholesky(self.zcorr[np.ix_(k, k)] + 1e-9 * np.eye(len(k)))
        return self._chol[k]

    def chi2(self, theta, effect=None, s=0.0, keep=None):
        """Sum of the squared (decorrelated) z."""
        return float(np.sum(np.square(self.whiten(self.z(theta, effect, s, keep), keep))))

    def noise(self, rng, sd):
        """One draw of data noise (ln units) with per-row ``sd`` and the rows' z correlation."""
        e = rng.standard_normal(len(sd))
        return sd * (e if self.zcorr is None else self._factor() @ e)

    def sd_data(self, effect=None, s=0.0):
        """The data's sd per row against the model (effect, s): ``self.sd`` unless the emulator
        has a realisation sd per effect (``Emulator.group_sd``)."""
        if self.em.group_sd is None or effect is None or s <= 0:
            return self.sd
        return combined_sd(self.rows, self.sd_lab, self.em.sd_at(effect, s)[self.sel])[0]

    def sd_total(self, theta, effect=None, s=0.0):
        """z's denominator: the data's sd and, with ``emulator_sd``, the emulator's own."""
        return sd_with_emulator(self.sd_data(effect, s), self.em, theta, effect, s, self.sel, self.emulator_sd)

    def z(self, theta, effect=None, s=0.0, keep=None):
        z = z_scores(self.em.ln(theta, effect, s)[self.sel], self.lab, self.sd_total(theta, effect, s), self.cens)
        return z if keep is None else z[keep]

    def _log_var(self, theta, effect, s, keep=None):
        """ln(sd_total^2 / sd^2) per row: the Gaussian likelihood's normalising term relative to
        the baseline's data-only sd (0 without ``emulator_sd`` or a realisation sd per effect). A
        fit must not buy smaller z's with a more uncertain emulation or a more scattered model
        (``_residuals`` leaves it out when neither is on)."""
        lv = 2.0 * np.log(self.sd_total(theta, effect, s) / self.sd)
        return lv if keep is None else lv[keep]

    def _residuals(self, theta, effect, s, keep=None):
        z = self.whiten(self.z(theta, effect, s, keep), keep)
        if not self.emulator_sd and self.em.group_sd is None:
            return z
        return np.concatenate([z, np.sqrt(np.maximum(self._log_var(theta, effect, s, keep), 0.0))])

    def deviance(self, theta, effect=None, s=0.0, keep=None):
        """-2 ln likelihood up to a constant: chi^2 plus the normalising terms."""
        return float(np.sum(np.square(self._residuals(theta, effect, s, keep))))

    def knob_bounds(self):
        """(lo, hi) of the log knob factors in a fit."""
        if self.trust is None:
            return -self.bound, self.bound
        return (np.maximum(self.em.centre - self.trust, -self.bound),
                np.minimum(self.em.centre + self.trust, self.bound))

    def at_bound(self, theta, tol=1e-6):
        """The knobs a fit left on the edge of its bounds."""
        lo, hi = self.knob_bounds()
        return [bool(t <= a + tol or t >= b - tol) for t, a, b in zip(theta, lo, hi)]

    def fit(self, effect=None, keep=None):
        nk = self.em.J.shape[1]
        best = None
        starts = [0.0] if effect is None else START_STRENGTHS
        klo, khi = self.knob_bounds()
        for s0 in starts:
            if effect is None:
                x0, lo, hi = np.clip(self.em.centre, klo, khi), klo, khi
                res = optimize.least_squares(lambda x: self._residuals(x, None, 0.0, keep), x0, bounds=(lo, hi))
                theta, s = res.x, 0.0
            else:
                x0 = np.append(np.clip(self.em.centre, klo, khi), s0)
                lo, hi = np.append(klo, 0.0), np.append(khi, 1.0)
                res = optimize.least_squares(lambda x: self._residuals(x[:nk], effect, x[nk], keep), x0,
                                             bounds=(lo, hi), diff_step=1e-4)
                theta, s = res.x[:nk], float(res.x[nk])
            dev = self.deviance(theta, effect, s, keep)
            if best is None or dev < best[3] - 1e-12:
                best = (theta, s, self.chi2(theta, effect, s, keep), dev)
        return best

    def loo(self, effect=None):
        n = len(self.sel)
        errs = []
        for i in range(n):
            keep = np.arange(n) != i
            theta, s, _, _ = self.fit(effect, keep)
            errs.append(float(self.z(theta, effect, s)[i] ** 2))
        return float(np.mean(errs))


EMULATOR_SD = ("include", "interpolated", "ignore")  # ``diagnose(emulator_sd=...)``, the CLI's --emulator-sd
HALF_WIDTH = 0.4  # of the knob hypercube in ln factor: x/ 1.5 around the preset
TRUST_SCALE = 1.0  # knob_bound "design": fits within TRUST_SCALE x the hypercube's half-width of its centre
# knobs whose effect on ln y is exactly linear, so the emulator extrapolates them exactly: the
# Hillig-Charles lifetime scales as 1 / beta_1, ln t falls by 1 per unit of ln(creep rate)
LINEAR_KNOBS = {"creep_rate"}


def diagnose(sim, cal_rows, withheld, budget=None, candidates=None, knobs=None, half_width=HALF_WIDTH, noise_seeds=3,
             strengths=(0.5, 1.0), verify_seeds=2, alpha=0.05, iterations=0, lhs_points=None, effect_seeds=3,
             effect_seed_start=0, truth=None, knob_bound="design", emulator_sd="include", noise_pool="observable",
             sim_sd="pooled", identify=False, identify_draws=0, noise_corr="none", progress=print):
    """Run the whole diagnosis; returns the result dict (``diagnosis.json``).

    ``truth`` (twin experiments only: the diagnosis itself never sees it): ``(effect, strength)``
    of the synthetic data, ``(None, 0)`` for a control. The emulator is then also evaluated there,
    at the preset knobs, on the calibration and the withheld rows (in the same single scoring of
    the withheld rows): the gap a perfect diagnosis would be left with, ``result["truth"]``.

    ``knob_bound``: "design" (default) keeps every fit inside the emulator's design hypercube
    (``half_width`` x ``KNOB_SPAN`` around its centre, which each Gauss-Newton iteration moves
    towards the emulator's unbounded optimum of the baseline and samples anew, kept only where
    the new runs fit better: ``gauss_newton``; ``LINEAR_KNOBS`` keep their
    wide range); "wide" allows the ``BOUND`` / ``KNOB_BOUND`` ranges around the preset (the
    behaviour up to session 15).

    ``emulator_sd``: "include" (default) adds the emulator's own variance (``Emulator.var``) to
    every z's denominator, with the likelihood's normalising term in the fits and the scores;
    "interpolated" the same with that variance interpolated linearly in s between the design
    strengths (``Emulator.var``: no dip between them for the fits to be drawn to); "ignore"
    standardises by the data's sd alone (the behaviour up to session 16).

    ``noise_corr``: "none" (default) takes the rows' z as independent; "within-run" correlates
    the realisation part of the z of the observables one run gives (the peak, E, Poisson's ratio,
    ... of one test at one condition: one specimen realisation moves them together; measured on
    the coarse Kirchberg design, e.g. peak and strain at peak 0.9, E and Poisson's ratio -0.8 to
    -0.95) as the design's residuals are, and the fits, deviances, chi^2 and the identifiability's
    noisy copies use the decorrelated z (``Fitter.whiten``); the gaps stay RMS z.

    ``noise_pool``: the realisation sd of the regression is pooled over the rows of one
    observable ("observable", default) or of one observable within one test ("test": the UCS
    and the triaxial rows of an observable apart; at coarse resolution the crack initiation
    stress scatters with a ln sd of 0.36 unconfined and 0.11-0.13 confined).

    ``sim_sd``: "pooled" (default) gives every model, with or without an effect, the one
    realisation sd of the regression; "per-effect" gives the model with effect e at s the
    spread of e's own design runs (``regress(group_sd=True)``, interpolated in s from the
    common sd at s = 0), in z's denominator and in the likelihood's normalising term, so an
    effect that makes the rock scatter more is judged against that scatter and pays for it.

    ``identify`` (the CLI's default; off here, it costs ~10 fits per candidate and strength):
    ``result["identifiability"]``, what the calibration rows can tell apart, from the emulator
    and the rows' sds alone (``taichi_rock.gap.identify``): for every candidate at every design
    strength, added at the calibrated baseline's knobs (at the preset in a twin experiment),
    the deviance by which the recalibrated baseline and each other candidate fail to imitate
    it. ``identify_draws`` > 0 adds a Monte Carlo of the ranking with that many noisy copies of
    the truth (``truth`` given and an emulated effect; none for a control) or else of the
    chosen effect at its fitted strength and knobs: the share in which it would rank first if
    the emulator were the world."""
    if knob_bound not in ("design", "wide"):
        raise ParameterError(f"--knob-bound {knob_bound!r}: valid: design, wide")
    if emulator_sd not in EMULATOR_SD:
        raise ParameterError(f"--emulator-sd {emulator_sd!r}: valid: {', '.join(EMULATOR_SD)}")
    if noise_pool not in ("observable", "test"):
        raise ParameterError(f"--noise-pool {noise_pool!r}: valid: observable, test")
    if sim_sd not in ("pooled", "per-effect"):
        raise ParameterError(f"--sim-sd {sim_sd!r}: valid: pooled, per-effect")
    if noise_corr not in NOISE_CORR:
        raise ParameterError(f"--noise-corr {noise_corr!r}: valid: {', '.join(NOISE_CORR)}")
    if not (isinstance(identify_draws, int) and 0 <= identify_draws <= 10000):
        raise ParameterError(f"--identify-draws {identify_draws}: valid range 0-10000 (noisy copies in the "
                             "Monte Carlo of the ranking; each refits every candidate)")
    use_em_sd = emulator_sd != "ignore"
    identify = bool(identify or identify_draws)  # the Monte Carlo needs the table's fits anyway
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
    plan = Plan(knobs, candidates, n_cond, budget, noise_seeds, strengths, verify_seeds, iterations, lhs_points,
                effect_seeds, effect_seed_start)
    pts = plan.design_points(half_width)
    # the points found after fits (iteration cubes, verification) are priced exactly where an
    # earlier diagnosis of the same rows and design found them, else as the preset's runs
    cache = getattr(sim, "cache", None)  # a DEM simulator's run folder; the analytic stand-in has none
    memo = wall.memo_key([type(sim).__name__, getattr(sim, "rock", None), str(getattr(sim, "resolution", None)),
                          getattr(sim, "base_dict", None), cal_rows, withheld.conditions, knobs,
                          {k: v for k, v in plan.as_dict().items() if k not in ("iterations", "verify_seeds", "runs",
                                                                                "fits_budget")},
                          half_width, knob_bound, emulator_sd, noise_pool, sim_sd, noise_corr, fits_code()])
    known = wall.recall(cache, memo) if cache is not None else {}
    # an earlier diagnosis whose Gauss-Newton stopped early ran fewer cubes than it was allowed
    n_iter = plan.iterations if known.get("stopped") is None else min(plan.iterations, known["stopped"])
    centres = [np.array(c, float) for c in known.get("centres", [])[:n_iter]]
    known_verify = (known.get("verify", {}).get(_verify_key(n_iter, plan.verify_seeds))
                    if len(centres) == n_iter else None)
    known_pts = [q for it, c in enumerate(centres) for q in _iteration_points(plan, knobs, half_width, c, it)[1]]
    predicted_runs = sim.predict_wall_s([p for _, _, p in pts] + known_pts + list(known_verify or []), all_rows,
                                        extra_points=(n_iter - len(centres)) * plan.lhs_points
                                        + (2 * plan.verify_seeds if known_verify is None else 0))
    predicted_stats = LSQ_CALL_S * fit_calls(len(cal_rows), len(knobs), len(candidates), len(plan.strengths),
                                             plan.iterations, identify, identify_draws)
    predicted = predicted_runs + predicted_stats
    band, band_n = sim.wall_band()
    bound = predicted * band
    runs0 = sim.n_runs
    progress(f"gap diagnose: {len(cal_rows)} calibration rows, {len(withheld)} withheld, knobs {knobs}, "
             f"{len(candidates)} candidates; plan {plan.runs} runs (budget {budget}, runs already in the cache "
             f"are reused); predicted wall time {predicted:.0f} s (runs {predicted_runs:.0f} s, fits "
             f"{predicted_stats:.0f} s), finishing within {bound:.0f} s (x {band:.2f}: "
             + (f"the worst of the {band_n} latest diagnoses logged in the cache)" if band_n >= wall.BAND_MIN_LOGGED
                else f"the worst of {band_n} logged diagnoses, at least {wall.WALL_BAND:g} until "
                     f"{wall.BAND_MIN_LOGGED} are logged)"))
    if cache is not None and (busy := wall.busy_note()):
        progress(f"  {busy}")
    if not plan.fits:
        raise ParameterError(f"--budget {budget} runs is too small: the smallest plan needs {plan.runs} "
                         f"({n_cond} runs per parameter set)")
    vals = sim.observe([p for _, _, p in pts], all_rows, allow_failed=True)
    obs_names = [r["observable"] if noise_pool == "observable" else f"{r['test']} {r['observable']}"
                 for r in all_rows]
    groups = [(e, s) for e in candidates for s in plan.strengths]
    Y = np.array([np.log([v[i] for i in ids]) for v in vals])
    theta = np.array([np.log([p["factors"].get(k, 1.0) for k in knobs]) for _, _, p in pts]).reshape(len(pts), -1)
    gidx = [groups.index(what) if kind == "effect" else -1 for kind, what, _ in pts]
    acts = effect_reach(sim, [e for e, _ in groups], all_rows)
    repeats = repeated_runs([p for _, _, p in pts], gidx, acts)
    ybar, J, d, sd_sim, reg_dof, cov, gsd, C = regress(Y, theta, gidx, groups, obs_names, cov=True, group_sd=True,
                                                       acts=acts, corr=True, keep=~repeats)
    deltas = {e: [d[(e, s)] for s in plan.strengths] for e in candidates}
    em = Emulator(ids, ybar, sd_sim, J, deltas, plan.strengths, cov=cov, exact=[k in LINEAR_KNOBS for k in knobs],
                  group_sd=gsd if sim_sd == "per-effect" else None, interpolate_var=emulator_sd == "interpolated",
                  corr=within_run(C, all_rows) if noise_corr == "within-run" else None)
    sd_lab_cal = np.array([sigma_ln(r) for r in cal_rows])
    trust = (np.array([np.inf if k in LINEAR_KNOBS else TRUST_SCALE * half_width * KNOB_SPAN.get(k, 1.0)
                       for k in knobs]) if knob_bound == "design" else None)
    fit = Fitter(em, cal_rows, sd_lab_cal, knobs, trust=trust, emulator_sd=use_em_sd)
    n, kb = len(cal_rows), len(knobs)
    # where the gap lies: at the preset and after calibrating the baseline
    z_preset = fit.z(np.zeros(kb))  # (before any recentring: the regression centred at the preset)
    th_b, _, chi2_b, dev_b = fit.fit()
    # Gauss-Newton with backtracking (``gauss_newton``): each iteration samples a new hypercube
    # where the linear emulator puts the baseline's optimum, and keeps it only where the new
    # runs fit better than the design before; the fits themselves stay inside the kept design
    step = Fitter(em, cal_rows, sd_lab_cal, knobs, emulator_sd=use_em_sd) if knob_bound == "design" else fit
    found, gn_log, gn_status = gauss_newton(
        plan, knobs, half_width, em, fit, step,
        lambda pts_c: np.array([np.log([v[i] for i in ids]) for v in sim.observe(pts_c, all_rows, allow_failed=True)]),
        obs_names, progress)
    if plan.iterations:
        th_b, _, chi2_b, dev_b = fit.fit()
        progress(f"  Gauss-Newton {gn_status}; baseline chi2 {chi2_b:.2f} at factors "
                 f"{ {k: round(v, 3) for k, v in _factors(knobs, th_b).items()} }")
    z_base = fit.z(th_b)
    dof = max(n - kb, 1)
    p_base = float(stats.chi2.sf(chi2_b, dof))
    preset_p = float(stats.chi2.sf(fit.chi2(np.zeros(kb)), n))
    kind = ("none" if preset_p >= alpha else "parametric") if p_base >= alpha else "structural"
    # candidates
    cand = []
    for e in candidates:
        th, s, chi2, dev = fit.fit(e)
        cand.append({"effect": e, "strength": s, "theta": th, "chi2": chi2, "deviance": dev, "aic": dev + 2 * (kb + 1),
                     "cv": fit.loo(e) if n > kb + 2 else None})
    cand.sort(key=lambda c: c["aic"])
    base_aic = dev_b + 2 * kb
    base_cv = fit.loo() if n > kb + 1 else None
    best = cand[0]
    placebo = next((c for c in cand if c["effect"] == "placebo"), None)
    real = [c for c in cand if c["effect"] != "placebo"]
    # likelihood-ratio test of the best real effect against the baseline (1 extra parameter),
    # Bonferroni-corrected for the number of candidates tried
    r1 = real[0] if real else None
    p_effect = float(stats.chi2.sf(max(dev_b - r1["deviance"], 0.0), 1)) * len(candidates) if r1 else 1.0
    beats_placebo = r1 is not None and (placebo is None or r1["aic"] <= placebo["aic"] - 2)
    # goodness of fit with the best real effect: an explanation must leave the calibration rows
    # within their noise (chi^2 on n - knobs - 1 dof); one that only narrows a gap is not one
    p_fit = float(stats.chi2.sf(r1["chi2"], max(n - kb - 1, 1))) if r1 else 0.0
    if r1 is not None and p_effect < alpha and beats_placebo and p_fit >= alpha:
        verdict = "ambiguous" if len(real) > 1 and real[1]["aic"] - r1["aic"] < 2 else "explained"
    elif p_base < alpha or (r1 is not None and p_effect < alpha):
        verdict = "unexplained"
    else:
        verdict = "no significant gap"
    chosen = r1
    progress(f"  baseline chi2 {chi2_b:.2f} (p {p_base:.3g}, {kind}); best {best['effect']} (dAIC vs baseline "
             f"{best['aic'] - base_aic:+.2f}); verdict {verdict}")
    edge = [k for k, b in zip(knobs, fit.at_bound(th_b)) if b]
    if edge and knob_bound == "design":
        progress(f"  note: the baseline's {', '.join(edge)} stop at the edge of the emulator's design; "
                 + ("the Gauss-Newton found no better design nearby" if gn_status in GN_STOPPED_EARLY
                    else "more --iterations move the design towards it"))
    if identify:
        progress(f"  what the calibration rows can tell apart: {len(candidates)} candidates x {len(plan.strengths)} "
                 "strengths, each fitted by the baseline and every other candidate")
    # twin experiments: the synthetic lab was made at the preset; real data: near the calibrated baseline
    th_id = np.zeros(kb) if truth is not None else th_b
    ident = ({"table": separability_table(fit, candidates, plan.strengths, th_id), "knobs": _factors(knobs, th_id)}
             if identify else {})
    if truth is not None:  # a twin experiment: the known answer, if the emulator has it
        target = (*truth, th_id) if truth[0] in em.deltas else None
    else:
        target = ((chosen["effect"], chosen["strength"], chosen["theta"])
                  if chosen is not None and chosen["strength"] > 0 else None)
    if identify_draws and target is not None:
        progress(f"  Monte Carlo of the ranking: {identify_draws} noisy copies of {target[0]} at {target[1]:.2f}")
        ident["rank_first"] = rank_first_probability(fit, candidates, target[0], target[1], identify_draws,
                                                     theta=target[2])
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
    if cache is not None:
        stopped = len(found) if gn_status in GN_STOPPED_EARLY else None
        wall.remember(cache, memo, found,
                      {_verify_key(plan.iterations if stopped is None else stopped, plan.verify_seeds):
                       [p for _, p in vp] if plan.verify_seeds and chosen is not None else []}, stopped=stopped)
    # scores on the withheld rows: every candidate, once
    wid = [r["id"] for r in withheld.conditions]
    widx = np.array([ids.index(i) for i in wid], int)

    def scorer(wrows):
        lab = np.log([r["value"] for r in wrows])
        cens = np.array([bool(r["censored"]) for r in wrows])
        sd_lab_w = [sigma_ln(r) for r in wrows]
        sd, sd_run = combined_sd(wrows, sd_lab_w, sd_sim[widx])

        def z_at(theta_, effect=None, s=0.0):
            sd_d = sd if em.group_sd is None else combined_sd(wrows, sd_lab_w, em.sd_at(effect, s)[widx])[0]
            sd_t = sd_with_emulator(sd_d, em, theta_, effect, s, widx, use_em_sd)
            return z_scores(em.ln(theta_, effect, s)[widx], lab, sd_t, cens)

        out = {"baseline": z_at(th_b)}
        for c in cand:
            out[c["effect"]] = z_at(c["theta"], c["effect"], c["strength"])
        if known_truth:
            out[TRUTH] = z_at(np.zeros(kb), *truth)
        ver = {lab_: [z_scores(y[widx], lab, sd_run, cens) for y in ys] for lab_, ys in verified.items()}
        return out, ver, [r["value"] for r in wrows], [sigma_ln(r) for r in wrows]

    known_truth = truth is not None and (truth[0] is None or truth[0] in em.deltas)

    wz, wver, wvals, wsd_lab = withheld.score(scorer, who="gap.diagnose")
    truth_result = None
    if truth is not None:
        truth_result = {"effect": truth[0], "strength": truth[1], "in_emulator": known_truth}
        if known_truth:
            truth_result.update(calibration=rms(fit.z(np.zeros(kb), *truth)), withheld=rms(wz.pop(TRUTH)))
    ver_cal = {lab_: [rms(z_scores(y[fit.sel], fit.lab, fit.sd_run, fit.cens)) for y in ys]
               for lab_, ys in verified.items()}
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
                     "chi2": c["chi2"], "deviance": c["deviance"], "cv_mean_z2": c["cv"], "strength": c["strength"],
                     "factors": _factors(knobs, c["theta"]), "withheld_gap": rms(wz[c["effect"]]),
                     "knobs_at_bound": [k for k, b in zip(knobs, fit.at_bound(c["theta"])) if b]} for c in cand],
        "best_effect_p_value": min(p_effect, 1.0), "best_effect_fit_p_value": p_fit,
        "baseline": {"aic": base_aic, "chi2": chi2_b, "deviance": dev_b, "dof": dof, "p_value": p_base, "cv_mean_z2": base_cv,
                     "factors": _factors(knobs, th_b), "preset_p_value": preset_p,
                     "knobs_at_bound": [k for k, b in zip(knobs, fit.at_bound(th_b)) if b]},
        "knob_bound": knob_bound, "emulator_sd": emulator_sd, "noise_pool": noise_pool, "sim_sd": sim_sd,
        "noise_corr": noise_corr,
        "gap_before": gap_before, "gap_after": gap_after, "withheld_shrinkage": shrink,
        "noise_floor": {"rms_z": 1.0, "relative_rms": rel_noise,
                        "sim_sd_ln": dict(zip(ids, map(float, sd_sim))),
                        "sim_sd_ln_by_effect": {f"{e}@{s}": dict(zip(ids, map(float, v))) for (e, s), v in gsd.items()},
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
        "identifiability": ident,
        "signatures": {e: {i: float(d) for i, d in zip(ids, em.signature(e))} for e in candidates},
        "knob_jacobian": {k: {i: float(d) for i, d in zip(ids, J[:, j])} for j, k in enumerate(knobs)},
        "gauss_newton": {"status": gn_status, "iterations": gn_log,
                         "kept_centre": _factors(knobs, em.centre)},
        "regression_dof": reg_dof, "failed_design_runs": list(getattr(sim, "failed_runs", [])),
        "emulator_check": _emulator_check(em, verified, th_b, chosen, ids),
        "plan": plan.as_dict(), "predicted_wall_s": predicted,
        "predicted_wall_s_parts": {"runs": predicted_runs, "fits": predicted_stats},
        "withheld_selector": withheld.selector, "withheld_log": withheld.log,
        "calibration_rows": [r["id"] for r in cal_rows], "withheld_rows": wid,
        "lab_values": {r["id"]: r["value"] for r in cal_rows} | dict(zip(wid, wvals)),
        "truth": truth_result,
        "predicted_wall_bound_s": bound, "wall_band": {"factor": band, "logged_diagnoses": band_n},
        "simulator": type(sim).__name__, "runs": getattr(sim, "n_runs", None), "run_log": getattr(sim, "run_log", []),
        "wall_s": time.time() - t0,
    }
    sim.log_wall(predicted, result["wall_s"], sim.n_runs - runs0, bound)
    return result


# one scipy least_squares call of a fit (Kirchberg real split, 6 calibration rows, 5 knobs, 8
# candidates, this 2-core VM: 1,577 calls in 54 s, session 30); the up-front prediction counts them
LSQ_CALL_S = 0.035
START_STRENGTHS = (0.15, 0.5, 0.9)  # a candidate's fit starts from each (``Fitter.fit``)


def fit_calls(n_rows, n_knobs, n_candidates, n_strengths, iterations=0, identify=False, draws=0) -> int:
    """least_squares calls of one diagnosis: the baseline (again after each iteration), every
    candidate from each of ``START_STRENGTHS``, the leave-one-out refits (when the rows allow them), the
    separability table and the Monte Carlo of the ranking."""
    starts = len(START_STRENGTHS)
    cand = n_candidates * starts
    calls = 1 + 2 * iterations + cand
    if n_rows > n_knobs + 2:  # leave-one-out refits of every candidate ...
        calls += n_rows * cand
    if n_rows > n_knobs + 1:  # ... and of the baseline
        calls += n_rows
    if identify:
        calls += n_candidates * n_strengths * (1 + (n_candidates - 1) * starts)
    return calls + draws * cand


GN_CONVERGED_STEP = 0.25  # a step shorter than this (of the design's half-width, every knob): converged
# converged too where a kept step lowered the deviance by less than this, or the kept
# emulator's optimum promises less: a likelihood ratio under e^0.5, no significant gain,
# however far the step (a flat valley of the misfit, along which the realisation noise of each
# new hypercube moves the linear emulator's optimum)
GN_CONVERGED_DEVIANCE = 1.0
GN_MAX_HALVINGS = 3  # rejected steps in a row before the iterations stop (no better design nearby)
GN_STOPPED_EARLY = ("converged", "no better design")  # the statuses of a Gauss-Newton that stopped itself


FITS_CODE = ("diagnose.py", "data.py", "effects.py", "simulators.py")


def fits_code() -> str:
    """Digest of the source that decides where a diagnosis's fits lead (the statistics, the
    rows' sds, the effects' reach, the simulators' values), in the wall memory's key: centres
    that another version of the code found are not priced as known. (Until session 41 the key
    held a hand-kept name of the Gauss-Newton rule, bumped after session 32's first run under a
    new rule was priced on the old rule's centres, 55 s against 1,537 s taken; session 39's change
    of the regression did not bump it.)"""
    here = Path(__file__).parent
    return hashlib.sha1(b"".join((here / f).read_bytes() for f in FITS_CODE)).hexdigest()[:12]


def _verify_key(cubes, verify_seeds) -> str:
    """The wall memory's key of a diagnosis's verification points: the cubes it ran decide them."""
    return f"{cubes}:{verify_seeds}"


def gauss_newton(plan, knobs, half_width, em, fit, step, observe, obs_names, progress=print):
    """``plan.iterations`` Gauss-Newton steps of the emulator, with backtracking.

    Each step goes from the kept design's centre towards the baseline's optimum under the kept
    emulator (``step``: the unbounded fit), the full way at first and half as far after each
    rejected step. A hypercube of ``plan.lhs_points`` runs around the new centre (``observe``:
    points -> ln y per row) gives a new intercept and Jacobian there; the new design is kept
    where its own runs put the calibration rows' deviance at its centre below the kept
    centre's, else the emulator goes back to the kept design. The linear emulator's
    extrapolation is a prediction, the new runs are the test, so a step that overshoots along
    a flat valley of the misfit is not taken. Iterations stop early when a step is shorter
    than ``GN_CONVERGED_STEP`` of the design's half-width in every knob, promises less than
    ``GN_CONVERGED_DEVIANCE`` or was kept with a smaller gain (converged), or after
    ``GN_MAX_HALVINGS`` rejections in a row. Returns (every centre run, in order; the log per
    iteration; the status: "converged", "no better design", "iteration limit" or "none")."""
    span = half_width * np.array([KNOB_SPAN.get(k, 1.0) for k in knobs])
    moving = np.array([k not in LINEAR_KNOBS for k in knobs], bool)
    kept = em.centre.copy()
    kept_dev = fit.deviance(kept)
    kept_state = em.state()
    found, log, damp, status = [], [], 1.0, "none"
    for it in range(plan.iterations):
        target, _, _, target_dev = step.fit()
        target = np.array(target, float)
        c = target if damp == 1.0 else kept + damp * (target - kept)  # (exactly the target: cached runs match)
        length = float(np.max(np.abs(c - kept)[moving] / span[moving])) if moving.any() else 0.0
        hope = kept_dev - target_dev  # what the kept emulator promises at its optimum
        if length < GN_CONVERGED_STEP or hope < GN_CONVERGED_DEVIANCE:
            status = "converged"
            progress(f"  iteration {it + 1}: converged (the next step is {length:.2f} of the design's half-width "
                     f"and would lower the deviance by {hope:.2f} at most)")
            break
        found.append([float(x) for x in c])
        cube, pts_c = _iteration_points(plan, knobs, half_width, c, it)
        yc = observe(pts_c)
        a_c, J_c, _, _, _, cov_c = regress(yc, cube, [-1] * len(cube), [], obs_names, centre=c, cov=True)
        em.recentre(c, a_c, J_c, cov_base=cov_c)
        dev_c = fit.deviance(c)
        keep = bool(dev_c < kept_dev)
        log.append({"iteration": it + 1, "centre": _factors(knobs, c), "step": length, "damping": damp,
                    "promised_deviance": target_dev,
                    "deviance_at_centre": dev_c, "kept_deviance_before": kept_dev, "kept": keep})
        progress(f"  iteration {it + 1}: step {length:.2f} x half-width, deviance at the new centre {dev_c:.2f} "
                 f"against {kept_dev:.2f}: " + ("kept" if keep else "not kept, back to the design before"))
        if keep:
            gain = kept_dev - dev_c
            kept, kept_dev, kept_state, damp = c, dev_c, em.state(), 1.0
            if gain < GN_CONVERGED_DEVIANCE:  # the floor of the valley: a further step would wander along it
                status = "converged"
                break
        else:
            em.restore(kept_state)
            damp *= 0.5
            if damp <= 0.5 ** GN_MAX_HALVINGS:
                status = "no better design"
                break
        status = "iteration limit"
    return found, log, status


TRUTH = "__truth__"  # the scorer's key for the twin experiments' known answer (not a candidate)


def _iteration_points(plan, knobs, half_width, centre, it):
    """Gauss-Newton iteration ``it``'s hypercube around ``centre`` and its simulator points."""
    cube = plan.hypercube(half_width, centre, batch=it + 1)
    return cube, [point(factors=_factors(knobs, t), seed=plan.lhs_seed(it + 1, i)) for i, t in enumerate(cube)]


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

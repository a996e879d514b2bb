"""SIMEX and an errors-in-variables profile fit of the right effect's strength (session 34)."""
import json
import pathlib
import sys

import numpy as np
from scipy import optimize

from _trials import diagnosed, effect_trials, simulator
from taichi_rock.gap import diagnose as dg
from taichi_rock.gap.data import sigma_ln

LAMS = (0.5, 1.0, 1.5, 2.0)


def fit_one(f, e, start_th, s0, residuals):
    nk = f.em.J.shape[1]
    klo, khi = f.knob_bounds()
    x0 = np.append(np.clip(start_th, klo, khi), s0)
    r = optimize.least_squares(lambda x: residuals(x[:nk], e, x[nk]), x0,
                               bounds=(np.append(klo, 0), np.append(khi, 1)), diff_step=1e-4)
    return r.x[:nk], float(r.x[nk])


def simex(f, e, th0, s0, B=10, seed=0):
    """Mean refitted (theta, s) with D_e perturbed by lambda x its regression covariance, and the
    strength extrapolated to lambda = -1 (quadratic, linear)."""
    em = f.em
    rng = np.random.default_rng(seed)
    cols = [1 + em.J.shape[1] + em.groups.index((e, st)) for st in em.strengths[1:]]
    C = em.cov[:, cols][:, :, cols] * np.square(em.sd_sim)[:, None, None]  # rows x 2 x 2
    Lc = np.linalg.cholesky(C + 1e-15 * np.eye(len(cols)))
    keep = [np.array(d) for d in em.deltas[e]]
    res = {0.0: (th0, s0)}
    for lam in LAMS:
        ss, ths = [], []
        for _ in range(B):
            eps = np.einsum("rij,rj->ri", Lc, rng.standard_normal((len(em.ids), len(cols))))
            em.deltas[e] = [k + np.sqrt(lam) * eps[:, j] for j, k in enumerate(keep)]
            th, s = fit_one(f, e, th0, s0, f._residuals)
            ss.append(s)
            ths.append(th)
        em.deltas[e] = keep
        res[lam] = (np.mean(ths, 0), float(np.mean(ss)))
    lam = np.array(sorted(res))
    S = np.array([res[v][1] for v in lam])
    T = np.array([res[v][0] for v in lam])
    s_q = float(np.polyval(np.polyfit(lam, S, 2), -1.0))
    s_l = float(np.polyval(np.polyfit(lam, S, 1), -1.0))
    th_q = np.array([np.polyval(np.polyfit(lam, T[:, j], 2), -1.0) for j in range(T.shape[1])])
    klo, khi = f.knob_bounds()
    return S, float(np.clip(s_q, 0, 1)), float(np.clip(s_l, 0, 1)), np.clip(th_q, klo, khi)


def main():
    sim = simulator()
    out = []
    for name in effect_trials(sys.argv[1:]):
        f, res, hidden, strue, wrows = diagnosed(sim, name)
        fw = dg.Fitter(f.em, wrows, np.array([sigma_ln(r) for r in wrows]), emulator_sd=True)
        th0, s0, _, _ = f.fit(hidden)
        # errors-in-variables profile ("Deming"): chi2 with the emulator's variance, no log term
        thd, sd_ = fit_one(f, hidden, th0, s0, lambda th, e, s: f.z(th, e, s))
        S, sq, sl, thq = simex(f, hidden, th0, s0)
        g0 = next(c["withheld_gap"] for c in res["ranking"] if c["effect"] == hidden)

        def gw(th, s):
            return dg.rms(fw.z(th, hidden, s))
        rec = dict(trial=name, true=strue, naive=s0, deming=sd_, simex_q=sq, simex_l=sl, S=list(map(float, S)),
                   gap_before=res["gap_before"]["withheld"], gap_naive=g0, gap_naive_check=gw(th0, s0),
                   gap_deming=gw(thd, sd_), gap_simex=gw(thq, sq), gap_simex_s_only=gw(th0, sq),
                   truth_gap=res["truth"]["withheld"])
        out.append(rec)
        print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in rec.items() if k != "S"}),
              [round(x, 3) for x in S], flush=True)
    pathlib.Path(__file__).with_suffix(".json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

"""As the emulator-world probe, with the noise correlated across rows as the residuals of the
design's baseline and hypercube runs are (session 34; default: the 12 effect trials of lab 1)."""
import json
import sys

import numpy as np

from _trials import diagnosed, effect_trials, simulator
from taichi_rock.gap import diagnose as dg
from taichi_rock.gap.identify import _with_lab

_regressions = []
_regress = dg.regress


def _capture(Y, theta, groups, *a, **k):
    _regressions.append((np.array(Y), np.array(theta), list(groups)))
    return _regress(Y, theta, groups, *a, **k)


dg.regress = _capture


def main():
    sim = simulator()
    for name in effect_trials(sys.argv[1:], lab1_only=True):
        _regressions.clear()
        f, _, hidden, st, _ = diagnosed(sim, name)
        th0 = np.zeros(f.em.J.shape[1])
        Y, theta, groups = _regressions[0]
        # residuals of the baseline and hypercube runs against a per-row linear fit in the knobs
        base = np.array([g < 0 for g in groups])
        X = np.column_stack([np.ones(base.sum()), theta[base]])
        Yb = Y[base][:, f.sel]
        ok = np.all(np.isfinite(Yb), axis=1)
        R = Yb[ok] - X[ok] @ np.linalg.lstsq(X[ok], Yb[ok], rcond=None)[0]
        C = np.corrcoef(R.T)
        L = np.linalg.cholesky(C + 1e-9 * np.eye(len(C)))
        y0 = f.em.ln(th0, hidden, st)[f.sel]
        sd = f.sd_total(th0, hidden, st)
        out = {}
        for tag, corr in (("independent", False), ("correlated", True)):
            rng = np.random.default_rng(1)
            ss = []
            for _ in range(20):
                zz = rng.standard_normal(len(y0))
                ss.append(_with_lab(f, y0 + sd * (L @ zz if corr else zz)).fit(hidden)[1])
            out[tag] = round(float(np.median(ss)), 3)
        off = C[~np.eye(len(C), dtype=bool)]
        print(json.dumps(dict(trial=name, true=st, naive=round(f.fit(hidden)[1], 3), **out,
                              mean_abs_corr=round(float(np.mean(np.abs(off))), 2), max_corr=round(float(off.max()), 2),
                              n_resid=int(ok.sum()))), flush=True)


if __name__ == "__main__":
    main()

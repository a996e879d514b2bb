"""The right effect's strength fitted with the knobs held at the preset, and the profile deviance
over the knobs at s = 0.25, 0.5, 0.75, 1 (session 34)."""
import json
import sys

import numpy as np
from scipy import optimize

from _trials import diagnosed, effect_trials, simulator


def s_only(f, e, th, use_sd):
    best = None
    for s0 in (0.15, 0.5, 0.9):
        def fun(x):
            if use_sd:
                return f._residuals(th, e, x[0])
            return (f.em.ln(th, e, x[0])[f.sel] - f.lab) / f.sd
        r = optimize.least_squares(fun, [s0], bounds=([0], [1]), diff_step=1e-4)
        v = float(np.sum(r.fun ** 2))
        if best is None or v < best[1]:
            best = (float(r.x[0]), v)
    return best


def main():
    sim = simulator()
    for name in effect_trials(sys.argv[1:]):
        f, _, hidden, st, _ = diagnosed(sim, name)
        nk = f.em.J.shape[1]
        th0 = np.zeros(nk)
        naive = f.fit(hidden)
        a, b = s_only(f, hidden, th0, True), s_only(f, hidden, th0, False)
        prof = []
        klo, khi = f.knob_bounds()
        for s in (0.25, 0.5, 0.75, 1.0):
            r = optimize.least_squares(lambda x, s=s: f._residuals(x, hidden, s), np.zeros(nk), bounds=(klo, khi))
            prof.append(round(float(np.sum(r.fun ** 2)), 2))
        rec = dict(trial=name, true=st, naive=round(naive[1], 3), naive_dev=round(naive[3], 2),
                   s_knobs_fixed=round(a[0], 3), dev_knobs_fixed=round(a[1], 2), s_knobs_fixed_nosd=round(b[0], 3),
                   dev_truth=round(f.deviance(th0, hidden, st), 2), profile_dev=prof,
                   knobs=[round(float(x), 2) for x in naive[0]])
        print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    main()

"""The right effect's strength fitted with each calibration lab value taken as what it is, an
arithmetic mean of n specimens: its ln shifted down by (1 - 1/n)(sd_lab^2 + sd_sim^2) / 2, the
expected excess of ln(mean) over mean(ln) for lognormal specimens, so that it compares with the
emulator's mean of ln y (session 34)."""
import json
import sys

import numpy as np

from _trials import diagnosed, effect_trials, simulator
from taichi_rock.gap import diagnose as dg
from taichi_rock.gap.data import specimens

_init = dg.Fitter.__init__


def _lab_as_geometric_mean(self, em, rows, sd_lab, *a, **k):
    _init(self, em, rows, sd_lab, *a, **k)
    n = np.array([specimens(r) for r in rows], float)
    self.lab = self.lab - (1 - 1 / n) * (np.square(sd_lab) + np.square(em.sd_sim[self.sel])) / 2


dg.Fitter.__init__ = _lab_as_geometric_mean  # wraps _trials' capture, so the captured Fitter is shifted


def main():
    sim = simulator()
    for name in effect_trials(sys.argv[1:]):
        f, res, hidden, st, _ = diagnosed(sim, name)
        plain = next(c["strength"] for c in res["ranking"] if c["effect"] == hidden)  # (the shifted fit)
        print(json.dumps(dict(trial=name, true=st, fitted_shifted_lab=round(f.fit(hidden)[1], 3),
                              ranked_first=res["ranking"][0]["effect"] == hidden, check=round(plain, 3))), flush=True)


if __name__ == "__main__":
    main()

"""The right effect fitted to 20 noisy copies of each truth drawn from the emulator (session 34);
EMSD=interpolated for `--emulator-sd interpolated`."""
import json
import os
import pathlib
import sys

import numpy as np

from _trials import diagnosed, effect_trials, simulator
from taichi_rock.gap.identify import _with_lab

EMSD = os.environ.get("EMSD", "include")


def main():
    sim = simulator()
    out = []
    for name in effect_trials(sys.argv[1:]):
        f, res, hidden, st, _ = diagnosed(sim, name, emulator_sd=EMSD)
        th0 = np.zeros(f.em.J.shape[1])
        y0 = f.em.ln(th0, hidden, st)[f.sel]
        sd = f.sd_total(th0, hidden, st)
        rng = np.random.default_rng(1)
        ss = [_with_lab(f, y0 + sd * rng.standard_normal(len(y0))).fit(hidden)[1] for _ in range(20)]
        zt = f.z(th0, hidden, st)
        obs = {}
        for r, z in zip(f.rows, zt):
            obs.setdefault(f"{r['test']}:{r['observable']}", []).append(float(z))
        naive = f.fit(hidden)
        rec = dict(trial=name, true=st, naive=naive[1], emu_median=float(np.median(ss)),
                   emu_q=[float(np.quantile(ss, q)) for q in (0.25, 0.75)],
                   truth_z_by_obs={k: round(float(np.mean(v)), 2) for k, v in obs.items()},
                   naive_knobs=[round(float(x), 3) for x in naive[0]])
        out.append(rec)
        print(json.dumps(rec), flush=True)
    (pathlib.Path(__file__).parent / f"emulator_world_{EMSD}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()

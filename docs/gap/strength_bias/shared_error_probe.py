"""The design realisations' shared error, measured on the runs themselves (session 35, rule 3 (a)).

For every effect trial of the twin table: the hidden effect at the hidden strength on the
candidates' design realisations (seeds START .. START + 4) against the same model on the trial's
5 lab specimens (seeds 1000 + seed, 2000 + seed, ...; their values before the lab noise), per
row: d = mean ln y (design) - mean ln y (lab). Printed per row: the mean of d over the trials,
in units of sd / sqrt(5) (sd: the realisation sd of ln y pooled over the trials' 10 runs about
their two group means), and the share of trials with d < 0. Every run must be in the cache.

    python docs/gap/strength_bias/shared_error_probe.py START [N] > shared_error_START-END.json

(from the repository root: the cache path is relative to it).
"""
import json
import os
import sys

os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")  # stdout is the JSON

import numpy as np
from _trials import TRIALS, effect_trials, simulator

from taichi_rock.gap import synth
from taichi_rock.gap.simulators import point


def main():
    start = int(sys.argv[1]) if len(sys.argv) > 1 else 0
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    sim = simulator()
    rows = synth.synthesize(sim, "kirchberg", "standard", {}, 0, specimens=1)  # the rows' ids and conditions
    d, ss, dof = {}, {}, {}
    for name in effect_trials():
        _, eff, _, seed = TRIALS[name]
        design = sim.observe([point(effects=eff, seed=r) for r in range(start, start + n)], rows,
                              allow_failed=True)
        lab = sim.observe([point(effects=eff, seed=synth.specimen_seed(seed, j)) for j in range(5)], rows,
                           allow_failed=True)
        for r in rows:
            a = np.log([v[r["id"]] for v in design])
            b = np.log([v[r["id"]] for v in lab])
            if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
                continue
            d.setdefault(r["id"], []).append(a.mean() - b.mean())
            ss[r["id"]] = ss.get(r["id"], 0.0) + np.sum((a - a.mean()) ** 2) + np.sum((b - b.mean()) ** 2)
            dof[r["id"]] = dof.get(r["id"], 0) + len(a) + len(b) - 2
    out = {}
    for rid, v in d.items():
        sd = np.sqrt(ss[rid] / dof[rid])
        v = np.array(v)
        out[rid] = dict(trials=len(v), mean_d=round(float(v.mean()), 4), sd=round(float(sd), 4),
                        mean_d_units=round(float(v.mean() / (sd / np.sqrt(5))), 2),
                        share_below=round(float(np.mean(v < 0)), 2))
    print(json.dumps({"effect_seeds": [start, start + n - 1], "rows": out}, indent=1))


if __name__ == "__main__":
    main()

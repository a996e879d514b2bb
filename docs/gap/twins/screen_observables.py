"""Screen of compression-test observables over the cached design runs (session 44, rule 12).

    python docs/gap/twins/screen_observables.py [CACHE] > docs/gap/twins/screen_observables.md

For each candidate effect at strength 0.5 and 1, the shift of the mean ln value over its 20
design realisations (seeds 0-19, preset knobs) against the baseline's 28 realisations at the
preset (the design's 3 noise seeds and the control labs' 25 specimens), per test and observable,
with the baseline's seed sd. No fit and no lab value: what each observable could tell apart.
"""
import math
import sys

import numpy as np

from taichi_rock.gap import effects as fx
from taichi_rock.gap import synth, twins
from taichi_rock.gap.simulators import DEMSimulator, point

OBSERVABLES = ("peak_axial_stress", "strain_at_peak", "volumetric_reversal_stress", "volumetric_strain_at_reversal",
               "crack_initiation_stress")


def main(cache="results/gap/cache"):
    sim = DEMSimulator("kirchberg", cache_dir=cache, progress=lambda m: None)
    rows = [r for r in synth.parse_tests("extended") if r["observable"] in OBSERVABLES]
    groups = {"baseline": [point(seed=s) for s in range(3)]}
    for t in twins.trial_list(3):
        if t[0].startswith("control"):
            groups["baseline"] += [point(seed=synth.specimen_seed(t[3], j)) for j in range(5)]
    for e in fx.candidates():
        for s in (0.5, 1.0):
            groups[f"{e}@{s:g}"] = [point(effects={e: s}, seed=k) for k in range(20)]
    ln = {}
    for g, pts in groups.items():
        vals = sim.observe(pts, rows, allow_failed=True)
        ln[g] = {r["id"]: np.array([math.log(v[r["id"]]) for v in vals if v[r["id"]] > 0]) for r in rows}
    names = [g for g in groups if g != "baseline"]
    print("| row | baseline seed sd | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for r in rows:
        b = ln["baseline"][r["id"]]
        print(f"| {r['id']} | {b.std(ddof=1):.3f} | "
              + " | ".join(f"{ln[g][r['id']].mean() - b.mean():+.2f}" for g in names) + " |")


if __name__ == "__main__":
    main(*sys.argv[1:])

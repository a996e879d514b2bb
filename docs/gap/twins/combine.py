"""One twin table from the trials of several ``taichi-rock gap twins --trials ...`` calls on one
cache, in the order of the full table (``twins.trial_list``), summarised as the full command
would (``twins.table``).

    python docs/gap/twins/combine.py [--effect-seeds N] [--sim-sd pooled|per-effect] [--tests standard|extended] \
        [--noise-corr none|within-run] \
        OUT.md WALL_S "COMMAND" A/trials.json B/trials.json ...

``--effect-seeds`` (default 10), ``--sim-sd`` (default pooled), ``--tests`` (default standard)
and ``--noise-corr`` (default none) must be the calls' own: they only word the table's preamble,
the rows are the calls' trials as they are.

Each trial's diagnosis depends only on its synthetic lab and the shared design runs, so the
table equals the one the same command without ``--trials`` writes from the same cache (which
would diagnose all 30 trials again, about 30 min here)."""
import argparse
import json
import pathlib

from taichi_rock.gap import synth, twins
from taichi_rock.io import atomic_write_text


def main(out, wall, command, *paths, effect_seeds=10, sim_sd="pooled", tests="standard", noise_corr="none"):
    missing = [p for p in paths if not pathlib.Path(p).is_file()]
    if missing:
        raise SystemExit(f"combine.py: trials file(s) not found: {', '.join(missing)} (give each call's trials.json)")
    rows = {r["trial"]: r for p in paths for r in json.loads(pathlib.Path(p).read_text())}
    order = [t[0] for t in twins.trial_list(10)]
    unknown = sorted(set(rows) - set(order))
    if unknown:
        raise SystemExit(f"combine.py: not twin trials of `twins.trial_list`: {', '.join(unknown)}")
    results = sorted(rows.values(), key=lambda r: order.index(r["trial"]))
    plan = twins.design_plan((0.5, 1.0), effect_seeds=effect_seeds)
    text = twins.table(results, "DEMSimulator", command, float(wall), (0.5, 1.0), plan.as_dict(), 5, "include",
                       synth.parse_tests(tests), sim_sd=sim_sd,
                       split="shows-most" if any(r.get("regime_gaps") for r in results) else "fixed",
                       noise_corr=noise_corr)
    atomic_write_text(pathlib.Path(out), text)
    atomic_write_text(pathlib.Path(out).with_suffix(".json"), json.dumps(results, indent=1))
    print(f"wrote {out}: {len(results)} trials")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--effect-seeds", type=int, default=10)
    ap.add_argument("--sim-sd", choices=["pooled", "per-effect"], default="pooled")
    ap.add_argument("--tests", choices=["standard", "extended"], default="standard")
    ap.add_argument("--noise-corr", choices=["none", "within-run"], default="none")
    ap.add_argument("out")
    ap.add_argument("wall", type=float)
    ap.add_argument("command")
    ap.add_argument("trials", nargs="+")
    a = ap.parse_args()
    main(a.out, a.wall, a.command, *a.trials, effect_seeds=a.effect_seeds, sim_sd=a.sim_sd, tests=a.tests,
         noise_corr=a.noise_corr)

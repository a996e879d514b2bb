"""The shows-most split of every (effect, strength) on the current code, from the design runs
alone (no synthetic lab), against a committed twin table's (rule 17 of
``docs/gap/strength_bias/rules.md``):

    python docs/gap/twins/regime_check.py docs/gap/twins/trials_43_shows_most.json OUT.json

Runs (or reads from ``--cache``) the design of the committed command (``--strengths 0.5,1
--effect-seeds 20``, coarse Kirchberg II), then ``regime.regime_gaps`` for each (effect,
strength) the table holds, nearest ties first, with 5 specimens, and prints both sets of
noise-free gaps and splits.
"""
import argparse
import json
import pathlib


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("committed")
    ap.add_argument("out")
    ap.add_argument("--cache", default="results/gap/cache")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from taichi_rock.gap import regime, synth, twins
    from taichi_rock.gap.cli import make_simulator
    from taichi_rock.gap.diagnose import HALF_WIDTH
    old = {}
    for r in json.loads(pathlib.Path(args.committed).read_text()):
        if r.get("regime_gaps"):
            old.setdefault((r["hidden"], float(r["strength"])), (r["withheld"], r["regime_gaps"]))
    # the simulator and Dask cluster exactly as `taichi-rock gap twins` makes them
    sim, close = make_simulator(argparse.Namespace(simulator="dem", scheduler=None, workers=args.workers,
                                                   resolution="coarse", cache=args.cache), "kirchberg")
    try:
        design = {"strengths": (0.5, 1.0), "lhs_points": None, "effect_seeds": 20, "effect_seed_start": 0}
        rows = synth.parse_tests("standard")
        plan = twins.design_plan(**design)
        sim.observe([p for _, _, p in plan.design_points(HALF_WIDTH)], rows, allow_failed=True)
        out = []
        # the nearest ties of the committed splits first: those the fix may move
        order = sorted(old.items(), key=lambda kv: -(regime.runner_up_share(kv[1][1]) or 0.0))
        for (effect, strength), (w_old, g_old) in order:
            g = regime.regime_gaps(sim, rows, design, effect, strength, 5)
            w = regime.shows_most(g)
            out.append({"effect": effect, "strength": strength, "withheld_committed": w_old, "withheld": w,
                        "gaps_committed": g_old, "gaps": g, "runner_up_share": regime.runner_up_share(g)})
            pathlib.Path(args.out).write_text(json.dumps(out, indent=1))  # what is done so far survives a kill
            print(f"{effect}@{strength:g}: {w_old} -> {w}; " + ", ".join(
                f"{k.replace('test=', '')} {g_old.get(k) or 0:.2f} -> {v or 0:.2f}" for k, v in g.items()), flush=True)
    finally:
        close()


if __name__ == "__main__":
    main()

"""``taichi-rock gap synth | diagnose | effects | signature | twins | wall``."""
from __future__ import annotations

import argparse
import json
import pathlib
import sys


def add_parser(sub):
    g = sub.add_parser("gap", help="sim-to-real gap diagnosis: where, which unmodelled effect, how far it shrinks")
    gs = g.add_subparsers(dest="gap_command", required=True)
    e = gs.add_parser("effects", help="list the candidate unmodelled effects")
    e.add_argument("--json", action="store_true")
    e.set_defaults(func=cmd_effects)
    s = gs.add_parser("synth", help="synthetic lab data from the simulator with a hidden effect (twin experiments)")
    s.add_argument("--effect", required=True, help="NAME=STRENGTH (strength in [0, 1]) or 'none'")
    s.add_argument("--rock", default="kirchberg")
    s.add_argument("--tests", default="standard",
                   help="e.g. ucs,brazilian,cstbd:theta=0,triaxial:s3=10/20/30MPa (that is 'standard'; 'extended' "
                        "adds to ucs and triaxial the observables the other has: ucs+, triaxial+)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--specimens", type=_positive_int("--specimens"), default=1,
                   help="specimens (realisations) per condition, one row each (default 1)")
    s.add_argument("--out", required=True, help="CSV file to write")
    _sim_args(s)
    s.set_defaults(func=cmd_synth)
    g2 = gs.add_parser("signature", help="how an effect moves each observable: ln(y_effect / y_baseline) per "
                       "test and condition, from simulator runs")
    g2.add_argument("--effect", required=True, help="effect name")
    g2.add_argument("--strengths", default="0.5,1", help="strengths to run (comma list in (0, 1])")
    g2.add_argument("--rock", default="kirchberg")
    g2.add_argument("--tests", default="standard", help="as for gap synth")
    g2.add_argument("--seeds", type=int, default=1, help="realisations (seeds 0..N-1); the mean ln ratio is reported")
    g2.add_argument("--out", default=None, help="JSON file to write")
    _sim_args(g2)
    g2.set_defaults(func=cmd_signature)
    d = gs.add_parser("diagnose", help="diagnose the gap between the simulator and lab rows")
    d.add_argument("--lab", required=True, help="lab CSV (lab-table schema); 'thesis' = the shipped thesis table")
    d.add_argument("--rock", default=None, help="rock of the rows to use (default: the only rock in the file)")
    d.add_argument("--withhold", required=True, help="selector of the withheld rows, e.g. 'test=triaxial,s3>=20MPa'")
    d.add_argument("--use", default=None, help="selector of the rows to use at all (default: every usable row)")
    d.add_argument("--budget", type=int, default=None, help="most simulator runs (the plan is trimmed to fit)")
    d.add_argument("--knobs", default=None, help="calibration knobs (default: one per observable family)")
    d.add_argument("--candidates", default=None, help="comma list of effects to consider (default: all candidates)")
    d.add_argument("--noise-seeds", type=int, default=3)
    d.add_argument("--verify-seeds", type=int, default=2)
    d.add_argument("--iterations", type=int, default=0,
                   help="most Gauss-Newton steps: re-estimate the knob regression on a new hypercube towards the "
                        "fitted baseline (--lhs-points runs per condition each), kept where its runs fit better, "
                        "else the next step goes half as far; stops early once converged. Use when the "
                        "verification shows a large emulator error or the baseline stops at the design's edge")
    d.add_argument("--strengths", default="0.5,1", help="design strengths of the emulator (comma list in (0, 1])")
    _design_args(d)
    d.add_argument("--out", required=True)
    _sim_args(d)
    d.set_defaults(func=cmd_diagnose)
    t = gs.add_parser("twins", help="twin experiments: hidden effects, controls; writes the table of all trials "
                      "(a rerun with the same settings resumes at the first trial not finished)")
    t.add_argument("--out", default="docs/gap_twins.md")
    t.add_argument("--verify-seeds", type=int, default=0)
    t.add_argument("--trials", default=None, help="comma list of trial names (default: all)")
    t.add_argument("--specimens", type=_positive_int("--specimens"), default=twins_specimens(),
                   help="synthetic specimens per condition; the diagnosis sees their mean (default %(default)s)")
    t.add_argument("--strengths", default="0.5,1", help="design strengths of the emulator (comma list in (0, 1])")
    t.add_argument("--replicates", type=_positive_int("--replicates"), default=1,
                   help="synthetic labs (lab seeds) per effect trial, 1-10; lab k of trial NAME is NAME#k "
                        "(default %(default)s)")
    t.add_argument("--tests", default="standard",
                   help="the synthetic labs' tests, as for gap synth: standard (%(default)s) or extended (the UCS "
                        "and triaxial tests with the same seven observables each)")
    t.add_argument("--split", default="fixed", choices=twins_splits(),
                   help="fixed: each trial's listed withheld rows; shows-most: an effect trial withholds the regime "
                        "where its hidden effect shows most, chosen from the design runs before any lab value is "
                        "seen (taichi_rock.gap.regime; default %(default)s)")
    _design_args(t)
    _sim_args(t)
    t.set_defaults(func=cmd_twins)
    w = gs.add_parser("wall", help="how well the up-front wall time holds on this machine: the run cost model "
                      "replayed on the cache's history, and the diagnoses logged there")
    w.add_argument("--cache", default="results/gap/cache", help="folder of the DEM runs")
    w.add_argument("--pause", type=float, default=25.0, help="s between two runs' finish that starts a new batch")
    w.add_argument("--least", type=_positive_int("--least"), default=20, help="smallest batch replayed")
    w.set_defaults(func=cmd_wall)


def noise_corr_choices():
    from .diagnose import NOISE_CORR
    return NOISE_CORR


def twins_splits():
    from .twins import SPLITS
    return list(SPLITS)


def twins_specimens():
    from .twins import SPECIMENS
    return SPECIMENS


def _design_args(p):
    from .diagnose import EMULATOR_SD
    p.add_argument("--lhs-points", type=_positive_int("--lhs-points"), default=None,
                   help="knob settings of the Latin hypercube (default 4 x knobs + 4)")
    p.add_argument("--effect-seeds", type=_positive_int("--effect-seeds"), default=3,
                   help="realisations per candidate and strength (default 3)")
    p.add_argument("--effect-seed-start", type=int, default=0,
                   help="first realisation (seed) of the candidates' design runs (default 0: seeds 0, 1, ..., the "
                        "first of them shared with the baseline's noise seeds); a higher start draws the "
                        "candidates' realisations anew")
    p.add_argument("--knob-bound", choices=("design", "wide"), default="design",
                   help="fits stay inside the emulator's design hypercube (design, default) or range over x/ 12 "
                        "around the preset (wide, the behaviour before session 16)")
    p.add_argument("--emulator-sd", choices=EMULATOR_SD, default="include",
                   help="add the emulator's own uncertainty to every standardised residual (include, default), the "
                        "same with its variance interpolated linearly between the design strengths (interpolated), "
                        "or standardise by the data's sd alone (ignore, the behaviour before session 17)")
    p.add_argument("--noise-pool", choices=("observable", "test"), default="observable",
                   help="pool the simulated realisation sd over the rows of one observable (default) or of one "
                        "observable within one test (UCS and triaxial apart)")
    p.add_argument("--noise-corr", choices=noise_corr_choices(), default="none",
                   help="none: the rows' z independent; within-run: the observables of one run (one test at one "
                        "condition) correlated as the design's realisations are (default %(default)s)")
    p.add_argument("--sim-sd", choices=("pooled", "per-effect"), default="pooled",
                   help="one realisation sd for every model (pooled, default) or, for a model with an effect, "
                        "the spread of that effect's own design runs (per-effect)")
    p.add_argument("--no-identify", dest="identify", action="store_false",
                   help="leave out the table of what the calibration rows can tell apart (taichi_rock.gap.identify; "
                        "about ten fits per candidate and strength)")
    p.add_argument("--identify-draws", type=_positive_int("--identify-draws", 0), default=0,
                   help="Monte Carlo of the ranking: noisy copies of the truth (twins) or of the chosen effect, "
                        "refitted; the share ranked first if the emulator were the world (default 0: off)")


def _positive_int(flag, least=1):
    def conv(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: expected a whole number >= {least}") from None
        if v < least:
            raise argparse.ArgumentTypeError(f"{flag} {v}: must be >= {least}")
        return v
    return conv


def _sim_args(p):
    p.add_argument("--simulator", choices=["dem", "analytic"], default="dem",
                   help="dem: the DEM through Dask; analytic: the closed-form stand-in (tests)")
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--cache", default="results/gap/cache", help="folder of the DEM runs (reused between calls)")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")


def make_simulator(args, rock):
    from .simulators import AnalyticSimulator, DEMSimulator
    if args.simulator == "analytic":
        return AnalyticSimulator(), None
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        import os
        cluster = LocalCluster(n_workers=args.workers or os.cpu_count(), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    sim = DEMSimulator(rock, resolution=args.resolution, cache_dir=args.cache, client=client,
                       progress=lambda m: print(m, file=sys.stderr))

    def close():
        client.close()
        if cluster is not None:
            cluster.close()
    return sim, close


def _strengths(text):
    from ..params import ParameterError
    try:
        v = tuple(sorted(float(x) for x in text.split(",") if x.strip()))
    except ValueError:
        raise ParameterError(f"--strengths {text!r}: expected a comma list of numbers in (0, 1]") from None
    if not v or v[0] <= 0 or v[-1] > 1:
        raise ParameterError(f"--strengths {text!r}: every strength must lie in (0, 1]")
    return v


def cmd_effects(args):
    from . import effects
    if args.json:
        print(json.dumps(effects.describe(), indent=1))
        return 0
    for e in effects.describe():
        flag = "" if e["candidate"] else "  [not a candidate: synthetic data only]"
        print(f"{e['name']}{flag}\n  {e['description']}")
        for p in e["parameters"]:
            print(f"  - {p['name']} [{p['unit']}]: off {p['off']}, strength 0.5 -> {p['at_strength_0.5']:.4g}, "
                  f"strength 1 -> {p['at_strength_1']}; {p['help']}")
    return 0


def cmd_wall(args):
    from ..params import ParameterError
    from . import wall
    cache = pathlib.Path(args.cache)
    if not (cache / "runs").is_dir():
        raise ParameterError(f"--cache {args.cache}: no runs folder there (a gap cache holds runs/)")
    rows = wall.replay(wall.cached_costs(cache), args.pause, args.least)
    print(f"run cost model replayed on {cache}: each batch (runs finishing within {args.pause:g} s of the "
          f"last) priced from the runs before it; seconds summed over the runs (one worker)")
    for n, act, priced in rows:
        print(f"  {n:5d} runs: took {act:8.0f} s, priced {priced:8.0f} s, took / priced {act / priced:.2f}")
    if rows:
        r = sorted(a / p for _, a, p in rows)
        print(f"  took / priced: median {r[len(r) // 2]:.2f}, range {r[0]:.2f}-{r[-1]:.2f}, "
              f"{sum(x <= wall.WALL_BAND for x in r)} of {len(r)} within the default bound x {wall.WALL_BAND}")
    log = cache / wall.WALL_LOG
    for line in (log.read_text().splitlines() if log.exists() else []):
        e = json.loads(line)
        print(f"  diagnosis ({e.get('rock')}, {e['new_runs']} new runs): predicted {e['predicted_s']:.0f} s, "
              f"stated bound {e['bound_s'] or float('nan'):.0f} s, took {e['wall_s']:.0f} s")
    factor, n = wall.band(cache)
    print(f"the next diagnosis states predicted x {factor:.2f}: the worst took / predicted of the {n} latest logged "
          f"diagnoses predicted >= {wall.BAND_MIN_S:g} s with new runs, at least x {wall.WALL_BAND:g} until {wall.BAND_MIN_LOGGED} "
          "are logged")
    return 0


def cmd_synth(args):
    from . import effects, synth
    eff = effects.parse(args.effect)
    synth.parse_tests(args.tests)  # validate before starting a cluster
    sim, close = make_simulator(args, args.rock)
    try:
        rows = synth.synthesize(sim, args.rock, args.tests, eff, args.seed, specimens=args.specimens)
    finally:
        if close:
            close()
    synth.write_csv(args.out, rows)
    print(f"wrote {len(rows)} rows to {args.out}")
    return 0


def signature(sim, rows, effect: str, strengths, seeds: int) -> list:
    """Per row: the baseline value and ln(y at each strength / y baseline), averaged over seeds
    (common random numbers: each seed's effect run against the same seed's baseline)."""
    import math
    from .simulators import point
    pts = [point(effects={}, seed=k) for k in range(seeds)]
    pts += [point(effects={effect: s}, seed=k) for s in strengths for k in range(seeds)]
    vals = sim.observe(pts, rows)
    out = []
    for r in rows:
        base = [vals[k][r["id"]] for k in range(seeds)]
        item = {"test": r["test"], "s3_pa": r.get("s3_pa"), "theta_deg": r.get("theta_deg"),
                "load_ratio": r.get("load_ratio"), "observable": r["observable"],
                "baseline": sum(base) / seeds, "ln_ratio": {}}
        for i, s in enumerate(strengths):
            eff = [vals[seeds * (i + 1) + k][r["id"]] for k in range(seeds)]
            item["ln_ratio"][f"{s:g}"] = sum(math.log(e / b) for e, b in zip(eff, base)) / seeds
        out.append(item)
    return out


def cmd_signature(args):
    from ..io import atomic_write_text
    from ..params import ParameterError
    from . import effects, synth
    if args.effect not in effects.EFFECTS:
        raise ParameterError(f"--effect {args.effect!r} unknown; valid: {', '.join(sorted(effects.EFFECTS))}")
    if args.seeds < 1:
        raise ParameterError(f"--seeds = {args.seeds} must be >= 1")
    strengths = _strengths(args.strengths)
    rows = synth.parse_tests(args.tests)
    sim, close = make_simulator(args, args.rock)
    try:
        res = signature(sim, rows, args.effect, strengths, args.seeds)
    finally:
        if close:
            close()
    for r in res:
        cond = f"s3 {r['s3_pa'] / 1e6:g} MPa" if r["s3_pa"] is not None else (
            f"theta {r['theta_deg']:g}" if r["theta_deg"] is not None else "")
        lr = "  ".join(f"s={k}: {v:+.3f}" for k, v in r["ln_ratio"].items())
        print(f"{r['test']:10s} {cond:14s} {r['observable']:28s} baseline {r['baseline']:.4g}  ln ratio {lr}")
    if args.out:
        atomic_write_text(pathlib.Path(args.out), json.dumps({"effect": args.effect, "rock": args.rock,
                                                              "resolution": args.resolution, "seeds": args.seeds,
                                                              "rows": res}, indent=1))
        print(f"wrote {args.out}")
    return 0


def lab_path(text):
    if text == "thesis":
        return pathlib.Path(__file__).resolve().parents[1] / "labdata" / "thesis_lab_data.csv"
    return pathlib.Path(text)


def cmd_diagnose(args):
    from ..params import ParameterError
    from . import data, effects, report
    from .diagnose import diagnose
    path = lab_path(args.lab)
    rows, skipped = data.load_rows(path, args.rock)
    rocks_in = sorted({r["rock"] for r in rows})
    if len(rocks_in) > 1:
        raise ParameterError(f"--lab {args.lab}: rows of several rocks {rocks_in}; choose one with --rock")
    rock = rocks_in[0]
    if args.use:
        rows = data.select(rows, args.use)
    cal, held = data.split(rows, args.withhold)
    cands = None
    if args.candidates:
        cands = [c.strip() for c in args.candidates.split(",") if c.strip()]
        bad = [c for c in cands if c not in effects.EFFECTS]
        if bad:
            raise ParameterError(f"--candidates: unknown effect(s) {bad}; valid: {', '.join(effects.candidates())}")
    knobs = [k.strip() for k in args.knobs.split(",")] if args.knobs else None
    sim, close = make_simulator(args, rock)
    out = pathlib.Path(args.out)
    try:
        res = diagnose(sim, cal, held, budget=args.budget, candidates=cands, knobs=knobs, noise_seeds=args.noise_seeds,
                       verify_seeds=args.verify_seeds, strengths=_strengths(args.strengths),
                       iterations=args.iterations, lhs_points=args.lhs_points, effect_seeds=args.effect_seeds,
                       effect_seed_start=args.effect_seed_start, knob_bound=args.knob_bound,
                       emulator_sd=args.emulator_sd, noise_pool=args.noise_pool, noise_corr=args.noise_corr,
                       sim_sd=args.sim_sd, identify=args.identify, identify_draws=args.identify_draws,
                       progress=lambda m: print(m, file=sys.stderr))
    finally:
        if close:
            close()
    try:  # the report names the lab file relative to the working folder where it can
        shown = str(path.resolve().relative_to(pathlib.Path.cwd()))
    except ValueError:
        shown = str(path)
    res.update(lab=shown, rock=rock, skipped_rows=len(skipped))
    report.write(out, res)
    print(json.dumps({k: res[k] for k in ("verdict", "gap_kind", "gap_before", "gap_after", "withheld_shrinkage")},
                     indent=1, default=str))
    print(f"report: {out / 'report.md'}")
    return 0


def cmd_twins(args):
    from . import synth, twins
    synth.parse_tests(args.tests)  # validate before starting a cluster
    sim, close = make_simulator(args, "kirchberg")
    try:
        twins.run(sim, args.out, verify_seeds=args.verify_seeds, strengths=_strengths(args.strengths), tests=args.tests,
                  lhs_points=args.lhs_points, effect_seeds=args.effect_seeds,
                  effect_seed_start=args.effect_seed_start, specimens=args.specimens,
                  knob_bound=args.knob_bound, emulator_sd=args.emulator_sd, noise_pool=args.noise_pool,
                  sim_sd=args.sim_sd, identify=args.identify, identify_draws=args.identify_draws,
                  replicates=args.replicates, split=args.split, noise_corr=args.noise_corr,
                  only=[t.strip() for t in args.trials.split(",")] if args.trials else None,
                  command=" ".join(["taichi-rock", "gap", *sys.argv[2:]]) if sys.argv else "")
    finally:
        if close:
            close()
    print(f"wrote {args.out}")
    return 0

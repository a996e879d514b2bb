"""The ``taichi-rock`` command line. Units at this edge: SI unless an option says otherwise;
reports print MPa, GPa and mm."""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys


def _parse_sets(items):
    from taichi_rock.params import ParameterError
    out = {}
    for it in items or []:
        if "=" not in it:
            raise ParameterError(f"--set expects NAME=VALUE, got {it!r}")
        k, v = it.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def default_rock(cls) -> str:
    """The rock a scenario class builds when none is named (the tunnel: kirchberg; most: coconino)."""
    import inspect
    p = inspect.signature(cls.__init__).parameters.get("rock")
    return p.default if p is not None and isinstance(p.default, str) else "coconino"


def cmd_run(args):
    import scenarios
    from taichi_rock.params import SolverSettings
    from taichi_rock import io, runtime
    from taichi_rock.params import ParameterError
    sets = _parse_sets(args.set)
    if args.resume:  # the folder's run.json says what was run; only the resume flag is added
        out = pathlib.Path(args.resume)
        if not (out / "run.json").exists():
            raise ParameterError(f"--resume {out}: no run.json there (not a results folder of taichi-rock run)")
        spec = json.loads((out / "run.json").read_text())
        args.scenario, args.rock, args.seed, args.resolution = (spec[k] for k in ("scenario", "rock", "seed",
                                                                                  "resolution"))
        args.arch, args.precision = spec["arch"], spec["precision"]
        args.fast_math = spec.get("fast_math", True)  # folders written before session 25 ran with fast math
        sets = {**spec["options"], **sets, "resume": "true"}
    elif args.scenario is None:
        raise ParameterError("give a scenario (taichi-rock list shows them) or --resume DIR")
    if args.fast_math:  # the environment carries it into sweep workers too
        os.environ[runtime.FAST_MATH_ENV] = "1"
    elif args.resume:
        os.environ[runtime.FAST_MATH_ENV] = "0"
    cls = scenarios.get(args.scenario)
    for flag in ("srm", "lifetime"):  # --srm / --lifetime choose the mode of a scenario that has them
        if getattr(args, flag, False):
            if flag not in getattr(cls, "modes", ()):
                have = sorted(n for n, c in scenarios.SCENARIOS.items() if flag in getattr(c, "modes", ()))
                raise ParameterError(f"--{flag}: scenario {args.scenario!r} has no mode {flag!r} (valid for: "
                                     f"{', '.join(have)})")
            if sets.get("mode", flag) != flag:
                raise ParameterError(f"--{flag} contradicts --set mode={sets['mode']}")
            sets["mode"] = flag
    if "resume" in sets and "resume" not in cls.options:
        raise ParameterError(f"scenario {args.scenario!r} cannot be resumed (only creep scenarios checkpoint)")
    if args.checkpoint_every is not None:
        if "checkpoint_every_s" not in cls.options:
            raise ParameterError(f"--checkpoint-every: scenario {args.scenario!r} does not checkpoint")
        sets["checkpoint_every_s"] = args.checkpoint_every
    if args.rock is None:
        args.rock = default_rock(cls)
    res = args.resolution
    try:
        res = float(res)
    except ValueError:
        pass
    sc = cls(rock=args.rock, seed=args.seed, resolution=res, options=sets,
             settings=SolverSettings(), arch=args.arch, precision=args.precision)
    out = pathlib.Path(args.resume or args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not args.resume:
        io.write_json(out / "run.json", {"scenario": args.scenario, "rock": args.rock, "seed": args.seed,
                                         "resolution": args.resolution, "arch": args.arch,
                                         "precision": args.precision, "fast_math": runtime.default_fast_math(),
                                         "options": sets})
    summary = sc.run(out=out, progress=not args.quiet)
    keys = [k for k in ("scenario", "rock", "seed", "n_grains", "n_zones", "n_contacts", "steps", "wall_time_s")
            if k in summary]
    print(json.dumps({k: summary[k] for k in keys}))
    for k, unit, scale in (("peak_stress_pa", "MPa", 1e-6), ("crack_initiation_stress_pa", "MPa", 1e-6),
                           ("youngs_modulus_pa", "GPa", 1e-9),
                           ("tensile_strength_pa", "MPa", 1e-6), ("k_ic_pa_sqrt_m", "MPa m^0.5", 1e-6),
                           ("k_iic_pa_sqrt_m", "MPa m^0.5", 1e-6), ("lifetime_s", "s", 1.0)):
        if summary.get(k) is not None:
            label = k[:-2] if k.endswith("_s") else k.split("_pa")[0]
            print(f"{label}: {summary[k] * scale:.4g} {unit}")
    if "kirsch_sidewall_ratio" in summary:  # tunnel: the elastic stage's wall stresses
        def pair(prefix):
            return ", ".join(f"{w} {summary[f'{prefix}_{w}_ratio']:.3f}" for w in ("sidewall", "crown")
                             if summary.get(f"{prefix}_{w}_ratio") is not None)
        print(f"elastic wall stress / Kirsch: {pair('kirsch')}; / the finite plate (finite elements): "
              f"{pair('plate')}")
    if "factor_of_safety" in summary:
        b = summary.get("fos_bracket") or [None, None]
        if summary.get("failed_on_loading"):
            print("factor_of_safety: < 1 (collapsed under the unreduced strengths)")
        elif summary.get("fos_censored"):
            print(f"factor_of_safety: > {b[0]:.4g} (censored: stable up to the largest trial factor, srm_f_max)")
        else:
            print(f"factor_of_safety: {summary['factor_of_safety']:.4g} (stable {b[0]:.6g}, failed {b[1]:.6g})")
    if "poisson_ratio" in summary:
        print(f"poisson_ratio: {summary['poisson_ratio']:.3f}")
    if "censored" in summary:
        print(f"censored: {summary['censored']} (true: the time limit was reached first; a lower bound)")
    print(f"results in {out}/")
    if args.render:
        cmd_render(argparse.Namespace(folder=str(out)))
    return 0


def cmd_render(args):
    from viz import plots, render
    folder = pathlib.Path(args.folder)
    pics = render.render_folder(folder)
    header = (folder / "curves.csv").read_text().split("\n", 1)[0].split(",")
    if "time_s" in header:  # time-dependent run
        curves = [plots.creep_curves(folder)]
    elif "trial_factor" in header:  # strength reduction (arch, tunnel --srm)
        curves = [plots.srm_trials(folder)]
    elif "tangential_model_pa" in header:  # tunnel elastic stage (mode elastic)
        curves = [plots.wall_profile(folder)]
    else:
        curves = [plots.stress_strain(folder), plots.energies(folder)]
    print(f"rendered {', '.join(v for k, v in pics.items() if k != 'render_time_s')} "
          f"({pics['render_time_s']:.2f} s per picture) and {', '.join(curves)}")
    return 0


def cmd_report(args):
    from viz import report
    path = report.write_report(args.folder)
    print(f"report: {path}")
    return 0


def cmd_list(args):
    import scenarios
    from taichi_rock import rocks
    print("scenarios:")
    for name, cls in sorted(scenarios.SCENARIOS.items()):
        print(f"  {name}: {cls.description}")
        for k, o in cls.options.items():
            print(f"      --set {k}={o.default}  ({o.help}{', ' + o.unit if o.unit else ''})")
    print("rocks:")
    for name in rocks.available():
        try:
            r = rocks.load(name)
            print(f"  {name}: {', '.join(m.name for m in r.minerals)}; d1 = {r.grain_edge_m * 1e3:g} mm"
                  f"{'' if r.zone_edge_m is None else f', d2 = {r.zone_edge_m * 1e3:g} mm'}, coarse "
                  f"{r.coarse_edge_m * 1e3:g} mm; "
                  f"{r.provenance}")
        except Exception as e:  # a preset that is incomplete is listed with its reason
            print(f"  {name}: not usable yet ({e})")
    return 0


def _start_factors(text):
    """--start: a calibration.json of an earlier calibration, or knob=factor pairs."""
    if not text:
        return None
    from taichi_rock import calibrate as cal
    if "=" in text and not pathlib.Path(text).exists():
        return cal.parse_factors(text)
    return json.loads(pathlib.Path(text).read_text())["factors"]


def cmd_calibrate(args):
    from taichi_rock import calibrate as cal
    targets = cal.parse_targets(args.targets, args.rock)
    check = cal.parse_targets(args.check, args.rock) if args.check else None
    knobs = [k.strip() for k in args.knobs.split(",")] if args.knobs else None
    res = args.resolution
    try:
        res = float(res)
    except ValueError:
        pass
    r = cal.calibrate(args.rock, targets, knobs=knobs, resolution=res, seeds=tuple(range(args.seeds)),
                      out=args.out, max_evals=args.max_evals, scheduler=args.scheduler, n_workers=args.workers,
                      verify_seeds=args.verify_seeds, save_preset=not args.no_save,
                      progress=lambda m: print(m, file=sys.stderr, flush=True), check=check,
                      start=_start_factors(args.start), target_tol=args.target_tol,
                      fixed=cal.parse_factors(args.fixed) if args.fixed else None, verify_from=args.verify_from)
    print(json.dumps({"rock": r["rock"], "factors": r["factors"], "wall_time_s": r["wall_time_s"],
                      "errors_vs_target": {t: v["error_vs_target"] for t, v in r["verification"].items()}}))
    print(f"calibrated preset: {r['preset']}{'' if args.no_save else ' (installed)'} (report {args.out}/report.md)")
    return 0


def main(argv=None):
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")  # stdout carries only our output
    p = argparse.ArgumentParser(prog="taichi-rock", description="grain-based DEM of brittle rock damage")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario", nargs="?")
    r.add_argument("--rock", default=None, help="preset name or path to a .toml preset (default: the scenario's "
                   "rock: coconino for most, kirchberg for the tunnel, eibenstock for fracture-pattern)")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help="scenario option (SI units)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--resolution", default="thesis", help="thesis | coarse | fine | grain edge in m")
    r.add_argument("--out", default="results")
    r.add_argument("--arch", choices=["cpu", "gpu"], default="cpu")
    r.add_argument("--precision", choices=["f64", "f32"], default="f64")
    r.add_argument("--fast-math", action="store_true", help="let the compiler reorder floating-point sums "
                   "(a few per cent faster; the same seed gives the same numbers on the same CPU model only)")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.add_argument("--render", action="store_true", help="render crack patterns and plots after the run")
    r.add_argument("--resume", metavar="DIR", help="continue the interrupted run in DIR from its checkpoint")
    r.add_argument("--checkpoint-every", type=float, metavar="SECONDS", help="wall seconds between checkpoints")
    mode = r.add_mutually_exclusive_group()
    mode.add_argument("--srm", action="store_true", help="arch, tunnel: factor of safety by strength reduction (mode srm)")
    mode.add_argument("--lifetime", action="store_true", help="arch, tunnel: lifetime by subcritical crack growth "
                      "(mode lifetime)")
    r.set_defaults(func=cmd_run)
    rd = sub.add_parser("render", help="render crack patterns and plots of a results folder")
    rd.add_argument("folder")
    rd.set_defaults(func=cmd_render)
    rp = sub.add_parser("report", help="write report.md (summary, plots, pictures) for a results folder")
    rp.add_argument("folder")
    rp.set_defaults(func=cmd_report)
    b = sub.add_parser("bench", help="throughput of the stepping loop (JSON on stdout)")
    b.add_argument("--grains", type=int, action="append", help="model size (repeatable); default 500, 5000, 50000")
    b.add_argument("--steps", type=int, default=1000)
    b.add_argument("--arch", choices=["cpu", "gpu"], default="cpu")
    b.add_argument("--precision", choices=["f64", "f32"], default="f64")
    b.add_argument("--threads", type=int, default=None)
    b.add_argument("--fast-math", action="store_true", help="time with compiler fast math (see taichi-rock run)")
    b.add_argument("--launch", choices=["auto", "serial", "parallel"], default="auto")
    b.add_argument("--no-phases", action="store_true", help="skip the per-phase timing")
    b.add_argument("--zone-edge", type=float, default=None, help="zone size d2 in m (default: fan zones)")
    b.add_argument("--memory", action="store_true", help="also measure the machine's copy bandwidth")
    b.add_argument("--floor", action="store_true",
                   help="also time a physics-free floor step (linear zones, springs, undamped nodes) per phase")
    b.add_argument("--json", action="store_true", help="(default) print JSON")
    b.set_defaults(func=lambda a: __import__("taichi_rock.bench", fromlist=["main"]).main(a))
    from .analysis.cli_analyse import add_parser as add_analyse
    add_analyse(sub)
    c = sub.add_parser("calibrate", help="fit micro-parameters to lab macro-properties (scipy + Dask)")
    c.add_argument("--rock", required=True)
    c.add_argument("--targets", default="lab", help="'lab', names (E,nu,...) or name=value pairs with units, "
                   "e.g. sigma_c=118MPa,E=24.8GPa,nu=0.392,sigma_t=6.42MPa; triaxial peaks sigma_1_10MPa, "
                   "sigma_1_20MPa, sigma_1_30MPa (s3 = 10, 20, 30 MPa)")
    c.add_argument("--target-tol", type=float, default=0.01,
                   help="stop once every target is within this relative error (default 0.01)")
    c.add_argument("--start", default=None, help="calibration.json of an earlier calibration, or knob=factor pairs "
                   "(e.g. tensile=0.9,cohesion=0.85): start from these factors")
    c.add_argument("--fixed", default=None, help="knob=factor pairs applied but not fitted, e.g. grain_scale=0.62 "
                   "(grain and zone edge x 0.62)")
    c.add_argument("--check", default=None, help="properties measured in the final check only (same syntax)")
    c.add_argument("--knobs", default=None, help="comma list of stiffness, shear_ratio, tensile, cohesion, friction, "
                   "grain_scale, halving_stress (the last needs a preset with friction_halving_stress_pa)")
    c.add_argument("--resolution", default="coarse")
    c.add_argument("--seeds", type=int, default=1, help="seeds averaged in each evaluation")
    c.add_argument("--verify-seeds", type=int, default=3, help="seeds of the final check")
    c.add_argument("--verify-from", type=int, default=0, help="first seed of the final check (e.g. 3 after "
                   "--seeds 3: checked on seeds the fit never saw)")
    c.add_argument("--max-evals", type=int, default=12, help="cap on fitted parameter sets (0: no fit, evaluate "
                   "--start and verify it)")
    c.add_argument("--workers", type=int, default=None)
    c.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    c.add_argument("--out", default="results/calibrate")
    c.add_argument("--no-save", action="store_true", help="do not install <rock>-calibrated among the presets")
    c.set_defaults(func=cmd_calibrate)
    from .gap.cli import add_parser as add_gap
    add_gap(sub)
    ls = sub.add_parser("list", help="list scenarios and rocks")
    ls.set_defaults(func=cmd_list)
    args = p.parse_args(argv)
    from taichi_rock import runtime
    from taichi_rock.params import ParameterError
    fast_math_env = os.environ.get(runtime.FAST_MATH_ENV)  # a command sets it for itself and its workers only
    try:
        return args.func(args)
    except (ParameterError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as e:
        print(f"\n{e or 'interrupted'}", file=sys.stderr)
        return 130
    finally:
        if fast_math_env is None:
            os.environ.pop(runtime.FAST_MATH_ENV, None)
        else:
            os.environ[runtime.FAST_MATH_ENV] = fast_math_env


if __name__ == "__main__":
    sys.exit(main())

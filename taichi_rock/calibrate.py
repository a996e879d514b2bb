"""Calibration of micro-parameters to lab macro-properties (``taichi-rock calibrate``).

Knobs (multiplicative factors on the preset, the same factor for every mineral and mineral
pair, so the heterogeneity contrast of the preset is kept):

* ``stiffness``: grain bulk and shear moduli and contact kn, ks together. Linear elasticity
  makes E proportional to it exactly, with Poisson's ratio unchanged.
* ``shear_ratio``: contact ks alone (ks/kn); moves Poisson's ratio (and E a little).
* ``tensile``: contact tensile strength J_T and its residual; moves sigma_t, K_Ic.
* ``cohesion``: contact cohesion J_C and its residual; moves sigma_c, K_IIc.
* ``friction``: tan(phi) and tan(phi_r); moves sigma_c and the triaxial slope.
* ``halving_stress``: the normal stress sigma_h that halves tan(phi) (``friction_halving_stress_pa``
  of the preset, which must have one); bends the triaxial strength envelope: a smaller sigma_h
  lowers the high-confinement peaks more than the UCS.
* ``grain_scale``: the preset's grain edge d1 and zone edge d2 (the 'thesis' resolution).
  With every strength fixed, a larger grain raises K_Ic / sigma_t as sqrt(d1) (a crack tip
  contact fails when the stress averaged over its length reaches J_T); usually given with
  ``--fixed`` rather than fitted, because every evaluation at a finer grain costs more.

For a fixed stiffness, scaling every strength by k scales every peak stress by k (the
quasi-static model has no other stress scale), so in log space the problem is close to
linear and nearly diagonal. The optimiser is ``scipy.optimize.least_squares`` (trust
region reflective) on log factors with residuals log(simulated / target); its Jacobian is
by forward differences whose runs all go to Dask at once (both cores, or a cluster), and
each residual evaluation runs its tests side by side too.
"""
from __future__ import annotations

import copy
import json
import hashlib
import math
import pathlib
import re
import time

import numpy as np

from . import io, rocks
from .params import ParameterError, Rock

KNOBS = ("stiffness", "shear_ratio", "tensile", "cohesion", "friction", "grain_scale", "halving_stress")

# target name -> (scenario, options, summary key, SI unit label)
TARGETS = {
    "sigma_c": ("ucs", {}, "peak_stress_pa", "Pa"),
    "E": ("ucs", {}, "youngs_modulus_pa", "Pa"),
    "nu": ("ucs", {}, "poisson_ratio", ""),
    "sigma_t": ("brazilian", {"diameter_m": 0.05}, "tensile_strength_pa", "Pa"),
    "K_Ic": ("cstbd", {"theta_deg": 0.0}, "k_ic_pa_sqrt_m", "Pa m^0.5"),
    "K_IIc": ("cstbd", {"mode2": True}, "k_iic_pa_sqrt_m", "Pa m^0.5"),
    # triaxial peaks sigma_1 at a confining pressure s3 (10, 20, 30 MPa as in Table 3.8)
    **{f"sigma_1_{s3}MPa": ("triaxial", {"confining_pa": s3 * 1e6}, "peak_stress_pa", "Pa") for s3 in (10, 20, 30)},
}

UNITS = {"mpa": 1e6, "gpa": 1e9, "pa": 1.0, "kpa": 1e3, "mpa*m^0.5": 1e6, "mpam^0.5": 1e6, "": 1.0}

# lab targets per rock (labdata; Coconino: Lee 2007 where the two labs disagree)
LAB_TARGETS = {
    "coconino": {"sigma_c": 118.045e6, "E": 24.8e9, "nu": 0.392, "sigma_t": 6.42e6, "K_Ic": 0.592e6,
                 "K_IIc": 0.502e6},
    "kirchberg": {"sigma_c": 193.35e6, "E": 62.64e9, "nu": 0.22, "sigma_t": 12.58e6, "K_Ic": 1.133e6,
                  "sigma_1_10MPa": 312.09e6, "sigma_1_20MPa": 389.06e6, "sigma_1_30MPa": 417.02e6},
}

# specimen geometry per rock for the target tests (as in the thesis)
GEOMETRY = {
    "coconino": {"cstbd": {"diameter_m": 0.05, "alpha": 0.3}, "mode2_deg": 27.2, "mode2_method": "atkinson"},
    "kirchberg": {"cstbd": {"diameter_m": 0.075, "alpha": 0.61}, "mode2_deg": 19.5, "mode2_method": "dong"},
    "ldb": {"ucs": {"width_m": 0.0317, "height_m": 0.0634, "platen_friction_deg": 25.0},
            "cstbd": {"diameter_m": 0.075, "alpha": 0.3}, "mode2_deg": 27.2, "mode2_method": "atkinson"},
}


def parse_factors(text: str) -> dict:
    """``tensile=0.9,grain_scale=0.62`` -> {knob: factor}, each factor > 0."""
    out = {}
    for item in [t.strip() for t in text.split(",") if t.strip()]:
        k, sep, v = item.partition("=")
        k = k.strip()
        if not sep or k not in KNOBS:
            raise ParameterError(f"factor {item!r}: expected knob=factor with knob in {', '.join(KNOBS)}")
        try:
            f = float(v)
        except ValueError:
            raise ParameterError(f"factor {item!r}: {v!r} is not a number") from None
        if not (f > 0 and math.isfinite(f)):
            raise ParameterError(f"factor {item!r}: must be in (0, inf)")
        out[k] = f
    return out


def base_rock(rock) -> str:
    """The shipped rock whose lab targets and test geometry a preset takes: ``kirchberg`` for
    ``kirchberg``, ``kirchberg-calibrated``, ``kirchberg-calibrated-confined`` or a path
    ``.../kirchberg-calibrated.toml``."""
    return pathlib.Path(str(rock)).stem.split("-calibrated")[0]


def calibrated_name(preset_stem: str) -> str:
    """Name of the preset a calibration of ``preset_stem`` writes: ``kirchberg`` ->
    ``kirchberg-calibrated``; a preset that is already calibrated keeps its own name
    (``kirchberg-calibrated-confined`` is recalibrated in place, never over ``kirchberg-calibrated``)."""
    return preset_stem if "-calibrated" in preset_stem else f"{preset_stem}-calibrated"


def parse_targets(text: str, rock: str) -> dict:
    """``sigma_c=118MPa,E=24.8GPa,nu=0.392`` (units MPa, GPa, Pa; K in MPa*m^0.5), or
    ``lab`` for the shipped lab values of ``rock``, or a comma list of names for a subset."""
    out = {}
    rock = base_rock(rock)
    for item in [t.strip() for t in text.split(",") if t.strip()]:
        if item == "lab":
            if rock not in LAB_TARGETS:
                raise ParameterError(f"--targets lab: no shipped lab targets for rock {rock!r}; known: "
                                     f"{sorted(LAB_TARGETS)}; give name=value pairs")
            out.update(LAB_TARGETS[rock])
            continue
        if "=" not in item:
            if item in TARGETS and rock in LAB_TARGETS and item in LAB_TARGETS[rock]:
                out[item] = LAB_TARGETS[rock][item]
                continue
            raise ParameterError(f"target {item!r}: expected name=value with name in {sorted(TARGETS)}")
        k, v = (x.strip() for x in item.split("=", 1))
        if k not in TARGETS:
            raise ParameterError(f"target {k!r} unknown; valid: {sorted(TARGETS)}")
        m = re.fullmatch(r"([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z][A-Za-z*^.0-9]*)?", v)
        if not m:
            raise ParameterError(f"target {k} = {v!r} is not a number with an optional unit")
        unit = (m.group(2) or "").lower()
        if unit not in UNITS:
            raise ParameterError(f"target {k}: unknown unit {unit!r}; use MPa, GPa, Pa or MPa*m^0.5")
        val = float(m.group(1)) * UNITS[unit]
        if not val > 0:
            raise ParameterError(f"target {k} = {v!r} must be positive")
        out[k] = val
    if not out:
        raise ParameterError("no targets given")
    return out


def scaled_preset(d: dict, factors: dict) -> dict:
    """A copy of the raw preset dict with the knob factors applied."""
    d = copy.deepcopy(d)
    f = {k: float(factors.get(k, 1.0)) for k in KNOBS}

    def contact(c):
        for k in ("normal_stiffness_pa_per_m", "shear_stiffness_pa_per_m"):
            if k in c:
                c[k] *= f["stiffness"]
        if "shear_stiffness_pa_per_m" in c:
            c["shear_stiffness_pa_per_m"] *= f["shear_ratio"]
        for k in ("tensile_strength_pa", "residual_tensile_strength_pa"):
            if k in c:
                c[k] *= f["tensile"]
        for k in ("cohesion_pa", "residual_cohesion_pa"):
            if k in c:
                c[k] *= f["cohesion"]
        for k in ("friction_angle_deg", "residual_friction_angle_deg"):
            if k in c:
                c[k] = math.degrees(math.atan(min(math.tan(math.radians(c[k])) * f["friction"], 1e3)))

    if f["halving_stress"] != 1.0:
        if d.get("friction_halving_stress_pa") is None:
            raise ParameterError("knob halving_stress scales the preset's friction_halving_stress_pa, and this preset "
                                 "has none (constant friction); add friction_halving_stress_pa = VALUE (Pa, > 0) to it")
        d["friction_halving_stress_pa"] *= f["halving_stress"]
    if f["grain_scale"] != 1.0:
        d.setdefault("grain_edge_m", Rock.grain_edge_m)  # absent: the default d1
        for k in ("grain_edge_m", "zone_edge_m", "coarse_grain_edge_m"):
            if d.get(k) is not None:
                d[k] *= f["grain_scale"]
    for m in d.get("minerals", []):
        for k in ("bulk_modulus_pa", "shear_modulus_pa", "youngs_modulus_pa"):
            if k in m:
                m[k] *= f["stiffness"]
        contact(m["contact"])
    for p in d.get("contact_pairs", []):
        contact(p)
    return d


def _specs(rock_path, base, targets, seeds, resolution):
    """RunSpecs of the tests the targets need (one per test and seed)."""
    from .sweep import RunSpec
    geo = GEOMETRY.get(base, {})
    tests = {}
    for t in targets:
        scen, opts, key, _ = TARGETS[t]
        opts = dict(opts)
        if scen == "cstbd":
            opts.update(geo.get("cstbd", {"diameter_m": 0.05, "alpha": 0.3}))
            if opts.pop("mode2", False):
                opts.update(theta_deg=geo.get("mode2_deg", 27.2), method=geo.get("mode2_method", "atkinson"))
        elif scen == "ucs":
            opts.update(geo.get("ucs", {}))
        tests[(scen, tuple(sorted(opts.items())))] = (scen, opts)
    return [RunSpec(scen, rock=str(rock_path), seed=s, resolution=resolution, options=opts,
                    name=f"{pathlib.Path(rock_path).stem}_{scen}_{_digest(opts)}_s{s}")
            for (scen, opts) in tests.values() for s in seeds]


def _digest(opts) -> str:
    return hashlib.sha1(json.dumps(opts, sort_keys=True).encode()).hexdigest()[:8]


def _observe(rows, specs, targets, base):
    """Mean over seeds of each target's summary value."""
    geo = GEOMETRY.get(base, {})
    vals = {t: [] for t in targets}
    for r, s in zip(rows, specs):
        if r.get("status") == "failed":
            raise RuntimeError(f"calibration run {s.key()} failed: {r.get('error')}")
        for t in targets:
            scen, opts, key, _ = TARGETS[t]
            if s.scenario != scen:
                continue
            mode2 = opts.get("mode2", False)
            if scen == "cstbd" and (s.options.get("theta_deg", 0.0) != 0.0) != mode2:
                continue
            if scen == "cstbd" and mode2 and geo.get("mode2_method", "atkinson") != s.options.get("method"):
                continue
            if scen == "triaxial" and s.options.get("confining_pa") != opts["confining_pa"]:
                continue
            vals[t].append(r[key])
    return {t: float(np.mean(v)) for t, v in vals.items()}


def calibrate(rock: str, targets: dict, knobs=None, resolution="coarse", seeds=(0,), out="results/calibrate",
              max_evals: int = 12, scheduler=None, n_workers=None, xtol=0.01, verify_seeds=3, target_tol=0.01,
              save_preset: bool = True, progress=print, check: dict | None = None,
              start: dict | None = None, fixed: dict | None = None, verify_from: int = 0) -> dict:
    """Fit the knob factors so the simulated macro-properties match ``targets`` (SI); the
    ``check`` properties (name -> lab value) are measured in the final verification only;
    ``start``: initial knob factors (e.g. a coarser calibration's result); ``fixed``: knob
    factors applied to every evaluation but not fitted (e.g. ``{"grain_scale": 0.62}``);
    ``verify_from``: first seed of the final check (``verify_seeds`` seeds from there; a value
    past the calibration seeds makes the check out of sample)."""
    fixed = dict(fixed or {})
    check_values = dict(check or {})
    check = list(check_values)
    from dask.distributed import Client, LocalCluster
    from scipy.optimize import least_squares

    from .sweep import run_sweep
    base_dict, base_path = rocks.load_dict(rock)
    base = base_rock(base_path)  # the rock whose lab targets and test geometry apply
    knobs = list(knobs or default_knobs(targets))
    for k in [*knobs, *fixed]:
        if k not in KNOBS:
            raise ParameterError(f"knob {k!r} unknown; valid: {', '.join(KNOBS)}")
    both = set(knobs) & set(fixed)
    if both:
        raise ParameterError(f"knob(s) {sorted(both)} are both fitted and fixed: give each in one of --knobs, --fixed")
    out = pathlib.Path(out)
    trials = out / "trials"
    trials.mkdir(parents=True, exist_ok=True)
    names = list(targets)
    y = np.log([targets[t] for t in names])
    log = []
    cache = {}
    t0 = time.time()
    if scheduler:
        client, cluster = Client(scheduler), None
    else:
        import os
        cluster = LocalCluster(n_workers=n_workers or os.cpu_count(), threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)

    def preset_for(x):
        f = {k: float(math.exp(v)) for k, v in zip(knobs, x)}
        tag = "_".join(f"{k[:3]}{f[k]:.6g}" for k in knobs) + "".join(f"_{k[:3]}{v:.6g}" for k, v in fixed.items())
        p = trials / f"{base_path.stem}__{tag}.toml"
        if not p.exists():
            d = scaled_preset(base_dict, {**f, **fixed})
            d["name"] = f"{base}-trial"
            io.atomic_write_text(p, rocks.dumps(d))
        return p, f

    def evaluate_many(xs):
        """Observed log values for several parameter vectors, all runs submitted together."""
        todo, spec_sets = [], []
        for x in xs:
            key = tuple(np.round(x, 12))
            if key in cache:
                spec_sets.append(None)
                continue
            p, f = preset_for(x)
            sp = _specs(p, base, names, seeds, resolution)
            spec_sets.append((key, sp, f))
            todo.extend(sp)
        if todo:
            rows = run_sweep(todo, client=client, out_root=out / "runs", retries=1)
            by = {r["run"]: r for r in rows}
            for item in spec_sets:
                if item is None:
                    continue
                key, sp, f = item
                obs = _observe([by[s.key()] for s in sp], sp, names, base)
                cache[key] = np.log([obs[t] for t in names])
                log.append({"factors": f, "observed": obs, "wall_s": time.time() - t0})
                progress(f"  eval {len(log):2d}: " + ", ".join(f"{k}={v:.4g}" for k, v in f.items()) + " -> " +
                         ", ".join(f"{t}={_fmt(t, obs[t])}" for t in names) + f"  [{time.time() - t0:.0f} s]")
        return [cache[tuple(np.round(x, 12))] for x in xs]

    h = 0.15  # forward-difference step in log factor (16 %): well above the jitter that discrete contact failures put on a peak

    class Converged(Exception):
        pass

    def fun(x):
        r = evaluate_many([x])[0] - y
        if np.max(np.abs(r)) < math.log1p(target_tol):  # every target within target_tol: done
            raise Converged(x, r)
        return r

    def jac(x):
        xs = [x] + [x + h * np.eye(len(x))[i] for i in range(len(x))]
        f = evaluate_many(xs)
        return np.column_stack([(f[i + 1] - f[0]) / h for i in range(len(x))])

    try:
        try:
            x0 = np.log([float((start or {}).get(k, 1.0)) for k in knobs])
            if max_evals == 0:  # no fit: evaluate the start factors, then verify them
                r0 = evaluate_many([x0])[0] - y
                raise Converged(x0, r0, "no fit (max_evals = 0): the start factors, evaluated and verified")
            res = least_squares(fun, x0, jac=jac, method="trf", xtol=xtol, ftol=1e-3,
                                max_nfev=max_evals, bounds=(np.full(len(knobs), -2.5), np.full(len(knobs), 2.5)))
            opt = {"status": int(res.status), "message": res.message, "cost": float(res.cost),
                   "nfev": int(res.nfev)}
            x_best, r_best = res.x, res.fun
        except Converged as c:
            x_best, r_best = c.args[:2]
            why = c.args[2] if len(c.args) > 2 else f"every target within {100 * target_tol:g} % (stopped early)"
            opt = {"status": 0, "message": why,
                   "cost": float(0.5 * np.sum(r_best ** 2)), "nfev": len(log)}
        best = {k: float(math.exp(v)) for k, v in zip(knobs, x_best)}
        best.update(fixed)
        final_p, _ = preset_for(x_best)
        # verification over several seeds at the same resolution
        vs = list(range(verify_from, verify_from + verify_seeds))
        checks = [t for t in check if t not in names]
        all_names = names + checks
        sp = _specs(final_p, base, all_names, vs, resolution)
        rows = run_sweep(sp, client=client, out_root=out / "runs", retries=1)
        per_seed = {t: [] for t in all_names}
        for seed in vs:
            pick = [(r, q) for r, q in zip(rows, sp) if q.seed == seed]
            obs = _observe([r for r, _ in pick], [q for _, q in pick], all_names, base)
            for t in all_names:
                per_seed[t].append(obs[t])
        spread = {t: {"mean": float(np.mean(v)), "std": float(np.std(v, ddof=1)) if len(v) > 1 else 0.0,
                      "n": len(v), "per_seed": v, "fitted": t in names,
                      "target": check_values.get(t, targets.get(t)),
                      "error_vs_target": float(np.mean(v) / check_values.get(t, targets.get(t)) - 1)}
                  for t, v in per_seed.items()}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.time() - t0
    name = calibrated_name(base_path.stem)
    result = {"rock": base, "preset": name, "targets": targets, "knobs": knobs, "factors": best, "resolution": resolution,
              "calibration_seeds": list(seeds), "verify_seeds": vs, "evaluations": len(log),
              "optimizer": {"method": "scipy.optimize.least_squares trf", **opt},
              "fit_residuals": {t: float(math.exp(r) - 1) for t, r in zip(names, r_best)},
              "verification": spread, "wall_time_s": wall, "log": log}
    d = scaled_preset(base_dict, best)
    d["name"] = name
    d["provenance"] = (f"{base_path.stem} preset calibrated by taichi-rock calibrate at resolution {resolution!r} "
                       f"(factors {json.dumps(best)}); original: {base_dict.get('provenance', '')}")
    d["calibration"] = {"targets": {k: float(v) for k, v in targets.items()}, "resolution": str(resolution),
                        "factors": best, "seeds": list(seeds),
                        "verification_mean": {t: v["mean"] for t, v in spread.items()},
                        "verification_std": {t: v["std"] for t, v in spread.items()}}
    text = rocks.dumps(d)
    io.atomic_write_text(out / f"{name}.toml", text)
    if save_preset:
        io.atomic_write_text(rocks.DATA_DIR / f"{name}.toml", text)
    io.write_json(out / "calibration.json", result)
    io.atomic_write_text(out / "report.md", report(result))
    return result


def default_knobs(targets):
    """One knob per target family present: E -> stiffness, nu -> shear_ratio, sigma_t/K_Ic ->
    tensile, sigma_c/K_IIc -> cohesion, triaxial peaks -> friction."""
    k = []
    if "E" in targets:
        k.append("stiffness")
    if "nu" in targets:
        k.append("shear_ratio")
    if "sigma_t" in targets or "K_Ic" in targets:
        k.append("tensile")
    if "sigma_c" in targets or "K_IIc" in targets:
        k.append("cohesion")
    if any(TARGETS[t][0] == "triaxial" for t in targets):
        k.append("friction")
    return k


def _fmt(t, v):
    unit = TARGETS[t][3]
    if unit == "Pa":
        return f"{v / 1e9:.4g} GPa" if t == "E" else f"{v / 1e6:.4g} MPa"
    if unit.startswith("Pa m"):
        return f"{v / 1e6:.4g} MPa m^0.5"
    return f"{v:.4g}"


def report(r: dict) -> str:
    lines = [f"# Calibration of {r['rock']} (resolution {r['resolution']})", "",
             f"Optimiser: {r['optimizer']['method']}, {r['evaluations']} parameter sets evaluated, "
             f"status {r['optimizer']['status']} ({r['optimizer']['message']}); wall time {r['wall_time_s']:.0f} s.",
             "", "Calibrated factors on the preset: " + ", ".join(f"{k} x {v:.4g}" for k, v in r["factors"].items()),
             "", f"| property | target | simulated (mean +- sd over {len(r['verify_seeds'])} seeds) | error |",
             "|---|---|---|---|"]
    for t, v in r["verification"].items():
        lines.append(f"| {t}{'' if v['fitted'] else ' (checked, not fitted)'} | {_fmt(t, v['target'])} | "
                     f"{_fmt(t, v['mean'])} +- {_fmt(t, v['std'])} | {100 * v['error_vs_target']:+.1f} % |")
    lines += ["", "Evaluations:", ""]
    for i, e in enumerate(r["log"], 1):
        lines.append(f"{i}. " + ", ".join(f"{k} {v:.4g}" for k, v in e["factors"].items()) + " -> " +
                     ", ".join(f"{t} {_fmt(t, v)}" for t, v in e["observed"].items()))
    return "\n".join(lines) + "\n"

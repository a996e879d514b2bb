"""Simulators for the gap diagnosis: the DEM (through the Dask sweep layer) and an analytic
stand-in with the same interface for fast tests.

Interface: ``sim.knobs`` (names of the calibration knobs, ``taichi_rock.calibrate.KNOBS``),
``sim.observe(points, rows) -> list of {row id: value}`` where a point is
``{"factors": {knob: factor}, "effects": {name: strength}, "seed": int}`` and each row is a
lab row (``gap.data``) saying which test, condition and observable is wanted, and
``sim.predict_wall_s(points, rows)``. Values are SI; a censored simulated value (a creep run
that reached its time limit) is returned as its lower bound.
"""
from __future__ import annotations

import hashlib
import json
import math
import pathlib
import time

import numpy as np

from .. import calibrate, io, rocks
from ..params import ParameterError
from . import effects as fx
from .data import OBSERVABLES, condition_key

# mean wall time (s) of one coarse run on this machine, one core (measured; used for the
# up-front wall-time prediction until the cache has timings of its own)
RUN_WALL_S = {"ucs": 20.0, "triaxial": 30.0, "brazilian": 8.0, "cstbd": 25.0, "creep-ucs": 90.0,
              "creep-cstbd": 90.0}


def _digest(obj) -> str:
    return hashlib.sha1(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:12]


def _point_key(p):
    return _digest({"f": {k: round(float(v), 10) for k, v in sorted(p["factors"].items())},
                    "e": {k: round(float(v), 10) for k, v in sorted(p["effects"].items()) if v}, "s": p["seed"]})


class DEMSimulator:
    """Runs the scenarios of ``scenarios/`` through ``taichi_rock.sweep.run_sweep``.

    Every run's folder is kept under ``cache_dir/runs`` and named by a digest of everything
    that defines it (scaled preset, test, options, effects, seed), so a repeated or resumed
    diagnosis, or another diagnosis of the same rock, reuses finished runs."""

    def __init__(self, rock: str, resolution="coarse", cache_dir="results/gap/cache", knobs=None, client=None,
                 scheduler=None, n_workers=None, progress=print):
        self.base_dict, path = rocks.load_dict(rock)
        self.rock = path.stem
        self.resolution = resolution
        self.cache = pathlib.Path(cache_dir)
        self.knobs = tuple(knobs or calibrate.KNOBS)
        self.client, self.scheduler, self.n_workers = client, scheduler, n_workers
        self.progress = progress
        self.n_runs = 0
        self.run_log = []

    # -------------------------------------------------------- specs
    def _preset(self, factors):
        f = {k: float(factors.get(k, 1.0)) for k in calibrate.KNOBS}
        p = self.cache / "presets" / f"{self.rock}__{_digest(f)}.toml"
        if not p.exists():
            d = calibrate.scaled_preset(self.base_dict, f)
            d["name"] = f"{self.rock}-gap-trial"
            io.atomic_write_text(p, rocks.dumps(d))
        return p

    def test_options(self, cond, observable):
        test, s3, lr, theta = cond
        geo = calibrate.GEOMETRY.get(self.rock, {})
        if test == "ucs":
            return "ucs", dict(geo.get("ucs", {}))
        if test == "triaxial":
            return "triaxial", {**geo.get("ucs", {}), "confining_pa": float(s3)}
        if test == "brazilian":
            return "brazilian", {"diameter_m": 0.05}
        if test in ("cstbd", "ccnbd"):
            o = dict(geo.get("cstbd", {"diameter_m": 0.05, "alpha": 0.3}))
            if observable == "K_IIc":
                o.update(theta_deg=geo.get("mode2_deg", 27.2), method=geo.get("mode2_method", "atkinson"))
            else:
                o["theta_deg"] = float(theta or 0.0)
            return "cstbd", o
        if test in ("creep-ucs", "creep-cstbd"):
            return test, {"load_ratio": float(lr)}
        raise ParameterError(f"test {test!r}: the DEM simulator runs ucs, triaxial, brazilian, cstbd, creep-ucs, "
                             "creep-cstbd")

    def _specs(self, point, rows):
        from ..sweep import RunSpec
        preset = self._preset(point["factors"])
        runs = {}
        for r in rows:
            scen, opts = self.test_options(condition_key(r), r["observable"])
            eff = {k: v for k, v in point["effects"].items() if v}
            name = f"{scen}_{_digest([preset.name, scen, opts, eff, point['seed'], str(self.resolution)])}"
            runs.setdefault(name, RunSpec(scen, rock=str(preset), seed=int(point["seed"]), resolution=self.resolution,
                                          options=opts, name=name, effects=eff))
        return runs

    def predict_wall_s(self, points, rows, workers=None):
        import os
        n = workers or self.n_workers or os.cpu_count() or 1
        done = self.cache / "runs"
        total = 0.0
        for p in points:
            for name, s in self._specs(p, rows).items():
                if not (done / name / "summary.json").exists():
                    total += RUN_WALL_S.get(s.scenario, 30.0)
        return total / n

    def observe(self, points, rows):
        from ..sweep import run_sweep
        per_point = [self._specs(p, rows) for p in points]
        todo = {}
        for specs in per_point:
            todo.update(specs)
        t0 = time.time()
        res = run_sweep(list(todo.values()), client=self.client, scheduler=self.scheduler, n_workers=self.n_workers,
                        out_root=self.cache / "runs", retries=1)
        by = {r["run"]: r for r in res}
        fresh = [r for r in res if r.get("status") == "ok"]
        self.n_runs += len(fresh)
        self.run_log.append({"runs": len(todo), "new": len(fresh), "wall_s": time.time() - t0})
        out = []
        for p, specs in zip(points, per_point):
            vals = {}
            for r in rows:
                scen, opts = self.test_options(condition_key(r), r["observable"])
                name = next(n for n, s in specs.items() if s.scenario == scen and s.options == opts)
                row = by[name]
                if row.get("status") == "failed":
                    raise RuntimeError(f"gap run {name} failed: {row.get('error')}")
                key = OBSERVABLES[(r["test"], r["observable"])]
                v = row.get(key)
                if v is None or not (float(v) > 0):
                    v = 1e-12 if r["observable"] == "lifetime" else float("nan")
                vals[r["id"]] = float(v)
            out.append(vals)
        return out


class AnalyticSimulator:
    """Closed-form stand-in with the DEM simulator's interface (fast unit tests of the
    diagnosis). Macro-properties of a Kirchberg-like granite as smooth functions of the
    knob factors and the effect strengths, each effect with a signature of the kind the
    DEM shows (platen friction raises confined peaks, friction softening bends the
    envelope, open microcracks lower E and raise nu at low confinement, heterogeneity
    lowers the tensile values, out-of-plane lowers nu, environment shortens lifetimes,
    placebo adds a realisation-like perturbation), plus seed noise of a few per cent."""

    BASE = {"peak_axial_stress": 200e6, "youngs_modulus": 57e9, "poisson_ratio": 0.22, "strain_at_peak": 4.5e-3,
            "volumetric_reversal_stress": 170e6, "tensile_strength": 13e6, "K_Ic": 1.2e6, "K_IIc": 2.0e6,
            "lifetime": 1e4}
    SEED_COV = {"peak_axial_stress": 0.03, "youngs_modulus": 0.01, "poisson_ratio": 0.02, "strain_at_peak": 0.03,
                "volumetric_reversal_stress": 0.04, "tensile_strength": 0.05, "K_Ic": 0.05, "K_IIc": 0.05,
                "lifetime": 0.5}

    def __init__(self, knobs=None, seed_noise=True):
        self.knobs = tuple(knobs or calibrate.KNOBS)
        self.seed_noise = seed_noise
        self.n_runs = 0
        self.run_log = []

    @staticmethod
    def _normal(*key):
        h = hashlib.sha1(json.dumps(key, default=str).encode()).digest()
        u1, u2 = (int.from_bytes(h[:8], "big") + 0.5) / 2 ** 64, (int.from_bytes(h[8:16], "big") + 0.5) / 2 ** 64
        return math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2)

    def value(self, point, r):
        f = {k: float(point["factors"].get(k, 1.0)) for k in calibrate.KNOBS}
        e = {k: float(point["effects"].get(k, 0.0)) for k in fx.EFFECTS}
        test, s3, lr, _ = condition_key(r)
        obs = r["observable"]
        B = self.BASE
        closed = math.exp(-s3 / 10e6)  # share of microcracks still open at confinement s3
        E = B["youngs_modulus"] * f["stiffness"] * f["shear_ratio"] ** 0.15 * (1 - 0.3 * e["open_microcracks"] * closed) \
            * (1 - 0.05 * e["out_of_plane"])
        nu = B["poisson_ratio"] * f["shear_ratio"] ** -0.6 * (1 + 0.3 * e["open_microcracks"] * closed) \
            * (1 - 0.2 * e["out_of_plane"])
        common = (1 + 0.15 * e["loading_rate"]) * (1 - 0.08 * e["open_microcracks"])
        sc = B["peak_axial_stress"] * f["cohesion"] ** 0.6 * f["tensile"] ** 0.3 * f["friction"] ** 0.3 \
            * (1 + 0.5 * e["platen_friction"]) * (1 - 0.2 * e["friction_softening"]) \
            * (1 - 0.05 * e["strength_heterogeneity"]) * common
        q = 12.0 * f["friction"] ** 0.8 * (1 + 0.6 * e["platen_friction"]) \
            * (1 - 0.7 * e["friction_softening"] * s3 / (s3 + 15e6))
        s1 = sc + q * s3
        if obs == "peak_axial_stress":
            v = s1
        elif obs == "youngs_modulus":
            v = E
        elif obs == "poisson_ratio":
            v = nu
        elif obs == "strain_at_peak":
            v = 1.4 * s1 / E
        elif obs == "volumetric_reversal_stress":
            v = 0.85 * s1 * (1 - 0.1 * e["open_microcracks"] * closed)
        elif obs == "tensile_strength":
            v = B["tensile_strength"] * f["tensile"] * (1 - 0.4 * e["strength_heterogeneity"]) * common
        elif obs == "K_Ic":
            v = B["K_Ic"] * f["tensile"] ** 0.9 * f["cohesion"] ** 0.1 * (1 - 0.3 * e["strength_heterogeneity"]) * common
        elif obs == "K_IIc":
            v = B["K_IIc"] * f["cohesion"] ** 0.7 * f["tensile"] ** 0.3 * (1 - 0.2 * e["strength_heterogeneity"]) * common
        elif obs == "lifetime":
            vf = fx.values("environment", e["environment"])["velocity_factor"]
            v = B["lifetime"] * math.exp(-45.0 * ((lr or 0.85) - 0.85)) / vf
        else:
            raise ParameterError(f"analytic stand-in has no observable {obs!r}")
        if e["placebo"]:
            off = fx.values("placebo", e["placebo"])["realisation"]
            v *= math.exp(self.SEED_COV[obs] * self._normal("placebo", round(off), r["id"]))
        if self.seed_noise:
            v *= math.exp(self.SEED_COV[obs] * self._normal("seed", int(point["seed"]), r["id"]))
        return v

    def observe(self, points, rows):
        self.n_runs += len(points) * len({condition_key(r) for r in rows})
        return [{r["id"]: self.value(p, r) for r in rows} for p in points]

    def predict_wall_s(self, points, rows, workers=None):
        return 0.0


def point(factors=None, effects=None, seed=0):
    return {"factors": dict(factors or {}), "effects": dict(effects or {}), "seed": int(seed)}


def ln_values(vals: dict, ids) -> np.ndarray:
    return np.log(np.array([vals[i] for i in ids], float))

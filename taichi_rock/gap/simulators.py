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

from .. import RESULTS_VERSION, calibrate, io, rocks
from ..analysis.thresholds import crack_initiation_stress, volumetric_reversal
from ..params import ParameterError
from ..sweep import FAILED
from . import effects as fx
from . import wall
from .data import OBSERVABLES, condition_key

# calibration knobs: the preset factors of ``calibrate`` and two of the creep law (factors on
# beta_1 (rate) and beta_2 (stress sensitivity) of the rock's Hillig-Charles set)
KNOBS = (*calibrate.KNOBS, "creep_rate", "creep_sensitivity")

# a creep run that fails within its first second of creep failed on loading: the lab cannot time
# it more finely, and an error-controlled first step can report 1e-40 s, whose logarithm would
# dominate every regression over ln t (Kirchberg creep split, coarse: 44 of 222 runs below 1e-6 s)
LIFETIME_FLOOR_S = 1.0


def _digest(obj) -> str:
    """Short digest of ``obj`` and of the results version (a new version never reuses old runs)."""
    return hashlib.sha1(json.dumps([RESULTS_VERSION, obj], sort_keys=True, default=str).encode()).hexdigest()[:12]


def _run_digest(spec: list, effects: dict, seed: int, resolution) -> str:
    """Digest of one run: its spec, effects, seed and resolution, and the seed it realises
    where an effect offsets it (the placebo's offset is not in its strength)."""
    key = [*spec, effects, seed, str(resolution)]
    if fx.seed_offset(effects):
        key.append({"realised_seed": int(seed) + fx.seed_offset(effects)})
    return _digest(key)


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
        self.knobs = tuple(knobs or KNOBS)
        self.client, self.scheduler, self.n_workers = client, scheduler, n_workers
        self.progress = progress
        self.n_runs = 0
        self.run_log = []
        self.failed_runs = []
        self._curve_values = {}  # (run, summary key) -> value recomputed from its curves

    # -------------------------------------------------------- specs
    def _preset(self, factors):
        f = {k: float(factors.get(k, 1.0)) for k in calibrate.KNOBS}  # creep knobs act through the law
        p = self.cache / "presets" / f"{self.rock}__{_digest(f)}.toml"
        if not p.exists():
            d = calibrate.scaled_preset(self.base_dict, f)
            d["name"] = f"{self.rock}-gap-trial"
            io.atomic_write_text(p, rocks.dumps(d))
        return p

    def creep_options(self, factors):
        """The creep knobs as a law override of the rock's automatic creep set (HC-1 / creep-hc)."""
        fr, fs = float(factors.get("creep_rate", 1.0)), float(factors.get("creep_sensitivity", 1.0))
        if fr == 1.0 and fs == 1.0:
            return {}
        from scenarios.creep import AUTO_LAWS
        subs = self.base_dict.get("subcritical", {})
        name = next((n for n in AUTO_LAWS if n in subs), None)
        if name is None or subs[name].get("law") != "hillig-charles":
            raise ParameterError(f"creep knobs need a Hillig-Charles set {AUTO_LAWS} in rock {self.rock!r}")
        d = subs[name]
        o = {"beta_1t_pa_per_s": d["beta_1t_pa_per_s"] * fr, "beta_1s_pa_per_s": d["beta_1s_pa_per_s"] * fr,
             "beta_2t_per_pa": d["beta_2t_per_pa"] * fs, "beta_2s_per_pa": d["beta_2s_per_pa"] * fs}
        return {"law": name, "law_overrides": ",".join(f"{k}={v:.12g}" for k, v in o.items())}

    def test_options(self, cond, observable, factors=None):
        factors = factors or {}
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
            return test, {"load_ratio": float(lr), **self.creep_options(factors)}
        raise ParameterError(f"test {test!r}: the DEM simulator runs ucs, triaxial, brazilian, cstbd, creep-ucs, "
                             "creep-cstbd")

    def _specs(self, point, rows):
        from ..sweep import RunSpec
        preset = self._preset(point["factors"])
        runs = {}
        for r in rows:
            scen, opts = self.test_options(condition_key(r), r["observable"], point["factors"])
            if scen in point.get("short_term", {}):
                opts["short_term_load_n_per_m"] = point["short_term"][scen]
            eff = fx.acting_on(scen, point["effects"])
            name = f"{scen}_{_run_digest([preset.name, scen, opts], eff, point['seed'], self.resolution)}"
            runs.setdefault(name, RunSpec(scen, rock=str(preset), seed=int(point["seed"]), resolution=self.resolution,
                                          options=opts, name=name, effects=eff))
        return runs

    def acts_on(self, effect: str, row) -> bool:
        """Whether ``effect`` can change ``row`` at all: its mechanism is in the row's test
        (``effects.acting_on``; where it is not, the run is the baseline's and shared with it)."""
        scen, _ = self.test_options(condition_key(row), row["observable"])
        return bool(fx.acting_on(scen, {effect: 1.0}))

    def cached_costs(self) -> list:
        return wall.cached_costs(self.cache)

    def predict_wall_s(self, points, rows, workers=None, extra_points=0):
        """Wall time of the runs not yet in the cache, plus ``extra_points`` parameter sets
        whose runs are not known yet (verification, iterations: priced as the first point's runs),
        spread over the workers. Each run is priced by ``wall.CostModel`` from the cached runs of
        its own kind (test, condition, acting effects)."""
        done = self.cache / "runs"

        def runs(p):
            """A point's runs: a creep test's short-term run first (shared where a row asks for
            the same test), then the rows' runs; a creep run is named after its short-term
            load, so it is found in the cache once that load is."""
            st = self._short_term_specs(p, rows)
            known = {}
            for kind, spec in st.items():
                f = done / spec.name / "summary.json"
                if "short_term" not in p and f.exists():
                    known[kind] = float(json.loads(f.read_text())["peak_load_n_per_m"])
            rows_runs = self._specs(dict(p, short_term=known) if known else p, rows)
            return {**{spec.name: spec for spec in st.values()}, **rows_runs}
        model = wall.CostModel(self.cached_costs())
        total = self._unfinished_wall_s([s for p in points for s in runs(p).values()], model)
        one = sum(model.wall_s(wall.spec_kind(s)) for s in runs(points[0]).values()) if points else 0.0
        return (total + extra_points * one) / self._workers(workers)

    def _workers(self, workers=None) -> int:
        import os
        return workers or self.n_workers or os.cpu_count() or 1

    def _unfinished_wall_s(self, specs, model) -> float:
        """Summed price of the runs among ``specs`` not finished (nor kept as a failure) in the cache."""
        done = self.cache / "runs"
        return sum(model.wall_s(wall.spec_kind(s)) for s in {s.name: s for s in specs}.values()
                   if not any((done / s.name / f).exists() for f in ("summary.json", FAILED)))

    def wall_band(self) -> tuple:
        return wall.band(self.cache)

    def log_wall(self, predicted_s, wall_s, new_runs, bound_s=None):
        wall.log(self.cache, predicted_s, wall_s, new_runs, bound_s, rock=self.rock)

    def _short_term_specs(self, point, rows) -> dict:
        """{creep test: the run spec of its short-term test} for the creep tests among ``rows``."""
        st_rows = {"creep-ucs": {"test": "ucs", "observable": "peak_axial_stress"},
                   "creep-cstbd": {"test": "cstbd", "observable": "K_Ic"}}
        out = {}
        for kind in sorted({r["test"] for r in rows if r["test"] in st_rows}):
            r = dict(st_rows[kind], s3_pa=0.0, load_ratio=None, theta_deg=0.0, id=f"short-term {kind}")
            (spec,) = self._specs(point, [r]).values()
            if kind == "creep-cstbd":  # the creep CSTBD's own disc (Table 4.4: 75 mm, alpha 0.61)
                from scenarios.creep import CreepCSTBD
                spec.options.update(diameter_m=CreepCSTBD.options["diameter_m"].default,
                                    alpha=CreepCSTBD.options["alpha"].default)
                spec.name = f"cstbd_{_run_digest([spec.rock, spec.options], spec.effects, spec.seed, self.resolution)}"
            out[kind] = spec
        return out

    def short_term_loads(self, points, rows):
        """Creep runs load to a ratio of the short-term peak of the same specimen: run those
        short-term tests first (the ucs / cstbd runs of the same parameter set, shared with
        any time-independent rows) and return {(point index, creep test): peak load N/m}."""
        from ..sweep import run_sweep
        specs, where = {}, {}
        for k, p in enumerate(points):
            for kind, spec in self._short_term_specs(p, rows).items():
                specs[spec.name] = spec
                where[(k, kind)] = spec.name
        if not specs:
            return {}
        res = run_sweep(list(specs.values()), client=self.client, scheduler=self.scheduler,
                        n_workers=self.n_workers, out_root=self.cache / "runs", retries=1,
                        progress=self.progress)
        by = {r["run"]: r for r in res}
        for name, row in by.items():
            if row.get("status") == "failed":
                raise RuntimeError(f"gap short-term run {name} failed: {row.get('error')}")
        return {key: float(by[name]["peak_load_n_per_m"]) for key, name in where.items()}

    def _from_curves(self, name, key, row):
        """A value the run's summary does not hold, recomputed from its ``curves.csv``: the
        crack initiation stress of a run from before the summary held it (added in session 21),
        and the volumetric reversal of a UCS run (its stress and compaction), which only the
        triaxial summary holds; None if it cannot be."""
        if key not in CURVE_VALUES:
            return None
        memo = self._curve_values  # a finished run's curves never change
        if (name, key) not in memo:
            path = self.cache / "runs" / name / "curves.csv"
            cols = io.read_curves(path) if path.exists() else {}
            memo[(name, key)] = (None if len(cols.get("axial_stress_pa", [])) < 3 else
                                 CURVE_VALUES[key](cols, float((row.get("options") or {}).get("confining_pa", 0.0))))
        return memo[(name, key)]

    def observe(self, points, rows, allow_failed=False):
        """Values per point (see the module docstring). A run that fails (e.g. a numerical
        instability) raises, or with ``allow_failed`` gives NaN for its rows and is listed in
        ``self.failed_runs`` (the diagnosis's design runs: one lost run must not void the rest)."""
        from ..sweep import run_sweep
        st = self.short_term_loads(points, rows)
        points = [dict(p, short_term={kind: v for (k, kind), v in st.items() if k == i}) for i, p in enumerate(points)]
        per_point = [self._specs(p, rows) for p in points]
        todo = {}
        for specs in per_point:
            todo.update(specs)
        t0 = time.time()
        priced = self._unfinished_wall_s(todo.values(), wall.CostModel(self.cached_costs())) / self._workers()
        res = run_sweep(list(todo.values()), client=self.client, scheduler=self.scheduler, n_workers=self.n_workers,
                        out_root=self.cache / "runs", retries=1, progress=self.progress)
        by = {r["run"]: r for r in res}
        fresh = [r for r in res if r.get("status") == "ok"]
        self.n_runs += len(fresh)
        self.run_log.append({"runs": len(todo), "new": len(fresh), "wall_s": time.time() - t0, "predicted_s": priced})
        out = []
        for p, specs in zip(points, per_point):
            vals = {}
            for r in rows:
                scen, opts = self.test_options(condition_key(r), r["observable"], p["factors"])
                if scen in p.get("short_term", {}):
                    opts["short_term_load_n_per_m"] = p["short_term"][scen]
                name = next(n for n, s in specs.items() if s.scenario == scen and s.options == opts)
                row = by[name]
                if row.get("status") == "failed":
                    if not allow_failed:
                        raise RuntimeError(f"gap run {name} failed: {row.get('error')}")
                    if name not in {f["run"] for f in self.failed_runs}:
                        self.failed_runs.append({"run": name, "error": str(row.get("error"))[:300]})
                    vals[r["id"]] = float("nan")
                    continue
                key = OBSERVABLES[(r["test"], r["observable"])]
                v = row.get(key) if key in row else self._from_curves(name, key, row)
                vals[r["id"]] = simulated_value(r["observable"], v)
            out.append(vals)
        return out


def _reversal(cols, confining_pa, what):
    """Stress or volumetric strain at the pre-peak maximum of the compaction-positive volumetric
    strain (``thresholds.volumetric_reversal``, as the triaxial scenario's summary)."""
    if "volumetric_strain" not in cols:
        return None
    t = volumetric_reversal(cols["axial_stress_pa"], cols["volumetric_strain"], confining_pa)
    return t.stress_pa if what == "stress" else float(cols["volumetric_strain"][t.index])


# summary keys a compression run's curves give where its summary holds none
CURVE_VALUES = {"crack_initiation_stress_pa": crack_initiation_stress,
                "volumetric_reversal_stress_pa": lambda c, s3: _reversal(c, s3, "stress"),
                "volumetric_strain_at_reversal": lambda c, s3: _reversal(c, s3, "strain")}


class AnalyticSimulator:
    """Closed-form stand-in with the DEM simulator's interface (fast unit tests of the
    diagnosis): ln y = ln y_base(observable, s3) + sum_k a_k ln f_k + sum_e s_e^p sig_e(observable, s3)
    + seed noise, with knob exponents a_k and effect log-signatures sig_e (interpolated in s3)
    of the size and pattern the coarse Kirchberg DEM shows (e.g. platen friction raises the
    peaks and, more, Poisson's ratio, more so in the triaxial tests; open microcracks lower
    the UCS and E and raise nu at low confinement; friction softening lowers the confined
    peaks more than the UCS; breakable grains cap the confined peaks; open microcracks and
    strength heterogeneity lower the crack initiation stress, by 2.2 and 1.8 in ln y in the
    UCS and less when confined; coarse DEM, 5 realisations at strength 1, session 21; the volumetric
    strain at the reversal: the shift of the mean over 20 realisations at strength 1, session 44).
    Lifetimes: ln t = ln t0 - 45 f_sens (LR - 0.85) - ln f_rate - ln(velocity factor)."""

    S3 = (0.0, 10e6, 20e6, 30e6)
    BASE = {"peak_axial_stress": (200e6, 520e6, 800e6, 950e6), "youngs_modulus": (57e9,) * 4,
            "poisson_ratio": (0.22,) * 4, "strain_at_peak": (5e-3, 1.2e-2, 1.6e-2, 2.0e-2),
            "volumetric_reversal_stress": (170e6, 450e6, 700e6, 850e6), "tensile_strength": (13e6,) * 4,
            "K_Ic": (3.0e6,) * 4, "K_IIc": (2.8e6,) * 4, "lifetime": (1e4,) * 4,
            "crack_initiation_stress": (112e6, 158e6, 193e6, 224e6),
            "volumetric_strain_at_reversal": (2.2e-3, 3.4e-3, 4.3e-3, 5.0e-3)}
    # d ln y / d ln f_knob
    KNOB = {"peak_axial_stress": {"cohesion": 0.6, "tensile": 0.3, "friction": 0.35},
            "volumetric_reversal_stress": {"cohesion": 0.6, "tensile": 0.3, "friction": 0.35},
            "youngs_modulus": {"stiffness": 1.0, "shear_ratio": 0.15},
            "poisson_ratio": {"shear_ratio": -0.6},
            "strain_at_peak": {"cohesion": 0.6, "tensile": 0.3, "friction": 0.35, "stiffness": -1.0},
            "tensile_strength": {"tensile": 1.0}, "K_Ic": {"tensile": 0.9, "cohesion": 0.1},
            "K_IIc": {"cohesion": 0.7, "tensile": 0.3}, "lifetime": {"creep_rate": -1.0},
            "crack_initiation_stress": {"cohesion": 0.35, "friction": 0.25, "stiffness": 0.18},
            "volumetric_strain_at_reversal": {"cohesion": 0.6, "tensile": 0.3, "friction": 0.35, "stiffness": -1.0}}
    # log-signature at strength 1 per observable at s3 = 0, 10, 20, 30 MPa; exponent p of the strength
    SIG = {
        "platen_friction": ({"peak_axial_stress": (0.45, 0.25, 0.22, 0.2), "poisson_ratio": (0.55, 0.9, 1.0, 1.0),
                             "youngs_modulus": (-0.06,) * 4, "volumetric_reversal_stress": (0.4, 0.25, 0.2, 0.2),
                             "volumetric_strain_at_reversal": (0.23, 0.27, 0.31, 0.34)}, 1.3),
        "friction_softening": ({"peak_axial_stress": (-0.15, -0.3, -0.45, -0.6),
                                "volumetric_reversal_stress": (-0.15, -0.3, -0.45, -0.6),
                                "strain_at_peak": (-0.1, -0.25, -0.4, -0.5),
                                "volumetric_strain_at_reversal": (-0.09, -0.27, -0.39, -0.46),
                                "crack_initiation_stress": (-0.06, -0.08, -0.1, -0.17)}, 1.0),
        "open_microcracks": ({"peak_axial_stress": (-0.5, -0.35, -0.3, -0.3), "youngs_modulus": (-0.2, -0.05, 0, 0),
                              "poisson_ratio": (0.3, 0.12, 0.05, 0.0), "tensile_strength": (-0.2,) * 4,
                              "K_Ic": (-0.15,) * 4, "crack_initiation_stress": (-2.23, -1.05, -0.96, -0.91),
                              "volumetric_strain_at_reversal": (-0.8, -0.53, -0.39, -0.3)}, 1.0),
        "strength_heterogeneity": ({"peak_axial_stress": (-0.05, -0.08, -0.1, -0.1), "tensile_strength": (0.17,) * 4,
                                    "K_Ic": (-0.35,) * 4, "crack_initiation_stress": (-1.83, -0.81, -0.5, -0.39),
                                    "volumetric_strain_at_reversal": (-0.21, -0.05, 0.01, 0.02)}, 1.0),
        "out_of_plane": ({"poisson_ratio": (-0.2, 0.1, 0.25, 0.32), "youngs_modulus": (-0.035, -0.05, -0.06, -0.065),
                          "peak_axial_stress": (-0.04, 0.05, 0.1, 0.13),
                          "volumetric_strain_at_reversal": (0.11, 0.09, 0.1, 0.13)}, 1.0),
        # measured: ``taichi-rock gap signature --effect breakable_grains`` (coarse DEM, seed 0, s = 1;
        # docs/gap/breakable_grains_signature.json); the exponent 0.5 splits the s = 0.5 runs' range
        "breakable_grains": ({"peak_axial_stress": (-0.22, -0.52, -1.03, -1.06),
                              "youngs_modulus": (0.004, 0.034, 0.2, 0.22), "poisson_ratio": (-0.016, -0.3, -2.1, -5.0),
                              "strain_at_peak": (-0.24,) * 4, "volumetric_reversal_stress": (-0.49, -0.49, -0.33, -0.34),
                              "tensile_strength": (-0.051,) * 4, "K_Ic": (-0.26,) * 4,
                              "crack_initiation_stress": (-0.12, -0.19, -0.21, -0.23),
                              "volumetric_strain_at_reversal": (-0.28, -0.43, -0.5, -0.53)}, 0.5),
        "loading_rate": ({"peak_axial_stress": (0.35, 0.4, 0.45, 0.42), "tensile_strength": (0.2,) * 4,
                          "K_Ic": (0.2,) * 4, "youngs_modulus": (0.05,) * 4}, 1.0),
    }
    SEED_COV = {"peak_axial_stress": 0.06, "youngs_modulus": 0.01, "poisson_ratio": 0.04, "strain_at_peak": 0.08,
                "volumetric_reversal_stress": 0.08, "tensile_strength": 0.12, "K_Ic": 0.15, "K_IIc": 0.1,
                "lifetime": 0.5, "crack_initiation_stress": 0.15, "volumetric_strain_at_reversal": 0.12}

    def __init__(self, knobs=None, seed_noise=True):
        self.knobs = tuple(knobs or KNOBS)
        self.seed_noise = seed_noise
        self.n_runs = 0
        self.run_log = []
        self.failed_runs = []

    @staticmethod
    def _normal(*key):
        h = hashlib.sha1(json.dumps(key, default=str).encode()).digest()
        u1, u2 = (int.from_bytes(h[:8], "big") + 0.5) / 2 ** 64, (int.from_bytes(h[8:16], "big") + 0.5) / 2 ** 64
        return math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2)

    def value(self, point, r):
        f = {k: float(point["factors"].get(k, 1.0)) for k in KNOBS}
        e = {k: float(point["effects"].get(k, 0.0)) for k in fx.EFFECTS}
        test, s3, lr, _ = condition_key(r)
        obs = r["observable"]
        if obs not in self.BASE:
            raise ParameterError(f"analytic stand-in has no observable {obs!r}")
        ln = math.log(float(np.interp(s3, self.S3, self.BASE[obs])))
        ln += sum(a * math.log(f[k]) for k, a in self.KNOB[obs].items())
        for name, (sig, p) in self.SIG.items():
            if e[name] and obs in sig:
                ln += e[name] ** p * float(np.interp(s3, self.S3, sig[obs]))
        if obs == "lifetime":
            vf = fx.values("environment", e["environment"])["velocity_factor"]
            ln += -45.0 * f["creep_sensitivity"] * ((lr or 0.85) - 0.85) - math.log(vf)
        if e["placebo"]:
            off = fx.values("placebo", e["placebo"])["realisation"]
            ln += self.SEED_COV[obs] * self._normal("placebo", round(off), r["id"])
        if self.seed_noise:
            ln += self.SEED_COV[obs] * self._normal("seed", int(point["seed"]), r["id"])
        return math.exp(ln)

    def acts_on(self, effect: str, row) -> bool:
        """As ``DEMSimulator.acts_on``: the effect's tests (``effects.EFFECTS[...].tests``)
        contain the row's test (the closed form gives the others no term)."""
        return bool(fx.acting_on({"ccnbd": "cstbd"}.get(row["test"], row["test"]), {effect: 1.0}))

    def observe(self, points, rows, allow_failed=False):
        self.n_runs += len(points) * len({condition_key(r) for r in rows})
        return [{r["id"]: self.value(p, r) for r in rows} for p in points]

    def predict_wall_s(self, points, rows, workers=None, extra_points=0):
        return 0.0

    def wall_band(self):
        return 1.0, 0

    def log_wall(self, predicted_s, wall_s, new_runs, bound_s=None):
        pass


def simulated_value(observable: str, v) -> float:
    """A run's value as the diagnosis uses it: NaN where the run measured none; a lifetime
    below ``LIFETIME_FLOOR_S`` (or none: failure while loading) counts as the floor."""
    if observable == "lifetime":
        return max(float(v or 0.0), LIFETIME_FLOOR_S)
    return float(v) if v is not None and float(v) > 0 else float("nan")


def point(factors=None, effects=None, seed=0):
    return {"factors": dict(factors or {}), "effects": dict(effects or {}), "seed": int(seed)}


def ln_values(vals: dict, ids) -> np.ndarray:
    return np.log(np.array([vals[i] for i in ids], float))

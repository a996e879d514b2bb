"""This program vs the thesis's UDEC model vs the lab, with the thesis's own parameters
(issue #3, item 2). Regenerate with

    python -m scenarios.comparison --seeds 3 --resolution coarse   # -> docs/comparison_coarse.md

Every macro-property is measured on ``--seeds`` specimens (Voronoi seeds 0..n-1) through
the Dask sweep layer (both cores), and reported as mean +- sample standard deviation. Lab
and UDEC values come from the shipped tidy tables (``taichi_rock/labdata``) with their
sources. Runs already finished in the runs folder are reused (resume).
"""
from __future__ import annotations

import argparse
import csv
import pathlib
import statistics
import time
from dataclasses import dataclass, field

from taichi_rock import io
from taichi_rock.rocks import load as load_rock
from taichi_rock.sweep import RunSpec, run_sweep

from .base import grain_sizes_for

LABDATA = pathlib.Path(__file__).resolve().parent.parent / "taichi_rock" / "labdata"


@dataclass(frozen=True)
class Measure:
    """One macro-property: which run measures it and where the lab / UDEC values are."""
    rock: str
    scenario: str
    options: dict
    key: str            # summary.json key (SI)
    observable: str     # observable name in the lab / UDEC tables
    tests: tuple        # lab-table test names that measure the same property
    unit: str
    scale: float
    where: dict = field(default_factory=dict)  # extra lab-table column matches (e.g. s3_pa)

    @property
    def label(self):
        cond = ", ".join(f"{k}={v:g}" for k, v in self.where.items())
        return f"{self.observable}" + (f" ({cond})" if cond else "")


def _ucs(rock, **opt):
    return [Measure(rock, "ucs", opt, "peak_stress_pa", "peak_axial_stress", ("ucs",), "MPa", 1e-6),
            Measure(rock, "ucs", opt, "youngs_modulus_pa", "youngs_modulus", ("ucs", "triaxial"), "GPa", 1e-9),
            Measure(rock, "ucs", opt, "poisson_ratio", "poisson_ratio", ("ucs", "triaxial"), "-", 1.0)]


def _disc(rock, d, alpha=0.3, mode2_deg=None, method2="atkinson"):
    out = [Measure(rock, "brazilian", {"diameter_m": 0.05}, "tensile_strength_pa", "tensile_strength",
                   ("brazilian",), "MPa", 1e-6),
           Measure(rock, "cstbd", {"diameter_m": d, "alpha": alpha, "theta_deg": 0.0}, "k_ic_pa_sqrt_m", "K_Ic",
                   ("cstbd", "ccnbd"), "MPa m^0.5", 1e-6)]
    if mode2_deg is not None:
        out.append(Measure(rock, "cstbd", {"diameter_m": d, "alpha": alpha, "theta_deg": mode2_deg,
                                           "method": method2}, "k_iic_pa_sqrt_m", "K_IIc", ("cstbd", "ccnbd"),
                           "MPa m^0.5", 1e-6))
    return out


def _triaxial(rock, s3):
    return Measure(rock, "triaxial", {"confining_pa": s3}, "peak_stress_pa", "peak_axial_stress", ("triaxial",),
                   "MPa", 1e-6, {"s3_pa": s3})


MEASURES = {
    "coconino": _ucs("coconino") + _disc("coconino", 0.05, 0.3, 27.2, "atkinson"),
    "ldb": _ucs("ldb", width_m=0.0317, height_m=0.0634, platen_friction_deg=25.0) + _disc("ldb", 0.075, 0.3),
    "kirchberg": _ucs("kirchberg") + _disc("kirchberg", 0.075, 0.61, 19.5, "dong")
    + [_triaxial("kirchberg", s3) for s3 in (10e6, 20e6, 30e6)],
}


def read_table(name):
    with open(LABDATA / name) as fh:
        return list(csv.DictReader(fh))


def reference_values(m: Measure, table: str) -> list:
    """(value, source) rows of a lab or UDEC table matching measure ``m``."""
    out = []
    for r in read_table(table):
        if r["rock"] != m.rock or r["test"] not in m.tests:
            continue
        obs = r["observable"]
        if not (obs == m.observable or obs.startswith(m.observable + "_")):
            continue
        if any(r.get(k) in ("", None) or abs(float(r[k]) - v) > 1e-9 * max(1, abs(v)) for k, v in m.where.items()):
            continue
        src = (r["source"].split(";")[-1].strip() or r["source"]).split(" (")[0]
        if "UDEC" in r.get("environment", ""):
            src = "UDEC"
        out.append((float(r["value"]), src + ("" if obs == m.observable else f", {obs[len(m.observable) + 1:]}")))
    return out


def specs(rocks, seeds, resolution):
    seen, out = set(), []
    for rock in rocks:
        for m in MEASURES[rock]:
            for seed in seeds:
                s = RunSpec(m.scenario, rock=rock, seed=seed, resolution=resolution, options=dict(m.options))
                if s.key() not in seen:
                    seen.add(s.key())
                    out.append(s)
    return out


def _fmt(values, scale):
    v = [x * scale for x in values]
    if not v:
        return "-"
    if len(v) == 1:
        return f"{v[0]:.3g}"
    return f"{statistics.mean(v):.3g} +- {statistics.stdev(v):.2g}"


def _ref(rows, scale):
    """Values grouped by source: one value as is, several as mean +- sd (n)."""
    if not rows:
        return "-"
    groups = {}
    for v, src in rows:
        groups.setdefault(src, []).append(v)
    parts = []
    for src, v in groups.items():
        txt = f"{v[0] * scale:.3g}" if len(v) == 1 else f"{_fmt(v, scale)} (n={len(v)})"
        parts.append(txt if src == "UDEC" else f"{txt} [{src}]")
    return "; ".join(parts)


def build_table(rocks, seeds, resolution, results: dict) -> str:
    """Markdown table: one line per (rock, property)."""
    lines = [f"| rock | property | unit | this program ({len(seeds)} seeds, {resolution}) | UDEC (thesis) | lab |",
             "|---|---|---|---|---|---|"]
    for rock in rocks:
        for m in MEASURES[rock]:
            vals = [results[RunSpec(m.scenario, rock=rock, seed=s, resolution=resolution,
                                    options=dict(m.options)).key()].get(m.key) for s in seeds]
            vals = [v for v in vals if v is not None]
            lines.append(f"| {rock} | {m.label} | {m.unit} | {_fmt(vals, m.scale)} "
                         f"| {_ref(reference_values(m, 'thesis_udec_results.csv'), m.scale)} "
                         f"| {_ref(reference_values(m, 'thesis_lab_data.csv'), m.scale)} |")
    return "\n".join(lines)


def _resolutions(rocks, resolution) -> str:
    """'coconino 2 / 1.2 mm, ...': the grain and zone edge each rock's runs used."""
    out = []
    for name in rocks:
        d1, d2 = grain_sizes_for(load_rock(name), resolution)
        out.append(f"{name} {d1 * 1e3:.3g} / " + (f"{d2 * 1e3:.3g} mm" if d2 else "fan zones"))
    return ", ".join(out)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scenarios.comparison", description=__doc__.split("\n\n")[0])
    p.add_argument("--rocks", default="coconino,ldb,kirchberg")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--runs", default="results/comparison", help="folder of the individual runs (resumable)")
    p.add_argument("--doc", default=None, help="output page (default docs/comparison_RESOLUTION.md)")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler")
    a = p.parse_args(argv)
    rocks = [r for r in a.rocks.split(",") if r]
    seeds = list(range(a.seeds))
    res = a.resolution
    try:
        res = float(res)
    except ValueError:
        pass
    t0 = time.time()
    sp = specs(rocks, seeds, res)
    out_root = pathlib.Path(a.runs) / str(res)
    rows = run_sweep(sp, scheduler=a.scheduler, n_workers=a.workers, out_root=out_root,
                     table=str(out_root / "runs.csv"))
    failed = [r for r in rows if r["status"] == "failed"]
    results = {r["run"]: r for r in rows if r["status"] != "failed"}
    for r in failed:
        results[r["run"]] = {}
    wall = time.time() - t0
    reused = sum(1 for r in rows if r["status"].startswith("skipped"))
    cpu = sum(float(r.get("wall_time_s", 0) or 0) for r in results.values())
    body = build_table(rocks, seeds, res, results)
    text = (f"# This program vs UDEC vs lab, thesis parameters\n\n"
            f"Generated by `python -m scenarios.comparison --rocks {','.join(rocks)} --seeds {a.seeds} "
            f"--resolution {a.resolution}` "
            f"({len(sp)} runs, {reused} of them reused from the runs folder; {wall:.0f} s wall for this "
            f"invocation, {cpu:.0f} s summed over the runs' own wall times; Dask local cluster). Mean +- sample standard "
            f"deviation over seeds 0..{a.seeds - 1}; lab and UDEC values from `taichi_rock/labdata` with their "
            f"sources. Specimens as in the thesis (2D, unit thickness). Grain edge d1 / zone edge d2 at "
            f"'{res}': {_resolutions(rocks, res)}.\n\n{body}\n")
    if failed:
        text += "\nRuns that failed (reported, not dropped):\n\n" + "\n".join(
            f"- {r['run']}: {r['error']}" for r in failed) + "\n"
    io.atomic_write_text(a.doc or f"docs/comparison_{res}.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

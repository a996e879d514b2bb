"""Both one-edged-crack series of thesis Section 4.4.2 (Fig. 4.20): DEM lifetime against theory.

* Table 4.2: stress 2 MPa, initial crack a_m0 = 2.5 ... 7.5 mm;
* Table 4.3: a_m0 = 2.5 mm, stress 2 ... 5.5 MPa (the 2 MPa / 2.5 mm point is shared and run once).

The points and the thesis's printed lifetimes are read from
``taichi_rock/labdata/thesis_theory_results.csv``. Every point runs the ``edge-crack`` scenario
(results in ``OUT/runs/<label>/``); the table ``OUT/edge_crack_series.csv`` holds per point the
simulated lifetime, the theory (piecewise = the thesis's 0.1 mm scheme, and exact quadrature),
their ratios and diagnostics; ``OUT/edge_crack_series.png`` is drawn by
:mod:`viz.edge_crack_plot`. ``--sensitivity`` adds ``OUT/edge_crack_sensitivity.csv``: the
a_m0 = 4.5 mm / 2 MPa point (the thesis's Fig. 4.21 case) rerun with another initial
microcrack, contact length, mesh grading and relaxation tolerance, and with the thesis's own
scales (1.2 mm contacts, a_i0 = 0.27 mm). ``--k-check`` adds ``OUT/edge_crack_k_check.csv``:
the elastic stress intensity of the DEM specimen from its compliance against Eq. 4.10.

Usage::

    python -m scenarios.edge_crack_series --out results/edge-crack [--set name=value ...] [--sensitivity]
                                          [--k-check]

Taichi runs on one CPU thread (``--threads``).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib
import re
import sys
import time

import numpy as np

from taichi_rock import io, runtime
from .base import series_options

THEORY_CSV = pathlib.Path(__file__).resolve().parents[1] / "taichi_rock" / "labdata" / "thesis_theory_results.csv"
UDEC_CSV = THEORY_CSV.with_name("thesis_udec_results.csv")

COLUMNS = ["series", "label", "a0_m", "stress_pa", "thesis_table_lifetime_s", "theory_lifetime_s_piecewise",
           "theory_lifetime_s_exact", "sim_lifetime_s", "censored", "failed_on_loading", "sim_over_theory",
           "sim_over_theory_piecewise", "theory_critical_crack_length_m", "sim_last_stable_crack_length_m",
           "tip_stress_over_k_at_start_per_sqrt_m", "creep_steps", "mechanical_steps", "wall_time_s"]


def thesis_points(path=THEORY_CSV) -> list[dict]:
    """The (series, a0, stress, printed lifetime) rows of Tables 4.2 and 4.3, in table order."""
    pts = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            if r["test"] != "edge-crack-tension" or r["observable"] != "lifetime":
                continue
            m = re.search(r"a_m0=([\d.]+)mm; sigma=([\d.]+)MPa", r["specimen"])
            table = re.search(r"Table (4\.[23])", r["source"])
            if not (m and table):
                raise ValueError(f"unreadable edge-crack row in {path}: {r['specimen']!r} / {r['source']!r}")
            pts.append({"series": f"table_{table.group(1)}", "a0_m": float(m.group(1)) * 1e-3,
                        "stress_pa": float(m.group(2)) * 1e6, "thesis_table_lifetime_s": float(r["value"])})
    if not pts:
        raise ValueError(f"no edge-crack lifetimes in {path}")
    return pts


def thesis_dem_points(path=UDEC_CSV) -> list[dict]:
    """The thesis's own UDEC edge-crack lifetime(s) (Fig. 4.21: a_i0 = 0.27 mm), for the plot."""
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            if r["test"] == "edge-crack-tension" and r["observable"] == "lifetime":
                a0 = re.search(r"a_m0=([\d.]+)mm", r["specimen"])
                s = re.search(r"sigma=([\d.]+)MPa", r["specimen"])
                out.append({"a0_m": float(a0.group(1)) * 1e-3, "stress_pa": float(s.group(1)) * 1e6,
                            "lifetime_s": float(r["value"]), "note": r["specimen"]})
    return out


def _label(a0, s):
    return f"a0_{a0 * 1e3:.1f}mm_s_{s / 1e6:.1f}MPa"


def run_point(a0, stress, options, out_dir, progress=False) -> dict:
    from scenarios.edge_crack import EdgeCrack
    opts = {**options, "a0_m": a0, "stress_pa": stress}
    sc = EdgeCrack(rock="coconino", options=opts)
    return sc.run(out=out_dir, progress=progress)


def _row(series, label, p, s) -> dict:
    keys = ["theory_lifetime_s_piecewise", "theory_lifetime_s_exact", "censored", "failed_on_loading",
            "sim_over_theory", "sim_over_theory_piecewise", "theory_critical_crack_length_m",
            "sim_last_stable_crack_length_m", "tip_stress_over_k_at_start_per_sqrt_m", "creep_steps",
            "mechanical_steps", "wall_time_s"]
    return {"series": series, "label": label, "a0_m": p["a0_m"], "stress_pa": p["stress_pa"],
            "thesis_table_lifetime_s": p.get("thesis_table_lifetime_s", ""), "sim_lifetime_s": s["lifetime_s"],
            **{k: s[k] for k in keys}}


def compliance_k(a0_m, options=None, stress_pa=2e6, ratio=1e-8, max_steps=200000) -> dict:
    """Elastic check of the DEM specimen (no creep): its stress intensity from the compliance,
    ``G = (P/2) d(Delta)/da`` at constant load P = s W (Delta = mean top minus mean bottom face
    displacement, da = one contact released at the tip), ``K = sqrt(G E')`` with the blocks'
    plane-strain modulus; compared with Eq. 4.10 at a0 + h/2, as the crack length ``a_eff`` at
    which Eq. 4.10 gives that K, and as the ratio of the tip contact's stress to K."""
    from scipy.optimize import brentq

    from scenarios.edge_crack import EdgeCrack
    from taichi_rock import theory
    from taichi_rock.model import Model
    from taichi_rock.solver import Solver
    sc = EdgeCrack(rock="coconino", options={**(options or {}), "a0_m": a0_m, "stress_pa": stress_pa})
    W = sc.opts["width_m"]
    asm, loading = sc.build()
    model = Model(asm, loading, sc.settings)
    solver = Solver(model)
    for k in range(1, 11):
        sc.apply(model, k / 10)
        solver.relax(1e-4, 2000)
    top, bot = asm.nodes_tagged("top"), asm.nodes_tagged("bottom")

    def opening():
        solver.relax(ratio, max_steps)
        u = model.displacements()
        return float(u[top, 1].mean() - u[bot, 1].mean())

    d0 = opening()
    tip = int(np.argmin(asm.info["contact_x_m"]))
    s_tip = float(model.sn.to_numpy()[tip])
    jt = model.jt.to_numpy()
    jt[tip] = 0.0  # release the tip contact: it opens at the next step and carries no tension
    model.jt.from_numpy(jt)
    d1 = opening()
    h = asm.info["contact_length_m"]
    mineral = sc.rock.minerals[0]
    e_plane = mineral.youngs_modulus_pa / (1.0 - mineral.poisson_ratio ** 2)
    k_eff = math.sqrt(0.5 * stress_pa * W * (d1 - d0) / h * e_plane)
    k_tada = theory.edge_crack_stress_intensity(stress_pa, a0_m + 0.5 * h, W)
    a_eff = brentq(lambda a: theory.edge_crack_stress_intensity(stress_pa, a, W) - k_eff, 1e-9, W)
    return {"a0_m": a0_m, "stress_pa": stress_pa, "k_compliance_pa_sqrt_m": k_eff, "k_eq_4_10_pa_sqrt_m": k_tada,
            "k_ratio": k_eff / k_tada, "a_eff_minus_a_m": a_eff - (a0_m + 0.5 * h),
            "tip_stress_pa": s_tip, "tip_stress_over_k_compliance_per_sqrt_m": s_tip / k_eff,
            "tip_stress_over_k_eq_4_10_per_sqrt_m": s_tip / theory.edge_crack_stress_intensity(stress_pa, a0_m, W),
            "mechanical_steps": solver.steps}


def write_table(path, rows, columns=COLUMNS):
    io.write_curves(path, {c: [r.get(c, "") for r in rows] for c in columns})


def run_series(out, options=None, sensitivity=False, k_check=False, progress=True) -> dict:
    out = pathlib.Path(out)
    options = dict(options or {})
    t0 = time.time()
    if k_check:
        krows = []
        for a0 in (0.0025, 0.0045, 0.0065):
            if progress:
                print(f"[k-check] a0 = {a0 * 1e3:.1f} mm ...", file=sys.stderr, flush=True)
            krows.append(compliance_k(a0, options))
        write_table(out / "edge_crack_k_check.csv", krows, list(krows[0]))
    done, rows = {}, []
    pts = thesis_points()
    for k, p in enumerate(pts):
        key = (round(p["a0_m"], 9), round(p["stress_pa"], 3))
        label = _label(*key)
        if key not in done:
            if progress:
                print(f"[{k + 1}/{len(pts)}] {label} ...", file=sys.stderr, flush=True)
            done[key] = run_point(p["a0_m"], p["stress_pa"], options, out / "runs" / label)
        rows.append(_row(p["series"], label, p, done[key]))
        r = rows[-1]
        if progress:
            print(f"    sim {r['sim_lifetime_s']:.4g} s, theory exact {r['theory_lifetime_s_exact']:.4g} s, "
                  f"ratio {r['sim_over_theory']:.4g} ({r['wall_time_s']:.1f} s)", file=sys.stderr, flush=True)
    write_table(out / "edge_crack_series.csv", rows)
    result = {"table": str(out / "edge_crack_series.csv"), "points": len(rows), "runs": len(done)}
    if sensitivity:
        base = {"a0_m": 0.0045, "stress_pa": 2e6}
        variants = [("default", {}), ("microcrack_ratio=0.4", {"microcrack_ratio": 0.4}),
                    ("microcrack_ratio=0.6", {"microcrack_ratio": 0.6}),
                    ("contact_length_m=2e-4", {"contact_length_m": 2e-4}),
                    ("mesh_growth=1.15", {"mesh_growth": 1.15}), ("mesh_growth=1.5", {"mesh_growth": 1.5}),
                    ("relax_ratio=1e-6", {"relax_ratio": 1e-6}),
                    # the thesis's own scales: contacts of the Coconino zone size d2 = 1.2 mm, a_i0 = 0.27 mm
                    ("contact_length_m=1.2e-3,microcrack_ratio=0.225",
                     {"contact_length_m": 1.2e-3, "microcrack_ratio": 0.225})]
        srows = []
        for name, change in variants:
            if name == "default" and (round(base["a0_m"], 9), round(base["stress_pa"], 3)) in done:
                s = done[(round(base["a0_m"], 9), round(base["stress_pa"], 3))]
            else:
                if progress:
                    print(f"[sensitivity] {name} ...", file=sys.stderr, flush=True)
                s = run_point(base["a0_m"], base["stress_pa"], {**options, **change},
                              out / "runs" / ("sens_" + re.sub(r"[^A-Za-z0-9_.-]", "_", name)))
            srows.append({"variant": name, **_row("sensitivity", name, base, s)})
        write_table(out / "edge_crack_sensitivity.csv", srows, ["variant"] + COLUMNS[2:])
        result["sensitivity_table"] = str(out / "edge_crack_sensitivity.csv")
    if k_check:
        result["k_check_table"] = str(out / "edge_crack_k_check.csv")
    from viz.edge_crack_plot import edge_crack_series
    result["plot"] = edge_crack_series(rows, out / "edge_crack_series.png", thesis_dem=thesis_dem_points())
    result["wall_time_s"] = time.time() - t0
    io.write_json(out / "series.json", {**result, "options": options, "command": " ".join(sys.argv)})
    return result


def _parse_sets(items):
    from scenarios.edge_crack import EdgeCrack
    return series_options(EdgeCrack, items, {k: "fixed per point by Tables 4.2 / 4.3" for k in ("a0_m", "stress_pa")})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m scenarios.edge_crack_series", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/edge-crack", help="results folder")
    ap.add_argument("--set", action="append", metavar="NAME=VALUE", help="edge-crack option for every point")
    ap.add_argument("--sensitivity", action="store_true", help="also rerun one point with changed parameters")
    ap.add_argument("--k-check", action="store_true",
                    help="also the elastic compliance check of the stress intensity (a0 = 2.5, 4.5, 6.5 mm)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi CPU threads (default 1)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    options = _parse_sets(args.set)
    runtime.init("cpu", "f64", threads=args.threads)
    res = run_series(args.out, options, sensitivity=args.sensitivity, k_check=args.k_check,
                     progress=not args.quiet)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

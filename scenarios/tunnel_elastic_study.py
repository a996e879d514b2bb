"""The tunnel's elastic stage over seeds: the model's wall stresses against Kirsch's infinite plate
and against the finite plate's own continuum field (issue #8 item 1). Regenerate with

    python -m scenarios.tunnel_elastic_study --seeds 12 --out results/tunnel_elastic --doc docs/tunnel_elastic.md

``tunnel --set mode=elastic`` (the unbreakable copy loaded to s0, k0 s0 and relaxed; no damage)
for every k0 of the thesis and ``--seeds`` seeds, through the Dask sweep layer (finished runs in
OUT are reused). The page gives, per k0 and wall position, the finite plate's concentration over
Kirsch (``taichi_rock.analysis.plate_hole``, finite elements), the model over Kirsch and the model
over the finite plate (means, sd and range over the seeds, and how many seeds lie within 10 %),
and the hoop-stress profile of seed 0 round the opening. With ``--set boundary=kirsch`` the plate's
sides carry the tractions of Kirsch's field and Kirsch is the plate's exact answer (the finite
plate column is then 1; docs/tunnel_elastic_kirsch.md).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import shutil

import numpy as np

from taichi_rock.sweep import RunSpec, run_sweep

from .base import series_options
from .tunnel import Tunnel
from .tunnel_series import K0, options_tag, parse_k0, resolution_tag, stiffness_note

PLACES = ("sidewall", "crown")


def specs(k0s, seeds, resolution="coarse", rock="kirchberg", options=None):
    return [RunSpec("tunnel", rock=rock, seed=s, resolution=resolution,
                    options={**(options or {}), "k0": k0, "mode": "elastic"}, name=f"elastic_k0_{k0:g}_s{s}")
            for k0 in k0s for s in range(seeds)]


def figure_tag(a) -> str:
    """Figure-name suffix of a rock other than Kirchberg II, a resolution other than coarse and the
    ``--set`` options ('_coconino_stiffness_grading_size-function'), so variants leave the default
    page's figures alone."""
    return resolution_tag(a.resolution) + ("" if a.rock == "kirchberg" else "_" + a.rock) + options_tag(a.set)


def ratios(rows, key):
    """The non-missing values of ``key`` over the runs."""
    return np.array([r[key] for r in rows if r.get(key) is not None], float)


def summarise(table) -> dict:
    """{k0: {place: {plate_over_kirsch, model_over_kirsch: stats, model_over_plate: stats}}}."""
    out = {}
    for k0, rows in sorted(table.items()):
        out[k0] = {}
        for where in PLACES:
            fe = ratios(rows, f"plate_kirsch_{where}_ratio")
            entry = {"plate_over_kirsch": float(fe[0]) if fe.size else None}
            for name, key in (("model_over_kirsch", f"kirsch_{where}_ratio"),
                              ("model_over_plate", f"plate_{where}_ratio")):
                v = ratios(rows, key)
                entry[name] = None if not v.size else {
                    "mean": float(v.mean()), "sd": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                    "min": float(v.min()), "max": float(v.max()), "n": int(v.size),
                    "within_10pct": int(np.sum(np.abs(v - 1.0) <= 0.10))}
            out[k0][where] = entry
    return out


def _cell(st):
    if st is None:
        return "-"
    return f"{st['mean']:.3f} +- {st['sd']:.3f} ({st['min']:.3f}-{st['max']:.3f}); {st['within_10pct']} of {st['n']}"


BAND = ("the band of zones whose centroids lie within 2 wall grain edges of the wall, +-12 deg round each "
        "position, with an additive gradient correction (the reference field evaluated at the zone centroids). "
        "Cells: mean +- sd (range) over the seeds; then how many seeds lie within 10 % of 1.")
KIRSCH_BOUNDARY = (
    "Boundary `kirsch` (`--set boundary=kirsch`): the plate's four sides carry the tractions of Kirsch's own "
    "field, normal and shear, segment by segment (`taichi_rock.loading.segment_loads`), instead of the "
    "thesis's uniform s0 and k0 s0. The plate is then a cut-out of Kirsch's infinite plate and Kirsch's field "
    "is its exact continuum answer (the field is in equilibrium and free at the hole), so the column *finite "
    "plate / Kirsch* is 1 and *model / Kirsch* is the model's own error, measured in the thesis's 50 mm plate. "
    "The model column uses " + BAND)
UNIFORM_BOUNDARY = (
    "Kirsch's solution is for an infinite plate. The thesis's plate is W0 = 4 D0, and a correct continuum "
    "of that plate differs from Kirsch: the column *finite plate / Kirsch* is that plate's elastic answer "
    "(`taichi_rock.analysis.plate_hole`: scikit-fem, quadratic triangles, checked in "
    "`tests/test_plate_hole.py` against Kirsch in a plate of W / D = 40 and against the statics of the "
    "mid-sections). So *model / Kirsch* mixes the plate's share with the model's own error, and "
    "*model / finite plate* is the model's own error. Both model columns use " + BAND)


def write_doc(doc, stats, pictures, a, wall_s, grading, kirsch_boundary=False):
    rock_arg = "" if a.rock == "kirchberg" else f" --rock {a.rock}"
    sets = "".join(f" --set {it}" for it in a.set)
    k0s = parse_k0(a.k0)
    study_arg = rock_arg + ("" if k0s == K0 else f" --k0 {','.join(f'{k:g}' for k in k0s)}")
    lines = [
        "# Tunnel: the elastic stage against Kirsch and against the finite plate (thesis Sec. 5.3)"
        + (", Kirsch's tractions on the boundary" if kirsch_boundary else ""), "",
        f"Regenerate with `python -m scenarios.tunnel_elastic_study --seeds {a.seeds} --resolution {a.resolution}"
        f"{study_arg}{sets} --out {a.out} --doc {a.doc}` ({a.seeds * len(stats)} runs; "
        f"their own wall times add up to {wall_s:.0f} s on this 2-core machine, {a.workers} Dask worker(s) at once "
        "and other jobs beside them). "
        f"Each run is `taichi-rock run tunnel{rock_arg}{sets} --set mode=elastic --set k0=K0 --seed S`: the "
        f"unbreakable copy of the model ({a.rock}, every contact strength 1e12 Pa, stiffnesses unchanged) "
        "loaded to s0 = 60 MPa, k0 s0 and relaxed, no damage. Contact stiffnesses in the graded ring: "
        f"{grading}.", "",
        KIRSCH_BOUNDARY if kirsch_boundary else UNIFORM_BOUNDARY, "",
        "| k0 | position | finite plate / Kirsch | model / Kirsch | model / finite plate |",
        "|---|---|---|---|---|"]
    for k0, per in stats.items():
        for where in PLACES:
            e = per[where]
            fe = "-" if e["plate_over_kirsch"] is None else f"{e['plate_over_kirsch']:.3f}"
            lines.append(f"| {k0:g} | {where} | {fe} | {_cell(e['model_over_kirsch'])} | "
                         f"{_cell(e['model_over_plate'])} |")
    lines += ["", "The crown ratio is missing where Kirsch's crown value (3 k0 - 1) s0 is near zero "
              "(|3 k0 - 1| < 0.02); at k0 = 0.25 it is a tension of 0.25 s0, the small difference of two "
              "concentrations" + ("." if kirsch_boundary else
                                  ", which is why the plate's finite size more than doubles it."), ""]
    for k0, png in pictures.items():
        lines += [f"![hoop stress round the opening, k0 = {k0:g}, seed 0]({png})", ""]
    doc.write_text("\n".join(lines))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scenarios.tunnel_elastic_study", description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--seeds", type=int, default=12)
    p.add_argument("--k0", default=",".join(f"{k:g}" for k in K0))
    p.add_argument("--out", default="results/tunnel_elastic")
    p.add_argument("--doc", default="docs/tunnel_elastic.md")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rock", default="kirchberg", help="rock preset (default: the thesis's Kirchberg II)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a tunnel option for every run (e.g. stiffness_grading=size-function)")
    a = p.parse_args(argv)
    fixed = {"k0": "the study sets k0 (use --k0)", "mode": "the study runs mode elastic"}
    options = series_options(Tunnel, a.set, fixed)
    k0s = parse_k0(a.k0)
    out, doc = pathlib.Path(a.out), pathlib.Path(a.doc)
    runs = specs(k0s, a.seeds, a.resolution, a.rock, options)
    rows = run_sweep(runs, n_workers=a.workers, out_root=out, table=str(out / "runs.csv"))
    bad = [r for r in rows if r["status"] == "failed"]
    if bad:
        raise SystemExit(f"runs failed: {[(r['run'], r['error']) for r in bad]}")
    table = {k0: [r for r, s in zip(rows, runs) if s.options["k0"] == k0] for k0 in k0s}
    stats = summarise(table)
    from viz.plots import wall_profile
    figs = doc.parent / "figures"
    pictures = {}
    for k0 in (0.25, 1.0):
        if k0 in k0s:
            src = wall_profile(out / f"elastic_k0_{k0:g}_s0")
            dst = figs / f"tunnel_elastic_profile{figure_tag(a)}_k0_{k0:g}.png".replace("0.25", "025")
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
            pictures[k0] = str(dst.relative_to(doc.parent))
    wall_s = sum(float(r.get("wall_time_s") or 0.0) for r in rows)
    write_doc(doc, stats, pictures, a, wall_s, stiffness_note(rows[0]), options.get("boundary") == "kirsch")
    doc.with_suffix(".json").write_text(json.dumps({f"{k:g}": v for k, v in stats.items()}, indent=1))
    print(f"wrote {doc} ({len(runs)} runs)")


if __name__ == "__main__":
    main()

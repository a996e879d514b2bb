"""Energy from curves against the solver's energy account, with and without unloading probes.

Regenerate with

    python -m scenarios.energy_probe_study --out results/energy_probes --doc docs/energy_probes.md

Each case is a coarse triaxial test (rock, s3, seed) run through the Dask sweep layer with
unloading probes every ``--probe-every`` MPa on the way up and one at the peak
(``unload_probe_every_pa``, ``unload_probe_peak``). For each run the page gives, from
``taichi_rock.analysis.energy.compare_with_solver``:

* the work U_F from the specimen gauge against the solver's external work (at the peak);
* at each probe, the curve's elastic energy U_E with the probe's E_u, nu_u against the stored
  strain energy, and U_D = U_F - U_E against the solver's dissipation;
* at the peak, U_D with the probes (E_u interpolated, held beyond the last probe) and with the
  loading E', nu' (Eq. 3.15 as the thesis applies it);
* at each run's last probe, what the curves' U_D holds (``irrecoverable.unloading_budget``): the
  solver's dissipation, energy dissipated while unloading and locked-in strain energy.

Finished runs in ``--out`` are reused (the sweep resumes). ``--resolution thesis --cases
coconino:10:0 --doc docs/energy_probes_thesis.md`` runs the same comparison at the thesis
resolution (one run, ~3 min here).
"""
from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

from taichi_rock import io
from taichi_rock.analysis import energy, irrecoverable
from taichi_rock.sweep import RunSpec, run_sweep

CASES = (("coconino", 10, 0), ("coconino", 10, 1), ("coconino", 10, 2), ("coconino", 30, 0),
         ("kirchberg", 10, 0), ("kirchberg", 20, 0), ("kirchberg", 30, 0))


def parse_cases(text):
    """'rock:s3_mpa:seed,...' -> tuples (the default: CASES)."""
    if not text:
        return CASES
    out = []
    for item in text.split(","):
        try:
            r, s3, seed = item.split(":")
            out.append((r, float(s3), int(seed)))
        except ValueError:
            raise SystemExit(f"--cases: {item!r} is not rock:s3_mpa:seed (e.g. coconino:10:0)") from None
    return tuple(out)


def specs(probe_every_mpa: float, resolution="coarse", cases=CASES):
    suffix = "" if resolution == "coarse" else f"_{resolution}"
    return [RunSpec("triaxial", rock=r, seed=seed, resolution=resolution,
                    options={"confining_pa": s3 * 1e6, "post_peak_drop": 0.1, "post_peak_strain": 5e-4,
                             "unload_probe_every_pa": probe_every_mpa * 1e6, "unload_probe_peak": True},
                    name=f"triaxial_{r}_s3_{s3:g}_seed{seed}{suffix}") for r, s3, seed in cases]


def evaluate(folder) -> dict:
    """The comparison figures of one finished run."""
    folder = pathlib.Path(folder)
    c, s = io.read_curves(folder / "curves.csv"), io.read_summary(folder)
    r = energy.compare_with_solver(c, s)
    r0 = energy.compare_with_solver(c, s, unloading=False)
    k = r["probe_samples"] if "probe_samples" in r else np.array([], int)
    budget = irrecoverable.unloading_budget(io.read_curves(folder / "unloading.csv"), c, s) if len(k) else []
    probes = [{"axial_stress_pa": float(r["axial_stress_pa"][i]),
               "rel_elastic_released": float((b["released"] + b["elastic_end"]) / r["solver_elastic"][i] - 1.0),
               "budget": b,
               "unloading_modulus_pa": float(p["unloading_modulus_pa"]),
               "unloading_poisson_ratio": float(p["unloading_poisson_ratio"]),
               "solver_dissipated_over_work": float(r["solver_dissipated"][i] / r["solver_work"][i]),
               "rel_elastic": float(r["rel_elastic"][i]), "rel_dissipated": float(r["rel_dissipated"][i]),
               "rel_dissipated_loading_constants": float(r0["rel_dissipated"][i])}
              for i, p, b in zip(k, s.get("unload_probes", []), budget)]
    return {"run": folder.name, "rock": s["rock"], "confining_pa": s["confining_pa"], "seed": s["seed"],
            "peak_stress_pa": s["peak_stress_pa"], "peak_sample": int(r["peak_index"]),
            "last_probe_pa": float(r["axial_stress_pa"][k[-1]]) if len(k) else float("nan"),
            "loading_modulus_pa": r0["youngs_modulus_pa"], "loading_poisson_ratio": r0["poisson_ratio"],
            "rel_work_at_peak": r["rel_work_at_peak"], "solver_dissipated_over_work_at_peak":
                float(r["solver_dissipated"][-1] / r["solver_work"][-1]),
            "rel_dissipated_at_peak": r["rel_dissipated_at_peak"],
            "rel_dissipated_at_peak_loading_constants": r0["rel_dissipated_at_peak"],
            "gap_over_work_at_peak": r["dissipated_gap_over_work_at_peak"],
            "gap_over_work_at_peak_loading_constants": r0["dissipated_gap_over_work_at_peak"],
            "probes": probes, "wall_time_s": s["wall_time_s"]}


def _pc(v):
    return f"{100 * v:+.1f} %"


def write_doc(path, rows, probe_every_mpa, resolution="coarse"):
    lines = ["# Energy from curves vs the solver's account (generated)", "",
             "Generated by `python -m scenarios.energy_probe_study` (see its docstring); triaxial tests at "
             f"resolution `{resolution}` with "
             f"unloading probes every {probe_every_mpa:g} MPa and at the peak. rel = curve / solver - 1. "
             "U_D judged where the solver's U_D is > 1 % of the work.", "",
             "## At the peak", "",
             "| rock | s3 (MPa) | seed | peak (MPa) | last probe (MPa) | U_F rel | solver U_D / U_F | U_D rel, probes "
             "| U_D rel, loading E | (curve - solver U_D) / U_F, probes | same, loading E | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['rock']} | {r['confining_pa'] / 1e6:g} | {r['seed']} | {r['peak_stress_pa'] / 1e6:.1f} | "
                     f"{r['last_probe_pa'] / 1e6:.1f} | {_pc(r['rel_work_at_peak'])} | "
                     f"{100 * r['solver_dissipated_over_work_at_peak']:.1f} % | {_pc(r['rel_dissipated_at_peak'])} | "
                     f"{_pc(r['rel_dissipated_at_peak_loading_constants'])} | {_pc(r['gap_over_work_at_peak'])} | "
                     f"{_pc(r['gap_over_work_at_peak_loading_constants'])} | {r['wall_time_s']:.0f} |")
    n_ok = sum(abs(r["rel_dissipated_at_peak"]) < 0.05 for r in rows)
    n_ok0 = sum(abs(r["rel_dissipated_at_peak_loading_constants"]) < 0.05 for r in rows)
    lines += ["", f"U_D at the peak within 5 %: **{n_ok} of {len(rows)}** with the probes, {n_ok0} of {len(rows)} "
              "with the loading constants.", "", "## At each probe", "",
              "| run | s1 (MPa) | E_u (GPa) | nu_u | solver U_D / U_F | U_E rel | U_E rel, released | U_D rel, probes "
              "| U_D rel, loading E |",
              "|---|---|---|---|---|---|---|---|---|"]
    judged, ok, el, rel_back = 0, 0, [], []
    for r in rows:
        for p in r["probes"]:
            el.append(abs(p["rel_elastic"]))
            rel_back.append(abs(p["rel_elastic_released"]))
            big = p["solver_dissipated_over_work"] > 0.01
            judged += big
            ok += big and abs(p["rel_dissipated"]) < 0.05
            d = _pc(p["rel_dissipated"]) if big else f"({_pc(p['rel_dissipated'])})"
            d0 = _pc(p["rel_dissipated_loading_constants"]) if big else \
                f"({_pc(p['rel_dissipated_loading_constants'])})"
            lines.append(f"| {r['run']} | {p['axial_stress_pa'] / 1e6:.1f} | {p['unloading_modulus_pa'] / 1e9:.2f} | "
                         f"{p['unloading_poisson_ratio']:.3f} | {100 * p['solver_dissipated_over_work']:.2f} % | "
                         f"{_pc(p['rel_elastic'])} | {_pc(p['rel_elastic_released'])} | {d} | {d0} |")
    lines += ["", f"U_E at the probes: median |rel| {100 * np.median(el):.2f} %, max {100 * np.max(el):.2f} % "
              f"(Eq. 3.15 with E_u, nu_u); released along the branch + Eq. 3.15 at its end: median "
              f"{100 * np.median(rel_back):.2f} %, max {100 * np.max(rel_back):.2f} %. "
              f"U_D within 5 % at **{ok} of {judged}** judged probes (in brackets: not judged).", ""]
    lines += split_section(rows)
    pathlib.Path(path).write_text("\n".join(lines))
    return n_ok, ok, judged


def split_section(rows) -> list:
    """The table of ``irrecoverable.unloading_budget`` at each run's last probe, and the counts."""
    lines = ["## What the curves' U_D holds (`taichi_rock.analysis.irrecoverable`)", "",
             "At each run's last probe (the peak or the last stable maximum before it). Shares of the solver's "
             "dissipation D up to the probe: energy still stored there but dissipated while unloading (energy "
             "balance; the contact counter's part in brackets) and strain energy locked in after unloading. "
             "Irrecoverable = D + both: what a lab's U_F - U_E measures. Last two columns: U_D with the elastic "
             "energy read off the branch (released work + Eq. 3.15 at its end).", "",
             "| run | probe (MPa) | D / U_F | dissipated while unloading / D | locked in / D | U_D rel to D, Eq. 3.15 "
             "E_u | same, rel to irrecoverable | U_D read off the branch, rel to D | same, rel to irrecoverable |",
             "|---|---|---|---|---|---|---|---|---|"]
    n_d, n_i, n_big, n_di, n_ii, n_runs = 0, 0, 0, 0, 0, 0
    for r in rows:
        judged = [p for p in r["probes"] if p["solver_dissipated_over_work"] > 0.01]
        for p in judged:
            b = p["budget"]
            n_big += 1
            n_d += abs(b["curve_dissipated_released"] / b["solver_dissipated"] - 1) < 0.05
            n_i += abs(b["curve_dissipated_released"] / b["solver_irrecoverable"] - 1) < 0.05
        if not r["probes"]:
            continue
        b = r["probes"][-1]["budget"]
        D, irr = b["solver_dissipated"], b["solver_irrecoverable"]
        n_runs += 1
        n_di += abs(b["curve_dissipated_released"] / D - 1) < 0.05
        n_ii += abs(b["curve_dissipated_released"] / irr - 1) < 0.05
        lines.append(f"| {r['run']} | {b['axial_stress_pa'] / 1e6:.1f} | {100 * D / b['solver_work']:.1f} % | "
                     f"{100 * b['dissipated_unloading'] / D:.1f} % ({100 * b['contact_dissipated_unloading'] / D:.1f} %) | "
                     f"{100 * b['locked_in'] / D:.1f} % | {_pc(b['curve_dissipated'] / D - 1)} | "
                     f"{_pc(b['curve_dissipated'] / irr - 1)} | {_pc(b['curve_dissipated_released'] / D - 1)} | "
                     f"{_pc(b['curve_dissipated_released'] / irr - 1)} |")
    lines += ["", f"U_D read off the branch within 5 % of the solver's irrecoverable energy: **{n_ii} of {n_runs}** last "
              f"probes, **{n_i} of {n_big}** judged probes; of the solver's dissipation alone: {n_di} of {n_runs}, "
              f"{n_d} of {n_big}. (By the energy balance the first comparison checks the curve's work and the "
              "solver's energy residual; the split is what it adds.)", ""]
    return lines


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/energy_probes")
    p.add_argument("--doc", default="docs/energy_probes.md")
    p.add_argument("--probe-every", type=float, default=100.0, help="probe spacing [MPa]")
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--cases", default="", help="rock:s3_mpa:seed,... (default: the 7 cases of CASES)")
    p.add_argument("--scheduler", default=None)
    a = p.parse_args(argv)
    rows = run_sweep(specs(a.probe_every, a.resolution, parse_cases(a.cases)), scheduler=a.scheduler,
                     out_root=a.out)
    failed = [r for r in rows if r["status"] == "failed"]
    for r in failed:
        print(f"failed: {r['run']}: {r['error']}")
    res = [evaluate(pathlib.Path(a.out) / r["run"]) for r in rows if r["status"] != "failed"]
    pathlib.Path(a.doc).with_suffix(".json").write_text(json.dumps(res, indent=1))
    n_ok, ok, judged = write_doc(a.doc, res, a.probe_every, a.resolution)
    print(f"U_D at the peak within 5 %: {n_ok} of {len(res)}; at judged probes: {ok} of {judged}; wrote {a.doc}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())

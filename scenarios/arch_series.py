"""Landscape arch (thesis Sec. 5.2) beside the thesis: factor of safety by strength
reduction and lifetimes for the four average initial microcrack lengths. Regenerate with

    python -m scenarios.arch_series --out results/arch --doc docs/arch.md

1. ``arch --srm`` at ``--resolution`` (default coarse): factor of safety, bracket, trials.
2. ``arch --lifetime`` for a0 = 45.6, 22.8, 4.56, 2.28 mm (Fig. 5.3a), same arch, through
   the Dask sweep layer (finished runs in OUT are reused).
3. docs/arch.md: the table against the thesis's values, lifetime vs a0, the monitoring
   displacements vs time, the SRM trials and crack pictures.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time

from taichi_rock import io
from taichi_rock.sweep import RunSpec, run_sweep

A0_MM = (45.6, 22.8, 4.56, 2.28)
THESIS_LIFETIME_S = {45.6: 1.621e4, 22.8: 6.549e5, 4.56: 3.070e10, 2.28: 3.145e12}  # Sec. 5.2.3
THESIS_FOS = 7.0  # Sec. 5.2.2, "about 7.0"
SLENDER = {"foot_width_m": 8.0, "crown_thickness_m": 4.0}  # outline sensitivity: a longer, thinner rib
THESIS_DEAD_WEIGHT_M = 0.0135  # Sec. 5.2.3, initial displacement of the monitoring points


def plot_lifetimes(rows, png):
    """Lifetime vs a0 (log-log), simulated (censored as lower bounds) beside the thesis."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from viz.plots import _save
    fig, ax = plt.subplots(figsize=(4.8, 3.6), dpi=150)
    a = np.array([r["a0_mean_m"] for r in rows]) * 1e3
    t = np.array([r["lifetime_s"] for r in rows], float)
    c = np.array([bool(r["censored"]) for r in rows])
    ax.loglog(list(THESIS_LIFETIME_S), list(THESIS_LIFETIME_S.values()), "rs--", label="thesis (Fig. 5.3a)")
    if (~c).any():
        ax.loglog(a[~c], t[~c], "ko", label="this model")
    if c.any():
        ax.loglog(a[c], t[c], "k^", mfc="none", label="this model, censored (lower bound)")
    ax.set_xticks(A0_MM, [f"{v:g}" for v in A0_MM])  # the four a0 of the thesis, not log-scale minor labels
    ax.minorticks_off()
    ax.set_xlabel("average initial microcrack length a0 (mm)")
    ax.set_ylabel("lifetime (s)")
    ax.legend(fontsize=7)
    return _save(fig, png)


def plot_displacements(folders, png):
    """Crown and quarter-span displacement vs time for each a0 (thesis Fig. 5.3b-d)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from viz.plots import _save
    fig, ax = plt.subplots(figsize=(6.0, 3.8), dpi=150)
    for (a0, folder), colour in zip(folders, ("C0", "C1", "C2", "C3")):
        c = io.read_curves(pathlib.Path(folder) / "curves.csv")
        keep = c["time_s"] > 0
        for k, style in (("crown_displacement_m", "-"), ("quarter_left_displacement_m", ":")):
            ax.semilogx(c["time_s"][keep], c[k][keep] * 1e3, style, color=colour,
                        label=f"a0 = {a0:g} mm, {k.split('_displacement')[0].replace('_', ' ')}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("displacement (mm)")
    ax.legend(fontsize=6)
    return _save(fig, png)


def _fmt(v, censored=False):
    return "-" if v is None else (f"> {v:.3g}" if censored else f"{v:.3g}")


def write_doc(doc, srm, lives, pictures, a, wall, cli_times, slender=None):
    lo, hi = srm["fos_bracket"]
    L = []
    L.append("# Landscape arch: factor of safety and lifetime (thesis Section 5.2)\n")
    runs = [srm, *lives] + ([slender] if slender else [])
    L.append(f"Regenerate with `python -m scenarios.arch_series --resolution {a.resolution} --out {a.out} "
             f"--doc {a.doc}` (the runs' own wall times add up to {sum(r['wall_time_s'] for r in runs):.0f} s on "
             "this 2-core machine, shared with another engineer's CPU-heavy jobs: upper bounds; finished runs in "
             "the output folder are reused). Scenario `arch` (`scenarios/arch.py`; its docstring states the "
             "geometry, supports, failure and collapse criteria).\n")
    L.append("## Model\n")
    L.append(f"Parametric outline, {srm['span_m']:g} m long, {srm['height_m']:g} m high (Sec. 5.2.1), crown "
             f"{srm['options']['crown_thickness_m']:g} m thick, feet {srm['options']['foot_width_m']:g} m long on the "
             f"ground (fixed in x and y), outer faces {srm['options']['end_height_m']:g} m high, "
             + (f"intrados springing from the feet's vertical inner faces at {srm['options']['spring_height_m']:g} m "
                "(a ribbon on two abutments), " if srm['options'].get('spring_height_m', 0) > 0 else
                "intrados down to the ground, ") + f"area "
             f"{srm['area_m2']:.0f} m^2; Coconino sandstone (Table 3.1 contacts, 2450 kg/m^3), g = 9.81 m/s^2. "
             f"Resolution `{a.resolution}`: grain edge {srm['grain_edge_m']:g} m, "
             f"{'fan zones' if srm['zone_edge_m'] is None else 'zones ' + str(srm['zone_edge_m']) + ' m'}; "
             f"{srm['n_grains']} grains, {srm['n_zones']} zones, {srm['n_subcontacts']} sub-contacts (thesis: 1209 "
             "blocks of 1.5 m edge, 6546 contacts of 0.465 m, ~5 zones per block).\n")
    L.append(f"Gravity equilibrium: weight {srm['weight_n_per_m'] / 1e6:.2f} MN/m, vertical support reaction "
             f"{srm['support_reaction_n_per_m'][1] / 1e6:.2f} MN/m (relative difference "
             f"{srm['reaction_weight_error']:.1e} at the unbalanced force ratio "
             f"{srm['gravity_unbalanced_ratio']:.1e}); dead-weight displacement of the crown "
             f"{srm['dead_weight_monitor_displacement_m']['crown'] * 1e3:.2f} mm (thesis: about "
             f"{THESIS_DEAD_WEIGHT_M * 1e3:g} mm at its monitoring points); failed contacts under the own weight: "
             f"{srm['gravity_failed_contacts']['tension'] + srm['gravity_failed_contacts']['shear']}.\n")
    L.append("## Results beside the thesis\n")
    L.append("| quantity | this model | thesis |")
    L.append("|---|---|---|")
    fos = "> {:.3g} (censored)".format(lo) if srm["fos_censored"] else \
        f"{srm['factor_of_safety']:.3g} (stable {lo:.4g}, failed {hi:.4g})"
    L.append(f"| factor of safety (SRM on J_T, J_C, tan phi) | {fos} | about {THESIS_FOS:g} |")
    for r in lives:
        a0 = round(r["a0_mean_m"] * 1e3, 3)
        L.append(f"| lifetime, a0 = {a0:g} mm (C = {r['initial_crack_ratio_C']:.4f}) | "
                 f"{_fmt(r['lifetime_s'], r['censored'])} s ({r['creep_steps']} creep steps, "
                 f"{r['failed_contacts']['tension'] + r['failed_contacts']['shear']} failed contacts) | "
                 f"{THESIS_LIFETIME_S.get(a0, float('nan')):.4g} s |")
    L.append("")
    L.append("`>`: censored at `t_max_s` (no collapse by then: a lower bound).\n")
    loc = srm.get("critical_failure_location")
    if loc:
        L.append(f"Failure location (SRM, trial at the smallest failed F = {hi:.4g}): centroid of the "
                 f"{loc['n_contacts']} newly failed sub-contacts at x = {loc['centroid_m'][0]:.1f} m, "
                 f"y = {loc['centroid_m'][1]:.1f} m (failed sub-contacts span x = {loc['x_range_m'][0]:.0f} to "
                 f"{loc['x_range_m'][1]:.0f} m). In the first failed trial (F = "
                 f"{srm['failure_location_trial_factor']:.4g}): centroid x = {srm['failure_location']['centroid_m'][0]:.1f}"
                 f" m, y = {srm['failure_location']['centroid_m'][1]:.1f} m.\n")
    L.append("SRM trials (F, outcome, steps, contacts failed in the trial, monitoring displacement beyond the "
             "equilibrated state):\n")
    L.append("| F | outcome | steps | failed contacts | monitoring displacement (mm) |")
    L.append("|---|---|---|---|---|")
    for t in sorted(srm["trials"], key=lambda t: t["trial_factor"]):
        L.append(f"| {t['trial_factor']:.4g} | {'failed' if t['failed'] else 'stable'} | {t['steps']} | "
                 f"{t['new_failed_tension'] + t['new_failed_shear']} | {t['monitor_increment_m'] * 1e3:.3g} |")
    L.append("")
    L.append(f"Failure criterion: {srm['failure_criterion']}.\n")
    if slender:
        sl, sh = slender["fos_bracket"]
        L.append(f"Sensitivity to the outline (same resolution): feet {SLENDER['foot_width_m']:g} m, crown "
                 f"{SLENDER['crown_thickness_m']:g} m (`--set foot_width_m={SLENDER['foot_width_m']:g} --set "
                 f"crown_thickness_m={SLENDER['crown_thickness_m']:g}`): factor of safety "
                 f"{slender['factor_of_safety']:.3g} (stable {sl:.4g}, failed {sh:.4g}), dead-weight crown "
                 f"displacement {slender['dead_weight_monitor_displacement_m']['crown'] * 1e3:.2f} mm.\n")
    L.append("## Pictures\n")
    for title, p in pictures:
        L.append(f"![{title}]({p})\n")
    L.append("## Wall times (this machine, 2 cores, shared: upper bounds)\n")
    L.append("| command | wall time |")
    L.append("|---|---|")
    for cmd, sec in cli_times:
        L.append(f"| `{cmd}` | {sec} |")
    times = ", ".join(f"{r['wall_time_s']:.0f}" for r in runs)
    L.append(f"| this series: SRM, 4 lifetimes, slender SRM (runs' own wall times, 2 Dask workers at once) | "
             f"{times} s |")
    L.append("")
    L.append(NOTES)
    doc = pathlib.Path(doc)
    doc.parent.mkdir(parents=True, exist_ok=True)
    io.atomic_write_text(doc, "\n".join(L) + "\n")
    return doc


NOTES = """## What does not agree, and why

- **The outline is not the thesis's.** Stevens (1985) and Fig. 5.1 are not in the text; only
  "132 m long, 28 m maximum height" is. The parametric arch here (clear span 92 m, close to the
  real Landscape Arch's 88 m; 6 m crown) is stouter than the thesis's model must have been: its
  dead-weight displacement is about a quarter of the thesis's 13.5 mm, and its factor of safety
  several times larger. Both the factor of safety and, through the Charles law's n = 16, the
  lifetimes depend strongly on the outline (a thinner arch with narrower feet gave a smaller
  factor: see the sensitivity line above; a related outline at 2 m grains, `taichi-rock run arch
  --srm --resolution 2 --set foot_width_m=6 --set crown_thickness_m=4 --set end_height_m=10`,
  gave 36.7 in a probe run, so the resolution matters about as much as the outline). `--set outline_csv=FILE` takes a digitised outline.
- **No outline of the parametric family reaches the thesis's dead-weight displacement or its
  factor of safety (session 11, measured).** Sessions before guessed from two outlines that an
  outline about four times as highly stressed would land near the thesis's factor (their
  factor x displacement products, 135 and 152 mm, were near the thesis's 7.0 x 13.5 mm = 95 mm).
  Nine outlines at 1.5 m grains (the thesis's block edge, fan zones, seed 0) say otherwise:

  | crown thickness / foot width / end height (m) | grains | area (m^2) | dead-weight displacement, crown / quarter span (mm) | factor of safety [bracket] | failure location (centroid) |
  |---|---|---|---|---|---|
  | 6 / 20 / 14 (default) | 352 | 1731 | 3.37 / 1.31 | 43.3 [43.31, 43.38] | x = 94 m, y = 11 m (right shoulder) |
  | 4 / 20 / 14 | 319 | 1608 | 3.03 / 1.22 | - | - |
  | 3 / 20 / 14 | 316 | 1547 | 2.74 / 1.21 | - | - |
  | 2.5 / 20 / 14 | 310 | 1516 | 2.57 / 1.21 | - | - |
  | 2 / 20 / 14 | 301 | 1485 | 2.35 / 1.23 | - | - |
  | 3 / 12 / 10 | 233 | 1104 | 3.88 / 2.34 | - | - |
  | 4 / 6 / 8 | 202 | 896 | 5.94 / 3.68 | 27.1 [27.06, 27.13] | x = 17 m, y = 10 m (left foot) |
  | 5 / 4 / 6 | 189 | 827 | 7.52 / 4.46 | - | - |
  | 3 / 4 / 6 | 143 | 661 | 5.06 / 4.33 | 30.0 [29.94, 30.00] | x = 118 m, y = 9 m (right foot) |

  - A thinner crown makes the crown move *less* (6 -> 2 m: 3.37 -> 2.35 mm): the parabolic
    outline is close to the funicular of its own weight, so the crown works in compression, and
    thinning it takes weight off. Narrow feet and low ends make it move more, up to 7.5 mm,
    still half of the thesis's 13.5 mm.
  - The factor of safety stays 27-43, and the failure starts at a foot or shoulder, not at the
    thinnest part (the thesis: "the thinnest part is detached"). The product rule does not hold
    (4 / 6 / 8: 27.1 x 5.94 mm = 161 mm).
  - The 1.5 m grains give 43.3 on the default outline, the 3 m `coarse` grains 41.6: the
    resolution is not the cause.
  - The model's stiffness at this scale is the block's own (E = 55.7 GPa from K_b 27.3, G_b
    24.0 GPa of Table 3.1; at 1.5 m grains the contacts' 2.96e13 Pa/m is nearly rigid), the
    same input as the thesis's. A displacement 2-4 x larger under the same weight and modulus
    needs a shape that carries its weight in bending, e.g. a thin ribbon that departs from the
    funicular. Such a shape would also explain a factor near 7 (tension from bending at
    J_T / 7 = 2.3 MPa). That is a reading of the numbers, not a test: without Fig. 5.1 the
    outline can only come from the user (`--set outline_csv=FILE`).
  - Commands: `taichi-rock run arch --srm --resolution 1.5 --set crown_thickness_m=T --set
    foot_width_m=F --set end_height_m=E` (the displacement-only rows with `--set srm_f_start=2
    --set srm_f_max=2.01`); 34-87 s per SRM search, 40-58 s per displacement row, beside other
    runs.
- **Lifetimes scale with the stress to the power n_I = 16, and this arch's are geologically long
  (session 14).** Earlier pages stopped every lifetime run at 1e13 s and reported censored
  bounds. With the limit at 1e60 s (`--t-max`, the series default now) every a0 collapses:
  6.68e14, 6.01e16, 6.66e22 and 9.23e24 s for a0 = 45.6, 22.8, 4.56, 2.28 mm (coarse, seed 0;
  `taichi-rock run arch --lifetime --resolution coarse --set a0_mean_m=A --set t_max_s=1e60`,
  37-260 s each), monotone over ten decades as the thesis's are over eight. Each is 4e10 to 3e12
  times the thesis's value, and that offset is what the stress level predicts: the Charles
  velocity goes with K^16, so a contact stress x times lower lives x^16 longer, and the factor of
  safety ratio 41.6 / 7.0 = 5.9 gives 5.9^16 = 2.4e12. The ratios between successive a0 are 90,
  1.1e6 and 139 (thesis 40, 4.7e4, 102; a0^(1 - n/2) at a frozen stress would give 128, 7.8e4,
  128). Read physically, the default arch does not creep to failure: even the shortest lifetime
  is 21 million years. The same outline question as for the factor of safety decides the
  absolute values.
- **Resolution.** The thesis resolution (1.5 m grains, 0.465 m zones: 352 grains, 36,911 zones,
  4,231 sub-contacts for the default outline) is available (`--resolution thesis`) but was not run
  for this page: it steps at 0.89 ms a step here (measured over 2,000 steps, shared machine) against
  about 0.05 ms at `coarse`, and the gravity equilibrium at `coarse` already needs about 1.3e5 steps
  (more on a finer mesh), so one SRM search would take half an hour or more (an estimate, not
  measured). The series runs
  `coarse` (3 m grains, fan zones). The thesis's own counts do not fit its outline with this
  code's Voronoi grains: a 1.5 m grain covers about 4.9 m^2 here (352 grains in 1,731 m^2), so
  1209 blocks would need about 5,900 m^2, more than the 132 m x 28 m bounding box (3,696 m^2); and
  ~5 zones per block does not go with 0.465 m zones in 1.5 m blocks (about 100 here). "Edge
  length" may mean something else in UDEC's Voronoi generator; the block size is not reproduced.
- **SRM criterion.** Quasi-static relaxation after a strength reduction converges slowly where
  contacts fail progressively; a stable trial with a few new cracks can need 10^5 steps to
  reach a ratio of 1e-5. The trial criterion therefore uses 1e-4 (`srm_equilibrium_ratio`)
  within `srm_steps`; the failed trials near the bracket fail dozens to hundreds of contacts
  and keep moving, the stable ones settle with a handful (table above).
"""


def time_cli(cmd, out):
    """Wall time of one ``taichi-rock`` command line (seconds), run in this process."""
    import shlex
    from taichi_rock.cli import main as cli
    t0 = time.time()
    rc = cli(shlex.split(cmd)[1:] + ["--out", str(out), "--quiet"])
    if rc != 0:
        raise RuntimeError(f"{cmd} returned {rc}")
    return time.time() - t0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scenarios.arch_series", description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", default="coarse")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--t-max", type=float, default=1e60)
    p.add_argument("--out", default="results/arch")
    p.add_argument("--doc", default="docs/arch.md")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--cli-times", default=None, help="JSON file {command: seconds} of measured CLI wall times")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="arch option for every run")
    a = p.parse_args(argv)
    from taichi_rock.cli import _parse_sets
    extra = _parse_sets(a.set)
    t0 = time.time()
    out = pathlib.Path(a.out)
    common = dict(rock="coconino", seed=a.seed, resolution=a.resolution)
    specs = [RunSpec("arch", options={**extra, "mode": "srm"}, name="srm", **common)]
    specs += [RunSpec("arch", options={**extra, "mode": "lifetime", "a0_mean_m": a0 * 1e-3, "t_max_s": a.t_max,
                                       "checkpoint_every_s": 0.0}, name=f"lifetime_a0_{a0:g}mm", **common)
              for a0 in A0_MM]
    specs.append(RunSpec("arch", options={**extra, **SLENDER, "mode": "srm"}, name="srm_slender", **common))
    rows = run_sweep(specs, n_workers=a.workers, out_root=out, table=str(out / "runs.csv"))
    bad = [r for r in rows if r["status"] == "failed"]
    if bad:
        raise SystemExit(f"runs failed: {[(r['run'], r['error']) for r in bad]}")
    srm, lives, slender = rows[0], rows[1:1 + len(A0_MM)], rows[-1]
    doc = pathlib.Path(a.doc)
    fig = doc.parent / "figures"
    from viz import plots, render
    pics = [("lifetime vs a0", plot_lifetimes(lives, fig / "arch_lifetime_vs_a0.png")),
            ("monitoring displacement vs time", plot_displacements(
                [(a0, out / f"lifetime_a0_{a0:g}mm") for a0 in A0_MM], fig / "arch_displacements.png")),
            ("SRM trials", plots.srm_trials(out / "srm", fig / "arch_srm_trials.png"))]
    r = render.render_folder(out / "srm")
    import shutil
    for key in ("peak", "stages"):
        if key in r:
            dst = fig / f"arch_srm_{key}.png"
            shutil.copyfile(r[key], dst)
            pics.append((f"SRM {'failure at the smallest failed F' if key == 'peak' else 'trials, crack patterns'}",
                         str(dst)))
    cli_times = []
    if a.cli_times:
        cli_times = list(json.loads(pathlib.Path(a.cli_times).read_text()).items())
    pics = [(t, str(pathlib.Path(p).resolve().relative_to(doc.parent.resolve()))) for t, p in pics]
    path = write_doc(doc, srm, lives, pics, a, time.time() - t0, cli_times, slender)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

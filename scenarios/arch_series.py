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
FUNICULAR = {"spring_height_m": 0.0, "end_height_m": 14.0}  # outline sensitivity: the default before session 18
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
    pos, zero = (~c) & (t > 0), (~c) & (t <= 0)
    if pos.any():
        ax.loglog(a[pos], t[pos], "ko", label="this model")
    if zero.any():  # collapse without waiting (critical cracks at the start): drawn at the axis floor
        floor = 0.1 * min([*THESIS_LIFETIME_S.values(), *t[t > 0]])
        ax.loglog(a[zero], np.full(int(zero.sum()), floor), "kv", mfc="none",
                  label="this model, collapse at t = 0 (drawn at the floor)")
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
        if not keep.any():  # collapsed without waiting: no point on a log time axis
            ax.plot([], [], " ", label=f"a0 = {a0:g} mm: collapse at t = 0 (no curve)")
            continue
        for k, style in (("crown_displacement_m", "-"), ("quarter_left_displacement_m", ":")):
            ax.semilogx(c["time_s"][keep], c[k][keep] * 1e3, style, color=colour,
                        label=f"a0 = {a0:g} mm, {k.split('_displacement')[0].replace('_', ' ')}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("displacement (mm)")
    ax.legend(fontsize=6)
    return _save(fig, png)


def _fmt(v, censored=False):
    return "-" if v is None else (f"> {v:.3g}" if censored else f"{v:.3g}")


def write_doc(doc, srm, lives, pictures, a, wall, cli_times, funicular=None):
    lo, hi = srm["fos_bracket"]
    L = []
    L.append("# Landscape arch: factor of safety and lifetime (thesis Section 5.2)\n")
    runs = [srm, *lives] + ([funicular] if funicular else [])
    L.append(f"Regenerate with `python -m scenarios.arch_series --resolution {a.resolution} --out {a.out} "
             f"--doc {a.doc}` (the runs' own wall times add up to {sum(r['wall_time_s'] for r in runs):.0f} s on "
             "this 2-core machine, two runs at a time: upper bounds; finished runs in the output folder are "
             "reused). Scenario `arch` (`scenarios/arch.py`; its docstring states the "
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
    if funicular:
        sl, sh = funicular["fos_bracket"]
        L.append(f"Sensitivity to the outline (same resolution): the near-funicular outline of the sessions "
                 f"before 18, intrados down to the ground, outer faces {FUNICULAR['end_height_m']:g} m (`--set "
                 f"spring_height_m=0 --set end_height_m={FUNICULAR['end_height_m']:g}`): factor of safety "
                 f"{funicular['factor_of_safety']:.3g} (stable {sl:.4g}, failed {sh:.4g}), dead-weight crown "
                 f"displacement {funicular['dead_weight_monitor_displacement_m']['crown'] * 1e3:.2f} mm.\n")
    L.append("## Pictures\n")
    for title, p in pictures:
        L.append(f"![{title}]({p})\n")
    L.append("## Wall times (this machine, 2 cores, two runs at a time: upper bounds)\n")
    L.append("| command | wall time |")
    L.append("|---|---|")
    for cmd, sec in cli_times:
        L.append(f"| `{cmd}` | {sec} |")
    times = ", ".join(f"{r['wall_time_s']:.0f}" for r in runs)
    L.append(f"| this series: SRM, 4 lifetimes, near-funicular SRM (runs' own wall times, 2 Dask workers at once) | "
             f"{times} s |")
    L.append("")
    L.append(NOTES)
    doc = pathlib.Path(doc)
    doc.parent.mkdir(parents=True, exist_ok=True)
    io.atomic_write_text(doc, "\n".join(L) + "\n")
    return doc


NOTES = """## What does not agree, and why

- **The outline is the unknown, and it decides the answers (sessions 18, 19).** Stevens (1985)
  and Fig. 5.1 are not in the text; only "132 m long, 28 m maximum height" and "about 4 blocks
  across the thinnest section" are. Until session 17 the default was a near-funicular parabolic
  arch whose intrados reaches the ground (`--set spring_height_m=0 --set end_height_m=14`): it
  carries its weight in compression, moved 3.3 mm under its own weight (thesis 13.5 mm) and stood
  to a factor of 41.6, and no outline of that family came near (session 11: nine outlines,
  2.4-7.5 mm, factors 27-43). The default is now a ribbon on two abutments, the shape of the
  Landscape Arch in the thesis's photograph: the intrados springs from the feet's vertical inner
  faces at `spring_height_m`, so the 6 m crown spans the 92 m opening as a flat, bending ribbon.
  The springing height is a choice, made on the thesis's two numbers at its block size (table
  below: 1.5 m grains, fan zones, the trial cap below). Session 18 chose 16 m on seed 0 alone.
  Session 19 ran three tessellations (seeds 0, 1, 2) at 16, 17 and 18 m and moved the default to
  **17 m**, the nearest to both numbers by the same rule (the larger of the two ratios to the
  thesis, factor and displacement, smallest): 16 m: factor mean 11.7 (8.59, 13.72, 12.72) and
  16.0 mm, 1.67 x and 1.19 x the thesis; **17 m: 9.24 (9.66, 8.84, 9.22) and 18.8 mm, 1.32 x and
  1.39 x**; 18 m: 6.28 (6.34, 6.66, 5.84) and 22.8 mm, 0.90 x and 1.69 x. No springing of this
  family matches both at once (factor x displacement 143-187 mm in the three-seed means, 95 mm
  in the thesis). The 17 m ribbon also scatters least over the tessellations (-4 % to +5 % of its
  mean; 16 m: -27 % to +17 %), and its failure starts in the ribbon (centroids of the sub-contacts
  failed at the smallest failed factor: x = 78, 52, 71 m, y = 14-17 m), not at the feet. The
  factor does not fall with the springing seed by seed: seed 0 stands to 8.59 at 16 m and 9.66
  at 17 m. `--set outline_csv=FILE` takes a digitised outline.

  | springing / outer faces (m) | grains | area (m^2) | dead-weight crown displacement (mm) | factor of safety [bracket], seed 0; seeds 1, 2; mean | failure centroid at the smallest failed F (failed sub-contacts), seed 0 | SRM wall (s) |
  |---|---|---|---|---|---|---|
  | 0 / 14 (default before session 18) | 352 | 1731 | 3.37 | 43.3 [43.31, 43.38] (the same with session 11's fixed 100,000-step cap) | x = 76 m, y = 16 m (session 11: x = 94 m, y = 11 m) | 245 |
  | 12 / 20 | 328 | 1627 | 9.34 | 18.6 [18.56, 18.63] | x = 81 m, y = 20 m (445) | 450 |
  | 16 / 20 (default in session 18) | 305 | 1504 | 16.0 (16.2, 15.9) | 8.59 [8.56, 8.63]; 13.72, 12.72; mean 11.7 | x = 38 m, y = 15 m (154) | 350 (344, 334) |
  | **17 / 20 (default)** | 307 | 1473 | 19.0 (18.4, 18.9) | **9.66 [9.63, 9.69]; 8.84, 9.22; mean 9.24** | x = 78 m, y = 14 m (386) | 409 (383, 350) |
  | 18 / 20 | 294 | 1443 | 22.7 (22.8, 22.8) | 6.34 [6.31, 6.38]; 6.66, 5.84; mean 6.28 | x = 53 m, y = 16 m (101) | 283 (282, 255) |
  | 19 / 20 | 298 | 1412 | 27.8 | 5.22 [5.19, 5.25] | x = 49 m, y = 16 m (72) | 340 |
  | thesis | 1209 blocks | - | about 13.5 | about 7.0 | "the thinnest part is detached" | - |

  Commands: `taichi-rock run arch --srm --resolution 1.5 --set spring_height_m=S --seed N` (end
  height 20 m is the default); the 17 and 18 m runs went two at a time on the two cores, the others
  alone. The gravity equilibrium stopped at its 400,000-step cap at an unbalanced ratio above its
  1e-5 target in the 19 m row (1.6e-5) and in seed 1 of 17 m (7.5e-5) and of 18 m (2.6e-5).
- **The SRM trial cap was too short on fine meshes (found and changed in session 18).** A trial
  used to fail if it had not reached equilibrium within a fixed 100,000 steps. On the ribbon at
  1.5 m grains the stable trials near the factor need 530,000-566,000 steps (the gravity
  equilibrium itself 391,800-400,000), so the fixed cap failed stable trials: springing 12 m at
  1.5 m grains gave 6.97 with 100,000 steps (seeds 1 and 2: 7.47, 7.72), 15.97 with 400,000 and
  18.59 with the cap now used by default, twice the gravity equilibrium's step count (798,400;
  `srm_relaxation_times`, at least 100,000; `srm_steps` still sets a fixed cap). With it the two
  sides of the bracket differ plainly: F = 18.5625 settled after 531,600 steps with 188 newly
  failed sub-contacts and 2.56 mm beyond the equilibrated state; F = 18.625 ran the whole cap with
  445 and 23.9 mm. Traced trial by trial (displacement of the monitoring points every 50,000
  steps): F = 16 slows from 0.58 to 0.08 mm per 50,000 steps and settles at 566,200; F = 20 still
  moves a steady ~1.5 mm per 50,000 steps after 800,000 (421 failed); F = 28 accelerates to
  ~20 mm per 50,000. The near-funicular arch gives 41.59 at `coarse` and 43.34 at 1.5 m with either
  cap (its stable trials near the factor settle within ~27,000 steps at `coarse`).
- **Resolution.** The ribbon is 6 m thick at the crown: two grains at `coarse` (3 m), four at
  1.5 m, as the thesis has. On the 17 m ribbon, over seeds 0, 1, 2, `coarse` gives factors of
  16.47 (16.03 in session 29's strict rerun, table above), 16.84, 15.84 (mean 16.4; 16.6, 15.8, 16.0 mm dead weight; 41-64 s each) and 1.5 m 9.66,
  8.84, 9.22 (mean 9.24; 18.4-19.0 mm); on the 16 m ribbon `coarse` gave 16.84, 14.53, 18.53 and
  1.5 m 8.59, 13.72, 12.72. The factor drops by 44 % (16 m: 30 %) from the quick resolution to the
  thesis's block size, and `coarse` hardly tells the springings apart, so the 1.5 m figure is the
  one to set beside the thesis's 7.0; `coarse` is the one-minute run. **With the thesis's 0.465 m
  zones as well** (`taichi-rock run arch --srm --resolution thesis`, seed 0, session 22: the same
  307 grains of 1.5 m, 32,207 zones, 19,814 nodes, 3,529 sub-contacts) the factor of safety is
  **7.16 [7.125, 7.1875]**, against the thesis's "about 7.0" (+2 %); the same tessellation with
  fan zones gave 9.66 (an interpretation, not isolated by a run: with fan zones a grain deforms as
  a few stiff triangles, with 0.465 m zones it bends and concentrates stress at its contacts, as
  the thesis's blocks do). Dead-weight crown displacement 19.2 mm (fan zones 19.0; thesis about
  13.5); the gravity equilibrium stopped at its 400,000-step cap at an unbalanced ratio of 4.8e-5
  (target 1e-5). Trials: F = 2, 4, 6, 7, 7.125 stable; 8, 7.5, 7.25, 7.1875 failed, each by
  running its whole 800,000-step cap (none ran away). At the smallest failed F, 310 sub-contacts
  failed, all in tension: 75 in the middle of the span (x = 52-79 m, y = 21.6-25.0 m: bending
  cracks rising from the intrados at 22 m, where the ribbon is thinnest; the thesis: "the thinnest
  part is detached"), 132 at the shoulders where the ribbon meets the feet, and 103 along the base
  of the feet (centroid of all x = 67.7 m, y = 15.6 m; picture in
  Pictures). 4.26 million steps, 3,443 s wall on one core with other jobs on the other. The thesis's own counts do not
  fit its outline with this code's Voronoi grains: a 1.5 m grain covers about 4.9 m^2 here, so
  1209 blocks would need about 5,900 m^2, more than the 132 m x 28 m bounding box (3,696 m^2);
  "edge length" may mean something else in UDEC's Voronoi generator.
- **Lifetimes follow the stress level (n_I = 16).** On the near-funicular arch (factor 41.6) every
  lifetime was 4e10-3e12 times the thesis's (6.68e14 to 9.23e24 s at `coarse`), as
  (41.6 / 7.0)^16 = 2.4e12 predicts. On the 17 m ribbon at `coarse` (table above) the lifetimes
  span 12 decades, monotone in a0, and each of the four lies within a factor of 0.008-20 of the
  thesis's: 128 s, 1.79e5 s, 1.72e11 s and 6.31e13 s against 1.62e4, 6.55e5, 3.07e10 and
  3.15e12 s (session 29, strict floating point; the fast-math build of sessions 18-24 gave 72 s,
  1.72e5, 1.69e11 and 6.69e13 s from the same seed, and the comparisons below with the `coarse`
  default quote those); the curve is steeper than the thesis's (the long cracks live shorter, the short ones
  longer). On the 16 m ribbon at `coarse` (session 18) sixteen contacts were critical (K >= K_c)
  with a0 = 45.6 mm when creep started and the arch collapsed without waiting (0 s); 22.8, 4.56
  and 2.28 mm gave 185 s, 1.23e10 s and 1.06e13 s. **At 1.5 m grains, the thesis's block size,
  the 17 m ribbon** (seed 0, one run each, `taichi-rock run arch --lifetime --resolution 1.5 --set
  a0_mean_m=A`, two runs at a time) lives **91 s, 1.46e4 s, 4.45e9 s and 2.47e11 s** for a0 =
  45.6, 22.8, 4.56 and 2.28 mm (thesis 1.62e4, 6.55e5, 3.07e10, 3.15e12 s; 106-346 creep steps,
  6.4-16.4 million mechanical steps, 410-1,021 s wall each): monotone over 9.4 decades, every one
  shorter than the thesis's (180 x at 45.6 mm, 45 x at 22.8, 7 x at 4.56, 13 x at 2.28), although this
  tessellation's factor of safety (9.66) is above the thesis's 7.0. In session 18 at 1.5 m the
  16 m ribbon collapsed at once with a0 = 45.6 mm (0 s) and lived 1.53e11 s with 2.28 mm; the
  12 m ribbon (factor 18.6) lived 8,939 s and 1.71e15 s. **At the thesis's resolution (0.465 m
  zones, seed 0, session 22; `taichi-rock run arch --lifetime --resolution thesis --set
  a0_mean_m=A`)** the two long-crack arches do not wait: creep starts with 369 (a0 = 45.6 mm) and
  135 (22.8 mm) sub-contacts already critical (K >= K_c), and failures cascade with no time
  passing: a0 = 45.6 mm collapsed after 0.058 s (thesis 1.62e4 s; 50 creep steps, 3.4 million
  steps, 2,307 s wall; 1,828 of 3,529 sub-contacts failed, 968 in tension; crown 19.2 -> 80.4 mm),
  and a0 = 22.8 mm collapsed after **1.52 s** (thesis 6.55e5 s; 148 creep steps, 9.2 million
  steps, run in three segments over sessions 22-23 with `--resume`, about 2 h of wall beside
  other runs; 1,401 failed, 848 in tension; the crown moved 19.4 -> 192 mm, the run-away limit of
  10 x its creep-start value, after falling apart slowly from t = 0). Two
  differences from the thesis that may explain it (neither isolated by a run): the sub-contacts at
  0.465 m zones average 0.32 m here, against the thesis's 0.465 m contacts, so the mean a0 held at
  45.6 mm gives a crack ratio C = 0.285 instead of its 0.196; and the finer zones concentrate
  tension at the contacts (at F = 7.16 the peak contact tension is about J_T / F = 16 / 7.16 = 2.2
  MPa, where a crack longer than (K_Ic / 2.2 MPa)^2 / pi = 23 mm is critical at once). The runs
  checkpoint every 300 s and continue with `--resume DIR`. The lifetimes, through n_I = 16, are
  the most sensitive of the three results to the outline, and no one outline of this family gives
  the factor, the displacement and the lifetimes of the thesis together.
- **Which stress intensity (session 23).** Eq. 4.6 as printed reads K_Ii = sigma_mi sqrt(pi a_i
  / 2) sin^2 beta_i, and Sec. 5.2.3 K_Ii = sigma_i sqrt(pi a_i / 2): in both places a 2 stands
  under the root, as in Tada et al.'s formula for a crack through the middle of the contact, whose
  half-length is a_i / 2. SPEC-NOTES reconstructs K_Ii = sigma_i sqrt(pi a_i) by analogy, and this
  code uses that by default (every figure above). `--set law_overrides=K_crack_length_factor=0.5`
  gives the printed form: K is lower by sqrt(2), a crack must be twice as long to be critical, and
  under frozen stress a contact lives at least 2^(n_I / 2) = 256 x longer (`tests/test_creep.py`).
  Measured with it (seed 0; `taichi-rock run arch --lifetime --resolution R --set a0_mean_m=A
  --set law_overrides=K_crack_length_factor=0.5`), a0 = 45.6, 22.8, 4.56, 2.28 mm, against the
  default and the thesis (1.62e4, 6.55e5, 3.07e10, 3.15e12 s):
  - `coarse`: 1.24e5, 6.56e7, 1.25e14 and 1.48e17 s (default 72 s, 1.72e5, 1.69e11, 6.69e13 s;
    58-148 s wall each): 7.6 to 4.7e4 x the thesis's;
  - 1.5 m grains: **1,120 s, 7.80e6, 4.27e11 and 1.40e14 s** (default 91 s, 1.46e4, 4.45e9,
    2.47e11 s; 259-350 creep steps, 808-1,067 s wall each, two at a time): 0.07, 12, 14 and 44 x
    the thesis's, against 0.006, 0.02, 0.14 and 0.08 x with the default. The mean distance from
    the thesis in decades falls from 1.46 to 1.26. At 45.6 mm the gain is only 12 x, not 256 x:
    the default's run fails 427 sub-contacts at t = 0, so its arch is falling before any time
    passes, and the printed form's 66;
  - thesis resolution, a0 = 45.6 mm: 176 sub-contacts fail in the first creep step (default: 369)
    and the failures still cascade with no time passing: 572 had failed at t = 0 after 627 s wall,
    where I stopped the run (the default's run failed 1,815 at t = 0 and collapsed at 0.058 s);
  - thesis resolution, a0 = 22.8 mm: 55 sub-contacts fail in the first creep step (default: 135)
    and 254 at t = 0; then the arch goes on failing with time passing, unlike the default's
    (which collapsed after 1.52 s): when I stopped the run after 3,433 s wall it stood at
    t = 50.7 s with 606 failed and the crown at 54.3 mm (run-away limit 194 mm; thesis lifetime
    6.55e5 s). It checkpoints every 300 s: `taichi-rock run arch --resume
    results/arch_centre/thesis_a0_0.0228` continues it (the folder exists on this machine only).
  - what is critical when creep starts at the thesis resolution (stresses of the creep-start
    snapshot `vtu/snap_0000_contacts.vtu` of the default 45.6 mm run, a0 redrawn 200 times; these
    counts reproduce the first creep steps' 369, 176 and 135 within 6 %): at a0 = 45.6 mm 350
    sub-contacts with the default, 112 of them by K_I >= K_Ic and the rest by K_II >= K_IIc; the
    printed form 174 (75 by K_I). The Mode-II ones rest on K_IIc = 0.502 MPa m^0.5, Lee's lab
    value assumed for the contacts (the thesis's Charles set states none), and 92 % of them are in
    compression,
    where a real crack's faces would be closed. With K_IIc = 0.95 (the thesis's UDEC value) 156
    (default) and 86 (printed) would be critical, with 1.58 (Ko 2008) 116 and 75. At 22.8 mm: 138
    (66 by K_I), printed 62 (39). So even without the Mode-II ones, tens of contacts are critical in
    tension before any time passes: the normal stress of a sub-contact reaches 6.2 MPa in tension
    (36 above 3 MPa, 173 above 1 MPa; J_T = 16 MPa), and at 6.2 MPa a crack longer than (K_Ic /
    6.2 MPa)^2 / pi = 2.9 mm is critical (5.8 mm with the printed form).

  The printed form moves the long-crack lifetimes towards the thesis's and the short-crack ones
  away from it: the curve gets steeper (11.1 decades from 45.6 to 2.28 mm at 1.5 m, default 9.4,
  thesis 8.3). Neither reading gives the thesis's four lifetimes at any resolution tried, so the
  default stays, and the option is there to compare.
- **Eq. 4.6's inclination (session 24).** Eq. 4.6 as printed also carries the crack's
  inclination: for a contact in tension and shear, sigma_m = |F| / (L - a) acts on a crack
  inclined at sin beta = F_n / |F|, and K_I = sigma_m sqrt(pi a / 2) sin^2 beta, K_II = sigma_m
  sqrt(pi a / 2) sin beta cos beta (Tada et al.'s inclined crack): both stress intensities of the
  other readings times sin beta. `--set law_overrides=mixed_mode_inclination=1` adds it (pure
  tension and compression, Eq. 4.4's pure mode II, are unchanged; K_II falls to 0 as the normal
  stress goes to 0+, the printed formula's own discontinuity), and
  `--set law_overrides=K_crack_length_factor=0.5,mixed_mode_inclination=1` is Eq. 4.6 and
  Sec. 5.2.3 as printed throughout. `tests/test_creep.py` checks the kernel against Eq. 4.6 and,
  under frozen stress, a lifetime ratio of exactly (|F| / F_n)^n_I (4.35 at 3 MPa tension and
  2 MPa shear). Measured (seed 0; a0 = 45.6, 22.8, 4.56, 2.28 mm; thesis 1.62e4, 6.55e5, 3.07e10,
  3.15e12 s):
  - `coarse`, the inclination alone: 1,631 s, 7.83e6, 1.77e12 and 6.11e15 s (108-178 s wall
    each; default 72 s, 1.72e5, 1.69e11, 6.69e13 s); at 1.5 m grains, a0 = 45.6 mm, 40.7 s
    (default 91 s; 1,019 s wall): the inclination alone lengthens one arch's life and shortens
    the other's, as the crack path changes;
  - `coarse`, fully printed: 9.95e9, 3.90e10, 1.09e16 and 1.60e19 s (183-252 s wall each),
    4.8 to 6.7 decades above the thesis's; the 45.6 mm arch has doubled its largest monitoring
    displacement by 1.53e6 s and then stands, damaged, for 3.8 decades more before the
    collapse criterion calls it;
  - 1.5 m grains, fully printed: **1.13e4 s** (272 creep steps, 1,087 s wall; thesis 1.62e4 s),
    **2.94e7 s** (380 creep steps, 1,668 s), **> 3.3e13 s** at 4.56 mm (stopped after 1,555 s wall
    at creep step 322 with the crown at 90 mm, run-away at 189 mm; checkpointed) and **1.02e17 s**
    (418 creep steps, 1,998 s): 0.70, 45, > 1,080 and 3.3e4 x the thesis's. The first is the
    closest any reading has come at 45.6 mm, but the curve is steeper still than with the
    printed root alone (13.0 decades from 45.6 to 2.28 mm against the thesis's 8.3), and
    the mean distance from the thesis, at least 2.3 decades, is larger than the default's 1.46;
  - how long a damaged arch counts as standing matters as much as the law: at 1.5 m the largest
    monitoring displacement triples at 1,840 s, 1.15e6, 6.41e11 and 2.98e14 s (0.11, 1.8, 21 and
    95 x the thesis's), while the collapse criterion (an unsettled jump of 0.2 x, or 10 x the
    creep-start displacement) comes 0.8 to 2.5 decades later. The thesis does not state its
    criterion (Sec. 5.2.3 gives the lifetimes and the displacement curves of Fig. 5.3b-d), so this
    is a sensitivity, not a fit;
  - thesis resolution, a0 = 45.6 mm, fully printed: 171 sub-contacts fail in the first creep
    step (printed root alone 176, default 369) and the failures go on cascading with no time
    passing: 838 had failed at t = 0 after 2,213 s wall (36 creep steps; crown 19.5 mm after
    the first, 34.8 mm then; beside another run), where I stopped it (checkpointed; the
    default's run collapsed at 0.058 s);
  - what the inclination changes is not the first failures: at the creep-start snapshot of the
    `coarse` arch (428 sub-contacts, 141 in tension and shear, median sin beta 0.92, 10th
    percentile 0.37; a0 proportional to the contact length, mean 45.6 mm, no random draw) the
    same 12 (K_I) and 10 (K_II) sub-contacts are critical with and without it, and the nine
    shortest a0 / v change by under 1.4 x. So it acts later, as the load moves onto other
    contacts while the arch cracks (not traced contact by contact).

  So every reading tried puts the four lifetimes in the right order at `coarse` and 1.5 m, and
  none gives the thesis's four at any resolution: the default stays, and the options are there
  to compare.
- **SRM criterion.** Quasi-static relaxation after a strength reduction converges slowly where
  contacts fail progressively. The trial criterion uses an unbalanced force ratio of 1e-4
  (`srm_equilibrium_ratio`, with no contact failing in the last 100 steps) within the cap above,
  or a monitoring point running away (5 x its dead-weight displacement).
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
    specs.append(RunSpec("arch", options={**extra, **FUNICULAR, "mode": "srm"}, name="srm_funicular", **common))
    rows = run_sweep(specs, n_workers=a.workers, out_root=out, table=str(out / "runs.csv"))
    bad = [r for r in rows if r["status"] == "failed"]
    if bad:
        raise SystemExit(f"runs failed: {[(r['run'], r['error']) for r in bad]}")
    srm, lives, funicular = rows[0], rows[1:1 + len(A0_MM)], rows[-1]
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
    thesis_pic = fig / "arch_thesis_srm_peak.png"  # rendered from the session-22 run (not rerun here: ~1 h)
    if thesis_pic.exists():
        pics.append(("SRM failure at the smallest failed F at the thesis's resolution (0.465 m zones, seed 0)",
                     str(thesis_pic)))
    cli_times = []
    if a.cli_times:
        cli_times = list(json.loads(pathlib.Path(a.cli_times).read_text()).items())
    pics = [(t, str(pathlib.Path(p).resolve().relative_to(doc.parent.resolve()))) for t, p in pics]
    path = write_doc(doc, srm, lives, pics, a, time.time() - t0, cli_times, funicular)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

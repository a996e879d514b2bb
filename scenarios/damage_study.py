"""Damage indices and crack thresholds of finished runs beside the thesis (issue #7, item 3).

Regenerate with

    python -m scenarios.damage_study --runs /tmp/cmp/runs/coarse --doc docs/damage.md --figures docs/figures

(several ``--runs`` folders may be given, e.g. a coarse and a thesis-resolution one; runs are
grouped by folder name without the seed, so each resolution gets its own rows). Nothing is
simulated: every folder with ``summary.json`` and ``curves.csv`` is read, folders without
``summary.json`` (runs still going) are skipped.

Per run (thesis Sections 3.5.1-3.5.4):

* compression tests (ucs, triaxial): ``taichi_rock.analysis.cli_analyse.analyse`` on the
  results folder (what ``taichi-rock analyse DIR`` computes: Dn, DW, DE, crack initiation from
  failed contacts and from the lateral strain, damage acceleration as the break of Dn(s1),
  volumetric reversal);
* disc tests (brazilian, cstbd): the same threshold functions of
  ``taichi_rock.analysis.thresholds`` with the load P [N/m] in place of the axial stress (the
  thesis reports P/Pmax), Dn from ``taichi_rock.analysis.damage.contact_damage_index``.

Per group of seeds: mean +- sample sd, beside the thesis's UDEC values and the lab values of
``taichi_rock/labdata``. For the Kirchberg II triaxial tests, Dn, the failed fraction of all
contacts and DW are read at common axial stress levels
(``taichi_rock.analysis.confinement``) to check "higher confinement, less damage at the same
axial stress".
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import pathlib
import re
import statistics

import numpy as np

from taichi_rock import io
from taichi_rock.analysis import cli_analyse, confinement, damage, thresholds

from .platen_test import UNSTABLE_AFTER_PEAK

LABDATA = pathlib.Path(__file__).resolve().parent.parent / "taichi_rock" / "labdata"
OK_STOPS = ("post-peak drop", "post-peak strain")


def peak_reached(stopped_by) -> bool:
    """Whether a run showed its peak: it stopped after it, or went unstable only after it."""
    return stopped_by in OK_STOPS or str(stopped_by).startswith(UNSTABLE_AFTER_PEAK)

DEFAULT_LEVELS_MPA = (150.0, 200.0, 250.0, 300.0, 400.0)
ROCK_NAMES = {"ldb": "LdB granite", "coconino": "Coconino sandstone", "kirchberg": "Kirchberg II granite"}
ORDER = {("ldb", "ucs"): 0, ("ldb", "brazilian"): 1, ("ldb", "cstbd"): 2, ("coconino", "ucs"): 3,
         ("coconino", "brazilian"): 4, ("coconino", "cstbd"): 5, ("kirchberg", "ucs"): 6,
         ("kirchberg", "triaxial"): 7, ("kirchberg", "brazilian"): 8, ("kirchberg", "cstbd"): 9}

# metric key -> (label, UDEC observable, lab observable)
METRICS = {
    "ci_ratio": ("CI / peak (failed contacts)", "crack_initiation_ratio", "crack_initiation_stress_ratio"),
    "ci_lat_ratio": ("CI / peak (lateral strain)", None, "crack_initiation_stress_ratio"),
    "cd_ratio": ("CD / peak (Dn break)", "damage_acceleration_ratio", "crack_damage_stress_ratio"),
    "rev_ratio": ("vol. reversal / peak", None, "crack_damage_stress_ratio"),
    "dn_ci": ("Dn at CI", "damage_Dn_at_crack_initiation", None),
    "dn_cd": ("Dn at CD", "damage_Dn_at_acceleration", None),
    "dn_rev": ("Dn at vol. reversal", "damage_Dn_at_volumetric_reversal", None),
    "dw_rev": ("DW at vol. reversal", None, "damage_DW_at_volumetric_reversal"),
    "de_rev": ("DE at vol. reversal", None, "damage_DE_at_volumetric_reversal"),
    "de_peak": ("DE at peak", None, "damage_DE_at_peak"),
}


# --------------------------------------------------------------------- reading runs
def group_id(folder_name):
    """Folder name without its seed: ``ucs_coconino_s1_coarse`` -> ``ucs_coconino_coarse``."""
    return re.sub(r"_s\d+_", "_", folder_name, count=1)


def discover(roots):
    """Finished results folders (summary.json and curves.csv) under each root, sorted; and skipped ones."""
    found, skipped = [], []
    for root in roots:
        root = pathlib.Path(root)
        for d in sorted(p for p in root.iterdir() if p.is_dir()):
            if (d / "summary.json").exists() and (d / "curves.csv").exists():
                found.append(d)
            else:
                skipped.append(d)
    return found, skipped


def _thr(t):
    """A Threshold or its dict -> dict."""
    return t.as_dict() if hasattr(t, "as_dict") else dict(t)


def _finite(v):
    return v is not None and isinstance(v, (int, float)) and math.isfinite(v)


def analyse_run(folder):
    """Thresholds and damage indices of one results folder (see the module docstring).

    Returns a dict: identification (group, rock, scenario, seed, resolution, s3_pa, theta_deg,
    alpha, stopped_by, n_subcontacts), ``peak`` (Pa or N/m), ``excluded`` (reason or None),
    ``metrics`` {metric key: value or None}, ``thresholds`` {name: Threshold dict} and, for
    compression tests, ``series`` (pre-peak s1, Dn, failed fraction, DW).
    """
    folder = pathlib.Path(folder)
    s = io.read_summary(folder)
    o = s.get("options", {})
    scen = s["scenario"]
    run = {"path": str(folder), "group": group_id(folder.name), "rock": s["rock"], "scenario": scen,
           "seed": int(s.get("seed", 0)), "resolution": s.get("resolution", "?"),
           "s3_pa": float(s.get("confining_pa", o.get("confining_pa", 0.0)) or 0.0),
           "theta_deg": o.get("theta_deg"), "alpha": o.get("alpha"), "stopped_by": s.get("stopped_by"),
           "platen_friction_deg": float(o.get("platen_friction_deg", 0.0) or 0.0),
           "n_subcontacts": s.get("n_subcontacts"), "excluded": None, "metrics": {k: None for k in METRICS},
           "thresholds": {}, "series": None}
    compression = scen in ("ucs", "triaxial")
    run["peak"] = float(s["peak_stress_pa"]) if compression else float(s["peak_load_n_per_m"])
    if not peak_reached(run["stopped_by"]):
        run["excluded"] = (f"stopped_by = {run['stopped_by']!r}: no peak before the run ended (strain limit "
                           f"{o.get('max_axial_strain', '?')}); the 'peak' is the last sample")
        return run
    m = run["metrics"]
    if compression:
        data, curves, summary = cli_analyse.load_results_folder(folder)
        result, series = cli_analyse.analyse(data)
        th = result["thresholds"]
        at = result["damage_at"]
        run["thresholds"] = th
        ci, cil, cd, rev = (th.get(k, {}) for k in ("crack_initiation_failures", "crack_initiation_lateral_strain",
                                                    "crack_damage_damage_index", "volumetric_reversal"))
        m["ci_ratio"] = ci.get("fraction_of_peak") if ci.get("found") else None
        m["ci_lat_ratio"] = cil.get("fraction_of_peak") if cil.get("found") else None
        m["cd_ratio"] = cd.get("fraction_of_peak") if cd.get("found") else None
        m["rev_ratio"] = rev.get("fraction_of_peak") if rev.get("found") else None
        m["dn_ci"] = at.get("crack_initiation_failures", {}).get("Dn")
        m["dn_cd"] = at.get("crack_damage_damage_index", {}).get("Dn")
        m["dn_rev"] = at.get("volumetric_reversal", {}).get("Dn")
        m["dw_rev"] = at.get("volumetric_reversal", {}).get("DW")
        m["de_rev"] = at.get("volumetric_reversal", {}).get("DE")
        m["de_peak"] = at.get("peak", {}).get("DE")
        run["rev_at_peak"] = bool(rev.get("found") and rev.get("index") == result["peak_index"])
        nsub = float(s.get("n_subcontacts") or np.nan)
        ipk = result["peak_index"]
        nc = np.asarray(data["failed_contacts"], float)[: ipk + 1]
        run["nc_peak"] = int(nc[-1])
        run["series"] = {"axial_stress_pa": series["axial_stress_pa"], "Dn": series["Dn"],
                         "failed_fraction": nc / nsub, "DW": series["DW"], "rev_index": rev.get("index")}
        run["elastic"] = result["elastic_constants"]
    else:
        c = io.read_curves(folder / "curves.csv")
        load = np.asarray(c["load_n_per_m"], float)
        nc = np.asarray(c["failed_tension"], float) + np.asarray(c["failed_shear"], float)
        ipk = int(np.argmax(load))
        dn = damage.contact_damage_index(nc[: ipk + 1], ipk)
        run["nc_peak"] = int(nc[ipk])
        ci = thresholds.crack_initiation_from_failures(load, nc)
        cd = thresholds.crack_damage_from_damage_index(load, dn, ci.index if ci.found else 0)
        run["thresholds"] = {"crack_initiation_failures": _thr(ci), "crack_damage_damage_index": _thr(cd)}
        m["ci_ratio"] = ci.fraction_of_peak if ci.found else None
        m["cd_ratio"] = cd.fraction_of_peak if cd.found else None
        m["dn_ci"] = float(dn[ci.index]) if ci.found else None
        m["dn_cd"] = float(dn[cd.index]) if cd.found else None
    for k, v in m.items():
        m[k] = float(v) if _finite(v) else None
    return run


# --------------------------------------------------------------------- references
def read_table(name):
    with open(LABDATA / name, newline="") as fh:
        return list(csv.DictReader(fh))


def _match(row, rock, test, s3_pa=None, theta_deg=None, alpha=None):
    """Same rock and test; s3_pa, theta_deg, alpha equal where both the row and the run give them."""
    if row["rock"] != rock or row["test"] != test:
        return False
    for col, val, tol in (("s3_pa", s3_pa, 1.0), ("theta_deg", theta_deg, 0.05), ("alpha", alpha, 1e-3)):
        cell = row.get(col)
        if cell in ("", None) or val is None:
            continue
        if abs(float(cell) - float(val)) > tol:
            return False
    return True


def references(rock, test, s3_pa=None, theta_deg=None, alpha=None, tables=None):
    """{observable: [(value, label)]} of the UDEC and lab tables for one test.

    Rows with an empty s3_pa / theta_deg / alpha match any; a lab row with an empty s3_pa for a
    triaxial test is the thesis's average over the confining pressures (labelled so).
    """
    tables = tables or {"UDEC": read_table("thesis_udec_results.csv"), "lab": read_table("thesis_lab_data.csv")}
    out = {}
    for kind, rows in tables.items():
        for r in rows:
            if not _match(r, rock, test, s3_pa, theta_deg, alpha):
                continue
            src = "UDEC" if kind == "UDEC" else (r["source"].split(";")[-1].strip().split(" (")[0] or "lab")
            if test == "triaxial" and r.get("s3_pa") in ("", None):
                src += ", mean of 10/20/30 MPa"
            out.setdefault(r["observable"], []).append((float(r["value"]), kind, src))
    return out


# --------------------------------------------------------------------- aggregation
def mean_sd(values):
    """(mean, sd, n) of the finite values; sd NaN below two values, mean NaN for none."""
    v = [float(x) for x in values if _finite(x)]
    if not v:
        return float("nan"), float("nan"), 0
    return statistics.mean(v), (statistics.stdev(v) if len(v) > 1 else float("nan")), len(v)


def fmt_ms(values, scale=1.0, digits=3, of=None):
    """'mean +- sd' of the finite values (scaled), with '(k/n)' when some are missing."""
    m, sd, n = mean_sd(values)
    if n == 0:
        return "not found" if of else "-"
    g = lambda x, d: f"{x:.0f}" if abs(x) >= 10 ** d else f"{x:.{d}g}"  # noqa: E731  (no 1.5e+03)
    txt = g(m * scale, digits) if n == 1 else f"{g(m * scale, digits)} +- {g(sd * scale, 2)}"
    if of is not None and n < of:
        txt += f" ({n}/{of})"
    return txt


def build_groups(runs):
    """{group id: [runs]} ordered by rock/test, then variant, then resolution."""
    groups = {}
    for r in runs:
        groups.setdefault(r["group"], []).append(r)

    def key(g):
        r = groups[g][0]
        return (ORDER.get((r["rock"], r["scenario"]), 99), r["resolution"] != "coarse", r["resolution"],
                r["s3_pa"], float(r["theta_deg"] or 0.0), g)
    return {g: sorted(groups[g], key=lambda r: r["seed"]) for g in sorted(groups, key=key)}


def group_label(r):
    name = {"ucs": "UCS", "triaxial": "triaxial", "brazilian": "Brazilian", "cstbd": "CSTBD"}[r["scenario"]]
    extra = ""
    if r.get("platen_friction_deg"):
        extra = f" platen friction {r['platen_friction_deg']:g} deg"
    if r["scenario"] == "triaxial":
        extra += f" s3={r['s3_pa'] / 1e6:g} MPa"
    elif r["scenario"] == "cstbd":
        extra += f" theta={float(r['theta_deg']):g} deg"
        if r.get("alpha") not in (None, 0.3):
            extra += f" alpha={float(r['alpha']):g}"
    return f"{r['rock']} {name}{extra} [{r['resolution']}]"


def group_refs(r, tables):
    return references(r["rock"], r["scenario"], r["s3_pa"], r["theta_deg"] if r["scenario"] == "cstbd" else None,
                      r["alpha"] if r["scenario"] == "cstbd" else None, tables)


def _ref_txt(refs, obs, kind, with_source=True):
    if obs is None:
        return "-"
    rows = [(v, src) for v, k, src in refs.get(obs, []) if k == kind]
    if not rows:
        return "-"
    return "; ".join(f"{v:.3g}" + ("" if src == "UDEC" or not with_source else f" [{src}]") for v, src in rows)


# --------------------------------------------------------------------- confinement check
def dw_noise_floor(runs):
    """Largest |DW| of a negative pre-peak DW sample over the included triaxial runs (true DW >= 0)."""
    vals = [float(-np.nanmin(r["series"]["DW"])) for r in runs if r["scenario"] == "triaxial"
            and r["excluded"] is None and r["series"] is not None and np.isfinite(r["series"]["DW"]).any()]
    return max([0.0] + vals)


def confinement_study(runs, levels_pa, measures=("Dn", "failed_fraction", "DW"), atol=None, include_ucs=False):
    """{measure: [ConfinementVerdict per level]} over the included triaxial runs (paired by seed).

    atol : {measure: tie tolerance} (default 0 for all); include_ucs : add the UCS runs as s3 = 0.
    """
    atol = atol or {}
    scen = ("triaxial", "ucs") if include_ucs else ("triaxial",)
    tri = [r for r in runs if r["scenario"] in scen and r["excluded"] is None and r["series"] is not None]
    out = {}
    for meas in measures:
        out[meas] = []
        for lv in levels_pa:
            by = {}
            for r in tri:
                se = r["series"]
                by.setdefault(r["s3_pa"], {})[r["seed"]] = confinement.value_at_stress(se["axial_stress_pa"],
                                                                                       se[meas], lv)
            out[meas].append(confinement.confinement_verdict(by, lv, atol.get(meas, 0.0)))
    return out


def ucs_reference(runs, levels_pa, measures=("Dn", "failed_fraction", "DW")):
    """{measure: [(mean, sd, n) per level]} of the included UCS runs (s3 = 0), for context."""
    u = [r for r in runs if r["scenario"] == "ucs" and r["excluded"] is None and r["series"] is not None]
    return {meas: [mean_sd([confinement.value_at_stress(r["series"]["axial_stress_pa"], r["series"][meas], lv)
                            for r in u]) for lv in levels_pa] for meas in measures}


# --------------------------------------------------------------------- figures
def plot_confinement(tri_runs, ucs_runs, levels_pa, png):
    """Dn and failed fraction of all contacts against axial stress, one colour per confinement."""
    from viz.plots import _save, plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4), dpi=150)
    s3s = sorted({r["s3_pa"] for r in tri_runs})
    colours = {s3: f"C{i}" for i, s3 in enumerate(s3s)}
    smax = max([float(np.max(r["series"]["axial_stress_pa"])) for r in tri_runs] + [1.0])
    grid = np.linspace(0.0, smax, 300)
    for a, meas, ylab in ((ax[0], "Dn", "Dn = Nc / Nc,max (peak)"),
                          (ax[1], "failed_fraction", "failed contacts / all contacts")):
        for r in ucs_runs:
            se = r["series"]
            a.plot(se["axial_stress_pa"] / 1e6, se[meas], "-", color="0.6", lw=0.7,
                   label="s3 = 0 (UCS), per seed" if r is ucs_runs[0] else None)
        for s3 in s3s:
            rs = [r for r in tri_runs if r["s3_pa"] == s3]
            for r in rs:
                se = r["series"]
                a.plot(se["axial_stress_pa"] / 1e6, se[meas], "-", color=colours[s3], lw=0.6, alpha=0.6)
                k = se.get("rev_index")
                if k is not None:
                    a.plot([se["axial_stress_pa"][k] / 1e6], [se[meas][k]], "o", color=colours[s3], ms=4,
                           mfc="none")
            vals = np.array([confinement.values_at_stresses(r["series"]["axial_stress_pa"], r["series"][meas], grid)
                             for r in rs])
            ok = np.all(np.isfinite(vals), axis=0)
            a.plot(grid[ok] / 1e6, vals[:, ok].mean(axis=0), "-", color=colours[s3], lw=2.0,
                   label=f"s3 = {s3 / 1e6:g} MPa, mean of {len(rs)} seeds")
        for lv in levels_pa:
            a.axvline(lv / 1e6, color="0.8", lw=0.7, ls=":")
        a.set_xlabel("axial stress s1 (MPa)")
        a.set_ylabel(ylab)
        a.set_ylim(bottom=-0.02)
    ax[0].set_title("Kirchberg II triaxial, pre-peak (o = volumetric reversal)", fontsize=9)
    ax[1].set_title("same, not normalised at the peak", fontsize=9)
    ax[0].legend(fontsize=7)
    return _save(fig, png)


def plot_thresholds(groups, tables, png):
    """CI ratio, CD ratio (and volumetric reversal), Dn at CD / reversal: this program vs UDEC vs lab.

    Groups whose runs were all excluded are drawn with their reference values only.
    """
    from viz.plots import plt
    rows = list(groups.items())
    fig, ax = plt.subplots(1, 3, figsize=(12, 0.42 * len(rows) + 2.0), dpi=150, sharey=True)
    y = np.arange(len(rows))[::-1]
    panels = ((ax[0], (("ci_ratio", "k", "o"), ("ci_lat_ratio", "0.5", "s")), "crack initiation / peak"),
              (ax[1], (("cd_ratio", "k", "o"), ("rev_ratio", "0.5", "s")), "damage acceleration / peak"),
              (ax[2], (("dn_cd", "k", "o"), ("dn_rev", "0.5", "s")), "Dn at damage acceleration"))
    labels = {"ci_ratio": "this program: failed contacts (CI) / Dn break (CD)",
              "ci_lat_ratio": "this program: lateral strain (CI) / volumetric reversal (CD)"}
    handles = {}
    for yi, (g, rs) in zip(y, rows):
        used = [r for r in rs if r["excluded"] is None]
        refs = group_refs(rs[0], tables)
        for a, mets, _ in panels:
            for j, (mk, col, mark) in enumerate(mets):
                m, sd, n = mean_sd([r["metrics"][mk] for r in used])
                if n:
                    h = a.errorbar([m], [yi + 0.12 * (1 - 2 * j)], xerr=[0 if n < 2 else sd], fmt=mark, color=col,
                                   ms=4, capsize=2)
                    handles.setdefault(labels[("ci_ratio", "ci_lat_ratio")[j]], h)
                for kind, obs, c, mk2 in (("UDEC", METRICS[mk][1], "C3", "x"), ("lab", METRICS[mk][2], "C0", "D")):
                    if obs is None or (j == 1 and kind == "lab" and METRICS[mets[0][0]][2] == obs):
                        continue
                    for v, k, _src in refs.get(obs, []):
                        if k == kind:
                            (h,) = a.plot([v], [yi], mk2, color=c, ms=6, mfc="none" if mk2 == "D" else None)
                            handles.setdefault("UDEC (thesis)" if kind == "UDEC" else "lab (as quoted in the thesis)",
                                               h)
    for a, _, title in panels:
        a.set_title(title, fontsize=9)
        a.set_xlim(-0.02, 1.05)
        a.grid(axis="x", color="0.9")
    ax[0].set_yticks(y)
    ax[0].set_yticklabels([group_label(rs[0]) + ("" if any(r["excluded"] is None for r in rs) else
                                                 " (excluded: no peak)") for _, rs in rows], fontsize=7)
    ax[0].set_xlabel("s / s_peak or P / P_max")
    ax[1].set_xlabel("s / s_peak or P / P_max")
    ax[2].set_xlabel("Dn")
    fig.legend(list(handles.values()), list(handles.keys()), loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    png = pathlib.Path(png)  # not viz.plots._save: its tight_layout() would put the figure legend over the axes
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)
    plt.close(fig)
    return str(png)


# --------------------------------------------------------------------- document
VERDICT_WORDS = {"holds": "holds", "holds weakly": "holds weakly (ties)", "partly": "partly (not monotone)",
                 "no difference": "no difference", "does not hold": "does not hold", "no data": "no data"}
MEASURE_NAMES = {"Dn": "Dn = Nc / Nc,max (thesis Eq. 3.25, normalised at each test's own peak)",
                 "failed_fraction": "Nc / N (failed over all (sub)contacts of the model, not normalised)",
                 "DW": "DW = U_D / U_D,max (Eq. 3.19)"}


def _threshold_tables(groups, tables):
    n_of = lambda rs: sum(r["excluded"] is None for r in rs)  # noqa: E731
    t1 = ["| test | seeds used | peak (this) | peak UDEC / lab | CI / peak (failed contacts) | UDEC | lab "
          "| CI / peak (lateral strain) | CD / peak (Dn break) | UDEC | lab | vol. reversal / peak |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    t2 = ["| test | Dn at CI | UDEC | Dn at CD | UDEC | Dn at vol. reversal | UDEC |", "|---|---|---|---|---|---|---|"]
    for g, rs in groups.items():
        used = [r for r in rs if r["excluded"] is None]
        n = n_of(rs)
        lab = group_label(rs[0])
        refs = group_refs(rs[0], tables)
        R = lambda k, kind: _ref_txt(refs, METRICS[k][1 if kind == "UDEC" else 2], kind)  # noqa: E731
        if not used:
            pk = fmt_ms([r["peak"] for r in rs], 1e-6, 4)
            pref = " / ".join("; ".join(f"{v / 1e6:.4g}" for v, kk, _ in refs.get("peak_axial_stress", [])
                                        if kk == k) or "-" for k in ("UDEC", "lab")) + " MPa"
            x = "excluded"
            t1.append(f"| {lab} | 0/{len(rs)} (stopped_by {rs[0]['stopped_by']}) | no peak ({pk} MPa at the strain "
                      f"limit or at the stop) | {pref} | {x} | {R('ci_ratio', 'UDEC')} | {R('ci_ratio', 'lab')} | {x} | {x} | "
                      f"{R('cd_ratio', 'UDEC')} | {R('cd_ratio', 'lab')} | {x} |")
            t2.append(f"| {lab} | {x} | {R('dn_ci', 'UDEC')} | {x} | {R('dn_cd', 'UDEC')} | {x} | "
                      f"{R('dn_rev', 'UDEC')} |")
            continue
        comp = used[0]["scenario"] in ("ucs", "triaxial")
        if comp:
            pk = fmt_ms([r["peak"] for r in used], 1e-6) + " MPa"
            pref = " / ".join(
                "; ".join(f"{v / 1e6:.4g}" for v, kk, _ in refs.get("peak_axial_stress", []) if kk == k) or "-"
                for k in ("UDEC", "lab")) + " MPa"
        else:
            pk = fmt_ms([r["peak"] for r in used], 1e-3, 4) + " kN/m"
            pref = "-"
        M = lambda k: fmt_ms([r["metrics"][k] for r in used], of=n)  # noqa: E731
        t1.append(f"| {lab} | {n}/{len(rs)} | {pk} | {pref} | {M('ci_ratio')} | {R('ci_ratio', 'UDEC')} | "
                  f"{R('ci_ratio', 'lab')} | {M('ci_lat_ratio') if comp else 'n/a'} | {M('cd_ratio')} | "
                  f"{R('cd_ratio', 'UDEC')} | {R('cd_ratio', 'lab')} | {M('rev_ratio') if comp else 'n/a'} |")
        t2.append(f"| {lab} | {M('dn_ci')} | {R('dn_ci', 'UDEC')} | {M('dn_cd')} | {R('dn_cd', 'UDEC')} | "
                  f"{M('dn_rev') if comp else 'n/a'} | {R('dn_rev', 'UDEC')} |")
    return "\n".join(t1), "\n".join(t2)


def _triaxial_table(groups, tables):
    lines = ["| test | seeds | vol. reversal / peak | (s1 - s3)/(peak - s3) | Dn | UDEC Dn | DW | lab DW "
             "| DE | lab DE | DE at peak | lab DE at peak | DE < Dn < DW (seeds) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g, rs in groups.items():
        used = [r for r in rs if r["excluded"] is None and r["scenario"] == "triaxial"]
        if not used:
            continue
        refs = group_refs(used[0], tables)
        M = lambda k: fmt_ms([r["metrics"][k] for r in used], of=len(used))  # noqa: E731
        dev = fmt_ms([r["thresholds"]["volumetric_reversal"]["deviatoric_fraction_of_peak"] for r in used])
        order = sum(1 for r in used if all(_finite(r["metrics"][k]) for k in ("de_rev", "dn_rev", "dw_rev"))
                    and r["metrics"]["de_rev"] < r["metrics"]["dn_rev"] < r["metrics"]["dw_rev"])
        lines.append(f"| {group_label(used[0])} | {len(used)} | {M('rev_ratio')} | {dev} | {M('dn_rev')} | "
                     f"{_ref_txt(refs, METRICS['dn_rev'][1], 'UDEC')} | {M('dw_rev')} | "
                     f"{_ref_txt(refs, METRICS['dw_rev'][2], 'lab', False)} | {M('de_rev')} | "
                     f"{_ref_txt(refs, METRICS['de_rev'][2], 'lab', False)} | {M('de_peak')} | "
                     f"{_ref_txt(refs, METRICS['de_peak'][2], 'lab', False)} | {order}/{len(used)} |")
    return "\n".join(lines)


def _confinement_tables(study, ucs_ctx, levels_pa):
    out = []
    for meas, verdicts in study.items():
        if not verdicts:
            continue
        tol = verdicts[0].atol
        s3s = sorted({s for v in verdicts for s in v.confining_pa})
        head = "| s1 (MPa) | s3 = 0 (UCS, context) | " + " | ".join(f"s3 = {s / 1e6:g} MPa" for s in s3s) + \
               " | verdict (means) | seeds: strictly / weakly falling |"
        title = f"**{MEASURE_NAMES[meas]}**" + (f" (differences <= {tol:.3g} are ties: the noise floor)" if tol else "")
        lines = [title, "", head, "|" + "---|" * (len(s3s) + 4)]
        for i, v in enumerate(verdicts):
            cells = []
            for s in s3s:
                if s in v.confining_pa:
                    j = v.confining_pa.index(s)
                    cells.append(f"{v.mean[j]:.3g}" + (f" +- {v.sd[j]:.2g}" if v.n[j] > 1 else "") +
                                 ("" if v.n[j] == 3 else f" (n={v.n[j]})"))
                else:
                    cells.append("not reached")
            m0, sd0, n0 = ucs_ctx[meas][i]
            c0 = "not reached" if n0 == 0 else f"{m0:.3g}" + (f" +- {sd0:.2g}" if n0 > 1 else "")
            lines.append(f"| {levels_pa[i] / 1e6:g} | {c0} | " + " | ".join(cells) +
                         f" | **{VERDICT_WORDS[v.verdict]}** | {v.seeds_strict} / {v.seeds_weak} of {v.seeds_paired} |")
        out.append("\n".join(lines))
    return "\n\n".join(out)


def _notes(runs, groups, study, tables, skipped, levels_pa=()):
    notes = []
    exc = [r for r in runs if r["excluded"]]
    for g in dict.fromkeys(r["group"] for r in exc):
        rs = [r for r in exc if r["group"] == g]
        pk = ", ".join(f"{r['peak'] / 1e6:.0f}" if r["scenario"] in ("ucs", "triaxial") else f"{r['peak'] / 1e3:.0f}"
                       for r in rs)
        unit = "MPa" if rs[0]["scenario"] in ("ucs", "triaxial") else "kN/m"
        ref = references(rs[0]["rock"], rs[0]["scenario"], tables=tables).get("peak_axial_stress", [])
        reft = "; ".join(f"{v / 1e6:.4g} MPa ({k})" for v, k, _ in ref)
        notes.append(f"**Excluded: {group_label(rs[0])}, {len(rs)} run(s).** {rs[0]['excluded']}. The 'peaks' "
                     f"({pk} {unit}) are the stress at the last sample"
                     + (f", against {reft}" if reft else "") +
                     ". Every index here is normalised at the peak and every threshold is a fraction of it, so "
                     "no threshold or damage index is reported for these runs"
                     + (", and Section 3.5.1 for LdB (UDEC 0.42 / 0.79, lab 0.39 / 0.75) is not checked here"
                        if (rs[0]["rock"], rs[0]["scenario"]) == ("ldb", "ucs") else "")
                     + "; why the model does not fail is not analysed on this page.")
    rev_pk = [r for r in runs if r.get("rev_at_peak") and not r["excluded"]]
    if rev_pk:
        notes.append("Volumetric reversal at the peak itself (no dilation before the peak) in: "
                     + ", ".join(f"{group_label(r)} seed {r['seed']}" for r in rev_pk) + ".")
    tri = [r for r in runs if r["scenario"] == "triaxial" and not r["excluded"]]
    if tri:
        by = {}
        for r in tri:
            by.setdefault(r["s3_pa"], []).append(r["peak"])
        ref = {}
        for k in ("UDEC", "lab"):
            for row in tables[k]:
                if row["rock"] == "kirchberg" and row["test"] == "triaxial" and row["observable"] == \
                        "peak_axial_stress" and row["s3_pa"]:
                    ref.setdefault(float(row["s3_pa"]), {})[k] = float(row["value"])
        parts = []
        for s3 in sorted(by):
            m = statistics.mean(by[s3])
            rr = ref.get(s3, {})
            parts.append(f"{s3 / 1e6:g} MPa: {m / 1e6:.0f} MPa (UDEC {rr.get('UDEC', float('nan')) / 1e6:.0f}, "
                         f"lab {rr.get('lab', float('nan')) / 1e6:.0f})")
        lo_pk = min(r["peak"] for r in tri)
        above = [f"{lv / 1e6:g}" for lv in levels_pa if lv >= lo_pk]
        notes.append("Kirchberg triaxial peaks here against the thesis's: " + "; ".join(parts) + ". "
                     + ("Every stress level of the confinement check lies below every peak here. " if not above else
                        f"The levels {', '.join(above)} MPa are above some peaks (those runs give no value). ")
                     + "Where the peaks differ this much from the thesis's, the same s1 is a different fraction of "
                     "the peak here and there: the levels compare these runs with each other, not with the "
                     "thesis's curves at the same s1.")
        nus = [(r, r["elastic"]["poisson_ratio"]) for r in tri]
        bad = [f"s3 = {r['s3_pa'] / 1e6:g} MPa seed {r['seed']} (nu' = {nu:.2f})" for r, nu in nus if nu > 0.5]
        if bad:
            notes.append("DW depends on U_E, hence on the E', nu' fitted by `energy.elastic_constants_from_curve` "
                         "over 10-50 % of the peak deviatoric stress. In " + ", ".join(bad) + " that window "
                         "already contains dilatant damage, U_E is overestimated and U_D (so DW) goes negative "
                         "before the reversal.")
        pts = [(v.level_pa, s3, seed, x) for v in study.get("DW", []) for s3, d in v.values.items()
               for seed, x in d.items()]
        neg = [q for q in pts if q[3] < 0]
        if neg:
            tol = study["DW"][0].atol
            quiet = [f"{v.level_pa / 1e6:g}" for v in study["DW"] if v.verdict == "no difference"]
            notes.append(f"DW < 0 at {len(neg)} of the {len(pts)} (level, s3, seed) points of the confinement "
                         f"table; its noise floor (most negative pre-peak DW) is {tol:.3g}. "
                         + (f"At {', '.join(quiet)} MPa DW is within that floor of zero at every pressure: the "
                            "stress-strain curves show no measurable dissipation there and DW cannot test the "
                            "claim at those levels (Dn and Nc / N can)." if quiet else ""))
        de_big = [r for r in tri if _finite(r["metrics"]["de_rev"]) and r["metrics"]["de_rev"] > 1]
        if de_big:
            notes.append("DE > 1 at the volumetric reversal in " + ", ".join(
                f"s3 = {r['s3_pa'] / 1e6:g} MPa seed {r['seed']} ({r['metrics']['de_rev']:.2f})" for r in de_big) +
                ": the windowed tangent modulus is negative there (a local stress drop when a group of contacts "
                "fails in a coarse model), so DE at single samples is noisy; the thesis's DE comes from the "
                "smooth Eq. 3.17 fit of lab curves.")
    nf = [(r, k) for r in runs if not r["excluded"] for k in ("cd_ratio",) if r["metrics"][k] is None]
    if nf:
        notes.append("The Dn break (damage acceleration) was not found in " + ", ".join(
            f"{group_label(r)} seed {r['seed']}" for r, _ in nf) +
            ": no two-segment fit with a steeper second segment; such runs are left out of the CD means "
            "(the count is shown as k/n).")
    small = []
    for g, rs in groups.items():
        used = [r for r in rs if r["excluded"] is None and r.get("nc_peak") is not None]
        if used:
            lo, hi = min(r["nc_peak"] for r in used), max(r["nc_peak"] for r in used)
            if lo < 100:
                small.append(f"{group_label(used[0])} {lo}-{hi} (of {used[0]['n_subcontacts']})")
    if small:
        notes.append("Resolution: Dn moves in steps of 1/Nc,max, and the crack-initiation criterion (growth by "
                     "max(1, ceil(0.5 %)) of the pre-peak count, thesis 'a') fires at the first contact failure "
                     "whenever Nc,max < 200. Failed contacts at the peak (Nc,max) were below 100: "
                     + "; ".join(small) + ". In the disc tests with a handful of pre-peak failures one failure "
                     "moves Dn by 0.1-0.5 and Dn at CI / CD is a count of one or two contacts, not a curve value; "
                     "at this resolution these entries are not comparable with the thesis's 0.009-0.02.")
    if skipped:
        notes.append(f"{len(skipped)} folder(s) without summary.json (runs not finished) were skipped: "
                     + ", ".join(p.name for p in skipped) + ".")
    return notes


def _summary(runs, study):
    """A few data-driven headline lines."""
    out = []
    for meas in ("Dn", "failed_fraction", "DW"):
        vs = study.get(meas, [])
        if vs:
            held = [f"{v.level_pa / 1e6:g}" for v in vs if v.verdict in ("holds", "holds weakly")]
            where = ("every level" if len(held) == len(vs) else
                     (f"{', '.join(held)} MPa only" if held else "no level"))
            out.append(f"{MEASURE_NAMES[meas].split(' (')[0]}: less damage at higher confinement at {where} ("
                       + ", ".join(f"{v.level_pa / 1e6:g} MPa: {v.verdict}, seeds {v.seeds_strict}/{v.seeds_weak}"
                                   f" of {v.seeds_paired}" for v in vs) + "; seeds = strictly/weakly falling).")
    tri = [r for r in runs if r["scenario"] == "triaxial" and not r["excluded"]]
    ok = [r for r in tri if all(_finite(r["metrics"][k]) for k in ("de_rev", "dn_rev", "dw_rev"))
          and r["metrics"]["de_rev"] < r["metrics"]["dn_rev"] < r["metrics"]["dw_rev"]]
    if tri:
        dn = mean_sd([r["metrics"]["dn_rev"] for r in tri])
        out.append(f"Dn at the volumetric reversal, all triaxial runs: {dn[0]:.2f} +- {dn[1]:.2f} (UDEC mean 0.13); "
                   f"the thesis's ordering DE < Dn < DW there holds in {len(ok)} of {len(tri)} runs.")
    exc = sorted({group_label(r) for r in runs if r["excluded"]})
    if exc:
        out.append("Excluded (no peak before the run ended): " + ", ".join(exc) + ".")
    return "\n".join(f"- {x}" for x in out)


def build_doc(runs, groups, study, ucs_ctx, levels_pa, figures, roots, skipped, tables, study0=None, argv_txt=""):
    t1, t2 = _threshold_tables(groups, tables)
    verdict_lines = []
    for meas, vs in study.items():
        verdict_lines.append(f"- {MEASURE_NAMES[meas]}: " + "; ".join(
            f"{v.level_pa / 1e6:g} MPa **{VERDICT_WORDS[v.verdict]}** (seeds {v.seeds_strict}/{v.seeds_weak} of "
            f"{v.seeds_paired} strictly/weakly)" for v in vs))
    for meas, vs in (study0 or {}).items():
        verdict_lines.append(f"- with s3 = 0 (UCS) added, {MEASURE_NAMES[meas].split(' (')[0]}: " + "; ".join(
            f"{v.level_pa / 1e6:g} MPa {VERDICT_WORDS[v.verdict]}" + (f" ({v.note})" if v.note else "")
            for v in vs))
    doc = f"""# Damage indices and crack thresholds (thesis Sections 3.5.1-3.5.4)

Generated by `python -m scenarios.damage_study {argv_txt}`
from finished runs ({len(runs)} results folders, {sum(r['excluded'] is None for r in runs)} used); nothing was
simulated for this page. Values are mean +- sample standard deviation over the seeds (Voronoi seeds 0..n-1),
"(k/n)" where a threshold was found in only k of n runs. UDEC and lab values are the thesis's, from
`taichi_rock/labdata/thesis_udec_results.csv` and `thesis_lab_data.csv`.

## Summary

{_summary(runs, study)}

## Method

Every quantity is computed by the existing analysis functions; this page only collects them.

- **Dn** = Nc / Nc,max (Eq. 3.25, `damage.contact_damage_index`): failed (sub)contacts, tension plus shear,
  over their number at the peak load. **DW** = U_D / U_D,max (Eq. 3.19) with U_D = U_F - U_E from the
  stress-strain curve in the 2D plane-strain form (`energy.energy_densities`, E' and nu' fitted over 10-50 % of
  the peak deviatoric stress). **DE** = 1 - E_T / E_T0 (Eq. 3.20) with a windowed least-squares tangent modulus
  and E_T0 its pre-peak maximum (`damage.tangent_modulus`, `damage.reference_modulus`).
- **Crack initiation, CI** (thesis 'a'): the first sample at which the failed-contact count has grown by
  max(1, ceil(0.5 % of its growth up to the peak)) (`thresholds.crack_initiation_from_failures`). For the
  compression tests also the lateral-strain method (first sustained departure of the lateral strain from its
  linear fit over 10-30 % of the peak deviatoric stress, `thresholds.crack_initiation_from_lateral_strain`),
  which is how Eberhardt et al. (1999) measured the lab's 0.39.
- **Damage acceleration, CD** (thesis 'c'): the break of a continuous two-segment line fitted by least squares
  to Dn against the load between CI and the peak, the second segment steeper
  (`thresholds.crack_damage_from_damage_index`).
- **Volumetric reversal** (thesis 'C1-C3' for triaxial tests; Eberhardt's crack damage stress): the maximum of
  the compaction-positive volumetric strain axial - lateral (2D) before the peak
  (`thresholds.volumetric_reversal`).
- Ratios are to the peak: s1 / s1,peak for compression tests (as the thesis's sigma/sigma_c and the triaxial
  'C' points), P / Pmax for disc tests, where the load P [N/m] replaces the stress in the same functions. For
  triaxial tests the deviatoric fraction (s1 - s3)/(s1,peak - s3) is given too.
- Compression runs go through `cli_analyse.load_results_folder` (axial strain corrected for the penalty
  platen springs) and `cli_analyse.analyse`, i.e. exactly what `taichi-rock analyse DIR` reports.
- Only the pre-peak samples are used. Runs that never showed a peak (`stopped_by = max_axial_strain`, or
  unstable before the peak) are excluded (below); a run that went unstable only after its peak is used.
- **Confinement check**: for each Kirchberg II triaxial run, Dn, Nc / N (failed over all contacts, which is
  not normalised at the test's own peak; one seed has the same mesh, hence the same N, at every pressure) and DW are read at common axial stresses s1 by linear interpolation
  at the first upward crossing on the pre-peak curve (`confinement.value_at_stress`); the means per confining
  pressure are then classified by `confinement.confinement_verdict`: *holds* = the mean falls strictly from
  10 to 20 to 30 MPa; *holds weakly* = never rises, with ties; *partly* = 30 MPa below 10 MPa but not
  monotone; *does not hold* otherwise. The same seed has the same grain geometry at every pressure, so the
  counts of seeds whose own values fall strictly / weakly are given as a paired check. True DW is never
  negative, so the most negative pre-peak DW of any triaxial run is taken as DW's noise floor and DW
  differences up to it count as ties (Dn and Nc / N are counts: no tolerance).
  Dn is normalised by each test's own Nc,max, and a more confined specimen reaches a higher peak with more
  failed contacts, so a lower Dn at the same s1 partly follows from the normalisation; Nc / N is the
  unconfounded measure.

## Thresholds: stress ratios

{t1}

## Damage index Dn at the thresholds

{t2}

## Triaxial tests (Kirchberg II): at the volumetric reversal and at the peak

The thesis: Dn = 0.12 / 0.11 / 0.16 at the reversal (mean 0.13, UDEC); lab (Tan 2013, means over 10/20/30 MPa)
DW = 0.22 and DE = 0.09 at the reversal, DE = 0.67 at the peak; and "DE < Dn < DW at the damage acceleration
point" (Section 3.5.4). The last column counts the runs in which that ordering holds at the reversal.

{_triaxial_table(groups, tables)}

## Higher confinement, less damage at the same axial stress?

{_confinement_tables(study, ucs_ctx, levels_pa)}

Verdict per stress level (means over seeds, 10 -> 20 -> 30 MPa; the s3 = 0 column is context only):

{chr(10).join(verdict_lines)}

## Figures

![Dn against axial stress, three confinements]({figures['confinement']})

*Left: Dn against s1 for s3 = 10/20/30 MPa (thin: seeds, thick: mean where all seeds have a value; circles:
volumetric reversal; grey: UCS). Right: failed contacts over all contacts, not normalised at the peak. Dotted:
the stress levels of the table.*

![Threshold comparison]({figures['thresholds']})

*Crack initiation, damage acceleration and Dn at damage acceleration: this program (black: mean +- sd over the
seeds by the failed-contact / Dn-break method; grey: lateral strain / volumetric reversal), the thesis's UDEC
(red x) and lab (blue diamond).*

## Notes: what does not hold or cannot be said

""" + "\n".join(f"- {n}" for n in _notes(runs, groups, study, tables, skipped, levels_pa)) + "\n"
    return doc


# --------------------------------------------------------------------- main
def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scenarios.damage_study", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", nargs="+", default=["/tmp/cmp/runs/coarse"],
                   help="folders of finished results folders (several allowed)")
    p.add_argument("--doc", default="docs/damage.md")
    p.add_argument("--figures", default="docs/figures")
    p.add_argument("--levels-mpa", default=",".join(f"{x:g}" for x in DEFAULT_LEVELS_MPA),
                   help="axial stress levels of the confinement check, MPa, comma separated")
    p.add_argument("--json", default=None, help="also write the per-run numbers to this JSON file")
    a = p.parse_args(argv)
    levels = [float(x) * 1e6 for x in a.levels_mpa.split(",") if x.strip()]
    folders, skipped = discover(a.runs)
    runs = []
    for f in folders:
        try:
            runs.append(analyse_run(f))
        except (ValueError, KeyError) as e:
            print(f"skip {f.name}: {e}")
    tables = {"UDEC": read_table("thesis_udec_results.csv"), "lab": read_table("thesis_lab_data.csv")}
    groups = build_groups(runs)
    prim = [r for r in runs if r["rock"] == "kirchberg"]
    res = sorted({r["resolution"] for r in prim if r["scenario"] == "triaxial"})
    res0 = "coarse" if "coarse" in res else (res[0] if res else None)
    kir = [r for r in prim if r["resolution"] == res0]
    tol = {"DW": dw_noise_floor(kir)}
    study = confinement_study(kir, levels, atol=tol)
    study0 = confinement_study(kir, levels, ("Dn", "failed_fraction"), include_ucs=True)
    ucs_ctx = ucs_reference(kir, levels)
    fig_dir = pathlib.Path(a.figures)
    doc_path = pathlib.Path(a.doc)
    tri = [r for r in kir if r["scenario"] == "triaxial" and r["excluded"] is None]
    ucs = [r for r in kir if r["scenario"] == "ucs" and r["excluded"] is None]
    figs = {}
    if tri:
        png = plot_confinement(tri, ucs, levels, fig_dir / "damage_confinement.png")
        figs["confinement"] = os.path.relpath(png, doc_path.parent)
    png = plot_thresholds(groups, tables, fig_dir / "damage_thresholds.png")
    figs["thresholds"] = os.path.relpath(png, doc_path.parent)
    figs.setdefault("confinement", "(no triaxial runs)")
    argv_txt = f"--runs {' '.join(map(str, a.runs))} --doc {a.doc} --figures {a.figures}"
    if a.levels_mpa != p.get_default("levels_mpa"):
        argv_txt += f" --levels-mpa {a.levels_mpa}"
    doc = build_doc(runs, groups, study, ucs_ctx, levels, figs, a.runs, skipped, tables, study0, argv_txt)
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    doc_path.write_text(doc)
    if a.json:
        slim = [{k: v for k, v in r.items() if k != "series"} for r in runs]
        io.write_json(a.json, {"runs": cli_analyse._clean(slim),
                               "confinement": {m: [v.as_dict() for v in vs] for m, vs in study.items()}})
    for meas, vs in study.items():
        print(meas + ": " + "; ".join(f"{v.level_pa / 1e6:g} MPa {v.verdict} ({v.seeds_strict}/{v.seeds_paired})"
                                      for v in vs))
    print(f"wrote {doc_path} and {fig_dir}/damage_confinement.png, damage_thresholds.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

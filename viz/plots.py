"""Curves people read: stress-strain (axial, lateral, volumetric), damage index, energies."""
from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from taichi_rock.io import read_curves, read_summary  # noqa: E402


def _save(fig, png) -> str:
    fig.tight_layout()
    png = pathlib.Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)
    plt.close(fig)
    return str(png)


def stress_strain(folder, png=None):
    folder = pathlib.Path(folder)
    c = read_curves(folder / "curves.csv")
    s = read_summary(folder)
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), dpi=150)
    sig = c["axial_stress_pa"] / 1e6
    if "peak_stress_pa" in s:  # compression tests: stress against axial, lateral, volumetric strain
        ax[0].plot(c["axial_strain"] * 1e3, sig, "k-", label="axial")
        ax[0].plot(-c["lateral_strain"] * 1e3, sig, "b--", label="lateral")
        ax[0].plot(c["volumetric_strain"] * 1e3, sig, "g-.", label="volumetric")
        ax[0].set_xlabel("strain (1e-3; lateral drawn negative = extension)")
        ax[0].set_ylabel("axial stress (MPa)")
        ax[0].set_title(f"{s['scenario']} {s['rock']}: peak {s['peak_stress_pa'] / 1e6:.1f} MPa", fontsize=9)
        ax[0].legend(fontsize=8)
        ipk = int(np.argmax(sig))
        lim = 2.5 * max(abs(c["axial_strain"][ipk]), abs(c["lateral_strain"][ipk]), 1e-9) * 1e3
        ax[0].set_xlim(-lim, lim)
    else:  # disc tests: load against platen displacement / diameter
        ax[0].plot(c["axial_strain"] * 1e3, c["load_n_per_m"] / 1e3, "k-")
        ax[0].set_xlabel("platen displacement / diameter (1e-3)")
        ax[0].set_ylabel("load P (kN per m thickness)")
        extra = ""
        if "tensile_strength_pa" in s:
            extra = f"sigma_t = 2P/(pi D) = {s['tensile_strength_pa'] / 1e6:.2f} MPa"
        if "k_ic_pa_sqrt_m" in s:
            extra = f"K_I = {s['k_ic_pa_sqrt_m'] / 1e6:.3f}, K_II = {s['k_iic_pa_sqrt_m'] / 1e6:.3f} MPa m^0.5"
        ax[0].set_title(f"{s['scenario']} {s['rock']}: {extra}", fontsize=9)
    nc = c["failed_tension"] + c["failed_shear"]
    dn = nc / max(nc.max(), 1)
    ax[1].plot(c["axial_strain"] * 1e3, dn, "r-", label="D_n = N_c / N_c,max")
    ax[1].plot(c["axial_strain"] * 1e3, c["failed_tension"] / max(nc.max(), 1), "r:", label="tension")
    ax[1].plot(c["axial_strain"] * 1e3, c["failed_shear"] / max(nc.max(), 1), "b:", label="shear")
    ax[1].set_xlabel("axial strain (1e-3)")
    ax[1].set_ylabel("damage index D_n")
    ax[1].legend(fontsize=8)
    return _save(fig, png or folder / "pictures" / "stress_strain.png")


def creep_curves(folder, png=None):
    """Time-dependent runs: every strain / displacement column and the damage index
    D_n(t) = N_c(t)/N_c(t_f) against time (log axis from the first creep step)."""
    folder = pathlib.Path(folder)
    c = read_curves(folder / "curves.csv")
    s = read_summary(folder)
    t = c["time_s"]
    keep = t > 0
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), dpi=150)
    for k in c:
        if (k.endswith("_strain") or k.endswith("_displacement_m")) and np.any(np.isfinite(c[k])):
            scale, unit = (1e3, "1e-3") if k.endswith("_strain") else (1e6, "um")
            ax[0].semilogx(t[keep], c[k][keep] * scale, label=f"{k} ({unit})")
    ax[0].set_xlabel("time (s)")
    ax[0].legend(fontsize=7)
    life = s.get("lifetime_s")
    ax[0].set_title(f"{s.get('scenario')} {s.get('rock')}: lifetime {life:.3g} s"
                    + (" (censored)" if s.get("censored") else "") if life is not None else "", fontsize=9)
    nc = c["failed_tension"] + c["failed_shear"]
    n0, n1 = nc[0], nc.max()
    dn = (nc - n0) / max(n1 - n0, 1)
    ax[1].semilogx(t[keep], dn[keep], "r-", label="D_n = N_c(t) / N_c(t_f)")
    ax[1].set_xlabel("time (s)")
    ax[1].set_ylabel("damage index")
    ax[1].legend(fontsize=8)
    return _save(fig, png or folder / "pictures" / "creep_curves.png")


def srm_trials(folder, png=None):
    """Strength reduction (arch, tunnel --srm): per trial factor F, the displacement beyond the
    equilibrated state of the monitoring points (tunnel: the wall displacement u_w) and the
    contacts failed in the trial;
    stable trials as filled dots, failed ones as crosses, the bracket shaded."""
    folder = pathlib.Path(folder)
    c = read_curves(folder / "curves.csv")
    s = read_summary(folder)
    F, bad = c["trial_factor"], c["failed"] > 0
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), dpi=150)
    nf = c["new_failed_tension"] + c["new_failed_shear"]
    for a, y, lab in ((ax[0], c["monitor_increment_m"] * 1e3, "monitoring displacement beyond F = 1 (mm)"),
                      (ax[1], nf, "contacts failed in the trial")):
        a.plot(F[~bad], y[~bad], "ko", label="stable")
        a.plot(F[bad], y[bad], "rx", label="failed")
        lo, hi = (s.get("fos_bracket") or [None, None])
        if lo and hi:
            a.axvspan(lo, hi, color="orange", alpha=0.4, label=f"FoS bracket [{lo:.3g}, {hi:.3g}]")
        a.set_xlabel("strength reduction factor F")
        a.set_ylabel(lab)
        a.legend(fontsize=7)
    fos = s.get("factor_of_safety")
    ax[0].set_title(f"{s.get('scenario')} {s.get('rock')}: factor of safety {fos:.3g}" if fos else "", fontsize=9)
    return _save(fig, png or folder / "pictures" / "srm_trials.png")


def wall_profile(folder, png=None):
    """Tunnel elastic stage (``mode elastic``): the hoop stress of every zone in the wall band
    against its position round the opening (folded to 0-90 deg: sidewall to crown), with the
    finite plate's continuum field and Kirsch's infinite plate at the same centroids (with
    ``boundary = kirsch`` the two are one: Kirsch's tractions on the plate's sides)."""
    folder = pathlib.Path(folder)
    c = read_curves(folder / "curves.csv")
    s = read_summary(folder)
    kirsch_bc = (s.get("options") or {}).get("boundary") == "kirsch"
    pos = np.abs((c["position_deg"] + 90.0) % 180.0 - 90.0)  # 0: sidewalls, 90: crown and invert
    s0 = s["s0_pa"]
    fig, ax = plt.subplots(figsize=(5.2, 3.8), dpi=150)
    ax.plot(pos, -c["tangential_model_pa"] / s0, "k.", ms=3, label="model (one zone)")
    if not kirsch_bc:
        ax.plot(pos, -c["tangential_plate_pa"] / s0, "C0.", ms=2, label="finite plate (FE), same points")
    ax.plot(pos, -c["tangential_kirsch_pa"] / s0, "C3.", ms=2,
            label="Kirsch (its tractions on the plate's sides)" if kirsch_bc else "Kirsch (infinite plate)")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel("position round the opening (deg; 0 sidewall, 90 crown)")
    ax.set_ylabel("hoop stress / s0 (compression positive)")
    side, crown = s.get("plate_sidewall_ratio"), s.get("plate_crown_ratio")
    title = f"tunnel elastic stage, k0 = {s['k0']:g}, seed {s['seed']}"
    if side and crown:
        title += f"\nmodel / {'Kirsch' if kirsch_bc else 'finite plate'}: sidewall {side:.3f}, crown {crown:.3f}"
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=7)
    return _save(fig, png or folder / "pictures" / "wall_profile.png")


def energies(folder, png=None):
    folder = pathlib.Path(folder)
    c = read_curves(folder / "curves.csv")
    fig, ax = plt.subplots(figsize=(4.5, 3.6), dpi=150)
    e = c["axial_strain"] * 1e3
    for k, lab in (("external_work_j_per_m", "boundary work"), ("zone_strain_energy_j_per_m", "strain, zones"),
                   ("contact_strain_energy_j_per_m", "strain, contacts"),
                   ("contact_dissipated_j_per_m", "dissipated, contacts"),
                   ("damping_dissipated_j_per_m", "dissipated, damping"), ("kinetic_energy_j_per_m", "kinetic")):
        if k in c:
            ax.plot(e, c[k], label=lab)
    ax.set_xlabel("axial strain (1e-3)")
    ax.set_ylabel("energy (J/m)")
    ax.legend(fontsize=7)
    return _save(fig, png or folder / "pictures" / "energy.png")


def lifetime_vs_load(rows, png, x_key="stress_pa", x_label="stress (MPa)", x_scale=1e-6, lab=None):
    """Lifetime (log) against load for simulated runs (``rows``: dicts with ``lifetime_s``,
    ``censored`` and ``x_key``) and optional lab points; censored points are drawn as
    lower bounds (triangles pointing up). ``rows`` and ``lab`` may also be dicts
    {label: list of dicts} to draw several series on one plot. Returns the PNG path and
    the points drawn."""
    fig, ax = plt.subplots(figsize=(4.8, 3.6), dpi=150)
    drawn = {"simulated": 0, "censored": 0, "lab": 0}
    sim = rows if isinstance(rows, dict) else {"simulation": rows}
    labs = lab if isinstance(lab, dict) else {"lab": lab or []}
    styles = iter(["ko", "bD", "gv", "m<", "c>"])
    lab_styles = iter(["rs", "yp", "rh", "yH"])
    series = [(r, next(styles), k, "simulated") for k, r in sim.items()] + \
             [(r, next(lab_styles), k, "lab") for k, r in labs.items()]
    for pts, style, label, kind in series:
        x = np.array([r[x_key] for r in pts], float) * x_scale
        t = np.array([r["lifetime_s"] for r in pts], float)
        c = np.array([bool(r.get("censored")) for r in pts])
        if (~c).any():
            ax.semilogy(x[~c], t[~c], style, label=label)
        if c.any():  # no legend entry for an empty censored series
            ax.semilogy(x[c], t[c], style[0] + "^", mfc="none", label=f"{label}, censored (lower bound)")
        if len(x):
            drawn[kind] += int((~c).sum())
            drawn["censored"] += int(c.sum())
    ax.set_xlabel(x_label)
    ax.set_ylabel("lifetime (s)")
    ax.legend(fontsize=6, loc="lower left", framealpha=0.6)
    return _save(fig, png), drawn

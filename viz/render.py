"""Off-screen crack-pattern pictures from a results folder's VTU snapshots (PyVista).

Grains are grey (or coloured by mineral), cracks are the failed sub-contacts: tensile in
red, shear in blue, drawn thick; a 10 mm (or 10 % of the specimen) scale bar and a legend.
"""
from __future__ import annotations

import os
import pathlib
import tempfile
import time

import numpy as np

from taichi_rock import vtu

os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")

TENSION_RGB = (0.85, 0.1, 0.1)
SHEAR_RGB = (0.1, 0.3, 0.9)
MINERAL_COLOURS = ["#d9d9d9", "#8c8c8c", "#f2d7b6", "#b0c4de", "#c7e9c0", "#fdd0a2"]


def snapshots(folder) -> list:
    """[(time, name, zones_path, contacts_path)] listed in the PVD files, in order."""
    z, c = vtu.pvd_entries(folder, "zones"), vtu.pvd_entries(folder, "contacts")
    return [(t, n, fz, fc) for (t, n, fz), (_, _, fc) in zip(z, c)]


def crack_pattern(zones_path, contacts_path, png, title="", by_mineral=False, window=(900, 1100),
                  mineral_names=None, platens=True) -> float:
    """Render one snapshot to ``png``; returns the seconds the render took."""
    import pyvista as pv
    t0 = time.time()
    zones = pv.read(zones_path)
    cont = pv.read(contacts_path)
    p = pv.Plotter(off_screen=True, window_size=window)
    p.set_background("white")
    if by_mineral:
        mineral = np.asarray(zones.cell_data["mineral"])
        for k in np.unique(mineral):
            sub = zones.extract_cells(np.nonzero(mineral == k)[0])
            label = mineral_names[k] if mineral_names and k < len(mineral_names) else f"mineral {k}"
            p.add_mesh(sub, color=MINERAL_COLOURS[k % len(MINERAL_COLOURS)], show_edges=False, label=label)
    else:
        p.add_mesh(zones, color="#d0d0d0", show_edges=False)
    state = np.asarray(cont.cell_data["state"])
    lw = max(2.0, window[0] / 300)
    labelled = by_mineral
    for val, rgb, label in ((1, TENSION_RGB, "tensile crack"), (2, SHEAR_RGB, "shear crack")):
        idx = np.nonzero(state == val)[0]
        if len(idx):
            p.add_mesh(cont.extract_cells(idx), color=rgb, line_width=lw, label=f"{label} ({len(idx)})")
            labelled = True
    x0, x1, y0, y1, _, _ = zones.bounds
    w, h = x1 - x0, y1 - y0
    if platens:  # the rigid platens, touching the specimen's top and bottom
        t = 0.025 * h
        for yb, yt in ((y0 - t, y0), (y1, y1 + t)):
            p.add_mesh(pv.Rectangle([(x0 - 0.05 * w, yb, 0), (x1 + 0.05 * w, yb, 0), (x1 + 0.05 * w, yt, 0)]),
                       color="#404040")
    bar = 0.01 if 0.02 < w <= 1.0 else 10 ** np.floor(np.log10(0.2 * w))  # lab specimens: 10 mm
    yb = y0 - 0.09 * h
    p.add_mesh(pv.Line((x0, yb, 0), (x0 + bar, yb, 0)), color="black", line_width=4)
    p.add_point_labels([(x0 + 0.5 * bar, yb - 0.035 * h, 0)], [f"{bar:g} m" if bar >= 1 else f"{bar * 1e3:g} mm"],
                       font_size=16,
                       show_points=False, shape=None, text_color="black")
    if title:
        p.add_text(title, font_size=11, color="black", position="upper_edge")
    if labelled:
        p.add_legend(bcolor="white", face="line", size=(0.3, 0.07), loc="upper left")
    else:
        p.add_text("no failed contacts", font_size=9, color="black", position="upper_left")
    p.view_xy()
    p.camera.zoom(1.05)
    pathlib.Path(png).parent.mkdir(parents=True, exist_ok=True)
    p.screenshot(str(png))
    p.close()
    return time.time() - t0


FIELDS = {"mean_stress": ("mean stress (MPa, tension +)", 1e-6), "deviatoric_stress": ("von Mises stress (MPa)", 1e-6),
          "stress_yy": ("sigma_yy (MPa, tension +)", 1e-6), "stress_xx": ("sigma_xx (MPa, tension +)", 1e-6),
          "displacement": ("displacement magnitude (mm)", 1e3)}


def field(zones_path, png, quantity="deviatoric_stress", window=(900, 1100), title="") -> float:
    """Render a zone stress component or the displacement magnitude as a colour field."""
    import pyvista as pv
    if quantity not in FIELDS:
        raise ValueError(f"quantity = {quantity!r}; valid: {', '.join(FIELDS)}")
    t0 = time.time()
    zones = pv.read(zones_path)
    label, scale = FIELDS[quantity]
    if quantity == "displacement":
        zones.point_data["value"] = np.linalg.norm(zones.point_data["displacement"], axis=1) * scale
    else:
        zones.cell_data["value"] = np.asarray(zones.cell_data[quantity]) * scale
    p = pv.Plotter(off_screen=True, window_size=window)
    p.set_background("white")
    p.add_mesh(zones, scalars="value", cmap="viridis", show_edges=False,
               scalar_bar_args={"title": label, "color": "black", "vertical": False})
    if title:
        p.add_text(title, font_size=11, color="black", position="upper_edge")
    p.view_xy()
    pathlib.Path(png).parent.mkdir(parents=True, exist_ok=True)
    p.screenshot(str(png))
    p.close()
    return time.time() - t0


def stages(folder, png, n: int = 4, label=None, platens=True) -> str:
    """A row of crack patterns at ``n`` load stages (evenly chosen snapshots, peak included);
    ``label(value, name)`` titles each (default: name and strain)."""
    from PIL import Image
    folder = pathlib.Path(folder)
    snaps = snapshots(folder)
    idx = sorted(set(np.linspace(0, len(snaps) - 1, n).round().astype(int).tolist()
                     + [i for i, s in enumerate(snaps) if s[1] == "peak"]))
    tiles = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in idx:
            t, name, fz, fc = snaps[k]
            f = pathlib.Path(tmp) / f"{k}.png"
            crack_pattern(fz, fc, f, title=label(t, name) if label else f"{name}, strain {t * 1e3:.2f}e-3",
                          window=(500, 620), platens=platens)
            tiles.append(Image.open(f).convert("RGB"))
    W = sum(t.width for t in tiles)
    row = Image.new("RGB", (W, max(t.height for t in tiles)), "white")
    x = 0
    for t in tiles:
        row.paste(t, (x, 0))
        x += t.width
    row.save(png)
    return str(png)


def render_folder(folder, by_mineral=None) -> dict:
    """Render the peak and final crack patterns of a results folder into ``folder/pictures``."""
    folder = pathlib.Path(folder)
    snaps = snapshots(folder)
    if not snaps:
        raise ValueError(f"{folder} has no snapshots")
    names, s = None, {}
    summ = folder / "summary.json"
    if summ.exists():
        import json
        s = json.loads(summ.read_text())
        names = s.get("minerals")
        if by_mineral is None:
            by_mineral = bool(names) and len(names) > 1
    out, times = {}, []
    arch = s.get("scenario") == "arch"  # no platens; snapshot values are F (srm) or time (lifetime)
    srm = arch or s.get("mode") == "srm"  # snapshot values are trial factors F
    platens = s.get("scenario") not in ("arch", "tunnel")  # the tunnel is loaded by boundary pressures
    picks = {"final": snaps[-1]}
    peak = [s for s in snaps if s[1] == "peak"]
    if peak:
        picks["peak"] = peak[0]
    for key, (t, name, fz, fc) in picks.items():
        png = folder / "pictures" / f"crack_pattern_{key}.png"
        title = f"{folder.name}: {key}"
        if srm:  # the SRM's "peak" is the trial at the smallest failed factor
            title = f"{folder.name}: {name}" if key == "final" else f"{folder.name}: failure at F = {t:.4g}"
        times.append(crack_pattern(fz, fc, png, title=title, by_mineral=bool(by_mineral), mineral_names=names,
                                   platens=platens, window=(1400, 560) if arch else (900, 1100)))
        out[key] = str(png)
    fz_final = picks["final"][2]
    for q in ("deviatoric_stress", "displacement"):
        png = folder / "pictures" / f"field_{q}.png"
        field(peak[0][2] if peak else fz_final, png, q, title=f"{folder.name}: {q} at the peak")
        out[f"field_{q}"] = str(png)
    out["stages"] = stages(folder, folder / "pictures" / "stages.png", label=(lambda t, name: f"failure at F = {t:.4g}" if name == "peak" else name) if srm else None,
                           platens=platens)
    out["render_time_s"] = float(np.mean(times))
    return out

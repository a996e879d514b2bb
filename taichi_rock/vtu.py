"""VTU snapshots and PVD series through meshio (ParaView-ready). NumPy + meshio only.

Per snapshot two files:

* ``<stem>_zones.vtu``: the zones as triangles at the current node positions, with cell
  data ``grain``, ``mineral``, ``stress_xx/yy/xy/zz`` [Pa], ``mean_stress`` (tension
  positive) and ``deviatoric_stress`` (von Mises, plane strain) [Pa], and point data
  ``displacement`` [m];
* ``<stem>_contacts.vtu``: one line cell per sub-contact along its tributary segment, with
  ``state`` (0 intact, 1 failed in tension, 2 failed in shear), ``inter_mineral`` (0/1),
  ``fail_step``, ``normal_stress``, ``shear_stress`` [Pa], and, for time-dependent runs,
  optional extra arrays (``crack_ratio`` a/L, ``strength_ratio``).

* ``<stem>_grains.vtu``: the grains as polygon cells with ``grain`` and ``mineral``.

``Series`` collects snapshots into ``zones.pvd``, ``contacts.pvd`` and ``grains.pvd``.
"""
from __future__ import annotations

import os
import pathlib
import xml.etree.ElementTree as ET

import meshio
import numpy as np

from .io import atomic_write_text


def zone_mesh(asm, x, stress, szz) -> meshio.Mesh:
    s = stress
    mean = (s[:, 0, 0] + s[:, 1, 1] + szz) / 3.0
    dxx, dyy, dzz = s[:, 0, 0] - mean, s[:, 1, 1] - mean, szz - mean
    vm = np.sqrt(1.5 * (dxx ** 2 + dyy ** 2 + dzz ** 2 + 2 * s[:, 0, 1] ** 2))
    pts = np.column_stack([x, np.zeros(len(x))])
    cd = {"grain": asm.zone_grain.astype(np.int32), "mineral": asm.grain_mineral[asm.zone_grain].astype(np.int32),
          "stress_xx": s[:, 0, 0], "stress_yy": s[:, 1, 1], "stress_xy": s[:, 0, 1], "stress_zz": szz,
          "mean_stress": mean, "deviatoric_stress": vm}
    return meshio.Mesh(pts, [("triangle", asm.zone_nodes.astype(np.int64))],
                       point_data={"displacement": pts - np.column_stack([asm.node_ref, np.zeros(len(x))])},
                       cell_data={k: [v] for k, v in cd.items()})


def grain_mesh(asm, x) -> meshio.Mesh:
    """Grains as polygon cells (their boundary nodes in CCW order), grouped by vertex count."""
    ptr, ring = asm.grain_ring_ptr, asm.grain_ring_nodes
    sizes = np.diff(ptr)
    blocks, gid = [], []
    for n in np.unique(sizes):
        g = np.nonzero(sizes == n)[0]
        blocks.append(("polygon", np.stack([ring[ptr[k]:ptr[k + 1]] for k in g]).astype(np.int64)))
        gid.append(g)
    pts = np.column_stack([x, np.zeros(len(x))])
    return meshio.Mesh(pts, blocks, cell_data={"grain": [g.astype(np.int32) for g in gid],
                                               "mineral": [asm.grain_mineral[g].astype(np.int32) for g in gid]})


def contact_mesh(asm, x, state, fail_step, sn, tau, extra: dict | None = None) -> meshio.Mesh:
    xa, xp, xn = x[asm.sc_a], x[asm.sc_prev], x[asm.sc_next]
    p0 = np.where((asm.sc_prev == asm.sc_a)[:, None], xa, 0.5 * (xa + xp))
    p1 = np.where((asm.sc_next == asm.sc_a)[:, None], xa, 0.5 * (xa + xn))
    n = len(xa)
    pts = np.column_stack([np.vstack([p0, p1]), np.zeros(2 * n)])
    lines = np.column_stack([np.arange(n), n + np.arange(n)])
    tm = asm.type_minerals[asm.sc_type]
    cd = {"state": state.astype(np.int32), "inter_mineral": (tm[:, 0] != tm[:, 1]).astype(np.int32),
          "fail_step": fail_step.astype(np.int32), "normal_stress": sn, "shear_stress": tau,
          "contact_type": asm.sc_type.astype(np.int32)}
    if asm.type_intra is not None and asm.type_intra.any():  # breakable grains
        cd["intra_granular"] = asm.intra_subcontacts().astype(np.int32)
    for k, v in (extra or {}).items():
        cd[k] = np.asarray(v)
    return meshio.Mesh(pts, [("line", lines)], cell_data={k: [v] for k, v in cd.items()})


def _atomic_mesh(path: pathlib.Path, mesh: meshio.Mesh):
    tmp = path.with_name(f".{path.name}.tmp.vtu")
    meshio.write(tmp, mesh, file_format="vtu", binary=True, compression=None)
    os.replace(tmp, path)


def capture(model, extra_contact: dict | None = None) -> dict:
    """Copy of the model state that a snapshot needs (NumPy arrays), cheap enough per sample."""
    C = model.C
    return {"x": model.positions(), "stress": model.zone_stress(), "szz": model.szz.to_numpy()[: model.Z],
            "state": model.contact_states(), "fail_step": model.fail_step.to_numpy()[:C],
            "sn": model.sn.to_numpy()[:C], "tau": model.tau.to_numpy()[:C], "extra": dict(extra_contact or {})}


def write_snapshot(folder, stem: str, asm, state: dict) -> dict:
    """Write the zone and contact VTU files of a captured state; returns their paths."""
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"zones": folder / f"{stem}_zones.vtu", "contacts": folder / f"{stem}_contacts.vtu",
             "grains": folder / f"{stem}_grains.vtu"}
    _atomic_mesh(paths["zones"], zone_mesh(asm, state["x"], state["stress"], state["szz"]))
    _atomic_mesh(paths["grains"], grain_mesh(asm, state["x"]))
    _atomic_mesh(paths["contacts"], contact_mesh(asm, state["x"], state["state"], state["fail_step"], state["sn"],
                                                 state["tau"], state["extra"]))
    return paths


def pvd_entries(folder, kind: str = "contacts") -> list:
    """[(time, name, path)] of the snapshots listed in ``folder/<kind>.pvd``, in order."""
    folder = pathlib.Path(folder)
    p = folder / f"{kind}.pvd"
    if not p.exists():
        raise FileNotFoundError(f"{folder} has no {kind}.pvd: run with --out {folder} first")
    return [(float(d.get("timestep")), d.get("name"), folder / d.get("file"))
            for d in ET.parse(p).getroot().iter("DataSet")]


class Series:
    """Snapshots at chosen load stages or times, collected in ``zones.pvd`` and ``contacts.pvd``."""

    def __init__(self, folder):
        self.folder = pathlib.Path(folder)
        self.entries = []  # (time, label, paths)

    def add(self, asm, state: dict, time_value: float, label: str = ""):
        stem = f"snap_{len(self.entries):04d}"
        paths = write_snapshot(self.folder / "vtu", stem, asm, state)
        self.entries.append((float(time_value), label, paths))
        self._write_pvd()
        return paths

    def _write_pvd(self):
        for kind in ("zones", "contacts", "grains"):
            root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
            col = ET.SubElement(root, "Collection")
            for t, label, paths in self.entries:
                ET.SubElement(col, "DataSet", timestep=repr(t), group="", part="0",
                              file=os.path.relpath(paths[kind], self.folder), name=label)
            atomic_write_text(self.folder / f"{kind}.pvd", ET.tostring(root, encoding="unicode"))

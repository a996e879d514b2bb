"""What the curves' "dissipated" energy holds: the split of U_D that only the solver can make.

A lab test reads its elastic energy off an unloading branch: what the specimen gives back.
The rest of the outer work, U_D = U_F - U_E (thesis Eq. 3.16), is *irrecoverable*, and it is
called "dissipated". The solver knows more. Of the energy that the curves cannot get back,
part was dissipated before the probe (friction, softening, damping of the waves that failing
contacts send out), part was still stored at the probe but is dissipated while unloading
(sliding cracks run back: the hysteresis), and part stays stored after unloading:
**locked-in strain energy**, self-equilibrated stresses between grains that a damaged
assembly keeps at zero load. Boundary measurements see only the net work in and out, so no
curve method can separate locked-in from dissipated energy; a reload loop could estimate the
hysteresis.

``unloading_budget`` makes the split at each unloading probe (options ``unload_probe_every_pa``,
``unload_probe_peak`` of ``ucs`` / ``triaxial``; their branches are in ``unloading.csv``).
Densities in J/m^3, plane strain (the curves' U_F integral run backwards along the branch),
stresses compressive positive as in ``energy``. Per probe, with P its start and Q its end
(the confining stress, or where unloading cracks stopped the branch):

* ``released``: the work the specimen gives back along the branch (curve);
* ``elastic_end``: Eq. 3.15 at Q with the probe's E_u, nu_u (curve);
* ``stored_start``, ``stored_end``: zone + contact strain energy at P and Q (solver);
* ``locked_in = stored_end - elastic_end`` (solver, with the curve's estimate of the elastic
  part left at Q, small at the confining stress);
* ``dissipated_unloading = stored_start - stored_end - released``: by the energy balance,
  what was stored at P and is dissipated on the way down (the solver's contact dissipation
  counter along the branch, ``contact_dissipated_unloading``, is most of it; the stepping's
  damping the rest);
* ``solver_dissipated``: the solver's dissipation up to P (as ``energy.compare_with_solver``);
* ``solver_irrecoverable = solver_dissipated + dissipated_unloading + locked_in``;
* ``curve_dissipated``: U_D with Eq. 3.15 and E_u, nu_u (``compare_with_solver``);
* ``curve_dissipated_released``: U_D with the elastic energy read off the branch,
  U_F - (released + elastic_end).

By the energy balance, ``curve_dissipated_released - solver_irrecoverable`` is the error of the
curve's work U_F plus the solver's energy residual: it checks those, not the split. What the
split shows is how far the curves' U_D must lie above the solver's dissipation whatever the
curve method (docs/energy.md).
"""
from __future__ import annotations

import numpy as np

from . import energy

__all__ = ["unloading_budget"]


def _branch(unloading, probe):
    m = np.asarray(unloading["probe"]) == probe
    if not m.any():
        raise ValueError(f"unloading table has no rows of probe {probe}")
    return lambda k: np.asarray(unloading[k], float)[m]


def unloading_budget(unloading, curves, summary) -> list:
    """The split of the curves' U_D at each unloading probe of a run (see the module docstring).

    ``unloading``, ``curves``: the columns of a results folder's unloading.csv and curves.csv
    (``taichi_rock.io.read_curves``); ``summary``: its summary.json. Returns one dict per probe,
    in the order of ``summary["unload_probes"]``, with the densities above [J/m^3] and
    ``axial_stress_pa``, ``end_axial_stress_pa``, ``sample``."""
    probes = summary.get("unload_probes") or []
    if not probes:
        raise ValueError("summary.json has no unload_probes: run ucs/triaxial with --set unload_probe_every_pa=P "
                         "or --set unload_probe_peak=true")
    r = energy.compare_with_solver(curves, summary)
    A = r["area_m2"]
    s3 = r["confining_pa"]
    out = []
    for j, p in enumerate(probes):
        g = _branch(unloading, j)
        k = int(p["from_sample"])
        if k >= len(r["axial_stress_pa"]):
            raise ValueError(f"probe {j} starts at sample {k}, after the peak (sample {r['peak_index']})")
        strain = "specimen_axial_strain" if p.get("strain_source") == "specimen" else "axial_strain"
        e1, el, s1 = g(strain), g("lateral_strain"), g("axial_stress_pa")
        stored = (g("zone_strain_energy_j_per_m") + g("contact_strain_energy_j_per_m")) / A
        contact = g("contact_dissipated_j_per_m") / A
        E_u, nu_u = p["unloading_modulus_pa"], p["unloading_poisson_ratio"]
        released = float(-energy.outer_work_density(e1, el, s1, s3, dimension=2)[-1])
        elastic_end = float(energy.elastic_energy_density(s1[-1], s3, E_u, nu_u, 2))
        locked = float(stored[-1] - elastic_end)
        unload = float(stored[0] - stored[-1] - released)
        solver_d = float(r["solver_dissipated"][k])
        curve_d = float(r["curve_dissipated"][k])
        out.append({
            "sample": k, "axial_stress_pa": float(s1[0]), "end_axial_stress_pa": float(s1[-1]),
            "released": released, "elastic_end": elastic_end,
            "stored_start": float(stored[0]), "stored_end": float(stored[-1]),
            "locked_in": locked, "dissipated_unloading": unload,
            "contact_dissipated_unloading": float(contact[-1] - contact[0]),
            "solver_work": float(r["solver_work"][k]), "solver_dissipated": solver_d,
            "solver_irrecoverable": solver_d + unload + locked,
            "curve_work": float(r["curve_work"][k]), "curve_dissipated": curve_d,
            "curve_dissipated_released": curve_d + float(r["curve_elastic"][k]) - (released + elastic_end),
        })
    return out

"""Fracture patterns of CSTBD discs at several notch angles (thesis Sections 3.4.1.4 and
3.4.2.4, Table 3.14, Figures 3.37-3.38): the Eibenstock II series theta = 0, 19.5, 30, 45,
60, 75 and 90 deg.

Each angle is one :class:`scenarios.disc.CSTBD` run (its own subfolder ``theta_<deg>``
with its summary.json, curves.csv and snapshots). Afterwards the final crack pattern of
each run (the state at the end of the run, after the post-peak drop) is quantified with
:mod:`taichi_rock.analysis.failure_modes`: failed-contact orientations, the cracks'
distance from the loading diameter, the crack direction at each notch tip and where the
cracks meet the notch (thesis: "Cracks propagate from notch tips towards loading points
for theta = 0, 19.5 and 30 deg. The intersections of cracks and notch are gradually moving
towards the central part of the specimen for theta ranging from 45 to 90 deg").

The tip direction (kink angle from the notch's continuation, principal direction of the
failures within ``tip_radius_over_a`` x a of the tip) has two references: the maximum
tangential stress kink for the run's K_I, K_II (``mts_kink_angle_deg``; 0 in Mode I, -70.5
deg for a closed notch, NaN at theta = 90 deg where nothing drives a kink), where a crack
*initiates*, and the straight ray from the tip to the loading point on its side
(``kink_to_loading_point_deg``), where a wing crack *ends up*. The same statistics are
also given for the state at the peak load (``tip_crack_at_peak``), but these models fail
brittlely with only a handful of failed contacts at the peak, so that one is mostly
empty.

The top-level summary.json and fracture_pattern.csv list, per angle, the peak load, K_I,
K_II, those statistics and the Table 3.14 lab maximum loads (per unit thickness, P/B, for
comparison with the 2D model of unit thickness) with the lab K_I, K_II from them.

Defaults are the Table 3.14 geometry: 2R = 74.1 mm (mean of the 14 specimens, 74.01..74.77
mm) and alpha = a/R = 0.61 (2a = 45.0..45.5 mm). The rock defaults to ``eibenstock`` when
the class is used from Python; the command line's ``--rock`` default is coconino, so pass
``--rock eibenstock`` there.
"""
from __future__ import annotations

import csv
import math
import pathlib
import re
import time
from dataclasses import replace

import numpy as np

from taichi_rock import fracture, io
from taichi_rock.analysis import failure_modes as fm
from taichi_rock.params import ParameterError

from .base import Option, Scenario
from .disc import CSTBD

LAB_CSV = pathlib.Path(fracture.__file__).resolve().parent / "labdata" / "thesis_lab_data.csv"
DEFAULT_ANGLES = "0,19.5,30,45,60,75,90"
_CSTBD_KEYS = [k for k in CSTBD.options if k != "theta_deg"]


def table_3_14() -> list:
    """The Eibenstock II CSTBD specimens of Table 3.14 (two per angle), SI units.

    Each row: theta_deg, specimen, diameter_m, thickness_m, notch_length_m, alpha,
    max_load_n, load_n_per_m (= max_load_n / thickness_m, for a model of unit thickness).
    """
    rows = []
    with open(LAB_CSV, newline="") as fh:
        for r in csv.DictReader(fh):
            if r["rock"] != "eibenstock" or r["test"] != "cstbd" or r["observable"] != "max_load":
                continue
            g = dict(re.findall(r"(2R|B|2a)=([0-9.]+)mm", r["specimen"]))
            B = float(g["B"]) * 1e-3
            P = float(r["value"])
            rows.append({"theta_deg": float(r["theta_deg"]), "specimen": r["specimen"].split(";")[0],
                         "diameter_m": float(g["2R"]) * 1e-3, "thickness_m": B,
                         "notch_length_m": float(g["2a"]) * 1e-3, "alpha": float(r["alpha"]), "max_load_n": P,
                         "load_n_per_m": P / B})
    return rows


def _lab_at(theta, method):
    rows = [r for r in table_3_14() if abs(r["theta_deg"] - theta) < 1e-6]
    if not rows:
        return {"lab_specimens": 0}
    q = np.array([r["load_n_per_m"] for r in rows])
    ks = [fracture.fracture_toughness(r["max_load_n"], 0.5 * r["diameter_m"], r["thickness_m"], r["alpha"], theta,
                                      method=method) for r in rows]
    return {"lab_specimens": len(rows), "lab_max_load_n": [r["max_load_n"] for r in rows],
            "lab_load_n_per_m": q.tolist(), "lab_load_n_per_m_mean": float(q.mean()),
            "lab_k_i_pa_sqrt_m_mean": float(np.mean([k[0] for k in ks])),
            "lab_k_ii_pa_sqrt_m_mean": float(np.mean([k[1] for k in ks]))}


def _kink_to_loading_point(tip, outward, radius, axis_angle_deg=90.0):
    """Kink angle (deg, as in notch_tip_crack_angle) of the straight ray from a tip to the
    loading point on its side (the pole of the loading diameter nearer to it; the upper one
    for a tip on the horizontal diameter): where a wing crack ends up."""
    e = np.array([math.cos(math.radians(axis_angle_deg)), math.sin(math.radians(axis_angle_deg))])
    pole = (radius if float(tip @ e) >= 0 else -radius) * e
    v = pole - tip
    k = math.degrees(math.atan2(v[1], v[0]) - math.atan2(outward[1], outward[0]))
    return float(180.0 - (180.0 - k) % 360.0)


def pattern_statistics(asm, state, theta_deg, radius_m, notch_length_m, k_i, k_ii, state_at_peak=None,
                       tip_radius_over_a=0.4, band_over_a=0.2) -> dict:
    """Failure-mode statistics of one CSTBD crack pattern (see the module docstring)."""
    a = 0.5 * notch_length_m
    g = fm.contact_geometry(asm)
    s = np.asarray(state)
    failed_len = float(g.length[s > 0].sum())
    hist = fm.orientation_histogram(g, s)
    dist = fm.crack_distance_from_diameter(g, s, radius=radius_m)
    tip_final = fm.notch_tip_crack_angle(g, s, (0.0, 0.0), notch_length_m, theta_deg, radius=tip_radius_over_a * a)
    tip_peak = (fm.notch_tip_crack_angle(g, state_at_peak, (0.0, 0.0), notch_length_m, theta_deg,
                                         radius=tip_radius_over_a * a) if state_at_peak is not None else None)
    inter = fm.crack_notch_intersection(g, s, (0.0, 0.0), notch_length_m, theta_deg, radius=radius_m,
                                        band=band_over_a * a)
    mts = fm.mts_kink_angle_deg(k_i, k_ii)
    th = math.radians(theta_deg)
    d = np.array([-math.sin(th), math.cos(th)])
    k_pole = _kink_to_loading_point(a * d, d, radius_m)  # T-: the same by point symmetry
    to_pole = [k_pole, k_pole]

    def tips(t):
        return None if t is None else {
            "mean_abs_kink_deg": t["mean_abs_kink_deg"], "mean_kink_deg": t["mean_kink_deg"],
            "kink_angle_deg": [x["kink_angle_deg"] for x in t["tips"]],
            "linearity": [x["linearity"] for x in t["tips"]],
            "ray_kink_angle_deg": [x["ray_kink_angle_deg"] for x in t["tips"]],
            "coherence": [x["coherence"] for x in t["tips"]],
            "count": [x["count"] for x in t["tips"]], "radius_m": t["radius_m"]}

    return {
        "failed_length_m": failed_len,
        "tension_length_fraction": float(g.length[s == fm.TENSION].sum() / failed_len) if failed_len > 0
        else float("nan"),
        "orientation": {"fraction_within_30deg": hist["failed"]["fraction_within"],
                        "fraction_within_30deg_all_contacts": hist["all"]["fraction_within"],
                        "axial_enrichment": hist["axial_enrichment"],
                        "dominant_angle_deg": hist["failed"]["dominant_angle_deg"],
                        "anisotropy": hist["failed"]["anisotropy"],
                        "histogram_bin_edges_deg": hist["bin_edges_deg"], "histogram": hist["failed"]["histogram"]},
        "crack_distance_from_diameter": {"mean": dist["mean"], "all_contacts": dist["all"]},
        "tip_crack_at_peak": tips(tip_peak),
        "tip_crack_final": tips(tip_final),
        "mts_kink_angle_deg": mts,
        "kink_to_loading_point_deg": to_pole,
        "crack_notch_intersection": {"mean_abs_s_over_a": inter["mean_abs_s_over_a"], "n_cracks": inter["n_cracks"],
                                     "intersections": inter["intersections"], "band_m": inter["band_m"],
                                     "reach_m": inter["reach_m"]},
    }


class FracturePattern(Scenario):
    name = "fracture-pattern"
    description = ("CSTBD series over notch angles (Eibenstock II, Table 3.14): peak loads, K_I, K_II, tip crack "
                   "directions and crack-notch intersections")
    options = {
        "angles_deg": Option(DEFAULT_ANGLES, "notch angles theta to the loading direction, comma-separated, deg"),
        **{k: CSTBD.options[k] for k in _CSTBD_KEYS},
        "diameter_m": replace(CSTBD.options["diameter_m"], default=0.0741,
                              help="disc diameter (Table 3.14: 74.01-74.77 mm)"),
        "alpha": replace(CSTBD.options["alpha"], default=0.61, help="a/R (Table 3.14: 0.61)"),
        "tip_radius_over_a": Option(0.4, "radius around each notch tip for the crack direction, over a", 0, None,
                                    lo_open=True),
        "band_over_a": Option(0.2, "half-width of the band around the notch for the intersection, over a", 0, None,
                              lo_open=True),
    }

    def __init__(self, rock="eibenstock", **kw):
        super().__init__(rock=rock, **kw)
        self.angles = self.parse_angles(self.opts["angles_deg"])

    @staticmethod
    def parse_angles(text) -> list:
        try:
            angles = [float(x) for x in str(text).replace(";", ",").split(",") if x.strip()]
        except ValueError:
            raise ParameterError(f"option angles_deg = {text!r} must be comma-separated numbers (deg)") from None
        if not angles:
            raise ParameterError("option angles_deg is empty; give e.g. '0,30,60,90'")
        for t in angles:
            if not (math.isfinite(t) and 0.0 <= t <= 90.0):
                raise ParameterError(f"option angles_deg: {t:g} deg is outside its valid range [0, 90] deg")
        if len(set(angles)) != len(angles):
            raise ParameterError(f"option angles_deg = {text!r} repeats an angle")
        return angles

    def cstbd(self, theta) -> CSTBD:
        opts = {k: self.opts[k] for k in _CSTBD_KEYS}
        opts["theta_deg"] = theta
        return CSTBD(rock=self.rock, seed=self.seed, resolution=self.resolution, options=opts,
                     settings=self.settings, arch=self.arch, precision=self.precision)

    def run(self, out=None, progress=True):
        t0 = time.time()
        o = self.opts
        R = 0.5 * o["diameter_m"]
        length = 2.0 * o["alpha"] * R
        out = None if out is None else pathlib.Path(out)
        self.patterns, per_angle = {}, []
        for theta in self.angles:
            sc = self.cstbd(theta)
            sub = None if out is None else out / f"theta_{theta:g}"
            s = sc.run(out=sub, progress=progress)
            model, asm = sc.model, sc.assembly
            state = model.contact_states()
            fail_step = model.fail_step.to_numpy()[: model.C]
            at_peak = np.where((fail_step >= 0) & (fail_step <= s["step_at_peak"]), state, fm.INTACT)
            self.patterns[theta] = {"assembly": asm, "state": state, "state_at_peak": at_peak}
            kI, kII = s["k_ic_pa_sqrt_m"], s["k_iic_pa_sqrt_m"]
            rec = {"theta_deg": theta, "folder": None if sub is None else sub.name,
                   "peak_load_n_per_m": s["peak_load_n_per_m"], "k_i_pa_sqrt_m": kI, "k_ii_pa_sqrt_m": kII,
                   "method": o["method"], "n_grains": s["n_grains"], "n_subcontacts": s["n_subcontacts"],
                   "failed_contacts": s["failed_contacts"],
                   "failed_contacts_at_peak": {"tension": int(np.sum(at_peak == fm.TENSION)),
                                               "shear": int(np.sum(at_peak == fm.SHEAR))},
                   "stopped_by": s["stopped_by"], "wall_time_s": s["wall_time_s"],
                   **_lab_at(theta, o["method"]),
                   **pattern_statistics(asm, state, theta, R, length, kI, kII, at_peak, o["tip_radius_over_a"],
                                        o["band_over_a"])}
            lab = rec.get("lab_load_n_per_m_mean")
            rec["model_over_lab_load"] = rec["peak_load_n_per_m"] / lab if lab else float("nan")
            per_angle.append(rec)
        summary = {"scenario": self.name, "rock": self.rock.name, "seed": self.seed, "resolution": self.resolution,
                   "options": o, "angles_deg": self.angles, "radius_m": R, "notch_length_m": length,
                   "lab_source": "Chen 2015 Table 3.14 (taichi_rock/labdata/thesis_lab_data.csv); lab loads per unit "
                                 "thickness P/B for the 2D unit-thickness model",
                   "per_angle": per_angle, "wall_time_s": time.time() - t0}
        self.summary = summary
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            io.write_curves(out / "fracture_pattern.csv", self.table(per_angle))
            io.write_json(out / "summary.json", summary)
        return summary

    @staticmethod
    def table(per_angle) -> dict:
        """One row per angle: the columns of fracture_pattern.csv."""
        nan = float("nan")

        def col(f):
            return [f(r) for r in per_angle]

        tip = lambda r, k: (r[k] or {}).get("mean_abs_kink_deg", nan)  # noqa: E731
        return {
            "theta_deg": col(lambda r: float(r["theta_deg"])),
            "peak_load_n_per_m": col(lambda r: float(r["peak_load_n_per_m"])),
            "lab_load_n_per_m_mean": col(lambda r: float(r.get("lab_load_n_per_m_mean", nan))),
            "model_over_lab_load": col(lambda r: float(r["model_over_lab_load"])),
            "k_i_pa_sqrt_m": col(lambda r: float(r["k_i_pa_sqrt_m"])),
            "k_ii_pa_sqrt_m": col(lambda r: float(r["k_ii_pa_sqrt_m"])),
            "lab_k_i_pa_sqrt_m_mean": col(lambda r: float(r.get("lab_k_i_pa_sqrt_m_mean", nan))),
            "lab_k_ii_pa_sqrt_m_mean": col(lambda r: float(r.get("lab_k_ii_pa_sqrt_m_mean", nan))),
            "failed_tension": col(lambda r: int(r["failed_contacts"]["tension"])),
            "failed_shear": col(lambda r: int(r["failed_contacts"]["shear"])),
            "tension_length_fraction": col(lambda r: float(r["tension_length_fraction"])),
            "fraction_within_30deg": col(lambda r: float(r["orientation"]["fraction_within_30deg"])),
            "dominant_angle_deg": col(lambda r: float(r["orientation"]["dominant_angle_deg"])),
            "anisotropy": col(lambda r: float(r["orientation"]["anisotropy"])),
            "crack_distance_from_diameter": col(lambda r: float(r["crack_distance_from_diameter"]["mean"])),
            "tip_abs_kink_deg_at_peak": col(lambda r: float(tip(r, "tip_crack_at_peak"))),
            "tip_abs_kink_deg_final": col(lambda r: float(tip(r, "tip_crack_final"))),
            "tip_kink_deg_final": col(lambda r: float((r["tip_crack_final"] or {}).get("mean_kink_deg", nan))),
            "mts_kink_deg": col(lambda r: float(r["mts_kink_angle_deg"])),
            "kink_to_loading_point_deg": col(lambda r: float(r["kink_to_loading_point_deg"][0])),
            "intersection_abs_s_over_a": col(lambda r: float(r["crack_notch_intersection"]["mean_abs_s_over_a"])),
            "n_cracks_at_notch": col(lambda r: int(r["crack_notch_intersection"]["n_cracks"])),
        }

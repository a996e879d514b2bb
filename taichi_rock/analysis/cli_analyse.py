"""``taichi-rock analyse``: damage indices, energy densities and crack thresholds of one test.

Input is either a results folder DIR of a compression run (``DIR/curves.csv`` and
``DIR/summary.json``, written by ``taichi-rock run ucs|triaxial``) or a lab curve FILE.csv.
Outputs: ``analysis.json`` and ``pictures/damage.png``, ``pictures/energy_densities.png`` in
DIR (for a lab file: in ``<FILE stem>_analysis/`` next to it, or ``--out``), and a short
summary on stdout in MPa.

Lab CSV columns (header row; lines starting with ``#`` are comments, e.g. provenance):

===========================  ===============================================================
``axial_strain``             axial strain, positive in shortening (dimensionless)
``lateral_strain``           lateral (radial) strain, positive in extension
``axial_stress_pa``          axial stress s1, compression positive, Pa (or ``axial_stress_mpa``)
``confining_pa``             optional, s3, Pa (or ``confining_mpa``); the median is used; default 0
``volumetric_strain``        optional, compaction positive; default axial - 2 lateral (3D)
``ae_cumulative_count``      optional, cumulative acoustic-emission hits (gives DAE)
``ae_hits``                  optional alternative: AE hits per sample (summed)
===========================  ===============================================================

What is computed (module docs of ``damage``, ``energy``, ``thresholds`` give the equations):
U_F, U_E, U_D (Eqs. 3.12-3.16; 2D plane-strain form for results folders, 3D for lab files),
DW (3.19), DE (3.20) with a windowed tangent modulus, Dn (3.25) for simulations, DAE (2.45)
where AE is given (normalised at the volumetric reversal, taken as the crack damage stress);
crack initiation and damage stresses and the volumetric reversal; Eq. 3.17 fits of U_D(s1)
and E_T(s1) with r^2; for results folders the comparison of the curve-based densities with
the solver's energy account (``energy.compare_with_solver``).

For a results folder the axial strain is the specimen gauge (``specimen_axial_strain``) where
curves.csv has it; otherwise the platen strain corrected for the penalty springs between
platens and specimen (``energy.platen_strain_per_pa``), so that strains, moduli and energies
describe the specimen (``--no-platen-correction`` switches the correction off). Where the run
has unloading probes, U_E uses their E_u, nu_u and ``analysis.json`` lists them with D_Eu;
with their branches (``unloading.csv``) it also gives, per probe, the split of the curves' U_D
into the solver's dissipation, energy dissipated while unloading and locked-in strain energy
(``irrecoverable.unloading_budget``, under ``solver_comparison.unloading_budget``).
"""
from __future__ import annotations

import csv
import math
import pathlib

import numpy as np

from taichi_rock.params import ParameterError

from . import damage, energy, irrecoverable, thresholds

__all__ = ["add_parser", "cmd_analyse", "load_results_folder", "load_lab_csv", "analyse", "write_outputs"]


# --------------------------------------------------------------------- inputs
def load_results_folder(folder, platen_correction=True):
    """Curves of a compression results folder as the dict ``analyse`` takes."""
    from taichi_rock import io
    folder = pathlib.Path(folder)
    curves = io.read_curves(folder / "curves.csv")
    summary = io.read_summary(folder)
    need = ("axial_strain", "lateral_strain", "axial_stress_pa")
    missing = [k for k in need if k not in curves]
    if missing:
        raise ValueError(f"{folder}/curves.csv lacks {missing}: analyse reads compression tests (ucs, triaxial)")
    s3 = float(summary.get("confining_pa", summary.get("options", {}).get("confining_pa", 0.0)) or 0.0)
    s1 = curves["axial_stress_pa"]
    c, c_source = None, "off"
    if "specimen_axial_strain" in curves:  # a gauge on the specimen: no platen springs in it
        e1, c_source = curves["specimen_axial_strain"].copy(), "specimen gauge"
    else:
        e1 = curves["axial_strain"].copy()
        if platen_correction:
            c, c_source = energy.platen_strain_per_pa(curves, summary, energy.specimen_area_m2(summary))
            if c is not None:
                e1 = e1 - c * (s1 - s1[0])
    data = {"axial_strain": e1, "lateral_strain": curves["lateral_strain"], "axial_stress_pa": s1,
            "confining_pa": s3, "volumetric_strain": e1 - curves["lateral_strain"], "dimension": 2,
            "source": {"kind": "results folder", "path": str(folder), "scenario": summary.get("scenario"),
                       "rock": summary.get("rock"), "platen_strain_per_pa": c, "platen_stiffness_source": c_source}}
    if "failed_tension" in curves and "failed_shear" in curves:
        data["failed_contacts"] = curves["failed_tension"] + curves["failed_shear"]
    probes = energy.probes_of(summary)
    if probes is not None:
        data["unloading"] = probes[:3]
    return data, curves, summary


LAB_REQUIRED = ("axial_strain", "lateral_strain", "axial_stress_pa (or axial_stress_mpa)")


def load_lab_csv(path):
    """A lab stress-strain curve (columns in the module docstring) as the dict ``analyse`` takes."""
    path = pathlib.Path(path)
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))]
    if len(rows) < 4:
        raise ParameterError(f"{path}: {max(len(rows) - 1, 0)} data row(s); need a header and at least three "
                             "data rows")
    head = [h.strip() for h in rows[0]]
    for n, r in enumerate(rows[1:], 1):  # row n = n-th data row after the header (comments not counted)
        if len(r) < len(head):
            raise ParameterError(f"{path}: data row {n} has {len(r)} cells; the header has {len(head)} ({head})")
        for h, c in zip(head, r):
            try:
                float(c)
            except ValueError:
                raise ParameterError(f"{path}: data row {n}, column {h!r}: {c.strip()!r} is not a number "
                                     "(every data cell must be a number)") from None
    cols = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(head)}

    def pick(si, mpa, required=True, default=None):
        if si in cols:
            return cols[si]
        if mpa in cols:
            return cols[mpa] * 1e6
        if required:
            raise ParameterError(f"{path}: missing column {si!r} (or {mpa!r}); columns are {head}; required: "
                                 f"{', '.join(LAB_REQUIRED)}")
        return default

    for k in ("axial_strain", "lateral_strain"):
        if k not in cols:
            raise ParameterError(f"{path}: missing column {k!r}; columns are {head}; required: "
                                 f"{', '.join(LAB_REQUIRED)}")
    s1 = pick("axial_stress_pa", "axial_stress_mpa")
    s3 = pick("confining_pa", "confining_mpa", required=False, default=0.0)
    s3 = float(np.median(s3)) if np.ndim(s3) else float(s3)
    ev = cols.get("volumetric_strain")
    if ev is None:
        ev = thresholds.volumetric_strain(cols["axial_strain"], cols["lateral_strain"], 3)
    data = {"axial_strain": cols["axial_strain"], "lateral_strain": cols["lateral_strain"], "axial_stress_pa": s1,
            "confining_pa": s3, "dimension": 3, "volumetric_strain": ev,
            "source": {"kind": "lab csv", "path": str(path)}}
    if "ae_cumulative_count" in cols:
        data["ae_cumulative_count"] = cols["ae_cumulative_count"]
    elif "ae_hits" in cols:
        data["ae_cumulative_count"] = np.cumsum(cols["ae_hits"])
    return data


# --------------------------------------------------------------------- analysis
def _at(arr, thr):
    if arr is None or thr is None or not thr.found:
        return None
    v = float(arr[thr.index])
    return v if math.isfinite(v) else None


def analyse(data, youngs_modulus_pa=None, poisson_ratio=None, window=(0.1, 0.5), half_window=None):
    """Indices, energies, thresholds and fits of one compression test; returns (result dict, series).

    ``data``: axial_strain, lateral_strain, axial_stress_pa, confining_pa (scalar), dimension,
    volumetric_strain; optional failed_contacts, ae_cumulative_count. Only the samples up to the
    peak axial stress are analysed (the pre-failure range).
    """
    s1_all = np.asarray(data["axial_stress_pa"], float)
    ipk = int(np.argmax(s1_all))
    pre = slice(0, ipk + 1)
    e1, el, s1 = (np.asarray(data[k], float)[pre] for k in ("axial_strain", "lateral_strain", "axial_stress_pa"))
    ev = np.asarray(data["volumetric_strain"], float)[pre]
    s3, dim = float(data.get("confining_pa", 0.0)), int(data["dimension"])
    if len(s1) < 5:
        raise ValueError(f"only {len(s1)} samples up to the peak: too few to analyse")
    en = energy.energy_densities(e1, el, s1, s3, youngs_modulus_pa, poisson_ratio, dim, window=window,
                                 unloading=data.get("unloading"))
    et = damage.tangent_modulus(e1, s1, half_window)
    et0 = damage.reference_modulus(et, s1, ipk)
    de = damage.modulus_damage_index(et, et0)
    dw = damage.dissipation_damage_index(en.dissipated, ipk)
    dn = None
    if "failed_contacts" in data:
        dn = damage.contact_damage_index(np.asarray(data["failed_contacts"], float)[pre], ipk)

    th = {"crack_initiation_lateral_strain": thresholds.crack_initiation_from_lateral_strain(s1, el, s3),
          "volumetric_reversal": thresholds.volumetric_reversal(s1, ev, s3)}
    if dn is not None:
        ci = thresholds.crack_initiation_from_failures(s1, data["failed_contacts"][pre], confining_pa=s3)
        th["crack_initiation_failures"] = ci
        th["crack_damage_damage_index"] = thresholds.crack_damage_from_damage_index(
            s1, dn, ci.index if ci.found else 0, confining_pa=s3)
    dae = None
    if "ae_cumulative_count" in data:
        rev = th["volumetric_reversal"]
        try:
            dae = damage.acoustic_emission_damage_index(np.asarray(data["ae_cumulative_count"], float)[pre], s1,
                                                        rev.stress_pa)
        except ValueError:
            dae = None

    indices = {"Dn": dn, "DW": dw, "DE": de, "DAE": dae}
    at = {name: {k: _at(v, t) for k, v in indices.items() if v is not None} for name, t in th.items()}
    at["peak"] = {k: (float(v[-1]) if math.isfinite(float(v[-1])) else None)
                  for k, v in indices.items() if v is not None}

    fits = {}
    for key, y, lo in (("U_D_eq_3_17", en.dissipated, 0), ("E_T_eq_3_17", et, int(np.nanargmax(et)))):
        ok = np.isfinite(y[lo:])
        try:
            fits[key] = energy.fit_eq_3_17(s1[lo:][ok], y[lo:][ok]).as_dict()
        except (ValueError, RuntimeError) as e:
            fits[key] = {"error": str(e)}

    result = {
        "source": data.get("source", {}),
        "conventions": "SI units; stresses compressive magnitudes; axial strain + in shortening, lateral + in "
                       "extension, volumetric + in compaction; energy densities J/m^3; pre-peak samples only",
        "dimension": dim,
        "energy_form": "2D plane strain: U_F = int s1 de1 - int s3 d(lateral), U_E = (s1^2 + s3^2 - 2 nu s1 s3)/(2E)"
        if dim == 2 else "3D (Eq. 3.12, 3.15): U_F = int s1 de1 - 2 int s3 d(lateral), "
                         "U_E = (s1^2 + 2(1 - mu) s3^2 - 4 mu s1 s3)/(2E)",
        "n_samples_pre_peak": int(ipk + 1),
        "peak_index": ipk,
        "peak_stress_pa": float(s1[-1]),
        "confining_pa": s3,
        "elastic_constants": {"youngs_modulus_pa": en.youngs_modulus_pa, "poisson_ratio": en.poisson_ratio,
                              "method": "given" if youngs_modulus_pa is not None and poisson_ratio is not None else
                              f"linear fit over {window[0]:g}-{window[1]:g} of the peak deviatoric stress"},
        "reference_tangent_modulus_pa": et0,
        "tangent_half_window": damage.default_half_window(len(s1)) if half_window is None else int(half_window),
        "energy_at_peak_j_per_m3": {"outer_work": float(en.outer_work[-1]), "elastic": float(en.elastic[-1]),
                                    "dissipated": float(en.dissipated[-1])},
        "thresholds": {k: v.as_dict() for k, v in th.items()},
        "damage_at": at,
        "fits": fits,
    }
    if data.get("unloading") is not None:  # cyclic lab data or the solver's probes
        ps, pe, pn = (np.asarray(a, float) for a in data["unloading"])
        result["unloading"] = {
            "note": "U_E uses these unloading constants (interpolated in stress); D_Eu = 1 - E_u / E (loading E)",
            "axial_stress_pa": ps, "unloading_modulus_pa": pe, "unloading_poisson_ratio": pn,
            "D_Eu": 1.0 - pe / en.youngs_modulus_pa}
    series = {"axial_strain": e1, "lateral_strain": el, "volumetric_strain": ev, "axial_stress_pa": s1,
              "outer_work_j_per_m3": en.outer_work, "elastic_j_per_m3": en.elastic,
              "dissipated_j_per_m3": en.dissipated, "tangent_modulus_pa": et, "DW": dw, "DE": de}
    if dn is not None:
        series["Dn"] = dn
    if dae is not None:
        series["DAE"] = dae
    return result, series


def _clean(o):
    """JSON-safe copy: NaN/inf to None, arrays to lists."""
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, np.ndarray):
        return [_clean(float(v)) for v in o]
    if isinstance(o, (np.floating, float)):
        return float(o) if math.isfinite(float(o)) else None
    if isinstance(o, np.integer):
        return int(o)
    return o


# --------------------------------------------------------------------- plots
def write_outputs(out_dir, result, series, comparison=None):
    """analysis.json and pictures/damage.png, energy_densities.png under ``out_dir``."""
    from taichi_rock import io
    out_dir = pathlib.Path(out_dir)
    pics = out_dir / "pictures"
    pics.mkdir(parents=True, exist_ok=True)
    doc = dict(result)
    doc["series"] = series
    io.write_json(out_dir / "analysis.json", _clean(doc))
    from viz.analysis_plots import plot_damage, plot_energies  # only viz/ imports matplotlib
    plot_damage(series, result, pics / "damage.png")
    plot_energies(series, comparison, pics / "energy_densities.png")
    return out_dir / "analysis.json"


def _comparison_summary(cmp_):
    keys = ("rel_work_at_peak", "rel_elastic_at_peak", "rel_dissipated_at_peak", "max_abs_rel_work",
            "max_abs_rel_elastic", "max_abs_rel_dissipated", "dissipated_gap_over_work_at_peak", "youngs_modulus_pa",
            "poisson_ratio", "platen_strain_per_pa", "platen_stiffness_source", "axial_strain_source",
            "elastic_constants")
    out = {k: cmp_[k] for k in keys}
    out["at_peak_j_per_m3"] = {k: float(cmp_[k][-1]) for k in ("curve_work", "solver_work", "curve_elastic",
                                                               "solver_elastic", "curve_dissipated",
                                                               "solver_dissipated")}
    out["note"] = ("work and dissipated are increments from the first sample (the curves start after the "
                   "hydrostatic phase); elastic is absolute; rel = curve/solver - 1; max over samples above "
                   "20 % of the peak")
    return out


def run_analysis(path, out=None, youngs_modulus_pa=None, poisson_ratio=None, platen_correction=True):
    """Analyse a results folder or a lab CSV and write the outputs; returns (json path, result)."""
    path = pathlib.Path(path)
    comparison = None
    if path.is_dir():
        data, curves, summary = load_results_folder(path, platen_correction)
        out_dir = pathlib.Path(out) if out else path
    elif path.suffix.lower() == ".csv" and path.exists():
        data, curves, summary = load_lab_csv(path), None, None
        out_dir = pathlib.Path(out) if out else path.with_name(path.stem + "_analysis")
    else:
        raise FileNotFoundError(f"{path} is neither a results folder nor a .csv file")
    result, series = analyse(data, youngs_modulus_pa, poisson_ratio)
    if curves is not None and "external_work_j_per_m" in curves:
        comparison = energy.compare_with_solver(curves, summary, youngs_modulus_pa, poisson_ratio,
                                                platen_correction)
        result["solver_comparison"] = _comparison_summary(comparison)
        if summary.get("unload_probes") and (path / "unloading.csv").exists():
            from taichi_rock import io
            budget = {"note": "per probe, J/m^3: what the curves' U_D holds (taichi_rock.analysis.irrecoverable): "
                              "solver_irrecoverable = solver_dissipated + dissipated_unloading + locked_in"}
            try:
                budget["probes"] = irrecoverable.unloading_budget(io.read_curves(path / "unloading.csv"), curves,
                                                                  summary)
            except (ValueError, KeyError) as e:  # a damaged unloading.csv: keep the rest of the analysis
                budget["error"] = str(e)
            result["solver_comparison"]["unloading_budget"] = budget
    return write_outputs(out_dir, result, series, comparison), result


def format_summary(result):
    """A few lines in MPa for the terminal."""
    mpa = lambda v: "-" if v is None else f"{v / 1e6:.1f} MPa"  # noqa: E731
    lines = [f"peak axial stress {mpa(result['peak_stress_pa'])} (s3 = {mpa(result['confining_pa'])}), "
             f"E = {result['elastic_constants']['youngs_modulus_pa'] / 1e9:.2f} GPa, "
             f"nu = {result['elastic_constants']['poisson_ratio']:.3f} ({result['dimension']}D energy form)"]
    for k, t in result["thresholds"].items():
        if t["found"]:
            lines.append(f"  {k}: {mpa(t['stress_pa'])} = {t['fraction_of_peak']:.2f} of peak")
        else:
            lines.append(f"  {k}: not found ({t['note']})")
    e = result["energy_at_peak_j_per_m3"]
    lines.append(f"  at peak: U_F = {e['outer_work'] / 1e3:.1f}, U_E = {e['elastic'] / 1e3:.1f}, "
                 f"U_D = {e['dissipated'] / 1e3:.1f} kJ/m^3")
    pk = result["damage_at"]["peak"]
    rev = result["damage_at"].get("volumetric_reversal", {})
    fmt = lambda d: ", ".join(f"{k} = {v:.3f}" for k, v in d.items() if v is not None)  # noqa: E731
    lines.append(f"  damage at peak: {fmt(pk)}; at volumetric reversal: {fmt(rev)}")
    c = result.get("solver_comparison")
    if c:
        lines.append(f"  curve vs solver at peak: work {c['rel_work_at_peak']:+.1%}, elastic "
                     f"{c['rel_elastic_at_peak']:+.1%}, dissipated {c['rel_dissipated_at_peak']:+.1%} "
                     f"(gap = {c['dissipated_gap_over_work_at_peak']:.1%} of the work)")
        b = c.get("unloading_budget", {}).get("probes")
        if b and b[-1]["solver_dissipated"] > 0:
            d = b[-1]["solver_dissipated"]
            lines.append(f"  last unloading probe ({b[-1]['axial_stress_pa'] / 1e6:.1f} MPa): of the solver's dissipation D, "
                         f"{b[-1]['dissipated_unloading'] / d:.1%} more is dissipated while unloading and "
                         f"{b[-1]['locked_in'] / d:.1%} stays locked in; U_D read off the branch "
                         f"{b[-1]['curve_dissipated_released'] / b[-1]['solver_irrecoverable'] - 1:+.1%} of D + both")
    return "\n".join(lines)


def cmd_analyse(args):
    E = None if args.youngs_gpa is None else args.youngs_gpa * 1e9
    try:
        path, result = run_analysis(args.path, args.out, E, args.poisson, not args.no_platen_correction)
    except ValueError as e:
        print(f"error: {e}", file=__import__("sys").stderr)
        return 2
    print(format_summary(result))
    print(f"analysis in {path} and {path.parent / 'pictures'}/ (damage.png, energy_densities.png)")
    return 0


def add_parser(subparsers):
    """Register the ``analyse`` subcommand on an argparse subparsers object."""
    p = subparsers.add_parser("analyse", help="damage indices, energy densities and crack thresholds of a "
                                              "compression results folder or a lab CSV")
    p.add_argument("path", help="results folder (curves.csv + summary.json) or lab FILE.csv")
    p.add_argument("--out", default=None, help="output folder (default: the results folder, or FILE_analysis/)")
    p.add_argument("--youngs-gpa", type=float, default=None, help="Young's modulus for U_E [GPa] (default: fit)")
    p.add_argument("--poisson", type=float, default=None, help="Poisson's ratio for U_E (default: fit)")
    p.add_argument("--no-platen-correction", action="store_true",
                   help="use the platen displacement as the axial strain (results folders)")
    p.set_defaults(func=cmd_analyse)
    return p


def main(argv=None):
    """Stand-alone entry: ``python -m taichi_rock.analysis.cli_analyse DIR``."""
    import argparse
    ap = argparse.ArgumentParser(prog="taichi-rock")
    sub = ap.add_subparsers(dest="command", required=True)
    add_parser(sub)
    args = ap.parse_args(["analyse", *(argv if argv is not None else __import__("sys").argv[1:])])
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())

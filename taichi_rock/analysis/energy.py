"""Energy densities of compression tests from stress-strain curves (thesis Section 3.4.1.2).

Conventions
-----------
* Stresses are **compressive magnitudes** (positive in compression), as lab reports and the
  solver's ``curves.csv`` give them: ``s1`` the axial stress, ``s3`` the confining pressure.
* ``axial_strain`` is positive in shortening; ``lateral_strain`` is positive in **extension**
  (the ``curves.csv`` convention). The thesis's eps3 is compression positive: eps3 = -lateral.
* Energy densities in J/m^3 (= Pa). Stresses in Pa, moduli in Pa.

Equations (thesis numbering)
----------------------------
Outer work density (Eq. 3.12), 3D lab cylinder (s2 = s3, two lateral directions):
    ``U_F = int s1 d eps1 + 2 int s3 d eps3 = int s1 d eps1 - 2 int s3 d lateral``.
Elastic strain energy density (Eq. 3.15):
    ``U_E = [s1^2 + 2 (1 - mu) s3^2 - 4 mu s1 s3] / (2 E)``
(= [s1^2 + 2 s3^2 - 2 mu (2 s1 s3 + s3^2)]/(2E), the isotropic Hooke energy with s2 = s3).
Dissipated energy density (Eq. 3.16): ``U_D = U_F - U_E``.

The 2D plane-strain form (this program). A specimen in plane strain has one lateral
direction loaded by s3 and eps_zz = 0, so the out-of-plane stress does no work:
    ``U_F = int s1 d eps1 - int s3 d lateral``.
With the *apparent* (plane-strain) modulus E' and Poisson's ratio nu' that a 2D test measures
(E' = s1/eps1 and nu' = lateral/eps1 at s3 = 0; for an isotropic solid E' = E/(1 - nu^2),
nu' = nu/(1 - nu)), Hooke's law in the plane is eps1 = (s1 - nu' s3)/E',
eps3 = (s3 - nu' s1)/E', and the stored energy 1/2 (s1 eps1 + s3 eps3) is exactly
    ``U_E = [s1^2 + s3^2 - 2 nu' s1 s3] / (2 E')``.
Use ``dimension=3`` for lab cylinders and ``dimension=2`` for this program's results.

Origin of the integral. Curves start at their first sample, which for a triaxial test is
after the (not recorded) hydrostatic phase. The first sample is taken as undamaged:
``U_F(0) = U_E(0)`` and ``U_D(0) = 0`` (exact if loading up to it was elastic). Pass
``initial_work_j_per_m3`` to override.

Fits (Eqs. 3.17, 3.18; Table 3.7). Eq. 3.17, one test:
    ``y = A1 exp((s1 - A2)/A3) + A4``        (y = U_D in J/m^3 or E_T in Pa)
Eq. 3.18, several confining pressures at once:
    ``y = A5 exp((s1 + A6 s3 - A7)/A8) + A9``.
A1 and A2 enter Eq. 3.17 only as the product ``A1 exp(-A2/A3)`` (likewise A5 and A7 in Eq.
3.18), so they cannot both be fitted: the fit holds A2 (A7) at a chosen value (default 0) and
also returns the invariant amplitude ``A1 exp(-A2/A3)``. The sign in front of A6 is lost in
the text; ``+`` is the reading that makes Table 3.7's all-data E_T fit physical: with ``-``,
A6 = -3.98 gives E_T = -703 GPa at the s3 = 30 MPa peak (417 MPa), with ``+`` 34 GPa against
23 GPa from the single-pressure fit; and with A6 < 0 it makes damage at a given s1 fall as s3
rises, as the thesis states. (For U_D the evidence is weaker: at the three peaks the all-data
fit gives 60/99/119 kJ/m^3 with ``+`` and 68/152/246 with ``-``, against 92/336/386 from the
single-pressure fits; its r^2 is only 0.877.) ``r2`` is ``1 - SS_res/SS_tot`` (the definition that
reproduces Table 3.9).
"""
from __future__ import annotations

import csv
import pathlib
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import curve_fit

__all__ = [
    "outer_work_density",
    "elastic_energy_density",
    "energy_densities",
    "EnergyDensities",
    "elastic_constants_from_curve",
    "unloading_constants",
    "constants_along_loading",
    "eq_3_17",
    "eq_3_18",
    "fit_eq_3_17",
    "fit_eq_3_18",
    "ExponentialFit",
    "thesis_table_3_7",
    "specimen_area_m2",
    "platen_stiffness_from_rock",
    "platen_strain_per_pa",
    "compare_with_solver",
    "probes_of",
]

_LABDATA = pathlib.Path(__file__).resolve().parents[1] / "labdata" / "thesis_fit_parameters.csv"


def _r2(y, yhat):
    """Coefficient of determination 1 - SS_res/SS_tot (nan for constant data)."""
    y, yhat = np.asarray(y, float), np.asarray(yhat, float)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    if ss_tot == 0.0:
        return float("nan")
    return 1.0 - float(np.sum((y - yhat) ** 2)) / ss_tot


def _check_dimension(dimension):
    if dimension not in (2, 3):
        raise ValueError(f"dimension must be 2 (plane strain, this program) or 3 (lab cylinder), got {dimension!r}")


def _cumtrapz(y, x):
    out = np.zeros(len(x))
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))
    return out


# --------------------------------------------------------------------- densities
def outer_work_density(axial_strain, lateral_strain, axial_stress_pa, confining_pa=0.0, dimension=3,
                       initial_j_per_m3=0.0):
    """Cumulative work of the outer forces per unit volume U_F [J/m^3] (Eq. 3.12), trapezoidal.

    ``U_F = int s1 d eps1 - n int s3 d lateral`` with n = 2 lateral directions (``dimension=3``)
    or n = 1 (``dimension=2``, plane strain). Returns an array of len(axial_strain) that starts at
    ``initial_j_per_m3``. ``confining_pa`` is a scalar or one value per sample.
    """
    _check_dimension(dimension)
    e1 = np.asarray(axial_strain, float)
    el = np.asarray(lateral_strain, float)
    s1 = np.asarray(axial_stress_pa, float)
    s3 = np.broadcast_to(np.asarray(confining_pa, float), e1.shape)
    n_lat = 2 if dimension == 3 else 1
    return initial_j_per_m3 + _cumtrapz(s1, e1) - n_lat * _cumtrapz(s3, el)


def elastic_energy_density(axial_stress_pa, confining_pa, youngs_modulus_pa, poisson_ratio, dimension=3):
    """Elastic strain energy density U_E [J/m^3].

    3D (Eq. 3.15): ``[s1^2 + 2 (1 - mu) s3^2 - 4 mu s1 s3] / (2E)``.
    2D plane strain with apparent E', nu': ``[s1^2 + s3^2 - 2 nu' s1 s3] / (2E')``.
    E and mu are scalars or one value per sample (e.g. unloading constants along a curve).
    """
    _check_dimension(dimension)
    s1 = np.asarray(axial_stress_pa, float)
    s3 = np.asarray(confining_pa, float)
    E, mu = np.asarray(youngs_modulus_pa, float), np.asarray(poisson_ratio, float)
    if np.any(E <= 0):
        raise ValueError(f"Young's modulus must be positive, got {E.min() if E.ndim else float(E)} Pa")
    if dimension == 3:
        return (s1 ** 2 + 2.0 * (1.0 - mu) * s3 ** 2 - 4.0 * mu * s1 * s3) / (2.0 * E)
    return (s1 ** 2 + s3 ** 2 - 2.0 * mu * s1 * s3) / (2.0 * E)


def elastic_constants_from_curve(axial_strain, lateral_strain, axial_stress_pa, confining_pa=0.0,
                                 window=(0.1, 0.5)):
    """Young's modulus and Poisson's ratio of the (pre-peak) curve by linear least squares.

    Over the samples whose deviatoric stress s1 - s3 lies in ``window`` x its pre-peak maximum:
    E = d s1 / d eps1 and nu = d lateral / d eps1 (slopes, so strain offsets such as the
    hydrostatic phase of a triaxial test drop out). In a 2D run these are the apparent
    plane-strain E' and nu'. Returns (E [Pa], nu).
    """
    e1 = np.asarray(axial_strain, float)
    el = np.asarray(lateral_strain, float)
    s1 = np.asarray(axial_stress_pa, float)
    q = s1 - np.broadcast_to(np.asarray(confining_pa, float), s1.shape)
    ipk = int(np.argmax(s1))
    q_pk = q[ipk]
    sel = np.zeros(len(s1), bool)
    sel[: ipk + 1] = (q[: ipk + 1] >= window[0] * q_pk) & (q[: ipk + 1] <= window[1] * q_pk)
    if sel.sum() < 2:
        sel[: ipk + 1] = True
    if sel.sum() < 2:
        raise ValueError("need at least two pre-peak samples to estimate elastic constants")
    E = np.polyfit(e1[sel], s1[sel], 1)[0]
    nu = np.polyfit(e1[sel], el[sel], 1)[0]
    return float(E), float(nu)


def unloading_constants(axial_strain, lateral_strain, axial_stress_pa):
    """Unloading modulus E_u and Poisson's ratio nu_u of one unloading branch, by linear least
    squares over all of its samples: E_u = d s1 / d eps1, nu_u = d lateral / d eps1 (2D runs:
    the apparent plane-strain values, like ``elastic_constants_from_curve``). Returns (E_u, nu_u).

    Why least squares over the whole branch: a damaged specimen unloads stiffly at first and
    softer near zero stress (sliding cracks run back). On a coarse Coconino triaxial test
    (s3 = 10 MPa, seed 0) the stored strain energy at 0.8 / 0.9 / 0.97 of the peak was
    reproduced by the fitted E_u, nu_u to 0.21 / 0.14 / 0.17 %, by the chord between the
    branch's end points to 0.43 / 0.50 / 0.56 %, and by the loading E, nu to 1.5 / 3.2 / 3.5 %.
    """
    e1 = np.asarray(axial_strain, float)
    el = np.asarray(lateral_strain, float)
    s1 = np.asarray(axial_stress_pa, float)
    if len(e1) < 3 or np.ptp(e1) <= 0:
        raise ValueError("an unloading branch needs at least three samples with a strain range")
    E = np.polyfit(e1, s1, 1)[0]
    nu = np.polyfit(e1, el, 1)[0]
    if E <= 0:
        raise ValueError(f"the unloading branch has a non-positive slope ({E:.3g} Pa): not an elastic unloading")
    return float(E), float(nu)


def constants_along_loading(axial_stress_pa, youngs_modulus_pa, poisson_ratio, probe_stress_pa, probe_modulus_pa,
                            probe_poisson_ratio):
    """E and nu per sample of a loading curve from unloading probes (cyclic tests or the solver's
    probes): piecewise linear in the axial stress through the loading constants at the first
    sample and each probe, held constant beyond the last one. Returns (E array, nu array)."""
    s1 = np.asarray(axial_stress_pa, float)
    ps = np.concatenate([[s1[0]], np.asarray(probe_stress_pa, float)])
    pe = np.concatenate([[youngs_modulus_pa], np.asarray(probe_modulus_pa, float)])
    pn = np.concatenate([[poisson_ratio], np.asarray(probe_poisson_ratio, float)])
    order = np.argsort(ps, kind="stable")
    return np.interp(s1, ps[order], pe[order]), np.interp(s1, ps[order], pn[order])


@dataclass
class EnergyDensities:
    """Energy densities of one test, one value per sample [J/m^3].

    outer_work (U_F), elastic (U_E), dissipated (U_D = U_F - U_E); the constants used;
    ``peak_index`` the sample of the peak axial stress.
    """
    outer_work: np.ndarray
    elastic: np.ndarray
    dissipated: np.ndarray
    youngs_modulus_pa: float
    poisson_ratio: float
    dimension: int
    peak_index: int


def energy_densities(axial_strain, lateral_strain, axial_stress_pa, confining_pa=0.0, youngs_modulus_pa=None,
                     poisson_ratio=None, dimension=3, initial_work_j_per_m3=None, window=(0.1, 0.5),
                     unloading=None):
    """U_F (Eq. 3.12), U_E (Eq. 3.15) and U_D (Eq. 3.16) of a test, one value per sample.

    E and mu default to ``elastic_constants_from_curve`` (linear fit over ``window`` of the
    peak deviatoric stress). The first sample is taken as undamaged (U_F(0) = U_E(0)) unless
    ``initial_work_j_per_m3`` is given.

    ``unloading``: (axial stress, E_u, nu_u) of unloading branches (cyclic lab tests, or the
    solver's probes). Then U_E uses the unloading constants, interpolated in stress by
    ``constants_along_loading``: Xie et al. (2009) define U_E with the unloading modulus, which
    the thesis's Eq. 3.15 replaces by the initial E. With damage the two differ, and U_D, the
    small difference U_F - U_E, differs by much more (docs/energy.md). The returned
    ``youngs_modulus_pa`` and ``poisson_ratio`` stay the loading ones.
    """
    s1 = np.asarray(axial_stress_pa, float)
    s3 = np.broadcast_to(np.asarray(confining_pa, float), s1.shape)
    if youngs_modulus_pa is None or poisson_ratio is None:
        E_fit, nu_fit = elastic_constants_from_curve(axial_strain, lateral_strain, s1, s3, window)
        youngs_modulus_pa = E_fit if youngs_modulus_pa is None else youngs_modulus_pa
        poisson_ratio = nu_fit if poisson_ratio is None else poisson_ratio
    if unloading is None:
        ue = elastic_energy_density(s1, s3, youngs_modulus_pa, poisson_ratio, dimension)
    else:
        E_k, nu_k = constants_along_loading(s1, youngs_modulus_pa, poisson_ratio, *unloading)
        ue = elastic_energy_density(s1, s3, E_k, nu_k, dimension)
    w0 = ue[0] if initial_work_j_per_m3 is None else float(initial_work_j_per_m3)
    uf = outer_work_density(axial_strain, lateral_strain, s1, s3, dimension, w0)
    return EnergyDensities(uf, ue, uf - ue, float(youngs_modulus_pa), float(poisson_ratio), dimension,
                           int(np.argmax(s1)))


# --------------------------------------------------------------------- fits
def eq_3_17(s1, a1, a2, a3, a4):
    """Eq. 3.17: ``A1 exp((s1 - A2)/A3) + A4`` (SI: s1, A2, A3 in Pa)."""
    return a1 * np.exp((np.asarray(s1, float) - a2) / a3) + a4


def eq_3_18(s1, s3, a5, a6, a7, a8, a9):
    """Eq. 3.18: ``A5 exp((s1 + A6 s3 - A7)/A8) + A9`` (sign of A6 read as +, see module doc)."""
    return a5 * np.exp((np.asarray(s1, float) + a6 * np.asarray(s3, float) - a7) / a8) + a9


@dataclass
class ExponentialFit:
    """Parameters of Eq. 3.17 (A1..A4) or Eq. 3.18 (A5..A9) in SI, r^2, and the invariant
    amplitude (A1 exp(-A2/A3), or A5 exp(-A7/A8)) that the data determine."""
    equation: str
    params: dict
    r2: float
    amplitude: float
    n_points: int
    held: dict = field(default_factory=dict)

    def as_dict(self):
        return {"equation": self.equation, "params": dict(self.params), "r2": self.r2,
                "amplitude": self.amplitude, "n_points": self.n_points, "held": dict(self.held)}


def _linear_in_amplitude(z, y):
    """Least squares y = C exp(z) + D for fixed exponent z: returns C, D, SSE."""
    M = np.column_stack([np.exp(z - z.max()), np.ones_like(z)])
    coef, *_ = np.linalg.lstsq(M, y, rcond=None)
    sse = float(np.sum((M @ coef - y) ** 2))
    return coef[0] * np.exp(-z.max()), coef[1], sse


def fit_eq_3_17(axial_stress_pa, y, a2_pa=0.0):
    """Fit Eq. 3.17 to y(s1) (U_D or E_T); A2 held at ``a2_pa`` (it is not identifiable).

    A grid over A3 with the linear amplitude and offset solved exactly gives the start;
    ``scipy.optimize.curve_fit`` refines (A1, A3, A4).
    """
    s = np.asarray(axial_stress_pa, float)
    y = np.asarray(y, float)
    if len(s) < 4:
        raise ValueError(f"Eq. 3.17 has 3 free parameters; got {len(s)} points")
    span = float(s.max() - s.min())
    if span <= 0:
        raise ValueError("the axial stress does not vary: nothing to fit")
    best = None
    for a3 in span * np.geomspace(0.01, 10.0, 80):
        c, d, sse = _linear_in_amplitude((s - a2_pa) / a3, y)
        if best is None or sse < best[0]:
            best = (sse, c, a3, d)
    _, c0, a30, d0 = best
    f = lambda x, a1, a3, a4: eq_3_17(x, a1, a2_pa, a3, a4)  # noqa: E731
    try:
        scale = max(np.abs(y).max(), 1e-300)
        p, _ = curve_fit(lambda x, a1, a3, a4: f(x, a1 * scale, a3 * span, a4 * scale) / scale, s,
                         y / scale, p0=[c0 / scale, a30 / span, d0 / scale], maxfev=20000)
        a1, a3, a4 = p[0] * scale, p[1] * span, p[2] * scale
        if _r2(y, f(s, a1, a3, a4)) < _r2(y, f(s, c0, a30, d0)):
            raise RuntimeError("refinement did not improve")
    except (RuntimeError, ValueError, OverflowError):
        a1, a3, a4 = c0, a30, d0
    r2 = _r2(y, f(s, a1, a3, a4))
    return ExponentialFit("3.17", {"A1": float(a1), "A2": float(a2_pa), "A3": float(a3), "A4": float(a4)}, r2,
                          float(a1 * np.exp(-a2_pa / a3)), len(s), {"A2": float(a2_pa)})


def fit_eq_3_18(axial_stress_pa, confining_pa, y, a7_pa=0.0, p0=None):
    """Fit Eq. 3.18 to y(s1, s3) pooled over several confining pressures; A7 held at ``a7_pa``.

    ``p0`` = (A5, A6, A8, A9) start (SI); default: a grid over A6 and A8 with the amplitude
    and offset solved linearly.
    """
    s1 = np.asarray(axial_stress_pa, float)
    s3 = np.broadcast_to(np.asarray(confining_pa, float), s1.shape).astype(float)
    y = np.asarray(y, float)
    if len(s1) < 5:
        raise ValueError(f"Eq. 3.18 has 4 free parameters; got {len(s1)} points")
    span = float(s1.max() - s1.min())
    if p0 is None:
        best = None
        for a6 in np.linspace(-6.0, 6.0, 49):
            for a8 in span * np.geomspace(0.02, 5.0, 40):
                c, d, sse = _linear_in_amplitude((s1 + a6 * s3 - a7_pa) / a8, y)
                if best is None or sse < best[0]:
                    best = (sse, (c, a6, a8, d))
        p0 = best[1]
    scale = max(np.abs(y).max(), 1e-300)

    def model(X, a5, a6, a8, a9):
        return eq_3_18(X[0], X[1], a5 * scale, a6, a7_pa, a8 * span, a9 * scale) / scale

    a5, a6, a8, a9 = p0
    try:
        p, _ = curve_fit(model, np.vstack([s1, s3]), y / scale, p0=[a5 / scale, a6, a8 / span, a9 / scale],
                         maxfev=40000)
        cand = (p[0] * scale, p[1], p[2] * span, p[3] * scale)
        if _r2(y, eq_3_18(s1, s3, cand[0], cand[1], a7_pa, cand[2], cand[3])) >= \
                _r2(y, eq_3_18(s1, s3, a5, a6, a7_pa, a8, a9)):
            a5, a6, a8, a9 = cand
    except (RuntimeError, ValueError, OverflowError):
        pass
    r2 = _r2(y, eq_3_18(s1, s3, a5, a6, a7_pa, a8, a9))
    return ExponentialFit("3.18", {"A5": float(a5), "A6": float(a6), "A7": float(a7_pa), "A8": float(a8),
                                   "A9": float(a9)}, r2, float(a5 * np.exp(-a7_pa / a8)), len(s1),
                          {"A7": float(a7_pa)})


def thesis_table_3_7(path=_LABDATA):
    """Table 3.7 (Kirchberg II, lab) as ``{(quantity, s3 label): {A1..: SI value, 'r2': r2}}``.

    quantity is "U_D" or "E_T"; the s3 label is "10 MPa", "20 MPa", "30 MPa" (Eq. 3.17) or
    "all" (Eq. 3.18). Values in SI (J/m^3, Pa; A6 dimensionless).
    """
    out = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            if row["table"] != "3.7":
                continue
            quantity = row["model"][:3]  # "U_D" or "E_T"
            label = "all" if row["s3_set"].startswith("all") else row["s3_set"]
            out.setdefault((quantity, label), {})[row["parameter"]] = float(row["value"])
    return out


# --------------------------------------------------------------------- solver comparison
def specimen_area_m2(summary):
    """Initial specimen area width x height [m^2] of a results folder's summary.json."""
    o = summary.get("options", {})
    try:
        return float(o["width_m"]) * float(o["height_m"])
    except KeyError as e:
        raise KeyError(f"summary.json options lack {e}: cannot turn J/m into J/m^3") from None


def platen_stiffness_from_rock(summary):
    """The platens' default penalty stiffness for the rock of a results folder [Pa/m], or None.

    The loading uses the mean normal stiffness of the assembly's contact types; this is
    approximated by the mean over every mineral pair of the preset (exact for one mineral).
    None if the preset named in summary.json cannot be loaded.
    """
    try:
        from taichi_rock import rocks
        rock = rocks.load(summary["rock"])
    except Exception:  # a custom preset path that is gone, or no rock recorded
        return None
    n = len(rock.minerals)
    kn = [rock.contact_for(i, j).normal_stiffness_pa_per_m for i in range(n) for j in range(i, n)]
    return float(np.mean(kn))


def platen_strain_per_pa(curves, summary, area, platen_stiffness_pa_per_m=None):
    """Axial strain of the two penalty platen springs per Pa of axial stress, 2/(k_p H).

    Each platen pushes with k_p L (penetration) on a contact length L ~ width, so its
    penetration is s1/k_p and the two together shorten the measured platen distance by
    2 s1/k_p. k_p: the argument, else the rock preset's (``platen_stiffness_from_rock``),
    else an estimate from the final platen-spring energy in summary.json,
    U = s^2 A/(k_p H) (less reliable: after the peak the platen contact is uneven).
    Returns (strain per Pa or None, where k_p came from).
    """
    H = float(summary.get("options", {}).get("height_m", 0.0))
    kp, source = platen_stiffness_pa_per_m, "argument"
    if kp is None:
        kp, source = platen_stiffness_from_rock(summary), "rock preset"
    if kp is not None and H > 0:
        return 2.0 / (kp * H), source
    u = summary.get("energy_j_per_m", {}).get("platen_spring")
    s_final = float(np.asarray(curves["axial_stress_pa"])[-1])
    if u is None or s_final <= 0:
        return None, "none"
    return 2.0 * float(u) / (area * s_final ** 2), "final platen-spring energy"


def probes_of(summary):
    """The unloading probes of a results folder's summary.json as (stress, E_u, nu_u, sample)
    arrays, or None if the run had none."""
    pr = summary.get("unload_probes") or []
    if not pr:
        return None
    col = lambda k: np.array([p[k] for p in pr], float)  # noqa: E731
    return (col("axial_stress_pa"), col("unloading_modulus_pa"), col("unloading_poisson_ratio"),
            col("from_sample").astype(int))


def compare_with_solver(curves, summary, youngs_modulus_pa=None, poisson_ratio=None, platen_correction=True,
                        platen_stiffness_pa_per_m=None, window=(0.1, 0.5), axial_strain="specimen",
                        unloading=True):
    """Curve-based energy densities (2D, Eqs. 3.12-3.16) against the solver's energy account.

    ``curves``: the columns of a results folder's curves.csv (``taichi_rock.io.read_curves``);
    ``summary``: its summary.json. Up to the peak it compares, per sample k:

    * work:       U_F(k) - U_F(0)  vs  (W_ext(k) - W_ext(0))/A          (external_work)
    * elastic:    U_E(k)            vs  (zone + contact strain energy)(k)/A
    * dissipated: U_D(k) - U_D(0)  vs  increase of (contact + damping dissipation + kinetic)/A

    The curves start after the hydrostatic phase, hence increments from the first sample.

    Axial strain. ``axial_strain="specimen"`` uses the ``specimen_axial_strain`` column (a gauge
    on the specimen) where the curves have it. Otherwise (or with ``"platens"``) the platen
    displacement is used; it includes the penalty springs between platens and specimen, which
    the solver's external work (done on the nodes) excludes, so with ``platen_correction`` the
    strain is reduced by ``c (s1 - s1(0))``, c = 2/(k_p H) (``platen_strain_per_pa``).

    Elastic constants. With ``unloading`` and unloading probes in the summary (options
    ``unload_probe_every_pa`` / ``unload_probe_peak``), U_E uses the probes' E_u, nu_u
    (``energy_densities(unloading=...)``); otherwise the loading E', nu' over ``window``.

    Returns a dict of arrays (``curve_*``, ``solver_*``, ``rel_*`` = curve/solver - 1) for the
    samples up to the peak, and ``max_abs_rel_*`` over the samples where the axial stress
    exceeds 20 % of the peak (the first samples are tiny numbers), ``rel_*_at_peak``,
    ``dissipated_gap_over_work_at_peak`` = (curve - solver dissipated)/work at the peak, and
    with probes ``probe_samples`` / ``probe_rel_*`` at the probed samples up to the peak.
    """
    A = specimen_area_m2(summary)
    s1 = np.asarray(curves["axial_stress_pa"], float)
    ipk = int(np.argmax(s1))
    sl = slice(0, ipk + 1)
    s1 = s1[sl]
    s3 = float(summary.get("confining_pa", summary.get("options", {}).get("confining_pa", 0.0)) or 0.0)
    el = np.asarray(curves["lateral_strain"], float)[sl]
    if axial_strain not in ("specimen", "platens"):
        raise ValueError(f"axial_strain must be 'specimen' or 'platens', got {axial_strain!r}")
    c, c_source = None, "off"
    if axial_strain == "specimen" and "specimen_axial_strain" in curves:
        e1, c_source = np.asarray(curves["specimen_axial_strain"], float)[sl], "specimen gauge"
    else:
        e1 = np.asarray(curves["axial_strain"], float)[sl]
        if platen_correction:
            c, c_source = platen_strain_per_pa(curves, summary, A, platen_stiffness_pa_per_m)
        if c is not None:
            e1 = e1 - c * (s1 - s1[0])
    probes = probes_of(summary) if unloading else None
    if probes is not None:
        keep = probes[3] <= ipk
        probes = tuple(a[keep] for a in probes) if keep.any() else None
    en = energy_densities(e1, el, s1, s3, youngs_modulus_pa, poisson_ratio, dimension=2, window=window,
                          unloading=None if probes is None else probes[:3])
    col = lambda k: np.asarray(curves[k], float)[sl] / A  # noqa: E731
    w = col("external_work_j_per_m")
    stored = col("zone_strain_energy_j_per_m") + col("contact_strain_energy_j_per_m")
    diss = col("contact_dissipated_j_per_m") + col("damping_dissipated_j_per_m") + col("kinetic_energy_j_per_m")
    out = {
        "curve_work": en.outer_work - en.outer_work[0], "solver_work": w - w[0],
        "curve_elastic": en.elastic, "solver_elastic": stored,
        "curve_dissipated": en.dissipated - en.dissipated[0], "solver_dissipated": diss - diss[0],
        "axial_stress_pa": s1,
    }
    big = s1 >= 0.2 * s1[-1]
    for k in ("work", "elastic", "dissipated"):
        cur, sol = out[f"curve_{k}"], out[f"solver_{k}"]
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(sol != 0, cur / sol - 1.0, np.nan)
        out[f"rel_{k}"] = rel
        vals = rel[big & np.isfinite(rel)]
        out[f"max_abs_rel_{k}"] = float(np.max(np.abs(vals))) if len(vals) else float("nan")
        out[f"rel_{k}_at_peak"] = float(rel[-1])
    gap = out["curve_dissipated"][-1] - out["solver_dissipated"][-1]
    w_pk = out["solver_work"][-1]
    out["dissipated_gap_over_work_at_peak"] = float(gap / w_pk) if w_pk else float("nan")
    if probes is not None:
        k = probes[3]
        out["probe_samples"] = k
        out["probe_axial_stress_pa"] = s1[k]
        for q in ("work", "elastic", "dissipated"):
            out[f"probe_rel_{q}"] = out[f"rel_{q}"][k]
        out["probe_dissipated_gap_over_work"] = (out["curve_dissipated"][k] - out["solver_dissipated"][k]) / \
            np.where(out["solver_work"][k] != 0, out["solver_work"][k], np.nan)
    out.update(youngs_modulus_pa=en.youngs_modulus_pa, poisson_ratio=en.poisson_ratio, confining_pa=s3,
               platen_strain_per_pa=c, platen_stiffness_source=c_source, axial_strain_source=c_source,
               elastic_constants="unloading probes" if probes is not None else "loading curve",
               peak_index=ipk, area_m2=A)
    return out

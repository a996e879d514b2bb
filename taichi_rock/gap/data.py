"""Lab rows for the gap diagnosis: loading, selectors, and the calibration / withheld split.

Rows are those of the tidy lab table (``taichi_rock.labtable``: rock, test, s3_pa, load_ratio,
theta_deg, alpha, specimen, environment, observable, value, unit, scatter, censored, source,
note), in SI. Only rows the simulator can reproduce are used (``OBSERVABLES``); the others
are listed as skipped.

Selectors (``--withhold``): comma lists of ``key=value``, ``key>=value``, ``key<=value``
(and ``<``, ``>``, ``!=``) on the columns, all of which must hold; ``|`` separates
alternatives. Short keys: ``s3`` = ``s3_pa``, ``theta`` = ``theta_deg``. Values take the
units MPa, GPa, kPa, Pa, deg, s. Example: ``test=triaxial,s3>=20MPa``.

The withheld rows sit behind :class:`Withheld`: the diagnosis can see how many there are and
their conditions (to plan runs), but their values only through :meth:`Withheld.score`,
which may be called once and records when and by whom.
"""
from __future__ import annotations

import math
import re
import time

from .. import labtable
from ..params import ParameterError

# (test, observable) the simulator reproduces -> summary key of the scenario
OBSERVABLES = {
    ("ucs", "peak_axial_stress"): "peak_stress_pa",
    ("ucs", "youngs_modulus"): "youngs_modulus_pa",
    ("ucs", "poisson_ratio"): "poisson_ratio",
    ("ucs", "strain_at_peak"): "axial_strain_at_peak",
    ("ucs", "crack_initiation_stress"): "crack_initiation_stress_pa",
    ("triaxial", "peak_axial_stress"): "peak_stress_pa",
    ("triaxial", "youngs_modulus"): "youngs_modulus_pa",
    ("triaxial", "poisson_ratio"): "poisson_ratio",
    ("triaxial", "volumetric_reversal_stress"): "volumetric_reversal_stress_pa",
    ("triaxial", "crack_initiation_stress"): "crack_initiation_stress_pa",
    # the extended set (``synth.EXTENDED``): ucs and triaxial report the same seven observables
    ("ucs", "volumetric_reversal_stress"): "volumetric_reversal_stress_pa",
    ("ucs", "volumetric_strain_at_reversal"): "volumetric_strain_at_reversal",
    ("triaxial", "strain_at_peak"): "axial_strain_at_peak",
    ("triaxial", "volumetric_strain_at_reversal"): "volumetric_strain_at_reversal",
    ("brazilian", "tensile_strength"): "tensile_strength_pa",
    ("cstbd", "K_Ic"): "k_ic_pa_sqrt_m",
    ("cstbd", "K_IIc"): "k_iic_pa_sqrt_m",
    ("ccnbd", "K_Ic"): "k_ic_pa_sqrt_m",  # simulated by the CSTBD (2D has no chevron notch), as in calibrate
    ("creep-ucs", "lifetime"): "lifetime_s",
    ("creep-cstbd", "lifetime"): "lifetime_s",
}

# lab-like relative scatter assumed where a row gives none (stated in every report)
DEFAULT_COV = {"peak_axial_stress": 0.05, "youngs_modulus": 0.05, "poisson_ratio": 0.08, "strain_at_peak": 0.08,
               "volumetric_reversal_stress": 0.08, "tensile_strength": 0.10, "K_Ic": 0.08, "K_IIc": 0.10,
               "crack_initiation_stress": 0.15, "lifetime": 2.3, "volumetric_strain_at_reversal": 0.15}
# lifetime: one decade in ln units; crack initiation (an onset picked from acoustic emission or
# the lateral strain, e.g. Eberhardt et al. 1998): assumed to scatter more between specimens
# than the peak (an assumption, not a measured lab figure); the volumetric strain at the reversal
# (the largest compaction before dilatancy, from axial and lateral strain gauges): assumed as the
# crack initiation stress, an assumption too

ALIASES = {"s3": "s3_pa", "theta": "theta_deg", "lr": "load_ratio"}
UNIT = {"mpa": 1e6, "gpa": 1e9, "kpa": 1e3, "pa": 1.0, "deg": 1.0, "s": 1.0, "": 1.0}
OPS = ("<=", ">=", "!=", "=", "<", ">")


def row_id(r: dict) -> str:
    """A readable identifier of the measurement, e.g. ``triaxial peak_axial_stress s3=20MPa``."""
    cond = []
    if r.get("s3_pa") not in (None, 0.0) or r["test"] == "triaxial":
        cond.append(f"s3={r['s3_pa'] / 1e6:g}MPa")
    if r.get("load_ratio") is not None:
        cond.append(f"LR={r['load_ratio']:g}")
    if r.get("theta_deg") not in (None, 0.0):
        cond.append(f"theta={r['theta_deg']:g}")
    return " ".join([r["test"], r["observable"], *cond])


def condition_key(r: dict) -> tuple:
    """The simulated run a row needs: (test, s3, load ratio, theta)."""
    return (r["test"], r.get("s3_pa") or 0.0, r.get("load_ratio"), r.get("theta_deg") or 0.0)


def load_rows(path, rock: str | None = None) -> tuple[list, list]:
    """(usable rows, skipped rows with reason) of a lab CSV, optionally of one rock."""
    rows = labtable.load(path)
    if rock is not None:
        rows = [r for r in rows if r["rock"] == rock]
        if not rows:
            raise ParameterError(f"lab table {path}: no rows for rock {rock!r}")
    use, skipped = [], []
    for r in rows:
        if (r["test"], r["observable"]) not in OBSERVABLES:
            skipped.append((r, "not an observable the simulator reproduces"))
        elif not (r["value"] > 0):
            skipped.append((r, "value must be positive (the diagnosis works in log units)"))
        elif r["test"] == "triaxial" and not r["s3_pa"] and any(
                q["test"] == "ucs" and q["observable"] == r["observable"] for q in rows):
            skipped.append((r, "triaxial at s3 = 0 repeats the ucs row"))
        else:
            use.append(dict(r, id=row_id(r)))
    return merge_repeats(use), skipped


def merge_repeats(rows) -> list:
    """Repeated measurements of one quantity (several specimens): one row with their mean,
    their stated scatter (or, where none is stated, their spread) and ``n_specimens``; the
    diagnosis compares the simulated mean with that mean (``specimens``)."""
    merged = {}
    for r in rows:
        merged.setdefault((r["id"], r["censored"]), []).append(r)
    out = []
    for (_, _), rs in merged.items():
        if len(rs) == 1:
            out.append(rs[0])
            continue
        vals = [x["value"] for x in rs]
        mean = sum(vals) / len(vals)
        sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
        if rs[0]["scatter"] is not None:
            sc = rs[0]["scatter"] / rs[0]["value"] * mean  # the stated relative scatter of one specimen
        else:
            sc = sd
        out.append(dict(rs[0], value=mean, scatter=sc, source="; ".join(sorted({x["source"] for x in rs})),
                        note=f"mean of {len(rs)} rows", n_specimens=len(rs)))
    return out


def specimens(r: dict) -> int:
    """How many specimens a row's value is the mean of (1 unless ``merge_repeats`` merged it;
    a censored lifetime is always one run-out)."""
    return 1 if r.get("censored") else int(r.get("n_specimens") or 1)


def sigma_ln(r: dict) -> float:
    """Lab standard deviation of ln(value): scatter / value, or the default CoV of the observable."""
    if r["observable"] == "lifetime":
        return DEFAULT_COV["lifetime"]
    if r.get("scatter"):
        return float(r["scatter"]) / float(r["value"])
    return DEFAULT_COV.get(r["observable"], 0.1)


# ------------------------------------------------------------------ selectors
def _value(text: str):
    m = re.fullmatch(r"\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z]*)\s*", text)
    if not m:
        return text.strip()
    unit = m.group(2).lower()
    if unit not in UNIT:
        raise ParameterError(f"selector value {text!r}: unknown unit {m.group(2)!r}; valid: MPa, GPa, kPa, Pa, deg, s")
    return float(m.group(1)) * UNIT[unit]


def parse_selector(text: str) -> list:
    """``a=b,c>=d|e=f`` -> [[(key, op, value), ...], ...] (alternatives of conjunctions)."""
    if not text or not text.strip():
        raise ParameterError("selector is empty; expected e.g. 'test=triaxial,s3>=20MPa'")
    alts = []
    for alt in text.split("|"):
        terms = []
        for item in [t.strip() for t in alt.split(",") if t.strip()]:
            op = next((o for o in OPS if o in item), None)
            if op is None:
                raise ParameterError(f"selector term {item!r}: expected key=value, key>=value or key<=value")
            k, v = (x.strip() for x in item.split(op, 1))
            k = ALIASES.get(k, k)
            if k not in labtable.COLUMNS:
                raise ParameterError(f"selector key {k!r} unknown; valid: {', '.join(labtable.COLUMNS)} "
                                     f"(short: {', '.join(ALIASES)})")
            terms.append((k, op, _value(v)))
        alts.append(terms)
    return alts


def _holds(r, k, op, v):
    x = r.get(k)
    if isinstance(v, float):
        if x is None or isinstance(x, str):
            return op == "!="
        x = float(x)
        eps = 1e-9 * max(abs(v), 1.0)
        return {"=": abs(x - v) <= eps, "!=": abs(x - v) > eps, ">=": x >= v - eps, "<=": x <= v + eps,
                ">": x > v + eps, "<": x < v - eps}[op]
    x = "" if x is None else str(x).lower()
    if op == "=":
        return x == str(v).lower()
    if op == "!=":
        return x != str(v).lower()
    raise ParameterError(f"selector: {k}{op}{v} compares text; use = or !=")


def select(rows, selector) -> list:
    alts = parse_selector(selector) if isinstance(selector, str) else selector
    return [r for r in rows if any(all(_holds(r, k, op, v) for k, op, v in terms) for terms in alts)]


class Withheld:
    """Withheld rows: conditions visible, values scored once (the call is recorded)."""

    def __init__(self, rows, selector: str):
        self._rows = list(rows)
        self.selector = selector
        self.ids = [r["id"] for r in self._rows]
        self.conditions = [{k: v for k, v in r.items() if k not in ("value", "scatter", "note")} for r in self._rows]
        self.log = []

    def __len__(self):
        return len(self._rows)

    def score(self, scorer, who: str):
        """``scorer(rows) -> result`` once; a second call raises."""
        if self.log:
            raise RuntimeError(f"withheld rows were already scored ({self.log[0]}); a diagnosis scores them once")
        self.log.append({"by": who, "at": time.strftime("%Y-%m-%d %H:%M:%S"), "n_rows": len(self._rows)})
        return scorer(list(self._rows))


def split(rows, withhold: str):
    """(calibration rows, Withheld) by the selector, declared before any fitting."""
    held = select(rows, withhold)
    if not held:
        raise ParameterError(f"--withhold {withhold!r} selects no row; rows: {sorted({r['id'] for r in rows})}")
    ids = {id(r) for r in held}
    cal = [r for r in rows if id(r) not in ids]
    if not cal:
        raise ParameterError(f"--withhold {withhold!r} selects every row; nothing is left to calibrate on")
    return cal, Withheld(held, withhold)

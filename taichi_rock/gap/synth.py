"""Synthetic "lab" data for twin experiments (``taichi-rock gap synth``): the simulator with
one effect switched on at a given strength, on a specimen realisation the diagnosis never
uses (seed 1000 + seed), plus lab-like noise (relative sd ``data.DEFAULT_COV`` per
observable, drawn from a generator seeded by ``seed``; ``NOISE_STREAM``). The rows are written in the
lab-table schema, so ``gap diagnose`` reads them like real data and is not told the effect.
``--tests extended`` adds to the standard list's UCS and triaxial tests the observables each has
that the other lacks (``EXTRA_OBSERVED``), on a noise stream of their own: the standard rows keep
their values.
"""
from __future__ import annotations

import csv
import io
import re

import numpy as np

from ..io import atomic_write_text
from ..labtable import COLUMNS
from ..params import ParameterError
from .data import DEFAULT_COV, row_id
from .simulators import point

STANDARD = "ucs,brazilian,cstbd:theta=0,triaxial:s3=10/20/30MPa"
OBSERVED = {"ucs": ("peak_axial_stress", "youngs_modulus", "poisson_ratio", "strain_at_peak", "crack_initiation_stress"),
            "triaxial": ("peak_axial_stress", "youngs_modulus", "poisson_ratio", "volumetric_reversal_stress",
                         "crack_initiation_stress"),
            "brazilian": ("tensile_strength",), "cstbd": ("K_Ic",), "creep-ucs": ("lifetime",),
            "creep-cstbd": ("lifetime",)}
# ``ucs+`` / ``triaxial+``: the test with these too, so that both report the same seven observables,
# as a lab with axial and lateral strain gauges reports them: the volumetric reversal (crack damage
# stress and the compaction there) and the strain at the peak; EXTENDED: the standard list so
EXTRA_OBSERVED = {"ucs": ("volumetric_reversal_stress", "volumetric_strain_at_reversal"),
                  "triaxial": ("strain_at_peak", "volumetric_strain_at_reversal")}
EXTENDED = "ucs+,brazilian,cstbd:theta=0,triaxial+:s3=10/20/30MPa"
UNITS = {"lifetime": "s", "poisson_ratio": "dimensionless", "strain_at_peak": "dimensionless", "K_Ic": "Pa*m^0.5",
         "volumetric_strain_at_reversal": "dimensionless"}
SCALE = {"mpa": 1e6, "gpa": 1e9, "kpa": 1e3, "pa": 1.0, "deg": 1.0, "": 1.0}
# noise streams: observables added after the first twin tables draw their lab noise from a
# stream of their own, so that the rows that were there before keep their values
NOISE_STREAM = {"crack_initiation_stress": 1, **{(t, o): 2 for t, obs in EXTRA_OBSERVED.items() for o in obs}}
KEYS = {"s3": "s3_pa", "theta": "theta_deg", "lr": "load_ratio", "load_ratio": "load_ratio"}


def parse_tests(spec: str) -> list:
    """``ucs,cstbd:theta=0,triaxial:s3=10/20/30MPa`` -> condition rows (no values); ``standard``
    is ``STANDARD``, ``extended`` is ``EXTENDED``, and a test named with a trailing ``+`` has its
    ``EXTRA_OBSERVED`` too."""
    spec = {"standard": STANDARD, "extended": EXTENDED}.get(spec.strip(), spec)
    rows = []
    for item in [t.strip() for t in spec.split(",") if t.strip()]:
        test, _, cond = item.partition(":")
        test, extra = test.strip().rstrip("+"), test.strip().endswith("+")
        if test not in OBSERVED:
            raise ParameterError(f"--tests: test {test!r} unknown; valid: {', '.join(OBSERVED)} (or 'standard', "
                                 "'extended')")
        if extra and test not in EXTRA_OBSERVED:
            raise ParameterError(f"--tests {item!r}: only {', '.join(t + '+' for t in EXTRA_OBSERVED)} have extra "
                                 "observables")
        key, values = None, [None]
        if cond:
            m = re.fullmatch(r"\s*([a-z_0-9]+)\s*=\s*([-+0-9.eE/]+)\s*([A-Za-z]*)\s*", cond)
            if not m or m.group(1) not in KEYS:
                raise ParameterError(f"--tests {item!r}: condition must be KEY=V1/V2/...UNIT with KEY in "
                                     f"{sorted(KEYS)}")
            key = KEYS[m.group(1)]
            unit = m.group(3).lower()
            if unit not in SCALE:
                raise ParameterError(f"--tests {item!r}: unknown unit {m.group(3)!r}; valid: MPa, GPa, kPa, Pa, deg")
            try:
                values = [float(v) * SCALE[unit] for v in m.group(2).split("/")]
            except ValueError:
                raise ParameterError(f"--tests {item!r}: {m.group(2)!r} is not a /-list of numbers") from None
        if test == "triaxial" and key != "s3_pa":
            raise ParameterError(f"--tests {item!r}: triaxial needs s3=..., e.g. triaxial:s3=10/20/30MPa")
        if test.startswith("creep") and key != "load_ratio":
            raise ParameterError(f"--tests {item!r}: creep tests need lr=..., e.g. creep-ucs:lr=0.8/0.85/0.9")
        for v in values:
            for obs in OBSERVED[test] + (EXTRA_OBSERVED[test] if extra else ()):
                r = {c: None for c in COLUMNS}
                r.update(test=test, observable=obs, censored=False, s3_pa=0.0 if test in ("ucs", "triaxial") else None)
                if key:
                    r[key] = v
                r["id"] = row_id(r)
                rows.append(r)
    return rows


def noise_stream(row) -> int:
    """The lab noise stream of a row: its (test, observable)'s or its observable's, else 0."""
    return NOISE_STREAM.get((row["test"], row["observable"]), NOISE_STREAM.get(row["observable"], 0))


def specimen_seed(seed: int, j: int) -> int:
    """Realisation of synthetic specimen j (0, 1, ...) of lab seed ``seed``: 1000 + seed, then
    2000 + seed, ... (never a seed the diagnosis runs)."""
    return 1000 * (1 + int(j)) + int(seed)


def synthesize(sim, rock: str, tests: str, effects: dict, seed: int, factors=None, specimens=1) -> list:
    """Rows with values: the simulator at ``effects`` on ``specimens`` realisations
    (``specimen_seed``) per condition, each times lab noise, one row per specimen (a lab
    table lists each specimen; the loader and ``gap.twins`` merge them into their mean,
    ``data.merge_repeats``). A row the simulation could not measure (no positive finite
    value, e.g. a Poisson's ratio that came out <= 0, or a run that failed) is left out, as a
    lab would not report it; the noise draws of the other rows are the same either way, and
    specimen 0 draws first, so its rows do not depend on ``specimens``."""
    if int(specimens) < 1:
        raise ParameterError(f"specimens = {specimens}: must be >= 1")
    rows = parse_tests(tests)
    pts = [point(factors=factors, effects=effects, seed=specimen_seed(seed, j)) for j in range(int(specimens))]
    vals_all = sim.observe(pts, rows, allow_failed=True)
    streams = [np.random.default_rng([int(seed), 7])] + [np.random.default_rng([int(seed), 7, k])
                                                         for k in sorted(set(NOISE_STREAM.values()))]
    tag = ",".join(f"{k}={v:g}" for k, v in sorted(effects.items())) or "none"
    out = []
    for j, vals in enumerate(vals_all):
        for r in rows:
            cov = DEFAULT_COV.get(r["observable"], 0.1)
            noise = float(np.exp(cov * streams[noise_stream(r)].standard_normal()))
            if not (np.isfinite(vals[r["id"]]) and vals[r["id"]] > 0):
                continue
            v = vals[r["id"]] * noise
            out.append(dict(r, rock=rock, value=v, unit=UNITS.get(r["observable"], "Pa"),
                            scatter=None if r["observable"] == "lifetime" else cov * v,
                            source=f"synthetic: gap synth seed {seed}" + (f" specimen {j + 1}" if specimens > 1 else ""),
                            note=f"hidden effect {tag} (not read by gap diagnose)"))
    return out


def write_csv(path, rows):
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: ("" if r.get(c) is None else ("true" if r[c] is True else "false" if r[c] is False else r[c]))
                    for c in COLUMNS})
    atomic_write_text(path, buf.getvalue())

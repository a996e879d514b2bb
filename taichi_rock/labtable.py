"""Validated loader for the tidy lab tables of ``taichi_rock/labdata`` (one measurement per row).

Schema (``taichi_rock/labdata/README.md``), every column required, extra columns kept as text::

    rock,test,s3_pa,load_ratio,theta_deg,alpha,specimen,environment,observable,value,unit,scatter,censored,source,note

``load(path)`` returns one dict per data row:

* ``s3_pa``, ``load_ratio``, ``theta_deg``, ``alpha``, ``value``, ``scatter`` as float
  (``None`` where the cell is empty; ``value`` must not be empty);
* ``censored`` as bool (the cell must read ``true`` or ``false``, any case);
* every other column as the stripped text.

Units (column ``unit``): the SI units ``Pa``, ``dimensionless``, ``s``, ``N``, ``Pa*m^0.5``,
``kg/m3``, ``N/m`` and ``m`` are kept as they are; ``MPa`` and ``GPa`` are converted to ``Pa``
and ``MPa*m^0.5`` to ``Pa*m^0.5``: ``value`` and ``scatter`` are multiplied by 1e6, 1e9 or 1e6
and ``unit`` is rewritten to the SI unit. (``m`` is listed because the shipped theory table
gives the critical crack length in m.)

Every problem raises :class:`taichi_rock.params.ParameterError` naming the file, the row
(``row n`` = n-th data row, ``line`` = line in the file with the header on line 1), the
column, the value and what is allowed: a missing file, missing columns, an unknown unit, a
cell that is not a number, a ``censored`` cell that is not true/false, and duplicate rows
(same rock, test, conditions, observable, value and source).
"""
from __future__ import annotations

import csv
import math
import os
import pathlib

from .params import ParameterError

COLUMNS = ("rock", "test", "s3_pa", "load_ratio", "theta_deg", "alpha", "specimen", "environment", "observable",
           "value", "unit", "scatter", "censored", "source", "note")
NUMERIC = ("s3_pa", "load_ratio", "theta_deg", "alpha", "value", "scatter")
CONDITIONS = ("s3_pa", "load_ratio", "theta_deg", "alpha", "specimen", "environment")
# columns that make two rows the same measurement
IDENTITY = ("rock", "test", *CONDITIONS, "observable", "value", "source")

SI_UNITS = ("Pa", "dimensionless", "s", "N", "Pa*m^0.5", "kg/m3", "N/m", "m")
CONVERTED = {"MPa": (1e6, "Pa"), "GPa": (1e9, "Pa"), "MPa*m^0.5": (1e6, "Pa*m^0.5")}
KNOWN_UNITS = SI_UNITS + tuple(CONVERTED)


def load(path: str | os.PathLike) -> list[dict]:
    """Rows of the tidy lab table at ``path``, validated, numbers as float, in SI (see module docstring)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise ParameterError(f"lab table {str(path)!r} does not exist (expected a CSV file with the columns "
                             f"{', '.join(COLUMNS)})")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise ParameterError(f"lab table {str(path)!r} is empty; expected a header row with the columns "
                                 f"{', '.join(COLUMNS)}")
        header = [h.strip() for h in header]
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise ParameterError(f"lab table {str(path)!r}: missing column(s) {', '.join(missing)}; expected columns: "
                                 f"{', '.join(COLUMNS)}")
        rows, seen = [], {}
        n = 0
        for cells in reader:
            if not any(c.strip() for c in cells):
                continue
            n += 1
            where = f"lab table {str(path)!r}, row {n} (line {reader.line_num})"
            if len(cells) != len(header):
                raise ParameterError(f"{where}: {len(cells)} cells, the header has {len(header)}")
            row = _row(dict(zip(header, (c.strip() for c in cells))), where)
            key = tuple(row[c] for c in IDENTITY)
            if key in seen:
                raise ParameterError(f"{where} duplicates row {seen[key][0]} (line {seen[key][1]}): same rock, test, "
                                     f"conditions, observable, value and source ({row['rock']}, {row['test']}, "
                                     f"{row['observable']} = {row['value']:g} {row['unit']}); remove one of them")
            seen[key] = (n, reader.line_num)
            rows.append(row)
    return rows


def _row(raw: dict, where: str) -> dict:
    row = dict(raw)
    for c in NUMERIC:
        text = raw[c]
        if text == "":
            if c == "value":
                raise ParameterError(f"{where}, column value: empty; every row needs a numeric value")
            row[c] = None
            continue
        try:
            v = float(text)
        except ValueError:
            raise ParameterError(f"{where}, column {c}: {text!r} is not a number") from None
        if not math.isfinite(v):
            raise ParameterError(f"{where}, column {c}: {text!r} must be a finite number")
        row[c] = v
    flag = raw["censored"].lower()
    if flag not in ("true", "false"):
        raise ParameterError(f"{where}, column censored: {raw['censored']!r} must be true or false")
    row["censored"] = flag == "true"
    unit = raw["unit"]
    if unit not in KNOWN_UNITS:
        raise ParameterError(f"{where}, column unit: {unit!r} is not a known unit; known: {', '.join(KNOWN_UNITS)}")
    if unit in CONVERTED:
        scale, si = CONVERTED[unit]
        row["value"] *= scale
        if row["scatter"] is not None:
            row["scatter"] *= scale
        row["unit"] = si
    return row

"""Rock presets: TOML files that fill :class:`taichi_rock.params.Rock`.

Shipped presets live in ``rocks/data/<name>.toml``; a user passes a path to their own
file anywhere a rock name is accepted. Calibrated presets are saved as
``<rock>-calibrated.toml`` in the same folder or in a user folder.
"""
from __future__ import annotations

import os
import pathlib

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from ..params import ContactParams, IntraGranular, Mineral, ParameterError, Rock

DATA_DIR = pathlib.Path(__file__).with_name("data")
_CONTACT_KEYS = {f for f in ContactParams.__dataclass_fields__}
_MINERAL_KEYS = {"name", "density_kg_m3", "bulk_modulus_pa", "shear_modulus_pa", "youngs_modulus_pa", "poisson_ratio",
                 "volume_fraction", "contact", "provenance", "description"}


def available() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in DATA_DIR.glob("*.toml"))


def _contact(d: dict, where: str) -> ContactParams:
    unknown = set(d) - _CONTACT_KEYS - {"provenance", "minerals"}
    if unknown:
        raise ParameterError(f"{where}: unknown contact parameter(s) {sorted(unknown)}; known: {sorted(_CONTACT_KEYS)}")
    missing = {"normal_stiffness_pa_per_m", "shear_stiffness_pa_per_m", "tensile_strength_pa", "cohesion_pa",
               "friction_angle_deg"} - set(d)
    if missing:
        raise ParameterError(f"{where}: missing contact parameter(s) {sorted(missing)}")
    return ContactParams(**{k: v for k, v in d.items() if k in _CONTACT_KEYS})


def _mineral(d: dict) -> Mineral:
    name = d.get("name", "")
    where = f"mineral {name!r}"
    unknown = set(d) - _MINERAL_KEYS
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {sorted(unknown)}; known: {sorted(_MINERAL_KEYS)}")
    if "contact" not in d:
        raise ParameterError(f"{where}: missing [minerals.contact] table")
    contact = _contact(d["contact"], where)
    frac = d.get("volume_fraction", 1.0)
    rho = d.get("density_kg_m3")
    if rho is None:
        raise ParameterError(f"{where}: missing density_kg_m3")
    if "bulk_modulus_pa" in d and "shear_modulus_pa" in d:
        return Mineral(name, rho, d["bulk_modulus_pa"], d["shear_modulus_pa"], contact, frac)
    if "youngs_modulus_pa" in d and "poisson_ratio" in d:
        return Mineral.from_young(name, rho, d["youngs_modulus_pa"], d["poisson_ratio"], contact, frac)
    raise ParameterError(f"{where}: give bulk_modulus_pa and shear_modulus_pa, or youngs_modulus_pa and poisson_ratio")


def from_dict(d: dict, default_name: str = "rock") -> Rock:
    minerals = tuple(_mineral(m) for m in d.get("minerals", []))
    names = [m.name for m in minerals]
    for p in d.get("contact_pairs", []):
        if not (isinstance(p.get("minerals"), list) and len(p["minerals"]) == 2 and set(p["minerals"]) <= set(names)):
            raise ParameterError(f"contact pair minerals = {p.get('minerals')!r}: must be two of the rock's mineral "
                                 f"names {names}")
    pairs = tuple((p["minerals"][0], p["minerals"][1], _contact(p, f"contact pair {p.get('minerals')}"))
                  for p in d.get("contact_pairs", []))
    known = {"name", "description", "provenance", "grain_edge_m", "zone_edge_m", "coarse_grain_edge_m", "minerals", "contact_pairs",
             "subcritical", "calibration", "intra_granular", "friction_halving_stress_pa"}
    unknown = set(d) - known
    if unknown:  # a typo would otherwise fall back silently to a default (e.g. grain_edge_m)
        import difflib
        hints = [f"{k!r} (did you mean {m[0]!r}?)" if (m := difflib.get_close_matches(k, known, 1)) else repr(k)
                 for k in sorted(unknown)]
        raise ParameterError(f"rock {d.get('name', default_name)!r}: unknown top-level key(s) {', '.join(hints)}; "
                             f"known: {sorted(known)}")
    return Rock(name=d.get("name", default_name), minerals=minerals,
                grain_edge_m=d.get("grain_edge_m", Rock.grain_edge_m), zone_edge_m=d.get("zone_edge_m"),
                coarse_grain_edge_m=d.get("coarse_grain_edge_m"),
                description=d.get("description", ""), provenance=d.get("provenance", ""),
                contact_pairs=pairs, subcritical=dict(d.get("subcritical", {})),
                intra_granular=_intra_granular(d.get("intra_granular")),
                friction_halving_stress_pa=d.get("friction_halving_stress_pa"),
                extra={k: v for k, v in d.items() if k not in known or k == "calibration"})


def _intra_granular(t):
    """``[intra_granular]`` table (cuts, strength_factor, stiffness_factor) or None."""
    if t is None:
        return None
    if not isinstance(t, dict):
        raise ParameterError(f"intra_granular must be a table (cuts, strength_factor, stiffness_factor), got {t!r}")
    valid = {"cuts", "strength_factor", "stiffness_factor"}
    if set(t) - valid:
        raise ParameterError(f"intra_granular: unknown key(s) {sorted(set(t) - valid)}; valid: {sorted(valid)}")
    return IntraGranular(**t)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dumps(d: dict) -> str:
    """TOML text of a preset dict (scalars, lists, tables, arrays of tables, one level of
    sub-tables): the inverse of the loader, for calibrated presets."""
    def block(header, table, arr=False):
        lines = [f"[[{header}]]" if arr else f"[{header}]"] if header else []
        subs = []
        for k, v in table.items():
            if isinstance(v, dict):
                subs.append((f"{header}.{k}" if header else k, v, False))
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                subs.extend((f"{header}.{k}" if header else k, x, True) for x in v)
            else:
                lines.append(f"{k} = {_toml_value(v)}")
        out = ["\n".join(lines)] if lines else []
        for h, t, a in subs:
            out.append(block(h, t, a))
        return "\n\n".join(out)
    return block("", d) + "\n"


def load_dict(name_or_path) -> tuple[dict, pathlib.Path]:
    """The raw preset dict (as in the TOML file) and its path."""
    p = _path(name_or_path)
    try:
        with open(p, "rb") as fh:
            return tomllib.load(fh), p
    except tomllib.TOMLDecodeError as e:
        raise ParameterError(f"rock file {str(p)!r} is not valid TOML: {e}") from None


def _path(name_or_path) -> pathlib.Path:
    p = pathlib.Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise ParameterError(f"rock file {str(p)!r} does not exist")
        return p
    p = DATA_DIR / f"{name_or_path}.toml"
    if not p.exists():
        raise ParameterError(f"unknown rock {str(name_or_path)!r}; valid names: {', '.join(available())} "
                             f"(or a path to a .toml preset)")
    return p


def load(name_or_path: str | os.PathLike) -> Rock:
    """Load a shipped preset by name (``coconino``, ``ldb``, ...) or a TOML file by path."""
    d, p = load_dict(name_or_path)
    return from_dict(d, default_name=p.stem)

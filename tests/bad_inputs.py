"""Bad inputs and the message each one gets (issue #10): the data behind ``docs/bad-inputs.md``.

``CASES`` is a list of :class:`Case` ``(category, description, trigger, pattern)``:

* ``category``: ``preset`` (a bad rock TOML file), ``scenario option`` (a scenario built in
  Python with a bad option, resolution or seed), ``CLI`` (``taichi_rock.cli.main`` with bad
  arguments) or ``CSV`` (a lab stress-strain CSV for ``taichi-rock analyse``, or a tidy lab
  table for :func:`taichi_rock.labtable.load`);
* ``description``: the bad input, as listed in the doc (unique);
* ``trigger(tmp)``: makes the input under the folder ``tmp`` and feeds it in. It either raises
  :class:`ParameterError` or, for command lines, returns a :class:`CliResult`
  (return code and captured stdout / stderr);
* ``pattern``: a regex the message must match (``re.search``): it checks that the message
  names the parameter, the value and what is valid.

Every trigger only validates: no model is built and nothing is stepped. ``outcome(case, tmp)``
runs one and returns its message; ``tests/test_bad_input_table.py`` checks them and
``tests/make_bad_input_table.py`` writes the doc.
"""
from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import pathlib
import re
from dataclasses import dataclass
from typing import Callable

import taichi_rock
from taichi_rock import labtable, rocks
from taichi_rock.params import ParameterError

from scenarios.compression import TriaxialCompression, UniaxialCompression
from scenarios.creep import CreepUCS
from scenarios.disc import CSTBD, Brazilian
from scenarios.edge_crack import EdgeCrack
from scenarios.fracture_pattern import FracturePattern
from scenarios.arch import Arch
from scenarios.tunnel import Tunnel

LAB_TABLE = pathlib.Path(taichi_rock.__file__).resolve().parent / "labdata" / "thesis_lab_data.csv"


class Case(tuple):
    """(category, description, trigger, pattern) with names."""
    __slots__ = ()

    def __new__(cls, category: str, description: str, trigger: Callable, pattern: str):
        return super().__new__(cls, (category, description, trigger, pattern))

    category = property(lambda self: self[0])
    description = property(lambda self: self[1])
    trigger = property(lambda self: self[2])
    pattern = property(lambda self: self[3])


@dataclass
class CliResult:
    rc: int
    stdout: str
    stderr: str


CASES: list[Case] = []


def add(category, description, trigger, pattern):
    CASES.append(Case(category, description, trigger, pattern))


# ----------------------------------------------------------------------------- helpers
def cli(*argv) -> CliResult:
    """Run ``taichi-rock ARGV`` in this process; argparse errors (SystemExit) give their code."""
    from taichi_rock.cli import main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 1
            if not isinstance(e.code, int) and e.code is not None:
                print(e.code, file=err)
    return CliResult(rc, out.getvalue(), err.getvalue())


def preset(tmp, edit=None, text=None):
    """Load a preset written to ``tmp/bad.toml``: the coconino preset changed by ``edit(dict)``, or ``text``."""
    d = copy.deepcopy(rocks.load_dict("coconino")[0])
    if edit is not None:
        edit(d)
    p = pathlib.Path(tmp) / "bad.toml"
    p.write_text(rocks.dumps(d) if text is None else text)
    return rocks.load(p)


def contact(**changes):
    return lambda d: d["minerals"][0]["contact"].update(changes)


def mineral(**changes):
    return lambda d: d["minerals"][0].update(changes)


def drop(*keys, contact_table=False):
    def edit(d):
        m = d["minerals"][0]
        for k in keys:
            (m["contact"] if contact_table else m).pop(k)
    return edit


def two_minerals(f1, f2, pair=None):
    """Coconino with a second mineral 'quartz' (a copy); fractions f1, f2; optional contact pair names."""
    def edit(d):
        q = copy.deepcopy(d["minerals"][0])
        q["name"] = "quartz"
        d["minerals"][0]["volume_fraction"], q["volume_fraction"] = f1, f2
        d["minerals"].append(q)
        if pair is not None:
            c = {k: v for k, v in q["contact"].items() if k != "provenance"}
            d["contact_pairs"] = [{"minerals": list(pair), **c}]
    return edit


def lab_curve(tmp, header=("axial_strain", "lateral_strain", "axial_stress_mpa"), n=8, edit=None):
    """``taichi-rock analyse`` on a lab stress-strain CSV of ``n`` rows (``edit(rows)`` changes the cells)."""
    rows = [[f"{1e-3 * i:g}", f"{-2e-4 * i:g}", f"{10.0 * i:g}"] for i in range(n)]
    if edit is not None:
        edit(rows)
    p = pathlib.Path(tmp) / "lab_curve.csv"
    with open(p, "w", newline="") as fh:
        fh.write("# lab curve with a bad cell (bad-input table)\n")
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return cli("analyse", p, "--out", pathlib.Path(tmp) / "analysis")


def tidy(tmp, edit=None, columns=labtable.COLUMNS, n=4):
    """:func:`labtable.load` of the first ``n`` rows of the shipped lab table, changed by ``edit(rows)``."""
    with open(LAB_TABLE, newline="") as fh:
        rows = list(csv.DictReader(fh))[:n]
    if edit is not None:
        edit(rows)
    p = pathlib.Path(tmp) / "lab_table.csv"
    with open(p, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return labtable.load(p)


def setcell(i, **cells):
    return lambda rows: rows[i].update(cells)


def creep_folder(tmp, with_run_json=True):
    """A creep-ucs results folder of an interrupted run whose checkpoint.npz is gone."""
    out = pathlib.Path(tmp) / "creep-run"
    out.mkdir(exist_ok=True)
    if with_run_json:
        (out / "run.json").write_text(json.dumps({"scenario": "creep-ucs", "rock": "kirchberg", "seed": 0,
                                                  "resolution": "coarse", "arch": "cpu", "precision": "f64",
                                                  "options": {"load_ratio": "0.9"}}))
    (out / "partial.json").write_text(json.dumps({"scenario": "creep-ucs", "partial": True}))
    return out


# ----------------------------------------------------------------------------- preset
P = "preset"
add(P, "negative contact normal stiffness (`normal_stiffness_pa_per_m = -2.9647e13`)",
    lambda t: preset(t, contact(normal_stiffness_pa_per_m=-2.9647e13)),
    r"normal_stiffness_pa_per_m = -29647000000000\.0 Pa/m is outside its valid range \(0, inf[\])]")
add(P, "zero contact shear stiffness",
    lambda t: preset(t, contact(shear_stiffness_pa_per_m=0.0)),
    r"shear_stiffness_pa_per_m = 0\.0 Pa/m is outside its valid range \(0, inf[\])]")
add(P, "Poisson's ratio 0.5 (`youngs_modulus_pa`, `poisson_ratio` form)",
    lambda t: preset(t, lambda d: (drop("bulk_modulus_pa", "shear_modulus_pa")(d),
                                   mineral(youngs_modulus_pa=24.8e9, poisson_ratio=0.5)(d))),
    r"sandstone\.poisson_ratio = 0\.5 is outside its valid range \(-1, 0\.5\)")
add(P, "negative bulk modulus",
    lambda t: preset(t, mineral(bulk_modulus_pa=-27.3e9)),
    r"sandstone\.bulk_modulus_pa = -27300000000\.0 Pa is outside its valid range \(0, inf[\])]")
add(P, "zero density",
    lambda t: preset(t, mineral(density_kg_m3=0.0)),
    r"sandstone\.density_kg_m3 = 0\.0 kg/m3 is outside its valid range \(0, inf[\])]")
add(P, "volume fractions 0.6 + 0.3 (do not sum to 1)",
    lambda t: preset(t, two_minerals(0.6, 0.3)),
    r"volume fractions of rock 'coconino' sum to 0\.9; they must sum to 1")
add(P, "volume fraction 1.2 of one mineral",
    lambda t: preset(t, mineral(volume_fraction=1.2)),
    r"sandstone\.volume_fraction = 1\.2 is outside its valid range \(0, 1\]")
add(P, "residual cohesion above the peak cohesion",
    lambda t: preset(t, contact(residual_cohesion_pa=50e6)),
    r"residual_cohesion_pa = 50000000\.0 Pa .*is outside its valid range \[0, 4\.5e\+07\].*residual <= peak")
add(P, "residual friction angle above the peak friction angle",
    lambda t: preset(t, contact(residual_friction_angle_deg=45.0)),
    r"residual_friction_angle_deg = 45\.0 deg.* is outside its valid range \[0, 39\].*residual <= peak")
add(P, "residual tensile strength above the peak tensile strength",
    lambda t: preset(t, contact(residual_tensile_strength_pa=20e6)),
    r"residual_tensile_strength_pa = .* is outside its valid range \[0, 1\.6e\+07\]")
add(P, "friction angle 90 deg",
    lambda t: preset(t, contact(friction_angle_deg=90.0, residual_friction_angle_deg=0.0)),
    r"friction_angle_deg = 90\.0 deg is outside its valid range \[0, 90\) deg")
add(P, "text where a number belongs (`tensile_strength_pa = \"16 MPa\"`)",
    lambda t: preset(t, contact(tensile_strength_pa="16 MPa")),
    r"tensile_strength_pa must be a number, got '16 MPa'")
add(P, "zone size larger than the grain size (`zone_edge_m = 0.003`, `grain_edge_m = 0.002`)",
    lambda t: preset(t, lambda d: d.update(zone_edge_m=0.003)),
    r"zone_edge_m = 0\.003 m .*outside its valid range \(0, 0\.002\].*<= grain_edge_m")
add(P, "negative grain size",
    lambda t: preset(t, lambda d: d.update(grain_edge_m=-0.002)),
    r"grain_edge_m = -0\.002 m is outside its valid range \(0, inf[\])] m")
add(P, "negative coarse grain size (`coarse_grain_edge_m = -0.004`)",
    lambda t: preset(t, lambda d: d.update(coarse_grain_edge_m=-0.004)),
    r"coarse_grain_edge_m = -0\.004 m is outside its valid range \(0, inf[\])] m")
add(P, "negative friction halving stress (`friction_halving_stress_pa = -4e8`)",
    lambda t: preset(t, lambda d: d.update(friction_halving_stress_pa=-4e8)),
    r"friction_halving_stress_pa = -400000000\.0 Pa is outside its valid range \(0, inf[\])] Pa")
add(P, "breakable grains with three cuts (`[intra_granular] cuts = 3`)",
    lambda t: preset(t, lambda d: d.update(intra_granular={"cuts": 3})),
    r"intra_granular\.cuts = 3 is outside its valid range \{1, 2\}")
add(P, "breakable grains with a negative strength factor (`[intra_granular] strength_factor = -1`)",
    lambda t: preset(t, lambda d: d.update(intra_granular={"strength_factor": -1.0})),
    r"intra_granular\.strength_factor = -1\.0 is outside its valid range \(0, inf\)")
add(P, "breakable grains softer than the grain boundaries (`[intra_granular] stiffness_factor = 0.5`)",
    lambda t: preset(t, lambda d: d.update(intra_granular={"stiffness_factor": 0.5})),
    r"intra_granular\.stiffness_factor = 0\.5 is outside its valid range \[1, inf\)")
add(P, "misspelt breakable-grain key (`[intra_granular] strenght_factor = 2`)",
    lambda t: preset(t, lambda d: d.update(intra_granular={"strenght_factor": 2.0})),
    r"intra_granular: unknown key\(s\) \['strenght_factor'\]; valid: \['cuts', 'stiffness_factor', 'strength_factor'\]")
add(P, "unknown top-level key (typo `grain_edg_m`)",
    lambda t: preset(t, lambda d: d.update(grain_edg_m=d.pop("grain_edge_m"))),
    r"unknown top-level key\(s\) 'grain_edg_m' \(did you mean 'grain_edge_m'\?\)")
add(P, "unknown mineral key (typo `volume_fration`)",
    lambda t: preset(t, lambda d: d["minerals"][0].update(volume_fration=d["minerals"][0].pop("volume_fraction"))),
    r"mineral 'sandstone': unknown key\(s\) \['volume_fration'\]; known: .*'volume_fraction'")
add(P, "unknown contact key (`cohesion` for `cohesion_pa`)",
    lambda t: preset(t, lambda d: d["minerals"][0]["contact"].update(
        cohesion=d["minerals"][0]["contact"].pop("cohesion_pa"))),
    r"unknown contact parameter\(s\) \['cohesion'\]; known: .*'cohesion_pa'")
add(P, "missing contact parameter (`friction_angle_deg`)",
    lambda t: preset(t, drop("friction_angle_deg", contact_table=True)),
    r"missing contact parameter\(s\) \['friction_angle_deg'\]")
add(P, "missing density",
    lambda t: preset(t, drop("density_kg_m3")),
    r"mineral 'sandstone': missing density_kg_m3")
add(P, "no elastic constants (neither K and G nor E and nu)",
    lambda t: preset(t, drop("bulk_modulus_pa", "shear_modulus_pa")),
    r"give bulk_modulus_pa and shear_modulus_pa, or youngs_modulus_pa and poisson_ratio")
add(P, "mineral without a `[minerals.contact]` table",
    lambda t: preset(t, drop("contact")),
    r"mineral 'sandstone': missing \[minerals\.contact\] table")
add(P, "no minerals",
    lambda t: preset(t, lambda d: d.update(minerals=[])),
    r"rock 'coconino' needs at least one mineral")
add(P, "two minerals with the same name",
    lambda t: preset(t, lambda d: (two_minerals(0.5, 0.5)(d), d["minerals"][1].update(name="sandstone"))),
    r"rock 'coconino' has duplicate mineral names \['sandstone', 'sandstone'\]")
add(P, "contact pair naming a mineral the rock does not have (`qartz`)",
    lambda t: preset(t, two_minerals(0.5, 0.5, pair=("sandstone", "qartz"))),
    r"contact pair minerals = \['sandstone', 'qartz'\]: must be two of the rock's mineral names "
    r"\['sandstone', 'quartz'\]")
add(P, "invalid TOML (`grain_edge_m = = 0.002`)",
    lambda t: preset(t, text='name = "x"\ngrain_edge_m = = 0.002\n'),
    r"rock file '.*bad\.toml' is not valid TOML: .*line 2")
add(P, "unknown preset name (`granit`)",
    lambda t: rocks.load("granit"),
    r"unknown rock 'granit'; valid names: .*coconino.*kirchberg.*\(or a path to a \.toml preset\)")
add(P, "preset file that does not exist",
    lambda t: rocks.load(pathlib.Path(t) / "missing.toml"),
    r"rock file '.*missing\.toml' does not exist")

# ----------------------------------------------------------------------------- scenario options
S = "scenario option"
add(S, "unknown option (`brazilian`, `diameter` for `diameter_m`)",
    lambda t: Brazilian(rock="coconino", options={"diameter": 0.05}),
    r"unknown option\(s\) \['diameter'\] for scenario 'brazilian'; valid: .*diameter_m")
add(S, "option out of range (`ucs`, `platen_friction_deg = 95`)",
    lambda t: UniaxialCompression(rock="coconino", options={"platen_friction_deg": 95}),
    r"option platen_friction_deg = 95 deg is outside its valid range \[0, 90\) deg")
add(S, "option that is not a number (`ucs`, `width_m = 'wide'`)",
    lambda t: UniaxialCompression(rock="coconino", options={"width_m": "wide"}),
    r"option width_m must be a number, got 'wide'")
add(S, "text option outside its choices (`ucs`, `predictor = 'secant'`)",
    lambda t: UniaxialCompression(rock="coconino", options={"predictor": "secant"}),
    r"option predictor = 'secant' must be one of elastic, off")
add(S, "negative confining pressure (`triaxial`, `confining_pa = -5e6`)",
    lambda t: TriaxialCompression(rock="coconino", options={"confining_pa": -5e6}),
    r"option confining_pa = -5000000\.0 Pa is outside its valid range \[0, inf[\])] Pa")
add(S, "negative unloading-probe spacing (`triaxial`, `unload_probe_every_pa = -1e6`)",
    lambda t: TriaxialCompression(rock="coconino", options={"unload_probe_every_pa": -1e6}),
    r"option unload_probe_every_pa = -1000000\.0 Pa is outside its valid range \[0, inf[\])] Pa")
add(S, "CSTBD `alpha = 1` (notch as long as the disc)",
    lambda t: CSTBD(rock="coconino", options={"alpha": 1.0}),
    r"option alpha = 1\.0 is outside its valid range \(0, 1\)")
add(S, "CSTBD notch longer than the disc allows at this grain size (`alpha = 0.95`)",
    lambda t: (lambda sc: sc.specimen(sc.grain_sizes()[0]))(CSTBD(rock="coconino", options={"alpha": 0.95})),
    r"notch length 2a = 0\.0475 m leaves less than one grain to the rim of the 0\.05 m disc "
    r"\(valid: alpha <= 0\.920 at grain size 0\.002 m\)")
add(S, "CSTBD notch angle 120 deg",
    lambda t: CSTBD(rock="coconino", options={"theta_deg": 120}),
    r"option theta_deg = 120 deg is outside its valid range \[0, 90\] deg")
add(S, "CSTBD unknown coefficient method (`method = 'foo'`)",
    lambda t: (lambda sc: sc.specimen(0.002))(CSTBD(rock="coconino", options={"method": "foo"})),
    r"option method = 'foo'; valid: dong, atkinson")
add(S, "tunnel opening outside the plate (`hole_diameter_m = 0.06`, `width_m = 0.05`)",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"hole_diameter_m": 0.06}),
    r"option hole_diameter_m = 0\.06 m must lie in \(0, width_m = 0\.05\) m")
add(S, "tunnel mode outside its choices (`mode = 'creep'`)",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "creep"}),
    r"option mode = 'creep' must be one of lifetime, strength, srm")
add(S, "tunnel strength reduction starting above its largest factor (`srm_f_start = 8`, `srm_f_max = 4`)",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"mode": "srm", "srm_f_start": 8,
                                                                     "srm_f_max": 4}),
    r"option srm_f_start = 8 is outside its valid range \(1, srm_f_max = 4\]")
add(S, "tunnel graded stiffness from an unknown measure (`stiffness_grading = 'area'`)",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"stiffness_grading": "area"}),
    r"option stiffness_grading = 'area' must be one of joint-density, size-function")
add(S, "tunnel outer boundary of an unknown kind (`boundary = 'periodic'`)",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"boundary": "periodic"}),
    r"option boundary = 'periodic' must be one of uniform, kirsch")
add(S, "tunnel stress ratio `k0 = 1.5`",
    lambda t: Tunnel(rock="kirchberg", resolution="coarse", options={"k0": 1.5}),
    r"option k0 = 1\.5 is outside its valid range \[0, 1\]")
add(S, "tunnel grain size too large for the ligament (`resolution = 0.02` m)",
    lambda t: Tunnel(rock="kirchberg", resolution=0.02).geometry(),
    r"grain edge d1 = 0\.02 m of resolution 0\.02 is larger than half the ligament \(W0 - D0\)/2 = 0\.01875 m")
add(S, "arch negative span (`span_m = -132`)",
    lambda t: Arch(options={"span_m": -132}),
    r"option span_m = -132 m is outside its valid range \(0, inf\) m")
add(S, "arch higher than long (`height_m = 200`, `span_m = 132`)",
    lambda t: Arch(options={"height_m": 200}),
    r"option height_m = 200 m is outside its valid range \(0, span_m = 132\) m")
add(S, "arch crown thicker than the arch is high (`crown_thickness_m = 30`)",
    lambda t: Arch(options={"crown_thickness_m": 30}),
    r"option crown_thickness_m = 30 m is outside its valid range \(0, height_m = 28\) m")
add(S, "arch springing above the intrados' crown (`spring_height_m = 23`)",
    lambda t: Arch(options={"spring_height_m": 23}),
    r"option spring_height_m = 23 m is outside its valid range \(0, height_m - crown_thickness_m = 22\) m")
add(S, "arch average initial microcrack `a0_mean_m = 0`",
    lambda t: Arch(options={"mode": "lifetime", "a0_mean_m": 0}),
    r"option a0_mean_m = 0 m is outside its valid range \(0, inf\) m")
add(S, "arch unknown mode (`mode = 'creep'`)",
    lambda t: Arch(options={"mode": "creep"}),
    r"option mode = 'creep'; valid: srm, lifetime \(CLI --srm, --lifetime\)")
add(S, "arch outline CSV that does not exist",
    lambda t: Arch(options={"outline_csv": str(pathlib.Path(t) / "arch.csv")}),
    r"option outline_csv = '.*arch\.csv': no such file \(give a CSV of x,y points in m\)")
add(S, "arch outline CSV with 2 points",
    lambda t: Arch(options={"outline_csv": outline(t, [(0, 0), (10, 0)])}),
    r"option outline_csv: the outline needs at least 3 distinct x,y points \(got 2\)")
add(S, "arch outline CSV that crosses itself (a bow tie)",
    lambda t: Arch(options={"outline_csv": outline(t, [(0, 0), (10, 0), (0, 5), (10, 5)])}),
    r"option outline_csv: the outline is self-intersecting or has zero area")
add(S, "arch outline CSV without a horizontal edge at its foot",
    lambda t: Arch(options={"outline_csv": outline(t, [(0, 0), (10, 2), (5, 6)])}),
    r"option outline_csv: the outline has no horizontal edge on its lowest y = 0 m")
add(S, "creep `load_ratio = 0`",
    lambda t: CreepUCS(rock="kirchberg", options={"load_ratio": 0}),
    r"option load_ratio = 0 is outside its valid range \(0, 2\]")
add(S, "creep `load_ratio = -0.5`",
    lambda t: CreepUCS(rock="kirchberg", options={"load_ratio": -0.5}),
    r"option load_ratio = -0\.5 is outside its valid range \(0, 2\]")
add(S, "creep law set the rock does not have (`law = 'HC-9'`)",
    lambda t: CreepUCS(rock="kirchberg", options={"law": "HC-9"}).law(),
    r"option law = 'HC-9': rock 'kirchberg' has subcritical sets \['C-1', 'C-2', 'HC-1', 'HC-2'\]")
add(S, "creep `law = auto` on a rock without a creep set (coconino)",
    lambda t: CreepUCS(rock="coconino").law(),
    r"rock 'coconino' has no creep parameter set \('HC-1', 'creep-hc'\); give --set law=NAME from \[.*edge-crack")
add(S, "creep law override that is not a number (`law_overrides = 'n_I=abc'`)",
    lambda t: CreepUCS(rock="kirchberg", options={"law_overrides": "n_I=abc"}).law(),
    r"law_overrides: n_I = 'abc' is not a number")
add(S, "creep time-step scheme unknown (`scheme = 'rk9'`)",
    lambda t: CreepUCS(rock="kirchberg", options={"scheme": "rk9"}).run(out=pathlib.Path(t) / "creep", progress=False),
    r"option scheme = 'rk9'; valid: error-controlled, thesis")
add(S, "creep `resume = true` without a checkpoint in the folder",
    lambda t: CreepUCS(rock="kirchberg", resolution="coarse", options={"resume": True}).run(
        out=creep_folder(t), progress=False),
    r"resume: no checkpoint in .*creep-run \(option resume needs a folder with checkpoint\.npz\)")
add(S, "boolean option that is not true/false (`resume = 'maybe'`)",
    lambda t: CreepUCS(rock="kirchberg", options={"resume": "maybe"}),
    r"option resume = 'maybe' must be true or false")
add(S, "unknown resolution (`resolution = 'ultra'`)",
    lambda t: UniaxialCompression(rock="coconino", resolution="ultra").grain_sizes(),
    r"resolution = 'ultra'; valid: 'thesis', 'coarse', 'fine' or a grain edge in m")
add(S, "negative resolution (`resolution = -0.001`)",
    lambda t: UniaxialCompression(rock="coconino", resolution=-0.001).grain_sizes(),
    r"resolution \(grain edge\) = -0\.001 m is outside its valid range \(0, inf[\])] m")
add(S, "grain size too large for the specimen (`ucs`, `width_m = 0.003` at 2 mm grains)",
    lambda t: UniaxialCompression(rock="coconino", options={"width_m": 0.003}).build(),
    r"grain_edge_m = 0\.002 m is too large for the specimen \(valid: <= half its smallest extent, 0\.0015 m\)")
add(S, "negative seed",
    lambda t: UniaxialCompression(rock="coconino", seed=-1),
    r"seed = -1 must be a non-negative integer")
add(S, "edge-crack `a0_m = 0.03` not shorter than `width_m = 0.025`",
    lambda t: EdgeCrack(rock="coconino", options={"a0_m": 0.03}),
    r"option a0_m = 0\.03 m must be shorter than the width width_m = 0\.025 m \(valid: 0 < a0_m < width_m\)")
add(S, "edge-crack contact length longer than half the ligament",
    lambda t: EdgeCrack(rock="coconino", options={"contact_length_m": 0.02}),
    r"option contact_length_m = 0\.02 m is too long for the ligament W - a0 = 0\.0225 m \(valid: <= half of it\)")
add(S, "fracture-pattern angle outside [0, 90] (`angles_deg = '0,30,120'`)",
    lambda t: FracturePattern(options={"angles_deg": "0,30,120"}),
    r"option angles_deg: 120 deg is outside its valid range \[0, 90\] deg")
add(S, "fracture-pattern angles that are not numbers (`angles_deg = '0,thirty'`)",
    lambda t: FracturePattern(options={"angles_deg": "0,thirty"}),
    r"option angles_deg = '0,thirty' must be comma-separated numbers \(deg\)")
add(S, "fracture-pattern repeated angle (`angles_deg = '0,30,30'`)",
    lambda t: FracturePattern(options={"angles_deg": "0,30,30"}),
    r"option angles_deg = '0,30,30' repeats an angle")


# ----------------------------------------------------------------------------- CLI
def out(t):
    return pathlib.Path(t) / "out"


def outline(t, pts):
    p = pathlib.Path(t) / "arch.csv"
    p.write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in pts))
    return str(p)


C = "CLI"
add(C, "`run` with an unknown scenario (`uc`)",
    lambda t: cli("run", "uc", "--out", out(t)),
    r"error: unknown scenario 'uc'; valid: .*\bucs\b")
add(C, "`run` with neither a scenario nor `--resume`",
    lambda t: cli("run", "--out", out(t)),
    r"error: give a scenario \(taichi-rock list shows them\) or --resume DIR")
add(C, "`run ucs --set width_m:0.05` (no `=`)",
    lambda t: cli("run", "ucs", "--set", "width_m:0.05", "--out", out(t)),
    r"error: --set expects NAME=VALUE, got 'width_m:0\.05'")
add(C, "`run ucs --set widht_m=0.05` (unknown option)",
    lambda t: cli("run", "ucs", "--set", "widht_m=0.05", "--out", out(t)),
    r"error: unknown option\(s\) \['widht_m'\] for scenario 'ucs'; valid: .*width_m")
add(C, "`run brazilian --set diameter_m=-0.05`",
    lambda t: cli("run", "brazilian", "--set", "diameter_m=-0.05", "--out", out(t)),
    r"error: option diameter_m = '-0\.05' m is outside its valid range \(0, inf[\])] m")
add(C, "`run ucs --rock granit` (unknown preset)",
    lambda t: cli("run", "ucs", "--rock", "granit", "--out", out(t)),
    r"error: unknown rock 'granit'; valid names: .*coconino")
add(C, "`run ucs --rock missing.toml` (no such file)",
    lambda t: cli("run", "ucs", "--rock", pathlib.Path(t) / "missing.toml", "--out", out(t)),
    r"error: rock file '.*missing\.toml' does not exist")
add(C, "`run ucs --resolution ultra`",
    lambda t: cli("run", "ucs", "--resolution", "ultra", "--out", out(t)),
    r"error: resolution = 'ultra'; valid: 'thesis', 'coarse', 'fine' or a grain edge in m")
add(C, "`run ucs --set width_m=0.003` (grain size too large; checked when the specimen is built)",
    lambda t: cli("run", "ucs", "--set", "width_m=0.003", "--out", out(t), "--quiet"),
    r"error: grain_edge_m = 0\.002 m is too large for the specimen \(valid: <= half its smallest extent, 0\.0015 m\)")
add(C, "`run ucs --seed abc` (argparse)",
    lambda t: cli("run", "ucs", "--seed", "abc", "--out", out(t)),
    r"error: argument --seed: invalid int value: 'abc'")
add(C, "`gap synth --effect platen_friction=1.5` (strength outside [0, 1])",
    lambda t: cli("gap", "synth", "--simulator", "analytic", "--effect", "platen_friction=1.5", "--out",
                  pathlib.Path(t) / "lab.csv"),
    r"error: strength of effect platen_friction = 1\.5 is outside its valid range \[0, 1\]")
add(C, "`gap synth --effect humidity=0.5` (unknown effect)",
    lambda t: cli("gap", "synth", "--simulator", "analytic", "--effect", "humidity=0.5", "--out",
                  pathlib.Path(t) / "lab.csv"),
    r"error: effect 'humidity' unknown; valid: .*placebo")
add(C, "`gap synth --tests triaxial` (no confining pressures)",
    lambda t: cli("gap", "synth", "--simulator", "analytic", "--effect", "none", "--tests", "triaxial", "--out",
                  pathlib.Path(t) / "lab.csv"),
    r"error: --tests 'triaxial': triaxial needs s3=\.\.\., e\.g\. triaxial:s3=10/20/30MPa")
add(C, "`gap synth --tests brazilian+` (a test without extra observables)",
    lambda t: cli("gap", "synth", "--simulator", "analytic", "--effect", "none", "--tests", "brazilian+", "--out",
                  pathlib.Path(t) / "lab.csv"),
    r"error: --tests 'brazilian\+': only ucs\+, triaxial\+ have extra observables")
add(C, "`gap diagnose --lab missing.csv`",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", pathlib.Path(t) / "missing.csv",
                  "--withhold", "test=ucs", "--out", out(t)),
    r"error: lab table '.*missing\.csv' does not exist")
add(C, "`gap diagnose --withhold s3>=20furlongs` (unknown unit)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "s3>=20furlongs", "--out", out(t)),
    r"error: selector value '20furlongs': unknown unit 'furlongs'; valid: MPa, GPa, kPa, Pa, deg, s")
add(C, "`gap diagnose --withhold test=bend` (selects no row)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "test=bend", "--out", out(t)),
    r"error: --withhold 'test=bend' selects no row")
add(C, "`gap diagnose --knob-bound tight` (argparse)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "test=ucs", "--knob-bound", "tight", "--out", out(t)),
    r"error: argument --knob-bound: invalid choice: 'tight' \(choose from '?design'?, '?wide'?\)")
add(C, "`gap diagnose --emulator-sd some` (argparse)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "test=ucs", "--emulator-sd", "some", "--out", out(t)),
    r"error: argument --emulator-sd: invalid choice: 'some' \(choose from '?include'?, '?interpolated'?, '?ignore'?\)")
add(C, "`gap diagnose --noise-corr per-row` (argparse)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "test=ucs", "--noise-corr", "per-row", "--out", out(t)),
    r"error: argument --noise-corr: invalid choice: 'per-row' \(choose from '?none'?, '?within-run'?\)")
add(C, "`gap diagnose --effect-seeds 5 --effect-seed-start 96` (would reach the hypercube's seeds)",
    lambda t: cli("gap", "diagnose", "--simulator", "analytic", "--lab", "thesis", "--rock", "kirchberg",
                  "--withhold", "test=ucs", "--effect-seeds", "5", "--effect-seed-start", "96", "--out", out(t)),
    r"error: --effect-seed-start 96: valid range 0-95 with 5 effect seeds")
add(C, "`gap wall --cache DIR` on a folder without runs",
    lambda t: cli("gap", "wall", "--cache", pathlib.Path(t) / "nowhere"),
    r"error: --cache .*nowhere: no runs folder there \(a gap cache holds runs/\)")
add(C, "`gap wall --least 0`",
    lambda t: cli("gap", "wall", "--least", "0"),
    r"error: argument --least: --least 0: must be >= 1")
add(C, "`run ucs --arch tpu` (argparse)",
    lambda t: cli("run", "ucs", "--arch", "tpu", "--out", out(t)),
    r"error: argument --arch: invalid choice: 'tpu' \(choose from '?cpu'?, '?gpu'?\)")
add(C, "`run --resume DIR` on a folder without `run.json`",
    lambda t: cli("run", "--resume", creep_folder(t, with_run_json=False)),
    r"error: --resume .*creep-run: no run\.json there \(not a results folder of taichi-rock run\)")
add(C, "`run --resume DIR` on a creep folder whose `checkpoint.npz` is missing",
    lambda t: cli("run", "--resume", creep_folder(t), "--quiet"),
    r"error: resume: no checkpoint in .*creep-run \(option resume needs a folder with checkpoint\.npz\)")
add(C, "`run ucs --set resume=true` (scenario without checkpoints)",
    lambda t: cli("run", "ucs", "--set", "resume=true", "--out", out(t)),
    r"error: scenario 'ucs' cannot be resumed \(only creep scenarios checkpoint\)")
add(C, "`run ucs --checkpoint-every 10`",
    lambda t: cli("run", "ucs", "--checkpoint-every", "10", "--out", out(t)),
    r"error: --checkpoint-every: scenario 'ucs' does not checkpoint")
add(C, "`run brazilian --srm` (a scenario without strength reduction)",
    lambda t: cli("run", "brazilian", "--srm", "--out", out(t)),
    r"error: --srm: scenario 'brazilian' has no mode 'srm' \(valid for: arch, tunnel\)")
add(C, "`run arch --lifetime --set mode=srm` (contradicting modes)",
    lambda t: cli("run", "arch", "--lifetime", "--set", "mode=srm", "--out", out(t)),
    r"error: --lifetime contradicts --set mode=srm")
add(C, "`run arch --srm --lifetime` (argparse)",
    lambda t: cli("run", "arch", "--srm", "--lifetime", "--out", out(t)),
    r"error: argument --lifetime: not allowed with argument --srm")
add(C, "`run arch --lifetime --set a0_mean_m=-0.01`",
    lambda t: cli("run", "arch", "--lifetime", "--set", "a0_mean_m=-0.01", "--out", out(t)),
    r"error: option a0_mean_m = '-0\.01' m is outside its valid range \(0, inf\) m")
add(C, "`calibrate --targets sigma_c=118ksi` (unknown unit)",
    lambda t: cli("calibrate", "--rock", "coconino", "--targets", "sigma_c=118ksi", "--out", out(t)),
    r"error: target sigma_c: unknown unit 'ksi'; use MPa, GPa, Pa or MPa\*m\^0\.5")
add(C, "`calibrate --targets sigma_x=1MPa` (unknown target)",
    lambda t: cli("calibrate", "--rock", "coconino", "--targets", "sigma_x=1MPa", "--out", out(t)),
    r"error: target 'sigma_x' unknown; valid: \[.*'sigma_c'")
add(C, "`calibrate --targets sigma_c=-5MPa` (not positive)",
    lambda t: cli("calibrate", "--rock", "coconino", "--targets", "sigma_c=-5MPa", "--out", out(t)),
    r"error: target sigma_c = '-5MPa' must be positive")
add(C, "`calibrate --rock ldb --targets lab` (no shipped lab targets)",
    lambda t: cli("calibrate", "--rock", "ldb", "--targets", "lab", "--out", out(t)),
    r"error: --targets lab: no shipped lab targets for rock 'ldb'; known: \['coconino', 'kirchberg'\]")
add(C, "`calibrate --fixed grain_scale=0` (a factor must be positive)",
    lambda t: cli("calibrate", "--rock", "coconino", "--targets", "E", "--fixed", "grain_scale=0", "--out", out(t)),
    r"error: factor 'grain_scale=0': must be in \(0, inf\)")
add(C, "`calibrate --knobs stiffness --fixed stiffness=2` (fitted and fixed at once)",
    lambda t: cli("calibrate", "--rock", "coconino", "--targets", "E", "--knobs", "stiffness", "--fixed",
                  "stiffness=2", "--out", out(t)),
    r"error: knob\(s\) \['stiffness'\] are both fitted and fixed")
add(C, "`analyse` on a path that does not exist",
    lambda t: cli("analyse", pathlib.Path(t) / "nothing.csv"),
    r"error: .*nothing\.csv is neither a results folder nor a \.csv file")

# ----------------------------------------------------------------------------- CSV
V = "CSV"
add(V, "lab curve (`analyse`) without a `lateral_strain` column",
    lambda t: lab_curve(t, header=("axial_strain", "axial_stress_mpa"),
                        edit=lambda rows: [r.pop(1) for r in rows]),
    r"error: .*lab_curve\.csv: missing column 'lateral_strain'; columns are \['axial_strain', 'axial_stress_mpa'\]; "
    r"required: axial_strain, lateral_strain, axial_stress_pa \(or axial_stress_mpa\)")
add(V, "lab curve (`analyse`) without an axial stress column",
    lambda t: lab_curve(t, header=("axial_strain", "lateral_strain"), edit=lambda rows: [r.pop() for r in rows]),
    r"error: .*lab_curve\.csv: missing column 'axial_stress_pa' \(or 'axial_stress_mpa'\); columns are .*required:")
add(V, "lab curve (`analyse`) with a non-numeric cell (`12,5` in data row 4)",
    lambda t: lab_curve(t, edit=lambda rows: rows[3].__setitem__(2, "12,5")),
    r"error: .*lab_curve\.csv: data row 4, column 'axial_stress_mpa': '12,5' is not a number")
add(V, "lab curve (`analyse`) with a row missing a cell",
    lambda t: lab_curve(t, edit=lambda rows: rows[5].pop()),
    r"error: .*lab_curve\.csv: data row 6 has 2 cells; the header has 3")
add(V, "lab curve (`analyse`) with two data rows",
    lambda t: lab_curve(t, n=2),
    r"error: .*lab_curve\.csv: 2 data row\(s\); need a header and at least three data rows")
add(V, "lab table that does not exist",
    lambda t: labtable.load(pathlib.Path(t) / "no_table.csv"),
    r"lab table '.*no_table\.csv' does not exist \(expected a CSV file with the columns rock, test, s3_pa")
add(V, "lab table without the `unit` and `censored` columns",
    lambda t: tidy(t, columns=[c for c in labtable.COLUMNS if c not in ("unit", "censored")]),
    r"missing column\(s\) unit, censored; expected columns: rock, test, s3_pa, .*, source, note")
add(V, "lab table with an unknown unit (`psi`)",
    lambda t: tidy(t, setcell(1, unit="psi")),
    r"row 2 \(line 3\), column unit: 'psi' is not a known unit; known: Pa, dimensionless, .*MPa\*m\^0\.5")
add(V, "lab table value that is not a number (`118 MPa`)",
    lambda t: tidy(t, setcell(0, value="118 MPa")),
    r"row 1 \(line 2\), column value: '118 MPa' is not a number")
add(V, "lab table condition that is not a number (`s3_pa = ten`)",
    lambda t: tidy(t, setcell(2, s3_pa="ten")),
    r"row 3 \(line 4\), column s3_pa: 'ten' is not a number")
add(V, "lab table row without a value",
    lambda t: tidy(t, setcell(3, value="")),
    r"row 4 \(line 5\), column value: empty; every row needs a numeric value")
add(V, "lab table `censored = yes`",
    lambda t: tidy(t, setcell(1, censored="yes")),
    r"row 2 \(line 3\), column censored: 'yes' must be true or false")
add(V, "lab table with the same measurement twice",
    lambda t: tidy(t, lambda rows: rows.append(dict(rows[0]))),
    r"row 5 \(line 6\) duplicates row 1 \(line 2\): same rock, test, conditions, observable, value and source "
    r"\(coconino, ucs, peak_axial_stress = 1\.18045e\+08 Pa\)")
add(V, "lab table with the same measurement in Pa and in MPa",
    lambda t: tidy(t, lambda rows: rows.append({**rows[0], "value": "118.045", "unit": "MPa"})),
    r"row 5 \(line 6\) duplicates row 1 \(line 2\)")


# ----------------------------------------------------------------------------- running one
def outcome(case: Case, tmp) -> tuple[str, int | None, str]:
    """Run ``case`` in the folder ``tmp``: (kind, return code, message).

    kind is ``ParameterError`` (rc None) or ``cli`` (the message is the error line on stderr).
    Anything else (no error, another exception) is raised as AssertionError or left to propagate.
    """
    try:
        res = case.trigger(pathlib.Path(tmp))
    except ParameterError as e:
        return "ParameterError", None, str(e)
    if isinstance(res, CliResult):
        lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
        err = [ln for ln in lines if "error:" in ln]
        return "cli", res.rc, (err[-1] if err else (lines[-1] if lines else ""))
    raise AssertionError(f"{case.description}: no error was raised (got {res!r})")


def shown(message: str, tmp) -> str:
    """The message as printed in the doc: the temporary folder as TMP, on one line."""
    return re.sub(r"\s+", " ", message.replace(str(tmp), "TMP")).strip()


CATEGORIES = tuple(dict.fromkeys(c.category for c in CASES))
assert len({c.description for c in CASES}) == len(CASES), "descriptions must be unique"
assert all(c.category in ("preset", "scenario option", "CLI", "CSV") for c in CASES)


def md_cell(text: str) -> str:
    """Text for one Markdown table cell (pipes escaped)."""
    return text.replace("|", "\\|")

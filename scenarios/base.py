"""Scenario base: a specimen + a loading protocol + what it measures.

A scenario builds an Assembly and a Loading, creates the Model and Solver, drives the
loading between kernel batches and records curves; it defines no kernels. Options are
declared once per class with their default, unit and valid range, so that ``--set``
values from the CLI are validated with a message naming the option.
"""
from __future__ import annotations

import pathlib
import sys
import time
from dataclasses import dataclass

from taichi_rock import RESULTS_VERSION, io, rocks, runtime, vtu
from taichi_rock.gap import effects as gap_effects
from taichi_rock.params import ParameterError, Rock, SolverSettings, _check_range


@dataclass(frozen=True)
class Option:
    default: object
    help: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""
    choices: tuple = ()  # allowed values of a text option

    def check(self, name, value):
        if isinstance(self.default, bool):
            if isinstance(value, str):
                if value.lower() in ("1", "true", "yes"):
                    return True
                if value.lower() in ("0", "false", "no"):
                    return False
                raise ParameterError(f"option {name} = {value!r} must be true or false")
            return bool(value)
        if isinstance(self.default, str):
            if self.choices and str(value) not in self.choices:
                raise ParameterError(f"option {name} = {value!r} must be one of {', '.join(self.choices)}")
            return str(value)
        v = _check_range(f"option {name}", value, self.lo, self.hi, self.lo_open, self.hi_open, self.unit)
        return int(v) if isinstance(self.default, int) else v


class Progress:
    """One-line progress on stderr with an estimate of what remains."""

    def __init__(self, enabled=True, stream=None, every_s: float = 0.25):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.t0 = time.time()
        self.every_s, self.last = every_s, -1e9

    def update(self, text: str, fraction: float | None = None):
        if not self.enabled:
            return
        now = time.time()
        if now - self.last < self.every_s:  # at most a few lines per second
            return
        self.last = now
        el = now - self.t0
        eta = ""
        if fraction and 0.02 < fraction < 1:
            eta = f" | ~{el * (1 - fraction) / fraction:.0f} s left"
        self.stream.write(f"\r[{el:6.1f} s] {text}{eta}    ")
        self.stream.flush()

    def done(self):
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def grain_edge_from(r) -> float:
    """A resolution given as a grain edge d1 in m (validated), for resolutions that are not a name."""
    try:
        d1 = float(r)
    except (TypeError, ValueError):
        raise ParameterError(f"resolution = {r!r}; valid: 'thesis', 'coarse', 'fine' or a grain edge in m")
    _check_range("resolution (grain edge)", d1, 0, None, lo_open=True, unit="m")
    return d1


def grain_sizes_for(rock, resolution):
    """(d1, d2) from a resolution: 'thesis' (rock preset), 'coarse' (the preset's coarse_grain_edge_m,
    default 2 x d1, fan zones), 'fine' (half the preset's sizes), or d1 in m (fan zones: d2 None)."""
    if resolution in (None, "thesis"):
        return rock.grain_edge_m, rock.zone_edge_m
    if resolution == "coarse":
        return rock.coarse_edge_m, None
    if resolution == "fine":
        return 0.5 * rock.grain_edge_m, None if rock.zone_edge_m is None else 0.5 * rock.zone_edge_m
    return grain_edge_from(resolution), None


def series_options(cls, items, fixed: dict) -> dict:
    """A series script's ``--set NAME=VALUE`` items as checked options of scenario class ``cls``
    (SystemExit with the message on a bad one); ``fixed``: option name -> why the series sets it."""
    from taichi_rock.cli import _parse_sets
    given = _parse_sets(items)
    for k in sorted(set(given) & set(fixed)):
        raise SystemExit(f"error: --set {k}: {fixed[k]}")
    try:
        full = cls.resolve_options(given)
    except ParameterError as e:
        raise SystemExit(f"error: {e}")
    return {k: full[k] for k in given}


class Scenario:
    name = "scenario"
    description = ""
    options: dict = {}
    supports_effects = False  # True where the run calls apply_effects (taichi_rock.gap.effects)

    def __init__(self, rock: str | Rock = "coconino", seed: int = 0, resolution="thesis", options: dict | None = None,
                 settings: SolverSettings | None = None, arch: str = "cpu", precision: str = "f64",
                 effects: dict | None = None):
        self.rock = rocks.load(rock) if not isinstance(rock, Rock) else rock
        if int(seed) < 0:
            raise ParameterError(f"seed = {seed!r} must be a non-negative integer")
        self.seed = int(seed)
        self.resolution = resolution
        self.opts = self.resolve_options(options or {})
        self.effects = gap_effects.resolve(effects)
        if self.effects and not self.supports_effects:
            raise ParameterError(f"scenario {self.name!r} does not take unmodelled-physics effects "
                                 f"({sorted(self.effects)}); those that do: ucs, triaxial, brazilian, cstbd, creep-ucs, "
                                 "creep-cstbd")
        self.opts = gap_effects.apply_options(self.name, self.opts, self.effects)
        self.rock = gap_effects.apply_rock(self.rock, self.effects)
        self.seed += gap_effects.seed_offset(self.effects)
        self.grain_sizes()  # validate the resolution now, before anything is written to an output folder
        cal = self.rock.extra.get("calibration")
        if cal and str(cal.get("resolution")) != str(resolution):
            print(f"warning: rock {self.rock.name!r} was calibrated at resolution {cal.get('resolution')!r}; this run "
                  f"uses {resolution!r}, where its macro-properties differ (docs/comparison.md)", file=sys.stderr)
        self.settings = settings or SolverSettings()
        self.arch, self.precision = arch, precision

    @classmethod
    def resolve_options(cls, given: dict) -> dict:
        unknown = set(given) - set(cls.options)
        if unknown:
            raise ParameterError(f"unknown option(s) {sorted(unknown)} for scenario {cls.name!r}; "
                                 f"valid: {', '.join(sorted(cls.options))}")
        return {k: o.check(k, given.get(k, o.default)) for k, o in cls.options.items()}

    def grain_sizes(self):
        """(d1, d2) of this run: ``grain_sizes_for(rock, resolution)``."""
        return grain_sizes_for(self.rock, self.resolution)

    def write(self, out, summary: dict, curves: dict):
        out = pathlib.Path(out)
        io.write_curves(out / "curves.csv", curves)
        summary.setdefault("results_version", RESULTS_VERSION)  # which numbering/protocol made these numbers
        summary.setdefault("rock_digest", self.rock.digest())  # a sweep reruns a finished run whose rock changed
        summary.setdefault("provenance", runtime.provenance())  # Taichi settings, library versions, CPU
        io.write_json(out / "summary.json", summary)

    # ------------------------------------------------------------ snapshots
    def start_captures(self, keep: int = 12):
        self._captures, self._keep = [], int(keep)
        self._peak_capture = None

    def capture(self, model, value: float, label: str, peak: bool = False):
        """Remember the state at this sample; at most ``keep`` evenly thinned ones, plus the peak."""
        st = vtu.capture(model)
        if peak:
            self._peak_capture = (value, "peak", st)
            return
        self._captures.append((value, label, st))
        if len(self._captures) > 2 * self._keep:
            self._captures = self._captures[::2]

    def add_trial_captures(self, caps: dict, critical_factor):
        """Strength reduction: add the states ``caps`` {F: (failed, state)} of the trials, in F
        order; the trial at ``critical_factor`` (the smallest failed F) is also the "peak"."""
        for F, (failed, st) in sorted(caps.items()):
            self._captures.append((F, f"F = {F:.4g} {'failed' if failed else 'stable'}", st))
            if F == critical_factor:
                self._peak_capture = (F, "peak", st)

    def write_series(self, out, asm):
        """Snapshots (thinned samples, the peak and the final state) as VTU + PVD in ``out``."""
        caps = list(self._captures)
        if self._peak_capture is not None:
            caps.append(self._peak_capture)
        caps.sort(key=lambda c: (c[0], c[1] != "peak"))
        caps = [c for k, c in enumerate(caps) if k == 0 or c[0] != caps[k - 1][0]]  # peak replaces its twin
        series = vtu.Series(out)
        for value, label, st in caps:
            series.add(asm, st, value, label)
        return series

    def apply_effects(self, model):
        """Switch on the unmodelled-physics effects of this run in the built model."""
        gap_effects.apply_model(model, self.effects)

    def init_runtime(self):
        runtime.init(self.arch, self.precision)

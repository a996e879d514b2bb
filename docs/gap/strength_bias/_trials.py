"""The session-33 twin trials rebuilt from the DEM cache and diagnosed, with the diagnosis's
calibration ``Fitter`` captured (shared by the probes in this folder; run them from the
repository root)."""
from taichi_rock.gap import data, synth, twins
from taichi_rock.gap import diagnose as dg
from taichi_rock.gap.simulators import DEMSimulator

TRIALS = {t[0]: t for t in twins.trial_list(2)}  # the session-33 table: 2 labs per effect trial
_captured = []
_init = dg.Fitter.__init__


def _capture(self, *a, **k):
    _init(self, *a, **k)
    _captured.append(self)


dg.Fitter.__init__ = _capture


def simulator():
    return DEMSimulator("kirchberg", resolution="coarse", cache_dir="results/gap/cache", client=None,
                        progress=lambda m: None)


def effect_trials(names=(), lab1_only=False):
    """The names given, else every effect trial (of lab 1 only with ``lab1_only``)."""
    return list(names) or [t for t in TRIALS if twins._kind(t) == "effect" and not (lab1_only and "#" in t)]


def diagnosed(sim, name, **options):
    """One trial as `gap twins` diagnoses it: (calibration Fitter, result, hidden effect, its
    strength, the withheld rows with their values)."""
    _, eff, withhold, seed = TRIALS[name]
    rows = synth.synthesize(sim, "kirchberg", "standard", eff, seed, specimens=5)
    for r in rows:
        r["note"] = ""
    rows = data.merge_repeats(rows)
    cal, held = data.split([dict(r) for r in rows], withhold)
    wids = {r["id"] for r in held.conditions}
    hidden = next(iter(eff))
    _captured.clear()
    res = dg.diagnose(sim, cal, held, verify_seeds=0, effect_seeds=5, truth=(hidden, eff[hidden]),
                      progress=lambda m: None, **options)
    return _captured[0], res, hidden, eff[hidden], [r for r in rows if r["id"] in wids]

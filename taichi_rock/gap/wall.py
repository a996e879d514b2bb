"""What a gap diagnosis costs in wall time, said up front: each run it will make priced from
the cached runs of its kind (``CostModel``), and the bound it states from the diagnoses logged on
this machine (``band``; every diagnosis appends its predicted and actual wall time with ``log``)."""
from __future__ import annotations

import hashlib
import json
import os
import time
from typing import NamedTuple

import numpy as np

# mean wall time (s) of one coarse run on this machine, one of two workers (measured, session 30's
# cache; used for the up-front wall-time prediction until the cache has timings of its own)
RUN_WALL_S = {"ucs": 10.0, "triaxial": 18.0, "brazilian": 3.0, "cstbd": 7.0, "creep-ucs": 14.0,
              "creep-cstbd": 14.0}  # creep: the creep stage only (its short-term test is a separate run)
RECENT_RUNS = 40  # the latest cached runs of a kind whose wall times predict the next ones of that kind
MIN_RUNS = 3  # fewer cached runs of a kind than this: predict from the next coarser kind
# the options that set what a run costs beyond the machine: its condition (a triaxial test at
# 30 MPa runs to a larger strain than at 10 MPa; a creep run at a low load ratio takes more steps)
COST_OPTIONS = ("confining_pa", "theta_deg", "load_ratio", "diameter_m")
# the bound a diagnosis states up front: its predicted wall time x the largest took / predicted
# ratio of the latest ``BAND_DIAGNOSES`` diagnoses logged in the cache (``WALL_LOG``) that were
# predicted at least ``BAND_MIN_S`` and made new runs; at least ``WALL_BAND`` until
# ``BAND_MIN_LOGGED`` are logged (a few quiet diagnoses do not yet say how this machine is used).
# 1.5: the cache of sessions 30-31 replayed batch by batch (``replay``: each priced by
# ``CostModel`` from the runs before it), 16 of the 17 batches of >= 20 runs took at most 1.5 x
# their price (0.66-1.64 x; the 1.64 ran beside other work: 160 ns per sub-contact step against
# 67-85 ns on the quiet machine)
WALL_LOG = "wall_log.jsonl"
MEMO = "plans"  # per diagnosis design: the points its fits led to (``remember``)
WALL_BAND = 1.5
BAND_DIAGNOSES, BAND_MIN_S, BAND_MIN_LOGGED = 10, 60.0, 5


def cost_kind(scenario: str, options: dict, effects=None) -> tuple:
    """What a run costs depends on, beyond the machine: its test, its condition
    (``COST_OPTIONS``) and which effects act (breakable grains end a confined test early,
    a fast loading rate takes a tenth of the steps). The knob factors matter less than the
    machine's state and are left out (``CostModel``)."""
    cond = tuple(None if options.get(k) is None else round(float(options[k]), 6) for k in COST_OPTIONS)
    return scenario, cond, tuple(sorted(k for k, v in (effects or {}).items() if v))


def spec_kind(spec) -> tuple:
    """``cost_kind`` of a run spec, its options completed with the scenario's defaults (a
    finished run's summary lists them all)."""
    import scenarios
    full = {k: o.default for k, o in scenarios.get(spec.scenario).options.items()}
    return cost_kind(spec.scenario, {**full, **spec.options}, spec.effects)


class Run(NamedTuple):
    """A finished run as the cost model sees it: finish time, ``cost_kind``, wall time (s)."""
    time: float
    kind: tuple
    wall: float


class CostModel:
    """Predicted wall time of one run from the cached runs: the mean of the ``RECENT_RUNS``
    latest runs of the same kind (test, condition, acting effects), else of the same test and
    condition whatever acts, else of the same test, else ``RUN_WALL_S``; a kind counts once it
    has ``MIN_RUNS`` runs.

    Recent runs, because what a run costs changes with the code and the machine (session 22's
    pooled storage made coarse runs 2-4 x faster); of its own kind, because the latest runs of a
    test can be of one cheap kind (session 30: the 40 latest triaxial runs, loading-rate and
    breakable-grain twins, averaged 9.8 s where the baseline's took 17.8 s, and a diagnosis was
    predicted 1.3-1.4 x low). Not the knobs: a model that regressed ln steps on the ln knob
    factors (they explain 0.26-0.57 of its variance in the UCS and triaxial tests) times the
    recent wall time per step priced session 31's second Gauss-Newton cube (shear ratio ~x 4.9)
    better (0.91-0.94 x against 1.19-1.01 x) but the whole cache's history worse (sd of ln(took /
    priced) over 13 batches 0.37 against 0.29 with kind means): the time per step, which varies
    with what else runs, moves a batch more than the knobs do."""

    def __init__(self, runs):
        self.by = {}
        for r in runs:  # oldest first
            scen, cond, eff = r.kind
            for key in ((scen, cond, eff), (scen, cond), (scen,)):
                self.by.setdefault(key, []).append(r.wall)

    def wall_s(self, kind) -> float:
        scen, cond, eff = kind
        for key in ((scen, cond, eff), (scen, cond), (scen,)):
            w = self.by.get(key, [])
            if len(w) >= MIN_RUNS:
                return float(np.mean(w[-RECENT_RUNS:]))
        return RUN_WALL_S.get(scen, 30.0)


def busy_note() -> str:
    """A warning when the machine is already busy (1-minute load average over half its cores):
    the prices are a quiet machine's, and runs beside other work take up to (workers + load) /
    cores as long (session 30: 160 ns per sub-contact step beside other work, 67-85 ns alone)."""
    try:
        load, cores = os.getloadavg()[0], os.cpu_count() or 1
    except (AttributeError, OSError):  # no load average on this platform
        return ""
    if load <= 0.5 * cores:
        return ""
    return (f"note: the machine is busy (load average {load:.1f} on {cores} cores); the prediction is for a "
            "quiet machine, and runs beside other work take longer")


def cached_costs(cache) -> list:
    """Every finished run under ``cache/runs`` as a ``Run``, oldest first."""
    seen = []
    for f in (cache / "runs").glob("*/summary.json"):
        try:
            s = json.loads(f.read_text())
            seen.append(Run(f.stat().st_mtime, cost_kind(s["scenario"], s.get("options") or {}, s.get("effects")),
                            float(s["wall_time_s"])))
        except (ValueError, KeyError, TypeError, OSError):
            continue
    return sorted(seen, key=lambda r: r.time)


def replay(costs, pause_s=25.0, least=20) -> list:
    """The cost model replayed on a cache's history: the runs cut into batches wherever two
    finish more than ``pause_s`` apart, each batch of at least ``least`` runs priced by a
    ``CostModel`` of the runs finished before it. [(runs, actual s, priced s)], summed over
    one worker's runs (the ratio is what ``WALL_BAND`` rests on)."""
    batches, cur = [], []
    for c in costs:
        if cur and c.time - cur[-1].time > pause_s:
            batches.append(cur)
            cur = []
        cur.append(c)
    batches.append(cur)
    out, done = [], 0
    for b in batches:
        before, done = costs[:done], done + len(b)
        if before and len(b) >= least:
            m = CostModel(before)
            out.append((len(b), sum(r.wall for r in b), sum(m.wall_s(r.kind) for r in b)))
    return out


def band(cache) -> tuple:
    """(factor, diagnoses it rests on): a diagnosis's predicted wall time x factor is the bound
    it states up front (see ``WALL_BAND``); never below 1."""
    ratios = []
    path = cache / WALL_LOG
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                e = json.loads(line)
                if float(e["predicted_s"]) >= BAND_MIN_S and int(e["new_runs"]) > 0:  # the bound is about runs
                    ratios.append(float(e["wall_s"]) / float(e["predicted_s"]))
            except (ValueError, KeyError, TypeError):
                continue
    ratios = ratios[-BAND_DIAGNOSES:]
    floor = WALL_BAND if len(ratios) < BAND_MIN_LOGGED else 1.0
    return max([floor, *ratios]), len(ratios)


def log(cache, predicted_s, wall_s, new_runs, bound_s=None, rock=None):
    """Append one diagnosis's predicted and actual wall time to ``cache/WALL_LOG``."""
    cache.mkdir(parents=True, exist_ok=True)
    e = {"time": time.time(), "predicted_s": float(predicted_s), "bound_s": bound_s, "wall_s": float(wall_s),
         "new_runs": int(new_runs), "rock": rock}
    with open(cache / WALL_LOG, "a") as f:
        f.write(json.dumps(e) + "\n")


def memo_key(parts) -> str:
    """Digest of everything that decides where a diagnosis's fits lead (simulator, rows,
    knobs, design): the same key, the same iteration centres."""
    return hashlib.sha1(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def recall(cache, key) -> dict:
    """What an earlier diagnosis with this key found: {"centres": [...], "verify": {...}} (or {})."""
    path = cache / MEMO / f"{key}.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def remember(cache, key, centres, verify, stopped=None):
    """Keep the iteration centres (the longest list found: each extends the one before), the
    verification points (per "iterations:verify seeds") and, where the Gauss-Newton stopped
    before its iteration limit, after how many cubes (``stopped``) of a diagnosis with this
    key; only the up-front price reads them, never the diagnosis itself."""
    from ..io import atomic_write_text
    old = recall(cache, key)
    keep = {"centres": centres if len(centres) >= len(old.get("centres", [])) else old["centres"],
            "verify": {**old.get("verify", {}), **verify}}
    if (stop := stopped if stopped is not None else old.get("stopped")) is not None:
        keep["stopped"] = int(stop)
    (cache / MEMO).mkdir(parents=True, exist_ok=True)
    atomic_write_text(cache / MEMO / f"{key}.json", json.dumps(keep))

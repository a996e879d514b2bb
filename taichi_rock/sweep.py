"""Parameter sweeps on Dask (``dask.distributed``): each task is one simulation with its seed.

A small model cannot use two threads well, so sweeps run independent models side by side:
by default a local cluster of one single-threaded worker process per core; pass
``scheduler="tcp://host:8786"`` to use an existing cluster. Failed tasks are retried
(``retries``) and, if they still fail, reported in the result table with their error, never
silently dropped. ``resume_from`` skips runs whose ``summary.json`` already exists. A run that
failed by a numerical instability (``solver.NumericalError``) is deterministic (the same seed
on the same backend gives the same numbers), so with ``out_root`` its failure is kept as
``failed.json`` in its folder and reported again on resume without rerunning it, unless the
run went stale as a finished one would (rock, options, results version, floating-point mode);
delete the file to try again.

Worker recycling: Taichi keeps every kernel it compiled for the rest of the process. Until
session 22 each model compiled its own (its fields were new), so a worker grew by about 20 MB
and 105 memory maps per coarse run, and a long sweep ended in a crash (session 20: both
workers segfaulted after ~225 runs each). Models now share pooled storage and its kernels
(``taichi_rock.storage``), and a worker grows only when a model comes that fits none of its
storages (16 coarse Brazilian runs: 252 -> 256 MB, one storage; before: 244 -> 559 MB). The
recycling stays as a guard for sweeps over many sizes. When a finished run reports
that its worker's resident memory is above ``recycle_rss_mb`` (``RECYCLE_RSS_MB``), the
sweep restarts that worker through its nanny (``Client.restart_workers``); a run the worker
had already begun is run again elsewhere. Workers of a cluster given by ``scheduler`` are
left alone unless ``recycle_rss_mb`` is given.

Progress: a sweep with runs to do says so on stderr when it starts and then about once a
minute and at every tenth of the batch (``SweepProgress``): runs finished, failed, elapsed
time and the time left at the mean pace so far (a gap diagnosis's design is a batch of about
a thousand runs, 1.5 h on two workers, that said nothing until session 40). ``progress=None``
keeps it quiet.
"""
from __future__ import annotations

import csv
import io
import json
import os
import pathlib
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field

from .io import atomic_write_text


@dataclass
class RunSpec:
    """One simulation of a sweep: scenario name, rock, seed, resolution, options (SI)."""
    scenario: str
    rock: str = "coconino"
    seed: int = 0
    resolution: object = "coarse"
    options: dict = field(default_factory=dict)
    name: str = ""
    effects: dict = field(default_factory=dict)  # unmodelled-physics effects {name: strength} (taichi_rock.gap)

    def key(self) -> str:
        if self.name:
            return self.name
        opts = "_".join(f"{k}={v}" for k, v in sorted(self.options.items()))
        eff = "_".join(f"{k}={v:g}" for k, v in sorted(self.effects.items()) if v)
        return f"{self.scenario}_{pathlib.Path(str(self.rock)).stem}_s{self.seed}_{self.resolution}" + \
            (f"_{opts}" if opts else "") + (f"_{eff}" if eff else "")


RECYCLE_RSS_MB = 3000.0  # restart a worker whose resident memory passed this


def resident_mb() -> float | None:
    """This process's resident memory [MB] (Linux /proc; None elsewhere)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _worker_address():
    try:
        from dask.distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return None


def run_one(spec: dict, out_root: str | None = None) -> dict:
    """Run one simulation in this (worker) process; returns its summary (plus the spec, and
    the worker's address and resident memory after the run, for ``run_sweep``'s recycling)."""
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")
    import scenarios
    s = RunSpec(**spec)
    sc = scenarios.get(s.scenario)(rock=s.rock, seed=s.seed, resolution=s.resolution, options=s.options,
                                   effects=s.effects)
    out = None if out_root is None else pathlib.Path(out_root) / s.key()
    summary = sc.run(out=out, progress=False)
    summary["run"] = s.key()
    summary["worker_pid"] = os.getpid()
    summary["worker_rss_mb"] = resident_mb()
    summary["worker_address"] = _worker_address()
    return summary


def _client(scheduler, n_workers):
    from dask.distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=n_workers or os.cpu_count(), threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def _stale(spec, summary) -> str | None:
    """Why a finished run cannot stand for ``spec`` now (None: it can): its rock changed, its
    scenario gained an option since it ran, it was made under another ``results_version``, or
    under the other floating-point mode."""
    from . import RESULTS_VERSION, runtime
    if _rock_changed(spec, summary):
        return "its rock's parameters changed since it ran"
    added = _options_added(spec, summary)
    if added:
        return f"scenario {spec.scenario} gained option(s) {', '.join(added)} since it ran"
    version = summary.get("results_version", 1)
    if version != RESULTS_VERSION:
        return f"it ran under results_version {version}, now {RESULTS_VERSION}"
    fast = summary.get("provenance", {}).get("fast_math")
    if fast is not None and fast != runtime.default_fast_math():
        return f"it ran with fast_math = {fast}, this sweep uses {runtime.default_fast_math()}"
    return None


FAILED = "failed.json"  # a run's deterministic failure, kept in its folder


def _deterministic(e) -> bool:
    """A failure the same spec would meet again: the integration's instability, not a lost worker."""
    from .solver import NumericalError
    return isinstance(e, NumericalError)


def _keep_failure(spec, out_root, error):
    """Write ``failed.json``: the error and what ``_stale`` needs to tell whether it still holds."""
    import scenarios

    from . import RESULTS_VERSION, runtime
    rec = {"run": spec.key(), "error": error, "spec": asdict(spec), "results_version": RESULTS_VERSION,
           "provenance": {"fast_math": runtime.default_fast_math()}}
    try:
        rec["options"] = {k: None for k in scenarios.get(spec.scenario).options} | dict(spec.options)
        rec["rock_digest"] = _rock_digest(spec)
    except Exception as e:  # an unloadable rock or scenario: keep what is known (no digest: never stale by rock)
        rec["record_error"] = f"{type(e).__name__}: {e}"
    folder = pathlib.Path(out_root) / spec.key()
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / FAILED, json.dumps(rec, indent=1, default=str))


def _known_failure(spec, out_root) -> dict | None:
    """The row of a kept failure that still holds for ``spec`` (None: none, or it went stale)."""
    path = pathlib.Path(out_root) / spec.key() / FAILED
    if not path.exists():
        return None
    with open(path) as fh:
        rec = json.load(fh)
    why = _stale(spec, rec)
    if why:
        print(f"note: retrying {spec.key()}, which failed before: {why}", file=sys.stderr)
        return None
    return {"status": "failed", "run": spec.key(), "error": rec.get("error", ""), "cached_failure": True}


def _options_added(spec, summary) -> list:
    """Options the spec's scenario has now that the finished run's recorded ``options`` lack
    (their defaults may change the numbers: e.g. the tunnel's ``graded_stiffness``, session 27).
    Runs that recorded no options are taken as they are."""
    recorded = summary.get("options")
    if not isinstance(recorded, dict):
        return []
    import scenarios
    try:
        return sorted(set(scenarios.get(spec.scenario).options) - set(recorded))
    except Exception:  # an unknown scenario: let the run itself report it
        return []


def _rock_changed(spec, summary) -> bool:
    """True if a finished run recorded a rock digest that the spec's rock (with the spec's effects
    applied, as the run applied them) no longer has (runs written before digests were recorded
    are taken as they are)."""
    if "rock_digest" not in summary:
        return False
    try:
        return _rock_digest(spec) != summary["rock_digest"]
    except Exception:  # an unloadable rock: let the run itself report it
        return True


def _rock_digest(spec) -> str:
    """Digest of the spec's rock with the spec's effects applied, as the run applies them."""
    from . import rocks
    from .gap import effects as gap_effects
    return gap_effects.apply_rock(rocks.load(spec.rock), gap_effects.resolve(spec.effects)).digest()


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


class SweepProgress:
    """Throttled progress lines of one batch: ``start()`` once, ``finished(failed)`` after each
    run. A line is said at the first run, when the share done passes a tenth, when ``every_s``
    has passed since the last line, and so at the end; the time left is the elapsed time per run
    so far times the runs left (runs of one batch cost alike to within a factor of a few)."""

    def __init__(self, total: int, already: int = 0, report=_stderr, every_s: float = 60.0, clock=time.monotonic):
        self.total, self.already, self.report, self.every_s, self.clock = total, already, report, every_s, clock
        self.done = self.failed = 0

    def start(self) -> None:
        self.t0 = self.last = self.clock()
        kept = f" ({self.already} already in the cache)" if self.already else ""
        self.report(f"sweep: {self.total} run(s) to do{kept}")

    def finished(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += bool(failed)
        now = self.clock()
        tenth = (10 * self.done) // self.total != (10 * (self.done - 1)) // self.total
        if self.done == 1 or tenth or now - self.last >= self.every_s:  # the last run passes a tenth
            self.last = now
            self.report(self.line(now))

    def line(self, now: float) -> str:
        el = now - self.t0
        left = el / self.done * (self.total - self.done)
        bad = f", {self.failed} failed" if self.failed else ""
        return (f"sweep: {self.done}/{self.total} runs done ({100 * self.done / self.total:.0f} %{bad}), "
                f"{_minutes(el)} elapsed, about {_minutes(left)} left")


def _minutes(s: float) -> str:
    return f"{s:.0f} s" if s < 120 else f"{s / 60:.0f} min"


def run_sweep(specs, scheduler: str | None = None, n_workers: int | None = None, retries: int = 2,
              out_root=None, resume: bool = True, table: str | None = None, client=None,
              recycle_rss_mb: float | None = None, progress=_stderr) -> list:
    """Run every spec through Dask and return one row per spec (``status`` ok / failed / skipped).
    ``client``: an open ``dask.distributed.Client`` to reuse (it is left open).
    ``recycle_rss_mb``: restart a worker whose resident memory after a run is above this
    (default ``RECYCLE_RSS_MB``; off for a cluster given by ``scheduler``; 0 or less: never).
    ``progress``: where the batch's progress lines go (``SweepProgress``; default stderr, None: nowhere)."""
    from dask.distributed import as_completed
    specs = [s if isinstance(s, RunSpec) else RunSpec(**s) for s in specs]
    rows, todo = {}, []
    for s in specs:
        done = out_root is not None and resume and (pathlib.Path(out_root) / s.key() / "summary.json").exists()
        known = _known_failure(s, out_root) if out_root is not None and resume and not done else None
        if known:
            rows[s.key()] = known
        elif done:
            with open(pathlib.Path(out_root) / s.key() / "summary.json") as fh:
                old = json.load(fh)
            why = _stale(s, old)
            if why:
                print(f"note: rerunning {s.key()}: {why}", file=sys.stderr)
                todo.append(s)
            else:
                rows[s.key()] = {"status": "skipped (already done)", **old, "run": s.key()}
        else:
            todo.append(s)
    own = client is None and bool(todo)  # nothing to run: no cluster is started
    if recycle_rss_mb is None:
        recycle_rss_mb = 0.0 if (own and scheduler) else RECYCLE_RSS_MB
    if own:
        client, cluster = _client(scheduler, n_workers)
    restarted = []
    meter = None
    try:
        futs = {client.submit(run_one, asdict(s), None if out_root is None else str(out_root), key=f"run-{s.key()}",
                              retries=retries, pure=False): s for s in todo}
        if futs and progress:  # one line per distinct run (a spec listed twice is one task)
            meter = SweepProgress(len(futs), len(set(rows)), progress)
            meter.start()
        for fut in (as_completed(futs) if futs else ()):
            s = futs.pop(fut)
            try:
                rows[s.key()] = {"status": "ok", **fut.result()}
                _recycle(client, rows[s.key()], recycle_rss_mb, restarted)
            except Exception as e:  # reported, not dropped
                rows[s.key()] = {"status": "failed", "run": s.key(), "error": f"{type(e).__name__}: {e}",
                                 "traceback": "".join(traceback.format_exception_only(type(e), e))}
                if out_root is not None and _deterministic(e):
                    _keep_failure(s, out_root, rows[s.key()]["error"])
            finally:  # a gathered result is kept here only: a worker lost later must not make Dask rerun it
                fut.release()
                if meter:
                    meter.finished(rows.get(s.key(), {}).get("status") == "failed")
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    ordered = [rows[s.key()] for s in specs]
    for r in ordered:
        r.pop("worker_address", None)
    if restarted:
        print(f"note: restarted {len(restarted)} worker(s) whose resident memory passed {recycle_rss_mb:.0f} MB",
              file=sys.stderr)
    if table:
        write_table(table, ordered)
    return ordered


def _recycle(client, row, limit, restarted):
    """Restart the worker that ran ``row`` if its resident memory passed ``limit`` MB."""
    addr, rss = row.get("worker_address"), row.get("worker_rss_mb")
    if not (limit and limit > 0 and addr and rss is not None and rss > limit):
        return
    if addr in client.scheduler_info().get("workers", {}):  # not already restarted (a new one has a new address)
        client.restart_workers([addr], raise_for_error=False)
        restarted.append(addr)


def write_table(path, rows):
    """One CSV row per run: status, run, seed and every scalar result."""
    keys = []
    for r in rows:
        for k, v in r.items():
            if not isinstance(v, (dict, list)) and k not in keys and k != "traceback":
                keys.append(k)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in keys})
    atomic_write_text(path, buf.getvalue())

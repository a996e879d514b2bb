"""Regenerate the measured part of the performance page: ``python -m viz.performance_page``.

Runs on this machine, one after the other (nothing else should run meanwhile):

* the memory copy bandwidth (``taichi_rock.bench.memory_bandwidth_gb_s``);
* ``taichi_rock.bench.bench`` at each model size (serial many-steps-per-launch and, from
  ``--parallel-from`` grains on, parallel top-level loops), with the phase split;
* the peer, YADE bonded spheres on 2 threads (``yade -j2 -n -x ../shared/peer/yade_bonded.py``),
  if ``yade`` is on the PATH;
* optionally the README's main job (``--main-job``): ``taichi-rock run ucs --rock coconino --render``.

Writes ``docs/performance_measured.json``, ``docs/performance_measured.md`` and two figures
(throughput and step time vs model size, log-log with the fitted exponent; phase split).
"""
import argparse
import json
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from taichi_rock.solver import PARALLEL_THRESHOLD_NODES
from viz.plots import _save

ROOT = pathlib.Path(__file__).resolve().parents[1]
PEER = ROOT.parent / "shared" / "peer" / "yade_bonded.py"


def steps_for(n_grains: int, budget_elements: float = 6e7) -> int:
    """Steps that keep one size at a few seconds (about 18 elements per grain)."""
    return int(min(2000, max(20, budget_elements / (18 * n_grains))))


def run_peer(script=PEER, nx: int = 60, steps: int = 1000) -> dict | None:
    if shutil.which("yade") is None or not pathlib.Path(script).exists():
        return None
    env = {**os.environ, "OMP_NUM_THREADS": "2", "NX": str(nx), "STEPS": str(steps)}
    p = subprocess.run(["yade", "-j2", "-n", "-x", str(script)], capture_output=True, text=True, env=env,
                       timeout=1200)
    m = re.search(r"bodies=(\d+) interactions=(\d+) steps=(\d+) wall=([\d.]+)s .*contact_updates_per_s=([\d.e+]+)",
                  p.stdout + p.stderr)
    if not m:
        return {"error": (p.stdout + p.stderr)[-500:]}
    return {"bodies": int(m.group(1)), "interactions": int(m.group(2)), "steps": int(m.group(3)),
            "wall_s": float(m.group(4)), "interaction_updates_per_s": float(m.group(5)), "threads": 2}


def run_main_job() -> dict:
    out = pathlib.Path(tempfile.mkdtemp(prefix="main_job_"))
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "taichi_rock.cli", "run", "ucs", "--rock", "coconino", "--out", str(out),
                    "--render"], check=True, capture_output=True)
    wall = time.perf_counter() - t
    s = json.loads((out / "summary.json").read_text())
    return {"wall_s_incl_start": wall, "wall_time_s": s["wall_time_s"], "steps": s["steps"],
            "peak_stress_mpa": s["peak_stress_pa"] / 1e6, "youngs_gpa": s["youngs_modulus_pa"] / 1e9,
            "poisson_ratio": s["poisson_ratio"], "stopped_by": s["stopped_by"]}


def auto_runs(res) -> list:
    """Per size, the run with the launch the solver chooses by itself."""
    return [r for r in res["runs"] if r["launch"] == ("parallel" if r["nodes"] >= PARALLEL_THRESHOLD_NODES else "serial")]


def fit_exponent(grains, step_time) -> float:
    return float(np.polyfit(np.log(grains), np.log(step_time), 1)[0])


def measure(sizes, parallel_from: int, main_job: bool, peer: bool) -> dict:
    from taichi_rock import bench
    res = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                       "copy_bandwidth_gb_s": bench.memory_bandwidth_gb_s()},
           "runs": []}
    for n in sizes:
        modes = [False] + ([True] if n >= parallel_from else [])
        for par in modes:
            r = bench.bench(n, steps_for(n), parallel=par, floor=not par and n <= 10000)
            r["launch"] = "parallel" if par else "serial"
            res["runs"].append(r)
            print(json.dumps({k: r[k] for k in ("grains", "launch", "step_time_s", "subcontact_updates_per_s",
                                                "achieved_bandwidth_gb_s")}), flush=True)
    if peer:
        res["peer"] = run_peer()
    if main_job:
        res["main_job"] = run_main_job()
    return res


def figures(res, folder) -> list:
    import matplotlib.pyplot as plt
    folder = pathlib.Path(folder)
    out = []
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6), dpi=130)
    for launch, sty in (("serial", "ko-"), ("parallel", "bs--"), ("automatic", "g^:")):
        rs = auto_runs(res) if launch == "automatic" else [r for r in res["runs"] if r["launch"] == launch]
        if not rs:
            continue
        g = np.array([r["grains"] for r in rs])
        ax[0].loglog(g, [r["subcontact_updates_per_s"] for r in rs], sty, label=f"{launch} launch")
        st = np.array([r["step_time_s"] for r in rs])
        lab = f"{launch}: exponent {fit_exponent(g, st):.2f}" if len(rs) > 1 else launch
        ax[1].loglog(g, st * 1e3, sty, label=lab)
    peer = res.get("peer") or {}
    if "interaction_updates_per_s" in peer:
        y = peer["interaction_updates_per_s"]
        ax[0].axhline(y, color="r", lw=1, label="YADE bonded spheres, 2 threads")
        ax[0].axhline(25 * y, color="r", lw=1, ls=":", label="25 x YADE")
    ax[0].set_xlabel("grains")
    ax[0].set_ylabel("sub-contact updates per second")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("grains")
    ax[1].set_ylabel("time per step (ms)")
    ax[1].legend(fontsize=7)
    out.append(_save(fig, folder / "throughput_vs_size.png"))
    rs = [r for r in res["runs"] if r["launch"] == "serial" and "phase_time_s" in r]
    fig, ax = plt.subplots(figsize=(6, 3.4), dpi=130)
    bottom = np.zeros(len(rs))
    x = np.arange(len(rs))
    for name in ("zones", "subcontacts", "nodes", "platens_pressures"):
        per_grain = np.array([r["phase_time_s"][name] / r["grains"] * 1e9 for r in rs])
        ax.bar(x, per_grain, bottom=bottom, label=name)
        bottom += per_grain
    ax.plot(x, [r["step_time_s"] / r["grains"] * 1e9 for r in rs], "k_", ms=20, mew=2, label="fused step")
    ax.set_xticks(x, [f"{r['grains']:,}" for r in rs])
    ax.set_xlabel("grains (serial launch)")
    ax.set_ylabel("ns per grain and step")
    ax.legend(fontsize=7)
    out.append(_save(fig, folder / "step_breakdown.png"))
    return out


def markdown(res) -> str:
    mc = res["machine"]
    lines = ["# Performance, measured (generated by `python -m viz.performance_page`)", "",
             f"Machine: {mc['cores']} cores ({mc['cpu']}), NumPy copy bandwidth (read + write) "
             f"**{mc['copy_bandwidth_gb_s']:.1f} GB/s**. Taichi CPU backend, f64, coarse (fan) zones.", "",
             "| grains | zones | nodes | sub-contacts | launch | steps | step time | sub-contact updates/s | "
             "element updates/s | modelled traffic | of copy bandwidth |",
             "|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|"]
    for r in res["runs"]:
        lines.append(f"| {r['grains']:,} | {r['zones']:,} | {r['nodes']:,} | {r['subcontacts']:,} | {r['launch']} | "
                     f"{r['steps']} | {r['step_time_s'] * 1e3:.3f} ms | {r['subcontact_updates_per_s']:.3g} | "
                     f"{r['element_updates_per_s']:.3g} | {r['achieved_bandwidth_gb_s']:.1f} GB/s | "
                     f"{r['achieved_bandwidth_gb_s'] / mc['copy_bandwidth_gb_s']:.0%} |")
    ser = [r for r in res["runs"] if r["launch"] == "serial"]
    if len(ser) > 1:
        g = [r["grains"] for r in ser]
        lines += ["", f"Step time vs grains, serial launch, {min(g):,} to {max(g):,} grains: fitted exponent "
                      f"**{fit_exponent(g, [r['step_time_s'] for r in ser]):.2f}**."]
    auto = auto_runs(res)
    if len(auto) > 1:
        g = [r["grains"] for r in auto]
        lines += [f"Automatic launch (what `Solver` picks: parallel from {PARALLEL_THRESHOLD_NODES:,} nodes), "
                  f"{min(g):,} to {max(g):,} grains: exponent "
                  f"**{fit_exponent(g, [r['step_time_s'] for r in auto]):.2f}**."]
    par = [r for r in res["runs"] if r["launch"] == "parallel"]
    if len(par) > 1:
        g = [r["grains"] for r in par]
        lines += [f"Parallel launch, {min(g):,} to {max(g):,} grains: exponent "
                  f"**{fit_exponent(g, [r['step_time_s'] for r in par]):.2f}**."]
    peer = res.get("peer")
    if peer and "interaction_updates_per_s" in peer:
        best = max(r["subcontact_updates_per_s"] for r in res["runs"] if 1000 <= r["grains"] <= 10000)
        lines += ["", f"Peer (same session): YADE bonded spheres, {peer['bodies']:,} bodies, "
                      f"{peer['interactions']:,} interactions, 2 threads: **{peer['interaction_updates_per_s']:.3g}** "
                      f"interaction updates/s. Best sub-contact updates/s at 1,000-10,000 grains: {best:.3g}, "
                      f"**{best / peer['interaction_updates_per_s']:.1f} x** YADE."]
    lines += floor_table(res)
    mj = res.get("main_job")
    if mj:
        lines += ["", f"Main job (`taichi-rock run ucs --rock coconino --render`): {mj['steps']:,} steps, "
                      f"**{mj['wall_time_s']:.1f} s** wall for the run ({mj['wall_s_incl_start']:.1f} s with interpreter "
                      f"start and the pictures), "
                      f"peak {mj['peak_stress_mpa']:.2f} MPa, E {mj['youngs_gpa']:.2f} GPa, "
                      f"nu {mj['poisson_ratio']:.3f}, stopped by {mj['stopped_by']}."]
    lines += ["", "![throughput](figures/throughput_vs_size.png)", "", "![phases](figures/step_breakdown.png)", ""]
    return "\n".join(lines)


def floor_table(res) -> list:
    """The solver's phases against the floor step's (``bench.floor_phase_times``), ns per element."""
    rs = [r for r in res["runs"] if "floor_phase_time_s" in r and "phase_time_s" in r]
    if not rs:
        return []
    lines = ["", "Solver phases against a physics-free floor step on the same model and memory order "
                 "(`taichi-rock bench --floor`; ns per element and step, serial launch):", "",
             "| grains | zones: solver (co-rotational) | zones: floor (small strain) | sub-contacts: solver | "
             "sub-contacts: floor, elastic kinematics | sub-contacts: floor, fixed normal | nodes: solver | "
             "nodes: floor (undamped) | floor step, sub-contact updates/s |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rs:
        ph, fl = r["phase_time_s"], r["floor_phase_time_s"]
        z, c, n = r["zones"], r["subcontacts"], r["nodes"]
        lines.append(f"| {r['grains']:,} | {ph['zones'] / z * 1e9:.1f} | {fl['zones_small_strain'] / z * 1e9:.1f} | "
                     f"{ph['subcontacts'] / c * 1e9:.1f} | {fl['subcontacts_elastic'] / c * 1e9:.1f} | "
                     f"{fl['subcontacts_fixed_normal'] / c * 1e9:.1f} | {ph['nodes'] / n * 1e9:.1f} | "
                     f"{fl['nodes_undamped'] / n * 1e9:.1f} | {r['floor_subcontact_updates_per_s']:.3g} |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grains", type=int, action="append", help="model sizes (repeatable)")
    p.add_argument("--parallel-from", type=int, default=10000, help="also time parallel launch from this size on")
    p.add_argument("--main-job", action="store_true", help="also time the README's main job")
    p.add_argument("--no-peer", action="store_true", help="skip the YADE peer")
    p.add_argument("--out", default=str(ROOT / "docs"))
    p.add_argument("--from-json", default=None, help="redraw the page from a saved performance_measured.json")
    a = p.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)  # before measuring: ten minutes of timings must have somewhere to go
    if a.from_json:
        if not pathlib.Path(a.from_json).is_file():
            raise SystemExit(f"--from-json {a.from_json}: no such file (a performance_measured.json written "
                             "by this command)")
        res = json.loads(pathlib.Path(a.from_json).read_text())
    else:
        sizes = a.grains or [1000, 3000, 10000, 30000, 100000]
        res = measure(sizes, a.parallel_from, a.main_job, not a.no_peer)
        (out / "performance_measured.json").write_text(json.dumps(res, indent=1))
    figures(res, out / "figures")
    (out / "performance_measured.md").write_text(markdown(res))
    print(f"wrote {out / 'performance_measured.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Rate convergence of the platen-test protocol: predictor on/off, default/halved/quartered.

Regenerate the tables of ``docs/quasi-static.md`` (runs go through the Dask sweep, two side by
side on this machine, so the wall times are per run with the two cores shared):

    python -m scenarios.quasi_static_study --resolution thesis --seeds 0 1 2 --out results/quasi-static

Protocols (``scenarios/platen_test.py`` options): ``default`` (2.5e-5 strain per increment,
equilibrium ratio 1e-4), ``halved`` (half the increment and the ratio), ``quartered``; each with
``predictor=elastic`` (the default) and ``predictor=off`` (platens moved at 1e-7 strain per
step; the halved and quartered ``off`` protocols also halve/quarter the platen speed, as in the
session-1 study). The finest protocol of each seed is the reference for the others.
"""
import argparse
import pathlib
import statistics

from taichi_rock.sweep import RunSpec, run_sweep

PROTOCOLS = {  # name -> (sample_every, equilibrium_ratio); refinement divides both
    "default": (250, 1e-4),
    "halved": (125, 5e-5),
    "quartered": (62, 2.5e-5),
}


def specs(resolution, seeds, predictors=("elastic", "off"), protocols=tuple(PROTOCOLS), rock="coconino"):
    out = []
    for pred in predictors:
        for name in protocols:
            se, ratio = PROTOCOLS[name]
            opts = {"predictor": pred, "sample_every": se, "equilibrium_ratio": ratio}
            if pred == "off":
                opts["axial_strain_per_step"] = 1e-7 * se / 250
            for seed in seeds:
                out.append(RunSpec("ucs", rock=rock, seed=seed, resolution=resolution, options=opts,
                                   name=f"ucs_{rock}_{resolution}_{pred}_{name}_s{seed}"))
    return out


def table(rows, seeds) -> str:
    ok = {r["run"]: r for r in rows if r.get("status") in ("ok", "skipped (already done)")}
    lines = ["| predictor | protocol | seed | steps | wall (s) | peak (MPa) | E (GPa) | nu | energy balance |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        if r["run"] not in ok:
            lines.append(f"| {r['run']} | failed: {r.get('error', '?')} | | | | | | | |")
            continue
        o = r["options"]
        proto = next(k for k, v in PROTOCOLS.items() if v[0] == o["sample_every"])
        lines.append(f"| {o['predictor']} | {proto} | {r['seed']} | {r['steps']:,} | {r['wall_time_s']:.0f} | "
                     f"{r['peak_stress_pa'] / 1e6:.2f} | {r['youngs_modulus_pa'] / 1e9:.2f} | {r['poisson_ratio']:.3f} | "
                     f"{r['energy_j_per_m']['balance_error']:.1e} |")
    # summary over seeds
    lines += ["", "| predictor | protocol | mean steps | mean peak (MPa) | peak vs the finest protocol, same seed "
                  "(mean, range) |", "|---|---|---:|---:|---|"]
    by = {}
    for r in ok.values():
        o = r["options"]
        proto = next(k for k, v in PROTOCOLS.items() if v[0] == o["sample_every"])
        by.setdefault((o["predictor"], proto), {})[r["seed"]] = r
    finest = {}
    for (pred, proto), d in by.items():
        for seed, r in d.items():
            ref = finest.get(seed)
            if proto == "quartered" and (ref is None or pred == "off"):
                finest[seed] = r
    for (pred, proto), d in sorted(by.items(), key=lambda kv: (kv[0][0], list(PROTOCOLS).index(kv[0][1]))):
        rel = [d[s]["peak_stress_pa"] / finest[s]["peak_stress_pa"] - 1 for s in d if s in finest]
        rng = f"{100 * statistics.mean(rel):+.1f} % ({100 * min(rel):+.1f} .. {100 * max(rel):+.1f})" if rel else "-"
        lines.append(f"| {pred} | {proto} | {statistics.mean(r['steps'] for r in d.values()):,.0f} | "
                     f"{statistics.mean(r['peak_stress_pa'] for r in d.values()) / 1e6:.2f} | {rng} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resolution", default="thesis")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--predictors", nargs="+", default=["elastic", "off"])
    p.add_argument("--protocols", nargs="+", default=list(PROTOCOLS), choices=list(PROTOCOLS))
    p.add_argument("--out", default="results/quasi-static")
    p.add_argument("--scheduler", default=None)
    a = p.parse_args(argv)
    out = pathlib.Path(a.out)
    rows = run_sweep(specs(a.resolution, a.seeds, a.predictors, a.protocols), scheduler=a.scheduler,
                     out_root=out / "runs", table=str(out / "runs.csv"))
    text = table(rows, a.seeds)
    (out / "table.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Shear stress on the intact contacts when creep starts, k0 = 0.75 against 1 (session 39).

Reads the 'loaded' snapshot (``vtu/snap_0000_contacts.vtu``, the equilibrium at s0, k0 s0
before the first creep step) of each run of ``results/tunnel_s48`` (made by the command of
``docs/tunnel_075_1_s48.md``) and compares, seed by seed, the intact contacts' |tau|: how many
exceed 50 MPa, the mean of the 20 largest, and where those above 50 MPa sit (r / a from the
opening's centre, a = 6.25 mm). Spearman: does the seed's change of those figures from 0.75 to
1 follow its change of log lifetime? ``python docs/tunnel_shear_probe.py [RESULTS_DIR]``."""
import json
import pathlib
import sys

import meshio
import numpy as np
from scipy.stats import binomtest, spearmanr

RUNS = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results/tunnel_s48")
RADIUS_M, CENTRE_M, HIGH_PA, SEEDS = 6.25e-3, 0.025, 50e6, 48


def loaded(k0, seed):
    d = RUNS / f"k0_{k0}_s{seed}"
    m = meshio.read(d / "vtu" / "snap_0000_contacts.vtu")
    c = {k: np.concatenate(v) for k, v in m.cell_data.items()}
    mid = m.points.reshape(-1, 2, 3).mean(axis=1)[:, :2] - CENTRE_M
    intact = c["state"] == 0
    tau = np.abs(c["shear_stress"][intact])
    r = np.hypot(*mid[intact].T) / RADIUS_M
    return tau, r, json.loads((d / "summary.json").read_text())["lifetime_s"]


def main():
    figs = {"0.75": [], "1": []}
    for s in range(SEEDS):
        for k0 in figs:
            tau, r, life = loaded(k0, s)
            figs[k0].append({"n_high": int((tau > HIGH_PA).sum()), "top20": float(np.sort(tau)[-20:].mean()),
                             "r_high": r[tau > HIGH_PA], "life": life})
    a, b = figs["0.75"], figs["1"]
    dlog = np.log10([y["life"] / x["life"] for x, y in zip(a, b)])
    print(f"lifetime falls from 0.75 to 1 in {(dlog < 0).sum()} of {SEEDS} seeds")
    for key, unit in (("n_high", ""), ("top20", " MPa")):
        va, vb = np.array([x[key] for x in a], float), np.array([y[key] for y in b], float)
        scale = 1e-6 if unit else 1.0
        up = int((vb > va).sum())
        rho, p = spearmanr(vb - va, dlog)
        print(f"{key}: median {np.median(va) * scale:.4g}{unit} at 0.75, {np.median(vb) * scale:.4g}{unit} at 1; "
              f"larger at 1 in {up} of {SEEDS} (sign test p {binomtest(up, SEEDS).pvalue:.2g}); Spearman of its "
              f"change with the change of log lifetime {rho:+.2f} (p {p:.2g})")
    for k0, f in figs.items():
        r = np.concatenate([x["r_high"] for x in f])
        print(f"k0 = {k0}: {len(r)} intact contacts above {HIGH_PA / 1e6:.0f} MPa over the seeds; r / a quartiles "
              f"{np.percentile(r, [25, 50, 75]).round(2).tolist()}; within 1.5 a: {(r < 1.5).mean():.2f}")


if __name__ == "__main__":
    main()

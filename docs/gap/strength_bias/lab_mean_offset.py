"""ln(mean) - mean(ln) of the 5 specimens behind each synthetic lab value, against the sd of the
mean of ln, by test and observable over the 24 effect trials (session 34)."""
import numpy as np, collections
from taichi_rock.gap import synth, twins
from taichi_rock.gap.simulators import DEMSimulator
def main():
    sim = DEMSimulator("kirchberg", resolution="coarse", cache_dir="results/gap/cache", client=None, progress=lambda m: None)
    by = collections.defaultdict(list)
    for name, eff, withhold, seed in twins.trial_list(2):
        if twins._kind(name) != "effect": continue
        rows = synth.synthesize(sim, "kirchberg", "standard", eff, seed, specimens=5)
        g = collections.defaultdict(list)
        for r in rows: g[(r["test"], r.get("s3_pa"), r["observable"])].append(r["value"])
        for k, v in g.items():
            v = np.array([x for x in v if x and np.isfinite(x)], float)
            if len(v) < 2: continue
            by[(k[0], k[2])].append((np.log(v.mean()) - np.log(v).mean(), np.log(v).std(ddof=1) / np.sqrt(len(v))))
    for k, v in sorted(by.items()):
        b = np.array(v)
        print(f"{k[0]:10s} {k[1]:28s} ln(mean)-mean(ln) {b[:,0].mean():.4f}  sd of the mean ln {b[:,1].mean():.4f}  ratio {b[:,0].mean()/b[:,1].mean():.2f}  n {len(b)}")
if __name__ == "__main__":
    main()

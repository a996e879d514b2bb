"""Trials of two twin tables side by side: each trial in both, before (OLD) and after (NEW).

    python docs/gap/twins/compare.py docs/gap/twins/trials.json results/gap/twins40/trials.json

Prints a Markdown table of verdict, ranked first, rank of the hidden effect, Delta AIC of the top
candidate, the withheld gap before and with the right effect, for the trials NEW holds, and the
counts over them. The trials.json files are what ``taichi-rock gap twins`` writes next to its table.
"""
import json
import pathlib
import sys


def fmt(v, spec="{:.2f}"):
    return "-" if v is None else spec.format(v)


def main(old_path, new_path):
    old = {r["trial"]: r for r in json.loads(pathlib.Path(old_path).read_text())}
    new = json.loads(pathlib.Path(new_path).read_text())
    print("| trial | verdict (old / new) | ranked first (old / new) | rank of hidden | Delta AIC (top) | "
          "gap withheld before | after (right effect) |")
    print("|---|---|---|---|---|---|---|")
    counts = {"first_old": 0, "first_new": 0, "effect": 0, "nsg_old": 0, "nsg_new": 0, "control": 0}
    for n in new:
        o = old.get(n["trial"])
        if o is None:
            continue
        print(f"| {n['trial']} | {o['verdict']} / {n['verdict']} | {o['top']} / {n['top']} | "
              f"{fmt(o['rank_of_hidden'], '{}')} / {fmt(n['rank_of_hidden'], '{}')} | "
              f"{o['delta_aic_top']:+.1f} / {n['delta_aic_top']:+.1f} | "
              f"{o['gap_before_withheld']:.2f} / {n['gap_before_withheld']:.2f} | "
              f"{fmt(o['right_effect_withheld_gap'])} / {fmt(n['right_effect_withheld_gap'])} |")
        if n["kind"] == "effect":
            counts["effect"] += 1
            counts["first_old"] += bool(o["ranked_first"])
            counts["first_new"] += bool(n["ranked_first"])
        elif n["kind"] == "control":
            counts["control"] += 1
            counts["nsg_old"] += o["verdict"] == "no significant gap"
            counts["nsg_new"] += n["verdict"] == "no significant gap"
    print(f"\nhidden effect ranked first: {counts['first_old']} -> {counts['first_new']} of {counts['effect']} "
          f"effect trials; controls 'no significant gap': {counts['nsg_old']} -> {counts['nsg_new']} of "
          f"{counts['control']}")


if __name__ == "__main__":
    main(*sys.argv[1:3])

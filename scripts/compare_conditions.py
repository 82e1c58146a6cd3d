#!/usr/bin/env python3
"""Compares the mean CoT of every condition of two sweep folders (conditions.csv), e.g. the
same grid at 1 and 2 solver substeps: prints, per mode, the relative differences of the
first against the second (mean, largest, and the condition where it is largest) and the
conditions that failed in one folder only.

Usage: scripts/compare_conditions.py COARSE_DIR FINE_DIR
"""

import csv
import sys
from pathlib import Path

# The ground's columns came later: a folder without them holds rigid runs only.
KEY = ("mode", "walker", "actuators", "terrain", "soil", "slope_deg", "speed_mps", "mu_s")
GROUND_DEFAULTS = {"terrain": "rigid", "soil": ""}


def read(folder):
    with open(Path(folder) / "conditions.csv", newline="") as f:
        return {
            tuple(row.get(k, GROUND_DEFAULTS.get(k)) for k in KEY): row
            for row in csv.DictReader(f)
        }


def main():
    coarse, fine = read(sys.argv[1]), read(sys.argv[2])
    by_mode = {}
    for key in sorted(set(coarse) & set(fine)):
        a, b = coarse[key], fine[key]
        if not a["cot_mean"] or not b["cot_mean"]:
            if a["cot_mean"] != b["cot_mean"]:
                print("measured in one folder only:", dict(zip(KEY, key)))
            continue
        rel = (float(a["cot_mean"]) - float(b["cot_mean"])) / float(b["cot_mean"])
        by_mode.setdefault((key[0], key[3]), []).append((rel, dict(zip(KEY, key))))
    for (mode, terrain), diffs in by_mode.items():
        mean = sum(r for r, _ in diffs) / len(diffs)
        mean_abs = sum(abs(r) for r, _ in diffs) / len(diffs)
        worst = max(diffs, key=lambda d: abs(d[0]))
        print(
            f"{mode} on {terrain}: {len(diffs)} conditions, mean difference {100 * mean:+.2f} %, "
            f"mean |difference| {100 * mean_abs:.2f} %, largest {100 * worst[0]:+.2f} % "
            f"at slope {worst[1]['slope_deg']} deg, speed {worst[1]['speed_mps']} m/s, "
            f"mu_s {worst[1]['mu_s']}"
        )


if __name__ == "__main__":
    main()

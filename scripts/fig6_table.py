#!/usr/bin/python3
"""Table of the Fig. 6 trend subset at quick, over seeds (docs/campaign.md).

Usage: scripts/fig6_table.py DIR

DIR holds one folder per seed, DIR/seedS/ (S = 1, 2, ...), each with the
campaign's datasets (CASE.h5) and `impactfit extract`'s features.csv of
them, as scripts/fig6_runs.sh writes them. Prints a Markdown table: per case
the seed-1 values of f_max (largest recorded sample of force_kN_per_m,
kN/m), t_p [s], f_res [kN/m] and h_res [m], and their mean +- sample sd over
the seeds present for that case (with the seed count). Then, for the L
series, the means' ratios to C23 and the relative sd of f_res per case.
Reads only; writes nothing.
"""
import csv
import math
import os
import statistics
import sys

import h5py
import numpy as np

CASES = [
    ("C21", "u0 2"), ("C22", "u0 4"), ("C23", "reference (u0 8, alpha0 60, h0 3, L 60)"),
    ("C24", "u0 12"), ("C19", "alpha0 40"), ("C27", "alpha0 80"), ("C31", "alpha0 90"),
    ("C39", "h0 4"), ("C55", "h0 5"), ("C66", "L 15"), ("C67", "L 30"), ("C68", "L 120"),
]
L_SERIES = ["C66", "C67", "C23", "C68"]


def fmt(x, digits):
    return "-" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: fig6_table.py DIR")
    root = sys.argv[1]
    seeds = sorted(int(d[4:]) for d in os.listdir(root)
                   if d.startswith("seed") and d[4:].isdigit())
    if 1 not in seeds:
        sys.exit(f"fig6_table.py: {root}/seed1 missing")
    values = {}  # (case, quantity) -> {seed: value}
    for s in seeds:
        folder = os.path.join(root, f"seed{s}")
        feats = os.path.join(folder, "features.csv")
        if not os.path.exists(feats):
            sys.exit(f"fig6_table.py: {feats} missing")
        with open(feats, newline="") as f:
            for row in csv.DictReader(f):
                for q in ("t_p_s", "f_res_kN_per_m", "h_res_m"):
                    x = float(row[q]) if row.get(q, "") != "" else math.nan
                    values.setdefault((row["id"], q), {})[s] = x
        for case, _ in CASES:
            path = os.path.join(folder, case + ".h5")
            if os.path.exists(path):
                with h5py.File(path, "r") as h:
                    force = np.asarray(h["time_series/force_kN_per_m"][:])
                values.setdefault((case, "f_max"), {})[s] = float(force.max())

    def stats(case, q):
        v = [x for x in values.get((case, q), {}).values() if math.isfinite(x)]
        if len(v) < 2:
            return None, None, len(v)
        return statistics.mean(v), statistics.stdev(v), len(v)

    quantities = [("f_max", 0), ("t_p_s", 3), ("f_res_kN_per_m", 0), ("h_res_m", 2)]
    print("| case | varied | seeds | f_max kN/m (seed 1) | t_p s (seed 1) | f_res kN/m (seed 1) "
          "| h_res m (seed 1) | f_max mean ± sd | t_p mean ± sd | f_res mean ± sd | h_res mean ± sd |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for case, varied in CASES:
        first = [fmt(values.get((case, q), {}).get(1), d) for q, d in quantities]
        spread = []
        n = 0
        for q, d in quantities:
            m, sd, n = stats(case, q)
            spread.append("-" if m is None else f"{fmt(m, d)} ± {fmt(sd, d)}")
        print(f"| {case} | {varied} | {n} | " + " | ".join(first) + " | " + " | ".join(spread) + " |")
    print()
    ref, _, _ = stats("C23", "f_res_kN_per_m")
    print("| L series | seeds | f_res mean kN/m | sd / mean | mean / mean(C23) |")
    print("|---|---|---|---|---|")
    for case in L_SERIES:
        m, sd, n = stats(case, "f_res_kN_per_m")
        if m is None:
            continue
        print(f"| {case} | {n} | {m:.1f} | {100 * sd / m:.1f} % | {m / ref:.3f} |")


if __name__ == "__main__":
    main()

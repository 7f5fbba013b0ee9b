#!/usr/bin/python3
"""Quick preset's error against the paper preset, per quantity, over a campaign.

Usage: scripts/economy/quick_vs_paper.py QUICK/features.csv PAPER/features.csv [--csv per_case.csv]

Both files are `impactfit recalibrate` (or `impactfit extract`) feature tables
of the same campaign (ids matched). For each quantity, over the cases where
both runs give a value rated "good" or "doubtful" (not "missing"/"failed"),
the relative error e = quick / paper - 1 is summarised: number of cases,
median, mean, the 10th and 90th percentiles, the median |e|, and how many
cases have |e| <= 10 %. A per-case CSV (one row per case and quantity) is
written with --csv. Nothing else is written. Prints a Markdown table
(docs/recalibration.md, "quick against paper").
"""
import csv
import math
import statistics
import sys

QUANTITIES = [
    ("f_p_kN_per_m", "f_p (first peak) [kN/m]"),
    ("t_p_s", "t_p [s]"),
    ("period_s", "T [s]"),
    ("f_res_kN_per_m", "f_res [kN/m]"),
    ("h_res_m", "h_res [m]"),
    ("k_res_star", "k_res*"),
    ("t_bar_s", "t_bar [s]"),
    ("impulse_kNs_per_m", "impulse [kN s/m]"),
]


def read(path):
    with open(path, newline="") as f:
        return {row["id"]: row for row in csv.DictReader(f)}


def value(row, key):
    if row is None or row.get(key, "") == "":
        return None
    if row.get(key + "_quality", "good") in ("missing", "failed"):
        return None
    x = float(row[key])
    return x if math.isfinite(x) else None


def percentile(xs, q):
    xs = sorted(xs)
    k = (len(xs) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    quick, paper = read(argv[1]), read(argv[2])
    out_csv = argv[argv.index("--csv") + 1] if "--csv" in argv else None
    ids = sorted(set(quick) & set(paper))
    if not ids:
        sys.exit("quick_vs_paper: no case id in both files")
    per_case = []
    print(f"{len(ids)} cases in both (quick {len(quick)}, paper {len(paper)})\n")
    print("| quantity | cases | median e | mean e | p10 .. p90 | median abs e | abs e <= 10 % |")
    print("|---|---|---|---|---|---|---|")
    for key, label in QUANTITIES:
        errs = []
        for i in ids:
            q, p = value(quick[i], key), value(paper[i], key)
            if q is None or p is None or p == 0:
                continue
            e = q / p - 1.0
            errs.append(e)
            per_case.append((i, key, q, p, e))
        if not errs:
            print(f"| {label} | 0 | | | | | |")
            continue
        within = sum(abs(e) <= 0.10 for e in errs)
        print(f"| {label} | {len(errs)} | {100 * statistics.median(errs):+.1f} % | "
              f"{100 * statistics.fmean(errs):+.1f} % | {100 * percentile(errs, 0.1):+.1f} .. "
              f"{100 * percentile(errs, 0.9):+.1f} % | {100 * statistics.median(abs(e) for e in errs):.1f} % | "
              f"{within} of {len(errs)} |")
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["id", "quantity", "quick", "paper", "rel_error"])
            for row in per_case:
                w.writerow([row[0], row[1], f"{row[2]:.6g}", f"{row[3]:.6g}", f"{row[4]:.4f}"])


if __name__ == "__main__":
    main(sys.argv)

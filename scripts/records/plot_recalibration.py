#!/usr/bin/env python3
"""Figures of a recalibration folder (`impactfit recalibrate -o DIR`), written
beside its report as PNG:

  DIR/laws.png  each law's data (the per-case features the fit used, with
                their standard errors) against the published law and the
                refit, over the law's regressor (Fr0, or Psi0 for c_n; one
                colour per alpha0) -- the paper's Figs. 20-26;
  DIR/loo.png   the leave-one-out errors per held-out case, published
                against refitted (NRMSE, f_max, impulse, f_res).

Usage: plot_recalibration.py DIR   (needs python3-numpy and python3-matplotlib)
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

G = 9.81


def read_features(path):
    rows = []
    for r in csv.DictReader(open(path)):
        rows.append(r)
    return rows


def coefficient_values(path):
    doc = json.load(open(path))
    v = {c["name"]: (c["value"] if c["value"] is not None else c["published"]) for c in doc["coefficients"]}
    p = {c["name"]: c["published"] for c in doc["coefficients"]}
    k = {c["name"]: c["value"] for c in doc["constants"]}
    return v, p, k


def laws(c, k, fr0, alpha, n0):
    h2 = fr0**2 + c["a1_slope"] * alpha + c["a1_intercept"]
    kp = k["k_p"]
    kres = np.where(fr0 < c["kres_break"], kp / c["kres_break"] * fr0,
                    np.where(fr0 <= 1, kp, 1 + (kp - 1) * np.power(np.maximum(fr0, 1e-9), c["kres_exponent"])))
    return {
        "h_res*": np.sqrt(np.maximum(h2, 0)),
        "k_res*": kres,
        "c_n": c["cn_slope"] * (n0 - k["n_cr"]) + c["cn_intercept"],
        "b": (c["a2_quad"] * alpha**2 + c["a2_lin"] * alpha + c["a2_const"]) * np.exp(c["b_decay"] * fr0),
        "u_r/u_m": c["ur_coeff"] * np.power(fr0, c["ur_exponent"]),
        "c1": c["c1_amp"] * np.exp(-fr0) + c["a3_slope"] * alpha + c["a3_intercept"],
        "c2": c["c2_slope"] * fr0 + c["a4_slope"] * alpha + c["a4_intercept"],
    }


def main():
    d = sys.argv[1]
    feats = read_features(os.path.join(d, "features.csv"))
    refit, published, k = coefficient_values(os.path.join(d, "coefficients.json"))
    column = {"h_res*": "h_res_star", "k_res*": "k_res_star", "c_n": "tp_over_tbar", "b": "b",
              "u_r/u_m": "u_r_m_per_s", "c1": "c1", "c2": "c2"}
    fig, axes = plt.subplots(2, 4, figsize=(16, 8))
    alphas = sorted({float(r["alpha0_deg"]) for r in feats})
    colours = {a: plt.cm.viridis(i / max(1, len(alphas) - 1)) for i, a in enumerate(alphas)}
    for ax, (name, col) in zip(axes.flat, column.items()):
        shown = []  # the values drawn, for the axis range (error bars may be huge)
        for r in feats:
            if r[col + "_quality"] != "good":
                continue
            h0, a, u0, n0 = (float(r[x]) for x in ("h0_m", "alpha0_deg", "u0_m_per_s", "n0"))
            fr0 = u0 / math.sqrt(G * h0)
            y, se = float(r[col]), float(r[col + "_se"] or "nan")
            if name == "u_r/u_m":
                um = float(r["u_m_m_per_s"])
                y, se = y / um, se / um
            x = n0 - k["n_cr"] if name == "c_n" else fr0
            ax.errorbar(x, y, yerr=se if math.isfinite(se) else None, fmt="o", ms=3,
                        color=colours[a], alpha=0.8)
            shown.append(y)
        for a in alphas:
            if name == "c_n":
                x = np.linspace(-0.03, 0.15, 50)
                pub = laws(published, k, 1.5, a, x + k["n_cr"])[name]
                fit = laws(refit, k, 1.5, a, x + k["n_cr"])[name]
            else:
                x = np.linspace(0.2, 3.0, 100)
                pub = laws(published, k, x, a, 0.45)[name]
                fit = laws(refit, k, x, a, 0.45)[name]
            ax.plot(x, pub, "--", color=colours[a], lw=1)
            ax.plot(x, fit, "-", color=colours[a], lw=1.5)
            shown.extend(np.ravel(fit).tolist())
            if name == "c_n":
                break
        v = np.array([y for y in shown if math.isfinite(y)])
        if v.size:
            lo, hi = np.percentile(v, 1), np.percentile(v, 99)
            pad = 0.1 * (hi - lo) if hi > lo else 0.1 * max(abs(hi), 1.0)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_title(name)
        ax.set_xlabel("Psi0 = n0 - n_cr" if name == "c_n" else "Fr0")
    ax = axes.flat[7]
    for a in alphas:
        ax.plot([], [], "o", color=colours[a], label=f"alpha0 = {a:g} deg")
    ax.plot([], [], "k--", lw=1, label="published")
    ax.plot([], [], "k-", lw=1.5, label="refit (coefficients.json)")
    ax.legend(loc="center", title="points: DEM cases (good features)")
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "laws.png"), dpi=90)

    cv = list(csv.DictReader(open(os.path.join(d, "cross_validation.csv"))))
    fig, axes = plt.subplots(1, 4, figsize=(16, 4))
    ids = [r["id"] for r in cv]
    for ax, (m, title) in zip(axes, (("nrmse", "NRMSE of f(t)"), ("peak_error", "f_max error"),
                                     ("impulse_error", "impulse error"), ("residual_error", "f_res error"))):
        pub = [abs(float(r[m + "_pub"] or "nan")) for r in cv]
        fit = [abs(float(r[m + "_cv"] or "nan")) for r in cv]
        x = np.arange(len(ids))
        ax.bar(x - 0.2, pub, 0.4, label=f"published (mean {np.nanmean(pub):.3f})")
        ax.bar(x + 0.2, fit, 0.4, label=f"refit, held out (mean {np.nanmean(fit):.3f})")
        ax.set_xticks(x)
        ax.set_xticklabels(ids, rotation=90, fontsize=6)
        ax.set_title("|" + title + "|")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "loo.png"), dpi=90)
    print("wrote", os.path.join(d, "laws.png"), os.path.join(d, "loo.png"))


if __name__ == "__main__":
    main()

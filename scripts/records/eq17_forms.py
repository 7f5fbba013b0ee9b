#!/usr/bin/env python3
"""Which time scale does the lost Eq. 17 use? Compares the two readings of
the growth of the contact height past t_bar on DEM records:

  T form    h* = h_res* - (h_res* - 1) exp(-b (t* - t_bar*)),   b = beta T
  t_bar form h* = h_res* - (h_res* - 1) exp(-b (t*/t_bar* - 1)), b = beta t_bar

Both give, case by case, the same h(t) = h_res - (h_res - h0) exp(-beta (t - t_bar))
with the measured growth rate beta [1/s]; they differ in what the law
b = a2(alpha0) exp(b_decay Fr0) (Eqs. 18-19) describes. For each form the law
is fitted (Gauss-Newton on relative residuals, from the published values)
to the cases with alpha0 < 90 deg (t_bar = 0 leaves the t_bar form undefined),
then each case's h(t) is predicted from the law's b and compared with the
DEM h(t): RMS error / h0 over t >= t_bar. Also printed: the correlation of
log b_published with log(beta T) and log(beta t_bar).

Usage: eq17_forms.py FEATURES.csv RECORDS_DIR   (features as `impactfit extract`
writes them; the records' h(t) channels are read with h5py)
"""
import csv
import math
import sys

import h5py
import numpy as np

G = 9.81
PUB = dict(b_decay=-1.2, a2_quad=0.0042, a2_lin=-0.8146, a2_const=39.73)


def law(p, fr0, alpha):
    return (p[1] * alpha**2 + p[2] * alpha + p[3]) * np.exp(p[0] * fr0)


def fit_law(fr0, alpha, b):
    """Levenberg-Marquardt on log residuals, log law - log b (a2 must stay > 0)."""
    p = np.array([PUB["b_decay"], PUB["a2_quad"], PUB["a2_lin"], PUB["a2_const"]])

    def res(q):
        m = law(q, fr0, alpha)
        return np.where(m > 0, np.log(np.abs(m) + 1e-300) - np.log(b), 50.0)

    lam = 1e-3
    r = res(p)
    for _ in range(500):
        J = np.empty((len(b), 4))
        for k in range(4):
            d = np.zeros(4)
            d[k] = 1e-7 * max(1.0, abs(p[k]))
            J[:, k] = (res(p + d) - r) / d[k]
        A = J.T @ J
        step = np.linalg.solve(A + lam * np.diag(np.diag(A)), -J.T @ r)
        r_new = res(p + step)
        if r_new @ r_new < r @ r:
            p, r, lam = p + step, r_new, lam / 3
            if np.max(np.abs(step) / np.maximum(1e-12, np.abs(p))) < 1e-10:
                break
        else:
            lam *= 4
    return p, float(np.sqrt(np.mean(r**2)))


def main():
    feats, records = sys.argv[1], sys.argv[2]
    rows = []
    for r in csv.DictReader(open(feats)):
        try:
            b, T, hres = float(r["b"]), float(r["period_s"]), float(r["h_res_m"])
        except ValueError:
            continue
        if r["b_quality"] != "good" or r["period_s_quality"] == "missing":
            continue
        h0, a, u0 = float(r["h0_m"]), float(r["alpha0_deg"]), float(r["u0_m_per_s"])
        if a >= 90:
            continue
        tbar = h0 * math.cos(math.radians(a)) / (u0 * math.sin(math.radians(a)))
        rows.append(dict(id=r["id"], h0=h0, a=a, u0=u0, fr0=u0 / math.sqrt(G * h0), T=T,
                         beta=b / T, tbar=tbar, hres=hres))
    fr0 = np.array([x["fr0"] for x in rows])
    alpha = np.array([x["a"] for x in rows])
    beta = np.array([x["beta"] for x in rows])
    T = np.array([x["T"] for x in rows])
    tbar = np.array([x["tbar"] for x in rows])
    pub = law([PUB[k] for k in ("b_decay", "a2_quad", "a2_lin", "a2_const")], fr0, alpha)
    print(f"{len(rows)} cases with alpha0 < 90 deg and a good growth rate")
    for name, x in (("beta T", beta * T), ("beta t_bar", beta * tbar)):
        c = np.corrcoef(np.log(pub), np.log(x))[0, 1]
        slope = np.polyfit(np.log(x), np.log(pub), 1)[0]
        print(f"corr(log b_published, log {name}) = {c:+.3f}, slope {slope:.3f}")
    for name, scale in (("T form", T), ("t_bar form", tbar)):
        p, rel = fit_law(fr0, alpha, beta * scale)
        vertex = -p[2] / (2 * p[1]) if p[1] != 0 else float("nan")
        errs = []
        for x, bp in zip(rows, law(p, fr0, alpha)):
            with h5py.File(f"{records}/{x['id']}.h5", "r") as f:
                t = f["time_series/t_s"][:]
                h = f["time_series/contact_height_m"][:]
            beta_pred = bp / (x["T"] if name == "T form" else x["tbar"])
            sel = t >= x["tbar"]
            hp = x["hres"] - (x["hres"] - x["h0"]) * np.exp(-beta_pred * (t[sel] - x["tbar"]))
            errs.append(math.sqrt(np.mean((hp - h[sel]) ** 2)) / x["h0"])
        print(f"{name:10s}: b_decay {p[0]:+.3f}, a2 = {p[1]:.3g} a^2 {p[2]:+.4g} a {p[3]:+.4g} "
              f"(vertex {vertex:.0f} deg); law's RMS of log b {rel:.3f}; "
              f"h(t) RMS/h0 from the law: mean {np.mean(errs):.4f}, median {np.median(errs):.4f}")


if __name__ == "__main__":
    main()

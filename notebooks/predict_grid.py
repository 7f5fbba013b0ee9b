#!/usr/bin/env python3
"""Sweep `impactfit predict --json` over the inputs the laws depend on.

The laws notebook (03_laws.ipynb) draws each law of the loading function
(a1, k_res*, c_n, b, u_r, c1, c2) as a curve against Fr0, alpha0 or Psi0,
for the published and the refitted coefficients, with a 95 % band. It must
not re-implement the laws in Python, so the curves are the terms that
`predict --json` prints (h_res_star, k_res_star, c_n, b, u_r_m_per_s, c1,
c2, with Fr0) over three sweeps of the inputs. This script only runs the
CLI and stores what it printed, verbatim, with the arguments used:

    predict_grid.py IMPACTFIT PUBLISHED.json REFITTED.json OUT.json [FEATURES.csv CASES_DIR [BAND_DIR]]

With FEATURES.csv (from `impactfit extract`), `predict --json` is also run at
each row's inputs (published coefficients) and its output written verbatim to
CASES_DIR/<id>.json: the notebook takes each case's Fr0 from there. With
BAND_DIR, `predict --band 95 --json` with REFITTED at each row goes to
BAND_DIR/<id>.json (f_p, f_res, impulse with their 95 % prediction intervals).

The law band comes from the delta method: for every fitted coefficient c of a
law, a copy of REFITTED with c moved by one hundredth of its standard error is
swept as well ("perturbed" entries); the notebook forms the gradient g of the
law's term from the finite differences and var(law) = g' C g with C the
coefficients' covariance (REFITTED's "covariance"; without one, the diagonal of
standard errors). `predict --band` gives intervals on f(t), f_p, f_res and the
impulse, not on the laws' terms, so it cannot draw this band itself.
Standard library only; the predict calls run two at a time.
"""
import concurrent.futures
import csv
import json
import math
import pathlib
import subprocess
import sys

# The reference case of the sweeps: T01 (h0 3 m, n0 0.45, L 60 m).
H0_M, N0, L_M = 3.0, 0.45, 60.0
# Each call is a process start (~0.03 s CPU, 0.1 s wall on a loaded machine): the
# sweeps are kept coarse (~230 calls) to fit the notebooks' time budget.
U0_SWEEP = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 11.0, 16.0]   # Fr0 0.18 to 2.9 at h0 = 3 m
ALPHA_SWEEP = [40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
N0_SWEEP = [0.40, 0.425, 0.45, 0.475, 0.50, 0.525, 0.55]
CURVE_ALPHAS = [40.0, 60.0, 80.0, 90.0]  # published and refitted curves against Fr0
BAND_ALPHAS = [60.0]  # the band needs perturbed sweeps: only this one
LAW_SWEEP = {"a1": "alpha0", "kres": "u0", "cn": "n0", "b": "u0", "ur": "u0", "c1": "u0",
             "c2": "u0"}


def sweep_points(sweep, alphas):
    if sweep == "u0":
        return [dict(h0=H0_M, alpha0=a, u0=u, n0=N0) for a in alphas for u in U0_SWEEP]
    if sweep == "alpha0":
        return [dict(h0=H0_M, alpha0=a, u0=8.0, n0=N0) for a in ALPHA_SWEEP]
    return [dict(h0=H0_M, alpha0=60.0, u0=8.0, n0=n) for n in N0_SWEEP]


def run_predict(impactfit, coeffs, point):
    args = [impactfit, "predict", "--h0", str(point["h0"]), "--alpha0", str(point["alpha0"]),
            "--u0", str(point["u0"]), "--n0", str(point["n0"]), "--L", str(L_M),
            "--coeffs", str(coeffs), "--t-end", "1", "--json"]
    p = subprocess.run(args, capture_output=True, text=True, check=False)
    out = {"inputs": point, "args": args[1:], "exit_code": p.returncode}
    if p.returncode == 0:
        out["output"] = json.loads(p.stdout)
    else:
        out["error"] = p.stderr.strip()
    return out


def main(argv):
    if len(argv) not in (4, 6, 7):
        print(__doc__, file=sys.stderr)
        return 2
    impactfit, published, refitted, out_path = argv[:4]
    if len(argv) >= 6:
        cases_dir = pathlib.Path(argv[5])
        cases_dir.mkdir(parents=True, exist_ok=True)
        with open(argv[4], newline="") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
        for r in rows:
            args = [impactfit, "predict", "--h0", r["h0_m"], "--alpha0", r["alpha0_deg"],
                    "--u0", r["u0_m_per_s"], "--n0", r["n0"], "--coeffs", published, "--json"]
            if r.get("L_m"):
                args += ["--L", r["L_m"]]
            if r.get("D_m"):
                args += ["--D", r["D_m"]]
            p = subprocess.run(args, capture_output=True, text=True, check=True)
            (cases_dir / f"{r['id']}.json").write_text(p.stdout)
            if len(argv) == 7:
                band_dir = pathlib.Path(argv[6])
                band_dir.mkdir(parents=True, exist_ok=True)
                k = args.index("--coeffs")
                band_args = args[:k] + ["--coeffs", refitted, "--band", "95"] + args[k + 2:]
                p = subprocess.run(band_args, capture_output=True, text=True, check=False)
                if p.returncode == 0:
                    (band_dir / f"{r['id']}.json").write_text(p.stdout)
                else:
                    (band_dir / f"{r['id']}.error").write_text(p.stderr)
        print(f"{cases_dir}: predict --json for {len(rows)} cases")
    out_path = pathlib.Path(out_path)
    perturbed_dir = out_path.parent / "perturbed"
    perturbed_dir.mkdir(parents=True, exist_ok=True)
    refit = json.loads(pathlib.Path(refitted).read_text())

    jobs = []  # (set label, law or None, coefficient name or None, step, file, points)
    for label, path in (("published", published), ("refitted", refitted)):
        for sweep in ("u0", "alpha0", "n0"):
            alphas = CURVE_ALPHAS if sweep == "u0" else None
            jobs.append((label, None, None, 0.0, path, sweep, sweep_points(sweep, alphas)))
    for k, c in enumerate(refit["coefficients"]):
        se, value = c.get("std_error"), c.get("value")
        if not c.get("fitted") or se is None or value is None or not math.isfinite(se) \
                or not math.isfinite(value) or se <= 0:
            continue
        step = 0.01 * se
        copy = json.loads(json.dumps(refit))
        copy["coefficients"][k]["value"] = value + step
        path = perturbed_dir / f"{c['name']}.json"
        path.write_text(json.dumps(copy, indent=1))
        sweep = LAW_SWEEP[c["law"]]
        alphas = BAND_ALPHAS if sweep == "u0" else None
        jobs.append(("perturbed", c["law"], c["name"], step, str(path), sweep,
                     sweep_points(sweep, alphas)))

    tasks = [(j, p) for j in jobs for p in j[6]]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda t: run_predict(impactfit, t[0][4], t[1]), tasks))
    entries, i = [], 0
    for label, law, name, step, path, sweep, points in jobs:
        n = len(points)
        entries.append({"set": label, "law": law, "coefficient": name, "step": step,
                        "coeffs": path, "sweep": sweep, "predictions": results[i:i + n]})
        i += n
    failed = sum(1 for r in results if r["exit_code"] != 0)
    doc = {"tool": "impactfit predict --json", "reference_case": {"h0": H0_M, "n0": N0, "L": L_M},
           "calls": len(results), "failed_calls": failed, "entries": entries}
    tmp = out_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc))
    tmp.replace(out_path)
    print(f"{out_path}: {len(results)} predict calls ({failed} failed)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/env python3
"""Sweep the loading function over the inputs the laws depend on (Python module).

The laws notebook (03_laws.ipynb) draws each law of the loading function
(a1, k_res*, c_n, b, u_r, c1, c2) as a curve against Fr0, alpha0 or Psi0,
for the published and the refitted coefficients, with a 95 % band. It must
not re-implement the laws in Python, so the curves are the terms of the
summary that `impactfit.predict` returns (the keys of `impactfit predict
--json`: h_res_star, k_res_star, c_n, b, u_r_m_per_s, c1, c2, with Fr0) over
three sweeps of the inputs. This script calls the module (docs/python.md),
in-process, and stores the summaries with the inputs used:

    predict_grid.py BUILD_DIR PUBLISHED.json REFITTED.json OUT.json [FEATURES.csv CASES_DIR [BAND_DIR]]

The module is imported from BUILD_DIR/python (where the build puts
impactfit*.so). A point the module refuses (ValueError) is stored with
"exit_code" 2 (the CLI's for the same input) and the message in "error".

With FEATURES.csv (from `impactfit extract`), the summary is also computed at
each row's inputs (published coefficients) and written to CASES_DIR/<id>.json
(the keys of `predict --json`): the notebook takes each case's Fr0 from there.
With BAND_DIR, the summary with the 95 % prediction band (REFITTED, band=95)
at each row goes to BAND_DIR/<id>.json (f_p, f_res, impulse with their
intervals), or its error to BAND_DIR/<id>.error.

The law band comes from the delta method: for every fitted coefficient c of a
law, a copy of REFITTED with c moved by one hundredth of its standard error is
swept as well ("perturbed" entries); the notebook forms the gradient g of the
law's term from the finite differences and var(law) = g' C g with C the
coefficients' covariance (REFITTED's "covariance"; without one, the diagonal of
standard errors). The band of `predict` is on f(t), f_p, f_res and the
impulse, not on the laws' terms, so it cannot draw this band itself.
"""
import csv
import json
import math
import pathlib
import sys
import warnings

import numpy as np

# The reference case of the sweeps: T01 (h0 3 m, n0 0.45, L 60 m).
H0_M, N0, L_M = 3.0, 0.45, 60.0
# A call takes well under a millisecond (in-process), so the sweeps are fine.
U0_SWEEP = [float(u) for u in np.round(np.geomspace(1.0, 16.0, 33), 6)]  # Fr0 0.18 to 2.9 at h0 = 3 m
ALPHA_SWEEP = [float(a) for a in np.arange(40.0, 90.01, 2.5)]
N0_SWEEP = [float(n) for n in np.round(np.arange(0.40, 0.5501, 0.0125), 6)]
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


def import_module(build_dir):
    """The `impactfit` module of the build in BUILD_DIR (BUILD_DIR/python)."""
    folder = pathlib.Path(build_dir) / "python"
    if not any(folder.glob("impactfit*.so")):
        raise SystemExit(f"error: {folder}: no impactfit*.so; build the Python module "
                         "(cmake --build BUILD_DIR --target impactfit_python; needs pybind11-dev)")
    sys.path.insert(0, str(folder))
    import impactfit  # pylint: disable=import-outside-toplevel
    return impactfit


def summary(result):
    """The summary keys of a predict result (its curve arrays dropped)."""
    return {k: v for k, v in result.items() if not isinstance(v, np.ndarray)}


def run_predict(impactfit, coeffs, point, **options):
    kwargs = dict(h0=point["h0"], alpha0=point["alpha0"], u0=point["u0"], n0=point["n0"],
                  L=point.get("L", L_M), coeffs=str(coeffs), **options)
    out = {"inputs": point, "kwargs": kwargs}
    try:
        out["output"] = summary(impactfit.predict(**kwargs))
        out["exit_code"] = 0
    except ValueError as e:
        out["exit_code"] = 2
        out["error"] = f"error: {e}"
    return out


def main(argv):
    if len(argv) not in (4, 6, 7):
        print(__doc__, file=sys.stderr)
        return 2
    build_dir, published, refitted, out_path = argv[:4]
    impactfit = import_module(build_dir)
    if len(argv) >= 6:
        cases_dir = pathlib.Path(argv[5])
        cases_dir.mkdir(parents=True, exist_ok=True)
        band_dir = pathlib.Path(argv[6]) if len(argv) == 7 else None
        if band_dir:
            band_dir.mkdir(parents=True, exist_ok=True)
        with open(argv[4], newline="") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
        for r in rows:
            kwargs = dict(h0=float(r["h0_m"]), alpha0=float(r["alpha0_deg"]),
                          u0=float(r["u0_m_per_s"]), n0=float(r["n0"]))
            if r.get("L_m"):
                kwargs["L"] = float(r["L_m"])
            if r.get("D_m"):
                kwargs["D"] = float(r["D_m"])
            result = summary(impactfit.predict(**kwargs, coeffs=published))
            (cases_dir / f"{r['id']}.json").write_text(json.dumps(result, indent=2))
            if band_dir:
                try:
                    result = summary(impactfit.predict(**kwargs, coeffs=refitted, band=95.0))
                    (band_dir / f"{r['id']}.json").write_text(json.dumps(result, indent=2))
                except ValueError as e:
                    (band_dir / f"{r['id']}.error").write_text(f"error: {e}\n")
        print(f"{cases_dir}: impactfit.predict for {len(rows)} cases")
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
    results = [run_predict(impactfit, j[4], p, t_end=1.0) for j, p in tasks]
    entries, i = [], 0
    for label, law, name, step, path, sweep, points in jobs:
        n = len(points)
        entries.append({"set": label, "law": law, "coefficient": name, "step": step,
                        "coeffs": path, "sweep": sweep, "predictions": results[i:i + n]})
        i += n
    failed = sum(1 for r in results if r["exit_code"] != 0)
    doc = {"tool": f"impactfit.predict (Python module {impactfit.__version__})", "reference_case": {"h0": H0_M, "n0": N0, "L": L_M},
           "calls": len(results), "failed_calls": failed, "entries": entries}
    tmp = out_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc))
    tmp.replace(out_path)
    print(f"{out_path}: {len(results)} impactfit.predict calls ({failed} failed)")
    return 0


if __name__ == "__main__":
    # A refitted set "not for design" warns at every call: say it once.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        status = main(sys.argv[1:])
    for message in sorted({str(w.message) for w in caught}):
        print(f"warning: {message}", file=sys.stderr)
    sys.exit(status)

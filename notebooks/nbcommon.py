"""Shared plumbing of the ImpactFit notebooks: where the inputs are, reading
what the CLI wrote, printing provenance, saving figures.

No physics here (nor anywhere in the notebooks): every curve drawn comes
from a file written by `impactfit` (DEM datasets, `predict`, `extract`,
`recalibrate`, `validate`; the laws' sweeps by predict_grid.py through the
Python module `impactfit`, docs/python.md). The DEM datasets are the bundled paper-resolution
records (data/records/paper80), linked into INPUTS/runs by make_inputs.sh.
Environment (set by notebooks/run.sh):
  IMPACTFIT_NB_INPUTS  folder built by notebooks/make_inputs.sh
                       (default: ../build/notebooks/inputs)
  IMPACTFIT_NB_PNG     where figures are saved as PNG (default: ../build/notebooks/png)
"""
import csv
import datetime
import json
import os
import pathlib
import sys

import h5py
import matplotlib
import matplotlib.pyplot as plt
import numpy as np

HERE = pathlib.Path.cwd()
INPUTS = pathlib.Path(os.environ.get("IMPACTFIT_NB_INPUTS",
                                     HERE.parent / "build" / "notebooks" / "inputs"))
PNG = pathlib.Path(os.environ.get("IMPACTFIT_NB_PNG", HERE.parent / "build" / "notebooks" / "png"))
PROVENANCE_KEYS = ("schema", "schema_version", "tool_version", "git_revision", "created_utc",
                   "source", "id", "stop_reason")

plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 110, "axes.grid": True,
                     "grid.alpha": 0.3, "legend.fontsize": 8, "font.size": 10,
                     "axes.titlesize": 11})


def environment():
    """Print the interpreter and library versions; the notebooks must run in
    Debian's /usr/bin/python3 (the kernel notebooks/run.sh installs)."""
    print("python      ", sys.executable, sys.version.split()[0])
    print("numpy       ", np.__version__, "  h5py", h5py.__version__,
          "  matplotlib", matplotlib.__version__)
    print("inputs      ", INPUTS)
    print("figures     ", PNG)
    if not sys.executable.startswith("/usr/bin/python3"):
        raise RuntimeError(f"kernel runs {sys.executable}, expected /usr/bin/python3: "
                           "run the notebooks through notebooks/run.sh")
    if not INPUTS.is_dir():
        raise FileNotFoundError(f"{INPUTS}: no inputs; run notebooks/make_inputs.sh first")


def provenance(path):
    """Root attributes of an ImpactFit dataset, as a dict (raises if the file is
    not a complete ImpactFit dataset)."""
    with h5py.File(path, "r") as f:
        if f.attrs.get("schema") != "impactfit.dataset" or f.attrs.get("complete") != 1:
            raise ValueError(f"{path}: not a complete ImpactFit dataset")
        return {k: (f.attrs[k].item() if hasattr(f.attrs[k], "item") else f.attrs[k])
                for k in PROVENANCE_KEYS if k in f.attrs}


def show_provenance(paths):
    """One line per file read: HDF5 root attributes for datasets; for CSV and
    JSON written by the CLI, its size, modification time and (JSON) schema."""
    rows = []
    for p in paths:
        p = pathlib.Path(p)
        if p.suffix == ".h5":
            a = provenance(p)
            rows.append((p.name, a.get("schema", "") + f" v{a.get('schema_version', '')}",
                         a.get("tool_version", ""), a.get("git_revision", ""),
                         a.get("created_utc", ""), f"{a.get('source', '')} {a.get('id', '')}"))
        else:
            st = p.stat()
            mtime = datetime.datetime.fromtimestamp(st.st_mtime, datetime.timezone.utc)
            schema = ""
            if p.suffix == ".json":
                doc = json.loads(p.read_text())
                if isinstance(doc, dict):
                    schema = str(doc.get("schema", doc.get("tool", "")))
                    if "schema_version" in doc:
                        schema += f" v{doc['schema_version']}"
            rows.append((p.name, schema or p.suffix[1:], "", "", mtime.strftime("%Y-%m-%dT%H:%M:%SZ"),
                         f"{st.st_size} bytes"))
    head = ("file", "schema", "tool", "git revision", "created (UTC)", "source / id")
    widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
    for r in [head] + rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))


def read_dataset(path):
    """Time series, case and config of an ImpactFit dataset (h5py)."""
    with h5py.File(path, "r") as f:
        ts = {name: f["time_series"][name][:] for name in f["time_series"]}
        units = {name: f["time_series"][name].attrs.get("unit", "") for name in f["time_series"]}
        out = {"ts": ts, "units": units, "case": dict(f["case"].attrs),
               "config": dict(f["config"].attrs), "attrs": dict(f.attrs), "path": str(path)}
        if "deposit" in f:
            out["deposit"] = {k: f["deposit"][k][:] for k in f["deposit"]}
        if "raw_time_series" in f:
            out["raw"] = {k: f["raw_time_series"][k][:] for k in f["raw_time_series"]}
        if "provenance" in f:
            out["steps"] = [(g.attrs["step"], dict(g["parameters"].attrs) if "parameters" in g
                             else {}) for _, g in sorted(f["provenance"].items())]
        return out


def dem_run(d):
    """The run summary a DEM dataset carries in its dem_run provenance step
    (f_max, f_res, energy_audit_error = the run's largest |closure error|, wall_s,
    particles, steps, ...), as a dict; {} if it has none (a measured record)."""
    for step, params in d.get("steps", []):
        if step == "dem_run":
            return {k: (v.item() if hasattr(v, "item") else v) for k, v in params.items()}
    return {}


def read_csv(path):
    """A CSV written by the CLI as {column: array} (numbers where they parse);
    `#` comment lines are skipped."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    cols = {}
    for k in (rows[0].keys() if rows else []):
        vals = [r[k] for r in rows]
        try:
            cols[k] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            cols[k] = np.array(vals, dtype=object)
    return cols


def read_curve(path):
    """A `predict -o` curve: (t_s, force_kN_per_m)."""
    c = read_csv(path)
    return c["t_s"], c["force_kN_per_m"]


def run_index():
    """runs/index.csv (the records make_inputs.sh links): a dict tag-or-id -> row (dict)."""
    with open(INPUTS / "runs" / "index.csv", newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = {}
    for r in rows:
        out[r["id"]] = r
        if r.get("tag"):
            out[r["tag"]] = r
    return out


def run_path(tag_or_id):
    r = run_index()[tag_or_id]
    p = pathlib.Path(r["file"])
    return p if p.is_absolute() else INPUTS / "runs" / p.name


def savefig(fig, name):
    PNG.mkdir(parents=True, exist_ok=True)
    path = PNG / f"{name}.png"
    fig.savefig(path, bbox_inches="tight")
    print("saved", path)
    return path


def read_prediction(stem):
    """`predict` outputs for STEM (a path without suffix, e.g. INPUTS/"predict/T01.refitted"):
    (summary dict, (t_s, force_kN_per_m)) or, when predict refused the inputs (its
    message recorded by make_inputs.sh in STEM.error), (None, None, message)."""
    stem = pathlib.Path(stem)
    err = stem.with_name(stem.name + ".error")
    if err.is_file():
        return None, None, err.read_text().strip()
    summary = json.loads(stem.with_name(stem.name + ".json").read_text())
    return summary, read_curve(stem.with_name(stem.name + ".csv")), None


def validity_status(validity):
    """'fail', 'unknown' or 'pass' from a validity object of predict/validate."""
    if validity.get("any_fail"):
        return "fail"
    return "unknown" if validity.get("any_unknown") else "pass"

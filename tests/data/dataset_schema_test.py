#!/usr/bin/env python3
"""A dataset written by the code, read with h5py against docs/dataset-format.md.

usage: dataset_schema_test.py IMPACTFIT_BIN DOCS_DATASET_FORMAT_MD WORK_DIR

Runs a tiny `impactfit simulate`, then checks the file against the layout
block of the documentation (every documented /time_series channel of a DEM
run, with its shape and unit; every channel in the file documented), the
NeXus attributes and the dimension scales; then exports the run to CSV,
ingests that CSV (columns guessed, TOML sidecar with tables) and checks the
ingested dataset the same way, its raw series included.
"""
import pathlib
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"command failed ({r.returncode}): {' '.join(map(str, args))}")
    return r.stdout


def documented(doc_text):
    """{group: {name: (shape, unit)}} from the layout block of the doc."""
    block = doc_text.split("## Layout", 1)[1].split("```", 2)[1]
    groups, group = {}, None
    for line in block.splitlines():
        m = re.match(r"^/(\w+)", line)
        if m:
            group = m.group(1)
            groups[group] = {}
            continue
        m = re.match(r"^  (\w+)\s+\((N|M|P)(, 3)?,?\)\s+(\S+)", line)
        if m and group:
            shape = ("rows", 3) if m.group(3) else ("rows",)
            groups[group][m.group(1)] = (shape, m.group(4))
    return groups


def as_str(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def check_nxdata(f, group, signal, axis):
    g = f[group]
    check(as_str(g.attrs.get("NX_class")) == "NXdata", f"{group}: NX_class = NXdata")
    check(as_str(g.attrs.get("signal")) == signal, f"{group}: signal = {signal}")
    check(as_str(g.attrs.get("axes")) == axis, f"{group}: axes = {axis}")
    check(int(g.attrs.get(f"{axis}_indices", -1)) == 0, f"{group}: {axis}_indices = 0")
    scale = g[axis]
    check(as_str(scale.attrs.get("CLASS")) == "DIMENSION_SCALE", f"{group}/{axis} is a dimension scale")
    check(as_str(scale.attrs.get("NAME")) == axis, f"{group}/{axis}: scale name {axis}")
    for name, ds in g.items():
        check(as_str(ds.attrs.get("units")) == as_str(ds.attrs.get("unit")),
              f"{group}/{name}: units = unit")
        long_name = as_str(ds.attrs.get("long_name", ""))
        check(long_name.endswith(f"({as_str(ds.attrs['unit'])})"),
              f"{group}/{name}: long_name '{long_name}' ends with its unit")
        if name == axis:
            continue
        check(ds.shape[0] == scale.shape[0], f"{group}/{name}: one row per {axis} sample")
        scales = [s.name for s in ds.dims[0].values()]
        check(scales == [f"/{group}/{axis}"], f"{group}/{name}: dimension 0 scale {scales}")


def main():
    binary, doc_path, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    doc = documented(doc_path.read_text())
    run_h5 = work / "run.h5"
    run(binary, "simulate", "--h0", 1, "--alpha0", 60, "--u0", 4, "--n0", 0.45, "--L", 3, "--D",
        0.15, "--t-end", 0.03, "--threads", 1, "--quiet", "-o", run_h5)

    with h5py.File(run_h5, "r") as f:
        check(f.attrs["schema"] == "impactfit.dataset", "schema")
        check(as_str(f.attrs.get("NX_class")) == "NXentry", "root NX_class = NXentry")
        check(as_str(f.attrs.get("default")) == "time_series", "root default = time_series")
        for key in ("schema_version", "tool_version", "git_revision", "created_utc", "source", "id",
                    "stop_reason", "complete"):
            check(key in f.attrs, f"root attribute {key}")
        ts = f["time_series"]
        n = ts["t_s"].shape[0]
        for name, (shape, unit) in doc["time_series"].items():
            check(name in ts, f"documented channel time_series/{name} in a DEM dataset")
            if name in ts:
                want = (n,) if len(shape) == 1 else (n, 3)
                check(ts[name].shape == want, f"time_series/{name} shape {ts[name].shape} != {want}")
                check(as_str(ts[name].attrs["unit"]) == unit, f"time_series/{name} unit {unit}")
        for name in ts:
            check(name in doc["time_series"], f"time_series/{name} is documented")
        check_nxdata(f, "time_series", "force_kN_per_m", "t_s")
        check_nxdata(f, "deposit", "z_m", "x_m")
        for group in ("initial_packing", "final_state", "deposit", "case", "config", "provenance"):
            check(group in f and group in doc, f"/{group} in the file and in the doc")
        for group in ("initial_packing", "final_state"):
            g = f[group]
            for name, (shape, unit) in doc[group].items():
                check(name in g and as_str(g[name].attrs["unit"]) == unit, f"{group}/{name} [{unit}]")
            check(as_str(g.attrs.get("NX_class")) == "NXcollection", f"{group}: NXcollection")
        check(float(f["initial_packing"].attrs["time_s"]) == 0.0, "initial_packing time_s = 0")
        t_end = float(f["final_state"].attrs["time_s"])
        check(t_end > 0.0, "final_state time_s > 0")
        check(f["final_state/radii_m"].shape == f["initial_packing/radii_m"].shape,
              "final_state: as many grains as the packing")
        steps = [as_str(g.attrs["step"]) for _, g in sorted(f["provenance"].items())]
        check(steps == ["dem_run"], f"provenance steps {steps}")
        # The documented sign convention: the mass pushes the obstacle
        # towards +x and presses the base towards -z.
        fx = ts["obstacle_force_N"][:, 0]
        check(fx.max() > 0 and fx.sum() > 0, "obstacle force x > 0 (compression)")
        check(ts["base_force_N"][:, 2].min() < 0, "base force z < 0")
        width = float(f["case"].attrs["width_m"])
        check(np.allclose(ts["force_kN_per_m"][:], fx / width / 1000.0, rtol=1e-12, atol=0),
              "force_kN_per_m = obstacle_force_N x / width / 1000")
        force = ts["force_kN_per_m"][:]
        check([s.name for s in ts["obstacle_force_N"].dims[1].values()] == ["/component"],
              "obstacle_force_N: dimension 1 scale /component")

    # netCDF readers see the dimension scales (when xarray and h5netcdf are installed).
    try:
        import xarray
        import h5netcdf  # noqa: F401
    except ImportError:
        xarray = None
    if xarray is not None:
        with xarray.open_dataset(run_h5, group="time_series", engine="h5netcdf") as xd:
            check(list(xd["force_kN_per_m"].dims) == ["t_s"], "xarray: force against t_s")
            check(list(xd["obstacle_force_N"].dims) == ["t_s", "component"],
                  "xarray: vectors against t_s, component")
            check(np.array_equal(xd["force_kN_per_m"].values, force), "xarray: the same values")

    # Export to CSV, ingest it back with nothing but a TOML sidecar.
    csv = work / "run.csv"
    run(binary, "export", run_h5, "-o", csv)
    header = csv.read_text().splitlines()[0].split(",")
    check(header[:2] == ["t_s", "force_kN_per_m"], f"export header {header[:2]}")
    check("obstacle_force_N_x" in header and "base_force_N_z" in header,
          "export keeps the vector channels")
    meta = work / "run.toml"
    meta.write_text('id = "reingested"\n[flow]\nh0_m = 1\nu0_m_per_s = 4\nalpha0_deg = 60\n'
                    '[material]\nn0 = 0.45\nnotes = """\nexported and\ningested"""\n'
                    '[channel]\nwidth_m = 1.2\n')
    ingested = work / "ingested.h5"
    run(binary, "ingest", csv, "--meta", meta, "--resample-dt", 0.0025, "-o", ingested)
    with h5py.File(ingested, "r") as f:
        check(as_str(f.attrs.get("default")) == "time_series", "ingested: root default")
        check_nxdata(f, "time_series", "force_kN_per_m", "t_s")
        check("raw_time_series" in f, "ingested: raw_time_series after a resampling")
        if "raw_time_series" in f:
            check_nxdata(f, "raw_time_series", "force_kN_per_m", "t_s")
            check(np.array_equal(f["raw_time_series/force_kN_per_m"][:], force),
                  "the raw series is the exported force, bit for bit")
        check(as_str(f["config"].attrs["meta.notes"]) == "exported and\ningested", "notes")

    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("dataset schema: all checks passed")


if __name__ == "__main__":
    main()

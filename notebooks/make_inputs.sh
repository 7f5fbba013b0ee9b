#!/usr/bin/env bash
# Build the files the notebooks read, with the CLI only, into INPUTS
# (default build/notebooks/inputs). Each step is skipped when its output
# already exists, so a second run costs nothing; delete a file (or the
# folder) to redo that step.
#
#   notebooks/make_inputs.sh [--build-dir DIR] [--inputs DIR]
#
# The DEM data are the 80 bundled paper-resolution records
# (data/records/paper80: t, force, contact height, kinetic energy, case and
# run metadata; no DEM is run for them here). Layout:
#   runs/<id>.h5, runs/index.csv   links to the records and their index (id, tag, inputs,
#                                  run wall time, f_max, f_res from each record's dem_run step)
#   recalibration/                 impactfit recalibrate --records RECORDS -o recalibration:
#                                  coefficients.json (the result, global fit),
#                                  coefficients_staged.json, features.csv (= impactfit
#                                  extract RECORDS), cross_validation.csv, report.md
#   features.csv, coefficients.json, coefficients_staged.json, cross_validation.csv
#                                  links into recalibration/
#   predict/<tag>.<set>.csv|json   loading function for T01-T19, set = published|refitted
#                                  (refitted: coefficients.json, with --band 95)
#   laws/grid.json                 impactfit.predict sweeps (Python module) for the law curves and bands
#   predict/features/<id>.json     impactfit.predict summary at each features.csv row (its Fr0)
#   predict/band/<id>.json         impactfit.predict(band=95) summary (refitted) at each row
#   measured/source/<stem>.csv|json  a measurement-like record and its sidecar (one of the
#                                  records, exported, unless NB_MEASURED_SRC is set)
#   measured/<stem>.h5             the ingested dataset; <stem>.<set>.csv|json its
#                                  predictions; validate.<set>.json
#   speed/                         T01 at the quick preset (one simulate, a few s) for the
#                                  speed/error notebook; with IMPACTFIT_NB_PAPER=1 also
#                                  the paper preset (see speed_error.sh)
#
# Environment:
#   NB_RECORDS      folder of datasets to draw and fit instead of data/records/paper80
#                   (e.g. the runs/ of a campaign, whose full datasets also hold the
#                   coordination and energy-audit channels)
#   NB_RECORD_MEASURED  the record exported and ingested as the measurement-like record
#                   (default C26: h0 3 m, alpha0 80 deg, u0 4 m/s, not a Table 3 test)
#   NB_MEASURED_SRC a folder of measurement CSVs, each with a JSON sidecar <stem>.json
#                   (e.g. data/examples once it lands), ingested instead
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/.." && pwd)"
build="$src/build"
inputs=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    --inputs) inputs="$2"; shift 2 ;;
    *) echo "error: unknown argument $1 (use --build-dir DIR, --inputs DIR)" >&2; exit 2 ;;
  esac
done
build="$(cd "$build" && pwd)"
inputs="${inputs:-$build/notebooks/inputs}"
bin="$build/bin/impactfit"
[[ -x "$bin" ]] || { echo "error: $bin not found; build first (cmake --build $build)" >&2; exit 1; }
py=/usr/bin/python3
published="$src/data/coefficients/published.json"
records="$(cd "${NB_RECORDS:-$src/data/records/paper80}" && pwd)"
mkdir -p "$inputs"/{runs,predict,laws,measured}
cd "$inputs"
t_step=$(date +%s.%N); what="start"
# step NAME: announce a step; the previous one's wall time goes to timings.txt.
step() {
  local now; now=$(date +%s.%N)
  awk -v a="$t_step" -v b="$now" -v n="$what" 'BEGIN { printf "  %-40s %7.1f s\n", n, b - a }' \
    >> timings.txt
  t_step=$now; what="$*"
  [[ "$what" == done ]] || echo "== notebooks inputs: $* =="
}
: > timings.txt
# try ERRFILE CMD...: run a CLI step whose failure is a result, not a broken input
# build (refitted coefficients can leave a case outside where the function is
# defined, e.g. c2 <= 0): its message goes to ERRFILE, which the notebooks show.
try() {
  local err="$1"; shift
  rm -f "$err"
  if ! "$@" 2> "$err.tmp"; then
    mv "$err.tmp" "$err"
    echo "   (failed, recorded in $err: $(head -1 "$err"))"
  else
    mv "$err.tmp" "${err%.error}.log"   # solver chatter of a successful step
  fi
}

# Another records folder than last time: everything made from the records is redone.
if [[ "$(cat runs/.records 2>/dev/null)" != "$records" ]]; then
  rm -rf runs recalibration features.csv coefficients.json coefficients_staged.json \
    cross_validation.csv report.md predict laws measured
  mkdir -p runs predict laws measured
fi
if [[ ! -f runs/index.csv ]]; then
  step "index the records in $records"
  # Links, not copies; the index holds what the notebooks look cases up by (tag, inputs)
  # and each record's own run summary (its dem_run provenance step).
  "$py" - "$records" runs <<'EOF'
import csv, os, pathlib, sys
import h5py
src, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
rows = []
for p in sorted(src.glob("*.h5")):
    with h5py.File(p, "r") as f:
        if f.attrs.get("schema") != "impactfit.dataset" or f.attrs.get("complete") != 1:
            continue
        case, cfg = f["case"].attrs, f["config"].attrs
        run = {}
        for g in f.get("provenance", {}).values():
            if g.attrs.get("step") == "dem_run" and "parameters" in g:
                run = dict(g["parameters"].attrs)
        tag = cfg.get("case_tag", "")
        rows.append({"id": f.attrs.get("id", p.stem), "tag": tag if isinstance(tag, str) else tag.decode(),
                     "h0_m": case["h0_m"], "alpha0_deg": case["alpha0_deg"],
                     "u0_m_per_s": case["u0_m_per_s"], "n0": case["n0"], "L_m": case["L_m"],
                     "status": "done", "wall_s": run.get("wall_s", ""),
                     "f_max_kN_per_m": run.get("f_max_kN_per_m", ""),
                     "f_res_kN_per_m": run.get("f_res_kN_per_m", ""), "file": p.name})
    link = out / p.name
    if link.is_symlink() or link.exists():
        link.unlink()
    link.symlink_to(p)
if not rows:
    sys.exit(f"error: {src} holds no complete ImpactFit dataset")
with open(out / "index.csv", "w", newline="") as fh:
    fh.write(f"# the records of {src} (links); wall_s, f_max, f_res: each record's dem_run step\n")
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print(f"runs/index.csv: {len(rows)} records")
EOF
  echo "$records" > runs/.records
fi
mapfile -t run_files < <("$py" -c 'import csv,sys
for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#")):
    if r["status"] == "done": print("runs/" + r["file"].split("/")[-1])' runs/index.csv)
[[ ${#run_files[@]} -gt 0 ]] || { echo "error: runs/index.csv lists no record" >&2; exit 1; }

# The refit: recalibrate on the records (no campaign): features (the table `impactfit
# extract RECORDS` writes), the staged law fits, the global fit of the 18 coefficients
# (the result, coefficients.json, with the covariance and the cases' scatter that
# `predict --band` uses), the leave-one-case-out validation and report.md. ~1.5-3 min
# (most of it the leave-one-out; re-simulating the two cheapest records ~20 s).
if [[ ! -f recalibration/report.md ]]; then
  step "recalibrate --records (fit, leave-one-out, report)"
  rm -rf recalibration features.csv coefficients.json laws predict/*.refitted.* predict/features \
    predict/band measured/*.refitted.* measured/validate.refitted.*
  mkdir -p laws
  "$bin" recalibrate --records "$records" -o recalibration > recalibrate.txt 2> recalibrate.log \
    || { tail -20 recalibrate.log >&2; echo "error: recalibrate failed (recalibrate.log)" >&2; exit 1; }
  tail -3 recalibrate.txt
fi
for f in features.csv coefficients.json coefficients_staged.json cross_validation.csv report.md; do
  [[ -e "$f" ]] || ln -s "recalibration/$f" "$f"
done

step "predict T01-T19, published and refitted"
# Loading function for every Table 3 test (cheap: a few ms each), published and
# refitted (coefficients.json, with its 95 % prediction interval: the csv's
# f_lo/f_hi_kN_per_m columns, the json's *_lo/*_hi), whether or not its record is
# in RECORDS.
for c in T01 T02 T03 T04 T05 T06 T07 T08 T09 T10 T11 T12 T13 T14 T15 T16 T17 T18 T19; do
  for set in published refitted; do
    coeffs=(--coeffs "$published"); [[ "$set" == refitted ]] && coeffs=(--coeffs "$inputs/coefficients.json" --band 95)
    if [[ ! -f "predict/$c.$set.json" ]]; then
      try "predict/$c.$set.error" "$bin" predict --case "$c" "${coeffs[@]}" --t-end 3 \
        --dt 1e-3 -o "predict/$c.$set.csv" --json > "predict/$c.$set.json"
    fi
  done
done

if [[ ! -f laws/grid.json ]]; then
  step "predict sweeps for the laws"
  "$py" "$here/predict_grid.py" "$build" "$published" "$inputs/coefficients.json" laws/grid.json \
    features.csv predict/features predict/band
fi

# A measurement-like record until data/examples/ lands: one of the records
# (NB_RECORD_MEASURED, default C26: h0 3 m, alpha0 80 deg, u0 4 m/s, inside the
# validity domain, not a Table 3 test), exported to CSV and ingested as a flume
# record with a JSON sidecar written from the record's case, like a lab file.
if [[ -z "${NB_MEASURED_SRC:-}" ]]; then
  mrec="${NB_RECORD_MEASURED:-C26}"
  if [[ ! -f "measured/source/record_$mrec.csv" ]]; then
    step "measurement-like record: export $mrec"
    mkdir -p measured/source
    [[ -f "runs/$mrec.h5" ]] || { echo "error: no record runs/$mrec.h5 (NB_RECORD_MEASURED)" >&2; exit 1; }
    "$bin" export "runs/$mrec.h5" -o "measured/source/record_$mrec.csv"
    "$py" - "runs/$mrec.h5" "measured/source/record_$mrec.json" <<'EOF'
import json, sys
import h5py
with h5py.File(sys.argv[1], "r") as f:
    c, cfg = f["case"].attrs, f["config"].attrs
    t = f["time_series"]["t_s"][:]
    rid = f.attrs["id"]
    preset = cfg.get("preset", "")
    meta = {"h0_m": float(c["h0_m"]), "u0_m_per_s": float(c["u0_m_per_s"]),
            "alpha0_deg": float(c["alpha0_deg"]), "n0": float(c["n0"]), "L_m": float(c["L_m"]),
            "width_m": float(c["width_m"]), "D_m": float(c["D_m"]),
            "sampling_rate_Hz": round((len(t) - 1) / (t[-1] - t[0])), "source": "flume",
            "id": f"record_{rid}",
            "material": f"DEM record {rid}, {preset} preset (stand-in for a measured record)",
            "notes": f"made by notebooks/make_inputs.sh: impactfit export of the bundled record {rid}; "
                     "replace by data/examples"}
json.dump(meta, open(sys.argv[2], "w"), indent=1)
EOF
  fi
  measured_src="$inputs/measured/source"
else
  measured_src="$(cd "$NB_MEASURED_SRC" && pwd)"
fi
shopt -s nullglob
for csv in "$measured_src"/*.csv; do
  stem="$(basename "$csv" .csv)"
  meta="$measured_src/$stem.json"
  [[ -f "$meta" ]] || { echo "skipping $csv: no sidecar $meta" >&2; continue; }
  if [[ ! -f "measured/$stem.h5" ]]; then
    step "ingest $csv"
        # Column names as `impactfit export` writes them; a lab file's own names are
    # found by the ingest guesses (t/time, F/force/load, contact_height).
    extra=()
    if head -1 "$csv" | grep -q 'force_kN_per_m \[kN/m\]'; then
      extra=(--time-col "t_s [s]" --force-col "force_kN_per_m [kN/m]"
             --height-col "contact_height_m [m]" --force-unit kN/m --time-unit s)
    fi
    "$bin" ingest "$csv" --meta "$meta" "${extra[@]}" -o "measured/$stem.h5"
  fi
  if [[ ! -f "measured/$stem.published.csv" ]]; then
    read -r h0 alpha0 u0 n0 L <<< "$("$py" -c 'import json,sys; m=json.load(open(sys.argv[1]));
g=lambda *k: next(m[x] for x in k if x in m); print(g("h0_m","h0"), g("alpha0_deg","alpha0"),
g("u0_m_per_s","u0"), g("n0"), m.get("L_m", m.get("L", "")))' "$meta")"
    lopt=(); [[ -n "$L" ]] && lopt=(--L "$L")
    for set in published refitted; do
      coeffs="$published"; [[ "$set" == refitted ]] && coeffs="$inputs/coefficients.json"
      try "measured/$stem.$set.error" "$bin" predict --h0 "$h0" --alpha0 "$alpha0" --u0 "$u0" \
        --n0 "$n0" "${lopt[@]}" --coeffs "$coeffs" --t-end 3 -o "measured/$stem.$set.csv" \
        --json > "measured/$stem.$set.json"
    done
  fi
done
ingested=(measured/*.h5)
if [[ ! -f measured/validate.published.json && ${#ingested[@]} -gt 0 ]]; then
  step "validate measured records"
  "$bin" validate "${ingested[@]}" -o measured/validate.published.json > /dev/null \
    2> measured/validate.published.log
  try measured/validate.refitted.error "$bin" validate "${ingested[@]}" \
    --coeffs coefficients.json -o measured/validate.refitted.json > /dev/null
fi

# Speed against error (notebook 4): T01 at the quick preset, one thread, against the
# record of T01 (paper preset); with IMPACTFIT_NB_PAPER=1 also a fresh paper-preset run.
if [[ ! -f speed/summary.csv ]]; then
  presets=quick; [[ "${IMPACTFIT_NB_PAPER:-0}" == 1 ]] && presets="quick paper"
  step "speed/error: simulate T01 ($presets preset)"
  "$here/speed_error.sh" --build-dir "$build" --out "$inputs/speed" --presets "$presets"
fi
step done
echo "== notebooks inputs ready in $inputs (step times: $inputs/timings.txt) =="

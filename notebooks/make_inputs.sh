#!/usr/bin/env bash
# Build the files the notebooks read, with the CLI only, into INPUTS
# (default build/notebooks/inputs). Each step is skipped when its output
# already exists, so a second run costs nothing; delete a file (or the
# folder) to redo that step.
#
#   notebooks/make_inputs.sh [--build-dir DIR] [--inputs DIR]
#
# Layout (the names `impactfit recalibrate` will write, so that the notebooks
# can later read a recalibration folder unchanged):
#   runs/<id>.h5, runs/index.csv   quick-preset DEM runs of NB_CASES (campaign)
#   features.csv                   impactfit extract RUNS (table: extract.txt); RUNS = the
#                                  files runs/index.csv lists as done
#   coefficients.json, fit.txt     impactfit fit --include-outside (JSON + table)
#   validate.json                  impactfit validate RUNS --coeffs coefficients.json
#   predict/<tag>.<set>.csv|json   loading function for T01-T19, set = published|refitted
#   laws/grid.json                 predict --json sweeps for the law curves and bands
#   predict/features/<id>.json     predict --json at each features.csv row (its Fr0)
#   measured/source/<stem>.csv|json  a measurement-like record and its sidecar (made
#                                  here from a DEM run unless NB_MEASURED_SRC is set)
#   measured/<stem>.h5             the ingested dataset; <stem>.<set>.csv|json its
#                                  predictions; validate.<set>.json
#   speed/                         only with IMPACTFIT_NB_PAPER=1: see speed_error.sh
#
# Environment:
#   NB_CASES        campaign rows (ids or Table 3 tags), comma-separated
#   NB_JOBS         campaign --jobs (default 2; this machine has 2 cores)
#   NB_MEASURED_SRC a folder of measurement CSVs, each with a JSON sidecar <stem>.json
#                   (e.g. data/examples once it lands). Unset: one record is made here
#                   from a DEM run (simulate, export, ingest).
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
campaign="$src/data/campaigns/paper80.csv"
published="$src/data/coefficients/published.json"
# The Table 3 series without its two most expensive quick rows (T17: n0 = 0.40,
# D shrinks to 0.267 m, ~20,000 grains, ~2 min; T11: h0 = 2 m) to stay within
# the 5-minute budget; add them with NB_CASES.
cases="${NB_CASES:-T01,T02,T03,T04,T05,T06,T07,T08,T09,T10,T12,T13,T14,T15,T16,T18,T19}"
jobs="${NB_JOBS:-2}"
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

if [[ ! -f runs/index.csv ]] || [[ "$(cat runs/.cases 2>/dev/null)" != "$cases" ]]; then
  step "campaign --preset quick --cases $cases --jobs $jobs"
  "$bin" campaign "$campaign" --preset quick --cases "$cases" --jobs "$jobs" -o runs --resume
  echo "$cases" > runs/.cases
  rm -rf features.csv coefficients.json fit.txt validate.json predict/*.refitted.* laws predict/features
  mkdir -p laws
fi
# The runs of this campaign (runs/ may hold older cases from another NB_CASES).
mapfile -t run_files < <("$py" -c 'import csv,sys
for r in csv.DictReader(open(sys.argv[1])):
    if r["status"] == "done": print("runs/" + r["file"].split("/")[-1])' runs/index.csv)
[[ ${#run_files[@]} -gt 0 ]] || { echo "error: runs/index.csv lists no finished run" >&2; exit 1; }
if [[ ! -f features.csv ]]; then
  step "extract"
  "$bin" extract "${run_files[@]}" -o features.csv > extract.txt 2> extract.log
fi
if [[ ! -f coefficients.json ]]; then
  step "fit --include-outside"
  # Exit 1 means some law's solver did not converge: the JSON still records it,
  # and the laws notebook shows it, so it does not stop the inputs.
  "$bin" fit features.csv --include-outside -o coefficients.json | tee fit.txt || true
  [[ -f coefficients.json ]] || { echo "error: fit wrote no coefficients.json" >&2; exit 1; }
fi
if [[ ! -f validate.json ]]; then
  step "validate"
  try validate.error "$bin" validate "${run_files[@]}" --coeffs coefficients.json -o validate.json \
    > validate.txt
fi

step "predict T01-T19, published and refitted"
# Loading function for every Table 3 test (cheap: a few ms each), published and
# refitted, whether or not its DEM run is in NB_CASES.
for c in T01 T02 T03 T04 T05 T06 T07 T08 T09 T10 T11 T12 T13 T14 T15 T16 T17 T18 T19; do
  for set in published refitted; do
    coeffs="$published"; [[ "$set" == refitted ]] && coeffs="$inputs/coefficients.json"
    if [[ ! -f "predict/$c.$set.json" ]]; then
      try "predict/$c.$set.error" "$bin" predict --case "$c" --coeffs "$coeffs" --t-end 3 \
        --dt 1e-3 -o "predict/$c.$set.csv" --json > "predict/$c.$set.json"
    fi
  done
done

if [[ ! -f laws/grid.json ]]; then
  step "predict sweeps for the laws"
  "$py" "$here/predict_grid.py" "$bin" "$published" "$inputs/coefficients.json" laws/grid.json \
    features.csv predict/features
fi

# A measurement-like record until data/examples/ lands: a DEM run at inputs
# the campaign does not hold (alpha0 70 deg, u0 6 m/s), exported to CSV and
# ingested as a flume record with a JSON sidecar, like a lab file.
if [[ -z "${NB_MEASURED_SRC:-}" ]]; then
  if [[ ! -f measured/source/dem_a70_u6.csv ]]; then
    step "measurement-like record: simulate, export"
    mkdir -p measured/source
    "$bin" simulate --h0 3 --alpha0 70 --u0 6 --n0 0.45 --L 60 --preset quick --threads 1 \
      --seed 7 --quiet -o measured/source/dem_a70_u6.run.h5 --json \
      > measured/source/dem_a70_u6.simulate.json
    "$bin" export measured/source/dem_a70_u6.run.h5 -o measured/source/dem_a70_u6.csv
    cat > measured/source/dem_a70_u6.json <<'EOF'
{"h0_m": 3, "u0_m_per_s": 6, "alpha0_deg": 70, "n0": 0.45, "L_m": 60, "width_m": 4.0, "D_m": 0.5,
 "sampling_rate_Hz": 200, "source": "flume", "id": "dem_a70_u6",
 "material": "DEM quick preset (stand-in for a measured record)",
 "notes": "made by notebooks/make_inputs.sh: impactfit simulate + export; D = h0/6 (quick preset), width = 8 D; replace by data/examples"}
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

if [[ "${IMPACTFIT_NB_PAPER:-0}" == 1 ]]; then
  "$here/speed_error.sh" --build-dir "$build" --out "$inputs/speed"
fi
step done
echo "== notebooks inputs ready in $inputs (step times: $inputs/timings.txt) =="

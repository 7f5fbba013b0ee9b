#!/usr/bin/env bash
# Speed against error for T01: the quick and paper presets, one thread each,
# run one after the other (so neither slows the other), then `extract`.
# Writes OUT/T01_<preset>.h5, .simulate.json, .csv (export), OUT/features_<preset>.csv
# and OUT/summary.csv (one row per preset: run cost from `simulate --json`,
# features from `extract`), the table 04_speed_error.ipynb reads.
#
#   notebooks/speed_error.sh [--build-dir DIR] [--out DIR] [--presets "quick paper"]
#
# make_inputs.sh runs it with --presets quick (the paper side of notebook 4 is the
# bundled record of T01) and with "quick paper" when IMPACTFIT_NB_PAPER=1.
# The paper run (time-step safety 0.2) costs minutes of one thread (399 s for the
# committed cache, an earlier engine version), too much for every CI run:
# notebooks/data/speed_error/ holds the committed copy of everything but the .h5
# files; refresh it with
#   notebooks/speed_error.sh --out notebooks/data/speed_error
# (the .h5 files there are not committed: see notebooks/.gitignore).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$here/../build"
out="$build/notebooks/inputs/speed"
presets="quick paper"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --presets) presets="$2"; shift 2 ;;
    *) echo "error: unknown argument $1 (use --build-dir DIR, --out DIR, --presets LIST)" >&2; exit 2 ;;
  esac
done
bin="$(cd "$build" && pwd)/bin/impactfit"
mkdir -p "$out"
cd "$out"
for preset in $presets; do
  if [[ ! -f "T01_$preset.h5" ]]; then
    echo "== speed/error: simulate --case T01 --preset $preset --threads 1 =="
    "$bin" simulate --case T01 --preset "$preset" --threads 1 --quiet -o "T01_$preset.h5" \
      --json > "T01_$preset.simulate.json"
  fi
done
for preset in $presets; do
  "$bin" extract "T01_$preset.h5" -o "features_$preset.csv"
  "$bin" export "T01_$preset.h5" -o "T01_$preset.csv"
done
/usr/bin/python3 - $presets <<'EOF'
# Join the two CLI outputs per preset (no computation beyond copying fields).
import csv, json, sys
rows = []
for preset in sys.argv[1:]:
    sim = json.load(open(f"T01_{preset}.simulate.json"))
    f = next(csv.DictReader(open(f"features_{preset}.csv")))
    row = {"preset": preset, "file": f"T01_{preset}.h5"}
    for k in ("particles", "steps", "dt_s", "wall_s", "ns_per_particle_step", "threads",
              "stop_reason", "f_max_kN_per_m", "t_max_s", "f_res_kN_per_m", "h_res_m",
              "energy_audit_error"):
        row["sim_" + k] = sim[k]
    row["D_m"] = f["D_m"]
    for k in ("f_p_kN_per_m", "t_p_s", "period_s", "f_res_kN_per_m", "h_res_m",
              "impulse_kNs_per_m", "t_bar_s"):
        row[k], row[k + "_se"], row[k + "_quality"] = f[k], f[k + "_se"], f[k + "_quality"]
    rows.append(row)
with open("summary.csv", "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print("summary.csv:", ", ".join(f"{r['preset']} {r['sim_wall_s']} s" for r in rows))
EOF

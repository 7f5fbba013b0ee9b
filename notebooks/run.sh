#!/usr/bin/env bash
# The notebooks, headless: build their inputs if missing (from the bundled
# paper-resolution records, into the build folder), execute every
# notebooks/NN_*.ipynb with a kernel backed by /usr/bin/python3, and write HTML
# and PNG figures. Fails if a notebook
# carries committed outputs or if any cell fails.
#
#   notebooks/run.sh [--build-dir DIR] [NOTEBOOK.ipynb...]   (default: build/, all)
#
# Outputs: DIR/notebooks/inputs/ (see make_inputs.sh), DIR/notebooks/html/*.html,
# DIR/notebooks/png/*.png, DIR/notebooks/timings.txt.
# Environment: NB_RECORDS, NB_RECORD_MEASURED, NB_MEASURED_SRC (make_inputs.sh);
# IMPACTFIT_NB_INPUTS (inputs folder, default DIR/notebooks/inputs);
# IMPACTFIT_NB_PAPER=1 also runs T01 at the paper preset (speed_error.sh) for the
# speed/error notebook, beside the record and the committed cache.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$here/../build"
selected=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    *.ipynb) selected+=("$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"); shift ;;
    *) echo "error: unknown argument $1 (use --build-dir DIR, NOTEBOOK.ipynb)" >&2; exit 2 ;;
  esac
done
[[ ${#selected[@]} -gt 0 ]] || selected=("$here"/[0-9][0-9]_*.ipynb)
build="$(cd "$build" && pwd)"
out="$build/notebooks"
py=/usr/bin/python3
for m in numpy h5py matplotlib nbconvert ipykernel; do
  "$py" -c "import $m" 2>/dev/null || {
    echo "error: $py cannot import $m; install the Debian packages python3-numpy" \
      "python3-h5py python3-matplotlib jupyter-nbconvert python3-ipykernel" >&2; exit 1; }
done
mkdir -p "$out/html" "$out/png" "$out/jupyter/kernels/impactfit-python3"
timings="$out/timings.txt"
: > "$timings"
now() { date +%s.%N; }
lap() { awk -v a="$1" -v b="$(now)" -v n="$2" 'BEGIN { printf "%-34s %7.1f s\n", n, b - a }' |
        tee -a "$timings"; }
t_all=$(now)

"$py" "$here/strip_outputs.py" --check "$here"/[0-9][0-9]_*.ipynb

t=$(now)
inputs="${IMPACTFIT_NB_INPUTS:-$out/inputs}"
"$here/make_inputs.sh" --build-dir "$build" --inputs "$inputs"
lap "$t" "inputs (make_inputs.sh)"
grep -v '^  start ' "$inputs/timings.txt" | tee -a "$timings" || true

# A kernel of our own, so that no user or pyenv kernelspec named python3 can
# take over: the notebooks run in /usr/bin/python3 (their first cell prints
# sys.executable and checks it).
cat > "$out/jupyter/kernels/impactfit-python3/kernel.json" <<EOF
{"argv": ["$py", "-m", "ipykernel_launcher", "-f", "{connection_file}"],
 "display_name": "ImpactFit (/usr/bin/python3)", "language": "python"}
EOF
export JUPYTER_PATH="$out/jupyter${JUPYTER_PATH:+:$JUPYTER_PATH}"
export IMPACTFIT_NB_INPUTS="$inputs"
export IMPACTFIT_NB_PNG="$out/png"
export IMPACTFIT_NB_BIN="$build/bin/impactfit"
export MPLBACKEND=Agg
export PYDEVD_DISABLE_FILE_VALIDATION=1

status=0
for nb in "${selected[@]}"; do
  t=$(now)
  if ! "$py" -m jupyter nbconvert --to html --execute \
      --ExecutePreprocessor.kernel_name=impactfit-python3 \
      --ExecutePreprocessor.timeout=600 --output-dir "$out/html" "$nb"; then
    echo "error: $(basename "$nb") failed (a cell raised; see the traceback above)" >&2
    status=1
  fi
  lap "$t" "$(basename "$nb")"
done
lap "$t_all" "total"
echo "HTML: $out/html   PNG: $out/png   timings: $timings"
exit $status

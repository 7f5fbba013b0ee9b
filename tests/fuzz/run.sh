#!/usr/bin/env bash
# Builds the CSV-reader fuzz target with clang++ (libFuzzer + ASan) in its own
# build folder and runs it for N seconds (default 30) from the seed corpus.
#   tests/fuzz/run.sh [SECONDS]        (BUILD_DIR=build-fuzz by default; FUZZ_SEED=1)
# New interesting inputs go to $BUILD_DIR/corpus (the seed corpus in the
# tree is not modified). A crash input is copied into tests/fuzz/regressions/
# (replayed by the measurement_csv_replay_test GoogleTest) and the script
# exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-30}"
build_dir="${BUILD_DIR:-build-fuzz}"
jobs="${JOBS:-2}"

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link,address" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address" \
  -DIMPACTFIT_BUILD_BENCH=OFF -DIMPACTFIT_WERROR=OFF >/dev/null
cmake --build "$build_dir" -j "$jobs" --target measurement_csv_fuzz >&2

work="$build_dir/corpus"
artifacts="$build_dir/artifacts/"
mkdir -p "$work" "$artifacts"
rm -f "$artifacts"crash-* "$artifacts"leak-* "$artifacts"timeout-* "$artifacts"oom-*
status=0
"$build_dir/tests/fuzz/measurement_csv_fuzz" -max_total_time="$seconds" -max_len=4096 \
  -seed="${FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts" -print_final_stats=1 \
  "$work" tests/fuzz/corpus || status=$?
found=0
for f in "$artifacts"crash-* "$artifacts"leak-* "$artifacts"timeout-* "$artifacts"oom-*; do
  [ -e "$f" ] || continue
  cp "$f" tests/fuzz/regressions/
  echo "fuzz: kept $(basename "$f") in tests/fuzz/regressions/ (add it to git)" >&2
  found=1
done
if [ "$found" -ne 0 ] || [ "$status" -ne 0 ]; then
  echo "fuzz: FAILED (exit $status)" >&2
  exit 1
fi
echo "fuzz: no crash in ${seconds} s" >&2

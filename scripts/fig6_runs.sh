#!/usr/bin/env bash
# The Fig. 6 trend subset at quick over several seeds (docs/campaign.md,
# "Fig. 6 trends"): the 12 cases of tests/apps/fig6_trends_slow_test.cc with
# seeds 1-3, and the L series (C66, C67, C23, C68) with seeds 4-5 as well.
#   OUT=fig6 scripts/fig6_runs.sh && scripts/fig6_table.py fig6
# Writes OUT/seedS/CASE.h5 and OUT/seedS/features.csv; a second call resumes.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
B="${IMPACTFIT:-$here/build/bin/impactfit}"
OUT="${OUT:-fig6}"
C="$here/data/campaigns/paper80.csv"
all=C21,C22,C23,C24,C19,C27,C31,C39,C55,C66,C67,C68
lseries=C66,C67,C23,C68
for s in 1 2 3 4 5; do
  cases=$all
  if [ "$s" -ge 4 ]; then cases=$lseries; fi
  "$B" campaign "$C" --preset quick --jobs 2 --threads 1 --seed "$s" --cases "$cases" \
    --resume -o "$OUT/seed$s" >/dev/null
  files=()
  for id in ${cases//,/ }; do files+=("$OUT/seed$s/$id.h5"); done
  "$B" extract "${files[@]}" -o "$OUT/seed$s/features.csv" >/dev/null
done

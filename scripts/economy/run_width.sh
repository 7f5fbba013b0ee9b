#!/bin/bash
# Quick-preset runs for the channel-width economy (docs/economy.md, "Scene economy" (c)):
# 1 thread per run, nice 10, CPU time from /usr/bin/time -v; JOBS runs at once (default 2).
# Usage: IMPACTFIT=build/bin/impactfit OUT=runs [PRESET=quick] [JOBS=2] scripts/economy/run_width.sh SPEC...
#   SPEC = width_factor:seed[:u0[:h0[:alpha0]]]   (defaults u0 8, h0 3, alpha0 60; n0 0.45, L 60)
# The study: W:S:U:3:A for W in 8 6 4, S in 1..4, (U, A) in (8, 60) (2, 60) (12, 90).
B=$(realpath ${IMPACTFIT:-build/bin/impactfit})
mkdir -p ${OUT:-runs} && cd ${OUT:-runs}
run_one() {
  IFS=: read w seed u0 h0 a0 <<< "$1"
  u0=${u0:-8}; h0=${h0:-3}; a0=${a0:-60}
  name=h${h0}_a${a0}_u${u0}_L60_w${w}_s${seed}
  [ -f $name.json ] && return
  nice -n 10 /usr/bin/time -v $B simulate --h0 $h0 --alpha0 $a0 --u0 $u0 --n0 0.45 --L 60 \
    --preset ${PRESET:-quick} --width-factor $w --threads 1 --seed $seed --quiet --json -o $name.h5 \
    > $name.json.tmp 2> $name.time && mv $name.json.tmp $name.json
  echo "$name $(grep 'User time' $name.time | awk '{print $4}') s user"
}
export -f run_one; export B PRESET
printf '%s\n' "$@" | xargs -P ${JOBS:-2} -I{} bash -c 'run_one {}'

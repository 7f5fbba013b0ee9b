#!/bin/bash
# Serial quick-preset runs for the scene-economy study (docs/economy.md, "Scene economy"):
# one DEM job at a time, 1 thread, nice 10, CPU time from /usr/bin/time -v.
# Usage: IMPACTFIT=build/bin/impactfit OUT=runs scripts/economy/run_length.sh SPEC...
#   SPEC = L:seed[:u0[:h0[:alpha0]]][:norest]   (defaults u0 8, h0 3, alpha0 60; n0 0.45)
# The study: 120:S 90:S 80:S 60:S 45:S (S = 1..4); 60:S:2 25:S:2; 60:S:4 33:S:4 (S = 1..3);
#            60:S:U:2 40:S:U:2 (U = 2, 8, 12); 60:S:8:3:60:norest (S = 1, 2).
B=$(realpath ${IMPACTFIT:-build/bin/impactfit})
mkdir -p ${OUT:-runs} && cd ${OUT:-runs}
for spec in "$@"; do   # spec = L:seed[:u0[:h0[:alpha0]]][:norest]
  IFS=: read L seed u0 h0 a0 extra <<< "$spec"
  u0=${u0:-8}; h0=${h0:-3}; a0=${a0:-60}
  name=h${h0}_a${a0}_u${u0}_L${L}_s${seed}${extra:+_$extra}
  [ -f $name.json ] && continue
  flag=""; [ "$extra" = norest ] && flag="--no-stop-at-rest"
  nice -n 10 /usr/bin/time -v $B simulate --h0 $h0 --alpha0 $a0 --u0 $u0 --n0 0.45 --L $L --preset quick \
    --threads 1 --seed $seed $flag --quiet --json -o $name.h5 > $name.json.tmp 2> $name.time && mv $name.json.tmp $name.json
  echo "$name $(grep 'User time' $name.time | awk '{print $4}') s user"
done

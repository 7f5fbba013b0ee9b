#!/usr/bin/env bash
# bench/lammps/run.sh: ns per particle-step of LAMMPS's gran/hooke/history
# against the DEM engine on the dem_bench scene. Installs nothing.
#
#   bench/lammps/run.sh            # after: cmake --build build --target dem_bench
#
# 1. dem_bench --write-lammps writes the initial packing (~30,000 grains) and
#    the scene's parameters under the constant stiffness rule;
# 2. LAMMPS runs bench/lammps/impact.in from t = 0 for each step count, on
#    1 MPI rank and, where the build has MPI, on 2 (OpenMP threads with
#    -sf omp where the build has the OPENMP package), REPEATS times each;
#    ns per particle-step = loop time / (atoms x steps);
# 3. dem_bench times the engine under --stiffness-rule constant on 1 and 2
#    threads for the same steps, REPEATS times;
# 4. both codes trace the obstacle force, the kinetic energy and the contacts
#    per grain every TRACE steps for TRACE_STEPS steps (agreement check).
# Prints Markdown tables (best of the repeats: the fastest run is the one
# least disturbed by other work on the machine). Every run goes under
# nice -n 19 unless NICE=0 (for an idle machine). Logs go to OUT.
#
# Environment: BUILD (default build), OUT (default BUILD/lammps-bench),
# STEPS (default "500 1000"), REPEATS (2), TRACE (50), TRACE_STEPS (500),
# LMP (LAMMPS binary; default: lmp, lmp_serial or lmp_stable on PATH),
# LENGTH (block length, default dem_bench's 28 m), NICE (0: run at normal priority).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${BUILD:-$root/build}
out=${OUT:-$build/lammps-bench}
steps_list=${STEPS:-"500 1000"}
repeats=${REPEATS:-2}
trace=${TRACE:-50}
trace_steps=${TRACE_STEPS:-500}
bench=$build/bin/dem_bench
nice_=(nice -n 19)
[ "${NICE:-1}" = 0 ] && nice_=(env)
length_args=()
[ -n "${LENGTH:-}" ] && length_args=(--length "$LENGTH")

lmp=${LMP:-$(command -v lmp || command -v lmp_serial || command -v lmp_stable || true)}
if [ -z "$lmp" ] || ! command -v "$lmp" > /dev/null; then
  echo "error: LAMMPS not found (lmp, lmp_serial or lmp_stable): apt-get install lammps" >&2
  exit 1
fi
if [ ! -x "$bench" ]; then
  echo "error: $bench not built: cmake --build $build --target dem_bench" >&2
  exit 1
fi
mkdir -p "$out"

# What the LAMMPS build offers for a second core.
"$lmp" -h > "$out/lmp-help.txt" 2>&1 || true
version=$(grep -m1 -o 'Simulator - .*' "$out/lmp-help.txt" | sed 's/Simulator - //')
packages=$(sed -n '/^Installed packages:/,/^List of individual/p' "$out/lmp-help.txt" | tr -s ' \n' ' ')
mpi=""
if grep -q '^MPI v' "$out/lmp-help.txt" && command -v mpirun > /dev/null; then
  mpi=$(grep -m1 '^MPI v' "$out/lmp-help.txt")
fi
omp=no
case " $packages " in *" OPENMP "*) omp=yes ;; esac
# Open MPI refuses root unless told.
mpirun_=(mpirun -np 2)
if [ "$(id -u)" = 0 ]; then mpirun_+=(--allow-run-as-root); fi
echo "LAMMPS: $lmp ($version); MPI: ${mpi:-none}; OPENMP package: $omp"
echo "installed packages:$packages" | sed 's/ List of individual.*//'

load0=$(cut -d' ' -f1-3 /proc/loadavg)

# 1. The scene.
"${nice_[@]}" "$bench" "${length_args[@]}" --skin 0.03 --write-lammps "$out/scene.data" \
  | tee "$out/write.txt" | grep '^lammps:'
atoms=$(sed -n '3p' "$out/scene.data" | awk '{print $1}')

# Loop time, ranks, steps, atoms, CPU %, breakdown, neighbours, builds of a log.
lmp_summary() {  # log -> "loop procs steps atoms cpu% pair% neigh% comm% modify% output% other% neighs builds pairs_per_grain"
  awk '
    /^Loop time of/ { loop = $4; procs = $6; steps = $9; atoms = $12 }
    /% CPU use with/ { cpu = $1; sub("%", "", cpu) }
    /^Pair +\|/ { pair = $NF } /^Neigh +\|/ { neigh = $NF } /^Comm +\|/ { comm = $NF }
    /^Modify +\|/ { modify = $NF } /^Output +\|/ { output = $NF } /^Other +\|/ { other = $NF }
    /^Ave neighs\/atom/ { neighs = $NF } /^Neighbor list builds/ { builds = $NF }
    NF == 4 && $1 ~ /^[0-9]+$/ && $2 ~ /^[-0-9.e+]+$/ && $3 ~ /^[-0-9.e+]+$/ && $4 ~ /^[-0-9.e+]+$/ { ppg = $4 }
    END { print loop, procs, steps, atoms, cpu, pair, neigh, comm, modify, output, other, neighs, builds, ppg }
  ' "$1"
}

run_lmp() {  # label steps [extra lmp args] -> log path
  local label=$1 steps=$2
  shift 2
  local log="$out/lmp-$label-s$steps.log"
  "$@" -in "$here/impact.in" -var data "$out/scene.data" -var steps "$steps" -var trace 0 \
    -log "$log" -screen none -nocite < /dev/null
  echo "$log"
}

# 2. LAMMPS timings.
configs=("np1")
[ -n "$mpi" ] && configs+=("np2")
[ "$omp" = yes ] && configs+=("omp2")
declare -A best_log
for steps in $steps_list; do
  for cfg in "${configs[@]}"; do
    best=""
    for r in $(seq 1 "$repeats"); do
      case $cfg in
        np1) log=$(run_lmp "$cfg-r$r" "$steps" env OMP_NUM_THREADS=1 "${nice_[@]}" "$lmp") ;;
        np2) log=$(run_lmp "$cfg-r$r" "$steps" env OMP_NUM_THREADS=1 "${nice_[@]}" "${mpirun_[@]}" "$lmp") ;;
        omp2) log=$(run_lmp "$cfg-r$r" "$steps" env OMP_NUM_THREADS=2 "${nice_[@]}" "$lmp" -sf omp -pk omp 2) ;;
      esac
      loop=$(lmp_summary "$log" | awk '{print $1}')
      echo "LAMMPS $cfg, $steps steps, run $r: loop time $loop s" >&2
      if [ -z "$best" ] || awk -v a="$loop" -v b="$(lmp_summary "$best" | awk '{print $1}')" 'BEGIN { exit !(a < b) }'; then
        best=$log
      fi
    done
    best_log[$cfg-$steps]=$best
  done
done

# 3. The engine, constant rule, same steps.
declare -A ours
for steps in $steps_list; do
  best_txt=""
  for r in $(seq 1 "$repeats"); do
    txt="$out/dem_bench-constant-s$steps-r$r.txt"
    OMP_WAIT_POLICY=passive "${nice_[@]}" "$bench" "${length_args[@]}" --steps "$steps" --late 0 --threads 1,2 --skin 0.03 \
      --stiffness-rule constant > "$txt"
    echo "dem_bench constant, $steps steps, run $r: $(grep '^| impact (t = ' "$txt" | awk -F'|' '{printf "%s thread(s) %s ns;", $3, $7}')" >&2
    # Keep, per thread count, the faster run's row.
    for threads in 1 2; do
      row=$(awk -F'|' -v t="$threads" '/^\| impact \(t = / && $3 + 0 == t' "$txt")
      [ -n "$row" ] || continue
      key=$threads-$steps
      if [ -z "${ours[$key]:-}" ] || awk -v a="$(echo "$row" | awk -F'|' '{print $7}')" \
        -v b="$(echo "${ours[$key]}" | awk -F'|' '{print $7}')" 'BEGIN { exit !(a < b) }'; then
        ours[$key]=$row
      fi
    done
  done
done

echo
echo "## ns per particle-step, same scene, same steps from t = 0 (best of $repeats)"
echo
echo "load average before: $load0"
echo
echo "| engine | ranks x threads | steps | atoms | ns/particle-step (wall) | CPU use per rank or thread | neighbour pairs/grain | list builds |"
echo "|---|---|---|---|---|---|---|---|"
for steps in $steps_list; do
  for cfg in "${configs[@]}"; do
    read -r loop procs st at cpu _ _ _ _ _ _ neighs builds ppg <<< "$(lmp_summary "${best_log[$cfg-$steps]}")"
    case $cfg in np1) rt="1 x 1" ;; np2) rt="2 x 1 (MPI)" ;; omp2) rt="1 x 2 (OpenMP)" ;; esac
    ns=$(awk -v l="$loop" -v a="$at" -v s="$st" 'BEGIN { printf "%.1f", l / (a * s) * 1e9 }')
    # neighbour pairs/grain: LAMMPS's half list (pairs within r_i + r_j + skin) per atom.
    echo "| LAMMPS gran/hooke/history | $rt | $st | $at | $ns | $cpu % | $neighs | $builds |"
  done
  for threads in 1 2; do
    row=${ours[$threads-$steps]:-}
    [ -n "$row" ] || continue
    echo "$row" | awk -F'|' -v at="$atoms" '{
      wall = $5 + 0; cpu = $6 + 0
      printf "| ImpactFit dem (constant rule) | 1 x %d | %d | %d | %.1f | %.0f %% | %.2f | %d |\n",
        $3, $4, at, $7, 100 * cpu / (wall * $3), $11, $13 }'
  done
done

echo
echo "## LAMMPS time breakdown, best runs: % of loop time (ns per particle-step)"
echo
echo "| run | steps | Pair | Neigh | Comm | Modify (walls, gravity, nve) | Output | Other |"
echo "|---|---|---|---|---|---|---|---|"
for steps in $steps_list; do
  for cfg in "${configs[@]}"; do
    lmp_summary "${best_log[$cfg-$steps]}" | awk -v cfg="$cfg" '{
      ns = $1 / ($4 * $3) * 1e9
      printf "| %s | %d", cfg, $3
      for (k = 6; k <= 11; ++k) printf " | %.1f %% (%.1f)", $k, $k * ns / 100
      printf " |\n" }'
  done
done

# 4. Agreement: obstacle force, kinetic energy, contacts per grain.
"${nice_[@]}" "$lmp" -in "$here/impact.in" -var data "$out/scene.data" -var steps "$trace_steps" \
  -var trace "$trace" -log "$out/lmp-trace.log" -screen none -nocite < /dev/null
"${nice_[@]}" "$bench" "${length_args[@]}" --steps "$trace_steps" --skin 0.03 --stiffness-rule constant \
  --trace "$trace" > "$out/dem_bench-trace.txt"
awk '/^Step /{on = 1; next} /^Loop time/{on = 0} on && NF == 6 {print}' "$out/lmp-trace.log" \
  > "$out/lmp-trace.txt"
grep '^trace [0-9]' "$out/dem_bench-trace.txt" | cut -d' ' -f2- > "$out/ours-trace.txt"
echo
echo "## Agreement, first $trace_steps steps (ours: --stiffness-rule constant, 1 thread)"
echo
echo "| step | t (ms) | obstacle Fx ours (kN) | LAMMPS (kN) | rel. diff | kinetic ours (kJ) | LAMMPS (kJ) | rel. diff | contacts/grain ours | LAMMPS |"
echo "|---|---|---|---|---|---|---|---|---|---|"
awk 'NR == FNR { f[$1] = $3; ke[$1] = $5; c[$1] = $6; next }
     ($1 in f) {
       df = (f[$1] != 0) ? sprintf("%+.1e", ($3 - f[$1]) / f[$1]) : "-"
       dk = sprintf("%+.1e", ($5 - ke[$1]) / ke[$1])
       printf "| %d | %.3f | %.2f | %.2f | %s | %.3f | %.3f | %s | %.3f | %.3f |\n",
         $1, 1e3 * $2, f[$1] / 1e3, $3 / 1e3, df, ke[$1] / 1e3, $5 / 1e3, dk, c[$1], $6 }' \
  "$out/ours-trace.txt" "$out/lmp-trace.txt"
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "(rel. diff: (LAMMPS - ours) / ours. contacts/grain: grain-grain pairs once plus grain-wall"
echo "contacts, per grain; LAMMPS (compute contact/atom, fix wall/gran contacts) also counts grains"
echo "that touch at exactly zero overlap, such as packed grains resting exactly on a wall, which"
echo "carry no force; the engine counts overlap > 0 only. Logs in $out.)"

#!/usr/bin/env bash
# DEM throughput: granseg's engine against Debian's LAMMPS on the same settled scene.
# The paper cell (R = 1.5, M_L/M_S = 1, ~3830 grains + wall spheres) at k_n/(P d) = 1e4 and
# dt = t_c/50 (paper_cell_k1e4.json): granseg settles it and shears it for PRESHEAR d_S (the
# steady shear flow, not the settled bed or the transient after it), exports that state as a
# LAMMPS deck, times shearing chunks at 1 and 2 OpenMP threads; then lmp runs that deck on 1
# and 2 MPI ranks. Every sphere counts, walls included, in both. Prints medians and the ratios.
# The 1-worker runs of both codes are pinned to the same core (PIN_CPU): the two cores of the
# machines here can differ by 25 % in speed (a busy neighbour on the host), and an unpinned
# run lands on either.
#
#   bench/dem/throughput.sh [BUILD_DIR]        (default BUILD_DIR: <repo>/build)
#   env: STEPS (per chunk, default 2000), REPEATS (default 5), LMP_STEPS (default 4000),
#        PRESHEAR (default 10), PIN_CPU (default 1; empty: no pinning)
source "$(dirname "${BASH_SOURCE[0]}")/bench_paths.sh"  # strict mode; here, root, build
steps="${STEPS:-2000}"
repeats="${REPEATS:-5}"
lmp_steps="${LMP_STEPS:-4000}"
preshear="${PRESHEAR:-10}"
pin_cpu="${PIN_CPU-1}"
pin=()
if [[ -n "$pin_cpu" ]] && command -v taskset > /dev/null; then pin=(taskset -c "$pin_cpu"); fi
case_file="$here/paper_cell_k1e4.json"

cmake --build "$build" --target bench_dem > /dev/null
work="$(mktemp -d /tmp/granseg_dem_bench.XXXXXX)"
trap 'rm -rf "$work"' EXIT

median() { /usr/bin/python3 -c 'import sys, statistics; print("%.3f" % statistics.median(float(v) for v in sys.argv[1:]))' "$@"; }

declare -A granseg_rate
for threads in 1 2; do
  export_args=()
  pinned=()
  [[ $threads == 1 ]] && export_args=(--export "$work/lammps") && pinned=("${pin[@]}")
  echo "== granseg, OMP_NUM_THREADS=$threads ${pinned[*]}"
  OMP_NUM_THREADS=$threads "${pinned[@]}" "$build/bench/bench_dem" "$case_file" --steps "$steps" \
    --repeats "$repeats" --preshear "$preshear" --state "$work/presheared.h5" "${export_args[@]}" \
    | tee "$work/granseg_$threads.txt"
  granseg_rate[$threads]="$(awk '/^RESULT/ {print $NF}' "$work/granseg_$threads.txt")"
done

declare -A lammps_rate
if command -v lmp > /dev/null; then
  for ranks in 1 2; do
    rates=()
    for ((r = 0; r < repeats; r++)); do
      pinned=()
      binding=()
      # one pinned rank: Open MPI must not re-bind it to core 0
      [[ $ranks == 1 && ${#pin[@]} -gt 0 ]] && pinned=("${pin[@]}") && binding=(--bind-to none)
      (cd "$work/lammps" && OMP_NUM_THREADS=1 "${pinned[@]}" mpirun --allow-run-as-root "${binding[@]}" -np "$ranks" lmp -in in.granseg \
        -var steps "$lmp_steps" -var thermo_every "$lmp_steps" -log none -screen "screen_$ranks.txt" > /dev/null)
      # "Loop time of T on P procs for N steps with A atoms"
      rate="$(awk '/^Loop time of/ {printf "%.4f", $12 * $9 / $4 * 1e-6}' "$work/lammps/screen_$ranks.txt")"
      echo "lmp, $ranks rank(s), run $r: $rate M particle-steps/s"
      rates+=("$rate")
    done
    lammps_rate[$ranks]="$(median "${rates[@]}")"
  done
else
  echo "lmp not found (apt-get install lammps): LAMMPS side skipped"
  lammps_rate[1]=nan
  lammps_rate[2]=nan
fi

echo
echo "Throughput in M particle-steps/s (medians of $repeats; walls included)"
printf "%-22s %10s %10s\n" "" "1 worker" "2 workers"
printf "%-22s %10s %10s\n" "granseg (OpenMP)" "${granseg_rate[1]}" "${granseg_rate[2]}"
printf "%-22s %10s %10s\n" "LAMMPS (MPI ranks)" "${lammps_rate[1]}" "${lammps_rate[2]}"
/usr/bin/python3 - "${granseg_rate[1]}" "${granseg_rate[2]}" "${lammps_rate[1]}" "${lammps_rate[2]}" <<'PY'
import math, sys
g1, g2, l1, l2 = (float(v) for v in sys.argv[1:])
if not math.isnan(l1):
    print("ratio granseg/LAMMPS: 1 worker %.2f (target >= 1.5), 2 workers %.2f" % (g1 / l1, g2 / l2))
print("granseg at 2 threads: %.1f M (target >= 25 M)" % g2)
# The 25 M target was set when LAMMPS ran this scene at 7.9 M on 1 rank on this machine, i.e.
# 25 / 7.9 = 3.16 times the 1-rank anchor. The host's speed drifts by tens of per cent between
# runs, so the same target is also printed against the anchor measured in this run.
if not math.isnan(l1):
    print("granseg at 2 threads / LAMMPS 1 rank: %.2f (the 25 M target is 3.16 at the issue's 7.9 M anchor)" % (g2 / l1))
PY

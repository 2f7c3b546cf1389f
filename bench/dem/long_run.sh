#!/usr/bin/env bash
# Long-run reliability (issue 15, section 5): a DEM case run to its full length at several
# thread counts, one after the other. Each run must end normally (exit 0, /run/complete = 1);
# the script prints per run the wall time, the run's largest overlap (of the smaller diameter),
# the step it was seen at, and how many steps were above the warning level.
# Default case: the shallow bed (cases/steady/shallow_h8_R1.5_M1_mixed.json, 3000 d), which
# before the overlap watch stopped at t = 539 on 2 threads on a 5.004 % overlap.
#
#   bench/dem/long_run.sh [BUILD_DIR] [CASE] [THREADS...]   (defaults: <repo>/build, the shallow bed, 1 2 3)
#   env: OUT (folder for outputs and logs, default /tmp/granseg_long_run), LENGTH (shear
#        displacement, overrides the case's run length)
# Takes a few minutes per run; run it in the background with its output in a file.
source "$(dirname "${BASH_SOURCE[0]}")/bench_paths.sh"  # strict mode; here, root, build
case_file="${2:-$root/cases/steady/shallow_h8_R1.5_M1_mixed.json}"
shift $(( $# > 2 ? 2 : $# )) || true
threads=("$@")
[[ ${#threads[@]} -gt 0 ]] || threads=(1 2 3)
out="${OUT:-/tmp/granseg_long_run}"
mkdir -p "$out"
granseg="$build/granseg"
[[ -x "$granseg" ]] || { echo "long_run.sh: no granseg at $granseg (build it first)" >&2; exit 2; }
run_case="$case_file"
if [[ -n "${LENGTH:-}" ]]; then
  run_case="$out/case_length.json"
  /usr/bin/python3 - "$case_file" "$run_case" "$LENGTH" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
doc["dem"]["run"] = {"shear_displacement": float(sys.argv[3])}
json.dump(doc, open(sys.argv[2], "w"), indent=1)
PY
fi
echo "case $case_file${LENGTH:+ (run length $LENGTH d)}, commit $(git -C "$root" rev-parse --short HEAD), $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-8s %-6s %-10s %-12s %-10s %-14s %s\n' threads exit wall_s max_overlap at_step warning_steps complete
for n in "${threads[@]}"; do
  target="$out/long_t$n.h5"
  start=$(date +%s.%N)
  set +e
  "$granseg" dem "$run_case" -o "$target" --threads "$n" > "$out/long_t$n.log" 2>&1
  code=$?
  set -e
  wall=$(echo "$(date +%s.%N) - $start" | bc)
  if [[ -f "$target" ]]; then
    read -r largest at warn complete < <(/usr/bin/python3 - "$target" <<'PY'
import h5py, sys
f = h5py.File(sys.argv[1], "r")
r = f["run"]
print(f'{100 * r["overlap/max"][()]:.4f}% {r["overlap/max_step"][()]} {r["overlap/warning_steps"][()]} {r["complete"][()]}')
PY
)
  else
    largest=- at=- warn=- complete=0
  fi
  printf '%-8s %-6s %-10.1f %-12s %-10s %-14s %s\n' "$n" "$code" "$wall" "$largest" "$at" "$warn" "$complete"
  [[ $code -eq 0 ]] || tail -3 "$out/long_t$n.log"
done

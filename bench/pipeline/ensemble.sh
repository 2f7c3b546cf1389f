#!/usr/bin/env bash
# Ensemble accuracy of the calibration (issue 4): N DEM realisations of one case (seeds differ),
# the closure fitted on their mean, and the held-out scores of every candidate law on the mean
# and on each realisation (with its own closure and with the ensemble's).
#
#   bench/pipeline/ensemble.sh CASE.json "SEED SEED ..." OUT_DIR [BUILD_DIR]
# Environment:
#   THREADS=2   DEM threads
#   DX=         shear displacement override (dem/run/shear_displacement, in d_S); empty = as in the case
#   REUSE=1     keep OUT_DIR/seedN.h5 files that exist (same case and seed) instead of running them again
# Writes OUT_DIR/seedN.{json,h5,log}, ensemble.json, ensemble_compare.{h5,txt}, and per seed
# closure_N.json, compare_own_N.txt and compare_ensemble_N.txt; prints the ensemble table.
set -euo pipefail
[[ $# -ge 3 ]] || { echo "usage: ensemble.sh CASE.json \"SEED ...\" OUT_DIR [BUILD_DIR]" >&2; exit 2; }
root="$(cd "$(dirname "$0")/../.." && pwd)"
case_file="$1"
read -r -a seeds <<<"$2"
out="$3"
bin="${4:-$root/build}/granseg"
threads="${THREADS:-2}"
py=/usr/bin/python3
[[ -x "$bin" ]] || { echo "ensemble.sh: no granseg executable at $bin (build it first)" >&2; exit 2; }
[[ -f "$case_file" ]] || { echo "ensemble.sh: no case file $case_file" >&2; exit 2; }
[[ ${#seeds[@]} -ge 1 ]] || { echo "ensemble.sh: no seeds given" >&2; exit 2; }
mkdir -p "$out"

files=()
for seed in "${seeds[@]}"; do
  [[ "$seed" =~ ^[0-9]+$ ]] || { echo "ensemble.sh: seed '$seed' is not a non-negative integer" >&2; exit 2; }
  SEED="$seed" DX="${DX:-}" "$py" - "$case_file" "$out/seed$seed.json" <<'PY'
import json, os, sys
case = json.load(open(sys.argv[1]))
case["seed"] = int(os.environ["SEED"])
if os.environ["DX"]:
    case["dem"].setdefault("run", {})["shear_displacement"] = float(os.environ["DX"])
json.dump(case, open(sys.argv[2], "w"), indent=2)
PY
  if [[ "${REUSE:-}" == 1 && -f "$out/seed$seed.h5" ]]; then
    echo "== seed $seed: reusing $out/seed$seed.h5"
  else
    t0=$(date +%s)
    "$bin" dem "$out/seed$seed.json" -o "$out/seed$seed.h5" --threads "$threads" 2> "$out/seed$seed.log"
    echo "== seed $seed: DEM $(( $(date +%s) - t0 )) s"
  fi
  files+=("$out/seed$seed.h5")
done

# The first realisation's case (with its seed) carries the report settings every step uses.
ref_case="$out/seed${seeds[0]}.json"
"$bin" calibrate "${files[@]}" -o "$out/ensemble.json"
"$bin" compare "$ref_case" "$out/ensemble.json" "${files[@]}" -o "$out/ensemble_compare.h5" \
  | tee "$out/ensemble_compare.txt"
if [[ ${#files[@]} -gt 1 ]]; then
  for seed in "${seeds[@]}"; do
    "$bin" calibrate "$out/seed$seed.h5" -o "$out/closure_$seed.json" > /dev/null
    "$bin" compare "$ref_case" "$out/closure_$seed.json" "$out/seed$seed.h5" -o "$out/compare_own_$seed.h5" \
      > "$out/compare_own_$seed.txt"
    "$bin" compare "$ref_case" "$out/ensemble.json" "$out/seed$seed.h5" -o "$out/compare_ensemble_$seed.h5" \
      > "$out/compare_ensemble_$seed.txt"
  done
  echo "== per realisation, preferred law: skill / dSI error with its own closure | with the ensemble's"
  for seed in "${seeds[@]}"; do
    "$py" - "$seed" "$out/compare_own_$seed" "$out/compare_ensemble_$seed" <<'PY'
import re, sys
import h5py
def score(stem):
    law = next(l.split()[0] for l in open(stem + ".txt") if re.match(r"^[a-z_]+ \*", l))
    with h5py.File(stem + ".h5") as f:
        s = f["comparison/candidates/" + law + "/scores"]
        return "%s %.3f / %.3f" % (law, s["skill"][()], s["dSI_relative_error"][()])
print("seed %s: %s | %s" % (sys.argv[1], score(sys.argv[2]), score(sys.argv[3])))
PY
  done
fi

#!/usr/bin/env bash
# Accuracy benchmark of `granseg run` (issue 4): the default case and one mixture of cases/paper/.
# For each it prints the fitted parameters with errors, and per candidate law the C_L(z) RMS, the
# skill against persistence and the error of the SI change on the held-out window (goals: skill
# >= 0.7, SI change within 25 %), and the wall time of every stage.
#
#   bench/pipeline/accuracy.sh [BUILD_DIR]          (default BUILD_DIR: build)
# Environment:
#   THREADS=2                 DEM threads
#   PAPER_CASE=cases/paper/R1.5_M1.json   the mixture
#   PAPER_DX=200              shortened run length of the paper mixture (shear displacement in d_S;
#                             the paper runs 2.5e5 d, far beyond a 30-minute budget); empty = as in the case
#   PAPER_STIFFNESS=1e4       k_n/(P d) override for the paper mixture (the issue's DEM benchmark
#                             value); empty = as in the case
#   PAPER_START=              start pattern override for the paper mixture (mixed, inverse, normal):
#                             the paper's inverse start barely moves in a few hundred d, a mixed
#                             start re-sorts the shear band; empty = as in the case
#   DEFAULT_DX=               shortened run length of cases/default.json (empty = as in the case)
#   OUT=out/bench_pipeline    where the report folders go
#   SKIP_DEFAULT=             1: run only the paper mixture (e.g. when the default case has a report already)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
bin="$build/granseg"
threads="${THREADS:-2}"
out="${OUT:-$root/out/bench_pipeline}"
py=/usr/bin/python3
[[ -x "$bin" ]] || { echo "accuracy.sh: no granseg executable at $bin (build it first)" >&2; exit 2; }
mkdir -p "$out"

run_case() {  # name case_file
  local name="$1" case_file="$2" t0 t1
  t0=$(date +%s.%N)
  "$bin" run "$case_file" -o "$out/$name" --threads "$threads"
  t1=$(date +%s.%N)
  echo "== $name: granseg run wall time $("$py" -c "print(f'{$t1 - $t0:.1f}')") s"
}

override() {  # source target dx stiffness [start]: the case with dem/run, stiffness, start replaced
  DX="$3" STIFFNESS="$4" START="${5-}" "$py" - "$1" "$2" <<'PY'
import json, os, sys
case = json.load(open(sys.argv[1]))
dx, k, start = os.environ.get("DX", ""), os.environ.get("STIFFNESS", ""), os.environ.get("START", "")
if start:
    case["dem"]["mixture"]["start"] = start
# The calibration needs many profile records through a shortened run (the paper cases write one
# every 250 time units, for runs of 2.5e5 d).
profiles = case["dem"].setdefault("output", {}).setdefault("profiles", {"fields": "all"})
profiles["interval"] = min(float(profiles.get("interval", 2.5)), 2.5)
# The diffusion fit may use only displacement sums written within the fit window (the first half),
# and its lags must fit in it: the paper cases write sums every 2500 time units, sampled every 5.
disp = case["dem"]["output"].setdefault("displacements", {})
disp["interval"] = min(float(disp.get("interval", 25.0)), 25.0)
disp["sample_interval"] = min(float(disp.get("sample_interval", 0.5)), 0.5)
if dx:
    case["dem"]["run"] = {"shear_displacement": float(dx)}
if k:
    case["dem"].setdefault("contact", {})["stiffness"] = float(k)
json.dump(case, open(sys.argv[2], "w"), indent=2)
print(f"{sys.argv[1]}: run {case['dem'].get('run')}, stiffness {case['dem'].get('contact', {}).get('stiffness', 'default')}, "
      f"start {case['dem']['mixture'].get('start', 'default')}")
PY
}

if [[ -z "${SKIP_DEFAULT-}" ]]; then
  override "$root/cases/default.json" "$out/default_case.json" "${DEFAULT_DX-}" ""
  run_case default "$out/default_case.json"
fi

paper="${PAPER_CASE:-$root/cases/paper/R1.5_M1.json}"
[[ -f "$paper" ]] || paper=""
if [[ -n "$paper" ]]; then
  shortened="$out/paper_case.json"
  override "$paper" "$shortened" "${PAPER_DX-200}" "${PAPER_STIFFNESS-1e4}" "${PAPER_START-}"
  run_case paper "$shortened"
else
  echo "accuracy.sh: no case in cases/paper/; only the default case was run" >&2
fi

echo
[[ -d "$out/default" ]] && "$py" "$root/bench/pipeline/summarize.py" "$out/default" default
[[ -d "$out/paper" ]] && "$py" "$root/bench/pipeline/summarize.py" "$out/paper" "paper ($(basename "$paper"))"
exit 0

#!/usr/bin/python3
"""Prints the accuracy numbers of one `granseg run` report folder (its summary.json): fitted
parameters with errors, and per candidate law the C_L(z) RMS, the held-out skill against
persistence and the error of the SI change, plus the stage wall times.

Usage: /usr/bin/python3 bench/pipeline/summarize.py REPORT_DIR [LABEL]
"""
import json
import math
import os
import sys


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v:.{digits}g}"


def main(argv):
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    folder = argv[0]
    label = argv[1] if len(argv) > 1 else os.path.basename(os.path.normpath(folder))
    path = os.path.join(folder, "summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, json.JSONDecodeError) as err:
        print(f"summarize: {path}: {err}", file=sys.stderr)
        return 2
    bed = s["bed"]
    print(f"== {label}: bed H = {fmt(bed['H'])} d_S, {bed['records']} DEM records, t = {fmt(bed['t_start'])}..{fmt(bed['t_end'])},"
          f" fit window t <= {fmt(s['fit_end_time'])} ({s['fit_records']} records), preferred law: {s['preferred']}")
    d = s["diffusion"]
    print(f"   diffusion: {d['law']} coefficient {fmt(d['coefficient'])}{' (published default: MSD fit not identifiable)' if d['from_default'] else ' (MSD fit)'}")
    v = s["kinematics"]["velocity"]["parameters"]
    print("   v_x fit: " + ", ".join(f"{k} = {fmt(p['value'])} +- {fmt(p['standard_error'])} {p['unit']}" for k, p in v.items()))
    t = s["kinematics"]["temperature_law"]["parameters"]
    print("   T = a gdot^n: " + ", ".join(f"{k} = {fmt(p['value'])} +- {fmt(p['standard_error'])}" for k, p in t.items()))
    print(f"   {'law':24s} {'parameters (inverse fit)':44s} {'RMS last':>9s} {'held RMS':>9s} {'persist':>9s} {'skill':>7s} {'dSI DEM':>9s} {'dSI mod':>9s} {'dSI err':>8s} peak")
    for name, law in s["laws"].items():
        params = ", ".join(f"{k}={fmt(p['value'], 3)}+-{fmt(p['standard_error'], 2)}" for k, p in law["fit"]["parameters"].items())
        goal = "ok" if (law["skill"] >= 0.7 and law["dSI_relative_error"] <= 0.25) else "--"
        print(f"   {name:24s} {params:44s} {fmt(law['rms_last']):>9s} {fmt(law['heldout_rms']):>9s} {fmt(law['persistence_rms']):>9s}"
              f" {fmt(law['skill'], 3):>7s} {fmt(law['dSI_dem']):>9s} {fmt(law['dSI_model']):>9s} {fmt(law['dSI_relative_error'], 3):>8s}"
              f" {'yes' if law['bottom_peak'] else 'no':4s} goals:{goal}")
    print(f"   DEM bottom peak: {'yes' if s['dem_bottom_peak'] else 'no'}")
    if "skill_ceiling" in s:
        print(f"   noise floor (per-cell straight lines through the held-out DEM records): RMS {fmt(s['heldout_noise_floor_rms'])},"
              f" skill ceiling {fmt(s['skill_ceiling'], 3)}")
    first = next(iter(s["laws"].values()), {})
    if "dSI_dem_endpoints" in first:
        print(f"   dSI from least-squares lines through SI(t); DEM last-minus-first snapshot: {fmt(first['dSI_dem_endpoints'])}")
    print("   stage wall times [s]: " + ", ".join(f"{k} {fmt(v, 3)}" for k, v in s["stage_seconds"].items()))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

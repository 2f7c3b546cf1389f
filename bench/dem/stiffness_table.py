#!/usr/bin/python3
"""What the stiffness reduction changes: kinematic depth profiles (v_x/U, phi, T) of the same
cell at several k_n/(P d), averaged over a short shearing window after settling.

    /usr/bin/python3 bench/dem/stiffness_table.py --granseg build/granseg \
        [--stiffness 1e3 1e4 1e5] [--window 10 40] [--threads 2] [--out bench/dem/stiffness_table.md]

Each stiffness runs `granseg dem` on the same scene (the default case's cell, mixed start, same
seed and dt/t_c) for a shear displacement of each `--window` d (one table per window, each run
starting from the settled bed); the profiles of the second half of the window are averaged.
Each table lists them at a few heights above the bottom lattice, with the exponential decay
length of v_x fitted in the shear band, the settle time and the wall time of each run.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

HEIGHTS = [1, 2, 4, 6, 8, 10, 14, 18]


def case_for(stiffness, window, base):
    case = json.loads(json.dumps(base))
    case["name"] = "stiffness_%g" % stiffness
    dem = case["dem"]
    dem["contact"]["stiffness"] = stiffness
    dem["run"] = {"shear_displacement": window}
    dem["output"] = {
        "profiles": {"interval": window / dem["walls"]["velocity"] / 40.0, "fields": "vx,phi,T"},
        "width_profiles": {"interval": 0},
        "snapshots": {"interval": 0},
        "displacements": {"sample_interval": 0, "interval": 0},
        "checkpoint": {"interval": 0},
    }
    return case


def run_case(granseg, case, folder, threads):
    path = os.path.join(folder, case["name"] + ".json")
    with open(path, "w") as f:
        json.dump(case, f, indent=1)
    out = os.path.join(folder, case["name"] + ".h5")
    start = time.time()
    subprocess.run([granseg, "dem", path, "-o", out, "--threads", str(threads)], check=True,
                   stdout=subprocess.DEVNULL)
    return out, time.time() - start


def settle_time(path):
    with h5py.File(path, "r") as f:
        return float(f["/run/settle/time"][()])


def window_average(path):
    with h5py.File(path, "r") as f:
        z = f["/observables/profiles/z"][...]
        t = f["/observables/profiles/vx/time"][...]
        keep = t >= 0.5 * t[-1]
        fields = {name: f["/observables/profiles/%s/value" % name][...][keep].mean(axis=0)
                  for name in ("vx", "phi", "T")}
    return z, fields


def decay_length(z, vx, lo=2.0, hi=10.0):
    mask = (z >= lo) & (z <= hi) & (vx > 0)
    if mask.sum() < 3:
        return float("nan")
    slope = np.polyfit(z[mask], np.log(vx[mask]), 1)[0]
    return -1.0 / slope if slope < 0 else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--granseg", required=True)
    parser.add_argument("--case", default=os.path.join(os.path.dirname(__file__), "..", "..", "cases", "default.json"))
    parser.add_argument("--stiffness", type=float, nargs="+", default=[1e3, 1e4, 1e5])
    parser.add_argument("--window", type=float, nargs="+", default=[20.0],
                        help="shear displacement of each run, in d (one table per window)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    with open(args.case) as f:
        base = json.load(f)
    U = base["dem"]["walls"]["velocity"]

    loads = [os.getloadavg()[0]]
    tables = []
    with tempfile.TemporaryDirectory(prefix="granseg_stiffness_") as folder:
        for window in args.window:
            rows = {}
            for k in args.stiffness:
                out, wall = run_case(args.granseg, case_for(k, window, base), folder, args.threads)
                z, fields = window_average(out)
                rows[k] = (z, fields, wall, settle_time(out))
                loads.append(os.getloadavg()[0])
                print("window %g d, stiffness %g: %.0f s" % (window, k, wall), file=sys.stderr)
            tables.append((window, rows))

    lines = ["# Kinematic profiles against the contact stiffness", "",
             "Command: `/usr/bin/python3 bench/dem/stiffness_table.py %s`" % " ".join(sys.argv[1:]), "",
             "Scene: `%s` (mixed start, seed %s), each stiffness settled, then sheared from rest for the window's"
             " shear displacement; profiles averaged over the second half of the window. z is the height above"
             " the bottom lattice centres." % (os.path.relpath(args.case), base.get("seed")), "",
             "Machine load (1-minute load average on %d cores) at the start and after each run: %s." %
             (os.cpu_count(), ", ".join("%.1f" % x for x in loads))]
    for window, rows in tables:
        lines += ["", "## Window dx = %g d" % window, ""]
        header = "| z (d) | " + " | ".join("v_x/U @%g | phi @%g | T @%g" % (k, k, k) for k in args.stiffness) + " |"
        lines += [header, "|" + "---|" * (1 + 3 * len(args.stiffness))]
        for h in HEIGHTS:
            cells = []
            for k in args.stiffness:
                z, fields, _, _ = rows[k]
                i = int(np.argmin(np.abs(z - h)))
                cells += ["%.4f" % (fields["vx"][i] / U), "%.3f" % fields["phi"][i], "%.2e" % fields["T"][i]]
            lines.append("| %g | " % h + " | ".join(cells) + " |")
        lines += ["", "| stiffness | v_x decay length in z = 2..10 (d) | settle time | wall time (s) |",
                  "|---|---|---|---|"]
        for k in args.stiffness:
            z, fields, wall, settled = rows[k]
            lines.append("| %g | %.2f | %.1f | %.0f |" % (k, decay_length(z, fields["vx"]), settled, wall))
    text = "\n".join(lines) + "\n"
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Work-precision of granseg's continuum solver along the transient, against SciPy, in one run.

    /usr/bin/python3 bench/continuum/transient_precision.py --build BUILD_DIR [--repeats 5] [--quick]

Why this benchmark: work_precision.py measures the error at t = 1e8, the steady state, where the
exponentially fitted flux is exact for the anchor's logistic on any grid (50 cells give 1e-16);
that error says nothing about the scheme's accuracy. Here the error is taken along the transient,
at t = 1e2, 1e3, 1e4 and 1e5 of the anchor (cases/continuum/anchor.json, inverse start):

  error = max over those four times of the RMS over the cells of (c - c_ref),

with c_ref the cell averages of a converged reference. The reference is granseg itself on a fine
uniform grid (REF_CELLS, a multiple of every cell count used, so its cells average exactly onto
each coarser cell), at rtol 1e-10. Its convergence is checked in the same run and recorded: the
same solve at half the cells and at a looser rtol, and the Richardson estimate of its own error
(the half-grid difference / 3 for a second-order scheme). The SciPy textbook runs give an
independent check that it is the limit of a different discretisation too (their error falls by
four per halving of h towards it).

SciPy is measured in its fastest configurations in the same run (scipy_reference.solve_transient):
LSODA (compiled ODEPACK, banded Jacobian: analytic, or its own banded differences), BDF (analytic
sparse Jacobian, or jac_sparsity differences) and Radau (analytic), each with two face fluxes,
the textbook central flux and granseg's own exponentially fitted flux, over cells and rtol
(atol = rtol * ATOL_OVER_RTOL). The speed-up at an error level E is the CPU time of the fastest
SciPy run of any configuration with error <= E over the fastest granseg run with error <= E.
CPU: thread CPU time of continuum::solve() for granseg (median of --repeats), process CPU time of
solve_ivp for SciPy (median of --scipy-repeats). Writes results/transient_precision.{json,csv}.
"""
import argparse
import csv
import itertools
import json
import os
import statistics
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import scipy_reference as ref  # noqa: E402
from table_rows import print_header, print_row  # noqa: E402

ANCHOR_CASE = os.path.join(ROOT, "cases", "continuum", "anchor.json")
TIMES = [1e2, 1e3, 1e4, 1e5]
REF_CELLS = 25600
REF_RTOL = 1e-10
CELLS = [100, 200, 400, 800, 1600, 3200]
RTOLS = [1e-3, 1e-4, 1e-5, 1e-6]
SCIPY_CELLS = [200, 400, 800, 1600, 3200]
SCIPY_RTOLS = [1e-3, 1e-4, 1e-5, 1e-6]
# (method, jacobian) pairs; Radau costs several times BDF, so it runs on fewer points.
SCIPY_CONFIGS = [("LSODA", "analytic"), ("LSODA", "sparsity"), ("BDF", "analytic"), ("BDF", "sparsity"),
                 ("Radau", "analytic")]
RADAU_CELLS = [800, 1600]
RADAU_RTOLS = [1e-3, 1e-4]
ATOL_OVER_RTOL = 1e-2
LEVELS = [1e-4, 3e-5, 1e-5, 3e-6]
GOAL = dict(error=1e-5, speedup=50.0)


def granseg_run(driver, cells, rtol, atol, repeats):
    args = [driver, ANCHOR_CASE, "--repeats", str(repeats), "--records",
            "--set", f"/continuum/grid/cells={cells}", "--set", "/continuum/time/t_end=1e5",
            "--set", "/continuum/time/outputs=" + json.dumps(TIMES),
            "--set", f"/continuum/solver/rtol={rtol!r}", "--set", f"/continuum/solver/atol={atol!r}"]
    proc = subprocess.run(args, capture_output=True, text=True)
    if proc.returncode != 0:
        return dict(solver="granseg", cells=cells, rtol=rtol, atol=atol, failed=proc.stderr.strip())
    out = json.loads(proc.stdout)
    times = out["times"][1:]  # record 0 is the start
    if times != TIMES:
        raise RuntimeError(f"granseg records at {times}, expected {TIMES}")
    profiles = np.asarray(out["profiles"][1:])
    widths = np.asarray(out["widths"])
    mass0 = float(np.dot(widths, out["profiles"][0]))
    return dict(solver="granseg", cells=cells, rtol=rtol, atol=atol, cpu=out["cpu_median"], wall=out["wall_median"],
                steps=out["steps"], nfev=out["rhs_evaluations"], njev=out["jacobian_evaluations"],
                c_min=float(profiles.min()), c_max=float(profiles.max()),
                mass_drift=float(np.max(np.abs(profiles @ widths - mass0)) / mass0), profiles=profiles)


def to_cells(profiles, cells):
    """Cell averages of fine-grid profiles [times][n_fine] on `cells` uniform cells."""
    profiles = np.asarray(profiles)
    n_fine = profiles.shape[1]
    if n_fine % cells:
        raise ValueError(f"{n_fine} cells do not average onto {cells}")
    return profiles.reshape(profiles.shape[0], cells, n_fine // cells).mean(axis=2)


def rms_by_time(profiles, reference):
    cells = np.asarray(profiles).shape[1]
    d = np.asarray(profiles) - to_cells(reference, cells)
    return [float(x) for x in np.sqrt(np.mean(d * d, axis=1))]


def scipy_run(cells, rtol, scheme, method, jacobian, repeats):
    cpus, walls, last = [], [], None
    for _ in range(repeats):
        last = ref.solve_transient(cells, rtol, rtol * ATOL_OVER_RTOL, TIMES, scheme, method, jacobian)
        cpus.append(last["cpu"])
        walls.append(last["wall"])
        if not last["success"]:
            break
    last.update(cpu=statistics.median(cpus), wall=statistics.median(walls))
    return last


def fastest(rows, level):
    ok = [r for r in rows if r.get("error") is not None and r["error"] <= level]
    return min(ok, key=lambda r: r["cpu"]) if ok else None


def describe(r):
    if r is None:
        return "none"
    name = "granseg" if r["solver"] == "granseg" else f"{r['method']}/{r['jacobian']}/{r['scheme']}"
    return f"{name} {r['cells']} cells rtol {r['rtol']:.0e}: error {r['error']:.2e}, CPU {r['cpu'] * 1e3:.2f} ms"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scipy-repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="a smoke run: a coarse reference, few points")
    parser.add_argument("--out", default=os.path.join(HERE, "results"))
    args = parser.parse_args(argv)
    driver = os.path.join(args.build, "bench", "bench_continuum")
    if not os.access(driver, os.X_OK):
        print(f"transient_precision: {driver} is missing; build the target bench_continuum", file=sys.stderr)
        return 2
    ref_cells = 3200 if args.quick else REF_CELLS
    cells = [200, 800] if args.quick else CELLS
    rtols = [1e-4] if args.quick else RTOLS
    scipy_cells = [200, 800] if args.quick else SCIPY_CELLS
    scipy_rtols = [1e-4] if args.quick else SCIPY_RTOLS
    load_before = os.getloadavg()[0]

    # 1. the reference and its convergence check
    print(f"reference: granseg, {ref_cells} cells, rtol {REF_RTOL:.0e}, records at {TIMES}")
    reference = granseg_run(driver, ref_cells, REF_RTOL, REF_RTOL * 1e-3, 1)
    half = granseg_run(driver, ref_cells // 2, REF_RTOL, REF_RTOL * 1e-3, 1)
    looser = granseg_run(driver, ref_cells, REF_RTOL * 100, REF_RTOL * 1e-1, 1)
    for r in (reference, half, looser):
        if "failed" in r:
            print(f"reference run failed: {r['failed']}", file=sys.stderr)
            return 3
    R = reference["profiles"]
    half_diff = rms_by_time(half["profiles"], R)
    check = dict(cells=ref_cells, rtol=REF_RTOL, steps=reference["steps"], cpu=reference["cpu"],
                 half_grid_rms_difference=half_diff, richardson_error_estimate=[d / 3.0 for d in half_diff],
                 looser_rtol=REF_RTOL * 100,
                 looser_rtol_rms_difference=rms_by_time(to_cells(looser["profiles"], ref_cells), R),
                 mass_drift=reference["mass_drift"], c_min=reference["c_min"], c_max=reference["c_max"])
    print("  RMS difference to half the cells at t = 1e2..1e5: " + ", ".join(f"{d:.1e}" for d in half_diff) +
          f"  -> reference error ~ {max(half_diff) / 3:.1e} (Richardson, order 2)")
    print("  RMS difference to rtol 1e-8: " + ", ".join(f"{d:.1e}" for d in check["looser_rtol_rms_difference"]))

    rows = []
    # 2. granseg
    print("\ngranseg (CVODE BDF, analytic band Jacobian, exponentially fitted flux)")
    print_header(("cells", 6), ("rtol", 7), ("err@1e2", 9), ("err@1e3", 9), ("err@1e4", 9), ("err@1e5", 9),
                 ("max", 9), ("cpu ms", 8), ("steps", 6), ("mass", 8))
    for n, rtol in itertools.product(cells, rtols):
        r = granseg_run(driver, n, rtol, rtol * ATOL_OVER_RTOL, args.repeats)
        if "failed" not in r:
            r["error_by_time"] = rms_by_time(r.pop("profiles"), R)
            r["error"] = max(r["error_by_time"])
        rows.append(r)
        print_row(f"{n:>6} {rtol:>7.0e}", r,
                  lambda r: " ".join(f"{e:>9.2e}" for e in r["error_by_time"]) +
                  f" {r['error']:>9.2e} {r['cpu'] * 1e3:>8.3f} {r['steps']:>6} {r['mass_drift']:>8.1e}")

    # 3. SciPy
    print("\nSciPy solve_ivp (process CPU, median of repeats)")
    print_header(("method", 6), ("jac", 9), ("flux", 9), ("cells", 6), ("rtol", 7), ("max err", 9), ("cpu ms", 8),
                 ("nfev", 6))
    for method, jacobian in SCIPY_CONFIGS:
        for scheme in ref.SCHEMES:
            for n in (RADAU_CELLS if method == "Radau" and not args.quick else scipy_cells):
                for rtol in (RADAU_RTOLS if method == "Radau" and not args.quick else scipy_rtols):
                    r = scipy_run(n, rtol, scheme, method, jacobian, args.scipy_repeats)
                    profiles = r.pop("profiles")
                    r.pop("z")
                    if not r["success"]:
                        r["failed"] = r.pop("message")
                    else:
                        r["error_by_time"] = rms_by_time(profiles, R)
                        r["error"] = max(r["error_by_time"])
                    rows.append(r)
                    print_row(f"{method:>6} {jacobian:>9} {scheme:>9} {n:>6} {rtol:>7.0e}", r,
                              lambda r: f"{r['error']:>9.2e} {r['cpu'] * 1e3:>8.1f} {r['nfev']:>6}")

    granseg_rows = [r for r in rows if r["solver"] == "granseg"]
    scipy_rows = [r for r in rows if r["solver"] != "granseg"]
    print("\nspeed-up at equal transient error (max RMS over t = 1e2..1e5 <= level; CPU)")
    frontier = []
    for level in LEVELS:
        g, s = fastest(granseg_rows, level), fastest(scipy_rows, level)
        ratio = s["cpu"] / g["cpu"] if g and s else None
        frontier.append(dict(level=level, granseg=None if g is None else {k: g[k] for k in ("cells", "rtol", "error",
                                                                                           "cpu", "steps")},
                             scipy=None if s is None else {k: s[k] for k in ("method", "jacobian", "scheme", "cells",
                                                                             "rtol", "error", "cpu")},
                             ratio_cpu=ratio))
        print(f"  <= {level:.0e}: granseg {describe(g)}")
        print(f"  {'':>9}SciPy  {describe(s)}  -> " + ("-" if ratio is None else f"{ratio:.1f}x"))

    summary = dict(load_average_before=load_before, load_average_after=os.getloadavg()[0], times=TIMES,
                   reference=check, goal=GOAL, frontier=frontier,
                   command="/usr/bin/python3 bench/continuum/transient_precision.py " + " ".join(argv))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "transient_precision.json"), "w") as f:
        json.dump(dict(summary=summary, rows=rows), f, indent=1)
    fields = ["solver", "method", "jacobian", "scheme", "cells", "rtol", "atol", "error", "cpu", "wall", "steps",
              "nfev", "njev", "mass_drift", "failed"]
    with open(os.path.join(args.out, "transient_precision.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    print(f"\nload average (1 min) before {load_before:.1f}, after {summary['load_average_after']:.1f}")
    print(f"wrote {args.out}/transient_precision.json, transient_precision.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

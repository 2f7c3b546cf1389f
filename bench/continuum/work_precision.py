#!/usr/bin/python3
"""Work-precision benchmark of the granseg continuum solver on the issue-2 anchor problem.

    /usr/bin/python3 bench/continuum/work_precision.py --build BUILD_DIR [--repeats 5] [--quick]

Needs BUILD_DIR/granseg and BUILD_DIR/bench/bench_continuum (target bench_continuum, which the
top-level CMakeLists builds through add_subdirectory(bench)). Runs, in this order:
  1. granseg transient (CVODE BDF, banded analytic Jacobian) for cells 50..1600 and rtol 1e-4..1e-10,
     each in-process `repeats` times (median wall and CPU time of continuum::solve());
  2. granseg steady mode for the same cell counts;
  3. the SciPy method-of-lines solvers of scipy_reference.py, solve_ivp BDF with a tridiagonal
     jac_sparsity, in two variants:
       textbook  - central face flux q c_f (1 - c_f) - D (c_j - c_i)/h, the discretisation a user
                   would write (second order; needs 3200 cells for RMS <= 1e-6). The issue's
                   "at least 100x faster than SciPy at equal or better error" is judged on it;
       same_flux - granseg's exponentially fitted flux, which is exact at steady state here, so it
                   compares the time integrators alone (reported beside it);
     plus the observed order of the textbook scheme on its exact discrete steady state;
  4. sweeps through `granseg sweep --threads 2`: 10,000 steady points and 1,000 transient points.
Error = RMS over the cells of c(t_end) minus the exact logistic (ell = A dbar^2 / S). That is the
steady state, for which granseg's exponentially fitted flux is exact on any grid: it checks that
the solver reaches the right state, not the scheme's accuracy (transient_precision.py measures the
error along the transient, against SciPy's fastest configurations). Prints a
table; writes results/work_precision.{csv,json} (every run) and results/summary.json.
Speed-up at equal or better error: for each SciPy run, the fastest granseg run whose error is at
most the SciPy run's; the headline ratio uses the fastest SciPy run with RMS <= 1e-6.

Times: wall is what a user waits; CPU (thread CPU time of the solve for granseg, process CPU for
SciPy) is what the solver itself costs and stays meaningful on a loaded shared machine. The load
average is recorded with the results.
"""
import argparse
import csv
import itertools
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import scipy_reference as ref  # noqa: E402
from table_rows import print_header, print_row  # noqa: E402

ANCHOR_CASE = os.path.join(ROOT, "cases", "continuum", "anchor.json")
CELLS = [50, 100, 200, 400, 800, 1600]
RTOLS = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
SCIPY_RTOLS = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
SCIPY_CELLS = dict(textbook=[50, 100, 200, 400, 800, 1600, 3200], same_flux=[50, 100, 200, 400])
SCIPY_LABEL = dict(textbook="SciPy textbook MOL (central flux; the issue's reference)",
                   same_flux="SciPy MOL with granseg's exponentially fitted flux (time integrators alone)")
ATOL_OVER_RTOL = 1e-2  # the same absolute tolerance rule for both solvers

TARGETS = dict(error=1e-6, transient_seconds=5e-3, speedup=100.0, steady_error=1e-10, steady_seconds=2e-4,
               sweep_steady_seconds=5.0, sweep_transient_seconds=60.0)


def rms_error(z, c):
    z = np.asarray(z)
    return float(np.sqrt(np.mean((np.asarray(c) - ref.exact_logistic(z)) ** 2)))


def run_driver(driver, cells, repeats, rtol=None, steady=False):
    args = [driver, ANCHOR_CASE, "--repeats", str(repeats), "--set", f"/continuum/grid/cells={cells}",
            "--set", "/continuum/time/outputs=1"]
    if steady:
        args += ["--set", '/continuum/mode="steady"']
    else:
        args += ["--set", f"/continuum/solver/rtol={rtol!r}", "--set",
                 f"/continuum/solver/atol={rtol * ATOL_OVER_RTOL!r}"]
    proc = subprocess.run(args, capture_output=True, text=True)
    if proc.returncode != 0:
        return dict(solver="granseg_steady" if steady else "granseg_cvode", cells=cells, rtol=rtol,
                    failed=proc.stderr.strip())
    out = json.loads(proc.stdout)
    return dict(solver="granseg_steady" if steady else "granseg_cvode", cells=cells,
                rtol=None if steady else rtol, atol=None if steady else out["atol"],
                error=rms_error(out["z"], out["c"]), wall=out["wall_median"], cpu=out["cpu_median"],
                steps=out["steps"], nfev=out["rhs_evaluations"], njev=out["jacobian_evaluations"],
                mass_drift=out["mass_drift"], c_min=out["c_min"], c_max=out["c_max"])


def run_scipy(scheme, cells, rtol, repeats):
    walls, cpus, last = [], [], None
    for _ in range(repeats):
        cpu0 = time.process_time()
        last = ref.solve(cells, rtol, rtol * ATOL_OVER_RTOL, scheme=scheme)
        cpus.append(time.process_time() - cpu0)
        walls.append(last["wall"])
        if not last["success"]:
            break
    last.update(wall=statistics.median(walls), cpu=statistics.median(cpus))
    if not last["success"]:
        last["failed"] = last.pop("message")
        del last["error"]
    return last


def sweep_case(folder, steady, cells):
    with open(ANCHOR_CASE) as f:
        case = json.load(f)
    block = case["continuum"]
    block["grid"]["cells"] = cells
    block["time"]["outputs"] = 40
    if steady:
        block["mode"] = "steady"
    path = os.path.join(folder, "steady.json" if steady else "transient.json")
    with open(path, "w") as f:
        json.dump(case, f)
    return path


def run_sweep(granseg, case, sets, output):
    args = [granseg, "sweep", case, "-o", output, "--threads", "2"]
    for s in sets:
        args += ["--set", s]
    children_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(args, capture_output=True, text=True)
    wall = time.perf_counter() - start
    children_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (children_after.ru_utime - children_before.ru_utime) + (children_after.ru_stime - children_before.ru_stime)
    if proc.returncode != 0:
        return dict(failed=proc.stderr.strip(), wall=wall, cpu=cpu)
    return dict(wall=wall, cpu=cpu, summary=proc.stdout.strip())


def fmt(x, spec=".2e"):
    return "-" if x is None else format(x, spec)


def best_time(rows, max_error, key):
    ok = [r for r in rows if r.get("error") is not None and r["error"] <= max_error]
    return min(ok, key=lambda r: r[key]) if ok else None


def speedups(scipy_rows, granseg_rows):
    """For each SciPy run, the fastest granseg runs (by wall and by CPU) with error <= SciPy's."""
    ratios = []
    for s in scipy_rows:
        if s.get("error") is None:
            continue
        g_wall = best_time(granseg_rows, s["error"], "wall")
        g_cpu = best_time(granseg_rows, s["error"], "cpu")
        same = next((g for g in granseg_rows if g["cells"] == s["cells"] and g["rtol"] == s["rtol"] and "cpu" in g),
                    None)
        r = dict(scheme=s["scheme"], scipy_cells=s["cells"], scipy_rtol=s["rtol"], error=s["error"],
                 scipy_wall=s["wall"], scipy_cpu=s["cpu"], granseg_error=None, granseg_wall=None, granseg_cpu=None,
                 granseg_config=None, ratio_wall=None, ratio_cpu=None,
                 same_config_ratio_cpu=None if same is None else s["cpu"] / same["cpu"],
                 same_config_error=None if same is None else same["error"])
        if g_cpu is not None:
            r.update(granseg_error=g_cpu["error"], granseg_wall=g_wall["wall"], granseg_cpu=g_cpu["cpu"],
                     granseg_config=[g_cpu["cells"], g_cpu["rtol"]], ratio_wall=s["wall"] / g_wall["wall"],
                     ratio_cpu=s["cpu"] / g_cpu["cpu"])
        ratios.append(r)
    return ratios


def headline(ratios, target):
    """The ratio at the fastest SciPy run (CPU) reaching the target error, and the range over all runs."""
    ok = [r for r in ratios if r["ratio_cpu"] is not None]
    at_target = [r for r in ok if r["error"] <= target]
    best = min(at_target, key=lambda r: r["scipy_cpu"]) if at_target else None
    cpu = sorted(r["ratio_cpu"] for r in ok)
    wall = sorted(r["ratio_wall"] for r in ok)
    return dict(at_target=best, ratio_cpu_min=cpu[0] if cpu else None, ratio_cpu_median=statistics.median(cpu) if cpu
                else None, ratio_cpu_max=cpu[-1] if cpu else None, ratio_wall_min=wall[0] if wall else None,
                ratio_wall_max=wall[-1] if wall else None, runs_compared=len(ok))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=os.path.join(ROOT, "build"), help="build folder")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scipy-repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="fewer points (a smoke run)")
    parser.add_argument("--no-sweeps", action="store_true")
    parser.add_argument("--out", default=os.path.join(HERE, "results"))
    args = parser.parse_args(argv)
    granseg = os.path.join(args.build, "granseg")
    driver = os.path.join(args.build, "bench", "bench_continuum")
    for exe in (granseg, driver):
        if not os.access(exe, os.X_OK):
            print(f"work_precision: {exe} is missing; build the targets granseg and bench_continuum", file=sys.stderr)
            return 2
    cells = [50, 200] if args.quick else CELLS
    rtols = [1e-4, 1e-6, 1e-8] if args.quick else RTOLS
    load_before = os.getloadavg()[0]
    rows = []

    print("granseg transient (CVODE BDF + band Jacobian), anchor to t = 1e8")
    print_header(("cells", 6), ("rtol", 8), ("RMS error", 10), ("wall ms", 9), ("cpu ms", 8), ("steps", 6),
                 ("rhs", 6), ("mass drift", 10))
    for n, rtol in itertools.product(cells, rtols):
        r = run_driver(driver, n, args.repeats, rtol=rtol)
        rows.append(r)
        print_row(f"{n:>6} {rtol:>8.0e}", r,
                  lambda r: f"{r['error']:>10.2e} {r['wall'] * 1e3:>9.3f} {r['cpu'] * 1e3:>8.3f} "
                  f"{r['steps']:>6} {r['nfev']:>6} {r['mass_drift']:>10.1e}")

    print("\ngranseg steady mode")
    print_header(("cells", 6), ("max/RMS error", 14), ("wall ms", 9), ("cpu ms", 8))
    for n in cells:
        r = run_driver(driver, n, max(args.repeats, 11), steady=True)
        rows.append(r)
        print_row(f"{n:>6}", r, lambda r: f"{r['error']:>14.2e} {r['wall'] * 1e3:>9.4f} {r['cpu'] * 1e3:>8.4f}")

    print("\ntextbook scheme: RMS error of its exact discrete steady state (no time stepping), observed order")
    order_rows = ref.textbook_order()
    for r in order_rows:
        print(f"{r['cells']:>6} cells  {r['steady_error']:>10.3e}  order {r.get('order', float('nan')):>5.2f}")

    for scheme in ref.SCHEMES:
        print(f"\n{SCIPY_LABEL[scheme]}: solve_ivp BDF, tridiagonal jac_sparsity")
        print_header(("cells", 6), ("rtol", 8), ("RMS error", 10), ("wall ms", 9), ("cpu ms", 8), ("nfev", 6),
                     ("njev", 5))
        for n in ([50, 200] if args.quick else SCIPY_CELLS[scheme]):
            for rtol in ([1e-4, 1e-6] if args.quick else SCIPY_RTOLS):
                r = run_scipy(scheme, n, rtol, args.scipy_repeats)
                rows.append(r)
                print_row(f"{n:>6} {rtol:>8.0e}", r,
                          lambda r: f"{r['error']:>10.2e} {r['wall'] * 1e3:>9.1f} {r['cpu'] * 1e3:>8.1f} "
                          f"{r['nfev']:>6} {r['njev']:>5}")

    granseg_rows = [r for r in rows if r["solver"] == "granseg_cvode"]
    steady_rows = [r for r in rows if r["solver"] == "granseg_steady"]
    target = TARGETS["error"]
    summary = dict(load_average_before=load_before, targets=TARGETS, textbook_order=order_rows, speedup={})
    for scheme in ref.SCHEMES:
        scipy_rows = [r for r in rows if r["solver"] == "scipy_bdf_" + scheme]
        ratios = speedups(scipy_rows, granseg_rows)
        print(f"\nspeed-up over {SCIPY_LABEL[scheme]}")
        print("at equal or better error (fastest granseg run with error <= SciPy's; times wall / CPU in ms;")
        print("last column: CPU ratio against granseg at the same cells and rtol, whatever its error)")
        print(f"{'scipy cells':>11} {'rtol':>7} {'error':>9} {'scipy':>15} {'granseg':>13} {'cells,rtol':>12} "
              f"{'ratio wall':>10} {'ratio cpu':>9} {'same cfg':>8}")
        for r in ratios:
            if r["ratio_cpu"] is None:
                print(f"{r['scipy_cells']:>11} {r['scipy_rtol']:>7.0e} {r['error']:>9.2e}  no granseg run reaches "
                      "this error")
                continue
            same_text = "-" if r["same_config_ratio_cpu"] is None else f"{r['same_config_ratio_cpu']:.0f}"
            config = f"{r['granseg_config'][0]},{r['granseg_config'][1]:.0e}"
            print(f"{r['scipy_cells']:>11} {r['scipy_rtol']:>7.0e} {r['error']:>9.2e} "
                  f"{r['scipy_wall'] * 1e3:>7.1f}/{r['scipy_cpu'] * 1e3:<7.1f} "
                  f"{r['granseg_wall'] * 1e3:>6.2f}/{r['granseg_cpu'] * 1e3:<6.2f} {config:>12} "
                  f"{r['ratio_wall']:>10.0f} {r['ratio_cpu']:>9.0f} {same_text:>8}")
        summary["speedup"][scheme] = dict(label=SCIPY_LABEL[scheme], judged_on=scheme == "textbook",
                                          **headline(ratios, target), ratios=ratios)
        best = next((x for x in scipy_rows if x.get("error") is not None and x["error"] <= target), None)
        summary["speedup"][scheme]["scipy_reaches_target"] = best is not None

    g = best_time(granseg_rows, target, "cpu")
    st = best_time(steady_rows, TARGETS["steady_error"], "cpu")
    summary.update(
        transient_at_target=None if g is None else dict(cells=g["cells"], rtol=g["rtol"], error=g["error"],
                                                        wall=g["wall"], cpu=g["cpu"], steps=g["steps"]),
        steady_at_target=None if st is None else dict(cells=st["cells"], error=st["error"], wall=st["wall"],
                                                      cpu=st["cpu"]),
        steady_by_cells=[dict(cells=r["cells"], error=r["error"], wall=r["wall"], cpu=r["cpu"]) for r in steady_rows
                         if "error" in r])

    if not args.no_sweeps:
        print("\nsweeps through `granseg sweep --threads 2` (process wall time, HDF5 output included)")
        with tempfile.TemporaryDirectory() as folder:
            steady_case = sweep_case(folder, True, 200)
            transient_case = sweep_case(folder, False, 200)
            n_s, n_t = (10, 10) if args.quick else (100, 1000)
            sweeps = {
                "steady_10000": run_sweep(granseg, steady_case,
                                          [f"/continuum/segregation/0/S=0.05:0.2:{n_s}",
                                           f"/continuum/diffusion/A=0.02:0.08:{n_s}"],
                                          os.path.join(folder, "s.h5")),
                "transient_1000": run_sweep(granseg, transient_case,
                                            [f"/continuum/segregation/0/S=log:0.02:0.5:{n_t}",
                                             "/continuum/solver/rtol=1e-6", "/continuum/solver/atol=1e-8"],
                                            os.path.join(folder, "t.h5")),
            }
        sweeps["steady_10000"]["points"] = n_s * n_s
        sweeps["transient_1000"]["points"] = n_t
        sweeps["steady_10000"]["setup"] = "anchor steady, 200 cells, S x A grid"
        sweeps["transient_1000"]["setup"] = "anchor transient to 1e8, 200 cells, rtol 1e-6, 40 outputs, S log list"
        for name, r in sweeps.items():
            status = r.get("failed") or r["summary"].splitlines()[0]
            print(f"  {name}: {r['points']} points, wall {r['wall']:.2f} s, CPU (both threads) {r['cpu']:.2f} s"
                  f"  ({status})")
        summary["sweeps"] = sweeps

    summary["load_average_after"] = os.getloadavg()[0]
    print(f"\nload average (1 min) before {load_before:.1f}, after {summary['load_average_after']:.1f} on "
          f"{os.cpu_count()} cores")
    print("targets: RMS <= 1e-6 in <= 5 ms and >= 100x SciPy; steady <= 1e-10 in <= 0.2 ms; sweeps 10k steady "
          "<= 5 s, 1k transient <= 60 s")
    r = summary["transient_at_target"]
    print("  granseg transient, fastest (CPU) at RMS <= 1e-6: " + ("none" if r is None else
          f"{r['cells']} cells, rtol {r['rtol']:.0e}, error {r['error']:.2e}, wall {r['wall'] * 1e3:.3f} ms, "
          f"cpu {r['cpu'] * 1e3:.3f} ms, {r['steps']} steps"))
    for scheme in ref.SCHEMES:
        h = summary["speedup"][scheme]
        b = h["at_target"]
        tag = "TARGET JUDGED ON THIS" if h["judged_on"] else "reported beside it"
        if b is None:
            reason = ("no SciPy run reached RMS <= 1e-6" if not h["scipy_reaches_target"] else
                      "no granseg run matches the SciPy runs that reached RMS <= 1e-6")
            print(f"  speed-up vs {scheme} ({tag}): {reason}")
        else:
            print(f"  speed-up vs {scheme} ({tag}): fastest SciPy run with RMS <= 1e-6 is {b['scipy_cells']} cells "
                  f"rtol {b['scipy_rtol']:.0e}, error {b['error']:.2e}, cpu {b['scipy_cpu'] * 1e3:.1f} ms -> "
                  f"{b['ratio_cpu']:.0f}x CPU, {b['ratio_wall']:.0f}x wall")
        if h["ratio_cpu_min"] is not None:
            print(f"      over all {h['runs_compared']} SciPy runs: CPU ratio {h['ratio_cpu_min']:.0f}x .. "
                  f"{h['ratio_cpu_max']:.0f}x (median {h['ratio_cpu_median']:.0f}x), wall {h['ratio_wall_min']:.0f}x .. "
                  f"{h['ratio_wall_max']:.0f}x")
    r = summary["steady_at_target"]
    print("  granseg steady, fastest (CPU) at RMS <= 1e-10: " + ("none" if r is None else
          f"{r['cells']} cells, error {r['error']:.2e}, wall {r['wall'] * 1e3:.4f} ms, cpu {r['cpu'] * 1e3:.4f} ms"))
    print("  granseg steady by cells (CPU ms): " + ", ".join(f"{x['cells']}: {x['cpu'] * 1e3:.4f}"
                                                           for x in summary["steady_by_cells"]))

    os.makedirs(args.out, exist_ok=True)
    fields = ["solver", "cells", "rtol", "atol", "error", "wall", "cpu", "steps", "nfev", "njev", "mass_drift",
              "failed"]
    with open(os.path.join(args.out, "work_precision.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    with open(os.path.join(args.out, "work_precision.json"), "w") as f:
        json.dump(rows, f, indent=1)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(f"wrote {args.out}/work_precision.csv, work_precision.json, summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

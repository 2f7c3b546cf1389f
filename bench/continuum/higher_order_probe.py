#!/usr/bin/python3
"""Would a higher-order face reconstruction reach the issue-15 goal? A measurement, not a solver.

    /usr/bin/python3 bench/continuum/higher_order_probe.py --build BUILD_DIR

The transient benchmark (transient_precision.py) finds granseg and SciPy at equal cells for equal
error, because both schemes are second order. This probe measures, on the same anchor, the same
reference (granseg, 25,600 cells, rtol 1e-10) and the same error (RMS at t = 1e2, 1e3, 1e4, 1e5),
what a fourth-order central finite-volume flux would give: face value (-c_{i-1} + 7 c_i + 7 c_j
- c_{j+1}) / 12 and face gradient (c_{i-1} - 15 c_i + 15 c_j - c_{j+1}) / (12 h), second order at
the two faces next to a wall, integrated by LSODA (pentadiagonal band) at rtol 1e-6 so that the
time error is negligible. It is not bounds-preserving (it undershoots 0 on coarse grids, printed),
so it is a bound on what the face reconstruction alone can buy, beside granseg's fitted flux on
the same grids.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import scipy_reference as ref  # noqa: E402
import transient_precision as tp  # noqa: E402


class FourthOrderCentral(ref.AnchorMOL):
    def __init__(self, n):
        super().__init__(n, "textbook")

    def rhs(self, _t, c):
        h = self.h
        cf = 0.5 * (c[:-1] + c[1:])
        dz = (c[1:] - c[:-1]) / h
        cf[1:-1] = (-c[:-3] + 7.0 * c[1:-2] + 7.0 * c[2:-1] - c[3:]) / 12.0
        dz[1:-1] = (c[:-3] - 15.0 * c[1:-2] + 15.0 * c[2:-1] - c[3:]) / (12.0 * h)
        flux = self.q_face * cf * (1.0 - cf) - self.d_face * dz
        dcdt = np.empty_like(c)
        dcdt[0] = -flux[0]
        dcdt[1:-1] = flux[:-1] - flux[1:]
        dcdt[-1] = flux[-1]
        return dcdt / h


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=os.path.join(tp.ROOT, "build"))
    args = parser.parse_args(argv)
    driver = os.path.join(args.build, "bench", "bench_continuum")
    reference = tp.granseg_run(driver, tp.REF_CELLS, tp.REF_RTOL, tp.REF_RTOL * 1e-3, 1)
    if "failed" in reference:
        print(reference["failed"], file=sys.stderr)
        return 3
    R = reference["profiles"]
    print(f"RMS error at t = {tp.TIMES} against granseg on {tp.REF_CELLS} cells")
    print(f"{'cells':>6} {'scheme':>22} " + " ".join(f"{'t=' + format(t, '.0e'):>9}" for t in tp.TIMES) +
          f" {'min c':>9} {'max c - 1':>9}")
    for n in (100, 200, 400, 800):
        fitted = tp.granseg_run(driver, n, 1e-6, 1e-8, 1)
        e = tp.rms_by_time(fitted["profiles"], R)
        print(f"{n:>6} {'granseg fitted (2nd)':>22} " + " ".join(f"{x:>9.2e}" for x in e) +
              f" {fitted['c_min']:>9.1e} {fitted['c_max'] - 1:>9.1e}")
        mol = FourthOrderCentral(n)
        sol = solve_ivp(mol.rhs, (0.0, max(tp.TIMES)), mol.inverse_start(), method="LSODA", rtol=1e-6, atol=1e-8,
                        lband=2, uband=2, t_eval=tp.TIMES)
        if not sol.success:
            print(f"{n:>6} {'central 4th order':>22} FAILED: {sol.message}")
            continue
        P = sol.y.T
        e = tp.rms_by_time(P, R)
        print(f"{n:>6} {'central 4th order':>22} " + " ".join(f"{x:>9.2e}" for x in e) +
              f" {P.min():>9.1e} {P.max() - 1:>9.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

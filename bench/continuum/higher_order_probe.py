#!/usr/bin/python3
"""Would a higher-order face reconstruction or a refined grid reach the issue-15 goal? A measurement.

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

Second, the fitted flux on a grid refined where the front of the inverse start is (z = H/2): cell
density 1 + A exp(-((z - H/2)/s)^2), same cell count as the uniform grid, the flux of
continuum/flux.hpp on non-uniform cells (centre spacing in P), error as the width-weighted RMS
against the reference's exact cell averages over each cell.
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


def refined_faces(n, A, s, H=ref.ANCHOR["H"]):
    z = np.linspace(0.0, H, 200001)
    w = 1.0 + A * np.exp(-((z - 0.5 * H) / s) ** 2)
    W = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(z))])
    return np.interp(np.linspace(0.0, W[-1], n + 1), W, z)


def fitted_on_faces(faces, p=ref.ANCHOR):
    """The fitted-flux model on arbitrary faces, integrated by LSODA; profiles at tp.TIMES."""
    widths = np.diff(faces)
    centres = 0.5 * (faces[1:] + faces[:-1])
    spacing = np.diff(centres)
    g = ref.shear_rate(faces[1:-1], p)
    q, D = p["S"] * g, p["A"] * g * p["dbar"] ** 2
    P = q * spacing / D
    B = ref.bernoulli(P)
    a, b = (D / spacing) * (B + P), (D / spacing) * B

    def rhs(_t, c):
        flux = a * c[:-1] * (1.0 - c[1:]) - b * c[1:] * (1.0 - c[:-1])
        dcdt = np.empty_like(c)
        dcdt[0] = -flux[0]
        dcdt[1:-1] = flux[:-1] - flux[1:]
        dcdt[-1] = flux[-1]
        return dcdt / widths

    c0 = np.clip((p["c_mean"] * p["H"] - faces[:-1]) / widths, 0.0, 1.0)  # cell averages of the step
    sol = solve_ivp(rhs, (0.0, max(tp.TIMES)), c0, method="LSODA", rtol=1e-6, atol=1e-8, lband=1, uband=1,
                    t_eval=tp.TIMES)
    return sol.y.T if sol.success else None


def weighted_rms(profiles, faces, reference, H=ref.ANCHOR["H"]):
    fine = np.linspace(0.0, H, reference.shape[1] + 1)
    out = []
    for k in range(len(tp.TIMES)):
        cumulative = np.concatenate([[0.0], np.cumsum(reference[k] * (H / reference.shape[1]))])
        averages = np.diff(np.interp(faces, fine, cumulative)) / np.diff(faces)
        out.append(float(np.sqrt(np.sum((profiles[k] - averages) ** 2 * np.diff(faces)) / H)))
    return out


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

    print("\nfitted flux on a grid refined at the initial interface z = H/2 (density 1 + A exp(-((z-H/2)/s)^2)),"
          " width-weighted RMS")
    for n in (400, 800):
        for A, s in ((0.0, 1.0), (3.0, 1.5), (3.0, 3.0), (8.0, 2.0), (3.0, 5.0)):
            faces = refined_faces(n, A, s)
            P = fitted_on_faces(faces)
            label = "uniform" if A == 0.0 else f"A {A:g}, s {s:g}"
            if P is None:
                print(f"{n:>6} {label:>22} FAILED")
                continue
            e = weighted_rms(P, faces, R)
            print(f"{n:>6} {label:>22} " + " ".join(f"{x:>9.2e}" for x in e) + f"   max {max(e):.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/python3
"""How well could ANY local closure forecast this DEM? A diagnostic for issue 4's skill goal.

The calibrated laws are shapes q(z) = S (gdot + kappa l_p dgdot/dz), ... with two or three
constants. Here the shapes are freed: the segregation velocity scale q(z) becomes a piecewise-
linear profile with a knot every 0.5-4 d_S (15 values), and optionally the diffusion D =
A gdot dbar^2 gets a piecewise-linear factor exp(s(z)) (5 more values). Both are fitted, like the
inverse fit, to the DEM's C_L(z, t) over the fit window in a free run from the DEM's first profile;
the forecast then starts from the DEM profile at the fit-window end and is scored against
persistence on the held-out records, exactly as `granseg compare` scores a law. A free profile
that still scores low says the limit is not the law's shape but the local advection-diffusion
form (or the data's noise). The same profiles fitted on the held-out records themselves (an
oracle, not a forecast) bound what any local closure with these kinematics could score there.

The transport equation is the continuum's own finite-volume scheme (continuum/flux.hpp: the
exponentially fitted face flux, dbar = c d_L + (1 - c) d_S at the face), integrated by SciPy's
BDF. The first line checks it against granseg: the closure's preferred kinematic law, forecast
here, must score the skill `granseg compare` wrote for it.

  /usr/bin/python3 bench/pipeline/local_bound.py COMPARISON.h5 CLOSURE.json

COMPARISON.h5 is `granseg compare`'s output for CLOSURE.json (the ensemble's, for an ensemble).
"""
import json
import os
import sys

import h5py
import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.optimize import least_squares

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "continuum"))
from scipy_reference import bernoulli  # noqa: E402  (the same B(x) as continuum/flux.hpp)

Q_KNOTS = [0, 0.5, 1, 1.5, 2, 3, 4, 5, 6, 8, 10, 13, 16, 20]  # + H
D_KNOTS = [0, 2, 5, 10]                                      # + H


class Bed:
    def __init__(self, comparison, closure):
        with h5py.File(comparison) as f:
            self.t = f["comparison/time"][()]
            self.dem = f["comparison/dem/c"][()]
            self.fit = int(f["comparison/fit_records"][()])
            scores = f["comparison/candidates/kinematic/scores"]
            self.granseg_skill = float(scores["skill"][()])
            self.granseg_dSI = float(scores["dSI_model"][()])
        block = json.load(open(closure))["fits"]["continuum"]
        self.H, self.R = block["H"], block["R"]
        self.n = self.dem.shape[1]
        self.h = self.H / self.n
        self.zc = (np.arange(self.n) + 0.5) * self.h
        self.zf = np.arange(1, self.n) * self.h  # interior faces
        kin = block["kinematics"]

        def table(name):
            z, v = kin[name]["z"], kin[name]["value"]
            return PchipInterpolator(z, v), np.clip(self.zf, z[0], z[-1])

        # GSL's Steffen spline in granseg, PCHIP here: both monotone cubics (the check line
        # shows how close they come).
        gdot, zs = table("shear_rate")
        self.gdot = np.maximum(gdot(zs), 0.0)
        self.dgdot = gdot.derivative()(zs)
        p, zs = table("pressure")
        phi, zs = table("solid_fraction")
        self.head = np.maximum(p(zs), 0.0) / (phi(zs) * 6.0 / np.pi)
        self.A = block["diffusion"]["A"]
        law = block["segregation"][0]
        self.S, self.kappa = law["S"], law["kappa"]

    def run(self, q, K, c0, times):
        """c at `times` from c0; q and K (D / dbar^2) at the interior faces."""
        h, R = self.h, self.R

        def rhs(_t, c):
            ci, cj = c[:-1], c[1:]
            dbar = 1.0 + (R - 1.0) * 0.5 * (ci + cj)
            g = K * dbar * dbar / h
            P = q / g
            with np.errstate(over="ignore"):  # B(P) -> 0 for large P, where e^P overflows
                b = bernoulli(P)
            flux = g * (b + P) * ci * (1.0 - cj) - g * b * cj * (1.0 - ci)
            out = np.empty_like(c)
            out[0] = -flux[0]
            out[1:-1] = flux[:-1] - flux[1:]
            out[-1] = flux[-1]
            return out / h

        sol = solve_ivp(rhs, (times[0], times[-1]), c0, t_eval=times, method="BDF", rtol=1e-7, atol=1e-10)
        return sol.y.T if sol.success and sol.y.shape[1] == len(times) else None

    def si(self, c):
        large = (c * self.zc).sum() / c.sum()
        small = ((1 - c) * self.zc).sum() / (1 - c).sum()
        return 2.0 * (large - small) / self.H

    def dsi(self, rows, times):
        s = np.array([self.si(r) for r in rows])
        return np.polyfit(times, s, 1)[0] * (times[-1] - times[0])

    def score(self, q, K):
        """Held-out skill and dSI of the forecast from the fit-window end, as granseg scores them."""
        k = self.fit - 1
        c = self.run(q, K, self.dem[k], self.t[k:])
        e2 = ((c[1:] - self.dem[k + 1:]) ** 2).mean()
        p2 = ((self.dem[k][None, :] - self.dem[k + 1:]) ** 2).mean()
        return 1.0 - np.sqrt(e2 / p2), self.dsi(c, self.t[k:]), self.dsi(self.dem[k:], self.t[k:])

    def fit_free(self, with_diffusion, oracle=False):
        """Free profiles fitted over the fit window from the first record, or (oracle) over the
        held-out records from the fit-window end: the best any local closure could score there."""
        first, last = (self.fit - 1, len(self.t)) if oracle else (0, self.fit)
        data, times = self.dem[first:last], self.t[first:last]
        qk = np.array(Q_KNOTS + [self.H])
        dk = np.array(D_KNOTS + [self.H])
        kinematic_q = self.S * (self.gdot + self.kappa * self.head * self.dgdot)

        def closures(x):
            q = np.interp(self.zf, qk, x[:len(qk)])
            s = np.interp(self.zf, dk, x[len(qk):]) if with_diffusion else 0.0
            return q, self.A * self.gdot * np.exp(s)

        def residual(x):
            c = self.run(*closures(x), data[0], times)
            return np.full(data.size, 1.0) if c is None else (c - data).ravel()

        start = np.interp(qk, self.zf, kinematic_q)
        scale = np.full(len(qk), 0.01)
        if with_diffusion:
            start = np.concatenate([start, np.zeros(len(dk))])
            scale = np.concatenate([scale, np.ones(len(dk))])
        fit = least_squares(residual, start, x_scale=scale, diff_step=1e-3, max_nfev=80)
        return fit, closures(fit.x)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        bed = Bed(argv[1], argv[2])
    except (OSError, KeyError, ValueError, json.JSONDecodeError) as e:
        # One line naming what is missing, e.g. a comparison written without the kinematic law
        # or a closure file without fits/continuum (one from an older granseg).
        print(f"local_bound.py: {argv[1]} / {argv[2]}: cannot read them as a granseg comparison "
              f"and its closure file ({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    q = bed.S * (bed.gdot + bed.kappa * bed.head * bed.dgdot)
    skill, dsi_model, dsi_dem = bed.score(q, bed.A * bed.gdot)
    print(f"DEM held-out dSI {dsi_dem:.5f}")
    print(f"check: kinematic law (closure values) skill {skill:.3f} dSI {dsi_model:.5f}; "
          f"granseg compare wrote {bed.granseg_skill:.3f} and {bed.granseg_dSI:.5f}")
    for oracle in (False, True):
        window = "held-out window (oracle)" if oracle else "fit window"
        for with_diffusion, label in ((False, f"free q(z), {len(Q_KNOTS) + 1} knots"),
                                      (True, f"free q(z) and D(z) factor, {len(Q_KNOTS) + len(D_KNOTS) + 2} knots")):
            fit, closures = bed.fit_free(with_diffusion, oracle)
            skill, dsi_model, _ = bed.score(*closures)
            print(f"{label}, fitted on the {window}: cost {fit.cost:.5f}, held-out skill {skill:.3f}, "
                  f"dSI {dsi_model:.5f}")
            print("  q knots " + " ".join(f"{v:.4f}" for v in fit.x[:len(Q_KNOTS) + 1]))
            if with_diffusion:
                print("  ln D factor at z = " + ", ".join(f"{z}: {v:.2f}" for z, v in
                                                         zip(D_KNOTS + ["H"], fit.x[len(Q_KNOTS) + 1:])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

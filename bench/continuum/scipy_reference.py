"""The anchor problem solved the way a user would without granseg: SciPy method of lines.

solve_ivp(method="BDF") with a tridiagonal jac_sparsity (SciPy then estimates the Jacobian by
grouped finite differences, 3 extra right-hand sides per estimate), on the same conservative
finite-volume grid and the same Scharfetter-Gummel flux as granseg, so that at equal cells the
spatial error is the same and the comparison is between the time integrators and their cost.

Anchor (issue 2): H = 25, c_mean = 0.5, q = S gdot, D = A gdot dbar^2 with S = 0.1, A = 0.042,
dbar = 1.25 fixed, gdot = 0.5 exp(-z/3) + 1e-3, inverse start (c = 1 below H/2, 0 above),
integrated to t = 1e8; error = RMS at the cell centres against the exact logistic with
ell = A dbar^2 / S (q/D is uniform, gdot cancels).
"""
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import diags

ANCHOR = dict(H=25.0, c_mean=0.5, S=0.1, A=0.042, dbar=1.25, gamma0=0.5, length=3.0, floor=1e-3,
              t_end=1e8)


def shear_rate(z, p=ANCHOR):
    return p["gamma0"] * np.exp(-z / p["length"]) + p["floor"]


def exact_logistic(z, p=ANCHOR):
    """Steady state for uniform q/D = 1/ell: c = 1 / (1 + exp(-(z - z0)/ell)), z0 from the mass."""
    ell = p["A"] * p["dbar"] ** 2 / p["S"]
    H, cbar = p["H"], p["c_mean"]
    # log a = log((e^{H/ell} - e^{cbar H/ell}) / (e^{cbar H/ell} - 1)), written to avoid overflow.
    x, y = H / ell, cbar * H / ell
    log_a = x + np.log1p(-np.exp(y - x)) - (y + np.log1p(-np.exp(-y)))
    z0 = ell * log_a
    return 0.5 * (1.0 + np.tanh((z - z0) / (2.0 * ell)))


def bernoulli(x):
    """B(x) = x / (e^x - 1), with its series near 0 (where the quotient loses all digits)."""
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = np.abs(x) < 1e-3
    xs = x[small]
    out[small] = 1.0 - xs / 2.0 + xs * xs / 12.0
    xl = x[~small]
    out[~small] = xl / np.expm1(xl)
    return out


class AnchorMOL:
    """Right-hand side of the finite-volume semi-discretisation on a uniform grid of n cells.

    Face flux between cells i and j = i+1 (continuum/flux.hpp, the granseg scheme):
        J = (D/h) [B(-P) c_i (1 - c_j) - B(P) c_j (1 - c_i)],   P = q h / D,
    with q and D at the face. J = 0 exactly when logit(c_j) - logit(c_i) = P, so for the anchor
    (uniform q/D, symmetric mass) the discrete steady state is the exact logistic at the cell
    centres and the error left at t_end is the time integrator's. Zero flux through both walls.
    """

    def __init__(self, n, p=ANCHOR):
        self.n = n
        self.p = p
        self.h = p["H"] / n
        self.z = (np.arange(n) + 0.5) * self.h
        faces = np.arange(1, n) * self.h
        g = shear_rate(faces, p)
        self.q_face = p["S"] * g
        self.d_face = p["A"] * g * p["dbar"] ** 2
        self.nfev = 0

    def face_flux(self, c):
        ci, cj = c[:-1], c[1:]
        peclet = self.q_face * self.h / self.d_face
        b = bernoulli(peclet)
        return (self.d_face / self.h) * ((b + peclet) * ci * (1.0 - cj) - b * cj * (1.0 - ci))

    def rhs(self, _t, c):
        self.nfev += 1
        flux = self.face_flux(c)
        dcdt = np.empty_like(c)
        dcdt[0] = -flux[0]
        dcdt[1:-1] = flux[:-1] - flux[1:]
        dcdt[-1] = flux[-1]
        return dcdt / self.h

    def sparsity(self):
        return diags([np.ones(self.n - 1), np.ones(self.n), np.ones(self.n - 1)], [-1, 0, 1], format="csc")

    def inverse_start(self):
        return np.where(self.z < self.p["c_mean"] * self.p["H"], 1.0, 0.0)


def solve(n, rtol, atol=None, p=ANCHOR):
    """Integrates the anchor to t_end; returns dict(error, wall, nfev, njev, nlu, success)."""
    mol = AnchorMOL(n, p)
    c0 = mol.inverse_start()
    atol = rtol * 1e-2 if atol is None else atol
    start = time.perf_counter()
    sol = solve_ivp(mol.rhs, (0.0, p["t_end"]), c0, method="BDF", rtol=rtol, atol=atol,
                    jac_sparsity=mol.sparsity(), t_eval=[p["t_end"]])
    wall = time.perf_counter() - start
    c = sol.y[:, -1] if sol.success else np.full(n, np.nan)
    error = float(np.sqrt(np.mean((c - exact_logistic(mol.z, p)) ** 2)))
    mass_drift = float(abs(c.sum() * mol.h - p["c_mean"] * p["H"]) / (p["c_mean"] * p["H"]))
    return dict(solver="scipy_bdf", cells=n, rtol=rtol, atol=atol, error=error, wall=wall,
                nfev=int(sol.nfev), njev=int(sol.njev), nlu=int(sol.nlu), success=bool(sol.success),
                mass_drift=mass_drift)


if __name__ == "__main__":
    for n in (100, 200, 400):
        for rtol in (1e-6, 1e-8):
            r = solve(n, rtol)
            print(f"cells {n:5d} rtol {rtol:.0e}: RMS {r['error']:.3e}  wall {r['wall']:.3f} s  "
                  f"nfev {r['nfev']}  njev {r['njev']}  mass drift {r['mass_drift']:.1e}")

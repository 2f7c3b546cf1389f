"""The anchor problem solved the way a user would without granseg: SciPy method of lines.

Both variants integrate the same conservative finite-volume semi-discretisation on a uniform grid
of cell averages with zero flux through both walls, with solve_ivp(method="BDF") and a tridiagonal
jac_sparsity (SciPy then estimates the Jacobian by grouped finite differences, 3 extra right-hand
sides per estimate). They differ only in the face flux:

  * "textbook": what a user writes from F = q c (1 - c) - D dc/dz: the advective flux from the
    arithmetic face value c_f = (c_i + c_j)/2 and the diffusive flux D (c_j - c_i)/h (central,
    second order; the cell Peclet number q h / D = h / ell stays below 2 on every grid used, so it
    does not oscillate). Its discrete steady state differs from the exact logistic by O(h^2):
    `python3 scipy_reference.py --order` checks the observed order on the exact discrete steady
    state (computed face by face below, no time integration). This is the issue's reference.
  * "same_flux": granseg's own exponentially fitted (Scharfetter-Gummel) flux, whose discrete
    steady state on this problem is the exact logistic at the cell centres; it compares the time
    integrators alone, and SciPy inherits granseg's spatial accuracy from it.

Anchor (issue 2): H = 25, c_mean = 0.5, q = S gdot, D = A gdot dbar^2 with S = 0.1, A = 0.042,
dbar = 1.25 fixed, gdot = 0.5 exp(-z/3) + 1e-3, inverse start (c = 1 below H/2, 0 above),
integrated to t = 1e8; error = RMS at the cell centres against the exact logistic with
ell = A dbar^2 / S (q/D is uniform, gdot cancels).
"""
import argparse
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import diags

ANCHOR = dict(H=25.0, c_mean=0.5, S=0.1, A=0.042, dbar=1.25, gamma0=0.5, length=3.0, floor=1e-3,
              t_end=1e8)
SCHEMES = ("textbook", "same_flux")


def shear_rate(z, p=ANCHOR):
    return p["gamma0"] * np.exp(-z / p["length"]) + p["floor"]


def ell_of(p=ANCHOR):
    return p["A"] * p["dbar"] ** 2 / p["S"]


def exact_logistic(z, p=ANCHOR):
    """Steady state for uniform q/D = 1/ell: c = 1 / (1 + exp(-(z - z0)/ell)), z0 from the mass."""
    ell = ell_of(p)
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

    Face flux between cells i and j = i+1, with q and D at the face:
      same_flux: J = (D/h) [B(-P) c_i (1 - c_j) - B(P) c_j (1 - c_i)],  P = q h / D
                 (continuum/flux.hpp; J = 0 exactly when logit(c_j) - logit(c_i) = P);
      textbook:  J = q c_f (1 - c_f) - D (c_j - c_i) / h,  c_f = (c_i + c_j) / 2.
    """

    def __init__(self, n, scheme="textbook", p=ANCHOR):
        if scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
        self.n = n
        self.p = p
        self.scheme = scheme
        self.h = p["H"] / n
        self.z = (np.arange(n) + 0.5) * self.h
        faces = np.arange(1, n) * self.h
        g = shear_rate(faces, p)
        self.q_face = p["S"] * g
        self.d_face = p["A"] * g * p["dbar"] ** 2
        peclet = self.q_face * self.h / self.d_face
        b = bernoulli(peclet)
        self.a_fitted = (self.d_face / self.h) * (b + peclet)  # (D/h) B(-P)
        self.b_fitted = (self.d_face / self.h) * b              # (D/h) B(P)
        self.g_face = self.d_face / self.h
        self.nfev = 0
        self.njev_analytic = 0

    def face_flux(self, c):
        ci, cj = c[:-1], c[1:]
        if self.scheme == "same_flux":
            return self.a_fitted * ci * (1.0 - cj) - self.b_fitted * cj * (1.0 - ci)
        cf = 0.5 * (ci + cj)
        return self.q_face * cf * (1.0 - cf) - self.g_face * (cj - ci)

    def rhs(self, _t, c):
        self.nfev += 1
        flux = self.face_flux(c)
        dcdt = np.empty_like(c)
        dcdt[0] = -flux[0]
        dcdt[1:-1] = flux[:-1] - flux[1:]
        dcdt[-1] = flux[-1]
        return dcdt / self.h

    def face_derivatives(self, c):
        """dJ_f/dc_i and dJ_f/dc_j at every interior face (the flux is a polynomial in c_i, c_j)."""
        ci, cj = c[:-1], c[1:]
        if self.scheme == "same_flux":
            return (self.a_fitted * (1.0 - cj) + self.b_fitted * cj,
                    -self.a_fitted * ci - self.b_fitted * (1.0 - ci))
        advective = 0.5 * self.q_face * (1.0 - (ci + cj))
        return advective + self.g_face, advective - self.g_face

    def jacobian_bands(self, c):
        """The analytic tridiagonal Jacobian as (lower, diag, upper) of d(dc_i/dt)/dc_j."""
        d_i, d_j = self.face_derivatives(c)
        diag = np.zeros(self.n)
        diag[:-1] -= d_i
        diag[1:] += d_j
        return d_i / self.h, diag / self.h, -d_j / self.h  # lower[i-1] = d(dc_i)/dc_{i-1}, upper[i] = d(dc_i)/dc_{i+1}

    def jacobian_sparse(self, _t, c):
        self.njev_analytic += 1
        lower, diag, upper = self.jacobian_bands(c)
        return diags([lower, diag, upper], [-1, 0, 1], format="csc")

    def jacobian_packed(self, _t, c):
        """LSODA's banded layout (lband = uband = 1): row 0 upper, row 1 diagonal, row 2 lower.

        SciPy 1.10's LSODA wrapper passes the array straight to the Fortran routine, whose band
        storage has lband + 2 uband + 1 rows (the extra rows are LU fill-in space): the documented
        lband + uband + 1 rows are refused with a bare ValueError, so a fourth, zero row is added.
        """
        self.njev_analytic += 1
        lower, diag, upper = self.jacobian_bands(c)
        packed = np.zeros((4, self.n))
        packed[0, 1:] = upper
        packed[1] = diag
        packed[2, :-1] = lower
        return packed

    def sparsity(self):
        return diags([np.ones(self.n - 1), np.ones(self.n), np.ones(self.n - 1)], [-1, 0, 1], format="csc")

    def inverse_start(self):
        return np.where(self.z < self.p["c_mean"] * self.p["H"], 1.0, 0.0)


def solve(n, rtol, atol=None, scheme="textbook", p=ANCHOR):
    """Integrates the anchor to t_end; returns dict(error, wall, nfev, njev, nlu, success)."""
    mol = AnchorMOL(n, scheme, p)
    c0 = mol.inverse_start()
    atol = rtol * 1e-2 if atol is None else atol
    start = time.perf_counter()
    sol = solve_ivp(mol.rhs, (0.0, p["t_end"]), c0, method="BDF", rtol=rtol, atol=atol,
                    jac_sparsity=mol.sparsity(), t_eval=[p["t_end"]])
    wall = time.perf_counter() - start
    if sol.success:
        c = sol.y[:, -1]
        error = float(np.sqrt(np.mean((c - exact_logistic(mol.z, p)) ** 2)))
        mass_drift = float(abs(c.sum() * mol.h - p["c_mean"] * p["H"]) / (p["c_mean"] * p["H"]))
    else:  # reported as a failure, never as a number
        error = mass_drift = None
    return dict(solver="scipy_bdf_" + scheme, scheme=scheme, cells=n, rtol=rtol, atol=atol, error=error, wall=wall,
                nfev=int(sol.nfev), njev=int(sol.njev), nlu=int(sol.nlu), success=bool(sol.success),
                message=None if sol.success else str(sol.message), mass_drift=mass_drift)


def solve_transient(n, rtol, atol, times, scheme="textbook", method="BDF", jacobian="sparsity", p=ANCHOR):
    """Integrates the anchor from the inverse start to max(times); the profiles at `times`.

    method: BDF, Radau or LSODA; jacobian: "sparsity" (SciPy's grouped finite differences on the
    tridiagonal pattern; LSODA: its own banded differences, lband = uband = 1) or "analytic" (the
    exact tridiagonal Jacobian, sparse for BDF/Radau, packed banded for LSODA).
    Returns dict(profiles [len(times)][n] or None, wall, cpu, nfev, njev, success, message).
    """
    mol = AnchorMOL(n, scheme, p)
    c0 = mol.inverse_start()
    options = dict(method=method, rtol=rtol, atol=atol, t_eval=list(times))
    if method == "LSODA":
        options.update(lband=1, uband=1)
        if jacobian == "analytic":
            options["jac"] = mol.jacobian_packed
    elif jacobian == "analytic":
        options["jac"] = mol.jacobian_sparse
    else:
        options["jac_sparsity"] = mol.sparsity()
    cpu0, start = time.process_time(), time.perf_counter()
    sol = solve_ivp(mol.rhs, (0.0, max(times)), c0, **options)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu0
    ok = bool(sol.success) and sol.y.shape[1] == len(times) and bool(np.all(np.isfinite(sol.y)))
    return dict(solver=f"scipy_{method}_{scheme}_{jacobian}", scheme=scheme, method=method, jacobian=jacobian,
                cells=n, rtol=rtol, atol=atol, profiles=sol.y.T.copy() if ok else None, z=mol.z, wall=wall, cpu=cpu,
                nfev=int(sol.nfev), njev=int(sol.njev) + mol.njev_analytic, success=ok,
                message=None if ok else str(sol.message))


def textbook_steady_state(n, p=ANCHOR):
    """The exact discrete steady state of the textbook scheme, without time stepping.

    At steady state every face flux is zero (zero-flux walls), q c_f (1 - c_f) = (D/h)(c_j - c_i),
    which for c_j is a quadratic in c_f = (c_i + c_j)/2: c_f^2 + (2k - 1) c_f - 2 k c_i = 0 with
    k = D / (q h) = ell / h; its positive root (written without cancellation) gives c_j from c_i.
    The bottom value c_0 is then set by bisection (in log c_0) so that h sum c_i = c_mean H.
    """
    mol = AnchorMOL(n, "textbook", p)
    k = mol.d_face / (mol.q_face * mol.h)
    b = 2.0 * k - 1.0

    def profile(log_c0):
        c = np.empty(n)
        c[0] = np.exp(log_c0)
        for f in range(n - 1):
            disc = np.sqrt(b[f] * b[f] + 8.0 * k[f] * c[f])
            cf = 4.0 * k[f] * c[f] / (b[f] + disc) if b[f] > 0.0 else 0.5 * (disc - b[f])
            c[f + 1] = 2.0 * cf - c[f]
        return c

    target = p["c_mean"] * p["H"]
    lo, hi = -745.0, 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        c = profile(mid)
        if np.all(np.isfinite(c)) and c.max() <= 1.0 and c.sum() * mol.h < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    c = profile(lo)
    return mol.z, c


def textbook_order(cells=(50, 100, 200, 400, 800, 1600, 3200), p=ANCHOR):
    """RMS error of the textbook scheme's discrete steady state and the observed order per doubling."""
    rows = []
    for n in cells:
        z, c = textbook_steady_state(n, p)
        rows.append(dict(cells=n, h=p["H"] / n, steady_error=float(np.sqrt(np.mean((c - exact_logistic(z, p)) ** 2)))))
    for a, b in zip(rows, rows[1:]):
        b["order"] = float(np.log2(a["steady_error"] / b["steady_error"]))
    return rows


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--order", action="store_true", help="observed order of the textbook scheme's steady state")
    args = parser.parse_args(argv)
    if args.order:
        print(f"{'cells':>6} {'h':>8} {'steady RMS error':>17} {'order':>6}")
        for r in textbook_order():
            print(f"{r['cells']:>6} {r['h']:>8.4f} {r['steady_error']:>17.3e} {r.get('order', float('nan')):>6.2f}")
        return 0
    for scheme in SCHEMES:
        for n in (100, 400):
            for rtol in (1e-6, 1e-8):
                r = solve(n, rtol, scheme=scheme)
                print(f"{scheme:>9} cells {n:5d} rtol {rtol:.0e}: RMS {r['error']:.3e}  wall {r['wall']:.3f} s  "
                      f"nfev {r['nfev']}  njev {r['njev']}  mass drift {r['mass_drift']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

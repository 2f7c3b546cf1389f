#!/usr/bin/python3
"""Why the steady profile predicted from a short start misses the DEM's: the steady balance.

Usage: /usr/bin/python3 bench/steady/diagnose.py OUT/<case> [--markdown FILE] [--layers Z0,Z1,...]

The layers are [Z0, Z1], [Z1, Z2], ... in d_S from the bottom (default 0.5,2.5,4.5,6.5,7.7: the 8 d
bed; a deeper bed is given its own, to its top).

The folder is one case of bench/steady/run_ladder.sh (dem.h5, closure_f*.json, compare_f*.h5).
At steady state the depth flux of large grains vanishes, q c (1 - c) = D dc/dz, so
    q/D = d logit(c)/dz,
and the mean of q/D over a layer [z1, z2] is exactly (logit c(z2) - logit c(z1)) / (z2 - z1).
That is computed for the DEM's steady profile (errors from its batch-mean standard errors at the
two ends) and for every law's predicted steady profile (compare --steady, the same operator on
the continuum cells), so the two are held against each other without re-implementing any law.

Then what moved between the fit window and the steady window:
  - the kinematics (mean DEM profiles of |gdot|, T, phi, and gdot/sqrt(T), the q/D of the
    shear-rate law with the temperature diffusion law, up to S/B), per layer;
  - the diffusivity, from the stored displacement sums (the same var(dz) = 2 D tau + b fit as
    calibration/dem_profiles.cpp) in each window, and B = D / (dbar sqrt(T)) per layer;
  - for the one-term laws (shear_rate, temperature) the segregation velocity the steady DEM
    implies, q_DEM = (q/D)_DEM D_late, against the law's q with its start parameters on the
    late kinematics: is it q or D that is off?
"""
import argparse
import glob
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from markdown_out import emit  # noqa: E402

LAYERS = [(0.5, 2.5), (2.5, 4.5), (4.5, 6.5), (6.5, 7.7)]  # replaced by --layers


def parse_layers(text):
    edges = [float(v) for v in text.split(",")]
    if len(edges) < 2 or any(b <= a for a, b in zip(edges, edges[1:])):
        fail(f"--layers {text}: give two or more increasing heights")
    return list(zip(edges, edges[1:]))


def fail(message):
    print(f"diagnose: {message}", file=sys.stderr)
    sys.exit(2)


def logit(c):
    c = np.clip(c, 1e-4, 1 - 1e-4)
    return np.log(c / (1 - c))


def layer_ratio(z, c, se=None):
    """Mean q/D over each layer, with its error when se is given."""
    out = []
    for z1, z2 in LAYERS:
        c1, c2 = np.interp(z1, z, c), np.interp(z2, z, c)
        r = (logit(c2) - logit(c1)) / (z2 - z1)
        if se is None:
            out.append((r, math.nan))
            continue
        s1, s2 = np.interp(z1, z, se) / (c1 * (1 - c1)), np.interp(z2, z, se) / (c2 * (1 - c2))
        out.append((r, math.hypot(s1, s2) / (z2 - z1)))
    return out


def layer_mean(z, f):
    return [float(np.mean(f[(z >= z1) & (z < z2)])) for z1, z2 in LAYERS]


def profile_windows(h5, z_offset, t_fit, dx_window):
    """Mean DEM profiles over the fit window (t <= t_fit) and the steady window (dx in dx_window)."""
    z = np.asarray(h5["observables/profiles/z"][()]) - z_offset
    t = np.asarray(h5["observables/profiles/c/time"][()])
    ts, dxs = np.asarray(h5["observables/scalars/dx/time"][()]), np.asarray(h5["observables/scalars/dx/value"][()])
    dx = np.interp(t, ts, dxs)
    early = t <= t_fit * (1 + 1e-9)
    late = (dx >= dx_window[0]) & (dx <= dx_window[1])
    fields = {}
    for name in ("shear_rate", "T", "phi", "c"):
        v = np.asarray(h5[f"observables/profiles/{name}/value"][()])
        if name == "shear_rate":
            v = np.abs(v)
        fields[name] = (v[early].mean(axis=0), v[late].mean(axis=0))
    return z, fields


def diffusion_window(h5, z_offset, t_lo, t_hi):
    """D per displacement bin from the sums of the records in (t_lo, t_hi] (dem_profiles.cpp)."""
    base = "observables/displacements"
    z = np.asarray(h5[base + "/z"][()]) - z_offset
    lag = np.asarray(h5[base + "/lag_time"][()])
    t = np.asarray(h5[base + "/count/time"][()])
    sel = (t > t_lo) & (t <= t_hi * (1 + 1e-9))
    n = np.asarray(h5[base + "/count/value"][()])[sel].sum(axis=0)
    s1 = np.asarray(h5[base + "/sum_dz/value"][()])[sel].sum(axis=0)
    s2 = np.asarray(h5[base + "/sum_dz2/value"][()])[sel].sum(axis=0)
    D = np.full(len(z), math.nan)
    for b in range(len(z)):
        X, y = [], []
        for l in range(len(lag)):
            tot = n[:, l, b].sum()
            if tot < 30:
                break
            scatter = sum(s2[sp, l, b] - s1[sp, l, b] ** 2 / n[sp, l, b] for sp in range(2) if n[sp, l, b] >= 2)
            X.append([2 * lag[l], 1.0])
            y.append(scatter / tot)
        if len(y) >= 3:
            D[b] = np.linalg.lstsq(np.array(X), np.array(y), rcond=None)[0][0]
    return z, D, int(sel.sum())


def fmt(v, e=math.nan, digits=3):
    return f"{v:.{digits}f}" if not math.isfinite(e) else f"{v:.{digits}f} +- {e:.{digits}f}"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder")
    parser.add_argument("--markdown")
    parser.add_argument("--layers", help="layer edges in d_S from the bottom, e.g. 0.5,2.5,4.5,6.5,7.7")
    args = parser.parse_args(argv)
    if args.layers:
        LAYERS[:] = parse_layers(args.layers)
    import h5py

    folder = args.folder
    dem_path = os.path.join(folder, "dem.h5")
    compares = sorted(glob.glob(os.path.join(folder, "compare_f*.h5")))
    if not os.path.exists(dem_path) or not compares:
        fail(f"{folder}: needs dem.h5 and compare_f*.h5 (bench/steady/run_ladder.sh)")
    L = [f"## {os.path.basename(os.path.abspath(folder))}", ""]
    head = "| layer z (d_S) | " + " | ".join(f"{a:.1f}-{b:.1f}" for a, b in LAYERS) + " |"
    sep = "|---|" + "---|" * len(LAYERS)
    h5 = h5py.File(dem_path, "r")
    dx_window = (float(h5["steady/window_start"][()]), float(h5["steady/window_end"][()]))
    ts, dxs = np.asarray(h5["observables/scalars/dx/time"][()]), np.asarray(h5["observables/scalars/dx/value"][()])
    t_window = tuple(np.interp(dx_window, dxs, ts))
    L += [f"Steady window dx = {dx_window[0]:.0f} .. {dx_window[1]:.0f} d_S. Mean q/D = d logit(c)/dz per layer "
          "(1/d_S), DEM steady profile against each law's predicted steady profile:", ""]
    for path in compares:
        f = path.rsplit("_f", 1)[1][:-3]
        with h5py.File(path, "r") as cmp:
            g = cmp["comparison/steady"]
            pref = cmp["comparison"].attrs.get("preferred", "")
            pref = pref.decode() if isinstance(pref, bytes) else pref
            z = np.asarray(g["z"][()])
            dem = layer_ratio(z, np.asarray(g["dem/c"][()]), np.asarray(g["dem/c_error"][()]))
            L += [f"f = {f} (preferred by AIC: {pref}):", "", head + " steady RMS | SI err |", sep + "---|---|"]
            L.append("| DEM | " + " | ".join(fmt(r, e, 2) for r, e in dem) + " | | |")
            for law in g["laws"].keys():
                e = g["laws/" + law]
                r = layer_ratio(z, np.asarray(e["c"][()]))
                rel = " | ".join(f"{rr:.2f} ({100 * (rr / d[0] - 1):+.0f} %)" for (rr, _), d in zip(r, dem))
                L.append(f"| {law}{' *' if law == pref else ''} | {rel} | {float(e['rms'][()]):.4f} | "
                         f"{100 * float(e['SI_error'][()]):+.1f} % |")
            L.append("")
    # Kinematics and diffusion, fit window against the steady window, for each fraction.
    closures = sorted(glob.glob(os.path.join(folder, "closure_f*.json")))
    L += ["Kinematic drift: mean DEM profiles over the fit window (first f) and over the steady window, per layer; "
          "D from the displacement sums of each window (var(dz) = 2 D tau + b); B = D / (dbar sqrt(T)):", ""]
    L += [head, sep]
    for path in closures:
        f = path.rsplit("_f", 1)[1][:-5]
        cl = json.load(open(path))
        z_off = float(cl["fits"]["bed"]["z_offset_in_dem"])
        t_fit = float(cl["fits"]["fit_window"]["t_end"])
        R = float(cl["mixture"]["R"])
        z, fld = profile_windows(h5, z_off, t_fit, dx_window)
        zd, D_early, n_early = diffusion_window(h5, z_off, -1.0, t_fit)
        _, D_late, n_late = diffusion_window(h5, z_off, t_window[0], t_window[1])

        def on_disp(name, k):
            return np.interp(zd, z, fld[name][k])

        rows = {}
        for k, tag in ((0, "fit"), (1, "steady")):
            g_, T_ = fld["shear_rate"][k], fld["T"][k]
            rows[f"gdot ({tag})"] = layer_mean(z, g_)
            rows[f"sqrt T ({tag})"] = layer_mean(z, np.sqrt(T_))
            rows[f"gdot/sqrt T ({tag})"] = layer_mean(z, g_ / np.sqrt(np.maximum(T_, 1e-12)))
            rows[f"phi ({tag})"] = layer_mean(z, fld["phi"][k])
            Dk = D_early if k == 0 else D_late
            dbar = 1 + (R - 1) * on_disp("c", k)
            rows[f"D MSD ({tag})"] = layer_mean(zd, Dk)
            rows[f"B = D/(dbar sqrt T) ({tag})"] = layer_mean(zd, Dk / (dbar * np.sqrt(on_disp("T", k))))
        L.append(f"| **f = {f}** (fit t <= {t_fit:.0f}; {n_early} / {n_late} displacement records) |" +
                 " |" * len(LAYERS))
        for name, vals in rows.items():
            L.append(f"| {name} | " + " | ".join(f"{v:.4g}" for v in vals) + " |")
        # q or D? For the one-term laws: the q the steady DEM implies on the late kinematics.
        cmp_path = os.path.join(folder, f"compare_f{f}.h5")
        with h5py.File(cmp_path, "r") as cmp:
            g = cmp["comparison/steady"]
            zc = np.asarray(g["z"][()])
            dem = [r for r, _ in layer_ratio(zc, np.asarray(g["dem/c"][()]), np.asarray(g["dem/c_error"][()]))]
        D_late_layer = rows["D MSD (steady)"]
        q_dem = [r * d for r, d in zip(dem, D_late_layer)]
        L.append("| q_DEM = (q/D)_DEM D_MSD(steady) | " + " | ".join(f"{v:.4g}" for v in q_dem) + " |")
        B = cl["diffusion"]["parameters"].get("B", {}).get("value", math.nan)
        dbar_l = layer_mean(z, 1 + (R - 1) * fld["c"][1])
        D_law = [B * db * st for db, st in zip(dbar_l, rows["sqrt T (steady)"])]
        L.append(f"| D law (B = {B:.4f} of the start, steady T) | " + " | ".join(f"{v:.4g}" for v in D_law) + " |")
        for law, key, kin in (("shear_rate", "S", "gdot (steady)"), ("temperature", "S_T", "sqrt T (steady)")):
            cand = cl["fits"]["candidates"].get(law)
            if not cand:
                continue
            p = cand["values_used"][key]
            L.append(f"| q {law} ({key} = {p:.4f} of the start, steady kinematics) | " +
                     " | ".join(f"{p * v:.4g}" for v in rows[kin]) + " |")
    emit(L, args.markdown, "a")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

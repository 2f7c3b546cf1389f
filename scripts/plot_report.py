#!/usr/bin/python3
"""Every PNG of a `granseg run` report folder, made from the HDF5 files in it.

Usage: /usr/bin/python3 scripts/plot_report.py REPORT_DIR [--out-dir DIR]

Reads (all written by `granseg run`):
  dem.h5         the DEM output: /observables/profiles/z and /observables/profiles/<field>/{time,value}
                 for c, vx, phi, T, I; the bottom wall speed U from /parameters/case (dem/walls/velocity)
  continuum.h5   the prediction of the preferred law: /observables/profiles/{z, c/{time,value}}
  comparison.h5  the comparison on the continuum cells at the DEM output times:
                   /comparison/{z, time, dx, fit_end_time}, /comparison/dem/{c, SI},
                   /comparison/candidates/<law>/{c, SI, rms}  (attribute "preferred" on /comparison)
                   /comparison/steady/{z, dem/{c, c_error, dx, SI_series, window_start, window_end},
                     laws/<law>/{c, band, total_band, dx, SI_series}, average/{the same}}  (when steady)
                   /fits/<name>/{x, y, model} with attributes x_label, y_label, title
Writes into REPORT_DIR (or DIR):
  cl_maps.png         C_L(dx, z) of the DEM and of the continuum side by side (seed paper's evolution figures)
  si.png              SI(dx) of the DEM and of every candidate law, the fit window marked
  final_profiles.png  C_L(z) at the start, the end of the fit window and the last DEM time
  kinematics.png      time-averaged v_x/U, phi, T and I against z from the DEM
  fits.png            each fitted law against the data it was fitted to
  steady.png          (when comparison.h5 holds /comparison/steady) the DEM's steady C_L(z) with error
                      bars against the preferred law's and the law average's steady profiles, each with
                      its 2-sigma parameter band and, lighter around it, its whole band (the other laws
                      as thin lines), and SI(dx) of the DEM against the predicted transients over the run
A missing or malformed file ends the script with one message on stderr and exit status 2; no
PNG is written then (everything is read and checked before the first plot).
"""
import argparse
import json
import math
import os
import sys

import numpy as np


class BadReport(Exception):
    """A report file is missing or malformed; the message names the file and the dataset."""


def open_h5(path):
    import h5py

    if not os.path.exists(path):
        raise BadReport(f"{path}: no such file")
    try:
        return h5py.File(path, "r")
    except OSError as err:
        raise BadReport(f"{path}: not an HDF5 file ({err})")


def dataset(h5, path, ndim=None, finite=True):
    if path not in h5:
        raise BadReport(f"{h5.filename}: missing dataset {path}")
    try:
        values = np.asarray(h5[path][()], dtype=float)
    except (TypeError, ValueError) as err:
        raise BadReport(f"{h5.filename}: {path} is not numeric ({err})")
    if ndim is not None and values.ndim != ndim:
        raise BadReport(f"{h5.filename}: {path} has {values.ndim} dimension(s), expected {ndim}")
    if finite and not np.all(np.isfinite(values)):
        raise BadReport(f"{h5.filename}: {path} holds {int(np.count_nonzero(~np.isfinite(values)))} non-finite value(s)")
    return values


def text_attribute(h5, path, name, fallback=""):
    if path not in h5 or name not in h5[path].attrs:
        return fallback
    raw = h5[path].attrs[name]
    return raw.decode() if isinstance(raw, bytes) else str(raw)


def profile_series(h5, field, nz):
    base = f"/observables/profiles/{field}"
    t = dataset(h5, base + "/time").reshape(-1)
    v = dataset(h5, base + "/value")
    if v.ndim == 1 and v.size == nz:
        v = v.reshape(1, -1)
    if v.ndim != 2 or v.shape != (t.size, nz):
        raise BadReport(f"{h5.filename}: {base}/value has shape {v.shape}, expected ({t.size}, {nz})")
    return t, v


def stamped_case(h5):
    if "/parameters/case" not in h5:
        return {}
    raw = h5["/parameters/case"][()]
    try:
        return json.loads(raw.decode() if isinstance(raw, bytes) else str(raw))
    except json.JSONDecodeError as err:
        raise BadReport(f"{h5.filename}: /parameters/case is not JSON ({err})")


def load_dem(path):
    with open_h5(path) as h5:
        z = dataset(h5, "/observables/profiles/z", ndim=1)
        fields = {}
        for name in ("c", "vx", "phi", "T", "I"):
            if name == "c" or f"/observables/profiles/{name}/value" in h5:
                fields[name] = profile_series(h5, name, z.size)
        case = stamped_case(h5)
    U = case.get("dem", {}).get("walls", {}).get("velocity", 2.0)
    if not (isinstance(U, (int, float)) and math.isfinite(U) and U > 0):
        raise BadReport(f"{path}: /parameters/case dem/walls/velocity is {U!r}, expected a number > 0")
    return {"z": z, "fields": fields, "U": float(U), "name": case.get("name", "")}


def load_continuum(path):
    with open_h5(path) as h5:
        z = dataset(h5, "/observables/profiles/z", ndim=1)
        t, c = profile_series(h5, "c", z.size)
    return {"z": z, "t": t, "c": c}


def steady_prediction(h5, base, nz):
    """One steady prediction: its profile with the parameter band and the whole band, its SI transient."""
    entry = {key: dataset(h5, f"{base}/{key}", ndim=1) for key in ("c", "band", "total_band", "dx", "SI_series")}
    for key in ("c", "band", "total_band"):
        if entry[key].size != nz:
            raise BadReport(f"{h5.filename}: {base}/{key} has {entry[key].size} values, expected {nz} (the cells)")
    if entry["dx"].size != entry["SI_series"].size:
        raise BadReport(f"{h5.filename}: {base}/dx and SI_series differ in length")
    return entry


def load_comparison(path):
    with open_h5(path) as h5:
        z = dataset(h5, "/comparison/z", ndim=1)
        t = dataset(h5, "/comparison/time", ndim=1)
        out = {
            "z": z,
            "t": t,
            "dx": dataset(h5, "/comparison/dx", ndim=1),
            "fit_end": float(dataset(h5, "/comparison/fit_end_time").reshape(-1)[0]),
            "dem_c": dataset(h5, "/comparison/dem/c", ndim=2),
            "dem_SI": dataset(h5, "/comparison/dem/SI", ndim=1),
            "preferred": text_attribute(h5, "/comparison", "preferred"),
            "z_offset": float(h5["/comparison"].attrs.get("z_offset_in_dem", 0.0)),
            "candidates": {},
            "fits": [],
        }
        if out["dem_c"].shape != (t.size, z.size) or out["dem_SI"].size != t.size or out["dx"].size != t.size:
            raise BadReport(f"{path}: /comparison/dem does not match /comparison/time x /comparison/z")
        if "/comparison/candidates" in h5:
            for law in sorted(h5["/comparison/candidates"].keys()):
                base = f"/comparison/candidates/{law}"
                c = dataset(h5, base + "/c", ndim=2)
                si = dataset(h5, base + "/SI", ndim=1)
                if c.shape != (t.size, z.size) or si.size != t.size:
                    raise BadReport(f"{path}: {base} does not match /comparison/time x /comparison/z")
                out["candidates"][law] = {"c": c, "SI": si}
        if "/comparison/steady" in h5:
            g = "/comparison/steady"
            steady = {"z": dataset(h5, g + "/z", ndim=1),
                      "dem_c": dataset(h5, g + "/dem/c", ndim=1),
                      "dem_c_error": dataset(h5, g + "/dem/c_error", ndim=1),
                      "dem_dx": dataset(h5, g + "/dem/dx", ndim=1),
                      "dem_SI": dataset(h5, g + "/dem/SI_series", ndim=1),
                      "window": (float(dataset(h5, g + "/dem/window_start").reshape(-1)[0]),
                                 float(dataset(h5, g + "/dem/window_end").reshape(-1)[0])),
                      "laws": {}}
            for law in sorted(h5[g + "/laws"].keys()):
                steady["laws"][law] = steady_prediction(h5, f"{g}/laws/{law}", steady["z"].size)
            # The law average is absent only when no law was identifiable (calibration/steady_comparison.hpp).
            steady["average"] = steady_prediction(h5, g + "/average", steady["z"].size) if g + "/average" in h5 else None
            out["steady"] = steady
        if "/fits" in h5:
            for name in sorted(h5["/fits"].keys()):
                base = f"/fits/{name}"
                x = dataset(h5, base + "/x", ndim=1)
                y = dataset(h5, base + "/y", ndim=1)
                model = dataset(h5, base + "/model", ndim=1)
                if not (x.size == y.size == model.size):
                    raise BadReport(f"{path}: {base}/x, y and model differ in length")
                out["fits"].append({
                    "name": name, "x": x, "y": y, "model": model,
                    "x_label": text_attribute(h5, base, "x_label", "x"),
                    "y_label": text_attribute(h5, base, "y_label", "y"),
                    "title": text_attribute(h5, base, "title", name),
                    "log_x": text_attribute(h5, base, "log_x", "no") == "yes",
                })
    return out


def save(plt, fig, path):
    """Every figure of the report: laid out, written at the report's resolution, closed."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def concentration_map(ax, dx, z, c, title):
    # Small particles dark red (c = 0), large dark blue (c = 1), light = mixed, as in the seed paper.
    mesh = ax.pcolormesh(dx, z, c.T, shading="nearest", cmap="RdBu", vmin=0.0, vmax=1.0)
    ax.set_xlabel("shear displacement dx = U t  [d_S]")
    ax.set_title(title)
    return mesh


def plot_maps(plt, dem, cmp, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    t_dem, c_dem = dem["fields"]["c"]
    # The DEM's own bins, shifted to the bed coordinates of the continuum (z = 0 at the bed bottom).
    concentration_map(axes[0], t_dem * dem["U"], dem["z"] - cmp["z_offset"], c_dem, "DEM  C_L/(C_L+C_S)")
    label = cmp["preferred"] or "continuum"
    mesh = concentration_map(axes[1], cmp["dx"], cmp["z"], cmp["candidates"][cmp["preferred"]]["c"]
                             if cmp["preferred"] in cmp["candidates"] else cmp["dem_c"], f"continuum ({label})")
    top = cmp["z"][-1] + 0.5 * (cmp["z"][-1] - cmp["z"][-2])
    for ax in axes:
        ax.axvline(cmp["fit_end"] * dem["U"], color="k", ls=":", lw=1)
        ax.set_ylim(0.0, top)
    axes[0].set_ylabel("height z  [d_S]")
    fig.colorbar(mesh, ax=axes, label="C_L", fraction=0.04)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_si(plt, cmp, U, path):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(cmp["dx"], cmp["dem_SI"], "k-", lw=2, label="DEM")
    for i, (law, cand) in enumerate(cmp["candidates"].items()):
        style = "-" if law == cmp["preferred"] else "--"
        ax.plot(cmp["dx"], cand["SI"], style, color=f"C{i}", label=law)
    ax.axvline(cmp["fit_end"] * U, color="0.5", ls=":", label="end of fit window")
    ax.set_xlabel("shear displacement dx = U t  [d_S]")
    ax.set_ylabel("SI = 2 (COM_L - COM_S) / H")
    ax.legend(fontsize=8)
    save(plt, fig, path)


def plot_final_profiles(plt, cmp, path):
    t = cmp["t"]
    fit_index = int(np.searchsorted(t, cmp["fit_end"], side="right")) - 1
    fit_index = min(max(fit_index, 0), t.size - 1)
    fig, ax = plt.subplots(figsize=(5.5, 6))
    ax.plot(cmp["dem_c"][0], cmp["z"], color="0.6", ls=":", label=f"DEM start (dx = {cmp['dx'][0]:.3g})")
    ax.plot(cmp["dem_c"][fit_index], cmp["z"], color="0.4", ls="--", label=f"DEM end of fit (dx = {cmp['dx'][fit_index]:.3g})")
    ax.plot(cmp["dem_c"][-1], cmp["z"], "k-", lw=2, label=f"DEM last (dx = {cmp['dx'][-1]:.3g})")
    for i, (law, cand) in enumerate(cmp["candidates"].items()):
        ax.plot(cand["c"][-1], cmp["z"], color=f"C{i}", ls="-" if law == cmp["preferred"] else "--", label=law)
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("C_L/(C_L+C_S)")
    ax.set_ylabel("height z  [d_S]")
    ax.legend(fontsize=7, loc="best")
    save(plt, fig, path)


def plot_kinematics(plt, dem, z_offset, top, path):
    panels = [("vx", "v_x / U", 1.0 / dem["U"], True), ("phi", "solid fraction phi", 1.0, False),
              ("T", "granular temperature T", 1.0, True), ("I", "inertial number I", 1.0, True)]
    fig, axes = plt.subplots(1, 4, figsize=(13, 4.5), sharey=True)
    z = dem["z"] - z_offset
    for ax, (field, label, scale, log_x) in zip(axes, panels):
        if field not in dem["fields"]:
            ax.text(0.5, 0.5, f"{field}: not in dem.h5", ha="center", transform=ax.transAxes)
            ax.set_xlabel(label)
            continue
        _, v = dem["fields"][field]
        mean = v.mean(axis=0) * scale
        ax.plot(mean, z, "k-")
        if log_x and np.any(mean > 0):
            ax.set_xscale("log")
            positive = mean[mean > 0]
            ax.set_xlim(max(positive.min(), positive.max() * 1e-5), positive.max() * 2)
        ax.set_xlabel(label)
    axes[0].set_ylabel("height z above the bed bottom  [d_S]")
    axes[0].set_ylim(min(0.0, z[0]), top)
    fig.suptitle("DEM kinematic profiles, averaged over the run")
    save(plt, fig, path)


def plot_fits(plt, fits, path):
    n = max(len(fits), 1)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows), squeeze=False)
    for ax in axes.flat[len(fits):]:
        ax.axis("off")
    if not fits:
        axes[0][0].text(0.5, 0.5, "no fitted law with data", ha="center", transform=axes[0][0].transAxes)
    for ax, fit in zip(axes.flat, fits):
        order = np.argsort(fit["x"])
        ax.plot(fit["x"], fit["y"], "o", ms=3, color="C0", label="data")
        ax.plot(fit["x"][order], fit["model"][order], "-", color="C3", label="fit")
        if fit["log_x"] and np.all(fit["x"] > 0):
            ax.set_xscale("log")
        ax.set_xlabel(fit["x_label"])
        ax.set_ylabel(fit["y_label"])
        ax.set_title(fit["title"], fontsize=9)
        ax.legend(fontsize=7)
    save(plt, fig, path)


def steady_band(ax, z, entry, color, label):
    """A prediction's line, its parameter band and, lighter and around it, its whole band."""
    ax.fill_betweenx(z, np.clip(entry["c"] - entry["total_band"], 0, 1), np.clip(entry["c"] + entry["total_band"], 0, 1),
                     color=color, alpha=0.12, lw=0, label=f"{label}: whole band")
    ax.fill_betweenx(z, np.clip(entry["c"] - entry["band"], 0, 1), np.clip(entry["c"] + entry["band"], 0, 1),
                     color=color, alpha=0.3, lw=0, label=f"{label}: parameter band")
    ax.plot(entry["c"], z, "-", color=color, lw=1.6, label=label)


def plot_steady(plt, cmp, path):
    # The headline predictions (the preferred law, the law average) with both bands; the other
    # candidates as thin lines, so that the bands stay readable.
    s = cmp["steady"]
    preferred = cmp["preferred"] if cmp["preferred"] in s["laws"] else None
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.8))
    ax.errorbar(s["dem_c"], s["z"], xerr=2 * s["dem_c_error"], fmt="k.", ms=3, elinewidth=0.6,
                label="DEM steady (2 SE)")
    others = [law for law in s["laws"] if law != preferred]
    for i, law in enumerate(others):
        ax.plot(s["laws"][law]["c"], s["z"], ":", color=f"C{2 + i % 8}", lw=0.9, label=law)
    if preferred:
        steady_band(ax, s["z"], s["laws"][preferred], "C0", f"{preferred} (preferred)")
    if s["average"] is not None:
        steady_band(ax, s["z"], s["average"], "C1", "law average")
    ax.set_xlabel("C_L"); ax.set_ylabel("z / d_S"); ax.set_xlim(0, 1)
    ax.set_title("steady profiles (2-sigma bands)")
    ax.legend(fontsize=6)
    bx.plot(s["dem_dx"], s["dem_SI"], "k-", lw=0.8, label="DEM")
    bx.axvspan(s["window"][0], s["window"][1], color="0.9", label="DEM steady window")
    for i, law in enumerate(others):
        bx.plot(s["laws"][law]["dx"], s["laws"][law]["SI_series"], ":", color=f"C{2 + i % 8}", lw=0.9, label=law)
    if preferred:
        bx.plot(s["laws"][preferred]["dx"], s["laws"][preferred]["SI_series"], "-", color="C0", lw=1.4,
                label=f"{preferred} (preferred)")
    if s["average"] is not None:
        bx.plot(s["average"]["dx"], s["average"]["SI_series"], "-", color="C1", lw=1.4, label="law average")
    bx.set_xlabel("shear displacement dx / d_S"); bx.set_ylabel("SI"); bx.set_title("SI(dx), DEM and predicted")
    bx.legend(fontsize=7)
    save(plt, fig, path)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("report", help="report folder written by granseg run")
    parser.add_argument("--out-dir", help="folder for the PNGs (default: the report folder)")
    args = parser.parse_args(argv)
    folder = args.report
    out = args.out_dir or folder
    try:
        if not os.path.isdir(folder):
            raise BadReport(f"{folder}: not a folder")
        if not os.path.isdir(out):
            raise BadReport(f"{out}: output folder does not exist")
        dem = load_dem(os.path.join(folder, "dem.h5"))
        load_continuum(os.path.join(folder, "continuum.h5"))
        cmp = load_comparison(os.path.join(folder, "comparison.h5"))
        if not cmp["candidates"]:
            raise BadReport(f"{os.path.join(folder, 'comparison.h5')}: no candidate law under /comparison/candidates")
    except BadReport as err:
        print(f"plot_report: {err}", file=sys.stderr)
        return 2

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for name, make in (("cl_maps.png", lambda p: plot_maps(plt, dem, cmp, p)),
                       ("si.png", lambda p: plot_si(plt, cmp, dem["U"], p)),
                       ("final_profiles.png", lambda p: plot_final_profiles(plt, cmp, p)),
                       ("kinematics.png", lambda p: plot_kinematics(plt, dem, cmp["z_offset"], cmp["z"][-1] * 1.05, p)),
                       ("fits.png", lambda p: plot_fits(plt, cmp["fits"], p)),
                       ("steady.png", lambda p: plot_steady(plt, cmp, p))):
        if name == "steady.png" and "steady" not in cmp:
            continue
        path = os.path.join(out, name)
        make(path)
        written.append(path)
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/python3
"""Plots of one granseg continuum output (HDF5): the c(z, t) map, SI(t) and the final profile.

Usage: /usr/bin/python3 scripts/plot_continuum.py OUT.h5 [--out-dir DIR] [--prefix NAME]

Writes <prefix>_map.png, <prefix>_si.png and <prefix>_profile.png next to OUT.h5 (or in DIR);
<prefix> defaults to the file name without .h5. A file that is missing, not HDF5, lacks the
datasets of the continuum layout or holds non-finite values ends the script with one message on
stderr and exit status 2, and no PNG is written.

Layout read (docs/formats.md, section 4):
  /observables/profiles/z                 cell centres [N]
  /observables/profiles/c/time            output times [T]
  /observables/profiles/c/value           c [T][N]
  /observables/scalars/SI/{time,value}    segregation index series (optional COM_L, COM_S)
  /parameters/case                        resolved case JSON (its name goes into the titles)
"""
import argparse
import json
import os
import sys

import numpy as np


class BadOutput(Exception):
    """The file is not a readable granseg continuum output; the message says why."""


def read_dataset(h5, path):
    if path not in h5:
        raise BadOutput(f"missing dataset {path}")
    try:
        return np.asarray(h5[path][()], dtype=float)
    except (TypeError, ValueError) as err:
        raise BadOutput(f"{path}: not numeric ({err})")


def require_finite(path, values):
    if not np.all(np.isfinite(values)):
        bad = int(np.count_nonzero(~np.isfinite(values)))
        raise BadOutput(f"{path}: {bad} non-finite value(s)")


def load(path):
    import h5py

    if not os.path.exists(path):
        raise BadOutput("no such file")
    try:
        h5 = h5py.File(path, "r")
    except OSError as err:
        raise BadOutput(f"not an HDF5 file ({err})")
    with h5:
        z = read_dataset(h5, "/observables/profiles/z")
        t = read_dataset(h5, "/observables/profiles/c/time")
        c = read_dataset(h5, "/observables/profiles/c/value")
        if z.ndim != 1 or z.size < 2:
            raise BadOutput(f"/observables/profiles/z: expected a 1D array of >= 2 cell centres, got shape {z.shape}")
        if np.any(np.diff(z) <= 0):
            raise BadOutput("/observables/profiles/z: cell centres do not increase")
        if t.ndim == 0:
            t = t.reshape(1)
        if c.ndim == 1 and c.size == z.size:
            c = c.reshape(1, -1)
        if c.ndim != 2 or c.shape != (t.size, z.size):
            raise BadOutput(f"/observables/profiles/c/value: expected shape ({t.size}, {z.size}) "
                            f"from time and z, got {c.shape}")
        for name, values in (("/observables/profiles/z", z), ("/observables/profiles/c/time", t),
                             ("/observables/profiles/c/value", c)):
            require_finite(name, values)
        series = {}
        for name in ("SI", "COM_L", "COM_S"):
            base = f"/observables/scalars/{name}"
            if base + "/value" in h5:
                st = read_dataset(h5, base + "/time").reshape(-1)
                sv = read_dataset(h5, base + "/value").reshape(-1)
                if st.size != sv.size:
                    raise BadOutput(f"{base}: time has {st.size} entries, value has {sv.size}")
                require_finite(base + "/value", sv)
                series[name] = (st, sv)
        if "SI" not in series:
            raise BadOutput("missing dataset /observables/scalars/SI/value")
        title = ""
        if "/parameters/case" in h5:
            raw = h5["/parameters/case"][()]
            text = raw.decode() if isinstance(raw, bytes) else str(raw)
            try:
                title = json.loads(text).get("name", "")
            except (json.JSONDecodeError, AttributeError):
                title = ""
    return z, t, c, series, title


def plot(z, t, c, series, title, prefix):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    label = f" ({title})" if title else ""

    def save(fig, suffix):
        fig.tight_layout()
        written.append(prefix + suffix)
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)

    # Log time: the interesting dynamics of an exponential shear band spans decades, so frames at
    # t <= 0 (the initial state) are left out of the map and shown in the profile plot instead.
    positive = t > 0
    fig, ax = plt.subplots(figsize=(7, 4.5))
    if np.count_nonzero(positive) >= 2:
        tp = t[positive]
        mesh = ax.pcolormesh(tp, z, c[positive].T, shading="nearest", cmap="viridis", vmin=0.0, vmax=1.0)
        ax.set_xscale("log")
        ax.set_xlabel("time t")
        fig.colorbar(mesh, ax=ax, label="large-particle concentration c")
    else:
        ax.plot(c[-1], z, color="k")
        ax.set_xlabel("c (single output time: no time axis)")
        ax.set_xlim(0, 1)
    ax.set_ylabel("height z")
    ax.set_title("c(z, t)" + label)
    save(fig, "_map.png")

    st, sv = series["SI"]
    fig, ax = plt.subplots(figsize=(6, 4))
    shown = st > 0
    if np.count_nonzero(shown) >= 2:
        ax.semilogx(st[shown], sv[shown], color="C0")
    else:
        ax.plot(st, sv, "o", color="C0")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel("time t")
    ax.set_ylabel("SI = 2 (COM_L - COM_S) / H")
    ax.set_title("segregation index" + label)
    save(fig, "_si.png")

    fig, ax = plt.subplots(figsize=(4.5, 5.5))
    if t.size > 1:
        ax.plot(c[0], z, color="0.6", ls="--", label=f"t = {t[0]:.3g}")
    ax.plot(c[-1], z, color="C3", label=f"t = {t[-1]:.3g} (final)")
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("c")
    ax.set_ylabel("height z")
    ax.set_title("final profile" + label)
    ax.legend(loc="best", fontsize=8)
    save(fig, "_profile.png")
    return written


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("output", help="granseg continuum output (HDF5)")
    parser.add_argument("--out-dir", help="folder for the PNGs (default: next to the output)")
    parser.add_argument("--prefix", help="PNG name prefix (default: output name without .h5)")
    args = parser.parse_args(argv)
    try:
        z, t, c, series, title = load(args.output)
    except BadOutput as err:
        print(f"plot_continuum: {args.output}: {err}", file=sys.stderr)
        return 2
    folder = args.out_dir or os.path.dirname(os.path.abspath(args.output))
    if not os.path.isdir(folder):
        print(f"plot_continuum: output folder '{folder}' does not exist", file=sys.stderr)
        return 2
    stem = args.prefix or os.path.splitext(os.path.basename(args.output))[0]
    for path in plot(z, t, c, series, title, os.path.join(folder, stem)):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

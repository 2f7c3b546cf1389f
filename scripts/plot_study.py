#!/usr/bin/python3
"""The figures of a `granseg study` folder, laid out like the seed paper's (one panel per mixture).

Usage: /usr/bin/python3 scripts/plot_study.py DIR

Reads DIR/study.h5 (docs/study.md, sections "Outputs" and "Figures"); writes into DIR:
  study_cl_maps.png  predicted C_L(dx, z) of each mixture from the paper's inverse start, as the
                     paper's evolution figures: log dx axis (the paper's figures are log in dx, and
                     the transient spans five decades), z up, one colour bar 0..1
  study_si.png       SI(dx) of every mixture on one log-dx axis (the paper's SI figure), dx_95 marked
  study_com.png      COM_L (solid) and COM_S (dashed) of every mixture on one log-dx axis
  study_steady.png   the steady law-average C_L(z), z vertical as in the paper, shaded +- band (the
                     2-sigma half-width, clipped to [0, 1] for drawing only), and the paper's
                     statements (docs/study.md's table) in grey where they apply to that M: ranges
                     as bars, single values as diamonds or lines over their window
  study_yz.png       only when some mixture has /study/yz/<m>: the DEM's C_L(y, z) window map minus
                     the t = 0 map (wall layering of a mixed bed is not segregation), diverging
                     colours centred on 0, the wall enrichment +- error in the title
Panels are ordered by R, then by M; the grid adapts to the number of mixtures.
Everything is read and checked before the first figure; a missing file or dataset prints one line
naming the file and the dataset on stderr and exits with status 1. Each PNG is written under a
temporary name in DIR and renamed, so no half-written PNG is left. The output is deterministic
(no timestamp, no Software key in the PNG). A study_yz.png left from an earlier run when the file
has no y-z maps is reported on stderr, not removed.
"""
import math
import os
import sys
import tempfile

import numpy as np

# Children of /study that are not mixtures (docs/study.md, "Outputs").
NOT_MIXTURES = ("yz", "joint")
MIXTURE_SERIES = ("z", "c", "band", "dx", "SI", "COM_L", "COM_S", "cl_map")
MIXTURE_SCALARS = ("size_ratio", "mass_ratio")
ONE_THIRD_TOLERANCE = 1e-9
# The paper's statements (docs/study.md's table): name, M it applies to (None: every mixture),
# C_L range (None: a position only), z range in d from the bed's bottom (None as top: to the top).
# A single z is "at that height"; a z range is a window read over.
PAPER_ROWS = (
    ("bottom minimum", None, (0.10, 0.30), (0.0, 3.0)),
    ("lower peak", None, (0.45, 0.65), (4.0, 4.0)),
    ("mid dip", 1.0 / 3.0, None, (13.0, 13.0)),
    ("upper peak", 1.0 / 3.0, (0.3, 0.3), (23.0, 23.0)),
    ("at 13 d", 1.0, (0.4, 0.4), (13.0, 13.0)),
    ("upper maximum", 1.0, (0.9, 0.9), (23.0, 23.0)),
    ("lower plateau", 3.0, (0.65, 0.65), (0.0, 10.0)),
    ("top layer", 3.0, (1.0, 1.0), (15.0, None)),
)
PAPER_GREY = "0.45"
MAP_COLOURS = "RdYlBu"  # as the paper: small grains dark red, mixed light, large grains blue
DPI = 120


class BadStudy(Exception):
    """study.h5 is missing or malformed; the message names the file and the dataset."""


def numeric(h5, path, ndim):
    if path not in h5 or not hasattr(h5[path], "shape"):
        raise BadStudy(f"{h5.filename}: missing dataset {path}")
    try:
        values = np.asarray(h5[path][()], dtype=float)
    except (TypeError, ValueError) as err:
        raise BadStudy(f"{h5.filename}: dataset {path} is not numeric ({err})")
    if values.ndim != ndim:
        raise BadStudy(f"{h5.filename}: dataset {path} has {values.ndim} dimension(s), expected {ndim}")
    if not np.all(np.isfinite(values)):
        raise BadStudy(f"{h5.filename}: dataset {path} holds non-finite values")
    return values


def expect_shape(h5, path, values, shape):
    if values.shape != shape:
        raise BadStudy(f"{h5.filename}: dataset {path} has shape {values.shape}, expected {shape}")


def read_mixture(h5, name):
    base = f"/study/{name}"
    m = {"name": name}
    for key in MIXTURE_SERIES:
        m[key] = numeric(h5, f"{base}/{key}", 2 if key == "cl_map" else 1)
    for key in MIXTURE_SCALARS:
        m[key] = float(numeric(h5, f"{base}/{key}", 0))
    m["dx95"] = float(numeric(h5, f"{base}/dx95", 0)) if f"{base}/dx95" in h5 else None
    nz, nt = m["z"].size, m["dx"].size
    for key in ("c", "band"):
        expect_shape(h5, f"{base}/{key}", m[key], (nz,))
    for key in ("SI", "COM_L", "COM_S"):
        expect_shape(h5, f"{base}/{key}", m[key], (nt,))
    expect_shape(h5, f"{base}/cl_map", m["cl_map"], (nt, nz))
    if nz < 2 or np.any(np.diff(m["z"]) <= 0):
        raise BadStudy(f"{h5.filename}: dataset {base}/z must hold >= 2 increasing heights")
    # dx[0] = 0 is the start; the log axis needs two records after it.
    if nt < 3 or m["dx"][0] != 0.0 or np.any(np.diff(m["dx"]) <= 0):
        raise BadStudy(f"{h5.filename}: dataset {base}/dx must start at 0 and increase, >= 3 records")
    m["yz"] = read_yz(h5, name) if f"/study/yz/{name}" in h5 else None
    return m


def read_yz(h5, name):
    base = f"/study/yz/{name}"
    yz = {key: numeric(h5, f"{base}/{key}", 1) for key in ("y", "z")}
    shape = (yz["y"].size, yz["z"].size)
    for key in ("difference", "difference_error"):
        yz[key] = numeric(h5, f"{base}/{key}", 2)
        expect_shape(h5, f"{base}/{key}", yz[key], shape)
    for key in ("enrichment", "error"):
        yz[key] = float(numeric(h5, f"{base}/wall_enrichment/{key}", 0))
    return yz


def load(path):
    import h5py

    if not os.path.isfile(path):
        raise BadStudy(f"{path}: no such file")
    try:
        h5 = h5py.File(path, "r")
    except OSError as err:
        raise BadStudy(f"{path}: not an HDF5 file ({err})")
    with h5:
        if "/study" not in h5 or not hasattr(h5["/study"], "keys"):
            raise BadStudy(f"{path}: missing group /study")
        names = [n for n in h5["/study"].keys() if n not in NOT_MIXTURES]
        if not names:
            raise BadStudy(f"{path}: no mixture group under /study")
        mixtures = [read_mixture(h5, n) for n in names]
        for n in (h5["/study/yz"].keys() if "/study/yz" in h5 else ()):
            if n not in names:
                raise BadStudy(f"{path}: /study/yz/{n} has no mixture group /study/{n}")
    mixtures.sort(key=lambda m: (m["size_ratio"], m["mass_ratio"], m["name"]))
    return mixtures


def ratio_text(value):
    if abs(value - 1.0 / 3.0) < ONE_THIRD_TOLERANCE:
        return "1/3"
    return f"{value:g}"


def title(m):
    return f"R = {ratio_text(m['size_ratio'])}, M = {ratio_text(m['mass_ratio'])}"


def grid(count):
    """Rows x columns for 1..6 panels: one row up to 3, then 2 x 2 and rows of 3 (the paper's 2 x 3)."""
    if count <= 3:
        return 1, count
    if count == 4:
        return 2, 2
    return math.ceil(count / 3), 3


def panels(plt, count, width, height, min_width=0.0, **kwargs):
    rows, cols = grid(count)
    size = (max(width * cols, min_width), height * rows)
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False, **kwargs)
    flat = list(axes.flat)
    for ax in flat[count:]:
        ax.set_visible(False)
    return fig, flat[:count]


def log_edges(x):
    """Cell edges half-way in log x, so that each record's cell is centred on the log axis."""
    lx = np.log(x)
    mid = 0.5 * (lx[1:] + lx[:-1])
    return np.exp(np.concatenate(([2 * lx[0] - mid[0]], mid, [2 * lx[-1] - mid[-1]])))


def linear_edges(x, floor=None):
    mid = 0.5 * (x[1:] + x[:-1])
    first = 2 * x[0] - mid[0]
    if floor is not None:
        first = max(first, floor)
    return np.concatenate(([first], mid, [2 * x[-1] - mid[-1]]))


def top_of(m):
    return float(linear_edges(m["z"])[-1])


def figure_cl_maps(plt, mixtures):
    fig, axes = panels(plt, len(mixtures), 4.0, 3.2, min_width=6.0, layout="constrained")
    mesh = None
    for ax, m in zip(axes, mixtures):
        dx = m["dx"][1:]  # dx[0] = 0 has no place on a log axis
        z_edges = linear_edges(m["z"], floor=0.0)
        mesh = ax.pcolormesh(log_edges(dx), z_edges, m["cl_map"][1:].T, cmap=MAP_COLOURS, vmin=0.0,
                             vmax=1.0, shading="flat", rasterized=True)
        ax.set_xscale("log")
        ax.set_xlim(dx[0], dx[-1])
        ax.set_ylim(z_edges[0], z_edges[-1])
        ax.set_title(title(m))
        ax.set_xlabel(r"$\Delta x / d_S$")
        ax.set_ylabel(r"$z / d_S$")
    fig.suptitle(r"predicted $C_L(\Delta x, z)$ from the inverse start (law average)")
    fig.colorbar(mesh, ax=axes, label=r"$C_L / (C_L + C_S)$", shrink=0.9)
    return fig


def colours(plt, count):
    cmap = plt.get_cmap("tab10")
    return [cmap(i % 10) for i in range(count)]


def figure_si(plt, mixtures):
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    for colour, m in zip(colours(plt, len(mixtures)), mixtures):
        dx, si = m["dx"][1:], m["SI"][1:]
        ax.plot(dx, si, color=colour, label=title(m))
        if m["dx95"] is not None and dx[0] <= m["dx95"] <= dx[-1]:
            ax.plot([m["dx95"]], [np.interp(np.log(m["dx95"]), np.log(dx), si)], "o", color=colour, ms=5)
    ax.plot([], [], "o", color="0.4", ms=5, label=r"$\Delta x_{95}$")
    ax.set_xscale("log")
    ax.set_xlim(min(m["dx"][1] for m in mixtures), max(m["dx"][-1] for m in mixtures))
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_ylim(-1.05, 1.05)
    ax.set_xlabel(r"$\Delta x / d_S$")
    ax.set_ylabel(r"SI")
    ax.set_title("segregation index from the inverse start (law average)")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def figure_com(plt, mixtures):
    fig, ax = plt.subplots(figsize=(8.5, 4.5))
    for colour, m in zip(colours(plt, len(mixtures)), mixtures):
        ax.plot(m["dx"][1:], m["COM_L"][1:], color=colour, label=title(m))
        ax.plot(m["dx"][1:], m["COM_S"][1:], color=colour, ls="--")
    ax.plot([], [], color="0.4", label=r"COM$_L$ (large)")
    ax.plot([], [], color="0.4", ls="--", label=r"COM$_S$ (small)")
    ax.set_xscale("log")
    ax.set_xlim(min(m["dx"][1] for m in mixtures), max(m["dx"][-1] for m in mixtures))
    ax.set_xlabel(r"$\Delta x / d_S$")
    ax.set_ylabel(r"COM$_i$ / $d_S$ (from the bed's bottom)")
    ax.set_title("centres of mass from the inverse start (law average)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.tight_layout()
    return fig


def applies(row_mass, mass_ratio):
    return row_mass is None or abs(row_mass - mass_ratio) < ONE_THIRD_TOLERANCE


def draw_paper_rows(ax, m, top):
    """The paper's statements in grey: a range as a bar (over its window, or 0.7 d thick at its
    height), a single value as a diamond at its height or a line over its window, a position only
    as a dotted line."""
    from matplotlib.patches import Rectangle

    for _name, row_mass, values, heights in PAPER_ROWS:
        if not applies(row_mass, m["mass_ratio"]):
            continue
        z_low, z_high = heights[0], min(top, top if heights[1] is None else heights[1])
        if z_low >= top:
            continue  # the bed does not reach the statement's height (docs/study.md: not in this bed)
        if values is None:
            ax.axhline(z_low, color=PAPER_GREY, ls=":", lw=1.2, zorder=1.5)
        elif values[0] < values[1]:
            bottom, height = (z_low, z_high - z_low) if z_low < z_high else (z_low - 0.35, 0.7)
            ax.add_patch(Rectangle((values[0], bottom), values[1] - values[0], height, color=PAPER_GREY,
                                   alpha=0.6, lw=0, zorder=1.5))
        elif z_low < z_high:
            ax.plot([values[0]] * 2, [z_low, z_high], color=PAPER_GREY, alpha=0.6, lw=5, zorder=1.5,
                    solid_capstyle="butt", clip_on=False)
        else:
            ax.plot([values[0]], [z_low], "D", color=PAPER_GREY, ms=7, zorder=1.5, clip_on=False)


def figure_steady(plt, mixtures):
    from matplotlib.patches import Patch

    fig, axes = panels(plt, len(mixtures), 3.0, 4.2)
    for ax, m in zip(axes, mixtures):
        top = top_of(m)
        draw_paper_rows(ax, m, top)
        low = np.clip(m["c"] - m["band"], 0.0, 1.0)
        high = np.clip(m["c"] + m["band"], 0.0, 1.0)
        ax.fill_betweenx(m["z"], low, high, color="C0", alpha=0.3, lw=0, zorder=1)
        ax.plot(m["c"], m["z"], color="C0", lw=1.6, zorder=2)
        ax.set_xlim(0.0, 1.0)
        ax.set_ylim(0.0, top)
        ax.set_title(title(m))
        ax.set_xlabel(r"$C_L / (C_L + C_S)$")
        ax.set_ylabel(r"$z / d_S$")
    handles = [plt.Line2D([], [], color="C0", lw=1.6, label="law average"),
               Patch(color="C0", alpha=0.3, label=r"band (2$\sigma$)"),
               Patch(color=PAPER_GREY, alpha=0.6, label="paper: range"),
               plt.Line2D([], [], color=PAPER_GREY, marker="D", ls="", label="paper: value"),
               plt.Line2D([], [], color=PAPER_GREY, alpha=0.6, lw=5, label="paper: value over a window"),
               plt.Line2D([], [], color=PAPER_GREY, ls=":", label="paper: dip position")]
    fig.suptitle("predicted steady profiles")
    fig.tight_layout(rect=(0, 0.6 / fig.get_figheight(), 1, 1))  # 0.6 in at the bottom: the legend
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    return fig


def figure_yz(plt, mixtures):
    shown = [m for m in mixtures if m["yz"] is not None]
    # Equal aspect (the cell's cross-section): the panel's width follows the map's width.
    extent = [np.ptp(linear_edges(m["yz"][k])) for m in shown[:1] for k in ("y", "z")]
    width = max(3.0, 3.6 * extent[0] / max(extent[1], 1e-12) + 1.3)
    fig, axes = panels(plt, len(shown), width, 4.8, min_width=4.6, layout="constrained")
    # One symmetric colour scale for every panel, so that panels compare; centred on 0.
    limit = max(float(np.max(np.abs(m["yz"]["difference"]))) for m in shown)
    limit = limit if limit > 0 else 1.0
    mesh = None
    for ax, m in zip(axes, shown):
        yz = m["yz"]
        mesh = ax.pcolormesh(linear_edges(yz["y"]), linear_edges(yz["z"]), yz["difference"].T,
                             cmap=MAP_COLOURS, vmin=-limit, vmax=limit, shading="flat", rasterized=True)
        ax.set_aspect("equal")
        ax.set_title(f"{title(m)}\nwall enrichment {yz['enrichment']:.3g} $\\pm$ {yz['error']:.2g}",
                     fontsize=10)
        ax.set_xlabel(r"$y / d_S$ (across the width)")
        ax.set_ylabel(r"$z / d_S$ (DEM)")
    fig.suptitle("DEM $C_L(y, z)$: window minus $t = 0$\n"
                 "enrichment = $C_S$(walls) $-$ $C_S$(interior)", fontsize=10)
    fig.colorbar(mesh, ax=axes, label=r"$\Delta C_L$ (red: fewer large grains)", shrink=0.9)
    return fig


def save(plt, fig, folder, name):
    """Write under a temporary name in the folder, then rename: no half-written PNG is ever seen."""
    handle, temporary = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=folder)
    os.close(handle)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes it 0600; the PNG gets the usual mode
        # No Software key: the figure then depends on the data only, not on the matplotlib build.
        fig.savefig(temporary, format="png", dpi=DPI, metadata={"Software": None})
        os.replace(temporary, os.path.join(folder, name))
    except BaseException:
        os.unlink(temporary)
        raise
    finally:
        plt.close(fig)
    return os.path.join(folder, name)


def plot(mixtures, folder):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figures = [("study_cl_maps.png", figure_cl_maps), ("study_si.png", figure_si),
               ("study_com.png", figure_com), ("study_steady.png", figure_steady)]
    if any(m["yz"] is not None for m in mixtures):
        figures.append(("study_yz.png", figure_yz))
    elif os.path.exists(os.path.join(folder, "study_yz.png")):
        print(f"plot_study: {folder}/study_yz.png is stale (no /study/yz in study.h5); left as it is",
              file=sys.stderr)
    return [save(plt, make(plt, mixtures), folder, name) for name, make in figures]


def main(argv):
    if len(argv) != 1 or argv[0].startswith("-"):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 1
    folder = argv[0]
    try:
        mixtures = load(os.path.join(folder, "study.h5"))
    except BadStudy as err:
        print(f"plot_study: {err}", file=sys.stderr)
        return 1
    for path in plot(mixtures, folder):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/python3
"""Tables of the steady-state benchmark from the folders bench/steady/run_ladder.sh wrote.

Usage: /usr/bin/python3 bench/steady/summarise.py OUT [--markdown FILE]

For every OUT/<case>/compare_f<f>.h5 (granseg compare --steady): the DEM's steady SI, its
dx_95 and the mean standard error of its steady C_L, and two predictions: the law the closure
prefers (smallest AIC on the start) and the law average (the equal-weight mean of the
identifiable laws, /comparison/steady/average), each with its steady RMS, SI error, dx_95 error,
and the coverage and mean half-width of the parameter band and of the whole band (parameters,
law spread and kinematic drift), against the goals of the benchmark (RMS <= 0.02, SI within 5 %,
dx_95 within 20 %, coverage >= 90 %). Then, for each mixture run
from both starts, the RMS difference of the two DEM steady profiles beside their combined error
(the DEM's own start-independence check), and the chain's cost against the DEM run to steady
state (times.txt). Unreadable inputs end in one line on stderr and exit 2.
"""
import argparse
import glob
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from markdown_out import emit  # noqa: E402



def ratio_text(x):
    """A table cell: no NaN is written as a result (the DEM's time is unknown for a reused file)."""
    return f"{x:.3f}" if math.isfinite(x) else "n/a"

def fail(message):
    print(f"summarise: {message}", file=sys.stderr)
    sys.exit(2)


def read_times(folder):
    times = {}
    path = os.path.join(folder, "times.txt")
    if os.path.exists(path):
        for line in open(path):
            parts = line.split()
            if len(parts) == 2:
                times[parts[0]] = float(parts[1])
    return times


def read_compare(path):
    import h5py

    try:
        with h5py.File(path, "r") as h5:
            g = h5["/comparison/steady"]
            preferred = h5["/comparison"].attrs.get("preferred", "")
            if isinstance(preferred, bytes):
                preferred = preferred.decode()
            dem = {k: np.asarray(g["dem/" + k][()]) for k in ("c", "c_error", "SI", "SI_error", "window_start",
                                                              "window_end", "dx", "SI_series")}
            dem["dx95"] = float(g["dem/dx95"][()]) if "dem/dx95" in g else math.nan
            dem["dx95_error"] = float(g["dem/dx95_error"][()]) if "dem/dx95_error" in g else math.nan
            laws = {}
            entries = [(law, g["laws/" + law]) for law in g["laws"].keys()]
            if "average" in g:
                entries.append(("law_average", g["average"]))
            for law, e in entries:
                laws[law] = {k: (float(e[k][()]) if k in e else math.nan)
                             for k in ("rms", "SI", "SI_band", "SI_error", "coverage", "band_mean_half_width", "dx95",
                                       "total_coverage", "total_band_mean_half_width")}
                laws[law]["c"] = np.asarray(e["c"][()])
            return {"z": np.asarray(g["z"][()]), "dem": dem, "laws": laws, "preferred": preferred}
    except (OSError, KeyError) as err:
        fail(f"{path}: not a steady comparison ({err})")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("--markdown")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.out):
        fail(f"{args.out}: not a folder")
    rows, steady_profiles = [], {}
    lines = ["| case | f | prediction | DEM SI | DEM dx_95 | DEM C_L SE | RMS | SI err | dx_95 err | coverage | band +- | "
             "coverage (whole band) | whole band +- | chain / DEM |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for folder in sorted(glob.glob(os.path.join(args.out, "*"))):
        name = os.path.basename(folder)
        times = read_times(folder)
        for path in sorted(glob.glob(os.path.join(folder, "compare_f*.h5"))):
            f = path.rsplit("_f", 1)[1][:-3]
            r = read_compare(path)
            preferred = r["preferred"] if r["preferred"] in r["laws"] else sorted(r["laws"])[0]
            dem = r["dem"]
            steady_profiles.setdefault(name, (r["z"], dem["c"], dem["c_error"]))
            dem_s = times.get("dem_seconds", math.nan)
            # The chain: the DEM up to the end of the fit window (the share f of the run), calibrate, compare.
            chain = float(f) * dem_s + times.get(f"calibrate_seconds_f{f}", math.nan) + times.get(
                f"compare_seconds_f{f}", math.nan)
            for law, label in ((preferred, f"AIC: {preferred}"), ("law_average", "law average")):
                if law not in r["laws"]:
                    continue
                e = r["laws"][law]
                dx95_err = (e["dx95"] - dem["dx95"]) / dem["dx95"] if dem["dx95"] > 0 else math.nan
                row = dict(case=name, f=float(f), law=law, dem_SI=float(dem["SI"]), dem_SI_error=float(dem["SI_error"]),
                           dem_dx95=dem["dx95"], dem_dx95_error=dem["dx95_error"],
                           dem_c_se=float(np.mean(dem["c_error"])), rms=e["rms"], SI_error=e["SI_error"],
                           dx95_error=dx95_err, coverage=e["coverage"], band=e["band_mean_half_width"],
                           total_coverage=e["total_coverage"], total_band=e["total_band_mean_half_width"],
                           chain_ratio=chain / dem_s if dem_s > 0 else math.nan)
                rows.append(row)
                lines.append(f"| {name} | {f} | {label} | {row['dem_SI']:.3f} +- {row['dem_SI_error']:.3f} | "
                             f"{row['dem_dx95']:.0f} +- {row['dem_dx95_error']:.0f} | {row['dem_c_se']:.4f} | "
                             f"{row['rms']:.4f} | {100 * row['SI_error']:+.1f} % | {100 * row['dx95_error']:+.0f} % | "
                             f"{100 * row['coverage']:.0f} % | {row['band']:.3f} | {100 * row['total_coverage']:.0f} % | "
                             f"{row['total_band']:.3f} | {ratio_text(row['chain_ratio'])} |")
    lines += ["", "Start independence (DEM steady profiles of both starts, on the mixed start's cells):", "",
              "| mixture | RMS difference | combined SE (RMS) | ratio |", "|---|---|---|---|"]
    for name, (z, c, se) in sorted(steady_profiles.items()):
        if not name.endswith("_mixed"):
            continue
        other = name[:-len("_mixed")] + "_inverse"
        if other not in steady_profiles:
            continue
        z2, c2, se2 = steady_profiles[other]
        c2i, se2i = np.interp(z, z2, c2), np.interp(z, z2, se2)
        diff = math.sqrt(float(np.mean((c - c2i) ** 2)))
        comb = math.sqrt(float(np.mean(se ** 2 + se2i ** 2)))
        lines.append(f"| {name[:-len('_mixed')]} | {diff:.4f} | {comb:.4f} | {diff / comb:.2f} |")
    emit(lines, args.markdown, "w")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/python3
"""A synthetic study.h5 in the layout of `granseg study` (docs/study.md), to check plot_study.py.

Usage: /usr/bin/python3 scripts/make_study_fixture.py OUT.h5 [--mixtures N] [--yz K]

Writes N (default 3, at most 6) of the paper's mixtures in the order R = 1.5, 2 by M = 1/3, 1, 3,
stored in reverse so that the plot script's own ordering is exercised, and a y-z group for the
first K (default 1) of them. The numbers only look like a study: a logistic steady profile whose
midpoint falls with M, a transient from the paper's inverse start (large grains below) that
relaxes to it on a log dx scale, faster for higher R and M, and SI, COM_L and COM_S computed from
that map, so that the figures agree with one another. The y-z difference is a wall layer of small
grains plus seeded noise. Deterministic: the same numbers for the same arguments.
"""
import argparse
import sys

import numpy as np

HEIGHT = 23.65  # d_S: about the bed of the paper's cell
WIDTH = 11.25  # d_S: the paper's box.width
PAPER = [(1.5, 1.0 / 3.0), (1.5, 1.0), (1.5, 3.0), (2.0, 1.0 / 3.0), (2.0, 1.0), (2.0, 3.0)]
NAMES = ["paper_R1.5_M1-3", "paper_R1.5_M1", "paper_R1.5_M3", "paper_R2_M1-3", "paper_R2_M1", "paper_R2_M3"]


def mixture(size_ratio, mass_ratio):
    z = (np.arange(100) + 0.5) * HEIGHT / 100
    dx = np.concatenate(([0.0], np.logspace(0.0, np.log10(2.5e5), 110)))
    large_share = mass_ratio / (1.0 + mass_ratio)
    start = (z < large_share * HEIGHT).astype(float)  # the paper's inverse start
    midpoint = HEIGHT * (1.0 - large_share)
    steady = 0.12 + 0.86 / (1.0 + np.exp(-(z - midpoint) / 1.5))
    half_way = 3e4 / (size_ratio**2 * mass_ratio**0.5)  # faster for higher R and M
    progress = np.zeros(dx.size)
    progress[1:] = 1.0 / (1.0 + (half_way / dx[1:]) ** 1.3)
    cl_map = start[None, :] + (steady - start)[None, :] * progress[:, None]
    com_l = (cl_map * z).sum(1) / cl_map.sum(1)
    com_s = ((1 - cl_map) * z).sum(1) / (1 - cl_map).sum(1)
    si = 2.0 * (com_l - com_s) / HEIGHT
    band = 0.04 + 0.12 * np.exp(-(((z - midpoint) / 3.0) ** 2))
    dx95 = half_way * 19.0 ** (1 / 1.3)  # where progress reaches 0.95
    return {"z": z, "c": steady, "band": band, "dx": dx, "SI": si, "COM_L": com_l, "COM_S": com_s,
            "cl_map": cl_map, "size_ratio": size_ratio, "mass_ratio": mass_ratio,
            "SI_steady": si[-1], "SI_band": 0.05, "dx95": dx95}


def yz_group(seed):
    rng = np.random.default_rng(seed)
    y = (np.arange(22) + 0.5) * WIDTH / 22
    z = (np.arange(48) + 0.5) * 0.5 + 1.0
    wall = np.exp(-np.minimum(y, WIDTH - y) / 0.8)  # small grains in a layer at each side wall
    difference = -0.25 * wall[:, None] * np.ones(z.size)[None, :] + rng.normal(0.0, 0.02, (y.size, z.size))
    return {"y": y, "z": z, "difference": difference, "difference_error": np.full(difference.shape, 0.02),
            "wall_enrichment/enrichment": 0.081 - 0.02 * seed, "wall_enrichment/error": 0.012}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("output")
    parser.add_argument("--mixtures", type=int, default=3, choices=range(1, 7))
    parser.add_argument("--yz", type=int, default=1)
    args = parser.parse_args(argv)
    import h5py

    chosen = list(range(args.mixtures))
    with h5py.File(args.output, "w") as h5:
        for index in reversed(chosen):
            group = h5.create_group(f"/study/{NAMES[index]}")
            for key, value in mixture(*PAPER[index]).items():
                group[key] = value
        for index in chosen[: args.yz]:
            for key, value in yz_group(index).items():
                h5[f"/study/yz/{NAMES[index]}/{key}"] = value
    print(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

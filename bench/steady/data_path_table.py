#!/usr/bin/env python3
"""One row per closure file: the preferred laws, lambda, the MSD diffusivities of both plain laws
and the inverse fits' S of three candidate laws; then the mean and standard deviation over the
files labelled "granseg seed ..." and over those labelled "LAMMPS seed ...", and the difference
of the two means in standard errors of that difference.

Usage: data_path_table.py LABEL=closure.json [LABEL=closure.json ...]
"""
import json
import statistics
import sys


def row(path):
    c = json.load(open(path))
    f = c["fits"]
    cand = f.get("candidates", {})  # none from --method local

    def candidate(law, name):
        return cand.get(law, {}).get("parameters", {}).get(name, {}).get("value")

    return {
        "law": c["segregation"]["law"], "diffusion": c["diffusion"]["law"],
        "lambda": f["velocity"]["parameters"]["lambda"]["value"],
        "A": f["diffusion_shear_rate"]["parameters"]["A"]["value"],
        "B": f["diffusion_temperature"]["parameters"]["B"]["value"],
        "S": candidate("shear_rate", "S"), "S_T": candidate("temperature", "S_T"),
        "S2": candidate("shear_rate_temperature", "S"), "S_T2": candidate("shear_rate_temperature", "S_T"),
    }


def main():
    rows = [(a.split("=", 1)[0], row(a.split("=", 1)[1])) for a in sys.argv[1:]]
    keys = ["lambda", "A", "B", "S", "S_T", "S2", "S_T2"]
    print("| run | law | diffusion | lambda | A (MSD) | B (MSD) | S (shear_rate) | S_T (temperature) | "
          "S (shear_rate_temperature) | S_T (shear_rate_temperature) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, r in rows:
        print("| %s | %s | %s | " % (label, r["law"], r["diffusion"]) +
              " | ".join("n/a" if r[k] is None else "%.4g" % r[k] for k in keys) + " |")
    groups = {}
    for prefix in ("granseg seed", "LAMMPS seed"):
        members = [r for label, r in rows if label.startswith(prefix) and "dump" not in label and
                   all(r[k] is not None for k in keys)]
        if len(members) >= 2:
            mean = {k: statistics.mean(r[k] for r in members) for k in keys}
            sd = {k: statistics.stdev(r[k] for r in members) for k in keys}
            groups[prefix] = (len(members), mean, sd)
            print("| %s: mean +- sd (%d) | | | " % (prefix, len(members)) +
                  " | ".join("%.4g +- %.2g" % (mean[k], sd[k]) for k in keys) + " |")
    if len(groups) == 2:
        (n1, m1, s1), (n2, m2, s2) = groups["granseg seed"], groups["LAMMPS seed"]
        print("| LAMMPS - granseg, in standard errors of the difference of the means | | | " +
              " | ".join("%+.1f" % ((m2[k] - m1[k]) / (s1[k] ** 2 / n1 + s2[k] ** 2 / n2) ** 0.5) for k in keys) + " |")
        print("| LAMMPS / granseg - 1 | | | " + " | ".join("%+.0f %%" % (100 * (m2[k] / m1[k] - 1)) for k in keys) + " |")

if __name__ == "__main__":
    main()

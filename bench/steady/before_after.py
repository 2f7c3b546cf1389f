#!/usr/bin/env python3
"""The law-average rows of two sets of summarise.py tables side by side: the same DEM runs
calibrated by two granseg binaries (before and after a change of the closures).

Usage: before_after.py --before A.md [B.md ...] --after C.md [D.md ...] [--markdown OUT.md]
Prints, per case and fit fraction, RMS, SI error and whole-band coverage before -> after, and
counts the benchmark's goals (RMS <= 0.02, |SI err| <= 5 %, dx_95 within 20 %, coverage >= 90 %).
"""
import argparse
import sys


def parse(paths):
    rows = {}
    for path in paths:
        for line in open(path):
            c = [x.strip() for x in line.strip().strip("|").split("|")]
            if len(c) >= 13 and c[2] == "law average":
                rows[(c[0], c[1])] = {"rms": c[6], "si": c[7], "dx": c[8], "cov": c[11], "half": c[12]}
    return rows


def number(text):
    try:
        return float(text.replace("%", "").replace("+", ""))
    except ValueError:
        return None


def goals(row):
    if row is None:
        return [False] * 4
    rms, si, dx, cov = (number(row[k]) for k in ("rms", "si", "dx", "cov"))
    return [rms is not None and rms <= 0.02, si is not None and abs(si) <= 5.0,
            dx is not None and abs(dx) <= 20.0, cov is not None and cov >= 90.0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", nargs="+", required=True)
    ap.add_argument("--after", nargs="+", required=True)
    ap.add_argument("--markdown")
    a = ap.parse_args()
    before, after = parse(a.before), parse(a.after)
    out = ["| case | f | RMS before -> after | SI err | dx_95 err | whole-band coverage | whole band +- |",
           "|---|---|---|---|---|---|---|"]
    met_b, met_a = [0] * 4, [0] * 4
    keys = sorted(set(before) | set(after))
    for key in keys:
        b, n = before.get(key), after.get(key)
        cell = lambda k: "%s -> %s" % (b[k] if b else "n/a", n[k] if n else "n/a")
        out.append("| %s | %s | %s | %s | %s | %s | %s |" % (key[0], key[1], cell("rms"), cell("si"), cell("dx"),
                                                             cell("cov"), cell("half")))
        for i, (x, y) in enumerate(zip(goals(b), goals(n))):
            met_b[i] += x
            met_a[i] += y
    names = ["RMS <= 0.02", "|SI err| <= 5 %", "dx_95 within 20 %", "coverage >= 90 %"]
    out.append("")
    out.append("| goal (law average, %d case-fractions) | before | after |" % len(keys))
    out.append("|---|---|---|")
    for name, x, y in zip(names, met_b, met_a):
        out.append("| %s | %d | %d |" % (name, x, y))
    text = "\n".join(out) + "\n"
    sys.stdout.write(text)
    if a.markdown:
        open(a.markdown, "w").write(text)


if __name__ == "__main__":
    main()

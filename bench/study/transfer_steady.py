#!/usr/bin/python3
"""The study's transfer between size ratios, scored on the DEM's steady profiles.

Usage: /usr/bin/python3 bench/study/transfer_steady.py STUDY_DIR [--granseg BIN] [--markdown FILE]

A study (granseg study ... --dem FILES) fits its pooled law on the mixtures at one R and predicts
those at the other over their fit windows (study.json, "joint"/"transfer"). Where the mixtures'
DEM runs reached steady state (the 8 d ladder of cases/steady), the transfer can be scored where
it matters: each test mixture's steady profile predicted with the transferred values, with its
own kinematics and diffusion (its own closure.json, the law's values_used replaced), against the
DEM's steady profile (granseg compare --steady). Beside it, the same law with the mixture's own
fitted values. The goal (issue 14): the transfer's steady RMS within 1.5 times the per-mixture
fits'. Unreadable inputs end in one line on stderr and exit 2.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "steady"))
from markdown_out import emit  # noqa: E402


def fail(message):
    print(f"transfer_steady.py: {message}", file=sys.stderr)
    sys.exit(2)


def steady_scores(granseg, closure, report, dem, law, scratch):
    """RMS and SI error of `law`'s steady profile in `closure` against `dem`'s steady profile."""
    import h5py

    out = os.path.join(scratch, "compare.h5")
    run = subprocess.run([granseg, "compare", report, closure, dem, "--steady", "-o", out],
                         capture_output=True, text=True)
    if run.returncode != 0:
        return None, run.stderr.strip().splitlines()[-1] if run.stderr.strip() else "compare failed"
    with h5py.File(out, "r") as h5:
        g = h5[f"/comparison/steady/laws/{law}"]
        return {"rms": float(g["rms"][()]), "SI_error": float(g["SI_error"][()])}, ""


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("study")
    parser.add_argument("--granseg", default="build/granseg")
    parser.add_argument("--markdown")
    args = parser.parse_args(argv)
    try:
        study = json.load(open(os.path.join(args.study, "study.json")))
        joint = study["joint"]
        law = joint["law"]
        transfers = joint["transfer"]
    except (OSError, ValueError, KeyError) as err:
        fail(f"{args.study}: not a study with a joint fit ({err})")
    lines = ["| model | trained on R | test mixture | own fit: steady RMS | transferred: steady RMS | ratio | "
             "own SI err | transferred SI err |", "|---|---|---|---|---|---|---|---|"]
    summary = []
    with tempfile.TemporaryDirectory() as scratch:
        own_cache = {}
        for t in transfers:
            own_sq, moved_sq, count = 0.0, 0.0, 0
            for m in t["mixtures"]:
                if not m.get("predicted"):
                    continue
                folder = os.path.join(args.study, m["name"])
                try:
                    closure = json.load(open(os.path.join(folder, "closure.json")))
                    fraction = closure["settings"]["fit_fraction"]
                except (OSError, ValueError, KeyError) as err:
                    fail(f"{folder}: no closure with a fit fraction ({err})")
                report = os.path.join(scratch, "report.json")
                json.dump({"schema": 1, "name": m["name"], "seed": 1,
                           "report": {"fit_fraction": fraction, "candidates": [law]}}, open(report, "w"))
                dem = os.path.join(folder, "dem.h5")
                if m["name"] not in own_cache:
                    own_cache[m["name"]] = steady_scores(args.granseg, os.path.join(folder, "closure.json"), report,
                                                         dem, law, scratch)
                own, why = own_cache[m["name"]]
                closure["fits"]["candidates"][law]["values_used"] = m["values"]
                moved_path = os.path.join(scratch, "transferred.json")
                json.dump(closure, open(moved_path, "w"))
                moved, why_moved = steady_scores(args.granseg, moved_path, report, dem, law, scratch)
                if own is None or moved is None:
                    lines.append(f"| {t['model']} | {t['train'][0]} | {m['name']} | {why or '-'} | {why_moved or '-'} "
                                 f"| - | - | - |")
                    continue
                ratio = moved["rms"] / own["rms"] if own["rms"] > 0 else math.nan
                train_R = t["train"][0].split("_R")[1].split("_")[0]
                lines.append(f"| {t['model']} | {train_R} | {m['name']} | {own['rms']:.4f} | {moved['rms']:.4f} | "
                             f"{ratio:.2f} | {100 * own['SI_error']:+.1f} % | {100 * moved['SI_error']:+.1f} % |")
                own_sq += own["rms"] ** 2
                moved_sq += moved["rms"] ** 2
                count += 1
            if count:
                summary.append((t["model"], t["train"][0], math.sqrt(own_sq / count), math.sqrt(moved_sq / count),
                                count))
    lines += ["", f"Pooled over each transfer's test mixtures (law {law}; goal: ratio <= 1.5):", "",
              "| model | trained on | own steady RMS | transferred steady RMS | ratio | mixtures |",
              "|---|---|---|---|---|---|"]
    for model, train, own, moved, count in summary:
        lines.append(f"| {model} | {train} and the others at its R | {own:.4f} | {moved:.4f} | {moved / own:.2f} | "
                     f"{count} |")
    emit(lines, args.markdown, "w")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

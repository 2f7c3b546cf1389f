#!/usr/bin/python3
"""The pooling verdicts of bench/steady/pool_starts.sh as one table.

Usage: /usr/bin/python3 bench/steady/pooling_table.py OUT [--markdown FILE]

For every OUT/pooled/<mixture>_closure_f<f>.json (granseg calibrate --pool-starts): the starts'
own preferred laws, the pooled law, its delta AIC against one fit per start, the first
parameter's difference between the starts in combined standard errors, and each start's fit
window predicted from the other start's fit (leave-one-start-out RMS) over its own fit's RMS.
Unreadable inputs end in one line on stderr and exit 2.
"""
import argparse
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from markdown_out import emit  # noqa: E402


def fail(message):
    print(f"pooling_table.py: {message}", file=sys.stderr)
    sys.exit(2)


def number(x, spec):
    return "n/a" if x is None else format(x, spec)


def ratio(held_out, own):
    return "n/a" if held_out is None or not own else f"{held_out / own:.2f}"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("--markdown")
    args = parser.parse_args(argv)
    paths = sorted(glob.glob(os.path.join(args.out, "pooled", "*_closure_f*.json")))
    if not paths:
        fail(f"{args.out}/pooled: no *_closure_f*.json")
    lines = ["| mixture | f | own laws (mixed, inverse) | pooled law | delta AIC | first parameter: difference / SE | "
             "other-start RMS / own RMS (mixed, inverse) | agree |",
             "|---|---|---|---|---|---|---|---|"]
    agree = 0
    for path in paths:
        name = os.path.basename(path)
        mixture, f = name[:-len(".json")].rsplit("_closure_f", 1)
        try:
            pooling = json.load(open(path))["fits"]["start_pooling"]
            law = pooling["laws"][pooling["preferred"]]
            starts = law["starts"]
            difference = law["difference_in_errors"][0]
        except (OSError, ValueError, KeyError, IndexError) as err:
            fail(f"{path}: not a pooled closure ({err})")
        agree += bool(pooling["agree"])
        ratios = ", ".join(ratio(s["held_out_rms"], s["own_rms"]) for s in starts)
        lines.append(f"| {mixture} | {f} | {', '.join(pooling['own_preferred'])} | {pooling['preferred']} | "
                     f"{number(law['delta_aic'], '+.1f')} | {number(difference, '.1f')} | {ratios} | "
                     f"{'yes' if pooling['agree'] else 'no'} |")
    lines += ["", f"The starts agree on one law in {agree} of {len(paths)} mixture-fractions."]
    emit(lines, args.markdown, "w")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

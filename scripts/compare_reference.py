#!/usr/bin/python3
"""Hold two reference sets (scripts/reference_set.sh) against each other: every HDF5 dataset and
attribute, and every JSON value, must be bit-identical, provenance and timings aside.
Usage: /usr/bin/python3 scripts/compare_reference.py BEFORE_DIR AFTER_DIR
Exit 0 when identical; prints every difference and exits 1 otherwise."""
import json
import os
import sys

import h5py
import numpy as np

# Paths whose values are stamps or timings, not results.
SKIP = ("provenance", "wall_seconds", "stage_seconds", "creator", "date_utc", "git_commit", "elapsed")


def skipped(path):
    return any(part in path for part in SKIP)


def h5_items(path):
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            for key, value in obj.attrs.items():
                items[f"{name}@{key}"] = np.asarray(value)
            if isinstance(obj, h5py.Dataset):
                items[name] = np.asarray(obj[()])
        f.visititems(visit)
        for key, value in f.attrs.items():
            items[f"/@{key}"] = np.asarray(value)
    return items


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return a.tobytes() == b.tobytes()
    return bool(np.all(a == b))


def json_diff(a, b, path, out):
    if skipped(path):
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'after' if k in b else 'before'}")
            else:
                json_diff(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            json_diff(x, y, f"{path}/{i}", out)
    elif a != b:
        out.append(f"{path}: {str(a)[:80]} != {str(b)[:80]}")


def main(before, after):
    diffs, checked = [], 0
    for root, _, files in os.walk(before):
        for name in sorted(files):
            rel = os.path.relpath(os.path.join(root, name), before)
            other = os.path.join(after, rel)
            if name.endswith(".checkpoint.h5") or not (name.endswith(".h5") or name.endswith(".json")):
                continue
            if not os.path.exists(other):
                diffs.append(f"{rel}: missing after")
                continue
            if name.endswith(".h5"):
                a, b = h5_items(os.path.join(root, name)), h5_items(other)
                for key in sorted(set(a) | set(b)):
                    if skipped(key):
                        continue
                    checked += 1
                    if key not in a or key not in b:
                        diffs.append(f"{rel}:{key}: only in {'after' if key in b else 'before'}")
                    elif a[key].dtype.kind in "SOU" and key.endswith("json"):
                        one = [json.loads(x) for x in np.atleast_1d(a[key]).astype(str)]
                        two = [json.loads(x) for x in np.atleast_1d(b[key]).astype(str)]
                        json_diff(one, two, f"{rel}:{key}", diffs)
                    elif not same(a[key], b[key]):
                        diffs.append(f"{rel}:{key}: differs")
            else:
                checked += 1
                with open(os.path.join(root, name)) as fa, open(other) as fb:
                    json_diff(json.load(fa), json.load(fb), rel, diffs)
    for d in diffs:
        print(d)
    print(f"compare_reference: {checked} datasets and documents checked, {len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))

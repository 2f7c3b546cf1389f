#!/usr/bin/python3
"""Crash safety of `granseg dem` (issue 15, section 4): kill -9 at random moments, resume from
the last checkpoint, and compare the output with an uninterrupted run's.

For each of --kills points a fresh run of CASE is started and killed with SIGKILL after a random
time in [0, duration of the reference run] (so the kills fall in settling, in shearing, in record
writes and in checkpoint writes; a case with frequent checkpoints makes the last likely). Then
  - no file under the output name may exist unless it is complete (it is read and must hold
    /run/complete = 1), and the last checkpoint, if any, must open;
  - the run is resumed from its checkpoint (or started again without one) until it ends, each
    continuation killed again with probability --rekill (a chain of resumes);
  - the final output must equal the reference bit for bit in every numeric dataset (provenance,
    /run/resumed_from aside), and no partial file may be left in the folder.
Prints one line per kill and a summary; exit 1 on any failure.

  /usr/bin/python3 bench/dem/crash_resume.py --granseg build/granseg --case CASE.json \
      [--kills 20] [--threads 1] [--seed 1] [--rekill 0.3] [--work /tmp/granseg_crash]
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

SKIPPED = ("/provenance", "/run/resumed_from")


def numeric_datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            full = "/" + name
            if isinstance(obj, h5py.Dataset) and not full.startswith(SKIPPED):
                if obj.dtype.kind in "fiu":
                    out[full] = obj[()]
        f.visititems(visit)
    return out


def compare(reference, candidate):
    a, b = numeric_datasets(reference), numeric_datasets(candidate)
    problems = []
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            problems.append(f"{name}: only in {'reference' if name in a else 'resumed'}")
        elif np.shape(a[name]) != np.shape(b[name]):
            problems.append(f"{name}: shape {np.shape(a[name])} vs {np.shape(b[name])}")
        elif not np.array_equal(a[name], b[name]):
            problems.append(f"{name}: values differ")
    return problems, len(a)


def run(cmd, log):
    with open(log, "ab") as out:
        return subprocess.run(cmd, stdout=out, stderr=out).returncode


def start(cmd, log):
    out = open(log, "ab")
    return subprocess.Popen(cmd, stdout=out, stderr=out), out


def complete(path):
    with h5py.File(path, "r") as f:
        return int(f["/run/complete"][()]) == 1


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--granseg", required=True)
    parser.add_argument("--case", required=True)
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--rekill", type=float, default=0.3)
    parser.add_argument("--work", default="/tmp/granseg_crash")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    base = [args.granseg, "dem", args.case, "--threads", str(args.threads)]

    reference = os.path.join(args.work, "reference.h5")
    t0 = time.monotonic()
    if run(base + ["-o", reference], os.path.join(args.work, "reference.log")) != 0:
        sys.exit("crash_resume.py: the reference run failed; see " + args.work + "/reference.log")
    duration = time.monotonic() - t0
    print(f"reference run: {duration:.1f} s")

    failures = 0
    for k in range(args.kills):
        folder = os.path.join(args.work, f"kill{k:02d}")
        os.makedirs(folder)
        target = os.path.join(folder, "out.h5")
        checkpoint = target + ".checkpoint.h5"
        log = os.path.join(folder, "log.txt")
        delay = rng.uniform(0.0, duration)
        process, handle = start(base + ["-o", target], log)
        time.sleep(delay)
        killed = process.poll() is None
        if killed:
            process.send_signal(signal.SIGKILL)
        process.wait()
        handle.close()
        notes = []
        if os.path.exists(target) and not complete(target):
            notes.append("an incomplete file under the output name")
        if os.path.exists(checkpoint):
            with h5py.File(checkpoint, "r") as f:
                step = int(f["/checkpoint/clock"][0])
            notes_ck = f"checkpoint at step {step}"
        else:
            notes_ck = "no checkpoint"
        resumes = 0
        while not os.path.exists(target) or not complete(target):
            cmd = base + ["-o", target] + (["--resume", checkpoint] if os.path.exists(checkpoint) else [])
            if rng.random() < args.rekill and resumes < 5:
                process, handle = start(cmd, log)
                time.sleep(rng.uniform(0.0, duration))
                if process.poll() is None:
                    process.send_signal(signal.SIGKILL)
                process.wait()
                handle.close()
                if os.path.exists(target) and not complete(target):
                    notes.append("an incomplete file under the output name after a re-kill")
                    break
            else:
                code = run(cmd, log)
                if code != 0:
                    notes.append(f"resume exited {code}")
                    break
            resumes += 1
        leftovers = [n for n in os.listdir(folder) if ".partial-" in n]
        if leftovers:
            notes.append("partial files left: " + ", ".join(leftovers))
        problems, compared = compare(reference, target) if os.path.exists(target) else (["no output"], 0)
        notes += problems[:5]
        status = "ok" if not notes else "FAIL"
        failures += status != "ok"
        print(f"kill {k:2d} at {delay:6.2f} s ({'killed' if killed else 'had finished'}, {notes_ck}), "
              f"{resumes} resume(s), {compared} datasets compared: {status}"
              + ("" if not notes else " - " + "; ".join(notes)))
        if status == "ok":
            shutil.rmtree(folder)
    print(f"{args.kills - failures} of {args.kills} kill points give the reference output bit for bit")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

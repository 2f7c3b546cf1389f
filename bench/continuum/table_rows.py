"""One row of the benchmarks' printed tables: the row's label (cells, rtol, ...) and its numbers,
or FAILED and the reason when that run failed (a failed run still goes into the results files)."""


def print_row(label, r, numbers):
    """Prints `label` and numbers(r), or `label FAILED: reason`; returns whether the run succeeded."""
    if "failed" in r:
        print(f"{label} FAILED: {r['failed']}")
        return False
    print(f"{label} {numbers(r)}")
    return True

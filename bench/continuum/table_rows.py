"""The benchmarks' printed tables: a header of right-aligned column names, and one row: the row's
label (cells, rtol, ...) and its numbers, or FAILED and the reason when that run failed (a failed
run still goes into the results files)."""


def print_header(*columns):
    """Prints the column names, each right-aligned to its width: print_header(("cells", 6), ...)."""
    print(" ".join(f"{name:>{width}}" for name, width in columns))


def print_row(label, r, numbers):
    """Prints `label` and numbers(r), or `label FAILED: reason`; returns whether the run succeeded."""
    if "failed" in r:
        print(f"{label} FAILED: {r['failed']}")
        return False
    print(f"{label} {numbers(r)}")
    return True

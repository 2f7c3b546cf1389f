"""The steady benchmark scripts' output: a markdown table printed, and written to a file when asked
(summarise.py writes a fresh file, diagnose.py appends its tables to one)."""


def emit(lines, path=None, mode="w"):
    """Prints the lines as one text; writes it to `path` too (opened with `mode`) when given."""
    text = "\n".join(lines) + "\n"
    print(text)
    if path:
        with open(path, mode) as out:
            out.write(text)

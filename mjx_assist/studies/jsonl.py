"""The studies' output: each result as one JSON line on stdout, and appended to a file where one is named."""

from __future__ import annotations

import json


def emit(row: dict, out: str | None = None):
    """Prints `row` as one JSON line and, if `out` names a file, appends the line there (a lease's raw
    results grow run by run)."""
    line = json.dumps(row)
    print(line, flush=True)
    if out:
        with open(out, "a") as f:
            f.write(line + "\n")

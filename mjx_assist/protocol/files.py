"""Atomic writes: every output goes to a temporary file beside its target and is renamed over it, so that an
interrupted protocol leaves each file either as it was or complete, never half written."""

from __future__ import annotations

import json
import math
import os
import pathlib


def _temp(path: pathlib.Path) -> pathlib.Path:
    # the suffix is kept (.png, .mp4): writers such as imageio pick the format from it
    return path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")


def write_text(path, text: str):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp(path)
    tmp.write_text(text)
    os.replace(tmp, path)


def write_json(path, obj):
    write_text(path, json.dumps(jsonable(obj), indent=1, allow_nan=False) + "\n")


def read_json(path):
    return json.loads(pathlib.Path(path).read_text())


def write_with(path, writer):
    """writer(temporary path) writes the file (a figure, a video); it then replaces `path`."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp(path)
    try:
        writer(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def jsonable(obj):
    """NaN and infinities become null (strict JSON); numpy scalars and arrays become Python values."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if hasattr(obj, "tolist"):
        return jsonable(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj

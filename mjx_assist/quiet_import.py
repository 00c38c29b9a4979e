"""Import mujoco.mjx without the two lines it prints when its optional Warp backend is not installed.

mujoco-mjx tries `import warp` and `mujoco_warp` when it is imported and prints (to stdout, not through
logging) `Failed to import warp: No module named 'warp'` and `Failed to import mujoco_warp: No module named
'warp'`. mjx_assist does not use the Warp backend, so those two exact lines are dropped; anything else printed
during the import (a Warp that is installed but fails, say) still shows, and errors raise as usual. Set
MJX_ASSIST_WARP=1 (asking for the Warp backend, e.g. while installing it) to see the lines.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys

WARP_ENV = "MJX_ASSIST_WARP"
NOT_INSTALLED = (
    "Failed to import warp: No module named 'warp'",
    "Failed to import mujoco_warp: No module named 'warp'",
)


def import_mjx():
    quiet = os.environ.get(WARP_ENV, "") in ("", "0") and "mujoco.mjx" not in sys.modules
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed) if quiet else contextlib.nullcontext():
            import mujoco.mjx  # noqa: F401
    finally:
        sys.stdout.writelines(line for line in printed.getvalue().splitlines(keepends=True)
                              if line.rstrip("\n") not in NOT_INSTALLED)
        sys.stdout.flush()

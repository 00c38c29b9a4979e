"""`import mjx_assist` without mujoco-mjx's "Failed to import warp" lines, and with every other message."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict({k: v for k, v in os.environ.items() if k != "MJX_ASSIST_WARP"}, PYTHONPATH=ROOT)


def test_import_drops_only_the_warp_not_installed_lines(tmp_path):
    (tmp_path / "warp").mkdir()
    (tmp_path / "warp" / "__init__.py").write_text(
        'print("warp: probing the driver")\nraise ImportError("libcuda.so.1: cannot open shared object file")\n')
    code = "import mjx_assist, mujoco.mjx; print('imported')"
    runs = {
        "plain": ENV,
        "asked": dict(ENV, MJX_ASSIST_WARP="1"),
        "broken": dict(ENV, PYTHONPATH=os.pathsep.join([str(tmp_path), ENV["PYTHONPATH"]])),
    }
    procs = {k: subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True) for k, env in runs.items()}
    out = {k: p.communicate(timeout=300)[0] for k, p in procs.items()}
    assert all(p.returncode == 0 for p in procs.values()), out
    not_installed = ["Failed to import warp: No module named 'warp'",
                     "Failed to import mujoco_warp: No module named 'warp'"]
    assert "imported" in out["plain"] and "Failed to import" not in out["plain"], out["plain"]
    if importlib.util.find_spec("warp") is None:
        assert all(line in out["asked"].splitlines() for line in not_installed), out["asked"]
    # a Warp that is there but fails still says so, as does anything else printed during the import
    lines = out["broken"].splitlines()
    assert "warp: probing the driver" in lines, out["broken"]
    assert "Failed to import warp: libcuda.so.1: cannot open shared object file" in lines, out["broken"]

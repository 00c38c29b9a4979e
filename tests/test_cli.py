"""The README's default job and the command-line tools' handling of bad input."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(*args, timeout=900):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.run([sys.executable, "-m", *args], check=False, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)


def test_default_job_zero_policy(tmp_path):
    out = tmp_path / "summary.json"
    r = run("mjx_assist.studies.rollout", "--robot", "jaco", "--envs", "2", "--policy", "zero", "--json", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    summary = json.loads(out.read_text())["summary"]
    # still person and arm: no action penalty, nothing spilled, the return is the distance term
    assert summary["action"][0] == 0.0 and summary["spilled"][0] == 0.0
    assert summary["return"][0] == pytest.approx(summary["distance"][0], rel=1e-3)
    assert -200 < summary["return"][0] < -50


@pytest.mark.parametrize(
    "args, message",
    [
        (("mjx_assist.studies.bench", "--robot", "kuka"), "unknown robot 'kuka'; valid robots: pr2, jaco, baxter, sawyer"),
        (("mjx_assist.studies.rollout", "--robot", "kuka"), "invalid choice: 'kuka'"),
        (("mjx_assist.studies.rollout", "--envs", "0"), "--envs must be at least 1"),
        (("mjx_assist.studies.rollout", "--noise", "0.3"), "--noise must be at least 0, and only the feeder takes it"),
        (("mjx_assist.studies.render", "--robot", "kuka"), "unknown robot 'kuka'"),
        (("mjx_assist.evaluation.cli", "--checkpoint", "r", "--diversity", "2"),
         "--diversity takes a corner in (0, 1], got 2.0"),
        (("mjx_assist.studies.episode_phases", "no_such_run"), "no_such_run is not a run directory (no config.json)"),
    ],
)
def test_bad_arguments_one_line_error(args, message, capsys):
    """In this process (each tool's main()): exit status 2 and the message on stderr, no traceback; the
    same tools' errors from a process are the case below."""
    module = importlib.import_module(args[0])
    with pytest.raises(SystemExit) as stop:
        module.main(list(args[1:]))
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert message in err.strip().splitlines()[-1] and "Traceback" not in err


def test_bad_arguments_through_the_process():
    r = run("mjx_assist.studies.rollout", "--envs", "0", timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1].endswith("--envs must be at least 1") and "Traceback" not in r.stderr


def test_bench_keeps_the_figures_of_the_configurations_that_ran(tmp_path, monkeypatch):
    """A lease's benchmark where one implementation cannot load (2026-12-21: warp-lang missing on the GPU
    host) still records the others, line by line as they finish, and ends with one line naming the failures."""
    from mjx_assist.studies import bench

    def measure(robot, batch, steps, repeats, variant="faithful", impl="jax", warp_deterministic=False):
        if impl == "warp":
            raise ModuleNotFoundError("No module named 'warp'\nmore")
        return {"robot": robot, "impl": impl, "batch": batch, "fusion_barrier": True, "device": "cpu",
                "compile_s": 1.0, "env_steps_per_s": 10}

    monkeypatch.setattr(bench, "measure", measure)
    out = tmp_path / "bench.jsonl"
    with pytest.raises(SystemExit) as stop:
        bench.main(["--robot", "jaco", "--batch", "8", "16", "--impl", "warp", "jax", "--out", str(out)])
    message = str(stop.value.code)
    assert message.startswith("bench: 2 configuration(s) failed") and "No module named 'warp'" in message
    assert "\n" not in message
    assert [(r["impl"], r["batch"]) for r in map(json.loads, out.read_text().splitlines())] == [("jax", 8), ("jax", 16)]


def test_bench_compile_only_compiles_every_configuration_and_runs_none(tmp_path, monkeypatch, capsys):
    """--compile-only (filling JAX's persistent cache before a timed run): each robot, batch and impl's rollout
    is lowered and compiled with the steps asked, none is called, and nothing is written to --out."""
    from mjx_assist.studies import bench

    compiled = []

    class Rollout:
        def __init__(self, env, batch, steps):
            self.config = (env, batch, steps)

        def lower(self, key):
            return self

        def compile(self):
            compiled.append(self.config)

        def __call__(self, *args):
            raise AssertionError("--compile-only ran a rollout")

    monkeypatch.setattr(bench, "make_env", lambda robot, model_edit=None, impl="jax", worlds=None,
                        warp_deterministic=False: (robot, impl, worlds, warp_deterministic))
    monkeypatch.setattr(bench, "make_rollout", Rollout)
    out = tmp_path / "bench.jsonl"
    bench.main(["--compile-only", "--robot", "jaco", "pr2", "--batch", "8", "16", "--steps", "3", "--impl", "jax",
                "warp", "--out", str(out)])
    assert compiled == [((r, i, b if i == "warp" else None, False), b, 3) for r in ("jaco", "pr2") for b in (8, 16)
                        for i in ("jax", "warp")]
    assert not out.exists() and capsys.readouterr().out.count("compiled ") == 8
    # Warp's deterministic kernels reach the Warp envs only
    compiled.clear()
    bench.main(["--compile-only", "--batch", "8", "--steps", "3", "--impl", "jax", "warp", "--warp-deterministic"])
    assert compiled == [(("jaco", "jax", None, False), 8, 3), (("jaco", "warp", 8, True), 8, 3)]
    with pytest.raises(SystemExit):
        bench.main(["--compile-only", "--engine", "pybullet"])

"""train.py and eval.py on the feeding env with a tiny budget: every method, eval on its checkpoint,
resume equal to an uninterrupted run, cross-play, and one-line errors for bad input.

The runs start as parallel processes (the CPU path spends its time compiling) and share the tests' JAX
compilation cache, so identical programs (a resumed run, eval of two methods with the same receiver
networks) compile once.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import jax
import numpy as np
import pytest

from mjx_assist.agents.methods import METHODS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TINY = ("--robot", "jaco", "--preset", "paper", "--num-envs", "2", "--steps-per-env", "10")
# TD3 with a tiny budget: learning starts at once, on small batches
TINY_TD3 = ("--start-steps", "10", "--update-after", "10", "--batch-size", "8", "--replay-size", "100")


def tiny(method):
    return TINY + (TINY_TD3 if METHODS[method].off_policy else ())


def start(script, *args):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.Popen([sys.executable, os.path.join(ROOT, script), *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc, timeout=1500):
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err[-3000:]
    return out, err


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One trained run (2 epochs of 20 steps) per method with its eval.json; then the adversarial run resumed
    to 4 epochs beside an uninterrupted 4-epoch run, and a cross-play evaluation. Ordered so that every
    program compiles once: the later phases reuse the compilation cache."""
    base = tmp_path_factory.mktemp("cli")
    dirs = {m: base / m for m in METHODS}
    # the PPO methods, then the TD3 ones: six real-env compiles at once on a 2-core machine take too long each
    for family in (False, True):
        procs = [start("train.py", *tiny(m), "--method", m, "--total-steps", "40", "--run-dir", str(d))
                 for m, d in dirs.items() if METHODS[m].off_policy == family]
        for p in procs:
            finish(p)
    outputs = {}
    # ppo-lppo and ppo-lppo-adv evaluate with the same networks: one compile serves both; and one evaluation
    # alone first, so that the others read its env step from the cache instead of all compiling it at once
    evals = {m: ("eval.py", "--checkpoint", str(dirs[m]), "--episodes", "2") for m in METHODS if m != "ppo-lppo-adv"}
    # cross-play across the families: a PPO caregiver with an LTD3 receiver, and a TD3 one with an LPPO one
    evals["ppo+ltd3"] = ("eval.py", "--checkpoint", str(dirs["ppo-ppo"]), "--receiver", str(dirs["td3-ltd3"]),
                         "--episodes", "2", "--z", "0.5", "0.5", "--json", str(base / "ppo+ltd3.json"))
    evals["td3+lppo"] = ("eval.py", "--checkpoint", str(dirs["td3-td3"]), "--receiver", str(dirs["ppo-lppo"]),
                         "--episodes", "2", "--json", str(base / "td3+lppo.json"))
    phases = [
        {"ppo-ppo": evals.pop("ppo-ppo")},
        evals,
        {"ppo-lppo-adv": ("eval.py", "--checkpoint", str(dirs["ppo-lppo-adv"]), "--episodes", "2"),
         "cross": ("eval.py", "--checkpoint", str(dirs["ppo-ppo"]), "--receiver", str(dirs["ppo-lppo"]),
                   "--episodes", "2", "--z", "0.9", "-0.9", "--json", str(base / "cross.json"),
                   "--video", str(base / "cross.mp4")),
         "resume": ("train.py", "--resume", str(dirs["ppo-lppo-adv"]), "--total-steps", "80"),
         "full": ("train.py", *TINY, "--method", "ppo-lppo-adv", "--total-steps", "80", "--run-dir", str(base / "full"))},
    ]
    for phase in phases:
        procs = {k: start(*cmd) for k, cmd in phase.items()}
        for k, p in procs.items():
            outputs[k] = finish(p)[0]
    return base, dirs, outputs


@pytest.mark.parametrize("method", sorted(METHODS))
def test_cli_trains_each_method_and_eval_reads_its_checkpoint(runs, method):
    _, dirs, outputs = runs
    d = dirs[method]
    assert (d / "checkpoints" / "4" if method == "ppo-lppo-adv" else d / "checkpoints" / "2").is_dir()
    assert (d / "config.json").is_file() and (d / "learning_curve.png").is_file()
    rows = (d / "metrics.csv").read_text().splitlines()
    assert rows[0].startswith("epoch,env_steps,seed") and len(rows) == (5 if method == "ppo-lppo-adv" else 3)
    summary = json.loads((d / "eval.json").read_text())
    assert summary["method"] == method and summary["env_steps"] == 40 and summary["episodes_per_seed"] == 2
    mean = summary["mean"]
    # the episode sums add up to the return, as the env's metrics do per step
    terms = ("distance", "action", "food", "ee_velocity", "force", "high_force", "food_hit", "food_velocity")
    assert sum(mean[t] for t in terms) == pytest.approx(mean["return"], rel=1e-4)
    assert -400 < mean["return"] < 0
    assert "return" in outputs[method] and "±" in outputs[method]


def test_resume_matches_uninterrupted_and_cross_play(runs):
    base, dirs, _ = runs
    cut, full = dirs["ppo-lppo-adv"], base / "full"
    strip = lambda p: [r.split(",")[:3] + r.split(",")[4:] for r in p.read_text().splitlines()]
    a, b = strip(cut / "metrics.csv"), strip(full / "metrics.csv")
    assert len(a) == 5 and a == b  # every metric of all 4 epochs, bit for bit (steps/s aside)

    from mjx_assist.evaluate import LoadedRun

    run_a, run_b = LoadedRun(cut), LoadedRun(full)
    assert run_a.meta["epoch"] == run_b.meta["epoch"] == 4
    for x, y in zip(jax.tree.leaves(run_a.params), jax.tree.leaves(run_b.params)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))

    cross = json.loads((base / "cross.json").read_text())
    assert cross["method"] == "ppo-ppo" and cross["receiver_method"] == "ppo-lppo" and cross["z"] == [0.9, -0.9]
    assert (base / "cross.mp4").stat().st_size > 10_000  # 200 rendered frames of the first episode
    for name, caregiver, receiver in (("ppo+ltd3", "ppo-ppo", "td3-ltd3"), ("td3+lppo", "td3-td3", "ppo-lppo")):
        pair = json.loads((base / f"{name}.json").read_text())
        assert (pair["method"], pair["receiver_method"]) == (caregiver, receiver)
        assert -400 < pair["mean"]["return"] < 0
        # not the caregiver's own pairing: its own receiver gives other episodes
        assert pair["mean"]["return"] != json.loads((dirs[caregiver] / "eval.json").read_text())["mean"]["return"]


@pytest.mark.parametrize(
    "script, args, message",
    [
        ("train.py", ("--robot", "kuka"), "unknown robot 'kuka'; valid: pr2, jaco, baxter, sawyer"),
        ("train.py", ("--method", "sac"),
         "unknown method 'sac'; valid: ppo-ppo, ppo-lppo, ppo-lppo-adv, td3-td3, td3-ltd3, td3-ltd3-adv"),
        ("train.py", ("--method", "ppo-ppo", "--batch-size", "8"), "--batch-size applies to the TD3 methods"),
        ("train.py", ("--method", "td3-td3", "--replay-size", "10"), "exceed td3.replay_size (10)"),
        ("train.py", ("--preset", "slow"), "unknown preset 'slow'; valid: fast, paper"),
        ("train.py", ("--robot-angles", "polar"), "unknown robot-angles 'polar'; valid: wrapped, sincos"),
        ("train.py", ("--num-envs", "0"), "run.num_envs must be an integer of at least 1, got 0"),
        ("train.py", ("--resume", "/nonexistent/run"), "/nonexistent/run is not a run directory"),
        ("eval.py", ("--checkpoint", "/nonexistent/run"), "no run directory /nonexistent/run"),
        ("train.py", ("--coordinator", "localhost:1"), "--coordinator needs --num-processes and --process-id"),
        ("train.py", ("--coordinator", "localhost:1", "--num-processes", "2", "--process-id", "2"),
         "--process-id must be in [0, 2)"),
    ],
)
def test_bad_input_gives_one_line_error(script, args, message):
    p = start(script, *args)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 2, err[-2000:]
    assert message in err and "Traceback" not in err


def test_distributed_without_a_cluster_gives_one_line_error():
    p = start("train.py", "--distributed", "--total-steps", "100")
    _, err = p.communicate(timeout=300)
    assert p.returncode == 1, err[-2000:]
    assert "train.py: error: cannot join a multi-host run: coordinator_address should be defined" in err
    assert "Traceback" not in err


def test_existing_run_is_not_overwritten_and_corrupt_checkpoint_is_reported(runs, tmp_path):
    _, dirs, _ = runs
    d = dirs["ppo-ppo"]
    before = (d / "metrics.csv").read_text()
    p = start("train.py", *TINY, "--method", "ppo-ppo", "--total-steps", "40", "--run-dir", str(d))
    _, err = p.communicate(timeout=300)
    assert p.returncode != 0 and "already holds a run" in err and "Traceback" not in err
    assert (d / "metrics.csv").read_text() == before

    broken = tmp_path / "broken"
    (broken / "checkpoints" / "2").mkdir(parents=True)
    (broken / "config.json").write_text((d / "config.json").read_text())
    (broken / "checkpoints" / "2" / "policies").write_text("not a checkpoint")
    p = start("eval.py", "--checkpoint", str(broken))
    _, err = p.communicate(timeout=300)
    assert p.returncode == 2 and "checkpoint" in err and "Traceback" not in err, err[-2000:]


def test_eval_names_a_truncated_checkpoint(runs, tmp_path):
    """eval.py stops with one line naming the checkpoint it cannot read, rather than evaluating an older one."""
    _, dirs, _ = runs
    cut = tmp_path / "cut"
    shutil.copytree(dirs["ppo-lppo-adv"], cut)  # checkpoints 2 and 4 (resumed)
    files = [f for f in (cut / "checkpoints" / "4" / "policies").rglob("*") if f.is_file() and f.parent.name == "d"]
    biggest = max(files, key=lambda f: f.stat().st_size)
    os.truncate(biggest, biggest.stat().st_size // 2)
    p = start("eval.py", "--checkpoint", str(cut), "--episodes", "2")
    _, err = p.communicate(timeout=300)
    assert p.returncode == 2 and "Traceback" not in err, err[-2000:]
    line = next(x for x in err.splitlines() if x.startswith("eval.py: error: "))
    assert line.startswith(f"eval.py: error: cannot read checkpoint {cut}/checkpoints/4: ")
    assert line.endswith(f"(train.py --resume {cut} sets it aside and trains again from the newest readable checkpoint)")

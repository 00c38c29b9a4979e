"""Runs that can be left alone, on the probe task: checkpoint retention, truncated checkpoints (a one-line
error naming them; resume falls back to the newest readable one), a run killed with SIGKILL mid-save, and
the CPU time estimate."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import jax
import numpy as np
import pytest
from cli_scripts import script
from probe_env import ProbeEnv

from mjx_assist.config import RunConfig, TrainConfig
from mjx_assist.training import Trainer, run_log, train
from mjx_assist.training.checkpoint import CheckpointError, Checkpoints, read_config, write_config

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([ROOT, HERE]))
EPOCH_STEPS = 8 * 10


def probe_cfg(run_dir, **run):
    """6 epochs of 80 steps, a checkpoint every 2: the shapes of test_training.py's probe runs, so that the
    compilation cache serves both files."""
    run = {"total_steps": EPOCH_STEPS * 6, "keep_checkpoints": 2, **run}
    return TrainConfig.preset("fast", method="ppo-lppo-adv", num_envs=8, steps_per_env=10, log_every=2,
                              checkpoint_every=2, run_dir=str(run_dir), **run)


def listing(run_dir):
    return sorted(os.listdir(run_dir / "checkpoints"))


def copy_run(src, dst):
    """A copy of a run directory under another name (config.json names its directory)."""
    shutil.copytree(src, dst)
    write_config(dst, read_config(src).with_run(run_dir=str(dst)))
    return read_config(dst)


def truncate(run_dir, epoch, item="carry"):
    """Cut the largest array file of one item of a checkpoint to half its size; returns its path."""
    files = [f for f in (run_dir / "checkpoints" / str(epoch) / item).rglob("*") if f.is_file() and f.parent.name == "d"]
    f = max(files, key=lambda f: f.stat().st_size)
    os.truncate(f, f.stat().st_size // 2)
    return f


def assert_same_run(a, b):
    """Equal final training state and per-epoch metrics (steps/s aside)."""
    trainer = Trainer(read_config(a), ProbeEnv())
    like = jax.eval_shape(trainer._init, 0)
    for x, y in zip(jax.tree.leaves(Checkpoints(a).restore(like)), jax.tree.leaves(Checkpoints(b).restore(like))):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    strip = lambda p: [r[:3] + r[4:] for r in csv.reader((p / "metrics.csv").read_text().splitlines())]
    assert strip(a) == strip(b)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return tmp_path_factory.mktemp("hygiene")


@pytest.fixture(scope="module")
def child(base):
    """A child process training the run to kill (killed_save.py), started first so that it compiles while
    this process trains the uninterrupted run."""
    cfg = probe_cfg(base / "killed")
    (base / "killed.json").write_text(cfg.to_json())
    with open(base / "child.log", "w") as log:
        proc = subprocess.Popen([sys.executable, os.path.join(HERE, "killed_save.py"), str(base / "killed.json"), "4",
                                 str(base / "saving")], env=ENV, stdout=log, stderr=subprocess.STDOUT)
    yield proc, cfg, base / "saving"
    if proc.poll() is None:
        proc.kill()
        proc.wait()


@pytest.fixture(scope="module")
def full(base, child):
    """An uninterrupted 6-epoch run keeping 2 checkpoints, and the checkpoints there were after each save."""
    run_dir = base / "full"
    seen = []
    train(probe_cfg(run_dir), env=ProbeEnv(), progress_fn=lambda *_: seen.append(listing(run_dir)))
    return run_dir, seen


# ------------------------------------------------------------------------------------------------- retention
def test_retention_keeps_the_newest_and_never_less_than_one_complete(full):
    _, seen = full
    # an older one is deleted only once a newer checkpoint is complete (no temporary dirs left either)
    assert seen == [["2"], ["2", "4"], ["4", "6"]]


def test_keep_checkpoints_config_and_flag(tmp_path):
    assert RunConfig().keep_checkpoints == 3
    with pytest.raises(ValueError, match=r"^run.keep_checkpoints must be an integer of at least 1, got 0$"):
        probe_cfg(tmp_path, keep_checkpoints=0)
    # a config.json written before the field existed reads with the default
    old = json.loads(probe_cfg(tmp_path).to_json())
    del old["run"]["keep_checkpoints"]
    assert TrainConfig.from_json(json.dumps(old)).run.keep_checkpoints == 3

    cli = script("train")
    cfg, resume, _ = cli.parse(["--keep-checkpoints", "5", "--run-dir", str(tmp_path / "run")])
    assert cfg.run.keep_checkpoints == 5 and not resume
    write_config(tmp_path / "run", cfg)
    cfg, resume, _ = cli.parse(["--resume", str(tmp_path / "run"), "--keep-checkpoints", "1"])
    assert cfg.run.keep_checkpoints == 1 and resume


# ------------------------------------------------------------------------------------ truncated checkpoints
def test_truncated_checkpoint_is_named_and_resume_falls_back(full, tmp_path, capsys):
    run_dir, _ = full
    # fewer kept from now on, and other kernels (train.py --resume --no-deterministic-ops --no-autotune: on a
    # CPU the same programs)
    cfg = copy_run(run_dir, tmp_path / "cut").with_run(keep_checkpoints=1, deterministic_ops=False, autotune=False)
    damaged = truncate(tmp_path / "cut", 6)
    truncate(tmp_path / "cut", 6, "policies")
    store = Checkpoints(tmp_path / "cut")
    like = jax.eval_shape(Trainer(cfg, ProbeEnv())._init, 0)
    named = rf"^cannot read checkpoint {tmp_path}/cut/checkpoints/6: [^\n]+$"
    with pytest.raises(CheckpointError, match=named):
        store.restore(like)
    with pytest.raises(CheckpointError, match=named):  # what eval.py reads
        store.restore_policies({a: s.params for a, s in like.agents.items()})
    store.close()

    capsys.readouterr()
    out = train(cfg, env=ProbeEnv(), resume=True)
    err = capsys.readouterr().err
    aside = tmp_path / "cut" / "unreadable_checkpoints" / "6"
    warning = (f"warning: cannot read checkpoint {tmp_path}/cut/checkpoints/6: ")
    line = next(x for x in err.splitlines() if x.startswith(warning))
    assert line.endswith(f"; moved it to {aside}; resuming from {tmp_path}/cut/checkpoints/4")
    # set aside, not deleted; epochs 5 and 6 trained again from checkpoint 4, as the uninterrupted run did,
    # and checkpoint 4 deleted once the new 6 was complete (one kept)
    assert (aside / damaged.relative_to(tmp_path / "cut" / "checkpoints" / "6")).is_file()
    assert out["epochs"] == 6 and listing(tmp_path / "cut") == ["6"]
    assert_same_run(run_dir, tmp_path / "cut")


def test_resume_with_no_readable_checkpoint_is_a_one_line_error(full, tmp_path):
    run_dir, _ = full
    cfg = copy_run(run_dir, tmp_path / "bad")
    for epoch in (4, 6):
        truncate(tmp_path / "bad", epoch)
    with pytest.raises(CheckpointError, match=rf"^no readable checkpoint in {tmp_path}/bad: {tmp_path}/bad/checkpoints/6:"
                                              rf" [^\n]+; {tmp_path}/bad/checkpoints/4: [^\n]+$"):
        train(cfg, env=ProbeEnv(), resume=True)
    assert listing(tmp_path / "bad") == ["4", "6"]  # nothing moved


# ------------------------------------------------------------------------------------ killed mid-save
def test_run_killed_mid_save_resumes_to_the_same_result(full, child):
    run_dir, _ = full
    proc, cfg, marker = child
    killed = run_dir.parent / "killed"
    deadline = time.monotonic() + 600
    while not marker.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    if not marker.exists():
        pytest.fail(f"the child never reached the save of epoch 4:\n{(killed.parent / 'child.log').read_text()[-3000:]}")
    os.kill(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=60) == -signal.SIGKILL

    # checkpoint 2 complete, checkpoint 4 only as orbax's temporary directory
    assert listing(killed) == ["2", "4.orbax-checkpoint-tmp"]
    assert Checkpoints(killed).steps() == [2]
    out = train(cfg, env=ProbeEnv(), resume=True)
    assert out["epochs"] == 6 and listing(killed) == ["4", "6"]  # the temporary dir replaced by the new save
    assert_same_run(run_dir, killed)


# ------------------------------------------------------------------------------------------- CPU estimate
def test_cpu_estimate_after_the_first_timed_call(tmp_path, capsys):
    class Interrupt(Exception):
        pass

    def stop(steps, metrics):
        raise Interrupt

    total = 10**8  # per seed: the probe's 6 M-step run would take hours here
    with pytest.raises(Interrupt):
        train(probe_cfg(tmp_path / "run", total_steps=total), env=ProbeEnv(), progress_fn=stop)
    err = capsys.readouterr().err
    m = re.search(r"no GPU: ([\d,]+) env steps/s measured \(1 seed\); the remaining ([\d,]+) steps per seed take "
                  r"about ([\d.]+) (seconds|minutes|hours|days) here\n", err)
    assert m, err
    sps, left = (int(x.replace(",", "")) for x in m.groups()[:2])
    assert left == -(-total // EPOCH_STEPS) * EPOCH_STEPS - 2 * EPOCH_STEPS  # after the first call's 2 epochs
    unit = {"seconds": 1, "minutes": 60, "hours": 3600, "days": 86400}
    assert float(m[3]) * unit[m[4]] == pytest.approx(left / sps, rel=0.05)
    m = re.search(r"\nfor a shorter run pass a smaller --total-steps \(env steps per seed, whole epochs of 80\): "
                  r"--total-steps (\d+) takes about ([\d.]+) (seconds|minutes|hours) here\n", err)
    assert m, err
    budget = int(m[1])
    # whole epochs, at most an hour (sps was rounded to a whole number when printed)
    assert budget % EPOCH_STEPS == 0 and 3600 * (sps - 0.5) - EPOCH_STEPS < budget <= 3600 * (sps + 0.5)
    assert float(m[2]) * unit[m[3]] == pytest.approx(budget / sps, rel=0.05)


def test_cpu_estimate_text():
    # 100 steps/s per seed: 60,000 s for the rest; 7 epochs (3,584 s) fit in an hour
    text = run_log.cpu_estimate(300.0, 3, 6_000_000, 51_200)
    assert text.splitlines() == [
        "no GPU: 300 env steps/s measured (3 seeds); the remaining 6,000,000 steps per seed take about 16.7 hours here",
        ("for a shorter run pass a smaller --total-steps (env steps per seed, whole epochs of 51,200): "
         "--total-steps 358400 takes about 60 minutes here")]
    assert run_log.cpu_estimate(300.0, 1, 9_000, 100) == (
        "no GPU: 300 env steps/s measured (1 seed); the remaining 9,000 steps per seed take about 30 seconds here")
    assert [run_log.duration(s) for s in (1, 200, 7200, 3 * 86400)] == [
        "about 1 second", "about 3 minutes", "about 2.0 hours", "about 3.0 days"]


def test_a_gpu_runs_policies_read_on_this_cpu(tmp_path):
    """The policies an H100 lease brought back (docs/bench/protocol/jaco/policies): orbax records the device
    that wrote each array (cuda:0) and, unless told where to put it, restores it there, which a CPU host lacks.
    No jit: the env is built, not stepped."""
    import pathlib
    import tarfile

    from mjx_assist.evaluation.runs import LoadedRun

    name = "jaco-ppo-lppo-adv-s0x3-6000000"
    archive = pathlib.Path(__file__).parents[1] / "docs/bench/protocol/jaco/policies" / f"pol-{name}.tgz"
    with tarfile.open(archive) as t:
        t.extractall(tmp_path, filter="data")
    run = LoadedRun(tmp_path / "runs" / name)
    assert run.meta["env_steps"] == 6_041_600 and run.cfg.run.num_seeds == 3
    leaves = jax.tree.leaves(run.params)
    assert all(leaf.shape[0] == 3 and np.isfinite(np.asarray(leaf)).all() for leaf in leaves)
    assert {d.platform for leaf in leaves for d in leaf.devices()} == {jax.devices()[0].platform}
    # trained weights, not a fresh init: the seeds' policies differ
    first = np.asarray(leaves[0])
    assert not np.allclose(first[0], first[1])

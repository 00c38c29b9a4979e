"""studies/repeat_train: two runs' metrics and last policies compared exactly, on the probe task (CPU: the same
seed repeats, another seed does not), and the command line's one-line errors."""

from __future__ import annotations

import csv

import pytest
from probe_env import ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.studies import repeat_train
from mjx_assist.training import train

CFG = TrainConfig.preset("fast", method="ppo-ppo", num_envs=8, steps_per_env=10, log_every=1, checkpoint_every=2)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("repeat_train")
    dirs = {}
    for name, seed in (("a", 0), ("b", 0), ("other", 1)):
        dirs[name] = root / name
        train(CFG.with_run(run_dir=str(dirs[name]), seed=seed, total_steps=8 * 10 * 3), env=ProbeEnv())
    return dirs


def test_the_same_seed_repeats_and_another_does_not(runs):
    same = repeat_train.compare_runs(runs["a"], runs["b"], env=ProbeEnv())
    assert same["metrics_identical"] and same["policies_identical"] and same["max_abs_dparam"] == 0.0
    assert same["metric_rows"] == [3, 3] and same["first_epoch_differing"] is None
    other = repeat_train.compare_runs(runs["a"], runs["other"], env=ProbeEnv())
    assert not other["metrics_identical"] and not other["policies_identical"] and other["max_abs_dparam"] > 0
    assert other["first_epoch_differing"] == 1 and "train/episode_return" in other["columns_differing"]
    assert all(not c.startswith("perf/") for c in other["columns_differing"])


def test_the_first_difference_is_found_where_it_is(runs, tmp_path):
    """One value of a copy's metrics.csv changed by 1e-6 at its third epoch: found there, with its relative
    size; a different perf/ column (wall time) is not a difference."""
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(runs["a"], copy)
    with open(copy / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    column = next(k for k in rows[2] if k.startswith("train/") and rows[2][k] not in ("", "nan"))
    value = float(rows[2][column])
    rows[2][column] = repr(value * (1 + 1e-6))
    for r in rows:
        r["perf/sps"] = "1"
    with open(copy / "metrics.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = repeat_train.compare_metrics(runs["a"], copy)
    assert not out["metrics_identical"] and out["first_epoch_differing"] == int(rows[2]["epoch"]) == 3
    assert out["columns_differing"] == [column]
    assert out["largest_relative_difference"] == pytest.approx(1e-6, rel=1e-3)


@pytest.mark.parametrize("args, message", [
    ([], "give train.py's arguments after --"),
    (["--", "--robot", "jaco", "--run-dir", "x"], "leave out --run-dir and --resume"),
])
def test_bad_arguments_give_one_line_errors(args, message, capsys):
    with pytest.raises(SystemExit):
        repeat_train.main(args)
    assert message in capsys.readouterr().err


def test_each_flag_setting_gets_its_own_pair_of_runs_and_a_line(runs, monkeypatch, tmp_path, capsys):
    """main() trains a pair per XLA_FLAGS setting (here the probe's runs stand in for train.py's) and writes
    one JSON line each, naming the setting and train.py's arguments."""
    import json

    asked = []

    def pair(train_args, flags, work):
        asked.append((train_args, flags))
        return (runs["a"], runs["b"]) if flags == "" else (runs["a"], runs["other"])

    monkeypatch.setattr(repeat_train, "train_twice", pair)
    monkeypatch.setattr(repeat_train, "compare_policies", lambda a, b, env=None: {"policies_identical": a == b})
    out = tmp_path / "lines.jsonl"
    repeat_train.main(["--xla-flags=", "--xla-flags=--xla_gpu_deterministic_ops=true", "--out", str(out), "--",
                       "--robot", "jaco", "--method", "ppo-ppo"])
    lines = [json.loads(x) for x in out.read_text().splitlines()]
    assert asked == [(["--robot", "jaco", "--method", "ppo-ppo"], ""),
                     (["--robot", "jaco", "--method", "ppo-ppo"], "--xla_gpu_deterministic_ops=true")]
    assert [(x["xla_flags"], x["metrics_identical"]) for x in lines] == [
        ("", True), ("--xla_gpu_deterministic_ops=true", False)]
    assert lines[0]["train_args"] == "--robot jaco --method ppo-ppo" and lines[0]["device"]
    assert capsys.readouterr().out.count("\n") == 2

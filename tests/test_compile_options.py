"""run.deterministic_ops: on a GPU every program of a run, and the evaluation's, is compiled with XLA's
deterministic ops (a seed repeats across processes with them: next17), with XLA's autotuner off (run.autotune),
or with run.autotune_cache with its autotuning kept in a directory (next19); on a CPU none gets an option."""

from __future__ import annotations

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from cli_scripts import script
from probe_env import ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.evaluation.engine import Engine
from mjx_assist.protocol.plan import same_run
from mjx_assist.studies import bench_train
from mjx_assist.training import compile_options, make_trainer

DET = (("xla_gpu_deterministic_ops", True),)


def options(jitted, *args) -> tuple:
    return jitted.lower(*args)._lowering._compiler_options_kvs


@pytest.fixture
def on_gpu(monkeypatch):
    """JAX's default backend reported as a GPU to compile_options alone (the programs still lower for the CPU)."""
    monkeypatch.setattr(compile_options, "_default_platform", lambda: "gpu")


def probe_trainer(**run):
    cfg = TrainConfig.preset("fast", method="td3-ltd3-adv", num_envs=4, steps_per_env=2, total_steps=16,
                             td3={"hidden": (8, 8), "batch_size": 4, "replay_size": 64}, **run)
    return make_trainer(cfg, ProbeEnv())


@pytest.mark.parametrize("deterministic", [True, False])
def test_every_program_of_a_run_gets_the_option_on_a_gpu_only_when_asked(on_gpu, deterministic):
    trainer = probe_trainer(deterministic_ops=deterministic)
    want = DET if deterministic else ()
    carry = jax.eval_shape(trainer._init, 0)
    assert options(trainer.run, carry, np.int32(1)) == want
    assert options(trainer._init_jit, 0, carry.rollout.env) == want
    assert options(trainer._env_keys_jit, 0) == want
    assert options(trainer._reset, trainer._env_keys(0)) == want


def test_the_autotune_cache_reaches_every_program_on_a_gpu_without_the_deterministic_ops(on_gpu, tmp_path):
    """run.autotune_cache: XLA's per-fusion autotuning kept in a directory (made if missing) that later compiles
    read (next19: a shared one repeated TD3-TD3 and PPO-LPPO-adv without the deterministic ops); refused beside
    them, in the config and in both CLIs with one line; set again on resume; no option on a CPU; the same run to
    the protocol."""
    cache = tmp_path / "at" / "cache"
    trainer = probe_trainer(deterministic_ops=False, autotune_cache=str(cache))
    want = (("xla_gpu_per_fusion_autotune_cache_dir", str(cache)),)
    carry = jax.eval_shape(trainer._init, 0)
    assert options(trainer.run, carry, np.int32(1)) == want
    assert options(trainer._env_keys_jit, 0) == want and cache.is_dir()
    with pytest.raises(ValueError, match="run.autotune_cache keeps the autotuner's choices"):
        probe_trainer(autotune_cache=str(cache))  # deterministic_ops on (the default)
    train_cli = script("train")
    parse = lambda *a: train_cli.parse([*a, "--run-dir", str(tmp_path / "x")])[0].run  # noqa: E731
    assert parse("--no-deterministic-ops", "--autotune-cache", "d").autotune_cache == "d"
    assert parse().autotune_cache == ""
    with pytest.raises(SystemExit):
        parse("--autotune-cache", "d")
    run = tmp_path / "old"
    run.mkdir()
    stored = TrainConfig.preset("fast", method="td3-td3", deterministic_ops=False, autotune_cache="d")
    (run / "config.json").write_text(stored.to_json())
    resumed = lambda *a: train_cli.parse(["--resume", str(run), *a])[0].run  # noqa: E731
    assert resumed().autotune_cache == "d" and resumed("--autotune-cache", "").autotune_cache == ""
    both = resumed("--deterministic-ops", "--autotune-cache", "")  # together, though each alone contradicts
    assert both.deterministic_ops and both.autotune_cache == ""
    assert same_run(stored, stored.with_run(autotune_cache="", deterministic_ops=True))
    assert bench_train.parse(["--no-deterministic-ops", "--autotune-cache", "d"])[0].autotune_cache == "d"
    with pytest.raises(SystemExit):
        bench_train.parse(["--autotune-cache", "d"])


def test_autotuning_off_reaches_every_program_on_a_gpu_and_xla_knows_each_option(on_gpu, tmp_path):
    """run.autotune false: every program compiled with XLA's autotuner off (next17: TD3-TD3 repeated; next20:
    5.6 % slower than autotuned where the deterministic ops cost 62 %); refused beside the deterministic ops and
    beside an autotune cache, in the config and both CLIs; set again on resume; a run stored before the field
    reads as autotuned; the same run to the protocol."""
    trainer = probe_trainer(deterministic_ops=False, autotune=False)
    want = (("xla_gpu_autotune_level", 0),)
    carry = jax.eval_shape(trainer._init, 0)
    assert options(trainer.run, carry, np.int32(1)) == want
    assert options(trainer._env_keys_jit, 0) == want
    # each option's name and type as XLA reads them: a misspelt one fails this compile, on a CPU too
    for args in ((True,), (False, str(tmp_path / "c")), (False, "", False)):
        opts = compile_options.compiler_options(*args)
        assert jax.jit(lambda x: x + 1, compiler_options=opts)(1.0) == 2.0, opts
    with pytest.raises(ValueError, match="run.autotune false is a route"):
        probe_trainer(autotune=False)  # deterministic_ops on (the default)
    with pytest.raises(ValueError, match="run.autotune false turns the autotuner off"):
        probe_trainer(deterministic_ops=False, autotune=False, autotune_cache=str(tmp_path / "c"))
    train_cli = script("train")
    parse = lambda *a: train_cli.parse([*a, "--run-dir", str(tmp_path / "x")])[0].run  # noqa: E731
    assert parse("--no-deterministic-ops", "--no-autotune").autotune is False and parse().autotune is True
    with pytest.raises(SystemExit):
        parse("--no-autotune")
    run = tmp_path / "old"
    run.mkdir()
    stored = TrainConfig.preset("fast", method="td3-td3", deterministic_ops=False, autotune=False)
    (run / "config.json").write_text(stored.to_json())
    resumed = lambda *a: train_cli.parse(["--resume", str(run), *a])[0].run  # noqa: E731
    assert resumed().autotune is False and resumed("--autotune").autotune is True
    both = resumed("--deterministic-ops", "--autotune")  # together, though each alone contradicts the other
    assert both.deterministic_ops and both.autotune
    assert same_run(stored, stored.with_run(autotune=True, deterministic_ops=True))
    before = json.loads(TrainConfig.preset("fast", method="td3-td3").to_json())
    del before["run"]["autotune"]
    assert TrainConfig.from_json(json.dumps(before)).run.autotune is True
    assert bench_train.parse(["--no-deterministic-ops", "--no-autotune"])[0].autotune is False
    with pytest.raises(SystemExit):
        bench_train.parse(["--no-autotune"])


def test_a_cpu_gets_no_option():
    # the default (deterministic_ops on) changes nothing on a CPU: no other program, no other cache key
    assert jax.default_backend() == "cpu"
    trainer = probe_trainer()
    assert trainer.cfg.run.deterministic_ops and trainer.compiler_options is None
    assert compile_options.compiler_options(False, "/nonexistent/at") is None  # nor the autotune cache's
    assert compile_options.compiler_options(False, "", False) is None  # nor autotuning off
    assert options(trainer._env_keys_jit, 0) == ()


def test_the_evaluation_programs_get_the_option_on_a_gpu(on_gpu):
    start, _ = Engine(ProbeEnv(), episodes=2)._make_program([], [], record=False)
    assert options(start, {"resets": jax.ShapeDtypeStruct((1, 2, 2), jnp.uint32)}) == DET


def test_train_py_sets_it_fresh_and_on_resume(tmp_path):
    train_cli = script("train")
    parse = lambda *a: train_cli.parse([*a, "--run-dir", str(tmp_path / "x")])[0].run.deterministic_ops
    assert parse() is True and parse("--no-deterministic-ops") is False
    run = tmp_path / "old"
    run.mkdir()
    (run / "config.json").write_text(TrainConfig.preset("fast", method="td3-td3").to_json())
    assert train_cli.parse(["--resume", str(run)])[0].run.deterministic_ops is True
    assert train_cli.parse(["--resume", str(run), "--no-deterministic-ops"])[0].run.deterministic_ops is False


def test_a_run_from_before_the_field_read_as_trained_without_and_serves_the_protocol(tmp_path):
    cfg = TrainConfig.preset("fast", method="td3-td3")
    old = json.loads(cfg.to_json())
    del old["run"]["deterministic_ops"]
    stored = TrainConfig.from_json(json.dumps(old))
    assert stored.run.deterministic_ops is False and stored != cfg
    # the same run to the protocol: only float rounding differs, as with another device count
    assert same_run(stored, cfg)
    assert not same_run(stored.with_run(seed=1), cfg)


def test_the_stream_probe_times_every_variant_and_puts_only_the_side_ones_on_stream_1(tmp_path, monkeypatch, capsys):
    from mjx_assist.studies import stream_probe

    out = tmp_path / "probe.jsonl"
    stream_probe.main(["--batch", "8", "--width", "4", "--steps", "3", "--envs", "4", "--iterations", "3",
                       "--calls", "1", "--out", str(out)])
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["variant"] for r in rows] == list(stream_probe.VARIANTS)
    assert all(r["compiled"] and r["median_s"] > 0 for r in rows)
    parts = stream_probe.make_parts(8, 4, 3, 4, 3)
    args = tuple(parts[2][k] for k in ("params", "x", "sizes", "state", "trips"))
    seq = stream_probe.program("sequential", *parts[:2])(*args)
    for variant in ("side", "side_branch", "side_sizes"):  # the same loops: the same values on one stream
        got = stream_probe.program(variant, *parts[:2])(*args)
        np.testing.assert_allclose(got[1], seq[1])
        assert got[0][0].shape == seq[0][0].shape
    np.testing.assert_allclose(stream_probe.program("side", *parts[:2])(*args)[0][0], seq[0][0], rtol=1e-6)
    monkeypatch.setattr(compile_options, "_default_platform", lambda: "gpu")
    lowered = {v: stream_probe.program(v, *parts[:2]).lower(*args).as_text() for v in ("sequential", "side")}
    # one annotated call: JAX would annotate every op inside it, which XLA 0.11 aborted on (next18)
    assert lowered["side"].count("_xla_stream_annotation") == 1 and '_xla_stream_annotation = "1"' in lowered["side"]
    assert "_xla_stream_annotation" not in lowered["sequential"]
    with pytest.raises(SystemExit):
        stream_probe.main(["--steps", "0"])
    assert "at least 1" in capsys.readouterr().err


def test_the_protocol_trains_its_runs_with_the_kernels_asked_for(tmp_path, capsys):
    """The protocol's kernel flags reach every run it plans (caregivers and partners), are refused in the
    contradicting combination with train.py's one line, and leave the default runs on the deterministic ops."""
    from mjx_assist.protocol import __main__ as cli
    from mjx_assist.protocol.plan import plan_runs

    argv = ["--robots", "jaco", "--methods", "ppo-ppo", "td3-td3", "--run-root", str(tmp_path)]
    kernels = lambda *a: [(r.cfg.run.deterministic_ops, r.cfg.run.autotune, r.cfg.run.autotune_cache)  # noqa: E731
                          for r in plan_runs(*cli.parse([*argv, *a])[1:3])]
    assert kernels() == [(True, True, "")] * 3
    assert kernels("--no-deterministic-ops", "--no-autotune") == [(False, False, "")] * 3
    assert kernels("--no-deterministic-ops", "--autotune-cache", "d") == [(False, True, "d")] * 3
    with pytest.raises(SystemExit):
        cli.parse([*argv, "--no-autotune"])
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith("(train.py --no-deterministic-ops --no-autotune)") and "Traceback" not in "".join(err)

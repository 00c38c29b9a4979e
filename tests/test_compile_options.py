"""run.deterministic_ops: on a GPU every program of a run, and the evaluation's, is compiled with XLA's
deterministic ops (a seed repeats across processes only with them: next17); on a CPU none gets an option."""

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


def test_a_cpu_gets_no_option():
    # the default (deterministic_ops on) changes nothing on a CPU: no other program, no other cache key
    assert jax.default_backend() == "cpu"
    trainer = probe_trainer()
    assert trainer.cfg.run.deterministic_ops and trainer.compiler_options is None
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

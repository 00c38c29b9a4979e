"""train(cfg) on the probe task: LPPO's latent-dependent behaviour, checkpoints, resume, bad run dirs."""

from __future__ import annotations

import csv
import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from probe_env import ProbeEnv

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import EnvConfig, LatentConfig, TrainConfig
from mjx_assist.training import Trainer, train
from mjx_assist.training.checkpoint import CheckpointError, Checkpoints

CORNERS = jnp.array([[-0.9, -0.9], [-0.9, 0.9], [0.9, -0.9], [0.9, 0.9]])


def probe_cfg(tmp_path, name="run", **kw):
    run = {"num_envs": 8, "steps_per_env": 10, "total_steps": 8 * 10 * 4, "log_every": 2, "checkpoint_every": 2,
           "run_dir": str(tmp_path / name)}
    run.update({k: kw.pop(k) for k in list(kw) if k in run or k == "num_seeds"})
    return TrainConfig.preset("fast", **run, **kw)


def corner_spread(alpha):
    # 60 epochs: the policy's small output layer (ppo.pi_out_scale) makes z matter later than a plain init
    cfg = TrainConfig.preset("fast", method="ppo-lppo", latent=LatentConfig(alpha=alpha), num_envs=32,
                             steps_per_env=10, total_steps=32 * 10 * 60, log_every=60, checkpoint_every=60)
    trainer = Trainer(cfg, ProbeEnv())
    carry, metrics = trainer.run(trainer.init(0), jnp.int32(60))
    params = jax.tree.map(lambda x: x[0], carry.agents["human"].params)
    obs = jnp.tile(jnp.array([[0.5, 0.0, 0.0]]), (4, 1))
    mean, _ = trainer.learners["human"].distribution(params, obs, CORNERS)
    d = np.linalg.norm(np.asarray(mean)[:, None] - np.asarray(mean)[None], axis=-1)
    return d[np.triu_indices(4, 1)].min(), float(metrics["train/human/posterior_ll"][-1, 0])


def test_lppo_behaviour_differs_with_latent():
    # The probe's reward gives the receiver no reason to depend on z; only the α·log q(z|s,a) term does.
    spread, ll = corner_spread(0.2)
    spread0, ll0 = corner_spread(0.0)
    # with the MI term every pair of corner styles acts differently by more than two policy std (≈0.6 each),
    # and by far more than the dependence on z that the random initialisation leaves without it
    assert spread > max(1.2, 2.5 * spread0), (spread, spread0)
    # and only then can the posterior tell the styles apart
    assert ll > 0.0 > ll0, (ll, ll0)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_trains_and_checkpoints(tmp_path, method):
    cfg = probe_cfg(tmp_path, method=method, num_seeds=2)
    out = train(cfg, env=ProbeEnv())
    assert out["epochs"] == 4 and out["checkpoint"].endswith("checkpoints/4")
    with open(tmp_path / "run" / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(int(r["epoch"]), int(r["seed"])) for r in rows] == [(e, s) for e in range(1, 5) for s in range(2)]
    returns = np.array([float(r["train/episode_return"]) for r in rows]).reshape(4, 2)
    assert np.all(np.isfinite(returns)) and not np.allclose(returns[:, 0], returns[:, 1])  # seeds differ
    assert (tmp_path / "run" / "learning_curve.png").stat().st_size > 1000
    lppo = METHODS[method].human == "lppo"
    assert ("train/human/posterior_ll" in rows[0]) == lppo


class Interrupt(Exception):
    pass


def test_resume_gives_the_same_result_as_an_uninterrupted_run(tmp_path):
    full = train(probe_cfg(tmp_path, "full", method="ppo-lppo-adv"), env=ProbeEnv())

    cfg = probe_cfg(tmp_path, "cut", method="ppo-lppo-adv")

    def stop_after_first_checkpoint(steps, metrics):
        raise Interrupt  # like Ctrl-C, after the checkpoint of epoch 2

    with pytest.raises(Interrupt):
        train(cfg, env=ProbeEnv(), progress_fn=stop_after_first_checkpoint)
    assert Checkpoints(tmp_path / "cut").latest_step() == 2
    with pytest.raises(ValueError, match="already holds a run"):
        train(cfg, env=ProbeEnv())  # never overwrites
    resumed = train(cfg, env=ProbeEnv(), resume=True)
    assert resumed["epochs"] == full["epochs"] == 4

    trainer = Trainer(cfg, ProbeEnv())
    like = trainer.init(0)
    a = Checkpoints(tmp_path / "full").restore(like)
    b = Checkpoints(tmp_path / "cut").restore(like)
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    # restored state is placed as fresh state is, so a resumed run finds its program in the compilation
    # cache (orbax's committed arrays would lower with sharding annotations: another program)
    n = np.int32(2)
    assert trainer.run.lower(b, n).as_text() == trainer.run.lower(like, n).as_text()
    policies = Checkpoints(tmp_path / "cut").restore_policies({k: s.params for k, s in like.agents.items()})[0]
    act = jax.jit(lambda p, o: trainer.learners["robot"].distribution(p, o, jnp.zeros((1, 0)))[0])
    obs = jnp.zeros((1, ProbeEnv().obs_size["robot"]))
    first = lambda tree: jax.tree.map(lambda x: x[0], tree)
    assert (act.lower(first(policies["robot"]), obs).as_text()
            == act.lower(first(like.agents["robot"].params), obs).as_text())
    strip = lambda p: [r[:3] + r[4:] for r in csv.reader(p.read_text().splitlines())]
    assert strip(tmp_path / "full" / "metrics.csv") == strip(tmp_path / "cut" / "metrics.csv")


def test_runs_of_one_program_share_a_trainer_and_match_a_fresh_one(tmp_path):
    """A run that differs from the one before only in base seed, budget and directory (the protocol's partners
    after its caregivers, a sweep over seeds) reuses that run's compiled trainer and gives what a fresh
    trainer gives; another env object or another program gets a trainer of its own."""
    from mjx_assist.training import driver

    env = ProbeEnv()
    train(probe_cfg(tmp_path, "a", method="ppo-lppo-adv"), env=env)
    trainer = driver._last_trainer[1]
    compiled = trainer.compiled_run(None)  # already compiled: the carry is not looked at
    b = probe_cfg(tmp_path, "b", method="ppo-lppo-adv", seed=7, total_steps=8 * 10 * 2)
    train(b, env=env)
    assert driver._last_trainer[1] is trainer and trainer.compiled_run(None) is compiled
    train(b.with_run(run_dir=str(tmp_path / "fresh")), env=ProbeEnv())
    assert driver._last_trainer[1] is not trainer
    strip = lambda p: [r[:3] + r[4:] for r in csv.reader(p.read_text().splitlines())]  # steps/s aside
    assert strip(tmp_path / "b" / "metrics.csv") == strip(tmp_path / "fresh" / "metrics.csv")
    assert strip(tmp_path / "b" / "metrics.csv")[1:] != strip(tmp_path / "a" / "metrics.csv")[1:3]  # seed 7's own
    train(probe_cfg(tmp_path, "c", method="ppo-lppo-adv", num_envs=4), env=env)
    assert driver._last_trainer[1] is not trainer and driver._last_trainer[1].num_envs == 4


def test_resume_refuses_missing_corrupt_or_different(tmp_path):
    cfg = probe_cfg(tmp_path, method="ppo-ppo")
    with pytest.raises(CheckpointError, match="is not a run directory"):
        train(cfg, env=ProbeEnv(), resume=True)
    train(cfg, env=ProbeEnv())
    with pytest.raises(ValueError, match="config differs"):
        train(cfg.with_run(num_envs=4), env=ProbeEnv(), resume=True)
    # damage every array file of both checkpoints (one readable one is resumed from: test_checkpoint_hygiene.py)
    for f in (tmp_path / "run" / "checkpoints").glob("*/carry/**/*"):
        if f.is_file() and "ocdbt.process" in str(f):
            f.write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="no readable checkpoint in .*checkpoints/4: .*checkpoints/2: "):
        train(cfg.with_run(total_steps=8 * 10 * 6), env=ProbeEnv(), resume=True)


def test_robot_angles_config_reaches_the_caregiver(tmp_path):
    """env.robot_angles is validated, survives config.json, and sizes the caregiver's networks (32 inputs
    with sincos)."""
    with pytest.raises(ValueError, match="unknown env.robot_angles 'polar'; valid: wrapped, sincos"):
        TrainConfig.preset("fast", env=EnvConfig(robot_angles="polar"))
    cfg = TrainConfig.preset("fast", method="ppo-lppo-adv", env=EnvConfig(robot_angles="sincos"), num_envs=2,
                             steps_per_env=2, run_dir=str(tmp_path / "run"))
    assert TrainConfig.from_json(cfg.to_json()) == cfg
    # configs written before the field existed read as the spec's wrapped angles
    old = json.loads(cfg.to_json())
    del old["env"]["robot_angles"]
    assert TrainConfig.from_json(json.dumps(old)).env.robot_angles == "wrapped"
    trainer = Trainer(cfg)
    carry = jax.eval_shape(trainer._init, 0)
    assert carry.rollout.env.obs["robot"].shape == (2, 32)
    kernels = [x.shape for x in jax.tree.leaves(carry.agents["robot"].params) if x.ndim == 3]
    assert (1, 32, 64) in kernels  # [seeds, inputs, hidden] of the first policy and value layers


def test_seeds_of_different_base_seeds_are_disjoint(tmp_path):
    """--seed 0 and --seed 1 with --num-seeds 5 share no seed; seed i is the same whatever num_seeds is."""
    keys = lambda seed, n: np.asarray(Trainer(probe_cfg(tmp_path, num_seeds=n, seed=seed), ProbeEnv())._keys(seed)[0])
    a, b = keys(0, 5), keys(1, 5)
    assert not {tuple(k) for k in a} & {tuple(k) for k in b}
    np.testing.assert_array_equal(keys(0, 3), a[:3])


def test_a_seed_that_goes_non_finite_stops_and_is_named(tmp_path, capsys):
    """A NaN injected into one seed's caregiver policy stops that seed (its state is kept as it was); the
    other seed trains on; the CSV, the progress metrics and a one-line message name it."""
    cfg = probe_cfg(tmp_path, method="ppo-lppo", num_seeds=2, total_steps=8 * 10 * 2)
    train(cfg, env=ProbeEnv())
    trainer = Trainer(cfg, ProbeEnv())
    store = Checkpoints(tmp_path / "run")
    carry = store.restore(trainer.init(0))
    bias = carry.agents["robot"].params["pi"]["params"]["MLP_0"]["Dense_2"]["bias"]
    poisoned = jax.tree.map(lambda x: x, carry)
    poisoned.agents["robot"].params["pi"]["params"]["MLP_0"]["Dense_2"]["bias"] = np.asarray(bias).copy()
    poisoned.agents["robot"].params["pi"]["params"]["MLP_0"]["Dense_2"]["bias"][1, 0] = np.nan
    store.save(3, poisoned.replace(epoch=np.int32(3)), cfg)  # as if epoch 3 had produced the NaN
    store.close()
    seen = []
    out = train(cfg.with_run(total_steps=8 * 10 * 6), env=ProbeEnv(), resume=True,
                progress_fn=lambda steps, m: seen.append(m))
    assert "train: seed 1 stopped updating at epoch 4" in capsys.readouterr().err
    assert seen[-1]["train/stopped_seeds"] == [1] and out["metrics"]["train/stopped_seeds"] == [1]
    with open(tmp_path / "run" / "metrics.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["epoch"]) > 3]
    assert [float(r["train/stopped"]) for r in rows] == [0.0, 1.0] * 3
    assert all(np.isnan(float(r["train/robot/pi_loss"])) == (r["seed"] == "1") for r in rows)
    assert np.isnan(seen[-1]["train/robot/pi_loss"])  # the mean over seeds does not hide the stopped seed
    final = Checkpoints(tmp_path / "run").restore(trainer.init(0))
    for x, y, z in zip(jax.tree.leaves(final.agents), jax.tree.leaves(poisoned.agents),
                       jax.tree.leaves(carry.agents)):
        np.testing.assert_array_equal(np.asarray(x)[1], np.asarray(y)[1])  # seed 1 frozen, NaN and all
    moved = [np.abs(np.asarray(x)[0] - np.asarray(z)[0]).max() for x, z in
             zip(jax.tree.leaves(final.agents["robot"].params), jax.tree.leaves(carry.agents["robot"].params))]
    assert max(moved) > 0  # seed 0 went on learning

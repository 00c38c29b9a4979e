"""TD3 and LTD3: the pieces (target smoothing, delayed actor, replay ring, information weights, the
posterior, the Q-based adversary) and whole runs on the probe task (learning, LTD3's styles, checkpoints of
the policies and of the full state, resume)."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import optax
import pytest
from cli_scripts import script
from probe_env import ProbeEnv

from mjx_assist.agents import replay
from mjx_assist.agents.adversary import worst_candidates
from mjx_assist.agents.td3 import TD3Learner, info_weights, smoothed_target_action
from mjx_assist.config import LatentConfig, TD3Config, TrainConfig
from mjx_assist.evaluation import LoadedRun
from mjx_assist.training import make_trainer, train
from mjx_assist.training.checkpoint import CheckpointError, Checkpoints, read_config, write_config
from mjx_assist.training.rollout import make_latent_sampler


SMALL = TD3Config(hidden=(64, 64), posterior_hidden=(64, 64), batch_size=64, update_ratio=0.25, replay_size=2000,
                  start_steps=320, update_after=160)


def probe_cfg(tmp_path, name="run", method="td3-td3", td3=SMALL, **run):
    """A probe run of exactly `td3` (a TD3Config's every field, not the fast preset's batch and ratio), on the
    fast preset's run settings but for `run`."""
    run = {"num_envs": 16, "steps_per_env": 10, "num_seeds": 2, "total_steps": 16 * 10 * 30,
           "checkpoint_every": 10, **run}
    td3 = dataclasses.asdict(td3) if isinstance(td3, TD3Config) else td3
    return TrainConfig.preset("fast", method=method, td3=td3, run_dir=str(tmp_path / name), **run)


def batch_of(n, obs_dim=3, action_dim=2, latent_dim=0, seed=0):
    k = jax.random.split(jax.random.PRNGKey(seed), 5)
    return {"obs": jax.random.normal(k[0], (n, obs_dim)), "action": jax.random.uniform(k[1], (n, action_dim), minval=-1),
            "reward": jax.random.normal(k[2], (n,)), "next_obs": jax.random.normal(k[3], (n, obs_dim)),
            "terminal": jnp.zeros(n), "z": jax.random.uniform(k[4], (n, latent_dim), minval=-1)}


# ----------------------------------------------------------------------------------------------- pieces
def test_target_smoothing_noise_is_clipped_and_actions_stay_in_bounds():
    a = jnp.zeros((20000, 2))
    out = smoothed_target_action(a, jax.random.PRNGKey(0), noise=10.0, noise_clip=0.5)
    # with a huge noise almost every draw hits the clip: the values pile up at ±0.5, none beyond
    assert float(jnp.abs(out).max()) == pytest.approx(0.5)
    assert float(jnp.mean(jnp.abs(out) == 0.5)) > 0.9
    near_edge = smoothed_target_action(jnp.full((20000, 2), 0.9), jax.random.PRNGKey(1), noise=0.2, noise_clip=0.5)
    assert float(near_edge.max()) <= 1.0 and float(near_edge.min()) >= 0.4 - 1e-6
    assert float(jnp.mean(near_edge == 1.0)) > 0.2  # 0.9 + noise above 0.1 is clipped to the action limit
    small = smoothed_target_action(a, jax.random.PRNGKey(2), noise=0.2, noise_clip=0.5)
    assert float(jnp.std(small)) == pytest.approx(0.2, rel=0.05)  # an unclipped N(0, 0.2²) mostly


def test_actor_and_targets_move_only_on_every_policy_delay_th_update():
    learner = TD3Learner(3, 2, dataclasses.replace(SMALL, policy_delay=3))
    state = learner.init(jax.random.PRNGKey(0))
    update = jax.jit(learner.update)
    batch = batch_of(64)
    moved = []
    for count in range(7):
        new, m = update(state, batch, batch, jax.random.PRNGKey(count), count)
        changed = lambda a, b: any(bool(jnp.any(x != y)) for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)))
        assert changed(new.params["q"], state.params["q"])  # the critics learn at every update
        moved.append((changed(new.params["pi"], state.params["pi"]), changed(new.target, state.target),
                      float(m["pi_step"])))
        state = new
    assert moved == [(c % 3 == 0, c % 3 == 0, float(c % 3 == 0)) for c in range(7)]


def test_polyak_targets_follow_the_online_networks():
    learner = TD3Learner(3, 2, dataclasses.replace(SMALL, policy_delay=1, polyak=0.9))
    state = learner.init(jax.random.PRNGKey(0))
    new, _ = jax.jit(learner.update)(state, batch_of(64), batch_of(64), jax.random.PRNGKey(1), 0)
    for t_old, p_new, t_new in zip(jax.tree.leaves(state.target), jax.tree.leaves({"pi": new.params["pi"], "q": new.params["q"]}),
                                   jax.tree.leaves(new.target)):
        np.testing.assert_allclose(t_new, 0.9 * t_old + 0.1 * p_new, rtol=1e-5, atol=1e-6)


def test_the_average_actor_moves_on_actor_steps_only_and_never_changes_training():
    cfg = dataclasses.replace(SMALL, policy_delay=2, polyak=0.9)
    plain, averaged = TD3Learner(3, 2, cfg), TD3Learner(3, 2, dataclasses.replace(cfg, average_polyak=0.8))
    a, b = plain.init(jax.random.PRNGKey(0)), averaged.init(jax.random.PRNGKey(0))
    assert a.average is None and set(TD3Learner.policy_params(a)) == {"pi"}
    assert set(TD3Learner.policy_params(b)) == {"pi", "pi_average"}
    for x, y in zip(jax.tree.leaves(b.average), jax.tree.leaves(b.params["pi"])):
        np.testing.assert_array_equal(x, y)  # it starts at the initial actor
    for count in range(4):
        batch, key = batch_of(64, seed=count), jax.random.PRNGKey(count)
        new_a, _ = jax.jit(plain.update)(a, batch, batch, key, count)
        new_b, _ = jax.jit(averaged.update)(b, batch, batch, key, count)
        # the online networks and targets are exactly those of a learner without the average
        for x, y in zip(jax.tree.leaves((new_a.params, new_a.target)), jax.tree.leaves((new_b.params, new_b.target))):
            np.testing.assert_array_equal(x, y)
        for old, pi, avg in zip(jax.tree.leaves(b.average), jax.tree.leaves(new_b.params["pi"]),
                                jax.tree.leaves(new_b.average)):
            if count % 2 == 0:  # an actor step: average ← 0.8 · average + 0.2 · the new actor
                np.testing.assert_allclose(avg, 0.8 * old + 0.2 * pi, rtol=1e-5, atol=1e-7)
            else:
                np.testing.assert_array_equal(avg, old)
        a, b = new_a, new_b
    assert any(bool(jnp.any(x != y)) for x, y in zip(jax.tree.leaves(b.average), jax.tree.leaves(b.params["pi"])))
    with pytest.raises(ValueError, match=r"^td3.average_polyak must be in \[0, 1\), got 1.0$"):
        TrainConfig(method="td3-td3", td3=TD3Config(average_polyak=1.0))


def test_replay_wraps_around_and_samples_only_what_it_holds():
    buf = replay.empty({"x": jnp.zeros(()), "v": jnp.zeros(2)}, capacity=5)
    buf = replay.add(buf, {"x": jnp.arange(3.0), "v": jnp.zeros((3, 2))})
    assert int(buf.size) == 3 and int(buf.pos) == 3
    drawn = replay.sample(buf, jax.random.PRNGKey(0), 500)["x"]
    assert set(np.asarray(drawn).tolist()) == {0.0, 1.0, 2.0}  # never an empty slot
    buf = replay.add(buf, {"x": jnp.arange(3.0, 7.0), "v": jnp.ones((4, 2))})
    # 7 inserted into 5 slots: 5 and 6 overwrote the oldest, 0 and 1
    np.testing.assert_array_equal(buf.data["x"], [5.0, 6.0, 2.0, 3.0, 4.0])
    assert int(buf.size) == 5 and int(buf.pos) == 2
    drawn = replay.sample(buf, jax.random.PRNGKey(1), 2000)["x"]
    assert set(np.asarray(drawn).tolist()) == {2.0, 3.0, 4.0, 5.0, 6.0}
    counts = np.bincount(np.asarray(drawn).astype(int))[2:]
    assert counts.min() > 300  # uniform: about 400 each
    with pytest.raises(ValueError, match="cannot insert 6"):
        replay.add(buf, {"x": jnp.zeros(6), "v": jnp.zeros((6, 2))})


def test_information_weights_normalise_then_clip():
    np.testing.assert_allclose(info_weights(jnp.full(8, 3.0), 0.3), np.ones(8))  # equal values weigh 1
    w = info_weights(jnp.array([0.0, 0.0, 0.0, 10.0]), 0.3)
    # exp(Q - max) / mean = (~0, ~0, ~0, ~4): the best clipped to 1.3, the rest to 0.7
    np.testing.assert_allclose(w, [0.7, 0.7, 0.7, 1.3], rtol=1e-4)
    w = info_weights(jnp.log(jnp.array([1.0, 1.1, 0.9, 1.0])), 0.3)
    np.testing.assert_allclose(w, [1.0, 1.1, 0.9, 1.0], rtol=1e-5)  # inside the clip: exp(Q) / mean exp(Q)


def test_ltd3_posterior_recovers_z_on_a_synthetic_problem():
    # Information steps alone (actor and posterior together) on states that carry no trace of z: only an
    # actor whose action depends on z lets the posterior read z back from (s, a).
    cfg = dataclasses.replace(SMALL, info_every=1, info_lr=1e-3, policy_delay=10**6)
    learner = TD3Learner(3, 2, cfg, latent_dim=2)
    state = learner.init(jax.random.PRNGKey(0))

    @jax.jit
    def info_only(state, key):
        b = batch_of(256, latent_dim=2, seed=0)
        b = {**b, "z": jax.random.uniform(key, (256, 2), minval=-1)}
        part = {"pi": state.params["pi"], "info": state.params["info"]}
        (_, m), grads = jax.value_and_grad(learner.info_loss, has_aux=True)(part, state.target["q"], b)
        updates, opt = learner.opt["info"].update(grads, state.opt["info"], part)
        part = optax.apply_updates(part, updates)
        return state.replace(params={**state.params, **part}, opt={**state.opt, "info": opt}), m["info_mse"]

    first = None
    for i in range(1500):
        state, mse = info_only(state, jax.random.PRNGKey(i))
        first = float(mse) if first is None else first
    assert first > 0.25  # about var(U(-1, 1)) = 1/3 at the start
    assert float(mse) < 0.05
    # and through the learner's own interface: z read back from the actor's actions
    obs = jax.random.normal(jax.random.PRNGKey(7), (512, 3))
    z = jax.random.uniform(jax.random.PRNGKey(8), (512, 2), minval=-1)
    z_hat = learner.posterior(state.params, obs, learner.mean_action(state.params, obs, z))
    assert float(jnp.mean((z_hat - z) ** 2)) < 0.06


def test_q_based_adversary_takes_the_style_of_lowest_twin_minimum():
    learner = TD3Learner(3, 2, SMALL, latent_dim=2)
    params = learner.init(jax.random.PRNGKey(3)).params
    states = jax.random.normal(jax.random.PRNGKey(4), (32, 3))
    cands = jax.random.uniform(jax.random.PRNGKey(5), (1, 64, 2), minval=-1)
    value_fn = lambda s, z: learner.value(params, s, z)
    worst = worst_candidates(value_fn, states, cands)[0]
    # by hand: each candidate's mean over the states of min(Q1, Q2) at the actor's own action
    means = []
    for z in cands[0]:
        zz = jnp.broadcast_to(z, (32, 2))
        q1, q2 = learner.q_net.apply(params["q"], states, learner.mean_action(params, states, zz), zz)
        means.append(float(jnp.minimum(q1, q2).mean()))
    np.testing.assert_allclose(worst, cands[0, int(np.argmin(means))])
    assert np.ptp(means) > 0  # the candidates differ, so the argmin means something


# ------------------------------------------------------------------------------------------- whole runs
@pytest.fixture(scope="module")
def learned(tmp_path_factory):
    cfg = probe_cfg(tmp_path_factory.mktemp("td3"), total_steps=16 * 10 * 60)
    out = train(cfg, env=ProbeEnv())
    return cfg, out


def test_td3_on_the_probe_task_approaches_its_optimum(learned):
    cfg, out = learned
    trainer = make_trainer(cfg, ProbeEnv())
    like = trainer.policies(trainer.init(0).agents)
    params, _ = Checkpoints(cfg.run.run_dir).restore_policies(like)  # what eval.py reads
    assert set(params["robot"]) == {"pi"}  # the actor only: the critics stay in the full checkpoints
    obs = jnp.stack([jnp.array([t / 10, 0.0, 0.0]) for t in range(10)])
    for s in range(cfg.run.num_seeds):
        p = jax.tree.map(lambda x, s=s: x[s], params)
        robot = trainer.learners["robot"].distribution(p["robot"], obs, jnp.zeros((10, 0)))[0]
        np.testing.assert_allclose(robot, 0.5, atol=0.12)  # the caregiver's reward peaks at 0.5
    m = out["metrics"]
    assert m["train/episode_return"] > -0.6  # random actions score about -12 per 10-step episode
    assert m["train/robot/updates"] == cfg.updates_per_epoch and m["train/random_actions"] == 0


def test_eval_plays_the_average_actor_or_an_older_checkpoint_when_asked(tmp_path, learned):
    env = ProbeEnv()
    cfg = probe_cfg(tmp_path, td3=dataclasses.replace(SMALL, average_polyak=0.9), total_steps=16 * 10 * 4,
                    checkpoint_every=2)
    train(cfg, env=env)
    online, average = LoadedRun(cfg.run.run_dir, env=env), LoadedRun(cfg.run.run_dir, env=env, actor="average")
    for agent in ("robot", "human"):
        assert set(online.params[agent]) == {"pi", "pi_average"}
        acting, kept = average.params[agent]["pi"], online.params[agent]["pi_average"]
        for x, y in zip(jax.tree.leaves(acting), jax.tree.leaves(kept)):
            np.testing.assert_array_equal(x, y)  # what acts ("pi") is the average
        assert any(bool(jnp.any(x != y)) for x, y in zip(jax.tree.leaves(average.params[agent]["pi"]),
                                                         jax.tree.leaves(online.params[agent]["pi"])))
    # the average never acts: the whole run's online actors are bit-identical to a run without it (what lets the
    # protocol take such a run as its run of the method, protocol/plan.py same_run)
    plain_cfg = probe_cfg(tmp_path, "plain", total_steps=16 * 10 * 4, checkpoint_every=2)
    train(plain_cfg, env=env)
    plain_online = LoadedRun(plain_cfg.run.run_dir, env=env)
    for agent in ("robot", "human"):
        for x, y in zip(jax.tree.leaves(plain_online.params[agent]["pi"]), jax.tree.leaves(online.params[agent]["pi"])):
            np.testing.assert_array_equal(x, y)
    older = LoadedRun(cfg.run.run_dir, env=env, step=2)
    assert older.meta["epoch"] == 2 and online.meta["epoch"] == 4
    assert any(bool(jnp.any(x != y)) for x, y in zip(jax.tree.leaves(older.params), jax.tree.leaves(online.params)))
    with pytest.raises(CheckpointError, match=rf"^{cfg.run.run_dir} has no checkpoint 3 \(it has 2, 4\)$"):
        LoadedRun(cfg.run.run_dir, env=env, step=3)
    plain = learned[0].run.run_dir  # trained without the average
    with pytest.raises(ValueError, match=rf"^{plain} kept no average of its actor \(td3.average_polyak is 0; "):
        LoadedRun(plain, env=env, actor="average")
    with pytest.raises(ValueError, match=r"^unknown actor 'best'; valid: online, average$"):
        LoadedRun(plain, env=env, actor="best")


def test_td3_resume_continues_exactly_buffers_included(tmp_path):
    env = ProbeEnv()
    cfg = probe_cfg(tmp_path, "full", method="td3-ltd3-adv", total_steps=16 * 10 * 6, checkpoint_every=2)
    full = train(cfg, env=env)
    cut = probe_cfg(tmp_path, "cut", method="td3-ltd3-adv", total_steps=16 * 10 * 3, checkpoint_every=2)
    train(cut, env=env)  # 3 epochs: checkpoints at 2 and 3
    resumed = train(cut.with_run(total_steps=16 * 10 * 6), env=env, resume=True)
    assert resumed["epochs"] == full["epochs"] == 6
    for k, v in full["metrics"].items():
        if k.startswith("train/") and k != "train/stopped_seeds":
            np.testing.assert_allclose(resumed["metrics"][k], v, rtol=1e-5, atol=1e-6, err_msg=k)
    trainer = make_trainer(cfg, env)
    like = trainer.init(0)
    a, b = Checkpoints(full["run_dir"]).restore(like), Checkpoints(resumed["run_dir"]).restore(like)
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)
    assert int(a.extra["human"].size[0]) == 16 * 10 * 6 and a.extra["human"].data["z"].shape[-1] == 2


def test_the_first_epochs_act_at_random_and_updates_wait_for_the_buffer(tmp_path):
    td3 = dataclasses.replace(SMALL, start_steps=2 * 160, update_after=3 * 160)
    cfg = probe_cfg(tmp_path, td3=td3, total_steps=16 * 10 * 4, num_seeds=1)
    trainer = make_trainer(cfg, ProbeEnv())
    carry = trainer.init(0)
    rows = []
    for _ in range(4):
        carry, m = trainer.run(carry, 1)
        rows.append((float(m["train/random_actions"][0, 0]), float(m["train/robot/updates"][0, 0])))
    n = cfg.updates_per_epoch
    assert rows == [(1.0, 0.0), (1.0, 0.0), (0.0, n), (0.0, n)]


def test_td3_presets_follow_spinning_up_and_the_paper():
    paper = TrainConfig.preset("paper", method="td3-td3")
    assert (paper.run.num_envs, paper.run.steps_per_env, paper.updates_per_epoch, paper.td3.batch_size) == (1, 50, 50, 100)
    assert paper.run.total_steps == 2_000_000 and not paper.run.stagger_starts
    assert TrainConfig.preset("paper", method="td3-ltd3-adv").run.total_steps == 6_000_000
    fast = TrainConfig.preset("fast", method="td3-ltd3")
    assert (fast.run.num_envs, fast.run.steps_per_env, fast.steps_per_epoch) == (1024, 8, 8192)
    assert fast.updates_per_epoch == 1024 and fast.td3.batch_size == 1024 and not fast.td3.fused_agents
    # the rest is Spinning Up's (the targets' rate, noise, delay, learning rates), and the PPO presets' too
    assert dataclasses.replace(fast.td3, batch_size=100, update_ratio=1.0) == TD3Config()
    assert TrainConfig.preset("fast", method="ppo-lppo").td3 == TD3Config()
    assert TrainConfig.preset("fast", method="td3-td3", total_steps=10).run.total_steps == 10
    with pytest.raises(ValueError, match="td3.replay_size"):
        TrainConfig.preset("fast", method="td3-td3", td3=TD3Config(replay_size=100))
    with pytest.raises(ValueError, match="td3.policy_delay must be an integer"):
        TrainConfig(method="td3-td3", td3=TD3Config(policy_delay=0))


def test_td3_overrides_merge_into_the_preset():
    # a TD3Config sets its non-default fields over the fast preset's batch and ratio, which stay
    fast = TrainConfig.preset("fast", method="td3-td3", td3=TD3Config(act_noise=0.2, pi_lr=3e-4))
    t = fast.td3
    assert (t.batch_size, t.update_ratio, t.act_noise, t.pi_lr, t.fused_agents) == (1024, 1 / 8, 0.2, 3e-4, False)
    assert fast.updates_per_epoch == 1024
    # a dict turns the fused update on (to time or compare the two), the rest stays
    fused = TrainConfig.preset("fast", method="td3-td3", td3={"fused_agents": True})
    assert fused.td3 == dataclasses.replace(TrainConfig.preset("fast", method="td3-td3").td3, fused_agents=True)
    # a dict sets exactly its keys, a default value too
    d = TrainConfig.preset("fast", method="td3-ltd3", td3={"batch_size": 100, "info_every": 4})
    assert (d.td3.batch_size, d.td3.update_ratio, d.td3.info_every) == (100, 1 / 8, 4)
    # the paper preset is Spinning Up's TD3 as it stands: the defaults, overrides over them
    assert TrainConfig.preset("paper", method="td3-ltd3").td3 == TD3Config()
    assert TrainConfig.preset("paper", method="td3-td3", td3={"act_noise": 0.2}).td3 == TD3Config(act_noise=0.2)
    assert TrainConfig.preset("fast", method="ppo-ppo", td3={"batch_size": 7}).td3 == TD3Config(batch_size=7)
    with pytest.raises(ValueError, match=r"^unknown td3 fields: bach_size$"):
        TrainConfig.preset("fast", method="td3-td3", td3={"bach_size": 7})
    with pytest.raises(ValueError, match=r"^td3 must be a TD3Config or a dict of its fields, got int$"):
        TrainConfig.preset("fast", method="td3-td3", td3=7)


def test_matmul_precision_reaches_the_updates_only(tmp_path):
    # td3.matmul_precision sets the dots of the gradient updates; the acting (rollout) dots keep JAX's setting
    def dots(precision):
        cfg = probe_cfg(tmp_path, td3=dataclasses.replace(SMALL, matmul_precision=precision))
        trainer = make_trainer(cfg, ProbeEnv())
        lines = [l for l in trainer._epoch_jit.lower(trainer.init(0)).as_text().splitlines() if "dot_general" in l]
        return (len(lines), sum("lhs_precision_type = bf16" in l for l in lines),
                sum("precision = [HIGHEST, HIGHEST]" in l for l in lines))

    total, bf16, highest = dots("")
    assert total > 0 and bf16 == highest == 0
    total_b, bf16_b, _ = dots("bf16")
    assert total_b == total and 0 < bf16_b < total
    total_f, _, highest_f = dots("float32")
    assert total_f == total and highest_f == bf16_b  # the same dots, the updates'
    with pytest.raises(ValueError, match="td3.matmul_precision must be one of"):
        probe_cfg(tmp_path, td3=dataclasses.replace(SMALL, matmul_precision="fp8"))


def test_branchless_delay_makes_the_same_updates_without_the_branch(tmp_path):
    """td3.branchless_delay (the default): the update scan takes policy_delay updates per step with the actor's
    step at its place, so TD3-TD3's epoch has no actor branch left (one per agent without it); trained with
    and without it, both agents of TD3-LTD3-adv (the information step and the adversary too) end with the
    same parameters and metrics. td3.update_unroll 2 reaches the scan: its loop calls the body twice per
    iteration (lax.scan's unroll: the same steps, so not trained again here, for CI's time)."""
    def lowered(method, branchless, unroll=1):
        td3 = dataclasses.replace(SMALL, branchless_delay=branchless, update_unroll=unroll)
        cfg = probe_cfg(tmp_path, f"{method}{branchless}{unroll}", method=method, td3=td3, total_steps=16 * 10 * 5)
        assert cfg.updates_per_epoch % cfg.td3.policy_delay == 0
        trainer = make_trainer(cfg, ProbeEnv())
        return trainer, trainer.init(0)

    def count(op, *args):
        trainer, carry = lowered(*args)
        return trainer._epoch_jit.lower(carry).as_text().count(op)

    cases = {b: count("stablehlo.case", "td3-td3", b) for b in (True, False)}
    assert cases[False] - cases[True] == 2
    # the loop's body is an outlined function, which the unrolled loop calls once per step
    assert count("func.call", "td3-td3", True, 2) > count("func.call", "td3-td3", True)
    runs = {}
    for branchless in (True, False):
        trainer, carry = lowered("td3-ltd3-adv", branchless)
        carry, m = trainer.run(carry, 5)
        runs[branchless] = (carry.agents, m)
    # 40 updates an epoch: with the actor's place fixed the information step's is too (td3.branchless_info), so the
    # two programs differ in both branches, and XLA's fusions round differently (4e-6 apart after 5 epochs)
    _assert_same_training(runs[True], runs[False])
    m = runs[True][1]
    n = trainer.cfg.updates_per_epoch
    assert float(m["train/robot/pi_steps"][-1, 0]) == n // SMALL.policy_delay


def stack_critics(q):
    """Twin-critic parameters of the unstacked layout in the stacked one (critic i's at index i)."""
    p = q["params"]
    return {"params": {"critics": {f"{n}_0": jax.tree.map(lambda a, b: jnp.stack([a, b]), p[f"{n}_0"], p[f"{n}_1"])
                                   for n in ("LatentEmbed", "ReluMLP") if f"{n}_0" in p}}}


def same_updates(first, a, second, b, latent_dim, n=4):
    """n updates of two learners from their states on the same batches and keys, their metrics equal to float
    rounding at each; returns both states and the last metrics."""
    for count in range(n):
        batch, key = batch_of(64, latent_dim=latent_dim, seed=count), jax.random.PRNGKey(count)
        a, ma = jax.jit(first.update)(a, batch, batch, key, count)
        b, mb = jax.jit(second.update)(b, batch, batch, key, count)
        for k in ma:
            np.testing.assert_allclose(ma[k], mb[k], rtol=1e-5, atol=1e-6, err_msg=k)
    return a, b, ma, mb


def test_gemm_bias_grads_make_the_same_updates_with_products_for_reductions():
    """td3.gemm_bias_grads: the same parameters from the same seed, and four updates (two with the actor's step,
    LTD3's information step among them) end with the same parameters, targets and metrics; in the update's program
    each layer's bias gradient is a matrix product where it was a reduction (the same products, fewer reductions)."""
    cfg, latent_dim = dataclasses.replace(SMALL, info_every=2), 2
    plain = TD3Learner(3, 2, cfg, latent_dim=latent_dim)
    gemm = TD3Learner(3, 2, dataclasses.replace(cfg, gemm_bias_grads=True), latent_dim=latent_dim)
    a, b = plain.init(jax.random.PRNGKey(0)), gemm.init(jax.random.PRNGKey(0))
    assert jax.tree.structure(a) == jax.tree.structure(b)
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(x, y)
    a, b, ma, mb = same_updates(plain, a, gemm, b, latent_dim)
    assert float(ma["pi_step"]) == 0 and float(ma["info_step"]) == 0 and float(mb["q_loss"]) > 0
    moved = [float(jnp.abs(x - y).max()) for x, y in zip(jax.tree.leaves(a.params), jax.tree.leaves(plain.init(
        jax.random.PRNGKey(0)).params))]
    assert min(moved) > 0  # every parameter, biases included, was trained
    for x, y in zip(jax.tree.leaves((a.params, a.target, a.opt)), jax.tree.leaves((b.params, b.target, b.opt))):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)

    batch = batch_of(64, latent_dim=latent_dim)

    def ops(lrn, s):
        text = jax.jit(lrn.update).lower(s, batch, batch, jax.random.PRNGKey(0), 0).as_text()
        return text.count("stablehlo.dot_general"), text.count("stablehlo.reduce")
    (dots, reduces), (gemm_dots, gemm_reduces) = ops(plain, a), ops(gemm, b)
    assert gemm_dots > dots and gemm_reduces == reduces - (gemm_dots - dots)
    cli = script("train")
    assert cli.parse(["--method", "td3-td3", "--gemm-bias-grads", "--run-dir", "/tmp/x"])[0].td3.gemm_bias_grads
    assert not cli.parse(["--method", "td3-td3", "--run-dir", "/tmp/x"])[0].td3.gemm_bias_grads


def test_stacked_critics_make_the_same_updates_in_fewer_matrix_products():
    """td3.stacked_critics: from the same parameters (moved into the stacked layout) the stacked twin critics give
    the same Q values, and four updates (two with the actor's step, LTD3's information step among them) end with
    the same parameters and targets; the critics' forward pass has half the matrix products, the whole update
    (actor, targets and LTD3's step included) over a fifth fewer."""
    cfg, latent_dim = dataclasses.replace(SMALL, info_every=2), 2
    plain = TD3Learner(3, 2, cfg, latent_dim=latent_dim)
    stacked = TD3Learner(3, 2, dataclasses.replace(cfg, stacked_critics=True), latent_dim=latent_dim)
    a = plain.init(jax.random.PRNGKey(0))
    own = stacked.init(jax.random.PRNGKey(0))
    probe = batch_of(8, latent_dim=latent_dim)
    q1, q2 = stacked.q_net.apply(own.params["q"], probe["obs"], probe["action"], probe["z"])
    assert float(jnp.abs(q1 - q2).min()) > 0  # its two critics start apart: independently drawn
    move = lambda tree: {**tree, "q": stack_critics(tree["q"])}
    b = dataclasses.replace(a, params=move(a.params), target=move(a.target),
                            opt={**a.opt, "q": stacked.opt["q"].init(stack_critics(a.params["q"]))})
    batch = batch_of(64, latent_dim=latent_dim)
    for x, y in zip(plain.q_net.apply(a.params["q"], batch["obs"], batch["action"], batch["z"]),
                    stacked.q_net.apply(b.params["q"], batch["obs"], batch["action"], batch["z"])):
        np.testing.assert_allclose(x, y, rtol=1e-6, atol=1e-6)
    a, b, ma, mb = same_updates(plain, a, stacked, b, latent_dim)
    assert float(ma["pi_step"]) == 0 and float(ma["info_step"]) == 0
    for x, y in zip(jax.tree.leaves((move(a.params), move(a.target))), jax.tree.leaves((b.params, b.target))):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)
    batch = batch_of(64, latent_dim=latent_dim)

    def dots(f, *args):
        return jax.jit(f).lower(*args).as_text().count("stablehlo.dot_general")
    critics = {n: dots(lrn.q_net.apply, s.params["q"], batch["obs"], batch["action"], batch["z"])
               for n, lrn, s in (("plain", plain, a), ("stacked", stacked, b))}
    assert critics["plain"] == 2 * critics["stacked"] > 0
    updates = [dots(lrn.update, s, batch, batch, jax.random.PRNGKey(0), 0) for lrn, s in ((plain, a), (stacked, b))]
    assert updates[1] < 0.8 * updates[0]
    cli = script("train")
    assert cli.parse(["--method", "td3-td3", "--stacked-critics", "--run-dir", "/tmp/x"])[0].td3.stacked_critics
    assert not cli.parse(["--method", "td3-td3", "--run-dir", "/tmp/x"])[0].td3.stacked_critics


class UnevenProbeEnv(ProbeEnv):
    """The probe task with agents of different widths: the caregiver sees more (4) and acts less (1) than the
    receiver (3, 3), as on Jaco the caregiver sees more, so fusing their updates pads each agent along one of
    its axes, and an LTD3 receiver's latent embedding (min(obs, embed_max) units) too."""

    def __init__(self):
        self.obs_size = {"robot": 4, "human": 3}
        self.action_size = {"robot": 1, "human": 3}

    def _obs(self, key, step):
        o = super()._obs(key, step)["robot"]
        return {"robot": jnp.concatenate([o, o[1:2] ** 2]), "human": o}


@pytest.mark.parametrize("method", ["td3-td3", "td3-ltd3-adv"])
def test_fused_agents_make_both_agents_updates_in_one_program(tmp_path, method):
    """td3.fused_agents: both agents' networks zero-padded to common widths and updated in one vmapped program
    train exactly what the two separate updates train (same seeds, same draws: parameters, optimiser states,
    targets and metrics to float rounding after 4 epochs of updates; LTD3's probe runs amplify rounding, a 1e-7
    relative change of the receiver's initial parameters reaching 6e-5 by a 5th), with padding on both agents;
    with an LTD3 receiver the caregiver gets a zero latent, embedding and posterior, and the receiver's information
    step and the adversary run as they do unfused. Their update step has fewer matrix products, and the
    padding never leaks: the stored networks keep their own widths. A PPO method is refused."""
    def trainer_of(fused):
        td3 = dataclasses.replace(SMALL, fused_agents=fused, average_polyak=0.9)  # the actor's average padded too
        cfg = probe_cfg(tmp_path, f"fused{fused}", method=method, td3=td3, total_steps=16 * 10 * 4)
        trainer = make_trainer(cfg, UnevenProbeEnv())
        return trainer, trainer.init(0)

    runs = {}
    for fused in (False, True):
        trainer, carry = trainer_of(fused)
        dots = trainer._epoch_jit.lower(carry).as_text().count("stablehlo.dot_general")
        carry, m = trainer.run(carry, 4)
        runs[fused] = (carry.agents, m, dots)
    (agents, m, dots), (agents_f, m_f, dots_f) = runs[False], runs[True]
    assert float(m["train/robot/updates"][-1, 0]) > 0 and float(m["train/robot/pi_steps"][-1, 0]) > 0
    assert jax.tree.structure(agents) == jax.tree.structure(agents_f) and agents_f["human"].average is not None
    for x, y in zip(jax.tree.leaves(agents), jax.tree.leaves(agents_f)):
        assert x.shape == y.shape
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)
    pi = agents_f["human"].params["pi"]["params"]["ReluMLP_0"]
    latent = trainer.learners["human"].latent_dim
    assert pi["Dense_0"]["kernel"].shape[-2] == 3 + (3 if latent else 0) and pi["Dense_2"]["kernel"].shape[-1] == 3
    assert agents_f["robot"].params["pi"]["params"]["ReluMLP_0"]["Dense_2"]["kernel"].shape[-1] == 1
    assert "LatentEmbed_0" not in agents_f["robot"].params["pi"]["params"] and "info" not in agents_f["robot"].params
    assert set(m) == set(m_f) and ("train/human/info_steps" in m) == bool(latent)
    for k in m:
        np.testing.assert_allclose(m[k], m_f[k], rtol=1e-4, atol=1e-5, err_msg=k)
    # the rollout's products are the same; the update's, two agents' worth, are one agent's
    assert dots_f < dots
    if method == "td3-td3":
        with pytest.raises(ValueError, match="fused_agents"):
            probe_cfg(tmp_path, method="ppo-lppo", td3=dataclasses.replace(SMALL, fused_agents=True))
        cli = script("train")
        assert cli.parse(["--method", "td3-td3", "--fused-agents", "--run-dir", "/tmp/x"])[0].td3.fused_agents


def _equations(jaxpr):
    """Every equation of a jaxpr and of the jaxprs inside it (conds, jits, scans)."""
    for eqn in jaxpr.eqns:
        yield eqn
        for v in eqn.params.values():
            for sub in v if isinstance(v, (list, tuple)) else [v]:
                inner = getattr(sub, "jaxpr", sub)
                if hasattr(inner, "eqns"):
                    yield from _equations(inner)


def _scans(jaxpr, length):
    """The scan equations of `length` steps anywhere in a jaxpr."""
    return (e for e in _equations(jaxpr) if e.primitive.name == "scan" and e.params["length"] == length)


def _primitive_names(jaxpr) -> set[str]:
    return {e.primitive.name for e in _equations(jaxpr)}


def _update_scan_trainer(tmp_path, name, method, scan_steps=None, **td3_fields):
    """A probe trainer of 4 epochs with information steps every 3rd update and `td3_fields`, its first carry
    and the one scan of its epoch's updates (`scan_steps` steps; default a step per actor update)."""
    td3 = dataclasses.replace(SMALL, info_every=3, **td3_fields)
    cfg = probe_cfg(tmp_path, name, method=method, td3=td3, total_steps=16 * 10 * 4)
    trainer = make_trainer(cfg, UnevenProbeEnv())
    carry = trainer.init(0)
    (loop,) = _scans(jax.make_jaxpr(trainer._epoch)(carry).jaxpr,
                     scan_steps or cfg.updates_per_epoch // cfg.td3.policy_delay)
    return cfg, trainer, carry, loop


def _assert_same_training(run, other):
    """Two runs' (agents, metrics) equal to float rounding: every parameter, optimiser state and target, and
    every metric (LTD3's probe runs amplify rounding)."""
    (agents, m), (agents_o, m_o) = run, other
    for x, y in zip(jax.tree.leaves(agents), jax.tree.leaves(agents_o), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6)
    assert set(m) == set(m_o)
    for k in m:
        np.testing.assert_allclose(m[k], m_o[k], rtol=1e-4, atol=1e-5, err_msg=k)


def test_information_steps_at_fixed_places_make_the_same_updates_without_a_branch(tmp_path):
    """td3.branchless_info: with an epoch's updates a multiple of lcm(policy_delay, info_every) (48 of 6 here), the
    scan steps through 6 updates at a time with the information steps at fixed places and no branch left in its
    body, and trains what the branch trains (4 epochs of fused TD3-LTD3: the same parameters, optimiser states,
    targets and metrics to float rounding, 16 information steps an epoch); at 40 updates an epoch the branch
    stays. (Unfused, test_branchless_delay_makes_the_same_updates_without_the_branch trains it.) Not
    TD3-LTD3-adv: its adversary's choice among near-equal styles flips on rounding, and on one AMD EPYC the two
    runs then parted by 2.6e-5 in epoch 4, after 3e-7 in epochs 1-3; TD3-LTD3 stays within 5e-7."""
    method, fused = "td3-ltd3", True
    runs = {}
    for branchless in (False, True):
        cfg, trainer, carry, loop = _update_scan_trainer(tmp_path, f"info{branchless}", method, update_ratio=0.3,
                                                         branchless_info=branchless, fused_agents=fused,
                                                         scan_steps=48 // (6 if branchless else 2))
        assert cfg.updates_per_epoch == 48
        conds = [e for e in _equations(loop.params["jaxpr"].jaxpr) if e.primitive.name == "cond"]
        assert len(conds) == (0 if branchless else cfg.td3.policy_delay)
        carry, m = trainer.run(carry, 4)
        runs[branchless] = (carry.agents, m)
    assert float(runs[True][1]["train/human/info_steps"][-1, 0]) == 16
    _assert_same_training(runs[False], runs[True])
    _, _, _, loop = _update_scan_trainer(tmp_path, "info40", method, fused_agents=fused)  # 40 updates: 40 % 6 != 0
    assert any(e.primitive.name == "cond" for e in _equations(loop.params["jaxpr"].jaxpr))


def test_bfloat16_compute_keeps_float32_parameters_and_close_losses():
    # mixed precision: the same float32 parameters from the same key, float32 outputs, bf16 activations
    f32 = TD3Learner(3, 2, dataclasses.replace(SMALL, hidden=(256, 256)), latent_dim=2)
    bf16 = TD3Learner(3, 2, dataclasses.replace(SMALL, hidden=(256, 256), compute_dtype="bfloat16"), latent_dim=2)
    key = jax.random.PRNGKey(3)
    s32, s16 = f32.init(key), bf16.init(key)
    assert all(jnp.array_equal(a, b) for a, b in zip(jax.tree.leaves(s32), jax.tree.leaves(s16)))
    batch = batch_of(512, latent_dim=2)
    a32, a16 = f32.mean_action(s32.params, batch["obs"], batch["z"]), bf16.mean_action(s16.params, batch["obs"], batch["z"])
    assert a16.dtype == jnp.float32 and 0 < float(jnp.abs(a32 - a16).max()) < 0.05
    hlo = jax.jit(lambda p: bf16.q_net.apply(p, batch["obs"], a16, batch["z"])).lower(s16.params["q"]).as_text()
    assert "bf16" in hlo
    n32, m32 = jax.jit(f32.update)(s32, batch, batch, key, jnp.int32(0))
    n16, m16 = jax.jit(bf16.update)(s16, batch, batch, key, jnp.int32(0))
    assert all(x.dtype == jnp.float32 for x in jax.tree.leaves(n16.params))
    for k in ("q_loss", "pi_loss", "info_loss"):
        assert m16[k].dtype == jnp.float32
        np.testing.assert_allclose(m16[k], m32[k], rtol=0.05)
    with pytest.raises(ValueError, match="td3.compute_dtype must be"):
        probe_cfg(pathlib.Path("/tmp"), td3=dataclasses.replace(SMALL, compute_dtype="float16"))


def test_the_adversary_picks_the_style_its_critic_values_least():
    # critics fitted (γ = 0) to a reward of z1 + z2: their value is lowest at z = (-1, -1)
    cfg = dataclasses.replace(SMALL, gamma=0.0)
    learner = TD3Learner(3, 2, cfg, latent_dim=2)
    state = learner.init(jax.random.PRNGKey(0))

    @jax.jit
    def fit(state, key):
        b = batch_of(256, latent_dim=2, seed=0)
        z = jax.random.uniform(key, (256, 2), minval=-1)
        b = {**b, "z": z, "reward": z.sum(-1)}
        grads = jax.grad(lambda q: learner.critic_loss(q, state.target, b, key)[0])(state.params["q"])
        q, opt = learner.opt["q"].update(grads, state.opt["q"], state.params["q"])
        return state.replace(params={**state.params, "q": optax.apply_updates(state.params["q"], q)},
                             opt={**state.opt, "q": opt})

    for i in range(600):
        state = fit(state, jax.random.PRNGKey(i))
    states = jax.random.normal(jax.random.PRNGKey(1), (64, 3))
    corners = jnp.array([[-0.9, -0.9], [0.9, 0.9]])
    v = [float(learner.value(state.params, states, jnp.broadcast_to(c, (64, 2))).mean()) for c in corners]
    assert v[0] < -1.2 and v[1] > 1.2  # the critic knows: about -1.8 and 1.8

    params = jax.tree.map(lambda x: x[None], state.params)  # one seed
    keys = jax.random.split(jax.random.PRNGKey(2), 1)
    adversary = make_latent_sampler(learner, LatentConfig(epsilon=1.0, candidates=64), adversarial=True)
    z = np.asarray(adversary(keys, params, states[None], 256))[0]
    # the lowest of 64 uniform candidates' z1 + z2 is about -1.7; a uniform draw's is 0 on average
    assert z.sum(-1).mean() < -1.4 and z.sum(-1).max() < -0.8
    half = make_latent_sampler(learner, LatentConfig(epsilon=0.5, candidates=64), adversarial=True)
    z = np.asarray(half(keys, params, states[None], 2000))[0]
    assert 0.4 < float(np.mean(z.sum(-1) < -1.2)) < 0.6  # ε = 0.5: half adversarial (a uniform draw: 8 % there)


# --------------------------------------------------------------------------------------- LTD3's styles
CORNERS = jnp.array([[0.9, 0.9], [0.9, -0.9], [-0.9, 0.9], [-0.9, -0.9]])


def style_spread(learner, params, seed):
    """Mean over the probe's states of the receiver's mean distance between the actions of the four corner
    styles (seed `seed` of params)."""
    p = jax.tree.map(lambda x: x[seed], params)
    obs = jnp.stack([jnp.array([t / 10, 0.0, 0.0]) for t in range(10)])
    acts = jnp.stack([learner.mean_action(p, obs, jnp.broadcast_to(c, (10, 2))) for c in CORNERS])  # [4, 10, 2]
    dist = jnp.linalg.norm(acts[:, None] - acts[None], axis=-1).mean(-1)  # [4, 4]
    return float(dist.sum() / 12)


@pytest.fixture(scope="module")
def styles(tmp_path_factory):
    """TD3-LTD3 on the probe task through train(), with the information step and with it disabled (one
    information step, at update 0, only): the receiver's reward is a small cost on moving, the same for every
    style, so only the information step gives it a reason to act differently per style. An information step
    after every update, at 1e-3, so that 40 short epochs show it (every 5th at 3e-4 needs many more)."""
    base = tmp_path_factory.mktemp("styles")
    out = {}
    for name, every in (("info", 1), ("no_info", 10**9)):
        td3 = dataclasses.replace(SMALL, info_every=every, info_lr=1e-3)
        cfg = probe_cfg(base, name, method="td3-ltd3", td3=td3, total_steps=16 * 10 * 40)
        train(cfg, env=ProbeEnv())
        out[name] = LoadedRun(cfg.run.run_dir, env=ProbeEnv())
    trainer = make_trainer(out["info"].cfg, ProbeEnv())
    out["init"] = {a: s.params for a, s in trainer.init(0).agents.items()}
    return out


def test_ltd3_receiver_acts_differently_per_style_after_training(styles):
    human = styles["info"].learners["human"]
    for s in range(2):
        info = style_spread(human, styles["info"].params["human"], s)
        off = style_spread(human, styles["no_info"].params["human"], s)
        init = style_spread(human, styles["init"]["human"], s)
        # measured: 0.45 and 0.20 with it, 0.10 and 0.04 without, 0.05 at init
        assert info > 3 * off and info > 3 * init, (info, off, init)
        # at one state the posterior can tell the four styles apart only by the receiver's actions
        p = jax.tree.map(lambda x, s=s: x[s], styles["info"].params["human"])
        obs = jnp.tile(jnp.array([[0.5, 0.0, 0.0]]), (4, 1))
        z_hat = human.posterior(p, obs, human.mean_action(p, obs, CORNERS))
        assert float(jnp.mean((z_hat - CORNERS) ** 2)) < 0.15, z_hat  # measured 0.007 and 0.04; 0.81 says 0


# ------------------------------------------------------------------------- policies often, state rarely
def kinds(run_dir):
    """[(epoch, full)] of the complete checkpoints in run_dir, oldest first."""
    d = pathlib.Path(run_dir) / "checkpoints"
    steps = sorted(int(p.name) for p in d.iterdir() if p.name.isdigit())
    return [(s, (d / str(s) / "carry").is_dir()) for s in steps]


def cadence_cfg(tmp_path, name):
    """7 epochs, a checkpoint of the policies after each, the full state every third and at the end."""
    return probe_cfg(tmp_path, name, method="td3-ltd3-adv", total_steps=16 * 10 * 7, checkpoint_every=1,
                     full_checkpoint_every=3, keep_checkpoints=2)


class Interrupt(Exception):
    pass


@pytest.fixture(scope="module")
def cadence(tmp_path_factory):
    """An uninterrupted run: the checkpoints after each epoch, and the policies eval reads after epoch 5."""
    base = tmp_path_factory.mktemp("cadence")
    cfg = cadence_cfg(base, "full")
    seen, at5 = [], {}

    def progress(steps, metrics):
        seen.append(kinds(cfg.run.run_dir))
        if steps == 5 * cfg.steps_per_epoch:
            run = LoadedRun(cfg.run.run_dir, env=ProbeEnv())
            at5.update(params=run.params, meta=run.meta)

    out = train(cfg, env=ProbeEnv(), progress_fn=progress)
    return base, cfg, out, seen, at5


def test_policies_every_checkpoint_state_at_its_cadence_and_at_the_end(cadence):
    _, cfg, out, seen, at5 = cadence
    F, P = True, False
    # keep 2: the newest two, and beyond them the newest full one (epoch 3 while 4 and 5 hold policies only)
    assert seen == [[(1, P)], [(1, P), (2, P)], [(2, P), (3, F)], [(3, F), (4, P)], [(3, F), (4, P), (5, P)],
                    [(5, P), (6, F)], [(6, F), (7, F)]]
    assert out["checkpoint"].endswith("checkpoints/7")
    # eval reads a policies-only checkpoint when it is the newest
    assert at5["meta"]["epoch"] == 5 and at5["meta"]["full"] is False
    assert set(at5["params"]) == {"robot", "human"} and "info" in at5["params"]["human"]
    assert [cfg.is_full_checkpoint(e) for e in range(1, 8)] == [False, False, True, False, False, True, True]


def test_resume_from_the_last_full_checkpoint_equals_the_uninterrupted_run(cadence, capsys):
    base, cfg, full, _, at5 = cadence
    cut = cadence_cfg(base, "cut")

    def stop_after_5(steps, metrics):
        if steps == 5 * cut.steps_per_epoch:
            raise Interrupt  # like Ctrl-C after the checkpoint of epoch 5, two epochs after the full one

    with pytest.raises(Interrupt):
        train(cut, env=ProbeEnv(), progress_fn=stop_after_5)
    assert kinds(cut.run.run_dir) == [(3, True), (4, False), (5, False)]
    run = LoadedRun(cut.run.run_dir, env=ProbeEnv())  # what eval.py reads: the newest, policies only
    assert run.meta["epoch"] == 5
    for x, y in zip(jax.tree.leaves(run.params), jax.tree.leaves(at5["params"])):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))

    trainer = make_trainer(cfg, ProbeEnv())
    like = jax.eval_shape(trainer._init, 0)
    store = Checkpoints(cut.run.run_dir)
    with pytest.raises(CheckpointError, match=r"^checkpoint .*/cut/checkpoints/5 holds the policies only, not the "
                                              r"training state$"):
        store.restore(like, step=5)
    assert int(store.restore(like).epoch) == 3  # the newest full one
    store.close()

    # a copy without its full checkpoint cannot be resumed
    lost = base / "lost"
    os.makedirs(lost / "checkpoints")
    for s in (4, 5):
        os.rename(pathlib.Path(cut.run.run_dir) / "checkpoints" / str(s), lost / "checkpoints" / str(s))
    write_config(lost, read_config(cut.run.run_dir).with_run(run_dir=str(lost)))
    with pytest.raises(ValueError, match=rf"^no full checkpoint in {lost} to resume from$"):
        train(cut.with_run(run_dir=str(lost)), env=ProbeEnv(), resume=True)
    for s in (4, 5):
        os.rename(lost / "checkpoints" / str(s), pathlib.Path(cut.run.run_dir) / "checkpoints" / str(s))

    capsys.readouterr()
    resumed = train(cut, env=ProbeEnv(), resume=True)
    err = capsys.readouterr().err
    assert (f"resuming from {cut.run.run_dir}/checkpoints/3, the newest full checkpoint: deleted the policies-only "
            "checkpoints 4, 5, which the resumed run writes again") in err
    assert resumed["epochs"] == 7 and kinds(cut.run.run_dir) == [(6, True), (7, True)]
    a, b = Checkpoints(full["run_dir"]).restore(like), Checkpoints(resumed["run_dir"]).restore(like)
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b)):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    strip = lambda d: [r[:3] + r[4:] for r in csv.reader((pathlib.Path(d) / "metrics.csv").read_text().splitlines())]
    assert strip(full["run_dir"]) == strip(resumed["run_dir"])


def test_full_checkpoint_cadence_config_and_flag(tmp_path, capsys):
    assert TrainConfig.preset("fast", method="td3-td3").run.full_checkpoint_every == 100  # every 10th checkpoint
    assert TrainConfig.preset("fast", method="td3-td3", checkpoint_every=4).run.full_checkpoint_every == 40
    assert TrainConfig.preset("paper", method="td3-ltd3").run.full_checkpoint_every == 10_000
    assert TrainConfig.preset("fast").run.full_checkpoint_every is None  # PPO: every checkpoint is full
    fast = TrainConfig.preset("fast", method="td3-td3")  # 245 epochs: full at 100, 200 and the last
    assert [e for e in range(10, 246, 10) if fast.is_full_checkpoint(e)] == [100, 200]
    assert fast.num_epochs == 245 and fast.is_full_checkpoint(245)
    for bad in (15, 0, 2.5):
        with pytest.raises(ValueError, match=r"^run.full_checkpoint_every must be None or a positive multiple of "
                                             rf"run.checkpoint_every \(10\), got {bad}$"):
            TrainConfig.preset("fast", method="td3-td3", full_checkpoint_every=bad)
    # a config.json written before the field existed: every checkpoint was full
    old = fast.to_json().replace('"full_checkpoint_every": 100,', "")
    assert "full_checkpoint_every" not in old and TrainConfig.from_json(old).run.full_checkpoint_every is None

    cli = script("train")
    cfg, _, _ = cli.parse(["--method", "td3-td3", "--checkpoint-every", "5", "--full-checkpoint-every", "50",
                           "--run-dir", str(tmp_path / "run")])
    assert (cfg.run.checkpoint_every, cfg.run.full_checkpoint_every) == (5, 50)
    # the A/B's faster-target arm: --polyak sets τ alone, the fast preset's batch and ratio stay
    t = cli.parse(["--method", "td3-td3", "--polyak", "0.95", "--update-ratio", "0.125"])[0].td3
    assert (t.polyak, t.update_ratio, t.batch_size) == (0.95, 0.125, 1024)
    # the preset's unfused update, --fused-agents over it and --no-fused-agents back
    assert not cli.parse(["--method", "td3-td3"])[0].td3.fused_agents
    assert cli.parse(["--method", "td3-td3", "--fused-agents"])[0].td3.fused_agents
    assert not cli.parse(["--method", "td3-td3", "--fused-agents", "--no-fused-agents"])[0].td3.fused_agents
    # the learning rates and LTD3's information step; the information flags need an LTD3 receiver
    t = cli.parse(["--method", "td3-ltd3", "--pi-lr", "3e-4", "--q-lr", "3e-4", "--info-every", "4",
                   "--info-lr", "1e-3"])[0].td3
    assert (t.pi_lr, t.q_lr, t.info_every, t.info_lr, t.batch_size) == (3e-4, 3e-4, 4, 1e-3, 1024)
    capsys.readouterr()
    for argv, message in ((["--method", "td3-td3", "--info-lr", "1e-3"], "--info-lr applies to an LTD3 receiver"),
                          (["--method", "ppo-lppo", "--pi-lr", "1e-3"], "--pi-lr applies to the TD3 methods"),
                          (["--method", "td3-ltd3", "--info-every", "0"], "td3.info_every")):
        with pytest.raises(SystemExit):
            cli.parse(argv)
        err = capsys.readouterr().err.strip().splitlines()
        assert message in err[-1] and "Traceback" not in "\n".join(err), err
    write_config(tmp_path / "run", cfg)
    cfg, resume, _ = cli.parse(["--resume", str(tmp_path / "run"), "--full-checkpoint-every", "100"])
    assert resume and cfg.run.full_checkpoint_every == 100
    capsys.readouterr()
    with pytest.raises(SystemExit):
        cli.parse(["--method", "td3-td3", "--full-checkpoint-every", "7"])
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith("error: run.full_checkpoint_every must be None or a positive multiple of "
                            "run.checkpoint_every (10), got 7"), err


# ------------------------------------------------------------------------ a removed field in a stored config
@pytest.mark.parametrize("field", ["concurrent_updates", "packed_info", "predraw"])
def test_a_run_written_with_a_removed_switch_off_still_reads_and_one_with_it_on_says_why_not(tmp_path, field):
    """td3.concurrent_updates and td3.packed_info (2026-12-25, dropped after the GPU timed them no faster): a
    config.json that holds one at False is the run it was; one that held it True gets a one-line error naming
    the field."""
    cfg = TrainConfig.preset("fast", method="td3-ltd3")
    for on in (False, True):
        old = json.loads(cfg.to_json())
        old["td3"][field] = on
        run = tmp_path / f"on{on}"
        run.mkdir()
        (run / "config.json").write_text(json.dumps(old))
        if not on:
            assert read_config(run) == cfg
        else:
            with pytest.raises(CheckpointError, match=rf"td3\.{field} is no longer built") as err:
                read_config(run)
            assert "\n" not in str(err.value)

"""The shared rollout lines up what the learners see: observation, action, reward, done, value and final
value at every step, the latents' redraws, staggered starts and the partial auto-reset."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjx_assist.config import TrainConfig
from mjx_assist.envs.feeding import FeedingState
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.training import Trainer
from mjx_assist.training.run_log import short_run_note

LENGTH = 200


class ClockEnv:
    """Observes its own step count (t / 200, then two zeros); the shared reward is a known function of
    the current observation and both actions, so any misalignment of the trajectory shows."""

    episode_steps = LENGTH

    def __init__(self):
        self.obs_size = {"robot": 3, "human": 3}
        self.action_size = {"robot": 2, "human": 2}

    def reset(self, key):
        info = {"step": jnp.zeros((), jnp.int32), "key": key, "task_success": jnp.zeros(())}
        metrics = {"distance": jnp.zeros(())}
        return FeedingState(jnp.zeros(()), self._obs(jnp.int32(0)), jnp.zeros(()), jnp.zeros((), bool), metrics, info)

    def step(self, state, action):
        step = state.info["step"] + 1
        reward = reward_of(state.obs["robot"], action["robot"], action["human"])
        info = {**state.info, "step": step}
        return FeedingState(state.data, self._obs(step), reward, step >= LENGTH, {"distance": reward}, info)

    @staticmethod
    def _obs(step):
        o = jnp.concatenate([jnp.full((1,), step / LENGTH), jnp.zeros(2)])
        return {"robot": o, "human": o}


def reward_of(obs, action_r, action_h):
    return 10 * obs[..., 0] + action_r[..., 0] - 2 * action_h[..., 1]


def rollout_of(method, stagger, steps, num_envs=4, num_seeds=2):
    cfg = TrainConfig.preset("fast", method=method, num_envs=num_envs, steps_per_env=steps, num_seeds=num_seeds,
                             stagger_starts=stagger)
    trainer = Trainer(cfg, ClockEnv())
    carry = trainer.init(0)
    params = {a: carry.agents[a].params for a in ("robot", "human")}
    _, traj, stats = jax.jit(trainer.rollout)(carry.rollout, params)
    return trainer, params, jax.device_get(traj), jax.device_get(stats)


@pytest.fixture(scope="module", params=[False, True], ids=["lockstep", "staggered"])
def lppo_rollout(request):
    return request.param, rollout_of("ppo-lppo", request.param, LENGTH + 10)


def test_every_step_lines_up(lppo_rollout):
    stagger, (trainer, params, traj, _) = lppo_rollout
    T, S, B = traj["done"].shape
    clock = np.rint(traj["obs"]["robot"][..., 0] * LENGTH).astype(int)  # [T, S, B] the step each obs shows
    start = (np.arange(B) % LENGTH) if stagger else np.zeros(B, int)
    expected = (start[None, None, :] + np.arange(T)[:, None, None]) % LENGTH
    expected[0] = 0  # a staggered env starts later in its first episode, from the reset's observation
    np.testing.assert_array_equal(clock, np.broadcast_to(expected, clock.shape))
    # the reward of step t is that of obs t and the actions taken at t
    np.testing.assert_allclose(traj["reward"], reward_of(traj["obs"]["robot"], traj["action"]["robot"],
                                                         traj["action"]["human"]), rtol=1e-5, atol=1e-5)
    # done exactly after the 200th step of an episode
    np.testing.assert_array_equal(traj["done"], clock == LENGTH - 1)
    # values of obs t with z of t
    human, robot = trainer.learners["human"], trainer.learners["robot"]
    value_h = jax.vmap(jax.vmap(human.value, (0, 0, 0)), (None, 0, 0))(params["human"], traj["obs"]["human"], traj["z"])
    np.testing.assert_allclose(traj["value"]["human"], value_h, rtol=1e-5, atol=1e-5)
    # final value: at the time limit, the value of the last observation (step 200) with the ending
    # episode's own z (not the next episode's); elsewhere the next step's observation
    final_obs = np.concatenate([np.ones((S, B, 1)), np.zeros((S, B, 2))], -1).astype(np.float32)
    seed_params = lambda agent, s: jax.tree.map(lambda x: x[s], params[agent])
    for t, s, b in zip(*np.nonzero(traj["done"])):
        v_old = human.value(seed_params("human", s), final_obs[s, b], traj["z"][t, s, b])
        assert traj["final_value"]["human"][t, s, b] == pytest.approx(float(v_old), abs=1e-5)
        if t + 1 < T:
            v_new = human.value(seed_params("human", s), final_obs[s, b], traj["z"][t + 1, s, b])
            assert abs(float(v_new) - float(v_old)) > 1e-6  # the redrawn z would give another value
        value_r = robot.value(seed_params("robot", s), final_obs[s, b], jnp.zeros(0))
        assert traj["final_value"]["robot"][t, s, b] == pytest.approx(float(value_r), abs=1e-5)
    not_done = ~traj["done"][:-1]
    np.testing.assert_allclose(traj["final_value"]["human"][:-1][not_done], traj["value"]["human"][1:][not_done],
                               rtol=1e-5, atol=1e-5)
    # z is redrawn where an episode ended, and only there
    changed = np.any(traj["z"][1:] != traj["z"][:-1], axis=-1)
    np.testing.assert_array_equal(changed, traj["done"][:-1])
    assert traj["done"].sum() >= S * B // 2


def counted_ends(traj, stagger):
    """[T, S, B]: the steps where an episode that counts ends. An episode counts if it started at a reset:
    every env's first one in lockstep, only env 0's when staggered."""
    counted = traj["done"].copy()
    if stagger:
        starts = np.arange(counted.shape[2]) % LENGTH
        for b in range(counted.shape[2]):
            first_end = np.flatnonzero(traj["done"][:, 0, b])[0]
            counted[first_end, :, b] = starts[b] == 0
    return counted


def test_staggered_first_episodes_are_not_counted(lppo_rollout):
    stagger, (_, _, traj, stats) = lppo_rollout
    _, S, B = traj["done"].shape
    clock = np.rint(traj["obs"]["robot"][..., 0] * LENGTH).astype(int)
    counted = counted_ends(traj, stagger)
    np.testing.assert_array_equal(stats["episodes"], counted.sum((0, 2)))
    # the metrics average the counted episodes' returns: reconstruct them from the rewards
    for s in range(S):
        returns = []
        for b in range(B):
            ends = np.flatnonzero(traj["done"][:, s, b])
            begin = 0
            for e in ends:
                if counted[e, s, b]:
                    assert clock[begin, s, b] == 0
                    returns.append(traj["reward"][begin:e + 1, s, b].sum())
                begin = e + 1
        assert stats["return"][s] == pytest.approx(sum(returns), rel=1e-4)


def test_short_run_note_warns_exactly_when_no_counted_episode_ends(lppo_rollout):
    # a run of n steps an env logs a training return iff a counted episode ends in its first n steps
    stagger, (_, _, traj, _) = lppo_rollout
    counted = counted_ends(traj, stagger)
    for n in range(1, counted.shape[0] + 1):
        note = short_run_note(1, n, LENGTH)
        assert (note is None or "no training return" not in note) == bool(counted[:n].any()), (n, note)
        if note and not counted[:n].any():
            assert f"each env plays {n} steps" in note and f"{LENGTH}-step episode" in note
    assert "no training return" in short_run_note(123, 1, 200)  # epochs x steps an epoch (16 384 envs, 2 M)
    # from one episode to two the return is logged, but the later steps are trained on least (8 192 envs, 2 M)
    assert "fewer than two 200-step episodes" in short_run_note(245, 1, 200)
    assert "fewer than two" in short_run_note(2, 100, 200) and "fewer than two" in short_run_note(1, 399, 200)
    assert short_run_note(1, 400, 200) is None and short_run_note(245, 2, 200) is None  # 4 096 envs: learned


def test_staggered_starts_end_few_episodes_per_step():
    trainer, _, traj, _ = rollout_of("ppo-lppo-adv", True, LENGTH, num_envs=450, num_seeds=1)
    # env i starts at step i mod 200: in 200 steps each env ends once, ceil(450 / 200) = 3 at most per step
    per_step = traj["done"].sum(2)[:, 0]
    assert per_step.max() == 3 and trainer.wrapped.max_resets == 3
    np.testing.assert_array_equal(traj["done"].sum(0)[0], np.ones(450))
    assert np.all(per_step >= 2)  # ends spread over every step, none bunched


def test_partial_auto_reset_equals_resetting_the_whole_batch():
    env = ClockEnv()
    keys = jax.random.split(jax.random.PRNGKey(0), 6)
    state = jax.vmap(env.reset)(keys)
    state = state.replace(info={**state.info, "step": jnp.array([199, 5, 199, 0, 7, 150])})
    action = {"robot": jnp.ones((6, 2)), "human": jnp.ones((6, 2))}
    full, _ = BatchedAutoReset(env).step_with_final(state, action)
    some, stepped_some = BatchedAutoReset(env, max_resets=2).step_with_final(state, action)
    few, _ = BatchedAutoReset(env, max_resets=1).step_with_final(state, action)  # 2 done, one at a time
    for other in (some, few):
        for a, b in zip(jax.tree.leaves(full), jax.tree.leaves(other)):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    np.testing.assert_array_equal(np.asarray(full.info["step"]), [0, 6, 0, 1, 8, 151])
    np.testing.assert_allclose(np.asarray(stepped_some.obs["robot"][:, 0]), np.array([200, 6, 200, 1, 8, 151]) / 200)
    np.testing.assert_array_equal(np.asarray(full.done), [True, False, True, False, False, False])

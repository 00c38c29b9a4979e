"""The soak's fault counts: zero over a whole random-action episode on every robot (the CPU version of
`python -m mjx_assist.studies.soak`), and each fault detected where one is planted."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from conftest import BATCH

from mjx_assist.envs import EPISODE_STEPS
from mjx_assist.envs.feeding import EATEN, SPILLED
from mjx_assist.studies.soak import deep_pairs, faults, name_pairs


def random_episode(c, seed):
    """The batch's states after each step of one whole episode under uniform random actions."""
    state = c.start(seed)
    key = jax.random.PRNGKey(seed)
    for t in range(EPISODE_STEPS):
        k_r, k_h = jax.random.split(jax.random.fold_in(key, t))
        state = c.step(state, {"robot": jax.random.uniform(k_r, (BATCH, 7), minval=-1, maxval=1),
                               "human": jax.random.uniform(k_h, (BATCH, 4), minval=-1, maxval=1)})
        yield state


def test_a_random_action_episode_has_no_faults(robot_env):
    check = jax.jit(lambda s: faults(robot_env.env, s))
    totals = {"nonfinite": 0, "outside": 0, "penetrating": 0}
    deepest = 0.0
    for state in random_episode(robot_env, seed=3):
        f = jax.device_get(check(state))
        for k in totals:
            totals[k] += int(np.sum(f[k]))
        deepest = max(deepest, float(np.max(f["max_penetration"])))
    assert totals == {"nonfinite": 0, "outside": 0, "penetrating": 0}
    assert deepest < 0.01


def test_planted_faults_are_counted(jaco):
    state = jaco.start(0)
    env = jaco.env
    clean = faults(env, state)
    assert int(clean["nonfinite"].sum()) == 0 and int(clean["outside"].sum()) == 0
    d = state.data
    qpos = d.qpos.at[0, env.food_qadr[2] + 2].set(-1.0)  # env 0: one particle under the floor
    qpos = qpos.at[1, env.food_qadr[0]].set(4.0)  # env 1: one beyond the floor's edge
    qvel = d.qvel.at[1, 0].set(jnp.nan)
    # env 0: an eaten particle moved away and a spilled one under the floor, both out of play by design
    status = state.info["food_status"].at[0, 5].set(EATEN).at[0, 6].set(SPILLED)
    qpos = qpos.at[0, env.food_qadr[5]].set(1500.0).at[0, env.food_qadr[6] + 2].set(-0.5)
    contact = d._impl.contact
    dist = contact.dist.at[0, 0].set(-0.05)  # env 0: a contact 5 cm deep
    d = d.replace(qpos=qpos, qvel=qvel, _impl=d._impl.replace(contact=contact.replace(dist=dist)))
    f = jax.device_get(faults(env, state.replace(data=d, info={**state.info, "food_status": status})))
    np.testing.assert_array_equal(f["outside"], [1, 1])
    np.testing.assert_array_equal(f["nonfinite"], [0, 1])
    np.testing.assert_array_equal(f["penetrating"], [1, 0])
    assert f["max_penetration"][0] == pytest.approx(0.05)
    # the deep contact is named by its geom pair, counted once over the batch
    mj = env.mj_model["male"]
    pairs = np.asarray(jax.device_get(deep_pairs(env, d, 0.01)))
    g1, g2 = (int(g) for g in contact.geom[0, 0])
    assert pairs.sum() == 1 and pairs[g1, g2] == 1
    named = name_pairs(mj, pairs)
    assert list(named.values()) == [1]
    a, b = list(named)[0].split(" / ")
    for g, label in ((g1, a), (g2, b)):
        assert label == (mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_GEOM, g)
                         or f"{mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, int(mj.geom_bodyid[g]))}#{g}")

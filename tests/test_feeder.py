"""The scripted caregiver (mjx_assist/studies/feeder.py) feeds through the env's own action interface: the arm's
motion carries the food in the scoop to the mouth, where it is eaten, none spilled. This checks the
control law, the food's contacts with the scoop and the eaten test together, end to end."""

from __future__ import annotations

import jax
import numpy as np

from mjx_assist.envs.feeding import EATEN
from mjx_assist.studies.feeder import STEP_GAIN, make_feeder

STEPS = 100  # the feeder reaches the mouth in 50-80 steps from the banks' initial states


def test_step_gain_is_the_servo_gain_of_the_spec():
    assert abs(STEP_GAIN - 0.0297) < 5e-5  # spec 1.1: 0.25 a (1 - 0.975^5) rad per env step


def test_feeder_carries_food_to_the_mouth(jaco):
    act = jax.jit(make_feeder(jaco.env))
    state = jaco.start(seed=3)
    start = np.linalg.norm(np.asarray(state.obs["robot"][:, 7:10]), axis=1)
    eaten = spilled = food = 0.0
    closest = start
    for _ in range(STEPS):
        actions = act(state.obs, None)
        assert np.abs(np.asarray(actions["robot"])).max() <= 1.0 + 1e-6
        state = jaco.step(state, actions)
        eaten = eaten + np.asarray(state.metrics["eaten"])
        spilled = spilled + np.asarray(state.metrics["spilled"])
        food = food + np.asarray(state.metrics["food"])
        closest = np.minimum(closest, np.linalg.norm(np.asarray(state.obs["robot"][:, 7:10]), axis=1))
    assert (start > 0.3).all(), start  # it starts far away: the arm did the carrying
    assert (closest < 0.04).all(), closest
    # with the scoop kept level nothing falls out; every particle reaches the mouth
    np.testing.assert_array_equal(spilled, 0.0)
    np.testing.assert_array_equal(eaten, 8.0)
    np.testing.assert_allclose(food, 20.0 * eaten)
    assert (np.asarray(state.info["food_status"]) == EATEN).all()
    assert (np.asarray(state.info["task_success"]) == 1.0).all()


def test_feeder_noise_is_gaussian_on_the_robot_actions(jaco):
    clean, noisy = jax.jit(make_feeder(jaco.env)), jax.jit(make_feeder(jaco.env, noise=0.5))
    obs = jax.tree.map(lambda x: np.repeat(np.asarray(x)[:1], 64, axis=0), jaco.start(seed=3).obs)
    a0, a1 = clean(obs, None), noisy(obs, jax.random.PRNGKey(0))
    diff = np.asarray(a1["robot"] - a0["robot"])  # 64 x 7 draws
    assert abs(diff.std() - 0.5) < 0.05 and abs(diff.mean()) < 0.06
    np.testing.assert_array_equal(np.asarray(a1["human"]), 0.0)

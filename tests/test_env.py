"""The feeding env's contract (issue: feeding environment), on tiny batches of the CPU MJX path."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from conftest import BATCH

from mjx_assist import make_env
from mjx_assist.envs import reward
from mjx_assist.envs.feeding import EATEN, EPISODE_STEPS, SPILLED
from mjx_assist.envs.robots import HUMAN_JOINTS, ROBOT_JOINTS
from mjx_assist.envs.scene import load_model


def rollout(c, state, actions_fn, steps):
    states = []
    for t in range(steps):
        state = c.step(state, actions_fn(t))
        states.append(state)
    return states


def test_random_episode_shapes_nan_done(robot_env):
    c = robot_env
    state = c.start(seed=1)
    assert state.obs["robot"].shape == (BATCH, 25) and state.obs["human"].shape == (BATCH, 23)
    keys = jax.random.split(jax.random.PRNGKey(2), EPISODE_STEPS)

    def act(t):
        kr, kh = jax.random.split(keys[t])
        return {"robot": jax.random.uniform(kr, (BATCH, 7), minval=-1, maxval=1),
                "human": jax.random.uniform(kh, (BATCH, 4), minval=-1, maxval=1)}

    for t in range(EPISODE_STEPS):
        state = c.step(state, act(t))
        assert not bool(state.done.any()) or t == EPISODE_STEPS - 1, f"done early at step {t + 1}"
        for name in ("robot", "human"):
            assert np.isfinite(np.asarray(state.obs[name])).all(), (name, t)
        assert np.isfinite(np.asarray(state.reward)).all()
        # the weighted terms add up to the reward
        total = sum(np.asarray(state.metrics[k]) for k in reward.TERMS)
        np.testing.assert_allclose(total, np.asarray(state.reward), rtol=1e-5, atol=1e-5)
    assert bool(state.done.all())
    assert int(state.info["step"][0]) == EPISODE_STEPS


def test_distal_joint_step_response(robot_env):
    """+1 held on wrist joint 7 moves it 0.0297 rad per env step (unsaturated servo)."""
    c = robot_env
    state = c.start(seed=3)
    a = c.zeros()
    a["robot"] = a["robot"].at[:, 6].set(1.0)
    a["human"] = a["human"].at[:, 1].set(1.0)
    q0 = np.asarray(state.data.qpos[:, c.env.r_qadr[6]])
    h0 = np.asarray(state.data.qpos[:, c.env.h_qadr[1]])
    steps = rollout(c, state, lambda t: a, 3)
    prev_q, prev_h = q0, h0
    for i, s in enumerate(steps):
        q = np.asarray(s.data.qpos[:, c.env.r_qadr[6]])
        np.testing.assert_allclose(q - prev_q, 0.0297, atol=0.003)
        # the person's head_x too, unless the episode drew tremor or the joint is near its limit
        h = np.asarray(s.data.qpos[:, c.env.h_qadr[1]])
        free = (np.asarray(s.info["impairment"]) != 3) & (np.asarray(s.info["human_hi"][:, 1]) - h0 > 0.1)
        assert free.any(), "pick a seed where some env's head_x is free to move"
        np.testing.assert_allclose((h - prev_h)[free], 0.0297, atol=0.003)
        prev_q, prev_h = q, h


def test_food_stays_with_zero_actions(robot_env):
    c = robot_env
    state = c.start(seed=4)
    for _ in range(EPISODE_STEPS):
        state = c.step(state, c.zeros())
        assert float(state.metrics["spilled"].sum()) == 0.0
    assert (np.asarray(state.info["food_status"]) == 0).all()
    # still resting in the scoop: within its footprint in the spoon frame
    env = c.env
    for b in range(BATCH):
        d = jax.tree.map(lambda x, b=b: x[b], state.data)
        local = (np.asarray(d.xpos[env.food_body]) - np.asarray(d.site_xpos[env.site_spoon])) @ np.asarray(
            d.site_xmat[env.site_spoon])
        assert (np.abs(local[:, 0]) < 0.02).all() and (np.abs(local[:, 2]) < 0.035).all(), local
        assert ((local[:, 1] > 0.0) & (local[:, 1] < 0.03)).all(), local


def _set_food(state, env, pos, vel=None):
    qpos = state.data.qpos.at[:, env.food_qadr[:, None] + np.arange(3)].set(pos)
    qvel = state.data.qvel.at[:, env.food_dof[:, None] + np.arange(6)].set(0.0)
    if vel is not None:
        qvel = qvel.at[:, env.food_dof[:, None] + np.arange(3)].set(vel)
    return state.replace(data=state.data.replace(qpos=qpos, qvel=qvel))


def test_food_eaten_at_mouth_with_speed_term(jaco):
    """Food in front of the mouth is eaten: +20 each, task success, and the speed penalty of the particle
    at that moment. A particle launched upward at v0 = 3 g dt returns to its height after the five Euler
    substeps and moves at v0 - 5 g dt = -2 g dt then, 0.392 m/s."""
    c, env = jaco, jaco.env
    state = c.start(seed=5)
    mouth = np.asarray(state.data.site_xpos[:, env.site_mouth])
    grid = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * 0.00525  # not touching
    pos = mouth[:, None, :] + np.array([0.0, -0.018, 0.0]) + grid[None]
    g, dt = 9.81, env.dt
    vel = np.zeros((BATCH, 8, 3))
    vel[..., 2] = 3 * g * dt
    state = _set_food(state, env, jnp.asarray(pos), jnp.asarray(vel))
    out = c.step(state, c.zeros())
    np.testing.assert_array_equal(np.asarray(out.metrics["eaten"]), 8.0)
    np.testing.assert_allclose(np.asarray(out.metrics["food"]), 160.0)
    np.testing.assert_allclose(np.asarray(out.metrics["food_velocity"]), -8 * 2 * g * dt, rtol=1e-3)
    assert (np.asarray(out.info["task_success"]) == 1.0).all()
    assert (np.asarray(out.info["food_status"]) == EATEN).all()
    # eaten food leaves play: far away, and never counted again
    assert (np.asarray(out.data.qpos[:, env.food_qadr[:, None] + np.arange(3)]) > 900).all()
    again = c.step(out, c.zeros())
    assert float(again.metrics["eaten"].sum()) == 0.0 and float(again.metrics["food"].sum()) == 0.0


def test_food_eaten_when_scoop_brought_to_mouth(jaco):
    """Put the arm (IK) so the scoop is just in front of the mouth, food riding along in the scoop: eaten."""
    from mjx_assist.envs.init_bank import _Arm

    c, env = jaco, jaco.env
    state = c.start(seed=21)
    qs, food = [], []
    for b in range(BATCH):
        m = load_model("jaco", "female" if bool(state.info["female"][b]) else "male")
        arm = _Arm(m, env.spec)
        arm.set_base(np.asarray(state.info["base_pos"][b]), -math.pi / 2)
        arm.d.qpos[:] = np.asarray(state.data.qpos[b])
        mujoco.mj_kinematics(m, arm.d)
        spoon = m.site("spoon").id
        pos0, rot0 = arm.d.site_xpos[spoon].copy(), arm.d.site_xmat[spoon].reshape(3, 3).copy()
        local = (np.asarray(state.data.xpos[b, env.food_body]) - pos0) @ rot0
        mouth = arm.d.site_xpos[m.site("mouth").id].copy()
        q, err, _ = _solve_spoon(arm, m, np.asarray(state.data.qpos[b, env.r_qadr]), mouth + np.array([0, -0.015, -0.005]))
        assert err < 0.005, err
        rot1 = arm.d.site_xmat[spoon].reshape(3, 3)
        qs.append(q)
        food.append(arm.d.site_xpos[spoon] + local @ rot1.T)
    qpos = state.data.qpos.at[:, env.r_qadr].set(jnp.asarray(np.array(qs)))
    state = _set_food(state.replace(data=state.data.replace(qpos=qpos)), env, jnp.asarray(np.array(food)))
    out = c.step(state, c.zeros())
    eaten = np.asarray(out.metrics["eaten"])
    assert (eaten >= 6).all(), eaten
    np.testing.assert_allclose(np.asarray(out.metrics["food"]), 20.0 * eaten - 5.0 * np.asarray(out.metrics["spilled"]))
    assert (np.asarray(out.info["task_success"]) == 1.0).all()


def test_food_spilled_when_spoon_turned_over(jaco):
    c, env = jaco, jaco.env
    state = c.start(seed=6)
    # turn the wrist (joint 7, the spoon's roll) half a turn: the scoop faces down
    j7 = env.r_qadr[6]
    state = state.replace(data=state.data.replace(qpos=state.data.qpos.at[:, j7].add(math.pi)))
    spilled = np.zeros(BATCH)
    food_term = np.zeros(BATCH)
    for _ in range(6):
        state = c.step(state, c.zeros())
        spilled += np.asarray(state.metrics["spilled"])
        food_term += np.asarray(state.metrics["food"])
    np.testing.assert_array_equal(spilled, 8.0)
    np.testing.assert_allclose(food_term, -5.0 * 8)
    assert (np.asarray(state.info["food_status"]) == SPILLED).all()


def test_food_hit_counted_once(jaco):
    """A particle resting on the thigh touches the person: -1 once, not again."""
    c, env = jaco, jaco.env
    state = c.start(seed=7)
    m = env.mj_model["male"]
    thigh = m.geom("human_thigh_r").id
    d = jax.tree.map(lambda x: x[0], state.data)
    centre = np.asarray(d.geom_xpos[thigh])
    top = centre + np.array([0, 0, m.geom_size[thigh, 0] + 0.004])  # 1 mm into the thigh's surface
    pos = np.array(state.data.xpos[:, env.food_body])
    pos[:, 0] = top
    female = np.asarray(state.info["female"])
    state = _set_food(state, env, jnp.asarray(pos))
    out = c.step(state, c.zeros())
    hits = np.asarray(out.metrics["hit"])
    # the female thigh is thinner and lower: the particle only grazes a male one for sure
    assert (~female).any(), "pick a seed with a male person"
    assert hits[~female].tolist() == [1.0] * int((~female).sum())
    np.testing.assert_allclose(np.asarray(out.metrics["food_hit"]), -hits)
    again = c.step(out, c.zeros())
    assert float(again.metrics["hit"][~female].sum()) == 0.0


def test_reward_terms_by_hand(jaco):
    """Distance, action and end-effector speed against values computed with plain MuJoCo."""
    c = jaco
    state = c.start(seed=8)
    key = jax.random.PRNGKey(9)
    a = {"robot": 1.5 * jax.random.normal(key, (BATCH, 7)), "human": jax.random.normal(key, (BATCH, 4))}
    out = c.step(state, a)
    raw_action = np.concatenate([np.asarray(a["robot"]), np.asarray(a["human"])], axis=1)
    np.testing.assert_allclose(np.asarray(out.metrics["action"]), -0.01 * np.linalg.norm(raw_action, axis=1), rtol=1e-5)
    for b in range(BATCH):
        female = bool(out.info["female"][b])
        m = load_model("jaco", "female" if female else "male")
        d = mujoco.MjData(m)
        d.qpos[:] = np.asarray(out.data.qpos[b])
        d.qvel[:] = np.asarray(out.data.qvel[b])
        mujoco.mj_forward(m, d)
        dist = np.linalg.norm(d.site("mouth").xpos - d.site("spoon").xpos)
        np.testing.assert_allclose(float(out.metrics["distance"][b]), -dist, rtol=1e-4)
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, m.site("ee").id, vel, 0)
        np.testing.assert_allclose(float(out.metrics["ee_velocity"][b]), -0.25 * np.linalg.norm(vel[3:]), rtol=1e-3, atol=1e-6)


def test_force_terms_pure():
    """The force and high-force terms, and the 10 N switch, on hand-made inputs."""
    base = {"spoon_to_mouth": 0.0, "action": jnp.zeros(11), "ee_speed": 0.0, "n_eaten": 0.0, "n_spilled": 0.0,
            "n_hit": 0.0, "eaten_speed_sum": 0.0}
    w = reward.RewardWeights()
    low = reward.weighted(reward.raw_terms(force_robot=2.0, force_spoon=9.99, **base), w)
    high = reward.weighted(reward.raw_terms(force_robot=2.0, force_spoon=10.0, **base), w)
    np.testing.assert_allclose(float(low["force"]), -0.01 * 11.99, rtol=1e-6)
    assert float(low["high_force"]) == 0.0
    np.testing.assert_allclose(float(high["high_force"]), -0.05 * 10.0, rtol=1e-6)


def test_spoon_pressed_on_face_gives_force(jaco):
    """Driving the spoon into the face produces spoon-on-person force in the obs and the reward."""
    c, env = jaco, jaco.env
    state = c.start(seed=10)
    # set the arm (position IK of the spoon site, plain MuJoCo) to a pose whose scoop lies in the face
    from mjx_assist.envs.init_bank import _Arm

    qs, inside = [], []
    for b in range(BATCH):
        female = bool(state.info["female"][b])
        m = load_model("jaco", "female" if female else "male")
        arm = _Arm(m, env.spec)
        arm.set_base(np.asarray(state.info["base_pos"][b]), -math.pi / 2)
        arm.d.qpos[:] = np.asarray(state.data.qpos[b])
        mujoco.mj_kinematics(m, arm.d)
        head_geom = m.geom("human_head").id
        head = arm.d.geom_xpos[head_geom].copy()
        # aim the scoop 2 cm inside the face, from the front (-y)
        goal = head + np.array([0.0, -(m.geom_size[head_geom, 0] - 0.02), 0.0])
        q, _err, _ = _solve_spoon(arm, m, np.asarray(state.data.qpos[b, env.r_qadr]), goal)
        qs.append(q)
        inside.append(np.linalg.norm(arm.d.site_xpos[m.site("spoon").id] - head) < m.geom_size[head_geom, 0])
    inside = np.array(inside)
    assert inside.any(), "the test did not manage to press the spoon into the face"
    qpos = state.data.qpos.at[:, env.r_qadr].set(jnp.asarray(np.array(qs)))
    state = state.replace(data=state.data.replace(qpos=qpos))
    out = c.step(state, c.zeros())
    f_spoon = np.asarray(out.obs["robot"][:, 24])
    # the face may push the spoon out before the last substep, whose contacts the force reads: over seeds
    # 10-21 at most one env of the two reads a force (seed 10: env 1), so this stays a check on one env
    assert (f_spoon[inside] > 0).any(), f_spoon
    assert (f_spoon[~inside] == 0).all(), f_spoon
    np.testing.assert_allclose(np.asarray(out.obs["human"][:, 22]), f_spoon)
    np.testing.assert_allclose(np.asarray(out.info["total_force_on_human"]), f_spoon + np.asarray(out.obs["human"][:, 21]), rtol=1e-5)
    expected = -0.01 * np.asarray(out.info["total_force_on_human"])
    np.testing.assert_allclose(np.asarray(out.metrics["force"]), expected, rtol=1e-5)
    high = np.where(f_spoon >= 10, -0.05 * f_spoon, 0.0)
    np.testing.assert_allclose(np.asarray(out.metrics["high_force"]), high, rtol=1e-5)


def _solve_spoon(arm, m, q0, goal):
    """Position IK of the spoon site (tests only)."""
    site = m.site("spoon").id
    q = q0.copy()
    jacp = np.zeros((3, m.nv))
    for _ in range(200):
        arm.d.qpos[arm.qadr] = q
        mujoco.mj_kinematics(m, arm.d)
        mujoco.mj_comPos(m, arm.d)
        e = goal - arm.d.site_xpos[site]
        mujoco.mj_jacSite(m, arm.d, jacp, None, site)
        jac = jacp[:, arm.dofadr]
        q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(3), e), arm.lo, arm.hi)
    return q, float(np.linalg.norm(e)), None


@pytest.mark.parametrize("gender, expected", [("male", (0, -0.08, 1.2085)), ("female", (0, -0.07, 1.142))])
def test_mouth_at_zero_head_angles(gender, expected):
    m = load_model("jaco", gender)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    for j in HUMAN_JOINTS:
        assert d.joint(j).qpos[0] == 0.0
    np.testing.assert_allclose(d.site("mouth").xpos, expected, atol=1e-3)


def test_observation_slices_match_mujoco(robot_env):
    """Every slice of both observations against plain MuJoCo on the same state."""
    c, env = robot_env, robot_env.env
    state = c.step(c.start(seed=11), c.zeros())
    for b in range(BATCH):
        female = bool(state.info["female"][b])
        m = load_model(env.robot, "female" if female else "male")
        m.body_pos[m.body("robot_base").id] = np.asarray(state.info["base_pos"][b])
        m.body_quat[m.body("robot_base").id] = np.asarray(state.info["base_quat"][b])
        d = mujoco.MjData(m)
        d.qpos[:] = np.asarray(state.data.qpos[b])
        mujoco.mj_forward(m, d)

        def frame(pos, mat, p):
            return (p - pos) @ mat

        def quat_in(frame_quat, q):
            out = np.zeros(4)
            inv = np.zeros(4)
            mujoco.mju_negQuat(inv, frame_quat)
            mujoco.mju_mulQuat(out, inv, q)
            return np.r_[out[1:], out[0]]  # x, y, z, w

        base = d.body("robot_base")
        rmat = base.xmat.reshape(3, 3)
        rpos = base.xpos + rmat @ np.array(env.spec.obs_frame_offset)
        spoon_body = m.site_bodyid[m.site("spoon").id]
        spoon_q, head_q = d.xquat[spoon_body], d.body("human_head").xquat
        obs = np.asarray(state.obs["robot"][b])
        np.testing.assert_allclose(obs[0:3], frame(rpos, rmat, d.site("spoon").xpos), atol=1e-4)
        np.testing.assert_allclose(obs[3:7], quat_in(base.xquat, spoon_q), atol=1e-4)
        np.testing.assert_allclose(obs[7:10], (d.site("spoon").xpos - d.site("mouth").xpos) @ rmat, atol=1e-4)
        q = np.array([d.joint(j).qpos[0] for j in ROBOT_JOINTS])
        np.testing.assert_allclose(obs[10:17], (q + np.pi) % (2 * np.pi) - np.pi, atol=1e-4)
        assert (obs[10:17] >= -np.pi).all() and (obs[10:17] < np.pi).all()
        np.testing.assert_allclose(obs[17:20], frame(rpos, rmat, d.body("human_head").xpos), atol=1e-4)
        np.testing.assert_allclose(obs[20:24], quat_in(base.xquat, head_q), atol=1e-4)
        hb = d.body("human_base")
        hmat = hb.xmat.reshape(3, 3)
        obs = np.asarray(state.obs["human"][b])
        np.testing.assert_allclose(obs[0:3], frame(hb.xpos, hmat, d.site("spoon").xpos), atol=1e-4)
        np.testing.assert_allclose(obs[3:7], quat_in(hb.xquat, spoon_q), atol=1e-4)
        np.testing.assert_allclose(obs[10:14], [d.joint(j).qpos[0] for j in HUMAN_JOINTS], atol=1e-5)
        np.testing.assert_allclose(obs[14:17], frame(hb.xpos, hmat, d.body("human_head").xpos), atol=1e-4)
        np.testing.assert_allclose(obs[17:21], quat_in(hb.xquat, head_q), atol=1e-4)


def test_sincos_robot_angles(jaco):
    """robot_angles="sincos" replaces the 7 wrapped angles by their sines and cosines and leaves the rest of
    the observation as it was; the feeder reads its angles back from them and acts as on the wrapped env."""
    from mjx_assist.studies.clone_probe import to_sincos
    from mjx_assist.studies.feeder import make_feeder

    env = make_env("jaco", robot_angles="sincos")
    assert env.obs_size == {"robot": 32, "human": 23} and env.robot_obs_slices["angles"] == slice(10, 24)
    assert jaco.env.obs_size["robot"] == 25 and jaco.env.robot_obs_slices["head_pos"] == slice(17, 20)
    state = jaco.step(jaco.start(seed=11), jaco.zeros())
    forces = jax.vmap(env._contact_forces)(state.data)
    obs = np.asarray(jax.jit(jax.vmap(env._observe))(state.data, forces)["robot"])
    wrapped = np.asarray(state.obs["robot"])
    q = np.asarray(state.data.qpos[:, env.r_qadr])
    np.testing.assert_allclose(obs[:, 10:17], np.sin(q), atol=1e-6)
    np.testing.assert_allclose(obs[:, 17:24], np.cos(q), atol=1e-6)
    np.testing.assert_array_equal(obs[:, :10], wrapped[:, :10])
    np.testing.assert_array_equal(obs[:, 24:], wrapped[:, 17:])
    # the clone probe's conversion of a wrapped observation is this layout
    np.testing.assert_allclose(np.asarray(to_sincos(wrapped, jaco.env.robot_obs_slices["angles"])), obs, atol=1e-6)
    feed_w, feed_s = jax.jit(make_feeder(jaco.env)), jax.jit(make_feeder(env))
    a_w = feed_w(state.obs, None)["robot"]
    a_s = feed_s({"robot": jnp.asarray(obs), "human": state.obs["human"]}, None)["robot"]
    np.testing.assert_allclose(np.asarray(a_s), np.asarray(a_w), atol=1e-4)
    with pytest.raises(ValueError, match="unknown robot_angles 'polar'; valid: wrapped, sincos"):
        make_env("jaco", robot_angles="polar")


def test_vmapped_batch_matches_single_envs(jaco):
    c, env = jaco, jaco.env
    state = c.start(seed=12)
    key = jax.random.PRNGKey(13)
    actions = [{"robot": jax.random.uniform(jax.random.fold_in(key, t), (BATCH, 7), minval=-1, maxval=1),
                "human": jax.random.uniform(jax.random.fold_in(key, 100 + t), (BATCH, 4), minval=-1, maxval=1)}
               for t in range(2)]
    single = jax.jit(env.step)
    batched = state
    singles = [jax.tree.map(lambda x, b=b: x[b], state) for b in range(BATCH)]
    for a in actions:
        batched = c.step(batched, a)
        singles = [single(s, jax.tree.map(lambda x, b=b: x[b], a)) for b, s in enumerate(singles)]
    # The batched and the single programs are compiled separately and round float32 differently;
    # 1e-4 (0.1 mm, 0.1 mrad) allows that rounding and is far below any error of a wrong transition.
    for b, s in enumerate(singles):
        np.testing.assert_allclose(np.asarray(batched.data.qpos[b]), np.asarray(s.data.qpos), atol=1e-4)
        np.testing.assert_allclose(np.asarray(batched.reward[b]), np.asarray(s.reward), atol=1e-4)
        np.testing.assert_allclose(np.asarray(batched.obs["robot"][b]), np.asarray(s.obs["robot"]), atol=1e-4)


def test_each_env_depends_on_its_own_key_only(jaco):
    """An env's reset and step depend on its key alone, not on its place in the batch or on its neighbour:
    the batch reset from keys (a, b) is the one from (b, a) swapped, and so is one step of it; different
    keys draw different episodes."""
    keys = jax.random.split(jax.random.PRNGKey(14), BATCH)
    a = jaco.step(jaco.reset(keys), jaco.zeros())
    b = jaco.step(jaco.reset(keys[::-1]), jaco.zeros())
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y)[::-1])
    for x in (a.info["human_target"], a.data.qpos):
        x = np.asarray(x)
        assert not np.allclose(x[0], x[1])


def test_bad_actions_and_names(jaco):
    env = jaco.env
    state = jax.tree.map(lambda x: x[0], jaco.start(seed=16))
    with pytest.raises(ValueError, match=r"robot action must have shape \(7,\)"):
        env.step(state, {"robot": jnp.zeros(6), "human": jnp.zeros(4)})
    with pytest.raises(ValueError, match=r"human action must have shape \(4,\)"):
        env.step(state, {"robot": jnp.zeros(7), "human": jnp.zeros((4, 1))})
    with pytest.raises(ValueError, match="keys"):
        env.step(state, jnp.zeros(11))
    with pytest.raises(ValueError, match="valid robots: pr2, jaco, baxter, sawyer"):
        make_env("kuka")
    with pytest.raises(ValueError, match="valid: active, static"):
        make_env("jaco", human="sleepy")


def test_auto_reset_restarts_finished_episodes_from_their_own_keys():
    """The learner sees the finishing step's done and reward; the finished envs then start over from a reset
    with the key fold_in(key, step) of their finished state, the others carry on. On the probe task, whose
    observations are drawn from the episode's key (the wrapper is env-agnostic; the training tests run it on
    the feeding env)."""
    from probe_env import LENGTH, ProbeEnv

    from mjx_assist.envs.wrappers import BatchedAutoReset

    probe = ProbeEnv()
    env = BatchedAutoReset(probe)
    keys = jax.random.split(jax.random.PRNGKey(18), 3)
    state = env.reset(keys)
    state = state.replace(info={**state.info, "step": jnp.array([LENGTH - 1, 3, LENGTH - 1], jnp.int32)})
    action = {"robot": jnp.full((3, 2), 0.2), "human": jnp.zeros((3, 2))}
    out = jax.jit(env.step)(state, action)
    stepped = jax.vmap(probe.step)(state, action)
    np.testing.assert_array_equal(np.asarray(out.done), [True, False, True])
    np.testing.assert_allclose(np.asarray(out.reward), np.asarray(stepped.reward))
    np.testing.assert_array_equal(np.asarray(out.info["step"]), [0, 4, 0])
    fresh = jax.vmap(probe.reset)(jax.vmap(jax.random.fold_in)(keys, jnp.full(3, LENGTH)))
    for b, source in ((0, fresh), (1, stepped), (2, fresh)):
        np.testing.assert_allclose(np.asarray(out.obs["robot"][b]), np.asarray(source.obs["robot"][b]), atol=1e-6)
        np.testing.assert_array_equal(np.asarray(out.info["key"][b]), np.asarray(source.info["key"][b]))
    assert not np.allclose(np.asarray(fresh.obs["robot"][0]), np.asarray(jax.vmap(probe.reset)(keys).obs["robot"][0]))


def test_render_frame(jaco):
    state = jax.tree.map(lambda x: x[0], jaco.start(seed=19))
    frame = jaco.env.render(state, width=160, height=120)
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    # a scene, not a blank buffer: many distinct colours
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50


def test_render_video(jaco, tmp_path):
    import imageio.v2 as imageio

    from mjx_assist.envs.render import write_video

    state = jaco.start(seed=20)
    frames = []
    for _ in range(3):
        state = jaco.step(state, jaco.zeros())
        frames.append(jaco.env.render(jax.tree.map(lambda x: x[0], state), width=160, height=120))
    path = tmp_path / "rollout.mp4"
    write_video(frames, path, fps=10)
    back = imageio.mimread(str(path))
    assert len(back) == 3 and back[0].shape == (120, 160, 3)


def test_float32_physics_reaches_every_dot_of_reset_and_step():
    # env.matmul_precision "float32": every dot product the env traces is full float32 (on an H100 JAX's
    # default runs them in TF32); the default leaves them to JAX
    key, action = jax.random.PRNGKey(0), {"robot": jnp.zeros(7), "human": jnp.zeros(4)}

    def dots(env):
        state = jax.eval_shape(env.reset, key)
        lines = [line for fn, args in ((env.reset, (key,)), (env.step, (state, action)))
                 for line in jax.jit(fn).lower(*args).as_text().splitlines() if "dot_general" in line]
        return len(lines), sum("precision = [HIGHEST, HIGHEST]" in line for line in lines)

    n, highest = dots(make_env("jaco", matmul_precision="float32"))
    n0, highest0 = dots(make_env("jaco"))
    assert n == n0 > 0 and highest == n and highest0 < n0
    with pytest.raises(ValueError, match="unknown matmul_precision 'tf32'"):
        make_env("jaco", matmul_precision="tf32")

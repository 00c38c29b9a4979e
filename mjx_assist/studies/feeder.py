"""A scripted caregiver: it carries the spoon straight to the mouth with the scoop kept level, acting from
its own observation only, through the same actions a policy sends.

It measures what the task pays a competent, careful feeder in this port (the learned policies' returns are
compared with it in docs/results.md), and it checks the env end to end: food carried by the arm's own
motion to the mouth must be eaten. The person is left to its own policy (zero actions: a still head).

Each step: forward kinematics of the observed arm angles in the robot's frame (the observation's frame),
the spoon's 6-D Jacobian, and a damped least-squares joint step toward (a) a point `standoff` in front of
and `drop` below the mouth target, at most `speed` metres away, and (b) the scoop held level, as in the
initial state.
The joint step becomes an action through the servo's unsaturated gain (0.0297 rad per env step per unit
action, spec 1.1), scaled down as a whole where a joint would exceed it; joints that lag behind are
corrected by the next step's feedback.
"""

from __future__ import annotations

import copy

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx
from mujoco.mjx._src import support

from mjx_assist.envs import control

# rad per env step per unit action of an unsaturated joint: 0.25 a (1 - 0.975^5)
STEP_GAIN = control.SUBSTEPS * control.ACTION_SCALE * (1 - (1 - control.POSITION_GAIN) ** control.SUBSTEPS)


def make_feeder(env, speed: float = 0.02, standoff: float = 0.015, drop: float = 0.005, damping: float = 0.05,
                noise: float = 0.0):
    """policy(obs, key) -> actions for a batch, like `rollout.scripted_policy`. `noise` adds N(0, noise^2) to
    every robot action, as a Gaussian policy samples its actions while it trains (unclipped: the env clips,
    the action penalty sees the raw value)."""
    mj = copy.deepcopy(env.mj_model["male"])
    mj.body_pos[env.body_base] = 0.0  # the robot's base frame is the world: Jacobians in the robot frame
    mj.body_quat[env.body_base] = (1.0, 0.0, 0.0, 0.0)
    m = mjx.put_model(mj)
    d0 = mjx.make_data(mj)
    # "Level" is the scoop's attitude in the initial states (the bank's arms hold it with the food settled):
    # the world's up axis in the spoon site's frame there. The bases only yaw, so one entry tells it.
    host = mujoco.MjData(mj)
    host.qpos[env.r_qadr] = np.asarray(env.bank["arm_q"][0])
    mujoco.mj_kinematics(mj, host)
    scoop_up = jnp.asarray(host.site_xmat[env.site_spoon].reshape(3, 3).T @ np.array([0.0, 0.0, 1.0]))

    sl = env.robot_obs_slices

    def act_one(obs):
        spoon, to_mouth, head = obs[sl["spoon_pos"]], obs[sl["spoon_to_mouth"]], obs[sl["head_pos"]]
        q = obs[sl["angles"]]
        if env.robot_angles == "sincos":
            q = jnp.arctan2(q[:7], q[7:])
        d = d0.replace(qpos=d0.qpos.at[env.r_qadr].set(q))
        d = mjx.com_pos(m, mjx.kinematics(m, d))
        jacp, jacr = support.jac(m, d, d.site_xpos[env.site_spoon], env.spoon_body)
        jac = jnp.concatenate([jacp[env.r_dof].T, jacr[env.r_dof].T])  # [6, 7]

        mouth = spoon - to_mouth
        forward = (mouth - head) * jnp.array([1.0, 1.0, 0.0])  # level, out of the face through the mouth
        forward = forward / jnp.linalg.norm(forward)
        # the food rides about 1 cm above the spoon's origin: aim the origin a little below the mouth
        e_pos = mouth + standoff * forward - jnp.array([0.0, 0.0, drop]) - spoon
        e_pos = e_pos * jnp.minimum(1.0, speed / (jnp.linalg.norm(e_pos) + 1e-9))
        up = d.site_xmat[env.site_spoon] @ scoop_up
        e_rot = jnp.cross(up, jnp.array([0.0, 0.0, 1.0]))  # small-angle axis back to level
        e = jnp.concatenate([e_pos, e_rot])
        dq = jac.T @ jnp.linalg.solve(jac @ jac.T + damping**2 * jnp.eye(6), e)
        action = dq / STEP_GAIN
        return action / jnp.maximum(1.0, jnp.max(jnp.abs(action)))  # scaled, not clipped: keeps the direction

    def act(obs, key):
        robot = jax.vmap(act_one)(obs["robot"])
        if noise > 0:
            robot = robot + noise * jax.random.normal(key, robot.shape)
        return {"robot": robot, "human": jnp.zeros((robot.shape[0], env.action_size["human"]))}

    return act
